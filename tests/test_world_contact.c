/* tests/test_world_contact.c: bodies in contact through the whole pipeline (collide -> contact
 * history -> law -> integration), against closed-form statics and dynamics. */
#include "test_util.h"

#include <stdlib.h>
#include <string.h>

#include "law_hertz.h"
#include "law_linear.h"
#include "element_spring.h"
#include "law_penalty.h"
#include "mb/element.h"
#include "mb/law.h"
#include "mb/world.h"
#include "mb/implicit.h"
#include "mb/world_internal.h"
#include "world_builders.h"

/* Hertz: a sphere hitting a flat of the same material at v, without damping (e = 1) and without
   gravity. Closed form: delta_max = (15 m* v^2 / (16 Y* sqrt(R)))^(2/5), F_max = 4/3 Y* sqrt(R)
   delta_max^(3/2), contact time t_c = 2 delta_max / v * int_0^1 dx / sqrt(1 - x^(5/2)). */
static void test_hertz_sphere_plane_contact_time_and_peak_force(void **state)
{
    (void)state;
    double R = 2.5e-3, rho = 2500.0, E = 5e6, nu = 0.3, v = 0.5;
    double m = rho * 4.0 / 3.0 * TD_PI * R * R * R;
    double dt = 2e-7;
    td_world *w = world_new(dt, v3_zero());
    td_body_id ball = hertz_ball_over_floor(w, 1.0, R, 0.4 * m * R * R, v3(0, 0, R + 1e-6));
    w->state[ball.index].v = v3(0, 0, -v);
    td_error err;
    td_error_clear(&err);
    assert_int_equal(world_finalize(w, &err), TD_OK);

    double Y = 1.0 / (2.0 * (1.0 - nu * nu) / E);
    double dmax = pow(15.0 * m * v * v / (16.0 * Y * sqrt(R)), 0.4);
    double Fmax = 4.0 / 3.0 * Y * sqrt(R) * pow(dmax, 1.5);
    /* int_0^1 (1 - x^2.5)^-1/2 dx with x = 1 - u^2 (removes the endpoint singularity), Simpson */
    int nq = 20000;
    double sum = 0.0;
    for (int i = 0; i <= nq; ++i) {
        double u = (double)i / nq;
        double x = 1.0 - u * u;
        double f = u > 0.0 ? 2.0 * u / sqrt(1.0 - pow(x, 2.5)) : 2.0 / sqrt(2.5);
        sum += f * (i == 0 || i == nq ? 1.0 : (i % 2 ? 4.0 : 2.0));
    }
    double integral = sum / (3.0 * nq);
    double tc = 2.0 * dmax / v * integral;

    double t_in = -1.0, t_out = -1.0, fpeak = 0.0;
    for (int i = 0; i < 200000 && t_out < 0.0; ++i) {
        assert_int_equal(world_step(w, &err), TD_OK);
        double f = v3_len(w->load[ball.index].contact_force);
        if (f > 0.0 && t_in < 0.0) t_in = world_time(w) - dt;
        if (f == 0.0 && t_in >= 0.0) t_out = world_time(w) - dt;
        if (f > fpeak) fpeak = f;
    }
    /* the ball starts 1e-6 m above the plane: first touch at 2e-6 s */
    assert_true(t_in >= 0.0 && t_out > t_in);
    assert_close(t_out - t_in, tc, 0.02, 0);
    assert_close(fpeak, Fmax, 0.02, 0);
    /* and without damping it leaves at the speed it came with */
    assert_close(world_body_velocity(w, ball).z, v, 0.01, 0);
    world_destroy(w);
}

typedef struct incline {
    td_world *w;
    td_body_id box;
    td_vec3 down_slope;  /* unit, world */
} incline;

/* A 1 kg box (0.2 x 0.1 x 0.1 m) resting on a plane tilted by theta about y, linear contact law
   with tangential history, friction mu. */
static incline incline_make(double theta, double mu)
{
    incline s;
    td_world_spec ws = td_world_spec_default();
    ws.dt = 1e-4;
    s.w = world_create(&ws);
    td_material_spec steel = {"steel", {7850.0, 2e11, 0.3}};
    int m = world_add_material(s.w, &steel);
    td_linear_params lp = {.k_n = 1e6, .kt_ratio = 2.0 / 7.0, .restitution = 0.3, .friction = mu};
    td_contact_spec cs = {m, m, law_find("linear"), &lp};
    assert_true(cs.law >= 0);
    world_add_contact_law(s.w, &cs);
    td_quat tilt = quat_from_axis_angle(v3(0, 1, 0), theta);
    td_body_spec fb = td_body_spec_default();
    snprintf(fb.name, sizeof fb.name, "incline");
    fb.kind = TD_BODY_FIXED;
    fb.orientation = tilt;
    td_body_id floor = world_add_body(s.w, &fb);
    td_shape_spec hs = td_shape_spec_default(TD_SHAPE_HALFSPACE);
    hs.material = m;
    hs.u.halfspace.normal = v3(0, 0, 1);
    hs.u.halfspace.offset = 0.0;
    world_add_shape(s.w, floor, &hs);
    td_vec3 half = v3(0.1, 0.05, 0.05);
    double mass = 1.0;
    td_body_spec bb = td_body_spec_default();
    snprintf(bb.name, sizeof bb.name, "box");
    bb.mass = mass;
    bb.inertia = m3_diag(v3(mass / 3 * (half.y * half.y + half.z * half.z), mass / 3 * (half.x * half.x + half.z * half.z),
                            mass / 3 * (half.x * half.x + half.y * half.y)));
    bb.orientation = tilt;
    /* resting at its static depth mg cos(theta) / (4 k) so it starts nearly at equilibrium */
    double settle = mass * 9.81 * cos(theta) / (4.0 * 1e6);
    bb.position = quat_rotate(tilt, v3(0, 0, half.z - settle));
    s.box = world_add_body(s.w, &bb);
    td_shape_spec bs = td_shape_spec_default(TD_SHAPE_BOX);
    bs.material = m;
    bs.u.box.half = half;
    world_add_shape(s.w, s.box, &bs);
    s.down_slope = quat_rotate(tilt, v3(-1, 0, 0));
    /* tilt about +y by theta lowers +x for theta > 0? check which way is down */
    if (s.down_slope.z > 0.0) s.down_slope = v3_neg(s.down_slope);
    td_error err;
    td_error_clear(&err);
    assert_int_equal(world_finalize(s.w, &err), TD_OK);
    return s;
}

static void run_for(td_world *w, double seconds)
{
    td_error err;
    td_error_clear(&err);
    int64_t n = (int64_t)llround(seconds / world_dt(w));
    for (int64_t i = 0; i < n; ++i) assert_int_equal(world_step(w, &err), TD_OK);
}

/* tan(theta) = 0.4 < mu = 0.5: the box sticks. Its tangential springs take up the load with a
   deflection mg sin(theta) / (4 k_t) = 3.2e-6 m; after that it must not move. */
static void test_box_on_incline_sticks_below_friction_angle(void **state)
{
    (void)state;
    incline s = incline_make(atan(0.4), 0.5);
    run_for(s.w, 0.3);
    td_vec3 x0 = world_body_pose(s.w, s.box).p;
    run_for(s.w, 1.0);
    td_vec3 x1 = world_body_pose(s.w, s.box).p;
    double moved = v3_dot(v3_sub(x1, x0), s.down_slope);
    assert_close(moved, 0.0, 0, 1e-7);
    assert_close(v3_len(world_body_velocity(s.w, s.box)), 0.0, 0, 1e-5);
    world_destroy(s.w);
}

/* tan(theta) = 0.7 > mu = 0.5: it slides with a = g (sin(theta) - mu cos(theta)). */
static void test_box_on_incline_slides_with_coulomb_acceleration(void **state)
{
    (void)state;
    double theta = atan(0.7), mu = 0.5, g = 9.81;
    incline s = incline_make(theta, mu);
    run_for(s.w, 0.2);
    double v0 = v3_dot(world_body_velocity(s.w, s.box), s.down_slope);
    run_for(s.w, 0.5);
    double v1 = v3_dot(world_body_velocity(s.w, s.box), s.down_slope);
    double a = (v1 - v0) / 0.5;
    assert_close(a, g * (sin(theta) - mu * cos(theta)), 0.01, 0);
    /* and it stays on the plane: no tumbling */
    assert_close(v3_len(world_body_angular_velocity(s.w, s.box)), 0.0, 0, 1e-3);
    world_destroy(s.w);
}

/* A block resting on its 4-point box-plane manifold stays put: no rocking drift of its
   orientation or position over 2 s (a 1-point manifold would let it rock about that point). */
static void test_block_rests_on_box_plane_manifold_without_drift(void **state)
{
    (void)state;
    incline s = incline_make(0.0, 0.5);
    run_for(s.w, 0.2);
    td_pose p0 = world_body_pose(s.w, s.box);
    run_for(s.w, 2.0);
    td_pose p1 = world_body_pose(s.w, s.box);
    assert_close(v3_len(v3_sub(p1.p, p0.p)), 0.0, 0, 1e-8);
    /* tilt: angle between the box's up axis and world z */
    td_vec3 up = quat_rotate(p1.q, v3(0, 0, 1));
    assert_close(acos(fmin(1.0, up.z)), 0.0, 0, 1e-6);
    /* the floor carries the weight: contact force = m g within 0.1 % */
    assert_close(s.w->load[s.box.index].contact_force.z, 9.81, 1e-3, 0);
    world_destroy(s.w);
}

/* A weeder shoe (0.864 kg, 72 x 150 x 18.5 mm) dropped 5 mm onto a floor with the weeder paper's
   penalty contact (8000 N/mm, 10 N*s/mm, friction 0.2) at the weeder case's dt = 35 us. At its
   corners the shoe's effective mass is ~0.13 kg, so m / c = 13 us: the dashpot as written needs a
   far smaller step, and the dt check must say so; with the rate limit the shoe lands without
   bouncing higher than it fell and comes to rest on its 4 corners at depth m g / (4 k). The damping
   ramp is 10 nm here, not the default 0.1 mm: a lone shoe rests only 0.26 um deep, where the
   default ramp would leave 2e-5 of the dashpot and the test would not exercise it. */
/* A spring along x between bodies a and b at their centres (the world copies params). */
static void add_spring(td_world *w, td_body_id a, td_body_id b, const char *name, td_spring_params params)
{
    td_element_spec e;
    memset(&e, 0, sizeof e);
    snprintf(e.name, sizeof e.name, "%s", name);
    e.kind = element_find("spring");
    e.a = a, e.b = b;
    e.axis_a = e.axis_b = v3(1, 0, 0);
    e.params = &params;
    world_add_element(w, &e);
}

/* Two bodies joined by a spring of no stiffness: one island, no force. */
static void add_tether(td_world *w, td_body_id a, td_body_id b, const char *name)
{
    add_spring(w, a, b, name, (td_spring_params){0.0, 0.0, 0.0});
}

/* A world without gravity, implicit at dt (error control at error_tolerance, 0: off). */
static td_world *implicit_world(double dt, double error_tolerance)
{
    td_world_spec ws = td_world_spec_default();
    ws.dt = dt;
    ws.gravity = v3_zero();
    ws.integrator = TD_INTEGRATOR_IMPLICIT;
    ws.implicit.error_tolerance = error_tolerance;
    return world_create(&ws);
}

/* The same with steel and an undamped, frictionless penalty contact of 1e8 N/m between steel
   shapes; *material: steel. */
static td_world *steel_world(double dt, double error_tolerance, int *material)
{
    td_world *w = implicit_world(dt, error_tolerance);
    td_material_spec steel = {"steel", {7850.0, 210e9, 0.3}};
    int m = world_add_material(w, &steel);
    td_penalty_params pp = {.k = 1e8, .e = 1, .c = 0.0, .d_ramp = 1e-4, .mu_d = 0.0, .v_s = 0.01, .v_d = 0.02, .max_depth = 5e-3,
                            .rate_limit = TD_PENALTY_LIMIT_NONE};
    td_contact_spec cs = {m, m, law_find("penalty"), &pp};
    world_add_contact_law(w, &cs);
    *material = m;
    return w;
}

/* A steel sphere of radius r (mass from the density) at x moving at v. */
static td_body_id add_sphere(td_world *w, int material, const char *name, td_vec3 x, td_vec3 v, double r)
{
    td_body_spec bs = td_body_spec_default();
    snprintf(bs.name, sizeof bs.name, "%s", name);
    bs.compute_mass = true;
    bs.position = x;
    bs.velocity = v;
    td_body_id id = world_add_body(w, &bs);
    td_shape_spec sh = td_shape_spec_default(TD_SHAPE_SPHERE);
    sh.material = material;
    sh.u.sphere.radius = r;
    world_add_shape(w, id, &sh);
    return id;
}

typedef struct shoe_drop {
    td_integrator integrator;
    double dt;       /* s */
    double drop;     /* m   lowest corner's height over the floor, before the tilt */
    double ramp;     /* m   the damping ramp */
    int shoes;       /* identical shoes side by side, 1 m apart */
    double stagger;  /* m   shoe k > 0 falls from drop + k stagger (0: all from drop) */
    bool tether;     /* shoe k > 0 joined to shoe 0 by a spring of no stiffness: one island */
} shoe_drop;

static td_world *shoe_drop_make_with(int rate_limit, td_status expect, shoe_drop d)
{
    td_world_spec ws = td_world_spec_default();
    ws.dt = d.dt;
    ws.integrator = d.integrator;
    ws.gravity = v3(0, 0, -9.81);
    td_world *w = world_create(&ws);
    td_material_spec rubber = {"rubber", {3100.0, 6e6, 0.45}};
    int m = world_add_material(w, &rubber);
    td_penalty_params pp = {.k = 8e6, .e = 1, .c = 1e4, .d_ramp = d.ramp, .mu_d = 0.2, .v_s = 0.01, .v_d = 0.02,
                            .max_depth = 1e-3, .rate_limit = rate_limit};
    td_contact_spec cs = {m, m, law_find("penalty"), &pp};
    assert_true(cs.law >= 0);
    world_add_contact_law(w, &cs);
    td_body_spec fb = td_body_spec_default();
    snprintf(fb.name, sizeof fb.name, "floor");
    fb.kind = TD_BODY_FIXED;
    td_body_id floor = world_add_body(w, &fb);
    td_shape_spec hs = td_shape_spec_default(TD_SHAPE_HALFSPACE);
    hs.material = m;
    hs.u.halfspace.normal = v3(0, 0, 1);
    world_add_shape(w, floor, &hs);
    td_vec3 half = v3(0.036, 0.075, 0.00925);
    double mass = 0.864;
    td_body_spec bb = td_body_spec_default();
    snprintf(bb.name, sizeof bb.name, "shoe");
    bb.mass = mass;
    bb.inertia = m3_diag(v3(mass / 3 * (half.y * half.y + half.z * half.z), mass / 3 * (half.x * half.x + half.z * half.z),
                            mass / 3 * (half.x * half.x + half.y * half.y)));
    /* a small tilt so the corners land one after another, the case that rocks an explicit dashpot */
    bb.orientation = quat_from_axis_angle(v3_normalize(v3(1, 2, 0)), 0.02);
    for (int k = 0; k < d.shoes; ++k) {
        snprintf(bb.name, sizeof bb.name, "shoe%d", k);
        bb.position = v3(1.0 * k, 0, half.z + d.drop + k * d.stagger);
        td_body_id id = world_add_body(w, &bb);
        td_shape_spec bs = td_shape_spec_default(TD_SHAPE_BOX);
        bs.material = m;
        bs.u.box.half = half;
        world_add_shape(w, id, &bs);
        if (d.tether && k > 0) add_tether(w, (td_body_id){1}, id, "tether");
    }
    td_error err;
    td_error_clear(&err);
    assert_int_equal(world_finalize(w, &err), expect);
    if (expect != TD_OK) {
        /* the refusal names the dashpot's bound */
        assert_non_null(strstr(err.msg, "dt:"));
        assert_non_null(strstr(err.msg, "penalty"));
        world_destroy(w);
        return NULL;
    }
    return w;
}

/* The explicit integrator at the weeder's old explicit step, 5 mm drop, 10 nm ramp. */
static td_world *shoe_drop_make(int rate_limit, td_status expect)
{
    shoe_drop d = {TD_INTEGRATOR_EXPLICIT, 35e-6, 0.005, 1e-8, 1, 0.0, false};
    return shoe_drop_make_with(rate_limit, expect, d);
}

static void test_shoe_drop_with_paper_damping_is_stable_under_rate_limit(void **state)
{
    (void)state;
    assert_null(shoe_drop_make(TD_PENALTY_LIMIT_NONE, TD_ERR_INPUT));
    td_world *w = shoe_drop_make(TD_PENALTY_LIMIT_STEP, TD_OK);
    td_body_id shoe = {1};
    double z0 = world_body_pose(w, shoe).p.z, top_after = -1.0, energy_max = 0.0;
    bool touched = false;
    td_error err;
    td_error_clear(&err);
    for (int i = 0; i < (int)(0.5 / 35e-6); ++i) {
        assert_int_equal(world_step(w, &err), TD_OK);
        touched = touched || w->contact_count > 0;
        td_vec3 v = world_body_velocity(w, shoe), om = world_body_angular_velocity(w, shoe);
        double ke = 0.5 * 0.864 * v3_dot(v, v) + 0.5 * v3_dot(om, m3_mul_v(w->bodies[1].inertia, quat_rotate_inv(world_body_pose(w, shoe).q, om)));
        if (getenv("TD_TRACE") && i % 500 == 0) print_message("t %.4f n %d ke %.4g z %.6g fz %.4g\n", world_time(w), w->contact_count, ke, world_body_pose(w, shoe).p.z, w->load[1].contact_force.z);
        if (touched) {
            top_after = fmax(top_after, world_body_pose(w, shoe).p.z);
            energy_max = fmax(energy_max, ke);
        }
    }
    assert_true(touched);
    /* never rebounds higher than it fell from, and its kinetic energy after the touch stays below
       the m g h it brought (0.864 * 9.81 * 5 mm = 42 mJ) */
    assert_true(top_after < z0);
    assert_true(energy_max < 0.864 * 9.81 * 0.005);
    /* at rest on its 4 corners: contact force = m g within 0.1 %, depth m g / (4 k) each */
    print_message("shoe at rest: %d points, contact force %.6g N, v %.3g m/s\n", w->contact_count, w->load[1].contact_force.z, v3_len(world_body_velocity(w, shoe)));
    assert_int_equal(w->contact_count, 4);
    assert_close(w->load[1].contact_force.z, 0.864 * 9.81, 1e-3, 0);
    /* vertically at rest; sideways it may creep below the stiction speed (the law is stateless) */
    assert_close(world_body_velocity(w, shoe).z, 0.0, 0, 1e-6);
    assert_true(v3_len(world_body_velocity(w, shoe)) < 0.01);
    for (int i = 0; i < 4; ++i) assert_close(w->contacts[i].geo.depth, 0.864 * 9.81 / (4 * 8e6), 0.02, 0);
    world_destroy(w);
}

/* The shoe's first rebound: the highest its centre rises after the first contact ends, over the
   height at which it lies flat (m); z_out (optional) records shoe 0's centre height every step. */
static double shoe_rebound(shoe_drop d, double *z_out, int z_count)
{
    td_world *w = shoe_drop_make_with(TD_PENALTY_LIMIT_NONE, TD_OK, d);
    td_error err = {0};
    bool touched = false, left = false;
    double apex = -1.0;
    int n = (int)(0.15 / d.dt + 0.5);
    for (int i = 0; i < n; ++i) {
        assert_int_equal(world_step(w, &err), TD_OK);
        double z = w->state[1].x.z;
        if (z_out && i < z_count) z_out[i] = z;
        int mine = 0;  /* shoe 0's points */
        for (int k = 0; k < w->contact_count; ++k)
            mine += w->shapes[w->contacts[k].geo.shape_b].body == 1 || w->shapes[w->contacts[k].geo.shape_a].body == 1;
        if (!touched && mine > 0) touched = true;
        if (touched && !left && mine == 0) left = true;
        if (left) apex = fmax(apex, z);
        if (left && mine > 0 && !z_out) break;
    }
    world_destroy(w);
    assert_true(left);
    return apex - 0.00925;
}

/* The weeder shoe (0.864 kg) dropped 12.25 mm onto the floor with the paper's contact as written
   (8000 N/mm, 10 N*s/mm over the default 0.1 mm ramp, friction 0.2). Reference: the explicit
   integrator at 1 us, converged (1.1281 / 1.1278 / 1.1277 mm at 2 / 1 / 0.5 us). The implicit
   integrator at the vehicles' production step (50 us: docs/integrator.md) must give the rebound
   within 15 %, and within 3 % at a quarter of it; the impact lasts about half a millisecond.
   Measured: -2.1 % at 50 us, -0.35 % at 12.5 us (and -3.5 % at 200 us, -10 % at 400 us). */
static void test_implicit_shoe_drop_rebound_converges_to_the_explicit_reference(void **state)
{
    (void)state;
    double ref = shoe_rebound((shoe_drop){TD_INTEGRATOR_EXPLICIT, 1e-6, 0.01225, 1e-4, 1, 0.0, false}, NULL, 0);
    double prod = shoe_rebound((shoe_drop){TD_INTEGRATOR_IMPLICIT, 50e-6, 0.01225, 1e-4, 1, 0.0, false}, NULL, 0);
    double quarter = shoe_rebound((shoe_drop){TD_INTEGRATOR_IMPLICIT, 12.5e-6, 0.01225, 1e-4, 1, 0.0, false}, NULL, 0);
    print_message("shoe drop rebound: explicit 1 us %.4f mm, implicit 50 us %.4f mm (%+.1f %%), 12.5 us %.4f mm (%+.1f %%)\n",
                  ref * 1e3, prod * 1e3, 100 * (prod / ref - 1), quarter * 1e3, 100 * (quarter / ref - 1));
    assert_close(ref, 1.128e-3, 0.01, 0);  /* the converged figure for this drop is 1.11 mm */
    assert_close(prod, ref, 0.15, 0);
    assert_close(quarter, ref, 0.03, 0);
}

/* An elastic Hertz impact (the sphere of the test above, e = 1, no gravity) with the implicit
   integrator at a step longer than the contact (~0.1 ms): resolved in a few coarse substeps, the
   impact is integrated wrongly (measured: the ball leaves 1.03x as fast as it came at 200 us,
   1.44x at 500 us, 1.62x at 1 ms: energy is made, not lost). The speed it
   leaves with is a free-flight constant, read at any output step (a peak or an apex read at the
   output step would measure the sampling as much as the integration). With the local error
   control the substeps through the impact shrink until BDF2 and the trapezoid agree, and the ball
   must leave within 1 % of the speed it came with, at dt and at dt / 4 alike. */
static double hertz_exit_speed(double dt, double error_tolerance, td_implicit_stats *stats)
{
    double R = 2.5e-3, v = 0.5, m = 2500.0 * 4.0 / 3.0 * TD_PI * R * R * R;
    td_world *w = implicit_world(dt, error_tolerance);
    td_body_id ball = hertz_ball_over_floor(w, 1.0, R, 0.4 * m * R * R, v3(0, 0, R + 1e-5));
    w->state[ball.index].v = v3(0, 0, -v);
    td_error err = {0};
    assert_int_equal(world_finalize(w, &err), TD_OK);
    /* 10 um of free flight, the impact (~0.1 ms), then 5 mm of rise */
    int n = (int)(0.01 / dt + 0.5);
    for (int i = 0; i < n; ++i) assert_int_equal(world_step(w, &err), TD_OK);
    assert_true(world_body_pose(w, ball).p.z > R + 1e-3);  /* it has left the plane */
    double out = world_body_velocity(w, ball).z / v;
    *stats = implicit_stats(w->implicit);
    world_destroy(w);
    return out;
}

static void test_error_control_keeps_an_elastic_impact_elastic_at_a_coarse_step(void **state)
{
    (void)state;
    const double dt = 500e-6, tol = 1e-4;
    td_implicit_stats plain_st, coarse_st, quarter_st;
    double plain = hertz_exit_speed(dt, 0.0, &plain_st);
    double coarse = hertz_exit_speed(dt, tol, &coarse_st);
    double quarter = hertz_exit_speed(dt / 4, tol, &quarter_st);
    print_message("elastic Hertz impact, exit / entry speed: implicit %.0f us %.4f (%lld substeps); with error control "
                  "%.0e m/s: %.0f us %.5f (%lld substeps, %lld redone for the error), %.1f us %.5f (%lld, %lld)\n",
                  dt * 1e6, plain, (long long)plain_st.substeps, tol, dt * 1e6, coarse, (long long)coarse_st.substeps,
                  (long long)coarse_st.rejected_error, dt / 4 * 1e6, quarter, (long long)quarter_st.substeps,
                  (long long)quarter_st.rejected_error);
    assert_true(fabs(plain - 1.0) > 0.05);  /* the step alone does not resolve the impact: the checks below can fail */
    assert_int_equal(plain_st.rejected_error, 0);
    assert_true(coarse_st.rejected_error > 0);
    assert_close(coarse, 1.0, 0.01, 0);
    assert_close(quarter, 1.0, 0.01, 0);
    assert_true(coarse_st.max_error <= tol);
}

/* A body's motion does not depend on bodies it never touches through the physics. The explicit
   integrator's rate limit once shared its cap among every point on the floor (3.06 -> 9.00 mm
   rebound with nine more shoes); the implicit integrator stepped all bodies with one substep
   schedule and one Newton stopping test, so nine more shoes 1 m away moved shoe 0 by 5-11 um.
   Now each island (bodies joined by elements, contacts or nearness) has its own substeps, Newton
   test and error control, and the nine shoes, falling from other heights so that their impacts
   halve their substeps at other times, leave shoe 0's state the same to the bit. */
static void test_unrelated_bodies_do_not_change_a_trajectory(void **state)
{
    (void)state;
    enum { N = 3000 };  /* 0.15 s at 50 us */
    static td_body_state alone[N], crowd[N], tethered[N];
    td_body_state *out[3] = {alone, crowd, tethered};
    td_implicit_stats st[3];
    for (int run = 0; run < 3; ++run) {
        shoe_drop d = {TD_INTEGRATOR_IMPLICIT, 50e-6, 0.01225, 1e-4, run == 0 ? 1 : 10, 2.5e-3, run == 2};
        td_world *w = shoe_drop_make_with(TD_PENALTY_LIMIT_NONE, TD_OK, d);
        w->spec.implicit.error_tolerance = 1e-5;  /* the weeder's: substeps that follow each impact */
        td_error err = {0};
        double load_gap = 0.0, load_max = 0.0;
        for (int i = 0; i < N; ++i) {
            assert_int_equal(world_step(w, &err), TD_OK);
            out[run][i] = w->state[1];
            /* the floor carries what every island put on it: minus the shoes' contact forces */
            td_vec3 sum = w->load[0].contact_force;
            for (int k = 1; k <= d.shoes; ++k) sum = v3_add(sum, w->load[k].contact_force);
            load_gap = fmax(load_gap, v3_len(sum));
            load_max = fmax(load_max, v3_len(w->load[0].contact_force));
        }
        assert_true(load_max > 10.0 * 0.864 * 9.81 * (d.shoes > 1 ? 1 : 0.1));  /* impacts: several weights */
        assert_true(load_gap <= 1e-12 * load_max);
        st[run] = implicit_stats(w->implicit);
        world_destroy(w);
    }
    print_message("shoe 0 alone: %lld substeps; with nine more shoes: %lld substeps in %d islands\n",
                  (long long)st[0].substeps, (long long)st[1].substeps, st[1].islands);
    assert_int_equal(st[0].islands, 1);
    assert_int_equal(st[1].islands, 10);
    assert_int_equal(st[2].islands, 1);
    assert_int_equal(st[1].island_merges, 0);
    assert_true(crowd[N - 1].x.z < 0.1);  /* it fell and rebounded */
    assert_memory_equal(alone, crowd, sizeof alone);
    /* the check can fail: the same ten shoes in one island (tethered by springs that pull with no
       force) share the crowd's substeps, and shoe 0 then moves */
    double moved = 0.0;
    for (int i = 0; i < N; ++i) moved = fmax(moved, fabs(tethered[i].x.z - alone[i].x.z));
    print_message("the ten shoes as one island: shoe 0 %lld substeps, its height moved by up to %.3g m\n",
                  (long long)st[2].substeps, moved);
    assert_true(moved > 0.0);
    /* and the explicit integrator's rate limit, now counted over dynamic bodies only */
    shoe_drop e1 = {TD_INTEGRATOR_EXPLICIT, 35e-6, 0.01225, 1e-4, 1, 0.0, false}, e10 = e1;
    e10.shoes = 10;
    td_world *w1 = shoe_drop_make_with(TD_PENALTY_LIMIT_STEP, TD_OK, e1);
    td_world *w10 = shoe_drop_make_with(TD_PENALTY_LIMIT_STEP, TD_OK, e10);
    td_error err = {0};
    for (int i = 0; i < 4000; ++i) {
        assert_int_equal(world_step(w1, &err), TD_OK);
        assert_int_equal(world_step(w10, &err), TD_OK);
        assert_close(w10->state[1].x.z, w1->state[1].x.z, 0, 1e-12);
    }
    world_destroy(w1);
    world_destroy(w10);
}

/* Islands are joined by nearness (AABBs grown by what a body can travel in a step), so a contact
   between two islands begins inside a step only when a body is flung further than its last speed
   and acceleration said: here sphere c (1 m/s) strikes b inside the first step, and b crosses the
   0.25 mm to a before the step ends. The two islands were one all along: they are merged and
   their step redone as one from its start, so the impact on a is resolved like any other (the
   same three spheres tethered into one island by a spring of no stiffness give the same speeds),
   and the elastic collisions keep momentum and energy. */
static double cradle(bool tether, td_implicit_stats *first, td_implicit_stats *end, double v_out[3], double *ke)
{
    int m;
    td_world *w = steel_world(2e-3, 1e-5, &m);
    const double R = 0.025, x[3] = {0.0, 2 * R + 0.25e-3, 4 * R + 0.75e-3}, v[3] = {0.0, 0.0, -1.0};
    td_body_id ids[3];
    for (int k = 0; k < 3; ++k) ids[k] = add_sphere(w, m, (const char[]){(char)('a' + k), 0}, v3(x[k], 0, 0), v3(v[k], 0, 0), R);
    if (tether) add_tether(w, ids[0], ids[1], "tether");
    td_error err = {0};
    assert_int_equal(world_finalize(w, &err), TD_OK);
    double mass = w->bodies[0].mass;
    assert_int_equal(world_step(w, &err), TD_OK);
    *first = implicit_stats(w->implicit);
    for (int i = 0; i < 20; ++i) assert_int_equal(world_step(w, &err), TD_OK);
    *end = implicit_stats(w->implicit);
    *ke = 0.0;
    for (int k = 0; k < 3; ++k) v_out[k] = w->state[k].v.x, *ke += 0.5 * mass * v_out[k] * v_out[k];
    world_destroy(w);
    return mass;
}

static void test_a_contact_begun_between_islands_merges_them(void **state)
{
    (void)state;
    td_implicit_stats first, end, one_first, one_end;
    double v[3], v1[3], ke, ke1;
    double mass = cradle(false, &first, &end, v, &ke);
    (void)cradle(true, &one_first, &one_end, v1, &ke1);
    double p = mass * (v[0] + v[1] + v[2]);
    print_message("first step: %d islands, %lld merge(s); 40 ms on: a %.5f, b %.5f, c %.5f m/s, momentum %.6g of %.6g "
                  "kg*m/s, kinetic energy %.6g of %.6g J; one island all along: a %.5f, b %.5f, c %.5f m/s\n",
                  first.islands, (long long)first.island_merges, v[0], v[1], v[2], p, -mass, ke, 0.5 * mass, v1[0], v1[1],
                  v1[2]);
    assert_int_equal(first.islands, 2);
    assert_int_equal(first.island_merges, 1);
    assert_int_equal(end.island_merges, 1);  /* one island from then on */
    assert_int_equal(one_first.islands, 1);
    assert_close(p, -mass, 1e-9, 0);
    assert_close(ke, 0.5 * mass, 0.01, 0);  /* elastic: no energy made by a contact found late */
    assert_true(v[0] < -0.9);               /* the cradle: a leaves with c's speed */
    for (int k = 0; k < 3; ++k) assert_close(v[k], v1[k], 0, 0.01);
}

/* Islands joined by nearness stay joined within twice the margin that joins them: sphere a, on a
   spring to the ground, swings 80 um to and from sphere b, its gap between 0.17 and 0.33 mm
   across the ~0.2 mm at which the two join. Without the hysteresis they would join and part
   every swing (each time both integrators restart: backward Euler, no kept factorisation). */
static void test_islands_do_not_rattle_at_their_margin(void **state)
{
    (void)state;
    int m;
    td_world *w = steel_world(1e-3, 0.0, &m);
    td_body_spec gs = td_body_spec_default();
    snprintf(gs.name, sizeof gs.name, "ground");
    gs.kind = TD_BODY_FIXED;
    td_body_id ground = world_add_body(w, &gs);
    const double R = 0.025, k = 1e4, amplitude = 8e-5;
    td_body_id ids[2];
    for (int q = 0; q < 2; ++q)
        ids[q] = add_sphere(w, m, q ? "b" : "a", v3(q * (2 * R + 0.25e-3), 0, 0), v3_zero(), R);
    add_spring(w, ground, ids[0], "spring", (td_spring_params){k, 0.0, 0.0});
    td_error err = {0};
    assert_int_equal(world_finalize(w, &err), TD_OK);
    double mass = w->bodies[1].mass, omega = sqrt(k / mass);
    w->state[1].v = v3(amplitude * omega, 0, 0);
    double xmax = 0.0, xmin = 0.0;
    for (int i = 0; i < 500; ++i) {
        assert_int_equal(world_step(w, &err), TD_OK);
        xmax = fmax(xmax, w->state[1].x.x), xmin = fmin(xmin, w->state[1].x.x);
    }
    td_implicit_stats st = implicit_stats(w->implicit);
    print_message("a swings over [%.1f, %.1f] um (%.1f periods in 0.5 s): %lld islands begun, at most %d at once\n",
                  xmin * 1e6, xmax * 1e6, 0.5 * omega / (2 * TD_PI), (long long)st.island_starts, st.islands);
    assert_true(xmax > 0.9 * amplitude && xmin < -0.9 * amplitude);  /* it did swing across the margin */
    assert_int_equal(st.islands, 2);
    assert_int_equal(st.island_starts, 3);  /* a and b apart, then together once */
    world_destroy(w);
}

/* Each island's elements keep their state while the others step: two pairs of spheres, each pair
   joined by a spring (its state is its assembled length) and oscillating, 1 m apart. The first
   pair moves the same to the bit with the second pair there or not, and each pair keeps its
   energy (a spring whose rest length another island overwrote would not). */
static td_world *spring_pairs(int pairs)
{
    int m;
    td_world *w = steel_world(1e-3, 0.0, &m);
    const td_spring_params spring[2] = {{1e3, 0.0, 0.0}, {3e3, 0.0, 0.0}};
    for (int p = 0; p < pairs; ++p) {
        td_body_id ids[2];
        for (int q = 0; q < 2; ++q) {
            td_body_spec bs = td_body_spec_default();
            snprintf(bs.name, sizeof bs.name, "p%d%c", p, 'a' + q);
            bs.mass = 1.0;
            bs.inertia = m3_diag(v3(1e-3, 1e-3, 1e-3));
            bs.position = v3(0.1 * q, 1.0 * p, 0);
            bs.velocity = v3(q ? 0.2 : -0.2, 0, 0);
            ids[q] = world_add_body(w, &bs);
            td_shape_spec sh = td_shape_spec_default(TD_SHAPE_SPHERE);
            sh.material = m;
            sh.u.sphere.radius = 0.02;
            world_add_shape(w, ids[q], &sh);
        }
        add_spring(w, ids[0], ids[1], p ? "spring1" : "spring0", spring[p]);
    }
    td_error err = {0};
    assert_int_equal(world_finalize(w, &err), TD_OK);
    return w;
}

static void test_islands_keep_each_others_elements(void **state)
{
    (void)state;
    enum { N = 400 };
    static td_body_state alone[N], both[N];
    td_world *w1 = spring_pairs(1), *w2 = spring_pairs(2);
    td_error err = {0};
    double e_max[2] = {0.0, 0.0}, e_min[2] = {INFINITY, INFINITY};
    for (int i = 0; i < N; ++i) {
        assert_int_equal(world_step(w1, &err), TD_OK);
        assert_int_equal(world_step(w2, &err), TD_OK);
        alone[i] = w1->state[0], both[i] = w2->state[0];
        for (int p = 0; p < 2; ++p) {
            const td_body_state *a = &w2->state[2 * p], *b = &w2->state[2 * p + 1];
            double k = p ? 3e3 : 1e3, s = (b->x.x - a->x.x) - 0.1;
            double e = 0.5 * (v3_dot(a->v, a->v) + v3_dot(b->v, b->v)) + 0.5 * k * s * s;
            e_max[p] = fmax(e_max[p], e), e_min[p] = fmin(e_min[p], e);
        }
    }
    td_implicit_stats st = implicit_stats(w2->implicit);
    print_message("two spring pairs in %d islands: energy within [%.6f, %.6f] and [%.6f, %.6f] J (0.04 J each at the start)\n",
                  st.islands, e_min[0], e_max[0], e_min[1], e_max[1]);
    assert_int_equal(st.islands, 2);
    assert_memory_equal(alone, both, sizeof alone);
    for (int p = 0; p < 2; ++p) assert_close(e_max[p], 0.04, 0.01, 0), assert_close(e_min[p], 0.04, 0.05, 0);
    world_destroy(w1);
    world_destroy(w2);
}

/* Islands that join and part keep their bodies' BDF2 histories: rows of steel spheres of
   different sizes, a little apart, struck at one end at ~1 m/s (no gravity, no damping, error
   control 1e-5 m/s; random scenes of session 14's). Their islands change ~20 times in 0.05 s,
   mostly inside impacts. Each change once restarted the islands' integrators with a backward
   Euler substep, and the first row lost 54 % of its kinetic energy; an island merged inside a
   step (a contact begun between two islands) restarted so even after that, and the second row,
   with three such merges, lost 59 %. Now both end as the same rows tethered into one island do,
   with the elastic collisions' energy. */
typedef struct sphere_row_case {
    int n;
    double dt;
    double x[8], y[8], r[8], v[8];
} sphere_row_case;

static const sphere_row_case sphere_rows[2] = {
    {7, 5e-4,
     {0.0, 0.030274, 0.060585, 0.096496, 0.140354, 0.176387, 0.211556},
     {-0.000035, -0.000445, -0.000848, -0.000159, -0.000475, 0.000720, -0.000529},
     {0.01065, 0.01925, 0.01069, 0.02491, 0.01843, 0.01725, 0.01750},
     {0.0, 0.0, 0.0, -0.058, -0.079, -0.024, -0.987}},
    {8, 1e-3,
     {0.0, 0.039766, 0.084636, 0.122810, 0.156321, 0.190043, 0.222759, 0.262926},
     {0.000379, -0.000513, -0.000124, 0.000559, -0.000889, -0.000990, -0.000746, 0.000990},
     {0.01933, 0.02002, 0.02440, 0.01333, 0.01964, 0.01358, 0.01881, 0.02119},
     {0.0, 0.0, 0.0, 0.018, 0.0, 0.0, 0.0, -0.870}},
};

static void sphere_row(const sphere_row_case *row, bool tether, double v_out[8], double *ke, double *ke0,
                       td_implicit_stats *st)
{
    int m;
    td_world *w = steel_world(row->dt, 1e-5, &m);
    td_body_id ids[8];
    for (int k = 0; k < row->n; ++k) {
        char name[16];
        snprintf(name, sizeof name, "s%d", k);
        ids[k] = add_sphere(w, m, name, v3(row->x[k], row->y[k], 0), v3(row->v[k], 0, 0), row->r[k]);
        if (tether && k > 0) add_tether(w, ids[k - 1], ids[k], name);
    }
    td_error err = {0};
    assert_int_equal(world_finalize(w, &err), TD_OK);
    *ke0 = 0.0;
    for (int k = 0; k < row->n; ++k) *ke0 += 0.5 * w->bodies[k].mass * row->v[k] * row->v[k];
    for (int i = 0; i < (int)(0.05 / row->dt + 0.5); ++i) assert_int_equal(world_step(w, &err), TD_OK);
    *ke = 0.0;
    for (int k = 0; k < row->n; ++k)
        v_out[k] = w->state[k].v.x, *ke += 0.5 * w->bodies[k].mass * v3_dot(w->state[k].v, w->state[k].v);
    *st = implicit_stats(w->implicit);
    world_destroy(w);
}

static void test_islands_that_join_and_part_keep_their_history(void **state)
{
    (void)state;
    for (int c = 0; c < 2; ++c) {
        const sphere_row_case *row = &sphere_rows[c];
        double v[8], v1[8], ke, ke0, ke1;
        td_implicit_stats st, st1;
        sphere_row(row, false, v, &ke, &ke0, &st);
        sphere_row(row, true, v1, &ke1, &ke0, &st1);
        print_message("sphere row %d, 0.05 s: %lld islands begun (at most %d at once, %lld merged inside a step), kinetic "
                      "energy %.4f of %.4f J; as one island %.4f J; s0 %.4f against %.4f m/s\n",
                      c, (long long)st.island_starts, st.islands, (long long)st.island_merges, ke, ke0, ke1, v[0], v1[0]);
        assert_true(st.island_starts > 10);  /* the islands did change, often */
        if (c == 1) assert_true(st.island_merges >= 2);
        assert_int_equal(st1.islands, 1);
        assert_close(ke, ke1, 0.01, 0);
        assert_close(ke, ke0, 0.05, 0);
        for (int k = 0; k < row->n; ++k) assert_close(v[k], v1[k], 0, 0.01);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hertz_sphere_plane_contact_time_and_peak_force),
        cmocka_unit_test(test_box_on_incline_sticks_below_friction_angle),
        cmocka_unit_test(test_box_on_incline_slides_with_coulomb_acceleration),
        cmocka_unit_test(test_block_rests_on_box_plane_manifold_without_drift),
        cmocka_unit_test(test_shoe_drop_with_paper_damping_is_stable_under_rate_limit),
        cmocka_unit_test(test_implicit_shoe_drop_rebound_converges_to_the_explicit_reference),
        cmocka_unit_test(test_unrelated_bodies_do_not_change_a_trajectory),
        cmocka_unit_test(test_a_contact_begun_between_islands_merges_them),
        cmocka_unit_test(test_islands_do_not_rattle_at_their_margin),
        cmocka_unit_test(test_islands_keep_each_others_elements),
        cmocka_unit_test(test_islands_that_join_and_part_keep_their_history),
        cmocka_unit_test(test_error_control_keeps_an_elastic_impact_elastic_at_a_coarse_step),
    };
    return cmocka_run_group_tests_name("world_contact", tests, NULL, NULL);
}

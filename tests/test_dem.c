/* tests/test_dem.c: the DEM step: the pair kernel against hertz_mindlin_force, forces against brute
 * force, closed-form impacts and rolling, history over rebuilds, and 1 vs 2 threads bit for bit. */
#include "test_util.h"

#include <stdlib.h>
#include <string.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "dem/dem.h"
#include "dem/particles_internal.h" /* tests read the layout (STYLE 3) */
#include "dem_pair.h"
#include "mb/world_internal.h"

static const td_material glass = {2500, 5e6, 0.3};  /* the peer case's spheres */

static td_particles *make_system(td_vec3 lo, td_vec3 hi, bool px, bool py, double e, double mu, td_vec3 g)
{
    td_particles_spec s = td_particles_spec_default();
    s.lo = lo;
    s.hi = hi;
    s.periodic_x = px;
    s.periodic_y = py;
    s.gravity = g;
    s.chunk = 256;  /* clouds of a few hundred particles still have pairs between chunks */
    td_particles *ps = particles_create(&s);
    int m = particles_add_material(ps, &glass);
    td_error err = {0};
    assert_int_equal(particles_set_pair(ps, m, m, &(td_dem_pair_spec){.restitution = e, .friction = mu}, &err), TD_OK);
    return ps;
}

static int32_t add(td_particles *ps, td_vec3 x, td_vec3 v, td_vec3 w, double r)
{
    td_error err = {0};
    td_particle_spec p = {.position = x, .velocity = v, .angular_velocity = w, .radius = r, .material = 0};
    int32_t t = particles_add(ps, &p, &err);
    assert_true(t >= 0);
    return t;
}

/* A random dense cloud: radii 2-2.5 mm, many overlaps, random velocities and spins. */
static td_particles *make_cloud(int n, uint64_t seed, bool floor)
{
    td_particles *ps = make_system(v3(0, 0, 0), v3(0.03, 0.03, 0.1), true, true, 0.5, 0.5, v3(0, 0, -9.81));
    td_rng r = td_rng_seed(seed);
    for (int i = 0; i < n; ++i) {
        double x = td_rng_uniform(&r, 0, 0.03), y = td_rng_uniform(&r, 0, 0.03), z = td_rng_uniform(&r, 0.002, 0.02);
        double vx = td_rng_uniform(&r, -0.1, 0.1), vy = td_rng_uniform(&r, -0.1, 0.1), vz = td_rng_uniform(&r, -0.1, 0.1);
        double wx = td_rng_uniform(&r, -10, 10), wy = td_rng_uniform(&r, -10, 10), wz = td_rng_uniform(&r, -10, 10);
        double rad = td_rng_uniform(&r, 2e-3, 2.5e-3);
        add(ps, v3(x, y, z), v3(vx, vy, vz), v3(wx, wy, wz), rad);
    }
    if (floor) {
        td_error err = {0};
        assert_int_equal(dem_add_plane(ps, v3(0, 0, 0), v3(0, 0, 1), 0, &err), 0);
    }
    return ps;
}

static td_hertz_params glass_params(double e, double mu)
{
    td_hertz_params p = {.restitution = e, .friction = mu};
    hertz_resolve(&p, &glass, &glass);
    return p;
}

/* The pair kernel is hertz_mindlin_force on the pair's kinematics: rebuild the contact input by hand
   from the two bodies' states and compare force, torque term and history to rounding. */
static void test_pair_kernel_matches_hertz_mindlin(void **state)
{
    (void)state;
    td_rng r = td_rng_seed(21);
    td_hertz_params law = glass_params(0.5, 0.5);
    for (int it = 0; it < 2000; ++it) {
        double x[2], y[2], z[2], vx[2], vy[2], vz[2], wx[2], wy[2], wz[2], rad[2], im[2];
        int32_t mat[2] = {0, 0}, start[2] = {0, 1}, pj[1] = {1};
        for (int k = 0; k < 2; ++k) {
            rad[k] = td_rng_uniform(&r, 1e-3, 3e-3);
            x[k] = td_rng_uniform(&r, -2e-3, 2e-3), y[k] = td_rng_uniform(&r, -2e-3, 2e-3), z[k] = td_rng_uniform(&r, -2e-3, 2e-3);
            vx[k] = td_rng_uniform(&r, -1, 1), vy[k] = td_rng_uniform(&r, -1, 1), vz[k] = td_rng_uniform(&r, -1, 1);
            wx[k] = td_rng_uniform(&r, -50, 50), wy[k] = td_rng_uniform(&r, -50, 50), wz[k] = td_rng_uniform(&r, -50, 50);
            im[k] = 1.0 / (2500 * 4.0 / 3.0 * TD_PI * rad[k] * rad[k] * rad[k]);
        }
        double h0[3] = {td_rng_uniform(&r, -1e-4, 1e-4), td_rng_uniform(&r, -1e-4, 1e-4), td_rng_uniform(&r, -1e-4, 1e-4)};
        double h[3] = {h0[0], h0[1], h0[2]}, f[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
        uint8_t touch = 1;
        td_dem_pair_coef coef = dem_pair_coef(&law);
        td_dem_pair_arrays a = {.x = x, .y = y, .z = z, .vx = vx, .vy = vy, .vz = vz, .wx = wx, .wy = wy, .wz = wz,
                                .radius = rad, .inv_mass = im, .material = mat, .pair_start = start, .pair_j = pj,
                                .history = h, .force = f, .touch = &touch, .coef = &coef, .law_stride = 1,
                                .count = 2, .dt = 1e-5};
        int in_contact = dem_pair_force_one(&a, 0, 1, 0, f);

        td_vec3 d = v3(x[1] - x[0], y[1] - y[0], z[1] - z[0]);
        double dist = v3_len(d);
        if (dist >= rad[0] + rad[1]) {
            assert_int_equal(in_contact, 0);
            assert_true(h[0] == 0.0 && h[1] == 0.0 && h[2] == 0.0 && f[0] == 0.0);
            continue;
        }
        assert_int_equal(in_contact, 1);
        td_vec3 n = v3_scale(d, 1.0 / dist);
        /* material points: centre + w x (arm to the contact point at r along -/+ n) */
        td_vec3 va = v3_add(v3(vx[0], vy[0], vz[0]), v3_cross(v3(wx[0], wy[0], wz[0]), v3_scale(n, rad[0])));
        td_vec3 vb = v3_add(v3(vx[1], vy[1], vz[1]), v3_cross(v3(wx[1], wy[1], wz[1]), v3_scale(n, -rad[1])));
        td_contact_input in = {.depth = rad[0] + rad[1] - dist, .normal = n, .v_rel = v3_sub(vb, va), .dt = 1e-5};
        in.depth_rate = -v3_dot(in.v_rel, n);
        in.m_eff = 1.0 / (im[0] + im[1]);
        in.r_eff = rad[0] * rad[1] / (rad[0] + rad[1]);
        double hr[3] = {h0[0], h0[1], h0[2]};
        td_contact_output out;
        hertz_mindlin_force(&law, &in, hr, &out);
        double fs = v3_len(out.force) + 1e-30;
        assert_close(f[0], out.force.x, 0, 1e-11 * fs);
        assert_close(f[1], out.force.y, 0, 1e-11 * fs);
        assert_close(f[2], out.force.z, 0, 1e-11 * fs);
        td_vec3 c = v3_cross(n, out.force);
        assert_close(f[3], c.x, 0, 1e-11 * fs);
        assert_close(f[4], c.y, 0, 1e-11 * fs);
        assert_close(f[5], c.z, 0, 1e-11 * fs);
        for (int k = 0; k < 3; ++k) assert_close(h[k], hr[k], 0, 1e-11 * (fabs(hr[0]) + fabs(hr[1]) + fabs(hr[2]) + 1e-20));
    }
}

/* One force evaluation on a dense periodic cloud against an O(N^2) loop over tags. */
static void test_forces_match_brute_force(void **state)
{
    (void)state;
    int n = 300;
    td_particles *ps = make_cloud(n, 5, false);
    dem_forces(ps);
    assert_true(ps->contacts > n / 2);
    td_hertz_params law = glass_params(0.5, 0.5);
    td_particle_state *s = calloc((size_t)n, sizeof *s);
    for (int t = 0; t < n; ++t) assert_true(particles_get(ps, t, &s[t]));
    td_vec3 *f = calloc((size_t)n, sizeof *f), *tq = calloc((size_t)n, sizeof *tq);
    double L = 0.03;
    for (int a = 0; a < n; ++a)
        for (int b = a + 1; b < n; ++b) {
            td_vec3 d = v3_sub(s[b].position, s[a].position);
            d.x -= L * round(d.x / L);
            d.y -= L * round(d.y / L);
            double dist = v3_len(d);
            if (dist >= s[a].radius + s[b].radius) continue;
            td_vec3 nn = v3_scale(d, 1.0 / dist);
            td_vec3 va = v3_add(s[a].velocity, v3_cross(s[a].angular_velocity, v3_scale(nn, s[a].radius)));
            td_vec3 vb = v3_add(s[b].velocity, v3_cross(s[b].angular_velocity, v3_scale(nn, -s[b].radius)));
            td_contact_input in = {.depth = s[a].radius + s[b].radius - dist, .normal = nn, .v_rel = v3_sub(vb, va), .dt = 1e-5};
            in.depth_rate = -v3_dot(in.v_rel, nn);
            in.m_eff = s[a].mass * s[b].mass / (s[a].mass + s[b].mass);
            in.r_eff = s[a].radius * s[b].radius / (s[a].radius + s[b].radius);
            double h[3] = {0, 0, 0};
            td_contact_output out;
            hertz_mindlin_force(&law, &in, h, &out);
            f[b] = v3_add(f[b], out.force);
            f[a] = v3_sub(f[a], out.force);
            /* torque of F_b at -r_b n about b, and of -F_b at +r_a n about a */
            tq[b] = v3_add(tq[b], v3_cross(v3_scale(nn, -s[b].radius), out.force));
            tq[a] = v3_add(tq[a], v3_cross(v3_scale(nn, s[a].radius), v3_neg(out.force)));
        }
    td_vec3 total = v3_zero();
    for (int t = 0; t < n; ++t) {
        double scale = v3_len(f[t]) + 1e-6;
        assert_close(s[t].force.x, f[t].x, 0, 1e-9 * scale);
        assert_close(s[t].force.y, f[t].y, 0, 1e-9 * scale);
        assert_close(s[t].force.z, f[t].z, 0, 1e-9 * scale);
        double ts = v3_len(tq[t]) + 1e-9;
        assert_close(s[t].torque.x, tq[t].x, 0, 1e-9 * ts);
        assert_close(s[t].torque.y, tq[t].y, 0, 1e-9 * ts);
        assert_close(s[t].torque.z, tq[t].z, 0, 1e-9 * ts);
        total = v3_add(total, s[t].force);
    }
    assert_close(v3_len(total), 0, 0, 1e-9);  /* Newton's third law over the whole system */
    free(s);
    free(f);
    free(tq);
    particles_destroy(ps);
}

/* Two equal spheres, e = 1, head-on: the rebound speed equals the impact speed and the contact
   lasts the Hertz time t_c = 2.868 (m*^2 / (R* Y*^2 v))^(1/5) (Johnson, Contact Mechanics, 11.24). */
static void test_elastic_impact_hertz_time(void **state)
{
    (void)state;
    double r = 2.5e-3, v = 0.5;  /* each sphere at v/2: relative speed v */
    td_particles *ps = make_system(v3(-0.1, -0.1, -0.1), v3(0.1, 0.1, 0.1), false, false, 1.0, 0.5, v3_zero());
    ps->spec.dt = 2e-7;
    int32_t a = add(ps, v3(-r - 1e-5, 0, 0), v3(0.5 * v, 0, 0), v3_zero(), r);
    int32_t b = add(ps, v3(r + 1e-5, 0, 0), v3(-0.5 * v, 0, 0), v3_zero(), r);
    int steps_in_contact = 0;
    td_error err = {0};
    for (int k = 0; k < 6000; ++k) {  /* 1.2 ms: the contact lasts about 0.77 ms */
        assert_int_equal(dem_step(ps, 1, &err), TD_OK);
        steps_in_contact += particles_contact_count(ps);
    }
    td_particle_state sa, sb;
    particles_get(ps, a, &sa);
    particles_get(ps, b, &sb);
    assert_close(sb.velocity.x - sa.velocity.x, v, 1e-3, 0);
    double m = 2500 * 4.0 / 3.0 * TD_PI * r * r * r, me = 0.5 * m, re = 0.5 * r;
    double Y = 1.0 / (2 * (1 - 0.09) / 5e6);
    double tc = 2.868 * pow(me * me / (re * Y * Y * v), 0.2);
    assert_close(steps_in_contact * 2e-7, tc, 0.01, 0);  /* 2.868 is given to 3 digits */
    particles_destroy(ps);
}

/* A sphere at rest on a floor: the wall carries m g, the overlap is the static Hertz depth
   d = (3 m g / (4 Y* sqrt(R)))^(2/3), and the reaction torque is nil. */
static void test_sphere_rests_on_floor(void **state)
{
    (void)state;
    double r = 2.5e-3, g = 9.81;
    td_particles *ps = make_system(v3(-0.1, -0.1, -0.1), v3(0.1, 0.1, 0.1), false, false, 0.5, 0.5, v3(0, 0, -g));
    td_error err = {0};
    int w = dem_add_plane(ps, v3(0, 0, 0), v3(0, 0, 1), 0, &err);
    int32_t t = add(ps, v3(0, 0, r), v3_zero(), v3_zero(), r);
    assert_int_equal(dem_step(ps, 20000, &err), TD_OK);  /* 0.2 s: many damped periods */
    td_particle_state s;
    particles_get(ps, t, &s);
    double Y = 1.0 / (2 * (1 - 0.09) / 5e6);
    double depth = pow(3 * s.mass * g / (4 * Y * sqrt(r)), 2.0 / 3.0);
    assert_close(r - s.position.z, depth, 1e-6, 0);
    assert_close(dem_wall_force(ps, w).z, -s.mass * g, 1e-6, 0);
    assert_close(dem_wall_force(ps, w).x, 0, 0, 1e-15);
    assert_close(v3_len(dem_wall_torque(ps, w)), 0, 0, 1e-15);
    assert_int_equal(particles_wall_contact_count(ps), 1);
    particles_destroy(ps);
}

/* A sphere launched sliding without spin on a frictional floor ends rolling at 5/7 of its speed,
   after t = 2 v0 / (7 mu g) (angular momentum about the contact point is conserved). */
static void test_sliding_sphere_rolls_at_five_sevenths(void **state)
{
    (void)state;
    double r = 2.5e-3, g = 9.81, v0 = 0.1, mu = 0.5;
    td_particles *ps = make_system(v3(-1, -1, -1), v3(1, 1, 1), false, false, 0.5, mu, v3(0, 0, -g));
    td_error err = {0};
    dem_add_plane(ps, v3(0, 0, 0), v3(0, 0, 1), 0, &err);
    double m = 2500 * 4.0 / 3.0 * TD_PI * r * r * r, Y = 1.0 / (2 * (1 - 0.09) / 5e6);
    double depth = pow(3 * m * g / (4 * Y * sqrt(r)), 2.0 / 3.0);
    int32_t t = add(ps, v3(0, 0, r - depth), v3(v0, 0, 0), v3_zero(), r);
    double t_slip = 2 * v0 / (7 * mu * g);
    assert_int_equal(dem_step(ps, (int)(3 * t_slip / 1e-5), &err), TD_OK);
    td_particle_state s;
    particles_get(ps, t, &s);
    assert_close(s.velocity.x, 5.0 / 7.0 * v0, 0.01, 0);
    assert_close(s.angular_velocity.y, 5.0 / 7.0 * v0 / r, 0.01, 0);  /* rolling: w = v / r */
    particles_destroy(ps);
}

/* A pair straddling a periodic boundary feels the same force as the same pair inside the box. */
static void test_periodic_pair_across_boundary(void **state)
{
    (void)state;
    double r = 2.5e-3;
    td_vec3 lo = v3(0, 0, 0), hi = v3(0.03, 0.03, 0.03);
    td_particles *a = make_system(lo, hi, true, true, 0.5, 0.5, v3_zero());
    td_particles *b = make_system(lo, hi, true, true, 0.5, 0.5, v3_zero());
    add(a, v3(0.001, 0.029, 0.01), v3(0.1, 0, 0), v3(0, 0, 3), r);        /* across x and y */
    add(a, v3(0.03 - 0.003, 0.001, 0.0105), v3(-0.1, 0, 0), v3(1, 0, 0), r);
    add(b, v3(0.016, 0.014, 0.01), v3(0.1, 0, 0), v3(0, 0, 3), r);
    add(b, v3(0.015 - 0.003, 0.016, 0.0105), v3(-0.1, 0, 0), v3(1, 0, 0), r);
    dem_forces(a);
    dem_forces(b);
    assert_int_equal(particles_contact_count(a), 1);
    for (int t = 0; t < 2; ++t) {
        td_particle_state sa, sb;
        particles_get(a, t, &sa);
        particles_get(b, t, &sb);
        double s = v3_len(sb.force);
        assert_true(s > 0.0);
        assert_close(sa.force.x, sb.force.x, 0, 1e-9 * s);
        assert_close(sa.force.y, sb.force.y, 0, 1e-9 * s);
        assert_close(sa.force.z, sb.force.z, 0, 1e-9 * s);
        assert_close(sa.torque.z, sb.torque.z, 0, 1e-9 * s * r);
    }
    particles_destroy(a);
    particles_destroy(b);
}

/* A sphere at rest on the top face of a box (turned about z, off its centre) and on the top of a
   horizontal cylinder: each wall carries m g, and the box feels the torque of m g at the lever. */
static void test_sphere_rests_on_box_and_cylinder(void **state)
{
    (void)state;
    double r = 2.5e-3, g = 9.81;
    for (int kind = 0; kind < 2; ++kind) {
        td_particles *ps = make_system(v3(-0.1, -0.1, -0.1), v3(0.1, 0.1, 0.1), false, false, 0.5, 0.5, v3(0, 0, -g));
        td_error err = {0};
        td_vec3 c = v3(0.01, -0.02, -0.03);
        td_quat q = kind == 0 ? quat_from_axis_angle(v3(0, 0, 1), 0.7) : quat_from_axis_angle(v3(1, 0, 0), 0.5 * TD_PI);
        int w = kind == 0 ? dem_add_box(ps, c, q, v3(0.02, 0.01, 0.03), 0, &err)
                          : dem_add_cylinder(ps, c, q, 0.03, 0.02, 0, &err);
        assert_int_equal(w, 0);
        double dx = kind == 0 ? 0.004 : 0.0;  /* on the box: 4 mm off the centre along x */
        int32_t t = add(ps, v3(c.x + dx, c.y, c.z + 0.03 + r), v3_zero(), v3_zero(), r);
        assert_int_equal(dem_step(ps, 20000, &err), TD_OK);
        td_particle_state s;
        particles_get(ps, t, &s);
        double mg = s.mass * g;
        assert_close(dem_wall_force(ps, w).z, -mg, 1e-6, 0);
        assert_close(hypot(dem_wall_force(ps, w).x, dem_wall_force(ps, w).y), 0, 0, 1e-9 * mg);
        assert_close(s.position.x, c.x + dx, 0, 1e-9);  /* rests where it was put: the top is level */
        if (kind == 0) assert_close(dem_wall_torque(ps, w).y, dx * mg, 1e-4, 0);
        particles_destroy(ps);
    }
}

/* A sphere set down at rest on a belt (a plane moving at u along x) ends rolling at 2 u / 7
   (angular momentum about the contact point is conserved from the start). */
static void test_sphere_on_moving_belt_reaches_two_sevenths(void **state)
{
    (void)state;
    double r = 2.5e-3, g = 9.81, u = 0.1;
    td_particles *ps = make_system(v3(-1, -1, -1), v3(1, 1, 1), false, false, 0.5, 0.5, v3(0, 0, -g));
    td_error err = {0};
    int w = dem_add_plane(ps, v3(0, 0, 0), v3(0, 0, 1), 0, &err);
    dem_set_wall_motion(ps, w, v3(0, 0, 0), v3(u, 0, 0), v3_zero());  /* the plane slides in itself */
    double m = 2500 * 4.0 / 3.0 * TD_PI * r * r * r, Y = 1.0 / (2 * (1 - 0.09) / 5e6);
    double depth = pow(3 * m * g / (4 * Y * sqrt(r)), 2.0 / 3.0);
    int32_t t = add(ps, v3(0, 0, r - depth), v3_zero(), v3_zero(), r);
    assert_int_equal(dem_step(ps, 3000, &err), TD_OK);
    td_particle_state s;
    particles_get(ps, t, &s);
    assert_close(s.velocity.x, 2.0 / 7.0 * u, 0.01, 0);
    assert_close(s.angular_velocity.y, -5.0 / 7.0 * u / r, 0.01, 0);  /* contact point moves with the belt */
    particles_destroy(ps);
}

/* A particle thrown at a plane wall carried by a free body of the world (world_step's DEM hook):
   the body receives the reaction, so the total momentum is conserved through the impact, and the
   wall follows the body. */
static void test_world_wall_on_body_conserves_momentum(void **state)
{
    (void)state;
    double r = 2.5e-3, v0 = -0.2, m = 2500 * 4.0 / 3.0 * TD_PI * r * r * r, M = 10 * m;
    td_world_spec ws = td_world_spec_default();
    ws.dt = 1e-5;
    ws.gravity = v3_zero();
    td_world *w = world_create(&ws);
    td_body_spec bs = td_body_spec_default();
    snprintf(bs.name, sizeof bs.name, "plate");
    bs.mass = M;
    bs.inertia = m3_diag(v3(1e-3, 1e-3, 1e-3));
    td_body_id b = world_add_body(w, &bs);
    td_error err = {0};
    assert_int_equal(world_finalize(w, &err), TD_OK);
    td_particles *ps = make_system(v3(-0.1, -0.1, -0.1), v3(0.1, 0.1, 0.1), false, false, 0.5, 0.5, v3_zero());
    dem_world_set_particles(w, ps);
    int wall = dem_add_plane(ps, v3(0.001, 0, 0), v3(1, 0, 0), 0, &err);
    dem_attach_wall(w, wall, b.index);
    int32_t t = add(ps, v3(0.001 + r + 1e-4, 0, 0), v3(v0, 0, 0), v3_zero(), r);
    for (int k = 0; k < 3000; ++k) assert_int_equal(world_step(w, &err), TD_OK);
    td_particle_state s;
    particles_get(ps, t, &s);
    double V = world_body_velocity(w, b).x;
    assert_true(s.velocity.x > 0.0 && V < 0.0);  /* bounced, and pushed the plate */
    assert_close(M * V + s.mass * s.velocity.x, s.mass * v0, 1e-9, 0);
    /* placed at the body's pose when the step's forces were computed, before the body moved */
    assert_close(ps->walls[wall].geom.origin.x, world_body_pose(w, b).p.x - V * ws.dt + 0.001, 0, 1e-15);
    world_destroy(w);  /* owns the particles */
}

/* In a world the particles move in the DEM stage (the fused step) unless profile_kernels asks for
   the separate kernels, which move them in the integration stage: a cloud on a floor that is a
   free body, 300 world steps each way, 2 threads: the same bytes for every particle and the body. */
static void test_world_fused_step_same_bits_as_separate_kernels(void **state)
{
    (void)state;
    td_particle_state *s[2];
    td_vec3 v[2];
    for (int k = 0; k < 2; ++k) {
        td_world_spec ws = td_world_spec_default();
        ws.dt = 1e-5;
        ws.gravity = v3(0, 0, -9.81);
        ws.threads = 2;
        td_world *w = world_create(&ws);
        td_body_spec bs = td_body_spec_default();
        snprintf(bs.name, sizeof bs.name, "floor");
        bs.mass = 0.5;
        bs.inertia = m3_diag(v3(1e-3, 1e-3, 1e-3));
        td_body_id b = world_add_body(w, &bs);
        td_error err = {0};
        assert_int_equal(world_finalize(w, &err), TD_OK);
        td_particles *ps = make_cloud(400, 21, true);
        ps->profile_kernels = k == 1;
        dem_world_set_particles(w, ps);
        dem_attach_wall(w, 0, b.index);
        for (int t = 0; t < 300; ++t) assert_int_equal(world_step(w, &err), TD_OK);
        assert_true(ps->contacts > 100 && ps->wall_contacts > 0);
        s[k] = calloc(400, sizeof *s[k]);
        for (int t = 0; t < 400; ++t) particles_get(ps, t, &s[k][t]);
        v[k] = world_body_velocity(w, b);
        world_destroy(w);
    }
    assert_memory_equal(s[0], s[1], 400 * sizeof *s[0]);
    assert_memory_equal(&v[0], &v[1], sizeof v[0]);
    assert_true(v[0].z < 0.0);  /* the floor falls, pushed by the grains on it and by gravity */
    for (int k = 0; k < 2; ++k) free(s[k]);
#ifdef _OPENMP
    omp_set_num_threads(1);
#endif
}

/* Steps in calls of rebuild_every steps (0: one call), a rebuild forced before each: all but the
   last step of a call keep the forces in the fused step's chunk buffers, the last in fx .. tz. */
static void run_cloud(td_particles *ps, int steps, int rebuild_every)
{
    td_error err = {0};
    for (int k = 0; k < steps;) {
        int n = rebuild_every > 0 && rebuild_every < steps - k ? rebuild_every : steps - k;
        if (rebuild_every > 0) ps->needs_rebuild = true;
        assert_int_equal(dem_step(ps, n, &err), TD_OK);
        k += n;
    }
}

/* Forcing a rebuild (re-sort, new list) every few steps changes only the order of the sums, so the
   tangential springs must come back by tag pair: the states stay equal to rounding. Dropping the
   history would change the forces at first order (the springs hold ~mu F_n). */
static void test_history_survives_rebuilds(void **state)
{
    (void)state;
    td_particles *a = make_cloud(200, 9, true), *b = make_cloud(200, 9, true);
    run_cloud(a, 300, 0);
    run_cloud(b, 300, 3);
    assert_true(b->rebuilds > 90);
    double worst = 0.0;
    for (int t = 0; t < 200; ++t) {
        td_particle_state sa, sb;
        particles_get(a, t, &sa);
        particles_get(b, t, &sb);
        worst = fmax(worst, v3_len(v3_sub(sa.velocity, sb.velocity)));
        worst = fmax(worst, 1e-3 * v3_len(v3_sub(sa.angular_velocity, sb.angular_velocity)));
    }
    assert_close(worst, 0, 0, 1e-9);  /* m/s; the cloud moves at ~0.1 m/s */
    particles_destroy(a);
    particles_destroy(b);
}

/* The batched pair kernel (hertz_only) is the per-pair kernel operation for operation: on a dense
   cloud after 60 steps (springs built up, some sliding, some contacts just ended), one force pass
   by each gives the same bytes in every slot, spring, touch flag, force and torque; the batched
   kernel with the coefficients gathered per pair and with them as loop constants alike. */
static uint64_t batched_pair_kernel_same_bits(int cap)
{
    td_particles *ps = make_cloud(400, 5, true);
    run_cloud(ps, 60, 0);
    for (int m = 0; m < TD_DEM_MATERIAL_MAX * TD_DEM_MATERIAL_MAX; ++m) ps->coef[m].hertz.cap = cap;
    int n = ps->count;
    int64_t np = ps->pair_count;
    assert_true(ps->contacts > n);  /* dense: more than one contact per particle */
    int64_t ns = ps->cross_count;
    assert_true(ns > 0 && ns < np);  /* pairs within and between chunks */
    double *h[3], *f[3], *ft[3];
    uint8_t *touch[3];
    int touching[3];
    for (int k = 0; k < 3; ++k) {
        h[k] = malloc((size_t)np * 3 * sizeof(double));
        f[k] = malloc((size_t)ns * 6 * sizeof(double));
        ft[k] = calloc((size_t)n * 6, sizeof(double));
        touch[k] = malloc((size_t)np);
        memcpy(h[k], ps->pair_history, (size_t)np * 3 * sizeof(double));
        memcpy(f[k], ps->pair_force, (size_t)ns * 6 * sizeof(double));
        memcpy(touch[k], ps->pair_touch, (size_t)np);
        td_dem_pair_arrays a = {
            .x = ps->x, .y = ps->y, .z = ps->z, .vx = ps->vx, .vy = ps->vy, .vz = ps->vz, .wx = ps->wx,
            .wy = ps->wy, .wz = ps->wz, .radius = ps->radius, .inv_mass = ps->inv_mass, .material = ps->material,
            .pair_start = ps->pair_start, .pair_j = ps->pair_j, .history = h[k], .force = f[k], .slot = ps->pair_slot,
            .touch = touch[k],
            .fx = ft[k], .fy = ft[k] + n, .fz = ft[k] + 2 * n, .tx = ft[k] + 3 * n, .ty = ft[k] + 4 * n,
            .tz = ft[k] + 5 * n, .coef = ps->coef, .law_stride = TD_DEM_MATERIAL_MAX, .count = n,
            .chunk = particles_chunk(ps), .period_x = 0.03, .period_y = 0.03, .dt = ps->spec.dt, .hertz_only = k > 0,
            .one_material = k == 2,  /* the coefficients as loop constants, or gathered per pair */
        };
        /* row ranges cut unevenly within each chunk, so that batches are cut at other places than
           in dem_step (a range never spans two chunks) */
        touching[k] = 0;
        for (int c0 = 0; c0 < n; c0 += a.chunk) {
            int c1 = c0 + a.chunk < n ? c0 + a.chunk : n, cut = c0 + 37 < c1 ? c0 + 37 : c1;
            touching[k] += dem_pair_forces_rows(&a, c0, cut) + dem_pair_forces_rows(&a, cut, c1);
        }
    }
    assert_true(touching[0] > n);
    for (int k = 1; k < 3; ++k) {
        assert_int_equal(touching[0], touching[k]);
        assert_memory_equal(h[0], h[k], (size_t)np * 3 * sizeof(double));
        assert_memory_equal(f[0], f[k], (size_t)ns * 6 * sizeof(double));
        assert_memory_equal(touch[0], touch[k], (size_t)np);
        assert_memory_equal(ft[0], ft[k], (size_t)n * 6 * sizeof(double));
    }
    uint64_t hash = 1469598103934665603ull;  /* FNV-1a of the per-pair kernel's forces, torques and springs */
    for (size_t b = 0; b < (size_t)n * 6 * sizeof(double); ++b) hash = (hash ^ ((const uint8_t *)ft[0])[b]) * 1099511628211ull;
    for (size_t b = 0; b < (size_t)np * 3 * sizeof(double); ++b) hash = (hash ^ ((const uint8_t *)h[0])[b]) * 1099511628211ull;
    for (int k = 0; k < 3; ++k) free(h[k]), free(f[k]), free(ft[k]), free(touch[k]);
    particles_destroy(ps);
    return hash;
}

/* ... for each of the three tangential caps (tangential_history.h): they differ only in sliding
   contacts, which the cloud has */
static void test_batched_pair_kernel_same_bits(void **state)
{
    (void)state;
    uint64_t coulomb = batched_pair_kernel_same_bits(TD_TANGENTIAL_CAP_COULOMB);
    uint64_t liggghts = batched_pair_kernel_same_bits(TD_TANGENTIAL_CAP_LIGGGHTS);
    uint64_t lammps = batched_pair_kernel_same_bits(TD_TANGENTIAL_CAP_LAMMPS);
    /* the caps did differ here (some contacts slide), so each cap's branch was compared */
    assert_true(coulomb != liggghts && coulomb != lammps && liggghts != lammps);
}

/* The fused pass moves a particle as soon as the rows that pair with it are done, and defers those
   whose first row lies in an earlier chunk that is not done yet (another thread may be running
   it): on a bed of 4 chunks, 1 and 2 threads must still give the same bytes; and so must a partner
   ring too short for a plane of cells (64 entries: many partners are gathered instead), the
   separate kernels, and steps that each keep their forces in fx .. tz (one dem_step call per step:
   the deferred particles then have no saved sums). */
static void test_fused_pass_halo_bit_identical(void **state)
{
    (void)state;
    enum { K = 12, N = K * K * K };
    td_particle_state *s[4];
    for (int k = 0; k < 4; ++k) {
        double a = 4.8e-3, L = K * a;  /* 2.5 mm spheres 0.2 mm apart: a dense, touching lattice */
        td_particles *ps = make_system(v3(0, 0, 0), v3(L, L, 0.1), true, true, 0.5, 0.5, v3(0, 0, -9.81));
        td_rng r = td_rng_seed(3);
        for (int i = 0; i < N; ++i) {
            td_vec3 x = v3((i % K + 0.5) * a + td_rng_uniform(&r, -2e-4, 2e-4), (i / K % K + 0.5) * a + td_rng_uniform(&r, -2e-4, 2e-4),
                           (i / (K * K) + 0.5) * a + td_rng_uniform(&r, -2e-4, 2e-4));
            add(ps, x, v3(td_rng_uniform(&r, -0.05, 0.05), 0, 0), v3(0, td_rng_uniform(&r, -5, 5), 0), 2.5e-3);
        }
        td_error err = {0};
        assert_int_equal(dem_add_plane(ps, v3(0, 0, 0), v3(0, 0, 1), 0, &err), 0);
        ps->spec.threads = k == 0 ? 1 : 2;
        ps->spec.ring = k == 1 ? 64 : 0;
        ps->profile_kernels = k == 2;
        ps->spec.chunk = 512;  /* a plane of cells is 144 particles */
        if (k == 3) {
            for (int q = 0; q < 40; ++q) assert_int_equal(dem_step(ps, 1, &err), TD_OK);
        } else {
            run_cloud(ps, 40, 0);
        }
        /* 4 chunks of 512: many particles must wait for the chunk before theirs (and some, the
           wrap-around partners, for chunk 0), most need not */
        int chunk = particles_chunk(ps), late = 0;
        for (int i = 0; i < N; ++i) late += ps->pair_first[i] / chunk < i / chunk;
        assert_true(late > N / 10 && late < N / 2);
        assert_true(ps->contacts > N);
        s[k] = calloc(N, sizeof *s[k]);
        for (int t = 0; t < N; ++t) particles_get(ps, t, &s[k][t]);
        particles_destroy(ps);
    }
    assert_memory_equal(s[0], s[1], N * sizeof *s[0]);
    assert_memory_equal(s[0], s[2], N * sizeof *s[0]);
    assert_memory_equal(s[0], s[3], N * sizeof *s[0]);
    for (int k = 0; k < 4; ++k) free(s[k]);
#ifdef _OPENMP
    omp_set_num_threads(1);
#endif
}

/* The same case on 1 and 2 threads, and by the separate kernels (--profile) on 2 threads instead
   of the fused step: every byte of the final state by tag; once with the plain law (the batched
   kernel), once with rolling resistance and its dashpot (the per-pair path). */
static void test_one_and_two_threads_bit_identical(void **state)
{
    (void)state;
    td_particle_state *s[3];
    for (int k = 0; k < 6; ++k) {
        if (k == 3) {  /* again with rolling resistance and its dashpot: the per-pair path, couples in slots */
            assert_memory_equal(s[0], s[1], 400 * sizeof *s[0]);
            assert_memory_equal(s[0], s[2], 400 * sizeof *s[0]);
            for (int q = 0; q < 3; ++q) free(s[q]);
        }
        td_particles *ps = make_cloud(400, 17, true);
        if (k >= 3) {
            td_error err = {0};
            td_dem_pair_spec pair = {.restitution = 0.5, .friction = 0.5, .rolling_friction = 0.1, .rolling_damping = 0.3};
            assert_int_equal(particles_set_pair(ps, 0, 0, &pair, &err), TD_OK);
        }
        ps->spec.threads = k % 3 == 0 ? 1 : 2;
        ps->profile_kernels = k % 3 == 2;
        run_cloud(ps, 200, 0);
        s[k % 3] = calloc(400, sizeof *s[k % 3]);
        for (int t = 0; t < 400; ++t) particles_get(ps, t, &s[k % 3][t]);
        assert_true(ps->rebuilds > 1);
        assert_true(ps->cross_count > 0);
        particles_destroy(ps);
    }
    assert_memory_equal(s[0], s[1], 400 * sizeof *s[0]);
    assert_memory_equal(s[0], s[2], 400 * sizeof *s[0]);
    for (int k = 0; k < 3; ++k) free(s[k]);
#ifdef _OPENMP
    omp_set_num_threads(1);
#endif
}

int main(void)
{
#ifdef _OPENMP
    /* one thread but in the determinism test: thousands of tiny steps would otherwise spend their
       time in OpenMP barriers, worse still on a loaded machine */
    omp_set_num_threads(1);
#endif
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pair_kernel_matches_hertz_mindlin),
        cmocka_unit_test(test_forces_match_brute_force),
        cmocka_unit_test(test_elastic_impact_hertz_time),
        cmocka_unit_test(test_sphere_rests_on_floor),
        cmocka_unit_test(test_sliding_sphere_rolls_at_five_sevenths),
        cmocka_unit_test(test_periodic_pair_across_boundary),
        cmocka_unit_test(test_sphere_rests_on_box_and_cylinder),
        cmocka_unit_test(test_sphere_on_moving_belt_reaches_two_sevenths),
        cmocka_unit_test(test_world_wall_on_body_conserves_momentum),
        cmocka_unit_test(test_history_survives_rebuilds),
        cmocka_unit_test(test_batched_pair_kernel_same_bits),
        cmocka_unit_test(test_world_fused_step_same_bits_as_separate_kernels),
        cmocka_unit_test(test_one_and_two_threads_bit_identical),
        cmocka_unit_test(test_fused_pass_halo_bit_identical),
    };
    return cmocka_run_group_tests_name("dem", tests, NULL, NULL);
}

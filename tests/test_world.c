/* tests/test_world.c: the rigid-body world against closed-form mechanics. */
#include "test_util.h"

#include <string.h>

#include "law_hertz.h"
#include "mb/body.h"
#include "mb/law.h"
#include "mb/world.h"
#include "mb/world_internal.h"
#include "world_builders.h"

/* Symplectic Euler under constant gravity is exact to the discrete formula
   v_n = v0 - g n dt, z_n = z0 + v0 n dt - g dt^2 n (n + 1) / 2. */
static void test_free_fall_matches_discrete_formula(void **state)
{
    (void)state;
    double dt = 1e-3, g = 9.81;
    td_world *w = world_new_with(dt, v3(0, 0, -g), TD_INTEGRATOR_EXPLICIT);
    td_body_id b = add_body(w, "ball", TD_BODY_DYNAMIC, 2.0, v3(1, 1, 1), v3(0, 0, 10));
    w->state[b.index].v = v3(1.0, 0.0, 3.0);
    td_error err;
    td_error_clear(&err);
    assert_int_equal(world_finalize(w, &err), TD_OK);
    int n = 1000;
    for (int i = 0; i < n; ++i) assert_int_equal(world_step(w, &err), TD_OK);
    td_pose p = world_body_pose(w, b);
    assert_close(world_time(w), 1.0, 1e-15, 0);
    assert_close(world_body_velocity(w, b).z, 3.0 - g * n * dt, 1e-12, 1e-12);
    assert_close(p.p.z, 10.0 + 3.0 * n * dt - g * dt * dt * n * (n + 1) / 2.0, 1e-12, 1e-12);
    assert_close(p.p.x, 1.0 * n * dt, 1e-12, 0);
    world_destroy(w);
}

/* The implicit integrator under constant gravity: BDF2 is exact for the velocity (linear in t) and,
   after its backward-Euler first step (z_1 off by -g dt^2 / 2), carries that error as
   e_{n+1} = 4/3 e_n - 1/3 e_{n-1}, so z_n = z0 + v0 t - g t^2/2 - 3/4 g dt^2 (1 - 3^-n). */
static void test_implicit_free_fall_matches_bdf2_formula(void **state)
{
    (void)state;
    double dt = 1e-3, g = 9.81;
    td_world *w = world_new(dt, v3(0, 0, -g));
    td_body_id b = add_body(w, "ball", TD_BODY_DYNAMIC, 2.0, v3(1, 1, 1), v3(0, 0, 10));
    w->state[b.index].v = v3(1.0, 0.0, 3.0);
    td_error err;
    td_error_clear(&err);
    assert_int_equal(world_finalize(w, &err), TD_OK);
    int n = 1000;
    for (int i = 0; i < n; ++i) assert_int_equal(world_step(w, &err), TD_OK);
    td_pose p = world_body_pose(w, b);
    double t = n * dt;
    assert_close(world_body_velocity(w, b).z, 3.0 - g * t, 1e-12, 1e-12);
    assert_close(p.p.z, 10.0 + 3.0 * t - 0.5 * g * t * t - 0.75 * g * dt * dt * (1.0 - pow(3.0, -n)), 1e-12, 1e-12);
    assert_close(p.p.x, 1.0 * t, 1e-12, 0);
    world_destroy(w);
}

/* A torque-free rigid body spinning close to its intermediate axis tumbles (Dzhanibekov), yet its
   world angular momentum is a constant vector. The implicit gyroscopic step is first order and
   slightly dissipative: over 10 s with w*dt = 5e-4 the drift stays below 0.2 % (bound from the
   method's O(w dt) per-revolution error), and the kinetic energy may only decrease. */
static void test_torque_free_body_conserves_angular_momentum(void **state)
{
    (void)state;
    double dt = 1e-4;
    td_world *w = world_new_with(dt, v3_zero(), TD_INTEGRATOR_EXPLICIT);
    td_vec3 I = v3(1.0, 2.0, 3.0);
    td_body_id b = add_body(w, "tumbler", TD_BODY_DYNAMIC, 1.0, I, v3_zero());
    w->state[b.index].w = v3(0.05, 5.0, 0.05);
    td_error err;
    td_error_clear(&err);
    assert_int_equal(world_finalize(w, &err), TD_OK);
    td_mat3 Ib = m3_diag(I);
    td_vec3 L0 = m3_mul_v(Ib, w->state[b.index].w);
    double E0 = 0.5 * v3_dot(w->state[b.index].w, L0);
    bool flipped = false;
    double worst = 0.0;
    for (int i = 0; i < 100000; ++i) {
        assert_int_equal(world_step(w, &err), TD_OK);
        td_quat q = w->state[b.index].q;
        td_vec3 wb = quat_rotate_inv(q, w->state[b.index].w);
        if (wb.y < 0.0) flipped = true;
        td_vec3 L = quat_rotate(q, m3_mul_v(Ib, wb));
        double d = v3_len(v3_sub(L, L0)) / v3_len(L0);
        if (d > worst) worst = d;
        double E = 0.5 * v3_dot(wb, m3_mul_v(Ib, wb));
        assert_true(E <= E0 * (1.0 + 1e-12));
    }
    print_message("tumbling body: worst |L - L0| / |L0| = %.3g over 10 s\n", worst);
    assert_true(flipped); /* it really tumbled: the test exercises the gyroscopic term */
    assert_true(worst < 2e-3);
    world_destroy(w);
}

/* compute_mass on a compound: two solid spheres (r = 0.1 m, 1000 kg/m^3) at x = 1 and x = 2 of the
   body frame. Closed form: m = 2 m_s, centre at x = 1.5, I_xx = 2 (2/5 m_s r^2) and
   I_yy = I_zz = 2 (2/5 m_s r^2 + m_s 0.5^2) about it; the body origin moves to the centre. */
static void test_compute_mass_of_a_compound(void **state)
{
    (void)state;
    td_world *w = world_new(1e-3, v3_zero());
    td_material_spec mat = {"water", {1000.0, 1e6, 0.3}};
    int mi = world_add_material(w, &mat);
    td_body_spec b = td_body_spec_default();
    snprintf(b.name, sizeof b.name, "dumbbell");
    b.compute_mass = true;
    b.position = v3(10.0, 0.0, 0.0);
    b.orientation = quat_from_axis_angle(v3(0, 0, 1), 0.5 * TD_PI); /* body x along world y */
    td_body_id id = world_add_body(w, &b);
    double r = 0.1;
    for (int k = 1; k <= 2; ++k) {
        td_shape_spec sp = td_shape_spec_default(TD_SHAPE_SPHERE);
        sp.material = mi;
        sp.u.sphere.radius = r;
        sp.local.p = v3((double)k, 0.0, 0.0);
        world_add_shape(w, id, &sp);
    }
    td_error err;
    td_error_clear(&err);
    assert_int_equal(world_finalize(w, &err), TD_OK);
    double ms = 1000.0 * 4.0 / 3.0 * TD_PI * r * r * r;
    const td_body *body = &w->bodies[id.index];
    assert_close(body->mass, 2.0 * ms, 1e-12, 0);
    assert_close(body->inertia.m[0][0], 2.0 * 0.4 * ms * r * r, 1e-12, 0);
    assert_close(body->inertia.m[1][1], 2.0 * (0.4 * ms * r * r + ms * 0.25), 1e-12, 0);
    assert_close(body->inertia.m[2][2], 2.0 * (0.4 * ms * r * r + ms * 0.25), 1e-12, 0);
    assert_close(body->inertia.m[0][1], 0.0, 0, 1e-15);
    td_pose p = world_body_pose(w, id);
    assert_close(p.p.x, 10.0, 1e-15, 0);
    assert_close(p.p.y, 1.5, 1e-12, 0);
    assert_close(w->shapes[0].geom.local.p.x, -0.5, 1e-12, 0);
    world_destroy(w);
}

/* The implicit integrator takes the momentum form of the angular equation, L = I_w w, so a free
   body keeps L exactly but for Newton's tolerance, whatever the step; BDF2's O(dt^2) error shows
   in the orientation that turns I_w, so in the energy (not monotone: BDF2 is not symplectic).
   1. The method: with Newton converged far below the truncation error (tolerance 1e-10 m/s),
      |L - L0|/|L0| over 10 s is 1.3e-9 and 3.9e-9 at dt = 4e-4 and 1e-4 (bound 1e-8), and the
      energy error 1.0e-6 and 6.5e-8 (second order: quartering the step must gain at least 8x).
   2. The default tolerance: each step may leave a velocity error of the tolerance (angular: over
      the radius of gyration r = 1.41 m here), so L may drift by up to n 3 tol / r over n steps;
      with 1e5 steps that is the bound (measured well below it). */
static double tumble_worst_drift(double dt, double tolerance, double *energy_drift)
{
    td_world *w = world_new(dt, v3_zero());
    if (tolerance > 0.0) w->spec.implicit.tolerance = tolerance;
    td_vec3 I = v3(1.0, 2.0, 3.0);
    td_body_id b = add_body(w, "tumbler", TD_BODY_DYNAMIC, 1.0, I, v3_zero());
    w->state[b.index].w = v3(0.05, 5.0, 0.05);
    td_error err;
    td_error_clear(&err);
    assert_int_equal(world_finalize(w, &err), TD_OK);
    td_mat3 Ib = m3_diag(I);
    td_vec3 L0 = m3_mul_v(Ib, w->state[b.index].w);
    double E0 = 0.5 * v3_dot(w->state[b.index].w, L0), worst = 0.0, worst_e = 0.0;
    bool flipped = false;
    for (int i = 0; i < (int)(10.0 / dt + 0.5); ++i) {
        assert_int_equal(world_step(w, &err), TD_OK);
        td_quat q = w->state[b.index].q;
        td_vec3 wb = quat_rotate_inv(q, w->state[b.index].w);
        if (wb.y < 0.0) flipped = true;
        td_vec3 L = quat_rotate(q, m3_mul_v(Ib, wb));
        worst = fmax(worst, v3_len(v3_sub(L, L0)) / v3_len(L0));
        worst_e = fmax(worst_e, fabs(0.5 * v3_dot(wb, m3_mul_v(Ib, wb)) / E0 - 1.0));
    }
    assert_true(flipped);
    world_destroy(w);
    *energy_drift = worst_e;
    return worst;
}

static void test_implicit_torque_free_body_keeps_momentum_to_second_order(void **state)
{
    (void)state;
    double e_fine, e_coarse, e_default;
    double fine = tumble_worst_drift(1e-4, 1e-10, &e_fine), coarse = tumble_worst_drift(4e-4, 1e-10, &e_coarse);
    double with_default = tumble_worst_drift(1e-4, 0.0, &e_default);
    print_message("implicit tumbling body: |L - L0|/|L0| %.3g (dt 4e-4), %.3g (dt 1e-4); energy %.3g, %.3g; "
                  "at the default tolerance %.3g (energy %.3g)\n",
                  coarse, fine, e_coarse, e_fine, with_default, e_default);
    assert_true(fine < 1e-8 && coarse < 1e-8);
    assert_true(e_fine < 1e-6);
    assert_true(e_coarse / e_fine > 8.0);
    double tol = td_implicit_spec_default().tolerance, r = sqrt(2.0), L0 = sqrt(0.05 * 0.05 + 100.0 + 0.15 * 0.15);
    assert_true(with_default < 1e5 * 3.0 * tol / r / L0);
}

/* The loader's dt check refuses a step above the safe fraction of the critical time and says
   which contact limits it and what dt would be safe. */
static void test_dt_above_critical_is_refused_with_a_safe_value(void **state)
{
    (void)state;
    td_world *w = world_new_with(1e-4, v3(0, 0, -9.81), TD_INTEGRATOR_EXPLICIT);
    hertz_ball_over_floor(w, 0.5, 2.5e-3, 1e-9, v3(0, 0, 0.01));
    td_error err;
    td_error_clear(&err);
    assert_int_equal(world_finalize(w, &err), TD_ERR_INPUT);
    assert_non_null(strstr(err.msg, "dt: 0.0001 s is above the safe step"));
    assert_non_null(strstr(err.msg, "hertz_mindlin contact between 'floor' and 'ball'"));
    /* Rayleigh time of the peer material at R = 2.5 mm is 3.06e-4 s (LIGGGHTS reports the same);
       a ball against a flat has R* = R, so the safe step is 0.2 * 3.06e-4 = 6.12e-5 s */
    assert_non_null(strstr(err.msg, "critical time is 0.000306 s"));
    assert_non_null(strstr(err.msg, "use dt <= 6.12e-05 s"));
    world_destroy(w);
}

/* A prescribed body follows its STEP profile exactly and is not moved by forces: the explicit
   step moves it by its speed at the step's start, the implicit one ends at the speed at the
   step's end and moves it by the mean of the two (the trapezoid). */
static void prescribed_case(td_integrator integrator)
{
    double dt = 1e-3;
    td_world *w = world_new_with(dt, v3(0, 0, -9.81), integrator);
    td_body_spec b = td_body_spec_default();
    snprintf(b.name, sizeof b.name, "sprocket");
    b.kind = TD_BODY_PRESCRIBED;
    b.motion.has_angular = true;
    b.motion.axis = v3(0, 1, 0);
    b.motion.w_t0 = 0.1;
    b.motion.w_v0 = 0.0;
    b.motion.w_t1 = 0.5;
    b.motion.w_v1 = 2.0 * TD_PI;
    td_body_id id = world_add_body(w, &b);
    td_error err;
    td_error_clear(&err);
    assert_int_equal(world_finalize(w, &err), TD_OK);
    double angle = 0.0;
    bool is_implicit = integrator == TD_INTEGRATOR_IMPLICIT;
    for (int i = 0; i < 1000; ++i) {
        double t = world_time(w);
        assert_int_equal(world_step(w, &err), TD_OK);
        double w0 = td_step(t, 0.1, 0.0, 0.5, 2.0 * TD_PI), w1 = td_step(t + dt, 0.1, 0.0, 0.5, 2.0 * TD_PI);
        assert_close(world_body_angular_velocity(w, id).y, is_implicit ? w1 : w0, 1e-14, 1e-14);
        angle += dt * (is_implicit ? 0.5 * (w0 + w1) : w0);
    }
    td_pose p = world_body_pose(w, id);
    double a = quat_twist_angle(p.q, v3(0, 1, 0));
    double wrapped = fmod(angle + TD_PI, 2.0 * TD_PI) - TD_PI;
    assert_close(a, wrapped, 0, 1e-9);
    assert_close(p.p.z, 0.0, 0, 0); /* gravity does not move it */
    world_destroy(w);
}

static void test_prescribed_body_follows_step_profile(void **state)
{
    (void)state;
    prescribed_case(TD_INTEGRATOR_EXPLICIT);
    prescribed_case(TD_INTEGRATOR_IMPLICIT);
}

/* The planar lock keeps a body in the x-z plane even when pushed out of it. */
static void test_planar_lock_removes_out_of_plane_motion(void **state)
{
    (void)state;
    td_world_spec ws = td_world_spec_default();
    ws.dt = 1e-3;
    ws.gravity = v3(0.0, 3.0, -9.81); /* a y component the lock must remove */
    ws.planar = TD_PLANAR_XZ;
    td_world *w = world_create(&ws);
    td_body_id b = add_body(w, "chassis", TD_BODY_DYNAMIC, 10.0, v3(1, 2, 3), v3_zero());
    w->state[b.index].w = v3(1.0, 2.0, 3.0);
    td_error err;
    td_error_clear(&err);
    assert_int_equal(world_finalize(w, &err), TD_OK);
    for (int i = 0; i < 100; ++i) assert_int_equal(world_step(w, &err), TD_OK);
    assert_close(world_body_pose(w, b).p.y, 0.0, 0, 0);
    td_vec3 om = world_body_angular_velocity(w, b);
    assert_close(om.x, 0.0, 0, 0);
    assert_close(om.z, 0.0, 0, 0);
    assert_close(om.y, 2.0, 1e-12, 0); /* pitch spin about y stays, untouched by the lock */
    world_destroy(w);
}

/* A runtime blow-up is reported with the body's name and the time, not as a crash. */
static void test_non_finite_state_is_a_runtime_error(void **state)
{
    (void)state;
    td_world *w = world_new(1e-3, v3(0, 0, -9.81));
    td_body_id b = add_body(w, "roller", TD_BODY_DYNAMIC, 1.0, v3(1, 1, 1), v3_zero());
    td_error err;
    td_error_clear(&err);
    assert_int_equal(world_finalize(w, &err), TD_OK);
    assert_int_equal(world_step(w, &err), TD_OK);
    w->state[b.index].v.x = NAN;
    assert_int_equal(world_step(w, &err), TD_ERR_RUNTIME);
    assert_non_null(strstr(err.msg, "body 'roller' became non-finite"));
    assert_non_null(strstr(err.msg, "t = 0.001 s"));
    world_destroy(w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_free_fall_matches_discrete_formula),
        cmocka_unit_test(test_implicit_free_fall_matches_bdf2_formula),
        cmocka_unit_test(test_torque_free_body_conserves_angular_momentum),
        cmocka_unit_test(test_implicit_torque_free_body_keeps_momentum_to_second_order),
        cmocka_unit_test(test_compute_mass_of_a_compound),
        cmocka_unit_test(test_dt_above_critical_is_refused_with_a_safe_value),
        cmocka_unit_test(test_prescribed_body_follows_step_profile),
        cmocka_unit_test(test_planar_lock_removes_out_of_plane_motion),
        cmocka_unit_test(test_non_finite_state_is_a_runtime_error),
    };
    return cmocka_run_group_tests_name("world", tests, NULL, NULL);
}

/* tests/test_world_elements.c: force elements inside the world, against closed-form mechanics. */
#include "test_util.h"

#include <stdlib.h>
#include <string.h>

#include "mb/element.h"
#include "mb/implicit.h"
#include "mb/world.h"
#include "mb/world_internal.h"
#include "world_builders.h"

/* An element's params with every descriptor at its default, then named overrides. */
static void *element_params(int kind, const char *const *names, const double *values, int count)
{
    const td_element_info *info = &td_elements[kind];
    char *p = calloc(1, info->params_size);
    for (int i = 0; i < info->desc_count; ++i) *(double *)(p + info->desc[i].offset) = info->desc[i].default_value;
    for (int k = 0; k < count; ++k) {
        bool found = false;
        for (int i = 0; i < info->desc_count; ++i)
            if (strcmp(info->desc[i].name, names[k]) == 0) {
                *(double *)(p + info->desc[i].offset) = values[k];
                found = true;
            }
        assert_true(found);
    }
    return p;
}

typedef struct pendulum {
    td_world *w;
    td_body_id bob;
    double m, L, I_cm, g;
} pendulum;

/* An element of kind between a and b with its anchors and one axis for both bodies; frees params
   (element_params' allocation) once the world has copied them. */
static void add_element(td_world *w, const char *name, int kind, td_body_id a, td_body_id b, td_vec3 anchor_a,
                        td_vec3 anchor_b, td_vec3 axis, void *params)
{
    td_element_spec e;
    memset(&e, 0, sizeof e);
    snprintf(e.name, sizeof e.name, "%s", name);
    e.kind = kind;
    e.a = a;
    e.b = b;
    e.anchor_a = anchor_a;
    e.anchor_b = anchor_b;
    e.axis_a = axis;
    e.axis_b = axis;
    e.params = params;
    world_add_element(w, &e);
    free(params);
}

/* A compact bob (solid sphere r = 0.05 m, m = 1 kg) on a massless arm of L = 0.5 m, pinned to the
   ground at the origin by a revolute (a stiff bushing that frees rotation about y), released
   from theta0 without damping. */
static pendulum pendulum_make_in(double theta0, double dt, td_planar planar)
{
    pendulum s = {.m = 1.0, .L = 0.5, .g = 9.81};
    s.I_cm = 0.4 * s.m * 0.05 * 0.05;
    td_world_spec ws = td_world_spec_default();
    ws.dt = dt;
    ws.gravity = v3(0, 0, -s.g);
    ws.planar = planar;
    s.w = world_create(&ws);
    td_quat q = quat_from_axis_angle(v3(0, 1, 0), theta0);
    td_body_spec b = td_body_spec_default();
    snprintf(b.name, sizeof b.name, "bob");
    b.mass = s.m;
    b.inertia = m3_diag(v3(s.I_cm, s.I_cm, s.I_cm));
    b.orientation = q;
    b.position = quat_rotate(q, v3(0, 0, -s.L));
    s.bob = world_add_body(s.w, &b);
    int kind = element_find("revolute");
    assert_true(kind >= 0);
    const char *names[] = {"damping", "bending_damping"};
    const double values[] = {0.0, 0.0};
    void *params = element_params(kind, names, values, 2);
    add_element(s.w, "pin", kind, s.bob, td_body_null(), v3(0, 0, s.L), v3_zero(), v3(0, 1, 0), params);
    td_error err;
    td_error_clear(&err);
    td_status st = world_finalize(s.w, &err);
    if (st != TD_OK) print_error("%s\n", err.msg);
    assert_int_equal(st, TD_OK);
    return s;
}

static pendulum pendulum_make(double theta0, double dt) { return pendulum_make_in(theta0, dt, TD_PLANAR_NONE); }

static double pendulum_energy(const pendulum *s)
{
    td_vec3 v = world_body_velocity(s->w, s->bob);
    td_vec3 om = world_body_angular_velocity(s->w, s->bob);
    td_vec3 x = world_body_pose(s->w, s->bob).p;
    return 0.5 * s->m * v3_dot(v, v) + 0.5 * s->I_cm * v3_dot(om, om) + s->m * s->g * x.z;
}

/* Energy: symplectic Euler keeps a shadow energy, so the mechanical energy oscillates by O(dt)
   without drifting. Bound: within 0.2 % of m g L (1 - cos theta0) at every step over 10 s (about 7
   periods), and the mean over the last period equal to the first within 0.05 %. (The joint's
   spring energy, ~ (m g)^2 / 2k = 5e-5 J, is below both bounds.) The period is the large-amplitude
   physical pendulum's, T = 2 pi sqrt(I_pivot / (m g L)) (1 + theta0^2/16 + 11 theta0^4/3072). */
static void test_pendulum_on_revolute_keeps_energy_and_period(void **state)
{
    (void)state;
    double theta0 = 0.5, dt = 5e-5;
    pendulum s = pendulum_make(theta0, dt);
    double E0 = pendulum_energy(&s);
    double scale = s.m * s.g * s.L * (1.0 - cos(theta0));
    double I_pivot = s.I_cm + s.m * s.L * s.L;
    double T = 2.0 * TD_PI * sqrt(I_pivot / (s.m * s.g * s.L)) *
               (1.0 + theta0 * theta0 / 16.0 + 11.0 * pow(theta0, 4) / 3072.0);
    td_error err;
    td_error_clear(&err);
    int n = (int)(10.0 / dt), per = (int)(T / dt);
    double first = 0.0, last = 0.0, worst = 0.0;
    double prev_x = world_body_pose(s.w, s.bob).p.x, t_first = -1.0, t_last = -1.0;
    int crossings = 0;
    for (int i = 0; i < n; ++i) {
        assert_int_equal(world_step(s.w, &err), TD_OK);
        double E = pendulum_energy(&s);
        worst = fmax(worst, fabs(E - E0));
        if (i < per) first += E / per;
        if (i >= n - per) last += E / per;
        /* downward zero crossings of x (the bob passing under the pin moving in -x) */
        double x = world_body_pose(s.w, s.bob).p.x;
        if (prev_x > 0.0 && x <= 0.0) {
            double tc = world_time(s.w) - dt * x / (x - prev_x);
            if (t_first < 0.0) t_first = tc;
            t_last = tc;
            ++crossings;
        }
        prev_x = x;
    }
    print_message("pendulum: worst energy error %.3g of m g L (1 - cos theta0), period %.6f s vs %.6f s\n", worst / scale,
                  (t_last - t_first) / (crossings - 1), T);
    assert_true(worst < 2e-3 * scale);
    assert_close(last, first, 0, 5e-4 * scale);
    assert_true(crossings >= 5);
    assert_close((t_last - t_first) / (crossings - 1), T, 2e-3, 0);
    /* the pin holds: the bob stays at L from the pivot */
    assert_close(v3_len(world_body_pose(s.w, s.bob).p), s.L, 1e-4, 0);
    world_destroy(s.w);
}

/* The local error estimate (implicit.c, substep_error) is BDF2 against the trapezoid over the
   same substep, whose difference is BDF2's leading error term: on smooth motion it must fall as
   h^3, 8x for a halved step. A 1 kg mass on a 400 N/m spring to the world (20 rad/s), let go 10 mm
   from its rest by the spring's 4 N preload, no gravity, 1 s: z(t) = 0.01 (1 - cos 20 t) m. Run at
   dt with error_tolerance tol; returns the stats, the largest |z - z(t)| over the steps. */
static td_implicit_stats oscillator_run_newton(double dt, double tol, double newton, double *z_error)
{
    td_world_spec ws = td_world_spec_default();
    ws.dt = dt;
    ws.gravity = v3_zero();
    ws.implicit.error_tolerance = tol;
    if (newton > 0.0) ws.implicit.tolerance = newton;
    td_world *w = world_create(&ws);
    td_body_id mass = add_body(w, "mass", TD_BODY_DYNAMIC, 1.0, v3(0.01, 0.01, 0.01), v3_zero());
    int kind = element_find("spring");
    assert_true(kind >= 0);
    const char *names[] = {"stiffness", "preload"};
    const double values[] = {400.0, 4.0};
    void *params = element_params(kind, names, values, 2);
    add_element(w, "spring", kind, td_body_null(), mass, v3_zero(), v3_zero(), v3(0, 0, 1), params);
    td_error err = {0};
    assert_int_equal(world_finalize(w, &err), TD_OK);
    int n = (int)(1.0 / dt + 0.5);
    double zmax = 0.0, worst = 0.0;
    for (int i = 0; i < n; ++i) {
        assert_int_equal(world_step(w, &err), TD_OK);
        double z = world_body_pose(w, mass).p.z;
        zmax = fmax(zmax, z);
        worst = fmax(worst, fabs(z - 0.01 * (1.0 - cos(20.0 * world_time(w)))));
    }
    assert_close(zmax, 0.02, 0.01, 0);  /* it swings 2 x 4 N / 400 N/m */
    td_implicit_stats st = implicit_stats(w->implicit);
    world_destroy(w);
    *z_error = worst;
    return st;
}

static td_implicit_stats oscillator_run(double dt, double tol, double *z_error)
{
    return oscillator_run_newton(dt, tol, 0.0, z_error);
}

/* Newton's first iterate (implicit.c, substep_solve) is v + h a + h^2/2 (da/dt) from the start's
   rates, the change of a taken from the substep before: its error is O(h^3), about
   h^3 |a''| (1/6 + 1/4) = 8e-8 m/s on the oscillator at 0.5 ms (|a''| = 1600 m/s^4), below a Newton
   tolerance of 1e-6 m/s, so every substep but the first two (no rates yet) converges at its first
   correction, with the error control on or off. The velocities extrapolated linearly from the last
   two substeps (the first iterate before) miss by h^2 |da/dt| = 2e-5 m/s and take two corrections. */
static void test_first_iterate_is_second_order(void **state)
{
    (void)state;
    const double controls[2] = {0.0, 1e9};
    for (int c = 0; c < 2; ++c) {
        double z_error;
        td_implicit_stats st = oscillator_run_newton(5e-4, controls[c], 1e-6, &z_error);
        print_message("oscillator at 0.5 ms, Newton 1e-6 m/s, error control %s: %lld substeps, %lld iterations\n",
                      c ? "on" : "off", (long long)st.substeps, (long long)st.iterations);
        assert_int_equal(st.substeps, 2000);
        assert_true(st.iterations <= st.substeps + 4);
    }
}

/* with the control on but a tolerance no substep reaches (so each run takes one substep per step):
   the largest estimate */
static double oscillator_largest_error(double dt)
{
    double z_error;
    td_implicit_stats st = oscillator_run(dt, 1e9, &z_error);
    assert_int_equal(st.rejected_error, 0);
    assert_int_equal(st.substeps, (int64_t)(1.0 / dt + 0.5));
    return st.max_error;
}

static void test_error_estimate_falls_as_the_cube_of_the_step(void **state)
{
    (void)state;
    double e1 = oscillator_largest_error(2e-3), e2 = oscillator_largest_error(1e-3), e4 = oscillator_largest_error(5e-4);
    print_message("oscillator: largest local error estimate %.3g / %.3g / %.3g m/s at 2 / 1 / 0.5 ms: ratios %.2f, %.2f "
                  "(h^3: 8)\n", e1, e2, e4, e1 / e2, e2 / e4);
    assert_true(e1 > 0.0 && e2 > 0.0 && e4 > 0.0);
    assert_close(e1 / e2, 8.0, 0.15, 0);
    assert_close(e2 / e4, 8.0, 0.15, 0);
}

/* The oscillator above with a tolerance a 64th of its largest estimate at 2 ms: BDF2's h^3 asks
   for substeps of dt/4 where the motion is fastest. The control must keep
   every accepted estimate under the tolerance, follow the closed form at least 5x closer than the
   plain 2 ms step does (measured 8.2x; dt/4 all through, BDF2 being second order, would give 16x,
   but the control takes larger substeps where the motion is slow), and cost no more than dt/4 all
   through would (500 steps of 4 substeps, rejected ones included). */
static void test_error_control_follows_the_closed_form_at_its_cost(void **state)
{
    (void)state;
    const double dt = 2e-3;
    double plain_error, controlled_error;
    td_implicit_stats plain = oscillator_run(dt, 1e9, &plain_error);
    double tol = plain.max_error / 64.0;
    td_implicit_stats st = oscillator_run(dt, tol, &controlled_error);
    print_message("oscillator at 2 ms: |z - closed form| %.3g m plain, %.3g m with error control at %.3g m/s (%lld "
                  "substeps, %lld redone for the error, largest estimate %.3g m/s)\n",
                  plain_error, controlled_error, tol, (long long)st.substeps, (long long)st.rejected_error, st.max_error);
    assert_true(st.rejected_error > 0);
    assert_true(st.max_error <= tol);
    assert_true(controlled_error < plain_error / 5.0);
    assert_true(st.substeps + st.rejected_error <= 4 * 500);
}

/* The planar lock solves for v_x, v_z and w_y only (src/mb/implicit.c drops the locked rows and
   columns before KLU). A pendulum swinging in x-z about y has no out-of-plane load, so the 3-D
   run stays in the plane by symmetry and must follow the same trajectory: the two runs solve the
   same equations in different orders, so they may differ by rounding only (a wrong unknown map
   moves the bob by centimetres). 2 s, theta0 = 0.5 rad, implicit at 100 us. */
static void test_planar_lock_solves_the_same_system(void **state)
{
    (void)state;
    pendulum a = pendulum_make_in(0.5, 1e-4, TD_PLANAR_NONE), b = pendulum_make_in(0.5, 1e-4, TD_PLANAR_XZ);
    td_error err;
    td_error_clear(&err);
    double worst = 0.0, swing = 0.0;
    for (int i = 0; i < 20000; ++i) {
        assert_int_equal(world_step(a.w, &err), TD_OK);
        assert_int_equal(world_step(b.w, &err), TD_OK);
        td_vec3 xa = world_body_pose(a.w, a.bob).p, xb = world_body_pose(b.w, b.bob).p;
        worst = fmax(worst, v3_len(v3_sub(xa, xb)));
        swing = fmax(swing, fabs(xa.x));
        assert_true(fabs(xa.y) < 1e-12);
    }
    assert_true(swing > 0.2);  /* it swung: 0.5 sin 0.5 = 0.24 m */
    assert_true(worst < 1e-9);
    world_destroy(a.w);
    world_destroy(b.w);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pendulum_on_revolute_keeps_energy_and_period),
        cmocka_unit_test(test_planar_lock_solves_the_same_system),
        cmocka_unit_test(test_error_estimate_falls_as_the_cube_of_the_step),
        cmocka_unit_test(test_first_iterate_is_second_order),
        cmocka_unit_test(test_error_control_follows_the_closed_form_at_its_cost),
    };
    return cmocka_run_group_tests_name("world_elements", tests, NULL, NULL);
}

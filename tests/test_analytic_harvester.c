/* tests/test_analytic_harvester.c: the harvester vibration model (src/analytic/harvester.h):
 * static equilibrium, the small-amplitude heave and pitch frequencies against their closed forms,
 * the step-size convergence of the integration, and X'' against its quasi-static value.
 *
 * Closed forms (rigid-frame kinematics, damping and friction off, wheel levers symmetric about
 * the centre of gravity so that heave and pitch decouple, L4 = 0):
 *   heave  omega_z = sqrt(4 k / M)                      (eq 10: only M accelerates)
 *   pitch  omega_t = sqrt((k sum l_i^2 - D1 M g) / I)   (eq 11: the D1 theta lever of the weight
 *                                                        softens the springs' k_theta by D1 M g)
 */
#include "test_util.h"

#include "analytic/harvester.h"
#include "core/core.h"

typedef struct crossing_ctx {
    int which;        /* state index watched */
    double ref;       /* equilibrium value */
    double prev_t, prev_y;
    double first, last;
    int count;
} crossing_ctx;

static void on_sample(void *ctx, double t, const double y[6], const double acc[3])
{
    (void)acc;
    crossing_ctx *c = ctx;
    double v = y[c->which] - c->ref;
    if (c->prev_t >= 0.0 && c->prev_y < 0.0 && v >= 0.0) {  /* upward zero crossing */
        double tc = c->prev_t + (t - c->prev_t) * (-c->prev_y) / (v - c->prev_y);
        if (c->count == 0) c->first = tc;
        c->last = tc;
        c->count++;
    }
    c->prev_t = t;
    c->prev_y = v;
}

static td_harvester_params free_params(void)
{
    td_harvester_params p = harvester_params_default();
    p.c = 0.0;
    p.mu0 = 0.0;
    p.L4 = 0.0;
    return p;
}

static double measured_period(const td_harvester_params *p, int which, double kick)
{
    double Z, th;
    assert_true(harvester_static(p, &Z, &th));
    td_harvester_run run = harvester_run_default();
    run.t_end = 1.0;
    run.t_window = 0.5;
    run.sample = 2e-5;
    double dy0[6] = {0};
    dy0[which] = kick;
    crossing_ctx c = {which, which == 1 ? Z : th, -1.0, 0.0, 0.0, 0.0, 0};
    td_harvester_amplitudes a;
    assert_int_equal(harvester_simulate(p, 1.0, 0, &run, dy0, &a, on_sample, &c), 0);
    assert_true(c.count >= 3);
    return (c.last - c.first) / (c.count - 1);
}

static void test_harvester_static_equilibrium(void **state)
{
    (void)state;
    td_harvester_params p = harvester_params_default();
    double y[6] = {0}, acc[3];
    assert_true(harvester_static(&p, &y[1], &y[2]));
    harvester_accel(&p, 1.0, 1, 0.0, y, acc);  /* t = 0: sin(0) = 0, no friction yet */
    assert_close(acc[1], 0.0, 0.0, 1e-9);
    assert_close(acc[2], 0.0, 0.0, 1e-9);
    /* the four springs carry both weights (eq 10) */
    double sumF = 0.0;
    for (int i = 0; i < 4; ++i) sumF += -p.k * (y[1] + harvester_lever(&p, i) * y[2]);
    assert_close(sumF, (p.M + p.m) * p.g, 1e-12, 0.0);
    /* left alone without the horizontal force, it stays there */
    td_harvester_run run = harvester_run_default();
    run.t_end = 0.5;
    run.t_window = 0.1;
    td_harvester_amplitudes a;
    assert_int_equal(harvester_simulate(&p, 1.0, 0, &run, NULL, &a, NULL, NULL), 0);
    assert_close(a.Z_dd, 0.0, 0.0, 1e-8);
    assert_close(a.theta_dd, 0.0, 0.0, 1e-8);
    assert_close(a.X_dd, 0.0, 0.0, 0.0);
}

static void test_harvester_heave_frequency(void **state)
{
    (void)state;
    td_harvester_params p = free_params();
    double T = measured_period(&p, 1, 1e-5);
    double omega = 2.0 * TD_PI / T;
    assert_close(omega, sqrt(4.0 * p.k / p.M), 1e-4, 0.0);
}

static void test_harvester_pitch_frequency(void **state)
{
    (void)state;
    td_harvester_params p = free_params();
    double S2 = 0.0;
    for (int i = 0; i < 4; ++i) S2 += harvester_lever(&p, i) * harvester_lever(&p, i);
    double T = measured_period(&p, 2, 1e-4);
    double omega = 2.0 * TD_PI / T;
    assert_close(omega, sqrt((p.k * S2 - p.D1 * p.M * p.g) / p.I), 1e-4, 0.0);
}

static void test_harvester_rk4_converges_at_fourth_order(void **state)
{
    (void)state;
    td_harvester_params p = harvester_params_default();
    td_harvester_run run = harvester_run_default();
    run.t_end = 0.4;
    run.t_window = 0.2;
    run.sample = 2e-3;
    run.tol = 1e-12;
    td_harvester_amplitudes ref, a1, a2;
    assert_int_equal(harvester_simulate(&p, 1.0, 1, &run, NULL, &ref, NULL, NULL), 0);  /* rk8pd reference */
    run.fixed_step = 1e-3;
    assert_int_equal(harvester_simulate(&p, 1.0, 1, &run, NULL, &a1, NULL, NULL), 0);
    run.fixed_step = 5e-4;
    assert_int_equal(harvester_simulate(&p, 1.0, 1, &run, NULL, &a2, NULL, NULL), 0);
    double e1 = fabs(a1.theta_dd - ref.theta_dd), e2 = fabs(a2.theta_dd - ref.theta_dd);
    assert_true(e2 < e1);
    assert_true(e1 / e2 > 8.0 && e1 / e2 < 32.0);  /* 2^4 = 16 for a 4th-order method */
    assert_close(a2.theta_dd, ref.theta_dd, 1e-8, 0.0);
}

static void test_harvester_horizontal_acceleration_is_quasi_static(void **state)
{
    (void)state;
    /* the wheel loads barely move, so X'' = mu_i sum F_i / M peaks at mu0 (M + m) g / M */
    td_harvester_params p = harvester_params_default();
    td_harvester_run run = harvester_run_default();
    run.t_end = 0.6;
    run.t_window = 0.3;
    td_harvester_amplitudes a;
    assert_int_equal(harvester_simulate(&p, 0.4, 1, &run, NULL, &a, NULL, NULL), 0);
    assert_close(a.X_dd, p.mu0 * (p.M + p.m) * p.g / p.M, 0.01, 0.0);
    assert_true(a.periods >= 3);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_harvester_static_equilibrium),
        cmocka_unit_test(test_harvester_heave_frequency),
        cmocka_unit_test(test_harvester_pitch_frequency),
        cmocka_unit_test(test_harvester_rk4_converges_at_fourth_order),
        cmocka_unit_test(test_harvester_horizontal_acceleration_is_quasi_static),
    };
    return cmocka_run_group_tests_name("analytic_harvester", tests, NULL, NULL);
}

/* tests/test_mckyes.c: the McKyes-Ali factors (kernels/mckyes.h, minimised by
 * tension_mckyes_factors) and the Bekker and Janosi kernels, against closed forms and published
 * values.
 *
 * For a vertical blade in the two-dimensional limit (w -> infinity) McKyes's wedge is Coulomb's
 * passive wedge, so min over beta of N_gamma = K_p/2 with Coulomb's
 *   K_p = cos^2(phi) / (cos(delta) (1 - sqrt(sin(phi + delta) sin(phi) / cos(delta)))^2),
 * Rankine's tan^2(45 + phi/2) when delta = 0 (failure plane at 45 - phi/2), and N_c = 2 for
 * phi = 0 (passive cohesion 2 c sqrt(K_p)). The published worked value: Coulomb's K_p = 6.105 for
 * phi = 30 deg, delta = 20 deg (Das, Principles of Geotechnical Engineering, table of Coulomb's
 * passive coefficients, vertical wall, level backfill).
 */
#include "test_util.h"

#include "analytic/tension.h"
#include "bekker.h"
#include "core/core.h"
#include "janosi.h"
#include "mckyes.h"

#define DEG (TD_PI / 180.0)

static double coulomb_kp(double phi, double delta)
{
    double s = sqrt(sin(phi + delta) * sin(phi) / cos(delta));
    return cos(phi) * cos(phi) / (cos(delta) * (1.0 - s) * (1.0 - s));
}

static void test_mckyes_2d_vertical_smooth_is_rankine(void **state)
{
    (void)state;
    td_mckyes_blade b = {0.5 * TD_PI, 0.0, 30.0 * DEG, 0.1, INFINITY};
    td_mckyes_factors f;
    assert_true(tension_mckyes_factors(&b, &f));
    double kp = pow(tan(60.0 * DEG), 2.0);  /* = 3 */
    assert_close(f.N_gamma, 0.5 * kp, 1e-9, 0.0);
    assert_close(f.beta, 30.0 * DEG, 0.0, 1e-5);  /* 45 - phi/2 */
    assert_close(f.N_q, 2.0 * f.N_gamma, 1e-12, 0.0);
}

static void test_mckyes_2d_vertical_rough_is_coulomb_published(void **state)
{
    (void)state;
    td_mckyes_blade b = {0.5 * TD_PI, 20.0 * DEG, 30.0 * DEG, 0.1, INFINITY};
    td_mckyes_factors f;
    assert_true(tension_mckyes_factors(&b, &f));
    assert_close(2.0 * f.N_gamma, coulomb_kp(30.0 * DEG, 20.0 * DEG), 1e-9, 0.0);
    assert_close(2.0 * f.N_gamma, 6.105, 5e-4, 0.0);  /* the published table value, 4 digits */
}

static void test_mckyes_2d_clay_cohesion_factor_is_two(void **state)
{
    (void)state;
    /* phi = 0, delta = 0: N_gamma = 1/2 for every beta, so pick the cohesion minimum directly */
    td_mckyes_blade b = {0.5 * TD_PI, 0.0, 0.0, 0.1, INFINITY};
    td_mckyes_factors f;
    assert_true(mckyes_factors_at(&b, 45.0 * DEG, &f));
    assert_close(f.N_c, 2.0, 1e-12, 0.0);
    assert_close(f.N_gamma, 0.5, 1e-12, 0.0);
    for (double beta = 10.0; beta < 85.0; beta += 5.0) {
        assert_true(mckyes_factors_at(&b, beta * DEG, &f));
        assert_true(f.N_c >= 2.0 - 1e-12);
        assert_close(f.N_gamma, 0.5, 1e-12, 0.0);
    }
}

static void test_mckyes_3d_adds_side_crescents(void **state)
{
    (void)state;
    td_mckyes_blade b3 = {0.5 * TD_PI, 10.0 * DEG, 25.0 * DEG, 0.1, 0.2};
    td_mckyes_blade b2 = b3;
    b2.w = INFINITY;
    td_mckyes_factors f3, f2, fw;
    assert_true(tension_mckyes_factors(&b3, &f3));
    assert_true(tension_mckyes_factors(&b2, &f2));
    assert_true(f3.N_gamma > f2.N_gamma);
    assert_true(f3.N_c > f2.N_c);
    /* a very wide blade tends to the 2-D factors */
    b3.w = 1e6;
    assert_true(tension_mckyes_factors(&b3, &fw));
    assert_close(fw.N_gamma, f2.N_gamma, 1e-5, 0.0);
    assert_close(fw.beta, f2.beta, 0.0, 1e-4);
}

static void test_mckyes_beta_is_a_minimum(void **state)
{
    (void)state;
    td_mckyes_blade b = {70.0 * DEG, 15.0 * DEG, 30.0 * DEG, 0.15, 0.3};
    td_mckyes_factors f, g;
    assert_true(tension_mckyes_factors(&b, &f));
    for (double beta = 1.0; beta < 89.5; beta += 0.25)
        if (mckyes_factors_at(&b, beta * DEG, &g)) assert_true(g.N_gamma >= f.N_gamma - 1e-12);
}

static void test_mckyes_rejects_inadmissible_wedges(void **state)
{
    (void)state;
    td_mckyes_blade b = {0.5 * TD_PI, 0.0, 30.0 * DEG, 0.1, 0.2};
    td_mckyes_factors f;
    assert_false(mckyes_factors_at(&b, 0.0, &f));
    assert_false(mckyes_factors_at(&b, 0.5 * TD_PI, &f));
    assert_false(mckyes_factors_at(&b, 70.0 * DEG, &f));  /* beta + phi > 90 deg: D < 0 for a smooth vertical blade */
}

static void test_bekker_pressure_and_inverse(void **state)
{
    (void)state;
    td_bekker_params p = {21.067e3, 0.066e3, 0.463};
    double b = 0.5, z = 0.1;
    assert_close(bekker_pressure(&p, b, z), (21.067e3 / 0.5 + 66.0) * pow(0.1, 0.463), 1e-14, 0.0);
    assert_close(bekker_sinkage(&p, b, bekker_pressure(&p, b, z)), z, 1e-12, 0.0);
    assert_close(bekker_pressure(&p, b, -0.01), 0.0, 0.0, 0.0);
}

static void test_janosi_mobilisation(void **state)
{
    (void)state;
    assert_close(janosi_mobilised(0.055, 0.055), 1.0 - exp(-1.0), 1e-14, 0.0);
    assert_close(janosi_shear(12.6e3, 3.1 * DEG, 20e3, 1e3, 0.055), 12.6e3 + 20e3 * tan(3.1 * DEG), 1e-12, 0.0);
    assert_close(janosi_shear(12.6e3, 0.0, 0.0, 0.0, 0.055), 0.0, 0.0, 0.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_mckyes_2d_vertical_smooth_is_rankine),
        cmocka_unit_test(test_mckyes_2d_vertical_rough_is_coulomb_published),
        cmocka_unit_test(test_mckyes_2d_clay_cohesion_factor_is_two),
        cmocka_unit_test(test_mckyes_3d_adds_side_crescents),
        cmocka_unit_test(test_mckyes_beta_is_a_minimum),
        cmocka_unit_test(test_mckyes_rejects_inadmissible_wedges),
        cmocka_unit_test(test_bekker_pressure_and_inverse),
        cmocka_unit_test(test_janosi_mobilisation),
    };
    return cmocka_run_group_tests_name("mckyes", tests, NULL, NULL);
}

/* tests/test_validate.c: the DEM verification suite (src/validate*.c) in its quick form, one cmocka
 * test per published test, so that `make test` counts it; plus the check arithmetic itself. */
#include "test_util.h"

#include "cli/validate.h"
#include "sensor/block_average.h"

static void run_named(const char *name)
{
    int i = validate_find(name);
    assert_true(i >= 0);
    td_validate_options opt = {.quick = true, .threads = 0};
    td_validate_report r = {0};
    int fails = validate_run_test(&td_validate_tests[i], &opt, NULL, &r);
    if (fails) validate_run_test(&td_validate_tests[i], &opt, stderr, &r);  /* show what failed */
    assert_true(r.count > 0);
    assert_int_equal(fails, 0);
    validate_report_free(&r);
}

static void test_chung_ooi_1_two_identical_spheres(void **s) { (void)s; run_named("chung_ooi_1"); }
static void test_chung_ooi_2_sphere_rigid_plane(void **s) { (void)s; run_named("chung_ooi_2"); }
static void test_chung_ooi_3_restitution(void **s) { (void)s; run_named("chung_ooi_3"); }
static void test_chung_ooi_4_oblique_angles(void **s) { (void)s; run_named("chung_ooi_4"); }
static void test_chung_ooi_5_tangential_stiffness(void **s) { (void)s; run_named("chung_ooi_5"); }
static void test_chung_ooi_6_two_materials(void **s) { (void)s; run_named("chung_ooi_6"); }
static void test_repose_steeper_with_friction(void **s) { (void)s; run_named("repose"); }
static void test_compression_oedometric(void **s) { (void)s; run_named("compression"); }

/* A check must be able to fail: a wrong value outside the tolerance fails, inside passes. */
static void test_check_arithmetic(void **s)
{
    (void)s;
    td_validate_report r = {0};
    assert_true(validate_check(&r, TD_CHECK_REL, 1.004, 1.0, 0.005, "inside"));
    assert_false(validate_check(&r, TD_CHECK_REL, 1.006, 1.0, 0.005, "outside"));
    assert_false(validate_check(&r, TD_CHECK_LE, 2.0, 1.0, 0.5, "bound broken"));
    assert_true(validate_check(&r, TD_CHECK_GE, 0.6, 1.0, 0.5, "bound kept"));
    assert_false(validate_check(&r, TD_CHECK_ABS, NAN, 1.0, 1e9, "nan never passes"));
    assert_true(validate_check(&r, TD_CHECK_INFO, 5.0, 1.0, 0.0, "info"));
    assert_int_equal(validate_failures(&r), 3);
    validate_report_free(&r);
}

/* Block averages: exact for a constant; for independent samples the block error estimates
   sigma/sqrt(n) (its own relative uncertainty with B blocks is 1/sqrt(2(B-1)), 16% for B = 20,
   so 50% is three of those); for an AR(1) series x_k = phi x_(k-1) + noise the true error of the
   mean is sigma/sqrt(n) sqrt((1+phi)/(1-phi)), which the naive formula misses by that factor. */
static void test_block_average_against_closed_forms(void **s)
{
    (void)s;
    enum { N = 200000 };
    static double x[N];
    for (int i = 0; i < N; ++i) x[i] = 3.5;
    td_block_mean b = block_average(x, N, 20);
    assert_close(b.mean, 3.5, 1e-15, 0);
    assert_close(b.std_error, 0.0, 0, 1e-15);
    td_rng r = td_rng_seed(11);
    for (int i = 0; i < N; ++i) x[i] = td_rng_uniform(&r, -1, 1); /* sigma^2 = 1/3 */
    b = block_average(x, N, 20);
    assert_close(b.std_error, sqrt(1.0 / 3.0 / N), 0.5, 0);
    assert_close(b.mean, 0.0, 0, 4.0 * sqrt(1.0 / 3.0 / N));
    double phi = 0.95, prev = 0.0;
    for (int i = 0; i < N; ++i) x[i] = prev = phi * prev + td_rng_uniform(&r, -1, 1);
    double sigma2 = (1.0 / 3.0) / (1.0 - phi * phi);
    b = block_average(x, N, 20);
    assert_close(b.std_error, sqrt(sigma2 / N * (1.0 + phi) / (1.0 - phi)), 0.5, 0);
    b = block_average(x, 10, 20);
    assert_true(isnan(b.std_error));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_check_arithmetic),
        cmocka_unit_test(test_block_average_against_closed_forms),
        cmocka_unit_test(test_chung_ooi_1_two_identical_spheres),
        cmocka_unit_test(test_chung_ooi_2_sphere_rigid_plane),
        cmocka_unit_test(test_chung_ooi_3_restitution),
        cmocka_unit_test(test_chung_ooi_4_oblique_angles),
        cmocka_unit_test(test_chung_ooi_5_tangential_stiffness),
        cmocka_unit_test(test_chung_ooi_6_two_materials),
        cmocka_unit_test(test_repose_steeper_with_friction),
        cmocka_unit_test(test_compression_oedometric),
    };
    return cmocka_run_group_tests_name("validate", tests, NULL, NULL);
}

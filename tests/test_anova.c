/* tests/test_anova.c: range analysis and ANOVA against textbook worked examples, and against
 * responses built to have known sums of squares.
 *
 * Textbook examples (D. C. Montgomery, Design and Analysis of Experiments, 8th ed., Wiley 2013):
 *  - Example 3.1, plasma etch rate vs RF power (Table 3.1 data, ANOVA Table 3.4):
 *    SS_power = 66870.55 (3 dof), SS_E = 5339.20 (16), SS_T = 72209.75 (19), MS 22290.18 and 333.70,
 *    F0 = 66.80, P < 0.01; treatment totals 2756, 2937, 3127, 3535, means 551.2 ... 707.0.
 *  - Example 5.1, battery life vs material type and temperature (Table 5.1, ANOVA Table 5.5):
 *    SS_material = 10683.72 (2), SS_temperature = 39118.72 (2), SS_interaction = 9613.78 (4),
 *    SS_E = 18230.75 (27), SS_T = 77646.97 (35); material totals 998, 1300, 1501, temperature
 *    totals 1738, 1291, 770. Our ANOVA has main effects only, so its residual is the book's
 *    interaction + error: 27844.53 with 31 dof.
 * Tolerances are the books' rounding (half a unit of the last printed digit).
 */
#include "test_util.h"

#include <string.h>

#include "study/anova.h"
#include "study/doe.h"

static void test_anova_montgomery_plasma_etch(void **state)
{
    (void)state;
    const double y[4][5] = {
        {575, 542, 530, 539, 570},  /* 160 W */
        {565, 593, 590, 579, 610},  /* 180 W */
        {600, 651, 610, 637, 629},  /* 200 W */
        {725, 700, 715, 685, 710},  /* 220 W */
    };
    int lc[1] = {4}, lv[20];
    double resp[20];
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 5; ++j) {
            lv[i * 5 + j] = i;
            resp[i * 5 + j] = y[i][j];
        }
    td_design d;
    td_error err = {0};
    assert_int_equal(doe_list(1, lc, 20, lv, &d, &err), TD_OK);
    td_anova a;
    assert_int_equal(anova_compute(&d, resp, &a, &err), TD_OK);
    assert_true(a.is_orthogonal);
    assert_int_equal(a.error_source, TD_ANOVA_ERROR_RESIDUAL);
    const td_anova_factor *f = &a.factor[0];
    const double totals[4] = {2756, 2937, 3127, 3535}, means[4] = {551.2, 587.4, 625.4, 707.0};
    for (int i = 0; i < 4; ++i) {
        assert_int_equal(f->n[i], 5);
        assert_close(f->K[i], totals[i], 0, 0.5);
        assert_close(f->k[i], means[i], 0, 0.05);
    }
    assert_close(f->R, 707.0 - 551.2, 0, 0.05);
    assert_close(f->SS, 66870.55, 0, 0.005);
    assert_int_equal(f->dof, 3);
    assert_close(f->MS, 22290.18, 0, 0.005);
    assert_close(a.SS_error, 5339.20, 0, 0.005);
    assert_int_equal(a.dof_error, 16);
    assert_close(a.MS_error, 333.70, 0, 0.005);
    assert_close(a.SS_total, 72209.75, 0, 0.005);
    assert_int_equal(a.dof_total, 19);
    assert_close(f->F, 66.80, 0, 0.005);
    assert_true(f->p < 0.01);
    assert_true(f->p > 0.0);
    assert_close(a.mean, 12355.0 / 20.0, 0, 0.005);
    anova_free(&a);
    doe_free(&d);
}

static void test_anova_montgomery_battery_life_main_effects(void **state)
{
    (void)state;
    /* life (h) [material][temperature 15, 70, 125 F][replicate] */
    const double y[3][3][4] = {
        {{130, 155, 74, 180}, {34, 40, 80, 75}, {20, 70, 82, 58}},
        {{150, 188, 159, 126}, {136, 122, 106, 115}, {25, 70, 58, 45}},
        {{138, 110, 168, 160}, {174, 120, 150, 139}, {96, 104, 82, 60}},
    };
    int lc[2] = {3, 3}, lv[72];
    double resp[36];
    int r = 0;
    for (int m = 0; m < 3; ++m)
        for (int t = 0; t < 3; ++t)
            for (int k = 0; k < 4; ++k, ++r) {
                lv[2 * r] = m;
                lv[2 * r + 1] = t;
                resp[r] = y[m][t][k];
            }
    td_design d;
    td_error err = {0};
    assert_int_equal(doe_list(2, lc, 36, lv, &d, &err), TD_OK);
    td_anova a;
    assert_int_equal(anova_compute(&d, resp, &a, &err), TD_OK);
    assert_true(a.is_orthogonal);
    const double mat_tot[3] = {998, 1300, 1501}, temp_tot[3] = {1738, 1291, 770};
    for (int i = 0; i < 3; ++i) {
        assert_close(a.factor[0].K[i], mat_tot[i], 0, 0.5);
        assert_close(a.factor[1].K[i], temp_tot[i], 0, 0.5);
    }
    assert_close(a.factor[1].R, (1738.0 - 770.0) / 12.0, 1e-12, 0);
    assert_close(a.factor[0].SS, 10683.72, 0, 0.005);
    assert_close(a.factor[1].SS, 39118.72, 0, 0.005);
    assert_int_equal(a.factor[0].dof, 2);
    assert_close(a.SS_total, 77646.97, 0, 0.005);
    assert_close(a.SS_error, 9613.78 + 18230.75, 0, 0.01);
    assert_int_equal(a.dof_error, 4 + 27);
    assert_close(a.factor[0].F, (10683.72 / 2) / ((9613.78 + 18230.75) / 31), 1e-5, 0);
    anova_free(&a);
    doe_free(&d);
}

/* L9 with three factors and one empty column: y = a_i + b_j + c_l + e_m, where e is a pattern on
   the empty column (column 4). Every level occurs 3 times, so SS_A = 3 sum (a_i - mean a)^2 etc.,
   the error is SS_e = 3 sum (e_m - mean e)^2 with 2 dof, and F(2, 2) has Q(F) = 1 / (1 + F). */
static void test_anova_l9_additive_known_sums_of_squares(void **state)
{
    (void)state;
    const double A[3] = {10, 12, 17}, B[3] = {-1, 0, 4}, C[3] = {0.5, 0.25, 0}, E[3] = {0.3, -0.1, 0.1};
    const td_oa *oa = doe_array_find("L9");
    int col[3] = {0, 1, 2}, lc[3] = {3, 3, 3};
    td_design d;
    td_error err = {0};
    assert_int_equal(doe_orthogonal(oa, 3, col, lc, NULL, &d, &err), TD_OK);
    double y[9];
    for (int r = 0; r < 9; ++r)
        y[r] = A[d.level[3 * r]] + B[d.level[3 * r + 1]] + C[d.level[3 * r + 2]] + E[d.error_level[r]];
    td_anova a;
    assert_int_equal(anova_compute(&d, y, &a, &err), TD_OK);
    const double *effects[3] = {A, B, C};
    double ss[3];
    for (int f = 0; f < 3; ++f) {
        const double *x = effects[f];
        double m = (x[0] + x[1] + x[2]) / 3;
        ss[f] = 3 * ((x[0] - m) * (x[0] - m) + (x[1] - m) * (x[1] - m) + (x[2] - m) * (x[2] - m));
    }
    double me = (E[0] + E[1] + E[2]) / 3;
    double sse = 3 * ((E[0] - me) * (E[0] - me) + (E[1] - me) * (E[1] - me) + (E[2] - me) * (E[2] - me));
    assert_int_equal(a.error_source, TD_ANOVA_ERROR_COLUMNS);
    assert_int_equal(a.dof_error, 2);
    assert_close(a.SS_error, sse, 1e-12, 1e-12);
    assert_close(a.SS_total, ss[0] + ss[1] + ss[2] + sse, 1e-12, 0);
    for (int f = 0; f < 3; ++f) {
        const td_anova_factor *fa = &a.factor[f];
        assert_close(fa->SS, ss[f], 1e-12, 1e-12);
        assert_int_equal(fa->dof, 2);
        assert_close(fa->F, ss[f] / sse, 1e-10, 0);
        assert_close(fa->p, 1.0 / (1.0 + ss[f] / sse), 1e-10, 0);
        /* level means are the effects plus the mean of the other parts */
        double rest = a.mean - (effects[f][0] + effects[f][1] + effects[f][2]) / 3;
        for (int i = 0; i < 3; ++i) assert_close(fa->k[i], effects[f][i] + rest, 1e-12, 1e-12);
    }
    assert_close(a.factor[0].R, 7.0, 1e-12, 0);
    assert_close(a.factor[1].R, 5.0, 1e-12, 0);
    assert_close(a.factor[2].R, 0.5, 1e-12, 0);
    anova_free(&a);

    /* an exactly additive response: zero error, F infinite, p 0 */
    for (int r = 0; r < 9; ++r) y[r] -= E[d.error_level[r]];
    assert_int_equal(anova_compute(&d, y, &a, &err), TD_OK);
    assert_true(a.SS_error == 0.0);  /* rounding floor: exactly zero, not 1e-29 of noise */
    assert_true(isinf(a.factor[0].F));
    assert_close(a.factor[0].p, 0.0, 0, 0);
    anova_free(&a);

    /* and a factor with no effect on an exactly additive response: SS 0, F and p undefined,
       rather than an F of rounding noise over rounding noise (exp(log()) adds an ulp or so of
       noise to each run, as a model computed through intermediate quantities does) */
    for (int r = 0; r < 9; ++r) y[r] = exp(log(16890.298546771573 + 1000.0 * A[d.level[3 * r]] + 0.3 * B[d.level[3 * r + 1]]));
    assert_int_equal(anova_compute(&d, y, &a, &err), TD_OK);
    assert_true(a.factor[2].SS == 0.0);
    assert_true(a.SS_error == 0.0);
    assert_true(isnan(a.factor[2].F));
    assert_true(isnan(a.factor[2].p));
    assert_true(isinf(a.factor[1].F));
    anova_free(&a);
    doe_free(&d);
}

static void test_anova_refuses_missing_response_and_flags_nonorthogonal(void **state)
{
    (void)state;
    int lc[2] = {2, 2}, lv[6] = {0, 0, 1, 0, 0, 1};
    td_design d;
    td_error err = {0};
    assert_int_equal(doe_list(2, lc, 3, lv, &d, &err), TD_OK);
    double y[3] = {1.0, 2.0, 4.0};
    td_anova a;
    assert_int_equal(anova_compute(&d, y, &a, &err), TD_OK);
    assert_false(a.is_orthogonal);
    assert_true(isnan(a.factor[0].SS));
    assert_close(a.factor[0].R, 2.5 - 2.0, 1e-12, 0); /* level 1: runs 1 and 3, (1+4)/2; level 2: run 2 */
    anova_free(&a);
    y[1] = NAN;
    assert_int_equal(anova_compute(&d, y, &a, &err), TD_ERR_RUNTIME);
    assert_non_null(strstr(err.msg, "run 2"));
    doe_free(&d);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_anova_montgomery_plasma_etch),
        cmocka_unit_test(test_anova_montgomery_battery_life_main_effects),
        cmocka_unit_test(test_anova_l9_additive_known_sums_of_squares),
        cmocka_unit_test(test_anova_refuses_missing_response_and_flags_nonorthogonal),
    };
    return cmocka_run_group_tests_name("anova", tests, NULL, NULL);
}

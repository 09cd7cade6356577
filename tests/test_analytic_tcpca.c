/* tests/test_analytic_tcpca.c: the weeder paper's TCPCA model (src/analytic/tcpca.h) against its
 * own Table 2 and against properties of eqs (2)-(6) that hold whatever the code does. */
#include "test_util.h"

#include <stdlib.h>
#include <string.h>

#include "analytic/tcpca.h"
#include "core/core.h"

/* weeder-exciter Table 2: V_c(max) (m/s), V_c(test) (m/s), H_R (mm), TCPCA (m/s^2) */
static const double table2[9][4] = {
    {0.32, 0.30, 20, 4.50}, {0.39, 0.35, 30, 4.08}, {0.45, 0.40, 40, 4.00},
    {0.50, 0.45, 50, 4.05}, {0.55, 0.50, 60, 4.16}, {0.59, 0.55, 70, 4.32},
    {0.63, 0.60, 80, 4.50}, {0.67, 0.65, 90, 4.69}, {0.71, 0.70, 100, 4.90},
};

static void test_tcpca_table2_every_row(void **state)
{
    (void)state;
    td_tcpca_params p = tcpca_params_default();
    for (int i = 0; i < 9; ++i) {
        td_tcpca_group g = {table2[i][1], table2[i][2] / 1000.0};
        td_tcpca_result r = tcpca_evaluate(&p, &g);
        assert_close(r.v_max_table, table2[i][0], 0.0, 1e-12);    /* V_max column, 2 decimals */
        assert_close(r.a_c_table_2dp, table2[i][3], 0.0, 1e-12);  /* TCPCA column, 2 decimals */
        /* the column is V^2/H_R, half of eq (2)'s 2V^2/H_R */
        assert_close(r.a_c_eq2, 2.0 * r.a_c_table, 1e-15, 0.0);
        assert_close(r.a_c_table, g.speed * g.speed / g.exciter_height, 1e-15, 0.0);
        /* the test speeds respect the bound of section 2.4 (eq 2's a_c <= g); group 9 sits on
           it: 0.70 m/s = sqrt(9.8 x 0.1 / 2) exactly, so eq (7)'s strict "<" fails there */
        if (i < 8) {
            assert_true(r.speed_below_vmax);
            assert_true(r.a_c_eq2 < p.g);
        } else {
            assert_false(r.speed_below_vmax);
            assert_close(r.a_c_eq2, p.g, 1e-12, 0.0);
        }
        assert_true(r.height_in_range);
        /* eq (7): each test speed lies above the previous group's bound */
        if (i > 0) assert_true(g.speed > tcpca_vmax(p.g, table2[i - 1][2] / 1000.0));
    }
}

static void test_tcpca_vmax_is_where_eq2_reaches_g(void **state)
{
    (void)state;
    td_tcpca_params p = tcpca_params_default();
    for (double H = 0.02; H <= 0.1001; H += 0.01) {
        double v = tcpca_vmax(p.g, H);
        assert_close(2.0 * v * v / H, p.g, 1e-14, 0.0);
    }
}

static void test_tcpca_accel_limits(void **state)
{
    (void)state;
    td_tcpca_params p = tcpca_params_default();
    /* level chassis: no vertical component whatever a_c (eq 4, sin 0 = 0) */
    assert_close(tcpca_accel(&p, 0.0, 4.5).a_y, 0.0, 0.0, 1e-15);
    /* at a_c = g cos(alpha) the normal acceleration vanishes: only gravity's tangential part left */
    double a = 0.2;
    td_tcpca_accel r = tcpca_accel(&p, a, p.g * cos(a));
    assert_close(r.a_n, 0.0, 0.0, 1e-14);
    assert_close(r.a_t, p.g * sin(a), 1e-14, 0.0);
    assert_close(r.a_y, p.g * sin(a) * sin(a), 1e-14, 0.0);
    assert_false(tcpca_is_effective(&p, a, p.g * cos(a) + 1e-9));
    assert_true(tcpca_is_effective(&p, a, p.g * cos(a) - 1e-3));
}

static void test_tcpca_pitch_bounds_match_section_2_4(void **state)
{
    (void)state;
    td_tcpca_params p = tcpca_params_default();
    /* the paper: alpha_Pmax in (0.02 pi, 0.11 pi) over H_R = 20 ... 100 mm */
    double lo = tcpca_alpha_max(&p, 0.02) / TD_PI, hi = atan(0.1 / p.l_qp) / TD_PI;
    assert_true(lo > 0.02 && lo < 0.03);
    assert_close(hi, 0.11, 0.0, 0.001);
}

static void test_tcpca_interval_brackets_dense_samples(void **state)
{
    (void)state;
    td_tcpca_params p = tcpca_params_default();
    for (int i = 0; i < 9; ++i) {
        td_tcpca_group g = {table2[i][1], table2[i][2] / 1000.0};
        td_tcpca_result r = tcpca_evaluate(&p, &g);
        double smin = INFINITY, smax = -INFINITY;
        for (int k = 0; k <= 100000; ++k) {
            double a = p.alpha_min + (r.alpha_max - p.alpha_min) * k / 100000.0;
            double v = tcpca_accel(&p, a, r.a_c_eq2).a_y;
            if (v < smin) smin = v;
            if (v > smax) smax = v;
        }
        assert_true(r.ay_min_eq2 <= smin + 1e-12);
        assert_true(r.ay_max_eq2 >= smax - 1e-12);
        assert_close(r.ay_min_eq2, smin, 0.0, 1e-6);
        assert_close(r.ay_max_eq2, smax, 0.0, 1e-6);
    }
}

static void test_tcpca_eq6_correction_is_affine(void **state)
{
    (void)state;
    td_tcpca_params p = tcpca_params_default();
    td_tcpca_group g = {0.5, 0.06};
    td_tcpca_result r0 = tcpca_evaluate(&p, &g);
    p.xi = 0.5;
    p.a_yE = 1.25;
    td_tcpca_result r1 = tcpca_evaluate(&p, &g);
    assert_close(r1.ay_min_eq2, 0.5 * r0.ay_min_eq2 + 1.25, 0.0, 1e-9);
    assert_close(r1.ay_max_eq2, 0.5 * r0.ay_max_eq2 + 1.25, 0.0, 1e-9);
}

static void test_tcpca_surface_csv_has_every_point(void **state)
{
    (void)state;
    td_tcpca_params p = tcpca_params_default();
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    tcpca_surface_csv(f, &p, 11, 7);
    fclose(f);
    int lines = 0;
    for (size_t i = 0; i < len; ++i) lines += buf[i] == '\n';
    assert_int_equal(lines, 1 + 11 * 7);
    assert_non_null(strstr(buf, "alpha_p_rad,a_c_m_s2"));
    free(buf);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tcpca_table2_every_row),
        cmocka_unit_test(test_tcpca_vmax_is_where_eq2_reaches_g),
        cmocka_unit_test(test_tcpca_accel_limits),
        cmocka_unit_test(test_tcpca_pitch_bounds_match_section_2_4),
        cmocka_unit_test(test_tcpca_interval_brackets_dense_samples),
        cmocka_unit_test(test_tcpca_eq6_correction_is_affine),
        cmocka_unit_test(test_tcpca_surface_csv_has_every_point),
    };
    return cmocka_run_group_tests_name("analytic_tcpca", tests, NULL, NULL);
}

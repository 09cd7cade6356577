/* tests/test_math.c: vec3/quat/mat3 identities and the STEP ramp. */
#include "test_util.h"

#include "core/core.h"
#include "quat.h"

static void test_quat_rotation_matches_matrix(void **state)
{
    (void)state;
    td_rng r = td_rng_seed(7);
    for (int i = 0; i < 1000; ++i) {
        td_quat q = quat_normalize(quat(td_rng_uniform(&r, -1, 1), td_rng_uniform(&r, -1, 1),
                                        td_rng_uniform(&r, -1, 1), td_rng_uniform(&r, -1, 1)));
        td_vec3 v = v3(td_rng_uniform(&r, -2, 2), td_rng_uniform(&r, -2, 2), td_rng_uniform(&r, -2, 2));
        td_vec3 a = quat_rotate(q, v);
        td_vec3 b = m3_mul_v(quat_to_mat3(q), v);
        assert_close(a.x, b.x, 0, 1e-14);
        assert_close(a.y, b.y, 0, 1e-14);
        assert_close(a.z, b.z, 0, 1e-14);
        td_vec3 back = quat_rotate_inv(q, a);
        assert_close(back.x, v.x, 0, 1e-14);
        assert_close(v3_len(a), v3_len(v), 1e-14, 0);
    }
}

static void test_quat_integrate_constant_spin(void **state)
{
    (void)state;
    /* spinning at 2 rad/s about z for 1 s in 1000 steps turns by exactly 2 rad */
    td_quat q = quat_identity();
    td_vec3 w = v3(0, 0, 2.0);
    for (int i = 0; i < 1000; ++i) q = quat_integrate(q, w, 1e-3);
    assert_close(quat_twist_angle(q, v3(0, 0, 1)), 2.0, 1e-12, 0);
}

/* exp(phi) q by the half angle's series (quat_exp_mul, the implicit step's rotation) against the
   sine and cosine of quat_integrate, either side of the switch at a half angle of 1e-2 rad; and
   2 rad about z in 1000 turns of 2 mrad */
static void test_quat_exp_mul_matches_integrate(void **state)
{
    (void)state;
    td_quat q = quat_normalize(quat(0.3, -0.5, 0.7, 0.2));
    const double angles[6] = {1e-13, 1e-9, 1e-5, 1e-3, 0.0199, 0.0201};
    for (int i = 0; i < 6; ++i)
        for (int a = 0; a < 3; ++a) {
            td_vec3 phi = v3_scale(v3_normalize(v3(a == 0 ? 1.0 : 0.2, a == 1 ? 1.0 : -0.4, a == 2 ? 1.0 : 0.3)), angles[i]);
            td_quat e = quat_exp_mul(phi, q), r = quat_integrate(q, phi, 1.0);
            assert_close(e.w, r.w, 0, 2e-16);
            assert_close(e.x, r.x, 0, 2e-16);
            assert_close(e.y, r.y, 0, 2e-16);
            assert_close(e.z, r.z, 0, 2e-16);
        }
    td_quat p = quat_identity();
    for (int i = 0; i < 1000; ++i) p = quat_exp_mul(v3(0, 0, 2e-3), p);
    assert_close(quat_twist_angle(p, v3(0, 0, 1)), 2.0, 1e-12, 0);
}

static void test_mat3_inverse(void **state)
{
    (void)state;
    td_mat3 a = {{{4, 1, 0.5}, {1, 3, 0.2}, {0.5, 0.2, 2}}};
    td_mat3 p = m3_mul(a, m3_inverse(a));
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) assert_close(p.m[i][j], i == j ? 1.0 : 0.0, 0, 1e-14);
}

static void test_step_ramp(void **state)
{
    (void)state;
    /* RecurDyn STEP(t, 1, 0, 3, 10): ends hold, midpoint is the mean, slope zero at both ends */
    assert_close(td_step(0.5, 1, 0, 3, 10), 0.0, 0, 0);
    assert_close(td_step(1.0, 1, 0, 3, 10), 0.0, 0, 0);
    assert_close(td_step(2.0, 1, 0, 3, 10), 5.0, 1e-15, 0);
    assert_close(td_step(3.0, 1, 0, 3, 10), 10.0, 0, 0);
    assert_close(td_step(9.0, 1, 0, 3, 10), 10.0, 0, 0);
    /* s = 1/4: 0 + 10 * (1/16) * (3 - 1/2) = 1.5625 */
    assert_close(td_step(1.5, 1, 0, 3, 10), 1.5625, 1e-15, 0);
    /* the rate is the derivative: central difference */
    double h = 1e-6;
    for (double t = 1.1; t < 3.0; t += 0.3) {
        double fd = (td_step(t + h, 1, 0, 3, 10) - td_step(t - h, 1, 0, 3, 10)) / (2 * h);
        assert_close(td_step_rate(t, 1, 0, 3, 10), fd, 1e-7, 1e-9);
    }
    assert_close(td_step_rate(1.0, 1, 0, 3, 10), 0.0, 0, 0);
    assert_close(td_step_rate(3.0, 1, 0, 3, 10), 0.0, 0, 0);
}

/* td_fmin / td_fmax (kernels/vec3.h) stand in for fmin / fmax in the hot paths: the same value
   as libm's for every pair, infinities and one NaN included (the other argument), the same bits
   wherever C fixes them. Left open by C (Annex F) and so not compared bit for bit: which zero a tie
   of +0 and -0 gives and which of two NaNs comes back; GCC itself picks those by the order it
   puts a call's operands in (it treats fmin as commutative), so a call site never fixed them. */
static void test_fmin_fmax_inline_match_libm(void **state)
{
    (void)state;
    const double special[] = {0.0, -0.0, 1.0, -1.0, 1e-310, -1e-310, INFINITY, -INFINITY, NAN, -NAN, 3.5, 3.5};
    const int ns = (int)(sizeof special / sizeof special[0]);
    td_rng r = td_rng_seed(5);
    /* libm's own, through a pointer: the compiler may inline or reorder a direct call */
    double (*volatile lib_fmin)(double, double) = fmin, (*volatile lib_fmax)(double, double) = fmax;
    int compared = 0, open = 0;
    for (int i = 0; i < ns + 2000; ++i)
        for (int j = 0; j < ns + 2; ++j) {
            double a = i < ns ? special[i] : td_rng_uniform(&r, -2, 2), b = j < ns ? special[j] : td_rng_uniform(&r, -2, 2);
            if (j == ns) b = a;   /* ties */
            if (j == ns + 1) b = -a;
            double m1 = lib_fmin(a, b), m2 = td_fmin(a, b), x1 = lib_fmax(a, b), x2 = td_fmax(a, b);
            if ((a == 0.0 && b == 0.0) || (isnan(a) && isnan(b))) {
                /* C leaves the choice open: a zero for zeros, a NaN for NaNs */
                assert_true(isnan(a) ? isnan(m2) && isnan(x2) : m2 == 0.0 && x2 == 0.0);
                ++open;
                continue;
            }
            assert_memory_equal(&m1, &m2, sizeof m1);
            assert_memory_equal(&x1, &x2, sizeof x1);
            ++compared;
        }
    assert_true(compared > 20000 && open > 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_quat_rotation_matches_matrix),
        cmocka_unit_test(test_quat_integrate_constant_spin),
        cmocka_unit_test(test_quat_exp_mul_matches_integrate),
        cmocka_unit_test(test_fmin_fmax_inline_match_libm),
        cmocka_unit_test(test_mat3_inverse),
        cmocka_unit_test(test_step_ramp),
    };
    return cmocka_run_group_tests_name("math", tests, NULL, NULL);
}

/* tests/test_doe.c: the standard orthogonal arrays are orthogonal, factorial and list designs are
 * what they say, bad designs are refused, and the mining paper's Table 2 is an L16(4^5) design. */
#include "test_util.h"

#include <string.h>

#include "study/doe.h"

/* Strength 2: in every pair of columns every pair of levels occurs run_count / levels^2 times, and
   every level occurs run_count / levels times in each column. */
static void test_doe_arrays_are_orthogonal(void **state)
{
    (void)state;
    const char *expected[] = {"L4(2^3)", "L8(2^7)", "L9(3^4)", "L16(4^5)"};
    const int runs[] = {4, 8, 9, 16}, cols[] = {3, 7, 4, 5}, levels[] = {2, 2, 3, 4};
    assert_int_equal(doe_array_count(), 4);
    for (int i = 0; i < 4; ++i) {
        const td_oa *a = doe_array_find(expected[i]);
        assert_non_null(a);
        assert_ptr_equal(a, doe_array_at(i));
        assert_int_equal(a->run_count, runs[i]);
        assert_int_equal(a->column_count, cols[i]);
        assert_int_equal(a->level_count, levels[i]);
        int L = a->level_count;
        for (int c = 0; c < a->column_count; ++c) {
            int n[4] = {0};
            for (int r = 0; r < a->run_count; ++r) {
                int l = doe_array_level(a, r, c);
                assert_in_range(l, 1, L);
                n[l - 1]++;
            }
            for (int l = 0; l < L; ++l) assert_int_equal(n[l], a->run_count / L);
            for (int c2 = c + 1; c2 < a->column_count; ++c2) {
                int nn[16] = {0};
                for (int r = 0; r < a->run_count; ++r)
                    nn[(doe_array_level(a, r, c) - 1) * L + doe_array_level(a, r, c2) - 1]++;
                for (int k = 0; k < L * L; ++k) assert_int_equal(nn[k], a->run_count / (L * L));
            }
        }
        /* no two runs are the same */
        for (int r = 0; r < a->run_count; ++r)
            for (int r2 = r + 1; r2 < a->run_count; ++r2)
                assert_true(memcmp(a->table + r * a->column_count, a->table + r2 * a->column_count,
                                   (size_t)a->column_count) != 0);
    }
    assert_ptr_equal(doe_array_find("L9"), doe_array_find("L9(3^4)"));
    assert_null(doe_array_find("L27"));
}

static void test_doe_factorial_enumerates_every_combination_once(void **state)
{
    (void)state;
    int lc[3] = {2, 3, 4};
    td_design d;
    td_error err = {0};
    assert_int_equal(doe_factorial(3, lc, 1000, &d, &err), TD_OK);
    assert_int_equal(d.run_count, 24);
    assert_int_equal(d.error_count, 0);
    int seen[24] = {0};
    for (int r = 0; r < 24; ++r) {
        const int *l = d.level + 3 * r;
        seen[(l[0] * 3 + l[1]) * 4 + l[2]]++;
    }
    for (int i = 0; i < 24; ++i) assert_int_equal(seen[i], 1);
    /* last factor fastest, first slowest */
    assert_int_equal(d.level[3 * 1 + 2], 1);
    assert_int_equal(d.level[3 * 12 + 0], 1);
    assert_true(doe_is_orthogonal(&d));
    doe_free(&d);

    int one[2] = {3, 1};
    assert_int_equal(doe_factorial(2, one, 1000, &d, &err), TD_ERR_INPUT);
    td_error_clear(&err);
    int big[3] = {100, 100, 100};
    assert_int_equal(doe_factorial(3, big, 10000, &d, &err), TD_ERR_INPUT);
    assert_non_null(strstr(err.msg, "more than 10000 runs"));
}

/* The mining paper's Table 2 (seeds/miner-tension.txt): levels of pretension, sprocket speed and
   road in its printed run order. It is columns 2, 3 and 5 of L16(4^5) with the rows reordered. */
static const int miner_table2[16][3] = {
    {1, 4, 3}, {2, 4, 1}, {3, 3, 3}, {1, 2, 4}, {4, 4, 4}, {4, 1, 2}, {3, 2, 1}, {1, 3, 2},
    {2, 3, 4}, {4, 3, 1}, {3, 1, 4}, {3, 4, 2}, {1, 1, 1}, {2, 2, 2}, {2, 1, 3}, {4, 2, 3},
};

static void test_doe_l16_expresses_the_miner_table2_design(void **state)
{
    (void)state;
    const td_oa *a = doe_array_find("L16");
    int col[3] = {1, 2, 4}, lc[3] = {4, 4, 4}, order[16];
    /* find each printed run among the array's rows */
    for (int r = 0; r < 16; ++r) {
        order[r] = -1;
        for (int row = 0; row < 16; ++row)
            if (doe_array_level(a, row, 1) == miner_table2[r][0] && doe_array_level(a, row, 2) == miner_table2[r][1] &&
                doe_array_level(a, row, 4) == miner_table2[r][2])
                order[r] = row;
        assert_true(order[r] >= 0);
    }
    td_design d;
    td_error err = {0};
    assert_int_equal(doe_orthogonal(a, 3, col, lc, order, &d, &err), TD_OK);
    assert_int_equal(d.error_count, 2);
    assert_int_equal(d.error_column[0], 1);
    assert_int_equal(d.error_column[1], 4);
    for (int r = 0; r < 16; ++r)
        for (int f = 0; f < 3; ++f) assert_int_equal(d.level[3 * r + f] + 1, miner_table2[r][f]);
    assert_true(doe_is_orthogonal(&d));
    doe_free(&d);

    /* the same rows as a list design are orthogonal too (no unassigned columns then) */
    int lv[48];
    for (int r = 0; r < 16; ++r)
        for (int f = 0; f < 3; ++f) lv[3 * r + f] = miner_table2[r][f] - 1;
    assert_int_equal(doe_list(3, lc, 16, lv, &d, &err), TD_OK);
    assert_true(doe_is_orthogonal(&d));
    doe_free(&d);
}

static void test_doe_refuses_bad_orthogonal_assignments(void **state)
{
    (void)state;
    const td_oa *a = doe_array_find("L9");
    td_design d;
    td_error err = {0};
    int lc3[2] = {3, 3}, lc2[2] = {3, 2};
    int same[2] = {0, 0}, out[2] = {0, 4}, ok[2] = {0, 1};
    assert_int_equal(doe_orthogonal(a, 2, same, lc3, NULL, &d, &err), TD_ERR_INPUT);
    assert_non_null(strstr(err.msg, "already taken"));
    td_error_clear(&err);
    assert_int_equal(doe_orthogonal(a, 2, out, lc3, NULL, &d, &err), TD_ERR_INPUT);
    assert_non_null(strstr(err.msg, "expected 1..4"));
    td_error_clear(&err);
    assert_int_equal(doe_orthogonal(a, 2, ok, lc2, NULL, &d, &err), TD_ERR_INPUT);
    assert_non_null(strstr(err.msg, "needs 3"));
    td_error_clear(&err);
    int order[9] = {0, 1, 2, 3, 4, 5, 6, 7, 7};
    assert_int_equal(doe_orthogonal(a, 2, ok, lc3, order, &d, &err), TD_ERR_INPUT);
    assert_non_null(strstr(err.msg, "run order"));
}

/* A one-factor-at-a-time list is not orthogonal: its main effects are confounded with the
   baseline, and doe_is_orthogonal must say so (else ANOVA would report wrong SS). */
static void test_doe_list_one_at_a_time_is_not_orthogonal(void **state)
{
    (void)state;
    int lc[2] = {2, 2}, lv[6] = {0, 0, 1, 0, 0, 1};
    td_design d;
    td_error err = {0};
    assert_int_equal(doe_list(2, lc, 3, lv, &d, &err), TD_OK);
    assert_false(doe_is_orthogonal(&d));
    doe_free(&d);
    int bad[2] = {0, 2};
    assert_int_equal(doe_list(2, lc, 1, bad, &d, &err), TD_ERR_INPUT);
    assert_non_null(strstr(err.msg, "run 1, factor 2: level 3, expected 1..2"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_doe_arrays_are_orthogonal),
        cmocka_unit_test(test_doe_factorial_enumerates_every_combination_once),
        cmocka_unit_test(test_doe_l16_expresses_the_miner_table2_design),
        cmocka_unit_test(test_doe_refuses_bad_orthogonal_assignments),
        cmocka_unit_test(test_doe_list_one_at_a_time_is_not_orthogonal),
    };
    return cmocka_run_group_tests_name("doe", tests, NULL, NULL);
}

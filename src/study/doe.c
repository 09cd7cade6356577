/* src/study/doe.c: full factorial, list and orthogonal-array designs (see doe.h).
 *
 * The arrays are Taguchi's standard tables (Taguchi, System of Experimental Design, 1987; the same
 * tables in Roy, A Primer on the Taguchi Method, 2nd ed., 2010, appendix). L4, L8 are the
 * two-level arrays of the Plackett-Burman/Yates family, L9 and L16 are built on GF(3) and GF(4).
 * tests/test_doe.c checks each for strength 2 (every pair of columns holds every level pair
 * equally often), so a typo in a table cannot pass silently.
 */
#include "doe.h"

#include <stdio.h>
#include <string.h>

static const signed char td_l4[4 * 3] = {
    1, 1, 1,
    1, 2, 2,
    2, 1, 2,
    2, 2, 1,
};

static const signed char td_l8[8 * 7] = {
    1, 1, 1, 1, 1, 1, 1,
    1, 1, 1, 2, 2, 2, 2,
    1, 2, 2, 1, 1, 2, 2,
    1, 2, 2, 2, 2, 1, 1,
    2, 1, 2, 1, 2, 1, 2,
    2, 1, 2, 2, 1, 2, 1,
    2, 2, 1, 1, 2, 2, 1,
    2, 2, 1, 2, 1, 1, 2,
};

static const signed char td_l9[9 * 4] = {
    1, 1, 1, 1,
    1, 2, 2, 2,
    1, 3, 3, 3,
    2, 1, 2, 3,
    2, 2, 3, 1,
    2, 3, 1, 2,
    3, 1, 3, 2,
    3, 2, 1, 3,
    3, 3, 2, 1,
};

static const signed char td_l16[16 * 5] = {
    1, 1, 1, 1, 1,
    1, 2, 2, 2, 2,
    1, 3, 3, 3, 3,
    1, 4, 4, 4, 4,
    2, 1, 2, 3, 4,
    2, 2, 1, 4, 3,
    2, 3, 4, 1, 2,
    2, 4, 3, 2, 1,
    3, 1, 3, 4, 2,
    3, 2, 4, 3, 1,
    3, 3, 1, 2, 4,
    3, 4, 2, 1, 3,
    4, 1, 4, 2, 3,
    4, 2, 3, 1, 4,
    4, 3, 2, 4, 1,
    4, 4, 1, 3, 2,
};

static const td_oa td_arrays[] = {
    {"L4", "L4(2^3)", 4, 3, 2, td_l4},
    {"L8", "L8(2^7)", 8, 7, 2, td_l8},
    {"L9", "L9(3^4)", 9, 4, 3, td_l9},
    {"L16", "L16(4^5)", 16, 5, 4, td_l16},
};

int doe_array_count(void) { return TD_COUNT(td_arrays); }
const td_oa *doe_array_at(int i) { return (i >= 0 && i < TD_COUNT(td_arrays)) ? &td_arrays[i] : NULL; }

const td_oa *doe_array_find(const char *name)
{
    for (int i = 0; i < TD_COUNT(td_arrays); ++i)
        if (strcmp(name, td_arrays[i].name) == 0 || strcmp(name, td_arrays[i].full_name) == 0)
            return &td_arrays[i];
    return NULL;
}

static void doe_alloc(td_design *d, int run_count, int factor_count, int error_count)
{
    memset(d, 0, sizeof *d);
    d->run_count = run_count;
    d->factor_count = factor_count;
    d->level_count = td_calloc((size_t)factor_count + 1, sizeof(int));
    d->level = td_calloc((size_t)run_count * (size_t)factor_count + 1, sizeof(int));
    d->error_count = error_count;
    d->error_level_count = td_calloc((size_t)error_count + 1, sizeof(int));
    d->error_level = td_calloc((size_t)run_count * (size_t)error_count + 1, sizeof(int));
    d->error_column = td_calloc((size_t)error_count + 1, sizeof(int));
}

void doe_free(td_design *d)
{
    if (!d) return;
    td_free(d->level_count);
    td_free(d->level);
    td_free(d->error_level_count);
    td_free(d->error_level);
    td_free(d->error_column);
    memset(d, 0, sizeof *d);
}

td_status doe_factorial(int factor_count, const int *level_count, int max_runs, td_design *d,
                        td_error *err)
{
    if (factor_count < 1) return td_error_set(err, TD_ERR_INPUT, "a factorial design needs at least one factor");
    long runs = 1;
    for (int f = 0; f < factor_count; ++f) {
        if (level_count[f] < 2)
            return td_error_set(err, TD_ERR_INPUT, "factor %d has %d level(s), expected at least 2", f + 1,
                                level_count[f]);
        runs *= level_count[f];
        if (runs > max_runs)
            return td_error_set(err, TD_ERR_INPUT, "the full factorial has more than %d runs", max_runs);
    }
    doe_alloc(d, (int)runs, factor_count, 0);
    memcpy(d->level_count, level_count, (size_t)factor_count * sizeof(int));
    /* run index written in mixed radix, last factor the fastest digit */
    for (int r = 0; r < d->run_count; ++r) {
        int rest = r;
        for (int f = factor_count - 1; f >= 0; --f) {
            d->level[r * factor_count + f] = rest % level_count[f];
            rest /= level_count[f];
        }
    }
    return TD_OK;
}

td_status doe_list(int factor_count, const int *level_count, int run_count, const int *levels,
                   td_design *d, td_error *err)
{
    if (factor_count < 1 || run_count < 1)
        return td_error_set(err, TD_ERR_INPUT, "a list design needs at least one factor and one run");
    for (int r = 0; r < run_count; ++r)
        for (int f = 0; f < factor_count; ++f) {
            int l = levels[r * factor_count + f];
            if (l < 0 || l >= level_count[f])
                return td_error_set(err, TD_ERR_INPUT, "run %d, factor %d: level %d, expected 1..%d", r + 1,
                                    f + 1, l + 1, level_count[f]);
        }
    doe_alloc(d, run_count, factor_count, 0);
    memcpy(d->level_count, level_count, (size_t)factor_count * sizeof(int));
    memcpy(d->level, levels, (size_t)run_count * (size_t)factor_count * sizeof(int));
    return TD_OK;
}

td_status doe_orthogonal(const td_oa *a, int factor_count, const int *column, const int *level_count,
                         const int *run_order, td_design *d, td_error *err)
{
    if (factor_count < 1 || factor_count > a->column_count)
        return td_error_set(err, TD_ERR_INPUT, "%s has %d columns, got %d factors", a->full_name,
                            a->column_count, factor_count);
    bool used[64] = {false};
    for (int f = 0; f < factor_count; ++f) {
        if (column[f] < 0 || column[f] >= a->column_count)
            return td_error_set(err, TD_ERR_INPUT, "factor %d: column %d, expected 1..%d of %s", f + 1,
                                column[f] + 1, a->column_count, a->full_name);
        if (used[column[f]])
            return td_error_set(err, TD_ERR_INPUT, "factor %d: column %d of %s is already taken", f + 1,
                                column[f] + 1, a->full_name);
        used[column[f]] = true;
        if (level_count[f] != a->level_count)
            return td_error_set(err, TD_ERR_INPUT, "factor %d has %d levels, %s needs %d", f + 1,
                                level_count[f], a->full_name, a->level_count);
    }
    if (run_order) {
        bool seen[64] = {false};
        for (int r = 0; r < a->run_count; ++r) {
            int row = run_order[r];
            if (row < 0 || row >= a->run_count || seen[row])
                return td_error_set(err, TD_ERR_INPUT,
                                    "run order: entry %d is row %d, expected each of rows 1..%d once", r + 1,
                                    row + 1, a->run_count);
            seen[row] = true;
        }
    }
    doe_alloc(d, a->run_count, factor_count, a->column_count - factor_count);
    for (int f = 0; f < factor_count; ++f) d->level_count[f] = a->level_count;
    int e = 0;
    for (int c = 0; c < a->column_count; ++c)
        if (!used[c]) {
            d->error_column[e] = c + 1;
            d->error_level_count[e] = a->level_count;
            ++e;
        }
    for (int r = 0; r < a->run_count; ++r) {
        int row = run_order ? run_order[r] : r;
        for (int f = 0; f < factor_count; ++f)
            d->level[r * factor_count + f] = doe_array_level(a, row, column[f]) - 1;
        for (int k = 0; k < d->error_count; ++k)
            d->error_level[r * d->error_count + k] = doe_array_level(a, row, d->error_column[k] - 1) - 1;
    }
    return TD_OK;
}

/* Column j of the design with unassigned columns appended after the factors. */
static int doe_column_level(const td_design *d, int r, int j, int *levels)
{
    if (j < d->factor_count) {
        *levels = d->level_count[j];
        return d->level[r * d->factor_count + j];
    }
    j -= d->factor_count;
    *levels = d->error_level_count[j];
    return d->error_level[r * d->error_count + j];
}

bool doe_is_orthogonal(const td_design *d)
{
    int cols = d->factor_count + d->error_count;
    int n = d->run_count;
    for (int a = 0; a < cols; ++a) {
        int la = 0;
        doe_column_level(d, 0, a, &la);
        int *na = td_calloc((size_t)la, sizeof(int));
        for (int r = 0; r < n; ++r) na[doe_column_level(d, r, a, &la)]++;
        bool ok = true;
        for (int i = 0; i < la; ++i) ok = ok && na[i] > 0;
        for (int b = a + 1; ok && b < cols; ++b) {
            int lb = 0;
            doe_column_level(d, 0, b, &lb);
            int *nb = td_calloc((size_t)lb, sizeof(int));
            int *nab = td_calloc((size_t)la * (size_t)lb, sizeof(int));
            for (int r = 0; r < n; ++r) {
                int i = doe_column_level(d, r, a, &la), j = doe_column_level(d, r, b, &lb);
                nb[j]++;
                nab[i * lb + j]++;
            }
            for (int i = 0; i < la && ok; ++i)
                for (int j = 0; j < lb && ok; ++j) ok = (long)nab[i * lb + j] * n == (long)na[i] * nb[j];
            td_free(nb);
            td_free(nab);
        }
        td_free(na);
        if (!ok) return false;
    }
    return true;
}

/* src/study/doe.h: designs of experiments for `trackdem sweep` (SPEC 2.9).
 *
 * A design is a table of level indices, one row per run and one column per factor. Three kinds:
 *  - full factorial: every combination, the first factor varying slowest;
 *  - list: rows given one by one (a published design copied as it stands);
 *  - orthogonal array: Taguchi's standard L4(2^3), L8(2^7), L9(3^4), L16(4^5), each factor in a
 *    column of the array; the columns left unassigned are kept, because their sums of squares are
 *    the error term of the ANOVA (src/study/anova.c).
 * Level indices are 0-based here; sweep files and printed tables use the papers' 1-based numbers.
 */
#ifndef TD_DOE_H
#define TD_DOE_H

#include <stdbool.h>

#include "core/core.h"

/* A standard orthogonal array: runs x columns of 1-based levels, as printed in Taguchi's tables. */
typedef struct td_oa {
    const char *name;       /* "L16" */
    const char *full_name;  /* "L16(4^5)" */
    int run_count;
    int column_count;
    int level_count;        /* every column of these arrays has the same number of levels */
    const signed char *table; /* run_count x column_count, row-major, levels 1..level_count */
} td_oa;

typedef struct td_design {
    int run_count;
    int factor_count;
    int *level_count;     /* [factor_count] levels of each factor */
    int *level;           /* [run_count x factor_count] row-major, 0-based level of each factor */
    int error_count;      /* orthogonal arrays: columns no factor is assigned to */
    int *error_level_count; /* [error_count] */
    int *error_level;     /* [run_count x error_count] row-major, 0-based */
    int *error_column;    /* [error_count] 1-based column number in the array, for the report */
} td_design;

/* The array called name ("L16" or "L16(4^5)"), or NULL. */
const td_oa *doe_array_find(const char *name);
/* Every array this build knows, for messages ("L4(2^3), L8(2^7), ..."). */
int doe_array_count(void);
const td_oa *doe_array_at(int i);
/* 1-based level of run r (0-based) in column c (0-based). */
static inline int doe_array_level(const td_oa *a, int r, int c) { return a->table[r * a->column_count + c]; }

/* Full factorial over level_count[0..factor_count); the last factor varies fastest. Fails (input)
   when a factor has fewer than 2 levels or the design would have more than max_runs runs. */
td_status doe_factorial(int factor_count, const int *level_count, int max_runs, td_design *d,
                        td_error *err);
/* A list design from run_count rows of 0-based levels (copied). Rows are checked against
   level_count. */
td_status doe_list(int factor_count, const int *level_count, int run_count, const int *levels,
                   td_design *d, td_error *err);
/* Factor f goes in column column[f] (0-based, distinct) of array a; every factor must have
   a->level_count levels. run_order (may be NULL) lists the array's rows (0-based) in the order the
   runs are to be made and reported, e.g. the order a paper printed them; it must be a permutation. */
td_status doe_orthogonal(const td_oa *a, int factor_count, const int *column, const int *level_count,
                         const int *run_order, td_design *d, td_error *err);
void doe_free(td_design *d);

/* True when every level of every factor occurs equally often and every pair of factors is
   orthogonal (n_ij * N == n_i * n_j for all level pairs), which is what makes main-effect sums of
   squares separable. Unassigned columns count as factors here. */
bool doe_is_orthogonal(const td_design *d);

#endif

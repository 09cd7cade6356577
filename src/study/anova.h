/* src/study/anova.h: range analysis and main-effect ANOVA of one response over a design (SPEC 2.9).
 *
 * Range analysis, as orthogonal tests are reported in the Chinese/Taguchi literature:
 *   K_i = sum of the responses of the runs with the factor at level i,
 *   k_i = K_i / n_i, the level mean (the mining paper's Table 2 calls this mean "K_i"),
 *   R   = max_i k_i - min_i k_i.
 * ANOVA, main effects only (Montgomery, Design and Analysis of Experiments, 8th ed., ch. 3-5):
 *   SS_f = sum_i n_i (k_i - ybar)^2, dof_f = levels - 1, MS = SS/dof, F = MS_f / MS_e,
 *   p = Q_F(F; dof_f, dof_e) from GSL's gsl_cdf_fdist_Q.
 * The error term is the sum of the SS of the unassigned columns of an orthogonal array when there
 * are any (Taguchi's "empty columns"), otherwise the residual SS_T - sum SS_f with
 * dof N - 1 - sum dof_f. Main-effect SS are separable only in an orthogonal design (doe.h); for a
 * design that is not, SS, MS, F and p are NaN and is_orthogonal is false (range analysis is kept).
 * Sums of squares below the rounding floor (anova.c) are set to exactly 0, so an exactly additive
 * response has a zero error term, not one of rounding noise.
 * Every sum runs in run order, so the numbers do not depend on how the runs were distributed.
 */
#ifndef TD_ANOVA_H
#define TD_ANOVA_H

#include <stdbool.h>

#include "core/core.h"
#include "doe.h"

typedef struct td_anova_factor {
    int level_count;
    int *n;          /* [level_count] runs at each level */
    double *K;       /* [level_count] sum of the response at each level, response unit */
    double *k;       /* [level_count] mean of the response at each level, response unit */
    double R;        /* max k - min k, response unit */
    double SS;       /* sum of squares, response unit^2 */
    int dof;
    double MS;       /* SS / dof, response unit^2 */
    double F;        /* MS / MS_error; +inf when the error is 0 and MS is not, NaN when both are 0
                        or there is no error dof */
    double p;        /* P(F' > F) for F' ~ F(dof, dof_error); NaN when F is */
} td_anova_factor;

typedef enum td_anova_error_source {
    TD_ANOVA_ERROR_COLUMNS,   /* unassigned columns of the orthogonal array */
    TD_ANOVA_ERROR_RESIDUAL,  /* SS_T - sum SS_f */
} td_anova_error_source;

typedef struct td_anova {
    int run_count;
    int factor_count;
    td_anova_factor *factor;  /* [factor_count] */
    bool is_orthogonal;
    double mean;              /* grand mean, response unit */
    double SS_total;          /* sum (y - mean)^2 */
    int dof_total;            /* N - 1 */
    td_anova_error_source error_source;
    double SS_error;
    int dof_error;
    double MS_error;          /* NaN when dof_error == 0 */
} td_anova;

/* Analyses responses y[0..d->run_count) (in run order). Fails (runtime) when a response is not
   finite, naming the run. */
td_status anova_compute(const td_design *d, const double *y, td_anova *a, td_error *err);
void anova_free(td_anova *a);

#endif

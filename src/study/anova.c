/* src/study/anova.c: range analysis and main-effect ANOVA (see anova.h for the formulas and sources).
 *
 * Sums of squares are taken as sums of squared deviations from means computed first (two-pass),
 * not as sum y^2 - (sum y)^2/N: responses such as track tensions are ~1e4 N with effects of a few
 * tens of newtons, where the one-pass form loses most of its digits.
 *
 * Rounding floor: a level mean carries a rounding error of a few ulps of max|y|, so a sum of
 * squares below N (64 eps max|y|)^2 cannot be told from zero and is set to exactly 0. Without
 * this, a factor with no effect on an exactly additive response (an analytic model) gets an SS
 * of 1e-22 N^2 against an error of 1e-21 N^2, and an F and p that are pure rounding noise.
 */
#include "anova.h"

#include <float.h>
#include <math.h>
#include <string.h>

#include <gsl/gsl_cdf.h>

/* Level sums, counts, means, range and SS of one column of levels. */
static void anova_column(int run_count, const int *level, int stride, int level_count, const double *y,
                         double mean, td_anova_factor *f)
{
    f->level_count = level_count;
    f->n = td_calloc((size_t)level_count, sizeof(int));
    f->K = td_calloc((size_t)level_count, sizeof(double));
    f->k = td_calloc((size_t)level_count, sizeof(double));
    for (int r = 0; r < run_count; ++r) {
        int l = level[r * stride];
        f->n[l]++;
        f->K[l] += y[r];
    }
    double kmin = INFINITY, kmax = -INFINITY;
    f->SS = 0.0;
    for (int i = 0; i < level_count; ++i) {
        if (f->n[i] == 0) {
            f->k[i] = NAN; /* a level no run visits: no mean, no contribution */
            continue;
        }
        f->k[i] = f->K[i] / f->n[i];
        kmin = fmin(kmin, f->k[i]);
        kmax = fmax(kmax, f->k[i]);
        double dev = f->k[i] - mean;
        f->SS += f->n[i] * dev * dev;
    }
    f->R = kmax - kmin;
    f->dof = level_count - 1;
    f->MS = f->dof > 0 ? f->SS / f->dof : NAN;
}

static void anova_column_free(td_anova_factor *f)
{
    td_free(f->n);
    td_free(f->K);
    td_free(f->k);
}

td_status anova_compute(const td_design *d, const double *y, td_anova *a, td_error *err)
{
    memset(a, 0, sizeof *a);
    int n = d->run_count;
    for (int r = 0; r < n; ++r)
        if (!isfinite(y[r]))
            return td_error_set(err, TD_ERR_RUNTIME, "run %d has no finite response (%g)", r + 1, y[r]);
    a->run_count = n;
    a->factor_count = d->factor_count;
    a->factor = td_calloc((size_t)d->factor_count, sizeof(td_anova_factor));
    a->is_orthogonal = doe_is_orthogonal(d);

    double sum = 0.0;
    for (int r = 0; r < n; ++r) sum += y[r];
    a->mean = sum / n;
    a->SS_total = 0.0;
    for (int r = 0; r < n; ++r) a->SS_total += (y[r] - a->mean) * (y[r] - a->mean);
    a->dof_total = n - 1;

    double ymax = 0.0;
    for (int r = 0; r < n; ++r) ymax = fmax(ymax, fabs(y[r]));
    double floor_ss = n * (64.0 * DBL_EPSILON * ymax) * (64.0 * DBL_EPSILON * ymax);
    if (a->SS_total < floor_ss) a->SS_total = 0.0;

    double ss_factors = 0.0;
    int dof_factors = 0;
    for (int f = 0; f < d->factor_count; ++f) {
        anova_column(n, d->level + f, d->factor_count, d->level_count[f], y, a->mean, &a->factor[f]);
        if (a->factor[f].SS < floor_ss) {
            a->factor[f].SS = 0.0;
            a->factor[f].MS = a->factor[f].dof > 0 ? 0.0 : NAN;
        }
        ss_factors += a->factor[f].SS;
        dof_factors += a->factor[f].dof;
    }

    if (d->error_count > 0) {
        a->error_source = TD_ANOVA_ERROR_COLUMNS;
        a->SS_error = 0.0;
        a->dof_error = 0;
        for (int e = 0; e < d->error_count; ++e) {
            td_anova_factor col;
            anova_column(n, d->error_level + e, d->error_count, d->error_level_count[e], y, a->mean, &col);
            a->SS_error += col.SS;
            a->dof_error += col.dof;
            anova_column_free(&col);
        }
    } else {
        a->error_source = TD_ANOVA_ERROR_RESIDUAL;
        a->SS_error = a->SS_total - ss_factors;
        /* a difference of large sums: below a few ulps of SS_T it is rounding (and may be < 0) */
        if (a->SS_error < 64.0 * DBL_EPSILON * a->SS_total) a->SS_error = 0.0;
        a->dof_error = a->dof_total - dof_factors;
    }
    if (a->SS_error < floor_ss) a->SS_error = 0.0;
    a->MS_error = a->dof_error > 0 ? a->SS_error / a->dof_error : NAN;

    for (int f = 0; f < d->factor_count; ++f) {
        td_anova_factor *fa = &a->factor[f];
        if (!a->is_orthogonal) {
            fa->SS = fa->MS = fa->F = fa->p = NAN;
            continue;
        }
        if (a->dof_error <= 0 || fa->dof <= 0) {
            fa->F = fa->p = NAN;
        } else if (a->MS_error == 0.0) {
            fa->F = fa->MS > 0.0 ? INFINITY : NAN;
            fa->p = fa->MS > 0.0 ? 0.0 : NAN;
        } else {
            fa->F = fa->MS / a->MS_error;
            fa->p = gsl_cdf_fdist_Q(fa->F, fa->dof, a->dof_error);
        }
    }
    if (!a->is_orthogonal) a->SS_error = a->MS_error = NAN;
    return TD_OK;
}

void anova_free(td_anova *a)
{
    if (!a) return;
    for (int f = 0; f < a->factor_count; ++f) anova_column_free(&a->factor[f]);
    td_free(a->factor);
    memset(a, 0, sizeof *a);
}

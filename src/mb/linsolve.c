/* src/mb/linsolve.c: KLU behind linsolve.h. Only this file sees klu.h. */
#include "linsolve.h"

#include <stdbool.h>

#include <klu.h>

struct td_linsolve {
    klu_common common;
    klu_symbolic *symbolic;
    klu_numeric *numeric;
    int n;
    const int *Ap, *Ai;
    int since_check;  /* refactorisations since the last pivot-growth check */
    td_linsolve_stats stats;
};

/* Below this reciprocal pivot growth a refactorisation with the old pivots has lost too many
   digits, and the matrix is factored again with partial pivoting. */
static const double LINSOLVE_MIN_RGROWTH = 1e-8;
enum { LINSOLVE_GROWTH_EVERY = 16 };

td_linsolve *linsolve_create(void)
{
    td_linsolve *ls = td_calloc(1, sizeof *ls);
    klu_defaults(&ls->common);
    return ls;
}

static void linsolve_free_factors(td_linsolve *ls)
{
    if (ls->numeric) klu_free_numeric(&ls->numeric, &ls->common);
    if (ls->symbolic) klu_free_symbolic(&ls->symbolic, &ls->common);
}

void linsolve_destroy(td_linsolve *ls)
{
    if (!ls) return;
    linsolve_free_factors(ls);
    td_free(ls);
}

td_status linsolve_analyze(td_linsolve *ls, int n, const int *Ap, const int *Ai, td_error *err)
{
    linsolve_free_factors(ls);
    ls->n = n;
    ls->Ap = Ap;
    ls->Ai = Ai;
    ls->symbolic = klu_analyze(n, (int *)Ap, (int *)Ai, &ls->common);
    ls->stats.analyses++;
    if (!ls->symbolic)
        return td_error_set(err, TD_ERR_RUNTIME, "implicit step: the sparse solver refused the Jacobian's pattern "
                                                 "(KLU status %d, %d unknowns)", ls->common.status, n);
    return TD_OK;
}

td_status linsolve_factor(td_linsolve *ls, const double *Ax, td_error *err)
{
    TD_ASSERT(ls->symbolic);
    double *x = (double *)Ax;
    if (ls->numeric) {
        int ok = klu_refactor((int *)ls->Ap, (int *)ls->Ai, x, ls->symbolic, ls->numeric, &ls->common);
        /* the pivot growth is checked every LINSOLVE_GROWTH_EVERY refactorisations only: it costs
           half a refactorisation, and the Jacobians of consecutive steps differ little */
        bool check = ++ls->since_check >= LINSOLVE_GROWTH_EVERY;
        if (ok && ls->common.status == KLU_OK &&
            (!check || (klu_rgrowth((int *)ls->Ap, (int *)ls->Ai, x, ls->symbolic, ls->numeric, &ls->common) &&
                        ls->common.rgrowth > LINSOLVE_MIN_RGROWTH))) {
            if (check) ls->since_check = 0;
            ls->stats.refactorizations++;
            return TD_OK;
        }
        ls->since_check = 0;
        klu_free_numeric(&ls->numeric, &ls->common);
    }
    ls->numeric = klu_factor((int *)ls->Ap, (int *)ls->Ai, x, ls->symbolic, &ls->common);
    ls->stats.factorizations++;
    if (!ls->numeric || ls->common.status != KLU_OK) {
        if (ls->numeric) klu_free_numeric(&ls->numeric, &ls->common);
        return td_error_set(err, TD_ERR_RUNTIME, "implicit step: the Jacobian is singular (KLU status %d)",
                            ls->common.status);
    }
    return TD_OK;
}

td_status linsolve_solve(td_linsolve *ls, double *b, td_error *err)
{
    TD_ASSERT(ls->numeric);
    ls->stats.solves++;
    if (!klu_solve(ls->symbolic, ls->numeric, ls->n, 1, b, &ls->common))
        return td_error_set(err, TD_ERR_RUNTIME, "implicit step: the sparse solve failed (KLU status %d)",
                            ls->common.status);
    return TD_OK;
}

td_linsolve_stats linsolve_stats(const td_linsolve *ls) { return ls->stats; }

/* src/study/calibrate_fit.c: nonlinear least squares for calibrate (calibrate_fit.h).
 *
 * One driver (nls_solve) serves the three models. The parameters are solved in scaled form
 * (x_real = scale x, scale from the starting guess) so that k_c ~ 1e3, k_phi ~ 1e6 and n ~ 1 are
 * all of order one for the trust region; the covariance is mapped back with the same scales.
 * Starting guesses come from closed forms (log-log lines per width for Bekker, the linear
 * regression for Mohr-Coulomb, the 63 % point for Janosi), so the solver starts near the answer.
 */
#include "calibrate_fit.h"

#include <gsl/gsl_blas.h>
#include <gsl/gsl_cdf.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <math.h>
#include <string.h>

typedef enum fit_model { FIT_BEKKER = 0, FIT_BEKKER_KC0, FIT_MOHR_COULOMB, FIT_JANOSI, FIT_SHEAR_PLATE } fit_model;

typedef struct fit_data {
    fit_model model;
    int n;
    int P;             /* parameters solved for */
    const double *a;   /* Bekker b, MC sigma, Janosi and shear plate j */
    const double *z;   /* Bekker z, Janosi tau_max, shear plate sigma */
    const double *y;   /* data */
    double scale[TD_FIT_PARAMS_MAX];
} fit_data;

double calibrate_bekker(double k_c, double k_phi, double n, double b, double z)
{
    return (k_c / b + k_phi) * pow(z > 0.0 ? z : 0.0, n);
}

double calibrate_janosi(double tau_max, double K, double j) { return tau_max * (1.0 - exp(-j / K)); }

/* model value and its derivatives with respect to the scaled parameters */
static double fit_eval(const fit_data *d, const double *xs, int i, double *grad)
{
    double x[TD_FIT_PARAMS_MAX] = {0};
    for (int k = 0; k < d->P; ++k) x[k] = xs[k] * d->scale[k];
    switch (d->model) {
    case FIT_BEKKER: {
        double zn = pow(d->z[i], x[2]), k = x[0] / d->a[i] + x[1];
        if (grad) {
            grad[0] = zn / d->a[i] * d->scale[0];
            grad[1] = zn * d->scale[1];
            grad[2] = k * zn * log(d->z[i]) * d->scale[2];
        }
        return k * zn;
    }
    case FIT_BEKKER_KC0: {
        double zn = pow(d->z[i], x[1]);
        if (grad) {
            grad[0] = zn * d->scale[0];
            grad[1] = x[0] * zn * log(d->z[i]) * d->scale[1];
        }
        return x[0] * zn;
    }
    case FIT_MOHR_COULOMB: {
        double t = tan(x[1]), c1 = cos(x[1]);
        if (grad) {
            grad[0] = d->scale[0];
            grad[1] = d->a[i] / (c1 * c1) * d->scale[1];
        }
        return x[0] + d->a[i] * t;
    }
    case FIT_JANOSI: {
        double e = exp(-d->a[i] / x[0]);
        if (grad) grad[0] = -d->z[i] * e * d->a[i] / (x[0] * x[0]) * d->scale[0];
        return d->z[i] * (1.0 - e);
    }
    case FIT_SHEAR_PLATE: {
        double e = exp(-d->a[i] / x[2]), t = tan(x[1]), c1 = cos(x[1]), tm = x[0] + d->z[i] * t;
        if (grad) {
            grad[0] = (1.0 - e) * d->scale[0];
            grad[1] = d->z[i] / (c1 * c1) * (1.0 - e) * d->scale[1];
            grad[2] = -tm * e * d->a[i] / (x[2] * x[2]) * d->scale[2];
        }
        return tm * (1.0 - e);
    }
    }
    return 0.0;
}

static int fit_f(const gsl_vector *x, void *data, gsl_vector *f)
{
    const fit_data *d = data;
    for (int i = 0; i < d->n; ++i) gsl_vector_set(f, (size_t)i, fit_eval(d, x->data, i, NULL) - d->y[i]);
    return GSL_SUCCESS;
}

static int fit_df(const gsl_vector *x, void *data, gsl_matrix *J)
{
    const fit_data *d = data;
    double g[TD_FIT_PARAMS_MAX];
    for (int i = 0; i < d->n; ++i) {
        fit_eval(d, x->data, i, g);
        for (size_t k = 0; k < J->size2; ++k) gsl_matrix_set(J, (size_t)i, k, g[k]);
    }
    return GSL_SUCCESS;
}

/* Solves from the real-valued guess x0 (P parameters); fills out in real units. */
static td_status nls_solve(fit_data *d, int P, const double *x0, td_fit_result *out, td_error *err)
{
    memset(out, 0, sizeof *out);
    out->param_count = P;
    out->n = d->n;
    if (d->n <= P)
        return td_error_set(err, TD_ERR_INPUT, "fit: %d data points for %d parameters: need more points", d->n, P);
    double xs0[TD_FIT_PARAMS_MAX] = {0};
    d->P = P;
    for (int k = 0; k < P; ++k) {
        d->scale[k] = fabs(x0[k]) > 0.0 ? fabs(x0[k]) : 1.0;
        xs0[k] = x0[k] / d->scale[k];
    }
    gsl_error_handler_t *old = gsl_set_error_handler_off();
    gsl_multifit_nlinear_parameters fp = gsl_multifit_nlinear_default_parameters();
    fp.trs = gsl_multifit_nlinear_trs_lm;
    gsl_multifit_nlinear_workspace *w =
        gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &fp, (size_t)d->n, (size_t)P);
    gsl_multifit_nlinear_fdf fdf = {.f = fit_f, .df = fit_df, .fvv = NULL, .n = (size_t)d->n, .p = (size_t)P,
                                    .params = d};
    gsl_vector_view xv = gsl_vector_view_array(xs0, (size_t)P);
    gsl_multifit_nlinear_init(&xv.vector, &fdf, w);
    int info = 0;
    int rc = gsl_multifit_nlinear_driver(500, 1e-12, 1e-12, 0.0, NULL, NULL, &info, w);
    out->iterations = (int)gsl_multifit_nlinear_niter(w);
    out->converged = rc == GSL_SUCCESS;
    gsl_vector *x = gsl_multifit_nlinear_position(w);
    gsl_vector *f = gsl_multifit_nlinear_residual(w);
    gsl_matrix *J = gsl_multifit_nlinear_jac(w);
    double rss;
    gsl_blas_ddot(f, f, &rss);
    double mean = 0.0, tss = 0.0;
    for (int i = 0; i < d->n; ++i) mean += d->y[i] / d->n;
    for (int i = 0; i < d->n; ++i) tss += (d->y[i] - mean) * (d->y[i] - mean);
    out->rss = rss;
    out->rms = sqrt(rss / d->n);
    out->r2 = tss > 0.0 ? 1.0 - rss / tss : NAN;
    gsl_matrix *cov = gsl_matrix_alloc((size_t)P, (size_t)P);
    gsl_multifit_nlinear_covar(J, 0.0, cov);
    int dof = d->n - P;
    double s2 = rss / dof, t = gsl_cdf_tdist_Pinv(0.975, (double)dof);
    for (int k = 0; k < P; ++k) {
        out->x[k] = gsl_vector_get(x, (size_t)k) * d->scale[k];
        out->se[k] = sqrt(s2 * gsl_matrix_get(cov, (size_t)k, (size_t)k)) * d->scale[k];
        out->ci95[k] = t * out->se[k];
    }
    gsl_matrix_free(cov);
    gsl_multifit_nlinear_free(w);
    gsl_set_error_handler(old);
    bool finite = true;
    for (int k = 0; k < P; ++k) finite = finite && isfinite(out->x[k]);
    if (!finite) return td_error_set(err, TD_ERR_RUNTIME, "fit: the least-squares solution is not finite");
    return TD_OK;
}

/* least-squares line y = a + b x */
static void line_fit(const double *x, const double *y, int n, double *a, double *b)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int i = 0; i < n; ++i) sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i];
    double den = n * sxx - sx * sx;
    *b = den != 0.0 ? (n * sxy - sx * sy) / den : 0.0;
    *a = (sy - *b * sx) / n;
}

enum { BEKKER_WIDTHS_MAX = 16 };

td_status calibrate_fit_bekker(const double *b, const double *z, const double *p, int count, bool fix_kc_zero,
                               td_fit_result *out, td_error *err)
{
    memset(out, 0, sizeof *out);
    /* the distinct widths */
    double widths[BEKKER_WIDTHS_MAX];
    int nw = 0;
    for (int i = 0; i < count; ++i) {
        if (!(z[i] > 0.0) || !(b[i] > 0.0) || !(p[i] > 0.0))
            return td_error_set(err, TD_ERR_INPUT, "fit: Bekker point %d: expected b, z, p > 0, got %g m, %g m, %g Pa",
                                i, b[i], z[i], p[i]);
        int k = 0;
        while (k < nw && widths[k] != b[i]) ++k;
        if (k == nw) {
            if (nw == BEKKER_WIDTHS_MAX)
                return td_error_set(err, TD_ERR_INPUT, "fit: more than %d plate widths", BEKKER_WIDTHS_MAX);
            widths[nw++] = b[i];
        }
    }
    if (nw < 2 && !fix_kc_zero)
        return td_error_set(err, TD_ERR_INPUT, "fit: Bekker: %d plate width(s): need at least 2 to separate k_c and k_phi",
                            nw);
    /* starting guess: n from log-log lines per width, then k per width at that n, then k against 1/b */
    double n_sum = 0.0;
    int n_cnt = 0;
    double kb[BEKKER_WIDTHS_MAX] = {0}, inv_b[BEKKER_WIDTHS_MAX] = {0};
    for (int k = 0; k < nw; ++k) {
        double lx[4096], ly[4096];
        int m = 0;
        for (int i = 0; i < count && m < 4096; ++i)
            if (b[i] == widths[k]) lx[m] = log(z[i]), ly[m] = log(p[i]), ++m;
        if (m >= 2) {
            double a0, s;
            line_fit(lx, ly, m, &a0, &s);
            if (isfinite(s) && s > 0.0) n_sum += s, ++n_cnt;
        }
    }
    double n0 = n_cnt ? n_sum / n_cnt : 1.0;
    for (int k = 0; k < nw; ++k) {
        double num = 0.0, den = 0.0;
        for (int i = 0; i < count; ++i)
            if (b[i] == widths[k]) {
                double zn = pow(z[i], n0);
                num += p[i] * zn, den += zn * zn;
            }
        kb[k] = num / den;
        inv_b[k] = 1.0 / widths[k];
    }
    double k_phi0, k_c0;
    if (nw >= 2) {
        line_fit(inv_b, kb, nw, &k_phi0, &k_c0);
    } else {
        k_phi0 = kb[0], k_c0 = 0.0;
    }
    double kmean = 0.0;
    for (int k = 0; k < nw; ++k) kmean += kb[k] / nw;
    if (!(k_phi0 > 0.0)) k_phi0 = kmean;
    fit_data d = {.model = fix_kc_zero ? FIT_BEKKER_KC0 : FIT_BEKKER, .n = count, .a = b, .z = z, .y = p};
    if (fix_kc_zero) {
        double x0[2] = {kmean, n0};
        td_fit_result r;
        td_status st = nls_solve(&d, 2, x0, &r, err);
        *out = r;
        out->param_count = 3;
        out->x[0] = 0.0, out->se[0] = 0.0, out->ci95[0] = 0.0;
        out->x[1] = r.x[0], out->se[1] = r.se[0], out->ci95[1] = r.ci95[0];
        out->x[2] = r.x[1], out->se[2] = r.se[1], out->ci95[2] = r.ci95[1];
        return st;
    }
    /* k_c of either sign; its scale must not be 0 */
    if (k_c0 == 0.0) k_c0 = 1e-3 * k_phi0 * widths[0];
    double x0[3] = {k_c0, k_phi0, n0};
    return nls_solve(&d, 3, x0, out, err);
}

td_status calibrate_fit_mohr_coulomb(const double *sigma, const double *tau, int count, td_fit_result *out,
                                     td_error *err)
{
    memset(out, 0, sizeof *out);
    if (count < 3)
        return td_error_set(err, TD_ERR_INPUT, "fit: Mohr-Coulomb: %d normal stresses: need at least 3", count);
    double c0, t0;
    line_fit(sigma, tau, count, &c0, &t0);
    double phi0 = atan(t0);
    if (!(phi0 > 0.0)) phi0 = 0.3;
    fit_data d = {.model = FIT_MOHR_COULOMB, .n = count, .a = sigma, .y = tau};
    double x0[2] = {c0, phi0};
    /* c's scale must not be 0 (a cohesionless soil's c0 is near it) */
    if (fabs(c0) < 1e-3 * fabs(tau[0]) + 1e-9) x0[0] = 1e-3 * fabs(tau[0]) + 1e-9;
    return nls_solve(&d, 2, x0, out, err);
}

td_status calibrate_fit_janosi(const double *j, const double *tau, const double *tau_max, int count,
                               td_fit_result *out, td_error *err)
{
    memset(out, 0, sizeof *out);
    /* starting guess: the mean j where tau first reaches 63 % of tau_max */
    double K0 = 0.0;
    int nk = 0;
    for (int i = 0; i < count; ++i) {
        if (!(j[i] >= 0.0) || !(tau_max[i] > 0.0))
            return td_error_set(err, TD_ERR_INPUT, "fit: Janosi point %d: expected j >= 0 and tau_max > 0, got %g m, %g Pa",
                                i, j[i], tau_max[i]);
        if (tau[i] >= 0.632 * tau_max[i] && (i == 0 || tau[i - 1] < 0.632 * tau_max[i - 1] || tau_max[i - 1] != tau_max[i]))
            K0 += j[i], ++nk;
    }
    K0 = nk && K0 > 0.0 ? K0 / nk : 1e-3;
    fit_data d = {.model = FIT_JANOSI, .n = count, .a = j, .z = tau_max, .y = tau};
    double x0[1] = {K0};
    td_status st = nls_solve(&d, 1, x0, out, err);
    if (st == TD_OK && !(out->x[0] > 0.0))
        return td_error_set(err, TD_ERR_RUNTIME, "fit: Janosi K came out %g m: the curves do not rise", out->x[0]);
    return st;
}

td_status calibrate_fit_shear_plate(const double *j, const double *tau, const double *sigma, int count,
                                    td_fit_result *out, td_error *err)
{
    memset(out, 0, sizeof *out);
    for (int i = 0; i < count; ++i)
        if (!(j[i] >= 0.0) || !(sigma[i] > 0.0))
            return td_error_set(err, TD_ERR_INPUT,
                                "fit: shear plate point %d: expected j >= 0 and sigma > 0, got %g m, %g Pa", i, j[i],
                                sigma[i]);
    /* starting guess: at a given K the model is linear in c and tan(phi); the K of least residual
       over a log grid from 0.1 mm to 0.1 m, with its c and tan(phi) */
    double best = INFINITY, c0 = 0.0, t0 = 0.5, K0 = 1e-3;
    for (int g = 0; g <= 60; ++g) {
        double K = 1e-4 * pow(10.0, g / 20.0), a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0;
        for (int i = 0; i < count; ++i) {
            double u = 1.0 - exp(-j[i] / K), v = sigma[i] * u;
            a11 += u * u, a12 += u * v, a22 += v * v, b1 += u * tau[i], b2 += v * tau[i];
        }
        double det = a11 * a22 - a12 * a12;
        if (!(fabs(det) > 0.0)) continue;
        double c = (b1 * a22 - b2 * a12) / det, t = (a11 * b2 - a12 * b1) / det, rss = 0.0;
        for (int i = 0; i < count; ++i) {
            double r = (c + sigma[i] * t) * (1.0 - exp(-j[i] / K)) - tau[i];
            rss += r * r;
        }
        if (rss < best) best = rss, c0 = c, t0 = t, K0 = K;
    }
    if (!(t0 > 0.0)) t0 = 0.1;
    /* scales must not be 0 */
    double tau_mean = 0.0;
    for (int i = 0; i < count; ++i) tau_mean += fabs(tau[i]) / (count ? count : 1);
    if (fabs(c0) < 1e-3 * tau_mean + 1e-9) c0 = 1e-3 * tau_mean + 1e-9;
    fit_data d = {.model = FIT_SHEAR_PLATE, .n = count, .a = j, .z = sigma, .y = tau};
    double x0[3] = {c0, atan(t0), K0};
    td_status st = nls_solve(&d, 3, x0, out, err);
    if (st == TD_OK && !(out->x[2] > 0.0))
        return td_error_set(err, TD_ERR_RUNTIME, "fit: shear plate K came out %g m: the curves do not rise", out->x[2]);
    return st;
}

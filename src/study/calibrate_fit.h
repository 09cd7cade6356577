/* src/study/calibrate_fit.h: the fits of `trackdem calibrate` (docs/calibrate.md): Bekker's
 * pressure-sinkage over several plate widths jointly, Mohr-Coulomb's line through the peak shear
 * stresses, Janosi-Hanamoto's shear modulus K, and c, phi and K jointly from a shear plate's curves, each by GSL's nonlinear least squares
 * (gsl_multifit_nlinear, trust region with Levenberg-Marquardt steps).
 *
 * Confidence intervals: the covariance (J^T J)^-1 at the solution, scaled by the residual variance
 * s^2 = RSS / (N - P), gives the standard errors; the 95 % interval is +- t(0.975, N - P) times
 * that. It assumes independent residuals of equal variance: DEM records are serially correlated
 * (consecutive samples of one test share their grains), so the intervals of a densely sampled
 * curve are too narrow; calibrate thins its records before fitting (calibrate.c) for that reason.
 */
#ifndef TD_CALIBRATE_FIT_H
#define TD_CALIBRATE_FIT_H

#include "core/core.h"

enum { TD_FIT_PARAMS_MAX = 4 };

typedef struct td_fit_result {
    int param_count;                   /* P */
    double x[TD_FIT_PARAMS_MAX];       /* fitted parameters (SI, in the order the fit names) */
    double se[TD_FIT_PARAMS_MAX];      /* standard errors, scaled by the residual variance */
    double ci95[TD_FIT_PARAMS_MAX];    /* half-width of the 95 % interval: t(0.975, N-P) se */
    int n;                             /* N data points */
    double rss;                        /* sum of squared residuals (unit of the data squared) */
    double rms;                        /* sqrt(RSS / N) */
    double r2;                         /* 1 - RSS / total sum of squares */
    int iterations;
    bool converged;
} td_fit_result;

/* Bekker p = (k_c / b + k_phi) z^n over all points jointly (b_i plate width m, z_i sinkage m,
   p_i pressure Pa; z_i > 0). x = {k_c N/m^(n+1), k_phi N/m^(n+2), n}. With fix_kc_zero k_c is held
   at 0 (x[0] = 0, se 0) and the fit is over k_phi and n. TD_ERR_INPUT when there are too few points
   or fewer than two widths (k_c and k_phi cannot be told apart). */
td_status calibrate_fit_bekker(const double *b, const double *z, const double *p, int count, bool fix_kc_zero,
                               td_fit_result *out, td_error *err);
/* Mohr-Coulomb tau = c + sigma tan(phi) (sigma_i normal, tau_i shear stress, Pa).
   x = {c Pa, phi rad}. */
td_status calibrate_fit_mohr_coulomb(const double *sigma, const double *tau, int count, td_fit_result *out,
                                     td_error *err);
/* Janosi-Hanamoto tau = tau_max_i (1 - exp(-j / K)) over all points jointly (j_i shear displacement
   m >= 0, tau_i Pa, tau_max_i Pa the asymptote of point i's curve). x = {K m}. */
td_status calibrate_fit_janosi(const double *j, const double *tau, const double *tau_max, int count,
                               td_fit_result *out, td_error *err);

/* The Bevameter's shear fit: tau = (c + sigma_i tan(phi))(1 - exp(-j / K)) over all points jointly
   (j_i drag m >= 0, tau_i Pa, sigma_i the normal stress at the point Pa > 0): strength and
   mobilisation from one device, as terramechanics takes them from a shear plate.
   x = {c Pa, phi rad, K m}. */
td_status calibrate_fit_shear_plate(const double *j, const double *tau, const double *sigma, int count,
                                    td_fit_result *out, td_error *err);

/* The models, for plots and tests. */
double calibrate_bekker(double k_c, double k_phi, double n, double b, double z);
double calibrate_janosi(double tau_max, double K, double j);

#endif

/* src/analytic/tcpca.c: the weeder paper's TCPCA critical-state model, eq by eq (tcpca.h).
 *
 * Table 2's printed columns follow two rules that the paper does not state; both reproduce all
 * nine rows with the paper's own g = 9.8 m/s^2 (docs/analytic-tcpca.md):
 *  - "maximum forward velocity" is the first 0.01 m/s step strictly above sqrt(g H_R/2)
 *    (floor(100 v) + 1, so 0.3130 -> 0.32 and the exact 0.7000 of group 9 -> 0.71);
 *  - "TCPCA" is V^2/H_R cut, not rounded, to two decimals (group 5: 4.1667 -> 4.16).
 * The 1e-9 guard keeps a value that is an exact step in decimal (0.70, 4.50) on its step despite
 * binary rounding.
 */
#include "tcpca.h"

#include <math.h>
#include <stddef.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_min.h>

#include "core/core.h"

#define TCPCA_STEP_GUARD 1e-9
#define TCPCA_ON_BOUND 1e-12 /* m/s: a speed this close to V_max is on the bound, not below it */

const td_param_desc tcpca_params_desc[] = {
    {"gravity", TD_Q_ACCELERATION, offsetof(td_tcpca_params, g), TD_POSITIVE, TD_OPTIONAL, 9.8,
     "gravity g (m/s^2); the paper uses 9.8"},
    {"friction", TD_Q_NUMBER, offsetof(td_tcpca_params, mu), TD_NONNEG, TD_OPTIONAL, 0.9,
     "track-exciter static friction mu (eq 3)"},
    {"pitch_min", TD_Q_ANGLE, offsetof(td_tcpca_params, alpha_min), TD_ANY, TD_OPTIONAL,
     -0.12 * TD_PI, "lower pitch bound alpha_Pmin of the effective area (rad, Fig 6)"},
    {"pitch_cap", TD_Q_ANGLE, offsetof(td_tcpca_params, alpha_cap), TD_ANY, TD_OPTIONAL,
     0.11 * TD_PI, "upper pitch bound alpha_Pmax of the effective area (rad, Fig 6)"},
    {"l_qp", TD_Q_LENGTH, offsetof(td_tcpca_params, l_qp), TD_POSITIVE, TD_OPTIONAL, 0.277,
     "ground-contact point to tangency distance l_QP (m, eq 5)"},
    {"buffer", TD_Q_NUMBER, offsetof(td_tcpca_params, xi), TD_UNIT, TD_OPTIONAL, 1.0,
     "vertical buffer coefficient xi (eq 6)"},
    {"engine_accel", TD_Q_ACCELERATION, offsetof(td_tcpca_params, a_yE), TD_ANY, TD_OPTIONAL, 0.0,
     "engine idling acceleration a_yEsw at the rear roller (m/s^2, eq 6)"},
    {"pattern_height", TD_Q_LENGTH, offsetof(td_tcpca_params, h_delta), TD_POSITIVE, TD_OPTIONAL,
     0.015, "track pattern height h_delta, lower bound of H_R (m, eq 1)"},
    {"roller_height", TD_Q_LENGTH, offsetof(td_tcpca_params, h_sw), TD_POSITIVE, TD_OPTIONAL, 0.102,
     "roller-centre height h_sw, upper bound of H_R (m, eq 1)"},
};
const int tcpca_params_desc_count = TD_COUNT(tcpca_params_desc);

const td_tcpca_group tcpca_table2_groups[9] = {
    {0.30, 0.020}, {0.35, 0.030}, {0.40, 0.040}, {0.45, 0.050}, {0.50, 0.060},
    {0.55, 0.070}, {0.60, 0.080}, {0.65, 0.090}, {0.70, 0.100},
};

td_tcpca_params tcpca_params_default(void)
{
    td_tcpca_params p;
    for (int i = 0; i < tcpca_params_desc_count; ++i)
        *(double *)((char *)&p + tcpca_params_desc[i].offset) = tcpca_params_desc[i].default_value;
    return p;
}

td_tcpca_accel tcpca_accel(const td_tcpca_params *p, double alpha, double a_c)
{
    td_tcpca_accel a;
    a.a_n = p->g * cos(alpha) - a_c;           /* eq (3), second line */
    a.a_t = p->mu * a.a_n + p->g * sin(alpha);  /* eq (3), first line */
    a.a_y = a.a_t * sin(alpha);                 /* eq (4) */
    return a;
}

double tcpca_vmax(double g, double exciter_height) { return sqrt(g * exciter_height / 2.0); }

double tcpca_alpha_max(const td_tcpca_params *p, double exciter_height)
{
    double a = atan(exciter_height / p->l_qp);  /* eq (5) */
    return a < p->alpha_cap ? a : p->alpha_cap;
}

int tcpca_is_effective(const td_tcpca_params *p, double alpha, double a_c)
{
    return alpha >= p->alpha_min && alpha <= p->alpha_cap && tcpca_accel(p, alpha, a_c).a_n > 0.0;
}

typedef struct ay_ctx {
    const td_tcpca_params *p;
    double a_c;
    double sign;  /* +1 to find a minimum, -1 a maximum */
} ay_ctx;

static double ay_corrected(const td_tcpca_params *p, double alpha, double a_c)
{
    return p->xi * tcpca_accel(p, alpha, a_c).a_y + p->a_yE;  /* eq (6) */
}

static double ay_objective(double alpha, void *data)
{
    const ay_ctx *c = data;
    return c->sign * ay_corrected(c->p, alpha, c->a_c);
}

/* Refines an interior grid extremum at x[k] (bracketed by x[k-1], x[k+1]) with GSL Brent. */
static double ay_refine(ay_ctx *c, double a, double m, double b)
{
    gsl_function F = {ay_objective, c};
    gsl_min_fminimizer *s = gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent);
    double best = ay_objective(m, c);
    if (gsl_min_fminimizer_set(s, &F, m, a, b) == GSL_SUCCESS) {
        for (int it = 0; it < 100; ++it) {
            gsl_min_fminimizer_iterate(s);
            double lo = gsl_min_fminimizer_x_lower(s), hi = gsl_min_fminimizer_x_upper(s);
            if (gsl_min_test_interval(lo, hi, 1e-12, 0.0) == GSL_SUCCESS) break;
        }
        best = gsl_min_fminimizer_f_minimum(s);
    }
    gsl_min_fminimizer_free(s);
    return c->sign * best;
}

void tcpca_ay_range(const td_tcpca_params *p, double a_c, double lo, double hi, double *ay_min,
                    double *ay_max)
{
    enum { N = 4097 };
    gsl_error_handler_t *old = gsl_set_error_handler_off();
    double vmin = INFINITY, vmax = -INFINITY;
    int kmin = 0, kmax = 0;
    double h = (hi - lo) / (N - 1);
    for (int k = 0; k < N; ++k) {
        double v = ay_corrected(p, lo + k * h, a_c);
        if (v < vmin) { vmin = v; kmin = k; }
        if (v > vmax) { vmax = v; kmax = k; }
    }
    ay_ctx c = {p, a_c, 1.0};
    if (kmin > 0 && kmin < N - 1) {
        double v = ay_refine(&c, lo + (kmin - 1) * h, lo + kmin * h, lo + (kmin + 1) * h);
        if (v < vmin) vmin = v;
    }
    c.sign = -1.0;
    if (kmax > 0 && kmax < N - 1) {
        double v = ay_refine(&c, lo + (kmax - 1) * h, lo + kmax * h, lo + (kmax + 1) * h);
        if (v > vmax) vmax = v;
    }
    gsl_set_error_handler(old);
    *ay_min = vmin;
    *ay_max = vmax;
}

td_tcpca_result tcpca_evaluate(const td_tcpca_params *p, const td_tcpca_group *grp)
{
    td_tcpca_result r;
    double V = grp->speed, H = grp->exciter_height;
    r.v_max = tcpca_vmax(p->g, H);
    r.v_max_table = (floor(100.0 * r.v_max + TCPCA_STEP_GUARD) + 1.0) / 100.0;
    r.a_c_eq2 = 2.0 * V * V / H;
    r.a_c_table = V * V / H;
    r.a_c_table_2dp = floor(100.0 * r.a_c_table + TCPCA_STEP_GUARD) / 100.0;
    r.alpha_max = tcpca_alpha_max(p, H);
    r.height_in_range = H >= p->h_delta && H <= p->h_sw;
    r.speed_below_vmax = V < r.v_max - TCPCA_ON_BOUND;  /* group 9: 0.70 m/s is sqrt(9.8 * 0.1 / 2) exactly */
    tcpca_ay_range(p, r.a_c_eq2, p->alpha_min, r.alpha_max, &r.ay_min_eq2, &r.ay_max_eq2);
    tcpca_ay_range(p, r.a_c_table, p->alpha_min, r.alpha_max, &r.ay_min_table, &r.ay_max_table);
    return r;
}

void tcpca_surface_csv(FILE *out, const td_tcpca_params *p, int n_alpha, int n_ac)
{
    fprintf(out, "alpha_p_rad,a_c_m_s2,a_n_m_s2,a_t_m_s2,a_y_m_s2,effective\n");
    for (int i = 0; i < n_alpha; ++i) {
        double alpha = p->alpha_min + (p->alpha_cap - p->alpha_min) * i / (n_alpha > 1 ? n_alpha - 1 : 1);
        for (int j = 0; j < n_ac; ++j) {
            double a_c = p->g * j / (n_ac > 1 ? n_ac - 1 : 1);
            td_tcpca_accel a = tcpca_accel(p, alpha, a_c);
            fprintf(out, "%.9g,%.9g,%.9g,%.9g,%.9g,%d\n", alpha, a_c, a.a_n, a.a_t, a.a_y,
                    tcpca_is_effective(p, alpha, a_c));
        }
    }
}

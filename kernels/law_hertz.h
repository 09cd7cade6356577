/* kernels/law_hertz.h: Hertz-Mindlin with tangential history (SPEC 2.3), the formulation of
 * LIGGGHTS' `pair_style gran model hertz tangential history` (and its wall/gran twin):
 *
 *   Y* = 1 / ((1-nu_a^2)/E_a + (1-nu_b^2)/E_b)           effective Young's modulus
 *   G* = 1 / (2(2-nu_a)(1+nu_a)/E_a + 2(2-nu_b)(1+nu_b)/E_b)   effective shear modulus
 *   beta = ln(e) / sqrt(ln(e)^2 + pi^2)                    from the restitution coefficient e
 *   S_n = 2 Y* sqrt(R* d),  S_t = 8 G* sqrt(R* d)
 *   k_n = 4/3 Y* sqrt(R* d),   gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*)
 *   k_t = S_t,                 gamma_t = -2 sqrt(5/6) beta sqrt(S_t m*)
 *   F_n = k_n d + gamma_n d'                                (d' = depth_rate, > 0 approaching)
 *   history s += v_t dt (kept in the tangent plane); F_t = -k_t s - gamma_t v_t, capped at mu F_n.
 *   Where the cap applies is "tangential_cap" (kernels/tangential_history.h): "coulomb" (default)
 *   caps spring + damping and lets the spring hold the whole capped force, so |F_t| <= mu F_n and a
 *   sliding contact carries exactly mu F_n; "liggghts" tests the spring force alone (LIGGGHTS
 *   tangential_model_history.h: |F_t| may exceed mu F_n while the spring is below the cap);
 *   "lammps" caps spring + damping but keeps the damping out of the spring (LAMMPS
 *   gran/hertz/history, our first convention: a damped sliding contact can fall below mu F_n).
 *   docs/dem-tangential-cap.md has the measurements (Chung & Ooi 2011 two-sphere oblique impact).
 *
 * One deliberate difference from LIGGGHTS' default: the normal force is clamped at zero
 * (a contact pushes, never pulls). LIGGGHTS lets the damping term pull at the end of an impact
 * unless `limitForce on`; we keep physics right first (STYLE: say so where it differs).
 *
 * Restitution and the clamp (measured; tests/test_laws.c checks the default mapping).
 * Written with K = 4/3 Y* sqrt(R*), the normal law is m* d'' = -K d^(3/2) - alpha sqrt(K m*) d^(1/4) d'
 * with alpha = -sqrt(5) beta for LIGGGHTS' gamma_n. Scaling d by (m* v^2/K)^(2/5) and t by that
 * length over v gives x'' = -x^(3/2) - alpha x^(1/4) x', x(0) = 0, x'(0) = 1: the restitution
 * depends on alpha only, never on the impact speed (the reason for the d^(1/4) form, Tsuji 1992).
 * Integrating that equation (RK4, step 1e-3 of the scaled time):
 *   - without the clamp, LIGGGHTS' beta(e) returns e to within 4e-5 relative (e = 0.1 ... 0.9);
 *   - with the clamp the contact ends where the force reaches zero, before d = 0, so the pulling
 *     tail never brakes the body and LIGGGHTS' beta(e) returns a higher restitution:
 *       requested e   0.1    0.3    0.5    0.7    0.9
 *       clamped e     0.253  0.397  0.550  0.718  0.902
 *     (Thornton, Cummins & Cleary 2013 discuss the attractive end of damped contacts.)
 * So the default mapping ("damping_mapping": "exact") solves the clamped scaled equation for the
 * alpha that returns the requested e (bisection, hertz_damping_beta in law_hertz.c), and stores
 * beta = -alpha/sqrt(5) so that the force formula below is the same for both mappings.
 * "damping_mapping": "liggghts" keeps beta(e) above, as LIGGGHTS computes it (the DEM peer
 * benchmark compares against LIGGGHTS runs and uses it). The tangential damping gamma_t uses the
 * same beta in both mappings.
 */
#ifndef TD_LAW_HERTZ_H
#define TD_LAW_HERTZ_H

#include <math.h>

#include "law_common.h"
#include "params.h"
#include "tangential_history.h"

typedef struct td_hertz_params {
    double restitution;  /* 1   coefficient of restitution e, in (0, 1] */
    double friction;     /* 1   Coulomb coefficient mu */
    double damping_mapping; /* -  TD_HERTZ_MAPPING_*: how e becomes beta (TD_Q_CHOICE index) */
    double tangential_cap;  /* -  TD_TANGENTIAL_CAP_*: where the Coulomb cap applies (TD_Q_CHOICE
                                  index; coulomb = 0 default, liggghts, lammps: tangential_history.h) */
    /* derived when the law is resolved for a material pair (hertz_resolve): */
    double Y_eff;        /* Pa  Y* */
    double G_eff;        /* Pa  G* */
    double beta;         /* 1   damping ratio of the formula, <= 0 (see the mapping above) */
} td_hertz_params;

/* damping_mapping values, in the order of the descriptor's choices "exact|liggghts" */
enum { TD_HERTZ_MAPPING_EXACT = 0, TD_HERTZ_MAPPING_LIGGGHTS = 1 };

enum { TD_HERTZ_HISTORY = TD_TANGENTIAL_HISTORY };  /* tangential spring s (m), world axes */

static inline double hertz_beta(double e)
{
    if (e >= 1.0) return 0.0;
    double le = log(e);
    return le / sqrt(le * le + 3.14159265358979323846 * 3.14159265358979323846);
}

/* Restitution of the clamped scaled impact x'' = -x^(3/2) - alpha x^(1/4) x' (see above). */
double hertz_restitution_of_alpha(double alpha);
/* beta for restitution e under mapping TD_HERTZ_MAPPING_*; the exact one costs a few ms (a
   bisection over ODE solves), so call it when a law is resolved, never per contact. */
double hertz_damping_beta(double e, int mapping);

static inline void hertz_resolve(td_hertz_params *p, const td_material *a, const td_material *b)
{
    p->Y_eff = 1.0 / ((1.0 - a->poisson * a->poisson) / a->youngs_modulus +
                      (1.0 - b->poisson * b->poisson) / b->youngs_modulus);
    p->G_eff = 1.0 / (2.0 * (2.0 - a->poisson) * (1.0 + a->poisson) / a->youngs_modulus +
                      2.0 * (2.0 - b->poisson) * (1.0 + b->poisson) / b->youngs_modulus);
    p->beta = hertz_damping_beta(p->restitution, (int)p->damping_mapping);
}

/* One contact point. history: TD_HERTZ_HISTORY doubles, zero at first touch. */
static inline void hertz_mindlin_force(const td_hertz_params *p, const td_contact_input *in,
                                       double *history, td_contact_output *out)
{
    const double sqrt56 = 0.91287092917527685576;  /* sqrt(5/6) */
    double d = in->depth;
    double sRd = sqrt(in->r_eff * d);
    double Sn = 2.0 * p->Y_eff * sRd;
    double St = 8.0 * p->G_eff * sRd;
    double kn = (4.0 / 3.0) * p->Y_eff * sRd;
    double gn = -2.0 * sqrt56 * p->beta * sqrt(Sn * in->m_eff);
    double gt = -2.0 * sqrt56 * p->beta * sqrt(St * in->m_eff);
    td_vec3 n = in->normal;

    double fn = kn * d + gn * in->depth_rate;
    if (fn < 0.0) fn = 0.0;

    double ft_len;
    td_vec3 ft = tangential_history_force_cap(St, gt, p->friction * fn, n, in->v_rel, in->dt, history, &ft_len,
                                              (int)p->tangential_cap);
    out->force = v3_madd(ft, n, fn);
    out->normal = fn;
    out->tangential = ft_len;
    out->torque = v3_zero();
    out->k_t = St;
}

/* the case-facing keys (sized so that the registry row can take TD_TABLE of it) */
enum { TD_HERTZ_PARAM_COUNT = 4 };
extern const td_param_desc hertz_params_desc[TD_HERTZ_PARAM_COUNT];
extern const int hertz_params_desc_count;
void hertz_batch(const void *params, int count, const td_contact_input *in, double *history,
                 td_contact_output *out, int history_stride);

/* Critical time: Hertz stiffness is depth-dependent, so the bound uses the Rayleigh time of the
   softer material (the LIGGGHTS check/timestep/gran criterion), computed by the loader from
   density, E and nu; see law.c. This helper gives sqrt(m/k_n) at a reference depth. */
static inline double hertz_critical_time(const td_hertz_params *p, double m_eff, double r_eff, double depth)
{
    double kn = (4.0 / 3.0) * p->Y_eff * sqrt(r_eff * depth);
    return kn > 0.0 ? sqrt(m_eff / kn) : INFINITY;
}

/* The derivatives of hertz_mindlin_force (law_common.h); history before the call. k_n d, S_t and
   the dampings all depend on depth: d(k_n d)/dd = S_n, dS_t/dd = S_t/(2d), dgamma/dd = gamma/(4d). */
static inline void hertz_mindlin_jacobian(const td_hertz_params *p, const td_contact_input *in, const double *history,
                                          td_contact_jacobian *j)
{
    const double sqrt56 = 0.91287092917527685576;  /* sqrt(5/6) */
    double d = in->depth;
    double sRd = sqrt(in->r_eff * d);
    double Sn = 2.0 * p->Y_eff * sRd;
    double St = 8.0 * p->G_eff * sRd;
    double kn = (4.0 / 3.0) * p->Y_eff * sRd;
    double gn = -2.0 * sqrt56 * p->beta * sqrt(Sn * in->m_eff);
    double gt = -2.0 * sqrt56 * p->beta * sqrt(St * in->m_eff);
    double fn = kn * d + gn * in->depth_rate;
    double dfn_dd = d > 0.0 ? Sn + gn * in->depth_rate / (4.0 * d) : 0.0, dfn_dr = gn;
    if (fn < 0.0) fn = 0.0, dfn_dd = 0.0, dfn_dr = 0.0;
    td_mat3 dFt_dv;
    td_vec3 dk, dc, dmax;
    tangential_history_jacobian(St, gt, p->friction * fn, in->normal, in->v_rel, in->dt, history,
                                (int)p->tangential_cap, &dFt_dv, &dk, &dc, &dmax);
    double dSt_dd = d > 0.0 ? St / (2.0 * d) : 0.0, dgt_dd = d > 0.0 ? gt / (4.0 * d) : 0.0;
    td_vec3 dFt_dd = v3_add(v3_add(v3_scale(dk, dSt_dd), v3_scale(dc, dgt_dd)), v3_scale(dmax, p->friction * dfn_dd));
    j->dF_ddepth = v3_add(v3_scale(in->normal, dfn_dd), dFt_dd);
    j->dF_drate = v3_add(v3_scale(in->normal, dfn_dr), v3_scale(dmax, p->friction * dfn_dr));
    j->dF_dv = dFt_dv;
}
void hertz_jacobian_batch(const void *params, int count, const td_contact_input *in, const double *history,
                          td_contact_jacobian *jac, int history_stride);

#endif

/* kernels/law_penalty.h: the RecurDyn-style multibody contact law used for track parts
 * (SPEC 2.3), a penalty force with a depth-ramped dashpot and regularised Coulomb friction:
 *
 *   F_n = max(0, k d^e + STEP(d, 0, 0, d_ramp, c) d')      (d' = depth_rate, > 0 approaching)
 *   F_t = -mu(|v_t|) F_n v_t / |v_t|
 *   mu(v) = STEP(v, 0, 0, v_s, mu_s)          for v <  v_s   (stiction: rises from 0 to mu_s)
 *         = STEP(v, v_s, mu_s, v_d, mu_d)     for v_s <= v < v_d
 *         = mu_d                              for v >= v_d
 *
 * Why each piece:
 *  - The damping is ramped in by RecurDyn's STEP cubic (kernels/step.h) over d_ramp, so that the
 *    force is continuous at first touch: a full dashpot there would jump to c d' at d = 0.
 *  - Friction is RecurDyn's (and ADAMS') velocity-regularised stick-slip with static and dynamic
 *    coefficients and threshold speeds, rather than tanh(v/v_reg): it is the form the papers'
 *    RecurDyn models used, it reaches mu_d exactly (tanh only tends to it) and it can model the
 *    static peak mu_s > mu_d. It carries no history: a body at rest on a slope creeps at a speed
 *    below v_s; that is the price of a stateless law and the reason v_s should stay small.
 *    The default speeds (v_s = 10 mm/s, v_d = 20 mm/s) are ours, not RecurDyn's: an explicit
 *    integrator needs dt < 2 m / (mu_s F_n / v_s) on the friction slope, and these keep that
 *    above 1e-4 s for track parts of a kilogram under a few hundred newtons.
 *  - The exponent defaults to 1: the weeder paper gives "8000 N/mm" with no exponent, and only
 *    e = 1 makes that a stiffness in N/m; RecurDyn's 1.5 (Hertz-like) is a choice for solid
 *    contacts and needs its stiffness in N/m^1.5 (TD_Q_STIFFNESS_POW: the loader checks the
 *    unit against the exponent of the same object).
 *  - Rate limit (rate_limit "step"; off by default, explicit integrator only): a dashpot or a
 *    friction force stronger than an explicit step can resolve is capped at the force that stops
 *    the relative motion at the point within one step, F <= m_point v / dt, m_point the effective
 *    mass at the point (rotation included) shared among the points on the busier dynamic body.
 *    It was session 1's way to run the papers' 10 N*s/mm at an explicit 35 us; measured, it made
 *    contacts bouncier and dt-dependent (a 12.25 mm shoe drop rebounds 1.13 mm converged, 3.06 mm
 *    capped at 35 us), so the implicit integrator (docs/integrator.md) carries the law as written
 *    and refuses the option. Its Jacobian differentiates the capped forms.
 * The papers' values are written directly: "stiffness": "8000 N/mm", "damping": "10 N*s/mm",
 * "friction": 0.2.
 */
#ifndef TD_LAW_PENALTY_H
#define TD_LAW_PENALTY_H

#include <math.h>
#include <stdbool.h>

#include "law_common.h"
#include "params.h"
#include "step.h"

typedef struct td_penalty_params {
    double k;          /* N/m^e  stiffness */
    double e;          /* 1      force exponent */
    double c;          /* N*s/m  damping once depth >= d_ramp */
    double d_ramp;     /* m      depth over which the damping is ramped in */
    double mu_d;       /* 1      dynamic friction coefficient (past v_d) */
    double mu_s;       /* 1      static friction coefficient (at v_s); 0 = same as mu_d */
    double v_s;        /* m/s    stiction threshold speed */
    double v_d;        /* m/s    dynamic threshold speed, > v_s */
    double max_depth;  /* m      deepest expected depth: the dt check's reference for e != 1 */
    double rate_limit; /* -      TD_PENALTY_LIMIT_*: cap the dissipative forces at the step (TD_Q_CHOICE) */
} td_penalty_params;

/* rate_limit values, in the order of the descriptor's choices "step|none" */
enum { TD_PENALTY_LIMIT_STEP = 0, TD_PENALTY_LIMIT_NONE = 1 };

/* The friction coefficient at slip speed v >= 0 (m/s). */
static inline double penalty_friction(const td_penalty_params *p, double v)
{
    double mu_s = p->mu_s > 0.0 ? p->mu_s : p->mu_d;
    if (v < p->v_s) return td_step(v, 0.0, 0.0, p->v_s, mu_s);
    if (v < p->v_d) return td_step(v, p->v_s, mu_s, p->v_d, p->mu_d);
    return p->mu_d;
}

/* Pure: one contact point, no history. */
static inline void penalty_force(const td_penalty_params *p, const td_contact_input *in, td_contact_output *out)
{
    double d = in->depth > 0.0 ? in->depth : 0.0;
    double spring = p->e == 1.0 ? p->k * d : p->k * pow(d, p->e);
    double c = td_step(d, 0.0, 0.0, p->d_ramp, p->c);
    bool is_limited = p->rate_limit == TD_PENALTY_LIMIT_STEP && in->dt > 0.0;
    double limited = 0.0;
    if (is_limited && in->m_normal > 0.0 && c > in->m_normal / in->dt) c = in->m_normal / in->dt, limited = 1.0;
    double fn = spring + c * in->depth_rate;
    if (fn < 0.0) fn = 0.0;  /* a contact pushes, never pulls */
    td_vec3 vt = v3_reject(in->v_rel, in->normal);
    double v = v3_len(vt);
    double ft = v > 0.0 ? penalty_friction(p, v) * fn : 0.0;
    if (is_limited && in->m_tangent > 0.0 && ft > in->m_tangent * v / in->dt) ft = in->m_tangent * v / in->dt, limited += 2.0;
    out->force = v3_madd(v > 0.0 ? v3_scale(vt, -ft / v) : v3_zero(), in->normal, fn);
    out->normal = fn;
    out->tangential = ft;
    out->torque = v3_zero();
    out->k_t = 0.0;  /* no tangential spring: a rolling law after this one adds nothing */
    out->limited = limited;
}

/* sqrt(m_eff / k_tan), k_tan = e k d^(e-1) the tangent stiffness at max_depth, s; without the
   rate limit also m_eff / c, the dashpot's half of the explicit bound 2 m / c */
static inline double penalty_critical_time(const td_penalty_params *p, double m_eff)
{
    double k = p->e == 1.0 ? p->k : p->e * p->k * pow(p->max_depth, p->e - 1.0);
    double t = k > 0.0 ? sqrt(m_eff / k) : INFINITY;
    if (p->rate_limit == TD_PENALTY_LIMIT_NONE && p->c > 0.0) t = fmin(t, m_eff / p->c);
    return t;
}

enum { TD_PENALTY_PARAM_COUNT = 10 };
extern const td_param_desc penalty_params_desc[TD_PENALTY_PARAM_COUNT];
void penalty_batch(const void *params, int count, const td_contact_input *in, double *history,
                   td_contact_output *out, int history_stride);

/* The derivatives of penalty_force (law_common.h). With the rate limit on, the capped dashpot
   and friction are differentiated as the capped forms (m/dt constants). */
static inline void penalty_jacobian(const td_penalty_params *p, const td_contact_input *in, td_contact_jacobian *j)
{
    td_vec3 n = in->normal;
    double d = in->depth > 0.0 ? in->depth : 0.0;
    double spring = p->e == 1.0 ? p->k * d : p->k * pow(d, p->e);
    double dspring = in->depth > 0.0 ? (p->e == 1.0 ? p->k : p->e * p->k * pow(d, p->e - 1.0)) : 0.0;
    double c = td_step(d, 0.0, 0.0, p->d_ramp, p->c);
    double dc = in->depth > 0.0 ? td_step_rate(d, 0.0, 0.0, p->d_ramp, p->c) : 0.0;
    bool is_limited = p->rate_limit == TD_PENALTY_LIMIT_STEP && in->dt > 0.0;
    if (is_limited && in->m_normal > 0.0 && c > in->m_normal / in->dt) c = in->m_normal / in->dt, dc = 0.0;
    double fn = spring + c * in->depth_rate;
    double dfn_dd = dspring + dc * in->depth_rate, dfn_dr = c;
    if (fn < 0.0) fn = 0.0, dfn_dd = 0.0, dfn_dr = 0.0;
    td_vec3 vt = v3_reject(in->v_rel, n);
    double v = v3_len(vt);
    td_vec3 t = v > 0.0 ? v3_scale(vt, 1.0 / v) : v3_zero();
    double mu = v > 0.0 ? penalty_friction(p, v) : 0.0;
    /* mu'(v) of the two STEP pieces */
    double mu_s = p->mu_s > 0.0 ? p->mu_s : p->mu_d, dmu = 0.0;
    if (v < p->v_s) dmu = td_step_rate(v, 0.0, 0.0, p->v_s, mu_s);
    else if (v < p->v_d) dmu = td_step_rate(v, p->v_s, mu_s, p->v_d, p->mu_d);
    td_mat3 P = m3_plane(n);
    td_mat3 dFt_dv = m3_zero();
    td_vec3 dFt_dfn = v3_scale(t, -mu);
    if (v > 0.0) {
        /* F_t = -mu(v) fn t, t = vt/v: dF_t/dv_rel = -fn (mu' t t^T + mu/v (P - t t^T)) */
        td_mat3 tt = m3_outer(t, t);
        dFt_dv = m3_scale(m3_add(m3_scale(tt, dmu), m3_scale(m3_sub(P, tt), mu / v)), -fn);
        if (is_limited && in->m_tangent > 0.0 && mu * fn > in->m_tangent * v / in->dt) {
            dFt_dv = m3_scale(P, -in->m_tangent / in->dt);
            dFt_dfn = v3_zero();
        }
    }
    j->dF_ddepth = v3_add(v3_scale(n, dfn_dd), v3_scale(dFt_dfn, dfn_dd));
    j->dF_drate = v3_add(v3_scale(n, dfn_dr), v3_scale(dFt_dfn, dfn_dr));
    j->dF_dv = dFt_dv;
}
void penalty_jacobian_batch(const void *params, int count, const td_contact_input *in, const double *history,
                            td_contact_jacobian *jac, int history_stride);

#endif

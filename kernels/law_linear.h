/* kernels/law_linear.h: linear spring-dashpot with Coulomb friction and a tangential spring
 * history (SPEC 2.3; Cundall & Strack 1979, LIGGGHTS `model hooke tangential history`):
 *
 *   F_n = max(0, k_n d + c_n d')              (d' = depth_rate, > 0 approaching)
 *   F_t = -k_t s - c_t v_t, |F_t| <= mu F_n    (kernels/tangential_history.h), k_t = ratio * k_n
 *
 * Damping is given either as the coefficient c_n (N*s/m) or as a restitution coefficient e, which
 * is turned into a damping ratio zeta once (linear_resolve) and into c_n = 2 zeta sqrt(m* k_n) per
 * contact (m* differs between pairs).
 *
 * The mapping e -> zeta is exact for the clamped law. For the free linear oscillator
 * (d'' + 2 b d' + w0^2 d = 0, b = zeta w0, w = sqrt(w0^2 - b^2)) the textbook result is
 * e = exp(-pi b/w), i.e. zeta = -ln e / sqrt(pi^2 + ln^2 e), but it counts the end of the impact
 * where the dashpot pulls (F_n < 0 while d > 0). With F_n clamped at zero the bodies separate
 * where the force first reaches zero, at w t* = pi - 2 arctan(b/w), and leave with the speed they
 * have there (Schwager & Poeschel 2007, Granular Matter 9:465, eq. 17, written with
 * arctan(2bw/(w^2-b^2)) = 2 arctan(b/w)):
 *     e = exp(-(b/w) (pi - 2 arctan(b/w)))
 * so the textbook zeta would give a higher e (requested 0.3 -> 0.397, 0.5 -> 0.550, 0.9 -> 0.902:
 * tests/test_laws.c). linear_zeta solves the clamped relation for b/w (bisection; the right side
 * rises monotonically to 2 as b/w -> inf), so e is what the case asked for. The clamped
 * underdamped law cannot go below e = exp(-2) = 0.135; a smaller e gets zeta = 1 (critical
 * damping) and about that restitution.
 */
#ifndef TD_LAW_LINEAR_H
#define TD_LAW_LINEAR_H

#include <math.h>

#include "law_common.h"
#include "params.h"
#include "tangential_history.h"

typedef struct td_linear_params {
    double k_n;           /* N/m    normal stiffness */
    double kt_ratio;      /* 1      k_t / k_n (2/7 matches the normal and tangential periods of a
                                    solid sphere, Schaefer et al. 1996) */
    double restitution;   /* 1      e in (0, 1]; 0 = not given, use c_n */
    double c_n;           /* N*s/m  normal damping when no restitution is given */
    double c_t;           /* N*s/m  tangential damping */
    double friction;      /* 1      Coulomb coefficient mu */
    /* derived by linear_resolve: */
    double zeta;          /* 1      damping ratio from e, or < 0 when c_n is used as given */
} td_linear_params;

enum { TD_LINEAR_HISTORY = TD_TANGENTIAL_HISTORY };

/* The damping ratio whose clamped oscillator rebounds with restitution e (header comment). */
static inline double linear_zeta(double e)
{
    if (!(e < 1.0)) return 0.0;
    double target = -log(e);
    if (!(target < 2.0)) return 1.0;
    double lo = 0.0, hi = 1.0;  /* x = b/w; x (pi - 2 atan x) is increasing */
    while (hi * (3.14159265358979323846 - 2.0 * atan(hi)) < target) lo = hi, hi *= 2.0;
    for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
        double mid = 0.5 * (lo + hi);
        if (mid * (3.14159265358979323846 - 2.0 * atan(mid)) < target) lo = mid;
        else hi = mid;
    }
    double x = 0.5 * (lo + hi);
    return x / sqrt(1.0 + x * x);  /* zeta = b/w0, with w0^2 = w^2 + b^2 */
}

static inline void linear_resolve(td_linear_params *p)
{
    p->zeta = p->restitution > 0.0 ? linear_zeta(p->restitution) : -1.0;
}

/* One contact point. history: TD_LINEAR_HISTORY doubles, zero at first touch. */
static inline void linear_force(const td_linear_params *p, const td_contact_input *in, double *history,
                                td_contact_output *out)
{
    double c_n = p->zeta >= 0.0 ? 2.0 * p->zeta * sqrt(in->m_eff * p->k_n) : p->c_n;
    double fn = p->k_n * in->depth + c_n * in->depth_rate;
    if (fn < 0.0) fn = 0.0;
    double ft_len;
    td_vec3 ft = tangential_history_force(p->kt_ratio * p->k_n, p->c_t, p->friction * fn, in->normal,
                                          in->v_rel, in->dt, history, &ft_len);
    out->force = v3_madd(ft, in->normal, fn);
    out->normal = fn;
    out->tangential = ft_len;
    out->torque = v3_zero();
    out->k_t = p->kt_ratio * p->k_n;
}

/* sqrt(m_eff / k) over the stiffer of the normal and tangential springs, s */
static inline double linear_critical_time(const td_linear_params *p, double m_eff)
{
    double k = p->k_n * fmax(1.0, p->kt_ratio);
    return k > 0.0 ? sqrt(m_eff / k) : INFINITY;
}

enum { TD_LINEAR_PARAM_COUNT = 6 };
extern const td_param_desc linear_params_desc[TD_LINEAR_PARAM_COUNT];
void linear_batch(const void *params, int count, const td_contact_input *in, double *history,
                  td_contact_output *out, int history_stride);

/* The derivatives of linear_force (law_common.h); history before the call. */
static inline void linear_jacobian(const td_linear_params *p, const td_contact_input *in, const double *history,
                                   td_contact_jacobian *j)
{
    double c_n = p->zeta >= 0.0 ? 2.0 * p->zeta * sqrt(in->m_eff * p->k_n) : p->c_n;
    double fn = p->k_n * in->depth + c_n * in->depth_rate;
    double dfn_dd = p->k_n, dfn_dr = c_n;
    if (fn < 0.0) fn = 0.0, dfn_dd = 0.0, dfn_dr = 0.0;
    td_mat3 dFt_dv;
    td_vec3 dk, dc, dmax;
    tangential_history_jacobian(p->kt_ratio * p->k_n, p->c_t, p->friction * fn, in->normal, in->v_rel, in->dt,
                                history, TD_TANGENTIAL_CAP_LAMMPS, &dFt_dv, &dk, &dc, &dmax);
    j->dF_ddepth = v3_add(v3_scale(in->normal, dfn_dd), v3_scale(dmax, p->friction * dfn_dd));
    j->dF_drate = v3_add(v3_scale(in->normal, dfn_dr), v3_scale(dmax, p->friction * dfn_dr));
    j->dF_dv = dFt_dv;
}
void linear_jacobian_batch(const void *params, int count, const td_contact_input *in, const double *history,
                           td_contact_jacobian *jac, int history_stride);

#endif

/* kernels/tangential_history.h: the tangential spring with a Coulomb cap that Hertz-Mindlin and
 * the linear law share (LIGGGHTS `tangential history`, Cundall & Strack 1979).
 *
 * The spring s (m, world axes, 3 history doubles, zero at first touch) accumulates the tangential
 * relative displacement: s += v_t dt. Before the increment it is rotated back into the current
 * tangent plane with its length kept, because the contact frame turns as the bodies roll. The
 * force is F_t = -k_t s - c_t v_t; when |F_t| > mu F_n it is scaled to mu F_n and the spring is
 * rewritten so that it stores exactly the capped force (Coulomb slip), so that the contact does not
 * spring back by more than mu F_n / k_t after the slip ends.
 */
#ifndef TD_TANGENTIAL_HISTORY_H
#define TD_TANGENTIAL_HISTORY_H

#include "mat3.h"

enum { TD_TANGENTIAL_HISTORY = 3 };  /* doubles: the spring s (m), world axes */

/* The spring turned into the current tangent plane with its length kept, then advanced by
   v_t dt; *vt gets the tangential relative velocity. */
static inline td_vec3 tangential_spring_advance(td_vec3 n, td_vec3 v_rel, double dt, const double *history, td_vec3 *vt)
{
    *vt = v3_reject(v_rel, n);
    td_vec3 s = v3(history[0], history[1], history[2]);
    double s_len = v3_len(s);
    s = v3_reject(s, n);
    double s_len_new = v3_len(s);
    if (s_len_new > 0.0) s = v3_scale(s, s_len / s_len_new);
    return v3_madd(s, *vt, dt);
}

/* k_t (N/m), c_t (N*s/m), ft_max = mu F_n (N), n the unit normal, v_rel (m/s) b relative to a,
   dt (s). Updates history; returns F_t on b (N) and writes its magnitude to *ft_len. */
static inline td_vec3 tangential_history_force(double k_t, double c_t, double ft_max, td_vec3 n,
                                               td_vec3 v_rel, double dt, double *history,
                                               double *ft_len)
{
    td_vec3 vt;
    td_vec3 s = tangential_spring_advance(n, v_rel, dt, history, &vt);

    td_vec3 ft = v3_add(v3_scale(s, -k_t), v3_scale(vt, -c_t));
    double len = v3_len(ft);
    if (len > ft_max) {
        if (len > 0.0) {
            ft = v3_scale(ft, ft_max / len);
            /* the spring stores exactly the capped force: -k_t s - c_t v_t = ft */
            s = k_t > 0.0 ? v3_scale(v3_add(ft, v3_scale(vt, c_t)), -1.0 / k_t) : v3_zero();
        }
        len = ft_max;
    }
    history[0] = s.x;
    history[1] = s.y;
    history[2] = s.z;
    *ft_len = len;
    return ft;
}

/* Where the Coulomb cap applies (the Hertz law's "tangential_cap", law_hertz.h). The stick phase
   is the same in all three, F_t = -k_t s - c_t v_t; they differ in what slides and what the spring
   keeps:
   TD_TANGENTIAL_CAP_COULOMB  test |F_t| > mu F_n on spring + damping; sliding: F_t scaled to
                              mu F_n and the spring rewritten to hold all of it (s = -F_t / k_t).
                              |F_t| <= mu F_n always, and a sliding contact transmits exactly
                              mu F_n: the Coulomb impulse of rigid-body impact theory.
   TD_TANGENTIAL_CAP_LIGGGHTS LIGGGHTS tangential_model_history.h: the test is on the spring force
                              k_t |s| alone; sliding: the spring force scaled to mu F_n, undamped;
                              below the cap the damping is added uncapped, so early in an impact
                              (small spring, large c_t v_t) |F_t| exceeds mu F_n.
   TD_TANGENTIAL_CAP_LAMMPS   LAMMPS gran/hertz/history (tangential_history_force above): the
                              test is on spring + damping; the spring keeps the capped total minus
                              the damping, so with large c_t |v_t| it may point against the slip
                              and |F_t| falls below mu F_n while the contact still slides.
   Chung & Ooi (2011) two-sphere oblique impact, e = 0.5, sliding throughout: spin vs the Coulomb
   value +0.0 %, +12 %, -17 % (trackdem validate --only chung_ooi_6; docs/dem-tangential-cap.md). */
enum { TD_TANGENTIAL_CAP_COULOMB = 0, TD_TANGENTIAL_CAP_LIGGGHTS = 1, TD_TANGENTIAL_CAP_LAMMPS = 2 };

/* The same inputs as tangential_history_force, with the cap convention cap (TD_TANGENTIAL_CAP_*). */
static inline td_vec3 tangential_history_force_cap(double k_t, double c_t, double ft_max, td_vec3 n, td_vec3 v_rel,
                                                   double dt, double *history, double *ft_len, int cap)
{
    if (cap == TD_TANGENTIAL_CAP_LAMMPS) return tangential_history_force(k_t, c_t, ft_max, n, v_rel, dt, history, ft_len);
    td_vec3 vt;
    td_vec3 s = tangential_spring_advance(n, v_rel, dt, history, &vt);

    td_vec3 ft = v3_scale(s, -k_t);
    if (cap == TD_TANGENTIAL_CAP_COULOMB) ft = v3_madd(ft, vt, -c_t);
    double len = v3_len(ft);
    if (len > ft_max) {
        /* sliding: F_t at the cap, held by the spring; LIGGGHTS: the spring force alone, undamped */
        ft = len > 0.0 ? v3_scale(ft, ft_max / len) : v3_zero();
        s = k_t > 0.0 ? v3_scale(ft, -1.0 / k_t) : v3_zero();
        len = ft_max;
    } else if (cap == TD_TANGENTIAL_CAP_LIGGGHTS) {
        ft = v3_madd(ft, vt, -c_t);
        len = v3_len(ft);
    }
    history[0] = s.x;
    history[1] = s.y;
    history[2] = s.z;
    *ft_len = len;
    return ft;
}

/* Derivatives of tangential_history_force_cap's F_t (same arguments, history before the call):
   *dF_dv (3x3) with respect to v_rel, and the vectors dF/dk_t, dF/dc_t, dF/dft_max, so that a law
   whose k_t, c_t or cap depend on depth can chain them. */
static inline void tangential_history_jacobian(double k_t, double c_t, double ft_max, td_vec3 n, td_vec3 v_rel,
                                               double dt, const double *history, int cap, td_mat3 *dF_dv,
                                               td_vec3 *dF_dk, td_vec3 *dF_dc, td_vec3 *dF_dmax)
{
    td_vec3 vt;
    td_vec3 s = tangential_spring_advance(n, v_rel, dt, history, &vt);
    td_mat3 P = m3_plane(n);
    /* stick: F = -k s - c vt, s = s0' + vt dt */
    td_vec3 g = v3_scale(s, -k_t);
    double c_g = cap == TD_TANGENTIAL_CAP_LIGGGHTS ? 0.0 : c_t;  /* damping inside the capped part */
    g = v3_madd(g, vt, -c_g);
    double len = v3_len(g);
    if (len > ft_max && len > 0.0) {
        /* sliding: F = ft_max g/|g|, dF = ft_max/|g| (I - gg^T/|g|^2) dg + g/|g| dft_max */
        td_vec3 gh = v3_scale(g, 1.0 / len);
        td_mat3 Q = m3_scale(m3_plane(gh), ft_max / len);
        *dF_dv = m3_mul(Q, m3_scale(P, -(k_t * dt + c_g)));
        *dF_dk = m3_mul_v(Q, v3_neg(s));
        *dF_dc = m3_mul_v(Q, v3_scale(vt, -(c_g > 0.0 ? 1.0 : 0.0)));
        *dF_dmax = gh;
        return;
    }
    *dF_dv = m3_scale(P, -(k_t * dt + c_t));
    *dF_dk = v3_neg(s);
    *dF_dc = v3_neg(vt);
    *dF_dmax = v3_zero();
}

#endif

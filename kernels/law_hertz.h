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
#include <stdbool.h>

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

/* The law's per-material-pair constants, regrouped so that a contact costs 4 square roots and 3
   divisions instead of 7 and 5 (the same expressions as the formulas above):
     gamma_n = -2 sqrt(5/6) beta sqrt(2 Y* sRd m*) = c_n sqrt(sRd m*),  c_n = -2 sqrt(5/6) beta sqrt(2 Y*)
     gamma_t = -2 sqrt(5/6) beta sqrt(8 G* sRd m*) = gamma_n sqrt(4 G* / Y*)
     the spring's length-keeping scale s_len / s_len_new = sqrt(s_len^2 / s_len_new^2)
     the Coulomb test |F_t| > mu F_n on squares, the root taken only when sliding. */
typedef struct td_hertz_coef {
    double k43y;       /* Pa         4/3 Y*: F_n,el = k43y sRd d */
    double c_n;        /* Pa^(1/2)   -2 sqrt(5/6) beta sqrt(2 Y*): gamma_n = c_n sqrt(sRd m*) */
    double t_ratio;    /* 1          sqrt(4 G* / Y*): gamma_t = t_ratio gamma_n */
    double g8;         /* Pa         8 G*: k_t = g8 sRd */
    double mu;         /* 1          Coulomb friction */
    double cap;        /* -          TD_TANGENTIAL_CAP_* of the law (tangential_history.h) */
} td_hertz_coef;

/* The constants of resolved params (hertz_resolve first). */
static inline td_hertz_coef hertz_coef(const td_hertz_params *p)
{
    const double sqrt56 = 0.91287092917527685576;  /* sqrt(5/6) */
    td_hertz_coef c;
    c.k43y = (4.0 / 3.0) * p->Y_eff;
    c.c_n = -2.0 * sqrt56 * p->beta * sqrt(2.0 * p->Y_eff);
    c.t_ratio = sqrt(4.0 * p->G_eff / p->Y_eff);
    c.g8 = 8.0 * p->G_eff;
    c.mu = p->friction;
    c.cap = p->tangential_cap;
    return c;
}

/* The law at one contact, the scalar form: overlap depth (m), its rate (m/s, > 0 approaching: the
   DEM kernels pass -v.n), R* (m), m* (kg), the unit normal n from the first body to the second and
   the velocity v of the second's material point relative to the first's (m/s; the law uses its
   tangential part); advances the spring h (TD_HERTZ_HISTORY doubles, m)
   and writes the tangential force on the second body into ft (N); returns the normal force (N,
   >= 0, before any added law), *kt the tangential stiffness (N/m). Every Hertz contact runs it:
   bodies (hertz_mindlin_force), the DEM pairs (kernels/dem_pair.h) and walls (dem_wall.h). */
static inline double hertz_mindlin_law(const td_hertz_coef *c, double depth, double depth_rate, double r_eff,
                                       double m_eff, double nx, double ny, double nz, double vx, double vy, double vz,
                                       double dt, double *h, double ft[3], double *kt)
{
    double sRd = sqrt(r_eff * depth);
    double gn = c->c_n * sqrt(sRd * m_eff);
    double gt = c->t_ratio * gn;
    double St = c->g8 * sRd;
    double vn = vx * nx + vy * ny + vz * nz;
    double fn = c->k43y * sRd * depth + gn * depth_rate;
    if (fn < 0.0) fn = 0.0;
    double tx = vx - vn * nx, ty = vy - vn * ny, tz = vz - vn * nz;

    /* the spring turned into the tangent plane with its length kept, then advanced */
    double sx = h[0], sy = h[1], sz = h[2];
    double s2 = sx * sx + sy * sy + sz * sz;
    if (s2 > 0.0) {
        double sn = sx * nx + sy * ny + sz * nz;
        sx -= sn * nx, sy -= sn * ny, sz -= sn * nz;
        double s2n = sx * sx + sy * sy + sz * sz;
        if (s2n > 0.0) {
            double k = sqrt(s2 / s2n);
            sx *= k, sy *= k, sz *= k;
        }
    }
    sx += tx * dt, sy += ty * dt, sz += tz * dt;
    double ftx = -St * sx, fty = -St * sy, ftz = -St * sz, ftmax = c->mu * fn;
    if (c->cap != TD_TANGENTIAL_CAP_LIGGGHTS) ftx -= gt * tx, fty -= gt * ty, ftz -= gt * tz;
    double ft2 = ftx * ftx + fty * fty + ftz * ftz;
    if (ft2 > ftmax * ftmax) {
        double k = ftmax / sqrt(ft2);
        ftx *= k, fty *= k, ftz *= k;
        /* the spring holds the capped force (coulomb, liggghts) or it minus the damping (lammps) */
        if (St > 0.0) {
            double is = -1.0 / St;
            if (c->cap == TD_TANGENTIAL_CAP_LAMMPS) sx = (ftx + gt * tx) * is, sy = (fty + gt * ty) * is, sz = (ftz + gt * tz) * is;
            else sx = ftx * is, sy = fty * is, sz = ftz * is;
        } else {
            sx = sy = sz = 0.0;
        }
    } else if (c->cap == TD_TANGENTIAL_CAP_LIGGGHTS) {
        ftx -= gt * tx, fty -= gt * ty, ftz -= gt * tz;  /* damping added below the cap only */
    }
    h[0] = sx, h[1] = sy, h[2] = sz;
    ft[0] = ftx, ft[1] = fty, ft[2] = ftz;
    *kt = St;
    return fn;
}

/* hertz_mindlin_law for one lane of a vector loop, the vector form: branch-free (every lane
   computes both sides, selects choose), the same operations and so the same bits; all three
   tangential caps (cap: TD_TANGENTIAL_CAP_*); the coefficients as loose values (loop constants for one
   material pair, gathers otherwise). *sx .. *sz: the spring, in and out; *Fx .. *Fz: the force on
   the second body, F_t + F_n n. The batched DEM pair kernel's law (kernels/dem_pair.c). */
static inline __attribute__((always_inline)) void hertz_mindlin_lane(double k43y, double c_n, double t_ratio, double g8,
                                                                     double mu, int cap, double depth,
                                                                     double depth_rate, double r_eff, double m_eff,
                                                                     double nx, double ny, double nz, double vx,
                                                                     double vy, double vz, double dt, double *sx_,
                                                                     double *sy_, double *sz_, double *Fx, double *Fy,
                                                                     double *Fz)
{
    double sRd = sqrt(r_eff * depth);
    double gn = c_n * sqrt(sRd * m_eff);
    double gt = t_ratio * gn;
    double St = g8 * sRd;
    double vn = vx * nx + vy * ny + vz * nz;
    double fn = k43y * sRd * depth + gn * depth_rate;
    fn = fn < 0.0 ? 0.0 : fn;
    double tx = vx - vn * nx, ty = vy - vn * ny, tz = vz - vn * nz;
    /* the spring turned into the tangent plane with its length kept: a zero spring stays exactly
       zero through the projection, and a scale of 1 is exact */
    double sx = *sx_, sy = *sy_, sz = *sz_;
    double s2 = sx * sx + sy * sy + sz * sz;
    double sn = sx * nx + sy * ny + sz * nz;
    double px = sx - sn * nx, py = sy - sn * ny, pz = sz - sn * nz;
    double s2n = px * px + py * py + pz * pz;
    bool turn = s2 > 0.0, keep = turn & (s2n > 0.0);
    double ks_all = sqrt(s2 / (keep ? s2n : 1.0));  /* every lane computes, keep selects */
    double ks = keep ? ks_all : 1.0;
    sx = turn ? px * ks : sx, sy = turn ? py * ks : sy, sz = turn ? pz * ks : sz;
    sx += tx * dt, sy += ty * dt, sz += tz * dt;
    bool lammps = cap == TD_TANGENTIAL_CAP_LAMMPS, liggghts = cap == TD_TANGENTIAL_CAP_LIGGGHTS;
    /* spring alone (the liggghts test) and spring + damping (the others, and liggghts below the cap) */
    double fsx = -St * sx, fsy = -St * sy, fsz = -St * sz;
    double fdx = fsx - gt * tx, fdy = fsy - gt * ty, fdz = fsz - gt * tz;
    double ftx = liggghts ? fsx : fdx, fty = liggghts ? fsy : fdy, ftz = liggghts ? fsz : fdz;
    double ft2 = ftx * ftx + fty * fty + ftz * ftz, ftmax = mu * fn;
    bool slip = ft2 > ftmax * ftmax;
    double kc_all = ftmax / sqrt(slip ? ft2 : 1.0);
    double kc = slip ? kc_all : 1.0;
    ftx *= kc, fty *= kc, ftz *= kc;
    bool damped_below = liggghts & !slip;
    ftx = damped_below ? fdx : ftx, fty = damped_below ? fdy : fty, ftz = damped_below ? fdz : ftz;
    /* sliding: the spring holds the capped force (tangential_cap coulomb and liggghts, -k_t s = F_t)
       or it minus the damping (lammps, -k_t s - c_t v_t = F_t) */
    bool stiff = St > 0.0;
    double is = -1.0 / (stiff ? St : 1.0);
    double qx = stiff ? (lammps ? ftx + gt * tx : ftx) * is : 0.0, qy = stiff ? (lammps ? fty + gt * ty : fty) * is : 0.0;
    double qz = stiff ? (lammps ? ftz + gt * tz : ftz) * is : 0.0;
    *sx_ = slip ? qx : sx, *sy_ = slip ? qy : sy, *sz_ = slip ? qz : sz;
    *Fx = ftx + fn * nx, *Fy = fty + fn * ny, *Fz = ftz + fn * nz;
}

/* One contact point of the law table's interface (law_common.h): hertz_mindlin_law on the
   contact input. history: TD_HERTZ_HISTORY doubles, zero at first touch. The batch (law.c's row)
   resolves the constants once per batch. */
static inline void hertz_mindlin_contact(const td_hertz_coef *c, const td_contact_input *in, double *history,
                                         td_contact_output *out)
{
    double ft[3];
    td_vec3 n = in->normal, v = in->v_rel;
    double fn = hertz_mindlin_law(c, in->depth, in->depth_rate, in->r_eff, in->m_eff, n.x, n.y, n.z, v.x, v.y, v.z,
                                  in->dt, history, ft, &out->k_t);
    td_vec3 f = v3(ft[0], ft[1], ft[2]);
    out->force = v3_madd(f, n, fn);
    out->normal = fn;
    out->tangential = v3_len(f);
    out->torque = v3_zero();
}

/* The same from the params (its constants computed here: tests and single contacts). */
static inline void hertz_mindlin_force(const td_hertz_params *p, const td_contact_input *in, double *history,
                                       td_contact_output *out)
{
    td_hertz_coef c = hertz_coef(p);
    hertz_mindlin_contact(&c, in, history, out);
}

/* the case-facing keys (sized so that the registry row can take TD_TABLE of it) */
enum { TD_HERTZ_PARAM_COUNT = 4 };
extern const td_param_desc hertz_params_desc[TD_HERTZ_PARAM_COUNT];
extern const int hertz_params_desc_count;
void hertz_batch(const void *params, int count, const td_contact_input *in, double *history,
                 td_contact_output *out, int history_stride);

/* Critical time: Hertz stiffness is depth-dependent, so the dt check (src/mb/law.c, the law table's
   hertz_mindlin row, for bodies and grains alike) uses a Rayleigh time from density, E and nu. */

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

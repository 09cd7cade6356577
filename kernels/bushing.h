/* kernels/bushing.h: the force math of RecurDyn's track bushing (SPEC 2.4), which also serves
 * as a revolute joint (pin rotation free) and a prismatic joint (axial translation free).
 *
 * Between anchor p_a on body a and p_b on body b, with pin axes u_a, u_b (world):
 *   n      = (u_a + u_b)/|u_a + u_b|, the pin axis shared by the two sides
 *   d      = p_b - p_a, split into d_ax = (d.n) n and d_rad = d - d_ax; v likewise (anchor speeds)
 *   F_b    = -(k_rad d_rad + k_ax d_ax) - (c_rad v_rad + c_ax v_ax),  F_a = -F_b
 *   theta  = pin angle of b relative to a about n, from reference vectors fixed in each body
 *            (zero at assembly, unwrapped over turns)
 *   T_pin  = -k_rot (theta - free) - c_rot w_pin   for theta >  free
 *          = -k_rot (theta + free) - c_rot w_pin   for theta < -free
 *          = 0                                     within +-free (no torque in the free band)
 *   T_bend = -k_bend phi e - c_bend (w_rel - (w_rel.n) n), where the axes are misaligned by phi
 *            about e = (u_a x u_b)/|u_a x u_b| (bending and torsion: one stiffness for both)
 *   torque on b = T_pin n + T_bend (+ the moment of F_b), on a the opposite.
 *
 * Rest state and why: the translational springs rest at coincident anchors, so that a track laid
 * out with stretched links (the track builder's pretension F_t) carries that tension from the
 * first step; the pin rotation rests at the assembled angle, so that a track wrapped around its
 * wheels carries no bending preload; the bending springs rest at parallel axes.
 * Both forces act at the anchors' midpoint, so the pair has no net moment about any point
 * (Newton's third law holds for torques as well as forces even while the anchors are apart).
 * The kernel is pure: the element (src/mb/element.c) turns body poses into this input.
 */
#ifndef TD_BUSHING_H
#define TD_BUSHING_H

#include <math.h>
#include <stdbool.h>

#include "mat3.h"
#include "quat.h"

typedef struct td_bushing_params {
    double k_radial;    /* N/m        translational stiffness across the pin axis */
    double k_axial;     /* N/m        translational stiffness along the pin axis */
    double c_radial;    /* N*s/m      translational damping across the pin axis */
    double c_axial;     /* N*s/m      translational damping along the pin axis */
    double k_rot;       /* N*m/rad    rotational stiffness about the pin axis, outside the free band */
    double c_rot;       /* N*m*s/rad  rotational damping about the pin axis, outside the free band */
    double free_angle;  /* rad        half-width of the band without pin torque */
    double k_bend;      /* N*m/rad    bending/torsion stiffness about the two axes across the pin */
    double c_bend;      /* N*m*s/rad  bending/torsion damping */
} td_bushing_params;

typedef struct td_bushing_input {
    td_vec3 p_a, p_b;      /* m      anchors, world */
    td_vec3 v_a, v_b;      /* m/s    velocities of the anchor points */
    td_vec3 w_a, w_b;      /* rad/s  body angular velocities */
    td_vec3 u_a, u_b;      /* 1      pin axes, world, unit */
    td_vec3 ref_a, ref_b;  /* 1      reference vectors across the pin, fixed in each body, world */
    double theta_prev;     /* rad    the unwrapped pin angle of the previous call */
    double cos_prev, sin_prev;  /* 1  its direction as that call returned it (r cos, r sin: any r > 0) */
} td_bushing_input;

typedef struct td_bushing_output {
    td_vec3 point;     /* m     where F acts on both bodies: the anchors' midpoint */
    td_vec3 force;     /* N     on b (a gets -force) */
    td_vec3 torque;    /* N*m   couple on b besides the moment of force (a gets -torque) */
    double theta;      /* rad   unwrapped pin angle of b relative to a */
    double cos_theta, sin_theta;  /* 1  its direction (r cos, r sin, r ~ 1), for the next call */
    double pin_torque; /* N*m   T_pin, on b about n */
} td_bushing_output;

/* Joints as stiff bushings: one translational stiffness and damping for all directions they
   hold, stiff bending; a revolute frees the pin rotation, a prismatic the axial translation. */
typedef struct td_joint_params {
    double k;       /* N/m        translational stiffness (across the axis; also along it for a revolute) */
    double c;       /* N*s/m      translational damping, likewise */
    double k_rot;   /* N*m/rad    prismatic: twist stiffness about the axis; revolute: unused */
    double c_rot;   /* N*m*s/rad  prismatic: twist damping; revolute: pin damping (joint friction) */
    double k_bend;  /* N*m/rad    bending stiffness across the axis */
    double c_bend;  /* N*m*s/rad  bending damping */
} td_joint_params;

static inline td_bushing_params bushing_from_revolute(const td_joint_params *j)
{
    td_bushing_params b = {j->k, j->k, j->c, j->c, 0.0, j->c_rot, 0.0, j->k_bend, j->c_bend};
    return b;
}
static inline td_bushing_params bushing_from_prismatic(const td_joint_params *j)
{
    td_bushing_params b = {j->k, 0.0, j->c, 0.0, j->k_rot, j->c_rot, 0.0, j->k_bend, j->c_bend};
    return b;
}

/* the dead band of the free angle */
static inline double bushing_dead_band(double theta, double free_angle)
{
    if (theta > free_angle) return theta - free_angle;
    if (theta < -free_angle) return theta + free_angle;
    return 0.0;
}

/* The unwrapped pin angle from x = r cos(theta), y = r sin(theta) (r > 0, ~1) and the last call's
   angle: its increment is the angle of (x, y) turned back by the last call's (x, y), a few
   milliradians per step, where the series of atan(q) to q^7 is exact to rounding (the next term is
   q^9 / 9 < 2e-19 for q <= 1e-2) and costs a division instead of an atan2 (which stays for larger
   increments). Both angles' scales cancel in the quotient, so (x, y) is kept for the next call as
   it is, unnormalised. */
static inline double bushing_pin_angle_impl(double x, double y, const td_bushing_input *in, double *c, double *s,
                                            bool exact, double *series)
{
    double X = x * in->cos_prev + y * in->sin_prev, Y = y * in->cos_prev - x * in->sin_prev, d;
    bool small = X > 0.0 && fabs(Y) <= 1e-2 * X;
    *series = small ? *series : 0.0;
    if (small || !exact) {
        double q = Y / X, q2 = q * q;
        d = q * (1.0 + q2 * (-1.0 / 3.0 + q2 * (0.2 + q2 * (-1.0 / 7.0))));
    } else {
        d = atan2(Y, X);
    }
    bool turned = x != 0.0 || y != 0.0;
    *c = turned ? x : in->cos_prev;
    *s = turned ? y : in->sin_prev;
    return in->theta_prev + d;
}
static inline double bushing_pin_angle(double x, double y, const td_bushing_input *in, double *c, double *s)
{
    double series = 1.0;
    return bushing_pin_angle_impl(x, y, in, c, s, true, &series);
}

/* phi / s for the bending angle phi = atan2(s, c) between the two axes (s = |u_a x u_b|, given as
   s2 = s^2, and c = u_a.u_b): for a track pin s is ~1e-4, where the series of atan(x)/x to x^6 is
   exact to rounding (the next term is x^8 / 9 < 1e-24 for x <= 1e-3) and needs neither the square
   root nor an atan2 */
static inline double bushing_bend_ratio_impl(double s2, double c, bool exact, double *series)
{
    bool small = c > 0.0 && s2 <= 1e-6 * c * c;
    *series = small ? *series : 0.0;
    if (small || !exact) {
        double ic = 1.0 / c, x2 = s2 * ic * ic;
        return (1.0 + x2 * (-1.0 / 3.0 + x2 * (0.2 + x2 * (-1.0 / 7.0)))) * ic;
    }
    double s = sqrt(s2);
    return s > 0.0 ? atan2(s, c) / s : 1.0 / c;
}
static inline double bushing_bend_ratio(double s2, double c)
{
    double series = 1.0;
    return bushing_bend_ratio_impl(s2, c, true, &series);
}

/* exact false (the lanes of bushing_batch.c): the two angles by their series only, and *series
   set to 0 where that was not exact (the caller then takes the element through bushing_force). A
   double, not a bool: GCC 12 does not vectorise the lanes with a bool flag among the doubles. */
static inline void bushing_force_impl(const td_bushing_params *p, const td_bushing_input *in, td_bushing_output *out,
                                      bool exact, double *series)
{
    td_vec3 n = v3_add(in->u_a, in->u_b);
    double n_len = v3_len(n);
    n = n_len > 0.0 ? v3_scale(n, 1.0 / n_len) : in->u_a;

    td_vec3 d = v3_sub(in->p_b, in->p_a), v = v3_sub(in->v_b, in->v_a);
    td_vec3 d_ax = v3_scale(n, v3_dot(d, n)), v_ax = v3_scale(n, v3_dot(v, n));
    td_vec3 f = v3_add(v3_scale(v3_sub(d, d_ax), -p->k_radial), v3_scale(d_ax, -p->k_axial));
    f = v3_add(f, v3_add(v3_scale(v3_sub(v, v_ax), -p->c_radial), v3_scale(v_ax, -p->c_axial)));

    /* pin angle: both references projected across n */
    td_vec3 ra = v3_reject(in->ref_a, n), rb = v3_reject(in->ref_b, n);
    double theta = bushing_pin_angle_impl(v3_dot(ra, rb), v3_dot(n, v3_cross(ra, rb)), in, &out->cos_theta,
                                          &out->sin_theta, exact, series);
    td_vec3 w_rel = v3_sub(in->w_b, in->w_a);
    double w_pin = v3_dot(w_rel, n);
    double bent = bushing_dead_band(theta, p->free_angle);
    bool engaged = theta > p->free_angle || theta < -p->free_angle;
    double t_pin = engaged ? -p->k_rot * bent - p->c_rot * w_pin : 0.0;

    /* bending/torsion: the rotation that takes u_a to u_b */
    td_vec3 e = v3_cross(in->u_a, in->u_b);
    double s2 = v3_len2(e);
    double ratio = bushing_bend_ratio_impl(s2, v3_dot(in->u_a, in->u_b), exact, series);
    td_vec3 t_bend = s2 > 0.0 ? v3_scale(e, -p->k_bend * ratio) : v3_zero();
    t_bend = v3_madd(t_bend, v3_reject(w_rel, n), -p->c_bend);

    out->point = v3_scale(v3_add(in->p_a, in->p_b), 0.5);
    out->force = f;
    out->torque = v3_madd(t_bend, n, t_pin);
    out->theta = theta;
    out->pin_torque = t_pin;
}
static inline void bushing_force(const td_bushing_params *p, const td_bushing_input *in, td_bushing_output *out)
{
    double series = 1.0;
    bushing_force_impl(p, in, out, true, &series);
}

/* The element's dt bound: sqrt(m/k) for each spring and m/c for each damper (the same half of
   the symplectic-Euler stability limit, 2 sqrt(m/k) and 2 m/c), translational ones with the
   effective mass m_eff (kg), rotational ones with the effective inertia i_eff (kg*m^2). */
static inline double element_critical_time(double m_eff, double k, double c)
{
    double t = INFINITY;
    if (k > 0.0 && m_eff > 0.0) t = fmin(t, sqrt(m_eff / k));
    if (c > 0.0 && m_eff > 0.0) t = fmin(t, m_eff / c);
    return t;
}

/* i_eff is the effective inertia about the pin axis (what the world's dt check passes); the
   bending modes are bounded with it as well, which is exact for a symmetric body and otherwise
   an estimate of the order of the inertia across the pin. */
static inline double bushing_critical_time(const td_bushing_params *p, double m_eff, double i_eff)
{
    double t = fmin(element_critical_time(m_eff, p->k_radial, p->c_radial),
                    element_critical_time(m_eff, p->k_axial, p->c_axial));
    t = fmin(t, element_critical_time(i_eff, p->k_rot, p->c_rot));
    return fmin(t, element_critical_time(i_eff, p->k_bend, p->c_bend));
}

/* Derivatives of bushing_force's outputs (force F on b and couple C on b) with respect to its
   kinematic inputs, at the same input: d = p_b - p_a and v = v_b - v_a (the anchors' offset and
   its rate), the axes u_a, u_b, the references ref_a, ref_b and w_rel = w_b - w_a. The element
   (src/mb/element.c) chains them to the bodies' coordinates for the implicit integrator. Exact,
   including the turning of the shared axis n = (u_a + u_b)/|u_a + u_b| and the atan2 of the pin
   angle (tests/test_jacobians.c checks every block against central differences). */
typedef struct td_bushing_jacobian {
    td_mat3 dF_dd, dF_dv, dF_dua, dF_dub;                 /* N/m, N*s/m, N, N */
    td_mat3 dC_dua, dC_dub, dC_dra, dC_drb, dC_dw;        /* N*m, N*m, N*m, N*m, N*m*s/rad */
} td_bushing_jacobian;

static inline void bushing_jacobian(const td_bushing_params *p, const td_bushing_input *in, td_bushing_jacobian *j)
{
    td_vec3 s = v3_add(in->u_a, in->u_b);
    double s_len = v3_len(s);
    td_vec3 n = s_len > 0.0 ? v3_scale(s, 1.0 / s_len) : in->u_a;
    td_mat3 P = m3_plane(n);
    td_mat3 N = s_len > 0.0 ? m3_scale(P, 1.0 / s_len) : m3_zero();  /* dn/du_a = dn/du_b */
    td_mat3 nn = m3_outer(n, n), I = m3_identity();

    /* force: F = -(k_r P + k_ax nn) d - (c_r P + c_ax nn) v */
    td_vec3 d = v3_sub(in->p_b, in->p_a), v = v3_sub(in->v_b, in->v_a);
    j->dF_dd = m3_scale(m3_add(m3_scale(P, p->k_radial), m3_scale(nn, p->k_axial)), -1.0);
    j->dF_dv = m3_scale(m3_add(m3_scale(P, p->c_radial), m3_scale(nn, p->c_axial)), -1.0);
    td_mat3 dF_dn = m3_add(m3_scale(m3_add(m3_outer(n, d), m3_scale(I, v3_dot(n, d))), -(p->k_axial - p->k_radial)),
                           m3_scale(m3_add(m3_outer(n, v), m3_scale(I, v3_dot(n, v))), -(p->c_axial - p->c_radial)));
    j->dF_dua = m3_mul(dF_dn, N);
    j->dF_dub = j->dF_dua;

    /* pin angle theta = atan2(y, x), y = n.(ra x rb), x = ra.rb, ra = P ref_a, rb = P ref_b */
    td_vec3 ra = v3_reject(in->ref_a, n), rb = v3_reject(in->ref_b, n);
    double y = v3_dot(n, v3_cross(ra, rb)), x = v3_dot(ra, rb), r2 = x * x + y * y;
    td_vec3 dth_dra = v3_zero(), dth_drb = v3_zero(), dth_dn = v3_zero();
    if (r2 > 0.0) {
        dth_dra = v3_scale(v3_sub(v3_scale(v3_cross(rb, n), x), v3_scale(rb, y)), 1.0 / r2);
        dth_drb = v3_scale(v3_sub(v3_scale(v3_cross(n, ra), x), v3_scale(ra, y)), 1.0 / r2);
        dth_dn = v3_scale(v3_cross(ra, rb), x / r2);
        /* ra = ref_a - n (n.ref_a): dra/dn = -(n ref_a^T + (n.ref_a) I) */
        td_mat3 dra_dn = m3_scale(m3_add(m3_outer(n, in->ref_a), m3_scale(I, v3_dot(n, in->ref_a))), -1.0);
        td_mat3 drb_dn = m3_scale(m3_add(m3_outer(n, in->ref_b), m3_scale(I, v3_dot(n, in->ref_b))), -1.0);
        dth_dn = v3_add(dth_dn, v3_add(v3_mul_m3(dth_dra, dra_dn), v3_mul_m3(dth_drb, drb_dn)));
    }
    td_vec3 dth_dref_a = v3_mul_m3(dth_dra, P), dth_dref_b = v3_mul_m3(dth_drb, P);
    td_vec3 dth_du = v3_mul_m3(dth_dn, N);  /* the same for u_a and u_b */

    /* pin torque T = -k_rot band(theta) - c_rot w_rel.n outside the free band; couple T n */
    td_vec3 w_rel = v3_sub(in->w_b, in->w_a);
    double c_theta, s_theta;
    double theta = bushing_pin_angle(x, y, in, &c_theta, &s_theta);
    int active = theta > p->free_angle || theta < -p->free_angle;
    double T = active ? -p->k_rot * bushing_dead_band(theta, p->free_angle) - p->c_rot * v3_dot(w_rel, n) : 0.0;
    double dT_dth = active ? -p->k_rot : 0.0;
    td_vec3 dT_dw = active ? v3_scale(n, -p->c_rot) : v3_zero();
    td_vec3 dT_dn = active ? v3_scale(w_rel, -p->c_rot) : v3_zero();
    td_vec3 dT_du = v3_add(v3_scale(dth_du, dT_dth), v3_mul_m3(dT_dn, N));
    /* d(T n)/du = n dT/du + T dn/du */
    td_mat3 dCpin_du = m3_add(m3_outer(n, dT_du), m3_scale(N, T));
    j->dC_dra = m3_outer(n, v3_scale(dth_dref_a, dT_dth));
    j->dC_drb = m3_outer(n, v3_scale(dth_dref_b, dT_dth));
    j->dC_dw = m3_outer(n, dT_dw);

    /* bending: -k_bend g e with e = u_a x u_b, g = phi / |e|, phi = atan2(|e|, u_a.u_b);
       damping -c_bend P w_rel */
    td_vec3 e = v3_cross(in->u_a, in->u_b);
    double se = v3_len(e), c = v3_dot(in->u_a, in->u_b);
    double g, dg_ds, dg_dc = -1.0 / (se * se + c * c);
    if (se > 1e-4) {
        double phi = atan2(se, c);
        g = phi / se;
        dg_ds = (c / (se * se + c * c) * se - phi) / (se * se);
    } else {
        /* the series of atan(s/c)/s: 1/c - s^2/(3 c^3); the quotient above loses all digits */
        g = bushing_bend_ratio(se * se, c);
        dg_ds = -2.0 * se / (3.0 * c * c * c);
    }
    td_vec3 e_hat = se > 0.0 ? v3_scale(e, 1.0 / se) : v3_zero();
    td_mat3 de_dua = m3_scale(m3_skew(in->u_b), -1.0), de_dub = m3_skew(in->u_a);
    /* d(g e)/du = g de/du + e (dg/ds e_hat^T de/du + dg/dc dc/du) */
    td_mat3 dge_dua = m3_add(m3_scale(de_dua, g),
                             m3_outer(e, v3_add(v3_scale(v3_mul_m3(e_hat, de_dua), dg_ds), v3_scale(in->u_b, dg_dc))));
    td_mat3 dge_dub = m3_add(m3_scale(de_dub, g),
                             m3_outer(e, v3_add(v3_scale(v3_mul_m3(e_hat, de_dub), dg_ds), v3_scale(in->u_a, dg_dc))));
    /* d(-c_bend P w)/dn = c_bend (n w^T + (n.w) I) */
    td_mat3 dBd_dn = m3_scale(m3_add(m3_outer(n, w_rel), m3_scale(I, v3_dot(n, w_rel))), p->c_bend);
    td_mat3 dBd_du = m3_mul(dBd_dn, N);
    j->dC_dua = m3_add(m3_add(m3_scale(dge_dua, -p->k_bend), dBd_du), dCpin_du);
    j->dC_dub = m3_add(m3_add(m3_scale(dge_dub, -p->k_bend), dBd_du), dCpin_du);
    j->dC_dw = m3_add(j->dC_dw, m3_scale(P, -p->c_bend));
}

/* ---- the element around the kernel: the two bodies' states in, wrenches and report out ------------ */

/* One side's body: centre, attitude, velocities (the ground: zero, identity, zero). */
typedef struct td_bushing_body {
    td_vec3 x;  /* m      centre of mass */
    td_quat q;  /* 1      body to world */
    td_vec3 v;  /* m/s */
    td_vec3 w;  /* rad/s */
} td_bushing_body;

/* The element's body-frame geometry and what its last call left. */
typedef struct td_bushing_frame {
    td_vec3 anchor_a, anchor_b;        /* m  body frames (anchor_b in world on the ground) */
    td_vec3 axis_a, axis_b;            /* 1  body frames */
    td_vec3 ref_a, ref_b;              /* 1  body frames, across the pin */
    double theta_prev, cos_prev, sin_prev;
    bool a_is_body, b_is_body;         /* false: that side is the ground */
} td_bushing_frame;

/* What one call gives: the wrenches about each body's centre of mass, the pin angle with its
   direction for the next call, and the element's report (tension, pin torque, theta, offset). */
typedef struct td_bushing_result {
    td_vec3 force_a, torque_a, force_b, torque_b;  /* N, N*m */
    double theta, cos_theta, sin_theta;            /* rad, 1, 1 */
    double tension, pin_torque, offset;            /* N, N*m, m */
} td_bushing_result;

static inline td_vec3 bushing_point_velocity(const td_bushing_body *k, td_vec3 p)
{
    return v3_add(k->v, v3_cross(k->w, v3_sub(p, k->x)));
}

/* The kernel's input: three body-fixed vectors per side by one rotation matrix each (fewer
   operations than three quaternion rotations). */
static inline td_bushing_input bushing_input(const td_bushing_body *a, const td_bushing_body *b,
                                             const td_bushing_frame *f)
{
    td_bushing_input in;
    td_mat3 Ra = quat_to_mat3(a->q), Rb = quat_to_mat3(b->q);
    in.p_a = v3_add(a->x, m3_mul_v(Ra, f->anchor_a));
    in.p_b = v3_add(b->x, m3_mul_v(Rb, f->anchor_b));
    in.v_a = bushing_point_velocity(a, in.p_a);
    in.v_b = bushing_point_velocity(b, in.p_b);
    in.w_a = a->w;
    in.w_b = b->w;
    in.u_a = m3_mul_v(Ra, f->axis_a);
    in.u_b = m3_mul_v(Rb, f->axis_b);
    in.ref_a = m3_mul_v(Ra, f->ref_a);
    in.ref_b = m3_mul_v(Rb, f->ref_b);
    in.theta_prev = f->theta_prev;
    in.cos_prev = f->cos_prev, in.sin_prev = f->sin_prev;
    return in;
}

/* The whole element for one call (src/mb/element.c's bushing, and bushing_batch.c's lanes with
   exact false: see bushing_force_impl). Both forces act at the anchors' midpoint. The tension is
   positive when the pull on b points back towards a: the force along the anchors' offset (the
   direction the pin spring pulls in), signed by the line between the two bodies (a ground side
   counts at its anchor). Projected on that line instead, a track bushing on a wheel, where two
   shoes meet at an angle, read ~5 % low (987 N carried, 944 N reported on the weeder's idler). */
static inline void bushing_element_impl(const td_bushing_params *p, const td_bushing_body *a, const td_bushing_body *b,
                                        const td_bushing_frame *f, td_bushing_result *r, bool exact, double *series)
{
    td_bushing_input in = bushing_input(a, b, f);
    td_bushing_output out;
    bushing_force_impl(p, &in, &out, exact, series);
    r->force_b = out.force;
    r->torque_b = v3_add(v3_cross(v3_sub(out.point, b->x), out.force), out.torque);
    r->force_a = v3_neg(out.force);
    r->torque_a = v3_sub(v3_cross(v3_sub(out.point, a->x), v3_neg(out.force)), out.torque);
    r->theta = out.theta, r->cos_theta = out.cos_theta, r->sin_theta = out.sin_theta;

    td_vec3 offset = v3_sub(in.p_b, in.p_a);
    double off_len = v3_len(offset);
    td_vec3 ca = f->a_is_body ? a->x : in.p_a, cb = f->b_is_body ? b->x : in.p_b, l = v3_sub(cb, ca);
    /* only the line's direction counts for the sign, so it needs no normalising */
    td_vec3 along_offset = v3_scale(offset, (v3_dot(offset, l) >= 0.0 ? 1.0 : -1.0) / off_len);
    double len = v3_len(l);
    td_vec3 along_line = len > 0.0 ? v3_scale(l, 1.0 / len) : v3_zero();
    td_vec3 along = off_len > 1e-12 ? along_offset : along_line;
    r->tension = -v3_dot(out.force, along);
    r->pin_torque = out.pin_torque;
    r->offset = off_len;
}

static inline void bushing_element(const td_bushing_params *p, const td_bushing_body *a, const td_bushing_body *b,
                                   const td_bushing_frame *f, td_bushing_result *r)
{
    double series = 1.0;
    bushing_element_impl(p, a, b, f, r, true, &series);
}

#endif

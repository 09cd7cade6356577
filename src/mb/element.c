/* src/mb/element.c: the force-element registry (SPEC 2.4). A new element kind is one row here plus
 * its pure force math in kernels/ (bushing.h, element_spring.h, element_motor.h).
 *
 * The rows turn the two bodies' kinematic states into the kernels' inputs (anchor points and
 * velocities, axes in world axes) and the kernels' outputs into the two wrenches. The ground
 * (index -1) arrives as the identity pose at rest, so its anchor and axis are world values and
 * the same code serves both cases. Forces act at one point for both bodies, so each element's
 * pair of wrenches is equal and opposite about any point.
 *
 * state[] per kind:
 *   bushing, revolute, prismatic  [0..2] reference across the pin in a's frame, [3..5] in b's
 *                                 frame (equal in the world at assembly), [6] unwrapped pin angle,
 *                                 [7..8] its direction (r cos, r sin; bushing_pin_angle)
 *   spring                        [0] extension at assembly (m)
 *   motor                         [0] angle lag behind the speed profile (rad)
 */
#include "element.h"

#include <stddef.h>
#include <string.h>

#include "bushing.h"
#include "bushing_batch.h"
#include "element_motor.h"
#include "element_spring.h"
#include "jacobian.h"
#include "quat.h"

/* ---- shared kinematics -------------------------------------------------------------------- */

static td_vec3 kin_point(const td_kin *k, td_vec3 local) { return v3_add(k->x, quat_rotate(k->q, local)); }
static td_vec3 kin_point_velocity(const td_kin *k, td_vec3 p) { return v3_add(k->v, v3_cross(k->w, v3_sub(p, k->x))); }

/* a unit vector across u (any one; deterministic) */
static td_vec3 any_perpendicular(td_vec3 u)
{
    td_vec3 t = fabs(u.x) < 0.6 ? v3(1, 0, 0) : v3(0, 1, 0);
    return v3_normalize(v3_reject(t, u));
}

/* Axes given as zero: a's defaults to its z axis, b's to a's axis as b sees it at assembly. */
static void element_default_axes(td_element *e, const td_kin *a, const td_kin *b)
{
    if (v3_len2(e->axis_a) == 0.0) e->axis_a = v3(0, 0, 1);
    e->axis_a = v3_normalize(e->axis_a);
    if (v3_len2(e->axis_b) == 0.0) e->axis_b = quat_rotate_inv(b->q, quat_rotate(a->q, e->axis_a));
    e->axis_b = v3_normalize(e->axis_b);
}

/* F on b and a couple on b, acting at point: the wrenches about each body's centre of mass */
static void element_apply(const td_kin *a, const td_kin *b, td_vec3 point, td_vec3 f, td_vec3 couple,
                          td_wrench *on_a, td_wrench *on_b)
{
    on_b->force = f;
    on_b->torque = v3_add(v3_cross(v3_sub(point, b->x), f), couple);
    on_a->force = v3_neg(f);
    on_a->torque = v3_sub(v3_cross(v3_sub(point, a->x), v3_neg(f)), couple);
}

/* ---- bushing, revolute, prismatic ---------------------------------------------------------- */

static void pin_init(td_element *e, const td_kin *a, const td_kin *b)
{
    element_default_axes(e, a, b);
    td_vec3 ref_a = any_perpendicular(e->axis_a);
    td_vec3 ref_world = quat_rotate(a->q, ref_a);
    td_vec3 u_b = quat_rotate(b->q, e->axis_b);
    td_vec3 ref_b = quat_rotate_inv(b->q, v3_normalize(v3_reject(ref_world, u_b)));
    e->state[0] = ref_a.x, e->state[1] = ref_a.y, e->state[2] = ref_a.z;
    e->state[3] = ref_b.x, e->state[4] = ref_b.y, e->state[5] = ref_b.z;
    e->state[6] = 0.0, e->state[7] = 1.0, e->state[8] = 0.0;
}

/* The bushing kernel's frame from the element (its sides are the bodies' td_kin). */
static td_bushing_frame pin_frame(const td_element *e)
{
    return (td_bushing_frame){e->anchor_a, e->anchor_b, e->axis_a, e->axis_b,
                              v3(e->state[0], e->state[1], e->state[2]), v3(e->state[3], e->state[4], e->state[5]),
                              e->state[6], e->state[7], e->state[8], e->a >= 0, e->b >= 0};
}

static td_bushing_input pin_input(const td_element *e, const td_kin *a, const td_kin *b)
{
    td_bushing_frame f = pin_frame(e);
    return bushing_input(a, b, &f);
}

/* What one call of the element leaves: its pin angle for the next call, its wrenches, its report
   (tension, pin torque, theta, offset: kernels/bushing.h, bushing_element_impl). */
static void pin_store(td_element *e, const td_bushing_result *r, td_wrench *on_a, td_wrench *on_b)
{
    e->state[6] = r->theta, e->state[7] = r->cos_theta, e->state[8] = r->sin_theta;
    on_a->force = r->force_a, on_a->torque = r->torque_a;
    on_b->force = r->force_b, on_b->torque = r->torque_b;
    e->report[0] = r->tension;
    e->report[1] = r->pin_torque;
    e->report[2] = r->theta;
    e->report[3] = r->offset;
}

static void pin_force(td_element *e, const td_bushing_params *p, const td_kin *a, const td_kin *b, td_wrench *on_a,
                      td_wrench *on_b)
{
    td_bushing_frame f = pin_frame(e);
    td_bushing_result r;
    bushing_element(p, a, b, &f, &r);
    pin_store(e, &r, on_a, on_b);
}

/* The wrenches of a force F (its derivative dF) acting on b at point m (dm) and -F on a at m, plus
   a couple C (dC) on b and -C on a: written into jac's rows. */
static void element_store_wrench(const td_kin *a, const td_kin *b, td_vec3 m, const td_dvec *dm, td_vec3 F,
                                 const td_dvec *dF, td_vec3 C, const td_dvec *dC, td_element_jacobian *jac)
{
    td_dvec xa = dvec_centre(0), xb = dvec_centre(1);
    td_dvec ra = dvec_madd(dm, &xa, -1.0), rb = dvec_madd(dm, &xb, -1.0);
    td_dvec tb = dvec_cross(v3_sub(m, b->x), &rb, F, dF);
    td_dvec ta = dvec_cross(v3_sub(m, a->x), &ra, F, dF);
    if (dC) tb = dvec_madd(&tb, dC, 1.0), ta = dvec_madd(&ta, dC, 1.0);
    (void)C;
    dvec_store(dF, 0, -1.0, jac->K, jac->D);
    dvec_store(&ta, 1, -1.0, jac->K, jac->D);
    dvec_store(dF, 2, 1.0, jac->K, jac->D);
    dvec_store(&tb, 3, 1.0, jac->K, jac->D);
}

/* pin_force's derivatives: the kernel's (bushing_jacobian) chained through the anchors, axes and
   references of the two bodies; F and the couple act at the anchors' midpoint. */
static void pin_jacobian(const td_element *e, const td_bushing_params *p, const td_kin *a, const td_kin *b,
                         td_element_jacobian *jac)
{
    td_bushing_input in = pin_input(e, a, b);
    td_vec3 arm_a = v3_sub(in.p_a, a->x), arm_b = v3_sub(in.p_b, b->x);
    td_bushing_output out;
    bushing_force(p, &in, &out);
    td_bushing_jacobian bj;
    bushing_jacobian(p, &in, &bj);

    td_dvec dpa = dvec_point(0, arm_a), dpb = dvec_point(1, arm_b);
    td_dvec dd = dvec_madd(&dpb, &dpa, -1.0);
    td_dvec dva = dvec_point_velocity(0, arm_a, a->w), dvb = dvec_point_velocity(1, arm_b, b->w);
    td_dvec dv = dvec_madd(&dvb, &dva, -1.0);
    td_dvec dua = dvec_body_vector(0, in.u_a), dub = dvec_body_vector(1, in.u_b);
    td_dvec dra = dvec_body_vector(0, in.ref_a), drb = dvec_body_vector(1, in.ref_b);
    td_dvec dwa = dvec_angular_velocity(0), dwb = dvec_angular_velocity(1);
    td_dvec dw = dvec_madd(&dwb, &dwa, -1.0);

    td_dvec dF = dvec_mul(bj.dF_dd, &dd);
    dF = dvec_add_mul(&dF, bj.dF_dv, &dv);
    dF = dvec_add_mul(&dF, bj.dF_dua, &dua);
    dF = dvec_add_mul(&dF, bj.dF_dub, &dub);
    td_dvec dC = dvec_mul(bj.dC_dua, &dua);
    dC = dvec_add_mul(&dC, bj.dC_dub, &dub);
    dC = dvec_add_mul(&dC, bj.dC_dra, &dra);
    dC = dvec_add_mul(&dC, bj.dC_drb, &drb);
    dC = dvec_add_mul(&dC, bj.dC_dw, &dw);
    td_dvec dm = dvec_madd(&dpa, &dpb, 1.0);
    dm = dvec_scale(&dm, 0.5);
    memset(jac, 0, sizeof *jac);
    element_store_wrench(a, b, out.point, &dm, out.force, &dF, out.torque, &dC, jac);
}

static void bushing_elem_jacobian(const td_element *e, const td_kin *a, const td_kin *b, double t, double dt,
                                  td_element_jacobian *jac)
{
    (void)t;
    (void)dt;
    pin_jacobian(e, e->params, a, b, jac);
}
static void revolute_jacobian(const td_element *e, const td_kin *a, const td_kin *b, double t, double dt,
                              td_element_jacobian *jac)
{
    (void)t;
    (void)dt;
    td_bushing_params p = bushing_from_revolute(e->params);
    pin_jacobian(e, &p, a, b, jac);
}
static void prismatic_jacobian(const td_element *e, const td_kin *a, const td_kin *b, double t, double dt,
                               td_element_jacobian *jac)
{
    (void)t;
    (void)dt;
    td_bushing_params p = bushing_from_prismatic(e->params);
    pin_jacobian(e, &p, a, b, jac);
}

/* Bushings TD_BUSHING_LANES at a time (kernels/bushing_batch.h): each lane is bushing_element with
   the angles by their series; an element whose angle needed the atan2 is taken one by one. */
static void bushing_elem_force_lanes(td_element *const es[], const td_kin ka[], const td_kin kb[], int count,
                                     td_wrench *const on_a[], td_wrench *const on_b[])
{
    td_bushing_lanes L;
    for (int base = 0; base < count; base += TD_BUSHING_LANES) {
        int m = count - base < TD_BUSHING_LANES ? count - base : TD_BUSHING_LANES;
        for (int l = 0; l < TD_BUSHING_LANES; ++l) {
            int k = base + (l < m ? l : 0);  /* unused lanes repeat the first */
            const td_element *e = es[k];
            const td_kin *a = &ka[k], *b = &kb[k];
            const td_vec3 *v3s[] = {&a->x, &a->v, &a->w, &b->x, &b->v, &b->w, &e->anchor_a, &e->anchor_b,
                                    &e->axis_a, &e->axis_b};
            double(*dst[])[TD_BUSHING_LANES] = {L.xa, L.va, L.wa, L.xb, L.vb, L.wb, L.anchor_a, L.anchor_b, L.axis_a, L.axis_b};
            for (int j = 0; j < 10; ++j) dst[j][0][l] = v3s[j]->x, dst[j][1][l] = v3s[j]->y, dst[j][2][l] = v3s[j]->z;
            L.qa[0][l] = a->q.w, L.qa[1][l] = a->q.x, L.qa[2][l] = a->q.y, L.qa[3][l] = a->q.z;
            L.qb[0][l] = b->q.w, L.qb[1][l] = b->q.x, L.qb[2][l] = b->q.y, L.qb[3][l] = b->q.z;
            for (int j = 0; j < 3; ++j) L.ref_a[j][l] = e->state[j], L.ref_b[j][l] = e->state[3 + j];
            L.theta_prev[l] = e->state[6], L.cos_prev[l] = e->state[7], L.sin_prev[l] = e->state[8];
            L.a_is_body[l] = e->a >= 0 ? 1.0 : 0.0, L.b_is_body[l] = e->b >= 0 ? 1.0 : 0.0;
            const td_bushing_params *p = e->params;
            const double pv[9] = {p->k_radial, p->k_axial, p->c_radial, p->c_axial, p->k_rot,
                                  p->c_rot,    p->free_angle, p->k_bend, p->c_bend};
            for (int j = 0; j < 9; ++j) L.param[j][l] = pv[j];
        }
        bushing_lanes(&L);
        for (int l = 0; l < m; ++l) {
            int k = base + l;
            if (L.series[l] != 1.0) {
                pin_force(es[k], es[k]->params, &ka[k], &kb[k], on_a[k], on_b[k]);
                continue;
            }
            td_bushing_result r = {
                v3(L.force_a[0][l], L.force_a[1][l], L.force_a[2][l]), v3(L.torque_a[0][l], L.torque_a[1][l], L.torque_a[2][l]),
                v3(L.force_b[0][l], L.force_b[1][l], L.force_b[2][l]), v3(L.torque_b[0][l], L.torque_b[1][l], L.torque_b[2][l]),
                L.theta[l], L.cos_theta[l], L.sin_theta[l], L.tension[l], L.pin_torque[l], L.offset[l]};
            pin_store(es[k], &r, on_a[k], on_b[k]);
        }
    }
}

static void bushing_elem_force(td_element *e, const td_kin *a, const td_kin *b, double t, double dt,
                               td_wrench *on_a, td_wrench *on_b)
{
    (void)t;
    (void)dt;
    pin_force(e, e->params, a, b, on_a, on_b);
}

static double bushing_elem_critical(const td_element *e, double m_eff, double i_eff)
{
    return bushing_critical_time(e->params, m_eff, i_eff);
}

static void revolute_force(td_element *e, const td_kin *a, const td_kin *b, double t, double dt, td_wrench *on_a,
                           td_wrench *on_b)
{
    (void)t;
    (void)dt;
    td_bushing_params p = bushing_from_revolute(e->params);
    pin_force(e, &p, a, b, on_a, on_b);
}
static double revolute_critical(const td_element *e, double m_eff, double i_eff)
{
    td_bushing_params p = bushing_from_revolute(e->params);
    return bushing_critical_time(&p, m_eff, i_eff);
}
static void prismatic_force(td_element *e, const td_kin *a, const td_kin *b, double t, double dt, td_wrench *on_a,
                            td_wrench *on_b)
{
    (void)t;
    (void)dt;
    td_bushing_params p = bushing_from_prismatic(e->params);
    pin_force(e, &p, a, b, on_a, on_b);
}
static double prismatic_critical(const td_element *e, double m_eff, double i_eff)
{
    td_bushing_params p = bushing_from_prismatic(e->params);
    return bushing_critical_time(&p, m_eff, i_eff);
}

static const td_param_desc bushing_desc[] = {
    {"radial_stiffness", TD_Q_STIFFNESS, offsetof(td_bushing_params, k_radial), TD_NONNEG, TD_REQUIRED, 0.0,
     "translational stiffness across the pin axis (N/m)"},
    {"axial_stiffness", TD_Q_STIFFNESS, offsetof(td_bushing_params, k_axial), TD_NONNEG, TD_REQUIRED, 0.0,
     "translational stiffness along the pin axis (N/m)"},
    {"radial_damping", TD_Q_DAMPING, offsetof(td_bushing_params, c_radial), TD_NONNEG, TD_OPTIONAL, 0.0,
     "translational damping across the pin axis (N*s/m)"},
    {"axial_damping", TD_Q_DAMPING, offsetof(td_bushing_params, c_axial), TD_NONNEG, TD_OPTIONAL, 0.0,
     "translational damping along the pin axis (N*s/m)"},
    {"rotation_stiffness", TD_Q_ROT_STIFFNESS, offsetof(td_bushing_params, k_rot), TD_NONNEG, TD_REQUIRED, 0.0,
     "rotational stiffness about the pin axis outside the free angle (N*m/rad)"},
    {"rotation_damping", TD_Q_ROT_DAMPING, offsetof(td_bushing_params, c_rot), TD_NONNEG, TD_OPTIONAL, 0.0,
     "rotational damping about the pin axis outside the free angle (N*m*s/rad)"},
    {"free_angle", TD_Q_ANGLE, offsetof(td_bushing_params, free_angle), TD_NONNEG, TD_OPTIONAL, 0.0,
     "no pin torque within +- this angle of the assembled one (rad)"},
    {"bending_stiffness", TD_Q_ROT_STIFFNESS, offsetof(td_bushing_params, k_bend), TD_NONNEG, TD_OPTIONAL, 1e5,
     "bending/torsion stiffness across the pin axis (N*m/rad), default 1e5: stiff next to the pin's"},
    {"bending_damping", TD_Q_ROT_DAMPING, offsetof(td_bushing_params, c_bend), TD_NONNEG, TD_OPTIONAL, 10.0,
     "bending/torsion damping (N*m*s/rad), default 10"},
};

static const td_param_desc revolute_desc[] = {
    {"stiffness", TD_Q_STIFFNESS, offsetof(td_joint_params, k), TD_POSITIVE, TD_OPTIONAL, 1e6,
     "translational stiffness holding the pin (N/m), default 1e6"},
    {"damping", TD_Q_DAMPING, offsetof(td_joint_params, c), TD_NONNEG, TD_OPTIONAL, 1e2,
     "translational damping (N*s/m), default 100"},
    {"pin_damping", TD_Q_ROT_DAMPING, offsetof(td_joint_params, c_rot), TD_NONNEG, TD_OPTIONAL, 0.0,
     "viscous friction about the pin (N*m*s/rad), default 0: free"},
    {"bending_stiffness", TD_Q_ROT_STIFFNESS, offsetof(td_joint_params, k_bend), TD_NONNEG, TD_OPTIONAL, 1e4,
     "stiffness holding the axes parallel (N*m/rad), default 1e4"},
    {"bending_damping", TD_Q_ROT_DAMPING, offsetof(td_joint_params, c_bend), TD_NONNEG, TD_OPTIONAL, 1.0,
     "bending damping (N*m*s/rad), default 1"},
};

static const td_param_desc prismatic_desc[] = {
    {"stiffness", TD_Q_STIFFNESS, offsetof(td_joint_params, k), TD_POSITIVE, TD_OPTIONAL, 1e6,
     "translational stiffness across the slide axis (N/m), default 1e6"},
    {"damping", TD_Q_DAMPING, offsetof(td_joint_params, c), TD_NONNEG, TD_OPTIONAL, 1e2,
     "translational damping across the slide axis (N*s/m), default 100"},
    {"twist_stiffness", TD_Q_ROT_STIFFNESS, offsetof(td_joint_params, k_rot), TD_NONNEG, TD_OPTIONAL, 1e4,
     "stiffness against turning about the slide axis (N*m/rad), default 1e4"},
    {"twist_damping", TD_Q_ROT_DAMPING, offsetof(td_joint_params, c_rot), TD_NONNEG, TD_OPTIONAL, 1.0,
     "damping about the slide axis (N*m*s/rad), default 1"},
    {"bending_stiffness", TD_Q_ROT_STIFFNESS, offsetof(td_joint_params, k_bend), TD_NONNEG, TD_OPTIONAL, 1e4,
     "stiffness holding the axes parallel (N*m/rad), default 1e4"},
    {"bending_damping", TD_Q_ROT_DAMPING, offsetof(td_joint_params, c_bend), TD_NONNEG, TD_OPTIONAL, 1.0,
     "bending damping (N*m*s/rad), default 1"},
};

/* ---- spring (tensioner) -------------------------------------------------------------------- */

static void spring_elem_init(td_element *e, const td_kin *a, const td_kin *b)
{
    element_default_axes(e, a, b);
    td_vec3 u = quat_rotate(a->q, e->axis_a);
    e->state[0] = v3_dot(v3_sub(kin_point(b, e->anchor_b), kin_point(a, e->anchor_a)), u);
}

static void spring_elem_force(td_element *e, const td_kin *a, const td_kin *b, double t, double dt, td_wrench *on_a,
                              td_wrench *on_b)
{
    (void)t;
    (void)dt;
    td_vec3 u = quat_rotate(a->q, e->axis_a);
    td_vec3 p_a = kin_point(a, e->anchor_a), p_b = kin_point(b, e->anchor_b);
    double s = v3_dot(v3_sub(p_b, p_a), u);
    double s_rate = v3_dot(v3_sub(kin_point_velocity(b, p_b), kin_point_velocity(a, p_a)), u);
    double f = spring_force(e->params, s, s_rate, e->state[0]);
    element_apply(a, b, v3_scale(v3_add(p_a, p_b), 0.5), v3_scale(u, f), v3_zero(), on_a, on_b);
    e->report[0] = f;
    e->report[1] = s - e->state[0];
}

/* F = u f(s, s_rate) at the anchors' midpoint, s = d.u, s_rate = v.u, u fixed in a */
static void spring_elem_jacobian(const td_element *e, const td_kin *a, const td_kin *b, double t, double dt,
                                 td_element_jacobian *jac)
{
    (void)t;
    (void)dt;
    const td_spring_params *p = e->params;
    td_vec3 u = quat_rotate(a->q, e->axis_a);
    td_vec3 arm_a = quat_rotate(a->q, e->anchor_a), arm_b = quat_rotate(b->q, e->anchor_b);
    td_vec3 p_a = v3_add(a->x, arm_a), p_b = v3_add(b->x, arm_b);
    td_vec3 d = v3_sub(p_b, p_a), v = v3_sub(kin_point_velocity(b, p_b), kin_point_velocity(a, p_a));
    double f = spring_force(p, v3_dot(d, u), v3_dot(v, u), e->state[0]);
    td_dvec dpa = dvec_point(0, arm_a), dpb = dvec_point(1, arm_b);
    td_dvec dd = dvec_madd(&dpb, &dpa, -1.0);
    td_dvec dva = dvec_point_velocity(0, arm_a, a->w), dvb = dvec_point_velocity(1, arm_b, b->w);
    td_dvec dv = dvec_madd(&dvb, &dva, -1.0);
    td_dvec du = dvec_body_vector(0, u);
    /* dF = u df + f du, df = -k (u^T dd + d^T du) - c (u^T dv + v^T du) */
    td_mat3 uu = m3_outer(u, u);
    td_dvec dF = dvec_mul(m3_scale(uu, -p->k), &dd);
    dF = dvec_add_mul(&dF, m3_scale(m3_outer(u, d), -p->k), &du);
    dF = dvec_add_mul(&dF, m3_scale(uu, -p->c), &dv);
    dF = dvec_add_mul(&dF, m3_scale(m3_outer(u, v), -p->c), &du);
    dF = dvec_madd(&dF, &du, f);
    td_dvec dm = dvec_madd(&dpa, &dpb, 1.0);
    dm = dvec_scale(&dm, 0.5);
    memset(jac, 0, sizeof *jac);
    element_store_wrench(a, b, v3_scale(v3_add(p_a, p_b), 0.5), &dm, v3_scale(u, f), &dF, v3_zero(), NULL, jac);
}

static double spring_elem_critical(const td_element *e, double m_eff, double i_eff)
{
    (void)i_eff;
    const td_spring_params *p = e->params;
    return element_critical_time(m_eff, p->k, p->c);
}

static const td_param_desc spring_desc[] = {
    {"stiffness", TD_Q_STIFFNESS, offsetof(td_spring_params, k), TD_NONNEG, TD_REQUIRED, 0.0, "stiffness (N/m)"},
    {"damping", TD_Q_DAMPING, offsetof(td_spring_params, c), TD_NONNEG, TD_OPTIONAL, 0.0, "damping (N*s/m)"},
    {"preload", TD_Q_FORCE, offsetof(td_spring_params, preload), TD_ANY, TD_OPTIONAL, 0.0,
     "force at the assembled length, > 0 pushes b along +axis (N): the tensioner's F_t"},
};

/* ---- motor --------------------------------------------------------------------------------- */

static void motor_elem_init(td_element *e, const td_kin *a, const td_kin *b)
{
    element_default_axes(e, a, b);
    e->state[0] = 0.0;
}

static void motor_elem_force(td_element *e, const td_kin *a, const td_kin *b, double t, double dt, td_wrench *on_a,
                             td_wrench *on_b)
{
    const td_motor_params *p = e->params;
    td_vec3 u = quat_rotate(a->q, e->axis_a);
    double w = v3_dot(v3_sub(b->w, a->w), u);
    double m = motor_torque(p, t, dt, w, &e->state[0]);
    on_a->force = v3_zero();
    on_b->force = v3_zero();
    on_b->torque = v3_scale(u, m);
    on_a->torque = v3_scale(u, -m);
    e->report[0] = m;
    e->report[1] = w;
    e->report[2] = motor_target_speed(p, t);
}

/* torque u M on b, -u M on a; M = k_p (lag + e_w dt) + k_d e_w, e_w = w_ref - (w_b - w_a).u, u fixed
   in a (the lag advanced over this step: dM/dw = -(k_p dt + k_d)); a saturated motor's M is
   constant. M itself is the report that force wrote at this state. */
static void motor_elem_jacobian(const td_element *e, const td_kin *a, const td_kin *b, double t, double dt,
                                td_element_jacobian *jac)
{
    const td_motor_params *p = e->params;
    td_vec3 u = quat_rotate(a->q, e->axis_a);
    (void)t;
    td_vec3 w_rel = v3_sub(b->w, a->w);
    double m = e->report[0];  /* the torque force computed at this state */
    bool saturated = p->max_torque > 0.0 && fabs(m) >= p->max_torque;
    double dm_dw = saturated ? 0.0 : -(p->k_p * dt + p->k_d);
    td_dvec du = dvec_body_vector(0, u);
    td_dvec dwa = dvec_angular_velocity(0), dwb = dvec_angular_velocity(1);
    td_dvec dw = dvec_madd(&dwb, &dwa, -1.0);
    /* d(u M) = M du + u dM, dM = dm_dw (u^T dw + w_rel^T du) */
    td_dvec dT = dvec_mul(m3_scale(m3_outer(u, u), dm_dw), &dw);
    dT = dvec_add_mul(&dT, m3_scale(m3_outer(u, w_rel), dm_dw), &du);
    dT = dvec_madd(&dT, &du, m);
    memset(jac, 0, sizeof *jac);
    dvec_store(&dT, 1, -1.0, jac->K, jac->D);
    dvec_store(&dT, 3, 1.0, jac->K, jac->D);
}

static double motor_elem_critical(const td_element *e, double m_eff, double i_eff)
{
    (void)m_eff;
    const td_motor_params *p = e->params;
    return element_critical_time(i_eff, p->k_p, p->k_d);
}

static const td_param_desc motor_desc[] = {
    {"stiffness", TD_Q_ROT_STIFFNESS, offsetof(td_motor_params, k_p), TD_NONNEG, TD_OPTIONAL, 1e4,
     "P gain on the angle lag (N*m/rad), default 1e4"},
    {"damping", TD_Q_ROT_DAMPING, offsetof(td_motor_params, k_d), TD_NONNEG, TD_OPTIONAL, 1e2,
     "D gain on the speed error (N*m*s/rad), default 100"},
    {"t0", TD_Q_TIME, offsetof(td_motor_params, t0), TD_NONNEG, TD_OPTIONAL, 0.0, "start of the speed ramp (s)"},
    {"w0", TD_Q_ANGULAR_SPEED, offsetof(td_motor_params, w0), TD_ANY, TD_OPTIONAL, 0.0, "speed until t0 (rad/s)"},
    {"t1", TD_Q_TIME, offsetof(td_motor_params, t1), TD_NONNEG, TD_OPTIONAL, 0.0, "end of the speed ramp (s)"},
    {"w1", TD_Q_ANGULAR_SPEED, offsetof(td_motor_params, w1), TD_ANY, TD_REQUIRED, 0.0, "speed from t1 on (rad/s)"},
    {"max_torque", TD_Q_TORQUE, offsetof(td_motor_params, max_torque), TD_NONNEG, TD_OPTIONAL, 0.0,
     "torque limit (N*m), 0 = none"},
};

/* ---- the table ----------------------------------------------------------------------------- */

#define PIN_REPORT {"axial_force", "pin_torque", "pin_angle", "offset"}, {"N", "N*m", "rad", "m"}

const td_element_info td_elements[] = {
    {"bushing", sizeof(td_bushing_params), TD_TABLE(bushing_desc), pin_init, bushing_elem_force,
     bushing_elem_jacobian, bushing_elem_critical, PIN_REPORT,
     "RecurDyn track bushing: radial/axial springs, pin rotation with a free angle, stiff bending",
     bushing_elem_force_lanes},
    {"revolute", sizeof(td_joint_params), TD_TABLE(revolute_desc), pin_init, revolute_force, revolute_jacobian,
     revolute_critical,
     PIN_REPORT, "revolute joint as a stiff bushing with the pin rotation free", NULL},
    {"prismatic", sizeof(td_joint_params), TD_TABLE(prismatic_desc), pin_init, prismatic_force, prismatic_jacobian,
     prismatic_critical,
     PIN_REPORT, "prismatic joint as a stiff bushing with the translation along the axis free", NULL},
    {"spring", sizeof(td_spring_params), TD_TABLE(spring_desc), spring_elem_init, spring_elem_force,
     spring_elem_jacobian, spring_elem_critical, {"force", "extension"}, {"N", "m"},
     "preloaded linear spring-damper along axis_a (the tensioner: F = F_t - k ds - c ds/dt)", NULL},
    {"motor", sizeof(td_motor_params), TD_TABLE(motor_desc), motor_elem_init, motor_elem_force,
     motor_elem_jacobian, motor_elem_critical,
     {"torque", "speed", "target_speed"}, {"N*m", "rad/s", "rad/s"},
     "PD motor driving b's angular velocity relative to a about axis_a along a STEP profile; torque M_D", NULL},
};
const int td_element_count = (int)(sizeof td_elements / sizeof td_elements[0]);

int element_find(const char *name)
{
    for (int i = 0; i < td_element_count; ++i)
        if (strcmp(td_elements[i].name, name) == 0) return i;
    return -1;
}

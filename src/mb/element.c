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

/* Unit vector along the line from a to b (centres of mass; a ground side counts at its anchor). */
static td_vec3 element_line(const td_element *e, const td_kin *a, const td_kin *b, td_vec3 p_a, td_vec3 p_b)
{
    td_vec3 ca = e->a >= 0 ? a->x : p_a, cb = e->b >= 0 ? b->x : p_b;
    td_vec3 l = v3_sub(cb, ca);
    double len = v3_len(l);
    return len > 0.0 ? v3_scale(l, 1.0 / len) : v3_zero();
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

/* The bushing kernel's input from the two bodies' states and the element's references. */
static td_bushing_input pin_input(const td_element *e, const td_kin *a, const td_kin *b)
{
    td_bushing_input in;
    /* three body-fixed vectors per side: one rotation matrix each (fewer operations than three
       quaternion rotations) */
    td_mat3 Ra = quat_to_mat3(a->q), Rb = quat_to_mat3(b->q);
    in.p_a = v3_add(a->x, m3_mul_v(Ra, e->anchor_a));
    in.p_b = v3_add(b->x, m3_mul_v(Rb, e->anchor_b));
    in.v_a = kin_point_velocity(a, in.p_a);
    in.v_b = kin_point_velocity(b, in.p_b);
    in.w_a = a->w;
    in.w_b = b->w;
    in.u_a = m3_mul_v(Ra, e->axis_a);
    in.u_b = m3_mul_v(Rb, e->axis_b);
    in.ref_a = m3_mul_v(Ra, v3(e->state[0], e->state[1], e->state[2]));
    in.ref_b = m3_mul_v(Rb, v3(e->state[3], e->state[4], e->state[5]));
    in.theta_prev = e->state[6];
    in.cos_prev = e->state[7], in.sin_prev = e->state[8];
    return in;
}

static void pin_force(td_element *e, const td_bushing_params *p, const td_kin *a, const td_kin *b, td_wrench *on_a,
                      td_wrench *on_b)
{
    td_bushing_input in = pin_input(e, a, b);
    td_bushing_output out;
    bushing_force(p, &in, &out);
    e->state[6] = out.theta, e->state[7] = out.cos_theta, e->state[8] = out.sin_theta;
    element_apply(a, b, out.point, out.force, out.torque, on_a, on_b);
    /* Tension, positive when the pull on b points back towards a: the force along the markers'
       offset (the direction the pin spring pulls in), signed by the line between the two bodies.
       Projected on that line instead, a track bushing on a wheel, where two shoes meet at an angle,
       read ~5 % low (987 N carried, 944 N reported on the weeder's idler). */
    td_vec3 offset = v3_sub(in.p_b, in.p_a);
    double off_len = v3_len(offset);
    td_vec3 along;
    if (off_len > 1e-12) {
        /* only the line's direction counts here, so it needs no normalising */
        td_vec3 ca = e->a >= 0 ? a->x : in.p_a, cb = e->b >= 0 ? b->x : in.p_b;
        along = v3_scale(offset, (v3_dot(offset, v3_sub(cb, ca)) >= 0.0 ? 1.0 : -1.0) / off_len);
    } else {
        along = element_line(e, a, b, in.p_a, in.p_b);
    }
    e->report[0] = -v3_dot(out.force, along);
    e->report[1] = out.pin_torque;
    e->report[2] = out.theta;
    e->report[3] = off_len;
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
     "RecurDyn track bushing: radial/axial springs, pin rotation with a free angle, stiff bending"},
    {"revolute", sizeof(td_joint_params), TD_TABLE(revolute_desc), pin_init, revolute_force, revolute_jacobian,
     revolute_critical,
     PIN_REPORT, "revolute joint as a stiff bushing with the pin rotation free"},
    {"prismatic", sizeof(td_joint_params), TD_TABLE(prismatic_desc), pin_init, prismatic_force, prismatic_jacobian,
     prismatic_critical,
     PIN_REPORT, "prismatic joint as a stiff bushing with the translation along the axis free"},
    {"spring", sizeof(td_spring_params), TD_TABLE(spring_desc), spring_elem_init, spring_elem_force,
     spring_elem_jacobian, spring_elem_critical, {"force", "extension"}, {"N", "m"},
     "preloaded linear spring-damper along axis_a (the tensioner: F = F_t - k ds - c ds/dt)"},
    {"motor", sizeof(td_motor_params), TD_TABLE(motor_desc), motor_elem_init, motor_elem_force,
     motor_elem_jacobian, motor_elem_critical,
     {"torque", "speed", "target_speed"}, {"N*m", "rad/s", "rad/s"},
     "PD motor driving b's angular velocity relative to a about axis_a along a STEP profile; torque M_D"},
};
const int td_element_count = (int)(sizeof td_elements / sizeof td_elements[0]);

int element_find(const char *name)
{
    for (int i = 0; i < td_element_count; ++i)
        if (strcmp(td_elements[i].name, name) == 0) return i;
    return -1;
}

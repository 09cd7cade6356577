/* kernels/quat.h: unit quaternions for orientation, q = (w, x, y, z), rotating body frame to world.
   Pure inline functions. */
#ifndef TD_QUAT_H
#define TD_QUAT_H

#include "mat3.h"

typedef struct td_quat {
    double w, x, y, z;
} td_quat;

/* A rigid transform: world = p + R(q) * local. */
typedef struct td_pose {
    td_vec3 p;
    td_quat q;
} td_pose;

static inline td_quat quat(double w, double x, double y, double z) { td_quat r = {w, x, y, z}; return r; }
static inline td_quat quat_identity(void) { return quat(1.0, 0.0, 0.0, 0.0); }
static inline td_quat quat_conj(td_quat a) { return quat(a.w, -a.x, -a.y, -a.z); }
static inline td_quat quat_mul(td_quat a, td_quat b)
{
    return quat(a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
                a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
                a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
                a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w);
}
static inline double quat_norm(td_quat a) { return sqrt(a.w * a.w + a.x * a.x + a.y * a.y + a.z * a.z); }
static inline td_quat quat_normalize(td_quat a)
{
    double n = quat_norm(a);
    if (n <= 0.0) return quat_identity();
    double s = 1.0 / n;
    return quat(a.w * s, a.x * s, a.y * s, a.z * s);
}
/* Rotation of angle (rad) about a unit axis. */
static inline td_quat quat_from_axis_angle(td_vec3 axis, double angle)
{
    td_vec3 u = v3_normalize(axis);
    double s = sin(0.5 * angle);
    return quat(cos(0.5 * angle), u.x * s, u.y * s, u.z * s);
}
/* R(q) v, using v' = v + 2 w (u x v) + 2 u x (u x v) */
static inline td_vec3 quat_rotate(td_quat q, td_vec3 v)
{
    td_vec3 u = v3(q.x, q.y, q.z);
    td_vec3 t = v3_scale(v3_cross(u, v), 2.0);
    return v3_add(v3_madd(v, t, q.w), v3_cross(u, t));
}
/* R(q)^T v */
static inline td_vec3 quat_rotate_inv(td_quat q, td_vec3 v) { return quat_rotate(quat_conj(q), v); }
static inline td_mat3 quat_to_mat3(td_quat q)
{
    double xx = q.x * q.x, yy = q.y * q.y, zz = q.z * q.z;
    double xy = q.x * q.y, xz = q.x * q.z, yz = q.y * q.z;
    double wx = q.w * q.x, wy = q.w * q.y, wz = q.w * q.z;
    td_mat3 r = {{{1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy)},
                  {2 * (xy + wz), 1 - 2 * (xx + zz), 2 * (yz - wx)},
                  {2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy)}}};
    return r;
}
/* Advance q by a world-frame angular velocity w over dt with the exact exponential map
   (unit length is kept to rounding; callers still renormalise now and then). */
static inline td_quat quat_integrate(td_quat q, td_vec3 w, double dt)
{
    double wl = v3_len(w);
    double half = 0.5 * wl * dt;
    if (half < 1e-12) {
        td_quat dq = quat(1.0, 0.5 * w.x * dt, 0.5 * w.y * dt, 0.5 * w.z * dt);
        return quat_normalize(quat_mul(dq, q));
    }
    double s = sin(half) / wl;
    td_quat dq = quat(cos(half), w.x * s, w.y * s, w.z * s);
    return quat_normalize(quat_mul(dq, q));
}
/* exp(phi) q for a rotation vector phi (rad): quat_integrate(q, phi, 1) without its sine and cosine
   where the half angle x is below 1e-2 (an implicit substep's turn), by their series to x^6
   (the next terms are below 3e-21) from |phi|^2 alone. */
static inline td_quat quat_exp_mul(td_vec3 phi, td_quat q)
{
    double x2 = 0.25 * (phi.x * phi.x + phi.y * phi.y + phi.z * phi.z);
    if (!(x2 < 1e-4)) return quat_integrate(q, phi, 1.0);
    double c = 1.0 + x2 * (-0.5 + x2 * (1.0 / 24.0 + x2 * (-1.0 / 720.0)));
    double s = 0.5 * (1.0 + x2 * (-1.0 / 6.0 + x2 * (1.0 / 120.0 + x2 * (-1.0 / 5040.0))));  /* sin(x) / |phi| */
    td_quat dq = quat(c, phi.x * s, phi.y * s, phi.z * s);
    return quat_normalize(quat_mul(dq, q));
}
/* Rotation angle of q about the unit axis n (twist part), in (-pi, pi]. */
static inline double quat_twist_angle(td_quat q, td_vec3 n)
{
    double d = q.x * n.x + q.y * n.y + q.z * n.z;
    double a = 2.0 * atan2(d, q.w);  /* in (-2 pi, 2 pi]: q and -q are the same rotation */
    if (a > 3.14159265358979323846) a -= 2.0 * 3.14159265358979323846;
    if (a <= -3.14159265358979323846) a += 2.0 * 3.14159265358979323846;
    return a;
}

static inline td_pose pose(td_vec3 p, td_quat q) { td_pose r = {p, q}; return r; }
static inline td_pose pose_identity(void) { return pose(v3_zero(), quat_identity()); }
static inline td_vec3 pose_apply(td_pose t, td_vec3 v) { return v3_add(t.p, quat_rotate(t.q, v)); }
static inline td_vec3 pose_apply_inv(td_pose t, td_vec3 v) { return quat_rotate_inv(t.q, v3_sub(v, t.p)); }
/* a * b: first b, then a (a shape's local pose b on a body at pose a gives the shape's world pose). */
static inline td_pose pose_mul(td_pose a, td_pose b) { return pose(pose_apply(a, b.p), quat_mul(a.q, b.q)); }

#endif

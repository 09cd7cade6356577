/* kernels/mat3.h: 3x3 matrices, row-major (m[row][col]). Pure inline functions. */
#ifndef TD_MAT3_H
#define TD_MAT3_H

#include "vec3.h"

typedef struct td_mat3 {
    double m[3][3];
} td_mat3;

static inline td_mat3 m3_zero(void) { td_mat3 r = {{{0, 0, 0}, {0, 0, 0}, {0, 0, 0}}}; return r; }
static inline td_mat3 m3_identity(void) { td_mat3 r = {{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}; return r; }
static inline td_mat3 m3_diag(td_vec3 d) { td_mat3 r = {{{d.x, 0, 0}, {0, d.y, 0}, {0, 0, d.z}}}; return r; }
static inline td_vec3 m3_row(td_mat3 a, int i) { return v3(a.m[i][0], a.m[i][1], a.m[i][2]); }
static inline td_vec3 m3_col(td_mat3 a, int j) { return v3(a.m[0][j], a.m[1][j], a.m[2][j]); }
static inline td_vec3 m3_mul_v(td_mat3 a, td_vec3 v)
{
    return v3(a.m[0][0] * v.x + a.m[0][1] * v.y + a.m[0][2] * v.z,
              a.m[1][0] * v.x + a.m[1][1] * v.y + a.m[1][2] * v.z,
              a.m[2][0] * v.x + a.m[2][1] * v.y + a.m[2][2] * v.z);
}
/* a^T v without forming the transpose */
static inline td_vec3 m3_tmul_v(td_mat3 a, td_vec3 v)
{
    return v3(a.m[0][0] * v.x + a.m[1][0] * v.y + a.m[2][0] * v.z,
              a.m[0][1] * v.x + a.m[1][1] * v.y + a.m[2][1] * v.z,
              a.m[0][2] * v.x + a.m[1][2] * v.y + a.m[2][2] * v.z);
}
static inline td_mat3 m3_mul(td_mat3 a, td_mat3 b)
{
    td_mat3 r;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            r.m[i][j] = a.m[i][0] * b.m[0][j] + a.m[i][1] * b.m[1][j] + a.m[i][2] * b.m[2][j];
    return r;
}
static inline td_mat3 m3_transpose(td_mat3 a)
{
    td_mat3 r;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) r.m[i][j] = a.m[j][i];
    return r;
}
static inline td_mat3 m3_add(td_mat3 a, td_mat3 b)
{
    td_mat3 r;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) r.m[i][j] = a.m[i][j] + b.m[i][j];
    return r;
}
static inline td_mat3 m3_scale(td_mat3 a, double s)
{
    td_mat3 r;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) r.m[i][j] = a.m[i][j] * s;
    return r;
}
static inline double m3_det(td_mat3 a)
{
    return a.m[0][0] * (a.m[1][1] * a.m[2][2] - a.m[1][2] * a.m[2][1]) -
           a.m[0][1] * (a.m[1][0] * a.m[2][2] - a.m[1][2] * a.m[2][0]) +
           a.m[0][2] * (a.m[1][0] * a.m[2][1] - a.m[1][1] * a.m[2][0]);
}
/* Inverse; a singular matrix gives the zero matrix (a fixed body's inverse inertia, say). */
static inline td_mat3 m3_inverse(td_mat3 a)
{
    double d = m3_det(a);
    if (d == 0.0) return m3_zero();
    double s = 1.0 / d;
    td_mat3 r;
    r.m[0][0] = (a.m[1][1] * a.m[2][2] - a.m[1][2] * a.m[2][1]) * s;
    r.m[0][1] = (a.m[0][2] * a.m[2][1] - a.m[0][1] * a.m[2][2]) * s;
    r.m[0][2] = (a.m[0][1] * a.m[1][2] - a.m[0][2] * a.m[1][1]) * s;
    r.m[1][0] = (a.m[1][2] * a.m[2][0] - a.m[1][0] * a.m[2][2]) * s;
    r.m[1][1] = (a.m[0][0] * a.m[2][2] - a.m[0][2] * a.m[2][0]) * s;
    r.m[1][2] = (a.m[0][2] * a.m[1][0] - a.m[0][0] * a.m[1][2]) * s;
    r.m[2][0] = (a.m[1][0] * a.m[2][1] - a.m[1][1] * a.m[2][0]) * s;
    r.m[2][1] = (a.m[0][1] * a.m[2][0] - a.m[0][0] * a.m[2][1]) * s;
    r.m[2][2] = (a.m[0][0] * a.m[1][1] - a.m[0][1] * a.m[1][0]) * s;
    return r;
}
/* Skew matrix [a]x with [a]x v = a x v */
static inline td_mat3 m3_skew(td_vec3 a)
{
    td_mat3 r = {{{0, -a.z, a.y}, {a.z, 0, -a.x}, {-a.y, a.x, 0}}};
    return r;
}

/* a b^T */
static inline td_mat3 m3_outer(td_vec3 a, td_vec3 b)
{
    td_mat3 r = {{{a.x * b.x, a.x * b.y, a.x * b.z}, {a.y * b.x, a.y * b.y, a.y * b.z}, {a.z * b.x, a.z * b.y, a.z * b.z}}};
    return r;
}
static inline td_mat3 m3_sub(td_mat3 a, td_mat3 b) { return m3_add(a, m3_scale(b, -1.0)); }
/* I - n n^T: the projection onto the plane across the unit vector n */
static inline td_mat3 m3_plane(td_vec3 n) { return m3_sub(m3_identity(), m3_outer(n, n)); }
/* a^T M for a row vector a, returned as a vector */
static inline td_vec3 v3_mul_m3(td_vec3 a, td_mat3 m) { return m3_tmul_v(m, a); }

#endif

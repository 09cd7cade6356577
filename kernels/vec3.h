/* kernels/vec3.h: 3-vectors in double precision. Pure inline functions, no state. */
#ifndef TD_VEC3_H
#define TD_VEC3_H

#include <math.h>

typedef struct td_vec3 {
    double x, y, z;
} td_vec3;

static inline td_vec3 v3(double x, double y, double z) { td_vec3 r = {x, y, z}; return r; }
static inline td_vec3 v3_zero(void) { td_vec3 r = {0.0, 0.0, 0.0}; return r; }
static inline td_vec3 v3_add(td_vec3 a, td_vec3 b) { return v3(a.x + b.x, a.y + b.y, a.z + b.z); }
static inline td_vec3 v3_sub(td_vec3 a, td_vec3 b) { return v3(a.x - b.x, a.y - b.y, a.z - b.z); }
static inline td_vec3 v3_neg(td_vec3 a) { return v3(-a.x, -a.y, -a.z); }
static inline td_vec3 v3_scale(td_vec3 a, double s) { return v3(a.x * s, a.y * s, a.z * s); }
/* a + s*b, the axpy of every integrator */
static inline td_vec3 v3_madd(td_vec3 a, td_vec3 b, double s) { return v3(a.x + s * b.x, a.y + s * b.y, a.z + s * b.z); }
static inline td_vec3 v3_mul(td_vec3 a, td_vec3 b) { return v3(a.x * b.x, a.y * b.y, a.z * b.z); }
static inline double v3_dot(td_vec3 a, td_vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static inline td_vec3 v3_cross(td_vec3 a, td_vec3 b)
{
    return v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
static inline double v3_len2(td_vec3 a) { return v3_dot(a, a); }
static inline double v3_len(td_vec3 a) { return sqrt(v3_dot(a, a)); }
/* Unit vector along a; the zero vector stays zero (callers decide what a degenerate direction means). */
static inline td_vec3 v3_normalize(td_vec3 a)
{
    double l = v3_len(a);
    return l > 0.0 ? v3_scale(a, 1.0 / l) : v3_zero();
}
/* fmin and fmax without the library call (GCC calls them unless NaNs and signed zeros are given up):
   the same value as libm's for every pair (tests/test_math.c), b where it is strictly smaller
   (larger), else a, and the other argument where one is a NaN. What C leaves open (which zero of
   a +0/-0 tie, which of two NaNs) is fixed here as a, where GCC's call picked by operand order. */
static inline double td_fmin(double a, double b) { return a != a ? b : (b < a ? b : a); }
static inline double td_fmax(double a, double b) { return a != a ? b : (b > a ? b : a); }
static inline td_vec3 v3_min(td_vec3 a, td_vec3 b) { return v3(td_fmin(a.x, b.x), td_fmin(a.y, b.y), td_fmin(a.z, b.z)); }
static inline td_vec3 v3_max(td_vec3 a, td_vec3 b) { return v3(td_fmax(a.x, b.x), td_fmax(a.y, b.y), td_fmax(a.z, b.z)); }
static inline td_vec3 v3_abs(td_vec3 a) { return v3(fabs(a.x), fabs(a.y), fabs(a.z)); }
static inline double v3_comp(td_vec3 a, int i) { return i == 0 ? a.x : (i == 1 ? a.y : a.z); }
static inline int v3_is_finite(td_vec3 a) { return isfinite(a.x) && isfinite(a.y) && isfinite(a.z); }
/* Component of a perpendicular to the unit vector n. */
static inline td_vec3 v3_reject(td_vec3 a, td_vec3 n) { return v3_madd(a, n, -v3_dot(a, n)); }

#endif

/* kernels/jacobian.h: the chain rule from two bodies' coordinates to a 3-vector, for the
 * Jacobians that force elements and contacts give the implicit integrator (SPEC 2.1).
 *
 * A pair of bodies a, b has 12 position coordinates (dx_a, dtheta_a, dx_b, dtheta_b: translation
 * and a small world-axes rotation exp([dtheta]x) of each) and 12 velocity coordinates (v_a, w_a,
 * v_b, w_b). A td_dvec holds the derivative of one world 3-vector with respect to them as eight
 * 3x3 blocks: K[0..3] over the positions, D[0..3] over the velocities. What an element computes
 * from points, axes and velocities of the two bodies is chained through the few maps below:
 *
 *   material point p = x + r (r the arm from the centre):   dp = dx - [r]x dtheta
 *   its velocity  v_p = v + w x r:                           dv_p = dv - [r]x dw - [w]x[r]x dtheta
 *   a body-fixed vector u:                                   du = -[u]x dtheta
 *   the torque r x F of a force F at arm r, r turning with its body:
 *                                                            d(r x F) = [r]x dF - [F]x dr
 *
 * Pure inline functions over td_mat3; no allocation.
 */
#ifndef TD_JACOBIAN_H
#define TD_JACOBIAN_H

#include "mat3.h"

typedef struct td_dvec {
    td_mat3 B[8];  /* B[0..3]: d/d(x_a), d/d(theta_a), d/d(x_b), d/d(theta_b); B[4..7]: d/d(v_a), d/d(w_a),
                      d/d(v_b), d/d(w_b) */
    unsigned nz;   /* bit i set: B[i] holds a value; a clear bit is a zero block (never read) */
} td_dvec;

/* Most blocks of a point's or an axis' derivative are zero (a point of a depends on nothing of
   b): the mask skips them, which is most of the arithmetic of an element's Jacobian. */
static inline td_dvec dvec_zero(void)
{
    td_dvec r;
    r.nz = 0u;
    return r;
}

/* M d */
static inline td_dvec dvec_mul(td_mat3 M, const td_dvec *d)
{
    td_dvec r;
    r.nz = d->nz;
    for (int i = 0; i < 8; ++i)
        if (d->nz & (1u << i)) r.B[i] = m3_mul(M, d->B[i]);
    return r;
}

/* s d */
static inline td_dvec dvec_scale(const td_dvec *d, double s)
{
    td_dvec r;
    r.nz = d->nz;
    for (int i = 0; i < 8; ++i)
        if (d->nz & (1u << i)) r.B[i] = m3_scale(d->B[i], s);
    return r;
}

/* a + s b */
static inline td_dvec dvec_madd(const td_dvec *a, const td_dvec *b, double s)
{
    td_dvec r;
    r.nz = a->nz | b->nz;
    for (int i = 0; i < 8; ++i) {
        unsigned bit = 1u << i;
        if ((a->nz & bit) && (b->nz & bit)) r.B[i] = m3_add(a->B[i], m3_scale(b->B[i], s));
        else if (a->nz & bit) r.B[i] = a->B[i];
        else if (b->nz & bit) r.B[i] = m3_scale(b->B[i], s);
    }
    return r;
}

/* a + M b */
static inline td_dvec dvec_add_mul(const td_dvec *a, td_mat3 M, const td_dvec *b)
{
    td_dvec r;
    r.nz = a->nz | b->nz;
    for (int i = 0; i < 8; ++i) {
        unsigned bit = 1u << i;
        if ((a->nz & bit) && (b->nz & bit)) r.B[i] = m3_add(a->B[i], m3_mul(M, b->B[i]));
        else if (a->nz & bit) r.B[i] = a->B[i];
        else if (b->nz & bit) r.B[i] = m3_mul(M, b->B[i]);
    }
    return r;
}

/* The material point at arm r of body side (0 = a, 1 = b): dp. */
static inline td_dvec dvec_point(int side, td_vec3 r)
{
    td_dvec d;
    d.nz = 3u << (2 * side);
    d.B[2 * side] = m3_identity();
    d.B[2 * side + 1] = m3_scale(m3_skew(r), -1.0);
    return d;
}

/* The velocity of that point, body angular velocity w: dv_p. */
static inline td_dvec dvec_point_velocity(int side, td_vec3 r, td_vec3 w)
{
    td_dvec d;
    d.nz = (1u << (2 * side + 1)) | (3u << (4 + 2 * side));
    d.B[2 * side + 1] = m3_scale(m3_mul(m3_skew(w), m3_skew(r)), -1.0);
    d.B[4 + 2 * side] = m3_identity();
    d.B[4 + 2 * side + 1] = m3_scale(m3_skew(r), -1.0);
    return d;
}

/* A unit vector u fixed in body side: du. */
static inline td_dvec dvec_body_vector(int side, td_vec3 u)
{
    td_dvec d;
    d.nz = 1u << (2 * side + 1);
    d.B[2 * side + 1] = m3_scale(m3_skew(u), -1.0);
    return d;
}

/* The body's angular velocity: dw. */
static inline td_dvec dvec_angular_velocity(int side)
{
    td_dvec d;
    d.nz = 1u << (4 + 2 * side + 1);
    d.B[4 + 2 * side + 1] = m3_identity();
    return d;
}

/* The body's centre: dx. */
static inline td_dvec dvec_centre(int side)
{
    td_dvec d;
    d.nz = 1u << (2 * side);
    d.B[2 * side] = m3_identity();
    return d;
}

/* d(r x F) = [r]x dF - [F]x dr */
static inline td_dvec dvec_cross(td_vec3 r, const td_dvec *dr, td_vec3 F, const td_dvec *dF)
{
    td_dvec a = dvec_mul(m3_skew(r), dF);
    return dvec_add_mul(&a, m3_scale(m3_skew(F), -1.0), dr);
}

/* The derivatives of the wrenches on a pair of bodies. Rows: the force on a, the torque on a, the
   force on b, the torque on b (3 each, world axes; torques about each body's centre). K: with
   respect to the positions, columns dx_a, dtheta_a, dx_b, dtheta_b; D: with respect to the
   velocities, columns v_a, w_a, v_b, w_b. A ground side's columns are filled too, and ignored. */
typedef struct td_pair_jacobian {
    double K[12][12];  /* N/m, N/rad, N*m/m, N*m/rad by block */
    double D[12][12];  /* N*s/m, N*s/rad, N*m*s/m, N*m*s/rad by block */
} td_pair_jacobian;

/* Writes d into rows 3*row .. 3*row+2 of a 12x12 pair (K over positions, D over velocities),
   scaled by s and added. */
static inline void dvec_store(const td_dvec *d, int row, double s, double K[12][12], double D[12][12])
{
    for (int c = 0; c < 8; ++c) {
        if (!(d->nz & (1u << c))) continue;
        double(*M)[12] = c < 4 ? K : D;
        int col = 3 * (c & 3);
        for (int i = 0; i < 3; ++i)
            for (int k = 0; k < 3; ++k) M[3 * row + i][col + k] += s * d->B[c].m[i][k];
    }
}

#endif

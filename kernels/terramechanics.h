/* kernels/terramechanics.h: the continuum soil's per-node laws and the vertical ray queries of the
 * shapes that press it (SPEC 2.6; src/terrain/soil.c runs them, docs/soil.md explains them).
 *
 * One node of the height field carries one number, its plastic sinkage z_p (m below the original
 * surface; the surface there is at z0 - z_p). Under a shape that reaches sinkage z (m below z0):
 *
 *   p = min( K_e (z - z_p),  p_B(z - min(z_p, 0)) ) + R dz/dt,   p >= 0, and 0 for z <= z_p
 *
 * p_B = (k_c/b + k_phi) z^n is Bekker's loading curve (kernels/bekker.h). While p_B is the smaller,
 * the soil yields: the committed step moves z_p to z - p_B/K_e, so unloading and reloading run on
 * the line of slope K_e through z_p (Wong's repetitive loading, SCM's elastic K), and a second
 * pass at the same load rides that line: it sinks only elastically (ruts remember). The line's
 * top is the largest (z, p) reached, so z_p alone holds level, plastic sinkage and p_max.
 * min(z_p, 0) < 0 is soil piled up by bulldozing: its top loads as virgin soil.
 *
 * For n < 1, dp_B/dz is infinite at z = 0, which Newton cannot use: below reg_depth the curve is
 * replaced by its chord from 0 (p_B(z_r) z / z_r), which changes nothing above z_r.
 *
 * Shear (Janosi-Hanamoto): tau = (c + p tan phi)(1 - e^(-j/K)) along the shear path j of the
 * shape since it entered the soil (kernels/janosi.h), as a 2-D elastic-plastic law
 * (janosi_return): direction-aware, unloading along a steep line.
 *
 * Pure: <math.h>, <stddef.h>, <stdint.h> and kernels/ headers only.
 */
#ifndef TD_TERRAMECHANICS_H
#define TD_TERRAMECHANICS_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "mat3.h"
#include "vec3.h"

/* The continuum soil's parameters (presets in src/terrain/soil_presets.c, docs/soil.md). The
   fields after K_e are the analytic miner model's (src/analytic/tension.c) and the grouser's. */
typedef struct td_soil_params {
    double is_rigid;   /* 0/1       1: a solid road (no soil: the rigid floor carries it) */
    double k_c;        /* N/m^(n+1) Bekker cohesive modulus of deformation */
    double k_phi;      /* N/m^(n+2) Bekker frictional modulus of deformation */
    double n;          /* 1         Bekker sinkage exponent */
    double c;          /* Pa        cohesion (Mohr-Coulomb) */
    double phi;        /* rad       internal friction angle */
    double K;          /* m         Janosi-Hanamoto shear deformation modulus */
    double K_e;        /* Pa/m      elastic unloading / reloading stiffness per unit area */
    double damping;    /* Pa*s/m    vertical damping per unit area while in contact (SCM's R) */
    double reg_depth;  /* m         sinkage below which p_B is its chord (Newton near z = 0) */
    double delta;      /* rad       soil-metal friction angle (grouser face, analytic model) */
    double c_a;        /* Pa        soil-metal adhesion (analytic model's eqs 5-7) */
    double gamma;      /* N/m^3     unit weight (grouser wedge, analytic model) */
    double q;          /* Pa        surface surcharge (analytic model's eq 1) */
} td_soil_params;

/* z^n for one fixed n, several times cheaper than pow() (which was a sixth of the soil's cost: one
   per contact node and evaluation). z = 2^e m with m in [1, 2); m = m_j (1 + t) with m_j the
   middle of the j-th of 256 equal intervals, so |t| <= 1/512; then
       z^n = (2^e)^n  m_j^n  (1 + t)^n,
   the first two from tables made with pow() and the last from its binomial series to t^5. The
   series' remainder is below |C(n, 6)| 2^-54 (< 6e-17 for 0 < n <= 6) and the three products,
   t and the tables' rounding add a few units in the last place: measured, at most 4.4e-16 (two
   units) from pow() over 10^6 z from 1e-8 to 10 m at each n of 0.13 ... 6 (tests/test_soil.c,
   which holds it to 1e-15). Outside 2^-64 <= z < 2^64 and for n > 6 it is pow(). */
enum { TD_SOIL_POW_MANT = 256, TD_SOIL_POW_EMIN = -64, TD_SOIL_POW_EMAX = 63 };
typedef struct td_soil_pow {
    double n;
    int is_tabled;                                            /* 0: n > 6, pow() always */
    double c[6];                                              /* C(n, k), k = 1..5 in c[1..5] */
    double mid[TD_SOIL_POW_MANT];                            /* m_j */
    double mant[TD_SOIL_POW_MANT], inv[TD_SOIL_POW_MANT];    /* m_j^n and 1/m_j */
    double expo[TD_SOIL_POW_EMAX - TD_SOIL_POW_EMIN + 1];     /* (2^e)^n */
} td_soil_pow;

static inline void soil_pow_init(td_soil_pow *pw, double n)
{
    pw->n = n;
    pw->is_tabled = n > 0.0 && n <= 6.0;
    pw->c[0] = 1.0;
    for (int k = 1; k < 6; ++k) pw->c[k] = pw->c[k - 1] * (n - (k - 1)) / k;
    for (int j = 0; j < TD_SOIL_POW_MANT; ++j) {
        double m = 1.0 + (j + 0.5) / TD_SOIL_POW_MANT;
        pw->mid[j] = m;
        pw->mant[j] = pow(m, n);
        pw->inv[j] = 1.0 / m;
    }
    for (int e = TD_SOIL_POW_EMIN; e <= TD_SOIL_POW_EMAX; ++e) pw->expo[e - TD_SOIL_POW_EMIN] = pow(ldexp(1.0, e), n);
}

static inline double soil_pow(const td_soil_pow *pw, double z)
{
    union {
        double d;
        uint64_t u;
    } v = {z};
    int e = (int)((v.u >> 52) & 0x7ff) - 1023;
    if (!pw->is_tabled || !(z > 0.0) || e < TD_SOIL_POW_EMIN || e > TD_SOIL_POW_EMAX) return pow(z, pw->n);
    int j = (int)((v.u >> (52 - 8)) & (TD_SOIL_POW_MANT - 1));  /* the mantissa's top 8 bits: 256 intervals */
    v.u = (v.u & 0x000fffffffffffffull) | 0x3ff0000000000000ull;  /* m in [1, 2) */
    double t = (v.d - pw->mid[j]) * pw->inv[j];
    const double *c = pw->c;
    double series = 1.0 + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
    return pw->expo[e - TD_SOIL_POW_EMIN] * pw->mant[j] * series;
}

/* Bekker's modulus k = k_c / b + k_phi (N/m^(n+2)) of a patch of size b (m). */
static inline double soil_bekker_modulus(const td_soil_params *s, double b) { return s->k_c / b + s->k_phi; }

/* Bekker's loading curve with the chord below reg_depth: pressure (Pa) at sinkage z (m) for the
   modulus k (soil_bekker_modulus), and its slope *dpdz (Pa/m) when dpdz is not NULL (a division
   that only the Jacobian needs); pw: z^n by soil_pow (NULL: pow()). */
static inline double soil_bekker_pressure(const td_soil_params *s, const td_soil_pow *pw, double k, double z, double *dpdz)
{
    if (!(z > 0.0)) {
        if (dpdz) *dpdz = 0.0;
        return 0.0;
    }
    double zr = s->reg_depth;
    if (z < zr) {
        double pr = k * (pw ? soil_pow(pw, zr) : pow(zr, s->n));
        if (dpdz) *dpdz = pr / zr;
        return pr * z / zr;
    }
    double p = k * (pw ? soil_pow(pw, z) : pow(z, s->n));
    if (dpdz) *dpdz = s->n * p / z;
    return p;
}

/* The pressure state of one node under a shape (see the file comment). */
typedef struct td_soil_node_state {
    double p;          /* Pa    pressure with damping, >= 0 */
    double dp_dz;      /* Pa/m  its derivative with respect to the sinkage (0 unless asked for) */
    double dp_dzdot;   /* Pa*s/m with respect to the sinkage rate (0 unless asked for) */
    double p_bekker;   /* Pa    the loading curve at z (for the plastic update) */
    int is_plastic;    /* 1: the loading curve is the smaller, the committed step yields the node */
    int is_contact;    /* 1: z > z_p (the shape is below the soil surface there) */
} td_soil_node_state;

/* Pressure at a node of plastic sinkage zp (m) reached to sinkage z (m) at rate zdot (m/s, > 0
   sinking), Bekker modulus k (soil_bekker_modulus of the patch size); pw as soil_bekker_pressure's;
   the derivatives only with want_slope. */
static inline td_soil_node_state soil_node_pressure(const td_soil_params *s, const td_soil_pow *pw, double k, double z,
                                                    double zp, double zdot, int want_slope)
{
    td_soil_node_state r = {0.0, 0.0, 0.0, 0.0, 0, 0};
    if (!(z > zp)) return r;
    r.is_contact = 1;
    double dpb = 0.0;
    double pile = zp < 0.0 ? zp : 0.0;
    double pb = soil_bekker_pressure(s, pw, k, z - pile, want_slope ? &dpb : NULL);
    double pe = s->K_e * (z - zp);
    /* which branch is a coin toss along a shoe's nodes: selected, not branched on */
    r.is_plastic = pb < pe;
    double p = pb < pe ? pb : pe, dp = pb < pe ? dpb : s->K_e;
    r.p_bekker = pb;
    double pd = p + s->damping * zdot;
    if (!(pd > 0.0)) return r;  /* lifting off faster than the soil springs back */
    r.p = pd;
    if (want_slope) r.dp_dz = dp, r.dp_dzdot = s->damping;
    return r;
}

/* The plastic sinkage a yielded node keeps (m): the foot of the unloading line through (z, p_B). */
static inline double soil_plastic_sinkage(const td_soil_params *s, double z, double p_bekker)
{
    return z - p_bekker / s->K_e;
}

/* Shear unloads on a line K_u = TD_JANOSI_UNLOAD K long (Wong: on reversal the shear stress
   drops along a nearly vertical line); 0.1 is ours (docs/soil.md). */
#define TD_JANOSI_UNLOAD 0.1

/* Janosi-Hanamoto shear of one shape as an elastic-plastic 2-D law. State: the mobilised vector g
   (|g| <= 1; the stress is (c + p tan phi) g, against it) and the shear path j (m) since the shape
   entered the soil. A slip increment d (m, ground plane): j' = j + |d|, the elastic predictor
   g_t = g + d / K_u, and when |g_t| > f(j') = 1 - e^(-j'/K) it returns to g' = f(j') g_t/|g_t|.
   Under slip in one direction g' = f(j') d/|d|, Janosi's curve; reversed, g unloads along the
   steep line and builds up the other way (direction-aware), instead of retracing the curve (a
   shoe stopped after a long slip would else be pushed back by its whole j). G = dg'/dd (1/m,
   row-major 2x2). Returns 1 when the shear is at the curve (plastic), 0 on the line. */
static inline int janosi_return(const double g0[2], double j0, const double d[2], double K, double g[2], double *j,
                                double G[4])
{
    double Ku = TD_JANOSI_UNLOAD * K;
    double dl = sqrt(d[0] * d[0] + d[1] * d[1]);
    *j = j0 + dl;
    double f = -expm1(-*j / K), fp = exp(-*j / K) / K;
    double gt0 = g0[0] + d[0] / Ku, gt1 = g0[1] + d[1] / Ku;
    double r = sqrt(gt0 * gt0 + gt1 * gt1);
    if (r <= f) {
        g[0] = gt0, g[1] = gt1;
        G[0] = 1.0 / Ku, G[1] = 0.0, G[2] = 0.0, G[3] = 1.0 / Ku;
        return 0;
    }
    double ux = gt0 / r, uy = gt1 / r;
    double ex = dl > 0.0 ? d[0] / dl : 0.0, ey = dl > 0.0 ? d[1] / dl : 0.0;
    double fr = f / (r * Ku);
    g[0] = f * ux, g[1] = f * uy;
    G[0] = fp * ux * ex + fr * (1.0 - ux * ux);
    G[1] = fp * ux * ey - fr * ux * uy;
    G[2] = fp * uy * ex - fr * ux * uy;
    G[3] = fp * uy * ey + fr * (1.0 - uy * uy);
    return 1;
}

/* ---- vertical rays: the lowest point of a posed shape on the line (x, y, t) ------------------- */

/* A hit: the height z (m) where the line enters the shape from below, and the shape's outward unit
   normal n there (world; n.z < 0). */
typedef struct td_soil_hit {
    double z;
    td_vec3 n;
} td_soil_hit;

/* t-range [lo, hi] of the slab |a + t d| <= h (a, d along one local axis), intersected into
   [*t0, *t1]; *axis takes k when the entry moved. Returns 0 when empty. */
static inline int soil_slab(double a, double d, double h, int k, double *t0, double *t1, int *axis, double *sign)
{
    if (fabs(d) < 1e-12) return fabs(a) <= h;
    double lo = (-h - a) / d, hi = (h - a) / d;
    double s = -1.0;  /* d > 0: the ray enters through the -h face, outward normal -e_k */
    if (lo > hi) {
        double t = lo;
        lo = hi, hi = t, s = 1.0;
    }
    if (lo > *t0) *t0 = lo, *axis = k, *sign = s;
    if (hi < *t1) *t1 = hi;
    return *t0 <= *t1;
}

/* Box of half extents half, centre c, rotation R (local to world). */
static inline int soil_ray_box(td_vec3 c, td_mat3 R, td_vec3 half, double x, double y, td_soil_hit *hit)
{
    td_vec3 a = m3_tmul_v(R, v3(x - c.x, y - c.y, -c.z));  /* local coordinates of (x, y, 0) */
    td_vec3 d = m3_row(R, 2);                               /* R^T e_z: the line's local direction */
    double t0 = -INFINITY, t1 = INFINITY, sign = -1.0;
    int axis = -1;
    if (!soil_slab(a.x, d.x, half.x, 0, &t0, &t1, &axis, &sign) || !soil_slab(a.y, d.y, half.y, 1, &t0, &t1, &axis, &sign) ||
        !soil_slab(a.z, d.z, half.z, 2, &t0, &t1, &axis, &sign) || axis < 0)
        return 0;
    hit->z = t0;
    hit->n = v3_scale(m3_col(R, axis), sign);
    return 1;
}

/* A box's vertical rays over a grid of nodes, in closed form. soil_ray_box divides by the line's
   local direction at every node (six divisions, a matrix product); here the division is done once
   per pose: on the line (x, y) the slab of local axis k is entered and left at heights
   u_k -/+ w_k, where u_k = c_z + s_kx (x - c_x) + s_ky (y - c_y) is the plane through the centre
   normal to axis k and w_k = h_k/|d_k| (d = R^T e_z), so a node costs a multiply-add and two
   comparisons per axis. An axis with |d_k| < 1e-12 (a box lying square: the bench's, a shoe's
   across axis) bounds the line in x, y only, |a_k| <= h_k, as in soil_ray_box. The same entry
   height, face and normal as soil_ray_box to rounding (ties go to the lower axis in both). */
typedef struct td_soil_box_rays {
    td_vec3 c;                            /* m  centre */
    int slab_count, flat_count;           /* slab_count + flat_count = 3 */
    double sx[3], sy[3], sw[3];           /* 1, 1, m  u = c_z + sx dx + sy dy; entry u - sw, exit u + sw */
    td_vec3 sn[3];                        /* the entry face's outward normal (world) */
    int s_ok[3];                          /* that normal points down (n_z < -1e-9): a pressing face */
    double fx[3], fy[3], f0[3], fh[3];    /* flat axes: |fx dx + fy dy + f0| <= fh */
} td_soil_box_rays;

static inline td_soil_box_rays soil_box_rays(td_vec3 c, td_mat3 R, td_vec3 half)
{
    td_soil_box_rays b;
    b.c = c;
    b.slab_count = b.flat_count = 0;
    const double hk[3] = {half.x, half.y, half.z};
    for (int k = 0; k < 3; ++k) {
        double d = R.m[2][k];
        if (fabs(d) < 1e-12) {
            int f = b.flat_count++;
            b.fx[f] = R.m[0][k], b.fy[f] = R.m[1][k], b.f0[f] = R.m[2][k] * -c.z, b.fh[f] = hk[k];
            continue;
        }
        int q = b.slab_count++;  /* slabs stay in axis order: ties go to the lower axis */
        b.sx[q] = -R.m[0][k] / d, b.sy[q] = -R.m[1][k] / d, b.sw[q] = hk[k] / fabs(d);
        /* d > 0: the line enters through the -h face (outward normal -e_k), as soil_slab */
        b.sn[q] = v3_scale(m3_col(R, k), d > 0.0 ? -1.0 : 1.0);
        b.s_ok[q] = b.sn[q].z < -1e-9;
    }
    return b;
}

/* soil_box_row for nf flat axes (3 - nf slabs), a constant at each call so that the loops unroll */
static inline __attribute__((always_inline)) void soil_box_row_nf(const td_soil_box_rays *b, const int nf, int32_t ix0,
                                                                   double h, int count, double y, double *wz,
                                                                   int32_t *wshape, td_vec3 *wn, int32_t id)
{
    const int ns = 3 - nf;
    const double dy = y - b->c.y;
    double ur[3], fr[3];
    for (int q = 0; q < ns; ++q) ur[q] = b->c.z + b->sy[q] * dy;
    for (int f = 0; f < nf; ++f) fr[f] = b->fy[f] * dy + b->f0[f];
    for (int i = 0; i < count; ++i) {
        const double dx = (ix0 + i) * h - b->c.x;
        int inside = 1;
        for (int f = 0; f < nf; ++f) inside &= fabs(b->fx[f] * dx + fr[f]) <= b->fh[f];
        const double u0 = ur[0] + b->sx[0] * dx;
        double t0 = u0 - b->sw[0], t1 = u0 + b->sw[0];
        int entry = 0;
        for (int q = 1; q < ns; ++q) {
            double u = ur[q] + b->sx[q] * dx, lo = u - b->sw[q], hi = u + b->sw[q];
            if (lo > t0) t0 = lo, entry = q;
            if (hi < t1) t1 = hi;
        }
        if (!inside || !(t0 <= t1) || !b->s_ok[entry] || !(t0 < wz[i])) continue;
        wz[i] = t0;
        wshape[i] = id;
        wn[i] = b->sn[entry];
    }
}

/* One row of nodes x = (ix0 + i) h (i < count) at y: where the box is lower than wz[i] (and presses
   there), wz[i], wshape[i] and wn[i] take its entry height, the id and the face's normal. */
static inline void soil_box_row(const td_soil_box_rays *b, int32_t ix0, double h, int count, double y, double *wz,
                                int32_t *wshape, td_vec3 *wn, int32_t id)
{
    switch (b->flat_count) {  /* d = R^T e_z is a unit vector: at least one slab */
    case 0: soil_box_row_nf(b, 0, ix0, h, count, y, wz, wshape, wn, id); break;
    case 1: soil_box_row_nf(b, 1, ix0, h, count, y, wz, wshape, wn, id); break;
    default: soil_box_row_nf(b, 2, ix0, h, count, y, wz, wshape, wn, id); break;
    }
}

/* Cylinder of radius r, half length hl along its local z, centre c, rotation R. */
static inline int soil_ray_cylinder(td_vec3 c, td_mat3 R, double r, double hl, double x, double y, td_soil_hit *hit)
{
    td_vec3 a = m3_tmul_v(R, v3(x - c.x, y - c.y, -c.z));
    td_vec3 d = m3_row(R, 2);
    double t0 = -INFINITY, t1 = INFINITY, sign = -1.0;
    int axis = -1;
    double A = d.x * d.x + d.y * d.y, B = 2.0 * (a.x * d.x + a.y * d.y), C = a.x * a.x + a.y * a.y - r * r;
    if (A < 1e-12) {
        if (C > 0.0) return 0;
    } else {
        double disc = B * B - 4.0 * A * C;
        if (disc < 0.0) return 0;
        double sq = sqrt(disc);
        t0 = (-B - sq) / (2.0 * A), t1 = (-B + sq) / (2.0 * A);
        axis = 3;  /* the curved side */
    }
    if (!soil_slab(a.z, d.z, hl, 2, &t0, &t1, &axis, &sign) || axis < 0) return 0;
    hit->z = t0;
    if (axis == 2) hit->n = v3_scale(m3_col(R, 2), sign);
    else hit->n = m3_mul_v(R, v3_scale(v3(a.x + t0 * d.x, a.y + t0 * d.y, 0.0), 1.0 / r));
    return 1;
}

/* Sphere of radius r, centre c. */
static inline int soil_ray_sphere(td_vec3 c, double r, double x, double y, td_soil_hit *hit)
{
    double dx = x - c.x, dy = y - c.y, s = r * r - dx * dx - dy * dy;
    if (s < 0.0) return 0;
    hit->z = c.z - sqrt(s);
    hit->n = v3(dx / r, dy / r, (hit->z - c.z) / r);
    return 1;
}

#endif

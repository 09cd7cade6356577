/* kernels/manifold_cylinder_box.c: cylinder a against box b, up to 4 points (SPEC 2.2; a road
 * wheel or roller on a track shoe plate, an exciter under a shoe).
 *
 * 1. Normal and depth. The penetration depth of two convex solids is the minimum over unit
 *    directions d of the overlap o(d) = h_cyl(d) + h_box(-d) (support functions), and d at the
 *    minimum is the normal from the cylinder into the box; o(d) < 0 for some d means apart. The
 *    minimum lies on a patch of the Minkowski difference, and each kind of patch has its normal:
 *      box face x any cylinder point     -> +-e_i
 *      cylinder cap x box vertex or edge -> +-a
 *      cylinder side x box vertex        -> radial from the axis towards the vertex
 *      cylinder side x box edge          -> +-(a x e_i)
 *      cylinder rim x box edge           -> some d perpendicular to e_i: a 1-D search
 *    so o is evaluated at the closed-form candidates and minimised along the three great circles
 *    perpendicular to the box axes (sampled, then golden-section refined).
 * 2. Points. The deepest features along the normal (box: vertex, edge or face; cylinder: rim
 *    point, side line or end disc, each within 0.02 rad of alignment) are intersected in the
 *    plane perpendicular to the normal: a side line clipped by a face (by an edge it lies along
 *    only past the reach of its curved side: line_face), an edge against a line,
 *    an edge clipped by a disc, a face against a disc. Each point has its own depth, measured
 *    along the normal between the two features (so a slightly tilted roller gets a deeper and
 *    a shallower end, and a shallow end above the plate is dropped). A point feature on either
 *    side gives one point at the global depth.
 *
 * Everything is computed in the box's frame (box centred at the origin, axes aligned) and the
 * points and normal rotated back at the end.
 */
#include "manifold.h"

/* alignment tolerance of features: sin(0.02 rad) */
#define CB_ALIGN 0.02

typedef struct cb_geom {
    double h[3];      /* m  box half extents */
    td_vec3 p;        /* m  cylinder centre, box frame */
    td_vec3 a;        /* 1  cylinder axis, box frame */
    td_vec3 cx, cy;   /* 1  cylinder local x and y axes, box frame (fixed rim directions) */
    double R, hc;     /* m  cylinder radius and half length */
} cb_geom;

static double comp(td_vec3 v, int i) { return i == 0 ? v.x : (i == 1 ? v.y : v.z); }
/* h[i] without an index the compiler cannot bound (-O3's array-bounds check on a face's axis) */
static double half_along(const double h[3], int i) { return i == 0 ? h[0] : (i == 1 ? h[1] : h[2]); }
static td_vec3 axis_vec(int i, double s) { return v3(i == 0 ? s : 0.0, i == 1 ? s : 0.0, i == 2 ? s : 0.0); }

/* Overlap along unit d (from cylinder to box): max over the cylinder of d.x - min over the box. */
static double cb_overlap(const cb_geom *g, td_vec3 d)
{
    double da = v3_dot(d, g->a);
    double side = 1.0 - da * da;
    return v3_dot(d, g->p) + fabs(da) * g->hc + g->R * sqrt(side > 0.0 ? side : 0.0) + fabs(d.x) * g->h[0] +
           fabs(d.y) * g->h[1] + fabs(d.z) * g->h[2];
}

/* The cylinder's end-cap centre for cap c (0: +half length). */
static td_vec3 cap_centre(const cb_geom *g, int c) { return v3_madd(g->p, g->a, c == 0 ? g->hc : -g->hc); }

static void cb_try(const cb_geom *g, td_vec3 d, double *best, td_vec3 *n)
{
    double l = v3_len(d);
    if (!(l > 1e-12)) return;
    d = v3_scale(d, 1.0 / l);
    double o = cb_overlap(g, d);
    if (o < *best) *best = o, *n = d;
}

/* A batch of candidate directions, tried in the order they were added: each is normalised and
   its overlap evaluated in one loop the vectoriser can run lane by lane (every lane does exactly
   cb_try's arithmetic), then the minimum is taken in order, so ties resolve as one cb_try after
   another would: the same normal and depth to the bit. */
enum { CB_BATCH = 40 };
typedef struct cb_batch {
    double x[CB_BATCH], y[CB_BATCH], z[CB_BATCH];
    int count;
} cb_batch;

static void cb_push(cb_batch *b, td_vec3 d)
{
    b->x[b->count] = d.x, b->y[b->count] = d.y, b->z[b->count] = d.z;
    b->count++;
}

/* The loop body is cb_overlap written out on scalars: called through the struct (its h[] and
   the td_vec3), gcc 12 does not vectorise the loop. */
static void cb_try_batch(const cb_geom *g, cb_batch *b, double *best, td_vec3 *n)
{
    double o[CB_BATCH];
    const double px = g->p.x, py = g->p.y, pz = g->p.z, ax = g->a.x, ay = g->a.y, az = g->a.z;
    const double hc = g->hc, R = g->R, h0 = g->h[0], h1 = g->h[1], h2 = g->h[2];
    for (int k = 0; k < b->count; ++k) {
        double dx = b->x[k], dy = b->y[k], dz = b->z[k];
        double l = sqrt(dx * dx + dy * dy + dz * dz);
        double inv = 1.0 / l;
        dx = dx * inv, dy = dy * inv, dz = dz * inv;
        double da = dx * ax + dy * ay + dz * az;
        double side = 1.0 - da * da;
        side = side > 0.0 ? side : 0.0;
        double ok = dx * px + dy * py + dz * pz + fabs(da) * hc + R * sqrt(side) + fabs(dx) * h0 + fabs(dy) * h1 +
                    fabs(dz) * h2;
        o[k] = l > 1e-12 ? ok : INFINITY;
        b->x[k] = dx, b->y[k] = dy, b->z[k] = dz;
    }
    for (int k = 0; k < b->count; ++k)
        if (o[k] < *best) *best = o[k], *n = v3(b->x[k], b->y[k], b->z[k]);
}

/* The overlap restricted to the plane spanned by box axes u and w (the great circle
   perpendicular to the third axis j), v = c u + s w with (c, s) not necessarily unit: the same
   support function as cb_overlap, homogeneous of degree 1 in (c, s) (support functions are), so
   that o(d) = cb_overlap_2d(c, s) / |(c, s)|: no normalisation, no trigonometry. */
typedef struct cb_plane {
    double pu, pw;  /* m  cylinder centre along u and w */
    double au, aw;  /* 1  cylinder axis along u and w */
    double hu, hw;  /* m  box half extents along u and w */
    double hc, R;   /* m  cylinder half length and radius */
} cb_plane;

static inline double cb_overlap_2d(const cb_plane *q, double c, double s)
{
    double va = c * q->au + s * q->aw, side = c * c + s * s - va * va;
    return c * q->pu + s * q->pw + fabs(va) * q->hc + q->R * sqrt(side > 0.0 ? side : 0.0) + fabs(c) * q->hu +
           fabs(s) * q->hw;
}

/* Minimum of o over each great circle perpendicular to a box axis j: 16 samples, then a golden
   section around the best one in the gnomonic coordinate t (d ~ u0 + t w0, t in [-tan 22.5,
   tan 22.5]). 30 steps shrink the bracket to ~5e-7 rad; at a smooth minimum (a rim against an
   edge) that costs nothing measurable in depth, and kinks of o on the circle are the face normals
   and a x e_i, which are candidates of their own. Evaluated in the circle's own 2-D coordinates
   (cb_plane): a third of the arithmetic of the 3-D form, the same numbers up to rounding. The
   three circles are independent until their minima are tried in order j = 0, 1, 2, so their
   golden sections run side by side, one lane per circle with selects instead of branches (a
   fourth lane repeats circle 0 and is dropped): each lane does exactly one circle's arithmetic,
   and the three chains of square roots and divisions overlap instead of waiting on each other. */
enum { CB_LANES = 4 };

/* The least of (alpha + beta t) / sqrt(1 + t^2) over [t0, t1]: its derivative has the sign of
   beta - alpha t, so the least is at an end or at t = beta / alpha. */
static double cb_line_min(double alpha, double beta, double t0, double t1)
{
    double m = td_fmin((alpha + beta * t0) / sqrt(1.0 + t0 * t0), (alpha + beta * t1) / sqrt(1.0 + t1 * t1));
    if (alpha != 0.0) {
        double ts = beta / alpha;
        if (ts > t0 && ts < t1) m = td_fmin(m, (alpha + beta * ts) / sqrt(1.0 + ts * ts));
    }
    return m;
}

/* A lower bound of the overlap over a circle's bracket, d ~ u0 + t w0 with t in [-tmax, tmax]
   (u0 = (c0, s0), w0 = (-s0, c0)). Along that line f(t) = o_2d(u0 + t w0) is a linear term, three
   kinks |.| (the cylinder's axis term and the box's two) and R sqrt(side(t)), a seminorm of an
   affine map and so convex: above its tangent at t = 0. So f is above a convex piecewise-linear
   PL, exact at t = 0 with the same one-sided slopes there, and the overlap f / sqrt(1 + t^2) is
   above PL / sqrt(1 + t^2), whose least on each linear piece cb_line_min gives. Where the overlap's
   least is at a kink (a face normal), the bound is that kink's value. */
static double cb_bracket_bound(const cb_plane *q, double c0, double s0)
{
    const double tmax = 0.41421356237309503;
    double lin_a = c0 * q->pu + s0 * q->pw, lin_b = -s0 * q->pu + c0 * q->pw;
    double va_a = c0 * q->au + s0 * q->aw, va_b = -s0 * q->au + c0 * q->aw;
    /* the kinks |alpha + beta t| with their weights; a fourth for the side near the axis */
    double ka[4] = {va_a, c0, s0, 0.0}, kb[4] = {va_b, -s0, c0, 0.0}, kw[4] = {q->hc, q->hu, q->hw, 0.0};
    double side0 = 1.0 - va_a * va_a;
    if (side0 > 1e-6) {
        double r0 = sqrt(side0);
        lin_a += q->R * r0, lin_b += q->R * (-va_a * va_b) / r0;
    } else {
        /* u0 (nearly) along the axis' trace a = (au, aw) in the plane, where the tangent is steep:
           with d = x a/|a| + y n (n across a), side = (1 - |a|^2) x^2 + y^2 >= y^2, so R sqrt(side)
           >= R |n.d|, a kink at the axis (exact for an axis in the plane) */
        double al = sqrt(q->au * q->au + q->aw * q->aw);
        if (!(al > 0.0)) return -INFINITY;
        double nu = -q->aw / al, nw = q->au / al;
        ka[3] = c0 * nu + s0 * nw, kb[3] = -s0 * nu + c0 * nw, kw[3] = q->R;
    }
    double cut[6];
    int nc = 0;
    cut[nc++] = -tmax;
    for (int k = 0; k < 4; ++k)
        if (kb[k] != 0.0) {
            double t = -ka[k] / kb[k];
            if (t > -tmax && t < tmax) cut[nc++] = t;
        }
    cut[nc++] = tmax;
    for (int a = 1; a < nc - 1; ++a)  /* sort the inner cuts (at most 4) */
        for (int b = a + 1; b < nc - 1; ++b)
            if (cut[b] < cut[a]) {
                double x = cut[a];
                cut[a] = cut[b], cut[b] = x;
            }
    double bound = INFINITY;
    for (int p = 0; p + 1 < nc; ++p) {
        double m = 0.5 * (cut[p] + cut[p + 1]), alpha = lin_a, beta = lin_b;
        for (int k = 0; k < 4; ++k) {
            double sg = ka[k] + kb[k] * m >= 0.0 ? kw[k] : -kw[k];
            alpha += sg * ka[k], beta += sg * kb[k];
        }
        bound = td_fmin(bound, cb_line_min(alpha, beta, cut[p], cut[p + 1]));
    }
    return bound;
}

static void cb_circles(const cb_geom *g, double *best, td_vec3 *n, bool prune)
{
    enum { SAMPLES = 16, REFINE = 30 };
    /* cos and sin of k * 22.5 degrees */
    static const double cs[SAMPLES][2] = {
        {1, 0}, {0.9238795325112867, 0.3826834323650898}, {0.7071067811865476, 0.7071067811865476},
        {0.3826834323650898, 0.9238795325112867}, {0, 1}, {-0.3826834323650898, 0.9238795325112867},
        {-0.7071067811865476, 0.7071067811865476}, {-0.9238795325112867, 0.3826834323650898}, {-1, 0},
        {-0.9238795325112867, -0.3826834323650898}, {-0.7071067811865476, -0.7071067811865476},
        {-0.3826834323650898, -0.9238795325112867}, {0, -1}, {0.3826834323650898, -0.9238795325112867},
        {0.7071067811865476, -0.7071067811865476}, {0.9238795325112867, -0.3826834323650898}};
    cb_plane q[CB_LANES];
    double c0[CB_LANES], s0[CB_LANES];
    /* Each circle's golden section searches the 45 degrees around its best sample, and its result is
       tried against the best overlap so far. Where a lower bound of every circle's overlap over its
       bracket is not below that best (less a rounding margin), no refinement can win, and the
       search is skipped: a roller on a plate's face (the face normal, a closed-form candidate, is
       on two of the circles, at their kink) or a circle far from the minimum, the common cases. A
       skipped search can only have lowered the depth by the margin, 1e-14 of the shapes' size. */
    const double margin = 1e-14 * (g->R + g->hc + g->h[0] + g->h[1] + g->h[2]);
    bool can_win = !prune;
    for (int j = 0; j < CB_LANES; ++j) {
        if (j == 3) {  /* the fourth lane repeats circle 0: its plane and best sample as they are */
            q[3] = q[0], c0[3] = c0[0], s0[3] = s0[0];
            break;
        }
        int iu = (j + 1) % 3, iw = (j + 2) % 3;
        q[j] = (cb_plane){comp(g->p, iu), comp(g->p, iw), comp(g->a, iu), comp(g->a, iw), g->h[iu], g->h[iw], g->hc, g->R};
        double o[SAMPLES];
        for (int k = 0; k < SAMPLES; ++k) o[k] = cb_overlap_2d(&q[j], cs[k][0], cs[k][1]);
        int k_best = 0;
        double o_best = INFINITY;
        for (int k = 0; k < SAMPLES; ++k)
            if (o[k] < o_best) o_best = o[k], k_best = k;
        /* u0 = the best sample, w0 = u0 turned by +90 degrees; d(t) ~ u0 + t w0 */
        c0[j] = cs[k_best][0], s0[j] = cs[k_best][1];
        if (!can_win) can_win = !(cb_bracket_bound(&q[j], c0[j], s0[j]) >= *best - margin);
    }
    if (!can_win) return;
    const double gr = 0.6180339887498949, tmax = 0.41421356237309503;  /* tan(22.5 degrees) */
    double lo[CB_LANES], hi[CB_LANES], x1[CB_LANES], x2[CB_LANES], f1[CB_LANES], f2[CB_LANES];
    for (int j = 0; j < CB_LANES; ++j) {
        lo[j] = -tmax, hi[j] = tmax;
        x1[j] = hi[j] - gr * (hi[j] - lo[j]), x2[j] = lo[j] + gr * (hi[j] - lo[j]);
        f1[j] = cb_overlap_2d(&q[j], c0[j] - x1[j] * s0[j], s0[j] + x1[j] * c0[j]) / sqrt(1.0 + x1[j] * x1[j]);
        f2[j] = cb_overlap_2d(&q[j], c0[j] - x2[j] * s0[j], s0[j] + x2[j] * c0[j]) / sqrt(1.0 + x2[j] * x2[j]);
    }
    for (int it = 0; it < REFINE; ++it) {
        for (int j = 0; j < CB_LANES; ++j) {
            /* f1 < f2: the minimum is left of x2 (hi = x2, x2 = x1, a new x1); else right of x1 */
            bool left = f1[j] < f2[j];
            double nhi = left ? x2[j] : hi[j], nlo = left ? lo[j] : x1[j];
            double nx1 = left ? nhi - gr * (nhi - nlo) : x2[j];
            double nx2 = left ? x1[j] : nlo + gr * (nhi - nlo);
            double x = left ? nx1 : nx2;
            double f = cb_overlap_2d(&q[j], c0[j] - x * s0[j], s0[j] + x * c0[j]) / sqrt(1.0 + x * x);
            double of1 = f1[j], of2 = f2[j];
            f1[j] = left ? f : of2;
            f2[j] = left ? of1 : f;
            lo[j] = nlo, hi[j] = nhi, x1[j] = nx1, x2[j] = nx2;
        }
    }
    for (int j = 0; j < 3; ++j) {
        int iu = (j + 1) % 3, iw = (j + 2) % 3;
        double t = f1[j] < f2[j] ? x1[j] : x2[j];
        td_vec3 d = v3_add(axis_vec(iu, c0[j] - t * s0[j]), axis_vec(iw, s0[j] + t * c0[j]));
        cb_try(g, d, best, n);
    }
}

/* Whether the candidates' winner n, one of the box's face normals, is the least overlap over all
   directions, so that the circles need not be searched (in weeder g5's and harvester v10's wheel
   contacts the winner is the face normal -e_z in 98 and 80 %, and the circles, when searched there,
   changed none of 375 850 of them). With e = n = s e_i and o its overlap (the depth), h_C(e) + h_i,
   and M = C + B the Minkowski sum, whose support function is the overlap:
   - M holds F = c* + (the box's face along e), c* a point of the cylinder farthest along e, so at an
     angle theta from e the overlap is at least o cos(theta) + rho sin(theta), rho the least of
     h_j - |c*_j| over the face's two axes (how deep the origin's foot lies inside F): >= o over the
     front half when rho >= o;
   - M holds p + B, so at an angle phi from -e it is at least H cos(phi) + rho_p sin(phi), H = h_i -
     e.p, rho_p the least of h_j - |p_j|; with rho_p >= 0, at every phi of the back half one of
     the two bounds is >= o when (o / H)^2 + (2 o / rho)^2 <= 1 (the first where sin(phi) >= 2 o /
     rho, the second where cos(phi) >= o / H).
   Both conditions are asked with a factor of two to spare (rounding). Where they hold the circles'
   searches could only find a direction whose overlap rounds below o, as the pruned search accepts
   anyway (cb_circles: its margin); tests/test_collide.c holds the result to the full search's bit
   for bit. */
static bool cb_face_is_minimum(const cb_geom *g, td_vec3 n, double depth)
{
    int i;
    if (n.y == 0.0 && n.z == 0.0 && fabs(n.x) == 1.0) i = 0;
    else if (n.x == 0.0 && n.z == 0.0 && fabs(n.y) == 1.0) i = 1;
    else if (n.x == 0.0 && n.y == 0.0 && fabs(n.z) == 1.0) i = 2;
    else return false;
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    const double s = comp(n, i), ea = s * comp(g->a, i), o = depth;
    /* c*: the cap farthest along e, then the rim point farthest along e (the cap's centre only when
       the axis is exactly along e: a nearer point would put the face below o and prove less) */
    td_vec3 c = v3_madd(g->p, g->a, ea >= 0.0 ? g->hc : -g->hc);
    td_vec3 rej = v3_madd(n, g->a, -ea);
    double rl = v3_len(rej);
    if (rl > 0.0) c = v3_madd(c, rej, g->R / rl);
    double rho = td_fmin(half_along(g->h, j) - fabs(comp(c, j)), half_along(g->h, k) - fabs(comp(c, k)));
    double rho_p = td_fmin(half_along(g->h, j) - fabs(comp(g->p, j)), half_along(g->h, k) - fabs(comp(g->p, k)));
    double H = half_along(g->h, i) - s * comp(g->p, i);
    if (!(rho >= 2.0 * o) || !(rho_p >= 0.0) || !(H > 0.0)) return false;
    double a = o / H, b = 2.0 * o / rho;
    return a * a + b * b <= 0.5;
}

static td_vec3 box_vertex(const cb_geom *g, int v)
{
    return v3((v & 1) ? g->h[0] : -g->h[0], (v & 2) ? g->h[1] : -g->h[1], (v & 4) ? g->h[2] : -g->h[2]);
}

/* ---- contact candidates ----------------------------------------------------------------------- */

typedef struct cb_cand {
    td_vec3 xb, xc;   /* m  box and cylinder surface points, box frame */
    double depth;     /* m  n.(xc - xb) */
    uint32_t feature;
} cb_cand;

typedef struct cb_list {
    cb_cand c[24];
    int count;
    td_vec3 n;
} cb_list;

static void cb_add(cb_list *l, td_vec3 xb, td_vec3 xc, uint32_t box_part, uint32_t cyl_part)
{
    if (l->count >= (int)(sizeof l->c / sizeof l->c[0])) return;
    double d = v3_dot(l->n, v3_sub(xc, xb));
    if (!(d > 0.0)) return;
    cb_cand *c = &l->c[l->count++];
    c->xb = xb;
    c->xc = xc;
    c->depth = d;
    c->feature = box_part << 8 | cyl_part;
}

/* y moved along n onto the plane through q with normal m (m.n != 0 for aligned features). */
static td_vec3 lift(td_vec3 y, td_vec3 n, td_vec3 q, td_vec3 m) { return v3_madd(y, n, v3_dot(m, v3_sub(q, y)) / v3_dot(m, n)); }

/* Parameter interval [t0, t1] of the segment y0 + t (y1 - y0), t in [0, 1], inside the circle
   (centre q, radius r; the segment lies in the circle's plane). False when it misses. */
static bool clip_circle(td_vec3 y0, td_vec3 y1, td_vec3 q, double r, double *t0, double *t1)
{
    td_vec3 d = v3_sub(y1, y0), f = v3_sub(y0, q);
    double A = v3_len2(d), B = 2.0 * v3_dot(f, d), C = v3_len2(f) - r * r;
    if (!(A > 0.0)) return false;
    double disc = B * B - 4.0 * A * C;
    if (disc < 0.0) return false;
    double s = sqrt(disc);
    *t0 = td_fmax(0.0, (-B - s) / (2.0 * A));
    *t1 = td_fmin(1.0, (-B + s) / (2.0 * A));
    return *t0 <= *t1;
}

/* Box face: axis i, sign s (face id 2i + (s > 0)); its two free axes j, k (increasing). */
typedef struct cb_face { int i, j, k; double s; uint32_t id; } cb_face;


/* Side line against a face: the line lifted onto the face plane, clipped by the rectangle, each
   end then moved onto the face. A boundary the line runs along (within CB_ALIGN) clips it only
   past the side's reach: beyond that edge by delta across the axis the curved side still presses
   on the edge, to the depth d - (R - sqrt(R^2 - delta^2)) (d the line's depth there), which is
   zero at delta = reach = sqrt(d (2R - d)); an end within the reach sits on the edge at that
   depth. Why: a roller or a tube lying on a face's edge has its normal radial through the edge,
   and within CB_ALIGN of the face's that lifts the line onto the boundary itself (to rounding).
   Clipped there, a sub-nanometre skew decided whether the line kept both ends, one end (half the
   force, and a moment) or none (then an edge contact with both ends again), so the force jumped
   from one substep to the next (weeder g8 at 2.86 s, shoes on the exciter tube: 170 000 extra
   substeps in 4 ms; docs/integrator.md, session 11). A boundary the line crosses at a larger
   angle clips it at the crossing as before, where the deepest point is; along the axis the side
   is straight, so past an end edge of the face nothing presses beyond it. */
static void line_face(const cb_geom *g, cb_list *l, td_vec3 l0, td_vec3 l1, cb_face f)
{
    td_vec3 m = axis_vec(f.i, 1.0), q = axis_vec(f.i, f.s * half_along(g->h, f.i));
    td_vec3 y0 = lift(l0, l->n, q, m), y1 = lift(l1, l->n, q, m);
    /* the line's depth is linear along it: d(t) = d0 + t (d1 - d0) */
    double d0 = v3_dot(l->n, v3_sub(l0, y0)), d1 = v3_dot(l->n, v3_sub(l1, y1)), dmax = td_fmax(d0, d1);
    if (!(dmax > 0.0)) return;
    double reach = dmax < g->R ? sqrt(dmax * (2.0 * g->R - dmax)) : g->R;
    td_vec3 dy = v3_sub(y1, y0);
    double len = v3_len(dy);
    if (!(len > 0.0)) return;
    td_vec3 along = v3_scale(dy, 1.0 / len);  /* the lifted line's direction, in the face plane */
    double t0 = 0.0, t1 = 1.0;
    int side0 = -1, side1 = -1;  /* which rectangle boundary clipped each end (-1: none) */
    int free_axes[2] = {f.j, f.k};
    for (int w = 0; w < 2; ++w) {
        int ax = free_axes[w];
        /* a boundary the line runs along (within CB_ALIGN, as features are aligned) grows by
           the reach; one it crosses clips it at the crossing, where the deepest point is */
        double ca = comp(along, ax);
        double grow = fabs(ca) < CB_ALIGN ? reach / sqrt(1.0 - ca * ca) : 0.0;
        double a0 = comp(y0, ax), da = comp(y1, ax) - a0, hmax = g->h[ax] + grow;
        for (int sg = 0; sg < 2; ++sg) {  /* sg 0: x_ax >= -h, sg 1: x_ax <= h */
            double num = sg ? hmax - a0 : a0 + hmax, den = sg ? da : -da;  /* num - t den >= 0 */
            if (den == 0.0) {
                if (num < 0.0) return;
                continue;
            }
            double t = num / den;
            if (den > 0.0) {
                if (t < t1) t1 = t, side1 = 2 * w + sg;
            } else if (t > t0) {
                t0 = t, side0 = 2 * w + sg;
            }
        }
    }
    if (t0 > t1) return;
    double ts[2] = {t0, t1};
    int sides[2] = {side0, side1};
    for (int e = 0; e < 2; ++e) {
        /* the end on the face: the lifted point clamped into the rectangle; the line's depth at
           the clamped point's place along the axis, less the curvature across it */
        td_vec3 yb = v3_add(y0, v3_scale(dy, ts[e]));
        double hj = g->h[f.j], hk = g->h[f.k];
        double cj = td_fmin(hj, td_fmax(-hj, comp(yb, f.j))), ck = td_fmin(hk, td_fmax(-hk, comp(yb, f.k)));
        td_vec3 xb = v3_add(v3_add(v3_scale(axis_vec(f.i, 1.0), comp(yb, f.i)), axis_vec(f.j, cj)), axis_vec(f.k, ck));
        td_vec3 shift = v3_sub(xb, yb);
        double s_along = v3_dot(shift, along), across2 = td_fmax(0.0, v3_len2(shift) - s_along * s_along);
        double tc = td_fmin(1.0, td_fmax(0.0, ts[e] + s_along / len));
        double depth = d0 + tc * (d1 - d0) - (g->R - sqrt(td_fmax(0.0, g->R * g->R - across2)));
        td_vec3 xc = v3_madd(xb, l->n, depth);
        if (sides[e] < 0) cb_add(l, xb, xc, 16 + f.id, 1 + (uint32_t)e);
        else cb_add(l, xb, xc, 64 + 4 * f.id + (uint32_t)sides[e], 4);
    }
}

/* Box edge (b0, b1) against a cap disc: the edge lifted onto the cap plane, clipped by the circle. */
static void edge_disc(const cb_geom *g, cb_list *l, td_vec3 b0, td_vec3 b1, uint32_t v0, uint32_t v1,
                      uint32_t edge_id, int cap)
{
    td_vec3 q = cap_centre(g, cap);
    td_vec3 y0 = lift(b0, l->n, q, g->a), y1 = lift(b1, l->n, q, g->a);
    double t0, t1;
    if (!clip_circle(y0, y1, q, g->R, &t0, &t1)) return;
    double ts[2] = {t0, t1};
    uint32_t vs[2] = {v0, v1};
    for (int e = 0; e < 2; ++e) {
        td_vec3 xb = v3_add(b0, v3_scale(v3_sub(b1, b0), ts[e])), xc = v3_add(y0, v3_scale(v3_sub(y1, y0), ts[e]));
        bool is_end = ts[e] == (e == 0 ? 0.0 : 1.0);
        if (is_end) cb_add(l, xb, xc, 1 + vs[e], 16 + (uint32_t)cap);
        else cb_add(l, xb, xc, 32 + edge_id, 24 + 2 * (uint32_t)cap + (uint32_t)e);
    }
}

/* Box edge (b0, b1) against the side line (l0, l1), both near-perpendicular to n. */
static void edge_line(cb_list *l, td_vec3 b0, td_vec3 b1, uint32_t v0, uint32_t v1, uint32_t edge_id, td_vec3 l0,
                      td_vec3 l1)
{
    td_vec3 n = l->n;
    td_vec3 db = v3_reject(v3_sub(b1, b0), n), dl = v3_reject(v3_sub(l1, l0), n);  /* in the plane */
    double lb = v3_len(db), ll = v3_len(dl);
    if (!(lb > 0.0) || !(ll > 0.0)) return;
    td_vec3 cr = v3_cross(db, dl);
    double sin_angle = v3_dot(cr, n) / (lb * ll);
    td_vec3 r0 = v3_reject(v3_sub(b0, l0), n);
    if (fabs(sin_angle) < 1e-3) {
        /* parallel: the overlap of the two intervals along the line */
        double tb0 = v3_dot(r0, dl) / (ll * ll), tb1 = v3_dot(v3_reject(v3_sub(b1, l0), n), dl) / (ll * ll);
        double lo = td_fmax(0.0, td_fmin(tb0, tb1)), hi = td_fmin(1.0, td_fmax(tb0, tb1));
        if (lo > hi) return;
        double ts[2] = {lo, hi};
        for (int e = 0; e < 2; ++e) {
            double t = ts[e];
            td_vec3 xc = v3_add(l0, v3_scale(v3_sub(l1, l0), t));
            double s = v3_dot(v3_reject(v3_sub(xc, b0), n), db) / (lb * lb);
            s = td_fmax(0.0, td_fmin(1.0, s));
            td_vec3 xb = v3_add(b0, v3_scale(v3_sub(b1, b0), s));
            bool is_line_end = (e == 0 && lo == 0.0 && td_fmin(tb0, tb1) < 0.0) || (e == 1 && hi == 1.0 && td_fmax(tb0, tb1) > 1.0);
            if (is_line_end) cb_add(l, xb, xc, 32 + edge_id, 1 + (uint32_t)e);
            else cb_add(l, xb, xc, 1 + ((tb0 < tb1) == (e == 0) ? v0 : v1), 4);
        }
        return;
    }
    /* crossing: solve b0 + s db = l0 + t dl in the plane */
    double s = -v3_dot(v3_cross(r0, dl), n) / v3_dot(cr, n);
    double t = v3_dot(v3_cross(r0, db), n) / v3_dot(v3_cross(dl, db), n);
    if (s < 0.0 || s > 1.0 || t < 0.0 || t > 1.0) return;
    cb_add(l, v3_add(b0, v3_scale(v3_sub(b1, b0), s)), v3_add(l0, v3_scale(v3_sub(l1, l0), t)), 32 + edge_id, 4);
}

/* Box face against a cap disc: face corners inside the disc, fixed rim points inside the face,
   the rim point deepest along n (u: the radial part of n; with a slight tilt the gap between
   the disc and the face is linear over the disc, so its maximum is there or at a corner or a
   crossing), face boundary edges crossing the rim. */
static void face_disc(const cb_geom *g, cb_list *l, cb_face f, int cap, td_vec3 u)
{
    td_vec3 q = cap_centre(g, cap), m = axis_vec(f.i, 1.0), qf = axis_vec(f.i, f.s * half_along(g->h, f.i));
    int vbase = f.s > 0 ? 1 << f.i : 0;
    for (int c = 0; c < 4; ++c) {
        int v = vbase | ((c & 1) << f.j) | (((c >> 1) & 1) << f.k);
        td_vec3 xb = box_vertex(g, v), xc = lift(xb, l->n, q, g->a);
        if (v3_len2(v3_sub(xc, q)) <= g->R * g->R) cb_add(l, xb, xc, 1 + (uint32_t)v, 16 + (uint32_t)cap);
    }
    td_vec3 dirs[4] = {g->cx, g->cy, v3_neg(g->cx), v3_neg(g->cy)};
    for (int k = 0; k < 4; ++k) {
        td_vec3 xc = v3_madd(q, dirs[k], g->R), xb = lift(xc, l->n, qf, m);
        if (fabs(comp(xb, f.j)) <= g->h[f.j] && fabs(comp(xb, f.k)) <= g->h[f.k])
            cb_add(l, xb, xc, 16 + f.id, 8 + 4 * (uint32_t)cap + (uint32_t)k);
    }
    {
        td_vec3 xc = v3_madd(q, u, g->R), xb = lift(xc, l->n, qf, m);
        if (fabs(comp(xb, f.j)) <= g->h[f.j] && fabs(comp(xb, f.k)) <= g->h[f.k])
            cb_add(l, xb, xc, 16 + f.id, 32 + (uint32_t)cap);
    }
    /* boundary edges: along free axis k at x_j = +-h_j, and along j at x_k = +-h_k */
    for (int w = 0; w < 2; ++w) {
        int fixed_ax = w == 0 ? f.j : f.k, along = w == 0 ? f.k : f.j;
        for (int sg = 0; sg < 2; ++sg) {
            int v0 = vbase | (sg << fixed_ax), v1 = v0 | (1 << along);
            td_vec3 b0 = box_vertex(g, v0), b1 = box_vertex(g, v1);
            td_vec3 y0 = lift(b0, l->n, q, g->a), y1 = lift(b1, l->n, q, g->a);
            double t0, t1;
            if (!clip_circle(y0, y1, q, g->R, &t0, &t1)) continue;
            double ts[2] = {t0, t1};
            for (int e = 0; e < 2; ++e) {
                if (ts[e] <= 0.0 || ts[e] >= 1.0) continue;  /* the corners were added above */
                cb_add(l, v3_add(b0, v3_scale(v3_sub(b1, b0), ts[e])), v3_add(y0, v3_scale(v3_sub(y1, y0), ts[e])),
                       64 + 4 * f.id + 2 * (uint32_t)w + (uint32_t)sg, 24 + 2 * (uint32_t)cap + (uint32_t)e);
            }
        }
    }
}

/* Up to 4 of the candidates: the deepest, then each time the one farthest from those kept
   (Box2D-style manifold reduction: keep the area); duplicates (same place) are dropped. */
static int cb_reduce(const cb_list *l, double scale, int *keep)
{
    int m = 0;
    if (l->count == 0) return 0;
    int best = 0;
    for (int i = 1; i < l->count; ++i)
        if (l->c[i].depth > l->c[best].depth ||
            (l->c[i].depth == l->c[best].depth && l->c[i].feature < l->c[best].feature))
            best = i;
    keep[m++] = best;
    double eps2 = 1e-18 * scale * scale;
    while (m < TD_MANIFOLD_MAX) {
        int pick = -1;
        double far = eps2;
        for (int i = 0; i < l->count; ++i) {
            double dmin = INFINITY;
            for (int k = 0; k < m; ++k) dmin = td_fmin(dmin, v3_len2(v3_sub(l->c[i].xb, l->c[keep[k]].xb)));
            if (dmin > far || (dmin == far && pick >= 0 && l->c[i].feature < l->c[pick].feature)) far = dmin, pick = i;
        }
        if (pick < 0) break;
        keep[m++] = pick;
    }
    return m;
}

/* 2. Contact points for normal n and depth: the features along n within align (sin of the
   angle) intersected in the plane perpendicular to n. Returns the candidate count. */
static int cb_points(const cb_geom *gp, td_vec3 n, double depth, double align, cb_list *lp)
{
    /* into *lp itself: a local list copied out at the end moved its 1.5 KB at every call */
    const cb_geom g = *gp;
    cb_list *l = lp;
    l->count = 0;
    l->n = n;
    /* the box's lowest (min n.x) feature, the cylinder's highest (max n.x) */
    int free_count = 0, free_ax[3];
    double sgn[3];
    for (int i = 0; i < 3; ++i) {
        double ni = comp(n, i);
        sgn[i] = ni > 0.0 ? -1.0 : 1.0;  /* the lowest vertex has x_i = -sign(n_i) h_i */
        if (fabs(ni) < align) free_ax[free_count++] = i;
    }
    int v_low = (sgn[0] > 0 ? 1 : 0) | (sgn[1] > 0 ? 2 : 0) | (sgn[2] > 0 ? 4 : 0);
    double na = v3_dot(n, g.a);
    td_vec3 radial = v3_reject(n, g.a);
    double rl = v3_len(radial);
    int cap = na >= 0.0 ? 0 : 1;
    bool is_disc = rl < align, is_line = fabs(na) < align;
    td_vec3 u = rl > 1e-12 ? v3_scale(radial, 1.0 / rl) : g.cx;

    if (!is_disc && !is_line) {
        /* a rim point: one contact at the global depth */
        td_vec3 xc = v3_madd(cap_centre(&g, cap), u, g.R);
        l->c[0] = (cb_cand){v3_madd(xc, n, -depth), xc, depth, 8u << 8 | (32 + (uint32_t)cap)};
        l->count = 1;
    } else if (free_count == 0) {
        td_vec3 xb = box_vertex(&g, v_low);
        l->c[0] = (cb_cand){xb, v3_madd(xb, n, depth), depth, (1 + (uint32_t)v_low) << 8};
        l->count = 1;
    } else if (free_count == 1) {
        int ax = free_ax[0];
        int v0 = v_low & ~(1 << ax), v1 = v0 | (1 << ax);
        int o1 = (ax + 1) % 3, o2 = (ax + 2) % 3, lo_ax = o1 < o2 ? o1 : o2, hi_ax = o1 < o2 ? o2 : o1;
        uint32_t edge_id = 4 * (uint32_t)ax + ((v_low >> lo_ax) & 1) + 2 * ((v_low >> hi_ax) & 1);
        td_vec3 b0 = box_vertex(&g, v0), b1 = box_vertex(&g, v1);
        if (is_disc) {
            edge_disc(&g, l, b0, b1, (uint32_t)v0, (uint32_t)v1, edge_id, cap);
        } else {
            td_vec3 c0 = v3_madd(g.p, u, g.R);
            edge_line(l, b0, b1, (uint32_t)v0, (uint32_t)v1, edge_id, v3_madd(c0, g.a, g.hc), v3_madd(c0, g.a, -g.hc));
        }
    } else {
        int i = 3 - free_ax[0] - free_ax[1];
        cb_face f = {i, free_ax[0], free_ax[1], sgn[i], 2 * (uint32_t)i + (sgn[i] > 0 ? 1u : 0u)};
        if (is_disc) {
            face_disc(&g, l, f, cap, u);
        } else {
            td_vec3 c0 = v3_madd(g.p, u, g.R);
            line_face(&g, l, v3_madd(c0, g.a, g.hc), v3_madd(c0, g.a, -g.hc), f);
        }
    }
    return l->count;
}

static int cb_manifold(td_pose cylinder, double radius, double half_length, td_pose box, td_vec3 half,
                       td_manifold_point *out, bool prune)
{
    cb_geom g;
    g.h[0] = half.x, g.h[1] = half.y, g.h[2] = half.z;
    g.p = pose_apply_inv(box, cylinder.p);
    td_quat q = quat_mul(quat_conj(box.q), cylinder.q);  /* cylinder frame in the box frame */
    g.a = quat_rotate(q, v3(0, 0, 1));
    g.cx = quat_rotate(q, v3(1, 0, 0));
    g.cy = quat_rotate(q, v3(0, 1, 0));
    g.R = radius;
    g.hc = half_length;

    /* 0. cheap rejection on the four face axes (box x, y, z and the cylinder axis), exact as
       separating axes: a shoe part near a wheel in the broadphase is most often apart, and this
       costs a few multiplies where the search below costs some forty support evaluations */
    double ph[3] = {g.p.x, g.p.y, g.p.z}, ah[3] = {g.a.x, g.a.y, g.a.z};
    double box_on_axis = 0.0;
    for (int j = 0; j < 3; ++j) {
        double aj = fabs(ah[j]);
        double side = 1.0 - aj * aj;
        double support = aj * g.hc + g.R * sqrt(side > 0.0 ? side : 0.0);
        if (fabs(ph[j]) > g.h[j] + support) return 0;
        box_on_axis += aj * g.h[j];
    }
    if (fabs(v3_dot(g.p, g.a)) > g.hc + box_on_axis) return 0;

    /* 1. normal and depth */
    double depth = INFINITY;
    td_vec3 n = v3(0, 0, 1);
    cb_batch cand;
    cand.count = 0;
    cb_push(&cand, g.a);
    cb_push(&cand, v3_neg(g.a));
    /* per box vertex: the radial direction from the axis, and from the nearest rim point of each cap
       to the vertex (never the minimum when they overlap, a rim being a ridge of the Minkowski
       difference, but the separating axis of a corner just off a rim). The eight vertices in lanes,
       each lane box_vertex, v3_reject, cap_centre, v3_len and v3_madd written out in their own
       order (the same values: the roller-on-plate contacts of weeder g5 give the same points to the
       bit), then pushed in the order one vertex after another gave, a rim candidate only where its
       rim point is off the axis */
    double rad[3][8], rim[2][3][8], rim_len[2][8];
    const td_vec3 cap[2] = {cap_centre(&g, 0), cap_centre(&g, 1)};
    const double ax = g.a.x, ay = g.a.y, az = g.a.z;
#pragma omp simd
    for (int v = 0; v < 8; ++v) {
        double bx = (v & 1) ? g.h[0] : -g.h[0], by = (v & 2) ? g.h[1] : -g.h[1], bz = (v & 4) ? g.h[2] : -g.h[2];
        double dx = bx - g.p.x, dy = by - g.p.y, dz = bz - g.p.z;
        double s = -(dx * ax + dy * ay + dz * az);
        rad[0][v] = dx + s * ax, rad[1][v] = dy + s * ay, rad[2][v] = dz + s * az;
        for (int c = 0; c < 2; ++c) {
            double fx = bx - cap[c].x, fy = by - cap[c].y, fz = bz - cap[c].z;
            double t = -(fx * ax + fy * ay + fz * az);
            double qx = fx + t * ax, qy = fy + t * ay, qz = fz + t * az;
            double l = sqrt(qx * qx + qy * qy + qz * qz);
            double k = g.R / l;
            rim[c][0][v] = bx - (cap[c].x + k * qx), rim[c][1][v] = by - (cap[c].y + k * qy);
            rim[c][2][v] = bz - (cap[c].z + k * qz);
            rim_len[c][v] = l;
        }
    }
    for (int v = 0; v < 8; ++v) {
        cb_push(&cand, v3(rad[0][v], rad[1][v], rad[2][v]));
        for (int c = 0; c < 2; ++c)
            if (rim_len[c][v] > 0.0) cb_push(&cand, v3(rim[c][0][v], rim[c][1][v], rim[c][2][v]));
    }
    for (int j = 0; j < 3; ++j) {
        td_vec3 c = v3_cross(g.a, axis_vec(j, 1.0));
        cb_push(&cand, c);
        cb_push(&cand, v3_neg(c));
        cb_push(&cand, axis_vec(j, 1.0));
        cb_push(&cand, axis_vec(j, -1.0));
    }
    cb_try_batch(&g, &cand, &depth, &n);
    if (!(depth > 0.0)) return 0;  /* separated along a closed-form axis: most misses end here */
    if (!prune || !cb_face_is_minimum(&g, n, depth)) cb_circles(&g, &depth, &n, prune);
    if (!(depth > 0.0)) return 0;

    /* 2. points: aligned features first; a near-alignment whose features do not meet (a roller
       just past a plate's edge, tilted within the tolerance) is a point contact, retried with
       exact alignment; last resort, the cylinder's support point at the global depth */
    cb_list l;
    if (cb_points(&g, n, depth, CB_ALIGN, &l) == 0 && cb_points(&g, n, depth, 1e-9, &l) == 0) {
        double na = v3_dot(n, g.a);
        td_vec3 radial = v3_reject(n, g.a);
        double rl = v3_len(radial);
        td_vec3 u = rl > 1e-12 ? v3_scale(radial, 1.0 / rl) : g.cx;
        td_vec3 xc = v3_madd(v3_madd(g.p, g.a, na >= 0.0 ? g.hc : -g.hc), u, g.R);
        l.c[0] = (cb_cand){v3_madd(xc, n, -depth), xc, depth, 0};
        l.count = 1;
    }
    double scale = g.R + g.hc + g.h[0] + g.h[1] + g.h[2];
    int keep[TD_MANIFOLD_MAX];
    int m = cb_reduce(&l, scale, keep);
    td_vec3 nw = quat_rotate(box.q, n);
    for (int k = 0; k < m; ++k) {
        const cb_cand *c = &l.c[keep[k]];
        out[k].point = pose_apply(box, v3_scale(v3_add(c->xb, c->xc), 0.5));
        out[k].normal = nw;
        out[k].depth = c->depth;
        out[k].feature = c->feature;
    }
    return m;
}

int cylinder_box_manifold(td_pose cylinder, double radius, double half_length, td_pose box, td_vec3 half,
                          td_manifold_point *out)
{
    return cb_manifold(cylinder, radius, half_length, box, half, out, true);
}

int cylinder_box_manifold_unpruned(td_pose cylinder, double radius, double half_length, td_pose box, td_vec3 half,
                                   td_manifold_point *out)
{
    return cb_manifold(cylinder, radius, half_length, box, half, out, false);
}

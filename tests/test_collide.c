/* tests/test_collide.c: the analytic fast paths (kernels/manifold_*.c) against FCL as the oracle,
 * the FCL bridge itself, and hand-built line and face contacts that FCL reports as one point.
 *
 * Random poses (SPEC 2.2, STYLE 7): shapes of 2..10 cm, so FCL's absolute tolerances (GJK 1e-6 m)
 * are small against the geometry. Each trial places shape a along a random ray from b, finds the
 * first-touch distance by bisection on FCL's yes/no query, then moves a from there by a random
 * amount between 3 mm apart and 10% of the smaller shape's size deep: mostly shallow contacts,
 * the ones that matter for the contact laws, with a share of misses.
 *
 * Checked per trial: the same contact yes/no (outside a band of BAND m around first touch, where
 * two exact answers may still differ by rounding: counted and reported), the deepest depth and the
 * normal against FCL's point, and that every point of ours lies midway between the surfaces (a's
 * surface at point + depth/2 n, b's at point - depth/2 n, by signed distance functions written
 * here). Where the normals differ, FCL's normal is still accepted when it is a tie: the overlap of
 * the two solids along FCL's normal equals our depth (a box pressed into a box corner, say).
 */
#include "test_util.h"

#include <stdlib.h>
#include <string.h>

#include "law_hertz.h"
#include "manifold.h"
#include "mb/fcl_bridge.h"
#include "mb/law.h"
#include "mb/shape.h"
#include "mb/world.h"
#include "mb/world_internal.h"

#include <time.h>

static double td_wall_time_test(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- test shapes: kind, size, pose; support and signed distance written independently -------- */

typedef enum { TS_SPHERE, TS_BOX, TS_CYLINDER, TS_HALFSPACE, TS_TRIANGLE } ts_kind;

typedef struct test_shape {
    ts_kind kind;
    double r, hl;      /* m  sphere / cylinder radius, cylinder half length */
    td_vec3 half;      /* m  box */
    td_vec3 tri[3];    /* m  triangle corners, local */
    td_pose pose;      /* halfspace: normal = local z, offset 0 at the pose */
} test_shape;

static td_vec3 ts_axis(const test_shape *s) { return quat_rotate(s->pose.q, v3(0, 0, 1)); }

/* Support function h(d) = max over the shape of d.x (unit d). */
static double ts_support(const test_shape *s, td_vec3 d)
{
    switch (s->kind) {
    case TS_SPHERE: return v3_dot(d, s->pose.p) + s->r;
    case TS_BOX: {
        td_vec3 l = quat_rotate_inv(s->pose.q, d);
        return v3_dot(d, s->pose.p) + fabs(l.x) * s->half.x + fabs(l.y) * s->half.y + fabs(l.z) * s->half.z;
    }
    case TS_CYLINDER: {
        double da = v3_dot(d, ts_axis(s));
        return v3_dot(d, s->pose.p) + fabs(da) * s->hl + s->r * sqrt(fmax(0.0, 1 - da * da));
    }
    case TS_TRIANGLE: {
        double h = -INFINITY;
        for (int k = 0; k < 3; ++k) h = fmax(h, v3_dot(d, pose_apply(s->pose, s->tri[k])));
        return h;
    }
    case TS_HALFSPACE: {
        td_vec3 n = ts_axis(s);
        return v3_dot(d, n) > 1.0 - 1e-12 ? v3_dot(n, s->pose.p) : INFINITY;
    }
    }
    return INFINITY;
}

/* Distance from x to segment (a, b). */
static double seg_dist(td_vec3 x, td_vec3 a, td_vec3 b)
{
    td_vec3 ab = v3_sub(b, a);
    double t = fmax(0.0, fmin(1.0, v3_dot(v3_sub(x, a), ab) / v3_len2(ab)));
    return v3_len(v3_sub(x, v3_madd(a, ab, t)));
}

/* Signed distance (negative inside); the triangle is a surface, so unsigned. */
static double ts_sd(const test_shape *s, td_vec3 x)
{
    td_vec3 l = pose_apply_inv(s->pose, x);
    switch (s->kind) {
    case TS_SPHERE: return v3_len(l) - s->r;
    case TS_BOX: {
        td_vec3 q = v3_sub(v3_abs(l), s->half);
        double out = v3_len(v3_max(q, v3_zero())), in = fmin(fmax(q.x, fmax(q.y, q.z)), 0.0);
        return out + in;
    }
    case TS_CYLINDER: {
        double qr = hypot(l.x, l.y) - s->r, qz = fabs(l.z) - s->hl;
        return hypot(fmax(qr, 0.0), fmax(qz, 0.0)) + fmin(fmax(qr, qz), 0.0);
    }
    case TS_HALFSPACE: return l.z;
    case TS_TRIANGLE: {
        td_vec3 a = s->tri[0], b = s->tri[1], c = s->tri[2];
        td_vec3 n = v3_normalize(v3_cross(v3_sub(b, a), v3_sub(c, a)));
        td_vec3 p = v3_madd(l, n, -v3_dot(n, v3_sub(l, a)));  /* projection onto the plane */
        /* inside test by barycentric signs */
        double s0 = v3_dot(n, v3_cross(v3_sub(b, a), v3_sub(p, a))), s1 = v3_dot(n, v3_cross(v3_sub(c, b), v3_sub(p, b))),
               s2 = v3_dot(n, v3_cross(v3_sub(a, c), v3_sub(p, c)));
        if (s0 >= 0 && s1 >= 0 && s2 >= 0) return fabs(v3_dot(n, v3_sub(l, a)));
        return fmin(seg_dist(l, a, b), fmin(seg_dist(l, b, c), seg_dist(l, c, a)));
    }
    }
    return INFINITY;
}

/* Overlap of a and b along unit d (from a towards b): the penetration depth is its minimum. */
static double ts_overlap(const test_shape *a, const test_shape *b, td_vec3 d)
{
    return ts_support(a, d) + ts_support(b, v3_neg(d));
}

/* The penetration depth by brute force, independent of the kernels' candidate directions: the
   minimum overlap over 2000 Fibonacci directions, each of the 8 best polished by a pattern search
   on the sphere down to 1e-10 rad steps. An upper bound on the true minimum, tight in practice. */
static double brute_depth(const test_shape *a, const test_shape *b, td_vec3 *n_out)
{
    enum { N = 2000, K = 4 };
    td_vec3 best_d[K];
    double best_o[K];
    for (int k = 0; k < K; ++k) best_o[k] = INFINITY, best_d[k] = v3(0, 0, 1);
    for (int i = 0; i < N; ++i) {
        double z = 1 - 2 * (i + 0.5) / N, r = sqrt(1 - z * z), ph = 2.399963229728653 * i;
        td_vec3 d = v3(r * cos(ph), r * sin(ph), z);
        double o = ts_overlap(a, b, d);
        int k = K - 1;
        if (o >= best_o[k]) continue;
        while (k > 0 && best_o[k - 1] > o) best_o[k] = best_o[k - 1], best_d[k] = best_d[k - 1], k--;
        best_o[k] = o, best_d[k] = d;
    }
    double o_min = INFINITY;
    for (int k = 0; k < K; ++k) {
        td_vec3 d = best_d[k];
        double o = best_o[k], step = 0.05;
        while (step > 1e-10) {
            td_vec3 t1 = v3_normalize(v3_cross(d, fabs(d.x) < 0.6 ? v3(1, 0, 0) : v3(0, 1, 0))), t2 = v3_cross(d, t1);
            bool moved = false;
            for (int m = 0; m < 8 && !moved; ++m) {
                double ang = m * TD_PI / 4;
                td_vec3 dn = v3_normalize(v3_add(d, v3_scale(v3_add(v3_scale(t1, cos(ang)), v3_scale(t2, sin(ang))), step)));
                double on = ts_overlap(a, b, dn);
                if (on < o) o = on, d = dn, moved = true;
            }
            step *= moved ? 1.5 : 0.5;  /* grow on success, so a long way is not crept along */
        }
        if (o < o_min) o_min = o, *n_out = d;
    }
    return o_min;
}

static td_fcl_object *ts_fcl(const test_shape *s)
{
    td_shape_spec spec;
    switch (s->kind) {
    case TS_SPHERE: return fcl_bridge_sphere(s->r);
    case TS_BOX: return fcl_bridge_box(s->half);
    case TS_CYLINDER: return fcl_bridge_cylinder(s->r, s->hl);
    case TS_HALFSPACE: return fcl_bridge_halfspace(v3(0, 0, 1), 0.0);
    case TS_TRIANGLE: {
        int32_t t[3] = {0, 1, 2};
        return fcl_bridge_mesh(s->tri, 3, t, 1);
    }
    }
    (void)spec;
    return NULL;
}

/* The fast path for (a, b). */
static int ts_fast(const test_shape *a, const test_shape *b, td_manifold_point *out)
{
    td_vec3 n = ts_axis(b);
    double off = v3_dot(n, b->pose.p);
    if (a->kind == TS_SPHERE) {
        switch (b->kind) {
        case TS_SPHERE: return sphere_sphere_manifold(a->pose.p, a->r, b->pose.p, b->r, out);
        case TS_HALFSPACE: return sphere_halfspace_manifold(a->pose.p, a->r, n, off, out);
        case TS_BOX: return sphere_box_manifold(a->pose.p, a->r, b->pose, b->half, out);
        case TS_CYLINDER: return sphere_cylinder_manifold(a->pose.p, a->r, b->pose, b->r, b->hl, out);
        case TS_TRIANGLE:
            return sphere_triangle_manifold(a->pose.p, a->r, pose_apply(b->pose, b->tri[0]), pose_apply(b->pose, b->tri[1]),
                                            pose_apply(b->pose, b->tri[2]), out, NULL);
        }
    }
    if (a->kind == TS_BOX && b->kind == TS_HALFSPACE) return box_halfspace_manifold(a->pose, a->half, n, off, out);
    if (a->kind == TS_CYLINDER && b->kind == TS_HALFSPACE)
        return cylinder_halfspace_manifold(a->pose, a->r, a->hl, n, off, out);
    if (a->kind == TS_CYLINDER && b->kind == TS_BOX) return cylinder_box_manifold(a->pose, a->r, a->hl, b->pose, b->half, out);
    fail_msg("no fast path in the test for this pair");
    return 0;
}

static td_quat random_quat(td_rng *r)
{
    /* uniform on SO(3) from a normalised 4-D Gaussian-like draw (Box-Muller) */
    double g[4];
    for (int i = 0; i < 4; i += 2) {
        double u1 = td_rng_uniform(r, 1e-12, 1), u2 = td_rng_uniform(r, 0, 2 * TD_PI);
        g[i] = sqrt(-2 * log(u1)) * cos(u2);
        g[i + 1] = sqrt(-2 * log(u1)) * sin(u2);
    }
    return quat_normalize(quat(g[0], g[1], g[2], g[3]));
}

static td_vec3 random_unit(td_rng *r)
{
    double z = td_rng_uniform(r, -1, 1), phi = td_rng_uniform(r, 0, 2 * TD_PI), s = sqrt(1 - z * z);
    return v3(s * cos(phi), s * sin(phi), z);
}

static void random_size(td_rng *r, test_shape *s)
{
    s->r = td_rng_uniform(r, 0.02, 0.1);
    s->hl = td_rng_uniform(r, 0.02, 0.1);
    s->half = v3(td_rng_uniform(r, 0.02, 0.1), td_rng_uniform(r, 0.02, 0.1), td_rng_uniform(r, 0.02, 0.1));
    for (int k = 0; k < 3; ++k) s->tri[k] = v3(td_rng_uniform(r, -0.1, 0.1), td_rng_uniform(r, -0.1, 0.1), td_rng_uniform(r, -0.02, 0.02));
}

static double ts_size(const test_shape *s)
{
    switch (s->kind) {
    case TS_SPHERE: return s->r;
    case TS_BOX: return fmin(s->half.x, fmin(s->half.y, s->half.z));
    case TS_CYLINDER: return fmin(s->r, s->hl);
    default: return INFINITY;
    }
}

typedef struct oracle_stats {
    int trials, hits, misses, band, ties, better, fcl_bug;
    double max_fcl_excess; /* m  FCL's depth above ours, where FCL is an upper bound */
    double max_depth_err, max_angle, max_surface_err;
} oracle_stats;

/* Tolerances of one pair: depth (m), normal angle (rad), surface residual (m), band (m). */
typedef struct oracle_tol {
    double depth, angle, surface, band;
    bool fcl_is_upper_bound;  /* FCL's depth is MPR's (>= the true depth): check against brute_depth */
} oracle_tol;

static oracle_stats run_oracle(ts_kind ka, ts_kind kb, int trials, uint64_t seed, oracle_tol tol)
{
    td_rng rng = td_rng_seed(seed);
    oracle_stats st = {0};
    for (int t = 0; t < trials; ++t) {
        test_shape a = {.kind = ka}, b = {.kind = kb};
        random_size(&rng, &a);
        random_size(&rng, &b);
        b.pose = pose(v3(td_rng_uniform(&rng, -0.1, 0.1), td_rng_uniform(&rng, -0.1, 0.1), td_rng_uniform(&rng, -0.1, 0.1)),
                      random_quat(&rng));
        a.pose.q = random_quat(&rng);
        td_vec3 u = random_unit(&rng);
        td_vec3 origin = b.pose.p;
        if (kb == TS_HALFSPACE) { /* rays leave the solid side */
            td_vec3 n = ts_axis(&b);
            if (v3_dot(u, n) < 0.3) u = v3_normalize(v3_madd(u, n, 0.3 - v3_dot(u, n) + 0.01));
        }
        if (kb == TS_TRIANGLE) origin = pose_apply(b.pose, v3_scale(v3_add(v3_add(b.tri[0], b.tri[1]), b.tri[2]), 1.0 / 3.0));
        td_fcl_object *fa = ts_fcl(&a), *fb = ts_fcl(&b);
        assert_non_null(fa);
        assert_non_null(fb);
        fcl_bridge_set_pose(fb, b.pose);
        /* bisection for first touch along u: FCL's yes/no, touching at lo, apart at hi */
        double lo = 0.0, hi = 1.0;
        for (int it = 0; it < 50; ++it) {
            double mid = 0.5 * (lo + hi);
            a.pose.p = v3_madd(origin, u, mid);
            fcl_bridge_set_pose(fa, a.pose);
            if (fcl_bridge_intersect(fa, fb)) lo = mid;
            else hi = mid;
        }
        double size = fmin(ts_size(&a), ts_size(&b));
        if (kb == TS_TRIANGLE) size = ts_size(&a);
        double s = hi - td_rng_uniform(&rng, -0.003, 0.1 * size);
        a.pose.p = v3_madd(origin, u, s);
        fcl_bridge_set_pose(fa, a.pose);
        td_fcl_contact fc[8];
        int nf;
        if (kb == TS_TRIANGLE) {
            /* FCL 0.7.0's sphere-triangle test reports a negative depth, and a normal from the
               triangle to the sphere whatever the argument order (fixed upstream after 0.7.0, FCL
               pull request 569): ask in mesh-first order, where that normal is right, and flip */
            nf = fcl_bridge_collide(fb, fa, 8, fc);
            for (int i = 0; i < nf; ++i) fc[i].normal = v3_neg(fc[i].normal), fc[i].depth = fabs(fc[i].depth);
        } else {
            nf = fcl_bridge_collide(fa, fb, 8, fc);
        }
        td_manifold_point mp[TD_MANIFOLD_MAX];
        int no = ts_fast(&a, &b, mp);
        st.trials++;
        double df = 0, dOurs = 0;
        int kf = 0, ko = 0;
        for (int i = 0; i < nf; ++i)
            if (fc[i].depth > df) df = fc[i].depth, kf = i;
        for (int i = 0; i < no; ++i)
            if (mp[i].depth > dOurs) dOurs = mp[i].depth, ko = i;
        bool hf = nf > 0, ho = no > 0;
        if (hf != ho) {
            /* first touch: an exact answer either way may differ within the band */
            if ((ho && dOurs < tol.band) || (hf && df < tol.band) || fabs(s - hi) < tol.band) {
                st.band++;
            } else {
                fail_msg("trial %d: FCL says %s (depth %.3g), fast path says %s (depth %.3g), at %.3g m past touch", t,
                         hf ? "contact" : "apart", df, ho ? "contact" : "apart", dOurs, hi - s);
            }
            fcl_bridge_destroy(fa);
            fcl_bridge_destroy(fb);
            continue;
        }
        if (!ho) {
            st.misses++;
            fcl_bridge_destroy(fa);
            fcl_bridge_destroy(fb);
            continue;
        }
        st.hits++;
        if (kb == TS_TRIANGLE && dOurs > df + tol.depth &&
            fabs(v3_len(v3_sub(fc[kf].point, a.pose.p)) - (a.r - df)) < 1e-9 && ts_sd(&b, fc[kf].point) < 1e-9) {
            /* FCL 0.7.0 takes the last triangle edge within reach, not the nearest (pull request
               569 again): its point is on the triangle but farther from the centre than ours, so
               ours is the closest point; the surface check below still runs on ours */
            st.fcl_bug++;
        } else if (tol.fcl_is_upper_bound) {
            td_vec3 nb;
            double db = brute_depth(&a, &b, &nb);
            double oo = ts_overlap(&a, &b, mp[ko].normal);
            if (fabs(oo - dOurs) > tol.depth || dOurs > db + tol.depth || dOurs > df + 1e-6)
                fail_msg("trial %d: depth %.15g, overlap along our normal %.15g, brute-force minimum %.15g, FCL (MPR) %.15g, "
                         "feature %#x, %d points",
                         t, dOurs, oo, db, df, mp[ko].feature, no);
            st.max_depth_err = fmax(st.max_depth_err, fmax(dOurs - db, fabs(oo - dOurs)));
            st.max_fcl_excess = fmax(st.max_fcl_excess, df - dOurs);
        } else {
            double err = fabs(dOurs - df);
            st.max_depth_err = fmax(st.max_depth_err, err);
            if (err > tol.depth)
                fail_msg("trial %d: depth %.9g, FCL %.9g (off by %.3g, tolerance %.3g)", t, dOurs, df, err, tol.depth);
        }
        double c = fmax(-1.0, fmin(1.0, v3_dot(mp[ko].normal, fc[kf].normal)));
        double angle = acos(c);
        if (tol.fcl_is_upper_bound) {
            st.max_angle = fmax(st.max_angle, angle);  /* MPR's normal is not the minimum's: report only */
        } else if (angle > tol.angle) {
            /* accepted only when ours is a minimum-overlap direction at least as good as FCL's:
               the overlap of the solids along our normal is our depth and no more than along
               FCL's (a tie, or FCL's direction is not the minimum: MPR's, see cylinder-box) */
            td_vec3 nfl = fc[kf].normal, nou = mp[ko].normal;
            double of = ts_support(&a, nfl) + ts_support(&b, v3_neg(nfl));
            double oo = ts_support(&a, nou) + ts_support(&b, v3_neg(nou));
            if (fabs(oo - dOurs) <= tol.depth && oo <= of + tol.depth) {
                if (fabs(oo - of) <= tol.depth) st.ties++;
                else st.better++;
            } else {
                fail_msg("trial %d: normal (%.6f %.6f %.6f) vs FCL (%.6f %.6f %.6f): %.3g rad; overlap along FCL's %.6g, "
                         "along ours %.6g, our depth %.6g",
                         t, nou.x, nou.y, nou.z, nfl.x, nfl.y, nfl.z, angle, of, oo, dOurs);
            }
        } else {
            st.max_angle = fmax(st.max_angle, angle);
        }
        for (int i = 0; i < no; ++i) {
            td_vec3 xa = v3_madd(mp[i].point, mp[i].normal, 0.5 * mp[i].depth);
            td_vec3 xb = v3_madd(mp[i].point, mp[i].normal, -0.5 * mp[i].depth);
            double ea = fabs(ts_sd(&a, xa)), eb = fabs(ts_sd(&b, xb));
            st.max_surface_err = fmax(st.max_surface_err, fmax(ea, eb));
            if (ea > tol.surface || eb > tol.surface)
                fail_msg("trial %d point %d of %d (feature %#x, depth %.6g): off a's surface by %.3g m, b's by %.3g m", t, i,
                         no, mp[i].feature, mp[i].depth, ea, eb);
            assert_true(mp[i].depth > 0.0);
            assert_close(v3_len(mp[i].normal), 1.0, 1e-12, 0);
        }
        fcl_bridge_destroy(fa);
        fcl_bridge_destroy(fb);
    }
    return st;
}

static void report(const char *name, oracle_stats st)
{
    printf("  %-18s %d trials: %d contacts, %d misses, %d in the first-touch band, normals: %d ties, %d with less "
           "overlap than FCL's; %d FCL edge-order errors; max depth err %.2g m, max normal angle %.2g rad, max surface "
           "err %.2g m, FCL depth above ours by up to %.2g m\n",
           name, st.trials, st.hits, st.misses, st.band, st.ties, st.better, st.fcl_bug, st.max_depth_err, st.max_angle,
           st.max_surface_err, st.max_fcl_excess);
    assert_true(st.hits > st.trials / 3);  /* the sampler really tests contacts */
    assert_true(st.misses > 0);
}

/* FCL's primitive specialisations for these pairs are closed forms too, so the two agree to
   rounding: 1e-9 m in depth and 1e-6 rad in normal are far above double rounding on 10 cm shapes
   and far below anything physical. */
static const oracle_tol exact_tol = {1e-9, 1e-6, 1e-9, 1e-9, false};

static void test_sphere_sphere_vs_fcl(void **state)
{
    (void)state;
    report("sphere-sphere", run_oracle(TS_SPHERE, TS_SPHERE, 1000, 1, exact_tol));
}

static void test_sphere_halfspace_vs_fcl(void **state)
{
    (void)state;
    report("sphere-halfspace", run_oracle(TS_SPHERE, TS_HALFSPACE, 1000, 2, exact_tol));
}

static void test_sphere_box_vs_fcl(void **state)
{
    (void)state;
    report("sphere-box", run_oracle(TS_SPHERE, TS_BOX, 1000, 3, exact_tol));
}

static void test_sphere_cylinder_vs_fcl(void **state)
{
    (void)state;
    report("sphere-cylinder", run_oracle(TS_SPHERE, TS_CYLINDER, 1000, 4, exact_tol));
}

static void test_sphere_triangle_vs_fcl(void **state)
{
    (void)state;
    report("sphere-triangle", run_oracle(TS_SPHERE, TS_TRIANGLE, 1000, 5, exact_tol));
}

static void test_box_halfspace_vs_fcl(void **state)
{
    (void)state;
    report("box-halfspace", run_oracle(TS_BOX, TS_HALFSPACE, 1000, 6, exact_tol));
}

static void test_cylinder_halfspace_vs_fcl(void **state)
{
    (void)state;
    report("cylinder-halfspace", run_oracle(TS_CYLINDER, TS_HALFSPACE, 1000, 7, exact_tol));
}

static void test_cylinder_box_vs_fcl(void **state)
{
    (void)state;
    /* FCL has no closed form for cylinder-box: libccd's MPR (tolerance 1e-6 m) gives the distance
       to a supporting plane found along the centre-to-centre ray, an upper bound on the true depth
       but not its minimum, and MPR's normal is that plane's. So: yes/no against FCL, our depth no
       more than FCL's (+1e-6 m) and no more than brute_depth's minimum (+1e-9 m), and exactly the
       overlap along our own normal; FCL's normal is reported, not compared. Surface residuals:
       1e-6 m allows the 1e-3 rad parallel test of an edge against a side line. Depth: 1e-8 m, the
       1-D searches stop at ~1e-9 rad, and at a kink the overlap changes linearly with the angle,
       with a lever arm of up to ~0.3 m. */
    oracle_tol tol = {1e-8, 0, 1e-6, 1e-6, true};
    report("cylinder-box", run_oracle(TS_CYLINDER, TS_BOX, 1000, 8, tol));
}


/* ---- line and face contacts, where FCL gives one point ------------------------------------- */

static td_pose axis_pose(td_vec3 p, td_vec3 axis_from_z, double angle)
{
    return pose(p, quat_from_axis_angle(axis_from_z, angle));
}

static int by_feature(const void *x, const void *y)
{
    const td_manifold_point *a = x, *b = y;
    return a->feature < b->feature ? -1 : a->feature > b->feature;
}

static void test_box_resting_on_plane_gives_four_corners(void **state)
{
    (void)state;
    td_vec3 half = v3(0.2, 0.1, 0.05);
    td_pose box = pose(v3(0.3, -0.2, 0.05 - 1e-4), quat_identity());  /* 0.1 mm into z = 0 */
    td_manifold_point mp[4];
    int n = box_halfspace_manifold(box, half, v3(0, 0, 1), 0.0, mp);
    assert_int_equal(n, 4);
    qsort(mp, 4, sizeof mp[0], by_feature);
    for (int i = 0; i < 4; ++i) {
        assert_int_equal(mp[i].feature, (uint32_t)i);  /* bottom vertices: bit 2 (z) clear */
        assert_close(mp[i].depth, 1e-4, 1e-9, 0);
        assert_close(mp[i].point.z, -0.5e-4, 1e-9, 0);
        assert_close(mp[i].normal.z, -1.0, 0, 1e-15);
    }
    /* FCL reports one of them */
    td_fcl_object *fb = fcl_bridge_box(half), *fh = fcl_bridge_halfspace(v3(0, 0, 1), 0.0);
    fcl_bridge_set_pose(fb, box);
    fcl_bridge_set_pose(fh, pose_identity());
    td_fcl_contact fc[8];
    assert_int_equal(fcl_bridge_collide(fb, fh, 8, fc), 1);
    fcl_bridge_destroy(fb);
    fcl_bridge_destroy(fh);
}

static void test_cylinder_lying_and_standing_on_plane(void **state)
{
    (void)state;
    double r = 0.05, hl = 0.1, d = 2e-4;
    /* lying: axis along y; the contact line x = 0.1, z = 0 from y = -hl to hl */
    td_pose lying = axis_pose(v3(0.1, 0, r - d), v3(1, 0, 0), TD_PI / 2);
    td_manifold_point mp[4];
    int n = cylinder_halfspace_manifold(lying, r, hl, v3(0, 0, 1), 0.0, mp);
    assert_int_equal(n, 2);
    for (int i = 0; i < 2; ++i) {
        assert_close(mp[i].depth, d, 1e-9, 0);
        assert_close(mp[i].point.x, 0.1, 0, 1e-12);
        assert_close(fabs(mp[i].point.y), hl, 0, 1e-12);
        assert_close(mp[i].point.z, -0.5 * d, 0, 1e-12);
    }
    assert_true(mp[0].point.y * mp[1].point.y < 0);  /* one at each end */
    td_fcl_object *fc_ = fcl_bridge_cylinder(r, hl), *fh = fcl_bridge_halfspace(v3(0, 0, 1), 0.0);
    fcl_bridge_set_pose(fc_, lying);
    fcl_bridge_set_pose(fh, pose_identity());
    td_fcl_contact fc[8];
    assert_int_equal(fcl_bridge_collide(fc_, fh, 8, fc), 1);  /* SPEC 2.2: FCL gives one point */
    /* standing on its -z cap: four rim points at one depth */
    td_pose standing = pose(v3(0, 0, hl - d), quat_identity());
    n = cylinder_halfspace_manifold(standing, r, hl, v3(0, 0, 1), 0.0, mp);
    assert_int_equal(n, 4);
    for (int i = 0; i < 4; ++i) {
        assert_close(mp[i].depth, d, 1e-9, 0);
        assert_close(hypot(mp[i].point.x, mp[i].point.y), r, 0, 1e-12);
        assert_true(mp[i].feature >= 4);  /* cap 1 (-z) */
    }
    /* rolling about its axis keeps the deepest point's feature (history follows it) */
    uint32_t f0 = 0;
    for (int k = 0; k < 50; ++k) {
        td_pose p = pose(v3(0.1 + 0.001 * k, 0, r - d), quat_mul(quat_from_axis_angle(v3(1, 0, 0), TD_PI / 2),
                                                                  quat_from_axis_angle(v3(0, 0, 1), 0.02 * k)));
        n = cylinder_halfspace_manifold(p, r, hl, v3(0, 0, 1), 0.0, mp);
        assert_int_equal(n, 2);
        qsort(mp, 2, sizeof mp[0], by_feature);
        if (k == 0) f0 = mp[0].feature;
        assert_int_equal(mp[0].feature, f0);
    }
    fcl_bridge_destroy(fc_);
    fcl_bridge_destroy(fh);
}

static void test_roller_on_plate_line_contact(void **state)
{
    (void)state;
    /* a plate 0.4 x 0.2 x 0.02 m; a roller r = 0.05 along x, 0.1 mm into the top face */
    td_vec3 half = v3(0.2, 0.1, 0.01);
    td_pose plate = pose_identity();
    double r = 0.05, hl = 0.08, d = 1e-4;
    td_pose roller = axis_pose(v3(0.05, 0.02, 0.01 + r - d), v3(0, 1, 0), TD_PI / 2);
    td_manifold_point mp[4];
    int n = cylinder_box_manifold(roller, r, hl, plate, half, mp);
    assert_int_equal(n, 2);
    qsort(mp, 2, sizeof mp[0], by_feature);
    for (int i = 0; i < 2; ++i) {
        assert_close(mp[i].depth, d, 1e-9, 0);
        assert_close(mp[i].normal.z, -1.0, 0, 1e-12);  /* from the roller into the plate */
        assert_close(mp[i].point.y, 0.02, 0, 1e-12);
        assert_close(mp[i].point.z, 0.01 - 0.5 * d, 0, 1e-12);
    }
    assert_close(fabs(mp[0].point.x - mp[1].point.x), 2 * hl, 0, 1e-12);  /* the roller's ends */
    /* past the plate's end at x = 0.2: the line is clipped there */
    roller.p.x = 0.18;
    n = cylinder_box_manifold(roller, r, hl, plate, half, mp);
    assert_int_equal(n, 2);
    double xmax = fmax(mp[0].point.x, mp[1].point.x), xmin = fmin(mp[0].point.x, mp[1].point.x);
    assert_close(xmax, 0.2, 0, 1e-12);
    assert_close(xmin, 0.18 - hl, 0, 1e-12);
    /* tilted by th about y, the bottom line's ends sit at depths d +- hl sin(th) - r (1 - cos(th)):
       two points at 0.5 mrad, one (the other end lifts off) at 2 mrad */
    roller.p.x = 0.05;
    double th[2] = {5e-4, 2e-3};
    for (int k = 0; k < 2; ++k) {
        roller.q = quat_mul(quat_from_axis_angle(v3(0, 1, 0), th[k]), quat_from_axis_angle(v3(0, 1, 0), TD_PI / 2));
        n = cylinder_box_manifold(roller, r, hl, plate, half, mp);
        assert_int_equal(n, k == 0 ? 2 : 1);
        double dmax = 0, dmin = INFINITY;
        for (int i = 0; i < n; ++i) dmax = fmax(dmax, mp[i].depth), dmin = fmin(dmin, mp[i].depth);
        assert_close(dmax, d + hl * sin(th[k]) - r * (1 - cos(th[k])), 0, 1e-12);
        if (k == 0) assert_close(dmin, d - hl * sin(th[k]) - r * (1 - cos(th[k])), 0, 1e-12);
    }
    /* FCL: one point for the line contact (SPEC 2.2) */
    roller.q = quat_from_axis_angle(v3(0, 1, 0), TD_PI / 2);
    td_fcl_object *fr = fcl_bridge_cylinder(r, hl), *fp = fcl_bridge_box(half);
    fcl_bridge_set_pose(fr, roller);
    fcl_bridge_set_pose(fp, plate);
    td_fcl_contact fc[8];
    assert_int_equal(fcl_bridge_collide(fr, fp, 8, fc), 1);
    assert_close(fc[0].depth, d, 0, 1e-6);
    fcl_bridge_destroy(fr);
    fcl_bridge_destroy(fp);
}

static void test_roller_on_plate_edge_and_cap_on_face(void **state)
{
    (void)state;
    td_vec3 half = v3(0.2, 0.1, 0.01);
    double r = 0.05, hl = 0.08, d = 1e-4;
    /* roller along x, over the plate's long edge y = 0.1, z = 0.01: the normal is radial through
       the edge, at 45 degrees here (found by the 1-D search, whose overlap is flat to second order
       at this minimum: the direction to ~1e-6 rad, the depth to rounding) */
    double c = (r - d) / sqrt(2.0);
    td_pose roller = axis_pose(v3(0.0, 0.1 + c, 0.01 + c), v3(0, 1, 0), TD_PI / 2);
    td_manifold_point mp[4];
    int n = cylinder_box_manifold(roller, r, hl, pose_identity(), half, mp);
    assert_int_equal(n, 2);
    for (int i = 0; i < 2; ++i) {
        assert_close(mp[i].depth, d, 1e-9, 0);
        assert_close(mp[i].normal.y, -sqrt(0.5), 0, 1e-6);
        assert_close(mp[i].normal.z, -sqrt(0.5), 0, 1e-6);
    }
    assert_close(fabs(mp[0].point.x - mp[1].point.x), 2 * hl, 0, 1e-9);
    /* standing on its end cap in the middle of the face: four rim points */
    td_pose standing = pose(v3(0.03, -0.02, 0.01 + hl - d), quat_identity());
    n = cylinder_box_manifold(standing, r, hl, pose_identity(), half, mp);
    assert_int_equal(n, 4);
    for (int i = 0; i < 4; ++i) {
        assert_close(mp[i].depth, d, 1e-9, 0);
        assert_close(hypot(mp[i].point.x - 0.03, mp[i].point.y + 0.02), r, 0, 1e-9);
    }
    /* tilted by 5 mrad about (1, 1, 0) (inside the 0.02 rad face tolerance): the deepest point is the rim
       point at 45 degrees between the fixed ones, at d - hl (1 - cos th) + r sin th */
    double th = 5e-3;
    standing.q = quat_from_axis_angle(v3(1, 1, 0), th);
    n = cylinder_box_manifold(standing, r, hl, pose_identity(), half, mp);
    assert_true(n >= 1);
    double dmax = 0;
    for (int i = 0; i < n; ++i) dmax = fmax(dmax, mp[i].depth);
    assert_close(dmax, d - hl * (1 - cos(th)) + r * sin(th), 0, 1e-12);
}

/* A long tube lying on a plate's edge, its axis along the edge, the normal radial through the edge
   and within the 0.02 rad face tolerance of the face's (the weeder's shoes rolling over the
   exciter tube, g8 at 2.86 s; docs/integrator.md session 11). Closed form: the edge is the
   contact line, pressed to d = R - (distance from the axis to the edge) along its whole length,
   so two points at the edge's ends, each at depth d, whatever skew of rounding's order the tube
   has about the face normal. The lifted side line lies on the face's boundary there, and
   clipping it at the boundary kept both ends, one end (half the force and a moment of half of
   it times the plate's half width) or neither, by the sign of a sub-nanometre skew. Checked
   over a sweep of skews and tilts and a plate turned like a shoe on the tube: the sum of depths
   (the force over the stiffness) and their moment about the plate's centre line. */
static void test_tube_along_a_plate_edge_is_continuous(void **state)
{
    (void)state;
    td_vec3 half = v3(0.036, 0.075, 0.00925);  /* a weeder shoe plate: pitch, width, thickness */
    double R = 0.045, hl = 0.6, d = 2e-4;     /* the exciter tube, 0.2 mm into the edge */
    double alphas[3] = {0.004, 0.01, 0.017};   /* the normal's angle off the face's, < 0.02 rad */
    double skews[9] = {-1e-6, -1e-9, -1e-12, -1e-15, 0.0, 1e-15, 1e-12, 1e-9, 1e-6};
    double tilts[2] = {0.0, 0.5};              /* the plate turned about its width, as on the tube */
    int checked = 0;
    for (int it = 0; it < 2; ++it)
        for (int ia = 0; ia < 3; ++ia)
            for (int is = 0; is < 9; ++is) {
                /* box frame: the edge x = -hx, z = -hz along y; the tube below and outside it */
                double a = alphas[ia];
                td_vec3 u = v3(sin(a), 0.0, cos(a));  /* from the tube's axis to the edge: the normal */
                td_vec3 edge = v3(-half.x, 0.0, -half.z);
                td_vec3 c = v3_madd(edge, u, -(R - d));
                td_quat tube_q = quat_mul(quat_from_axis_angle(v3(0, 0, 1), skews[is]),
                                          quat_from_axis_angle(v3(1, 0, 0), TD_PI / 2));  /* axis along y */
                td_pose plate = pose(v3(1.1, 0.32, 0.08), quat_from_axis_angle(v3(0, 1, 0), tilts[it]));
                td_pose tube = pose(pose_apply(plate, c), quat_mul(plate.q, tube_q));
                td_manifold_point mp[4];
                int n = cylinder_box_manifold(tube, R, hl, plate, half, mp);
                assert_int_equal(n, 2);
                double sum = 0.0, moment = 0.0;
                for (int i = 0; i < n; ++i) {
                    td_vec3 local = pose_apply_inv(plate, mp[i].point);
                    sum += mp[i].depth;
                    moment += mp[i].depth * local.y;
                    assert_close(fabs(local.y), half.y, 0, 1e-9);  /* at the edge's ends */
                    assert_close(local.x, -half.x, 0, d);  /* the midpoint, depth / 2 along n */
                }
                /* a skew psi moves the edge's ends across the axis by psi hy, which changes their
                   depths by up to psi hy sin(alpha) each; the normal's 1-D search leaves ~1e-11 m */
                assert_close(sum, 2.0 * d, 0, 1e-9 + 4.0 * fabs(skews[is]) * half.y * sin(a));
                assert_close(moment, 0.0, 0, 1e-9 * half.y);
                ++checked;
            }
    assert_int_equal(checked, 54);
}

/* The pruned and the full cylinder-box search for a cylinder at (p, q) in the frame of one turned
   box: the point counts must agree; returns the count, with *same whether every field of every
   point agrees bit for bit and *depth_gap the largest difference in depth. */
static int pruned_vs_full(td_vec3 p, td_quat q, double R, double hl, td_vec3 half, bool *same, double *depth_gap)
{
    td_pose box = pose(v3(0.3, -0.2, 0.1), quat_from_axis_angle(v3(0.6, 0, 0.8), 0.3));
    td_pose cyl = pose(pose_apply(box, p), quat_mul(box.q, q));
    td_manifold_point a[TD_MANIFOLD_MAX], b[TD_MANIFOLD_MAX];
    int na = cylinder_box_manifold(cyl, R, hl, box, half, a);
    int nb = cylinder_box_manifold_unpruned(cyl, R, hl, box, half, b);
    assert_int_equal(na, nb);
    *same = true, *depth_gap = 0.0;
    for (int m = 0; m < na; ++m) {
        *depth_gap = fmax(*depth_gap, fabs(a[m].depth - b[m].depth));
        *same = *same && a[m].depth == b[m].depth && a[m].feature == b[m].feature &&
                memcmp(&a[m].point, &b[m].point, sizeof a[m].point) == 0 &&
                memcmp(&a[m].normal, &b[m].normal, sizeof a[m].normal) == 0;
    }
    return na;
}

/* The 1-D searches of the cylinder-box normal are skipped where a lower bound of the overlap over
   their brackets shows they cannot win (kernels/manifold_cylinder_box.c, cb_bracket_bound): the
   result must be the full search's, to the bound's margin of 1e-14 of the shapes' size in depth,
   over random poses and over the aligned ones where the skip happens (rollers and tubes on plates:
   axes along a box axis, turned by 0 ... 0.05 rad). */
static void test_cylinder_box_pruned_search_is_exact(void **state)
{
    (void)state;
    td_rng rng = td_rng_seed(2024);
    const double turns[6] = {0.0, 1e-12, 1e-9, 1e-6, 1e-3, 0.05};
    const td_vec3 axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    int compared = 0, contacts = 0, identical = 0;
    for (int i = 0; i < 6000; ++i) {
        double R = td_rng_uniform(&rng, 0.02, 0.1), hl = td_rng_uniform(&rng, 0.02, 0.6);
        td_vec3 half = v3(td_rng_uniform(&rng, 0.005, 0.1), td_rng_uniform(&rng, 0.005, 0.1), td_rng_uniform(&rng, 0.005, 0.1));
        td_quat q;
        if (i < 1000) {
            q = random_quat(&rng);
        } else {
            /* the cylinder's z axis along box axis k, turned a little about a random axis */
            int k = (i / 7) % 3;
            td_quat along = k == 2 ? quat_identity() : quat_from_axis_angle(k == 0 ? axes[1] : axes[0], k == 0 ? TD_PI / 2 : -TD_PI / 2);
            q = quat_mul(quat_from_axis_angle(random_unit(&rng), turns[i % 6]), along);
        }
        td_vec3 p = v3(td_rng_uniform(&rng, -0.15, 0.15), td_rng_uniform(&rng, -0.15, 0.15), td_rng_uniform(&rng, -0.15, 0.15));
        bool same;
        double gap;
        int na = pruned_vs_full(p, q, R, hl, half, &same, &gap);
        ++compared;
        if (na == 0) continue;
        ++contacts;
        double margin = 1e-14 * (R + hl + half.x + half.y + half.z);
        assert_true(gap <= 2.0 * margin);
        identical += same;
    }
    print_message("  cylinder-box pruned against full search: %d poses, %d in contact, %d identical to the bit\n",
                  compared, contacts, identical);
    assert_true(contacts > 3000);
}

/* The circles are not searched where the candidates' winner is a face normal certified to be the
   least overlap (cb_face_is_minimum): rollers resting on plates as on a track (0 ... 2 mm deep,
   above and below the plate), axes along the plate's y turned by 0 ... 1e-3 rad, anywhere over the
   face and up to 30 % past its edges, where the certificate must refuse. The result must be the
   full search's to the bit, every field of every point. (Taking every face-normal winner without
   the certificate fails this test; with it, some 5600 of the contacts skip the circles.) */
static void test_cylinder_box_face_certificate_is_exact(void **state)
{
    (void)state;
    td_rng rng = td_rng_seed(77);
    const double turns[5] = {0.0, 1e-9, 1e-6, 1e-4, 1e-3};
    const td_quat along_y = quat_from_axis_angle(v3(1, 0, 0), -TD_PI / 2);
    int contacts = 0, identical = 0;
    for (int i = 0; i < 20000; ++i) {
        double R = td_rng_uniform(&rng, 0.02, 0.08), hl = td_rng_uniform(&rng, 0.01, 0.08);
        td_vec3 half = v3(td_rng_uniform(&rng, 0.01, 0.06), td_rng_uniform(&rng, 0.02, 0.1), td_rng_uniform(&rng, 0.003, 0.01));
        double depth = td_rng_uniform(&rng, 0.0, 0.002);
        td_vec3 p = v3(td_rng_uniform(&rng, -1.3, 1.3) * half.x, td_rng_uniform(&rng, -1.3, 1.3) * half.y, half.z + R - depth);
        if (i & 1) p.z = -p.z;
        td_quat q = quat_mul(quat_from_axis_angle(random_unit(&rng), turns[i % 5]), along_y);
        bool same;
        double gap;
        if (pruned_vs_full(p, q, R, hl, half, &same, &gap) == 0) continue;
        ++contacts;
        identical += same;
    }
    print_message("  cylinder-box face certificate: %d rollers on plates in contact, %d identical to the full search\n",
                  contacts, identical);
    assert_true(contacts > 10000);
    assert_int_equal(identical, contacts);
}

/* box_box_apart lets collide skip FCL for box pairs: where it says apart FCL must find no contact
   of positive depth, and a gap FCL measures (more than its own accuracy) must be found. Random
   poses, and a track's neighbouring plates (same attitude, a small turn, a gap of -2 ... 2 mm). */
static void test_box_box_apart_agrees_with_fcl(void **state)
{
    (void)state;
    td_rng rng = td_rng_seed(77);
    int apart = 0, touching = 0;
    for (int i = 0; i < 4000; ++i) {
        td_vec3 ha = v3(td_rng_uniform(&rng, 0.005, 0.1), td_rng_uniform(&rng, 0.005, 0.1), td_rng_uniform(&rng, 0.005, 0.1));
        td_vec3 hb = v3(td_rng_uniform(&rng, 0.005, 0.1), td_rng_uniform(&rng, 0.005, 0.1), td_rng_uniform(&rng, 0.005, 0.1));
        td_pose a = pose(v3(0.3, -0.2, 0.1), quat_from_axis_angle(v3(0.6, 0, 0.8), 0.3)), b;
        if (i < 2000) {
            td_vec3 p = v3(td_rng_uniform(&rng, -0.25, 0.25), td_rng_uniform(&rng, -0.25, 0.25), td_rng_uniform(&rng, -0.25, 0.25));
            b = pose(pose_apply(a, p), quat_mul(a.q, random_quat(&rng)));
        } else {
            hb = ha;
            double gap = td_rng_uniform(&rng, -0.002, 0.002);
            td_vec3 p = v3(2.0 * ha.x + gap, td_rng_uniform(&rng, -1e-3, 1e-3), td_rng_uniform(&rng, -1e-3, 1e-3));
            double turn = (i % 4) == 0 ? 0.0 : td_rng_uniform(&rng, -0.1, 0.1);
            b = pose(pose_apply(a, p), quat_mul(a.q, quat_from_axis_angle(v3(0, 1, 0), turn)));
        }
        td_fcl_object *fa = fcl_bridge_box(ha), *fb = fcl_bridge_box(hb);
        fcl_bridge_set_pose(fa, a);
        fcl_bridge_set_pose(fb, b);
        bool is_apart = box_box_apart(a, ha, b, hb);
        td_fcl_contact fc[8];
        int n = fcl_bridge_collide(fa, fb, 8, fc);
        bool deep = false;
        for (int k = 0; k < n; ++k) deep = deep || fc[k].depth > 0.0;
        if (is_apart) {
            ++apart;
            assert_false(deep);
            assert_false(fcl_bridge_intersect(fa, fb));
        } else {
            ++touching;
            td_vec3 pa, pb;
            double d = fcl_bridge_intersect(fa, fb) ? 0.0 : fcl_bridge_distance(fa, fb, &pa, &pb);
            assert_true(d <= 1e-6);  /* a measurable gap is always found */
        }
        fcl_bridge_destroy(fa);
        fcl_bridge_destroy(fb);
    }
    print_message("  box-box separating axes: %d apart, %d not apart\n", apart, touching);
    assert_true(apart > 1000 && touching > 1000);
}

static void test_sphere_triangle_regions(void **state)
{
    (void)state;
    td_vec3 a = v3(0, 0, 0), b = v3(1, 0, 0), c = v3(0, 1, 0);
    td_manifold_point mp[1];
    td_triangle_region reg;
    assert_int_equal(sphere_triangle_manifold(v3(0.2, 0.2, 0.05), 0.1, a, b, c, mp, &reg), 1);
    assert_int_equal(reg, TD_TRI_FACE);
    assert_close(mp[0].depth, 0.05, 1e-12, 0);
    assert_int_equal(sphere_triangle_manifold(v3(0.5, -0.05, 0.0), 0.1, a, b, c, mp, &reg), 1);
    assert_int_equal(reg, TD_TRI_EDGE_AB);
    assert_int_equal(sphere_triangle_manifold(v3(0.6, 0.6, 0.0), 0.2, a, b, c, mp, &reg), 1);
    assert_int_equal(reg, TD_TRI_EDGE_BC);
    assert_int_equal(sphere_triangle_manifold(v3(-0.05, 0.5, 0.0), 0.1, a, b, c, mp, &reg), 1);
    assert_int_equal(reg, TD_TRI_EDGE_CA);
    assert_int_equal(sphere_triangle_manifold(v3(-0.05, -0.05, 0.0), 0.1, a, b, c, mp, &reg), 1);
    assert_int_equal(reg, TD_TRI_VERTEX_A);
    assert_int_equal(sphere_triangle_manifold(v3(1.05, -0.01, 0.0), 0.1, a, b, c, mp, &reg), 1);
    assert_int_equal(reg, TD_TRI_VERTEX_B);
    assert_int_equal(sphere_triangle_manifold(v3(-0.01, 1.05, 0.0), 0.1, a, b, c, mp, &reg), 1);
    assert_int_equal(reg, TD_TRI_VERTEX_C);
    assert_int_equal(sphere_triangle_manifold(v3(0.2, 0.2, 0.5), 0.1, a, b, c, mp, &reg), 0);
}

/* Cost of one box-cylinder query (informational, not asserted: benchmarks are commands). */
static void test_cylinder_box_cost(void **state)
{
    (void)state;
    td_rng rng = td_rng_seed(99);
    enum { N = 20000 };
    static td_pose pc[N];
    for (int i = 0; i < N; ++i)
        pc[i] = pose(v3(td_rng_uniform(&rng, -0.12, 0.12), td_rng_uniform(&rng, -0.12, 0.12), td_rng_uniform(&rng, -0.12, 0.12)),
                     random_quat(&rng));
    td_vec3 half = v3(0.08, 0.06, 0.04);
    td_fcl_object *fcy = fcl_bridge_cylinder(0.05, 0.07), *fbx = fcl_bridge_box(half);
    fcl_bridge_set_pose(fbx, pose_identity());
    td_fcl_contact fc[4];
    td_manifold_point mp[4];
    int hits_f = 0, hits_o = 0;
    double t0 = td_wall_time_test();
    for (int i = 0; i < N; ++i) {
        fcl_bridge_set_pose(fcy, pc[i]);
        hits_f += fcl_bridge_collide(fcy, fbx, 4, fc) > 0;
    }
    double t1 = td_wall_time_test();
    for (int i = 0; i < N; ++i) hits_o += cylinder_box_manifold(pc[i], 0.05, 0.07, pose_identity(), half, mp) > 0;
    double t2 = td_wall_time_test();
    printf("  cylinder-box cost over %d random poses (%d / %d in contact), CPU time: FCL collide %.2f us/call "
           "(set_pose included), fast path %.2f us/call\n",
           N, hits_f, hits_o, 1e6 * (t1 - t0) / N, 1e6 * (t2 - t1) / N);
    assert_true(abs(hits_f - hits_o) < N / 100);
    fcl_bridge_destroy(fcy);
    fcl_bridge_destroy(fbx);
}

/* ---- collide_find on a small world ---------------------------------------------------------- */

static td_body_id add_body(td_world *w, const char *name, td_body_kind kind, td_vec3 x)
{
    td_body_spec b = td_body_spec_default();
    snprintf(b.name, sizeof b.name, "%s", name);
    b.kind = kind;
    b.mass = kind == TD_BODY_DYNAMIC ? 1.0 : 0.0;
    b.inertia = m3_diag(v3(0.01, 0.01, 0.01));
    b.position = x;
    return world_add_body(w, &b);
}

static int add_shape(td_world *w, td_body_id b, td_shape_spec s, int material)
{
    s.material = material;
    return world_add_shape(w, b, &s).index;
}

static void test_collide_find_order_and_filters(void **state)
{
    (void)state;
    td_world_spec ws = td_world_spec_default();
    ws.dt = 1e-6;
    td_world *w = world_create(&ws);
    td_material_spec mat = {"steel", {7850.0, 2e9, 0.3}};
    int mi = world_add_material(w, &mat);
    td_hertz_params hp = {.restitution = 0.5, .friction = 0.3};
    td_contact_spec cs = {mi, mi, law_find("hertz_mindlin"), &hp};
    world_add_contact_law(w, &cs);
    /* 0: ground (fixed half-space z <= 0) */
    td_body_id ground = add_body(w, "ground", TD_BODY_FIXED, v3_zero());
    int s_ground = add_shape(w, ground, td_shape_spec_default(TD_SHAPE_HALFSPACE), mi);
    /* a fixed wall box sunk into the ground: both non-dynamic, never a contact */
    td_body_id wall = add_body(w, "wall", TD_BODY_FIXED, v3(2, 0, 0));
    td_shape_spec wb = td_shape_spec_default(TD_SHAPE_BOX);
    wb.u.box.half = v3(0.1, 0.1, 0.1);
    add_shape(w, wall, wb, mi);
    /* a dynamic block 1 mm into the ground, carrying a second box that overlaps it (one body:
       never a contact) */
    td_body_id block = add_body(w, "block", TD_BODY_DYNAMIC, v3(0, 0, 0.05 - 1e-3));
    td_shape_spec bb = td_shape_spec_default(TD_SHAPE_BOX);
    bb.u.box.half = v3(0.1, 0.08, 0.05);
    int s_block = add_shape(w, block, bb, mi);
    bb.local.p = v3(0.05, 0, 0.05);
    int s_top = add_shape(w, block, bb, mi);
    /* a sphere resting 0.5 mm into the upper box's top face (z = 0.049 + 0.05 + 0.05) */
    td_body_id ball = add_body(w, "ball", TD_BODY_DYNAMIC, v3(0.02, 0, 0.049 + 0.05 + 0.05 + 0.02 - 5e-4));
    td_shape_spec sp = td_shape_spec_default(TD_SHAPE_SPHERE);
    sp.u.sphere.radius = 0.02;
    int s_ball = add_shape(w, ball, sp, mi);
    /* a sphere in the ground whose mask leaves out the ground's category: filtered */
    td_body_id ghost = add_body(w, "ghost", TD_BODY_DYNAMIC, v3(1, 1, 0));
    sp.category = 2;
    sp.mask = ~1u;
    add_shape(w, ghost, sp, mi);
    /* a roller lying on the ground, axis along y */
    td_body_id roller = add_body(w, "roller", TD_BODY_DYNAMIC, v3(-1, 0, 0.03 - 2e-4));
    td_shape_spec cy = td_shape_spec_default(TD_SHAPE_CYLINDER);
    cy.u.cylinder.radius = 0.03;
    cy.u.cylinder.half_length = 0.1;
    cy.local.q = quat_from_axis_angle(v3(1, 0, 0), TD_PI / 2);
    int s_roller = add_shape(w, roller, cy, mi);
    td_error err;
    td_error_clear(&err);
    w->spec.dt = 1e-6;
    td_status st = world_finalize(w, &err);
    if (st != TD_OK) fail_msg("finalize: %s", err.msg);
    assert_non_null(w->collide);
    td_contact_point *pts = NULL;
    int cap = 0;
    int n = collide_find(w->collide, w, &pts, &cap);
    /* ground-block: 4 corners; ground-roller: 2 ends; upper box-ball: 1 */
    assert_int_equal(n, 4 + 2 + 1);
    for (int i = 0; i < n; ++i) {
        assert_true(pts[i].shape_a < pts[i].shape_b);
        if (i > 0) {
            const td_contact_point *p = &pts[i - 1], *q = &pts[i];
            assert_true(p->shape_a < q->shape_a || (p->shape_a == q->shape_a && (p->shape_b < q->shape_b ||
                                                    (p->shape_b == q->shape_b && p->feature < q->feature))));
        }
        assert_true(pts[i].depth > 0.0);
    }
    for (int i = 0; i < 4; ++i) {  /* the ground (a) pushes the block (b) up: normal +z from a into b */
        assert_int_equal(pts[i].shape_a, s_ground);
        assert_int_equal(pts[i].shape_b, s_block);
        assert_close(pts[i].normal.z, 1.0, 0, 1e-12);
        assert_close(pts[i].depth, 1e-3, 1e-9, 0);
    }
    for (int i = 4; i < 6; ++i) {
        assert_int_equal(pts[i].shape_a, s_ground);
        assert_int_equal(pts[i].shape_b, s_roller);
        assert_close(pts[i].depth, 2e-4, 1e-9, 0);
        assert_close(fabs(pts[i].point.y), 0.1, 0, 1e-12);
    }
    assert_int_equal(pts[6].shape_a, s_top);
    assert_int_equal(pts[6].shape_b, s_ball);
    assert_close(pts[6].normal.z, 1.0, 0, 1e-12);  /* from the block up into the ball */
    assert_close(pts[6].depth, 5e-4, 1e-9, 0);
    /* a second call at the same poses gives the same points, bit for bit */
    td_contact_point *again = NULL;
    int cap2 = 0;
    assert_int_equal(collide_find(w->collide, w, &again, &cap2), n);
    assert_memory_equal(again, pts, (size_t)n * sizeof *pts);
    td_free(again);
    td_free(pts);
    world_destroy(w);
}

/* ---- the bridge's other queries ------------------------------------------------------------- */

static void test_bridge_distance_and_convex(void **state)
{
    (void)state;
    /* two spheres 0.3 m apart centre to centre: 0.3 - 0.05 - 0.1 = 0.15 m between surfaces */
    td_fcl_object *a = fcl_bridge_sphere(0.05), *b = fcl_bridge_sphere(0.1);
    fcl_bridge_set_pose(a, pose(v3(0, 0, 0), quat_identity()));
    fcl_bridge_set_pose(b, pose(v3(0.3, 0, 0), quat_identity()));
    td_vec3 pa, pb;
    assert_close(fcl_bridge_distance(a, b, &pa, &pb), 0.15, 0, 1e-9);
    assert_close(pa.x, 0.05, 0, 1e-6);
    assert_close(pb.x, 0.2, 0, 1e-6);
    assert_int_equal(fcl_bridge_intersect(a, b), 0);
    fcl_bridge_destroy(a);
    fcl_bridge_destroy(b);
    /* a convex hull cube (with an inner point) 1 mm into a half-space, through shape.c's hull */
    td_vec3 pts[9];
    for (int i = 0; i < 8; ++i) pts[i] = v3((i & 1) ? 0.05 : -0.05, (i & 2) ? 0.05 : -0.05, (i & 4) ? 0.05 : -0.05);
    pts[8] = v3(0.01, 0.0, -0.01);
    td_shape_spec cs = td_shape_spec_default(TD_SHAPE_CONVEX);
    cs.u.convex.points = pts;
    cs.u.convex.count = 9;
    td_fcl_object *cube = shape_fcl_make(&cs, pts, NULL), *ground = fcl_bridge_halfspace(v3(0, 0, 1), 0.0);
    assert_non_null(cube);
    fcl_bridge_set_pose(cube, pose(v3(0, 0, 0.05 - 1e-3), quat_identity()));
    fcl_bridge_set_pose(ground, pose_identity());
    td_fcl_contact fc[8];
    int n = fcl_bridge_collide(cube, ground, 8, fc);
    assert_true(n >= 1);
    assert_close(fc[0].depth, 1e-3, 0, 1e-6);
    assert_close(fc[0].normal.z, -1.0, 0, 1e-6);  /* from the cube (o1) into the ground (o2) */
    fcl_bridge_destroy(cube);
    fcl_bridge_destroy(ground);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sphere_sphere_vs_fcl),
        cmocka_unit_test(test_sphere_halfspace_vs_fcl),
        cmocka_unit_test(test_sphere_box_vs_fcl),
        cmocka_unit_test(test_sphere_cylinder_vs_fcl),
        cmocka_unit_test(test_sphere_triangle_vs_fcl),
        cmocka_unit_test(test_box_halfspace_vs_fcl),
        cmocka_unit_test(test_cylinder_halfspace_vs_fcl),
        cmocka_unit_test(test_cylinder_box_vs_fcl),
        cmocka_unit_test(test_box_resting_on_plane_gives_four_corners),
        cmocka_unit_test(test_cylinder_lying_and_standing_on_plane),
        cmocka_unit_test(test_roller_on_plate_line_contact),
        cmocka_unit_test(test_roller_on_plate_edge_and_cap_on_face),
        cmocka_unit_test(test_sphere_triangle_regions),
        cmocka_unit_test(test_tube_along_a_plate_edge_is_continuous),
        cmocka_unit_test(test_cylinder_box_pruned_search_is_exact),
        cmocka_unit_test(test_cylinder_box_face_certificate_is_exact),
        cmocka_unit_test(test_box_box_apart_agrees_with_fcl),
        cmocka_unit_test(test_cylinder_box_cost),
        cmocka_unit_test(test_collide_find_order_and_filters),
        cmocka_unit_test(test_bridge_distance_and_convex),
    };
    if (getenv("TD_TEST_FILTER")) cmocka_set_test_filter(getenv("TD_TEST_FILTER"));  /* one test, by name */
    return cmocka_run_group_tests_name("collide", tests, NULL, NULL);
}

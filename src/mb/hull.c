/* src/mb/hull.c: incremental 3-D convex hull (the textbook algorithm: start from a tetrahedron, add
 * one point at a time, remove the faces it sees and close the hole with a fan from the horizon).
 *
 * O(n * faces) time: convex shapes in trackdem are hand-written lugs and teeth of tens of points,
 * hulled once at finalize, so the simple algorithm beats a Quickhull's bookkeeping. A point is
 * "outside" a face only beyond a tolerance of 1e-9 of the point set's extent, so coplanar points
 * (the four corners of a box face) give a triangulated face rather than slivers.
 */
#include "hull.h"

#include "core/core.h"

typedef struct hull_face {
    int32_t v[3];
    td_vec3 n;    /* unit outward normal */
    double d;     /* plane offset: n.x = d on the face */
    bool is_dead;
} hull_face;

static bool hull_face_make(const td_vec3 *p, int32_t a, int32_t b, int32_t c, hull_face *f)
{
    td_vec3 n = v3_cross(v3_sub(p[b], p[a]), v3_sub(p[c], p[a]));
    double l = v3_len(n);
    f->v[0] = a;
    f->v[1] = b;
    f->v[2] = c;
    f->n = l > 0.0 ? v3_scale(n, 1.0 / l) : v3_zero();
    f->d = v3_dot(f->n, p[a]);
    f->is_dead = false;
    return l > 0.0;
}

/* Does a live face other than the visible ones own the directed edge (u, v)? The horizon is the
   set of edges of visible faces whose twin (v, u) belongs to a face that stays. */
static bool edge_twin_visible(const hull_face *faces, int face_count, const bool *visible, int32_t u, int32_t v)
{
    for (int f = 0; f < face_count; ++f) {
        if (faces[f].is_dead || !visible[f]) continue;
        for (int k = 0; k < 3; ++k)
            if (faces[f].v[k] == v && faces[f].v[(k + 1) % 3] == u) return true;
    }
    return false;
}

int hull_build(const td_vec3 *p, int count, int32_t **triangles)
{
    *triangles = NULL;
    if (count < 4) return 0;
    /* 1. extent and tolerance */
    td_vec3 lo = p[0], hi = p[0];
    for (int i = 1; i < count; ++i) {
        lo = v3_min(lo, p[i]);
        hi = v3_max(hi, p[i]);
    }
    double eps = 1e-9 * v3_len(v3_sub(hi, lo));
    if (!(eps > 0.0)) return 0;
    /* 2. initial tetrahedron: extreme x, farthest from it, farthest from that line, from that plane */
    int i0 = 0, i1 = -1, i2 = -1, i3 = -1;
    for (int i = 1; i < count; ++i)
        if (p[i].x < p[i0].x) i0 = i;
    double best = 0.0;
    for (int i = 0; i < count; ++i) {
        double d = v3_len2(v3_sub(p[i], p[i0]));
        if (d > best) best = d, i1 = i;
    }
    if (i1 < 0) return 0;
    best = 0.0;
    td_vec3 e = v3_normalize(v3_sub(p[i1], p[i0]));
    for (int i = 0; i < count; ++i) {
        double d = v3_len(v3_cross(v3_sub(p[i], p[i0]), e));
        if (d > best) best = d, i2 = i;
    }
    if (i2 < 0 || best <= eps) return 0;
    hull_face base;
    hull_face_make(p, i0, i1, i2, &base);
    best = 0.0;
    for (int i = 0; i < count; ++i) {
        double d = fabs(v3_dot(base.n, p[i]) - base.d);
        if (d > best) best = d, i3 = i;
    }
    if (i3 < 0 || best <= eps) return 0;
    /* orient the base so that i3 is behind it */
    if (v3_dot(base.n, p[i3]) - base.d > 0.0) {
        int32_t t = i1;
        i1 = i2;
        i2 = t;
    }
    hull_face *faces = NULL;
    int face_count = 0, face_capacity = 0;
    bool *visible = NULL;
    int visible_capacity = 0;
    int32_t *horizon = NULL;
    int horizon_capacity = 0;
    TD_RESERVE(faces, face_capacity, 4);
    hull_face_make(p, i0, i1, i2, &faces[face_count++]);
    hull_face_make(p, i0, i3, i1, &faces[face_count++]);
    hull_face_make(p, i1, i3, i2, &faces[face_count++]);
    hull_face_make(p, i2, i3, i0, &faces[face_count++]);
    /* 3. add the other points one by one */
    for (int i = 0; i < count; ++i) {
        if (i == i0 || i == i1 || i == i2 || i == i3) continue;
        TD_RESERVE(visible, visible_capacity, face_count);
        int seen = 0;
        for (int f = 0; f < face_count; ++f) {
            visible[f] = !faces[f].is_dead && v3_dot(faces[f].n, p[i]) - faces[f].d > eps;
            seen += visible[f];
        }
        if (!seen) continue;  /* inside (or on) the hull */
        int horizon_count = 0;
        for (int f = 0; f < face_count; ++f) {
            if (!visible[f]) continue;
            for (int k = 0; k < 3; ++k) {
                int32_t u = faces[f].v[k], v = faces[f].v[(k + 1) % 3];
                if (edge_twin_visible(faces, face_count, visible, u, v)) continue;
                TD_RESERVE(horizon, horizon_capacity, 2 * horizon_count + 2);
                horizon[2 * horizon_count] = u;
                horizon[2 * horizon_count + 1] = v;
                horizon_count++;
            }
        }
        for (int f = 0; f < face_count; ++f)
            if (visible[f]) faces[f].is_dead = true;
        for (int h = 0; h < horizon_count; ++h) {
            TD_RESERVE(faces, face_capacity, face_count + 1);
            hull_face_make(p, horizon[2 * h], horizon[2 * h + 1], i, &faces[face_count++]);
        }
        /* compact now and then so that dead faces do not dominate the scans */
        if (face_count > 64) {
            int live = 0;
            for (int f = 0; f < face_count; ++f)
                if (!faces[f].is_dead) faces[live++] = faces[f];
            face_count = live;
        }
    }
    int live = 0;
    for (int f = 0; f < face_count; ++f) live += !faces[f].is_dead;
    int32_t *t = td_alloc((size_t)live * 3 * sizeof *t);
    int n = 0;
    for (int f = 0; f < face_count; ++f) {
        if (faces[f].is_dead) continue;
        for (int k = 0; k < 3; ++k) t[3 * n + k] = faces[f].v[k];
        n++;
    }
    td_free(faces);
    td_free(visible);
    td_free(horizon);
    *triangles = t;
    return n;
}

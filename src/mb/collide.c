/* src/mb/collide.c: contact points between the shapes of rigid bodies (SPEC 2.2, collide.h).
 *
 * Each call:
 *   1. world pose and tight world AABB of every shape (body pose * local pose; shape_aabb);
 *   2. broadphase: sweep and prune along x over every shape but half-spaces (their AABB is
 *      infinite), with the sorted order kept from the previous call so that an insertion sort
 *      costs little; each half-space is tested against the other shapes' AABBs directly; the
 *      filters (world_shapes_can_touch: not on one body, not both non-dynamic, category/mask)
 *      run before a pair is listed;
 *   3. the candidate pairs put in (shape_a, shape_b) order by a counting sort;
 *   4. narrowphase per pair through the pair table below, an analytic manifold from kernels/
 *      where there is one, FCL otherwise; pairs run on OpenMP threads, each into its own slot;
 *   5. the slots gathered in pair order, each pair's points in feature order.
 * FCL's own broadphase (a dynamic AABB tree) was used before: on the weeder it cost a third of
 * the stage, between its tree update, its looser AABBs (boxes of rotated boxes) and sorting its
 * pairs, for ~200 shapes of nearly constant x order, which is what sweep and prune is best at.
 *
 * Pair table: Box2D's s_registers (src/mb/contact.c) stores one order per kind pair and flips the
 * other: a row [A][B] with is_primary false means "call the [B][A] function with the shapes
 * swapped and turn the normals round". A new shape kind adds its rows; a missing fast path is
 * the FCL row.
 *
 * FCL rows (capsule, convex, box-box where the separating axes show no gap, and meshes against
 * anything but spheres and half-spaces): FCL's
 * point is not moved to the midway point, its features are the point's index in FCL's answer
 * (stable only while FCL returns the same count), and mesh-mesh depths are not physical (FCL
 * reports per-triangle overlaps). Sphere-mesh does not use FCL: FCL 0.7.0's sphere-triangle test
 * has the wrong depth sign and takes the last edge in reach rather than the nearest (fixed after
 * 0.7.0 upstream, FCL pull request 569), so spheres run our sphere_triangle_manifold over the
 * mesh's triangles, one point per distinct closest point (a shared edge counts once). FCL
 * objects get their poses serially before the threads start, and are only read by them.
 *
 * With an island being stepped (world->island_mask; implicit.c) only the pairs with a side in it
 * are tested, and only its shapes' poses are taken afresh: the other islands' bodies have not
 * moved since the call that last took theirs.
 *
 * Determinism: the sweep order is a function of the poses (ties by index), pairs are sorted,
 * every pair's result lands in its own slot whichever thread computes it, and the gather runs in
 * key order: 1 and 2 threads give the same bytes (tests/test_vehicle.c).
 */
#include "collide.h"

#include <stdlib.h>
#include <string.h>

#include "fcl_bridge.h"
#include "manifold.h"
#include "shape.h"
#include "world_internal.h"

enum { COLLIDE_FCL_MAX = 8 };  /* FCL contacts asked per pair (num_max_contacts) */
enum { COLLIDE_SLOT = 16 };    /* points kept per pair (a mesh pair's de-duplicated features) */
enum { COLLIDE_ISLAND_DIRECT = 8 };  /* an island of at most this many shapes skips the sweep */
/* pairs from which the narrowphase runs on threads: the weeder's 60-100 pairs (~36 us a pass) ran
   slower on two threads than on one (3.8 against 3.3 s of g5's first 3 s: the second core first
   fetches every shape's pose from the first), so a vehicle's pass stays on one */
enum { COLLIDE_PARALLEL_MIN = 128 };

struct td_collide {
    td_fcl_object **objects;   /* per shape; NULL when FCL refused the geometry */
    td_pose *poses;            /* world pose of each shape's local frame this step */
    td_vec3 *lo, *hi;          /* m  world AABB of each shape this step (not half-spaces) */
    int shape_count;
    int32_t *halfspaces;       /* shape indices of half-spaces */
    int halfspace_count;
    int32_t *order;            /* the other shapes, sorted by lo.x (kept between steps) */
    int order_count;
    int32_t *pairs;            /* broadphase scratch: 2 shape indices per candidate */
    int32_t *pairs_sorted;     /* the same, ordered by (a, b) */
    int32_t *bucket;           /* per shape + 1: counting-sort offsets by shape a */
    int pair_capacity;         /* in pairs */
    td_manifold_point *slots;  /* narrowphase output, COLLIDE_SLOT points per pair */
    int32_t *slot_count;       /* points found per pair */
    int slot_capacity;         /* in pairs */
    int64_t *fcl_stamp;        /* per shape: the call whose pose was last pushed to FCL */
    int64_t calls;
};

/* The narrowphase context: both shapes with their world poses and FCL objects. */
typedef struct collide_side {
    const td_shape *shape;
    const td_mesh *mesh;
    td_pose pose;
    const td_fcl_object *object;
} collide_side;

typedef int (*collide_fn)(const collide_side *a, const collide_side *b, td_manifold_point *out, int capacity);

/* ---- pair functions (argument order = the table row's kinds) -------------------------------- */

static void halfspace_world(const collide_side *h, td_vec3 *n, double *offset)
{
    *n = v3_normalize(quat_rotate(h->pose.q, h->shape->geom.u.halfspace.normal));
    *offset = h->shape->geom.u.halfspace.offset + v3_dot(*n, h->pose.p);
}

static int pair_sphere_sphere(const collide_side *a, const collide_side *b, td_manifold_point *out, int cap)
{
    (void)cap;
    return sphere_sphere_manifold(a->pose.p, a->shape->geom.u.sphere.radius, b->pose.p, b->shape->geom.u.sphere.radius,
                                  out);
}

static int pair_sphere_box(const collide_side *a, const collide_side *b, td_manifold_point *out, int cap)
{
    (void)cap;
    return sphere_box_manifold(a->pose.p, a->shape->geom.u.sphere.radius, b->pose, b->shape->geom.u.box.half, out);
}

static int pair_sphere_cylinder(const collide_side *a, const collide_side *b, td_manifold_point *out, int cap)
{
    (void)cap;
    return sphere_cylinder_manifold(a->pose.p, a->shape->geom.u.sphere.radius, b->pose, b->shape->geom.u.cylinder.radius,
                                    b->shape->geom.u.cylinder.half_length, out);
}

static int pair_sphere_halfspace(const collide_side *a, const collide_side *b, td_manifold_point *out, int cap)
{
    (void)cap;
    td_vec3 n;
    double off;
    halfspace_world(b, &n, &off);
    return sphere_halfspace_manifold(a->pose.p, a->shape->geom.u.sphere.radius, n, off, out);
}

static int pair_box_halfspace(const collide_side *a, const collide_side *b, td_manifold_point *out, int cap)
{
    (void)cap;
    td_vec3 n;
    double off;
    halfspace_world(b, &n, &off);
    return box_halfspace_manifold(a->pose, a->shape->geom.u.box.half, n, off, out);
}

static int pair_cylinder_halfspace(const collide_side *a, const collide_side *b, td_manifold_point *out, int cap)
{
    (void)cap;
    td_vec3 n;
    double off;
    halfspace_world(b, &n, &off);
    return cylinder_halfspace_manifold(a->pose, a->shape->geom.u.cylinder.radius, a->shape->geom.u.cylinder.half_length,
                                       n, off, out);
}

static int pair_cylinder_box(const collide_side *a, const collide_side *b, td_manifold_point *out, int cap)
{
    (void)cap;
    return cylinder_box_manifold(a->pose, a->shape->geom.u.cylinder.radius, a->shape->geom.u.cylinder.half_length,
                                 b->pose, b->shape->geom.u.box.half, out);
}

/* Sphere against every triangle of a mesh (in the mesh frame), one point per distinct closest
   point: a sphere on an edge shared by two triangles, or on a vertex, counts once. feature:
   8 * (first triangle index) + td_triangle_region. */
static int pair_sphere_mesh(const collide_side *a, const collide_side *b, td_manifold_point *out, int cap)
{
    const td_mesh *m = b->mesh;
    double r = a->shape->geom.u.sphere.radius;
    td_vec3 c = pose_apply_inv(b->pose, a->pose.p);
    int n = 0;
    for (int t = 0; t < m->triangle_count && n < cap; ++t) {
        td_vec3 p0 = m->vertices[m->triangles[3 * t]], p1 = m->vertices[m->triangles[3 * t + 1]],
                p2 = m->vertices[m->triangles[3 * t + 2]];
        td_manifold_point mp;
        if (!sphere_triangle_manifold(c, r, p0, p1, p2, &mp, NULL)) continue;
        bool is_seen = false;
        for (int k = 0; k < n && !is_seen; ++k)
            is_seen = v3_len2(v3_sub(out[k].point, mp.point)) <= 1e-24 + 1e-20 * r * r;
        if (is_seen) continue;
        mp.feature = 8u * (uint32_t)t + mp.feature;
        out[n++] = mp;
    }
    for (int k = 0; k < n; ++k) {  /* back to the world frame */
        out[k].point = pose_apply(b->pose, out[k].point);
        out[k].normal = quat_rotate(b->pose.q, out[k].normal);
    }
    return n;
}

/* Mesh against a half-space: its 4 deepest vertices below the plane (as box-halfspace); FCL
   would give one point per crossing triangle. feature: vertex index. */
static int pair_mesh_halfspace(const collide_side *a, const collide_side *b, td_manifold_point *out, int cap)
{
    td_vec3 n;
    double off;
    halfspace_world(b, &n, &off);
    const td_mesh *m = a->mesh;
    int count = 0;
    int max = cap < TD_MANIFOLD_MAX ? cap : TD_MANIFOLD_MAX;
    for (int v = 0; v < m->vertex_count; ++v) {
        td_vec3 x = pose_apply(a->pose, m->vertices[v]);
        double d = off - v3_dot(n, x);
        if (!(d > 0.0)) continue;
        int pos = count < max ? count++ : max;
        while (pos > 0 && out[pos - 1].depth < d) {  /* vertices come in index order: ties keep it */
            if (pos < max) out[pos] = out[pos - 1];
            pos--;
        }
        if (pos < max) out[pos] = (td_manifold_point){v3_madd(x, n, 0.5 * d), v3_neg(n), d, (uint32_t)v};
    }
    return count;
}

/* The general path: FCL's contacts as they come (see the file comment). */
static int pair_fcl(const collide_side *a, const collide_side *b, td_manifold_point *out, int cap)
{
    if (!a->object || !b->object) return 0;
    td_fcl_contact fc[COLLIDE_FCL_MAX];
    int n = fcl_bridge_collide(a->object, b->object, cap < COLLIDE_FCL_MAX ? cap : COLLIDE_FCL_MAX, fc);
    int m = 0;
    for (int i = 0; i < n; ++i) {
        if (!(fc[i].depth > 0.0)) continue;  /* touching only, or an FCL sign slip: no force */
        out[m++] = (td_manifold_point){fc[i].point, fc[i].normal, fc[i].depth, (uint32_t)i};
    }
    return m;
}

/* Box-box: FCL's points where the separating axes cannot show a gap (box_box_apart: most
   listed box pairs on a track are neighbouring shoes' parts that never touch; weeder g5 lists
   24 such pairs a call, and FCL's test cost them ~2.7 % of the run). */
static int pair_box_box(const collide_side *a, const collide_side *b, td_manifold_point *out, int cap)
{
    if (box_box_apart(a->pose, a->shape->geom.u.box.half, b->pose, b->shape->geom.u.box.half)) return 0;
    return pair_fcl(a, b, out, cap);
}

static int pair_none(const collide_side *a, const collide_side *b, td_manifold_point *out, int cap)
{
    (void)a, (void)b, (void)out, (void)cap;
    return 0;  /* two half-spaces: ground against ground */
}

/* ---- the pair table ------------------------------------------------------------------------- */

typedef struct collide_register {
    collide_fn fn;
    bool is_primary;  /* fn takes (row kind, column kind); false: call [col][row] swapped, flip normals */
} collide_register;

static collide_register s_registers[TD_SHAPE_COUNT][TD_SHAPE_COUNT];

static void add_type(collide_fn fn, td_shape_kind a, td_shape_kind b)
{
    s_registers[a][b] = (collide_register){fn, true};
    if (a != b) s_registers[b][a] = (collide_register){fn, false};
}

static void init_registers(void)
{
    if (s_registers[0][0].fn) return;
    for (int a = 0; a < TD_SHAPE_COUNT; ++a)
        for (int b = a; b < TD_SHAPE_COUNT; ++b) add_type(pair_fcl, (td_shape_kind)a, (td_shape_kind)b);
    add_type(pair_sphere_sphere, TD_SHAPE_SPHERE, TD_SHAPE_SPHERE);
    add_type(pair_sphere_box, TD_SHAPE_SPHERE, TD_SHAPE_BOX);
    add_type(pair_sphere_cylinder, TD_SHAPE_SPHERE, TD_SHAPE_CYLINDER);
    add_type(pair_sphere_halfspace, TD_SHAPE_SPHERE, TD_SHAPE_HALFSPACE);
    add_type(pair_sphere_mesh, TD_SHAPE_SPHERE, TD_SHAPE_MESH);
    add_type(pair_box_halfspace, TD_SHAPE_BOX, TD_SHAPE_HALFSPACE);
    add_type(pair_cylinder_halfspace, TD_SHAPE_CYLINDER, TD_SHAPE_HALFSPACE);
    add_type(pair_cylinder_box, TD_SHAPE_CYLINDER, TD_SHAPE_BOX);
    add_type(pair_mesh_halfspace, TD_SHAPE_MESH, TD_SHAPE_HALFSPACE);
    add_type(pair_box_box, TD_SHAPE_BOX, TD_SHAPE_BOX);
    add_type(pair_none, TD_SHAPE_HALFSPACE, TD_SHAPE_HALFSPACE);
}

/* ---- create / destroy ----------------------------------------------------------------------- */

static const td_mesh *shape_mesh(const td_world *w, const td_shape *s)
{
    return s->geom.kind == TD_SHAPE_MESH ? &w->meshes[s->geom.u.mesh.mesh.index] : NULL;
}

td_collide *collide_create(const td_world *world)
{
    init_registers();
    td_collide *c = td_calloc(1, sizeof *c);
    c->shape_count = world->shape_count;
    c->objects = td_calloc((size_t)(c->shape_count > 0 ? c->shape_count : 1), sizeof *c->objects);
    c->poses = td_calloc((size_t)(c->shape_count > 0 ? c->shape_count : 1), sizeof *c->poses);
    size_t n = (size_t)(c->shape_count > 0 ? c->shape_count : 1);
    c->halfspaces = td_calloc(n, sizeof *c->halfspaces);
    c->order = td_calloc(n, sizeof *c->order);
    c->lo = td_calloc(n, sizeof *c->lo);
    c->hi = td_calloc(n, sizeof *c->hi);
    c->bucket = td_calloc(n + 1, sizeof *c->bucket);
    c->fcl_stamp = td_calloc(n, sizeof *c->fcl_stamp);
    for (int i = 0; i < world->shape_count; ++i) {
        const td_shape *s = &world->shapes[i];
        c->objects[i] = shape_fcl_make(&s->geom, s->points, shape_mesh(world, s));
        c->fcl_stamp[i] = -1;
        if (s->geom.kind == TD_SHAPE_HALFSPACE) c->halfspaces[c->halfspace_count++] = i;
        else c->order[c->order_count++] = i;
    }
    return c;
}

void collide_destroy(td_collide *c)
{
    if (!c) return;
    for (int i = 0; i < c->shape_count; ++i) fcl_bridge_destroy(c->objects[i]);
    td_free(c->objects);
    td_free(c->poses);
    td_free(c->lo);
    td_free(c->hi);
    td_free(c->halfspaces);
    td_free(c->order);
    td_free(c->pairs);
    td_free(c->pairs_sorted);
    td_free(c->bucket);
    td_free(c->slots);
    td_free(c->slot_count);
    td_free(c->fcl_stamp);
    td_free(c);
}

/* ---- find ----------------------------------------------------------------------------------- */

/* Does the world AABB [lo, hi] reach into the half-space n.x <= offset? (its lowest corner) */
static bool aabb_below_plane(td_vec3 lo, td_vec3 hi, td_vec3 n, double offset)
{
    td_vec3 low = v3(n.x >= 0 ? lo.x : hi.x, n.y >= 0 ? lo.y : hi.y, n.z >= 0 ? lo.z : hi.z);
    return v3_dot(n, low) <= offset;
}

static void add_pair(td_collide *c, int *count, int32_t a, int32_t b)
{
    if (*count >= c->pair_capacity) {
        int cap = c->pair_capacity > 0 ? 2 * c->pair_capacity : 64;
        c->pairs = td_realloc(c->pairs, (size_t)cap * 2 * sizeof *c->pairs);
        c->pairs_sorted = td_realloc(c->pairs_sorted, (size_t)cap * 2 * sizeof *c->pairs_sorted);
        c->pair_capacity = cap;
    }
    c->pairs[2 * *count] = a < b ? a : b;
    c->pairs[2 * *count + 1] = a < b ? b : a;
    (*count)++;
}

/* Sweep and prune along x: the shapes stay sorted by lo.x between calls, so the insertion sort
   moves only the few that overtook a neighbour (near O(n) for a vehicle whose parts keep their
   order). Ties go by shape index, so the order is a function of the poses alone. */
static int broadphase_sweep(td_collide *c, const td_world *w)
{
    int32_t *o = c->order;
    for (int i = 1; i < c->order_count; ++i) {
        int32_t s = o[i];
        double x = c->lo[s].x;
        int j = i - 1;
        while (j >= 0 && (c->lo[o[j]].x > x || (c->lo[o[j]].x == x && o[j] > s))) {
            o[j + 1] = o[j];
            --j;
        }
        o[j + 1] = s;
    }
    int count = 0;
    for (int i = 0; i < c->order_count; ++i) {
        int32_t a = o[i];
        td_vec3 alo = c->lo[a], ahi = c->hi[a];
        for (int j = i + 1; j < c->order_count && c->lo[o[j]].x <= ahi.x; ++j) {
            int32_t b = o[j];
            if (c->lo[b].y > ahi.y || c->hi[b].y < alo.y || c->lo[b].z > ahi.z || c->hi[b].z < alo.z) continue;
            if (!world_shapes_can_touch(w, a, b)) continue;
            if (!world_body_in_island(w, w->shapes[a].body) && !world_body_in_island(w, w->shapes[b].body)) continue;
            add_pair(c, &count, a, b);
        }
    }
    return count;
}

/* The pairs of a small island's shapes with every other shape (and among themselves, each once),
   tested directly; the order array is left as it is (the next sweep's insertion sort takes in
   what moved). */
static int broadphase_island(td_collide *c, const td_world *w)
{
    int count = 0;
    for (int k = 0; k < c->order_count; ++k) {
        int32_t a = c->order[k];
        if (!world_body_in_island(w, w->shapes[a].body)) continue;
        td_vec3 alo = c->lo[a], ahi = c->hi[a];
        for (int j = 0; j < c->order_count; ++j) {
            int32_t b = c->order[j];
            if (b == a || (b < a && world_body_in_island(w, w->shapes[b].body))) continue;  /* each pair once */
            if (c->lo[b].x > ahi.x || c->hi[b].x < alo.x || c->lo[b].y > ahi.y || c->hi[b].y < alo.y ||
                c->lo[b].z > ahi.z || c->hi[b].z < alo.z)
                continue;
            if (!world_shapes_can_touch(w, a, b)) continue;
            add_pair(c, &count, a, b);
        }
    }
    return count;
}

/* Pairs into (a, b) order: a counting sort by a, then an insertion sort of each a's few b. */
static void pairs_order(td_collide *c, int count)
{
    int32_t *bk = c->bucket;
    memset(bk, 0, (size_t)(c->shape_count + 1) * sizeof *bk);
    for (int k = 0; k < count; ++k) bk[c->pairs[2 * k] + 1]++;
    for (int i = 0; i < c->shape_count; ++i) bk[i + 1] += bk[i];
    for (int k = 0; k < count; ++k) {
        int32_t a = c->pairs[2 * k], at = bk[a]++;
        c->pairs_sorted[2 * at] = a;
        c->pairs_sorted[2 * at + 1] = c->pairs[2 * k + 1];
    }
    int32_t *p = c->pairs_sorted;
    for (int k = 1; k < count; ++k) {
        int32_t a = p[2 * k], b = p[2 * k + 1];
        int j = k - 1;
        while (j >= 0 && p[2 * j] == a && p[2 * j + 1] > b) {
            p[2 * (j + 1) + 1] = p[2 * j + 1];
            --j;
        }
        p[2 * (j + 1) + 1] = b;
    }
}

/* One candidate pair into its own slot: the pair function, normals turned to point from a to b,
   points ordered by feature. Touches nothing shared but FCL objects, read only. */
static void narrowphase_pair(const td_collide *c, const td_world *w, int k)
{
    int32_t ia = c->pairs_sorted[2 * k], ib = c->pairs_sorted[2 * k + 1];
    const td_shape *sa = &w->shapes[ia], *sb = &w->shapes[ib];
    collide_side A = {sa, shape_mesh(w, sa), c->poses[ia], c->objects[ia]};
    collide_side B = {sb, shape_mesh(w, sb), c->poses[ib], c->objects[ib]};
    const collide_register *reg = &s_registers[sa->geom.kind][sb->geom.kind];
    td_manifold_point *mp = &c->slots[(size_t)k * COLLIDE_SLOT];
    int n = reg->is_primary ? reg->fn(&A, &B, mp, COLLIDE_SLOT) : reg->fn(&B, &A, mp, COLLIDE_SLOT);
    if (!reg->is_primary)
        for (int i = 0; i < n; ++i) mp[i].normal = v3_neg(mp[i].normal);
    for (int i = 1; i < n; ++i) {
        td_manifold_point t = mp[i];
        int j = i - 1;
        while (j >= 0 && mp[j].feature > t.feature) {
            mp[j + 1] = mp[j];
            --j;
        }
        mp[j + 1] = t;
    }
    c->slot_count[k] = n;
}

int collide_find(td_collide *c, const td_world *w, td_contact_point **points, int *capacity)
{
    if (!c) return 0;
    c->calls++;
    /* 1. poses and AABBs (with an island being stepped, of its shapes: the others have not moved
       since their last call) */
    for (int i = 0; i < c->shape_count; ++i) {
        const td_shape *s = &w->shapes[i];
        if (!world_body_in_island(w, s->body) && c->calls > 1) continue;
        c->poses[i] = pose_mul(pose(w->state[s->body].x, w->state[s->body].q), s->geom.local);
        if (s->geom.kind != TD_SHAPE_HALFSPACE)
            shape_aabb(&s->geom, s->points, shape_mesh(w, s), &c->poses[i], &c->lo[i], &c->hi[i]);
    }
    /* 2. broadphase: sweep and prune, then every half-space against the AABBs; a small island's
       few shapes against every shape directly (a sweep would pass over every other island's) */
    int count = 0, island_shapes = 0;
    if (w->island_mask)
        for (int i = 0; i < c->order_count && island_shapes <= COLLIDE_ISLAND_DIRECT; ++i)
            island_shapes += world_body_in_island(w, w->shapes[c->order[i]].body);
    bool direct = w->island_mask && island_shapes <= COLLIDE_ISLAND_DIRECT;
    if (direct) count = broadphase_island(c, w);
    else count = broadphase_sweep(c, w);
    for (int h = 0; h < c->halfspace_count; ++h) {
        int32_t hi_ = c->halfspaces[h];
        collide_side hs = {&w->shapes[hi_], NULL, c->poses[hi_], c->objects[hi_]};
        td_vec3 n;
        double off;
        halfspace_world(&hs, &n, &off);
        for (int k = 0; k < c->order_count; ++k) {
            int32_t i = c->order[k];
            if (!world_shapes_can_touch(w, i, hi_)) continue;
            if (!world_body_in_island(w, w->shapes[i].body) && !world_body_in_island(w, w->shapes[hi_].body)) continue;
            if (aabb_below_plane(c->lo[i], c->hi[i], n, off)) add_pair(c, &count, i, hi_);
        }
    }
    if (count == 0) return 0;
    pairs_order(c, count);
    /* 3. FCL's objects get this step's poses (serially: threads only read them) */
    for (int k = 0; k < count; ++k) {
        int32_t ia = c->pairs_sorted[2 * k], ib = c->pairs_sorted[2 * k + 1];
        collide_fn fn = s_registers[w->shapes[ia].geom.kind][w->shapes[ib].geom.kind].fn;
        if (fn != pair_fcl && fn != pair_box_box) continue;
        int32_t ids[2] = {ia, ib};
        for (int t = 0; t < 2; ++t) {
            if (!c->objects[ids[t]] || c->fcl_stamp[ids[t]] == c->calls) continue;
            fcl_bridge_set_pose(c->objects[ids[t]], c->poses[ids[t]]);
            c->fcl_stamp[ids[t]] = c->calls;
        }
    }
    /* 4. narrowphase, each pair into its own slot (threads cannot change the result) */
    if (count > c->slot_capacity) {
        int cap = td_grow_capacity(c->slot_capacity, count);
        c->slots = td_realloc(c->slots, (size_t)cap * COLLIDE_SLOT * sizeof *c->slots);
        c->slot_count = td_realloc(c->slot_count, (size_t)cap * sizeof *c->slot_count);
        c->slot_capacity = cap;
    }
    if (td_team(count >= COLLIDE_PARALLEL_MIN)) {
#pragma omp parallel for schedule(dynamic, 16)
        for (int k = 0; k < count; ++k) narrowphase_pair(c, w, k);
    } else {
        for (int k = 0; k < count; ++k) narrowphase_pair(c, w, k);
    }
    /* 5. gathered in (a, b, feature) order */
    int found = 0;
    for (int k = 0; k < count; ++k) found += c->slot_count[k];
    TD_RESERVE(*points, *capacity, found);
    found = 0;
    for (int k = 0; k < count; ++k) {
        const td_manifold_point *mp = &c->slots[(size_t)k * COLLIDE_SLOT];
        for (int i = 0; i < c->slot_count[k]; ++i) {
            td_contact_point *p = &(*points)[found++];
            p->shape_a = c->pairs_sorted[2 * k];
            p->shape_b = c->pairs_sorted[2 * k + 1];
            p->feature = mp[i].feature;
            p->point = mp[i].point;
            p->normal = mp[i].normal;
            p->depth = mp[i].depth;
        }
    }
    return found;
}

/* src/terrain/soil.c: the continuum soil (soil.h; the laws in kernels/terramechanics.h; docs/soil.md).
 *
 * Storage. Nodes sit at (i h, j h) for integers i, j and cell h, each standing for the h x h
 * square around it. Only touched nodes are stored: 16 x 16 tiles of one double each (the plastic
 * sinkage z_p, which also gives the level and the unloading line), allocated when a node of the
 * tile first yields, found through an open-addressing hash of tile coordinates. An untouched node
 * reads z_p = 0. So a stored node costs 8 bytes plus its share of the tile key and hash slot.
 *
 * One evaluation (soil_evaluate), at the bodies' trial poses:
 *   1. per body (threads): the window of nodes under the union of its shapes' footprints; per
 *      node the lowest point of the body's shapes on the vertical line (kernels' ray queries; a
 *      box's in closed form row by row, soil_box_row), so a shoe's plate and grousers press the
 *      node with whichever is lowest; nodes below the soil surface (z > z_p) become the body's
 *      hits, in window order. A body whose hits all have their b already (given, or held over
 *      the step) runs its steps 3 and 4 here, while its hits are in the cache.
 *   2. serially, over all hits in body order, when a hit has no b: the connected contact patches
 *      (4-neighbours, flood fill over a map of the hit nodes; contiguous shoes of a track make one
 *      patch) and each patch's b = 2 A / P (SCM's choice: the width of a long strip, the radius
 *      of a disc).
 *   3. per shape in contact: the slip increment h v_c (v_c the horizontal velocity of the shape's
 *      centre) through the elastic-plastic Janosi law (kernels' janosi_return): the mobilised g.
 *   4. per body (threads): node pressure (z^n by kernels' soil_pow), the force along the shape's normal (vertical load
 *      p h^2, so a wheel's rim gets Bekker's horizontal compaction resistance), the shear force
 *      -(c + p tan phi) h^2 g(j), their torques, and with want_jac their derivatives with respect
 *      to the body's position, rotation, velocity and angular velocity (kernels/jacobian.h's
 *      layout, a pair with the fixed ground).
 *   5. serially, in body order: the wrenches onto the bodies.
 * Each body's sums run over its hits in window order and the bodies are applied in their order,
 * so the result is the same bits on any thread count. soil_commit writes the node state of the
 * last evaluation, serially.
 */
#include "soil.h"

#include <math.h>
#ifdef _OPENMP
#include <omp.h>
#endif
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/state_io.h"
#include "mb/body.h"
#include "mb/track.h"
#include "mb/world_internal.h"
#include "soil_presets.h"

enum { SOIL_TILE = 16, SOIL_TILE_NODES = SOIL_TILE * SOIL_TILE };
/* threads from this many contact nodes at the last evaluation (a node costs ~50 ns: below a few
   thousand the team's fork and join cost more than they save); the result is the same either way */
enum { SOIL_PARALLEL_NODES = 2048 };

typedef struct soil_tile {
    int32_t tx, ty;                  /* tile coordinates: nodes tx*16 .. tx*16+15 */
    double zp[SOIL_TILE_NODES];      /* m  plastic sinkage, row-major in (iy, ix) within the tile */
} soil_tile;

/* A node under a body at the trial state. Only the thread of the body's footprint and forces
   reads and writes it (the serial passes read the compact copies below): a line of it read by
   another core is a line the next evaluation's stores must take back, ~100 ns each (docs/soil.md,
   "Two threads"). */
typedef struct soil_hit {
    int32_t ix, iy;          /* node indices */
    int32_t shape;           /* index into soil->shapes */
    double z;                /* m    sinkage below the original surface */
    double zp;               /* m    committed plastic sinkage */
    double zdot;             /* m/s  sinkage rate (> 0 sinking) */
    double b;                /* m    patch size of the node's patch */
    td_vec3 X;               /* m    where the vertical line enters the shape (world) */
    td_vec3 n;               /* 1    the shape's outward normal there */
    double p_bekker;         /* Pa   the loading curve at z (step 4, for the commit) */
} soil_hit;

/* A node the last evaluation found on Bekker's curve: the plastic sinkage the commit gives it. */
typedef struct soil_yield {
    int32_t ix, iy;          /* node indices */
    double zp;               /* m    soil_plastic_sinkage at the evaluation's z */
} soil_yield;

typedef struct soil_shape {
    int32_t shape;           /* world shape index */
    int32_t body;            /* world body index */
    double g0[2];            /* 1    committed mobilised shear vector, world x, y (janosi_return) */
    double j0;               /* m    committed shear path since entering the soil (0: out of it) */
    double g[2], G[4];       /* 1, 1/m  at the last evaluation, and dg/d(slip increment) */
    double j;                /* m    the shear path at the last evaluation */
    td_vec3 rc;              /* m    arm from the body's centre to the shape's centre (world) */
    int32_t contact_count;   /* hits at the last evaluation */
    double b_last;           /* m    patch size of its first hit at the last evaluation */
    double b_hold;           /* m    the patch size its nodes use until the next commit (0: none
                                     yet): b jumps when the patch's outline moves by a node, and
                                     Newton cannot converge across a jump, so the first evaluation
                                     of a step sets it for the step's iterates */
} soil_shape;

typedef struct soil_body {
    int32_t body;                    /* world body index */
    int32_t shape_first, shape_count;/* its shapes in soil->shapes */
    soil_hit *hits;                  /* this evaluation's nodes under it */
    int32_t *hit_xy;                 /* and their (ix, iy), for the labelling (step 2) */
    int32_t hit_box[4];              /* their x min, x max, y min, y max (with hits) */
    int hit_count, hit_capacity;
    int32_t *plastic;                /* this evaluation's hits on the loading curve (step 4) */
    soil_yield *yields;              /* and the commit's copy of them, in hit order (is_compact) */
    bool is_compact;                 /* yields made: on a team of threads; on one, the commit reads
                                        the hits through plastic instead (no copy per evaluation) */
    int yield_count, yield_capacity;
    double *wz;                      /* window scratch: lowest z per node (m) */
    int32_t *wshape;                 /* and the soil shape giving it */
    td_vec3 *wn;                     /* and that shape's normal */
    int w_capacity;
    td_vec3 force, torque;           /* N, N*m about the centre of mass */
    td_pair_jacobian jac;            /* with want_jac */
    bool has_jac;
    bool is_clipped;                 /* a footprint below the surface reached past the patch */
    bool needs_patches;              /* a hit without a b (given or held): the labelling must run */
} soil_body;

struct td_terrain {
    td_soil_spec spec;
    td_soil_pow pw;                  /* z^n of the spec's n (kernels' soil_pow) */
    double h;                        /* m  cell */
    int32_t ix_min, ix_max, iy_min, iy_max;  /* node index range of the patch */
    double pile_max;                 /* m  highest bulldozed pile above the original surface */
    double sink_bound;               /* m  a node sinking deeper is a fault (soil_commit): the spec's
                                           max_sinkage, else the largest extent of the shapes that
                                           press the soil (docs/faults.md) */

    soil_tile *tiles;
    int tile_count, tile_capacity;
    int32_t *table;                  /* hash: tile index or -1; size table_size (a power of 2) */
    int table_size;

    soil_shape *shapes;
    int shape_count;
    soil_body *bodies;
    int body_count;
    int32_t *jac_bodies;             /* bodies with a Jacobian at the last want_jac evaluation */
    int jac_count;

    /* step 2 scratch: all hits (global hit k: the bodies' hits in body order), a map of their
       nodes, the patches found by flood fill */
    int32_t *hit_k0;                 /* per body: its first global hit */
    int64_t *split_w;                /* prefix sums of the bodies' work, for body_thread */
    int32_t *hit_xy;                 /* global hit k -> its node (ix, iy), packed for the lookups */
    int32_t *first;                  /* hash map: global hit k -> the first hit at its node (a node
                                        under two bodies is one node, one patch) */
    int32_t *cell_of;                /* dense map: global hit k -> its cell */
    int32_t *patch_of;               /* hash map: first hit k -> its patch (-1: not reached yet) */
    int32_t *hit_patch;              /* global hit k -> its patch: what the bodies' threads read */
    int32_t *stack;                  /* the flood fill's */
    double *patch_b;                 /* m  per patch: 2 A / P */
    int32_t *node_table;             /* hash of node keys -> first global hit, size node_table_size */
    int node_table_size;
    int32_t *dense;                  /* or, when the hits' bounding box is small, a dense grid of it */
    int dense_capacity;
    int32_t dx0, dy0, dnx, dny;      /* its origin and size (dnx = 0: the hash is used) */
    int global_capacity;
    int contact_nodes, patches;
    double h_step;                   /* s  the step of the last evaluation */
    bool is_fresh;                   /* no evaluation since the last commit (b_hold is set anew) */
    bool is_map_stale;               /* the node map of step 2 is not the last evaluation's */
    bool has_evaluation;             /* an evaluation since the last commit */
};

/* ---- spec, checks -------------------------------------------------------------------------------- */

td_soil_spec td_soil_spec_default(const td_soil_params *params)
{
    td_soil_spec s;
    memset(&s, 0, sizeof s);
    s.params = *params;
    s.cell = 0.02;
    s.x_min = -50.0, s.x_max = 50.0;
    s.y_min = -10.0, s.y_max = 10.0;
    s.memory_limit = 256.0;
    return s;
}

double soil_bytes_per_node(void)
{
    /* the tile (keys and values) and two hash slots per tile (load <= 1/2), over its nodes */
    return ((double)sizeof(soil_tile) + 2.0 * sizeof(int32_t)) / SOIL_TILE_NODES;
}

static double grid_nodes(const td_soil_spec *s, double *nx, double *ny)
{
    *nx = floor(s->x_max / s->cell) - ceil(s->x_min / s->cell) + 1.0;
    *ny = floor(s->y_max / s->cell) - ceil(s->y_min / s->cell) + 1.0;
    return *nx * *ny;
}

double soil_grid_bytes(const td_soil_spec *s)
{
    double nx, ny;
    return grid_nodes(s, &nx, &ny) * soil_bytes_per_node();
}

td_status soil_check(const td_soil_spec *s, td_error *err)
{
    const td_soil_params *p = &s->params;
    if (!(p->k_c >= 0.0) || !(p->k_phi >= 0.0) || !(p->k_c + p->k_phi > 0.0))
        return td_error_set(err, TD_ERR_INPUT, "k_c: expected non-negative k_c and k_phi, not both zero, got k_c = %g, k_phi = %g",
                            p->k_c, p->k_phi);
    if (!(p->n > 0.0)) return td_error_set(err, TD_ERR_INPUT, "n: expected a positive sinkage exponent, got %g", p->n);
    if (!(p->K > 0.0)) return td_error_set(err, TD_ERR_INPUT, "shear_modulus_K: expected a positive length, got %g", p->K);
    if (!(p->K_e > 0.0)) return td_error_set(err, TD_ERR_INPUT, "elastic_stiffness: expected a positive stiffness per area, got %g", p->K_e);
    if (!(s->cell > 0.0)) return td_error_set(err, TD_ERR_INPUT, "cell: expected a positive length, got %g", s->cell);
    if (!(s->x_max > s->x_min) || !(s->y_max > s->y_min))
        return td_error_set(err, TD_ERR_INPUT, "x_min: expected x_min < x_max and y_min < y_max, got x [%g, %g] m, y [%g, %g] m",
                            s->x_min, s->x_max, s->y_min, s->y_max);
    double nx, ny, nodes = grid_nodes(s, &nx, &ny);
    double mb = nodes * soil_bytes_per_node() / 1048576.0;
    if (!(mb <= s->memory_limit))
        return td_error_set(err, TD_ERR_INPUT,
                            "memory_limit: the soil grid of %.0f x %.0f nodes (cell %g mm over %g m x %g m) would take up "
                            "to %.1f MB at %.2f B per node, above memory_limit %g MB: use a coarser cell, a smaller patch "
                            "(x_min ... y_max), or raise memory_limit",
                            nx, ny, s->cell * 1e3, s->x_max - s->x_min, s->y_max - s->y_min, mb, soil_bytes_per_node(),
                            s->memory_limit);
    return TD_OK;
}

/* ---- tiles ------------------------------------------------------------------------------------- */

static inline int32_t floor_div16(int32_t i) { return i >= 0 ? i / SOIL_TILE : -((-i + SOIL_TILE - 1) / SOIL_TILE); }

static inline uint32_t tile_hash(int32_t tx, int32_t ty)
{
    uint32_t h = (uint32_t)tx * 0x9E3779B1u ^ ((uint32_t)ty * 0x85EBCA77u);
    return h ^ (h >> 15);
}

static const soil_tile *tile_find(const td_soil *s, int32_t tx, int32_t ty)
{
    if (s->table_size == 0) return NULL;
    uint32_t mask = (uint32_t)s->table_size - 1u;
    for (uint32_t k = tile_hash(tx, ty) & mask;; k = (k + 1u) & mask) {
        int32_t t = s->table[k];
        if (t < 0) return NULL;
        if (s->tiles[t].tx == tx && s->tiles[t].ty == ty) return &s->tiles[t];
    }
}

static void table_insert(td_soil *s, int32_t t)
{
    uint32_t mask = (uint32_t)s->table_size - 1u;
    uint32_t k = tile_hash(s->tiles[t].tx, s->tiles[t].ty) & mask;
    while (s->table[k] >= 0) k = (k + 1u) & mask;
    s->table[k] = t;
}

static soil_tile *tile_get(td_soil *s, int32_t tx, int32_t ty)
{
    soil_tile *t = (soil_tile *)tile_find(s, tx, ty);
    if (t) return t;
    if (2 * (s->tile_count + 1) > s->table_size) {
        int size = s->table_size ? 2 * s->table_size : 64;
        td_free(s->table);
        s->table = td_alloc((size_t)size * sizeof *s->table);
        for (int i = 0; i < size; ++i) s->table[i] = -1;
        s->table_size = size;
        for (int i = 0; i < s->tile_count; ++i) table_insert(s, i);
    }
    TD_RESERVE(s->tiles, s->tile_capacity, s->tile_count + 1);
    t = &s->tiles[s->tile_count];
    t->tx = tx, t->ty = ty;
    memset(t->zp, 0, sizeof t->zp);
    table_insert(s, s->tile_count++);
    return t;
}

static inline double node_zp(const td_soil *s, int32_t ix, int32_t iy)
{
    int32_t tx = floor_div16(ix), ty = floor_div16(iy);
    const soil_tile *t = tile_find(s, tx, ty);
    return t ? t->zp[(iy - ty * SOIL_TILE) * SOIL_TILE + (ix - tx * SOIL_TILE)] : 0.0;
}

static inline double *node_slot(td_soil *s, int32_t ix, int32_t iy)
{
    int32_t tx = floor_div16(ix), ty = floor_div16(iy);
    soil_tile *t = tile_get(s, tx, ty);
    return &t->zp[(iy - ty * SOIL_TILE) * SOIL_TILE + (ix - tx * SOIL_TILE)];
}

/* ---- life ---------------------------------------------------------------------------------------- */

td_status soil_attach(td_world *w, const td_soil_spec *spec, td_error *err)
{
    td_status st = soil_check(spec, err);
    if (st != TD_OK) return st;
    td_soil *s = td_calloc(1, sizeof *s);
    s->spec = *spec;
    soil_pow_init(&s->pw, spec->params.n);
    s->h = spec->cell;
    s->is_fresh = true;
    s->ix_min = (int32_t)ceil(spec->x_min / s->h), s->ix_max = (int32_t)floor(spec->x_max / s->h);
    s->iy_min = (int32_t)ceil(spec->y_min / s->h), s->iy_max = (int32_t)floor(spec->y_max / s->h);
    if (w->terrain) soil_destroy(w->terrain);
    w->terrain = s;
    return TD_OK;
}

void soil_destroy(td_soil *s)
{
    if (!s) return;
    for (int i = 0; i < s->body_count; ++i) {
        td_free(s->bodies[i].hits);
        td_free(s->bodies[i].hit_xy);
        td_free(s->bodies[i].yields);
        td_free(s->bodies[i].plastic);
        td_free(s->bodies[i].wz);
        td_free(s->bodies[i].wshape);
        td_free(s->bodies[i].wn);
    }
    td_free(s->bodies);
    td_free(s->shapes);
    td_free(s->jac_bodies);
    td_free(s->tiles);
    td_free(s->table);
    td_free(s->hit_k0);
    td_free(s->split_w);
    td_free(s->hit_xy);
    td_free(s->first);
    td_free(s->cell_of);
    td_free(s->patch_of);
    td_free(s->hit_patch);
    td_free(s->stack);
    td_free(s->patch_b);
    td_free(s->node_table);
    td_free(s->dense);
    td_free(s);
}

static const char *const shape_kind_names[TD_SHAPE_COUNT] = {"sphere", "box", "cylinder", "capsule", "convex", "half-space", "mesh"};

td_status soil_finalize(td_soil *s, td_world *w, td_error *err)
{
    /* the floor's filter (terrain.c): the ground is TD_CAT_GROUND and touches all but wheels */
    const uint32_t ground_cat = TD_CAT_GROUND, ground_mask = ~(uint32_t)TD_CAT_WHEEL;
    td_free(s->shapes);
    s->shapes = td_calloc((size_t)(w->shape_count > 0 ? w->shape_count : 1), sizeof *s->shapes);
    s->shape_count = 0;
    for (int b = 0; b < w->body_count; ++b) {
        if (w->bodies[b].kind == TD_BODY_FIXED) continue;
        for (int i = 0; i < w->shape_count; ++i) {
            const td_shape *sh = &w->shapes[i];
            if (sh->body != b) continue;
            if (!((sh->geom.category & ground_mask) && (ground_cat & sh->geom.mask))) continue;
            td_shape_kind k = sh->geom.kind;
            if (k != TD_SHAPE_BOX && k != TD_SHAPE_CYLINDER && k != TD_SHAPE_SPHERE)
                return td_error_set(err, TD_ERR_INPUT,
                                    "terrain.soil: body '%s' has a %s shape that can touch the soil, which the soil "
                                    "cannot press (it queries boxes, cylinders and spheres): use one of those, or keep it "
                                    "off the ground with its category/mask",
                                    w->bodies[b].name, shape_kind_names[k]);
            soil_shape *ss = &s->shapes[s->shape_count++];
            memset(ss, 0, sizeof *ss);
            ss->shape = i;
            ss->body = b;
        }
    }
    /* bodies: runs of shapes with one body (shapes are grouped by body above) */
    s->body_count = 0;
    s->bodies = td_calloc((size_t)(s->shape_count > 0 ? s->shape_count : 1), sizeof *s->bodies);
    for (int i = 0; i < s->shape_count; ++i) {
        if (i == 0 || s->shapes[i].body != s->shapes[i - 1].body) {
            soil_body *sb = &s->bodies[s->body_count++];
            sb->body = s->shapes[i].body;
            sb->shape_first = i;
        }
        s->bodies[s->body_count - 1].shape_count++;
    }
    for (int b = 0; b < s->body_count; ++b)
        if (s->bodies[b].shape_count > 64)  /* the footprint's per-body tables (body_footprint) */
            return td_error_set(err, TD_ERR_INPUT,
                                "terrain.soil: body '%s' has %d shapes that can touch the soil, above the 64 the soil "
                                "handles per body: split it or filter some with category/mask",
                                w->bodies[s->bodies[b].body].name, s->bodies[b].shape_count);
    s->jac_bodies = td_alloc((size_t)(s->body_count > 0 ? s->body_count : 1) * sizeof *s->jac_bodies);
    td_free(s->hit_k0);
    s->hit_k0 = td_calloc((size_t)s->body_count + 1, sizeof *s->hit_k0);
    td_free(s->split_w);
    s->split_w = td_calloc((size_t)s->body_count + 1, sizeof *s->split_w);
    s->sink_bound = 0.0;
    for (int i = 0; i < s->shape_count; ++i) {
        const td_shape_spec *g = &w->shapes[s->shapes[i].shape].geom;
        double e = g->kind == TD_SHAPE_BOX ? 2.0 * fmax(g->u.box.half.x, fmax(g->u.box.half.y, g->u.box.half.z))
                   : g->kind == TD_SHAPE_CYLINDER ? 2.0 * fmax(g->u.cylinder.radius, g->u.cylinder.half_length)
                                                  : 2.0 * g->u.sphere.radius;
        s->sink_bound = fmax(s->sink_bound, e);
    }
    if (s->spec.max_sinkage > 0.0) s->sink_bound = s->spec.max_sinkage;
    return TD_OK;
}

/* A face steeper than 60 degrees (a tilted shoe's side, a wheel's flank) meets the vertical ray at a
   grazing angle: the projected-area rule would give it a horizontal force and a sinkage rate
   growing as 1/n_z without bound, and Newton a Jacobian to match. They are taken at n_z = -1/2 at
   most (the force along -n of magnitude at most 2 p h^2); the sinkage itself stays the geometry's. */
#define SOIL_FACE_NZ (-0.5)
static inline double soil_face_nz(double nz) { return nz < SOIL_FACE_NZ ? nz : SOIL_FACE_NZ; }

/* ---- step 1: footprints -------------------------------------------------------------------------- */

/* xy half extents and lowest z of a posed shape */
static void shape_bounds(const td_shape_spec *g, td_vec3 c, td_mat3 R, double *ex, double *ey, double *zmin)
{
    switch (g->kind) {
    case TD_SHAPE_BOX: {
        td_vec3 hh = g->u.box.half;
        *ex = fabs(R.m[0][0]) * hh.x + fabs(R.m[0][1]) * hh.y + fabs(R.m[0][2]) * hh.z;
        *ey = fabs(R.m[1][0]) * hh.x + fabs(R.m[1][1]) * hh.y + fabs(R.m[1][2]) * hh.z;
        *zmin = c.z - (fabs(R.m[2][0]) * hh.x + fabs(R.m[2][1]) * hh.y + fabs(R.m[2][2]) * hh.z);
        break;
    }
    case TD_SHAPE_CYLINDER: {
        double r = g->u.cylinder.radius, hl = g->u.cylinder.half_length;
        td_vec3 u = m3_col(R, 2);
        *ex = hl * fabs(u.x) + r * sqrt(fmax(0.0, 1.0 - u.x * u.x));
        *ey = hl * fabs(u.y) + r * sqrt(fmax(0.0, 1.0 - u.y * u.y));
        *zmin = c.z - (hl * fabs(u.z) + r * sqrt(fmax(0.0, 1.0 - u.z * u.z)));
        break;
    }
    default: {
        double r = g->u.sphere.radius;
        *ex = r, *ey = r, *zmin = c.z - r;
        break;
    }
    }
}

static inline int shape_ray(const td_shape_spec *g, td_vec3 c, td_mat3 R, double x, double y, td_soil_hit *hit)
{
    switch (g->kind) {
    case TD_SHAPE_BOX: return soil_ray_box(c, R, g->u.box.half, x, y, hit);
    case TD_SHAPE_CYLINDER: return soil_ray_cylinder(c, R, g->u.cylinder.radius, g->u.cylinder.half_length, x, y, hit);
    default: return soil_ray_sphere(c, g->u.sphere.radius, x, y, hit);
    }
}

static void body_footprint(td_soil *s, const td_world *w, soil_body *sb)
{
    sb->hit_count = 0;
    sb->yield_count = 0;
    sb->is_clipped = false;
    sb->needs_patches = false;
    const double h = s->h, z0 = s->spec.surface_z, top = z0 + s->pile_max, b_given = s->spec.plate_width;
    td_vec3 c[64];
    td_mat3 R[64];
    int n = sb->shape_count < 64 ? sb->shape_count : 64;
    int32_t lo[64][2], hi[64][2];
    int32_t wx0 = INT32_MAX, wy0 = INT32_MAX, wx1 = INT32_MIN, wy1 = INT32_MIN;
    const td_body_state *bs = &w->state[sb->body];
    for (int k = 0; k < n; ++k) {
        soil_shape *ss = &s->shapes[sb->shape_first + k];
        const td_shape *sh = &w->shapes[ss->shape];
        td_pose P = pose_mul(pose(bs->x, bs->q), sh->geom.local);
        c[k] = P.p;
        R[k] = quat_to_mat3(P.q);
        ss->rc = v3_sub(P.p, bs->x);
        ss->contact_count = 0;
        ss->b_last = 0.0;
        double ex, ey, zmin;
        shape_bounds(&sh->geom, c[k], R[k], &ex, &ey, &zmin);
        lo[k][0] = (int32_t)ceil((c[k].x - ex) / h), hi[k][0] = (int32_t)floor((c[k].x + ex) / h);
        lo[k][1] = (int32_t)ceil((c[k].y - ey) / h), hi[k][1] = (int32_t)floor((c[k].y + ey) / h);
        if (zmin < top && (lo[k][0] < s->ix_min || hi[k][0] > s->ix_max || lo[k][1] < s->iy_min || hi[k][1] > s->iy_max))
            sb->is_clipped = true;
        if (lo[k][0] < s->ix_min) lo[k][0] = s->ix_min;
        if (hi[k][0] > s->ix_max) hi[k][0] = s->ix_max;
        if (lo[k][1] < s->iy_min) lo[k][1] = s->iy_min;
        if (hi[k][1] > s->iy_max) hi[k][1] = s->iy_max;
        if (zmin >= top || lo[k][0] > hi[k][0] || lo[k][1] > hi[k][1]) {
            lo[k][0] = 1, hi[k][0] = 0;  /* above the soil or off the patch: no nodes */
            continue;
        }
        if (lo[k][0] < wx0) wx0 = lo[k][0];
        if (hi[k][0] > wx1) wx1 = hi[k][0];
        if (lo[k][1] < wy0) wy0 = lo[k][1];
        if (hi[k][1] > wy1) wy1 = hi[k][1];
    }
    if (wx0 > wx1) return;
    int nx = wx1 - wx0 + 1, ny = wy1 - wy0 + 1, cells = nx * ny;
    if (cells > sb->w_capacity) {
        sb->wz = td_realloc(sb->wz, (size_t)cells * sizeof *sb->wz);
        sb->wshape = td_realloc(sb->wshape, (size_t)cells * sizeof *sb->wshape);
        sb->wn = td_realloc(sb->wn, (size_t)cells * sizeof *sb->wn);
        sb->w_capacity = cells;
    }
    for (int i = 0; i < cells; ++i) sb->wz[i] = INFINITY;
    for (int k = 0; k < n; ++k) {
        const td_shape_spec *g = &w->shapes[s->shapes[sb->shape_first + k].shape].geom;
        if (lo[k][0] > hi[k][0]) continue;
        if (g->kind == TD_SHAPE_BOX) {  /* a shoe: closed-form rows (kernels' soil_box_row) */
            td_soil_box_rays br = soil_box_rays(c[k], R[k], g->u.box.half);
            for (int32_t iy = lo[k][1]; iy <= hi[k][1]; ++iy) {
                int cell = (iy - wy0) * nx + (lo[k][0] - wx0);
                soil_box_row(&br, lo[k][0], h, hi[k][0] - lo[k][0] + 1, iy * h, sb->wz + cell, sb->wshape + cell,
                             sb->wn + cell, sb->shape_first + k);
            }
            continue;
        }
        for (int32_t iy = lo[k][1]; iy <= hi[k][1]; ++iy)
            for (int32_t ix = lo[k][0]; ix <= hi[k][0]; ++ix) {
                td_soil_hit hit;
                if (!shape_ray(g, c[k], R[k], ix * h, iy * h, &hit) || !(hit.n.z < -1e-9)) continue;
                int cell = (iy - wy0) * nx + (ix - wx0);
                if (hit.z < sb->wz[cell]) {
                    sb->wz[cell] = hit.z;
                    sb->wshape[cell] = sb->shape_first + k;
                    sb->wn[cell] = hit.n;
                }
            }
    }
    if (cells > sb->hit_capacity) {  /* at most a hit per window node */
        int cap = td_grow_capacity(sb->hit_capacity, cells);
        sb->hits = td_realloc(sb->hits, (size_t)cap * sizeof *sb->hits);
        sb->hit_xy = td_realloc(sb->hit_xy, (size_t)cap * 2 * sizeof *sb->hit_xy);
        sb->plastic = td_realloc(sb->plastic, (size_t)cap * sizeof *sb->plastic);
        sb->hit_capacity = cap;
    }
    double nz_of_inv = 0.0, minus_inv_nz = 0.0;
    for (int iy = 0; iy < ny; ++iy) {
        int32_t gy = wy0 + iy, ty = floor_div16(gy), tile_x = INT32_MIN;
        const soil_tile *tile = NULL;  /* the row's current tile, looked up once per 16 nodes */
        for (int ix = 0; ix < nx; ++ix) {
            int cell = iy * nx + ix;
            if (!(sb->wz[cell] < top)) continue;
            int32_t gx = wx0 + ix, tx = floor_div16(gx);
            if (tx != tile_x) tile = tile_find(s, tx, ty), tile_x = tx;
            double zp = tile ? tile->zp[(gy - ty * SOIL_TILE) * SOIL_TILE + (gx - tx * SOIL_TILE)] : 0.0;
            double z = z0 - sb->wz[cell];
            if (!(z > zp)) continue;
            soil_hit *ht = &sb->hits[sb->hit_count++];
            ht->ix = gx, ht->iy = gy;
            ht->shape = sb->wshape[cell];
            ht->z = z;
            ht->zp = zp;
            ht->X = v3(gx * h, gy * h, sb->wz[cell]);
            ht->n = sb->wn[cell];
            td_vec3 vp = v3_add(bs->v, v3_cross(bs->w, v3_sub(ht->X, bs->x)));
            const double nzf = soil_face_nz(ht->n.z);
            if (nzf != nz_of_inv) nz_of_inv = nzf, minus_inv_nz = -1.0 / nzf;  /* one face: many nodes */
            ht->zdot = v3_dot(ht->n, vp) * minus_inv_nz;
            /* b: given, or held over the step, or (0) the labelling's (soil_evaluate) */
            const soil_shape *hs = &s->shapes[ht->shape];
            ht->b = b_given > 0.0 ? b_given : s->is_fresh ? 0.0 : hs->b_hold;
            sb->needs_patches |= ht->b == 0.0;
            s->shapes[ht->shape].contact_count++;
        }
    }
    /* the labelling's copy, in a loop of its own: its lines were read by the labelling's thread, and
       a store to such a line waits ~100 ns for it to come back; a store among the hits' would hold
       up all the stores behind it, in a tight loop many are in flight at once */
    if (s->spec.plate_width > 0.0 && !(s->spec.bulldozing > 0.0)) return;  /* no labelling: b given, no ring */
    int32_t bx0 = INT32_MAX, bx1 = INT32_MIN;
    for (int i = 0; i < sb->hit_count; ++i) {
        int32_t ix = sb->hits[i].ix;
        sb->hit_xy[2 * i] = ix, sb->hit_xy[2 * i + 1] = sb->hits[i].iy;
        bx0 = ix < bx0 ? ix : bx0, bx1 = ix > bx1 ? ix : bx1;
    }
    if (sb->hit_count > 0)  /* hits run along rows of increasing y */
        sb->hit_box[0] = bx0, sb->hit_box[1] = bx1, sb->hit_box[2] = sb->hits[0].iy, sb->hit_box[3] = sb->hits[sb->hit_count - 1].iy;
}

/* ---- step 2: patches ------------------------------------------------------------------------------ */

static inline uint32_t node_hash(int32_t ix, int32_t iy)
{
    uint32_t h = (uint32_t)ix * 0x9E3779B1u ^ ((uint32_t)iy * 0xC2B2AE35u);
    return h ^ (h >> 16);
}

/* The hash map (bodies far apart): the first global hit at node (ix, iy), or -1 */
static int32_t hash_lookup(const td_soil *s, int32_t ix, int32_t iy)
{
    uint32_t mask = (uint32_t)s->node_table_size - 1u;
    for (uint32_t k = node_hash(ix, iy) & mask;; k = (k + 1u) & mask) {
        int32_t g = s->node_table[k];
        if (g < 0) return -1;
        if (s->hit_xy[2 * g] == ix && s->hit_xy[2 * g + 1] == iy) return g;
    }
}

/* Whether node (ix, iy) is under a body at the last labelling (either map) */
static bool node_in_contact(const td_soil *s, int32_t ix, int32_t iy)
{
    if (s->dnx > 0) {
        uint32_t x = (uint32_t)(ix - s->dx0), y = (uint32_t)(iy - s->dy0);
        return x < (uint32_t)s->dnx && y < (uint32_t)s->dny && s->dense[(size_t)y * s->dnx + x] != -1;
    }
    return hash_lookup(s, ix, iy) >= 0;
}

/* The flood fill over the dense map, by cells: a cell holds -1 (no contact node), a hit >= 0 (a
   contact node not reached yet) or -2 - patch (reached), so a node under two bodies is one node
   and no other array is looked up per neighbour. From each hit's cell not reached yet, in hit
   order, the cells 4-connected to it, counting A (cells) and P (edges to cells out of contact). */
static void flood_dense(td_soil *s, int total)
{
    int32_t *d = s->dense, *stack = s->stack;
    const int32_t step[4] = {1, -1, s->dnx, -s->dnx};
    for (int k = 0; k < total; ++k) {
        int32_t c0 = s->cell_of[k];
        if (d[c0] < 0) continue;
        int32_t patch = s->patches++, code = -2 - patch, top = 0, area = 0, edges = 0;
        d[c0] = code;
        stack[top++] = c0;
        while (top > 0) {
            int32_t c = stack[--top];
            ++area;
            for (int q = 0; q < 4; ++q) {
                int32_t o = c + step[q], v = d[o];
                if (v == -1) ++edges;
                else if (v >= 0) d[o] = code, stack[top++] = o;
            }
        }
        s->patch_b[patch] = edges > 0 ? 2.0 * area * s->h / edges : s->h;
    }
    for (int k = 0; k < total; ++k) s->hit_patch[k] = -2 - d[s->cell_of[k]];
}

/* The same over the hash map, by first hits (first[k]: the first hit at k's node) */
static void flood_hash(td_soil *s, int total)
{
    static const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
    for (int k = 0; k < total; ++k) s->patch_of[k] = -1;
    for (int k = 0; k < total; ++k) {
        if (s->first[k] != k || s->patch_of[k] >= 0) continue;
        int32_t patch = s->patches++, top = 0, area = 0, edges = 0;
        s->patch_of[k] = patch;
        s->stack[top++] = k;
        while (top > 0) {
            int32_t g = s->stack[--top];
            ++area;
            for (int q = 0; q < 4; ++q) {
                int32_t o = hash_lookup(s, s->hit_xy[2 * g] + dx[q], s->hit_xy[2 * g + 1] + dy[q]);
                if (o < 0) ++edges;
                else if (s->patch_of[o] < 0) s->patch_of[o] = patch, s->stack[top++] = o;
            }
        }
        s->patch_b[patch] = edges > 0 ? 2.0 * area * s->h / edges : s->h;
    }
    for (int k = 0; k < total; ++k) s->hit_patch[k] = s->patch_of[s->first[k]];
}

/* The contact patches of all hits and each one's b = 2 A / P (A = nodes h^2, P = edges to nodes out
   of contact h): global hit k's patch is hit_patch[k] (body_forces reads it for the hits without
   a b). Reads only the bodies' hit_xy and hit boxes; what the bodies' threads read of it
   (hit_patch, patch_b) is written in tight loops, the rest is the labelling thread's own. */
static void patches(td_soil *s)
{
    int total = 0;
    int32_t x0 = INT32_MAX, x1 = INT32_MIN, y0 = INT32_MAX, y1 = INT32_MIN;
    for (int b = 0; b < s->body_count; ++b) {
        const soil_body *sb = &s->bodies[b];
        s->hit_k0[b] = total, total += sb->hit_count;
        if (sb->hit_count == 0) continue;
        if (sb->hit_box[0] < x0) x0 = sb->hit_box[0];
        if (sb->hit_box[1] > x1) x1 = sb->hit_box[1];
        if (sb->hit_box[2] < y0) y0 = sb->hit_box[2];
        if (sb->hit_box[3] > y1) y1 = sb->hit_box[3];
    }
    s->hit_k0[s->body_count] = total;
    s->contact_nodes = total;
    s->patches = 0;
    if (total == 0) return;
    s->dnx = 0;
    if (total > s->global_capacity) {
        int cap = td_grow_capacity(s->global_capacity, total);
        s->hit_xy = td_realloc(s->hit_xy, (size_t)cap * 2 * sizeof *s->hit_xy);
        s->first = td_realloc(s->first, (size_t)cap * sizeof *s->first);
        s->cell_of = td_realloc(s->cell_of, (size_t)cap * sizeof *s->cell_of);
        s->patch_of = td_realloc(s->patch_of, (size_t)cap * sizeof *s->patch_of);
        s->hit_patch = td_realloc(s->hit_patch, (size_t)cap * sizeof *s->hit_patch);
        s->stack = td_realloc(s->stack, (size_t)cap * sizeof *s->stack);
        s->patch_b = td_realloc(s->patch_b, (size_t)cap * sizeof *s->patch_b);
        s->global_capacity = cap;
    }
    /* the node map: the hits' bounding box (one row and column more each side) as a dense grid when
       it is at most a few times the hits (a vehicle's tracks), else the hash (bodies far apart) */
    double cells = (double)(x1 - x0 + 3) * (double)(y1 - y0 + 3);
    if (cells <= 8.0 * total + 65536.0) {
        s->dx0 = x0 - 1, s->dy0 = y0 - 1;
        s->dnx = x1 - x0 + 3, s->dny = y1 - y0 + 3;
        int n = s->dnx * s->dny;
        if (n > s->dense_capacity) {
            td_free(s->dense);
            s->dense = td_alloc((size_t)n * sizeof *s->dense);
            s->dense_capacity = n;
        }
        for (int i = 0; i < n; ++i) s->dense[i] = -1;
        int k = 0;
        for (int b = 0; b < s->body_count; ++b) {
            const soil_body *sb = &s->bodies[b];
            for (int i = 0; i < sb->hit_count; ++i, ++k) {
                int32_t cell = (sb->hit_xy[2 * i + 1] - s->dy0) * s->dnx + (sb->hit_xy[2 * i] - s->dx0);
                s->dense[cell] = k;
                s->cell_of[k] = cell;
            }
        }
        flood_dense(s, total);
        return;
    }
    int k = 0;
    for (int b = 0; b < s->body_count; ++b) {
        const soil_body *sb = &s->bodies[b];
        memcpy(s->hit_xy + 2 * k, sb->hit_xy, (size_t)sb->hit_count * 2 * sizeof *s->hit_xy);
        k += sb->hit_count;
    }
    int size = 64;
    while (size < 2 * total) size *= 2;
    if (size > s->node_table_size) {
        td_free(s->node_table);
        s->node_table = td_alloc((size_t)size * sizeof *s->node_table);
        s->node_table_size = size;
    }
    for (int i = 0; i < s->node_table_size; ++i) s->node_table[i] = -1;
    uint32_t mask = (uint32_t)s->node_table_size - 1u;
    for (k = 0; k < total; ++k) {
        int32_t ix = s->hit_xy[2 * k], iy = s->hit_xy[2 * k + 1];
        s->first[k] = k;
        uint32_t slot = node_hash(ix, iy) & mask;
        for (;; slot = (slot + 1u) & mask) {
            int32_t g = s->node_table[slot];
            if (g < 0) {
                s->node_table[slot] = k;
                break;
            }
            if (s->hit_xy[2 * g] == ix && s->hit_xy[2 * g + 1] == iy) {
                s->first[k] = g;
                break;
            }
        }
    }
    flood_hash(s, total);
}

/* ---- step 4: forces ------------------------------------------------------------------------------- */

/* r x v for the rows: out = r x a */
static inline td_vec3 cross(td_vec3 a, td_vec3 b) { return v3_cross(a, b); }

static inline soil_yield hit_yield(const td_soil_params *p, const soil_hit *ht)
{
    return (soil_yield){ht->ix, ht->iy, soil_plastic_sinkage(p, ht->z, ht->p_bekker)};
}

static void body_forces(td_soil *s, const td_world *w, soil_body *sb, bool want_jac, bool compact)
{
    const td_soil_params *p = &s->spec.params;
    const double A = s->h * s->h, tphi = tan(p->phi);
    const td_body_state *bs = &w->state[sb->body];
    td_vec3 F = v3_zero(), T = v3_zero();
    sb->has_jac = want_jac && sb->hit_count > 0;
    double S_sum[64];   /* N    per shape of the body: the shear strengths of its nodes, summed */
    td_vec3 Sr_sum[64]; /* N*m  and their moments */
    if (sb->has_jac) {
        memset(&sb->jac, 0, sizeof sb->jac);
        int n = sb->shape_count < 64 ? sb->shape_count : 64;
        for (int k = 0; k < n; ++k) S_sum[k] = 0.0, Sr_sum[k] = v3_zero();
    }
    /* the divisions for Bekker's modulus and the normal's vertical part repeat along a shape's
       nodes (one b, one face): made when they change */
    double b_of_k = -1.0, k = 0.0, nz_of_inv = 0.0, inv_nz = 0.0;
    const int32_t k0 = s->hit_k0[sb - s->bodies];  /* its first global hit, when it was labelled */
    int n_plastic = 0;
    for (int i = 0; i < sb->hit_count; ++i) {
        soil_hit *ht = &sb->hits[i];
        soil_shape *ss = &s->shapes[ht->shape];
        if (ht->b == 0.0) ht->b = s->patch_b[s->hit_patch[k0 + i]];  /* labelled (step 2) */
        if (ss->b_last == 0.0) ss->b_last = ht->b;  /* the b of the shape's first hit (its own body's) */
        if (ht->b != b_of_k) b_of_k = ht->b, k = soil_bekker_modulus(p, ht->b);
        const td_soil_node_state st = soil_node_pressure(p, &s->pw, k, ht->z, ht->zp, ht->zdot, sb->has_jac);
        ht->p_bekker = st.p_bekker;
        sb->plastic[n_plastic] = i, n_plastic += st.is_plastic;
        double pr = st.p;
        if (!(pr > 0.0)) continue;
        td_vec3 n = ht->n;
        const double nz = soil_face_nz(n.z);
        const bool is_steep = !(n.z < SOIL_FACE_NZ);
        if (nz != nz_of_inv) nz_of_inv = nz, inv_nz = 1.0 / nz;
        td_vec3 m = v3_scale(n, inv_nz);             /* along -n, unit vertical part (steep: less) */
        double S = A * (p->c + pr * tphi);
        td_vec3 g3 = v3(ss->g[0], ss->g[1], 0.0);
        td_vec3 Fi = v3_sub(v3_scale(m, A * pr), v3_scale(g3, S));
        td_vec3 r = v3_sub(ht->X, bs->x);
        F = v3_add(F, Fi);
        T = v3_add(T, cross(r, Fi));
        if (!sb->has_jac) continue;
        /* derivatives over 12 columns: dx (0-2), dtheta (3-5), dv (6-8), dw (9-11) */
        double dz[12] = {0}, dzd[12] = {0}, dp[12];
        td_vec3 rn = cross(r, n);
        for (int k = 0; k < 3; ++k) {
            dz[k] = -v3_comp(n, k) / n.z;           /* sinkage: -(n . dP)/n_z, dP = dx - [r]x dtheta */
            dz[3 + k] = -v3_comp(rn, k) / n.z;
        }
        /* zdot = -(n . v_P)/n_z, v_P = v + w x r the body's velocity at X: r = X - x_b moves with
           X (vertically, by -dz) and the centre; a face's normal turns with the body (dn = -[n]x
           dtheta; a cylinder's side and a sphere are approximated so) */
        td_vec3 vp = v3_add(bs->v, cross(bs->w, r));
        td_vec3 nw = cross(n, bs->w), vn = cross(vp, n), en = cross(v3(0.0, 0.0, 1.0), n);
        double N = v3_dot(n, vp);
        for (int k = 0; k < 6; ++k) {
            /* (n x w) . dr, dr = -e_z dz - [I | 0] */
            double ndr = -nw.z * dz[k] - (k < 3 ? v3_comp(nw, k) : 0.0);
            dzd[k] = -ndr / nz;
        }
        for (int k = 0; k < 3; ++k) {
            dzd[3 + k] += v3_comp(vn, k) / nz - (is_steep ? 0.0 : N * v3_comp(en, k) / (nz * nz));
            dzd[6 + k] = -v3_comp(n, k) / nz;
            dzd[9 + k] = -v3_comp(rn, k) / nz;
        }
        for (int k = 0; k < 12; ++k) dp[k] = st.dp_dz * dz[k] + st.dp_dzdot * dzd[k];
        /* dm/dtheta for a body-fixed normal: (I - m e_z^T)(-[n]x)/n_z (steep: n_z held) */
        td_mat3 P = is_steep ? m3_identity() : m3_sub(m3_identity(), m3_outer(m, v3(0.0, 0.0, 1.0)));
        td_mat3 dm = m3_scale(m3_mul(P, m3_skew(n)), -1.0 / nz);
        /* per node: dF = c1 (x) dp + A p dm (theta columns), dT = [r]x dF + (F_i x e_z) (x) dz (+ [F]x
           on the position columns, and the shear's velocity terms, once per body and shape below) */
        td_vec3 c1 = v3_scale(v3_sub(m, v3_scale(g3, tphi)), A), rc1 = cross(r, c1);
        double J[6][12];  /* rows: force, torque; this node's part, added in below */
        for (int k = 0; k < 12; ++k) {
            J[0][k] = c1.x * dp[k], J[1][k] = c1.y * dp[k], J[2][k] = c1.z * dp[k];
            J[3][k] = rc1.x * dp[k], J[4][k] = rc1.y * dp[k], J[5][k] = rc1.z * dp[k];
        }
        td_mat3 pdm = m3_scale(dm, A * pr), rpdm = m3_mul(m3_skew(r), pdm);
        for (int q = 0; q < 3; ++q)
            for (int k = 0; k < 3; ++k) J[q][3 + k] += pdm.m[q][k], J[3 + q][3 + k] += rpdm.m[q][k];
        for (int k = 0; k < 6; ++k) J[3][k] += Fi.y * dz[k], J[4][k] -= Fi.x * dz[k];  /* (F x e_z) dz */
        for (int q = 0; q < 6; ++q)
            for (int k = 0; k < 6; ++k) sb->jac.K[q][k] += J[q][k], sb->jac.D[q][k] += J[q][6 + k];
        /* the shear's dependence on the slip increment, -S h G dv_c, is the same matrix for every
           node of the shape: its sums of S and S r are kept, and the matrix applied once */
        int ls = ht->shape - sb->shape_first;
        if (ls < 64) S_sum[ls] += S, Sr_sum[ls] = v3_madd(Sr_sum[ls], r, S);
    }
    if (sb->has_jac) {
        /* -[F]x dr on the position columns, dr = -[I | 0] (the vertical part is in the nodes) */
        td_mat3 Fx = m3_skew(F);
        for (int q = 0; q < 3; ++q)
            for (int k = 0; k < 3; ++k) sb->jac.K[3 + q][k] += Fx.m[q][k];
        int n = sb->shape_count < 64 ? sb->shape_count : 64;
        for (int ls = 0; ls < n; ++ls) {
            if (!(S_sum[ls] != 0.0)) continue;
            const soil_shape *ss = &s->shapes[sb->shape_first + ls];
            /* dv_c = [0, -[w]x[rc]x, I, -[rc]x] (xy rows used), dg = G h dv_c */
            td_mat3 Wr = m3_scale(m3_mul(m3_skew(bs->w), m3_skew(ss->rc)), -1.0);
            td_mat3 Rc = m3_scale(m3_skew(ss->rc), -1.0);
            double Q[3][12] = {{0}};  /* h G3 dv_c */
            for (int a = 0; a < 2; ++a)
                for (int k = 3; k < 12; ++k) {
                    double dvc0, dvc1;
                    if (k < 6) dvc0 = Wr.m[0][k - 3], dvc1 = Wr.m[1][k - 3];
                    else if (k < 9) dvc0 = (k - 6 == 0), dvc1 = (k - 6 == 1);
                    else dvc0 = Rc.m[0][k - 9], dvc1 = Rc.m[1][k - 9];
                    Q[a][k] = s->h_step * (ss->G[2 * a] * dvc0 + ss->G[2 * a + 1] * dvc1);
                }
            td_mat3 Srx = m3_skew(Sr_sum[ls]);
            for (int k = 0; k < 12; ++k) {
                double(*M)[12] = k < 6 ? sb->jac.K : sb->jac.D;
                int col = k < 6 ? k : k - 6;
                for (int q = 0; q < 3; ++q) {
                    M[q][col] -= S_sum[ls] * Q[q][k];
                    M[3 + q][col] -= Srx.m[q][0] * Q[0][k] + Srx.m[q][1] * Q[1][k] + Srx.m[q][2] * Q[2][k];
                }
            }
        }
    }
    sb->force = F;
    sb->torque = T;
    /* the commit's list, in a loop of its own (the commit's thread read its lines: as hit_xy); on one
       thread nothing is shared and the commit reads the hits themselves */
    sb->yield_count = n_plastic;
    sb->is_compact = compact;
    if (!compact) return;
    TD_RESERVE(sb->yields, sb->yield_capacity, n_plastic);
    for (int j = 0; j < n_plastic; ++j) sb->yields[j] = hit_yield(p, &sb->hits[sb->plastic[j]]);
}

/* Step 3 for one body's shapes: the trial shear, the slip increment h v_c (v_c the shape centre's
   horizontal velocity) through the elastic-plastic Janosi law from the committed state. */
static void body_shear(td_soil *s, const td_world *w, const soil_body *sb, double h)
{
    const td_body_state *bs = &w->state[sb->body];
    for (int k = 0; k < sb->shape_count; ++k) {
        soil_shape *ss = &s->shapes[sb->shape_first + k];
        if (ss->contact_count == 0) continue;  /* off the soil: its g is not read, the commit resets it */
        td_vec3 vc = v3_add(bs->v, v3_cross(bs->w, ss->rc));
        double d[2] = {h * vc.x, h * vc.y};
        janosi_return(ss->g0, ss->j0, d, s->spec.params.K, ss->g, &ss->j, ss->G);
    }
}

/* Step 1 and, once the body's hits have their b, 3 and 4 and the b held for the step's iterates
   (each shape's b_hold, written by the thread that owns the body, as its other fields). */
static void body_finish(td_soil *s, const td_world *w, soil_body *sb, double h, bool want_jac, bool compact)
{
    body_shear(s, w, sb, h);
    body_forces(s, w, sb, want_jac, compact);
    for (int k = 0; k < sb->shape_count; ++k) {
        soil_shape *ss = &s->shapes[sb->shape_first + k];
        if (s->is_fresh || ss->b_hold == 0.0) ss->b_hold = ss->b_last;
    }
}

/* The thread of body b among nt: the bodies split into contiguous runs of about equal work (its
   hits at the last evaluation plus a share for its window: split_w is their prefix sum), the same
   run for the footprints and the forces and, as the hits change little between evaluations, from
   one evaluation to the next. So a body's hits are written and read by one core: a line of them
   the other core has read costs the writer ~100 ns to take back (docs/soil.md, "Two threads"),
   which dynamic scheduling paid on every body that changed threads. */
static inline int body_thread(const td_soil *s, int b, int nt)
{
    int64_t total = s->split_w[s->body_count], mid2 = s->split_w[b] + s->split_w[b + 1];  /* twice its middle */
    int t = total > 0 ? (int)(mid2 * nt / (2 * total)) : 0;
    return t < nt ? t : nt - 1;
}

/* soil_evaluate's passes 1-4, run by every thread of a team (or by one thread alone: the barriers
   and the master section then stand for themselves). */
static void soil_evaluate_team(td_soil *s, td_world *w, double h, bool want_jac, bool *need)
{
#ifdef _OPENMP
    const int t = omp_get_thread_num(), nt = omp_get_num_threads();
#else
    const int t = 0, nt = 1;
#endif
    /* 1. footprints (each thread writes only its bodies' hits and shapes; tiles are only read);
       a body whose hits all have their b (given, or held over the step) goes on at once to
       its shear (3) and forces (4), while its hits are in the cache: the same sums in the same
       order as when they come after step 2 */
    for (int b = 0; b < s->body_count; ++b) {
        if (body_thread(s, b, nt) != t) continue;
        soil_body *sb = &s->bodies[b];
        body_footprint(s, w, sb);
        if (!sb->needs_patches) body_finish(s, w, sb, h, want_jac, nt > 1);
    }
#pragma omp barrier
    /* 2. patches and their b; within a step (between commits) a shape keeps the b it had
       first, so the labelling is needed only when a shape without one touches the soil (the
       footprint set the b of every hit that has one); with Bekker's b given there are no
       patches to label (bulldozing labels them itself when on) */
#pragma omp master
    {
        int total = 0;
        for (int b = 0; b < s->body_count; ++b) total += s->bodies[b].hit_count, *need |= s->bodies[b].needs_patches;
        if (s->spec.plate_width > 0.0) s->patches = 0;
        else if (s->is_fresh && total == 0) *need = true;  /* (no hits: no patches, counted so) */
        if (*need) patches(s);
        else s->contact_nodes = total;
        s->is_map_stale = !*need;
    }
#pragma omp barrier
    /* 3. and 4. for the bodies that waited for their b */
    if (*need)
        for (int b = 0; b < s->body_count; ++b) {
            if (body_thread(s, b, nt) != t) continue;
            soil_body *sb = &s->bodies[b];
            if (sb->needs_patches) body_finish(s, w, sb, h, want_jac, nt > 1);
        }
}

void soil_evaluate(td_soil *s, td_world *w, double h, bool want_jac)
{
    s->h_step = h;
    for (int b = 0; b < s->body_count; ++b) s->split_w[b + 1] = s->split_w[b] + s->bodies[b].hit_count + 32;
    bool need = false;
    /* One parallel region (a fork and join of the team costs a few us, the labelling between the
       passes is a barrier instead); each body on its thread (body_thread). */
    if (td_team(s->body_count >= 8 && s->contact_nodes >= SOIL_PARALLEL_NODES)) {
#pragma omp parallel
        soil_evaluate_team(s, w, h, want_jac, &need);
    } else {
        soil_evaluate_team(s, w, h, want_jac, &need);
    }
    /* 5. onto the bodies, in body order */
    s->jac_count = 0;
    for (int b = 0; b < s->body_count; ++b) {
        soil_body *sb = &s->bodies[b];
        if (sb->hit_count == 0) continue;
        td_body_load *l = &w->load[sb->body];
        l->force = v3_add(l->force, sb->force);
        l->torque = v3_add(l->torque, sb->torque);
        l->contact_force = v3_add(l->contact_force, sb->force);
        if (sb->has_jac && w->bodies[sb->body].kind == TD_BODY_DYNAMIC) s->jac_bodies[s->jac_count++] = b;
    }
    s->is_fresh = false;
    s->has_evaluation = true;
}

/* ---- commit ------------------------------------------------------------------------------------ */

/* Bulldozing: the volume this commit pressed down under body sb, times the share, piled evenly on
   the nodes 4-adjacent to the contact nodes that are not in contact themselves (the ring). */
static void bulldoze(td_soil *s, const soil_body *sb, double volume)
{
    if (!(volume > 0.0)) return;
    static const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
    int ring = 0;
    for (int pass = 0; pass < 2; ++pass) {
        double dz = pass == 1 && ring > 0 ? volume / (ring * s->h * s->h) : 0.0;
        for (int i = 0; i < sb->hit_count; ++i) {
            const soil_hit *ht = &sb->hits[i];
            for (int d = 0; d < 4; ++d) {
                int32_t x = ht->ix + dx[d], y = ht->iy + dy[d];
                if (x < s->ix_min || x > s->ix_max || y < s->iy_min || y > s->iy_max) continue;
                if (node_in_contact(s, x, y)) continue;
                /* a ring node next to several contact nodes takes a share per neighbour */
                if (pass == 0) ++ring;
                else {
                    double *zp = node_slot(s, x, y);
                    *zp -= dz;
                    if (-*zp > s->pile_max) s->pile_max = -*zp;
                }
            }
        }
        if (ring == 0) return;
    }
}

/* A node sunk past sink_bound (or to NaN): named with its indices, coordinates and the body. */
static td_status soil_fault(const td_soil *s, const td_world *w, const soil_body *sb, const soil_yield *ht, td_error *err)
{
    const char *body = w->bodies[sb->body].name;
    const double zp = ht->zp;
    if (!isfinite(zp))
        return td_error_set(err, TD_ERR_RUNTIME,
                            "soil node (%d, %d) at (%.4g, %.4g) m under body '%s' got a non-finite sinkage (%g) at "
                            "t = %.6g s: check the soil's parameters (k_c, k_phi, n)",
                            (int)ht->ix, (int)ht->iy, ht->ix * s->h, ht->iy * s->h, body, zp, w->time);
    const bool given = s->spec.max_sinkage > 0.0;
    return td_error_set(err, TD_ERR_RUNTIME,
                        "soil node (%d, %d) at (%.4g, %.4g) m under body '%s' sank %.4g m at t = %.6g s, deeper than "
                        "%s (%.4g m)%s",
                        (int)ht->ix, (int)ht->iy, ht->ix * s->h, ht->iy * s->h, body, zp, w->time,
                        given ? "terrain.soil.max_sinkage" : "the largest shape pressing the soil is long", s->sink_bound,
                        given ? "" : ": the soil no longer carries the load (k_c, k_phi too small for it?), or the "
                                     "machine sinks deeper than its parts: give terrain.soil.max_sinkage if it may");
}

td_status soil_commit(td_soil *s, td_world *w, td_error *err)
{
    if (!s->has_evaluation) return TD_OK;
    s->has_evaluation = false;
    s->is_fresh = true;
    for (int b = 0; b < s->body_count; ++b)
        if (s->bodies[b].is_clipped)
            return td_error_set(err, TD_ERR_RUNTIME,
                                "body '%s' reached the edge of the soil patch (x [%g, %g] m, y [%g, %g] m) at t = %.6g s: "
                                "widen terrain.soil's x_min ... y_max",
                                w->bodies[s->bodies[b].body].name, s->spec.x_min, s->spec.x_max, s->spec.y_min,
                                s->spec.y_max, w->time);
    const double A = s->h * s->h;
    if (s->spec.bulldozing > 0.0 && s->is_map_stale) patches(s);  /* the ring needs this evaluation's map */
    int32_t tile_x = INT32_MIN, tile_y = INT32_MIN, tile = -1;  /* the last tile (hits run along rows) */
    for (int b = 0; b < s->body_count; ++b) {
        soil_body *sb = &s->bodies[b];
        double volume = 0.0;
        for (int i = 0; i < sb->yield_count; ++i) {  /* the compact list, or the hits on one thread */
            const soil_yield y = sb->is_compact ? sb->yields[i] : hit_yield(&s->spec.params, &sb->hits[sb->plastic[i]]);
            if (!(y.zp <= s->sink_bound)) return soil_fault(s, w, sb, &y, err);
            int32_t tx = floor_div16(y.ix), ty = floor_div16(y.iy);
            if (tx != tile_x || ty != tile_y) tile = (int32_t)(tile_get(s, tx, ty) - s->tiles), tile_x = tx, tile_y = ty;
            double *slot = &s->tiles[tile].zp[(y.iy - ty * SOIL_TILE) * SOIL_TILE + (y.ix - tx * SOIL_TILE)];
            if (y.zp > *slot) {
                volume += (y.zp - *slot) * A;
                *slot = y.zp;
            }
        }
        if (s->spec.bulldozing > 0.0 && sb->hit_count > 0) bulldoze(s, sb, s->spec.bulldozing * volume);
    }
    for (int i = 0; i < s->shape_count; ++i) {
        soil_shape *ss = &s->shapes[i];
        if (ss->contact_count > 0) ss->g0[0] = ss->g[0], ss->g0[1] = ss->g[1], ss->j0 = ss->j;
        else ss->g0[0] = ss->g0[1] = ss->j0 = 0.0;  /* out of the soil: the next entry shears afresh */
    }
    return TD_OK;
}

/* ---- queries ------------------------------------------------------------------------------------ */

int soil_jacobian_count(const td_soil *s) { return s->jac_count; }
int soil_jacobian_body(const td_soil *s, int k) { return s->bodies[s->jac_bodies[k]].body; }
const td_pair_jacobian *soil_jacobian(const td_soil *s, int k) { return &s->bodies[s->jac_bodies[k]].jac; }

int soil_load_count(const td_soil *s) { return s->body_count; }

int soil_load(const td_soil *s, int k, td_vec3 *force, td_vec3 *torque)
{
    const soil_body *sb = &s->bodies[k];
    bool on = sb->hit_count > 0;  /* as step 5 of soil_evaluate applies them */
    *force = on ? sb->force : v3_zero();
    *torque = on ? sb->torque : v3_zero();
    return sb->body;
}

td_soil_stats soil_stats(const td_soil *s)
{
    td_soil_stats st;
    st.tiles = s->tile_count;
    st.stored_nodes = (int64_t)s->tile_count * SOIL_TILE_NODES;
    st.bytes = (double)s->tile_count * sizeof(soil_tile) + (double)s->table_size * sizeof(int32_t);
    st.contact_nodes = s->contact_nodes;
    st.patches = s->patches;
    return st;
}

double soil_max_plastic_sinkage(const td_soil *s)
{
    double deepest = 0.0;
    for (int t = 0; t < s->tile_count; ++t)
        for (int i = 0; i < SOIL_TILE_NODES; ++i) deepest = fmax(deepest, s->tiles[t].zp[i]);
    return deepest;
}

double soil_sinkage_bound(const td_soil *s) { return s->sink_bound; }

double soil_sinkage_at(const td_soil *s, double x, double y)
{
    return node_zp(s, (int32_t)lround(x / s->h), (int32_t)lround(y / s->h));
}

double soil_shape_shear(const td_soil *s, int shape, double g[2])
{
    g[0] = g[1] = 0.0;
    for (int i = 0; i < s->shape_count; ++i)
        if (s->shapes[i].shape == shape) {
            g[0] = s->shapes[i].g0[0], g[1] = s->shapes[i].g0[1];
            return s->shapes[i].j0;
        }
    return 0.0;
}

double soil_shape_patch_b(const td_soil *s, int shape)
{
    for (int i = 0; i < s->shape_count; ++i)
        if (s->shapes[i].shape == shape) return s->shapes[i].b_last;
    return 0.0;
}

const td_soil_params *soil_params(const td_soil *s) { return &s->spec.params; }

/* ---- checkpoints -------------------------------------------------------------------------------- */

/* The soil between steps (docs/checkpoints.md): the tiles in their order with the hash as it lies
   (so lookups probe the same slots), the per-shape Janosi state (committed shear path and
   mobilised vector, the held patch size and the last evaluation's values the sensors read), the
   bodies' last wrenches, the pile height and the flags. The hits and the patch maps are rebuilt by
   the next evaluation before anything reads them. */
void soil_state_write(const td_soil *s, td_state_out *out)
{
    state_out_i64(out, s->tile_count);
    for (int t = 0; t < s->tile_count; ++t) {
        state_out_bytes(out, &s->tiles[t].tx, sizeof s->tiles[t].tx);
        state_out_bytes(out, &s->tiles[t].ty, sizeof s->tiles[t].ty);
        state_out_bytes(out, s->tiles[t].zp, sizeof s->tiles[t].zp);
    }
    state_out_array(out, s->table, sizeof *s->table, s->table_size);
    state_out_array(out, s->shapes, sizeof *s->shapes, s->shape_count);
    state_out_i64(out, s->body_count);
    for (int b = 0; b < s->body_count; ++b) {
        const soil_body *sb = &s->bodies[b];
        state_out_bytes(out, &sb->force, sizeof sb->force);
        state_out_bytes(out, &sb->torque, sizeof sb->torque);
        state_out_u32(out, sb->is_clipped);
    }
    state_out_f64(out, s->pile_max);
    state_out_f64(out, s->h_step);
    state_out_i64(out, s->contact_nodes);
    state_out_i64(out, s->patches);
    state_out_u32(out, s->is_fresh);
    state_out_u32(out, s->is_map_stale);
    state_out_u32(out, s->has_evaluation);
}

td_status soil_state_read(td_soil *s, td_state_in *in)
{
    int64_t tiles = state_in_count(in, 0, INT32_MAX / 2, "soil.tiles");
    soil_tile *t = tiles > 0 && state_in_ok(in) && (size_t)tiles <= (in->len - in->pos) / sizeof(soil_tile)
                       ? td_alloc((size_t)tiles * sizeof *t)
                       : NULL;
    if (tiles > 0 && !t && state_in_ok(in)) state_in_fail(in, "soil: truncated in its tiles");
    for (int64_t k = 0; k < tiles && state_in_ok(in); ++k) {
        state_in_bytes(in, &t[k].tx, sizeof t[k].tx);
        state_in_bytes(in, &t[k].ty, sizeof t[k].ty);
        state_in_bytes(in, t[k].zp, sizeof t[k].zp);
    }
    int64_t table_size = 0;
    int32_t *table = state_in_array_alloc(in, sizeof(int32_t), INT32_MAX / 2, &table_size, "soil.hash");
    /* the hash must be a power of two at most half full, naming tiles that exist, each once */
    if (state_in_ok(in) && (table_size & (table_size - 1)) != 0) state_in_fail(in, "soil: the tile hash size is not a power of two");
    if (state_in_ok(in) && 2 * tiles > table_size && tiles > 0) state_in_fail(in, "soil: the tile hash is over half full");
    int64_t used = 0;
    for (int64_t k = 0; k < table_size && state_in_ok(in); ++k) {
        if (table[k] >= tiles || table[k] < -1) state_in_fail(in, "soil: the tile hash names tile %d of %lld", table[k], (long long)tiles);
        used += table[k] >= 0;
    }
    if (state_in_ok(in) && used != tiles) state_in_fail(in, "soil: the tile hash holds %lld of %lld tiles", (long long)used, (long long)tiles);
    soil_shape *shapes = td_alloc((size_t)(s->shape_count > 0 ? s->shape_count : 1) * sizeof *shapes);
    state_in_array(in, shapes, sizeof *shapes, s->shape_count, "soil.shapes");
    for (int i = 0; i < s->shape_count && state_in_ok(in); ++i)
        if (shapes[i].shape != s->shapes[i].shape || shapes[i].body != s->shapes[i].body)
            state_in_fail(in, "soil.shapes[%d]: another shape than the case's", i);
    if (state_in_i64(in) != s->body_count && state_in_ok(in)) state_in_fail(in, "soil: another count of bodies on the soil than the case's");
    td_vec3 *wrench = td_alloc((size_t)(2 * s->body_count + 1) * sizeof *wrench);
    bool *clipped = td_alloc((size_t)(s->body_count + 1) * sizeof *clipped);
    for (int b = 0; b < s->body_count && state_in_ok(in); ++b) {
        state_in_bytes(in, &wrench[2 * b], sizeof *wrench);
        state_in_bytes(in, &wrench[2 * b + 1], sizeof *wrench);
        clipped[b] = state_in_u32(in) != 0;
    }
    double pile_max = state_in_f64(in), h_step = state_in_f64(in);
    int64_t contact_nodes = state_in_count(in, 0, INT32_MAX, "soil.contact_nodes");
    int64_t patches = state_in_count(in, 0, INT32_MAX, "soil.patches");
    bool is_fresh = state_in_u32(in) != 0, is_map_stale = state_in_u32(in) != 0, has_evaluation = state_in_u32(in) != 0;
    if (!state_in_ok(in)) {
        td_free(t);
        td_free(table);
        td_free(shapes);
        td_free(wrench);
        td_free(clipped);
        return TD_ERR_INPUT;
    }
    td_free(s->tiles);
    s->tiles = t;
    s->tile_count = s->tile_capacity = (int)tiles;
    td_free(s->table);
    s->table = table;
    s->table_size = (int)table_size;
    if (s->shape_count > 0) memcpy(s->shapes, shapes, (size_t)s->shape_count * sizeof *shapes);
    for (int b = 0; b < s->body_count; ++b) {
        s->bodies[b].force = wrench[2 * b];
        s->bodies[b].torque = wrench[2 * b + 1];
        s->bodies[b].is_clipped = clipped[b];
    }
    s->pile_max = pile_max;
    s->h_step = h_step;
    s->contact_nodes = (int)contact_nodes;
    s->patches = (int)patches;
    s->is_fresh = is_fresh;
    s->is_map_stale = is_map_stale;
    s->has_evaluation = has_evaluation;
    td_free(shapes);
    td_free(wrench);
    td_free(clipped);
    return TD_OK;
}

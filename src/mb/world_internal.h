/* src/mb/world_internal.h: the layout of the world, for engine files and tests only (STYLE 3).
 * cli, io and analytic code use world.h.
 *
 * Bodies are few (a track has tens of shoes), so each body's hot state (pose and velocities) sits
 * in one contiguous array `state` and the cold part (name, mass, motion) in `bodies` beside it.
 * DEM particles are many and live in their own SoA storage (particles.h).
 */
#ifndef TD_WORLD_INTERNAL_H
#define TD_WORLD_INTERNAL_H

#include "collide.h"
#include "element.h"
#include "law.h"
#include "mesh.h"
#include "world.h"

typedef struct td_body {
    char name[TD_NAME_MAX];
    td_body_kind kind;
    double mass;             /* kg */
    double inv_mass;         /* 1/kg, 0 unless dynamic */
    td_mat3 inertia;         /* kg*m^2 body frame, about the centre of mass */
    td_mat3 inv_inertia;     /* body frame, zero unless dynamic */
    td_motion_spec motion;   /* prescribed velocity profile */
    bool compute_mass;       /* mass properties come from the shapes at finalize */
} td_body;

typedef struct td_body_state {
    td_vec3 x;               /* m      centre of mass, world */
    td_quat q;               /* 1      body to world */
    td_vec3 v;               /* m/s    */
    td_vec3 w;               /* rad/s  world */
} td_body_state;

typedef struct td_body_load {
    td_vec3 force;           /* N      accumulated this step, world */
    td_vec3 torque;          /* N*m    about the centre of mass, world */
    td_vec3 contact_force;   /* N      contact part of force (for sensors) */
    td_vec3 accel;           /* m/s^2  linear acceleration of the last step (sensors) */
    td_vec3 alpha;           /* rad/s^2 angular acceleration of the last step */
} td_body_load;

typedef struct td_shape {
    td_shape_spec geom;      /* kind, local pose, material, filter, dimensions */
    int32_t body;            /* owning body index */
    td_vec3 *points;         /* convex hull points (owned copy) */
} td_shape;

/* A material pair's law: the registry row and its resolved params. */
typedef struct td_pair_law {
    int material_a, material_b;
    int law;                 /* index into td_laws */
    void *params;            /* resolved params struct (owned) */
} td_pair_law;

/* A persistent contact point: found by collide, keyed by (shape_a, shape_b, feature); its history
   is carried from step to step by that key (contact.c). */
typedef struct td_contact {
    td_contact_point geo;
    td_vec3 point_a, point_b;  /* m  where the force acts on a and on b this evaluation (both the
                                      contact point, or the points riding on the bodies within an
                                      implicit step: contact.h) */
    int32_t pair_law;        /* index into pair_laws */
    td_contact_input in;
    td_contact_output out;
    double history[TD_HISTORY_MAX];
} td_contact;

struct td_world {
    td_world_spec spec;
    double time;             /* s */
    int64_t step;

    td_material_spec *materials;
    int material_count, material_capacity;

    td_body *bodies;
    td_body_state *state;
    td_body_load *load;
    int body_count, body_capacity;

    td_shape *shapes;
    int shape_count, shape_capacity;

    td_mesh *meshes;
    int mesh_count, mesh_capacity;

    td_pair_law *pair_laws;
    int pair_law_count, pair_law_capacity;
    int32_t *pair_law_of;    /* material_count^2 lookup: pair law index or -1 (built at finalize) */

    td_element *elements;
    int element_count, element_capacity;

    td_collide *collide;
    td_contact_point *found; /* scratch: this step's points from collide */
    int found_capacity;
    td_contact *contacts;    /* sorted by key; swapped with contacts_next each step */
    td_contact *contacts_next;
    int contact_count, contact_capacity, contact_next_capacity;

    /* contact-law batches: scratch reused every step (no allocation once grown) */
    td_contact_input *scratch_in;
    td_contact_output *scratch_out;
    double *scratch_history;
    int32_t *scratch_index;
    td_contact_jacobian *scratch_jac;
    int scratch_capacity;
    bool *trial_active;              /* per contact: depth > 0 at the implicit trial state */
    int trial_active_capacity;
    int32_t *body_points;           /* per body: contact points acting on it this step (rate limit) */
    int body_points_capacity;
    struct td_wrench *element_wrench; /* per element: on a, on b (2 each), computed on threads */
    int64_t contact_point_steps;    /* contact points summed over the steps run */
    int64_t contact_limited_steps[2]; /* of those, points where a rate limit capped the normal
                                          dashpot [0] / the friction [1] */
    int element_wrench_capacity;
    int32_t *element_lane_index;     /* scratch: elements by kind for element_world_apply */
    int element_lane_capacity;

    double *shape_thickness;         /* m  per shape its smallest extent, INFINITY for half-spaces
                                           and meshes: bounds its contacts' depth (fault.c, made at
                                           finalize; beside td_shape, whose size the hot loops index by) */
    double critical_dt;              /* s  smallest critical time found at finalize */
    char critical_what[512];         /* which law or element gives it */

    struct td_implicit *implicit;    /* the implicit integrator's state (implicit.h), or NULL */
    const uint8_t *island_mask;      /* per body: in the island the implicit integrator is stepping
                                        (NULL: every body, the one-island case). The stages then
                                        skip the contacts, elements and loads outside it, so an
                                        island's substeps leave every other body as it was */

    struct td_particles *particles;  /* DEM soil, or NULL */
    bool particles_moved;            /* the DEM stage moved them already (dem_forces_and_move) */
    struct td_terrain *terrain;      /* continuum soil, or NULL */

    td_profile profile;
    bool is_finalized;
};

/* Whether shapes a and b may touch: never on one body, never when both bodies are fixed or
   prescribed, and only when their category/mask filters agree (Box2D's b2ShouldShapesCollide). */
static inline bool world_shapes_can_touch(const td_world *world, int a, int b)
{
    const td_shape *sa = &world->shapes[a], *sb = &world->shapes[b];
    if (sa->body == sb->body) return false;
    if (world->bodies[sa->body].kind != TD_BODY_DYNAMIC && world->bodies[sb->body].kind != TD_BODY_DYNAMIC)
        return false;
    return (sa->geom.category & sb->geom.mask) != 0 && (sb->geom.category & sa->geom.mask) != 0;
}

/* Whether body b takes part in the island being stepped (world->island_mask). Fixed bodies are in
   none (they join nothing). */
static inline bool world_body_in_island(const td_world *world, int b)
{
    return !world->island_mask || (b >= 0 && world->island_mask[b]);
}

/* Whether the island being stepped puts its loads on body b: its own bodies, and the fixed ones,
   which carry every island's share (implicit.c keeps each island's and sums them after the step). */
static inline bool world_body_takes_loads(const td_world *world, int b)
{
    return !world->island_mask || (b >= 0 && (world->island_mask[b] || world->bodies[b].kind == TD_BODY_FIXED));
}

/* Whether a contact or element between bodies a and b belongs to the island being stepped: every
   side that moves in it, and at least one. (A pair between two islands belongs to neither: it
   began inside the step, and implicit.c merges the two and redoes their step.) */
static inline bool world_pair_in_island(const td_world *world, int a, int b)
{
    if (!world->island_mask) return true;
    bool ia = a >= 0 && world->island_mask[a], ib = b >= 0 && world->island_mask[b];
    bool fa = a < 0 || world->bodies[a].kind == TD_BODY_FIXED, fb = b < 0 || world->bodies[b].kind == TD_BODY_FIXED;
    return (ia || ib) && (ia || fa) && (ib || fb);
}

#endif

/* src/core/types.h: the specs (creation data) and ids of the public API.
 *
 * Specs in, world out (STYLE 3): io/case.c fills these plain structs from JSON, tests fill them in
 * C, and world_add_* turn them into engine state. Nothing here knows JSON or FCL.
 * Every physical field is SI and states its unit.
 */
#ifndef TD_TYPES_H
#define TD_TYPES_H

#include <stdbool.h>
#include <stdint.h>

#include "law_common.h"
#include "quat.h"

/* Ids, not pointers (STYLE 3): arrays grow, so keep an id and look the item up where used. */
typedef struct td_body_id { int32_t index; } td_body_id;
typedef struct td_shape_id { int32_t index; } td_shape_id;
typedef struct td_element_id { int32_t index; } td_element_id;
typedef struct td_mesh_id { int32_t index; } td_mesh_id;
typedef struct td_sensor_id { int32_t index; } td_sensor_id;
#define TD_NULL_INDEX (-1)
static inline td_body_id td_body_null(void) { td_body_id id = {TD_NULL_INDEX}; return id; }
static inline bool td_body_is_null(td_body_id id) { return id.index < 0; }

enum { TD_NAME_MAX = 64 };

/* ---- world ---------------------------------------------------------------------------------- */

typedef enum td_planar {
    TD_PLANAR_NONE = 0,  /* full 3-D */
    TD_PLANAR_XZ,        /* motion in the x-z plane: no y translation, rotation about y only */
} td_planar;

/* How bodies are integrated (SPEC 2.1; docs/integrator.md). */
typedef enum td_integrator {
    TD_INTEGRATOR_IMPLICIT = 0,  /* BDF2 with Newton iterations and event-controlled substeps (default) */
    TD_INTEGRATOR_EXPLICIT,      /* symplectic Euler at dt (DEM grains always use it) */
} td_integrator;

/* When the implicit integrator's Newton iterations evaluate the continuum soil (docs/integrator.md). */
typedef enum td_soil_update {
    TD_SOIL_UPDATE_CONVERGED = 0,  /* between evaluations the soil's loads are its last evaluation's,
                                      linearised by its Jacobian; it is evaluated again where the
                                      iterations have converged so, and a substep is accepted only
                                      when a correction with a fresh evaluation is within the tolerance */
    TD_SOIL_UPDATE_EVERY,          /* at every iteration */
} td_soil_update;

typedef struct td_implicit_spec {
    double tolerance;    /* m/s    Newton converges when the last correction of every body's
                                   velocity is below this (angular: this over the body's radius of
                                   gyration) */
    int max_iterations;  /* 1      Newton iterations before the substep is halved */
    double event_depth;  /* m      a point that appears during a substep deeper than this (and
                                   deeper than its pair's points were) makes the substep be redone
                                   at half the size: contacts begin within a small step */
    int max_halvings;    /* 1      smallest substep dt / 2^max_halvings; below it a failed Newton
                                   solve stops the run */
    double error_tolerance;  /* m/s  local error control, 0 = off: a substep whose estimated local
                                   velocity error (BDF2 against the trapezoid over the same substep;
                                   angular: the momentum error over m r_gyr) exceeds this is redone
                                   at half the size, and substeps grow back only where it is below a
                                   tenth of it */
    int soil_update;     /* TD_SOIL_UPDATE_*: when Newton re-evaluates the continuum soil */
} td_implicit_spec;
td_implicit_spec td_implicit_spec_default(void);

typedef struct td_world_spec {
    double dt;           /* s      step size, one for the whole world: the implicit integrator's
                                   macro step (sensors, output), the explicit one's step */
    td_integrator integrator;
    td_implicit_spec implicit;
    td_vec3 gravity;     /* m/s^2  */
    td_planar planar;    /* planar lock for comparison with 2-D models (SPEC 2.1) */
    int threads;         /* OpenMP threads, 0 = OpenMP default */
} td_world_spec;
td_world_spec td_world_spec_default(void);

/* ---- bodies --------------------------------------------------------------------------------- */

/* Prescribed motion by RecurDyn's STEP ramp: the velocity goes smoothly from v0 at t0 to v1 at t1
   and stays there. Angular speed about a world axis and/or linear speed along a world direction.
   The body's other velocity components are held at zero (a kinematic body). */
typedef struct td_motion_spec {
    bool has_angular;
    td_vec3 axis;        /* 1      unit, world */
    double w_t0, w_v0;   /* s, rad/s */
    double w_t1, w_v1;   /* s, rad/s */
    bool has_linear;
    td_vec3 direction;   /* 1      unit, world */
    double v_t0, v_v0;   /* s, m/s */
    double v_t1, v_v1;   /* s, m/s */
} td_motion_spec;

typedef enum td_body_kind {
    TD_BODY_DYNAMIC = 0,
    TD_BODY_FIXED,       /* never moves */
    TD_BODY_PRESCRIBED,  /* velocity from td_motion_spec, pose integrated */
} td_body_kind;

typedef struct td_body_spec {
    char name[TD_NAME_MAX];
    td_body_kind kind;
    double mass;          /* kg       (0 with compute_mass: from shapes and their densities) */
    td_mat3 inertia;      /* kg*m^2   about the centre of mass, body axes */
    bool compute_mass;    /* mass and inertia from the shapes' materials (uniform density) */
    td_vec3 position;     /* m        centre of mass, world */
    td_quat orientation;  /* 1        body to world */
    td_vec3 velocity;     /* m/s      of the centre of mass */
    td_vec3 angular_velocity; /* rad/s world axes */
    td_motion_spec motion;    /* used when kind == TD_BODY_PRESCRIBED */
} td_body_spec;
td_body_spec td_body_spec_default(void);

/* ---- shapes --------------------------------------------------------------------------------- */

typedef enum td_shape_kind {
    TD_SHAPE_SPHERE = 0,
    TD_SHAPE_BOX,
    TD_SHAPE_CYLINDER,   /* axis along local z, centred */
    TD_SHAPE_CAPSULE,    /* axis along local z, centred */
    TD_SHAPE_CONVEX,     /* convex hull of points */
    TD_SHAPE_HALFSPACE,  /* solid side n.x <= offset (local frame) */
    TD_SHAPE_MESH,       /* triangle mesh */
    TD_SHAPE_COUNT
} td_shape_kind;

typedef struct td_shape_spec {
    td_shape_kind kind;
    td_pose local;        /* pose in the body frame (compounds: several shapes on one body) */
    int material;         /* index into the world's materials */
    uint32_t category;    /* collision filter, as Box2D's b2Filter: shapes a and b can touch when */
    uint32_t mask;        /*   (a.category & b.mask) && (b.category & a.mask); default all bits */
    union {
        struct { double radius; } sphere;                    /* m */
        struct { td_vec3 half; } box;                        /* m half extents */
        struct { double radius, half_length; } cylinder;     /* m */
        struct { double radius, half_length; } capsule;      /* m, half length of the segment */
        struct { const td_vec3 *points; int count; } convex; /* m, copied by world_add_shape */
        struct { td_vec3 normal; double offset; } halfspace; /* 1, m */
        struct { td_mesh_id mesh; } mesh;
    } u;
} td_shape_spec;

/* ---- materials and contact laws ------------------------------------------------------------- */

td_shape_spec td_shape_spec_default(td_shape_kind kind);

typedef struct td_material_spec {
    char name[TD_NAME_MAX];
    td_material m;        /* density (kg/m^3), Young's modulus (Pa), Poisson ratio */
} td_material_spec;

/* The law between two materials: the law's registry index (src/mb/law.c) and a params blob of that
   law's params struct, filled by the loader from the law's descriptors. */
typedef struct td_contact_spec {
    int material_a, material_b;
    int law;              /* index into td_laws */
    const void *params;   /* copied by world_add_contact_law */
} td_contact_spec;

/* ---- force elements ------------------------------------------------------------------------- */

/* A force element between two bodies (b may be null: attached to the ground at the world point).
   Anchors and axes are in each body's frame. params is the element kind's params struct
   (src/mb/element.c table), copied. */
typedef struct td_element_spec {
    char name[TD_NAME_MAX];
    int kind;             /* index into td_elements */
    td_body_id a, b;
    td_vec3 anchor_a, anchor_b;  /* m  body frames */
    td_vec3 axis_a, axis_b;      /* 1  body frames: pin / slide / drive axis */
    const void *params;
} td_element_spec;

#endif

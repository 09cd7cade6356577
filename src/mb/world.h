/* src/mb/world.h: the public API of the engine, used by the CLI, io and tests.
 *
 * A world owns every array (bodies, shapes, meshes, materials, contact laws, elements, sensors and,
 * when present, particles and terrain). Build it from specs, step it, query it, destroy it.
 * Ids stay valid for the world's lifetime (nothing is removed during a run).
 */
#ifndef TD_WORLD_H
#define TD_WORLD_H

#include "core/core.h"
#include "core/types.h"
#include "mesh.h"

typedef struct td_world td_world;
struct td_particles;

/* The stages of a step (SPEC 1), each timed into the world's profile for --profile. */
typedef enum td_stage {
    TD_STAGE_BROADPHASE = 0, /* broad- and narrowphase of body shapes (collide_find) */
    TD_STAGE_CONTACTS,       /* history matching and contact laws */
    TD_STAGE_ELEMENTS,       /* bushings, joints, springs, motors */
    TD_STAGE_PARTICLES,      /* DEM: neighbour lists, pair and wall forces */
    TD_STAGE_TERRAIN,        /* continuum soil */
    TD_STAGE_INTEGRATE,      /* symplectic Euler (explicit); DEM grains */
    TD_STAGE_JACOBIAN,       /* implicit: assembling the Jacobian from elements and contacts */
    TD_STAGE_FACTOR,         /* implicit: sparse LU factorisation (KLU) */
    TD_STAGE_SOLVE,          /* implicit: sparse triangular solves */
    TD_STAGE_SENSORS,        /* sampling, filters, statistics */
    TD_STAGE_OUTPUT,         /* series.csv, vtk */
    TD_STAGE_COUNT
} td_stage;

typedef struct td_profile {
    double seconds[TD_STAGE_COUNT];  /* s  wall time spent in each stage */
    int64_t calls[TD_STAGE_COUNT];   /* 1  times each stage ran */
} td_profile;

/* Short names of the stages ("collide", "contacts", ...), for --profile and summary.json. */
extern const char *const td_stage_names[TD_STAGE_COUNT];

td_world *world_create(const td_world_spec *spec);
void world_destroy(td_world *world);

/* Building. Names must be unique per kind; lookups return TD_NULL_INDEX when absent. */
int world_add_material(td_world *world, const td_material_spec *spec);
int world_find_material(const td_world *world, const char *name);
td_body_id world_add_body(td_world *world, const td_body_spec *spec);
td_body_id world_find_body(const td_world *world, const char *name);
td_shape_id world_add_shape(td_world *world, td_body_id body, const td_shape_spec *spec);
td_mesh_id world_add_mesh(td_world *world, const td_mesh *mesh);  /* takes ownership */
void world_add_contact_law(td_world *world, const td_contact_spec *spec);
td_element_id world_add_element(td_world *world, const td_element_spec *spec);
int world_find_element(const td_world *world, const char *name);
/* Registry index (td_elements) of element i. */
int world_element_kind(const td_world *world, int element);

/* Call once after building: computes mass properties from shapes where asked, resolves contact
   laws per material pair, builds the collision objects, and checks dt against the critical step
   of every law and element. A dt above the safe fraction is bad input (TD_ERR_INPUT) with a
   message naming the limiting element and a safe dt. */
td_status world_finalize(td_world *world, td_error *err);

/* Advances one step. A runtime fault (NaN, blow-up) returns TD_ERR_RUNTIME naming the body or
   element and the simulated time. */
td_status world_step(td_world *world, td_error *err);

/* Loads, contact forces and element reports at the current state, without moving anything (the
   state after world_finalize is the assembled one: this shows what it carries). Element states
   (a motor's lag) are left as they were. */
void world_evaluate_loads(td_world *world);

/* What the integrator did over the run so far (summary.json, compare.csv, --profile). */
typedef struct td_integrator_report {
    const char *name;            /* "implicit" (BDF2, Newton, KLU) or "explicit" (symplectic Euler) */
    int64_t substeps;            /* implicit: accepted substeps (= steps when none was split) */
    int64_t rejected_events;     /* implicit: substeps redone because a contact began too deep */
    int64_t rejected_newton;     /* implicit: substeps redone because Newton did not converge */
    int64_t rejected_error;      /* implicit: substeps redone because their local error was too large */
    int64_t iterations;          /* implicit: Newton iterations */
    int64_t jacobians;           /* implicit: Jacobian assemblies and factorisations */
    int64_t analyses;            /* implicit: symbolic analyses (the block pattern grew) */
    int64_t soil_evaluations;    /* implicit: evaluations of the continuum soil (0: none in the world) */
    int64_t pattern_shrinks;     /* implicit: the Jacobian's block pattern rebuilt without long-unneeded blocks */
    int64_t island_merges;       /* implicit: islands merged and redone as one inside a step (a contact began between them) */
    int islands;                 /* implicit: the most islands (bodies stepped apart) in one step */
    double smallest_substep;     /* s  implicit: the smallest substep taken */
    double max_correction;       /* m/s implicit: the largest final Newton correction accepted */
    double tolerance;            /* m/s implicit: Newton's tolerance */
    double error_tolerance;      /* m/s implicit: the local error control's tolerance (0: off) */
    double max_error;            /* m/s implicit: the largest local error estimate accepted */
    double explicit_limit;       /* s  the step an explicit run would need (20 % of the critical time) */
    bool is_implicit_active;     /* the implicit integrator steps this world (implicit, with bodies):
                                    the implicit counts above are its */
} td_integrator_report;
td_integrator_report world_integrator_report(const td_world *world);

/* The time of the poses at which the current contact points were found (s): the explicit step
   finds them at the poses it starts from, one step before world_time; the implicit one at the
   poses it ends at. */
double world_contacts_time(const td_world *world);

double world_time(const td_world *world);
double world_dt(const td_world *world);
int64_t world_step_count(const td_world *world);
int world_body_count(const td_world *world);

/* Body queries (world frame, SI). */
td_pose world_body_pose(const td_world *world, td_body_id id);
td_vec3 world_body_velocity(const td_world *world, td_body_id id);
td_vec3 world_body_angular_velocity(const td_world *world, td_body_id id);
const char *world_body_name(const td_world *world, td_body_id id);


/* Wall seconds and calls per stage since the world was created. */
const td_profile *world_profile(const td_world *world);
/* Books work done outside world_step (the caller's sensors and output) under stage. */
void world_profile_add(td_world *world, td_stage stage, double seconds, int64_t calls);

/* Contact points summed over the steps run, and of those the points where a rate limit capped the
   normal dashpot or the friction (summary.json's contact_*_limited_fraction). */
typedef struct td_contact_stats {
    int64_t point_steps;
    int64_t damping_limited;
    int64_t friction_limited;
} td_contact_stats;
td_contact_stats world_contact_stats(const td_world *world);

/* Shape queries (VTK snapshots). Shapes are numbered 0..world_shape_count-1 in the order added. */
int world_shape_count(const td_world *world);
/* Kind, local pose, material, dimensions, as given to world_add_shape. */
const td_shape_spec *world_shape_spec(const td_world *world, int shape);
/* Convex hull points in the shape frame (NULL unless a hull). */
const td_vec3 *world_shape_points(const td_world *world, int shape);
/* The mesh of a mesh shape (NULL for the other kinds). */
const td_mesh *world_shape_mesh(const td_world *world, int shape);
/* Index of the body that carries the shape. */
int world_shape_body(const td_world *world, int shape);
/* World pose of the shape frame: body pose * shape local pose. */
td_pose world_shape_pose(const td_world *world, int shape);

/* Checkpoints (docs/checkpoints.md): the world's run state (time, step, bodies, elements, contacts
   with their histories, the implicit integrator) out, and back into a world built from the same
   case; a state that does not fit that world is TD_ERR_INPUT naming what differs. The DEM soil and
   the continuum soil have their own pairs (particles_state_write, soil_state_write). */
struct td_state_out;
struct td_state_in;
void world_state_write(const td_world *world, struct td_state_out *out);
td_status world_state_read(td_world *world, struct td_state_in *in, td_error *err);

/* The continuum soil of the world (terrain/soil.h), or NULL. */
struct td_terrain *world_terrain(const td_world *world);

/* The DEM soil given to the world (dem_world_set_particles, dem.h), or NULL. */
struct td_particles *world_particles(const td_world *world);

#endif

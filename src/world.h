/* src/world.h: the public API of the engine, used by the CLI, io and tests.
 *
 * A world owns every array (bodies, shapes, meshes, materials, contact laws, elements, sensors and,
 * when present, particles and terrain). Build it from specs, step it, query it, destroy it.
 * Ids stay valid for the world's lifetime (nothing is removed during a run).
 */
#ifndef TD_WORLD_H
#define TD_WORLD_H

#include "core.h"
#include "mesh.h"
#include "types.h"

typedef struct td_world td_world;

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
    int64_t iterations;          /* implicit: Newton iterations */
    int64_t jacobians;           /* implicit: Jacobian assemblies and factorisations */
    int64_t analyses;            /* implicit: symbolic analyses (the block pattern grew) */
    double smallest_substep;     /* s  implicit: the smallest substep taken */
    double max_correction;       /* m/s implicit: the largest final Newton correction accepted */
    double tolerance;            /* m/s implicit: Newton's tolerance */
    double explicit_limit;       /* s  the step an explicit run would need (20 % of the critical time) */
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


#endif

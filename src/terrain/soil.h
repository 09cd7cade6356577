/* src/terrain/soil.h: the continuum soft soil (SPEC 2.6; docs/soil.md): a height field of nodes
 * stored only where touched, Bekker pressure-sinkage with elastic unloading along K_e and plastic
 * rut memory, Janosi-Hanamoto shear with the shear displacement kept per shape from its entry into
 * contact, optional bulldozing.
 *
 * The world owns the soil (world->terrain) and calls it at its step's stage 5 (explicit: evaluate
 * then commit at once) or inside the implicit step (evaluate at every Newton iterate from the
 * committed node state and the trial pose, with per-body Jacobians against the fixed ground;
 * commit when a substep is accepted). Nothing changes in the soil between commits, so a redone
 * substep sees the same soil.
 */
#ifndef TD_SOIL_H
#define TD_SOIL_H

#include "core/core.h"
#include "core/types.h"
#include "jacobian.h"
#include "terramechanics.h"

struct td_world;
typedef struct td_terrain td_soil;  /* the world's "terrain" pointer is its soil */

typedef struct td_soil_spec {
    char preset[TD_NAME_MAX];  /* the preset the params came from ("" when built in C) */
    td_soil_params params;     /* SI, preset plus overrides */
    double surface_z;          /* m     the undisturbed surface (terrain.floor.z) */
    double cell;               /* m     node spacing of the height field */
    double x_min, x_max;       /* m     the soil patch along world x (nodes outside are never stored) */
    double y_min, y_max;       /* m     and across, world y */
    double memory_limit;       /* MB    a patch whose full grid would take more is refused */
    double bulldozing;         /* 1     share of the displaced volume piled on the ring around each
                                        footprint (0: off, all of it compacts) */
    double plate_width;        /* m     Bekker's b for every contact node; 0: each connected patch's
                                        2 A / P. A grousered track presses the soil first with its
                                        grouser rows, separate patches whose 2 A / P is about the
                                        grouser's thickness, where Bekker's b is the track's width */
    double max_sinkage;        /* m     a node's plastic sinkage past this is a runtime fault; 0: the
                                        largest extent of a shape that presses the soil (a runaway
                                        bound for a plate; a machine that may sink deeper, as a
                                        tracked vehicle squatting on soft clay, gives its own) */
} td_soil_spec;

/* 20 mm cell over 100 m x 20 m, 256 MB, no bulldozing, the given params. */
td_soil_spec td_soil_spec_default(const td_soil_params *params);

/* Bytes one stored node costs (the tile's share included), for the memory bound and the bench. */
double soil_bytes_per_node(void);
/* Bytes the patch's full grid could take (every node stored): what memory_limit bounds. */
double soil_grid_bytes(const td_soil_spec *spec);

/* Refuses a spec that cannot make a soil: bad parameters or a grid above the memory bound, with
   the figure. Messages start with the field name under terrain.soil ("memory_limit: ..."). */
td_status soil_check(const td_soil_spec *spec, td_error *err);

/* Makes the soil and hands it to the world (which destroys it). */
td_status soil_attach(struct td_world *world, const td_soil_spec *spec, td_error *err);

/* world_finalize's hook: collects every shape that can touch the ground (the floor's filter) on a
   moving body; a shape kind the soil cannot query (capsule, convex, mesh, half-space) is refused
   naming its body. */
td_status soil_finalize(td_soil *soil, struct td_world *world, td_error *err);

/* Adds the soil's loads on the bodies at their current (trial) poses and velocities, from the
   committed node state; h (s) is the step over which the shear displacement grows. With want_jac
   the per-body Jacobians are made too (soil_jacobian). */
void soil_evaluate(td_soil *soil, struct td_world *world, double h, bool want_jac);

/* Commits the last evaluation: yielded nodes keep their plastic sinkage, shapes in contact keep
   their shear displacement, shapes out of contact reset it, bulldozed soil is piled. A footprint
   leaving the patch is a runtime fault naming the body. */
td_status soil_commit(td_soil *soil, struct td_world *world, td_error *err);

/* The per-body Jacobians of the last evaluate with want_jac: count, the body of k, and its pair
   Jacobian with the fixed ground (body side a). */
int soil_jacobian_count(const td_soil *soil);
int soil_jacobian_body(const td_soil *soil, int k);
const td_pair_jacobian *soil_jacobian(const td_soil *soil, int k);

/* The loads of the last evaluate on the bodies it knows: count, and the k-th one's body, with its
   force (N) and torque about its centre of mass (N*m) in *force and *torque (zero off the soil). */
int soil_load_count(const td_soil *soil);
int soil_load(const td_soil *soil, int k, td_vec3 *force, td_vec3 *torque);

void soil_destroy(td_soil *soil);

/* Checkpoints (docs/checkpoints.md): the tiles with their plastic sinkage, the per-shape Janosi
   shear state and the last wrenches out, and back into a soil built from the same case
   (TD_ERR_INPUT, with in's error set, when it does not fit). */
struct td_state_out;
struct td_state_in;
void soil_state_write(const td_soil *soil, struct td_state_out *out);
td_status soil_state_read(td_soil *soil, struct td_state_in *in);

/* ---- queries (sensors, tests, bench) ---- */

typedef struct td_soil_stats {
    int64_t stored_nodes;     /* nodes in allocated tiles */
    int64_t tiles;            /* tiles allocated */
    double bytes;             /* B  storage of the nodes (tiles and their hash) */
    int contact_nodes;        /* nodes under a shape at the last evaluation */
    int patches;              /* connected contact patches at the last evaluation (0 with a
                                 plate_width: none are labelled) */
} td_soil_stats;
td_soil_stats soil_stats(const td_soil *soil);

/* The deepest plastic sinkage of any stored node (m below the original surface: the rut a node
   keeps, its loaded sinkage less p / K_e), a scan of the tiles; and the bound past which a node is
   a fault (max_sinkage, or the largest shape's extent). */
double soil_max_plastic_sinkage(const td_soil *soil);
double soil_sinkage_bound(const td_soil *soil);

/* Plastic sinkage (m below the original surface) of the node nearest (x, y). */
double soil_sinkage_at(const td_soil *soil, double x, double y);

/* The committed shear state of world shape index shape: returns the shear path j (m) since it
   entered the soil and fills the mobilised vector g (world x, y; |g| <= 1); 0 when it is not a
   soil shape or not in contact. */
double soil_shape_shear(const td_soil *soil, int shape, double g[2]);

/* Patch size b (m) the last evaluation used for world shape index shape's nodes (0: none). */
double soil_shape_patch_b(const td_soil *soil, int shape);

const td_soil_params *soil_params(const td_soil *soil);

#endif

/* src/mb/implicit.h: the implicit integrator of bodies and force elements (SPEC 2.1;
 * docs/integrator.md has the method, its choice and its measurements).
 *
 * Variable-step BDF2 (second order, L-stable) on the bodies' velocities, with Newton iterations
 * whose linear systems (6 unknowns per dynamic body, one 6x6 block per body pair that an element
 * or a contact joins) are solved by SuiteSparse KLU (linsolve.h). Every contact law and element
 * gives its Jacobian (law.h, element.h). world_step advances the world by dt in substeps of
 * dt / 2^k: a substep whose Newton solve fails, or in which a contact begins deeper than
 * event_depth, is redone at half the size; after a good one the substep doubles back towards dt.
 * Bodies that no element, contact or nearness joins are stepped apart (islands), each with its
 * own substeps, Newton test and error control; a vehicle is one island.
 */
#ifndef TD_IMPLICIT_H
#define TD_IMPLICIT_H

#include "world_internal.h"

typedef struct td_implicit td_implicit;

td_implicit *implicit_create(const td_world *world);
void implicit_destroy(td_implicit *im);

/* Advances the world by world->spec.dt (bodies, elements, contacts; DEM grains once, explicitly,
   with the bodies' loads from them held over the step). TD_ERR_RUNTIME naming the bodies and the
   time when Newton does not converge at the smallest substep or a body goes non-finite. */
td_status implicit_step(td_world *world, td_implicit *im, td_error *err);

/* Totals since the start of the run, for summary.json (the stage times are in the world's profile). */
typedef struct td_implicit_stats {
    int64_t substeps;            /* accepted substeps */
    int64_t rejected_events;     /* substeps redone because a contact began too deep in them */
    int64_t rejected_newton;     /* substeps redone because Newton did not converge */
    int64_t rejected_error;      /* substeps redone because their local error exceeded error_tolerance */
    int64_t iterations;          /* Newton iterations (each one residual and one solve) */
    int64_t jacobians;           /* Jacobian assemblies (each one numeric factorisation) */
    int64_t analyses;            /* symbolic analyses (the block pattern changed) */
    int64_t soil_evaluations;    /* evaluations of the continuum soil (the others are its linearisation) */
    int64_t pattern_shrinks;     /* block pattern rebuilt without the blocks long unneeded */
    int64_t island_merges;       /* islands merged and their step redone as one, because a contact
                                    began between them inside the step */
    int64_t island_starts;       /* islands begun afresh (new members; the first step's count too) */
    int smallest_level;          /* the deepest halving used: smallest substep dt / 2^level */
    int islands;                 /* the most islands stepped apart in one step */
    double max_correction;       /* m/s the largest last Newton correction of an accepted substep */
    double max_error;            /* m/s the largest local error estimate of an accepted substep (error control) */
} td_implicit_stats;
td_implicit_stats implicit_stats(const td_implicit *im);

/* Checkpoints: the integrator's state between steps (BDF2 history, block pattern, last
   factorisation) out and back in; reading refactors the saved Jacobian (docs/checkpoints.md). */
struct td_state_out;
struct td_state_in;
void implicit_state_write(const td_implicit *im, const td_world *world, struct td_state_out *out);
td_status implicit_state_read(td_implicit *im, const td_world *world, struct td_state_in *in, td_error *err);

#endif

/* src/mb/body.h: rigid bodies inside the engine: prescribed motion, the planar lock, integration,
 * kinematic queries and the one way loads reach a body (body_apply_force). The public side is
 * world.h. Contacts, elements and the DEM walls call down into these; nothing here calls them. */
#ifndef TD_BODY_H
#define TD_BODY_H

#include "world_internal.h"

/* Sets the velocities of prescribed bodies from their STEP profiles at time t. */
void body_apply_motion(td_world *world, double t);
/* Clears loads and adds gravity to dynamic bodies. */
void body_clear_loads(td_world *world);
/* Symplectic Euler over all dynamic bodies, positions of prescribed ones; planar lock.
   Returns TD_ERR_RUNTIME naming the first body that became non-finite or unstable. */
td_status body_integrate(td_world *world, td_error *err);
/* Inverse mass and inertia from mass and inertia (zero unless dynamic). */
void body_update_inverse(td_body *body);

/* The three below are inline: every contact point and element calls them once or twice per
   evaluation, and as calls into body.c each passed and returned its 24-byte vectors through the
   stack (the harvester spent 5 % of its time in them, weeder g5 3.5 %). */

/* The kinematic state of body index i as elements and laws see it (the ground for i < 0). */
static inline td_kin body_kin(const td_world *world, int body)
{
    td_kin k;
    if (body < 0) {
        k.x = v3_zero();
        k.q = quat_identity();
        k.v = v3_zero();
        k.w = v3_zero();
        return k;
    }
    const td_body_state *s = &world->state[body];
    k.x = s->x;
    k.q = s->q;
    k.v = s->v;
    k.w = s->w;
    return k;
}

/* Velocity of the material point of body i at world point p (zero for the ground). */
static inline td_vec3 body_point_velocity(const td_world *world, int body, td_vec3 p)
{
    if (body < 0) return v3_zero();
    const td_body_state *s = &world->state[body];
    return v3_add(s->v, v3_cross(s->w, v3_sub(p, s->x)));
}

/* Adds a force at world point p on body i (no-op for the ground). Fixed and prescribed bodies
   accumulate it as their reaction load (the force on a dragged blade, which sensors report); only
   dynamic bodies are moved by it. */
static inline void body_apply_force(td_world *world, int body, td_vec3 force, td_vec3 p)
{
    if (body < 0) return;
    td_body_load *l = &world->load[body];
    l->force = v3_add(l->force, force);
    l->torque = v3_add(l->torque, v3_cross(v3_sub(p, world->state[body].x), force));
}
/* Effective mass of bodies a and b (kg): the reduced mass of two dynamic bodies, the dynamic one's
   mass against a non-dynamic one or the ground, inf when neither is dynamic. */
double body_effective_mass(const td_world *world, int body_a, int body_b);

/* A speed above this is taken as a blow-up of the explicit integration (m/s). */
#define TD_BLOWUP_SPEED 1.0e3

#endif

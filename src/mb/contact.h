/* src/mb/contact.h: contact lifetime and forces between body shapes. */
#ifndef TD_CONTACT_H
#define TD_CONTACT_H

#include "world_internal.h"

/* Turns this step's sorted points (world->found[0..count)) into world->contacts, carrying the
   history of every point whose key (shape_a, shape_b, feature) was in contact last step. */
void contact_update(td_world *world, int count);
/* Makes world->contacts_next[0..count) the contact set (the old one becomes the spare buffer). */
void contact_swap(td_world *world, int count);
/* Evaluates the contact laws (one batch per material pair) and applies the forces (explicit
   integrator: at the points and depths collide found at this state). */
void contact_apply(td_world *world);
/* Effective radius of curvature of shapes a and b for Hertz-type laws (m; inf for flat pairs). */
double contact_effective_radius(const td_world *world, int shape_a, int shape_b);

/* The implicit integrator's view. The contact set is the one collide found at the step's start;
   within the step each point rides on its two bodies, so its depth and velocity follow the
   bodies' trial state: depth = d0 - n.(p_b - p_a), with p_a, p_b the material points of a and b
   that were at the contact point at the start (normal held). */
/* The body-frame arms of every contact point at the current (step-start) state. */
void contact_arms(const td_world *world, td_vec3 *arm_a, td_vec3 *arm_b);
/* Contact i's. */
void contact_arm(const td_world *world, int i, td_vec3 *arm_a, td_vec3 *arm_b);
/* The laws at the current (trial) state over a step dt, each point starting from its history in
   history0 (TD_HISTORY_MAX per point); applies the forces; with jac, also the laws' derivatives
   per point. A point whose depth fell to 0 or below carries no force. */
void contact_apply_trial(td_world *world, const td_vec3 *arm_a, const td_vec3 *arm_b, const double *history0,
                         double dt, td_contact_jacobian *jac);
/* Point i's law derivatives chained to the derivatives of the wrenches on its two bodies. */
void contact_pair_jacobian(const td_world *world, int i, const td_contact_jacobian *jac, td_pair_jacobian *J);

#endif

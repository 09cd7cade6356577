/* src/mb/body_drive.h: a prescribed body driven at a velocity the caller sets between steps.
 *
 * A prescribed body's velocity normally comes from its STEP ramp (td_motion_spec). A servo, as
 * `trackdem calibrate`'s force-controlled lid of the shear box (src/study/calibrate_lab.c), reads
 * a force after each step and sets the next step's velocity from it: LIGGGHTS' servo walls
 * (fix mesh/surface/stress/servo) do the same. The body stays kinematic (it ignores forces).
 * world_body_force is the reading such a servo takes (the body_load sensor's value). */
#ifndef TD_BODY_DRIVE_H
#define TD_BODY_DRIVE_H

#include "world.h"

/* From the next step on, body (prescribed) moves at the constant velocity v (m/s, world) and does
   not turn; replaces its motion profile. No effect on other kinds of body. */
void world_body_drive(td_world *world, td_body_id body, td_vec3 v);
/* The force on body over the last step (N, world): gravity for a dynamic body plus every contact,
   soil and grain load; for a fixed or prescribed body the reaction it takes (no gravity). */
td_vec3 world_body_force(const td_world *world, td_body_id body);
/* The contact part of it (N, world): body contacts and the continuum soil; no gravity, no force
   elements, no grains (dem_world.c adds those to the force only). The soil's force on a group of
   bodies is the sum of theirs plus that of every body touching them (each contact is equal and
   opposite). */
td_vec3 world_body_contact_force(const td_world *world, td_body_id body);

#endif

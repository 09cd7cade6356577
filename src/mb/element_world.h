/* src/mb/element_world.h: the force elements inside a world: the element stage of the step.
 *
 * element.c is the registry and its rows turn two kinematic states into two wrenches; it sees no
 * world. This file takes each element's bodies from the world, runs its row and sums the wrenches
 * onto the bodies (world_step and the implicit integrator call it). */
#ifndef TD_ELEMENT_WORLD_H
#define TD_ELEMENT_WORLD_H

#include "world_internal.h"

/* Every element's wrenches at time t (s) over a step dt (s), summed onto the bodies in element
   order (those of the island being stepped, world->island_mask). */
void element_world_apply(td_world *world, double t, double dt);

#endif

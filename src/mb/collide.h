/* src/mb/collide.h: contact detection between the shapes of rigid bodies (SPEC 2.2).
 *
 * Broadphase: candidate shape pairs whose world AABBs overlap (sweep and prune along x, the order
 * kept between calls). Narrowphase: the pair table picks an analytic fast path from kernels/
 * (manifold_*.c) where one exists and falls back to FCL otherwise.
 *
 * Determinism: FCL returns pairs in any order, so the output is sorted by (shape_a, shape_b,
 * feature) before it leaves this module; shape_a < shape_b always, and the normal points from
 * shape_a into shape_b.
 */
#ifndef TD_COLLIDE_H
#define TD_COLLIDE_H

#include <stdint.h>

#include "quat.h"

struct td_world;

typedef struct td_contact_point {
    int32_t shape_a, shape_b;  /* shape indices, shape_a < shape_b */
    uint32_t feature;          /* stable id of this point within the pair (history key) */
    td_vec3 point;             /* m  world, midway between the two surfaces */
    td_vec3 normal;            /* 1  world, from shape_a into shape_b */
    double depth;              /* m  overlap, > 0 */
} td_contact_point;

typedef struct td_collide td_collide;

/* Creates the collision state for the world's shapes (call after all shapes are added). */
td_collide *collide_create(const struct td_world *world);
void collide_destroy(td_collide *collide);

/* All contact points at the world's current poses, sorted; *points is grown as needed
   (capacity in *capacity). Returns the count. */
int collide_find(td_collide *collide, const struct td_world *world, td_contact_point **points,
                 int *capacity);

#endif

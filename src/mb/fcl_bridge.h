/* src/mb/fcl_bridge.h: the C face of FCL 0.7 (SPEC 2.2). The only C++ in trackdem is behind it, in
 * fcl_bridge.cpp; no FCL or Eigen type crosses this header, and every function is noexcept from
 * C's point of view (C++ exceptions are caught inside and reported as "no object" / "no contact").
 *
 * Frames: a td_fcl_object is one geometry in its own shape frame plus a world pose set with
 * fcl_bridge_set_pose. Meshes use OBBRSS bounding volumes: FCL deep-copies and rebuilds AABB/KDOP
 * mesh trees on every query against a mesh (SPEC 2.2 pitfalls), OBBRSS trees are queried in place.
 *
 * Threads: every query builds its own CollisionRequest/Result on the stack, so two threads may
 * query different object pairs at once (poses are set serially first: collide.c). Queries
 * allocate inside FCL: keep them out of per-particle hot loops.
 */
#ifndef TD_FCL_BRIDGE_H
#define TD_FCL_BRIDGE_H

#include <stdint.h>

#include "quat.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct td_fcl_object td_fcl_object;    /* a geometry with a world pose */

/* One contact point as FCL reports it (its point is FCL's, not necessarily midway). */
typedef struct td_fcl_contact {
    td_vec3 point;   /* m  world */
    td_vec3 normal;  /* 1  world, from object a into object b */
    double depth;    /* m  penetration, >= 0 */
} td_fcl_contact;

/* Geometry constructors; NULL when FCL refuses the geometry. Axes of cylinder and capsule are the
   local z axis, centred at the origin, as in types.h. */
td_fcl_object *fcl_bridge_sphere(double radius);                          /* m */
td_fcl_object *fcl_bridge_box(td_vec3 half);                              /* m half extents */
td_fcl_object *fcl_bridge_cylinder(double radius, double half_length);    /* m */
td_fcl_object *fcl_bridge_capsule(double radius, double half_length);     /* m, segment half length */
td_fcl_object *fcl_bridge_halfspace(td_vec3 normal, double offset);       /* solid n.x <= offset */
/* A convex polytope given by its hull: every vertex on the hull, triangles counter-clockwise seen
   from outside (shape.c computes the hull). */
td_fcl_object *fcl_bridge_convex(const td_vec3 *vertices, int vertex_count, const int32_t *triangles,
                                 int triangle_count);
/* A triangle mesh (OBBRSS tree); the data is copied. */
td_fcl_object *fcl_bridge_mesh(const td_vec3 *vertices, int vertex_count, const int32_t *triangles,
                               int triangle_count);
void fcl_bridge_destroy(td_fcl_object *object);

/* Sets the world pose of the object's shape frame (and updates its world AABB). */
void fcl_bridge_set_pose(td_fcl_object *object, td_pose world);
/* The object's world AABB at its current pose (m). */
void fcl_bridge_aabb(const td_fcl_object *object, td_vec3 *lo, td_vec3 *hi);

/* Narrowphase: up to max_contacts contact points into out (enable_contact is set, and
   num_max_contacts = max_contacts; FCL's defaults would give none and one). Returns the count;
   0 when apart or when FCL does not support the pair. */
int fcl_bridge_collide(const td_fcl_object *a, const td_fcl_object *b, int max_contacts, td_fcl_contact *out);
/* Yes/no only, the cheapest FCL query. */
int fcl_bridge_intersect(const td_fcl_object *a, const td_fcl_object *b);
/* Minimum distance (m) between separated objects with the nearest points (world) when asked;
   <= 0 when they overlap (FCL gives -1 or an unreliable value then: use collide for depth). */
double fcl_bridge_distance(const td_fcl_object *a, const td_fcl_object *b, td_vec3 *point_a, td_vec3 *point_b);

#ifdef __cplusplus
}
#endif

#endif

/* kernels/manifold.h: analytic contact manifolds for hot, simple shape pairs (SPEC 2.2).
 *
 * Pure functions: they read their arguments, write up to TD_MANIFOLD_MAX points into out[] and
 * return the count (0 when apart). No allocation, no I/O, no globals, so the DEM engine's
 * per-particle loops (sphere-plane, -box, -cylinder, -triangle walls) call them directly.
 *
 * Conventions for every point, whatever the pair (the same as td_contact_point in collide.h):
 *  - normal: unit, world, from shape a (the first argument) into shape b;
 *  - depth > 0 (m): overlap of the two surfaces along the normal at that point;
 *  - point (m, world): midway between the surfaces, so a's surface point is point + depth/2 n
 *    and b's is point - depth/2 n;
 *  - feature: a stable id of the pair of features in contact (a box vertex index, a cylinder end
 *    cap, a triangle region...), so that contact history (tangential springs) can follow a point
 *    from step to step by (shape_a, shape_b, feature). The encodings are listed per function.
 *
 * Where FCL gives one point for a line or face contact (box-plane, cylinder-plane, cylinder-box),
 * these give up to 4, so that a block or a roller resting on a plate does not rock.
 * Half-spaces are solid on the side n.x <= offset (world normal n, unit).
 */
#ifndef TD_MANIFOLD_H
#define TD_MANIFOLD_H

#include <stdbool.h>
#include <stdint.h>

#include "quat.h"

enum { TD_MANIFOLD_MAX = 4 };

typedef struct td_manifold_point {
    td_vec3 point;     /* m  world, midway between the surfaces */
    td_vec3 normal;    /* 1  world, from a into b */
    double depth;      /* m  overlap, > 0 */
    uint32_t feature;  /* stable id within the pair */
} td_manifold_point;

/* Region of a triangle that holds the closest point to a sphere's centre: a DEM kernel keeps one
   contact per mesh feature, so a sphere on an edge shared by two triangles counts once. */
typedef enum td_triangle_region {
    TD_TRI_VERTEX_A = 0, TD_TRI_VERTEX_B, TD_TRI_VERTEX_C,
    TD_TRI_EDGE_AB, TD_TRI_EDGE_BC, TD_TRI_EDGE_CA,
    TD_TRI_FACE,
} td_triangle_region;

/* Sphere a (centre ca, radius ra) against sphere b. feature 0. */
int sphere_sphere_manifold(td_vec3 ca, double ra, td_vec3 cb, double rb, td_manifold_point *out);

/* Sphere a against the half-space b (unit world normal n, offset). feature 0. */
int sphere_halfspace_manifold(td_vec3 c, double r, td_vec3 n, double offset, td_manifold_point *out);

/* Sphere a against the box b (pose of its centre and axes, half extents). feature: the box
   region of the closest point, 3^3 code sum_i 3^i k_i with k_i = 0 inside the slab of axis i,
   1 at -half_i, 2 at +half_i (so 0 only when the centre is inside the box). */
int sphere_box_manifold(td_vec3 c, double r, td_pose box, td_vec3 half, td_manifold_point *out);

/* Sphere a against the cylinder b (axis = pose's local z, centred). feature: 0 side, 1 top cap
   (+z), 2 bottom cap, 3 top rim, 4 bottom rim. */
int sphere_cylinder_manifold(td_vec3 c, double r, td_pose cylinder, double radius, double half_length,
                             td_manifold_point *out);

/* Sphere a against the two-sided triangle (p0, p1, p2). feature: the td_triangle_region of the
   closest point, also returned in *region when region is not NULL (even when apart). */
int sphere_triangle_manifold(td_vec3 c, double r, td_vec3 p0, td_vec3 p1, td_vec3 p2, td_manifold_point *out,
                             td_triangle_region *region);

/* Box a against the half-space b: up to 4 points, the deepest vertices below the plane (ties by
   vertex index). feature: vertex index 0..7, bit i of it set for +half_i. */
int box_halfspace_manifold(td_pose box, td_vec3 half, td_vec3 n, double offset, td_manifold_point *out);

/* Cylinder a against the half-space b: up to 4 points on each end cap's rim: the rim point
   deepest below the plane and the points 90, 180 and 270 degrees round from it (all four at
   one depth for a standing cylinder; the two deepest, one per cap, for a lying one). feature:
   4 cap + k, cap 0 at +half_length, k = 0 deepest, 1 at +90 degrees, 2 opposite, 3 at -90. */
int cylinder_halfspace_manifold(td_pose cylinder, double radius, double half_length, td_vec3 n, double offset,
                                td_manifold_point *out);

/* Whether boxes a and b (poses of their centres and axes, half extents) are apart along one of
   their 15 separating axes, with a margin that only ever hides a gap (manifold_box.c). */
bool box_box_apart(td_pose a, td_vec3 ha, td_pose b, td_vec3 hb);

/* Cylinder a against the box b: up to 4 points covering line contacts (a roller lying on a plate
   or on a plate's edge), face contacts (an end cap on a face) and point contacts. The normal is
   the minimum-overlap direction of the two solids (separating-axis candidates, refined over the
   sphere of directions for the curved side). feature: (box part << 8) | cylinder part; box part
   1 + vertex, 16 + face (interior point), 32 + edge, 64 + 4 face + boundary side (a clip point);
   cylinder part 1 + end of the side line, 4 (side line interior), 8 + 4 cap + k (fixed rim
   points along local +x, +y, -x, -y), 16 + cap (end disc interior), 24 + 2 cap + end (rim
   crossing), 32 + cap (the rim point deepest along the normal); 0 for the support-point
   fallback. A part is 0 when that side's point is the other side's point moved along n. */
int cylinder_box_manifold(td_pose cylinder, double radius, double half_length, td_pose box, td_vec3 half,
                          td_manifold_point *out);
/* The same without skipping the 1-D searches that a lower bound shows cannot win (tests: the
   pruned result must be this one's). */
int cylinder_box_manifold_unpruned(td_pose cylinder, double radius, double half_length, td_pose box, td_vec3 half,
                                   td_manifold_point *out);

#endif

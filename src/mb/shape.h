/* src/mb/shape.h: shape kinds as one ops row each (STYLE 4): world AABB, mass properties for a
 * uniform density, bounding radius, FCL object. The table is indexed by td_shape_kind, and a
 * _Static_assert in shape.c keeps it as long as TD_SHAPE_COUNT.
 *
 * Frames: "local" below is the shape's own frame (types.h: cylinders and capsules along its z
 * axis, centred). A shape's pose on its body, spec->local, is applied by the caller: world.c for
 * mass properties (parallel axes), collide.c for poses.
 *
 * Convex shapes take their points from the caller (td_shape.points, the owned copy), meshes their
 * td_mesh; other kinds ignore both arguments, which may then be NULL.
 */
#ifndef TD_SHAPE_H
#define TD_SHAPE_H

#include "core/types.h"
#include "mesh.h"

/* FCL stays behind fcl_bridge.h, which only shape.c and collide.c include (SPEC 2.2): here the
   object is an opaque handle, so world.c, track.c and the rest see no FCL function. */
typedef struct td_fcl_object td_fcl_object;

typedef struct td_shape_ops {
    const char *name;
    /* world AABB of the shape at the world pose of its local frame (m); +-inf where unbounded */
    void (*aabb)(const td_shape_spec *s, const td_vec3 *points, const td_mesh *mesh, const td_pose *world, td_vec3 *lo,
                 td_vec3 *hi);
    /* mass (kg), centre of mass (m, local) and inertia about it (kg*m^2, local axes) */
    void (*mass)(const td_shape_spec *s, const td_vec3 *points, const td_mesh *mesh, double density, double *mass,
                 td_vec3 *com_local, td_mat3 *inertia_about_com);
    /* radius (m) of a sphere about the local origin enclosing the shape */
    double (*bound_radius)(const td_shape_spec *s, const td_vec3 *points, const td_mesh *mesh);
    /* a new FCL object of the shape's geometry in its local frame; NULL if it has none */
    td_fcl_object *(*fcl_make)(const td_shape_spec *s, const td_vec3 *points, const td_mesh *mesh);
} td_shape_ops;

extern const td_shape_ops td_shape_ops_table[TD_SHAPE_COUNT];

/* Mass properties for a uniform density (kg/m^3): closed forms for primitives, the divergence
   theorem over the surface for meshes (which must be closed and face outwards) and convex hulls.
   A half-space, a mesh that encloses no volume (open or inside out) or a flat point set is
   massless: mass 0, centre at the origin, zero inertia. */
void shape_mass_properties(const td_shape_spec *s, const td_vec3 *points, const td_mesh *mesh, double density,
                           double *mass, td_vec3 *com_local, td_mat3 *inertia_about_com);
/* World AABB (m) of the shape whose local frame is at the world pose *world. The pose goes by
   pointer: the collision pass writes each shape's pose and at once asks for its AABB, and a copy of
   it to the stack waited on the stores that had just written it (a 16-byte load is not forwarded
   from two 8-byte stores: a tenth of collide_find's own time on the weeder). */
void shape_aabb(const td_shape_spec *s, const td_vec3 *points, const td_mesh *mesh, const td_pose *world, td_vec3 *lo,
                td_vec3 *hi);
/* Radius (m) about the local origin enclosing the shape (inf for a half-space). */
double shape_bound_radius(const td_shape_spec *s, const td_vec3 *points, const td_mesh *mesh);
/* The FCL object for the shape (local frame; set its pose before queries), or NULL. */
td_fcl_object *shape_fcl_make(const td_shape_spec *s, const td_vec3 *points, const td_mesh *mesh);

/* Volume (m^3), centroid (m) and second moment C = integral of x x^T dV (m^5, about the centroid)
   of the solid bounded by outward-facing triangles, by the divergence theorem (one signed
   tetrahedron per triangle). Volume <= 0 means the surface is open or inside out. */
double shape_polyhedron_moments(const td_vec3 *vertices, const int32_t *triangles, int triangle_count,
                                td_vec3 *centroid, td_mat3 *second_moment);

#endif

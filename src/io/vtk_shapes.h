/* src/io/vtk_shapes.h: triangle surfaces of body shapes for VTK snapshots (SPEC 2.7: bodies as
 * meshes in ParaView). Primitives are tessellated once, in their own frame; a snapshot places
 * them at body pose * shape pose. Half-spaces have no finite surface and are left out. */
#ifndef TD_VTK_SHAPES_H
#define TD_VTK_SHAPES_H

#include <stdbool.h>

#include "core/types.h"
#include "mb/mesh.h"

/* Fills out (owned, free with mesh_free) with a surface of the shape; false for a half-space.
   Meshes are copied; cylinders and capsules become 24-sided prisms, spheres 12 x 8 UV spheres,
   convex hulls their points' triangle fan is not known here, so they are drawn as their AABB box. */
bool vtk_shape_surface(const td_shape_spec *s, const td_vec3 *points, const td_mesh *mesh, td_mesh *out);

#endif

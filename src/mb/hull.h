/* src/mb/hull.h: the convex hull of a point set, for convex shapes' mass properties and FCL faces. */
#ifndef TD_HULL_H
#define TD_HULL_H

#include <stdint.h>

#include "vec3.h"

/* Triangulated hull of points[0..count): *triangles gets 3 indices (into points) per triangle,
   counter-clockwise seen from outside (td_alloc'ed, caller frees with td_free). Returns the
   triangle count, or 0 when the points span no volume (fewer than 4, or all on one plane within
   1e-9 of their extent), with *triangles NULL. Points inside the hull are used by no triangle. */
int hull_build(const td_vec3 *points, int count, int32_t **triangles);

#endif

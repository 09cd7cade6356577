/* kernels/dem_wall_scan.h: what both instruction-set paths of the plane-wall gap scan use
 * (dem_wall_avx512.h, dem_wall_portable.h; included by kernels/dem_wall.c only, one translation
 * unit: the scan inlines into the block loop as it did in one file).
 */
#ifndef TD_DEM_WALL_SCAN_H
#define TD_DEM_WALL_SCAN_H

#include <stdbool.h>

#include "dem_wall.h"

enum { TD_DEM_WALL_BLOCK_MAX = 256 };  /* particles per gap scan (a block is cut into such runs) */

/* The velocity lines of a particle that touches a wall: its contact is the first touch of them in
   the step. */
static inline void dem_wall_prefetch(const td_dem_wall_arrays *a, int i)
{
    __builtin_prefetch(a->vx + i), __builtin_prefetch(a->vy + i), __builtin_prefetch(a->vz + i);
    __builtin_prefetch(a->wx + i), __builtin_prefetch(a->wy + i), __builtin_prefetch(a->wz + i);
    __builtin_prefetch(a->inv_mass + i), __builtin_prefetch(a->material + i);
}

static inline void dem_wall_forget(double *h)
{
    if (h && (h[0] != 0.0 || h[1] != 0.0 || h[2] != 0.0)) h[0] = h[1] = h[2] = 0.0;
}

#endif

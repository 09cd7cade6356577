/* kernels/dem_wall_portable.h: the plane-wall gap scan in plain C (any ISA; `make DEM_ARCH=`). The
 * AVX-512 twin is dem_wall_avx512.h.
 */
#ifndef TD_DEM_WALL_PORTABLE_H
#define TD_DEM_WALL_PORTABLE_H

#include "dem_wall_scan.h"

/* The gap scan of a plane over particles i0 .. i1-1 (see dem_wall_avx512.h). */
static int dem_wall_plane_scan(const td_dem_wall_arrays *a, const td_dem_wall_geom *pl, double *hist, double *roll,
                               int i0, int i1, bool first, int32_t *hit)
{
    const double nx = pl->normal.x, ny = pl->normal.y, nz = pl->normal.z, off = pl->offset;
    int nh = 0;
    for (int i = i0; i < i1; ++i) {
        double gap = (nx * a->x[i] + ny * a->y[i] + nz * a->z[i]) - off;
        int64_t q = i - a->fbase;
        if (first) a->fx[q] = a->fy[q] = a->fz[q] = a->tx[q] = a->ty[q] = a->tz[q] = 0.0;
        if (!(gap >= a->radius[i])) {
            hit[nh++] = i;
            dem_wall_prefetch(a, i);
            continue;
        }
        dem_wall_forget(hist + 3 * (int64_t)i);
        if (roll) dem_wall_forget(roll + 3 * (int64_t)i);
    }
    return nh;
}

#endif

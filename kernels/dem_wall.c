/* kernels/dem_wall.c: the particle-wall loop (see dem_wall.h). */
#include "dem_wall.h"

#include <stdbool.h>

/* Particles i0 .. i1-1 against plane w: the gap test first (a short loop, most particles never
   touch), the law only on contact. The same operations as dem_wall_force_one. */
static int dem_wall_plane_block(const td_dem_wall_arrays *a, int w, int i0, int i1, double *s, bool first)
{
    const td_dem_wall_geom *pl = &a->walls[w];
    const double nx = pl->normal.x, ny = pl->normal.y, nz = pl->normal.z, off = pl->offset;
    int touching = 0;
    for (int i = i0; i < i1; ++i) {
        double gap = (nx * a->x[i] + ny * a->y[i] + nz * a->z[i]) - off, r = a->radius[i];
        double *h = a->history[w] + 3 * (int64_t)i;
        double *hr = a->roll ? a->roll[w] + 3 * (int64_t)i : NULL;
        if (gap >= r) {
            /* apart: the springs are forgotten (tested first: a store to every particle would
               stream the whole history array through the cache) */
            if (h[0] != 0.0 || h[1] != 0.0 || h[2] != 0.0) h[0] = h[1] = h[2] = 0.0;
            if (hr && (hr[0] != 0.0 || hr[1] != 0.0 || hr[2] != 0.0)) hr[0] = hr[1] = hr[2] = 0.0;
            if (first) a->fx[i] = a->fy[i] = a->fz[i] = a->tx[i] = a->ty[i] = a->tz[i] = 0.0;
            continue;
        }
        td_vec3 f = v3_zero(), t = v3_zero();
        if (!first) f = v3(a->fx[i], a->fy[i], a->fz[i]), t = v3(a->tx[i], a->ty[i], a->tz[i]);
        td_vec3 rf = v3_zero(), rt = v3_zero();
        dem_wall_contact(a, i, pl, pl->normal, r - gap, h, hr, &f, &t, &rf, &rt);
        a->fx[i] = f.x, a->fy[i] = f.y, a->fz[i] = f.z;
        a->tx[i] = t.x, a->ty[i] = t.y, a->tz[i] = t.z;
        s[0] += rf.x, s[1] += rf.y, s[2] += rf.z;
        s[3] += rt.x, s[4] += rt.y, s[5] += rt.z;
        ++touching;
    }
    return touching;
}

int dem_wall_forces_block(const td_dem_wall_arrays *a, int b)
{
    int i0 = b * a->block, i1 = i0 + a->block < a->count ? i0 + a->block : a->count;
    double *bs = a->block_sum + (int64_t)b * a->wall_count * 6;
    int touching = 0;
    for (int k = 0; k < a->wall_count * 6; ++k) bs[k] = 0.0;
    /* wall by wall: each particle's force is 0 + wall 0 + wall 1 + ..., each wall's block sum runs
       in particle order; a plane first writes the zeros itself */
    bool zeroed = a->wall_count > 0 && a->walls[0].kind == TD_DEM_WALL_PLANE;
    if (!zeroed)
        for (int i = i0; i < i1; ++i) {
            a->fx[i] = a->fy[i] = a->fz[i] = 0.0;
            a->tx[i] = a->ty[i] = a->tz[i] = 0.0;
        }
    for (int w = 0; w < a->wall_count; ++w) {
        if (a->walls[w].kind == TD_DEM_WALL_PLANE) {
            touching += dem_wall_plane_block(a, w, i0, i1, bs + 6 * w, w == 0);
            continue;
        }
        for (int i = i0; i < i1; ++i) {
            td_vec3 f = v3(a->fx[i], a->fy[i], a->fz[i]), t = v3(a->tx[i], a->ty[i], a->tz[i]);
            td_vec3 rf = v3_zero(), rt = v3_zero();
            int c = dem_wall_force_one(a, i, w, &f, &t, &rf, &rt);  /* a mesh may give several */
            if (!c) continue;
            a->fx[i] = f.x, a->fy[i] = f.y, a->fz[i] = f.z;
            a->tx[i] = t.x, a->ty[i] = t.y, a->tz[i] = t.z;
            double *s = bs + 6 * w;
            s[0] += rf.x, s[1] += rf.y, s[2] += rf.z;
            s[3] += rt.x, s[4] += rt.y, s[5] += rt.z;
            touching += c;
        }
    }
    return touching;
}

int dem_wall_forces(const td_dem_wall_arrays *a)
{
    int nblocks = (a->count + a->block - 1) / a->block;
    int touching = 0;
#pragma omp parallel for schedule(static) reduction(+ : touching)
    for (int b = 0; b < nblocks; ++b) touching += dem_wall_forces_block(a, b);
    return touching;
}

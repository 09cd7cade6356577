/* kernels/dem_wall.c: the particle-wall loop (see dem_wall.h). The plane gap scan comes from
 * dem_wall_avx512.h or dem_wall_portable.h, chosen by the build's ISA.
 */
#include "dem_wall.h"

#include <stdbool.h>

#include "dem_wall_scan.h"
#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__BMI2__)
#include "dem_wall_avx512.h"
#else
#include "dem_wall_portable.h"
#endif

/* Particles i0 .. i1-1 (one block) against plane w: the gap scan, then the law on the contacts in
   particle order. The same operations as dem_wall_force_one. */
static int dem_wall_plane_block(const td_dem_wall_arrays *a, int w, int i0, int i1, double *s, bool first)
{
    const td_dem_wall_geom *pl = &a->walls[w];
    int32_t hit[TD_DEM_WALL_BLOCK_MAX];
    int touching = 0;
    for (int c0 = i0; c0 < i1; c0 += TD_DEM_WALL_BLOCK_MAX) {
        int c1 = c0 + TD_DEM_WALL_BLOCK_MAX < i1 ? c0 + TD_DEM_WALL_BLOCK_MAX : i1;
        int nh = dem_wall_plane_scan(a, pl, a->history[w], a->roll ? a->roll[w] : NULL, c0, c1, first, hit);
        for (int q = 0; q < nh; ++q) {
            int i = hit[q];
            double gap = (pl->normal.x * a->x[i] + pl->normal.y * a->y[i] + pl->normal.z * a->z[i]) - pl->offset;
            double *h = a->history[w] + 3 * (int64_t)i;
            double *hr = a->roll ? a->roll[w] + 3 * (int64_t)i : NULL;
            td_vec3 f = v3_zero(), t = v3_zero();
            int64_t fq = i - a->fbase;
            if (!first) f = v3(a->fx[fq], a->fy[fq], a->fz[fq]), t = v3(a->tx[fq], a->ty[fq], a->tz[fq]);
            td_vec3 rf = v3_zero(), rt = v3_zero();
            dem_wall_contact(a, i, pl, pl->normal, a->radius[i] - gap, h, hr, &f, &t, &rf, &rt);
            a->fx[fq] = f.x, a->fy[fq] = f.y, a->fz[fq] = f.z;
            a->tx[fq] = t.x, a->ty[fq] = t.y, a->tz[fq] = t.z;
            s[0] += rf.x, s[1] += rf.y, s[2] += rf.z;
            s[3] += rt.x, s[4] += rt.y, s[5] += rt.z;
        }
        touching += nh;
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
            int64_t q = i - a->fbase;
            a->fx[q] = a->fy[q] = a->fz[q] = 0.0;
            a->tx[q] = a->ty[q] = a->tz[q] = 0.0;
        }
    for (int w = 0; w < a->wall_count; ++w) {
        if (a->walls[w].kind == TD_DEM_WALL_PLANE) {
            touching += dem_wall_plane_block(a, w, i0, i1, bs + 6 * w, w == 0);
            continue;
        }
        for (int i = i0; i < i1; ++i) {
            int64_t q = i - a->fbase;
            td_vec3 f = v3(a->fx[q], a->fy[q], a->fz[q]), t = v3(a->tx[q], a->ty[q], a->tz[q]);
            td_vec3 rf = v3_zero(), rt = v3_zero();
            int c = dem_wall_force_one(a, i, w, &f, &t, &rf, &rt);  /* a mesh may give several */
            if (!c) continue;
            a->fx[q] = f.x, a->fy[q] = f.y, a->fz[q] = f.z;
            a->tx[q] = t.x, a->ty[q] = t.y, a->tz[q] = t.z;
            double *s = bs + 6 * w;
            s[0] += rf.x, s[1] += rf.y, s[2] += rf.z;
            s[3] += rt.x, s[4] += rt.y, s[5] += rt.z;
            touching += c;
        }
    }
    return touching;
}

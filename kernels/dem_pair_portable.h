/* kernels/dem_pair_portable.h: pass A (vector overlap test, branch-free scalar compaction), the
 * partner records (dem_pair_mirror) and the i and j side loads of the batched pair kernel in plain
 * C: any x86-64 (`make DEM_ARCH=`) or other ISA. The AVX-512 twin is dem_pair_avx512.h.
 */
#ifndef TD_DEM_PAIR_PORTABLE_H
#define TD_DEM_PAIR_PORTABLE_H

#include "dem_pair_batch.h"

/* The row of each pair of rows r0 .. r1-1. */
static void dem_batch_fill(const td_dem_pair_arrays *a, td_dem_batch *restrict b, int r0, int r1, int64_t q0)
{
    for (int i = r0; i < r1; ++i)
        for (int64_t p = a->pair_start[i]; p < a->pair_start[i + 1]; ++p) b->i[p - q0] = i;
}

/* Pass A over the m pairs q0 .. q0+m-1 of the batch: returns the contacts. */
static int dem_batch_overlap(const td_dem_pair_arrays *a, td_dem_batch *restrict b, int64_t q0, int m)
{
    const double *restrict x = a->x, *restrict y = a->y, *restrict z = a->z, *restrict rad = a->radius;
    const int32_t *restrict pj = a->pair_j + q0;
    const double px = a->period_x, py = a->period_y;
    const int32_t *restrict bi = b->i;
    int32_t *restrict hit = b->hit;
    double *restrict bdx = b->dx, *restrict bdy = b->dy, *restrict bdz = b->dz, *restrict bd2 = b->d2;
    const char *ahead = (const char *)(a->history + 3 * (q0 + TD_DEM_PREFETCH));
    const char *hend = (const char *)(a->history + 3 * (int64_t)a->pair_start[a->count]);
    for (int k = 0; k < m; k += 8) {
        dem_prefetch_springs(ahead + 24 * k, hend);
        dem_prefetch_pairs(a, q0 + TD_DEM_PREFETCH + k, a->pair_start[a->count]);
    }
#pragma omp simd
    for (int k = 0; k < m; ++k) {
        int i = bi[k], j = pj[k];
        double dx = dem_min_image(x[j] - x[i], px);
        double dy = dem_min_image(y[j] - y[i], py);
        double dz = z[j] - z[i];
        double rsum = rad[i] + rad[j];
        double d2 = dx * dx + dy * dy + dz * dz;
        bdx[k] = dx, bdy[k] = dy, bdz[k] = dz, bd2[k] = d2;
        hit[k] = (d2 < rsum * rsum) & (d2 != 0.0);
    }
    /* compaction: written always, counted when touching (no branch) */
    int n = 0;
    for (int k = 0; k < m; ++k) {
        b->ck[n] = k, b->ci[n] = bi[k], b->cj[n] = pj[k];
        b->cdx[n] = bdx[k], b->cdy[n] = bdy[k], b->cdz[n] = bdz[k], b->cd2[n] = bd2[k], b->crj[n] = rad[pj[k]];
        n += hit[k];
        if (!hit[k] && a->touch[q0 + k]) dem_batch_forget(a, q0 + k);
        a->touch[q0 + k] = (uint8_t)hit[k];
    }
    return n;
}

void dem_pair_mirror(const td_dem_pair_arrays *a, double *ring4, double *ring8, int ring_mask, int j0, int j1,
                     const int32_t *first, int limit)
{
    for (int j = j0; j < j1; ++j) dem_mirror_one(a, ring4, ring8, ring_mask, j, first, limit);
}

/* The j sides of contacts 0 .. n-1 into the batch (this build gathers from the arrays). */
static void dem_batch_jside(const td_dem_pair_arrays *a, td_dem_batch *restrict b, int n)
{
    for (int t = 0; t < n; ++t) {
        int j = b->cj[t];
        b->jvx[t] = a->vx[j], b->jvy[t] = a->vy[j], b->jvz[t] = a->vz[j];
        b->jwx[t] = a->wx[j], b->jwy[t] = a->wy[j], b->jwz[t] = a->wz[j], b->jim[t] = a->inv_mass[j];
    }
}

/* The i sides of contacts 0 .. n-1 into the batch. */
static void dem_batch_iside(const td_dem_pair_arrays *a, td_dem_batch *restrict b, int n)
{
    for (int t = 0; t < n; ++t) {
        int i = b->ci[t];
        b->ir[t] = a->radius[i], b->iim[t] = a->inv_mass[i];
        b->ivx[t] = a->vx[i], b->ivy[t] = a->vy[i], b->ivz[t] = a->vz[i];
        b->iwx[t] = a->wx[i], b->iwy[t] = a->wy[i], b->iwz[t] = a->wz[i];
    }
}

#endif

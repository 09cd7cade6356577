/* kernels/dem_step.c: see dem_step.h. */
#include "dem_step.h"

#include <stdbool.h>

#ifdef _OPENMP
#include <omp.h>
#endif

/* Gather and move the particles i0 .. i1-1 whose first row is at or after s (now: every row that
   pairs with them has run) or, with late, those before s (after the barrier: rows of earlier
   threads paired with them); returns the largest squared displacement. */
static double dem_step_finish(const td_dem_gather_arrays *g, const td_dem_integrate_arrays *ia, const double *x0,
                              const double *y0, const double *z0, const int32_t *first, int s, bool late, int i0,
                              int i1)
{
    double m2 = 0.0;
    for (int i = i0; i < i1; ++i) {
        if ((first[i] < s) != late) continue;
        dem_gather_one(g, i);
        dem_integrate_one(ia, i);
        double dx = ia->x[i] - x0[i], dy = ia->y[i] - y0[i], dz = ia->z[i] - z0[i];
        double d2 = dx * dx + dy * dy + dz * dz;
        m2 = d2 > m2 ? d2 : m2;
    }
    return m2;
}

int dem_step_fused_pass(const td_dem_wall_arrays *wa, const td_dem_pair_arrays *pa, const td_dem_gather_arrays *g,
                        const td_dem_integrate_arrays *ia, const double *x0, const double *y0, const double *z0,
                        const int32_t *first, int *wall_contacts, double *moved2)
{
    const int n = wa->count, block = wa->block;
    const int nblocks = (n + block - 1) / block;
    int touching = 0, walls = 0;
    double m2 = 0.0;
#pragma omp parallel reduction(+ : touching, walls) reduction(max : m2)
    {
        int t = 0, nt = 1;
#ifdef _OPENMP
        t = omp_get_thread_num(), nt = omp_get_num_threads();
#endif
        int b0 = (int)((int64_t)nblocks * t / nt), b1 = (int)((int64_t)nblocks * (t + 1) / nt);
        int s = b0 * block < n ? b0 * block : n, e = b1 * block < n ? b1 * block : n;
        for (int b = b0; b < b1; ++b) {
            int i0 = b * block, i1 = i0 + block < n ? i0 + block : n;
            walls += dem_wall_forces_block(wa, b);
            touching += dem_pair_forces_rows(pa, i0, i1);
            double d = dem_step_finish(g, ia, x0, y0, z0, first, s, false, i0, i1);
            m2 = d > m2 ? d : m2;
        }
#pragma omp barrier
        /* the halo: particles of this range that rows of earlier threads pair with */
        double d = s > 0 ? dem_step_finish(g, ia, x0, y0, z0, first, s, true, s, e) : 0.0;
        m2 = d > m2 ? d : m2;
    }
    *wall_contacts = walls;
    *moved2 = m2;
    return touching;
}

/* kernels/dem_step.c: see dem_step.h. */
#include "dem_step.h"

int dem_step_forces(const td_dem_wall_arrays *wa, const td_dem_pair_arrays *pa, int *wall_contacts)
{
    int nblocks = (wa->count + wa->block - 1) / wa->block;
    int touching = 0, walls = 0;
#pragma omp parallel for schedule(static, TD_DEM_STEP_CHUNK) reduction(+ : touching, walls)
    for (int b = 0; b < nblocks; ++b) {
        walls += dem_wall_forces_block(wa, b);
        int i1 = (b + 1) * wa->block < wa->count ? (b + 1) * wa->block : wa->count;
        touching += dem_pair_forces_rows(pa, b * wa->block, i1);
    }
    *wall_contacts = walls;
    return touching;
}

double dem_step_gather_integrate(const td_dem_gather_arrays *g, const td_dem_integrate_arrays *ia, const double *x0,
                                 const double *y0, const double *z0, int block)
{
    double m2 = 0.0;
    int nblocks = (g->count + block - 1) / block;
    /* the same blocks to the same threads as stage 1: each thread reads back what it wrote */
#pragma omp parallel for schedule(static, TD_DEM_STEP_CHUNK) reduction(max : m2)
    for (int b = 0; b < nblocks; ++b) {
        int i1 = (b + 1) * block < g->count ? (b + 1) * block : g->count;
        for (int i = b * block; i < i1; ++i) {
            dem_gather_one(g, i);
            dem_integrate_one(ia, i);
            double dx = ia->x[i] - x0[i], dy = ia->y[i] - y0[i], dz = ia->z[i] - z0[i];
            double d2 = dx * dx + dy * dy + dz * dz;
            m2 = d2 > m2 ? d2 : m2;
        }
    }
    return m2;
}

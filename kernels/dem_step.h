/* kernels/dem_step.h: the DEM step in two parallel loops instead of four (dem_step's path).
 *
 * Every barrier costs a whole step when a thread is descheduled (a shared machine), so the stages
 * that need no barrier between them share one loop:
 *   1. over fixed blocks of particles: the block's wall forces (they write f, t), then the pair
 *      rows of the block (each adds its i side to its own f, t and writes its pairs' slots);
 *   2. over particles: the gather of the j-side slots, then the particle's integration (a gather
 *      reads only slots, never positions or velocities, so integrating i cannot race it).
 * Each particle sees exactly the operations of the separate kernels in the same order, so the
 * result is the same bits as dem_forces + dem_integrate, and the same for any thread count.
 */
#ifndef TD_DEM_STEP_H
#define TD_DEM_STEP_H

#include "dem_integrate.h"
#include "dem_pair.h"
#include "dem_wall.h"

/* Both stages deal the blocks to the threads round-robin, TD_DEM_STEP_CHUNK at a time: the bed's
   blocks are in cell order (z slowest), so halves would give one thread the dense, floor-touching
   bottom and the other the loose top; dealt in chunks, each thread gets both (load balance). */
enum { TD_DEM_STEP_CHUNK = 8 };

/* Stage 1; returns the pair contacts and writes the wall contacts. wa->block sets the blocks. */
int dem_step_forces(const td_dem_wall_arrays *wa, const td_dem_pair_arrays *pa, int *wall_contacts);
/* Stage 2 over the blocks of stage 1 (block particles each); returns the largest squared
   displacement (m^2) from x0, y0, z0 after the move (the skin criterion of the next step: a max is
   exact in any order). */
double dem_step_gather_integrate(const td_dem_gather_arrays *g, const td_dem_integrate_arrays *ia, const double *x0,
                                 const double *y0, const double *z0, int block);

#endif

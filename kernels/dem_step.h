/* kernels/dem_step.h: the DEM step in one pass over the particles (dem_step's path).
 *
 * In the cell-sorted half list a row i pairs i only with particles j > i. So once the rows up to i
 * are done, particle i has every force it will get this step and no later row reads it: it can be
 * gathered and moved at once, while its data is still in cache. Each thread takes a contiguous
 * range of blocks and runs, block by block: the wall forces (they write f, t), the pair rows (each
 * adds its i side and writes its pairs' slots), then the gather and the move of the block's
 * particles. The only exception is a thread's halo: its particles that rows of the threads before
 * it pair with (first[j] < the thread's first particle: the first row that pairs with j). Those
 * wait for the one barrier of the step, then are gathered and moved by their own thread. On a
 * periodic axis the halo is two slabs, the start of the range and its wrap-around partners.
 *
 * Every particle sees exactly the operations of the separate kernels (dem_forces + dem_integrate)
 * in the same order, whichever thread and whenever: the same bits for any thread count. One pass
 * instead of two: the forces, slots and state are read back from cache, not from memory, and one
 * barrier per step instead of two.
 */
#ifndef TD_DEM_STEP_H
#define TD_DEM_STEP_H

#include "dem_integrate.h"
#include "dem_pair.h"
#include "dem_wall.h"

/* The fused step over wa->block-sized blocks. first[j] (count entries): the first row that pairs
   with j (j itself when none). Returns the pair contacts, writes the wall
   contacts and the largest squared displacement (m^2) from x0, y0, z0 after the move (the skin
   criterion of the next step: a max is exact in any order). */
int dem_step_fused_pass(const td_dem_wall_arrays *wa, const td_dem_pair_arrays *pa, const td_dem_gather_arrays *g,
                        const td_dem_integrate_arrays *ia, const double *x0, const double *y0, const double *z0,
                        const int32_t *first, int *wall_contacts, double *moved2);

#endif

/* src/dem/dem_parallel.h: the threads of the DEM step. The kernels (kernels/dem_wall.h, dem_pair.h,
 * dem_integrate.h) are serial functions over a block, a range of rows or one particle; this file
 * runs them on the OpenMP team: the separate kernels' parallel loops (dem_parallel_walls, _pairs,
 * _gather, _integrate: the --profile path) and the fused step with its chunk claims and
 * release/acquire flags (dem_parallel_fused). Kept out of kernels/, whose files hold no threading
 * (the Makefile refuses `omp parallel`, omp_* calls and __atomic builtins there).
 *
 * The fused step: the DEM step in one pass over the particles (dem_step's default path).
 *
 * In the cell-sorted half list a row i pairs i only with particles j > i. So once the rows that
 * pair with i are done (rows first[i] .. i), particle i has every force it will get this step and
 * no later row reads it: it can be gathered and moved at once, while its data is still in cache.
 * The work comes in chunks of consecutive particles (dem_pair.h); a chunk runs on one thread,
 * block by block: the wall forces of the blocks that the block's rows reach (walls write f, t, so
 * they come before any row adds to them), the pair rows, the moves of the block's particles. A
 * particle whose first row lies in an earlier chunk (the chunk's first
 * plane of cells, and on a periodic axis the wrap-around partners) moves only once those chunks
 * are done (a release/acquire flag per chunk); until then it waits in its chunk's deferred list,
 * retried after each chunk and at the end, after the one barrier of the step.
 *
 * Forces: a particle's force and torque live only while its chunk runs (walls, rows, move), so
 * with a buffer (force_buf) each thread keeps them in its own chunk-sized arrays, which stay in
 * cache, instead of the whole f and t arrays, which went to memory and back every step (96 bytes
 * per particle-step of the ~600 the step moved). A deferred particle takes its sums along into the
 * deferred list. Without a buffer the whole arrays are used and hold the step's forces after it.
 *
 * Partners: the rows read each partner's state (position, radius, velocities, 1/m) by gathers
 * from eleven arrays unless the thread has written them as records into its ring (dem_pair_mirror)
 * just ahead of the rows, up to the farthest partner of the block (at most ring_size ahead): one
 * load per partner and a transpose per 8 instead of 11 gathers per 8.
 *
 * Scheduling: each thread runs its own contiguous range of chunks in order, then takes chunks from
 * the back of the other threads' ranges (a claim per chunk): a thread slowed by the machine is
 * helped instead of waited for. Every particle sees exactly the operations of the separate kernels
 * (dem_forces + dem_integrate) in the same order, whichever thread and whenever: the same bits for
 * any thread count and any schedule.
 */
#ifndef TD_DEM_PARALLEL_H
#define TD_DEM_PARALLEL_H

#include "dem_body_wall.h"
#include "dem_integrate.h"
#include "dem_pair.h"
#include "dem_wall.h"

/* The chunks of the step and their scratch (owned by the particle system). */
typedef struct td_dem_chunks {
    int size;                  /* particles per chunk, a multiple of the wall block */
    const int32_t *first;      /* count: the first row that pairs with j (j itself when none) */
    const int32_t *block_reach;   /* blocks: 1 + the farthest partner of the block's rows */
    const int32_t *block_first;   /* blocks: the least first[] of the block's particles */
    int32_t *claim;            /* chunks: 0 free, t + 1 claimed by thread t */
    int32_t *done;             /* chunks: 1 when its rows have run */
    int32_t *deferred_count;   /* chunks */
    int32_t *deferred;         /* count: chunk c's deferred particles from c * size on */
    double *force_buf;         /* threads * 6 * buf_stride: each thread's chunk forces and torques
                                  (NULL: the whole arrays of the kernels' views) */
    int buf_stride;            /* >= size */
    double *deferred_f;        /* 6 * count: with force_buf, a deferred particle's sums so far */
    double *ring;              /* threads * 12 * ring_size: each thread's partner records (dem_pair.h,
                                  4 then 8 doubles per entry), 64-byte aligned; NULL: none */
    int ring_size;             /* entries per thread, a power of two */
} td_dem_chunks;

/* The buffer stride for chunks of size particles: 37 lines more, so that the six arrays of one
   thread do not share cache sets. */
static inline int dem_parallel_buf_stride(int size) { return size + 37 * 8; }

/* The separate kernels over every block, chunk or particle (each returns what its kernel counts:
   wall contacts, pair contacts). Chunks of pairs run in parallel, rows in order within each. The
   body walls (ba, NULL: none) of a block run right after its fixed walls, in the fused step too. */
int dem_parallel_walls(const td_dem_wall_arrays *a, const td_dem_body_wall_arrays *ba);
int dem_parallel_pairs(const td_dem_pair_arrays *a);
void dem_parallel_gather(const td_dem_gather_arrays *g);
void dem_parallel_integrate(const td_dem_integrate_arrays *a);

/* The fused step. Returns the pair contacts, writes the wall contacts and the largest squared
   displacement (m^2) from x0, y0, z0 after the move (the skin criterion of the next step: a max is
   exact in any order). */
int dem_parallel_fused(const td_dem_wall_arrays *wa, const td_dem_body_wall_arrays *ba, const td_dem_pair_arrays *pa,
                       const td_dem_gather_arrays *g,
                       const td_dem_integrate_arrays *ia, const double *x0, const double *y0, const double *z0,
                       const td_dem_chunks *ch, int *wall_contacts, double *moved2);

#endif

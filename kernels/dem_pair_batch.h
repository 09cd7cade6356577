/* kernels/dem_pair_batch.h: the batched pair kernel's scratch and the helpers both of its
 * instruction-set paths use (included by kernels/dem_pair.c only, with dem_pair_avx512.h or
 * dem_pair_portable.h: one translation unit, so the passes inline as they did in one file).
 */
#ifndef TD_DEM_PAIR_BATCH_H
#define TD_DEM_PAIR_BATCH_H

#include "dem_pair.h"

/* ---- the batched kernel (hertz_only) --------------------------------------------------------
 *
 * A row has ~4 pairs, ~2 of them touching: too short for 8-wide vectors and full of unpredictable
 * branches. So consecutive rows are taken together, up to TD_DEM_BATCH pairs (a contiguous range
 * of the half list), through three passes:
 *   A. per pair: separation (minimum image) and overlap test, and the touching pairs compacted
 *      into a contact list (row, partner, pair, separation); the touch flags written; the slot
 *      and spring of a pair that stopped touching zeroed. With AVX-512 one vector loop with compress stores (no branch but
 *      the rare ended contact); otherwise a vector loop and a branch-free scalar compaction;
 *   B. per contact, one straight-line vector loop (selects only, no branch): the law of
 *      dem_pair_force_one, operation for operation; one material pair: the coefficients are
 *      loop constants instead of gathers;
 *   C. per contact in pair order: spring written back, the j side delivered (its slot, or j's
 *      force directly: dem_pair_deliver), the i side added to i's force.
 * IEEE +, -, *, / and sqrt round the same in a vector lane as in a scalar register, and the C
 * build contracts no multiply-add (ISO C mode: -ffp-contract=off; the intrinsics name each
 * operation), so this is the same bits as dem_pair_forces_row (tests/test_dem.c compares them byte
 * for byte), wherever batches are cut. */
enum {
    TD_DEM_BATCH = 256,
    /* array lengths: 33 lines per double array, 17 per int array, so that the arrays read and
       written together at one index do not all fall into one or two sets of the L1 (arrays 2 KiB
       apart share a set every other array); the slack also takes a full vector written past the end */
    TD_DEM_BATCH_D = TD_DEM_BATCH + 8,
    TD_DEM_BATCH_I = TD_DEM_BATCH + 16
};

typedef struct td_dem_batch {
    int32_t i[TD_DEM_BATCH_I];               /* row of each pair of the batch */
    int32_t hit[TD_DEM_BATCH_I];             /* 1 = touching (portable pass A only) */
    double dx[TD_DEM_BATCH_D], dy[TD_DEM_BATCH_D], dz[TD_DEM_BATCH_D], d2[TD_DEM_BATCH_D];  /* per pair (portable A) */
    /* per contact, in pair order */
    int32_t ck[TD_DEM_BATCH_I], ci[TD_DEM_BATCH_I], cj[TD_DEM_BATCH_I];                     /* pair of the batch, i, j */
    double cdx[TD_DEM_BATCH_D], cdy[TD_DEM_BATCH_D], cdz[TD_DEM_BATCH_D], cd2[TD_DEM_BATCH_D];  /* m, m^2 */
    double crj[TD_DEM_BATCH_D];                                                             /* m  j's radius */
    double jvx[TD_DEM_BATCH_D], jvy[TD_DEM_BATCH_D], jvz[TD_DEM_BATCH_D];                   /* m/s    j side */
    double jwx[TD_DEM_BATCH_D], jwy[TD_DEM_BATCH_D], jwz[TD_DEM_BATCH_D], jim[TD_DEM_BATCH_D];  /* rad/s, 1/kg */
    double ir[TD_DEM_BATCH_D], iim[TD_DEM_BATCH_D];                                         /* m, 1/kg  i side */
    double ivx[TD_DEM_BATCH_D], ivy[TD_DEM_BATCH_D], ivz[TD_DEM_BATCH_D];                   /* m/s      i side */
    double iwx[TD_DEM_BATCH_D], iwy[TD_DEM_BATCH_D], iwz[TD_DEM_BATCH_D];                   /* rad/s    i side */
    double sx[TD_DEM_BATCH_D], sy[TD_DEM_BATCH_D], sz[TD_DEM_BATCH_D];                      /* m  spring */
    double f[6][TD_DEM_BATCH_D];                                                            /* N  slot */
} td_dem_batch;

/* The springs of the pairs TD_DEM_PREFETCH ahead (8 pairs: 3 lines). The law reads the springs of
   the contacts only, by gathers, which the hardware does not prefetch: without this every line of
   the spring stream came from memory at the law's gather (a third of the law's time). */
enum { TD_DEM_PREFETCH = 2 * TD_DEM_BATCH };
static inline void dem_prefetch_springs(const char *c, const char *end)
{
    if (c + 192 > end) return;
    __builtin_prefetch(c, 1, 3);
    __builtin_prefetch(c + 64, 1, 3);
    __builtin_prefetch(c + 128, 1, 3);
}

/* The other pair streams of pass A at pair p (TD_DEM_PREFETCH ahead, called every 8 pairs), before
   end: the partners (4 bytes a pair) and the touch flags (1 byte, a line per 64 pairs). The
   hardware does not keep these slow streams ahead either: pass A's touch test was the step's
   hottest instruction (it waited on the flags' lines). */
static inline void dem_prefetch_pairs(const td_dem_pair_arrays *a, int64_t p, int64_t end)
{
    if (p >= end) return;
    __builtin_prefetch(a->pair_j + p, 0, 3);
    if ((p & 63) < 8) __builtin_prefetch(a->touch + p, 1, 3);
}

/* A pair that stopped touching forgets its spring and slot (as dem_pair_force_one). */
static inline void dem_batch_forget(const td_dem_pair_arrays *a, int64_t p)
{
    double *h = a->history + 3 * p;
    h[0] = h[1] = h[2] = 0.0;
    int32_t s = dem_pair_slot(a, p);
    if (s >= 0) {
        double *f = a->force + 6 * (int64_t)s;
        f[0] = f[1] = f[2] = f[3] = f[4] = f[5] = 0.0;
    }
    a->touch[p] = 0;
}

/* Particle j's records (dem_pair_mirror), unless j lies from limit on and does not wait for the
   caller's rows (first[j] >= limit: it may be moving on another thread, and no row reads it). */
static inline void dem_mirror_one(const td_dem_pair_arrays *a, double *ring4, double *ring8, int ring_mask, int j,
                                  const int32_t *first, int limit)
{
    if (j >= limit && first[j] >= limit) return;
    double *r4 = ring4 + 4 * (size_t)(j & ring_mask), *r8 = ring8 + 8 * (size_t)(j & ring_mask);
    r4[0] = a->x[j], r4[1] = a->y[j], r4[2] = a->z[j], r4[3] = a->radius[j];
    r8[0] = a->vx[j], r8[1] = a->vy[j], r8[2] = a->vz[j], r8[3] = a->wx[j], r8[4] = a->wy[j], r8[5] = a->wz[j];
    r8[6] = a->inv_mass[j], r8[7] = a->radius[j];
}

#endif

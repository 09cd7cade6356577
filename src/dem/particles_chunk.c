/* src/dem/particles_chunk.c: the chunks of a particle system, the step's unit of work (kernels/dem_pair.h,
 * src/dem/dem_parallel.h): their size, and at each rebuild (step 6 of particles_neighbour.c) the slots
 * of the pairs between chunks in the transpose order (the gather streams them), each particle's
 * first partner row and each block's reach (the fused step's readiness test and wall runs).
 */
#include "particles_internal.h"

#include <string.h>

int particles_chunk(const td_particles *ps)
{
    if (ps->chunk_size > 0) return ps->chunk_size;  /* fixed by the last rebuild */
    return particles_chunk_for(ps, ps->count);
}

/* The chunk for n particles: the spec's, or about n / 12 within [4, 32] blocks (TD_DEM_CHUNK), so
   that a few thousand particles still make enough chunks for two threads to share. A function of
   n only, never of the thread count: the results depend on it. */
int particles_chunk_for(const td_particles *ps, int n)
{
    int c = ps->spec.chunk > 0 ? ps->spec.chunk : n / 12;
    if (ps->spec.chunk <= 0) c = c < 4 * TD_DEM_BLOCK ? 4 * TD_DEM_BLOCK : c > TD_DEM_CHUNK ? TD_DEM_CHUNK : c;
    return (c + TD_DEM_BLOCK - 1) / TD_DEM_BLOCK * TD_DEM_BLOCK;
}

void particles_build_chunks(td_particles *ps)
{
    const int n = ps->count;
    int chunk = ps->chunk_size = particles_chunk_for(ps, n), nchunks = (n + chunk - 1) / chunk;
    if (nchunks > ps->chunk_capacity) {
        ps->chunk_claim = td_realloc(ps->chunk_claim, (size_t)nchunks * sizeof(int32_t));
        ps->chunk_done = td_realloc(ps->chunk_done, (size_t)nchunks * sizeof(int32_t));
        ps->chunk_deferred_count = td_realloc(ps->chunk_deferred_count, (size_t)nchunks * sizeof(int32_t));
        ps->chunk_capacity = nchunks;
    }
    memset(ps->rev_start, 0, (size_t)(n + 1) * sizeof(int32_t));
    int64_t cross = 0;
    /* a partner j > i lies in another chunk exactly when it lies past the end of i's */
    for (int i = 0; i < n; ++i) {
        const int32_t end = (i / chunk + 1) * chunk;
        for (int64_t p = ps->pair_start[i]; p < ps->pair_start[i + 1]; ++p) {
            int32_t j = ps->pair_j[p];
            if (j >= end) ps->rev_start[j + 1]++, ++cross;
        }
    }
    for (int i = 0; i < n; ++i) ps->rev_start[i + 1] += ps->rev_start[i];
    ps->cross_count = cross;
    if (cross > ps->slot_capacity) {
        int64_t sc = cross + cross / 8 + 64;
        ps->rev_pair = td_realloc(ps->rev_pair, (size_t)sc * sizeof(int32_t));
        ps->pair_force = td_realloc(ps->pair_force, (size_t)sc * 6 * sizeof(double));
        if (ps->rolling) ps->slot_couple = td_realloc(ps->slot_couple, (size_t)sc * 3 * sizeof(double));
        ps->slot_capacity = sc;
    }
    int32_t *cnt = ps->scratch_count;  /* free after the half list: the next free slot per j */
    memcpy(cnt, ps->rev_start, (size_t)(n + 1) * sizeof(int32_t));
    for (int i = 0; i < n; ++i) ps->pair_first[i] = i;
    for (int i = 0; i < n; ++i) {
        const int32_t end = (i / chunk + 1) * chunk;
        for (int64_t p = ps->pair_start[i]; p < ps->pair_start[i + 1]; ++p) {
            int32_t j = ps->pair_j[p];
            if (i < ps->pair_first[j]) ps->pair_first[j] = i;  /* rows come in ascending order */
            if (j < end) {
                ps->pair_slot[p] = -1;
                continue;
            }
            int32_t k = cnt[j]++;
            ps->rev_pair[k] = (int32_t)p;
            ps->pair_slot[p] = k;
        }
    }
    if (cross > 0) memset(ps->pair_force, 0, (size_t)cross * 6 * sizeof(double));
    if (cross > 0 && ps->slot_couple) memset(ps->slot_couple, 0, (size_t)cross * 3 * sizeof(double));
    for (int b = 0; b * TD_DEM_BLOCK < n; ++b) {
        int i0 = b * TD_DEM_BLOCK, i1 = i0 + TD_DEM_BLOCK < n ? i0 + TD_DEM_BLOCK : n;
        int32_t far = i1 - 1;
        for (int64_t p = ps->pair_start[i0]; p < ps->pair_start[i1]; ++p) far = ps->pair_j[p] > far ? ps->pair_j[p] : far;
        ps->block_reach[b] = far + 1;
        int32_t lo = i1;
        for (int i = i0; i < i1; ++i) lo = ps->pair_first[i] < lo ? ps->pair_first[i] : lo;
        ps->block_first[b] = lo;
    }
}

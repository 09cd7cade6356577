/* src/dem/dem_parallel.c: see dem_parallel.h. */
#include "dem_parallel.h"

#include <stdbool.h>
#include <string.h>

#ifdef _OPENMP
#include <omp.h>
#endif

/* Have the rows of chunks cf .. c-1 all run? (acquire: their slots and reads are then done) */
int dem_parallel_walls(const td_dem_wall_arrays *a, const td_dem_body_wall_arrays *ba)
{
    int nblocks = (a->count + a->block - 1) / a->block;
    int touching = 0;
#pragma omp parallel for schedule(static) reduction(+ : touching)
    for (int b = 0; b < nblocks; ++b) {
        touching += dem_wall_forces_block(a, b);
        if (ba) touching += dem_body_walls_block(ba, b);
    }
    return touching;
}

int dem_parallel_pairs(const td_dem_pair_arrays *a)
{
    int touching = 0;
    /* chunks in parallel: a chunk's rows add only to its own particles (and to slots), in order.
       The integer count is order-free. */
    int chunk = a->chunk > 0 ? a->chunk : (a->count > 0 ? a->count : 1);
    int nchunks = (a->count + chunk - 1) / chunk;
#pragma omp parallel for schedule(dynamic, 1) reduction(+ : touching)
    for (int c = 0; c < nchunks; ++c) {
        int i1 = (c + 1) * chunk < a->count ? (c + 1) * chunk : a->count;
        touching += dem_pair_forces_rows(a, c * chunk, i1);
    }
    return touching;
}

void dem_parallel_gather(const td_dem_gather_arrays *g)
{
#pragma omp parallel for schedule(static)
    for (int i = 0; i < g->count; ++i) dem_gather_one(g, i);
}

void dem_parallel_integrate(const td_dem_integrate_arrays *a)
{
#pragma omp parallel for schedule(static)
    for (int i = 0; i < a->count; ++i) dem_integrate_one(a, i);
}

/* ---- the fused step ------------------------------------------------------------------------- */

static bool dem_chunks_done(const int32_t *done, int cf, int c)
{
    for (int k = cf; k < c; ++k)
        if (!__atomic_load_n(&done[k], __ATOMIC_ACQUIRE)) return false;
    return true;
}

typedef struct dem_step_ctx {
    const td_dem_wall_arrays *wa;
    const td_dem_body_wall_arrays *ba;  /* NULL: no body walls */
    const td_dem_pair_arrays *pa;
    const td_dem_gather_arrays *g;
    const td_dem_integrate_arrays *ia;
    const double *x0, *y0, *z0;
    const td_dem_chunks *ch;
    int n, nchunks;
} dem_step_ctx;

/* Particle i's force and torque saved at deferral (force_buf): views of the gather and the
   integration that find them at e[0 .. 5]. */
static inline void dem_step_saved_views(const dem_step_ctx *s, int i, double *e, td_dem_gather_arrays *g,
                                        td_dem_integrate_arrays *ia)
{
    *g = *s->g, *ia = *s->ia;
    g->fx = e, g->fy = e + 1, g->fz = e + 2, g->tx = e + 3, g->ty = e + 4, g->tz = e + 5, g->fbase = i;
    ia->fx = e, ia->fy = e + 1, ia->fz = e + 2, ia->tx = e + 3, ia->ty = e + 4, ia->tz = e + 5, ia->fbase = i;
}

/* Gather and move particle i; returns its squared displacement from x0. */
static inline double dem_step_move(const dem_step_ctx *s, int i)
{
    dem_gather_one(s->g, i);
    dem_integrate_one(s->ia, i);
    double dx = s->ia->x[i] - s->x0[i], dy = s->ia->y[i] - s->y0[i], dz = s->ia->z[i] - s->z0[i];
    return dx * dx + dy * dy + dz * dz;
}

/* May particle i of chunk c move? Every row that reads it (first[i] .. i) must have run: those of
   its own chunk (from c * size on) have, the earlier chunks must be done. */
static inline bool dem_step_ready(const dem_step_ctx *s, int i, int c)
{
    int f = s->ch->first[i];
    return f >= c * s->ch->size || dem_chunks_done(s->ch->done, f / s->ch->size, c);
}

/* Move the deferred particles of the chunks this thread ran (claim t + 1) that may move now (all:
   every chunk is done). Returns the largest squared displacement. */
static double dem_step_retry(const dem_step_ctx *s, int t, bool all)
{
    const td_dem_chunks *ch = s->ch;
    double m2 = 0.0;
    for (int c = 0; c < s->nchunks; ++c) {
        if (__atomic_load_n(&ch->claim[c], __ATOMIC_RELAXED) != t + 1 || ch->deferred_count[c] == 0) continue;
        int32_t *list = ch->deferred + (int64_t)c * ch->size;
        double *saved = ch->force_buf ? ch->deferred_f + (int64_t)c * ch->size * 6 : NULL;  /* sums taken along */
        int keep = 0;
        for (int k = 0; k < ch->deferred_count[c]; ++k) {
            int i = list[k];
            if (all || dem_step_ready(s, i, c)) {
                double d;
                if (saved) {
                    dem_step_ctx l = *s;
                    td_dem_gather_arrays g;
                    td_dem_integrate_arrays ia;
                    dem_step_saved_views(s, i, saved + 6 * k, &g, &ia);
                    l.g = &g, l.ia = &ia;
                    d = dem_step_move(&l, i);
                } else {
                    d = dem_step_move(s, i);
                }
                m2 = d > m2 ? d : m2;
            } else {
                if (saved && keep != k) memcpy(saved + 6 * keep, saved + 6 * k, 6 * sizeof(double));
                list[keep++] = i;
            }
        }
        ch->deferred_count[c] = keep;
    }
    return m2;
}

/* Chunk c, block by block: the walls of the blocks its rows reach (they write f, t), the pair
   rows, and the moves of the block's particles that may move, the others deferred. */
static void dem_step_chunk(const dem_step_ctx *s0, int c, int t, int *touching, int *walls, double *m2)
{
    const td_dem_chunks *ch = s0->ch;
    const int block = s0->wa->block;
    int i0 = c * ch->size, i1 = i0 + ch->size < s0->n ? i0 + ch->size : s0->n;
    int32_t *list = ch->deferred + (int64_t)c * ch->size;
    /* the kernels' views, with this thread's force buffer for the chunk's particles */
    td_dem_wall_arrays wa = *s0->wa;
    td_dem_pair_arrays pa = *s0->pa;
    td_dem_gather_arrays g = *s0->g;
    td_dem_integrate_arrays ia = *s0->ia;
    td_dem_body_wall_arrays ba;
    if (s0->ba) ba = *s0->ba;
    double *saved = NULL;
    if (ch->force_buf) {
        double *b = ch->force_buf + (int64_t)t * 6 * ch->buf_stride;
        const int64_t st = ch->buf_stride;
        wa.fx = pa.fx = g.fx = b, wa.fy = pa.fy = g.fy = b + st, wa.fz = pa.fz = g.fz = b + 2 * st;
        wa.tx = pa.tx = g.tx = b + 3 * st, wa.ty = pa.ty = g.ty = b + 4 * st, wa.tz = pa.tz = g.tz = b + 5 * st;
        ia.fx = b, ia.fy = b + st, ia.fz = b + 2 * st, ia.tx = b + 3 * st, ia.ty = b + 4 * st, ia.tz = b + 5 * st;
        wa.fbase = pa.fbase = g.fbase = ia.fbase = i0;
        saved = ch->deferred_f + (int64_t)c * ch->size * 6;
        if (s0->ba) {
            ba.base.fx = wa.fx, ba.base.fy = wa.fy, ba.base.fz = wa.fz;
            ba.base.tx = wa.tx, ba.base.ty = wa.ty, ba.base.tz = wa.tz, ba.base.fbase = i0;
        }
    }
    double *ring4 = NULL, *ring8 = NULL;
    int mirrored = i0;  /* the ring holds particles i0 (or the current block) .. mirrored-1 */
    if (ch->ring) {
        ring4 = ch->ring + (int64_t)t * 12 * ch->ring_size, ring8 = ring4 + 4 * (int64_t)ch->ring_size;
        pa.ring4 = ring4, pa.ring8 = ring8, pa.ring_mask = ch->ring_size - 1, pa.ring_hi = i0;
    }
    dem_step_ctx l = *s0;
    l.wa = &wa, l.pa = &pa, l.g = &g, l.ia = &ia;
    const dem_step_ctx *s = &l;
    int nd = 0;
    int walled = i0;  /* the walls have run for the chunk's particles before this one */
    for (int b0 = i0; b0 < i1; b0 += block) {
        int b1 = b0 + block < i1 ? b0 + block : i1;
        /* the walls write f and t, so they run before any row that adds to them: up to the
           farthest partner of this block's rows, just ahead of the rows (their data is then still
           in cache when the rows come) */
        int reach = ch->block_reach[b0 / block] < i1 ? ch->block_reach[b0 / block] : i1;
        for (; walled < reach; walled += block) {
            *walls += dem_wall_forces_block(s->wa, walled / block);
            if (s0->ba) *walls += dem_body_walls_block(&ba, walled / block);  /* adds after the walls */
        }
        if (ring4) {  /* the partners of this block's rows, as far as the ring reaches */
            int far = ch->block_reach[b0 / block], cap = b0 + ch->ring_size < s->n ? b0 + ch->ring_size : s->n;
            far = far < cap ? far : cap;
            if (far > mirrored)
                dem_pair_mirror(&pa, ring4, ring8, ch->ring_size - 1, mirrored, far, ch->first, i1), mirrored = far;
            pa.ring_hi = mirrored;
        }
        *touching += dem_pair_forces_rows(s->pa, b0, b1);
        /* a block whose particles' first rows all lie in this chunk (all but its first plane of
           columns) moves in one vector loop; otherwise particle by particle, some deferred */
        if (ch->block_first[b0 / block] >= i0) {
            if (s->g->rev_start[b0] != s->g->rev_start[b1])  /* some particle of the block has slots */
                for (int i = b0; i < b1; ++i)
                    if (s->g->rev_start[i] != s->g->rev_start[i + 1]) dem_gather_one(s->g, i);
            double d = dem_integrate_range(s->ia, b0, b1, s->x0, s->y0, s->z0);
            *m2 = d > *m2 ? d : *m2;
            continue;
        }
        for (int i = b0; i < b1; ++i) {
            if (dem_step_ready(s, i, c)) {
                double d = dem_step_move(s, i);
                *m2 = d > *m2 ? d : *m2;
            } else {
                if (saved) {  /* the buffer is the next chunk's: take the sums along */
                    double *e = saved + 6 * nd;
                    int64_t q = i - i0;
                    e[0] = wa.fx[q], e[1] = wa.fy[q], e[2] = wa.fz[q], e[3] = wa.tx[q], e[4] = wa.ty[q], e[5] = wa.tz[q];
                }
                list[nd++] = i;
            }
        }
    }
    ch->deferred_count[c] = nd;
    __atomic_store_n(&ch->done[c], 1, __ATOMIC_RELEASE);
    double d = dem_step_retry(s0, t, false);
    *m2 = d > *m2 ? d : *m2;
}

static bool dem_step_claim(const td_dem_chunks *ch, int c, int t)
{
    int32_t free_ = 0;
    return __atomic_compare_exchange_n(&ch->claim[c], &free_, t + 1, false, __ATOMIC_ACQ_REL, __ATOMIC_RELAXED);
}

int dem_parallel_fused(const td_dem_wall_arrays *wa, const td_dem_body_wall_arrays *ba, const td_dem_pair_arrays *pa,
                       const td_dem_gather_arrays *g,
                       const td_dem_integrate_arrays *ia, const double *x0, const double *y0, const double *z0,
                       const td_dem_chunks *ch, int *wall_contacts, double *moved2)
{
    const int n = wa->count;
    dem_step_ctx s = {.wa = wa, .ba = ba, .pa = pa, .g = g, .ia = ia, .x0 = x0, .y0 = y0, .z0 = z0, .ch = ch, .n = n,
                      .nchunks = (n + ch->size - 1) / ch->size};
    if (s.nchunks > 0) {
        memset(ch->claim, 0, (size_t)s.nchunks * sizeof(int32_t));
        memset(ch->done, 0, (size_t)s.nchunks * sizeof(int32_t));
        memset(ch->deferred_count, 0, (size_t)s.nchunks * sizeof(int32_t));
    }
    int touching = 0, walls = 0;
    double m2 = 0.0;
#pragma omp parallel reduction(+ : touching, walls) reduction(max : m2)
    {
        int t = 0, nt = 1;
#ifdef _OPENMP
        t = omp_get_thread_num(), nt = omp_get_num_threads();
#endif
        /* own chunks first, in order (each waits on the one before only at the range's start);
           then help the other threads from the back of their ranges */
        int k = s.nchunks;
        for (int c = k * t / nt; c < k * (t + 1) / nt && dem_step_claim(ch, c, t); ++c)
            dem_step_chunk(&s, c, t, &touching, &walls, &m2);
        for (int u = 1; u < nt; ++u) {
            int v = (t + u) % nt;
            for (int c = k * (v + 1) / nt - 1; c >= k * v / nt && dem_step_claim(ch, c, t); --c)
                dem_step_chunk(&s, c, t, &touching, &walls, &m2);
        }
#pragma omp barrier
        double d = dem_step_retry(&s, t, true);
        m2 = d > m2 ? d : m2;
    }
    *wall_contacts = walls;
    *moved2 = m2;
    return touching;
}

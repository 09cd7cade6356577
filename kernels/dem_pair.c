/* kernels/dem_pair.c: the pair loop and the gather (see dem_pair.h). */
#include "dem_pair.h"

#include <stdbool.h>

int dem_pair_forces_row(const td_dem_pair_arrays *a, int i)
{
    int touching = 0;
    int32_t cross_from = dem_pair_cross_from(a, i);
    const double r = a->radius[i];
    const int64_t q = i - a->fbase;
    for (int64_t p = a->pair_start[i]; p < a->pair_start[i + 1]; ++p) {
        double f[9];
        int j = a->pair_j[p];
        if (!dem_pair_force_one(a, i, j, p, f)) continue;
        /* each contact's sides straight into j and i, in pair order (as LIGGGHTS; no row sums: their
           variable length cost a mispredicted branch per row in the batched kernel) */
        dem_pair_deliver(a, j, p, cross_from, f);
        a->fx[q] -= f[0], a->fy[q] -= f[1], a->fz[q] -= f[2];
        a->tx[q] -= r * f[3], a->ty[q] -= r * f[4], a->tz[q] -= r * f[5];
        if (a->roll) a->tx[q] -= f[6], a->ty[q] -= f[7], a->tz[q] -= f[8];  /* i gets the opposite of j's couple */
        ++touching;
    }
    return touching;
}

int dem_pair_forces(const td_dem_pair_arrays *a)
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

void dem_gather_forces(const td_dem_gather_arrays *g)
{
#pragma omp parallel for schedule(static)
    for (int i = 0; i < g->count; ++i) dem_gather_one(g, i);
}

void dem_gather_one(const td_dem_gather_arrays *g, int i)
{
    int32_t k0 = g->rev_start[i], k1 = g->rev_start[i + 1];
    if (k0 == k1) return;
    double fx = 0.0, fy = 0.0, fz = 0.0, cx = 0.0, cy = 0.0, cz = 0.0, mx = 0.0, my = 0.0, mz = 0.0;
    for (int32_t k = k0; k < k1; ++k) {
        const double *f = g->force + 6 * (int64_t)k;
        fx += f[0], fy += f[1], fz += f[2];
        cx += f[3], cy += f[4], cz += f[5];
        if (g->couple) {
            const double *m = g->couple + 3 * (int64_t)k;
            mx += m[0], my += m[1], mz += m[2];
        }
    }
    double r = g->radius[i];
    int64_t q = i - g->fbase;
    g->fx[q] += fx, g->fy[q] += fy, g->fz[q] += fz;
    g->tx[q] -= r * cx, g->ty[q] -= r * cy, g->tz[q] -= r * cz;
    if (g->couple) g->tx[q] += mx, g->ty[q] += my, g->tz[q] += mz;
}

/* ---- the batched kernel (hertz_only) --------------------------------------------------------
 *
 * A row has ~4 pairs, ~2 of them touching: too short for 8-wide vectors and full of unpredictable
 * branches. So consecutive rows are taken together, up to TD_DEM_BATCH pairs (a contiguous range
 * of the half list), through three passes:
 *   A. per pair: separation (minimum image) and overlap test, and the touching pairs compacted
 *      into a contact list (row, partner, pair, separation); the slot and spring of a pair that
 *      stopped touching zeroed. With AVX-512 one vector loop with compress stores (no branch but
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

#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512BW__)
#include <immintrin.h>

/* Minimum image of 8 separations on an axis of period per (> 0), as dem_min_image. */
static inline __m512d dem_min_image8(__m512d d, double per)
{
    __m512d p = _mm512_set1_pd(per), h = _mm512_set1_pd(0.5 * per), mh = _mm512_set1_pd(-0.5 * per);
    __mmask8 hi = _mm512_cmp_pd_mask(d, h, _CMP_GT_OQ);
    __mmask8 lo = _mm512_cmp_pd_mask(d, mh, _CMP_LT_OQ) & (__mmask8)~hi;
    d = _mm512_mask_sub_pd(d, hi, d, p);
    return _mm512_mask_add_pd(d, lo, d, p);
}

/* The row of each pair of rows r0 .. r1-1 (a row of up to 8 pairs in one masked store). */
static void dem_batch_fill(const td_dem_pair_arrays *a, td_dem_batch *restrict b, int r0, int r1, int64_t q0)
{
    for (int i = r0; i < r1; ++i) {
        int64_t p0 = a->pair_start[i], len = a->pair_start[i + 1] - p0;
        int32_t *o = b->i + (p0 - q0);
        if (len <= 8) {
            _mm256_mask_storeu_epi32(o, (__mmask8)((1u << len) - 1u), _mm256_set1_epi32(i));
        } else {
            for (int64_t k = 0; k < len; ++k) o[k] = i;
        }
    }
}

/* arr[base + rel[lane]] for rel in 0 .. 15: two loads and a permute instead of a gather (a gather
   of 8 costs several times that here). Rows of the batch are consecutive particles, so the i sides
   of 8 lanes almost always lie in such a window. */
static inline __m512d dem_window16(const double *arr, int base, int count, __m512i rel)
{
    int valid = count - base;
    __m512d lo, hi;
    if (valid >= 16) {
        lo = _mm512_loadu_pd(arr + base), hi = _mm512_loadu_pd(arr + base + 8);
    } else {
        lo = _mm512_maskz_loadu_pd(valid >= 8 ? (__mmask8)0xff : (__mmask8)((1u << valid) - 1u), arr + base);
        hi = _mm512_maskz_loadu_pd(valid > 8 ? (__mmask8)((1u << (valid - 8)) - 1u) : (__mmask8)0, arr + base + 8);
    }
    return _mm512_permutex2var_pd(lo, rel, hi);
}

/* Lanes 0 .. live-1 of rows vi (ascending, from ri[0]): the window offsets, or false when the rows
   span more than 16 particles. */
static inline bool dem_window_rel(const int32_t *ri, __mmask8 live, __m256i vi, __m512i *rel)
{
    int last = 31 - __builtin_clz((unsigned)live);
    if (ri[last] - ri[0] >= 16) return false;
    *rel = _mm512_cvtepi32_epi64(_mm256_sub_epi32(vi, _mm256_set1_epi32(ri[0])));
    return true;
}

/* Records p[0 .. 7] (8 doubles each) transposed: o[q] holds field q of the 8 records. */
static inline void dem_transpose8(const double *const p[8], __m512d o[8])
{
    __m512d r0 = _mm512_loadu_pd(p[0]), r1 = _mm512_loadu_pd(p[1]), r2 = _mm512_loadu_pd(p[2]), r3 = _mm512_loadu_pd(p[3]);
    __m512d r4 = _mm512_loadu_pd(p[4]), r5 = _mm512_loadu_pd(p[5]), r6 = _mm512_loadu_pd(p[6]), r7 = _mm512_loadu_pd(p[7]);
    __m512d t0 = _mm512_unpacklo_pd(r0, r1), t1 = _mm512_unpackhi_pd(r0, r1);
    __m512d t2 = _mm512_unpacklo_pd(r2, r3), t3 = _mm512_unpackhi_pd(r2, r3);
    __m512d t4 = _mm512_unpacklo_pd(r4, r5), t5 = _mm512_unpackhi_pd(r4, r5);
    __m512d t6 = _mm512_unpacklo_pd(r6, r7), t7 = _mm512_unpackhi_pd(r6, r7);
    __m512d u0 = _mm512_shuffle_f64x2(t0, t2, 0x88), u1 = _mm512_shuffle_f64x2(t1, t3, 0x88);
    __m512d u2 = _mm512_shuffle_f64x2(t0, t2, 0xdd), u3 = _mm512_shuffle_f64x2(t1, t3, 0xdd);
    __m512d u4 = _mm512_shuffle_f64x2(t4, t6, 0x88), u5 = _mm512_shuffle_f64x2(t5, t7, 0x88);
    __m512d u6 = _mm512_shuffle_f64x2(t4, t6, 0xdd), u7 = _mm512_shuffle_f64x2(t5, t7, 0xdd);
    o[0] = _mm512_shuffle_f64x2(u0, u4, 0x88), o[1] = _mm512_shuffle_f64x2(u1, u5, 0x88);
    o[2] = _mm512_shuffle_f64x2(u2, u6, 0x88), o[3] = _mm512_shuffle_f64x2(u3, u7, 0x88);
    o[4] = _mm512_shuffle_f64x2(u0, u4, 0xdd), o[5] = _mm512_shuffle_f64x2(u1, u5, 0xdd);
    o[6] = _mm512_shuffle_f64x2(u2, u6, 0xdd), o[7] = _mm512_shuffle_f64x2(u3, u7, 0xdd);
}

/* Records p[0 .. 7] (4 doubles each) transposed: o[q] holds field q of the 8 records. */
static inline void dem_transpose4(const double *const p[8], __m512d o[4])
{
    __m512d a0 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_loadu_pd(p[0])), _mm256_loadu_pd(p[4]), 1);
    __m512d a1 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_loadu_pd(p[1])), _mm256_loadu_pd(p[5]), 1);
    __m512d a2 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_loadu_pd(p[2])), _mm256_loadu_pd(p[6]), 1);
    __m512d a3 = _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_loadu_pd(p[3])), _mm256_loadu_pd(p[7]), 1);
    __m512d t0 = _mm512_unpacklo_pd(a0, a1), t1 = _mm512_unpackhi_pd(a0, a1);
    __m512d t2 = _mm512_unpacklo_pd(a2, a3), t3 = _mm512_unpackhi_pd(a2, a3);
    const __m512i lo = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13), hi = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
    o[0] = _mm512_permutex2var_pd(t0, lo, t2), o[1] = _mm512_permutex2var_pd(t1, lo, t3);
    o[2] = _mm512_permutex2var_pd(t0, hi, t2), o[3] = _mm512_permutex2var_pd(t1, hi, t3);
}

/* The ring records of partners j[0 .. 7] (lanes past live take j[0]), or false when one of them
   has none (no ring, or j >= ring_hi): then the caller gathers. */
static inline bool dem_ring_rows(const td_dem_pair_arrays *a, const double *ring, int width, const int32_t *j,
                                 __mmask8 live, __m256i vj, const double *p[8])
{
    if (!ring || (_mm256_mask_cmplt_epi32_mask(live, vj, _mm256_set1_epi32(a->ring_hi)) != live)) return false;
    for (int l = 0; l < 8; ++l) p[l] = ring + (size_t)width * (size_t)(((live >> l) & 1u ? j[l] : j[0]) & a->ring_mask);
    return true;
}

void dem_pair_mirror(const td_dem_pair_arrays *a, double *ring4, double *ring8, int ring_mask, int j0, int j1,
                     const int32_t *first, int limit)
{
    int j = j0;
    for (; j < j1 && (j & 7); ++j)  /* to a multiple of 8: then 8 particles are 8 consecutive entries */
        dem_mirror_one(a, ring4, ring8, ring_mask, j, first, limit);
    const __m512i lo = _mm512_setr_epi64(0, 1, 8, 9, 2, 3, 10, 11), hi = _mm512_setr_epi64(4, 5, 12, 13, 6, 7, 14, 15);
    for (; j + 8 <= j1; j += 8) {
        /* lanes from limit on only for particles that wait for the caller's rows (masked loads do not
           touch the others, which another thread may be moving) */
        __mmask8 m = j + 8 <= limit ? (__mmask8)0xff
                                    : (__mmask8)(_mm256_cmplt_epi32_mask(_mm256_add_epi32(_mm256_set1_epi32(j), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)),
                                                                         _mm256_set1_epi32(limit)) |
                                                 _mm256_cmplt_epi32_mask(_mm256_loadu_si256((const __m256i *)(first + j)),
                                                                         _mm256_set1_epi32(limit)));
        double *r4 = ring4 + 4 * (size_t)(j & ring_mask), *r8 = ring8 + 8 * (size_t)(j & ring_mask);
        const double *f[8] = {a->vx + j, a->vy + j, a->vz + j, a->wx + j, a->wy + j, a->wz + j, a->inv_mass + j, a->radius + j};
        double tile[64];
        if (m != 0xff)  /* through a tile: only the lanes of m are read */
            for (int q = 0; q < 8; ++q) _mm512_storeu_pd(tile + 8 * q, _mm512_maskz_loadu_pd(m, f[q])), f[q] = tile + 8 * q;
        __m512d o[8];
        dem_transpose8(f, o);  /* the transpose of 8 x 8 is its own inverse */
        for (int l = 0; l < 8; ++l) _mm512_storeu_pd(r8 + 8 * l, o[l]);
        __m512d X = _mm512_maskz_loadu_pd(m, a->x + j), Y = _mm512_maskz_loadu_pd(m, a->y + j);
        __m512d Z = _mm512_maskz_loadu_pd(m, a->z + j), R = _mm512_maskz_loadu_pd(m, a->radius + j);
        __m512d t0 = _mm512_unpacklo_pd(X, Y), t1 = _mm512_unpackhi_pd(X, Y);  /* x0 y0 x2 y2 .. | x1 y1 x3 y3 .. */
        __m512d t2 = _mm512_unpacklo_pd(Z, R), t3 = _mm512_unpackhi_pd(Z, R);
        __m512d A = _mm512_permutex2var_pd(t0, lo, t2), B = _mm512_permutex2var_pd(t1, lo, t3);  /* records 0 2 | 1 3 */
        __m512d C = _mm512_permutex2var_pd(t0, hi, t2), D = _mm512_permutex2var_pd(t1, hi, t3);  /* records 4 6 | 5 7 */
        _mm512_storeu_pd(r4, _mm512_shuffle_f64x2(A, B, 0x44)), _mm512_storeu_pd(r4 + 8, _mm512_shuffle_f64x2(A, B, 0xee));
        _mm512_storeu_pd(r4 + 16, _mm512_shuffle_f64x2(C, D, 0x44)), _mm512_storeu_pd(r4 + 24, _mm512_shuffle_f64x2(C, D, 0xee));
    }
    for (; j < j1; ++j) dem_mirror_one(a, ring4, ring8, ring_mask, j, first, limit);
}

/* The j sides of contacts 0 .. n-1 into the batch: ring records, gathers if need be. */
static void dem_batch_jside(const td_dem_pair_arrays *a, td_dem_batch *restrict b, int n)
{
    const double *src[7] = {a->vx, a->vy, a->vz, a->wx, a->wy, a->wz, a->inv_mass};
    double *dst[7] = {b->jvx, b->jvy, b->jvz, b->jwx, b->jwy, b->jwz, b->jim};
    const __m512d zero = _mm512_setzero_pd();
    for (int t = 0; t < n; t += 8) {
        __mmask8 live = n - t >= 8 ? (__mmask8)0xff : (__mmask8)((1u << (n - t)) - 1u);
        __m256i vj = _mm256_maskz_loadu_epi32(live, b->cj + t);
        const double *p[8];
        if (dem_ring_rows(a, a->ring8, 8, b->cj + t, live, vj, p)) {
            __m512d o[8];
            dem_transpose8(p, o);
            for (int q = 0; q < 7; ++q) _mm512_storeu_pd(dst[q] + t, o[q]);
        } else {
            for (int q = 0; q < 7; ++q) _mm512_storeu_pd(dst[q] + t, _mm512_mask_i32gather_pd(zero, live, vj, src[q], 8));
        }
    }
}

/* The i sides of contacts 0 .. n-1 (rows ascending) into the batch: windows, gathers if need be. */
static void dem_batch_iside(const td_dem_pair_arrays *a, td_dem_batch *restrict b, int n)
{
    const double *src[8] = {a->radius, a->inv_mass, a->vx, a->vy, a->vz, a->wx, a->wy, a->wz};
    double *dst[8] = {b->ir, b->iim, b->ivx, b->ivy, b->ivz, b->iwx, b->iwy, b->iwz};
    const __m512d zero = _mm512_setzero_pd();
    for (int t = 0; t < n; t += 8) {
        __mmask8 live = n - t >= 8 ? (__mmask8)0xff : (__mmask8)((1u << (n - t)) - 1u);
        __m256i vi = _mm256_maskz_loadu_epi32(live, b->ci + t);
        __m512i rel;
        if (dem_window_rel(b->ci + t, live, vi, &rel)) {
            for (int q = 0; q < 8; ++q) _mm512_storeu_pd(dst[q] + t, dem_window16(src[q], b->ci[t], a->count, rel));
        } else {
            for (int q = 0; q < 8; ++q) _mm512_storeu_pd(dst[q] + t, _mm512_mask_i32gather_pd(zero, live, vi, src[q], 8));
        }
    }
}

/* Pass A over the m pairs q0 .. q0+m-1 of the batch: returns the contacts. */
static int dem_batch_overlap(const td_dem_pair_arrays *a, td_dem_batch *restrict b, int64_t q0, int m)
{
    const double px = a->period_x, py = a->period_y;
    const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    const __m512d zero = _mm512_setzero_pd();
    const char *ahead = (const char *)(a->history + 3 * (q0 + TD_DEM_PREFETCH));
    const char *hend = (const char *)(a->history + 3 * (int64_t)a->pair_start[a->count]);
    int n = 0;
    for (int k = 0; k < m; k += 8) {
        dem_prefetch_springs(ahead + 24 * k, hend);
        __mmask8 live = m - k >= 8 ? (__mmask8)0xff : (__mmask8)((1u << (m - k)) - 1u);
        __m256i vi = _mm256_maskz_loadu_epi32(live, b->i + k);
        __m256i vj = _mm256_maskz_loadu_epi32(live, a->pair_j + q0 + k);
        __m512d xi, yi, zi, ri;
        __m512i rel;
        if (dem_window_rel(b->i + k, live, vi, &rel)) {
            int base = b->i[k];
            xi = dem_window16(a->x, base, a->count, rel), yi = dem_window16(a->y, base, a->count, rel);
            zi = dem_window16(a->z, base, a->count, rel), ri = dem_window16(a->radius, base, a->count, rel);
        } else {
            xi = _mm512_mask_i32gather_pd(zero, live, vi, a->x, 8), yi = _mm512_mask_i32gather_pd(zero, live, vi, a->y, 8);
            zi = _mm512_mask_i32gather_pd(zero, live, vi, a->z, 8), ri = _mm512_mask_i32gather_pd(zero, live, vi, a->radius, 8);
        }
        __m512d jr[4];
        const double *p[8];
        if (dem_ring_rows(a, a->ring4, 4, a->pair_j + q0 + k, live, vj, p)) {
            dem_transpose4(p, jr);
        } else {
            jr[0] = _mm512_mask_i32gather_pd(zero, live, vj, a->x, 8), jr[1] = _mm512_mask_i32gather_pd(zero, live, vj, a->y, 8);
            jr[2] = _mm512_mask_i32gather_pd(zero, live, vj, a->z, 8), jr[3] = _mm512_mask_i32gather_pd(zero, live, vj, a->radius, 8);
        }
        __m512d dx = _mm512_sub_pd(jr[0], xi), dy = _mm512_sub_pd(jr[1], yi), dz = _mm512_sub_pd(jr[2], zi);
        if (px > 0.0) dx = dem_min_image8(dx, px);
        if (py > 0.0) dy = dem_min_image8(dy, py);
        __m512d rj = jr[3], rsum = _mm512_add_pd(ri, rj);
        __m512d d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)), _mm512_mul_pd(dz, dz));
        __mmask8 hit = _mm512_mask_cmp_pd_mask(live, d2, _mm512_mul_pd(rsum, rsum), _CMP_LT_OQ) &
                       _mm512_cmp_pd_mask(d2, zero, _CMP_NEQ_UQ);
        /* compressed in registers and stored whole (the arrays have a vector of slack): a
           compress straight to memory costs about twice as much here */
        _mm256_storeu_si256((__m256i *)(b->ck + n), _mm256_maskz_compress_epi32(hit, _mm256_add_epi32(lane, _mm256_set1_epi32(k))));
        _mm256_storeu_si256((__m256i *)(b->ci + n), _mm256_maskz_compress_epi32(hit, vi));
        _mm256_storeu_si256((__m256i *)(b->cj + n), _mm256_maskz_compress_epi32(hit, vj));
        _mm512_storeu_pd(b->cdx + n, _mm512_maskz_compress_pd(hit, dx));
        _mm512_storeu_pd(b->cdy + n, _mm512_maskz_compress_pd(hit, dy));
        _mm512_storeu_pd(b->cdz + n, _mm512_maskz_compress_pd(hit, dz));
        _mm512_storeu_pd(b->cd2 + n, _mm512_maskz_compress_pd(hit, d2));
        _mm512_storeu_pd(b->crj + n, _mm512_maskz_compress_pd(hit, rj));  /* the law needs it again */
        n += __builtin_popcount(hit);
        __mmask8 was = _mm_test_epi8_mask(_mm_maskz_loadu_epi8(live, a->touch + q0 + k), _mm_set1_epi8(-1));
        for (unsigned ended = was & (__mmask8)~hit; ended; ended &= ended - 1u)
            dem_batch_forget(a, q0 + k + __builtin_ctz(ended));
    }
    return n;
}
#else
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
    for (int k = 0; k < m; k += 8) dem_prefetch_springs(ahead + 24 * k, hend);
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
    }
    return n;
}
#endif

#if !(defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512BW__))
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

/* Pass B over contacts 0 .. n-1 of the batch whose first pair is q0; one: a single material pair
   (coef[0], a loop constant). Always inlined with a constant one, so each loop is specialised. */
static inline __attribute__((always_inline)) void dem_batch_law_body(const td_dem_pair_arrays *a,
                                                                     td_dem_batch *restrict b, int64_t q0, int n,
                                                                     bool one)
{
    const double *restrict vxa = b->jvx, *restrict vya = b->jvy, *restrict vza = b->jvz;
    const double *restrict wxa = b->jwx, *restrict wya = b->jwy, *restrict wza = b->jwz;
    const double *restrict im = b->jim;
    const double *restrict hist = a->history + 3 * q0;
    const int32_t *restrict mat = a->material;
    const td_dem_pair_coef *restrict coef = a->coef;
    const int stride = a->law_stride;
    const double dt = a->dt;
    const int32_t *restrict bk = b->ck, *restrict bi = b->ci, *restrict bj = b->cj;
    const double *restrict iri = b->ir, *restrict iimi = b->iim;
    const double *restrict ivx = b->ivx, *restrict ivy = b->ivy, *restrict ivz = b->ivz;
    const double *restrict iwx = b->iwx, *restrict iwy = b->iwy, *restrict iwz = b->iwz;
    const double *restrict bdx = b->cdx, *restrict bdy = b->cdy, *restrict bdz = b->cdz, *restrict bd2 = b->cd2;
    const double *restrict crj = b->crj;
    double *restrict osx = b->sx, *restrict osy = b->sy, *restrict osz = b->sz;
    double *restrict of0 = b->f[0], *restrict of1 = b->f[1], *restrict of2 = b->f[2];
    double *restrict of3 = b->f[3], *restrict of4 = b->f[4], *restrict of5 = b->f[5];
    const double k43y0 = coef[0].k43y, c_n0 = coef[0].c_n, t_ratio0 = coef[0].t_ratio, g80 = coef[0].g8;
    const double mu0 = coef[0].mu;
    const bool lammps0 = coef[0].cap == TD_TANGENTIAL_CAP_LAMMPS;
#pragma omp simd
    for (int t = 0; t < n; ++t) {
        int k = bk[t];
        int i = bi[t], j = bj[t];
        double dx = bdx[t], dy = bdy[t], dz = bdz[t], d2 = bd2[t];
        double ri = iri[t], rj = crj[t];
        double rsum = ri + rj;
        const td_dem_pair_coef *c = one ? coef : &coef[mat[i] * stride + mat[j]];
        double k43y = one ? k43y0 : c->k43y, c_n = one ? c_n0 : c->c_n, t_ratio = one ? t_ratio0 : c->t_ratio;
        double g8 = one ? g80 : c->g8, mu = one ? mu0 : c->mu;
        bool lammps = one ? lammps0 : c->cap == TD_TANGENTIAL_CAP_LAMMPS;
        double dist = sqrt(d2);
        double inv = 1.0 / dist;
        double nx = dx * inv, ny = dy * inv, nz = dz * inv;
        double depth = rsum - dist;
        double m_eff = 1.0 / (iimi[t] + im[t]);
        double r_eff = ri * rj / rsum;
        double ox = ri * iwx[t] + rj * wxa[t], oy = ri * iwy[t] + rj * wya[t], oz = ri * iwz[t] + rj * wza[t];
        double vx = vxa[t] - ivx[t] - (oy * nz - oz * ny);
        double vy = vya[t] - ivy[t] - (oz * nx - ox * nz);
        double vz = vza[t] - ivz[t] - (ox * ny - oy * nx);
        double sx = hist[3 * k], sy = hist[3 * k + 1], sz = hist[3 * k + 2], Fx, Fy, Fz;
        dem_hertz_lane(k43y, c_n, t_ratio, g8, mu, lammps, depth, r_eff, m_eff, nx, ny, nz, vx, vy, vz, dt, &sx, &sy,
                       &sz, &Fx, &Fy, &Fz);
        osx[t] = sx, osy[t] = sy, osz[t] = sz;
        of0[t] = Fx, of1[t] = Fy, of2[t] = Fz;
        of3[t] = ny * Fz - nz * Fy;
        of4[t] = nz * Fx - nx * Fz;
        of5[t] = nx * Fy - ny * Fx;
    }
}

static void dem_batch_law(const td_dem_pair_arrays *a, td_dem_batch *b, int64_t q0, int n)
{
    if (a->one_material) dem_batch_law_body(a, b, q0, n, true);
    else dem_batch_law_body(a, b, q0, n, false);
}

/* Rows r0 .. r1-1, whose pairs q0 .. q0+m-1 (m <= TD_DEM_BATCH) form one batch; returns the
   contacts. */
static int dem_batch_rows(const td_dem_pair_arrays *a, td_dem_batch *b, int r0, int r1, int64_t q0, int m)
{
    dem_batch_fill(a, b, r0, r1, q0);
    int n = dem_batch_overlap(a, b, q0, m);
    dem_batch_iside(a, b, n);
    dem_batch_jside(a, b, n);
    dem_batch_law(a, b, q0, n);
    /* C: write-back, contact by contact in pair order. Locals, because a store through a
       double pointer may alias the double fields of *a and the compiler would reload them all */
    double *restrict hist = a->history + 3 * q0, *restrict slots = a->force;
    double *restrict fxa = a->fx, *restrict fya = a->fy, *restrict fza = a->fz;
    double *restrict txa = a->tx, *restrict tya = a->ty, *restrict tza = a->tz;
    const int32_t *restrict slot = a->slot;
    uint8_t *restrict touch = a->touch + q0;
    const int32_t cross_from = dem_pair_cross_from(a, r0);  /* the batch lies in one chunk */
    const int fb = a->fbase;
    const double *restrict iri = b->ir, *restrict crj = b->crj;
    for (int t = 0; t < n; ++t) {
        int k = b->ck[t];
        double *h = hist + 3 * k;
        double f0 = b->f[0][t], f1 = b->f[1][t], f2 = b->f[2][t], f3 = b->f[3][t], f4 = b->f[4][t], f5 = b->f[5][t];
        h[0] = b->sx[t], h[1] = b->sy[t], h[2] = b->sz[t];
        touch[k] = 1;
        int j = b->cj[t];
        if (j >= cross_from) {  /* as dem_pair_deliver */
            double *f = slots + 6 * (int64_t)slot[q0 + k];
            f[0] = f0, f[1] = f1, f[2] = f2, f[3] = f3, f[4] = f4, f[5] = f5;
        } else {
            double rj = crj[t];
            int q = j - fb;
            fxa[q] += f0, fya[q] += f1, fza[q] += f2;
            txa[q] -= rj * f3, tya[q] -= rj * f4, tza[q] -= rj * f5;
        }
        double ri = iri[t];
        int q = b->ci[t] - fb;
        fxa[q] -= f0, fya[q] -= f1, fza[q] -= f2;
        txa[q] -= ri * f3, tya[q] -= ri * f4, tza[q] -= ri * f5;
    }
    return n;
}

const char *dem_pair_isa(void)
{
#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512BW__)
    return "avx512";
#elif defined(__AVX2__)
    return "avx2";
#else
    return "portable";
#endif
}

/* Rows i0 .. i1-1 of one chunk by batches. */
static int dem_pair_forces_batched(const td_dem_pair_arrays *a, int i0, int i1)
{
    int touching = 0;
    td_dem_batch b;
    int r0 = i0;
    for (int i = i0; i <= i1; ++i) {
        /* rows r0 .. i-1 make a batch when row i would overflow it (or at the end) */
        int64_t q0 = a->pair_start[r0], q = a->pair_start[i];
        bool last = i == i1;
        if (!last && a->pair_start[i + 1] - q0 <= TD_DEM_BATCH) continue;
        if (i > r0) touching += dem_batch_rows(a, &b, r0, i, q0, (int)(q - q0));
        r0 = i;
        if (!last && a->pair_start[i + 1] - q > TD_DEM_BATCH) {  /* a row longer than a batch */
            touching += dem_pair_forces_row(a, i);
            r0 = i + 1;
        }
    }
    return touching;
}

int dem_pair_forces_rows(const td_dem_pair_arrays *a, int i0, int i1)
{
    int touching = 0;
    if (!a->hertz_only) {
        for (int i = i0; i < i1; ++i) touching += dem_pair_forces_row(a, i);
        return touching;
    }
    /* a batch's write-back takes one chunk's cross_from: cut the range at chunk ends */
    for (int c0 = i0; c0 < i1;) {
        int c1 = dem_pair_cross_from(a, c0);
        c1 = c1 < i1 ? c1 : i1;
        touching += dem_pair_forces_batched(a, c0, c1);
        c0 = c1;
    }
    return touching;
}

/* kernels/dem_pair_avx512.h: pass A (overlap test and compaction by compress stores), the partner
 * records (dem_pair_mirror) and the i and j side loads of the batched pair kernel, for AVX-512
 * (F, VL, BW). The portable twin is dem_pair_portable.h; dem_pair.c includes the one the build's
 * ISA selects. The same bits as the portable passes (see dem_pair_batch.h).
 */
#ifndef TD_DEM_PAIR_AVX512_H
#define TD_DEM_PAIR_AVX512_H

#include "dem_pair_batch.h"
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
    const size_t mask = (size_t)a->ring_mask;
    if (live == 0xff) {  /* a full vector, the usual case: no lane test (overlap test ~1.5 ticks cheaper) */
        for (int l = 0; l < 8; ++l) p[l] = ring + (size_t)width * ((size_t)(uint32_t)j[l] & mask);
        return true;
    }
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
        dem_prefetch_pairs(a, q0 + TD_DEM_PREFETCH + k, a->pair_start[a->count]);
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
        _mm_mask_storeu_epi8(a->touch + q0 + k, live, _mm_maskz_mov_epi8(hit, _mm_set1_epi8(1)));  /* the new flags */
        for (unsigned ended = was & (__mmask8)~hit; ended; ended &= ended - 1u)
            dem_batch_forget(a, q0 + k + __builtin_ctz(ended));
    }
    return n;
}

#endif

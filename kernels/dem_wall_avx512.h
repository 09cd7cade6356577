/* kernels/dem_wall_avx512.h: the plane-wall gap scan for AVX-512 (F, VL) with BMI2: 8 particles per
 * vector, the touching ones compressed into the hit list. The portable twin is dem_wall_portable.h;
 * kernels/dem_wall.c includes the one the build's ISA selects. The same bits either way.
 */
#ifndef TD_DEM_WALL_AVX512_H
#define TD_DEM_WALL_AVX512_H

#include "dem_wall_scan.h"
#include <immintrin.h>

/* Particles k .. k+7 whose springs (3 doubles each, from h + 3k) are not all zero (!= as in C:
   NaN counts as set). */
static inline unsigned dem_wall_set8(const double *h, __mmask8 live)
{
    const __m512d zero = _mm512_setzero_pd();
    __mmask32 m3 = live == 0xff ? 0xffffffu : (1u << (3 * __builtin_popcount(live))) - 1u;  /* live is a prefix */
    __m512d h0 = _mm512_maskz_loadu_pd((__mmask8)m3, h), h1 = _mm512_maskz_loadu_pd((__mmask8)(m3 >> 8), h + 8);
    __m512d h2 = _mm512_maskz_loadu_pd((__mmask8)(m3 >> 16), h + 16);
    uint32_t m = (uint32_t)_mm512_cmp_pd_mask(h0, zero, _CMP_NEQ_UQ) |
                 (uint32_t)_mm512_cmp_pd_mask(h1, zero, _CMP_NEQ_UQ) << 8 |
                 (uint32_t)_mm512_cmp_pd_mask(h2, zero, _CMP_NEQ_UQ) << 16;
    return (unsigned)_pext_u32(m | m >> 1 | m >> 2, 0x249249u);  /* bit 3q of any of 3q .. 3q+2 */
}

/* The gap scan of a plane over particles i0 .. i1-1 (at most TD_DEM_WALL_BLOCK_MAX): the particles
   that touch go into hit[] (ascending), their velocity lines prefetched (a wall contact is the
   first touch of a particle's velocities in the step: without it, its loads waited on memory); the
   springs of those apart are forgotten (tested before the store: a store to every particle would
   stream the whole history array through the cache), and with first their f and t zeroed. */
static int dem_wall_plane_scan(const td_dem_wall_arrays *a, const td_dem_wall_geom *pl, double *hist, double *roll,
                               int i0, int i1, bool first, int32_t *hit)
{
    const __m512d nx = _mm512_set1_pd(pl->normal.x), ny = _mm512_set1_pd(pl->normal.y);
    const __m512d nz = _mm512_set1_pd(pl->normal.z), off = _mm512_set1_pd(pl->offset), zero = _mm512_setzero_pd();
    const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    int nh = 0;
    for (int k = i0; k < i1; k += 8) {
        __mmask8 live = i1 - k >= 8 ? (__mmask8)0xff : (__mmask8)((1u << (i1 - k)) - 1u);
        __m512d g = _mm512_add_pd(_mm512_mul_pd(nx, _mm512_maskz_loadu_pd(live, a->x + k)),
                                  _mm512_mul_pd(ny, _mm512_maskz_loadu_pd(live, a->y + k)));
        g = _mm512_sub_pd(_mm512_add_pd(g, _mm512_mul_pd(nz, _mm512_maskz_loadu_pd(live, a->z + k))), off);
        __mmask8 apart = _mm512_mask_cmp_pd_mask(live, g, _mm512_maskz_loadu_pd(live, a->radius + k), _CMP_GE_OQ);
        __mmask8 touch = live & (__mmask8)~apart;
        _mm256_mask_compressstoreu_epi32(hit + nh, touch, _mm256_add_epi32(lane, _mm256_set1_epi32(k)));
        for (unsigned m = touch; m; m &= m - 1u) dem_wall_prefetch(a, k + __builtin_ctz(m));
        nh += __builtin_popcount(touch);
        if (first) {
            int64_t q = k - a->fbase;
            _mm512_mask_storeu_pd(a->fx + q, live, zero), _mm512_mask_storeu_pd(a->fy + q, live, zero);
            _mm512_mask_storeu_pd(a->fz + q, live, zero), _mm512_mask_storeu_pd(a->tx + q, live, zero);
            _mm512_mask_storeu_pd(a->ty + q, live, zero), _mm512_mask_storeu_pd(a->tz + q, live, zero);
        }
        for (unsigned m = apart & dem_wall_set8(hist + 3 * (int64_t)k, live); m; m &= m - 1u)
            dem_wall_forget(hist + 3 * (int64_t)(k + __builtin_ctz(m)));
        if (roll)
            for (unsigned m = apart & dem_wall_set8(roll + 3 * (int64_t)k, live); m; m &= m - 1u)
                dem_wall_forget(roll + 3 * (int64_t)(k + __builtin_ctz(m)));
    }
    return nh;
}

#endif

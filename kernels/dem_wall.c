/* kernels/dem_wall.c: the particle-wall loop (see dem_wall.h). */
#include "dem_wall.h"

#include <stdbool.h>

enum { TD_DEM_WALL_BLOCK_MAX = 256 };  /* particles per gap scan (a block is cut into such runs) */

/* The velocity lines of a particle that touches a wall: its contact is the first touch of them in
   the step. */
static inline void dem_wall_prefetch(const td_dem_wall_arrays *a, int i)
{
    __builtin_prefetch(a->vx + i), __builtin_prefetch(a->vy + i), __builtin_prefetch(a->vz + i);
    __builtin_prefetch(a->wx + i), __builtin_prefetch(a->wy + i), __builtin_prefetch(a->wz + i);
    __builtin_prefetch(a->inv_mass + i), __builtin_prefetch(a->material + i);
}

static inline void dem_wall_forget(double *h)
{
    if (h && (h[0] != 0.0 || h[1] != 0.0 || h[2] != 0.0)) h[0] = h[1] = h[2] = 0.0;
}

#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__BMI2__)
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
#else
static int dem_wall_plane_scan(const td_dem_wall_arrays *a, const td_dem_wall_geom *pl, double *hist, double *roll,
                               int i0, int i1, bool first, int32_t *hit)
{
    const double nx = pl->normal.x, ny = pl->normal.y, nz = pl->normal.z, off = pl->offset;
    int nh = 0;
    for (int i = i0; i < i1; ++i) {
        double gap = (nx * a->x[i] + ny * a->y[i] + nz * a->z[i]) - off;
        int64_t q = i - a->fbase;
        if (first) a->fx[q] = a->fy[q] = a->fz[q] = a->tx[q] = a->ty[q] = a->tz[q] = 0.0;
        if (!(gap >= a->radius[i])) {
            hit[nh++] = i;
            dem_wall_prefetch(a, i);
            continue;
        }
        dem_wall_forget(hist + 3 * (int64_t)i);
        if (roll) dem_wall_forget(roll + 3 * (int64_t)i);
    }
    return nh;
}
#endif

/* Particles i0 .. i1-1 (one block) against plane w: the gap scan, then the law on the contacts in
   particle order. The same operations as dem_wall_force_one. */
static int dem_wall_plane_block(const td_dem_wall_arrays *a, int w, int i0, int i1, double *s, bool first)
{
    const td_dem_wall_geom *pl = &a->walls[w];
    int32_t hit[TD_DEM_WALL_BLOCK_MAX];
    int touching = 0;
    for (int c0 = i0; c0 < i1; c0 += TD_DEM_WALL_BLOCK_MAX) {
        int c1 = c0 + TD_DEM_WALL_BLOCK_MAX < i1 ? c0 + TD_DEM_WALL_BLOCK_MAX : i1;
        int nh = dem_wall_plane_scan(a, pl, a->history[w], a->roll ? a->roll[w] : NULL, c0, c1, first, hit);
        for (int q = 0; q < nh; ++q) {
            int i = hit[q];
            double gap = (pl->normal.x * a->x[i] + pl->normal.y * a->y[i] + pl->normal.z * a->z[i]) - pl->offset;
            double *h = a->history[w] + 3 * (int64_t)i;
            double *hr = a->roll ? a->roll[w] + 3 * (int64_t)i : NULL;
            td_vec3 f = v3_zero(), t = v3_zero();
            int64_t fq = i - a->fbase;
            if (!first) f = v3(a->fx[fq], a->fy[fq], a->fz[fq]), t = v3(a->tx[fq], a->ty[fq], a->tz[fq]);
            td_vec3 rf = v3_zero(), rt = v3_zero();
            dem_wall_contact(a, i, pl, pl->normal, a->radius[i] - gap, h, hr, &f, &t, &rf, &rt);
            a->fx[fq] = f.x, a->fy[fq] = f.y, a->fz[fq] = f.z;
            a->tx[fq] = t.x, a->ty[fq] = t.y, a->tz[fq] = t.z;
            s[0] += rf.x, s[1] += rf.y, s[2] += rf.z;
            s[3] += rt.x, s[4] += rt.y, s[5] += rt.z;
        }
        touching += nh;
    }
    return touching;
}

int dem_wall_forces_block(const td_dem_wall_arrays *a, int b)
{
    int i0 = b * a->block, i1 = i0 + a->block < a->count ? i0 + a->block : a->count;
    double *bs = a->block_sum + (int64_t)b * a->wall_count * 6;
    int touching = 0;
    for (int k = 0; k < a->wall_count * 6; ++k) bs[k] = 0.0;
    /* wall by wall: each particle's force is 0 + wall 0 + wall 1 + ..., each wall's block sum runs
       in particle order; a plane first writes the zeros itself */
    bool zeroed = a->wall_count > 0 && a->walls[0].kind == TD_DEM_WALL_PLANE;
    if (!zeroed)
        for (int i = i0; i < i1; ++i) {
            int64_t q = i - a->fbase;
            a->fx[q] = a->fy[q] = a->fz[q] = 0.0;
            a->tx[q] = a->ty[q] = a->tz[q] = 0.0;
        }
    for (int w = 0; w < a->wall_count; ++w) {
        if (a->walls[w].kind == TD_DEM_WALL_PLANE) {
            touching += dem_wall_plane_block(a, w, i0, i1, bs + 6 * w, w == 0);
            continue;
        }
        for (int i = i0; i < i1; ++i) {
            int64_t q = i - a->fbase;
            td_vec3 f = v3(a->fx[q], a->fy[q], a->fz[q]), t = v3(a->tx[q], a->ty[q], a->tz[q]);
            td_vec3 rf = v3_zero(), rt = v3_zero();
            int c = dem_wall_force_one(a, i, w, &f, &t, &rf, &rt);  /* a mesh may give several */
            if (!c) continue;
            a->fx[q] = f.x, a->fy[q] = f.y, a->fz[q] = f.z;
            a->tx[q] = t.x, a->ty[q] = t.y, a->tz[q] = t.z;
            double *s = bs + 6 * w;
            s[0] += rf.x, s[1] += rf.y, s[2] += rf.z;
            s[3] += rt.x, s[4] += rt.y, s[5] += rt.z;
            touching += c;
        }
    }
    return touching;
}

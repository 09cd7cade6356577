/* kernels/dem_pair.c: the pair rows, the gather, and the batched kernel (see dem_pair.h and, for the
 * batch, dem_pair_batch.h). The batch's instruction-set passes come from dem_pair_avx512.h or
 * dem_pair_portable.h, chosen by the build's ISA; the threads that run the rows are src/'s
 * (src/dem/dem_parallel.c).
 */
#include "dem_pair.h"

#include <stdbool.h>

#include "dem_pair_batch.h"
#if defined(__AVX512F__) && defined(__AVX512VL__) && defined(__AVX512BW__)
#include "dem_pair_avx512.h"
#else
#include "dem_pair_portable.h"
#endif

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
    const double k43y0 = coef[0].hertz.k43y, c_n0 = coef[0].hertz.c_n, t_ratio0 = coef[0].hertz.t_ratio;
    const double g80 = coef[0].hertz.g8;
    const double mu0 = coef[0].hertz.mu;
    const int cap0 = (int)coef[0].hertz.cap;
#pragma omp simd
    for (int t = 0; t < n; ++t) {
        int k = bk[t];
        int i = bi[t], j = bj[t];
        double dx = bdx[t], dy = bdy[t], dz = bdz[t], d2 = bd2[t];
        double ri = iri[t], rj = crj[t];
        double rsum = ri + rj;
        const td_dem_pair_coef *c = one ? coef : &coef[mat[i] * stride + mat[j]];
        double k43y = one ? k43y0 : c->hertz.k43y, c_n = one ? c_n0 : c->hertz.c_n;
        double t_ratio = one ? t_ratio0 : c->hertz.t_ratio;
        double g8 = one ? g80 : c->hertz.g8, mu = one ? mu0 : c->hertz.mu;
        int cap = one ? cap0 : (int)c->hertz.cap;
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
        double depth_rate = -(vx * nx + vy * ny + vz * nz);
        hertz_mindlin_lane(k43y, c_n, t_ratio, g8, mu, cap, depth, depth_rate, r_eff, m_eff, nx, ny, nz, vx, vy, vz, dt,
                           &sx, &sy, &sz, &Fx, &Fy, &Fz);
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
    const int32_t cross_from = dem_pair_cross_from(a, r0);  /* the batch lies in one chunk */
    const int fb = a->fbase;
    const double *restrict iri = b->ir, *restrict crj = b->crj;
    for (int t = 0; t < n; ++t) {
        int k = b->ck[t];
        double *h = hist + 3 * k;
        double f0 = b->f[0][t], f1 = b->f[1][t], f2 = b->f[2][t], f3 = b->f[3][t], f4 = b->f[4][t], f5 = b->f[5][t];
        h[0] = b->sx[t], h[1] = b->sy[t], h[2] = b->sz[t];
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

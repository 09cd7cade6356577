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

/* v_rel of contact t of the batch against the unit normal n: v_j - v_i - (r_i w_i + r_j w_j) x n. */
static inline __attribute__((always_inline)) void dem_batch_vrel(const td_dem_batch *restrict b, int t, double nx,
                                                                 double ny, double nz, double *vx, double *vy,
                                                                 double *vz)
{
    double ri = b->ir[t], rj = b->crj[t];
    double ox = ri * b->iwx[t] + rj * b->jwx[t], oy = ri * b->iwy[t] + rj * b->jwy[t], oz = ri * b->iwz[t] + rj * b->jwz[t];
    *vx = b->jvx[t] - b->ivx[t] - (oy * nz - oz * ny);
    *vy = b->jvy[t] - b->ivy[t] - (oz * nx - ox * nz);
    *vz = b->jvz[t] - b->ivz[t] - (ox * ny - oy * nx);
}

/* Contact t's law coefficients: the loop constants h (one material pair) or its pair's row. */
static inline __attribute__((always_inline)) td_hertz_coef dem_batch_coef(const td_dem_pair_arrays *a,
                                                                          const td_dem_batch *restrict b, int t,
                                                                          td_hertz_coef h, bool one)
{
    return one ? h : a->coef[a->material[b->ci[t]] * a->law_stride + a->material[b->cj[t]]].hertz;
}

/* The stick part of the law at contact t of the batch whose first pair is q0 (pass B's vector
   loop): its spring and force into the batch, or, when it slides, what the sliding part needs
   (dem_batch_slide_at: the tested force in sx .. sz, F_n, k_t, c_t in f[0 .. 2], the normal in
   f[3 .. 5]); returns whether it slides. one: a single material pair (coefficients h, loop
   constants); uni: every particle of one radius and one mass (R* and m* are r_eff0, m_eff0, loop
   constants: the same inputs give the same bits). Always inlined with constant flags, so each loop
   is specialised. */
static inline __attribute__((always_inline)) bool dem_batch_stick_at(const td_dem_pair_arrays *a,
                                                                     td_dem_batch *restrict b,
                                                                     const double *restrict hist, int t,
                                                                     td_hertz_coef h, double r_eff0, double m_eff0,
                                                                     bool one, bool uni)
{
    int k = b->ck[t];
    double dx = b->cdx[t], dy = b->cdy[t], dz = b->cdz[t], d2 = b->cd2[t];
    double ri = b->ir[t], rj = b->crj[t];
    double rsum = ri + rj;
    td_hertz_coef c = dem_batch_coef(a, b, t, h, one);
    double dist = sqrt(d2);
    double inv = 1.0 / dist;
    double nx = dx * inv, ny = dy * inv, nz = dz * inv;
    double depth = rsum - dist;
    double m_eff = uni ? m_eff0 : 1.0 / (b->iim[t] + b->jim[t]);
    double r_eff = uni ? r_eff0 : ri * rj / rsum;
    double vx, vy, vz;
    dem_batch_vrel(b, t, nx, ny, nz, &vx, &vy, &vz);
    double sx = hist[3 * k], sy = hist[3 * k + 1], sz = hist[3 * k + 2], Fx, Fy, Fz;
    double depth_rate = -(vx * nx + vy * ny + vz * nz);
    td_hertz_slide l;
    bool slip = hertz_mindlin_lane_stick(c.k43y, c.c_n, c.t_ratio, c.g8, c.mu, (int)c.cap, depth, depth_rate, r_eff,
                                         m_eff, nx, ny, nz, vx, vy, vz, a->dt, &sx, &sy, &sz, &Fx, &Fy, &Fz, &l);
    b->sx[t] = slip ? l.ftx : sx, b->sy[t] = slip ? l.fty : sy, b->sz[t] = slip ? l.ftz : sz;
    b->f[0][t] = slip ? l.fn : Fx, b->f[1][t] = slip ? l.St : Fy, b->f[2][t] = slip ? l.gt : Fz;
    b->f[3][t] = slip ? nx : ny * Fz - nz * Fy;
    b->f[4][t] = slip ? ny : nz * Fx - nx * Fz;
    b->f[5][t] = slip ? nz : nx * Fy - ny * Fx;
    return slip;
}

/* The sliding part at contact t, from what dem_batch_stick_at left: its spring and force. */
static inline __attribute__((always_inline)) void dem_batch_slide_at(const td_dem_pair_arrays *a,
                                                                     td_dem_batch *restrict b, int t,
                                                                     td_hertz_coef h, bool one)
{
    td_hertz_coef c = dem_batch_coef(a, b, t, h, one);
    double nx = b->f[3][t], ny = b->f[4][t], nz = b->f[5][t];
    td_hertz_slide l = {.fn = b->f[0][t], .St = b->f[1][t], .gt = b->f[2][t], .ftx = b->sx[t], .fty = b->sy[t],
                        .ftz = b->sz[t], .tx = 0.0, .ty = 0.0, .tz = 0.0};
    if ((int)c.cap == TD_TANGENTIAL_CAP_LAMMPS) {  /* the damping's velocity again, as the stick part had it */
        double vx, vy, vz;
        dem_batch_vrel(b, t, nx, ny, nz, &vx, &vy, &vz);
        hertz_lane_tangent(nx, ny, nz, vx, vy, vz, &l.tx, &l.ty, &l.tz);
    }
    double Fx, Fy, Fz;
    hertz_mindlin_lane_slide(c.mu, (int)c.cap, nx, ny, nz, &l, &b->sx[t], &b->sy[t], &b->sz[t], &Fx, &Fy, &Fz);
    b->f[0][t] = Fx, b->f[1][t] = Fy, b->f[2][t] = Fz;
    b->f[3][t] = ny * Fz - nz * Fy;
    b->f[4][t] = nz * Fx - nx * Fz;
    b->f[5][t] = nx * Fy - ny * Fx;
}

/* Pass B over contacts 0 .. n-1 of the batch whose first pair is q0: the stick part as one vector
   loop, then the sliding part for the contacts that slide (7 % of them in the settled peer bed).
   The same operations on the same values as hertz_mindlin_lane in every lane, so the same bits. */
static inline __attribute__((always_inline)) void dem_batch_law_body(const td_dem_pair_arrays *a,
                                                                     td_dem_batch *restrict b, int64_t q0, int n,
                                                                     bool one, bool uni)
{
    const double *restrict hist = a->history + 3 * q0;
    const td_hertz_coef h = a->coef[0].hertz;
    const double r0 = a->radius[0], im0 = a->inv_mass[0];
    const double r_eff0 = r0 * r0 / (r0 + r0), m_eff0 = 1.0 / (im0 + im0);
    int32_t *restrict slip = b->slip;
#pragma omp simd
    for (int t = 0; t < n; ++t) slip[t] = dem_batch_stick_at(a, b, hist, t, h, r_eff0, m_eff0, one, uni);
    int m = dem_batch_slips(slip, n);  /* the sliding contacts' list */
    for (int q = 0; q < m; ++q) dem_batch_slide_at(a, b, slip[q], h, one);
}

static void dem_batch_law(const td_dem_pair_arrays *a, td_dem_batch *b, int64_t q0, int n)
{
    if (a->one_material && a->one_size) dem_batch_law_body(a, b, q0, n, true, true);
    else if (a->one_material) dem_batch_law_body(a, b, q0, n, true, false);
    else if (a->one_size) dem_batch_law_body(a, b, q0, n, false, true);
    else dem_batch_law_body(a, b, q0, n, false, false);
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

/* kernels/dem_pair.c: the pair loop and the gather (see dem_pair.h). */
#include "dem_pair.h"

#include <stdbool.h>

int dem_pair_forces_row(const td_dem_pair_arrays *a, int i)
{
    int touching = 0;
    double fx = 0.0, fy = 0.0, fz = 0.0, cx = 0.0, cy = 0.0, cz = 0.0, mx = 0.0, my = 0.0, mz = 0.0;
    for (int64_t p = a->pair_start[i]; p < a->pair_start[i + 1]; ++p) {
        if (!dem_pair_force_one(a, i, a->pair_j[p], p)) continue;
        const double *f = a->force + 6 * p;
        fx -= f[0], fy -= f[1], fz -= f[2];
        cx += f[3], cy += f[4], cz += f[5];
        if (a->roll) mx += a->roll[3 * p], my += a->roll[3 * p + 1], mz += a->roll[3 * p + 2];
        ++touching;
    }
    double r = a->radius[i];
    a->fx[i] += fx, a->fy[i] += fy, a->fz[i] += fz;
    a->tx[i] -= r * cx, a->ty[i] -= r * cy, a->tz[i] -= r * cz;
    if (a->roll) a->tx[i] -= mx, a->ty[i] -= my, a->tz[i] -= mz;  /* i gets the opposite of j's couple */
    return touching;
}

int dem_pair_forces(const td_dem_pair_arrays *a)
{
    int touching = 0;
    /* static schedule over blocks of rows: the half list is cell sorted, so each thread streams
       through a contiguous range of pair slots. The integer count is order-free. */
    enum { ROWS = 256 };
    int nblocks = (a->count + ROWS - 1) / ROWS;
#pragma omp parallel for schedule(static) reduction(+ : touching)
    for (int blk = 0; blk < nblocks; ++blk) {
        int i1 = (blk + 1) * ROWS < a->count ? (blk + 1) * ROWS : a->count;
        touching += dem_pair_forces_rows(a, blk * ROWS, i1);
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
        const double *f = g->force + 6 * (int64_t)g->rev_pair[k];
        fx += f[0], fy += f[1], fz += f[2];
        cx += f[3], cy += f[4], cz += f[5];
        if (g->roll) {
            const double *m = g->roll + 3 * (int64_t)g->rev_pair[k];
            mx += m[0], my += m[1], mz += m[2];
        }
    }
    double r = g->radius[i];
    g->fx[i] += fx, g->fy[i] += fy, g->fz[i] += fz;
    g->tx[i] -= r * cx, g->ty[i] -= r * cy, g->tz[i] -= r * cz;
    if (g->roll) g->tx[i] += mx, g->ty[i] += my, g->tz[i] += mz;
}

/* ---- the batched kernel (hertz_only) --------------------------------------------------------
 *
 * A row has ~4 pairs, ~2 of them touching: too short for 8-wide vectors and full of unpredictable
 * branches. So the rows of a block go through three passes over a batch of TD_DEM_BATCH contacts:
 *   A. per pair, scalar and nearly branch-free: separation, overlap test; a touching pair's
 *      separation, radii and spring are appended to the batch (written always, counted only
 *      when touching), a pair that stopped touching has its slot and spring zeroed;
 *   B. per contact, one straight-line loop with no branch (selects only) that the compiler turns
 *      into vector code: the law of dem_pair_force_one, operation for operation;
 *   C. per row in pair order: the slot and spring written back, the i side summed.
 * IEEE +, -, *, / and sqrt round the same in a vector lane as in a scalar register and the C
 * build contracts no multiply-add (ISO C mode: -ffp-contract=off), so this is the same bits as
 * dem_pair_forces_row (tests/test_dem.c compares them byte for byte), and a batch's cut never
 * depends on the thread count. */
enum { TD_DEM_BATCH = 256 };

typedef struct td_dem_batch {
    int32_t p[TD_DEM_BATCH], i[TD_DEM_BATCH], j[TD_DEM_BATCH];
    double dx[TD_DEM_BATCH], dy[TD_DEM_BATCH], dz[TD_DEM_BATCH], d2[TD_DEM_BATCH];   /* m, m^2 */
    double sx[TD_DEM_BATCH], sy[TD_DEM_BATCH], sz[TD_DEM_BATCH];                     /* m   spring */
    double f[6][TD_DEM_BATCH];                                                       /* N   slot */
} td_dem_batch;

/* Pass B over contacts 0 .. n-1 of the batch. */
static void dem_batch_law(const td_dem_pair_arrays *a, td_dem_batch *b, int n)
{
    const double *restrict vxa = a->vx, *restrict vya = a->vy, *restrict vza = a->vz;
    const double *restrict wxa = a->wx, *restrict wya = a->wy, *restrict wza = a->wz;
    const double *restrict rad = a->radius, *restrict im = a->inv_mass;
    const int32_t *restrict mat = a->material;
    const td_dem_pair_coef *restrict coef = a->coef;
    const int stride = a->law_stride;
    const double dt = a->dt;
#pragma omp simd
    for (int k = 0; k < n; ++k) {
        int i = b->i[k], j = b->j[k];
        double dx = b->dx[k], dy = b->dy[k], dz = b->dz[k], d2 = b->d2[k];
        double ri = rad[i], rj = rad[j];
        double rsum = ri + rj;
        const td_dem_pair_coef *c = &coef[mat[i] * stride + mat[j]];
        double dist = sqrt(d2);
        double inv = 1.0 / dist;
        double nx = dx * inv, ny = dy * inv, nz = dz * inv;
        double depth = rsum - dist;
        double m_eff = 1.0 / (im[i] + im[j]);
        double r_eff = ri * rj / rsum;
        double sRd = sqrt(r_eff * depth);
        double gn = c->c_n * sqrt(sRd * m_eff);
        double gt = c->t_ratio * gn;
        double St = c->g8 * sRd;
        double ox = ri * wxa[i] + rj * wxa[j], oy = ri * wya[i] + rj * wya[j], oz = ri * wza[i] + rj * wza[j];
        double vx = vxa[j] - vxa[i] - (oy * nz - oz * ny);
        double vy = vya[j] - vya[i] - (oz * nx - ox * nz);
        double vz = vza[j] - vza[i] - (ox * ny - oy * nx);
        double vn = vx * nx + vy * ny + vz * nz;
        double fn = c->k43y * sRd * depth - gn * vn;
        fn = fn < 0.0 ? 0.0 : fn;
        double tx = vx - vn * nx, ty = vy - vn * ny, tz = vz - vn * nz;
        /* the spring turned into the tangent plane with its length kept: a zero spring stays
           exactly zero through the projection, and a scale of 1 is exact */
        double sx = b->sx[k], sy = b->sy[k], sz = b->sz[k];
        double s2 = sx * sx + sy * sy + sz * sz;
        double sn = sx * nx + sy * ny + sz * nz;
        double px = sx - sn * nx, py = sy - sn * ny, pz = sz - sn * nz;
        double s2n = px * px + py * py + pz * pz;
        bool turn = s2 > 0.0, keep = turn & (s2n > 0.0);
        double ks_all = sqrt(s2 / (keep ? s2n : 1.0));  /* every lane computes, keep selects */
        double ks = keep ? ks_all : 1.0;
        sx = turn ? px * ks : sx, sy = turn ? py * ks : sy, sz = turn ? pz * ks : sz;
        sx += tx * dt, sy += ty * dt, sz += tz * dt;
        double ftx = -St * sx - gt * tx, fty = -St * sy - gt * ty, ftz = -St * sz - gt * tz;
        double ft2 = ftx * ftx + fty * fty + ftz * ftz, ftmax = c->mu * fn;
        bool slip = ft2 > ftmax * ftmax;
        double kc_all = ftmax / sqrt(slip ? ft2 : 1.0);
        double kc = slip ? kc_all : 1.0;
        ftx *= kc, fty *= kc, ftz *= kc;
        /* sliding: the spring stores exactly the capped force, -k_t s - c_t v_t = F_t */
        bool stiff = St > 0.0;
        double is = -1.0 / (stiff ? St : 1.0);
        double qx = stiff ? (ftx + gt * tx) * is : 0.0, qy = stiff ? (fty + gt * ty) * is : 0.0;
        double qz = stiff ? (ftz + gt * tz) * is : 0.0;
        b->sx[k] = slip ? qx : sx, b->sy[k] = slip ? qy : sy, b->sz[k] = slip ? qz : sz;
        double Fx = ftx + fn * nx, Fy = fty + fn * ny, Fz = ftz + fn * nz;
        b->f[0][k] = Fx, b->f[1][k] = Fy, b->f[2][k] = Fz;
        b->f[3][k] = ny * Fz - nz * Fy;
        b->f[4][k] = nz * Fx - nx * Fz;
        b->f[5][k] = nx * Fy - ny * Fx;
    }
}

/* Pass C for rows r0 .. r1-1, whose contacts are the whole batch (n of them); returns n. */
static int dem_batch_commit(const td_dem_pair_arrays *a, const td_dem_batch *b, int n, int r0, int r1)
{
    int k = 0;
    for (int i = r0; i < r1; ++i) {
        double fx = 0.0, fy = 0.0, fz = 0.0, cx = 0.0, cy = 0.0, cz = 0.0;
        for (; k < n && b->i[k] == i; ++k) {
            int64_t p = b->p[k];
            double *h = a->history + 3 * p, *f = a->force + 6 * p;
            h[0] = b->sx[k], h[1] = b->sy[k], h[2] = b->sz[k];
            f[0] = b->f[0][k], f[1] = b->f[1][k], f[2] = b->f[2][k];
            f[3] = b->f[3][k], f[4] = b->f[4][k], f[5] = b->f[5][k];
            a->touch[p] = 1;
            fx -= f[0], fy -= f[1], fz -= f[2];
            cx += f[3], cy += f[4], cz += f[5];
        }
        double r = a->radius[i];
        a->fx[i] += fx, a->fy[i] += fy, a->fz[i] += fz;
        a->tx[i] -= r * cx, a->ty[i] -= r * cy, a->tz[i] -= r * cz;
    }
    return n;
}

int dem_pair_forces_rows(const td_dem_pair_arrays *a, int i0, int i1)
{
    if (!a->hertz_only) {
        int touching = 0;
        for (int i = i0; i < i1; ++i) touching += dem_pair_forces_row(a, i);
        return touching;
    }
    td_dem_batch b;
    const double *x = a->x, *y = a->y, *z = a->z, *rad = a->radius;
    const double px = a->period_x, py = a->period_y;
    int touching = 0, n = 0, r0 = i0;
    for (int i = i0; i < i1; ++i) {
        int64_t p0 = a->pair_start[i], p1 = a->pair_start[i + 1];
        if (n + (p1 - p0) > TD_DEM_BATCH) {
            /* the batch is full before this row: finish the rows so far */
            dem_batch_law(a, &b, n);
            touching += dem_batch_commit(a, &b, n, r0, i);
            n = 0, r0 = i;
            if (p1 - p0 > TD_DEM_BATCH) {  /* a row longer than a batch: the per-pair path */
                touching += dem_pair_forces_row(a, i);
                r0 = i + 1;
                continue;
            }
        }
        double xi = x[i], yi = y[i], zi = z[i], ri = rad[i];
        for (int64_t p = p0; p < p1; ++p) {
            int j = a->pair_j[p];
            double dx = dem_min_image(x[j] - xi, px);
            double dy = dem_min_image(y[j] - yi, py);
            double dz = z[j] - zi;
            double rsum = ri + rad[j];
            double d2 = dx * dx + dy * dy + dz * dz;
            bool hit = d2 < rsum * rsum && d2 != 0.0;
            const double *h = a->history + 3 * p;
            b.p[n] = (int32_t)p, b.i[n] = i, b.j[n] = j;
            b.dx[n] = dx, b.dy[n] = dy, b.dz[n] = dz, b.d2[n] = d2;
            b.sx[n] = h[0], b.sy[n] = h[1], b.sz[n] = h[2];
            n += hit;
            if (!hit && a->touch[p]) {
                /* apart: the contact ends and its spring is forgotten (as dem_pair_force_one) */
                double *hw = a->history + 3 * p, *f = a->force + 6 * p;
                hw[0] = hw[1] = hw[2] = 0.0;
                f[0] = f[1] = f[2] = f[3] = f[4] = f[5] = 0.0;
                a->touch[p] = 0;
            }
        }
    }
    dem_batch_law(a, &b, n);
    touching += dem_batch_commit(a, &b, n, r0, i1);
    return touching;
}

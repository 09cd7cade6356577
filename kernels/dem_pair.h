/* kernels/dem_pair.h: particle-particle forces of the DEM step over a cell-sorted half pair list.
 *
 * One streaming pass over the pairs of each particle i (contiguous in the half list). The particles
 * are cut into chunks (a fixed number of consecutive particles, the step's unit of work, never the
 * thread count). A pair within a chunk adds its force and torque to j and to i at once; the
 * chunk's rows run in order on one thread, so every sum has one fixed order. A pair between
 * chunks (j in a later chunk: about one plane of cells per chunk, and the wrap-around partners of
 * a periodic axis) writes its force on j into its own slot (6 doubles:
 * the force, then n x F, which is n x F_t since n x n = 0, for the torque); dem_gather_one adds
 * each particle's slots in ascending pair order when it is moved. The slots are laid out in that
 * order (the transpose of the cross pairs), so the gather reads one stream. No write conflict, one
 * fixed order of every sum: bit-identical for any thread count.
 *
 * Two paths with the same bits: dem_pair_force_one per pair (any law mix: rolling, cohesion), and
 * for plain Hertz-Mindlin systems the batched kernel of dem_pair.c (dem_pair_forces_rows), which
 * runs the overlap test and the law as branch-free loops vectorised over pairs and contacts.
 *
 * The contact law is law_hertz.h's, the one Hertz-Mindlin of the code: hertz_mindlin_law per pair
 * (dem_pair_force_one, and the walls) and its vector-lane form hertz_mindlin_lane in the batched
 * kernel, on the regrouped constants td_hertz_coef. tests/test_dem.c checks the pair kernel against
 * hertz_mindlin_force (the law table's form) on random pair states, and the two paths byte for byte.
 */
#ifndef TD_DEM_PAIR_H
#define TD_DEM_PAIR_H

#include <stdbool.h>
#include <stdint.h>

#include "law_cohesion.h"
#include "law_hertz.h"
#include "law_rolling.h"

/* Per material pair constants of the pair and wall kernels: the Hertz-Mindlin law's (law_hertz.h)
   and the added laws' (0 = none, set by the owner: src/dem/particles_material.c). */
typedef struct td_dem_pair_coef {
    td_hertz_coef hertz;  /*             the base law, regrouped (hertz_coef) */
    double mu_r;          /* 1           EPSD rolling friction (law_rolling.h; 0 = none) */
    double k_c;           /* J/m^3       SJKR cohesion energy density (law_cohesion.h; 0 = none) */
    double eta_r;         /* 1           EPSD rolling damping ratio (law_rolling.h) */
} td_dem_pair_coef;

static inline td_dem_pair_coef dem_pair_coef(const td_hertz_params *p)
{
    td_dem_pair_coef c = {.hertz = hertz_coef(p), .mu_r = 0.0, .k_c = 0.0, .eta_r = 0.0};
    return c;
}


/* The arrays the pair kernel reads and writes (SoA, current particle order). */
typedef struct td_dem_pair_arrays {
    const double *x, *y, *z;        /* m      */
    const double *vx, *vy, *vz;     /* m/s    */
    const double *wx, *wy, *wz;     /* rad/s  */
    const double *radius;           /* m      */
    const double *inv_mass;         /* 1/kg   */
    const int32_t *material;
    const int32_t *pair_start;      /* count + 1, CSR over i */
    const int32_t *pair_j;
    double *history;                /* m   3 per pair */
    double *roll;                   /* N*m 3 per pair: EPSD rolling spring torque on j (i gets the
                                           opposite); NULL when no material pair rolls (then the
                                           step is the same bits as without the rolling law) */
    double *couple;                 /* N*m 3 per slot: the rolling couple on j (spring + dashpot)
                                           of a pair between chunks; with roll */
    double *force;                  /* 6 per slot: F on j (N), n x F (N) */
    const int32_t *slot;            /* pair -> its slot in force (the transpose order, so that the
                                       gather streams), -1: within a chunk, added to j directly;
                                       NULL: every pair is added directly */
    uint8_t *touch;                 /* 1 per pair: 0 = apart at the last step and slot, history zero */
    double *fx, *fy, *fz;           /* N   i sides and direct j sides are added here */
    double *tx, *ty, *tz;           /* N*m */
    int fbase;                      /* particle i's force and torque are at [i - fbase] (0: whole
                                       arrays; the fused step gives a chunk its own buffer) */
    const td_dem_pair_coef *coef;   /* [a * law_stride + b] */
    int law_stride;                 /* row length of coef[] */
    int count;                      /* particles */
    int chunk;                      /* particles per chunk (dem_parallel_pairs' unit; 0: one chunk) */
    double period_x, period_y;      /* m  period on a periodic axis, 0 otherwise */
    double dt;                      /* s  */
    /* The partners' state as records, for loads instead of gathers (the fused step writes them per
       thread, dem_pair_mirror, just ahead of the rows): particle j at entry j & ring_mask, valid for
       rows from the current block on and j < ring_hi. NULL: the arrays above are gathered. */
    const double *ring4;            /*        4 per entry: x, y, z (m), r (m) */
    const double *ring8;            /*        8 per entry: vx, vy, vz (m/s), wx, wy, wz (rad/s), 1/m, r */
    int ring_mask;                  /*        entries - 1 (a power of two, at least 8) */
    int ring_hi;
    bool one_material;              /* every particle of one material: coef[0] is every pair's */
    bool hertz_only;                /* no material pair rolls or coheres: dem_pair_forces_rows may
                                       run the batched kernel (false: the per-pair path throughout) */
} td_dem_pair_arrays;

/* Minimum-image separation on one axis (period 0: not periodic). */
static inline double dem_min_image(double d, double period)
{
    if (period > 0.0) {
        if (d > 0.5 * period) d -= period;
        else if (d < -0.5 * period) d += period;
    }
    return d;
}

/* The forces of rows i0 .. i1-1 (serial; after the earlier rows of their chunks): i sides and direct
   j sides added to f and t, the others into their slots; returns the pairs in contact. The batched
   kernel below when a->hertz_only, else dem_pair_forces_row for each row. Either way the same bits
   (see dem_pair.c). A batch never spans two chunks. */
int dem_pair_forces_rows(const td_dem_pair_arrays *a, int i0, int i1);
/* Particles j0 .. j1-1 into the records ring4, ring8 (layout of td_dem_pair_arrays); from limit on
   only those whose first partner row first[j] lies before limit (they wait for the caller's rows;
   the others are not read: another thread may be moving them, and no row before limit reads them). */
void dem_pair_mirror(const td_dem_pair_arrays *a, double *ring4, double *ring8, int ring_mask, int j0, int j1,
                     const int32_t *first, int limit);
/* The same for the pairs of particle i only (serial): the body of dem_pair_forces_rows without the batch. */
int dem_pair_forces_row(const td_dem_pair_arrays *a, int i);


/* The instruction set the batched kernel was built for ("avx512": compress stores and windows;
   "avx2", "portable": the plain C passes). */
const char *dem_pair_isa(void);

/* The pair's slot, or -1 when its force goes to j directly. */
static inline int32_t dem_pair_slot(const td_dem_pair_arrays *a, int64_t p)
{
    return a->slot ? a->slot[p] : -1;
}

/* The first particle whose pairs with row i go through slots: the start of the next chunk (the
   rebuild gives exactly those pairs a slot), or never without slots or chunks. */
static inline int32_t dem_pair_cross_from(const td_dem_pair_arrays *a, int i)
{
    if (!a->slot || a->chunk <= 0) return INT32_MAX;
    int64_t e = ((int64_t)i / a->chunk + 1) * a->chunk;
    return e < INT32_MAX ? (int32_t)e : INT32_MAX;
}

/* One pair (i, j) at pair p: updates its springs and touch flag, writes the force on j, n x F and
   the rolling couple on j (zero without rolling) to out; returns 1 in contact. Apart, the springs
   and the slot are zeroed (already zero when touch is 0). */
static inline int dem_pair_force_one(const td_dem_pair_arrays *a, int i, int j, int64_t p, double out[9])
{
    double dx = dem_min_image(a->x[j] - a->x[i], a->period_x);
    double dy = dem_min_image(a->y[j] - a->y[i], a->period_y);
    double dz = a->z[j] - a->z[i];
    double ri = a->radius[i], rj = a->radius[j];
    double rsum = ri + rj;
    double d2 = dx * dx + dy * dy + dz * dz;
    double *h = a->history + 3 * p;
    if (d2 >= rsum * rsum || d2 == 0.0) {
        /* apart: the contact ends and its spring is forgotten */
        if (a->touch[p]) {
            h[0] = h[1] = h[2] = 0.0;
            int32_t s = dem_pair_slot(a, p);
            if (s >= 0) {
                double *f = a->force + 6 * (int64_t)s;
                f[0] = f[1] = f[2] = f[3] = f[4] = f[5] = 0.0;
                if (a->couple) a->couple[3 * (int64_t)s] = a->couple[3 * (int64_t)s + 1] = a->couple[3 * (int64_t)s + 2] = 0.0;
            }
            if (a->roll) a->roll[3 * p] = a->roll[3 * p + 1] = a->roll[3 * p + 2] = 0.0;
            a->touch[p] = 0;
        }
        return 0;
    }
    double *f = out;
    const td_dem_pair_coef *c = &a->coef[a->material[i] * a->law_stride + a->material[j]];
    double dist = sqrt(d2);
    double inv = 1.0 / dist;
    double nx = dx * inv, ny = dy * inv, nz = dz * inv;
    double depth = rsum - dist;
    double m_eff = 1.0 / (a->inv_mass[i] + a->inv_mass[j]);
    double r_eff = ri * rj / rsum;
    /* v_rel = v_j - v_i - (r_i w_i + r_j w_j) x n: material points at r from each centre */
    double ox = ri * a->wx[i] + rj * a->wx[j], oy = ri * a->wy[i] + rj * a->wy[j], oz = ri * a->wz[i] + rj * a->wz[j];
    double vx = a->vx[j] - a->vx[i] - (oy * nz - oz * ny);
    double vy = a->vy[j] - a->vy[i] - (oz * nx - ox * nz);
    double vz = a->vz[j] - a->vz[i] - (ox * ny - oy * nx);
    double ft[3], St;
    double depth_rate = -(vx * nx + vy * ny + vz * nz);
    double fn = hertz_mindlin_law(&c->hertz, depth, depth_rate, r_eff, m_eff, nx, ny, nz, vx, vy, vz, a->dt, h, ft, &St);
    double ftx = ft[0], fty = ft[1], ftz = ft[2];
    /* SJKR cohesion after the Coulomb cap (LIGGGHTS tangential_reduce on: the cap sees the
       base law's push only); the couple and the cap of the rolling law see the net normal force */
    if (c->k_c > 0.0) fn -= cohesion_sjkr_force(&(td_cohesion_params){.k_c = c->k_c}, cohesion_sjkr_area(depth, ri, rj));
    double Fx = ftx + fn * nx, Fy = fty + fn * ny, Fz = ftz + fn * nz;
    f[0] = Fx, f[1] = Fy, f[2] = Fz;
    f[3] = ny * Fz - nz * Fy;
    f[4] = nz * Fx - nx * Fz;
    f[5] = nx * Fy - ny * Fx;
    f[6] = f[7] = f[8] = 0.0;
    if (a->roll && c->mu_r > 0.0) {
        /* EPSD; the dashpot's rolling inertia is Ai et al. 2011 eq. 13 with each sphere's inertia
           about its contact point, I + m r^2 = 7/5 m r^2: 1/I_r = sum of 1 / (7/5 m r^2) */
        double ie = c->eta_r > 0.0 ? 1.4 / (a->inv_mass[i] / (ri * ri) + a->inv_mass[j] / (rj * rj)) : 0.0;
        td_rolling_params rp = {.mu_r = c->mu_r, .eta_r = c->eta_r};
        td_rolling_input rin = {.normal = v3(nx, ny, nz),
                                .w_rel = v3(a->wx[j] - a->wx[i], a->wy[j] - a->wy[i], a->wz[j] - a->wz[i]),
                                .r_eff = r_eff, .fn = fn, .k_t = St, .i_eff = ie, .dt = a->dt};
        td_vec3 m = rolling_epsd_torque(&rp, &rin, a->roll + 3 * p);
        f[6] = m.x, f[7] = m.y, f[8] = m.z;
    }
    a->touch[p] = 1;
    return 1;
}

/* The j side of a pair in contact (f as from dem_pair_force_one): its slot (j from cross_from on:
   between chunks) or straight into j's force and torque: F_j += F, T_j -= r_j (n x F), plus the
   rolling couple on j. */
static inline void dem_pair_deliver(const td_dem_pair_arrays *a, int j, int64_t p, int32_t cross_from, const double f[9])
{
    if (j >= cross_from) {
        int64_t s = a->slot[p];
        double *o = a->force + 6 * s;
        o[0] = f[0], o[1] = f[1], o[2] = f[2], o[3] = f[3], o[4] = f[4], o[5] = f[5];
        if (a->roll) a->couple[3 * s] = f[6], a->couple[3 * s + 1] = f[7], a->couple[3 * s + 2] = f[8];
        return;
    }
    double rj = a->radius[j];
    int64_t q = j - a->fbase;
    a->fx[q] += f[0], a->fy[q] += f[1], a->fz[q] += f[2];
    a->tx[q] -= rj * f[3], a->ty[q] -= rj * f[4], a->tz[q] -= rj * f[5];
    if (a->roll) a->tx[q] += f[6], a->ty[q] += f[7], a->tz[q] += f[8];
}

/* Per-particle fixed-order gather of the j-side slots (pairs between chunks): F_j += F,
   T_j -= r_j (n x F), in ascending pair order. OpenMP inside; each particle writes only its own
   entries. The slots are in the transpose order (slot k of particle j for k in rev_start[j] ..
   rev_start[j+1]), so the gather reads them as one stream. */
typedef struct td_dem_gather_arrays {
    const int32_t *rev_start;
    const double *force;            /* 6 per slot, transpose order */
    const double *radius;           /* m */
    const double *couple;           /* N*m 3 per slot: rolling couple on j (NULL: none) */
    double *fx, *fy, *fz;           /* N   */
    double *tx, *ty, *tz;           /* N*m */
    int fbase;                      /* particle i's force and torque are at [i - fbase] */
    int count;
} td_dem_gather_arrays;
/* The gather of particle i (serial; src/dem/dem_parallel.c runs it over the particles). */
void dem_gather_one(const td_dem_gather_arrays *g, int i);

#endif

/* bench/dem_settle.h: the DEM peer scene (SPEC 6, issue 3 item 6), shared by `trackdem bench
 * dem-settle` and small-N tests.
 *
 * Physics of ../shared/bench/liggghts/settle.in: monodisperse spheres r = 2.5 mm, rho = 2500 kg/m^3,
 * E = 5 MPa, nu = 0.3, e = 0.5, mu = 0.5 (particle-particle and particle-floor, LIGGGHTS' beta(e)),
 * dt = 1e-5 s, gravity 9.81 m/s^2, skin 1 mm, box 0.24 x 0.24 m periodic in x and y, floor z = 0.
 * The base bed (25 600 spheres) is replicated k x k laterally for N = 25 600 k^2, as make_beds.py
 * does for the LIGGGHTS runs.
 */
#ifndef TD_BENCH_DEM_SETTLE_H
#define TD_BENCH_DEM_SETTLE_H

#include "dem/particles.h"

enum { TD_SETTLE_BASE_N = 25600 };
#define TD_SETTLE_BASE_L 0.24      /* m   lateral period of the base bed */
#define TD_SETTLE_RADIUS 2.5e-3    /* m   */

/* A base bed: n spheres, x, y, z, vx, vy, vz per sphere (m, m/s), radius TD_SETTLE_RADIUS. */
typedef struct td_settle_bed {
    int n;
    double *state;                 /* 6 n */
} td_settle_bed;

/* The base bed, from the cache when present; otherwise read from csv (the LIGGGHTS-settled bed,
   x,y,z,r,vx,vy,vz) when csv names a readable file, or made by our own run of the bed.in recipe
   (40 x 40 x 16 lattice of 6 mm jittered by 0.4 mm, 0.3 s of settling) and cached. cache_dir may be
   NULL (no cache). Progress goes to stderr. */
td_status settle_bed_load(td_settle_bed *bed, const char *csv, const char *cache_dir, int threads, td_error *err);
void settle_bed_free(td_settle_bed *bed);

/* A particle system of the peer physics holding the bed replicated k x k. */
td_particles *settle_scene_create(const td_settle_bed *bed, int k, int threads);
/* The peer physics over an empty box of lateral size l (m) and height h (m). */
td_particles *settle_system_create(double l, double h, int threads);
/* bed.in's lattice, unsettled: nl x nl x 16 sites of 6 mm (origin at half a site), each jittered
   uniformly by up to 0.4 mm per axis, in the peer physics over a periodic box nl x 6 mm a side
   (nl = 40: the base bed's 25 600 before its settling). */
td_particles *settle_lattice_create(int nl, int threads);

#endif

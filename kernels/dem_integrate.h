/* kernels/dem_integrate.h: symplectic Euler for free spheres (the world's scheme, SPEC 1):
 * v += dt (F/m + g), x += dt v, w += dt T/I with I = 2/5 m r^2 (solid sphere, isotropic, so the
 * angular update needs no frame). Each particle independent: any thread count gives the same bits.
 */
#ifndef TD_DEM_INTEGRATE_H
#define TD_DEM_INTEGRATE_H

#include <stdint.h>

#include "vec3.h"

typedef struct td_dem_integrate_arrays {
    double *x, *y, *z, *vx, *vy, *vz, *wx, *wy, *wz;
    const double *fx, *fy, *fz, *tx, *ty, *tz;
    int fbase;                   /* particle i's force and torque are at [i - fbase] */
    const double *inv_mass;      /* 1/kg */
    const double *inv_inertia;   /* 1/(kg m^2) */
    td_vec3 gravity;             /* m/s^2 */
    double dt;                   /* s */
    int count;
} td_dem_integrate_arrays;

/* Particles i0 .. i1-1 (serial), as dem_integrate_one each, in one vector loop; returns the largest
   squared displacement from x0, y0, z0 after the move (NaN displacements ignored, as a scalar
   `d > m ? d : m` does). */
double dem_integrate_range(const td_dem_integrate_arrays *a, int i0, int i1, const double *x0, const double *y0,
                           const double *z0);

/* Particle i only (the body of dem_parallel_integrate and of the fused step). */
static inline __attribute__((always_inline)) void dem_integrate_one(const td_dem_integrate_arrays *a, int i)
{
    /* locals first: a store through a double pointer may alias a->dt and a->gravity, so the
       compiler would reload every field after each store */
    const double dt = a->dt, gx = a->gravity.x, gy = a->gravity.y, gz = a->gravity.z;
    const double im = a->inv_mass[i], ii = a->inv_inertia[i];
    const int64_t q = i - a->fbase;
    const double fx = a->fx[q], fy = a->fy[q], fz = a->fz[q], tx = a->tx[q], ty = a->ty[q], tz = a->tz[q];
    double vx = a->vx[i] + dt * (fx * im + gx);
    double vy = a->vy[i] + dt * (fy * im + gy);
    double vz = a->vz[i] + dt * (fz * im + gz);
    double x = a->x[i] + dt * vx, y = a->y[i] + dt * vy, z = a->z[i] + dt * vz;
    double wx = a->wx[i] + dt * tx * ii, wy = a->wy[i] + dt * ty * ii, wz = a->wz[i] + dt * tz * ii;
    a->vx[i] = vx, a->vy[i] = vy, a->vz[i] = vz;
    a->x[i] = x, a->y[i] = y, a->z[i] = z;
    a->wx[i] = wx, a->wy[i] = wy, a->wz[i] = wz;
}

#endif

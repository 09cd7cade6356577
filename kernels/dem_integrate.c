/* kernels/dem_integrate.c: see dem_integrate.h. */
#include "dem_integrate.h"

double dem_integrate_range(const td_dem_integrate_arrays *a, int i0, int i1, const double *x0, const double *y0,
                           const double *z0)
{
    /* restrict locals: the stores may otherwise alias every input, and the loop would not vectorise */
    double *restrict x = a->x, *restrict y = a->y, *restrict z = a->z;
    double *restrict vx = a->vx, *restrict vy = a->vy, *restrict vz = a->vz;
    double *restrict wx = a->wx, *restrict wy = a->wy, *restrict wz = a->wz;
    const double *restrict fx = a->fx, *restrict fy = a->fy, *restrict fz = a->fz;
    const double *restrict tx = a->tx, *restrict ty = a->ty, *restrict tz = a->tz;
    const double *restrict im = a->inv_mass, *restrict ii = a->inv_inertia;
    const double *restrict ax = x0, *restrict ay = y0, *restrict az = z0;
    const double dt = a->dt, gx = a->gravity.x, gy = a->gravity.y, gz = a->gravity.z;
    const int fb = a->fbase;
    double m2 = 0.0;
    enum { STRIP = 64 };
    double d2[STRIP];
    for (int s0 = i0; s0 < i1; s0 += STRIP) {
        int s1 = s0 + STRIP < i1 ? s0 + STRIP : i1;
#pragma omp simd
        for (int i = s0; i < s1; ++i) {
            double ux = vx[i] + dt * (fx[i - fb] * im[i] + gx);
            double uy = vy[i] + dt * (fy[i - fb] * im[i] + gy);
            double uz = vz[i] + dt * (fz[i - fb] * im[i] + gz);
            double px = x[i] + dt * ux, py = y[i] + dt * uy, pz = z[i] + dt * uz;
            wx[i] = wx[i] + dt * tx[i - fb] * ii[i], wy[i] = wy[i] + dt * ty[i - fb] * ii[i];
            wz[i] = wz[i] + dt * tz[i - fb] * ii[i];
            vx[i] = ux, vy[i] = uy, vz[i] = uz;
            x[i] = px, y[i] = py, z[i] = pz;
            double dx = px - ax[i], dy = py - ay[i], dz = pz - az[i];
            d2[i - s0] = dx * dx + dy * dy + dz * dz;
        }
        for (int k = 0; k < s1 - s0; ++k) m2 = d2[k] > m2 ? d2[k] : m2;
    }
    return m2;
}

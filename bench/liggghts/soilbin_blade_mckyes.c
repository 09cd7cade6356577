/* bench/liggghts/soilbin_blade_mckyes.c: the McKyes-Ali estimate (kernels/mckyes.h, the failure
 * angle minimised by src/analytic/tension.c) of the soilbin_blade draught and vertical force, for
 * the third line of bench/results/vm/soilbin_blade.md. Not part of the library (bench/liggghts/ is
 * not compiled by the Makefile); build against it:
 *
 *   cc -std=c11 -O2 -D_DEFAULT_SOURCE -Isrc -Ikernels bench/liggghts/soilbin_blade_mckyes.c build/libtrackdem.a \
 *      -lgsl -lgslcblas -lm -o /tmp/mckyes && /tmp/mckyes POROSITY
 *
 * Blade vertical (alpha = 90 deg), depth d = 0.025 m, width 0.1 m in plane strain (the bin is
 * periodic in y: no side crescents, w = infinity, force per metre times 0.1 m); cohesionless
 * (c = c_a = 0, no surcharge); unit weight gamma = rho_s (1 - n) g. The soil strength is an
 * assumption, printed as a table over phi and delta (see the results file for the choice).
 * The force of the soil on the blade: P at delta from the blade normal, so the draught is
 * P cos(delta) against the motion and the vertical part P sin(delta), upward on the blade (the
 * wedge rises along the blade face and drags it up).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "analytic/tension.h"
#include "mckyes.h"

int main(int argc, char **argv)
{
    double n = argc > 1 ? atof(argv[1]) : 0.4;  /* bed porosity (summary.json bed_porosity) */
    double gamma = 2500.0 * (1.0 - n) * 9.81, d = 0.025, width = 0.1;
    const double phis[] = {20, 22, 24, 26, 28, 30};
    const double deltas[] = {15, 20, 26.57};  /* 26.57 deg = atan(0.5), the grain-blade mu */
    printf("gamma = %.1f N/m^3 (porosity %.3f), d = %.3f m, width %.2f m, plane strain\n", gamma, n, d, width);
    printf("phi_deg delta_deg beta_deg N_gamma P_N draught_N vertical_N\n");
    for (size_t i = 0; i < sizeof phis / sizeof phis[0]; ++i)
        for (size_t k = 0; k < sizeof deltas / sizeof deltas[0]; ++k) {
            td_mckyes_blade b = {0.5 * M_PI, deltas[k] * M_PI / 180.0, phis[i] * M_PI / 180.0, d, INFINITY};
            td_mckyes_factors f;
            if (!tension_mckyes_factors(&b, &f)) continue;
            double P = gamma * d * d * f.N_gamma * width;  /* mckyes_force with c = q = c_a = 0, w = width */
            printf("%5.1f %6.2f %6.2f %7.3f %7.3f %7.3f %7.3f\n", phis[i], deltas[k], f.beta * 180.0 / M_PI, f.N_gamma, P,
                   P * cos(b.delta), P * sin(b.delta));
        }
    return 0;
}

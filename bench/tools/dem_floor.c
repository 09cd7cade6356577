/* bench/tools/dem_floor.c: what the DEM step costs when its data stays in cache. The peer case's bed
 * recipe (bench/dem_settle.c: a 6 mm lattice of NL x NL x 16 sites, jittered, settled 0.3 s in a
 * periodic box of NL x 6 mm) is made at a size of our choice, so the whole working set (~680 bytes
 * a particle) fits in a core's L2 (NL = 8: 1024 grains), in L3 (NL = 16-40) or not at all (the peer's
 * 102 400, dem_steptime). The step, the law and the contact statistics are the peer case's; only the
 * size changes, so the difference between sizes is what memory costs and the smallest size's figure
 * is what the instructions cost (docs/dem-performance.md, "The settle target"). Not part of the
 * library; build and run from the repository root (after make):
 *   cc -std=c11 -O2 -fopenmp -D_DEFAULT_SOURCE -Isrc -Ikernels -Ibench bench/tools/dem_floor.c \
 *      build/bench/dem_settle.o build/libtrackdem.a -lfcl -loctomap -loctomath -lccd -lcjson -lgsl -lgslcblas \
 *      -lklu -lamd -lcolamd -lbtf -lsuitesparseconfig -lm -lstdc++ $(mpicc --showme:link 2>/dev/null) -o /tmp/floor
 *   taskset -c 0 /tmp/floor NL STEPS [THREADS]     (30 300 untimed steps first: the settling and 300) */
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>

#include "dem/dem.h"
#include "dem_settle.h"
#include "tool_time.h"

int main(int argc, char **argv)
{
    int nl = argc > 1 ? atoi(argv[1]) : 8, steps = argc > 2 ? atoi(argv[2]) : 2000;
    int threads = argc > 3 ? atoi(argv[3]) : 1;
    if (nl < 4 || nl > 200 || steps < 10 || threads < 1) {
        fprintf(stderr, "usage: dem_floor NL STEPS [THREADS]   (NL 4-200 lattice sites a side, STEPS >= 10)\n");
        return 2;
    }
    omp_set_num_threads(threads);
    td_particles *ps = settle_lattice_create(nl, threads);
    td_error err = {0};
    if (dem_step(ps, 30000, &err) != TD_OK || dem_step(ps, 300, &err) != TD_OK) {
        fprintf(stderr, "dem_floor: %s\n", err.msg);
        return 1;
    }
    int n = particles_count(ps);
    int64_t r0 = particles_stats(ps).rebuilds;
    double *t = malloc(sizeof *t * (size_t)steps);
    for (int q = 0; q < steps; ++q) {
        double t0 = tool_now();
        dem_set_forces_needed(ps, false);  /* as inside dem_step */
        dem_forces_and_move(ps);
        t[q] = (tool_now() - t0) / n;
    }
    qsort(t, (size_t)steps, sizeof *t, tool_cmp_double);
    printf("N %d, %d threads, %d steps (%lld rebuilds), %.3f contacts a grain: ns per particle-step min %.2f p10 %.2f "
           "median %.2f\n",
           n, threads, steps, (long long)(particles_stats(ps).rebuilds - r0), 2.0 * particles_contact_count(ps) / n,
           1e9 * t[0], 1e9 * t[steps / 10], 1e9 * t[steps / 2]);
    free(t);
    particles_destroy(ps);
    return 0;
}

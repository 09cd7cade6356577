/* bench/tools/dem_steptime.c: the DEM peer case (bench/dem_settle.h) timed step by step, for comparing
 * two builds on a noisy shared machine (docs/dem-performance.md, "How to measure"): the machine's
 * speed drifts over seconds, so a whole-run mean swings by +-25 % while the 10th percentile of the
 * per-step times of runs taken back to back stays within a few per cent. Not part of the library;
 * build and run from the repository root (after make):
 *   cc -std=c11 -O2 -fopenmp -D_DEFAULT_SOURCE -Isrc -Ikernels -Ibench bench/tools/dem_steptime.c \
 *      build/bench/dem_settle.o build/libtrackdem.a -lfcl -loctomap -loctomath -lccd -lcjson -lgsl -lgslcblas \
 *      -lklu -lamd -lcolamd -lbtf -lsuitesparseconfig -lm -lstdc++ $(mpicc --showme:link 2>/dev/null) -o /tmp/steptime
 *   /tmp/steptime THREADS STEPS        (N = 102 400, 100 untimed steps first) */
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>

#include "dem/dem.h"
#include "dem_settle.h"
#include "tool_time.h"

int main(int argc, char **argv)
{
    int threads = argc > 1 ? atoi(argv[1]) : 1, steps = argc > 2 ? atoi(argv[2]) : 300;
    if (threads < 1 || steps < 10) {
        fprintf(stderr, "usage: steptime THREADS STEPS (STEPS >= 10)\n");
        return 2;
    }
    omp_set_num_threads(threads);
    td_settle_bed bed;
    td_error err = {0};
    if (settle_bed_load(&bed, "../shared/bench/liggghts/bed_25600.csv", "build/bench-cache", threads, &err) != TD_OK) {
        fprintf(stderr, "steptime: %s\n", err.msg);
        return 1;
    }
    td_particles *ps = settle_scene_create(&bed, 2, threads);
    settle_bed_free(&bed);
    if (dem_step(ps, 100, &err) != TD_OK) return 1;
    double *t = malloc(sizeof *t * (size_t)steps);
    for (int s = 0; s < steps; ++s) {
        double t0 = tool_now();
        dem_set_forces_needed(ps, false);  /* as inside dem_step */
        dem_forces_and_move(ps);
        t[s] = (tool_now() - t0) / particles_count(ps);
    }
    qsort(t, (size_t)steps, sizeof *t, tool_cmp_double);
    printf("ns per particle-step, %d threads, %d steps: min %.2f p10 %.2f median %.2f\n", threads, steps, 1e9 * t[0],
           1e9 * t[steps / 10], 1e9 * t[steps / 2]);
    free(t);
    particles_destroy(ps);
    return 0;
}

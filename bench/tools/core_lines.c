/* bench/tools/core_lines.c: what a cache line costs when the other core has touched it last: the
 * measurement behind docs/soil.md "Two threads". Three loops on core 1, each timed after core 0
 * has or has not just read (or written) the same lines; best of 1000 rounds each:
 *   chase   a dependent load through the lines in random order (latency);
 *   stream  8-byte stores filling the lines in order (many stores in flight);
 *   sparse  the soil footprint's pattern: per node 13 stores into a 104-byte record of core 1's
 *           own, and one 8-byte store into the shared array (8 nodes per line), so the shared
 *           store sits among the others in the store queue.
 * Not part of the build: cc -O2 -fopenmp bench/tools/core_lines.c -o /tmp/core_lines && \
 *   OMP_PROC_BIND=true OMP_PLACES=cores /tmp/core_lines [NODES]   (default 2500 nodes: 20 KB shared) */
#include <omp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { CL_OWN = 13 };  /* doubles per node record (104 bytes, as soil_hit) */

int main(int argc, char **argv)
{
    long nodes = argc > 1 ? atol(argv[1]) : 2500;
    if (nodes < 64) nodes = 64;
    long lines = nodes / 8;
    double *shared = aligned_alloc(64, (size_t)nodes * 8), *own = aligned_alloc(64, (size_t)nodes * CL_OWN * 8);
    uint64_t *chain = aligned_alloc(64, (size_t)lines * 64);
    long *perm = malloc((size_t)lines * sizeof *perm);
    memset(shared, 0, (size_t)nodes * 8);
    memset(own, 0, (size_t)nodes * CL_OWN * 8);
    for (long i = 0; i < lines; ++i) perm[i] = i;
    srand(1);
    for (long i = lines - 1; i > 0; --i) {
        long j = rand() % (i + 1), t = perm[i];
        perm[i] = perm[j], perm[j] = t;
    }
    double best[3][2] = {{1e9, 1e9}, {1e9, 1e9}, {1e9, 1e9}};
    volatile double sink = 0.0;
#pragma omp parallel num_threads(2)
    {
        int t = omp_get_thread_num();
        for (int round = 0; round < 6000; ++round) {
            int kind = round % 3, other = (round / 3) % 2;  /* other: core 0 touches the lines first */
            if (t == 1) {  /* core 1 owns every line to begin with */
                for (long i = 0; i < lines; ++i) chain[perm[i] * 8] = (uint64_t)perm[(i + 1) % lines] * 8;
                for (long i = 0; i < nodes; ++i) shared[i] = round;
            }
#pragma omp barrier
            if (t == 0 && other) {
                if (kind == 0) for (long i = 0; i < lines; ++i) chain[perm[i] * 8 + 1] = round;  /* written */
                else {
                    double s = 0.0;  /* read */
                    for (long i = 0; i < nodes; i += 8) s += shared[i];
                    sink += s;
                }
            }
#pragma omp barrier
            if (t == 1) {
                double t0 = omp_get_wtime();
                if (kind == 0) {
                    uint64_t p = (uint64_t)perm[0] * 8;
                    for (long i = 0; i < lines; ++i) p = chain[p];
                    sink += (double)p;
                } else if (kind == 1) {
                    for (long i = 0; i < nodes; ++i) shared[i] = (double)i;
                } else {
                    for (long i = 0; i < nodes; ++i) {
                        double *r = own + i * CL_OWN;
                        for (int k = 0; k < CL_OWN; ++k) r[k] = (double)(i + k);
                        shared[i] = (double)i;
                    }
                }
                double dt = omp_get_wtime() - t0;
                if (dt < best[kind][other]) best[kind][other] = dt;
            }
#pragma omp barrier
        }
    }
    static const char *names[3] = {"chase (ns per line)", "stream stores (ns per shared line)", "sparse stores (ns per shared line)"};
    printf("%ld nodes, %ld shared lines (%ld bytes)\n", nodes, lines, lines * 64);
    for (int k = 0; k < 3; ++k)
        printf("  %-36s lines core 1's own: %6.1f   the other core touched them: %6.1f\n", names[k], 1e9 * best[k][0] / lines,
               1e9 * best[k][1] / lines);
    free(shared), free(own), free(chain), free(perm);
    return 0;
}

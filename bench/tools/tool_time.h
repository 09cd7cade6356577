/* bench/tools/tool_time.h: the step timers' clock and the sort of their per-step times. */
#ifndef TD_BENCH_TOOL_TIME_H
#define TD_BENCH_TOOL_TIME_H

#include <time.h>

static inline double tool_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

/* qsort's comparison of doubles */
static inline int tool_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

#endif

/* src/core/core.c: errors, allocation, clock. */
#include "core.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#ifdef _OPENMP
#include <omp.h>
#endif

td_status td_error_set(td_error *err, td_status status, const char *fmt, ...)
{
    if (!err || err->status != TD_OK) return err ? err->status : status;
    err->status = status;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->msg, sizeof err->msg, fmt, ap);
    va_end(ap);
    return status;
}

static void td_out_of_memory(size_t size)
{
    fprintf(stderr, "trackdem: error: out of memory (asked for %zu bytes)\n", size);
    abort();
}

void *td_alloc(size_t size)
{
    void *p = malloc(size ? size : 1);
    if (!p) td_out_of_memory(size);
    return p;
}

void *td_calloc(size_t count, size_t size)
{
    void *p = calloc(count ? count : 1, size ? size : 1);
    if (!p) td_out_of_memory(count * size);
    return p;
}

void *td_realloc(void *p, size_t size)
{
    void *q = realloc(p, size ? size : 1);
    if (!q) td_out_of_memory(size);
    return q;
}

char *td_strdup(const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = td_alloc(n);
    memcpy(d, s, n);
    return d;
}

void td_free(void *p) { free(p); }

int td_grow_capacity(int capacity, int need)
{
    if (need <= capacity) return capacity;
    int cap = capacity > 0 ? capacity : 8;
    while (cap < need) cap *= 2;
    return cap;
}

void td_resize(void **array, int old_cap, int new_cap, size_t elem)
{
    *array = td_realloc(*array, (size_t)new_cap * elem);
    if (new_cap > old_cap) memset((char *)*array + (size_t)old_cap * elem, 0, (size_t)(new_cap - old_cap) * elem);
}

void td_reserve(void **array, int *capacity, int need, size_t elem)
{
    if (need <= *capacity) return;
    int cap = td_grow_capacity(*capacity, need);
    td_resize(array, *capacity, cap, elem);
    *capacity = cap;
}

#ifdef TD_DEBUG
void td_assert_fail(const char *expr, const char *file, int line)
{
    fprintf(stderr, "trackdem: assertion failed: %s (%s:%d)\n", expr, file, line);
    abort();
}
#endif

bool td_team(bool want)
{
#ifdef _OPENMP
    return want && omp_get_max_threads() > 1;
#else
    return false;
#endif
}

double td_wall_time(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

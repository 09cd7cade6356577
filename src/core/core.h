/* src/core/core.h: what every engine file uses: errors, allocation, asserts, small helpers.
 *
 * Three kinds of failure, three treatments (STYLE 6):
 *  - bad input: a reader returns TD_ERR_INPUT and fills a td_error (first error wins); the CLI
 *    prints "trackdem: error: <msg>" and exits 2, having written nothing;
 *  - runtime fault (NaN, blow-up): TD_ERR_RUNTIME with a message naming the body/element and the
 *    simulated time; exit 1, outputs flushed so far stay valid;
 *  - programmer error: TD_ASSERT, compiled in only with TD_DEBUG (ASan builds).
 */
#ifndef TD_CORE_H
#define TD_CORE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

typedef enum td_status {
    TD_OK = 0,
    TD_ERR_RUNTIME = 1,  /* exit code 1 */
    TD_ERR_INPUT = 2,    /* exit code 2 */
} td_status;

typedef struct td_error {
    td_status status;
    char msg[1024];
} td_error;

/* Sets the error if none is set yet (first error wins) and returns its status. */
td_status td_error_set(td_error *err, td_status status, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static inline bool td_error_is_set(const td_error *err) { return err && err->status != TD_OK; }
static inline void td_error_clear(td_error *err) { if (err) { err->status = TD_OK; err->msg[0] = 0; } }

/* Allocation that never returns NULL: on failure it prints a message and aborts. */
void *td_alloc(size_t size);
void *td_calloc(size_t count, size_t size);
void *td_realloc(void *p, size_t size);
char *td_strdup(const char *s);
void td_free(void *p);

/* Grows *array (of *capacity elements of size elem) so that it holds at least need elements. */
void td_reserve(void **array, int *capacity, int need, size_t elem);
#define TD_RESERVE(arr, cap, need) td_reserve((void **)&(arr), &(cap), (need), sizeof(*(arr)))
/* For parallel arrays that share one capacity: the capacity to grow to (doubling), and a resize
   of one array from old_cap to new_cap elements with the new tail zeroed. */
int td_grow_capacity(int capacity, int need);
void td_resize(void **array, int old_cap, int new_cap, size_t elem);
#define TD_RESIZE(arr, old_cap, new_cap) td_resize((void **)&(arr), (old_cap), (new_cap), sizeof(*(arr)))

#ifdef TD_DEBUG
void td_assert_fail(const char *expr, const char *file, int line);
#define TD_ASSERT(c) ((c) ? (void)0 : td_assert_fail(#c, __FILE__, __LINE__))
#else
#define TD_ASSERT(c) ((void)0)
#endif

#define TD_COUNT(a) ((int)(sizeof(a) / sizeof((a)[0])))
#define TD_PI 3.14159265358979323846

/* Monotonic wall clock in seconds. */
double td_wall_time(void);

/* Whether a loop worth threads (want) gets a team: more than one thread to run on. A parallel
   construct whose if clause is false still starts and ends a one-thread team, and libgomp ends it
   with a futex wake, a system call (~2 us on this machine class, 14 a step on the weeder: 8 % of a
   one-thread run), so the small loops of the multibody step test this and run plain when false. */
bool td_team(bool want);

/* td_step, td_step_rate (RecurDyn's STEP) live in kernels/step.h so kernels share them. */
#include "step.h"

#endif

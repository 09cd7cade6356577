/* src/mb/element_world.c: the element stage of the step (element_world.h).
 *
 * Elements are independent given the bodies' states (each writes only its own report and state),
 * so they run on threads, each into its own pair of wrench slots; the sums onto the bodies then go
 * in element order, so 1 and 2 threads give the same bytes.
 */
#include "element_world.h"

#include "body.h"

/* From this many elements: a vehicle's ~60 bushings take ~10 us, less than what a thread team's
   fork and join cost on a busy machine (measured: 1 thread 11 us/step, 2 threads 290 us/step on
   the weeder under load 5), so they stay serial */
enum { TD_ELEMENTS_PARALLEL_MIN = 512 };

static void element_wrench(td_world *w, int i, double t, double dt, td_wrench *wr)
{
    td_element *e = &w->elements[i];
    td_kin ka = body_kin(w, e->a), kb = body_kin(w, e->b);
    wr[2 * i] = (td_wrench){v3_zero(), v3_zero()};
    wr[2 * i + 1] = (td_wrench){v3_zero(), v3_zero()};
    td_elements[e->kind].force(e, &ka, &kb, t, dt, &wr[2 * i], &wr[2 * i + 1]);
}

void element_world_apply(td_world *w, double t, double dt)
{
    int n = w->element_count;
    if (n == 0) return;
    TD_RESERVE(w->element_wrench, w->element_wrench_capacity, 2 * n);
    td_wrench *wr = w->element_wrench;
    if (td_team(n >= TD_ELEMENTS_PARALLEL_MIN)) {
#pragma omp parallel for schedule(static)
        for (int i = 0; i < n; ++i) element_wrench(w, i, t, dt, wr);
    } else {
        for (int i = 0; i < n; ++i) element_wrench(w, i, t, dt, wr);
    }
    for (int i = 0; i < n; ++i) {
        const td_element *e = &w->elements[i];
        if (e->a >= 0) {
            w->load[e->a].force = v3_add(w->load[e->a].force, wr[2 * i].force);
            w->load[e->a].torque = v3_add(w->load[e->a].torque, wr[2 * i].torque);
        }
        if (e->b >= 0) {
            w->load[e->b].force = v3_add(w->load[e->b].force, wr[2 * i + 1].force);
            w->load[e->b].torque = v3_add(w->load[e->b].torque, wr[2 * i + 1].torque);
        }
    }
}


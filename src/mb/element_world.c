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

static bool element_in_island(const td_world *w, int i)
{
    return world_pair_in_island(w, w->elements[i].a, w->elements[i].b);
}

/* Element i's wrenches (world->element_wrench) onto bodies a and b (-1: not that side). */
static void element_load_sides(td_world *w, int i, int a, int b)
{
    const td_wrench *wr = w->element_wrench;
    if (a >= 0) {
        w->load[a].force = v3_add(w->load[a].force, wr[2 * i].force);
        w->load[a].torque = v3_add(w->load[a].torque, wr[2 * i].torque);
    }
    if (b >= 0) {
        w->load[b].force = v3_add(w->load[b].force, wr[2 * i + 1].force);
        w->load[b].torque = v3_add(w->load[b].torque, wr[2 * i + 1].torque);
    }
}

static void element_wrench(td_world *w, int i, double t, double dt, td_wrench *wr)
{
    td_element *e = &w->elements[i];
    td_kin ka = body_kin(w, e->a), kb = body_kin(w, e->b);
    wr[2 * i] = (td_wrench){v3_zero(), v3_zero()};
    wr[2 * i + 1] = (td_wrench){v3_zero(), v3_zero()};
    td_elements[e->kind].force(e, &ka, &kb, t, dt, &wr[2 * i], &wr[2 * i + 1]);
}

/* Chunk c (of ELEMENT_LANE_CHUNK elements, one thread's) of the count elements idx[] of one kind
   that has force_lanes, through it */
enum { ELEMENT_LANE_CHUNK = 64 };

static void element_lane_chunk(td_world *w, const int32_t *all, int total, int c, td_wrench *wr)
{
    const int32_t *idx = all + c * ELEMENT_LANE_CHUNK;
    int left = total - c * ELEMENT_LANE_CHUNK, count = left < ELEMENT_LANE_CHUNK ? left : ELEMENT_LANE_CHUNK;
    td_element *es[ELEMENT_LANE_CHUNK];
    td_kin ka[ELEMENT_LANE_CHUNK], kb[ELEMENT_LANE_CHUNK];
    td_wrench *on_a[ELEMENT_LANE_CHUNK], *on_b[ELEMENT_LANE_CHUNK];
    for (int k = 0; k < count; ++k) {
        int i = idx[k];
        es[k] = &w->elements[i];
        ka[k] = body_kin(w, es[k]->a), kb[k] = body_kin(w, es[k]->b);
        on_a[k] = &wr[2 * i], on_b[k] = &wr[2 * i + 1];
    }
    td_elements[es[0]->kind].force_lanes(es, ka, kb, count, on_a, on_b);
}

void element_world_apply(td_world *w, double t, double dt)
{
    int n = w->element_count;
    if (n == 0) return;
    TD_RESERVE(w->element_wrench, w->element_wrench_capacity, 2 * n);
    td_wrench *wr = w->element_wrench;
    /* the kinds with lanes (the bushing) first, gathered kind by kind; the rest one by one. Each
       element writes only its own slots, report and state, so the order cannot change a result */
    TD_RESERVE(w->element_lane_index, w->element_lane_capacity, n);
    int32_t *idx = w->element_lane_index;
    int single = 0;
    for (int kind = 0; kind < td_element_count; ++kind) {
        if (!td_elements[kind].force_lanes) continue;
        int count = 0;
        for (int i = 0; i < n; ++i)
            if (w->elements[i].kind == kind && element_in_island(w, i)) idx[count++] = i;
        int chunks = (count + ELEMENT_LANE_CHUNK - 1) / ELEMENT_LANE_CHUNK;
        if (td_team(count >= TD_ELEMENTS_PARALLEL_MIN)) {
#pragma omp parallel for schedule(static)
            for (int c = 0; c < chunks; ++c) element_lane_chunk(w, idx, count, c, wr);
        } else {
            for (int c = 0; c < chunks; ++c) element_lane_chunk(w, idx, count, c, wr);
        }
    }
    for (int i = 0; i < n; ++i)
        if (!td_elements[w->elements[i].kind].force_lanes && element_in_island(w, i)) idx[single++] = i;
    if (td_team(single >= TD_ELEMENTS_PARALLEL_MIN)) {
#pragma omp parallel for schedule(static)
        for (int k = 0; k < single; ++k) element_wrench(w, idx[k], t, dt, wr);
    } else {
        for (int k = 0; k < single; ++k) element_wrench(w, idx[k], t, dt, wr);
    }
    for (int i = 0; i < n; ++i) {
        const td_element *e = &w->elements[i];
        if (!element_in_island(w, i)) continue;
        int a = world_body_takes_loads(w, e->a) ? e->a : -1, b = world_body_takes_loads(w, e->b) ? e->b : -1;
        element_load_sides(w, i, a, b);
    }
}

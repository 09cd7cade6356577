/* src/contact.c: contact lifetime (begin / persist / end) and contact forces of body shapes.
 *
 * Contacts and determinism: collide_find returns points sorted by (shape_a, shape_b, feature), and
 * the previous step's contacts are kept in the same order, so a single merge walk matches each
 * point to its history (a point that persists keeps its tangential spring; a new one starts from
 * zero; one that is gone ends). Forces are then applied in that key order, so the sums on each
 * body never depend on the order in which FCL or the threads produced the pairs (Box2D's
 * "Contacts and determinism", src/contact.c).
 *
 * Laws run in batches, one per material pair (STYLE 5): inputs are gathered into scratch arrays,
 * the law's batch runs over them with its force function inlined, and results are scattered back.
 * The inputs and the batches run on OpenMP threads (every point is independent); the forces are
 * summed onto the bodies serially in key order, so the thread count cannot change a bit.
 */
#include "contact.h"

#include <string.h>

/* A parallel region costs a few microseconds on a quiet machine and far more on a busy one (the
   weeder's ~200 points: 12 us/step on 1 thread, 2 threads slower under load), so only work that
   outweighs it goes on threads: inputs (~0.2 us a point) from 1024 points on, laws (~0.05 us a
   point) in chunks of 2048. */
enum { TD_CONTACTS_PARALLEL_MIN = 1024 };  /* points from which the inputs are built on threads */
enum { TD_CONTACTS_CHUNK = 2048 };         /* points per law call on a thread */

static int key_cmp(const td_contact_point *a, const td_contact_point *b)
{
    if (a->shape_a != b->shape_a) return a->shape_a < b->shape_a ? -1 : 1;
    if (a->shape_b != b->shape_b) return a->shape_b < b->shape_b ? -1 : 1;
    if (a->feature != b->feature) return a->feature < b->feature ? -1 : 1;
    return 0;
}

void contact_update(td_world *w, int count)
{
    TD_RESERVE(w->contacts_next, w->contact_next_capacity, count);
    int n = 0, old = 0;
    for (int i = 0; i < count; ++i) {
        const td_contact_point *p = &w->found[i];
        int ma = w->shapes[p->shape_a].geom.material, mb = w->shapes[p->shape_b].geom.material;
        int pl = w->pair_law_of[ma * w->material_count + mb];
        if (pl < 0) continue; /* finalize refused touching pairs without a law; filtered pairs land here */
        while (old < w->contact_count && key_cmp(&w->contacts[old].geo, p) < 0) ++old;
        td_contact *c = &w->contacts_next[n++];
        c->geo = *p;
        c->pair_law = pl;
        if (old < w->contact_count && key_cmp(&w->contacts[old].geo, p) == 0)
            memcpy(c->history, w->contacts[old].history, sizeof c->history);
        else
            memset(c->history, 0, sizeof c->history);
    }
    /* swap buffers */
    td_contact *t = w->contacts;
    int tc = w->contact_capacity;
    w->contacts = w->contacts_next;
    w->contact_capacity = w->contact_next_capacity;
    w->contacts_next = t;
    w->contact_next_capacity = tc;
    w->contact_count = n;
}

/* 1 / (sum over both bodies of 1/m + (r x u) . I^-1 (r x u)): the mass that a unit force along u
   at world point p meets, rotation included (kg; inf between two non-dynamic bodies). */
static double point_mass(const td_world *w, int ba, int bb, td_vec3 p, td_vec3 u)
{
    double inv = 0.0;
    int bodies[2] = {ba, bb};
    for (int k = 0; k < 2; ++k) {
        int b = bodies[k];
        if (b < 0 || w->bodies[b].kind != TD_BODY_DYNAMIC) continue;
        td_vec3 ru = quat_rotate_inv(w->state[b].q, v3_cross(v3_sub(p, w->state[b].x), u));
        inv += w->bodies[b].inv_mass + v3_dot(ru, m3_mul_v(w->bodies[b].inv_inertia, ru));
    }
    return inv > 0.0 ? 1.0 / inv : INFINITY;
}

void contact_apply(td_world *w)
{
    int n = w->contact_count;
    if (n == 0) return;
    int cap = td_grow_capacity(w->scratch_capacity, n);
    if (cap > w->scratch_capacity) {
        TD_RESIZE(w->scratch_in, w->scratch_capacity, cap);
        TD_RESIZE(w->scratch_out, w->scratch_capacity, cap);
        TD_RESIZE(w->scratch_index, w->scratch_capacity, cap);
        td_resize((void **)&w->scratch_history, w->scratch_capacity * TD_HISTORY_MAX, cap * TD_HISTORY_MAX,
                  sizeof(double));
        w->scratch_capacity = cap;
    }

    /* points per body, for the rate-limited laws' share of the effective mass */
    TD_RESERVE(w->body_points, w->body_points_capacity, w->body_count);
    memset(w->body_points, 0, (size_t)w->body_count * sizeof *w->body_points);
    for (int i = 0; i < n; ++i) {
        int ba = w->shapes[w->contacts[i].geo.shape_a].body, bb = w->shapes[w->contacts[i].geo.shape_b].body;
        if (ba >= 0) w->body_points[ba]++;
        if (bb >= 0) w->body_points[bb]++;
    }
    /* 1. inputs of every point (independent: on threads) */
#pragma omp parallel for schedule(static) if (n >= TD_CONTACTS_PARALLEL_MIN)
    for (int i = 0; i < n; ++i) {
        td_contact *c = &w->contacts[i];
        int ba = w->shapes[c->geo.shape_a].body, bb = w->shapes[c->geo.shape_b].body;
        td_vec3 v_rel = v3_sub(world_point_velocity(w, bb, c->geo.point), world_point_velocity(w, ba, c->geo.point));
        c->in.depth = c->geo.depth;
        c->in.normal = c->geo.normal;
        c->in.v_rel = v_rel;
        c->in.w_rel = v3_sub(w->state[bb].w, w->state[ba].w);
        c->in.i_eff = 0.0; /* no rolling dashpot between bodies */
        c->in.area = 0.0;  /* laws that need it take 2 pi R* d */
        c->in.depth_rate = -v3_dot(v_rel, c->geo.normal);
        c->in.m_eff = world_effective_mass(w, ba, bb);
        c->in.r_eff = world_effective_radius(w, c->geo.shape_a, c->geo.shape_b);
        c->in.dt = w->spec.dt;
        int share = 1;
        if (ba >= 0 && w->body_points[ba] > share) share = w->body_points[ba];
        if (bb >= 0 && w->body_points[bb] > share) share = w->body_points[bb];
        td_vec3 vt = v3_reject(v_rel, c->geo.normal);
        double vt_len = v3_len(vt);
        c->in.m_normal = point_mass(w, ba, bb, c->geo.point, c->geo.normal) / share;
        c->in.m_tangent = vt_len > 0.0 ? point_mass(w, ba, bb, c->geo.point, v3_scale(vt, 1.0 / vt_len)) / share : 0.0;
    }
    /* 2. one batch per pair law, in pair-law order; within a batch, key order */
    for (int pl = 0; pl < w->pair_law_count; ++pl) {
        int m = 0;
        for (int i = 0; i < n; ++i) {
            if (w->contacts[i].pair_law != pl) continue;
            w->scratch_index[m] = i;
            w->scratch_in[m] = w->contacts[i].in;
            w->scratch_out[m].limited = 0.0;
            memcpy(w->scratch_history + (size_t)m * TD_HISTORY_MAX, w->contacts[i].history, sizeof w->contacts[i].history);
            ++m;
        }
        if (m == 0) continue;
        const td_pair_law *p = &w->pair_laws[pl];
        /* the batch in fixed chunks on threads: a law is pure per point, so the chunking cannot
           change a result */
        int chunks = (m + TD_CONTACTS_CHUNK - 1) / TD_CONTACTS_CHUNK;
#pragma omp parallel for schedule(static) if (chunks > 1)
        for (int ch = 0; ch < chunks; ++ch) {
            int lo = ch * TD_CONTACTS_CHUNK, cnt = m - lo < TD_CONTACTS_CHUNK ? m - lo : TD_CONTACTS_CHUNK;
            td_laws[p->law].batch(p->params, cnt, w->scratch_in + lo, w->scratch_history + (size_t)lo * TD_HISTORY_MAX,
                                  w->scratch_out + lo, TD_HISTORY_MAX);
        }
        for (int k = 0; k < m; ++k) {
            td_contact *c = &w->contacts[w->scratch_index[k]];
            c->out = w->scratch_out[k];
            memcpy(c->history, w->scratch_history + (size_t)k * TD_HISTORY_MAX, sizeof c->history);
        }
    }
    /* 3. forces in key order: +F on b, -F on a, at the contact point */
    for (int i = 0; i < n; ++i) {
        const td_contact *c = &w->contacts[i];
        w->contact_point_steps++;
        int lim = (int)c->out.limited;
        w->contact_limited_steps[0] += lim & 1;
        w->contact_limited_steps[1] += (lim >> 1) & 1;
        int ba = w->shapes[c->geo.shape_a].body, bb = w->shapes[c->geo.shape_b].body;
        world_apply_force(w, bb, c->out.force, c->geo.point);
        world_apply_force(w, ba, v3_neg(c->out.force), c->geo.point);
        /* a couple (rolling resistance) on b, its opposite on a */
        if (bb >= 0) w->load[bb].torque = v3_add(w->load[bb].torque, c->out.torque);
        if (ba >= 0) w->load[ba].torque = v3_sub(w->load[ba].torque, c->out.torque);
        if (bb >= 0) w->load[bb].contact_force = v3_add(w->load[bb].contact_force, c->out.force);
        if (ba >= 0) w->load[ba].contact_force = v3_sub(w->load[ba].contact_force, c->out.force);
    }
}

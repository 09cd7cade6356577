/* src/mb/contact.c: contact lifetime (begin / persist / end) and contact forces of body shapes.
 *
 * Contacts and determinism: collide_find returns points sorted by (shape_a, shape_b, feature), and
 * the previous step's contacts are kept in the same order, so a single merge walk matches each
 * point to its history (a point that persists keeps its tangential spring; a new one starts from
 * zero; one that is gone ends). Forces are then applied in that key order, so the sums on each
 * body never depend on the order in which FCL or the threads produced the pairs (Box2D's
 * "Contacts and determinism", src/mb/contact.c).
 *
 * Laws run in batches, one per material pair (STYLE 5): inputs are gathered into scratch arrays,
 * the law's batch runs over them with its force function inlined, and results are scattered back.
 * The inputs and the batches run on OpenMP threads (every point is independent); the forces are
 * summed onto the bodies serially in key order, so the thread count cannot change a bit.
 */
#include "contact.h"

#include <math.h>
#include <string.h>

#include "body.h"
#include "jacobian.h"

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

/* Radius of curvature of a shape for Hertz-type laws (inf: flat). */
static double shape_curvature_radius(const td_shape *s)
{
    switch (s->geom.kind) {
    case TD_SHAPE_SPHERE: return s->geom.u.sphere.radius;
    case TD_SHAPE_CYLINDER: return s->geom.u.cylinder.radius;
    case TD_SHAPE_CAPSULE: return s->geom.u.capsule.radius;
    default: return INFINITY;
    }
}

double contact_effective_radius(const td_world *w, int shape_a, int shape_b)
{
    double ra = shape_curvature_radius(&w->shapes[shape_a]);
    double rb = shape_curvature_radius(&w->shapes[shape_b]);
    double inv = (isfinite(ra) ? 1.0 / ra : 0.0) + (isfinite(rb) ? 1.0 / rb : 0.0);
    return inv > 0.0 ? 1.0 / inv : INFINITY;
}

/* Whether contact c has a side in the island being stepped (world->island_mask): one its collide
   pass finds again (or loses). */
static bool contact_has_island_side(const td_world *w, const td_contact *c)
{
    int a = w->shapes[c->geo.shape_a].body, b = w->shapes[c->geo.shape_b].body;
    return world_body_in_island(w, a) || world_body_in_island(w, b);
}

static int found_law(const td_world *w, const td_contact_point *p)
{
    int ma = w->shapes[p->shape_a].geom.material, mb = w->shapes[p->shape_b].geom.material;
    return w->pair_law_of[ma * w->material_count + mb];
}

/* With an island being stepped: when its points have the keys its contacts had, the new geometry
   in place (what the rebuild below gives them: the same law, masses, radius and history), and
   no copy of the other islands' contacts. */
static bool contact_update_in_place(td_world *w, int count)
{
    for (int pass = 0; pass < 2; ++pass) {
        int o = 0;
        for (int i = 0; i < count; ++i) {
            const td_contact_point *p = &w->found[i];
            if (found_law(w, p) < 0) continue;
            while (o < w->contact_count && !contact_has_island_side(w, &w->contacts[o])) ++o;
            if (pass == 0 && (o >= w->contact_count || key_cmp(&w->contacts[o].geo, p) != 0)) return false;
            if (pass == 1) w->contacts[o].geo = *p;
            ++o;
        }
        while (pass == 0 && o < w->contact_count && !contact_has_island_side(w, &w->contacts[o])) ++o;
        if (pass == 0 && o != w->contact_count) return false;
    }
    return true;
}

void contact_update(td_world *w, int count)
{
    /* with an island being stepped, collide found only the points with a side in it: the other
       contacts stay as they are, in key order among the new ones */
    const bool keep_others = w->island_mask != NULL;
    if (keep_others && contact_update_in_place(w, count)) return;
    TD_RESERVE(w->contacts_next, w->contact_next_capacity, count + (keep_others ? w->contact_count : 0));
    int n = 0, old = 0;
    for (int i = 0; i < count; ++i) {
        const td_contact_point *p = &w->found[i];
        int pl = found_law(w, p);
        if (pl < 0) continue; /* finalize refused touching pairs without a law; filtered pairs land here */
        for (; old < w->contact_count && key_cmp(&w->contacts[old].geo, p) < 0; ++old)
            if (keep_others && !contact_has_island_side(w, &w->contacts[old])) w->contacts_next[n++] = w->contacts[old];
        td_contact *c = &w->contacts_next[n++];
        c->geo = *p;
        c->pair_law = pl;
        /* fixed for the point's life: set here once, not at every evaluation of a step */
        c->in.m_eff = body_effective_mass(w, w->shapes[p->shape_a].body, w->shapes[p->shape_b].body);
        c->in.r_eff = contact_effective_radius(w, p->shape_a, p->shape_b);
        if (old < w->contact_count && key_cmp(&w->contacts[old].geo, p) == 0)
            memcpy(c->history, w->contacts[old].history, sizeof c->history);
        else
            memset(c->history, 0, sizeof c->history);
    }
    for (; keep_others && old < w->contact_count; ++old)
        if (!contact_has_island_side(w, &w->contacts[old])) w->contacts_next[n++] = w->contacts[old];
    contact_swap(w, n);
}

void contact_swap(td_world *w, int count)
{
    td_contact *t = w->contacts;
    int tc = w->contact_capacity;
    w->contacts = w->contacts_next;
    w->contact_capacity = w->contact_next_capacity;
    w->contacts_next = t;
    w->contact_next_capacity = tc;
    w->contact_count = count;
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

static void contact_reserve_scratch(td_world *w, int n)
{
    int cap = td_grow_capacity(w->scratch_capacity, n);
    if (cap > w->scratch_capacity) {
        TD_RESIZE(w->scratch_in, w->scratch_capacity, cap);
        TD_RESIZE(w->scratch_out, w->scratch_capacity, cap);
        TD_RESIZE(w->scratch_index, w->scratch_capacity, cap);
        TD_RESIZE(w->scratch_jac, w->scratch_capacity, cap);
        td_resize((void **)&w->scratch_history, w->scratch_capacity * TD_HISTORY_MAX, cap * TD_HISTORY_MAX,
                  sizeof(double));
        w->scratch_capacity = cap;
    }
}

static bool body_is_dynamic(const td_world *w, int b) { return b >= 0 && w->bodies[b].kind == TD_BODY_DYNAMIC; }

/* Chunk ch of the m points gathered for pair law p. */
static void law_chunk(td_world *w, const td_law_info *law, const td_pair_law *p, int m, int ch)
{
    int lo = ch * TD_CONTACTS_CHUNK, cnt = m - lo < TD_CONTACTS_CHUNK ? m - lo : TD_CONTACTS_CHUNK;
    law->batch(p->params, cnt, w->scratch_in + lo, w->scratch_history + (size_t)lo * TD_HISTORY_MAX, w->scratch_out + lo,
               TD_HISTORY_MAX);
}

/* One batch per pair law, in pair-law order; within a batch, key order. Only points with
   is_active run the law (the others get a zero output); with jac, each active point also gets
   the law's derivatives, taken with the history it had before this call. */
static void contact_run_laws(td_world *w, const bool *is_active, td_contact_jacobian *jac)
{
    int n = w->contact_count;
    for (int pl = 0; pl < w->pair_law_count; ++pl) {
        int m = 0;
        for (int i = 0; i < n; ++i) {
            if (w->contacts[i].pair_law != pl || (is_active && !is_active[i])) continue;
            w->scratch_index[m] = i;
            w->scratch_in[m] = w->contacts[i].in;
            w->scratch_out[m].limited = 0.0;
            memcpy(w->scratch_history + (size_t)m * TD_HISTORY_MAX, w->contacts[i].history, sizeof w->contacts[i].history);
            ++m;
        }
        if (m == 0) continue;
        const td_pair_law *p = &w->pair_laws[pl];
        const td_law_info *law = &td_laws[p->law];
        if (jac) law->jacobian_batch(p->params, m, w->scratch_in, w->scratch_history, w->scratch_jac, TD_HISTORY_MAX);
        /* the batch in fixed chunks on threads: a law is pure per point, so the chunking cannot
           change a result */
        int chunks = (m + TD_CONTACTS_CHUNK - 1) / TD_CONTACTS_CHUNK;
        if (td_team(chunks > 1)) {
#pragma omp parallel for schedule(static)
            for (int ch = 0; ch < chunks; ++ch) law_chunk(w, law, p, m, ch);
        } else {
            for (int ch = 0; ch < chunks; ++ch) law_chunk(w, law, p, m, ch);
        }
        for (int k = 0; k < m; ++k) {
            td_contact *c = &w->contacts[w->scratch_index[k]];
            c->out = w->scratch_out[k];
            memcpy(c->history, w->scratch_history + (size_t)k * TD_HISTORY_MAX, sizeof c->history);
            if (jac) jac[w->scratch_index[k]] = w->scratch_jac[k];
        }
    }
}

/* Contact c's output (force, couple) onto bodies ba and bb (-1: not that side). */
static void contact_load_sides(td_world *w, const td_contact *c, int ba, int bb)
{
    body_apply_force(w, bb, c->out.force, c->point_b);
    body_apply_force(w, ba, v3_neg(c->out.force), c->point_a);
    /* a couple (rolling resistance) on b, its opposite on a */
    if (bb >= 0) w->load[bb].torque = v3_add(w->load[bb].torque, c->out.torque);
    if (ba >= 0) w->load[ba].torque = v3_sub(w->load[ba].torque, c->out.torque);
    if (bb >= 0) w->load[bb].contact_force = v3_add(w->load[bb].contact_force, c->out.force);
    if (ba >= 0) w->load[ba].contact_force = v3_sub(w->load[ba].contact_force, c->out.force);
}

/* Forces in key order: +F on b at point_b, -F on a at point_a (of the island being stepped). */
static void contact_apply_forces(td_world *w)
{
    for (int i = 0; i < w->contact_count; ++i) {
        const td_contact *c = &w->contacts[i];
        int ba = w->shapes[c->geo.shape_a].body, bb = w->shapes[c->geo.shape_b].body;
        if (!world_pair_in_island(w, ba, bb)) continue;
        contact_load_sides(w, c, world_body_takes_loads(w, ba) ? ba : -1, world_body_takes_loads(w, bb) ? bb : -1);
    }
}

/* The explicit step's law input of point i (independent of every other point). */
static void explicit_input(td_world *w, int i)
{
    td_contact *c = &w->contacts[i];
    int ba = w->shapes[c->geo.shape_a].body, bb = w->shapes[c->geo.shape_b].body;
    td_vec3 v_rel = v3_sub(body_point_velocity(w, bb, c->geo.point), body_point_velocity(w, ba, c->geo.point));
    c->point_a = c->point_b = c->geo.point;
    c->in.depth = c->geo.depth;
    c->in.normal = c->geo.normal;
    c->in.v_rel = v_rel;
    c->in.w_rel = v3_sub(w->state[bb].w, w->state[ba].w);
    c->in.i_eff = 0.0; /* no rolling dashpot between bodies */
    c->in.area = 0.0;  /* laws that need it take 2 pi R* d */
    c->in.depth_rate = -v3_dot(v_rel, c->geo.normal);
    c->in.dt = w->spec.dt;  /* m_eff and r_eff: contact_update */
    int share = 1;
    if (body_is_dynamic(w, ba) && w->body_points[ba] > share) share = w->body_points[ba];
    if (body_is_dynamic(w, bb) && w->body_points[bb] > share) share = w->body_points[bb];
    td_vec3 vt = v3_reject(v_rel, c->geo.normal);
    double vt_len = v3_len(vt);
    c->in.m_normal = point_mass(w, ba, bb, c->geo.point, c->geo.normal) / share;
    c->in.m_tangent = vt_len > 0.0 ? point_mass(w, ba, bb, c->geo.point, v3_scale(vt, 1.0 / vt_len)) / share : 0.0;
}

void contact_apply(td_world *w)
{
    int n = w->contact_count;
    if (n == 0) return;
    contact_reserve_scratch(w, n);

    /* points per dynamic body, for the rate-limited laws' share of the effective mass (a fixed
       body's points share nothing: the ground under one shoe is not busier for another shoe) */
    TD_RESERVE(w->body_points, w->body_points_capacity, w->body_count);
    memset(w->body_points, 0, (size_t)w->body_count * sizeof *w->body_points);
    for (int i = 0; i < n; ++i) {
        int ba = w->shapes[w->contacts[i].geo.shape_a].body, bb = w->shapes[w->contacts[i].geo.shape_b].body;
        if (body_is_dynamic(w, ba)) w->body_points[ba]++;
        if (body_is_dynamic(w, bb)) w->body_points[bb]++;
    }
    /* 1. inputs of every point (independent: on threads) */
    if (td_team(n >= TD_CONTACTS_PARALLEL_MIN)) {
#pragma omp parallel for schedule(static)
        for (int i = 0; i < n; ++i) explicit_input(w, i);
    } else {
        for (int i = 0; i < n; ++i) explicit_input(w, i);
    }
    /* 2. the laws, 3. the forces */
    contact_run_laws(w, NULL, NULL);
    contact_apply_forces(w);
    for (int i = 0; i < n; ++i) {
        int lim = (int)w->contacts[i].out.limited;
        w->contact_point_steps++;
        w->contact_limited_steps[0] += lim & 1;
        w->contact_limited_steps[1] += (lim >> 1) & 1;
    }
}

void contact_arm(const td_world *w, int i, td_vec3 *arm_a, td_vec3 *arm_b)
{
    const td_contact *c = &w->contacts[i];
    int ba = w->shapes[c->geo.shape_a].body, bb = w->shapes[c->geo.shape_b].body;
    *arm_a = ba >= 0 ? quat_rotate_inv(w->state[ba].q, v3_sub(c->geo.point, w->state[ba].x)) : c->geo.point;
    *arm_b = bb >= 0 ? quat_rotate_inv(w->state[bb].q, v3_sub(c->geo.point, w->state[bb].x)) : c->geo.point;
}

void contact_arms(const td_world *w, td_vec3 *arm_a, td_vec3 *arm_b)
{
    for (int i = 0; i < w->contact_count; ++i) contact_arm(w, i, &arm_a[i], &arm_b[i]);
}

/* The material point at body-frame arm r of body b (the ground: r is the world point). */
static td_vec3 contact_material_point(const td_world *w, int b, td_vec3 r)
{
    return b >= 0 ? v3_add(w->state[b].x, quat_rotate(w->state[b].q, r)) : r;
}

void contact_apply_trial(td_world *w, const td_vec3 *arm_a, const td_vec3 *arm_b, const double *history0, double dt,
                         td_contact_jacobian *jac)
{
    int n = w->contact_count;
    if (n == 0) return;
    contact_reserve_scratch(w, n);
    TD_RESERVE(w->trial_active, w->trial_active_capacity, n);
    for (int i = 0; i < n; ++i) {
        td_contact *c = &w->contacts[i];
        int ba = w->shapes[c->geo.shape_a].body, bb = w->shapes[c->geo.shape_b].body;
        if (!world_pair_in_island(w, ba, bb)) {  /* another island's: its state, out and history stay */
            w->trial_active[i] = false;
            continue;
        }
        memcpy(c->history, history0 + (size_t)i * TD_HISTORY_MAX, sizeof c->history);
        c->point_a = contact_material_point(w, ba, arm_a[i]);
        c->point_b = contact_material_point(w, bb, arm_b[i]);
        td_vec3 v_rel = v3_sub(body_point_velocity(w, bb, c->point_b), body_point_velocity(w, ba, c->point_a));
        c->in.depth = c->geo.depth - v3_dot(c->geo.normal, v3_sub(c->point_b, c->point_a));
        c->in.normal = c->geo.normal;
        c->in.v_rel = v_rel;
        c->in.w_rel = v3_sub(w->state[bb].w, w->state[ba].w);
        c->in.i_eff = 0.0;
        c->in.area = 0.0;
        c->in.depth_rate = -v3_dot(v_rel, c->geo.normal);
        c->in.dt = dt;  /* m_eff and r_eff: contact_update */
        c->in.m_normal = 0.0;  /* no rate limit: the implicit step carries the law as written */
        c->in.m_tangent = 0.0;
        /* a point that separated within the step pushes no more (and a law need not see d <= 0) */
        w->trial_active[i] = c->in.depth > 0.0;
        if (!w->trial_active[i]) {
            memset(&c->out, 0, sizeof c->out);
            if (jac) memset(&jac[i], 0, sizeof jac[i]);
        }
    }
    contact_run_laws(w, w->trial_active, jac);
    contact_apply_forces(w);
}

/* M into the 3x3 block (row block rb, column block cb) of a 12x12, scaled by s. */
static inline void put_block(double X[12][12], int rb, int cb, td_mat3 M, double s)
{
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) X[3 * rb + r][3 * cb + c] = s * M.m[r][c];
}

/* The chain rule of jacobian.h written out for a contact point (its dvec form built and copied
   eight-block derivatives per step, a tenth of the harvester's time):
     depth = d0 - n.(p_b - p_a), depth_rate = -n.v_rel, v_rel = v_pb - v_pa, so with
     A = -dF/ddepth n^T and B = dF/dv - dF/drate n^T, per side s (sign +1 for b, -1 for a):
       dF/dx_s = s A, dF/dtheta_s = -s (A [r_s]x + B [w_s]x [r_s]x), dF/dv_s = s B,
       dF/dw_s = -s B [r_s]x;
     the torque r_s x F with r_s turning with its body: [r_s]x dF, plus [F]x [r_s]x on theta_s;
     rows: -F and -(r_a x F) on a, F and r_b x F on b. */
void contact_pair_jacobian(const td_world *w, int i, const td_contact_jacobian *jac, td_pair_jacobian *J)
{
    const td_contact *c = &w->contacts[i];
    int ba = w->shapes[c->geo.shape_a].body, bb = w->shapes[c->geo.shape_b].body;
    td_kin ka = body_kin(w, ba), kb = body_kin(w, bb);
    td_vec3 n = c->geo.normal, F = c->out.force;
    td_mat3 A = m3_scale(m3_outer(jac->dF_ddepth, n), -1.0);
    td_mat3 B = m3_sub(jac->dF_dv, m3_outer(jac->dF_drate, n));
    td_mat3 S[2] = {m3_skew(v3_sub(c->point_a, ka.x)), m3_skew(v3_sub(c->point_b, kb.x))};
    td_mat3 Wk[2] = {m3_skew(ka.w), m3_skew(kb.w)};
    td_mat3 SF = m3_skew(F);
    /* dF over each side's four coordinate blocks, side b's sign (+1); side a's are negated */
    td_mat3 dth[2], dw[2];
    for (int sd = 0; sd < 2; ++sd) {
        dth[sd] = m3_add(m3_mul(A, S[sd]), m3_mul(B, m3_mul(Wk[sd], S[sd])));  /* -dF/dtheta_b-like */
        dw[sd] = m3_mul(B, S[sd]);
    }
    for (int sd = 0; sd < 2; ++sd) {
        double sg = sd == 1 ? 1.0 : -1.0;
        int col = 2 * sd;
        /* dF's blocks for side sd: x: sg A, theta: -sg dth, v: sg B, w: -sg dw */
        td_mat3 fx = m3_scale(A, sg), fth = m3_scale(dth[sd], -sg), fv = m3_scale(B, sg), fw = m3_scale(dw[sd], -sg);
        /* rows 0, 2: the forces on a and b */
        put_block(J->K, 0, col, fx, -1.0), put_block(J->K, 0, col + 1, fth, -1.0);
        put_block(J->D, 0, col, fv, -1.0), put_block(J->D, 0, col + 1, fw, -1.0);
        put_block(J->K, 2, col, fx, 1.0), put_block(J->K, 2, col + 1, fth, 1.0);
        put_block(J->D, 2, col, fv, 1.0), put_block(J->D, 2, col + 1, fw, 1.0);
        /* rows 1, 3: the torques r_a x F on a (negated) and r_b x F on b */
        for (int t = 0; t < 2; ++t) {
            double st = t == 1 ? 1.0 : -1.0;
            int row = 2 * t + 1;
            td_mat3 tth = m3_mul(S[t], fth);
            if (t == sd) tth = m3_add(tth, m3_mul(SF, S[t]));
            put_block(J->K, row, col, m3_mul(S[t], fx), st), put_block(J->K, row, col + 1, tth, st);
            put_block(J->D, row, col, m3_mul(S[t], fv), st), put_block(J->D, row, col + 1, m3_mul(S[t], fw), st);
        }
    }
}

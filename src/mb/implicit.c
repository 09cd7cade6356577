/* src/mb/implicit.c: variable-step BDF2 with Newton iterations for bodies and force elements
 * (implicit.h; docs/integrator.md).
 *
 * Unknowns: V = (v, w) of every dynamic body at t_{n+1} (6 per body, world axes). With
 * omega = h / h_prev, rho = omega^2 / (1 + 2 omega) and hb = h (1 + omega) / (1 + 2 omega), BDF2 reads
 *     y_{n+1} = yhat + hb y'_{n+1},   yhat = y_n + rho (y_n - y_{n-1})
 * for positions (y' = v; rotations as world rotation vectors: q_{n+1} = exp(phihat + hb w) q_n,
 * phihat = rho log(q_n q_{n-1}^-1)) and momenta (y' = force; the angular momentum L = I_w w, so a
 * free body keeps |L| and the gyroscopic term needs no special treatment). The first substep
 * (no history) is backward Euler (rho = 0, hb = h). The residual per body
 *     R_lin = m (v - vhat) - hb F(x(V), V),   R_ang = I_w w - Lhat - hb T(x(V), V)
 * and its Jacobian  A = M' - hb dF/dV - hb^2 dF/dx  (M' adds hb (I_w [w]x - [I_w w]x), the turning
 * of I_w) are assembled from every element's and contact point's 12x12 pair Jacobian; Newton
 * stops when its last correction is below the tolerance, takes that correction and evaluates the
 * loads once more there, so loads, element reports and contact histories are those of the
 * accepted state. The Jacobian is refreshed when a correction shrinks by less than half
 * (modified Newton); a refresh recomputes the contact points' pair Jacobians and takes the force
 * elements' from an earlier one for up to IMPLICIT_ELEMENT_JAC_REUSE assemblies.
 *
 * Contacts: the set collide found at the substep's start; within the substep each point rides on
 * its two bodies (contact.h). After a converged substep collide runs at the new state; a point
 * that was not there before and is deeper than event_depth (and than its pair's points were) means
 * a contact began inside the substep, which is then redone at half the size. That collide is the
 * next substep's, so an accepted substep costs one collision pass.
 *
 * Local error control (error_tolerance > 0): a converged substep is also compared with the
 * trapezoid over it (substep_error) and redone at half the size when they differ by more than the
 * tolerance (before the collision pass, which a rejected substep then skips); substeps grow back
 * only where the error is well below it, and a step starts at the level the last one ended with
 * (docs/integrator.md).
 *
 * Islands: each step the moving bodies are split into islands (joined by elements, contacts and
 * nearness: islands_make), each stepped apart by everything above with the world's stages masked
 * to its bodies (world->island_mask), so that bodies nothing joins do not share a substep schedule
 * or a Newton test; a contact begun between two islands inside the step merges them and redoes
 * their step (islands_merge). One island is the world stepped as before islands existed.
 *
 * Determinism: the pair Jacobians are computed on threads into their own slots and added into the
 * matrix serially in element and contact order, and KLU is serial, so 1 and 2 threads give the
 * same bytes (the contact laws' chunks on threads are pure per point); islands run in order.
 */
#include "implicit.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "body.h"
#include "contact.h"
#include "dem/dem.h"
#include "element_world.h"
#include "core/state_io.h"
#include "linsolve.h"
#include "shape.h"
#include "terrain/soil.h"  /* the soil hooks in evaluate() and at acceptance */

enum { IMPLICIT_LEVELS = 24 };  /* substep positions are counted in units of dt / 2^IMPLICIT_LEVELS */

/* The continuum soil's loads on one body, linearised about its last evaluation (soil_update
   "converged"): evaluating the soil costs more than the rest of a miner's iteration together
   (its footprints over ~6500 nodes, ~60 % of the run), while its loads change smoothly with the
   few-um moves of Newton's corrections, so the iterations run on this and the soil is evaluated
   again only where they have converged on it. */
typedef struct soil_lin {
    td_vec3 force, torque;      /* N, N*m  the soil's loads at the last evaluation */
    td_vec3 x, v, w;            /* the body's state there */
    td_quat q;
    double K[6][6], D[6][6];    /* d(force, torque) / d(x, theta) and / d(v, w), from the last
                                   evaluation that made Jacobians (the factorisation's) */
    bool has_load, has_jac;     /* loads at the last evaluation, a Jacobian at the last one with
                                   them: else the linearisation is zero */
} soil_lin;
/* from this many pair Jacobians to compute they go on threads. With the elements' taken from an
   earlier assembly (IMPLICIT_ELEMENT_JAC_REUSE) and the contacts' written out, a vehicle's are
   ~0.3 us each, and on two threads the stage took twice as long as on one (harvester v10 1.08 ->
   2.32 s, g5 0.95 -> 1.70 s: the second core first fetches the contacts and states the first one
   wrote), so a vehicle's stay on one */
enum { IMPLICIT_PARALLEL_PAIRS = 512 };
/* An assembly takes the force elements' pair Jacobians from an earlier one for up to this many
   assemblies. A Jacobian only steers Newton (its solution is the residual's), and an element's
   changes slowly with the bodies' turning, while the contacts' switch; on a track the elements'
   terms are also small against the mass matrix at a vehicle's step (a bushing's k hb^2 / m and
   c hb / m ~ 0.01-0.03; bending ~0.5 on a weeder shoe), so Newton's iterations hardly change
   (harvester v10's first 2.7 s: +0.1 %, weeder g5's first 3 s: +0.01 %) while the assembly costs
   half (docs/integrator.md, session 12). A failed substep takes them afresh. (Also afresh at a
   substep's second refresh, as a guard: no fewer iterations anywhere, and the harvester's Jacobian
   stage 1.55 -> 2.28 s, so not taken.) */
enum { IMPLICIT_ELEMENT_JAC_REUSE = 16 };
/* from this level down a substep may also grow where its error estimate is within this many Newton
   tolerances (implicit_step) */
enum { IMPLICIT_NOISE_LEVEL = 6 };
static const double IMPLICIT_NOISE_FLOOR = 3.0;

/* What every island indexes by world body, element or contact: one copy for all islands, since
   each body, element and contact point belongs to one island, which alone writes its entries (the
   islands run one after another). An island of ten bodies in a world of a thousand so holds ten
   bodies' worth of arrays, not a thousand's. */
typedef struct im_shared {
    td_body_state *start;       /* per body: the state at its island's substep start (t_n) */
    td_body_state *prev;        /* per body: the state at t_{n-1} (BDF2 history) */
    soil_lin *soil_lin;         /* per body (with a terrain, whose world is one island) */
    double *elem_state0;        /* per element: its state at its island's substep start */
    int elem_capacity;
    double *hist0;              /* per contact: its history at its island's substep start */
    td_vec3 *arm_a, *arm_b;     /* per contact: its arms in body frames there */
    td_contact_jacobian *cjac;  /* per contact */
    td_pair_jacobian *pairs;    /* per element, then per contact: the last assembly's pair Jacobians
                                   (an element's kept for later assemblies of its island) */
    bool *pair_used;            /* which of them apply (a dynamic side, an active point) */
    int pair_capacity;
    int contact_capacity;
} im_shared;

/* Element e's saved state in a world-sized buffer of TD_ELEMENT_STATE_MAX doubles per element. */
static double *elem_slot(double *buf, int e) { return buf + (size_t)e * TD_ELEMENT_STATE_MAX; }

/* One island's integrator: the bodies that elements, contacts or nearness join (its members:
   dynamic and prescribed), stepped with their own substeps, Newton test and error control. A
   vehicle is one island; a world with one island is stepped exactly as before islands existed. */
typedef struct im_island im_island;
struct im_island {
    int nd;                     /* dynamic bodies = 6x6 diagonal blocks */
    int32_t *members;           /* its bodies (dynamic and prescribed), ascending; NULL: every body */
    int member_count;
    int32_t *block_of;          /* per body: its block, or -1 */
    int32_t *body_of;           /* per block: its body */
    double *r_gyr;              /* per block: radius of gyration (m), for the angular tolerance */

    im_shared *sc;              /* the world-sized arrays, td_implicit's (each body, element and
                                   contact is one island's, so the islands share them) */
    double h_prev;              /* s  the last accepted substep; 0: no history (backward Euler) */
    int64_t history_step;       /* world->step at which start/prev/contacts are this world's */
    bool has_history;

    const td_vec3 *ext_force, *ext_torque;  /* per body: loads held over the step (DEM grains; td_implicit's) */
    td_body_load *fixed_share;  /* per fixed body (td_implicit's fixed list): this island's loads on it
                                   at its accepted state, when there are several islands */
    bool has_soil_base;         /* soil_lin holds an evaluation */

    td_vec3 *xhat, *phihat, *vhat, *Lhat;  /* per block */
    /* the rates: per block, the force over the mass and the torque at the last accepted state
       (from the BDF2 relation, so no extra evaluation), at the one before it (acc_m1, tq_m1), and
       this substep's; whether the last ones, and the ones before, belong to the substep's start
       and to the substep before it. The error control and the first iterate use them; the level
       the next step starts at */
    td_vec3 *acc0, *tq0, *acc1, *tq1, *acc_m1, *tq_m1;
    bool has_rates, has_rates_m1;
    int level_carry;
    double hb;                  /* s  the last substep's hb */
    /* the first substep of an island made of islands whose last substeps differed: each block
       goes on with its own BDF2 history (hp, its last substep), so its own omega, rho and hb */
    bool mixed_history;
    double *hp;                 /* per block: s  its last substep (when mixed_history) */
    /* the history as the step began, for an island merged inside the step (islands_merge) */
    struct {
        double h_prev;
        int64_t history_step;
        bool has_history, has_rates, has_rates_m1, mixed_history;
        int level_carry;
        double *hp;                             /* per block */
        td_vec3 *acc0, *tq0, *acc_m1, *tq_m1;  /* per block */
    } snap;
    double *hbk;                /* per block: s  this substep's hb */
    double *V, *dV;             /* 6 nd */

    /* block pattern, columns in order, rows sorted in each column; sticky, but rebuilt without
       the blocks long unneeded (pattern_update) */
    int32_t *col_start;         /* nd + 1 */
    int32_t *blk_row;
    int64_t *blk_used;          /* per block: the pattern_clock it was last needed at */
    int blk_count, blk_capacity;
    int64_t pattern_clock;      /* substeps solved (pattern_update calls) */
    int32_t *need;              /* scratch: (row, col) block pairs wanted this substep */
    int need_count, need_capacity;
    int *Ap, *Ai;
    double *Ax;
    int nnz;
    bool is_analysed;
    td_linsolve *ls;
    /* planar cases solve for v_x, v_z and w_y only (3 of each block's 6): the locked rows and
       columns are the identity with zero couplings, so dropping them is the same system, and KLU
       then factors a quarter of the entries instead of carrying the locked ones' structural
       zeros through its ordering and fill. R*: that reduced CSC, gathered from Ax. */
    bool planar;
    int n_solve;                /* unknowns KLU sees: 6 nd, or 3 nd when planar */
    int *Rp, *Ri;
    int32_t *Rsrc;              /* per reduced entry: its position in Ax */
    double *Rx, *Rb;
    int rnnz;
    bool has_factor;            /* the last factorisation may serve the next substep (modified Newton) */
    bool has_element_jac;       /* pairs[0, element_count) hold element Jacobians that may serve again */
    int element_jac_age;        /* assemblies since they were computed */
    double factor_hb;           /* s  the hb it was assembled with */

    td_implicit_stats stats;
};

typedef struct body_key {
    double x;    /* m  the grown AABB's low x */
    int32_t body;
} body_key;

/* The integrator: the world's islands, made anew at every step from what joins the bodies
   (implicit_step), each stepped apart. What all islands share lives here. */
struct td_implicit {
    im_island **islands;        /* ordered by their first member */
    int island_count, island_capacity;
    int32_t *island_of;         /* per body: its island (-1: fixed, or no island yet) */
    uint8_t *mask;              /* per body: in the island being stepped (world->island_mask) */
    int32_t *parent;            /* per body: union-find over the moving bodies (-1: fixed) */
    int32_t *order, *members;   /* per body: scratch */
    td_vec3 *lo, *hi;           /* per body: its AABB grown by twice its reach (join_near) */
    double *reach;              /* per body: m  what it may travel in a step, doubled */
    body_key *keys;             /* per body: scratch for the sweep */
    td_vec3 *ext_force, *ext_torque;  /* per body: loads held over the step (DEM grains) */
    td_body_load *load0;        /* per body: scratch for the grains' share of the loads */
    int32_t *fixed_list;        /* the fixed bodies */
    int fixed_count;
    td_body_state *state0;      /* per body: the state at the step's start (an island redone) */
    td_body_state *prev0;       /* per body: its BDF2 history there */
    double *elem_state0;        /* per element: its state at the step's start */
    td_contact *contacts0;      /* the contact set at the step's start */
    int contacts0_count, contacts0_capacity;
    bool *done;                 /* per island: stepped this step */
    int done_capacity;
    bool *merge;                /* per island: scratch, merged with the island just stepped */
    int merge_capacity;
    td_vec3 *v0, *w0;           /* per body: velocities at the step's start (sensor accelerations) */
    int64_t history_step;       /* world->step at which the contact set is this world's */
    bool has_history;
    td_implicit_stats retired;  /* the totals of islands that were dissolved */
    im_shared sc;               /* the islands' world-sized arrays */
    int elements_join_all;      /* -1: not known yet; 1: the elements alone join every moving body */
};

/* ---- setup ----------------------------------------------------------------------------------- */

/* members: the island's bodies ascending (NULL: every body of the world) */
static im_island *island_create(const td_world *w, const int32_t *members, int member_count, im_shared *sc,
                                const td_vec3 *ext_force, const td_vec3 *ext_torque, int fixed_count)
{
    im_island *im = td_calloc(1, sizeof *im);
    int n = w->body_count;
    if (members) {
        im->members = td_alloc((size_t)(member_count > 0 ? member_count : 1) * sizeof *im->members);
        memcpy(im->members, members, (size_t)member_count * sizeof *members);
        im->member_count = member_count;
    }
    int most = members ? member_count : n;  /* blocks at most */
    im->block_of = td_alloc((size_t)(n > 0 ? n : 1) * sizeof *im->block_of);
    im->body_of = td_alloc((size_t)(most > 0 ? most : 1) * sizeof *im->body_of);
    im->r_gyr = td_alloc((size_t)(most > 0 ? most : 1) * sizeof *im->r_gyr);
    for (int i = 0; i < n; ++i) im->block_of[i] = -1;
    for (int m = 0; m < (members ? member_count : n); ++m) {
        int i = members ? members[m] : m;
        if (w->bodies[i].kind != TD_BODY_DYNAMIC) continue;
        const td_body *b = &w->bodies[i];
        im->body_of[im->nd] = i;
        double tr = b->inertia.m[0][0] + b->inertia.m[1][1] + b->inertia.m[2][2];
        im->r_gyr[im->nd] = sqrt(td_fmax(tr, 1e-300) / (3.0 * b->mass));
        im->block_of[i] = im->nd++;
    }
    size_t nd = (size_t)(im->nd > 0 ? im->nd : 1);
    im->sc = sc;
    im->ext_force = ext_force;
    im->ext_torque = ext_torque;
    im->fixed_share = td_calloc((size_t)(fixed_count > 0 ? fixed_count : 1), sizeof *im->fixed_share);
    im->xhat = td_alloc(nd * sizeof *im->xhat);
    im->phihat = td_alloc(nd * sizeof *im->phihat);
    im->vhat = td_alloc(nd * sizeof *im->vhat);
    im->Lhat = td_alloc(nd * sizeof *im->Lhat);
    im->acc0 = td_calloc(nd, sizeof *im->acc0);
    im->tq0 = td_calloc(nd, sizeof *im->tq0);
    im->acc1 = td_calloc(nd, sizeof *im->acc1);
    im->tq1 = td_calloc(nd, sizeof *im->tq1);
    im->acc_m1 = td_calloc(nd, sizeof *im->acc_m1);
    im->tq_m1 = td_calloc(nd, sizeof *im->tq_m1);
    im->hp = td_calloc(nd, sizeof *im->hp);
    im->snap.hp = td_alloc(nd * sizeof *im->snap.hp);
    im->snap.acc0 = td_alloc(nd * sizeof *im->snap.acc0);
    im->snap.tq0 = td_alloc(nd * sizeof *im->snap.tq0);
    im->snap.acc_m1 = td_alloc(nd * sizeof *im->snap.acc_m1);
    im->snap.tq_m1 = td_alloc(nd * sizeof *im->snap.tq_m1);
    im->hbk = td_alloc(nd * sizeof *im->hbk);
    im->V = td_alloc(6 * nd * sizeof *im->V);
    im->dV = td_alloc(6 * nd * sizeof *im->dV);
    im->col_start = td_calloc(nd + 1, sizeof *im->col_start);
    im->ls = linsolve_create();
    im->planar = w->spec.planar == TD_PLANAR_XZ;
    im->n_solve = (im->planar ? 3 : 6) * im->nd;
    if (im->planar) im->Rb = td_alloc((size_t)(im->n_solve > 0 ? im->n_solve : 1) * sizeof *im->Rb);
    return im;
}

static void island_destroy(im_island *im)
{
    if (!im) return;
    td_free(im->members);
    td_free(im->fixed_share);
    td_free(im->block_of);
    td_free(im->body_of);
    td_free(im->r_gyr);
    td_free(im->xhat);
    td_free(im->phihat);
    td_free(im->vhat);
    td_free(im->Lhat);
    td_free(im->acc0);
    td_free(im->tq0);
    td_free(im->acc1);
    td_free(im->tq1);
    td_free(im->acc_m1);
    td_free(im->tq_m1);
    td_free(im->hp);
    td_free(im->snap.hp);
    td_free(im->snap.acc0);
    td_free(im->snap.tq0);
    td_free(im->snap.acc_m1);
    td_free(im->snap.tq_m1);
    td_free(im->hbk);
    td_free(im->V);
    td_free(im->dV);
    td_free(im->col_start);
    td_free(im->blk_row);
    td_free(im->blk_used);
    td_free(im->need);
    td_free(im->Ap);
    td_free(im->Ai);
    td_free(im->Ax);
    td_free(im->Rp);
    td_free(im->Ri);
    td_free(im->Rsrc);
    td_free(im->Rx);
    td_free(im->Rb);
    linsolve_destroy(im->ls);
    td_free(im);
}

static td_implicit_stats island_stats(const im_island *im)
{
    td_implicit_stats s = im->stats;
    s.analyses = linsolve_stats(im->ls).analyses;
    return s;
}

/* ---- block pattern ----------------------------------------------------------------------------- */

static void need_pair(im_island *im, int r, int c)
{
    if (r < 0 || c < 0) return;
    TD_RESERVE(im->need, im->need_capacity, 2 * (im->need_count + 1));
    im->need[2 * im->need_count] = r;
    im->need[2 * im->need_count + 1] = c;
    im->need_count++;
}

/* Position of block (r, c) among column c's blocks, or -1. */
static int block_find(const im_island *im, int r, int c)
{
    int lo = im->col_start[c], hi = im->col_start[c + 1] - 1;
    while (lo <= hi) {
        int mid = (lo + hi) / 2;
        if (im->blk_row[mid] == r) return mid;
        if (im->blk_row[mid] < r) lo = mid + 1;
        else hi = mid - 1;
    }
    return -1;
}

static void pattern_scalar(im_island *im);

/* Pattern blocks not needed for this many substeps are dropped when they are most of the pattern. */
enum { PATTERN_AGE = 512, PATTERN_CHECK_EVERY = 64 };

typedef struct pattern_entry {
    int32_t row, col;
    int64_t used;
} pattern_entry;

static int entry_cmp(const void *a, const void *b)
{
    const pattern_entry *x = a, *y = b;
    if (x->col != y->col) return x->col < y->col ? -1 : 1;
    if (x->row != y->row) return x->row < y->row ? -1 : 1;
    return x->used > y->used ? -1 : (x->used < y->used);  /* the latest use first: duplicates keep it */
}

/* Makes the pattern hold every needed block. The pattern is sticky, so that a contact that comes
   back finds its block and the ordering (klu_analyze) is redone only when the pattern grows; but
   not for ever: over the miner's 4 s every shoe meets every wheel of its track, and the pattern
   grew from 400 to 1200 blocks while a substep needs ~400, which doubled a factorisation's cost
   (KLU factors the pattern's explicit zeros too). So each block remembers the substep it was last
   needed at, and when more than half of the pattern has not been needed for PATTERN_AGE substeps
   it is rebuilt from the blocks needed since. */
static void pattern_update(im_island *im)
{
    const int64_t clock = ++im->pattern_clock;
    int missing = 0;
    for (int k = 0; k < im->need_count; ++k) {
        int pos = im->is_analysed ? block_find(im, im->need[2 * k], im->need[2 * k + 1]) : -1;
        if (pos < 0) ++missing;
        else im->blk_used[pos] = clock;
    }
    bool shrink = false;
    if (missing == 0 && im->is_analysed) {
        if (clock % PATTERN_CHECK_EVERY != 0) return;
        int stale = 0;
        for (int k = 0; k < im->blk_count; ++k) stale += clock - im->blk_used[k] > PATTERN_AGE;
        if (2 * stale <= im->blk_count) return;
        shrink = true;
        im->stats.pattern_shrinks++;
    }
    /* kept blocks plus the needed ones plus the diagonal, sorted by (column, row), duplicates dropped */
    int total = im->blk_count + im->need_count + im->nd;
    pattern_entry *all = td_alloc((size_t)(total > 0 ? total : 1) * sizeof *all);
    int m = 0;
    for (int c = 0; c < im->nd; ++c)
        for (int k = im->col_start[c]; k < im->col_start[c + 1]; ++k)
            if (!shrink || clock - im->blk_used[k] <= PATTERN_AGE) all[m++] = (pattern_entry){im->blk_row[k], c, im->blk_used[k]};
    for (int k = 0; k < im->need_count; ++k) all[m++] = (pattern_entry){im->need[2 * k], im->need[2 * k + 1], clock};
    for (int c = 0; c < im->nd; ++c) all[m++] = (pattern_entry){c, c, clock};
    qsort(all, (size_t)m, sizeof *all, entry_cmp);
    if (m > im->blk_capacity) {
        im->blk_capacity = td_grow_capacity(im->blk_capacity, m);
        im->blk_row = td_realloc(im->blk_row, (size_t)im->blk_capacity * sizeof *im->blk_row);
        im->blk_used = td_realloc(im->blk_used, (size_t)im->blk_capacity * sizeof *im->blk_used);
    }
    int u = 0;
    for (int c = 0; c <= im->nd; ++c) im->col_start[c] = 0;
    for (int k = 0; k < m; ++k) {
        if (k > 0 && all[k].row == all[k - 1].row && all[k].col == all[k - 1].col) continue;
        im->blk_row[u] = all[k].row;
        im->blk_used[u++] = all[k].used;
        im->col_start[all[k].col + 1]++;
    }
    for (int c = 0; c < im->nd; ++c) im->col_start[c + 1] += im->col_start[c];
    im->blk_count = u;
    td_free(all);
    pattern_scalar(im);
}

/* The scalar CSC of the block pattern: column 6c + j lists the 6 rows of each block of block column c. */
static void pattern_scalar(im_island *im)
{
    int u = im->blk_count;
    int n = 6 * im->nd;
    im->nnz = 36 * u;
    im->has_factor = false;
    im->Ap = td_realloc(im->Ap, (size_t)(n + 1) * sizeof *im->Ap);
    im->Ai = td_realloc(im->Ai, (size_t)im->nnz * sizeof *im->Ai);
    im->Ax = td_realloc(im->Ax, (size_t)im->nnz * sizeof *im->Ax);
    int p = 0;
    for (int c = 0; c < im->nd; ++c)
        for (int j = 0; j < 6; ++j) {
            im->Ap[6 * c + j] = p;
            for (int k = im->col_start[c]; k < im->col_start[c + 1]; ++k)
                for (int i = 0; i < 6; ++i) im->Ai[p++] = 6 * im->blk_row[k] + i;
        }
    im->Ap[n] = p;
    im->is_analysed = false;
    if (!im->planar) return;
    /* the free unknowns of each block, in the order of the block's rows */
    static const int free_dof[3] = {0, 2, 4};
    im->rnnz = 9 * u;
    im->Rp = td_realloc(im->Rp, (size_t)(im->n_solve + 1) * sizeof *im->Rp);
    im->Ri = td_realloc(im->Ri, (size_t)im->rnnz * sizeof *im->Ri);
    im->Rsrc = td_realloc(im->Rsrc, (size_t)im->rnnz * sizeof *im->Rsrc);
    im->Rx = td_realloc(im->Rx, (size_t)im->rnnz * sizeof *im->Rx);
    int q = 0;
    for (int c = 0; c < im->nd; ++c) {
        int per_col = im->col_start[c + 1] - im->col_start[c];
        for (int jj = 0; jj < 3; ++jj) {
            int j = free_dof[jj];
            im->Rp[3 * c + jj] = q;
            for (int k = im->col_start[c]; k < im->col_start[c + 1]; ++k)
                for (int ii = 0; ii < 3; ++ii) {
                    int i = free_dof[ii];
                    im->Ri[q] = 3 * im->blk_row[k] + ii;
                    /* add_block's layout: block column c, scalar column j, the block's place, row i */
                    im->Rsrc[q++] = 36 * im->col_start[c] + 6 * per_col * j + 6 * (k - im->col_start[c]) + i;
                }
        }
    }
    im->Rp[im->n_solve] = q;
}

/* The values KLU factors: Ax itself, or its free part when planar. */
static const double *solve_values(im_island *im)
{
    if (!im->planar) return im->Ax;
    for (int q = 0; q < im->rnnz; ++q) im->Rx[q] = im->Ax[im->Rsrc[q]];
    return im->Rx;
}

/* A dV = -R: dV holds -R on entry (the locked entries 0), the correction on return. */
static td_status solve_correction(im_island *im, td_error *err)
{
    if (!im->planar) return linsolve_solve(im->ls, im->dV, err);
    for (int k = 0; k < im->nd; ++k)
        im->Rb[3 * k] = im->dV[6 * k], im->Rb[3 * k + 1] = im->dV[6 * k + 2], im->Rb[3 * k + 2] = im->dV[6 * k + 4];
    if (linsolve_solve(im->ls, im->Rb, err) != TD_OK) return err->status;
    for (int k = 0; k < im->nd; ++k) {
        double *d = im->dV + 6 * k;
        d[0] = im->Rb[3 * k], d[1] = 0.0, d[2] = im->Rb[3 * k + 1], d[3] = 0.0, d[4] = im->Rb[3 * k + 2], d[5] = 0.0;
    }
    return TD_OK;
}

/* A[6r + i][6c + j] += s * M[i][j] for a 6x6 block M given as rows of a 12-wide array */
static void add_block(im_island *im, int r, int c, const double (*M)[12], int r0, int c0, double s)
{
    int k = block_find(im, r, c);
    TD_ASSERT(k >= 0);
    int pos = k - im->col_start[c];                   /* the block's place within its column */
    int per_col = im->col_start[c + 1] - im->col_start[c];
    for (int j = 0; j < 6; ++j) {
        double *col = im->Ax + (size_t)(36 * im->col_start[c] + 6 * per_col * j + 6 * pos);
        for (int i = 0; i < 6; ++i) col[i] += s * M[r0 + i][c0 + j];
    }
}

/* The pair Jacobian J of bodies a, b into A: -(hb D + hb^2 K) on the dynamic sides, both in one
   pass; planar, only the free unknowns' entries (v_x, v_z, w_y: the reduced system reads no other,
   and the assembly zeroes them all first). */
static void add_pair_jacobian(im_island *im, int a, int b, const td_pair_jacobian *J)
{
    static const int all[6] = {0, 1, 2, 3, 4, 5}, free_dof[3] = {0, 2, 4};
    const int *dof = im->planar ? free_dof : all, nf = im->planar ? 3 : 6;
    int blk[2] = {a >= 0 ? im->block_of[a] : -1, b >= 0 ? im->block_of[b] : -1};
    for (int rs = 0; rs < 2; ++rs)
        for (int cs = 0; cs < 2; ++cs) {
            if (blk[rs] < 0 || blk[cs] < 0) continue;
            int r = blk[rs], c = blk[cs], k = block_find(im, r, c);
            /* row r's equation carries its hb, column c's position moves by its hb */
            const double sd = -im->hbk[r], sk = -im->hbk[r] * im->hbk[c];
            TD_ASSERT(k >= 0);
            int pos = k - im->col_start[c], per_col = im->col_start[c + 1] - im->col_start[c];
            for (int jj = 0; jj < nf; ++jj) {
                int j = dof[jj];
                double *col = im->Ax + (size_t)(36 * im->col_start[c] + 6 * per_col * j + 6 * pos);
                for (int ii = 0; ii < nf; ++ii) {
                    int i = dof[ii];
                    col[i] += sd * J->D[6 * rs + i][6 * cs + j] + sk * J->K[6 * rs + i][6 * cs + j];
                }
            }
        }
}

/* ---- one substep ------------------------------------------------------------------------------- */

/* world rotation vector of the unit quaternion q (angle in [0, pi]) */
static td_vec3 quat_log_vec(td_quat q)
{
    if (q.w < 0.0) q = quat(-q.w, -q.x, -q.y, -q.z);
    double s = sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
    if (s < 1e-300) return v3(2.0 * q.x, 2.0 * q.y, 2.0 * q.z);
    double angle = 2.0 * atan2(s, q.w);
    return v3_scale(v3(q.x, q.y, q.z), angle / s);
}

static td_mat3 world_inertia(const td_body *b, td_quat q)
{
    td_mat3 R = quat_to_mat3(q);
    return m3_mul(m3_mul(R, b->inertia), m3_transpose(R));
}

/* The angular momentum I_w w = R (I (R^T w)): a third of the arithmetic of forming I_w first. */
static td_vec3 world_momentum(const td_body *b, td_quat q, td_vec3 w)
{
    return quat_rotate(q, m3_mul_v(b->inertia, quat_rotate_inv(q, w)));
}

/* The trial state of every dynamic body from V. */
static void set_trial_state(td_world *w, im_island *im, bool planar)
{
    for (int k = 0; k < im->nd; ++k) {
        int i = im->body_of[k];
        td_body_state *s = &w->state[i];
        const double *V = im->V + 6 * k;
        s->v = v3(V[0], V[1], V[2]);
        s->w = v3(V[3], V[4], V[5]);
        if (planar) s->v.y = 0.0, s->w.x = 0.0, s->w.z = 0.0;
        s->x = v3_madd(im->xhat[k], s->v, im->hbk[k]);
        s->q = quat_exp_mul(v3_madd(im->phihat[k], s->w, im->hbk[k]), im->sc->start[i].q);
    }
}

/* The soil evaluated at the trial state, kept as the base of its linearisation (soil_lin). */
static void soil_full(td_world *w, im_island *im, double h, bool want_jac)
{
    td_soil *soil = w->terrain;
    soil_evaluate(soil, w, h, want_jac);
    im->stats.soil_evaluations++;
    for (int k = 0; k < soil_load_count(soil); ++k) {
        td_vec3 f, t;
        int i = soil_load(soil, k, &f, &t);
        soil_lin *l = &im->sc->soil_lin[i];
        const td_body_state *s = &w->state[i];
        l->force = f, l->torque = t;
        l->x = s->x, l->v = s->v, l->w = s->w, l->q = s->q;
        l->has_load = !(f.x == 0.0 && f.y == 0.0 && f.z == 0.0 && t.x == 0.0 && t.y == 0.0 && t.z == 0.0);
        if (want_jac) l->has_jac = false;
    }
    if (want_jac)
        for (int k = 0; k < soil_jacobian_count(soil); ++k) {
            const td_pair_jacobian *J = soil_jacobian(soil, k);
            soil_lin *l = &im->sc->soil_lin[soil_jacobian_body(soil, k)];
            for (int r = 0; r < 6; ++r)
                for (int c = 0; c < 6; ++c) l->K[r][c] = J->K[r][c], l->D[r][c] = J->D[r][c];
            l->has_jac = true;
        }
    im->has_soil_base = true;
}

/* The soil's loads at the trial state from its linearisation about the last evaluation. */
static void soil_linear(td_world *w, const im_island *im)
{
    for (int i = 0; i < w->body_count; ++i) {
        const soil_lin *l = &im->sc->soil_lin[i];
        if (!l->has_load && !l->has_jac) continue;
        const td_body_state *s = &w->state[i];
        double f[6] = {l->force.x, l->force.y, l->force.z, l->torque.x, l->torque.y, l->torque.z};
        if (l->has_jac) {
            td_vec3 dx = v3_sub(s->x, l->x), dth = quat_log_vec(quat_mul(s->q, quat_conj(l->q)));
            td_vec3 dv = v3_sub(s->v, l->v), dw = v3_sub(s->w, l->w);
            const double u[6] = {dx.x, dx.y, dx.z, dth.x, dth.y, dth.z}, ud[6] = {dv.x, dv.y, dv.z, dw.x, dw.y, dw.z};
            for (int r = 0; r < 6; ++r)
                for (int c = 0; c < 6; ++c) f[r] += l->K[r][c] * u[c] + l->D[r][c] * ud[c];
        }
        td_body_load *ld = &w->load[i];
        td_vec3 F = v3(f[0], f[1], f[2]);
        ld->force = v3_add(ld->force, F);
        ld->torque = v3_add(ld->torque, v3(f[3], f[4], f[5]));
        ld->contact_force = v3_add(ld->contact_force, F);
    }
}

/* Pair k's Jacobian (elements first, then contact points) into its slot, and whether it applies. */
static void pair_jacobian(const td_world *w, im_island *im, int k, double t1, double h)
{
    int ne = w->element_count;
    if (k < ne) {
        const td_element *el = &w->elements[k];
        int ba = el->a >= 0 ? im->block_of[el->a] : -1, bb = el->b >= 0 ? im->block_of[el->b] : -1;
        if (ba < 0 && bb < 0) {
            /* another island's (its kept Jacobian and flag stay), or none's */
            if (!im->members) im->sc->pair_used[k] = false;
            return;
        }
        im->sc->pair_used[k] = false;
        td_kin ka = body_kin(w, el->a), kb = body_kin(w, el->b);
        td_elements[el->kind].jacobian(el, &ka, &kb, t1, h, &im->sc->pairs[k]);
    } else {
        int i = k - ne;
        im->sc->pair_used[k] = false;
        if (!w->trial_active[i]) return;
        int ba = w->shapes[w->contacts[i].geo.shape_a].body, bb = w->shapes[w->contacts[i].geo.shape_b].body;
        if ((ba < 0 || im->block_of[ba] < 0) && (bb < 0 || im->block_of[bb] < 0)) return;
        contact_pair_jacobian(w, i, &im->sc->cjac[i], &im->sc->pairs[k]);
    }
    im->sc->pair_used[k] = true;
}

/* Loads at the trial state: gravity, contacts, elements, the soil (evaluated when soil_full_now,
   for a Jacobian or without a base yet, else linearised) and the held loads; with want_jac also
   the Jacobian A into im->Ax. Returns whether the soil's loads are a fresh evaluation (true
   without a soil). */
static bool evaluate(td_world *w, im_island *im, double t1, double h, bool want_jac, bool soil_full_now)
{
    bool soil_fresh = true;
    body_clear_loads(w);
    for (int e = 0; e < w->element_count; ++e)
        if (world_pair_in_island(w, w->elements[e].a, w->elements[e].b))  /* (substep_save saved only these) */
            memcpy(w->elements[e].state, elem_slot(im->sc->elem_state0, e), sizeof w->elements[e].state);
    double t0 = td_wall_time();
    contact_apply_trial(w, im->sc->arm_a, im->sc->arm_b, im->sc->hist0, h, want_jac ? im->sc->cjac : NULL);
    double t1w = td_wall_time();
    element_world_apply(w, t1, h);
    double t2w = td_wall_time();
    /* terrain hook: the soil's loads (and per-body Jacobians) at the trial state, from the soil
       state committed at the last accepted substep */
    if (w->terrain) {
        soil_fresh = soil_full_now || want_jac || !im->has_soil_base;
        if (soil_fresh) soil_full(w, im, h, want_jac);
        else soil_linear(w, im);
        w->profile.seconds[TD_STAGE_TERRAIN] += td_wall_time() - t2w;
        w->profile.calls[TD_STAGE_TERRAIN]++;
    }
    w->profile.seconds[TD_STAGE_CONTACTS] += t1w - t0;
    w->profile.seconds[TD_STAGE_ELEMENTS] += t2w - t1w;
    w->profile.calls[TD_STAGE_CONTACTS]++;
    w->profile.calls[TD_STAGE_ELEMENTS]++;
    for (int i = 0; i < w->body_count; ++i) {
        if (!world_body_in_island(w, i)) continue;
        w->load[i].force = v3_add(w->load[i].force, im->ext_force[i]);
        w->load[i].torque = v3_add(w->load[i].torque, im->ext_torque[i]);
    }
    if (!want_jac) return soil_fresh;
    double tj = td_wall_time();
    memset(im->Ax, 0, (size_t)im->nnz * sizeof *im->Ax);
    /* M': m I and I_w + hb (I_w [w]x - [I_w w]x) */
    for (int k = 0; k < im->nd; ++k) {
        const td_body *b = &w->bodies[im->body_of[k]];
        const td_body_state *s = &w->state[im->body_of[k]];
        td_mat3 Iw = world_inertia(b, s->q);
        td_mat3 Mr = m3_add(Iw, m3_scale(m3_sub(m3_mul(Iw, m3_skew(s->w)), m3_skew(m3_mul_v(Iw, s->w))), im->hbk[k]));
        double M[12][12];
        memset(M, 0, sizeof M);
        for (int i = 0; i < 3; ++i) {
            M[i][i] = b->mass;
            for (int j = 0; j < 3; ++j) M[3 + i][3 + j] = Mr.m[i][j];
        }
        add_block(im, k, k, (const double (*)[12])M, 0, 0, 1.0);
    }
    /* the pair Jacobians are independent given the state: computed on threads, each into its own
       slot, then added in element and contact order, so the sum is the same on any thread count */
    int ne = w->element_count, nc = w->contact_count, np = ne + nc;
    if (np > im->sc->pair_capacity) {
        im->sc->pairs = td_realloc(im->sc->pairs, (size_t)np * sizeof *im->sc->pairs);
        im->sc->pair_used = td_realloc(im->sc->pair_used, (size_t)np * sizeof *im->sc->pair_used);
        /* an element no island's blocks touch (between two bodies that do not move) never gets a
           flag from pair_jacobian: false from the start */
        size_t fresh = (size_t)(np - im->sc->pair_capacity);
        memset(im->sc->pair_used + im->sc->pair_capacity, 0, fresh * sizeof *im->sc->pair_used);
        im->sc->pair_capacity = np;
    }
    /* the elements' pair Jacobians from an earlier assembly while they are young enough */
    int k0 = im->has_element_jac && im->element_jac_age < IMPLICIT_ELEMENT_JAC_REUSE ? ne : 0;
    if (k0 == 0) im->has_element_jac = true, im->element_jac_age = 0;
    else im->element_jac_age++;
    if (td_team(np - k0 >= IMPLICIT_PARALLEL_PAIRS)) {
#pragma omp parallel for schedule(static)
        for (int k = k0; k < np; ++k) pair_jacobian(w, im, k, t1, h);
    } else {
        for (int k = k0; k < np; ++k) pair_jacobian(w, im, k, t1, h);
    }
    for (int k = 0; k < np; ++k) {
        if (!im->sc->pair_used[k]) continue;
        int a, b;
        if (k < ne) a = w->elements[k].a, b = w->elements[k].b;
        else {
            a = w->shapes[w->contacts[k - ne].geo.shape_a].body;
            b = w->shapes[w->contacts[k - ne].geo.shape_b].body;
        }
        add_pair_jacobian(im, a, b, &im->sc->pairs[k]);
    }
    /* terrain hook: each soil body's Jacobian, a pair with the fixed ground (diagonal blocks only) */
    if (w->terrain)
        for (int k = 0; k < soil_jacobian_count(w->terrain); ++k)
            add_pair_jacobian(im, soil_jacobian_body(w->terrain, k), -1, soil_jacobian(w->terrain, k));
    double dtj = td_wall_time() - tj;
    w->profile.seconds[TD_STAGE_JACOBIAN] += dtj;
    w->profile.calls[TD_STAGE_JACOBIAN]++;
    im->stats.jacobians++;
    return soil_fresh;
}

/* -R per block into dV (the right-hand side of A dV = -R). */
static void residual(const td_world *w, im_island *im, bool planar)
{
    for (int k = 0; k < im->nd; ++k) {
        int i = im->body_of[k];
        const td_body *b = &w->bodies[i];
        const td_body_state *s = &w->state[i];
        const td_body_load *l = &w->load[i];
        const double hb = im->hbk[k];
        td_vec3 rl = v3_sub(v3_scale(v3_sub(s->v, im->vhat[k]), b->mass), v3_scale(l->force, hb));
        td_vec3 L = world_momentum(b, s->q, s->w);
        td_vec3 ra = v3_sub(v3_sub(L, im->Lhat[k]), v3_scale(l->torque, hb));
        double *r = im->dV + 6 * k;
        r[0] = -rl.x, r[1] = -rl.y, r[2] = -rl.z;
        r[3] = -ra.x, r[4] = -ra.y, r[5] = -ra.z;
        if (planar) r[1] = 0.0, r[3] = 0.0, r[5] = 0.0;
    }
}

/* Saves what a redone substep must start from again: with several islands, only this island's
   bodies, elements and contacts (the others do not move in its substeps). */
static void substep_save(td_world *w, im_island *im)
{
    int ne = w->element_count, nc = w->contact_count;
    if (ne > im->sc->elem_capacity) {
        im->sc->elem_state0 = td_realloc(im->sc->elem_state0, (size_t)ne * TD_ELEMENT_STATE_MAX * sizeof(double));
        im->sc->elem_capacity = ne;
    }
    if (nc > im->sc->contact_capacity) {
        int cap = td_grow_capacity(im->sc->contact_capacity, nc);
        im->sc->hist0 = td_realloc(im->sc->hist0, (size_t)cap * TD_HISTORY_MAX * sizeof(double));
        im->sc->arm_a = td_realloc(im->sc->arm_a, (size_t)cap * sizeof *im->sc->arm_a);
        im->sc->arm_b = td_realloc(im->sc->arm_b, (size_t)cap * sizeof *im->sc->arm_b);
        im->sc->cjac = td_realloc(im->sc->cjac, (size_t)cap * sizeof *im->sc->cjac);
        im->sc->contact_capacity = cap;
    }
    if (!w->island_mask) {
        memcpy(im->sc->start, w->state, (size_t)w->body_count * sizeof *w->state);
        for (int e = 0; e < ne; ++e)
            memcpy(elem_slot(im->sc->elem_state0, e), w->elements[e].state, sizeof w->elements[e].state);
        for (int i = 0; i < nc; ++i)
            memcpy(im->sc->hist0 + (size_t)i * TD_HISTORY_MAX, w->contacts[i].history, sizeof w->contacts[i].history);
        contact_arms(w, im->sc->arm_a, im->sc->arm_b);
        return;
    }
    for (int k = 0; k < im->member_count; ++k) im->sc->start[im->members[k]] = w->state[im->members[k]];
    for (int e = 0; e < ne; ++e)
        if (world_pair_in_island(w, w->elements[e].a, w->elements[e].b))
            memcpy(elem_slot(im->sc->elem_state0, e), w->elements[e].state, sizeof w->elements[e].state);
    for (int i = 0; i < nc; ++i) {
        const td_contact *c = &w->contacts[i];
        int ba = w->shapes[c->geo.shape_a].body, bb = w->shapes[c->geo.shape_b].body;
        if (!world_pair_in_island(w, ba, bb)) continue;
        memcpy(im->sc->hist0 + (size_t)i * TD_HISTORY_MAX, c->history, sizeof c->history);
        contact_arm(w, i, &im->sc->arm_a[i], &im->sc->arm_b[i]);
    }
}

static void substep_restore(td_world *w, im_island *im)
{
    if (!w->island_mask) {
        memcpy(w->state, im->sc->start, (size_t)w->body_count * sizeof *w->state);
    } else {
        for (int k = 0; k < im->member_count; ++k) w->state[im->members[k]] = im->sc->start[im->members[k]];
    }
    for (int e = 0; e < w->element_count; ++e)
        if (world_pair_in_island(w, w->elements[e].a, w->elements[e].b))
            memcpy(w->elements[e].state, elem_slot(im->sc->elem_state0, e), sizeof w->elements[e].state);
    for (int i = 0; i < w->contact_count; ++i) {
        const td_contact *c = &w->contacts[i];
        int ba = w->shapes[c->geo.shape_a].body, bb = w->shapes[c->geo.shape_b].body;
        if (w->island_mask && !world_pair_in_island(w, ba, bb)) continue;
        memcpy(w->contacts[i].history, im->sc->hist0 + (size_t)i * TD_HISTORY_MAX, sizeof w->contacts[i].history);
    }
}

/* Newton over one substep [t, t + h] from the saved start. Returns TD_OK when converged (the
   world then holds the state at t + h), TD_ERR_RUNTIME otherwise (err says why, world unchanged
   beyond the saved start). */
static td_status substep_solve(td_world *w, im_island *im, double t, double h, td_error *err)
{
    const bool planar = im->planar;
    const td_implicit_spec *sp = &w->spec.implicit;
    double omega0 = im->h_prev > 0.0 ? h / im->h_prev : 0.0;
    double rho0 = omega0 * omega0 / (1.0 + 2.0 * omega0), hb = h * (1.0 + omega0) / (1.0 + 2.0 * omega0);
    im->hb = hb;
    /* predictors */
    for (int k = 0; k < im->nd; ++k) {
        int i = im->body_of[k];
        const td_body *b = &w->bodies[i];
        const td_body_state *s = &im->sc->start[i], *p = &im->sc->prev[i];
        /* each block's own history in the first substep of a merged island (mixed_history) */
        const double h_prev = im->mixed_history ? im->hp[k] : im->h_prev;
        double omega = omega0, rho = rho0;
        im->hbk[k] = hb;
        if (im->mixed_history) {
            omega = h_prev > 0.0 ? h / h_prev : 0.0;
            rho = omega * omega / (1.0 + 2.0 * omega);
            im->hbk[k] = h * (1.0 + omega) / (1.0 + 2.0 * omega);
        }
        bool hist = h_prev > 0.0;
        im->xhat[k] = hist ? v3_madd(s->x, v3_sub(s->x, p->x), rho) : s->x;
        im->phihat[k] = hist ? v3_scale(quat_log_vec(quat_mul(s->q, quat_conj(p->q))), rho) : v3_zero();
        im->vhat[k] = hist ? v3_madd(s->v, v3_sub(s->v, p->v), rho) : s->v;
        td_vec3 Ln = world_momentum(b, s->q, s->w);
        im->Lhat[k] = hist ? v3_madd(Ln, v3_sub(Ln, world_momentum(b, p->q, p->w)), rho) : Ln;
        /* the first iterate: Taylor from the start's rates, the acceleration's change taken from
           the substep before (second order: weeder g5 takes 18 % fewer iterations than with the
           velocities extrapolated linearly from the last two substeps, which is the fallback) */
        td_vec3 v0, w0;
        if (hist && im->has_rates) {
            td_vec3 a = im->acc0[k], T = im->tq0[k];
            if (im->has_rates_m1) {
                double c = 0.5 * h / h_prev;
                a = v3_madd(a, v3_sub(im->acc0[k], im->acc_m1[k]), c);
                T = v3_madd(T, v3_sub(im->tq0[k], im->tq_m1[k]), c);
            }
            v0 = v3_madd(s->v, a, h);
            w0 = quat_rotate(s->q, m3_mul_v(b->inv_inertia, quat_rotate_inv(s->q, v3_madd(Ln, T, h))));
        } else {
            v0 = hist ? v3_madd(s->v, v3_sub(s->v, p->v), omega) : s->v;
            w0 = hist ? v3_madd(s->w, v3_sub(s->w, p->w), omega) : s->w;
        }
        double *V = im->V + 6 * k;
        V[0] = v0.x, V[1] = v0.y, V[2] = v0.z, V[3] = w0.x, V[4] = w0.y, V[5] = w0.z;
    }
    /* prescribed bodies: their speed at t + h, moved by the mean of the speeds at t and t + h
       (the trapezoid: second order, as BDF2 is) */
    body_apply_motion(w, t + h);
    for (int i = 0; i < w->body_count; ++i)
        if (w->bodies[i].kind == TD_BODY_PRESCRIBED && world_body_in_island(w, i)) {
            td_vec3 v = v3_scale(v3_add(im->sc->start[i].v, w->state[i].v), 0.5);
            td_vec3 om = v3_scale(v3_add(im->sc->start[i].w, w->state[i].w), 0.5);
            w->state[i].x = v3_madd(im->sc->start[i].x, v, h);
            w->state[i].q = quat_integrate(im->sc->start[i].q, om, h);
        }
    /* the pattern this substep needs */
    im->need_count = 0;
    for (int e = 0; e < w->element_count; ++e) {
        const td_element *el = &w->elements[e];
        int ba = el->a >= 0 ? im->block_of[el->a] : -1, bb = el->b >= 0 ? im->block_of[el->b] : -1;
        if (ba >= 0 && bb >= 0) need_pair(im, ba, bb), need_pair(im, bb, ba);
    }
    for (int i = 0; i < w->contact_count; ++i) {
        int ba = w->shapes[w->contacts[i].geo.shape_a].body, bb = w->shapes[w->contacts[i].geo.shape_b].body;
        int ka = ba >= 0 ? im->block_of[ba] : -1, kb = bb >= 0 ? im->block_of[bb] : -1;
        if (ka >= 0 && kb >= 0) need_pair(im, ka, kb), need_pair(im, kb, ka);
    }
    pattern_update(im);
    if (!im->is_analysed && im->nd > 0) {
        if (linsolve_analyze(im->ls, im->n_solve, im->planar ? im->Rp : im->Ap, im->planar ? im->Ri : im->Ai, err) !=
            TD_OK)
            return err->status;
        im->is_analysed = true;
    }

    double prev_norm = INFINITY;
    /* modified Newton across substeps: the last factorisation serves while it was made for this hb
       and on this pattern, and while the corrections shrink fast enough. Under error control the
       substep changes size at every level change (and hb again one substep later, when the BDF2
       ratio returns to 1), so there it also serves for an hb within a factor of 2 of its own: the
       contraction test below refreshes it where that is not good enough (weeder g5, 3.5 s: 29 165
       -> 11 396 factorisations, 21 % more iterations, 14 % less time) */
    double r = im->has_factor ? hb / im->factor_hb : 0.0;
    bool kept = im->has_factor && !im->mixed_history &&
                (im->factor_hb == hb || (sp->error_tolerance > 0.0 && r >= 0.5 && r <= 2.0));
    bool want_jac = !kept;
    int since_jac = 0;
    /* the soil linearised (soil_lin): the iterations start from the last evaluation's loads, and
       a substep is accepted only at an iterate where the soil was evaluated afresh */
    const bool lag = w->terrain && sp->soil_update == TD_SOIL_UPDATE_CONVERGED;
    bool soil_now = !lag;
    for (int it = 0; it < sp->max_iterations; ++it) {
        set_trial_state(w, im, planar);
        const bool soil_fresh = evaluate(w, im, t + h, h, want_jac && im->nd > 0, soil_now);
        if (im->nd == 0) return TD_OK;
        if (want_jac) {
            double tf = td_wall_time();
            td_status st = linsolve_factor(im->ls, solve_values(im), err);
            double dtf = td_wall_time() - tf;
            w->profile.seconds[TD_STAGE_FACTOR] += dtf;
            w->profile.calls[TD_STAGE_FACTOR]++;
            if (st != TD_OK) {
                im->has_factor = false;
                return st;
            }
            im->has_factor = true;
            im->factor_hb = hb;
            since_jac = 0;
        }
        residual(w, im, planar);
        double ts = td_wall_time();
        if (solve_correction(im, err) != TD_OK) return err->status;
        double dts = td_wall_time() - ts;
        w->profile.seconds[TD_STAGE_SOLVE] += dts;
        w->profile.calls[TD_STAGE_SOLVE]++;
        im->stats.iterations++;
        /* the correction, scaled by the tolerance (angular: by the radius of gyration) */
        double norm = 0.0;
        for (int k = 0; k < im->nd; ++k) {
            const double *d = im->dV + 6 * k;
            for (int j = 0; j < 6; ++j) {
                double a = fabs(d[j]) * (j < 3 ? 1.0 : im->r_gyr[k]);
                if (!(a == a)) a = INFINITY;
                if (a > norm) norm = a;
            }
        }
        if (!isfinite(norm)) break;
        if (norm <= sp->tolerance && !soil_fresh) {
            /* converged on the linearised soil: evaluate it at the next iterate, and accept there
               if the correction with its true loads is within the tolerance too (the contraction
               test starts afresh: the loads just changed by the linearisation's error) */
            for (int j = 0; j < 6 * im->nd; ++j) im->V[j] += im->dV[j];
            soil_now = true;
            prev_norm = INFINITY;
            --it;  /* not counted against max_iterations: every round of these counts a lagged one */
            continue;
        }
        if (norm <= sp->tolerance) {
            if (norm > im->stats.max_correction) im->stats.max_correction = norm;
            /* take the last correction too and evaluate there, so that loads, reports and histories
               are those of the accepted state: with a Jacobian kept from an earlier step Newton
               converges linearly, and stopping at the iterate the correction was computed at left
               an error of the tolerance's order in every step, which added up over a run (a free
               body's momentum drifted by 3e-3 in 1e5 steps instead of 1e-7) */
            for (int j = 0; j < 6 * im->nd; ++j) im->V[j] += im->dV[j];
            set_trial_state(w, im, planar);
            /* the soil linearised about this iterate's evaluation, which is also what the soil
               commits: the last correction moves a node by hb |dV| (nm) */
            (void)evaluate(w, im, t + h, h, false, !lag);
            return TD_OK;
        }
        for (int j = 0; j < 6 * im->nd; ++j) im->V[j] += im->dV[j];
        /* slow contraction (an old Jacobian, a contact that switched): refresh it. An assembly and
           factorisation cost about as much as ten residuals and solves (weeder g5: 0.8 ms against
           60 us), so an old Jacobian is kept while it still more than halves the correction */
        ++since_jac;
        want_jac = norm > 0.5 * prev_norm || since_jac >= 8;
        prev_norm = norm;
        soil_now = !lag;
    }
    im->has_factor = false;  /* a failed substep is retried with a fresh Jacobian */
    im->has_element_jac = false;
    return td_error_set(err, TD_ERR_RUNTIME, "Newton did not converge in %d iterations (last correction %.3g m/s, "
                        "tolerance %.3g m/s)", sp->max_iterations, prev_norm, sp->tolerance);
}

/* Whether the points collide found at the new state (w->found[0..count)) hold a contact that began
   inside the substep deeper than event_depth: a point whose key was not in contact before and that
   is deeper than event_depth plus the deepest point its pair had (a new pair had none). */
static bool contact_began_deep(const td_world *w, int count, double event_depth)
{
    int old = 0;
    for (int i = 0; i < count; ++i) {
        const td_contact_point *p = &w->found[i];
        if (!(p->depth > event_depth)) continue;
        if (!world_pair_in_island(w, w->shapes[p->shape_a].body, w->shapes[p->shape_b].body)) continue;
        while (old < w->contact_count &&
               (w->contacts[old].geo.shape_a < p->shape_a ||
                (w->contacts[old].geo.shape_a == p->shape_a && w->contacts[old].geo.shape_b < p->shape_b)))
            ++old;
        double deepest = 0.0;
        bool same_key = false;
        for (int k = old; k < w->contact_count && w->contacts[k].geo.shape_a == p->shape_a &&
                          w->contacts[k].geo.shape_b == p->shape_b;
             ++k) {
            deepest = td_fmax(deepest, w->contacts[k].geo.depth);
            if (w->contacts[k].geo.feature == p->feature) same_key = true;
        }
        if (!same_key && p->depth > deepest + event_depth) return true;
    }
    return false;
}

static td_status body_check_one(const td_world *w, int i, td_error *err)
{
    const td_body_state *s = &w->state[i];
    if (!v3_is_finite(s->x) || !v3_is_finite(s->v) || !v3_is_finite(s->w))
        return td_error_set(err, TD_ERR_RUNTIME, "body '%s' became non-finite (NaN or inf) at t = %.6g s",
                            w->bodies[i].name, w->time);
    if (v3_len(s->v) > TD_BLOWUP_SPEED)
        return td_error_set(err, TD_ERR_RUNTIME, "body '%s' reached %.3g m/s at t = %.6g s (limit %.0f m/s): the run blew up",
                            w->bodies[i].name, v3_len(s->v), w->time, TD_BLOWUP_SPEED);
    return TD_OK;
}

static td_status body_check(const td_world *w, const im_island *im, td_error *err)
{
    for (int k = 0; k < im->nd; ++k)
        if (body_check_one(w, im->body_of[k], err) != TD_OK) return err->status;
    return TD_OK;
}

/* The bodies whose last Newton correction was largest, for the non-convergence message; returns
   the first one's world index (-1: none). */
static int worst_bodies(const td_world *w, const im_island *im, char *out, size_t size)
{
    int best[2] = {-1, -1};
    double val[2] = {-1.0, -1.0};
    for (int k = 0; k < im->nd; ++k) {
        double a = 0.0;
        for (int j = 0; j < 6; ++j) a = td_fmax(a, fabs(im->dV[6 * k + j]) * (j < 3 ? 1.0 : im->r_gyr[k]));
        if (!(a == a)) a = INFINITY;
        if (a > val[0]) best[1] = best[0], val[1] = val[0], best[0] = k, val[0] = a;
        else if (a > val[1]) best[1] = k, val[1] = a;
    }
    if (best[0] < 0) snprintf(out, size, "no dynamic body");
    else if (best[1] < 0)
        snprintf(out, size, "'%s' (correction %.3g m/s)", w->bodies[im->body_of[best[0]]].name, val[0]);
    else
        snprintf(out, size, "'%s' (correction %.3g m/s) and '%s' (%.3g m/s)", w->bodies[im->body_of[best[0]]].name,
                 val[0], w->bodies[im->body_of[best[1]]].name, val[1]);
    return best[0] < 0 ? -1 : im->body_of[best[0]];
}

/* The largest load on body at the last evaluation, for the non-convergence message: the element
   or the contact (named by the other body) whose force on it is largest. */
static void largest_load(const td_world *w, int body, char *out, size_t size)
{
    double best = -1.0;
    out[0] = 0;
    for (int e = 0; e < w->element_count && w->element_wrench; ++e) {
        const td_element *el = &w->elements[e];
        if (el->a != body && el->b != body) continue;
        double f = v3_len(w->element_wrench[2 * e + (el->a == body ? 0 : 1)].force);
        if (f > best) best = f, snprintf(out, size, "element '%s' (%.4g N)", el->name, f);
    }
    for (int i = 0; i < w->contact_count; ++i) {
        int ba = w->shapes[w->contacts[i].geo.shape_a].body, bb = w->shapes[w->contacts[i].geo.shape_b].body;
        if (ba != body && bb != body) continue;
        double f = v3_len(w->contacts[i].out.force);
        if (f > best) best = f, snprintf(out, size, "the contact with '%s' (%.4g N)", w->bodies[ba == body ? bb : ba].name, f);
    }
}

/* The local error of a converged substep of size h, as a velocity (m/s): BDF2 (or backward Euler)
   against the trapezoid over the same substep, both second order (backward Euler first), so their
   difference is the leading error term: per block
       e_v = v1 - v0 - h/2 (a0 + a1),   e_L = L1 - L0 - h/2 (T0 + T1),   |e_L| / (m r_gyr),
   with a1 = F1/m = (v1 - vhat)/hb and T1 = (L1 - Lhat)/hb from the method's own relation (no extra
   evaluation) and a0, T0 kept from the substep before. Writes a1, T1 to acc1/tq1 (the next
   substep's start rates); returns 0 when there is no a0 (the first substep after a reset) or
   without with_error (no error control: the rates only, for the first iterate). */
static double substep_error(const td_world *w, im_island *im, double h, bool with_error)
{
    double e = 0.0;
    for (int k = 0; k < im->nd; ++k) {
        const double hb = im->hbk[k];
        int i = im->body_of[k];
        const td_body *b = &w->bodies[i];
        const td_body_state *s0 = &im->sc->start[i], *s1 = &w->state[i];
        td_vec3 L1 = world_momentum(b, s1->q, s1->w);
        im->acc1[k] = v3_scale(v3_sub(s1->v, im->vhat[k]), 1.0 / hb);
        im->tq1[k] = v3_scale(v3_sub(L1, im->Lhat[k]), 1.0 / hb);
        if (!with_error || !im->has_rates) continue;
        td_vec3 L0 = world_momentum(b, s0->q, s0->w);
        td_vec3 ev = v3_sub(v3_sub(s1->v, s0->v), v3_scale(v3_add(im->acc0[k], im->acc1[k]), 0.5 * h));
        td_vec3 eL = v3_sub(v3_sub(L1, L0), v3_scale(v3_add(im->tq0[k], im->tq1[k]), 0.5 * h));
        double lin = td_fmax(fabs(ev.x), td_fmax(fabs(ev.y), fabs(ev.z)));
        double ang = td_fmax(fabs(eL.x), td_fmax(fabs(eL.y), fabs(eL.z))) / (b->mass * im->r_gyr[k]);
        double m = td_fmax(lin, ang);
        if (!(m == m)) m = INFINITY;
        if (m > e) e = m;
    }
    return e;
}

/* One island over the world's step (implicit_step has set the world's island_mask to it, the held
   loads and the contact set). */
static td_status island_step(td_world *w, im_island *im, td_error *err)
{
    const double H = w->spec.dt, t_begin = w->time;
    const td_implicit_spec *sp = &w->spec.implicit;
    /* the BDF2 history belongs to the state the last step left; an island stepped for the first
       time (or a world changed from outside between steps) starts afresh */
    if (!im->has_history || im->history_step != w->step) {
        im->h_prev = 0.0;
        im->mixed_history = false;
        im->has_history = true;
        im->has_rates = im->has_rates_m1 = false;
        im->level_carry = 0;
    }
    const int64_t full = (int64_t)1 << IMPLICIT_LEVELS;
    int64_t pos = 0;
    int max_level = sp->max_halvings < IMPLICIT_LEVELS ? sp->max_halvings : IMPLICIT_LEVELS;
    const bool control = sp->error_tolerance > 0.0 && im->nd > 0;
    /* with error control a step starts at the substep the last one ended with (a substep that the
       error needed halved is needed so at the next step's start too); without, at dt */
    int level = control && im->level_carry <= max_level ? im->level_carry : 0;
    td_status st = TD_OK;
    while (pos < full) {
        double t = t_begin + H * (double)pos / (double)full;
        double h = H / (double)((int64_t)1 << level);
        substep_save(w, im);
        td_error sub_err = {0};
        td_status s = substep_solve(w, im, t, h, &sub_err);
        /* the error first: a substep it rejects needs no collision pass (g5: 67 us a pass, a
           quarter of a substep's cost) */
        double local_error = 0.0;
        bool too_coarse = false;
        if (s == TD_OK && control) {
            local_error = substep_error(w, im, h, true);
            too_coarse = level < max_level && local_error > sp->error_tolerance;
        }
        int found = 0;
        bool event = false;
        if (s == TD_OK && !too_coarse) {
            double tc = td_wall_time();
            found = collide_find(w->collide, w, &w->found, &w->found_capacity);
            w->profile.seconds[TD_STAGE_BROADPHASE] += td_wall_time() - tc;
            w->profile.calls[TD_STAGE_BROADPHASE]++;
            event = level < max_level && contact_began_deep(w, found, sp->event_depth);
        }
        if (s != TD_OK || event || too_coarse) {
            if (s != TD_OK && level >= max_level) {
                char who[256], load[640] = "";
                int worst = worst_bodies(w, im, who, sizeof who);
                if (worst >= 0) {
                    char what[256];
                    largest_load(w, worst, what, sizeof what);
                    if (what[0]) snprintf(load, sizeof load, "; the largest load on '%s': %s", w->bodies[worst].name, what);
                }
                st = td_error_set(err, TD_ERR_RUNTIME,
                                  "the implicit step failed at t = %.6g s even at the smallest substep %.3g s (dt / 2^%d): "
                                  "%s; largest corrections on %s%s; check the stiffnesses and initial overlaps, or raise "
                                  "integrator.max_iterations / integrator.max_halvings",
                                  t, h, level, sub_err.msg, who, load);
                substep_restore(w, im);
                break;
            }
            if (s != TD_OK) im->stats.rejected_newton++;
            else if (too_coarse) im->stats.rejected_error++;
            else im->stats.rejected_events++;
            /* one level at a time: jumping as many levels as an h^3 error asks for saved 5 % on g5
               but cost 1.8 times the substeps on g8 and 1.2 on g7, where a burst of rejections
               dove deeper than the error needed (docs/integrator.md, session 10) */
            substep_restore(w, im);
            level++;
            continue;
        }
        /* accepted. With grains the bodies stay on backward Euler (no history): the impulse the
           grains give a body over a step, h F, is then exactly the one it gives them back */
        if (!w->island_mask) memcpy(im->sc->prev, im->sc->start, (size_t)w->body_count * sizeof *im->sc->prev);
        else
            for (int k = 0; k < im->member_count; ++k) im->sc->prev[im->members[k]] = im->sc->start[im->members[k]];
        im->h_prev = w->particles ? 0.0 : h;
        im->mixed_history = false;
        contact_update(w, found);
        /* the rates of this substep (the error control has them already) become the next one's
           start rates, for its first iterate and its error */
        if (!control) (void)substep_error(w, im, h, false);
        if (control && im->has_rates && local_error > im->stats.max_error) im->stats.max_error = local_error;
        {
            td_vec3 *t = im->acc_m1;
            im->acc_m1 = im->acc0, im->acc0 = im->acc1, im->acc1 = t;
            t = im->tq_m1, im->tq_m1 = im->tq0, im->tq0 = im->tq1, im->tq1 = t;
            im->has_rates_m1 = im->has_rates;
            im->has_rates = true;
        }
        /* terrain hook: the soil keeps what the accepted state did to it (its last evaluate) */
        if (w->terrain && (st = soil_commit(w->terrain, w, err)) != TD_OK) break;
        im->stats.substeps++;
        if (level > im->stats.smallest_level) im->stats.smallest_level = level;
        pos += full >> level;
        /* grow back towards dt where the position is aligned to the larger substep; under error
           control only where the error is below a tenth of the tolerance (BDF2's error grows
           as h^3: 8x for a doubled substep). Deep down, from dt / 2^IMPLICIT_NOISE_LEVEL, also
           where it is within a few Newton tolerances: there the estimate is mostly Newton's error
           in the rates (a velocity error dv makes a rate error dv / hb, and the estimate
           h/2 (a0 + a1) takes ~dv from it at any h), which does not shrink with the substep. Where
           the weeder's Newton tolerance is a tenth of its error tolerance, such noise held g5 at
           dt / 2^14 for whole steps: 2^14 substeps each, 150 000 substeps more in 0.3 s of a run
           on an unlucky trajectory (docs/integrator.md, session 10) */
        bool may_grow = !control || local_error <= 0.1 * sp->error_tolerance ||
                        (level >= IMPLICIT_NOISE_LEVEL && local_error <= IMPLICIT_NOISE_FLOOR * sp->tolerance);
        if (level > 0 && may_grow && (pos % (full >> (level - 1))) == 0) level--;
        w->time = t_begin + H * (double)pos / (double)full;
        if ((st = body_check(w, im, err)) != TD_OK) break;
    }
    if (st != TD_OK) return st;
    im->level_carry = level;
    im->history_step = w->step + 1;
    return TD_OK;
}


/* ---- islands -------------------------------------------------------------------------------- */

td_implicit *implicit_create(const td_world *w)
{
    td_implicit *c = td_calloc(1, sizeof *c);
    c->elements_join_all = -1;
    size_t nb = (size_t)(w->body_count > 0 ? w->body_count : 1);
    c->island_of = td_alloc(nb * sizeof *c->island_of);
    for (int i = 0; i < w->body_count; ++i) c->island_of[i] = -1;
    c->mask = td_calloc(nb, sizeof *c->mask);
    c->parent = td_alloc(nb * sizeof *c->parent);
    c->order = td_alloc(nb * sizeof *c->order);
    c->members = td_alloc(nb * sizeof *c->members);
    c->lo = td_alloc(nb * sizeof *c->lo);
    c->hi = td_alloc(nb * sizeof *c->hi);
    c->keys = td_alloc(nb * sizeof *c->keys);
    c->reach = td_alloc(nb * sizeof *c->reach);
    c->ext_force = td_calloc(nb, sizeof *c->ext_force);
    c->ext_torque = td_calloc(nb, sizeof *c->ext_torque);
    c->load0 = td_alloc(nb * sizeof *c->load0);
    c->fixed_list = td_alloc(nb * sizeof *c->fixed_list);
    for (int i = 0; i < w->body_count; ++i)
        if (w->bodies[i].kind == TD_BODY_FIXED) c->fixed_list[c->fixed_count++] = i;
    c->state0 = td_alloc(nb * sizeof *c->state0);
    c->elem_state0 = td_alloc((size_t)(w->element_count > 0 ? w->element_count : 1) * TD_ELEMENT_STATE_MAX * sizeof(double));
    c->prev0 = td_alloc(nb * sizeof *c->prev0);
    c->sc.start = td_alloc(nb * sizeof *c->sc.start);
    c->sc.prev = td_calloc(nb, sizeof *c->sc.prev);
    if (w->terrain) c->sc.soil_lin = td_calloc(nb, sizeof *c->sc.soil_lin);  /* zeroed: checkpoints write it whole */
    c->v0 = td_alloc(nb * sizeof *c->v0);
    c->w0 = td_alloc(nb * sizeof *c->w0);
    return c;
}

static void islands_clear(td_implicit *c)
{
    for (int k = 0; k < c->island_count; ++k) island_destroy(c->islands[k]);
    c->island_count = 0;
}

void implicit_destroy(td_implicit *c)
{
    if (!c) return;
    islands_clear(c);
    td_free(c->islands);
    td_free(c->island_of);
    td_free(c->mask);
    td_free(c->parent);
    td_free(c->order);
    td_free(c->members);
    td_free(c->lo);
    td_free(c->hi);
    td_free(c->keys);
    td_free(c->reach);
    td_free(c->ext_force);
    td_free(c->ext_torque);
    td_free(c->load0);
    td_free(c->fixed_list);
    td_free(c->state0);
    td_free(c->prev0);
    td_free(c->sc.start);
    td_free(c->sc.prev);
    td_free(c->sc.soil_lin);
    td_free(c->sc.elem_state0);
    td_free(c->sc.hist0);
    td_free(c->sc.arm_a);
    td_free(c->sc.arm_b);
    td_free(c->sc.cjac);
    td_free(c->sc.pairs);
    td_free(c->sc.pair_used);
    td_free(c->elem_state0);
    td_free(c->contacts0);
    td_free(c->done);
    td_free(c->merge);
    td_free(c->v0);
    td_free(c->w0);
    td_free(c);
}

static void stats_add(td_implicit_stats *s, const td_implicit_stats *a)
{
    s->substeps += a->substeps;
    s->rejected_events += a->rejected_events;
    s->rejected_newton += a->rejected_newton;
    s->rejected_error += a->rejected_error;
    s->iterations += a->iterations;
    s->jacobians += a->jacobians;
    s->analyses += a->analyses;
    s->soil_evaluations += a->soil_evaluations;
    s->pattern_shrinks += a->pattern_shrinks;
    s->island_merges += a->island_merges;
    s->island_starts += a->island_starts;
    if (a->smallest_level > s->smallest_level) s->smallest_level = a->smallest_level;
    if (a->islands > s->islands) s->islands = a->islands;
    s->max_correction = td_fmax(s->max_correction, a->max_correction);
    s->max_error = td_fmax(s->max_error, a->max_error);
}

/* An island dissolved: its totals kept in the retired ones. */
static void island_retire(td_implicit *c, im_island *im)
{
    td_implicit_stats st = island_stats(im);
    stats_add(&c->retired, &st);
    island_destroy(im);
}

/* Totals over the islands, those dissolved included. Substeps, iterations and the like are
   summed over islands: with ten islands a step of one substep each counts ten. */
td_implicit_stats implicit_stats(const td_implicit *c)
{
    td_implicit_stats s = c->retired;
    for (int k = 0; k < c->island_count; ++k) {
        td_implicit_stats a = island_stats(c->islands[k]);
        stats_add(&s, &a);
    }
    return s;
}

static int uf_find(int32_t *parent, int i)
{
    while (parent[i] != i) {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    return i;
}

static void uf_join(int32_t *parent, int a, int b)
{
    if (a < 0 || b < 0 || parent[a] < 0 || parent[b] < 0) return;
    a = uf_find(parent, a), b = uf_find(parent, b);
    if (a == b) return;
    if (a < b) parent[b] = a;  /* the root is the set's least body: islands are named by it */
    else parent[a] = b;
}

static int body_key_cmp(const void *pa, const void *pb)
{
    const body_key *a = pa, *b = pb;
    if (a->x != b->x) return a->x < b->x ? -1 : 1;
    return a->body < b->body ? -1 : (a->body > b->body);
}

/* Joins the moving bodies that may touch within the step: their AABBs grown by their reach, twice
   what they can travel in it (speed, turning at the AABB's half diagonal, the last step's
   acceleration and gravity; a prescribed body's speed at the step's end too) and 0.1 mm; bodies
   of one island stay joined within twice that. A contact that still begins between two islands
   inside the step merges them, and the step is redone for the merged island (implicit_step;
   counted: island_merges). Returns false when a body has a shape without a bounded AABB (a
   moving half-space): then everything is one island. */
static bool join_near(td_implicit *c, const td_world *w)
{
    const double H = w->spec.dt, g = v3_len(w->spec.gravity);
    int n = 0;
    for (int i = 0; i < w->body_count; ++i) {
        if (c->parent[i] < 0) continue;
        c->lo[i] = v3(INFINITY, INFINITY, INFINITY), c->hi[i] = v3(-INFINITY, -INFINITY, -INFINITY);
        c->order[n++] = i;
    }
    for (int k = 0; k < w->shape_count; ++k) {
        const td_shape *sh = &w->shapes[k];
        int b = sh->body;
        if (b < 0 || c->parent[b] < 0) continue;
        if (sh->geom.kind == TD_SHAPE_HALFSPACE) return false;
        td_vec3 lo, hi;
        const td_pose at = pose_mul(pose(w->state[b].x, w->state[b].q), sh->geom.local);
        shape_aabb(&sh->geom, sh->points, world_shape_mesh(w, k), &at, &lo, &hi);
        c->lo[b] = v3(td_fmin(c->lo[b].x, lo.x), td_fmin(c->lo[b].y, lo.y), td_fmin(c->lo[b].z, lo.z));
        c->hi[b] = v3(td_fmax(c->hi[b].x, hi.x), td_fmax(c->hi[b].y, hi.y), td_fmax(c->hi[b].z, hi.z));
    }
    for (int k = 0; k < n; ++k) {
        int i = c->order[k];
        if (!(c->lo[i].x <= c->hi[i].x)) {  /* no shape: nothing to touch */
            c->lo[i] = c->hi[i] = w->state[i].x;
            continue;
        }
        double half = 0.5 * v3_len(v3_sub(c->hi[i], c->lo[i]));
        double v = v3_len(w->state[i].v), om = v3_len(w->state[i].w), acc = v3_len(w->load[i].accel) + g;
        const td_body *b = &w->bodies[i];
        if (b->kind == TD_BODY_PRESCRIBED) {  /* its speed at the step's end is known */
            const td_motion_spec *m = &b->motion;
            double t1 = w->time + H;
            if (m->has_linear)
                v = td_fmax(v, fabs(td_step(t1, m->v_t0, m->v_v0, m->v_t1, m->v_v1)) * v3_len(m->direction));
            if (m->has_angular)
                om = td_fmax(om, fabs(td_step(t1, m->w_t0, m->w_v0, m->w_t1, m->w_v1)) * v3_len(m->axis));
        }
        double reach = 2.0 * H * (v + om * half) + 2.0 * acc * H * H + 1e-4;
        if (!(reach < INFINITY)) return false;
        c->reach[i] = reach;
        c->lo[i] = v3_sub(c->lo[i], v3(2.0 * reach, 2.0 * reach, 2.0 * reach));
        c->hi[i] = v3_add(c->hi[i], v3(2.0 * reach, 2.0 * reach, 2.0 * reach));
    }
    body_key *key = c->keys;
    for (int k = 0; k < n; ++k) key[k] = (body_key){c->lo[c->order[k]].x, c->order[k]};
    qsort(key, (size_t)n, sizeof *key, body_key_cmp);
    for (int k = 0; k < n; ++k) {
        int a = key[k].body;
        for (int j = k + 1; j < n && key[j].x <= c->hi[a].x; ++j) {
            int b = key[j].body;
            if (c->lo[b].y > c->hi[a].y || c->hi[b].y < c->lo[a].y || c->lo[b].z > c->hi[a].z ||
                c->hi[b].z < c->lo[a].z)
                continue;
            /* within twice the reach: kept together if they were (two bodies rattling at the
               margin would otherwise join and part every few steps, each time restarting their
               integrators); joined anew within the reach */
            bool together = c->island_of[a] >= 0 && c->island_of[a] == c->island_of[b];
            double ra = c->reach[a], rb = c->reach[b];
            if (!together && (c->lo[b].x + rb > c->hi[a].x - ra || c->hi[b].x - rb < c->lo[a].x + ra ||
                              c->lo[b].y + rb > c->hi[a].y - ra || c->hi[b].y - rb < c->lo[a].y + ra ||
                              c->lo[b].z + rb > c->hi[a].z - ra || c->hi[b].z - rb < c->lo[a].z + ra))
                continue;
            uf_join(c->parent, a, b);
        }
    }
    return true;
}

/* A new island made of bodies of the last step's islands goes on with their BDF2 histories, as
   they were one island already: each block keeps its body's last substep (hp; when they differ,
   the first substep takes each block's own omega, rho and hb: mixed_history), its rates and the
   finest level any of them ended at. Without a history for every one of them it starts as a
   first step does (backward Euler). Restarting every time islands joined or parted made a chain
   of spheres lose half its energy in 0.05 s (19 restarts, each a backward Euler substep inside
   an impact; session 14). */
static void island_inherit(im_island *im, td_implicit *c, const td_world *w, bool from_snapshot)
{
    if (im->nd == 0) return;
    bool rates = true, rates_m1 = true, mixed = false;
    int level = 0;
    for (int k = 0; k < im->nd; ++k) {
        int i = im->body_of[k], o = c->island_of[i];
        if (o < 0 || o >= c->island_count) return;
        const im_island *old = c->islands[o];
        int ob = old->block_of[i];
        if (ob < 0) return;
        double h_prev = from_snapshot ? (old->snap.mixed_history ? old->snap.hp[ob] : old->snap.h_prev) : old->h_prev;
        bool has = from_snapshot ? old->snap.has_history && old->snap.history_step == w->step
                                 : old->has_history && old->history_step == w->step;
        if (!has || !(h_prev > 0.0)) return;
        im->hp[k] = h_prev;
        if (from_snapshot) {
            im->acc0[k] = old->snap.acc0[ob], im->tq0[k] = old->snap.tq0[ob];
            im->acc_m1[k] = old->snap.acc_m1[ob], im->tq_m1[k] = old->snap.tq_m1[ob];
            rates = rates && old->snap.has_rates, rates_m1 = rates_m1 && old->snap.has_rates_m1;
            if (old->snap.level_carry > level) level = old->snap.level_carry;
        } else {
            im->acc0[k] = old->acc0[ob], im->tq0[k] = old->tq0[ob];
            im->acc_m1[k] = old->acc_m1[ob], im->tq_m1[k] = old->tq_m1[ob];
            rates = rates && old->has_rates, rates_m1 = rates_m1 && old->has_rates_m1;
            if (old->level_carry > level) level = old->level_carry;
        }
        if (im->hp[k] != im->hp[0]) mixed = true;
    }
    /* the members' previous states as the step began (a stepped island has moved them on) */
    if (from_snapshot)
        for (int k = 0; k < im->nd; ++k) c->sc.prev[im->body_of[k]] = c->prev0[im->body_of[k]];
    im->has_history = true;
    im->history_step = w->step;
    im->h_prev = im->hp[0];
    im->mixed_history = mixed;
    im->has_rates = rates;
    im->has_rates_m1 = rates && rates_m1;
    im->level_carry = level;
}

/* The islands of this step: the moving bodies (dynamic and prescribed; fixed ones join nothing)
   joined by elements, by the contact set and by nearness. An island whose members are those of
   an island of the last step keeps its integrator (history, factorisation, error control's
   level); a new one goes on with its bodies' histories (island_inherit). One island is the
   whole world, stepped exactly as without islands; so is every world with a continuum soil,
   whose ground remembers every body's passage (its ruts join them). */
static void islands_make(td_implicit *c, const td_world *w)
{
    int nb = w->body_count;
    if ((w->terrain || c->elements_join_all == 1) && c->island_count == 1 && !c->islands[0]->members) return;
    int moving = 0;
    for (int i = 0; i < nb; ++i) {
        c->parent[i] = w->bodies[i].kind == TD_BODY_FIXED ? -1 : i;
        moving += c->parent[i] >= 0;
    }
    bool single = w->terrain != NULL || moving <= 1 || c->elements_join_all == 1;
    if (!single) {
        for (int e = 0; e < w->element_count; ++e) uf_join(c->parent, w->elements[e].a, w->elements[e].b);
        if (c->elements_join_all < 0) {  /* once: elements do not change (a vehicle: they join all) */
            int roots = 0;
            for (int i = 0; i < nb; ++i) roots += c->parent[i] >= 0 && uf_find(c->parent, i) == i;
            c->elements_join_all = roots <= 1;
            single = roots <= 1;
        }
    }
    if (!single) {
        for (int k = 0; k < w->contact_count; ++k)
            uf_join(c->parent, w->shapes[w->contacts[k].geo.shape_a].body, w->shapes[w->contacts[k].geo.shape_b].body);
        int roots = 0;
        for (int i = 0; i < nb; ++i) roots += c->parent[i] == i;
        single = roots <= 1 || !join_near(c, w);
        if (!single) {
            roots = 0;
            for (int i = 0; i < nb; ++i) roots += c->parent[i] >= 0 && uf_find(c->parent, i) == i;
            single = roots <= 1;
        }
    }
    if (single) {
        if (c->island_count == 1 && !c->islands[0]->members) return;
        im_island *one = island_create(w, NULL, 0, &c->sc, c->ext_force, c->ext_torque, c->fixed_count);
        island_inherit(one, c, w, false);
        for (int k = 0; k < c->island_count; ++k) island_retire(c, c->islands[k]);
        c->island_count = 0;
        TD_RESERVE(c->islands, c->island_capacity, 1);
        c->islands[0] = one;
        c->retired.island_starts++;
        c->island_count = 1;
        for (int i = 0; i < nb; ++i) c->island_of[i] = c->parent[i] >= 0 ? 0 : -1;
        if (c->retired.islands < 1) c->retired.islands = 1;
        return;
    }
    /* the new islands in the order of their least member; each reuses the old island of exactly
       its members, if there was one */
    int count = 0;
    for (int i = 0; i < nb; ++i)
        if (c->parent[i] >= 0 && uf_find(c->parent, i) == i) c->order[i] = count++;
    im_island **next = td_calloc((size_t)count, sizeof *next);
    bool *reused = td_calloc((size_t)(c->island_count > 0 ? c->island_count : 1), sizeof *reused);
    for (int k = 0; k < count; ++k) {
        int m = 0, root = -1;
        for (int i = 0; i < nb; ++i)
            if (c->parent[i] >= 0 && c->order[uf_find(c->parent, i)] == k) {
                if (root < 0) root = i;
                c->members[m++] = i;
            }
        int old = c->island_of[c->members[0]];
        bool same = old >= 0 && old < c->island_count && c->islands[old]->members &&
                    c->islands[old]->member_count == m && !reused[old];
        for (int j = 0; same && j < m; ++j) same = c->islands[old]->members[j] == c->members[j];
        if (same) {
            next[k] = c->islands[old];
            reused[old] = true;
        } else {
            next[k] = island_create(w, c->members, m, &c->sc, c->ext_force, c->ext_torque, c->fixed_count);
            island_inherit(next[k], c, w, false);
            c->retired.island_starts++;
        }
    }
    for (int k = 0; k < c->island_count; ++k)
        if (!reused[k]) island_retire(c, c->islands[k]);
    td_free(reused);
    TD_RESERVE(c->islands, c->island_capacity, count);
    memcpy(c->islands, next, (size_t)count * sizeof *next);
    td_free(next);
    c->island_count = count;
    for (int i = 0; i < nb; ++i) c->island_of[i] = c->parent[i] >= 0 ? c->order[uf_find(c->parent, i)] : -1;
    if (count > c->retired.islands) c->retired.islands = count;
}

static int contact_key_cmp(const td_contact *a, const td_contact *b)
{
    if (a->geo.shape_a != b->geo.shape_a) return a->geo.shape_a < b->geo.shape_a ? -1 : 1;
    if (a->geo.shape_b != b->geo.shape_b) return a->geo.shape_b < b->geo.shape_b ? -1 : 1;
    return a->geo.feature < b->geo.feature ? -1 : (a->geo.feature > b->geo.feature);
}

static bool merging(const td_implicit *c, const bool *merge, int b)
{
    return b >= 0 && c->island_of[b] >= 0 && merge[c->island_of[b]];
}

static bool contact_touches(const td_implicit *c, const td_world *w, const td_contact *ct, const bool *merge)
{
    return merging(c, merge, w->shapes[ct->geo.shape_a].body) || merging(c, merge, w->shapes[ct->geo.shape_b].body);
}

/* The islands flagged in merge (stepped this step or not) become one island, put back at the
   step's start: their bodies' states, their elements' states and their contacts as the step
   began; the others' stepped state stays. The new island starts afresh (backward Euler, no kept
   factorisation), at the place of the first of them. */
static void islands_merge(td_implicit *c, td_world *w, bool *merge)
{
    int nb = w->body_count, m = 0;
    for (int i = 0; i < nb; ++i)
        if (c->island_of[i] >= 0 && merge[c->island_of[i]]) {
            w->state[i] = c->state0[i];
            c->members[m++] = i;
        }
    for (int e = 0; e < w->element_count; ++e) {
        int a = w->elements[e].a, b = w->elements[e].b;
        if (merging(c, merge, a) || merging(c, merge, b))
            memcpy(w->elements[e].state, elem_slot(c->elem_state0, e), sizeof w->elements[e].state);
    }
    /* the contact set: the others' as they are now, the merged islands' as the step began (the
       contact that began between them is found again inside the redone step), in key order */
    TD_RESERVE(w->contacts_next, w->contact_next_capacity, w->contact_count + c->contacts0_count);
    int n = 0, i = 0, j = 0;
    for (;;) {
        while (i < w->contact_count && contact_touches(c, w, &w->contacts[i], merge)) ++i;
        while (j < c->contacts0_count && !contact_touches(c, w, &c->contacts0[j], merge)) ++j;
        if (i >= w->contact_count && j >= c->contacts0_count) break;
        if (j >= c->contacts0_count || (i < w->contact_count && contact_key_cmp(&w->contacts[i], &c->contacts0[j]) < 0))
            w->contacts_next[n++] = w->contacts[i++];
        else
            w->contacts_next[n++] = c->contacts0[j++];
    }
    contact_swap(w, n);
    /* the new island goes on from its islands' histories as the step began; then the island
       list: the merged ones out, the new one at the first one's place */
    im_island *merged = island_create(w, c->members, m, &c->sc, c->ext_force, c->ext_torque, c->fixed_count);
    island_inherit(merged, c, w, true);
    c->retired.island_starts++;
    int first = -1, count = 0;
    for (int k = 0; k < c->island_count; ++k) {
        if (merge[k]) {
            island_retire(c, c->islands[k]);
            if (first >= 0) continue;
            first = count;
            c->islands[count] = merged;
            c->done[count++] = false;
            continue;
        }
        c->islands[count] = c->islands[k];
        c->done[count++] = c->done[k];
    }
    c->island_count = count;
    for (int k = 0; k < count; ++k) {
        const im_island *im = c->islands[k];
        for (int q = 0; q < im->member_count; ++q) c->island_of[im->members[q]] = k;
    }
    c->retired.island_merges++;
}

/* The island's history as the step begins, for island_inherit if it is merged inside the step. */
static void island_snapshot(im_island *im)
{
    im->snap.h_prev = im->h_prev, im->snap.history_step = im->history_step;
    im->snap.has_history = im->has_history, im->snap.has_rates = im->has_rates;
    im->snap.has_rates_m1 = im->has_rates_m1, im->snap.level_carry = im->level_carry;
    im->snap.mixed_history = im->mixed_history;
    if (im->nd == 0) return;
    size_t bytes = (size_t)im->nd * sizeof(td_vec3);
    memcpy(im->snap.hp, im->hp, (size_t)im->nd * sizeof *im->hp);
    memcpy(im->snap.acc0, im->acc0, bytes), memcpy(im->snap.tq0, im->tq0, bytes);
    memcpy(im->snap.acc_m1, im->acc_m1, bytes), memcpy(im->snap.tq_m1, im->tq_m1, bytes);
}

td_status implicit_step(td_world *w, td_implicit *c, td_error *err)
{
    const double H = w->spec.dt, t_begin = w->time;
    w->island_mask = NULL;
    /* the contact set belongs to the state the last step left; a world stepped for the first
       time (or changed from outside between steps) finds it afresh */
    if (!c->has_history || c->history_step != w->step) {
        int found = collide_find(w->collide, w, &w->found, &w->found_capacity);
        contact_update(w, found);
        c->has_history = true;
        for (int k = 0; k < c->island_count; ++k) c->islands[k]->has_history = false;
    }
    /* a state made non-finite from outside (or by the last step) is named before Newton sees it */
    for (int i = 0; i < w->body_count; ++i)
        if (w->bodies[i].kind == TD_BODY_DYNAMIC && body_check_one(w, i, err) != TD_OK) return err->status;
    /* DEM grains: their forces on the bodies at the step's start, held over the step */
    for (int i = 0; i < w->body_count; ++i) c->ext_force[i] = v3_zero(), c->ext_torque[i] = v3_zero();
    if (w->particles) {
        body_clear_loads(w);
        td_body_load *l0 = c->load0;
        memcpy(l0, w->load, (size_t)w->body_count * sizeof *l0);
        double t0 = td_wall_time();
        td_status st = dem_world_forces(w, err);
        w->profile.seconds[TD_STAGE_PARTICLES] += td_wall_time() - t0;
        w->profile.calls[TD_STAGE_PARTICLES]++;
        for (int i = 0; i < w->body_count; ++i) {
            c->ext_force[i] = v3_sub(w->load[i].force, l0[i].force);
            c->ext_torque[i] = v3_sub(w->load[i].torque, l0[i].torque);
        }
        if (st != TD_OK) return st;
    }
    td_vec3 *v0 = c->v0, *w0 = c->w0;
    for (int i = 0; i < w->body_count; ++i) v0[i] = w->state[i].v, w0[i] = w->state[i].w;

    islands_make(c, w);
    const bool several = c->island_count > 1;
    td_status st = TD_OK;
    if (several) {
        /* what an island redone after a merge starts from again */
        memcpy(c->state0, w->state, (size_t)w->body_count * sizeof *c->state0);
        for (int e = 0; e < w->element_count; ++e)
            memcpy(elem_slot(c->elem_state0, e), w->elements[e].state, sizeof w->elements[e].state);
        TD_RESERVE(c->contacts0, c->contacts0_capacity, w->contact_count);
        if (w->contact_count > 0) memcpy(c->contacts0, w->contacts, (size_t)w->contact_count * sizeof *c->contacts0);
        c->contacts0_count = w->contact_count;
        TD_RESERVE(c->done, c->done_capacity, c->island_count);
        memset(c->done, 0, (size_t)c->island_count * sizeof *c->done);
        TD_RESERVE(c->merge, c->merge_capacity, c->island_count);
        memcpy(c->prev0, c->sc.prev, (size_t)w->body_count * sizeof *c->prev0);
        for (int k = 0; k < c->island_count; ++k) island_snapshot(c->islands[k]);
    }
    for (;;) {
        int k = 0;  /* the first island not stepped yet (one island: the world's, once) */
        while (several && k < c->island_count && c->done[k]) ++k;
        if (k >= c->island_count) break;
        im_island *im = c->islands[k];
        if (several) {
            memset(c->mask, 0, (size_t)w->body_count * sizeof *c->mask);
            for (int j = 0; j < im->member_count; ++j) c->mask[im->members[j]] = 1;
            w->island_mask = c->mask;
        }
        w->time = t_begin;
        st = island_step(w, im, err);
        w->island_mask = NULL;
        if (st != TD_OK || !several) break;
        c->done[k] = true;
        for (int j = 0; j < c->fixed_count; ++j) im->fixed_share[j] = w->load[c->fixed_list[j]];
        /* a contact that began inside the step between this island and another: the two were
           one island all along, and are redone as one from the step's start */
        bool any = false, *merge = c->merge;
        memset(merge, 0, (size_t)c->island_count * sizeof *merge);
        for (int q = 0; q < w->contact_count; ++q) {
            int a = w->shapes[w->contacts[q].geo.shape_a].body, b = w->shapes[w->contacts[q].geo.shape_b].body;
            int ia = a >= 0 ? c->island_of[a] : -1, ib = b >= 0 ? c->island_of[b] : -1;
            if (ia >= 0 && ib >= 0 && ia != ib && (ia == k || ib == k)) merge[ia] = merge[ib] = any = true;
        }
        if (any) islands_merge(c, w, merge);
    }
    if (several && st == TD_OK)
        /* the fixed bodies: the grains' loads, then each island's share in island order */
        for (int j = 0; j < c->fixed_count; ++j) {
            td_body_load *l = &w->load[c->fixed_list[j]];
            l->force = c->ext_force[c->fixed_list[j]], l->torque = c->ext_torque[c->fixed_list[j]];
            l->contact_force = v3_zero();
            for (int k = 0; k < c->island_count; ++k) {
                const td_body_load *sh = &c->islands[k]->fixed_share[j];
                l->force = v3_add(l->force, sh->force);
                l->torque = v3_add(l->torque, sh->torque);
                l->contact_force = v3_add(l->contact_force, sh->contact_force);
            }
        }
    for (int i = 0; i < w->body_count; ++i) {
        w->load[i].accel = v3_scale(v3_sub(w->state[i].v, v0[i]), 1.0 / H);
        w->load[i].alpha = v3_scale(v3_sub(w->state[i].w, w0[i]), 1.0 / H);
    }
    if (st != TD_OK) return st;
    w->time = t_begin + H;
    if (w->particles) dem_world_integrate(w);
    c->history_step = w->step + 1;
    return TD_OK;
}

/* ---- checkpoints ----------------------------------------------------------------------------------- */

/* The entries of a world-sized shared array that are this island's, gathered for a checkpoint or
   scattered back: its members' (bodies), or its elements' (those with a side among its blocks);
   every entry when it is the whole world. */
static int island_entries(const im_island *im, const td_world *w, bool elements, int32_t *idx)
{
    int n = 0;
    if (!elements) {
        if (!im->members)
            for (int i = 0; i < w->body_count; ++i) idx[n++] = i;
        else
            for (int k = 0; k < im->member_count; ++k) idx[n++] = im->members[k];
        return n;
    }
    for (int e = 0; e < w->element_count; ++e) {
        const td_element *el = &w->elements[e];
        bool mine = (el->a >= 0 && im->block_of[el->a] >= 0) || (el->b >= 0 && im->block_of[el->b] >= 0);
        if (!im->members || mine) idx[n++] = e;
    }
    return n;
}

static void out_gathered(td_state_out *out, const void *base, size_t elem, const int32_t *idx, int n)
{
    char *buf = td_alloc((size_t)(n > 0 ? n : 1) * elem);
    for (int k = 0; k < n; ++k) memcpy(buf + (size_t)k * elem, (const char *)base + (size_t)idx[k] * elem, elem);
    state_out_array(out, buf, elem, n);
    td_free(buf);
}

static void in_scattered(td_state_in *in, void *base, size_t elem, const int32_t *idx, int n, const char *field)
{
    char *buf = td_alloc((size_t)(n > 0 ? n : 1) * elem);
    state_in_array(in, buf, elem, n, field);
    if (state_in_ok(in))
        for (int k = 0; k < n; ++k) memcpy((char *)base + (size_t)idx[k] * elem, buf + (size_t)k * elem, elem);
    td_free(buf);
}

/* What carries over from one step to the next (docs/checkpoints.md): the BDF2 history, the step the
   history belongs to, the counters, the block pattern with the substep each block was last needed
   at (its order is the matrix's and so KLU's), the last factorisation with its modified-Newton
   flags, the error control's rates and level, and the soil's linearisation. The rest is rebuilt
   at every substep from the world. */
static void island_state_write(const im_island *im, const td_world *w, td_state_out *out)
{
    int32_t *idx = td_alloc((size_t)(w->body_count + w->element_count + 1) * sizeof *idx);
    state_out_i64(out, im->nd);
    int nb = island_entries(im, w, false, idx);
    out_gathered(out, im->sc->prev, sizeof *im->sc->prev, idx, nb);
    state_out_f64(out, im->h_prev);
    state_out_i64(out, im->history_step);
    state_out_u32(out, im->has_history);
    state_out_bytes(out, &im->stats, sizeof im->stats);
    state_out_array(out, im->col_start, sizeof *im->col_start, im->nd + 1);
    state_out_array(out, im->blk_row, sizeof *im->blk_row, im->blk_count);
    state_out_array(out, im->blk_used, sizeof *im->blk_used, im->blk_count);
    state_out_i64(out, im->pattern_clock);
    state_out_u32(out, im->is_analysed);
    state_out_u32(out, im->has_factor);
    state_out_f64(out, im->factor_hb);
    state_out_array(out, im->Ax, sizeof *im->Ax, im->Ax ? im->nnz : 0);
    linsolve_state_write(im->ls, out);
    /* the last two accepted substeps' rates (error control, first iterate) and the level the next step starts at */
    state_out_u32(out, im->has_rates);
    state_out_i64(out, im->level_carry);
    state_out_array(out, im->acc0, sizeof *im->acc0, im->nd);
    state_out_array(out, im->tq0, sizeof *im->tq0, im->nd);
    state_out_u32(out, im->has_rates_m1);
    state_out_array(out, im->acc_m1, sizeof *im->acc_m1, im->nd);
    state_out_array(out, im->tq_m1, sizeof *im->tq_m1, im->nd);
    /* the soil's linearisation: the next substep's first iterations run on it */
    state_out_u32(out, im->has_soil_base);
    state_out_array(out, im->sc->soil_lin, sizeof *im->sc->soil_lin, im->sc->soil_lin ? w->body_count : 0);
    /* the elements' pair Jacobians that the next assemblies may take again */
    int ne = im->has_element_jac ? island_entries(im, w, true, idx) : 0;
    state_out_u32(out, im->has_element_jac);
    state_out_i64(out, im->element_jac_age);
    out_gathered(out, im->sc->pairs, sizeof *im->sc->pairs, idx, ne);
    out_gathered(out, im->sc->pair_used, sizeof *im->sc->pair_used, idx, ne);
    td_free(idx);
}

static td_status island_state_read_rest(im_island *im, const td_world *w, td_state_in *in, int32_t *idx, td_error *err);

static td_status island_state_read(im_island *im, const td_world *w, td_state_in *in, td_error *err)
{
    if (state_in_count(in, 0, INT32_MAX, "implicit.dynamic_bodies") != im->nd && state_in_ok(in))
        state_in_fail(in, "implicit: another count of dynamic bodies than the case's %d", im->nd);
    int32_t *idx = td_alloc((size_t)(w->body_count + w->element_count + 1) * sizeof *idx);
    int nb = island_entries(im, w, false, idx);
    in_scattered(in, im->sc->prev, sizeof *im->sc->prev, idx, nb, "implicit.history");
    td_status st = island_state_read_rest(im, w, in, idx, err);
    td_free(idx);
    return st;
}

static td_status island_state_read_rest(im_island *im, const td_world *w, td_state_in *in, int32_t *idx, td_error *err)
{
    im->h_prev = state_in_f64(in);
    im->history_step = state_in_i64(in);
    im->has_history = state_in_u32(in) != 0;
    state_in_bytes(in, &im->stats, sizeof im->stats);
    state_in_array(in, im->col_start, sizeof *im->col_start, im->nd + 1, "implicit.pattern_columns");
    int64_t blocks = 0;
    int32_t *rows = state_in_array_alloc(in, sizeof(int32_t), (int64_t)im->nd * im->nd, &blocks, "implicit.pattern_rows");
    int64_t used_count = 0;
    int64_t *used = state_in_array_alloc(in, sizeof(int64_t), (int64_t)im->nd * im->nd, &used_count, "implicit.pattern_used");
    int64_t clock = state_in_i64(in);
    bool is_analysed = state_in_u32(in) != 0;
    bool has_factor = state_in_u32(in) != 0;
    double factor_hb = state_in_f64(in);
    /* the pattern must be a CSC of nd block columns with rows in [0, nd), sorted in each column */
    bool ok = state_in_ok(in) && im->col_start[0] == 0 && im->col_start[im->nd] == blocks && used_count == blocks;
    for (int c = 0; ok && c < im->nd; ++c)  /* every column's range within the rows, before any is read */
        if (im->col_start[c + 1] < im->col_start[c] || im->col_start[c + 1] > blocks) ok = false;
    for (int c = 0; ok && c < im->nd; ++c) {
        for (int k = im->col_start[c]; ok && k < im->col_start[c + 1]; ++k)
            if (rows[k] < 0 || rows[k] >= im->nd || (k > im->col_start[c] && rows[k] <= rows[k - 1])) ok = false;
    }
    if (!ok) {
        td_free(rows);
        td_free(used);
        memset(im->col_start, 0, (size_t)(im->nd + 1) * sizeof *im->col_start);
        if (state_in_ok(in)) state_in_fail(in, "implicit: the Jacobian's block pattern is not a valid one");
        return TD_ERR_INPUT;
    }
    td_free(im->blk_row);
    td_free(im->blk_used);
    im->blk_row = rows;
    im->blk_used = used;
    im->pattern_clock = clock;
    im->blk_count = im->blk_capacity = (int)blocks;
    pattern_scalar(im);
    int64_t nnz = 0;
    double *Ax = state_in_array_alloc(in, sizeof(double), im->nnz, &nnz, "implicit.jacobian");
    if (state_in_ok(in) && nnz != 0 && nnz != im->nnz) state_in_fail(in, "implicit: the Jacobian's values do not fit its pattern");
    if (!state_in_ok(in)) {
        td_free(Ax);
        return TD_ERR_INPUT;
    }
    if (Ax) memcpy(im->Ax, Ax, (size_t)nnz * sizeof *Ax);
    td_free(Ax);
    const double *values = solve_values(im);
    td_status st = linsolve_state_read(im->ls, in, is_analysed && im->nd > 0, im->n_solve, im->planar ? im->Rp : im->Ap,
                                       im->planar ? im->Ri : im->Ai, values, err);
    if (st != TD_OK) return st;
    im->is_analysed = is_analysed && im->nd > 0;
    im->has_factor = has_factor;
    im->factor_hb = factor_hb;
    im->has_rates = state_in_u32(in) != 0;
    im->level_carry = (int)state_in_count(in, 0, IMPLICIT_LEVELS, "implicit.level");
    state_in_array(in, im->acc0, sizeof *im->acc0, im->nd, "implicit.rates");
    state_in_array(in, im->tq0, sizeof *im->tq0, im->nd, "implicit.torques");
    im->has_rates_m1 = state_in_u32(in) != 0;
    state_in_array(in, im->acc_m1, sizeof *im->acc_m1, im->nd, "implicit.rates_before");
    state_in_array(in, im->tq_m1, sizeof *im->tq_m1, im->nd, "implicit.torques_before");
    im->has_soil_base = state_in_u32(in) != 0;
    state_in_array(in, im->sc->soil_lin, sizeof *im->sc->soil_lin, im->sc->soil_lin ? w->body_count : 0,
                   "implicit.soil_linearisation");
    im->has_element_jac = state_in_u32(in) != 0;
    im->element_jac_age = (int)state_in_count(in, 0, IMPLICIT_ELEMENT_JAC_REUSE, "implicit.element_jacobian_age");
    int ne = im->has_element_jac ? island_entries(im, w, true, idx) : 0;
    if (w->element_count > im->sc->pair_capacity) {
        im->sc->pairs = td_realloc(im->sc->pairs, (size_t)w->element_count * sizeof *im->sc->pairs);
        im->sc->pair_used = td_realloc(im->sc->pair_used, (size_t)w->element_count * sizeof *im->sc->pair_used);
        im->sc->pair_capacity = w->element_count;
    }
    in_scattered(in, im->sc->pairs, sizeof *im->sc->pairs, idx, ne, "implicit.element_jacobians");
    in_scattered(in, im->sc->pair_used, sizeof *im->sc->pair_used, idx, ne, "implicit.element_jacobians_used");
    if (!state_in_ok(in)) return TD_ERR_INPUT;
    return TD_OK;
}

/* The container: whether the contact set is the world's, the retired totals, then each island
   as its member list (-1: every body, the one-island world) and its integrator. */
void implicit_state_write(const td_implicit *c, const td_world *w, td_state_out *out)
{
    state_out_u32(out, c->has_history);
    state_out_i64(out, c->history_step);
    state_out_bytes(out, &c->retired, sizeof c->retired);
    state_out_i64(out, c->island_count);
    for (int k = 0; k < c->island_count; ++k) {
        const im_island *im = c->islands[k];
        state_out_i64(out, im->members ? im->member_count : -1);
        if (im->members) state_out_array(out, im->members, sizeof *im->members, im->member_count);
        island_state_write(im, w, out);
    }
}

td_status implicit_state_read(td_implicit *c, const td_world *w, td_state_in *in, td_error *err)
{
    islands_clear(c);
    for (int i = 0; i < w->body_count; ++i) c->island_of[i] = -1;
    c->has_history = state_in_u32(in) != 0;
    c->history_step = state_in_i64(in);
    state_in_bytes(in, &c->retired, sizeof c->retired);
    int count = (int)state_in_count(in, 0, w->body_count > 0 ? w->body_count : 1, "implicit.islands");
    if (!state_in_ok(in)) return TD_ERR_INPUT;
    TD_RESERVE(c->islands, c->island_capacity, count > 0 ? count : 1);
    for (int k = 0; k < count; ++k) {
        int64_t m = state_in_i64(in);
        int32_t *members = NULL;
        if (state_in_ok(in) && m >= 0) {
            int64_t got = 0;
            members = state_in_array_alloc(in, sizeof *members, w->body_count, &got, "implicit.island_members");
            /* ascending bodies of this world that move, each in one island */
            bool ok = state_in_ok(in) && got == m && m > 0;
            for (int64_t j = 0; ok && j < m; ++j) {
                int b = members[j];
                ok = b >= 0 && b < w->body_count && w->bodies[b].kind != TD_BODY_FIXED && c->island_of[b] < 0 &&
                     (j == 0 || b > members[j - 1]);
                if (ok) c->island_of[b] = k;
            }
            if (!ok && state_in_ok(in))
                state_in_fail(in, "implicit: island %d's members are not bodies of this case", k);
        } else if (state_in_ok(in) && (m != -1 || count != 1)) {
            state_in_fail(in, "implicit: island %d has no member list", k);
        }
        if (!state_in_ok(in)) {
            td_free(members);
            return TD_ERR_INPUT;
        }
        c->islands[k] =
            island_create(w, members, (int)(m > 0 ? m : 0), &c->sc, c->ext_force, c->ext_torque, c->fixed_count);
        c->island_count = k + 1;
        td_free(members);
        if (m < 0)
            for (int i = 0; i < w->body_count; ++i) c->island_of[i] = w->bodies[i].kind == TD_BODY_FIXED ? -1 : 0;
        td_status st = island_state_read(c->islands[k], w, in, err);
        if (st != TD_OK) return st;
    }
    return TD_OK;
}

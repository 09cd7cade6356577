/* src/dem/particles_neighbour.c: the neighbour list of a particle system: cells, the Verlet half list
 * and the tangential history carried over by tag pair (particles.h; layout particles_internal.h).
 *
 * Rebuild, in order (particles_rebuild):
 *   1. the current list becomes the previous one (pointers swapped: nothing copied);
 *   2. wrap positions into the box on periodic axes;
 *   3. size the cell grid (cells >= the largest cut-off 2 r_max + skin);
 *   4. counting sort of the particles by cell (stable, so the order depends only on positions and
 *      the previous order, never on threads) and permutation of every per-particle array;
 *   5. half pair list by the 27-cell stencil, j > i: counted per particle, prefix-summed, filled
 *      (both passes parallel over particles, each writing only its own range);
 *   6. chunks and the transpose of the pairs between them (particles_chunk.c);
 *   7. history carried over: the sort's permutation gives each new pair's two particles their old
 *      indices a < b, and the old row a (a few pairs) is scanned for b. This replaced a list of
 *      (tag pair, spring) keys saved, sorted and binary-searched at every rebuild, which cost 4x
 *      the pair forces of a step in a flowing bed (a blade through a soil bin rebuilds every ~8
 *      steps); the springs carried over are the same values, so the same bits.
 */
#include "particles_internal.h"

#include <omp.h>
#include <stdlib.h>
#include <string.h>

/* Step 1: the current list (rows, partners, springs) becomes the previous one, and the previous
   one's storage is reused for the new list. */
static void particles_swap_lists(td_particles *ps)
{
    int32_t *ti = ps->prev_start;
    ps->prev_start = ps->pair_start, ps->pair_start = ti;
    ti = ps->prev_j, ps->prev_j = ps->pair_j, ps->pair_j = ti;
    double *td = ps->prev_history;
    ps->prev_history = ps->pair_history, ps->pair_history = td;
    td = ps->prev_roll, ps->prev_roll = ps->pair_roll, ps->pair_roll = td;
    int64_t c = ps->prev_capacity;
    ps->prev_capacity = ps->pair_capacity, ps->pair_capacity = c;
    ps->prev_count = ps->pair_count > 0 ? ps->list_count : 0;
}

static inline int particles_cell_coord(double x, double lo, double size, int n)
{
    /* clamped: the map is monotone, so particles within a cut-off stay in the same or adjacent
       cells even outside the box on a non-periodic axis */
    double c = floor((x - lo) / size);
    if (!(c >= 0.0)) return 0;
    if (c >= n) return n - 1;
    return (int)c;
}

/* Cell index of cell coordinates c (x, y, z) in the grid's axis order (particles_rebuild, step 3). */
static inline int particles_cell_index(const td_particles *ps, const int c[3])
{
    const int *o = ps->cell_order, *n = ps->cells;
    return (c[o[0]] * n[o[1]] + c[o[1]]) * n[o[2]] + c[o[2]];
}

/* Cell coordinate k on axis a shifted by d: false when it leaves a non-periodic grid. A periodic axis
   has at least 3 cells (particles_add), so the 27-cell stencil visits no cell twice. */
static inline bool particles_stencil_axis(const td_particles *ps, int a, int k, int d, int *out)
{
    int n = ps->cells[a];
    k += d;
    if (k < 0 || k >= n) {
        bool periodic = a == 0 ? ps->spec.periodic_x : a == 1 ? ps->spec.periodic_y : false;
        if (!periodic || n < 3) return false;
        k = (k + n) % n;
    }
    *out = k;
    return true;
}

/* The partner ranges of the particles of one cell: the index ranges of its 27-cell stencil in the
   stencil's order (slowest axis outermost), without those that lie wholly before the cell's first
   particle (they hold no j > i for any i of the cell), and ranges that continue one another merged
   (cells along the fastest axis are consecutive: 27 ranges become about 5). Visiting the ranges in
   order is visiting the stencil's cells in order: the same partners in the same order. */
typedef struct td_stencil_ranges {
    int cell;                  /* the cell they are for */
    int count;
    int32_t start[27], end[27];
} td_stencil_ranges;

static void particles_stencil_ranges(const td_particles *ps, const int c[3], int cell, td_stencil_ranges *r)
{
    const int *o = ps->cell_order;
    const int32_t first = ps->cell_start[cell];
    int q[3];
    r->cell = cell;
    r->count = 0;
    for (int d0 = -1; d0 <= 1; ++d0) {
        if (!particles_stencil_axis(ps, o[0], c[o[0]], d0, &q[o[0]])) continue;
        for (int d1 = -1; d1 <= 1; ++d1) {
            if (!particles_stencil_axis(ps, o[1], c[o[1]], d1, &q[o[1]])) continue;
            for (int d2 = -1; d2 <= 1; ++d2) {
                if (!particles_stencil_axis(ps, o[2], c[o[2]], d2, &q[o[2]])) continue;
                int k = particles_cell_index(ps, q);
                int32_t j0 = ps->cell_start[k], j1 = ps->cell_start[k + 1];
                if (j1 <= first + 1) continue;  /* every j <= first <= i */
                if (r->count > 0 && r->end[r->count - 1] == j0) {
                    r->end[r->count - 1] = j1;
                } else {
                    r->start[r->count] = j0, r->end[r->count] = j1;
                    r->count++;
                }
            }
        }
    }
}

/* Pairs of particle i (r: the ranges of its cell): the partners written to out while there is room
   (limit), the count returned (more than limit: call again with more room). Partners come in the
   stencil's order, ascending index but across a periodic seam. */
static int particles_pairs_of(const td_particles *ps, int i, const td_stencil_ranges *r, int32_t *out, int limit)
{
    const td_particles_spec *s = &ps->spec;
    double px = s->periodic_x ? s->hi.x - s->lo.x : 0.0, py = s->periodic_y ? s->hi.y - s->lo.y : 0.0;
    double xi = ps->x[i], yi = ps->y[i], zi = ps->z[i], ri = ps->radius[i] + s->skin;
    const double *x = ps->x, *y = ps->y, *z = ps->z, *rad = ps->radius;
    int n = 0;
    for (int k = 0; k < r->count; ++k) {
        int j0 = r->start[k] > i ? r->start[k] : i + 1, j1 = r->end[k];
        for (int j = j0; j < j1; ++j) {
            double ex = dem_min_image(x[j] - xi, px), ey = dem_min_image(y[j] - yi, py);
            double ez = z[j] - zi, rc = ri + rad[j];
            if (ex * ex + ey * ey + ez * ez < rc * rc) {
                if (n < limit) out[n] = j;
                ++n;
            }
        }
    }
    return n;
}

/* The coordinates of cell k (the inverse of particles_cell_index). */
static void particles_cell_coords(const td_particles *ps, int k, int c[3])
{
    const int *o = ps->cell_order, *n = ps->cells;
    c[o[2]] = k % n[o[2]];
    k /= n[o[2]];
    c[o[1]] = k % n[o[1]];
    c[o[0]] = k / n[o[1]];
}

/* Step 2: positions wrapped into the box on the periodic axes. */
static void particles_wrap_all(td_particles *ps)
{
    const td_particles_spec *s = &ps->spec;
    const int n = ps->count;
    const double lx = s->hi.x - s->lo.x, ly = s->hi.y - s->lo.y;
    if (s->periodic_x)
        for (int i = 0; i < n; ++i) ps->x[i] = particles_wrap(ps->x[i], s->lo.x, lx);
    if (s->periodic_y)
        for (int i = 0; i < n; ++i) ps->y[i] = particles_wrap(ps->y[i], s->lo.y, ly);
}

/* Step 3: the grid, its axis order and cell_start's room; returns the cell count. */
static int particles_grid(td_particles *ps)
{
    const td_particles_spec *s = &ps->spec;
    const int n = ps->count;
    /* on a non-periodic axis the cells may grow to cap the grid at a few per particle */
    ps->cutoff = 2.0 * ps->r_max + s->skin;
    double len[3] = {s->hi.x - s->lo.x, s->hi.y - s->lo.y, s->hi.z - s->lo.z};
    for (int a = 0; a < 3; ++a) ps->cells[a] = particles_cells_along(len[a], ps->cutoff);
    int64_t cap = 4 * (int64_t)n + 4096;
    while ((int64_t)ps->cells[0] * ps->cells[1] * ps->cells[2] > cap) {
        int a = 2;  /* shrink the non-periodic axes first: z, then x/y when they are not periodic */
        if (ps->cells[2] <= 1 || (!s->periodic_x && ps->cells[0] > ps->cells[2])) a = 0;
        if (a == 0 && (s->periodic_x || ps->cells[0] <= 1)) a = 1;
        if (a == 1 && (s->periodic_y || ps->cells[1] <= 1)) break;
        ps->cells[a] = (ps->cells[a] + 1) / 2;
    }
    for (int a = 0; a < 3; ++a) ps->cell_size[a] = len[a] / ps->cells[a];
    /* axis order of the cell index: the axis the particles span in the fewest cells runs fastest
       (in a bed, z: a column of cells is contiguous), so that a row's partners lie within about
       one plane of the two fastest axes: a window that stays in cache while the rows sweep it */
    double lo3[3] = {INFINITY, INFINITY, INFINITY}, hi3[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int i = 0; i < n; ++i) {
        double q[3] = {ps->x[i], ps->y[i], ps->z[i]};
        for (int a = 0; a < 3; ++a) lo3[a] = fmin(lo3[a], q[a]), hi3[a] = fmax(hi3[a], q[a]);
    }
    int span[3];
    const double lo_box[3] = {s->lo.x, s->lo.y, s->lo.z};
    for (int a = 0; a < 3; ++a)
        span[a] = particles_cell_coord(hi3[a], lo_box[a], ps->cell_size[a], ps->cells[a]) -
                  particles_cell_coord(lo3[a], lo_box[a], ps->cell_size[a], ps->cells[a]) + 1;
    int order3[3] = {2, 1, 0};  /* ties: z slowest, then y, then x */
    for (int u = 0; u < 3; ++u)
        for (int v = u + 1; v < 3; ++v)
            if (span[order3[v]] > span[order3[u]]) {
                int t = order3[u];
                order3[u] = order3[v], order3[v] = t;
            }
    for (int a = 0; a < 3; ++a) ps->cell_order[a] = order3[a];
    int ncell = ps->cells[0] * ps->cells[1] * ps->cells[2];
    if (ncell + 1 > ps->cell_capacity) {
        ps->cell_capacity = ncell + 1;
        ps->cell_start = td_realloc(ps->cell_start, (size_t)ps->cell_capacity * sizeof(int32_t));
    }
    return ncell;
}

/* Step 4: counting sort by cell (stable) and the permutation of every per-particle array. */
static void particles_sort(td_particles *ps, int ncell)
{
    const td_particles_spec *s = &ps->spec;
    const int n = ps->count;
    int32_t *cell = ps->scratch_cell, *order = ps->scratch_order;
    memset(ps->cell_start, 0, (size_t)(ncell + 1) * sizeof(int32_t));
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; ++i) {
        int c[3] = {particles_cell_coord(ps->x[i], s->lo.x, ps->cell_size[0], ps->cells[0]),
                    particles_cell_coord(ps->y[i], s->lo.y, ps->cell_size[1], ps->cells[1]),
                    particles_cell_coord(ps->z[i], s->lo.z, ps->cell_size[2], ps->cells[2])};
        cell[i] = particles_cell_index(ps, c);
    }
    for (int i = 0; i < n; ++i) ps->cell_start[cell[i] + 1]++;
    for (int c = 0; c < ncell; ++c) ps->cell_start[c + 1] += ps->cell_start[c];
    int32_t *fill = ps->scratch_count;  /* next free slot per cell; ncell may exceed n: use a copy */
    if (ncell + 1 > ps->capacity + 1) fill = td_alloc((size_t)(ncell + 1) * sizeof(int32_t));
    memcpy(fill, ps->cell_start, (size_t)(ncell + 1) * sizeof(int32_t));
    for (int i = 0; i < n; ++i) order[fill[cell[i]]++] = i;
    if (fill != ps->scratch_count) td_free(fill);

    double **d[TD_DEM_D_ARRAYS];
    int32_t **ia[TD_DEM_I_ARRAYS];
    particles_double_arrays(ps, d);
    particles_int_arrays(ps, ia);
    for (int k = 0; k < TD_DEM_D_ARRAYS; ++k) {
        double *src = *d[k], *dst = ps->scratch_d;
#pragma omp parallel for schedule(static)
        for (int i = 0; i < n; ++i) dst[i] = src[order[i]];
        *d[k] = dst;
        ps->scratch_d = src;
    }
    for (int k = 0; k < TD_DEM_I_ARRAYS; ++k) {
        int32_t *src = *ia[k], *dst = ps->scratch_i;
#pragma omp parallel for schedule(static)
        for (int i = 0; i < n; ++i) dst[i] = src[order[i]];
        *ia[k] = dst;
        ps->scratch_i = src;
    }
    for (int w = 0; w < ps->wall_count; ++w) {
        double *src = ps->wall_history[w], *dst = ps->scratch_d3;
        for (int i = 0; i < n; ++i) memcpy(dst + 3 * i, src + 3 * (int64_t)order[i], 3 * sizeof(double));
        ps->wall_history[w] = dst;
        ps->scratch_d3 = src;
        src = ps->wall_roll[w], dst = ps->scratch_d3;
        for (int i = 0; i < n; ++i) memcpy(dst + 3 * i, src + 3 * (int64_t)order[i], 3 * sizeof(double));
        ps->wall_roll[w] = dst;
        ps->scratch_d3 = src;
    }
    if (ps->slot_wall) {
        /* the body-wall slots, one slot column at a time through the 3-per-particle scratch */
        for (int k = 0; k < TD_DEM_BODY_SLOTS; ++k) {
            int32_t *iw = ps->scratch_i;  /* free again: the int arrays are permuted */
            for (int i = 0; i < n; ++i) iw[i] = ps->slot_wall[TD_DEM_BODY_SLOTS * (int64_t)order[i] + k];
            for (int i = 0; i < n; ++i) ps->slot_wall[TD_DEM_BODY_SLOTS * (int64_t)i + k] = iw[i];
            for (int a = 0; a < (ps->slot_roll ? 2 : 1); ++a) {
                double *src = a == 0 ? ps->slot_h : ps->slot_roll, *dst = ps->scratch_d3;
                for (int i = 0; i < n; ++i)
                    memcpy(dst + 3 * i, src + 3 * (TD_DEM_BODY_SLOTS * (int64_t)order[i] + k), 3 * sizeof(double));
                for (int i = 0; i < n; ++i)
                    memcpy(src + 3 * (TD_DEM_BODY_SLOTS * (int64_t)i + k), dst + 3 * i, 3 * sizeof(double));
            }
        }
    }
    for (int i = 0; i < n; ++i) ps->index_of_tag[ps->tag[i]] = i;
}

void particles_reserve_pairs(td_particles *ps, int64_t total)
{
    if (total > ps->pair_capacity) {
        int64_t pc = ps->pair_capacity ? ps->pair_capacity : 1024;
        while (pc < total) pc *= 2;
        pc += pc / 8;
        /* realloc would copy the contents: the new list overwrites them all */
        td_free(ps->pair_j), td_free(ps->pair_history), td_free(ps->pair_roll);
        ps->pair_j = td_alloc((size_t)pc * sizeof(int32_t));
        ps->pair_history = td_alloc((size_t)pc * 3 * sizeof(double));
        ps->pair_roll = NULL;
        ps->pair_capacity = pc;
    }
    if (ps->rolling && !ps->pair_roll) ps->pair_roll = td_alloc((size_t)ps->pair_capacity * 3 * sizeof(double));
    if (total > ps->touch_capacity) {
        int64_t pc = ps->pair_capacity;
        ps->pair_slot = td_realloc(ps->pair_slot, (size_t)pc * sizeof(int32_t));
        ps->pair_touch = td_realloc(ps->pair_touch, (size_t)pc);
        ps->touch_capacity = pc;
    }
}

/* Step 5: the half list in one pass over the stencil: each thread lists the partners of a
   contiguous range of particles into its own buffer (kept between rebuilds), then the ranges are
   copied in order. The list is the same for any number of threads; a counting pass followed by a
   filling pass ran the stencil twice (the larger part of a rebuild). */
static void particles_half_list(td_particles *ps)
{
    const int n = ps->count;
    int32_t *cnt = ps->scratch_count;
    int nt = omp_get_max_threads();
    nt = nt < TD_DEM_LIST_THREADS ? nt : TD_DEM_LIST_THREADS;
    int64_t range_pairs[TD_DEM_LIST_THREADS] = {0};
#pragma omp parallel num_threads(nt)
    {
        int t = omp_get_thread_num(), nth = omp_get_num_threads();
        int i0 = (int)((int64_t)n * t / nth), i1 = (int)((int64_t)n * (t + 1) / nth);
        int64_t used = 0;
        td_stencil_ranges r;
        r.cell = -1;
        for (int i = i0; i < i1; ++i) {
            int cell = ps->scratch_cell[ps->scratch_order[i]];  /* the sort's cell of i */
            if (cell != r.cell) {  /* sorted by cell: once per cell */
                int c[3];
                particles_cell_coords(ps, cell, c);
                particles_stencil_ranges(ps, c, cell, &r);
            }
            if (ps->list_buf_capacity[t] - used < 256) {
                ps->list_buf_capacity[t] = 2 * ps->list_buf_capacity[t] + 256;
                ps->list_buf[t] = td_realloc(ps->list_buf[t], (size_t)ps->list_buf_capacity[t] * sizeof(int32_t));
            }
            int room = (int)(ps->list_buf_capacity[t] - used < INT32_MAX ? ps->list_buf_capacity[t] - used : INT32_MAX);
            int k = particles_pairs_of(ps, i, &r, ps->list_buf[t] + used, room);
            if (k > room) {  /* a crowded particle: room for it, and again */
                ps->list_buf_capacity[t] = used + k + 4096;
                ps->list_buf[t] = td_realloc(ps->list_buf[t], (size_t)ps->list_buf_capacity[t] * sizeof(int32_t));
                particles_pairs_of(ps, i, &r, ps->list_buf[t] + used, k);
            }
            cnt[i] = k;
            used += k;
        }
        range_pairs[t] = used;
    }
    int64_t total = 0;
    for (int i = 0; i < n; ++i) {
        ps->pair_start[i] = (int32_t)total;
        total += cnt[i];
    }
    ps->pair_start[n] = (int32_t)total;
    TD_ASSERT(total < INT32_MAX);
    particles_reserve_pairs(ps, total);
    ps->pair_count = total;
#pragma omp parallel num_threads(nt)
    {
        int t = omp_get_thread_num(), nth = omp_get_num_threads();
        int i0 = (int)((int64_t)n * t / nth);
        if (i0 < n && range_pairs[t] > 0)
            memcpy(ps->pair_j + ps->pair_start[i0], ps->list_buf[t], (size_t)range_pairs[t] * sizeof(int32_t));
    }
}

/* Step 7: each new pair's spring and rolling torque from the previous list (zero if the pair is
   new). order[new] = old index (the sort's permutation); the old half list has the pair in the row
   of the smaller old index a, oriented a -> b: the same orientation or its negative. Springs that
   were zero come back as +0.0, as the key list gave them. */
static void particles_restore_history(td_particles *ps)
{
    const int n = ps->count, prev_n = ps->prev_count;
    const int32_t *order = ps->scratch_order, *ps0 = ps->prev_start, *pj0 = ps->prev_j;
    const double *h0 = ps->prev_history, *m0 = ps->prev_roll;
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; ++i) {
        int oi = order[i];
        for (int64_t p = ps->pair_start[i]; p < ps->pair_start[i + 1]; ++p) {
            int oj = order[ps->pair_j[p]];
            double hs[3] = {0.0, 0.0, 0.0}, ms[3] = {0.0, 0.0, 0.0};
            if (oi < prev_n && oj < prev_n) {
                int a = oi < oj ? oi : oj, b = oi < oj ? oj : oi;
                for (int64_t q = ps0[a]; q < ps0[a + 1]; ++q) {
                    if (pj0[q] != b) continue;
                    const double *h = h0 + 3 * q, *m = m0 ? m0 + 3 * q : hs;
                    if (h[0] == 0.0 && h[1] == 0.0 && h[2] == 0.0 && m[0] == 0.0 && m[1] == 0.0 && m[2] == 0.0) break;
                    double sign = oi == a ? 1.0 : -1.0;  /* the spring is s_b - s_a: swapping a, b negates it */
                    for (int k = 0; k < 3; ++k) hs[k] = sign * h[k];
                    if (m0) for (int k = 0; k < 3; ++k) ms[k] = sign * m[k];  /* the couple on the other side */
                    break;
                }
            }
            double *h = ps->pair_history + 3 * p;
            h[0] = hs[0], h[1] = hs[1], h[2] = hs[2];
            if (ps->pair_roll) {
                double *m = ps->pair_roll + 3 * p;
                m[0] = ms[0], m[1] = ms[1], m[2] = ms[2];
            }
            ps->pair_touch[p] = 1;  /* slot not yet written: the first step writes it */
        }
    }
}

void particles_rebuild(td_particles *ps)
{
    int n = ps->count;
    ps->rebuilds++;
    ps->needs_rebuild = false;
    if (n == 0) {
        ps->pair_count = 0;
        ps->list_count = 0;
        return;
    }
    particles_swap_lists(ps);                      /* 1 */
    particles_wrap_all(ps);                        /* 2 */
    particles_sort(ps, particles_grid(ps));        /* 3, 4 */
    particles_half_list(ps);                       /* 5 */
    particles_build_chunks(ps);                    /* 6 */
    particles_restore_history(ps);                 /* 7 */
    ps->list_count = n;
    memcpy(ps->x0, ps->x, (size_t)n * sizeof(double));
    memcpy(ps->y0, ps->y, (size_t)n * sizeof(double));
    memcpy(ps->z0, ps->z, (size_t)n * sizeof(double));
}

void particles_update_neighbours(td_particles *ps)
{
    if (!ps->needs_rebuild && ps->has_moved2) {
        double half = 0.5 * ps->spec.skin;
        if (!(ps->moved2 <= half * half)) ps->needs_rebuild = true;
    } else if (!ps->needs_rebuild) {
        /* largest displacement since the last rebuild: a max is exact in any order */
        double m2 = 0.0;
        const double *x = ps->x, *y = ps->y, *z = ps->z, *x0 = ps->x0, *y0 = ps->y0, *z0 = ps->z0;
#pragma omp parallel for simd schedule(static) reduction(max : m2)
        for (int i = 0; i < ps->count; ++i) {
            double dx = x[i] - x0[i], dy = y[i] - y0[i], dz = z[i] - z0[i];
            double d2 = dx * dx + dy * dy + dz * dz;
            m2 = d2 > m2 ? d2 : m2;
        }
        double half = 0.5 * ps->spec.skin;
        if (!(m2 <= half * half)) ps->needs_rebuild = true;
    }
    ps->has_moved2 = false;
    if (ps->needs_rebuild) particles_rebuild(ps);
}

/* src/dem/particles.c: the storage of a particle system (particles.h; layout particles_internal.h):
 * the SoA arrays in one staggered slab, their growth, adding and reading back particles, energy,
 * the counters and views, and the memory figure. Materials: particles_material.c; the neighbour
 * list: particles_neighbour.c; chunks: particles_chunk.c.
 */
#include "particles_internal.h"

#include <stdlib.h>
#include <string.h>

enum { TD_DEM_STAGGER = 37 * 64 };

void particles_double_arrays(td_particles *ps, double **out[TD_DEM_D_ARRAYS])
{
    double **a[TD_DEM_D_ARRAYS] = {&ps->x, &ps->y, &ps->z, &ps->vx, &ps->vy, &ps->vz, &ps->wx, &ps->wy,
                                   &ps->wz, &ps->fx, &ps->fy, &ps->fz, &ps->tx, &ps->ty, &ps->tz,
                                   &ps->radius, &ps->inv_mass, &ps->inv_inertia, &ps->x0, &ps->y0, &ps->z0};
    memcpy(out, a, sizeof a);
}

void particles_int_arrays(td_particles *ps, int32_t **out[TD_DEM_I_ARRAYS])
{
    out[0] = &ps->material;
    out[1] = &ps->tag;
}

td_particles_spec td_particles_spec_default(void)
{
    td_particles_spec s;
    memset(&s, 0, sizeof s);
    s.dt = 1e-5;
    s.gravity = v3(0.0, 0.0, -9.81);
    s.lo = v3(-1.0, -1.0, -1.0);
    s.hi = v3(1.0, 1.0, 1.0);
    s.skin = 1e-3;
    return s;
}

td_particles *particles_create(const td_particles_spec *spec)
{
    td_particles *ps = td_calloc(1, sizeof *ps);
    ps->spec = *spec;
    ps->needs_rebuild = true;
    ps->pair_start = td_calloc(1, sizeof *ps->pair_start);
    ps->prev_start = td_calloc(1, sizeof *ps->prev_start);
    ps->rev_start = td_calloc(1, sizeof *ps->rev_start);
    return ps;
}

void particles_destroy(td_particles *ps)
{
    if (!ps) return;
    int32_t **n[TD_DEM_I_ARRAYS];
    particles_int_arrays(ps, n);
    td_free(ps->d_slab);  /* every double array */
    for (int k = 0; k < TD_DEM_I_ARRAYS; ++k) td_free(*n[k]);
    for (int w = 0; w < TD_DEM_WALL_MAX; ++w) td_free(ps->wall_history[w]), td_free(ps->wall_roll[w]);
    for (int w = 0; w < ps->wall_count; ++w)
        td_free(ps->walls[w].mesh_local), td_free(ps->walls[w].mesh_world), td_free(ps->walls[w].mesh_triangles),
            td_free(ps->walls[w].mesh_bins);
    td_free(ps->index_of_tag);
    td_free(ps->pair_first);
    td_free(ps->block_reach);
    td_free(ps->block_first);
    td_free(ps->chunk_claim);
    td_free(ps->chunk_done);
    td_free(ps->chunk_deferred);
    td_free(ps->chunk_deferred_f);
    td_free(ps->chunk_force);
    td_free(ps->chunk_ring);
    td_free(ps->chunk_deferred_count);
    td_free(ps->pair_start);
    td_free(ps->pair_j);
    td_free(ps->rev_start);
    td_free(ps->rev_pair);
    td_free(ps->pair_history);
    td_free(ps->pair_roll);
    td_free(ps->pair_force);
    td_free(ps->slot_couple);
    td_free(ps->pair_slot);
    td_free(ps->pair_touch);
    td_free(ps->cell_start);
    td_free(ps->scratch_cell);
    td_free(ps->scratch_order);
    td_free(ps->scratch_i);
    td_free(ps->scratch_d3);
    td_free(ps->scratch_count);
    td_free(ps->prev_start);
    td_free(ps->prev_j);
    td_free(ps->prev_history);
    td_free(ps->prev_roll);
    for (int t = 0; t < TD_DEM_LIST_THREADS; ++t) td_free(ps->list_buf[t]);
    td_free(ps->block_wall);
    for (int w = 0; w < ps->body_wall_count; ++w)
        td_free(ps->body_walls[w].mesh_local), td_free(ps->body_walls[w].mesh_world),
            td_free(ps->body_walls[w].mesh_triangles), td_free(ps->body_walls[w].mesh_bins);
    td_free(ps->body_walls);
    td_free(ps->body_geom);
    td_free(ps->body_wall_box);
    td_free(ps->body_near);
    td_free(ps->body_near_images);
    td_free(ps->body_block_shift);
    td_free(ps->slot_wall);
    td_free(ps->slot_h);
    td_free(ps->slot_roll);
    td_free(ps->body_block_box);
    td_free(ps->body_block_start);
    td_free(ps->body_block_wall);
    td_free(ps->body_block_sum);
    td_free(ps->body_block_live);
    td_free(ps->body_block_overflow);
    td_free(ps);
}

static void particles_grow(td_particles *ps, int need)
{
    if (need <= ps->capacity) return;
    int cap = ps->capacity ? ps->capacity : 64;
    while (cap < need) cap *= 2;
    double **d[TD_DEM_D_ARRAYS];
    int32_t **n[TD_DEM_I_ARRAYS];
    particles_double_arrays(ps, d);
    particles_int_arrays(ps, n);
    /* the double arrays (and their permutation buffer) in one slab, each staggered by 37 cache
       lines from the last: separately mapped arrays all start at the same offset in a page, so
       x[i], y[i], vx[i], fx[i] ... fell into one set of the 12-way L1 (and of L2 when the arrays
       are a power of two long) and evicted each other */
    size_t stride = (size_t)cap * sizeof(double) + TD_DEM_STAGGER;
    char *slab = td_alloc(stride * (TD_DEM_D_ARRAYS + 1) + 64), *base = slab + (64 - (uintptr_t)slab % 64) % 64;
    for (int k = 0; k < TD_DEM_D_ARRAYS; ++k) {
        double *to = (double *)(base + (size_t)k * stride);
        if (ps->count > 0) memcpy(to, *d[k], (size_t)ps->count * sizeof(double));
        *d[k] = to;
    }
    ps->scratch_d = (double *)(base + (size_t)TD_DEM_D_ARRAYS * stride);
    td_free(ps->d_slab);
    ps->d_slab = slab;
    for (int k = 0; k < TD_DEM_I_ARRAYS; ++k) *n[k] = td_realloc(*n[k], (size_t)cap * sizeof(int32_t));
    for (int w = 0; w < ps->wall_count; ++w)
        ps->wall_history[w] = td_realloc(ps->wall_history[w], (size_t)cap * 3 * sizeof(double)),
        ps->wall_roll[w] = td_realloc(ps->wall_roll[w], (size_t)cap * 3 * sizeof(double));
    ps->index_of_tag = td_realloc(ps->index_of_tag, (size_t)cap * sizeof(int32_t));
    ps->pair_first = td_realloc(ps->pair_first, (size_t)cap * sizeof(int32_t));
    ps->chunk_deferred = td_realloc(ps->chunk_deferred, (size_t)cap * sizeof(int32_t));
    ps->chunk_deferred_f = td_realloc(ps->chunk_deferred_f, (size_t)cap * 6 * sizeof(double));
    ps->scratch_cell = td_realloc(ps->scratch_cell, (size_t)cap * sizeof(int32_t));
    ps->scratch_order = td_realloc(ps->scratch_order, (size_t)cap * sizeof(int32_t));
    ps->scratch_i = td_realloc(ps->scratch_i, (size_t)cap * sizeof(int32_t));
    ps->scratch_d3 = td_realloc(ps->scratch_d3, (size_t)cap * 3 * sizeof(double));
    ps->scratch_count = td_realloc(ps->scratch_count, ((size_t)cap + 1) * sizeof(int32_t));
    ps->pair_start = td_realloc(ps->pair_start, ((size_t)cap + 1) * sizeof(int32_t));
    ps->prev_start = td_realloc(ps->prev_start, ((size_t)cap + 1) * sizeof(int32_t));
    ps->rev_start = td_realloc(ps->rev_start, ((size_t)cap + 1) * sizeof(int32_t));
    int nblocks = (cap + TD_DEM_BLOCK - 1) / TD_DEM_BLOCK;
    ps->block_wall = td_realloc(ps->block_wall, (size_t)nblocks * TD_DEM_WALL_MAX * 6 * sizeof(double));
    ps->block_reach = td_realloc(ps->block_reach, (size_t)nblocks * sizeof(int32_t));
    ps->block_first = td_realloc(ps->block_first, (size_t)nblocks * sizeof(int32_t));
    ps->block_capacity = nblocks;
    int old_cap = ps->capacity;
    ps->capacity = cap;
    if (ps->slot_wall) {
        size_t k = TD_DEM_BODY_SLOTS;
        ps->slot_wall = td_realloc(ps->slot_wall, (size_t)cap * k * sizeof(int32_t));
        ps->slot_h = td_realloc(ps->slot_h, (size_t)cap * k * 3 * sizeof(double));
        if (ps->slot_roll) ps->slot_roll = td_realloc(ps->slot_roll, (size_t)cap * k * 3 * sizeof(double));
        for (size_t q = (size_t)old_cap * k; q < (size_t)cap * k; ++q) ps->slot_wall[q] = -1;
        memset(ps->slot_h + (size_t)old_cap * k * 3, 0, (size_t)(cap - old_cap) * k * 3 * sizeof(double));
        if (ps->slot_roll)
            memset(ps->slot_roll + (size_t)old_cap * k * 3, 0, (size_t)(cap - old_cap) * k * 3 * sizeof(double));
    }
}

void particles_body_slots(td_particles *ps)
{
    size_t n = (size_t)(ps->capacity > 0 ? ps->capacity : 1) * TD_DEM_BODY_SLOTS;
    if (!ps->slot_wall) {
        ps->slot_wall = td_alloc(n * sizeof(int32_t));
        for (size_t q = 0; q < n; ++q) ps->slot_wall[q] = -1;
        ps->slot_h = td_calloc(n * 3, sizeof(double));
    }
    if (ps->rolling && !ps->slot_roll) ps->slot_roll = td_calloc(n * 3, sizeof(double));
}

int particles_cells_along(double len, double cutoff)
{
    double c = floor(len / cutoff);
    if (!(c >= 1.0)) return 1;
    if (c > 1 << 20) return 1 << 20;
    return (int)c;
}

int32_t particles_add(td_particles *ps, const td_particle_spec *spec, td_error *err)
{
    if (!(spec->radius > 0.0) || !isfinite(spec->radius)) {
        td_error_set(err, TD_ERR_INPUT, "particles: radius: expected a positive length, got %g", spec->radius);
        return -1;
    }
    if (spec->material < 0 || spec->material >= ps->material_count) {
        td_error_set(err, TD_ERR_INPUT, "particles: material: expected 0..%d, got %d", ps->material_count - 1,
                     spec->material);
        return -1;
    }
    if (!v3_is_finite(spec->position) || !v3_is_finite(spec->velocity) || !v3_is_finite(spec->angular_velocity)) {
        td_error_set(err, TD_ERR_INPUT, "particles: position, velocity, angular_velocity: expected finite values");
        return -1;
    }
    double cutoff = 2.0 * spec->radius + ps->spec.skin;
    for (int a = 0; a < 2; ++a) {
        bool periodic = a == 0 ? ps->spec.periodic_x : ps->spec.periodic_y;
        double len = a == 0 ? ps->spec.hi.x - ps->spec.lo.x : ps->spec.hi.y - ps->spec.lo.y;
        if (periodic && particles_cells_along(len, cutoff) < 3) {
            td_error_set(err, TD_ERR_INPUT,
                         "particles: periodic %c length %g m: expected at least 3 cut-offs (3 x %g m) for radius %g m",
                         a == 0 ? 'x' : 'y', len, cutoff, spec->radius);
            return -1;
        }
    }
    particles_grow(ps, ps->count + 1);
    int i = ps->count++;
    const td_material *m = &ps->materials[spec->material];
    double r = spec->radius;
    double mass = m->density * 4.0 / 3.0 * TD_PI * r * r * r;
    ps->x[i] = ps->x0[i] = spec->position.x;
    ps->y[i] = ps->y0[i] = spec->position.y;
    ps->z[i] = ps->z0[i] = spec->position.z;
    ps->vx[i] = spec->velocity.x;
    ps->vy[i] = spec->velocity.y;
    ps->vz[i] = spec->velocity.z;
    ps->wx[i] = spec->angular_velocity.x;
    ps->wy[i] = spec->angular_velocity.y;
    ps->wz[i] = spec->angular_velocity.z;
    ps->fx[i] = ps->fy[i] = ps->fz[i] = 0.0;
    ps->tx[i] = ps->ty[i] = ps->tz[i] = 0.0;
    ps->radius[i] = r;
    ps->inv_mass[i] = 1.0 / mass;
    ps->inv_inertia[i] = 1.0 / (0.4 * mass * r * r);
    ps->material[i] = spec->material;
    ps->tag[i] = i;  /* tags are dense: the i-th particle ever added has tag i */
    ps->index_of_tag[i] = i;
    for (int w = 0; w < ps->wall_count; ++w) {
        memset(ps->wall_history[w] + 3 * (int64_t)i, 0, 3 * sizeof(double));
        memset(ps->wall_roll[w] + 3 * (int64_t)i, 0, 3 * sizeof(double));
    }
    if (ps->slot_wall) {  /* free slots (growth fills them so; a fresh system may hold stale ones) */
        for (int s = 0; s < TD_DEM_BODY_SLOTS; ++s) ps->slot_wall[TD_DEM_BODY_SLOTS * (int64_t)i + s] = -1;
        memset(ps->slot_h + 3 * TD_DEM_BODY_SLOTS * (int64_t)i, 0, 3 * TD_DEM_BODY_SLOTS * sizeof(double));
        if (ps->slot_roll)
            memset(ps->slot_roll + 3 * TD_DEM_BODY_SLOTS * (int64_t)i, 0, 3 * TD_DEM_BODY_SLOTS * sizeof(double));
    }
    if (r > ps->r_max) ps->r_max = r;
    ps->needs_rebuild = true;
    return i;
}

int particles_count(const td_particles *ps) { return ps->count; }

int particles_index(const td_particles *ps, int32_t tag)
{
    return tag >= 0 && tag < ps->count ? ps->index_of_tag[tag] : -1;
}

bool particles_get(const td_particles *ps, int32_t tag, td_particle_state *out)
{
    int i = particles_index(ps, tag);
    if (i < 0) return false;
    const td_particles_spec *s = &ps->spec;
    out->tag = tag;
    out->position = v3(s->periodic_x ? particles_wrap(ps->x[i], s->lo.x, s->hi.x - s->lo.x) : ps->x[i],
                       s->periodic_y ? particles_wrap(ps->y[i], s->lo.y, s->hi.y - s->lo.y) : ps->y[i], ps->z[i]);
    out->velocity = v3(ps->vx[i], ps->vy[i], ps->vz[i]);
    out->angular_velocity = v3(ps->wx[i], ps->wy[i], ps->wz[i]);
    out->force = v3(ps->fx[i], ps->fy[i], ps->fz[i]);
    out->torque = v3(ps->tx[i], ps->ty[i], ps->tz[i]);
    out->radius = ps->radius[i];
    out->mass = 1.0 / ps->inv_mass[i];
    out->material = ps->material[i];
    return true;
}

bool particles_set_velocity(td_particles *ps, int32_t tag, td_vec3 v, td_vec3 w)
{
    int i = particles_index(ps, tag);
    if (i < 0) return false;
    ps->vx[i] = v.x, ps->vy[i] = v.y, ps->vz[i] = v.z;
    ps->wx[i] = w.x, ps->wy[i] = w.y, ps->wz[i] = w.z;
    return true;
}

double particles_kinetic_energy(const td_particles *ps)
{
    /* serial, in tag order: independent of threads and of the current sort */
    double e = 0.0;
    for (int t = 0; t < ps->count; ++t) {
        int i = ps->index_of_tag[t];
        double v2 = ps->vx[i] * ps->vx[i] + ps->vy[i] * ps->vy[i] + ps->vz[i] * ps->vz[i];
        double w2 = ps->wx[i] * ps->wx[i] + ps->wy[i] * ps->wy[i] + ps->wz[i] * ps->wz[i];
        e += 0.5 * v2 / ps->inv_mass[i] + 0.5 * w2 / ps->inv_inertia[i];
    }
    return e;
}

int particles_contact_count(const td_particles *ps) { return ps->contacts; }
int particles_wall_contact_count(const td_particles *ps) { return ps->wall_contacts; }

double particles_dt(const td_particles *ps) { return ps->spec.dt; }

td_particles_stats particles_stats(const td_particles *ps)
{
    return (td_particles_stats){.steps = ps->step, .rebuilds = ps->rebuilds, .contacts = ps->contacts,
                                .wall_contacts = ps->wall_contacts, .pairs = ps->pair_count,
                                .cross_pairs = ps->cross_count};
}

td_particles_view particles_view(const td_particles *ps)
{
    return (td_particles_view){.count = ps->count, .x = ps->x, .y = ps->y, .z = ps->z, .vx = ps->vx, .vy = ps->vy,
                               .vz = ps->vz, .wx = ps->wx, .wy = ps->wy, .wz = ps->wz, .fx = ps->fx, .fy = ps->fy,
                               .fz = ps->fz, .radius = ps->radius, .inv_mass = ps->inv_mass, .tag = ps->tag,
                               .material = ps->material, .has_forces = ps->forces_current};
}

size_t particles_memory_bytes(const td_particles *ps)
{
    size_t b = sizeof *ps;
    b += (size_t)ps->capacity * (TD_DEM_D_ARRAYS * sizeof(double) + TD_DEM_I_ARRAYS * sizeof(int32_t));
    b += (size_t)ps->capacity * (size_t)ps->wall_count * 6 * sizeof(double);
    /* index, first row, deferred (and the force sums it takes along), scratch */
    b += (size_t)ps->capacity * (5 * sizeof(int32_t) + 4 * sizeof(int32_t) + sizeof(double) * 10);
    b += (ps->chunk_force_size + ps->chunk_ring_size) * sizeof(double);  /* the fused step's per-thread buffers */
    b += (size_t)ps->pair_capacity * (sizeof(int32_t) + (ps->pair_roll ? 6 : 3) * sizeof(double));
    b += ((size_t)ps->capacity + 1) * sizeof(int32_t);  /* prev_start */
    for (int t = 0; t < TD_DEM_LIST_THREADS; ++t) b += (size_t)ps->list_buf_capacity[t] * sizeof(int32_t);
    b += (size_t)ps->prev_capacity * (sizeof(int32_t) + (ps->prev_roll ? 6 : 3) * sizeof(double));
    b += (size_t)ps->touch_capacity * (sizeof(int32_t) + 1);
    b += (size_t)ps->slot_capacity * (sizeof(int32_t) + (ps->slot_couple ? 9 : 6) * sizeof(double));
    b += (size_t)ps->chunk_capacity * 3 * sizeof(int32_t);
    b += (size_t)ps->cell_capacity * sizeof(int32_t);
    b += (size_t)ps->block_capacity * (TD_DEM_WALL_MAX * 6 * sizeof(double) + sizeof(int32_t));
    /* body walls: the slots (wall id, spring, rolling spring) per particle; per block its box,
       candidate offsets, live flag and overflow count; the candidates; the walls themselves */
    if (ps->slot_wall)
        b += (size_t)ps->capacity * TD_DEM_BODY_SLOTS * (sizeof(int32_t) + (ps->slot_roll ? 6 : 3) * sizeof(double));
    b += (size_t)ps->body_blocks * (6 * sizeof(double) + 2 * sizeof(int32_t) + 1);
    b += (size_t)ps->body_block_capacity * (sizeof(int32_t) + 9 * sizeof(double));
    b += (size_t)ps->body_wall_capacity * (sizeof(td_dem_wall) + sizeof(td_dem_wall_geom) + 6 * sizeof(double) + 2 * sizeof(int32_t));
    for (int w = 0; w < ps->body_wall_count; ++w) {
        const td_dem_wall *pl = &ps->body_walls[w];
        b += (size_t)pl->mesh_vertex_count * 2 * sizeof(td_vec3) + (size_t)pl->geom.mesh_triangle_count * 3 * sizeof(int32_t);
        if (pl->mesh_bins)
            b += (size_t)(pl->mesh_grid.n[0] * pl->mesh_grid.n[1] * pl->mesh_grid.n[2] + 1) * sizeof(int32_t);
    }
    return b;
}

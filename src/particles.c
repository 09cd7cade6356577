/* src/particles.c: particle storage, materials, and the neighbour list (see particles.h).
 *
 * Rebuild, in order (particles_rebuild):
 *   1. save the tangential history of every old pair that has one, keyed by its tag pair;
 *   2. wrap positions into the box on periodic axes;
 *   3. size the cell grid (cells >= the largest cut-off 2 r_max + skin);
 *   4. counting sort of the particles by cell (stable, so the order depends only on positions and
 *      the previous order, never on threads) and permutation of every per-particle array;
 *   5. half pair list by the 27-cell stencil, j > i: counted per particle, prefix-summed, filled
 *      (both passes parallel over particles, each writing only its own range);
 *   6. the transpose (pairs per j side, ascending pair index) for the fixed-order gather;
 *   7. history restored by binary search of each new pair's key in the saved, sorted keys.
 */
#include "particles.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dem_pair.h"
#include "law.h"

enum { TD_DEM_D_ARRAYS = 21, TD_DEM_I_ARRAYS = 2, TD_DEM_STAGGER = 37 * 64 };

/* Every per-particle double array, so that growth and permutation cannot forget one. The forces
   and torques are permuted too: they are reported until the next step overwrites them. */
static void particles_double_arrays(td_particles *ps, double **out[TD_DEM_D_ARRAYS])
{
    double **a[TD_DEM_D_ARRAYS] = {&ps->x, &ps->y, &ps->z, &ps->vx, &ps->vy, &ps->vz, &ps->wx, &ps->wy,
                                   &ps->wz, &ps->fx, &ps->fy, &ps->fz, &ps->tx, &ps->ty, &ps->tz,
                                   &ps->radius, &ps->inv_mass, &ps->inv_inertia, &ps->x0, &ps->y0, &ps->z0};
    memcpy(out, a, sizeof a);
}

static void particles_int_arrays(td_particles *ps, int32_t **out[TD_DEM_I_ARRAYS])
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
    for (int w = 0; w < ps->plane_count; ++w)
        td_free(ps->planes[w].mesh_local), td_free(ps->planes[w].mesh_world), td_free(ps->planes[w].mesh_triangles),
            td_free(ps->planes[w].mesh_bins);
    td_free(ps->index_of_tag);
    td_free(ps->pair_first);
    td_free(ps->block_reach);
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
    td_free(ps->old);
    td_free(ps->block_wall);
    td_free(ps);
}

int particles_add_material(td_particles *ps, const td_material *m)
{
    if (ps->material_count >= TD_DEM_MATERIAL_MAX) return -1;
    if (!(m->density > 0.0) || !(m->youngs_modulus > 0.0) || !(m->poisson > -1.0 && m->poisson < 0.5)) return -1;
    ps->materials[ps->material_count] = *m;
    return ps->material_count++;
}

td_status particles_set_pair(td_particles *ps, int a, int b, const td_dem_pair_spec *spec, td_error *err)
{
    if (a < 0 || a >= ps->material_count || b < 0 || b >= ps->material_count)
        return td_error_set(err, TD_ERR_INPUT, "particles: material pair (%d, %d): expected materials 0..%d", a, b,
                            ps->material_count - 1);
    if (!(spec->restitution > 0.0 && spec->restitution <= 1.0))
        return td_error_set(err, TD_ERR_INPUT, "particles: restitution: expected a value in (0, 1], got %g",
                            spec->restitution);
    if (spec->damping_mapping != TD_HERTZ_MAPPING_EXACT && spec->damping_mapping != TD_HERTZ_MAPPING_LIGGGHTS)
        return td_error_set(err, TD_ERR_INPUT, "particles: damping_mapping: expected exact (0) or liggghts (1), got %d",
                            spec->damping_mapping);
    if (spec->tangential_cap < TD_TANGENTIAL_CAP_COULOMB || spec->tangential_cap > TD_TANGENTIAL_CAP_LAMMPS)
        return td_error_set(err, TD_ERR_INPUT,
                            "particles: tangential_cap: expected coulomb (0), liggghts (1) or lammps (2), got %d",
                            spec->tangential_cap);
    if (!(spec->friction >= 0.0) || !(spec->rolling_friction >= 0.0) || !(spec->cohesion >= 0.0) ||
        !(spec->rolling_damping >= 0.0))
        return td_error_set(err, TD_ERR_INPUT,
                            "particles: friction, rolling_friction, cohesion, rolling_damping: expected non-negative "
                            "values, got %g, %g, %g, %g",
                            spec->friction, spec->rolling_friction, spec->cohesion, spec->rolling_damping);
    const int law_hertz = law_find("hertz_mindlin");  /* the grains' base law, as the bodies' (law.c) */
    for (int k = 0; k < 2; ++k) {
        int p = k == 0 ? a : b, q = k == 0 ? b : a;
        td_hertz_params *h = &ps->hertz[p * TD_DEM_MATERIAL_MAX + q];
        h->restitution = spec->restitution;
        h->friction = spec->friction;
        h->damping_mapping = spec->damping_mapping;
        h->tangential_cap = spec->tangential_cap;
        td_laws[law_hertz].resolve(h, &ps->materials[p], &ps->materials[q]);
        td_dem_pair_coef *c = &ps->coef[p * TD_DEM_MATERIAL_MAX + q];
        *c = dem_pair_coef(h);
        c->mu_r = spec->rolling_friction;
        c->k_c = spec->cohesion;
        c->eta_r = spec->rolling_damping;
        if (spec->rolling_friction > 0.0 && !ps->rolling) {
            /* the rolling springs exist only once some pair rolls (3 doubles per pair) */
            ps->rolling = true;
            if (ps->pair_capacity > 0) ps->pair_roll = td_calloc((size_t)ps->pair_capacity * 3, sizeof(double));
            if (ps->slot_capacity > 0) ps->slot_couple = td_calloc((size_t)ps->slot_capacity * 3, sizeof(double));
        }
        if (spec->cohesion > 0.0) ps->cohesive = true;
        if (spec->tangential_cap == TD_TANGENTIAL_CAP_LIGGGHTS) ps->cap_liggghts = true;
        td_dem_pair_law *l = &ps->pair_law[p * TD_DEM_MATERIAL_MAX + q];
        l->law_count = 0;
        l->law[l->law_count++] = law_hertz;
        l->rolling = (td_rolling_params){.mu_r = spec->rolling_friction, .eta_r = spec->rolling_damping};
        l->cohesion = (td_cohesion_params){.k_c = spec->cohesion};
        if (spec->rolling_friction > 0.0) l->law[l->law_count++] = law_find("rolling_epsd");
        if (spec->cohesion > 0.0) l->law[l->law_count++] = law_find("cohesion_sjkr");
    }
    return TD_OK;
}

/* The params of row k of pair law l (a b-major pair index). */
static const void *particles_law_params(const td_particles *ps, int pair, int k)
{
    const td_dem_pair_law *l = &ps->pair_law[pair];
    const char *name = td_laws[l->law[k]].name;
    if (strcmp(name, "rolling_epsd") == 0) return &l->rolling;
    if (strcmp(name, "cohesion_sjkr") == 0) return &l->cohesion;
    return &ps->hertz[pair];
}

/* The smallest critical time of the laws of material pair (a, b) for grains of radius ra, rb (rb
   inf: a wall of material b), into *t_min and *what when it is smaller. */
static void particles_pair_critical(const td_particles *ps, int a, int b, double ra, double rb, double *t_min,
                                    char *what, size_t what_size)
{
    int pair = b * TD_DEM_MATERIAL_MAX + a;  /* wall (or second grain) first, as the kernels read it */
    const td_dem_pair_law *l = &ps->pair_law[pair];
    double ma = ps->materials[a].density * 4.0 / 3.0 * TD_PI * ra * ra * ra;
    double mb = isfinite(rb) ? ps->materials[b].density * 4.0 / 3.0 * TD_PI * rb * rb * rb : INFINITY;
    double m_eff = isfinite(mb) ? ma * mb / (ma + mb) : ma;
    double r_eff = isfinite(rb) ? ra * rb / (ra + rb) : ra;
    for (int k = 0; k < l->law_count; ++k) {
        const td_law_info *info = &td_laws[l->law[k]];
        double t = info->critical_time(particles_law_params(ps, pair, k), &ps->materials[b], &ps->materials[a], m_eff,
                                       r_eff);
        if (!(t < *t_min)) continue;
        *t_min = t;
        if (isfinite(rb))
            snprintf(what, what_size, "the %s contact between grains of radius %.4g m and %.4g m (m_eff = %.4g kg)",
                     info->name, ra, rb, m_eff);
        else
            snprintf(what, what_size, "the %s contact between a wall and a grain of radius %.4g m (m_eff = %.4g kg)",
                     info->name, ra, m_eff);
    }
}

td_status particles_check_dt(const td_particles *ps, td_error *err)
{
    double r_min[TD_DEM_MATERIAL_MAX];
    for (int m = 0; m < TD_DEM_MATERIAL_MAX; ++m) r_min[m] = INFINITY;
    for (int i = 0; i < ps->count; ++i) r_min[ps->material[i]] = fmin(r_min[ps->material[i]], ps->radius[i]);
    bool walled[TD_DEM_MATERIAL_MAX] = {false};
    for (int w = 0; w < ps->plane_count; ++w) walled[ps->planes[w].geom.material] = true;
    double t_min = INFINITY;
    char what[256] = "";
    for (int a = 0; a < ps->material_count; ++a) {
        if (!isfinite(r_min[a])) continue;
        for (int b = 0; b < ps->material_count; ++b) {
            if (b >= a && isfinite(r_min[b])) particles_pair_critical(ps, a, b, r_min[a], r_min[b], &t_min, what, sizeof what);
            if (walled[b]) particles_pair_critical(ps, a, b, r_min[a], INFINITY, &t_min, what, sizeof what);
        }
    }
    return law_dt_check(ps->spec.dt, t_min, what, err);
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
    for (int w = 0; w < ps->plane_count; ++w)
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
    ps->rev_start = td_realloc(ps->rev_start, ((size_t)cap + 1) * sizeof(int32_t));
    int nblocks = (cap + TD_DEM_BLOCK - 1) / TD_DEM_BLOCK;
    ps->block_wall = td_realloc(ps->block_wall, (size_t)nblocks * TD_DEM_WALL_MAX * 6 * sizeof(double));
    ps->block_reach = td_realloc(ps->block_reach, (size_t)nblocks * sizeof(int32_t));
    ps->block_capacity = nblocks;
    ps->capacity = cap;
}

/* Cells along an axis of length len for a cut-off: at least 1; periodic axes need 3 so that the
   27-cell stencil visits no cell twice and the minimum image is the only image in reach. */
static int particles_cells_along(double len, double cutoff)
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
    for (int w = 0; w < ps->plane_count; ++w) {
        memset(ps->wall_history[w] + 3 * (int64_t)i, 0, 3 * sizeof(double));
        memset(ps->wall_roll[w] + 3 * (int64_t)i, 0, 3 * sizeof(double));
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

/* Wrapped coordinate on a periodic axis [lo, lo + len). */
static double particles_wrap(double x, double lo, double len)
{
    double w = x - len * floor((x - lo) / len);
    if (w >= lo + len) w -= len;  /* rounding of the floor for x just below lo */
    if (w < lo) w = lo;
    return w;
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

/* ---- neighbour list ------------------------------------------------------------------------ */

static int cmp_history(const void *a, const void *b)
{
    uint64_t ka = ((const td_dem_history_entry *)a)->key, kb = ((const td_dem_history_entry *)b)->key;
    return ka < kb ? -1 : ka > kb;
}

/* Step 1: the old pairs that carry a spring, by tag pair, oriented tag_a < tag_b. */
static int64_t particles_save_history(td_particles *ps)
{
    int64_t n = 0;
    for (int i = 0; i < ps->list_count && ps->pair_count > 0; ++i) {
        for (int64_t p = ps->pair_start[i]; p < ps->pair_start[i + 1]; ++p) {
            static const double none[3] = {0.0, 0.0, 0.0};
            const double *h = ps->pair_history + 3 * p, *m = ps->pair_roll ? ps->pair_roll + 3 * p : none;
            if (h[0] == 0.0 && h[1] == 0.0 && h[2] == 0.0 && m[0] == 0.0 && m[1] == 0.0 && m[2] == 0.0) continue;
            if (n >= ps->old_capacity) {
                ps->old_capacity = ps->old_capacity ? 2 * ps->old_capacity : 1024;
                ps->old = td_realloc(ps->old, (size_t)ps->old_capacity * sizeof *ps->old);
            }
            uint32_t ta = (uint32_t)ps->tag[i], tb = (uint32_t)ps->tag[ps->pair_j[p]];
            double sign = ta < tb ? 1.0 : -1.0;  /* the spring is s_b - s_a: swapping a, b negates it */
            td_dem_history_entry *e = &ps->old[n++];
            e->key = ta < tb ? ((uint64_t)ta << 32 | tb) : ((uint64_t)tb << 32 | ta);
            e->h[0] = sign * h[0], e->h[1] = sign * h[1], e->h[2] = sign * h[2];
            /* the couple on b: swapping a, b makes it the couple on the other side, -M */
            e->roll[0] = sign * m[0], e->roll[1] = sign * m[1], e->roll[2] = sign * m[2];
        }
    }
    if (n > 1) qsort(ps->old, (size_t)n, sizeof *ps->old, cmp_history);  /* ps->old is NULL when n = 0 */
    return n;
}

static const td_dem_history_entry *particles_find_history(const td_dem_history_entry *old, int64_t n, uint64_t key)
{
    int64_t lo = 0, hi = n;
    while (lo < hi) {
        int64_t mid = lo + (hi - lo) / 2;
        if (old[mid].key < key) lo = mid + 1;
        else hi = mid;
    }
    return lo < n && old[lo].key == key ? &old[lo] : NULL;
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

/* Pairs of particle i (count only when out is NULL). The stencil runs in the cell order (slowest
   axis outermost), so partners come in ascending index. */
static int particles_pairs_of(const td_particles *ps, int i, int32_t *out)
{
    const td_particles_spec *s = &ps->spec;
    double px = s->periodic_x ? s->hi.x - s->lo.x : 0.0, py = s->periodic_y ? s->hi.y - s->lo.y : 0.0;
    const int *o = ps->cell_order;
    int c[3] = {particles_cell_coord(ps->x[i], s->lo.x, ps->cell_size[0], ps->cells[0]),
                particles_cell_coord(ps->y[i], s->lo.y, ps->cell_size[1], ps->cells[1]),
                particles_cell_coord(ps->z[i], s->lo.z, ps->cell_size[2], ps->cells[2])};
    double xi = ps->x[i], yi = ps->y[i], zi = ps->z[i], ri = ps->radius[i] + s->skin;
    int n = 0, q[3];
    for (int d0 = -1; d0 <= 1; ++d0) {
        if (!particles_stencil_axis(ps, o[0], c[o[0]], d0, &q[o[0]])) continue;
        for (int d1 = -1; d1 <= 1; ++d1) {
            if (!particles_stencil_axis(ps, o[1], c[o[1]], d1, &q[o[1]])) continue;
            for (int d2 = -1; d2 <= 1; ++d2) {
                if (!particles_stencil_axis(ps, o[2], c[o[2]], d2, &q[o[2]])) continue;
                int cell = particles_cell_index(ps, q);
                for (int j = ps->cell_start[cell]; j < ps->cell_start[cell + 1]; ++j) {
                    if (j <= i) continue;
                    double ex = dem_min_image(ps->x[j] - xi, px), ey = dem_min_image(ps->y[j] - yi, py);
                    double ez = ps->z[j] - zi, rc = ri + ps->radius[j];
                    if (ex * ex + ey * ey + ez * ez < rc * rc) {
                        if (out) out[n] = j;
                        ++n;
                    }
                }
            }
        }
    }
    return n;
}

static int particles_chunk_for(const td_particles *ps, int n);

int particles_chunk(const td_particles *ps)
{
    if (ps->chunk_size > 0) return ps->chunk_size;  /* fixed by the last rebuild */
    return particles_chunk_for(ps, ps->count);
}

/* The chunk for n particles: the spec's, or about n / 12 within [4, 32] blocks (TD_DEM_CHUNK), so
   that a few thousand particles still make enough chunks for two threads to share. A function of
   n only, never of the thread count: the results depend on it. */
static int particles_chunk_for(const td_particles *ps, int n)
{
    int c = ps->spec.chunk > 0 ? ps->spec.chunk : n / 12;
    if (ps->spec.chunk <= 0) c = c < 4 * TD_DEM_BLOCK ? 4 * TD_DEM_BLOCK : c > TD_DEM_CHUNK ? TD_DEM_CHUNK : c;
    return (c + TD_DEM_BLOCK - 1) / TD_DEM_BLOCK * TD_DEM_BLOCK;
}

void particles_rebuild(td_particles *ps)
{
    const td_particles_spec *s = &ps->spec;
    int n = ps->count;
    ps->rebuilds++;
    ps->needs_rebuild = false;
    if (n == 0) {
        ps->pair_count = 0;
        ps->list_count = 0;
        return;
    }

    /* 1. history by key */
    int64_t old_n = particles_save_history(ps);

    /* 2. wrap */
    double lx = s->hi.x - s->lo.x, ly = s->hi.y - s->lo.y;
    if (s->periodic_x)
        for (int i = 0; i < n; ++i) ps->x[i] = particles_wrap(ps->x[i], s->lo.x, lx);
    if (s->periodic_y)
        for (int i = 0; i < n; ++i) ps->y[i] = particles_wrap(ps->y[i], s->lo.y, ly);

    /* 3. grid; on a non-periodic axis the cells may grow to cap the grid at a few per particle */
    ps->cutoff = 2.0 * ps->r_max + s->skin;
    double len[3] = {lx, ly, s->hi.z - s->lo.z};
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

    /* 4. counting sort by cell */
    int32_t *cell = ps->scratch_cell, *order = ps->scratch_order;
    memset(ps->cell_start, 0, (size_t)(ncell + 1) * sizeof(int32_t));
    for (int i = 0; i < n; ++i) {
        int c[3] = {particles_cell_coord(ps->x[i], s->lo.x, ps->cell_size[0], ps->cells[0]),
                    particles_cell_coord(ps->y[i], s->lo.y, ps->cell_size[1], ps->cells[1]),
                    particles_cell_coord(ps->z[i], s->lo.z, ps->cell_size[2], ps->cells[2])};
        cell[i] = particles_cell_index(ps, c);
        ps->cell_start[cell[i] + 1]++;
    }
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
        for (int i = 0; i < n; ++i) dst[i] = src[order[i]];
        *d[k] = dst;
        ps->scratch_d = src;
    }
    for (int k = 0; k < TD_DEM_I_ARRAYS; ++k) {
        int32_t *src = *ia[k], *dst = ps->scratch_i;
        for (int i = 0; i < n; ++i) dst[i] = src[order[i]];
        *ia[k] = dst;
        ps->scratch_i = src;
    }
    for (int w = 0; w < ps->plane_count; ++w) {
        double *src = ps->wall_history[w], *dst = ps->scratch_d3;
        for (int i = 0; i < n; ++i) memcpy(dst + 3 * i, src + 3 * (int64_t)order[i], 3 * sizeof(double));
        ps->wall_history[w] = dst;
        ps->scratch_d3 = src;
        src = ps->wall_roll[w], dst = ps->scratch_d3;
        for (int i = 0; i < n; ++i) memcpy(dst + 3 * i, src + 3 * (int64_t)order[i], 3 * sizeof(double));
        ps->wall_roll[w] = dst;
        ps->scratch_d3 = src;
    }
    for (int i = 0; i < n; ++i) ps->index_of_tag[ps->tag[i]] = i;

    /* 5. half list: count, prefix, fill */
    int32_t *cnt = ps->scratch_count;
#pragma omp parallel for schedule(dynamic, 256)
    for (int i = 0; i < n; ++i) cnt[i] = particles_pairs_of(ps, i, NULL);
    int64_t total = 0;
    for (int i = 0; i < n; ++i) {
        ps->pair_start[i] = (int32_t)total;
        total += cnt[i];
    }
    ps->pair_start[n] = (int32_t)total;
    TD_ASSERT(total < INT32_MAX);
    if (total > ps->pair_capacity) {
        int64_t pc = ps->pair_capacity ? ps->pair_capacity : 1024;
        while (pc < total) pc *= 2;
        pc += pc / 8;
        ps->pair_j = td_realloc(ps->pair_j, (size_t)pc * sizeof(int32_t));
        ps->pair_history = td_realloc(ps->pair_history, (size_t)pc * 3 * sizeof(double));
        if (ps->rolling) ps->pair_roll = td_realloc(ps->pair_roll, (size_t)pc * 3 * sizeof(double));
        ps->pair_slot = td_realloc(ps->pair_slot, (size_t)pc * sizeof(int32_t));
        ps->pair_touch = td_realloc(ps->pair_touch, (size_t)pc);
        ps->pair_capacity = pc;
    }
    ps->pair_count = total;
#pragma omp parallel for schedule(dynamic, 256)
    for (int i = 0; i < n; ++i) particles_pairs_of(ps, i, ps->pair_j + ps->pair_start[i]);

    /* 6. chunks, and the transpose of the pairs between chunks (their slots, for the gather) */
    int chunk = ps->chunk_size = particles_chunk_for(ps, n), nchunks = (n + chunk - 1) / chunk;
    if (nchunks > ps->chunk_capacity) {
        ps->chunk_claim = td_realloc(ps->chunk_claim, (size_t)nchunks * sizeof(int32_t));
        ps->chunk_done = td_realloc(ps->chunk_done, (size_t)nchunks * sizeof(int32_t));
        ps->chunk_deferred_count = td_realloc(ps->chunk_deferred_count, (size_t)nchunks * sizeof(int32_t));
        ps->chunk_capacity = nchunks;
    }
    memset(ps->rev_start, 0, (size_t)(n + 1) * sizeof(int32_t));
    int64_t cross = 0;
    for (int i = 0; i < n; ++i)
        for (int64_t p = ps->pair_start[i]; p < ps->pair_start[i + 1]; ++p) {
            int32_t j = ps->pair_j[p];
            if (j / chunk != i / chunk) ps->rev_start[j + 1]++, ++cross;
        }
    for (int i = 0; i < n; ++i) ps->rev_start[i + 1] += ps->rev_start[i];
    ps->cross_count = cross;
    if (cross > ps->slot_capacity) {
        int64_t sc = cross + cross / 8 + 64;
        ps->rev_pair = td_realloc(ps->rev_pair, (size_t)sc * sizeof(int32_t));
        ps->pair_force = td_realloc(ps->pair_force, (size_t)sc * 6 * sizeof(double));
        if (ps->rolling) ps->slot_couple = td_realloc(ps->slot_couple, (size_t)sc * 3 * sizeof(double));
        ps->slot_capacity = sc;
    }
    memcpy(cnt, ps->rev_start, (size_t)(n + 1) * sizeof(int32_t));
    for (int i = 0; i < n; ++i) ps->pair_first[i] = i;
    for (int i = 0; i < n; ++i)
        for (int64_t p = ps->pair_start[i]; p < ps->pair_start[i + 1]; ++p) {
            int32_t j = ps->pair_j[p];
            if (i < ps->pair_first[j]) ps->pair_first[j] = i;  /* rows come in ascending order */
            if (j / chunk == i / chunk) {
                ps->pair_slot[p] = -1;
                continue;
            }
            int32_t k = cnt[j]++;
            ps->rev_pair[k] = (int32_t)p;
            ps->pair_slot[p] = k;
        }
    if (cross > 0) memset(ps->pair_force, 0, (size_t)cross * 6 * sizeof(double));
    if (cross > 0 && ps->slot_couple) memset(ps->slot_couple, 0, (size_t)cross * 3 * sizeof(double));
    for (int b = 0; b * TD_DEM_BLOCK < n; ++b) {
        int i0 = b * TD_DEM_BLOCK, i1 = i0 + TD_DEM_BLOCK < n ? i0 + TD_DEM_BLOCK : n;
        int32_t far = i1 - 1;
        for (int64_t p = ps->pair_start[i0]; p < ps->pair_start[i1]; ++p) far = ps->pair_j[p] > far ? ps->pair_j[p] : far;
        ps->block_reach[b] = far + 1;
    }

    /* 7. history back by key */
    const td_dem_history_entry *old = ps->old;
#pragma omp parallel for schedule(static)
    for (int i = 0; i < n; ++i) {
        for (int64_t p = ps->pair_start[i]; p < ps->pair_start[i + 1]; ++p) {
            uint32_t ta = (uint32_t)ps->tag[i], tb = (uint32_t)ps->tag[ps->pair_j[p]];
            uint64_t key = ta < tb ? ((uint64_t)ta << 32 | tb) : ((uint64_t)tb << 32 | ta);
            const td_dem_history_entry *e = particles_find_history(old, old_n, key);
            double *h = ps->pair_history + 3 * p;
            double sign = ta < tb ? 1.0 : -1.0;
            h[0] = e ? sign * e->h[0] : 0.0;
            h[1] = e ? sign * e->h[1] : 0.0;
            h[2] = e ? sign * e->h[2] : 0.0;
            if (ps->pair_roll) {
                double *m = ps->pair_roll + 3 * p;
                m[0] = e ? sign * e->roll[0] : 0.0;
                m[1] = e ? sign * e->roll[1] : 0.0;
                m[2] = e ? sign * e->roll[2] : 0.0;
            }
            ps->pair_touch[p] = 1;  /* slot not yet written: the first step writes it */
        }
    }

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

size_t particles_memory_bytes(const td_particles *ps)
{
    size_t b = sizeof *ps;
    b += (size_t)ps->capacity * (TD_DEM_D_ARRAYS * sizeof(double) + TD_DEM_I_ARRAYS * sizeof(int32_t));
    b += (size_t)ps->capacity * (size_t)ps->plane_count * 6 * sizeof(double);
    /* index, first row, deferred (and the force sums it takes along), scratch */
    b += (size_t)ps->capacity * (5 * sizeof(int32_t) + 4 * sizeof(int32_t) + sizeof(double) * 10);
    b += (ps->chunk_force_size + ps->chunk_ring_size) * sizeof(double);  /* the fused step's per-thread buffers */
    b += (size_t)ps->pair_capacity * (2 * sizeof(int32_t) + (ps->pair_roll ? 6 : 3) * sizeof(double) + 1);
    b += (size_t)ps->slot_capacity * (sizeof(int32_t) + (ps->slot_couple ? 9 : 6) * sizeof(double));
    b += (size_t)ps->chunk_capacity * 3 * sizeof(int32_t);
    b += (size_t)ps->cell_capacity * sizeof(int32_t);
    b += (size_t)ps->old_capacity * sizeof(td_dem_history_entry);
    b += (size_t)ps->block_capacity * (TD_DEM_WALL_MAX * 6 * sizeof(double) + sizeof(int32_t));
    return b;
}

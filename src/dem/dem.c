/* src/dem/dem.c: the DEM step (see dem.h): walls, the force stages and integration. */
#include "dem.h"

#include <string.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "dem_integrate.h"
#include "dem_pair.h"
#include "dem_parallel.h"
#include "particles_internal.h"

/* The common part of adding a wall of any kind: checks, slot, history array. */
static int dem_add_wall(td_particles *ps, const td_dem_wall_geom *g, td_error *err)
{
    if (ps->wall_count >= TD_DEM_WALL_MAX) {
        td_error_set(err, TD_ERR_INPUT, "dem: walls: expected at most %d walls", TD_DEM_WALL_MAX);
        return -1;
    }
    if (g->material < 0 || g->material >= ps->material_count) {
        td_error_set(err, TD_ERR_INPUT, "dem: wall material: expected 0..%d, got %d", ps->material_count - 1, g->material);
        return -1;
    }
    int w = ps->wall_count++;
    td_dem_wall *pl = &ps->walls[w];
    memset(pl, 0, sizeof *pl);
    pl->geom = *g;
    pl->body = -1;
    ps->wall_history[w] = td_calloc((size_t)(ps->capacity > 0 ? ps->capacity : 1) * 3, sizeof(double));
    ps->wall_roll[w] = td_calloc((size_t)(ps->capacity > 0 ? ps->capacity : 1) * 3, sizeof(double));
    return w;
}

int dem_add_plane(td_particles *ps, td_vec3 point, td_vec3 normal, int material, td_error *err)
{
    double len = v3_len(normal);
    if (!(len > 0.0) || !isfinite(len) || !v3_is_finite(point)) {
        td_error_set(err, TD_ERR_INPUT, "dem: wall normal: expected a non-zero finite vector");
        return -1;
    }
    td_dem_wall_geom g = {.kind = TD_DEM_WALL_PLANE, .normal = v3_scale(normal, 1.0 / len), .origin = point,
                          .rot = m3_identity(), .material = material};
    g.offset = v3_dot(g.normal, point);
    return dem_add_wall(ps, &g, err);
}

static int dem_add_solid(td_particles *ps, td_dem_wall_kind kind, td_vec3 centre, td_quat q, td_vec3 half, int material,
                         td_error *err)
{
    if (!(half.x > 0.0) || !(half.y > 0.0) || !(half.z > 0.0) || !v3_is_finite(half) || !v3_is_finite(centre)) {
        td_error_set(err, TD_ERR_INPUT, "dem: %s wall size: expected positive finite lengths, got %g, %g, %g m",
                     kind == TD_DEM_WALL_BOX ? "box" : "cylinder", half.x, half.y, half.z);
        return -1;
    }
    td_dem_wall_geom g = {.kind = kind, .origin = centre, .rot = quat_to_mat3(quat_normalize(q)), .half = half,
                          .material = material};
    return dem_add_wall(ps, &g, err);
}

int dem_add_box(td_particles *ps, td_vec3 centre, td_quat orientation, td_vec3 half_extents, int material, td_error *err)
{
    return dem_add_solid(ps, TD_DEM_WALL_BOX, centre, orientation, half_extents, material, err);
}

int dem_add_cylinder(td_particles *ps, td_vec3 centre, td_quat orientation, double radius, double half_length, int material,
                     td_error *err)
{
    return dem_add_solid(ps, TD_DEM_WALL_CYLINDER, centre, orientation, v3(radius, radius, half_length), material, err);
}

int dem_add_mesh(td_particles *ps, const td_mesh *mesh, td_vec3 origin, td_quat orientation, int material, td_error *err)
{
    if (!v3_is_finite(origin)) {
        td_error_set(err, TD_ERR_INPUT, "dem: mesh wall: expected a finite origin");
        return -1;
    }
    if (dem_mesh_check(mesh, err) != TD_OK) return -1;
    td_dem_wall_geom g = {.kind = TD_DEM_WALL_MESH, .origin = origin, .rot = quat_to_mat3(quat_normalize(orientation)),
                          .material = material};
    int w = dem_add_wall(ps, &g, err);
    if (w < 0) return -1;
    dem_mesh_copy(&ps->walls[w], mesh);
    dem_mesh_refresh(ps);  /* the triangle bins (dem_mesh.h) */
    return w;
}

void dem_set_wall_pose(td_particles *ps, int wall, td_vec3 origin, td_quat orientation)
{
    TD_ASSERT(wall >= 0 && wall < ps->wall_count);
    td_dem_wall_geom *g = &ps->walls[wall].geom;
    td_mat3 r = quat_to_mat3(quat_normalize(orientation));
    if (g->kind == TD_DEM_WALL_PLANE) {
        /* the plane's normal turns with the wall from its pose at the previous call */
        g->normal = m3_mul_v(r, m3_tmul_v(g->rot, g->normal));
        g->offset = v3_dot(g->normal, origin) + (g->offset - v3_dot(g->normal, g->origin));
    }
    g->rot = r;
    g->origin = origin;
    if (g->kind == TD_DEM_WALL_MESH) dem_mesh_place(&ps->walls[wall]);
}

void dem_set_wall_motion(td_particles *ps, int wall, td_vec3 origin, td_vec3 velocity, td_vec3 angular_velocity)
{
    TD_ASSERT(wall >= 0 && wall < ps->wall_count);
    ps->walls[wall].geom.origin = origin;
    ps->walls[wall].geom.velocity = velocity;
    ps->walls[wall].geom.angular_velocity = angular_velocity;
}

void dem_move_plane(td_particles *ps, int wall, td_vec3 point, td_vec3 normal)
{
    TD_ASSERT(wall >= 0 && wall < ps->wall_count);
    td_dem_wall_geom *g = &ps->walls[wall].geom;
    g->normal = v3_normalize(normal);
    g->offset = v3_dot(g->normal, point);
    g->origin = point;  /* a plane passes through its origin (dem_world.c relies on it) */
}

td_vec3 dem_wall_force(const td_particles *ps, int wall) { return ps->walls[wall].force; }
td_vec3 dem_wall_torque(const td_particles *ps, int wall) { return ps->walls[wall].torque; }

static void dem_set_threads(const td_particles *ps)
{
#ifdef _OPENMP
    if (ps->spec.threads > 0) omp_set_num_threads(ps->spec.threads);
#else
    (void)ps;
#endif
}

/* The kernels' views of the system (kernels/ see arrays, never td_particles). */
static td_dem_wall_arrays dem_wall_arrays(td_particles *ps, td_dem_wall_geom *geom)
{
    for (int w = 0; w < ps->wall_count; ++w) geom[w] = ps->walls[w].geom;
    td_dem_wall_arrays wa = {
        .x = ps->x, .y = ps->y, .z = ps->z, .vx = ps->vx, .vy = ps->vy, .vz = ps->vz,
        .wx = ps->wx, .wy = ps->wy, .wz = ps->wz, .radius = ps->radius, .inv_mass = ps->inv_mass,
        .material = ps->material, .fx = ps->fx, .fy = ps->fy, .fz = ps->fz, .tx = ps->tx, .ty = ps->ty,
        .tz = ps->tz, .history = ps->wall_history,
        .roll = ps->rolling ? ps->wall_roll : NULL, .coef = ps->coef, .walls = geom, .wall_count = ps->wall_count,
        .law_stride = TD_DEM_MATERIAL_MAX, .count = ps->count, .block = TD_DEM_BLOCK,
        .block_sum = ps->block_wall, .dt = ps->spec.dt,
    };
    return wa;
}

static td_dem_pair_arrays dem_pair_arrays(td_particles *ps)
{
    td_dem_pair_arrays pa = {
        .x = ps->x, .y = ps->y, .z = ps->z, .vx = ps->vx, .vy = ps->vy, .vz = ps->vz,
        .wx = ps->wx, .wy = ps->wy, .wz = ps->wz, .radius = ps->radius, .inv_mass = ps->inv_mass,
        .material = ps->material, .pair_start = ps->pair_start, .pair_j = ps->pair_j,
        .history = ps->pair_history, .roll = ps->rolling ? ps->pair_roll : NULL, .couple = ps->rolling ? ps->slot_couple : NULL, .force = ps->pair_force, .slot = ps->pair_slot, .touch = ps->pair_touch,
        .fx = ps->fx, .fy = ps->fy, .fz = ps->fz, .tx = ps->tx, .ty = ps->ty, .tz = ps->tz,
        .coef = ps->coef, .law_stride = TD_DEM_MATERIAL_MAX, .count = ps->count, .chunk = particles_chunk(ps),
        .period_x = ps->spec.periodic_x ? ps->spec.hi.x - ps->spec.lo.x : 0.0,
        .period_y = ps->spec.periodic_y ? ps->spec.hi.y - ps->spec.lo.y : 0.0, .dt = ps->spec.dt,
        .one_material = ps->material_count == 1,
        .hertz_only = !ps->rolling && !ps->cohesive,
    };
    return pa;
}

static td_dem_gather_arrays dem_gather_arrays(td_particles *ps)
{
    td_dem_gather_arrays ga = {
        .rev_start = ps->rev_start,
        .force = ps->pair_force, .radius = ps->radius, .couple = ps->rolling ? ps->slot_couple : NULL, .fx = ps->fx, .fy = ps->fy, .fz = ps->fz,
        .tx = ps->tx, .ty = ps->ty, .tz = ps->tz, .count = ps->count,
    };
    return ga;
}

static td_dem_integrate_arrays dem_integrate_arrays(td_particles *ps)
{
    td_dem_integrate_arrays ia = {
        .x = ps->x, .y = ps->y, .z = ps->z, .vx = ps->vx, .vy = ps->vy, .vz = ps->vz,
        .wx = ps->wx, .wy = ps->wy, .wz = ps->wz, .fx = ps->fx, .fy = ps->fy, .fz = ps->fz,
        .tx = ps->tx, .ty = ps->ty, .tz = ps->tz, .inv_mass = ps->inv_mass, .inv_inertia = ps->inv_inertia,
        .gravity = ps->spec.gravity, .dt = ps->spec.dt, .count = ps->count,
    };
    return ia;
}

/* Wall reactions: the per-block partial sums added in block order. */
static void dem_wall_reactions(td_particles *ps)
{
    int nblocks = (ps->count + TD_DEM_BLOCK - 1) / TD_DEM_BLOCK;
    for (int w = 0; w < ps->wall_count; ++w) {
        double s[6] = {0, 0, 0, 0, 0, 0};
        for (int b = 0; b < nblocks; ++b)
            for (int k = 0; k < 6; ++k) s[k] += ps->block_wall[((int64_t)b * ps->wall_count + w) * 6 + k];
        ps->walls[w].force = v3(s[0], s[1], s[2]);
        ps->walls[w].torque = v3(s[3], s[4], s[5]);
    }
}

static void dem_neighbours(td_particles *ps)
{
    dem_set_threads(ps);
    double t0 = td_wall_time();
    particles_update_neighbours(ps);
    dem_mesh_refresh(ps);  /* mesh bins for the largest radius: allocates only when it grew */
    dem_body_prepare(ps);  /* body walls: each block's candidates (dem_body.c) */
    ps->profile.neighbour += td_wall_time() - t0;
}

void dem_forces(td_particles *ps)
{
    dem_neighbours(ps);
    double t1 = td_wall_time();
    td_dem_wall_geom geom[TD_DEM_WALL_MAX];
    td_dem_wall_arrays wa = dem_wall_arrays(ps, geom);
    td_dem_body_wall_arrays ba = dem_body_arrays(ps, &wa);
    /* first: walls write (not add) f and t; the body walls add theirs block by block after them */
    ps->wall_contacts = dem_parallel_walls(&wa, ps->body_wall_count > 0 ? &ba : NULL);
    dem_wall_reactions(ps);
    dem_body_reactions(ps);
    double t2 = td_wall_time();
    ps->profile.walls += t2 - t1;
    td_dem_pair_arrays pa = dem_pair_arrays(ps);
    ps->contacts = dem_parallel_pairs(&pa);
    double t3 = td_wall_time();
    ps->profile.pairs += t3 - t2;
    td_dem_gather_arrays ga = dem_gather_arrays(ps);
    dem_parallel_gather(&ga);
    ps->forces_current = true;
    ps->profile.gather += td_wall_time() - t3;
}

void dem_integrate(td_particles *ps)
{
    double t0 = td_wall_time();
    td_dem_integrate_arrays ia = dem_integrate_arrays(ps);
    dem_parallel_integrate(&ia);
    ps->step++;
    ps->profile.integrate += td_wall_time() - t0;
}

/* At least need doubles at a 64-byte boundary in *buf (*size doubles allocated), grown only when
   too small: the fused step's per-thread buffers, reused from step to step. */
static double *dem_thread_buffer(double **buf, size_t *size, size_t need)
{
    need += 8;  /* room for the alignment */
    if (need > *size) {
        td_free(*buf);
        *buf = td_alloc(need * sizeof(double));
        *size = need;
    }
    return *buf + (8 - (uintptr_t)*buf / sizeof(double) % 8) % 8;
}

/* One step by the fused pass (dem_parallel.h): the same bits as dem_forces + dem_integrate
   with one barrier instead of four. Its profile books the whole pass under pairs (profile_kernels
   selects the separate, per-kernel timed path). */
static void dem_step_fused(td_particles *ps, bool keep_forces)
{
    dem_neighbours(ps);
    double t1 = td_wall_time();
    td_dem_wall_geom geom[TD_DEM_WALL_MAX];
    td_dem_wall_arrays wa = dem_wall_arrays(ps, geom);
    td_dem_body_wall_arrays ba = dem_body_arrays(ps, &wa);
    td_dem_pair_arrays pa = dem_pair_arrays(ps);
    td_dem_gather_arrays ga = dem_gather_arrays(ps);
    td_dem_integrate_arrays ia = dem_integrate_arrays(ps);
    td_dem_chunks ch = {.size = particles_chunk(ps), .first = ps->pair_first, .block_reach = ps->block_reach,
                        .block_first = ps->block_first,
                        .claim = ps->chunk_claim,
                        .done = ps->chunk_done, .deferred_count = ps->chunk_deferred_count,
                        .deferred = ps->chunk_deferred};
    int threads = 1;
#ifdef _OPENMP
    threads = omp_get_max_threads();
#endif
    /* the partner rings: 2048 entries (192 KB) per thread cover a plane of columns ahead */
    ch.ring_size = 8;
    while (ch.ring_size < (ps->spec.ring > 0 ? ps->spec.ring : 2048)) ch.ring_size *= 2;
    ch.ring = dem_thread_buffer(&ps->chunk_ring, &ps->chunk_ring_size, (size_t)threads * 12 * (size_t)ch.ring_size);
    if (!keep_forces) {
        ch.buf_stride = dem_parallel_buf_stride(ch.size);
        ch.force_buf = dem_thread_buffer(&ps->chunk_force, &ps->chunk_force_size, (size_t)threads * 6 * (size_t)ch.buf_stride);
        ch.deferred_f = ps->chunk_deferred_f;
    }
    ps->contacts = dem_parallel_fused(&wa, ps->body_wall_count > 0 ? &ba : NULL, &pa, &ga, &ia, ps->x0, ps->y0, ps->z0,
                                      &ch, &ps->wall_contacts, &ps->moved2);
    dem_wall_reactions(ps);
    dem_body_reactions(ps);
    ps->has_moved2 = true;  /* the next neighbour update needs no pass of its own */
    ps->forces_current = keep_forces;
    ps->step++;
    ps->profile.pairs += td_wall_time() - t1;
}

bool dem_forces_and_move(td_particles *ps)
{
    if (ps->profile_kernels) {
        dem_forces(ps);
        return false;
    }
    dem_step_fused(ps, !ps->forces_not_needed);
    return true;
}

void dem_set_profile_kernels(td_particles *ps, bool on) { ps->profile_kernels = on; }
void dem_set_fault_checks(td_particles *ps, bool on) { ps->checks_bounds = on; }
void dem_set_forces_needed(td_particles *ps, bool needed) { ps->forces_not_needed = !needed; }
const td_dem_profile *dem_profile(const td_particles *ps) { return &ps->profile; }
void dem_profile_reset(td_particles *ps) { memset(&ps->profile, 0, sizeof ps->profile); }

/* ---- faults (docs/faults.md) ------------------------------------------------------------------
 * Checked after every step on the state alone (no result is changed): one pass over the
 * per-particle arrays, a flag reduced without branches, and only when it is set a second pass that
 * names the first particle at fault. Every TD_DEM_OVERLAP_EVERY steps, one pass over the pair list
 * for overlaps (a distance per listed pair: ~1 % of a step's pair work, spread over 100 steps). */

/* A grain faster than this share of its radius per step: the contact law needs several steps per
   contact, so a grain that crosses half its radius in one has blown up (the dt check gives ~20
   steps per Hertz contact time: this is ~2.5 times the material's shear wave speed). */
#define TD_DEM_STEP_SHARE 0.5
/* A grain outside the domain box by more than the box's largest side has left the bin. */
#define TD_DEM_DOMAIN_MARGIN 1.0
/* A pair overlapping more than this share of the smaller radius (or a grain this deep in a plane
   wall) is a runaway penetration: Hertz contacts of the reference cases stay below ~2 %. */
#define TD_DEM_OVERLAP_SHARE 0.5
enum { TD_DEM_OVERLAP_EVERY = 100 };

/* The first pair (in list order) or plane-wall contact deeper than TD_DEM_OVERLAP_SHARE. */
static td_status dem_check_overlaps(const td_particles *ps, double t, td_error *err)
{
    const td_particles_spec *s = &ps->spec;
    double px = s->periodic_x ? s->hi.x - s->lo.x : 0.0, py = s->periodic_y ? s->hi.y - s->lo.y : 0.0;
    int n = ps->list_count < ps->count ? ps->list_count : ps->count;
    for (int i = 0; i < n && ps->pair_count > 0; ++i) {
        for (int64_t p = ps->pair_start[i]; p < ps->pair_start[i + 1]; ++p) {
            int j = ps->pair_j[p];
            double dx = dem_min_image(ps->x[j] - ps->x[i], px), dy = dem_min_image(ps->y[j] - ps->y[i], py);
            double dz = ps->z[j] - ps->z[i], rmin = fmin(ps->radius[i], ps->radius[j]);
            double reach = ps->radius[i] + ps->radius[j] - TD_DEM_OVERLAP_SHARE * rmin;
            if (!(dx * dx + dy * dy + dz * dz < reach * reach)) continue;
            double d = sqrt(dx * dx + dy * dy + dz * dz);
            return td_error_set(err, TD_ERR_RUNTIME,
                                "dem: runaway penetration at t = %.6g s: particles %d and %d (radii %.3g and %.3g mm) "
                                "overlap by %.3g mm at (%.4g, %.4g, %.4g) m, more than %.0f %% of the smaller radius: "
                                "the grain law no longer keeps them apart (a load far above the bed's, or E too low)",
                                t, ps->tag[i], ps->tag[j], ps->radius[i] * 1e3, ps->radius[j] * 1e3,
                                (ps->radius[i] + ps->radius[j] - d) * 1e3, ps->x[i], ps->y[i], ps->z[i],
                                100.0 * TD_DEM_OVERLAP_SHARE);
        }
    }
    for (int w = 0; w < ps->wall_count; ++w) {
        const td_dem_wall_geom *g = &ps->walls[w].geom;
        if (g->kind != TD_DEM_WALL_PLANE) continue;
        for (int i = 0; i < ps->count; ++i) {
            double gap = g->normal.x * ps->x[i] + g->normal.y * ps->y[i] + g->normal.z * ps->z[i] - g->offset;
            if (!(gap < (1.0 - TD_DEM_OVERLAP_SHARE) * ps->radius[i])) continue;
            return td_error_set(err, TD_ERR_RUNTIME,
                                "dem: runaway penetration at t = %.6g s: particle %d (radius %.3g mm) at (%.4g, %.4g, "
                                "%.4g) m is %.3g mm into plane wall %d, more than %.0f %% of its radius",
                                t, ps->tag[i], ps->radius[i] * 1e3, ps->x[i], ps->y[i], ps->z[i],
                                (ps->radius[i] - gap) * 1e3, w, 100.0 * TD_DEM_OVERLAP_SHARE);
        }
    }
    return TD_OK;
}

bool dem_body_wall_penetration(const td_particles *ps, int *wall, int *particle, double *depth)
{
    if (!ps->checks_bounds || ps->step % TD_DEM_OVERLAP_EVERY != 0) return false;
    for (int w = 0; w < ps->body_wall_count; ++w) {
        const td_dem_wall_geom *g = &ps->body_walls[w].geom;
        if (g->kind == TD_DEM_WALL_MESH) continue;  /* a mesh's depth is per triangle: not bounded here */
        double lo[3] = {-INFINITY, -INFINITY, -INFINITY}, hi[3] = {INFINITY, INFINITY, INFINITY};
        if (g->kind != TD_DEM_WALL_PLANE) dem_body_wall_aabb(g, 0, lo, hi);
        for (int i = 0; i < ps->count; ++i) {
            double r = ps->radius[i], x = ps->x[i], y = ps->y[i], z = ps->z[i];
            if (x < lo[0] - r || x > hi[0] + r || y < lo[1] - r || y > hi[1] + r || z < lo[2] - r || z > hi[2] + r) continue;
            td_vec3 n;
            double gap = dem_body_gap(g, v3(x, y, z), &n);
            if (!(gap < (1.0 - TD_DEM_OVERLAP_SHARE) * r)) continue;
            *wall = w, *particle = i, *depth = r - gap;
            return true;
        }
    }
    return false;
}

td_status dem_check(const td_particles *ps, td_error *err) { return dem_check_at(ps, ps->step * ps->spec.dt, err); }

td_status dem_check_at(const td_particles *ps, double t, td_error *err)
{
    const td_particles_spec *s = &ps->spec;
    /* without the bounds, the same pass with infinite ones: only a NaN or inf fails it */
    const double k = ps->checks_bounds ? TD_DEM_STEP_SHARE / s->dt : INFINITY;  /* speed per metre of radius, 1/s */
    td_vec3 L = v3_sub(s->hi, s->lo);
    double margin = ps->checks_bounds ? TD_DEM_DOMAIN_MARGIN * fmax(L.x, fmax(L.y, L.z)) : INFINITY;
    td_vec3 lo = v3_sub(s->lo, v3(margin, margin, margin)), hi = v3_add(s->hi, v3(margin, margin, margin));
    int bad = 0;
    /* over threads: an OR is the same in any order (serial, this pass was 2 % of a 2-thread step of
       the blade bin, the other thread waiting) */
#pragma omp parallel for schedule(static) reduction(| : bad) if (ps->count >= 4096)
    for (int i = 0; i < ps->count; ++i) {
        double sum = ps->x[i] + ps->y[i] + ps->z[i] + ps->vx[i] + ps->vy[i] + ps->vz[i] + ps->wx[i] + ps->wy[i] + ps->wz[i];
        double v2 = ps->vx[i] * ps->vx[i] + ps->vy[i] * ps->vy[i] + ps->vz[i] * ps->vz[i], vmax = k * ps->radius[i];
        bad |= !isfinite(sum) | !(v2 <= vmax * vmax) | !(ps->x[i] >= lo.x && ps->x[i] <= hi.x) |
               !(ps->y[i] >= lo.y && ps->y[i] <= hi.y) | !(ps->z[i] >= lo.z && ps->z[i] <= hi.z);
    }
    if (!bad) return ps->checks_bounds && ps->step % TD_DEM_OVERLAP_EVERY == 0 ? dem_check_overlaps(ps, t, err) : TD_OK;
    for (int i = 0; i < ps->count; ++i) {
        double sum = ps->x[i] + ps->y[i] + ps->z[i] + ps->vx[i] + ps->vy[i] + ps->vz[i] + ps->wx[i] + ps->wy[i] + ps->wz[i];
        double v2 = ps->vx[i] * ps->vx[i] + ps->vy[i] * ps->vy[i] + ps->vz[i] * ps->vz[i], vmax = k * ps->radius[i];
        int tag = ps->tag[i];
        if (!isfinite(sum))
            return td_error_set(err, TD_ERR_RUNTIME,
                                "dem: particle %d has a non-finite state (NaN or inf) at t = %.6g s (step %lld), "
                                "position (%.4g, %.4g, %.4g) m, velocity (%.4g, %.4g, %.4g) m/s",
                                tag, t, (long long)ps->step, ps->x[i], ps->y[i], ps->z[i], ps->vx[i], ps->vy[i],
                                ps->vz[i]);
        if (!(v2 <= vmax * vmax))
            return td_error_set(err, TD_ERR_RUNTIME,
                                "dem: particle %d blew up at t = %.6g s: %.4g m/s at (%.4g, %.4g, %.4g) m, above %.4g "
                                "m/s (%.0f %% of its radius %.3g mm per step of %.3g s): try a smaller dt or check "
                                "the walls' and bodies' speeds",
                                tag, t, sqrt(v2), ps->x[i], ps->y[i], ps->z[i], vmax, 100.0 * TD_DEM_STEP_SHARE,
                                ps->radius[i] * 1e3, s->dt);
        if (!(ps->x[i] >= lo.x && ps->x[i] <= hi.x) || !(ps->y[i] >= lo.y && ps->y[i] <= hi.y) ||
            !(ps->z[i] >= lo.z && ps->z[i] <= hi.z))
            return td_error_set(err, TD_ERR_RUNTIME,
                                "dem: particle %d left the domain at t = %.6g s: at (%.4g, %.4g, %.4g) m, more than "
                                "%.3g m outside the box [%.4g, %.4g] x [%.4g, %.4g] x [%.4g, %.4g] m (a wall it "
                                "passed through, or a missing floor)",
                                tag, t, ps->x[i], ps->y[i], ps->z[i], margin, s->lo.x, s->hi.x, s->lo.y, s->hi.y,
                                s->lo.z, s->hi.z);
    }
    return TD_OK;
}

td_status dem_step(td_particles *ps, int steps, td_error *err)
{
    for (int k = 0; k < steps; ++k) {
        if (ps->profile_kernels) {
            dem_forces(ps);
            dem_integrate(ps);
        } else {
            dem_step_fused(ps, k + 1 == steps);  /* the forces of the last step stay readable */
        }
    }
    return dem_check(ps, err);
}

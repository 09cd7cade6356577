/* src/dem/dem_world.c: the DEM particles inside a world (SPEC 1 stages; world_internal.h).
 *
 * world_step calls dem_world_forces in TD_STAGE_PARTICLES and dem_world_integrate in
 * TD_STAGE_INTEGRATE when world->particles is set. The particles normally move already in the
 * first (the fused DEM step); with dem_set_profile_kernels they move in the second. A wall attached
 * to a body keeps its pose in the body frame; each step it is placed at the body's current pose and
 * moves with the body's velocity
 * field, and the particles' reaction (force and torque about the wall origin) is applied to the
 * body. The torque is applied as a couple of two forces through body_apply_force (body.h), so fixed and
 * prescribed bodies ignore it exactly as they ignore any other force. Which body shapes become
 * walls is decided here too (dem_world_attach_body_walls: the mesh shapes of moving bodies), so the
 * command line only hands the bed over.
 */
#include "dem.h"

#include "particles_internal.h"

#include "mb/body.h"

void dem_world_set_particles(td_world *world, td_particles *ps)
{
    TD_ASSERT(ps->spec.dt == world->spec.dt);  /* made with the case's dt: the world's, one step */
    world->particles = ps;
    ps->spec.gravity = world->spec.gravity;
    if (world->spec.threads > 0) ps->spec.threads = world->spec.threads;
}

void dem_attach_wall(td_world *world, int wall, int body)
{
    td_particles *ps = world->particles;
    TD_ASSERT(ps && wall >= 0 && wall < ps->wall_count);
    td_dem_wall *pl = &ps->walls[wall];
    td_kin k = body_kin(world, body);
    pl->body = body;
    pl->local_normal = quat_rotate_inv(k.q, pl->geom.normal);
    pl->local_origin = quat_rotate_inv(k.q, v3_sub(pl->geom.origin, k.x));
    pl->local_rot = m3_mul(m3_transpose(quat_to_mat3(k.q)), pl->geom.rot);
}

td_status dem_world_attach_body_walls(td_world *world, td_error *err)
{
    td_particles *ps = world->particles;
    TD_ASSERT(ps);
    for (int i = 0; i < world->shape_count; ++i) {
        const td_shape *sh = &world->shapes[i];
        if (sh->geom.kind != TD_SHAPE_MESH || world->bodies[sh->body].kind == TD_BODY_FIXED) continue;
        td_pose p = pose_mul(pose(world->state[sh->body].x, world->state[sh->body].q), sh->geom.local);
        int wall = dem_add_mesh(ps, &world->meshes[sh->geom.u.mesh.mesh.index], p.p, p.q, 0, err);
        if (wall < 0) return err->status;
        dem_attach_wall(world, wall, sh->body);
    }
    return TD_OK;
}

/* A pure torque tau as a couple: +f at p + a and -f at p, with a perpendicular to tau. */
static void dem_apply_torque(td_world *world, int body, td_vec3 tau, td_vec3 p)
{
    double t = v3_len(tau);
    if (!(t > 0.0)) return;
    td_vec3 u = v3_scale(tau, 1.0 / t);
    td_vec3 a = fabs(u.x) < 0.9 ? v3_normalize(v3_cross(u, v3(1, 0, 0))) : v3_normalize(v3_cross(u, v3(0, 1, 0)));
    td_vec3 f = v3_cross(tau, a);  /* a x (tau x a) = tau for a unit a perpendicular to tau */
    body_apply_force(world, body, f, v3_add(p, a));
    body_apply_force(world, body, v3_neg(f), p);
}

td_status dem_world_forces(td_world *world, td_error *err)
{
    td_particles *ps = world->particles;
    if (!ps) return TD_OK;
    for (int w = 0; w < ps->wall_count; ++w) {
        td_dem_wall *pl = &ps->walls[w];
        if (pl->body < 0) continue;
        td_kin k = body_kin(world, pl->body);
        td_dem_wall_geom *g = &pl->geom;
        g->origin = v3_add(k.x, quat_rotate(k.q, pl->local_origin));
        g->rot = m3_mul(quat_to_mat3(k.q), pl->local_rot);
        /* a plane passes through its origin (dem_add_plane's point), so its offset follows it */
        g->normal = quat_rotate(k.q, pl->local_normal);
        if (g->kind == TD_DEM_WALL_PLANE) g->offset = v3_dot(g->normal, g->origin);
        if (g->kind == TD_DEM_WALL_MESH) dem_mesh_place(pl);
        g->velocity = body_point_velocity(world, pl->body, g->origin);
        g->angular_velocity = k.w;
    }
    /* the particles move in the same pass when they can: nothing between this stage and the
       integration stage reads them (the bodies integrate from their own forces) */
    world->particles_moved = dem_forces_and_move(ps);
    for (int w = 0; w < ps->wall_count; ++w) {
        const td_dem_wall *pl = &ps->walls[w];
        if (pl->body < 0) continue;
        body_apply_force(world, pl->body, pl->force, pl->geom.origin);
        dem_apply_torque(world, pl->body, pl->torque, pl->geom.origin);
    }
    return dem_check(ps, err);
}

void dem_world_integrate(td_world *world)
{
    if (world->particles && !world->particles_moved) dem_integrate(world->particles);
    world->particles_moved = false;
}

/* src/mb/body.c: rigid bodies: prescribed STEP motion, gravity, integration with the planar lock.
 *
 * The planar lock (TD_PLANAR_XZ) lets a 3-D model be compared with the papers' 2-D models: the
 * y-components of force and velocity and the x/z components of torque and angular velocity are
 * removed before and after each step, so a body that starts in the x-z plane stays in it.
 */
#include "body.h"

#include <math.h>
#include <stdio.h>

#include "integrate.h"

void body_update_inverse(td_body *body)
{
    if (body->kind == TD_BODY_DYNAMIC && body->mass > 0.0) {
        body->inv_mass = 1.0 / body->mass;
        body->inv_inertia = m3_inverse(body->inertia);
    } else {
        body->inv_mass = 0.0;
        body->inv_inertia = m3_zero();
    }
}

void body_apply_motion(td_world *world, double t)
{
    for (int i = 0; i < world->body_count; ++i) {
        const td_body *b = &world->bodies[i];
        if (b->kind != TD_BODY_PRESCRIBED || !world_body_in_island(world, i)) continue;
        const td_motion_spec *m = &b->motion;
        td_body_state *s = &world->state[i];
        s->w = m->has_angular ? v3_scale(m->axis, td_step(t, m->w_t0, m->w_v0, m->w_t1, m->w_v1)) : v3_zero();
        s->v = m->has_linear ? v3_scale(m->direction, td_step(t, m->v_t0, m->v_v0, m->v_t1, m->v_v1)) : v3_zero();
    }
}

void body_clear_loads(td_world *world)
{
    td_vec3 g = world->spec.gravity;
    for (int i = 0; i < world->body_count; ++i) {
        if (!world_body_takes_loads(world, i)) continue;
        td_body_load *l = &world->load[i];
        l->force = world->bodies[i].kind == TD_BODY_DYNAMIC ? v3_scale(g, world->bodies[i].mass) : v3_zero();
        l->torque = v3_zero();
        l->contact_force = v3_zero();
    }
}

static void planar_filter(td_vec3 *lin, td_vec3 *ang)
{
    lin->y = 0.0;
    ang->x = 0.0;
    ang->z = 0.0;
}

/* One body; returns false when its state became non-finite or blew up. */
static bool body_step(td_world *world, int i, double dt, bool planar)
{
    const td_body *b = &world->bodies[i];
    td_body_state *s = &world->state[i];
    td_body_load *l = &world->load[i];
    if (b->kind == TD_BODY_FIXED) return true;
    td_vec3 v0 = s->v, w0 = s->w;
    if (b->kind == TD_BODY_PRESCRIBED) {
        s->x = v3_madd(s->x, s->v, dt);
        s->q = quat_integrate(s->q, s->w, dt);
    } else {
        td_vec3 f = l->force, t = l->torque;
        if (planar) {
            /* filter the state too, so that an initial out-of-plane velocity never couples in
               through the gyroscopic term */
            planar_filter(&f, &t);
            planar_filter(&s->v, &s->w);
        }
        rigid_body_step(&s->x, &s->q, &s->v, &s->w, f, t, b->inv_mass, b->inertia, b->inv_inertia, dt);
        if (planar) planar_filter(&s->v, &s->w);
    }
    l->accel = v3_scale(v3_sub(s->v, v0), 1.0 / dt);
    l->alpha = v3_scale(v3_sub(s->w, w0), 1.0 / dt);
    return v3_is_finite(s->x) && v3_is_finite(s->v) && v3_is_finite(s->w) && v3_len(s->v) <= TD_BLOWUP_SPEED;
}

td_status body_integrate(td_world *world, td_error *err)
{
    const double dt = world->spec.dt;
    const bool planar = world->spec.planar == TD_PLANAR_XZ;
    const int n = world->body_count;
    int bad = -1;
    if (n < 256) {
        /* a vehicle has tens of bodies: a thread team costs more than the loop */
        for (int i = 0; i < n; ++i)
            if (!body_step(world, i, dt, planar) && bad < 0) bad = i;
    } else {
        /* bodies are independent here, so the split over threads cannot change any result */
#pragma omp parallel for schedule(static)
        for (int i = 0; i < n; ++i) {
            if (!body_step(world, i, dt, planar)) {
#pragma omp critical(td_body_bad)
                if (bad < 0 || i < bad) bad = i;
            }
        }
    }
    if (bad >= 0) {
        const td_body_state *s = &world->state[bad];
        if (!v3_is_finite(s->x) || !v3_is_finite(s->v) || !v3_is_finite(s->w))
            return td_error_set(err, TD_ERR_RUNTIME,
                                "body '%s' became non-finite (NaN or inf) at t = %.6g s: the run went unstable; "
                                "try a smaller dt or check the stiffnesses",
                                world->bodies[bad].name, world->time);
        return td_error_set(err, TD_ERR_RUNTIME,
                            "body '%s' reached %.3g m/s at t = %.6g s (limit %.0f m/s): the run blew up; "
                            "try a smaller dt or check the stiffnesses",
                            world->bodies[bad].name, v3_len(s->v), world->time, TD_BLOWUP_SPEED);
    }
    return TD_OK;
}

double body_effective_mass(const td_world *w, int a, int b)
{
    bool da = a >= 0 && w->bodies[a].kind == TD_BODY_DYNAMIC;
    bool db = b >= 0 && w->bodies[b].kind == TD_BODY_DYNAMIC;
    if (da && db) return w->bodies[a].mass * w->bodies[b].mass / (w->bodies[a].mass + w->bodies[b].mass);
    if (da) return w->bodies[a].mass;
    if (db) return w->bodies[b].mass;
    return INFINITY;
}




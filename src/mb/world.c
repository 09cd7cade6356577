/* src/mb/world.c: the world owns every array; world_step runs SPEC 1's stages in a fixed order.
 *
 *   1 broadphase + narrowphase  collide_find: sorted contact points of body shapes (collide.c)
 *   2 contacts                  history by key, contact laws per material pair (contact.c)
 *   3 elements                  bushings, joints, springs, motors, in element order (element_world.c)
 *   4 particles                 DEM, when present (dem/dem_world.c)
 *   5 terrain                   continuum soil (when present)
 *   6 integrate                 symplectic Euler (body.c); the implicit integrator (implicit.c)
 *                               runs stages 1-3 itself and replaces this order when it is on
 * Sensors and output are sampled by the caller (cli/run.c) after the step. Each stage is timed into
 * the profile (world_profile) for --profile. Forces are summed in a fixed order (contacts by key,
 * elements by index), so the result does not depend on the thread count. The stages this file
 * calls (contact, element_world, implicit, dem_world) call down into body.c, never back into it;
 * the builders (track, vehicle, terrain) and the sensors sit above the world and use world.h.
 */
#include "world.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "body.h"
#include "contact.h"
#include "dem/dem.h"
#include "element_motor.h"
#include "element_world.h"
#include "fault.h"
#include "implicit.h"
#include "law_penalty.h"
#include "shape.h"
#include "terrain/soil.h"  /* the soil stage hooks (docs/DEVELOPING.md lists this edge) */
#include "world_internal.h"

const char *const td_stage_names[TD_STAGE_COUNT] = {
    "collide", "contacts", "elements", "particles", "terrain", "integrate", "jacobian", "factor", "solve",
    "sensors", "output",
};

td_world_spec td_world_spec_default(void)
{
    td_world_spec s;
    memset(&s, 0, sizeof s);
    s.dt = 1e-4;
    s.gravity = v3(0.0, 0.0, -9.81);
    s.planar = TD_PLANAR_NONE;
    s.threads = 0;
    s.integrator = TD_INTEGRATOR_IMPLICIT;
    s.implicit = td_implicit_spec_default();
    return s;
}

td_implicit_spec td_implicit_spec_default(void)
{
    td_implicit_spec s;
    s.tolerance = 1e-7;
    s.max_iterations = 12;
    s.event_depth = 2e-6;
    s.max_halvings = 14;
    s.error_tolerance = 0.0;
    s.soil_update = TD_SOIL_UPDATE_CONVERGED;
    return s;
}

td_body_spec td_body_spec_default(void)
{
    td_body_spec s;
    memset(&s, 0, sizeof s);
    s.kind = TD_BODY_DYNAMIC;
    s.inertia = m3_zero();
    s.orientation = quat_identity();
    return s;
}

td_world *world_create(const td_world_spec *spec)
{
    td_world *w = td_calloc(1, sizeof *w);
    w->spec = *spec;
    return w;
}

void world_destroy(td_world *w)
{
    if (!w) return;
    for (int i = 0; i < w->shape_count; ++i) td_free(w->shapes[i].points);
    for (int i = 0; i < w->mesh_count; ++i) mesh_free(&w->meshes[i]);
    for (int i = 0; i < w->pair_law_count; ++i) td_free(w->pair_laws[i].params);
    for (int i = 0; i < w->element_count; ++i) td_free(w->elements[i].params);
    if (w->collide) collide_destroy(w->collide);
    implicit_destroy(w->implicit);
    particles_destroy(w->particles);
    soil_destroy(w->terrain);  /* terrain hook */
    td_free(w->materials);
    td_free(w->bodies);
    td_free(w->state);
    td_free(w->load);
    td_free(w->shapes);
    td_free(w->meshes);
    td_free(w->pair_laws);
    td_free(w->pair_law_of);
    td_free(w->elements);
    td_free(w->found);
    td_free(w->contacts);
    td_free(w->contacts_next);
    td_free(w->scratch_in);
    td_free(w->scratch_out);
    td_free(w->scratch_history);
    td_free(w->scratch_index);
    td_free(w->scratch_jac);
    td_free(w->trial_active);
    td_free(w->body_points);
    td_free(w->element_wrench);
    td_free(w->element_lane_index);
    td_free(w->shape_thickness);
    td_free(w);
}

int world_add_material(td_world *w, const td_material_spec *spec)
{
    TD_RESERVE(w->materials, w->material_capacity, w->material_count + 1);
    w->materials[w->material_count] = *spec;
    return w->material_count++;
}

int world_find_material(const td_world *w, const char *name)
{
    for (int i = 0; i < w->material_count; ++i)
        if (strcmp(w->materials[i].name, name) == 0) return i;
    return TD_NULL_INDEX;
}

td_body_id world_add_body(td_world *w, const td_body_spec *spec)
{
    int cap = td_grow_capacity(w->body_capacity, w->body_count + 1);
    if (cap > w->body_capacity) {
        TD_RESIZE(w->bodies, w->body_capacity, cap);
        TD_RESIZE(w->state, w->body_capacity, cap);
        TD_RESIZE(w->load, w->body_capacity, cap);
        w->body_capacity = cap;
    }
    int i = w->body_count++;
    td_body *b = &w->bodies[i];
    memset(b, 0, sizeof *b);
    snprintf(b->name, sizeof b->name, "%s", spec->name);
    b->kind = spec->kind;
    b->mass = spec->mass;
    b->inertia = spec->inertia;
    b->motion = spec->motion;
    b->compute_mass = spec->compute_mass;
    td_body_state *s = &w->state[i];
    s->x = spec->position;
    s->q = quat_normalize(spec->orientation);
    s->v = spec->velocity;
    s->w = spec->angular_velocity;
    memset(&w->load[i], 0, sizeof w->load[i]);
    td_body_id id = {i};
    return id;
}

td_body_id world_find_body(const td_world *w, const char *name)
{
    for (int i = 0; i < w->body_count; ++i)
        if (strcmp(w->bodies[i].name, name) == 0) {
            td_body_id id = {i};
            return id;
        }
    return td_body_null();
}

td_shape_id world_add_shape(td_world *w, td_body_id body, const td_shape_spec *spec)
{
    TD_RESERVE(w->shapes, w->shape_capacity, w->shape_count + 1);
    td_shape *s = &w->shapes[w->shape_count];
    memset(s, 0, sizeof *s);
    s->geom = *spec;
    s->body = body.index;
    if (spec->kind == TD_SHAPE_CONVEX && spec->u.convex.count > 0) {
        s->points = td_alloc((size_t)spec->u.convex.count * sizeof *s->points);
        memcpy(s->points, spec->u.convex.points, (size_t)spec->u.convex.count * sizeof *s->points);
        s->geom.u.convex.points = s->points;
    }
    td_shape_id id = {w->shape_count++};
    return id;
}

td_mesh_id world_add_mesh(td_world *w, const td_mesh *mesh)
{
    TD_RESERVE(w->meshes, w->mesh_capacity, w->mesh_count + 1);
    w->meshes[w->mesh_count] = *mesh;
    td_mesh_id id = {w->mesh_count++};
    return id;
}

void world_add_contact_law(td_world *w, const td_contact_spec *spec)
{
    TD_RESERVE(w->pair_laws, w->pair_law_capacity, w->pair_law_count + 1);
    td_pair_law *p = &w->pair_laws[w->pair_law_count++];
    p->material_a = spec->material_a;
    p->material_b = spec->material_b;
    p->law = spec->law;
    size_t size = td_laws[spec->law].params_size;
    p->params = td_calloc(1, size);
    if (spec->params) memcpy(p->params, spec->params, size);
}

td_element_id world_add_element(td_world *w, const td_element_spec *spec)
{
    TD_RESERVE(w->elements, w->element_capacity, w->element_count + 1);
    td_element *e = &w->elements[w->element_count];
    memset(e, 0, sizeof *e);
    snprintf(e->name, sizeof e->name, "%s", spec->name);
    e->kind = spec->kind;
    e->a = spec->a.index;
    e->b = spec->b.index;
    e->anchor_a = spec->anchor_a;
    e->anchor_b = spec->anchor_b;
    e->axis_a = spec->axis_a;
    e->axis_b = spec->axis_b;
    size_t size = td_elements[spec->kind].params_size;
    e->params = td_calloc(1, size);
    if (spec->params) memcpy(e->params, spec->params, size);
    td_element_id id = {w->element_count++};
    return id;
}

int world_find_element(const td_world *w, const char *name)
{
    for (int i = 0; i < w->element_count; ++i)
        if (strcmp(w->elements[i].name, name) == 0) return i;
    return TD_NULL_INDEX;
}

int world_element_kind(const td_world *w, int element) { return w->elements[element].kind; }

/* ---- finalize ------------------------------------------------------------------------------- */

/* m (|d|^2 1 - d d^T): the inertia a point mass m at d adds about the origin (parallel axes). */
static td_mat3 parallel_axis(double m, td_vec3 d)
{
    td_mat3 r;
    double d2 = v3_dot(d, d);
    for (int i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) r.m[i][k] = m * ((i == k ? d2 : 0.0) - v3_comp(d, i) * v3_comp(d, k));
    return r;
}

/* Mass, centre and inertia from the shapes of a body, for bodies with compute_mass, in one pass:
   inertia about the body origin, then moved to the common centre (parallel axes backwards). The
   body's origin is moved to the centre of mass and the shapes' local poses shifted to match. */
static td_status finalize_mass(td_world *w, int bi, td_error *err)
{
    td_body *b = &w->bodies[bi];
    double m = 0.0;
    td_vec3 first = v3_zero();   /* sum of m_s c_s, kg*m */
    td_mat3 I_o = m3_zero();     /* about the body origin, body axes */
    int n = 0;
    for (int i = 0; i < w->shape_count; ++i) {
        const td_shape *s = &w->shapes[i];
        if (s->body != bi) continue;
        double ms;
        td_vec3 cs;
        td_mat3 Is;
        const td_mesh *mesh = s->geom.kind == TD_SHAPE_MESH ? &w->meshes[s->geom.u.mesh.mesh.index] : NULL;
        shape_mass_properties(&s->geom, s->points, mesh, w->materials[s->geom.material].m.density, &ms, &cs, &Is);
        td_mat3 R = quat_to_mat3(s->geom.local.q);
        td_vec3 d = pose_apply(s->geom.local, cs);
        I_o = m3_add(I_o, m3_add(m3_mul(m3_mul(R, Is), m3_transpose(R)), parallel_axis(ms, d)));
        m += ms;
        first = v3_madd(first, d, ms);
        ++n;
    }
    if (!(m > 0.0))
        return td_error_set(err, TD_ERR_INPUT,
                            "body '%s': compute_mass needs shapes with a volume and a positive material density "
                            "(found %d shape(s), total mass %g kg)",
                            b->name, n, m);
    td_vec3 c = v3_scale(first, 1.0 / m);
    for (int i = 0; i < w->shape_count; ++i)
        if (w->shapes[i].body == bi) w->shapes[i].geom.local.p = v3_sub(w->shapes[i].geom.local.p, c);
    /* the body's reference point was its origin; it is now the centre of mass */
    w->state[bi].x = v3_add(w->state[bi].x, quat_rotate(w->state[bi].q, c));
    b->mass = m;
    b->inertia = m3_add(I_o, m3_scale(parallel_axis(m, c), -1.0));
    return TD_OK;
}

/* Moment of inertia of body i about a world axis (inf for the ground and non-dynamic bodies). */
static double body_axis_inertia(const td_world *w, int i, td_vec3 axis_world)
{
    if (i < 0 || w->bodies[i].kind != TD_BODY_DYNAMIC) return INFINITY;
    td_vec3 ab = quat_rotate_inv(w->state[i].q, axis_world);
    return v3_dot(ab, m3_mul_v(w->bodies[i].inertia, ab));
}

static const char *body_label(const td_world *w, int i) { return i < 0 ? "ground" : w->bodies[i].name; }

/* The implicit step is stable at any dt; what it must resolve is the drive: a motor's STEP ramp
   or a prescribed body's over fewer than TD_RAMP_STEPS steps would be a jerk, not a ramp. Contact
   events are resolved by the substeps (implicit.h); the shortest contact period is reported
   (world_accuracy) so that a user sees how many steps carry it. */
enum { TD_RAMP_STEPS = 10 };
static td_status finalize_accuracy_check(td_world *w, td_error *err)
{
    int motor = element_find("motor");
    for (int i = 0; i < w->element_count; ++i) {
        const td_element *e = &w->elements[i];
        if (e->kind != motor) continue;
        const td_motor_params *p = e->params;
        double ramp = p->t1 - p->t0;
        if (ramp > 0.0 && w->spec.dt > ramp / TD_RAMP_STEPS)
            return td_error_set(err, TD_ERR_INPUT,
                                "dt: %.4g s does not resolve the drive: motor '%s' ramps its speed over %.4g s, so use "
                                "dt <= %.3g s (%d steps over the ramp)",
                                w->spec.dt, e->name, ramp, ramp / TD_RAMP_STEPS, TD_RAMP_STEPS);
    }
    for (int i = 0; i < w->body_count; ++i) {
        const td_motion_spec *m = &w->bodies[i].motion;
        if (w->bodies[i].kind != TD_BODY_PRESCRIBED) continue;
        double ramps[2] = {m->has_angular ? m->w_t1 - m->w_t0 : 0.0, m->has_linear ? m->v_t1 - m->v_t0 : 0.0};
        for (int k = 0; k < 2; ++k)
            if (ramps[k] > 0.0 && w->spec.dt > ramps[k] / TD_RAMP_STEPS)
                return td_error_set(err, TD_ERR_INPUT,
                                    "dt: %.4g s does not resolve the motion of body '%s', which ramps over %.4g s: use "
                                    "dt <= %.3g s (%d steps over the ramp)",
                                    w->spec.dt, w->bodies[i].name, ramps[k], ramps[k] / TD_RAMP_STEPS, TD_RAMP_STEPS);
    }
    return TD_OK;
}

static td_status finalize_dt_check(td_world *w, td_error *err)
{
    double t_min = INFINITY;
    char what[512] = "";
    /* contact laws over every pair of shapes that may touch */
    for (int i = 0; i < w->shape_count; ++i) {
        for (int j = i + 1; j < w->shape_count; ++j) {
            if (!world_shapes_can_touch(w, i, j)) continue;
            int ma = w->shapes[i].geom.material, mb = w->shapes[j].geom.material;
            int pl = w->pair_law_of[ma * w->material_count + mb];
            int ba = w->shapes[i].body, bb = w->shapes[j].body;
            if (pl < 0)
                return td_error_set(err, TD_ERR_INPUT,
                                    "no contact law between materials '%s' and '%s' (shapes of bodies '%s' and '%s' can "
                                    "touch): add one to \"contacts\", or filter the pair with category/mask",
                                    w->materials[ma].name, w->materials[mb].name, w->bodies[ba].name, w->bodies[bb].name);
            const td_pair_law *p = &w->pair_laws[pl];
            double m_eff = body_effective_mass(w, ba, bb);
            double r_eff = contact_effective_radius(w, i, j);
            double t = td_laws[p->law].critical_time(p->params, &w->materials[ma].m, &w->materials[mb].m, m_eff, r_eff);
            if (t < t_min) {
                t_min = t;
                snprintf(what, sizeof what, "the %s contact between '%s' and '%s' (materials '%s'/'%s', m_eff = %.4g kg)",
                         td_laws[p->law].name, w->bodies[ba].name, w->bodies[bb].name, w->materials[ma].name,
                         w->materials[mb].name, m_eff);
            }
        }
    }
    for (int i = 0; i < w->element_count; ++i) {
        const td_element *e = &w->elements[i];
        const td_element_info *info = &td_elements[e->kind];
        if (!info->critical_time) continue;
        double m_eff = body_effective_mass(w, e->a, e->b);
        td_vec3 axis = e->a >= 0 ? quat_rotate(w->state[e->a].q, e->axis_a) : e->axis_a;
        double ia = body_axis_inertia(w, e->a, axis), ib = body_axis_inertia(w, e->b, axis);
        double i_eff = isfinite(ia) && isfinite(ib) ? ia * ib / (ia + ib) : (isfinite(ia) ? ia : ib);
        double t = info->critical_time(e, m_eff, i_eff);
        if (t < t_min) {
            t_min = t;
            snprintf(what, sizeof what, "%s '%s' between '%s' and '%s'", info->name, e->name, body_label(w, e->a),
                     body_label(w, e->b));
        }
    }
    w->critical_dt = t_min;
    snprintf(w->critical_what, sizeof w->critical_what, "%s", what);
    if (w->spec.integrator == TD_INTEGRATOR_IMPLICIT) return finalize_accuracy_check(w, err);
    return law_dt_check(w->spec.dt, t_min, what, err);  /* the grains' check too (particles_material.c) */
}

td_status world_finalize(td_world *w, td_error *err)
{
    if (w->is_finalized) return TD_OK;
    if (!(w->spec.dt > 0.0) || !isfinite(w->spec.dt))
        return td_error_set(err, TD_ERR_INPUT, "dt: expected a positive time step, got %g", w->spec.dt);
    /* 1. mass properties */
    for (int i = 0; i < w->body_count; ++i) {
        td_body *b = &w->bodies[i];
        if (b->compute_mass && b->kind == TD_BODY_DYNAMIC && finalize_mass(w, i, err) != TD_OK) return err->status;
        if (b->kind == TD_BODY_DYNAMIC) {
            if (!(b->mass > 0.0))
                return td_error_set(err, TD_ERR_INPUT, "body '%s': a dynamic body needs a positive mass, got %g kg",
                                    b->name, b->mass);
            if (!(m3_det(b->inertia) > 0.0))
                return td_error_set(err, TD_ERR_INPUT,
                                    "body '%s': a dynamic body needs a positive-definite inertia (kg*m^2)", b->name);
        }
        body_update_inverse(b);
    }
    /* 2. contact laws per material pair, resolved with the two materials */
    int nm = w->material_count;
    w->pair_law_of = td_alloc((size_t)(nm > 0 ? nm * nm : 1) * sizeof *w->pair_law_of);
    for (int i = 0; i < nm * nm; ++i) w->pair_law_of[i] = -1;
    for (int i = 0; i < w->pair_law_count; ++i) {
        td_pair_law *p = &w->pair_laws[i];
        const td_law_info *law = &td_laws[p->law];
        /* rolling resistance and cohesion add to a base law's result; composing laws per pair is
           done by the DEM engine for particles, not yet for body contacts, so refuse it clearly */
        if (law->adds_to_previous)
            return td_error_set(err, TD_ERR_INPUT,
                                "contacts: law '%s' between '%s' and '%s' adds to a base law, which body contacts do "
                                "not support yet; use hertz_mindlin, linear or penalty there",
                                law->name, w->materials[p->material_a].name, w->materials[p->material_b].name);
        if (w->pair_law_of[p->material_a * nm + p->material_b] >= 0)
            return td_error_set(err, TD_ERR_INPUT, "contacts: materials '%s' and '%s' have more than one contact law",
                                w->materials[p->material_a].name, w->materials[p->material_b].name);
        if (p->law == law_find("penalty") && w->spec.integrator == TD_INTEGRATOR_IMPLICIT &&
            ((const td_penalty_params *)p->params)->rate_limit == TD_PENALTY_LIMIT_STEP)
            return td_error_set(err, TD_ERR_INPUT,
                                "contacts: the penalty law between '%s' and '%s' has rate_limit \"step\", which only the "
                                "explicit integrator uses (the implicit one carries the law as written): drop it, or set "
                                "\"integrator\": \"explicit\"",
                                w->materials[p->material_a].name, w->materials[p->material_b].name);
        if (law->resolve) law->resolve(p->params, &w->materials[p->material_a].m, &w->materials[p->material_b].m);
        w->pair_law_of[p->material_a * nm + p->material_b] = i;
        w->pair_law_of[p->material_b * nm + p->material_a] = i;
    }
    /* 3. elements see the assembled initial poses */
    for (int i = 0; i < w->element_count; ++i) {
        td_element *e = &w->elements[i];
        td_kin ka = body_kin(w, e->a), kb = body_kin(w, e->b);
        if (td_elements[e->kind].init) td_elements[e->kind].init(e, &ka, &kb);
    }
    /* 4. collision objects and the contacts' depth bound, 5. the step-size check */
    w->collide = collide_create(w);
    fault_prepare(w);
    if (w->terrain && soil_finalize(w->terrain, w, err) != TD_OK) return err->status;  /* terrain hook */
    if (finalize_dt_check(w, err) != TD_OK) return err->status;
    if (w->spec.integrator == TD_INTEGRATOR_IMPLICIT && w->body_count > 0) w->implicit = implicit_create(w);
    w->is_finalized = true;
    return TD_OK;
}

/* ---- step ----------------------------------------------------------------------------------- */

#define TD_TIMED(w, stage, call)                                   \
    do {                                                           \
        double t0_ = td_wall_time();                               \
        call;                                                      \
        (w)->profile.seconds[stage] += td_wall_time() - t0_;       \
        (w)->profile.calls[stage] += 1;                            \
    } while (0)

td_status world_step(td_world *w, td_error *err)
{
    TD_ASSERT(w->is_finalized);
    td_status st = TD_OK;
    if (w->implicit) {
        if ((st = implicit_step(w, w->implicit, err)) != TD_OK) return st;
        w->time = (double)(w->step + 1) * w->spec.dt;
        w->step += 1;
        return fault_check_contacts(w, err);  /* runaway penetration (fault.h) */
    }
    body_apply_motion(w, w->time);
    body_clear_loads(w);
    int found = 0;
    TD_TIMED(w, TD_STAGE_BROADPHASE, found = collide_find(w->collide, w, &w->found, &w->found_capacity));
    TD_TIMED(w, TD_STAGE_CONTACTS, contact_update(w, found); contact_apply(w));
    TD_TIMED(w, TD_STAGE_ELEMENTS, element_world_apply(w, w->time, w->spec.dt));
    if (w->particles) TD_TIMED(w, TD_STAGE_PARTICLES, st = dem_world_forces(w, err));  /* DEM hook */
    /* terrain hook: the soil's loads at this state, committed at once (explicit: one evaluation a step) */
    if (w->terrain && st == TD_OK)
        TD_TIMED(w, TD_STAGE_TERRAIN, soil_evaluate(w->terrain, w, w->spec.dt, false); st = soil_commit(w->terrain, w, err));
    if (st == TD_OK) TD_TIMED(w, TD_STAGE_INTEGRATE, st = body_integrate(w, err));
    if (w->particles && st == TD_OK) TD_TIMED(w, TD_STAGE_INTEGRATE, dem_world_integrate(w));  /* DEM hook */
    if (st != TD_OK) return st;
    w->time = (double)(w->step + 1) * w->spec.dt;
    w->step += 1;
    return fault_check_contacts(w, err);
}

void world_evaluate_loads(td_world *w)
{
    TD_ASSERT(w->is_finalized);
    double *saved = td_alloc((size_t)(w->element_count > 0 ? w->element_count : 1) * sizeof w->elements[0].state);
    for (int i = 0; i < w->element_count; ++i) memcpy(saved + (size_t)i * TD_ELEMENT_STATE_MAX, w->elements[i].state, sizeof w->elements[i].state);
    body_clear_loads(w);
    int found = collide_find(w->collide, w, &w->found, &w->found_capacity);
    contact_update(w, found);
    double *hist = td_alloc((size_t)(w->contact_count > 0 ? w->contact_count : 1) * sizeof w->contacts[0].history);
    for (int i = 0; i < w->contact_count; ++i) memcpy(hist + (size_t)i * TD_HISTORY_MAX, w->contacts[i].history, sizeof w->contacts[i].history);
    contact_apply(w);
    element_world_apply(w, w->time, w->spec.dt);
    if (w->terrain) soil_evaluate(w->terrain, w, w->spec.dt, false);  /* terrain hook: loads only, nothing committed */
    for (int i = 0; i < w->contact_count; ++i) memcpy(w->contacts[i].history, hist + (size_t)i * TD_HISTORY_MAX, sizeof w->contacts[i].history);
    td_free(hist);
    for (int i = 0; i < w->element_count; ++i) memcpy(w->elements[i].state, saved + (size_t)i * TD_ELEMENT_STATE_MAX, sizeof w->elements[i].state);
    td_free(saved);
}

td_integrator_report world_integrator_report(const td_world *w)
{
    td_integrator_report r;
    memset(&r, 0, sizeof r);
    r.name = w->spec.integrator == TD_INTEGRATOR_IMPLICIT ? "implicit" : "explicit";
    r.explicit_limit = TD_DT_SAFETY * w->critical_dt;
    r.tolerance = w->spec.implicit.tolerance;
    r.error_tolerance = w->spec.implicit.error_tolerance;
    if (w->implicit) {
        td_implicit_stats s = implicit_stats(w->implicit);
        r.substeps = s.substeps;
        r.rejected_events = s.rejected_events;
        r.rejected_newton = s.rejected_newton;
        r.rejected_error = s.rejected_error;
        r.max_error = s.max_error;
        r.iterations = s.iterations;
        r.jacobians = s.jacobians;
        r.analyses = s.analyses;
        r.soil_evaluations = s.soil_evaluations;
        r.pattern_shrinks = s.pattern_shrinks;
        r.island_merges = s.island_merges;
        r.islands = s.islands;
        r.smallest_substep = w->spec.dt / (double)((int64_t)1 << s.smallest_level);
        r.max_correction = s.max_correction;
        r.is_implicit_active = true;
    }
    return r;
}

/* ---- queries -------------------------------------------------------------------------------- */

double world_time(const td_world *w) { return w->time; }
double world_contacts_time(const td_world *w)
{
    if (w->implicit) return w->time;
    return w->step > 0 ? w->time - w->spec.dt : w->time;
}
double world_dt(const td_world *w) { return w->spec.dt; }
int64_t world_step_count(const td_world *w) { return w->step; }
int world_body_count(const td_world *w) { return w->body_count; }

td_pose world_body_pose(const td_world *w, td_body_id id)
{
    return pose(w->state[id.index].x, w->state[id.index].q);
}
td_vec3 world_body_velocity(const td_world *w, td_body_id id) { return w->state[id.index].v; }
td_vec3 world_body_angular_velocity(const td_world *w, td_body_id id) { return w->state[id.index].w; }
const char *world_body_name(const td_world *w, td_body_id id) { return w->bodies[id.index].name; }

const td_profile *world_profile(const td_world *w) { return &w->profile; }
void world_profile_add(td_world *w, td_stage stage, double seconds, int64_t calls)
{
    w->profile.seconds[stage] += seconds;
    w->profile.calls[stage] += calls;
}

td_contact_stats world_contact_stats(const td_world *w)
{
    return (td_contact_stats){w->contact_point_steps, w->contact_limited_steps[0], w->contact_limited_steps[1]};
}

int world_shape_count(const td_world *w) { return w->shape_count; }
const td_shape_spec *world_shape_spec(const td_world *w, int shape) { return &w->shapes[shape].geom; }
const td_vec3 *world_shape_points(const td_world *w, int shape) { return w->shapes[shape].points; }
const td_mesh *world_shape_mesh(const td_world *w, int shape)
{
    const td_shape *sh = &w->shapes[shape];
    return sh->geom.kind == TD_SHAPE_MESH ? &w->meshes[sh->geom.u.mesh.mesh.index] : NULL;
}
int world_shape_body(const td_world *w, int shape) { return w->shapes[shape].body; }
td_pose world_shape_pose(const td_world *w, int shape)
{
    const td_shape *sh = &w->shapes[shape];
    return pose_mul(pose(w->state[sh->body].x, w->state[sh->body].q), sh->geom.local);
}

struct td_particles *world_particles(const td_world *w) { return w->particles; }

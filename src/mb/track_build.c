/* src/mb/track_build.c: a laid-out track system into a world: bodies, shapes and force elements.
 *
 * The steps (numbered as in the code, after Chrono's ChTrackAssemblySinglePin::Assemble):
 *  1. lay out (track_layout: checks, idler travel, one pose per shoe, tooth phase);
 *  2. wheels: one body each, rims (and teeth) as shapes, a revolute joint to the chassis; the
 *     idler's joint goes to a carriage on a prismatic slide, pushed by the tensioner spring with
 *     the preload that balances the pretension;
 *  3. the sprocket's motor: STEP speed ramp, PD-tracked, torque-limited;
 *  4. shoes: one body each at its chord pose, the parts of track_shoe_parts about its centre of
 *     mass;
 *  5. bushings: shoe k's front pin marker to shoe k+1's back pin marker. The markers sit half a
 *     pitch either side of the shoe's pin-line middle, and the layout put every marker on the
 *     path with each bushing's two markers a chord of F_t / k apart (wrap_belt_walk), also where
 *     the belt turns on a wheel, so every zero-length bushing spring starts at F_t: the track is
 *     built pre-tensioned and needs no run-in.
 *
 * Element parameters are set by name through each kind's descriptor table (src/mb/element.c), so this
 * file depends on the element kinds' parameter names, not on their structs. The names used:
 *   bushing:   radial_/axial_stiffness, radial_/axial_damping, rotation_stiffness, rotation_damping,
 *              free_angle, bending_stiffness, bending_damping
 *   revolute, prismatic: stiffness, damping (the joints' holding springs)
 *   spring:    stiffness, damping, preload (force on b along +axis_a; a is the carriage and its axis
 *              points inwards, so the preload pushes the carriage out along the slide)
 *   motor:     stiffness, damping, t0, w0, t1, w1, max_torque (b relative to a about axis_a; a is
 *              the sprocket and its axis -y, so the profile is the sprocket's speed about +y relative
 *              to the chassis, positive driving forward, in every case with or without a chassis)
 * A missing kind or name is refused with a message that says which, so an integration gap shows
 * as one clear error instead of a wrong model.
 *
 * Run in a world by tests/test_vehicle.c and tests/test_vehicle_physics.c, and by the weeder and
 * harvester cases.
 */
#include "track.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "element.h"
#include "mesh.h"  /* world.h on main names struct td_mesh before declaring it */
#include "world.h"

/* N*m/rad: a sprung arm's pivot across its turning axis (keeps the arm in its plane); with the
   arm's mass = its wheel's, sqrt(I/k) stays above 0.3 ms for the weeder's and harvester's wheels */
#define TRACK_ARM_BENDING 1e4

/* A params blob of element kind `name`, filled with the kind's defaults. */
static void *element_blob(const char *name, int *kind, const char *ctx, td_error *err)
{
    *kind = element_find(name);
    if (*kind < 0) {
        td_error_set(err, TD_ERR_INPUT, "%s: this build has no '%s' force element, which the track "
                     "builder needs", ctx, name);
        return NULL;
    }
    const td_element_info *info = &td_elements[*kind];
    char *blob = td_calloc(1, info->params_size ? info->params_size : 1);
    for (int i = 0; i < info->desc_count; ++i)
        memcpy(blob + info->desc[i].offset, &info->desc[i].default_value, sizeof(double));
    return blob;
}

static bool element_set(int kind, void *blob, const char *name, double value, const char *ctx, td_error *err)
{
    const td_element_info *info = &td_elements[kind];
    for (int i = 0; i < info->desc_count; ++i)
        if (strcmp(info->desc[i].name, name) == 0) {
            memcpy((char *)blob + info->desc[i].offset, &value, sizeof(double));
            return true;
        }
    td_error_set(err, TD_ERR_INPUT, "%s: the '%s' force element has no parameter '%s' that the track "
                 "builder sets", ctx, info->name, name);
    return false;
}

/* Adds an element between a and b (b null: the ground, anchor_b and axis_b then in world axes). */
static td_element_id add_element(td_world *world, const char *name, int kind, const void *blob, td_body_id a,
                                 td_vec3 anchor_a, td_vec3 axis_a, td_body_id b, td_vec3 anchor_b, td_vec3 axis_b)
{
    td_element_spec e = {0};
    snprintf(e.name, sizeof e.name, "%.*s", (int)sizeof e.name - 1, name);  /* the builder's names are short */
    e.kind = kind;
    e.a = a;
    e.b = b;
    e.anchor_a = anchor_a;
    e.anchor_b = anchor_b;
    e.axis_a = axis_a;
    e.axis_b = axis_b;
    e.params = blob;
    return world_add_element(world, &e);
}

/* Where a point and a direction of the vehicle frame sit on the chassis body (its frame: vehicle
   axes at its centre of mass) or, for a null chassis, in the world. */
typedef struct chassis_ref {
    td_pose frame;
    td_body_id body;
    td_vec3 com;
} chassis_ref;

static td_vec3 chassis_point(const chassis_ref *c, td_vec3 p)
{
    return td_body_is_null(c->body) ? pose_apply(c->frame, p) : v3_sub(p, c->com);
}
static td_vec3 chassis_axis(const chassis_ref *c, td_vec3 a)
{
    return td_body_is_null(c->body) ? quat_rotate(c->frame.q, a) : a;
}

static td_body_id add_body(td_world *world, const char *name, double mass, td_mat3 inertia, td_vec3 at,
                           td_quat q)
{
    td_body_spec b = td_body_spec_default();
    snprintf(b.name, sizeof b.name, "%.*s", (int)sizeof b.name - 1, name);
    b.kind = TD_BODY_DYNAMIC;
    b.mass = mass;
    b.inertia = inertia;
    b.compute_mass = false;
    b.position = at;
    b.orientation = q;
    return world_add_body(world, &b);
}

void *track_bushing_params(const td_bushing_spec *b, double i_min, int *kind, const char *ctx, td_error *err)
{
    void *bus = element_blob("bushing", kind, ctx, err);
    if (!bus) return NULL;
    /* bending (across the pin): 100 x the pin stiffness keeps the belt flat; damped at 0.1 of
       critical for half a shoe, because an explicit step needs c < 2 I / dt and a shoe's inertia
       across its width is small (a copy of the pin's damping x 100 would set dt ~ 1e-6 s) */
    double k_bend = b->tilt_stiffness > 0 ? b->tilt_stiffness : 100.0 * b->rot_stiffness;
    double c_bend = b->tilt_damping > 0 ? b->tilt_damping : 0.2 * sqrt(k_bend * 0.5 * i_min);
    bool ok = element_set(*kind, bus, "radial_stiffness", b->stiffness, ctx, err) &&
              element_set(*kind, bus, "axial_stiffness", b->stiffness, ctx, err) &&
              element_set(*kind, bus, "radial_damping", b->damping, ctx, err) &&
              element_set(*kind, bus, "axial_damping", b->damping, ctx, err) &&
              element_set(*kind, bus, "rotation_stiffness", b->rot_stiffness, ctx, err) &&
              element_set(*kind, bus, "rotation_damping", b->rot_damping, ctx, err) &&
              element_set(*kind, bus, "bending_stiffness", k_bend, ctx, err) &&
              element_set(*kind, bus, "bending_damping", c_bend, ctx, err) &&
              element_set(*kind, bus, "free_angle", b->free_angle, ctx, err);
    if (!ok) {
        td_free(bus);
        return NULL;
    }
    return bus;
}

void track_ids_free(td_track_ids *ids)
{
    td_free(ids->shoe);
    td_free(ids->bushing);
    ids->shoe = NULL;
    ids->bushing = NULL;
    track_layout_free(&ids->layout);
}

td_status track_build(td_world *world, const td_track_spec *s, td_pose frame, td_body_id chassis,
                      td_vec3 chassis_com, td_track_ids *ids, td_error *err)
{
    memset(ids, 0, sizeof *ids);
    char ctx[TD_NAME_MAX + 16], name[2 * TD_NAME_MAX + 16];
    snprintf(ctx, sizeof ctx, "track '%s'", s->name);
    /* 1. Layout. */
    td_track_layout *L = &ids->layout;
    td_status st = track_layout(s, L, err);
    if (st != TD_OK) return st;
    if (s->shoe.lug_count == 0)
        return td_error_set(err, TD_ERR_INPUT, "%s: shoes: the sprocket's teeth drive the guide lugs; "
                            "expected lug_count 1", ctx);
    double rim_span = 0.5 * s->shoe.lug_width * 1.2;
    for (int i = 0; i < s->wheel_count; ++i) {
        if (rim_span + s->wheels[i].width > 0.5 * s->shoe.width)
            return td_error_set(err, TD_ERR_INPUT, "%s: wheel '%s': rims %.1f mm wide beside a %.1f mm "
                                "lug do not fit on a %.1f mm shoe", ctx, s->wheels[i].name,
                                s->wheels[i].width * 1e3, s->shoe.lug_width * 1e3, s->shoe.width * 1e3);
    }
    chassis_ref cref = {frame, chassis, chassis_com};
    td_vec3 axle = v3(0.0, 1.0, 0.0);
    int k_rev = 0, k_pri = 0, k_spr = 0, k_mot = 0, k_bus = 0;
    void *rev = element_blob("revolute", &k_rev, ctx, err);
    void *pri = rev ? element_blob("prismatic", &k_pri, ctx, err) : NULL;
    void *spr = pri ? element_blob("spring", &k_spr, ctx, err) : NULL;
    void *mot = spr ? element_blob("motor", &k_mot, ctx, err) : NULL;
    /* the shoe's mass properties first: the bushing's bending damping default depends on them */
    td_shape_spec parts[TD_SHOE_PARTS_MAX];
    int np = track_shoe_parts(s, parts);
    td_vec3 com;
    td_mat3 inertia;
    track_parts_mass(parts, np, s->shoe.mass, &com, &inertia);
    double i_min = fmin(inertia.m[0][0], fmin(inertia.m[1][1], inertia.m[2][2]));
    void *bus = mot ? track_bushing_params(&s->bushing, i_min, &k_bus, ctx, err) : NULL;
    bool ok = bus != NULL;
    /* wheel axles and the slide: holding springs stiff against the vehicle's weight (the weeder's
       340 kg on six rollers sinks 0.06 mm at the default 1e7 N/m; td_axle_spec) */
    ok = ok && element_set(k_rev, rev, "stiffness", s->axles.stiffness, ctx, err) &&
         element_set(k_rev, rev, "damping", s->axles.damping, ctx, err) &&
         element_set(k_pri, pri, "stiffness", s->axles.stiffness, ctx, err) &&
         element_set(k_pri, pri, "damping", s->axles.damping, ctx, err);
    ok = ok && element_set(k_spr, spr, "stiffness", s->tensioner.stiffness, ctx, err) &&
         element_set(k_spr, spr, "damping", s->tensioner.damping, ctx, err) &&
         element_set(k_spr, spr, "preload", L->preload, ctx, err);
    const td_drive_spec *d = &s->drive;
    ok = ok && element_set(k_mot, mot, "t0", d->t0, ctx, err) && element_set(k_mot, mot, "w0", d->w0, ctx, err) &&
         element_set(k_mot, mot, "t1", d->t1, ctx, err) && element_set(k_mot, mot, "w1", d->w1, ctx, err) &&
         element_set(k_mot, mot, "stiffness", d->stiffness, ctx, err) &&
         element_set(k_mot, mot, "damping", d->damping, ctx, err) &&
         element_set(k_mot, mot, "max_torque", d->torque_max, ctx, err);
    if (!ok) {
        td_free(rev); td_free(pri); td_free(spr); td_free(mot); td_free(bus);
        track_layout_free(L);
        return err ? err->status : TD_ERR_INPUT;
    }

    /* 2. Wheels, their joints, the idler's slide and spring. */
    double dl = hypot(s->tensioner.dir_x, s->tensioner.dir_z);
    td_vec3 slide = v3(s->tensioner.dir_x / dl, 0.0, s->tensioner.dir_z / dl);
    for (int i = 0; i < s->wheel_count; ++i) {
        const td_wheel_spec *w = &s->wheels[i];
        td_shape_spec parts[TD_WHEEL_PARTS_MAX];
        int n = track_wheel_parts(s, i, L->tooth_phase, parts);
        double r = w->radius, span = 2.0 * (rim_span + w->width);
        double ia = w->inertia > 0.0 ? w->inertia : 0.5 * w->mass * r * r;
        double it = w->mass * (3.0 * r * r + span * span) / 12.0;
        td_vec3 at = v3(L->circles[i].x, s->y, L->circles[i].z);  /* idler: after its travel */
        snprintf(name, sizeof name, "%s.%s", s->name, w->name);
        ids->wheel[i] = add_body(world, name, w->mass, m3_diag(v3(it, ia, it)), pose_apply(frame, at), frame.q);
        for (int p = 0; p < n; ++p) world_add_shape(world, ids->wheel[i], &parts[p]);
        td_body_id host = chassis;
        td_vec3 host_anchor = chassis_point(&cref, at), host_axis = chassis_axis(&cref, axle);
        if (i == L->idler) {
            /* the carriage: a point mass on the slide; the idler turns on it */
            double mc = s->tensioner.carrier_mass, ic = mc * r * r;
            snprintf(name, sizeof name, "%s.%s_slide", s->name, w->name);
            ids->carrier = add_body(world, name, mc, m3_diag(v3(ic, ic, ic)), pose_apply(frame, at), frame.q);
            snprintf(name, sizeof name, "%s.%s_prismatic", s->name, w->name);
            add_element(world, name, k_pri, pri, ids->carrier, v3_zero(), slide, chassis, host_anchor,
                        chassis_axis(&cref, slide));
            /* the spring's seat on the chassis, 0.1 m behind the carriage along the slide */
            snprintf(name, sizeof name, "%s.tensioner", s->name);
            ids->spring = add_element(world, name, k_spr, spr, ids->carrier, v3_zero(), v3_neg(slide), chassis,
                                      chassis_point(&cref, v3_madd(at, slide, -0.1)), chassis_axis(&cref, slide));
            host = ids->carrier;
            host_anchor = v3_zero();
            host_axis = axle;
        }
        if (w->arm_length > 0.0) {
            /* a trailing arm: from the wheel's centre forward (+x) to a pivot on the frame, where a
               bushing holds it like the axles do, but turns about y against the arm's torsion
               spring; the wheel's axle sits at the arm's back end */
            double L_arm = w->arm_length, ma = w->mass, wa = span;
            td_vec3 pivot = v3(at.x + L_arm, at.y, at.z), mid = v3(at.x + 0.5 * L_arm, at.y, at.z);
            td_mat3 ia_arm = m3_diag(v3(ma * wa * wa / 12.0, ma * (L_arm * L_arm + wa * wa) / 12.0,
                                        ma * (L_arm * L_arm + wa * wa) / 12.0));
            snprintf(name, sizeof name, "%s.%s_arm", s->name, w->name);
            td_body_id arm = add_body(world, name, ma, ia_arm, pose_apply(frame, mid), frame.q);
            int k_arm = 0;
            void *pb = element_blob("bushing", &k_arm, ctx, err);
            bool arm_ok = pb && element_set(k_arm, pb, "radial_stiffness", s->axles.stiffness, ctx, err) &&
                          element_set(k_arm, pb, "axial_stiffness", s->axles.stiffness, ctx, err) &&
                          element_set(k_arm, pb, "radial_damping", s->axles.damping, ctx, err) &&
                          element_set(k_arm, pb, "axial_damping", s->axles.damping, ctx, err) &&
                          element_set(k_arm, pb, "rotation_stiffness", w->arm_stiffness, ctx, err) &&
                          element_set(k_arm, pb, "rotation_damping", w->arm_damping, ctx, err) &&
                          element_set(k_arm, pb, "bending_stiffness", TRACK_ARM_BENDING, ctx, err) &&
                          element_set(k_arm, pb, "bending_damping", 0.2 * sqrt(TRACK_ARM_BENDING * ia_arm.m[0][0]),
                                      ctx, err);
            if (!arm_ok) {
                td_free(pb);
                td_free(rev); td_free(pri); td_free(spr); td_free(mot); td_free(bus);
                return err ? err->status : TD_ERR_INPUT;
            }
            snprintf(name, sizeof name, "%s.%s_pivot", s->name, w->name);
            add_element(world, name, k_arm, pb, arm, v3(0.5 * L_arm, 0.0, 0.0), axle, chassis,
                        chassis_point(&cref, pivot), chassis_axis(&cref, axle));
            td_free(pb);
            host = arm;
            host_anchor = v3(-0.5 * L_arm, 0.0, 0.0);
            host_axis = axle;
        }
        snprintf(name, sizeof name, "%s.%s_axle", s->name, w->name);
        add_element(world, name, k_rev, rev, ids->wheel[i], v3_zero(), axle, host, host_anchor, host_axis);
        /* 3. The drive. */
        if (i == L->sprocket) {
            snprintf(name, sizeof name, "%s.motor", s->name);
            ids->motor = add_element(world, name, k_mot, mot, ids->wheel[i], v3_zero(), v3_neg(axle), chassis,
                                     chassis_point(&cref, at), chassis_axis(&cref, v3_neg(axle)));
        }
    }

    /* 4. Shoes. */
    int n = s->shoe.count;
    ids->shoe_count = n;
    ids->shoe = td_alloc(sizeof(td_body_id) * (size_t)n);
    ids->bushing = td_alloc(sizeof(td_element_id) * (size_t)n);
    for (int p = 0; p < np; ++p) parts[p].local.p = v3_sub(parts[p].local.p, com);
    for (int k = 0; k < n; ++k) {
        td_quat q = quat_mul(frame.q, wrap_orientation(L->shoe[k].angle));
        td_vec3 mid = pose_apply(frame, v3(L->shoe[k].x, s->y, L->shoe[k].z));
        snprintf(name, sizeof name, "%s.shoe_%02d", s->name, k);
        ids->shoe[k] = add_body(world, name, s->shoe.mass, inertia, v3_add(mid, quat_rotate(q, com)), q);
        for (int p = 0; p < np; ++p) world_add_shape(world, ids->shoe[k], &parts[p]);
    }
    /* 5. Bushings at the unstretched pitch markers: each starts at F_t. */
    td_vec3 front = v3_sub(v3(0.5 * s->shoe.pitch, 0.0, 0.0), com);
    td_vec3 back = v3_sub(v3(-0.5 * s->shoe.pitch, 0.0, 0.0), com);
    for (int k = 0; k < n; ++k) {
        snprintf(name, sizeof name, "%s.bushing_%02d", s->name, k);
        ids->bushing[k] = add_element(world, name, k_bus, bus, ids->shoe[k], front, axle, ids->shoe[(k + 1) % n],
                                      back, axle);
    }
    td_free(rev); td_free(pri); td_free(spr); td_free(mot); td_free(bus);
    return TD_OK;
}

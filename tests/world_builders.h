/* tests/world_builders.h: tiny world builders shared by the world tests. */
#ifndef TD_TEST_WORLD_BUILDERS_H
#define TD_TEST_WORLD_BUILDERS_H

#include <stdio.h>

#include "law_hertz.h"
#include "mb/law.h"
#include "mb/world.h"
#include "mb/world_internal.h"

static inline td_world *world_new(double dt, td_vec3 g)
{
    td_world_spec ws = td_world_spec_default();
    ws.dt = dt;
    ws.gravity = g;
    return world_create(&ws);
}

/* The same with a chosen integrator (tests of one integrator's own discrete behaviour). */
static inline td_world *world_new_with(double dt, td_vec3 g, td_integrator integrator)
{
    td_world_spec ws = td_world_spec_default();
    ws.dt = dt;
    ws.gravity = g;
    ws.integrator = integrator;
    return world_create(&ws);
}

static inline td_body_id add_body(td_world *w, const char *name, td_body_kind kind, double m, td_vec3 I, td_vec3 x)
{
    td_body_spec b = td_body_spec_default();
    snprintf(b.name, sizeof b.name, "%s", name);
    b.kind = kind;
    b.mass = m;
    b.inertia = m3_diag(I);
    b.position = x;
    return world_add_body(w, &b);
}

/* A glass ball of radius R (mass from 2500 kg/m^3, the given principal inertia) at x over a fixed
   glass floor (the plane z = 0), Hertz-Mindlin with the given restitution and friction 0.5: the
   peer material of the DEM tests (E 5 MPa, nu 0.3). Returns the ball. */
static inline td_body_id hertz_ball_over_floor(td_world *w, double restitution, double R, double inertia, td_vec3 x)
{
    td_material_spec mat = {"glass", {2500.0, 5e6, 0.3}};
    int mi = world_add_material(w, &mat);
    td_hertz_params hp = {.restitution = restitution, .friction = 0.5};
    td_contact_spec cs = {mi, mi, law_find("hertz_mindlin"), &hp};
    world_add_contact_law(w, &cs);
    td_body_id floor = add_body(w, "floor", TD_BODY_FIXED, 0.0, v3_zero(), v3_zero());
    td_shape_spec hs = td_shape_spec_default(TD_SHAPE_HALFSPACE);
    hs.material = mi;
    hs.u.halfspace.normal = v3(0, 0, 1);
    world_add_shape(w, floor, &hs);
    double m = 2500.0 * 4.0 / 3.0 * TD_PI * R * R * R;
    td_body_id ball = add_body(w, "ball", TD_BODY_DYNAMIC, m, v3(inertia, inertia, inertia), x);
    td_shape_spec ss = td_shape_spec_default(TD_SHAPE_SPHERE);
    ss.material = mi;
    ss.u.sphere.radius = R;
    world_add_shape(w, ball, &ss);
    return ball;
}

#endif

/* tests/world_builders.h: tiny world builders shared by the world tests. */
#ifndef TD_TEST_WORLD_BUILDERS_H
#define TD_TEST_WORLD_BUILDERS_H

#include <stdio.h>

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

#endif

/* src/mb/body_drive.c: world_body_drive (body_drive.h). The motion profile is replaced by a
 * constant one (a STEP ramp that ended in the past), so the integrators' own motion code moves the
 * body: nothing here knows the explicit or the implicit step. */
#include "body_drive.h"

#include <math.h>

#include "world_internal.h"

void world_body_drive(td_world *world, td_body_id body, td_vec3 v)
{
    td_body *b = &world->bodies[body.index];
    if (b->kind != TD_BODY_PRESCRIBED) return;
    double s = v3_len(v);
    td_motion_spec m = {0};
    m.has_linear = true;
    m.direction = s > 0.0 ? v3_scale(v, 1.0 / s) : v3(1.0, 0.0, 0.0);
    m.v_t0 = -2.0, m.v_t1 = -1.0;
    m.v_v0 = m.v_v1 = s;
    b->motion = m;
}

td_vec3 world_body_force(const td_world *world, td_body_id body) { return world->load[body.index].force; }

td_vec3 world_body_contact_force(const td_world *world, td_body_id body)
{
    return world->load[body.index].contact_force;
}

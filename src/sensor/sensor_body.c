/* src/sensor/sensor_body.c: sensors on a body (at a point of it, "point" in the body frame): position,
 * velocity, kinematic acceleration, angular velocity and acceleration, the angle about a world
 * axis, the contact force and the total load. One parameter table for all of them: the component
 * ("axis": x, y, z or the norm) in world or body axes ("frame").
 *
 * Accelerations are kinematic: the centre's acceleration is the velocity change of the last step
 * over dt (exactly what the integrator applied), and a body point adds alpha x r + w x (w x r).
 */
#include "sensor_kinds.h"

#include <stddef.h>

#include "mb/body.h"

const td_param_desc body_sensor_desc[TD_BODY_SENSOR_PARAM_COUNT] = {
    {"axis", TD_Q_CHOICE, offsetof(td_body_sensor_params, axis), TD_ANY, TD_OPTIONAL, TD_AXIS_Z,
     "x|y|z|norm: component reported (norm: the magnitude; body_angle: the world axis turned about)"},
    {"frame", TD_Q_CHOICE, offsetof(td_body_sensor_params, frame), TD_ANY, TD_OPTIONAL, 0,
     "world|body: axes of the component"},
};

static const td_body_sensor_params *params_of(const td_sensor_spec *s) { return s->params; }

static double pick(td_vec3 v, const td_sensor_spec *s, td_quat q)
{
    const td_body_sensor_params *p = params_of(s);
    if (p->frame == 1.0) v = quat_rotate_inv(q, v);
    switch ((td_axis)p->axis) {
    case TD_AXIS_X: return v.x;
    case TD_AXIS_Y: return v.y;
    case TD_AXIS_Z: return v.z;
    default: return v3_len(v);
    }
}

static td_vec3 body_point_world(const td_world *w, const td_sensor_spec *s)
{
    const td_body_state *b = &w->state[s->body];
    return v3_add(b->x, quat_rotate(b->q, s->point));
}

void body_position_sample(const td_world *w, const td_sensor_spec *s, void *state, double *out)
{
    (void)state;
    *out = pick(body_point_world(w, s), s, w->state[s->body].q);
}

void body_velocity_sample(const td_world *w, const td_sensor_spec *s, void *state, double *out)
{
    (void)state;
    *out = pick(body_point_velocity(w, s->body, body_point_world(w, s)), s, w->state[s->body].q);
}

void body_acceleration_sample(const td_world *w, const td_sensor_spec *s, void *state, double *out)
{
    (void)state;
    const td_body_state *b = &w->state[s->body];
    const td_body_load *l = &w->load[s->body];
    td_vec3 r = quat_rotate(b->q, s->point);
    td_vec3 a = v3_add(l->accel, v3_add(v3_cross(l->alpha, r), v3_cross(b->w, v3_cross(b->w, r))));
    *out = pick(a, s, b->q);
}

void body_angular_velocity_sample(const td_world *w, const td_sensor_spec *s, void *state, double *out)
{
    (void)state;
    *out = pick(w->state[s->body].w, s, w->state[s->body].q);
}

void body_angular_acceleration_sample(const td_world *w, const td_sensor_spec *s, void *state, double *out)
{
    (void)state;
    *out = pick(w->load[s->body].alpha, s, w->state[s->body].q);
}

/* Rotation of the body about a world axis (its twist part), e.g. the chassis pitch about y. */
void body_angle_sample(const td_world *w, const td_sensor_spec *s, void *state, double *out)
{
    (void)state;
    td_axis axis = (td_axis)params_of(s)->axis;
    td_vec3 n = axis == TD_AXIS_X ? v3(1, 0, 0) : axis == TD_AXIS_Y ? v3(0, 1, 0) : v3(0, 0, 1);
    *out = quat_twist_angle(w->state[s->body].q, n);
}

void contact_force_sample(const td_world *w, const td_sensor_spec *s, void *state, double *out)
{
    (void)state;
    *out = pick(w->load[s->body].contact_force, s, w->state[s->body].q);
}

/* Total load on the body: for a fixed or prescribed body, the reaction it takes (a dragged blade). */
void body_load_sample(const td_world *w, const td_sensor_spec *s, void *state, double *out)
{
    (void)state;
    *out = pick(w->load[s->body].force, s, w->state[s->body].q);
}

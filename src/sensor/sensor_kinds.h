/* src/sensor/sensor_kinds.h: the sensor kinds, one block per file src/sensor/sensor_<kind>.c: the parameters the
 * case gives (a struct of doubles and its td_param_desc table, read by the generic reader), the
 * state, and the functions of its row in td_sensor_kinds (src/sensor/sensor.c). Only sensor.c, the kind
 * files and tests include this; everyone else goes through the table.
 */
#ifndef TD_SENSOR_KINDS_H
#define TD_SENSOR_KINDS_H

#include "sensor.h"

/* ---- src/sensor/sensor_body.c: a quantity of a body (at a point of it) ------------------------
   body_position, body_velocity, body_acceleration, body_angular_velocity,
   body_angular_acceleration, body_angle, contact_force, body_load: one parameter table. */

typedef enum td_axis {
    TD_AXIS_X = 0, TD_AXIS_Y, TD_AXIS_Z,
    TD_AXIS_NORM,    /* magnitude */
    TD_AXIS_COUNT
} td_axis;

typedef struct td_body_sensor_params {
    double axis;     /* td_axis (a TD_Q_CHOICE index) component reported; body_angle: the world axis */
    double frame;    /* 0: world axes, 1: body axes (TD_Q_CHOICE index) */
} td_body_sensor_params;

enum { TD_BODY_SENSOR_PARAM_COUNT = 2 };
extern const td_param_desc body_sensor_desc[TD_BODY_SENSOR_PARAM_COUNT];

void body_position_sample(const struct td_world *w, const td_sensor_spec *s, void *state, double *out);
void body_velocity_sample(const struct td_world *w, const td_sensor_spec *s, void *state, double *out);
void body_acceleration_sample(const struct td_world *w, const td_sensor_spec *s, void *state, double *out);
void body_angular_velocity_sample(const struct td_world *w, const td_sensor_spec *s, void *state, double *out);
void body_angular_acceleration_sample(const struct td_world *w, const td_sensor_spec *s, void *state, double *out);
void body_angle_sample(const struct td_world *w, const td_sensor_spec *s, void *state, double *out);
void contact_force_sample(const struct td_world *w, const td_sensor_spec *s, void *state, double *out);
void body_load_sample(const struct td_world *w, const td_sensor_spec *s, void *state, double *out);

/* ---- src/sensor/sensor_element.c: one reported quantity of a force element (no parameters) ---- */

void element_sample(const struct td_world *w, const td_sensor_spec *s, void *state, double *out);

/* ---- src/sensor/sensor_track_tension.c: tension at a station fixed in the vehicle frame -------- */

typedef struct td_track_tension_params {
    double angle;    /* rad  direction of the station from the wheel centre, from +x towards +z
                        (vehicle frame); NaN: the default for the wheel's role */
} td_track_tension_params;

/* Looked up once the vehicle is built: the station is at radius from the wheel's centre along dir
   (chassis axes), and the bushings of the track are elements bushing_first .. + bushing_count. */
typedef struct td_track_tension_state {
    int wheel;           /* body index of the wheel */
    int frame;           /* body index of the chassis (-1: the world, a track on the ground) */
    td_vec3 dir;         /* 1  chassis body axes */
    double radius;       /* m  wheel radius + pin depth: where the pins pass */
    int bushing_first;   /* element index of <track>.bushing_00; the track's bushings follow */
    int bushing_count;
} td_track_tension_state;

enum { TD_TRACK_TENSION_PARAM_COUNT = 1 };
extern const td_param_desc track_tension_desc[TD_TRACK_TENSION_PARAM_COUNT];

td_status track_tension_resolve(const struct td_world *w, const struct td_vehicle_spec *vehicle, const td_sensor_spec *s,
                                void *state, td_error *err);
void track_tension_sample(const struct td_world *w, const td_sensor_spec *s, void *state, double *out);

#endif

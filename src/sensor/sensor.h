/* src/sensor/sensor.h: sensors named in the case (SPEC 2.7). A kind is one file src/sensor/sensor_<kind>.c (its
 * parameter descriptors, its state, its sample function; src/sensor/sensor_kinds.h) and one row in
 * src/sensor/sensor.c's table. What every sensor has is shared code, never written per kind: the target it
 * is on (a body, an element, a track station: named in the case, looked up in the world), the
 * statistics window (fixed or detected from contacts), the statistics (min/max/mean/rms), the
 * optional 2nd-order Butterworth low-pass and the amplitude.
 */
#ifndef TD_SENSOR_H
#define TD_SENSOR_H

#include "core/core.h"
#include "core/types.h"
#include "params.h"

struct td_world;

/* A window edge: a fixed time, or an instant detected from contacts during the run. */
typedef enum td_window_edge {
    TD_WINDOW_TIME = 0,           /* window_t0 / window_t1 as given */
    TD_WINDOW_FIRST_CONTACT,      /* the first sample with a contact between the two sides */
    TD_WINDOW_LAST_SEPARATION,    /* the first sample without one after the last sample with one */
    TD_WINDOW_EDGE_COUNT
} td_window_edge;

enum { TD_SELECT_PREFIX_MAX = 4 };

/* One side of a contact window's "between": the shapes of the bodies named by a prefix (a body
   is in when its name is the prefix or starts with "<prefix>."), or one shape (an exciter on the
   ground body, which carries the floor too). Filled by case_resolve_sensors. */
typedef struct td_shape_select {
    char prefix[TD_SELECT_PREFIX_MAX][TD_NAME_MAX];
    int prefix_count;
    int shape;                    /* a single shape index, -1 = use the prefixes */
} td_shape_select;

/* What a sensor is on: the keys its kind takes besides its own parameters, named in the case and
   looked up in the world by the shared code (src/io/case_sensors.c), as a contact's "materials". */
typedef enum td_sensor_target {
    TD_SENSOR_ON_BODY = 0,   /* "body", "point": a body and a point of it */
    TD_SENSOR_ON_ELEMENT,    /* "element", "report": one output of a force element */
    TD_SENSOR_ON_TRACK,      /* "track", "station": a place on a vehicle's track */
    TD_SENSOR_TARGET_COUNT
} td_sensor_target;

typedef struct td_sensor_spec {
    char name[TD_NAME_MAX];
    int kind;             /* index into td_sensor_kinds */
    int index;            /* position in the case's "sensors", for messages */

    /* The target (td_sensor_kind.target). Bodies and elements that a vehicle builds exist only
       once the world is built, so a sensor may name them ("left.roller_rear", "left.bushing_07"):
       the loader keeps the name with the index at -1 and case_resolve_sensors looks it up. */
    int body;             /* body index */
    td_vec3 point;        /* m  body frame point */
    int element;          /* element index */
    int report;           /* which entry of the element's report[] */
    char body_name[TD_NAME_MAX];
    char element_name[TD_NAME_MAX];
    char report_name[TD_NAME_MAX];   /* "" = the element kind's first report */
    char track_name[TD_NAME_MAX];
    char station_name[TD_NAME_MAX];  /* a wheel of that track */

    /* The kind's own: its parameters (read through its td_param_desc table, params_size bytes) and
       its state (state_size bytes: what resolve looks up in the built world, and what sample
       carries from one sample to the next). Both are owned by the case; each sensor set samples a
       copy of the state. */
    const void *params;
    void *state;

    /* Shared statistics. Window: [window_t0, window_t1], or edges detected from contacts:
       {"from": "first_contact", "to": "last_separation", "between": [A, B]}; with a TD_WINDOW_TIME
       edge the time is used. */
    double window_t0;     /* s  statistics window start (default 0) */
    double window_t1;     /* s  statistics window end (default: end of run) */
    td_window_edge window_from, window_to;
    char between[2][TD_NAME_MAX];         /* names as given: vehicle, track, body prefix, exciter */
    td_shape_select select[2];            /* resolved in the built world */
    double cutoff;        /* Hz low-pass cutoff, 0 = none */

    /* Amplitude (SPEC 2.7, the harvester paper's section 3): the mean over the complete periods of
       length amplitude_period inside the window of the largest |value| in each period (the filtered
       value when the sensor has a cutoff), as src/analytic/harvester.c measures its model. */
    bool has_amplitude;
    double amplitude_period;  /* s */
} td_sensor_spec;

typedef struct td_sensor_stats {
    double min, max, mean, rms;          /* over the window, raw signal */
    double min_filtered, max_filtered;   /* over the window, low-passed signal (when cutoff > 0) */
    int64_t samples;
    double mean_std_error;               /* standard error of the mean from 20 block averages of the
                                            window (correlated samples; NaN below 40 samples) */
} td_sensor_stats;

struct td_vehicle_spec;

/* One sensor kind: one row of td_sensor_kinds (src/sensor/sensor.c), its code in src/sensor/sensor_<kind>.c. */
typedef struct td_sensor_kind {
    const char *name;     /* JSON "type" value */
    const char *unit;     /* unit of the sampled value ("" for an element: the element's report unit) */
    td_sensor_target target;
    size_t params_size;   /* the kind's parameters, read by the generic reader through desc */
    const td_param_desc *desc;
    int desc_count;
    size_t state_size;
    /* Fills the state from the built world and the vehicle (may be NULL) once they exist; NULL when
       the kind has nothing to look up. Messages start with "sensors[i]"; TD_ERR_INPUT for a name
       that is not there, TD_ERR_RUNTIME for what the loader has checked already. */
    td_status (*resolve)(const struct td_world *world, const struct td_vehicle_spec *vehicle, const td_sensor_spec *s,
                         void *state, td_error *err);
    /* The value now. Pure in world and spec; may update state. */
    void (*sample)(const struct td_world *world, const td_sensor_spec *s, void *state, double *out);
    const char *doc;
} td_sensor_kind;

extern const td_sensor_kind td_sensor_kinds[];
extern const int td_sensor_kind_count;
int sensor_kind_find(const char *name);
/* The keys a target takes ("body", "point"), NULL-terminated, and the word for messages ("body"). */
const char *const *sensor_target_keys(td_sensor_target target);
const char *sensor_target_word(td_sensor_target target);

/* Shapes of the world that a window side selects (the shape, or every shape of a body the prefixes
   name), and the shape of body whose local pose is at (x, y) within 1e-9 m of a cylinder: -1 if none. */
int sensor_select_shape_count(const struct td_world *world, const td_shape_select *sel);
int sensor_find_cylinder_shape(const struct td_world *world, int body, double x, double y);

/* ---- recording -------------------------------------------------------------------------------
 * A td_sensor_set samples every sensor after every step and keeps the whole record in memory (a
 * double per sensor and step, twice with a filter), so that windows can be chosen after the run
 * (e.g. from the first to the last contact with an exciter) and statistics never depend on the
 * output interval. */

typedef struct td_sensor_set td_sensor_set;

td_sensor_set *sensor_set_create(const struct td_world *world, const td_sensor_spec *specs, int count);
void sensor_set_destroy(td_sensor_set *set);
/* Samples every sensor at the world's current time. */
void sensor_set_sample(td_sensor_set *set, const struct td_world *world);
int sensor_set_count(const td_sensor_set *set);
const td_sensor_spec *sensor_set_spec(const td_sensor_set *set, int i);
const char *sensor_set_unit(const td_sensor_set *set, int i);
/* Latest raw and filtered values (filtered = raw without a cutoff). */
double sensor_set_value(const td_sensor_set *set, int i);
double sensor_set_filtered(const td_sensor_set *set, int i);
/* The window of sensor i as used: fixed times, or the edges detected from contacts so far (an edge
   never detected: NaN, returns false). t1 of a fixed window without an end: the last sample. */
bool sensor_set_window(const td_sensor_set *set, int i, double *t0, double *t1);
/* The amplitude of sensor i over [t0, t1] (see td_sensor_spec.has_amplitude): NaN for an empty window. */
/* std_error (may be NULL) gets the standard error of that mean over the periods (NaN below 2). */
double sensor_set_amplitude(const td_sensor_set *set, int i, double t0, double t1, double *std_error);
/* The same from arrays: mean over the complete periods [t0 + k T, t0 + (k+1) T) of max |x|; when
   no period is complete, the max |x| over the window. periods (may be NULL) gets the count used,
   std_error (may be NULL) the sample standard deviation of the periods' maxima over sqrt(count)
   (NaN for fewer than 2 periods): how far another stretch of the same motion could put the mean. */
double sensor_amplitude(const double *t, const double *x, int64_t n, double t0, double t1, double period,
                        int *periods, double *std_error);
/* Statistics over [t0, t1] (s); t1 < 0 means up to the last sample. */
td_sensor_stats sensor_set_stats(const td_sensor_set *set, int i, double t0, double t1);
/* Recorded samples: times and raw values of sensor i (count returned). */
int64_t sensor_set_record(const td_sensor_set *set, int i, const double **t, const double **raw,
                          const double **filtered);

/* Checkpoints (docs/checkpoints.md): the whole record, the filters' memory, the kinds' states and
   the detected window edges out, and back into a set made from the same case (TD_ERR_INPUT, with
   in's error set, when it does not fit). */
struct td_state_out;
struct td_state_in;
void sensor_set_state_write(const td_sensor_set *set, struct td_state_out *out);
td_status sensor_set_state_read(td_sensor_set *set, struct td_state_in *in);

/* 2nd-order Butterworth low-pass, bilinear transform with frequency prewarping. */
typedef struct td_butterworth {
    double b0, b1, b2, a1, a2;  /* coefficients */
    double x1, x2, y1, y2;      /* state */
    bool started;
} td_butterworth;
td_butterworth butterworth_lowpass(double cutoff_hz, double sample_hz);
double butterworth_filter(td_butterworth *f, double x);

#endif

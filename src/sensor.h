/* src/sensor.h: sensors named in the case (SPEC 2.7). One row per kind in src/sensor.c's table;
 * sampling is per kind, statistics (min/max/mean/rms over a window) and the optional 2nd-order
 * Butterworth low-pass are shared code, never written per sensor.
 */
#ifndef TD_SENSOR_H
#define TD_SENSOR_H

#include "types.h"

struct td_world;

typedef enum td_axis {
    TD_AXIS_X = 0, TD_AXIS_Y, TD_AXIS_Z,
    TD_AXIS_NORM,    /* magnitude */
    TD_AXIS_COUNT
} td_axis;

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

typedef struct td_sensor_spec {
    char name[TD_NAME_MAX];
    int kind;             /* index into td_sensor_kinds */
    int body;             /* body index, for body sensors */
    td_vec3 point;        /* m  body frame point, for body sensors */
    td_axis axis;         /* component reported */
    bool body_axes;       /* component in body axes instead of world axes */
    int element;          /* element index, for element sensors */
    int report;           /* which entry of the element's report[] */
    double window_t0;     /* s  statistics window start (default 0) */
    double window_t1;     /* s  statistics window end (default: end of run) */
    double cutoff;        /* Hz low-pass cutoff, 0 = none */
    /* Bodies and elements that a vehicle builds exist only once the world is built, so a sensor
       may name them ("left.roller_rear", "left.bushing_07"): the loader keeps the name with the
       index at -1 and case_resolve_sensors looks it up in the built world. */
    char body_name[TD_NAME_MAX];
    char element_name[TD_NAME_MAX];
    char report_name[TD_NAME_MAX];   /* "" = the element kind's first report */
    int index;            /* position in the case's "sensors", for messages */

    /* Contact-detected windows: {"from": "first_contact", "to": "last_separation", "between": [A, B]}.
       With a TD_WINDOW_TIME edge the time above is used. */
    td_window_edge window_from, window_to;
    char between[2][TD_NAME_MAX];         /* names as given: vehicle, track, body prefix, exciter */
    td_shape_select select[2];            /* resolved in the built world */

    /* Amplitude (SPEC 2.7, the harvester paper's section 3): the mean over the complete periods of
       length amplitude_period inside the window of the largest |value| in each period (the filtered
       value when the sensor has a cutoff), as src/analytic/harvester.c measures its model. */
    bool has_amplitude;
    double amplitude_period;  /* s */

    /* track_tension: the axial force of whichever bushing of a track is nearest a station fixed in
       the vehicle frame, at station_radius from a wheel's centre along station_dir (chassis axes). */
    char track_name[TD_NAME_MAX];
    char station_name[TD_NAME_MAX];       /* a wheel of that track */
    bool station_angle_given;
    double station_angle;     /* rad  direction from the wheel centre, from +x towards +z (vehicle frame) */
    int station_wheel;        /* body index of the wheel */
    int station_frame;        /* body index of the chassis (-1: the world, a track on the ground) */
    td_vec3 station_dir;      /* 1  chassis body axes */
    double station_radius;    /* m  wheel radius + pin depth: where the pins pass */
    int bushing_first;        /* element index of <track>.bushing_00; the track's bushings follow */
    int bushing_count;
} td_sensor_spec;

typedef struct td_sensor_stats {
    double min, max, mean, rms;          /* over the window, raw signal */
    double min_filtered, max_filtered;   /* over the window, low-passed signal (when cutoff > 0) */
    int64_t samples;
    double mean_std_error;               /* standard error of the mean from 20 block averages of the
                                            window (correlated samples; NaN below 40 samples) */
} td_sensor_stats;

typedef struct td_sensor_kind {
    const char *name;     /* JSON "type" value */
    const char *unit;     /* unit of the sampled value */
    bool needs_body;
    bool needs_element;
    bool needs_track;     /* names a track (and a station on it) */
    double (*sample)(const struct td_world *world, const td_sensor_spec *spec);
    const char *doc;
} td_sensor_kind;

extern const td_sensor_kind td_sensor_kinds[];
extern const int td_sensor_kind_count;
int sensor_kind_find(const char *name);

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
double sensor_set_amplitude(const td_sensor_set *set, int i, double t0, double t1);
/* The same from arrays: mean over the complete periods [t0 + k T, t0 + (k+1) T) of max |x|; when
   no period is complete, the max |x| over the window. periods (may be NULL) gets the count used. */
double sensor_amplitude(const double *t, const double *x, int64_t n, double t0, double t1, double period,
                        int *periods);
/* Statistics over [t0, t1] (s); t1 < 0 means up to the last sample. */
td_sensor_stats sensor_set_stats(const td_sensor_set *set, int i, double t0, double t1);
/* Recorded samples: times and raw values of sensor i (count returned). */
int64_t sensor_set_record(const td_sensor_set *set, int i, const double **t, const double **raw,
                          const double **filtered);

/* 2nd-order Butterworth low-pass, bilinear transform with frequency prewarping. */
typedef struct td_butterworth {
    double b0, b1, b2, a1, a2;  /* coefficients */
    double x1, x2, y1, y2;      /* state */
    bool started;
} td_butterworth;
td_butterworth butterworth_lowpass(double cutoff_hz, double sample_hz);
double butterworth_filter(td_butterworth *f, double x);

#endif

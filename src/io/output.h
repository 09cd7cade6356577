/* src/io/output.h: run outputs (SPEC 2.7). series.csv is flushed row by row in whole lines, so a
 * killed run leaves a valid file up to its last flush; summary.json is written to a temporary
 * file and renamed, so it is either the old one, absent, or complete.
 */
#ifndef TD_OUTPUT_H
#define TD_OUTPUT_H

#include <stdint.h>

#include "core/core.h"
#include "sensor/sensor.h"

typedef struct td_series td_series;

/* Opens DIR/series.csv-like file with a header "t [s],name [unit],...". */
td_series *series_open(const char *path, int column_count, const char *const *names,
                       const char *const *units, td_error *err);
/* Continues a run's series file (a resumed run, docs/checkpoints.md): cut back to bytes (whole rows
   up to the checkpoint), then appended to; a file shorter than that is TD_ERR_INPUT. */
td_series *series_reopen(const char *path, int column_count, int64_t bytes, td_error *err);
/* Flushes (and syncs) the rows written so far and returns the file's length in bytes. */
int64_t series_bytes(td_series *s);
void series_write(td_series *s, double t, const double *values);
void series_flush(td_series *s);
void series_close(td_series *s);

typedef struct td_summary_sensor {
    const char *name;
    const char *unit;
    td_sensor_stats stats;
    bool has_filter;      /* write min_filtered / max_filtered */
    bool has_amplitude;   /* write amplitude */
    double amplitude;
    double amplitude_std_error;  /* written when finite */
    bool has_window;      /* write "window": {"t0", "t1", "from", "to"} */
    double window_t0, window_t1;  /* s (NaN: an edge that was never detected, written as null) */
    const char *window_from, *window_to;  /* "time", "first_contact", "last_separation" */
} td_summary_sensor;

typedef struct td_summary_value {  /* extra top-level or "results" numbers, e.g. bed porosity */
    const char *name;
    const char *unit;
    double value;
} td_summary_value;

typedef struct td_summary {
    const char *case_path;
    const char *case_name;
    const char *params_json;   /* the case as run, a JSON text */
    const char *integrator;    /* "implicit" or "explicit", or NULL */
    double dt;                 /* s */
    int64_t steps;
    double sim_time_s;
    double wall_s;
    double rtf;                /* simulated seconds per wall second */
    int threads;
    double peak_rss_mb;        /* MB  peak resident set of the process (0: unknown, not written) */
    const char *status;        /* "ok" or "failed: <message>" */
    const td_summary_sensor *sensors;
    int sensor_count;
    const td_summary_value *values;   /* written under "results" */
    int value_count;
    const double *profile_s;   /* seconds per stage, or NULL */
    const char *const *profile_names;
    int profile_count;
} td_summary;

td_status summary_write(const char *path, const td_summary *s, td_error *err);

/* A sensor's statistics as summary.json holds them (cJSON writes doubles so that they read back
   to the same bits). */
typedef struct td_summary_stats {
    char name[TD_NAME_MAX];
    td_sensor_stats stats;
} td_summary_stats;
/* Reads back a summary.json's status ("ok", "failed: ...") and sensors' statistics into *sensors
   (allocated, *count of them): a resumed sweep takes a finished run's responses from it. */
td_status summary_read_stats(const char *path, char *status, size_t status_size, td_summary_stats **sensors,
                             int *count, td_error *err);

/* mkdir -p: dir and every missing folder above it. On failure, status and "what: cannot create
   folder 'f': reason" (what names the option or file that asked for it, e.g. "--out out/x"), or
   "what: 'dir' exists and is not a folder". The one folder maker of run, compare and sweep. */
td_status output_make_dirs(const char *dir, const char *what, td_status status, td_error *err);

#endif

/* src/io/compare_case.h: what `trackdem compare` reads as JSON (cJSON stays under src/io/):
 * which analytic models a case file names and whether it has a resolved part (compare_case_probe),
 * and the sensor statistics of a finished run's summary.json (compare_summary_*), read back from
 * the file the run wrote, so that compare sets side by side exactly what a user sees there.
 */
#ifndef TD_COMPARE_CASE_H
#define TD_COMPARE_CASE_H

#include <stdbool.h>

#include "core/core.h"
#include "core/types.h"

typedef struct td_compare_probe {
    bool has_tcpca;      /* "analytic": {"tcpca": ...} */
    bool has_harvester;  /* "analytic": {"harvester": ...} */
    bool has_tension;    /* "analytic": {"tension": ...} */
    bool has_resolved;   /* any top-level key besides name, why, comment*, analytic: something to run */
    bool is_sweep;       /* a sweep file ("factors" and "design"), not a case */
    char name[TD_NAME_MAX]; /* "name", or the file's base name without .json */
} td_compare_probe;

/* Reads the JSON at path and fills probe. Unreadable or malformed JSON: TD_ERR_INPUT naming the file. */
td_status compare_case_probe(const char *path, td_compare_probe *probe, td_error *err);

/* One number of summary.json: sensors.<sensor>.<stat>. */
typedef struct td_compare_stat {
    char sensor[TD_NAME_MAX];
    char stat[32];       /* "min", "max", "min_filtered", "amplitude", ... */
    double value;        /* NaN when the summary holds null (a non-finite statistic) */
} td_compare_stat;

/* The window a sensor's statistics are over (summary.json sensors.<name>.window). */
typedef struct td_compare_window {
    char sensor[TD_NAME_MAX];
    double t0, t1;       /* s  NaN when an edge was not detected */
    char from[32], to[32];  /* "time", "first_contact", "last_separation" */
} td_compare_window;

typedef struct td_compare_summary {
    char status[512];    /* "ok" or "failed: ..." as the run wrote it */
    char integrator[16]; /* "implicit" or "explicit" ("" when the summary does not say) */
    double dt;           /* s    the run's step */
    double max_correction;   /* m/s  implicit: the largest final Newton correction accepted (NaN: none) */
    double redone;           /* 1    implicit: substeps redone per accepted substep (NaN: none) */
    td_compare_stat *stats;
    int stat_count;
    td_compare_window *windows;
    int window_count;
} td_compare_summary;

/* Reads path (a summary.json). A missing or malformed file is TD_ERR_RUNTIME (the run wrote it). */
td_status compare_summary_load(const char *path, td_compare_summary *s, td_error *err);
void compare_summary_free(td_compare_summary *s);
/* The statistic, or false when the summary has no such sensor or statistic. */
bool compare_summary_stat(const td_compare_summary *s, const char *sensor, const char *stat, double *value);
/* The window of a sensor, or NULL when the summary gives none. */
const td_compare_window *compare_summary_window(const td_compare_summary *s, const char *sensor);
/* True when the summary has a sensor of that name (with any statistic). */
bool compare_summary_has_sensor(const td_compare_summary *s, const char *sensor);

#endif

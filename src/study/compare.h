/* src/study/compare.h: `trackdem compare` (issue 5 §3, SPEC 2.8): a resolved run and the paper's analytic
 * model on the same case file, side by side (docs/compare.md).
 *
 *   CASE.json ─► case_analytic_load ─► model (tcpca | harvester | tension) ─► analytic column
 *             └► run_case ─► DIR/summary.json ─► sensor statistic ───────────► resolved column
 *                                                    compare.csv, the printed table, DIR/plots/compare_(name).png
 *
 * What is compared is data: one row of td_compare_metrics per metric names the analytic output,
 * the sensor and the summary.json statistic it is set against (compare_metric.c). A sensor that a
 * model needs and the case lacks is bad input (exit 2) found before anything runs; a run that
 * fails keeps its analytic numbers, leaves the resolved cells empty, says "failed: ..." in the
 * row's status and makes the exit code 1.
 */
#ifndef TD_COMPARE_H
#define TD_COMPARE_H

#include <stdbool.h>
#include <stdio.h>

#include "core/core.h"
#include "core/types.h"

typedef enum td_compare_model {
    TD_COMPARE_TCPCA = 0,   /* weeder paper eqs 1-7 vs the rear-roller accelerometer */
    TD_COMPARE_HARVESTER,   /* harvester paper eqs 3-14 vs the centre-of-gravity accelerations */
    TD_COMPARE_TENSION,     /* miner paper eqs 1-22 vs track-tension sensors */
    TD_COMPARE_MODEL_COUNT
} td_compare_model;

extern const char *const compare_model_names[TD_COMPARE_MODEL_COUNT];  /* "tcpca", "harvester", "tension" */

/* One metric of a model: which analytic output it is and what it is set against. */
typedef struct td_compare_metric {
    td_compare_model model;
    const char *metric;      /* compare.csv "metric" */
    const char *sensor;      /* the case's sensor (by name) */
    const char *stat;        /* its statistic in summary.json: min, max, min_filtered, amplitude, mean */
    bool required;           /* the case must have the sensor (else bad input) */
    const char *unit;
    const char *doc;         /* what the analytic number is, with the paper's equations */
} td_compare_metric;

extern const td_compare_metric td_compare_metrics[];
extern const int td_compare_metric_count;

/* One row of compare.csv. */
typedef struct td_compare_row {
    char metric[48];
    double analytic;             /* in unit; NaN: not available */
    double resolved;             /* in unit; NaN: not available (status says why) */
    char unit[16];
    char case_name[TD_NAME_MAX];
    char status[512];            /* "ok", "failed: <why>", "no resolved run: <why>", ... */
} td_compare_row;

typedef struct td_compare_table {
    td_compare_row *rows;
    int count;
    int capacity;
} td_compare_table;

/* (resolved - analytic) / |analytic|: NaN when either is missing, or when analytic is 0 and
   resolved is not (0 when both are 0). "0" here is within 64 eps of max(|analytic|, |resolved|):
   a model value that is zero to rounding gives no meaningful ratio. */
double compare_relative_difference(double analytic, double resolved);
td_compare_row *compare_table_add(td_compare_table *t, const char *case_name, const char *metric, double analytic,
                                  double resolved, const char *unit, const char *status);
/* compare.csv: "metric,analytic,resolved,relative_difference,unit,case,status", numbers %.9g,
   empty cells for missing numbers. */
td_status compare_table_write_csv(const td_compare_table *t, const char *path, td_error *err);
void compare_table_print(const td_compare_table *t, FILE *f);
/* The row of case_name and metric, or NULL. */
const td_compare_row *compare_table_find(const td_compare_table *t, const char *case_name, const char *metric);
void compare_table_free(td_compare_table *t);

typedef struct td_compare_options {
    const char *const *inputs;     /* case files, or sweep files (each run of the design is compared) */
    int input_count;
    const char *out_dir;           /* NULL: out/compare_<case name> (one case) or out/compare */
    const char *const *overrides;  /* --set for every input: "analytic.*" go to the model too */
    int override_count;
    int threads;                   /* 0: the case's */
    int jobs;                      /* resolved runs at once, each a `trackdem run` process (1: one
                                      after another, in this process) */
    bool quiet;                    /* no progress line, no table on stdout */
} td_compare_options;

/* The whole command; returns the exit code (TD_EXIT_*), messages on stderr. */
int compare_main(const td_compare_options *opt);

/* ---- one compared case (compare_metric.c) -------------------------------------------------- */

/* What one case brings: its models' analytic numbers, one per entry of td_compare_metrics. */
typedef struct td_compare_case {
    char path[512];
    char name[TD_NAME_MAX];
    const char **overrides;        /* owned array of borrowed or owned strings, see compare.c */
    int override_count;
    bool models[TD_COMPARE_MODEL_COUNT];
    bool has_resolved;             /* something to run (else: the analytic column only) */
    bool analytic_sweep;           /* a run of a sweep in "mode": "analytic": its base case may have a
                                      resolved part, but the sweep's factors set only the model */
    double analytic[64];           /* by index into td_compare_metrics; NaN where not evaluated */
    double speed;                  /* m/s   tcpca group speed or harvester speed (for the plots) */
    double exciter_height;         /* m     tcpca group H_R */
    char out_dir[512];
    char note[512];                /* the windows the resolved statistics are over, printed under the table */
} td_compare_case;

/* Evaluates the analytic model(s) of c (path, overrides, models set) into c->analytic. Bad
   parameters are TD_ERR_INPUT. */
td_status compare_case_analytic(td_compare_case *c, td_error *err);
/* Checks, before anything runs, that the case has every sensor its models need. */
td_status compare_case_check_sensors(const td_compare_case *c, const char *const *sensor_names, int sensor_count,
                                     td_error *err);

/* DIR/plots/compare_*.png and their .dat data (compare_plot.c); returns the number of plots. */
int compare_plots_write(const td_compare_case *cases, int n, const td_compare_table *t, const char *out_dir);

#endif

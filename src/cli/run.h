/* src/cli/run.h: one resolved run of a case, as `trackdem run` does it; also used by sweep and compare. */
#ifndef TD_RUN_H
#define TD_RUN_H

#include <stdbool.h>
#include <stdint.h>

#include "core/core.h"
#include "sensor/sensor.h"

typedef struct td_run_options {
    const char *case_path;
    const char *const *overrides;   /* "a.b=value" (--set) */
    int override_count;
    const char *out_dir;            /* NULL: out/<case name> */
    int threads;                    /* 0: the case's, else OpenMP's default */
    bool profile;                   /* print the time per stage */
    bool quiet;                     /* no progress line */
    bool write_outputs;             /* summary.json, series.csv, plots */
    const struct td_checkpoint *resume; /* continue from this checkpoint (in out_dir), or NULL */
} td_run_options;

typedef struct td_run_sensor {
    char name[TD_NAME_MAX];
    char unit[16];
    td_sensor_stats stats;
    bool has_filter;
    double window_t0, window_t1;   /* s  the window the statistics are over (NaN: not detected) */
    bool window_detected;          /* an edge came from contacts (first_contact / last_separation) */
    bool has_amplitude;
    double amplitude;              /* the sensor's unit (see td_sensor_spec.has_amplitude) */
    double amplitude_std_error;    /* its standard error over the periods (NaN below 2 periods) */
} td_run_sensor;

typedef struct td_run_result {
    char out_dir[512];
    double dt;            /* s */
    int64_t steps;
    double sim_time_s;
    double wall_s;
    double rtf;
    int threads;
    td_run_sensor *sensors;
    int sensor_count;
} td_run_result;

/* A soil-bin case's grains (made, or loaded from its bed file) into the built world, its body shapes
   made their walls; the bed's statistics into values (up to TD_RUN_VALUES_MAX in all). Also used by
   `trackdem bench case`. */
enum { TD_RUN_VALUES_MAX = 32 };
struct td_case;
struct td_world;
struct td_summary_value;
td_status run_attach_soil(struct td_case *c, struct td_world *w, const char *out_dir, bool write_outputs,
                          struct td_summary_value *values, int *value_count, td_error *err);

td_run_options td_run_options_default(void);
struct td_checkpoint;
/* Loads, builds, runs and writes the outputs. Bad input: TD_ERR_INPUT and nothing written.
   A runtime fault: TD_ERR_RUNTIME, with the outputs up to that point written and valid. With
   opt->resume, the run continues from the checkpoint (which must be the case's: TD_ERR_INPUT and
   nothing touched otherwise), series.csv cut back to its rows at the checkpoint and appended to.
   With the case's output.checkpoint_interval, out_dir/checkpoint.tdc is written as the run goes. */
td_status run_case(const td_run_options *opt, td_run_result *result, td_error *err);
void run_result_free(td_run_result *result);

#endif

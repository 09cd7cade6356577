/* src/io/plot.h: PNG plots with gnuplot when it is installed (SPEC 2.7); a missing gnuplot is not
 * an error, the run only says that it made no plots. */
#ifndef TD_PLOT_H
#define TD_PLOT_H

#include <stdbool.h>

#include "sensor/sensor.h"

/* True when `gnuplot` is on PATH. */
bool plot_available(void);
/* One PNG per column of series.csv: out_dir/plots/<name>.png (value, and its low-passed twin when
   filtered[i]). column i+2 of the CSV holds sensor i (column 1 is time). Returns the number of
   plots written. */
int plot_series(const char *out_dir, const char *series_csv, int count, const char *const *names,
                const char *const *units, const bool *filtered);
/* The run's plots from its sensor set: out_dir/plots/<name>.png per sensor, with its statistics
   window [t0[i], t1[i]] (s, NaN: none) shaded, and out_dir/plots/tension.png with every tension
   sensor (track_tension, element forces in N) overlaid. Returns the number of plots written. */
int plot_sensors(const char *out_dir, const char *series_csv, const td_sensor_set *set, const double *t0,
                 const double *t1);

#endif

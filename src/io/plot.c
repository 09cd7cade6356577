/* src/io/plot.c: gnuplot PNGs of the sensor series (SPEC 2.7).
 *
 * plots/<sensor>.png: one per sensor, raw and low-passed, with the statistics window shaded (the
 * crossing of an exciter, when the window is detected from contacts).
 * plots/tension.png: every tension signal of the run (track_tension stations, element forces in N)
 * on one time axis, so the tension passing around the track can be read in one picture.
 */
#include "plot.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

bool plot_available(void)
{
    return system("command -v gnuplot >/dev/null 2>&1") == 0;
}

static FILE *plot_open(const char *out_dir, char *dir, size_t dir_size)
{
    if (!plot_available()) return NULL;
    snprintf(dir, dir_size, "%s/plots", out_dir);
    mkdir(dir, 0777);
    FILE *g = popen("gnuplot 2>/dev/null", "w");
    if (!g) return NULL;
    fprintf(g, "set terminal pngcairo size 900,500 noenhanced\nset datafile separator ','\n"
               "set grid\nset key top right\nset xlabel 't [s]'\n");
    return g;
}

/* One sensor's plot; col is its CSV column (its low-passed twin, when filtered, is col + 1). */
static void plot_one(FILE *g, const char *dir, const char *csv, const char *name, const char *unit, bool filtered,
                     int col, double t0, double t1, const char *window_note)
{
    fprintf(g, "set output '%s/%s.png'\nset ylabel '%s [%s]'\n", dir, name, name, unit && unit[0] ? unit : "1");
    bool window = isfinite(t0) && isfinite(t1) && t1 > t0;
    if (window) {
        fprintf(g, "set title '%s, window %.4g-%.4g s%s'\n", name, t0, t1, window_note ? window_note : "");
        fprintf(g,
                "set object 1 rect from %.9g, graph 0 to %.9g, graph 1 behind fillcolor rgb '#dfe8ff' fillstyle solid "
                "noborder\n"
                "set arrow 1 from %.9g, graph 0 to %.9g, graph 1 nohead dashtype 2 lc rgb '#3050c0'\n"
                "set arrow 2 from %.9g, graph 0 to %.9g, graph 1 nohead dashtype 2 lc rgb '#3050c0'\n",
                t0, t1, t0, t0, t1, t1);
    } else {
        fprintf(g, "set title '%s'\n", name);
    }
    if (filtered)
        fprintf(g, "plot '%s' every ::1 using 1:%d with lines lw 1 title 'raw', '' every ::1 using 1:%d with lines "
                   "lw 2 title 'low-pass'\n",
                csv, col, col + 1);
    else
        fprintf(g, "plot '%s' every ::1 using 1:%d with lines lw 2 notitle\n", csv, col);
    if (window) fprintf(g, "unset object 1\nunset arrow 1\nunset arrow 2\n");
}

int plot_series(const char *out_dir, const char *series_csv, int count, const char *const *names,
                const char *const *units, const bool *filtered)
{
    char dir[1024];
    FILE *g = plot_open(out_dir, dir, sizeof dir);
    if (!g) return 0;
    int col = 2, made = 0;
    for (int i = 0; i < count; ++i) {
        plot_one(g, dir, series_csv, names[i], units[i], filtered[i], col, NAN, NAN, NULL);
        col += filtered[i] ? 2 : 1;
        ++made;
    }
    return pclose(g) == 0 ? made : 0;
}

/* A tension: a station's bushing force, or an element force in newtons (a bushing's axial force,
   the tensioner spring). */
static bool is_tension(const td_sensor_set *set, int i)
{
    const td_sensor_spec *s = sensor_set_spec(set, i);
    const char *kind = td_sensor_kinds[s->kind].name;
    return strcmp(kind, "track_tension") == 0 || (strcmp(kind, "element") == 0 && strcmp(sensor_set_unit(set, i), "N") == 0);
}

int plot_sensors(const char *out_dir, const char *series_csv, const td_sensor_set *set, const double *t0,
                 const double *t1)
{
    char dir[1024];
    FILE *g = plot_open(out_dir, dir, sizeof dir);
    if (!g) return 0;
    int n = sensor_set_count(set), col = 2, made = 0, tensions = 0;
    for (int i = 0; i < n; ++i) {
        const td_sensor_spec *s = sensor_set_spec(set, i);
        bool detected = s->window_from != TD_WINDOW_TIME || s->window_to != TD_WINDOW_TIME;
        char note[3 * TD_NAME_MAX];
        snprintf(note, sizeof note, " (contact %s - %s)", s->between[0], s->between[1]);
        plot_one(g, dir, series_csv, s->name, sensor_set_unit(set, i), s->cutoff > 0.0, col, t0 ? t0[i] : NAN,
                 t1 ? t1[i] : NAN, detected ? note : NULL);
        col += s->cutoff > 0.0 ? 2 : 1;
        ++made;
        tensions += is_tension(set, i);
    }
    if (tensions > 0) {
        fprintf(g, "set output '%s/tension.png'\nset ylabel 'tension [N]'\nset title 'track tension'\nplot ", dir);
        col = 2;
        int k = 0;
        for (int i = 0; i < n; ++i) {
            const td_sensor_spec *s = sensor_set_spec(set, i);
            if (is_tension(set, i))
                fprintf(g, "%s'%s' every ::1 using 1:%d with lines lw 1 title '%s'", k++ ? ", " : "", series_csv, col,
                        s->name);
            col += s->cutoff > 0.0 ? 2 : 1;
        }
        fprintf(g, "\n");
        ++made;
    }
    return pclose(g) == 0 ? made : 0;
}

/* src/study/compare_plot.c: the overlay plots of a comparison, DIR/plots/compare_*.png, from the rows of
 * the table (so a plot never shows a number compare.csv does not have). The data each plot draws
 * is kept beside it as compare_*.dat (whitespace columns, NaN = missing), to re-plot by hand.
 *  - tcpca: per case (group) the predicted a_y intervals (eq 2 and Table 2 readings of a_c) beside
 *    the resolved rear_roller_az [min, max], raw and low-passed; all cases in one plot.
 *  - harvester: X'', Z'', theta'' amplitudes against speed (the paper's Figs 7-9): the model
 *    without and with the horizontal force, and the resolved run.
 *  - tension: estimated and resolved tensions side by side, per metric (one plot per case).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "compare.h"
#include "io/plot_compare.h"

static double row_value(const td_compare_table *t, const char *case_name, const char *metric, bool resolved)
{
    const td_compare_row *r = compare_table_find(t, case_name, metric);
    if (!r) return NAN;
    return resolved ? r->resolved : r->analytic;
}

static void dat_number(FILE *f, double v)
{
    if (isfinite(v)) fprintf(f, " %.9g", v);
    else fputs(" NaN", f);
}

static int plot_tcpca(const td_compare_case *cases, int n, const td_compare_table *t, const char *dir)
{
    int count = 0;
    for (int i = 0; i < n; ++i) count += cases[i].models[TD_COMPARE_TCPCA];
    if (count == 0) return 0;
    char dat[1200], png[1200];
    snprintf(dat, sizeof dat, "%s/compare_tcpca.dat", dir);
    snprintf(png, sizeof png, "%s/compare_tcpca.png", dir);
    FILE *f = fopen(dat, "w");
    if (!f) return 0;
    /* the metrics in column order 3.. */
    static const char *const cols[] = {"a_y_min_eq2_raw",      "a_y_max_eq2_raw",      "a_y_min_table_raw",
                                       "a_y_max_table_raw",    "a_y_min_eq2_raw",      "a_y_max_eq2_raw",
                                       "a_y_min_eq2_filtered", "a_y_max_eq2_filtered"};
    fputs("# index label speed_m/s H_R_m ay_min_eq2 ay_max_eq2 ay_min_table ay_max_table resolved_min resolved_max "
          "resolved_min_filtered resolved_max_filtered (m/s^2)\n",
          f);
    int k = 0;
    for (int i = 0; i < n; ++i) {
        const td_compare_case *c = &cases[i];
        if (!c->models[TD_COMPARE_TCPCA]) continue;
        /* a short tic: the name's last part ("g5", "003") with the group */
        const char *tail = strrchr(c->name, '_');
        fprintf(f, "%d %s_V%.2f_H%.0fmm", ++k, tail && tail[1] ? tail + 1 : c->name, c->speed,
                1000.0 * c->exciter_height);
        dat_number(f, c->speed);
        dat_number(f, c->exciter_height);
        for (int j = 0; j < 8; ++j) dat_number(f, row_value(t, c->name, cols[j], j >= 4));
        fputc('\n', f);
    }
    fclose(f);
    /* the raw signal's contact spikes are orders above the model's interval: the main plot holds
       the low-passed one, a second one all four */
    const td_plot_curve curves[] = {
        {TD_PLOT_INTERVAL, 5, 6, -0.2, "TCPCA a_y, a_c = 2V^2/H_R (eq 2)"},
        {TD_PLOT_INTERVAL, 7, 8, 0.0, "TCPCA a_y, a_c = V^2/H_R (Table 2)"},
        {TD_PLOT_INTERVAL, 11, 12, 0.2, "resolved rear_roller_az [min, max], low-passed"},
    };
    td_plot_compare p = {png, dat, "weeder: predicted vs resolved (low-passed) vertical acceleration of the rear roller",
                         "group (case, V, H_R)", "a_y [m/s^2]", 1, 2, curves, 3};
    int made = plot_compare(&p) ? 1 : 0;
    const td_plot_curve all[] = {
        {TD_PLOT_INTERVAL, 5, 6, -0.24, "TCPCA a_y, a_c = 2V^2/H_R (eq 2)"},
        {TD_PLOT_INTERVAL, 7, 8, -0.08, "TCPCA a_y, a_c = V^2/H_R (Table 2)"},
        {TD_PLOT_INTERVAL, 9, 10, 0.08, "resolved rear_roller_az [min, max], raw"},
        {TD_PLOT_INTERVAL, 11, 12, 0.24, "resolved rear_roller_az [min, max], low-passed"},
    };
    snprintf(png, sizeof png, "%s/compare_tcpca_raw.png", dir);
    td_plot_compare q = {png, dat, "weeder: predicted vs resolved vertical acceleration of the rear roller, raw and low-passed",
                         "group (case, V, H_R)", "a_y [m/s^2]", 1, 2, all, 4};
    return made + (plot_compare(&q) ? 1 : 0);
}

typedef struct speed_index {
    double v;
    int i;
} speed_index;

static int by_speed(const void *a, const void *b)
{
    const speed_index *x = a, *y = b;
    return x->v < y->v ? -1 : x->v > y->v ? 1 : x->i - y->i;
}

static int plot_harvester(const td_compare_case *cases, int n, const td_compare_table *t, const char *dir)
{
    speed_index *order = td_calloc((size_t)n + 1, sizeof *order);
    int m = 0;
    for (int i = 0; i < n; ++i)
        if (cases[i].models[TD_COMPARE_HARVESTER]) order[m++] = (speed_index){cases[i].speed, i};
    if (m == 0) {
        td_free(order);
        return 0;
    }
    qsort(order, (size_t)m, sizeof *order, by_speed);
    static const char *const q[3] = {"X_dd", "Z_dd", "theta_dd"};
    static const char *const label[3] = {"X'' amplitude [m/s^2]", "Z'' amplitude [m/s^2]",
                                         "theta'' amplitude [rad/s^2]"};
    static const char *const fig[3] = {"7", "8", "9"};
    int made = 0;
    for (int k = 0; k < 3; ++k) {
        char dat[1200], png[1200], a0[48], a1[48], title[160];
        snprintf(dat, sizeof dat, "%s/compare_harvester_%s.dat", dir, q[k]);
        snprintf(png, sizeof png, "%s/compare_harvester_%s.png", dir, q[k]);
        snprintf(a0, sizeof a0, "%s_no_horizontal", q[k]);
        snprintf(a1, sizeof a1, "%s_horizontal", q[k]);
        FILE *f = fopen(dat, "w");
        if (!f) continue;
        fprintf(f, "# speed_m/s analytic_no_horizontal analytic_horizontal resolved (%s)\n", label[k]);
        for (int j = 0; j < m; ++j) {
            const td_compare_case *c = &cases[order[j].i];
            fprintf(f, "%.9g", c->speed);
            dat_number(f, row_value(t, c->name, a0, false));
            dat_number(f, row_value(t, c->name, a1, false));
            /* both rows of a quantity hold the same resolved amplitude */
            dat_number(f, row_value(t, c->name, a0, true));
            fputc('\n', f);
        }
        fclose(f);
        const td_plot_curve curves[] = {
            {TD_PLOT_LINESPOINTS, 2, 0, 0.0, "analytic, no horizontal force (eqs 9-11)"},
            {TD_PLOT_LINESPOINTS, 3, 0, 0.0, "analytic, with horizontal force (eqs 12-14)"},
            {TD_PLOT_LINESPOINTS, 4, 0, 0.0, "resolved"},
        };
        snprintf(title, sizeof title, "harvester: %s vs speed (the paper's Fig. %s)", label[k], fig[k]);
        td_plot_compare p = {png, dat, title, "v [m/s]", label[k], 1, 0, curves, 3};
        made += plot_compare(&p) ? 1 : 0;
    }
    td_free(order);
    return made;
}

/* Several tension cases (a sweep): F_D1 and F_4, estimated and resolved, case by case. */
static int plot_tension_cases(const td_compare_case *cases, int n, const td_compare_table *t, const char *dir)
{
    char dat[1200], png[1200];
    snprintf(dat, sizeof dat, "%s/compare_tension.dat", dir);
    snprintf(png, sizeof png, "%s/compare_tension.png", dir);
    FILE *f = fopen(dat, "w");
    if (!f) return 0;
    fputs("# index case F_D1_estimated F_D1_resolved F_4_estimated F_4_resolved (N)\n", f);
    int k = 0;
    for (int i = 0; i < n; ++i) {
        const td_compare_case *c = &cases[i];
        if (!c->models[TD_COMPARE_TENSION]) continue;
        const char *tail = strrchr(c->name, '_');
        fprintf(f, "%d %s", ++k, tail && tail[1] ? tail + 1 : c->name);
        dat_number(f, row_value(t, c->name, "F_D1", false));
        dat_number(f, row_value(t, c->name, "F_D1", true));
        dat_number(f, row_value(t, c->name, "F_4", false));
        dat_number(f, row_value(t, c->name, "F_4", true));
        fputc('\n', f);
    }
    fclose(f);
    const td_plot_curve curves[] = {
        {TD_PLOT_LINESPOINTS, 3, 0, 0.0, "F_D1 estimated (eq 9)"},
        {TD_PLOT_POINTS, 4, 0, 0.0, "F_D1 resolved"},
        {TD_PLOT_LINESPOINTS, 5, 0, 0.0, "F_4 estimated (eq 21)"},
        {TD_PLOT_POINTS, 6, 0, 0.0, "F_4 resolved"},
    };
    td_plot_compare p = {png, dat, "track tensions: estimated vs resolved, case by case", "case", "tension [N]", 1, 2,
                         curves, 4};
    return plot_compare(&p) ? 1 : 0;
}

static int plot_tension(const td_compare_case *cases, int n, const td_compare_table *t, const char *dir)
{
    int count = 0;
    for (int i = 0; i < n; ++i) count += cases[i].models[TD_COMPARE_TENSION];
    if (count > 1) return plot_tension_cases(cases, n, t, dir);
    int made = 0;
    for (int i = 0; i < n; ++i) {
        const td_compare_case *c = &cases[i];
        if (!c->models[TD_COMPARE_TENSION]) continue;
        char dat[1200], png[1200], title[200];
        snprintf(dat, sizeof dat, "%s/compare_tension_%s.dat", dir, c->name);
        snprintf(png, sizeof png, "%s/compare_tension_%s.png", dir, c->name);
        FILE *f = fopen(dat, "w");
        if (!f) continue;
        fputs("# index metric analytic_N resolved_N\n", f);
        int k = 0;
        bool any_resolved = false;
        for (int j = 0; j < td_compare_metric_count; ++j) {
            if (td_compare_metrics[j].model != TD_COMPARE_TENSION) continue;
            const char *mname = td_compare_metrics[j].metric;
            double r = row_value(t, c->name, mname, true);
            any_resolved = any_resolved || isfinite(r);
            fprintf(f, "%d %s", ++k, mname);
            dat_number(f, row_value(t, c->name, mname, false));
            dat_number(f, r);
            fputc('\n', f);
        }
        fclose(f);
        const td_plot_curve curves[] = {
            {TD_PLOT_BOXES, 3, 0, -0.16, "estimated (miner eqs 1-22)"},
            {TD_PLOT_BOXES, 4, 0, 0.16, "resolved (sensor mean)"},
        };
        snprintf(title, sizeof title, "%s: track tensions%s", c->name,
                 any_resolved ? "" : " (no resolved run yet: estimates only)");
        td_plot_compare p = {png, dat, title, "tension", "tension [N]", 1, 2, curves, any_resolved ? 2 : 1};
        made += plot_compare(&p) ? 1 : 0;
    }
    return made;
}

int compare_plots_write(const td_compare_case *cases, int n, const td_compare_table *t, const char *out_dir)
{
    char dir[1024];
    snprintf(dir, sizeof dir, "%s/plots", out_dir);
    mkdir(dir, 0777);
    return plot_tcpca(cases, n, t, dir) + plot_harvester(cases, n, t, dir) + plot_tension(cases, n, t, dir);
}

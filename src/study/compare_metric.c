/* src/study/compare_metric.c: what each model's comparison consists of (td_compare_metrics) and the
 * analytic side of one case, evaluated with the same loader as `trackdem analytic --case`.
 *
 * Why these sensors and statistics:
 *  - tcpca: the paper predicts an interval of the rear roller's vertical acceleration a'_y (eq 6)
 *    during the crossing and measures the rear roller with an accelerometer; the resolved interval
 *    is the min/max of rear_roller_az over its window (the crossing, once the window is detected
 *    from the contacts), raw and low-passed. The model's a_c comes in two readings (eq 2: 2V^2/H_R,
 *    Table 2: V^2/H_R), so both intervals are listed.
 *  - harvester: the paper's X'', Z'', theta'' amplitudes (section 3: the mean over excitation
 *    periods of the period's largest |acceleration|) against the `amplitude` of the cg_ax, cg_az,
 *    cg_alpha sensors, with and without the horizontal force (eqs 9-11 and 12-14).
 *  - tension: the estimated tensions against the mean of the tension sensors of the same name
 *    (SPEC 5: the resolved miner has F_D1 around the sprocket and F_4 around road wheel 5).
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "analytic/harvester.h"
#include "analytic/tcpca.h"
#include "analytic/tension.h"
#include "compare.h"
#include "io/case_analytic.h"

const char *const compare_model_names[TD_COMPARE_MODEL_COUNT] = {"tcpca", "harvester", "tension"};

/* The analytic value of entry i is filled by the model's evaluator in this order. */
const td_compare_metric td_compare_metrics[] = {
    {TD_COMPARE_TCPCA, "a_y_min_eq2_raw", "rear_roller_az", "min", true, "m/s^2",
     "lower end of eq (6)'s a'_y over alpha_p in [alpha_min, alpha_max] (eq 5), a_c = 2V^2/H_R (eq 2)"},
    {TD_COMPARE_TCPCA, "a_y_max_eq2_raw", "rear_roller_az", "max", true, "m/s^2",
     "upper end of that interval, a_c from eq (2)"},
    {TD_COMPARE_TCPCA, "a_y_min_eq2_filtered", "rear_roller_az", "min_filtered", true, "m/s^2",
     "the eq (2) interval's lower end against the low-passed signal"},
    {TD_COMPARE_TCPCA, "a_y_max_eq2_filtered", "rear_roller_az", "max_filtered", true, "m/s^2",
     "the eq (2) interval's upper end against the low-passed signal"},
    {TD_COMPARE_TCPCA, "a_y_min_table_raw", "rear_roller_az", "min", true, "m/s^2",
     "lower end with a_c = V^2/H_R (Table 2's TCPCA column)"},
    {TD_COMPARE_TCPCA, "a_y_max_table_raw", "rear_roller_az", "max", true, "m/s^2",
     "upper end with a_c = V^2/H_R (Table 2)"},
    {TD_COMPARE_TCPCA, "a_y_min_table_filtered", "rear_roller_az", "min_filtered", true, "m/s^2",
     "Table 2 interval's lower end against the low-passed signal"},
    {TD_COMPARE_TCPCA, "a_y_max_table_filtered", "rear_roller_az", "max_filtered", true, "m/s^2",
     "Table 2 interval's upper end against the low-passed signal"},
    {TD_COMPARE_HARVESTER, "X_dd_no_horizontal", "cg_ax", "amplitude", true, "m/s^2",
     "X'' amplitude of eqs (9)-(11), no horizontal force"},
    {TD_COMPARE_HARVESTER, "X_dd_horizontal", "cg_ax", "amplitude", true, "m/s^2",
     "X'' amplitude of eqs (12)-(14), with the horizontal (friction) force"},
    {TD_COMPARE_HARVESTER, "Z_dd_no_horizontal", "cg_az", "amplitude", true, "m/s^2", "Z'' amplitude, eqs (9)-(11)"},
    {TD_COMPARE_HARVESTER, "Z_dd_horizontal", "cg_az", "amplitude", true, "m/s^2", "Z'' amplitude, eqs (12)-(14)"},
    {TD_COMPARE_HARVESTER, "theta_dd_no_horizontal", "cg_alpha", "amplitude", true, "rad/s^2",
     "theta'' amplitude, eqs (9)-(11)"},
    {TD_COMPARE_HARVESTER, "theta_dd_horizontal", "cg_alpha", "amplitude", true, "rad/s^2",
     "theta'' amplitude, eqs (12)-(14)"},
    {TD_COMPARE_TENSION, "F_D1", "F_D1", "mean", true, "N", "tension around the sprocket, slack side (eq 9)"},
    {TD_COMPARE_TENSION, "F_D2", "F_D2", "mean", false, "N", "around the sprocket, tight side (eq 20)"},
    {TD_COMPARE_TENSION, "F_i1", "F_i1", "mean", false, "N", "lower span at the idler (eq 16)"},
    {TD_COMPARE_TENSION, "F_i2", "F_i2", "mean", false, "N", "upper span at the idler (eq 15)"},
    {TD_COMPARE_TENSION, "F_4", "F_4", "mean", true, "N", "around road wheel 5 (eq 21)"},
    {TD_COMPARE_TENSION, "F_6", "F_6", "mean", false, "N", "after road wheel 6 (eq 22)"},
};
const int td_compare_metric_count = (int)(sizeof td_compare_metrics / sizeof td_compare_metrics[0]);

_Static_assert(sizeof td_compare_metrics / sizeof td_compare_metrics[0] <=
                   sizeof ((td_compare_case *)0)->analytic / sizeof(double),
               "td_compare_case.analytic holds one number per metric");

/* Index of the model's first metric. */
static int metric_first(td_compare_model m)
{
    for (int i = 0; i < td_compare_metric_count; ++i)
        if (td_compare_metrics[i].model == m) return i;
    return -1;
}

static td_status eval_tcpca(td_compare_case *c, const td_analytic_case *a, td_error *err)
{
    if (a->group_count != 1)
        return td_error_set(err, TD_ERR_INPUT,
                            "%s: analytic.tcpca.groups: compare needs the one group this case runs "
                            "([{\"speed\": ..., \"exciter_height\": ...}]), got %d",
                            c->path, a->group_count);
    td_tcpca_result r = tcpca_evaluate(&a->tcpca, &a->groups[0]);
    double *v = c->analytic + metric_first(TD_COMPARE_TCPCA);
    /* raw and filtered resolved columns face the same predicted interval */
    const double eq2[2] = {r.ay_min_eq2, r.ay_max_eq2}, tab[2] = {r.ay_min_table, r.ay_max_table};
    for (int k = 0; k < 2; ++k) {
        v[k] = v[2 + k] = eq2[k];
        v[4 + k] = v[6 + k] = tab[k];
    }
    c->speed = a->groups[0].speed;
    c->exciter_height = a->groups[0].exciter_height;
    return TD_OK;
}

static td_status eval_harvester(td_compare_case *c, const td_analytic_case *a, td_error *err)
{
    if (a->speed_count != 1)
        return td_error_set(err, TD_ERR_INPUT,
                            "%s: analytic.harvester.speeds: compare needs the one speed this case runs ([v]), got %d",
                            c->path, a->speed_count);
    td_harvester_amplitudes a0, a1;
    if (harvester_simulate(&a->harvester, a->speeds[0], 0, &a->harvester_run, NULL, &a0, NULL, NULL) ||
        harvester_simulate(&a->harvester, a->speeds[0], 1, &a->harvester_run, NULL, &a1, NULL, NULL))
        return td_error_set(err, TD_ERR_RUNTIME, "%s: harvester model: integration failed at v = %g m/s", c->path,
                            a->speeds[0]);
    double *v = c->analytic + metric_first(TD_COMPARE_HARVESTER);
    const double out[6] = {a0.X_dd, a1.X_dd, a0.Z_dd, a1.Z_dd, a0.theta_dd, a1.theta_dd};
    memcpy(v, out, sizeof out);
    c->speed = a->speeds[0];
    return TD_OK;
}

static void eval_tension(td_compare_case *c, const td_analytic_case *a)
{
    td_tension_result r;
    tension_evaluate(&a->tension, &r);
    double *v = c->analytic + metric_first(TD_COMPARE_TENSION);
    const double out[6] = {r.F_D1, r.F_D2, r.F_i1, r.F_i2, r.F_4, r.F_6};
    memcpy(v, out, sizeof out);
}

td_status compare_case_analytic(td_compare_case *c, td_error *err)
{
    for (int i = 0; i < (int)(sizeof c->analytic / sizeof c->analytic[0]); ++i) c->analytic[i] = NAN;
    c->speed = c->exciter_height = NAN;
    /* the model's loader knows only the "analytic" section: the run's other overrides stay out */
    const char **ov = td_calloc((size_t)c->override_count + 1, sizeof *ov);
    int n = 0;
    for (int i = 0; i < c->override_count; ++i)
        if (strncmp(c->overrides[i], "analytic.", 9) == 0) ov[n++] = c->overrides[i];
    td_analytic_case *a = td_calloc(1, sizeof *a);
    td_status st = case_analytic_load(c->path, ov, n, a, err);
    if (st == TD_OK && c->models[TD_COMPARE_TCPCA]) st = eval_tcpca(c, a, err);
    if (st == TD_OK && c->models[TD_COMPARE_HARVESTER]) st = eval_harvester(c, a, err);
    if (st == TD_OK && c->models[TD_COMPARE_TENSION]) eval_tension(c, a);
    td_free(a);
    td_free(ov);
    return st;
}

td_status compare_case_check_sensors(const td_compare_case *c, const char *const *names, int count, td_error *err)
{
    for (int i = 0; i < td_compare_metric_count; ++i) {
        const td_compare_metric *m = &td_compare_metrics[i];
        if (!c->models[m->model] || !m->required) continue;
        bool found = false;
        for (int k = 0; k < count && !found; ++k) found = strcmp(names[k], m->sensor) == 0;
        if (found) continue;
        char have[512] = "";
        for (int k = 0; k < count; ++k)
            snprintf(have + strlen(have), sizeof have - strlen(have), "%s%s", k ? ", " : "", names[k]);
        return td_error_set(err, TD_ERR_INPUT,
                            "%s: sensors: compare (%s model) needs a sensor named '%s' (its '%s' is the resolved "
                            "side of %s); the case's sensors are: %s",
                            c->path, compare_model_names[m->model], m->sensor, m->stat, m->metric,
                            count ? have : "(none)");
    }
    return TD_OK;
}

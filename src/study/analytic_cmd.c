/* src/study/analytic_cmd.c: `trackdem analytic harvester|tcpca|tension [--case CASE.json] [--set ...]
 * [--json]` (SPEC 3). The parameters come from the case's "analytic" section
 * (src/io/case_analytic.h), so the analytic model and the resolved run read one file. Prints a
 * readable table, or with --json one JSON document on stdout.
 *
 * Extra options: tcpca --surface FILE.csv writes Fig 6's response surface; tension --table2 also
 * evaluates the paper's L16 design (Table 2) and prints it beside the paper's estimates.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "analytic/harvester.h"
#include "analytic/tcpca.h"
#include "analytic/tension.h"
#include "cli/cli.h"
#include "io/case_analytic.h"

#define MAX_SETS 64

static const char *usage =
    "usage: trackdem analytic harvester|tcpca|tension [--case CASE.json] [--set key.path=value]... [--json]\n"
    "  tcpca:   the weeder paper's TCPCA model for Table 2's groups; --surface FILE.csv writes Fig 6\n"
    "  tension: the miner paper's track tensions F_D1 F_D2 F_i1 F_i2 F_4 F_6 (N); --table2 adds the L16 rows\n"
    "  harvester: X'', Z'', theta'' amplitudes over Table 2's speeds, with and without the horizontal force\n"
    "  --set analytic.tension.pretension=50000 (the 'analytic.' prefix may be left out; SI numbers)\n";


static void json_params(const td_param_desc *d, int n, const void *base, int last)
{
    printf("{");
    for (int i = 0; i < n; ++i)
        printf("%s\"%s\": %.10g", i ? ", " : "", d[i].name, *(const double *)((const char *)base + d[i].offset));
    printf("}%s\n", last ? "" : ",");
}

/* Fig 6 as a PNG beside the CSV (FILE.csv -> FILE.png) when gnuplot is installed: a_y over the
   effective area, blank outside it. */
static void surface_plot(const char *csv)
{
    if (system("command -v gnuplot >/dev/null 2>&1") != 0) return;
    char png[1024];
    size_t n = strlen(csv);
    snprintf(png, sizeof png, "%.*s.png", (int)(n > 4 && strcmp(csv + n - 4, ".csv") == 0 ? n - 4 : n), csv);
    FILE *g = popen("gnuplot", "w");
    if (!g) return;
    fprintf(g, "set terminal png size 900,700\nset output '%s'\nset datafile separator ','\nset key off\n"
               "set xlabel 'alpha_p (rad)'\nset ylabel 'a_c (m/s^2)'\nset cblabel 'a_y (m/s^2)'\n"
               "set title 'TCPCA a_y(alpha_p, a_c), weeder eqs (3)-(4), effective area'\n"
               "plot '%s' every ::1 using 1:2:($6 > 0.5 ? $5 : NaN) with image\n",
            png, csv);
    if (pclose(g) == 0) printf("plot written to %s\n", png);
}

static int run_tcpca(const td_analytic_case *c, int json, const char *surface)
{
    const td_tcpca_params *p = &c->tcpca;
    if (surface) {
        FILE *f = fopen(surface, "w");
        if (!f) return cli_usage_error("%s: cannot write the surface CSV", surface);
        tcpca_surface_csv(f, p, 121, 101);
        fclose(f);
        surface_plot(surface);
    }
    if (json) {
        printf("{\"model\": \"tcpca\",\n \"params\": ");
        json_params(tcpca_params_desc, tcpca_params_desc_count, p, 0);
        printf(" \"a_c_note\": \"_eq2: a_c = 2 V^2/H_R (eq 2); _table: a_c = V^2/H_R (Table 2 column)\",\n");
        printf(" \"groups\": [\n");
    } else {
        printf("TCPCA critical-state model (weeder-exciter eqs 1-7); g = %.4g m/s^2, mu = %.3g, xi = %.3g, a_yE = %.3g m/s^2\n",
               p->g, p->mu, p->xi, p->a_yE);
        printf("a_c(eq2) = 2V^2/H_R (eq 2); a_c(tab) = V^2/H_R (Table 2's TCPCA column, cut to 2 decimals as printed)\n");
        printf("a_y interval: eq (6) over alpha_p in [alpha_min, alpha_max(H_R)] (m/s^2)\n");
        printf("%-5s %6s %6s %7s %7s %8s %8s %8s %8s %17s %17s\n", "group", "V", "H_R", "V_max", "V_maxT", "a_c(eq2)",
               "a_c(tab)", "tab 2dp", "a_max", "a_y(eq2)", "a_y(tab)");
        printf("%-5s %6s %6s %7s %7s %8s %8s %8s %8s %17s %17s\n", "", "m/s", "mm", "m/s", "m/s", "m/s^2", "m/s^2",
               "m/s^2", "pi rad", "[min, max]", "[min, max]");
    }
    for (int i = 0; i < c->group_count; ++i) {
        td_tcpca_result r = tcpca_evaluate(p, &c->groups[i]);
        const td_tcpca_group *g = &c->groups[i];
        if (json) {
            printf("  {\"group\": %d, \"speed\": %.10g, \"exciter_height\": %.10g, \"v_max\": %.10g, "
                   "\"v_max_table\": %.2f, \"a_c_eq2\": %.10g, \"a_c_table\": %.10g, \"a_c_table_2dp\": %.2f, "
                   "\"alpha_max\": %.10g, \"height_in_range\": %s, \"speed_below_vmax\": %s, "
                   "\"ay_min_eq2\": %.10g, \"ay_max_eq2\": %.10g, \"ay_min_table\": %.10g, \"ay_max_table\": %.10g}%s\n",
                   i + 1, g->speed, g->exciter_height, r.v_max, r.v_max_table, r.a_c_eq2, r.a_c_table,
                   r.a_c_table_2dp, r.alpha_max, r.height_in_range ? "true" : "false",
                   r.speed_below_vmax ? "true" : "false", r.ay_min_eq2, r.ay_max_eq2, r.ay_min_table, r.ay_max_table,
                   i + 1 < c->group_count ? "," : "");
        } else {
            printf("%-5d %6.2f %6.0f %7.4f %7.2f %8.4f %8.4f %8.2f %8.4f [%7.3f, %7.3f] [%7.3f, %7.3f]%s\n", i + 1,
                   g->speed, 1000.0 * g->exciter_height, r.v_max, r.v_max_table, r.a_c_eq2, r.a_c_table,
                   r.a_c_table_2dp, r.alpha_max / TD_PI, r.ay_min_eq2, r.ay_max_eq2, r.ay_min_table, r.ay_max_table,
                   !r.height_in_range ? "  (H_R outside eq 1)" : !r.speed_below_vmax ? "  (V not below V_max)" : "");
        }
    }
    if (json) printf(" ]%s\n}\n", "");
    else if (surface) printf("response surface written to %s\n", surface);
    return TD_EXIT_OK;
}

static void tension_print(const td_tension_params *p, const td_tension_result *r, int json, const char *road)
{
    if (json) {
        printf("{\"model\": \"tension\", \"unit\": \"N\",\n");
        printf(" \"F_D1\": %.10g, \"F_D2\": %.10g, \"F_i1\": %.10g, \"F_i2\": %.10g, \"F_4\": %.10g, \"F_6\": %.10g,\n",
               r->F_D1, r->F_D2, r->F_i1, r->F_i2, r->F_4, r->F_6);
        printf(" \"details\": {\"F_s\": %.10g, \"F_1\": %.10g, \"F_2\": %.10g, \"F_34\": %.10g, \"F_ce\": %.10g, "
               "\"F_fi\": %.10g, \"F_fj\": %.10g, \"N_i\": %.10g, \"N_R\": %.10g, \"M_D_Nm\": %.10g, \"z0_m\": %.10g, "
               "\"p_t_Pa\": %.10g, \"p_b_Pa\": %.10g, \"beta_rad\": %.10g, \"N_gamma\": %.10g, \"N_c\": %.10g, "
               "\"N_q\": %.10g, \"N_ca\": %.10g},\n",
               r->F_s, r->F_1, r->F_2, r->F_34, r->F_ce, r->F_fi, r->F_fj, r->N_i, r->N_R, r->M_D, r->z0, r->p_t,
               r->p_b, r->N.beta, r->N.N_gamma, r->N.N_c, r->N.N_q, r->N.N_ca);
        printf(" \"road\": \"%s\",\n \"params\": ", road);
        json_params(tension_params_desc, tension_params_desc_count, p, 0);
        printf(" \"soil\": ");
        json_params(tension_soil_desc, tension_soil_desc_count, &p->soil, 1);
        return;
    }
    printf("Track tension model (miner-tension eqs 1-22), road %s, pretension %.1f N, sprocket %.4f rad/s\n", road,
           p->pretension, p->sprocket_speed);
    printf("  %-6s %12s  %s\n", "name", "value", "meaning");
    printf("  %-6s %12.2f  N   track tension around the sprocket, slack side (eq 9)\n", "F_D1", r->F_D1);
    printf("  %-6s %12.2f  N   track tension around the sprocket, tight side (eq 20)\n", "F_D2", r->F_D2);
    printf("  %-6s %12.2f  N   upper span at the idler (eq 15)\n", "F_i2", r->F_i2);
    printf("  %-6s %12.2f  N   lower span at the idler (eq 16)\n", "F_i1", r->F_i1);
    printf("  %-6s %12.2f  N   span after road wheel 6 (eq 22)\n", "F_6", r->F_6);
    printf("  %-6s %12.2f  N   span around road wheel 5 (eq 21)\n", "F_4", r->F_4);
    printf("  %-6s %12.2f  N   soil force on one segment (eq 7) = %.2f + %.2f + %.2f\n", "F_s", r->F_s, r->F_1,
           r->F_2, r->F_34);
    printf("  %-6s %12.2f  N   centrifugal term (eq 14)\n", "F_ce", r->F_ce);
    printf("  %-6s %12.2f  N*m sprocket torque closing the loop (eq 8)\n", "M_D", r->M_D);
    printf("  sinkage z0 = %.4f m, p_t = %.1f Pa, p_b = %.1f Pa; McKyes beta = %.2f deg, N_gamma = %.4f, N_c = %.4f, "
           "N_q = %.4f\n",
           r->z0, r->p_t, r->p_b, r->N.beta * 180.0 / TD_PI, r->N.N_gamma, r->N.N_c, r->N.N_q);
}

static int run_tension(const td_analytic_case *c, int json, int table2)
{
    td_tension_result r;
    tension_evaluate(&c->tension, &r);
    if (json && table2) printf("{\"case\": ");
    tension_print(&c->tension, &r, json, tension_road_names[c->road]);
    if (!table2) {
        if (json) printf("}\n");
        return TD_EXIT_OK;
    }
    if (json) printf("}, \"table2\": [\n");
    else printf("\nL16 of miner-tension Table 2 (weight W = %.1f N): F_D1 against the paper's estimate\n"
                "%-3s %5s %9s %-12s %12s %12s %8s\n", c->tension.weight, "no", "F_t/W", "omega", "road",
                "paper (N)", "model (N)", "diff %");
    for (int i = 0; i < 16; ++i) {
        td_tension_params p = tension_table2_params(&c->tension, i);
        tension_evaluate(&p, &r);
        double diff = 100.0 * (r.F_D1 - tension_table2[i].estimate) / tension_table2[i].estimate;
        if (json)
            printf("  {\"no\": %d, \"pretension\": %.10g, \"sprocket_speed\": %.10g, \"road\": \"%s\", "
                   "\"paper_estimate\": %.2f, \"F_D1\": %.10g, \"F_4\": %.10g, \"diff_percent\": %.6g}%s\n",
                   i + 1, p.pretension, p.sprocket_speed, tension_road_names[tension_table2[i].road], tension_table2[i].estimate,
                   r.F_D1, r.F_4, diff, i < 15 ? "," : "");
        else
            printf("%-3d %5.2f %7.4f %-12s %12.2f %12.2f %+8.3f\n", i + 1, tension_table2[i].fraction, p.sprocket_speed,
                   tension_road_names[tension_table2[i].road], tension_table2[i].estimate, r.F_D1, diff);
    }
    if (json) printf("]}\n");
    return TD_EXIT_OK;
}

static int run_harvester(const td_analytic_case *c, int json)
{
    const td_harvester_params *p = &c->harvester;
    if (json) {
        printf("{\"model\": \"harvester\", \"kinematics\": \"%s\", \"t_end\": %.10g, \"t_window\": %.10g,\n",
               harvester_kinematics_names[p->kinematics], c->harvester_run.t_end, c->harvester_run.t_window);
        printf(" \"params\": ");
        json_params(harvester_params_desc, harvester_params_desc_count, p, 0);
        printf(" \"units\": {\"X_dd\": \"m/s^2\", \"Z_dd\": \"m/s^2\", \"theta_dd\": \"rad/s^2\"},\n \"speeds\": [\n");
    } else {
        printf("Harvester vibration model (harvester-vibration eqs 3-14), kinematics %s, window [%g, %g] s\n",
               harvester_kinematics_names[p->kinematics], c->harvester_run.t_window, c->harvester_run.t_end);
        printf("amplitude = mean over excitation periods l/v of the period's max |acceleration|\n");
        printf("%8s | %10s %10s %10s | %10s %10s %10s\n", "v", "X'' (9)", "Z'' (10)", "th'' (11)", "X'' (12)",
               "Z'' (13)", "th'' (14)");
        printf("%8s | %10s %10s %10s | %10s %10s %10s\n", "m/s", "m/s^2", "m/s^2", "rad/s^2", "m/s^2", "m/s^2",
               "rad/s^2");
    }
    for (int i = 0; i < c->speed_count; ++i) {
        td_harvester_amplitudes a0, a1;
        if (harvester_simulate(p, c->speeds[i], 0, &c->harvester_run, NULL, &a0, NULL, NULL) ||
            harvester_simulate(p, c->speeds[i], 1, &c->harvester_run, NULL, &a1, NULL, NULL)) {
            fprintf(stderr, "trackdem: error: harvester: integration failed at v = %g m/s\n", c->speeds[i]);
            return TD_EXIT_RUNTIME;
        }
        if (json)
            printf("  {\"v\": %.10g, \"without_horizontal\": {\"X_dd\": %.10g, \"Z_dd\": %.10g, \"theta_dd\": %.10g}, "
                   "\"with_horizontal\": {\"X_dd\": %.10g, \"Z_dd\": %.10g, \"theta_dd\": %.10g}}%s\n",
                   c->speeds[i], a0.X_dd, a0.Z_dd, a0.theta_dd, a1.X_dd, a1.Z_dd, a1.theta_dd,
                   i + 1 < c->speed_count ? "," : "");
        else
            printf("%8.3f | %10.4g %10.4g %10.4g | %10.4g %10.4g %10.4g\n", c->speeds[i], a0.X_dd, a0.Z_dd,
                   a0.theta_dd, a1.X_dd, a1.Z_dd, a1.theta_dd);
    }
    if (json) printf(" ]\n}\n");
    return TD_EXIT_OK;
}

int cmd_analytic(int argc, char **argv)
{
    const char *model = NULL, *case_path = NULL, *surface = NULL;
    const char *sets[MAX_SETS];
    int set_count = 0, json = 0, table2 = 0;
    for (int i = 1; i < argc; ++i) {
        if (cli_is_help(argv[i])) {
            fputs(usage, stdout);
            return TD_EXIT_OK;
        } else if (strcmp(argv[i], "--json") == 0) {
            json = 1;
        } else if (strcmp(argv[i], "--table2") == 0) {
            table2 = 1;
        } else if (strcmp(argv[i], "--case") == 0 || strcmp(argv[i], "--set") == 0 || strcmp(argv[i], "--surface") == 0) {
            if (i + 1 >= argc) return cli_usage_error("analytic: %s needs a value", argv[i]);
            if (argv[i][2] == 'c') case_path = argv[++i];
            else if (argv[i][3] == 'u') surface = argv[++i];
            else if (set_count < MAX_SETS) sets[set_count++] = argv[++i];
            else return cli_usage_error("analytic: at most %d --set options", MAX_SETS);
        } else if (argv[i][0] == '-') {
            return cli_usage_error("analytic: unknown option '%s'\n%s", argv[i], usage);
        } else if (!model) {
            model = argv[i];
        } else {
            return cli_usage_error("analytic: unexpected argument '%s'", argv[i]);
        }
    }
    if (!model) return cli_usage_error("analytic: which model? harvester, tcpca or tension\n%s", usage);
    if (strcmp(model, "harvester") && strcmp(model, "tcpca") && strcmp(model, "tension"))
        return cli_usage_error("analytic: unknown model '%s' (expected harvester, tcpca or tension)", model);
    if (surface && strcmp(model, "tcpca")) return cli_usage_error("analytic: --surface is for tcpca only");
    if (table2 && strcmp(model, "tension")) return cli_usage_error("analytic: --table2 is for tension only");

    static td_analytic_case c;
    td_error err = {0};
    if (case_analytic_load(case_path, sets, set_count, &c, &err) != TD_OK) {
        fprintf(stderr, "trackdem: error: %s\n", err.msg);
        return TD_EXIT_INPUT;
    }
    if (strcmp(model, "tcpca") == 0) return run_tcpca(&c, json, surface);
    if (strcmp(model, "tension") == 0) return run_tension(&c, json, table2);
    return run_harvester(&c, json);
}

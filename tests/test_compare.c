/* tests/test_compare.c: `trackdem compare` (issue 5 §3). The relative difference and compare.csv
 * against hand values; then the real binary ($TRACKDEM, as in test_cli.c) on tiny hand-made cases
 * in a scratch folder, each run a few hundred steps:
 *  - a sphere falling freely, its accelerometer named rear_roller_az: the resolved column is -g
 *    (closed form), the analytic column the TCPCA interval of the case's group;
 *  - the same sphere under 1e5 m/s^2 gravity, which passes the 1000 m/s blow-up limit at 0.01 s:
 *    exit 1 and rows that say "failed";
 *  - cases the comparison cannot use: exit 2, a message naming the file and what is missing, and
 *    nothing written.
 */
#include "test_scratch.h"
#include "test_util.h"

#include <math.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "analytic/harvester.h"
#include "analytic/tcpca.h"
#include "analytic/tension.h"
#include "study/compare.h"

static int setup(void **state)
{
    (void)state;
    return scratch_make("trackdem_compare");
}

static int teardown(void **state)
{
    (void)state;
    return scratch_remove();
}

/* Runs `trackdem compare ARGS` in scratch (stdout, stderr into out.txt, err.txt); the exit code. */
static int compare(const char *args)
{
    const char *bin = getenv("TRACKDEM");
    if (!bin) bin = "./trackdem";
    char abs_bin[1024];
    if (bin[0] != '/' && getcwd(abs_bin, 512)) {
        size_t n = strlen(abs_bin);
        snprintf(abs_bin + n, sizeof abs_bin - n, "/%s", bin);
        bin = abs_bin;
    }
    char cmd[4096];
    snprintf(cmd, sizeof cmd, "cd '%s' && '%s' compare %s >out.txt 2>err.txt", scratch, bin, args);
    int rc = system(cmd);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

static char *slurp(const char *name)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", scratch, name);
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    size_t got = fread(s, 1, (size_t)n, f);
    s[got] = 0;
    fclose(f);
    return s;
}

static void write_file(const char *name, const char *text)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", scratch, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static bool exists(const char *name)
{
    char path[512];
    struct stat st;
    snprintf(path, sizeof path, "%s/%s", scratch, name);
    return stat(path, &st) == 0;
}

/* A 50 mm steel sphere, 1 m up, alone: nothing touches it, so its kinematic acceleration is the
   gravity of the case. GRAVITY and the sensor's name are filled in. 500 steps of 0.1 ms. */
static void write_fall_case(const char *file, const char *name, const char *gravity, const char *sensor,
                            const char *analytic)
{
    char text[2048];
    snprintf(text, sizeof text,
             "{\"name\": \"%s\", \"dt\": \"0.1 ms\", \"duration\": \"0.05 s\", \"gravity\": \"%s\",\n"
             " \"materials\": {\"steel\": {\"density\": \"7850 kg/m^3\", \"youngs_modulus\": \"210 GPa\", "
             "\"poisson\": 0.3}},\n"
             " \"bodies\": [{\"name\": \"roller\", \"compute_mass\": true, \"position\": [0, 0, 1],\n"
             "   \"shapes\": [{\"type\": \"sphere\", \"radius\": \"50 mm\", \"material\": \"steel\"}]}],\n"
             " \"analytic\": %s,\n"
             " \"sensors\": [{\"name\": \"%s\", \"type\": \"body_acceleration\", \"body\": \"roller\", \"axis\": "
             "\"z\", \"frame\": \"world\", \"window\": [\"0.01 s\", \"0.05 s\"]}]}\n",
             name, gravity, analytic, sensor);
    write_file(file, text);
}

static const char *one_group = "{\"tcpca\": {\"groups\": [{\"speed\": \"0.30 m/s\", \"exciter_height\": \"20 mm\"}]}}";

/* One parsed row of compare.csv: the first five columns, case and status (status may be quoted). */
typedef struct csv_row {
    char metric[64], analytic[64], resolved[64], reldiff[64], unit[16], case_name[64];
    char status[600];
} csv_row;

static int csv_rows(const char *text, csv_row *rows, int max)
{
    const char *p = strchr(text, '\n');
    int n = 0;
    while (p && p[1] && n < max) {
        ++p;
        csv_row *r = &rows[n++];
        memset(r, 0, sizeof *r);
        char *fields[6] = {r->metric, r->analytic, r->resolved, r->reldiff, r->unit, r->case_name};
        size_t caps[6] = {64, 64, 64, 64, 16, 64};
        for (int k = 0; k < 6; ++k) {
            size_t len = strcspn(p, ",\n");
            snprintf(fields[k], caps[k], "%.*s", (int)len, p);
            p += len + (p[len] == ',' ? 1 : 0);
        }
        size_t len = strcspn(p, "\n");
        snprintf(r->status, sizeof r->status, "%.*s", (int)len, p);
        p = strchr(p, '\n');
    }
    return n;
}

static const csv_row *row_of(const csv_row *rows, int n, const char *case_name, const char *metric)
{
    for (int i = 0; i < n; ++i)
        if (strcmp(rows[i].metric, metric) == 0 && strcmp(rows[i].case_name, case_name) == 0) return &rows[i];
    return NULL;
}

static double number(const char *cell)
{
    return cell[0] ? strtod(cell, NULL) : NAN;
}

/* ---- the table ----------------------------------------------------------------------------- */

static void test_relative_difference(void **state)
{
    (void)state;
    /* (resolved - analytic) / |analytic| */
    assert_close(compare_relative_difference(2.0, 2.5), 0.25, 1e-15, 0.0);
    assert_close(compare_relative_difference(-4.0, -3.0), 0.25, 1e-15, 0.0);   /* above a negative model value */
    assert_close(compare_relative_difference(-4.0, -5.0), -0.25, 1e-15, 0.0);
    assert_close(compare_relative_difference(10.0, 1.0), -0.9, 1e-15, 0.0);
    assert_true(compare_relative_difference(0.0, 0.0) == 0.0);
    assert_true(isnan(compare_relative_difference(0.0, 1.0)));    /* undefined, not infinite */
    /* a model zero to rounding (weeder g9's a_y min at alpha = 0) is a zero, not a 1e33 ratio */
    assert_true(isnan(compare_relative_difference(-6.5202e-32, -16.7)));
    assert_true(compare_relative_difference(1e-300, 1e-300) == 0.0);  /* tiny but equal: a ratio */
    assert_close(compare_relative_difference(1e-3, 2e-3), 1.0, 1e-15, 0.0);  /* small, not rounding */
    assert_true(isnan(compare_relative_difference(NAN, 1.0)));
    assert_true(isnan(compare_relative_difference(1.0, NAN)));
}

static void test_csv_columns(void **state)
{
    (void)state;
    td_compare_table t = {0};
    compare_table_add(&t, "g5", "a_y_max_eq2_raw", 1.5, 2.25, "m/s^2", "ok");
    compare_table_add(&t, "g5", "a_y_max_eq2_filtered", 1.5, NAN, "m/s^2", "no filter, so none");
    compare_table_add(&t, "miner", "F_D1", 23802.36, NAN, "N", "failed: body \"x\" blew up");
    assert_non_null(compare_table_find(&t, "miner", "F_D1"));
    assert_null(compare_table_find(&t, "g4", "F_D1"));
    char path[512];
    snprintf(path, sizeof path, "%s/t.csv", scratch);
    td_error err = {0};
    assert_int_equal(compare_table_write_csv(&t, path, &err), TD_OK);
    compare_table_free(&t);
    char *text = slurp("t.csv");
    assert_non_null(text);
    const char *expect = "metric,analytic,resolved,relative_difference,unit,case,status\n"
                         "a_y_max_eq2_raw,1.5,2.25,0.5,m/s^2,g5,ok\n"
                         "a_y_max_eq2_filtered,1.5,,,m/s^2,g5,\"no filter, so none\"\n"
                         "F_D1,23802.36,,,N,miner,\"failed: body \"\"x\"\" blew up\"\n";
    assert_string_equal(text, expect);
    free(text);
}

/* ---- the command ----------------------------------------------------------------------------- */

static void test_free_fall_against_tcpca(void **state)
{
    (void)state;
    write_fall_case("fall.json", "fall", "0 0 -9.81 m/s^2", "rear_roller_az", one_group);
    assert_int_equal(compare("fall.json --out out --quiet"), 0);
    char *text = slurp("out/compare.csv");
    assert_non_null(text);
    assert_true(strncmp(text, "metric,analytic,resolved,relative_difference,unit,", 50) == 0);
    csv_row rows[32];
    int n = csv_rows(text, rows, 32);
    /* 2 readings of a_c x {min, max} x {raw, filtered}, then how the resolved side was integrated:
       its step, Newton's largest final correction and the share of substeps redone */
    assert_int_equal(n, 8 + 3);
    const csv_row *step = row_of(rows, n, "fall", "resolved_step");
    assert_non_null(step);
    assert_string_equal(step->status, "integrator implicit");
    assert_true(number(step->resolved) > 0.0);
    assert_non_null(row_of(rows, n, "fall", "newton_max_correction"));

    td_tcpca_group g = {0.30, 0.020};
    td_tcpca_params p = tcpca_params_default();
    td_tcpca_result r = tcpca_evaluate(&p, &g);
    const struct {
        const char *metric;
        double analytic;
    } raw[] = {{"a_y_min_eq2_raw", r.ay_min_eq2},
               {"a_y_max_eq2_raw", r.ay_max_eq2},
               {"a_y_min_table_raw", r.ay_min_table},
               {"a_y_max_table_raw", r.ay_max_table}};
    for (int i = 0; i < 4; ++i) {
        const csv_row *row = row_of(rows, n, "fall", raw[i].metric);
        assert_non_null(row);
        /* %.9g in the file */
        assert_close(number(row->analytic), raw[i].analytic, 1e-8, 1e-12);
        /* free fall: the accelerometer reads -g at every step (symplectic Euler adds g dt to v
           exactly up to rounding); min and max over the window are both -g */
        double resolved = number(row->resolved);
        assert_close(resolved, -9.81, 1e-9, 0.0);
        assert_close(number(row->reldiff), (-9.81 - raw[i].analytic) / fabs(raw[i].analytic), 1e-7, 0.0);
        assert_string_equal(row->unit, "m/s^2");
        assert_string_equal(row->status, "ok");
    }
    /* no cutoff on the sensor: the filtered rows keep the model's number and say why no other */
    const csv_row *f = row_of(rows, n, "fall", "a_y_max_eq2_filtered");
    assert_non_null(f);
    assert_close(number(f->analytic), r.ay_max_eq2, 1e-8, 1e-12);
    assert_string_equal(f->resolved, "");
    assert_string_equal(f->reldiff, "");
    assert_non_null(strstr(f->status, "low-pass"));
    /* the resolved run's own outputs sit beside compare.csv, as with `trackdem run --out` */
    assert_true(exists("out/summary.json"));
    assert_true(exists("out/series.csv"));
    free(text);
}

static void test_failed_run_exit_1(void **state)
{
    (void)state;
    write_fall_case("blow.json", "blow", "0 0 -1e5 m/s^2", "rear_roller_az", one_group);
    assert_int_equal(compare("blow.json --out out --quiet"), 1);
    char *err = slurp("err.txt");
    assert_non_null(strstr(err, "blow.json"));
    assert_non_null(strstr(err, "failed"));
    char *text = slurp("out/compare.csv");
    assert_non_null(text);
    csv_row rows[32];
    int n = csv_rows(text, rows, 32);
    assert_int_equal(n, 8);
    for (int i = 0; i < n; ++i) {
        assert_true(strncmp(rows[i].status, "failed: ", 8) == 0);
        assert_non_null(strstr(rows[i].status, "roller"));   /* the run's message names the body */
        assert_string_equal(rows[i].resolved, "");
        assert_true(isfinite(number(rows[i].analytic)));     /* the model's side is still there */
    }
    free(err);
    free(text);
}

static void test_missing_sensor_exit_2(void **state)
{
    (void)state;
    write_fall_case("nosensor.json", "nosensor", "0 0 -9.81 m/s^2", "roller_az", one_group);
    assert_int_equal(compare("nosensor.json --out out"), 2);
    char *err = slurp("err.txt");
    assert_non_null(strstr(err, "nosensor.json"));
    assert_non_null(strstr(err, "rear_roller_az"));
    assert_false(exists("out"));   /* found before anything ran or was written */
    free(err);
}

static void test_bad_input_exit_2(void **state)
{
    (void)state;
    /* no analytic section */
    write_fall_case("plain.json", "plain", "0 0 -9.81 m/s^2", "rear_roller_az", "{}");
    assert_int_equal(compare("plain.json --out out"), 2);
    char *err = slurp("err.txt");
    assert_non_null(strstr(err, "plain.json: analytic"));
    free(err);
    /* tcpca without the case's own group: the model would give Table 2's nine */
    write_fall_case("nine.json", "nine", "0 0 -9.81 m/s^2", "rear_roller_az", "{\"tcpca\": {}}");
    assert_int_equal(compare("nine.json --out out"), 2);
    err = slurp("err.txt");
    assert_non_null(strstr(err, "nine.json: analytic.tcpca.groups"));
    free(err);
    /* a bad resolved part, a missing file, malformed JSON, a bad option */
    write_fall_case("baddt.json", "baddt", "0 0 -9.81 m/s^2", "rear_roller_az", one_group);
    assert_int_equal(compare("baddt.json --set dt=-1 --out out"), 2);
    assert_int_equal(compare("absent.json --out out"), 2);
    err = slurp("err.txt");
    assert_non_null(strstr(err, "absent.json"));
    free(err);
    write_file("broken.json", "{\"analytic\": ");
    assert_int_equal(compare("broken.json --out out"), 2);
    assert_int_equal(compare("--threads zero fall.json"), 2);
    assert_int_equal(compare(""), 2);
    assert_false(exists("out"));
}

static void test_tension_estimates_only(void **state)
{
    (void)state;
    /* an analytic-only case, as cases/miner_tension.json is until its resolved run exists */
    write_file("miner.json", "{\"name\": \"miner\", \"analytic\": {\"tension\": {}}}");
    assert_int_equal(compare("miner.json --out out --quiet"), 0);
    char *text = slurp("out/compare.csv");
    assert_non_null(text);
    csv_row rows[32];
    int n = csv_rows(text, rows, 32);
    assert_int_equal(n, 6);
    td_tension_params p = tension_params_default();
    td_tension_result r;
    tension_evaluate(&p, &r);
    const csv_row *d1 = row_of(rows, n, "miner", "F_D1");
    assert_non_null(d1);
    assert_close(number(d1->analytic), r.F_D1, 1e-8, 0.0);
    for (int i = 0; i < n; ++i) {
        assert_string_equal(rows[i].resolved, "");   /* no invented numbers */
        assert_non_null(strstr(rows[i].status, "no resolved run"));
        assert_string_equal(rows[i].unit, "N");
    }
    free(text);
}

/* The runs of an analytic sweep compare the model only, though their base case (the shipped
   cases/miner_tension.json) has a resolved part: the sweep's factors are analytic.* keys, which
   would not change the run, so nothing runs and each row says why. */
static void test_analytic_sweep_runs_nothing(void **state)
{
    (void)state;
    char cwd[512], args[1024];
    assert_non_null(getcwd(cwd, sizeof cwd));
    snprintf(args, sizeof args, "'%s/cases/miner_l16_analytic.json' --out out --quiet", cwd);
    assert_int_equal(compare(args), 0);
    char *text = slurp("out/compare.csv");
    assert_non_null(text);
    csv_row rows[128];
    int n = csv_rows(text, rows, 128);
    assert_int_equal(n, 16 * 6);
    for (int i = 0; i < n; ++i) {
        assert_string_equal(rows[i].resolved, "");
        assert_non_null(strstr(rows[i].status, "no resolved run: the sweep is analytic"));
    }
    const csv_row *r1 = row_of(rows, n, "miner_l16_analytic_run_001", "F_D1");
    assert_non_null(r1);
    assert_close(number(r1->analytic), 16815.48, 0.01, 0.0);   /* Table 2 row 1, within the 1 % calibration */
    assert_false(exists("out/runs/run_001/summary.json"));
    free(text);
}

static void test_several_cases(void **state)
{
    (void)state;
    write_fall_case("a.json", "fall_a", "0 0 -9.81 m/s^2", "rear_roller_az", one_group);
    write_fall_case("b.json", "fall_b", "0 0 -4.905 m/s^2", "rear_roller_az",
                    "{\"tcpca\": {\"groups\": [{\"speed\": \"0.50 m/s\", \"exciter_height\": \"60 mm\"}]}}");
    assert_int_equal(compare("a.json b.json --out out --quiet"), 0);
    char *text = slurp("out/compare.csv");
    assert_non_null(text);
    csv_row rows[32];
    int n = csv_rows(text, rows, 32);
    assert_int_equal(n, 2 * (8 + 3));
    assert_close(number(row_of(rows, n, "fall_a", "a_y_min_eq2_raw")->resolved), -9.81, 1e-9, 0.0);
    assert_close(number(row_of(rows, n, "fall_b", "a_y_min_eq2_raw")->resolved), -4.905, 1e-9, 0.0);
    td_tcpca_params p = tcpca_params_default();
    td_tcpca_result rb = tcpca_evaluate(&p, &(td_tcpca_group){0.50, 0.060});
    assert_close(number(row_of(rows, n, "fall_b", "a_y_max_table_raw")->analytic), rb.ay_max_table, 1e-8, 1e-12);
    /* each run in its own folder */
    assert_true(exists("out/fall_a/summary.json"));
    assert_true(exists("out/fall_b/summary.json"));
    free(text);
}

/* The sphere again, with the harvester's three centre-of-gravity sensors and an amplitude over
   10 ms periods: in free fall the period maxima of |a_z| are all g, those of a_x and alpha 0. */
static void write_harvester_fall(const char *file, const char *name, const char *speed)
{
    char text[3072];
    const char *sensor = "{\"name\": \"%s\", \"type\": \"%s\", \"body\": \"roller\", \"axis\": \"%s\", "
                         "\"frame\": \"world\", \"window\": [\"0.01 s\", \"0.05 s\"], \"amplitude\": {\"period\": "
                         "\"10 ms\"}}";
    char s1[400], s2[400], s3[400];
    snprintf(s1, sizeof s1, sensor, "cg_ax", "body_acceleration", "x");
    snprintf(s2, sizeof s2, sensor, "cg_az", "body_acceleration", "z");
    snprintf(s3, sizeof s3, sensor, "cg_alpha", "body_angular_acceleration", "y");
    snprintf(text, sizeof text,
             "{\"name\": \"%s\", \"dt\": \"0.1 ms\", \"duration\": \"0.05 s\", \"gravity\": \"0 0 -9.81 m/s^2\",\n"
             " \"materials\": {\"steel\": {\"density\": \"7850 kg/m^3\", \"youngs_modulus\": \"210 GPa\", "
             "\"poisson\": 0.3}},\n"
             " \"bodies\": [{\"name\": \"roller\", \"compute_mass\": true, \"position\": [0, 0, 1],\n"
             "   \"shapes\": [{\"type\": \"sphere\", \"radius\": \"50 mm\", \"material\": \"steel\"}]}],\n"
             " \"analytic\": {\"harvester\": {\"speeds\": [\"%s\"]}},\n"
             " \"sensors\": [%s, %s, %s]}\n",
             name, speed, s1, s2, s3);
    write_file(file, text);
}

static void test_harvester_amplitudes(void **state)
{
    (void)state;
    write_harvester_fall("h10.json", "h10", "1.0 m/s");
    write_harvester_fall("h05.json", "h05", "0.5 m/s");
    assert_int_equal(compare("h10.json h05.json --out out --quiet"), 0);
    char *text = slurp("out/compare.csv");
    assert_non_null(text);
    csv_row rows[32];
    int n = csv_rows(text, rows, 32);
    assert_int_equal(n, 2 * (6 + 3));   /* 3 accelerations x {without, with} the horizontal force, + 3 integrator rows, 2 cases */
    td_harvester_params p = harvester_params_default();
    td_harvester_run run = harvester_run_default();
    td_harvester_amplitudes a1;
    assert_int_equal(harvester_simulate(&p, 1.0, 1, &run, NULL, &a1, NULL, NULL), 0);
    const csv_row *x = row_of(rows, n, "h10", "X_dd_horizontal");
    assert_non_null(x);
    assert_close(number(x->analytic), a1.X_dd, 1e-8, 1e-12);
    assert_close(number(x->resolved), 0.0, 0.0, 1e-9);          /* nothing pushes the sphere along x */
    assert_close(number(x->reldiff), -1.0, 1e-9, 0.0);
    const csv_row *z = row_of(rows, n, "h10", "Z_dd_horizontal");
    assert_close(number(z->analytic), a1.Z_dd, 1e-8, 1e-12);
    assert_close(number(z->resolved), 9.81, 1e-9, 0.0);          /* |a_z| = g in every period */
    assert_close(number(z->reldiff), (9.81 - a1.Z_dd) / fabs(a1.Z_dd), 1e-7, 0.0);
    assert_string_equal(row_of(rows, n, "h10", "theta_dd_horizontal")->unit, "rad/s^2");
    assert_string_equal(row_of(rows, n, "h05", "Z_dd_no_horizontal")->status, "ok");
    /* the amplitude-vs-speed data of the Z'' plot, sorted by speed */
    char *dat = slurp("out/plots/compare_harvester_Z_dd.dat");
    assert_non_null(dat);
    const char *line2 = strchr(dat, '\n') + 1;
    assert_true(strncmp(line2, "0.5 ", 4) == 0);
    assert_non_null(strstr(line2, "\n1 "));
    free(dat);
    free(text);
}

static void test_sweep_file(void **state)
{
    (void)state;
    /* a sweep over the case's gravity: each run of its design is one compared case */
    write_fall_case("fall.json", "fall", "0 0 -9.81 m/s^2", "rear_roller_az", one_group);
    write_file("sweep.json",
               "{\"name\": \"g\", \"case\": \"fall.json\", \"mode\": \"resolved\",\n"
               " \"factors\": [{\"name\": \"gravity\", \"set\": \"gravity\", "
               "\"levels\": [\"0 0 -9.81 m/s^2\", \"0 0 -4.905 m/s^2\"]}],\n"
               " \"design\": {\"type\": \"factorial\"},\n"
               " \"responses\": [{\"name\": \"az\", \"sensor\": \"rear_roller_az\", \"stat\": \"min\"}]}\n");
    assert_int_equal(compare("sweep.json --out out --quiet"), 0);
    char *text = slurp("out/compare.csv");
    assert_non_null(text);
    csv_row rows[32];
    int n = csv_rows(text, rows, 32);
    assert_int_equal(n, 2 * (8 + 3));
    assert_close(number(row_of(rows, n, "g_run_001", "a_y_max_eq2_raw")->resolved), -9.81, 1e-9, 0.0);
    assert_close(number(row_of(rows, n, "g_run_002", "a_y_max_eq2_raw")->resolved), -4.905, 1e-9, 0.0);
    assert_true(exists("out/runs/run_001/summary.json"));
    assert_true(exists("out/runs/run_002/summary.json"));
    free(text);
}

/* --jobs 2: the runs as processes two at a time give the same table, byte for byte, as one after
   another in this process, and a failed run still fills its rows with its own message */
static void test_jobs_same_table(void **state)
{
    (void)state;
    write_fall_case("a.json", "fall_a", "0 0 -9.81 m/s^2", "rear_roller_az", one_group);
    write_fall_case("b.json", "fall_b", "0 0 -4.905 m/s^2", "rear_roller_az", one_group);
    write_fall_case("blow.json", "blow", "0 0 -1e5 m/s^2", "rear_roller_az", one_group);
    write_fall_case("c.json", "fall_c", "0 0 -2 m/s^2", "rear_roller_az", one_group);
    assert_int_equal(compare("a.json blow.json b.json c.json --out one --quiet"), 1);
    assert_int_equal(compare("a.json blow.json b.json c.json --out two --jobs 2 --threads 1"), 1);
    char *one = slurp("one/compare.csv"), *two = slurp("two/compare.csv");
    assert_non_null(one);
    assert_non_null(two);
    assert_string_equal(one, two);
    csv_row rows[64];
    int n = csv_rows(two, rows, 64);
    assert_int_equal(n, 3 * (8 + 3) + 8);
    assert_close(number(row_of(rows, n, "fall_c", "a_y_min_eq2_raw")->resolved), -2.0, 1e-9, 0.0);
    const csv_row *failed = row_of(rows, n, "blow", "a_y_min_eq2_raw");
    assert_non_null(failed);
    assert_true(strncmp(failed->status, "failed: ", 8) == 0);
    assert_non_null(strstr(failed->status, "roller"));  /* the run's own message, from its run.log */
    const char *names[] = {"fall_a", "fall_b", "fall_c", "blow"};
    for (int i = 0; i < 4; ++i) {
        char a[128], b[128];
        snprintf(a, sizeof a, "one/%s/series.csv", names[i]);
        snprintf(b, sizeof b, "two/%s/series.csv", names[i]);
        char *sa = slurp(a), *sb = slurp(b);
        assert_non_null(sa);
        assert_non_null(sb);
        assert_string_equal(sa, sb);
        free(sa);
        free(sb);
        snprintf(b, sizeof b, "two/%s/run.log", names[i]);
        assert_true(exists(b));
    }
    char *err = slurp("err.txt");
    assert_non_null(strstr(err, "blow.json: the resolved run failed"));
    assert_non_null(strstr(err, "compare 4/4"));
    free(err);
    /* without --threads the runs share the cores: one thread each for two jobs on two cores, more on
       more (OMP_NUM_THREADS of the children, unless the user set it) */
    unsetenv("OMP_NUM_THREADS");
    assert_int_equal(compare("a.json b.json --out four --jobs 2 --quiet"), 0);
    char *sum = slurp("four/fall_a/summary.json");
    assert_non_null(sum);
    long cores = sysconf(_SC_NPROCESSORS_ONLN);
    char want[64];
    snprintf(want, sizeof want, "\"threads\":\t%ld,", cores / 2 > 0 ? cores / 2 : 1);
    assert_non_null(strstr(sum, want));
    free(sum);
    free(one);
    free(two);
    /* bad counts are usage errors, nothing written */
    assert_int_equal(compare("a.json b.json --jobs 0 --out three"), 2);
    err = slurp("err.txt");
    assert_non_null(strstr(err, "--jobs"));
    free(err);
    assert_int_equal(compare("a.json b.json --jobs two --out three"), 2);
    assert_false(exists("three"));
}

static void test_help(void **state)
{
    (void)state;
    assert_int_equal(compare("--help"), 0);
    char *out = slurp("out.txt");
    assert_non_null(strstr(out, "compare.csv"));
    assert_non_null(strstr(out, "exit codes"));
    assert_non_null(strstr(out, "--jobs N"));
    free(out);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_relative_difference),
        cmocka_unit_test_setup_teardown(test_csv_columns, setup, teardown),
        cmocka_unit_test_setup_teardown(test_free_fall_against_tcpca, setup, teardown),
        cmocka_unit_test_setup_teardown(test_failed_run_exit_1, setup, teardown),
        cmocka_unit_test_setup_teardown(test_missing_sensor_exit_2, setup, teardown),
        cmocka_unit_test_setup_teardown(test_bad_input_exit_2, setup, teardown),
        cmocka_unit_test_setup_teardown(test_tension_estimates_only, setup, teardown),
        cmocka_unit_test_setup_teardown(test_analytic_sweep_runs_nothing, setup, teardown),
        cmocka_unit_test_setup_teardown(test_several_cases, setup, teardown),
        cmocka_unit_test_setup_teardown(test_harvester_amplitudes, setup, teardown),
        cmocka_unit_test_setup_teardown(test_sweep_file, setup, teardown),
        cmocka_unit_test_setup_teardown(test_jobs_same_table, setup, teardown),
        cmocka_unit_test_setup_teardown(test_help, setup, teardown),
    };
    return cmocka_run_group_tests_name("compare", tests, NULL, NULL);
}

/* tests/test_sweep.c: the sweep driver end to end with a closed-form evaluator, the sweep file
 * reader's refusals, and sweep under `mpirun -np 2` = serial sweep, byte for byte.
 *
 * The evaluator here is an exact function of the factor levels, so runs.csv and the sums of
 * squares in anova.csv are known in closed form: y = sum_f w_f x_f^2 (additive: zero residual) and
 * z = x_a * x_b (an interaction: the main effects of a product of centred levels vanish, so all of
 * its variation is residual). That tests the statistics and the plumbing, not any physics.
 *
 * The MPI test runs this same binary as `mpirun ... -np 2 test_sweep --sweep-child FILE DIR`; only
 * that child calls MPI_Init (inside sweep_main, because the launcher set OMPI_COMM_WORLD_SIZE), the
 * cmocka run itself never does.
 */
#include "test_util.h"

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "analytic/tension.h"
#include "cli/cli.h"
#include "io/case.h"
#include "io/case_analytic.h"
#include "io/sweep_file.h"
#include "study/sweep.h"

typedef struct test_ctx {
    int fail_run;  /* 0-based run that fails at runtime, -1 none */
} test_ctx;

static double test_weight(const char *key)
{
    if (strncmp(key, "a=", 2) == 0) return 3.0;
    if (strncmp(key, "b=", 2) == 0) return 0.5;
    return 2.0;
}

static td_status test_evaluate(void *ctx, const td_sweep_spec *s, const td_sweep_point *p, double *out, td_error *err)
{
    const test_ctx *c = ctx;
    if (c && p->run == c->fail_run) return td_error_set(err, TD_ERR_RUNTIME, "run blew up, as asked");
    double y = 0.0, za = 1.0, zb = 1.0;
    for (int k = 0; k < p->override_count; ++k) {
        const char *eq = strchr(p->overrides[k], '=');
        char *end;
        double x = strtod(eq + 1, &end);
        if (*end) return td_error_set(err, TD_ERR_INPUT, "%s: not a number", p->overrides[k]);
        y += test_weight(p->overrides[k]) * x * x;
        if (p->overrides[k][0] == 'a') za = x;
        if (p->overrides[k][0] == 'b') zb = x;
    }
    /* record which rank evaluated the run, for the MPI test */
    const char *dir = getenv("TD_TEST_RANK_DIR");
    if (dir) {
        char path[512];
        snprintf(path, sizeof path, "%s/run_%d", dir, p->run);
        FILE *f = fopen(path, "w");
        if (f) {
            const char *r = getenv("OMPI_COMM_WORLD_RANK");
            fprintf(f, "%s\n", r ? r : "serial");
            fclose(f);
        }
    }
    for (int i = 0; i < s->response_count; ++i) out[i] = strcmp(s->responses[i].name, "z") == 0 ? za * zb : y;
    return TD_OK;
}

/* ---- little file helpers ---- */

static char test_dir[256];

static int test_setup(void **state)
{
    (void)state;
    snprintf(test_dir, sizeof test_dir, "/tmp/td_test_sweep_XXXXXX");
    if (!mkdtemp(test_dir)) return -1;
    char p[512];
    snprintf(p, sizeof p, "%s/base.json", test_dir);
    FILE *f = fopen(p, "w");
    if (!f) return -1;
    fputs("{}\n", f);
    fclose(f);
    return 0;
}

static int test_teardown(void **state)
{
    (void)state;
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", test_dir);
    return system(cmd) == 0 ? 0 : -1;
}

static void test_write(const char *name, const char *text, char *path, size_t n)
{
    snprintf(path, n, "%s/%s", test_dir, name);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static char *test_read(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    static char buf[1 << 16];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = 0;
    return td_strdup(buf);
}

/* cell (0-based column) of the line whose first cells are key1,key2 (key2 may be NULL) */
static double test_csv_cell(const char *text, const char *key1, const char *key2, int col)
{
    char prefix[128];
    snprintf(prefix, sizeof prefix, "%s,%s%s", key1, key2 ? key2 : "", key2 ? "," : "");
    for (const char *line = text; line && *line; line = strchr(line, '\n') ? strchr(line, '\n') + 1 : NULL) {
        if (strncmp(line, prefix, strlen(prefix)) != 0) continue;
        const char *c = line;
        for (int i = 0; i < col; ++i) c = strchr(c, ',') + 1;
        if (*c == ',' || *c == '\n') return NAN;
        return strtod(c, NULL);
    }
    fail_msg("no csv line starts with %s", prefix);
    return NAN;
}

/* Writes NAME.json, runs it into NAME_out with the test evaluator, checks the exit code and returns
   runs.csv (and anova.csv in *anova). */
static char *test_sweep_run(const char *name, const char *json, test_ctx *ctx, int code, char **anova)
{
    char sweep[512], file[64], out[512], path[600];
    snprintf(file, sizeof file, "%s.json", name);
    test_write(file, json, sweep, sizeof sweep);
    snprintf(out, sizeof out, "%s/%s_out", test_dir, name);
    td_sweep_evaluator ev = {"test", test_evaluate, ctx};
    assert_int_equal(sweep_main(sweep, out, &ev), code);
    snprintf(path, sizeof path, "%s/anova.csv", out);
    *anova = test_read(path);
    assert_non_null(*anova);
    snprintf(path, sizeof path, "%s/runs.csv", out);
    char *runs = test_read(path);
    assert_non_null(runs);
    return runs;
}

static const char *factorial_sweep =
    "{\n"
    "  \"case\": \"base.json\", \"mode\": \"analytic\", \"model\": \"tension\",\n"
    "  \"factors\": [\n"
    "    {\"name\": \"a\", \"set\": \"a\", \"levels\": [1, 2, 3]},\n"
    "    {\"name\": \"b\", \"set\": \"b\", \"levels\": [{\"value\": -2, \"label\": \"low\"}, {\"value\": \"2\", \"label\": \"high\"}]},\n"
    "    {\"name\": \"c\", \"set\": \"c\", \"levels\": [0.5, 1.5]}\n"
    "  ],\n"
    "  \"design\": {\"type\": \"factorial\"},\n"
    "  \"responses\": [{\"name\": \"y\", \"unit\": \"N\"}, \"z\"]\n"
    "}\n";

static void test_sweep_factorial_closed_form(void **state)
{
    (void)state;
    char sweep[512], out[512];
    test_write("fact.json", factorial_sweep, sweep, sizeof sweep);
    snprintf(out, sizeof out, "%s/fact_out", test_dir);
    td_sweep_evaluator ev = {"test", test_evaluate, NULL};
    assert_int_equal(sweep_main(sweep, out, &ev), TD_EXIT_OK);

    char path[600];
    snprintf(path, sizeof path, "%s/runs.csv", out);
    char *runs = test_read(path);
    assert_non_null(runs);
    assert_true(strncmp(runs, "run,a,b,c,y,z,status\n", 21) == 0);
    /* 12 runs, last factor fastest: run 1 = (1, low, 0.5), run 12 = (3, high, 1.5) */
    assert_non_null(strstr(runs, "\n1,1,low,0.5,"));
    assert_non_null(strstr(runs, "\n12,3,high,1.5,"));
    assert_close(test_csv_cell(runs, "1", "1", 4), 3 * 1 + 0.5 * 4 + 2 * 0.25, 1e-15, 0);
    assert_close(test_csv_cell(runs, "12", "3", 4), 3 * 9 + 0.5 * 4 + 2 * 2.25, 1e-15, 0);
    assert_close(test_csv_cell(runs, "12", "3", 5), 3 * 2.0, 1e-15, 0);
    assert_null(strstr(runs, "failed"));
    td_free(runs);

    snprintf(path, sizeof path, "%s/anova.csv", out);
    char *an = test_read(path);
    assert_non_null(an);
    /* header: response,source,levels,K1,K2,K3,k1,k2,k3,R,SS,dof,MS,F,p,note */
    assert_true(strncmp(an, "response,source,levels,K1,K2,K3,k1,k2,k3,R,SS,dof,MS,F,p,note\n", 62) == 0);
    /* y: factor a has levels 3*{1,4,9}, 4 runs each: SS = 4 sum (3x^2 - 14)^2 = 4 (121+4+169) */
    assert_close(test_csv_cell(an, "y", "a", 10), 4.0 * (121 + 4 + 169), 1e-12, 0);
    assert_close(test_csv_cell(an, "y", "a", 9), 27.0 - 3.0, 1e-12, 0);
    assert_close(test_csv_cell(an, "y", "a", 3), 4 * 3.0 + 4 * (0.5 * 4) + 2 * (2 * 0.25) + 2 * (2 * 2.25), 1e-12, 0);
    /* b: 0.5*4 at both levels, no effect */
    assert_close(test_csv_cell(an, "y", "b", 10), 0.0, 0, 1e-20);
    /* c: 2 c^2 = {0.5, 4.5}, mean 2.5, 6 runs each: SS = 6 (4 + 4) */
    assert_close(test_csv_cell(an, "y", "c", 10), 48.0, 1e-12, 0);
    assert_close(test_csv_cell(an, "y", "error", 10), 0.0, 0, 1e-9);
    assert_close(test_csv_cell(an, "y", "error", 11), 11 - 2 - 1 - 1, 0, 0);
    /* z = a*b with b = +-2: level means of a and of c are 0, so every SS is residual:
       SS_T = sum (a b)^2 = 4 * 4 * (1 + 4 + 9) = 224, and b's SS = 6 * 2 * (2 * 2)^2 = 192 */
    assert_close(test_csv_cell(an, "z", "total", 10), 224.0, 1e-12, 0);
    assert_close(test_csv_cell(an, "z", "a", 10), 0.0, 0, 1e-12);
    assert_close(test_csv_cell(an, "z", "b", 10), 192.0, 1e-12, 0);
    assert_close(test_csv_cell(an, "z", "error", 10), 224.0 - 192.0, 1e-12, 0);
    td_free(an);
}

static const char *l9_sweep =
    "{\n"
    "  \"name\": \"l9\", \"case\": \"base.json\", \"mode\": \"analytic\", \"model\": \"tension\",\n"
    "  \"factors\": [\n"
    "    {\"name\": \"a\", \"set\": \"a\", \"levels\": [1, 2, 4]},\n"
    "    {\"name\": \"b\", \"set\": \"b\", \"levels\": [-1, 0, 3]},\n"
    "    {\"name\": \"c\", \"set\": \"c\", \"levels\": [{\"value\": 0.1, \"label\": \"c1\"}, {\"value\": 0.2, \"label\": \"c2\"}, {\"value\": 0.7, \"label\": \"c3\"}]}\n"
    "  ],\n"
    "  \"design\": {\"type\": \"orthogonal\", \"array\": \"L9(3^4)\", \"columns\": {\"a\": 1, \"b\": 2, \"c\": 4},\n"
    "             \"run_order\": [9, 8, 7, 6, 5, 4, 3, 2, 1]},\n"
    "  \"responses\": [\"y\", \"z\"]\n"
    "}\n";

static void test_sweep_orthogonal_columns_and_run_order(void **state)
{
    (void)state;
    char *an = NULL;
    char *runs = test_sweep_run("l9", l9_sweep, NULL, TD_EXIT_OK, &an);
    /* run 1 is L9 row 9 = (3, 3, 2, 1): a = 4, b = 3, c from column 4 = level 1 */
    assert_non_null(strstr(runs, "\n1,4,3,c1,"));
    /* run 9 is L9 row 1 = (1, 1, 1, 1) */
    assert_non_null(strstr(runs, "\n9,1,-1,c1,"));
    /* run 5 is row 5 = (2, 2, 3, 1) */
    assert_non_null(strstr(runs, "\n5,2,0,c1,"));
    td_free(runs);
    assert_non_null(strstr(an, "unassigned columns 3"));
    /* y additive: the empty column 3 carries no variation */
    assert_close(test_csv_cell(an, "y", "error", 10), 0.0, 0, 1e-9);
    assert_close(test_csv_cell(an, "y", "error", 11), 2, 0, 0);
    /* a: 3 x^2 at x = 1, 2, 4 -> 3, 12, 48, mean 21: SS = 3 (324 + 81 + 729) */
    assert_close(test_csv_cell(an, "y", "a", 10), 3.0 * (324 + 81 + 729), 1e-12, 0);
    td_free(an);
}

/* Each bad file gives TD_ERR_INPUT and a message naming the file and the JSON path; the valid
   twin above is accepted, so the checks do not pass by refusing everything. */
static void test_sweep_file_refuses_bad_input(void **state)
{
    (void)state;
    static const struct {
        const char *json;
        const char *message;
    } bad[] = {
        {"{\"case\": \"base.json\", \"mode\": \"fast\"}", "mode: expected \"resolved\" or \"analytic\", got fast"},
        {"{\"case\": \"nope.json\", \"mode\": \"analytic\", \"model\": \"tension\", \"factors\": [{\"name\": \"a\", \"set\": \"a\", \"levels\": [1, 2]}],"
         " \"design\": {\"type\": \"factorial\"}, \"responses\": [\"y\"]}", "case: cannot open the base case nope.json"},
        {"{\"case\": \"base.json\", \"mode\": \"analytic\", \"model\": \"tension\", \"factors\": [{\"name\": \"a\", \"set\": \"a\", \"levels\": [1]}]}",
         "factors[0].levels: expected an array of at least 2 levels"},
        {"{\"case\": \"base.json\", \"mode\": \"analytic\", \"model\": \"tension\", \"factors\": [{\"name\": \"a\", \"set\": \"a\", \"levels\": [1, true]}]}",
         "factors[0].levels[1]: expected a number, a string or {\"value\", \"label\"}, got a boolean"},
        {"{\"case\": \"base.json\", \"mode\": \"analytic\", \"model\": \"tension\", \"factors\": [{\"name\": \"a\", \"sett\": \"a\"}]}",
         "factors[0].sett: unknown key, expected one of: name, set, levels"},
        {"{\"case\": \"base.json\", \"mode\": \"analytic\", \"model\": \"tension\", \"factors\": [{\"name\": \"a\", \"set\": \"a\", \"levels\": [1, 2, 3]}],"
         " \"design\": {\"type\": \"orthogonal\", \"array\": \"L16\", \"columns\": {\"a\": 1}}}",
         "factors[0].levels: the array's columns have a different number of levels: expected 4, got 3"},
        {"{\"case\": \"base.json\", \"mode\": \"analytic\", \"model\": \"tension\", \"factors\": [{\"name\": \"a\", \"set\": \"a\", \"levels\": [1, 2, 3]}],"
         " \"design\": {\"type\": \"orthogonal\", \"array\": \"L9\", \"columns\": {\"a\": 5}}}",
         "design.columns.a: expected an integer in 1..4, got 5"},
        {"{\"case\": \"base.json\", \"mode\": \"analytic\", \"model\": \"tension\", \"factors\": [{\"name\": \"a\", \"set\": \"a\", \"levels\": [1, 2, 3]}],"
         " \"design\": {\"type\": \"orthogonal\", \"array\": \"L27\", \"columns\": {\"a\": 1}}}",
         "design.array: unknown array, expected one of: L4(2^3), L8(2^7), L9(3^4), L16(4^5)"},
        {"{\"case\": \"base.json\", \"mode\": \"analytic\", \"model\": \"tension\", \"factors\": [{\"name\": \"a\", \"set\": \"a\", \"levels\": [1, 2, 3]}],"
         " \"design\": {\"type\": \"orthogonal\", \"array\": \"L9\", \"columns\": {\"a\": 1}, \"run_order\": [1, 2, 3, 4, 5, 6, 7, 8, 8]}}",
         "design: run order: entry 9 is row 8, expected each of rows 1..9 once"},
        {"{\"case\": \"base.json\", \"mode\": \"analytic\", \"model\": \"tension\", \"factors\": [{\"name\": \"a\", \"set\": \"a\", \"levels\": [1, 2]}],"
         " \"design\": {\"type\": \"list\", \"runs\": [[1], [3]]}}",
         "design.runs[1][0]: expected an integer in 1..2, got 3"},
        {"{\"case\": \"base.json\", \"mode\": \"resolved\", \"factors\": [{\"name\": \"a\", \"set\": \"a\", \"levels\": [1, 2]}],"
         " \"design\": {\"type\": \"factorial\"}, \"responses\": [\"y\"]}",
         "responses[0]: a resolved sweep needs \"sensor\" and \"stat\""},
        {"{\"case\": \"base.json\", \"mode\": \"analytic\", \"model\": \"tension\", \"factors\": [{\"name\": \"a\", \"set\": \"a\", \"levels\": [1, 2]}],"
         " \"design\": {\"type\": \"factorial\"}, \"responses\": [\"a\"]}",
         "responses[0]: has the name of a factor: a"},
        {"{\"case\": \"base.json\", \"mode\": \"resolved\", \"factors\": [{\"name\": \"a\", \"set\": \"a\", \"levels\": [1, 2]}],"
         " \"design\": {\"type\": \"factorial\"}, \"responses\": [{\"name\": \"T\", \"sensor\": \"T_sprocket\", \"stat\": \"peak\"}]}",
         "responses[0]: stat: expected min, max, mean, rms, min_filtered or max_filtered, got peak"},
        {"{\"case\": \"base.json\",\n \"mode\": analytic}", "line 2: not valid JSON"},
        {"{\"case\": \"base.json\", \"mode\": \"analytic\", \"model\": \"tension\", \"factors\": [{\"name\": \"a\", \"set\": \"a\", \"levels\": [1, 2]}],"
         " \"design\": {\"type\": \"factorial\"}, \"responses\": [{\"name\": \"F_D1\", \"model_output\": \"F_D1\"}]}",
         "responses[0]: \"sensor\"/\"stat\"/\"model_output\" are for resolved sweeps"},
        {"{\"case\": \"base.json\", \"mode\": \"resolved\", \"model\": \"tension\", \"factors\": [{\"name\": \"a\", \"set\": \"a\", \"levels\": [1, 2]}],"
         " \"design\": {\"type\": \"factorial\"}, \"responses\": [{\"name\": \"T\", \"sensor\": \"T\"}]}",
         "model: a resolved sweep names a model only for its responses' \"model_output\"; none has one"},
        {"{\"case\": \"base.json\", \"mode\": \"resolved\", \"factors\": [{\"name\": \"a\", \"set\": [], \"levels\": [1, 2]}]}",
         "factors[0].set: expected an array of 1..4 key path strings, got 0"},
        {"{\"case\": \"base.json\", \"mode\": \"resolved\", \"factors\": [{\"name\": \"a\", \"set\": [\"a\", 3], \"levels\": [1, 2]}]}",
         "factors[0].set[1]: expected a non-empty key path string, got a number"},
        {"{\"case\": \"base.json\", \"mode\": \"resolved\", \"factors\": [{\"name\": \"a\", \"set\": [\"a\", \"a\"], \"levels\": [1, 2]}]}",
         "factors[0].set[1]: repeats the key path a"},
        {"{\"case\": \"base.json\", \"mode\": \"resolved\", \"factors\": [{\"name\": \"a\", \"set\": [\"a\", {\"key\": \"b\", \"levels\": [1]}], \"levels\": [1, 2]}]}",
         "factors[0].set[1].levels: expected an array of as many levels as the factor has: 2, as the factor's levels"},
        {"{\"case\": \"base.json\", \"mode\": \"resolved\", \"factors\": [{\"name\": \"a\", \"set\": [{\"key\": \"b\"}], \"levels\": [1, 2]}]}",
         "factors[0].set[0]: an object entry needs \"key\" and \"levels\""},
        {"{\"case\": \"base.json\", \"mode\": \"resolved\", \"factors\": [{\"name\": \"a\", \"set\": 7, \"levels\": [1, 2]}]}",
         "factors[0].set: expected a key path or an array of them, got a number"},
        {"{\"case\": \"base.json\", \"mode\": \"resolved\", \"factors\": [{\"name\": \"a\", \"set\": \"a\", \"levels\": [1, 2]}],"
         " \"design\": {\"type\": \"factorial\"}, \"responses\": [{\"name\": \"T\", \"sensor\": \"T\", \"model_output\": \"F_D1\"},"
         " {\"name\": \"T_model\", \"sensor\": \"U\"}]}",
         "responses[0].model_output: its model column's name is taken by another response: T_model"},
    };
    for (int i = 0; i < TD_COUNT(bad); ++i) {
        char path[512], name[32];
        snprintf(name, sizeof name, "bad%d.json", i);
        test_write(name, bad[i].json, path, sizeof path);
        td_sweep_spec s;
        td_error err = {0};
        assert_int_equal(sweep_file_load(path, &s, &err), TD_ERR_INPUT);
        if (!strstr(err.msg, bad[i].message) || strncmp(err.msg, path, strlen(path)) != 0)
            fail_msg("bad file %d: got \"%s\", expected \"%s: ...%s\"", i, err.msg, path, bad[i].message);
    }
    /* a bad file given to the driver: exit 2 and nothing written */
    char path[512], out[512];
    test_write("bad_driver.json", bad[0].json, path, sizeof path);
    snprintf(out, sizeof out, "%s/bad_out", test_dir);
    td_sweep_evaluator ev = {"test", test_evaluate, NULL};
    assert_int_equal(sweep_main(path, out, &ev), TD_EXIT_INPUT);
    struct stat st;
    assert_int_not_equal(stat(out, &st), 0);
    /* the valid twin loads */
    test_write("good.json", factorial_sweep, path, sizeof path);
    td_sweep_spec s;
    td_error err = {0};
    assert_int_equal(sweep_file_load(path, &s, &err), TD_OK);
    assert_int_equal(s.design.run_count, 12);
    assert_string_equal(s.factors[1].value[0], "-2");
    assert_string_equal(s.factors[1].label[1], "high");
    sweep_file_free(&s);
}

static void test_sweep_failed_run_is_marked_and_not_analysed(void **state)
{
    (void)state;
    test_ctx ctx = {4};
    char *an = NULL;
    char *runs = test_sweep_run("fail", factorial_sweep, &ctx, TD_EXIT_RUNTIME, &an);
    assert_non_null(strstr(runs, "\n5,2,low,0.5,,,\"failed: run blew up, as asked\"\n"));
    assert_non_null(strstr(runs, "\n6,2,low,1.5,"));
    td_free(runs);
    assert_non_null(strstr(an, "not analysed: run 5 has no finite response"));
    td_free(an);
}

/* A resolved sweep's responses with "model_output" get "<name>_model" columns from the analytic
   model on the same design point, and design_compare.csv sets the two analyses side by side. The
   test evaluator stands in for both: the "resolved" y = 3a^2 + 0.5b^2 + 2c^2 sees factor c, the
   "model" y_model = 3a^2 + 0.5b^2 does not; c is set through two key paths, "c" and "analytic.c"
   (the second in its own terms, ten times the level), both of which must arrive. Closed form, factorial a in {1,2,3}, b in {-2,2},
   c in {0.5,1.5}: R_a = 3 (9 - 1) = 24 for both, R_b = 0 for both, R_c = 2 (2.25 - 0.25) = 4 for y
   and 0 for y_model. */
static td_status test_evaluate_pair(void *ctx, const td_sweep_spec *s, const td_sweep_point *p, double *out, td_error *err)
{
    (void)ctx;
    double a = NAN, b = NAN, c = NAN, c2 = NAN;
    for (int k = 0; k < p->override_count; ++k) {
        const char *ov = p->overrides[k], *eq = strchr(ov, '=');
        double x = strtod(eq + 1, NULL);
        if (strncmp(ov, "a=", 2) == 0) a = x;
        else if (strncmp(ov, "b=", 2) == 0) b = x;
        else if (strncmp(ov, "c=", 2) == 0) c = x;
        else if (strncmp(ov, "analytic.c=", 11) == 0) c2 = x;
        else return td_error_set(err, TD_ERR_INPUT, "unexpected override %s", ov);
    }
    /* analytic.c takes the level in its own terms: ten times c */
    if (p->override_count != 4 || 10.0 * c != c2) return td_error_set(err, TD_ERR_INPUT, "factor c did not reach both keys");
    for (int i = 0; i < s->response_count; ++i) {
        bool model = s->responses[i].model_of >= 0;
        out[i] = 3.0 * a * a + 0.5 * b * b + (model ? 0.0 : 2.0 * c * c);
    }
    return TD_OK;
}

static void test_sweep_model_columns_side_by_side(void **state)
{
    (void)state;
    const char *json =
        "{\n"
        "  \"case\": \"base.json\", \"mode\": \"resolved\",\n"
        "  \"factors\": [\n"
        "    {\"name\": \"a\", \"set\": \"a\", \"levels\": [1, 2, 3]},\n"
        "    {\"name\": \"b\", \"set\": \"b\", \"levels\": [-2, 2]},\n"
        "    {\"name\": \"c\", \"set\": [\"c\", {\"key\": \"analytic.c\", \"levels\": [5, \"15\"]}], \"levels\": [0.5, 1.5]}\n"
        "  ],\n"
        "  \"design\": {\"type\": \"factorial\"},\n"
        "  \"responses\": [{\"name\": \"y\", \"sensor\": \"y\", \"model_output\": \"F_D1\", \"unit\": \"N\"}]\n"
        "}\n";
    char sweep[512], out[512], path[600];
    test_write("pair.json", json, sweep, sizeof sweep);
    td_sweep_spec sp;
    td_error err = {0};
    assert_int_equal(sweep_file_load(sweep, &sp, &err), TD_OK);
    assert_int_equal(sp.response_count, 2);
    assert_string_equal(sp.responses[1].name, "y_model");
    assert_int_equal(sp.responses[1].model_of, 0);
    assert_string_equal(sp.model, "tension");
    assert_int_equal(sp.factors[2].key_count, 2);
    assert_string_equal(sweep_factor_value(&sp.factors[2], 0, 1), "1.5");
    assert_string_equal(sweep_factor_value(&sp.factors[2], 1, 1), "15");
    sweep_file_free(&sp);
    snprintf(out, sizeof out, "%s/pair_out", test_dir);
    td_sweep_evaluator ev = {"test", test_evaluate_pair, NULL};
    assert_int_equal(sweep_main(sweep, out, &ev), TD_EXIT_OK);
    snprintf(path, sizeof path, "%s/runs.csv", out);
    char *runs = test_read(path);
    assert_non_null(runs);
    assert_non_null(strstr(runs, "run,a,b,c,y,y_model,status\n"));
    /* run 1: a = 1, b = -2, c = 0.5: y = 3 + 2 + 0.5, y_model = 5 */
    assert_non_null(strstr(runs, "\n1,1,-2,0.5,5.5,5,"));
    td_free(runs);
    snprintf(path, sizeof path, "%s/design_compare.csv", out);
    char *dc = test_read(path);
    assert_non_null(dc);
    /* columns: response,source,levels,k1,k2,k3,model_k1,model_k2,model_k3,R,model_R,R_ratio,R_rank,model_R_rank,... */
    assert_close(test_csv_cell(dc, "y", "a", 9), 24.0, 1e-12, 0.0);
    assert_close(test_csv_cell(dc, "y", "a", 10), 24.0, 1e-12, 0.0);
    assert_close(test_csv_cell(dc, "y", "a", 11), 1.0, 1e-15, 0.0);
    assert_close(test_csv_cell(dc, "y", "a", 12), 1.0, 0.0, 0.0);
    assert_close(test_csv_cell(dc, "y", "c", 9), 4.0, 1e-12, 0.0);
    assert_close(test_csv_cell(dc, "y", "c", 10), 0.0, 0.0, 0.0);
    assert_close(test_csv_cell(dc, "y", "c", 12), 2.0, 0.0, 0.0);   /* c second in y, after a */
    assert_close(test_csv_cell(dc, "y", "c", 13), 3.0, 0.0, 0.0);   /* last in the model (tied with b, listed after it) */
    assert_close(test_csv_cell(dc, "y", "b", 13), 2.0, 0.0, 0.0);
    /* level means of c: y at c = 0.5 averages 3 (1+4+9)/3 + 0.5 * 4 + 0.5 = 16.5 */
    assert_close(test_csv_cell(dc, "y", "c", 3), 16.5, 1e-12, 0.0);
    assert_close(test_csv_cell(dc, "y", "c", 6), 16.0, 1e-12, 0.0);
    assert_non_null(strstr(dc, "the model does not see this factor\n"));
    td_free(dc);
    /* without model columns there is no design_compare.csv */
    char *an = NULL;
    char *r2 = test_sweep_run("nopair", factorial_sweep, NULL, TD_EXIT_OK, &an);
    td_free(r2);
    td_free(an);
    snprintf(path, sizeof path, "%s/nopair_out/design_compare.csv", test_dir);
    struct stat st;
    assert_int_not_equal(stat(path, &st), 0);
}

/* An unknown model output in a resolved sweep is refused before any run (exit 2, nothing written). */
static void test_sweep_unknown_model_output_refused(void **state)
{
    (void)state;
    const char *json =
        "{\"case\": \"base.json\", \"mode\": \"resolved\", \"factors\": [{\"name\": \"a\", \"set\": \"a\", \"levels\": [1, 2]}],"
        " \"design\": {\"type\": \"factorial\"}, \"responses\": [{\"name\": \"T\", \"sensor\": \"T\", \"model_output\": \"F_Q9\"}]}";
    char sweep[512], out[512];
    test_write("unknown_model.json", json, sweep, sizeof sweep);
    snprintf(out, sizeof out, "%s/unknown_model_out", test_dir);
    assert_int_equal(sweep_main(sweep, out, NULL), TD_EXIT_INPUT);
    struct stat st;
    assert_int_not_equal(stat(out, &st), 0);
}

/* The shipped cases/miner_l16_analytic.json is the mining paper's Table 2 as it stands: its three
   factors' level numbers in the printed order No. 1..16 (seeds/miner-tension.txt, Table 2). It
   is read from a copy next to a stand-in base case, so this checks the design whether or not the
   real base case is there. */
static void test_sweep_miner_l16_file_is_table2(void **state)
{
    (void)state;
    static const int table2[16][3] = {
        {1, 4, 3}, {2, 4, 1}, {3, 3, 3}, {1, 2, 4}, {4, 4, 4}, {4, 1, 2}, {3, 2, 1}, {1, 3, 2},
        {2, 3, 4}, {4, 3, 1}, {3, 1, 4}, {3, 4, 2}, {1, 1, 1}, {2, 2, 2}, {2, 1, 3}, {4, 2, 3},
    };
    char *text = test_read("cases/miner_l16_analytic.json");
    if (!text) fail_msg("cases/miner_l16_analytic.json not found (run from the repository root)");
    char path[512], base[512];
    test_write("miner_l16_analytic.json", text, path, sizeof path);
    test_write("miner_tension.json", "{}\n", base, sizeof base);
    td_free(text);
    td_sweep_spec s;
    td_error err = {0};
    assert_int_equal(sweep_file_load(path, &s, &err), TD_OK);
    assert_int_equal(s.mode, TD_SWEEP_ANALYTIC);
    assert_string_equal(s.model, "tension");
    assert_int_equal(s.factor_count, 3);
    assert_int_equal(s.design.run_count, 16);
    assert_string_equal(s.design_name, "L16(4^5)");
    assert_int_equal(s.design.error_count, 2);
    for (int r = 0; r < 16; ++r)
        for (int f = 0; f < 3; ++f) assert_int_equal(s.design.level[3 * r + f] + 1, table2[r][f]);
    /* level 1..4 of the paper: 50..80 %, 4pi/3..10pi/3, solid, dry sand, clayey soil, sandy loam */
    /* pretension: 50..80 % of the base case's weight W = 67557 N */
    for (int l = 0; l < 4; ++l) assert_close(strtod(s.factors[0].value[l], NULL), (0.5 + 0.1 * l) * 67557.0, 1e-12, 0);
    assert_string_equal(s.factors[0].label[3], "80%");
    assert_close(strtod(s.factors[1].value[0], NULL), 4.0 * TD_PI / 3.0, 1e-15, 0);
    assert_close(strtod(s.factors[1].value[3], NULL), 10.0 * TD_PI / 3.0, 1e-15, 0);
    assert_string_equal(s.factors[2].value[2], "clayey_soil");
    assert_string_equal(s.responses[0].name, "F_D1");
    sweep_file_free(&s);
}

/* cases/miner_l16.json, the resolved L16, is the analytic sweep's design point for point: the same
   level numbers in the same run order, the model's keys at the same values, the resolved track's
   span tension at F_t x 24014 / 47600 (the span tension that preloads the tensioner at 47600 N:
   cases/parts/miner_vehicle.json), and every run's overrides accepted by the case loader and by
   the analytic loader (so no run of the 7-minute sweep can fail on a key path). */
static void test_sweep_miner_l16_resolved_is_the_analytic_design(void **state)
{
    (void)state;
    td_sweep_spec a, r;
    td_error err = {0};
    if (sweep_file_load("cases/miner_l16_analytic.json", &a, &err) != TD_OK) fail_msg("%s", err.msg);
    if (sweep_file_load("cases/miner_l16.json", &r, &err) != TD_OK) fail_msg("%s", err.msg);
    assert_int_equal(r.mode, TD_SWEEP_RESOLVED);
    assert_int_equal(r.design.run_count, 16);
    assert_int_equal(r.factor_count, a.factor_count);
    for (int i = 0; i < 16 * 3; ++i) assert_int_equal(r.design.level[i], a.design.level[i]);
    for (int f = 0; f < 3; ++f) {
        int ka = -1;
        for (int k = 0; k < r.factors[f].key_count; ++k)
            if (strcmp(r.factors[f].key[k], a.factors[f].key[0]) == 0) ka = k;
        assert_true(ka >= 0);
        for (int l = 0; l < 4; ++l) assert_string_equal(sweep_factor_value(&r.factors[f], ka, l), a.factors[f].value[l]);
    }
    for (int l = 0; l < 4; ++l)
        assert_close(strtod(sweep_factor_value(&r.factors[0], 0, l), NULL), strtod(a.factors[0].value[l], NULL) * 24014.0 / 47600.0,
                     0, 0.06);
    int pairs = 0;
    for (int i = 0; i < r.response_count; ++i) pairs += r.responses[i].model_of >= 0;
    assert_int_equal(pairs, 6);  /* the four tensions, the sprocket torque (M_D) and the sinkage (z0) */
    for (int run = 0; run < 16; ++run) {
        int n = 0, na = 0;
        char **ov = sweep_run_overrides(&r, run, &n);
        const char *oa[16];
        for (int k = 0; k < n; ++k)
            if (strncmp(ov[k], "analytic.", 9) == 0) oa[na++] = ov[k];
        assert_int_equal(n, 6);  /* two keys per factor */
        td_case *c = td_calloc(1, sizeof *c);
        if (case_load(r.case_path, (const char *const *)ov, n, c, &err) != TD_OK) fail_msg("run %d: %s", run + 1, err.msg);
        case_free(c);
        td_free(c);
        td_analytic_case ac;
        if (case_analytic_load(r.case_path, oa, na, &ac, &err) != TD_OK) fail_msg("run %d: %s", run + 1, err.msg);
        sweep_run_overrides_free(ov, n);
    }
    sweep_file_free(&a);
    sweep_file_free(&r);
}

/* An evaluator's input error (a level the case loader refuses) stops the sweep with exit 2 and
   writes no tables. */
static void test_sweep_input_error_from_a_run_writes_nothing(void **state)
{
    (void)state;
    char sweep[512], out[512];
    test_write("inerr.json",
               "{\"case\": \"base.json\", \"mode\": \"analytic\", \"model\": \"tension\", \"factors\": "
               "[{\"name\": \"a\", \"set\": \"a\", \"levels\": [1, \"2 parsecs\"]}], \"design\": {\"type\": \"factorial\"}, "
               "\"responses\": [\"y\"]}",
               sweep, sizeof sweep);
    snprintf(out, sizeof out, "%s/inerr_out", test_dir);
    td_sweep_evaluator ev = {"test", test_evaluate, NULL};
    assert_int_equal(sweep_main(sweep, out, &ev), TD_EXIT_INPUT);
    struct stat st;
    assert_int_not_equal(stat(out, &st), 0);
}

/* mpirun on PATH and this build made with MPI (a build without it runs every rank's sweep
   serially, which is right for it but not what these tests check). */
static bool test_have_mpirun(void)
{
#ifdef TD_HAVE_MPI
    return system("command -v mpirun > /dev/null 2>&1") == 0;
#else
    return false;
#endif
}

static void test_sweep_mpi_matches_serial(void **state)
{
    (void)state;
    if (!test_have_mpirun()) {
        print_message("mpirun not found or built without MPI: the MPI sweep test is skipped\n");
        skip();
    }
    char self[512];
    ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
    assert_true(n > 0);
    self[n] = 0;
    char sweep[512], serial[512], mpi[512], ranks[512], cmd[3000];
    test_write("mpi.json", l9_sweep, sweep, sizeof sweep);
    snprintf(serial, sizeof serial, "%s/serial", test_dir);
    snprintf(mpi, sizeof mpi, "%s/mpi", test_dir);
    snprintf(ranks, sizeof ranks, "%s/ranks", test_dir);
    assert_int_equal(mkdir(ranks, 0777), 0);
    td_sweep_evaluator ev = {"test", test_evaluate, NULL};
    assert_int_equal(sweep_main(sweep, serial, &ev), TD_EXIT_OK);
    /* Under ASan, LeakSanitizer reports OpenMPI's own allocations that live until exit, many from
       plugins already unloaded (no module to suppress by), so leak checking is off for the MPI
       child only; the same code less the gather is leak-checked by the serial tests above. */
    int len = snprintf(cmd, sizeof cmd,
                       "ASAN_OPTIONS=detect_leaks=0 TD_TEST_RANK_DIR='%s' mpirun --allow-run-as-root --oversubscribe "
                       "-np 2 '%s' --sweep-child '%s' '%s' > '%s/mpi.log' 2>&1",
                       ranks, self, sweep, mpi, test_dir);
    assert_true(len < (int)sizeof cmd);
    int rc = system(cmd);
    if (rc != 0) {
        snprintf(cmd, sizeof cmd, "cat '%s/mpi.log'", test_dir);
        if (system(cmd) != 0) print_message("(no log)\n");
        fail_msg("mpirun -np 2 exited with %d", rc);
    }
    const char *files[] = {"runs.csv", "anova.csv"};
    for (int i = 0; i < 2; ++i) {
        char a[600], b[600];
        snprintf(a, sizeof a, "%s/%s", serial, files[i]);
        snprintf(b, sizeof b, "%s/%s", mpi, files[i]);
        char *ta = test_read(a), *tb = test_read(b);
        assert_non_null(ta);
        assert_non_null(tb);
        assert_string_equal(ta, tb);
        td_free(ta);
        td_free(tb);
    }
    /* the runs really were spread: run r on rank r % 2 */
    for (int r = 0; r < 9; ++r) {
        char p[600];
        snprintf(p, sizeof p, "%s/run_%d", ranks, r);
        char *t = test_read(p);
        assert_non_null(t);
        assert_int_equal(atoi(t), r % 2);
        td_free(t);
    }
}

/* The command line: help, usage errors and a bad sweep file (exit 2, file and path named). */
static void test_sweep_command_line(void **state)
{
    (void)state;
    const char *exe = getenv("TRACKDEM");
    if (!exe) {
        print_message("TRACKDEM not set (run through make test): command-line test skipped\n");
        skip();
    }
    char cmd[1200], path[512];
    snprintf(cmd, sizeof cmd, "'%s' sweep --help > /dev/null", exe);
    assert_int_equal(WEXITSTATUS(system(cmd)), 0);
    snprintf(cmd, sizeof cmd, "'%s' sweep a.json --bogus 2> /dev/null", exe);
    assert_int_equal(WEXITSTATUS(system(cmd)), 2);
    test_write("cli_bad.json", "{\"case\": \"base.json\", \"mode\": \"analytic\", \"model\": \"nosuch\", \"factors\": "
                               "[{\"name\": \"a\", \"set\": \"a\", \"levels\": [1, 2]}], \"design\": {\"type\": \"factorial\"}, "
                               "\"responses\": [\"y\"]}", path, sizeof path);
    snprintf(cmd, sizeof cmd, "'%s' sweep '%s' --out '%s/cli_out' 2> '%s/cli.err'", exe, path, test_dir, test_dir);
    assert_int_equal(WEXITSTATUS(system(cmd)), 2);
    char err_path[600];
    snprintf(err_path, sizeof err_path, "%s/cli.err", test_dir);
    char *msg = test_read(err_path);
    assert_non_null(strstr(msg, "trackdem: error: "));
    assert_non_null(strstr(msg, "cli_bad.json: model: expected \"tension\""));
    td_free(msg);
}

/* The shipped miner sweep through the real binary and the tension model: F_D1 of every run is
   the paper's "Estimated tension" of the same row within 1 % (seeds/miner-tension.txt Table 2;
   the model's own 1 % claim, tests/test_analytic*.c), which checks that the sweep puts the right
   levels in the right rows. The next test checks that `mpirun -np 2` writes the same bytes. */
static void test_sweep_miner_l16_cli_table2(void **state)
{
    (void)state;
    const char *exe = getenv("TRACKDEM");
    if (!exe) {
        print_message("TRACKDEM not set (run through make test): command-line test skipped\n");
        skip();
    }
    char cmd[1600], path[600];
    snprintf(cmd, sizeof cmd, "'%s' sweep cases/miner_l16_analytic.json --out '%s/miner_serial' > /dev/null", exe, test_dir);
    assert_int_equal(WEXITSTATUS(system(cmd)), 0);
    snprintf(path, sizeof path, "%s/miner_serial/runs.csv", test_dir);
    char *runs = test_read(path);
    assert_non_null(runs);
    assert_true(strncmp(runs, "run,pretension,sprocket_speed,road,F_D1,status\n", 46) == 0);
    for (int r = 0; r < 16; ++r) {
        char key[16];
        snprintf(key, sizeof key, "%d", r + 1);
        assert_close(test_csv_cell(runs, key, NULL, 4), tension_table2[r].estimate, 0.01, 0);
    }
    assert_non_null(strstr(runs, "\n1,50%,10pi/3,clayey_soil,"));
    assert_non_null(strstr(runs, "\n16,80%,2pi,clayey_soil,"));
    td_free(runs);
}

static void test_sweep_miner_l16_cli_mpi_matches_serial(void **state)
{
    (void)state;
    const char *exe = getenv("TRACKDEM");
    if (!exe || !test_have_mpirun()) {
        print_message("TRACKDEM not set, mpirun not found or built without MPI: skipped\n");
        skip();
    }
    char cmd[1600], path[600];
    snprintf(cmd, sizeof cmd, "'%s' sweep cases/miner_l16_analytic.json --out '%s/miner_serial2' > /dev/null", exe, test_dir);
    assert_int_equal(WEXITSTATUS(system(cmd)), 0);
    snprintf(path, sizeof path, "%s/miner_serial2/runs.csv", test_dir);
    char *runs = test_read(path);
    assert_non_null(runs);
    int len = snprintf(cmd, sizeof cmd,
                       "ASAN_OPTIONS=detect_leaks=0 mpirun --allow-run-as-root --oversubscribe -np 2 '%s' sweep "
                       "cases/miner_l16_analytic.json --out '%s/miner_mpi' > /dev/null 2>&1", exe, test_dir);
    assert_true(len < (int)sizeof cmd);
    assert_int_equal(WEXITSTATUS(system(cmd)), 0);
    snprintf(path, sizeof path, "%s/miner_mpi/runs.csv", test_dir);
    char *runs_mpi = test_read(path);
    assert_non_null(runs_mpi);
    assert_string_equal(runs_mpi, runs);
    snprintf(path, sizeof path, "%s/miner_serial2/anova.csv", test_dir);
    char *an = test_read(path);
    snprintf(path, sizeof path, "%s/miner_mpi/anova.csv", test_dir);
    char *an_mpi = test_read(path);
    assert_non_null(an);
    assert_non_null(an_mpi);
    assert_string_equal(an_mpi, an);
    td_free(runs);
    td_free(runs_mpi);
    td_free(an);
    td_free(an_mpi);
}

int main(int argc, char **argv)
{
    if (argc == 4 && strcmp(argv[1], "--sweep-child") == 0) {
        td_sweep_evaluator ev = {"test", test_evaluate, NULL};
        return sweep_main(argv[2], argv[3], &ev);
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sweep_factorial_closed_form),
        cmocka_unit_test(test_sweep_orthogonal_columns_and_run_order),
        cmocka_unit_test(test_sweep_file_refuses_bad_input),
        cmocka_unit_test(test_sweep_failed_run_is_marked_and_not_analysed),
        cmocka_unit_test(test_sweep_model_columns_side_by_side),
        cmocka_unit_test(test_sweep_unknown_model_output_refused),
        cmocka_unit_test(test_sweep_input_error_from_a_run_writes_nothing),
        cmocka_unit_test(test_sweep_miner_l16_file_is_table2),
        cmocka_unit_test(test_sweep_miner_l16_resolved_is_the_analytic_design),
        cmocka_unit_test(test_sweep_mpi_matches_serial),
        cmocka_unit_test(test_sweep_command_line),
        cmocka_unit_test(test_sweep_miner_l16_cli_table2),
        cmocka_unit_test(test_sweep_miner_l16_cli_mpi_matches_serial),
    };
    return cmocka_run_group_tests_name("sweep", tests, test_setup, test_teardown);
}

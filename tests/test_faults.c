/* tests/test_faults.c: runtime faults named, outputs intact (issue 15 item 4, SPEC 4, STYLE 6.2),
 * and the memory bounds that need more than a case file (item 5; the others are tests/bad/memory_*).
 *
 * Each tests/faults/<name>.json whose top-level "why" names "expect: <message>" is run through
 * run_case into a scratch folder and must end in TD_ERR_RUNTIME (exit 1) with that message, which
 * names the simulated time ("t = "); series.csv must hold whole rows only (every line ends in a
 * newline and has the header's columns) and at least the first sample; summary.json must parse and
 * say "status": "failed: <the message>", with peak_rss_mb. A file without "expect: " is a part the
 * others include (dem_small_bin.json). The faults, one file each: body_nan, body_blowup,
 * body_penetration, implicit_nonconvergence, dem_blowup, dem_penetration, dem_body_penetration, soil_sinkage,
 * soil_max_sinkage.
 */
#include "test_util.h"

#include <cJSON.h>
#include <dirent.h>
#include <string.h>

#include "cli/run.h"
#include "io/bed.h"
#include "io/case.h"
#include "test_scratch.h"

static int setup(void **state)
{
    (void)state;
    return scratch_make("td_test_faults");
}

static int teardown(void **state)
{
    (void)state;
    return getenv("TD_KEEP") ? 0 : scratch_remove();
}

/* The "why" of the first line, unescaped (the corpus convention of tests/bad). */
static bool read_why(const char *path, char *out, size_t size)
{
    char *text = scratch_slurp(path);
    if (!text) return false;
    const char *p = strstr(text, "\"why\"");
    p = p ? strchr(p + 5, '"') : NULL;
    size_t n = 0;
    for (p = p ? p + 1 : NULL; p && *p && *p != '"' && n + 1 < size; ++p) {
        if (*p == '\\' && p[1]) ++p;
        out[n++] = *p;
    }
    out[n] = 0;
    bool closed = p && *p == '"';
    free(text);
    return closed;
}

/* Whole rows: every line ends in '\n' and has as many fields as the header; returns the rows. */
static int series_whole_rows(const char *path)
{
    char *text = scratch_slurp(path);
    if (!text) {
        print_error("%s: missing\n", path);
        return -1;
    }
    int columns = -1, rows = 0;
    for (char *line = text; *line;) {
        char *end = strchr(line, '\n');
        if (!end) {
            print_error("%s: a cut row at its end: '%s'\n", path, line);
            free(text);
            return -1;
        }
        int fields = 1;
        for (char *c = line; c < end; ++c) fields += *c == ',';
        if (columns < 0) columns = fields;
        else if (fields != columns) {
            print_error("%s: a row of %d fields under a header of %d\n", path, fields, columns);
            free(text);
            return -1;
        }
        ++rows;
        line = end + 1;
    }
    free(text);
    return rows - 1;
}

static void test_faults_are_named_and_outputs_intact(void **state)
{
    (void)state;
    DIR *d = opendir("tests/faults");
    assert_non_null(d);
    int cases = 0;
    for (struct dirent *e; (e = readdir(d));) {
        size_t len = strlen(e->d_name);
        if (len < 6 || strcmp(e->d_name + len - 5, ".json") != 0) continue;
        char path[512], why[2048];
        snprintf(path, sizeof path, "tests/faults/%s", e->d_name);
        assert_true(read_why(path, why, sizeof why));
        const char *expect = strstr(why, "expect: ");
        if (!expect) continue;
        expect += 8;
        char out[600];
        snprintf(out, sizeof out, "%s/%.*s", scratch, (int)(len - 5), e->d_name);
        td_run_options opt = td_run_options_default();
        opt.case_path = path;
        opt.out_dir = out;
        opt.quiet = true;
        td_run_result r;
        td_error err = {0};
        td_status st = run_case(&opt, &r, &err);
        run_result_free(&r);
        if (st != TD_ERR_RUNTIME || !strstr(err.msg, expect) || !strstr(err.msg, "t = ")) {
            print_error("%s\n  got:    (%d) %s\n  wanted: runtime fault '%s' naming the time\n", path, (int)st,
                        st == TD_OK ? "(ran to the end)" : err.msg, expect);
            fail();
        }
        char file[700];
        snprintf(file, sizeof file, "%s/series.csv", out);
        int rows = series_whole_rows(file);
        if (rows < 1) {
            print_error("%s: series.csv has %d whole rows\n", path, rows);
            fail();
        }
        snprintf(file, sizeof file, "%s/summary.json", out);
        char *text = scratch_slurp(file);
        assert_non_null(text);
        cJSON *root = cJSON_Parse(text);
        free(text);
        assert_non_null(root);
        const cJSON *status = cJSON_GetObjectItemCaseSensitive(root, "status");
        assert_true(cJSON_IsString(status));
        char want[2100];
        snprintf(want, sizeof want, "failed: %s", err.msg);
        assert_string_equal(status->valuestring, want);
        const cJSON *peak = cJSON_GetObjectItemCaseSensitive(root, "peak_rss_mb");
        assert_true(cJSON_IsNumber(peak) && peak->valuedouble > 1.0);
        cJSON_Delete(root);
        ++cases;
    }
    closedir(d);
    assert_int_equal(cases, 9);
}

/* A bed file is bounded by its header's count before it is read; the same case loads under the
   default bound (the guard does not pass by refusing everything). */
static void test_bed_above_memory_limit_is_refused_before_it_is_read(void **state)
{
    (void)state;
    td_bed bed;
    bed_init(&bed, 100);
    for (int i = 0; i < bed.count; ++i) {
        bed.x[i] = v3(0.005 * (i % 10), 0.005 * (i / 10), 0.003);
        bed.radius[i] = 2.5e-3;
        bed.tag[i] = i;
    }
    bed.info.box_lo = v3(0, 0, 0), bed.info.box_hi = v3(0.05, 0.05, 0.1);
    char path[400], set[500];
    snprintf(path, sizeof path, "%s/hundred.bed", scratch);
    td_error err = {0};
    assert_int_equal(bed_save(path, &bed, &err), TD_OK);
    bed_free(&bed);
    snprintf(set, sizeof set, "soil_bin.load_bed=%s", path);
    const char *sets[] = {set, "memory_limit=\"50 kB\""};
    td_case c;
    memset(&c, 0, sizeof c);
    assert_int_equal(case_load("tests/faults/dem_small_bin.json", sets, 2, &c, &err), TD_ERR_INPUT);
    char want[700];
    snprintf(want, sizeof want,
             "tests/faults/dem_small_bin.json: soil_bin.load_bed: bed file '%s' holds 100 particles: they would need "
             "about 0.09766 MB (1024 B per particle), above memory_limit 0.04883 MB",
             path);
    if (!strstr(err.msg, want)) {
        print_error("got:    %s\nwanted: %s\n", err.msg, want);
        fail();
    }
    case_free(&c);
    memset(&c, 0, sizeof c);
    td_error_clear(&err);
    assert_int_equal(case_load("tests/faults/dem_small_bin.json", sets, 1, &c, &err), TD_OK);
    case_free(&c);
}

/* The rain's count bounds the deposition in the loader, before anything is rained; the twin under
   the default bound loads. */
static void test_deposition_above_memory_limit_is_refused(void **state)
{
    (void)state;
    const char *sets[] = {"memory_limit=\"100 kB\""};
    td_case c;
    memset(&c, 0, sizeof c);
    td_error err = {0};
    assert_int_equal(case_load("tests/faults/dem_small_bin.json", sets, 1, &c, &err), TD_ERR_INPUT);
    assert_non_null(strstr(err.msg, "soil_bin.height: the rain fills 0.05 x 0.05 m to 0.01 m at porosity 0.4 with "));
    assert_non_null(strstr(err.msg, "above memory_limit 0.09766 MB"));
    case_free(&c);
    memset(&c, 0, sizeof c);
    td_error_clear(&err);
    assert_int_equal(case_load("tests/faults/dem_small_bin.json", NULL, 0, &c, &err), TD_OK);
    case_free(&c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_faults_are_named_and_outputs_intact),
        cmocka_unit_test(test_bed_above_memory_limit_is_refused_before_it_is_read),
        cmocka_unit_test(test_deposition_above_memory_limit_is_refused),
    };
    return cmocka_run_group_tests_name("faults", tests, setup, teardown);
}

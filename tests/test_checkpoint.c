/* tests/test_checkpoint.c: checkpoints and `trackdem run --resume` (docs/checkpoints.md).
 *
 * Bit-identity: each case kind runs once uninterrupted with checkpoints (folder A); folder B gets
 * A's checkpoint before last (as a killed run would have left it, with A's longer series.csv, which
 * the resume cuts back) and is resumed. B's series.csv must equal A's byte for byte, and so must
 * B's final checkpoint (the run writes one at its end): that file holds the whole state (bodies,
 * integrator, contacts, elements, grains, soil, sensor records), so equal bytes mean an equal final
 * state. summary.json's sensors must be equal too. Kinds: a vehicle (implicit bodies, penalty
 * contacts with friction history, bushings, motor), a DEM soil bin with a body wall, the continuum
 * soil with ruts and shear.
 *
 * Refusals: another case, another build, truncated, a flipped byte (payload and header): exit 2,
 * a message that says why, and the run's folder unchanged. */
#include "test_scratch.h"
#include "test_util.h"
#include "test_files.h"

#include "io/bed.h"
#include "io/checkpoint.h"

#include <cJSON.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

static int setup(void **state)
{
    (void)state;
    return scratch_make("trackdem_ckpt");
}

static int teardown(void **state)
{
    (void)state;
    return scratch_remove();
}

/* A shell command, printf-style. */
static int shf(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int shf(const char *fmt, ...)
{
    char cmd[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    int rc = system(cmd);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

/* scratch/name, whole (test_files.h) */
static uint8_t *slurp(const char *name, size_t *size)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", scratch, name);
    return file_slurp(path, size);
}

static void spit(const char *name, const uint8_t *data, size_t size)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", scratch, name);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(data, 1, size, f), size);
    fclose(f);
}

/* scratch/a and scratch/b hold the same bytes */
static void assert_same_file(const char *a, const char *b)
{
    char x[1024], y[1024];
    snprintf(x, sizeof x, "%s/%s", scratch, a);
    snprintf(y, sizeof y, "%s/%s", scratch, b);
    assert_same_bytes(x, y);
}

static void assert_stderr_has(const char *text)
{
    char *err = (char *)slurp("err.txt", NULL);
    assert_non_null(err);
    if (!strstr(err, text)) print_error("stderr was: %s\nexpected to contain: %s\n", err, text);
    assert_non_null(strstr(err, text));
    free(err);
}

/* summary.json's "sensors" and "steps" of folder dir, printed (wall time, rtf, profile left out) */
static char *summary_sensors(const char *dir)
{
    char name[512];
    snprintf(name, sizeof name, "%s/summary.json", dir);
    char *text = (char *)slurp(name, NULL);
    assert_non_null(text);
    cJSON *j = cJSON_Parse(text);
    assert_non_null(j);
    cJSON *keep = cJSON_CreateObject();
    const char *keys[] = {"sensors", "steps", "sim_time_s", "status", "case", "params", "results"};
    for (int k = 0; k < TD_COUNT(keys); ++k) {
        cJSON *v = cJSON_GetObjectItem(j, keys[k]);
        if (v) cJSON_AddItemToObject(keep, keys[k], cJSON_Duplicate(v, 1));
    }
    char *out = cJSON_Print(keep);
    cJSON_Delete(keep);
    cJSON_Delete(j);
    free(text);
    return out;
}

/* The first int64 of section tag of dir's checkpoint file (a count: tiles, grains), -1 if absent. */
static int64_t section_first(const char *file, uint32_t tag)
{
    size_t size = 0;
    uint8_t *d = slurp(file, &size);
    assert_non_null(d);
    td_checkpoint ck;
    td_error err = {0};
    assert_int_equal(checkpoint_parse(d, size, file, true, true, &ck, &err), TD_OK);
    int64_t v = -1;
    for (int k = 0; k < ck.section_count; ++k)
        if (ck.sections[k].tag == tag && ck.sections[k].length >= 8) memcpy(&v, d + ck.sections[k].offset, 8);
    free(d);
    return v;
}

/* summary.json's results.<key>.value of scratch/dir */
static double summary_result(const char *dir, const char *key)
{
    char name[512];
    snprintf(name, sizeof name, "%s/summary.json", dir);
    char *text = (char *)slurp(name, NULL);
    assert_non_null(text);
    cJSON *j = cJSON_Parse(text);
    const cJSON *v = cJSON_GetObjectItem(cJSON_GetObjectItem(cJSON_GetObjectItem(j, "results"), key), "value");
    assert_true(cJSON_IsNumber(v));
    double x = v->valuedouble;
    cJSON_Delete(j);
    free(text);
    return x;
}

/* Runs case (with extra arguments: --set overrides) into A, resumes B from A's checkpoint before
   last, compares. */
static void resume_matches(const char *case_path, const char *extra, const char *tag)
{
    char a[64], b[64], args[2048];
    snprintf(a, sizeof a, "%s_a", tag);
    snprintf(b, sizeof b, "%s_b", tag);
    snprintf(args, sizeof args, "run %s %s --out '%s/%s' --quiet --threads 2", case_path, extra, scratch, a);
    assert_int_equal(scratch_trackdem(args), 0);
    assert_int_equal(shf("mkdir '%s/%s' && cp '%s/%s/checkpoint.prev.tdc' '%s/%s/checkpoint.tdc' && "
                         "cp '%s/%s/series.csv' '%s/%s/series.csv'",
                         scratch, b, scratch, a, scratch, b, scratch, a, scratch, b),
                     0);
    snprintf(args, sizeof args, "run --resume '%s/%s' --quiet --threads 1", scratch, b);
    int rc = scratch_trackdem(args);
    if (rc != 0) assert_stderr_has("(no error expected)");
    char fa[128], fb[128];
    snprintf(fa, sizeof fa, "%s/series.csv", a);
    snprintf(fb, sizeof fb, "%s/series.csv", b);
    assert_same_file(fa, fb);
    snprintf(fa, sizeof fa, "%s/checkpoint.tdc", a);
    snprintf(fb, sizeof fb, "%s/checkpoint.tdc", b);
    assert_same_file(fa, fb);
    char *sa = summary_sensors(a), *sb = summary_sensors(b);
    assert_string_equal(sa, sb);
    free(sa);
    free(sb);
}

/* the harvester's track: implicit bodies, contacts, bushings, the drive motor, filtered sensors */
static void test_resume_vehicle_is_bit_identical(void **state)
{
    (void)state;
    resume_matches("tests/ckpt/vehicle.json", "", "vehicle");
}

/* the same with the local error control on: the last accepted rates and the level the next step
   starts at carry over too; the control must have redone substeps for the check to mean anything */
static void test_resume_vehicle_with_error_control_is_bit_identical(void **state)
{
    (void)state;
    resume_matches("tests/ckpt/vehicle.json", "--set 'integrator={\"type\": \"implicit\", \"error_tolerance\": \"1e-5 m/s\"}'",
                   "vehicle_ec");
    double redone = summary_result("vehicle_ec_b", "integrator_rejected_error");
    print_message("vehicle with error control: %.0f substeps redone for the error\n", redone);
    assert_true(redone > 0.0);
}

/* the implicit integrator's block pattern, with the substep each block was last needed at: a
   pattern rebuilt between the checkpoint and the end (the test checks that it was, and not before)
   must be rebuilt alike after the resume */
static void test_resume_across_a_pattern_shrink_is_bit_identical(void **state)
{
    (void)state;
    resume_matches("tests/ckpt/pattern.json", "", "pattern");
    char args[1024];
    snprintf(args, sizeof args, "run tests/ckpt/pattern.json --set duration=\"10 ms\" --out '%s/pattern_10ms' --quiet", scratch);
    assert_int_equal(scratch_trackdem(args), 0);
    double before = summary_result("pattern_10ms", "integrator_pattern_shrinks"), after = summary_result("pattern_b", "integrator_pattern_shrinks");
    print_message("pattern shrinks: %.0f by the checkpoint at 10 ms, %.0f by the end\n", before, after);
    assert_true(before == 0.0 && after >= 1.0);
}

/* islands stepped apart: each island's integrator comes back from the checkpoint, and two islands
   that merge after it (c reaches d at ~0.225 s) merge alike after the resume */
static void test_resume_with_islands_is_bit_identical(void **state)
{
    (void)state;
    resume_matches("tests/ckpt/islands.json", "", "islands");
    double islands = summary_result("islands_b", "integrator_islands");
    print_message("islands: at most %.0f at once\n", islands);
    assert_true(islands >= 3.0);
    /* d (series.csv's 5th column, its x speed) was pushed after the checkpoint, not before */
    assert_int_equal(shf("awk -F, 'NR > 1 && $1 <= 0.2 && ($5 > 1e-6 || $5 < -1e-6) { bad = 1 } NR > 1 && $5 > 0.1 { moved = 1 } "
                         "END { exit !(moved && !bad) }' '%s/islands_b/series.csv'", scratch),
                     0);
}

/* a soil bin: grains with Verlet lists and tangential histories, walls, a box as a body wall */
static void test_resume_dem_is_bit_identical(void **state)
{
    (void)state;
    resume_matches("tests/ckpt/dem.json", "", "dem");
    /* the state was a real one: grains in the checkpoint the resume started from */
    assert_true(section_first("dem_b/checkpoint.prev.tdc", TD_CHECKPOINT_TAG('D', 'E', 'M', ' ')) > 200);
}

/* the continuum soil: ruts (tiles of plastic sinkage) made before and after the checkpoint */
static void test_resume_soil_with_ruts_is_bit_identical(void **state)
{
    (void)state;
    resume_matches("tests/ckpt/soil.json", "", "soil");
    int64_t before = section_first("soil_b/checkpoint.prev.tdc", TD_CHECKPOINT_TAG('S', 'O', 'I', 'L'));
    int64_t after = section_first("soil_b/checkpoint.tdc", TD_CHECKPOINT_TAG('S', 'O', 'I', 'L'));
    assert_true(before > 0);      /* the shoes had sunk in when the checkpoint was written */
    assert_true(after > before);  /* and made new ruts after it */
}

/* the explicit integrator (symplectic Euler) with the roller rolling on the plate from the start;
   the resume takes the --set overrides from the checkpoint */
static void test_resume_explicit_with_overrides_is_bit_identical(void **state)
{
    (void)state;
    resume_matches("tests/ckpt/small.json", "--set integrator=explicit --set 'bodies[1].position[2]=0.0999'", "explicit");
}

/* ---- refusals -------------------------------------------------------------------------------- */

/* A small run in folder r (once), and a copy of its files to compare with after a refusal. */
static void small_run(void)
{
    char args[1024];
    snprintf(args, sizeof args, "run tests/ckpt/small.json --out '%s/r' --quiet", scratch);
    assert_int_equal(scratch_trackdem(args), 0);
    assert_int_equal(shf("rm -rf '%s/keep' && cp -r '%s/r' '%s/keep'", scratch, scratch, scratch), 0);
}

/* the resume of folder r is refused with exit 2 and text, and nothing in r changed */
static void assert_refused(const char *extra, const char *text)
{
    char args[1024];
    snprintf(args, sizeof args, "run --resume '%s/r' %s --quiet", scratch, extra);
    assert_int_equal(scratch_trackdem(args), 2);
    assert_stderr_has(text);
    const char *files[] = {"series.csv", "summary.json", "checkpoint.prev.tdc"};
    for (int k = 0; k < TD_COUNT(files); ++k) {
        char x[64], y[64];
        snprintf(x, sizeof x, "r/%s", files[k]);
        snprintf(y, sizeof y, "keep/%s", files[k]);
        assert_same_file(x, y);
    }
}

static uint8_t *checkpoint_bytes(size_t *size)
{
    uint8_t *d = slurp("r/checkpoint.tdc", size);
    assert_non_null(d);
    assert_true(*size > TD_CHECKPOINT_HEADER_SIZE + 64);
    return d;
}

static void test_resume_refuses_another_case(void **state)
{
    (void)state;
    small_run();
    assert_refused("tests/ckpt/small.json --set duration=\"60 ms\"", "written for another case");
    assert_same_file("r/checkpoint.tdc", "keep/checkpoint.tdc");
}

static void test_resume_refuses_another_build(void **state)
{
    (void)state;
    small_run();
    size_t n = 0;
    uint8_t *d = checkpoint_bytes(&n);
    memset(d + 16, 0, TD_CHECKPOINT_BUILD_MAX);
    memcpy(d + 16, "gcc-0.0-other-build", 19);
    uint64_t h = bed_fnv1a(TD_FNV1A_INIT, d, 120);  /* a valid header of another build */
    memcpy(d + 120, &h, 8);
    spit("r/checkpoint.tdc", d, n);
    assert_refused("", "written by another build");
    free(d);
}

static void test_resume_refuses_a_truncated_checkpoint(void **state)
{
    (void)state;
    small_run();
    size_t n = 0;
    uint8_t *d = checkpoint_bytes(&n);
    spit("r/checkpoint.tdc", d, n / 2);
    assert_refused("", "truncated");
    spit("r/checkpoint.tdc", d, 40);
    assert_refused("", "truncated");
    free(d);
}

static void test_resume_refuses_a_flipped_byte(void **state)
{
    (void)state;
    small_run();
    size_t n = 0;
    uint8_t *d = checkpoint_bytes(&n);
    d[n / 2] ^= 0x10;  /* in the payload */
    spit("r/checkpoint.tdc", d, n);
    assert_refused("", "corrupt: its checksum does not match");
    d[n / 2] ^= 0x10;
    d[90] ^= 0x01;     /* the step, in the header */
    spit("r/checkpoint.tdc", d, n);
    assert_refused("", "corrupt: its header's checksum");
    d[90] ^= 0x01;
    spit("r/checkpoint.tdc", d, n);
    /* the unchanged one is accepted: the refusals above were the bytes' fault */
    char args[1024];
    snprintf(args, sizeof args, "run --resume '%s/r' --quiet", scratch);
    assert_int_equal(scratch_trackdem(args), 0);
    assert_same_file("r/series.csv", "keep/series.csv");
    free(d);
}

static void test_resume_without_checkpoint_is_bad_input(void **state)
{
    (void)state;
    char args[1024];
    assert_int_equal(shf("mkdir -p '%s/empty'", scratch), 0);
    snprintf(args, sizeof args, "run --resume '%s/empty' --quiet", scratch);
    assert_int_equal(scratch_trackdem(args), 2);
    assert_stderr_has("no checkpoint.tdc in it");
    assert_int_equal(scratch_trackdem("run tests/ckpt/small.json --set output.checkpoint_interval=\"1e-9 s\" --quiet"), 2);
    assert_stderr_has("checkpoint_interval");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_resume_vehicle_is_bit_identical),
        cmocka_unit_test(test_resume_vehicle_with_error_control_is_bit_identical),
        cmocka_unit_test(test_resume_dem_is_bit_identical),
        cmocka_unit_test(test_resume_soil_with_ruts_is_bit_identical),
        cmocka_unit_test(test_resume_across_a_pattern_shrink_is_bit_identical),
        cmocka_unit_test(test_resume_with_islands_is_bit_identical),
        cmocka_unit_test(test_resume_explicit_with_overrides_is_bit_identical),
        cmocka_unit_test(test_resume_refuses_another_case),
        cmocka_unit_test(test_resume_refuses_another_build),
        cmocka_unit_test(test_resume_refuses_a_truncated_checkpoint),
        cmocka_unit_test(test_resume_refuses_a_flipped_byte),
        cmocka_unit_test(test_resume_without_checkpoint_is_bad_input),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}

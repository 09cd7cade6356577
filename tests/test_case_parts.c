/* tests/test_case_parts.c: cases built from parts ("include", src/io/case_parts.c).
 *
 * The merge rules (objects by key, arrays of named objects by name, anything else replaced, the
 * including file last), the order of several parts, nested parts and paths relative to the file
 * that names them, --set on the merged case, summary.json's params as the merged case, and that
 * every reference row loads to what the case it replaced said. Refusals (missing part, cycles,
 * errors named in the part) are in the bad-input corpus, tests/bad/part_*.json.
 */
#include "test_util.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "core/core.h"
#include "io/case.h"

static char tmpdir[256];

static void write_file(const char *rel, const char *text)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", tmpdir, rel);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static td_status load(const char *rel, const char *const *sets, int set_count, td_case *c, td_error *err)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", tmpdir, rel);
    td_status st = case_load(path, sets, set_count, c, err);
    if (st != TD_OK) print_error("%s\n", err->msg);
    return st;
}

static int setup(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/td_test_parts_XXXXXX");
    if (!mkdtemp(tmpdir)) return -1;
    char sub[300];
    snprintf(sub, sizeof sub, "%s/parts", tmpdir);
    if (mkdir(sub, 0700) != 0) return -1;
    write_file("parts/world.json",
               "{\"why\": \"the part's own why, replaced by the row's\", \"dt\": 1e-5, \"duration\": 0.1,\n"
               " \"gravity\": [0, 0, -9.81],\n"
               " \"materials\": {\"steel\": {\"density\": 7850, \"youngs_modulus\": 2e11, \"poisson\": 0.3},\n"
               "               \"rubber\": {\"density\": 1100, \"youngs_modulus\": 6e6, \"poisson\": 0.45}},\n"
               " \"bodies\": [{\"name\": \"a\", \"type\": \"fixed\"}, {\"name\": \"b\", \"type\": \"fixed\", \"position\": [1, 0, 0]}],\n"
               " \"sensors\": [{\"name\": \"za\", \"type\": \"body_position\", \"body\": \"a\"},\n"
               "             {\"name\": \"zb\", \"type\": \"body_position\", \"body\": \"b\", \"window\": [0, 0.05]}]}\n");
    write_file("row.json",
               "{\"why\": \"a row\", \"include\": \"parts/world.json\", \"duration\": 0.2,\n"
               " \"gravity\": [0, 0, -1],\n"
               " \"materials\": {\"steel\": {\"density\": 7000}},\n"
               " \"bodies\": [{\"name\": \"b\", \"position\": [2, 0, 0]}, {\"name\": \"c\", \"type\": \"fixed\"}],\n"
               " \"sensors\": [{\"name\": \"zb\", \"window\": [0.1, 0.2]}]}\n");
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[400];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

/* Rules 2-4 of src/io/case_parts.c on one row, and params as the merged case in the part's order. */
static void test_parts_merge_rules(void **state)
{
    (void)state;
    td_case c;
    td_error err = {0};
    assert_int_equal(load("row.json", NULL, 0, &c, &err), TD_OK);
    assert_close(c.duration, 0.2, 0, 0);                  /* a number: the row's */
    assert_close(c.world.gravity.z, -1.0, 0, 0);          /* an array of numbers: replaced whole */
    assert_close(c.world.dt, 1e-5, 0, 0);                 /* the part's */
    assert_int_equal(c.material_count, 2);                /* objects merged by key, the part's order */
    assert_string_equal(c.materials[0].name, "steel");
    assert_close(c.materials[0].m.density, 7000.0, 0, 0);
    assert_close(c.materials[0].m.poisson, 0.3, 0, 0);
    assert_int_equal(c.body_count, 3);                    /* named entries merged by name, new ones after */
    assert_string_equal(c.bodies[0].body.name, "a");
    assert_string_equal(c.bodies[1].body.name, "b");
    assert_close(c.bodies[1].body.position.x, 2.0, 0, 0);
    assert_int_equal(c.bodies[1].body.kind, TD_BODY_FIXED);
    assert_string_equal(c.bodies[2].body.name, "c");
    assert_int_equal(c.sensor_count, 2);
    assert_close(c.sensors[1].window_t0, 0.1, 0, 0);
    assert_string_equal(c.params_json,
                        "{\"why\":\"a row\",\"dt\":1e-05,\"duration\":0.2,\"gravity\":[0,0,-1],"
                        "\"materials\":{\"steel\":{\"density\":7000,\"youngs_modulus\":200000000000,\"poisson\":0.3},"
                        "\"rubber\":{\"density\":1100,\"youngs_modulus\":6000000,\"poisson\":0.45}},"
                        "\"bodies\":[{\"name\":\"a\",\"type\":\"fixed\"},{\"name\":\"b\",\"type\":\"fixed\",\"position\":[2,0,0]},"
                        "{\"name\":\"c\",\"type\":\"fixed\"}],"
                        "\"sensors\":[{\"name\":\"za\",\"type\":\"body_position\",\"body\":\"a\"},"
                        "{\"name\":\"zb\",\"type\":\"body_position\",\"body\":\"b\",\"window\":[0.1,0.2]}]}");
    case_free(&c);
}

/* --set applies to the merged case: to a value from the part, and a new key is checked as usual. */
static void test_parts_overrides_apply_to_merged_case(void **state)
{
    (void)state;
    td_case c;
    td_error err = {0};
    const char *sets[] = {"bodies[0].position=[0,0,5]", "materials.rubber.density=900", "bodies[2].name=\"d\""};
    assert_int_equal(load("row.json", sets, 3, &c, &err), TD_OK);
    assert_close(c.bodies[0].body.position.z, 5.0, 0, 0);
    assert_close(c.materials[1].m.density, 900.0, 0, 0);
    assert_string_equal(c.bodies[2].body.name, "d");
    case_free(&c);
    const char *typo[] = {"materials.rubber.densty=900"};
    char path[512];
    snprintf(path, sizeof path, "%s/row.json", tmpdir);
    assert_int_equal(case_load(path, typo, 1, &c, &err), TD_ERR_INPUT);
    /* a key written by --set is the case's, even inside an object that a part made */
    assert_non_null(strstr(err.msg, "row.json: materials.rubber: unknown key 'densty' (did you mean 'density'?)"));
    assert_null(strstr(err.msg, "included by"));
}

/* Several parts in order (a later one wins), parts of parts relative to their own folder, the same
   part reached twice (merged once, where first reached: not a cycle, and the second time does not
   undo what came between), and an empty array that replaces a named one. */
static void test_parts_order_nesting_and_empty_array(void **state)
{
    (void)state;
    write_file("parts/slow.json", "{\"include\": \"world.json\", \"duration\": 0.3}\n");
    write_file("parts/fast.json", "{\"include\": \"world.json\", \"duration\": 0.4, \"dt\": 2e-5}\n");
    write_file("order.json", "{\"include\": [\"parts/fast.json\", \"parts/slow.json\"], \"sensors\": []}\n");
    td_case c;
    td_error err = {0};
    assert_int_equal(load("order.json", NULL, 0, &c, &err), TD_OK);
    assert_close(c.duration, 0.3, 0, 0);    /* slow.json after fast.json */
    assert_close(c.world.dt, 2e-5, 0, 0);   /* fast.json's: slow.json's world.json is not merged again */
    assert_int_equal(c.sensor_count, 0);
    assert_int_equal(c.body_count, 2);
    case_free(&c);
}

/* A mesh file named in a part is found beside the part. */
static void test_parts_mesh_relative_to_part(void **state)
{
    (void)state;
    write_file("parts/tet.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
    write_file("parts/mesh.json", "{\"meshes\": {\"tet\": {\"file\": \"tet.obj\"}}}\n");
    write_file("mesh_row.json", "{\"include\": [\"parts/world.json\", \"parts/mesh.json\"]}\n");
    td_case c;
    td_error err = {0};
    assert_int_equal(load("mesh_row.json", NULL, 0, &c, &err), TD_OK);
    assert_int_equal(c.mesh_count, 1);
    assert_int_equal(c.meshes[0].vertex_count, 4);
    case_free(&c);
}

/* Every reference row loads from its parts; its name is its own and nothing of the template's why
   is left in what it runs. (tests/same_bits.sh shows the rows run as the cases they replaced.) */
static void test_parts_reference_rows_load(void **state)
{
    (void)state;
    const char *rows[] = {"cases/weeder_exciter_g1.json", "cases/weeder_exciter_g5.json", "cases/weeder_exciter_g9.json",
                          "cases/harvester_v02.json", "cases/harvester_v10.json", "cases/harvester_v20.json"};
    for (int i = 0; i < (int)(sizeof rows / sizeof rows[0]); ++i) {
        td_case c;
        td_error err = {0};
        td_status st = case_load(rows[i], NULL, 0, &c, &err);
        if (st != TD_OK) print_error("%s\n", err.msg);
        assert_int_equal(st, TD_OK);
        const char *base = strrchr(rows[i], '/') + 1;
        assert_int_equal(strncmp(c.name, base, strlen(c.name)), 0);
        assert_null(strstr(c.params_json, "\"include\""));
        assert_null(strstr(c.params_json, "part:"));
        assert_true(c.sensor_count >= 3);
        case_free(&c);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parts_merge_rules),
        cmocka_unit_test(test_parts_overrides_apply_to_merged_case),
        cmocka_unit_test(test_parts_order_nesting_and_empty_array),
        cmocka_unit_test(test_parts_mesh_relative_to_part),
        cmocka_unit_test(test_parts_reference_rows_load),
    };
    return cmocka_run_group_tests_name("case_parts", tests, setup, teardown);
}

/* tests/test_mesh.c: the STL/OBJ readers on good files and on the bad-mesh corpus.
 *
 * The good files (meshes/box_123_*, written by meshes/make_test_meshes.py) are one box of
 * 1 x 2 x 3 m centred at (0.1, 0.2, 0.3): 8 corners, 12 triangles, volume 6 m^3. Every bad file
 * in tests/bad/meshes/ must give TD_ERR_INPUT with a message naming the file and the problem
 * (ASan checks, via `make asan`, that nothing reads past the end). Paths are relative to the
 * repository root, where `make test` runs the suite.
 */
#include "test_util.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "mb/mesh.h"

/* Signed volume by the divergence theorem: 6 m^3 when all triangles face outwards. */
static double mesh_signed_volume(const td_mesh *m)
{
    double v = 0.0;
    for (int t = 0; t < m->triangle_count; ++t) {
        td_vec3 a = m->vertices[m->triangles[3 * t]], b = m->vertices[m->triangles[3 * t + 1]],
                c = m->vertices[m->triangles[3 * t + 2]];
        v += v3_dot(a, v3_cross(b, c)) / 6.0;
    }
    return v;
}

static void check_box(const td_mesh *m, double scale, double tol)
{
    assert_int_equal(m->triangle_count, 12);
    td_vec3 lo = m->vertices[0], hi = m->vertices[0];
    for (int i = 0; i < m->vertex_count; ++i) {
        lo = v3_min(lo, m->vertices[i]);
        hi = v3_max(hi, m->vertices[i]);
    }
    for (int i = 0; i < 3 * m->triangle_count; ++i) {
        assert_true(m->triangles[i] >= 0);
        assert_true(m->triangles[i] < m->vertex_count);
    }
    assert_close(lo.x, -0.4 * scale, 0, tol);
    assert_close(lo.y, -0.8 * scale, 0, tol);
    assert_close(lo.z, -1.2 * scale, 0, tol);
    assert_close(hi.x, 0.6 * scale, 0, tol);
    assert_close(hi.y, 1.2 * scale, 0, tol);
    assert_close(hi.z, 1.8 * scale, 0, tol);
    assert_close(mesh_signed_volume(m), 6.0 * scale * scale * scale, 1e-6, 0);
}

static void test_binary_stl_with_solid_header_is_binary_and_welded(void **state)
{
    (void)state;
    td_mesh m;
    td_error err = {0};
    /* its header starts with "solid", but the size matches 84 + 50*12 */
    assert_int_equal(mesh_read("meshes/box_123_binary.stl", 1.0, &m, &err), TD_OK);
    assert_int_equal(m.vertex_count, 8);  /* 36 corners welded into the box's 8 */
    check_box(&m, 1.0, 1e-7);             /* float32 storage: ~1e-7 relative */
    mesh_free(&m);
}

static void test_ascii_stl_scaled(void **state)
{
    (void)state;
    td_mesh m;
    td_error err = {0};
    assert_int_equal(mesh_read("meshes/box_123_ascii.stl", 0.001, &m, &err), TD_OK);
    assert_int_equal(m.vertex_count, 8);
    check_box(&m, 0.001, 1e-15);
    mesh_free(&m);
}

static void test_obj_quads_mixed_and_negative_indices(void **state)
{
    (void)state;
    td_mesh m;
    td_error err = {0};
    assert_int_equal(mesh_read("meshes/box_123.obj", 1.0, &m, &err), TD_OK);
    assert_int_equal(m.vertex_count, 8);
    check_box(&m, 1.0, 1e-15);
    mesh_free(&m);
}

/* Writes text into a fresh temporary file with the given suffix; returns its path (static). */
static const char *write_temp(const char *suffix, const char *text)
{
    static char path[64];
    snprintf(path, sizeof path, "/tmp/td_mesh_XXXXXX%s", suffix);
    int fd = mkstemps(path, (int)strlen(suffix));
    assert_true(fd >= 0);
    size_t n = strlen(text);
    assert_int_equal(write(fd, text, n), (ssize_t)n);
    close(fd);
    return path;
}

static void test_obj_pentagon_is_fan_triangulated(void **state)
{
    (void)state;
    const char *p = write_temp(".OBJ", "v 0 0 0\nv 1 0 0\nv 1.5 1 0\nv 0.5 2 0\nv -0.5 1 0\n"
                                       "f 1 2 3 4 5 # a comment\n");
    td_mesh m;
    td_error err = {0};
    assert_int_equal(mesh_read(p, 1.0, &m, &err), TD_OK);
    unlink(p);
    assert_int_equal(m.triangle_count, 3);
    int32_t want[9] = {0, 1, 2, 0, 2, 3, 0, 3, 4};
    for (int i = 0; i < 9; ++i) assert_int_equal(m.triangles[i], want[i]);
    mesh_free(&m);
}

static void test_ascii_stl_crlf_and_degenerate_triangle(void **state)
{
    (void)state;
    /* Windows line ends are whitespace; the second facet collapses after welding and is dropped */
    const char *p = write_temp(".stl", "solid t\r\n facet normal 0 0 1\r\n  outer loop\r\n"
                                       "   vertex 0 0 0\r\n   vertex 1 0 0\r\n   vertex 0 1 0\r\n"
                                       "  endloop\r\n endfacet\r\n facet normal 0 0 1\r\n outer loop\r\n"
                                       " vertex 0 0 0\r\n vertex 1 0 0\r\n vertex 0 0 0\r\n"
                                       " endloop\r\n endfacet\r\nendsolid t\r\n");
    td_mesh m;
    td_error err = {0};
    assert_int_equal(mesh_read(p, 1.0, &m, &err), TD_OK);
    unlink(p);
    assert_int_equal(m.triangle_count, 1);
    assert_int_equal(m.vertex_count, 3);
    mesh_free(&m);
}

typedef struct bad_mesh {
    const char *file;
    const char *problem;  /* a phrase the message must contain */
} bad_mesh;

static void test_bad_meshes_are_refused_with_file_and_problem(void **state)
{
    (void)state;
    static const bad_mesh bad[] = {
        {"truncated.stl", "12 triangles (684 bytes) but the file has 454 bytes"},
        {"lying_count.stl", "20 triangles (1084 bytes) but the file has 684 bytes"},
        {"short.stl", "not an STL file"},
        {"nan_vertex.stl", "triangle 1: vertex 1 is not finite"},
        {"bad_keyword.stl", "line 4: ASCII STL: expected 'vertex', got 'vertx'"},
        {"bad_number.stl", "line 6: ASCII STL: vertex: expected 3 finite numbers, got '0.6q'"},
        {"ends_early.stl", "ASCII STL ends early: expected 'endloop'"},
        {"trailing_garbage.stl", "unexpected text after 'endsolid'"},
        {"obj_out_of_range.obj", "line 4: OBJ face: vertex index 4 out of range (3 vertices"},
        {"obj_negative_out_of_range.obj", "vertex index -4 out of range"},
        {"obj_zero_index.obj", "vertex index 0 out of range"},
        {"obj_bad_number.obj", "line 2: OBJ vertex: expected 3 finite numbers, got 'zero'"},
        {"obj_two_corners.obj", "expected at least 3 vertices, got 2"},
        {"obj_unknown.obj", "line 4: OBJ: unsupported directive 'foo'"},
        {"does_not_exist.stl", "cannot open mesh file"},
    };
    for (int i = 0; i < TD_COUNT(bad); ++i) {
        char path[256];
        snprintf(path, sizeof path, "tests/bad/meshes/%s", bad[i].file);
        td_mesh m = {.vertex_count = -7};  /* must stay untouched */
        td_error err = {0};
        td_status st = mesh_read(path, 1.0, &m, &err);
        if (st != TD_ERR_INPUT || !strstr(err.msg, path) || !strstr(err.msg, bad[i].problem))
            fail_msg("%s: status %d, message '%s', expected it to contain '%s'", path, (int)st, err.msg,
                     bad[i].problem);
        assert_int_equal(m.vertex_count, -7);
        assert_null(m.vertices);
    }
}

static void test_bad_scale_refused(void **state)
{
    (void)state;
    td_mesh m;
    td_error err = {0};
    assert_int_equal(mesh_read("meshes/box_123.obj", -1.0, &m, &err), TD_ERR_INPUT);
    assert_non_null(strstr(err.msg, "expected a positive number"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_binary_stl_with_solid_header_is_binary_and_welded),
        cmocka_unit_test(test_ascii_stl_scaled),
        cmocka_unit_test(test_obj_quads_mixed_and_negative_indices),
        cmocka_unit_test(test_obj_pentagon_is_fan_triangulated),
        cmocka_unit_test(test_ascii_stl_crlf_and_degenerate_triangle),
        cmocka_unit_test(test_bad_meshes_are_refused_with_file_and_problem),
        cmocka_unit_test(test_bad_scale_refused),
    };
    return cmocka_run_group_tests_name("mesh", tests, NULL, NULL);
}

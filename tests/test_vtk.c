/* tests/test_vtk.c: VTU particle and mesh files read back (raw appended blocks decoded by offset,
 * ASCII values parsed) and the .pvd collection. */
#include "test_util.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "dem/particles.h"
#include "io/vtk.h"

static char dir[256];

static int setup(void **s)
{
    (void)s;
    snprintf(dir, sizeof dir, "/tmp/td_test_vtk_%d", (int)getpid());
    char cmd[300];
    snprintf(cmd, sizeof cmd, "mkdir -p %s", dir);
    return system(cmd);
}
static int teardown(void **s)
{
    (void)s;
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    return system(cmd);
}

static char *slurp(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    *n = (size_t)ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc(*n + 1);
    assert_int_equal(fread(b, 1, *n, f), *n);
    b[*n] = 0;
    fclose(f);
    return b;
}

/* The raw bytes of the appended array called name: its 8-byte length, then the data. */
static const unsigned char *raw_array(const char *file, const char *name, uint64_t *bytes)
{
    char key[128];
    snprintf(key, sizeof key, "Name=\"%s\"", name);
    const char *a = strstr(file, key);
    assert_non_null(a);
    const char *o = strstr(a, "offset=\"");
    assert_non_null(o);
    unsigned long long off = strtoull(o + 8, NULL, 10);
    const char *base = strstr(file, "<AppendedData encoding=\"raw\">");
    assert_non_null(base);
    base = strchr(base, '_') + 1;
    memcpy(bytes, base + off, 8);
    return (const unsigned char *)base + off + 8;
}

/* The ASCII values of the array called name, as doubles. */
static int ascii_array(const char *file, const char *name, double *out, int max)
{
    char key[128];
    snprintf(key, sizeof key, "Name=\"%s\"", name);
    const char *a = strstr(file, key);
    assert_non_null(a);
    a = strchr(a, '>') + 1;
    const char *end = strstr(a, "</DataArray>");
    int n = 0;
    char *next;
    while (a < end && n < max) {
        double v = strtod(a, &next);
        if (next == a) break;
        out[n++] = v;
        a = next;
    }
    return n;
}

static const double px[3] = {0.1, 0.2, 0.3}, py[3] = {-1, -2, -3}, pz[3] = {5e-3, 6e-3, 7e-3};
static const double radius[3] = {0.0025, 0.003, 0.0035};
static const td_vec3 vel[3] = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9.5}};
static const td_vec3 frc[3] = {{-1, 0, 0}, {0, -1, 0}, {0, 0, 1e-7}};
static const int32_t tags[3] = {17, 4, 99};

static td_vtk_particles three(void)
{
    td_vtk_particles p = {.count = 3, .position = vtk_vec_soa(px, py, pz), .radius = radius,
                          .velocity = vtk_vec_aos(vel), .force = vtk_vec_aos(frc), .tag = tags};
    return p;
}

static void test_vtk_particles_raw_decodes_exactly(void **s)
{
    (void)s;
    char path[300];
    snprintf(path, sizeof path, "%s/p.vtu", dir);
    td_error err = {0};
    td_vtk_particles p = three();
    assert_int_equal(vtk_write_particles(path, &p, TD_VTK_RAW, &err), TD_OK);
    size_t n;
    char *f = slurp(path, &n);
    assert_non_null(strstr(f, "NumberOfPoints=\"3\" NumberOfCells=\"3\""));
    assert_non_null(strstr(f, "header_type=\"UInt64\""));
    uint64_t bytes;
    const unsigned char *d = raw_array(f, "radius", &bytes);
    assert_int_equal(bytes, 3 * 8);
    assert_memory_equal(d, radius, 24);
    d = raw_array(f, "velocity", &bytes);
    assert_int_equal(bytes, 9 * 8);
    assert_memory_equal(d, vel, 72);
    d = raw_array(f, "force", &bytes);
    assert_memory_equal(d, frc, 72);
    d = raw_array(f, "tag", &bytes);
    assert_int_equal(bytes, 12);
    assert_memory_equal(d, tags, 12);
    d = raw_array(f, "Points", &bytes);
    double xyz[9];
    memcpy(xyz, d, 72);
    for (int i = 0; i < 3; ++i) {
        assert_true(xyz[3 * i] == px[i] && xyz[3 * i + 1] == py[i] && xyz[3 * i + 2] == pz[i]);
    }
    assert_int_equal(strncmp(f + n - 11, "</VTKFile>\n", 11), 0);
    free(f);
    assert_int_equal(access(strcat(path, ".tmp"), F_OK), -1); /* no temporary left behind */
}

static void test_vtk_particles_ascii_round_trips(void **s)
{
    (void)s;
    char path[300];
    snprintf(path, sizeof path, "%s/p_ascii.vtu", dir);
    td_error err = {0};
    td_vtk_particles p = three();
    assert_int_equal(vtk_write_particles(path, &p, TD_VTK_ASCII, &err), TD_OK);
    size_t n;
    char *f = slurp(path, &n);
    double v[16];
    assert_int_equal(ascii_array(f, "radius", v, 16), 3);
    for (int i = 0; i < 3; ++i) assert_true(v[i] == radius[i]); /* %.17g round-trips exactly */
    assert_int_equal(ascii_array(f, "velocity", v, 16), 9);
    assert_true(v[8] == 9.5);
    assert_int_equal(ascii_array(f, "connectivity", v, 16), 3);
    assert_int_equal(ascii_array(f, "types", v, 16), 3);
    assert_true(v[0] == 1.0); /* VTK_VERTEX */
    assert_null(strstr(f, "AppendedData"));
    free(f);
}

static void test_vtk_mesh_at_pose(void **s)
{
    (void)s;
    /* a unit square of two triangles, turned 90 deg about z and moved by (1, 2, 3) */
    td_vec3 verts[4] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    int32_t tris[6] = {0, 1, 2, 0, 2, 3};
    td_mesh m = {4, verts, 2, tris};
    td_vtk_mesh_part parts[2] = {
        {&m, pose(v3(1, 2, 3), quat_from_axis_angle(v3(0, 0, 1), 0.5 * TD_PI)), 7},
        {&m, pose_identity(), 8},
    };
    char path[300];
    snprintf(path, sizeof path, "%s/m.vtu", dir);
    td_error err = {0};
    assert_int_equal(vtk_write_meshes(path, parts, 2, TD_VTK_ASCII, &err), TD_OK);
    size_t n;
    char *f = slurp(path, &n);
    assert_non_null(strstr(f, "NumberOfPoints=\"8\" NumberOfCells=\"4\""));
    double v[32];
    assert_int_equal(ascii_array(f, "Points", v, 32), 24);
    /* vertex (1,0,0) of the first part -> (1,2,3) + (0,1,0) */
    assert_close(v[3], 1.0, 0, 1e-15);
    assert_close(v[4], 3.0, 0, 1e-15);
    assert_close(v[5], 3.0, 0, 1e-15);
    assert_close(v[12 + 6], 1.0, 0, 0); /* second part untouched: vertex 2 = (1,1,0) */
    assert_int_equal(ascii_array(f, "connectivity", v, 32), 12);
    assert_true(v[6] == 4 && v[7] == 5 && v[8] == 6); /* second part's indices are shifted by 4 */
    assert_int_equal(ascii_array(f, "body", v, 32), 4);
    assert_true(v[0] == 7 && v[3] == 8);
    assert_int_equal(ascii_array(f, "types", v, 32), 4);
    assert_true(v[0] == 5); /* VTK_TRIANGLE */
    free(f);
}

static void test_vtk_pvd_always_complete(void **s)
{
    (void)s;
    char path[300];
    snprintf(path, sizeof path, "%s/run.pvd", dir);
    td_error err = {0};
    td_pvd *pvd = vtk_pvd_open(path, &err);
    assert_non_null(pvd);
    size_t n;
    char *f = slurp(path, &n);
    assert_non_null(strstr(f, "</VTKFile>"));
    assert_null(strstr(f, "<DataSet"));
    free(f);
    assert_int_equal(vtk_pvd_add(pvd, 0.001, 0, "vtk/particles_000001.vtu", &err), TD_OK);
    assert_int_equal(vtk_pvd_add(pvd, 0.002, 0, "vtk/particles_000002.vtu", &err), TD_OK);
    f = slurp(path, &n);
    assert_non_null(strstr(f, "timestep=\"0.001\" group=\"\" part=\"0\" file=\"vtk/particles_000001.vtu\""));
    assert_non_null(strstr(f, "timestep=\"0.002\""));
    assert_non_null(strstr(f, "</Collection>\n</VTKFile>\n"));
    free(f);
    vtk_pvd_close(pvd);
}

static void test_vtk_unwritable_path_is_an_error(void **s)
{
    (void)s;
    td_error err = {0};
    td_vtk_particles p = three();
    assert_int_equal(vtk_write_particles("/nonexistent_dir/x.vtu", &p, TD_VTK_RAW, &err), TD_ERR_RUNTIME);
    assert_non_null(strstr(err.msg, "/nonexistent_dir/x.vtu: cannot write VTK file"));
}

static void test_vtk_dem_system(void **s)
{
    (void)s;
    td_particles_spec spec = td_particles_spec_default();
    td_particles *ps = particles_create(&spec);
    td_material m = {2500.0, 5e6, 0.3};
    int mat = particles_add_material(ps, &m);
    td_error err = {0};
    for (int i = 0; i < 3; ++i) {
        td_particle_spec p = {.position = v3(0.01 * i, 0, 0.1), .velocity = v3(0, 0, -1.0 - i), .radius = radius[i],
                              .material = mat};
        particles_add(ps, &p, &err);
    }
    char path[300];
    snprintf(path, sizeof path, "%s/dem.vtu", dir);
    assert_int_equal(vtk_write_dem(path, ps, TD_VTK_ASCII, &err), TD_OK);
    size_t n;
    char *f = slurp(path, &n);
    double v[16];
    assert_int_equal(ascii_array(f, "radius", v, 16), 3);
    for (int i = 0; i < 3; ++i) assert_true(v[i] == radius[i]);
    assert_int_equal(ascii_array(f, "velocity", v, 16), 9);
    assert_true(v[2] == -1.0 && v[8] == -3.0);
    assert_int_equal(ascii_array(f, "tag", v, 16), 3);
    assert_int_equal(ascii_array(f, "angular_velocity", v, 16), 9);
    free(f);
    particles_destroy(ps);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_vtk_particles_raw_decodes_exactly),
        cmocka_unit_test(test_vtk_particles_ascii_round_trips),
        cmocka_unit_test(test_vtk_mesh_at_pose),
        cmocka_unit_test(test_vtk_pvd_always_complete),
        cmocka_unit_test(test_vtk_unwritable_path_is_an_error),
        cmocka_unit_test(test_vtk_dem_system),
    };
    return cmocka_run_group_tests_name("vtk", tests, setup, teardown);
}

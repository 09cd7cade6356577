/* tests/test_dem_mesh.c: triangle bins of mesh walls (src/dem/dem_mesh.h) against the full triangle
 * loop, one contact per mesh feature with the bins on, thread independence, and bins that follow
 * the largest radius. */
#include "test_util.h"

#include <string.h>

#include "dem/dem.h"
#include "dem/dem_mesh.h"
#include "dem/particles.h"
#include "dem/particles_internal.h" /* tests read the layout (STYLE 3) */
#include "quat.h"

static const td_material soil = {2500.0, 5e6, 0.3};

static td_particles *make_system(int threads)
{
    td_particles_spec s = td_particles_spec_default();
    s.lo = v3(-0.1, -0.1, -0.1);
    s.hi = v3(0.1, 0.1, 0.1);
    s.gravity = v3(0, 0, -9.81);
    s.threads = threads;
    td_particles *ps = particles_create(&s);
    int m = particles_add_material(ps, &soil);
    td_error err = {0};
    td_dem_pair_spec pair = {.restitution = 0.5, .friction = 0.5};
    assert_int_equal(particles_set_pair(ps, m, m, &pair, &err), TD_OK);
    return ps;
}

/* A bumpy height field of n x n quads (2 n^2 triangles) over [-L, L]^2 in the mesh frame. */
enum { FIELD_N = 12 };
typedef struct field {
    td_vec3 v[(FIELD_N + 1) * (FIELD_N + 1)];
    int32_t t[6 * FIELD_N * FIELD_N];
    td_mesh mesh;
} field;

static void make_field(field *f, double L, uint64_t seed)
{
    td_rng rng = td_rng_seed(seed);
    int n = FIELD_N;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i)
            f->v[j * (n + 1) + i] = v3(-L + 2 * L * i / n, -L + 2 * L * j / n, td_rng_uniform(&rng, -2e-3, 2e-3));
    int k = 0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            int32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
            int32_t q[6] = {a, b, c, a, c, d};
            memcpy(f->t + k, q, sizeof q);
            k += 6;
        }
    f->mesh = (td_mesh){.vertex_count = (n + 1) * (n + 1), .vertices = f->v, .triangle_count = 2 * n * n,
                        .triangles = f->t};
}

/* The field at a tilted, shifted pose, with random spheres in a slab around it (some reach the
   surface, some overlap it, some are beyond reach or outside the mesh's extent). */
static td_particles *make_field_case(const field *f, int threads, bool bins, td_quat *q0)
{
    td_particles *ps = make_system(threads);
    td_error err = {0};
    *q0 = quat_from_axis_angle(v3_normalize(v3(1, 2, 0.5)), 0.4);
    int w = dem_add_mesh(ps, &f->mesh, v3(0.01, -0.02, 0.0), *q0, 0, &err);
    assert_int_equal(w, 0);
    td_rng rng = td_rng_seed(42);
    for (int i = 0; i < 300; ++i) {
        td_vec3 local = v3(td_rng_uniform(&rng, -0.035, 0.035), td_rng_uniform(&rng, -0.035, 0.035),
                           td_rng_uniform(&rng, -0.005, 0.006));
        td_vec3 x = v3_add(v3(0.01, -0.02, 0.0), quat_rotate(*q0, local));
        td_particle_spec p = {.position = x, .velocity = v3(td_rng_uniform(&rng, -0.2, 0.2), td_rng_uniform(&rng, -0.2, 0.2), 0),
                              .angular_velocity = v3(0, td_rng_uniform(&rng, -20, 20), 0),
                              .radius = td_rng_uniform(&rng, 2e-3, 2.5e-3), .material = 0};
        assert_true(particles_add(ps, &p, &err) >= 0);
    }
    dem_mesh_set_binning(ps, w, bins);
    return ps;
}

/* The wall turns slowly about a fixed axis and slides, as a wall on a body does. */
static void move_field(td_particles *ps, td_quat q0, int step)
{
    double t = step * ps->spec.dt, w = 3.0;
    td_vec3 v = v3(0.05, 0.02, -0.01), axis = v3(0, 0, 1);
    td_vec3 o = v3_add(v3(0.01, -0.02, 0.0), v3_scale(v, t));
    dem_set_wall_pose(ps, 0, o, quat_mul(quat_from_axis_angle(axis, w * t), q0));
    dem_set_wall_motion(ps, 0, o, v, v3_scale(axis, w));
}

static void assert_same_state(const td_particles *a, const td_particles *b)
{
    assert_int_equal(particles_count(a), particles_count(b));
    for (int32_t tag = 0; tag < particles_count(a); ++tag) {
        td_particle_state sa, sb;
        assert_true(particles_get(a, tag, &sa));
        assert_true(particles_get(b, tag, &sb));
        /* field by field: the struct's padding is not part of the state */
        assert_memory_equal(&sa.position, &sb.position, sizeof sa.position);
        assert_memory_equal(&sa.velocity, &sb.velocity, sizeof sa.velocity);
        assert_memory_equal(&sa.angular_velocity, &sb.angular_velocity, sizeof sa.angular_velocity);
        assert_memory_equal(&sa.force, &sb.force, sizeof sa.force);
        assert_memory_equal(&sa.torque, &sb.torque, sizeof sa.torque);
    }
}

/* Step s of the moving field, for two systems side by side. */
static void step_both(td_particles *a, td_particles *b, td_quat q0, int s)
{
    td_error err = {0};
    move_field(a, q0, s);
    move_field(b, q0, s);
    assert_int_equal(dem_step(a, 1, &err), TD_OK);
    assert_int_equal(dem_step(b, 1, &err), TD_OK);
}

/* Bins against the full loop: the same contacts, forces and wall reactions to the bit, at every
   step of a moving, turning mesh with random spheres near it (with histories building up). */
static void test_bins_match_all_triangles(void **state)
{
    (void)state;
    static field f;
    make_field(&f, 0.03, 7);
    td_quat q0;
    td_particles *binned = make_field_case(&f, 1, true, &q0);
    td_particles *full = make_field_case(&f, 1, false, &q0);
    assert_non_null(binned->walls[0].geom.mesh_grid);
    assert_null(full->walls[0].geom.mesh_grid);
    /* the bins restrict: no cell holds more than a small part of the 288 triangles */
    const td_dem_mesh_grid *g = binned->walls[0].geom.mesh_grid;
    int most = 0, cells = g->n[0] * g->n[1] * g->n[2];
    for (int c = 0; c < cells; ++c) {
        int k = g->cell_start[c + 1] - g->cell_start[c];
        most = k > most ? k : most;
    }
    assert_true(most <= f.mesh.triangle_count / 8);
    int64_t touching = 0;
    for (int s = 0; s < 200; ++s) {
        step_both(binned, full, q0, s);
        assert_int_equal(particles_wall_contact_count(binned), particles_wall_contact_count(full));
        td_vec3 fa = dem_wall_force(binned, 0), fb = dem_wall_force(full, 0);
        td_vec3 ta = dem_wall_torque(binned, 0), tb = dem_wall_torque(full, 0);
        assert_memory_equal(&fa, &fb, sizeof fa);
        assert_memory_equal(&ta, &tb, sizeof ta);
        touching += particles_wall_contact_count(binned);
    }
    assert_true(touching > 200 * 20);  /* the comparison is not vacuous: many contacts per step */
    assert_same_state(binned, full);
    particles_destroy(binned);
    particles_destroy(full);
}

/* The binned mesh on 1 and 2 threads: every byte of the final state equal. */
static void test_bins_thread_independent(void **state)
{
    (void)state;
    static field f;
    make_field(&f, 0.03, 11);
    td_quat q0;
    td_particles *one = make_field_case(&f, 1, true, &q0);
    td_particles *two = make_field_case(&f, 2, true, &q0);
    for (int s = 0; s < 150; ++s) {
        step_both(one, two, q0, s);
    }
    td_vec3 fa = dem_wall_force(one, 0), fb = dem_wall_force(two, 0);
    assert_memory_equal(&fa, &fb, sizeof fa);
    assert_same_state(one, two);
    particles_destroy(one);
    particles_destroy(two);
}

/* A sphere resting on the shared vertex of a fan of six triangles (a flat hexagon), and on an
   edge shared by two of them: one contact carrying m g at the Hertz static overlap,
   m g = 4/3 Y* sqrt(r d) d (R* = r against a flat; Y* = E / (2 (1 - nu^2)) for equal materials).
   Counting the vertex six times would settle it at 6^(-2/3) = 0.30 of that overlap. */
static void test_sphere_on_fan_vertex_counts_once(void **state)
{
    (void)state;
    double r = 2.5e-3, g = 9.81, L = 0.01;
    td_vec3 v[7];
    int32_t t[18];
    v[0] = v3(0, 0, 0);
    for (int k = 0; k < 6; ++k) {
        v[k + 1] = v3(L * cos(k * TD_PI / 3), L * sin(k * TD_PI / 3), 0);
        t[3 * k] = 0, t[3 * k + 1] = k + 1, t[3 * k + 2] = (k + 1) % 6 + 1;
    }
    td_mesh mesh = {.vertex_count = 7, .vertices = v, .triangle_count = 6, .triangles = t};
    double m = 2500 * 4.0 / 3.0 * TD_PI * r * r * r, Y = 1.0 / (2 * (1 - 0.09) / 5e6);
    double depth = pow(3 * m * g / (4 * Y * sqrt(r)), 2.0 / 3.0);
    td_vec3 at[2] = {v3(0, 0, 0), v3(0.5 * L, 0, 0)};  /* the centre vertex, then the edge 0-1 */
    for (int k = 0; k < 2; ++k) {
        td_particles *ps = make_system(1);
        td_error err = {0};
        int w = dem_add_mesh(ps, &mesh, v3(0, 0, 0), quat_identity(), 0, &err);
        td_particle_spec p = {.position = v3(at[k].x, at[k].y, r - 0.9 * depth), .radius = r, .material = 0};
        int32_t tag = particles_add(ps, &p, &err);
        assert_int_equal(dem_step(ps, 20000, &err), TD_OK);  /* 0.2 s: settled */
        assert_non_null(ps->walls[w].geom.mesh_grid);
        td_particle_state s;
        particles_get(ps, tag, &s);
        assert_int_equal(particles_wall_contact_count(ps), 1);
        assert_close(r - s.position.z, depth, 1e-3, 0);
        assert_close(s.force.z, m * g, 1e-3, 0);
        assert_close(dem_wall_force(ps, w).z, -m * g, 1e-3, 0);
        particles_destroy(ps);
    }
}

/* Bins made for small spheres are rebuilt when a larger one is added; a centre outside the grid
   sees no triangle. */
static void test_bins_follow_the_largest_radius(void **state)
{
    (void)state;
    td_vec3 v[4] = {v3(-0.02, -0.02, 0), v3(0.02, -0.02, 0), v3(0.02, 0.02, 0), v3(-0.02, 0.02, 0)};
    int32_t t[6] = {0, 1, 2, 0, 2, 3};
    td_mesh mesh = {.vertex_count = 4, .vertices = v, .triangle_count = 2, .triangles = t};
    td_particles *ps = make_system(1);
    td_error err = {0};
    int w = dem_add_mesh(ps, &mesh, v3(0, 0, 0), quat_identity(), 0, &err);
    td_particle_spec small = {.position = v3(-0.01, 0, 0.0019), .radius = 2e-3, .material = 0};
    particles_add(ps, &small, &err);
    assert_int_equal(dem_step(ps, 1, &err), TD_OK);
    assert_close(ps->walls[w].mesh_grid.radius, 2e-3, 0, 0);
    assert_int_equal(particles_wall_contact_count(ps), 1);
    /* a big sphere overlapping the face from 9 mm above: beyond the small bins' reach */
    td_particle_spec big = {.position = v3(0.01, 0, 0.0099), .radius = 0.01, .material = 0};
    particles_add(ps, &big, &err);
    assert_int_equal(dem_step(ps, 1, &err), TD_OK);
    assert_true(ps->walls[w].mesh_grid.radius >= 0.01);
    assert_int_equal(particles_wall_contact_count(ps), 2);
    /* grid cells: a centre far outside the inflated mesh box is outside the grid */
    const td_dem_mesh_grid *g = ps->walls[w].geom.mesh_grid;
    assert_int_equal(dem_mesh_grid_cell(g, v3(0, 0, 0.05)), -1);
    assert_int_equal(dem_mesh_grid_cell(g, v3(NAN, 0, 0)), -1);
    assert_true(dem_mesh_grid_cell(g, v3(0, 0, 0)) >= 0);
    particles_destroy(ps);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bins_match_all_triangles),
        cmocka_unit_test(test_bins_thread_independent),
        cmocka_unit_test(test_sphere_on_fan_vertex_counts_once),
        cmocka_unit_test(test_bins_follow_the_largest_radius),
    };
    return cmocka_run_group_tests_name("dem_mesh", tests, NULL, NULL);
}

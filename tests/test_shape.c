/* tests/test_shape.c: shape mass properties, AABBs and hulls against closed forms.
 *
 * Independent checks rather than the same formula twice: the cylinder primitive against a
 * many-sided prism mesh (the divergence-theorem path), the capsule against a numerical
 * integral over discs, the mesh and hull paths against the box's textbook inertia.
 */
#include "test_util.h"

#include <stdlib.h>

#include "mb/fcl_bridge.h"
#include "mb/hull.h"
#include "mb/shape.h"

static void assert_mat_close(td_mat3 a, td_mat3 b, double rel, double abs_tol)
{
    double scale = 0.0;
    for (int i = 0; i < 3; ++i) scale = fmax(scale, fabs(b.m[i][i]));
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) assert_close(a.m[i][j], b.m[i][j], 0, abs_tol + rel * scale);
}

/* Textbook box: m = rho a b c, I_xx = m (b^2 + c^2) / 12 with full side lengths. */
static td_mat3 box_inertia(double m, double a, double b, double c)
{
    return m3_diag(v3(m * (b * b + c * c) / 12.0, m * (a * a + c * c) / 12.0, m * (a * a + b * b) / 12.0));
}

static void test_box_sphere_closed_forms(void **state)
{
    (void)state;
    td_shape_spec s = td_shape_spec_default(TD_SHAPE_BOX);
    s.u.box.half = v3(0.1, 0.2, 0.35);
    double m;
    td_vec3 c;
    td_mat3 I;
    shape_mass_properties(&s, NULL, NULL, 7850.0, &m, &c, &I);
    assert_close(m, 7850.0 * 0.2 * 0.4 * 0.7, 1e-14, 0);
    assert_mat_close(I, box_inertia(m, 0.2, 0.4, 0.7), 1e-14, 0);
    assert_close(v3_len(c), 0.0, 0, 1e-15);

    s = td_shape_spec_default(TD_SHAPE_SPHERE);
    s.u.sphere.radius = 0.0025;
    shape_mass_properties(&s, NULL, NULL, 2500.0, &m, &c, &I);
    double m_ref = 2500.0 * 4.0 / 3.0 * TD_PI * pow(0.0025, 3);
    assert_close(m, m_ref, 1e-14, 0);
    double i_ref = 0.4 * m_ref * 0.0025 * 0.0025;  /* 2/5 m r^2 */
    assert_mat_close(I, m3_diag(v3(i_ref, i_ref, i_ref)), 1e-14, 0);
}

/* A regular N-sided prism of circumradius r, half height h, along z, as a closed mesh. */
static void prism_mesh(int n, double r, double h, td_mesh *m)
{
    m->vertex_count = 2 * n + 2;
    m->vertices = malloc((size_t)m->vertex_count * sizeof *m->vertices);
    m->triangle_count = 4 * n;
    m->triangles = malloc((size_t)m->triangle_count * 3 * sizeof *m->triangles);
    for (int i = 0; i < n; ++i) {
        double a = 2.0 * TD_PI * i / n;
        m->vertices[i] = v3(r * cos(a), r * sin(a), -h);
        m->vertices[n + i] = v3(r * cos(a), r * sin(a), h);
    }
    int bot = 2 * n, top = 2 * n + 1;
    m->vertices[bot] = v3(0, 0, -h);
    m->vertices[top] = v3(0, 0, h);
    int32_t *t = m->triangles;
    for (int i = 0; i < n; ++i) {
        int j = (i + 1) % n;
        int32_t tri[4][3] = {{i, j, n + j}, {i, n + j, n + i}, {bot, j, i}, {top, n + i, n + j}};
        for (int k = 0; k < 4; ++k)
            for (int q = 0; q < 3; ++q) *t++ = tri[k][q];
    }
}

static void test_cylinder_primitive_matches_prism_mesh(void **state)
{
    (void)state;
    double r = 0.3, h = 0.12, rho = 1200.0;
    td_shape_spec s = td_shape_spec_default(TD_SHAPE_CYLINDER);
    s.u.cylinder.radius = r;
    s.u.cylinder.half_length = h;
    double m, mm;
    td_vec3 c, cm;
    td_mat3 I, Im;
    shape_mass_properties(&s, NULL, NULL, rho, &m, &c, &I);
    assert_close(m, rho * TD_PI * r * r * 2 * h, 1e-14, 0);

    td_mesh mesh;
    int n = 720;
    prism_mesh(n, r, h, &mesh);
    td_shape_spec sm = td_shape_spec_default(TD_SHAPE_MESH);
    shape_mass_properties(&sm, NULL, &mesh, rho, &mm, &cm, &Im);
    /* an inscribed N-gon has area (N/2) r^2 sin(2 pi/N): relative deficit ~ (2 pi/N)^2 / 6 = 1.3e-5
       for N = 720, and its r^4 moments ~ twice that */
    double deficit = pow(2 * TD_PI / n, 2) / 6.0;
    assert_close(mm, m, 1.5 * deficit, 0);
    assert_close(mm, rho * n / 2.0 * r * r * sin(2 * TD_PI / n) * 2 * h, 1e-12, 0);  /* exact for the prism */
    assert_mat_close(Im, I, 3.0 * deficit, 0);
    assert_close(v3_len(cm), 0.0, 0, 1e-12);
    free(mesh.vertices);
    free(mesh.triangles);

    /* the same prism as a convex hull of its rim points, shuffled */
    td_vec3 pts[2 * 720];
    for (int i = 0; i < 2 * n; ++i) pts[(i * 7 + 3) % (2 * n)] = v3(r * cos(2 * TD_PI * (i % n) / n),
                                                                    r * sin(2 * TD_PI * (i % n) / n), i < n ? -h : h);
    td_shape_spec sc = td_shape_spec_default(TD_SHAPE_CONVEX);
    sc.u.convex.points = pts;
    sc.u.convex.count = 2 * n;
    shape_mass_properties(&sc, pts, NULL, rho, &mm, &cm, &Im);
    assert_close(mm, m, 1.5 * deficit, 0);
    assert_mat_close(Im, I, 3.0 * deficit, 0);
}

static void test_capsule_matches_disc_integral(void **state)
{
    (void)state;
    double r = 0.05, h = 0.2, rho = 1000.0;
    td_shape_spec s = td_shape_spec_default(TD_SHAPE_CAPSULE);
    s.u.capsule.radius = r;
    s.u.capsule.half_length = h;
    double m;
    td_vec3 c;
    td_mat3 I;
    shape_mass_properties(&s, NULL, NULL, rho, &m, &c, &I);
    /* slice into discs of radius a(z): dm = rho pi a^2 dz; axial a^2/2 dm, transverse (a^2/4 + z^2) dm
       (midpoint rule; the sqrt edge of the caps limits it to ~1e-6 relative at 2e5 slices) */
    int n = 200000;
    double L = h + r, dz = 2 * L / n, M = 0, Ia = 0, It = 0;
    for (int i = 0; i < n; ++i) {
        double z = -L + (i + 0.5) * dz, e = fabs(z) - h;
        double a2 = e <= 0 ? r * r : fmax(0.0, r * r - e * e);
        double dm = rho * TD_PI * a2 * dz;
        M += dm;
        Ia += 0.5 * a2 * dm;
        It += (0.25 * a2 + z * z) * dm;
    }
    assert_close(m, M, 1e-6, 0);
    assert_close(I.m[2][2], Ia, 1e-6, 0);
    assert_close(I.m[0][0], It, 1e-6, 0);
    assert_close(I.m[1][1], It, 1e-6, 0);
}

static void test_mesh_box_matches_box_formula(void **state)
{
    (void)state;
    const char *files[] = {"meshes/box_123_ascii.stl", "meshes/box_123.obj", "meshes/box_123_binary.stl"};
    for (int f = 0; f < 3; ++f) {
        td_mesh mesh;
        td_error err = {0};
        assert_int_equal(mesh_read(files[f], 1.0, &mesh, &err), TD_OK);
        td_shape_spec s = td_shape_spec_default(TD_SHAPE_MESH);
        double m;
        td_vec3 c;
        td_mat3 I;
        shape_mass_properties(&s, NULL, &mesh, 500.0, &m, &c, &I);
        double tol = f == 2 ? 3e-7 : 1e-12;  /* the binary file stores float32 coordinates */
        assert_close(m, 500.0 * 6.0, tol, 0);
        assert_close(c.x, 0.1, 0, tol);
        assert_close(c.y, 0.2, 0, tol);
        assert_close(c.z, 0.3, 0, tol);
        assert_mat_close(I, box_inertia(3000.0, 1, 2, 3), tol, 0);
        assert_close(shape_bound_radius(&s, NULL, &mesh), v3_len(v3(0.6, 1.2, 1.8)), tol, 0);
        mesh_free(&mesh);
    }
}

static void test_convex_hull_cube_with_inner_and_face_points(void **state)
{
    (void)state;
    td_rng rng = td_rng_seed(11);
    td_quat q = quat_normalize(quat(0.3, -0.2, 0.9, 0.1));
    td_vec3 off = v3(1.0, -2.0, 0.5);
    td_vec3 pts[8 + 6 + 40];
    int n = 0;
    for (int i = 0; i < 8; ++i)
        pts[n++] = v3((i & 1) ? 0.05 : -0.05, (i & 2) ? 0.05 : -0.05, (i & 4) ? 0.05 : -0.05);
    for (int k = 0; k < 3; ++k)  /* face centres: coplanar with the corners, on no hull vertex list */
        for (int sgn = -1; sgn <= 1; sgn += 2) {
            td_vec3 p = v3_zero();
            *(&p.x + k) = 0.05 * sgn;
            pts[n++] = p;
        }
    for (int i = 0; i < 40; ++i)
        pts[n++] = v3(td_rng_uniform(&rng, -0.04, 0.04), td_rng_uniform(&rng, -0.04, 0.04), td_rng_uniform(&rng, -0.04, 0.04));
    for (int i = 0; i < n; ++i) pts[i] = v3_add(off, quat_rotate(q, pts[i]));
    /* shuffle so the hull does not start from the corners */
    for (int i = n - 1; i > 0; --i) {
        int j = (int)(td_rng_next(&rng) % (uint64_t)(i + 1));
        td_vec3 t = pts[i];
        pts[i] = pts[j];
        pts[j] = t;
    }
    int32_t *tri;
    int nt = hull_build(pts, n, &tri);
    assert_true(nt >= 12);  /* 12 for the bare cube; face centres may split faces further */
    for (int t = 0; t < nt; ++t) {  /* every triangle faces outwards: the centre is behind it */
        td_vec3 a = pts[tri[3 * t]], b = pts[tri[3 * t + 1]], c = pts[tri[3 * t + 2]];
        td_vec3 nn = v3_cross(v3_sub(b, a), v3_sub(c, a));
        assert_true(v3_dot(nn, v3_sub(a, off)) > 0.0);
    }
    td_free(tri);

    td_shape_spec s = td_shape_spec_default(TD_SHAPE_CONVEX);
    s.u.convex.points = pts;
    s.u.convex.count = n;
    double m;
    td_vec3 c;
    td_mat3 I;
    shape_mass_properties(&s, pts, NULL, 1000.0, &m, &c, &I);
    assert_close(m, 1.0, 1e-12, 0);  /* 0.1^3 m^3 x 1000 kg/m^3 */
    assert_close(c.x, off.x, 0, 1e-13);
    assert_close(c.y, off.y, 0, 1e-13);
    assert_close(c.z, off.z, 0, 1e-13);
    /* a cube's inertia is isotropic, m a^2 / 6 about any axis, whatever the rotation */
    double i_cube = 1.0 * 0.1 * 0.1 / 6.0;
    assert_mat_close(I, m3_diag(v3(i_cube, i_cube, i_cube)), 1e-11, 0);
    td_fcl_object *o = shape_fcl_make(&s, pts, NULL);
    assert_non_null(o);
    fcl_bridge_destroy(o);
}

static void test_flat_points_have_no_hull(void **state)
{
    (void)state;
    td_vec3 pts[5] = {v3(0, 0, 0), v3(1, 0, 0), v3(0, 1, 0), v3(1, 1, 0), v3(0.5, 0.5, 0)};
    int32_t *tri;
    assert_int_equal(hull_build(pts, 5, &tri), 0);
    assert_null(tri);
    td_shape_spec s = td_shape_spec_default(TD_SHAPE_CONVEX);
    s.u.convex.points = pts;
    s.u.convex.count = 5;
    double m;
    td_vec3 c;
    td_mat3 I;
    shape_mass_properties(&s, pts, NULL, 1000.0, &m, &c, &I);
    assert_close(m, 0.0, 0, 0);
}

static void test_aabb_encloses_and_touches(void **state)
{
    (void)state;
    td_rng rng = td_rng_seed(5);
    for (int trial = 0; trial < 200; ++trial) {
        td_pose w = pose(v3(td_rng_uniform(&rng, -1, 1), td_rng_uniform(&rng, -1, 1), td_rng_uniform(&rng, -1, 1)),
                         quat_normalize(quat(td_rng_uniform(&rng, -1, 1), td_rng_uniform(&rng, -1, 1),
                                             td_rng_uniform(&rng, -1, 1), td_rng_uniform(&rng, -1, 1))));
        td_shape_kind kinds[3] = {TD_SHAPE_BOX, TD_SHAPE_CYLINDER, TD_SHAPE_CAPSULE};
        for (int k = 0; k < 3; ++k) {
            td_shape_spec s = td_shape_spec_default(kinds[k]);
            double r = 0.07, h = 0.11;
            if (kinds[k] == TD_SHAPE_BOX) s.u.box.half = v3(0.05, 0.09, 0.13);
            if (kinds[k] == TD_SHAPE_CYLINDER) s.u.cylinder.radius = r, s.u.cylinder.half_length = h;
            if (kinds[k] == TD_SHAPE_CAPSULE) s.u.capsule.radius = r, s.u.capsule.half_length = h;
            td_vec3 lo, hi;
            shape_aabb(&s, NULL, NULL, &w, &lo, &hi);
            /* sample the surface's extreme candidates: box corners, cylinder rims, capsule spheres */
            td_vec3 slo = v3(INFINITY, INFINITY, INFINITY), shi = v3_neg(slo);
            for (int i = 0; i < 4000; ++i) {
                td_vec3 p;
                if (kinds[k] == TD_SHAPE_BOX) {
                    p = v3((i & 1) ? 0.05 : -0.05, (i & 2) ? 0.09 : -0.09, (i & 4) ? 0.13 : -0.13);
                } else {
                    double a = 2 * TD_PI * i / 2000.0;
                    if (kinds[k] == TD_SHAPE_CYLINDER) {
                        p = v3(r * cos(a), r * sin(a), i < 2000 ? -h : h);
                    } else { /* a sphere direction from a Fibonacci lattice, on the nearer end */
                        double zz = 1 - 2 * (i + 0.5) / 4000.0, rr = sqrt(1 - zz * zz), ph = 2.399963 * i;
                        p = v3(r * rr * cos(ph), r * rr * sin(ph), r * zz + (zz < 0 ? -h : h));
                    }
                }
                td_vec3 q = pose_apply(w, p);
                slo = v3_min(slo, q);
                shi = v3_max(shi, q);
            }
            for (int i = 0; i < 3; ++i) {
                assert_true(v3_comp(slo, i) >= v3_comp(lo, i) - 1e-12);
                assert_true(v3_comp(shi, i) <= v3_comp(hi, i) + 1e-12);
                /* tight: box corners are exact; 2000 points per rim miss the extreme by < r (1 - cos(pi/2000))
                   ~ 1e-7 m; the 4000-point sphere lattice (spacing ~ 0.056 rad) by < r 0.056^2 / 2 ~ 1.1e-4 m */
                double tol = kinds[k] == TD_SHAPE_BOX ? 1e-12 : kinds[k] == TD_SHAPE_CYLINDER ? 2e-7 : 1.2e-4;
                assert_close(v3_comp(slo, i), v3_comp(lo, i), 0, tol);
                assert_close(v3_comp(shi, i), v3_comp(hi, i), 0, tol);
            }
        }
    }
    td_shape_spec hs = td_shape_spec_default(TD_SHAPE_HALFSPACE);
    hs.u.halfspace.offset = 0.25;
    td_vec3 lo, hi;
    const td_pose up = pose(v3(0, 0, 1), quat_identity());
    shape_aabb(&hs, NULL, NULL, &up, &lo, &hi);
    assert_close(hi.z, 1.25, 0, 1e-15);
    assert_true(isinf(lo.z) && isinf(hi.x) && isinf(lo.x));
    assert_true(isinf(shape_bound_radius(&hs, NULL, NULL)));
}

static void test_every_kind_makes_an_fcl_object(void **state)
{
    (void)state;
    td_mesh mesh;
    td_error err = {0};
    assert_int_equal(mesh_read("meshes/box_123.obj", 1.0, &mesh, &err), TD_OK);
    td_vec3 pts[4] = {v3(0, 0, 0), v3(1, 0, 0), v3(0, 1, 0), v3(0, 0, 1)};
    for (int k = 0; k < TD_SHAPE_COUNT; ++k) {
        td_shape_spec s = td_shape_spec_default((td_shape_kind)k);
        s.u.box.half = v3(0.1, 0.1, 0.1);  /* the union's first doubles: a valid size for every primitive */
        if (k == TD_SHAPE_CONVEX) s.u.convex.points = pts, s.u.convex.count = 4;
        if (k == TD_SHAPE_HALFSPACE) s.u.halfspace.normal = v3(0, 0, 1), s.u.halfspace.offset = 0;
        td_fcl_object *o = shape_fcl_make(&s, pts, &mesh);
        if (!o) fail_msg("no FCL object for shape kind %s", td_shape_ops_table[k].name);
        fcl_bridge_destroy(o);
    }
    mesh_free(&mesh);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_box_sphere_closed_forms),
        cmocka_unit_test(test_cylinder_primitive_matches_prism_mesh),
        cmocka_unit_test(test_capsule_matches_disc_integral),
        cmocka_unit_test(test_mesh_box_matches_box_formula),
        cmocka_unit_test(test_convex_hull_cube_with_inner_and_face_points),
        cmocka_unit_test(test_flat_points_have_no_hull),
        cmocka_unit_test(test_aabb_encloses_and_touches),
        cmocka_unit_test(test_every_kind_makes_an_fcl_object),
    };
    return cmocka_run_group_tests_name("shape", tests, NULL, NULL);
}

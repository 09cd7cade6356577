/* tests/test_dem_laws.c: the added laws of the DEM step against closed form: EPSD rolling
 * resistance (kernels/law_rolling.h) in the pair and wall kernels, its history over rebuilds and
 * threads; SJKR cohesion (kernels/law_cohesion.h) in both kernels; triangle-mesh walls counting
 * each mesh feature once. */
#include "test_util.h"

#include <stdlib.h>
#include <string.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "dem/dem.h"
#include "dem/dem_parallel.h"
#include "dem/particles_internal.h" /* tests read the layout (STYLE 3) */
#include "dem_pair.h"

static const td_material glass = {2500, 5e6, 0.3};

static td_particles *make_system(td_vec3 lo, td_vec3 hi, bool periodic, const td_dem_pair_spec *pair, td_vec3 g)
{
    td_particles_spec s = td_particles_spec_default();
    s.lo = lo;
    s.hi = hi;
    s.periodic_x = s.periodic_y = periodic;
    s.gravity = g;
    td_particles *ps = particles_create(&s);
    int m = particles_add_material(ps, &glass);
    td_error err = {0};
    assert_int_equal(particles_set_pair(ps, m, m, pair, &err), TD_OK);
    return ps;
}

/* A sphere rolling on a flat with rolling friction mu_r: the EPSD spring saturates at once at the
   plastic limit M = mu_r R F_n (R* = R against a flat, F_n = m g), against the spin. With rolling
   kept by friction (a = alpha R), m a = F and I alpha = -R F - mu_r R m g give, for I = 2/5 m R^2,
   a = -5/7 mu_r g. */
static void test_rolling_sphere_decelerates_at_five_sevenths_mu_r_g(void **state)
{
    (void)state;
    double r = 2.5e-3, g = 9.81, v0 = 0.1, mu_r = 0.1, T = 0.05;
    td_dem_pair_spec pair = {.restitution = 0.5, .friction = 0.5, .rolling_friction = mu_r};
    td_particles *ps = make_system(v3(-1, -1, -1), v3(1, 1, 1), false, &pair, v3(0, 0, -g));
    td_error err = {0};
    dem_add_plane(ps, v3(0, 0, 0), v3(0, 0, 1), 0, &err);
    double m = 2500 * 4.0 / 3.0 * TD_PI * r * r * r, Y = 1.0 / (2 * (1 - 0.09) / 5e6);
    double depth = pow(3 * m * g / (4 * Y * sqrt(r)), 2.0 / 3.0);  /* Hertz static overlap */
    td_particle_spec p = {.position = v3(0, 0, r - depth), .velocity = v3(v0, 0, 0),
                          .angular_velocity = v3(0, v0 / r, 0), .radius = r, .material = 0};
    int32_t t = particles_add(ps, &p, &err);
    assert_int_equal(dem_step(ps, (int)(T / ps->spec.dt + 0.5), &err), TD_OK);
    td_particle_state s;
    particles_get(ps, t, &s);
    double a = 5.0 / 7.0 * mu_r * g;
    assert_close(v0 - s.velocity.x, a * T, 0.02, 0);          /* the speed lost: 35 mm/s */
    assert_close(s.angular_velocity.y, s.velocity.x / r, 0.01, 0);  /* still rolling */
    assert_close(s.torque.y, -(mu_r * r * m * g) - r * s.force.x, 0.02, 0);
    /* the wall gets the opposite couple: its torque about its origin (below the centre) is the
       moment of -F at the contact point plus mu_r R m g
       (the position is read after the move, dt v = 1 um later: 0.4 % of the couple) */
    double arm_moment = s.position.x * s.force.z + (r - s.position.z) * s.force.x;
    assert_close(dem_wall_torque(ps, 0).y - arm_moment, mu_r * r * m * g, 0.02, 0);
    particles_destroy(ps);

    /* no rolling friction: the same sphere keeps rolling at v0 (no other loss on a flat) */
    pair.rolling_friction = 0.0;
    ps = make_system(v3(-1, -1, -1), v3(1, 1, 1), false, &pair, v3(0, 0, -g));
    dem_add_plane(ps, v3(0, 0, 0), v3(0, 0, 1), 0, &err);
    t = particles_add(ps, &p, &err);
    assert_int_equal(dem_step(ps, (int)(T / ps->spec.dt + 0.5), &err), TD_OK);
    particles_get(ps, t, &s);
    assert_close(s.velocity.x, v0, 1e-3, 0);
    particles_destroy(ps);
}

/* The pair kernel on two fixed spheres with a relative spin about a tangent axis (no sliding
   friction, so the couple is the only torque): one step of the elastic spring gives
   M = -k_r w dt, k_r = k_t R*^2 = 8 G* sqrt(R* d) R*^2; held long enough it stops at the plastic
   limit mu_r R* F_n, F_n = 4/3 Y* sqrt(R* d) d; i gets the opposite couple through the gather. */
static void test_pair_rolling_couple_elastic_then_plastic(void **state)
{
    (void)state;
    double r = 2.5e-3, d = 1e-4, w = 10.0, mu_r = 0.2, dt = 1e-5;
    td_hertz_params hp = {.restitution = 0.5, .friction = 0.0};
    hertz_resolve(&hp, &glass, &glass);
    td_dem_pair_coef coef = dem_pair_coef(&hp);
    coef.mu_r = mu_r;
    double x[2] = {0, 0}, y[2] = {0, 0}, z[2] = {0, 2 * r - d}, zero[2] = {0, 0}, wy[2] = {0, w};
    double rad[2] = {r, r}, im[2] = {1.0, 1.0};
    int32_t mat[2] = {0, 0}, start[3] = {0, 1, 1}, pj[1] = {1}, rstart[3] = {0, 0, 0};  /* no slots: j gets its side directly */
    double hist[3] = {0}, roll[3] = {0}, force[6] = {0};
    uint8_t touch[1] = {0};
    double fx[2], fy[2], fz[2], tx[2], ty[2], tz[2];
    td_dem_pair_arrays pa = {.x = x, .y = y, .z = z, .vx = zero, .vy = zero, .vz = zero, .wx = zero, .wy = wy,
                             .wz = zero, .radius = rad, .inv_mass = im, .material = mat, .pair_start = start,
                             .pair_j = pj, .history = hist, .roll = roll, .force = force, .touch = touch,
                             .fx = fx, .fy = fy, .fz = fz, .tx = tx, .ty = ty, .tz = tz, .coef = &coef,
                             .law_stride = 1, .count = 2, .dt = dt};
    td_dem_gather_arrays ga = {.rev_start = rstart, .force = force, .radius = rad, .couple = NULL,
                               .fx = fx, .fy = fy, .fz = fz, .tx = tx, .ty = ty, .tz = tz, .count = 2};
    double rs = r / 2, srd = sqrt(rs * d);
    double kr = 8 * hp.G_eff * srd * rs * rs, m_max = mu_r * rs * (4.0 / 3.0) * hp.Y_eff * srd * d;
    for (int k = 0; k < 2000; ++k) {
        memset(tx, 0, sizeof tx), memset(ty, 0, sizeof ty), memset(tz, 0, sizeof tz);
        memset(fx, 0, sizeof fx), memset(fy, 0, sizeof fy), memset(fz, 0, sizeof fz);
        assert_int_equal(dem_parallel_pairs(&pa), 1);
        dem_parallel_gather(&ga);
        if (k == 0) {
            assert_true(kr * w * dt < m_max);  /* the first step is elastic */
            assert_close(ty[1], -kr * w * dt, 1e-12, 0);
            assert_close(ty[0], kr * w * dt, 1e-12, 0);
        }
    }
    assert_true(2000 * kr * w * dt > 2 * m_max);  /* saturated long ago */
    assert_close(ty[1], -m_max, 1e-12, 0);
    assert_close(ty[0], m_max, 1e-12, 0);
    assert_close(tx[0], 0, 0, 1e-18), assert_close(tx[1], 0, 0, 1e-18);
    assert_close(fx[1], 0, 0, 1e-15);  /* no sliding friction: no tangential force */

    /* apart: the couple and its spring are gone */
    z[1] = 2 * r + 1e-6;
    memset(ty, 0, sizeof ty);
    assert_int_equal(dem_parallel_pairs(&pa), 0);
    dem_parallel_gather(&ga);
    assert_true(roll[0] == 0.0 && roll[1] == 0.0 && roll[2] == 0.0);
    assert_true(ty[0] == 0.0 && ty[1] == 0.0);
}

/* The rolling dashpot between two spheres (Ai et al. 2011 eqs. 11-13): in the first, elastic step
   the couple on j is -k_r w dt (the spring) - eta_r 2 sqrt(I_r k_r) w, with I_r = 1 / sum of
   1 / (7/5 m r^2) = 0.7 m r^2 for equal spheres; i gets the opposite. The same through a slot and
   the gather (the pair between two chunks) as straight into j. */
static void test_pair_rolling_dashpot(void **state)
{
    (void)state;
    double r = 2.5e-3, d = 1e-4, w = 10.0, mu_r = 0.2, dt = 1e-5, m = 1.0;
    td_hertz_params hp = {.restitution = 0.5, .friction = 0.0};
    hertz_resolve(&hp, &glass, &glass);
    double rs = r / 2, srd = sqrt(rs * d), kr = 8 * hp.G_eff * srd * rs * rs;
    const double etas[2] = {0.3, 1.0};
    for (int e = 0; e < 2; ++e)
        for (int via = 0; via < 2; ++via) {
            td_dem_pair_coef coef = dem_pair_coef(&hp);
            coef.mu_r = mu_r, coef.eta_r = etas[e];
            double x[2] = {0, 0}, y[2] = {0, 0}, z[2] = {0, 2 * r - d}, zero[2] = {0, 0}, wy[2] = {0, w};
            double rad[2] = {r, r}, im[2] = {1.0 / m, 1.0 / m}, hist[3] = {0}, roll[3] = {0}, force[6] = {0}, couple[3] = {0};
            int32_t mat[2] = {0, 0}, start[3] = {0, 1, 1}, pj[1] = {1}, slot[1] = {0};
            int32_t rstart[3] = {0, 0, via};
            uint8_t touch[1] = {0};
            double fx[2] = {0}, fy[2] = {0}, fz[2] = {0}, tx[2] = {0}, ty[2] = {0}, tz[2] = {0};
            td_dem_pair_arrays pa = {.x = x, .y = y, .z = z, .vx = zero, .vy = zero, .vz = zero, .wx = zero, .wy = wy,
                                     .wz = zero, .radius = rad, .inv_mass = im, .material = mat, .pair_start = start,
                                     .pair_j = pj, .history = hist, .roll = roll, .couple = couple, .force = force,
                                     .slot = via ? slot : NULL, .touch = touch, .fx = fx, .fy = fy, .fz = fz, .tx = tx,
                                     .ty = ty, .tz = tz, .coef = &coef, .law_stride = 1, .count = 2, .chunk = 1, .dt = dt};
            td_dem_gather_arrays ga = {.rev_start = rstart, .force = force, .radius = rad,
                                       .couple = couple, .fx = fx, .fy = fy, .fz = fz, .tx = tx, .ty = ty, .tz = tz,
                                       .count = 2};
            assert_int_equal(dem_parallel_pairs(&pa), 1);
            dem_parallel_gather(&ga);
            double spring = -kr * w * dt, expected = spring - etas[e] * 2.0 * sqrt(0.7 * m * r * r * kr) * w;
            assert_close(ty[1], expected, 1e-12, 0);
            assert_close(ty[0], -expected, 1e-12, 0);
            assert_close(roll[1], spring, 1e-12, 0);  /* the spring alone is what carries over */
            assert_true(fabs(expected) > 10.0 * fabs(spring));  /* the dashpot dominates one step's spring */
            if (via) assert_close(couple[1], expected, 1e-12, 0);
        }
}

/* Two equal spheres overlapping by d, at rest: the pair force is the Hertz push minus k_c A, A the
   intersection circle of two spheres of radius r at distance D = 2r - d: a^2 = r^2 - D^2/4. */
static void test_pair_cohesion_hertz_minus_kc_area(void **state)
{
    (void)state;
    double r = 2.5e-3, kc = 2e4;
    td_hertz_params hp = {.restitution = 0.5, .friction = 0.5};
    hertz_resolve(&hp, &glass, &glass);
    td_dem_pair_coef coef = dem_pair_coef(&hp);
    coef.k_c = kc;
    const double ds[3] = {1e-7, 1e-5, 2e-4};
    for (int k = 0; k < 3; ++k) {
        double d = ds[k], D = 2 * r - d;
        double x[2] = {0, 0}, y[2] = {0, 0}, z[2] = {0, D}, zero[2] = {0, 0};
        double rad[2] = {r, r}, im[2] = {1.0, 1.0}, hist[3] = {0}, force[6] = {0};
        int32_t mat[2] = {0, 0}, start[3] = {0, 1, 1}, pj[1] = {1};
        uint8_t touch[1] = {0};
        double fx[2] = {0}, fy[2] = {0}, fz[2] = {0}, tx[2] = {0}, ty[2] = {0}, tz[2] = {0};
        td_dem_pair_arrays pa = {.x = x, .y = y, .z = z, .vx = zero, .vy = zero, .vz = zero, .wx = zero, .wy = zero,
                                 .wz = zero, .radius = rad, .inv_mass = im, .material = mat, .pair_start = start,
                                 .pair_j = pj, .history = hist, .force = force, .touch = touch, .fx = fx, .fy = fy,
                                 .fz = fz, .tx = tx, .ty = ty, .tz = tz, .coef = &coef, .law_stride = 1, .count = 2,
                                 .dt = 1e-5};
        assert_int_equal(dem_parallel_pairs(&pa), 1);
        double rs = r / 2, push = (4.0 / 3.0) * hp.Y_eff * sqrt(rs * d) * d, pull = kc * TD_PI * (r * r - D * D / 4);
        assert_close(fz[1], push - pull, 1e-9, 0);  /* on j, along n = +z */
        assert_close(fz[0], -(push - pull), 1e-9, 0);
        if (k == 0) assert_true(push < pull);          /* a shallow contact is pulled together */
    }
}

/* A sphere on a cohesive floor settles where the Hertz push balances its weight plus the pull over
   the sphere-flat circle, a^2 = 2 r d - d^2: 4/3 Y* sqrt(r d) d - k_c pi (2 r d - d^2) = m g, the
   root found here by bisection. The weight and the pull are of the same size. */
static void test_sphere_on_cohesive_floor_static_balance(void **state)
{
    (void)state;
    double r = 2.5e-3, g = 9.81, kc = 1e4;
    td_dem_pair_spec pair = {.restitution = 0.3, .friction = 0.5, .cohesion = kc};
    td_particles *ps = make_system(v3(-1, -1, -1), v3(1, 1, 1), false, &pair, v3(0, 0, -g));
    td_error err = {0};
    dem_add_plane(ps, v3(0, 0, 0), v3(0, 0, 1), 0, &err);
    double m = 2500 * 4.0 / 3.0 * TD_PI * r * r * r, Y = 1.0 / (2 * (1 - 0.09) / 5e6);
    double lo = 1e-9, hi = 1e-3;
    for (int k = 0; k < 200; ++k) {
        double d = 0.5 * (lo + hi);
        double f = (4.0 / 3.0) * Y * sqrt(r * d) * d - kc * TD_PI * (2 * r * d - d * d) - m * g;
        if (f < 0) lo = d;
        else hi = d;
    }
    double depth = 0.5 * (lo + hi), pull = kc * TD_PI * (2 * r * depth - depth * depth);
    assert_true(pull > 0.3 * m * g);
    td_particle_spec p = {.position = v3(0, 0, r), .radius = r, .material = 0};
    int32_t t = particles_add(ps, &p, &err);
    assert_int_equal(dem_step(ps, 20000, &err), TD_OK);  /* 0.2 s: some 40 damped contact periods */
    td_particle_state s;
    particles_get(ps, t, &s);
    assert_close(r - s.position.z, depth, 1e-3, 0);
    assert_close(s.force.z, m * g, 1e-3, 0);
    assert_close(dem_wall_force(ps, 0).z, -m * g, 1e-3, 0);
    particles_destroy(ps);
}

/* A sphere resting on a square of two triangles (the diagonal shared): on the shared edge, and
   beside it on one face within reach of the other triangle's edge, it is one contact carrying m g,
   at the Hertz static overlap (m g = 4/3 Y* sqrt(r d) d, R* = r against a flat). Counting the
   edge twice would settle it at 2^(-2/3) = 0.63 of that overlap. The mesh is placed at a pose
   (shifted, turned about z), as a wall on a body is. */
static void test_sphere_on_two_triangle_square_counts_once(void **state)
{
    (void)state;
    double r = 2.5e-3, g = 9.81, L = 0.02;
    td_vec3 verts[4] = {v3(-L, -L, 0), v3(L, -L, 0), v3(L, L, 0), v3(-L, L, 0)};
    int32_t tris[6] = {0, 1, 2, 0, 2, 3};
    td_mesh mesh = {.vertex_count = 4, .vertices = verts, .triangle_count = 2, .triangles = tris};
    double m = 2500 * 4.0 / 3.0 * TD_PI * r * r * r, Y = 1.0 / (2 * (1 - 0.09) / 5e6);
    double depth = pow(3 * m * g / (4 * Y * sqrt(r)), 2.0 / 3.0);
    td_vec3 origin = v3(0.1, -0.05, 0.01);
    td_quat q = quat_from_axis_angle(v3(0, 0, 1), 0.5);
    const double offsets[2] = {0.0, 0.3 * r};  /* along the local x: on the diagonal, then off it */
    for (int k = 0; k < 2; ++k) {
        td_dem_pair_spec pair = {.restitution = 0.5, .friction = 0.5};
        td_particles *ps = make_system(v3(-1, -1, -1), v3(1, 1, 1), false, &pair, v3(0, 0, -g));
        td_error err = {0};
        int w = dem_add_mesh(ps, &mesh, origin, q, 0, &err);
        assert_int_equal(w, 0);
        td_vec3 at = v3_add(origin, quat_rotate(q, v3(offsets[k], 0, 0)));
        td_particle_spec p = {.position = v3(at.x, at.y, origin.z + r - 0.9 * depth), .radius = r, .material = 0};
        int32_t t = particles_add(ps, &p, &err);
        assert_int_equal(dem_step(ps, 20000, &err), TD_OK);  /* 0.2 s: settled */
        td_particle_state s;
        particles_get(ps, t, &s);
        assert_int_equal(particles_wall_contact_count(ps), 1);
        assert_close(origin.z + r - s.position.z, depth, 1e-3, 0);
        assert_close(s.force.z, m * g, 1e-3, 0);
        assert_close(dem_wall_force(ps, w).z, -m * g, 1e-3, 0);
        assert_close(s.position.x, at.x, 0, 1e-9);  /* nothing pushes it sideways */
        particles_destroy(ps);
    }

    /* bad input: a vertex index out of range */
    td_dem_pair_spec pair = {.restitution = 0.5, .friction = 0.5};
    td_particles *ps = make_system(v3(-1, -1, -1), v3(1, 1, 1), false, &pair, v3(0, 0, -g));
    td_error err = {0};
    int32_t bad[3] = {0, 1, 4};
    td_mesh broken = {.vertex_count = 4, .vertices = verts, .triangle_count = 1, .triangles = bad};
    assert_int_equal(dem_add_mesh(ps, &broken, origin, q, 0, &err), -1);
    assert_non_null(strstr(err.msg, "triangle 0"));
    particles_destroy(ps);
}

/* A dense spinning cloud with rolling friction on a floor. */
static td_particles *make_cloud(int n, uint64_t seed)
{
    td_dem_pair_spec pair = {.restitution = 0.5, .friction = 0.5, .rolling_friction = 0.3};
    td_particles *ps = make_system(v3(0, 0, 0), v3(0.03, 0.03, 0.1), true, &pair, v3(0, 0, -9.81));
    td_rng r = td_rng_seed(seed);
    td_error err = {0};
    for (int i = 0; i < n; ++i) {
        double x = td_rng_uniform(&r, 0, 0.03), y = td_rng_uniform(&r, 0, 0.03), z = td_rng_uniform(&r, 0.002, 0.02);
        double vx = td_rng_uniform(&r, -0.1, 0.1), vy = td_rng_uniform(&r, -0.1, 0.1), vz = td_rng_uniform(&r, -0.1, 0.1);
        double wx = td_rng_uniform(&r, -10, 10), wy = td_rng_uniform(&r, -10, 10), wz = td_rng_uniform(&r, -10, 10);
        td_particle_spec p = {.position = v3(x, y, z), .velocity = v3(vx, vy, vz), .angular_velocity = v3(wx, wy, wz),
                              .radius = td_rng_uniform(&r, 2e-3, 2.5e-3), .material = 0};
        assert_true(particles_add(ps, &p, &err) >= 0);
    }
    assert_int_equal(dem_add_plane(ps, v3(0, 0, 0), v3(0, 0, 1), 0, &err), 0);
    return ps;
}

static void run_cloud(td_particles *ps, int steps, int rebuild_every)
{
    td_error err = {0};
    for (int k = 0; k < steps; ++k) {
        if (rebuild_every > 0 && k % rebuild_every == 0) ps->needs_rebuild = true;
        assert_int_equal(dem_step(ps, 1, &err), TD_OK);
    }
}

/* The rolling springs come back by tag pair after every forced rebuild (states equal to rounding;
   dropping them would change the spins at first order), and 1 vs 2 threads and the separate
   kernels give the same bits. */
static void test_rolling_history_rebuilds_and_threads(void **state)
{
    (void)state;
    td_particles *a = make_cloud(200, 9), *b = make_cloud(200, 9);
    run_cloud(a, 300, 0);
    run_cloud(b, 300, 3);
    assert_true(b->rebuilds > 90);
    double worst = 0.0;
    for (int t = 0; t < 200; ++t) {
        td_particle_state sa, sb;
        particles_get(a, t, &sa);
        particles_get(b, t, &sb);
        worst = fmax(worst, v3_len(v3_sub(sa.velocity, sb.velocity)));
        worst = fmax(worst, 1e-3 * v3_len(v3_sub(sa.angular_velocity, sb.angular_velocity)));
    }
    /* rounding in the order of the sums, grown by the caps over 300 steps: 4e-9 m/s measured;
       without the rolling springs carried over it is 0.77 m/s */
    assert_close(worst, 0, 0, 1e-7);
    particles_destroy(a);
    particles_destroy(b);

    td_particle_state *s[3];
    for (int k = 0; k < 3; ++k) {
        td_particles *ps = make_cloud(400, 17);
        ps->spec.threads = k == 0 ? 1 : 2;
        ps->profile_kernels = k == 2;
        run_cloud(ps, 200, 0);
        s[k] = calloc(400, sizeof *s[k]);
        for (int t = 0; t < 400; ++t) particles_get(ps, t, &s[k][t]);
        particles_destroy(ps);
    }
    assert_memory_equal(s[0], s[1], 400 * sizeof *s[0]);
    assert_memory_equal(s[0], s[2], 400 * sizeof *s[0]);
    for (int k = 0; k < 3; ++k) free(s[k]);
#ifdef _OPENMP
    omp_set_num_threads(1);
#endif
}

int main(void)
{
#ifdef _OPENMP
    omp_set_num_threads(1);
#endif
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rolling_sphere_decelerates_at_five_sevenths_mu_r_g),
        cmocka_unit_test(test_pair_rolling_couple_elastic_then_plastic),
        cmocka_unit_test(test_rolling_history_rebuilds_and_threads),
        cmocka_unit_test(test_pair_rolling_dashpot),
        cmocka_unit_test(test_pair_cohesion_hertz_minus_kc_area),
        cmocka_unit_test(test_sphere_on_cohesive_floor_static_balance),
        cmocka_unit_test(test_sphere_on_two_triangle_square_counts_once),
    };
    return cmocka_run_group_tests_name("dem_laws", tests, NULL, NULL);
}

/* tests/test_bed.c: bed files (round trip, and every way a file can be bad) and bed statistics
 * against lattices whose porosity and coordination are known in closed form. */
#include "test_util.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "dem/deposit.h"
#include "io/bed.h"
#include "io/case.h"
#include "io/case_particles.h"

static char path[256];

static int setup(void **s)
{
    (void)s;
    snprintf(path, sizeof path, "/tmp/td_test_bed_%d.bed", (int)getpid());
    return 0;
}
static int teardown(void **s)
{
    (void)s;
    remove(path);
    return 0;
}

static void random_bed(td_bed *bed, int n)
{
    td_rng r = td_rng_seed(42);
    bed_init(bed, n);
    bed->info.box_lo = v3(0, 0, 0);
    bed->info.box_hi = v3(0.25, 0.1, 0.2);
    bed->info.periodic = 2u;
    bed->info.porosity_target = 0.4;
    bed->info.porosity = 0.41;
    bed->info.coordination = 5.5;
    bed->info.kinetic_energy = 1e-9;
    bed->info.settle_time = 0.3;
    bed->info.seed = 1234;
    for (int i = 0; i < n; ++i) {
        bed->x[i] = v3(td_rng_uniform(&r, 0, 0.25), td_rng_uniform(&r, 0, 0.1), td_rng_uniform(&r, 0, 0.05));
        bed->v[i] = v3(td_rng_uniform(&r, -1, 1), 0, 0);
        bed->w[i] = v3(0, td_rng_uniform(&r, -1, 1), 0);
        bed->radius[i] = td_rng_uniform(&r, 0.002, 0.003);
        bed->material[i] = i % 2;
        bed->tag[i] = 1000 + i;
    }
}

static unsigned char *slurp(size_t *n)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    fseek(f, 0, SEEK_END);
    *n = (size_t)ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *b = malloc(*n);
    assert_int_equal(fread(b, 1, *n, f), *n);
    fclose(f);
    return b;
}
static void spit(const unsigned char *b, size_t n)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(b, 1, n, f), n);
    fclose(f);
}

/* loads path and expects refusal with a message containing want */
static void expect_refused(const char *want)
{
    td_bed bed;
    td_error err = {0};
    assert_int_equal(bed_load(path, &bed, &err), TD_ERR_INPUT);
    if (!strstr(err.msg, want)) fail_msg("message '%s' lacks '%s'", err.msg, want);
    assert_non_null(strstr(err.msg, path));
    assert_int_equal(bed.count, 0);
    assert_null(bed.x);
}

static void test_bed_round_trip(void **s)
{
    (void)s;
    td_bed a, b;
    td_error err = {0};
    random_bed(&a, 500);
    assert_int_equal(bed_save(path, &a, &err), TD_OK);
    assert_int_equal(bed_load(path, &b, &err), TD_OK);
    assert_int_equal(b.count, 500);
    assert_memory_equal(a.x, b.x, 500 * sizeof(td_vec3));
    assert_memory_equal(a.v, b.v, 500 * sizeof(td_vec3));
    assert_memory_equal(a.w, b.w, 500 * sizeof(td_vec3));
    assert_memory_equal(a.radius, b.radius, 500 * sizeof(double));
    assert_memory_equal(a.material, b.material, 500 * sizeof(int32_t));
    assert_memory_equal(a.tag, b.tag, 500 * sizeof(int32_t));
    assert_memory_equal(&a.info, &b.info, sizeof a.info);
    bed_free(&a);
    bed_free(&b);
}

static void test_bed_refuses_truncated(void **s)
{
    (void)s;
    td_bed a;
    td_error err = {0};
    random_bed(&a, 50);
    assert_int_equal(bed_save(path, &a, &err), TD_OK);
    bed_free(&a);
    size_t n;
    unsigned char *b = slurp(&n);
    spit(b, 100); /* inside the header */
    expect_refused("truncated");
    spit(b, n - 1); /* one byte short of the payload */
    expect_refused("truncated");
    spit(b, TD_BED_HEADER_SIZE); /* header only */
    expect_refused("truncated");
    spit(b, 0);
    expect_refused("not a trackdem bed file");
    free(b);
}

static void test_bed_refuses_corrupt(void **s)
{
    (void)s;
    td_bed a;
    td_error err = {0};
    random_bed(&a, 50);
    assert_int_equal(bed_save(path, &a, &err), TD_OK);
    bed_free(&a);
    size_t n;
    unsigned char *b = slurp(&n);
    b[TD_BED_HEADER_SIZE + 77] ^= 0x10; /* a payload bit */
    spit(b, n);
    expect_refused("payload checksum");
    b[TD_BED_HEADER_SIZE + 77] ^= 0x10;
    b[16] ^= 0x01; /* the particle count */
    spit(b, n);
    expect_refused("header checksum");
    b[16] ^= 0x01;
    b[0] = 'X';
    spit(b, n);
    expect_refused("not a trackdem bed file");
    b[0] = 'T';
    unsigned char *longer = malloc(n + 8);
    memcpy(longer, b, n);
    memset(longer + n, 0, 8);
    spit(longer, n + 8);
    expect_refused("after the payload");
    free(longer);
    spit(b, n); /* the untouched twin is accepted */
    td_bed ok;
    assert_int_equal(bed_load(path, &ok, &err), TD_OK);
    bed_free(&ok);
    free(b);
}

static void test_bed_refuses_wrong_version(void **s)
{
    (void)s;
    td_bed a;
    td_error err = {0};
    random_bed(&a, 10);
    assert_int_equal(bed_save(path, &a, &err), TD_OK);
    bed_free(&a);
    size_t n;
    unsigned char *b = slurp(&n);
    uint32_t v = 2;
    memcpy(b + 8, &v, 4);
    uint64_t h = bed_fnv1a(TD_FNV1A_INIT, b, TD_BED_HEADER_SIZE - 8); /* a consistent v2 header */
    memcpy(b + TD_BED_HEADER_SIZE - 8, &h, 8);
    spit(b, n);
    expect_refused("version 2");
    free(b);
}

static void test_bed_refuses_bad_radius(void **s)
{
    (void)s;
    td_bed a;
    td_error err = {0};
    random_bed(&a, 10);
    a.radius[3] = -0.001; /* checksums are right, the value is not */
    assert_int_equal(bed_save(path, &a, &err), TD_OK);
    bed_free(&a);
    expect_refused("positive radius");
}

/* simple cubic packing of touching spheres: porosity 1 - pi/6, coordination 6 */
static void cubic_bed(td_bed *bed, int nx, int ny, int nz, double r, double gap)
{
    bed_init(bed, nx * ny * nz);
    double a = 2.0 * r * (1.0 + gap);
    bed->info.box_lo = v3(0, 0, 0);
    bed->info.box_hi = v3(nx * a, ny * a, nz * a);
    bed->info.periodic = 3u;
    int i = 0;
    for (int z = 0; z < nz; ++z)
        for (int y = 0; y < ny; ++y)
            for (int x = 0; x < nx; ++x, ++i) {
                bed->x[i] = v3((x + 0.5) * a, (y + 0.5) * a, (z + 0.5) * a);
                bed->radius[i] = r;
                bed->tag[i] = i;
            }
}

static void test_bed_porosity_simple_cubic(void **s)
{
    (void)s;
    td_bed bed;
    double r = 0.0025, a = 2 * r;
    cubic_bed(&bed, 8, 6, 8, r, 0.0);
    /* a region whose faces cut spheres through their centres and off-centre: the cut parts must add
       up; 0.5% is the 20^3 grid's error on the cut spheres */
    double p1 = bed_porosity(&bed, v3(2 * a, 1 * a, 2 * a), v3(6 * a, 5 * a, 6 * a));
    double p2 = bed_porosity(&bed, v3(1.3 * a, 0.5 * a, 1.7 * a), v3(6.1 * a, 4.5 * a, 5.9 * a));
    assert_close(p1, 1.0 - TD_PI / 6.0, 0.005, 0);
    assert_close(p2, 1.0 - TD_PI / 6.0, 0.005, 0);
    /* the periodic x-y faces: a region across the seam sees the wrapped spheres */
    double p3 = bed_porosity(&bed, v3(-1 * a, -1 * a, 2 * a), v3(3 * a, 3 * a, 6 * a));
    assert_close(p3, 1.0 - TD_PI / 6.0, 0.005, 0);
    bed_free(&bed);
}

static void test_bed_coordination_simple_cubic(void **s)
{
    (void)s;
    td_bed bed;
    double r = 0.0025, a = 2 * r;
    cubic_bed(&bed, 6, 5, 6, r, -1e-6); /* overlapping by 1e-6: touching */
    /* interior (not the top and bottom layers, which have 5): exactly 6, across the periodic seams */
    assert_close(bed_coordination(&bed, v3(0, 0, a), v3(6 * a, 5 * a, 5 * a)), 6.0, 0, 1e-12);
    bed_free(&bed);
    cubic_bed(&bed, 6, 5, 6, r, 1e-6); /* 1e-6 apart: no contacts */
    assert_close(bed_coordination(&bed, v3(0, 0, 0), v3(6 * a, 5 * a, 6 * a)), 0.0, 0, 1e-12);
    assert_close(bed_top(&bed), 6 * a * (1 + 1e-6) - 0.5 * a * (1 + 1e-6) + r, 1e-12, 0);
    bed_free(&bed);
}

/* ---- deposition (deposit.c) ----------------------------------------------------------------- */

static const double small_dt = 2e-5; /* s */

static td_deposit_spec small_spec(void)
{
    td_deposit_spec s = td_deposit_spec_default();
    s.lo = v3(0, 0, 0);
    s.hi = v3(0.03, 0.03, 0.2);
    s.periodic_x = s.periodic_y = true;
    s.height = 0.04;
    s.min_time = 0.1;
    s.max_time = 1.0;
    s.threads = 1; /* a few hundred particles: one thread is fastest */
    return s;
}

static void test_deposit_settles_a_random_packing(void **s)
{
    (void)s;
    td_deposit_spec spec = small_spec();
    td_material soil = {2500.0, 5e6, 0.3};
    td_dem_pair_spec pair = {.restitution = 0.5, .friction = 0.5};
    td_error err = {0};
    td_particles *ps = deposit_create(&spec, small_dt, &soil, &pair, &err);
    assert_non_null(ps);
    /* N = (1 - n) V / v_particle, rounded */
    double v1 = 4.0 / 3.0 * TD_PI * pow(2.5e-3, 3);
    assert_int_equal(particles_count(ps), (int)floor(0.6 * 0.03 * 0.03 * 0.04 / v1 + 0.5));
    td_deposit_result res;
    assert_int_equal(deposit_relax(ps, &spec, &res, &err), TD_OK);
    assert_true(res.converged);
    td_bed bed;
    deposit_to_bed(ps, &spec, &res, &bed);
    particles_destroy(ps);
    /* a poured frictional monodisperse packing lies between random close packing (n = 0.36) and
       random loose packing (n ~ 0.45, Onoda & Liniger 1990), plus a little for the small core */
    assert_true(bed.info.porosity > 0.36 && bed.info.porosity < 0.48);
    /* frictional isostatic packings have Z >= 4 (rattlers lower the mean) and Z <= 6 (frictionless) */
    assert_true(bed.info.coordination > 3.0 && bed.info.coordination < 6.5);
    /* settled: the top is near the aimed height, the surface below it by less than a grain or two */
    assert_close(bed_top(&bed), spec.height, 0.15, 0);
    bed_free(&bed);
}

static void test_deposit_is_a_function_of_its_spec(void **s)
{
    (void)s;
    td_deposit_spec spec = small_spec();
    spec.height = 0.02;
    spec.min_time = spec.max_time = 0.02;
    spec.psd_count = 2;
    spec.psd_radius[1] = 2.0e-3;
    spec.psd_fraction[1] = 1.0;
    td_material soil = {2500.0, 5e6, 0.3};
    td_dem_pair_spec pair = {.restitution = 0.5, .friction = 0.5};
    uint64_t h[2];
    for (int k = 0; k < 2; ++k) {
        td_error err = {0};
        spec.threads = k + 1; /* and of nothing else, not the thread count */
        td_particles *ps = deposit_create(&spec, small_dt, &soil, &pair, &err);
        td_deposit_result res;
        assert_int_equal(deposit_relax(ps, &spec, &res, &err), TD_OK);
        td_bed bed;
        deposit_to_bed(ps, &spec, &res, &bed);
        particles_destroy(ps);
        h[k] = bed_fnv1a(TD_FNV1A_INIT, bed.x, bed.count * sizeof(td_vec3));
        h[k] = bed_fnv1a(h[k], bed.radius, bed.count * sizeof(double));
        int small = 0;
        for (int i = 0; i < bed.count; ++i) small += bed.radius[i] == 2.0e-3;
        assert_true(small > bed.count / 4 && small < 3 * bed.count / 4); /* both classes drawn */
        bed_free(&bed);
    }
    assert_true(h[0] == h[1]);
}

static void test_deposit_refuses_bad_spec(void **s)
{
    (void)s;
    td_material soil = {2500.0, 5e6, 0.3};
    td_dem_pair_spec pair = {.restitution = 0.5, .friction = 0.5};
    td_deposit_spec spec = small_spec();
    spec.porosity_target = 1.2;
    td_error err = {0};
    assert_null(deposit_create(&spec, small_dt, &soil, &pair, &err));
    assert_non_null(strstr(err.msg, "soil_bin: porosity: expected a value in (0, 1), got 1.2"));
    spec = small_spec();
    spec.psd_radius[0] = -1e-3;
    td_error_clear(&err);
    assert_null(deposit_create(&spec, small_dt, &soil, &pair, &err));
    assert_non_null(strstr(err.msg, "size_distribution[0].radius: expected a positive length"));
}

static void test_bed_cut_and_load(void **s)
{
    (void)s;
    td_bed bed;
    cubic_bed(&bed, 4, 4, 6, 0.0025, 0.0);
    bed_cut(&bed, 0.0125); /* centres at 2.5, 7.5, 12.5(kept: not above), 17.5 ... mm */
    assert_int_equal(bed.count, 4 * 4 * 3);
    for (int i = 0; i < bed.count; ++i) assert_true(bed.x[i].z <= 0.0125);
    td_particles_spec ps_spec = td_particles_spec_default();
    ps_spec.lo = v3(0, 0, 0);
    ps_spec.hi = v3(0.02, 0.02, 0.03);
    ps_spec.periodic_x = ps_spec.periodic_y = true;
    td_particles *ps = particles_create(&ps_spec);
    td_material soil = {2500.0, 5e6, 0.3};
    int m = particles_add_material(ps, &soil);
    td_error err = {0};
    assert_int_equal(deposit_load_bed(ps, &bed, m, &err), TD_OK);
    assert_int_equal(particles_count(ps), bed.count);
    td_particle_state st;
    assert_true(particles_get(ps, 5, &st));
    assert_true(st.position.x == bed.x[5].x && st.position.z == bed.x[5].z && st.radius == bed.radius[5]);
    particles_destroy(ps);
    bed_free(&bed);
}

/* ---- the "soil_bin" case section (io/case_particles.c) -------------------------------------- */

static void test_case_soilbin_settle_loads(void **s)
{
    (void)s;
    td_case c;
    td_error err = {0};
    assert_int_equal(case_load("cases/soilbin_settle.json", NULL, 0, &c, &err), TD_OK);
    assert_non_null(c.soil);
    const td_deposit_spec *d = &c.soil->deposit;
    assert_close(d->hi.x, 0.25, 1e-15, 0);
    assert_close(d->hi.y, 0.1, 1e-15, 0);
    assert_true(!d->periodic_x && d->periodic_y);
    assert_int_equal(d->psd_count, 1);
    assert_close(d->psd_radius[0], 2.5e-3, 1e-15, 0);
    assert_close(d->height, 0.06, 1e-15, 0);
    assert_close(c.world.dt, 1e-5, 1e-15, 0);  /* the step: the case's, the one owner (deposit_prepare takes it) */
    assert_close(c.soil->material.youngs_modulus, 5e6, 1e-15, 0);
    assert_close(c.soil->pair.friction, 0.5, 0, 0);
    assert_string_equal(c.soil->save_bed, "soilbin.bed");
    case_free(&c);
    /* the blade case reads too (its bodies and mesh included) */
    assert_int_equal(case_load("cases/soilbin_blade.json", NULL, 0, &c, &err), TD_OK);
    assert_close(c.soil->cut_height, 0.05, 1e-15, 0);
    assert_int_equal(c.mesh_count, 1);
    case_free(&c);
}

static void test_case_soilbin_bad_input(void **s)
{
    (void)s;
    const char *bad[][2] = {
        {"soil_bin.porosity=1.5", "soil_bin.porosity: expected"},
        {"soil_bin.size_distribution[0].radius=\"-2 mm\"", "soil_bin.size_distribution[0].radius"},
        {"soil_bin.periodic=[\"z\"]", "soil_bin.periodic: expected a list of \"x\" and/or \"y\""},
        {"soil_bin.material=\"clay\"", "soil_bin.material"},
        {"soil_bin.height=\"0.5 m\"", "soil_bin.height: expected a height below the bin's top"},
        {"soil_bin.heigth=0.05", "unknown key 'heigth'"},
    };
    for (int i = 0; i < TD_COUNT(bad); ++i) {
        td_case c;
        td_error err = {0};
        const char *ov[1] = {bad[i][0]};
        assert_int_equal(case_load("cases/soilbin_settle.json", ov, 1, &c, &err), TD_ERR_INPUT);
        if (!strstr(err.msg, bad[i][1])) fail_msg("%s: message '%s' lacks '%s'", bad[i][0], err.msg, bad[i][1]);
        assert_non_null(strstr(err.msg, "cases/soilbin_settle.json"));
    }
}

/* The grains' dt check is the bodies' (law.h law_dt_check) through the law table's hertz_mindlin
   row: the Rayleigh time of 2.5 mm grains of E = 5 MPa, nu = 0.3, rho = 2500 kg/m^3 at
   R* = 1.25 mm is pi R* sqrt(rho / G) / (0.1631 nu + 0.8766) = 1.53e-4 s, so 20 % of it, 3.06e-5 s,
   is the largest step: 1e-4 s is refused before anything runs, 2e-5 s is not (the tests above). */
static void test_deposit_refuses_a_step_above_the_grains_critical_time(void **s)
{
    (void)s;
    td_deposit_spec spec = small_spec();
    spec.psd_radius[0] = 2.5e-3;
    td_material soil = {2500.0, 5e6, 0.3};
    td_dem_pair_spec pair = {.restitution = 0.5, .friction = 0.5};
    td_error err = {0};
    assert_null(deposit_create(&spec, 1e-4, &soil, &pair, &err));
    assert_int_equal(err.status, TD_ERR_INPUT);
    assert_non_null(strstr(err.msg, "dt: 0.0001 s is above the safe step for the hertz_mindlin contact between "
                                    "grains of radius 0.0025 m and 0.0025 m"));
    assert_non_null(strstr(err.msg, "its critical time is 0.000153 s, so use dt <= 3.06e-05 s (20 % of it)"));
    td_error_clear(&err);
    td_particles *ps = deposit_create(&spec, 3e-5, &soil, &pair, &err);
    assert_non_null(ps);
    assert_int_equal(particles_check_dt(ps, &err), TD_OK);
    particles_destroy(ps);
}

static void test_deposit_prepare_cuts_and_resettles(void **s)
{
    (void)s;
    td_deposit_spec spec = small_spec();
    spec.height = 0.03;
    td_material soil = {2500.0, 5e6, 0.3};
    td_dem_pair_spec pair = {.restitution = 0.5, .friction = 0.5};
    td_error err = {0};
    td_bed bed;
    td_particles *ps = deposit_prepare(&spec, small_dt, &soil, &pair, NULL, 0.02, 0.02, &bed, &err);
    assert_non_null(ps);
    /* every centre at or below the cut (plus what 20 ms of settling can lift: nothing) */
    for (int i = 0; i < bed.count; ++i) assert_true(bed.x[i].z <= 0.02 + 1e-4);
    assert_int_equal(particles_count(ps), bed.count);
    assert_true(bed.count > 0 && bed_top(&bed) <= 0.02 + 2.5e-3 + 1e-4);
    particles_destroy(ps);
    bed_free(&bed);
    /* a bed file that is not there is bad input, not a crash */
    ps = deposit_prepare(&spec, small_dt, &soil, &pair, "/nonexistent/x.bed", 0.0, 0.0, &bed, &err);
    assert_null(ps);
    assert_non_null(strstr(err.msg, "/nonexistent/x.bed: cannot open bed file"));
    bed_free(&bed);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bed_round_trip),
        cmocka_unit_test(test_bed_refuses_truncated),
        cmocka_unit_test(test_bed_refuses_corrupt),
        cmocka_unit_test(test_bed_refuses_wrong_version),
        cmocka_unit_test(test_bed_refuses_bad_radius),
        cmocka_unit_test(test_bed_porosity_simple_cubic),
        cmocka_unit_test(test_bed_coordination_simple_cubic),
        cmocka_unit_test(test_deposit_settles_a_random_packing),
        cmocka_unit_test(test_deposit_is_a_function_of_its_spec),
        cmocka_unit_test(test_deposit_refuses_bad_spec),
        cmocka_unit_test(test_bed_cut_and_load),
        cmocka_unit_test(test_deposit_refuses_a_step_above_the_grains_critical_time),
        cmocka_unit_test(test_deposit_prepare_cuts_and_resettles),
        cmocka_unit_test(test_case_soilbin_settle_loads),
        cmocka_unit_test(test_case_soilbin_bad_input),
    };
    return cmocka_run_group_tests_name("bed", tests, setup, teardown);
}

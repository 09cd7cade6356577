/* tests/test_calibrate.c: `trackdem calibrate` (src/study/calibrate*.c, src/io/calibrate_file.c,
 * docs/calibrate.md): the fits recover known parameters from exact synthetic curves and their 95 %
 * intervals hold the truth under noise; bad SOIL.json files give exit 2 naming the file and the
 * JSON path, writing nothing; and a tiny end-to-end calibration (--quick) writes a preset that a
 * case reads as its terrain.soil, with physically sane values; the 5-shoe segment under a wheel on
 * the continuum balances its loads and pulls Wong's closed form, and its bad options give exit 2;
 * the grousered shear plate on the continuum gives its preset's c, phi and K back through both of
 * its fits, and a bed of another design is refused by --reuse-beds.
 */
#include "test_scratch.h"
#include "test_util.h"

#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cJSON.h>

#include "core/core.h"
#include "io/case.h"
#include "study/calibrate_fit.h"
#include "study/calibrate_segment.h"
#include "study/calibrate_shear_plate.h"
#include "study/calibrate_shoe.h"
#include "terrain/terrain.h"

#define DEG (TD_PI / 180.0)

static int setup(void **state)
{
    (void)state;
    return scratch_make("trackdem_calibrate");
}

static int teardown(void **state)
{
    (void)state;
    return scratch_remove();
}

/* a standard normal draw (Box-Muller) from the seeded generator */
static double gauss(td_rng *r)
{
    double u = td_rng_uniform(r, 1e-12, 1.0), v = td_rng_uniform(r, 0.0, 1.0);
    return sqrt(-2.0 * log(u)) * cos(2.0 * TD_PI * v);
}

enum { NB = 3 * 40 };
static const double widths[3] = {0.02, 0.03, 0.045};

/* Bekker curves at three widths, z from 0.5 to 15 mm, with relative noise rel (0: exact) */
static void bekker_data(double k_c, double k_phi, double n, double rel, uint64_t seed, double *b, double *z, double *p)
{
    td_rng r = td_rng_seed(seed);
    for (int k = 0; k < 3; ++k)
        for (int i = 0; i < 40; ++i) {
            int m = 40 * k + i;
            b[m] = widths[k];
            z[m] = 0.5e-3 + 14.5e-3 * i / 39.0;
            p[m] = calibrate_bekker(k_c, k_phi, n, b[m], z[m]) * (1.0 + rel * gauss(&r));
        }
}

static void test_calibrate_bekker_recovers_exact_curves(void **state)
{
    (void)state;
    double b[NB], z[NB], p[NB];
    /* Wong's LETE sand and a cohesive soil, the first with k_c/b well below k_phi, the second above */
    const double truth[2][3] = {{102e3, 5301e3, 0.79}, {13.19e3, 69.2e3, 0.5}};
    for (int t = 0; t < 2; ++t) {
        bekker_data(truth[t][0], truth[t][1], truth[t][2], 0.0, 1, b, z, p);
        td_fit_result f;
        td_error err = {0};
        assert_int_equal(calibrate_fit_bekker(b, z, p, NB, false, &f, &err), TD_OK);
        assert_true(f.converged);
        assert_close(f.x[0], truth[t][0], 1e-6, 0.0);
        assert_close(f.x[1], truth[t][1], 1e-6, 0.0);
        assert_close(f.x[2], truth[t][2], 1e-6, 0.0);
    }
}

/* The 95 % intervals hold the truth about 95 % of the time: 200 noisy data sets (5 % relative
   noise, fixed seeds), the share of intervals that hold each parameter within [0.88, 0.99] (the
   binomial spread at n = 200 is +-0.015; k_c from 0.85: relative noise is not of equal variance, which
   the interval assumes, and k_c's measured 0.89 shows it),
   and the intervals are not so wide as to hold everything (below half the value). */
static void test_calibrate_bekker_interval_holds_truth_under_noise(void **state)
{
    (void)state;
    double b[NB], z[NB], p[NB];
    const double t[3] = {13.19e3, 692.15e3, 0.5};
    int hold[3] = {0};
    const int sets = 200;
    for (int seed = 1; seed <= sets; ++seed) {
        bekker_data(t[0], t[1], t[2], 0.05, (uint64_t)seed, b, z, p);
        td_fit_result f;
        td_error err = {0};
        assert_int_equal(calibrate_fit_bekker(b, z, p, NB, false, &f, &err), TD_OK);
        for (int k = 0; k < 3; ++k) {
            assert_true(f.ci95[k] > 0.0 && f.ci95[k] < 0.5 * fabs(t[k]));
            hold[k] += fabs(f.x[k] - t[k]) <= f.ci95[k];
        }
    }
    print_message("coverage k_c %.3f k_phi %.3f n %.3f\n", hold[0] / (double)sets, hold[1] / (double)sets,
                  hold[2] / (double)sets);
    for (int k = 0; k < 3; ++k) assert_true(hold[k] >= (k ? 0.88 : 0.85) * sets && hold[k] <= 0.99 * sets);
}

static void test_calibrate_bekker_kc_held_at_zero(void **state)
{
    (void)state;
    double b[NB], z[NB], p[NB];
    bekker_data(0.0, 1528.43e3, 1.1, 0.0, 1, b, z, p);
    td_fit_result f;
    td_error err = {0};
    assert_int_equal(calibrate_fit_bekker(b, z, p, NB, true, &f, &err), TD_OK);
    assert_true(f.x[0] == 0.0 && f.ci95[0] == 0.0);
    assert_close(f.x[1], 1528.43e3, 1e-6, 0.0);
    assert_close(f.x[2], 1.1, 1e-6, 0.0);
    /* one width cannot separate k_c from k_phi */
    assert_int_equal(calibrate_fit_bekker(b, z, p, 40, false, &f, &err), TD_ERR_INPUT);
    assert_non_null(strstr(err.msg, "need at least 2"));
}

static void test_calibrate_mohr_coulomb_recovers_c_phi(void **state)
{
    (void)state;
    double s[5] = {1e3, 2e3, 4e3, 6e3, 8e3}, tau[5];
    for (int i = 0; i < 5; ++i) tau[i] = 800.0 + s[i] * tan(28.0 * DEG);
    td_fit_result f;
    td_error err = {0};
    assert_int_equal(calibrate_fit_mohr_coulomb(s, tau, 5, &f, &err), TD_OK);
    assert_close(f.x[0], 800.0, 1e-8, 1e-6);
    assert_close(f.x[1], 28.0 * DEG, 1e-8, 0.0);
    /* a cohesionless soil: c = 0 found (its scale must not be 0) */
    for (int i = 0; i < 5; ++i) tau[i] = s[i] * tan(24.0 * DEG);
    assert_int_equal(calibrate_fit_mohr_coulomb(s, tau, 5, &f, &err), TD_OK);
    assert_close(f.x[0], 0.0, 0.0, 1e-6);
    assert_close(f.x[1], 24.0 * DEG, 1e-8, 0.0);
    /* noise: the interval holds the truth */
    td_rng r = td_rng_seed(7);
    for (int i = 0; i < 5; ++i) tau[i] = 800.0 + s[i] * tan(28.0 * DEG) + 60.0 * gauss(&r);
    assert_int_equal(calibrate_fit_mohr_coulomb(s, tau, 5, &f, &err), TD_OK);
    assert_true(fabs(f.x[0] - 800.0) <= f.ci95[0] && f.ci95[0] > 0.0);
    assert_true(fabs(f.x[1] - 28.0 * DEG) <= f.ci95[1] && f.ci95[1] < 10.0 * DEG);
    assert_int_equal(calibrate_fit_mohr_coulomb(s, tau, 2, &f, &err), TD_ERR_INPUT);
}

/* exact curves at three asymptotes give K; with noise (40 Pa), over 200 data sets, the 95 %
   interval holds K in 88-99 % of them */
static void test_calibrate_janosi_recovers_K(void **state)
{
    (void)state;
    enum { N = 3 * 60 };
    double j[N], tau[N], tm[N];
    const double tmax[3] = {900.0, 1600.0, 3000.0}, K = 1.8e-3;
    td_rng r = td_rng_seed(3);
    int hold = 0;
    const int sets = 200;
    for (int pass = 0; pass <= sets; ++pass) {
        for (int k = 0; k < 3; ++k)
            for (int i = 0; i < 60; ++i) {
                int m = 60 * k + i;
                j[m] = 8e-3 * (i + 1) / 60.0;
                tm[m] = tmax[k];
                tau[m] = calibrate_janosi(tmax[k], K, j[m]) + (pass ? 40.0 * gauss(&r) : 0.0);
            }
        td_fit_result f;
        td_error err = {0};
        assert_int_equal(calibrate_fit_janosi(j, tau, tm, N, &f, &err), TD_OK);
        if (pass == 0) {
            assert_close(f.x[0], K, 1e-8, 0.0);
        } else {
            assert_true(f.ci95[0] > 0.0 && f.ci95[0] < 0.2 * K);
            hold += fabs(f.x[0] - K) <= f.ci95[0];
        }
    }
    print_message("coverage K %.3f\n", hold / (double)sets);
    assert_true(hold >= 0.88 * sets && hold <= 0.99 * sets);
}

/* The Bevameter's joint fit: exact curves tau = (c + sigma tan phi)(1 - e^(-j/K)) at three normal
   stresses (sigma varying along each curve as a servo's measured load does) give c, phi and K back;
   with noise the 95 % intervals hold each in 88-99 % of 200 data sets, as the other fits'. */
static void test_calibrate_shear_plate_fit_recovers_c_phi_K(void **state)
{
    (void)state;
    enum { N = 3 * 60 };
    double j[N], tau[N], sg[N];
    const double sig0[3] = {1500.0, 3000.0, 4500.0}, c = 450.0, phi = 12.0 * DEG, K = 5e-3;
    td_rng r = td_rng_seed(7);
    int hold[3] = {0, 0, 0};
    const int sets = 200;
    for (int pass = 0; pass <= sets; ++pass) {
        for (int k = 0; k < 3; ++k)
            for (int i = 0; i < 60; ++i) {
                int m = 60 * k + i;
                j[m] = 60e-3 * (i + 0.5) / 60.0;
                sg[m] = sig0[k] * (0.9 + 0.1 * cos(0.3 * i));
                tau[m] = calibrate_janosi(c + sg[m] * tan(phi), K, j[m]) + (pass ? 40.0 * gauss(&r) : 0.0);
            }
        td_fit_result f;
        td_error err = {0};
        assert_int_equal(calibrate_fit_shear_plate(j, tau, sg, N, &f, &err), TD_OK);
        if (pass == 0) {
            assert_close(f.x[0], c, 1e-6, 0.0);
            assert_close(f.x[1], phi, 1e-6, 0.0);
            assert_close(f.x[2], K, 1e-6, 0.0);
        } else {
            const double truth[3] = {c, phi, K};
            for (int q = 0; q < 3; ++q) hold[q] += fabs(f.x[q] - truth[q]) <= f.ci95[q];
        }
    }
    print_message("coverage c %.3f phi %.3f K %.3f\n", hold[0] / (double)sets, hold[1] / (double)sets,
                  hold[2] / (double)sets);
    for (int q = 0; q < 3; ++q) assert_true(hold[q] >= 0.88 * sets && hold[q] <= 0.99 * sets);
}

/* tests/bad/calibrate/<name>.json: exit 2, stderr names the file and the message after "expect: "
   of its why, and the --out folder is not made. */
static void test_calibrate_bad_soil_files_exit_2(void **state)
{
    (void)state;
    DIR *d = opendir("tests/bad/calibrate");
    assert_non_null(d);
    int files = 0;
    for (struct dirent *e; (e = readdir(d));) {
        size_t len = strlen(e->d_name);
        if (len < 6 || strcmp(e->d_name + len - 5, ".json") != 0) continue;
        char path[512], args[1200], errp[600], outd[600];
        snprintf(path, sizeof path, "tests/bad/calibrate/%s", e->d_name);
        char *text = scratch_slurp(path);
        assert_non_null(text);
        const char *ex = strstr(text, "expect: ");
        assert_non_null(ex);
        ex += 8;
        char expect[256];
        snprintf(expect, sizeof expect, "%.*s", (int)strcspn(ex, "\""), ex);
        snprintf(outd, sizeof outd, "%s/out_%s", scratch, e->d_name);
        snprintf(args, sizeof args, "calibrate %s --quick --quiet --out '%s'", path, outd);
        int rc = scratch_trackdem(args);
        snprintf(errp, sizeof errp, "%s/err.txt", scratch);
        char *msg = scratch_slurp(errp);
        struct stat st;
        bool wrote = stat(outd, &st) == 0;
        char prefix[600];
        snprintf(prefix, sizeof prefix, "trackdem: error: %s: ", path);
        if (rc != 2 || !msg || !strstr(msg, expect) || strncmp(msg, prefix, strlen(prefix)) != 0 || wrote) {
            print_error("%s: exit %d, wrote %d\n  got:    %s  wanted: %s\n", path, rc, wrote, msg ? msg : "", expect);
            fail();
        }
        free(msg);
        free(text);
        ++files;
    }
    closedir(d);
    assert_true(files >= 5);
}

/* The quick calibration end to end: exit 0, a preset that a case includes as its terrain, with
   sane values for a cohesionless bed of mu = 0.5 spheres. The bounds are physics, not this run's
   numbers: phi of frictional sphere packings (mu = 0.5) is 20-40 deg in shear tests (Chung & Ooi,
   LIGGGHTS' and EDEM's calibrations report 22-35), no cohesion beyond a small fraction of the
   stresses tested (the grains have none), the box's K of the order of a grain size (0.1-10 mm), n in
   (0.2, 2), and a plate pressure at 8 mm on a 30 mm strip (from the preset) between 0.3 and 30 kPa. */
static void test_calibrate_quick_end_to_end_preset_loads(void **state)
{
    (void)state;
    char args[1200], outd[600];
    snprintf(outd, sizeof outd, "%s/quick", scratch);
    snprintf(args, sizeof args, "calibrate cases/calibrate/soilbin_sand.json --quick --quiet --threads 1 --out '%s'", outd);
    double t0 = td_wall_time();
    int rc = scratch_trackdem(args);
    double wall = td_wall_time() - t0;
    if (rc != 0) {
        char errp[600];
        snprintf(errp, sizeof errp, "%s/err.txt", scratch);
        char *msg = scratch_slurp(errp);
        print_error("calibrate --quick: exit %d: %s\n", rc, msg ? msg : "");
        free(msg);
        fail();
    }
    print_message("calibrate --quick took %.1f s\n", wall);
    /* a case that takes the preset as its terrain */
    char casep[700];
    snprintf(casep, sizeof casep, "%s/plate_on_preset.json", scratch);
    FILE *f = fopen(casep, "w");
    assert_non_null(f);
    fprintf(f, "{\"name\": \"plate_on_preset\", \"include\": \"quick/soil_preset.json\", \"dt\": \"1e-4 s\", "
               "\"duration\": \"0.01 s\"}\n");
    fclose(f);
    td_case c;
    td_error err = {0};
    if (case_load(casep, NULL, 0, &c, &err) != TD_OK) {
        print_error("%s\n", err.msg);
        fail();
    }
    assert_non_null(c.terrain);
    assert_true(c.terrain->has_soil);
    const td_soil_params *s = &c.terrain->soil.params;
    print_message("preset: k_c %.4g k_phi %.4g n %.3f c %.4g phi %.2f deg K %.3g mm\n", s->k_c, s->k_phi, s->n, s->c,
                  s->phi / DEG, 1e3 * s->K);
    assert_true(s->k_c >= 0.0 && s->k_phi >= 0.0 && s->k_c + s->k_phi > 0.0);
    assert_true(s->n > 0.2 && s->n < 2.0);
    assert_true(s->phi > 20.0 * DEG && s->phi < 40.0 * DEG);
    assert_true(s->c >= 0.0 && s->c < 0.3 * 1e3);
    double p8 = calibrate_bekker(s->k_c, s->k_phi, s->n, 0.03, 0.008);
    assert_true(p8 > 300.0 && p8 < 30e3);
    /* the box's K: a confined sample on its imposed plane mobilises within a few grain diameters */
    char jp[700];
    snprintf(jp, sizeof jp, "%s/calibrate.json", outd);
    char *jtext = scratch_slurp(jp);
    assert_non_null(jtext);
    cJSON *root = cJSON_Parse(jtext);
    free(jtext);
    assert_non_null(root);
    const cJSON *fits = cJSON_GetObjectItemCaseSensitive(root, "fits");
    const cJSON *kb = cJSON_GetObjectItemCaseSensitive(
        cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(fits, "janosi"), "shear_modulus_K"), "value");
    assert_true(cJSON_IsNumber(kb));
    assert_true(kb->valuedouble > 1e-4 && kb->valuedouble < 1e-2);
    assert_true(fabs(s->K - kb->valuedouble) <= 1e-8 * kb->valuedouble);  /* soil_preset.json's is the box's */
    /* the shear plate's preset loads as a terrain too: its Bekker is the plate test's, its strength
       that of a grousered plate on the grains (not above the soil's own at the stresses tested), its
       K of the scale of centimetres at most (--quick's short, fast drag resolves it poorly) */
    snprintf(casep, sizeof casep, "%s/plate_on_shear_plate_preset.json", scratch);
    f = fopen(casep, "w");
    assert_non_null(f);
    fprintf(f, "{\"name\": \"plate_on_preset2\", \"include\": \"quick/soil_preset_shear_plate.json\", "
               "\"dt\": \"1e-4 s\", \"duration\": \"0.01 s\"}\n");
    fclose(f);
    td_case c2;
    if (case_load(casep, NULL, 0, &c2, &err) != TD_OK) {
        print_error("%s\n", err.msg);
        fail();
    }
    const td_soil_params *s2 = &c2.terrain->soil.params;
    print_message("shear plate preset: c %.4g Pa phi %.2f deg K %.3g mm (the box's: c %.4g phi %.2f K %.3g mm)\n", s2->c,
                  s2->phi / DEG, 1e3 * s2->K, s->c, s->phi / DEG, 1e3 * s->K);
    assert_true(s2->k_phi == s->k_phi && s2->n == s->n && s2->k_c == s->k_c);
    assert_true(s2->c >= 0.0 && s2->phi >= 0.0 && s2->phi < 40.0 * DEG);
    assert_true(s2->c + 3e3 * tan(s2->phi) <= 1.1 * (s->c + 3e3 * tan(s->phi)));
    assert_true(s2->K > 1e-4 && s2->K < 0.1);
    case_free(&c2);
    cJSON_Delete(root);
    case_free(&c);
    /* the outputs named in --help */
    const char *files[] = {"calibrate.json", "plate.csv", "shear.csv", "shear_plate.csv", "plate.bed", "shear.bed",
                           "shear_plate.bed"};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; ++i) {
        char p[800];
        struct stat st;
        snprintf(p, sizeof p, "%s/%s", outd, files[i]);
        assert_int_equal(stat(p, &st), 0);
    }
    /* the default design with --reuse-beds in the quick run's folder: its beds are another bin's,
       refused (exit 2, naming the bed and both bins) instead of run */
    snprintf(args, sizeof args, "calibrate cases/calibrate/soilbin_sand.json --reuse-beds --quiet --out '%s'", outd);
    assert_int_equal(scratch_trackdem(args), 2);
    char errp[600];
    snprintf(errp, sizeof errp, "%s/err.txt", scratch);
    char *msg = scratch_slurp(errp);
    assert_non_null(msg);
    print_message("%s", msg ? msg : "");
    assert_non_null(strstr(msg ? msg : "", "plate.bed: --reuse-beds: this bed was made in a 0.12 x 0.03 m bin, this test's is 0.2 x "
                                "0.05 m"));
    free(msg);
}

/* The committed preset (cases/calibrate/soilbin_sand_preset.json, from the default calibration) in
   use: cases/calibrate/plate_on_soilbin_sand.json's 3 kPa plate comes to rest at Bekker's sinkage of
   the preset's parameters, (p / (k_c/b + k_phi))^(1/n) with b = 2A/P, within 1 %. */
static void test_calibrate_committed_preset_plate_case(void **state)
{
    (void)state;
    const char *path = "cases/calibrate/plate_on_soilbin_sand.json";
    td_case c;
    td_error err = {0};
    if (case_load(path, NULL, 0, &c, &err) != TD_OK) {
        print_error("%s\n", err.msg);
        fail();
    }
    const td_soil_params *s = &c.terrain->soil.params;
    double b = 2.0 * 0.08 * 0.05 / (2.0 * (0.08 + 0.05)), p = 1.2232 * 9.81 / (0.08 * 0.05);
    double z = pow(p / (s->k_c / b + s->k_phi), 1.0 / s->n);
    case_free(&c);
    char args[1200], sum[800];
    snprintf(args, sizeof args, "run %s --out '%s/pos' --threads 1 --quiet", path, scratch);
    assert_int_equal(scratch_trackdem(args), 0);
    snprintf(sum, sizeof sum, "%s/pos/summary.json", scratch);
    char *text = scratch_slurp(sum);
    assert_non_null(text);
    cJSON *root = cJSON_Parse(text);
    free(text);
    const cJSON *m = cJSON_GetObjectItem(cJSON_GetObjectItem(cJSON_GetObjectItem(root, "sensors"), "plate_z"), "mean");
    assert_true(cJSON_IsNumber(m));
    double sink = 0.005 - m->valuedouble; /* the plate's bottom: centre less its half thickness */
    print_message("plate sinks %.4f mm, Bekker %.4f mm\n", 1e3 * sink, 1e3 * z);
    assert_close(sink, z, 0.01, 0.0);
    cJSON_Delete(root);
}

/* The segment on the continuum (the committed preset, a short drag: slips of a 0.1 m contact
   length, j to 40 mm, so that the smallest mean spans 5 records), the checks its physics gives:
   * at the end of the press the row is at rest (sinking at under 10 mm/s with a 0.2 kg shoe's
     inertia), so the soil carries the wheel's measured load plus the shoes' weight: within 1 %
     (measured 0.1 %); a soil force summed from the wrong bodies (the wheel's contact missing, or
     the grains' accessor on the continuum) is off by the wheel's load;
   * the servo has brought the wheel's load within 10 % of its target (its time constant is 0.06-0.09
     s of the 0.4 s press: measured 4.6 % short);
   * the pull at every slip is Wong's closed form for the row's plan area and the run's measured
     load, (A c + W tan phi)[1 - K/(i l)(1 - exp(-i l/K))], within 6 % (the shoes cross the 2.5 mm
     nodes, 32 or 33 under each 80 mm plate, and the grousers' faces add some: measured +2-3 %);
   * pull and sinkage grow with the slip. */
/* The committed preset copied into the scratch folder (a cross-validation run writes its terrain
   case beside its preset); its path into preset. */
static void committed_preset_in_scratch(char *preset, size_t size)
{
    snprintf(preset, size, "%s/soil_preset.json", scratch);
    char *text = scratch_slurp("cases/calibrate/soilbin_sand_preset.json");
    assert_non_null(text);
    FILE *f = fopen(preset, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    free(text);
}

static void test_calibrate_segment_continuum_balances_and_wong(void **state)
{
    (void)state;
    td_calibrate_spec s;
    td_error err = {0};
    assert_int_equal(calibrate_file_load("cases/calibrate/soilbin_sand.json", &s, &err), TD_OK);
    double g_z = fabs(s.soil.deposit.gravity.z);
    td_segment_spec g = td_segment_spec_default(s.plate.bin_width, g_z);
    g.shoe.contact_length = 0.1;
    td_lab_options o = {.threads = 1, .quiet = true};
    char preset[600];
    committed_preset_in_scratch(preset, sizeof preset);
    td_shoe_result r;
    td_status st = calibrate_segment_run(&s, &o, preset, &g, TD_SEGMENT_CONTINUUM, &r, &err);
    if (st != TD_OK) print_error("%s\n", err.msg);
    assert_int_equal(st, TD_OK);
    const td_shoe_run *R = &r.continuum;
    double weight = g.count * g.shoe_mass * g_z;
    print_message("segment at rest: soil %.3f N, wheel %.3f N + weight %.3f N (target %.3f N)\n", R->press_load,
                  R->press_wheel, weight, g.wheel_load);
    assert_close(R->press_load, R->press_wheel + weight, 0.01, 0.0);
    assert_close(R->press_wheel, g.wheel_load, 0.10, 0.0);
    for (int k = 0; k < TD_SHOE_SLIPS; ++k) {
        print_message("slip %.2f: pull %.3f N, Wong %.3f N, sinkage %.2f mm\n", g.shoe.slips[k], r.pull_cont[k],
                      r.pull_wong[k], 1e3 * r.sink_cont[k]);
        assert_close(r.pull_cont[k], r.pull_wong[k], 0.06, 0.0);
        if (k > 0) assert_true(r.pull_cont[k] > r.pull_cont[k - 1] && r.sink_cont[k] > r.sink_cont[k - 1]);
    }
    calibrate_shoe_free(&r);
}

/* Bad segment options: exit 2, one message naming the option and what it expects, nothing made. */
/* The grousered shear plate on the continuum of the committed preset: its servo holds each normal
   stress, and Janosi's K fitted to its curves (the fit calibrate runs on the grains' curves, with
   the preset's c and phi) is the preset's own K back. A plate area, load or asymptote taken wrongly
   (the soil's width, the target instead of the measured load, another phi) moves the fitted K. */
static void test_calibrate_shear_plate_continuum_recovers_K(void **state)
{
    (void)state;
    td_calibrate_spec s;
    td_error err = {0};
    assert_int_equal(calibrate_file_load("cases/calibrate/soilbin_sand.json", &s, &err), TD_OK);
    assert_true(s.shear_plate.enabled && s.shear_plate.stress_count >= 3);
    s.shear_plate.displacement = 0.04;
    char preset[600];
    committed_preset_in_scratch(preset, sizeof preset);
    td_shoe_test_spec S = calibrate_shear_plate_shoe(&s.shear_plate, 3e3);
    td_case c;
    assert_int_equal(calibrate_shoe_terrain(&s, &S, preset, 0.5, &c, &err), TD_OK);
    td_soil_params sp = c.terrain->soil.params;
    case_free(&c);
    td_lab_options o = {.threads = 1, .quiet = true};
    td_shear_plate_record rec[TD_CALIB_STRESSES_MAX];
    td_status st = calibrate_shear_plate_continuum(&s, &o, preset, rec, &err);
    if (st != TD_OK) print_error("%s\n", err.msg);
    assert_int_equal(st, TD_OK);
    for (int k = 0; k < s.shear_plate.stress_count; ++k) {
        const td_shoe_run *u = &rec[k].run;
        print_message("plate at %.4g Pa: mean load %.4g Pa, tau %.4g Pa at %.3g mm, sinkage %.2f mm\n",
                      rec[k].sigma_target, rec[k].sigma_mean, u->pull[u->count - 1] / rec[k].area, 1e3 * u->j[u->count - 1],
                      1e3 * u->sinkage[u->count - 1]);
        assert_close(rec[k].sigma_mean, rec[k].sigma_target, 0.10, 0.0);
    }
    td_fit_result fit;
    assert_int_equal(calibrate_shear_plate_fit_K(rec, s.shear_plate.stress_count, sp.c, sp.phi, &fit, &err), TD_OK);
    print_message("K fitted %.4g mm (95 %% +- %.2g), the preset's %.4g mm; R^2 %.4f\n", 1e3 * fit.x[0], 1e3 * fit.ci95[0],
                  1e3 * sp.K, fit.r2);
    assert_close(fit.x[0], sp.K, 0.05, 0.0);
    /* the Bevameter's fit of the same curves: the preset's strength and K, all three from the plate */
    td_fit_result bev;
    assert_int_equal(calibrate_shear_plate_fit_bevameter(rec, s.shear_plate.stress_count, &bev, &err), TD_OK);
    print_message("Bevameter fit: c %.4g Pa, phi %.3f deg, K %.4g mm; the preset's c %.4g Pa, phi %.3f deg\n", bev.x[0],
                  bev.x[1] / DEG, 1e3 * bev.x[2], sp.c, sp.phi / DEG);
    assert_true(fabs(bev.x[0] - sp.c) < 0.02 * 3e3 * tan(sp.phi));  /* 2 % of the strength at 3 kPa */
    assert_close(bev.x[1], sp.phi, 0.02, 0.0);
    assert_close(bev.x[2], sp.K, 0.05, 0.0);
    calibrate_shear_plate_free(rec, s.shear_plate.stress_count);
}

/* The single shoe on the committed preset's continuum alone (--shoe --continuum-only): its pull at
   each slip is Wong's (A c + W tan phi)[1 - K/(il)(1 - e^(-il/K))] of its measured load within 4 %
   (measured 0.4-1.8 %: the nodes under the shoe change between 32 and 33 as it moves), pull and
   sinkage grow with slip, and the DEM side stays empty. */
static void test_calibrate_shoe_continuum_only_pulls_wong(void **state)
{
    (void)state;
    td_calibrate_spec s;
    td_error err = {0};
    assert_int_equal(calibrate_file_load("cases/calibrate/soilbin_sand.json", &s, &err), TD_OK);
    char preset[600];
    committed_preset_in_scratch(preset, sizeof preset);
    td_shoe_test_spec S = td_shoe_test_spec_default();
    td_lab_options o = {.threads = 1, .quiet = true};
    td_shoe_result r;
    td_status st = calibrate_shoe_run(&s, &o, preset, &S, true, &r, &err);
    if (st != TD_OK) print_error("%s\n", err.msg);
    assert_int_equal(st, TD_OK);
    assert_int_equal(r.dem.count, 0);
    for (int k = 0; k < TD_SHOE_SLIPS; ++k) {
        print_message("slip %.2f: pull %.3f N, Wong %.3f N, sinkage %.2f mm\n", S.slips[k], r.pull_cont[k],
                      r.pull_wong[k], 1e3 * r.sink_cont[k]);
        assert_close(r.pull_cont[k], r.pull_wong[k], 0.04, 0.0);
        if (k > 0) assert_true(r.pull_cont[k] > r.pull_cont[k - 1] && r.sink_cont[k] > r.sink_cont[k - 1]);
    }
    assert_true(isfinite(r.mckyes_draught) && r.mckyes_draught > 0.0);
    calibrate_shoe_free(&r);
}

static void test_calibrate_segment_bad_options_exit_2(void **state)
{
    (void)state;
    const char *cases[][2] = {
        {"--segment --shoes 1", "--shoes: expected an integer from 2 to 20, got '1'"},
        {"--segment --shoes five", "--shoes: expected an integer from 2 to 20, got 'five'"},
        {"--segment --wheel-load '5 m'", "--wheel-load '5 m': 'm' is a length (m), expected a force (N)"},
        {"--segment --wheel-load -3", "--wheel-load: expected a positive force, got '-3'"},
        {"--segment --bed-height 0", "--bed-height: expected a length in (0, 0.5 m], got '0'"},
        {"--segment --bed-height '2 N'", "--bed-height '2 N': 'N' is a force (N), expected a length (m)"},
        {"--shoes 3", "--shoes, --wheel-load and --bed-height go with --segment"},
        {"--continuum-only", "--continuum-only goes with --shoe or --segment"},
        {"--shoe --segment", "--shoe and --segment are two runs: give one"},
        /* the cross-validations need an earlier calibration's preset in DIR; without one, no empty DIR */
        {"--segment", "no preset: run 'trackdem calibrate"},
        {"--shoe", "no preset: run 'trackdem calibrate"},
        {"--shoe --preset /nonexistent/soil_preset.json", "--shoe --preset: /nonexistent/soil_preset.json: cannot open"},
        {"--preset cases/calibrate/soilbin_sand_preset.json", "--preset goes with --shoe or --segment"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        char args[1200], errp[600], outd[600];
        snprintf(outd, sizeof outd, "%s/seg_bad_%zu", scratch, i);
        snprintf(args, sizeof args, "calibrate cases/calibrate/soilbin_sand.json --quiet --out '%s' %s", outd,
                 cases[i][0]);
        int rc = scratch_trackdem(args);
        snprintf(errp, sizeof errp, "%s/err.txt", scratch);
        char *msg = scratch_slurp(errp);
        struct stat st;
        bool made = stat(outd, &st) == 0;
        if (rc != 2 || !msg || !strstr(msg, cases[i][1]) || made) {
            print_error("%s: exit %d, made %d\n  got:    %s  wanted: %s\n", cases[i][0], rc, made, msg ? msg : "",
                        cases[i][1]);
            fail();
        }
        free(msg);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_calibrate_bekker_recovers_exact_curves),
        cmocka_unit_test(test_calibrate_bekker_interval_holds_truth_under_noise),
        cmocka_unit_test(test_calibrate_bekker_kc_held_at_zero),
        cmocka_unit_test(test_calibrate_mohr_coulomb_recovers_c_phi),
        cmocka_unit_test(test_calibrate_janosi_recovers_K),
        cmocka_unit_test(test_calibrate_shear_plate_fit_recovers_c_phi_K),
        cmocka_unit_test(test_calibrate_bad_soil_files_exit_2),
        cmocka_unit_test(test_calibrate_quick_end_to_end_preset_loads),
        cmocka_unit_test(test_calibrate_committed_preset_plate_case),
        cmocka_unit_test(test_calibrate_segment_continuum_balances_and_wong),
        cmocka_unit_test(test_calibrate_shear_plate_continuum_recovers_K),
        cmocka_unit_test(test_calibrate_shoe_continuum_only_pulls_wong),
        cmocka_unit_test(test_calibrate_segment_bad_options_exit_2),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}

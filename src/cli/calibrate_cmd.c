/* src/cli/calibrate_cmd.c: `trackdem calibrate SOIL.json [--out DIR] [--threads N] [--quick]
 * [--reuse-beds] [--shoe | --segment [--shoes N] [--wheel-load F] [--bed-height H]] [--continuum-only]
 * [--preset FILE] [--quiet]`
 * (src/study/calibrate.h, docs/calibrate.md). */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "io/output.h"
#include "io/units.h"
#include "study/calibrate.h"
#include "study/calibrate_segment.h"
#include "study/calibrate_shoe.h"

static void calibrate_help(FILE *f)
{
    fprintf(f,
            "usage: trackdem calibrate SOIL.json [--out DIR] [--threads N] [--quick] [--reuse-beds]\n"
            "                          [--shoe | --segment [--shoes N] [--wheel-load F] [--bed-height H]]\n"
            "                          [--continuum-only] [--preset FILE] [--quiet]\n\n"
            "Virtual soil tests on a DEM soil, fitted to the continuum terrain's parameters (docs/calibrate.md):\n"
            "  plate sinkage  a rigid strip plate pressed at constant speed into a bed, at 3 or more widths\n"
            "                 (plane strain: the bin is periodic across the plate); Bekker p = (k_c/b + k_phi) z^n\n"
            "                 fitted over all widths jointly\n"
            "  direct shear   lower box fixed, ring and lid moved along x, the lid force-controlled (a servo) at\n"
            "                 3 or more normal stresses; Mohr-Coulomb c, phi through the peak stresses, Janosi K\n"
            "                 of tau = (c + sigma tan phi)(1 - exp(-j/K)) over all curves\n"
            "  shear plate    (optional \"shear_plate\") a rigid plate with grousers pressed by a servo to each of 3 or\n"
            "                 more normal stresses and dragged: the Bevameter's shear test; c, phi and K of its curves\n"
            "                 jointly go to a second preset, DIR/soil_preset_shear_plate.json (soil_preset.json keeps\n"
            "                 the box's), and calibrate.json has K with the box's c and phi too\n"
            "Fits by GSL nonlinear least squares; 95 %% intervals from the covariance scaled by the residual\n"
            "variance (lower bounds: the records of one test are correlated).\n\n"
            "SOIL.json names a soil-bin case (\"soil\": its materials, soil_bin and dt are the grains tested),\n"
            "optional \"set\" overrides of it (e.g. [\"soil_bin.cohesion=2000\"] for a cohesive variant), and the\n"
            "\"plate\", \"shear\" (and \"shear_plate\") tests' geometry and loading\n"
            "(cases/calibrate/soilbin_sand.json).\n\n"
            "options:\n"
            "  --out DIR      output folder (default out/calibrate_<name>)\n"
            "  --threads N    OpenMP threads of the DEM steps (default 1: the beds hold 1-5 thousand grains, and on a\n"
            "                 busy 2-core machine 2 threads ran a plate test 25 times slower than 1)\n"
            "  --quick        a tiny design for tests (seconds, not physics): plate bin 0.12 x 0.03 m, bed 30 mm,\n"
            "                 widths 15/20/30 mm to 8 mm; shear box 40 x 30 x 30 mm to 4 mm; shear plate 60 mm, two\n"
            "                 grousers, 40 mm of drag in a 0.2 m bin; shorter settling\n"
            "  --reuse-beds   load DIR/plate.bed, DIR/shear.bed (and DIR/shear_plate.bed) when present instead of\n"
            "                 raining new beds\n"
            "  --shoe         instead of calibrating: the cross-validation on DIR/soil_preset.json (written by a\n"
            "                 calibration into DIR first): a grousered shoe (80 mm plate, two 10 mm grousers,\n"
            "                 3 kPa) pressed and dragged 80 mm on the DEM bed and on the continuum, pull and\n"
            "                 sinkage at slips 0.05, 0.1, 0.2, 0.4 of a 0.2 m contact length (shoe.csv,\n"
            "                 shoe_table.csv, plots/shoe.png), and McKyes' soilbin_blade draught with the\n"
            "                 calibrated c and phi (1-3 minutes on 1 thread, 7639 grains)\n"
            "  --segment      instead of calibrating: the same on a track segment: N shoes (default 5) in a row,\n"
            "                 joined by the vehicle track's bushings (the harvester's rubber-band values), under a\n"
            "                 road wheel (a 40 mm radius cylinder over the middle) pressed by a servo with the wheel\n"
            "                 load, then dragged 80 mm by a horizontal tow at its front pin (segment.csv,\n"
            "                 segment_table.csv, plots/segment.png, segment_100mm.bed; 26822 grains, 5-7 min of\n"
            "                 one core, ~11 min on a busy machine)\n"
            "  --shoes N      shoes in the segment, 2 to 20 (default 5)\n"
            "  --wheel-load F the wheel's load, a force (\"50 N\"; a bare number is N; default: 3 kPa of mean\n"
            "                 ground pressure over the shoes' plan area less their weight, 50.2 N for 5 shoes)\n"
            "  --bed-height H the segment's DEM bed depth, a length (default 0.1 m; 0.05 m: the plate bed's)\n"
            "  --continuum-only  with --shoe or --segment: the continuum run alone (seconds; no bed)\n"
            "  --preset FILE  with --shoe or --segment: the continuum's soil (default DIR/soil_preset.json; e.g.\n"
            "                 DIR/soil_preset_shear_plate.json, the shear plate's; McKyes' line then takes its c, phi)\n"
            "  --quiet        no progress lines\n\n"
            "writes into DIR: soil_preset.json (\"terrain\": {\"soil\": {...}}: a case uses it with\n"
            "\"include\": \"DIR/soil_preset.json\"), soil_preset_shear_plate.json (with a shear plate),\n"
            "calibrate.json (fits, intervals, per-test figures),\n"
            "plate.csv, shear.csv, shear_plate.csv, the beds and plots/ (plate_sinkage, shear, shear_plate,\n"
            "mohr_coulomb; gnuplot).\n"
            "The default design of cases/calibrate/soilbin_sand.json (3 plates of 4346 grains, 5 shear tests of 1368,\n"
            "3 shear plate tests of 8727) took 4.6 minutes with --threads 2 on a quiet 2-core machine, 4 with\n"
            "--reuse-beds on 1 thread; progress lines on stderr. exit codes: 0 success, 1 a test or fit failed,\n"
            "2 bad input (file and JSON path).\n");
}

static void calibrate_quick(td_calibrate_spec *s)
{
    td_plate_test_spec *p = &s->plate;
    p->width_count = 3;
    p->widths[0] = 0.015, p->widths[1] = 0.02, p->widths[2] = 0.03;
    p->bin_length = 0.12, p->bin_width = 0.03, p->bed_height = 0.03;
    p->depth = 0.008, p->speed = 0.05;
    td_shear_test_spec *h = &s->shear;
    h->length = 0.04, h->width = 0.03, h->height = 0.03;
    h->displacement = 0.004, h->speed = 0.02, h->consolidation_time = 0.04;
    td_shear_plate_test_spec *g = &s->shear_plate;
    if (g->enabled) {
        g->length = 0.06, g->grousers = 2, g->bin_length = 0.2;
        g->displacement = 0.04, g->speed = 0.1, g->press_time = 0.1, g->servo_speed = 0.1;
    }
    td_deposit_spec *d = &s->soil.deposit;
    if (d->min_time > 0.1) d->min_time = 0.1;
    if (d->max_time > 0.5) d->max_time = 0.5;
}

/* --shoe and --segment: the cross-validation on the preset of an earlier calibration into dir; g
   is the segment, NULL for the single shoe */
static int calibrate_cross_cmd(const td_calibrate_spec *spec, const td_lab_options *o, const char *dir,
                               const char *preset_arg, const td_segment_spec *g, td_segment_soils soils)
{
    const char *what = g ? "segment" : "shoe";
    char preset[700];
    if (preset_arg) snprintf(preset, sizeof preset, "%s", preset_arg);
    else snprintf(preset, sizeof preset, "%s/soil_preset.json", dir);
    FILE *f = fopen(preset, "r");
    if (!f && preset_arg) return cli_usage_error("calibrate --%s --preset: %s: cannot open", what, preset);
    if (!f)
        return cli_usage_error("calibrate --%s: %s: no preset: run 'trackdem calibrate %s --out %s' first", what,
                               preset, spec->path, dir);
    fclose(f);
    if (!o->quiet) fprintf(stderr, "calibrate: the continuum's soil: %s\n", preset);
    td_shoe_test_spec S = td_shoe_test_spec_default();
    td_shoe_result r;
    td_error err = {0};
    td_status st = g ? calibrate_segment_run(spec, o, preset, g, soils, &r, &err)
                     : calibrate_shoe_run(spec, o, preset, &S, soils == TD_SEGMENT_CONTINUUM, &r, &err);
    if (st == TD_OK) st = g ? calibrate_segment_write(dir, g, &r, &err) : calibrate_shoe_write(dir, &S, &r, &err);
    calibrate_shoe_free(&r);
    if (st != TD_OK) {
        fprintf(stderr, "trackdem: error: %s\n", err.msg);
        return st == TD_ERR_INPUT ? TD_EXIT_INPUT : TD_EXIT_RUNTIME;
    }
    printf("wrote %s/%s.csv, %s_table.csv, plots/%s.png\n", dir, what, what, what);
    return TD_EXIT_OK;
}

int cmd_calibrate(int argc, char **argv)
{
    const char *file = NULL, *out = NULL, *preset = NULL;
    td_lab_options o = {.threads = 1};
    bool quick = false, shoe = false, segment = false, continuum_only = false;
    int shoes = 0;
    double wheel_load = 0.0, bed_height = 0.0;
    for (int i = 1; i < argc; ++i) {
        if (cli_is_help(argv[i])) {
            calibrate_help(stdout);
            return TD_EXIT_OK;
        } else if (strcmp(argv[i], "--out") == 0 && i + 1 < argc) {
            out = argv[++i];
        } else if (strcmp(argv[i], "--threads") == 0 && i + 1 < argc) {
            if (!cli_parse_int(argv[++i], &o.threads) || o.threads < 1)
                return cli_usage_error("--threads: expected a positive integer, got '%s'", argv[i]);
        } else if (strcmp(argv[i], "--quick") == 0) {
            quick = true;
        } else if (strcmp(argv[i], "--reuse-beds") == 0) {
            o.reuse_beds = true;
        } else if (strcmp(argv[i], "--shoe") == 0) {
            shoe = true;
        } else if (strcmp(argv[i], "--segment") == 0) {
            segment = true;
        } else if (strcmp(argv[i], "--shoes") == 0 && i + 1 < argc) {
            if (!cli_parse_int(argv[++i], &shoes) || shoes < 2 || shoes > TD_SEGMENT_SHOES_MAX)
                return cli_usage_error("--shoes: expected an integer from 2 to %d, got '%s'", TD_SEGMENT_SHOES_MAX,
                                       argv[i]);
        } else if (strcmp(argv[i], "--wheel-load") == 0 && i + 1 < argc) {
            char why[160];
            if (!units_parse(argv[++i], TD_Q_FORCE, 1.0, &wheel_load, why, sizeof why))
                return cli_usage_error("--wheel-load '%s': %s", argv[i], why);
            if (!(wheel_load > 0.0) || !isfinite(wheel_load))
                return cli_usage_error("--wheel-load: expected a positive force, got '%s'", argv[i]);
        } else if (strcmp(argv[i], "--bed-height") == 0 && i + 1 < argc) {
            char why[160];
            if (!units_parse(argv[++i], TD_Q_LENGTH, 1.0, &bed_height, why, sizeof why))
                return cli_usage_error("--bed-height '%s': %s", argv[i], why);
            if (!(bed_height > 0.0 && bed_height <= 0.5))
                return cli_usage_error("--bed-height: expected a length in (0, 0.5 m], got '%s'", argv[i]);
        } else if (strcmp(argv[i], "--preset") == 0 && i + 1 < argc) {
            preset = argv[++i];
        } else if (strcmp(argv[i], "--continuum-only") == 0) {
            continuum_only = true;
        } else if (strcmp(argv[i], "--quiet") == 0) {
            o.quiet = true;
        } else if (argv[i][0] == '-') {
            return cli_usage_error("calibrate: unknown option '%s' (see 'trackdem calibrate --help')", argv[i]);
        } else if (!file) {
            file = argv[i];
        } else {
            return cli_usage_error("calibrate: one SOIL.json, got '%s' too", argv[i]);
        }
    }
    if (!file) return cli_usage_error("calibrate: expected SOIL.json (see 'trackdem calibrate --help')");
    if (shoe && segment) return cli_usage_error("calibrate: --shoe and --segment are two runs: give one");
    if (!segment && (shoes || wheel_load > 0.0 || bed_height > 0.0))
        return cli_usage_error("calibrate: --shoes, --wheel-load and --bed-height go with --segment");
    if (continuum_only && !shoe && !segment)
        return cli_usage_error("calibrate: --continuum-only goes with --shoe or --segment");
    if (preset && !shoe && !segment) return cli_usage_error("calibrate: --preset goes with --shoe or --segment");
    td_calibrate_spec spec;
    td_error err = {0};
    if (calibrate_file_load(file, &spec, &err) != TD_OK) return cli_usage_error("%s", err.msg);
    if (quick) calibrate_quick(&spec);
    char dir[600];
    if (out) snprintf(dir, sizeof dir, "%s", out);
    else snprintf(dir, sizeof dir, "out/calibrate_%s", spec.name);
    omp_set_num_threads(o.threads);
    o.bed_dir = dir;
    /* --shoe and --segment run on DIR's preset, so DIR is there when they can run (and a missing
       preset leaves no empty DIR behind) */
    if (shoe)
        return calibrate_cross_cmd(&spec, &o, dir, preset, NULL, continuum_only ? TD_SEGMENT_CONTINUUM : TD_SEGMENT_BOTH);
    if (segment) {
        double g = fabs(spec.soil.deposit.gravity.z);
        td_segment_spec sg = td_segment_spec_default(spec.plate.bin_width, g);
        if (shoes) sg.count = shoes, sg.wheel_load = calibrate_segment_default_load(&sg, spec.plate.bin_width, g);
        if (wheel_load > 0.0) sg.wheel_load = wheel_load;
        if (bed_height > 0.0) sg.bed_height = bed_height;
        return calibrate_cross_cmd(&spec, &o, dir, preset, &sg, continuum_only ? TD_SEGMENT_CONTINUUM : TD_SEGMENT_BOTH);
    }
    /* the beds are saved into DIR as they are made: it must exist first */
    if (output_make_dirs(dir, dir, TD_ERR_INPUT, &err) != TD_OK) return cli_usage_error("%s", err.msg);
    td_calibrate_result res;
    td_status st = calibrate_run(&spec, &o, &res, &err);
    if (st == TD_OK) st = calibrate_write(dir, &spec, &res, &err);
    if (st == TD_OK) {
        calibrate_print(&spec, &res);
        printf("wrote %s/soil_preset.json, %scalibrate.json, plate.csv, shear.csv, %splots/\n", dir,
               res.shear_plate_count ? "soil_preset_shear_plate.json, " : "",
               res.shear_plate_count ? "shear_plate.csv, " : "");
    }
    calibrate_result_free(&res);
    if (st != TD_OK) {
        fprintf(stderr, "trackdem: error: %s\n", err.msg);
        return st == TD_ERR_INPUT ? TD_EXIT_INPUT : TD_EXIT_RUNTIME;
    }
    return TD_EXIT_OK;
}

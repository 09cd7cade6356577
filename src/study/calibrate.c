/* src/study/calibrate.c: the calibration driver (calibrate.h): tests, fits, files.
 *
 * Fits (calibrate_fit.h for the intervals):
 * 1. Bekker over every plate record with z >= max(0.1 depth, r_min / 2) jointly: below it the
 *    plate rests on the few highest grains and z is not a continuum's sinkage. A negative k_c
 *    (a frictional soil whose wider plates carry more at equal sinkage, which Bekker's form cannot
 *    say with k_c >= 0) is reported, and the preset gets the fit with k_c held at 0 (the
 *    continuum soil refuses k_c < 0), said so in its "why".
 * 2. Mohr-Coulomb through (mean normal stress during the shear, peak shear stress) of each test.
 * 3. Janosi K over all shear records jointly, each curve's asymptote the Mohr-Coulomb line at its
 *    normal stress: the continuum's tau = (c + p tan phi)(1 - e^(-j/K)) with the c and phi above.
 * 4. With a "shear_plate": the Bevameter's fit of the grousered plate's curves, c, phi and K jointly
 *    with the measured load at each record, written as a second preset (soil_preset_shear_plate.json:
 *    the plate test's Bekker, the shear plate's strength and K); and K alone with the box's c and
 *    phi, whose fit says whether the soil's strength with one K describes the plate. The preset
 *    stays the soil's (the box's strength and K).
 * A negative fitted c is written as 0 (the preset's cohesion must be >= 0), said so too.
 */
#include "calibrate.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "io/output.h"
#include "io/plot.h"

#define DEG (180.0 / TD_PI)

td_status calibrate_run(const td_calibrate_spec *s, const td_lab_options *o, td_calibrate_result *res, td_error *err)
{
    memset(res, 0, sizeof *res);
    double t0 = td_wall_time();
    res->plate_count = s->plate.width_count;
    res->shear_count = s->shear.stress_count;
    td_status st = calibrate_plate_run(s, o, res->plate, err);
    if (st == TD_OK) st = calibrate_shear_run(s, o, res->shear, err);
    if (st == TD_OK && s->shear_plate.enabled) {
        res->shear_plate_count = s->shear_plate.stress_count;
        st = calibrate_shear_plate_run(s, o, res->shear_plate, err);
    }
    res->wall_s = td_wall_time() - t0;
    if (st != TD_OK) return st;

    /* 1. Bekker */
    double r_min = INFINITY;
    for (int k = 0; k < s->soil.deposit.psd_count; ++k) r_min = fmin(r_min, s->soil.deposit.psd_radius[k]);
    res->z_fit_min = fmax(0.1 * s->plate.depth, 0.5 * r_min);
    int cap = 0;
    for (int k = 0; k < res->plate_count; ++k) cap += res->plate[k].count;
    double *b = td_calloc((size_t)cap + 1, sizeof *b), *z = td_calloc((size_t)cap + 1, sizeof *z),
           *p = td_calloc((size_t)cap + 1, sizeof *p);
    int n = 0;
    for (int k = 0; k < res->plate_count; ++k)
        for (int i = 0; i < res->plate[k].count; ++i)
            if (res->plate[k].z[i] >= res->z_fit_min && res->plate[k].p[i] > 0.0) {
                b[n] = res->plate[k].b, z[n] = res->plate[k].z[i], p[n] = res->plate[k].p[i];
                ++n;
            }
    st = calibrate_fit_bekker(b, z, p, n, false, &res->bekker_free, err);
    if (st == TD_OK) {
        res->bekker = res->bekker_free;
        if (res->bekker_free.x[0] < 0.0) {
            res->bekker_kc_held = true;
            st = calibrate_fit_bekker(b, z, p, n, true, &res->bekker, err);
        }
    }
    td_free(b), td_free(z), td_free(p);
    if (st != TD_OK) return td_error_set(err, TD_ERR_RUNTIME, "%s: Bekker %s", s->path, err->msg);

    /* 2. Mohr-Coulomb through the peaks */
    double sig[TD_CALIB_STRESSES_MAX], tau[TD_CALIB_STRESSES_MAX];
    for (int k = 0; k < res->shear_count; ++k) sig[k] = res->shear[k].sigma_mean, tau[k] = res->shear[k].tau_peak;
    st = calibrate_fit_mohr_coulomb(sig, tau, res->shear_count, &res->mohr_coulomb, err);
    if (st != TD_OK) return td_error_set(err, TD_ERR_RUNTIME, "%s: Mohr-Coulomb %s", s->path, err->msg);

    /* 3. Janosi K */
    cap = 0;
    for (int k = 0; k < res->shear_count; ++k) cap += res->shear[k].count;
    double *j = td_calloc((size_t)cap + 1, sizeof *j), *t = td_calloc((size_t)cap + 1, sizeof *t),
           *tm = td_calloc((size_t)cap + 1, sizeof *tm);
    n = 0;
    double c = fmax(0.0, res->mohr_coulomb.x[0]), tphi = tan(res->mohr_coulomb.x[1]);
    for (int k = 0; k < res->shear_count; ++k)
        for (int i = 0; i < res->shear[k].count; ++i) {
            j[n] = res->shear[k].j[i], t[n] = res->shear[k].tau[i];
            tm[n] = c + res->shear[k].sigma_mean * tphi;
            ++n;
        }
    st = calibrate_fit_janosi(j, t, tm, n, &res->janosi, err);
    td_free(j), td_free(t), td_free(tm);
    if (st != TD_OK) return td_error_set(err, TD_ERR_RUNTIME, "%s: Janosi %s", s->path, err->msg);
    if (res->shear_plate_count) {
        st = calibrate_shear_plate_fit_K(res->shear_plate, res->shear_plate_count, c, res->mohr_coulomb.x[1],
                                         &res->janosi_plate, err);
        if (st == TD_OK) st = calibrate_shear_plate_fit_bevameter(res->shear_plate, res->shear_plate_count,
                                                                  &res->bevameter, err);
        if (st != TD_OK) return td_error_set(err, TD_ERR_RUNTIME, "%s: shear plate %s", s->path, err->msg);
    }

    double por = res->plate[0].porosity;
    if (!isfinite(por)) por = s->soil.deposit.porosity_target;
    res->gamma = s->soil.material.density * (1.0 - por) * v3_len(s->soil.deposit.gravity);
    res->delta = atan(s->soil.pair.friction);
    return TD_OK;
}

void calibrate_result_free(td_calibrate_result *res)
{
    calibrate_plate_free(res->plate, res->plate_count);
    calibrate_shear_free(res->shear, res->shear_count);
    calibrate_shear_plate_free(res->shear_plate, res->shear_plate_count);
}


static void print_fit_json(FILE *f, const char *name, const td_fit_result *r, const char *const *names,
                           const char *const *units, bool comma)
{
    fprintf(f, "    \"%s\": {", name);
    for (int k = 0; k < r->param_count; ++k)
        fprintf(f, "\"%s\": {\"value\": %.9g, \"std_error\": %.6g, \"ci95\": [%.9g, %.9g], \"unit\": \"%s\"}, ",
                names[k], r->x[k], r->se[k], r->x[k] - r->ci95[k], r->x[k] + r->ci95[k], units[k]);
    fprintf(f, "\"points\": %d, \"rms_residual\": %.6g, \"r2\": %.6f, \"iterations\": %d, \"converged\": %s}%s\n", r->n,
            r->rms, r->r2, r->iterations, r->converged ? "true" : "false", comma ? "," : "");
}

static const char *const bekker_names[] = {"k_c", "k_phi", "n"};
static const char *const bekker_units[] = {"N/m^(n+1)", "N/m^(n+2)", "1"};
static const char *const mc_names[] = {"cohesion", "friction_angle"};
static const char *const mc_units[] = {"Pa", "rad"};
static const char *const janosi_names[] = {"shear_modulus_K"};
static const char *const janosi_units[] = {"m"};
static const char *const bevameter_names[] = {"cohesion", "friction_angle", "shear_modulus_K"};
static const char *const bevameter_units[] = {"Pa", "rad", "m"};

static FILE *open_tmp(const char *dir, const char *name, char *path, char *tmp, td_error *err)
{
    snprintf(path, 1100, "%s/%s", dir, name);
    snprintf(tmp, 1100, "%s/.%s.tmp", dir, name);
    FILE *f = fopen(tmp, "w");
    if (!f) td_error_set(err, TD_ERR_RUNTIME, "%s: cannot write: %s", tmp, strerror(errno));
    return f;
}

static td_status close_tmp(FILE *f, const char *path, const char *tmp, td_error *err)
{
    bool bad = ferror(f) != 0;
    if (fclose(f) != 0 || bad || rename(tmp, path) != 0)
        return td_error_set(err, TD_ERR_RUNTIME, "%s: cannot write", path);
    return TD_OK;
}

/* The preset: the plate test's Bekker with, plate false, the shear box's strength and K (the soil's),
   or, plate true, the shear plate's Bevameter fit (c, phi, K of a grousered plate's curves). */
static void write_preset(FILE *f, const td_calibrate_spec *s, const td_calibrate_result *r, bool plate)
{
    double c = plate ? r->bevameter.x[0] : r->mohr_coulomb.x[0];
    double phi = plate ? r->bevameter.x[1] : r->mohr_coulomb.x[1], K = plate ? r->bevameter.x[2] : r->janosi.x[0];
    const char *name = plate ? "soil_preset_shear_plate.json" : "soil_preset.json";
    if (plate)
        fprintf(f, "{\n  \"why\": \"written by trackdem calibrate %s (docs/calibrate.md): Bekker fitted to virtual "
                   "plate-sinkage tests, and c, phi and K fitted jointly to a grousered shear plate's curves (the "
                   "Bevameter's shear set: a %.4g m plate with %d grousers %.4g m high; the soil's own strength, from "
                   "the shear box, is soil_preset.json's), on the DEM soil of %s; include it in a case: "
                   "\\\"include\\\": \\\"%s\\\"\",\n",
                s->path, s->shear_plate.length, s->shear_plate.grousers, s->shear_plate.grouser_height, s->soil_case,
                name);
    else
        fprintf(f, "{\n  \"why\": \"written by trackdem calibrate %s (docs/calibrate.md): Bekker, Mohr-Coulomb and "
                   "Janosi fitted to virtual plate-sinkage and shear-box tests on the DEM soil of %s; include it in a "
                   "case: \\\"include\\\": \\\"%s\\\"\",\n",
                s->path, s->soil_case, name);
    fprintf(f, "  \"terrain\": {\n    \"soil\": {\n      \"preset\": \"dry_sand\",\n");
    char shear[200];
    if (plate)
        snprintf(shear, sizeof shear, "a shear plate %.4g m long with %d grousers at %d normal stresses %.4g-%.4g Pa",
                 s->shear_plate.length, s->shear_plate.grousers, s->shear_plate.stress_count,
                 s->shear_plate.normal_stress[0], s->shear_plate.normal_stress[s->shear_plate.stress_count - 1]);
    else
        snprintf(shear, sizeof shear, "shear box %.4g x %.4g m at %d normal stresses %.4g-%.4g Pa", s->shear.length,
                 s->shear.width, s->shear.stress_count, s->shear.normal_stress[0],
                 s->shear.normal_stress[s->shear.stress_count - 1]);
    fprintf(f, "      \"why\": \"the preset only supplies what the tests do not measure (K_e 2e8 Pa/m, damping 3e4 Pa*s/m, "
               "reg_depth 0.1 mm: the same for every preset); plates %d widths %.4g-%.4g m in plane strain, %s; k_c %s; "
               "cohesion %s; c, phi and K %s; 95 %% intervals in calibrate.json\",\n",
            s->plate.width_count, s->plate.widths[0], s->plate.widths[s->plate.width_count - 1], shear,
            r->bekker_kc_held ? "held at 0 (the free fit gave k_c < 0, see calibrate.json bekker_free)" : "fitted",
            c < 0.0 ? "written as 0 (the fit gave c < 0)" : "fitted",
            plate ? "of the shear plate (calibrate.json bevameter_shear_plate)" : "of the shear box");
    fprintf(f, "      \"k_c\": %.9g,\n      \"k_phi\": %.9g,\n      \"n\": %.9g,\n", r->bekker.x[0], r->bekker.x[1],
            r->bekker.x[2]);
    fprintf(f, "      \"cohesion\": %.9g,\n      \"friction_angle\": \"%.6f deg\",\n", fmax(0.0, c), phi * DEG);
    fprintf(f, "      \"shear_modulus_K\": %.9g,\n      \"unit_weight\": %.6g,\n      \"metal_friction_angle\": \"%.6f deg\"\n",
            K, r->gamma, r->delta * DEG);
    fprintf(f, "    }\n  }\n}\n");
}

static void write_json(FILE *f, const td_calibrate_spec *s, const td_calibrate_result *r, const char *out_dir)
{
    fprintf(f, "{\n  \"soil_file\": \"%s\",\n  \"soil_case\": \"%s\",\n  \"name\": \"%s\",\n", s->path, s->soil_case,
            s->name);
    fprintf(f, "  \"preset\": \"%s/soil_preset.json\",\n  \"wall_s\": %.3f,\n  \"dt\": %.6g,\n", out_dir, r->wall_s, s->dt);
    fprintf(f, "  \"intervals\": \"95 %% = +- t(0.975, N-P) x standard error from the covariance (J^T J)^-1 scaled by "
               "the residual variance RSS/(N-P); the records of one test are serially correlated, so these are lower "
               "bounds of the uncertainty\",\n");
    fprintf(f, "  \"fits\": {\n");
    print_fit_json(f, "bekker", &r->bekker, bekker_names, bekker_units, true);
    print_fit_json(f, "bekker_free", &r->bekker_free, bekker_names, bekker_units, true);
    fprintf(f, "    \"bekker_kc_held_at_zero\": %s,\n    \"bekker_z_min\": %.6g,\n", r->bekker_kc_held ? "true" : "false",
            r->z_fit_min);
    print_fit_json(f, "mohr_coulomb", &r->mohr_coulomb, mc_names, mc_units, true);
    fprintf(f, "    \"friction_angle_deg\": {\"value\": %.6f, \"ci95\": [%.6f, %.6f]},\n", r->mohr_coulomb.x[1] * DEG,
            (r->mohr_coulomb.x[1] - r->mohr_coulomb.ci95[1]) * DEG, (r->mohr_coulomb.x[1] + r->mohr_coulomb.ci95[1]) * DEG);
    print_fit_json(f, "janosi", &r->janosi, janosi_names, janosi_units, r->shear_plate_count > 0);
    if (r->shear_plate_count) {
        print_fit_json(f, "janosi_shear_plate_box_strength", &r->janosi_plate, janosi_names, janosi_units, true);
        print_fit_json(f, "bevameter_shear_plate", &r->bevameter, bevameter_names, bevameter_units, true);
        fprintf(f, "    \"bevameter_friction_angle_deg\": {\"value\": %.6f, \"ci95\": [%.6f, %.6f]}\n",
                r->bevameter.x[1] * DEG, (r->bevameter.x[1] - r->bevameter.ci95[1]) * DEG,
                (r->bevameter.x[1] + r->bevameter.ci95[1]) * DEG);
    }
    fprintf(f, "  },\n  \"unit_weight\": %.6g,\n  \"plate\": [\n", r->gamma);
    for (int k = 0; k < r->plate_count; ++k) {
        const td_plate_record *R = &r->plate[k];
        fprintf(f,
                "    {\"width\": %.6g, \"area\": %.6g, \"surface\": %.6g, \"bed_porosity\": %.6f, \"grains\": %d, "
                "\"steps\": %lld, \"wall_s\": %.2f, \"records\": %d, \"z_max\": %.6g, \"p_max\": %.6g}%s\n",
                R->b, R->area, R->surface, R->porosity, R->grains, (long long)R->steps, R->wall_s, R->count,
                R->count ? R->z[R->count - 1] : 0.0, R->count ? R->p[R->count - 1] : 0.0,
                k + 1 < r->plate_count ? "," : "");
    }
    fprintf(f, "  ],\n  \"shear\": [\n");
    for (int k = 0; k < r->shear_count; ++k) {
        const td_shear_record *R = &r->shear[k];
        fprintf(f,
                "    {\"sigma_target\": %.6g, \"sigma_mean\": %.6g, \"sigma_weight\": %.6g, \"tau_peak\": %.6g, "
                "\"j_peak\": %.6g, \"tau_residual\": %.6g, \"area\": %.6g, \"grains\": %d, \"steps\": %lld, "
                "\"wall_s\": %.2f, \"records\": %d}%s\n",
                R->sigma_target, R->sigma_mean, R->sigma_weight, R->tau_peak, R->j_peak, R->tau_residual, R->area,
                R->grains, (long long)R->steps, R->wall_s, R->count, k + 1 < r->shear_count ? "," : "");
    }
    fprintf(f, "  ]");
    if (r->shear_plate_count) {
        const td_shear_plate_test_spec *P = &s->shear_plate;
        fprintf(f, ",\n  \"shear_plate_geometry\": {\"length\": %.6g, \"grousers\": %d, \"grouser_height\": %.6g, "
                   "\"grouser_thickness\": %.6g, \"width\": %.6g, \"speed\": %.6g, \"displacement\": %.6g},\n",
                P->length, P->grousers, P->grouser_height, P->grouser_thickness, s->plate.bin_width, P->speed,
                P->displacement);
        fprintf(f, "  \"shear_plate\": [\n");
        for (int k = 0; k < r->shear_plate_count; ++k) {
            const td_shear_plate_record *R = &r->shear_plate[k];
            const td_shoe_run *u = &R->run;
            fprintf(f,
                    "    {\"sigma_target\": %.6g, \"sigma_mean\": %.6g, \"tau_end\": %.6g, \"sinkage_end\": %.6g, "
                    "\"area\": %.6g, \"grains\": %d, \"steps\": %lld, \"wall_s\": %.2f, \"records\": %d}%s\n",
                    R->sigma_target, R->sigma_mean, u->count ? u->pull[u->count - 1] / R->area : 0.0,
                    u->count ? u->sinkage[u->count - 1] : 0.0, R->area, R->grains, (long long)u->steps, u->wall_s,
                    u->count, k + 1 < r->shear_plate_count ? "," : "");
        }
        fprintf(f, "  ]");
    }
    fprintf(f, "\n}\n");
}

static void write_plots(const char *dir, const td_calibrate_result *r)
{
    if (!plot_available()) {
        fprintf(stderr, "calibrate: gnuplot not found: no plots\n");
        return;
    }
    char pd[1100];
    snprintf(pd, sizeof pd, "%s/plots", dir);
    mkdir(pd, 0777);
    FILE *g = popen("gnuplot 2>/dev/null", "w");
    if (!g) return;
    fprintf(g, "set terminal pngcairo size 900,600 noenhanced\nset datafile separator ','\nset grid\nset key top left\n");
    /* plate: p(z) per width, the Bekker fit */
    const td_fit_result *B = &r->bekker;
    fprintf(g, "set output '%s/plate_sinkage.png'\nset xlabel 'sinkage z [mm]'\nset ylabel 'pressure p [kPa]'\n", pd);
    fprintf(g, "set title 'plate sinkage: DEM (points) and Bekker fit k_c = %.4g, k_phi = %.4g, n = %.3f (lines)'\n",
            B->x[0], B->x[1], B->x[2]);
    double zmax = 0.0;
    for (int k = 0; k < r->plate_count; ++k)
        if (r->plate[k].count) zmax = fmax(zmax, r->plate[k].z[r->plate[k].count - 1]);
    fprintf(g, "set xrange [0:%.9g]\nset samples 200\nplot ", 1e3 * zmax);
    for (int k = 0; k < r->plate_count; ++k) {
        double b = r->plate[k].b;
        fprintf(g, "%s'%s/plate.csv' using ($1==%.9g?$2*1e3:1/0):($3*1e-3) with points pt 7 ps 0.6 lc %d title 'b = %.0f mm', "
                   "'+' using 1:((%.9g/%.9g+%.9g)*($1*1e-3)**%.9g*1e-3) with lines lw 2 lc %d notitle",
                k ? ", " : "", dir, b, k + 1, 1e3 * b, B->x[0], b, B->x[1], B->x[2], k + 1);
    }
    fprintf(g, "\nunset xrange\n");
    /* shear: tau(j) per stress with Janosi */
    double c = fmax(0.0, r->mohr_coulomb.x[0]), tp = tan(r->mohr_coulomb.x[1]), K = r->janosi.x[0];
    fprintf(g, "set output '%s/shear.png'\nset xlabel 'shear displacement j [mm]'\nset ylabel 'shear stress [kPa]'\n", pd);
    fprintf(g, "set title 'direct shear: DEM (points), Janosi (c + sigma tan phi)(1 - exp(-j/K)), K = %.3g mm (lines)'\n",
            1e3 * K);
    double jmax = 0.0;
    for (int k = 0; k < r->shear_count; ++k)
        if (r->shear[k].count) jmax = fmax(jmax, r->shear[k].j[r->shear[k].count - 1]);
    fprintf(g, "set xrange [0:%.9g]\nplot ", 1e3 * jmax);
    for (int k = 0; k < r->shear_count; ++k) {
        double sg = r->shear[k].sigma_mean, tm = c + sg * tp;
        fprintf(g, "%s'%s/shear.csv' using ($1==%.9g?$3*1e3:1/0):($4*1e-3) with points pt 7 ps 0.6 lc %d title "
                   "'sigma = %.2f kPa', '+' using ($1):(%.9g*(1-exp(-$1*1e-3/%.9g))*1e-3) with lines lw 2 lc %d notitle",
                k ? ", " : "", dir, r->shear[k].sigma_target, k + 1, 1e-3 * sg, tm, K, k + 1);
    }
    fprintf(g, "\nunset xrange\n");
    if (r->shear_plate_count) {
        const td_fit_result *V = &r->bevameter;
        fprintf(g, "set output '%s/shear_plate.png'\nset xlabel 'drag j [mm]'\nset ylabel 'shear stress [kPa]'\n", pd);
        fprintf(g, "set title \"shear plate, DEM (points); its fit c %.0f Pa, phi %.1f deg, K %.2g mm (lines);\\n"
                   "the box's c, phi and K %.3g mm (dashed)\"\n",
                V->x[0], V->x[1] * DEG, 1e3 * V->x[2], 1e3 * K);
        jmax = 0.0;
        for (int k = 0; k < r->shear_plate_count; ++k)
            if (r->shear_plate[k].run.count)
                jmax = fmax(jmax, r->shear_plate[k].run.j[r->shear_plate[k].run.count - 1]);
        fprintf(g, "set xrange [0:%.9g]\nplot ", 1e3 * jmax);
        for (int k = 0; k < r->shear_plate_count; ++k) {
            double sg = r->shear_plate[k].sigma_mean, tm = c + sg * tp, tv = V->x[0] + sg * tan(V->x[1]);
            fprintf(g, "%s'%s/shear_plate.csv' using ($1==%.9g?$2*1e3:1/0):($3*1e-3) with points pt 7 ps 0.6 lc %d "
                       "title 'sigma = %.2f kPa', '+' using ($1):(%.9g*(1-exp(-$1*1e-3/%.9g))*1e-3) with lines lw 2 "
                       "lc %d notitle, '+' using ($1):(%.9g*(1-exp(-$1*1e-3/%.9g))*1e-3) with lines dt 2 lc %d notitle",
                    k ? ", " : "", dir, r->shear_plate[k].sigma_target, k + 1, 1e-3 * sg, tv, V->x[2], k + 1, tm, K,
                    k + 1);
        }
        fprintf(g, "\nunset xrange\n");
    }
    /* Mohr-Coulomb */
    fprintf(g, "set output '%s/mohr_coulomb.png'\nset xlabel 'normal stress [kPa]'\nset ylabel 'peak shear stress [kPa]'\n",
            pd);
    fprintf(g, "set title 'Mohr-Coulomb: c = %.4g Pa, phi = %.2f deg'\nset xrange [0:*]\nset yrange [0:*]\n",
            r->mohr_coulomb.x[0], r->mohr_coulomb.x[1] * DEG);
    fprintf(g, "$mc << EOD\n");
    for (int k = 0; k < r->shear_count; ++k)
        fprintf(g, "%.9g,%.9g,%.9g\n", 1e-3 * r->shear[k].sigma_mean, 1e-3 * r->shear[k].tau_peak,
                1e-3 * r->shear[k].tau_residual);
    fprintf(g, "EOD\nplot $mc using 1:2 with points pt 7 ps 1.5 title 'peak', $mc using 1:3 with points pt 6 ps 1.5 "
               "title 'residual', (%.9g + x*1e3*%.9g)*1e-3 with lines lw 2 title 'fit through the peaks'\n",
            r->mohr_coulomb.x[0], tp);
    pclose(g);
}

td_status calibrate_write(const char *dir, const td_calibrate_spec *s, const td_calibrate_result *r, td_error *err)
{
    if (output_make_dirs(dir, dir, TD_ERR_INPUT, err) != TD_OK) return err->status;
    char path[1100], tmp[1100];
    FILE *f = open_tmp(dir, "plate.csv", path, tmp, err);
    if (!f) return err->status;
    fprintf(f, "width [m],sinkage [m],pressure [Pa],bekker_fit [Pa]\n");
    for (int k = 0; k < r->plate_count; ++k)
        for (int i = 0; i < r->plate[k].count; ++i)
            fprintf(f, "%.9g,%.9g,%.9g,%.9g\n", r->plate[k].b, r->plate[k].z[i], r->plate[k].p[i],
                    calibrate_bekker(r->bekker.x[0], r->bekker.x[1], r->bekker.x[2], r->plate[k].b, r->plate[k].z[i]));
    if (close_tmp(f, path, tmp, err) != TD_OK) return err->status;

    f = open_tmp(dir, "shear.csv", path, tmp, err);
    if (!f) return err->status;
    fprintf(f, "sigma_target [Pa],sigma [Pa],displacement [m],shear_stress [Pa],janosi_fit [Pa]\n");
    double c = fmax(0.0, r->mohr_coulomb.x[0]), tp = tan(r->mohr_coulomb.x[1]);
    for (int k = 0; k < r->shear_count; ++k)
        for (int i = 0; i < r->shear[k].count; ++i)
            fprintf(f, "%.9g,%.9g,%.9g,%.9g,%.9g\n", r->shear[k].sigma_target, r->shear[k].sigma[i], r->shear[k].j[i],
                    r->shear[k].tau[i],
                    calibrate_janosi(c + r->shear[k].sigma_mean * tp, r->janosi.x[0], r->shear[k].j[i]));
    if (close_tmp(f, path, tmp, err) != TD_OK) return err->status;

    if (r->shear_plate_count) {
        f = open_tmp(dir, "shear_plate.csv", path, tmp, err);
        if (!f) return err->status;
        fprintf(f, "sigma_target [Pa],drag [m],shear_stress [Pa],normal_stress [Pa],sinkage [m],bevameter_fit [Pa],"
                   "box_strength_K_fit [Pa]\n");
        const td_fit_result *V = &r->bevameter;
        for (int k = 0; k < r->shear_plate_count; ++k) {
            const td_shear_plate_record *R = &r->shear_plate[k];
            for (int i = 0; i < R->run.count; ++i) {
                double sg = R->run.load[i] / R->area;
                fprintf(f, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", R->sigma_target, R->run.j[i], R->run.pull[i] / R->area,
                        sg, R->run.sinkage[i], calibrate_janosi(V->x[0] + sg * tan(V->x[1]), V->x[2], R->run.j[i]),
                        calibrate_janosi(c + sg * tp, r->janosi_plate.x[0], R->run.j[i]));
            }
        }
        if (close_tmp(f, path, tmp, err) != TD_OK) return err->status;
    }

    f = open_tmp(dir, "soil_preset.json", path, tmp, err);
    if (!f) return err->status;
    write_preset(f, s, r, false);
    if (close_tmp(f, path, tmp, err) != TD_OK) return err->status;
    if (r->shear_plate_count) {
        f = open_tmp(dir, "soil_preset_shear_plate.json", path, tmp, err);
        if (!f) return err->status;
        write_preset(f, s, r, true);
        if (close_tmp(f, path, tmp, err) != TD_OK) return err->status;
    }

    f = open_tmp(dir, "calibrate.json", path, tmp, err);
    if (!f) return err->status;
    write_json(f, s, r, dir);
    if (close_tmp(f, path, tmp, err) != TD_OK) return err->status;
    write_plots(dir, r);
    return TD_OK;
}

void calibrate_print(const td_calibrate_spec *s, const td_calibrate_result *r)
{
    const td_fit_result *B = &r->bekker, *F = &r->bekker_free, *M = &r->mohr_coulomb, *J = &r->janosi;
    printf("calibrate %s (soil %s), %.0f s; 95 %% intervals (covariance x residual variance)\n", s->path, s->soil_case,
           r->wall_s);
    printf("  Bekker (%d points, z >= %.2g mm, rms %.3g Pa): k_c = %.5g +- %.3g N/m^(n+1), k_phi = %.5g +- %.3g "
           "N/m^(n+2), n = %.4f +- %.3g%s\n",
           B->n, 1e3 * r->z_fit_min, B->rms, B->x[0], B->ci95[0], B->x[1], B->ci95[1], B->x[2], B->ci95[2],
           r->bekker_kc_held ? " (k_c held at 0)" : "");
    if (r->bekker_kc_held)
        printf("    free fit: k_c = %.5g +- %.3g, k_phi = %.5g +- %.3g, n = %.4f +- %.3g\n", F->x[0], F->ci95[0], F->x[1],
               F->ci95[1], F->x[2], F->ci95[2]);
    printf("  Mohr-Coulomb (%d tests): c = %.4g +- %.3g Pa, phi = %.3f +- %.3f deg\n", M->n, M->x[0], M->ci95[0],
           M->x[1] * DEG, M->ci95[1] * DEG);
    printf("  Janosi, shear box (%d points, rms %.3g Pa): K = %.4g +- %.3g mm\n", J->n, J->rms, 1e3 * J->x[0],
           1e3 * J->ci95[0]);
    if (r->shear_plate_count) {
        const td_fit_result *P = &r->janosi_plate, *V = &r->bevameter;
        printf("  shear plate, the Bevameter's fit (%d points, rms %.3g Pa, R^2 %.3f): c = %.4g +- %.3g Pa, phi = %.3f "
               "+- %.3f deg, K = %.4g +- %.3g mm (soil_preset_shear_plate.json)\n",
               V->n, V->rms, V->r2, V->x[0], V->ci95[0], V->x[1] * DEG, V->ci95[1] * DEG, 1e3 * V->x[2],
               1e3 * V->ci95[2]);
        printf("  shear plate, K with the box's c and phi (R^2 %.3f, rms %.3g Pa): K = %.4g +- %.3g mm\n", P->r2, P->rms,
               1e3 * P->x[0], 1e3 * P->ci95[0]);
        for (int k = 0; k < r->shear_plate_count; ++k) {
            const td_shear_plate_record *R = &r->shear_plate[k];
            const td_shoe_run *u = &R->run;
            printf("    plate at %.4g Pa (mean %.4g): tau %.4g Pa, sinkage %.3g mm at %.3g mm of drag (%d grains, %.0f s)\n",
                   R->sigma_target, R->sigma_mean, u->count ? u->pull[u->count - 1] / R->area : 0.0,
                   u->count ? 1e3 * u->sinkage[u->count - 1] : 0.0, u->count ? 1e3 * u->j[u->count - 1] : 0.0,
                   R->grains, u->wall_s);
        }
    }
    for (int k = 0; k < r->shear_count; ++k)
        printf("    sigma %.4g Pa: peak %.4g Pa at %.3g mm, residual %.4g Pa (%d grains, %.0f s)\n",
               r->shear[k].sigma_mean, r->shear[k].tau_peak, 1e3 * r->shear[k].j_peak, r->shear[k].tau_residual,
               r->shear[k].grains, r->shear[k].wall_s);
    for (int k = 0; k < r->plate_count; ++k)
        printf("    plate b %.4g mm: %d grains, p = %.4g Pa at z = %.3g mm (%.0f s)\n", 1e3 * r->plate[k].b,
               r->plate[k].grains, r->plate[k].count ? r->plate[k].p[r->plate[k].count - 1] : 0.0,
               r->plate[k].count ? 1e3 * r->plate[k].z[r->plate[k].count - 1] : 0.0, r->plate[k].wall_s);
}

/* src/study/calibrate_shoe.c: the shoe cross-validation and the blade's McKyes line
 * (calibrate_shoe.h, docs/calibrate.md).
 *
 * One shoe, two soils, the same kinematics:
 * 1. The shoe is a compound of boxes on one prescribed body: a plate of the given length along x
 *    and thickness, across the soil's width in y, and a grouser under each end of it. On the DEM
 *    bed (SOIL.json's grains, the plate test's bin width, periodic in y: plane strain) it spans the
 *    period; on the continuum (the preset read through a case that includes it, Bekker's b held at
 *    the shoe's length, 2.5 mm cells) the shoe is that width on a wider patch, its edges half a cell
 *    off the nodes (during the drag its length covers 32 or 33 nodes, +-1.5 % of area).
 * 2. Press: a servo on the vertical speed (calibrate_lab.c's lid servo) brings the soil's vertical
 *    force to the load (pressure x plan area) and holds it.
 * 3. Drag: the shoe moves along +x at the drag speed, the servo still holding the load. Records
 *    every 1 mm: pull (the soil's horizontal force against the motion), plate sinkage, load.
 * 4. Slips: a shoe under a track of contact length l at slip i is sheared by j = i x as it passes
 *    from x = 0 to l (Wong), so its share of the track's thrust is the mean pull over j in
 *    [0, i l] of one drag, and its sinkage at the end of the passage is the sinkage at j = i l.
 *    The continuum's closed form of the same mean is (A c + W tan phi)(1 - K/(il)(1 - e^(-il/K))).
 * The blade: McKyes-Ali (kernels/mckyes.h, the failure angle minimised by tension.c) for
 * soilbin_blade's vertical blade, 25 mm deep, 0.1 m wide in plane strain, with the calibrated c,
 * phi and unit weight, delta = atan(mu) of the grains (the blade is of the grains' material).
 */
#include "calibrate_shoe.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "analytic/tension.h"
#include "calibrate_fit.h"
#include "calibrate_shear_plate.h"
#include "dem/dem.h"
#include "dem/particles.h"
#include "io/bed.h"
#include "io/case.h"
#include "io/plot.h"
#include "mb/body_drive.h"
#include "mckyes.h"
#include "quat.h"
#include "terrain/terrain.h"

td_shoe_test_spec td_shoe_test_spec_default(void)
{
    td_shoe_test_spec s;
    memset(&s, 0, sizeof s);
    s.length = 0.08;
    s.thickness = 0.008;
    s.grouser_h = 0.01;
    s.grouser_t = 0.005;
    s.grousers = 2;
    s.pressure = 3e3;
    s.contact_length = 0.2;
    s.slips[0] = 0.05, s.slips[1] = 0.1, s.slips[2] = 0.2, s.slips[3] = 0.4;
    s.speed = 0.04;
    s.press_time = 0.3;
    s.servo_speed = 0.05;
    s.bin_length = 0.35;
    return s;
}

td_body_id calibrate_shoe_body(td_world *w, const td_shoe_test_spec *S, td_body_kind kind, double mass, double w_soil,
                               double y0, double y1, double x, double tip_z, uint32_t category, uint32_t mask)
{
    td_body_spec b = td_body_spec_default();
    snprintf(b.name, sizeof b.name, "shoe");
    b.kind = kind;
    b.mass = mass;
    /* a kinematic shoe ignores its inertia; a dynamic one turns as its plate would */
    double L = S->length, t = S->thickness;
    b.inertia = kind == TD_BODY_DYNAMIC
                    ? m3_diag(v3(mass * (w_soil * w_soil + t * t) / 12.0, mass * (L * L + t * t) / 12.0,
                                 mass * (L * L + w_soil * w_soil) / 12.0))
                    : m3_diag(v3(1e-3, 1e-3, 1e-3));
    double zc = tip_z + S->grouser_h + 0.5 * S->thickness;
    b.position = v3(x, 0.5 * (y0 + y1), zc);
    td_body_id id = world_add_body(w, &b);
    td_shape_spec sh = td_shape_spec_default(TD_SHAPE_BOX);
    sh.material = 0;
    sh.category = category;
    sh.mask = mask;
    sh.u.box.half = v3(0.5 * S->length, 0.5 * (y1 - y0), 0.5 * S->thickness);
    world_add_shape(w, id, &sh);
    /* grousers evenly from end to end: at -e and +e for two (e the end grouser's offset), the
       factor 2k/(g-1) - 1 exact there */
    int g = S->grousers >= 2 ? S->grousers : 2;
    for (int k = 0; k < g; ++k) {
        double u = 2.0 * k / (g - 1) - 1.0;
        sh.u.box.half = v3(0.5 * S->grouser_t, 0.5 * (y1 - y0), 0.5 * S->grouser_h);
        sh.local.p = v3(u * (0.5 * S->length - 0.5 * S->grouser_t), 0.0, -0.5 * S->thickness - 0.5 * S->grouser_h);
        sh.local.q = quat_identity();
        world_add_shape(w, id, &sh);
    }
    return id;
}

/* The soil's force on the rig's shoes: the grains' on their walls, or on the continuum the shoes'
   contact forces plus the driven body's (its contacts with the shoes cancel in the sum). */
static td_vec3 rig_soil_force(const td_world *w, const td_shoe_rig *rig)
{
    td_vec3 f = v3_zero();
    for (int k = 0; k < rig->shoe_count; ++k)
        f = v3_add(f, rig->grains ? calibrate_lab_force(rig->grains, rig->shoes[k])
                                  : world_body_contact_force(w, rig->shoes[k]));
    if (!rig->grains && rig->servo_on_driven) f = v3_add(f, world_body_contact_force(w, rig->driven));
    return f;
}

static double *run_array(size_t cap) { return td_calloc(cap, sizeof(double)); }

/* press and drag (steps 2-3) */
td_status calibrate_shoe_drive(td_world *w, const td_shoe_rig *rig, const td_shoe_test_spec *S, double dt, double j_max,
                               const char *what, bool quiet, td_shoe_run *R, td_error *err)
{
    memset(R, 0, sizeof *R);
    double W = rig->target, F_f = 0.0;
    int64_t n_press = (int64_t)ceil(S->press_time / dt), n_drag = (int64_t)ceil(j_max / (S->speed * dt));
    int64_t every = (int64_t)fmax(1.0, floor(1e-3 / (S->speed * dt)));
    size_t cap = (size_t)(n_drag / every + 2);
    R->j = run_array(cap), R->pull = run_array(cap), R->sinkage = run_array(cap), R->load = run_array(cap);
    R->wheel = run_array(cap), R->spread = run_array(cap);
    td_lab_progress prog = {quiet, td_wall_time(), td_wall_time()};
    double t0 = td_wall_time(), x0 = 0.0, js = 0.0, ps = 0.0, zs = 0.0, ls = 0.0, ws = 0.0, ss = 0.0, pl = 0.0, pw = 0.0;
    int ns = 0, np = 0, n = rig->shoe_count;
    td_status st = TD_OK;
    for (int64_t i = 0; i < n_press + n_drag; ++i) {
        bool drag = i >= n_press;
        double x = 0.0;
        for (int k = 0; k < n; ++k) x += world_body_pose(w, rig->shoes[k]).p.x / n;
        if (i == n_press) x0 = x;
        double e = (W - F_f) / W;
        e = e > 1.0 ? 1.0 : e < -1.0 ? -1.0 : e;
        world_body_drive(w, rig->driven, v3(drag ? S->speed : 0.0, 0.0, -S->servo_speed * e));
        if ((st = world_step(w, err)) != TD_OK) break;
        td_vec3 f = rig_soil_force(w, rig);
        double fs = rig->servo_on_driven ? world_body_force(w, rig->driven).z : f.z;
        F_f += 0.1 * (fs - F_f);
        if (!drag) {
            if (4 * i >= 3 * n_press) pl += f.z, pw += fs, ++np;
            continue;
        }
        double z = 0.0, z_lo = INFINITY, z_hi = -INFINITY;
        for (int k = 0; k < n; ++k) {
            double zk = rig->surface - (world_body_pose(w, rig->shoes[k]).p.z - 0.5 * S->thickness);
            z += zk / n, z_lo = fmin(z_lo, zk), z_hi = fmax(z_hi, zk);
        }
        x = 0.0;
        for (int k = 0; k < n; ++k) x += world_body_pose(w, rig->shoes[k]).p.x / n;
        /* a record is the mean over its steps of every quantity, its drag too (its end would put
           a rising curve a half record late: K fitted 25 % high for K = 2 mm at 1 mm records) */
        js += x - x0, ps += -f.x, zs += z, ls += f.z, ws += fs, ss += z_hi - z_lo;
        if (++ns == every) {
            R->j[R->count] = js / ns;
            R->pull[R->count] = ps / ns;
            R->sinkage[R->count] = zs / ns;
            R->load[R->count] = ls / ns;
            R->wheel[R->count] = ws / ns;
            R->spread[R->count] = ss / ns;
            R->count++;
            js = ps = zs = ls = ws = ss = 0.0;
            ns = 0;
            calibrate_lab_progress(&prog, what, 1e3 * R->j[R->count - 1], 1e3 * j_max, "mm drag");
        }
    }
    R->press_load = np ? pl / np : NAN;
    R->press_wheel = np ? pw / np : NAN;
    R->steps = world_step_count(w);
    R->wall_s = td_wall_time() - t0;
    return st;
}

static void shoe_slips(const td_shoe_test_spec *S, const td_shoe_run *R, double *pull, double *sink)
{
    for (int k = 0; k < TD_SHOE_SLIPS; ++k) {
        double jm = S->slips[k] * S->contact_length, sum = 0.0;
        int n = 0, last = -1;
        for (int i = 0; i < R->count; ++i)
            if (R->j[i] <= jm + 1e-9) sum += R->pull[i], ++n, last = i;
        pull[k] = n ? sum / n : NAN;
        /* sinkage at j = i l: mean of the records within 2 mm before it */
        double zs = 0.0;
        int nz = 0;
        for (int i = 0; i <= last; ++i)
            if (R->j[i] >= jm - 2e-3) zs += R->sinkage[i], ++nz;
        sink[k] = nz ? zs / nz : NAN;
    }
}

td_status calibrate_shoe_terrain(const td_calibrate_spec *s, const td_shoe_test_spec *S, const char *preset_path,
                                 double x_max, td_case *c, td_error *err)
{
    char dir[1024], casep[1100];
    const char *slash = strrchr(preset_path, '/');
    snprintf(dir, sizeof dir, "%.*s", slash ? (int)(slash - preset_path) : 1, slash ? preset_path : ".");
    snprintf(casep, sizeof casep, "%s/.shoe_continuum.json", dir);
    FILE *f = fopen(casep, "w");
    if (!f) return td_error_set(err, TD_ERR_RUNTIME, "%s: cannot write", casep);
    fprintf(f, "{\"name\": \"shoe_continuum\", \"include\": \"%s\", \"dt\": %.9g, \"duration\": 1,\n"
               " \"terrain\": {\"soil\": {\"plate_width\": %.9g, \"cell\": \"2.5 mm\", \"x_min\": -0.05125, \"x_max\": %.9g,"
               " \"y_min\": -0.02125, \"y_max\": %.9g}}}\n",
            slash ? slash + 1 : preset_path, s->dt, S->length, x_max, s->plate.bin_width + 0.02);
    fclose(f);
    td_status st = case_load(casep, NULL, 0, c, err);
    remove(casep);
    return st;
}

void calibrate_shoe_results(const td_shoe_test_spec *S, const td_soil_params *sp, double area, td_shoe_result *res)
{
    shoe_slips(S, &res->dem, res->pull_dem, res->sink_dem);
    shoe_slips(S, &res->continuum, res->pull_cont, res->sink_cont);
    for (int k = 0; k < TD_SHOE_SLIPS; ++k) {
        double il = S->slips[k] * S->contact_length, W = 0.0;
        int n = 0;
        for (int i = 0; i < res->continuum.count; ++i)
            if (res->continuum.j[i] <= il + 1e-9) W += res->continuum.load[i], ++n;
        W = n ? W / n : S->pressure * area;
        res->pull_wong[k] = (area * sp->c + W * tan(sp->phi)) * (1.0 - sp->K / il * (1.0 - exp(-il / sp->K)));
    }
    /* the K the DEM run's own pull curve shows */
    const td_shoe_run *R = &res->dem;
    res->K_shoe = res->K_shoe_ci95 = NAN;
    if (R->count <= 2) return;
    td_shear_plate_record one = {.area = area, .run = *R};  /* a view: the arrays stay res->dem's */
    td_fit_result kf;
    td_error kerr = {0};
    if (calibrate_shear_plate_fit_K(&one, 1, sp->c, sp->phi, &kf, &kerr) == TD_OK)
        res->K_shoe = kf.x[0], res->K_shoe_ci95 = kf.ci95[0];
}

td_status calibrate_shoe_drag_continuum(const td_calibrate_spec *s, const td_lab_options *o, const td_shoe_test_spec *S,
                                        const td_case *c, double x, double j_max, const char *what, td_shoe_run *R,
                                        td_error *err)
{
    double Wy = s->plate.bin_width;
    td_world *w = calibrate_lab_world(s, o->threads, TD_PLANAR_NONE);
    /* the nodes are at multiples of the 2.5 mm cell: the body starts half a cell off them, so that
       20 x 32 nodes cover the shoe's 50 x 80 mm (a node on each edge would add 8 % of area) */
    td_body_id body = calibrate_shoe_body(w, S, TD_BODY_PRESCRIBED, 1.0, Wy, 1.25e-3, Wy + 1.25e-3, x + 1.25e-3, 5e-4,
                                          ~0u, ~0u);
    td_terrain_spec t = *c->terrain;
    t.floor_material = 0;
    td_body_id ground;
    td_shoe_rig rig = {body, false, &body, 1, NULL, S->pressure * S->length * Wy, t.floor_z};
    td_status st;
    if ((st = terrain_build(w, &t, &ground, err)) == TD_OK && (st = world_finalize(w, err)) == TD_OK)
        st = calibrate_shoe_drive(w, &rig, S, s->dt, j_max, what, o->quiet, R, err);
    world_destroy(w);
    return st;
}

td_status calibrate_shoe_drag_grains(const td_calibrate_spec *s, const td_lab_options *o, const td_shoe_test_spec *S,
                                     const td_deposit_spec *d, const td_bed *bed, double surface, double x,
                                     double j_max, const char *what, td_shoe_run *R, td_error *err)
{
    double Wy = s->plate.bin_width, r_max = calibrate_lab_r_max(&s->soil.deposit);
    double tip = calibrate_lab_max_top(bed, x - 0.5 * S->length, x + 0.5 * S->length) + 5e-4;
    td_world *w = calibrate_lab_world(s, o->threads, TD_PLANAR_NONE);
    double ye = 0.1 * Wy + 2.0 * r_max;
    /* mask 0 on the grains: walls only */
    td_body_id body = calibrate_shoe_body(w, S, TD_BODY_PRESCRIBED, 1.0, Wy, -ye, Wy + ye, x, tip, ~0u, 0u);
    td_particles *ps = calibrate_lab_attach(w, s, d, bed, err);
    td_shoe_rig rig = {body, false, &body, 1, ps, S->pressure * S->length * Wy, surface};
    td_status st = ps ? calibrate_shoe_drive(w, &rig, S, s->dt, j_max, what, o->quiet, R, err)
                      : (err->status ? err->status : TD_ERR_INPUT);
    world_destroy(w);
    return st;
}

td_status calibrate_shoe_run(const td_calibrate_spec *s, const td_lab_options *o, const char *preset_path,
                             const td_shoe_test_spec *S, bool continuum_only, td_shoe_result *res, td_error *err)
{
    memset(res, 0, sizeof *res);
    double j_max = 0.0;
    for (int k = 0; k < TD_SHOE_SLIPS; ++k) j_max = fmax(j_max, S->slips[k] * S->contact_length);
    double Wy = s->plate.bin_width, area = S->length * Wy;

    /* the preset through a case that includes it, with the shoe's b and a patch of the bed's width */
    td_case c;
    td_status st = calibrate_shoe_terrain(s, S, preset_path, S->bin_length + 0.1, &c, err);
    if (st != TD_OK) {
        case_free(&c);
        return st;
    }
    td_soil_params sp = c.terrain->soil.params;
    st = calibrate_shoe_drag_continuum(s, o, S, &c, 0.08, j_max, "shoe on the continuum", &res->continuum, err);
    case_free(&c);
    if (st != TD_OK) return st;

    /* DEM (res->dem stays empty for the continuum only) */
    if (!continuum_only) {
        td_deposit_spec d = calibrate_lab_bin(s, o, S->bin_length, Wy, s->plate.bed_height);
        td_bed bed;
        memset(&bed, 0, sizeof bed);
        if ((st = calibrate_lab_bed(s, &d, s->plate.bed_height, o, "shoe.bed", &bed, err)) == TD_OK) {
            double surface = calibrate_lab_surface(&bed, 0.05, S->bin_length - 0.05, 0.0, Wy,
                                                   calibrate_lab_r_max(&s->soil.deposit));
            st = calibrate_shoe_drag_grains(s, o, S, &d, &bed, surface, 0.08, j_max, "shoe on the grains", &res->dem,
                                            err);
        }
        bed_free(&bed);
        if (st != TD_OK) return st;
    }

    calibrate_shoe_results(S, &sp, area, res);
    /* the blade */
    td_mckyes_blade bl = {0.5 * TD_PI, atan(s->soil.pair.friction), sp.phi, 0.025, INFINITY};
    td_mckyes_factors mf;
    if (tension_mckyes_factors(&bl, &mf)) {
        double P = (sp.gamma * bl.d * bl.d * mf.N_gamma + sp.c * bl.d * mf.N_c) * 0.1;
        res->mckyes_draught = P * cos(bl.delta);
        res->mckyes_vertical = P * sin(bl.delta);
        res->mckyes_beta = mf.beta;
    } else {
        res->mckyes_draught = res->mckyes_vertical = res->mckyes_beta = NAN;
    }
    return TD_OK;
}

void calibrate_shoe_run_free(td_shoe_run *r)
{
    td_free(r->j), td_free(r->pull), td_free(r->sinkage), td_free(r->load), td_free(r->wheel), td_free(r->spread);
    memset(r, 0, sizeof *r);
}

void calibrate_shoe_free(td_shoe_result *res)
{
    calibrate_shoe_run_free(&res->dem);
    calibrate_shoe_run_free(&res->continuum);
}

td_status calibrate_shoe_write_as(const char *dir, const char *name, const char *title, const td_shoe_test_spec *S,
                                  const td_shoe_result *r, td_error *err)
{
    char path[1100];
    snprintf(path, sizeof path, "%s/%s.csv", dir, name);
    FILE *f = fopen(path, "w");
    if (!f) return td_error_set(err, TD_ERR_RUNTIME, "%s: cannot write", path);
    fprintf(f, "soil,drag [m],pull [N],sinkage [m],load [N],servo reading [N],sinkage spread [m]\n");
    const td_shoe_run *runs[2] = {&r->dem, &r->continuum};
    const char *names[2] = {"dem", "continuum"};
    for (int k = 0; k < 2; ++k)
        for (int i = 0; i < runs[k]->count; ++i)
            fprintf(f, "%s,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", names[k], runs[k]->j[i], runs[k]->pull[i],
                    runs[k]->sinkage[i], runs[k]->load[i], runs[k]->wheel[i], runs[k]->spread[i]);
    fclose(f);
    snprintf(path, sizeof path, "%s/%s_table.csv", dir, name);
    f = fopen(path, "w");
    if (!f) return td_error_set(err, TD_ERR_RUNTIME, "%s: cannot write", path);
    fprintf(f, "slip,j_max [m],pull_dem [N],pull_continuum [N],pull_wong [N],pull_difference,sinkage_dem [m],"
               "sinkage_continuum [m],sinkage_difference\n");
    printf("%s: %.0f mm shoes, grousers %.0f mm, %.3g kPa, l = %.2f m: DEM %.0f s, continuum %.0f s\n", name,
           1e3 * S->length, 1e3 * S->grouser_h, 1e-3 * S->pressure, S->contact_length, r->dem.wall_s,
           r->continuum.wall_s);
    printf("  slip  pull DEM   continuum  (Wong)  diff    sinkage DEM  continuum  diff\n");
    for (int k = 0; k < TD_SHOE_SLIPS; ++k) {
        double dp = (r->pull_cont[k] - r->pull_dem[k]) / fabs(r->pull_dem[k]);
        double dz = (r->sink_cont[k] - r->sink_dem[k]) / fabs(r->sink_dem[k]);
        fprintf(f, "%.4g,%.6g,%.6g,%.6g,%.6g,%.4f,%.6g,%.6g,%.4f\n", S->slips[k], S->slips[k] * S->contact_length,
                r->pull_dem[k], r->pull_cont[k], r->pull_wong[k], dp, r->sink_dem[k], r->sink_cont[k], dz);
        printf("  %4.2f  %7.3f N  %7.3f N  (%6.3f)  %+5.0f %%   %6.2f mm  %6.2f mm  %+5.0f %%\n", S->slips[k],
               r->pull_dem[k], r->pull_cont[k], r->pull_wong[k], 100 * dp, 1e3 * r->sink_dem[k], 1e3 * r->sink_cont[k],
               100 * dz);
    }
    fprintf(f, "# janosi K of the DEM run's pull curve: %.6g m +- %.3g (the continuum's is its preset's)\n", r->K_shoe,
            r->K_shoe_ci95);
    fprintf(f, "# at the end of the press: soil load dem %.6g N continuum %.6g N; servo reading dem %.6g N "
               "continuum %.6g N\n",
            r->dem.press_load, r->continuum.press_load, r->dem.press_wheel, r->continuum.press_wheel);
    printf("  Janosi K of the DEM run's own pull curve: %.3g +- %.2g mm (the continuum uses its preset's)\n",
           1e3 * r->K_shoe, 1e3 * r->K_shoe_ci95);
    fclose(f);
    if (!plot_available()) return TD_OK;
    char pd[1100];
    snprintf(pd, sizeof pd, "%s/plots", dir);
    mkdir(pd, 0777);
    FILE *g = popen("gnuplot 2>/dev/null", "w");
    if (!g) return TD_OK;
    fprintf(g, "set terminal pngcairo size 1100,500 noenhanced\nset output '%s/%s.png'\nset grid\nset key top left\n"
               "set multiplot layout 1,2 title '%s: DEM grains vs the continuum calibrated from them'\n",
            pd, name, title);
    fprintf(g, "$t << EOD\n");
    for (int k = 0; k < TD_SHOE_SLIPS; ++k)
        fprintf(g, "%.6g %.6g %.6g %.6g %.6g %.6g\n", S->slips[k], r->pull_dem[k], r->pull_cont[k], r->pull_wong[k],
                1e3 * r->sink_dem[k], 1e3 * r->sink_cont[k]);
    fprintf(g, "EOD\nset xlabel 'slip i'\nset ylabel 'pull [N]'\nset yrange [0:*]\n"
               "plot $t using 1:2 with linespoints pt 7 lw 2 title 'DEM', $t using 1:3 with linespoints pt 5 lw 2 "
               "title 'continuum (calibrated)', $t using 1:4 with lines dt 2 title 'Wong closed form'\n"
               "set ylabel 'plate sinkage [mm]'\nplot $t using 1:5 with linespoints pt 7 lw 2 title 'DEM', $t using 1:6 "
               "with linespoints pt 5 lw 2 title 'continuum (calibrated)'\nunset multiplot\n");
    pclose(g);
    return TD_OK;
}

td_status calibrate_shoe_write(const char *dir, const td_shoe_test_spec *S, const td_shoe_result *r, td_error *err)
{
    td_status st = calibrate_shoe_write_as(dir, "shoe", "grousered shoe", S, r, err);
    if (st != TD_OK) return st;
    char path[1100];
    snprintf(path, sizeof path, "%s/shoe_table.csv", dir);
    FILE *f = fopen(path, "a");
    if (!f) return td_error_set(err, TD_ERR_RUNTIME, "%s: cannot write", path);
    fprintf(f, "# mckyes soilbin_blade (calibrated c, phi): draught %.6g N, vertical %.6g N, beta %.4f deg\n",
            r->mckyes_draught, r->mckyes_vertical, r->mckyes_beta * 180.0 / TD_PI);
    fclose(f);
    printf("McKyes-Ali, soilbin_blade's blade with the calibrated c and phi: draught %.3f N, vertical %.3f N "
           "(failure angle %.1f deg)\n",
           r->mckyes_draught, r->mckyes_vertical, r->mckyes_beta * 180.0 / TD_PI);
    return TD_OK;
}

/* src/study/calibrate_lab.c: plate-sinkage and direct-shear tests on DEM beds (calibrate_lab.h).
 *
 * Both tests are worlds of kinematic bodies whose shapes are body walls for the grains
 * (dem_world_attach_body_walls): the boxes are of the grains' material, so grain-wall contacts run
 * the grains' own law (friction included), as the soilbin_blade case's blade does. Body-body
 * collisions are off (mask 0): only grains touch the walls. The bodies never feel the grains
 * (prescribed or fixed); the grains' forces on their walls are the measurements.
 *
 * Plate (plane strain): the bin of the soil case's recipe, periodic in y, end walls in x, the bed
 * rained 2 grain radii higher than bed_height, cut flat there and re-settled for 50 ms. A strip
 * plate (a box across the whole period) starts 0.5 mm above the highest grain under it and moves
 * down at constant speed to the given depth. Sinkage z is from the bed's surface under the plate
 * (the mean of the highest grain tops of its columns, 2 r_max square): the DEM surface is rough on
 * the grain scale, and this is the level a continuum's z = 0 stands for.
 *
 * Shear box (plane strain, periodic in y): the sample is rained into a bin of the box's inside,
 * cut at its height and re-settled, then moved into a wider system whose walls are bodies: the
 * lower box's two end walls (fixed, up to the shear plane less half the gap), the ring's two end
 * walls (from the shear plane plus half the gap up) and the lid (inside the ring, 0.25 mm clear of
 * its walls). 1. Consolidation: the lid's vertical speed follows a proportional servo on its
 * force, v_z = -v_servo clamp((F_target - F) / F_target, -1, 1), with F low-passed (alpha 0.1 per
 * step): the lid is force-controlled. 2. Shear: ring and lid move along +x at the shear speed,
 * the servo still holding the lid's force. The shear stress is the horizontal force of the grains
 * on ring and lid over the box's plan area (the shear plane); the normal stress the lid's force
 * plus the weight of the grains above the shear plane, over the same area (the ring walls' own
 * friction on the sample is not subtracted: stated in docs/calibrate.md).
 */
#include "calibrate_lab.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include "dem/dem.h"
#include "dem/deposit.h"
#include "dem/particles.h"
#include "io/bed.h"
#include "mb/body_drive.h"
#include "mb/world.h"

double calibrate_lab_r_max(const td_deposit_spec *d)
{
    double r = 0.0;
    for (int k = 0; k < d->psd_count; ++k) r = fmax(r, d->psd_radius[k]);
    return r;
}

/* a progress line on stderr every 5 s of wall time */
void calibrate_lab_progress(td_lab_progress *p, const char *what, double done, double total, const char *unit)
{
    if (p->quiet) return;
    double now = td_wall_time();
    if (now - p->last < 5.0 && done < total) return;
    p->last = now;
    double el = now - p->t0, eta = done > 0.0 ? el * (total - done) / done : 0.0;
    fprintf(stderr, "calibrate: %s: %.3g of %.3g %s, %.0f s, ETA %.0f s\n", what, done, total, unit, el, eta);
}

/* The bed: loaded from bed_dir/name when reuse is asked and the file is there, else rained, cut at
   cut and re-settled, and saved there. */
td_deposit_spec calibrate_lab_bin(const td_calibrate_spec *s, const td_lab_options *o, double length, double width,
                                  double cut)
{
    td_deposit_spec d = s->soil.deposit;
    d.lo = v3(0, 0, 0);
    d.hi = v3(length, width, cut + 0.1);
    d.periodic_x = false;
    d.periodic_y = true;
    d.height = cut + 2.0 * calibrate_lab_r_max(&s->soil.deposit);
    d.threads = o->threads;
    return d;
}

/* A bed to reuse must be this test's: made in its bin, of the soil's grain sizes (a --quick run's
   bed in the default design's folder would load, and measure nothing). The file's own header is
   read: the loaded bed is re-made in the current bin, which would hide it. */
static td_status lab_bed_matches(const char *path, const td_deposit_spec *d, td_error *err)
{
    td_bed bed;
    if (bed_load(path, &bed, err) != TD_OK) return err->status;
    const td_bed_info *in = &bed.info;
    double tol = 1e-9 * fmax(1.0, fmax(d->hi.x, d->hi.y));
    td_status st = TD_OK;
    if (fabs(in->box_lo.x - d->lo.x) > tol || fabs(in->box_hi.x - d->hi.x) > tol || fabs(in->box_lo.y - d->lo.y) > tol ||
        fabs(in->box_hi.y - d->hi.y) > tol)
        st = td_error_set(err, TD_ERR_INPUT,
                          "%s: --reuse-beds: this bed was made in a %.4g x %.4g m bin, this test's is %.4g x %.4g m "
                          "(another design's bed?): remove it, or run without --reuse-beds",
                          path, in->box_hi.x - in->box_lo.x, in->box_hi.y - in->box_lo.y, d->hi.x - d->lo.x,
                          d->hi.y - d->lo.y);
    double r_lo = INFINITY, r_hi = 0.0;
    for (int k = 0; k < d->psd_count; ++k) r_lo = fmin(r_lo, d->psd_radius[k]), r_hi = fmax(r_hi, d->psd_radius[k]);
    for (int i = 0; st == TD_OK && i < bed.count; ++i)
        if (bed.radius[i] < r_lo * (1.0 - 1e-9) || bed.radius[i] > r_hi * (1.0 + 1e-9))
            st = td_error_set(err, TD_ERR_INPUT,
                              "%s: --reuse-beds: grain %d has radius %.4g m, outside the soil's %.4g-%.4g m (another "
                              "soil's bed?): remove it, or run without --reuse-beds",
                              path, i, bed.radius[i], r_lo, r_hi);
    bed_free(&bed);
    return st;
}

td_status calibrate_lab_bed(const td_calibrate_spec *s, const td_deposit_spec *d, double cut, const td_lab_options *o,
                         const char *name, td_bed *bed, td_error *err)
{
    char path[1024] = "";
    if (o->bed_dir && o->bed_dir[0]) snprintf(path, sizeof path, "%s/%s", o->bed_dir, name);
    struct stat st;
    bool load = o->reuse_beds && path[0] && stat(path, &st) == 0;
    if (!o->quiet)
        fprintf(stderr, "calibrate: %s bed %s\n", name, load ? "loaded from" : "rained (deposit), to be saved as");
    if (!o->quiet && path[0]) fprintf(stderr, "calibrate:   %s\n", path);
    if (load && lab_bed_matches(path, d, err) != TD_OK) return err->status;
    td_particles *ps = deposit_prepare(d, s->dt, &s->soil.material, &s->soil.pair, load ? path : NULL,
                                       load ? 0.0 : cut, load ? 0.0 : 0.05, bed, err);
    if (!ps) return err->status ? err->status : TD_ERR_RUNTIME;
    particles_destroy(ps);
    if (!load && path[0]) return bed_save(path, bed, err);
    return TD_OK;
}

/* A world of kinematic boxes of the grains' material; bodies added by the caller. planar: the lock
   of the dynamic bodies (the segment's shoes), none for kinematic ones. */
td_world *calibrate_lab_world(const td_calibrate_spec *s, int threads, td_planar planar)
{
    td_world_spec ws = td_world_spec_default();
    ws.dt = s->dt;
    ws.integrator = TD_INTEGRATOR_EXPLICIT;
    ws.gravity = s->soil.deposit.gravity;
    ws.threads = threads;
    ws.planar = planar;
    td_world *w = world_create(&ws);
    td_material_spec ms = {.m = s->soil.material};
    snprintf(ms.name, sizeof ms.name, "%s", s->soil_material);
    world_add_material(w, &ms);
    return w;
}

td_body_id calibrate_lab_box(td_world *w, const char *name, td_body_kind kind, td_vec3 lo, td_vec3 hi)
{
    td_body_spec b = td_body_spec_default();
    snprintf(b.name, sizeof b.name, "%s", name);
    b.kind = kind;
    b.mass = 1.0;
    b.inertia = m3_diag(v3(1e-3, 1e-3, 1e-3));
    b.position = v3_scale(v3_add(lo, hi), 0.5);
    td_body_id id = world_add_body(w, &b);
    td_shape_spec sh = td_shape_spec_default(TD_SHAPE_BOX);
    sh.u.box.half = v3_scale(v3_sub(hi, lo), 0.5);
    sh.material = 0;
    sh.mask = 0; /* no body-body contacts: only the grains touch the walls */
    world_add_shape(w, id, &sh);
    return id;
}

/* Gives the world the bed (in a bin of d's walls) and attaches the body walls. */
td_particles *calibrate_lab_attach(td_world *w, const td_calibrate_spec *s, const td_deposit_spec *d, const td_bed *bed,
                                td_error *err)
{
    if (world_finalize(w, err) != TD_OK) return NULL;
    td_particles *ps = deposit_create_bin(d, s->dt, &s->soil.material, &s->soil.pair, d->hi.z, err);
    if (!ps) return NULL;
    if (deposit_load_bed(ps, bed, 0, err) != TD_OK || particles_check_dt(ps, err) != TD_OK) {
        particles_destroy(ps);
        return NULL;
    }
    dem_world_set_particles(w, ps);
    if (dem_world_attach_body_walls(w, 0, err) != TD_OK) return NULL;
    return ps;
}

/* force of the grains on body (sum of its walls) */
td_vec3 calibrate_lab_force(const td_particles *ps, td_body_id body)
{
    td_vec3 f = v3_zero();
    int n = dem_body_wall_count(ps);
    for (int k = 0; k < n; ++k)
        if (dem_body_wall_body(ps, k) == body.index) f = v3_add(f, dem_body_wall_force(ps, k));
    return f;
}

/* mean of the highest grain tops of the 2 r_max columns over [x0, x1] x [y0, y1] */
double calibrate_lab_surface(const td_bed *bed, double x0, double x1, double y0, double y1, double r_max)
{
    double h = 2.0 * r_max;
    int nx = (int)fmax(1.0, floor((x1 - x0) / h)), ny = (int)fmax(1.0, floor((y1 - y0) / h));
    double hx = (x1 - x0) / nx, hy = (y1 - y0) / ny;
    double *top = td_calloc((size_t)(nx * ny), sizeof *top);
    for (int k = 0; k < nx * ny; ++k) top[k] = -INFINITY;
    for (int i = 0; i < bed->count; ++i) {
        double x = bed->x[i].x, y = bed->x[i].y;
        if (x < x0 || x >= x1 || y < y0 || y >= y1) continue;
        int cx = (int)((x - x0) / hx), cy = (int)((y - y0) / hy);
        if (cx >= nx) cx = nx - 1;
        if (cy >= ny) cy = ny - 1;
        top[cy * nx + cx] = fmax(top[cy * nx + cx], bed->x[i].z + bed->radius[i]);
    }
    double sum = 0.0;
    int cnt = 0;
    for (int k = 0; k < nx * ny; ++k)
        if (isfinite(top[k])) sum += top[k], ++cnt;
    td_free(top);
    return cnt ? sum / cnt : bed_top(bed);
}

double calibrate_lab_max_top(const td_bed *bed, double x0, double x1)
{
    double t = -INFINITY;
    for (int i = 0; i < bed->count; ++i)
        if (bed->x[i].x + bed->radius[i] > x0 && bed->x[i].x - bed->radius[i] < x1)
            t = fmax(t, bed->x[i].z + bed->radius[i]);
    return t;
}

td_status calibrate_plate_run(const td_calibrate_spec *s, const td_lab_options *o, td_plate_record *rec, td_error *err)
{
    const td_plate_test_spec *P = &s->plate;
    double r_max = calibrate_lab_r_max(&s->soil.deposit);
    td_deposit_spec d = calibrate_lab_bin(s, o, P->bin_length, P->bin_width, P->bed_height);
    td_bed bed;
    memset(&bed, 0, sizeof bed);
    td_status st = calibrate_lab_bed(s, &d, P->bed_height, o, "plate.bed", &bed, err);
    if (st != TD_OK) {
        bed_free(&bed);
        return st;
    }
    for (int k = 0; k < P->width_count && st == TD_OK; ++k) {
        td_plate_record *R = &rec[k];
        memset(R, 0, sizeof *R);
        double b = P->widths[k], xm = 0.5 * P->bin_length;
        R->b = b;
        R->porosity = bed.info.porosity;
        R->area = b * P->bin_width;
        R->surface = calibrate_lab_surface(&bed, xm - 0.5 * b, xm + 0.5 * b, 0.0, P->bin_width, r_max);
        double start = calibrate_lab_max_top(&bed, xm - 0.5 * b, xm + 0.5 * b) + 5e-4;
        td_world *w = calibrate_lab_world(s, o->threads, TD_PLANAR_NONE);
        double ye = 0.1 * P->bin_width + 2.0 * r_max; /* beyond the period on both sides */
        td_body_id plate = calibrate_lab_box(w, "plate", TD_BODY_PRESCRIBED, v3(xm - 0.5 * b, -ye, start),
                                   v3(xm + 0.5 * b, P->bin_width + ye, start + P->thickness));
        td_particles *ps = calibrate_lab_attach(w, s, &d, &bed, err);
        if (!ps) {
            world_destroy(w);
            st = err->status ? err->status : TD_ERR_INPUT;
            break;
        }
        R->grains = particles_count(ps);
        world_body_drive(w, plate, v3(0, 0, -P->speed));
        double travel = start - R->surface + P->depth;
        int64_t steps = (int64_t)ceil(travel / (P->speed * s->dt));
        int64_t every = (int64_t)fmax(1.0, floor(P->depth / 50.0 / (P->speed * s->dt)));
        R->z = td_calloc((size_t)(steps / every + 2), sizeof *R->z);
        R->p = td_calloc((size_t)(steps / every + 2), sizeof *R->p);
        char what[64];
        snprintf(what, sizeof what, "plate b = %.0f mm", 1e3 * b);
        td_lab_progress prog = {o->quiet, td_wall_time(), td_wall_time()};
        double t0 = td_wall_time(), fsum = 0.0, zsum = 0.0;
        int nsum = 0;
        for (int64_t i = 0; i < steps; ++i) {
            if ((st = world_step(w, err)) != TD_OK) break;
            double bottom = world_body_pose(w, plate).p.z - 0.5 * P->thickness;
            fsum += calibrate_lab_force(ps, plate).z;
            zsum += R->surface - bottom;
            ++nsum;
            if (nsum == every) {
                double z = zsum / nsum;
                if (z > 0.0) {
                    R->z[R->count] = z;
                    R->p[R->count] = fsum / nsum / R->area;
                    R->count++;
                }
                fsum = zsum = 0.0;
                nsum = 0;
                calibrate_lab_progress(&prog, what, 1e3 * fmax(0.0, z), 1e3 * P->depth, "mm sinkage");
            }
        }
        R->steps = world_step_count(w);
        R->wall_s = td_wall_time() - t0;
        world_destroy(w);
    }
    bed_free(&bed);
    return st;
}

td_status calibrate_shear_run(const td_calibrate_spec *s, const td_lab_options *o, td_shear_record *rec, td_error *err)
{
    const td_shear_test_spec *S = &s->shear;
    double r_max = calibrate_lab_r_max(&s->soil.deposit);
    td_deposit_spec d = calibrate_lab_bin(s, o, S->length, S->width, S->height);
    td_bed bed;
    memset(&bed, 0, sizeof bed);
    td_status st = calibrate_lab_bed(s, &d, S->height, o, "shear.bed", &bed, err);
    if (st != TD_OK) {
        bed_free(&bed);
        return st;
    }
    /* the test's system: the bin's x walls far outside, the box's walls are bodies */
    const double t = 0.01, margin = 0.05;
    td_deposit_spec dt = d;
    dt.lo.x = -margin;
    dt.hi.x = S->length + margin;
    double top = bed_top(&bed), zs = 0.5 * S->height, g2 = 0.5 * S->gap;
    double ye = 0.1 * S->width + 2.0 * r_max, y0 = -ye, y1 = S->width + ye;
    double ztop = top + 0.03, A = S->length * S->width;
    double w_up = 0.0, g = v3_len(s->soil.deposit.gravity);
    for (int i = 0; i < bed.count; ++i)
        if (bed.x[i].z > zs) w_up += s->soil.material.density * 4.0 / 3.0 * TD_PI * pow(bed.radius[i], 3) * g;
    for (int k = 0; k < S->stress_count && st == TD_OK; ++k) {
        td_shear_record *R = &rec[k];
        memset(R, 0, sizeof *R);
        R->sigma_target = S->normal_stress[k];
        R->area = A;
        R->sigma_weight = w_up / A;
        td_world *w = calibrate_lab_world(s, o->threads, TD_PLANAR_NONE);
        calibrate_lab_box(w, "lower_left", TD_BODY_FIXED, v3(-t, y0, -0.01), v3(0.0, y1, zs - g2));
        calibrate_lab_box(w, "lower_right", TD_BODY_FIXED, v3(S->length, y0, -0.01), v3(S->length + t, y1, zs - g2));
        td_body_id ul = calibrate_lab_box(w, "ring_left", TD_BODY_PRESCRIBED, v3(-t, y0, zs + g2), v3(0.0, y1, ztop));
        td_body_id ur = calibrate_lab_box(w, "ring_right", TD_BODY_PRESCRIBED, v3(S->length, y0, zs + g2), v3(S->length + t, y1, ztop));
        td_body_id lid = calibrate_lab_box(w, "lid", TD_BODY_PRESCRIBED, v3(2.5e-4, y0, top + 5e-4),
                                 v3(S->length - 2.5e-4, y1, top + 5e-4 + t));
        td_particles *ps = calibrate_lab_attach(w, s, &dt, &bed, err);
        if (!ps) {
            world_destroy(w);
            st = err->status ? err->status : TD_ERR_INPUT;
            break;
        }
        R->grains = particles_count(ps);
        double F_target = R->sigma_target * A, F_f = 0.0;
        int64_t n_cons = (int64_t)ceil(S->consolidation_time / s->dt);
        int64_t n_shear = (int64_t)ceil(S->displacement / (S->speed * s->dt));
        int64_t every = (int64_t)fmax(1.0, floor(S->displacement / 80.0 / (S->speed * s->dt)));
        R->j = td_calloc((size_t)(n_shear / every + 2), sizeof *R->j);
        R->tau = td_calloc((size_t)(n_shear / every + 2), sizeof *R->tau);
        R->sigma = td_calloc((size_t)(n_shear / every + 2), sizeof *R->sigma);
        char what[64];
        snprintf(what, sizeof what, "shear box sigma = %.3g kPa", 1e-3 * R->sigma_target);
        td_lab_progress prog = {o->quiet, td_wall_time(), td_wall_time()};
        double t0 = td_wall_time(), tsum = 0.0, ssum = 0.0, x0 = world_body_pose(w, ul).p.x;
        int nsum = 0;
        for (int64_t i = 0; i < n_cons + n_shear; ++i) {
            bool shearing = i >= n_cons;
            double vx = shearing ? S->speed : 0.0;
            double e = (F_target - F_f) / F_target;
            e = e > 1.0 ? 1.0 : e < -1.0 ? -1.0 : e;
            world_body_drive(w, lid, v3(vx, 0.0, -S->servo_speed * e));
            if (i == n_cons) {
                world_body_drive(w, ul, v3(vx, 0, 0));
                world_body_drive(w, ur, v3(vx, 0, 0));
            }
            if ((st = world_step(w, err)) != TD_OK) break;
            td_vec3 fl = calibrate_lab_force(ps, lid);
            F_f += 0.1 * (fl.z - F_f);
            if (!shearing) continue;
            double fx = fl.x + calibrate_lab_force(ps, ul).x + calibrate_lab_force(ps, ur).x;
            tsum += -fx / A;
            ssum += fl.z / A + R->sigma_weight;
            if (++nsum == every) {
                R->j[R->count] = world_body_pose(w, ul).p.x - x0;
                R->tau[R->count] = tsum / nsum;
                R->sigma[R->count] = ssum / nsum;
                R->count++;
                tsum = ssum = 0.0;
                nsum = 0;
                calibrate_lab_progress(&prog, what, 1e3 * R->j[R->count - 1], 1e3 * S->displacement, "mm displacement");
            }
        }
        R->steps = world_step_count(w);
        R->wall_s = td_wall_time() - t0;
        world_destroy(w);
        if (st != TD_OK) break;
        /* peak (3-record running mean), residual (last quarter), mean normal stress */
        R->tau_peak = -INFINITY;
        for (int i = 0; i < R->count; ++i) {
            int a = i > 0 ? i - 1 : 0, c = i + 1 < R->count ? i + 1 : R->count - 1;
            double m = (R->tau[a] + R->tau[i] + R->tau[c]) / 3.0;
            if (m > R->tau_peak) R->tau_peak = m, R->j_peak = R->j[i];
        }
        int q = R->count - R->count / 4, nq = 0;
        for (int i = q; i < R->count; ++i) R->tau_residual += R->tau[i], ++nq;
        R->tau_residual = nq ? R->tau_residual / nq : NAN;
        for (int i = 0; i < R->count; ++i) R->sigma_mean += R->sigma[i] / R->count;
    }
    bed_free(&bed);
    return st;
}

void calibrate_plate_free(td_plate_record *rec, int count)
{
    for (int k = 0; k < count; ++k) {
        td_free(rec[k].z);
        td_free(rec[k].p);
        rec[k].z = rec[k].p = NULL;
    }
}

void calibrate_shear_free(td_shear_record *rec, int count)
{
    for (int k = 0; k < count; ++k) {
        td_free(rec[k].j);
        td_free(rec[k].tau);
        td_free(rec[k].sigma);
        rec[k].j = rec[k].tau = rec[k].sigma = NULL;
    }
}

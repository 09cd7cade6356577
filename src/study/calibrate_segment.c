/* src/study/calibrate_segment.c: the segment cross-validation (calibrate_segment.h,
 * docs/calibrate.md "The segment").
 *
 * A piece of track on two soils, the same kinematics as the single shoe (calibrate_shoe.c's rig):
 * 1. count shoes (the --shoe shoe: 80 mm plate, two 10 mm grousers), dynamic bodies in a row along
 *    x at the pitch, joined front pin to back pin by the bushing element as track_build makes it
 *    (track_bushing_params; the pins on the plates' mid-plane). The worlds are planar (x-z): the
 *    soils are plane strain (periodic in y on the grains), so the shoes turn about the pins only.
 * 2. A road wheel, a prescribed cylinder across the segment over its middle, touches the plates only
 *    (collision categories of track.h: wheel to shoe; on the continuum the soil never sees it). Its
 *    contact is a frictionless penalty spring: a free-rolling wheel passes no tangential force.
 * 3. Press: the servo of the single shoe moves the wheel vertically until the shoes push it up with
 *    the wheel load, and holds it there; the shoes settle under it and their own weight.
 * 4. Drag: the wheel moves along +x at the drag speed, and pulls the front shoe's front pin through
 *    a horizontal spring (the sprocket's pull on the track, with the vehicle's frame as the wheel's
 *    axle; along x only, so it carries none of the load). The other shoes follow through the
 *    bushings. Every shoe slides with the segment, so the slip definition of the shoe holds: at slip
 *    i under a track of contact length l, the pull is the mean over j in [0, i l], the sinkage the
 *    value at j = i l (the mean over the shoes' centres).
 * The soil's force is measured on the shoes (the grains' on their walls; on the continuum their
 * contact forces plus the wheel's, whose contacts with them cancel), never through the tow.
 */
#include "calibrate_segment.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dem/particles.h"
#include "element_spring.h"
#include "io/bed.h"
#include "law_penalty.h"
#include "mb/element.h"
#include "mb/law.h"
#include "quat.h"
#include "terrain/terrain.h"

double calibrate_segment_default_load(const td_segment_spec *g, double soil_width, double gravity)
{
    return 3e3 * g->count * g->shoe.length * soil_width - g->count * g->shoe_mass * gravity;
}

td_segment_spec td_segment_spec_default(double soil_width, double gravity)
{
    td_segment_spec g;
    memset(&g, 0, sizeof g);
    g.shoe = td_shoe_test_spec_default();
    /* the shoes are free bodies: 0.4 s lets the row settle under the wheel (0.3 s for one shoe), and
       the servo is 4 times faster than the shoe's: the load follows the sinkage with a time constant
       of (dz/dW) W / v_servo = 0.06 s instead of 0.24 s, and the proportional servo's lag behind
       the slip sinkage (~10 mm/s) is 5 % of the load instead of 20 % (the wheel's contact spring in
       series keeps the loop stable: v_servo k / W dt = 0.008 per step) */
    g.shoe.press_time = 0.4;
    g.shoe.servo_speed = 0.2;
    g.count = 5;
    g.pitch = g.shoe.length;
    /* the harvester's plates (cases/parts/harvester_vehicle.json, 0.2 kg); a steel plate of this
       size would be 0.29 kg: either is a few % of the load */
    g.shoe_mass = 0.2;
    g.wheel_radius = 0.04;
    g.wheel_load = calibrate_segment_default_load(&g, soil_width, gravity);
    /* the harvester's rubber-band bushing (cases/parts/harvester_vehicle.json): 2e6 N/m, 200 N*s/m,
       33 N*m/rad about the pin (E I / p of its belt), 300 N*m/rad across; a flexible track, so the
       wheel's load reaches the outer shoes through the belt's bending only */
    g.bushing.stiffness = 2e6;
    g.bushing.damping = 200.0;
    g.bushing.rot_stiffness = 33.0;
    g.bushing.rot_damping = 0.01;
    g.bushing.tilt_stiffness = 300.0;
    /* tow: stretches 0.1 mm per 10 N of pull; damped near 0.15 of critical for the row's 1 kg */
    g.tow_stiffness = 1e5;
    g.tow_damping = 100.0;
    /* wheel on plate: 0.5 mm at 50 N, 0.18 of critical damping for a 0.2 kg shoe */
    g.wheel_stiffness = 1e5;
    g.wheel_damping = 50.0;
    /* 8 cm of bed behind the rear grouser, the 0.4 m row, 8 cm of drag and 8 cm before the end wall */
    g.bin_length = 0.6;
    /* a quarter of the row's length: the continuum has no floor under it, and on the plate tests'
       0.05 m the rigid floor 40 mm under the grouser tips held the row up and slowed its shear
       (docs/calibrate.md has both beds) */
    g.bed_height = 0.1;
    return g;
}

/* The row, its bushings, the wheel over its middle and the tow, into w. The rear shoe's centre at
   x0, grouser tips at tip, across y0..y1; shoes' filter mask shoe_mask. */
static td_status segment_build(td_world *w, const td_segment_spec *g, double w_soil, double x0, double tip, double y0,
                               double y1, uint32_t shoe_mask, td_body_id *shoes, td_body_id *wheel, td_error *err)
{
    const td_shoe_test_spec *S = &g->shoe;
    int n = g->count;
    for (int k = 0; k < n; ++k)
        shoes[k] = calibrate_shoe_body(w, S, TD_BODY_DYNAMIC, g->shoe_mass, w_soil, y0, y1, x0 + k * g->pitch, tip,
                                       TD_CAT_SHOE, shoe_mask);
    double t = S->thickness, L = S->length, m = g->shoe_mass;
    double i_min = fmin(m * (w_soil * w_soil + t * t), fmin(m * (L * L + t * t), m * (L * L + w_soil * w_soil))) / 12.0;
    int k_bus = 0;
    void *bus = track_bushing_params(&g->bushing, i_min, &k_bus, "calibrate --segment", err);
    if (!bus) return err->status ? err->status : TD_ERR_INPUT;
    td_element_spec e = {0};
    e.kind = k_bus;
    e.params = bus;
    e.anchor_a = v3(0.5 * g->pitch, 0.0, 0.0);
    e.anchor_b = v3(-0.5 * g->pitch, 0.0, 0.0);
    e.axis_a = e.axis_b = v3(0.0, 1.0, 0.0);
    for (int k = 0; k + 1 < n; ++k) {
        snprintf(e.name, sizeof e.name, "bushing_%02d", k);
        e.a = shoes[k], e.b = shoes[k + 1];
        world_add_element(w, &e);
    }
    td_free(bus);

    /* the wheel, 0.2 mm above the plates; it rests on them once the servo has lowered it */
    double z_pin = tip + S->grouser_h + 0.5 * t, xc = x0 + 0.5 * (n - 1) * g->pitch;
    td_body_spec b = td_body_spec_default();
    snprintf(b.name, sizeof b.name, "wheel");
    b.kind = TD_BODY_PRESCRIBED;
    b.mass = 1.0;
    b.inertia = m3_diag(v3(1e-3, 1e-3, 1e-3));
    b.position = v3(xc, 0.5 * (y0 + y1), z_pin + 0.5 * t + g->wheel_radius + 2e-4);
    *wheel = world_add_body(w, &b);
    td_shape_spec sh = td_shape_spec_default(TD_SHAPE_CYLINDER);
    sh.material = 0;
    sh.category = TD_CAT_WHEEL;
    sh.mask = TD_CAT_SHOE;
    sh.u.cylinder.radius = g->wheel_radius;
    sh.u.cylinder.half_length = 0.5 * (y1 - y0);
    sh.local.q = quat_from_axis_angle(v3(1.0, 0.0, 0.0), 0.5 * TD_PI); /* its axis along y */
    world_add_shape(w, *wheel, &sh);
    td_penalty_params pp = {.k = g->wheel_stiffness, .e = 1.0, .c = g->wheel_damping, .d_ramp = 1e-4,
                            .v_s = 0.01, .v_d = 0.02, .max_depth = 1e-3, .rate_limit = TD_PENALTY_LIMIT_NONE};
    td_contact_spec cs = {0, 0, law_find("penalty"), &pp};
    world_add_contact_law(w, &cs);

    /* the tow: from the wheel's frame to the front pin, along x */
    td_spring_params tp = {g->tow_stiffness, g->tow_damping, 0.0};
    td_element_spec tow = {0};
    snprintf(tow.name, sizeof tow.name, "tow");
    tow.kind = element_find("spring");
    if (tow.kind < 0) return td_error_set(err, TD_ERR_INPUT, "calibrate --segment: this build has no 'spring' element");
    tow.a = *wheel, tow.b = shoes[n - 1];
    tow.anchor_a = v3_sub(v3(x0 + (n - 0.5) * g->pitch, b.position.y, z_pin), b.position);
    tow.anchor_b = v3(0.5 * g->pitch, 0.0, 0.0);
    tow.axis_a = tow.axis_b = v3(1.0, 0.0, 0.0);
    tow.params = &tp;
    world_add_element(w, &tow);
    return TD_OK;
}

td_status calibrate_segment_run(const td_calibrate_spec *s, const td_lab_options *o, const char *preset_path,
                                const td_segment_spec *g, td_segment_soils soils, td_shoe_result *res,
                                td_error *err)
{
    memset(res, 0, sizeof *res);
    const td_shoe_test_spec *S = &g->shoe;
    int n = g->count;
    if (n < 2 || n > TD_SEGMENT_SHOES_MAX)
        return td_error_set(err, TD_ERR_INPUT, "calibrate --segment: expected 2 to %d shoes, got %d",
                            TD_SEGMENT_SHOES_MAX, n);
    if (!(g->bed_height > 0.0))
        return td_error_set(err, TD_ERR_INPUT, "calibrate --segment: expected a positive bed height, got %g m",
                            g->bed_height);
    if (!(g->wheel_load > 0.0))
        return td_error_set(err, TD_ERR_INPUT, "calibrate --segment: expected a positive wheel load, got %g N",
                            g->wheel_load);
    double x_end = 0.08 + (n - 0.5) * g->pitch;
    double j_max = 0.0;
    for (int k = 0; k < TD_SHOE_SLIPS; ++k) j_max = fmax(j_max, S->slips[k] * S->contact_length);
    double bin = fmax(g->bin_length, x_end + j_max + 0.08);
    double Wy = s->plate.bin_width, area = n * S->length * Wy;
    td_body_id shoes[TD_SEGMENT_SHOES_MAX], wheel;

    td_case c;
    td_status st = calibrate_shoe_terrain(s, S, preset_path, bin + 0.1, &c, err);
    if (st != TD_OK) {
        case_free(&c);
        return st;
    }
    td_soil_params sp = c.terrain->soil.params;

    /* continuum: every shoe's edges half a cell off the 2.5 mm nodes (the pitch is 32 cells) */
    td_world *w = calibrate_lab_world(s, o->threads, TD_PLANAR_XZ);
    td_terrain_spec t = *c.terrain;
    t.floor_material = 0;
    td_body_id ground;
    st = segment_build(w, g, Wy, 0.08 + 1.25e-3, 5e-4, 1.25e-3, Wy + 1.25e-3, TD_CAT_GROUND | TD_CAT_WHEEL, shoes,
                       &wheel, err);
    td_shoe_rig rig = {wheel, true, shoes, n, NULL, g->wheel_load, t.floor_z};
    if (st == TD_OK && (st = terrain_build(w, &t, &ground, err)) == TD_OK && (st = world_finalize(w, err)) == TD_OK)
        st = calibrate_shoe_drive(w, &rig, S, s->dt, j_max, "segment on the continuum", o->quiet, &res->continuum,
                                  err);
    world_destroy(w);
    case_free(&c);
    if (st != TD_OK || soils == TD_SEGMENT_CONTINUUM) {
        if (st == TD_OK) calibrate_shoe_results(S, &sp, area, res);
        return st;
    }

    /* DEM */
    double r_max = calibrate_lab_r_max(&s->soil.deposit);
    td_deposit_spec d = calibrate_lab_bin(s, o, bin, Wy, g->bed_height);
    td_bed bed;
    memset(&bed, 0, sizeof bed);
    char bed_name[64];
    snprintf(bed_name, sizeof bed_name, "segment_%.0fmm.bed", 1e3 * g->bed_height);
    if ((st = calibrate_lab_bed(s, &d, g->bed_height, o, bed_name, &bed, err)) != TD_OK) {
        bed_free(&bed);
        return st;
    }
    rig.surface = calibrate_lab_surface(&bed, 0.05, bin - 0.05, 0.0, Wy, r_max);
    double tip = calibrate_lab_max_top(&bed, 0.08 - 0.5 * S->length, x_end) + 5e-4;
    w = calibrate_lab_world(s, o->threads, TD_PLANAR_XZ);
    double ye = 0.1 * Wy + 2.0 * r_max;
    st = segment_build(w, g, Wy, 0.08, tip, -ye, Wy + ye, TD_CAT_WHEEL, shoes, &wheel, err);
    rig.driven = wheel;
    td_particles *ps = st == TD_OK ? calibrate_lab_attach(w, s, &d, &bed, err) : NULL;
    rig.grains = ps;
    if (st == TD_OK)
        st = ps ? calibrate_shoe_drive(w, &rig, S, s->dt, j_max, "segment on the grains", o->quiet, &res->dem, err)
                : (err->status ? err->status : TD_ERR_INPUT);
    if (ps && !o->quiet)
        fprintf(stderr, "calibrate: segment bed: %d grains, bin %.2f m, %.0f mm deep, porosity %.3f\n",
                particles_count(ps), bin, 1e3 * g->bed_height, bed.info.porosity);
    world_destroy(w);
    bed_free(&bed);
    if (st != TD_OK) return st;
    calibrate_shoe_results(S, &sp, area, res);
    return TD_OK;
}

td_status calibrate_segment_write(const char *dir, const td_segment_spec *g, const td_shoe_result *r, td_error *err)
{
    char title[128];
    snprintf(title, sizeof title, "%d-shoe segment under a %.0f N wheel", g->count, g->wheel_load);
    td_status st = calibrate_shoe_write_as(dir, "segment", title, &g->shoe, r, err);
    if (st != TD_OK) return st;
    char path[1100];
    snprintf(path, sizeof path, "%s/segment_table.csv", dir);
    FILE *f = fopen(path, "a");
    if (!f) return td_error_set(err, TD_ERR_RUNTIME, "%s: cannot write", path);
    fprintf(f, "# %d shoes of %.6g kg, pitch %.6g m; wheel load %.6g N (servo target), radius %.6g m; "
               "DEM bed %.6g m deep\n",
            g->count, g->shoe_mass, g->pitch, g->wheel_load, g->wheel_radius, g->bed_height);
    fclose(f);
    printf("  at the end of the press: soil load %.2f N (DEM) %.2f N (continuum); wheel %.2f / %.2f N, target %.2f N\n",
           r->dem.press_load, r->continuum.press_load, r->dem.press_wheel, r->continuum.press_wheel, g->wheel_load);
    return TD_OK;
}

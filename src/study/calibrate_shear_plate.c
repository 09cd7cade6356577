/* src/study/calibrate_shear_plate.c: the grousered shear plate (calibrate_shear_plate.h).
 *
 * The plate is calibrate_shoe.c's shoe with the plate's length and grousers, and the test its
 * press-and-drag (calibrate_shoe_drive: a servo on the vertical speed holds the load, records
 * every 1 mm of drag). One bed serves every normal stress, as one plate bed serves every width:
 * the soil's rain recipe in a bin of the plate's length, the plate test's width (periodic: plane
 * strain) and bed height. The plate starts 0.05 m from the bin's end wall.
 */
#include "calibrate_shear_plate.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "io/bed.h"
#include "io/case.h"

td_shoe_test_spec calibrate_shear_plate_shoe(const td_shear_plate_test_spec *p, double normal_stress)
{
    td_shoe_test_spec S = td_shoe_test_spec_default();
    S.length = p->length;
    S.thickness = p->thickness;
    S.grouser_h = p->grouser_height;
    S.grouser_t = p->grouser_thickness;
    S.grousers = p->grousers;
    S.pressure = normal_stress;
    S.speed = p->speed;
    S.press_time = p->press_time;
    S.servo_speed = p->servo_speed;
    S.bin_length = p->bin_length;
    return S;
}

static double plate_x0(const td_shear_plate_test_spec *p) { return 0.05 + 0.5 * p->length; }

static void record_close(td_shear_plate_record *r)
{
    double W = 0.0;
    for (int i = 0; i < r->run.count; ++i) W += r->run.load[i];
    r->sigma_mean = r->run.count ? W / r->run.count / r->area : NAN;
}

td_status calibrate_shear_plate_run(const td_calibrate_spec *s, const td_lab_options *o, td_shear_plate_record *rec,
                                    td_error *err)
{
    const td_shear_plate_test_spec *P = &s->shear_plate;
    memset(rec, 0, sizeof *rec * (size_t)P->stress_count);
    double Wy = s->plate.bin_width, r_max = calibrate_lab_r_max(&s->soil.deposit), x0 = plate_x0(P);
    td_deposit_spec d = calibrate_lab_bin(s, o, P->bin_length, Wy, s->plate.bed_height);
    td_bed bed;
    memset(&bed, 0, sizeof bed);
    td_status st = calibrate_lab_bed(s, &d, s->plate.bed_height, o, "shear_plate.bed", &bed, err);
    if (st != TD_OK) {
        bed_free(&bed);
        return st;
    }
    double surface = calibrate_lab_surface(&bed, 0.05, P->bin_length - 0.05, 0.0, Wy, r_max);
    for (int k = 0; k < P->stress_count && st == TD_OK; ++k) {
        td_shear_plate_record *r = &rec[k];
        td_shoe_test_spec S = calibrate_shear_plate_shoe(P, P->normal_stress[k]);
        r->sigma_target = P->normal_stress[k];
        r->area = P->length * Wy;
        r->grains = bed.count;
        char what[96];
        snprintf(what, sizeof what, "shear plate %d of %d (%.4g kPa)", k + 1, P->stress_count, 1e-3 * S.pressure);
        st = calibrate_shoe_drag_grains(s, o, &S, &d, &bed, surface, x0, P->displacement, what, &r->run, err);
        record_close(r);
    }
    bed_free(&bed);
    return st;
}

td_status calibrate_shear_plate_continuum(const td_calibrate_spec *s, const td_lab_options *o, const char *preset_path,
                                          td_shear_plate_record *rec, td_error *err)
{
    const td_shear_plate_test_spec *P = &s->shear_plate;
    memset(rec, 0, sizeof *rec * (size_t)P->stress_count);
    double Wy = s->plate.bin_width, x0 = plate_x0(P);
    td_status st = TD_OK;
    for (int k = 0; k < P->stress_count && st == TD_OK; ++k) {
        td_shear_plate_record *r = &rec[k];
        td_shoe_test_spec S = calibrate_shear_plate_shoe(P, P->normal_stress[k]);
        r->sigma_target = P->normal_stress[k];
        r->area = P->length * Wy;
        td_case c;
        if ((st = calibrate_shoe_terrain(s, &S, preset_path, P->bin_length + 0.1, &c, err)) != TD_OK) {
            case_free(&c);
            break;
        }
        char what[96];
        snprintf(what, sizeof what, "shear plate %d of %d on the continuum", k + 1, P->stress_count);
        st = calibrate_shoe_drag_continuum(s, o, &S, &c, x0, P->displacement, what, &r->run, err);
        record_close(r);
        case_free(&c);
    }
    return st;
}

/* every record of every stress: drag, shear stress, normal stress (the measured load) */
static int plate_points(const td_shear_plate_record *rec, int count, double **j, double **t, double **sg)
{
    int cap = 0;
    for (int k = 0; k < count; ++k) cap += rec[k].run.count;
    *j = td_calloc((size_t)cap + 1, sizeof **j), *t = td_calloc((size_t)cap + 1, sizeof **t);
    *sg = td_calloc((size_t)cap + 1, sizeof **sg);
    int n = 0;
    for (int k = 0; k < count; ++k)
        for (int i = 0; i < rec[k].run.count; ++i, ++n) {
            (*j)[n] = rec[k].run.j[i];
            (*t)[n] = rec[k].run.pull[i] / rec[k].area;
            (*sg)[n] = fmax(rec[k].run.load[i], 1e-9) / rec[k].area;
        }
    return n;
}

td_status calibrate_shear_plate_fit_K(const td_shear_plate_record *rec, int count, double c, double phi,
                                      td_fit_result *fit, td_error *err)
{
    double *j, *t, *sg;
    int n = plate_points(rec, count, &j, &t, &sg);
    for (int i = 0; i < n; ++i) sg[i] = c + sg[i] * tan(phi);  /* the asymptote at each record */
    td_status st = calibrate_fit_janosi(j, t, sg, n, fit, err);
    td_free(j), td_free(t), td_free(sg);
    return st;
}

td_status calibrate_shear_plate_fit_bevameter(const td_shear_plate_record *rec, int count, td_fit_result *fit,
                                              td_error *err)
{
    double *j, *t, *sg;
    int n = plate_points(rec, count, &j, &t, &sg);
    td_status st = calibrate_fit_shear_plate(j, t, sg, n, fit, err);
    td_free(j), td_free(t), td_free(sg);
    return st;
}

void calibrate_shear_plate_free(td_shear_plate_record *rec, int count)
{
    for (int k = 0; k < count; ++k) calibrate_shoe_run_free(&rec[k].run);
}

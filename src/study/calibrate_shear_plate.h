/* src/study/calibrate_shear_plate.h: the grousered shear plate of `trackdem calibrate`
 * (docs/calibrate.md, "The grousered shear plate"): a rigid plate with grousers pressed to a normal
 * stress and dragged on a bed of the soil's grains, at each normal stress of SOIL.json's
 * "shear_plate": the Bevameter's shear test, where terramechanics takes c, phi and K from for
 * tracks. Two fits of its curves: c, phi and K jointly (the Bevameter's set, written as a second
 * preset), and K alone with the shear box's c and phi (does the soil's strength with one K describe
 * a grousered plate?). The box's K belongs to the box (a confined sample sheared on an imposed
 * plane).
 */
#ifndef TD_CALIBRATE_SHEAR_PLATE_H
#define TD_CALIBRATE_SHEAR_PLATE_H

#include "calibrate_fit.h"
#include "calibrate_shoe.h"

typedef struct td_shear_plate_record {
    double sigma_target;   /* Pa   the servo's load over the plan area */
    double area;           /* m^2  plan area: length x the soil's width */
    td_shoe_run run;       /*      records every 1 mm of drag: j, pull (N), sinkage, load (N) */
    double sigma_mean;     /* Pa   mean load over the drag / area */
    int grains;            /*      0 on the continuum */
} td_shear_plate_record;

/* The press-and-drag spec of the plate at one normal stress. */
td_shoe_test_spec calibrate_shear_plate_shoe(const td_shear_plate_test_spec *p, double normal_stress);
/* Every normal stress of s->shear_plate on one bed of the grains (OUT/shear_plate.bed; rec:
   s->shear_plate.stress_count records, free with calibrate_shear_plate_free). */
td_status calibrate_shear_plate_run(const td_calibrate_spec *s, const td_lab_options *o, td_shear_plate_record *rec,
                                    td_error *err);
/* The same plate and stresses on the continuum terrain of the preset at preset_path. */
td_status calibrate_shear_plate_continuum(const td_calibrate_spec *s, const td_lab_options *o, const char *preset_path,
                                          td_shear_plate_record *rec, td_error *err);
/* K of tau = tau_max (1 - e^(-j/K)) over every record of every stress jointly: tau = pull / area,
   tau_max = c + (load / area) tan phi at the record (c, phi given: the shear box's). */
td_status calibrate_shear_plate_fit_K(const td_shear_plate_record *rec, int count, double c, double phi,
                                      td_fit_result *fit, td_error *err);
/* The Bevameter's fit of the same records: c, phi and K jointly (calibrate_fit_shear_plate). */
td_status calibrate_shear_plate_fit_bevameter(const td_shear_plate_record *rec, int count, td_fit_result *fit,
                                              td_error *err);
void calibrate_shear_plate_free(td_shear_plate_record *rec, int count);

#endif

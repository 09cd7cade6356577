/* src/study/calibrate.h: `trackdem calibrate SOIL.json` (docs/calibrate.md): the virtual plate and
 * shear-box tests of calibrate_lab.c (and the grousered shear plate of calibrate_shear_plate.c), the fits of calibrate_fit.c, and the files: a terrain preset
 * that a case includes ("include": "OUT/soil_preset.json" gives it "terrain": {"soil": {...}}),
 * calibrate.json with every number and interval, plate.csv, shear.csv and plots.
 */
#ifndef TD_CALIBRATE_H
#define TD_CALIBRATE_H

#include "calibrate_fit.h"
#include "calibrate_lab.h"
#include "calibrate_shear_plate.h"

typedef struct td_calibrate_result {
    int plate_count;
    td_plate_record plate[TD_CALIB_WIDTHS_MAX];
    int shear_count;
    td_shear_record shear[TD_CALIB_STRESSES_MAX];
    td_fit_result bekker;        /* {k_c, k_phi, n}: the one written (k_c held at 0 when the free fit's is < 0) */
    td_fit_result bekker_free;   /* {k_c, k_phi, n} with k_c free */
    bool bekker_kc_held;         /* the written fit holds k_c = 0 */
    td_fit_result mohr_coulomb;  /* {c, phi} through the peak stresses */
    td_fit_result janosi;        /* {K} of the shear box */
    int shear_plate_count;       /* 0 without SOIL.json's "shear_plate" */
    td_shear_plate_record shear_plate[TD_CALIB_STRESSES_MAX];
    td_fit_result janosi_plate;  /* {K} of the grousered shear plate's curves with the box's c and phi */
    td_fit_result bevameter;     /* {c, phi, K} of the shear plate's curves jointly: soil_preset_shear_plate.json */
    double z_fit_min;            /* m    the Bekker fit uses records with z >= this */
    double gamma;                /* N/m^3 bulk unit weight of the plate bed */
    double delta;                /* rad  grain-wall friction angle atan(mu) */
    double wall_s;               /* s    whole calibration */
} td_calibrate_result;

/* Runs the tests and the fits. TD_ERR_RUNTIME when a test fails or a fit has no solution. */
td_status calibrate_run(const td_calibrate_spec *spec, const td_lab_options *opt, td_calibrate_result *res,
                        td_error *err);
/* Writes out_dir/soil_preset.json, calibrate.json, plate.csv, shear.csv, plots/ (gnuplot); with a shear
   plate also shear_plate.csv and soil_preset_shear_plate.json. */
td_status calibrate_write(const char *out_dir, const td_calibrate_spec *spec, const td_calibrate_result *res,
                          td_error *err);
/* Prints the fitted parameters with their intervals (stdout). */
void calibrate_print(const td_calibrate_spec *spec, const td_calibrate_result *res);
void calibrate_result_free(td_calibrate_result *res);

#endif

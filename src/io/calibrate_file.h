/* src/io/calibrate_file.h: the SOIL.json of `trackdem calibrate` (docs/calibrate.md) into specs.
 *
 *   {"name": "soilbin_sand",
 *    "soil": "../soilbin_blade.json",           a soil-bin case: its materials, "soil_bin" (grains, law,
 *                                               sizes, porosity, rain) and "dt" are the soil tested
 *    "set": ["soil_bin.cohesion=2000"],         optional --set overrides of that case (a cohesive variant)
 *    "plate": {"widths": ["20 mm", "30 mm", "45 mm"], "bin": ["0.2 m", "0.05 m"], "bed_height": "0.05 m",
 *              "speed": "0.02 m/s", "depth": "15 mm", "thickness": "10 mm"},
 *    "shear": {"normal_stress": ["1 kPa", "2 kPa", "4 kPa"], "box": ["0.08 m", "0.05 m", "0.04 m"],
 *              "speed": "0.01 m/s", "displacement": "8 mm", "gap": "1 mm", "servo_speed": "0.05 m/s",
 *              "consolidation_time": "0.1 s"},
 *    "shear_plate": {"normal_stress": ["1.5 kPa", "3 kPa", "4.5 kPa"], "length": "150 mm", "grousers": 3,
 *                    "grouser_height": "10 mm", "grouser_thickness": "5 mm", "thickness": "8 mm",
 *                    "speed": "0.04 m/s", "displacement": "60 mm", "press_time": "0.3 s",
 *                    "servo_speed": "0.2 m/s", "bin": "0.4 m"}}       optional
 *
 * Every error names the file and the JSON path (exit 2); an error of the soil case (or of a "set"
 * override) is prefixed with "SOIL.json: soil: " and names the soil case and its path.
 */
#ifndef TD_CALIBRATE_FILE_H
#define TD_CALIBRATE_FILE_H

#include "core/core.h"
#include "core/types.h"
#include "io/case_particles.h"

enum { TD_CALIB_WIDTHS_MAX = 8, TD_CALIB_STRESSES_MAX = 8, TD_CALIB_SETS_MAX = 32 };

/* The plate-sinkage test: a rigid strip plate (a box across the periodic width) pressed into a bed
   at constant speed. */
typedef struct td_plate_test_spec {
    int width_count;
    double widths[TD_CALIB_WIDTHS_MAX]; /* m    plate widths b along x (the strip spans the bin's y period) */
    double bin_length;                  /* m    bin along x (end walls) */
    double bin_width;                   /* m    bin along y (periodic: plane strain) */
    double bed_height;                  /* m    bed cut flat at this height */
    double speed;                       /* m/s  plate speed downward */
    double depth;                       /* m    sinkage at which the test stops */
    double thickness;                   /* m    plate thickness (its box's height) */
} td_plate_test_spec;

/* The direct shear box: lower box fixed, upper ring and lid moved along x; the lid holds the normal
   stress by a servo on its vertical speed. */
typedef struct td_shear_test_spec {
    int stress_count;
    double normal_stress[TD_CALIB_STRESSES_MAX]; /* Pa  lid stress targets */
    double length;                      /* m    box inside along x (the shear direction) */
    double width;                       /* m    along y (periodic) */
    double height;                      /* m    sample height; the shear plane at half of it */
    double speed;                       /* m/s  ring speed along x */
    double displacement;                /* m    shear displacement at which the test stops */
    double gap;                         /* m    opening between lower box and ring */
    double servo_speed;                 /* m/s  the lid's largest vertical speed (at 100 % force error) */
    double consolidation_time;          /* s    lid loading before the shear starts */
} td_shear_test_spec;

/* The grousered shear plate (the Bevameter's shear test, where terramechanics takes Janosi's K from
   for tracks): a rigid plate with grousers underneath, pressed to a normal stress by a servo on its
   vertical speed and dragged along x, the servo holding the load, at each normal stress. Optional:
   without it the preset's K is the shear box's. */
typedef struct td_shear_plate_test_spec {
    bool enabled;                       /* "shear_plate" given */
    int stress_count;
    double normal_stress[TD_CALIB_STRESSES_MAX]; /* Pa  load over the plate's plan area */
    double length;                      /* m    plate along x (the drag) */
    int grousers;                       /*      grousers under it, evenly from end to end */
    double grouser_height;              /* m    below the plate */
    double grouser_thickness;           /* m    along x */
    double thickness;                   /* m    plate thickness */
    double speed;                       /* m/s  drag speed */
    double displacement;                /* m    drag at which the test stops */
    double press_time;                  /* s    loading before the drag */
    double servo_speed;                 /* m/s  the servo's largest vertical speed (at 100 % load error) */
    double bin_length;                  /* m    its bed's bin along x (the plate test's width and bed height) */
} td_shear_plate_test_spec;

typedef struct td_calibrate_spec {
    char path[512];                     /* SOIL.json as given */
    char name[TD_NAME_MAX];             /* "name", or the file's base name */
    char soil_case[1024];               /* the soil-bin case, resolved against SOIL.json's folder */
    char set[TD_CALIB_SETS_MAX][512];   /* "set": the overrides applied to it */
    int set_count;
    td_case_soil soil;                  /* its soil_bin: grains, law, deposit recipe */
    char soil_material[TD_NAME_MAX];    /* the grains' material name */
    double dt;                          /* s   the soil case's step */
    td_plate_test_spec plate;
    td_shear_test_spec shear;
    td_shear_plate_test_spec shear_plate;
} td_calibrate_spec;

/* The plate and shear-box defaults (the sizes of docs/calibrate.md's default run). */
td_plate_test_spec td_plate_test_spec_default(void);
td_shear_test_spec td_shear_test_spec_default(void);
td_shear_plate_test_spec td_shear_plate_test_spec_default(void);  /* enabled = false */

/* Reads SOIL.json and its soil case. TD_ERR_INPUT with "file: path: what was expected". */
td_status calibrate_file_load(const char *path, td_calibrate_spec *spec, td_error *err);

#endif

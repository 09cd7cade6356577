/* src/study/calibrate_segment.h: issue 14 item 3's second part (docs/calibrate.md): a short track
 * segment of grousered shoes (the --shoe shoe), linked by the vehicle track's bushings, under a road
 * wheel that a servo presses with a vertical load, pressed and dragged on the DEM bed of SOIL.json
 * and on the continuum preset calibrated from it; sinkage and pull at four slips.
 * `trackdem calibrate SOIL.json --segment` (after a calibration into the same --out).
 */
#ifndef TD_CALIBRATE_SEGMENT_H
#define TD_CALIBRATE_SEGMENT_H

#include "calibrate_shoe.h"
#include "mb/track.h"

enum { TD_SEGMENT_SHOES_MAX = 20 };

typedef struct td_segment_spec {
    td_shoe_test_spec shoe;        /* the shoe, the slips, the drag, the press and the servo (--shoe's);
                                 shoe.pressure is unused: the load is wheel_load */
    int count;                /* shoes in the row */
    double pitch;             /* m     pin to pin (the shoe's length: the plates abut) */
    double shoe_mass;         /* kg    per shoe */
    double wheel_radius;      /* m     the road wheel: a cylinder across the segment */
    double wheel_load;        /* N     the servo's target on the wheel */
    td_bushing_spec bushing;  /* between consecutive shoes, as track_build makes it */
    double tow_stiffness;     /* N/m   the horizontal spring from the wheel's frame to the front pin */
    double tow_damping;       /* N*s/m */
    double wheel_stiffness;   /* N/m   the wheel-plate penalty contact (frictionless: a free wheel) */
    double wheel_damping;     /* N*s/m */
    double bin_length;        /* m     DEM bin along x */
    double bed_height;        /* m     DEM bed depth (saved as segment_<mm>mm.bed) */
} td_segment_spec;
/* 5 shoes, 3 kPa of mean ground pressure over their plan area (the shoe's) from the wheel's load
   and the shoes' weight together. */
td_segment_spec td_segment_spec_default(double soil_width, double gravity);
/* The default's wheel load for count shoes: 3 kPa over their plan area less their weight (N). */
double calibrate_segment_default_load(const td_segment_spec *g, double soil_width, double gravity);

typedef enum td_segment_soils {
    TD_SEGMENT_BOTH = 0,      /* the DEM bed and the continuum */
    TD_SEGMENT_CONTINUUM,     /* the continuum only (tests, a quick look) */
} td_segment_soils;

/* Runs the segment on the soils asked (res->dem stays empty for the continuum only); the preset
   from preset_path. res: calibrate_shoe_free. */
td_status calibrate_segment_run(const td_calibrate_spec *s, const td_lab_options *o, const char *preset_path,
                                const td_segment_spec *g, td_segment_soils soils, td_shoe_result *res,
                                td_error *err);
/* out_dir/segment.csv, segment_table.csv, plots/segment.png; prints the table. */
td_status calibrate_segment_write(const char *out_dir, const td_segment_spec *g, const td_shoe_result *res,
                                  td_error *err);

#endif

/* src/study/calibrate_shoe.h: issue 14 item 3, resolved against continuum (docs/calibrate.md):
 * one grousered shoe pressed to a load and dragged on the DEM bed of SOIL.json, and the same shoe on
 * the continuum terrain of the preset that `trackdem calibrate` wrote from that soil; sinkage and
 * pull at four slips; and the McKyes-Ali draught of the soilbin_blade blade with the calibrated
 * c and phi. `trackdem calibrate SOIL.json --shoe` (after a calibration into the same --out).
 */
#ifndef TD_CALIBRATE_SHOE_H
#define TD_CALIBRATE_SHOE_H

#include "calibrate_lab.h"
#include "io/case.h"
#include "terrain/soil.h"

enum { TD_SHOE_SLIPS = 4 };

typedef struct td_shoe_test_spec {
    double length;        /* m    shoe plate along x (the travel) */
    double thickness;     /* m    plate thickness */
    double grouser_h;     /* m    grouser height below the plate */
    double grouser_t;     /* m    grouser thickness along x */
    int grousers;         /*      grousers under the plate, evenly from end to end (2: one under each end) */
    double pressure;      /* Pa   vertical load over the plate's plan area (force-controlled) */
    double contact_length;/* m    l: a shoe under a track at slip i is sheared by j = i x, x from 0 to l */
    double slips[TD_SHOE_SLIPS];
    double speed;         /* m/s  drag speed */
    double press_time;    /* s    loading before the drag */
    double servo_speed;   /* m/s  */
    double bin_length;    /* m    DEM bin along x */
} td_shoe_test_spec;
td_shoe_test_spec td_shoe_test_spec_default(void);

typedef struct td_shoe_run {
    int count;
    double *j;            /* m    drag displacement (the shoes' mean x travel) */
    double *pull;         /* N    horizontal force of the soil against the drag (all shoes) */
    double *sinkage;      /* m    plate bottom below the surface (mean over the shoes, at their centres) */
    double *load;         /* N    vertical force of the soil on the shoes */
    double *wheel;        /* N    the servo's reading: the wheel's load (segment), the soil's (one shoe) */
    double *spread;       /* m    deepest less shallowest shoe's sinkage (0 for one shoe) */
    double press_load;    /* N    load, mean over the last quarter of the press */
    double press_wheel;   /* N    wheel, the same mean */
    double wall_s;
    int64_t steps;
} td_shoe_run;

typedef struct td_shoe_result {
    td_shoe_run dem, continuum;
    double pull_dem[TD_SHOE_SLIPS], pull_cont[TD_SHOE_SLIPS];   /* N  mean pull over j in [0, i l] */
    double sink_dem[TD_SHOE_SLIPS], sink_cont[TD_SHOE_SLIPS];   /* m  sinkage at j = i l */
    double pull_wong[TD_SHOE_SLIPS]; /* N  (A c + W tan phi)(1 - K/(i l)(1 - e^(-i l/K))) with the preset,
                                        W the continuum run's mean load over the passage */
    double K_shoe, K_shoe_ci95;      /* m  Janosi K of the DEM shoe's pull curve (asymptote A c + W tan phi
                                        with the preset's c, phi and the measured load W) */
    double mckyes_draught;           /* N  McKyes-Ali, soilbin_blade's blade, calibrated c, phi */
    double mckyes_vertical;          /* N  */
    double mckyes_beta;              /* rad */
} td_shoe_result;

/* Runs both shoe tests (the preset read from preset_path; the continuum's alone with continuum_only,
   res->dem then empty) and the McKyes estimate. */
td_status calibrate_shoe_run(const td_calibrate_spec *s, const td_lab_options *o, const char *preset_path,
                             const td_shoe_test_spec *shoe, bool continuum_only, td_shoe_result *res, td_error *err);
/* out_dir/shoe.csv, shoe_table.csv, plots/shoe.png; prints the table. */
td_status calibrate_shoe_write(const char *out_dir, const td_shoe_test_spec *shoe, const td_shoe_result *res,
                               td_error *err);
void calibrate_shoe_free(td_shoe_result *res);

/* ---- the pieces the segment (calibrate_segment.c) is built of too ---- */

/* A shoe body (plate and its grousers) centred on its plate at x, grouser tips at tip_z, across y
   from y0 to y1, of material 0, with the collision filter category/mask. A dynamic shoe gets mass
   and the plate's inertia over the soil's width w_soil (so that it is the same on both soils). */
td_body_id calibrate_shoe_body(td_world *w, const td_shoe_test_spec *S, td_body_kind kind, double mass, double w_soil,
                               double y0, double y1, double x, double tip_z, uint32_t category, uint32_t mask);
/* The preset at preset_path read through a case that includes it, its soil patch under a bed
   x_max long (2.5 mm cells, Bekker's b = the shoe's length): c->terrain (case_free it). */
td_status calibrate_shoe_terrain(const td_calibrate_spec *s, const td_shoe_test_spec *S, const char *preset_path,
                                 double x_max, td_case *c, td_error *err);

/* What one press-and-drag moves and measures. */
typedef struct td_shoe_rig {
    td_body_id driven;        /* prescribed: the shoe itself, or the segment's wheel */
    bool servo_on_driven;     /* the servo reads the driven body's force (the wheel's load), else the
                                 soil's on the shoes */
    const td_body_id *shoes;  /* the bodies the soil's force is measured on */
    int shoe_count;
    const td_particles *grains; /* the DEM soil, or NULL: the continuum (the soil's force is then the
                                   shoes' and the driven body's contact forces) */
    double target;            /* N  the servo's vertical force */
    double surface;           /* m  the soil's surface (sinkage from it) */
} td_shoe_rig;
/* Press for S->press_time, then drag along +x at S->speed to j_max, the servo holding the target;
   a record every 1 mm of drag into R (free with calibrate_shoe_run_free). */
td_status calibrate_shoe_drive(td_world *w, const td_shoe_rig *rig, const td_shoe_test_spec *S, double dt, double j_max,
                               const char *what, bool quiet, td_shoe_run *R, td_error *err);
void calibrate_shoe_run_free(td_shoe_run *r);
/* One press-and-drag of S's body (one shoe or plate, prescribed) centred at x: on the continuum of
   c (calibrate_shoe_terrain's case), half a cell off its nodes; or on the grains of bed (its bin d,
   sinkage from surface), its grouser tips 0.5 mm above the highest grain under it. */
td_status calibrate_shoe_drag_continuum(const td_calibrate_spec *s, const td_lab_options *o, const td_shoe_test_spec *S,
                                        const td_case *c, double x, double j_max, const char *what, td_shoe_run *R,
                                        td_error *err);
td_status calibrate_shoe_drag_grains(const td_calibrate_spec *s, const td_lab_options *o, const td_shoe_test_spec *S,
                                     const td_deposit_spec *d, const td_bed *bed, double surface, double x,
                                     double j_max, const char *what, td_shoe_run *R, td_error *err);
/* From the two runs in res: pull and sinkage at the slips, Wong's closed form on the preset's soil
   sp for plan area area, and the K of the DEM run's pull curve. */
void calibrate_shoe_results(const td_shoe_test_spec *S, const td_soil_params *sp, double area, td_shoe_result *res);
/* out_dir/NAME.csv, NAME_table.csv, plots/NAME.png (titled title) and the table on stdout. */
td_status calibrate_shoe_write_as(const char *out_dir, const char *name, const char *title, const td_shoe_test_spec *S,
                                  const td_shoe_result *r, td_error *err);

#endif

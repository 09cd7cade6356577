/* src/study/calibrate_lab.h: the virtual laboratory of `trackdem calibrate` (docs/calibrate.md):
 * a plate-sinkage test per plate width and a direct shear box per normal stress, on beds of the
 * soil's grains made by the deposit code, with the DEM engine's body walls as plate and box.
 */
#ifndef TD_CALIBRATE_LAB_H
#define TD_CALIBRATE_LAB_H

#include "dem/deposit.h"
#include "io/calibrate_file.h"
#include "mb/world.h"

/* One plate test: pressure against sinkage, one record per 1/50 of the depth (the force averaged
   over the record's steps). */
typedef struct td_plate_record {
    double b;           /* m    plate width */
    double area;        /* m^2  b times the bin's periodic width */
    double surface;     /* m    bed surface under the plate: mean of its columns' highest grain tops */
    int count;
    double *z;          /* m    sinkage of the plate's bottom below the surface */
    double *p;          /* Pa   vertical force of the grains on the plate over its area */
    double porosity;    /* 1    the bed's core porosity (deposit_to_bed) */
    int grains;
    int64_t steps;
    double wall_s;      /* s */
} td_plate_record;

/* One shear test: shear stress against shear displacement (one record per 1/80 of the
   displacement), with the normal stress on the shear plane measured at each record. */
typedef struct td_shear_record {
    double sigma_target;   /* Pa  the lid's stress target */
    double area;           /* m^2 shear plane: box length x width */
    double sigma_weight;   /* Pa  weight of the grains above the shear plane over its area */
    int count;
    double *j;             /* m   shear displacement (ring travel) */
    double *tau;           /* Pa  horizontal force of the grains on ring and lid over the area */
    double *sigma;         /* Pa  lid force over the area plus sigma_weight */
    double tau_peak;       /* Pa  largest tau (3-record running mean) */
    double j_peak;         /* m   where */
    double tau_residual;   /* Pa  mean tau over the last quarter of the displacement */
    double sigma_mean;     /* Pa  mean sigma over the shear */
    int grains;
    int64_t steps;
    double wall_s;         /* s */
} td_shear_record;

typedef struct td_lab_options {
    int threads;           /* OpenMP threads of the DEM steps */
    bool quiet;            /* no progress lines */
    const char *bed_dir;   /* folder where the beds are saved (plate.bed, shear.bed), or NULL */
    bool reuse_beds;       /* load bed_dir's beds when they are there instead of depositing */
} td_lab_options;

/* Runs every plate width of spec (rec: spec->plate.width_count records, filled; free with
   calibrate_plate_free). A runtime fault of the DEM step is TD_ERR_RUNTIME. */
td_status calibrate_plate_run(const td_calibrate_spec *spec, const td_lab_options *opt, td_plate_record *rec,
                              td_error *err);
/* Runs every normal stress of spec (rec: spec->shear.stress_count records). */
td_status calibrate_shear_run(const td_calibrate_spec *spec, const td_lab_options *opt, td_shear_record *rec,
                              td_error *err);
void calibrate_plate_free(td_plate_record *rec, int count);

/* The pieces the tests are built of, shared with the shoe cross-validation (calibrate_shoe.c). */
typedef struct td_lab_progress {
    bool quiet;
    double t0, last;   /* s  wall time at the start and at the last line */
} td_lab_progress;
/* "calibrate: WHAT: DONE of TOTAL UNIT, elapsed, ETA" on stderr, at most every 5 s of wall time. */
void calibrate_lab_progress(td_lab_progress *p, const char *what, double done, double total, const char *unit);
/* Largest radius of the soil's size distribution (m). */
double calibrate_lab_r_max(const td_deposit_spec *d);
/* The soil's deposition in a test bin length x width (m), periodic across (y), walled along x, its
   bed rained a little above cut (m) and cut there (calibrate_lab_bed). */
td_deposit_spec calibrate_lab_bin(const td_calibrate_spec *s, const td_lab_options *opt, double length, double width,
                                  double cut);
/* A bed in the bin of d: loaded from opt->bed_dir/name when reuse is asked and it is there, else
   rained, cut at cut (m), re-settled 50 ms and saved there. */
td_status calibrate_lab_bed(const td_calibrate_spec *s, const td_deposit_spec *d, double cut, const td_lab_options *opt,
                            const char *name, td_bed *bed, td_error *err);
/* An explicit world (the soil's dt and gravity, planar lock planar) holding the grains' material as
   material 0. */
struct td_world *calibrate_lab_world(const td_calibrate_spec *s, int threads, td_planar planar);
/* A box body from lo to hi (world), of material 0, colliding with no body (mask 0). */
td_body_id calibrate_lab_box(struct td_world *w, const char *name, td_body_kind kind, td_vec3 lo, td_vec3 hi);
/* Finalizes w, gives it bed's grains in d's bin and attaches the body walls; NULL with err set. */
td_particles *calibrate_lab_attach(struct td_world *w, const td_calibrate_spec *s, const td_deposit_spec *d,
                                   const td_bed *bed, td_error *err);
/* Force of the grains on body (the sum over its walls) at the last step (N). */
td_vec3 calibrate_lab_force(const td_particles *ps, td_body_id body);
/* Mean of the highest grain tops of the 2 r_max columns over [x0, x1] x [y0, y1] (m). */
double calibrate_lab_surface(const td_bed *bed, double x0, double x1, double y0, double y1, double r_max);
/* Highest grain top over x in [x0, x1] (m). */
double calibrate_lab_max_top(const td_bed *bed, double x0, double x1);
void calibrate_shear_free(td_shear_record *rec, int count);

#endif

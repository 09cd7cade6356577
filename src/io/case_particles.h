/* src/io/case_particles.h: the "soil_bin" section of a case (case_particles.c): what a run needs
 * to make or load the DEM soil bed. */
#ifndef TD_CASE_PARTICLES_H
#define TD_CASE_PARTICLES_H

#include "dem/deposit.h"

typedef struct td_case_soil {
    td_deposit_spec deposit;   /* bin, size distribution, porosity, rain, relaxation (the step: the case's dt) */
    td_material material;      /* the grains' material (density kg/m^3, E Pa, nu) */
    int material_index;        /* its index in the case's materials */
    td_dem_pair_spec pair;     /* grain-grain and grain-wall contact */
    char load_bed[512];        /* bed file to load instead of depositing ("" = deposit) */
    char save_bed[512];        /* bed file to write once made ("" = none); relative to --out */
    double cut_height;         /* m  remove grains with centre above, 0 = no cut */
    double resettle_time;      /* s  settling after a load or a cut */
    td_hertz_params hertz;     /* the base law's keys as the law table reads them, copied into pair */
} td_case_soil;

#endif

/* src/io/case_analytic.h: the "analytic" section of a case file: the parameters of the papers'
 * analytic models (src/analytic/), read against their td_param_desc tables.
 *
 *   "analytic": {
 *     "tcpca":     { <tcpca_params_desc keys>, "groups": [{"speed": 0.3, "exciter_height": 0.02}, ...] },
 *     "tension":   { <tension_params_desc keys>, "road": "clayey_soil", "soil": { <tension_soil_desc keys> } },
 *     "harvester": { <harvester_params_desc keys>, "kinematics": "rigid_frame", "speeds": [0.2, ...],
 *                    "t_end": 3, "t_window": 1.5 }
 *   }
 * Every sub-object is optional (the paper's values are the defaults); keys starting with
 * "comment" are notes and ignored; any other unknown key is an error naming its JSON path.
 * Values are bare SI numbers until the io engineer's units parser is used here (case_read_params).
 */
#ifndef TD_CASE_ANALYTIC_H
#define TD_CASE_ANALYTIC_H

#include "analytic/harvester.h"
#include "analytic/tcpca.h"
#include "analytic/tension.h"
#include "core/core.h"

#define TD_ANALYTIC_MAX_LIST 64

typedef struct td_analytic_case {
    td_tcpca_params tcpca;
    td_tcpca_group groups[TD_ANALYTIC_MAX_LIST];  /* default: Table 2's nine */
    int group_count;
    td_tension_params tension;
    td_tension_road road;                          /* the road preset the soil started from */
    td_harvester_params harvester;
    td_harvester_run harvester_run;
    double speeds[TD_ANALYTIC_MAX_LIST];           /* m/s default: Table 2's ten */
    int speed_count;
} td_analytic_case;

/* Defaults of every model (the papers' values and our documented choices). */
void case_analytic_default(td_analytic_case *c);

/* Reads the "analytic" section of the case at path (NULL: defaults only), after applying the
   overrides "analytic.tension.pretension=50000" (the "analytic." prefix may be left out). Bad
   input returns TD_ERR_INPUT with "file: json.path: what was expected" in err. */
td_status case_analytic_load(const char *path, const char *const *overrides, int override_count,
                             td_analytic_case *c, td_error *err);

#endif

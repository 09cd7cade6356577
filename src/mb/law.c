/* src/mb/law.c: the contact-law registry. A new law is one file in kernels/ plus one row here. */
#include "law.h"

#include <math.h>
#include <string.h>

#include "law_cohesion.h"
#include "law_hertz.h"
#include "law_linear.h"
#include "law_penalty.h"
#include "law_rolling.h"

/* Hertz has no constant stiffness; its dt bound is a Rayleigh time
   T_R = pi R sqrt(rho/G) / (0.1631 nu + 0.8766), the criterion of LIGGGHTS check/timestep/gran,
   taken with the contact's effective radius: the smaller of the two materials' (the stiffer one's,
   as LIGGGHTS takes the minimum over the types). Bodies (world.c) and grains (particles_check_dt)
   both come here. Rayleigh waves carry most of the energy of an
   impact, and a DEM step is safe at a fraction of T_R (LIGGGHTS warns above 20 %). */
static double hertz_critical(const void *params, const td_material *a, const td_material *b,
                             double m_eff, double r_eff)
{
    (void)params;
    (void)m_eff;
    double t = INFINITY;
    const td_material *mats[2] = {a, b};
    for (int i = 0; i < 2; ++i) {
        const td_material *m = mats[i];
        if (!m || !(m->youngs_modulus > 0.0) || !(m->density > 0.0) || !isfinite(r_eff)) continue;
        double G = m->youngs_modulus / (2.0 * (1.0 + m->poisson));
        double tr = 3.14159265358979323846 * r_eff * sqrt(m->density / G) / (0.1631 * m->poisson + 0.8766);
        if (tr < t) t = tr;
    }
    return t;
}

static void hertz_resolve_any(void *params, const td_material *a, const td_material *b)
{
    hertz_resolve(params, a, b);
}

static void linear_resolve_any(void *params, const td_material *a, const td_material *b)
{
    (void)a;
    (void)b;
    linear_resolve(params);
}
static double linear_critical(const void *params, const td_material *a, const td_material *b, double m_eff,
                              double r_eff)
{
    (void)a;
    (void)b;
    (void)r_eff;
    return linear_critical_time(params, m_eff);
}

static double penalty_critical(const void *params, const td_material *a, const td_material *b, double m_eff,
                               double r_eff)
{
    (void)a;
    (void)b;
    (void)r_eff;
    return penalty_critical_time(params, m_eff);
}

/* The added laws have no derived fields and no stiffness of their own: rolling's k_r = k_t R*^2
   with a rolling inertia ~ m* R*^2 gives a period of the order of the base law's tangential one,
   which the base law's own dt limit already covers; cohesion adds no stiffness. */
static void no_resolve(void *params, const td_material *a, const td_material *b)
{
    (void)params;
    (void)a;
    (void)b;
}
static double no_critical(const void *params, const td_material *a, const td_material *b, double m_eff,
                          double r_eff)
{
    (void)params;
    (void)a;
    (void)b;
    (void)m_eff;
    (void)r_eff;
    return INFINITY;
}

const td_law_info td_laws[] = {
    /* name  params size  descriptors  history  resolve  batch  dt limit  doc  adds_to_previous */
    {"hertz_mindlin", sizeof(td_hertz_params), TD_TABLE(hertz_params_desc), TD_HERTZ_HISTORY, hertz_resolve_any,
     hertz_batch, hertz_critical,
     "Hertz-Mindlin with tangential history (LIGGGHTS hertz tangential history); E, nu from the materials", 0,
     hertz_jacobian_batch},
    {"linear", sizeof(td_linear_params), TD_TABLE(linear_params_desc), TD_LINEAR_HISTORY, linear_resolve_any,
     linear_batch, linear_critical,
     "linear spring-dashpot with Coulomb friction and tangential history; damping or restitution", 0,
     linear_jacobian_batch},
    {"penalty", sizeof(td_penalty_params), TD_TABLE(penalty_params_desc), 0, no_resolve, penalty_batch,
     penalty_critical,
     "RecurDyn-style penalty contact k d^e + STEP-ramped damping, regularised stick-slip friction", 0,
     penalty_jacobian_batch},
    {"rolling_epsd", sizeof(td_rolling_params), TD_TABLE(rolling_params_desc), TD_ROLLING_HISTORY, no_resolve,
     rolling_batch, no_critical,
     "EPSD rolling resistance (Ai et al. 2011, LIGGGHTS epsd2), added after a base law", 1, NULL},
    {"cohesion_sjkr", sizeof(td_cohesion_params), TD_TABLE(cohesion_params_desc), 0, no_resolve, cohesion_batch,
     no_critical, "simplified JKR cohesion, pull = energy density * contact area (LIGGGHTS sjkr), added", 1, NULL},
};
const int td_law_count = (int)(sizeof td_laws / sizeof td_laws[0]);

td_status law_dt_check(double dt, double t_min, const char *what, td_error *err)
{
    if (isfinite(t_min) && dt > TD_DT_SAFETY * t_min)
        return td_error_set(err, TD_ERR_INPUT,
                            "dt: %.4g s is above the safe step for %s: its critical time is %.3g s, "
                            "so use dt <= %.3g s (%.0f %% of it)",
                            dt, what, t_min, TD_DT_SAFETY * t_min, 100.0 * TD_DT_SAFETY);
    return TD_OK;
}

int law_find(const char *name)
{
    for (int i = 0; i < td_law_count; ++i)
        if (strcmp(td_laws[i].name, name) == 0) return i;
    return -1;
}

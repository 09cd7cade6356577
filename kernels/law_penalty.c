/* kernels/law_penalty.c: the case-facing parameters of the penalty law and its batch. */
#include "law_penalty.h"

#include <stddef.h>

const td_param_desc penalty_params_desc[] = {
    {"stiffness", TD_Q_STIFFNESS_POW, offsetof(td_penalty_params, k), TD_POSITIVE, TD_REQUIRED, 0.0,
     "stiffness k (N/m^e, e the exponent): \"8000 N/mm\" with the default exponent 1"},
    {"exponent", TD_Q_NUMBER, offsetof(td_penalty_params, e), TD_POSITIVE, TD_OPTIONAL, 1.0,
     "force exponent e (1), default 1"},
    {"damping", TD_Q_DAMPING, offsetof(td_penalty_params, c), TD_NONNEG, TD_OPTIONAL, 0.0,
     "damping coefficient c once the depth passes ramp_depth (N*s/m)"},
    {"ramp_depth", TD_Q_LENGTH, offsetof(td_penalty_params, d_ramp), TD_POSITIVE, TD_OPTIONAL, 1e-4,
     "depth over which the damping is ramped in by STEP (m), default 0.1 mm"},
    {"friction", TD_Q_NUMBER, offsetof(td_penalty_params, mu_d), TD_NONNEG, TD_OPTIONAL, 0.0,
     "dynamic friction coefficient (1)"},
    {"static_friction", TD_Q_NUMBER, offsetof(td_penalty_params, mu_s), TD_NONNEG, TD_OPTIONAL, 0.0,
     "static friction coefficient (1); 0 or missing: the dynamic one"},
    {"stiction_speed", TD_Q_SPEED, offsetof(td_penalty_params, v_s), TD_POSITIVE, TD_OPTIONAL, 0.01,
     "slip speed where friction reaches the static coefficient (m/s), default 10 mm/s"},
    {"dynamic_speed", TD_Q_SPEED, offsetof(td_penalty_params, v_d), TD_POSITIVE, TD_OPTIONAL, 0.02,
     "slip speed from which friction is the dynamic coefficient (m/s), default 20 mm/s"},
    {"max_depth", TD_Q_LENGTH, offsetof(td_penalty_params, max_depth), TD_POSITIVE, TD_OPTIONAL, 1e-3,
     "deepest expected depth, where the dt check takes the stiffness when exponent != 1 (m)"},
    {"rate_limit", TD_Q_CHOICE, offsetof(td_penalty_params, rate_limit), TD_ANY, TD_OPTIONAL, TD_PENALTY_LIMIT_NONE,
     "step|none: the law as written (none, the default), or, with the explicit integrator only, damping and "
     "friction capped at the force that stops the point's relative motion in one step"},
};

void penalty_batch(const void *params, int count, const td_contact_input *in, double *history,
                   td_contact_output *out, int history_stride)
{
    (void)history;
    (void)history_stride;
    const td_penalty_params *p = params;
    for (int i = 0; i < count; ++i) penalty_force(p, &in[i], &out[i]);
}

void penalty_jacobian_batch(const void *params, int count, const td_contact_input *in, const double *history,
                            td_contact_jacobian *jac, int history_stride)
{
    (void)history;
    (void)history_stride;
    const td_penalty_params *p = params;
    for (int i = 0; i < count; ++i) penalty_jacobian(p, &in[i], &jac[i]);
}

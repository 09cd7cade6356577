/* kernels/law_linear.c: the case-facing parameters of the linear law and its batch. */
#include "law_linear.h"

#include <stddef.h>

const td_param_desc linear_params_desc[] = {
    {"stiffness", TD_Q_STIFFNESS, offsetof(td_linear_params, k_n), TD_POSITIVE, TD_REQUIRED, 0.0,
     "normal stiffness k_n (N/m)"},
    {"tangential_ratio", TD_Q_NUMBER, offsetof(td_linear_params, kt_ratio), TD_NONNEG, TD_OPTIONAL, 2.0 / 7.0,
     "tangential stiffness k_t / k_n (1), default 2/7"},
    {"restitution", TD_Q_NUMBER, offsetof(td_linear_params, restitution), TD_UNIT_OPEN, TD_OPTIONAL, 0.0,
     "coefficient of restitution e (1); sets the normal damping, else \"damping\" is used"},
    {"damping", TD_Q_DAMPING, offsetof(td_linear_params, c_n), TD_NONNEG, TD_OPTIONAL, 0.0,
     "normal damping coefficient c_n (N*s/m), used when no restitution is given"},
    {"tangential_damping", TD_Q_DAMPING, offsetof(td_linear_params, c_t), TD_NONNEG, TD_OPTIONAL, 0.0,
     "tangential damping coefficient c_t (N*s/m)"},
    {"friction", TD_Q_NUMBER, offsetof(td_linear_params, friction), TD_NONNEG, TD_REQUIRED, 0.5,
     "Coulomb friction coefficient mu (1)"},
};

void linear_batch(const void *params, int count, const td_contact_input *in, double *history,
                  td_contact_output *out, int history_stride)
{
    const td_linear_params *p = params;
    for (int i = 0; i < count; ++i) linear_force(p, &in[i], history + (size_t)i * history_stride, &out[i]);
}

void linear_jacobian_batch(const void *params, int count, const td_contact_input *in, const double *history,
                           td_contact_jacobian *jac, int history_stride)
{
    const td_linear_params *p = params;
    for (int i = 0; i < count; ++i) linear_jacobian(p, &in[i], history + (size_t)i * history_stride, &jac[i]);
}

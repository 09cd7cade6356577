/* kernels/law_hertz.c: the case-facing parameters of Hertz-Mindlin, its batch, and the mapping
 * from restitution to damping for the clamped law (see the header's "Restitution and the clamp").
 */
#include "law_hertz.h"

#include <stddef.h>

const td_param_desc hertz_params_desc[] = {
    {"restitution", TD_Q_NUMBER, offsetof(td_hertz_params, restitution), TD_UNIT_OPEN, TD_REQUIRED, 0.5,
     "coefficient of restitution e (1)"},
    {"friction", TD_Q_NUMBER, offsetof(td_hertz_params, friction), TD_NONNEG, TD_REQUIRED, 0.5,
     "Coulomb friction coefficient mu (1)"},
    {"damping_mapping", TD_Q_CHOICE, offsetof(td_hertz_params, damping_mapping), TD_ANY, TD_OPTIONAL,
     TD_HERTZ_MAPPING_EXACT,
     "exact|liggghts: e -> damping solved for the clamped law (default), or LIGGGHTS' beta(e)"},
    {"tangential_cap", TD_Q_CHOICE, offsetof(td_hertz_params, tangential_cap), TD_ANY, TD_OPTIONAL,
     TD_TANGENTIAL_CAP_COULOMB,
     "coulomb|liggghts|lammps: where the Coulomb cap applies: spring + damping, the spring holding the capped force (default: |F_t| <= mu F_n); the spring force alone (LIGGGHTS); spring + damping, the spring holding the capped force minus the damping (LAMMPS)"},
};
const int hertz_params_desc_count = (int)(sizeof hertz_params_desc / sizeof hertz_params_desc[0]);

void hertz_batch(const void *params, int count, const td_contact_input *in, double *history,
                 td_contact_output *out, int history_stride)
{
    const td_hertz_coef c = hertz_coef(params);
    for (int i = 0; i < count; ++i) hertz_mindlin_contact(&c, &in[i], history + (size_t)i * history_stride, &out[i]);
}

/* scaled acceleration of the clamped law: -max(0, x^(3/2) + alpha x^(1/4) x') */
static double scaled_acc(double alpha, double x, double v)
{
    if (x <= 0.0) return 0.0;
    double q = sqrt(sqrt(x));
    double f = x * sqrt(x) + alpha * q * v;
    return f > 0.0 ? -f : 0.0;
}

/* RK4 with a fixed step h = 1e-3 of the scaled time (the undamped contact lasts 3.22): the
   restitution of the undamped case comes out as 1 to 4e-11. The contact ends when the body moves
   out and the force has reached zero; from there on it flies free (x^(5/4) + alpha x' stays < 0). */
double hertz_restitution_of_alpha(double alpha)
{
    const double h = 1e-3;
    double x = 0.0, v = 1.0;
    for (int i = 0; i < 1000000; ++i) {
        double k1x = v, k1v = scaled_acc(alpha, x, v);
        double k2x = v + 0.5 * h * k1v, k2v = scaled_acc(alpha, x + 0.5 * h * k1x, v + 0.5 * h * k1v);
        double k3x = v + 0.5 * h * k2v, k3v = scaled_acc(alpha, x + 0.5 * h * k2x, v + 0.5 * h * k2v);
        double k4x = v + h * k3v, k4v = scaled_acc(alpha, x + h * k3x, v + h * k3v);
        x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if (x <= 0.0 || (v < 0.0 && x * sqrt(sqrt(x)) + alpha * v <= 0.0)) return v < 0.0 ? -v : 0.0;
    }
    return 0.0;  /* overdamped: the body stays */
}

double hertz_damping_beta(double e, int mapping)
{
    if (!(e < 1.0)) return 0.0;
    if (mapping == TD_HERTZ_MAPPING_LIGGGHTS) return hertz_beta(e);
    /* e(alpha) decreases monotonically from 1 at alpha = 0; bracket, then bisect to 1e-10 */
    double lo = 0.0, hi = 1.0;
    while (hertz_restitution_of_alpha(hi) > e && hi < 1e6) lo = hi, hi *= 2.0;
    while (hi - lo > 1e-10 * hi) {
        double mid = 0.5 * (lo + hi);
        if (hertz_restitution_of_alpha(mid) > e) lo = mid;
        else hi = mid;
    }
    return -0.5 * (lo + hi) / sqrt(5.0);
}

void hertz_jacobian_batch(const void *params, int count, const td_contact_input *in, const double *history,
                          td_contact_jacobian *jac, int history_stride)
{
    const td_hertz_params *p = params;
    for (int i = 0; i < count; ++i) hertz_mindlin_jacobian(p, &in[i], history + (size_t)i * history_stride, &jac[i]);
}

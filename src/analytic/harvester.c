/* src/analytic/harvester.c: the harvester vibration model, eq by eq (harvester.h).
 *
 * Sign convention: x forward, z up, theta nose-up; a point at lever (l, -D1) from the centre of
 * gravity moves to (l + D1 theta, l theta - D1) to first order, so an upward force there has the
 * moment (l + D1 theta) F and a forward force (D1 - l theta) F_0: eq (11)'s and eq (14)'s levers.
 * Eq (14) subtracts the vertical-force moment that eq (11) adds; with one convention both add,
 * so both models here use eq (11)'s sign (docs/analytic-harvester.md, "interpretations").
 */
#include "harvester.h"

#include <math.h>
#include <stddef.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>

#include "core/core.h"

#define HP(f) offsetof(td_harvester_params, f)
const td_param_desc harvester_params_desc[] = {
    {"vehicle_mass", TD_Q_MASS, HP(M), TD_POSITIVE, TD_OPTIONAL, 72.0, "M, mass of the vehicle (kg)"},
    {"track_mass", TD_Q_MASS, HP(m), TD_NONNEG, TD_OPTIONAL, 25.0, "m, mass of the rubber track system (kg)"},
    {"pitch_inertia", TD_Q_INERTIA, HP(I), TD_POSITIVE, TD_OPTIONAL, 286.0, "I, pitch inertia (kg*m^2)"},
    {"inertia_I0", TD_Q_INERTIA, HP(I0), TD_NONNEG, TD_OPTIONAL, 16.0, "I_0 of Table 2, unused (kg*m^2)"},
    {"stiffness", TD_Q_STIFFNESS, HP(k), TD_POSITIVE, TD_OPTIONAL, 600e3, "k_i, wheel-track stiffness (N/m)"},
    {"damping", TD_Q_DAMPING, HP(c), TD_NONNEG, TD_OPTIONAL, 6e3, "g_i, wheel-track damping (N*s/m)"},
    {"friction_amplitude", TD_Q_NUMBER, HP(mu0), TD_NONNEG, TD_OPTIONAL, 0.2, "mu_0 of eq 8"},
    {"friction_bias", TD_Q_NUMBER, HP(mu_bias), TD_ANY, TD_OPTIONAL, 0.0, "mu' of eq 8"},
    {"shoe_pitch", TD_Q_LENGTH, HP(pitch), TD_POSITIVE, TD_OPTIONAL, 0.036, "l, distance between track shoes (m)"},
    {"L1", TD_Q_LENGTH, HP(L1), TD_NONNEG, TD_OPTIONAL, 0.22, "second wheel from the first (m)"},
    {"L2", TD_Q_LENGTH, HP(L2), TD_NONNEG, TD_OPTIONAL, 0.44, "third wheel from the first (m)"},
    {"L3", TD_Q_LENGTH, HP(L3), TD_NONNEG, TD_OPTIONAL, 0.66, "fourth wheel from the first (m)"},
    {"L4", TD_Q_LENGTH, HP(L4), TD_ANY, TD_OPTIONAL, 0.18, "lever of the wheel forces (m, eq 11)"},
    {"L5", TD_Q_LENGTH, HP(L5), TD_ANY, TD_OPTIONAL, 0.46, "L5 of Table 2, unused (m)"},
    {"D1", TD_Q_LENGTH, HP(D1), TD_ANY, TD_OPTIONAL, 0.08, "height of the centre of gravity over the contact line (m)"},
    {"D2", TD_Q_LENGTH, HP(D2), TD_ANY, TD_OPTIONAL, 0.28, "D2 of Table 2, unused (m)"},
    {"gravity", TD_Q_ACCELERATION, HP(g), TD_POSITIVE, TD_OPTIONAL, 9.81, "g (m/s^2)"},
    {"offset_1", TD_Q_ANGLE, HP(alpha[0]), TD_ANY, TD_OPTIONAL, 0.0, "alpha_1 of eq 8 (rad)"},
    {"offset_2", TD_Q_ANGLE, HP(alpha[1]), TD_ANY, TD_OPTIONAL, 0.0, "alpha_2 of eq 8 (rad)"},
    {"offset_3", TD_Q_ANGLE, HP(alpha[2]), TD_ANY, TD_OPTIONAL, 0.0, "alpha_3 of eq 8 (rad)"},
    {"offset_4", TD_Q_ANGLE, HP(alpha[3]), TD_ANY, TD_OPTIONAL, 0.0, "alpha_4 of eq 8 (rad)"},
};
const int harvester_params_desc_count = TD_COUNT(harvester_params_desc);

const char *const harvester_kinematics_names[TD_HARV_KIN_COUNT] = {"rigid_frame", "heave_only"};

const double harvester_table2_speeds[10] = {0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0};

td_harvester_params harvester_params_default(void)
{
    td_harvester_params p;
    for (int i = 0; i < harvester_params_desc_count; ++i)
        *(double *)((char *)&p + harvester_params_desc[i].offset) = harvester_params_desc[i].default_value;
    p.kinematics = TD_HARV_KIN_RIGID_FRAME;
    return p;
}

td_harvester_run harvester_run_default(void)
{
    td_harvester_run r = {.t_end = 3.0, .t_window = 1.5, .fixed_step = 0.0, .tol = 1e-10, .sample = 1e-4};
    return r;
}

double harvester_lever(const td_harvester_params *p, int i)
{
    const double x[4] = {0.0, p->L1, p->L2, p->L3};
    return x[i] - 0.5 * p->L3 + p->L4;
}

void harvester_accel(const td_harvester_params *p, double v, int with_horizontal, double t,
                     const double y[6], double acc[3])
{
    double Z = y[1], th = y[2], Zd = y[4], thd = y[5];
    double sumF = 0.0, sumF0 = 0.0, momF = 0.0, momF0 = 0.0;
    for (int i = 0; i < 4; ++i) {
        double l = p->kinematics == TD_HARV_KIN_RIGID_FRAME ? harvester_lever(p, i) : p->L4;
        double zi = -(Z + (p->kinematics == TD_HARV_KIN_RIGID_FRAME ? l * th : 0.0));
        double zdi = -(Zd + (p->kinematics == TD_HARV_KIN_RIGID_FRAME ? l * thd : 0.0));
        double F = p->k * zi + p->c * zdi;                                           /* eqs (3)-(6) */
        double mu = p->mu0 * sin(2.0 * TD_PI * v * t / p->pitch + p->alpha[i]) - p->mu_bias;  /* eq (8) */
        double F0 = mu * F;                                                          /* eq (7) */
        sumF += F;
        sumF0 += F0;
        momF += (l + p->D1 * th) * F;
        momF0 += (p->D1 - l * th) * F0;
    }
    double mg = p->m * p->g;
    double mom = momF - (p->L4 + p->D1 * th) * mg;  /* eq (11); = (L4 + D1 th)(sum F - m g) when heave-only */
    acc[1] = (sumF - p->M * p->g - mg) / p->M;      /* eq (10) = eq (13) */
    if (with_horizontal) {
        acc[0] = sumF0 / p->M;         /* eq (12), first line */
        acc[2] = (momF0 + mom) / p->I; /* eq (14), with eq (11)'s sign on the vertical moment */
    } else {
        acc[0] = 0.0;                  /* eq (9) */
        acc[2] = mom / p->I;           /* eq (11) */
    }
}

int harvester_static(const td_harvester_params *p, double *Z, double *theta)
{
    double W = (p->M + p->m) * p->g;
    if (p->kinematics == TD_HARV_KIN_HEAVE_ONLY) {
        *Z = -W / (4.0 * p->k);
        *theta = -p->L4 / p->D1;
        return 0;
    }
    /* sum F = W and moment = 0 with F_i = -k (Z + l_i theta):
         4 Z + S1 theta = -W/k
         -k S1 Z + (-k S2 + D1 M g) theta = L4 m g */
    double S1 = 0.0, S2 = 0.0;
    for (int i = 0; i < 4; ++i) {
        double l = harvester_lever(p, i);
        S1 += l;
        S2 += l * l;
    }
    double a11 = 4.0, a12 = S1, b1 = -W / p->k;
    double a21 = -p->k * S1, a22 = -p->k * S2 + p->D1 * p->M * p->g, b2 = p->L4 * p->m * p->g;
    double det = a11 * a22 - a12 * a21;
    if (det == 0.0) return 0;
    *Z = (b1 * a22 - a12 * b2) / det;
    *theta = (a11 * b2 - a21 * b1) / det;
    return 1;
}

typedef struct harv_ctx {
    const td_harvester_params *p;
    double v;
    int with_horizontal;
} harv_ctx;

static int harv_rhs(double t, const double y[], double dydt[], void *params)
{
    const harv_ctx *c = params;
    double acc[3];
    harvester_accel(c->p, c->v, c->with_horizontal, t, y, acc);
    dydt[0] = y[3];
    dydt[1] = y[4];
    dydt[2] = y[5];
    dydt[3] = acc[0];
    dydt[4] = acc[1];
    dydt[5] = acc[2];
    return GSL_SUCCESS;
}

int harvester_simulate(const td_harvester_params *p, double v, int with_horizontal,
                       const td_harvester_run *run, const double dy0[6], td_harvester_amplitudes *out,
                       void (*trace)(void *ctx, double t, const double y[6], const double acc[3]),
                       void *ctx)
{
    harv_ctx hc = {p, v, with_horizontal};
    gsl_odeiv2_system sys = {harv_rhs, NULL, 6, &hc};
    double y[6] = {0};
    harvester_static(p, &y[1], &y[2]);
    if (p->kinematics == TD_HARV_KIN_HEAVE_ONLY) y[2] = 0.0;  /* no equilibrium: start level */
    if (dy0)
        for (int i = 0; i < 6; ++i) y[i] += dy0[i];

    gsl_error_handler_t *old = gsl_set_error_handler_off();
    gsl_odeiv2_driver *d;
    if (run->fixed_step > 0.0)
        d = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk4, run->fixed_step, 1.0, 1.0);
    else
        d = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-5, run->tol, run->tol);

    double T = v > 0.0 ? p->pitch / v : run->t_end;  /* excitation period (s) */
    int n_samples = (int)llround(run->t_end / run->sample);
    unsigned long steps_per_sample =
        run->fixed_step > 0.0 ? (unsigned long)llround(run->sample / run->fixed_step) : 0;
    double t = 0.0;
    double sum[3] = {0}, cur[3] = {0};
    long period = -1;
    int periods = 0, status = 0;
    for (int s = 1; s <= n_samples; ++s) {
        int rc = run->fixed_step > 0.0 ? gsl_odeiv2_driver_apply_fixed_step(d, &t, run->fixed_step, steps_per_sample, y)
                                       : gsl_odeiv2_driver_apply(d, &t, s * run->sample, y);
        if (rc != GSL_SUCCESS) { status = -1; break; }
        double acc[3];
        harvester_accel(p, v, with_horizontal, t, y, acc);
        if (trace) trace(ctx, t, y, acc);
        if (t < run->t_window - 1e-12) continue;
        long k = (long)floor((t - run->t_window) / T + 1e-9);
        if (k != period) {
            if (period >= 0) {  /* a period just completed */
                for (int j = 0; j < 3; ++j) sum[j] += cur[j];
                ++periods;
            }
            period = k;
            for (int j = 0; j < 3; ++j) cur[j] = 0.0;
        }
        for (int j = 0; j < 3; ++j)
            if (fabs(acc[j]) > cur[j]) cur[j] = fabs(acc[j]);
    }
    gsl_odeiv2_driver_free(d);
    gsl_set_error_handler(old);
    out->periods = periods;
    if (periods == 0) {  /* window shorter than one period: the maximum over what there is */
        out->X_dd = cur[0]; out->Z_dd = cur[1]; out->theta_dd = cur[2];
    } else {
        out->X_dd = sum[0] / periods; out->Z_dd = sum[1] / periods; out->theta_dd = sum[2] / periods;
    }
    return status;
}

/* tests/test_laws.c: the contact laws against closed-form results (SPEC 2.3).
 *
 * Impacts are integrated here in one dimension (a body of mass m* against a fixed flat or
 * curved surface, depth d, rate d'), with RK4 calling the law's pure force function. The steps
 * are small enough that the integration error (below 1e-4) is far inside the tolerances, which
 * come from the physics being checked.
 */
#include "test_util.h"

#include <string.h>

#include "law_cohesion.h"
#include "law_hertz.h"
#include "law_linear.h"
#include "law_penalty.h"
#include "law_rolling.h"
#include "mb/law.h"

#define TD_PI_TEST 3.14159265358979323846

/* ---- a 1-D impact ------------------------------------------------------------------------------ */

typedef void (*normal_law)(const void *params, const td_contact_input *in, td_contact_output *out);

static void hertz_law(const void *p, const td_contact_input *in, td_contact_output *out)
{
    double h[3] = {0, 0, 0};
    hertz_mindlin_force(p, in, h, out);
}
static void linear_law(const void *p, const td_contact_input *in, td_contact_output *out)
{
    double h[3] = {0, 0, 0};
    linear_force(p, in, h, out);
}

typedef struct impact {
    double duration;  /* s  time in contact */
    double peak;      /* N  largest normal force */
    double v_out;     /* m/s speed at separation */
} impact;

static double impact_acc(normal_law law, const void *p, double m, double r, double d, double v)
{
    if (d <= 0.0) return 0.0;
    td_contact_input in = {.depth = d, .depth_rate = v, .normal = v3(0, 0, 1), .v_rel = v3(0, 0, -v),
                           .m_eff = m, .r_eff = r, .dt = 0.0};
    td_contact_output out;
    law(p, &in, &out);
    return -out.normal / m;
}

/* A body of mass m hits at speed v0; integrates until the depth returns to zero. */
static impact impact_run(normal_law law, const void *p, double m, double r, double v0, double dt)
{
    impact res = {0, 0, 0};
    double d = 0.0, v = v0, t = 0.0;
    for (long i = 0; i < 100000000L; ++i) {
        double k1d = v, k1v = impact_acc(law, p, m, r, d, v);
        double k2d = v + 0.5 * dt * k1v, k2v = impact_acc(law, p, m, r, d + 0.5 * dt * k1d, v + 0.5 * dt * k1v);
        double k3d = v + 0.5 * dt * k2v, k3v = impact_acc(law, p, m, r, d + 0.5 * dt * k2d, v + 0.5 * dt * k2v);
        double k4d = v + dt * k3v, k4v = impact_acc(law, p, m, r, d + dt * k3d, v + dt * k3v);
        double d_new = d + dt / 6.0 * (k1d + 2 * k2d + 2 * k3d + k4d);
        double v_new = v + dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
        if (d_new <= 0.0 && i > 0) {
            /* linear interpolation of the crossing within the step */
            res.duration = t + dt * d / (d - d_new);
            res.v_out = -v_new;
            return res;
        }
        d = d_new;
        v = v_new;
        t += dt;
        double f = -m * impact_acc(law, p, m, r, d, v);
        if (f > res.peak) res.peak = f;
    }
    fail_msg("impact did not end");
    return res;
}

/* steel: E = 210 GPa, nu = 0.3, rho = 7850 kg/m^3 */
static const td_material steel = {7850.0, 210e9, 0.3};

static td_hertz_params hertz_steel(double e, int mapping)
{
    td_hertz_params p = {.restitution = e, .friction = 0.3, .damping_mapping = mapping};
    hertz_resolve(&p, &steel, &steel);
    return p;
}

/* A 5 mm steel sphere on a steel plane at speed v, 5000 steps over its undamped contact time
   2.94 d_max / v (the closed form of test_hertz_sphere_plane_contact_time). */
static impact hertz_steel_impact(const td_hertz_params *p, double v)
{
    double R = 0.005, m = steel.density * 4.0 / 3.0 * TD_PI_TEST * R * R * R;
    double K = 4.0 / 3.0 * p->Y_eff * sqrt(R);
    double t_c = 2.94 * pow(5.0 * m * v * v / (4.0 * K), 0.4) / v;
    return impact_run(hertz_law, p, m, R, v, t_c / 5000.0);
}

/* ---- Hertz --------------------------------------------------------------------------------------- */

/* Undamped Hertz impact of a sphere on a plane of the same steel. Closed form (Johnson 1985 sec.
   11.1): with F = K d^(3/2), K = 4/3 Y* sqrt(R*), energy gives d_max = (5 m v^2 / (4 K))^(2/5),
   and t_c = 2 (d_max/v) int_0^1 dx / sqrt(1 - x^(5/2)) = 2 (d_max/v) (2/5) B(2/5, 1/2),
   i.e. t_c = 2.868 (m^2 / (R Y*^2 v))^(1/5); F_max = K d_max^(3/2). */
static void test_hertz_sphere_plane_contact_time(void **state)
{
    (void)state;
    td_hertz_params p = hertz_steel(1.0, TD_HERTZ_MAPPING_EXACT);
    assert_close(p.beta, 0.0, 0, 0);
    double R = 0.01, m = steel.density * 4.0 / 3.0 * TD_PI_TEST * R * R * R;
    double Y = steel.youngs_modulus / (2.0 * (1.0 - steel.poisson * steel.poisson));
    assert_close(p.Y_eff, Y, 1e-14, 0);
    double K = 4.0 / 3.0 * Y * sqrt(R);
    double integral = 0.4 * tgamma(0.4) * tgamma(0.5) / tgamma(0.9);  /* (2/5) B(2/5, 1/2) = 1.4716 */
    /* the constant 2.868 of the brief: 2 * 1.4716 * (5/4 * 3/4)^(2/5) */
    assert_close(2.0 * integral * pow(15.0 / 16.0, 0.4), 2.868, 5e-4, 0);
    for (double v = 0.1; v <= 10.0; v *= 10.0) {
        double d_max = pow(5.0 * m * v * v / (4.0 * K), 0.4);
        double t_c = 2.0 * d_max / v * integral;
        double f_max = K * pow(d_max, 1.5);
        assert_close(t_c, 2.868 * pow(m * m / (R * Y * Y * v), 0.2), 5e-4, 0);
        impact r = impact_run(hertz_law, &p, m, R, v, t_c / 20000.0);
        assert_close(r.duration, t_c, 2e-3, 0);
        assert_close(r.peak, f_max, 2e-3, 0);
        assert_close(r.v_out, v, 1e-4, 0);  /* no damping: elastic */
    }
}

/* The default mapping returns the requested restitution over four decades of impact speed. */
static void test_hertz_restitution_exact_mapping(void **state)
{
    (void)state;
    const double es[] = {0.3, 0.5, 0.7, 0.9};
    double worst = 0.0;
    for (int i = 0; i < 4; ++i) {
        td_hertz_params p = hertz_steel(es[i], TD_HERTZ_MAPPING_EXACT);
        for (double v = 0.01; v <= 10.0 * 1.0001; v *= 10.0) {
            impact r = hertz_steel_impact(&p, v);
            assert_close(r.v_out / v, es[i], 0.01, 0);
            worst = fmax(worst, fabs(r.v_out / v - es[i]) / es[i]);
        }
    }
    print_message("hertz exact mapping: worst relative restitution error %.2e\n", worst);
}

/* LIGGGHTS' beta(e) with the force clamped at zero: speed-independent, but above the requested e
   (the clamp removes the pulling end of the impact; the header's table). Printed for the record. */
static void test_hertz_restitution_liggghts_mapping(void **state)
{
    (void)state;
    const double es[] = {0.3, 0.5, 0.7, 0.9};
    for (int i = 0; i < 4; ++i) {
        td_hertz_params p = hertz_steel(es[i], TD_HERTZ_MAPPING_LIGGGHTS);
        assert_close(p.beta, log(es[i]) / sqrt(log(es[i]) * log(es[i]) + TD_PI_TEST * TD_PI_TEST), 1e-14, 0);
        double e_slow = 0.0;
        for (double v = 0.01; v <= 10.0 * 1.0001; v *= 10.0) {
            impact r = hertz_steel_impact(&p, v);
            double e = r.v_out / v;
            if (e_slow == 0.0) e_slow = e;
            assert_close(e, e_slow, 1e-3, 0);
            assert_true(e > es[i]);
        }
        print_message("hertz liggghts mapping: requested e = %.2f, clamped law gives %.4f\n", es[i], e_slow);
    }
}

/* ---- linear -------------------------------------------------------------------------------------- */

static void test_linear_restitution(void **state)
{
    (void)state;
    const double es[] = {0.3, 0.5, 0.7, 0.9};
    double m = 0.2, k = 1e5, worst = 0.0;
    for (int i = 0; i < 4; ++i) {
        td_linear_params p = {.k_n = k, .kt_ratio = 2.0 / 7.0, .restitution = es[i], .friction = 0.5};
        linear_resolve(&p);
        for (double v = 0.01; v <= 10.0 * 1.0001; v *= 10.0) {
            impact r = impact_run(linear_law, &p, m, INFINITY, v, sqrt(m / k) / 2000.0);
            assert_close(r.v_out / v, es[i], 0.01, 0);
            worst = fmax(worst, fabs(r.v_out / v - es[i]) / es[i]);
        }
    }
    print_message("linear restitution: worst relative error %.2e\n", worst);
}

/* A damping coefficient given as such: the clamped oscillator's closed form (Schwager & Poeschel
   2007): b = c/(2m), w = sqrt(k/m - b^2), contact ends at w t = pi - 2 atan(b/w) with
   e = exp(-(b/w)(pi - 2 atan(b/w))). */
static void test_linear_damping_coefficient_closed_form(void **state)
{
    (void)state;
    double m = 0.5, k = 2e4;
    const double cs[] = {5.0, 20.0, 60.0};
    for (int i = 0; i < 3; ++i) {
        td_linear_params p = {.k_n = k, .kt_ratio = 0.5, .c_n = cs[i], .friction = 0.5};
        linear_resolve(&p);
        double b = cs[i] / (2.0 * m), w = sqrt(k / m - b * b), x = b / w;
        impact r = impact_run(linear_law, &p, m, INFINITY, 1.0, sqrt(m / k) / 4000.0);
        /* after the force reaches zero the body flies free; the depth then reaches zero later */
        assert_close(r.v_out, exp(-x * (TD_PI_TEST - 2.0 * atan(x))), 1e-4, 0);
        double t_free = (TD_PI_TEST - 2.0 * atan(x)) / w;
        assert_true(r.duration >= t_free);
        /* textbook (unclamped) mapping gives exp(-pi x): the clamp raises e, never lowers it */
        assert_true(r.v_out > exp(-TD_PI_TEST * x));
    }
}

/* Stick: below the Coulomb limit the tangential force is the spring k_t * sum(v_t dt). */
static void test_linear_friction_stick(void **state)
{
    (void)state;
    td_linear_params p = {.k_n = 1e5, .kt_ratio = 0.4, .c_n = 0.0, .friction = 0.5};
    linear_resolve(&p);
    double h[3] = {0, 0, 0};
    td_contact_input in = {.depth = 1e-3, .depth_rate = 0, .normal = v3(0, 0, 1), .v_rel = v3(0.01, -0.02, 0),
                           .m_eff = 1, .r_eff = INFINITY, .dt = 1e-4};
    td_contact_output out = {0};
    double fn = 1e5 * 1e-3, kt = 0.4e5;
    for (int i = 1; i <= 50; ++i) {
        linear_force(&p, &in, h, &out);
        assert_close(out.force.x, -kt * 0.01 * 1e-4 * i, 1e-12, 0);
        assert_close(out.force.y, kt * 0.02 * 1e-4 * i, 1e-12, 0);
        assert_close(out.force.z, fn, 1e-14, 0);
    }
    assert_true(out.tangential < 0.5 * fn);  /* still sticking */
}

/* Slip: past the limit |F_t| = mu F_n against the slip, and the spring holds exactly mu F_n / k_t,
   so that reversing the slip takes the force down by k_t |v| dt from the cap, not from a larger
   stretched spring. */
static void test_linear_friction_slip_rescales_spring(void **state)
{
    (void)state;
    td_linear_params p = {.k_n = 1e5, .kt_ratio = 0.4, .c_n = 0.0, .friction = 0.3};
    linear_resolve(&p);
    double h[3] = {0, 0, 0};
    double fn = 1e5 * 1e-3, kt = 0.4e5, dt = 1e-4;
    td_contact_input in = {.depth = 1e-3, .depth_rate = 0, .normal = v3(0, 0, 1), .v_rel = v3(0.3, 0.4, 0),
                           .m_eff = 1, .r_eff = INFINITY, .dt = dt};
    td_contact_output out = {0};
    for (int i = 0; i < 200; ++i) linear_force(&p, &in, h, &out);
    assert_close(out.tangential, 0.3 * fn, 1e-12, 0);
    assert_close(out.force.x, -0.3 * fn * 0.6, 1e-12, 0);
    assert_close(out.force.y, -0.3 * fn * 0.8, 1e-12, 0);
    assert_close(sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]), 0.3 * fn / kt, 1e-12, 0);
    in.v_rel = v3(-0.003, -0.004, 0);  /* slip reversed at 5 mm/s */
    linear_force(&p, &in, h, &out);
    assert_close(out.tangential, 0.3 * fn - kt * 0.005 * dt, 1e-12, 0);
}

/* Hertz slips at the same Coulomb cap (shared tangential spring). */
static void test_hertz_friction_cap(void **state)
{
    (void)state;
    td_hertz_params p = hertz_steel(0.5, TD_HERTZ_MAPPING_EXACT);
    double h[3] = {0, 0, 0};
    td_contact_input in = {.depth = 1e-5, .depth_rate = 0, .normal = v3(0, 1, 0), .v_rel = v3(0, 0, 1.0),
                           .m_eff = 0.01, .r_eff = 0.005, .dt = 1e-6};
    td_contact_output out = {0};
    for (int i = 0; i < 100; ++i) hertz_mindlin_force(&p, &in, h, &out);
    double fn = 4.0 / 3.0 * p.Y_eff * sqrt(0.005 * 1e-5) * 1e-5;
    assert_close(out.normal, fn, 1e-12, 0);
    assert_close(out.tangential, 0.3 * fn, 1e-12, 0);
    assert_close(out.force.z, -0.3 * fn, 1e-12, 0);
}

/* ---- penalty ------------------------------------------------------------------------------------- */

static td_penalty_params penalty_paper(double e)
{
    /* the weeder paper's values: 8000 N/mm, 10 N*s/mm, friction 0.2 */
    td_penalty_params p = {.k = 8e6, .e = e, .c = 1e4, .d_ramp = 1e-4, .mu_d = 0.2, .mu_s = 0.3,
                           .v_s = 0.01, .v_d = 0.02, .max_depth = 1e-3};
    return p;
}

static void test_penalty_force_and_damping_ramp(void **state)
{
    (void)state;
    td_contact_output out;
    for (int k = 0; k < 2; ++k) {
        td_penalty_params p = penalty_paper(k == 0 ? 1.0 : 1.5);
        /* past the ramp: the full k d^e + c d' */
        td_contact_input in = {.depth = 5e-4, .depth_rate = 0.05, .normal = v3(0, 0, 1), .m_eff = 1, .dt = 1e-5};
        penalty_force(&p, &in, &out);
        assert_close(out.normal, p.k * pow(5e-4, p.e) + p.c * 0.05, 1e-13, 0);
        assert_close(out.force.z, out.normal, 0, 0);
        /* at first touch the damping is zero however fast the approach, and it grows as the
           cubic 3s^2 - 2s^3 of s = d / d_ramp, so the force is continuous */
        in.depth = 0.0;
        in.depth_rate = 1.0;
        penalty_force(&p, &in, &out);
        assert_close(out.normal, 0.0, 0, 0);
        in.depth = 1e-7;
        penalty_force(&p, &in, &out);
        double s = 1e-7 / p.d_ramp;
        assert_close(out.normal, p.k * pow(1e-7, p.e) + p.c * (3 * s * s - 2 * s * s * s) * 1.0, 1e-12, 0);
        assert_true(out.normal - p.k * pow(1e-7, p.e) < 1e-5 * p.c);
        /* halfway through the ramp the STEP cubic is at one half */
        in.depth = 0.5e-4;
        penalty_force(&p, &in, &out);
        assert_close(out.normal, p.k * pow(0.5e-4, p.e) + 0.5 * p.c * 1.0, 1e-13, 0);
        /* pulling apart fast: the dashpot may not pull */
        in.depth = 5e-4;
        in.depth_rate = -10.0;
        penalty_force(&p, &in, &out);
        assert_close(out.normal, 0.0, 0, 0);
    }
}

/* rate_limit "step": the dashpot and friction are capped at the force that stops the point's
   relative motion within one step, m v / dt; below the cap the law is unchanged. */
static void test_penalty_rate_limit_caps_at_one_step_stop(void **state)
{
    (void)state;
    td_penalty_params p = penalty_paper(1.0);
    double dt = 35e-6, m = 0.13, v = 0.2;
    td_contact_input in = {.depth = 5e-4, .depth_rate = v, .normal = v3(0, 0, 1), .m_eff = 1, .dt = dt,
                           .v_rel = v3(0.1, 0, -v), .m_normal = m, .m_tangent = m};
    td_contact_output out;
    penalty_force(&p, &in, &out);
    /* c = 1e4 > m / dt = 3714 N*s/m: capped */
    assert_close(out.normal, p.k * 5e-4 + m / dt * v, 1e-13, 0);
    /* friction mu_d F_n = 0.2 * 4743 N = 949 N > m |v_t| / dt = 371 N: capped too */
    assert_close(out.tangential, m * 0.1 / dt, 1e-13, 0);
    assert_close(out.limited, 3.0, 0, 0);  /* both, and it says so (summary.json counts these) */
    /* a heavier point is under the cap: the law as written */
    in.m_normal = in.m_tangent = 100.0;
    penalty_force(&p, &in, &out);
    assert_close(out.normal, p.k * 5e-4 + p.c * v, 1e-13, 0);
    assert_close(out.tangential, 0.2 * out.normal, 1e-13, 0);
    assert_close(out.limited, 0.0, 0, 0);
    /* "none" ignores the masses, and its dt bound takes m / c */
    p.rate_limit = TD_PENALTY_LIMIT_NONE;
    in.m_normal = in.m_tangent = m;
    penalty_force(&p, &in, &out);
    assert_close(out.normal, p.k * 5e-4 + p.c * v, 1e-13, 0);
    assert_close(penalty_critical_time(&p, m), m / p.c, 1e-13, 0);
    p.rate_limit = TD_PENALTY_LIMIT_STEP;
    assert_close(penalty_critical_time(&p, m), sqrt(m / p.k), 1e-13, 0);
}

static void test_penalty_friction_regularisation(void **state)
{
    (void)state;
    td_penalty_params p = penalty_paper(1.0);
    td_contact_input in = {.depth = 1e-4, .depth_rate = 0, .normal = v3(0, 0, 1), .m_eff = 1, .dt = 1e-5};
    td_contact_output out;
    double fn = 8e6 * 1e-4;
    /* no slip, no friction (stateless law) and nearly none just above zero */
    in.v_rel = v3(0, 0, 0);
    penalty_force(&p, &in, &out);
    assert_close(out.tangential, 0.0, 0, 0);
    in.v_rel = v3(1e-6, 0, 0);
    penalty_force(&p, &in, &out);
    assert_close(out.tangential, 0.0, 0, 1e-7 * fn);
    /* the static peak at v_s, along -v_t */
    in.v_rel = v3(0, -0.01, 0);
    penalty_force(&p, &in, &out);
    assert_close(out.tangential, 0.3 * fn, 1e-12, 0);
    assert_close(out.force.y, 0.3 * fn, 1e-12, 0);
    /* the dynamic coefficient from v_d on, exactly */
    const double vs[] = {0.02, 0.1, 10.0};
    for (int i = 0; i < 3; ++i) {
        in.v_rel = v3(vs[i] * 0.6, vs[i] * 0.8, 0.5);  /* the normal component does not slip */
        penalty_force(&p, &in, &out);
        assert_close(out.tangential, 0.2 * fn, 1e-12, 0);
        assert_close(out.force.x, -0.2 * fn * 0.6, 1e-12, 0);
        assert_close(out.force.z, fn, 1e-12, 0);
    }
    /* monotone rise to mu_s below v_s, monotone fall to mu_d between v_s and v_d */
    double prev = 0.0;
    for (double v = 1e-4; v < 0.01; v += 1e-4) {
        double mu = penalty_friction(&p, v);
        assert_true(mu >= prev && mu <= 0.3);
        prev = mu;
    }
    for (double v = 0.0101; v < 0.02; v += 1e-4) {
        double mu = penalty_friction(&p, v);
        assert_true(mu <= prev + 1e-15 && mu >= 0.2);
        prev = mu;
    }
    /* mu_s = 0 means the dynamic coefficient */
    p.mu_s = 0.0;
    assert_close(penalty_friction(&p, 0.01), 0.2, 1e-15, 0);
}

/* ---- rolling resistance ------------------------------------------------------------------------ */

/* Below the cap the spring torque is -k_t R*^2 sum(w_r dt), against the rolling; the twist about
   the normal makes none; past the cap |M| = mu_r R* F_n, and the spring holds exactly that. */
static void test_rolling_epsd_spring_and_cap(void **state)
{
    (void)state;
    td_rolling_params p = {.mu_r = 0.1, .eta_r = 0.0};
    double h[3] = {0, 0, 0}, R = 0.004, kt = 2e4, fn = 10.0, dt = 1e-5, kr = kt * R * R;
    td_rolling_input in = {.normal = v3(0, 0, 1), .w_rel = v3(2.0, 0, 7.0), .r_eff = R, .fn = fn, .k_t = kt,
                           .i_eff = 0.0, .dt = dt};
    double m_max = 0.1 * R * fn;
    td_vec3 m = v3_zero();
    int n_stick = (int)(m_max / (kr * 2.0 * dt));  /* steps before the cap */
    for (int i = 1; i <= n_stick; ++i) {
        m = rolling_epsd_torque(&p, &in, h);
        assert_close(m.x, -kr * 2.0 * dt * i, 1e-12, 0);
        assert_close(m.y, 0.0, 0, 1e-18);
        assert_close(m.z, 0.0, 0, 1e-18);
    }
    for (int i = 0; i < 10; ++i) m = rolling_epsd_torque(&p, &in, h);
    assert_close(m.x, -m_max, 1e-12, 0);
    assert_close(fabs(h[0]), m_max, 1e-12, 0);
    /* rolling back unloads the spring from the cap at once (plastic: no stored excess) */
    in.w_rel = v3(-1.0, 0, 0);
    m = rolling_epsd_torque(&p, &in, h);
    assert_close(m.x, -m_max + kr * 1.0 * dt, 1e-12, 0);
}

/* Ai et al.'s dashpot acts below the cap only: M = M_k - eta_r 2 sqrt(I_r k_r) w_r. */
static void test_rolling_epsd_dashpot(void **state)
{
    (void)state;
    td_rolling_params p = {.mu_r = 0.5, .eta_r = 0.3};
    double h[3] = {0, 0, 0}, R = 0.004, kt = 2e4, dt = 1e-5, kr = kt * R * R, I = 2e-7;
    td_rolling_input in = {.normal = v3(1, 0, 0), .w_rel = v3(0, 0.5, 0), .r_eff = R, .fn = 10.0, .k_t = kt,
                           .i_eff = I, .dt = dt};
    td_vec3 m = rolling_epsd_torque(&p, &in, h);
    assert_close(m.y, -kr * 0.5 * dt - 0.3 * 2.0 * sqrt(I * kr) * 0.5, 1e-12, 0);
    in.fn = 1e-9;  /* cap ~ 0: fully mobilised, dashpot off (Ai's f = 0) */
    m = rolling_epsd_torque(&p, &in, h);
    assert_close(fabs(m.y), 0.5 * R * 1e-9, 1e-9, 0);
}

/* In the registry it follows a base law and takes F_n and k_t from it. */
static void test_rolling_after_linear_in_batch(void **state)
{
    (void)state;
    td_linear_params lp = {.k_n = 1e5, .kt_ratio = 0.5, .friction = 0.5};
    linear_resolve(&lp);
    td_rolling_params rp = {.mu_r = 0.2};
    td_contact_input in = {.depth = 1e-4, .normal = v3(0, 0, 1), .m_eff = 0.01, .r_eff = 0.005, .dt = 1e-5,
                           .w_rel = v3(0, 3.0, 0)};
    td_contact_output out;
    double h[6] = {0};
    const td_law_info *lin = &td_laws[law_find("linear")], *rol = &td_laws[law_find("rolling_epsd")];
    assert_int_equal(lin->adds_to_previous, 0);
    assert_int_equal(rol->adds_to_previous, 1);
    lin->batch(&lp, 1, &in, h, &out, 6);
    assert_close(out.k_t, 0.5e5, 1e-15, 0);
    assert_close(out.torque.y, 0.0, 0, 0);
    rol->batch(&rp, 1, &in, h + lin->history_count, &out, 6);
    assert_close(out.torque.y, -0.5e5 * 0.005 * 0.005 * 3.0 * 1e-5, 1e-12, 0);
    assert_close(out.normal, 10.0, 1e-12, 0);  /* the normal force is untouched */
}

/* ---- cohesion ------------------------------------------------------------------------------------- */

static void test_cohesion_sjkr_area_and_force(void **state)
{
    (void)state;
    /* equal spheres r overlapping by d: the circle lies at r - d/2 from each centre */
    double r = 0.01, d = 1e-4;
    assert_close(cohesion_sjkr_area(d, r, r), TD_PI_TEST * (r * r - (r - d / 2) * (r - d / 2)), 1e-10, 0);
    /* sphere on a wall: cap circle at depth d */
    assert_close(cohesion_sjkr_area(d, r, INFINITY), TD_PI_TEST * (r * r - (r - d) * (r - d)), 1e-10, 0);
    /* unequal spheres: the plane of intersection at x = (D^2 - rb^2 + ra^2) / (2D) from a */
    double ra = 0.01, rb = 0.004, D = ra + rb - d;
    double x = (D * D - rb * rb + ra * ra) / (2 * D);
    assert_close(cohesion_sjkr_area(d, ra, rb), TD_PI_TEST * (ra * ra - x * x), 1e-9, 0);
    /* small overlaps: 2 pi R* d, to first order in d/R */
    double Rs = ra * rb / (ra + rb);
    assert_close(cohesion_sjkr_area(1e-8, ra, rb), 2 * TD_PI_TEST * Rs * 1e-8, 1e-5, 0);
    assert_close(cohesion_sjkr_area(0.0, ra, rb), 0.0, 0, 0);
    assert_close(cohesion_sjkr_area(-1e-3, ra, rb), 0.0, 0, 0);

    /* added after Hertz: the pull k_c A lowers the normal force, along -n */
    td_hertz_params hp = hertz_steel(0.5, TD_HERTZ_MAPPING_EXACT);
    td_cohesion_params cp = {.k_c = 3e5};
    double A = cohesion_sjkr_area(d, r, r);
    td_contact_input in = {.depth = d, .normal = v3(0, 1, 0), .m_eff = 0.01, .r_eff = r / 2, .dt = 1e-6, .area = A};
    td_contact_output out;
    double h[3] = {0};
    hertz_mindlin_force(&hp, &in, h, &out);
    double fn = out.normal;
    const td_law_info *coh = &td_laws[law_find("cohesion_sjkr")];
    assert_int_equal(coh->adds_to_previous, 1);
    coh->batch(&cp, 1, &in, NULL, &out, 0);
    assert_close(out.normal, fn - 3e5 * A, 1e-12, 0);
    assert_close(out.force.y, fn - 3e5 * A, 1e-12, 0);
    /* without an area from the engine: 2 pi R* d */
    in.area = 0.0;
    hertz_mindlin_force(&hp, &in, h, &out);
    coh->batch(&cp, 1, &in, NULL, &out, 0);
    assert_close(out.normal, fn - 3e5 * 2 * TD_PI_TEST * (r / 2) * d, 1e-12, 0);
}

/* ---- registry ------------------------------------------------------------------------------------ */

static void test_law_registry_rows(void **state)
{
    (void)state;
    const char *names[] = {"hertz_mindlin", "linear", "penalty", "rolling_epsd", "cohesion_sjkr"};
    for (int i = 0; i < 5; ++i) {
        int id = law_find(names[i]);
        assert_true(id >= 0);
        const td_law_info *l = &td_laws[id];
        assert_string_equal(l->name, names[i]);
        assert_true(l->history_count <= TD_HISTORY_MAX);
        assert_non_null(l->batch);
        assert_non_null(l->resolve);
        assert_non_null(l->critical_time);
        for (int j = 0; j < l->desc_count; ++j) {
            assert_non_null(l->desc[j].name);
            assert_true(l->desc[j].offset + sizeof(double) <= l->params_size);
        }
    }
    assert_int_equal(law_find("no_such_law"), -1);

    td_linear_params lp = {.k_n = 4e4, .kt_ratio = 2.0 / 7.0, .friction = 0.5};
    td_laws[law_find("linear")].resolve(&lp, NULL, NULL);
    assert_close(td_laws[law_find("linear")].critical_time(&lp, NULL, NULL, 0.25, INFINITY), sqrt(0.25 / 4e4), 1e-15, 0);
    td_penalty_params pp = penalty_paper(1.5);
    /* tangent stiffness e k d^(e-1) at max_depth */
    assert_close(td_laws[law_find("penalty")].critical_time(&pp, NULL, NULL, 2.0, INFINITY),
                 sqrt(2.0 / (1.5 * 8e6 * sqrt(1e-3))), 1e-14, 0);

    /* the batch runs the same per-point function */
    td_contact_input in[2] = {{.depth = 1e-4, .depth_rate = 0.1, .normal = v3(0, 0, 1), .m_eff = 1, .dt = 1e-5},
                              {.depth = 2e-4, .depth_rate = -0.1, .normal = v3(1, 0, 0), .m_eff = 1, .dt = 1e-5}};
    td_contact_output out[2], one;
    td_laws[law_find("penalty")].batch(&pp, 2, in, NULL, out, 0);
    for (int i = 0; i < 2; ++i) {
        penalty_force(&pp, &in[i], &one);
        assert_close(out[i].normal, one.normal, 0, 0);
    }
}

static void test_param_choice_index(void **state)
{
    (void)state;
    const td_param_desc *d = NULL;
    for (int i = 0; i < TD_HERTZ_PARAM_COUNT; ++i)
        if (strcmp(hertz_params_desc[i].name, "damping_mapping") == 0) d = &hertz_params_desc[i];
    assert_non_null(d);
    assert_int_equal(d->quantity, TD_Q_CHOICE);
    assert_int_equal(param_choice_index(d, "exact"), TD_HERTZ_MAPPING_EXACT);
    assert_int_equal(param_choice_index(d, "liggghts"), TD_HERTZ_MAPPING_LIGGGHTS);
    assert_int_equal(param_choice_index(d, "liggg"), -1);
    assert_int_equal(param_choice_index(d, "exactly"), -1);
    assert_int_equal(param_choice_index(d, ""), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hertz_sphere_plane_contact_time),
        cmocka_unit_test(test_hertz_restitution_exact_mapping),
        cmocka_unit_test(test_hertz_restitution_liggghts_mapping),
        cmocka_unit_test(test_hertz_friction_cap),
        cmocka_unit_test(test_linear_restitution),
        cmocka_unit_test(test_linear_damping_coefficient_closed_form),
        cmocka_unit_test(test_linear_friction_stick),
        cmocka_unit_test(test_linear_friction_slip_rescales_spring),
        cmocka_unit_test(test_penalty_force_and_damping_ramp),
        cmocka_unit_test(test_penalty_friction_regularisation),
        cmocka_unit_test(test_penalty_rate_limit_caps_at_one_step_stop),
        cmocka_unit_test(test_rolling_epsd_spring_and_cap),
        cmocka_unit_test(test_rolling_epsd_dashpot),
        cmocka_unit_test(test_rolling_after_linear_in_batch),
        cmocka_unit_test(test_cohesion_sjkr_area_and_force),
        cmocka_unit_test(test_law_registry_rows),
        cmocka_unit_test(test_param_choice_index),
    };
    return cmocka_run_group_tests_name("laws", tests, NULL, NULL);
}

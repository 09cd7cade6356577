/* src/cli/validate_impact.c: the particle-impact tests of Chung & Ooi (2011), "Benchmark tests for
 * verifying discrete element modelling codes at particle impact level", Granular Matter 13:643-656.
 *
 * Each test is one or two spheres (or a sphere and a rigid plane) colliding once, with no gravity,
 * run through the DEM engine itself (particles.h, dem.h: two particles, or a particle and a plane
 * wall), one dem_step at a time so that the overlap and the force can be followed. The engine's
 * torque arm is the radius (LIGGGHTS), which is what the rigid-body theory assumes too.
 *
 * Materials are Chung & Ooi's Table 1. A "rigid plane" has an infinite Young's modulus: its
 * compliance (1-nu^2)/E is then exactly zero in Y* and G*.
 *
 * Conventions: body 0 is sphere a (or the plane z = 0 with normal +z), body 1 sphere b; the contact
 * normal points from a into b, so the kernel returns the force on b.
 */
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <math.h>
#include <string.h>

#include "core/core.h"
#include "dem/dem.h"
#include "dem/particles.h"
#include "law_hertz.h"
#include "validate.h"

/* Chung & Ooi (2011) Table 1 (SI): density kg/m^3, Young's modulus Pa, Poisson ratio. */
static const td_material mat_glass = {2800.0, 4.8e10, 0.20};
static const td_material mat_limestone = {2500.0, 2.0e10, 0.25};
static const td_material mat_al_alloy = {2700.0, 7.0e10, 0.33};
static const td_material mat_mg_alloy = {1800.0, 4.0e10, 0.35};
static const td_material mat_al_oxide = {4000.0, 3.8e11, 0.23};
static const td_material mat_cast_iron = {7000.0, 1.0e11, 0.25};
static const td_material mat_steel = {7850.0, 2.08e11, 0.30};        /* test 5 */
static const td_material mat_polyethylene = {1400.0, 1.0e9, 0.40};   /* test 5 */

typedef struct impact_body {
    td_vec3 x;   /* m      centre */
    td_vec3 v;   /* m/s    */
    td_vec3 w;   /* rad/s  */
    double r;    /* m      radius */
    double m;    /* kg     */
    double I;    /* kg*m^2 2/5 m r^2 */
} impact_body;

typedef struct impact_setup {
    bool a_is_plane;      /* body a is the rigid plane z = 0 (normal +z) */
    td_material mat_a, mat_b;
    double r_a, r_b;      /* m */
    td_vec3 x_a, x_b;     /* m    centres (x_a unused for a plane) */
    td_vec3 v_a, v_b;     /* m/s  */
    td_vec3 w_a, w_b;     /* rad/s */
    double restitution;   /* 1 */
    double friction;      /* 1 */
    int damping_mapping;  /* TD_HERTZ_MAPPING_* */
    int tangential_cap;   /* TD_TANGENTIAL_CAP_* */
    int steps_per_contact; /* dt = t_hertz / steps_per_contact */
} impact_setup;

typedef struct impact_result {
    impact_body a, b;     /* after the impact (a unused for a plane) */
    double duration;      /* s   time with overlap > 0 */
    double max_depth;     /* m   */
    double max_force;     /* N   largest normal force */
    double J_n, J_t;      /* N*s normal and tangential impulse on b (magnitudes) */
    double dt;            /* s */
} impact_result;

static impact_body impact_sphere(const td_material *m, double r, td_vec3 x, td_vec3 v, td_vec3 w)
{
    impact_body b = {x, v, w, r, m->density * 4.0 / 3.0 * TD_PI * r * r * r, 0.0};
    b.I = 0.4 * b.m * r * r;
    return b;
}

/* The closed-form Hertz elastic impact (Johnson 1985, 11.2) for effective modulus Y (Pa),
   radius R (m), mass m (kg) and approach speed v (m/s). */
typedef struct hertz_impact { double depth, force, duration; } hertz_impact;
static hertz_impact hertz_impact_theory(double Y, double R, double m, double v)
{
    hertz_impact h;
    h.depth = pow(15.0 * m * v * v / (16.0 * Y * sqrt(R)), 0.4);
    h.force = 4.0 / 3.0 * Y * sqrt(R) * pow(h.depth, 1.5);
    /* t_c = 2 delta/v int_0^1 (1 - x^(5/2))^(-1/2) dx = 2 delta/v (2/5) B(2/5, 1/2) */
    double I = 0.4 * tgamma(0.4) * tgamma(0.5) / tgamma(0.9);
    h.duration = 2.0 * I * h.depth / v;
    return h;
}

static double effective_modulus(const td_material *a, const td_material *b)
{
    return 1.0 / ((1.0 - a->poisson * a->poisson) / a->youngs_modulus +
                  (1.0 - b->poisson * b->poisson) / b->youngs_modulus);
}

static impact_body impact_read(const td_particles *ps, int32_t tag)
{
    td_particle_state s;
    particles_get(ps, tag, &s);
    impact_body b = {s.position, s.velocity, s.angular_velocity, s.radius, s.mass, 0.4 * s.mass * s.radius * s.radius};
    return b;
}

/* Runs one impact from first touch to separation through the DEM engine (particles.h, dem.h):
   two particles, or one particle and a plane wall, no gravity. */
static impact_result impact_run(const impact_setup *su)
{
    impact_result res;
    memset(&res, 0, sizeof res);
    impact_body a = impact_sphere(&su->mat_a, su->a_is_plane ? 1.0 : su->r_a, su->x_a, su->v_a, su->w_a);
    impact_body b = impact_sphere(&su->mat_b, su->r_b, su->x_b, su->v_b, su->w_b);

    /* step from the elastic Hertz duration at the initial approach speed */
    double Y = effective_modulus(&su->mat_a, &su->mat_b);
    double m_eff = su->a_is_plane ? b.m : a.m * b.m / (a.m + b.m);
    double r_eff = su->a_is_plane ? b.r : a.r * b.r / (a.r + b.r);
    td_vec3 n0 = su->a_is_plane ? v3(0, 0, 1) : v3_normalize(v3_sub(b.x, a.x));
    double vn = fabs(v3_dot(v3_sub(b.v, su->a_is_plane ? v3_zero() : a.v), n0));
    hertz_impact h = hertz_impact_theory(Y, r_eff, m_eff, vn > 0.0 ? vn : 1.0);
    double dt = h.duration / su->steps_per_contact;
    res.dt = dt;

    td_particles_spec spec = td_particles_spec_default();
    spec.dt = dt;
    spec.gravity = v3_zero();
    double L = 4.0 * (su->r_b + (su->a_is_plane ? 0.0 : su->r_a));
    spec.lo = v3(-L, -L, -L);
    spec.hi = v3(L, L, L);
    spec.skin = 0.05 * su->r_b;
    spec.threads = 1; /* two particles: a thread team would only add its wake-up cost to every step */
    td_particles *ps = particles_create(&spec);
    td_error err = {0};
    int ma = particles_add_material(ps, &su->mat_a), mb = particles_add_material(ps, &su->mat_b);
    td_dem_pair_spec pair = {.restitution = su->restitution, .friction = su->friction,
                             .damping_mapping = su->damping_mapping, .tangential_cap = su->tangential_cap};
    particles_set_pair(ps, ma, mb, &pair, &err);
    particles_set_pair(ps, mb, mb, &pair, &err);
    particles_set_pair(ps, ma, ma, &pair, &err);
    int32_t ta = -1;
    if (su->a_is_plane)
        dem_add_plane(ps, v3_zero(), v3(0, 0, 1), ma, &err);
    else
        ta = particles_add(ps, &(td_particle_spec){su->x_a, su->v_a, su->w_a, su->r_a, ma}, &err);
    int32_t tb = particles_add(ps, &(td_particle_spec){su->x_b, su->v_b, su->w_b, su->r_b, mb}, &err);
    TD_ASSERT(!td_error_is_set(&err));

    bool touched = false;
    int max_steps = 20 * su->steps_per_contact;
    for (int step = 0; step < max_steps && !td_error_is_set(&err); ++step) {
        impact_body pa = su->a_is_plane ? a : impact_read(ps, ta), pb = impact_read(ps, tb);
        td_vec3 n = su->a_is_plane ? v3(0, 0, 1) : v3_normalize(v3_sub(pb.x, pa.x));
        double depth = su->a_is_plane ? pb.r - pb.x.z : pa.r + pb.r - v3_len(v3_sub(pb.x, pa.x));
        dem_step(ps, 1, &err);
        if (depth > 0.0) {
            td_particle_state s;
            particles_get(ps, tb, &s);
            double fn = v3_dot(s.force, n);
            touched = true;
            res.duration += dt;
            if (depth > res.max_depth) res.max_depth = depth;
            if (fn > res.max_force) res.max_force = fn;
            res.J_n += fn * dt;
        } else if (touched) {
            break;
        }
    }
    if (!su->a_is_plane) res.a = impact_read(ps, ta);
    res.b = impact_read(ps, tb);
    particles_destroy(ps);
    /* tangential impulse from b's momentum change (the tangential force has no other source) */
    td_vec3 dp = v3_scale(v3_sub(res.b.v, su->v_b), res.b.m);
    res.J_t = v3_len(v3_reject(dp, n0));
    return res;
}

/* ---- tests 1, 2, 6 (normal part): Hertz ----------------------------------------------------- */

static void check_hertz(td_validate_report *r, const char *label, const impact_setup *su, double Y, double R,
                        double m, double v)
{
    impact_result res = impact_run(su);
    hertz_impact h = hertz_impact_theory(Y, R, m, v);
    validate_check(r, TD_CHECK_REL, res.duration, h.duration, 0.005, "%s: contact duration [s]", label);
    validate_check(r, TD_CHECK_REL, res.max_depth, h.depth, 0.005, "%s: max overlap [m]", label);
    validate_check(r, TD_CHECK_REL, res.max_force, h.force, 0.005, "%s: max normal force [N]", label);
    /* elastic: the approach speed comes back (energy conserved to O(dt)) */
    double v_out = su->a_is_plane ? res.b.v.z : res.b.v.z - res.a.v.z;
    validate_check(r, TD_CHECK_REL, v_out, v, 0.005, "%s: rebound speed [m/s]", label);
}

void validate_chung_ooi_1(const td_validate_options *opt, td_validate_report *r)
{
    /* two spheres R = 0.010 m at 10 m/s each, head on (Chung & Ooi Table 2) */
    const td_material *mats[2] = {&mat_glass, &mat_limestone};
    const char *names[2] = {"glass", "limestone"};
    double R = 0.010, v = 10.0;
    for (int i = 0; i < 2; ++i) {
        impact_setup su = {.a_is_plane = false, .mat_a = *mats[i], .mat_b = *mats[i], .r_a = R, .r_b = R,
                           .x_a = v3(0, 0, -R), .x_b = v3(0, 0, R), .v_a = v3(0, 0, v), .v_b = v3(0, 0, -v),
                           .restitution = 1.0, .friction = 0.35,
                           .steps_per_contact = opt->quick ? 1000 : 10000};
        impact_body s = impact_sphere(mats[i], R, v3_zero(), v3_zero(), v3_zero());
        check_hertz(r, names[i], &su, effective_modulus(mats[i], mats[i]), 0.5 * R, 0.5 * s.m, 2.0 * v);
    }
}

void validate_chung_ooi_2(const td_validate_options *opt, td_validate_report *r)
{
    /* sphere R = 0.10 m at 0.2 m/s onto a rigid plane */
    const td_material *mats[2] = {&mat_al_alloy, &mat_mg_alloy};
    const char *names[2] = {"Al alloy", "Mg alloy"};
    double R = 0.10, v = 0.2;
    for (int i = 0; i < 2; ++i) {
        td_material plane = *mats[i];
        plane.youngs_modulus = INFINITY;
        impact_setup su = {.a_is_plane = true, .mat_a = plane, .mat_b = *mats[i], .r_b = R,
                           .x_b = v3(0, 0, R), .v_b = v3(0, 0, -v), .restitution = 1.0, .friction = 0.0,
                           .steps_per_contact = opt->quick ? 1000 : 10000};
        impact_body s = impact_sphere(mats[i], R, v3_zero(), v3_zero(), v3_zero());
        double Y = mats[i]->youngs_modulus / (1.0 - mats[i]->poisson * mats[i]->poisson);
        check_hertz(r, names[i], &su, Y, R, s.m, v);
    }
}

/* ---- test 3: restitution -------------------------------------------------------------------- */

typedef struct restitution_ode { td_hertz_params p; double R, m; } restitution_ode;

/* The law's normal equation, written from its definition (law_hertz.h header comment):
   m d'' = -max(0, k_n d + gamma_n d'), k_n = 4/3 Y* sqrt(R d), gamma_n = -2 sqrt(5/6) beta sqrt(S_n m),
   S_n = 2 Y* sqrt(R d). y = {d, d'}. */
static int restitution_rhs(double t, const double y[], double dydt[], void *params)
{
    (void)t;
    const restitution_ode *o = params;
    double d = y[0] > 0.0 ? y[0] : 0.0;
    double sRd = sqrt(o->R * d);
    double kn = 4.0 / 3.0 * o->p.Y_eff * sRd;
    double gn = -2.0 * sqrt(5.0 / 6.0) * o->p.beta * sqrt(2.0 * o->p.Y_eff * sRd * o->m);
    double f = kn * d + gn * y[1];
    if (f < 0.0) f = 0.0;
    dydt[0] = y[1];
    dydt[1] = -f / o->m;
    return GSL_SUCCESS;
}

/* Restitution of the law's normal ODE for approach speed v: integrate with rk8pd at 1e-11 until
   the overlap returns to zero; the crossing is located on a fine output grid (the force vanishes
   there, so the speed is constant to second order across one grid cell). */
static double restitution_reference(const td_hertz_params *p, double R, double m, double v, double t_hertz)
{
    restitution_ode o = {*p, R, m};
    gsl_odeiv2_system sys = {restitution_rhs, NULL, 2, &o};
    gsl_odeiv2_driver *drv = gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, t_hertz * 1e-6, 1e-13, 1e-11);
    double y[2] = {0.0, v}, t = 0.0, h = t_hertz * 1e-5, e = NAN;
    for (int k = 1; k < 400000; ++k) {
        double y_prev[2] = {y[0], y[1]};
        if (gsl_odeiv2_driver_apply(drv, &t, k * h, y) != GSL_SUCCESS) break;
        if (y[0] < 0.0 && y_prev[0] >= 0.0 && k > 1) {
            double s = y_prev[0] / (y_prev[0] - y[0]);
            e = -(y_prev[1] + s * (y[1] - y_prev[1])) / v;
            break;
        }
    }
    gsl_odeiv2_driver_free(drv);
    return e;
}

void validate_chung_ooi_3(const td_validate_options *opt, td_validate_report *r)
{
    /* sphere R = 2.5 mm at 3.9 m/s onto a rigid plane, e = 0.2 ... 1.0 */
    const td_material *mats[2] = {&mat_al_oxide, &mat_cast_iron};
    const char *names[2] = {"Al oxide", "cast iron"};
    const double es[] = {0.2, 0.4, 0.6, 0.8, 1.0};
    double R = 0.0025, v = 3.9;
    for (int i = 0; i < 2; ++i) {
        for (int k = 0; k < TD_COUNT(es); ++k) {
            if (opt->quick && (k == 1 || k == 3)) continue;
            td_material plane = *mats[i];
            plane.youngs_modulus = INFINITY;
            impact_setup su = {.a_is_plane = true, .mat_a = plane, .mat_b = *mats[i], .r_b = R,
                               .x_b = v3(0, 0, R), .v_b = v3(0, 0, -v), .restitution = es[k], .friction = 0.0,
                               .steps_per_contact = opt->quick ? 1000 : 10000};
            impact_result res = impact_run(&su);
            double e_dem = res.b.v.z / v;
            td_hertz_params p = {.restitution = es[k], .friction = 0.0};
            hertz_resolve(&p, &plane, mats[i]);
            hertz_impact h = hertz_impact_theory(p.Y_eff, R, res.b.m, v);
            double e_ref = restitution_reference(&p, R, res.b.m, v, h.duration);
            validate_check(r, TD_CHECK_REL, e_dem, e_ref, 0.005, "%s e=%.1f: restitution vs law ODE [1]", names[i],
                           es[k]);
            /* the default ("exact") mapping is built to return e: a closed-form requirement */
            validate_check(r, TD_CHECK_REL, e_dem, es[k], 0.005, "%s e=%.1f: restitution vs input e [1]", names[i],
                           es[k]);
            su.damping_mapping = TD_HERTZ_MAPPING_LIGGGHTS;
            impact_result lig = impact_run(&su);
            validate_check(r, TD_CHECK_INFO, lig.b.v.z / v, es[k], 0.0, "%s e=%.1f: LIGGGHTS mapping, clamped [1]",
                           names[i], es[k]);
        }
    }
}

/* ---- tests 4, 5: oblique impact on a rigid plane -------------------------------------------- */

typedef struct oblique_out {
    double vn, vt;        /* m/s    incident normal and tangential speed */
    double en;            /* 1      measured normal restitution */
    double vt_out;        /* m/s    tangential speed of the centre after */
    double Rw_out;        /* m/s    R * spin about y after (positive: rolling forward) */
    double J_t, J_n;      /* N*s */
    double ke_in, ke_out; /* J      kinetic energy before and after */
} oblique_out;

static oblique_out oblique_run(const td_material *m, double mu, double e, double R, double vn, double vt,
                               int steps)
{
    td_material plane = *m;
    plane.youngs_modulus = INFINITY;
    impact_setup su = {.a_is_plane = true, .mat_a = plane, .mat_b = *m, .r_b = R, .x_b = v3(0, 0, R),
                       .v_b = v3(vt, 0, -vn), .restitution = e, .friction = mu, .steps_per_contact = steps};
    impact_result res = impact_run(&su);
    oblique_out o = {vn, vt, res.b.v.z / vn, res.b.v.x, R * res.b.w.y, res.J_t, res.J_n, 0, 0};
    o.ke_in = 0.5 * res.b.m * (vn * vn + vt * vt);
    o.ke_out = 0.5 * res.b.m * v3_len2(res.b.v) + 0.5 * res.b.I * v3_len2(res.b.w);
    return o;
}

void validate_chung_ooi_4(const td_validate_options *opt, td_validate_report *r)
{
    /* Al oxide and Al alloy spheres R = 2.5 mm at 3.9 m/s, mu = 0.092, e = 0.98 (Chung & Ooi test 4) */
    const td_material *mats[2] = {&mat_al_oxide, &mat_al_alloy};
    const char *names[2] = {"Al oxide", "Al alloy"};
    const double angles_full[] = {5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 55, 60, 65, 70, 75, 80, 85};
    const double angles_quick[] = {5, 10, 45, 60, 80};
    const double *angles = opt->quick ? angles_quick : angles_full;
    int n_angles = opt->quick ? TD_COUNT(angles_quick) : TD_COUNT(angles_full);
    double mu = 0.092, e = 0.98, R = 0.0025, V = 3.9;
    for (int i = 0; i < (opt->quick ? 1 : 2); ++i) {
        for (int k = 0; k < n_angles; ++k) {
            double th = angles[k] * TD_PI / 180.0;
            double vn = V * cos(th), vt = V * sin(th);
            oblique_out o = oblique_run(mats[i], mu, e, R, vn, vt, opt->quick ? 1000 : 4000);
            double cp_out = o.vt_out - o.Rw_out;  /* contact patch tangential speed after */
            double rebound = atan2(cp_out, o.en * vn) * 180.0 / TD_PI;
            /* Coulomb bound on the tangential impulse, in every regime */
            validate_check(r, TD_CHECK_LE, o.J_t, mu * o.J_n, 1e-9 * o.J_n, "%s %2.0f deg: |J_t| <= mu J_n [N*s]",
                           names[i], angles[k]);
            double slide = 3.5 * mu * (1.0 + o.en) * vn;  /* contact-patch change if sliding throughout */
            if (vt > 1.2 * slide) {
                /* sliding throughout: rigid-body Coulomb impact (Chung & Ooi eq. for test 4's upper branch) */
                double vt_ref = vt - mu * (1.0 + o.en) * vn;
                double Rw_ref = 2.5 * mu * (1.0 + o.en) * vn;
                validate_check(r, TD_CHECK_REL, o.vt_out / vt, vt_ref / vt, 0.01,
                               "%s %2.0f deg: tangential restitution [1]", names[i], angles[k]);
                validate_check(r, TD_CHECK_REL, o.Rw_out / R, Rw_ref / R, 0.01, "%s %2.0f deg: spin after [rad/s]",
                               names[i], angles[k]);
                double reb_ref = atan2(vt_ref - Rw_ref, o.en * vn) * 180.0 / TD_PI;
                validate_check(r, TD_CHECK_REL, rebound, reb_ref, 0.01, "%s %2.0f deg: rebound angle [deg]", names[i],
                               angles[k]);
            } else if (vt < 0.3 * slide) {
                /* sticking / microslip: MBF and Kharaz et al. (2001) find the contact patch reversed
                   (rebound angle < 0) here; the no-microslip spring gives what it gives: printed only */
                validate_check(r, TD_CHECK_INFO, rebound, 0.0, 0.0, "%s %2.0f deg: rebound angle (sticking) [deg]",
                               names[i], angles[k]);
            } else {
                validate_check(r, TD_CHECK_INFO, rebound, atan2(vt - slide, o.en * vn) * 180.0 / TD_PI, 0.0,
                               "%s %2.0f deg: rebound angle (microslip) [deg]", names[i], angles[k]);
            }
        }
    }
}

void validate_chung_ooi_5(const td_validate_options *opt, td_validate_report *r)
{
    /* steel and polyethylene, v_n = 5 m/s, mu = 0.3, e = 1, psi1 = v_t/(mu v_n) from 0.5 to 16 */
    const td_material *mats[2] = {&mat_steel, &mat_polyethylene};
    const char *names[2] = {"steel", "PE"};
    const double psi_full[] = {0.5, 1, 2, 3, 4, 5, 6, 8, 10, 12, 16};
    const double psi_quick[] = {0.5, 2, 10, 16};
    const double *psi = opt->quick ? psi_quick : psi_full;
    int n = opt->quick ? TD_COUNT(psi_quick) : TD_COUNT(psi_full);
    double mu = 0.3, vn = 5.0, R = 0.01;
    for (int i = 0; i < 2; ++i) {
        for (int k = 0; k < n; ++k) {
            double vt = psi[k] * mu * vn;
            oblique_out o = oblique_run(mats[i], mu, 1.0, R, vn, vt, opt->quick ? 1000 : 4000);
            double psi2 = o.vt_out / (mu * vn), Om = o.Rw_out / (mu * vn);
            validate_check(r, TD_CHECK_LE, o.ke_out, o.ke_in, 1e-3 * o.ke_in,
                           "%s psi1=%4.1f: kinetic energy after <= before [J]", names[i], psi[k]);
            validate_check(r, TD_CHECK_LE, o.J_t, mu * o.J_n, 1e-9 * o.J_n, "%s psi1=%4.1f: |J_t| <= mu J_n [N*s]",
                           names[i], psi[k]);
            if (psi[k] >= 1.2 * 7.0) {
                validate_check(r, TD_CHECK_REL, psi2, psi[k] - 2.0, 0.01, "%s psi1=%4.1f: recoil psi2 [1]", names[i],
                               psi[k]);
                validate_check(r, TD_CHECK_REL, Om, 5.0, 0.01, "%s psi1=%4.1f: spin R w'/(mu v_n) [1]", names[i],
                               psi[k]);
            } else {
                validate_check(r, TD_CHECK_INFO, psi2, psi[k] - 2.0, 0.0, "%s psi1=%4.1f: recoil psi2 (stick/slip) [1]",
                               names[i], psi[k]);
            }
        }
    }
}

/* ---- test 6: two spheres of different size and material ------------------------------------- */

void validate_chung_ooi_6(const td_validate_options *opt, td_validate_report *r)
{
    /* glass R = 10 mm against limestone R = 5 mm, closing at 2 m/s; and the same pair with a
       tangential speed of 2 m/s (sliding throughout: 2 > 7/2 mu (1+e) v_n for mu = 0.1) */
    double Ra = 0.010, Rb = 0.005, v = 2.0, mu = 0.1;
    int steps = opt->quick ? 1000 : 10000;
    impact_body a0 = impact_sphere(&mat_glass, Ra, v3_zero(), v3_zero(), v3_zero());
    impact_body b0 = impact_sphere(&mat_limestone, Rb, v3_zero(), v3_zero(), v3_zero());
    double m_eff = a0.m * b0.m / (a0.m + b0.m), R_eff = Ra * Rb / (Ra + Rb);
    impact_setup su = {.a_is_plane = false, .mat_a = mat_glass, .mat_b = mat_limestone, .r_a = Ra, .r_b = Rb,
                       .x_a = v3(0, 0, -Ra), .x_b = v3(0, 0, Rb), .v_a = v3(0, 0, 0), .v_b = v3(0, 0, -v),
                       .restitution = 1.0, .friction = mu, .steps_per_contact = steps};
    check_hertz(r, "glass-limestone", &su, effective_modulus(&mat_glass, &mat_limestone), R_eff, m_eff, v);

    /* oblique, elastic and damped: sliding throughout, so rigid-body Coulomb impact theory gives
       J_t = mu J_n and each spin R J_t / I whatever e is (Chung & Ooi's analytical reference). The
       default cap ("coulomb", tangential_history.h) keeps |F_t| <= mu F_n and a sliding contact
       at exactly mu F_n, so both restitutions are checked at the 1 % of the elastic case. The
       other two conventions are printed, not claimed: "liggghts" tests the spring alone and adds
       the damping uncapped while the spring is small (friction above mu F_n early in the impact),
       "lammps" keeps the capped total minus the damping in the spring, which can point against
       the slip (friction below mu F_n while sliding); docs/dem-tangential-cap.md. */
    const double es[2] = {1.0, 0.5};
    const int caps[3] = {TD_TANGENTIAL_CAP_COULOMB, TD_TANGENTIAL_CAP_LIGGGHTS, TD_TANGENTIAL_CAP_LAMMPS};
    const char *cap_names[3] = {"", " (cap: liggghts)", " (cap: lammps)"};
    for (int c = 0; c < 3; ++c) {
        for (int k = 0; k < 2; ++k) {
            su.v_b = v3(2.0, 0, -v);
            su.restitution = es[k];
            su.tangential_cap = caps[c];
            impact_result res = impact_run(&su);
            double e_n = (res.b.v.z - res.a.v.z) / v;
            double J_n = m_eff * (1.0 + e_n) * v;
            double J_t = mu * J_n;
            td_check_kind kind = c == 0 ? TD_CHECK_REL : TD_CHECK_INFO;
            validate_check(r, kind, res.J_n, J_n, 0.005, "oblique e=%.1f%s: normal impulse [N*s]", es[k], cap_names[c]);
            /* friction on b acts in -x at the contact point below its centre, on a in +x above its
               centre: both spin +y, w = R J_t / I */
            validate_check(r, kind, res.b.w.y, Rb * J_t / b0.I, 0.01,
                           "oblique e=%.1f%s: spin of the small sphere [rad/s]", es[k], cap_names[c]);
            validate_check(r, kind, res.a.w.y, Ra * J_t / a0.I, 0.01,
                           "oblique e=%.1f%s: spin of the large sphere [rad/s]", es[k], cap_names[c]);
            double p_before = b0.m * 2.0, p_after = a0.m * res.a.v.x + b0.m * res.b.v.x;
            validate_check(r, TD_CHECK_REL, p_after, p_before, 1e-12, "oblique e=%.1f%s: tangential momentum [kg*m/s]",
                           es[k], cap_names[c]);
        }
    }
}

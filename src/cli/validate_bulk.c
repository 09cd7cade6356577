/* src/cli/validate_bulk.c: the bulk tests of the verification suite: angle of repose and confined
 * (oedometric) 1-D compression, on beds made by deposit.c and stepped by the DEM engine.
 *
 * Soil of the peer benchmark (SPEC 6): rho = 2500 kg/m^3, E = 5 MPa, nu = 0.3, e = 0.5, mu = 0.5,
 * here polydisperse (r = 2.0, 2.5, 3.0 mm in equal numbers) so that the packing cannot crystallise.
 * The step is 2e-5 s, 7% of the Rayleigh time of the smallest sphere (2.5e-4 s), which keeps the
 * quick forms within seconds.
 */
#include <math.h>
#include <string.h>

#include "dem/dem.h"
#include "dem/deposit.h"
#include "validate.h"

static const td_material soil = {2500.0, 5e6, 0.3};

static const double bulk_dt = 2e-5; /* s  the step of every bulk check */

static td_deposit_spec bulk_spec(void)
{
    td_deposit_spec s = td_deposit_spec_default();
    s.psd_count = 3;
    s.psd_radius[0] = 2.0e-3, s.psd_radius[1] = 2.5e-3, s.psd_radius[2] = 3.0e-3;
    s.psd_fraction[0] = s.psd_fraction[1] = s.psd_fraction[2] = 1.0;
    s.min_time = 0.1;
    s.max_time = 1.0;
    s.porosity_target = 0.40;
    s.seed = 7;
    return s;
}

/* ---- angle of repose -------------------------------------------------------------------------- */

/* Slope of the heap's free surface (deg): the highest particle top in columns 2 r_max wide, a
   least-squares line through the columns whose top is between 20% and 80% of the highest. */
static double heap_angle(const td_particles *ps, double x_end, double r_max)
{
    enum { BINS = 256 };
    double h[BINS];
    double w = 2.0 * r_max;
    int nb = (int)(x_end / w);
    if (nb > BINS) nb = BINS;
    for (int b = 0; b < nb; ++b) h[b] = 0.0;
    td_particles_view v = particles_view(ps);
    for (int i = 0; i < v.count; ++i) {
        int b = (int)(v.x[i] / w);
        if (b >= 0 && b < nb) h[b] = fmax(h[b], v.z[i] + v.radius[i]);
    }
    double top = 0.0;
    for (int b = 0; b < nb; ++b) top = fmax(top, h[b]);
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    int n = 0;
    for (int b = 0; b < nb; ++b) {
        if (h[b] < 0.2 * top || h[b] > 0.8 * top) continue;
        double x = (b + 0.5) * w;
        sx += x, sy += h[b], sxx += x * x, sxy += x * h[b];
        ++n;
    }
    if (n < 3) return NAN;
    double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    return atan(-slope) * 180.0 / TD_PI;
}

/* A column rained against a retaining wall, then released into a box three times as long. */
static double repose_run(const td_deposit_spec *s, double mu, double mu_r, double collapse_time, td_error *err)
{
    td_dem_pair_spec pair = {.restitution = 0.5, .friction = mu, .rolling_friction = mu_r, .rolling_damping = mu_r > 0.0 ? 0.3 : 0.0};
    td_particles *ps = deposit_create(s, bulk_dt, &soil, &pair, err);
    if (!ps) return NAN;
    td_deposit_result res;
    if (deposit_relax(ps, s, &res, err) != TD_OK) {
        particles_destroy(ps);
        return NAN;
    }
    double L = 4.0 * (s->hi.x - s->lo.x);
    dem_move_plane(ps, 2, v3(L, 0, 0), v3(-1, 0, 0)); /* the retaining wall (deposit_create: floor, lo x, hi x) */
    int steps = (int)(collapse_time / bulk_dt);
    dem_step(ps, steps, err);
    double angle = heap_angle(ps, L, s->psd_radius[2]);
    particles_destroy(ps);
    return angle;
}

void validate_repose(const td_validate_options *opt, td_validate_report *r)
{
    td_deposit_spec s = bulk_spec();
    s.periodic_y = true;
    s.lo = v3(0, 0, 0);
    s.hi = opt->quick ? v3(0.03, 0.021, 0.2) : v3(0.06, 0.03, 0.3);
    s.height = opt->quick ? 0.05 : 0.10;
    s.threads = opt->threads ? opt->threads : (opt->quick ? 1 : 0); /* small systems: one thread */
    double t = opt->quick ? 0.25 : 0.6;
    const double mus[2] = {0.1, 0.5};
    double angle[2];
    for (int k = 0; k < 2; ++k) {
        td_error err = {0};
        angle[k] = repose_run(&s, mus[k], 0.0, t, &err);
        validate_check(r, TD_CHECK_INFO, angle[k], 0.0, 0.0, "mu = %.1f: angle of repose [deg]", mus[k]);
        validate_check(r, TD_CHECK_GE, angle[k], 0.0, 0.0, "mu = %.1f: the heap has a slope > 0 [deg]", mus[k]);
        validate_check(r, TD_CHECK_LE, angle[k], 45.0, 0.0,
                       "mu = %.1f: below 45 deg (no rolling resistance) [deg]", mus[k]);
    }
    validate_check(r, TD_CHECK_GE, angle[1] - angle[0], 2.0, 0.0, "steeper with more friction: angle(0.5) - angle(0.1) [deg]");
    /* without rolling resistance spheres roll off the heap: measured 6 deg at mu = 0.5, and 9, 15,
       17 deg with mu_r = 0.05, 0.1, 0.2 (full run, 14 Dec) */
    const double full_mr[3] = {0.05, 0.1, 0.2}, quick_mr[1] = {0.1};
    const double *mr = opt->quick ? quick_mr : full_mr;
    const int nr = opt->quick ? 1 : 3, ref = opt->quick ? 0 : 1;  /* ref: mu_r = 0.1 */
    double last = angle[1];
    for (int q = 0; q < nr; ++q) {
        td_error err = {0};
        double a = repose_run(&s, 0.5, mr[q], t, &err);
        validate_check(r, TD_CHECK_INFO, a, 0.0, 0.0, "mu = 0.5, mu_r = %.2f: angle of repose [deg]", mr[q]);
        if (q == ref)
            validate_check(r, TD_CHECK_GE, a - angle[1], 3.0, 0.0, "rolling resistance builds the heap: angle(mu_r 0.1) - angle(mu_r 0) [deg]");
        validate_check(r, TD_CHECK_GE, a - last, 0.0, 0.0, "non-decreasing in mu_r: angle(mu_r %.2f) - the previous [deg]", mr[q]);
        last = a;
    }
}

/* ---- confined 1-D compression ------------------------------------------------------------------- */

void validate_compression(const td_validate_options *opt, td_validate_report *r)
{
    td_deposit_spec s = bulk_spec();
    s.periodic_x = s.periodic_y = true;
    s.lo = v3(0, 0, 0);
    s.hi = opt->quick ? v3(0.03, 0.03, 0.2) : v3(0.06, 0.06, 0.3);
    s.height = opt->quick ? 0.03 : 0.06;
    s.threads = opt->threads ? opt->threads : (opt->quick ? 1 : 0); /* small systems: one thread */
    td_dem_pair_spec pair = {.restitution = 0.5, .friction = 0.5};
    td_error err = {0};
    td_particles *ps = deposit_create(&s, bulk_dt, &soil, &pair, &err);
    td_deposit_result res;
    if (!ps || deposit_relax(ps, &s, &res, &err) != TD_OK) {
        validate_check(r, TD_CHECK_ABS, NAN, 0.0, 0.0, "deposition failed: %s", err.msg);
        if (ps) particles_destroy(ps);
        return;
    }
    double top = 0.0, weight = 0.0;
    td_particles_view pv = particles_view(ps);
    for (int i = 0; i < pv.count; ++i) {
        top = fmax(top, pv.z[i] + pv.radius[i]);
        weight += v3_len(s.gravity) / pv.inv_mass[i];
    }
    double A = (s.hi.x - s.lo.x) * (s.hi.y - s.lo.y);
    /* the lid: a plane facing down, started at the highest particle top. It first seats on the
       rough surface (lowered until it carries sigma_seat, about the bed's own weight per area),
       which defines h0; the strains count from there. The strain rate v/h keeps the inertial
       number (v/h) d sqrt(rho/sigma) near 1e-3 at the stresses reached */
    double v = opt->quick ? 0.01 : 0.005, sigma_seat = weight / A;
    int lid = dem_add_plane(ps, v3(0, 0, top), v3(0, 0, -1), 0, &err);
    const double strains[] = {0.005, 0.01, 0.02, 0.03, 0.04};
    double stress[TD_COUNT(strains)], floor_stress = 0.0, h0 = -1.0, z = top;
    int k = 0, max_steps = (int)(0.5 * top / (v * bulk_dt)), hold = 0;
    for (int step = 0; k < TD_COUNT(strains) && step < max_steps && !td_error_is_set(&err); ++step) {
        double vz = hold > 0 ? 0.0 : v; /* seated: held still for 20 ms, so the seating impact relaxes */
        if (hold > 0) --hold;
        z -= vz * bulk_dt;
        dem_move_plane(ps, lid, v3(0, 0, z), v3(0, 0, -1));
        dem_set_wall_motion(ps, lid, v3(0, 0, z), v3(0, 0, -vz), v3_zero());
        dem_step(ps, 1, &err);
        double sigma = dem_wall_force(ps, lid).z / A; /* the particles push the lid up */
        if (h0 < 0.0) {
            if (sigma >= sigma_seat) h0 = z, hold = (int)(0.02 / bulk_dt);
            continue;
        }
        if ((h0 - z) / h0 >= strains[k]) {
            stress[k] = sigma;
            floor_stress = -dem_wall_force(ps, 0).z / A;
            validate_check(r, TD_CHECK_INFO, stress[k], sigma_seat, 0.0, "strain %.2f%% after seating: lid stress [Pa]",
                           100.0 * strains[k]);
            ++k;
        }
    }
    particles_destroy(ps);
    if (k < TD_COUNT(strains)) {
        validate_check(r, TD_CHECK_ABS, NAN, 0.0, 0.0, "compression failed: %s", err.msg);
        return;
    }
    for (int i = 1; i < k; ++i)
        validate_check(r, TD_CHECK_GE, stress[i] - stress[i - 1], 0.0, 0.0, "stress grows: %.2f%% minus %.2f%% [Pa]",
                       100.0 * strains[i], 100.0 * strains[i - 1]);
    /* quasi-static balance: floor = lid + weight; the inertia of the bed (rho h v / t) is far below 1% */
    validate_check(r, TD_CHECK_REL, floor_stress, stress[k - 1] + weight / A, 0.05,
                   "floor stress = lid stress + weight/area at 4%% strain [Pa]");
    /* effective-medium theory of Hertz spheres (Walton 1987) with fixed fabric: sigma ~ eps^(3/2);
       rearrangement makes DEM packings stiffen faster at low stress, so the exponent is printed */
    double n_exp = log(stress[k - 1] / stress[1]) / log(strains[k - 1] / strains[1]);
    validate_check(r, TD_CHECK_INFO, n_exp, 1.5, 0.0, "stress-strain exponent 1%%..4%% (EMT 3/2) [1]");
}

/* tests/test_dem_wall.c: the particle-wall law of kernels/dem_wall.h: the EPSD rolling dashpot
 * (eta_r, Ai et al. 2011) on a wall contact, its case keys, and the soil_bin Hertz options. */
#include "test_util.h"

#include <string.h>

#include "dem/dem.h"
#include "dem/particles.h"
#include "io/case.h"
#include "io/case_particles.h"

/* A sphere pressed into a plane to depth d, at rest, spinning at w0 about y; e = 1 (no normal or
   tangential damping) and mu, mu_r large (no Coulomb or rolling cap). One force evaluation from
   fresh springs gives, about y (contact point r below the centre, n = +z):
     tangential spring  s = v_t dt, v_t = -r w0 x:  F_t = k_t r w0 dt x,  its torque -k_t r^2 w0 dt
     rolling spring     M_k = -k_r w0 dt,  k_r = k_t r^2 (LIGGGHTS epsd2 stiffness)
     rolling dashpot    M_d = -eta_r 2 sqrt(I_r k_r) w0,  I_r = I + m r^2 = 7/5 m r^2 (Ai eq. 13)
   with k_t = 8 G* sqrt(r d), G* = E / (4 (2 - nu)(1 + nu)) for equal materials. */
static double wall_spin_torque(double eta_r, double *expected)
{
    const double E = 5e6, nu = 0.3, rho = 2500, r = 2.5e-3, d = 1e-5, w0 = 1.0, dt = 1e-5;
    td_particles_spec s = td_particles_spec_default();
    s.lo = v3(-0.05, -0.05, -0.05);
    s.hi = v3(0.05, 0.05, 0.05);
    s.gravity = v3_zero();
    s.dt = dt;
    td_particles *ps = particles_create(&s);
    td_error err = {0};
    int m = particles_add_material(ps, &(td_material){rho, E, nu});
    td_dem_pair_spec pair = {.restitution = 1.0, .friction = 10.0, .rolling_friction = 10.0, .rolling_damping = eta_r};
    assert_int_equal(particles_set_pair(ps, m, m, &pair, &err), TD_OK);
    assert_int_equal(dem_add_plane(ps, v3_zero(), v3(0, 0, 1), m, &err), 0);
    int32_t t = particles_add(ps, &(td_particle_spec){.position = v3(0, 0, r - d), .angular_velocity = v3(0, w0, 0),
                                                      .radius = r, .material = m}, &err);
    dem_forces(ps);
    td_particle_state st;
    particles_get(ps, t, &st);
    double mass = rho * 4.0 / 3.0 * TD_PI * r * r * r;
    double kt = 8.0 * E / (4.0 * (2.0 - nu) * (1.0 + nu)) * sqrt(r * d), kr = kt * r * r;
    *expected = -kt * r * r * w0 * dt - kr * w0 * dt - eta_r * 2.0 * sqrt(1.4 * mass * r * r * kr) * w0;
    /* the wall (origin 0) takes -M and the moment of -F at the contact point (0, 0, -d):
       -(cp x F)_y = d F_t, so its torque is d F_t - (M_k + M_d) */
    double ft = kt * r * w0 * dt, rolling = *expected + kt * r * r * w0 * dt;
    assert_close(dem_wall_torque(ps, 0).y, d * ft - rolling, 1e-9, 1e-20);
    assert_close(st.force.x, ft, 1e-9, 0);
    particles_destroy(ps);
    return st.torque.y;
}

static void test_rolling_dashpot_on_a_wall(void **state)
{
    (void)state;
    const double etas[3] = {0.0, 0.3, 1.0};
    double undamped = 0.0;
    for (int k = 0; k < 3; ++k) {
        double expected, got = wall_spin_torque(etas[k], &expected);
        assert_close(got, expected, 1e-9, 0);
        if (k == 0) undamped = got;
        else assert_true(fabs(got) > 10.0 * fabs(undamped));  /* the dashpot dominates one step's springs */
    }
}

/* The soil_bin keys reach the pair spec; bad values are refused with the path. */
static void test_soil_bin_law_keys(void **state)
{
    (void)state;
    td_case c;
    td_error err = {0};
    const char *ov[5] = {"soil_bin.rolling_friction=0.2", "soil_bin.rolling_damping=0.3", "soil_bin.cohesion=\"50 J/m^3\"",
                         "soil_bin.tangential_cap=\"liggghts\"", "soil_bin.damping_mapping=\"liggghts\""};
    assert_int_equal(case_load("cases/soilbin_settle.json", ov, 5, &c, &err), TD_OK);
    assert_close(c.soil->pair.rolling_friction, 0.2, 0, 0);
    assert_close(c.soil->pair.rolling_damping, 0.3, 0, 0);
    assert_close(c.soil->pair.cohesion, 50.0, 0, 0);
    assert_int_equal(c.soil->pair.tangential_cap, TD_TANGENTIAL_CAP_LIGGGHTS);
    assert_int_equal(c.soil->pair.damping_mapping, TD_HERTZ_MAPPING_LIGGGHTS);
    case_free(&c);
    /* the defaults: no added law, the Coulomb cap, the exact mapping */
    assert_int_equal(case_load("cases/soilbin_settle.json", NULL, 0, &c, &err), TD_OK);
    assert_close(c.soil->pair.rolling_damping, 0.0, 0, 0);
    assert_int_equal(c.soil->pair.tangential_cap, TD_TANGENTIAL_CAP_COULOMB);
    assert_int_equal(c.soil->pair.damping_mapping, TD_HERTZ_MAPPING_EXACT);
    case_free(&c);
    const char *bad[][2] = {
        {"soil_bin.rolling_damping=-0.1", "soil_bin.rolling_damping: expected"},
        {"soil_bin.tangential_cap=\"spring\"", "soil_bin.tangential_cap"},
    };
    for (int i = 0; i < TD_COUNT(bad); ++i) {
        const char *o[1] = {bad[i][0]};
        err = (td_error){0};
        assert_int_equal(case_load("cases/soilbin_settle.json", o, 1, &c, &err), TD_ERR_INPUT);
        if (!strstr(err.msg, bad[i][1])) fail_msg("%s: message '%s' lacks '%s'", bad[i][0], err.msg, bad[i][1]);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rolling_dashpot_on_a_wall),
        cmocka_unit_test(test_soil_bin_law_keys),
    };
    return cmocka_run_group_tests_name("dem_wall", tests, NULL, NULL);
}

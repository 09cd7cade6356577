/* tests/test_jacobians.c: every Jacobian the implicit integrator uses, against central finite
 * differences of the force it differentiates (issue: "each Jacobian is tested against central
 * finite differences").
 *
 * Elements: the 12x12 derivative of the wrenches on a and b with respect to the two bodies'
 * positions (dx, a world rotation exp([dtheta]x)) and velocities, on seeded random poses away from
 * the assembled one (axes misaligned, anchors apart, pins turned, everything moving). Laws: the
 * derivatives with respect to depth, depth_rate and v_rel, in stick and in slide. Contacts: the
 * chain from the law to the bodies through a world's contact pipeline (points riding on bodies).
 *
 * Tolerance: central differences with step 1e-6 (positions: m or rad) carry O(h^2) truncation
 * (~1e-12 relative for these smooth forces) and roundoff ~1e-16/1e-6; each entry must agree within
 * 1e-6 of the largest entry of its matrix, plus an absolute 1e-9. A wrong term (a missing moment
 * arm, a sign) is off by the order of the largest entry.
 */
#include "test_util.h"

#include <stdlib.h>
#include <string.h>

#include "bushing.h"
#include "element_motor.h"
#include "element_spring.h"
#include "law_hertz.h"
#include "law_linear.h"
#include "law_penalty.h"
#include "mb/body.h"
#include "mb/contact.h"
#include "mb/element.h"
#include "world_builders.h"

static const double FD_STEP = 1e-6;

static td_vec3 rand_vec(td_rng *r, double s)
{
    return v3(td_rng_uniform(r, -s, s), td_rng_uniform(r, -s, s), td_rng_uniform(r, -s, s));
}
static td_quat rand_quat(td_rng *r, double angle)
{
    td_vec3 ax = v3_normalize(rand_vec(r, 1.0));
    return quat_from_axis_angle(ax, td_rng_uniform(r, -angle, angle));
}

/* perturb coordinate j (0..11: x_a, theta_a, x_b, theta_b; velocity: v_a, w_a, v_b, w_b) by s */
static void perturb(td_kin *k2, int j, double s, bool velocity)
{
    td_kin *k = &k2[j / 6];
    int c = j % 6;
    td_vec3 d = v3(c % 3 == 0 ? s : 0.0, c % 3 == 1 ? s : 0.0, c % 3 == 2 ? s : 0.0);
    if (velocity) {
        if (c < 3) k->v = v3_add(k->v, d);
        else k->w = v3_add(k->w, d);
    } else {
        if (c < 3) k->x = v3_add(k->x, d);
        else k->q = quat_integrate(k->q, d, 1.0);
    }
}

static void compare(const double A[12][12], const double B[12][12], const char *what)
{
    double scale = 0.0;
    for (int i = 0; i < 12; ++i)
        for (int j = 0; j < 12; ++j) scale = fmax(scale, fabs(B[i][j]));
    for (int i = 0; i < 12; ++i)
        for (int j = 0; j < 12; ++j) {
            double tol = 1e-6 * scale + 1e-9;
            if (!(fabs(A[i][j] - B[i][j]) <= tol)) {
                print_error("%s[%d][%d]: analytic %.9g, central difference %.9g (scale %.3g)\n", what, i, j, A[i][j],
                            B[i][j], scale);
                fail();
            }
        }
}

static void wrench_vector(const td_wrench *a, const td_wrench *b, double out[12])
{
    const td_vec3 v[4] = {a->force, a->torque, b->force, b->torque};
    for (int k = 0; k < 4; ++k) out[3 * k] = v[k].x, out[3 * k + 1] = v[k].y, out[3 * k + 2] = v[k].z;
}

/* The element's wrenches at kin[0], kin[1] from a copy of e (force may update its state). */
static void element_wrenches(const td_element *e, const td_kin *kin, double t, double dt, double out[12])
{
    td_element copy = *e;
    td_wrench wa = {v3_zero(), v3_zero()}, wb = {v3_zero(), v3_zero()};
    td_elements[e->kind].force(&copy, &kin[0], &kin[1], t, dt, &wa, &wb);
    wrench_vector(&wa, &wb, out);
}

static void check_element(td_element *e, const td_kin *kin, double t, double dt, const char *what)
{
    /* the analytic Jacobian at the state force leaves */
    td_element at = *e;
    td_wrench wa, wb;
    td_elements[e->kind].force(&at, &kin[0], &kin[1], t, dt, &wa, &wb);
    td_pair_jacobian J;
    td_elements[e->kind].jacobian(&at, &kin[0], &kin[1], t, dt, &J);
    td_pair_jacobian F;
    for (int vel = 0; vel < 2; ++vel)
        for (int j = 0; j < 12; ++j) {
            td_kin kp[2] = {kin[0], kin[1]}, km[2] = {kin[0], kin[1]};
            perturb(kp, j, FD_STEP, vel);
            perturb(km, j, -FD_STEP, vel);
            double fp[12], fm[12];
            element_wrenches(e, kp, t, dt, fp);
            element_wrenches(e, km, t, dt, fm);
            for (int i = 0; i < 12; ++i) (vel ? F.D : F.K)[i][j] = (fp[i] - fm[i]) / (2.0 * FD_STEP);
        }
    char name[128];
    snprintf(name, sizeof name, "%s K", what);
    compare((const double(*)[12])J.K, (const double(*)[12])F.K, name);
    snprintf(name, sizeof name, "%s D", what);
    compare((const double(*)[12])J.D, (const double(*)[12])F.D, name);
}

/* Two bodies, an element between them assembled at rest, then moved to a random state. */
static void element_case(int kind, void *params, td_rng *r, double t, const char *what)
{
    td_element e;
    memset(&e, 0, sizeof e);
    e.kind = kind;
    e.a = 0;
    e.b = 1;
    e.params = params;
    e.anchor_a = v3(0.036, 0.01, -0.004);
    e.anchor_b = v3(-0.036, 0.012, 0.003);
    e.axis_a = v3(0, 1, 0);
    td_kin k0[2];
    k0[0].q = rand_quat(r, 0.4);
    k0[0].x = v3(0.1, 0.0, 0.2);
    k0[1].q = k0[0].q;
    k0[1].x = v3_sub(v3_add(k0[0].x, quat_rotate(k0[0].q, e.anchor_a)), quat_rotate(k0[1].q, e.anchor_b));
    k0[0].v = k0[1].v = k0[0].w = k0[1].w = v3_zero();
    td_elements[kind].init(&e, &k0[0], &k0[1]);
    for (int trial = 0; trial < 6; ++trial) {
        td_kin k[2] = {k0[0], k0[1]};
        for (int s = 0; s < 2; ++s) {
            k[s].x = v3_add(k[s].x, rand_vec(r, 2e-3));
            k[s].q = quat_mul(rand_quat(r, trial < 3 ? 0.08 : 0.6), k[s].q);
            k[s].v = rand_vec(r, 0.5);
            k[s].w = rand_vec(r, 3.0);
        }
        check_element(&e, k, t, 1e-4, what);
    }
}

static void test_bushing_jacobian_matches_central_differences(void **state)
{
    (void)state;
    td_rng r = td_rng_seed(11);
    /* unequal radial/axial values so that the turning of the shared axis matters; a free angle
       smaller than the pins' turns so that the band's edges are crossed on both sides */
    td_bushing_params p = {5e6, 2e6, 500.0, 300.0, 10.0, 1.0, 0.05, 1e5, 10.0};
    element_case(element_find("bushing"), &p, &r, 0.0, "bushing");
    td_joint_params j = {1e6, 100.0, 1e4, 1.0, 1e4, 1.0};
    element_case(element_find("revolute"), &j, &r, 0.0, "revolute");
    element_case(element_find("prismatic"), &j, &r, 0.0, "prismatic");
}

static void test_spring_jacobian_matches_central_differences(void **state)
{
    (void)state;
    td_rng r = td_rng_seed(12);
    td_spring_params p = {1e4, 50.0, 1968.6};
    element_case(element_find("spring"), &p, &r, 0.0, "spring");
}

static void test_motor_jacobian_matches_central_differences(void **state)
{
    (void)state;
    td_rng r = td_rng_seed(13);
    td_motor_params p = {1e4, 20.0, 1.0, 0.0, 2.0, 5.31, 0.0};
    element_case(element_find("motor"), &p, &r, 1.5, "motor");
    /* saturated: the torque is constant in the state, only the axis turns with a */
    p.max_torque = 1.0;
    element_case(element_find("motor"), &p, &r, 1.5, "motor (saturated)");
}

/* ---- laws ---------------------------------------------------------------------------------- */

typedef void (*law_fn)(const void *params, const td_contact_input *in, double *history, td_contact_output *out);
typedef void (*jac_fn)(const void *params, const td_contact_input *in, const double *history, td_contact_jacobian *j);

static void check_law(const td_law_info *law, const void *params, const td_contact_input *in0, const double *hist,
                      const char *what)
{
    td_contact_jacobian J;
    law->jacobian_batch(params, 1, in0, hist, &J, TD_HISTORY_MAX);
    /* columns: depth, depth_rate, v_rel x y z */
    double A[12][12], B[12][12];
    memset(A, 0, sizeof A);
    memset(B, 0, sizeof B);
    for (int col = 0; col < 5; ++col) {
        td_vec3 a = col == 0 ? J.dF_ddepth : col == 1 ? J.dF_drate : m3_col(J.dF_dv, col - 2);
        A[0][col] = a.x, A[1][col] = a.y, A[2][col] = a.z;
        double f[2][3];
        for (int sgn = 0; sgn < 2; ++sgn) {
            td_contact_input in = *in0;
            double s = sgn ? -FD_STEP * 1e-2 : FD_STEP * 1e-2;  /* depths are ~1e-5 m: a smaller step */
            if (col == 0) in.depth += s;
            else if (col == 1) in.depth_rate += s;
            else if (col == 2) in.v_rel.x += s;
            else if (col == 3) in.v_rel.y += s;
            else in.v_rel.z += s;
            double h[TD_HISTORY_MAX];
            memcpy(h, hist, sizeof h);
            td_contact_output out = {0};
            law->batch(params, 1, &in, h, &out, TD_HISTORY_MAX);
            f[sgn][0] = out.force.x, f[sgn][1] = out.force.y, f[sgn][2] = out.force.z;
        }
        for (int i = 0; i < 3; ++i) B[i][col] = (f[0][i] - f[1][i]) / (2.0 * FD_STEP * 1e-2);
    }
    compare((const double(*)[12])A, (const double(*)[12])B, what);
}

static td_contact_input law_input(double depth, double rate, td_vec3 v_rel)
{
    td_contact_input in;
    memset(&in, 0, sizeof in);
    in.depth = depth;
    in.depth_rate = rate;
    in.normal = v3_normalize(v3(0.2, -0.1, 1.0));
    in.v_rel = v_rel;
    in.m_eff = 0.6;
    in.r_eff = 0.05;
    in.dt = 1e-4;
    return in;
}

static void test_law_jacobians_match_central_differences(void **state)
{
    (void)state;
    const td_law_info *penalty = &td_laws[law_find("penalty")];
    td_penalty_params pp = {8e6, 1.0, 1e4, 1e-4, 0.2, 0.0, 0.01, 0.02, 1e-3, TD_PENALTY_LIMIT_NONE};
    double none[TD_HISTORY_MAX] = {0};
    /* in the damping ramp, past it; friction in stiction, in the transition, sliding */
    check_law(penalty, &pp, &(td_contact_input){0}, none, "penalty (apart)");
    td_contact_input in = law_input(4e-5, 0.02, v3(0.004, 0.002, -0.01));
    check_law(penalty, &pp, &in, none, "penalty ramp, stiction");
    in = law_input(3e-4, -0.01, v3(0.012, -0.006, 0.01));
    check_law(penalty, &pp, &in, none, "penalty, transition");
    in = law_input(3e-4, 0.05, v3(0.3, 0.1, 0.0));
    check_law(penalty, &pp, &in, none, "penalty, sliding");
    pp.e = 1.5;
    pp.k = 1e9;
    check_law(penalty, &pp, &in, none, "penalty e = 1.5");

    const td_law_info *linear = &td_laws[law_find("linear")];
    td_linear_params lp = {1e6, 2.0 / 7.0, 0.5, 0.0, 20.0, 0.3, 0.0};
    linear_resolve(&lp);
    double hist[TD_HISTORY_MAX] = {1e-6, -2e-6, 3e-7, 0, 0, 0};
    in = law_input(1e-4, 0.01, v3(0.001, -0.002, 0.0005));
    check_law(linear, &lp, &in, hist, "linear, stick");
    in = law_input(1e-4, 0.01, v3(0.3, -0.2, 0.05));
    check_law(linear, &lp, &in, hist, "linear, slide");

    const td_law_info *hertz = &td_laws[law_find("hertz_mindlin")];
    td_material m = {7850.0, 2e11, 0.3};
    for (int cap = 0; cap < 3; ++cap) {
        td_hertz_params hp = {0.5, 0.3, TD_HERTZ_MAPPING_LIGGGHTS, (double)cap, 0, 0, 0};
        hertz_resolve(&hp, &m, &m);
        in = law_input(2e-6, 0.01, v3(0.0001, -0.0002, 0.0));
        check_law(hertz, &hp, &in, hist, "hertz, stick");
        in = law_input(2e-6, 0.01, v3(0.3, -0.2, 0.05));
        check_law(hertz, &hp, &in, hist, "hertz, slide");
    }
}

/* ---- the contact chain --------------------------------------------------------------------- */

/* A box resting tilted on a box, both dynamic, in contact at their corners: the wrenches on
   both from contact_apply_trial against contact_pair_jacobian summed over the points. */
static void contact_loads(td_world *w, const td_kin *k, const double *hist0, const td_vec3 *arm_a,
                          const td_vec3 *arm_b, double out[12])
{
    for (int s = 0; s < 2; ++s) {
        w->state[s].x = k[s].x, w->state[s].q = k[s].q, w->state[s].v = k[s].v, w->state[s].w = k[s].w;
        w->load[s].force = w->load[s].torque = v3_zero();
    }
    contact_apply_trial(w, arm_a, arm_b, hist0, 1e-4, NULL);
    td_wrench a = {w->load[0].force, w->load[0].torque}, b = {w->load[1].force, w->load[1].torque};
    wrench_vector(&a, &b, out);
}

static void contact_chain_case(const char *law_name, const void *params, size_t size)
{
    td_world *w = world_new(1e-4, v3_zero());
    td_material_spec mat;
    memset(&mat, 0, sizeof mat);
    snprintf(mat.name, sizeof mat.name, "steel");
    mat.m.density = 7850.0;
    mat.m.youngs_modulus = 2e11;
    mat.m.poisson = 0.3;
    int steel = world_add_material(w, &mat);
    td_body_id lower = add_body(w, "lower", TD_BODY_DYNAMIC, 2.0, v3(0.01, 0.01, 0.01), v3(0, 0, 0));
    td_body_id upper = add_body(w, "upper", TD_BODY_DYNAMIC, 0.86, v3(1e-3, 1e-3, 1e-3), v3(0, 0, 0.02985));
    w->state[upper.index].q = quat_from_axis_angle(v3_normalize(v3(1, 1, 0)), 0.02);
    td_shape_spec box = td_shape_spec_default(TD_SHAPE_BOX);
    box.u.box.half = v3(0.05, 0.05, 0.015);
    box.material = steel;
    world_add_shape(w, lower, &box);
    world_add_shape(w, upper, &box);
    td_contact_spec cs = {0};
    cs.material_a = cs.material_b = steel;
    cs.law = law_find(law_name);
    cs.params = params;
    (void)size;
    world_add_contact_law(w, &cs);
    w->spec.integrator = TD_INTEGRATOR_EXPLICIT;
    td_error err = {0};
    w->spec.dt = 1e-7;  /* the explicit dt check is not what is tested here */
    assert_int_equal(world_finalize(w, &err), TD_OK);
    int found = collide_find(w->collide, w, &w->found, &w->found_capacity);
    contact_update(w, found);
    assert_true(w->contact_count >= 1);
    int n = w->contact_count;
    td_vec3 *arm_a = calloc((size_t)n, sizeof *arm_a), *arm_b = calloc((size_t)n, sizeof *arm_b);
    double *hist0 = calloc((size_t)n * TD_HISTORY_MAX, sizeof *hist0);
    td_contact_jacobian *cj = calloc((size_t)n, sizeof *cj);
    contact_arms(w, arm_a, arm_b);
    td_rng r = td_rng_seed(21);
    for (int i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) hist0[i * TD_HISTORY_MAX + k] = td_rng_uniform(&r, -2e-7, 2e-7);
    td_kin k0[2] = {body_kin(w, 0), body_kin(w, 1)};
    k0[0].v = v3(0.01, -0.004, 0.002), k0[0].w = v3(0.1, 0.2, -0.3);
    k0[1].v = v3(0.005, 0.008, -0.02), k0[1].w = v3(-0.2, 0.1, 0.05);
    /* the analytic Jacobian at k0 */
    double f0[12];
    contact_loads(w, k0, hist0, arm_a, arm_b, f0);
    contact_apply_trial(w, arm_a, arm_b, hist0, 1e-4, cj);
    td_pair_jacobian J, sum;
    memset(&sum, 0, sizeof sum);
    int active = 0;
    for (int i = 0; i < n; ++i) {
        if (!w->trial_active[i]) continue;
        ++active;
        contact_pair_jacobian(w, i, &cj[i], &J);
        for (int a = 0; a < 12; ++a)
            for (int b = 0; b < 12; ++b) sum.K[a][b] += J.K[a][b], sum.D[a][b] += J.D[a][b];
    }
    assert_true(active >= 1);
    td_pair_jacobian F;
    for (int vel = 0; vel < 2; ++vel)
        for (int j = 0; j < 12; ++j) {
            td_kin kp[2] = {k0[0], k0[1]}, km[2] = {k0[0], k0[1]};
            double step = 1e-8;  /* below the points' depths (~1e-4 m) so none switches */
            perturb(kp, j, step, vel);
            perturb(km, j, -step, vel);
            double fp[12], fm[12];
            contact_loads(w, kp, hist0, arm_a, arm_b, fp);
            contact_loads(w, km, hist0, arm_a, arm_b, fm);
            for (int i = 0; i < 12; ++i) (vel ? F.D : F.K)[i][j] = (fp[i] - fm[i]) / (2.0 * step);
        }
    char name[96];
    snprintf(name, sizeof name, "%s contact K", law_name);
    compare((const double(*)[12])sum.K, (const double(*)[12])F.K, name);
    snprintf(name, sizeof name, "%s contact D", law_name);
    compare((const double(*)[12])sum.D, (const double(*)[12])F.D, name);
    free(arm_a);
    free(arm_b);
    free(hist0);
    free(cj);
    world_destroy(w);
}

static void test_contact_jacobian_chains_law_to_bodies(void **state)
{
    (void)state;
    td_penalty_params pp = {8e6, 1.0, 1e4, 1e-4, 0.2, 0.0, 0.01, 0.02, 1e-3, TD_PENALTY_LIMIT_NONE};
    contact_chain_case("penalty", &pp, sizeof pp);
    td_linear_params lp = {1e6, 2.0 / 7.0, 0.0, 50.0, 20.0, 0.3, 0.0};
    contact_chain_case("linear", &lp, sizeof lp);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bushing_jacobian_matches_central_differences),
        cmocka_unit_test(test_spring_jacobian_matches_central_differences),
        cmocka_unit_test(test_motor_jacobian_matches_central_differences),
        cmocka_unit_test(test_law_jacobians_match_central_differences),
        cmocka_unit_test(test_contact_jacobian_chains_law_to_bodies),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

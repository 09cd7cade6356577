/* tests/test_elements.c: the force elements on hand-posed bodies (SPEC 2.4): bushing stiffness,
 * damping and free angle against their definitions, Newton's third law with torques, joints that
 * free one motion, the tensioner's preload, and the PD motor on a single inertia.
 */
#include "test_util.h"

#include <string.h>

#include "bushing.h"
#include "element_motor.h"
#include "element_spring.h"
#include "mb/element.h"
#include "quat.h"
#include "step.h"

#define TD_PI_TEST_E 3.14159265358979323846

static td_kin kin_at(td_vec3 x, td_quat q)
{
    td_kin k = {x, q, v3_zero(), v3_zero()};
    return k;
}

/* An element of the named kind between bodies 0 and 1, anchors at the origin of each body, pin
   axis z in both frames. */
static td_element element_make(const char *kind, void *params)
{
    td_element e;
    memset(&e, 0, sizeof e);
    e.kind = element_find(kind);
    assert_true(e.kind >= 0);
    e.a = 0;
    e.b = 1;
    e.axis_a = v3(0, 0, 1);
    e.axis_b = v3(0, 0, 1);
    e.params = params;
    return e;
}

static void element_eval(td_element *e, const td_kin *a, const td_kin *b, double t, double dt, td_wrench *on_a,
                         td_wrench *on_b)
{
    td_elements[e->kind].force(e, a, b, t, dt, on_a, on_b);
}

static td_bushing_params weeder_bushing(void)
{
    /* the weeder paper's rotation stiffness 10000 N*m/rad and damping 1000 N*m*s/rad */
    td_bushing_params p = {.k_radial = 2e6, .k_axial = 5e5, .c_radial = 300, .c_axial = 80, .k_rot = 1e4,
                           .c_rot = 1e3, .free_angle = 0.1, .k_bend = 1e5, .c_bend = 10};
    return p;
}

/* Static stiffness: F_b = -(k_rad d_rad + k_ax d_ax), F_a = -F_b, and the axial report. */
static void test_bushing_static_stiffness(void **state)
{
    (void)state;
    td_bushing_params p = weeder_bushing();
    td_element e = element_make("bushing", &p);
    td_kin a = kin_at(v3(0, 0, 0), quat_identity());
    td_kin b = kin_at(v3(0, 0, 0), quat_identity());
    td_elements[e.kind].init(&e, &a, &b);
    td_vec3 d = v3(1e-3, -2e-3, 0.5e-3);
    b.x = d;  /* b's anchor moves with it */
    td_wrench wa, wb;
    element_eval(&e, &a, &b, 0, 1e-4, &wa, &wb);
    assert_close(wb.force.x, -2e6 * 1e-3, 1e-12, 0);
    assert_close(wb.force.y, 2e6 * 2e-3, 1e-12, 0);
    assert_close(wb.force.z, -5e5 * 0.5e-3, 1e-12, 0);
    assert_close(wa.force.x, -wb.force.x, 0, 0);
    assert_close(wa.force.z, -wb.force.z, 0, 0);
    /* tension along the line a -> b: the force on b projected back towards a */
    double len = v3_len(d);
    double tension = (2e6 * (1e-6 + 4e-6) + 5e5 * 0.25e-6) / len;
    assert_close(e.report[0], tension, 1e-12, 0);
    assert_close(e.report[3], len, 1e-12, 0);
    assert_close(e.report[1], 0.0, 0, 0);  /* no pin rotation */
}

/* The tension a bushing reports is the pull along its markers' offset, not along the line
   between the two bodies: two track shoes meeting at 45 degrees on a wheel (pins at +-36 mm from
   their centres, stretched by 0.2 mm across the pin) carry k_rad * 0.2 mm, while the line between
   their centres is 22.5 degrees off (that projection would read 7.6 % low). */
static void test_bushing_tension_along_the_pin_offset(void **state)
{
    (void)state;
    td_bushing_params p = weeder_bushing();
    td_element e = element_make("bushing", &p);
    e.anchor_a = v3(0.036, 0, 0);
    e.anchor_b = v3(-0.036, 0, 0);
    double phi = 0.7853981633974483, delta = 2e-4;  /* 45 degrees */
    td_quat qb = quat_from_axis_angle(v3(0, 0, 1), phi);
    td_kin a = kin_at(v3(-0.036, 0, 0), quat_identity());
    td_kin b = kin_at(v3_add(v3(delta, 0, 0), quat_rotate(qb, v3(0.036, 0, 0))), qb);
    td_elements[e.kind].init(&e, &a, &b);
    td_wrench wa, wb;
    element_eval(&e, &a, &b, 0, 1e-4, &wa, &wb);
    assert_close(e.report[3], delta, 1e-9, 0);
    assert_close(e.report[0], p.k_radial * delta, 1e-9, 0);
    /* compressed by the same amount: the same magnitude, negative */
    b.x = v3_add(v3(-delta, 0, 0), quat_rotate(qb, v3(0.036, 0, 0)));
    element_eval(&e, &a, &b, 0, 1e-4, &wa, &wb);
    assert_close(e.report[0], -p.k_radial * delta, 1e-9, 0);
}

/* Damping: F_b = -(c_rad v_rad + c_ax v_ax) for b's anchor moving at v relative to a's. */
static void test_bushing_damping(void **state)
{
    (void)state;
    td_bushing_params p = weeder_bushing();
    td_element e = element_make("bushing", &p);
    td_kin a = kin_at(v3(0, 0, 0), quat_identity()), b = a;
    td_elements[e.kind].init(&e, &a, &b);
    b.v = v3(0.1, 0.0, -0.2);
    a.v = v3(0.0, 0.05, 0.0);
    td_wrench wa, wb;
    element_eval(&e, &a, &b, 0, 1e-4, &wa, &wb);
    assert_close(wb.force.x, -300 * 0.1, 1e-12, 0);
    assert_close(wb.force.y, -300 * -0.05, 1e-12, 0);
    assert_close(wb.force.z, -80 * -0.2, 1e-12, 0);
    /* pin damping acts outside the free band only: rotate past it, spin about the pin */
    b.v = a.v = v3_zero();
    b.q = quat_from_axis_angle(v3(0, 0, 1), 0.3);
    b.w = v3(0, 0, 2.0);
    element_eval(&e, &a, &b, 0, 1e-4, &wa, &wb);
    assert_close(wb.torque.z, -1e4 * (0.3 - 0.1) - 1e3 * 2.0, 1e-12, 0);
    assert_close(wa.torque.z, -wb.torque.z, 1e-12, 0);
}

/* Pin torque -k_rot (theta -+ free) outside the band, zero within it, on both sides. */
static void test_bushing_free_angle_band(void **state)
{
    (void)state;
    td_bushing_params p = weeder_bushing();
    p.c_rot = 0.0;
    td_element e = element_make("bushing", &p);
    td_kin a = kin_at(v3(0, 0, 0), quat_identity()), b = a;
    td_elements[e.kind].init(&e, &a, &b);
    td_wrench wa, wb;
    for (double th = -0.5; th <= 0.5 + 1e-12; th += 0.01) {
        b.q = quat_from_axis_angle(v3(0, 0, 1), th);
        element_eval(&e, &a, &b, 0, 1e-4, &wa, &wb);
        double expect = th > 0.1 ? -1e4 * (th - 0.1) : (th < -0.1 ? -1e4 * (th + 0.1) : 0.0);
        assert_close(e.report[2], th, 0, 1e-12);
        assert_close(e.report[1], expect, 0, 1e-8);
        assert_close(wb.torque.z, expect, 0, 1e-8);
        assert_close(wb.torque.x, 0.0, 0, 1e-8);
    }
    /* the angle is measured from the assembled one, not from aligned frames */
    td_kin b0 = kin_at(v3(0, 0, 0), quat_from_axis_angle(v3(0, 0, 1), 1.0));
    td_elements[e.kind].init(&e, &a, &b0);
    b0.q = quat_from_axis_angle(v3(0, 0, 1), 1.05);
    element_eval(&e, &a, &b0, 0, 1e-4, &wa, &wb);
    assert_close(e.report[2], 0.05, 0, 1e-12);
    assert_close(wb.torque.z, 0.0, 0, 1e-9);
}

/* Bending: b's pin axis tilted by phi about x gives -k_bend phi about x (no pin torque). */
static void test_bushing_bending(void **state)
{
    (void)state;
    td_bushing_params p = weeder_bushing();
    p.c_bend = 0.0;
    td_element e = element_make("bushing", &p);
    td_kin a = kin_at(v3(0, 0, 0), quat_identity()), b = a;
    td_elements[e.kind].init(&e, &a, &b);
    td_wrench wa, wb;
    double phi = 0.02;
    b.q = quat_from_axis_angle(v3(1, 0, 0), phi);
    element_eval(&e, &a, &b, 0, 1e-4, &wa, &wb);
    assert_close(wb.torque.x, -1e5 * phi, 1e-12, 0);
    assert_close(wb.torque.y, 0.0, 0, 1e-9);
    assert_close(e.report[1], 0.0, 0, 1e-9);
    /* a track pin's bending (~1e-4 rad) takes the series of atan(x)/x instead of atan2: the same
       torque to rounding, either side of the switch at x = 1e-3 */
    const double small[5] = {1e-7, 1e-4, 9.99e-4, 1.001e-3, 5e-3};
    for (int i = 0; i < 5; ++i) {
        b.q = quat_from_axis_angle(v3(1, 0, 0), small[i]);
        element_eval(&e, &a, &b, 0, 1e-4, &wa, &wb);
        assert_close(wb.torque.x, -1e5 * small[i], 1e-13, 0);
    }
}

/* The pin angle is unwrapped over whole turns from one call to the next, by increments of a few
   milliradians (the series of bushing_pin_angle) as well as by large ones (its atan2), in both
   directions; the free band and the torque follow it. */
static void test_bushing_pin_angle_unwraps_over_turns(void **state)
{
    (void)state;
    td_bushing_params p = weeder_bushing();
    p.c_rot = 0.0;
    td_element e = element_make("bushing", &p);
    td_kin a = kin_at(v3(0, 0, 0), quat_from_axis_angle(v3(0.3, 0.2, 1), 0.4)), b = a;
    td_elements[e.kind].init(&e, &a, &b);
    td_wrench wa, wb;
    const double steps[4] = {1e-3, 0.4, 9e-3, 1.3};
    double th = 0.0;
    int calls = 0;
    for (int dir = 1; dir >= -1; dir -= 2)
        for (int k = 0; k < 2000; ++k) {
            th += dir * steps[k % 4];
            /* b turned by th about the pin axis as a sees it */
            b.q = quat_mul(a.q, quat_from_axis_angle(v3(0, 0, 1), th));
            element_eval(&e, &a, &b, 0, 1e-4, &wa, &wb);
            assert_close(e.report[2], th, 0, 1e-9);
            double band = th > 0.1 ? th - 0.1 : (th < -0.1 ? th + 0.1 : 0.0);
            assert_close(e.report[1], -1e4 * band, 0, 1e-5);
            ++calls;
        }
    assert_int_equal(calls, 4000);
    assert_true(fabs(th) < 1e-9);  /* back where it started, after ~136 turns each way */
}

/* Equal and opposite wrenches: the forces sum to zero and so do the torques about the origin,
   for random poses, velocities and anchors apart from each other. */
static void test_elements_newton_third_law(void **state)
{
    (void)state;
    td_rng r = td_rng_seed(11);
    td_bushing_params bp = weeder_bushing();
    td_spring_params sp = {.k = 3e4, .c = 50, .preload = 800};
    td_motor_params mp = {.k_p = 1e3, .k_d = 20, .t0 = 0, .w0 = 0, .t1 = 1, .w1 = 5};
    const char *kinds[] = {"bushing", "revolute", "prismatic", "spring", "motor"};
    td_joint_params jp = {.k = 1e6, .c = 1e2, .k_rot = 1e4, .c_rot = 1.0, .k_bend = 1e4, .c_bend = 1.0};
    void *params[] = {&bp, &jp, &jp, &sp, &mp};
    for (int kind = 0; kind < 5; ++kind) {
        for (int i = 0; i < 200; ++i) {
            td_element e = element_make(kinds[kind], params[kind]);
            e.anchor_a = v3(td_rng_uniform(&r, -0.1, 0.1), td_rng_uniform(&r, -0.1, 0.1), 0.02);
            e.anchor_b = v3(td_rng_uniform(&r, -0.1, 0.1), td_rng_uniform(&r, -0.1, 0.1), -0.02);
            td_kin a = kin_at(v3(td_rng_uniform(&r, -1, 1), td_rng_uniform(&r, -1, 1), td_rng_uniform(&r, -1, 1)),
                              quat_normalize(quat(1, td_rng_uniform(&r, -1, 1), td_rng_uniform(&r, -1, 1), 0.3)));
            td_kin b = kin_at(v3(td_rng_uniform(&r, -1, 1), td_rng_uniform(&r, -1, 1), td_rng_uniform(&r, -1, 1)),
                              quat_normalize(quat(1, 0.2, td_rng_uniform(&r, -1, 1), td_rng_uniform(&r, -1, 1))));
            td_elements[e.kind].init(&e, &a, &b);
            /* move and spin both a little after assembly */
            b.x = v3_add(b.x, v3(0.003, -0.002, 0.001));
            b.q = quat_normalize(quat_mul(quat_from_axis_angle(v3(0.3, 0.5, 0.8), 0.2), b.q));
            a.v = v3(td_rng_uniform(&r, -1, 1), 0.1, 0.2);
            b.v = v3(0.1, td_rng_uniform(&r, -1, 1), -0.3);
            a.w = v3(td_rng_uniform(&r, -3, 3), 1.0, 0.5);
            b.w = v3(-0.5, td_rng_uniform(&r, -3, 3), 2.0);
            td_wrench wa, wb;
            element_eval(&e, &a, &b, 0.3, 1e-4, &wa, &wb);
            td_vec3 f = v3_add(wa.force, wb.force);
            td_vec3 t = v3_add(v3_add(wa.torque, v3_cross(a.x, wa.force)), v3_add(wb.torque, v3_cross(b.x, wb.force)));
            double scale = v3_len(wb.force) * 3.0 + v3_len(wb.torque) + 1.0;
            assert_close(v3_len(f), 0.0, 0, 1e-12 * scale);
            assert_close(v3_len(t), 0.0, 0, 1e-12 * scale);
        }
    }
}

/* The bushing's lanes (kernels/bushing_batch.c, force_lanes) against its force one by one: the same
   bits in every output (wrenches, pin angle state, report), over 203 elements (not a multiple of
   the 8 lanes), some to the ground, a third with small motions (the series path), a third turned
   0.3 rad about the pin (the pin angle's atan2) and a third bent 0.01 rad across it (the bending's
   atan2): the lanes must hand those to the scalar path, whose results their series would miss. */
static void test_bushing_lanes_match_one_by_one(void **state)
{
    (void)state;
    enum { N = 203 };
    td_rng r = td_rng_seed(29);
    td_bushing_params bp = weeder_bushing();
    int kind = element_find("bushing");
    assert_non_null(td_elements[kind].force_lanes);
    static td_element one[N], lanes[N];
    td_element *es[N];
    td_kin ka[N], kb[N];
    td_wrench wa1[N], wb1[N], wa2[N], wb2[N];
    td_wrench *pa[N], *pb[N];
    for (int i = 0; i < N; ++i) {
        td_element e = element_make("bushing", &bp);
        e.anchor_a = v3(td_rng_uniform(&r, -0.1, 0.1), td_rng_uniform(&r, -0.1, 0.1), 0.02);
        e.anchor_b = v3(td_rng_uniform(&r, -0.1, 0.1), td_rng_uniform(&r, -0.1, 0.1), -0.02);
        td_kin a = kin_at(v3(td_rng_uniform(&r, -1, 1), td_rng_uniform(&r, -1, 1), td_rng_uniform(&r, -1, 1)),
                          quat_normalize(quat(1, td_rng_uniform(&r, -1, 1), td_rng_uniform(&r, -1, 1), 0.3)));
        /* b's pin axis along a's (a track's links), turned about it at random */
        td_kin b = kin_at(v3(td_rng_uniform(&r, -1, 1), td_rng_uniform(&r, -1, 1), td_rng_uniform(&r, -1, 1)),
                          quat_mul(a.q, quat_from_axis_angle(v3(0, 0, 1), td_rng_uniform(&r, -3, 3))));
        if (i % 7 == 3) e.b = -1, b = kin_at(v3_zero(), quat_identity()), e.axis_b = quat_rotate(a.q, e.axis_a);
        td_elements[kind].init(&e, &a, &b);
        td_vec3 pin = quat_rotate(a.q, e.axis_a);
        int how = i % 3;
        double turn = how == 1 ? 0.3 : td_rng_uniform(&r, -2e-3, 2e-3);
        td_quat dq = quat_from_axis_angle(pin, turn);
        if (how == 2) dq = quat_mul(quat_from_axis_angle(v3_normalize(v3_cross(pin, v3(0.3, -0.5, 0.7))), 0.01), dq);
        if (e.b >= 0) {
            b.q = quat_normalize(quat_mul(dq, b.q));
            b.x = v3_add(b.x, v3(td_rng_uniform(&r, -1e-3, 1e-3), 2e-4, -3e-4));
            b.v = v3(0.1, td_rng_uniform(&r, -1, 1), -0.3);
            b.w = v3(-0.5, td_rng_uniform(&r, -3, 3), 2.0);
        } else {
            a.q = quat_normalize(quat_mul(quat_conj(dq), a.q));
        }
        a.v = v3(td_rng_uniform(&r, -1, 1), 0.1, 0.2);
        a.w = v3(td_rng_uniform(&r, -3, 3), 1.0, 0.5);
        one[i] = e, lanes[i] = e;
        es[i] = &lanes[i], ka[i] = a, kb[i] = b, pa[i] = &wa2[i], pb[i] = &wb2[i];
        element_eval(&one[i], &a, &b, 0.3, 1e-4, &wa1[i], &wb1[i]);
    }
    td_elements[kind].force_lanes(es, ka, kb, N, pa, pb);
    for (int i = 0; i < N; ++i) {
        assert_memory_equal(&wa1[i], &wa2[i], sizeof wa1[i]);
        assert_memory_equal(&wb1[i], &wb2[i], sizeof wb1[i]);
        assert_memory_equal(one[i].state, lanes[i].state, sizeof one[i].state);
        assert_memory_equal(one[i].report, lanes[i].report, sizeof one[i].report);
    }
    /* each third is what it should be: the series' reach (pin angle within 2e-3 rad), past it
       (0.3 rad: the scalar took atan2), bent */
    assert_true(fabs(one[0].report[2]) < 2e-3 && fabs(one[1].report[2]) > 0.25);
}

/* A revolute frees the turn about its axis; a prismatic the slide along it. */
static void test_joints_free_their_motion(void **state)
{
    (void)state;
    td_joint_params jp = {.k = 1e6, .c = 0.0, .k_rot = 1e4, .c_rot = 0.0, .k_bend = 1e4, .c_bend = 0.0};
    td_kin a = kin_at(v3(0, 0, 0), quat_identity()), b = a;
    td_wrench wa, wb;

    td_element rev = element_make("revolute", &jp);
    td_elements[rev.kind].init(&rev, &a, &b);
    for (double th = 0.0; th < 7.0; th += 0.25) {  /* more than a full turn, angle unwrapped */
        b.q = quat_from_axis_angle(v3(0, 0, 1), th);
        element_eval(&rev, &a, &b, 0, 1e-4, &wa, &wb);
        assert_close(v3_len(wb.torque), 0.0, 0, 1e-9);
        assert_close(rev.report[2], th, 1e-12, 1e-12);
    }
    b.q = quat_identity();
    b.x = v3(0, 0, 1e-3);  /* a revolute holds along the axis too */
    element_eval(&rev, &a, &b, 0, 1e-4, &wa, &wb);
    assert_close(wb.force.z, -1e6 * 1e-3, 1e-12, 0);

    td_element pri = element_make("prismatic", &jp);
    b = a;
    td_elements[pri.kind].init(&pri, &a, &b);
    b.x = v3(0, 0, 0.3);
    element_eval(&pri, &a, &b, 0, 1e-4, &wa, &wb);
    assert_close(v3_len(wb.force), 0.0, 0, 1e-9);
    b.x = v3(2e-3, 0, 0.3);
    b.q = quat_from_axis_angle(v3(0, 0, 1), 0.01);
    element_eval(&pri, &a, &b, 0, 1e-4, &wa, &wb);
    assert_close(wb.force.x, -1e6 * 2e-3, 1e-12, 0);
    assert_close(wb.torque.z, -1e4 * 0.01, 1e-9, 0);  /* the twist is held */
}

/* The tensioner pushes with its preload at assembly, and k and c act on the change. */
static void test_spring_preload(void **state)
{
    (void)state;
    td_spring_params p = {.k = 2e4, .c = 150, .preload = 1200};
    td_element e = element_make("spring", &p);
    e.axis_a = v3(1, 0, 0);
    e.anchor_b = v3(0, 0, 0);
    td_kin a = kin_at(v3(0, 0, 0), quat_identity()), b = kin_at(v3(0.4, 0.0, 0.0), quat_identity());
    td_elements[e.kind].init(&e, &a, &b);
    td_wrench wa, wb;
    element_eval(&e, &a, &b, 0, 1e-4, &wa, &wb);
    assert_close(wb.force.x, 1200, 1e-14, 0);
    assert_close(wa.force.x, -1200, 1e-14, 0);
    assert_close(e.report[0], 1200, 1e-14, 0);
    b.x = v3(0.41, 0.005, 0.0);  /* moved 10 mm out (the cross motion is the slide's business) */
    b.v = v3(-0.2, 0.0, 0.0);
    element_eval(&e, &a, &b, 0, 1e-4, &wa, &wb);
    assert_close(wb.force.x, 1200 - 2e4 * 0.01 + 150 * 0.2, 1e-12, 0);
    assert_close(wb.force.y, 0.0, 0, 0);
    assert_close(e.report[1], 0.01, 1e-12, 0);
}

/* Motor: the torque on b has the sign of the speed error, a gets the opposite; on one inertia
   (symplectic Euler in the test) the speed follows the STEP ramp and settles to w1. Under a
   constant load it keeps w1 and lags by M_load / k_p: the closed form of the PD steady state. */
static void test_motor_pd_on_inertia(void **state)
{
    (void)state;
    const double I = 0.05, w1 = 2.0 * TD_PI_TEST_E;
    td_motor_params p = {.k_p = 500.0, .k_d = 10.0, .t0 = 0.0, .w0 = 0.0, .t1 = 0.5, .w1 = w1};
    td_element e = element_make("motor", &p);
    td_kin a = kin_at(v3(0, 0, 0), quat_identity()), b = a;
    e.a = -1;  /* relative to the ground */
    td_elements[e.kind].init(&e, &a, &b);
    td_wrench wa, wb;
    element_eval(&e, &a, &b, 0.25, 1e-4, &wa, &wb);
    assert_true(wb.torque.z > 0.0);
    assert_close(wa.torque.z, -wb.torque.z, 0, 0);
    assert_close(e.report[2], td_step(0.25, 0, 0, 0.5, w1), 1e-14, 0);

    td_elements[e.kind].init(&e, &a, &b);
    double dt = 1e-4, w = 0.0, load = -20.0, t = 0.0;
    for (int i = 0; i < 40000; ++i, t += dt) {
        b.w = v3(0, 0, w);
        element_eval(&e, &a, &b, t, dt, &wa, &wb);
        double m_load = t > 2.0 ? load : 0.0;
        w += dt * (wb.torque.z + m_load) / I;
        if (t > 1.9 && t < 2.0) assert_close(w, w1, 1e-3, 0);
    }
    assert_close(w, w1, 1e-3, 0);
    assert_close(e.report[0], -load, 1e-3, 0);   /* M_D balances the load */
    assert_close(e.state[0], -load / p.k_p, 1e-3, 0);  /* the lag of the P term */
    /* critical time: sqrt(I/k_p) or I/k_d, the smaller */
    assert_close(td_elements[e.kind].critical_time(&e, 1.0, I), fmin(sqrt(I / 500.0), I / 10.0), 1e-14, 0);
}

static void test_element_registry_and_critical_times(void **state)
{
    (void)state;
    const char *names[] = {"bushing", "revolute", "prismatic", "spring", "motor"};
    for (int i = 0; i < 5; ++i) {
        int id = element_find(names[i]);
        assert_true(id >= 0);
        const td_element_info *info = &td_elements[id];
        assert_non_null(info->init);
        assert_non_null(info->force);
        assert_non_null(info->critical_time);
        assert_non_null(info->report[0]);
        assert_non_null(info->report_unit[0]);
        for (int j = 0; j < info->desc_count; ++j) assert_true(info->desc[j].offset + sizeof(double) <= info->params_size);
    }
    assert_int_equal(element_find("none"), -1);
    /* the weeder values are written in the bushing's own units */
    const td_element_info *bu = &td_elements[element_find("bushing")];
    int found = 0;
    for (int j = 0; j < bu->desc_count; ++j) {
        if (strcmp(bu->desc[j].name, "rotation_stiffness") == 0) found += bu->desc[j].quantity == TD_Q_ROT_STIFFNESS;
        if (strcmp(bu->desc[j].name, "rotation_damping") == 0) found += bu->desc[j].quantity == TD_Q_ROT_DAMPING;
    }
    assert_int_equal(found, 2);
    assert_string_equal(bu->report[0], "axial_force");
    assert_string_equal(bu->report[1], "pin_torque");

    td_bushing_params p = weeder_bushing();
    td_element e = element_make("bushing", &p);
    double m = 3.0, I = 0.02;
    double expect = fmin(fmin(sqrt(m / 2e6), m / 300), fmin(sqrt(m / 5e5), m / 80));
    expect = fmin(expect, fmin(fmin(sqrt(I / 1e4), I / 1e3), fmin(sqrt(I / 1e5), I / 10)));
    assert_close(bu->critical_time(&e, m, I), expect, 1e-14, 0);
    td_spring_params sp = {.k = 2e4, .c = 0, .preload = 10};
    td_element s = element_make("spring", &sp);
    assert_close(td_elements[s.kind].critical_time(&s, 4.0, 1.0), sqrt(4.0 / 2e4), 1e-14, 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bushing_static_stiffness),
        cmocka_unit_test(test_bushing_tension_along_the_pin_offset),
        cmocka_unit_test(test_bushing_damping),
        cmocka_unit_test(test_bushing_free_angle_band),
        cmocka_unit_test(test_bushing_bending),
        cmocka_unit_test(test_bushing_pin_angle_unwraps_over_turns),
        cmocka_unit_test(test_elements_newton_third_law),
        cmocka_unit_test(test_bushing_lanes_match_one_by_one),
        cmocka_unit_test(test_joints_free_their_motion),
        cmocka_unit_test(test_spring_preload),
        cmocka_unit_test(test_motor_pd_on_inertia),
        cmocka_unit_test(test_element_registry_and_critical_times),
    };
    return cmocka_run_group_tests_name("elements", tests, NULL, NULL);
}

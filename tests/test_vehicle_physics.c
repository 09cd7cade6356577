/* tests/test_vehicle_physics.c: the tracked-vehicle physics of issue 4 section 8, each against a
 * closed form or a statics balance, through the whole engine (builder, collide, penalty contacts,
 * bushings, joints, tensioner, motor):
 *
 *  1. a track pre-tensioned at rest carries the tension it was built with (two-wheel track: uniform
 *     F_t; weeder track: the tensioner's statics and the moment balance about each free wheel),
 *     and does not drift;
 *  2. a tracked vehicle at rest on the floor carries m g through its wheels;
 *  3. driven at constant sprocket speed it runs at omega r_pitch within the slip the regularised
 *     friction allows;
 *  4. a roller pressed over an exciter cylinder gives the penalty law's force, k d + c d';
 *  5. the builder refuses impossible geometry with a message naming the field and what was
 *     expected.
 *
 * Sizes: the physics here does not need the 30-shoe, two-track weeder everywhere. The two-wheel
 * track (14 shoes) is the smallest belt that has both a sprocket and an idler with full wraps, so it
 * has every force element and contact kind of the weeder track; the vehicle tests use one track of
 * the weeder case under the planar lock (TD_PLANAR_XZ), which is the paper's own 2-D reading of the
 * machine and halves the bodies. The full weeder left track is run once, at rest, because its
 * road rollers are where the polygon effect shows.
 *
 * Tension of a bushing: the bushings are zero-length springs between a shoe's front pin marker and
 * the next shoe's back marker, so at rest (no damping force) the force they carry is k |offset|
 * (element report[3] is |offset|), whatever the direction the two shoes meet at.
 */
#include "test_util.h"

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "bushing.h"
#include "io/case.h"
#include "law_penalty.h"
#include "mb/element.h"
#include "mb/vehicle.h"
#include "mb/world.h"
#include "mb/world_internal.h"
#include "terrain/terrain.h"

#define WEEDER "cases/weeder_exciter_g5.json"

/* ---- helpers ------------------------------------------------------------------------------------ */

static void load_case(const char *path, const char *const *over, int n, td_case *c)
{
    td_error err = {0};
    td_status st = case_load(path, over, n, c, &err);
    if (st != TD_OK) print_error("%s\n", err.msg);
    assert_int_equal(st, TD_OK);
}

/* A world with the case's materials and contact laws (in the case's order, so its indices hold). */
static td_world *case_world(const td_case *c, double dt, td_vec3 gravity, td_planar planar)
{
    td_world_spec ws = td_world_spec_default();
    ws.dt = dt;
    ws.gravity = gravity;
    ws.planar = planar;
    td_world *w = world_create(&ws);
    for (int i = 0; i < c->material_count; ++i) world_add_material(w, &c->materials[i]);
    for (int i = 0; i < c->contact_count; ++i) world_add_contact_law(w, &c->contacts[i]);
    return w;
}

static void finalize(td_world *w)
{
    td_error err = {0};
    td_status st = world_finalize(w, &err);
    if (st != TD_OK) print_error("%s\n", err.msg);
    assert_int_equal(st, TD_OK);
}

static void run_until(td_world *w, double t)
{
    td_error err = {0};
    while (world_time(w) < t - 0.5 * world_dt(w)) {
        td_status st = world_step(w, &err);
        if (st != TD_OK) print_error("t = %g s: %s\n", world_time(w), err.msg);
        assert_int_equal(st, TD_OK);
    }
}

static double bushing_tension(const td_world *w, const td_track_ids *ids, int k, double stiffness)
{
    return stiffness * w->elements[ids->bushing[k].index].report[3];
}

static double mean_tension(const td_world *w, const td_track_ids *ids, double stiffness)
{
    double s = 0.0;
    for (int k = 0; k < ids->shoe_count; ++k) s += bushing_tension(w, ids, k, stiffness);
    return s / ids->shoe_count;
}

/* ---- 1. tension at rest ------------------------------------------------------------------------- */

/* Two wheels of one pitch radius R, 8 teeth: R is where a shoe chord p and a bushing chord g
   (stretch F_t / k) turn by pi/4 together, 2 asin(p/2R) + 2 asin(g/2R) = pi/4, so that 4 shoes
   span each half turn; with q shoes on each straight the belt closes with the centres q (p + g)
   apart. The weeder's shoe, bushing, sprocket bars and tensioner. */
static td_track_spec two_wheel_track(const td_case *weeder, int q)
{
    td_track_spec s = weeder->vehicle->tracks[0];
    double p = s.shoe.pitch, g = s.pretension / s.bushing.stiffness;
    double lo = 0.5 * p, hi = 10.0 * p;
    for (int it = 0; it < 200; ++it) {
        double R = 0.5 * (lo + hi);
        if (2 * asin(p / (2 * R)) + 2 * asin(g / (2 * R)) > TD_PI / 4) lo = R; else hi = R;
    }
    double R = 0.5 * (lo + hi);
    double r = sqrt(R * R - 0.25 * p * p) - s.shoe.pin_depth;
    s.shoe.count = 8 + 2 * q;
    s.wheel_count = 2;
    s.wheels[0] = weeder->vehicle->tracks[0].wheels[0];  /* sprocket */
    s.wheels[1] = weeder->vehicle->tracks[0].wheels[1];  /* idler */
    s.wheels[0].x = 0.0;
    s.wheels[0].z = 0.15;
    s.wheels[0].radius = r;
    s.wheels[1].x = -0.9 * q * (p + g);
    s.wheels[1].z = 0.15;
    s.wheels[1].radius = r;
    s.tensioner.travel_min = 0.0;
    s.tensioner.travel_max = 0.2 * q * (p + g);
    /* the frame is fixed and the sprocket held at zero speed by its motor */
    s.drive.t0 = s.drive.t1 = 0.0;
    s.drive.w0 = s.drive.w1 = 0.0;
    return s;
}

/* The two-wheel belt, frame fixed, no gravity. Built at F_t in every bushing (the layout lays the
   bushing gaps as chords of F_t / k, on the wheels too), and in equilibrium as built but for two
   compliances: the axles' holding springs (1e7 N/m, track_build.c) give by 2 F_t / 1e7 = 0.2 mm
   each under the belt's pull of 2 F_t, which brings the wheels 0.4 mm closer and shortens the path
   by 0.8 mm; and the rims' contact depth (a shoe on a wheel is pressed on with 2 F_t sin(pi/8) =
   765 N, 0.1 mm at 8000 N/mm even on a single point: the path around both wheels shrinks by at
   most 2 pi x 0.1 mm = 0.6 mm). The idler takes up half of that, at most 0.7 mm, which costs the
   1e4 N/m spring at most 7 N of its 2 F_t = 2000 N (0.35 %). So every bushing must carry F_t
   within the 2 % of the issue, the spring 2 F_t within 0.5 %, and nothing may drift by more than
   that settle. Both strands leave the two wheels symmetrically, so no moment arm differs between
   them (compare the weeder track below). */
static void test_two_wheel_track_at_rest_carries_uniform_pretension(void **state)
{
    (void)state;
    td_case c;
    load_case(WEEDER, NULL, 0, &c);
    td_track_spec s = two_wheel_track(&c, 3);
    td_world *w = case_world(&c, c.world.dt, v3_zero(), TD_PLANAR_NONE);
    td_track_ids ids;
    td_error err = {0};
    td_status st = track_build(w, &s, pose_identity(), td_body_null(), v3_zero(), &ids, &err);
    if (st != TD_OK) print_error("%s\n", err.msg);
    assert_int_equal(st, TD_OK);
    finalize(w);
    double Ft = s.pretension, k = s.bushing.stiffness;
    /* the two parallel strands: the spring holds exactly 2 F_t at the build */
    assert_close(ids.layout.preload, 2 * Ft, 1e-9, 0);
    run_until(w, 0.25);
    double mean_early = mean_tension(w, &ids, k);
    run_until(w, 0.5);
    double lo = INFINITY, hi = -INFINITY;
    for (int b = 0; b < ids.shoe_count; ++b) {
        double T = bushing_tension(w, &ids, b, k);
        lo = fmin(lo, T);
        hi = fmax(hi, T);
        assert_close(T, Ft, 0.02, 0);
    }
    double spring = w->elements[ids.spring.index].report[0];
    print_message("two-wheel track at rest, t = 0.5 s: bushings %.1f .. %.1f N (F_t %.0f N), spring %.1f N "
                  "(preload %.1f N)\n", lo, hi, Ft, spring, ids.layout.preload);
    assert_close(spring, 2 * Ft, 0.005, 0);
    /* no drift: the mean between 0.25 s and 0.5 s moves by less than the settle's bound (0.35 %) */
    assert_close(mean_tension(w, &ids, k), mean_early, 0.0035, 0);
    track_ids_free(&ids);
    world_destroy(w);
    case_free(&c);
}

/* Which wheel (index into ids->wheel) a shoe touches, or -1 (none, or more than one). */
static int shoe_wheel(const td_world *w, const td_track_ids *ids, int wheel_count, int shoe)
{
    int found = -1;
    for (int i = 0; i < w->contact_count; ++i) {
        int a = w->shapes[w->contacts[i].geo.shape_a].body, b = w->shapes[w->contacts[i].geo.shape_b].body;
        if (w->contacts[i].out.normal <= 0.0) continue;
        int other = a == ids->shoe[shoe].index ? b : b == ids->shoe[shoe].index ? a : -1;
        for (int j = 0; j < wheel_count && other >= 0; ++j)
            if (ids->wheel[j].index == other) {
                if (found >= 0 && found != j) return -1;
                found = j;
            }
    }
    return found;
}

/* Moment about the axle of wheel j of bushing b's force on the shoe after it (y component). */
static double bushing_moment(const td_world *w, const td_track_ids *ids, int b, int j)
{
    const td_element *e = &w->elements[ids->bushing[b].index];
    td_vec3 pa = v3_add(w->state[e->a].x, quat_rotate(w->state[e->a].q, e->anchor_a));
    td_vec3 pb = v3_add(w->state[e->b].x, quat_rotate(w->state[e->b].q, e->anchor_b));
    /* a zero-length spring at rest: the force on b is -k (pb - pa), through the markers' middle */
    const td_bushing_params *p = e->params;
    td_vec3 f = v3_scale(v3_sub(pb, pa), -p->k_radial);
    td_vec3 r = v3_sub(v3_scale(v3_add(pa, pb), 0.5), w->state[ids->wheel[j].index].x);
    return v3_cross(r, f).y;
}

/* The weeder's left track as the case builds it, frame fixed, no gravity, the sprocket free (drive
   gains 0). Expected, from statics of the belt at rest with friction at rest zero (the
   regularised law has no stiction force at zero slip):
   - the idler: the spring's force F_s = P0 - k_t x (P0 the layout's preload, x the travel the
     belt's settle takes) balances T times the geometric pull factor g = P0 / F_t of the two
     strands, so the mean tension is F_s / g;
   - each free wheel: the belt around it is pushed only radially, so the moment about its axle of
     the bushing force that enters equals that of the bushing force that leaves. The tension is not
     uniform but T a is: the strand's arm a about the axle lies between r + pin_depth (a shoe chord
     in line with the strand) and R (a pin there), depending on where the chain's polygon falls,
     up to 8 % apart on the sprocket (r + pin_depth = 87.2 mm, R = 94.3 mm);
   - the settle: the belt is laid on the circles R through the pins, so on the road rollers, whose
     wraps (0.25 rad) are too short to carry a pin, it starts R - r - pin_depth = 8 mm clear and
     cuts in by that much at two corners of 0.25 rad: the path shortens by 2 x 2 x 8 mm x sin(0.13)
     = 4.2 mm, the idler takes up about half of it, and the 1e4 N/m spring loses k_t x, about 1 %
     of P0: assert x <= 3 mm. */
static void test_weeder_track_at_rest_balances_tensioner_and_wheels(void **state)
{
    (void)state;
    const char *over[2] = {"vehicle.tracks[0].drive.stiffness=0", "vehicle.tracks[0].drive.damping=0"};
    td_case c;
    load_case(WEEDER, over, 2, &c);
    td_track_spec s = c.vehicle->tracks[0];
    td_world *w = case_world(&c, c.world.dt, v3_zero(), TD_PLANAR_NONE);
    td_track_ids ids;
    td_error err = {0};
    assert_int_equal(track_build(w, &s, pose_identity(), td_body_null(), v3_zero(), &ids, &err), TD_OK);
    finalize(w);
    double Ft = s.pretension, k = s.bushing.stiffness, P0 = ids.layout.preload;
    /* at the build: every bushing at F_t exactly (the gaps are chords of F_t / k) */
    world_evaluate_loads(w);
    for (int b = 0; b < ids.shoe_count; ++b) assert_close(bushing_tension(w, &ids, b, k), Ft, 1e-4, 0);
    run_until(w, 0.3);
    double mean_early = mean_tension(w, &ids, k);
    run_until(w, 0.5);
    const td_element *spring = &w->elements[ids.spring.index];
    double Fs = spring->report[0], x = spring->report[1];
    double g = P0 / Ft, mean = mean_tension(w, &ids, k);
    double lo = INFINITY, hi = -INFINITY;
    for (int b = 0; b < ids.shoe_count; ++b) {
        lo = fmin(lo, bushing_tension(w, &ids, b, k));
        hi = fmax(hi, bushing_tension(w, &ids, b, k));
    }
    print_message("weeder track at rest, t = 0.5 s: bushings %.1f .. %.1f N, mean %.1f N; spring %.1f N after "
                  "%.2f mm of travel (preload %.1f N): F_s / g = %.1f N\n", lo, hi, mean, Fs, x * 1e3, P0, Fs / g);
    assert_close(mean, Fs / g, 0.02, 0);
    assert_true(fabs(x) <= 3e-3);
    /* the spring's force is its preload less k_t x (and a damping force that is gone at rest) */
    assert_close(Fs, P0 - s.tensioner.stiffness * x, 1e-4, 0);
    /* no drift between 0.3 s and 0.5 s */
    assert_close(mean, mean_early, 0.002, 0);
    /* the moment balance about each wheel the belt touches, entering vs leaving bushing */
    int n = ids.shoe_count, checked = 0;
    int on[64];
    for (int i = 0; i < n; ++i) on[i] = shoe_wheel(w, &ids, s.wheel_count, i);
    for (int j = 0; j < s.wheel_count; ++j) {
        /* a run of shoes on wheel j: bushing b_in before its first shoe, b_out after its last */
        for (int i = 0; i < n; ++i) {
            if (on[i] != j || on[(i + n - 1) % n] == j) continue;
            int last = i;
            while (on[(last + 1) % n] == j) last = (last + 1) % n;
            int b_in = (i + n - 1) % n, b_out = last;
            double m_in = bushing_moment(w, &ids, b_in, j), m_out = bushing_moment(w, &ids, b_out, j);
            print_message("  %-12s shoes %2d..%2d: moment in %.2f N*m (T %.1f N), out %.2f N*m (T %.1f N)\n",
                          s.wheels[j].name, i, last, m_in, bushing_tension(w, &ids, b_in, k), m_out,
                          bushing_tension(w, &ids, b_out, k));
            /* the run is pulled by b_in (it is b_in's second body) and by b_out (its first body,
               the opposite force): the moments of the two forces on b cancel when they are equal.
               The pin torques (<= k_rot x the bend the settle adds, ~1 N*m) are what is left. */
            assert_close(m_out, m_in, 0.015, 0);
            ++checked;
        }
    }
    assert_true(checked >= 4);
    track_ids_free(&ids);
    world_destroy(w);
    case_free(&c);
}

/* ---- 2., 3. a vehicle on the floor -------------------------------------------------------------- */

/* The weeder with its left track only, under the planar lock (x-z motion, pitch only): the papers'
   2-D reading of the machine, with every part kind of the 3-D one. The track is moved to the
   chassis' middle plane (y = 0) and the exciter is left out: a flat floor. The drive holds zero
   speed unless w1 is set. */
typedef struct planar_vehicle {
    td_case c;
    td_world *w;
    td_vehicle_ids ids;
    td_body_id ground;
    double mass;       /* kg  every body of the vehicle */
    double belt_mass;  /* kg  the shoes */
} planar_vehicle;

/* The weeder g5 drive's final speed (rad/s), read from the case. */
static double pv_case_w1(void)
{
    td_case c;
    load_case(WEEDER, NULL, 0, &c);
    double w1 = c.vehicle->tracks[0].drive.w1;
    case_free(&c);
    return w1;
}

static void planar_vehicle_build(planar_vehicle *pv, double drop, double t0, double t1, double w1)
{
    load_case(WEEDER, NULL, 0, &pv->c);
    td_world *w = pv->w = case_world(&pv->c, pv->c.world.dt, v3(0, 0, -9.8), TD_PLANAR_XZ);
    td_terrain_spec t = *pv->c.terrain;
    t.exciter_count = 0;
    td_error err = {0};
    assert_int_equal(terrain_build(w, &t, &pv->ground, &err), TD_OK);
    td_vehicle_spec v = *pv->c.vehicle;
    v.track_count = 1;
    v.tracks[0].y = 0.0;
    v.drop = drop;
    v.floor_z = t.floor_z;
    v.tracks[0].drive.t0 = t0;
    v.tracks[0].drive.t1 = t1;
    v.tracks[0].drive.w0 = 0.0;
    v.tracks[0].drive.w1 = w1;
    td_status st = vehicle_build(w, &v, &pv->ids, &err);
    if (st != TD_OK) print_error("%s\n", err.msg);
    assert_int_equal(st, TD_OK);
    finalize(w);
    pv->mass = 0.0;
    for (int i = 0; i < w->body_count; ++i) pv->mass += w->bodies[i].kind == TD_BODY_DYNAMIC ? w->bodies[i].mass : 0.0;
    pv->belt_mass = v.tracks[0].shoe.count * v.tracks[0].shoe.mass;
}

static void planar_vehicle_free(planar_vehicle *pv)
{
    vehicle_ids_free(&pv->ids);
    world_destroy(pv->w);
    case_free(&pv->c);
}

/* Vertical contact force the wheels receive from the belt (N, up positive). */
static double wheel_contact_z(const planar_vehicle *pv)
{
    const td_track_ids *t = &pv->ids.tracks[0];
    double f = 0.0;
    for (int i = 0; i < pv->c.vehicle->tracks[0].wheel_count; ++i) f += pv->w->load[t->wheel[i].index].contact_force.z;
    return f;
}

/* At rest on the floor the whole machine's weight m g goes into the floor (the ground body's
   reaction, down), and the wheels receive from the belt the weight of everything but the belt,
   (m - m_belt) g: the belt is in equilibrium under the floor's push, the wheels' push and its own
   weight, its bushings being internal to it (the tension's pushes on the sprocket and idler cancel
   in the sum). Averaged over 0.1 s, because what is left of the drop's bounce still rings at
   +-0.6 % at 1 s (before the penalty law's rate limit, at dt = 35 us, the contacts chattered at
   +-55 % for good and the machine crept at 5 mm/s); at rest means the chassis' mean vertical speed
   over the window and its speed at the end are below 1 mm/s. 0.5 % as the issue asks. */
static void test_vehicle_at_rest_carries_its_weight_through_its_wheels(void **state)
{
    (void)state;
    planar_vehicle pv;
    planar_vehicle_build(&pv, 0.002, 100.0, 101.0, 0.0);
    run_until(pv.w, 0.9);
    double floor = 0.0, wheels = 0.0, vz = 0.0;
    int n = 0;
    while (world_time(pv.w) < 1.0) {
        run_until(pv.w, world_time(pv.w) + world_dt(pv.w));
        floor += -pv.w->load[pv.ground.index].contact_force.z;
        wheels += wheel_contact_z(&pv);
        vz += world_body_velocity(pv.w, pv.ids.chassis).z;
        ++n;
    }
    floor /= n;
    wheels /= n;
    vz /= n;
    double g = 9.8;
    td_vec3 vc = world_body_velocity(pv.w, pv.ids.chassis);
    print_message("vehicle at rest: m = %.2f kg (belt %.2f kg): floor %.2f N vs m g %.2f N; wheels %.2f N vs "
                  "(m - m_belt) g %.2f N; chassis mean v_z %.2g m/s, v at the end (%.2g, %.2g) m/s\n", pv.mass,
                  pv.belt_mass, floor, pv.mass * g, wheels, (pv.mass - pv.belt_mass) * g, vz, vc.x, vc.z);
    assert_true(fabs(vz) < 1e-3);
    assert_true(v3_len(vc) < 1e-3);
    assert_close(floor, pv.mass * g, 0.005, 0);
    assert_close(wheels, (pv.mass - pv.belt_mass) * g, 0.005, 0);
    planar_vehicle_free(&pv);
}

/* Driven at constant sprocket speed omega on the flat floor. The belt is a chain on an n-tooth
   sprocket: each tooth passage (2 pi / n of a turn) moves one link (shoe + bushing gap, p + T / k)
   past the chassis, so the bottom run lies still on the floor while the chassis moves at
   V = omega n (p + T / k) / (2 pi), the chain's mean speed; omega r_pitch with r_pitch = link /
   (2 sin(pi / n)), the pitch circle's radius, is faster by (pi / n) / sin(pi / n) - 1 = 2.6 % for
   n = 8 (the polygon effect). The slip on top of that: at constant speed on a flat floor the
   floor only has to push against the drivetrain's damping losses, a small fraction of mu N, and
   the regularised friction (kernels/law_penalty.h) gives a fraction f of mu_s N at a slip speed
   below the stiction speed v_s = 10 mm/s (STEP(v, 0, 0, v_s, mu_s) reaches mu_s at v_s). So
   |V - omega n link / (2 pi)| < v_s, 2 % of V here, while omega r_pitch is 13 mm/s off. V and
   the sprocket's speed omega (relative to the chassis, from the motor) are averaged over twelve
   tooth periods from 0.8 s: the polygon's ripple repeats every period, and the machine's pitch
   and bounce beat with it (V alternates between about 0.47 and 0.52 m/s from one period to the
   next), so short windows would measure the beat, not the slip. The STEP ramp takes omega from 0
   at 0.2 s to the weeder g5 drive's w1 at 0.5 s (5.44 rad/s: 0.50 m/s at the chain's speed). */
static void test_vehicle_driven_runs_at_chain_speed_within_regularised_slip(void **state)
{
    (void)state;
    planar_vehicle pv;
    double w1 = pv_case_w1();
    planar_vehicle_build(&pv, 0.002, 0.2, 0.5, w1);
    const td_track_spec *t = &pv.c.vehicle->tracks[0];
    int n = t->sprocket.teeth;
    double link = t->shoe.pitch + t->pretension / t->bushing.stiffness;
    double period = 2 * TD_PI / (n * w1), t0 = 0.8, t_end = t0 + 12 * period;
    const td_element *motor = &pv.w->elements[pv.ids.tracks[0].motor.index];
    run_until(pv.w, t0);
    double x0 = world_body_pose(pv.w, pv.ids.chassis).p.x, turned = 0.0;
    while (world_time(pv.w) < t_end - 0.5 * world_dt(pv.w)) {
        run_until(pv.w, world_time(pv.w) + world_dt(pv.w));
        turned += motor->report[1] * world_dt(pv.w);
    }
    double span = world_time(pv.w) - t0;
    double V = (world_body_pose(pv.w, pv.ids.chassis).p.x - x0) / span, omega = turned / span;
    double v_chain = omega * n * link / (2 * TD_PI), v_pitch = omega * link / (2 * sin(TD_PI / n));
    const td_penalty_params *law = pv.c.contacts[0].params;
    print_message("driven at %.4f rad/s (profile %.4f rad/s): V = %.4f m/s; chain speed omega n link / 2 pi = %.4f "
                  "m/s, omega r_pitch = %.4f m/s\n", omega, w1, V, v_chain, v_pitch);
    /* the motor tracks its profile's angle, so on average it turns at the profile's speed */
    assert_close(omega, w1, 0.01, 0);
    assert_close(V, v_chain, 0, law->v_s);
    planar_vehicle_free(&pv);
}

/* ---- 4. the contact law through the pipeline ---------------------------------------------------- */

/* A roller (steel cylinder, axis y) moved down onto an exciter tube (fixed cylinder, axis y) at a
   constant closing speed v by setting its state before each step: the force on the tube must be
   the penalty law of the case's rubber-steel pair at the geometric depth d = r1 + r2 - |c1 - c2|
   and depth rate v_n: F_n = k d + STEP(d, 0, 0, d_ramp, c) v_n along the centre line, and the
   regularised friction mu(v_t) F_n across it, mu(v_t) = STEP(v_t, 0, 0, v_s, mu_s) below the
   stiction speed (kernels/law_penalty.h). The roller sits 10 mm off the tube's top, so the centre
   line leans and the roller's vertical motion splits into v_n and v_t. Two parallel cylinders
   touch along a line: the pair has no analytic manifold and goes to FCL, which gives one point. */
static void test_roller_over_exciter_reproduces_penalty_law(void **state)
{
    (void)state;
    td_case c;
    load_case(WEEDER, NULL, 0, &c);
    td_world *w = case_world(&c, 1e-5, v3_zero(), TD_PLANAR_NONE);
    int rubber = world_find_material(w, "rubber"), steel = world_find_material(w, "steel");
    assert_true(rubber >= 0 && steel >= 0);
    const td_penalty_params *law = c.contacts[0].params;
    td_quat to_y = quat_from_axis_angle(v3(1, 0, 0), -0.5 * TD_PI);
    td_body_spec gb = td_body_spec_default();
    snprintf(gb.name, sizeof gb.name, "ground");
    gb.kind = TD_BODY_FIXED;
    td_body_id ground = world_add_body(w, &gb);
    double R_tube = 0.03, r_roll = 0.0685;
    td_shape_spec tube = td_shape_spec_default(TD_SHAPE_CYLINDER);
    tube.u.cylinder.radius = R_tube;
    tube.u.cylinder.half_length = 0.3;
    tube.local = pose(v3(0, 0, R_tube), to_y);
    tube.material = steel;
    world_add_shape(w, ground, &tube);
    td_body_spec rb = td_body_spec_default();
    snprintf(rb.name, sizeof rb.name, "roller");
    rb.kind = TD_BODY_DYNAMIC;
    rb.mass = 2.0;
    rb.inertia = m3_diag(v3(0.005, 0.005, 0.005));
    rb.compute_mass = false;
    /* slightly off the tube's top so the centre line is not vertical: the normal is checked too */
    double x0 = 0.01, z_touch = R_tube + sqrt((R_tube + r_roll) * (R_tube + r_roll) - x0 * x0);
    rb.position = v3(x0, 0, z_touch + 1e-5);
    td_body_id roller = world_add_body(w, &rb);
    td_shape_spec cyl = td_shape_spec_default(TD_SHAPE_CYLINDER);
    cyl.u.cylinder.radius = r_roll;
    cyl.u.cylinder.half_length = 0.0225;
    cyl.local = pose(v3_zero(), to_y);
    cyl.material = rubber;
    world_add_shape(w, roller, &cyl);
    finalize(w);
    double v = 0.02;  /* m/s closing, above the ramp so the dashpot is seen at full strength */
    int checked = 0;
    for (int i = 0; i < 400; ++i) {
        td_body_state *b = &w->state[roller.index];
        double z = z_touch + 1e-5 - v * 1e-5 * i;
        b->x = v3(x0, 0, z);
        b->v = v3(0, 0, -v);
        b->w = v3_zero();
        b->q = quat_identity();
        td_vec3 cl = v3(x0, 0, z - R_tube);
        double dist = v3_len(cl), d = R_tube + r_roll - dist;
        td_vec3 n = v3_scale(cl, 1.0 / dist);
        world_evaluate_loads(w);  /* the pipeline's forces at this state: nothing moves */
        td_vec3 f = w->load[roller.index].contact_force;
        /* closing rate: the roller's speed along the centre line towards the tube; slip across */
        double v_n = v * n.z, v_t = v * fabs(n.x);
        double expect = d > 0 ? law->k * d + td_step(d, 0, 0, law->d_ramp, law->c) * v_n : 0.0;
        double mu_s = law->mu_s > 0 ? law->mu_s : law->mu_d;
        assert_true(v_t < law->v_s);
        double friction = td_step(v_t, 0, 0, law->v_s, mu_s) * expect;
        if (d > 2e-6 && d < 1e-3) {
            /* 1 %: FCL's depth of a line contact, about 1e-6 m against depths of 1e-5 .. 1e-3 m */
            assert_close(v3_dot(f, n), expect, 0.01, 0.5);
            assert_close(v3_len(v3_reject(f, n)), friction, 0.01, 0.01 * expect + 0.5);
            ++checked;
        }
        if (d < -1e-6) assert_close(v3_len(f), 0.0, 0, 1e-12);
    }
    assert_true(checked > 300);
    world_destroy(w);
    case_free(&c);
}

/* ---- 5. impossible geometry -------------------------------------------------------------------- */

/* Each tests/bad/ case below is the weeder g5 with one impossible change; `trackdem run` must exit
   with 2, print one message naming the file, the track's JSON path and what is wrong with how much,
   and write nothing. (tests/test_case.c's corpus test checks the same messages in-process.) The
   valid twin, the unmodified case, builds. */
static void test_builder_refuses_impossible_geometry_from_the_command_line(void **state)
{
    (void)state;
    static const struct { const char *file, *message; } bad[] = {
        {"track_too_short.json", "vehicle.tracks[0] (mirrored as 'right'): track 'left': track too short to wrap: "
                                 "27 shoes at a link of 0.0722 m (1.9494 m of chain) miss"},
        {"track_too_long.json", "vehicle.tracks[0] (mirrored as 'right'): track 'left': track too long for the "
                                "tensioner: 33 shoes"},
        {"wheels_overlap.json", "vehicle.tracks[0] (mirrored as 'right'): track 'left': roller_front and "
                                "roller_mid overlap by"},
        {"wheel_inside_wheel.json", "vehicle.tracks[0] (mirrored as 'right'): track 'left': hub lies inside sprocket"},
        {"tracks_overlap.json", "vehicle.tracks[0].y (mirrored as 'right'): track 'right' overlaps track 'left' by "
                                "30.0 mm"},
    };
    const char *bin = getenv("TRACKDEM");
    if (!bin) bin = "./trackdem";
    char dir[] = "/tmp/td_vphys_XXXXXX";
    assert_non_null(mkdtemp(dir));
    for (int i = 0; i < TD_COUNT(bad); ++i) {
        char cmd[1024], path[600];
        snprintf(cmd, sizeof cmd, "%s run tests/bad/%s --out '%s/out' --quiet 2>'%s/err.txt' >/dev/null", bin,
                 bad[i].file, dir, dir);
        int rc = system(cmd);
        assert_true(WIFEXITED(rc));
        assert_int_equal(WEXITSTATUS(rc), 2);
        snprintf(path, sizeof path, "%s/err.txt", dir);
        FILE *f = fopen(path, "rb");
        assert_non_null(f);
        char msg[2048] = "";
        size_t n = fread(msg, 1, sizeof msg - 1, f);
        msg[n] = 0;
        fclose(f);
        char head[256];
        snprintf(head, sizeof head, "trackdem: error: tests/bad/%s: ", bad[i].file);
        if (!strstr(msg, head) || !strstr(msg, bad[i].message))
            print_error("%s: stderr was: %s\nwanted: %s%s\n", bad[i].file, msg, head, bad[i].message);
        assert_non_null(strstr(msg, head));
        assert_non_null(strstr(msg, bad[i].message));
        struct stat st;
        snprintf(path, sizeof path, "%s/out", dir);
        assert_true(stat(path, &st) != 0);  /* nothing written */
    }
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
    /* the valid twin */
    td_case c;
    load_case(WEEDER, NULL, 0, &c);
    td_world *w = NULL;
    td_error err = {0};
    td_status st = case_build(&c, &w, &err);
    if (st != TD_OK) print_error("%s\n", err.msg);
    assert_int_equal(st, TD_OK);
    world_destroy(w);
    case_free(&c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_two_wheel_track_at_rest_carries_uniform_pretension),
        cmocka_unit_test(test_weeder_track_at_rest_balances_tensioner_and_wheels),
        cmocka_unit_test(test_vehicle_at_rest_carries_its_weight_through_its_wheels),
        cmocka_unit_test(test_vehicle_driven_runs_at_chain_speed_within_regularised_slip),
        cmocka_unit_test(test_roller_over_exciter_reproduces_penalty_law),
        cmocka_unit_test(test_builder_refuses_impossible_geometry_from_the_command_line),
    };
    return cmocka_run_group_tests_name("vehicle_physics", tests, NULL, NULL);
}

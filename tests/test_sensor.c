/* tests/test_sensor.c: sensors against closed forms (SPEC 2.7, issue 4 section 3).
 *
 * - a window detected from contacts: a ball coasting past a tube, first contact and last
 *   separation at the times where the centre distance crosses the sum of the radii;
 * - tension at a station: a hand-built chain of links whose bushings carry known tensions, read
 *   through a station on a wheel of a rotated chassis;
 * - slip: a chassis driven at a known speed along its own (yawed, pitched) forward axis with a
 *   drive wheel spun at a known rate relative to it gives 1 - V / (omega r);
 * - sinkage: a road wheel's axle lowered by a known depth below its height on the surface;
 * - amplitude: the mean over periods of the largest |x|, on signals whose per-period maxima are known;
 * - bad sensor specs: file, JSON path and what was expected, exit code 2.
 */
#include "test_scratch.h"
#include "test_util.h"

#include <cJSON.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "cli/run.h"
#include "io/case.h"
#include "mb/element.h"
#include "mb/world.h"
#include "mb/world_internal.h"
#include "sensor/sensor.h"
#include "sensor/sensor_kinds.h"
#include "world_builders.h"

static int setup(void **state)
{
    (void)state;
    return scratch_make("td_test_sensor");
}

static int teardown(void **state)
{
    (void)state;
    return scratch_remove();
}

static void write_file(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    size_t got = fread(s, 1, (size_t)n, f);
    s[got] = 0;
    fclose(f);
    return s;
}

/* ---- window detected from contacts ------------------------------------------------------------ */

/* A ball (r = 40 mm) coasting at v = 0.5 m/s along x at height h = 80 mm over a tube (R = 50 mm,
   axis along y at the origin), with a contact law so soft (1e-3 N/m) that it does not deflect the
   ball: the shapes overlap while the centre distance sqrt(x^2 + h^2) < R + r, i.e. for
   |x| < a = sqrt((R + r)^2 - h^2), from t_in = (x0 - (-a)) / v to t_out = (a - x0) / v. */
static const double BALL_R = 0.04, TUBE_R = 0.05, BALL_H = 0.08, BALL_V = 0.5, BALL_X0 = -0.3, BALL_DT = 1e-4;

static const char *ball_case =
    "{\"name\": \"ball_tube\", \"dt\": \"0.1 ms\", \"duration\": \"1 s\", \"gravity\": \"0 0 0 m/s^2\",\n"
    " \"output\": {\"interval\": \"1 ms\"},\n"
    " \"materials\": {\"steel\": {\"density\": \"7850 kg/m^3\", \"youngs_modulus\": \"200 GPa\", \"poisson\": 0.3}},\n"
    " \"bodies\": [\n"
    "  {\"name\": \"tube\", \"type\": \"fixed\", \"orientation\": {\"axis\": [1, 0, 0], \"angle\": \"90 deg\"},\n"
    "   \"shapes\": [{\"type\": \"cylinder\", \"radius\": \"50 mm\", \"length\": \"0.5 m\", \"material\": \"steel\"}]},\n"
    "  {\"name\": \"ball.core\", \"mass\": 1, \"inertia\": [0.001, 0.001, 0.001], \"position\": [\"-0.3 m\", 0, \"80 mm\"],\n"
    "   \"velocity\": \"0.5 0 0 m/s\",\n"
    "   \"shapes\": [{\"type\": \"sphere\", \"radius\": \"40 mm\", \"material\": \"steel\"}]}],\n"
    " \"contacts\": [{\"materials\": [\"steel\", \"steel\"], \"law\": \"penalty\", \"stiffness\": \"1e-3 N/m\",\n"
    "   \"damping\": 0, \"friction\": 0}],\n"
    " \"sensors\": [\n"
    "  {\"name\": \"ball_x\", \"type\": \"body_position\", \"body\": \"ball.core\", \"axis\": \"x\",\n"
    "   \"window\": {\"from\": \"first_contact\", \"to\": \"last_separation\", \"between\": [\"ball\", \"tube\"]}},\n"
    "  {\"name\": \"ball_x_fixed\", \"type\": \"body_position\", \"body\": \"ball.core\", \"axis\": \"x\",\n"
    "   \"window\": [\"0.2 s\", \"0.4 s\"]},\n"
    "  {\"name\": \"ball_x_after\", \"type\": \"body_position\", \"body\": \"ball.core\", \"axis\": \"x\",\n"
    "   \"window\": {\"from\": \"first_contact\", \"to\": \"0.9 s\", \"between\": [\"tube\", \"ball.core\"]}}]}\n";

static double json_num(const cJSON *o, const char *a, const char *b, const char *c)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, a);
    if (b) v = cJSON_GetObjectItemCaseSensitive(v, b);
    if (c) v = cJSON_GetObjectItemCaseSensitive(v, c);
    assert_true(cJSON_IsNumber(v));
    return v->valuedouble;
}

static void test_window_from_contacts(void **state)
{
    (void)state;
    char path[512], out[512];
    snprintf(path, sizeof path, "%s/ball.json", scratch);
    snprintf(out, sizeof out, "%s/ball_out", scratch);
    write_file(path, ball_case);
    td_run_options opt = td_run_options_default();
    opt.case_path = path;
    opt.out_dir = out;
    opt.quiet = true;
    td_run_result r;
    td_error err;
    td_error_clear(&err);
    td_status st = run_case(&opt, &r, &err);
    if (st != TD_OK) print_error("%s\n", err.msg);
    assert_int_equal(st, TD_OK);

    double a = sqrt((BALL_R + TUBE_R) * (BALL_R + TUBE_R) - BALL_H * BALL_H);
    double t_in = (-a - BALL_X0) / BALL_V, t_out = (a - BALL_X0) / BALL_V;
    /* edges are sample times: the first sample inside, the first one outside again (within one step) */
    assert_int_equal(r.sensor_count, 3);
    assert_true(r.sensors[0].window_detected);
    assert_true(r.sensors[0].window_t0 >= t_in - 1e-12 && r.sensors[0].window_t0 <= t_in + BALL_DT + 1e-12);
    assert_true(r.sensors[0].window_t1 >= t_out - 1e-12 && r.sensors[0].window_t1 <= t_out + BALL_DT + 1e-12);
    /* statistics over that window: x runs from -a to +a (plus at most one step of travel) */
    assert_close(r.sensors[0].stats.min, -a, 0, BALL_V * BALL_DT + 1e-9);
    assert_close(r.sensors[0].stats.max, a, 0, BALL_V * BALL_DT + 1e-9);
    /* fixed windows still work: x = x0 + v t over [0.2, 0.4] s */
    assert_false(r.sensors[1].window_detected);
    assert_close(r.sensors[1].stats.min, BALL_X0 + BALL_V * 0.2, 0, 1e-9);
    assert_close(r.sensors[1].stats.max, BALL_X0 + BALL_V * 0.4, 0, 1e-9);
    /* a detected start with a fixed end, sides given the other way round */
    assert_close(r.sensors[2].window_t0, r.sensors[0].window_t0, 0, 0);
    assert_close(r.sensors[2].window_t1, 0.9, 0, 0);
    /* the soft law pushes at most k (R + r - h) = 1e-5 N for t_out - t_in: the ball's x at 0.9 s
       moves by at most that impulse / m times the time left */
    double drift = 1e-3 * (BALL_R + TUBE_R - BALL_H) * (t_out - t_in) / 1.0 * (0.9 - t_in);
    assert_close(r.sensors[2].stats.max, BALL_X0 + BALL_V * 0.9, 0, drift);

    /* and summary.json reports the window used */
    char sp[600];
    snprintf(sp, sizeof sp, "%s/summary.json", out);
    char *text = slurp(sp);
    assert_non_null(text);
    cJSON *root = cJSON_Parse(text);
    free(text);
    assert_non_null(root);
    const cJSON *sensors = cJSON_GetObjectItemCaseSensitive(root, "sensors");
    assert_close(json_num(sensors, "ball_x", "window", "t0"), r.sensors[0].window_t0, 1e-12, 0);
    assert_close(json_num(sensors, "ball_x", "window", "t1"), r.sensors[0].window_t1, 1e-12, 0);
    const cJSON *from = cJSON_GetObjectItemCaseSensitive(
        cJSON_GetObjectItemCaseSensitive(cJSON_GetObjectItemCaseSensitive(sensors, "ball_x"), "window"), "from");
    assert_true(cJSON_IsString(from));
    assert_string_equal(from->valuestring, "first_contact");
    assert_close(json_num(sensors, "ball_x_fixed", "window", "t0"), 0.2, 0, 1e-15);
    cJSON_Delete(root);
    run_result_free(&r);
}

/* No contact ever: the window is not detected, its statistics are empty (null in summary.json). */
static void test_window_never_detected(void **state)
{
    (void)state;
    char path[512], out[512];
    snprintf(path, sizeof path, "%s/miss.json", scratch);
    snprintf(out, sizeof out, "%s/miss_out", scratch);
    write_file(path, ball_case);
    const char *over[] = {"bodies[1].position=[\"-0.3 m\", 0, \"0.2 m\"]", "duration=\"0.45 s\""};
    td_run_options opt = td_run_options_default();
    opt.case_path = path;
    opt.out_dir = out;
    opt.quiet = true;
    opt.overrides = over;
    opt.override_count = 2;
    td_run_result r;
    td_error err;
    td_error_clear(&err);
    td_status st = run_case(&opt, &r, &err);
    if (st != TD_OK) print_error("%s\n", err.msg);
    assert_int_equal(st, TD_OK);
    assert_true(isnan(r.sensors[0].window_t0));
    assert_int_equal(r.sensors[0].stats.samples, 0);
    assert_true(isnan(r.sensors[0].stats.max));
    run_result_free(&r);
}

/* ---- tension at a station -------------------------------------------------------------------- */

/* A straight chain of N fixed links of length L along x; bushing j joins link j's front pin
   (+L/2) to link j+1's back pin (-L/2) with a gap g_j = (j + 1) * 0.1 mm, so with stiffness k it
   carries the tension k g_j. A station on a wheel at (X, 0, R) of a chassis pitched by theta, at R
   along the chassis' -z, sits at (X - R sin theta, 0, R - R cos theta): the sensor reads the
   tension of the bushing whose pin (link j's front pin) is nearest. */
enum { CHAIN_N = 8 };
static const double CHAIN_L = 0.1, CHAIN_K = 1e6;

static double chain_gap(int j) { return (j + 1) * 1e-4; }

static double chain_pin_x(int j)
{
    double x = 0.0;
    for (int i = 0; i < j; ++i) x += CHAIN_L + chain_gap(i);
    return x + 0.5 * CHAIN_L;
}

static void test_station_tension(void **state)
{
    (void)state;
    td_world *w = world_new(1e-4, v3(0, 0, 0));
    td_body_id links[CHAIN_N];
    for (int j = 0; j < CHAIN_N; ++j) {
        char name[32];
        snprintf(name, sizeof name, "chain.shoe_%02d", j);
        links[j] = add_body(w, name, TD_BODY_FIXED, 1.0, v3(1e-3, 1e-3, 1e-3), v3(chain_pin_x(j) - 0.5 * CHAIN_L, 0, 0));
    }
    double theta = 0.5 * TD_PI, R = CHAIN_L;
    td_body_spec cb = td_body_spec_default();
    snprintf(cb.name, sizeof cb.name, "cart.chassis");
    cb.kind = TD_BODY_FIXED;
    cb.position = v3(0, 0, 0.5);
    cb.orientation = quat_from_axis_angle(v3(0, 1, 0), theta);
    td_body_id chassis = world_add_body(w, &cb);
    td_body_id wheel = add_body(w, "chain.wheel", TD_BODY_FIXED, 1.0, v3(1e-3, 1e-3, 1e-3), v3(0, 0, R));
    int kind = element_find("bushing");
    assert_true(kind >= 0);
    const td_element_info *info = &td_elements[kind];
    char *params = calloc(1, info->params_size);
    for (int i = 0; i < info->desc_count; ++i) {
        double v = info->desc[i].default_value;
        if (strcmp(info->desc[i].name, "radial_stiffness") == 0 || strcmp(info->desc[i].name, "axial_stiffness") == 0)
            v = CHAIN_K;
        if (strcmp(info->desc[i].name, "rotation_stiffness") == 0) v = 1.0;
        *(double *)(params + info->desc[i].offset) = v;
    }
    for (int j = 0; j + 1 < CHAIN_N; ++j) {
        td_element_spec e;
        memset(&e, 0, sizeof e);
        snprintf(e.name, sizeof e.name, "chain.bushing_%02d", j);
        e.kind = kind;
        e.a = links[j];
        e.b = links[j + 1];
        e.anchor_a = v3(0.5 * CHAIN_L, 0, 0);
        e.anchor_b = v3(-0.5 * CHAIN_L, 0, 0);
        e.axis_a = e.axis_b = v3(0, 1, 0);
        e.params = params;
        world_add_element(w, &e);
    }
    free(params);
    td_error err;
    td_error_clear(&err);
    td_status st = world_finalize(w, &err);
    if (st != TD_OK) print_error("%s\n", err.msg);
    assert_int_equal(st, TD_OK);
    assert_int_equal(world_step(w, &err), TD_OK);  /* the elements fill their reports */
    for (int j = 0; j + 1 < CHAIN_N; ++j)  /* the chain itself: tension k g_j */
        assert_close(w->elements[world_find_element(w, "chain.bushing_00") + j].report[0], CHAIN_K * chain_gap(j), 1e-9, 0);

    td_sensor_spec s;
    memset(&s, 0, sizeof s);
    snprintf(s.name, sizeof s.name, "tension");
    s.kind = sensor_kind_find("track_tension");
    assert_true(s.kind >= 0);
    td_track_tension_state ts = {0};
    ts.wheel = wheel.index;
    ts.frame = chassis.index;
    ts.dir = v3(0, 0, -1);  /* chassis axes: under the wheel */
    ts.radius = R;
    ts.bushing_first = world_find_element(w, "chain.bushing_00");
    ts.bushing_count = CHAIN_N - 1;
    s.state = &ts;
    /* the wheel moves along the chain; the station lags it by R sin theta = one link */
    for (double X = 0.02; X < chain_pin_x(CHAIN_N - 1); X += 0.013) {
        w->state[wheel.index].x = v3(X, 0, R);
        double sx = X - R * sin(theta), sz = R - R * cos(theta);
        int nearest = 0;
        double best = INFINITY;
        for (int j = 0; j + 1 < CHAIN_N; ++j) {
            double d = hypot(chain_pin_x(j) - sx, sz);
            if (d < best) best = d, nearest = j;
        }
        double got;
        td_sensor_kinds[s.kind].sample(w, &s, &ts, &got);
        assert_close(got, CHAIN_K * chain_gap(nearest), 1e-9, 0);
    }
    world_destroy(w);
}

/* ---- slip and sinkage ------------------------------------------------------------------------- */

/* Slip is a travel reduction: a chassis moving at V along its forward axis while its drive wheel
   turns at omega relative to it, on radius r, slips i = 1 - V / (omega r). The chassis is yawed
   and pitched, and moves sideways as well: only the speed along its own x counts, and only the
   wheel's spin about the chassis's y (the chassis's own turning is taken out). */
static void test_slip_travel_reduction(void **state)
{
    (void)state;
    td_world *w = world_new(1e-4, v3(0, 0, 0));
    td_body_id chassis = add_body(w, "cart.chassis", TD_BODY_DYNAMIC, 100.0, v3(10, 10, 10), v3(0, 0, 0.5));
    td_body_id wheel = add_body(w, "cart.sprocket", TD_BODY_DYNAMIC, 1.0, v3(0.1, 0.1, 0.1), v3(-1, 0, 0.3));
    td_error err;
    td_error_clear(&err);
    assert_int_equal(world_finalize(w, &err), TD_OK);
    td_quat q = quat_mul(quat_from_axis_angle(v3(0, 0, 1), 0.5), quat_from_axis_angle(v3(0, 1, 0), -0.1));
    td_vec3 ex = quat_rotate(q, v3(1, 0, 0)), ey = quat_rotate(q, v3(0, 1, 0)), ez = quat_rotate(q, v3(0, 0, 1));
    const double r = 0.2868, omega = 2.0 * TD_PI, yaw_rate = 0.3;
    td_sensor_spec s;
    memset(&s, 0, sizeof s);
    s.kind = sensor_kind_find("slip");
    assert_true(s.kind >= 0);
    assert_string_equal(td_sensor_kinds[s.kind].unit, "1");
    td_slip_state st = {.wheel = wheel.index, .frame = chassis.index, .radius = r};
    const double speeds[] = {omega * r, 0.8 * omega * r, 0.0, -0.3, 1.1 * omega * r};
    for (int i = 0; i < 5; ++i) {
        w->state[chassis.index].q = q;
        w->state[chassis.index].v = v3_add(v3_scale(ex, speeds[i]), v3_scale(ey, 0.7));  /* sideways too */
        w->state[chassis.index].w = v3_scale(ez, yaw_rate);
        w->state[wheel.index].q = q;
        w->state[wheel.index].w = v3_add(v3_scale(ez, yaw_rate), v3_scale(ey, omega));
        double got;
        td_sensor_kinds[s.kind].sample(w, &s, &st, &got);
        assert_close(got, 1.0 - speeds[i] / (omega * r), 1e-12, 1e-12);
    }
    /* no drive, no travel reduction: 0, not a division by zero */
    w->state[wheel.index].w = w->state[chassis.index].w;
    double got;
    td_sensor_kinds[s.kind].sample(w, &s, &st, &got);
    assert_close(got, 0.0, 0, 0);
    world_destroy(w);
}

/* Sinkage under a road wheel: its axle's drop below surface + radius + shoe thickness + grouser
   height, the height it has when the track under it stands on the undisturbed surface. */
static void test_sinkage_axle_drop(void **state)
{
    (void)state;
    td_world *w = world_new(1e-4, v3(0, 0, 0));
    td_body_id wheel = add_body(w, "cart.wheel_4", TD_BODY_DYNAMIC, 30.0, v3(0.3, 0.3, 0.3), v3(0, 0, 0));
    td_error err;
    td_error_clear(&err);
    assert_int_equal(world_finalize(w, &err), TD_OK);
    td_sensor_spec s;
    memset(&s, 0, sizeof s);
    s.kind = sensor_kind_find("sinkage");
    assert_true(s.kind >= 0);
    const double surface = -0.4, z_rigid = surface + 0.15 + 0.03 + 0.05;
    td_sinkage_state st = {.wheel = wheel.index, .z_rigid = z_rigid};
    const double depths[] = {0.0, 0.012, 0.2, -0.01};
    for (int i = 0; i < 4; ++i) {
        w->state[wheel.index].x = v3(3.0, 1.0, z_rigid - depths[i]);
        double got;
        td_sensor_kinds[s.kind].sample(w, &s, &st, &got);
        assert_close(got, depths[i], 1e-12, 1e-15);
    }
    world_destroy(w);
}

/* ---- amplitude ------------------------------------------------------------------------------ */

/* x = sin(wt) + 0.1 sin(3wt) = 1.3 s - 0.4 s^3 with s = sin(wt): increasing in s on [-1, 1], so
   its largest |x| in every period is 0.9 (at s = +-1), and so is the mean over periods. */
static void test_amplitude_sum_of_sines(void **state)
{
    (void)state;
    enum { N = 20001 };
    double *t = malloc(N * sizeof *t), *x = malloc(N * sizeof *x);
    double T = 0.05, w = 2.0 * TD_PI / T, dt = 1e-5;
    for (int k = 0; k < N; ++k) {
        t[k] = k * dt;
        x[k] = sin(w * t[k]) + 0.1 * sin(3.0 * w * t[k]);
    }
    int periods = 0;
    /* window [0.013, 0.2 s]: three complete periods from 0.013 s on, the fourth cut short */
    double amp = sensor_amplitude(t, x, N, 0.013, 0.2, T, &periods, NULL);
    assert_int_equal(periods, 3);
    /* sampling error at a peak: |x''| (w dt)^2 / 8 with |x''| = 0.1 w^2 of the peak's curvature */
    assert_close(amp, 0.9, 0, 0.1 * pow(w * dt, 2) / 8.0 + 1e-12);
    free(t);
    free(x);
}

/* x = A_k sin(2 pi t / T) in period k (continuous: each piece starts and ends at a zero): the
   largest |x| of period k is A_k, so the amplitude is the mean of A_k over the complete periods;
   a period cut by the window's end does not count. */
static void test_amplitude_period_maxima(void **state)
{
    (void)state;
    enum { N = 45001 };
    static const double A[5] = {1.0, 2.0, 0.5, 3.0, 100.0};
    double *t = malloc(N * sizeof *t), *x = malloc(N * sizeof *x);
    double T = 0.1, dt = 1e-5;  /* 10000 samples per period: sin's peak is sampled exactly */
    for (int k = 0; k < N; ++k) {
        t[k] = k * dt;
        int p = (int)floor(t[k] / T + 1e-9);
        x[k] = -A[p < 5 ? p : 4] * sin(2.0 * TD_PI * t[k] / T);  /* signs do not matter: |x| */
    }
    int periods = 0;
    double se = 0.0;
    double amp = sensor_amplitude(t, x, N, 0.0, 0.45, T, &periods, &se);
    assert_int_equal(periods, 4);
    assert_close(amp, (1.0 + 2.0 + 0.5 + 3.0) / 4.0, 1e-12, 0);
    /* its standard error: the maxima's sample standard deviation over sqrt(4) (mean 1.625; squared
       deviations 0.390625, 0.140625, 1.265625, 1.890625; sum 3.6875, over 3) */
    assert_close(se, sqrt(3.6875 / 3.0 / 4.0), 1e-12, 0);
    /* the full fifth period in: 100 joins the mean */
    amp = sensor_amplitude(t, x, N, 0.0, 0.5, T, &periods, NULL);
    assert_int_equal(periods, 5);
    assert_close(amp, (1.0 + 2.0 + 0.5 + 3.0 + 100.0) / 5.0, 1e-12, 0);
    /* a window shorter than a period: the largest |x| in it (the quarter period of A_1 = 2) */
    amp = sensor_amplitude(t, x, N, 0.1, 0.125, T, &periods, &se);
    assert_int_equal(periods, 0);
    assert_true(isnan(se));  /* no spread from fewer than two periods */
    assert_close(amp, 2.0, 1e-12, 0);
    free(t);
    free(x);
}

/* ---- bad specs ------------------------------------------------------------------------------- */

static void expect_load_error(const char *path, const char *override, const char *message)
{
    td_case c;
    memset(&c, 0, sizeof c);
    td_error err;
    td_error_clear(&err);
    const char *over[] = {override};
    td_status st = case_load(path, over, 1, &c, &err);
    case_free(&c);
    if (st != TD_ERR_INPUT || !strstr(err.msg, message))
        print_error("with %s: status %d, message '%s', expected to contain '%s'\n", override, st, err.msg, message);
    assert_int_equal(st, TD_ERR_INPUT);
    assert_non_null(strstr(err.msg, message));
}

static void test_bad_specs(void **state)
{
    (void)state;
    char path[512];
    snprintf(path, sizeof path, "%s/bad.json", scratch);
    write_file(path, ball_case);
    expect_load_error(path, "sensors[0].window.from=\"first_touch\"",
                      "bad.json: sensors[0].window.from: expected \"first_contact\" or a time");
    expect_load_error(path, "sensors[0].window.to=\"first_contact\"",
                      "sensors[0].window.to: expected \"last_separation\" or a time, got \"first_contact\"");
    expect_load_error(path, "sensors[0].window.between=[\"ball\"]",
                      "sensors[0].window.between: expected two names [A, B]");
    expect_load_error(path, "sensors[0].window.between[1]=\"pipe\"",
                      "sensors[0].window.between[1]: expected an exciter, a vehicle, a track or a body");
    expect_load_error(path, "sensors[1].window={\"from\": \"0.1 s\", \"between\": [\"ball\", \"tube\"]}",
                      "sensors[1].window.between: 'between' names the contact");
    expect_load_error(path, "sensors[0].amplitude={\"period\": \"-2 ms\"}", "sensors[0].amplitude.period: expected a positive");
    expect_load_error(path, "sensors[0].amplitude={\"periods\": 3}", "sensors[0].amplitude");
    expect_load_error(path, "sensors[0].station=\"sprocket\"", "'station' is for track_tension sensors");
    expect_load_error(path, "sensors[0].type=\"track_tension\"", "track_tension");
    /* a vehicle's stations are checked against its tracks and wheels */
    expect_load_error("cases/weeder_exciter_g5.json", "sensors[5].station=\"roller_back\"",
                      "weeder_exciter_g5.json: sensors[5].station: expected a wheel of track 'left'");
    expect_load_error("cases/weeder_exciter_g5.json", "sensors[5].track=\"middle\"",
                      "sensors[5].track: expected a track of vehicle 'weeder' ('left', 'right'), got 'middle'");
    /* a kind's own keys belong to it: another kind's is refused, naming whose it is */
    expect_load_error(path, "sensors[0].angle=0.5",
                      "sensors[0]: 'angle' is for track_tension sensors; a \"body_position\" sensor does not use it");
    expect_load_error("cases/weeder_exciter_g5.json", "sensors[1].axis=\"x\"",
                      "sensors[1]: 'axis' is for body sensors; a \"element\" sensor does not use it");
    expect_load_error("cases/weeder_exciter_g5.json", "sensors[5].angle=\"30 kg\"",
                      "sensors[5].angle: 'kg' is a mass (kg), expected an angle (rad)");

    /* through the command line: exit 2 and the same message */
    const char *bin = getenv("TRACKDEM");
    if (!bin) bin = "./trackdem";
    char cmd[2048], errp[512];
    snprintf(errp, sizeof errp, "%s/err.txt", scratch);
    snprintf(cmd, sizeof cmd, "%s run %s --out %s/never --set 'sensors[0].window.from=\"first_touch\"' 2>'%s'", bin, path,
             scratch, errp);
    int rc = system(cmd);
    assert_true(WIFEXITED(rc));
    assert_int_equal(WEXITSTATUS(rc), 2);
    char *text = slurp(errp);
    assert_non_null(text);
    assert_non_null(strstr(text, "sensors[0].window.from: expected \"first_contact\" or a time"));
    free(text);
    snprintf(cmd, sizeof cmd, "%s/never", scratch);
    assert_int_not_equal(access(cmd, F_OK), 0);  /* nothing written */
}

/* A kind's parameters are read through its descriptor table by the generic reader: units, the
   default, the choice names (src/sensor/sensor_track_tension.c, src/sensor/sensor_body.c). */
static void test_kind_params_through_table(void **state)
{
    (void)state;
    td_case c;
    td_error err;
    td_error_clear(&err);
    const char *over[] = {"sensors[5].angle=\"30 deg\""};
    assert_int_equal(case_load("cases/weeder_exciter_g5.json", over, 1, &c, &err), TD_OK);
    int tension = sensor_kind_find("track_tension"), angle = sensor_kind_find("body_angle");
    assert_int_equal(c.sensors[5].kind, tension);
    assert_close(((const td_track_tension_params *)c.sensors[5].params)->angle, M_PI / 6.0, 1e-15, 0);
    assert_true(isnan(((const td_track_tension_params *)c.sensors[4].params)->angle));  /* default: by role */
    assert_int_equal(c.sensors[2].kind, angle);                                           /* chassis_pitch */
    assert_close(((const td_body_sensor_params *)c.sensors[2].params)->axis, TD_AXIS_Y, 0, 0);
    assert_close(((const td_body_sensor_params *)c.sensors[2].params)->frame, 0, 0, 0);
    case_free(&c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_window_from_contacts),   cmocka_unit_test(test_window_never_detected),
        cmocka_unit_test(test_station_tension),        cmocka_unit_test(test_amplitude_sum_of_sines),
        cmocka_unit_test(test_amplitude_period_maxima), cmocka_unit_test(test_bad_specs),
        cmocka_unit_test(test_kind_params_through_table), cmocka_unit_test(test_slip_travel_reduction),
        cmocka_unit_test(test_sinkage_axle_drop),
    };
    return cmocka_run_group_tests_name("sensor", tests, setup, teardown);
}

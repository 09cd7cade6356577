/* tests/test_track.c: the track builder's wrapped-path geometry against hand geometry.
 *
 * Closed forms used: two equal circles r at distance d: belt 2d + 2*pi*r; unequal radii (open belt):
 * 2*sqrt(d^2 - (r1 - r2)^2) + pi*(r1 + r2) + 2*(r1 - r2)*asin((r1 - r2)/d); a chain of chord p
 * on a circle of radius R turns by 2*asin(p/2R) per link, so with p = 2R sin(pi/2m) exactly m links
 * span a half turn, and two such circles with q links on each straight close when d = q*p.
 */
#include "test_util.h"

#include <stdlib.h>
#include <string.h>

#include "core/core.h"
#include "mb/track.h"

static void test_wrap_two_equal_circles_length(void **state)
{
    (void)state;
    td_circle c[2] = {{0.0, 0.1, 0.1}, {0.8, 0.1, 0.1}};
    td_wrap_path p;
    td_error err = {0};
    assert_int_equal(wrap_path_build(c, 2, NULL, "t", &p, &err), TD_OK);
    assert_int_equal(p.count, 2);
    assert_close(p.length, 2 * 0.8 + 2 * TD_PI * 0.1, 1e-12, 0);
    assert_close(p.wrap[0], TD_PI, 1e-12, 0);
    assert_close(p.wrap[1], TD_PI, 1e-12, 0);
    /* counter-clockwise from the rear wheel: it arrives on circle 0 at the top (normal +z) */
    assert_close(p.angle_in[0], 0.5 * TD_PI, 1e-12, 0);
    /* a quarter way round circle 0's arc the point is the rear extreme, travelling down */
    td_wrap_point q = wrap_path_point(&p, 0.5 * TD_PI * 0.1);
    assert_close(q.x, -0.1, 0, 1e-12);
    assert_close(q.z, 0.1, 0, 1e-12);
    assert_close(sin(q.angle), -1.0, 0, 1e-12);
    /* on the bottom run the belt is at z = 0 moving forward */
    q = wrap_path_point(&p, TD_PI * 0.1 + 0.3);
    assert_close(q.x, 0.3, 0, 1e-12);
    assert_close(q.z, 0.0, 0, 1e-12);
    assert_close(cos(q.angle), 1.0, 0, 1e-12);
    /* s wraps modulo the length */
    td_wrap_point q2 = wrap_path_point(&p, TD_PI * 0.1 + 0.3 + 3 * p.length);
    assert_close(q2.x, q.x, 0, 1e-9);
    assert_close(q2.z, q.z, 0, 1e-9);
}

static void test_wrap_unequal_circles_open_belt(void **state)
{
    (void)state;
    td_rng r = td_rng_seed(11);
    for (int i = 0; i < 200; ++i) {
        double r1 = td_rng_uniform(&r, 0.05, 0.3), r2 = td_rng_uniform(&r, 0.05, 0.3);
        double d = r1 + r2 + td_rng_uniform(&r, 0.01, 1.0);
        double th = td_rng_uniform(&r, -TD_PI, TD_PI);
        td_circle c[2] = {{0.2, -0.1, r1}, {0.2 + d * cos(th), -0.1 + d * sin(th), r2}};
        td_wrap_path p;
        td_error err = {0};
        assert_int_equal(wrap_path_build(c, 2, NULL, "t", &p, &err), TD_OK);
        double a = asin((r1 - r2) / d);
        double expect = 2 * sqrt(d * d - (r1 - r2) * (r1 - r2)) + TD_PI * (r1 + r2) + 2 * (r1 - r2) * a;
        assert_close(p.length, expect, 1e-12, 0);
        /* the larger circle carries the larger wrap: pi + 2a on circle 1 (index 0) */
        assert_close(p.wrap[p.on_path[0]], TD_PI + 2 * a, 1e-10, 1e-12);
        assert_close(p.wrap[p.on_path[1]], TD_PI - 2 * a, 1e-10, 1e-12);
        /* belt pull on circle 1: two strands at +-(pi/2 + a) about the axis: |pull| = 2 sin(wrap/2) */
        double fx, fz;
        wrap_path_strand_pull(&p, p.on_path[0], &fx, &fz);
        assert_close(hypot(fx, fz), 2 * sin(0.5 * (TD_PI + 2 * a)), 1e-10, 1e-12);
        /* pointing at circle 2 */
        assert_close((fx * cos(th) + fz * sin(th)) / hypot(fx, fz), 1.0, 0, 1e-10);
    }
}

static void test_wrap_triangle_and_collinear_rollers(void **state)
{
    (void)state;
    /* three equal circles on a right triangle: perimeter of the centres + one full turn */
    double r0 = 0.07;
    td_circle tri[3] = {{0.0, 0.0, r0}, {0.6, 0.0, r0}, {0.0, 0.45, r0}};
    td_wrap_path p;
    td_error err = {0};
    assert_int_equal(wrap_path_build(tri, 3, NULL, "t", &p, &err), TD_OK);
    assert_close(p.length, 0.6 + 0.45 + 0.75 + 2 * TD_PI * r0, 1e-12, 0);
    double total_wrap = 0;
    for (int k = 0; k < p.count; ++k) total_wrap += p.wrap[k];
    assert_close(total_wrap, 2 * TD_PI, 1e-12, 0);

    /* sprocket and idler at the ends (bottoms at z = 0.05), three road wheels of one size whose
       bottoms are on z = 0, one small roller inside the loop: the belt runs under the road wheels,
       the middle one only touched (zero wrap), and misses the inner roller. Hand geometry, with
       travel angles psi of the two lower strands (outer tangent from radius 0.07 to 0.1 at centre
       distance d and centre-line angle alpha: psi = alpha - asin(dr/d)): top straight 0.9, bottom
       0.4, the two inclined tangents sqrt(d^2 - dr^2), and wraps pi - psi on the end wheels and
       psi on the outer road wheels (the turning adds up to 2 pi). */
    td_circle c[6] = {
        {0.60, 0.15, 0.10},   /* sprocket */
        {-0.30, 0.15, 0.10},  /* idler */
        {0.30, 0.07, 0.07},   /* road wheels */
        {0.10, 0.07, 0.07},
        {-0.10, 0.07, 0.07},
        {0.15, 0.20, 0.03},   /* inside the loop */
    };
    assert_int_equal(wrap_path_build(c, 6, NULL, "t", &p, &err), TD_OK);
    assert_int_equal(p.count, 5);
    assert_int_equal(p.on_path[5], -1);
    for (int i = 2; i < 5; ++i) assert_true(p.on_path[i] >= 0);
    assert_close(p.wrap[p.on_path[3]], 0.0, 0, 1e-12);
    double dr = 0.10 - 0.07;
    double d1 = hypot(0.30, 0.08), d2 = hypot(0.20, 0.08);
    double psi1 = atan2(0.08, 0.30) - asin(dr / d1), psi2 = atan2(0.08, 0.20) - asin(dr / d2);
    assert_close(p.wrap[p.on_path[2]], psi1, 1e-10, 1e-12);
    assert_close(p.wrap[p.on_path[0]], TD_PI - psi1, 1e-10, 0);
    double expect = 0.9 + 0.4 + sqrt(d1 * d1 - dr * dr) + sqrt(d2 * d2 - dr * dr) +
                    0.10 * (TD_PI - psi1) + 0.10 * (TD_PI - psi2) + 0.07 * (psi1 + psi2);
    assert_close(p.length, expect, 1e-12, 0);
}

static void test_wrap_rejects_overlap_with_amount(void **state)
{
    (void)state;
    td_circle c[3] = {{0.0, 0.1, 0.1}, {0.8, 0.1, 0.1}, {0.18, 0.08, 0.092}};
    const char *names[3] = {"sprocket", "idler", "road_1"};
    td_wrap_path p;
    td_error err = {0};
    assert_int_equal(wrap_path_build(c, 3, names, "track 'left'", &p, &err), TD_ERR_INPUT);
    /* gap = |(0.18, -0.02)| - 0.192 = 0.181108 - 0.192 = -10.9 mm */
    assert_non_null(strstr(err.msg, "track 'left': sprocket and road_1 overlap by 10.9 mm"));
    td_error e2 = {0};
    td_circle bad[2] = {{0, 0, 0.1}, {1, 0, -0.2}};
    assert_int_equal(wrap_path_build(bad, 2, NULL, "t", &p, &e2), TD_ERR_INPUT);
    assert_non_null(strstr(e2.msg, "expected a positive pitch radius"));
    /* the valid twin of the overlap case is accepted */
    c[2].x = 0.4;
    td_error e3 = {0};
    assert_int_equal(wrap_path_build(c, 3, names, "t", &p, &e3), TD_OK);
}

static void test_chain_links_are_chords_of_pitch(void **state)
{
    (void)state;
    td_circle c[3] = {{0.0, 0.13, 0.094}, {-0.76, 0.13, 0.1}, {-0.25, 0.08, 0.07}};
    td_wrap_path p;
    td_error err = {0};
    assert_int_equal(wrap_path_build(c, 3, NULL, "t", &p, &err), TD_OK);
    double s[31];
    wrap_chain_walk(&p, 30, 0.072, 0.01, s);
    for (int k = 0; k < 30; ++k) {
        td_wrap_point a = wrap_path_point(&p, s[k]), b = wrap_path_point(&p, s[k + 1]);
        assert_close(hypot(b.x - a.x, b.z - a.z), 0.072, 1e-10, 0);
        assert_true(s[k + 1] - s[k] >= 0.072 - 1e-12);  /* a chord never covers less path than itself */
        td_wrap_point l = wrap_chain_link(&p, s, k);
        assert_close(l.x, 0.5 * (a.x + b.x), 0, 1e-15);
        assert_close(cos(l.angle) * 0.072, b.x - a.x, 0, 1e-10);
    }
}

static void test_tension_travel_closes_polygon_chain(void **state)
{
    (void)state;
    /* m = 4 links per half turn on R = 0.1, q = 8 on each straight: closes at d = 8p */
    double R = 0.1, pch = 2 * R * sin(TD_PI / 8);
    td_circle c[2] = {{0.0, R, R}, {0.55, R, R}};
    const char *names[2] = {"sprocket", "idler"};
    td_wrap_path p;
    td_error err = {0};
    double travel = 0;
    assert_int_equal(wrap_tension_travel(c, 2, names, "t", 1, 1.0, 0.0, -0.05, 0.2, 24, pch, &travel,
                                         &p, &err),
                     TD_OK);
    assert_close(0.55 + travel, 8 * pch, 1e-9, 0);
    assert_close(wrap_chain_mismatch(&p, 24, pch, 0.0), 0.0, 0, 1e-9);
    /* arc-length placement would have been wrong by the polygon effect: 24p vs 2d + 2 pi R */
    assert_true(fabs(p.length - 24 * pch) > 1e-3);
}

static double missing_mm(const char *msg)
{
    const char *m = strstr(msg, "miss ");
    double v = -1;
    if (m) sscanf(m + 5, "%lf", &v);
    return v;
}

static void test_tension_rejects_short_and_long_tracks(void **state)
{
    (void)state;
    /* fine pitch (p << R): chord effects below 0.01 mm, so the chain's path is N*p; the path at the
       shortest travel is 2d + 2 pi R */
    double R = 0.25, pch = 0.005;
    int N = 700;  /* 3.500 m */
    td_circle c[2] = {{0.0, R, R}, {1.0, R, R}};
    const char *names[2] = {"sprocket", "idler"};
    td_wrap_path p;
    td_error err = {0};
    double travel = 0;
    /* travel in [0.0, 0.1]: shortest path 2 + pi/2 = 3.5708 m: 70.8 mm missing */
    assert_int_equal(wrap_tension_travel(c, 2, names, "track 'left'", 1, 1.0, 0.0, 0.0, 0.1, N, pch,
                                         &travel, &p, &err),
                     TD_ERR_INPUT);
    assert_non_null(strstr(err.msg, "track 'left': track too short to wrap"));
    /* 0.05 mm of print rounding + 0.03 mm of chord effect */
    assert_close(missing_mm(err.msg), (2.0 + 2 * TD_PI * R - N * pch) * 1e3, 0, 0.1);
    /* pulled in by up to 0.3 m it fits: the path is N*p at d = (N p - 2 pi R)/2 */
    td_error e2 = {0};
    assert_int_equal(wrap_tension_travel(c, 2, names, "t", 1, 1.0, 0.0, -0.3, 0.1, N, pch, &travel,
                                         &p, &e2),
                     TD_OK);
    assert_close(1.0 + travel, 0.5 * (N * pch - 2 * TD_PI * R), 0, 2e-5);
    /* too long: the tensioner can only push out to d = 0.8 */
    td_error e3 = {0};
    assert_int_equal(wrap_tension_travel(c, 2, names, "t", 1, 1.0, 0.0, -0.3, -0.2, N, pch, &travel,
                                         &p, &e3),
                     TD_ERR_INPUT);
    assert_non_null(strstr(e3.msg, "too long for the tensioner"));
    /* a travel that pushes the idler into the sprocket is refused as overlap, not as a length */
    td_error e4 = {0};
    assert_int_equal(wrap_tension_travel(c, 2, names, "t", 1, 1.0, 0.0, -0.6, 0.1, N, pch, &travel,
                                         &p, &e4),
                     TD_ERR_INPUT);
    assert_non_null(strstr(e4.msg, "overlap"));
}

static void test_wrap_orientation_frames(void **state)
{
    (void)state;
    /* bottom run: identity; front, going up: local x -> +z, local z (towards wheels) -> -x */
    td_quat q0 = wrap_orientation(0.0);
    assert_close(q0.w, 1.0, 0, 1e-15);
    td_quat q = wrap_orientation(0.5 * TD_PI);
    td_vec3 x = quat_rotate(q, v3(1, 0, 0)), z = quat_rotate(q, v3(0, 0, 1)), y = quat_rotate(q, v3(0, 1, 0));
    assert_close(x.z, 1.0, 0, 1e-15);
    assert_close(z.x, -1.0, 0, 1e-15);
    assert_close(y.y, 1.0, 0, 1e-15);
}


/* The radius R on which a shoe chord p and a bushing chord g turn by exactly pi/4 together:
   2 asin(p/2R) + 2 asin(g/2R) = pi/4 (bisection; the turn falls as R grows). */
static double pitch_radius_for_eighth_turn(double p, double g)
{
    double lo = 0.5 * p, hi = 10.0 * p;
    for (int it = 0; it < 200; ++it) {
        double R = 0.5 * (lo + hi);
        if (2 * asin(p / (2 * R)) + 2 * asin(g / (2 * R)) > TD_PI / 4) lo = R; else hi = R;
    }
    return 0.5 * (lo + hi);
}

/* A two-wheel track whose sprocket pitch radius carries exactly 4 shoes and 4 stretched bushings
   per half turn (8 teeth): the belt then closes with q shoes on each straight when the centres are
   q links (pitch + stretch) apart (header comment), and the idler's two parallel strands pull it
   with exactly 2 F_t. */
static td_track_spec two_wheel_spec(double pretension, int q)
{
    td_track_spec s = td_track_spec_default();
    snprintf(s.name, sizeof s.name, "left");
    s.shoe = (td_shoe_spec){.count = 8 + 2 * q, .pitch = 0.072, .width = 0.15, .thickness = 0.0185,
                            .pin_depth = 0.00925, .mass = 0.86, .grouser_count = 1,
                            .grouser_height = 0.015, .grouser_length = 0.025, .lug_count = 1,
                            .lug_height = 0.025, .lug_length = 0.024, .lug_width = 0.03};
    s.bushing = (td_bushing_spec){.stiffness = 5e6, .damping = 500, .rot_stiffness = 10, .rot_damping = 1};
    s.pretension = pretension;
    double link = 0.072 + pretension / 5e6;
    double R = pitch_radius_for_eighth_turn(0.072, pretension / 5e6);
    s.sprocket = (td_sprocket_spec){.teeth = 8, .tooth_height = 0.015, .tooth_thickness = 0.016};
    s.tensioner = (td_tensioner_spec){.dir_x = -1, .dir_z = 0, .travel_min = -0.05, .travel_max = 0.2,
                                      .stiffness = 1e5, .damping = 1e3, .carrier_mass = 1.0};
    s.wheel_count = 2;
    /* a flat shoe whose inner face's middle rests on the rim has its pin markers at
       sqrt((r + pin_depth)^2 + (pitch/2)^2) = R */
    double r = sqrt(R * R - 0.25 * 0.072 * 0.072) - 0.00925;
    s.wheels[0] = (td_wheel_spec){.name = "sprocket", .role = TD_WHEEL_SPROCKET, .x = 0.3, .z = 0.15,
                                  .radius = r, .width = 0.04, .mass = 5};
    s.wheels[1] = (td_wheel_spec){.name = "idler", .role = TD_WHEEL_IDLER, .x = 0.3 - 0.9 * q * link,
                                  .z = 0.15, .radius = r, .width = 0.04, .mass = 3};
    return s;
}

static void test_layout_closes_stretched_chain(void **state)
{
    (void)state;
    double Ft = 1000.0;
    int q = 8;
    td_track_spec s = two_wheel_spec(Ft, q);
    td_track_layout L;
    td_error err = {0};
    assert_int_equal(track_layout(&s, &L, &err), TD_OK);
    double link = 0.072 + Ft / 5e6;
    assert_close(L.link, link, 1e-15, 0);
    /* the idler ends q links behind the sprocket */
    assert_close(s.wheels[0].x - L.circles[L.idler].x, q * link, 1e-9, 0);
    assert_close(L.travel, 0.1 * q * link, 1e-8, 0);
    /* every shoe is a chord of its pitch and every bushing one of its stretch F_t / k, on the
       wheels too (so each starts at F_t), and the last pin is the first one */
    for (int k = 0; k < s.shoe.count; ++k) {
        td_wrap_point a = wrap_path_point(&L.path, L.s_pin[k]), b = wrap_path_point(&L.path, L.s_front[k]);
        td_wrap_point c = wrap_path_point(&L.path, L.s_pin[k + 1]);
        assert_close(hypot(b.x - a.x, b.z - a.z), 0.072, 1e-10, 0);
        assert_close(hypot(c.x - b.x, c.z - b.z), Ft / 5e6, 1e-8, 0);
    }
    td_wrap_point first = wrap_path_point(&L.path, L.s_pin[0]);
    td_wrap_point last = wrap_path_point(&L.path, L.s_pin[s.shoe.count]);
    assert_close(hypot(last.x - first.x, last.z - first.z), 0.0, 0, 1e-8);
    /* two parallel strands: the spring holds 2 F_t */
    assert_close(L.preload, 2 * Ft, 1e-9, 0);
    /* the path starts where it arrives on the sprocket from the bottom run, at -pi/2, with shoe 0's
       back marker; the pin (middle of the last bushing's gap) is half a stretch before it on the
       straight, so the teeth are phased at -pi/2 - atan(g / 2R) */
    double g = Ft / 5e6;
    assert_close(L.tooth_phase, -0.5 * TD_PI - atan(0.5 * g / L.circles[0].r), 0, 1e-9);
    /* bottom-run shoes are level, moving forward; top-run shoes travel backwards */
    int bottom = 0, top = 0;
    for (int k = 0; k < s.shoe.count; ++k) {
        if (fabs(L.shoe[k].z - (0.15 - L.circles[0].r)) < 1e-9) { ++bottom; assert_close(cos(L.shoe[k].angle), 1.0, 0, 1e-9); }
        if (fabs(L.shoe[k].z - (0.15 + L.circles[0].r)) < 1e-9) { ++top; assert_close(cos(L.shoe[k].angle), -1.0, 0, 1e-9); }
    }
    assert_int_equal(bottom, q);
    assert_int_equal(top, q);
    /* the lowest point: grouser tips under the bottom run, (t - pin_depth) + grouser height below
       the pin line at z = 0.15 - r_pitch */
    assert_close(track_lowest_point(&s, &L), 0.15 - L.circles[0].r - (0.0185 - 0.00925) - 0.015, 0, 1e-12);
    track_layout_free(&L);
}

static void test_layout_rejects_bad_specs(void **state)
{
    (void)state;
    td_track_layout L;
    struct { const char *msg; int field; } cases[] = {
        {"a second sprocket ('sprocket' is one)", 0},
        {"tooth does not fit the 48.0 mm between guide lugs", 1},
        {"30.0 mm teeth 15.0 mm deep overlap the 24.0 mm guide lugs by 2.0 mm", 6},
        {"need a pitch radius of", 2},
        {"track 'left': track too short to wrap", 3},
        {"shoes.pin_depth: expected 0 to the thickness", 4},
        {"sprocket and idler overlap by", 5},
    };
    for (int i = 0; i < TD_COUNT(cases); ++i) {
        td_track_spec s = two_wheel_spec(1000.0, 8);
        switch (cases[i].field) {
        case 0: s.wheels[1].role = TD_WHEEL_SPROCKET; break;
        case 1: s.sprocket.tooth_thickness = 0.05; break;
        case 6: s.sprocket.tooth_thickness = 0.03; break;
        case 2: s.sprocket.teeth = 10; break;
        case 3: s.shoe.count = 20; s.tensioner.travel_min = 0.1; break;
        case 4: s.shoe.pin_depth = 0.02; break;
        case 5: s.tensioner.travel_min = -0.55; s.shoe.count = 10; break;
        }
        td_error err = {0};
        assert_int_equal(track_layout(&s, &L, &err), TD_ERR_INPUT);
        if (!strstr(err.msg, cases[i].msg)) print_error("got: %s\n", err.msg);
        assert_non_null(strstr(err.msg, cases[i].msg));
        track_layout_free(&L);
    }
}

static void test_shoe_parts_mass_properties(void **state)
{
    (void)state;
    td_track_spec s = two_wheel_spec(1000.0, 8);
    td_shape_spec parts[TD_SHOE_PARTS_MAX];
    /* the plate alone: a box, its centre pin_depth - t/2 above the pin line */
    s.shoe.grouser_count = 0;
    s.shoe.lug_count = 0;
    int n = track_shoe_parts(&s, parts);
    assert_int_equal(n, 1);
    td_vec3 c;
    td_mat3 I;
    track_parts_mass(parts, n, 0.6, &c, &I);
    double a = 0.072, b = 0.15, t = 0.0185, dp = 0.00925;
    assert_close(c.z, dp - 0.5 * t, 1e-12, 1e-15);
    assert_close(I.m[0][0], 0.6 / 12 * (b * b + t * t), 1e-12, 0);
    assert_close(I.m[1][1], 0.6 / 12 * (a * a + t * t), 1e-12, 0);
    assert_close(I.m[2][2], 0.6 / 12 * (a * a + b * b), 1e-12, 0);
    /* plate + grouser + lug: masses by volume, centre by moments, I_yy by parallel axes */
    s = two_wheel_spec(1000.0, 8);
    n = track_shoe_parts(&s, parts);
    assert_int_equal(n, 3);
    double M = 0.86;
    track_parts_mass(parts, n, M, &c, &I);
    double v[3] = {a * b * t, 0.025 * b * 0.015, 0.024 * 0.03 * 0.025};
    double z[3] = {dp - 0.5 * t, dp - t - 0.0075, dp + 0.0125};
    double lx[3] = {a, 0.025, 0.024}, lz[3] = {t, 0.015, 0.025};
    double V = v[0] + v[1] + v[2], zc = (v[0] * z[0] + v[1] * z[1] + v[2] * z[2]) / V, Iyy = 0;
    for (int i = 0; i < 3; ++i) {
        double m = M * v[i] / V;
        Iyy += m / 12 * (lx[i] * lx[i] + lz[i] * lz[i]) + m * (z[i] - zc) * (z[i] - zc);
    }
    assert_close(c.x, 0.0, 0, 1e-15);
    assert_close(c.z, zc, 1e-12, 0);
    assert_close(I.m[1][1], Iyy, 1e-12, 0);
    assert_close(I.m[0][2], 0.0, 0, 1e-15);
    /* filters: shoes never touch other shoes; the plate (part 0) meets ground and wheels, the
       grouser (outer face, part 1) only the ground, the lug (inner face, part 2) only wheels */
    for (int i = 0; i < n; ++i) {
        assert_true(parts[i].category == TD_CAT_SHOE);
        assert_true((parts[i].mask & TD_CAT_SHOE) == 0);
    }
    assert_true(parts[0].mask == (TD_CAT_GROUND | TD_CAT_WHEEL));
    assert_true(parts[1].mask == TD_CAT_GROUND);
    assert_true(parts[2].mask == TD_CAT_WHEEL);
}

static void test_sprocket_teeth_on_pin_angles(void **state)
{
    (void)state;
    td_track_spec s = two_wheel_spec(1000.0, 8);
    td_shape_spec parts[TD_WHEEL_PARTS_MAX];
    double phase = 0.3;
    int n = track_wheel_parts(&s, 0, phase, parts);
    assert_int_equal(n, 2 + 8);  /* two rims straddling the lugs, eight teeth */
    /* rims clear the lug by 10 % of its width on each side */
    assert_close(fabs(parts[0].local.p.y) - 0.5 * s.wheels[0].width, 0.5 * 0.03 * 1.2, 1e-12, 0);
    double rho = s.wheels[0].radius - 0.0075;  /* teeth centred half their height inside the rim */
    for (int j = 0; j < 8; ++j) {
        const td_shape_spec *k = &parts[2 + j];
        double th = phase + 2 * TD_PI * j / 8;
        assert_close(k->local.p.x, rho * cos(th), 0, 1e-14);
        assert_close(k->local.p.z, rho * sin(th), 0, 1e-14);
        td_vec3 radial = quat_rotate(k->local.q, v3(0, 0, 1));
        assert_close(radial.x, cos(th), 0, 1e-14);
        assert_close(radial.z, sin(th), 0, 1e-14);
        assert_true(k->mask == TD_CAT_SHOE);
    }
    /* a road wheel has only its rims */
    s.wheels[1].role = TD_WHEEL_ROAD;
    assert_int_equal(track_wheel_parts(&s, 1, phase, parts), 2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_wrap_two_equal_circles_length),
        cmocka_unit_test(test_wrap_unequal_circles_open_belt),
        cmocka_unit_test(test_wrap_triangle_and_collinear_rollers),
        cmocka_unit_test(test_wrap_rejects_overlap_with_amount),
        cmocka_unit_test(test_chain_links_are_chords_of_pitch),
        cmocka_unit_test(test_tension_travel_closes_polygon_chain),
        cmocka_unit_test(test_tension_rejects_short_and_long_tracks),
        cmocka_unit_test(test_wrap_orientation_frames),
        cmocka_unit_test(test_layout_closes_stretched_chain),
        cmocka_unit_test(test_layout_rejects_bad_specs),
        cmocka_unit_test(test_shoe_parts_mass_properties),
        cmocka_unit_test(test_sprocket_teeth_on_pin_angles),
    };
    return cmocka_run_group_tests_name("track", tests, NULL, NULL);
}

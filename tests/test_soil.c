/* tests/test_soil.c: the continuum soil (src/terrain/soil.c, kernels/terramechanics.h) against the
 * closed forms of terramechanics (docs/soil.md).
 *
 * Plates and tracks are boxes whose edges fall half-way between nodes (cell 20 mm), so the node
 * footprint is the plate exactly and the patch size b = 2A/P of the model is the plate's; the
 * tolerances come from what is left: the transient of a run to rest, the time step of a shear
 * displacement, the quadrature of a landing shoe.
 */
#include "test_util.h"

#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "mb/body.h"
#include "mb/track.h"
#include "terrain/soil.h"
#include "terrain/soil_presets.h"
#include "world_builders.h"

static td_soil_params preset(const char *name)
{
    int i = soil_preset_find(name);
    assert_true(i >= 0);
    return td_soil_presets[i].params;
}

/* a box body (dynamic or prescribed) of half extents hx, hy, hz at x */
static td_body_id add_box(td_world *w, const char *name, td_body_kind kind, double m, td_vec3 half, td_vec3 x)
{
    td_vec3 I = v3(m / 3.0 * (half.y * half.y + half.z * half.z), m / 3.0 * (half.x * half.x + half.z * half.z),
                   m / 3.0 * (half.x * half.x + half.y * half.y));
    td_body_id b = add_body(w, name, kind, m, I, x);
    td_shape_spec s = td_shape_spec_default(TD_SHAPE_BOX);
    s.u.box.half = half;
    s.material = 0;
    world_add_shape(w, b, &s);
    return b;
}

/* b: Bekker's plate width for every node (m), or 0: each patch's 2A/P */
static td_world *soil_world_b(td_integrator integrator, double dt, const td_soil_params *p, double b)
{
    td_world *w = world_new_with(dt, v3(0.0, 0.0, -9.81), integrator);
    td_material_spec m = {.name = "steel", .m = {.density = 7800.0, .youngs_modulus = 2e11, .poisson = 0.3}};
    world_add_material(w, &m);
    td_body_spec g = td_body_spec_default();
    snprintf(g.name, sizeof g.name, "ground");
    g.kind = TD_BODY_FIXED;
    world_add_body(w, &g);
    td_soil_spec s = td_soil_spec_default(p);
    s.x_min = -5.0, s.x_max = 10.0, s.y_min = -2.0, s.y_max = 2.0;
    s.plate_width = b;
    td_error err = {0};
    assert_int_equal(soil_attach(w, &s, &err), TD_OK);
    return w;
}

static td_world *soil_world(td_integrator integrator, double dt, const td_soil_params *p)
{
    return soil_world_b(integrator, dt, p, 0.0);
}

static void finalize(td_world *w)
{
    td_error err = {0};
    if (world_finalize(w, &err) != TD_OK) {
        print_error("%s\n", err.msg);
        fail();
    }
}

static void step(td_world *w, int n)
{
    td_error err = {0};
    for (int i = 0; i < n; ++i)
        if (world_step(w, &err) != TD_OK) {
            print_error("%s\n", err.msg);
            fail();
        }
}

/* 2A/P of a rectangle of nx by ny nodes */
static double patch_b(int nx, int ny, double h) { return 2.0 * nx * ny * h / (2.0 * (nx + ny)); }

/* ---- pressure-sinkage ---------------------------------------------------------------------------- */

/* A plate of nx x 49 nodes loaded by its weight to p = 50 kPa, run to rest through the world (the
   implicit integrator, so the soil's Jacobian carries Newton). The soil is made overdamped
   (R = 2e6 Pa s/m: tau = R / (dp/dz) = 0.3 s) so it creeps onto the loading curve without
   overshooting it; 4 s is 13 time constants, leaving e^-13 of the sinkage. */
static double plate_rest_sinkage(td_integrator integrator, int nx, double p, td_world **out, td_body_id *plate)
{
    td_soil_params sp = preset("wong_clayey_soil");
    sp.damping = 2e6;
    td_world *w = soil_world(integrator, 1e-3, &sp);
    const double h = 0.02;
    double a = nx * h, L = 49 * h, m = p * a * L / 9.81;
    *plate = add_box(w, "plate", TD_BODY_DYNAMIC, m, v3(0.5 * a, 0.5 * L, 0.01), v3(0.0, 0.0, 0.01));
    finalize(w);
    step(w, 4000);
    *out = w;
    return -(world_body_pose(w, *plate).p.z - 0.01);
}

static void test_soil_plate_sinkage_two_widths(void **state)
{
    (void)state;
    const double p = 50e3, h = 0.02;
    td_soil_params sp = preset("wong_clayey_soil");
    int widths[2] = {5, 13};
    for (int k = 0; k < 2; ++k) {
        td_world *w;
        td_body_id plate;
        double z = plate_rest_sinkage(TD_INTEGRATOR_IMPLICIT, widths[k], p, &w, &plate);
        double b = patch_b(widths[k], 49, h);
        double expected = pow(p / (sp.k_c / b + sp.k_phi), 1.0 / sp.n);
        print_message("plate %.2f m x 0.98 m (b = 2A/P = %.4f m) at %.0f kPa: sinkage %.6f mm, Bekker %.6f mm\n",
                      widths[k] * h, b, p * 1e-3, z * 1e3, expected * 1e3);
        assert_close(soil_shape_patch_b(w->terrain, 0), b, 1e-12, 0.0);
        assert_close(z, expected, 1e-4, 0.0);
        /* the rut the summary reports is the plastic part, the loaded sinkage less p / K_e; the fault
           bound by default the plate's longest edge */
        assert_close(soil_max_plastic_sinkage(w->terrain), expected - p / sp.K_e, 1e-4, 0.0);
        assert_close(soil_sinkage_bound(w->terrain), 49 * h, 1e-12, 0.0);
        world_destroy(w);
    }
}

/* Unloading to half the load runs up the line of slope K_e: the plate rises (p1 - p2)/K_e, and
   reloading brings it back to the same sinkage without any new plastic sinkage. */
static void test_soil_unloading_along_K_e(void **state)
{
    (void)state;
    const double p = 50e3;
    td_world *w;
    td_body_id plate;
    double z1 = plate_rest_sinkage(TD_INTEGRATOR_IMPLICIT, 5, p, &w, &plate);
    double zp1 = soil_sinkage_at(w->terrain, 0.0, 0.0);
    const td_soil_params *sp = soil_params(w->terrain);
    w->spec.gravity = v3(0.0, 0.0, -0.5 * 9.81);
    step(w, 1000);
    double z2 = -(world_body_pose(w, plate).p.z - 0.01);
    double rise = z1 - z2, expected = 0.5 * p / sp->K_e;
    print_message("unloading 50 -> 25 kPa: rises %.4f um, (p1 - p2)/K_e = %.4f um; plastic sinkage %.6f mm\n", rise * 1e6,
                  expected * 1e6, zp1 * 1e3);
    assert_close(rise, expected, 1e-3, 0.0);
    assert_close(zp1, z1 - p / sp->K_e, 1e-6, 0.0);
    w->spec.gravity = v3(0.0, 0.0, -9.81);
    step(w, 1000);
    double z3 = -(world_body_pose(w, plate).p.z - 0.01);
    /* the first run stopped e^-13 short of rest (~1e-8 m): reloading may finish that creep */
    assert_close(z3, z1, 0.0, 2e-8);
    assert_close(soil_sinkage_at(w->terrain, 0.0, 0.0), zp1, 0.0, 2e-8);
    world_destroy(w);
}

/* Ruts remember: lifted off and set down again on its rut, the same plate under the same load
   sinks only the elastic p/K_e below the rut's surface, against the whole Bekker sinkage the
   first time. Explicit steps here (the soil's hook there), so that the lift is a plain state
   change (the implicit step would carry its BDF2 history across it); dt = 1e-3 s is inside their
   limit (K_e A = 2e7 N/m on 510 kg: omega dt = 0.2; R A dt / m = 0.4). */
static void test_soil_rut_memory_second_pass_sinks_less(void **state)
{
    (void)state;
    const double p = 50e3;
    td_world *w;
    td_body_id plate;
    double z1 = plate_rest_sinkage(TD_INTEGRATOR_EXPLICIT, 5, p, &w, &plate);
    double zp1 = soil_sinkage_at(w->terrain, 0.0, 0.0);
    /* lift it off the soil, let the soil forget nothing, set it down at the rut's surface */
    w->state[plate.index].x.z = 0.1;
    w->state[plate.index].v = v3_zero();
    step(w, 5);
    w->state[plate.index].x.z = 0.01 - zp1;
    w->state[plate.index].v = v3_zero();
    step(w, 3000);
    double z2 = -(world_body_pose(w, plate).p.z - 0.01);
    double first = z1, second = z2 - zp1;
    const td_soil_params *sp = soil_params(w->terrain);
    print_message("first pass sinks %.4f mm, second pass %.4f mm below the rut (p/K_e = %.4f mm)\n", first * 1e3,
                  second * 1e3, p / sp->K_e * 1e3);
    assert_true(second < 0.1 * first);
    assert_close(second, p / sp->K_e, 1e-3, 0.0);
    assert_close(soil_sinkage_at(w->terrain, 0.0, 0.0), zp1, 0.0, 2e-8);
    world_destroy(w);
}

/* ---- the rigid track ------------------------------------------------------------------------------ */

/* A kinematic track: shoes of Ls x B (prescribed boxes) that land at the front of a contact
   patch of length l = N Ls and slide back over the ground at the slip speed i V_t while the
   patch moves on at V = (1 - i) V_t; shoe e lands at t_e = e Ls / V_t, leaves after l / V_t. */
typedef struct kin_track {
    td_world *w;
    int n;             /* shoes in contact */
    double Ls, B;      /* m  shoe length, width */
    double z0;         /* m  sinkage of the shoes in contact */
    double Vt;         /* m/s track speed */
} kin_track;

static kin_track kin_track_new(const td_soil_params *p, int n, double Ls, double B, double z0)
{
    kin_track k = {soil_world(TD_INTEGRATOR_EXPLICIT, 1e-3, p), n, Ls, B, z0, 1.0};
    for (int i = 0; i <= n; ++i) {
        char name[32];
        snprintf(name, sizeof name, "shoe_%d", i);
        add_box(k.w, name, TD_BODY_PRESCRIBED, 5.0, v3(0.5 * Ls, 0.5 * B, 0.01), v3(0.0, 0.0, 1.0 + i));
    }
    finalize(k.w);
    return k;
}

/* Poses at time t for slip i; returns the soil's x and z forces summed over the shoes. */
static void kin_track_set(kin_track *k, double t, double slip, double dt, double *fx, double *fz)
{
    const double V = (1.0 - slip) * k->Vt, vs = -slip * k->Vt;
    long last = (long)floor(t * k->Vt / k->Ls + 1e-9);
    for (int i = 1; i <= k->n + 1; ++i) {
        td_body_state *s = &k->w->state[i];
        s->x = v3(-10.0 * i, 0.0, 5.0);  /* out of contact */
        s->v = v3_zero();
        s->w = v3_zero();
        s->q = quat_identity();
    }
    for (long e = last; e > last - k->n && e >= 0; --e) {
        double te = e * k->Ls / k->Vt;
        double front = V * te + vs * (t - te);
        td_body_state *s = &k->w->state[1 + (int)(e % (k->n + 1))];
        /* centre: half a cell off the node lines across, so the 0.5 m width covers 25 nodes */
        s->x = v3(front - 0.5 * k->Ls, 0.0, 0.01 - k->z0);
        s->v = v3(vs, 0.0, 0.0);
    }
    body_clear_loads(k->w);
    soil_evaluate(k->w->terrain, k->w, dt, false);
    td_error err = {0};
    assert_int_equal(soil_commit(k->w->terrain, k->w, &err), TD_OK);
    *fx = *fz = 0.0;
    for (int i = 1; i <= k->n + 1; ++i) *fx += k->w->load[i].force.x, *fz += k->w->load[i].force.z;
}

/* Wong, Theory of Ground Vehicles, ch. 3: a rigid track of contact length l under uniform
   pressure develops F = (A c + W tan phi)[1 - K/(i l)(1 - e^(-i l/K))] at slip i, the shear
   displacement growing as i x from the front. Here each shoe's j grows from its landing (per shoe,
   as the soil keeps it), and over one shoe period the shoes' j sweep [0, l] i uniformly, so the
   period-mean thrust is Wong's integral; the time step (2 mm of track travel against 100 mm
   shoes) leaves a bias of about V_t dt / l in j. W and A are the run's own (p uniform). */
static void test_soil_wong_drawbar_pull_versus_slip(void **state)
{
    (void)state;
    td_soil_params sp = preset("wong_clayey_soil");
    sp.K = 0.05;
    sp.damping = 0.0;
    const int N = 20;
    const double Ls = 0.1, B = 0.5, z0 = 0.02, dt = 2e-3, l = N * Ls;
    const double slips[5] = {0.02, 0.05, 0.1, 0.2, 0.5};
    for (int k = 0; k < 5; ++k) {
        kin_track t = kin_track_new(&sp, N, Ls, B, z0);
        const double i = slips[k], period = Ls / t.Vt;
        int warm = (int)lround((N + 1) * period / dt), meas = (int)lround(2 * period / dt);
        double fx, fz, sfx = 0.0, sfz = 0.0, area = 0.0;
        for (int s = 0; s < warm + meas; ++s) {
            kin_track_set(&t, s * dt, i, dt, &fx, &fz);
            if (s >= warm) sfx += fx, sfz += fz, area += soil_stats(t.w->terrain).contact_nodes * 0.02 * 0.02;
        }
        double F = sfx / meas, W = sfz / meas, A = area / meas;
        double wong = (A * sp.c + W * tan(sp.phi)) * (1.0 - sp.K / (i * l) * (1.0 - exp(-i * l / sp.K)));
        print_message("slip %.2f: thrust %.2f N, Wong %.2f N (W = %.1f N on %.3f m^2)\n", i, F, wong, W, A);
        assert_close(F, wong, 0.01, 0.0);
        world_destroy(t.w);
    }
}

/* Bekker's compaction resistance: making a rut of depth z and width b costs per unit length the
   work R_c = b k z^(n+1)/(n+1), k = k_c/b_p + k_phi (b_p the patch's size). A shoe landing at the
   front of a 10-shoe track pressed to z0 does that work over its length Ls: the test lowers it in
   400 steps and adds up F dz (trapezoids; error ~ M^-1.5 for z^0.5). */
static void test_soil_compaction_resistance_of_a_rigid_track(void **state)
{
    (void)state;
    td_soil_params sp = preset("wong_clayey_soil");
    sp.damping = 0.0;
    sp.reg_depth = 1e-7;
    const int N = 10, M = 400;
    const double Ls = 0.2, B = 0.5, z0 = 0.03, h = 0.02;
    kin_track t = kin_track_new(&sp, N + 1, Ls, B, z0);
    /* N shoes at z0 behind x = 0 (edges half-way between nodes), the landing one ahead */
    for (int i = 1; i <= N + 2; ++i) t.w->state[i].x = v3(-10.0 * i, 0.0, 5.0), t.w->state[i].v = v3_zero();
    for (int i = 0; i < N; ++i) t.w->state[1 + i].x = v3(0.01 - 0.5 * Ls - i * Ls, 0.0, 0.01 - z0);
    double fx, fz, work = 0.0, f_prev = 0.0;
    td_error err = {0};
    body_clear_loads(t.w);
    soil_evaluate(t.w->terrain, t.w, 1e-3, false);
    assert_int_equal(soil_commit(t.w->terrain, t.w, &err), TD_OK);
    for (int s = 0; s <= M; ++s) {
        double z = z0 * s / M;
        t.w->state[N + 1].x = v3(0.01 + 0.5 * Ls, 0.0, 0.01 - z);
        body_clear_loads(t.w);
        soil_evaluate(t.w->terrain, t.w, 1e-3, false);
        assert_int_equal(soil_commit(t.w->terrain, t.w, &err), TD_OK);
        fz = t.w->load[N + 1].force.z;
        if (s > 0) work += 0.5 * (fz + f_prev) * z0 / M;
        f_prev = fz;
        (void)fx;
    }
    double bp = patch_b((N + 1) * 10, 25, h);
    double k = sp.k_c / bp + sp.k_phi;
    double Rc = B * k * pow(z0, sp.n + 1.0) / (sp.n + 1.0);
    print_message("compaction resistance: %.2f N (work %.3f J over %.2f m), Bekker %.2f N (b_patch %.4f m)\n",
                  work / Ls, work, Ls, Rc, bp);
    assert_close(soil_shape_patch_b(t.w->terrain, N), bp, 1e-12, 0.0);
    assert_close(work / Ls, Rc, 2e-3, 0.0);
    world_destroy(t.w);
}

/* The Janosi-Hanamoto curve of a plate sheared at constant speed at sinkage z0: F = -(A c + W tan
   phi)(1 - e^(-j/K)) against the motion, j the plate's travel since it entered the soil, at every
   step (the law is exact along a one-way path). Reversed (direction-aware), the shear first
   unloads along the steep line g = f_m - delta/K_u (K_u = 0.1 K) through zero, then builds up the
   other way to the curve at the path length, +(A c + W tan phi) f(j_m + delta). Lifted out of the
   soil and set down again, the shear starts afresh. */
static void test_soil_janosi_curve_of_a_sheared_plate(void **state)
{
    (void)state;
    td_soil_params sp = preset("wong_clayey_soil");
    sp.damping = 0.0;
    kin_track t = kin_track_new(&sp, 1, 0.3, 0.5, 0.02);
    td_body_state *s = &t.w->state[1];
    const double u = 0.01, dt = 0.01, step = u * dt, Ku = TD_JANOSI_UNLOAD * sp.K;  /* 0.1 mm a step */
    const int n_out = 1000;                                                        /* 0.1 m out */
    td_error err = {0};
    int checked_line = 0;
    for (int pass = 0; pass < 2; ++pass) {
        double f_m = 0.0;
        for (int k = 0; k < 2 * n_out; ++k) {
            bool out = k < n_out;
            double x = out ? step * (k + 1) : step * (2 * n_out - k - 1);
            s->x = v3(0.01 + x, 0.0, 0.01 - 0.02);
            s->v = v3(out ? u : -u, 0.0, 0.0);
            body_clear_loads(t.w);
            soil_evaluate(t.w->terrain, t.w, dt, false);
            assert_int_equal(soil_commit(t.w->terrain, t.w, &err), TD_OK);
            double g[2];
            double j = soil_shape_shear(t.w->terrain, 0, g);
            double W = t.w->load[1].force.z, A = soil_stats(t.w->terrain).contact_nodes * 4e-4;
            double S = A * sp.c + W * tan(sp.phi), F = t.w->load[1].force.x;
            assert_close(j, step * (k + 1), 1e-9, 0.0);  /* the path, out and back */
            double f = 1.0 - exp(-j / sp.K);
            if (out) {
                assert_close(F, -S * f, 1e-9, 0.0);
                f_m = f;
            } else {
                double delta = step * (k - n_out + 1);
                if (delta < Ku * f_m) {
                    assert_close(F, -S * (f_m - delta / Ku), 1e-9, 1e-9 * S), ++checked_line;
                } else if (delta > 2.0 * Ku * (1.0 + f_m)) {
                    assert_close(F, S * f, 1e-9, 0.0);
                }
            }
            if (k == n_out / 4 || k == n_out - 1 || k == n_out + 5 || k == 2 * n_out - 1)
                print_message("pass %d: x %.4f m, path %.4f m, F_x %.2f N (strength %.2f N, f(j) %.4f)\n", pass + 1, x, j,
                              F, S, f);
        }
        /* out of the soil: the shear state resets */
        s->x = v3(0.01, 0.0, 0.5);
        body_clear_loads(t.w);
        soil_evaluate(t.w->terrain, t.w, dt, false);
        assert_int_equal(soil_commit(t.w->terrain, t.w, &err), TD_OK);
        double g[2];
        assert_true(soil_shape_shear(t.w->terrain, 0, g) == 0.0 && g[0] == 0.0 && g[1] == 0.0);
    }
    assert_true(checked_line >= 2 * 9);  /* K_u f_m = 1 mm of the line, at 0.1 mm steps, twice */
    world_destroy(t.w);
}

/* Bulldozing on: a plate pressed down in 50 steps piles the share of the volume it displaced on
   the ring of nodes around its footprint, so the soil volume is kept to rounding (share 1), and
   the pile's top then loads as virgin soil. Off (the default), nothing is piled. */
static void test_soil_bulldozing_piles_the_displaced_volume(void **state)
{
    (void)state;
    for (int on = 0; on < 2; ++on) {
        td_soil_params sp = preset("wong_clayey_soil");
        sp.damping = 0.0;
        td_world *w = world_new_with(1e-3, v3(0.0, 0.0, -9.81), TD_INTEGRATOR_EXPLICIT);
        td_material_spec m = {.name = "steel", .m = {.density = 7800.0, .youngs_modulus = 2e11, .poisson = 0.3}};
        world_add_material(w, &m);
        td_soil_spec ss = td_soil_spec_default(&sp);
        ss.x_min = -1.0, ss.x_max = 1.0, ss.y_min = -1.0, ss.y_max = 1.0;
        ss.bulldozing = on ? 1.0 : 0.0;
        td_error err = {0};
        assert_int_equal(soil_attach(w, &ss, &err), TD_OK);
        td_body_id plate = add_box(w, "plate", TD_BODY_PRESCRIBED, 5.0, v3(0.05, 0.09, 0.01), v3(0.0, 0.0, 0.5));
        finalize(w);
        for (int k = 1; k <= 50; ++k) {
            w->state[plate.index].x = v3(0.0, 0.0, 0.01 - 0.02 * k / 50.0);
            body_clear_loads(w);
            soil_evaluate(w->terrain, w, 1e-3, false);
            assert_int_equal(soil_commit(w->terrain, w, &err), TD_OK);
        }
        const double h = 0.02;
        double under = 0.0, ring = 0.0, elsewhere = 0.0;
        for (int iy = -20; iy <= 20; ++iy)
            for (int ix = -20; ix <= 20; ++ix) {
                double zp = soil_sinkage_at(w->terrain, ix * h, iy * h);
                bool in = abs(ix) <= 2 && abs(iy) <= 4;
                bool next = !in && ((abs(ix) == 3 && abs(iy) <= 4) || (abs(iy) == 5 && abs(ix) <= 2));
                if (in) under += zp * h * h;
                else if (next) ring += -zp * h * h;
                else elsewhere += fabs(zp);
            }
        print_message("bulldozing %s: pressed %.4g m^3 under the plate, piled %.4g m^3 on the ring\n", on ? "on" : "off",
                      under, ring);
        assert_true(under > 0.0);
        assert_close(ring, on ? under : 0.0, 1e-12, 1e-15);
        assert_true(elsewhere == 0.0);
        world_destroy(w);
    }
}

/* ---- the Jacobian ---------------------------------------------------------------------------------- */

static void soil_wrench(td_world *w, int body, double out[6])
{
    memset(w->load, 0, (size_t)w->body_count * sizeof *w->load);
    soil_evaluate(w->terrain, w, 1e-3, false);
    td_vec3 f = w->load[body].force, t = w->load[body].torque;
    out[0] = f.x, out[1] = f.y, out[2] = f.z, out[3] = t.x, out[4] = t.y, out[5] = t.z;
}

/* The soil's pair Jacobian of a tilted, moving, sunk box against central differences of its
   wrench over the 12 coordinates (position, small world rotation, velocity, angular velocity),
   on both branches (fresh soil: plastic; after a commit and a small lift: elastic), with
   damping and shear. The difference step 1e-7 keeps every node on its branch and footprint; the
   differences' own error is ~1e-7 of the entries. */
static void test_soil_jacobian_matches_central_differences(void **state)
{
    (void)state;
    td_soil_params sp = preset("wong_clayey_soil");
    sp.K = 0.02;
    td_world *w = soil_world(TD_INTEGRATOR_IMPLICIT, 1e-3, &sp);
    td_body_id box = add_box(w, "box", TD_BODY_DYNAMIC, 50.0, v3(0.151, 0.093, 0.05), v3(0.0031, 0.0017, 0.05 - 0.02));
    finalize(w);
    td_body_state *s = &w->state[box.index];
    s->q = quat_normalize(quat_mul(quat_from_axis_angle(v3(0.3, 1.0, 0.1), 0.05), quat_from_axis_angle(v3(0, 0, 1), 0.2)));
    s->v = v3(0.3, -0.1, -0.05);
    s->w = v3(0.2, 0.4, -0.3);
    td_error err = {0};
    for (int branch = 0; branch < 2; ++branch) {
        if (branch == 1) {
            memset(w->load, 0, (size_t)w->body_count * sizeof *w->load);
            soil_evaluate(w->terrain, w, 1e-3, false);
            assert_int_equal(soil_commit(w->terrain, w, &err), TD_OK);
            s->x.z += 2e-5;  /* 20 um up: the elastic line */
        }
        memset(w->load, 0, (size_t)w->body_count * sizeof *w->load);
        soil_evaluate(w->terrain, w, 1e-3, true);
        assert_int_equal(soil_jacobian_count(w->terrain), 1);
        td_pair_jacobian J = *soil_jacobian(w->terrain, 0);
        double worst = 0.0, scale = 0.0;
        for (int c = 0; c < 12; ++c) {
            td_body_state s0 = *s;
            double plus[6], minus[6];
            const double e = 1e-7;
            for (int sign = 0; sign < 2; ++sign) {
                double d = sign == 0 ? e : -e;
                *s = s0;
                td_vec3 u = v3(c % 3 == 0, c % 3 == 1, c % 3 == 2);
                if (c < 3) s->x = v3_madd(s->x, u, d);
                else if (c < 6) s->q = quat_normalize(quat_integrate(s->q, u, d));
                else if (c < 9) s->v = v3_madd(s->v, u, d);
                else s->w = v3_madd(s->w, u, d);
                soil_wrench(w, box.index, sign == 0 ? plus : minus);
            }
            *s = s0;
            for (int r = 0; r < 6; ++r) {
                double fd = (plus[r] - minus[r]) / (2.0 * e);
                double an = c < 6 ? J.K[r][c] : J.D[r][c - 6];
                worst = fmax(worst, fabs(fd - an));
                scale = fmax(scale, fabs(an));
                if (!(fabs(fd - an) <= 1e-5 * fabs(fd) + 1.0)) {  /* 1 N/m, N*s/m: against entries of 1e4 ... 1e7 */
                    print_error("branch %d: d(row %d)/d(col %d): analytic %.9g, differences %.9g\n", branch, r, c, an, fd);
                    fail();
                }
            }
        }
        print_message("%s branch: worst |J - central differences| %.3g against entries up to %.3g\n",
                      branch ? "elastic" : "plastic", worst, scale);
    }
    world_destroy(w);
}

/* ---- threads ---------------------------------------------------------------------------------------- */

/* a dynamic box that touches only the soil (not the other boxes), tilted by tilt (rad) about a
   fixed skew axis, moving at v and turning at wz (rad/s) about the vertical */
static void add_moving_box(td_world *w, const char *name, double m, td_vec3 half, td_vec3 x, double tilt, td_vec3 v, double wz)
{
    td_body_id b = add_box(w, name, TD_BODY_DYNAMIC, m, half, x);
    w->shapes[w->shape_count - 1].geom.category = TD_CAT_SHOE;
    w->shapes[w->shape_count - 1].geom.mask = TD_CAT_GROUND;
    w->state[b.index].q = quat_from_axis_angle(v3(0.2, 1.0, 0.3), tilt);
    w->state[b.index].v = v;
    w->state[b.index].w = v3(0.0, 0.0, wz);
}

/* Finalizes w, runs it 200 steps, keeps its bodies' states (and, when asked, its integrator's
   report and the soil's contact nodes) and destroys it. */
static void run_and_keep(td_world *w, td_body_state *out, int *count, td_integrator_report *report, int *contact)
{
    finalize(w);
    step(w, 200);
    if (report) *report = world_integrator_report(w);
    if (contact) *contact = soil_stats(w->terrain).contact_nodes;
    *count = w->body_count;
    memcpy(out, w->state, (size_t)w->body_count * sizeof *out);
    world_destroy(w);
}

static void run_boxes(int threads, td_body_state *out, int *count, int *contact)
{
    omp_set_num_threads(threads);
    td_soil_params sp = preset("sandy_loam");
    td_world *w = soil_world(TD_INTEGRATOR_IMPLICIT, 1e-3, &sp);
    for (int i = 0; i < 12; ++i) {
        char name[32];
        snprintf(name, sizeof name, "box_%d", i);
        /* 300-460 nodes each: ~4500 in contact, above SOIL_PARALLEL_NODES, so the threads run */
        add_moving_box(w, name, 80.0 + i, v3(0.2 + 0.01 * i, 0.15, 0.03), v3(0.8 * (i % 4), 0.5 * (i / 4), 0.03 - 0.0002 * i),
                       0.002 * i, v3(0.1 * (i % 3), -0.05 * (i % 2), 0.0), 0.3 * (i % 5));
    }
    run_and_keep(w, out, count, NULL, contact);
}

static void test_soil_one_and_two_threads_same_bits(void **state)
{
    (void)state;
    td_body_state a[16], b[16];
    int na, nb, ca, cb;
    run_boxes(1, a, &na, &ca);
    run_boxes(2, b, &nb, &cb);
    omp_set_num_threads(1);
    assert_int_equal(na, nb);
    print_message("12 boxes on sandy loam, 200 implicit steps, %d contact nodes: box_0 at z = %.9f m on 1 thread, %.9f m on 2\n",
                  ca, a[1].x.z, b[1].x.z);
    assert_true(ca >= 2048 && ca == cb);
    assert_true(a[1].x.z < 0.03);  /* it sank */
    assert_memory_equal(a, b, (size_t)na * sizeof *a);
}

/* ---- Newton with the soil linearised ---------------------------------------------------------------- */

/* Newton's soil evaluated at every iteration or linearised between evaluations (soil_update): both
   accept a substep only where a correction with the soil's true loads is within the tolerance, so
   they solve the same equations and part by the tolerance's order, where the equations have one
   solution and are the same. Two things would make them differ whatever the tolerance, so these
   plates avoid them:
   - a node entering or leaving a footprint is a jump in the loads, and the discrete equations can
     then have a root on either side (12 boxes sliding over nodes parted by 2e-6 m/s at one step at
     any tolerance): these plates keep their nodes, with edges half a cell from the node lines and
     slow enough to stay within that half cell over the run;
   - a labelled b (2A/P of the patch) is held over a step from the step's first evaluation, which
     the linearised iterations make at a later iterate: b is given here.
   They sink (nodes yield), rock (some unload along K_e), slide and turn (the Janosi shear). */
static void run_plates(int mode, double tol, td_body_state *out, int *count, td_integrator_report *report)
{
    omp_set_num_threads(1);
    td_soil_params sp = preset("sandy_loam");
    td_world *w = soil_world_b(TD_INTEGRATOR_IMPLICIT, 1e-3, &sp, 0.2);
    w->spec.implicit.tolerance = tol;
    w->spec.implicit.soil_update = mode;
    const double h = 0.02;  /* the soil's cell */
    for (int i = 0; i < 8; ++i) {
        char name[32];
        snprintf(name, sizeof name, "plate_%d", i);
        int nx = 11 + 2 * (i % 3), ny = 7 + 2 * (i % 2);
        /* at most 8 mm in 0.2 s, and 2 mm at the far corner from turning: within the half cell */
        add_moving_box(w, name, 20.0 + 3.0 * i, v3(0.5 * nx * h, 0.5 * ny * h, 0.03),
                       v3(40 * h * (i % 4), 25 * h * (i / 4), 0.03 - 0.0002 * i), 0.002 * i,
                       v3(0.02 * (i % 3), -0.01 * (i % 2), 0.0), 0.02 * (i % 3));
    }
    run_and_keep(w, out, count, report, NULL);
}

static void test_soil_linearised_between_evaluations_solves_the_same_steps(void **state)
{
    (void)state;
    const double tol = 1e-9;
    td_body_state a[16], b[16];
    int na, nb;
    td_integrator_report ra, rb;
    run_plates(TD_SOIL_UPDATE_EVERY, tol, a, &na, &ra);
    run_plates(TD_SOIL_UPDATE_CONVERGED, tol, b, &nb, &rb);
    assert_int_equal(na, nb);
    double dx = 0.0, dv = 0.0, sink = 0.0;
    for (int i = 1; i < na; ++i) {
        dx = fmax(dx, v3_len(v3_sub(a[i].x, b[i].x)));
        dv = fmax(dv, v3_len(v3_sub(a[i].v, b[i].v)));
        sink = fmax(sink, 0.03 - a[i].x.z);
    }
    print_message("8 plates, 200 steps at %g m/s: every iteration %lld soil evaluations in %lld iterations, linearised "
                  "%lld in %lld; deepest %.3f mm; the runs part by %.3g m and %.3g m/s\n",
                  tol, (long long)ra.soil_evaluations, (long long)ra.iterations, (long long)rb.soil_evaluations,
                  (long long)rb.iterations, sink * 1e3, dx, dv);
    assert_true(sink > 1e-3);  /* they sank into the soil */
    assert_int_equal(ra.substeps, rb.substeps);
    /* each step's solution within a tolerance or so of the other's, the differences carried on:
       200 steps of tol in velocity, and that over the run's 0.2 s in position */
    assert_true(dv <= 200 * tol);
    assert_true(dx <= 200 * tol * 0.2);
    assert_true(rb.soil_evaluations < ra.soil_evaluations);
}

/* ---- input ------------------------------------------------------------------------------------------ */

static void test_soil_check_refuses_bad_parameters(void **state)
{
    (void)state;
    td_soil_params sp = preset("clayey_soil");
    td_soil_spec s = td_soil_spec_default(&sp);
    td_error err = {0};
    assert_int_equal(soil_check(&s, &err), TD_OK);
    s.params.n = 0.0;
    assert_int_equal(soil_check(&s, &err), TD_ERR_INPUT);
    assert_non_null(strstr(err.msg, "n: expected a positive"));
    s = td_soil_spec_default(&sp);
    s.cell = 0.001;  /* 1 mm over 100 m x 20 m: 2e9 nodes */
    err = (td_error){0};
    assert_int_equal(soil_check(&s, &err), TD_ERR_INPUT);
    print_message("%s\n", err.msg);
    assert_non_null(strstr(err.msg, "memory_limit: the soil grid of 100001 x 20001 nodes"));
}

/* The four road types hold the analytic model's numbers (tension.c reads them from here) and the
   named Wong and Table 1 soils theirs. */
static void test_soil_presets_hold_the_published_values(void **state)
{
    (void)state;
    td_soil_params c = preset("clayey_soil"), d = preset("deep_sea_clay"), wc = preset("wong_clayey_soil");
    td_soil_params ls = preset("lete_sand"), hc = preset("heavy_clay"), sd = preset("solid");
    assert_memory_equal(&c, &d, sizeof c);
    assert_true(sd.is_rigid == 1.0 && c.is_rigid == 0.0);
    assert_close(c.k_c, 21067.0, 1e-15, 0.0);
    assert_close(c.k_phi, 66.0, 1e-15, 0.0);
    assert_close(c.n, 0.463, 1e-15, 0.0);
    assert_close(c.K, 0.055, 1e-15, 0.0);
    assert_close(wc.k_c, 13.19e3, 1e-15, 0.0);
    assert_close(wc.k_phi, 692.15e3, 1e-15, 0.0);
    assert_close(wc.n, 0.5, 0.0, 0.0);
    assert_close(wc.c, 4.14e3, 1e-15, 0.0);
    assert_close(wc.phi * 180.0 / TD_PI, 13.0, 1e-12, 0.0);
    assert_close(ls.k_c, 102e3, 0.0, 0.0);
    assert_close(ls.k_phi, 5301e3, 0.0, 0.0);
    assert_close(ls.n, 0.79, 0.0, 0.0);
    assert_close(hc.n, 0.13, 0.0, 0.0);
    assert_int_equal(soil_preset_find("no_such_soil"), -1);
}

/* kernels' soil_pow against pow() over the sinkages that occur (1e-8 ... 10 m, log-uniform) at the
   presets' exponents and beyond: held to 1e-15 relative (measured 4.4e-16, two units in the last
   place; kernels/terramechanics.h); zero, subnormal and huge z and n > 6 go to pow() itself. */
static void test_soil_pow_matches_libm(void **state)
{
    (void)state;
    const double ns[] = {0.13, 0.463, 0.5, 0.7, 0.79, 1.1, 1.5, 3.0, 6.0};
    uint64_t r = 12345;
    double worst_all = 0.0;
    for (size_t q = 0; q < sizeof ns / sizeof ns[0]; ++q) {
        td_soil_pow pw;
        soil_pow_init(&pw, ns[q]);
        double worst = 0.0;
        for (int i = 0; i < 1000000; ++i) {
            r = r * 6364136223846793005ull + 1442695040888963407ull;
            double z = pow(10.0, -8.0 + 9.0 * (double)(r >> 11) / 9007199254740992.0);
            double e = fabs(soil_pow(&pw, z) / pow(z, ns[q]) - 1.0);
            if (e > worst) worst = e;
        }
        print_message("n = %g: worst relative difference from pow() %.3g over 1e6 z in [1e-8, 10] m\n", ns[q], worst);
        if (worst > worst_all) worst_all = worst;
    }
    assert_true(worst_all <= 1e-15);
    td_soil_pow pw;
    soil_pow_init(&pw, 0.463);
    assert_true(soil_pow(&pw, 0.0) == pow(0.0, 0.463));
    assert_true(soil_pow(&pw, 1e-310) == pow(1e-310, 0.463));
    assert_true(soil_pow(&pw, 1e30) == pow(1e30, 0.463));
    soil_pow_init(&pw, 7.5);
    assert_true(soil_pow(&pw, 0.02) == pow(0.02, 7.5));
}

static double rand01(uint64_t *r)
{
    *r = *r * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(*r >> 11) / 9007199254740992.0;
}

/* kernels' closed-form box rows (soil_box_row, what the footprint runs) against the vertical ray
   soil_ray_box node by node: random boxes at random attitudes, square ones and ones tilted by
   1e-13 rad (the flat-axis branch) included: the same nodes hit, by the same face, at the same
   height to 1e-12 m. */
static void test_soil_box_rows_match_the_ray(void **state)
{
    (void)state;
    uint64_t r = 777;
#define TD_RAND() rand01(&r)
    const double h = 0.02;
    int hits = 0, nodes = 0;
    double worst = 0.0;
    for (int trial = 0; trial < 400; ++trial) {
        double hx = 0.02 + 0.3 * TD_RAND(), hy = 0.01 + 0.3 * TD_RAND(), hz = 0.005 + 0.05 * TD_RAND();
        double cx = -1.0 + 2.0 * TD_RAND(), cy = -1.0 + 2.0 * TD_RAND(), cz = 0.1 * TD_RAND();
        td_vec3 half = v3(hx, hy, hz), c = v3(cx, cy, cz);
        td_quat q;
        int kind = trial % 4;
        if (kind == 0) q = quat_identity();
        else if (kind == 1) q = quat_from_axis_angle(v3(0.0, 1.0, 0.0), 1e-13 * (TD_RAND() - 0.5));
        else if (kind == 2) q = quat_from_axis_angle(v3(0.0, 1.0, 0.0), 0.6 * (TD_RAND() - 0.5));
        else {
            double a = TD_RAND() - 0.5, b = TD_RAND() - 0.5, cc = TD_RAND() - 0.5, d = TD_RAND() - 0.5;
            q = quat_normalize(quat(a, b, cc, d));
        }
        td_mat3 R = quat_to_mat3(q);
        td_soil_box_rays br = soil_box_rays(c, R, half);
        int32_t ix0 = (int32_t)floor((c.x - 0.7) / h), iy0 = (int32_t)floor((c.y - 0.7) / h);
        enum { N = 72 };
        for (int iy = 0; iy < N; ++iy) {
            double wz[N];
            int32_t ws[N];
            td_vec3 wn[N];
            for (int i = 0; i < N; ++i) wz[i] = INFINITY, ws[i] = -1;
            soil_box_row(&br, ix0, h, N, (iy0 + iy) * h, wz, ws, wn, 5);
            for (int i = 0; i < N; ++i) {
                td_soil_hit hit;
                int is_hit = soil_ray_box(c, R, half, (ix0 + i) * h, (iy0 + iy) * h, &hit) && hit.n.z < -1e-9;
                ++nodes;
                assert_int_equal(is_hit, ws[i] == 5);
                if (!is_hit) continue;
                ++hits;
                double e = fabs(wz[i] - hit.z);
                if (e > worst) worst = e;
                assert_true(v3_len(v3_sub(wn[i], hit.n)) < 1e-15);
            }
        }
    }
#undef TD_RAND
    print_message("%d of %d nodes hit, worst height difference %.3g m\n", hits, nodes, worst);
    assert_true(hits > 50000);
    assert_true(worst <= 1e-12);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_soil_plate_sinkage_two_widths),
        cmocka_unit_test(test_soil_unloading_along_K_e),
        cmocka_unit_test(test_soil_rut_memory_second_pass_sinks_less),
        cmocka_unit_test(test_soil_wong_drawbar_pull_versus_slip),
        cmocka_unit_test(test_soil_compaction_resistance_of_a_rigid_track),
        cmocka_unit_test(test_soil_janosi_curve_of_a_sheared_plate),
        cmocka_unit_test(test_soil_bulldozing_piles_the_displaced_volume),
        cmocka_unit_test(test_soil_jacobian_matches_central_differences),
        cmocka_unit_test(test_soil_one_and_two_threads_same_bits),
        cmocka_unit_test(test_soil_linearised_between_evaluations_solves_the_same_steps),
        cmocka_unit_test(test_soil_check_refuses_bad_parameters),
        cmocka_unit_test(test_soil_presets_hold_the_published_values),
        cmocka_unit_test(test_soil_pow_matches_libm),
        cmocka_unit_test(test_soil_box_rows_match_the_ray),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

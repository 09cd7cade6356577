/* src/cli/validate.c: `trackdem validate [--only NAME] [--quick] [--threads N]`, the DEM verification
 * suite (issue 3 item 5). One row per test in td_validate_tests; each test prints its figures with
 * the reference, the relative difference, the tolerance and PASS/FAIL. Exit 0 only when every check
 * passes, 1 when one fails, 2 on bad options.
 */
#include "validate.h"

#include <math.h>
#include <stdarg.h>
#include <string.h>

#include "cli.h"
#include "core/core.h"

const td_validate_test td_validate_tests[] = {
    {"chung_ooi_1", "Chung & Ooi (2011) test 1: elastic normal impact of two identical spheres",
     "Hertz: delta_max = (15 m* v^2 / (16 E* sqrt(R*)))^(2/5), F_max = 4/3 E* sqrt(R*) delta_max^(3/2), "
     "t_c = 2 delta_max/v * int_0^1 (1-x^(5/2))^(-1/2) dx = 2.9432 delta_max/v (Johnson 1985, 11.2); "
     "tolerance 0.5%: symplectic Euler with >= 1000 steps per contact errs O(dt/t_c) ~ 0.1%",
     validate_chung_ooi_1},
    {"chung_ooi_2", "Chung & Ooi (2011) test 2: elastic normal impact of a sphere with a rigid plane",
     "Hertz as in test 1 with R* = R, m* = m, 1/E* = (1-nu^2)/E (rigid plane); tolerance 0.5% (as test 1)",
     validate_chung_ooi_2},
    {"chung_ooi_3", "Chung & Ooi (2011) test 3: normal impact of a sphere with a plane, different restitution",
     "reference: the law's own normal equation m* d'' = -max(0, 4/3 Y* sqrt(R d) d + gamma_n(d) d') "
     "(LIGGGHTS hertz form, force clamped at 0) integrated by GSL rk8pd to 1e-11, and the input e, which the "
     "default damping mapping ('exact', law_hertz.h) is built to return; tolerance 0.5% (time step). "
     "LIGGGHTS' ln(e) mapping with the clamp is printed beside (it returns more than e at low e)",
     validate_chung_ooi_3},
    {"chung_ooi_4", "Chung & Ooi (2011) test 4: oblique impact of a sphere with a rigid plane, constant speed, "
     "incident angles 5-85 deg",
     "sliding regime (tan(theta) > 7/2 mu (1+e)): rigid-body Coulomb impact, v_t' = v_t - mu (1+e) v_n, "
     "R w' = 5/2 mu (1+e) v_n (with e measured in the same run), tolerance 1%; sticking regime "
     "(Maw, Barber & Fawcett 1976; Kharaz et al. 2001 measure the contact patch reversed there): rebound angle "
     "printed, and |J_t| <= mu J_n checked at every angle. Tangential stiffness: LIGGGHTS' k_t = 8 G* sqrt(R* d) "
     "is Mindlin's no-slip stiffness (k_t/k_n = 2(1-nu)/(2-nu)) without the Mindlin-Deresiewicz microslip "
     "that Chung & Ooi's reference (MBF) includes, so nothing is claimed below the sliding regime",
     validate_chung_ooi_4},
    {"chung_ooi_5", "Chung & Ooi (2011) test 5: oblique impact, constant normal speed, different tangential "
     "speeds, two tangential stiffness ratios (steel nu = 0.3, polyethylene nu = 0.4)",
     "normalised incidence psi1 = v_t/(mu v_n), recoil psi2 = v_t'/(mu v_n), spin Omega = R w'/(mu v_n); "
     "elastic (e = 1) rigid-body Coulomb in the sliding regime psi1 >= 7: psi2 = psi1 - 2, Omega = 5, "
     "tolerance 1%; everywhere: energy never grows and |J_t| <= mu J_n. The stiffness ratio "
     "k_t/k_n = 2(1-nu)/(2-nu) (0.824 steel, 0.750 polyethylene) only shows below psi1 = 7",
     validate_chung_ooi_5},
    {"chung_ooi_6", "Chung & Ooi (2011) tests 7-8 / issue 3: impact of two spheres of different size and "
     "material, normal and oblique",
     "normal: Hertz with R* = RaRb/(Ra+Rb), m* = mamb/(ma+mb), 1/E* = sum (1-nu^2)/E, tolerance 0.5%; "
     "oblique sliding (e = 1 and 0.5, default tangential_cap coulomb): J_t = mu J_n, dw_i = R_i J_t / I_i for "
     "each sphere, tolerance 1% + delta_max/(2R); momentum exact; the liggghts and lammps caps printed "
     "(docs/dem-tangential-cap.md)",
     validate_chung_ooi_6},
    {"repose", "angle of repose: a column of polydisperse grains released into a box (quasi-2-D, periodic y), "
     "mu = 0.1 and 0.5 without rolling resistance, mu = 0.5 with EPSD rolling resistance mu_r = 0.1 (and 0.05, "
     "0.2 in the full run)",
     "no closed form: the angles are printed and the trends checked: mu = 0.5 at least 2 deg steeper than "
     "mu = 0.1; spheres without rolling resistance below 45 deg; rolling resistance is what builds a heap of "
     "spheres (Zhou et al. 2001, Phys. Rev. E 64 021301), so mu_r = 0.1 at least 3 deg steeper than mu_r = 0 and "
     "the angle non-decreasing in mu_r",
     validate_repose},
    {"compression", "confined 1-D (oedometric) compression of a rained bed under a moving lid, periodic x and y",
     "quasi-static balance: floor stress = lid stress + weight / area (5%: contact noise; inertia << 1%); "
     "stress grows monotonically with strain; the exponent of sigma ~ eps^n is printed beside effective-medium "
     "theory's 3/2 (Walton 1987, fixed fabric)",
     validate_compression},
};
const int td_validate_test_count = TD_COUNT(td_validate_tests);

int validate_find(const char *name)
{
    for (int i = 0; i < td_validate_test_count; ++i)
        if (strcmp(td_validate_tests[i].name, name) == 0) return i;
    return -1;
}

bool validate_check(td_validate_report *r, td_check_kind kind, double value, double reference,
                    double tolerance, const char *figure, ...)
{
    TD_RESERVE(r->checks, r->capacity, r->count + 1);
    td_check *c = &r->checks[r->count++];
    va_list ap;
    va_start(ap, figure);
    vsnprintf(c->figure, sizeof c->figure, figure, ap);
    va_end(ap);
    c->kind = kind;
    c->value = value;
    c->reference = reference;
    c->tolerance = tolerance;
    double d = value - reference;
    switch (kind) {
    case TD_CHECK_REL: c->passed = fabs(d) <= tolerance * fabs(reference); break;
    case TD_CHECK_ABS: c->passed = fabs(d) <= tolerance; break;
    case TD_CHECK_LE: c->passed = value <= reference + tolerance; break;
    case TD_CHECK_GE: c->passed = value >= reference - tolerance; break;
    case TD_CHECK_INFO: c->passed = true; break;
    }
    if (!isfinite(value)) c->passed = kind == TD_CHECK_INFO;
    return c->passed;
}

int validate_failures(const td_validate_report *r)
{
    int n = 0;
    for (int i = 0; i < r->count; ++i) n += !r->checks[i].passed;
    return n;
}

void validate_report_free(td_validate_report *r)
{
    td_free(r->checks);
    r->checks = NULL;
    r->count = r->capacity = 0;
}

static void validate_print_check(FILE *out, const td_check *c)
{
    static const char *const kinds[] = {"rel", "abs", "<=", ">=", "info"};
    double rel = c->reference != 0.0 ? (c->value - c->reference) / fabs(c->reference) : NAN;
    fprintf(out, "  %-58s %13.6g  ref %13.6g  diff %+9.3f%%  ", c->figure, c->value, c->reference, 100.0 * rel);
    if (c->kind == TD_CHECK_REL)
        fprintf(out, "tol %7.3f%%  ", 100.0 * c->tolerance);
    else if (c->kind == TD_CHECK_INFO)
        fprintf(out, "tol %8s  ", "-");
    else
        fprintf(out, "%s %.3g  ", kinds[c->kind], c->tolerance);
    fprintf(out, "%s\n", c->kind == TD_CHECK_INFO ? "INFO" : (c->passed ? "PASS" : "FAIL"));
}

int validate_run_test(const td_validate_test *t, const td_validate_options *opt, FILE *out,
                      td_validate_report *report)
{
    report->count = 0;
    double t0 = td_wall_time();
    t->run(opt, report);
    int fails = validate_failures(report);
    if (out) {
        fprintf(out, "[%s] %s\n  theory: %s\n", t->name, t->title, t->theory);
        for (int i = 0; i < report->count; ++i) validate_print_check(out, &report->checks[i]);
        if (report->count == 0) fprintf(out, "  (no checks: counted as a failure)\n");
        fprintf(out, "  => %s (%d checks, %d failed, %.2f s)\n\n", fails || !report->count ? "FAIL" : "PASS",
                report->count, fails, td_wall_time() - t0);
    }
    return report->count ? fails : 1;
}

static void validate_help(FILE *f)
{
    fprintf(f,
            "usage: trackdem validate [--only NAME] [--quick] [--threads N]\n\n"
            "Runs the DEM verification suite: each test prints its figures, the analytic or published\n"
            "value, the relative difference and the tolerance; exit 0 only when every check passes.\n"
            "  --only NAME   run one test\n"
            "  --quick       the small versions that `make test` runs\n"
            "  --threads N   OpenMP threads for the bulk tests\n\ntests:\n");
    for (int i = 0; i < td_validate_test_count; ++i)
        fprintf(f, "  %-14s %s\n", td_validate_tests[i].name, td_validate_tests[i].title);
}

int cmd_validate(int argc, char **argv)
{
    td_validate_options opt = {.quick = false, .threads = 0};
    const char *only = NULL;
    for (int i = 1; i < argc; ++i) {
        if (cli_is_help(argv[i])) {
            validate_help(stdout);
            return TD_EXIT_OK;
        } else if (strcmp(argv[i], "--only") == 0 && i + 1 < argc) {
            only = argv[++i];
        } else if (strcmp(argv[i], "--quick") == 0) {
            opt.quick = true;
        } else if (strcmp(argv[i], "--threads") == 0 && i + 1 < argc) {
            if (!cli_parse_int(argv[++i], &opt.threads) || opt.threads < 0)
                return cli_usage_error("validate: --threads: expected a non-negative integer, got '%s'", argv[i]);
        } else {
            return cli_usage_error("validate: unknown option '%s' (see 'trackdem validate --help')", argv[i]);
        }
    }
    if (only && validate_find(only) < 0)
        return cli_usage_error("validate: --only: no test called '%s' (see 'trackdem validate --help')", only);

    td_validate_report report = {0};
    int failed_tests = 0, checks = 0, failed_checks = 0, run = 0;
    for (int i = 0; i < td_validate_test_count; ++i) {
        if (only && strcmp(only, td_validate_tests[i].name) != 0) continue;
        int f = validate_run_test(&td_validate_tests[i], &opt, stdout, &report);
        fflush(stdout);
        failed_tests += f > 0;
        failed_checks += f;
        checks += report.count;
        ++run;
    }
    validate_report_free(&report);
    printf("validate: %d tests, %d checks, %d failed checks, %d failed tests\n", run, checks, failed_checks,
           failed_tests);
    return failed_tests ? TD_EXIT_RUNTIME : TD_EXIT_OK;
}

/* src/cli/validate.h: the DEM verification suite behind `trackdem validate` (issue 3, item 5).
 *
 * A verification test compares figures of a simulation with closed-form or published results.
 * Each test fills a td_validate_report with checks: one figure (with its unit), the value we got,
 * the reference, the tolerance and where the tolerance comes from (the physics, never what the
 * code gave). `trackdem validate` prints every check and exits 0 only when all pass; the cmocka
 * file tests/test_validate.c calls the same test functions in their quick form, so the suite
 * counts in `make test`.
 *
 * The table of tests is in validate.c; the tests themselves live in validate_<group>.c.
 */
#ifndef TD_VALIDATE_H
#define TD_VALIDATE_H

#include <stdbool.h>
#include <stdio.h>

typedef enum td_check_kind {
    TD_CHECK_REL,   /* |value - reference| <= tolerance * |reference| */
    TD_CHECK_ABS,   /* |value - reference| <= tolerance */
    TD_CHECK_LE,    /* value <= reference + tolerance (a bound) */
    TD_CHECK_GE,    /* value >= reference - tolerance */
    TD_CHECK_INFO,  /* printed for the reader, never fails (e.g. a published value we do not claim) */
} td_check_kind;

typedef struct td_check {
    char figure[112];    /* what is compared, with its unit: "glass: contact duration [s]" */
    td_check_kind kind;
    double value;        /* what the simulation gave */
    double reference;    /* analytic / published / bound */
    double tolerance;    /* relative (REL) or absolute, in the figure's unit */
    bool passed;
} td_check;

typedef struct td_validate_report {
    td_check *checks;
    int count, capacity;
} td_validate_report;

/* How big a run: the cmocka suite uses quick (seconds in total), the CLI the full versions
   (finer steps, more angles, larger beds). */
typedef struct td_validate_options {
    bool quick;
    int threads;         /* OpenMP threads for the bulk tests, 0 = default */
} td_validate_options;

typedef struct td_validate_test {
    const char *name;    /* --only NAME */
    const char *title;   /* one line: which published test */
    const char *theory;  /* the theory the figures are compared with, and the tolerance's origin */
    void (*run)(const td_validate_options *opt, td_validate_report *report);
} td_validate_test;

extern const td_validate_test td_validate_tests[];
extern const int td_validate_test_count;

/* Index of the test called name, or -1. */
int validate_find(const char *name);

/* Adds a check and returns whether it passed. figure is a printf format. */
bool validate_check(td_validate_report *r, td_check_kind kind, double value, double reference,
                    double tolerance, const char *figure, ...) __attribute__((format(printf, 6, 7)));
/* Number of failed checks (INFO never fails). */
int validate_failures(const td_validate_report *r);
void validate_report_free(td_validate_report *r);

/* Runs one test into a fresh report, prints it to out (may be NULL) and returns its failures. */
int validate_run_test(const td_validate_test *t, const td_validate_options *opt, FILE *out,
                      td_validate_report *report);

/* The tests (one function per published test; see validate_impact.c and validate_bulk.c). */
void validate_chung_ooi_1(const td_validate_options *opt, td_validate_report *r);
void validate_chung_ooi_2(const td_validate_options *opt, td_validate_report *r);
void validate_chung_ooi_3(const td_validate_options *opt, td_validate_report *r);
void validate_chung_ooi_4(const td_validate_options *opt, td_validate_report *r);
void validate_chung_ooi_5(const td_validate_options *opt, td_validate_report *r);
void validate_chung_ooi_6(const td_validate_options *opt, td_validate_report *r);
void validate_repose(const td_validate_options *opt, td_validate_report *r);
void validate_compression(const td_validate_options *opt, td_validate_report *r);

#endif

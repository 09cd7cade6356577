/* src/study/compare_table.c: the rows of a comparison, compare.csv and the printed table. */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "compare.h"

double compare_relative_difference(double analytic, double resolved)
{
    if (!isfinite(analytic) || !isfinite(resolved)) return NAN;
    /* a model value that is zero to rounding (e.g. -6.5e-32 m/s^2 for a_y at alpha = 0) would give
       a ratio of 1e30 that says nothing: below 64 eps of the larger magnitude it counts as 0 */
    double scale = fmax(fabs(analytic), fabs(resolved));
    if (fabs(analytic) <= 64.0 * DBL_EPSILON * scale) return fabs(resolved) <= 64.0 * DBL_EPSILON * scale ? 0.0 : NAN;
    /* relative to the model's magnitude, so that the sign says which side the resolved run is on */
    return (resolved - analytic) / fabs(analytic);
}

td_compare_row *compare_table_add(td_compare_table *t, const char *case_name, const char *metric, double analytic,
                                  double resolved, const char *unit, const char *status)
{
    TD_RESERVE(t->rows, t->capacity, t->count + 1);
    td_compare_row *r = &t->rows[t->count++];
    memset(r, 0, sizeof *r);
    snprintf(r->case_name, sizeof r->case_name, "%s", case_name);
    snprintf(r->metric, sizeof r->metric, "%s", metric);
    snprintf(r->unit, sizeof r->unit, "%s", unit);
    snprintf(r->status, sizeof r->status, "%s", status ? status : "ok");
    r->analytic = analytic;
    r->resolved = resolved;
    return r;
}

const td_compare_row *compare_table_find(const td_compare_table *t, const char *case_name, const char *metric)
{
    for (int i = 0; i < t->count; ++i)
        if (strcmp(t->rows[i].case_name, case_name) == 0 && strcmp(t->rows[i].metric, metric) == 0) return &t->rows[i];
    return NULL;
}

void compare_table_free(td_compare_table *t)
{
    td_free(t->rows);
    memset(t, 0, sizeof *t);
}

static void csv_number(FILE *f, double v)
{
    if (isfinite(v)) fprintf(f, ",%.9g", v);
    else fputc(',', f);
}

/* A CSV field: quoted when it holds a comma, quote or line break (a run's failure message may). */
static void csv_text(FILE *f, const char *s)
{
    if (!strpbrk(s, ",\"\n\r")) {
        fprintf(f, ",%s", s);
        return;
    }
    fputs(",\"", f);
    for (; *s; ++s) {
        if (*s == '"') fputc('"', f);
        fputc(*s == '\n' || *s == '\r' ? ' ' : *s, f);
    }
    fputc('"', f);
}

td_status compare_table_write_csv(const td_compare_table *t, const char *path, td_error *err)
{
    char tmp[1100];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "w");
    if (!f) return td_error_set(err, TD_ERR_RUNTIME, "%s: cannot write: %s", path, strerror(errno));
    fputs("metric,analytic,resolved,relative_difference,unit,case,status\n", f);
    for (int i = 0; i < t->count; ++i) {
        const td_compare_row *r = &t->rows[i];
        fputs(r->metric, f);
        csv_number(f, r->analytic);
        csv_number(f, r->resolved);
        csv_number(f, compare_relative_difference(r->analytic, r->resolved));
        csv_text(f, r->unit);
        csv_text(f, r->case_name);
        csv_text(f, r->status);
        fputc('\n', f);
    }
    bool ok = !ferror(f);
    ok = fclose(f) == 0 && ok;
    /* written whole then renamed: a reader never sees half a table */
    if (!ok || rename(tmp, path) != 0) {
        remove(tmp);
        return td_error_set(err, TD_ERR_RUNTIME, "%s: cannot write: %s", path, strerror(errno));
    }
    return TD_OK;
}

static void print_number(FILE *f, double v, const char *fmt)
{
    if (isfinite(v)) fprintf(f, fmt, v);
    else fprintf(f, "%12s", "-");
}

void compare_table_print(const td_compare_table *t, FILE *f)
{
    fprintf(f, "%-24s %-24s %12s %12s %9s  %-8s %s\n", "case", "metric", "analytic", "resolved", "rel.diff", "unit",
            "status");
    for (int i = 0; i < t->count; ++i) {
        const td_compare_row *r = &t->rows[i];
        fprintf(f, "%-24.24s %-24s ", r->case_name, r->metric);
        print_number(f, r->analytic, "%12.5g");
        fputc(' ', f);
        print_number(f, r->resolved, "%12.5g");
        double d = compare_relative_difference(r->analytic, r->resolved);
        if (isfinite(d) && fabs(100.0 * d) < 99999.95) fprintf(f, " %+8.1f%%", 100.0 * d);
        else if (isfinite(d)) fprintf(f, " %+8.1e%%", 100.0 * d);
        else fprintf(f, " %9s", "-");
        fprintf(f, "  %-8s %s\n", r->unit, r->status);
    }
}

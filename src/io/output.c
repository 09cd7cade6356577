/* src/io/output.c: series.csv and summary.json (SPEC 2.7).
 *
 * series.csv: rows are formatted into our own buffer and reach the file only whole, at
 * series_flush (or when the buffer passes SERIES_BUFFER bytes, at a row boundary), so a killed run
 * leaves a file whose every line is complete. stdio's buffer is off for this file: it would cut
 * rows at its own 4 KiB boundaries.
 *
 * summary.json: built as a cJSON tree, written to "<path>.tmp" and renamed over <path>; rename is
 * atomic on POSIX, so a reader sees the old file, no file, or the complete new one. Non-finite
 * numbers become null (JSON has no NaN).
 *   {"case", "name", "status", "params" (the case as run, an object), "dt", "steps",
 *    "sim_time_s", "wall_s", "rtf", "threads", ["peak_rss_mb"],
 *    "sensors": {name: {"unit", "min", "max", "mean", "rms", "samples", ["min_filtered",
 *                "max_filtered"], ["amplitude", "amplitude_std_error"], "window": {"t0", "t1", "from", "to"}}},
 *    "results": {name: {"value", "unit"}}, "profile": {stage: seconds}}
 */
#include "output.h"

#include <cJSON.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

enum { SERIES_BUFFER = 1 << 16 };

struct td_series {
    FILE *file;
    int column_count;
    char *buf;      /* whole rows not yet written */
    size_t len, cap;
};

static void series_append(td_series *s, const char *text, size_t n)
{
    if (s->len + n + 1 > s->cap) {
        while (s->len + n + 1 > s->cap) s->cap *= 2;
        s->buf = td_realloc(s->buf, s->cap);
    }
    memcpy(s->buf + s->len, text, n);
    s->len += n;
}

/* A CSV field: quoted when it holds a comma, a quote or a line break. */
static void series_field(td_series *s, const char *text)
{
    if (!strpbrk(text, ",\"\r\n")) {
        series_append(s, text, strlen(text));
        return;
    }
    series_append(s, "\"", 1);
    for (const char *p = text; *p; ++p) {
        if (*p == '"') series_append(s, "\"", 1);
        series_append(s, p, 1);
    }
    series_append(s, "\"", 1);
}

/* the writer over an open file: unbuffered, rows go out whole from our own buffer */
static td_series *series_make(FILE *f, int column_count)
{
    setvbuf(f, NULL, _IONBF, 0);
    td_series *s = td_calloc(1, sizeof *s);
    s->file = f;
    s->column_count = column_count;
    s->cap = SERIES_BUFFER;
    s->buf = td_alloc(s->cap);
    return s;
}

td_series *series_open(const char *path, int column_count, const char *const *names, const char *const *units,
                       td_error *err)
{
    FILE *f = fopen(path, "w");
    if (!f) {
        td_error_set(err, TD_ERR_RUNTIME, "%s: cannot write the series file: %s", path, strerror(errno));
        return NULL;
    }
    td_series *s = series_make(f, column_count);
    series_append(s, "t [s]", 5);
    for (int i = 0; i < column_count; ++i) {
        char head[256];
        snprintf(head, sizeof head, "%s [%s]", names[i], units && units[i] && units[i][0] ? units[i] : "1");
        series_append(s, ",", 1);
        series_field(s, head);
    }
    series_append(s, "\n", 1);
    series_flush(s);
    return s;
}

td_series *series_reopen(const char *path, int column_count, int64_t bytes, td_error *err)
{
    FILE *f = fopen(path, "r+b");
    if (!f) {
        td_error_set(err, TD_ERR_INPUT, "%s: cannot continue the series file: %s", path, strerror(errno));
        return NULL;
    }
    struct stat st;
    if (fstat(fileno(f), &st) != 0 || st.st_size < bytes) {
        td_error_set(err, TD_ERR_INPUT, "%s: has %lld bytes, the checkpoint was written after %lld: it is not this run's series",
                     path, (long long)st.st_size, (long long)bytes);
        fclose(f);
        return NULL;
    }
    /* the rows after the checkpoint are written again, bit for bit, by the continued run */
    if (ftruncate(fileno(f), (off_t)bytes) != 0 || fseeko(f, (off_t)bytes, SEEK_SET) != 0) {
        td_error_set(err, TD_ERR_RUNTIME, "%s: cannot cut the series file back to the checkpoint: %s", path, strerror(errno));
        fclose(f);
        return NULL;
    }
    return series_make(f, column_count);
}

int64_t series_bytes(td_series *s)
{
    series_flush(s);
    fflush(s->file);
    fsync(fileno(s->file));  /* a checkpoint must never point past what the disk holds */
    return (int64_t)ftello(s->file);
}

void series_write(td_series *s, double t, const double *values)
{
    if (!s) return;
    char num[32];
    int n = snprintf(num, sizeof num, "%.9g", t);
    series_append(s, num, (size_t)n);
    for (int i = 0; i < s->column_count; ++i) {
        n = snprintf(num, sizeof num, ",%.9g", values[i]);
        series_append(s, num, (size_t)n);
    }
    series_append(s, "\n", 1);
    if (s->len >= SERIES_BUFFER) series_flush(s);
}

void series_flush(td_series *s)
{
    if (!s || s->len == 0) return;
    /* one unbuffered fwrite of whole rows: a kill between flushes loses rows, never half of one */
    size_t done = fwrite(s->buf, 1, s->len, s->file);
    (void)done;
    s->len = 0;
}

void series_close(td_series *s)
{
    if (!s) return;
    series_flush(s);
    fclose(s->file);
    td_free(s->buf);
    td_free(s);
}

/* ---- summary.json ------------------------------------------------------------------------- */

/* A double as JSON text that reads back as the same double: the shortest of 15, 16 and 17
   significant digits that does. cJSON's own printing tries 15 digits and keeps them when they read
   back within a relative DBL_EPSILON, which can be an ulp off: a sweep resumed from its finished
   runs' summary.json then wrote a mean one ulp from the one an uninterrupted sweep wrote. */
static void add_number(cJSON *obj, const char *key, double v)
{
    if (!isfinite(v)) {
        cJSON_AddNullToObject(obj, key);
        return;
    }
    char text[40];
    for (int digits = 15; digits <= 17; ++digits) {
        snprintf(text, sizeof text, "%.*g", digits, v);
        if (strtod(text, NULL) == v) break;
    }
    cJSON_AddRawToObject(obj, key, text);
}

static cJSON *summary_tree(const td_summary *s)
{
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "case", s->case_path ? s->case_path : "");
    cJSON_AddStringToObject(root, "name", s->case_name ? s->case_name : "");
    cJSON_AddStringToObject(root, "status", s->status ? s->status : "ok");
    cJSON *params = s->params_json ? cJSON_Parse(s->params_json) : NULL;
    if (!params) params = s->params_json ? cJSON_CreateString(s->params_json) : cJSON_CreateObject();
    cJSON_AddItemToObject(root, "params", params);
    add_number(root, "dt", s->dt);
    if (s->integrator) cJSON_AddStringToObject(root, "integrator", s->integrator);
    cJSON_AddNumberToObject(root, "steps", (double)s->steps);
    add_number(root, "sim_time_s", s->sim_time_s);
    add_number(root, "wall_s", s->wall_s);
    add_number(root, "rtf", s->rtf);
    cJSON_AddNumberToObject(root, "threads", s->threads);
    if (s->peak_rss_mb > 0.0) add_number(root, "peak_rss_mb", s->peak_rss_mb);

    cJSON *sensors = cJSON_AddObjectToObject(root, "sensors");
    for (int i = 0; i < s->sensor_count; ++i) {
        const td_summary_sensor *x = &s->sensors[i];
        cJSON *o = cJSON_AddObjectToObject(sensors, x->name);
        cJSON_AddStringToObject(o, "unit", x->unit ? x->unit : "1");
        add_number(o, "min", x->stats.min);
        add_number(o, "max", x->stats.max);
        add_number(o, "mean", x->stats.mean);
        add_number(o, "rms", x->stats.rms);
        cJSON_AddNumberToObject(o, "samples", (double)x->stats.samples);
        /* block-average standard error of the mean (NaN, so left out, for short windows) */
        if (isfinite(x->stats.mean_std_error)) add_number(o, "mean_std_error", x->stats.mean_std_error);
        if (x->has_filter) {
            add_number(o, "min_filtered", x->stats.min_filtered);
            add_number(o, "max_filtered", x->stats.max_filtered);
        }
        if (x->has_amplitude) add_number(o, "amplitude", x->amplitude);
        /* the periods' spread: the amplitude of a chaotic run (plates landing on wheels) is a sample */
        if (x->has_amplitude && isfinite(x->amplitude_std_error)) add_number(o, "amplitude_std_error", x->amplitude_std_error);
        if (x->has_window) {
            /* the window the statistics are over, as used (edges detected from contacts included) */
            cJSON *win = cJSON_AddObjectToObject(o, "window");
            add_number(win, "t0", x->window_t0);
            add_number(win, "t1", x->window_t1);
            cJSON_AddStringToObject(win, "from", x->window_from ? x->window_from : "time");
            cJSON_AddStringToObject(win, "to", x->window_to ? x->window_to : "time");
        }
    }
    cJSON *results = cJSON_AddObjectToObject(root, "results");
    for (int i = 0; i < s->value_count; ++i) {
        cJSON *o = cJSON_AddObjectToObject(results, s->values[i].name);
        add_number(o, "value", s->values[i].value);
        cJSON_AddStringToObject(o, "unit", s->values[i].unit ? s->values[i].unit : "1");
    }
    cJSON *profile = cJSON_AddObjectToObject(root, "profile");
    for (int i = 0; s->profile_s && i < s->profile_count; ++i) add_number(profile, s->profile_names[i], s->profile_s[i]);
    return root;
}

td_status summary_write(const char *path, const td_summary *s, td_error *err)
{
    cJSON *root = summary_tree(s);
    char *text = cJSON_Print(root);
    cJSON_Delete(root);
    if (!text) return td_error_set(err, TD_ERR_RUNTIME, "%s: cannot format the summary", path);
    char tmp[1024];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "w");
    bool ok = f != NULL;
    if (ok) {
        ok = fputs(text, f) >= 0 && fputc('\n', f) != EOF;
        ok = (fclose(f) == 0) && ok;
    }
    cJSON_free(text);
    if (!ok || rename(tmp, path) != 0) {
        int e = errno;
        remove(tmp);
        return td_error_set(err, TD_ERR_RUNTIME, "%s: cannot write the summary: %s", path, strerror(e));
    }
    return TD_OK;
}

td_status output_make_dirs(const char *dir, const char *what, td_status status, td_error *err)
{
    char buf[1024];
    snprintf(buf, sizeof buf, "%s", dir);
    for (char *p = buf + 1;; ++p) {
        if (*p != '/' && *p != 0) continue;
        char c = *p;
        *p = 0;
        if (mkdir(buf, 0777) != 0 && errno != EEXIST)
            return td_error_set(err, status, "%s: cannot create folder '%s': %s", what, buf, strerror(errno));
        *p = c;
        if (c == 0) break;
    }
    struct stat st;
    if (stat(buf, &st) != 0 || !S_ISDIR(st.st_mode))
        return td_error_set(err, status, "%s: '%s' exists and is not a folder", what, dir);
    return TD_OK;
}

/* ---- reading summary.json back (a resumed sweep) ---------------------------------------------- */

static double read_number(const cJSON *o, const char *key)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
    return cJSON_IsNumber(v) ? v->valuedouble : NAN;  /* null: a statistic that was not finite */
}

td_status summary_read_stats(const char *path, char *status, size_t status_size, td_summary_stats **sensors,
                             int *count, td_error *err)
{
    *sensors = NULL;
    *count = 0;
    FILE *f = fopen(path, "rb");
    if (!f) return td_error_set(err, TD_ERR_INPUT, "%s: cannot read: %s", path, strerror(errno));
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *text = td_alloc((size_t)(n > 0 ? n : 0) + 1);
    size_t got = n > 0 ? fread(text, 1, (size_t)n, f) : 0;
    text[got] = 0;
    fclose(f);
    cJSON *root = cJSON_Parse(text);
    td_free(text);
    const cJSON *st = root ? cJSON_GetObjectItemCaseSensitive(root, "status") : NULL;
    const cJSON *ss = root ? cJSON_GetObjectItemCaseSensitive(root, "sensors") : NULL;
    if (!cJSON_IsString(st) || !cJSON_IsObject(ss)) {
        cJSON_Delete(root);
        return td_error_set(err, TD_ERR_INPUT, "%s: not a summary.json of trackdem run (no status or sensors)", path);
    }
    snprintf(status, status_size, "%s", st->valuestring);
    int k = cJSON_GetArraySize(ss), i = 0;
    td_summary_stats *out = td_calloc((size_t)(k > 0 ? k : 1), sizeof *out);
    for (const cJSON *o = ss->child; o && i < k; o = o->next, ++i) {
        snprintf(out[i].name, sizeof out[i].name, "%s", o->string ? o->string : "");
        out[i].stats.min = read_number(o, "min");
        out[i].stats.max = read_number(o, "max");
        out[i].stats.mean = read_number(o, "mean");
        out[i].stats.rms = read_number(o, "rms");
        out[i].stats.min_filtered = read_number(o, "min_filtered");
        out[i].stats.max_filtered = read_number(o, "max_filtered");
        out[i].stats.mean_std_error = read_number(o, "mean_std_error");
        double samples = read_number(o, "samples");
        out[i].stats.samples = isfinite(samples) ? (int64_t)samples : 0;
    }
    cJSON_Delete(root);
    *sensors = out;
    *count = i;
    return TD_OK;
}

/* src/io/compare_case.c: the JSON that `trackdem compare` reads besides the case loader's. */
#include "compare_case.h"

#include <cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char *read_text(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    char *buf = NULL;
    size_t len = 0, cap = 0;
    for (;;) {
        if (len + 4096 + 1 > cap) {
            cap = cap ? 2 * cap : 16384;
            buf = td_realloc(buf, cap);
        }
        size_t got = fread(buf + len, 1, cap - len - 1, f);
        len += got;
        if (got == 0) break;
    }
    fclose(f);
    buf[len] = 0;
    return buf;
}

static cJSON *read_json(const char *path, td_status fail, td_error *err)
{
    char *text = read_text(path);
    if (!text) {
        td_error_set(err, fail, "%s: cannot read the file", path);
        return NULL;
    }
    cJSON *root = cJSON_Parse(text);
    td_free(text);
    if (!root || !cJSON_IsObject(root)) {
        cJSON_Delete(root);
        td_error_set(err, fail, "%s: expected a JSON object (the file is not valid JSON)", path);
        return NULL;
    }
    return root;
}

td_status compare_case_probe(const char *path, td_compare_probe *probe, td_error *err)
{
    memset(probe, 0, sizeof *probe);
    cJSON *root = read_json(path, TD_ERR_INPUT, err);
    if (!root) return err->status;
    const cJSON *name = cJSON_GetObjectItemCaseSensitive(root, "name");
    if (cJSON_IsString(name) && name->valuestring[0]) {
        snprintf(probe->name, sizeof probe->name, "%s", name->valuestring);
    } else {
        const char *base = strrchr(path, '/');
        base = base ? base + 1 : path;
        size_t n = strlen(base);
        if (n > 5 && strcmp(base + n - 5, ".json") == 0) n -= 5;
        snprintf(probe->name, sizeof probe->name, "%.*s", (int)n, base);
    }
    const cJSON *an = cJSON_GetObjectItemCaseSensitive(root, "analytic");
    if (cJSON_IsObject(an)) {
        probe->has_tcpca = cJSON_GetObjectItemCaseSensitive(an, "tcpca") != NULL;
        probe->has_harvester = cJSON_GetObjectItemCaseSensitive(an, "harvester") != NULL;
        probe->has_tension = cJSON_GetObjectItemCaseSensitive(an, "tension") != NULL;
    }
    probe->is_sweep = cJSON_GetObjectItemCaseSensitive(root, "factors") && cJSON_GetObjectItemCaseSensitive(root, "design");
    /* notes and the analytic section alone give nothing to run (cases/miner_tension.json today) */
    for (const cJSON *k = root->child; k; k = k->next) {
        const char *n = k->string;
        if (strcmp(n, "name") && strcmp(n, "why") && strncmp(n, "comment", 7) && strcmp(n, "analytic"))
            probe->has_resolved = true;
    }
    cJSON_Delete(root);
    return TD_OK;
}

td_status compare_summary_load(const char *path, td_compare_summary *s, td_error *err)
{
    memset(s, 0, sizeof *s);
    cJSON *root = read_json(path, TD_ERR_RUNTIME, err);
    if (!root) return err->status;
    const cJSON *st = cJSON_GetObjectItemCaseSensitive(root, "status");
    snprintf(s->status, sizeof s->status, "%s", cJSON_IsString(st) ? st->valuestring : "ok");
    const cJSON *integ = cJSON_GetObjectItemCaseSensitive(root, "integrator");
    snprintf(s->integrator, sizeof s->integrator, "%s", cJSON_IsString(integ) ? integ->valuestring : "");
    const cJSON *dt = cJSON_GetObjectItemCaseSensitive(root, "dt");
    s->dt = cJSON_IsNumber(dt) ? dt->valuedouble : NAN;
    const cJSON *res = cJSON_GetObjectItemCaseSensitive(root, "results");
    double found[5] = {NAN, NAN, NAN, NAN, 0.0};  /* no error control: none redone for it */
    static const char *const keys[5] = {"integrator_max_correction", "integrator_substeps", "integrator_rejected_events",
                                        "integrator_rejected_newton", "integrator_rejected_error"};
    for (int k = 0; k < 5; ++k) {
        const cJSON *o = cJSON_GetObjectItemCaseSensitive(res, keys[k]);
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, "value");
        if (cJSON_IsNumber(v)) found[k] = v->valuedouble;
    }
    s->max_correction = found[0];
    s->redone = found[1] > 0 ? (found[2] + found[3] + found[4]) / found[1] : NAN;
    const cJSON *sensors = cJSON_GetObjectItemCaseSensitive(root, "sensors");
    int cap = 0;
    for (const cJSON *o = cJSON_IsObject(sensors) ? sensors->child : NULL; o; o = o->next) {
        const cJSON *win = cJSON_GetObjectItemCaseSensitive(o, "window");
        if (cJSON_IsObject(win)) {
            s->windows = td_realloc(s->windows, (size_t)(s->window_count + 1) * sizeof *s->windows);
            td_compare_window *w = &s->windows[s->window_count++];
            memset(w, 0, sizeof *w);
            snprintf(w->sensor, sizeof w->sensor, "%s", o->string);
            const cJSON *t0 = cJSON_GetObjectItemCaseSensitive(win, "t0"), *t1 = cJSON_GetObjectItemCaseSensitive(win, "t1");
            const cJSON *from = cJSON_GetObjectItemCaseSensitive(win, "from"), *to = cJSON_GetObjectItemCaseSensitive(win, "to");
            w->t0 = cJSON_IsNumber(t0) ? t0->valuedouble : NAN;
            w->t1 = cJSON_IsNumber(t1) ? t1->valuedouble : NAN;
            snprintf(w->from, sizeof w->from, "%s", cJSON_IsString(from) ? from->valuestring : "time");
            snprintf(w->to, sizeof w->to, "%s", cJSON_IsString(to) ? to->valuestring : "time");
        }
        for (const cJSON *v = o->child; v; v = v->next) {
            if (!cJSON_IsNumber(v) && !cJSON_IsNull(v)) continue;   /* "unit", "window" */
            if (s->stat_count == cap) {
                cap = cap ? 2 * cap : 32;
                s->stats = td_realloc(s->stats, (size_t)cap * sizeof *s->stats);
            }
            td_compare_stat *x = &s->stats[s->stat_count++];
            snprintf(x->sensor, sizeof x->sensor, "%s", o->string);
            snprintf(x->stat, sizeof x->stat, "%s", v->string);
            x->value = cJSON_IsNumber(v) ? v->valuedouble : NAN;
        }
    }
    cJSON_Delete(root);
    return TD_OK;
}

void compare_summary_free(td_compare_summary *s)
{
    td_free(s->stats);
    td_free(s->windows);
    memset(s, 0, sizeof *s);
}

const td_compare_window *compare_summary_window(const td_compare_summary *s, const char *sensor)
{
    for (int i = 0; i < s->window_count; ++i)
        if (strcmp(s->windows[i].sensor, sensor) == 0) return &s->windows[i];
    return NULL;
}

bool compare_summary_stat(const td_compare_summary *s, const char *sensor, const char *stat, double *value)
{
    for (int i = 0; i < s->stat_count; ++i)
        if (strcmp(s->stats[i].sensor, sensor) == 0 && strcmp(s->stats[i].stat, stat) == 0) {
            *value = s->stats[i].value;
            return true;
        }
    return false;
}

bool compare_summary_has_sensor(const td_compare_summary *s, const char *sensor)
{
    for (int i = 0; i < s->stat_count; ++i)
        if (strcmp(s->stats[i].sensor, sensor) == 0) return true;
    return false;
}

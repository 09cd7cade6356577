/* src/io/sweep_file.c: the sweep file reader (see sweep_file.h and docs/sweeps.md).
 *
 * The file is read completely and checked before anything runs: a typo in the 16th level must not
 * be found after 15 resolved runs. Unknown keys are errors (a misspelt "run_order" would silently
 * reorder nothing). Physical values are not converted here: a level's text is handed to the case
 * loader as a --set override, which owns the units.
 */
#include "sweep_file.h"

#include "params.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cjson/cJSON.h>

typedef struct td_sweep_reader {
    const char *file;
    td_error *err;
} td_sweep_reader;

static td_status sweep_fail(const td_sweep_reader *rd, const char *path, const char *fmt, const char *what)
{
    return td_error_set(rd->err, TD_ERR_INPUT, "%s: %s: %s%s", rd->file, path, fmt, what ? what : "");
}

/* Short text naming what a JSON item is, for "expected ..., got ..." messages. */
static const char *sweep_json_kind(const cJSON *j)
{
    if (!j) return "nothing";
    if (cJSON_IsNumber(j)) return "a number";
    if (cJSON_IsString(j)) return "a string";
    if (cJSON_IsArray(j)) return "an array";
    if (cJSON_IsObject(j)) return "an object";
    if (cJSON_IsBool(j)) return "a boolean";
    return "null";
}

static td_status sweep_check_keys(const td_sweep_reader *rd, const char *path, const cJSON *obj,
                                  const char *const *keys, int key_count)
{
    for (const cJSON *it = obj->child; it; it = it->next) {
        bool known = false;
        for (int k = 0; k < key_count; ++k) known = known || strcmp(it->string, keys[k]) == 0;
        if (!known) {
            char p[300], allowed[300] = "";
            snprintf(p, sizeof p, "%.150s%s%.140s", path, *path ? "." : "", it->string);  /* a message: bounded */
            for (int k = 0; k < key_count; ++k)
                snprintf(allowed + strlen(allowed), sizeof allowed - strlen(allowed), "%s%s", k ? ", " : "", keys[k]);
            return sweep_fail(rd, p, "unknown key, expected one of: ", allowed);
        }
    }
    return TD_OK;
}

/* A string member copied into dst (size n); required or optional. */
static td_status sweep_string(const td_sweep_reader *rd, const cJSON *obj, const char *path, const char *key,
                              bool required, char *dst, size_t n)
{
    char p[300];
    snprintf(p, sizeof p, "%s%s%s", path, *path ? "." : "", key);
    const cJSON *j = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (!j) return required ? sweep_fail(rd, p, "missing, expected a string", NULL) : TD_OK;
    if (!cJSON_IsString(j) || !j->valuestring[0])
        return sweep_fail(rd, p, "expected a non-empty string, got ", sweep_json_kind(j));
    if (strlen(j->valuestring) >= n) return sweep_fail(rd, p, "string too long", NULL);
    snprintf(dst, n, "%s", j->valuestring);
    return TD_OK;
}

/* Shortest text that reads back as the same double, so a level written 4.18879020478639 is passed
   on (and printed) as written rather than as 4.1887902047863896. */
void sweep_format_number(double v, char *dst, size_t n)
{
    for (int prec = 1; prec <= 17; ++prec) {
        snprintf(dst, n, "%.*g", prec, v);
        if (strtod(dst, NULL) == v) return;
    }
}

static td_status sweep_read_level(const td_sweep_reader *rd, const char *path, const cJSON *j, char **value,
                                  char **label)
{
    char text[128];
    const cJSON *v = j, *l = NULL;
    if (cJSON_IsObject(j)) {
        static const char *const keys[] = {"value", "label"};
        if (sweep_check_keys(rd, path, j, TD_TABLE(keys)) != TD_OK) return TD_ERR_INPUT;
        v = cJSON_GetObjectItemCaseSensitive(j, "value");
        l = cJSON_GetObjectItemCaseSensitive(j, "label");
        char p[400];
        if (!v) {
            snprintf(p, sizeof p, "%s.value", path);
            return sweep_fail(rd, p, "missing, expected a number or a string", NULL);
        }
        if (l && (!cJSON_IsString(l) || !l->valuestring[0])) {
            snprintf(p, sizeof p, "%s.label", path);
            return sweep_fail(rd, p, "expected a non-empty string, got ", sweep_json_kind(l));
        }
    }
    if (cJSON_IsNumber(v)) {
        if (!isfinite(v->valuedouble)) return sweep_fail(rd, path, "expected a finite number", NULL);
        sweep_format_number(v->valuedouble, text, sizeof text);
    } else if (cJSON_IsString(v) && v->valuestring[0]) {
        if (strlen(v->valuestring) >= sizeof text) return sweep_fail(rd, path, "level text too long", NULL);
        snprintf(text, sizeof text, "%s", v->valuestring);
    } else {
        return sweep_fail(rd, path, "expected a number, a string or {\"value\", \"label\"}, got ", sweep_json_kind(v));
    }
    *value = td_strdup(text);
    *label = td_strdup(l ? l->valuestring : text);
    if (strchr(*label, ',') || strchr(*label, '"') || strchr(*label, '\n')) {
        /* labels are csv cells written unquoted */
        return sweep_fail(rd, path, "a label may not contain a comma, a quote or a newline", NULL);
    }
    return TD_OK;
}

/* The required non-empty array root.key. */
static td_status sweep_array(const td_sweep_reader *rd, const cJSON *root, const char *key, const cJSON **out)
{
    const cJSON *a = cJSON_GetObjectItemCaseSensitive(root, key);
    if (!a) return sweep_fail(rd, key, "missing, expected a non-empty array", NULL);
    if (!cJSON_IsArray(a) || cJSON_GetArraySize(a) == 0)
        return sweep_fail(rd, key, "expected a non-empty array, got ", sweep_json_kind(a));
    *out = a;
    return TD_OK;
}

/* "set": one key path, or an array of them that all take the level (a resolved run's key and the
   analytic model's, e.g. ["vehicle.tracks[0].drive.w1", "analytic.tension.sprocket_speed"]); an
   entry {"key": ..., "levels": [...]} gives its key the level in its own terms, one text per level
   of the factor (*own[k], read by sweep_read_key_levels once the factor's levels are known). */
static td_status sweep_read_keys(const td_sweep_reader *rd, const cJSON *jf, const char *path, td_sweep_factor *fa,
                                 const cJSON **own)
{
    const cJSON *set = cJSON_GetObjectItemCaseSensitive(jf, "set");
    char p[340];
    snprintf(p, sizeof p, "%s.set", path);
    if (cJSON_IsString(set)) {
        if (sweep_string(rd, jf, path, "set", true, fa->key[0], sizeof fa->key[0]) != TD_OK) return TD_ERR_INPUT;
        fa->key_count = 1;
    } else if (cJSON_IsArray(set) && cJSON_GetArraySize(set) >= 1 && cJSON_GetArraySize(set) <= TD_SWEEP_KEYS_MAX) {
        for (const cJSON *entry = set->child; entry; entry = entry->next) {
            char q[360];
            snprintf(q, sizeof q, "%s[%d]", p, fa->key_count);
            own[fa->key_count] = NULL;
            const cJSON *k = entry;
            if (cJSON_IsObject(entry)) {
                static const char *const keys[] = {"key", "levels"};
                if (sweep_check_keys(rd, q, entry, TD_TABLE(keys)) != TD_OK) return TD_ERR_INPUT;
                own[fa->key_count] = cJSON_GetObjectItemCaseSensitive(entry, "levels");
                k = cJSON_GetObjectItemCaseSensitive(entry, "key");
                if (!own[fa->key_count] || !k) return sweep_fail(rd, q, "an object entry needs \"key\" and \"levels\"", NULL);
                snprintf(q + strlen(q), sizeof q - strlen(q), ".key");
            }
            if (!cJSON_IsString(k) || !k->valuestring[0])
                return sweep_fail(rd, q, "expected a non-empty key path string, got ", sweep_json_kind(k));
            if (strlen(k->valuestring) >= sizeof fa->key[0]) return sweep_fail(rd, q, "key path too long", NULL);
            for (int g = 0; g < fa->key_count; ++g)
                if (strcmp(fa->key[g], k->valuestring) == 0) return sweep_fail(rd, q, "repeats the key path ", k->valuestring);
            snprintf(fa->key[fa->key_count++], sizeof fa->key[0], "%s", k->valuestring);
        }
    } else if (!set) {
        return sweep_fail(rd, p, "missing, expected a key path or an array of them", NULL);
    } else {
        if (!cJSON_IsArray(set)) return sweep_fail(rd, p, "expected a key path or an array of them, got ", sweep_json_kind(set));
        char what[64];
        snprintf(what, sizeof what, "1..%d key path strings, got %d", TD_SWEEP_KEYS_MAX, cJSON_GetArraySize(set));
        return sweep_fail(rd, p, "expected an array of ", what);
    }
    for (int g = 0; g < fa->key_count; ++g)
        if (strchr(fa->key[g], '=')) return sweep_fail(rd, p, "a key path may not contain '='", NULL);
    return TD_OK;
}

/* A key's own levels: as many as the factor has, each a number or a string (no labels: the
   factor's labels name the levels). */
static td_status sweep_read_key_levels(const td_sweep_reader *rd, const char *path, int k, const cJSON *lv,
                                       td_sweep_factor *fa)
{
    char p[360];
    snprintf(p, sizeof p, "%s.set[%d].levels", path, k);
    if (!cJSON_IsArray(lv) || cJSON_GetArraySize(lv) != fa->level_count) {
        char what[64];
        snprintf(what, sizeof what, "%d, as the factor's levels", fa->level_count);
        return sweep_fail(rd, p, "expected an array of as many levels as the factor has: ", what);
    }
    fa->key_value[k] = td_calloc((size_t)fa->level_count, sizeof(char *));
    int l = 0;
    for (const cJSON *jl = lv->child; jl; jl = jl->next, ++l) {
        char q[380], *label = NULL;
        snprintf(q, sizeof q, "%s[%d]", p, l);
        if (cJSON_IsObject(jl)) return sweep_fail(rd, q, "expected a number or a string (the factor's level labels apply)", NULL);
        td_status st = sweep_read_level(rd, q, jl, &fa->key_value[k][l], &label);
        td_free(label);
        if (st != TD_OK) return st;
    }
    return TD_OK;
}

const char *sweep_factor_value(const td_sweep_factor *fa, int k, int l)
{
    return fa->key_value[k] ? fa->key_value[k][l] : fa->value[l];
}

char **sweep_run_overrides(const td_sweep_spec *s, int r, int *count)
{
    int nf = s->factor_count, n = 0;
    char **ov = td_calloc((size_t)nf * TD_SWEEP_KEYS_MAX + 1, sizeof(char *));
    for (int f = 0; f < nf; ++f) {
        const td_sweep_factor *fa = &s->factors[f];
        int level = s->design.level[r * nf + f];
        for (int k = 0; k < fa->key_count; ++k) {
            const char *v = sweep_factor_value(fa, k, level);
            size_t len = strlen(fa->key[k]) + strlen(v) + 2;
            ov[n] = td_alloc(len);
            snprintf(ov[n++], len, "%s=%s", fa->key[k], v);
        }
    }
    *count = n;
    return ov;
}

void sweep_run_overrides_free(char **ov, int count)
{
    for (int k = 0; k < count; ++k) td_free(ov[k]);
    td_free(ov);
}

static td_status sweep_read_factors(const td_sweep_reader *rd, const cJSON *root, td_sweep_spec *s)
{
    const cJSON *fs = NULL;
    if (sweep_array(rd, root, "factors", &fs) != TD_OK) return TD_ERR_INPUT;
    s->factor_count = cJSON_GetArraySize(fs);
    s->factors = td_calloc((size_t)s->factor_count, sizeof(td_sweep_factor));
    int f = 0;
    for (const cJSON *jf = fs->child; jf; jf = jf->next, ++f) {
        char path[300];
        snprintf(path, sizeof path, "factors[%d]", f);
        if (!cJSON_IsObject(jf)) return sweep_fail(rd, path, "expected an object, got ", sweep_json_kind(jf));
        static const char *const keys[] = {"name", "set", "levels"};
        if (sweep_check_keys(rd, path, jf, TD_TABLE(keys)) != TD_OK) return TD_ERR_INPUT;
        td_sweep_factor *fa = &s->factors[f];
        if (sweep_string(rd, jf, path, "name", true, fa->name, sizeof fa->name) != TD_OK) return TD_ERR_INPUT;
        const cJSON *own[TD_SWEEP_KEYS_MAX] = {0};
        if (sweep_read_keys(rd, jf, path, fa, own) != TD_OK) return TD_ERR_INPUT;
        if (strchr(fa->name, ',') || strchr(fa->name, '"'))
            return sweep_fail(rd, path, "name: a factor name may not contain a comma or a quote", NULL);
        for (int g = 0; g < f; ++g)
            if (strcmp(s->factors[g].name, fa->name) == 0)
                return sweep_fail(rd, path, "name: repeats the name of an earlier factor: ", fa->name);
        const cJSON *lv = cJSON_GetObjectItemCaseSensitive(jf, "levels");
        char lp[320];
        snprintf(lp, sizeof lp, "%s.levels", path);
        if (!lv) return sweep_fail(rd, lp, "missing, expected an array of at least 2 levels", NULL);
        if (!cJSON_IsArray(lv) || cJSON_GetArraySize(lv) < 2)
            return sweep_fail(rd, lp, "expected an array of at least 2 levels", NULL);
        fa->level_count = cJSON_GetArraySize(lv);
        fa->value = td_calloc((size_t)fa->level_count, sizeof(char *));
        fa->label = td_calloc((size_t)fa->level_count, sizeof(char *));
        int l = 0;
        for (const cJSON *jl = lv->child; jl; jl = jl->next, ++l) {
            char p[340];
            snprintf(p, sizeof p, "%s[%d]", lp, l);
            if (sweep_read_level(rd, p, jl, &fa->value[l], &fa->label[l]) != TD_OK) return TD_ERR_INPUT;
            for (int m = 0; m < l; ++m)
                if (strcmp(fa->value[m], fa->value[l]) == 0)
                    return sweep_fail(rd, p, "repeats an earlier level: ", fa->value[l]);
        }
        for (int k = 0; k < fa->key_count; ++k)
            if (own[k] && sweep_read_key_levels(rd, path, k, own[k], fa) != TD_OK) return TD_ERR_INPUT;
    }
    return TD_OK;
}

/* Every resolved response with a model_output gets a column "<name>_model" after all the given
   ones, evaluated by the sweep's analytic model on the same design point: the two designs are then
   analysed alike and set side by side (design_compare.csv). */
static td_status sweep_add_model_columns(const td_sweep_reader *rd, td_sweep_spec *s)
{
    int n = s->response_count, extra = 0;
    for (int i = 0; i < n; ++i) extra += s->responses[i].model_output[0] != 0;
    if (!extra) return TD_OK;
    s->responses = td_realloc(s->responses, (size_t)(n + extra) * sizeof *s->responses);
    for (int i = 0; i < n; ++i) {
        if (!s->responses[i].model_output[0]) continue;
        td_sweep_response *m = &s->responses[s->response_count];
        memset(m, 0, sizeof *m);
        char path[300];
        snprintf(path, sizeof path, "responses[%d].model_output", i);
        if (strlen(s->responses[i].name) + 6 >= sizeof m->name) return sweep_fail(rd, path, "the response name is too long to add _model", NULL);
        size_t len = strlen(s->responses[i].name);  /* fits: checked just above */
        memcpy(m->name, s->responses[i].name, len);
        memcpy(m->name + len, "_model", sizeof "_model");
        snprintf(m->unit, sizeof m->unit, "%s", s->responses[i].unit);
        snprintf(m->model_output, sizeof m->model_output, "%s", s->responses[i].model_output);
        m->model_of = i;
        for (int g = 0; g < s->response_count; ++g)
            if (strcmp(s->responses[g].name, m->name) == 0)
                return sweep_fail(rd, path, "its model column's name is taken by another response: ", m->name);
        for (int f = 0; f < s->factor_count; ++f)
            if (strcmp(s->factors[f].name, m->name) == 0)
                return sweep_fail(rd, path, "its model column's name is taken by a factor: ", m->name);
        s->response_count++;
    }
    return TD_OK;
}

static td_status sweep_read_responses(const td_sweep_reader *rd, const cJSON *root, td_sweep_spec *s)
{
    const cJSON *rs = NULL;
    if (sweep_array(rd, root, "responses", &rs) != TD_OK) return TD_ERR_INPUT;
    s->response_count = cJSON_GetArraySize(rs);
    s->responses = td_calloc((size_t)s->response_count, sizeof(td_sweep_response));
    int i = 0;
    for (const cJSON *jr = rs->child; jr; jr = jr->next, ++i) {
        char path[300];
        snprintf(path, sizeof path, "responses[%d]", i);
        td_sweep_response *r = &s->responses[i];
        if (cJSON_IsString(jr) && jr->valuestring[0]) {
            if (strlen(jr->valuestring) >= sizeof r->name) return sweep_fail(rd, path, "name too long", NULL);
            snprintf(r->name, sizeof r->name, "%s", jr->valuestring);
        } else if (cJSON_IsObject(jr)) {
            static const char *const keys[] = {"name", "unit", "sensor", "stat", "model_output"};
            if (sweep_check_keys(rd, path, jr, TD_TABLE(keys)) != TD_OK) return TD_ERR_INPUT;
            if (sweep_string(rd, jr, path, "name", true, r->name, sizeof r->name) != TD_OK ||
                sweep_string(rd, jr, path, "unit", false, r->unit, sizeof r->unit) != TD_OK ||
                sweep_string(rd, jr, path, "sensor", false, r->sensor, sizeof r->sensor) != TD_OK ||
                sweep_string(rd, jr, path, "stat", false, r->stat, sizeof r->stat) != TD_OK ||
                sweep_string(rd, jr, path, "model_output", false, r->model_output, sizeof r->model_output) != TD_OK)
                return TD_ERR_INPUT;
        } else {
            return sweep_fail(rd, path, "expected a name or an object {\"name\", \"unit\", \"sensor\", \"stat\"}, got ",
                              sweep_json_kind(jr));
        }
        if (strchr(r->name, ',') || strchr(r->name, '"'))
            return sweep_fail(rd, path, "a response name may not contain a comma or a quote", NULL);
        for (int g = 0; g < i; ++g)
            if (strcmp(s->responses[g].name, r->name) == 0)
                return sweep_fail(rd, path, "repeats the name of an earlier response: ", r->name);
        for (int f = 0; f < s->factor_count; ++f)
            if (strcmp(s->factors[f].name, r->name) == 0)
                return sweep_fail(rd, path, "has the name of a factor: ", r->name);
        if (s->mode == TD_SWEEP_RESOLVED) {
            if (!r->sensor[0]) return sweep_fail(rd, path, "a resolved sweep needs \"sensor\" and \"stat\" (from summary.json)", NULL);
            if (!r->stat[0]) snprintf(r->stat, sizeof r->stat, "mean");
            static const char *const stats[] = {"min", "max", "mean", "rms", "min_filtered", "max_filtered"};
            bool known = false;
            for (int k = 0; k < TD_COUNT(stats); ++k) known = known || strcmp(r->stat, stats[k]) == 0;
            if (!known)
                return sweep_fail(rd, path, "stat: expected min, max, mean, rms, min_filtered or max_filtered, got ", r->stat);
        } else if (r->sensor[0] || r->stat[0] || r->model_output[0]) {
            return sweep_fail(rd, path, "\"sensor\"/\"stat\"/\"model_output\" are for resolved sweeps; an analytic response is named by its output", NULL);
        }
    }
    for (int k = 0; k < s->response_count; ++k) s->responses[k].model_of = -1;
    return sweep_add_model_columns(rd, s);
}

/* 1-based integer in [1, hi] */
static td_status sweep_index(const td_sweep_reader *rd, const char *path, const cJSON *j, int hi, int *out)
{
    if (!cJSON_IsNumber(j) || j->valuedouble != floor(j->valuedouble) || j->valuedouble < 1 || j->valuedouble > hi) {
        char what[64];
        snprintf(what, sizeof what, "1..%d, got %s", hi, sweep_json_kind(j));
        if (cJSON_IsNumber(j)) snprintf(what, sizeof what, "1..%d, got %g", hi, j->valuedouble);
        return sweep_fail(rd, path, "expected an integer in ", what);
    }
    *out = (int)j->valuedouble - 1;
    return TD_OK;
}

static td_status sweep_read_design(const td_sweep_reader *rd, const cJSON *root, td_sweep_spec *s)
{
    const cJSON *d = cJSON_GetObjectItemCaseSensitive(root, "design");
    if (!d) return sweep_fail(rd, "design", "missing, expected an object with \"type\"", NULL);
    if (!cJSON_IsObject(d)) return sweep_fail(rd, "design", "expected an object, got ", sweep_json_kind(d));
    char type[32];
    if (sweep_string(rd, d, "design", "type", true, type, sizeof type) != TD_OK) return TD_ERR_INPUT;
    int nf = s->factor_count;
    int *lc = td_calloc((size_t)nf, sizeof(int));
    for (int f = 0; f < nf; ++f) lc[f] = s->factors[f].level_count;
    td_error derr = {0};
    td_status st = TD_OK;
    if (strcmp(type, "factorial") == 0) {
        static const char *const keys[] = {"type"};
        st = sweep_check_keys(rd, "design", d, TD_TABLE(keys));
        if (st == TD_OK) {
            snprintf(s->design_name, sizeof s->design_name, "full factorial");
            st = doe_factorial(nf, lc, TD_SWEEP_MAX_RUNS, &s->design, &derr);
        }
    } else if (strcmp(type, "list") == 0) {
        static const char *const keys[] = {"type", "runs"};
        st = sweep_check_keys(rd, "design", d, TD_TABLE(keys));
        const cJSON *runs = cJSON_GetObjectItemCaseSensitive(d, "runs");
        if (st == TD_OK && (!cJSON_IsArray(runs) || cJSON_GetArraySize(runs) == 0 ||
                            cJSON_GetArraySize(runs) > TD_SWEEP_MAX_RUNS))
            st = sweep_fail(rd, "design.runs", "expected an array of runs, each an array of 1-based level numbers", NULL);
        if (st == TD_OK) {
            int n = cJSON_GetArraySize(runs);
            int *lv = td_calloc((size_t)n * (size_t)nf, sizeof(int));
            int r = 0;
            for (const cJSON *jr = runs->child; st == TD_OK && jr; jr = jr->next, ++r) {
                char p[64];
                snprintf(p, sizeof p, "design.runs[%d]", r);
                if (!cJSON_IsArray(jr) || cJSON_GetArraySize(jr) != nf) {
                    char what[64];
                    snprintf(what, sizeof what, "%d level numbers, one per factor", nf);
                    st = sweep_fail(rd, p, "expected an array of ", what);
                    break;
                }
                int f = 0;
                for (const cJSON *jl = jr->child; st == TD_OK && jl; jl = jl->next, ++f) {
                    char pl[80];
                    snprintf(pl, sizeof pl, "%s[%d]", p, f);
                    st = sweep_index(rd, pl, jl, lc[f], &lv[r * nf + f]);
                }
            }
            if (st == TD_OK) {
                snprintf(s->design_name, sizeof s->design_name, "list");
                st = doe_list(nf, lc, n, lv, &s->design, &derr);
            }
            td_free(lv);
        }
    } else if (strcmp(type, "orthogonal") == 0) {
        static const char *const keys[] = {"type", "array", "columns", "run_order"};
        st = sweep_check_keys(rd, "design", d, TD_TABLE(keys));
        char name[32] = "";
        if (st == TD_OK) st = sweep_string(rd, d, "design", "array", true, name, sizeof name);
        const td_oa *a = st == TD_OK ? doe_array_find(name) : NULL;
        if (st == TD_OK && !a) {
            char known[128] = "";
            for (int i = 0; i < doe_array_count(); ++i)
                snprintf(known + strlen(known), sizeof known - strlen(known), "%s%s", i ? ", " : "", doe_array_at(i)->full_name);
            st = sweep_fail(rd, "design.array", "unknown array, expected one of: ", known);
        }
        int *col = td_calloc((size_t)nf, sizeof(int));
        int *order = NULL;
        const cJSON *cols = cJSON_GetObjectItemCaseSensitive(d, "columns");
        if (st == TD_OK && !cJSON_IsObject(cols))
            st = sweep_fail(rd, "design.columns", "expected an object {factor name: 1-based column}, got ", sweep_json_kind(cols));
        if (st == TD_OK) {
            for (const cJSON *jc = cols->child; st == TD_OK && jc; jc = jc->next) {
                bool known = false;
                for (int f = 0; f < nf; ++f) known = known || strcmp(jc->string, s->factors[f].name) == 0;
                if (!known) {
                    char p[300];
                    snprintf(p, sizeof p, "design.columns.%s", jc->string);
                    st = sweep_fail(rd, p, "no factor has this name", NULL);
                }
            }
            for (int f = 0; st == TD_OK && f < nf; ++f) {
                char p[300];
                snprintf(p, sizeof p, "design.columns.%s", s->factors[f].name);
                const cJSON *jc = cJSON_GetObjectItemCaseSensitive(cols, s->factors[f].name);
                if (!jc) st = sweep_fail(rd, p, "missing, expected the column of this factor", NULL);
                else st = sweep_index(rd, p, jc, a->column_count, &col[f]);
                if (st == TD_OK && s->factors[f].level_count != a->level_count) {
                    char what[96];
                    snprintf(what, sizeof what, "%d, got %d", a->level_count, s->factors[f].level_count);
                    snprintf(p, sizeof p, "factors[%d].levels", f);
                    st = sweep_fail(rd, p, "the array's columns have a different number of levels: expected ", what);
                }
            }
        }
        const cJSON *ro = cJSON_GetObjectItemCaseSensitive(d, "run_order");
        if (st == TD_OK && ro) {
            if (!cJSON_IsArray(ro) || cJSON_GetArraySize(ro) != a->run_count) {
                char what[64];
                snprintf(what, sizeof what, "%d row numbers of %s", a->run_count, a->full_name);
                st = sweep_fail(rd, "design.run_order", "expected an array of ", what);
            } else {
                order = td_calloc((size_t)a->run_count, sizeof(int));
                int r = 0;
                for (const cJSON *jr = ro->child; st == TD_OK && jr; jr = jr->next, ++r) {
                    char p[64];
                    snprintf(p, sizeof p, "design.run_order[%d]", r);
                    st = sweep_index(rd, p, jr, a->run_count, &order[r]);
                }
            }
        }
        if (st == TD_OK) {
            snprintf(s->design_name, sizeof s->design_name, "%s", a->full_name);
            st = doe_orthogonal(a, nf, col, lc, order, &s->design, &derr);
        }
        td_free(col);
        td_free(order);
    } else {
        st = sweep_fail(rd, "design.type", "expected \"factorial\", \"list\" or \"orthogonal\", got ", type);
    }
    td_free(lc);
    if (st == TD_OK) return TD_OK;
    if (td_error_is_set(&derr)) return sweep_fail(rd, "design", derr.msg, NULL);
    return st;
}

/* Line of the byte at offset, for JSON syntax errors. */
static int sweep_line_of(const char *text, const char *at)
{
    int line = 1;
    for (const char *p = text; p < at && *p; ++p) line += *p == '\n';
    return line;
}

static char *sweep_read_text(const char *path, td_error *err)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        td_error_set(err, TD_ERR_INPUT, "%s: cannot open the sweep file", path);
        return NULL;
    }
    char *text = NULL;
    size_t len = 0, cap = 0, got;
    char buf[8192];
    while ((got = fread(buf, 1, sizeof buf, f)) > 0) {
        if (len + got + 1 > cap) {
            cap = 2 * (len + got + 1);
            text = td_realloc(text, cap);
        }
        memcpy(text + len, buf, got);
        len += got;
    }
    fclose(f);
    if (!text) text = td_calloc(1, 1);
    text[len] = 0;
    return text;
}

/* The base case: relative to the sweep file's directory first, then to the working directory. */
static td_status sweep_resolve_case(const td_sweep_reader *rd, const char *sweep_path, const char *given,
                                    char *out, size_t n)
{
    const char *slash = strrchr(sweep_path, '/');
    if (given[0] != '/' && slash) {
        int len = snprintf(out, n, "%.*s/%s", (int)(slash - sweep_path), sweep_path, given);
        FILE *f = len < (int)n ? fopen(out, "rb") : NULL;
        if (f) {
            fclose(f);
            return TD_OK;
        }
    }
    snprintf(out, n, "%s", given);
    FILE *f = fopen(out, "rb");
    if (f) {
        fclose(f);
        return TD_OK;
    }
    return sweep_fail(rd, "case", "cannot open the base case ", given);
}

td_status sweep_file_load(const char *path, td_sweep_spec *s, td_error *err)
{
    memset(s, 0, sizeof *s);
    snprintf(s->path, sizeof s->path, "%s", path);
    char *text = sweep_read_text(path, err);
    if (!text) return TD_ERR_INPUT;
    td_sweep_reader rd = {path, err};
    const char *end = NULL;
    cJSON *root = cJSON_ParseWithOpts(text, &end, true);
    td_status st = TD_OK;
    if (!root) {
        const char *at = cJSON_GetErrorPtr();
        st = td_error_set(err, TD_ERR_INPUT, "%s: line %d: not valid JSON", path, at ? sweep_line_of(text, at) : 1);
        goto done;
    }
    if (!cJSON_IsObject(root)) {
        st = td_error_set(err, TD_ERR_INPUT, "%s: expected a JSON object at the top level", path);
        goto done;
    }
    static const char *const keys[] = {"name", "description", "case", "mode", "model", "factors", "design", "responses"};
    if ((st = sweep_check_keys(&rd, "", root, TD_TABLE(keys))) != TD_OK) goto done;

    const char *base = strrchr(path, '/') ? strrchr(path, '/') + 1 : path;
    snprintf(s->name, sizeof s->name, "%.*s", (int)(strcspn(base, ".")), base);
    if ((st = sweep_string(&rd, root, "", "name", false, s->name, sizeof s->name)) != TD_OK) goto done;
    char case_given[512], mode[32];
    if ((st = sweep_string(&rd, root, "", "case", true, case_given, sizeof case_given)) != TD_OK) goto done;
    if ((st = sweep_string(&rd, root, "", "mode", true, mode, sizeof mode)) != TD_OK) goto done;
    if (strcmp(mode, "resolved") == 0) {
        s->mode = TD_SWEEP_RESOLVED;
        if ((st = sweep_string(&rd, root, "", "model", false, s->model, sizeof s->model)) != TD_OK) goto done;
    } else if (strcmp(mode, "analytic") == 0) {
        s->mode = TD_SWEEP_ANALYTIC;
        if ((st = sweep_string(&rd, root, "", "model", true, s->model, sizeof s->model)) != TD_OK) goto done;
    } else {
        st = sweep_fail(&rd, "mode", "expected \"resolved\" or \"analytic\", got ", mode);
        goto done;
    }
    if ((st = sweep_read_factors(&rd, root, s)) != TD_OK) goto done;
    if ((st = sweep_read_design(&rd, root, s)) != TD_OK) goto done;
    if ((st = sweep_read_responses(&rd, root, s)) != TD_OK) goto done;
    if (s->mode == TD_SWEEP_RESOLVED) {
        bool any = false;
        for (int i = 0; i < s->response_count; ++i) any = any || s->responses[i].model_of >= 0;
        if (s->model[0] && !any) {
            st = sweep_fail(&rd, "model", "a resolved sweep names a model only for its responses' \"model_output\"; none has one", NULL);
            goto done;
        }
        if (any && !s->model[0]) snprintf(s->model, sizeof s->model, "tension");
    }
    st = sweep_resolve_case(&rd, path, case_given, s->case_path, sizeof s->case_path);
done:
    cJSON_Delete(root);
    td_free(text);
    if (st != TD_OK) sweep_file_free(s);
    return st;
}

void sweep_file_free(td_sweep_spec *s)
{
    if (!s) return;
    for (int f = 0; s->factors && f < s->factor_count; ++f) {
        for (int l = 0; l < s->factors[f].level_count; ++l) {
            if (s->factors[f].value) td_free(s->factors[f].value[l]);
            if (s->factors[f].label) td_free(s->factors[f].label[l]);
            for (int k = 0; k < TD_SWEEP_KEYS_MAX; ++k)
                if (s->factors[f].key_value[k]) td_free(s->factors[f].key_value[k][l]);
        }
        for (int k = 0; k < TD_SWEEP_KEYS_MAX; ++k) td_free(s->factors[f].key_value[k]);
        td_free(s->factors[f].value);
        td_free(s->factors[f].label);
    }
    td_free(s->factors);
    td_free(s->responses);
    doe_free(&s->design);
    memset(s, 0, sizeof *s);
}

/* src/io/case_read.c: the checked getters every section reader uses, and case_read_params, the
 * generic reader of a descriptor table (laws, elements, and any later params struct).
 *
 * Messages follow SPEC 4: "file: json.path: expected a positive length, got -0.07". Unknown keys
 * are always errors, with the nearest valid key suggested (edit distance), because a typo that
 * is silently ignored runs the wrong simulation.
 */
#include "case_internal.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "units.h"

bool case_fail(case_reader *r, const char *path, const char *fmt, ...)
{
    char msg[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    char part[1024];
    const char *file = case_blame(r, path ? path : "", part, sizeof part) ? part : r->file;
    if (path && path[0]) td_error_set(r->err, TD_ERR_INPUT, "%s: %s: %s", file, path, msg);
    else td_error_set(r->err, TD_ERR_INPUT, "%s: %s", file, msg);
    return false;
}

void case_path_index(char *out, const char *path, int index)
{
    if (snprintf(out, CASE_PATH_MAX, "%s[%d]", path, index) >= CASE_PATH_MAX) out[CASE_PATH_MAX - 1] = 0;
}

void case_path_key(char *out, const char *path, const char *key)
{
    int w = path && path[0] ? snprintf(out, CASE_PATH_MAX, "%s.%s", path, key) : snprintf(out, CASE_PATH_MAX, "%s", key);
    if (w >= CASE_PATH_MAX) out[CASE_PATH_MAX - 1] = 0;
}

void case_describe(const cJSON *v, char *out, int size)
{
    if (!v) { snprintf(out, (size_t)size, "nothing"); return; }
    if (cJSON_IsNumber(v)) { snprintf(out, (size_t)size, "%.9g", v->valuedouble); return; }
    char *text = cJSON_PrintUnformatted(v);
    if (!text) { snprintf(out, (size_t)size, "a value"); return; }
    if ((int)strlen(text) > 40) snprintf(out, (size_t)size, "%.37s...", text);
    else snprintf(out, (size_t)size, "%s", text);
    cJSON_free(text);
}

/* Levenshtein distance, capped at 31 characters (keys are short). */
static int edit_distance(const char *a, const char *b)
{
    int la = (int)strlen(a), lb = (int)strlen(b);
    if (la > 31) la = 31;
    if (lb > 31) lb = 31;
    int row[32];
    for (int j = 0; j <= lb; ++j) row[j] = j;
    for (int i = 1; i <= la; ++i) {
        int diag = row[0];
        row[0] = i;
        for (int j = 1; j <= lb; ++j) {
            int up = row[j];
            int cost = a[i - 1] == b[j - 1] ? 0 : 1;
            int best = diag + cost;
            if (up + 1 < best) best = up + 1;
            if (row[j - 1] + 1 < best) best = row[j - 1] + 1;
            row[j] = best;
            diag = up;
        }
    }
    return row[lb];
}

static bool is_comment_key(const char *k) { return strcmp(k, "why") == 0 || strcmp(k, "comment") == 0; }

bool case_expect_object(case_reader *r, const char *path, const cJSON *v)
{
    if (cJSON_IsObject(v)) return true;
    char got[64];
    case_describe(v, got, sizeof got);
    return case_fail(r, path, "expected an object {...}, got %s", got);
}

bool case_expect_array(case_reader *r, const char *path, const cJSON *v, int min_count)
{
    char got[64];
    if (!cJSON_IsArray(v)) {
        case_describe(v, got, sizeof got);
        return case_fail(r, path, "expected an array [...], got %s", got);
    }
    if (cJSON_GetArraySize(v) < min_count)
        return case_fail(r, path, "expected at least %d entr%s, got %d", min_count, min_count == 1 ? "y" : "ies",
                         cJSON_GetArraySize(v));
    return true;
}

bool case_check_keys(case_reader *r, const char *path, const cJSON *obj, const char *const *allowed, int count)
{
    if (!case_expect_object(r, path, obj)) return false;
    for (const cJSON *it = obj->child; it; it = it->next) {
        for (const cJSON *jt = obj->child; jt != it; jt = jt->next)
            if (strcmp(jt->string, it->string) == 0) {
                r->blame = it;
                return case_fail(r, path, "key '%s' given twice", it->string);
            }
        if (is_comment_key(it->string)) continue;
        bool known = false;
        for (int i = 0; i < count && !known; ++i) known = strcmp(allowed[i], it->string) == 0;
        if (known) continue;
        int best = -1, best_d = 1 << 30;
        for (int i = 0; i < count; ++i) {
            int d = edit_distance(it->string, allowed[i]);
            if (d < best_d) { best_d = d; best = i; }
        }
        int len = (int)strlen(it->string);
        r->blame = it;  /* the file that wrote the key, not the one that made the object */
        if (best >= 0 && best_d <= (len > 6 ? len / 3 : 2))
            return case_fail(r, path, "unknown key '%s' (did you mean '%s'?)", it->string, allowed[best]);
        char list[512] = "";
        size_t used = 0;
        for (int i = 0; i < count && used < sizeof list - 1; ++i) {
            int w = snprintf(list + used, sizeof list - used, "%s%s", i ? ", " : "", allowed[i]);
            if (w < 0) break;
            used += (size_t)w;
        }
        return case_fail(r, path, "unknown key '%s' (valid keys: %s)", it->string, count ? list : "none");
    }
    return true;
}

static const char *bound_word(td_bound b)
{
    switch (b) {
    case TD_POSITIVE: return "positive ";
    case TD_NONNEG: return "non-negative ";
    default: return "";
    }
}

static bool bound_ok(td_bound b, double x)
{
    switch (b) {
    case TD_POSITIVE: return x > 0.0;
    case TD_NONNEG: return x >= 0.0;
    case TD_UNIT: return x >= 0.0 && x <= 1.0;
    case TD_UNIT_OPEN: return x > 0.0 && x <= 1.0;
    default: return true;
    }
}

static void expected_phrase(td_quantity q, td_bound b, char *out, size_t size)
{
    const char *name = units_quantity_name(q);
    const char *range = b == TD_UNIT ? " in [0, 1]" : b == TD_UNIT_OPEN ? " in (0, 1]" : "";
    const char *word = bound_word(b);
    const char *first = word[0] ? word : name;
    snprintf(out, size, "%s %s%s%s", strchr("aeiou", first[0]) ? "an" : "a", word, name, range);
}

bool case_number(case_reader *r, const char *path, const cJSON *v, td_quantity q, double exponent,
                 td_bound bound, double *out)
{
    char exp[96], got[64];
    expected_phrase(q, bound, exp, sizeof exp);
    double x;
    if (cJSON_IsNumber(v)) {
        x = v->valuedouble;
        if (!isfinite(x)) return case_fail(r, path, "expected %s, got a non-finite number", exp);
    } else if (cJSON_IsString(v)) {
        char why[256];
        if (!units_parse(v->valuestring, q, exponent, &x, why, (int)sizeof why))
            return case_fail(r, path, "%s", why);
    } else {
        case_describe(v, got, sizeof got);
        return case_fail(r, path, "expected %s (a number, or a string with a unit such as \"%s\"), got %s", exp,
                         units_si_symbol(q), got);
    }
    if (!bound_ok(bound, x)) {
        case_describe(v, got, sizeof got);
        if (cJSON_IsString(v)) return case_fail(r, path, "expected %s, got %s (%.9g %s)", exp, got, x, units_si_symbol(q));
        return case_fail(r, path, "expected %s, got %s", exp, got);
    }
    *out = x;
    return true;
}

bool case_opt_number(case_reader *r, const char *path, const cJSON *obj, const char *key, td_quantity q,
                     td_bound bound, double *out)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (!v) return true;
    char p[CASE_PATH_MAX];
    case_path_key(p, path, key);
    return case_number(r, p, v, q, 0.0, bound, out);
}

bool case_req_number(case_reader *r, const char *path, const cJSON *obj, const char *key, td_quantity q,
                     td_bound bound, double *out)
{
    if (!cJSON_GetObjectItemCaseSensitive(obj, key)) {
        char exp[96];
        expected_phrase(q, bound, exp, sizeof exp);
        return case_fail(r, path, "missing key '%s' (%s)", key, exp);
    }
    return case_opt_number(r, path, obj, key, q, bound, out);
}

bool case_vec3(case_reader *r, const char *path, const cJSON *v, td_quantity q, td_vec3 *out)
{
    double x[3];
    if (cJSON_IsString(v)) {
        /* "0 0 -9.81 m/s^2": three numbers, then one unit for all of them */
        const char *s = v->valuestring;
        char *end;
        for (int i = 0; i < 3; ++i) {
            x[i] = strtod(s, &end);
            if (end == s) return case_fail(r, path, "expected three numbers and a unit, got \"%s\"", v->valuestring);
            s = end;
        }
        while (*s == ' ') ++s;
        double f = 1.0;
        if (*s) {
            char why[256], one[128];
            snprintf(one, sizeof one, "1 %s", s);
            if (!units_parse(one, q, 0.0, &f, why, (int)sizeof why)) return case_fail(r, path, "%s", why);
        }
        for (int i = 0; i < 3; ++i) {
            x[i] *= f;
            if (!isfinite(x[i])) return case_fail(r, path, "expected a finite vector, got \"%s\"", v->valuestring);
        }
    } else {
        if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) != 3) {
            char got[64];
            case_describe(v, got, sizeof got);
            return case_fail(r, path, "expected a vector of 3 %ss ([x, y, z] or \"x y z %s\"), got %s",
                             units_quantity_name(q), units_si_symbol(q), got);
        }
        for (int i = 0; i < 3; ++i) {
            char p[CASE_PATH_MAX];
            case_path_index(p, path, i);
            if (!case_number(r, p, cJSON_GetArrayItem(v, i), q, 0.0, TD_ANY, &x[i])) return false;
        }
    }
    *out = v3(x[0], x[1], x[2]);
    return true;
}

bool case_opt_vec3(case_reader *r, const char *path, const cJSON *obj, const char *key, td_quantity q, td_vec3 *out)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (!v) return true;
    char p[CASE_PATH_MAX];
    case_path_key(p, path, key);
    return case_vec3(r, p, v, q, out);
}

bool case_opt_direction(case_reader *r, const char *path, const cJSON *obj, const char *key, td_vec3 *out)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (!v) return true;
    char p[CASE_PATH_MAX];
    case_path_key(p, path, key);
    td_vec3 d;
    if (!case_vec3(r, p, v, TD_Q_NUMBER, &d)) return false;
    if (!(v3_len(d) > 1e-12)) return case_fail(r, p, "expected a non-zero direction, got [0, 0, 0]");
    *out = v3_normalize(d);
    return true;
}

bool case_opt_orientation(case_reader *r, const char *path, const cJSON *obj, const char *key, td_quat *out)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (!v) return true;
    char p[CASE_PATH_MAX];
    case_path_key(p, path, key);
    if (cJSON_IsObject(v)) {
        static const char *const keys[] = {"axis", "angle"};
        if (!case_check_keys(r, p, v, keys, TD_COUNT(keys))) return false;
        if (!cJSON_GetObjectItemCaseSensitive(v, "axis")) return case_fail(r, p, "missing key 'axis' (a direction)");
        td_vec3 axis = v3(0, 0, 1);
        double angle = 0.0;
        if (!case_opt_direction(r, p, v, "axis", &axis) ||
            !case_req_number(r, p, v, "angle", TD_Q_ANGLE, TD_ANY, &angle))
            return false;
        *out = quat_from_axis_angle(axis, angle);
        return true;
    }
    if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) != 4) {
        char got[64];
        case_describe(v, got, sizeof got);
        return case_fail(r, p, "expected a quaternion [w, x, y, z] or {\"axis\": [...], \"angle\": ...}, got %s", got);
    }
    double q[4];
    for (int i = 0; i < 4; ++i) {
        char pi[CASE_PATH_MAX];
        case_path_index(pi, p, i);
        if (!case_number(r, pi, cJSON_GetArrayItem(v, i), TD_Q_NUMBER, 0.0, TD_ANY, &q[i])) return false;
    }
    td_quat u = quat(q[0], q[1], q[2], q[3]);
    double n = quat_norm(u);
    if (fabs(n - 1.0) > 1e-6)
        return case_fail(r, p, "expected a unit quaternion [w, x, y, z], got one of norm %.9g", n);
    *out = quat_normalize(u);
    return true;
}

bool case_opt_int(case_reader *r, const char *path, const cJSON *obj, const char *key, double lo, double hi, double *out)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (!v) return true;
    char p[CASE_PATH_MAX], got[64];
    case_path_key(p, path, key);
    if (!cJSON_IsNumber(v) || v->valuedouble != floor(v->valuedouble) || v->valuedouble < lo || v->valuedouble > hi) {
        case_describe(v, got, sizeof got);
        return case_fail(r, p, "expected an integer from %.0f to %.0f, got %s", lo, hi, got);
    }
    *out = v->valuedouble;
    return true;
}

bool case_opt_bool(case_reader *r, const char *path, const cJSON *obj, const char *key, bool *out)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (!v) return true;
    if (!cJSON_IsBool(v)) {
        char p[CASE_PATH_MAX], got[64];
        case_path_key(p, path, key);
        case_describe(v, got, sizeof got);
        return case_fail(r, p, "expected true or false, got %s", got);
    }
    *out = cJSON_IsTrue(v);
    return true;
}

bool case_name(case_reader *r, const char *path, const cJSON *obj, const char *key, bool required, char *out)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (!v) return required ? case_fail(r, path, "missing key '%s' (a name)", key) : true;
    char p[CASE_PATH_MAX], got[64];
    case_path_key(p, path, key);
    if (!cJSON_IsString(v) || !v->valuestring[0]) {
        case_describe(v, got, sizeof got);
        return case_fail(r, p, "expected a non-empty string, got %s", got);
    }
    if (strlen(v->valuestring) >= TD_NAME_MAX)
        return case_fail(r, p, "expected a name of at most %d characters, got %d", TD_NAME_MAX - 1,
                         (int)strlen(v->valuestring));
    snprintf(out, TD_NAME_MAX, "%s", v->valuestring);
    return true;
}

/* "\"a\", \"b\" or \"c\"" for a message. */
static void choice_list(const char *const *choices, int count, char *list, size_t size)
{
    size_t used = 0;
    list[0] = 0;
    for (int i = 0; i < count; ++i) {
        int w = snprintf(list + used, size - used, "%s\"%s\"", i ? i == count - 1 ? " or " : ", " : "", choices[i]);
        if (w < 0 || (size_t)w >= size - used) break;
        used += (size_t)w;
    }
}

bool case_choice(case_reader *r, const char *path, const cJSON *obj, const char *key, const char *const *choices,
                 int count, int *out)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (!v) return true;
    char p[CASE_PATH_MAX], got[64], list[256];
    case_path_key(p, path, key);
    if (cJSON_IsString(v))
        for (int i = 0; i < count; ++i)
            if (strcmp(choices[i], v->valuestring) == 0) { *out = i; return true; }
    choice_list(choices, count, list, sizeof list);
    case_describe(v, got, sizeof got);
    return case_fail(r, p, "expected %s, got %s", list, got);
}

bool case_registry(case_reader *r, const char *path, const cJSON *obj, const char *key, const char *what, int count,
                   const char *(*name_at)(int), int *out)
{
    char p[CASE_PATH_MAX], list[384] = "";
    case_path_key(p, path, key);
    size_t used = 0;
    for (int i = 0; i < count; ++i) {
        int w = snprintf(list + used, sizeof list - used, "%s\"%s\"", i ? ", " : "", name_at(i));
        if (w < 0 || (size_t)w >= sizeof list - used) break;
        used += (size_t)w;
    }
    if (!count) snprintf(list, sizeof list, "none in this build");
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (!v) return case_fail(r, path, "missing key '%s' (%s: %s)", key, what, list);
    if (cJSON_IsString(v))
        for (int i = 0; i < count; ++i)
            if (strcmp(name_at(i), v->valuestring) == 0) { *out = i; return true; }
    char got[64];
    case_describe(v, got, sizeof got);
    return case_fail(r, p, "expected %s (%s), got %s", what, list, got);
}

/* A TD_Q_CHOICE value: one of the names before the ':' of the descriptor's doc, stored as its index. */
static bool read_choice(case_reader *r, const char *path, const cJSON *v, const td_param_desc *d, double *slot)
{
    int k = cJSON_IsString(v) ? param_choice_index(d, v->valuestring) : -1;
    if (k >= 0) {
        *slot = (double)k;
        return true;
    }
    /* the names before the doc's ':', '|'-separated, in the words case_choice uses */
    char names[256], list[320], got[64];
    const char *choice[16];
    int count = 0;
    size_t n = d->doc ? strcspn(d->doc, ":") : 0;
    snprintf(names, sizeof names, "%.*s", (int)n, d->doc ? d->doc : "");
    for (char *c = names; *c && count < 16;) {
        choice[count++] = c;
        c += strcspn(c, "|");
        if (*c) *c++ = 0;
    }
    choice_list(choice, count, list, sizeof list);
    case_describe(v, got, sizeof got);
    return case_fail(r, path, "expected %s, got %s", list, got);
}

static const td_param_desc *find_desc(const td_param_desc *desc, int n, const char *name)
{
    for (int i = 0; i < n; ++i)
        if (strcmp(desc[i].name, name) == 0) return &desc[i];
    return NULL;
}

/* The exponent a dependent quantity needs: TD_Q_STIFFNESS_POW takes the "exponent" param of the
   same table, TD_Q_BEKKER_* take "n"; both are read in the first pass. */
static bool dependent(td_quantity q) { return q == TD_Q_STIFFNESS_POW || q == TD_Q_BEKKER_KC || q == TD_Q_BEKKER_KPHI; }

bool case_params(case_reader *r, const char *path, const cJSON *obj, const td_param_desc *desc, int desc_count,
                 void *base, const char *const *extra_keys, int extra_count)
{
    const char *keys[64];
    int nkeys = 0;
    for (int i = 0; i < desc_count && nkeys < 64; ++i) keys[nkeys++] = desc[i].name;
    for (int i = 0; i < extra_count && nkeys < 64; ++i) keys[nkeys++] = extra_keys[i];
    if (!case_check_keys(r, path, obj, keys, nkeys)) return false;
    for (int pass = 0; pass < 2; ++pass) {
        for (int i = 0; i < desc_count; ++i) {
            const td_param_desc *d = &desc[i];
            if (dependent(d->quantity) != (pass == 1)) continue;
            double *slot = (double *)((char *)base + d->offset);
            const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, d->name);
            if (!v) {
                if (d->flags & TD_REQUIRED) {
                    char exp[96] = "a name";
                    if (d->quantity != TD_Q_CHOICE) expected_phrase(d->quantity, d->bound, exp, sizeof exp);
                    return case_fail(r, path, "missing key '%s' (%s%s%s)", d->name, exp, d->doc ? ": " : "",
                                     d->doc ? d->doc : "");
                }
                *slot = d->default_value;
                continue;
            }
            double exponent = 0.0;
            if (pass == 1) {
                const char *dep = d->quantity == TD_Q_STIFFNESS_POW ? "exponent" : "n";
                const td_param_desc *e = find_desc(desc, desc_count, dep);
                exponent = e ? *(const double *)((const char *)base + e->offset) : 1.0;
            }
            char p[CASE_PATH_MAX];
            case_path_key(p, path, d->name);
            if (d->quantity == TD_Q_CHOICE) {
                if (!read_choice(r, p, v, d, slot)) return false;
            } else if (!case_number(r, p, v, d->quantity, exponent, d->bound, slot)) {
                return false;
            }
        }
    }
    return true;
}

td_status case_read_params(const char *file, const char *path, const void *json, const td_param_desc *desc,
                           int desc_count, void *base, td_error *err)
{
    case_reader r = {0};
    r.file = file;
    r.err = err;
    return case_params(&r, path, (const cJSON *)json, desc, desc_count, base, NULL, 0) ? TD_OK : TD_ERR_INPUT;
}

static int name_index(case_reader *r, const char *path, const char *name, const char *what, int count,
                      const char *(*name_of)(const td_case *, int))
{
    for (int i = 0; i < count; ++i)
        if (strcmp(name_of(r->c, i), name) == 0) return i;
    char list[384] = "";
    size_t used = 0;
    for (int i = 0; i < count; ++i) {
        int w = snprintf(list + used, sizeof list - used, "%s'%s'", i ? ", " : "", name_of(r->c, i));
        if (w < 0 || (size_t)w >= sizeof list - used) break;
        used += (size_t)w;
    }
    case_fail(r, path, "unknown %s '%s' (the case has %s)", what, name, count ? list : "none");
    return -1;
}

static const char *material_name(const td_case *c, int i) { return c->materials[i].name; }
static const char *body_name(const td_case *c, int i) { return c->bodies[i].body.name; }

int case_material_index(case_reader *r, const char *path, const char *name)
{
    return name_index(r, path, name, "material", r->c->material_count, material_name);
}

int case_body_index(case_reader *r, const char *path, const char *name)
{
    return name_index(r, path, name, "body", r->c->body_count, body_name);
}

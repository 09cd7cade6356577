/* src/io/case.c: case files (JSON) to a td_case (SPEC 1, 4).
 *
 * 1. The file is read whole and parsed by cJSON; a syntax error is reported with its line and
 *    column.
 * 2. A case may be made of parts: "include" names part files whose trees are merged under it
 *    (src/io/case_parts.c has the rules); what follows sees the merged tree only.
 * 3. --set overrides ("bodies[1].mass=30") are applied to the tree: the value is parsed as JSON
 *    when it is valid JSON, else taken as a string, so `--set dt=2e-5` and `--set dt="2e-5 s"`
 *    both work. Every step of the path must exist except the last key of an object, which may
 *    be new (it is then checked like any key, so a typo still fails with a suggestion).
 * 4. The tree as run is kept as text (c->params_json) for summary.json.
 * 5. Top-level sections are read by the table case_sections below, in table order (materials
 *    and meshes before the bodies that name them, bodies before elements). Keys not in the table
 *    are errors, like everywhere else; "why" and "comment" are accepted and ignored in any object.
 *
 * Adding a section ("track", "vehicle", "particles", "soil_bin", "terrain", "analytic"):
 *   write src/io/case_<section>.c with `bool case_read_<section>(case_reader *r, const cJSON *v,
 *   const char *path)` (v is NULL when the key is absent: apply defaults or do nothing), using the
 *   getters of case_internal.h; add its field(s) to td_case in case.h and its free to case_free;
 *   add one row to case_sections. A params struct with a td_param_desc table needs no code of its
 *   own: case_params reads it (units, bounds, required keys, defaults, unknown keys).
 */
#include "case_internal.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/memory.h"
#include "units.h"

/* ---- small top-level sections ------------------------------------------------------------- */

static bool read_name(case_reader *r, const cJSON *v, const char *path)
{
    if (!v) return true;
    if (!cJSON_IsString(v) || !v->valuestring[0] || strlen(v->valuestring) >= TD_NAME_MAX) {
        char got[64];
        case_describe(v, got, sizeof got);
        return case_fail(r, path, "expected a name of 1 to %d characters, got %s", TD_NAME_MAX - 1, got);
    }
    snprintf(r->c->name, TD_NAME_MAX, "%s", v->valuestring);
    return true;
}

static bool read_dt(case_reader *r, const cJSON *v, const char *path)
{
    if (!v) return case_fail(r, "", "missing key 'dt' (a positive time step, e.g. \"1e-5 s\")");
    return case_number(r, path, v, TD_Q_TIME, 0.0, TD_POSITIVE, &r->c->world.dt);
}

/* "integrator": "implicit" | "explicit", or {"type": ..., "tolerance", "max_iterations", "event_depth",
   "max_halvings", "error_tolerance", "soil_update"} (docs/integrator.md). */
static bool read_integrator(case_reader *r, const cJSON *v, const char *path)
{
    static const char *const kinds[] = {"implicit", "explicit"};
    td_world_spec *w = &r->c->world;
    if (!v) return true;
    if (cJSON_IsString(v)) {
        for (int i = 0; i < (int)TD_COUNT(kinds); ++i)
            if (strcmp(v->valuestring, kinds[i]) == 0) {
                w->integrator = (td_integrator)i;
                return true;
            }
        char got[64];
        case_describe(v, got, sizeof got);
        return case_fail(r, path, "expected \"implicit\" or \"explicit\", got %s", got);
    }
    static const char *const keys[] = {"type", "tolerance", "max_iterations", "event_depth", "max_halvings",
                                        "error_tolerance", "soil_update"};
    static const char *const soil_updates[] = {"converged", "every_iteration"};
    if (!case_expect_object(r, path, v) || !case_check_keys(r, path, v, keys, TD_COUNT(keys))) return false;
    int kind = (int)w->integrator, soil_update = w->implicit.soil_update;
    double iters = w->implicit.max_iterations, halvings = w->implicit.max_halvings;
    if (!case_choice(r, path, v, "type", kinds, TD_COUNT(kinds), &kind) ||
        !case_opt_number(r, path, v, "tolerance", TD_Q_SPEED, TD_POSITIVE, &w->implicit.tolerance) ||
        !case_opt_int(r, path, v, "max_iterations", 1, 1000, &iters) ||
        !case_opt_number(r, path, v, "event_depth", TD_Q_LENGTH, TD_POSITIVE, &w->implicit.event_depth) ||
        !case_opt_int(r, path, v, "max_halvings", 0, 20, &halvings) ||
        !case_opt_number(r, path, v, "error_tolerance", TD_Q_SPEED, TD_NONNEG, &w->implicit.error_tolerance) ||
        !case_choice(r, path, v, "soil_update", soil_updates, TD_COUNT(soil_updates), &soil_update))
        return false;
    w->implicit.soil_update = soil_update;
    w->integrator = (td_integrator)kind;
    w->implicit.max_iterations = (int)iters;
    w->implicit.max_halvings = (int)halvings;
    return true;
}

static bool read_duration(case_reader *r, const cJSON *v, const char *path)
{
    if (!v) return case_fail(r, "", "missing key 'duration' (a positive simulated time, e.g. \"1 s\")");
    return case_number(r, path, v, TD_Q_TIME, 0.0, TD_POSITIVE, &r->c->duration);
}

static bool read_gravity(case_reader *r, const cJSON *v, const char *path)
{
    return !v || case_vec3(r, path, v, TD_Q_ACCELERATION, &r->c->world.gravity);
}

static bool read_planar(case_reader *r, const cJSON *v, const char *path)
{
    if (!v) return true;
    if (cJSON_IsString(v) && strcmp(v->valuestring, "none") == 0) { r->c->world.planar = TD_PLANAR_NONE; return true; }
    if (cJSON_IsString(v) && strcmp(v->valuestring, "xz") == 0) { r->c->world.planar = TD_PLANAR_XZ; return true; }
    char got[64];
    case_describe(v, got, sizeof got);
    return case_fail(r, path, "expected \"none\" or \"xz\", got %s", got);
}

static bool read_threads(case_reader *r, const cJSON *v, const char *path)
{
    if (!v) return true;
    if (!cJSON_IsNumber(v) || v->valuedouble != floor(v->valuedouble) || v->valuedouble < 0 || v->valuedouble > 1024) {
        char got[64];
        case_describe(v, got, sizeof got);
        return case_fail(r, path, "expected a thread count from 0 (OpenMP default) to 1024, got %s", got);
    }
    r->c->world.threads = (int)v->valuedouble;
    return true;
}

/* "memory_limit": "4 GB" (core/memory.h): read before the sections whose inputs it bounds */
static bool read_memory_limit(case_reader *r, const cJSON *v, const char *path)
{
    r->c->memory_limit = TD_MEMORY_LIMIT_DEFAULT;
    return !v || case_number(r, path, v, TD_Q_MEMORY, 0.0, TD_POSITIVE, &r->c->memory_limit);
}

static bool read_output(case_reader *r, const cJSON *v, const char *path)
{
    td_case *c = r->c;
    /* default sampling: every 1 ms, or every step when the step is longer */
    c->output_interval = fmax(1e-3, c->world.dt);
    c->vtk_interval = 0.0;
    c->checkpoint_interval = 0.0;
    if (!v) return true;
    static const char *const keys[] = {"interval", "vtk_interval", "checkpoint_interval"};
    if (!case_check_keys(r, path, v, keys, TD_COUNT(keys)) ||
        !case_opt_number(r, path, v, "interval", TD_Q_TIME, TD_POSITIVE, &c->output_interval) ||
        !case_opt_number(r, path, v, "vtk_interval", TD_Q_TIME, TD_NONNEG, &c->vtk_interval) ||
        !case_opt_number(r, path, v, "checkpoint_interval", TD_Q_TIME, TD_NONNEG, &c->checkpoint_interval))
        return false;
    if (c->output_interval < c->world.dt)
        return case_fail(r, path, "interval %.9g s is shorter than dt %.9g s", c->output_interval, c->world.dt);
    if (c->checkpoint_interval > 0.0 && c->checkpoint_interval < c->world.dt)
        return case_fail(r, path, "checkpoint_interval %.9g s is shorter than dt %.9g s (0 or absent: no checkpoints)",
                         c->checkpoint_interval, c->world.dt);
    return true;
}

/* The reading order is the table order; a NULL reader means "accepted, no content". */
typedef struct case_section {
    const char *key;
    case_section_fn read;
} case_section;

static const case_section case_sections[] = {
    {"name", read_name},
    {"dt", read_dt},
    {"integrator", read_integrator},
    {"duration", read_duration},
    {"gravity", read_gravity},
    {"planar", read_planar},
    {"threads", read_threads},
    {"memory_limit", read_memory_limit},
    {"output", read_output},
    {"materials", case_read_materials},
    {"meshes", case_read_meshes},
    {"bodies", case_read_bodies},
    {"contacts", case_read_contacts},
    {"elements", case_read_elements},
    {"soil_bin", case_read_soil_bin},
    {"analytic", case_read_analytic},
    {"terrain", case_read_terrain},
    {"vehicle", case_read_vehicle},
    {"sensors", case_read_sensors},  /* last: sensors name the bodies and elements above */
};

/* ---- file, syntax errors, overrides ------------------------------------------------------- */

char *case_file_text(const char *path, case_text_fault *fault)
{
    *fault = CASE_TEXT_OK;
    FILE *f = fopen(path, "rb");
    if (!f) {
        *fault = CASE_TEXT_CANNOT_OPEN;
        return NULL;
    }
    size_t cap = 1 << 16, len = 0;
    char *buf = td_alloc(cap);
    for (size_t n; (n = fread(buf + len, 1, cap - len - 1, f)) > 0;) {
        len += n;
        if (len + 1 == cap) {
            cap *= 2;
            buf = td_realloc(buf, cap);
        }
    }
    bool bad = ferror(f) != 0;
    fclose(f);
    buf[len] = 0;
    if (bad || strlen(buf) != len) {
        td_free(buf);
        *fault = bad ? CASE_TEXT_READ_ERROR : CASE_TEXT_NUL;
        return NULL;
    }
    return buf;
}

static char *read_file(const char *path, td_error *err)
{
    case_text_fault fault;
    errno = 0;
    char *text = case_file_text(path, &fault);
    int saved = errno;
    if (fault == CASE_TEXT_CANNOT_OPEN)
        td_error_set(err, TD_ERR_INPUT, "%s: cannot open the case file: %s", path, strerror(saved));
    else if (fault == CASE_TEXT_READ_ERROR)
        td_error_set(err, TD_ERR_INPUT, "%s: cannot read the case file", path);
    else if (fault == CASE_TEXT_NUL)
        td_error_set(err, TD_ERR_INPUT, "%s: not a text file (contains a NUL byte)", path);
    return text;
}

void case_malformed(td_error *err, const char *file, const char *after, const char *text, const char *where)
{
    const char *at = where ? where : text;
    int line = 1, col = 1;
    for (const char *p = text; p < at && *p; ++p) {
        if (*p == '\n') { ++line; col = 1; }
        else ++col;
    }
    const char *near = where && *where ? where : "end of file";
    int near_len = (int)strcspn(near, "\r\n");
    td_error_set(err, TD_ERR_INPUT, "%s:%d:%d%s: malformed JSON near '%.*s'", file, line, col, after,
                 near_len < 24 ? near_len : 24, near);
}

/* Follows "a.b[2].c" in root. On success *parent is the object or array holding the last step,
   and *key / *index name it (index -1 for a key). */
static bool override_target(case_reader *r, cJSON *root, const char *path, const char *arg, cJSON **parent,
                            char *key, int *index)
{
    cJSON *node = root;
    const char *p = path;
    char so_far[CASE_PATH_MAX] = "";
    while (*p) {
        *parent = node;
        *index = -1;
        if (*p == '[') {
            char *end;
            long i = strtol(p + 1, &end, 10);
            if (end == p + 1 || *end != ']' || i < 0)
                return case_fail(r, "", "--set %s: expected an index like [2] after '%s'", arg, so_far);
            if (!cJSON_IsArray(node))
                return case_fail(r, "", "--set %s: '%s' is not an array", arg, so_far[0] ? so_far : "(top)");
            int n = cJSON_GetArraySize(node);
            if (i >= n) return case_fail(r, "", "--set %s: no %s[%ld] (it has %d entr%s)", arg, so_far, i, n, n == 1 ? "y" : "ies");
            *index = (int)i;
            char next[CASE_PATH_MAX];
            case_path_index(next, so_far, (int)i);
            memcpy(so_far, next, sizeof so_far);
            node = cJSON_GetArrayItem(node, (int)i);
            p = end + 1;
            if (*p == '.') ++p;
            continue;
        }
        size_t len = strcspn(p, ".[");
        if (len == 0 || len >= TD_NAME_MAX) return case_fail(r, "", "--set %s: bad path", arg);
        memcpy(key, p, len);
        key[len] = 0;
        p += len;
        if (*p == '.') ++p;
        if (!cJSON_IsObject(node))
            return case_fail(r, "", "--set %s: '%s' is not an object", arg, so_far[0] ? so_far : "(top)");
        cJSON *child = cJSON_GetObjectItemCaseSensitive(node, key);
        char next[CASE_PATH_MAX];
        case_path_key(next, so_far, key);
        memcpy(so_far, next, sizeof so_far);
        if (!child) {
            if (*p == 0) return true;  /* a new last key: the strict reader checks it */
            return case_fail(r, "", "--set %s: the case has no '%s'", arg, so_far);
        }
        node = child;
    }
    return true;
}

static bool apply_override(case_reader *r, cJSON *root, const char *arg)
{
    const char *eq = strchr(arg, '=');
    if (!eq || eq == arg) return case_fail(r, "", "--set %s: expected key.path=value", arg);
    char path[CASE_PATH_MAX];
    size_t plen = (size_t)(eq - arg);
    if (plen >= sizeof path) return case_fail(r, "", "--set %s: path too long", arg);
    memcpy(path, arg, plen);
    path[plen] = 0;
    cJSON *parent = NULL;
    char key[TD_NAME_MAX] = "";
    int index = -1;
    if (!override_target(r, root, path, arg, &parent, key, &index)) return false;
    const char *value = eq + 1;
    const char *end = NULL;
    cJSON *v = cJSON_ParseWithOpts(value, &end, 1);
    if (!v) v = cJSON_CreateString(value);
    if (index >= 0) cJSON_ReplaceItemInArray(parent, index, v);
    else if (cJSON_GetObjectItemCaseSensitive(parent, key)) cJSON_ReplaceItemInObjectCaseSensitive(parent, key, v);
    else cJSON_AddItemToObject(parent, key, v);
    return true;
}

/* ---- load, free --------------------------------------------------------------------------- */

static void case_defaults(td_case *c)
{
    c->world.dt = 0.0;
    c->world.gravity = v3(0.0, 0.0, -9.81);  /* m/s^2, z up */
    c->world.planar = TD_PLANAR_NONE;
    c->world.threads = 0;
    c->world.integrator = TD_INTEGRATOR_IMPLICIT;
    c->world.implicit = td_implicit_spec_default();
}

td_status case_load(const char *path, const char *const *overrides, int override_count, td_case *c, td_error *err)
{
    memset(c, 0, sizeof *c);
    case_defaults(c);
    snprintf(c->path, sizeof c->path, "%s", path);
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    snprintf(c->name, sizeof c->name, "%.*s", (int)strcspn(base, "."), base);

    case_reader r = {0};
    r.file = path;
    r.c = c;
    r.err = err;
    snprintf(r.dir, sizeof r.dir, "%.*s", base == path ? 0 : (int)(base - path - 1), path);
    if (base != path && r.dir[0] == 0) snprintf(r.dir, sizeof r.dir, "/");

    char *text = read_file(path, err);
    if (!text) return TD_ERR_INPUT;
    const char *where = NULL;
    cJSON *root = cJSON_ParseWithOpts(text, &where, 1);
    if (!root) {
        case_malformed(err, path, "", text, where);
        td_free(text);
        return TD_ERR_INPUT;
    }
    td_free(text);

    bool ok = case_expect_object(&r, "(top level)", root) && case_parts_expand(&r, &root);
    r.root = root;
    for (int i = 0; ok && i < override_count; ++i) ok = apply_override(&r, root, overrides[i]);
    if (ok) {
        char *run = cJSON_PrintUnformatted(root);
        c->params_json = td_strdup(run ? run : "{}");
        cJSON_free(run);
        const char *keys[TD_COUNT(case_sections)];
        for (int i = 0; i < TD_COUNT(case_sections); ++i) keys[i] = case_sections[i].key;
        ok = case_check_keys(&r, "(top level)", root, keys, TD_COUNT(keys));
    }
    for (int i = 0; ok && i < TD_COUNT(case_sections); ++i)
        ok = case_sections[i].read(&r, cJSON_GetObjectItemCaseSensitive(root, case_sections[i].key),
                                   case_sections[i].key);
    cJSON_Delete(root);
    case_parts_free(&r);
    td_free(r.mesh_names);
    if (!ok) {
        case_free(c);
        if (!td_error_is_set(err)) td_error_set(err, TD_ERR_INPUT, "%s: invalid case", path);
        return TD_ERR_INPUT;
    }
    return TD_OK;
}

void case_free(td_case *c)
{
    if (!c) return;
    td_free(c->materials);
    for (int i = 0; i < c->mesh_count; ++i) mesh_free(&c->meshes[i]);
    td_free(c->meshes);
    for (int i = 0; i < c->body_count; ++i) {
        td_case_body *b = &c->bodies[i];
        for (int s = 0; s < b->shape_count; ++s)
            if (b->shapes[s].kind == TD_SHAPE_CONVEX) td_free((void *)b->shapes[s].u.convex.points);
        td_free(b->shapes);
    }
    td_free(c->bodies);
    for (int i = 0; i < c->contact_count; ++i) td_free((void *)c->contacts[i].params);
    td_free(c->contacts);
    for (int i = 0; i < c->element_count; ++i) td_free((void *)c->elements[i].params);
    td_free(c->elements);
    for (int i = 0; i < c->sensor_count; ++i) {
        td_free((void *)c->sensors[i].params);
        td_free(c->sensors[i].state);
    }
    td_free(c->sensors);
    td_free(c->params_json);
    td_free(c->soil);
    td_free(c->analytic);
    td_free(c->vehicle);
    td_free(c->terrain);
    memset(c, 0, sizeof *c);
}

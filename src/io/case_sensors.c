/* src/io/case_sensors.c: "sensors" [{name, type, ...target, ...the kind's params, window, cutoff,
 * amplitude}] through the sensor-kind registry (src/sensor/sensor.h). What every sensor has is read here:
 * its name and type, its target (body and point | element and report | track and station: names
 * checked against the case, looked up in the built world by case_resolve_sensors), its window,
 * cutoff and amplitude. The kind's own parameters are read through its descriptor table by the
 * generic reader (case_params), as a contact law's are, so a new kind needs no code here. A key
 * that the kind would ignore (a point on an element sensor, an angle on a body sensor) is an error,
 * for the same reason unknown keys are.
 *
 * "window" is [t0, t1], or {"from", "to", "between"}: from "first_contact" or a time, to
 * "last_separation" or a time, between [A, B] two names, each an exciter of the terrain, the
 * vehicle (all its parts), a track (its shoes and wheels) or a body name or name prefix. The names
 * are checked here against what the case declares, and turned into shapes in the built world by
 * case_resolve_sensors. */
#include "case_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "mb/element.h"
#include "mb/vehicle.h"
#include "mb/world.h"
#include "sensor/sensor.h"
#include "terrain/terrain.h"

static const char *sensor_name(int i) { return td_sensor_kinds[i].name; }

/* One edge of a window object: the event word, or a time. */
static bool read_edge(case_reader *r, const char *path, const cJSON *w, const char *key, const char *event,
                      td_window_edge kind, td_window_edge *edge, double *t)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(w, key);
    char p[CASE_PATH_MAX];
    case_path_key(p, path, key);
    if (!v) return true;
    if (cJSON_IsString(v) && strcmp(v->valuestring, event) == 0) {
        *edge = kind;
        return true;
    }
    if (cJSON_IsString(v) && (strcmp(v->valuestring, "first_contact") == 0 || strcmp(v->valuestring, "last_separation") == 0))
        return case_fail(r, p, "expected \"%s\" or a time, got \"%s\"", event, v->valuestring);
    if (cJSON_IsString(v) && !strpbrk(v->valuestring, "0123456789"))
        return case_fail(r, p, "expected \"%s\" or a time, got \"%s\"", event, v->valuestring);
    return case_number(r, p, v, TD_Q_TIME, 0.0, TD_NONNEG, t);
}

/* A name of "between": an exciter, the vehicle, a track, or a body (prefix) of the case. Bodies of
   a vehicle exist only once it is built, so a name that is none of the others is checked then. */
static bool check_between_name(case_reader *r, const char *path, const char *name)
{
    const td_case *c = r->c;
    if (c->terrain)
        for (int i = 0; i < c->terrain->exciter_count; ++i)
            if (strcmp(c->terrain->exciters[i].name, name) == 0) return true;
    if (c->vehicle) return true;
    for (int i = 0; i < c->body_count; ++i) {
        const char *b = c->bodies[i].body.name;
        size_t n = strlen(name);
        if (strncmp(b, name, n) == 0 && (b[n] == 0 || b[n] == '.')) return true;
    }
    return case_fail(r, path, "expected an exciter, a vehicle, a track or a body (or body name prefix), got '%s'", name);
}

static bool read_window_object(case_reader *r, const char *p, const cJSON *w, td_sensor_spec *s)
{
    static const char *const keys[] = {"from", "to", "between"};
    if (!case_check_keys(r, p, w, keys, TD_COUNT(keys))) return false;
    if (!read_edge(r, p, w, "from", "first_contact", TD_WINDOW_FIRST_CONTACT, &s->window_from, &s->window_t0) ||
        !read_edge(r, p, w, "to", "last_separation", TD_WINDOW_LAST_SEPARATION, &s->window_to, &s->window_t1))
        return false;
    bool detected = s->window_from != TD_WINDOW_TIME || s->window_to != TD_WINDOW_TIME;
    const cJSON *b = cJSON_GetObjectItemCaseSensitive(w, "between");
    char pb[CASE_PATH_MAX];
    case_path_key(pb, p, "between");
    if (!detected && b)
        return case_fail(r, pb, "'between' names the contact of \"first_contact\" or \"last_separation\"; this window "
                                "has neither");
    if (detected) {
        if (!b) return case_fail(r, p, "expected 'between': [A, B], the two sides whose contact opens and closes the window");
        if (!cJSON_IsArray(b) || cJSON_GetArraySize(b) != 2) {
            char got[64];
            case_describe(b, got, sizeof got);
            return case_fail(r, pb, "expected two names [A, B] (a vehicle, track or body, and an exciter), got %s", got);
        }
        for (int k = 0; k < 2; ++k) {
            char pk[CASE_PATH_MAX];
            case_path_index(pk, pb, k);
            const cJSON *n = cJSON_GetArrayItem(b, k);
            if (!cJSON_IsString(n) || !n->valuestring[0] || strlen(n->valuestring) >= TD_NAME_MAX) {
                char got[64];
                case_describe(n, got, sizeof got);
                return case_fail(r, pk, "expected a name of 1 to %d characters, got %s", TD_NAME_MAX - 1, got);
            }
            if (!check_between_name(r, pk, n->valuestring)) return false;
            snprintf(s->between[k], sizeof s->between[k], "%s", n->valuestring);
        }
    }
    if (s->window_from == TD_WINDOW_TIME && s->window_t0 >= r->c->duration)
        return case_fail(r, p, "from (%.9g s) is not before the end of the run (duration %.9g s)", s->window_t0,
                         r->c->duration);
    if (s->window_from == TD_WINDOW_TIME && s->window_to == TD_WINDOW_TIME && !(s->window_t1 > s->window_t0))
        return case_fail(r, p, "to (%.9g s) must be after from (%.9g s)", s->window_t1, s->window_t0);
    return true;
}

static bool read_window(case_reader *r, const char *path, const cJSON *it, td_sensor_spec *s)
{
    const cJSON *w = cJSON_GetObjectItemCaseSensitive(it, "window");
    if (!w) return true;
    char p[CASE_PATH_MAX], p0[CASE_PATH_MAX], p1[CASE_PATH_MAX];
    case_path_key(p, path, "window");
    if (cJSON_IsObject(w)) return read_window_object(r, p, w, s);
    if (!cJSON_IsArray(w) || cJSON_GetArraySize(w) != 2) {
        char got[64];
        case_describe(w, got, sizeof got);
        return case_fail(r, p,
                         "expected a time window [t0, t1] or {\"from\": \"first_contact\", \"to\": \"last_separation\", "
                         "\"between\": [A, B]}, got %s",
                         got);
    }
    case_path_index(p0, p, 0);
    case_path_index(p1, p, 1);
    if (!case_number(r, p0, cJSON_GetArrayItem(w, 0), TD_Q_TIME, 0.0, TD_NONNEG, &s->window_t0) ||
        !case_number(r, p1, cJSON_GetArrayItem(w, 1), TD_Q_TIME, 0.0, TD_POSITIVE, &s->window_t1))
        return false;
    if (!(s->window_t1 > s->window_t0))
        return case_fail(r, p, "t1 (%.9g s) must be after t0 (%.9g s)", s->window_t1, s->window_t0);
    if (s->window_t0 >= r->c->duration)
        return case_fail(r, p, "t0 (%.9g s) is not before the end of the run (duration %.9g s)", s->window_t0,
                         r->c->duration);
    return true;
}

static bool read_report(case_reader *r, const char *path, const cJSON *it, td_sensor_spec *s)
{
    const td_element_info *info = &td_elements[r->c->elements[s->element].kind];
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(it, "report");
    char p[CASE_PATH_MAX], list[256] = "";
    case_path_key(p, path, "report");
    size_t used = 0;
    int count = 0;
    for (int i = 0; i < TD_ELEMENT_REPORT_MAX && info->report[i]; ++i, ++count) {
        int w = snprintf(list + used, sizeof list - used, "%s\"%s\"", i ? ", " : "", info->report[i]);
        if (w < 0 || (size_t)w >= sizeof list - used) break;
        used += (size_t)w;
    }
    if (!v) {
        if (count == 0) return case_fail(r, path, "element kind \"%s\" reports nothing", info->name);
        s->report = 0;  /* the kind's first report, its main output */
        return true;
    }
    if (cJSON_IsString(v))
        for (int i = 0; i < count; ++i)
            if (strcmp(info->report[i], v->valuestring) == 0) { s->report = i; return true; }
    char got[64];
    case_describe(v, got, sizeof got);
    return case_fail(r, p, "expected a report of element kind \"%s\" (%s), got %s", info->name,
                     count ? list : "none", got);
}

static bool read_amplitude(case_reader *r, const char *path, const cJSON *it, td_sensor_spec *s)
{
    const cJSON *a = cJSON_GetObjectItemCaseSensitive(it, "amplitude");
    if (!a) return true;
    char p[CASE_PATH_MAX];
    case_path_key(p, path, "amplitude");
    if (!case_expect_object(r, p, a)) return false;
    static const char *const keys[] = {"period"};
    if (!case_check_keys(r, p, a, keys, TD_COUNT(keys)) ||
        !case_req_number(r, p, a, "period", TD_Q_TIME, TD_POSITIVE, &s->amplitude_period))
        return false;
    s->has_amplitude = true;
    return true;
}

/* TD_SENSOR_ON_TRACK: "track" a track of the vehicle, "station" one of its wheels. */
static bool read_station(case_reader *r, const char *path, const cJSON *it, td_sensor_spec *s)
{
    char pt[CASE_PATH_MAX], ps[CASE_PATH_MAX];
    case_path_key(pt, path, "track");
    case_path_key(ps, path, "station");
    if (!case_name(r, path, it, "track", true, s->track_name) || !case_name(r, path, it, "station", true, s->station_name))
        return false;
    const td_vehicle_spec *v = r->c->vehicle;
    if (!v) return case_fail(r, pt, "a track_tension sensor needs a \"vehicle\" with tracks");
    const td_track_spec *t = NULL;
    char list[256] = "";
    size_t used = 0;
    for (int i = 0; i < v->track_count; ++i) {
        if (strcmp(v->tracks[i].name, s->track_name) == 0) t = &v->tracks[i];
        int w = snprintf(list + used, sizeof list - used, "%s'%s'", i ? ", " : "", v->tracks[i].name);
        if (w > 0 && (size_t)w < sizeof list - used) used += (size_t)w;
    }
    if (!t) return case_fail(r, pt, "expected a track of vehicle '%s' (%s), got '%s'", v->name, list, s->track_name);
    bool found = false;
    used = 0;
    list[0] = 0;
    for (int i = 0; i < t->wheel_count; ++i) {
        if (strcmp(t->wheels[i].name, s->station_name) == 0) found = true;
        int w = snprintf(list + used, sizeof list - used, "%s'%s'", i ? ", " : "", t->wheels[i].name);
        if (w > 0 && (size_t)w < sizeof list - used) used += (size_t)w;
    }
    if (!found) return case_fail(r, ps, "expected a wheel of track '%s' (%s), got '%s'", t->name, list, s->station_name);
    return true;
}

/* Keys every sensor takes: read here, for the shared statistics. */
static const char *const shared_keys[] = {"name", "type", "window", "cutoff", "amplitude"};

/* Every key any kind takes, for the unknown-key check and its suggestion: the shared ones, each
   target's, each kind's parameters. */
static int all_keys(const char **keys, int cap)
{
    int n = 0;
    for (int i = 0; i < TD_COUNT(shared_keys) && n < cap; ++i) keys[n++] = shared_keys[i];
    for (int t = 0; t < TD_SENSOR_TARGET_COUNT; ++t)
        for (const char *const *k = sensor_target_keys((td_sensor_target)t); *k && n < cap; ++k) keys[n++] = *k;
    for (int i = 0; i < td_sensor_kind_count; ++i)
        for (int d = 0; d < td_sensor_kinds[i].desc_count; ++d) {
            bool seen = false;
            for (int j = 0; j < n && !seen; ++j) seen = strcmp(keys[j], td_sensor_kinds[i].desc[d].name) == 0;
            if (!seen && n < cap) keys[n++] = td_sensor_kinds[i].desc[d].name;
        }
    return n;
}

static bool kind_takes(const td_sensor_kind *k, const char *key)
{
    for (const char *const *t = sensor_target_keys(k->target); *t; ++t)
        if (strcmp(*t, key) == 0) return true;
    for (int d = 0; d < k->desc_count; ++d)
        if (strcmp(k->desc[d].name, key) == 0) return true;
    return false;
}

/* A key of another kind would be ignored by this one: an error, naming whose key it is. */
static bool check_kind_keys(case_reader *r, const char *path, const cJSON *it, const td_sensor_kind *k)
{
    for (const cJSON *e = it->child; e; e = e->next) {
        bool shared = strcmp(e->string, "why") == 0 || strcmp(e->string, "comment") == 0;
        for (int i = 0; i < TD_COUNT(shared_keys) && !shared; ++i) shared = strcmp(shared_keys[i], e->string) == 0;
        if (shared || kind_takes(k, e->string)) continue;
        for (int i = 0; i < td_sensor_kind_count; ++i)
            if (kind_takes(&td_sensor_kinds[i], e->string)) {
                r->blame = e;
                return case_fail(r, path, "'%s' is for %s sensors; a \"%s\" sensor does not use it", e->string,
                                 sensor_target_word(td_sensor_kinds[i].target), k->name);
            }
    }
    return true;
}

/* TD_SENSOR_ON_BODY: "body" (a body of the case, or of its vehicle once built) and "point". */
static bool read_body_target(case_reader *r, const char *path, const cJSON *it, td_sensor_spec *s)
{
    char name[TD_NAME_MAX], pb[CASE_PATH_MAX];
    case_path_key(pb, path, "body");
    if (!case_name(r, path, it, "body", true, name)) return false;
    snprintf(s->body_name, sizeof s->body_name, "%s", name);
    if (r->c->vehicle) {
        /* a vehicle's bodies are looked up once it is built (case_resolve_sensors) */
        for (int i = 0; i < r->c->body_count; ++i)
            if (strcmp(r->c->bodies[i].body.name, name) == 0) s->body = i;
    } else {
        s->body = case_body_index(r, pb, name);
        if (s->body < 0) return false;
    }
    return case_opt_vec3(r, path, it, "point", TD_Q_LENGTH, &s->point);
}

/* TD_SENSOR_ON_ELEMENT: "element" (of the case, or of its vehicle once built) and its "report". */
static bool read_element_target(case_reader *r, const char *path, const cJSON *it, td_sensor_spec *s)
{
    char name[TD_NAME_MAX], pe[CASE_PATH_MAX];
    case_path_key(pe, path, "element");
    if (!case_name(r, path, it, "element", true, name)) return false;
    snprintf(s->element_name, sizeof s->element_name, "%s", name);
    for (int i = 0; i < r->c->element_count; ++i)
        if (strcmp(r->c->elements[i].name, name) == 0) s->element = i;
    if (s->element >= 0) return read_report(r, path, it, s);
    if (!r->c->vehicle) return case_fail(r, pe, "unknown element '%s'", name);
    /* a vehicle's element: its kind, and so its reports, are known once it is built */
    const cJSON *rep = cJSON_GetObjectItemCaseSensitive(it, "report");
    if (rep && !cJSON_IsString(rep)) {
        char pr[CASE_PATH_MAX], got[64];
        case_path_key(pr, path, "report");
        case_describe(rep, got, sizeof got);
        return case_fail(r, pr, "expected the name of an element report, got %s", got);
    }
    if (rep) snprintf(s->report_name, sizeof s->report_name, "%s", rep->valuestring);
    return true;
}

static bool read_sensor(case_reader *r, const char *path, const cJSON *it, td_sensor_spec *s)
{
    const char *keys[64];
    int nkeys = all_keys(keys, 64);
    if (!case_check_keys(r, path, it, keys, nkeys)) return false;
    memset(s, 0, sizeof *s);
    s->body = s->element = -1;
    s->select[0].shape = s->select[1].shape = -1;
    s->window_t1 = r->c->duration;
    if (!case_name(r, path, it, "name", true, s->name)) return false;
    int kind = -1;
    if (!case_registry(r, path, it, "type", "a sensor type", td_sensor_kind_count, sensor_name, &kind)) return false;
    s->kind = kind;
    const td_sensor_kind *k = &td_sensor_kinds[kind];
    if (!check_kind_keys(r, path, it, k)) return false;

    /* the target, then the kind's own parameters through its table; the state is filled later */
    bool ok = k->target == TD_SENSOR_ON_BODY      ? read_body_target(r, path, it, s)
              : k->target == TD_SENSOR_ON_ELEMENT ? read_element_target(r, path, it, s)
                                                  : read_station(r, path, it, s);
    if (!ok) return false;
    void *params = td_calloc(1, k->params_size ? k->params_size : 1);
    s->params = params;
    s->state = td_calloc(1, k->state_size ? k->state_size : 1);
    const char *extra[16];
    int nextra = 0;
    for (int i = 0; i < TD_COUNT(shared_keys); ++i) extra[nextra++] = shared_keys[i];
    for (const char *const *t = sensor_target_keys(k->target); *t; ++t) extra[nextra++] = *t;
    if (!case_params(r, path, it, k->desc, k->desc_count, params, extra, nextra)) return false;

    if (!read_window(r, path, it, s) || !case_opt_number(r, path, it, "cutoff", TD_Q_FREQUENCY, TD_NONNEG, &s->cutoff) ||
        !read_amplitude(r, path, it, s))
        return false;
    /* the filter runs at the step rate: its cutoff must be below Nyquist */
    double nyquist = 0.5 / r->c->world.dt;
    if (s->cutoff >= nyquist)
        return case_fail(r, path, "cutoff %.9g Hz is not below the Nyquist frequency 1/(2 dt) = %.9g Hz", s->cutoff, nyquist);
    return true;
}

bool case_read_sensors(case_reader *r, const cJSON *v, const char *path)
{
    if (!v) return true;
    if (!case_expect_array(r, path, v, 0)) return false;
    td_case *c = r->c;
    int n = cJSON_GetArraySize(v);
    c->sensors = td_calloc((size_t)(n > 0 ? n : 1), sizeof *c->sensors);
    for (int i = 0; i < n; ++i) {
        char p[CASE_PATH_MAX];
        case_path_index(p, path, i);
        const cJSON *it = cJSON_GetArrayItem(v, i);
        bool ok = read_sensor(r, p, it, &c->sensors[i]);
        c->sensor_count++;  /* case_free releases its params and state, read or not */
        if (!ok) return false;
        c->sensors[i].index = i;
        for (int j = 0; j < i; ++j)
            if (strcmp(c->sensors[j].name, c->sensors[i].name) == 0)
                return case_fail(r, p, "sensor name '%s' already used by sensors[%d]", c->sensors[i].name, j);
    }
    return true;
}

/* A window side: an exciter (its cylinder on the ground body), the vehicle (its chassis and every
   track's parts), or a body name prefix (a track's name picks its shoes and wheels). */
static td_status resolve_side(const td_case *c, const td_world *w, td_sensor_spec *s, int side, td_error *err)
{
    const char *name = s->between[side];
    td_shape_select *sel = &s->select[side];
    memset(sel, 0, sizeof *sel);
    sel->shape = -1;
    const td_terrain_spec *t = c->terrain;
    for (int i = 0; t && i < t->exciter_count; ++i) {
        if (strcmp(t->exciters[i].name, name) != 0) continue;
        td_body_id ground = world_find_body(w, "ground");
        sel->shape = td_body_is_null(ground) ? -1 : sensor_find_cylinder_shape(w, ground.index, t->exciters[i].x, t->exciters[i].y);
        if (sel->shape < 0)
            return td_error_set(err, TD_ERR_RUNTIME, "%s: sensors[%d].window.between[%d]: exciter '%s' was not built",
                                c->path, s->index, side, name);
        return TD_OK;
    }
    const td_vehicle_spec *v = c->vehicle;
    snprintf(sel->prefix[sel->prefix_count++], TD_NAME_MAX, "%s", name);
    if (v && strcmp(v->name, name) == 0)
        for (int k = 0; k < v->track_count && sel->prefix_count < TD_SELECT_PREFIX_MAX; ++k)
            snprintf(sel->prefix[sel->prefix_count++], TD_NAME_MAX, "%s", v->tracks[k].name);
    if (sensor_select_shape_count(w, sel) == 0)
        return td_error_set(err, TD_ERR_INPUT,
                            "%s: sensors[%d].window.between[%d]: expected an exciter, a vehicle, a track or a body (or "
                            "body name prefix) with shapes, got '%s'",
                            c->path, s->index, side, name);
    return TD_OK;
}

td_status case_resolve_sensors(td_case *c, const td_world *w, td_error *err)
{
    for (int i = 0; i < c->sensor_count; ++i) {
        td_sensor_spec *s = &c->sensors[i];
        const td_sensor_kind *k = &td_sensor_kinds[s->kind];
        if (s->window_from != TD_WINDOW_TIME || s->window_to != TD_WINDOW_TIME)
            for (int side = 0; side < 2; ++side)
                if (resolve_side(c, w, s, side, err) != TD_OK) return err->status;
        if (k->resolve) {
            td_error e = {0};
            td_status st = k->resolve(w, c->vehicle, s, s->state, &e);
            if (st != TD_OK) return td_error_set(err, st, "%s: %s", c->path, e.msg);
        }
        if (k->target == TD_SENSOR_ON_BODY && s->body < 0) {
            td_body_id id = world_find_body(w, s->body_name);
            if (td_body_is_null(id))
                return td_error_set(err, TD_ERR_INPUT,
                                    "%s: sensors[%d].body: no body '%s' in the case or its vehicle (a vehicle's bodies "
                                    "are named <vehicle>.chassis, <track>.<wheel> and <track>.shoe_NN)",
                                    c->path, s->index, s->body_name);
            s->body = id.index;
        }
        if (k->target == TD_SENSOR_ON_ELEMENT && s->element < 0) {
            int e = world_find_element(w, s->element_name);
            if (e < 0)
                return td_error_set(err, TD_ERR_INPUT, "%s: sensors[%d].element: no element '%s' in the case or its vehicle",
                                    c->path, s->index, s->element_name);
            s->element = e;
            const td_element_info *info = &td_elements[world_element_kind(w, e)];
            s->report = -1;
            for (int j = 0; j < TD_ELEMENT_REPORT_MAX && info->report[j]; ++j)
                if (!s->report_name[0] || strcmp(info->report[j], s->report_name) == 0) {
                    s->report = j;
                    break;
                }
            if (s->report < 0)
                return td_error_set(err, TD_ERR_INPUT, "%s: sensors[%d].report: element '%s' (%s) has no report '%s'",
                                    c->path, s->index, s->element_name, info->name, s->report_name);
        }
    }
    return TD_OK;
}

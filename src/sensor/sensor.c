/* src/sensor/sensor.c: the sensor table, the shared recording, statistics and low-pass filter.
 *
 * A new sensor kind is one file src/sensor/sensor_<kind>.c (its parameters as a td_param_desc table, which
 * the case loader reads with the generic reader, its state, its sample function, and a resolve
 * function when it looks something up in the built world; declared in src/sensor/sensor_kinds.h) and one
 * row in td_sensor_kinds below. Statistics, windows and the filter are written once here, never
 * per sensor (STYLE 4).
 */
#include "sensor.h"

#include <math.h>
#include <string.h>

#include <stdio.h>

#include "block_average.h"
#include "core/state_io.h"
#include "mb/vehicle.h"
#include "mb/world_internal.h"
#include "sensor_kinds.h"

/* ---- the kinds ------------------------------------------------------------------------------- */

#define BODY_KIND(name, unit, sample, doc) \
    {name, unit, TD_SENSOR_ON_BODY, sizeof(td_body_sensor_params), TD_TABLE(body_sensor_desc), 0, NULL, sample, doc}

const td_sensor_kind td_sensor_kinds[] = {
    BODY_KIND("body_position", "m", body_position_sample, "position of a body point"),
    BODY_KIND("body_velocity", "m/s", body_velocity_sample, "velocity of a body point"),
    BODY_KIND("body_acceleration", "m/s^2", body_acceleration_sample, "kinematic acceleration of a body point"),
    BODY_KIND("body_angular_velocity", "rad/s", body_angular_velocity_sample, "angular velocity"),
    BODY_KIND("body_angular_acceleration", "rad/s^2", body_angular_acceleration_sample, "angular acceleration"),
    BODY_KIND("body_angle", "rad", body_angle_sample, "rotation about a world axis (x, y or z), e.g. pitch about y"),
    BODY_KIND("contact_force", "N", contact_force_sample,
              "sum of contact forces on the body (on a wheel: that wheel's contact force)"),
    BODY_KIND("body_load", "N", body_load_sample, "total force on the body (reaction of a fixed/prescribed body)"),
    /* name      unit  target                params size  descriptors  state size  resolve  sample */
    {"element", "", TD_SENSOR_ON_ELEMENT, 0, NULL, 0, 0, NULL, element_sample,
     "a reported quantity of a force element (unit from the element)"},
    {"track_tension", "N", TD_SENSOR_ON_TRACK, sizeof(td_track_tension_params), TD_TABLE(track_tension_desc),
     sizeof(td_track_tension_state), track_tension_resolve, track_tension_sample,
     "axial force of the track's bushing nearest a station fixed in the vehicle frame (at a wheel)"},
    {"slip", "1", TD_SENSOR_ON_TRACK, sizeof(td_slip_params), TD_TABLE(slip_desc), sizeof(td_slip_state),
     slip_resolve, slip_sample, "travel reduction 1 - V / (omega r) of a track driven by the station's wheel"},
    {"sinkage", "m", TD_SENSOR_ON_TRACK, sizeof(td_sinkage_params), TD_TABLE(sinkage_desc),
     sizeof(td_sinkage_state), sinkage_resolve, sinkage_sample,
     "drop of a road wheel's axle below its height on the undisturbed surface (the track's sinkage under it)"},
};
const int td_sensor_kind_count = (int)(sizeof td_sensor_kinds / sizeof td_sensor_kinds[0]);

int sensor_kind_find(const char *name)
{
    for (int i = 0; i < td_sensor_kind_count; ++i)
        if (strcmp(td_sensor_kinds[i].name, name) == 0) return i;
    return -1;
}

const char *const *sensor_target_keys(td_sensor_target target)
{
    static const char *const keys[TD_SENSOR_TARGET_COUNT][3] = {
        {"body", "point", NULL}, {"element", "report", NULL}, {"track", "station", NULL}};
    return keys[target];
}

const char *sensor_target_word(td_sensor_target target)
{
    static const char *const words[TD_SENSOR_TARGET_COUNT] = {"body", "element", "track_tension"};
    return words[target];
}

td_status sensor_track_wheel(const td_world *w, const td_vehicle_spec *v, const td_sensor_spec *s,
                             const td_track_spec **track, const td_wheel_spec **wheel, td_body_id *wheel_body,
                             td_body_id *chassis_body, td_error *err)
{
    const td_track_spec *t = NULL;
    for (int i = 0; v && i < v->track_count; ++i)
        if (strcmp(v->tracks[i].name, s->track_name) == 0) t = &v->tracks[i];
    const td_wheel_spec *wh = NULL;
    for (int i = 0; t && i < t->wheel_count; ++i)
        if (strcmp(t->wheels[i].name, s->station_name) == 0) wh = &t->wheels[i];
    if (!wh) /* the loader checked both */
        return td_error_set(err, TD_ERR_RUNTIME, "sensors[%d]: no wheel '%s' on track '%s'", s->index, s->station_name,
                            s->track_name);
    char name[3 * TD_NAME_MAX];
    snprintf(name, sizeof name, "%s.%s", t->name, wh->name);
    *wheel_body = world_find_body(w, name);
    snprintf(name, sizeof name, "%s.chassis", v->name);
    *chassis_body = world_find_body(w, name);
    if (td_body_is_null(*wheel_body) || td_body_is_null(*chassis_body))
        return td_error_set(err, TD_ERR_RUNTIME, "sensors[%d]: wheel '%s.%s' or chassis '%s' was not built", s->index,
                            t->name, wh->name, name);
    *track = t;
    *wheel = wh;
    return TD_OK;
}

/* ---- filter --------------------------------------------------------------------------------- */

td_butterworth butterworth_lowpass(double fc, double fs)
{
    td_butterworth f;
    memset(&f, 0, sizeof f);
    double K = tan(3.14159265358979323846 * fc / fs);
    double norm = 1.0 / (1.0 + sqrt(2.0) * K + K * K);
    f.b0 = K * K * norm;
    f.b1 = 2.0 * f.b0;
    f.b2 = f.b0;
    f.a1 = 2.0 * (K * K - 1.0) * norm;
    f.a2 = (1.0 - sqrt(2.0) * K + K * K) * norm;
    return f;
}

double butterworth_filter(td_butterworth *f, double x)
{
    if (!f->started) {
        /* start at rest on the first sample: no step transient at t = 0 */
        f->x1 = f->x2 = f->y1 = f->y2 = x;
        f->started = true;
    }
    double y = f->b0 * x + f->b1 * f->x1 + f->b2 * f->x2 - f->a1 * f->y1 - f->a2 * f->y2;
    f->x2 = f->x1;
    f->x1 = x;
    f->y2 = f->y1;
    f->y1 = y;
    return y;
}

/* ---- recording ------------------------------------------------------------------------------ */

/* A contact-detected window: which shapes are on each side, and the edges found so far. */
typedef struct td_contact_window {
    bool *side[2];          /* per shape of the world */
    double first;           /* s  first sample with a contact (NaN: none yet) */
    double separation;      /* s  first sample without one after the latest contact (NaN: none yet) */
    bool touching;          /* at the latest sample */
} td_contact_window;

typedef struct td_sensor_rec {
    td_sensor_spec spec;
    void *state;                 /* this set's copy of the kind's state */
    td_butterworth filter;
    double *raw, *filtered;
    double last_raw, last_filtered;
    const char *unit;
    td_contact_window *window;   /* NULL for a fixed window */
} td_sensor_rec;

struct td_sensor_set {
    td_sensor_rec *rec;
    int count;
    double *t;
    int64_t n, capacity;
    double dt;
};

static bool select_has_body(const td_shape_select *sel, const char *name)
{
    for (int p = 0; p < sel->prefix_count; ++p) {
        size_t n = strlen(sel->prefix[p]);
        if (strncmp(name, sel->prefix[p], n) == 0 && (name[n] == 0 || name[n] == '.')) return true;
    }
    return false;
}

int sensor_select_shape_count(const td_world *w, const td_shape_select *sel)
{
    int n = 0;
    for (int i = 0; i < w->shape_count; ++i)
        n += sel->shape >= 0 ? i == sel->shape : select_has_body(sel, w->bodies[w->shapes[i].body].name);
    return n;
}

int sensor_find_cylinder_shape(const td_world *w, int body, double x, double y)
{
    for (int i = 0; i < w->shape_count; ++i) {
        const td_shape *sh = &w->shapes[i];
        if (sh->body == body && sh->geom.kind == TD_SHAPE_CYLINDER && fabs(sh->geom.local.p.x - x) < 1e-9 &&
            fabs(sh->geom.local.p.y - y) < 1e-9)
            return i;
    }
    return -1;
}

static td_contact_window *contact_window_create(const td_world *w, const td_shape_select sel[2])
{
    td_contact_window *cw = td_calloc(1, sizeof *cw);
    cw->first = cw->separation = NAN;
    for (int side = 0; side < 2; ++side) {
        cw->side[side] = td_calloc((size_t)(w->shape_count > 0 ? w->shape_count : 1), sizeof(bool));
        for (int i = 0; i < w->shape_count; ++i)
            cw->side[side][i] = sel[side].shape >= 0 ? i == sel[side].shape
                                                     : select_has_body(&sel[side], w->bodies[w->shapes[i].body].name);
    }
    return cw;
}

static void contact_window_free(td_contact_window *cw)
{
    if (!cw) return;
    td_free(cw->side[0]);
    td_free(cw->side[1]);
    td_free(cw);
}

/* One pass over the world's contact points (those collide found this step, depth > 0). */
static void contact_window_sample(td_contact_window *cw, const td_world *w)
{
    bool touching = false;
    for (int k = 0; k < w->contact_count && !touching; ++k) {
        int a = w->contacts[k].geo.shape_a, b = w->contacts[k].geo.shape_b;
        touching = (cw->side[0][a] && cw->side[1][b]) || (cw->side[0][b] && cw->side[1][a]);
    }
    double t = world_contacts_time(w);
    if (touching && isnan(cw->first)) cw->first = t;
    if (!touching && cw->touching) cw->separation = t;
    cw->touching = touching;
}

td_sensor_set *sensor_set_create(const td_world *w, const td_sensor_spec *specs, int count)
{
    double dt = w->spec.dt;
    td_sensor_set *s = td_calloc(1, sizeof *s);
    s->rec = td_calloc((size_t)(count > 0 ? count : 1), sizeof *s->rec);
    s->count = count;
    s->dt = dt;
    for (int i = 0; i < count; ++i) {
        s->rec[i].spec = specs[i];
        const td_sensor_kind *k = &td_sensor_kinds[specs[i].kind];
        s->rec[i].state = td_calloc(1, k->state_size ? k->state_size : 1);
        if (k->state_size && specs[i].state) memcpy(s->rec[i].state, specs[i].state, k->state_size);
        s->rec[i].unit = k->unit;
        if (k->target == TD_SENSOR_ON_ELEMENT) {
            const char *u = td_elements[w->elements[specs[i].element].kind].report_unit[specs[i].report];
            s->rec[i].unit = u ? u : "";
        }
        if (specs[i].cutoff > 0.0) s->rec[i].filter = butterworth_lowpass(specs[i].cutoff, 1.0 / dt);
        if (specs[i].window_from != TD_WINDOW_TIME || specs[i].window_to != TD_WINDOW_TIME)
            s->rec[i].window = contact_window_create(w, specs[i].select);
    }
    return s;
}

void sensor_set_destroy(td_sensor_set *s)
{
    if (!s) return;
    for (int i = 0; i < s->count; ++i) {
        td_free(s->rec[i].state);
        td_free(s->rec[i].raw);
        td_free(s->rec[i].filtered);
        contact_window_free(s->rec[i].window);
    }
    td_free(s->rec);
    td_free(s->t);
    td_free(s);
}

void sensor_set_sample(td_sensor_set *s, const td_world *w)
{
    if (s->n == s->capacity) {
        int64_t cap = s->capacity ? 2 * s->capacity : 4096;
        s->t = td_realloc(s->t, (size_t)cap * sizeof *s->t);
        for (int i = 0; i < s->count; ++i) {
            s->rec[i].raw = td_realloc(s->rec[i].raw, (size_t)cap * sizeof(double));
            s->rec[i].filtered = td_realloc(s->rec[i].filtered, (size_t)cap * sizeof(double));
        }
        s->capacity = cap;
    }
    s->t[s->n] = w->time;
    for (int i = 0; i < s->count; ++i) {
        td_sensor_rec *r = &s->rec[i];
        double x;
        td_sensor_kinds[r->spec.kind].sample(w, &r->spec, r->state, &x);
        double y = r->spec.cutoff > 0.0 ? butterworth_filter(&r->filter, x) : x;
        r->raw[s->n] = x;
        r->filtered[s->n] = y;
        r->last_raw = x;
        r->last_filtered = y;
        if (r->window) contact_window_sample(r->window, w);
    }
    s->n += 1;
}

bool sensor_set_window(const td_sensor_set *s, int i, double *t0, double *t1)
{
    const td_sensor_rec *r = &s->rec[i];
    const td_sensor_spec *sp = &r->spec;
    double last = s->n > 0 ? s->t[s->n - 1] : 0.0;
    *t0 = sp->window_t0;
    *t1 = sp->window_t1 > sp->window_t0 ? sp->window_t1 : last;
    if (sp->window_from == TD_WINDOW_FIRST_CONTACT) *t0 = r->window->first;
    if (sp->window_to == TD_WINDOW_LAST_SEPARATION)
        /* still touching at the end: the window runs to the last sample */
        *t1 = r->window->touching ? last : r->window->separation;
    return !isnan(*t0) && !isnan(*t1);
}

double sensor_amplitude(const double *t, const double *x, int64_t n, double t0, double t1, double period,
                        int *periods, double *std_error)
{
    double sum = 0.0, sum2 = 0.0, cur = -1.0;
    int64_t current = -1;
    int count = 0;
    for (int64_t k = 0; k < n; ++k) {
        if (t[k] < t0 || t[k] > t1) continue;
        /* the 1e-9 guards a sample that falls on a period boundary against rounding */
        int64_t p = (int64_t)floor((t[k] - t0) / period + 1e-9);
        if (p != current) {
            if (current >= 0) {   /* period `current` is complete: a later one started inside the window */
                sum += cur;
                sum2 += cur * cur;
                ++count;
            }
            current = p;
            cur = -1.0;
        }
        cur = fmax(cur, fabs(x[k]));
    }
    /* the last period counts only when the window reaches its end */
    if (current >= 0 && t0 + (double)(current + 1) * period <= t1 + 1e-9 * period) {
        sum += cur;
        sum2 += cur * cur;
        ++count;
    }
    if (periods) *periods = count;
    if (std_error) {
        double mean = count > 0 ? sum / count : 0.0, var = count > 1 ? (sum2 - count * mean * mean) / (count - 1) : NAN;
        *std_error = count > 1 ? sqrt(fmax(var, 0.0) / count) : NAN;
    }
    if (count > 0) return sum / count;
    return cur >= 0.0 ? cur : NAN;
}

double sensor_set_amplitude(const td_sensor_set *s, int i, double t0, double t1, double *std_error)
{
    const td_sensor_rec *r = &s->rec[i];
    if (std_error) *std_error = NAN;
    if (!r->spec.has_amplitude || isnan(t0) || isnan(t1)) return NAN;
    const double *x = r->spec.cutoff > 0.0 ? r->filtered : r->raw;
    double eps = 0.5 * s->dt;  /* as sensor_set_stats: a window in round times keeps its end samples */
    return sensor_amplitude(s->t, x, s->n, t0 - eps, t1 + eps, r->spec.amplitude_period, NULL, std_error);
}

int sensor_set_count(const td_sensor_set *s) { return s->count; }
const td_sensor_spec *sensor_set_spec(const td_sensor_set *s, int i) { return &s->rec[i].spec; }
double sensor_set_value(const td_sensor_set *s, int i) { return s->rec[i].last_raw; }
double sensor_set_filtered(const td_sensor_set *s, int i) { return s->rec[i].last_filtered; }

const char *sensor_set_unit(const td_sensor_set *s, int i) { return s->rec[i].unit; }

td_sensor_stats sensor_set_stats(const td_sensor_set *s, int i, double t0, double t1)
{
    td_sensor_stats st;
    memset(&st, 0, sizeof st);
    st.min = st.min_filtered = INFINITY;
    st.max = st.max_filtered = -INFINITY;
    double sum = 0.0, sum2 = 0.0;
    const td_sensor_rec *r = &s->rec[i];
    /* half a step of slack so that a window given in round times includes its end samples */
    double eps = 0.5 * s->dt;
    int64_t first = -1;
    for (int64_t k = 0; k < s->n; ++k) {
        double t = s->t[k];
        if (t < t0 - eps || (t1 >= 0.0 && t > t1 + eps)) continue;
        if (first < 0) first = k;
        double x = r->raw[k], y = r->filtered[k];
        st.min = fmin(st.min, x);
        st.max = fmax(st.max, x);
        st.min_filtered = fmin(st.min_filtered, y);
        st.max_filtered = fmax(st.max_filtered, y);
        sum += x;
        sum2 += x * x;
        st.samples += 1;
    }
    st.mean_std_error = NAN;
    if (st.samples > 0) {
        st.mean = sum / (double)st.samples;
        st.rms = sqrt(sum2 / (double)st.samples);
        /* the window's samples are consecutive in the record */
        if (st.samples >= 40 && st.samples <= 0x7fffffff)
            st.mean_std_error = block_average(r->raw + first, (int)st.samples, 20).std_error;
    } else {
        st.min = st.max = st.min_filtered = st.max_filtered = NAN;
        st.mean = st.rms = NAN;
    }
    return st;
}

int64_t sensor_set_record(const td_sensor_set *s, int i, const double **t, const double **raw, const double **filtered)
{
    *t = s->t;
    *raw = s->rec[i].raw;
    *filtered = s->rec[i].filtered;
    return s->n;
}

/* ---- checkpoints ------------------------------------------------------------------------------ */

/* Everything the statistics at the end are made of: the whole record (every sample's time, raw and
   filtered value: the window, the mean and the amplitude are computed from it at the end), each
   filter's memory and the contact windows' edges; and each kind's state (what its resolve looked
   up, constant over a run: read back only as a check). */
void sensor_set_state_write(const td_sensor_set *s, td_state_out *out)
{
    state_out_i64(out, s->count);
    state_out_array(out, s->t, sizeof *s->t, s->n);
    for (int i = 0; i < s->count; ++i) {
        const td_sensor_rec *r = &s->rec[i];
        const td_sensor_kind *k = &td_sensor_kinds[r->spec.kind];
        state_out_array(out, r->state, 1, (int64_t)k->state_size);
        state_out_bytes(out, &r->filter, sizeof r->filter);
        state_out_array(out, r->raw, sizeof(double), s->n);
        state_out_array(out, r->filtered, sizeof(double), s->n);
        state_out_f64(out, r->last_raw);
        state_out_f64(out, r->last_filtered);
        state_out_u32(out, r->window != NULL);
        if (r->window) {
            state_out_f64(out, r->window->first);
            state_out_f64(out, r->window->separation);
            state_out_u32(out, r->window->touching);
        }
    }
}

td_status sensor_set_state_read(td_sensor_set *s, td_state_in *in)
{
    if (state_in_i64(in) != s->count && state_in_ok(in))
        state_in_fail(in, "sensors: another count of sensors than the case's %d", s->count);
    int64_t n = 0;
    double *t = state_in_array_alloc(in, sizeof(double), INT64_MAX / 64, &n, "sensors.time");
    if (!state_in_ok(in)) return TD_ERR_INPUT;
    int64_t cap = n > 0 ? n : 1;
    td_free(s->t);
    s->t = td_alloc((size_t)cap * sizeof *s->t);
    if (n > 0) memcpy(s->t, t, (size_t)n * sizeof *t);
    td_free(t);
    for (int i = 0; i < s->count; ++i) {
        td_sensor_rec *r = &s->rec[i];
        r->raw = td_realloc(r->raw, (size_t)cap * sizeof(double));
        r->filtered = td_realloc(r->filtered, (size_t)cap * sizeof(double));
    }
    s->n = 0;  /* until every record is in */
    s->capacity = cap;
    for (int i = 0; i < s->count && state_in_ok(in); ++i) {
        td_sensor_rec *r = &s->rec[i];
        const td_sensor_kind *k = &td_sensor_kinds[r->spec.kind];
        /* a kind's state is what its resolve looked up in the world as built (bodies, elements): the
           checkpoint's must be the same, or it was written for another world */
        uint8_t kind_state[256];
        if (k->state_size > sizeof kind_state) state_in_fail(in, "sensors[%d]: a kind state too large", i);
        state_in_array(in, kind_state, 1, (int64_t)k->state_size, "sensors.kind_state");
        if (state_in_ok(in) && k->state_size && memcmp(kind_state, r->state, k->state_size) != 0)
            state_in_fail(in, "sensors[%d] '%s': its looked-up bodies and elements are not the case's", i, r->spec.name);
        state_in_bytes(in, &r->filter, sizeof r->filter);
        state_in_array(in, r->raw, sizeof(double), n, "sensors.raw");
        state_in_array(in, r->filtered, sizeof(double), n, "sensors.filtered");
        r->last_raw = state_in_f64(in);
        r->last_filtered = state_in_f64(in);
        bool has_window = state_in_u32(in) != 0;
        if (state_in_ok(in) && has_window != (r->window != NULL))
            state_in_fail(in, "sensors[%d] '%s': its window is of another kind than the case's", i, r->spec.name);
        if (r->window) {
            r->window->first = state_in_f64(in);
            r->window->separation = state_in_f64(in);
            r->window->touching = state_in_u32(in) != 0;
        }
    }
    if (!state_in_ok(in)) return TD_ERR_INPUT;
    s->n = n;
    return TD_OK;
}

/* src/io/case_analytic.c: the "analytic" case section (case_analytic.h), read with the io
 * getters of case_internal.h (units, bounds, unknown keys with suggestions, "why"/"comment"
 * notes) against the models' td_param_desc tables.
 *
 * Two entries: case_read_analytic is the row of case_sections in src/io/case.c (a full case
 * carries its analytic parameters beside the resolved model); case_analytic_load reads only this
 * section, so that `trackdem analytic` works on a case whose resolved part is not complete (or
 * with no case at all), and applies --set overrides the way case_load does.
 */
#include "case_analytic.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "case_internal.h"

static const td_param_desc group_desc[] = {
    {"speed", TD_Q_SPEED, offsetof(td_tcpca_group, speed), TD_POSITIVE, TD_REQUIRED, 0, "test speed V_c (m/s)"},
    {"exciter_height", TD_Q_LENGTH, offsetof(td_tcpca_group, exciter_height), TD_POSITIVE, TD_REQUIRED, 0,
     "exciter diameter H_R (m)"},
};

static bool read_tcpca(case_reader *r, const char *path, const cJSON *o, td_analytic_case *c)
{
    static const char *const extra[] = {"groups"};
    if (!case_params(r, path, o, tcpca_params_desc, tcpca_params_desc_count, &c->tcpca, extra, 1)) return false;
    const cJSON *g = cJSON_GetObjectItemCaseSensitive(o, "groups");
    if (!g) return true;
    char p[CASE_PATH_MAX];
    case_path_key(p, path, "groups");
    if (!case_expect_array(r, p, g, 1)) return false;
    if (cJSON_GetArraySize(g) > TD_ANALYTIC_MAX_LIST)
        return case_fail(r, p, "expected at most %d groups, got %d", TD_ANALYTIC_MAX_LIST, cJSON_GetArraySize(g));
    c->group_count = 0;
    for (const cJSON *it = g->child; it; it = it->next) {
        char pi[CASE_PATH_MAX];
        case_path_index(pi, p, c->group_count);
        if (!case_expect_object(r, pi, it) ||
            !case_params(r, pi, it, group_desc, TD_COUNT(group_desc), &c->groups[c->group_count], NULL, 0))
            return false;
        c->group_count++;
    }
    return true;
}

static bool read_tension(case_reader *r, const char *path, const cJSON *o, td_analytic_case *c)
{
    static const char *const extra[] = {"road", "soil"};
    int road = (int)c->road;
    if (!case_choice(r, path, o, "road", tension_road_names, TD_ROAD_COUNT, &road)) return false;
    c->road = (td_tension_road)road;
    td_tension_soil soil = tension_soil_preset(c->road);
    if (!case_params(r, path, o, tension_params_desc, tension_params_desc_count, &c->tension, extra, 2)) return false;
    c->tension.soil = soil;
    const cJSON *s = cJSON_GetObjectItemCaseSensitive(o, "soil");
    if (!s) return true;
    /* the keys given override the road's preset; case_params fills absent keys with the table's
       defaults (the clayey soil), so only the present ones are taken from its result */
    char p[CASE_PATH_MAX];
    case_path_key(p, path, "soil");
    td_tension_soil read = soil;
    if (!case_expect_object(r, p, s) ||
        !case_params(r, p, s, tension_soil_desc, tension_soil_desc_count, &read, NULL, 0))
        return false;
    for (int i = 0; i < tension_soil_desc_count; ++i)
        if (cJSON_GetObjectItemCaseSensitive(s, tension_soil_desc[i].name))
            *(double *)((char *)&c->tension.soil + tension_soil_desc[i].offset) =
                *(const double *)((const char *)&read + tension_soil_desc[i].offset);
    return true;
}

static bool read_harvester(case_reader *r, const char *path, const cJSON *o, td_analytic_case *c)
{
    static const char *const extra[] = {"kinematics", "speeds", "t_end", "t_window", "fixed_step"};
    td_harvester_kinematics kin = c->harvester.kinematics;
    if (!case_params(r, path, o, harvester_params_desc, harvester_params_desc_count, &c->harvester, extra, 5))
        return false;
    int k = (int)kin;
    if (!case_choice(r, path, o, "kinematics", harvester_kinematics_names, TD_HARV_KIN_COUNT, &k)) return false;
    c->harvester.kinematics = (td_harvester_kinematics)k;
    td_harvester_run *run = &c->harvester_run;
    if (!case_opt_number(r, path, o, "t_end", TD_Q_TIME, TD_POSITIVE, &run->t_end) ||
        !case_opt_number(r, path, o, "t_window", TD_Q_TIME, TD_NONNEG, &run->t_window) ||
        !case_opt_number(r, path, o, "fixed_step", TD_Q_TIME, TD_NONNEG, &run->fixed_step))
        return false;
    char p[CASE_PATH_MAX];
    if (run->t_window >= run->t_end) {
        case_path_key(p, path, "t_window");
        return case_fail(r, p, "expected less than t_end = %g s, got %g s", run->t_end, run->t_window);
    }
    const cJSON *s = cJSON_GetObjectItemCaseSensitive(o, "speeds");
    if (!s) return true;
    case_path_key(p, path, "speeds");
    if (!case_expect_array(r, p, s, 1)) return false;
    if (cJSON_GetArraySize(s) > TD_ANALYTIC_MAX_LIST)
        return case_fail(r, p, "expected at most %d speeds, got %d", TD_ANALYTIC_MAX_LIST, cJSON_GetArraySize(s));
    c->speed_count = 0;
    for (const cJSON *it = s->child; it; it = it->next) {
        char pi[CASE_PATH_MAX];
        case_path_index(pi, p, c->speed_count);
        if (!case_number(r, pi, it, TD_Q_SPEED, 0.0, TD_POSITIVE, &c->speeds[c->speed_count])) return false;
        c->speed_count++;
    }
    return true;
}

void case_analytic_default(td_analytic_case *c)
{
    memset(c, 0, sizeof *c);
    c->tcpca = tcpca_params_default();
    c->group_count = 9;
    memcpy(c->groups, tcpca_table2_groups, sizeof tcpca_table2_groups);
    c->tension = tension_params_default();
    c->road = TD_ROAD_CLAYEY_SOIL;
    c->harvester = harvester_params_default();
    c->harvester_run = harvester_run_default();
    c->speed_count = 10;
    memcpy(c->speeds, harvester_table2_speeds, sizeof harvester_table2_speeds);
}

/* Fills *c (already holding the defaults) from the section's value v. */
static bool read_section(case_reader *r, const cJSON *v, const char *path, td_analytic_case *c)
{
    static const char *const models[] = {"tcpca", "tension", "harvester"};
    if (!v) return true;
    if (!case_check_keys(r, path, v, models, 3)) return false;
    char p[CASE_PATH_MAX];
    const cJSON *o;
    if ((o = cJSON_GetObjectItemCaseSensitive(v, "tcpca"))) {
        case_path_key(p, path, "tcpca");
        if (!case_expect_object(r, p, o) || !read_tcpca(r, p, o, c)) return false;
    }
    if ((o = cJSON_GetObjectItemCaseSensitive(v, "tension"))) {
        case_path_key(p, path, "tension");
        if (!case_expect_object(r, p, o) || !read_tension(r, p, o, c)) return false;
    }
    if ((o = cJSON_GetObjectItemCaseSensitive(v, "harvester"))) {
        case_path_key(p, path, "harvester");
        if (!case_expect_object(r, p, o) || !read_harvester(r, p, o, c)) return false;
    }
    return true;
}

bool case_read_analytic(case_reader *r, const cJSON *v, const char *path)
{
    if (!v) return true;
    if (!r->c->analytic) r->c->analytic = td_alloc(sizeof *r->c->analytic);
    case_analytic_default(r->c->analytic);
    return read_section(r, v, path, r->c->analytic);
}

/* "a.b.c=value" on the tree: the value is JSON when it parses as JSON, else a string (as
   case_load does); objects on the way are created, so a parameter absent from the file can be
   set and is then checked like any key. */
static bool apply_override(case_reader *r, cJSON *root, const char *ov)
{
    const char *eq = strchr(ov, '=');
    if (!eq || eq == ov) return case_fail(r, "", "--set '%s': expected key.path=value", ov);
    char full[CASE_PATH_MAX];
    int len = snprintf(full, sizeof full, "%s%.*s", strncmp(ov, "analytic.", 9) == 0 ? "" : "analytic.",
                       (int)(eq - ov), ov);
    if (len < 0 || len >= (int)sizeof full) return case_fail(r, "", "--set '%s': key too long", ov);
    cJSON *leaf = cJSON_ParseWithOpts(eq + 1, NULL, 1);  /* the whole value, not a prefix: "3 m" is a string */
    if (!leaf) leaf = cJSON_CreateString(eq + 1);
    cJSON *node = root;
    char *save = NULL;
    for (char *tok = strtok_r(full, ".", &save); tok;) {
        char *next = strtok_r(NULL, ".", &save);
        cJSON *child = cJSON_GetObjectItemCaseSensitive(node, tok);
        if (!next) {
            if (child) cJSON_ReplaceItemInObjectCaseSensitive(node, tok, leaf);
            else cJSON_AddItemToObject(node, tok, leaf);
            return true;
        }
        if (!child) child = cJSON_AddObjectToObject(node, tok);
        if (!cJSON_IsObject(child)) {
            cJSON_Delete(leaf);
            return case_fail(r, "", "--set '%s': '%s' is not an object in the case", ov, tok);
        }
        node = child;
        tok = next;
    }
    cJSON_Delete(leaf);
    return true;
}

static char *slurp(const char *path, td_error *err)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        td_error_set(err, TD_ERR_INPUT, "%s: cannot open the case file: %s", path, strerror(errno));
        return NULL;
    }
    size_t cap = 1 << 16, n = 0, got;
    char *buf = td_alloc(cap);
    while ((got = fread(buf + n, 1, cap - n - 1, f)) > 0) {
        n += got;
        if (n + 1 >= cap) buf = td_realloc(buf, cap *= 2);
    }
    fclose(f);
    buf[n] = 0;
    return buf;
}

td_status case_analytic_load(const char *path, const char *const *overrides, int override_count,
                             td_analytic_case *c, td_error *err)
{
    case_analytic_default(c);
    td_case scratch;
    memset(&scratch, 0, sizeof scratch);
    case_reader r = {.file = path ? path : "(defaults)", .c = &scratch, .err = err};
    cJSON *root;
    if (path) {
        char *text = slurp(path, err);
        if (!text) return err->status;
        root = cJSON_ParseWithOpts(text, NULL, 1);
        if (!root) {
            const char *at = cJSON_GetErrorPtr();
            td_error_set(err, TD_ERR_INPUT, "%s: not valid JSON near \"%.30s\"", path, at ? at : "?");
            td_free(text);
            return TD_ERR_INPUT;
        }
        td_free(text);
        if (!cJSON_IsObject(root)) {
            cJSON_Delete(root);
            return td_error_set(err, TD_ERR_INPUT, "%s: expected a JSON object at the top", path);
        }
    } else {
        root = cJSON_CreateObject();
    }
    bool ok = true;
    for (int i = 0; ok && i < override_count; ++i) ok = apply_override(&r, root, overrides[i]);
    if (ok) {
        const cJSON *a = cJSON_GetObjectItemCaseSensitive(root, "analytic");
        ok = !a || (case_expect_object(&r, "analytic", a) && read_section(&r, a, "analytic", c));
    }
    cJSON_Delete(root);
    if (!ok && !td_error_is_set(err)) td_error_set(err, TD_ERR_INPUT, "%s: invalid analytic section", r.file);
    return ok ? TD_OK : TD_ERR_INPUT;
}

/* src/io/case_elements.c: "elements" [{name, type, bodies: [a, b | "ground"], anchor_a, anchor_b,
 * axis_a, axis_b, ...the kind's params}], read through the kind's descriptor table
 * (src/mb/element.h), so a new element kind needs no code here. */
#include "case_internal.h"

#include <stdio.h>
#include <string.h>

#include "mb/element.h"

static const char *element_name(int i) { return td_elements[i].name; }

bool case_read_elements(case_reader *r, const cJSON *v, const char *path)
{
    if (!v) return true;
    if (!case_expect_array(r, path, v, 0)) return false;
    td_case *c = r->c;
    int n = cJSON_GetArraySize(v);
    c->elements = td_calloc((size_t)(n > 0 ? n : 1), sizeof *c->elements);
    static const char *const extra[] = {"name", "type", "bodies", "anchor_a", "anchor_b", "axis_a", "axis_b"};
    for (int i = 0; i < n; ++i) {
        const cJSON *it = cJSON_GetArrayItem(v, i);
        char p[CASE_PATH_MAX], pb[CASE_PATH_MAX];
        case_path_index(p, path, i);
        if (!case_expect_object(r, p, it)) return false;
        td_element_spec *e = &c->elements[i];
        e->a = e->b = td_body_null();
        e->axis_a = e->axis_b = v3(0.0, 0.0, 1.0);
        if (!case_name(r, p, it, "name", true, e->name)) return false;
        for (int j = 0; j < i; ++j)
            if (strcmp(c->elements[j].name, e->name) == 0)
                return case_fail(r, p, "element name '%s' already used by elements[%d]", e->name, j);
        const cJSON *bodies = cJSON_GetObjectItemCaseSensitive(it, "bodies");
        case_path_key(pb, p, "bodies");
        if (!bodies) return case_fail(r, p, "missing key 'bodies' ([\"a\", \"b\"] or [\"a\", \"ground\"])");
        if (!cJSON_IsArray(bodies) || cJSON_GetArraySize(bodies) != 2 || !cJSON_IsString(cJSON_GetArrayItem(bodies, 0)) ||
            !cJSON_IsString(cJSON_GetArrayItem(bodies, 1))) {
            char got[64];
            case_describe(bodies, got, sizeof got);
            return case_fail(r, pb, "expected two body names [\"a\", \"b\"] (b may be \"ground\"), got %s", got);
        }
        int a = case_body_index(r, pb, cJSON_GetArrayItem(bodies, 0)->valuestring);
        if (a < 0) return false;
        const char *bname = cJSON_GetArrayItem(bodies, 1)->valuestring;
        int b = strcmp(bname, "ground") == 0 ? TD_NULL_INDEX : case_body_index(r, pb, bname);
        if (b == -1 && strcmp(bname, "ground") != 0) return false;
        if (a == b) return case_fail(r, pb, "an element joins two different bodies");
        e->a.index = a;
        e->b.index = b;
        int kind = -1;
        if (!case_registry(r, p, it, "type", "an element kind", td_element_count, element_name, &kind)) return false;
        e->kind = kind;
        if (!case_opt_vec3(r, p, it, "anchor_a", TD_Q_LENGTH, &e->anchor_a) ||
            !case_opt_vec3(r, p, it, "anchor_b", TD_Q_LENGTH, &e->anchor_b) ||
            !case_opt_direction(r, p, it, "axis_a", &e->axis_a) || !case_opt_direction(r, p, it, "axis_b", &e->axis_b))
            return false;
        void *params = td_calloc(1, td_elements[kind].params_size ? td_elements[kind].params_size : 1);
        e->params = params;
        c->element_count++;
        if (!case_params(r, p, it, td_elements[kind].desc, td_elements[kind].desc_count, params, extra, TD_COUNT(extra)))
            return false;
    }
    return true;
}

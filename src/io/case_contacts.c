/* src/io/case_contacts.c: "contacts" [{materials: [a, b], law: NAME, ...the law's params}]. The
 * params are read through the law's own descriptor table (src/mb/law.h), so a new law needs no code
 * here. */
#include "case_internal.h"

#include <stdio.h>
#include <string.h>

#include "mb/law.h"

static const char *law_name(int i) { return td_laws[i].name; }

bool case_read_contacts(case_reader *r, const cJSON *v, const char *path)
{
    if (!v) return true;
    if (!case_expect_array(r, path, v, 0)) return false;
    td_case *c = r->c;
    int n = cJSON_GetArraySize(v);
    c->contacts = td_calloc((size_t)(n > 0 ? n : 1), sizeof *c->contacts);
    static const char *const extra[] = {"materials", "law"};
    for (int i = 0; i < n; ++i) {
        const cJSON *it = cJSON_GetArrayItem(v, i);
        char p[CASE_PATH_MAX], pm[CASE_PATH_MAX];
        case_path_index(p, path, i);
        if (!case_expect_object(r, p, it)) return false;
        int law = -1;
        if (!case_registry(r, p, it, "law", "a contact law", td_law_count, law_name, &law)) return false;
        const cJSON *mats = cJSON_GetObjectItemCaseSensitive(it, "materials");
        case_path_key(pm, p, "materials");
        if (!mats) return case_fail(r, p, "missing key 'materials' (two material names)");
        if (!cJSON_IsArray(mats) || cJSON_GetArraySize(mats) != 2 || !cJSON_IsString(cJSON_GetArrayItem(mats, 0)) ||
            !cJSON_IsString(cJSON_GetArrayItem(mats, 1))) {
            char got[64];
            case_describe(mats, got, sizeof got);
            return case_fail(r, pm, "expected two material names [\"a\", \"b\"], got %s", got);
        }
        td_contact_spec *cs = &c->contacts[i];
        cs->material_a = case_material_index(r, pm, cJSON_GetArrayItem(mats, 0)->valuestring);
        if (cs->material_a < 0) return false;
        cs->material_b = case_material_index(r, pm, cJSON_GetArrayItem(mats, 1)->valuestring);
        if (cs->material_b < 0) return false;
        for (int j = 0; j < i; ++j) {
            const td_contact_spec *o = &c->contacts[j];
            if ((o->material_a == cs->material_a && o->material_b == cs->material_b) ||
                (o->material_a == cs->material_b && o->material_b == cs->material_a))
                return case_fail(r, pm, "this material pair already has a law (contacts[%d])", j);
        }
        cs->law = law;
        void *params = td_calloc(1, td_laws[law].params_size ? td_laws[law].params_size : 1);
        cs->params = params;
        c->contact_count++;
        if (!case_params(r, p, it, td_laws[law].desc, td_laws[law].desc_count, params, extra, TD_COUNT(extra)))
            return false;
    }
    return true;
}

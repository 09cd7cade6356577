/* src/io/calibrate_file.c: SOIL.json of `trackdem calibrate` (calibrate_file.h).
 *
 * The soil itself is not described twice: "soil" names a soil-bin case (cases/soilbin_blade.json)
 * and its "soil_bin" section, read by the case loader, gives the grains, their law and the rain
 * recipe; "set" applies --set overrides to it (a cohesive variant: "soil_bin.cohesion=..."). The
 * plate and shear sections hold only the geometry and the loading of the virtual tests.
 */
#include "calibrate_file.h"

#include <stdio.h>
#include <string.h>

#include "case_internal.h"

td_plate_test_spec td_plate_test_spec_default(void)
{
    td_plate_test_spec p;
    memset(&p, 0, sizeof p);
    p.width_count = 3;
    p.widths[0] = 0.02, p.widths[1] = 0.03, p.widths[2] = 0.045;
    p.bin_length = 0.2;
    p.bin_width = 0.05;
    p.bed_height = 0.05;
    p.speed = 0.02;
    p.depth = 0.015;
    p.thickness = 0.01;
    return p;
}

td_shear_test_spec td_shear_test_spec_default(void)
{
    td_shear_test_spec s;
    memset(&s, 0, sizeof s);
    s.stress_count = 3;
    s.normal_stress[0] = 1e3, s.normal_stress[1] = 2e3, s.normal_stress[2] = 4e3;
    s.length = 0.08;
    s.width = 0.05;
    s.height = 0.04;
    s.speed = 0.01;
    s.displacement = 0.008;
    s.gap = 1e-3;
    s.servo_speed = 0.05;
    s.consolidation_time = 0.1;
    return s;
}

td_shear_plate_test_spec td_shear_plate_test_spec_default(void)
{
    td_shear_plate_test_spec p;
    memset(&p, 0, sizeof p);
    p.stress_count = 3;
    p.normal_stress[0] = 1.5e3, p.normal_stress[1] = 3e3, p.normal_stress[2] = 4.5e3;
    p.length = 0.15;
    p.grousers = 3;
    p.grouser_height = 0.01;
    p.grouser_thickness = 0.005;
    p.thickness = 0.008;
    p.speed = 0.04;
    p.displacement = 0.06;
    p.press_time = 0.3;
    p.servo_speed = 0.2;
    p.bin_length = 0.4;
    return p;
}

/* an array of 1..max quantities */
static bool read_list(case_reader *r, const char *path, const cJSON *obj, const char *key, td_quantity q, int min,
                      int max, double *out, int *count)
{
    const cJSON *a = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (!a) return true;
    char p[CASE_PATH_MAX];
    case_path_key(p, path, key);
    if (!case_expect_array(r, p, a, min)) return false;
    int n = cJSON_GetArraySize(a);
    if (n > max) return case_fail(r, p, "expected at most %d values, got %d", max, n);
    for (int i = 0; i < n; ++i) {
        char pi[CASE_PATH_MAX];
        case_path_index(pi, p, i);
        if (!case_number(r, pi, cJSON_GetArrayItem(a, i), q, 1.0, TD_POSITIVE, &out[i])) return false;
    }
    *count = n;
    return true;
}

static bool read_plate(case_reader *r, const cJSON *o, td_plate_test_spec *p)
{
    static const char *const keys[] = {"widths", "bin", "bed_height", "speed", "depth", "thickness", "why"};
    const char *path = "plate";
    if (!case_expect_object(r, path, o) || !case_check_keys(r, path, o, keys, TD_COUNT(keys))) return false;
    if (!read_list(r, path, o, "widths", TD_Q_LENGTH, 3, TD_CALIB_WIDTHS_MAX, p->widths, &p->width_count)) return false;
    double bin[2] = {p->bin_length, p->bin_width};
    int nb = 2;
    if (!read_list(r, path, o, "bin", TD_Q_LENGTH, 2, 2, bin, &nb)) return false;
    p->bin_length = bin[0], p->bin_width = bin[1];
    if (!case_opt_number(r, path, o, "bed_height", TD_Q_LENGTH, TD_POSITIVE, &p->bed_height) ||
        !case_opt_number(r, path, o, "speed", TD_Q_SPEED, TD_POSITIVE, &p->speed) ||
        !case_opt_number(r, path, o, "depth", TD_Q_LENGTH, TD_POSITIVE, &p->depth) ||
        !case_opt_number(r, path, o, "thickness", TD_Q_LENGTH, TD_POSITIVE, &p->thickness))
        return false;
    for (int i = 0; i < p->width_count; ++i)
        if (p->widths[i] >= 0.8 * p->bin_length) {
            char pi[CASE_PATH_MAX];
            snprintf(pi, sizeof pi, "plate.widths[%d]", i);
            return case_fail(r, pi, "expected a plate narrower than 0.8 of the bin (%.4g m), got %.4g m",
                             p->bin_length, p->widths[i]);
        }
    if (p->depth >= 0.8 * p->bed_height)
        return case_fail(r, "plate.depth", "expected less than 0.8 of the bed height %.4g m, got %.4g m", p->bed_height,
                         p->depth);
    return true;
}

static bool read_shear(case_reader *r, const cJSON *o, td_shear_test_spec *s)
{
    static const char *const keys[] = {"normal_stress", "box", "speed", "displacement", "gap",
                                       "servo_speed", "consolidation_time", "why"};
    const char *path = "shear";
    if (!case_expect_object(r, path, o) || !case_check_keys(r, path, o, keys, TD_COUNT(keys))) return false;
    if (!read_list(r, path, o, "normal_stress", TD_Q_PRESSURE, 3, TD_CALIB_STRESSES_MAX, s->normal_stress,
                   &s->stress_count))
        return false;
    double box[3] = {s->length, s->width, s->height};
    int nb = 3;
    if (!read_list(r, path, o, "box", TD_Q_LENGTH, 3, 3, box, &nb)) return false;
    s->length = box[0], s->width = box[1], s->height = box[2];
    if (!case_opt_number(r, path, o, "speed", TD_Q_SPEED, TD_POSITIVE, &s->speed) ||
        !case_opt_number(r, path, o, "displacement", TD_Q_LENGTH, TD_POSITIVE, &s->displacement) ||
        !case_opt_number(r, path, o, "gap", TD_Q_LENGTH, TD_NONNEG, &s->gap) ||
        !case_opt_number(r, path, o, "servo_speed", TD_Q_SPEED, TD_POSITIVE, &s->servo_speed) ||
        !case_opt_number(r, path, o, "consolidation_time", TD_Q_TIME, TD_POSITIVE, &s->consolidation_time))
        return false;
    if (s->displacement >= 0.5 * s->length)
        return case_fail(r, "shear.displacement", "expected less than half the box length %.4g m, got %.4g m",
                         s->length, s->displacement);
    return true;
}

static bool read_shear_plate(case_reader *r, const cJSON *o, td_shear_plate_test_spec *s)
{
    static const char *const keys[] = {"normal_stress", "length", "grousers", "grouser_height", "grouser_thickness",
                                       "thickness", "speed", "displacement", "press_time", "servo_speed", "bin", "why"};
    const char *path = "shear_plate";
    if (!case_expect_object(r, path, o) || !case_check_keys(r, path, o, keys, TD_COUNT(keys))) return false;
    s->enabled = true;
    if (!read_list(r, path, o, "normal_stress", TD_Q_PRESSURE, 3, TD_CALIB_STRESSES_MAX, s->normal_stress,
                   &s->stress_count))
        return false;
    double g = s->grousers;
    if (!case_opt_int(r, path, o, "grousers", 2, 20, &g)) return false;
    s->grousers = (int)g;
    if (!case_opt_number(r, path, o, "length", TD_Q_LENGTH, TD_POSITIVE, &s->length) ||
        !case_opt_number(r, path, o, "grouser_height", TD_Q_LENGTH, TD_POSITIVE, &s->grouser_height) ||
        !case_opt_number(r, path, o, "grouser_thickness", TD_Q_LENGTH, TD_POSITIVE, &s->grouser_thickness) ||
        !case_opt_number(r, path, o, "thickness", TD_Q_LENGTH, TD_POSITIVE, &s->thickness) ||
        !case_opt_number(r, path, o, "speed", TD_Q_SPEED, TD_POSITIVE, &s->speed) ||
        !case_opt_number(r, path, o, "displacement", TD_Q_LENGTH, TD_POSITIVE, &s->displacement) ||
        !case_opt_number(r, path, o, "press_time", TD_Q_TIME, TD_POSITIVE, &s->press_time) ||
        !case_opt_number(r, path, o, "servo_speed", TD_Q_SPEED, TD_POSITIVE, &s->servo_speed) ||
        !case_opt_number(r, path, o, "bin", TD_Q_LENGTH, TD_POSITIVE, &s->bin_length))
        return false;
    if (s->grousers * s->grouser_thickness > s->length)
        return case_fail(r, "shear_plate.grousers", "expected %d grousers of %.4g m to fit under the %.4g m plate",
                         s->grousers, s->grouser_thickness, s->length);
    /* the plate starts 0.05 m from the bin's end wall and must stop 0.05 m before the other */
    if (s->length + s->displacement > s->bin_length - 0.1)
        return case_fail(r, "shear_plate.displacement",
                         "expected length + displacement <= bin - 0.1 m (%.4g m: 0.05 m clear of each end wall), got "
                         "%.4g + %.4g m",
                         s->bin_length - 0.1, s->length, s->displacement);
    return true;
}

td_status calibrate_file_load(const char *path, td_calibrate_spec *spec, td_error *err)
{
    memset(spec, 0, sizeof *spec);
    snprintf(spec->path, sizeof spec->path, "%s", path);
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    snprintf(spec->name, sizeof spec->name, "%.*s", (int)strcspn(base, "."), base);
    spec->plate = td_plate_test_spec_default();
    spec->shear = td_shear_test_spec_default();
    spec->shear_plate = td_shear_plate_test_spec_default();

    case_reader r = {0};
    r.file = path;
    r.err = err;
    case_text_fault fault;
    char *text = case_file_text(path, &fault);
    if (!text)
        return td_error_set(err, TD_ERR_INPUT, "%s: %s", path,
                            fault == CASE_TEXT_CANNOT_OPEN ? "cannot open the soil file"
                            : fault == CASE_TEXT_NUL       ? "not a text file (contains a NUL byte)"
                                                           : "cannot read the soil file");
    const char *where = NULL;
    cJSON *root = cJSON_ParseWithOpts(text, &where, 1);
    if (!root) {
        case_malformed(err, path, "", text, where);
        td_free(text);
        return TD_ERR_INPUT;
    }
    td_free(text);
    r.root = root;
    static const char *const keys[] = {"name", "why", "soil", "set", "plate", "shear", "shear_plate"};
    bool ok = case_expect_object(&r, "(top level)", root) && case_check_keys(&r, "", root, keys, TD_COUNT(keys));
    if (ok && cJSON_GetObjectItemCaseSensitive(root, "name")) ok = case_name(&r, "", root, "name", false, spec->name);
    const cJSON *soil = ok ? cJSON_GetObjectItemCaseSensitive(root, "soil") : NULL;
    if (ok && !cJSON_IsString(soil)) ok = case_fail(&r, "soil", "expected the path of a soil-bin case (a string), e.g. \"soilbin_blade.json\"");
    const char *sets[TD_CALIB_SETS_MAX];
    int set_count = 0;
    const cJSON *set = ok ? cJSON_GetObjectItemCaseSensitive(root, "set") : NULL;
    if (ok && set) {
        ok = case_expect_array(&r, "set", set, 0);
        for (int i = 0; ok && i < cJSON_GetArraySize(set); ++i) {
            const cJSON *s = cJSON_GetArrayItem(set, i);
            char pi[CASE_PATH_MAX];
            case_path_index(pi, "set", i);
            if (i >= TD_CALIB_SETS_MAX) ok = case_fail(&r, pi, "expected at most %d overrides", TD_CALIB_SETS_MAX);
            else if (!cJSON_IsString(s) || !strchr(s->valuestring, '='))
                ok = case_fail(&r, pi, "expected \"key.path=value\"");
            else if (strlen(s->valuestring) >= sizeof spec->set[0])
                ok = case_fail(&r, pi, "expected at most %d characters", (int)sizeof spec->set[0] - 1);
            else {
                /* a copy: the tree is freed before the soil case is read */
                snprintf(spec->set[set_count], sizeof spec->set[0], "%s", s->valuestring);
                sets[set_count] = spec->set[set_count];
                spec->set_count = ++set_count;
            }
        }
    }
    const cJSON *po = ok ? cJSON_GetObjectItemCaseSensitive(root, "plate") : NULL;
    if (ok && po) ok = read_plate(&r, po, &spec->plate);
    const cJSON *so = ok ? cJSON_GetObjectItemCaseSensitive(root, "shear") : NULL;
    if (ok && so) ok = read_shear(&r, so, &spec->shear);
    const cJSON *spo = ok ? cJSON_GetObjectItemCaseSensitive(root, "shear_plate") : NULL;
    if (ok && spo) ok = read_shear_plate(&r, spo, &spec->shear_plate);
    if (ok) {
        const char *sp = soil->valuestring;
        if (sp[0] == '/' || base == path)
            snprintf(spec->soil_case, sizeof spec->soil_case, "%s", sp);
        else
            snprintf(spec->soil_case, sizeof spec->soil_case, "%.*s/%s", (int)(base - path - 1), path, sp);
    }
    cJSON_Delete(root);
    if (!ok) return TD_ERR_INPUT;

    td_case c;
    td_error cerr = {0};
    if (case_load(spec->soil_case, sets, set_count, &c, &cerr) != TD_OK) {
        case_free(&c);
        return td_error_set(err, TD_ERR_INPUT, "%s: soil: %s", path, cerr.msg);
    }
    td_status st = TD_OK;
    if (!c.soil) {
        st = td_error_set(err, TD_ERR_INPUT, "%s: soil: %s has no soil_bin section: expected a soil-bin case", path,
                          spec->soil_case);
    } else {
        spec->soil = *c.soil;
        spec->dt = c.world.dt;
        snprintf(spec->soil_material, sizeof spec->soil_material, "%s", c.materials[c.soil->material_index].name);
        /* a bed of its own is made for each test: the case's bed file and cut are its run's */
        spec->soil.load_bed[0] = 0;
        spec->soil.save_bed[0] = 0;
    }
    case_free(&c);
    return st;
}

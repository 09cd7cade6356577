/* src/io/case_track.c: the "vehicle" and "terrain" case sections (src/mb/vehicle.h, src/terrain/terrain.h),
 * read with the io getters of case_internal.h against descriptor tables over the spec structs, so
 * units, bounds, unknown keys and defaults are the generic loader's, never written here.
 *
 *   "terrain": { "floor": { "z": "0 m", "material": "steel" },
 *                "exciters": [ { "name": "tube", "x": "1.2 m", "y": 0, "diameter": "60 mm",
 *                                "length": "1.2 m", "material": "steel" } ] }
 *   "terrain": { "floor": { "z": "0 m" },
 *                "soil": { "preset": "clayey_soil", "cell": "20 mm", "k_c": "13.19 kN/m^1.5", ... } }
 *     soft soil at the floor's z instead of the floor plane (floor.material is then optional); any
 *     key of soil_desc below overrides the preset's value (src/terrain/soil_presets.c, docs/soil.md)
 *   "vehicle": { "name": "weeder", "mass": "280 kg", "inertia": [Ixx, Iyy, Izz], "com": [x, y, z],
 *                "position": [x, y, z], "heading": 0, "drop": "50 mm",
 *                "tracks": [ { "name": "left", "y": "322.5 mm", "mirror": "right", ... } ] }
 * A track with "mirror": NAME is built twice: as given and reflected to -y under NAME (the
 * weeder's two tracks are one description).
 */
#include "case_internal.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "core/memory.h"
#include "mb/vehicle.h"
#include "terrain/soil_presets.h"
#include "terrain/terrain.h"

/* ---- descriptor tables over the spec structs (doubles only; counts are read as extra keys) ---- */

#define OFF(type, field) offsetof(type, field)
static const td_param_desc shoe_desc[] = {
    {"pitch", TD_Q_LENGTH, OFF(td_shoe_spec, pitch), TD_POSITIVE, TD_REQUIRED, 0, "pin to pin at zero bushing force (m)"},
    {"width", TD_Q_LENGTH, OFF(td_shoe_spec, width), TD_POSITIVE, TD_REQUIRED, 0, "across the track (m)"},
    {"thickness", TD_Q_LENGTH, OFF(td_shoe_spec, thickness), TD_POSITIVE, TD_REQUIRED, 0, "plate / belt body (m)"},
    {"pin_depth", TD_Q_LENGTH, OFF(td_shoe_spec, pin_depth), TD_NONNEG, TD_OPTIONAL, 0, "pin line below the inner face (m)"},
    {"mass", TD_Q_MASS, OFF(td_shoe_spec, mass), TD_POSITIVE, TD_REQUIRED, 0, "per shoe (kg)"},
    {"grouser_height", TD_Q_LENGTH, OFF(td_shoe_spec, grouser_height), TD_NONNEG, TD_OPTIONAL, 0, "below the plate (m)"},
    {"grouser_length", TD_Q_LENGTH, OFF(td_shoe_spec, grouser_length), TD_NONNEG, TD_OPTIONAL, 0, "along the track (m)"},
    {"lug_height", TD_Q_LENGTH, OFF(td_shoe_spec, lug_height), TD_NONNEG, TD_OPTIONAL, 0, "guide lug above the inner face (m)"},
    {"lug_length", TD_Q_LENGTH, OFF(td_shoe_spec, lug_length), TD_NONNEG, TD_OPTIONAL, 0, "guide lug along the track (m)"},
    {"lug_width", TD_Q_LENGTH, OFF(td_shoe_spec, lug_width), TD_NONNEG, TD_OPTIONAL, 0, "guide lug across the track (m)"},
};
static const td_param_desc bushing_desc[] = {
    {"stiffness", TD_Q_STIFFNESS, OFF(td_bushing_spec, stiffness), TD_POSITIVE, TD_REQUIRED, 0, "translational (N/m)"},
    {"damping", TD_Q_DAMPING, OFF(td_bushing_spec, damping), TD_NONNEG, TD_OPTIONAL, 0, "translational (N*s/m)"},
    {"rot_stiffness", TD_Q_ROT_STIFFNESS, OFF(td_bushing_spec, rot_stiffness), TD_NONNEG, TD_OPTIONAL, 0, "about the pin (N*m/rad)"},
    {"rot_damping", TD_Q_ROT_DAMPING, OFF(td_bushing_spec, rot_damping), TD_NONNEG, TD_OPTIONAL, 0, "about the pin (N*m*s/rad)"},
    {"tilt_stiffness", TD_Q_ROT_STIFFNESS, OFF(td_bushing_spec, tilt_stiffness), TD_NONNEG, TD_OPTIONAL, 0, "other axes; 0: 100 x rot (N*m/rad)"},
    {"tilt_damping", TD_Q_ROT_DAMPING, OFF(td_bushing_spec, tilt_damping), TD_NONNEG, TD_OPTIONAL, 0, "other axes; 0: 0.1 of critical (N*m*s/rad)"},
    {"free_angle", TD_Q_ANGLE, OFF(td_bushing_spec, free_angle), TD_NONNEG, TD_OPTIONAL, 0, "before the rotational spring engages (rad)"},
};
static const td_param_desc sprocket_desc[] = {
    {"tooth_height", TD_Q_LENGTH, OFF(td_sprocket_spec, tooth_height), TD_POSITIVE, TD_REQUIRED, 0, "radially, inward from the rim (m)"},
    {"tooth_thickness", TD_Q_LENGTH, OFF(td_sprocket_spec, tooth_thickness), TD_POSITIVE, TD_REQUIRED, 0, "along the pitch circle (m)"},
};
static const td_param_desc tensioner_desc[] = {
    {"travel_min", TD_Q_LENGTH, OFF(td_tensioner_spec, travel_min), TD_ANY, TD_OPTIONAL, -0.1, "along the slide (m)"},
    {"travel_max", TD_Q_LENGTH, OFF(td_tensioner_spec, travel_max), TD_ANY, TD_OPTIONAL, 0.1, "along the slide (m)"},
    {"stiffness", TD_Q_STIFFNESS, OFF(td_tensioner_spec, stiffness), TD_POSITIVE, TD_REQUIRED, 0, "spring rate (N/m)"},
    {"damping", TD_Q_DAMPING, OFF(td_tensioner_spec, damping), TD_NONNEG, TD_OPTIONAL, 0, "(N*s/m)"},
    {"carrier_mass", TD_Q_MASS, OFF(td_tensioner_spec, carrier_mass), TD_POSITIVE, TD_OPTIONAL, 1.0, "slide carriage (kg)"},
};
static const td_param_desc drive_desc[] = {
    {"t0", TD_Q_TIME, OFF(td_drive_spec, t0), TD_NONNEG, TD_OPTIONAL, 0, "STEP start (s)"},
    {"w0", TD_Q_ANGULAR_SPEED, OFF(td_drive_spec, w0), TD_ANY, TD_OPTIONAL, 0, "speed before t0 (rad/s)"},
    {"t1", TD_Q_TIME, OFF(td_drive_spec, t1), TD_NONNEG, TD_OPTIONAL, 0, "STEP end (s)"},
    {"w1", TD_Q_ANGULAR_SPEED, OFF(td_drive_spec, w1), TD_ANY, TD_OPTIONAL, 0, "speed after t1 (rad/s)"},
    {"stiffness", TD_Q_ROT_STIFFNESS, OFF(td_drive_spec, stiffness), TD_NONNEG, TD_OPTIONAL, 1e4, "P gain on the angle lag (N*m/rad)"},
    {"damping", TD_Q_ROT_DAMPING, OFF(td_drive_spec, damping), TD_NONNEG, TD_OPTIONAL, 1e2, "D gain on the speed error (N*m*s/rad)"},
    {"torque_max", TD_Q_TORQUE, OFF(td_drive_spec, torque_max), TD_NONNEG, TD_OPTIONAL, 0, "motor limit, 0 = none (N*m)"},
};
static const td_param_desc axle_desc[] = {
    {"stiffness", TD_Q_STIFFNESS, OFF(td_axle_spec, stiffness), TD_POSITIVE, TD_OPTIONAL, 1e7, "axles, idler slide, arm pivots (N/m)"},
    {"damping", TD_Q_DAMPING, OFF(td_axle_spec, damping), TD_NONNEG, TD_OPTIONAL, 1e3, "(N*s/m)"},
};
static const td_param_desc wheel_desc[] = {
    {"x", TD_Q_LENGTH, OFF(td_wheel_spec, x), TD_ANY, TD_REQUIRED, 0, "axle, vehicle frame (m)"},
    {"z", TD_Q_LENGTH, OFF(td_wheel_spec, z), TD_ANY, TD_REQUIRED, 0, "axle, vehicle frame (m)"},
    {"radius", TD_Q_LENGTH, OFF(td_wheel_spec, radius), TD_POSITIVE, TD_REQUIRED, 0, "where the inner face rides (m)"},
    {"width", TD_Q_LENGTH, OFF(td_wheel_spec, width), TD_POSITIVE, TD_REQUIRED, 0, "each rim (m)"},
    {"mass", TD_Q_MASS, OFF(td_wheel_spec, mass), TD_POSITIVE, TD_REQUIRED, 0, "(kg)"},
    {"inertia", TD_Q_INERTIA, OFF(td_wheel_spec, inertia), TD_NONNEG, TD_OPTIONAL, 0, "about the axle; 0: solid disc (kg*m^2)"},
    {"arm_length", TD_Q_LENGTH, OFF(td_wheel_spec, arm_length), TD_NONNEG, TD_OPTIONAL, 0, "trailing arm; 0: rigid (m)"},
    {"arm_stiffness", TD_Q_ROT_STIFFNESS, OFF(td_wheel_spec, arm_stiffness), TD_NONNEG, TD_OPTIONAL, 0, "(N*m/rad)"},
    {"arm_damping", TD_Q_ROT_DAMPING, OFF(td_wheel_spec, arm_damping), TD_NONNEG, TD_OPTIONAL, 0, "(N*m*s/rad)"},
};
static const td_param_desc exciter_desc[] = {
    {"x", TD_Q_LENGTH, OFF(td_exciter_spec, x), TD_ANY, TD_REQUIRED, 0, "axis along the path (m)"},
    {"y", TD_Q_LENGTH, OFF(td_exciter_spec, y), TD_ANY, TD_OPTIONAL, 0, "middle across the path (m)"},
    {"diameter", TD_Q_LENGTH, OFF(td_exciter_spec, diameter), TD_POSITIVE, TD_REQUIRED, 0, "H_R (m)"},
    {"length", TD_Q_LENGTH, OFF(td_exciter_spec, length), TD_POSITIVE, TD_REQUIRED, 0, "across the path (m)"},
};

#define SOIL(f) OFF(td_soil_spec, f)
#define SOILP(f) OFF(td_soil_spec, params.f)
/* the defaults column is replaced by the preset's values before reading (read_soil) */
static const td_param_desc soil_desc[] = {
    {"cell", TD_Q_LENGTH, SOIL(cell), TD_POSITIVE, TD_OPTIONAL, 0.02, "node spacing of the height field (m)"},
    {"x_min", TD_Q_LENGTH, SOIL(x_min), TD_ANY, TD_OPTIONAL, -50.0, "soil patch along world x (m)"},
    {"x_max", TD_Q_LENGTH, SOIL(x_max), TD_ANY, TD_OPTIONAL, 50.0, "soil patch along world x (m)"},
    {"y_min", TD_Q_LENGTH, SOIL(y_min), TD_ANY, TD_OPTIONAL, -10.0, "soil patch across, world y (m)"},
    {"y_max", TD_Q_LENGTH, SOIL(y_max), TD_ANY, TD_OPTIONAL, 10.0, "soil patch across, world y (m)"},
    {"memory_limit", TD_Q_NUMBER, SOIL(memory_limit), TD_POSITIVE, TD_OPTIONAL, 256.0, "MB the full grid may take"},
    {"bulldozing", TD_Q_NUMBER, SOIL(bulldozing), TD_UNIT, TD_OPTIONAL, 0.0, "share of displaced soil piled around footprints"},
    {"plate_width", TD_Q_LENGTH, SOIL(plate_width), TD_NONNEG, TD_OPTIONAL, 0.0, "Bekker's b for every contact (m); 0: each patch's 2 A / P"},
    {"max_sinkage", TD_Q_LENGTH, SOIL(max_sinkage), TD_NONNEG, TD_OPTIONAL, 0.0, "a node sinking deeper is a runtime fault (m); 0: the largest extent of a shape that presses the soil"},
    {"k_c", TD_Q_BEKKER_KC, SOILP(k_c), TD_NONNEG, TD_OPTIONAL, 0, "Bekker cohesive modulus (N/m^(n+1))"},
    {"k_phi", TD_Q_BEKKER_KPHI, SOILP(k_phi), TD_NONNEG, TD_OPTIONAL, 0, "Bekker frictional modulus (N/m^(n+2))"},
    {"n", TD_Q_NUMBER, SOILP(n), TD_POSITIVE, TD_OPTIONAL, 0, "Bekker sinkage exponent"},
    {"cohesion", TD_Q_PRESSURE, SOILP(c), TD_NONNEG, TD_OPTIONAL, 0, "cohesion c (Pa)"},
    {"friction_angle", TD_Q_ANGLE, SOILP(phi), TD_NONNEG, TD_OPTIONAL, 0, "internal friction angle phi (rad)"},
    {"shear_modulus_K", TD_Q_LENGTH, SOILP(K), TD_POSITIVE, TD_OPTIONAL, 0, "Janosi shear deformation modulus K (m)"},
    {"elastic_stiffness", TD_Q_UNIT_WEIGHT, SOILP(K_e), TD_POSITIVE, TD_OPTIONAL, 0, "unloading stiffness K_e (Pa/m)"},
    {"damping", TD_Q_NUMBER, SOILP(damping), TD_NONNEG, TD_OPTIONAL, 0, "vertical damping R (Pa*s/m, SI number)"},
    {"reg_depth", TD_Q_LENGTH, SOILP(reg_depth), TD_NONNEG, TD_OPTIONAL, 0, "Bekker curve's chord below this sinkage (m)"},
    {"metal_friction_angle", TD_Q_ANGLE, SOILP(delta), TD_NONNEG, TD_OPTIONAL, 0, "soil-metal friction angle (rad)"},
    {"adhesion", TD_Q_PRESSURE, SOILP(c_a), TD_NONNEG, TD_OPTIONAL, 0, "soil-metal adhesion (Pa)"},
    {"unit_weight", TD_Q_UNIT_WEIGHT, SOILP(gamma), TD_NONNEG, TD_OPTIONAL, 0, "unit weight gamma (N/m^3)"},
};

static const char *const role_keys[TD_WHEEL_ROLE_COUNT] = {"road", "sprocket", "idler", "upper"};

/* An optional integer member into an int field. */
static bool opt_int(case_reader *r, const char *path, const cJSON *o, const char *key, int lo, int hi, int *out)
{
    double v = *out;
    if (!case_opt_int(r, path, o, key, lo, hi, &v)) return false;
    *out = (int)v;
    return true;
}

/* obj[key] as an object read against desc (plus extra keys read by the caller). */
static const cJSON *sub(case_reader *r, const char *path, const cJSON *o, const char *key, bool required,
                        char *p, const td_param_desc *desc, int count, void *base, const char *const *extra,
                        int extra_count, bool *ok)
{
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
    case_path_key(p, path, key);
    if (!v) {
        if (required) *ok = case_fail(r, path, "expected a \"%s\" object", key);
        return NULL;
    }
    *ok = case_expect_object(r, p, v) && case_params(r, p, v, desc, count, base, extra, extra_count);
    return v;
}

static bool read_track(case_reader *r, const char *path, const cJSON *o, td_track_spec *t, char *mirror)
{
    static const char *const keys[] = {"name", "y", "mirror", "pretension", "shoe_material", "wheel_material",
                                       "shoes", "bushing", "sprocket", "tensioner", "drive", "axles", "wheels"};
    if (!case_check_keys(r, path, o, keys, TD_COUNT(keys))) return false;
    *t = td_track_spec_default();
    char p[CASE_PATH_MAX], m1[TD_NAME_MAX] = "", m2[TD_NAME_MAX] = "";
    bool ok = case_name(r, path, o, "name", true, t->name) && case_name(r, path, o, "mirror", false, mirror) &&
              case_opt_number(r, path, o, "y", TD_Q_LENGTH, TD_ANY, &t->y) &&
              case_req_number(r, path, o, "pretension", TD_Q_FORCE, TD_NONNEG, &t->pretension) &&
              case_name(r, path, o, "shoe_material", true, m1) && case_name(r, path, o, "wheel_material", true, m2);
    if (!ok) return false;
    case_path_key(p, path, "shoe_material");
    if ((t->shoe_material = case_material_index(r, p, m1)) < 0) return false;
    case_path_key(p, path, "wheel_material");
    if ((t->wheel_material = case_material_index(r, p, m2)) < 0) return false;

    static const char *const shoe_extra[] = {"count", "grouser_count", "lug_count"};
    const cJSON *v = sub(r, path, o, "shoes", true, p, shoe_desc, TD_COUNT(shoe_desc), &t->shoe, shoe_extra, 3, &ok);
    if (!ok || !opt_int(r, p, v, "count", 3, 100000, &t->shoe.count) ||
        !opt_int(r, p, v, "grouser_count", 0, TD_SHOE_PARTS_MAX - 2, &t->shoe.grouser_count) ||
        !opt_int(r, p, v, "lug_count", 0, 1, &t->shoe.lug_count))
        return false;
    if (!cJSON_GetObjectItemCaseSensitive(v, "count")) return case_fail(r, p, "expected a shoe \"count\"");
    sub(r, path, o, "bushing", true, p, bushing_desc, TD_COUNT(bushing_desc), &t->bushing, NULL, 0, &ok);
    if (!ok) return false;
    static const char *const spr_extra[] = {"teeth"};
    v = sub(r, path, o, "sprocket", true, p, sprocket_desc, TD_COUNT(sprocket_desc), &t->sprocket, spr_extra, 1, &ok);
    if (!ok || !opt_int(r, p, v, "teeth", 3, TD_WHEEL_PARTS_MAX - 2, &t->sprocket.teeth)) return false;
    static const char *const ten_extra[] = {"direction"};
    v = sub(r, path, o, "tensioner", true, p, tensioner_desc, TD_COUNT(tensioner_desc), &t->tensioner, ten_extra, 1, &ok);
    if (!ok) return false;
    td_vec3 dir = v3(-1.0, 0.0, 0.0);
    if (!case_opt_direction(r, p, v, "direction", &dir)) return false;
    t->tensioner.dir_x = dir.x;
    t->tensioner.dir_z = dir.z;
    if (fabs(dir.y) > 1e-9) {
        char pd[CASE_PATH_MAX];
        case_path_key(pd, p, "direction");
        return case_fail(r, pd, "expected a direction in the track plane (y = 0), got y = %g", dir.y);
    }
    if (cJSON_GetObjectItemCaseSensitive(o, "drive")) {
        sub(r, path, o, "drive", true, p, drive_desc, TD_COUNT(drive_desc), &t->drive, NULL, 0, &ok);
        if (!ok) return false;
    }
    if (cJSON_GetObjectItemCaseSensitive(o, "axles")) {
        sub(r, path, o, "axles", true, p, axle_desc, TD_COUNT(axle_desc), &t->axles, NULL, 0, &ok);
        if (!ok) return false;
    }
    const cJSON *w = cJSON_GetObjectItemCaseSensitive(o, "wheels");
    case_path_key(p, path, "wheels");
    if (!w) return case_fail(r, path, "expected a \"wheels\" array");
    if (!case_expect_array(r, p, w, 2)) return false;
    if (cJSON_GetArraySize(w) > TD_WRAP_MAX)
        return case_fail(r, p, "expected at most %d wheels, got %d", TD_WRAP_MAX, cJSON_GetArraySize(w));
    static const char *const wheel_extra[] = {"name", "role"};
    t->wheel_count = 0;
    for (const cJSON *it = w->child; it; it = it->next) {
        char pi[CASE_PATH_MAX];
        case_path_index(pi, p, t->wheel_count);
        td_wheel_spec *ws = &t->wheels[t->wheel_count];
        memset(ws, 0, sizeof *ws);
        int role = TD_WHEEL_ROAD;
        if (!case_expect_object(r, pi, it) ||
            !case_params(r, pi, it, wheel_desc, TD_COUNT(wheel_desc), ws, wheel_extra, 2) ||
            !case_name(r, pi, it, "name", true, ws->name) ||
            !case_choice(r, pi, it, "role", role_keys, TD_WHEEL_ROLE_COUNT, &role))
            return false;
        ws->role = (td_wheel_role)role;
        t->wheel_count++;
    }
    return true;
}

bool case_read_vehicle(case_reader *r, const cJSON *v, const char *path)
{
    if (!v) return true;
    static const char *const keys[] = {"name", "mass", "inertia", "com", "position", "heading", "drop", "tracks"};
    if (!case_expect_object(r, path, v) || !case_check_keys(r, path, v, keys, TD_COUNT(keys))) return false;
    td_vehicle_spec *s = td_calloc(1, sizeof *s);
    *s = td_vehicle_spec_default();
    r->c->vehicle = s;
    td_vec3 diag = v3_zero();
    bool ok = case_name(r, path, v, "name", false, s->name) &&
              case_req_number(r, path, v, "mass", TD_Q_MASS, TD_POSITIVE, &s->mass) &&
              case_opt_vec3(r, path, v, "inertia", TD_Q_INERTIA, &diag) &&
              case_opt_vec3(r, path, v, "com", TD_Q_LENGTH, &s->com) &&
              case_opt_vec3(r, path, v, "position", TD_Q_LENGTH, &s->position) &&
              case_opt_number(r, path, v, "heading", TD_Q_ANGLE, TD_ANY, &s->heading);
    if (!ok) return false;
    char p[CASE_PATH_MAX];
    if (!(diag.x > 0 && diag.y > 0 && diag.z > 0)) {
        case_path_key(p, path, "inertia");
        return case_fail(r, p, "expected three positive principal inertias [Ixx, Iyy, Izz] in kg*m^2");
    }
    s->inertia = m3_diag(diag);
    if (cJSON_GetObjectItemCaseSensitive(v, "drop")) {
        s->has_drop = true;
        if (!case_opt_number(r, path, v, "drop", TD_Q_LENGTH, TD_NONNEG, &s->drop)) return false;
    }
    const cJSON *t = cJSON_GetObjectItemCaseSensitive(v, "tracks");
    case_path_key(p, path, "tracks");
    if (!t) return case_fail(r, path, "expected a \"tracks\" array of 1 or 2 track systems");
    if (!case_expect_array(r, p, t, 1)) return false;
    s->track_count = 0;
    for (const cJSON *it = t->child; it; it = it->next) {
        char pi[CASE_PATH_MAX], mirror[TD_NAME_MAX] = "";
        case_path_index(pi, p, s->track_count);
        if (s->track_count >= TD_VEHICLE_TRACKS_MAX)
            return case_fail(r, pi, "expected at most %d track systems", TD_VEHICLE_TRACKS_MAX);
        if (!case_expect_object(r, pi, it) || !read_track(r, pi, it, &s->tracks[s->track_count], mirror))
            return false;
        s->track_count++;
        if (mirror[0]) {
            if (s->track_count >= TD_VEHICLE_TRACKS_MAX)
                return case_fail(r, pi, "mirror: expected at most %d track systems", TD_VEHICLE_TRACKS_MAX);
            s->tracks[s->track_count] = s->tracks[s->track_count - 1];
            snprintf(s->tracks[s->track_count].name, TD_NAME_MAX, "%s", mirror);
            s->tracks[s->track_count].y = -s->tracks[s->track_count - 1].y;
            s->track_count++;
        }
    }
    return true;
}

/* "soil": the preset's values, then the keys given over them; soil_check's refusals (a grid above
   the memory bound, k_c + k_phi = 0) get the JSON path of the field they name. */
static bool read_soil(case_reader *r, const char *path, const cJSON *o, td_soil_spec *out)
{
    static const char *const extra[] = {"preset"};
    int k = -1;
    if (!case_expect_object(r, path, o) ||
        !case_registry(r, path, o, "preset", "a soil preset", td_soil_preset_count, soil_preset_name, &k))
        return false;
    *out = td_soil_spec_default(&td_soil_presets[k].params);
    snprintf(out->preset, sizeof out->preset, "%s", td_soil_presets[k].name);
    td_param_desc desc[TD_COUNT(soil_desc)];
    memcpy(desc, soil_desc, sizeof desc);
    for (int i = 0; i < TD_COUNT(soil_desc); ++i) desc[i].default_value = *(const double *)((const char *)out + desc[i].offset);
    if (!case_params(r, path, o, desc, TD_COUNT(desc), out, extra, 1)) return false;
    td_error e = {0};
    if (out->params.is_rigid > 0.0) return true;
    if (soil_check(out, &e) == TD_OK) {
        /* the case's memory_limit bounds it too (core/memory.h), the soil's own may be lower */
        double need = soil_grid_bytes(out), limit = r->c->memory_limit;
        if (need <= limit) return true;
        return case_fail(r, path,
                         "the soil grid (cell %g mm over %g m x %g m) would take up to %.1f MB at %.2f B per node, "
                         "above the case's memory_limit %.4g MB: use a coarser cell, a smaller patch (x_min ... "
                         "y_max), or raise memory_limit",
                         out->cell * 1e3, out->x_max - out->x_min, out->y_max - out->y_min, need / TD_MB,
                         soil_bytes_per_node(), limit / TD_MB);
    }
    char field[64] = "", p[CASE_PATH_MAX];
    sscanf(e.msg, "%63[a-z_KA-Z]:", field);
    case_path_key(p, path, field);
    const char *msg = strchr(e.msg, ':');
    return case_fail(r, p, "%s", msg ? msg + 2 : e.msg);
}

bool case_read_terrain(case_reader *r, const cJSON *v, const char *path)
{
    if (!v) return true;
    static const char *const keys[] = {"floor", "exciters", "soil"};
    if (!case_expect_object(r, path, v) || !case_check_keys(r, path, v, keys, TD_COUNT(keys))) return false;
    td_terrain_spec *s = td_calloc(1, sizeof *s);
    *s = td_terrain_spec_default();
    r->c->terrain = s;
    char p[CASE_PATH_MAX], m[TD_NAME_MAX] = "";
    const cJSON *so = cJSON_GetObjectItemCaseSensitive(v, "soil");
    if (so) {
        case_path_key(p, path, "soil");
        if (!read_soil(r, p, so, &s->soil)) return false;
        s->has_soil = true;
    }
    /* soft soil needs no floor material (there is no plane); the rigid "solid" preset is the floor */
    bool soft = s->has_soil && !(s->soil.params.is_rigid > 0.0);
    const cJSON *f = cJSON_GetObjectItemCaseSensitive(v, "floor");
    s->has_floor = f != NULL || (s->has_soil && !soft);
    if (f) {
        static const char *const fkeys[] = {"z", "material"};
        case_path_key(p, path, "floor");
        if (!case_expect_object(r, p, f) || !case_check_keys(r, p, f, fkeys, 2) ||
            !case_opt_number(r, p, f, "z", TD_Q_LENGTH, TD_ANY, &s->floor_z) || !case_name(r, p, f, "material", !soft, m))
            return false;
        char pm[CASE_PATH_MAX];
        case_path_key(pm, p, "material");
        if (m[0] && (s->floor_material = case_material_index(r, pm, m)) < 0) return false;
    } else if (s->has_soil && !soft) {
        case_path_key(p, path, "soil");
        return case_fail(r, p, "the \"solid\" preset is the rigid floor: give terrain.floor with its \"material\"");
    }
    const cJSON *e = cJSON_GetObjectItemCaseSensitive(v, "exciters");
    if (!e) return true;
    case_path_key(p, path, "exciters");
    if (!case_expect_array(r, p, e, 0)) return false;
    if (cJSON_GetArraySize(e) > TD_EXCITER_MAX)
        return case_fail(r, p, "expected at most %d exciters, got %d", TD_EXCITER_MAX, cJSON_GetArraySize(e));
    static const char *const extra[] = {"name", "material"};
    for (const cJSON *it = e->child; it; it = it->next) {
        char pi[CASE_PATH_MAX], pm[CASE_PATH_MAX];
        case_path_index(pi, p, s->exciter_count);
        td_exciter_spec *x = &s->exciters[s->exciter_count];
        if (!case_expect_object(r, pi, it) || !case_params(r, pi, it, exciter_desc, TD_COUNT(exciter_desc), x, extra, 2) ||
            !case_name(r, pi, it, "name", false, x->name) || !case_name(r, pi, it, "material", true, m))
            return false;
        case_path_key(pm, pi, "material");
        if ((x->material = case_material_index(r, pm, m)) < 0) return false;
        if (!x->name[0]) snprintf(x->name, sizeof x->name, "exciter_%d", s->exciter_count + 1);
        s->exciter_count++;
    }
    return true;
}

td_status case_build_vehicle(const td_case *c, struct td_world *w, const int *mat, td_error *err)
{
    /* the specs carry the case's material indices; the world numbers its own */
    if (c->terrain) {
        td_terrain_spec t = *c->terrain;
        t.floor_material = mat[t.floor_material];
        for (int i = 0; i < t.exciter_count; ++i) t.exciters[i].material = mat[t.exciters[i].material];
        td_body_id ground;
        td_error e = {0};
        if (terrain_build(w, &t, &ground, &e) != TD_OK)
            return td_error_set(err, TD_ERR_INPUT, "%s: %s", c->path, e.msg);
    }
    if (c->vehicle) {
        td_vehicle_spec v = *c->vehicle;
        for (int i = 0; i < v.track_count; ++i) {
            v.tracks[i].shoe_material = mat[v.tracks[i].shoe_material];
            v.tracks[i].wheel_material = mat[v.tracks[i].wheel_material];
        }
        if (c->terrain) v.floor_z = c->terrain->floor_z;
        td_vehicle_ids ids;
        td_error e = {0};
        td_status st = vehicle_build(w, &v, &ids, &e);
        vehicle_ids_free(&ids);
        if (st != TD_OK) return td_error_set(err, TD_ERR_INPUT, "%s: %s", c->path, e.msg);
    }
    return TD_OK;
}

/* tests/test_case.c: case_load against hand-written cases.
 *
 * REJECTS/ACCEPTS (as Box2D's test_invalid_input.c): every file of the bad-input corpus
 * tests/bad/<name>.json must give TD_ERR_INPUT and the message its top-level "why" names after
 * "expect: "; the valid base case below is accepted, and each guard is also shown on that base
 * through one --set, so a guard cannot pass by rejecting everything. A corpus file may include
 * parts (tests/bad/parts/) or a reference case (a guard shown on a variant of cases/x.json, its
 * valid twin); its message then names it or the part that holds the fault. cJSON stays under src/io, so
 * the "why" is read here as text (it must be the first key of the file, on its first line).
 */
#include "test_util.h"

#include <cJSON.h>
#include <dirent.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/core.h"
#include "io/case.h"
#include "mb/collide.h"
#include "mb/law.h"
#include "mb/world.h"
#include "sensor/sensor.h"
#include "sensor/sensor_kinds.h"

static const char base_case[] =
    "{\"why\": \"a ball above a plate: every section once\",\n"
    " \"name\": \"base\", \"dt\": \"10 us\", \"duration\": \"0.5 s\", \"gravity\": \"0 0 -9.81 m/s^2\",\n"
    " \"planar\": \"xz\", \"threads\": 2, \"output\": {\"interval\": \"2 ms\", \"vtk_interval\": 0.05},\n"
    " \"materials\": {\"steel\": {\"density\": \"7.85 g/cm^3\", \"youngs_modulus\": \"210 GPa\", \"poisson\": 0.3},\n"
    "               \"rubber\": {\"comment\": \"weeder paper\", \"density\": 1100, \"youngs_modulus\": \"6 MPa\", \"poisson\": 0.45}},\n"
    " \"meshes\": {\"cube\": {\"file\": \"box.obj\", \"scale\": 0.001}},\n"
    " \"bodies\": [\n"
    "  {\"name\": \"plate\", \"type\": \"fixed\", \"shapes\": [\n"
    "     {\"type\": \"box\", \"size\": \"1000 600 20 mm\", \"position\": [0, 0, \"-10 mm\"], \"material\": \"rubber\"},\n"
    "     {\"type\": \"halfspace\", \"normal\": [0, 0, 2], \"offset\": \"-5 cm\", \"material\": \"rubber\", \"category\": 2, \"mask\": 5},\n"
    "     {\"type\": \"mesh\", \"mesh\": \"cube\", \"material\": \"steel\"}]},\n"
    "  {\"name\": \"roller\", \"mass\": \"2 kg\", \"inertia\": [0.01, 0.02, \"0.01 kg*m^2\"], \"position\": [0, 0, 0.2],\n"
    "   \"orientation\": {\"axis\": [1, 0, 0], \"angle\": \"90 deg\"}, \"velocity\": \"1 0 0 m/s\",\n"
    "   \"angular_velocity\": [0, \"60 rpm\", 0],\n"
    "   \"shapes\": [{\"type\": \"cylinder\", \"radius\": \"100 mm\", \"length\": \"150 mm\", \"material\": \"steel\"},\n"
    "              {\"type\": \"capsule\", \"radius\": 0.01, \"length\": 0.1, \"material\": \"steel\", \"orientation\": [1, 0, 0, 0]},\n"
    "              {\"type\": \"convex\", \"points\": [[0,0,0],[0.1,0,0],[0,0.1,0],[0,0,0.1]], \"material\": \"steel\"}]},\n"
    "  {\"name\": \"ball\", \"compute_mass\": true, \"shapes\": [{\"type\": \"sphere\", \"radius\": 0.05, \"material\": \"steel\"}]},\n"
    "  {\"name\": \"drum\", \"type\": \"prescribed\", \"inertia\": [[2, 0, 0], [0, 2, 0], [0, 0, 3]],\n"
    "   \"motion\": {\"angular\": {\"axis\": [0, 1, 0], \"t0\": 0, \"w0\": 0, \"t1\": \"0.2 s\", \"w1\": \"2*pi rad/s\"},\n"
    "              \"linear\": {\"direction\": [2, 0, 0], \"t1\": 0.1, \"v1\": \"3.6 km/h\"}}}],\n"
    " \"contacts\": [{\"materials\": [\"steel\", \"rubber\"], \"law\": \"hertz_mindlin\", \"restitution\": 0.5,\n"
    "               \"friction\": \"20 %\", \"why\": \"a comment inside a law object\"}],\n"
    " \"sensors\": [{\"name\": \"z\", \"type\": \"body_position\", \"body\": \"roller\", \"point\": [0, 0, \"10 mm\"]},\n"
    "   {\"name\": \"spin\", \"type\": \"body_angular_velocity\", \"body\": \"roller\", \"axis\": \"y\", \"frame\": \"body\",\n"
    "    \"window\": [0.1, \"400 ms\"], \"cutoff\": \"50 Hz\"},\n"
    "   {\"name\": \"fc\", \"type\": \"contact_force\", \"body\": \"roller\", \"axis\": \"norm\"}]}\n";

static char tmpdir[256];
static char base_path[320];

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

static int setup(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/td_test_case_XXXXXX");
    if (!mkdtemp(tmpdir)) return -1;
    snprintf(base_path, sizeof base_path, "%s/base.json", tmpdir);
    write_text(base_path, base_case);
    char mesh[320];
    snprintf(mesh, sizeof mesh, "%s/box.obj", tmpdir);  /* a unit tetrahedron, in mm */
    write_text(mesh, "v 0 0 0\nv 1000 0 0\nv 0 1000 0\nv 0 0 1000\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[400];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

static void test_case_base_accepted_and_converted(void **state)
{
    (void)state;
    td_case c;
    td_error err = {0};
    td_status st = case_load(base_path, NULL, 0, &c, &err);
    if (st != TD_OK) print_error("%s\n", err.msg);
    assert_int_equal(st, TD_OK);
    assert_string_equal(c.name, "base");
    assert_close(c.world.dt, 1e-5, 1e-12, 0);
    assert_close(c.duration, 0.5, 0, 0);
    assert_close(c.world.gravity.z, -9.81, 1e-15, 0);
    assert_int_equal(c.world.planar, TD_PLANAR_XZ);
    assert_int_equal(c.world.threads, 2);
    assert_close(c.output_interval, 2e-3, 1e-15, 0);
    assert_close(c.vtk_interval, 0.05, 0, 0);

    assert_int_equal(c.material_count, 2);
    assert_string_equal(c.materials[0].name, "steel");
    assert_close(c.materials[0].m.density, 7850.0, 1e-12, 0);  /* 7.85 g/cm^3 */
    assert_close(c.materials[0].m.youngs_modulus, 210e9, 1e-15, 0);
    assert_close(c.materials[1].m.poisson, 0.45, 0, 0);

    assert_int_equal(c.mesh_count, 1);
    assert_int_equal(c.meshes[0].vertex_count, 4);
    double xmax = 0.0;
    for (int i = 0; i < 4; ++i) xmax = fmax(xmax, c.meshes[0].vertices[i].x);
    assert_close(xmax, 1.0, 1e-15, 0);  /* 1000 mm scaled by 0.001 */

    assert_int_equal(c.body_count, 4);
    const td_case_body *plate = &c.bodies[0], *roller = &c.bodies[1], *ball = &c.bodies[2], *drum = &c.bodies[3];
    assert_int_equal(plate->body.kind, TD_BODY_FIXED);
    assert_int_equal(plate->shape_count, 3);
    assert_int_equal(plate->shapes[0].kind, TD_SHAPE_BOX);
    assert_close(plate->shapes[0].u.box.half.x, 0.5, 1e-15, 0);   /* size = full extents */
    assert_close(plate->shapes[0].u.box.half.y, 0.3, 1e-15, 0);
    assert_close(plate->shapes[0].u.box.half.z, 0.01, 1e-15, 0);
    assert_close(plate->shapes[0].local.p.z, -0.01, 1e-15, 0);
    assert_int_equal(plate->shapes[0].material, 1);
    assert_int_equal(plate->shapes[0].category, 0xFFFFFFFFu);
    assert_int_equal(plate->shapes[1].kind, TD_SHAPE_HALFSPACE);
    assert_close(plate->shapes[1].u.halfspace.normal.z, 1.0, 1e-15, 0);  /* normalized */
    assert_close(plate->shapes[1].u.halfspace.offset, -0.05, 1e-15, 0);
    assert_int_equal(plate->shapes[1].category, 2);
    assert_int_equal(plate->shapes[1].mask, 5);
    assert_int_equal(plate->shapes[2].kind, TD_SHAPE_MESH);
    assert_int_equal(plate->shapes[2].u.mesh.mesh.index, 0);

    assert_int_equal(roller->body.kind, TD_BODY_DYNAMIC);
    assert_close(roller->body.mass, 2.0, 0, 0);
    assert_close(roller->body.inertia.m[1][1], 0.02, 0, 0);
    assert_close(roller->body.inertia.m[0][1], 0.0, 0, 0);
    /* 90 deg about x: w = cos 45 deg, x = sin 45 deg */
    assert_close(roller->body.orientation.w, sqrt(0.5), 1e-15, 0);
    assert_close(roller->body.orientation.x, sqrt(0.5), 1e-15, 0);
    assert_close(roller->body.velocity.x, 1.0, 0, 0);
    assert_close(roller->body.angular_velocity.y, 2.0 * TD_PI, 1e-15, 0);
    assert_close(roller->shapes[0].u.cylinder.radius, 0.1, 1e-15, 0);
    assert_close(roller->shapes[0].u.cylinder.half_length, 0.075, 1e-15, 0);
    assert_int_equal(roller->shapes[1].kind, TD_SHAPE_CAPSULE);
    assert_close(roller->shapes[1].u.capsule.half_length, 0.05, 1e-15, 0);
    assert_int_equal(roller->shapes[2].u.convex.count, 4);
    assert_close(roller->shapes[2].u.convex.points[3].z, 0.1, 0, 0);

    assert_true(ball->body.compute_mass);
    assert_int_equal(drum->body.kind, TD_BODY_PRESCRIBED);
    assert_true(drum->body.motion.has_angular);
    assert_close(drum->body.motion.w_v1, 2.0 * TD_PI, 1e-15, 0);
    assert_close(drum->body.motion.w_t1, 0.2, 0, 0);
    assert_close(drum->body.motion.axis.y, 1.0, 0, 0);
    assert_true(drum->body.motion.has_linear);
    assert_close(drum->body.motion.direction.x, 1.0, 0, 0);
    assert_close(drum->body.motion.v_v1, 1.0, 1e-15, 0);  /* 3.6 km/h */
    assert_close(drum->body.inertia.m[2][2], 3.0, 0, 0);

    assert_int_equal(c.contact_count, 1);
    assert_int_equal(c.contacts[0].law, law_find("hertz_mindlin"));
    assert_int_equal(c.contacts[0].material_a, 0);
    assert_int_equal(c.contacts[0].material_b, 1);
    assert_non_null(c.params_json);
    assert_non_null(strstr(c.params_json, "\"hertz_mindlin\""));

    assert_int_equal(c.sensor_count, 3);
    assert_int_equal(c.sensors[0].kind, sensor_kind_find("body_position"));
    assert_int_equal(c.sensors[0].body, 1);
    /* a body sensor's own params (src/sensor/sensor_body.c), read through its descriptor table */
    const td_body_sensor_params *bp[3];
    for (int i = 0; i < 3; ++i) bp[i] = c.sensors[i].params;
    assert_close(bp[0]->axis, TD_AXIS_Z, 0, 0);  /* default */
    assert_close(bp[0]->frame, 0, 0, 0);         /* world */
    assert_close(c.sensors[0].point.z, 0.01, 1e-15, 0);
    assert_close(c.sensors[0].window_t0, 0.0, 0, 0);
    assert_close(c.sensors[0].window_t1, 0.5, 0, 0);  /* default: the whole run */
    assert_close(c.sensors[0].cutoff, 0.0, 0, 0);
    assert_close(bp[1]->axis, TD_AXIS_Y, 0, 0);
    assert_close(bp[1]->frame, 1, 0, 0);         /* body */
    assert_close(c.sensors[1].window_t0, 0.1, 0, 0);
    assert_close(c.sensors[1].window_t1, 0.4, 1e-15, 0);
    assert_close(c.sensors[1].cutoff, 50.0, 0, 0);
    assert_close(bp[2]->axis, TD_AXIS_NORM, 0, 0);
    case_free(&c);

    /* a TD_Q_CHOICE param is stored as the index of its name; absent, its default */
    const td_law_info *hz = &td_laws[law_find("hertz_mindlin")];
    const td_param_desc *mapping = NULL;
    for (int i = 0; i < hz->desc_count; ++i)
        if (strcmp(hz->desc[i].name, "damping_mapping") == 0) mapping = &hz->desc[i];
    assert_non_null(mapping);
    const char *over[] = {"contacts[0].damping_mapping=liggghts"};
    assert_int_equal(case_load(base_path, over, 1, &c, &err), TD_OK);
    assert_close(*(const double *)((const char *)c.contacts[0].params + mapping->offset), 1.0, 0, 0);
    case_free(&c);
    assert_int_equal(case_load(base_path, NULL, 0, &c, &err), TD_OK);
    assert_close(*(const double *)((const char *)c.contacts[0].params + mapping->offset), mapping->default_value, 0, 0);
    case_free(&c);
}

static void test_case_read_params_defaults_and_bounds(void **state)
{
    (void)state;
    /* a params struct declared as data, read through case_read_params with a cJSON-free caller:
       load a case whose law has an optional param is not possible with one law, so check the
       descriptor reader directly through a contact: required friction present, bound enforced */
    td_case c;
    td_error err = {0};
    const char *over[] = {"contacts[0].friction=-0.1"};
    assert_int_equal(case_load(base_path, over, 1, &c, &err), TD_ERR_INPUT);
    assert_non_null(strstr(err.msg, "contacts[0].friction: expected a non-negative number, got -0.1"));
    td_error_clear(&err);
    const char *over2[] = {"contacts[0].restitution=0"};
    assert_int_equal(case_load(base_path, over2, 1, &c, &err), TD_ERR_INPUT);
    assert_non_null(strstr(err.msg, "contacts[0].restitution: expected a number in (0, 1], got 0"));
}

/* case_read_params on its own (the public descriptor reader): exponent-dependent units read after
   the exponent they depend on, whatever the key order; defaults; required keys; unknown keys. */
typedef struct soil_params { double n, k_c, k_phi, c, k_pen, e; } soil_params;

static void test_case_read_params_exponents(void **state)
{
    (void)state;
    static const td_param_desc desc[] = {
        {"k_c", TD_Q_BEKKER_KC, offsetof(soil_params, k_c), TD_POSITIVE, TD_REQUIRED, 0, "N/m^(n+1)"},
        {"k_phi", TD_Q_BEKKER_KPHI, offsetof(soil_params, k_phi), TD_POSITIVE, TD_REQUIRED, 0, "N/m^(n+2)"},
        {"n", TD_Q_NUMBER, offsetof(soil_params, n), TD_POSITIVE, TD_REQUIRED, 0, "sinkage exponent"},
        {"cohesion", TD_Q_PRESSURE, offsetof(soil_params, c), TD_NONNEG, TD_OPTIONAL, 1234.0, "Pa"},
        {"stiffness", TD_Q_STIFFNESS_POW, offsetof(soil_params, k_pen), TD_POSITIVE, TD_OPTIONAL, 1.0, "N/m^e"},
        {"exponent", TD_Q_NUMBER, offsetof(soil_params, e), TD_POSITIVE, TD_OPTIONAL, 1.0, "1"},
    };
    /* miner Table 1, clayey soil; keys before the exponents they need */
    cJSON *o = cJSON_Parse("{\"k_c\": \"21.067 kN/m^(n+1)\", \"k_phi\": \"0.066 kN/m^(n+2)\", \"n\": 0.463,"
                           " \"stiffness\": \"2 N/mm^1.5\", \"exponent\": 1.5}");
    assert_non_null(o);
    soil_params p = {0};
    td_error err = {0};
    assert_int_equal(case_read_params("x.json", "terrain.soil", o, TD_TABLE(desc), &p, &err), TD_OK);
    assert_close(p.k_c, 21067.0, 1e-15, 0);
    assert_close(p.k_phi, 66.0, 1e-15, 0);
    assert_close(p.k_pen, 2.0 * pow(1e3, 1.5), 1e-13, 0);
    assert_close(p.c, 1234.0, 0, 0);  /* default */
    cJSON_Delete(o);

    /* k_c whose unit does not match n */
    o = cJSON_Parse("{\"k_c\": \"21 kN/m^2\", \"k_phi\": 66, \"n\": 0.463}");
    assert_int_equal(case_read_params("x.json", "terrain.soil", o, TD_TABLE(desc), &p, &err), TD_ERR_INPUT);
    assert_non_null(strstr(err.msg, "x.json: terrain.soil.k_c: 'kN/m^2' is "));
    assert_non_null(strstr(err.msg, "expected a Bekker cohesive modulus (N/m^1.463, n = 0.463)"));
    cJSON_Delete(o);
    td_error_clear(&err);
    o = cJSON_Parse("{\"k_c\": 1, \"k_phi\": 66}");
    assert_int_equal(case_read_params("x.json", "terrain.soil", o, TD_TABLE(desc), &p, &err), TD_ERR_INPUT);
    assert_non_null(strstr(err.msg, "x.json: terrain.soil: missing key 'n'"));
    cJSON_Delete(o);
    td_error_clear(&err);
    o = cJSON_Parse("{\"k_c\": 1, \"k_phi\": 66, \"n\": 1, \"cohesoin\": 5}");
    assert_int_equal(case_read_params("x.json", "terrain.soil", o, TD_TABLE(desc), &p, &err), TD_ERR_INPUT);
    assert_non_null(strstr(err.msg, "unknown key 'cohesoin' (did you mean 'cohesion'?)"));
    cJSON_Delete(o);
}

/* The text of the first "why" string of a file, unescaped. */
static bool read_why(const char *path, char *out, size_t size)
{
    FILE *f = fopen(path, "r");
    if (!f) return false;
    char line[2048];
    bool ok = fgets(line, sizeof line, f) != NULL;
    fclose(f);
    if (!ok) return false;
    const char *p = strstr(line, "\"why\"");
    if (!p) return false;
    p = strchr(p + 5, '"');
    if (!p) return false;
    size_t n = 0;
    for (++p; *p && *p != '"' && n + 1 < size; ++p) {
        if (*p == '\\' && p[1]) ++p;
        out[n++] = *p;
    }
    out[n] = 0;
    return *p == '"';
}

static void test_case_bad_corpus(void **state)
{
    (void)state;
    DIR *d = opendir("tests/bad");
    assert_non_null(d);
    int files = 0;
    for (struct dirent *e; (e = readdir(d));) {
        size_t len = strlen(e->d_name);
        if (len < 6 || strcmp(e->d_name + len - 5, ".json") != 0) continue;
        char path[512], why[1024];
        snprintf(path, sizeof path, "tests/bad/%s", e->d_name);
        if (!read_why(path, why, sizeof why)) {
            print_error("%s: no \"why\" on its first line\n", path);
            fail();
        }
        const char *expect = strstr(why, "expect: ");
        if (!expect) {
            print_error("%s: its why names no 'expect: <message>'\n", path);
            fail();
        }
        expect += 8;
        td_case c;
        td_error err = {0};
        td_status st = case_load(path, NULL, 0, &c, &err);
        if (st == TD_OK) {
            /* a case that reads well may still be refused when built (dt check, missing law) */
            td_world *w = NULL;
            st = case_build(&c, &w, &err);
            if (w) world_destroy(w);
            case_free(&c);
        }
        /* the message names the file: this one, or the part of it that holds the fault */
        char included[600];
        snprintf(included, sizeof included, "included by %s", path);
        bool names_file = strncmp(err.msg, path, strlen(path)) == 0 || strstr(err.msg, included);
        if (st != TD_ERR_INPUT || !strstr(err.msg, expect) || !names_file) {
            print_error("%s\n  got:    %s\n  wanted: %s\n", path, st == TD_OK ? "(accepted)" : err.msg, expect);
            fail();
        }
        ++files;
    }
    closedir(d);
    assert_true(files >= 20);
}

/* Each guard on the valid base, one --set at a time: the base passes (test above), these fail. */
static void test_case_rejects_on_base(void **state)
{
    (void)state;
    static const struct { const char *set; const char *message; } rows[] = {
        {"bodies[1].shapes[0].radius=-0.07", "bodies[1].shapes[0].radius: expected a positive length, got -0.07"},
        {"bodies[1].shapes[0].radus=0.07", "bodies[1].shapes[0]: unknown key 'radus' (did you mean 'radius'?)"},
        {"bodies[1].mass=\"2 m\"", "bodies[1].mass: 'm' is a length (m), expected a mass (kg)"},
        {"bodies[1].mass=[2]", "bodies[1].mass: expected a positive mass"},
        {"bodies[1].shapes[0].material=\"steal\"", "unknown material 'steal' (the case has 'steel', 'rubber')"},
        {"bodies[2].name=\"roller\"", "bodies[2]: body name 'roller' already used by bodies[1]"},
        {"bodies[2].compute_mass=false", "bodies[2]: a dynamic body needs a positive mass"},
        {"meshes.cube.file=\"nothere.obj\"", "meshes.cube.file: mesh file 'nothere.obj' not found"},
        {"bodies[0].shapes[2].mesh=\"sphere\"", "bodies[0].shapes[2].mesh: unknown mesh 'sphere'"},
        {"contacts[0].law=\"hertz\"", "contacts[0].law: expected a contact law"},
        {"contacts[0].materials=[\"steel\",\"wood\"]", "contacts[0].materials: unknown material 'wood'"},
        {"planar=\"yz\"", "planar: expected \"none\" or \"xz\", got \"yz\""},
        {"output.interval=1e-6", "output: interval 1e-06 s is shorter than dt 1e-05 s"},
        {"dt=\"10 Hz\"", "dt: 'Hz' is a frequency (Hz), expected a time (s)"},
        {"bodies[3].inertia=[[2,1,0],[0,2,0],[0,0,3]]", "bodies[3].inertia: expected a symmetric 3x3 inertia"},
        {"bodies[1].inertia=[1,1,3]", "break the triangle inequality"},
        {"bodies[3].motion.angular.t1=-1", "bodies[3].motion.angular.t1: expected a non-negative time, got -1"},
        {"materials.steel.poisson=0.5", "materials.steel: poisson: expected a ratio below 0.5, got 0.5"},
        {"threads=1.5", "threads: expected a thread count"},
        {"bodies[5].mass=3", "--set bodies[5].mass=3: no bodies[5] (it has 4 entries)"},
        {"nosuch.key=3", "--set nosuch.key=3: the case has no 'nosuch'"},
        {"duraton=3", "(top level): unknown key 'duraton' (did you mean 'duration'?)"},
        {"dt", "--set dt: expected key.path=value"},
        {"sensors[0].type=\"gyro\"", "sensors[0].type: expected a sensor type"},
        {"sensors[0].body=\"nobody\"", "sensors[0].body: unknown body 'nobody'"},
        {"sensors[1].cutoff=\"60 kHz\"", "sensors[1]: cutoff 60000 Hz is not below the Nyquist frequency"},
        {"sensors[1].window=[0.4,0.1]", "sensors[1].window: t1 (0.1 s) must be after t0 (0.4 s)"},
        {"sensors[0].element=\"pin\"", "sensors[0]: 'element' is for element sensors"},
        {"sensors[2].name=\"z\"", "sensors[2]: sensor name 'z' already used by sensors[0]"},
        {"sensors[0].axis=\"w\"", "sensors[0].axis: expected \"x\", \"y\", \"z\" or \"norm\", got \"w\""},
        {"sensors[0].frame=\"local\"", "sensors[0].frame: expected \"world\" or \"body\""},
        {"contacts[0].damping_mapping=\"lammps\"", "contacts[0].damping_mapping: expected \"exact\" or \"liggghts\", got \"lammps\""},
        {"bodies.x=3", "--set bodies.x=3: 'bodies' is not an object"},
    };
    for (int i = 0; i < TD_COUNT(rows); ++i) {
        td_case c;
        td_error err = {0};
        const char *over[] = {rows[i].set};
        td_status st = case_load(base_path, over, 1, &c, &err);
        if (st != TD_ERR_INPUT || !strstr(err.msg, rows[i].message)) {
            print_error("--set %s\n  got:    %s\n  wanted: %s\n", rows[i].set, st == TD_OK ? "(accepted)" : err.msg,
                        rows[i].message);
            if (st == TD_OK) case_free(&c);
            fail();
        }
        assert_non_null(strstr(err.msg, base_path));
    }
}

static void test_case_overrides(void **state)
{
    (void)state;
    /* the value is JSON when it parses as JSON, else a string: both forms of dt */
    const char *forms[][2] = {{"dt=2e-5", "bodies[1].mass=30"}, {"dt=2e-5 s", "bodies[1].mass=30 kg"}};
    for (int k = 0; k < 2; ++k) {
        td_case c;
        td_error err = {0};
        td_status st = case_load(base_path, forms[k], 2, &c, &err);
        if (st != TD_OK) print_error("%s\n", err.msg);
        assert_int_equal(st, TD_OK);
        assert_close(c.world.dt, 2e-5, 1e-15, 0);
        assert_close(c.bodies[1].body.mass, 30.0, 0, 0);
        /* the case as run carries the override */
        assert_non_null(strstr(c.params_json, k == 0 ? "\"dt\":2e-05" : "\"dt\":\"2e-5 s\""));
        case_free(&c);
    }
    /* a new last key is allowed (and read strictly); a nested path is followed */
    td_case c;
    td_error err = {0};
    const char *over[] = {"bodies[1].velocity=[0,0,-1]", "materials.steel.density=\"8 g/cm^3\""};
    assert_int_equal(case_load(base_path, over, 2, &c, &err), TD_OK);
    assert_close(c.bodies[1].body.velocity.z, -1.0, 0, 0);
    assert_close(c.materials[0].m.density, 8000.0, 1e-12, 0);
    case_free(&c);
}

static void test_case_malformed_line_column(void **state)
{
    (void)state;
    char path[320];
    snprintf(path, sizeof path, "%s/broken.json", tmpdir);
    write_text(path, "{\n  \"dt\": 1e-5,\n  \"duration\": [1, 2,\n}\n");
    td_case c;
    td_error err = {0};
    assert_int_equal(case_load(path, NULL, 0, &c, &err), TD_ERR_INPUT);
    char want[400];
    snprintf(want, sizeof want, "%s:4:1: malformed JSON", path);
    if (!strstr(err.msg, want)) print_error("got %s\n", err.msg);
    assert_non_null(strstr(err.msg, want));

    td_error_clear(&err);
    snprintf(path, sizeof path, "%s/absent.json", tmpdir);
    assert_int_equal(case_load(path, NULL, 0, &c, &err), TD_ERR_INPUT);
    assert_non_null(strstr(err.msg, "cannot open the case file"));

    td_error_clear(&err);
    snprintf(path, sizeof path, "%s/list.json", tmpdir);
    write_text(path, "[1, 2]");
    assert_int_equal(case_load(path, NULL, 0, &c, &err), TD_ERR_INPUT);
    assert_non_null(strstr(err.msg, "(top level): expected an object"));

    td_error_clear(&err);
    snprintf(path, sizeof path, "%s/twice.json", tmpdir);
    write_text(path, "{\"dt\": 1e-5, \"duration\": 1, \"dt\": 2e-5}");
    assert_int_equal(case_load(path, NULL, 0, &c, &err), TD_ERR_INPUT);
    assert_non_null(strstr(err.msg, "key 'dt' given twice"));
}

static void test_case_roller_drop_loads(void **state)
{
    (void)state;
    if (law_find("penalty") < 0) {
        print_message("roller_drop.json needs the penalty law, not in this build yet: skipped\n");
        skip();
    }
    td_case c;
    td_error err = {0};
    td_status st = case_load("cases/roller_drop.json", NULL, 0, &c, &err);
    if (st != TD_OK) print_error("%s\n", err.msg);
    assert_int_equal(st, TD_OK);
    assert_int_equal(c.body_count, 2);
    const td_case_body *roller = &c.bodies[1];
    assert_true(roller->body.compute_mass);
    assert_close(roller->shapes[0].u.cylinder.radius, 0.1, 1e-15, 0);
    assert_close(roller->shapes[0].u.cylinder.half_length, 0.075, 1e-15, 0);
    assert_close(roller->body.position.z - 0.1, 0.05, 1e-12, 0);  /* dropped from 0.05 m */
    /* the cylinder's local z (its axis) ends up along world y */
    td_vec3 axis = quat_rotate(roller->body.orientation, v3(0, 0, 1));
    assert_close(fabs(axis.y), 1.0, 1e-12, 0);
    assert_int_equal(c.contact_count, 1);
    const td_law_info *law = &td_laws[c.contacts[0].law];
    assert_string_equal(law->name, "penalty");
    for (int i = 0; i < law->desc_count; ++i) {
        double v = *(const double *)((const char *)c.contacts[0].params + law->desc[i].offset);
        if (strcmp(law->desc[i].name, "stiffness") == 0) assert_close(v, 8e6, 1e-15, 0);  /* 8000 N/mm */
        if (strcmp(law->desc[i].name, "damping") == 0) assert_close(v, 1e4, 1e-15, 0);    /* 10 N*s/mm */
        if (strcmp(law->desc[i].name, "friction") == 0) assert_close(v, 0.2, 0, 0);
    }
    assert_int_equal(c.sensor_count, 4);
    assert_int_equal(c.sensors[2].kind, sensor_kind_find("body_angular_velocity"));
    assert_close(((const td_body_sensor_params *)c.sensors[2].params)->axis, TD_AXIS_Y, 0, 0);
    assert_close(c.sensors[3].window_t0, 0.5, 0, 0);
    case_free(&c);
}

/* case_build on cases/roller_drop.json, checked against the closed form of its "why":
   free fall z = z0 - g t^2/2 and x = v0 t before the first touch, and the rolling state that
   Coulomb friction reaches on a flat plate (angular momentum about the contact line conserved):
   v = v0 m r^2 / (m r^2 + I) = 2/3 v0 for a solid cylinder, w = v / r about +y. */
static void test_case_build_roller_drop(void **state)
{
    (void)state;
    td_case c;
    td_error err = {0};
    td_world *w = NULL;
    /* REJECTS twin of the build below: the same case, explicit, with a step above its dt limit */
    const char *too_long[] = {"dt=1 ms", "integrator=explicit"};
    assert_int_equal(case_load("cases/roller_drop.json", too_long, 2, &c, &err), TD_OK);
    assert_int_equal(case_build(&c, &w, &err), TD_ERR_INPUT);
    assert_null(w);
    assert_non_null(strstr(err.msg, "cases/roller_drop.json: dt: 0.001 s is above the safe step"));
    case_free(&c);
    td_error_clear(&err);

    assert_int_equal(case_load("cases/roller_drop.json", NULL, 0, &c, &err), TD_OK);
    td_status st = case_build(&c, &w, &err);
    if (st != TD_OK) print_error("%s\n", err.msg);
    assert_int_equal(st, TD_OK);
    td_body_id roller = world_find_body(w, "roller");
    assert_false(td_body_is_null(roller));
    const double g = 9.81, z0 = 0.15, v0 = 1.0, r = 0.1;
    /* t = 0.05 s, before the touch at sqrt(2*0.05/g) = 0.101 s */
    int n_free = (int)llround(0.05 / c.world.dt);
    for (int i = 0; i < n_free; ++i) assert_int_equal(world_step(w, &err), TD_OK);
    double t = world_time(w);
    assert_close(t, 0.05, 1e-9, 0);
    td_pose p = world_body_pose(w, roller);
    /* symplectic Euler lags the exact fall by g dt t / 2 = 2.5e-5 m here */
    assert_close(p.p.z, z0 - 0.5 * g * t * t, 0, 0.5 * g * c.world.dt * t + 1e-9);
    assert_close(p.p.x, v0 * t, 1e-9, 1e-12);
    int n_end = (int)llround(c.duration / c.world.dt);
    for (int i = n_free; i < n_end; ++i) {
        st = world_step(w, &err);
        if (st != TD_OK) print_error("%s\n", err.msg);
        assert_int_equal(st, TD_OK);
    }
    td_vec3 v = world_body_velocity(w, roller);
    td_vec3 om = world_body_angular_velocity(w, roller);
    p = world_body_pose(w, roller);
    /* rolling reached at 0.17 s after the touch; 2 % covers the penalty depth (m g / k = 45 um
       of effective radius) and the regularised stick-slip of the law */
    assert_close(v.x, 2.0 / 3.0 * v0, 0.02, 0);
    assert_close(om.y, v.x / r, 0.02, 0);
    assert_close(p.p.z, r, 0, 1e-3);  /* resting on the plate */
    world_destroy(w);
    case_free(&c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_case_base_accepted_and_converted),
        cmocka_unit_test(test_case_read_params_defaults_and_bounds),
        cmocka_unit_test(test_case_read_params_exponents),
        cmocka_unit_test(test_case_bad_corpus),
        cmocka_unit_test(test_case_rejects_on_base),
        cmocka_unit_test(test_case_overrides),
        cmocka_unit_test(test_case_malformed_line_column),
        cmocka_unit_test(test_case_roller_drop_loads),
        cmocka_unit_test(test_case_build_roller_drop),
    };
    return cmocka_run_group_tests_name("case", tests, setup, teardown);
}

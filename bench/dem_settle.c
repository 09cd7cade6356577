/* bench/dem_settle.c: the peer scene (see dem_settle.h). */
#include "dem_settle.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "dem/dem.h"

/* Cache file: magic, version, n, the 6 n doubles, and an FNV-1a checksum of those bytes. */
#define SETTLE_MAGIC "tdsettle"
enum { SETTLE_VERSION = 1 };

static uint64_t fnv1a(const void *p, size_t n)
{
    const unsigned char *b = p;
    uint64_t h = 1469598103934665603ull;
    for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
    return h;
}

td_particles *settle_system_create(double l, double h, int threads)
{
    td_particles_spec s = td_particles_spec_default();
    s.dt = 1e-5;
    s.gravity = v3(0, 0, -9.81);
    s.lo = v3(0, 0, 0);
    s.hi = v3(l, l, h);
    s.periodic_x = s.periodic_y = true;
    s.skin = 1e-3;
    s.threads = threads;
    td_particles *ps = particles_create(&s);
    td_error err = {0};
    int m = particles_add_material(ps, &(td_material){2500, 5e6, 0.3});
    /* LIGGGHTS' damping mapping and tangential cap: the law of bench/liggghts/settle.in */
    td_dem_pair_spec pair = {.restitution = 0.5, .friction = 0.5, .damping_mapping = TD_HERTZ_MAPPING_LIGGGHTS,
                             .tangential_cap = TD_TANGENTIAL_CAP_LIGGGHTS};
    particles_set_pair(ps, m, m, &pair, &err);
    dem_add_plane(ps, v3(0, 0, 0), v3(0, 0, 1), m, &err);
    return ps;
}

td_particles *settle_scene_create(const td_settle_bed *bed, int k, int threads)
{
    double L = TD_SETTLE_BASE_L;
    td_particles *ps = settle_system_create(k * L, 0.106, threads);
    td_error err = {0};
    for (int a = 0; a < k; ++a)
        for (int b = 0; b < k; ++b)
            for (int i = 0; i < bed->n; ++i) {
                const double *q = bed->state + 6 * i;
                td_particle_spec p = {.position = v3(q[0] + a * L, q[1] + b * L, q[2]),
                                      .velocity = v3(q[3], q[4], q[5]), .radius = TD_SETTLE_RADIUS};
                particles_add(ps, &p, &err);
            }
    return ps;
}

static bool settle_cache_read(td_settle_bed *bed, const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return false;
    char magic[8];
    int32_t version, n;
    uint64_t sum;
    bool ok = fread(magic, 1, 8, f) == 8 && memcmp(magic, SETTLE_MAGIC, 8) == 0 && fread(&version, 4, 1, f) == 1 &&
              version == SETTLE_VERSION && fread(&n, 4, 1, f) == 1 && n > 0 && n <= 100000000;
    if (ok) {
        bed->state = td_alloc((size_t)n * 6 * sizeof(double));
        ok = fread(bed->state, sizeof(double), (size_t)n * 6, f) == (size_t)n * 6 && fread(&sum, 8, 1, f) == 1 &&
             sum == fnv1a(bed->state, (size_t)n * 6 * sizeof(double));
        if (ok) bed->n = n;
        else {
            td_free(bed->state);
            bed->state = NULL;
        }
    }
    fclose(f);
    if (!ok) fprintf(stderr, "trackdem: bench: ignoring the bad cache file %s\n", path);
    return ok;
}

static void settle_cache_write(const td_settle_bed *bed, const char *path)
{
    char tmp[4200];
    snprintf(tmp, sizeof tmp, "%s.tmp", path);
    FILE *f = fopen(tmp, "wb");
    if (!f) return;
    int32_t version = SETTLE_VERSION, n = bed->n;
    uint64_t sum = fnv1a(bed->state, (size_t)n * 6 * sizeof(double));
    bool ok = fwrite(SETTLE_MAGIC, 1, 8, f) == 8 && fwrite(&version, 4, 1, f) == 1 && fwrite(&n, 4, 1, f) == 1 &&
              fwrite(bed->state, sizeof(double), (size_t)n * 6, f) == (size_t)n * 6 && fwrite(&sum, 8, 1, f) == 1;
    ok = fclose(f) == 0 && ok;
    if (ok) rename(tmp, path);
    else remove(tmp);
}

static td_status settle_csv_read(td_settle_bed *bed, const char *path, td_error *err)
{
    FILE *f = fopen(path, "r");
    if (!f) return td_error_set(err, TD_ERR_INPUT, "%s: cannot open: %s", path, strerror(errno));
    char line[512];
    int cap = TD_SETTLE_BASE_N, n = 0, lineno = 0;
    bed->state = td_alloc((size_t)cap * 6 * sizeof(double));
    while (fgets(line, sizeof line, f)) {
        ++lineno;
        if (line[0] == '#' || line[0] == 'x' || line[0] == '\n') continue;
        double q[7];
        if (sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf", &q[0], &q[1], &q[2], &q[3], &q[4], &q[5], &q[6]) != 7) {
            fclose(f);
            return td_error_set(err, TD_ERR_INPUT, "%s:%d: expected x,y,z,r,vx,vy,vz", path, lineno);
        }
        if (n == cap) {
            cap *= 2;
            bed->state = td_realloc(bed->state, (size_t)cap * 6 * sizeof(double));
        }
        double *s = bed->state + 6 * n++;
        s[0] = q[0], s[1] = q[1], s[2] = q[2], s[3] = q[4], s[4] = q[5], s[5] = q[6];
    }
    fclose(f);
    bed->n = n;
    if (n == 0) return td_error_set(err, TD_ERR_INPUT, "%s: no particles", path);
    return TD_OK;
}

td_particles *settle_lattice_create(int nl, int threads)
{
    const double a = 0.006;
    td_particles *ps = settle_system_create(nl * a, 16 * a + 0.01, threads);
    td_error err = {0};
    uint64_t s = 15485863;
    for (int k = 0; k < 16; ++k)
        for (int j = 0; j < nl; ++j)
            for (int i = 0; i < nl; ++i) {
                double q[3];
                for (int c = 0; c < 3; ++c) {
                    s ^= s >> 12, s ^= s << 25, s ^= s >> 27;
                    q[c] = 0.0004 * (2.0 * (double)((s * 0x2545F4914F6CDD1Dull) >> 11) / 9007199254740992.0 - 1.0);
                }
                td_particle_spec p = {.position = v3((i + 0.5) * a + q[0], (j + 0.5) * a + q[1], (k + 0.5) * a + q[2]),
                                      .radius = TD_SETTLE_RADIUS};
                particles_add(ps, &p, &err);
            }
    return ps;
}

/* bed.in's recipe with our engine: the 40 x 40 lattice, 30 000 steps of 1e-5 s under gravity. */
static void settle_bed_make(td_settle_bed *bed, int threads)
{
    td_particles *ps = settle_lattice_create(40, threads);
    td_error err = {0};
    for (int chunk = 0; chunk < 30; ++chunk) {
        dem_step(ps, 1000, &err);
        fprintf(stderr, "\rtrackdem: bench: settling the bed, %.2f of 0.30 s, KE %.3g J", (chunk + 1) * 0.01,
                particles_kinetic_energy(ps));
    }
    fprintf(stderr, "\n");
    bed->n = particles_count(ps);
    bed->state = td_alloc((size_t)bed->n * 6 * sizeof(double));
    for (int t = 0; t < bed->n; ++t) {
        td_particle_state st;
        particles_get(ps, t, &st);
        double *q = bed->state + 6 * t;
        q[0] = st.position.x, q[1] = st.position.y, q[2] = st.position.z;
        q[3] = st.velocity.x, q[4] = st.velocity.y, q[5] = st.velocity.z;
    }
    particles_destroy(ps);
}

td_status settle_bed_load(td_settle_bed *bed, const char *csv, const char *cache_dir, int threads, td_error *err)
{
    memset(bed, 0, sizeof *bed);
    bool from_csv = csv && csv[0];
    char path[4096] = "";
    if (cache_dir) {
        mkdir(cache_dir, 0777);
        /* one cache file per source: our own recipe, or each csv path */
        unsigned long long key = from_csv ? (unsigned long long)fnv1a(csv, strlen(csv)) : 0ull;
        snprintf(path, sizeof path, "%s/dem-settle-%016llx.bin", cache_dir, key);
        if (settle_cache_read(bed, path)) return TD_OK;
    }
    if (from_csv) {
        if (settle_csv_read(bed, csv, err) != TD_OK) return err->status;
    } else {
        settle_bed_make(bed, threads);
    }
    if (cache_dir) settle_cache_write(bed, path);
    return TD_OK;
}

void settle_bed_free(td_settle_bed *bed)
{
    td_free(bed->state);
    bed->state = NULL;
    bed->n = 0;
}

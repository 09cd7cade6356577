/* tests/fuzz/fuzz_checkpoint.c: the checkpoint reader (src/io/checkpoint.c) and every subsystem's
 * state reader behind it (world, implicit integrator and KLU, DEM grains and lists, continuum soil,
 * sensors: src/cli/run_checkpoint.c) on arbitrary bytes.
 *
 * Four worlds are built once from the checkpoint test cases (tests/ckpt/: the roller, a DEM soil
 * bin, the miner on soil, four plates in islands; paths from $TD_FUZZ_ROOT, else the working
 * folder), and each input is read into all four: the container first (with the build check off, and the checksums off for
 * inputs of even length, so that mutations reach the sections behind them), then every section.
 * A refusal must come with a message; nothing may crash, leak or read out of bounds. With
 * TD_FUZZ_SEED_DIR set (scripts/fuzz.sh), real checkpoints of the four worlds after a few steps
 * are written there first as seeds.
 */
#include "cli/run_checkpoint.h"
#include "core/core.h"
#include "dem/dem.h"
#include "dem/deposit.h"
#include "fuzz_util.h"
#include "io/case.h"
#include "io/case_particles.h"
#include "io/checkpoint.h"
#include "mb/world.h"
#include "sensor/sensor.h"

#include <stdbool.h>

typedef struct fuzz_world {
    td_case c;
    td_world *w;
    td_sensor_set *set;
    bool ok;
} fuzz_world;

enum { FUZZ_WORLDS = 4 };
static fuzz_world worlds[FUZZ_WORLDS];
static const char *const case_files[FUZZ_WORLDS] = {"tests/ckpt/small.json", "tests/ckpt/dem.json", "tests/ckpt/soil.json",
                                                    "tests/ckpt/islands.json"};
/* the roller starts touching the plate, so its seeds have contacts and a Jacobian pattern */
static const char *const roller_set[] = {"bodies[1].position[2]=0.0999"};

/* A soil-bin case's bed, as run_case makes it (deposition; the world owns the grains). Not through
   run_attach_soil: src/cli/run.c links the command table, and with it the bench scenes, which the
   library does not hold. */
static bool fuzz_attach_soil(fuzz_world *f)
{
    const td_case_soil *soil = f->c.soil;
    td_bed bed;
    memset(&bed, 0, sizeof bed);
    td_error err = {0};
    td_particles *ps = deposit_prepare(&soil->deposit, f->c.world.dt, &soil->material, &soil->pair, soil->load_bed,
                                       soil->cut_height, soil->resettle_time, &bed, &err);
    bed_free(&bed);
    if (!ps) return false;
    dem_world_set_particles(f->w, ps);
    return dem_world_attach_body_walls(f->w, world_find_material(f->w, f->c.materials[soil->material_index].name), &err) == TD_OK;
}

static void fuzz_build(int k, const char *root)
{
    fuzz_world *f = &worlds[k];
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", root, case_files[k]);
    td_error err = {0};
    if (case_load(path, k == 0 ? roller_set : NULL, k == 0 ? 1 : 0, &f->c, &err) != TD_OK ||
        case_build(&f->c, &f->w, &err) != TD_OK || case_resolve_sensors(&f->c, f->w, &err) != TD_OK ||
        (f->c.soil && !fuzz_attach_soil(f))) {
        fprintf(stderr, "fuzz_checkpoint: %s: %s (this world is left out)\n", path, err.msg);
        return;
    }
    f->set = sensor_set_create(f->w, f->c.sensors, f->c.sensor_count);
    f->ok = true;
}

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc, (void)argv;
    const char *root = getenv("TD_FUZZ_ROOT") ? getenv("TD_FUZZ_ROOT") : ".";
    const char *dir = getenv("TD_FUZZ_SEED_DIR");
    for (int k = 0; k < FUZZ_WORLDS; ++k) {
        fuzz_build(k, root);
        if (!dir || !worlds[k].ok) continue;
        /* a few steps, so that the seed has histories, a pattern, records */
        fuzz_world *f = &worlds[k];
        td_error err = {0};
        sensor_set_sample(f->set, f->w);
        for (int s = 0; s < (k == 1 ? 20 : 40); ++s) {
            if (world_step(f->w, &err) != TD_OK) break;
            sensor_set_sample(f->set, f->w);
        }
        td_run_position pos = {1234, 0};
        if (run_checkpoint_save(dir, &f->c, k == 0 ? roller_set : NULL, k == 0 ? 1 : 0, f->w, f->set, &pos, &err) == TD_OK) {
            char from[1100], to[1100];
            snprintf(from, sizeof from, "%s/%s", dir, TD_CHECKPOINT_FILE);
            snprintf(to, sizeof to, "%s/seed_%d.tdc", dir, k);
            rename(from, to);
        }
        char prev[1100];
        snprintf(prev, sizeof prev, "%s/%s", dir, TD_CHECKPOINT_PREV_FILE);
        unlink(prev);
    }
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    td_checkpoint ck;
    td_error err = {0};
    bool sums = size % 2 == 1;
    if (checkpoint_parse(data, size, "fuzz.tdc", false, sums, &ck, &err) != TD_OK) {
        if (!err.msg[0]) abort();
        return 0;
    }
    char path[4096];
    char **ov = NULL;
    int count = 0;
    td_error cerr = {0};
    if (run_checkpoint_case(&ck, path, sizeof path, &ov, &count, &cerr) == TD_OK) run_checkpoint_free_overrides(ov, count);
    else if (!cerr.msg[0]) abort();
    for (int k = 0; k < FUZZ_WORLDS; ++k) {
        if (!worlds[k].ok) continue;
        td_error rerr = {0};
        td_run_position pos;
        if (run_checkpoint_restore(&ck, worlds[k].w, worlds[k].set, &pos, &rerr) != TD_OK && !rerr.msg[0])
            abort();
    }
    checkpoint_free(&ck);
    return 0;
}

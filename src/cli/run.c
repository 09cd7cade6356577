/* src/cli/run.c: `trackdem run` and run_case, the one resolved run that sweep and compare reuse.
 *
 * Order matters for the output contract (SPEC 4): the case is loaded, built and checked (dt
 * included) before anything is written, so bad input leaves no files. Then series.csv is written
 * as the run goes (whole rows, flushed about once a second of wall time) and summary.json at the
 * end, also when the run fails, so a failed or killed run leaves valid files.
 *
 * Checkpoints (docs/checkpoints.md): with output.checkpoint_interval the run writes
 * DIR/checkpoint.tdc after the step's rows (flushed first, so the checkpoint's series length is on
 * disk) and at its end. A resumed run (opt->resume) builds the world as a fresh one would, reads
 * the checkpoint into it before any output is touched, cuts series.csv back to the checkpoint's
 * rows and continues the step loop from the checkpoint's step.
 */
#include "run.h"

#include "io/case_analytic.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "core/memory.h"
#include "dem/dem.h"
#include "dem/deposit.h"
#include "io/bed.h"
#include "io/case.h"
#include "io/case_particles.h"
#include "io/output.h"
#include "io/plot.h"
#include "io/vtk.h"
#include "io/vtk_shapes.h"
#include "mb/world.h"
#include "progress.h"
#include "run_checkpoint.h"
#include "terrain/soil.h"

td_run_options td_run_options_default(void)
{
    td_run_options o;
    memset(&o, 0, sizeof o);
    o.write_outputs = true;
    return o;
}

/* the run's --out folder, and the folders above it */
static td_status make_dirs(const char *path, td_error *err)
{
    char what[1100];
    snprintf(what, sizeof what, "--out %s", path);
    return output_make_dirs(path, what, TD_ERR_INPUT, err);
}

static void print_profile(const td_world *w, double wall)
{
    const td_profile *pr = world_profile(w);
    fprintf(stderr, "profile (wall seconds per stage, %lld steps):\n", (long long)world_step_count(w));
    double sum = 0.0;
    for (int i = 0; i < TD_STAGE_COUNT; ++i) sum += pr->seconds[i];
    for (int i = 0; i < TD_STAGE_COUNT; ++i) {
        if (pr->calls[i] == 0) continue;
        fprintf(stderr, "  %-10s %9.4f s  %5.1f %%  %8.3f us/step\n", td_stage_names[i], pr->seconds[i],
                wall > 0 ? 100.0 * pr->seconds[i] / wall : 0.0,
                1e6 * pr->seconds[i] / (double)(pr->calls[i] ? pr->calls[i] : 1));
    }
    fprintf(stderr, "  %-10s %9.4f s  %5.1f %%\n", "other", wall - sum, wall > 0 ? 100.0 * (wall - sum) / wall : 0.0);
}

/* Series columns: one per sensor, plus its low-passed twin when it has a cutoff. */
typedef struct td_columns {
    int count;
    const char **names;
    const char **units;
    char (*storage)[TD_NAME_MAX + 16];
    double *values;
} td_columns;

static td_columns columns_make(const td_sensor_set *set)
{
    td_columns c;
    int n = sensor_set_count(set), k = 0;
    int cap = 2 * n + 1;
    c.names = td_calloc((size_t)cap, sizeof *c.names);
    c.units = td_calloc((size_t)cap, sizeof *c.units);
    c.storage = td_calloc((size_t)cap, sizeof *c.storage);
    c.values = td_calloc((size_t)cap, sizeof *c.values);
    for (int i = 0; i < n; ++i) {
        const td_sensor_spec *s = sensor_set_spec(set, i);
        snprintf(c.storage[k], sizeof c.storage[k], "%s", s->name);
        c.names[k] = c.storage[k];
        c.units[k++] = sensor_set_unit(set, i);
        if (s->cutoff > 0.0) {
            snprintf(c.storage[k], sizeof c.storage[k], "%s_filtered", s->name);
            c.names[k] = c.storage[k];
            c.units[k++] = sensor_set_unit(set, i);
        }
    }
    c.count = k;
    return c;
}

static void columns_fill(td_columns *c, const td_sensor_set *set)
{
    int k = 0;
    for (int i = 0; i < sensor_set_count(set); ++i) {
        c->values[k++] = sensor_set_value(set, i);
        if (sensor_set_spec(set, i)->cutoff > 0.0) c->values[k++] = sensor_set_filtered(set, i);
    }
}

static void columns_free(td_columns *c)
{
    td_free(c->names);
    td_free(c->units);
    td_free(c->storage);
    td_free(c->values);
}

static void collect_result(const td_sensor_set *set, const td_world *w, double wall, td_run_result *r)
{
    r->dt = world_dt(w);
    r->steps = world_step_count(w);
    r->sim_time_s = world_time(w);
    r->wall_s = wall;
    r->rtf = wall > 0.0 ? world_time(w) / wall : 0.0;
    r->threads = omp_get_max_threads();
    r->sensor_count = sensor_set_count(set);
    r->sensors = td_calloc((size_t)(r->sensor_count > 0 ? r->sensor_count : 1), sizeof *r->sensors);
    for (int i = 0; i < r->sensor_count; ++i) {
        const td_sensor_spec *s = sensor_set_spec(set, i);
        td_run_sensor *o = &r->sensors[i];
        snprintf(o->name, sizeof o->name, "%s", s->name);
        snprintf(o->unit, sizeof o->unit, "%s", sensor_set_unit(set, i));
        double t0, t1;
        sensor_set_window(set, i, &t0, &t1);
        o->window_t0 = t0;
        o->window_t1 = t1;
        o->window_detected = s->window_from != TD_WINDOW_TIME || s->window_to != TD_WINDOW_TIME;
        o->stats = sensor_set_stats(set, i, isnan(t0) ? INFINITY : t0, isnan(t1) ? 0.0 : t1);
        o->has_filter = s->cutoff > 0.0;
        o->has_amplitude = s->has_amplitude;
        o->amplitude = sensor_set_amplitude(set, i, t0, t1, &o->amplitude_std_error);
    }
}

static td_status write_summary(const char *dir, const td_case *c, const td_run_result *r, const td_world *w,
                               const char *status, const td_summary_value *values, int value_count, td_error *err)
{
    td_summary_sensor *ss = td_calloc((size_t)(r->sensor_count > 0 ? r->sensor_count : 1), sizeof *ss);
    for (int i = 0; i < r->sensor_count; ++i) {
        ss[i].name = r->sensors[i].name;
        ss[i].unit = r->sensors[i].unit;
        ss[i].stats = r->sensors[i].stats;
        ss[i].has_filter = r->sensors[i].has_filter;
        ss[i].has_amplitude = r->sensors[i].has_amplitude;
        ss[i].amplitude = r->sensors[i].amplitude;
        ss[i].amplitude_std_error = r->sensors[i].amplitude_std_error;
        ss[i].has_window = true;
        ss[i].window_t0 = r->sensors[i].window_t0;
        ss[i].window_t1 = r->sensors[i].window_t1;
        const td_sensor_spec *sp = &c->sensors[i];
        static const char *const edge[TD_WINDOW_EDGE_COUNT] = {"time", "first_contact", "last_separation"};
        ss[i].window_from = edge[sp->window_from];
        ss[i].window_to = edge[sp->window_to];
    }
    td_summary s;
    memset(&s, 0, sizeof s);
    s.case_path = c->path;
    s.case_name = c->name;
    s.params_json = c->params_json;
    s.dt = r->dt;
    s.steps = r->steps;
    s.sim_time_s = r->sim_time_s;
    s.wall_s = r->wall_s;
    s.rtf = r->rtf;
    s.threads = r->threads;
    s.peak_rss_mb = memory_peak_bytes() / TD_MB;
    s.status = status;
    s.integrator = world_integrator_report(w).name;
    s.sensors = ss;
    s.sensor_count = r->sensor_count;
    s.values = values;
    s.value_count = value_count;
    s.profile_s = world_profile(w)->seconds;
    s.profile_names = td_stage_names;
    s.profile_count = TD_STAGE_COUNT;
    char path[1024];
    snprintf(path, sizeof path, "%s/summary.json", dir);
    td_status st = summary_write(path, &s, err);
    td_free(ss);
    return st;
}

/* VTK snapshots for ParaView (SPEC 2.7): DIR/vtk/bodies_NNNNNN.vtu (every shape with a surface,
   tessellated once and placed at body pose * shape pose), DIR/vtk/particles_NNNNNN.vtu when the
   world has DEM soil, and DIR/vtk/run.pvd listing them over time (always complete). */
typedef struct td_snapshots {
    td_pvd *pvd;
    td_mesh *surface;          /* per shape; vertex_count 0 = not drawn */
    td_vtk_mesh_part *parts;
    int64_t every;             /* steps between snapshots */
    int index;
    char dir[1024];
} td_snapshots;

static td_status snapshots_open(td_snapshots *sn, const td_world *w, const char *out_dir, double interval,
                                td_error *err)
{
    memset(sn, 0, sizeof *sn);
    sn->every = (int64_t)llround(interval / world_dt(w));
    if (sn->every < 1) sn->every = 1;
    snprintf(sn->dir, sizeof sn->dir, "%s/vtk", out_dir);
    if (output_make_dirs(sn->dir, sn->dir, TD_ERR_RUNTIME, err) != TD_OK) return err->status;
    char path[1100];
    snprintf(path, sizeof path, "%s/run.pvd", sn->dir);
    if (!(sn->pvd = vtk_pvd_open(path, err))) return err->status;
    int count = world_shape_count(w);
    sn->surface = td_calloc((size_t)(count > 0 ? count : 1), sizeof *sn->surface);
    sn->parts = td_calloc((size_t)(count > 0 ? count : 1), sizeof *sn->parts);
    for (int i = 0; i < count; ++i)
        vtk_shape_surface(world_shape_spec(w, i), world_shape_points(w, i), world_shape_mesh(w, i), &sn->surface[i]);
    return TD_OK;
}

static td_status snapshots_write(td_snapshots *sn, const td_world *w, td_error *err)
{
    int n = 0;
    for (int i = 0; i < world_shape_count(w); ++i) {
        if (sn->surface[i].vertex_count == 0) continue;
        sn->parts[n].mesh = &sn->surface[i];
        sn->parts[n].pose = world_shape_pose(w, i);
        sn->parts[n].body = world_shape_body(w, i);
        ++n;
    }
    char file[64], path[1200];
    if (n > 0) {
        snprintf(file, sizeof file, "bodies_%06d.vtu", sn->index);
        snprintf(path, sizeof path, "%s/%s", sn->dir, file);
        if (vtk_write_meshes(path, sn->parts, n, TD_VTK_RAW, err) != TD_OK ||
            vtk_pvd_add(sn->pvd, world_time(w), 1, file, err) != TD_OK)
            return err->status;
    }
    if (world_particles(w)) {
        snprintf(file, sizeof file, "particles_%06d.vtu", sn->index);
        snprintf(path, sizeof path, "%s/%s", sn->dir, file);
        if (vtk_write_dem(path, world_particles(w), TD_VTK_RAW, err) != TD_OK ||
            vtk_pvd_add(sn->pvd, world_time(w), 0, file, err) != TD_OK)
            return err->status;
    }
    sn->index += 1;
    return TD_OK;
}

/* A resumed run's collection lists the snapshots written before the checkpoint again (their files
   are there: snapshot i was written at step i * every, as snapshots_write names it). */
static td_status snapshots_resume(td_snapshots *sn, const td_world *w, int64_t count, td_error *err)
{
    bool bodies = false;
    for (int i = 0; i < world_shape_count(w); ++i) bodies = bodies || sn->surface[i].vertex_count > 0;
    for (int64_t k = 0; k < count; ++k) {
        double t = (double)(k * sn->every) * world_dt(w);
        char file[64];
        if (bodies) {
            snprintf(file, sizeof file, "bodies_%06d.vtu", (int)k);
            if (vtk_pvd_add(sn->pvd, t, 1, file, err) != TD_OK) return err->status;
        }
        if (world_particles(w)) {
            snprintf(file, sizeof file, "particles_%06d.vtu", (int)k);
            if (vtk_pvd_add(sn->pvd, t, 0, file, err) != TD_OK) return err->status;
        }
    }
    sn->index = (int)count;
    return TD_OK;
}

static void snapshots_close(td_snapshots *sn, const td_world *w)
{
    if (sn->pvd) vtk_pvd_close(sn->pvd);
    for (int i = 0; sn->surface && i < world_shape_count(w); ++i) mesh_free(&sn->surface[i]);
    td_free(sn->surface);
    td_free(sn->parts);
}

/* A soil-bin case: make (or load) the bed and give it to the world, whose body shapes become DEM
   body walls carried by their bodies (a blade, a shoe, a wheel; dem_world.c). The bed's statistics go to
   summary.json's "results". Deposition runs before the timed run, as its own DEM system. */
td_status run_attach_soil(td_case *c, td_world *w, const char *out_dir, bool write_outputs,
                          td_summary_value *values, int *value_count, td_error *err)
{
    const td_case_soil *soil = c->soil;
    /* the grains' world material (case_build has checked that every body shape can be their wall) */
    int grain = world_find_material(w, c->materials[soil->material_index].name);
    td_error werr = {0};
    td_bed bed;
    memset(&bed, 0, sizeof bed);
    td_error derr = {0};
    td_particles *ps = deposit_prepare(&soil->deposit, c->world.dt, &soil->material, &soil->pair, soil->load_bed,
                                       soil->cut_height, soil->resettle_time, &bed, &derr);
    if (!ps) {
        bed_free(&bed);
        /* prefixed with the case as world_finalize's refusals are (io/case_build.c): e.g. the dt check */
        return td_error_set(err, derr.status ? derr.status : TD_ERR_RUNTIME, "%s: %s", c->path,
                            derr.msg[0] ? derr.msg : "the soil bed could not be made");
    }
    dem_world_set_particles(w, ps); /* the world owns it from here on, also on error */
    if (dem_world_attach_body_walls(w, grain, &werr) != TD_OK) {
        bed_free(&bed);
        return td_error_set(err, werr.status, "%s: %s", c->path, werr.msg);
    }
    int n = 0;
    values[n++] = (td_summary_value){"particles", "1", (double)particles_count(ps)};
    values[n++] = (td_summary_value){"bed_porosity", "1", bed.info.porosity};
    values[n++] = (td_summary_value){"bed_coordination", "1", bed.info.coordination};
    values[n++] = (td_summary_value){"bed_settle_time", "s", bed.info.settle_time};
    *value_count = n;
    td_status st = TD_OK;
    if (write_outputs && soil->save_bed[0]) {
        char path[1024];
        snprintf(path, sizeof path, "%s/%s", out_dir, soil->save_bed);
        st = bed_save(path, &bed, err);
    }
    bed_free(&bed);
    return st;
}

td_status run_case(const td_run_options *opt, td_run_result *result, td_error *err)
{
    memset(result, 0, sizeof *result);
    td_case c;
    memset(&c, 0, sizeof c);
    if (case_load(opt->case_path, opt->overrides, opt->override_count, &c, err) != TD_OK) {
        case_free(&c);
        return err->status;
    }
    int threads = opt->threads > 0 ? opt->threads : c.world.threads;
    if (threads > 0) omp_set_num_threads(threads);
    td_world *w = NULL;
    if (case_build(&c, &w, err) != TD_OK || case_resolve_sensors(&c, w, err) != TD_OK) {
        world_destroy(w);
        case_free(&c);
        return err->status;
    }
    if (opt->out_dir)
        snprintf(result->out_dir, sizeof result->out_dir, "%s", opt->out_dir);
    else
        snprintf(result->out_dir, sizeof result->out_dir, "out/%s", c.name);
    td_summary_value values[TD_RUN_VALUES_MAX];
    int value_count = 0;
    if (c.soil) {
        if (opt->write_outputs && c.soil->save_bed[0] && make_dirs(result->out_dir, err) != TD_OK) {
            world_destroy(w);
            case_free(&c);
            return err->status;
        }
        if (run_attach_soil(&c, w, result->out_dir, opt->write_outputs, values, &value_count, err) != TD_OK) {
            world_destroy(w);
            case_free(&c);
            return err->status;
        }
    }

    td_sensor_set *set = sensor_set_create(w, c.sensors, c.sensor_count);
    td_columns cols = columns_make(set);
    td_series *series = NULL;
    char series_path[1024];
    snprintf(series_path, sizeof series_path, "%s/series.csv", result->out_dir);
    /* a resumed run: every state from the checkpoint, before any output is touched (a refusal
       leaves the run's folder as it was) */
    td_run_position resume_at = {0, 0};
    if (opt->resume && (checkpoint_check_case(opt->resume, checkpoint_case_hash(c.params_json), c.path, err) != TD_OK ||
                        run_checkpoint_restore(opt->resume, w, set, &resume_at, err) != TD_OK)) {
        columns_free(&cols);
        sensor_set_destroy(set);
        world_destroy(w);
        case_free(&c);
        return err->status;
    }
    if (opt->write_outputs) {
        if (make_dirs(result->out_dir, err) != TD_OK ||
            !(series = opt->resume ? series_reopen(series_path, cols.count, resume_at.series_bytes, err)
                                   : series_open(series_path, cols.count, cols.names, cols.units, err))) {
            if (!opt->resume) err->status = TD_ERR_INPUT; /* an unwritable --out is bad input: nothing ran */
            columns_free(&cols);
            sensor_set_destroy(set);
            world_destroy(w);
            case_free(&c);
            return err->status;
        }
    }

    /* the run */
    int64_t steps = (int64_t)llround(c.duration / c.world.dt);
    int64_t every = c.output_interval > 0.0 ? (int64_t)llround(c.output_interval / c.world.dt) : 1;
    if (every < 1) every = 1;
    td_snapshots snap;
    memset(&snap, 0, sizeof snap);
    bool vtk = opt->write_outputs && c.vtk_interval > 0.0;
    if (vtk && (snapshots_open(&snap, w, result->out_dir, c.vtk_interval, err) != TD_OK ||
                (opt->resume ? snapshots_resume(&snap, w, resume_at.snapshots, err) : snapshots_write(&snap, w, err)) != TD_OK)) {
        snapshots_close(&snap, w);
        if (series) series_close(series);
        columns_free(&cols);
        sensor_set_destroy(set);
        world_destroy(w);
        case_free(&c);
        return err->status;
    }
    td_progress prog = progress_start(c.duration, opt->quiet);
    double wall0 = td_wall_time(), last_flush = wall0;
    td_status st = TD_OK;
    td_error run_err;
    td_error_clear(&run_err);
    /* checkpoints every checkpoint_interval of simulated time (docs/checkpoints.md) */
    int64_t ckpt_every = c.checkpoint_interval > 0.0 ? (int64_t)llround(c.checkpoint_interval / c.world.dt) : 0;
    if (c.checkpoint_interval > 0.0 && ckpt_every < 1) ckpt_every = 1;
    if (!opt->resume) {  /* a resumed run has its first sample and rows from the checkpoint */
        sensor_set_sample(set, w);
        if (series) {
            columns_fill(&cols, set);
            series_write(series, world_time(w), cols.values);
        }
    }
    td_particles *ps = world_particles(w);
    for (int64_t k = world_step_count(w); k < steps; ++k) {
        /* particle forces are read only by the snapshots: other steps may keep them in cache */
        if (ps) dem_set_forces_needed(ps, vtk && (world_step_count(w) + 1) % snap.every == 0);
        st = world_step(w, &run_err);
        if (st != TD_OK) break;
        double t0 = td_wall_time();
        sensor_set_sample(set, w);
        world_profile_add(w, TD_STAGE_SENSORS, td_wall_time() - t0, 1);
        if (series && (world_step_count(w) % every == 0 || k + 1 == steps)) {
            double t1 = td_wall_time();
            columns_fill(&cols, set);
            series_write(series, world_time(w), cols.values);
            if (t1 - last_flush > 1.0) {
                series_flush(series);
                last_flush = t1;
            }
            world_profile_add(w, TD_STAGE_OUTPUT, td_wall_time() - t1, 1);
        }
        if (vtk && world_step_count(w) % snap.every == 0) {
            double t2 = td_wall_time();
            st = snapshots_write(&snap, w, &run_err);
            world_profile_add(w, TD_STAGE_OUTPUT, td_wall_time() - t2, 0);
            if (st != TD_OK) break;
        }
        /* and at the end: the final state, which a resumed run reproduces byte for byte */
        if (series && ckpt_every > 0 && (world_step_count(w) % ckpt_every == 0 || k + 1 == steps)) {
            double t3 = td_wall_time();
            td_run_position at = {series_bytes(series), snap.index};
            st = run_checkpoint_save(result->out_dir, &c, opt->overrides, opt->override_count, w, set, &at, &run_err);
            world_profile_add(w, TD_STAGE_OUTPUT, td_wall_time() - t3, 0);
            if (st != TD_OK) break;
        }
        progress_update(&prog, world_time(w), world_step_count(w));
    }
    snapshots_close(&snap, w);
    progress_finish(&prog, world_time(w), world_step_count(w));
    double wall = td_wall_time() - wall0;
    collect_result(set, w, wall, result);

    if (series) series_close(series);
    if (opt->write_outputs) {
        char status[1100];
        if (st == TD_OK)
            snprintf(status, sizeof status, "ok");
        else
            snprintf(status, sizeof status, "failed: %s", run_err.msg);
        td_error werr;
        td_error_clear(&werr);
        /* a case that names one TCPCA group (a weeder row) reports that row's TCPCA: Table 2's
           V^2 / H_R and eq 2's 2 V^2 / H_R (docs/analytic-tcpca.md) */
        if (c.analytic && c.analytic->group_count == 1 && value_count + 2 <= TD_RUN_VALUES_MAX) {
            td_tcpca_result tr = tcpca_evaluate(&c.analytic->tcpca, &c.analytic->groups[0]);
            values[value_count++] = (td_summary_value){"tcpca_table2", "m/s^2", tr.a_c_table};
            values[value_count++] = (td_summary_value){"tcpca_eq2", "m/s^2", tr.a_c_eq2};
        }
        td_contact_stats cs = world_contact_stats(w);
        if (cs.point_steps > 0 && value_count + 2 <= TD_RUN_VALUES_MAX) {
            double n = (double)cs.point_steps;
            values[value_count++] = (td_summary_value){"contact_damping_limited_fraction", "1",
                                                       (double)cs.damping_limited / n};
            values[value_count++] = (td_summary_value){"contact_friction_limited_fraction", "1",
                                                       (double)cs.friction_limited / n};
        }
        const td_soil *soil = world_terrain(w);
        if (soil && value_count + 2 <= TD_RUN_VALUES_MAX) {
            /* how deep the machine went, beside the bound a deeper node would have stopped it at */
            values[value_count++] = (td_summary_value){"soil_plastic_sinkage_max", "m", soil_max_plastic_sinkage(soil)};
            values[value_count++] = (td_summary_value){"soil_plastic_sinkage_bound", "m", soil_sinkage_bound(soil)};
        }
        td_integrator_report ir = world_integrator_report(w);
        if (ir.is_implicit_active && value_count + 16 <= TD_RUN_VALUES_MAX) {
            values[value_count++] = (td_summary_value){"integrator_substeps", "1", (double)ir.substeps};
            values[value_count++] = (td_summary_value){"integrator_rejected_events", "1", (double)ir.rejected_events};
            values[value_count++] = (td_summary_value){"integrator_rejected_newton", "1", (double)ir.rejected_newton};
            values[value_count++] = (td_summary_value){"integrator_iterations", "1", (double)ir.iterations};
            values[value_count++] = (td_summary_value){"integrator_jacobians", "1", (double)ir.jacobians};
            values[value_count++] = (td_summary_value){"integrator_pattern_shrinks", "1", (double)ir.pattern_shrinks};
            values[value_count++] = (td_summary_value){"integrator_islands", "1", (double)ir.islands};
            if (ir.island_merges > 0)
                values[value_count++] = (td_summary_value){"integrator_island_merges", "1", (double)ir.island_merges};
            values[value_count++] = (td_summary_value){"integrator_smallest_substep", "s", ir.smallest_substep};
            values[value_count++] = (td_summary_value){"integrator_max_correction", "m/s", ir.max_correction};
            values[value_count++] = (td_summary_value){"integrator_tolerance", "m/s", ir.tolerance};
            if (ir.error_tolerance > 0.0) {
                values[value_count++] = (td_summary_value){"integrator_error_tolerance", "m/s", ir.error_tolerance};
                values[value_count++] = (td_summary_value){"integrator_rejected_error", "1", (double)ir.rejected_error};
                values[value_count++] = (td_summary_value){"integrator_max_error", "m/s", ir.max_error};
            }
            if (ir.soil_evaluations > 0)
                values[value_count++] = (td_summary_value){"integrator_soil_evaluations", "1", (double)ir.soil_evaluations};
            if (isfinite(ir.explicit_limit))
                values[value_count++] = (td_summary_value){"explicit_step_limit", "s", ir.explicit_limit};
        }
        if (write_summary(result->out_dir, &c, result, w, status, values, value_count, &werr) != TD_OK && st == TD_OK) {
            st = werr.status;
            run_err = werr;
        }
        if (st == TD_OK) {
            double *t0 = td_calloc((size_t)(result->sensor_count + 1), sizeof *t0);
            double *t1 = td_calloc((size_t)(result->sensor_count + 1), sizeof *t1);
            for (int i = 0; i < result->sensor_count; ++i) {
                t0[i] = result->sensors[i].window_t0;
                t1[i] = result->sensors[i].window_t1;
            }
            plot_sensors(result->out_dir, series_path, set, t0, t1);
            td_free(t0);
            td_free(t1);
        }
    }
    if (opt->profile) print_profile(w, wall);
    if (st != TD_OK) *err = run_err;
    columns_free(&cols);
    sensor_set_destroy(set);
    world_destroy(w);
    case_free(&c);
    return st;
}

void run_result_free(td_run_result *r)
{
    td_free(r->sensors);
    r->sensors = NULL;
    r->sensor_count = 0;
}

static void run_help(FILE *f)
{
    fprintf(f,
            "usage: trackdem run CASE.json [--out DIR] [--threads N] [--set key.path=value]... [--profile] [--quiet]\n"
            "       trackdem run --resume DIR [CASE.json [--set ...]] [--threads N] [--profile] [--quiet]\n\n"
            "Runs a case and writes into DIR (default out/<case name>):\n"
            "  summary.json  the case as run, dt, steps, simulated and wall time, real-time factor, threads, and\n"
            "                min/max/mean/rms of every sensor over its window\n"
            "  series.csv    every sensor over time (header: name [unit]), written as the run goes\n"
            "  plots/*.png   one plot per sensor (when gnuplot is installed)\n"
            "  checkpoint.tdc  with \"output\": {\"checkpoint_interval\": ...}: the run's state, for --resume\n\n"
            "  --out DIR        output folder\n"
            "  --threads N      OpenMP threads (results are identical for any N)\n"
            "  --set a.b=value  override a case value before it is read, e.g. --set dt=\"2e-5 s\"\n"
            "                   or --set bodies[1].mass=30 (repeatable)\n"
            "  --profile        print the wall time spent per stage\n"
            "  --quiet          no progress line\n"
            "  --resume DIR     continue the run in DIR from its last checkpoint (DIR/checkpoint.tdc, written\n"
            "                   every \"output\": {\"checkpoint_interval\": \"...\"} of simulated time); the\n"
            "                   case and --set come from the checkpoint (or give them: they must be the same).\n"
            "                   The finished run's series.csv, final state and sensor statistics are bit-identical\n"
            "                   to an uninterrupted run's. A checkpoint of another build or case, truncated or\n"
            "                   corrupt is refused (exit 2, saying why) and nothing in DIR is changed; DIR/\n"
            "                   checkpoint.prev.tdc (the one before) can be given as --resume FILE\n\n"
            "exit codes: 0 success, 1 runtime failure (instability, NaN), 2 bad input (nothing written)\n");
}

int cmd_run(int argc, char **argv)
{
    td_run_options opt = td_run_options_default();
    const char **sets = td_calloc((size_t)argc + 1, sizeof *sets);
    int nsets = 0, rc = TD_EXIT_OK;
    const char *resume_arg = NULL;
    td_checkpoint ck;
    memset(&ck, 0, sizeof ck);
    char **saved_sets = NULL;
    int saved_count = 0;
    char resume_dir[1024], case_path[4096];
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        if (cli_is_help(a)) {
            run_help(stdout);
            td_free(sets);
            return TD_EXIT_OK;
        } else if (strcmp(a, "--out") == 0 && i + 1 < argc) {
            opt.out_dir = argv[++i];
        } else if (strcmp(a, "--threads") == 0 && i + 1 < argc) {
            if (!cli_parse_int(argv[++i], &opt.threads) || opt.threads < 1) {
                rc = cli_usage_error("--threads: expected a positive whole number, got '%s'", argv[i]);
                goto done;
            }
        } else if (strcmp(a, "--set") == 0 && i + 1 < argc) {
            sets[nsets++] = argv[++i];
        } else if (strcmp(a, "--profile") == 0) {
            opt.profile = true;
        } else if (strcmp(a, "--quiet") == 0) {
            opt.quiet = true;
        } else if (strcmp(a, "--resume") == 0 && i + 1 < argc) {
            resume_arg = argv[++i];
        } else if (a[0] == '-') {
            rc = cli_usage_error("run: unknown or incomplete option '%s' (see 'trackdem run --help')", a);
            goto done;
        } else if (!opt.case_path) {
            opt.case_path = a;
        } else {
            rc = cli_usage_error("run: one case at a time, got '%s' and '%s'", opt.case_path, a);
            goto done;
        }
    }
    opt.overrides = sets;
    opt.override_count = nsets;
    if (resume_arg) {
        /* the checkpoint is read and checked before anything else: a refusal changes nothing */
        td_error rerr;
        td_error_clear(&rerr);
        char ck_path[1100];
        if (opt.out_dir) {
            rc = cli_usage_error("run: --resume continues the run in its own folder: --out cannot go with it");
            goto done;
        }
        if (run_checkpoint_locate(resume_arg, ck_path, sizeof ck_path, resume_dir, sizeof resume_dir, &rerr) != TD_OK ||
            checkpoint_open(ck_path, &ck, &rerr) != TD_OK ||
            run_checkpoint_case(&ck, case_path, sizeof case_path, &saved_sets, &saved_count, &rerr) != TD_OK) {
            rc = cli_usage_error("%s", rerr.msg);
            goto done;
        }
        if (!opt.case_path) {  /* the case as the checkpoint's run was started */
            opt.case_path = case_path;
            opt.overrides = (const char *const *)saved_sets;
            opt.override_count = saved_count;
        }
        opt.out_dir = resume_dir;
        opt.resume = &ck;
    }
    if (!opt.case_path) {
        rc = cli_usage_error("run: missing CASE.json (see 'trackdem run --help')");
        goto done;
    }
    {
        td_error err;
        td_error_clear(&err);
        td_run_result r;
        td_status st = run_case(&opt, &r, &err);
        if (st == TD_ERR_INPUT) {
            rc = cli_usage_error("%s", err.msg);
        } else if (st != TD_OK) {
            fprintf(stderr, "trackdem: error: %s\n", err.msg);
            fprintf(stderr, "trackdem: outputs up to the failure are in %s\n", r.out_dir);
            rc = TD_EXIT_RUNTIME;
        } else if (!opt.quiet) {
            fprintf(stderr, "trackdem: %lld steps of %.3g s, %.4g s simulated in %.3g s (real-time factor %.3g, %d threads)\n",
                    (long long)r.steps, r.dt, r.sim_time_s, r.wall_s, r.rtf, r.threads);
            printf("%s/summary.json\n%s/series.csv\n", r.out_dir, r.out_dir);
        }
        run_result_free(&r);
    }
done:
    td_free(sets);
    checkpoint_free(&ck);
    run_checkpoint_free_overrides(saved_sets, saved_count);
    return rc;
}

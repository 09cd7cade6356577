/* src/study/compare.c: `trackdem compare CASE.json... [--out DIR] [--set ...] [--threads N] [--quiet]`
 * (issue 5 §3, SPEC 2.8, docs/compare.md).
 *
 * Three passes, so that bad input writes nothing (SPEC 4):
 *  1. every input is read: a sweep file becomes one case per run of its design (the base case
 *     with the run's --set), a case file one case; each case's analytic model is evaluated (the
 *     numbers are cheap) and, when it has something to run, the case is loaded and its sensors
 *     checked against what the model needs. Any problem: exit 2, nothing written.
 *  2. every case with a resolved part runs through run_case (src/cli/run.h): its outputs land in DIR
 *     (one case) or DIR/<case name> (several; DIR/runs/run_NNN for a sweep's runs), and its
 *     statistics are read back from the summary.json it wrote. With --jobs N the runs are N
 *     `trackdem run` processes at a time (compare_run_jobs), the rows made afterwards in case order.
 *  3. compare.csv, the table on stdout and the overlay plots.
 * A failed run does not stop the others: its rows say "failed: ..." and the exit code is 1.
 */
#include "compare.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "cli/cli.h"
#include "cli/run.h"
#include "io/case.h"
#include "io/compare_case.h"
#include "io/output.h"
#include "io/sweep_file.h"
#include "mb/world.h"

extern char **environ;  /* the runs of --jobs get this process's environment (OMP_*, TRACKDEM_*) */

/* Strings made here (a sweep run's overrides), freed at the end. */
typedef struct td_compare_pool {
    char **s;
    int count, capacity;
} td_compare_pool;

static const char *pool_add(td_compare_pool *p, const char *s)
{
    TD_RESERVE(p->s, p->capacity, p->count + 1);
    return p->s[p->count++] = td_strdup(s);
}

static void pool_free(td_compare_pool *p)
{
    for (int i = 0; i < p->count; ++i) td_free(p->s[i]);
    td_free(p->s);
}

typedef struct td_compare_job {
    td_compare_case *cases;
    int count, capacity;
    td_compare_pool pool;
} td_compare_job;

static td_compare_case *job_add(td_compare_job *j, const char *path, const char *name,
                                const td_compare_options *opt, int extra)
{
    TD_RESERVE(j->cases, j->capacity, j->count + 1);
    td_compare_case *c = &j->cases[j->count++];
    memset(c, 0, sizeof *c);
    snprintf(c->path, sizeof c->path, "%s", path);
    snprintf(c->name, sizeof c->name, "%s", name);
    c->overrides = td_calloc((size_t)(opt->override_count + extra + 1), sizeof *c->overrides);
    for (int i = 0; i < opt->override_count; ++i) c->overrides[c->override_count++] = opt->overrides[i];
    return c;
}

static void job_free(td_compare_job *j)
{
    for (int i = 0; i < j->count; ++i) td_free(j->cases[i].overrides);
    td_free(j->cases);
    pool_free(&j->pool);
}

/* Which models a case names and whether it has something to run. */
static td_status case_setup(td_compare_case *c, td_error *err)
{
    td_compare_probe pr;
    if (compare_case_probe(c->path, &pr, err) != TD_OK) return err->status;
    if (pr.is_sweep)
        return td_error_set(err, TD_ERR_INPUT, "%s: a sweep's \"case\" must be a case file, not another sweep", c->path);
    c->models[TD_COMPARE_TCPCA] = pr.has_tcpca;
    c->models[TD_COMPARE_HARVESTER] = pr.has_harvester;
    c->models[TD_COMPARE_TENSION] = pr.has_tension;
    c->has_resolved = pr.has_resolved && !c->analytic_sweep;
    if (!pr.has_tcpca && !pr.has_harvester && !pr.has_tension)
        return td_error_set(err, TD_ERR_INPUT,
                            "%s: analytic: compare needs the case's analytic model: an \"analytic\" section with "
                            "\"tcpca\" (weeder), \"harvester\" or \"tension\" (miner); this case has none",
                            c->path);
    if (compare_case_analytic(c, err) != TD_OK) return err->status;
    if (!c->has_resolved) return TD_OK;
    /* the case as the run will read it: bad input and missing sensors now, before anything runs */
    td_case *cs = td_calloc(1, sizeof *cs);
    struct td_world *w = NULL;
    td_status st = case_load(c->path, c->overrides, c->override_count, cs, err);
    /* built too: the dt check and the names of a vehicle's parts are known only then */
    if (st == TD_OK) st = case_build(cs, &w, err);
    if (st == TD_OK) st = case_resolve_sensors(cs, w, err);
    world_destroy(w);
    if (st == TD_OK) {
        snprintf(c->name, sizeof c->name, "%s", cs->name);
        const char **names = td_calloc((size_t)cs->sensor_count + 1, sizeof *names);
        for (int i = 0; i < cs->sensor_count; ++i) names[i] = cs->sensors[i].name;
        st = compare_case_check_sensors(c, names, cs->sensor_count, err);
        td_free(names);
    }
    case_free(cs);
    td_free(cs);
    return st;
}

/* One input: a case file, or a sweep file whose runs each become a case. */
static td_status input_add(td_compare_job *j, const char *path, const td_compare_options *opt, td_error *err)
{
    td_compare_probe pr;
    if (compare_case_probe(path, &pr, err) != TD_OK) return err->status;
    if (!pr.is_sweep) {
        td_compare_case *c = job_add(j, path, pr.name, opt, 0);
        return case_setup(c, err);
    }
    td_sweep_spec s;
    memset(&s, 0, sizeof s);
    if (sweep_file_load(path, &s, err) != TD_OK) {
        sweep_file_free(&s);
        return err->status;
    }
    td_status st = TD_OK;
    int nf = s.factor_count;
    for (int r = 0; r < s.design.run_count && st == TD_OK; ++r) {
        char name[TD_NAME_MAX];
        snprintf(name, sizeof name, "%.40s_run_%03d", s.name, r + 1);
        td_compare_case *c = job_add(j, s.case_path, name, opt, nf * TD_SWEEP_KEYS_MAX);
        c->analytic_sweep = s.mode == TD_SWEEP_ANALYTIC;
        int no = 0;
        char **ov = sweep_run_overrides(&s, r, &no);
        for (int k = 0; k < no; ++k) c->overrides[c->override_count++] = pool_add(&j->pool, ov[k]);
        sweep_run_overrides_free(ov, no);
        st = case_setup(c, err);
        snprintf(c->name, sizeof c->name, "%s", name);   /* the run, not the base case */
        snprintf(c->out_dir, sizeof c->out_dir, "runs/run_%03d", r + 1);
    }
    sweep_file_free(&s);
    return st;
}

static td_status make_dir(const char *path, td_error *err)
{
    char what[1100];
    snprintf(what, sizeof what, "--out %s", path);
    return output_make_dirs(path, what, TD_ERR_INPUT, err);
}

/* The rows of one case from its summary (or the reason there is no resolved number). Returns
   TD_ERR_INPUT when a statistic the comparison needs is not in the summary. */
static td_status case_rows(const td_compare_case *c, const td_compare_summary *sum, const char *why_none,
                           td_compare_table *t, td_error *err)
{
    td_status st = TD_OK;
    for (int i = 0; i < td_compare_metric_count; ++i) {
        const td_compare_metric *m = &td_compare_metrics[i];
        if (!c->models[m->model]) continue;
        double v = NAN;
        char status[320] = "ok";
        if (why_none) {
            snprintf(status, sizeof status, "%.*s", (int)sizeof status - 1, why_none);
        } else if (!compare_summary_stat(sum, m->sensor, m->stat, &v)) {
            bool filtered = strstr(m->stat, "_filtered") != NULL;
            if (!compare_summary_has_sensor(sum, m->sensor))
                snprintf(status, sizeof status, "no resolved number: the case has no sensor '%s'", m->sensor);
            else if (filtered)
                snprintf(status, sizeof status, "no resolved number: sensor '%s' has no low-pass filter (cutoff)",
                         m->sensor);
            else
                snprintf(status, sizeof status, "no resolved number: summary.json has no %s of sensor '%s'", m->stat,
                         m->sensor);
            /* a filter is optional; a statistic the comparison rests on is not */
            if (!filtered && m->required) {
                td_error_set(err, TD_ERR_INPUT,
                             "%s: sensors: '%s' gives no '%s' in summary.json, which compare needs for %s%s", c->path,
                             m->sensor, m->stat, m->metric,
                             strcmp(m->stat, "amplitude") == 0 ? " (define an amplitude for the sensor)" : "");
                st = TD_ERR_INPUT;
            }
            v = NAN;
        } else if (!isfinite(v)) {
            snprintf(status, sizeof status, "no resolved number: %s of '%s' is not finite", m->stat, m->sensor);
        }
        compare_table_add(t, c->name, m->metric, c->analytic[i], v, m->unit, status);
    }
    return st;
}

/* "rear_roller_az [2.93, 3.71] s (first_contact .. last_separation)" for each sensor compared: the
   statistics mean little without the window they are over. */
static void case_note(td_compare_case *c, const td_compare_summary *sum)
{
    size_t n = 0;
    for (int i = 0; i < td_compare_metric_count; ++i) {
        const td_compare_metric *m = &td_compare_metrics[i];
        if (!c->models[m->model] || strstr(c->note, m->sensor)) continue;
        const td_compare_window *w = compare_summary_window(sum, m->sensor);
        if (!w) continue;
        n = strlen(c->note);
        snprintf(c->note + n, sizeof c->note - n, "%s%s [%.4g, %.4g] s (%s .. %s)", n ? ", " : "", w->sensor, w->t0,
                 w->t1, w->from, w->to);
    }
}

/* The rows of case c once its resolved run into dir has ended with st (msg: why, when it failed);
   returns the exit code it contributes. The same for a run in this process and for one of --jobs. */
static int case_finish(td_compare_case *c, const char *dir, td_status st, const char *msg, td_compare_table *t)
{
    td_error err;
    td_error_clear(&err);
    if (st == TD_ERR_INPUT) {
        fprintf(stderr, "trackdem: error: %s\n", msg);
        return TD_EXIT_INPUT;
    }
    if (st != TD_OK) {
        char why[1200];
        snprintf(why, sizeof why, "failed: %.1100s", msg);
        fprintf(stderr, "trackdem: error: %s: the resolved run failed: %s (outputs up to the failure in %s)\n", c->path,
                msg, dir);
        case_rows(c, NULL, why, t, &err);
        return TD_EXIT_RUNTIME;
    }
    char path[1200];
    snprintf(path, sizeof path, "%s/summary.json", dir);
    td_compare_summary sum;
    if (compare_summary_load(path, &sum, &err) != TD_OK) {
        char why[1100];
        snprintf(why, sizeof why, "failed: %s", err.msg);
        fprintf(stderr, "trackdem: error: %s\n", err.msg);
        td_error_clear(&err);
        case_rows(c, NULL, why, t, &err);
        return TD_EXIT_RUNTIME;
    }
    int rc = TD_EXIT_OK;
    case_note(c, &sum);
    if (case_rows(c, &sum, NULL, t, &err) != TD_OK) {
        fprintf(stderr, "trackdem: error: %s\n", err.msg);
        rc = TD_EXIT_INPUT;
    }
    /* how the resolved side was integrated: the step, and for the implicit integrator its
       convergence residual and the share of substeps it redid (docs/integrator.md) */
    char how[64];
    snprintf(how, sizeof how, "integrator %s", sum.integrator[0] ? sum.integrator : "?");
    compare_table_add(t, c->name, "resolved_step", NAN, sum.dt, "s", how);
    if (!isnan(sum.max_correction))
        compare_table_add(t, c->name, "newton_max_correction", NAN, sum.max_correction, "m/s", how);
    if (!isnan(sum.redone)) compare_table_add(t, c->name, "substeps_redone", NAN, sum.redone, "1", how);
    compare_summary_free(&sum);
    return rc;
}

/* The rows of a case without a resolved run. */
static void case_no_run(const td_compare_case *c, td_compare_table *t)
{
    td_error err;
    td_error_clear(&err);
    char why[900];
    if (c->analytic_sweep)
        snprintf(why, sizeof why, "no resolved run: the sweep is analytic (\"mode\": \"analytic\": its factors "
                 "set only the model)");
    else
        snprintf(why, sizeof why, "no resolved run: %s has only an analytic section", c->path);
    case_rows(c, NULL, why, t, &err);
}

/* Runs case c into dir in this process and adds its rows; returns the exit code it contributes. */
static int case_run(td_compare_case *c, const char *dir, const td_compare_options *opt, td_compare_table *t)
{
    if (!c->has_resolved) {
        case_no_run(c, t);
        return TD_EXIT_OK;
    }
    td_error err;
    td_error_clear(&err);
    td_run_options ro = td_run_options_default();
    ro.case_path = c->path;
    ro.overrides = c->overrides;
    ro.override_count = c->override_count;
    ro.out_dir = dir;
    ro.threads = opt->threads;
    ro.quiet = opt->quiet;
    td_run_result res;
    td_status st = run_case(&ro, &res, &err);
    run_result_free(&res);
    return case_finish(c, dir, st, err.msg, t);
}

/* ---- --jobs: the resolved runs as `trackdem run` processes, N at a time ---------------------- */

/* A vehicle is one island and its Newton steps are too fine-grained for a second core on these
   machines (docs/integrator.md), so on two cores two rows at a time are what halves a table's
   wall time. Each run is this binary's own `run` command (the code path run_case is), with its
   stdout and stderr in DIR/run.log; the table is made afterwards in case order from the
   summaries, so it is the same as one run after another gives. */
typedef struct td_compare_child {
    pid_t pid;      /* 0: not started (no resolved run, or never reached) */
    td_status st;   /* how it ended */
    char msg[1100]; /* why it failed: its "trackdem: error: " line */
    char log[600];  /* DIR/run.log: its stdout and stderr */
    bool done;
} td_compare_child;

/* The message of a failed child: the first "trackdem: error: " line of its log. */
static void child_message(int code, td_compare_child *ch)
{
    static const char tag[] = "trackdem: error: ";
    snprintf(ch->msg, sizeof ch->msg, "the run exited with status %d (its messages: %s)", code, ch->log);
    FILE *f = fopen(ch->log, "r");
    if (!f) return;
    char line[1000];
    while (fgets(line, sizeof line, f)) {
        if (strncmp(line, tag, sizeof tag - 1) != 0) continue;
        line[strcspn(line, "\n")] = 0;
        snprintf(ch->msg, sizeof ch->msg, "%s", line + sizeof tag - 1);
        break;
    }
    fclose(f);
}

static pid_t child_spawn(const td_compare_case *c, const char *dir, const char *log, const td_compare_options *opt,
                         td_error *err)
{
    char exe[4096];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n <= 0) {
        td_error_set(err, TD_ERR_RUNTIME, "--jobs: cannot find this program (/proc/self/exe) to start the runs");
        return -1;
    }
    exe[n] = 0;
    char threads[32];
    snprintf(threads, sizeof threads, "%d", opt->threads);
    const char **argv = td_calloc((size_t)(10 + 2 * c->override_count), sizeof *argv);
    int a = 0;
    argv[a++] = exe, argv[a++] = "run", argv[a++] = c->path, argv[a++] = "--out", argv[a++] = dir, argv[a++] = "--quiet";
    if (opt->threads > 0) argv[a++] = "--threads", argv[a++] = threads;
    for (int i = 0; i < c->override_count; ++i) argv[a++] = "--set", argv[a++] = c->overrides[i];
    argv[a] = NULL;
    /* without --threads (and without the user's own OMP_NUM_THREADS) the runs share the cores:
       OMP_NUM_THREADS = cores / jobs, at least 1, which a case's own "threads" still overrides */
    int ne = 0;
    while (environ[ne]) ++ne;
    char **envp = td_calloc((size_t)ne + 2, sizeof *envp);
    for (int i = 0; i < ne; ++i) envp[i] = environ[i];
    char omp[48];
    if (opt->threads <= 0 && !getenv("OMP_NUM_THREADS")) {
        int cores = 1;
#ifdef _OPENMP
        cores = omp_get_num_procs();
#endif
        int each = cores / opt->jobs;
        snprintf(omp, sizeof omp, "OMP_NUM_THREADS=%d", each > 0 ? each : 1);
        envp[ne++] = omp;
    }
    envp[ne] = NULL;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    pid_t pid = -1;
    int e = posix_spawn(&pid, exe, &fa, NULL, (char *const *)argv, envp);
    posix_spawn_file_actions_destroy(&fa);
    td_free(envp);
    td_free(argv);
    if (e != 0) {
        td_error_set(err, TD_ERR_RUNTIME, "--jobs: could not start '%s run %s': %s", exe, c->path, strerror(e));
        return -1;
    }
    return pid;
}

/* Every case's run, opt->jobs at a time; then the rows in case order. Returns the exit code. */
static int compare_run_jobs(td_compare_job *job, const td_compare_options *opt, td_compare_table *t)
{
    td_compare_child *ch = td_calloc((size_t)job->count, sizeof *ch);
    int next = 0, running = 0, finished = 0, resolved = 0, rc = TD_EXIT_OK;
    bool stop = false;
    for (int i = 0; i < job->count; ++i) resolved += job->cases[i].has_resolved;
    double t0 = td_wall_time();
    for (;;) {
        while (!stop && running < opt->jobs && next < job->count) {
            td_compare_case *c = &job->cases[next];
            td_compare_child *k = &ch[next++];
            if (!c->has_resolved) continue;
            td_error err;
            td_error_clear(&err);
            snprintf(k->log, sizeof k->log, "%.512s/run.log", c->out_dir);
            if (make_dir(c->out_dir, &err) != TD_OK || (k->pid = child_spawn(c, c->out_dir, k->log, opt, &err)) < 0) {
                k->pid = 0, k->done = true, k->st = err.status == TD_ERR_INPUT ? TD_ERR_INPUT : TD_ERR_RUNTIME;
                snprintf(k->msg, sizeof k->msg, "%s", err.msg);
                if (k->st == TD_ERR_INPUT) stop = true;
                continue;
            }
            running++;
            if (!opt->quiet) fprintf(stderr, "trackdem: compare: started %s (%s)\n", c->path, c->out_dir);
        }
        if (running == 0) break;
        int ws = 0;
        pid_t pid = waitpid(-1, &ws, 0);
        if (pid < 0) break;
        int i = 0;
        while (i < job->count && ch[i].pid != pid) ++i;
        if (i == job->count) continue;  /* not one of ours */
        td_compare_child *k = &ch[i];
        const td_compare_case *c = &job->cases[i];
        running--, finished++;
        k->done = true;
        if (WIFEXITED(ws) && WEXITSTATUS(ws) == TD_EXIT_OK) {
            k->st = TD_OK;
        } else if (WIFEXITED(ws)) {
            k->st = WEXITSTATUS(ws) == TD_EXIT_INPUT ? TD_ERR_INPUT : TD_ERR_RUNTIME;
            child_message(WEXITSTATUS(ws), k);
            if (k->st == TD_ERR_INPUT) stop = true;  /* the other cases would meet it too */
        } else {
            k->st = TD_ERR_RUNTIME;
            snprintf(k->msg, sizeof k->msg, "the run was stopped by signal %d (its messages: %s)",
                     WIFSIGNALED(ws) ? WTERMSIG(ws) : 0, k->log);
        }
        if (!opt->quiet)
            fprintf(stderr, "trackdem: compare %d/%d: %s %s after %.1f s\n", finished, resolved, c->path,
                    k->st == TD_OK ? "done" : "failed", td_wall_time() - t0);
    }
    for (int i = 0; i < job->count; ++i) {
        td_compare_case *c = &job->cases[i];
        int r = TD_EXIT_OK;
        if (!c->has_resolved) case_no_run(c, t);
        else if (ch[i].done) r = case_finish(c, c->out_dir, ch[i].st, ch[i].msg, t);
        if (r > rc) rc = r;
    }
    td_free(ch);
    return rc;
}

int compare_main(const td_compare_options *opt)
{
    td_compare_job job;
    memset(&job, 0, sizeof job);
    td_error err;
    td_error_clear(&err);
    int rc = TD_EXIT_OK;
    for (int i = 0; i < opt->input_count; ++i) {
        if (input_add(&job, opt->inputs[i], opt, &err) != TD_OK) {
            fprintf(stderr, "trackdem: error: %s\n", err.msg);
            job_free(&job);
            return err.status == TD_ERR_RUNTIME ? TD_EXIT_RUNTIME : TD_EXIT_INPUT;
        }
    }
    /* one name per case: it keys the rows and names the case's folder */
    for (int i = 0; i < job.count; ++i) {
        char base[52];
        snprintf(base, sizeof base, "%.50s", job.cases[i].name);
        for (int k = 0, dup = 1; k < i; ++k)
            if (strcmp(job.cases[k].name, job.cases[i].name) == 0) {
                snprintf(job.cases[i].name, sizeof job.cases[i].name, "%s_%d", base, ++dup);
                k = -1;   /* check the new name against all again */
            }
    }
    char out[512];
    if (opt->out_dir) snprintf(out, sizeof out, "%s", opt->out_dir);
    else if (job.count == 1) snprintf(out, sizeof out, "out/compare_%s", job.cases[0].name);
    else snprintf(out, sizeof out, "out/compare");
    if (make_dir(out, &err) != TD_OK) {
        fprintf(stderr, "trackdem: error: %s\n", err.msg);
        job_free(&job);
        return TD_EXIT_INPUT;
    }

    td_compare_table table;
    memset(&table, 0, sizeof table);
    for (int i = 0; i < job.count; ++i) {
        td_compare_case *c = &job.cases[i];
        char dir[sizeof c->out_dir];
        /* one case: its outputs are DIR's, as `trackdem run --out DIR` */
        if (job.count == 1) snprintf(dir, sizeof dir, "%s", out);
        else snprintf(dir, sizeof dir, "%.300s/%.200s", out, c->out_dir[0] ? c->out_dir : c->name);
        snprintf(c->out_dir, sizeof c->out_dir, "%s", dir);
    }
    if (opt->jobs > 1 && job.count > 1) {
        rc = compare_run_jobs(&job, opt, &table);
    } else {
        for (int i = 0; i < job.count; ++i) {
            td_compare_case *c = &job.cases[i];
            if (job.count > 1 && !opt->quiet)
                fprintf(stderr, "trackdem: compare %d/%d: %s%s\n", i + 1, job.count, c->path,
                        c->has_resolved ? "" : " (analytic only)");
            int r = case_run(c, c->out_dir, opt, &table);
            if (r > rc) rc = r;  /* 2 (input) over 1 (a failed run) over 0 */
            if (r == TD_EXIT_INPUT) break;  /* bad input found by the run: the other cases would meet it too */
        }
    }

    char csv[1100];
    snprintf(csv, sizeof csv, "%s/compare.csv", out);
    td_error_clear(&err);
    if (compare_table_write_csv(&table, csv, &err) != TD_OK) {
        fprintf(stderr, "trackdem: error: %s\n", err.msg);
        if (rc == TD_EXIT_OK) rc = TD_EXIT_RUNTIME;
    }
    int plots = compare_plots_write(job.cases, job.count, &table, out);
    if (!opt->quiet) {
        compare_table_print(&table, stdout);
        for (int i = 0; i < job.count; ++i)
            if (job.cases[i].note[0]) printf("%s: statistics over %s\n", job.cases[i].name, job.cases[i].note);
        printf("%s\n", csv);
        if (plots > 0) printf("%s/plots/compare_*.png (%d plot%s)\n", out, plots, plots == 1 ? "" : "s");
        else fprintf(stderr, "trackdem: no overlay plots (gnuplot not found or nothing to plot)\n");
    }
    compare_table_free(&table);
    job_free(&job);
    return rc;
}

static void compare_help(FILE *f)
{
    fprintf(f,
            "usage: trackdem compare CASE.json|SWEEP.json... [--out DIR] [--set key.path=value]... [--threads N] [--jobs N]\n"
            "       [--quiet]\n\n"
            "Runs each case (as `trackdem run`) and the paper's analytic model named in its \"analytic\" section on\n"
            "the same case file, and sets them side by side:\n"
            "  analytic.tcpca     (weeder)    predicted a_y interval (eq 6, a_c from eq 2 and from Table 2) vs\n"
            "                                 rear_roller_az min/max over its window, raw and low-passed\n"
            "  analytic.harvester (harvester) X'', Z'', theta'' amplitudes without/with the horizontal force\n"
            "                                 (eqs 9-11 / 12-14) vs the amplitude of sensors cg_ax, cg_az, cg_alpha\n"
            "  analytic.tension   (miner)     F_D1 F_D2 F_i1 F_i2 F_4 F_6 vs the mean of sensors of those names\n"
            "                                 (a case with only an analytic section: estimates only, said so per row)\n"
            "Several cases, or a sweep file (one case per run of its design), give one table and one plot over all.\n\n"
            "Writes into DIR (default out/compare_<case name>, or out/compare for several):\n"
            "  compare.csv     metric, analytic, resolved, relative_difference = (resolved - analytic)/|analytic|,\n"
            "                  unit, case, status (\"ok\", \"failed: ...\", or why a number is missing)\n"
            "  plots/compare_*.png   overlays (when gnuplot is installed), their data in plots/compare_*.dat\n"
            "  summary.json, series.csv, plots/  the resolved run's outputs (DIR/<case name>/ for several cases,\n"
            "                  DIR/runs/run_NNN/ for a sweep's runs)\n"
            "The table is also printed on stdout.\n\n"
            "  --out DIR        output folder\n"
            "  --set a.b=value  override a case value for every case (repeatable); keys under analytic. reach the\n"
            "                   model too, the others only the resolved run\n"
            "  --threads N      OpenMP threads of the resolved runs\n"
            "  --jobs N         N resolved runs at once, each its own `trackdem run` process (default 1: one after\n"
            "                   another in this process); its messages go to the case's folder, run.log. Without\n"
            "                   --threads each run gets cores / N threads (OMP_NUM_THREADS, unless set). On 2 cores\n"
            "                   `--jobs 2` halves the wall time of a table of vehicle rows (a vehicle gains nothing\n"
            "                   from a second thread); the table is the same as with --jobs 1\n"
            "  --quiet          no progress line and no table\n\n"
            "exit codes: 0 success, 1 a resolved run failed (its rows say so; the others are still compared),\n"
            "            2 bad input: a case, a missing analytic section, or a sensor the model needs (nothing written);\n"
            "              also a run whose summary lacks a statistic the comparison needs (found after the run)\n");
}

int cmd_compare(int argc, char **argv)
{
    td_compare_options opt;
    memset(&opt, 0, sizeof opt);
    opt.jobs = 1;
    const char **inputs = td_calloc((size_t)argc + 1, sizeof *inputs);
    const char **sets = td_calloc((size_t)argc + 1, sizeof *sets);
    int ni = 0, ns = 0, rc = TD_EXIT_OK;
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        if (cli_is_help(a)) {
            compare_help(stdout);
            goto done;
        } else if (strcmp(a, "--out") == 0 && i + 1 < argc) {
            opt.out_dir = argv[++i];
        } else if (strcmp(a, "--set") == 0 && i + 1 < argc) {
            sets[ns++] = argv[++i];
        } else if (strcmp(a, "--threads") == 0 && i + 1 < argc) {
            if (!cli_parse_int(argv[++i], &opt.threads) || opt.threads < 1) {
                rc = cli_usage_error("--threads: expected a positive whole number, got '%s'", argv[i]);
                goto done;
            }
        } else if (strcmp(a, "--jobs") == 0 && i + 1 < argc) {
            if (!cli_parse_int(argv[++i], &opt.jobs) || opt.jobs < 1) {
                rc = cli_usage_error("--jobs: expected a positive whole number of runs at once, got '%s'", argv[i]);
                goto done;
            }
        } else if (strcmp(a, "--quiet") == 0) {
            opt.quiet = true;
        } else if (a[0] == '-') {
            rc = cli_usage_error("compare: unknown or incomplete option '%s' (see 'trackdem compare --help')", a);
            goto done;
        } else {
            inputs[ni++] = a;
        }
    }
    if (ni == 0) {
        rc = cli_usage_error("compare: missing CASE.json (see 'trackdem compare --help')");
        goto done;
    }
    opt.inputs = inputs;
    opt.input_count = ni;
    opt.overrides = sets;
    opt.override_count = ns;
    rc = compare_main(&opt);
done:
    td_free(inputs);
    td_free(sets);
    return rc;
}

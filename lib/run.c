/*
 * run.c: a whole run: steps, output stages (.vtu + .pvd rewritten after
 * every stage so a stopped or failed run leaves a valid series), the state
 * file beside a stage (lib/checkpoint.c) and the resumption of a run from
 * the last one, the stage summary line (through the host's log callback)
 * and per-step statistics as JSON.
 */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "checkpoint.h"
#include "internal.h"
#include "memory.h"

/* A stage whose worst element is below this quality (the scaled measure of
 * sprout_mesh_element_quality: 1 regular, 0 flat) logs a warning, once a
 * run. */
#define SP_QUALITY_WARNING 0.1

typedef struct run_state {
    int prev_ne;          /* elements at the previous stage */
    long split, collapsed; /* edges split / collapsed since the previous stage */
    int nstages, cap;
    double *times;
    char **files;
    FILE *stats;
    int nstats;
    /* the stage lines' figures, for the stats JSON's "stages" array */
    char *stagejs;
    size_t stagelen, stagecap;
    /* what a state file records of the run (lib/checkpoint.h) */
    sp_run_record rec;
    int k;                /* steps taken */
    int warned_quality;   /* the low-quality warning has been logged for this run */
} run_state;

/* A formatted string of any length (file names are never truncated), or
 * NULL out of memory. */
static char *format_alloc(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    char *s = n >= 0 ? sp_malloc((size_t)n + 1) : NULL;
    if (s) {
        va_start(ap, fmt);
        vsnprintf(s, (size_t)n + 1, fmt, ap);
        va_end(ap);
    }
    return s;
}

/* Append one stage record to rs->stagejs (dropped, like the rest of the
 * stats, only if memory runs out). */
static void stage_record(run_state *rs, const sprout_mesh *m, double V, const double ext[3],
                         double qmin, double qmed, double resid, double t_step)
{
    if (!rs->stats)
        return;
    char rec[512];
    int n = snprintf(rec, sizeof rec,
                     "%s\n    {\"step\": %d, \"t\": %.10g, \"vertices\": %d, \"elements\": %d, "
                     "\"volume\": %.10g, \"extents\": [%.10g, %.10g, %.10g], \"quality_min\": %.4g, "
                     "\"quality_median\": %.4g, \"max_residual\": %.6g, \"step_time\": %.6g}",
                     rs->stagelen ? "," : "", m->step, m->t, m->nv, m->ne, V, ext[0], ext[1],
                     ext[2], qmin, qmed, resid, t_step);
    if (n < 0 || (size_t)n >= sizeof rec)
        return;
    if (rs->stagelen + (size_t)n + 1 > rs->stagecap) {
        size_t cap = rs->stagecap ? 2 * rs->stagecap : 4096;
        while (cap < rs->stagelen + (size_t)n + 1)
            cap *= 2;
        char *b = sp_realloc(rs->stagejs, cap);
        if (!b)
            return;
        rs->stagejs = b;
        rs->stagecap = cap;
    }
    memcpy(rs->stagejs + rs->stagelen, rec, (size_t)n + 1);
    rs->stagelen += (size_t)n;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int write_state(sprout_ctx *ctx, const sprout_mesh *m, const char *outdir,
                       const char *name, run_state *rs);

/* Record a written stage (taking ownership of file) for the .pvd. */
static int add_stage(sprout_ctx *ctx, run_state *rs, double t, char *file)
{
    if (rs->nstages == rs->cap) {
        int cap = rs->cap ? 2 * rs->cap : 16;
        double *tt = sp_realloc(rs->times, (size_t)cap * sizeof *tt);
        if (tt)
            rs->times = tt;
        char **f = sp_realloc(rs->files, (size_t)cap * sizeof *f);
        if (f)
            rs->files = f;
        if (!tt || !f) {
            free(file);
            return sp_error(ctx, SPROUT_ENOMEM, "out of memory");
        }
        rs->cap = cap;
    }
    rs->times[rs->nstages] = t;
    rs->files[rs->nstages++] = file;
    return SPROUT_OK;
}

static int write_stage(sprout_ctx *ctx, sprout_mesh *m, const char *outdir, const char *name,
                       run_state *rs, double t_step, int with_state)
{
    char *file = format_alloc("%s-%06d.vtu", name, m->step);
    char *path = format_alloc("%s/%s", outdir, file ? file : "");
    char *pvd = format_alloc("%s/%s.pvd", outdir, name);
    /* [PETSc backend] with MPI ranks, rank 0 alone writes the series */
    int writer = sprout_mpi_rank() == 0;
    if (!writer) {
        free(path);
        free(pvd);
        int rc = file ? add_stage(ctx, rs, m->t, file) : sp_error(ctx, SPROUT_ENOMEM, "out of memory");
        rs->prev_ne = m->ne;
        rs->split = rs->collapsed = 0;
        return rc;
    }
    int rc = file && path && pvd ? sprout_write_vtu(ctx, m, path)
                                 : sp_error(ctx, SPROUT_ENOMEM, "out of memory");
    free(path);
    if (rc == SPROUT_OK)
        rc = add_stage(ctx, rs, m->t, file);
    else
        free(file);
    /* the state after the .vtu and before the .pvd: the .pvd's last entry
     * always has its state (when the stage has one) */
    if (rc == SPROUT_OK && with_state && (rc = write_state(ctx, m, outdir, name, rs)))
        free(rs->files[--rs->nstages]);
    if (rc == SPROUT_OK)
        rc = sprout_write_pvd(ctx, pvd, rs->nstages, rs->times, (const char *const *)rs->files);
    free(pvd);
    if (rc)
        return rc;
    sprout_shape sh;
    double V = 0, qmin = 1, qmed = 1;
    if (sprout_mesh_shape(ctx, m, &sh) == SPROUT_OK)
        V = sh.volume;
    double *q = sp_malloc((size_t)m->ne * sizeof *q);
    int worst = -1, nlow = 0;
    if (q) {
        worst = 0;
        for (int e = 0; e < m->ne; e++) {
            q[e] = sprout_mesh_element_quality(m, e);
            if (q[e] < q[worst])
                worst = e;
            nlow += q[e] < SP_QUALITY_WARNING;
        }
        qsort(q, (size_t)m->ne, sizeof *q, cmp_double);
        qmin = q[0];
        qmed = q[m->ne / 2];
        free(q);
    }
    char refined[128] = "";
    if (rs->split || rs->collapsed || m->ne != rs->prev_ne)
        snprintf(refined, sizeof refined, " (from %d: %ld split, %ld collapsed)", rs->prev_ne,
                 rs->split, rs->collapsed);
    sp_log(ctx,
           "stage %4d  t=%-8.4g verts=%-7d elems=%d%s volume=%-10.5g extents=%.4g,%.4g,%.4g "
           "quality min/median=%.3f/%.3f max|resid|=%.3g  step %.3fs",
           m->step, m->t, m->nv, m->ne, refined, V, sh.extent[0], sh.extent[1], sh.extent[2], qmin,
           qmed, ctx->stats.max_residual_strain_rate, t_step);
    if (worst >= 0 && nlow > 0 && !rs->warned_quality) {
        /* flat elements: the linear elements' strains lose accuracy and the
         * solves their conditioning; said once per run */
        rs->warned_quality = 1;
        sp_log(ctx,
               "warning: stage %d: %d of %d elements have quality below %g (element %d, 0-based: "
               "%.3g); results lose accuracy in flat elements (refine = 1 keeps tetrahedral "
               "meshes graded; a smaller dt slows the flattening); said once per run",
               m->step, nlow, m->ne, SP_QUALITY_WARNING, worst, qmin);
    }
    stage_record(rs, m, V, sh.extent, qmin, qmed, ctx->stats.max_residual_strain_rate, t_step);
    rs->prev_ne = m->ne;
    rs->split = rs->collapsed = 0;
    return SPROUT_OK;
}

/* mkdir -p, for a path of any length */
static int mkdir_p(const char *dir)
{
    size_t n = strlen(dir);
    if (n == 0) {
        errno = ENOENT;
        return -1;
    }
    char *buf = strdup(dir);
    if (!buf)
        return -1;
    int rc = 0;
    for (size_t i = 1; i <= n && rc == 0; i++)
        if (buf[i] == '/' || buf[i] == 0) {
            char c = buf[i];
            buf[i] = 0;
            if (mkdir(buf, 0777) != 0 && errno != EEXIST)
                rc = -1;
            buf[i] = c;
        }
    int e = errno;
    free(buf);
    errno = e;
    return rc;
}

static void stats_line(run_state *rs, const sprout_mesh *m, const sprout_step_stats *s,
                       double t_output)
{
    if (!rs->stats)
        return;
    fprintf(rs->stats,
            "%s\n    {\"step\": %d, \"t\": %.10g, \"vertices\": %d, \"elements\": %d, "
            "\"interaction\": %.6g, \"diffusion\": %.6g, \"assembly\": %.6g, \"factor\": %.6g, "
            "\"solve\": %.6g, \"refine\": %.6g, \"output\": %.6g, \"total\": %.6g, "
            "\"residual\": %.3g, \"symbolic\": %d, \"factorized\": %d, \"iterations\": %d, "
            "\"edges_split\": %d, \"edges_collapsed\": %d, \"solver_mib\": %.1f, "
            "\"elements_before\": %d, \"elements_assembled\": %d}",
            rs->nstats ? "," : "", m->step, m->t, s->vertices, s->elements, s->t_interaction,
            s->t_diffusion, s->t_assembly, s->t_factor, s->t_solve, s->t_refine, t_output,
            s->t_total + t_output, s->residual, s->symbolic, s->factorized, s->iterations,
            s->edges_split, s->edges_collapsed, s->solver_mib, s->elements_before,
            s->elements_assembled);
    rs->nstats++;
}

/* ------------------------------------------------------------ state files */

/* NAME-NNNNNN.state in outdir (malloc'd), or NULL out of memory */
static char *state_path(const char *outdir, const char *name, int step)
{
    return format_alloc("%s/%s-%06d.state", outdir, name, step);
}

static int write_state(sprout_ctx *ctx, const sprout_mesh *m, const char *outdir,
                       const char *name, run_state *rs)
{
    char *path = state_path(outdir, name, m->step);
    if (!path)
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory");
    rs->rec.k = rs->k;
    rs->rec.nstages = rs->nstages;
    rs->rec.times = rs->times;
    rs->rec.files = rs->files;
    int rc = sp_state_write(ctx, m, &rs->rec, path);
    free(path);
    rs->rec.times = NULL;
    rs->rec.files = NULL;
    rs->rec.nstages = 0;
    return rc;
}

/* The step number of a file NAME-NNNNNN<ext> of the series, or -1. */
static long series_step(const char *file, const char *name, const char *ext)
{
    size_t n = strlen(name), e = strlen(ext), l = strlen(file);
    if (l < n + 1 + 6 + e || strncmp(file, name, n) != 0 || file[n] != '-' ||
        strcmp(file + l - e, ext) != 0)
        return -1;
    long step = 0;
    for (size_t i = n + 1; i < l - e; i++) {
        if (file[i] < '0' || file[i] > '9' || step > 100000000L)
            return -1;
        step = 10 * step + (file[i] - '0');
    }
    return step;
}

/* The run's files after the stage it resumes from (recomputed, or not
 * part of the series: the extra stage a stopped run writes) go, and so do
 * the temporary files of writes a killed run left unfinished. */
static int remove_after(sprout_ctx *ctx, const char *outdir, const char *name, int step)
{
    DIR *d = opendir(outdir);
    if (!d)
        return sp_error(ctx, SPROUT_EIO, "%s: cannot list: %s", outdir, strerror(errno));
    struct dirent *de;
    int rc = SPROUT_OK;
    while (!rc && (de = readdir(d))) {
        const char *exts[4] = {".vtu", ".state", ".vtu.tmp", ".state.tmp"};
        for (int k = 0; k < 4; k++)
            if (series_step(de->d_name, name, exts[k]) > (k < 2 ? step : -1)) {
                char *path = format_alloc("%s/%s", outdir, de->d_name);
                if (!path)
                    rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory");
                else if (remove(path) != 0)
                    rc = sp_error(ctx, SPROUT_EIO, "%s: cannot remove: %s", path,
                                  strerror(errno));
                free(path);
            }
    }
    closedir(d);
    return rc;
}

/* The options that only say where a run ends, or that do not change its
 * answers (the team size), may differ on resumption. */
static int may_differ(int i) { return i == SP_OPT_STEPS || i == SP_OPT_STOP || i == SP_OPT_THREADS; }

/* The options that differ from the run's start (steps and stop aside):
 * refused, or with force logged and kept. */
static int check_options(sprout_ctx *ctx, const char *path, const sp_run_record *rec, int force)
{
    char msg[768] = "";
    size_t len = 0;
    int nd = 0;
    for (int i = 0; i < SP_OPT_COUNT; i++) {
        double now = ctx->opt.v[i], then = rec->start_opts[i];
        if (may_differ(i) || memcmp(&now, &then, sizeof now) == 0)
            continue;
        const char *nm = "?";
        sprout_option_info(i, &nm, NULL, NULL);
        if (len < sizeof msg)
            len += (size_t)snprintf(msg + len, sizeof msg - len, "%s%s %.17g (now %.17g)",
                                    nd ? ", " : "", nm, then, now);
        nd++;
    }
    if (nd && force)
        sp_log(ctx, "%s: resuming with options changed since the run started: %s", path, msg);
    else if (nd)
        return sp_error(ctx, SPROUT_EINVAL,
                        "%s: cannot resume: the run was started with other options: %s; run with "
                        "the same options (only steps and stop may change), or resume with the "
                        "changes on purpose (--resume-changed)",
                        path, msg);
    return SPROUT_OK;
}

/* Continue from the last state in outdir: the mesh, solver and options
 * from it, the run record into rs, the .pvd rewritten with its entries. */
static int resume_run(sprout_ctx *ctx, sprout_mesh *m, const sprout_run_opts *o, run_state *rs)
{
    int force = o->resume == 2;
    DIR *d = opendir(o->outdir);
    if (!d)
        return sp_error(ctx, SPROUT_EIO, "%s: cannot resume: cannot list the directory: %s",
                        o->outdir, strerror(errno));
    long last = -1;
    struct dirent *de;
    while ((de = readdir(d))) {
        long st = series_step(de->d_name, o->name, ".state");
        last = st > last ? st : last;
    }
    closedir(d);
    if (last < 0)
        return sp_error(ctx, SPROUT_EIO,
                        "%s: cannot resume: no state file %s-NNNNNN.state in the directory (the "
                        "run wrote none here, or under another name)",
                        o->outdir, o->name);
    char *path = state_path(o->outdir, o->name, (int)last), *pvd = NULL;
    if (!path)
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory");
    sp_state *st = NULL;
    sp_run_record rec;
    int has = 0, rc;
    if ((rc = sp_state_open(ctx, path, &st))) {
        char msg[sizeof ctx->errmsg];
        memcpy(msg, ctx->errmsg, sizeof msg);
        free(path);
        return sp_error(ctx, rc, "cannot resume: %s (remove it to resume from an earlier state)",
                        msg);
    }
    if ((rc = sp_state_run(ctx, st, &rec, &has)))
        goto done;
    if (!has || strcmp(rec.name, o->name) != 0) {
        rc = sp_error(ctx, SPROUT_EINVAL, "%s: cannot resume: the state is not of run '%s'",
                      path, o->name);
        goto done;
    }
    if (o->model_path && rec.model_path) {
        unsigned long long h;
        if ((rc = sp_file_hash(ctx, o->model_path, &h)))
            goto done;
        if (h != rec.model_hash && force)
            sp_log(ctx, "%s: resuming with the model file %s changed since the state was "
                        "written", path, o->model_path);
        else if (h != rec.model_hash) {
            rc = sp_error(ctx, SPROUT_EINVAL,
                          "%s: cannot resume: the model file %s has changed since the state was "
                          "written (from %s; FNV-1a %016llx, now %016llx); resume with the "
                          "change on purpose with --resume-changed",
                          path, o->model_path, rec.model_path, rec.model_hash, h);
            goto done;
        }
    }
    if ((rc = check_options(ctx, path, &rec, force)))
        goto done;
    /* the options in force at the stage (a model may change them as it
     * runs), but where the run ends as this call says, and (force) each
     * option changed since the start as now */
    sp_options now = ctx->opt;
    if ((rc = sp_state_apply(ctx, st, m)))
        goto done;
    SP_OPT(ctx, SP_OPT_STEPS) = now.v[SP_OPT_STEPS];
    SP_OPT(ctx, SP_OPT_STOP) = now.v[SP_OPT_STOP];
    for (int i = 0; force && i < SP_OPT_COUNT; i++)
        if (memcmp(&now.v[i], &rec.start_opts[i], sizeof now.v[i]) != 0)
            ctx->opt.v[i] = now.v[i];
    /* a forced resumption starts a run of the changed model: later states
     * record it (rs->rec as set up for a new run); otherwise the run goes on */
    if (!force) {
        free(rs->rec.model_path);
        rs->rec.model_path = rec.model_path;
        rec.model_path = NULL;
        rs->rec.model_hash = rec.model_hash;
        memcpy(rs->rec.start_opts, rec.start_opts, sizeof rec.start_opts);
    }
    /* the steps to `stop` counted as the run did, unless dt changed now:
     * then from here */
    if (memcmp(&now.v[SP_OPT_DT], &rec.start_opts[SP_OPT_DT], sizeof(double)) == 0) {
        rs->rec.extent_t = rec.extent_t;
        rs->rec.extent_k = rec.extent_k;
    } else {
        rs->rec.extent_t = m->t;
        rs->rec.extent_k = rec.k;
    }
    rs->rec.start_step = rec.start_step;
    rs->k = rec.k;
    rs->nstages = rs->cap = rec.nstages;
    rs->times = rec.times;
    rs->files = rec.files;
    rec.times = NULL;
    rec.files = NULL;
    rec.nstages = 0;
    rs->prev_ne = m->ne;
    if (!(pvd = format_alloc("%s/%s.pvd", o->outdir, o->name))) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory");
        goto done;
    }
    if ((rc = remove_after(ctx, o->outdir, o->name, m->step)) ||
        (rc = sprout_write_pvd(ctx, pvd, rs->nstages, rs->times, (const char *const *)rs->files)))
        goto done;
    sp_log(ctx, "resumed from %s: step %d, t = %g, %d vertices, %d elements", path, m->step, m->t,
           m->nv, m->ne);
done:
    sp_run_record_free(&rec);
    sp_state_close(&st);
    free(pvd);
    free(path);
    return rc;
}

int sprout_state_write(sprout_ctx *ctx, const sprout_mesh *m, const char *path)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, m);
    SP_CHECK_PTR(ctx, path);
    return sp_state_write(ctx, m, NULL, path);
}

int sprout_state_read(sprout_ctx *ctx, sprout_mesh *m, const char *path)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, m);
    SP_CHECK_PTR(ctx, path);
    sp_state *st;
    int rc = sp_state_open(ctx, path, &st);
    if (!rc)
        rc = sp_state_apply(ctx, st, m);
    sp_state_close(&st);
    return rc;
}

/* a state with stage i (0-based) and with the last */
static int state_due(const run_state *rs, int last)
{
    int every = rs->rec.state_every;
    return every > 0 && (last || rs->nstages % every == 0);
}

/* ------------------------------------------------------------------- run */

int sprout_run(sprout_ctx *ctx, sprout_mesh *m, sprout_interaction_fn fn, void *ud,
               const char *outdir, const char *name, const char *stats_path)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, m);
    SP_CHECK_PTR(ctx, outdir);
    SP_CHECK_PTR(ctx, name);
    sprout_run_opts o;
    sprout_run_opts_init(&o);
    o.outdir = outdir;
    o.name = name;
    o.stats_path = stats_path;
    return sprout_run_with(ctx, m, fn, ud, &o);
}

static int run_with(sprout_ctx *ctx, sprout_mesh *m, sprout_interaction_fn fn, void *ud,
                    const sprout_run_opts *o);

void sprout_run_opts_init(sprout_run_opts *o)
{
    if (!o)
        return;
    memset(o, 0, sizeof *o);
    o->size = sizeof *o;
    o->state_every = 1;
}

int sprout_run_with(sprout_ctx *ctx, sprout_mesh *m, sprout_interaction_fn fn, void *ud,
                    const sprout_run_opts *opts)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, m);
    SP_CHECK_PTR(ctx, opts);
    SP_CHECK(ctx, opts->size >= offsetof(sprout_run_opts, resume) + sizeof opts->resume,
             "opts->size %zu: not from sprout_run_opts_init", opts->size);
    /* the caller's fields, and defaults past them (an older, shorter struct) */
    sprout_run_opts full, *o = &full;
    sprout_run_opts_init(&full);
    memcpy(&full, opts, opts->size < sizeof full ? opts->size : sizeof full);
    full.size = sizeof full;
    SP_CHECK_PTR(ctx, o->outdir);
    SP_CHECK_PTR(ctx, o->name);
    SP_CHECK(ctx, o->state_every >= 0, "state_every %d is negative", o->state_every);
    SP_CHECK(ctx, o->resume >= 0 && o->resume <= 2, "resume %d is not 0, 1 or 2", o->resume);
    int rc = sp_ctx_enter(ctx, __func__);
    if (rc)
        return rc;
    rc = run_with(ctx, m, fn, ud, o);
    sp_ctx_leave(ctx);
    return rc;
}

static int run_with(sprout_ctx *ctx, sprout_mesh *m, sprout_interaction_fn fn, void *ud,
                    const sprout_run_opts *o)
{
    run_state rs = {0};
    int rc = SPROUT_OK;
    char *stats_tmp = NULL;
    const char *outdir = o->outdir, *name = o->name, *stats_path = o->stats_path;
    /* [PETSc backend] with MPI ranks, rank 0 alone writes the run's files */
    int writer = sprout_mpi_rank() == 0;
    if (!writer)
        stats_path = NULL;
    if (writer && mkdir_p(outdir) != 0)
        return sp_error(ctx, SPROUT_EIO, "%s: cannot create output directory: %s", outdir,
                        strerror(errno));
    rs.rec.state_every = o->state_every;
    rs.rec.start_step = m->step;
    rs.rec.extent_t = m->t;
    memcpy(rs.rec.start_opts, ctx->opt.v, sizeof rs.rec.start_opts);
    if (!(rs.rec.name = strdup(name)) ||
        (o->model_path && !(rs.rec.model_path = strdup(o->model_path)))) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory");
        goto done;
    }
    if (o->model_path && (rc = sp_file_hash(ctx, o->model_path, &rs.rec.model_hash)))
        goto done;
    if (o->resume && (rc = resume_run(ctx, m, o, &rs)))
        goto done;
    if (stats_path) {
        if (!(stats_tmp = format_alloc("%s.tmp", stats_path))) {
            rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory");
            goto done;
        }
        if (!(rs.stats = fopen(stats_tmp, "w"))) {
            rc = sp_error(ctx, SPROUT_EIO, "%s: cannot write: %s", stats_path, strerror(errno));
            goto done;
        }
        /* a resumed run's file holds the steps it ran itself */
        if (o->resume)
            fprintf(rs.stats, "{\"resumed_from_step\": %d, \"steps\": [", m->step);
        else
            fprintf(rs.stats, "{\"steps\": [");
    }
    /* the run's extent from its start (a resumed run's too) */
    int every = (int)rs.rec.start_opts[SP_OPT_OUTPUT_EVERY];
    int nsteps = (int)SP_OPT(ctx, SP_OPT_STEPS);
    double dt = rs.rec.start_opts[SP_OPT_DT], stop = SP_OPT(ctx, SP_OPT_STOP);
    if (nsteps <= 0) {
        double n = rs.rec.extent_k + ceil((stop - rs.rec.extent_t) / dt - 1e-9);
        if (!(n - rs.k <= (double)(INT_MAX - m->step))) {
            rc = sp_error(ctx, SPROUT_EINVAL,
                          "stop = %g with dt = %g from t = %g is %.3g steps, more than the "
                          "%d a run can count: use a larger dt or an earlier stop",
                          stop, dt, m->t, n - rs.k, INT_MAX - m->step);
            goto done;
        }
        nsteps = n > 0 ? (int)n : 0;
    }
    ctx->stats = (sprout_step_stats){0};
    if (!o->resume) {
        rs.prev_ne = m->ne;
        if ((rc = write_stage(ctx, m, outdir, name, &rs, 0, state_due(&rs, 0))))
            goto done;
    }
    for (int k = rs.k + 1; k <= nsteps; k++) {
        if (ctx->interrupted) {
            ctx->interrupted = 0; /* honoured: the next run or step goes on */
            rc = sp_error(ctx, SPROUT_EINTERRUPT, "interrupted after step %d (t = %g)", m->step, m->t);
            break;
        }
        if ((rc = sp_step(ctx, m, fn, ud)))
            break;
        rs.k = k;
        rs.split += ctx->stats.edges_split;
        rs.collapsed += ctx->stats.edges_collapsed;
        double t_out = 0;
        if (k % every == 0 || k == nsteps) {
            double t0 = sp_now();
            if ((rc = write_stage(ctx, m, outdir, name, &rs, ctx->stats.t_total,
                                  state_due(&rs, k == nsteps))))
                break;
            t_out = sp_now() - t0;
        }
        stats_line(&rs, m, &ctx->stats, t_out);
    }
    /* a failed or interrupted run still leaves its last good state on disk
     * (a stage of its own, without a state file: it is not on the series'
     * grid, and resuming starts from the last stage that is) */
    if (rc && rs.nstages && strcmp(rs.files[rs.nstages - 1], "") != 0) {
        char *last = format_alloc("%s-%06d.vtu", name, m->step);
        if (last && strcmp(rs.files[rs.nstages - 1], last) != 0) {
            char msg[sizeof ctx->errmsg];
            int code = ctx->errcode;
            memcpy(msg, ctx->errmsg, sizeof msg);
            write_stage(ctx, m, outdir, name, &rs, 0, 0);
            sp_error(ctx, code, "%s", msg);
        }
        free(last);
    }
done:
    if (rs.stats) {
        fprintf(rs.stats, "\n],\n\"stages\": [%s\n]}\n", rs.stagejs ? rs.stagejs : "");
        int bad = ferror(rs.stats);
        bad |= fclose(rs.stats) != 0;
        if (!bad)
            rename(stats_tmp, stats_path);
        else
            remove(stats_tmp);
    }
    free(stats_tmp);
    free(rs.stagejs);
    for (int i = 0; i < rs.nstages; i++)
        free(rs.files[i]);
    free(rs.files);
    free(rs.times);
    sp_run_record_free(&rs.rec);
    return rc;
}

/*
 * run.c: a whole run: steps, output stages (.vtu + .pvd rewritten after
 * every stage so a stopped or failed run leaves a valid series), the stage
 * summary line (through the host's log callback) and per-step statistics
 * as JSON.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "internal.h"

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
} run_state;

/* A formatted string of any length (file names are never truncated), or
 * NULL out of memory. */
static char *format_alloc(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    char *s = n >= 0 ? malloc((size_t)n + 1) : NULL;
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
        char *b = realloc(rs->stagejs, cap);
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

/* Record a written stage (taking ownership of file) for the .pvd. */
static int add_stage(sprout_ctx *ctx, run_state *rs, double t, char *file)
{
    if (rs->nstages == rs->cap) {
        int cap = rs->cap ? 2 * rs->cap : 16;
        double *tt = realloc(rs->times, (size_t)cap * sizeof *tt);
        if (tt)
            rs->times = tt;
        char **f = realloc(rs->files, (size_t)cap * sizeof *f);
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
                       run_state *rs, double t_step)
{
    char *file = format_alloc("%s-%06d.vtu", name, m->step);
    char *path = format_alloc("%s/%s", outdir, file ? file : "");
    char *pvd = format_alloc("%s/%s.pvd", outdir, name);
    int rc = file && path && pvd ? sprout_write_vtu(ctx, m, path)
                                 : sp_error(ctx, SPROUT_ENOMEM, "out of memory");
    free(path);
    if (rc == SPROUT_OK)
        rc = add_stage(ctx, rs, m->t, file);
    else
        free(file);
    if (rc == SPROUT_OK)
        rc = sprout_write_pvd(ctx, pvd, rs->nstages, rs->times, (const char *const *)rs->files);
    free(pvd);
    if (rc)
        return rc;
    sprout_shape sh = {0};
    double V = 0, qmin = 1, qmed = 1;
    if (sprout_mesh_shape(ctx, m, &sh) == SPROUT_OK)
        V = sh.volume;
    double *q = malloc((size_t)m->ne * sizeof *q);
    if (q) {
        for (int e = 0; e < m->ne; e++)
            q[e] = sprout_mesh_element_quality(m, e);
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
            "\"edges_split\": %d, \"edges_collapsed\": %d, \"solver_mib\": %.1f}",
            rs->nstats ? "," : "", m->step, m->t, s->vertices, s->elements, s->t_interaction,
            s->t_diffusion, s->t_assembly, s->t_factor, s->t_solve, s->t_refine, t_output,
            s->t_total + t_output, s->residual, s->symbolic, s->factorized, s->iterations,
            s->edges_split, s->edges_collapsed, s->solver_mib);
    rs->nstats++;
}

int sprout_run(sprout_ctx *ctx, sprout_mesh *m, sprout_interaction_fn fn, void *ud,
               const char *outdir, const char *name, const char *stats_path)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, m);
    SP_CHECK_PTR(ctx, outdir);
    SP_CHECK_PTR(ctx, name);
    run_state rs = {0};
    int rc = SPROUT_OK;
    char *stats_tmp = NULL;
    int every = (int)SP_OPT(ctx, SP_OPT_OUTPUT_EVERY);
    int nsteps = (int)SP_OPT(ctx, SP_OPT_STEPS);
    double dt = SP_OPT(ctx, SP_OPT_DT), stop = SP_OPT(ctx, SP_OPT_STOP);
    if (nsteps <= 0) {
        double n = ceil((stop - m->t) / dt - 1e-9);
        if (!(n <= (double)(INT_MAX - m->step)))
            return sp_error(ctx, SPROUT_EINVAL,
                            "stop = %g with dt = %g from t = %g is %.3g steps, more than the "
                            "%d a run can count: use a larger dt or an earlier stop",
                            stop, dt, m->t, n, INT_MAX - m->step);
        nsteps = n > 0 ? (int)n : 0;
    }
    if (mkdir_p(outdir) != 0)
        return sp_error(ctx, SPROUT_EIO, "%s: cannot create output directory: %s", outdir,
                        strerror(errno));
    if (stats_path) {
        if (!(stats_tmp = format_alloc("%s.tmp", stats_path)))
            return sp_error(ctx, SPROUT_ENOMEM, "out of memory");
        if (!(rs.stats = fopen(stats_tmp, "w"))) {
            free(stats_tmp);
            return sp_error(ctx, SPROUT_EIO, "%s: cannot write: %s", stats_path, strerror(errno));
        }
        fprintf(rs.stats, "{\"steps\": [");
    }
    ctx->stats = (sprout_step_stats){0};
    rs.prev_ne = m->ne;
    if ((rc = write_stage(ctx, m, outdir, name, &rs, 0)))
        goto done;
    for (int k = 1; k <= nsteps; k++) {
        if (ctx->interrupted) {
            ctx->interrupted = 0; /* honoured: the next run or step goes on */
            rc = sp_error(ctx, SPROUT_EINTERRUPT, "interrupted after step %d (t = %g)", m->step, m->t);
            break;
        }
        if ((rc = sprout_step(ctx, m, fn, ud)))
            break;
        rs.split += ctx->stats.edges_split;
        rs.collapsed += ctx->stats.edges_collapsed;
        double t_out = 0;
        if (k % every == 0 || k == nsteps) {
            double t0 = sp_now();
            if ((rc = write_stage(ctx, m, outdir, name, &rs, ctx->stats.t_total)))
                break;
            t_out = sp_now() - t0;
        }
        stats_line(&rs, m, &ctx->stats, t_out);
    }
    /* a failed or interrupted run still leaves its last good state on disk */
    if (rc && rs.nstages && strcmp(rs.files[rs.nstages - 1], "") != 0) {
        char *last = format_alloc("%s-%06d.vtu", name, m->step);
        if (last && strcmp(rs.files[rs.nstages - 1], last) != 0) {
            char msg[sizeof ctx->errmsg];
            int code = ctx->errcode;
            memcpy(msg, ctx->errmsg, sizeof msg);
            write_stage(ctx, m, outdir, name, &rs, 0);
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
    for (int i = 0; i < rs.nstages; i++)
        free(rs.files[i]);
    free(rs.files);
    free(rs.times);
    free(rs.stagejs);
    return rc;
}

/*
 * run.c: a whole run: steps, output stages (.vtu + .pvd rewritten after
 * every stage so a stopped or failed run leaves a valid series), the stage
 * summary line (through the host's log callback) and per-step statistics
 * as JSON.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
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
} run_state;

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int write_stage(sprout_ctx *ctx, sprout_mesh *m, const char *outdir, const char *name,
                       run_state *rs, double t_step)
{
    char file[512], path[1024], pvd[1024];
    snprintf(file, sizeof file, "%s-%06d.vtu", name, m->step);
    snprintf(path, sizeof path, "%s/%s", outdir, file);
    snprintf(pvd, sizeof pvd, "%s/%s.pvd", outdir, name);
    int rc = sprout_write_vtu(ctx, m, path);
    if (rc)
        return rc;
    if (rs->nstages == rs->cap) {
        int cap = rs->cap ? 2 * rs->cap : 16;
        double *t = realloc(rs->times, (size_t)cap * sizeof *t);
        if (t)
            rs->times = t;
        char **f = realloc(rs->files, (size_t)cap * sizeof *f);
        if (f)
            rs->files = f;
        if (!t || !f)
            return sp_error(ctx, SPROUT_ENOMEM, "out of memory");
        rs->cap = cap;
    }
    rs->times[rs->nstages] = m->t;
    if (!(rs->files[rs->nstages] = strdup(file)))
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory");
    rs->nstages++;
    if ((rc = sprout_write_pvd(ctx, pvd, rs->nstages, rs->times, (const char *const *)rs->files)))
        return rc;
    sprout_shape sh;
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
    rs->prev_ne = m->ne;
    rs->split = rs->collapsed = 0;
    return SPROUT_OK;
}

/* mkdir -p */
static int mkdir_p(const char *dir)
{
    char buf[1024];
    size_t n = strlen(dir);
    if (n == 0 || n >= sizeof buf)
        return -1;
    memcpy(buf, dir, n + 1);
    for (size_t i = 1; i <= n; i++)
        if (buf[i] == '/' || buf[i] == 0) {
            char c = buf[i];
            buf[i] = 0;
            if (mkdir(buf, 0777) != 0 && errno != EEXIST)
                return -1;
            buf[i] = c;
        }
    return 0;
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
    char stats_tmp[1024];
    if (mkdir_p(outdir) != 0)
        return sp_error(ctx, SPROUT_EIO, "%s: cannot create output directory: %s", outdir,
                        strerror(errno));
    if (stats_path) {
        snprintf(stats_tmp, sizeof stats_tmp, "%s.tmp", stats_path);
        if (!(rs.stats = fopen(stats_tmp, "w")))
            return sp_error(ctx, SPROUT_EIO, "%s: cannot write: %s", stats_path, strerror(errno));
        fprintf(rs.stats, "{\"steps\": [");
    }
    int every = (int)SP_OPT(ctx, SP_OPT_OUTPUT_EVERY);
    int nsteps = (int)SP_OPT(ctx, SP_OPT_STEPS);
    double dt = SP_OPT(ctx, SP_OPT_DT), stop = SP_OPT(ctx, SP_OPT_STOP);
    if (nsteps <= 0)
        nsteps = (int)ceil((stop - m->t) / dt - 1e-9);
    ctx->stats = (sprout_step_stats){0};
    rs.prev_ne = m->ne;
    if ((rc = write_stage(ctx, m, outdir, name, &rs, 0)))
        goto done;
    for (int k = 1; k <= nsteps; k++) {
        if (ctx->interrupted) {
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
        char last[512];
        snprintf(last, sizeof last, "%s-%06d.vtu", name, m->step);
        if (strcmp(rs.files[rs.nstages - 1], last) != 0) {
            char msg[sizeof ctx->errmsg];
            int code = ctx->errcode;
            memcpy(msg, ctx->errmsg, sizeof msg);
            write_stage(ctx, m, outdir, name, &rs, 0);
            sp_error(ctx, code, "%s", msg);
        }
    }
done:
    if (rs.stats) {
        fprintf(rs.stats, "\n]}\n");
        int bad = ferror(rs.stats);
        bad |= fclose(rs.stats) != 0;
        if (!bad)
            rename(stats_tmp, stats_path);
        else
            remove(stats_tmp);
    }
    for (int i = 0; i < rs.nstages; i++)
        free(rs.files[i]);
    free(rs.files);
    free(rs.times);
    return rc;
}

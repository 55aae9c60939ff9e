/*
 * context.c: the context that owns error state, options, logging, the
 * interrupt flag and the solver cache (STYLE.md: one context owns everything).
 */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "internal.h"
#include "memory.h"
#include "solver.h"

int sprout_ctx_create(sprout_ctx **out)
{
    if (!out)
        return SPROUT_EMISUSE;
    sprout_ctx *ctx = sp_calloc(1, sizeof *ctx);
    *out = ctx;
    if (!ctx)
        return SPROUT_ENOMEM;
    sp_options_defaults(&ctx->opt);
    return SPROUT_OK;
}

void sprout_ctx_destroy(sprout_ctx **pctx)
{
    if (!pctx || !*pctx)
        return;
    sp_solver_destroy(&(*pctx)->solver);
    free(*pctx);
    *pctx = NULL;
}

const char *sprout_errmsg(const sprout_ctx *ctx) { return ctx ? ctx->errmsg : "no context"; }
int sprout_errcode(const sprout_ctx *ctx) { return ctx ? ctx->errcode : SPROUT_EMISUSE; }

static int vset(sprout_ctx *ctx, int code, const char *fmt, va_list ap)
{
    if (!ctx)
        return code;
    vsnprintf(ctx->errmsg, sizeof ctx->errmsg, fmt, ap);
    ctx->errcode = code;
    return code;
}

int sp_error(sprout_ctx *ctx, int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vset(ctx, code, fmt, ap);
    va_end(ap);
    return code;
}

/* one address per thread, to tell the thread running a step from others */
static _Thread_local char thread_marker;

int sp_ctx_enter(sprout_ctx *ctx, const char *fn)
{
    uintptr_t me = (uintptr_t)&thread_marker;
    if (atomic_exchange(&ctx->busy, 1)) {
        /* owner is 0 or the running thread's marker, never another's: a
         * message only for the running thread itself */
        if (atomic_load(&ctx->owner) == me)
            return sp_misuse(ctx, fn, "a step or run is in progress on this context (this is "
                                      "its interaction function)");
        return SPROUT_EMISUSE;
    }
    atomic_store(&ctx->owner, me);
    return SPROUT_OK;
}

void sp_ctx_leave(sprout_ctx *ctx)
{
    atomic_store(&ctx->owner, 0);
    atomic_store(&ctx->busy, 0);
}

int sp_misuse(sprout_ctx *ctx, const char *fn, const char *fmt, ...)
{
    char what[sizeof ctx->errmsg];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(what, sizeof what, fmt, ap);
    va_end(ap);
    return sp_error(ctx, SPROUT_EMISUSE, "%s: %s", fn, what);
}

int sprout_set_error(sprout_ctx *ctx, int code, const char *fmt, ...)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, fmt);
    va_list ap;
    va_start(ap, fmt);
    vset(ctx, code, fmt, ap);
    va_end(ap);
    return code;
}

void sprout_set_log(sprout_ctx *ctx, sprout_log_fn fn, void *ud)
{
    if (!ctx)
        return;
    ctx->log = fn;
    ctx->log_ud = ud;
}

void sp_log(sprout_ctx *ctx, const char *fmt, ...)
{
    char buf[1024];
    va_list ap;
    /* [PETSc backend] with MPI ranks, rank 0 alone speaks */
    if (!ctx || !ctx->log || sprout_mpi_rank() != 0)
        return;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    ctx->log(ctx->log_ud, buf);
}

void sprout_interrupt(sprout_ctx *ctx)
{
    if (ctx)
        ctx->interrupted = 1;
}

double sp_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void sprout_last_stats_sized(const sprout_ctx *ctx, sprout_step_stats *out, size_t size)
{
    if (!out)
        return;
    sprout_step_stats s = ctx ? ctx->stats : (sprout_step_stats){0};
    memcpy(out, &s, size < sizeof s ? size : sizeof s);
}

const char *sprout_version(void) { return SPROUT_VERSION; }
int sprout_version_number(void) { return SPROUT_VERSION_NUMBER; }

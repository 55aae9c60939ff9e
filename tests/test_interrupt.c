/*
 * sprout_interrupt: a request honoured once. A run stopped by it (from its
 * rule, as the Lua binding's signal hook does, or from another thread)
 * returns SPROUT_EINTERRUPT with the step in its message, its stages stay
 * on disk, and the next run on the same context goes on.
 */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "check.h"
#include "sprout.h"

static int grow(void *ud, sprout_ctx *ctx, sprout_mesh *m, double t, double dt, int step)
{
    (void)t; (void)dt;
    int mode = ud ? *(int *)ud : 0;
    if (step == 2 && mode == 1)
        sprout_interrupt(ctx); /* the rule asks, the run stops after this step */
    if (step == 2 && mode == 2) {
        sprout_interrupt(ctx); /* the binding's hook: the rule itself is stopped */
        return sprout_set_error(ctx, SPROUT_EINTERRUPT, "interrupted at step %d, in the rule", step);
    }
    const char *k[] = {"KPAR", "KPAR2", "KPER"};
    for (int f = 0; f < 3; f++) {
        double *v = sprout_field_write(m, sprout_field_find(m, k[f]));
        for (int i = 0; i < sprout_mesh_num_vertices(m); i++)
            v[i] = 1;
    }
    if (mode == 3) { /* slow steps, for the other thread to land in */
        struct timespec ts = {0, 20 * 1000 * 1000};
        nanosleep(&ts, NULL);
    }
    return 0;
}

typedef struct {
    sprout_ctx *ctx;
} stopper;

static void *stop_later(void *p)
{
    struct timespec ts = {0, 60 * 1000 * 1000};
    nanosleep(&ts, NULL);
    sprout_interrupt(((stopper *)p)->ctx);
    return NULL;
}

static int run_once(sprout_ctx *ctx, int mode, const char *dir, int *steps)
{
    sprout_mesh *m = NULL;
    CHECK_OK(ctx, sprout_mesh_cube(ctx, 1, 2, &m));
    int rc = sprout_run(ctx, m, grow, &mode, dir, "r", NULL);
    *steps = sprout_mesh_step_number(m);
    sprout_mesh_destroy(&m);
    return rc;
}

int main(void)
{
    sprout_ctx *ctx;
    CHECK_OK(NULL, sprout_ctx_create(&ctx));
    CHECK_OK(ctx, sprout_option_set(ctx, "steps", "5"));
    CHECK_OK(ctx, sprout_option_set(ctx, "dt", "0.05"));
    char dir[64];
    int steps;
    for (int mode = 1; mode <= 3; mode++) {
        pthread_t th;
        stopper s = {ctx};
        if (mode == 3)
            CHECK(pthread_create(&th, NULL, stop_later, &s) == 0);
        snprintf(dir, sizeof dir, "interrupt_%d_a", mode);
        int rc = run_once(ctx, mode, dir, &steps);
        if (mode == 3)
            pthread_join(th, NULL);
        CHECK_MSG(rc == SPROUT_EINTERRUPT, "mode %d: run returned %d (%s)", mode, rc, sprout_errmsg(ctx));
        CHECK_MSG(strstr(sprout_errmsg(ctx), "interrupted") != NULL, "mode %d: message '%s'", mode,
                  sprout_errmsg(ctx));
        CHECK_MSG(steps < 5, "mode %d: %d steps ran", mode, steps);
        printf("mode %d: stopped after %d steps: %s\n", mode, steps, sprout_errmsg(ctx));
        /* honoured: the next run goes on */
        snprintf(dir, sizeof dir, "interrupt_%d_b", mode);
        rc = run_once(ctx, 0, dir, &steps);
        CHECK_MSG(rc == SPROUT_OK && steps == 5, "mode %d: the next run: rc %d, %d steps (%s)", mode, rc,
                  steps, sprout_errmsg(ctx));
    }
    sprout_ctx_destroy(&ctx);
    CHECK_DONE();
}

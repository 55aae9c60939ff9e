/*
 * Threads and re-entrancy, as include/sprout.h states them:
 *  - two contexts, each with its own mesh, stepped from two threads at once
 *    give the bits one thread gives;
 *  - one context used from a second thread while a run is in progress on
 *    it: the second call is refused (SPROUT_EMISUSE), the run unharmed;
 *  - an interaction function may call back into the API (read, write
 *    fields, set a diffusion, log), but a step or run of its own context
 *    from inside it is refused with a message;
 *  - sprout_interrupt from a signal handler stops the run.
 */
#include <pthread.h>
#include <signal.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "check.h"
#include "sprout.h"

static int rule(void *ud, sprout_ctx *ctx, sprout_mesh *m, double t, double dt, int step)
{
    (void)ud; (void)t; (void)dt; (void)step;
    const double *x0 = sprout_mesh_initial_positions(m);
    double *kp = sprout_field_write(m, sprout_field_find(m, "KPAR"));
    double *kr = sprout_field_write(m, sprout_field_find(m, "KPER"));
    for (int i = 0; i < sprout_mesh_num_vertices(m); i++) {
        kp[i] = 0.5 + x0[3 * i] * x0[3 * i];
        kr[i] = 0.2;
    }
    return sprout_field_set_diffusion(ctx, m, sprout_field_find(m, "POL"), 0.1);
}

typedef struct job {
    sprout_ctx *ctx;
    sprout_mesh *m;
    int steps, rc;
} job;

static void *stepper(void *p)
{
    job *j = p;
    for (int s = 0; s < j->steps && !j->rc; s++)
        j->rc = sprout_step(j->ctx, j->m, rule, NULL);
    return NULL;
}

static void make(job *j, int steps)
{
    memset(j, 0, sizeof *j);
    CHECK_OK(NULL, sprout_ctx_create(&j->ctx));
    CHECK_OK(j->ctx, sprout_mesh_sphere(j->ctx, 1.0, 6, &j->m)); /* ~3,000 vertices: AMG, threads */
    CHECK_OK(j->ctx, sprout_option_set(j->ctx, "dt", "0.05"));
    int pol = sprout_field_find(j->m, "POL");
    double *p = sprout_field_write(j->m, pol);
    const double *x = sprout_mesh_positions(j->m);
    for (int i = 0; i < sprout_mesh_num_vertices(j->m); i++)
        p[i] = x[3 * i + 2];
    j->steps = steps;
}

static void drop(job *j)
{
    sprout_mesh_destroy(&j->m);
    sprout_ctx_destroy(&j->ctx);
}

/* ---- a rule that holds its step until the main thread says */
static atomic_int inside, release;
static int holds(void *ud, sprout_ctx *ctx, sprout_mesh *m, double t, double dt, int step)
{
    atomic_store(&inside, 1);
    while (!atomic_load(&release))
        nanosleep(&(struct timespec){0, 1000 * 1000}, NULL);
    return rule(ud, ctx, m, t, dt, step);
}
static void *holder(void *p)
{
    job *j = p;
    j->rc = sprout_step(j->ctx, j->m, holds, NULL);
    return NULL;
}

/* ---- a rule that calls back into the API */
static int nested_rc = 1, nested_done;
static char nested_msg[1024];
static int calls_back(void *ud, sprout_ctx *ctx, sprout_mesh *m, double t, double dt, int step)
{
    sprout_shape sh;
    if (sprout_mesh_shape(ctx, m, &sh) || !(sh.volume > 0))
        return sprout_set_error(ctx, SPROUT_ECALLBACK, "shape from the rule failed");
    if (!nested_done) {
        nested_done = 1;
        nested_rc = sprout_step(ctx, m, NULL, NULL);
        snprintf(nested_msg, sizeof nested_msg, "%s", sprout_errmsg(ctx));
    }
    return rule(ud, ctx, m, t, dt, step);
}

/* ---- the interrupt from a signal handler */
static sprout_ctx *signal_ctx;
static void on_usr1(int sig)
{
    (void)sig;
    sprout_interrupt(signal_ctx);
}
static int raises(void *ud, sprout_ctx *ctx, sprout_mesh *m, double t, double dt, int step)
{
    if (step == 2)
        raise(SIGUSR1); /* the run stops after this step */
    return rule(ud, ctx, m, t, dt, step);
}

int main(void)
{
    /* 1. two contexts in two threads: the bits of one thread */
    job a, b, ref;
    make(&a, 4);
    make(&b, 4);
    make(&ref, 4);
    stepper(&ref);
    CHECK_OK(ref.ctx, ref.rc);
    pthread_t ta, tb;
    CHECK(pthread_create(&ta, NULL, stepper, &a) == 0);
    CHECK(pthread_create(&tb, NULL, stepper, &b) == 0);
    pthread_join(ta, NULL);
    pthread_join(tb, NULL);
    CHECK_MSG(a.rc == 0 && b.rc == 0, "threaded steps failed: %d %d", a.rc, b.rc);
    size_t nb = 3 * (size_t)sprout_mesh_num_vertices(ref.m) * sizeof(double);
    CHECK(memcmp(sprout_mesh_positions(a.m), sprout_mesh_positions(ref.m), nb) == 0);
    CHECK(memcmp(sprout_mesh_positions(b.m), sprout_mesh_positions(ref.m), nb) == 0);
    printf("two contexts in two threads: %d vertices, 4 steps each, bit-identical to one thread\n",
           sprout_mesh_num_vertices(ref.m));

    /* 2. one context from two threads: thread A is inside a step (its rule
     * waits for the main thread), the main thread's step on A's context is
     * refused with the code alone, then A finishes unharmed */
    drop(&a);
    make(&a, 1);
    CHECK(pthread_create(&ta, NULL, holder, &a) == 0);
    while (!atomic_load(&inside))
        nanosleep(&(struct timespec){0, 1000 * 1000}, NULL);
    sprout_mesh *other = NULL;
    CHECK_OK(b.ctx, sprout_mesh_cube(b.ctx, 1, 1, &other));
    int rc2 = sprout_step(a.ctx, other, NULL, NULL);
    atomic_store(&release, 1);
    pthread_join(ta, NULL);
    CHECK_MSG(rc2 == SPROUT_EMISUSE, "a step from a second thread during a step: %d", rc2);
    CHECK_MSG(a.rc == 0, "the first thread's step failed: %s", sprout_errmsg(a.ctx));
    CHECK(sprout_mesh_step_number(other) == 0 && sprout_mesh_step_number(a.m) == 1);
    sprout_mesh_destroy(&other);
    printf("one context from two threads: the second thread's step refused (SPROUT_EMISUSE)\n");

    /* 3. a rule calling back into the API; a nested step refused */
    CHECK_OK(a.ctx, sprout_step(a.ctx, a.m, calls_back, NULL));
    CHECK_OK(a.ctx, sprout_step(a.ctx, a.m, calls_back, NULL));
    CHECK_MSG(nested_rc == SPROUT_EMISUSE && strstr(nested_msg, "in progress"),
              "nested step: rc %d, '%s'", nested_rc, nested_msg);
    printf("a rule calling back: reads and writes work, its nested step refused: %s\n", nested_msg);

    /* 4. sprout_interrupt from a signal handler */
    drop(&b);
    make(&b, 0);
    signal_ctx = b.ctx;
    signal(SIGUSR1, on_usr1);
    CHECK_OK(b.ctx, sprout_option_set(b.ctx, "steps", "6"));
    int rc = sprout_run(b.ctx, b.m, raises, NULL, "threads_signal", "s", NULL);
    CHECK_MSG(rc == SPROUT_EINTERRUPT, "run after SIGUSR1: %d (%s)", rc, sprout_errmsg(b.ctx));
    printf("interrupt from a signal handler: %s\n", sprout_errmsg(b.ctx));
    drop(&a);
    drop(&b);
    drop(&ref);
    CHECK_DONE();
}

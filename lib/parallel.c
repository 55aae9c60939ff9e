/*
 * parallel.c: deterministic reductions and the vector kernels of conjugate
 * gradients (see parallel.h).
 */
#define _GNU_SOURCE /* RTLD_DEFAULT */
#include <dlfcn.h>
#include <pthread.h>
#include <stdlib.h>

#include "internal.h"
#include "memory.h"

int sp_team_max(void)
{
#ifdef _OPENMP
    return omp_get_max_threads();
#else
    return 1;
#endif
}

int sprout_threads(void) { return sp_team_max(); }

/* per calling thread, so that two contexts stepped from two host threads
 * each have their own */
static _Thread_local int team_size;
static _Thread_local long team_regions;

/* called once per region, in its num_threads clause, by the thread that
 * starts it */
int sp_team(void)
{
    team_regions++;
    return team_size > 0 ? team_size : sp_team_max();
}

void sp_team_set(int n) { team_size = n > 0 ? n : 0; }

long sp_team_regions(int reset)
{
    long r = team_regions;
    if (reset)
        team_regions = 0;
    return r;
}

/* ---- the adaptive team controller (parallel.h) */

/* The full team is used while an empty region's latency stays below this
 * fraction of the time the last step spent per region (on an idle machine
 * the latency is ~1-5 us against 20-500 us per region; while a competitor
 * holds a core it is ~1-10 ms). */
#define LATENCY_SHARE 0.25
/* before any step has been timed: the time per region assumed */
#define FIRST_REGION_TIME 200e-6
/* empty regions timed per probe; the first, which may wake sleeping
 * workers, is not counted */
#define PROBE_REGIONS 5
/* on one thread, probe again after 1, 2, 4 ... this many steps; after a
 * full-team step that did not pay, up to GAP_FAILED */
#define GAP_MAX 32
#define GAP_FAILED 256
/* a full-team step pays when its time per region and vertex is below this
 * fraction of the last one-thread step's (two idle threads: ~0.55) */
#define FULL_PAYS 0.85
/* a one-thread step older than this many steps no longer judges */
#define ONE_FRESH 64

static double probe_latency(int team)
{
#ifdef _OPENMP
    double sum = 0;
    for (int k = 0; k < PROBE_REGIONS; k++) {
        double t0 = sp_now();
        SP_PRAGMA(omp parallel num_threads(team))
        {
            __asm__ __volatile__("" ::: "memory");
        }
        if (k > 0)
            sum += sp_now() - t0;
    }
    return sum / (PROBE_REGIONS - 1);
#else
    (void)team;
    return 0;
#endif
}

void sp_teamctl_begin(sp_teamctl *tc, int threads)
{
    int max = sp_team_max();
    sp_team_regions(1);
    if (threads > 0) {
        tc->fixed = 1;
        tc->cur = threads < max ? threads : max;
        tc->max = max;
        sp_team_set(tc->cur);
        return;
    }
    if (tc->fixed || tc->cur == 0 || tc->max != max)
        /* first step, or the host changed OpenMP's thread count */
        *tc = (sp_teamctl){.cur = max, .max = max};
    if (max > 1 && (tc->cur == max || --tc->wait <= 0)) {
        /* a step that entered no region (a small mesh) needs no team */
        double per_region = tc->last_regions > 0 ? tc->last_time / (double)tc->last_regions
                            : tc->last_time > 0  ? 0
                                                 : FIRST_REGION_TIME;
        if (per_region > 0) {
            tc->latency = probe_latency(max);
            tc->probes++;
            int want = tc->latency <= LATENCY_SHARE * per_region ? max : 1;
            if (want != tc->cur) {
                tc->cur = want;
                tc->switches++;
            }
            if (tc->cur == 1) {
                /* a probe that found the team slow: back off, at most to
                 * GAP_MAX (GAP_FAILED only after a step that did not pay) */
                if (tc->gap < GAP_MAX)
                    tc->gap = tc->gap ? 2 * tc->gap : 1;
                tc->wait = tc->gap;
            }
        }
    }
    sp_team_set(tc->cur);
}

void sp_teamctl_end(sp_teamctl *tc, double seconds, int nv)
{
    tc->last_time = seconds;
    tc->last_regions = sp_team_regions(0);
    if (tc->fixed || tc->max <= 1 || tc->last_regions <= 0 || nv <= 0)
        return;
    double per = seconds / ((double)tc->last_regions * nv);
    tc->since_one++;
    if (tc->cur == 1) {
        tc->per_one = per;
        tc->since_one = 0;
    } else if (tc->per_one > 0 && tc->since_one <= ONE_FRESH && per <= FULL_PAYS * tc->per_one) {
        tc->gap = 0; /* the team pays: a later drop to one thread backs off from the start */
    } else if (tc->per_one > 0 && tc->since_one <= ONE_FRESH) {
        /* the probe saw a quiet moment, the step did not: back to one
         * thread, and wait longer before trying again */
        tc->cur = 1;
        tc->switches++;
        tc->gap = tc->gap ? (2 * tc->gap < GAP_FAILED ? 2 * tc->gap : GAP_FAILED) : 2;
        tc->wait = tc->gap;
    }
}

/* ---- OpenBLAS on one thread under CHOLMOD (parallel.h) */

typedef void (*blas_set_fn)(int);
typedef int (*blas_get_fn)(void);
static blas_set_fn blas_set;
static blas_get_fn blas_get;
static pthread_once_t blas_once = PTHREAD_ONCE_INIT;
static pthread_mutex_t blas_lock = PTHREAD_MUTEX_INITIALIZER;
static int blas_users, blas_saved;

static void blas_find(void)
{
    /* whichever OpenBLAS the process's CHOLMOD resolves its BLAS to
     * (looked up, not linked, so that another BLAS also works) */
    blas_set = (blas_set_fn)dlsym(RTLD_DEFAULT, "openblas_set_num_threads");
    blas_get = (blas_get_fn)dlsym(RTLD_DEFAULT, "openblas_get_num_threads");
    if (!blas_get)
        blas_set = NULL;
}

void sp_blas_serial_begin(void)
{
    pthread_once(&blas_once, blas_find);
    if (!blas_set)
        return;
    pthread_mutex_lock(&blas_lock);
    if (blas_users++ == 0) {
        blas_saved = blas_get();
        if (blas_saved != 1)
            blas_set(1);
    }
    pthread_mutex_unlock(&blas_lock);
}

void sp_blas_serial_end(void)
{
    if (!blas_set)
        return;
    pthread_mutex_lock(&blas_lock);
    if (--blas_users == 0 && blas_saved != 1)
        blas_set(blas_saved);
    pthread_mutex_unlock(&blas_lock);
}

/* partial sums on the stack up to this many doubles */
#define SP_PAR_STACK 1024

void sp_par_sum(int n, int width, sp_chunk_sum_fn fn, void *ud, double *total)
{
    int nc = (n + SP_PAR_CHUNK - 1) / SP_PAR_CHUNK;
    size_t np = (size_t)nc * width;
    double stack[SP_PAR_STACK], *part = np <= SP_PAR_STACK ? stack : sp_malloc(np * sizeof *part);
    for (int k = 0; k < width; k++)
        total[k] = 0;
    if (!part) {
        /* no memory for the partials: the same chunks in the same order */
        double t[SP_PAR_MAX_WIDTH];
        for (int c = 0; c < nc; c++) {
            int lo = c * SP_PAR_CHUNK, hi = lo + SP_PAR_CHUNK < n ? lo + SP_PAR_CHUNK : n;
            fn(ud, lo, hi, t);
            for (int k = 0; k < width; k++)
                total[k] += t[k];
        }
        return;
    }
    SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) if (n >= SP_PAR_MIN))
    for (int c = 0; c < nc; c++) {
        int lo = c * SP_PAR_CHUNK, hi = lo + SP_PAR_CHUNK < n ? lo + SP_PAR_CHUNK : n;
        fn(ud, lo, hi, part + (size_t)c * width);
    }
    for (int c = 0; c < nc; c++)
        for (int k = 0; k < width; k++)
            total[k] += part[(size_t)c * width + k];
    if (part != stack)
        free(part);
}

typedef struct dot_args {
    const double *a, *b;
} dot_args;

static void dot_chunk(void *ud, int lo, int hi, double *out)
{
    const dot_args *d = ud;
    double t = 0;
    for (int i = lo; i < hi; i++)
        t += d->a[i] * d->b[i];
    out[0] = t;
}

double sp_par_dot(const double *a, const double *b, int n)
{
    dot_args d = {a, b};
    double s;
    sp_par_sum(n, 1, dot_chunk, &d, &s);
    return s;
}

double sp_par_cg_update(double *x, double *r, const double *p, const double *q, double alpha,
                        int n)
{
    SP_PAR_FOR(n)
    for (int i = 0; i < n; i++) {
        x[i] += alpha * p[i];
        r[i] -= alpha * q[i];
    }
    return sp_par_dot(r, r, n);
}

void sp_par_xpby(const double *z, double beta, double *p, int n)
{
    SP_PAR_FOR(n)
    for (int i = 0; i < n; i++)
        p[i] = z[i] + beta * p[i];
}

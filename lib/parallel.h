/*
 * parallel.h: the engine's shared-memory parallelism (OpenMP when built
 * with it, serial otherwise) and the rule that keeps it deterministic:
 * every result is independent of the number of threads. Loops whose
 * iterations write disjoint data are split freely; sums are taken over
 * fixed chunks of SP_PAR_CHUNK items whose partial sums are added in chunk
 * order, so the rounding is the same for 1 or 64 threads; element loops
 * that scatter into shared arrays run colour by colour (sparse.h), no two
 * elements of a colour sharing a vertex.
 */
#ifndef SPROUT_PARALLEL_H
#define SPROUT_PARALLEL_H

#ifdef _OPENMP
#include <omp.h>
#define SP_PRAGMA(x) _Pragma(#x)
#else
#define SP_PRAGMA(x)
#endif

/* items per chunk of a deterministic reduction */
#define SP_PAR_CHUNK 2048
/* below this many items a loop stays on the calling thread */
#define SP_PAR_MIN 4096

/* The team size of the engine's parallel regions started from the calling
 * thread. Every region names it (num_threads), so the library never
 * changes OpenMP's own settings (the host's nthreads-var). sp_team_set(0)
 * gives OpenMP's default (OMP_NUM_THREADS, else one thread per core); the
 * step sets it per step from the context's team controller (sp_team_*). */
int sp_team(void);
void sp_team_set(int n);
/* regions started from this thread since the count was last reset */
long sp_team_regions(int reset);
/* the most threads a region may use: OpenMP's default, 1 without OpenMP */
int sp_team_max(void);

/* "#pragma omp parallel for" over n items, serial when n is small */
#define SP_PAR_FOR(n)                                                                              \
    SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) if ((n) >= SP_PAR_MIN))

/* The adaptive team controller of a context (one per context, used by its
 * steps). Threads that wait at a barrier for a sibling the kernel has
 * descheduled (another process wants the core) cost a scheduler time slice,
 * milliseconds, at each of the hundreds of parallel regions of a step: on a
 * busy machine two threads are then several times slower than one, while
 * on an idle one they are ~1.8x faster. Before a step the controller times
 * a few empty parallel regions of the full team (microseconds when idle)
 * and compares that latency with the time the last step spent per region:
 * the full team when the latency is a small part of it, one thread
 * otherwise; on one thread it looks again after 1, 2, 4 ... 32 steps. A
 * probe samples a moment; the steps themselves say whether the full team
 * paid: a full-team step that was not clearly faster per region and vertex
 * than the last one-thread step sends the context back to one thread and
 * doubles the wait (up to 256 steps).
 * Results do not depend on the team size, so a switch never changes an
 * answer. */
typedef struct sp_teamctl {
    int cur;            /* the team size in use, 0 before the first step */
    int max;            /* sp_team_max() when cur was chosen */
    int fixed;          /* option threads > 0: that size, no probing */
    int wait, gap;      /* on one thread: steps to the next probe, and the backoff */
    double last_time;   /* engine seconds of the last step (without the rule) */
    long last_regions;  /* parallel regions it entered */
    double latency;     /* the last probe: mean seconds of an empty full-team region */
    double per_one;     /* seconds per region and vertex of the last one-thread step (0: none) */
    int since_one;      /* steps since then */
    int probes, switches;
} sp_teamctl;

/* At the start of a step: choose and set the team for it (threads: the
 * option's value, 0 adaptive). Starts counting the step's regions. */
void sp_teamctl_begin(sp_teamctl *tc, int threads);
/* At the end of a step on nv vertices that took `seconds` outside the
 * interaction rule. */
void sp_teamctl_end(sp_teamctl *tc, double seconds, int nv);

/* Threaded BLAS under CHOLMOD: OpenBLAS splits its kernels by its own
 * thread count (OPENBLAS_NUM_THREADS, else one per core), and the factor
 * then differs in the last bits with it. Between begin and end the
 * process's OpenBLAS runs on one thread; end restores the host's setting
 * when the last concurrent user leaves. A no-op with a BLAS that is not
 * OpenBLAS. */
void sp_blas_serial_begin(void);
void sp_blas_serial_end(void);

/* The deterministic sum: fn(ud, lo, hi, out) writes `width` partial sums
 * (width <= SP_PAR_MAX_WIDTH) of items [lo, hi) for each chunk of
 * SP_PAR_CHUNK items, in parallel; total[k] adds them in chunk order. */
#define SP_PAR_MAX_WIDTH 16
typedef void (*sp_chunk_sum_fn)(void *ud, int lo, int hi, double *out);
void sp_par_sum(int n, int width, sp_chunk_sum_fn fn, void *ud, double *total);

/* sum_i a[i] b[i] (sp_par_sum) */
double sp_par_dot(const double *a, const double *b, int n);
/* x += alpha p; r -= alpha q; returns r . r (the CG update, fused) */
double sp_par_cg_update(double *x, double *r, const double *p, const double *q, double alpha,
                        int n);
/* p = z + beta p */
void sp_par_xpby(const double *z, double beta, double *p, int n);

#endif

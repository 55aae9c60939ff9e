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

/* "#pragma omp parallel for" over n items, serial when n is small */
#define SP_PAR_FOR(n) SP_PRAGMA(omp parallel for schedule(static) if ((n) >= SP_PAR_MIN))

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

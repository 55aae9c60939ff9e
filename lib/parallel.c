/*
 * parallel.c: deterministic reductions and the vector kernels of conjugate
 * gradients (see parallel.h).
 */
#include <stdlib.h>

#include "parallel.h"
#include "sprout.h"

int sprout_threads(void)
{
#ifdef _OPENMP
    return omp_get_max_threads();
#else
    return 1;
#endif
}

/* partial sums on the stack up to this many doubles */
#define SP_PAR_STACK 1024

void sp_par_sum(int n, int width, sp_chunk_sum_fn fn, void *ud, double *total)
{
    int nc = (n + SP_PAR_CHUNK - 1) / SP_PAR_CHUNK;
    size_t np = (size_t)nc * width;
    double stack[SP_PAR_STACK], *part = np <= SP_PAR_STACK ? stack : malloc(np * sizeof *part);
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
    SP_PRAGMA(omp parallel for schedule(static) if (n >= SP_PAR_MIN))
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

/*
 * parallel.c: deterministic reductions and the vector kernels of conjugate
 * gradients (see parallel.h).
 */
#include <stdlib.h>

#include "parallel.h"
#include "sprout.h"

int sprout_threads(void) { return sp_par_threads(); }

int sp_par_threads(void)
{
#ifdef _OPENMP
    return omp_get_max_threads();
#else
    return 1;
#endif
}

/* partial sums on the stack up to this many chunks (n <= 2M items) */
#define SP_PAR_STACK 1024

double sp_par_dot(const double *a, const double *b, int n)
{
    int nc = (n + SP_PAR_CHUNK - 1) / SP_PAR_CHUNK;
    double stack[SP_PAR_STACK], *part = nc <= SP_PAR_STACK ? stack : malloc((size_t)nc * sizeof *part);
    double s = 0;
    if (!part) {
        /* no memory for the partials: the same chunked order, serially */
        for (int c = 0; c < nc; c++) {
            double t = 0;
            for (int i = c * SP_PAR_CHUNK; i < n && i < (c + 1) * SP_PAR_CHUNK; i++)
                t += a[i] * b[i];
            s += t;
        }
        return s;
    }
    SP_PRAGMA(omp parallel for schedule(static) if (n >= SP_PAR_MIN))
    for (int c = 0; c < nc; c++) {
        int lo = c * SP_PAR_CHUNK, hi = lo + SP_PAR_CHUNK < n ? lo + SP_PAR_CHUNK : n;
        double t = 0;
        for (int i = lo; i < hi; i++)
            t += a[i] * b[i];
        part[c] = t;
    }
    for (int c = 0; c < nc; c++)
        s += part[c];
    if (part != stack)
        free(part);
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

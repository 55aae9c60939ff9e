/*
 * spmv_bench.c: the elastic matrix's product y = A x in its two storages
 * (bench/README.md section 9), side by side on one sphere's pattern: the
 * full form (every 3x3 block) and the symmetric one (option
 * matrix_storage = symmetric: the blocks on and above the diagonal, those
 * below read transposed through the slot map). Rounds alternate the two;
 * prints the median and minimum seconds per product of each, the ratio of
 * the medians, the bytes of values each reads, and how far the blocks lie
 * from the diagonal in the generator's vertex order (what the symmetric
 * form's transposed reads depend on).
 * usage: build/spmv_bench [RESOLUTION [ROUNDS]]
 */
#include <stdio.h>
#include <stdlib.h>

#include "internal.h"
#include "parallel.h"
#include "sparse.h"

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int main(int argc, char **argv)
{
    int res = argc > 1 ? atoi(argv[1]) : 31, rounds = argc > 2 ? atoi(argv[2]) : 21;
    if (res < 1 || rounds < 1) {
        fprintf(stderr, "usage: spmv_bench [RESOLUTION [ROUNDS]]\n");
        return 2;
    }
    sprout_ctx *ctx;
    sprout_mesh *m;
    sp_pattern full, sym;
    if (sprout_ctx_create(&ctx) || sprout_mesh_sphere(ctx, 1.0, res, &m) ||
        sp_pattern_build(ctx, m, 3, &full) || sp_pattern_build(ctx, m, 3, &sym) ||
        sp_pattern_symmetric(ctx, &sym)) {
        fprintf(stderr, "spmv_bench: setup failed\n");
        return 1;
    }
    size_t nf = sp_pattern_nvalues(&full), ns = sp_pattern_nvalues(&sym);
    int n = full.n;
    double *vf = malloc(nf * sizeof *vf), *vs = malloc(ns * sizeof *vs);
    double *x = malloc((size_t)n * sizeof *x), *yf = malloc((size_t)n * sizeof *yf),
           *ys = malloc((size_t)n * sizeof *ys);
    double *tf = malloc((size_t)rounds * sizeof *tf), *ts = malloc((size_t)rounds * sizeof *ts);
    if (!vf || !vs || !x || !yf || !ys || !tf || !ts) {
        fprintf(stderr, "spmv_bench: out of memory\n");
        return 1;
    }
    /* a symmetric matrix: block (i, j) of the full form is the transpose
     * of block (j, i), and the symmetric form holds the same numbers */
    for (int v = 0; v < full.nv; v++)
        for (int q = full.rp[v]; q < full.rp[v + 1]; q++) {
            int u = full.ci[q], lo = v < u ? v : u, hi = v < u ? u : v;
            for (int i = 0; i < 3; i++)
                for (int k = 0; k < 3; k++) {
                    int a = v <= u ? i : k, b = v <= u ? k : i; /* entry (a, b) of (lo, hi) */
                    double val = 1.0 / (1 + (lo * 7 + hi * 3 + a * 3 + b) % 101);
                    vf[(size_t)q * 9 + (size_t)(3 * i + k)] = val;
                    if (v <= u)
                        vs[sp_pattern_slot(&sym, q) * 9 + (size_t)(3 * i + k)] = val;
                }
        }
    for (int i = 0; i < n; i++)
        x[i] = 1 + i % 13;
    for (int r = 0; r < rounds; r++) {
        double t = sp_now();
        sp_pattern_spmv(&full, vf, x, yf);
        tf[r] = sp_now() - t;
        t = sp_now();
        sp_pattern_spmv(&sym, vs, x, ys);
        ts[r] = sp_now() - t;
    }
    double dmax = 0;
    for (int i = 0; i < n; i++) {
        double d = yf[i] > ys[i] ? yf[i] - ys[i] : ys[i] - yf[i];
        dmax = d > dmax ? d : dmax;
    }
    long long far = 0;
    for (int v = 0; v < full.nv; v++)
        for (int q = full.rp[v]; q < full.rp[v + 1]; q++)
            far += abs(full.ci[q] - v) > 4096;
    double mf = median(tf, rounds), ms = median(ts, rounds);
    printf("vertices %d blocks %d far_blocks %.1f%% threads %d\n", full.nv, full.nnzb,
           100.0 * (double)far / full.nnzb, sp_team());
    printf("full      median %.5f s  min %.5f s  values %.1f MiB\n", mf, tf[0],
           (double)nf * 8 / 1048576);
    printf("symmetric median %.5f s  min %.5f s  values %.1f MiB (+ slot map %.1f MiB)\n", ms,
           ts[0], (double)ns * 8 / 1048576, (double)full.nnzb * 4 / 1048576);
    printf("symmetric / full: %.2f; largest difference of the products %.3g\n", ms / mf, dmax);
    return 0;
}

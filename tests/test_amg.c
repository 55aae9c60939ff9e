/*
 * test_amg.c: the smoothed-aggregation AMG preconditioner (lib/amg.c) on
 * the elasticity matrix of a sphere, assembled as lib/elasticity.c does
 * (P1 tetrahedra, isotropic, six auto-pinned dofs as identity rows):
 * CG + AMG reaches relative residual 1e-10, its iteration count hardly
 * grows with the mesh, the V-cycle is a symmetric operator, rank-deficient
 * and pinned cases, and a diagonally preconditioned CG baseline.
 *
 *   test_amg                      the test (ctest)
 *   test_amg bench [res ...]      timings at sphere resolutions (default
 *                                 9 13 17 22) and, with `cholmod` among the
 *                                 arguments, the CHOLMOD factorization too;
 *                                 theta=X sweeps=N coarse=N smooth=0|1 set AMG
 *                                 options
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <string.h>
#include <time.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "amg.h"
#include "elasticity.h"
#include "check.h"
#include "element.h"
#include "parallel.h"
#include "solver.h"
#include "sparse.h"
#include "sprout.h"

static uint64_t rng = 88172645463325252ULL;
static double urand(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

static void assemble(const sprout_mesh *m, const sp_pattern *p, double *vals,
                     const unsigned char *pin, double nu, double contrast)
{
    memset(vals, 0, sp_pattern_nvalues(p) * sizeof *vals);
    double Ke[12 * 12];
    for (int e = 0; e < m->ne; e++) {
        sp_elem_eval ev;
        if (sp_element_eval(m, m->x, e, &ev)) {
            fprintf(stderr, "inverted element %d\n", e);
            exit(1);
        }
        double E = 1;
        if (contrast != 1) {
            const int *c = &m->conn[4 * e];
            double cz = (m->x[3 * c[0] + 2] + m->x[3 * c[1] + 2] + m->x[3 * c[2] + 2] +
                         m->x[3 * c[3] + 2]) / 4;
            E = cz > 0.3 ? contrast : 1;
        }
        static const double zero_strain[6 * SP_MAXQ];
        double fe[18];
        sp_elastic_element(&ev, E, nu, zero_strain, Ke, fe);
        sp_pattern_add(p, e, &m->conn[4 * e], Ke, vals, pin);
    }
    for (int d = 0; d < p->n; d++)
        if (pin[d])
            *sp_pattern_diag(p, vals, d) = 1.0;
}

typedef struct problem {
    sprout_mesh *m;
    sp_pattern p;
    double *vals;
    unsigned char *pin;
    int n;
} problem;

static void problem_make(sprout_ctx *ctx, problem *pr, int res, double nu, double contrast)
{
    CHECK_OK(ctx, sprout_mesh_sphere(ctx, 1.0, res, &pr->m));
    CHECK_OK(ctx, sp_pattern_build(ctx, pr->m, 3, &pr->p));
    pr->n = pr->p.n;
    pr->vals = malloc(sp_pattern_nvalues(&pr->p) * sizeof *pr->vals);
    pr->pin = calloc((size_t)pr->n, 1);
    sp_elastic_auto_pins(pr->m, pr->pin); /* the engine's own pins */
    assemble(pr->m, &pr->p, pr->vals, pr->pin, nu, contrast);
}

static void problem_free(problem *pr)
{
    sp_pattern_free(&pr->p);
    free(pr->vals);
    free(pr->pin);
    sprout_mesh_destroy(&pr->m);
}

static double dot(const double *a, const double *b, int n)
{
    double s = 0;
    for (int i = 0; i < n; i++)
        s += a[i] * b[i];
    return s;
}

/* b = K x_true for a random x_true with the pinned entries zero */
static void make_rhs(const problem *pr, double *xt, double *b)
{
    for (int i = 0; i < pr->n; i++)
        xt[i] = pr->pin[i] ? 0 : urand() - 0.5;
    sp_pattern_spmv(&pr->p, pr->vals, xt, b);
}

static double true_relres(const problem *pr, const double *b, const double *x)
{
    double *q = malloc((size_t)pr->n * sizeof *q);
    sp_pattern_spmv(&pr->p, pr->vals, x, q);
    double s = 0;
    for (int i = 0; i < pr->n; i++)
        s += (b[i] - q[i]) * (b[i] - q[i]);
    free(q);
    return sqrt(s / dot(b, b, pr->n));
}

/* diagonally (Jacobi) preconditioned CG with sp_pattern_spmv: the
 * factor-free baseline */
static int jacobi_cg(const problem *pr, const double *b, double *x, double tol, int maxit)
{
    int n = pr->n;
    double *r = malloc(4 * (size_t)n * sizeof *r), *z = r + n, *p = z + n, *q = p + n;
    double *dinv = malloc((size_t)n * sizeof *dinv);
    for (int d = 0; d < n; d++)
        dinv[d] = 1 / *sp_pattern_diag(&pr->p, pr->vals, d);
    memset(x, 0, (size_t)n * sizeof *x);
    memcpy(r, b, (size_t)n * sizeof *r);
    double bn = sqrt(dot(b, b, n));
    for (int i = 0; i < n; i++)
        z[i] = dinv[i] * r[i];
    memcpy(p, z, (size_t)n * sizeof *p);
    double rz = dot(r, z, n);
    int it;
    for (it = 1; it <= maxit; it++) {
        sp_pattern_spmv(&pr->p, pr->vals, p, q);
        double alpha = rz / dot(p, q, n);
        for (int i = 0; i < n; i++)
            x[i] += alpha * p[i], r[i] -= alpha * q[i];
        if (sqrt(dot(r, r, n)) <= tol * bn)
            break;
        for (int i = 0; i < n; i++)
            z[i] = dinv[i] * r[i];
        double rz1 = dot(r, z, n);
        for (int i = 0; i < n; i++)
            p[i] = z[i] + rz1 / rz * p[i];
        rz = rz1;
    }
    free(r);
    free(dinv);
    return it;
}

static void print_stats(const sp_amg *amg)
{
    sp_amg_stats st;
    sp_amg_get_stats(amg, &st);
    printf("    levels %d:", st.levels);
    for (int l = 0; l < st.levels; l++)
        printf(" %d", st.n[l]);
    printf("  dofs; op complexity %.2f, grid %.2f, %.0f MB; setup %.3f s "
           "(convert %.3f, aggregate+QR %.3f, diag+smooth P %.3f, RAP %.3f, coarse %.3f)\n",
           st.op_complexity, st.grid_complexity, st.bytes / 1e6, st.t_setup, st.t_convert,
           st.t_aggregate, st.t_smooth_p, st.t_galerkin, st.t_coarse);
}

/* solve one problem; returns iterations (or -1) */
static int solve_case(sprout_ctx *ctx, int res, double nu, double contrast, const sp_amg_opts *o,
                      int verbose, double *t_setup, double *t_solve)
{
    problem pr;
    problem_make(ctx, &pr, res, nu, contrast);
    int n = pr.n;
    double *xt = malloc((size_t)n * sizeof *xt), *b = malloc((size_t)n * sizeof *b),
           *x = calloc((size_t)n, sizeof *x);
    make_rhs(&pr, xt, b);
    sp_amg *amg;
    double t0 = sp_now();
    CHECK_OK(ctx, sp_amg_setup_opts(ctx, &pr.p, pr.vals, pr.m->x, pr.pin, o, &amg));
    double t1 = sp_now();
    int its = -1;
    double rr;
    int rc = sp_amg_pcg(ctx, amg, &pr.p, pr.vals, b, x, 1e-10, 500, &its, &rr);
    double t2 = sp_now();
    CHECK_MSG(rc == 0, "res %d nu %g: %s", res, nu, sprout_errmsg(ctx));
    double tr = true_relres(&pr, b, x);
    CHECK_MSG(tr <= 1.01e-10, "res %d: true relres %g", res, tr);
    double err = 0, xn = 0;
    for (int i = 0; i < n; i++)
        err += (x[i] - xt[i]) * (x[i] - xt[i]), xn += xt[i] * xt[i];
    if (verbose) {
        printf("  sphere res %d nu %.2f E contrast %g: %d vertices, %d dofs: %d iterations, "
               "relres %.2e, |x - x_true|/|x_true| %.1e, setup %.3f s, solve %.3f s\n",
               res, nu, contrast, pr.m->nv, n, its, tr, sqrt(err / xn), t1 - t0, t2 - t1);
        print_stats(amg);
    }
    if (t_setup)
        *t_setup = t1 - t0;
    if (t_solve)
        *t_solve = t2 - t1;
    sp_amg_destroy(&amg);
    free(xt);
    free(b);
    free(x);
    problem_free(&pr);
    return rc == 0 ? its : -1;
}


/* CG on the problem's own matrix (sp_pattern_spmv, as lib/solver.c does)
 * preconditioned by a V-cycle that may come from other values */
static int pcg_ext(const problem *pr, const sp_amg *amg, const double *b, double *x, double tol,
                   int maxit)
{
    int n = pr->n;
    double *r = malloc(4 * (size_t)n * sizeof *r), *z = r + n, *p = z + n, *q = p + n;
    sp_pattern_spmv(&pr->p, pr->vals, x, q);
    for (int i = 0; i < n; i++)
        r[i] = b[i] - q[i];
    double bn = sqrt(dot(b, b, n));
    sp_amg_apply(amg, r, z);
    memcpy(p, z, (size_t)n * sizeof *p);
    double rz = dot(r, z, n);
    int it;
    for (it = 1; it <= maxit; it++) {
        sp_pattern_spmv(&pr->p, pr->vals, p, q);
        double alpha = rz / dot(p, q, n);
        for (int i = 0; i < n; i++)
            x[i] += alpha * p[i], r[i] -= alpha * q[i];
        if (sqrt(dot(r, r, n)) <= tol * bn)
            break;
        sp_amg_apply(amg, r, z);
        double rz1 = dot(r, z, n);
        for (int i = 0; i < n; i++)
            p[i] = z[i] + rz1 / rz * p[i];
        rz = rz1;
    }
    free(r);
    return it;
}

/* A hierarchy built for one matrix preconditions a changed one (the
 * "stale factor" use): a sheared and stretched configuration with a
 * stiffness contrast, solved with the V-cycle of the undeformed one. */
static void test_stale(sprout_ctx *ctx)
{
    problem pr;
    problem_make(ctx, &pr, 9, 0.3, 1);
    int n = pr.n;
    sp_amg *amg;
    CHECK_OK(ctx, sp_amg_setup(ctx, &pr.p, pr.vals, pr.m->x, pr.pin, &amg));
    double *xt = malloc((size_t)n * sizeof *xt), *b = malloc((size_t)n * sizeof *b),
           *x = calloc((size_t)n, sizeof *x);
    make_rhs(&pr, xt, b);
    int its0 = pcg_ext(&pr, amg, b, x, 1e-10, 500);
    CHECK(true_relres(&pr, b, x) <= 1.01e-10);
    double amp[3] = {0.05, 0.2, 0.5};
    for (int k = 0; k < 3; k++) {
        for (int v = 0; v < pr.m->nv; v++) {
            double *X = &pr.m->x[3 * v], *X0 = &pr.m->x0[3 * v];
            X[0] = X0[0] + amp[k] * X0[2];
            X[1] = X0[1];
            X[2] = (1 + amp[k]) * X0[2];
        }
        assemble(pr.m, &pr.p, pr.vals, pr.pin, 0.3, 1 + 10 * amp[k]);
        make_rhs(&pr, xt, b);
        memset(x, 0, (size_t)n * sizeof *x);
        int its = pcg_ext(&pr, amg, b, x, 1e-10, 500);
        double tr = true_relres(&pr, b, x);
        sp_amg *fresh;
        CHECK_OK(ctx, sp_amg_setup(ctx, &pr.p, pr.vals, pr.m->x, pr.pin, &fresh));
        memset(x, 0, (size_t)n * sizeof *x);
        int itsf = pcg_ext(&pr, fresh, b, x, 1e-10, 500);
        sp_amg_destroy(&fresh);
        printf("  stale hierarchy: shear/stretch %.2f, E contrast %.1f: %d iterations "
               "(fresh hierarchy %d, undeformed %d), relres %.1e\n",
               amp[k], 1 + 10 * amp[k], its, itsf, its0, tr);
        CHECK(tr <= 1.01e-10);
        if (k == 0) /* a small change: the old hierarchy still does well */
            CHECK_MSG(its < 2 * itsf, "stale %d fresh %d", its, itsf);
    }
    sp_amg_destroy(&amg);
    free(xt), free(b), free(x);
    problem_free(&pr);
}

/* Many Dirichlet dofs: the bottom cap clamped (3 dofs per vertex), the top
 * cap fixed in z only, no auto pins. */
static void test_dirichlet(sprout_ctx *ctx)
{
    problem pr;
    problem_make(ctx, &pr, 9, 0.3, 1);
    int n = pr.n, np = 0;
    memset(pr.pin, 0, (size_t)n);
    for (int v = 0; v < pr.m->nv; v++) {
        double z = pr.m->x[3 * v + 2];
        for (int k = 0; k < 3; k++)
            if (z < -0.8 || (z > 0.8 && k == 2))
                pr.pin[3 * v + k] = 1, np++;
    }
    assemble(pr.m, &pr.p, pr.vals, pr.pin, 0.3, 1);
    double *xt = malloc((size_t)n * sizeof *xt), *b = malloc((size_t)n * sizeof *b),
           *x = calloc((size_t)n, sizeof *x);
    make_rhs(&pr, xt, b);
    sp_amg *amg;
    CHECK_OK(ctx, sp_amg_setup(ctx, &pr.p, pr.vals, pr.m->x, pr.pin, &amg));
    int its;
    double rr;
    CHECK_OK(ctx, sp_amg_pcg(ctx, amg, &pr.p, pr.vals, b, x, 1e-10, 500, &its, &rr));
    double tr = true_relres(&pr, b, x);
    printf("  Dirichlet caps (%d pinned dofs): %d iterations, relres %.1e\n", np, its, tr);
    CHECK(tr <= 1.01e-10 && its < 60);
    /* pinned entries of the solution are exactly the (zero) right-hand side */
    double mx = 0;
    for (int i = 0; i < n; i++)
        if (pr.pin[i])
            mx = fmax(mx, fabs(x[i]));
    CHECK(mx == 0);
    sp_amg_destroy(&amg);
    free(xt), free(b), free(x);
    problem_free(&pr);
}

/* sp_pattern_spmv_multi: k products in one pass, each equal to the bit
 * to sp_pattern_spmv's */
static void test_spmv_multi(sprout_ctx *ctx)
{
    problem pr;
    problem_make(ctx, &pr, 6, 0.3, 1);
    int n = pr.n;
    double *x[SP_SPMV_MULTI], *y[SP_SPMV_MULTI], *z = malloc((size_t)n * sizeof *z);
    for (int j = 0; j < SP_SPMV_MULTI; j++) {
        x[j] = malloc((size_t)n * sizeof *x[j]);
        y[j] = malloc((size_t)n * sizeof *y[j]);
        for (int i = 0; i < n; i++)
            x[j][i] = urand() - 0.5;
    }
    for (int k = 1; k <= SP_SPMV_MULTI; k++) {
        sp_pattern_spmv_multi(&pr.p, pr.vals, k, (const double *const *)x, y);
        int same = 1;
        for (int j = 0; j < k; j++) {
            sp_pattern_spmv(&pr.p, pr.vals, x[j], z);
            same &= memcmp(z, y[j], (size_t)n * sizeof *z) == 0;
        }
        CHECK_MSG(same, "spmv_multi with %d vectors differs from spmv", k);
    }
    printf("  spmv_multi: 1..%d vectors equal to sp_pattern_spmv to the bit\n", SP_SPMV_MULTI);
    for (int j = 0; j < SP_SPMV_MULTI; j++)
        free(x[j]), free(y[j]);
    free(z);
    problem_free(&pr);
}

/* The V-cycle M on two random vectors x, y: |y.Mx - x.My| relative to
 * sqrt(x.Mx y.My) (its asymmetry), after checking x.Mx > 0 and y.My > 0
 * (positive definite); x, Mx are left in the caller's arrays. */
static double vcycle_asymmetry(const sp_amg *amg, int n, double *x, double *Mx)
{
    double *y = malloc((size_t)n * sizeof *y), *My = malloc((size_t)n * sizeof *My);
    for (int i = 0; i < n; i++)
        x[i] = urand() - 0.5, y[i] = urand() - 0.5;
    sp_amg_apply(amg, x, Mx);
    sp_amg_apply(amg, y, My);
    double a = dot(y, Mx, n), b = dot(x, My, n);
    CHECK(dot(x, Mx, n) > 0 && dot(y, My, n) > 0);
    double rel = fabs(a - b) / sqrt(dot(x, Mx, n) * dot(y, My, n));
    free(y), free(My);
    return rel;
}

static void test_symmetry(sprout_ctx *ctx)
{
    problem pr;
    problem_make(ctx, &pr, 9, 0.3, 1);
    int n = pr.n;
    sp_amg *amg;
    CHECK_OK(ctx, sp_amg_setup(ctx, &pr.p, pr.vals, pr.m->x, pr.pin, &amg));
    double *x = malloc((size_t)n * sizeof *x), *y = malloc((size_t)n * sizeof *y),
           *Mx = malloc((size_t)n * sizeof *Mx), *My = malloc((size_t)n * sizeof *My);
    double asym = vcycle_asymmetry(amg, n, x, Mx);
    printf("  V-cycle symmetry: |y.Mx - x.My| / sqrt(x.Mx y.My) = %.1e\n", asym);
    CHECK_MSG(asym <= 1e-10, "V-cycle asymmetry %g", asym);
    /* apply is deterministic and linear: M(2x) = 2 Mx */
    for (int i = 0; i < n; i++)
        y[i] = 2 * x[i];
    sp_amg_apply(amg, x, Mx);
    sp_amg_apply(amg, y, My);
    double e = 0;
    for (int i = 0; i < n; i++)
        e = fmax(e, fabs(My[i] - 2 * Mx[i]));
    CHECK_MSG(e < 1e-12 * sqrt(dot(My, My, n)), "nonlinear V-cycle %g", e);
    sp_amg_destroy(&amg);
    CHECK(amg == NULL);
    free(x), free(y), free(Mx), free(My);
    problem_free(&pr);
}

/* Level 0 of an elasticity system of more than 2^17 vertices restricts by
 * ranges of coarse rows, as many as a team may have threads: the V-cycle is
 * the same to the bit for 1, 2 and 3 threads (each coarse sum adds its
 * terms in ascending fine rows whatever the ranges), and symmetric (the
 * ranges together are P^T). */
static void test_restriction_ranges(sprout_ctx *ctx)
{
    problem pr;
    problem_make(ctx, &pr, 25, 0.3, 1);
    int n = pr.n;
    CHECK_MSG(pr.m->nv > (1 << 17), "%d vertices: too few for the ranges", pr.m->nv);
    double *x = malloc((size_t)n * sizeof *x), *Mx = malloc((size_t)n * sizeof *Mx);
    double *z[3];
#ifdef _OPENMP
    int max0 = omp_get_max_threads();
#endif
    for (int t = 1; t <= 3; t++) {
        /* the ranges follow the most threads a team may have */
#ifdef _OPENMP
        omp_set_num_threads(t);
#endif
        sp_team_set(t);
        sp_amg *amg;
        CHECK_OK(ctx, sp_amg_setup(ctx, &pr.p, pr.vals, pr.m->x, pr.pin, &amg));
        if (t == 2) {
            double asym = vcycle_asymmetry(amg, n, x, Mx);
            printf("  ranges (%d vertices): V-cycle asymmetry %.1e\n", pr.m->nv, asym);
            CHECK_MSG(asym <= 1e-10, "V-cycle asymmetry %g with restriction by ranges", asym);
        }
        for (int i = 0; i < n; i++)
            x[i] = sin(0.001 * i) + cos(0.0137 * i);
        z[t - 1] = malloc((size_t)n * sizeof *z[t - 1]);
        sp_amg_apply(amg, x, z[t - 1]);
        sp_amg_destroy(&amg);
    }
    sp_team_set(0);
#ifdef _OPENMP
    omp_set_num_threads(max0);
#endif
    CHECK_MSG(!memcmp(z[0], z[1], (size_t)n * sizeof *z[0]) &&
                  !memcmp(z[0], z[2], (size_t)n * sizeof *z[0]),
              "the V-cycle differs between 1, 2 and 3 threads");
    for (int t = 0; t < 3; t++)
        free(z[t]);
    free(x), free(Mx);
    problem_free(&pr);
}

static void test_baseline(sprout_ctx *ctx)
{
    problem pr;
    problem_make(ctx, &pr, 9, 0.3, 1);
    int n = pr.n;
    double *xt = malloc((size_t)n * sizeof *xt), *b = malloc((size_t)n * sizeof *b),
           *x = calloc((size_t)n, sizeof *x);
    make_rhs(&pr, xt, b);
    double t0 = sp_now();
    int jits = jacobi_cg(&pr, b, x, 1e-10, 20000);
    double t1 = sp_now();
    sp_amg *amg;
    memset(x, 0, (size_t)n * sizeof *x);
    CHECK_OK(ctx, sp_amg_setup(ctx, &pr.p, pr.vals, pr.m->x, pr.pin, &amg));
    int its;
    double rr;
    CHECK_OK(ctx, sp_amg_pcg(ctx, amg, &pr.p, pr.vals, b, x, 1e-10, 500, &its, &rr));
    double t2 = sp_now();
    printf("  baseline (res 9, %d dofs): Jacobi-CG %d iterations %.3f s; AMG-CG %d iterations "
           "%.3f s incl. setup\n",
           n, jits, t1 - t0, its, t2 - t1);
    CHECK_MSG(its * 10 < jits, "AMG %d vs Jacobi %d iterations", its, jits);
    /* without prolongator smoothing (plain aggregation) it converges too,
     * more slowly: smoothing is doing its job */
    sp_amg_opts o;
    sp_amg_default_opts(&o);
    o.smooth_p = 0;
    sp_amg *ua;
    CHECK_OK(ctx, sp_amg_setup_opts(ctx, &pr.p, pr.vals, pr.m->x, pr.pin, &o, &ua));
    memset(x, 0, (size_t)n * sizeof *x);
    int uits;
    CHECK_OK(ctx, sp_amg_pcg(ctx, ua, &pr.p, pr.vals, b, x, 1e-10, 2000, &uits, &rr));
    printf("  unsmoothed aggregation: %d iterations\n", uits);
    CHECK(uits > its);
    /* two sweeps before and after (the general sweep kernels): fewer
     * iterations, and the V-cycle still symmetric */
    sp_amg_default_opts(&o);
    o.sweeps = 2;
    sp_amg *s2;
    CHECK_OK(ctx, sp_amg_setup_opts(ctx, &pr.p, pr.vals, pr.m->x, pr.pin, &o, &s2));
    memset(x, 0, (size_t)n * sizeof *x);
    int sits;
    CHECK_OK(ctx, sp_amg_pcg(ctx, s2, &pr.p, pr.vals, b, x, 1e-10, 500, &sits, &rr));
    CHECK(true_relres(&pr, b, x) <= 1.01e-10);
    double *y1 = malloc((size_t)n * sizeof *y1), *My1 = malloc((size_t)n * sizeof *My1);
    double asym = vcycle_asymmetry(s2, n, y1, My1);
    printf("  two sweeps: %d iterations (one sweep: %d); symmetry %.1e\n", sits, its, asym);
    CHECK(sits < its && asym <= 1e-10);
    free(y1), free(My1);
    sp_amg_destroy(&s2);
    /* translations only as near-null space (coords NULL): converges, slower */
    sp_amg *ta;
    CHECK_OK(ctx, sp_amg_setup(ctx, &pr.p, pr.vals, NULL, pr.pin, &ta));
    memset(x, 0, (size_t)n * sizeof *x);
    int tits;
    CHECK_OK(ctx, sp_amg_pcg(ctx, ta, &pr.p, pr.vals, b, x, 1e-10, 2000, &tits, &rr));
    printf("  translations only (no rotations): %d iterations\n", tits);
    CHECK(tits > its);
    sp_amg_destroy(&amg);
    sp_amg_destroy(&ua);
    sp_amg_destroy(&ta);
    sp_amg_destroy(&ta); /* no-op */
    free(xt), free(b), free(x);
    problem_free(&pr);
}

/* scalar (bs = 1) Laplacian-like problem: the diffusion block size works */
static void test_scalar(sprout_ctx *ctx)
{
    sprout_mesh *m;
    CHECK_OK(ctx, sprout_mesh_sphere(ctx, 1.0, 8, &m));
    sp_pattern p;
    CHECK_OK(ctx, sp_pattern_build(ctx, m, 1, &p));
    double *vals = calloc(sp_pattern_nvalues(&p), sizeof *vals);
    for (int e = 0; e < m->ne; e++) {
        sp_elem_eval ev;
        sp_element_eval(m, m->x, e, &ev);
        double Ke[16];
        for (int a = 0; a < 4; a++)
            for (int c = 0; c < 4; c++)
                Ke[4 * a + c] = ev.w[0] * (ev.dN[0][a][0] * ev.dN[0][c][0] +
                                           ev.dN[0][a][1] * ev.dN[0][c][1] +
                                           ev.dN[0][a][2] * ev.dN[0][c][2]) +
                                (a == c ? 0.1 : 0.05) * ev.w[0] / 5; /* + mass */
        sp_pattern_add(&p, e, &m->conn[4 * e], Ke, vals, NULL);
    }
    int n = p.n;
    double *b = malloc((size_t)n * sizeof *b), *x = calloc((size_t)n, sizeof *x);
    for (int i = 0; i < n; i++)
        b[i] = urand() - 0.5;
    sp_amg *amg;
    CHECK_OK(ctx, sp_amg_setup(ctx, &p, vals, NULL, NULL, &amg));
    int its;
    double rr;
    CHECK_OK(ctx, sp_amg_pcg(ctx, amg, &p, vals, b, x, 1e-10, 200, &its, &rr));
    printf("  scalar diffusion-like (%d dofs): %d iterations, relres %.1e\n", n, its, rr);
    CHECK(its < 40);
    sp_amg_destroy(&amg);
    free(b), free(x), free(vals);
    sp_pattern_free(&p);
    sprout_mesh_destroy(&m);
}

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static void bench(sprout_ctx *ctx, int nres, const int *res, int cholmod, const sp_amg_opts *o)
{
    printf("bench: sphere, E = 1, nu = 0.3, 6 auto pins, b = K x_true, CG to relres 1e-10\n");
    for (int k = 0; k < nres; k++) {
        problem pr;
        double t0 = sp_now();
        problem_make(ctx, &pr, res[k], 0.3, 1);
        int n = pr.n;
        double *xt = malloc((size_t)n * sizeof *xt), *b = malloc((size_t)n * sizeof *b),
               *x = calloc((size_t)n, sizeof *x);
        make_rhs(&pr, xt, b);
        double t1 = sp_now();
        sp_amg *amg;
        double u1 = cpu_now();
        CHECK_OK(ctx, sp_amg_setup_opts(ctx, &pr.p, pr.vals, pr.m->x, pr.pin, o, &amg));
        double t2 = sp_now(), u2 = cpu_now();
        int its;
        double rr;
        CHECK_OK(ctx, sp_amg_pcg(ctx, amg, &pr.p, pr.vals, b, x, 1e-10, 500, &its, &rr));
        double t3 = sp_now(), u3 = cpu_now();
        /* time of one V-cycle and one matvec */
        double *z = malloc((size_t)n * sizeof *z);
        double t4 = sp_now();
        for (int r = 0; r < 20; r++)
            sp_amg_apply(amg, b, z);
        double t5 = sp_now();
        for (int r = 0; r < 20; r++)
            sp_pattern_spmv(&pr.p, pr.vals, b, z);
        double t6 = sp_now();
        printf("res %d: %d vertices, %d dofs, %zu values (full): assembly %.2f s; AMG setup %.2f s, "
               "%d iterations, solve %.2f s (V-cycle %.1f ms, matvec %.1f ms), relres %.1e\n",
               res[k], pr.m->nv, n, sp_pattern_nvalues(&pr.p), t1 - t0, t2 - t1, its, t3 - t2,
               (t5 - t4) / 20 * 1e3, (t6 - t5) / 20 * 1e3, true_relres(&pr, b, x));
        print_stats(amg);
        printf("    CPU seconds: setup %.2f, solve %.2f\n", u2 - u1, u3 - u2);
        sp_amg_destroy(&amg);
        if (cholmod) {
            /* the engine's path: CHOLMOD factor + CG (sp_linsys) */
            sp_linsys *ls;
            int rebuilt;
            CHECK_OK(ctx, sp_linsys_create(ctx, &ls));
            CHECK_OK(ctx, sp_linsys_setup(ctx, ls, pr.m, 3, &rebuilt));
            memcpy(sp_linsys_values(ls), pr.vals, sp_pattern_nvalues(&pr.p) * sizeof *pr.vals);
            sp_solve_info si;
            memset(x, 0, (size_t)n * sizeof *x);
            double c0 = sp_now(), v0 = cpu_now();
            sp_solve_opts so = {1e-10, 0, 10, 40, 0, NULL, NULL, NULL, 0, {0, 0},
                                NULL, 0, 0, 0, NULL, 0, NULL, NULL};
            CHECK_OK(ctx, sp_linsys_solve(ctx, ls, b, x, &so, &si));
            double c1 = sp_now(), tf = si.t_factor, v1 = cpu_now();
            /* a stale-factor solve (the factor reused): the cost of solves */
            memset(x, 0, (size_t)n * sizeof *x);
            so.stale_ok = 1;
            CHECK_OK(ctx, sp_linsys_solve(ctx, ls, b, x, &so, &si));
            double c2 = sp_now();
            printf("    CHOLMOD: analyse+factor %.2f s, first solve total %.2f s (CPU %.2f s); "
                   "solve with the factor %.2f s (%d iterations)\n",
                   tf, c1 - c0, v1 - v0, c2 - c1, si.iterations);
            sp_linsys_destroy(&ls);
        }
        free(xt), free(b), free(x), free(z);
        problem_free(&pr);
        fflush(stdout);
    }
}

int main(int argc, char **argv)
{
    sprout_ctx *ctx;
    CHECK_OK(NULL, sprout_ctx_create(&ctx));
    if (argc > 1 && strcmp(argv[1], "bench") == 0) {
        int res[16], nres = 0, chol = 0;
        sp_amg_opts o;
        sp_amg_default_opts(&o);
        for (int i = 2; i < argc && nres < 16; i++) {
            if (strcmp(argv[i], "cholmod") == 0)
                chol = 1;
            else if (strncmp(argv[i], "theta=", 6) == 0)
                o.theta = atof(argv[i] + 6);
            else if (strncmp(argv[i], "sweeps=", 7) == 0)
                o.sweeps = atoi(argv[i] + 7);
            else if (strncmp(argv[i], "coarse=", 7) == 0)
                o.coarse_max = atoi(argv[i] + 7);
            else if (strncmp(argv[i], "smooth=", 7) == 0)
                o.smooth_p = atoi(argv[i] + 7);
            else
                res[nres++] = atoi(argv[i]);
        }
        if (nres == 0) {
            int def[4] = {9, 13, 17, 22};
            memcpy(res, def, sizeof def);
            nres = 4;
        }
        bench(ctx, nres, res, chol, &o);
        sprout_ctx_destroy(&ctx);
        CHECK_DONE();
    }
    printf("mesh-size independence (nu = 0.3):\n");
    int rs[3] = {5, 9, 13}, its[3];
    for (int k = 0; k < 3; k++)
        its[k] = solve_case(ctx, rs[k], 0.3, 1, NULL, 1, NULL, NULL);
    CHECK(its[0] > 0 && its[2] > 0);
    CHECK_MSG(its[2] < 1.5 * its[0], "iterations %d -> %d -> %d", its[0], its[1], its[2]);
    CHECK(its[2] <= 60);
    printf("harder cases:\n");
    int hi = solve_case(ctx, 9, 0.45, 1, NULL, 1, NULL, NULL);
    CHECK(hi > 0 && hi < 150);
    int hc = solve_case(ctx, 9, 0.3, 1000, NULL, 1, NULL, NULL);
    CHECK(hc > 0 && hc < 150);
    sp_amg_opts o;
    sp_amg_default_opts(&o);
    o.theta = 0.08;
    int ht = solve_case(ctx, 9, 0.3, 1, &o, 1, NULL, NULL);
    CHECK(ht > 0 && ht < 100);
    o.theta = 0;
    o.coarse_max = 100000; /* one level: dense Cholesky, CG in one step */
    int h1 = solve_case(ctx, 4, 0.3, 1, &o, 1, NULL, NULL);
    CHECK(h1 >= 0 && h1 <= 2);
    sp_amg_default_opts(&o);
    o.coarse_max = 10; /* deeper hierarchy */
    int hd = solve_case(ctx, 9, 0.3, 1, &o, 1, NULL, NULL);
    CHECK(hd > 0 && hd < 100);
    test_spmv_multi(ctx);
    test_symmetry(ctx);
    test_restriction_ranges(ctx);
    test_stale(ctx);
    test_dirichlet(ctx);
    test_baseline(ctx);
    test_scalar(ctx);
    sprout_ctx_destroy(&ctx);
    CHECK_DONE();
}

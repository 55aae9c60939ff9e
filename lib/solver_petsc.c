/*
 * solver_petsc.c: the linear solves on PETSc across MPI ranks (option
 * solver=petsc; solver_petsc.h). Phase 1 (docs/scale.md): every rank holds
 * the whole mesh; rank r owns the block rows of its vertex range [v0, v1).
 * The elastic system is filled from each rank's elements: rank r
 * assembles (the engine's own threaded assembly) only its share of the
 * elements, a contiguous range of them, and gives PETSc the blocks of
 * every row those elements touch, its own and its neighbours' (COO
 * entries PETSc sums across ranks); the right-hand side is summed over
 * the ranks. The diffusion systems, small, are assembled whole on every
 * rank, and each gives PETSc a slice of its own rows' values without a
 * copy. Either way the COO pattern is set once per topology. CG
 * (true-residual norm, |b - A x| / |b|,
 * the serial solver's criterion) preconditioned by GAMG with the rigid-
 * body modes of the current positions as near-null space; the hierarchy
 * is kept across solves and rebuilt when a solve needs more iterations
 * than the renewal threshold, the discipline of the stale AMG in
 * solver.c. The solution is gathered back on every rank, so the replicas
 * of the model stay identical; before each solve the ranks compare a
 * hash of what they all compute alike (the diffusion matrix, right-hand
 * side and positions; for elasticity the positions, target strains and
 * moduli), and a difference is an error (a model that is not
 * deterministic across ranks).
 *
 * PETSc is initialised lazily (PetscInitializeNoArguments) by the first
 * solve when the host has not done it (sprout_mpi_init, the CLI's call,
 * or the host's own PetscInitialize), and finalised at exit when sprout
 * initialised it. PETSc's error printing is replaced by returned codes:
 * a failure is a sprout error naming the PETSc call.
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "solver_petsc.h"
#include "memory.h"

#ifdef SPROUT_PETSC
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <mpi.h>
#include <petscksp.h>

static int we_initialised;  /* sprout called PetscInitialize */
static int finalised;
static char petsc_opts[1024];

struct sp_petsc_sys {
    int nv, bs, n, v0, v1;     /* the pattern, this rank's vertex rows */
    Mat A;
    Vec b, x, r, xyz;
    KSP ksp;
    int pc_valid;              /* the hierarchy was built (possibly for older values) */
    int rebuild_next;          /* the last reusing solve was slow */
    int fresh_its;             /* iterations of the last solve with a fresh hierarchy */
    int *counts, *displs;      /* dofs per rank, for the gather */
    size_t pc_bytes;           /* resident memory the last hierarchy added */
    /* a matrix filled from this rank's elements (sp_solve_opts.conn): the
     * pattern's blocks of the rows they touch, gathered into cv for
     * MatSetValuesCOO (block k of the gather is pattern block cblk[k]) */
    int split;
    PetscCount ncoo_blocks;
    int *cblk;
    double *cv;
};

static void at_exit(void)
{
    if (we_initialised && !finalised) {
        finalised = 1;
        PetscFinalize();
    }
}

static int ensure_init(sprout_ctx *ctx)
{
    PetscBool init = PETSC_FALSE;
    PetscInitialized(&init);
    if (init)
        return SPROUT_OK;
    if (finalised)
        return sp_error(ctx, SPROUT_ESOLVE, "solver=petsc: PETSc was finalised already "
                                            "(sprout_mpi_finalize) in this process");
    if (PetscInitializeNoArguments())
        return sp_error(ctx, SPROUT_ESOLVE, "solver=petsc: PETSc (and MPI) failed to initialise");
    we_initialised = 1;
    atexit(at_exit);
    PetscPushErrorHandler(PetscReturnErrorHandler, NULL);
    if (petsc_opts[0]) {
        PetscOptionsPrefixPush(NULL, "sprout_");
        PetscOptionsInsertString(NULL, petsc_opts);
        PetscOptionsPrefixPop(NULL);
    }
    return SPROUT_OK;
}

int sp_petsc_available(void) { return 1; }
int sp_petsc_require(sprout_ctx *ctx) { return SPROUT_OK; }

int sp_petsc_set_options(sprout_ctx *ctx, const char *opts)
{
    if (strlen(opts) >= sizeof petsc_opts)
        return sp_error(ctx, SPROUT_EINVAL, "option petsc_options: longer than %d characters",
                        (int)sizeof petsc_opts - 1);
    PetscBool init = PETSC_FALSE;
    PetscInitialized(&init);
    if (init) {
        PetscOptionsPrefixPush(NULL, "sprout_");
        PetscErrorCode e = PetscOptionsInsertString(NULL, opts);
        PetscOptionsPrefixPop(NULL);
        if (e)
            return sp_error(ctx, SPROUT_EINVAL, "option petsc_options: PETSc refused '%s'", opts);
    }
    snprintf(petsc_opts, sizeof petsc_opts, "%s", opts);
    return SPROUT_OK;
}

const char *sp_petsc_get_options(void) { return petsc_opts; }

void sp_petsc_sys_destroy(sp_petsc_sys **ps)
{
    if (!ps || !*ps)
        return;
    sp_petsc_sys *s = *ps;
    PetscBool init = PETSC_FALSE;
    PetscInitialized(&init);
    if (init) { /* after PetscFinalize the objects are gone with it */
        KSPDestroy(&s->ksp);
        MatDestroy(&s->A);
        VecDestroy(&s->b);
        VecDestroy(&s->x);
        VecDestroy(&s->r);
        VecDestroy(&s->xyz);
    }
    free(s->counts);
    free(s->displs);
    free(s->cblk);
    free(s->cv);
    free(s);
    *ps = NULL;
}

size_t sp_petsc_sys_bytes(const sp_petsc_sys *s)
{
    /* the local AIJ matrix (values and column indices) and what the
     * hierarchy's setup added to the resident memory */
    MatInfo mi;
    if (!s || !s->A || MatGetInfo(s->A, MAT_LOCAL, &mi))
        return 0;
    return (size_t)mi.nz_allocated * (sizeof(PetscScalar) + sizeof(PetscInt)) +
           (size_t)(s->bs * (s->v1 - s->v0) + 1) * sizeof(PetscInt) + s->pc_bytes;
}

/* a failed PETSc call: a sprout error naming it */
#define PCHK(call)                                                                          \
    do {                                                                                    \
        PetscErrorCode e_ = (call);                                                         \
        if (e_) {                                                                           \
            const char *txt_ = NULL;                                                        \
            PetscErrorMessage(e_, &txt_, NULL);                                             \
            rc = sp_error(ctx, SPROUT_ESOLVE, "PETSc: %s failed (%s)", #call,               \
                          txt_ ? txt_ : "error");                                           \
            goto fail;                                                                      \
        }                                                                                   \
    } while (0)

/* rank r's vertices (or elements): [nv r / size, nv (r + 1) / size), as
 * even as integers allow */
static void vertex_range(int nv, int r, int size, int *a, int *z)
{
    *a = (int)((long long)nv * r / size);
    *z = (int)((long long)nv * (r + 1) / size);
}

static int sys_create(sprout_ctx *ctx, const sp_pattern *p, const sp_solve_opts *o,
                      sp_petsc_sys **out)
{
    int rc = SPROUT_OK, rank, size;
    PetscInt *ci = NULL, *cj = NULL;
    unsigned char *rows = NULL;
    MPI_Comm comm = PETSC_COMM_WORLD;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    sp_petsc_sys *s = sp_calloc(1, sizeof *s);
    if (!s || !(s->counts = sp_malloc((size_t)size * sizeof *s->counts)) ||
        !(s->displs = sp_malloc((size_t)size * sizeof *s->displs))) {
        if (s)
            free(s->counts);
        free(s);
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory");
    }
    int nv = p->nv, bs = p->bs, bb = bs * bs;
    s->nv = nv;
    s->bs = bs;
    s->n = p->n;
    for (int r = 0; r < size; r++) {
        int a, z;
        vertex_range(nv, r, size, &a, &z);
        s->counts[r] = bs * (z - a);
        s->displs[r] = bs * a;
        if (r == rank) {
            s->v0 = a;
            s->v1 = z;
        }
    }
    int nl = bs * (s->v1 - s->v0);
    /* the COO entries: every block of the rows this rank's values fill,
     * its own and those its elements touch */
    s->split = o->conn != NULL;
    PetscCount nblk = 0;
    if (s->split) {
        if (!(rows = sp_calloc((size_t)nv, 1))) {
            rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory for the PETSc matrix pattern");
            goto fail;
        }
        memset(rows + s->v0, 1, (size_t)(s->v1 - s->v0));
        for (size_t k = (size_t)o->npe * o->e0; k < (size_t)o->npe * o->e1; k++)
            rows[o->conn[k]] = 1;
        for (int v = 0; v < nv; v++)
            if (rows[v])
                nblk += p->rp[v + 1] - p->rp[v];
        s->cblk = sp_malloc((size_t)(nblk ? nblk : 1) * sizeof *s->cblk);
        s->cv = sp_malloc((size_t)(nblk ? nblk : 1) * bb * sizeof *s->cv);
        if (!s->cblk || !s->cv) {
            rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory for the PETSc matrix pattern");
            goto fail;
        }
        PetscCount k = 0;
        for (int v = 0; v < nv; v++)
            if (rows[v])
                for (int q = p->rp[v]; q < p->rp[v + 1]; q++)
                    s->cblk[k++] = q;
    } else {
        nblk = p->rp[s->v1] - p->rp[s->v0];
    }
    s->ncoo_blocks = nblk;
    PetscCount ncoo = nblk * bb;
    ci = sp_malloc((size_t)(ncoo ? ncoo : 1) * sizeof *ci);
    cj = sp_malloc((size_t)(ncoo ? ncoo : 1) * sizeof *cj);
    if (!ci || !cj) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory for the PETSc matrix pattern");
        goto fail;
    }
    /* entry (i, k) of block q (row v, column ci[q]) is values[q bb + i bs + k] */
    PetscCount w = 0;
    for (int v = 0; v < nv; v++) {
        if (s->split ? !rows[v] : v < s->v0 || v >= s->v1)
            continue;
        for (int q = p->rp[v]; q < p->rp[v + 1]; q++)
            for (int i = 0; i < bs; i++)
                for (int c = 0; c < bs; c++, w++) {
                    ci[w] = (PetscInt)bs * v + i;
                    cj[w] = (PetscInt)bs * p->ci[q] + c;
                }
    }
    PCHK(MatCreate(comm, &s->A));
    PCHK(MatSetSizes(s->A, nl, nl, p->n, p->n));
    PCHK(MatSetType(s->A, MATAIJ));
    PCHK(MatSetBlockSize(s->A, bs));
    PCHK(MatSetPreallocationCOO(s->A, ncoo, ci, cj));
    PCHK(MatSetOption(s->A, MAT_SPD, PETSC_TRUE));
    PCHK(MatCreateVecs(s->A, &s->x, &s->b));
    PCHK(VecDuplicate(s->b, &s->r));
    if (bs == 3) {
        PCHK(VecCreateMPI(comm, nl, p->n, &s->xyz));
        PCHK(VecSetBlockSize(s->xyz, 3));
    }
    PCHK(KSPCreate(comm, &s->ksp));
    PCHK(KSPSetOperators(s->ksp, s->A, s->A));
    PCHK(KSPSetType(s->ksp, KSPCG));
    PC pc;
    PCHK(KSPGetPC(s->ksp, &pc));
    PCHK(PCSetType(pc, PCGAMG));
    PCHK(KSPSetNormType(s->ksp, KSP_NORM_UNPRECONDITIONED));
    PCHK(KSPSetInitialGuessNonzero(s->ksp, PETSC_TRUE));
    /* the elastic system reads -sprout_..., diffusion -sprout_diffusion_... */
    PCHK(KSPSetOptionsPrefix(s->ksp, bs == 3 ? "sprout_" : "sprout_diffusion_"));
    PCHK(KSPSetFromOptions(s->ksp));
    free(ci);
    free(cj);
    free(rows);
    *out = s;
    return SPROUT_OK;
fail:
    free(ci);
    free(cj);
    free(rows);
    sp_petsc_sys_destroy(&s);
    return rc;
}

/* a hash of n doubles' bits, folded into h */
static uint64_t hash_doubles(uint64_t h, const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        uint64_t w;
        memcpy(&w, &v[i], sizeof w);
        h = (h ^ w) * 0x100000001b3ULL;
        h ^= h >> 29;
    }
    return h;
}

int sp_petsc_check_replicas(sprout_ctx *ctx, const char *what, int n, int narr,
                            const double *const *arr, const size_t *len)
{
    int rc = ensure_init(ctx), rank, size;
    if (rc)
        return rc;
    MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
    MPI_Comm_size(PETSC_COMM_WORLD, &size);
    if (size == 1)
        return SPROUT_OK;
    uint64_t h = 0xcbf29ce484222325ULL ^ (uint64_t)n;
    for (int k = 0; k < narr; k++)
        if (arr[k])
            h = hash_doubles(h, arr[k], len[k]);
    uint64_t *all = sp_malloc((size_t)size * sizeof *all);
    if (!all)
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory");
    MPI_Allgather(&h, 1, MPI_UINT64_T, all, 1, MPI_UINT64_T, PETSC_COMM_WORLD);
    int bad = -1;
    for (int r = 1; r < size && bad < 0; r++)
        if (all[r] != all[0])
            bad = r;
    free(all);
    if (bad >= 0)
        return sp_error(ctx, SPROUT_ESOLVE,
                        "solver=petsc: the ranks' copies of the model have diverged (rank %d "
                        "holds a different %s system of %d unknowns from rank 0's): every rank "
                        "must run the same deterministic model (no unseeded random numbers, "
                        "clocks or files that differ between ranks)",
                        bad, what, n);
    return SPROUT_OK;
}

int sp_petsc_share(sprout_ctx *ctx, int nv, int ne, int *v0, int *v1, int *e0, int *e1)
{
    int rank, size;
    if (ensure_init(ctx))
        return -1;
    MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
    MPI_Comm_size(PETSC_COMM_WORLD, &size);
    vertex_range(nv, rank, size, v0, v1);
    vertex_range(ne, rank, size, e0, e1);
    return size;
}

int sp_petsc_sum(sprout_ctx *ctx, double *x, int n)
{
    /* reduced on rank 0 and broadcast, so that every rank has the same
     * bits (an all-reduce may add in a different order on each rank) */
    int rank;
    MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
    if (MPI_Reduce(rank ? x : MPI_IN_PLACE, x, n, MPI_DOUBLE, MPI_SUM, 0, PETSC_COMM_WORLD) ||
        MPI_Bcast(x, n, MPI_DOUBLE, 0, PETSC_COMM_WORLD))
        return sp_error(ctx, SPROUT_ESOLVE, "solver=petsc: MPI failed to sum a vector of %d", n);
    return SPROUT_OK;
}

int sp_petsc_min(int v)
{
    int m = v;
    MPI_Allreduce(&v, &m, 1, MPI_INT, MPI_MIN, PETSC_COMM_WORLD);
    return m;
}

/* The initial guess of a split elastic solve, as the serial solve makes
 * it (lib/elasticity.c): the energy-optimal combination of the k earlier
 * increments hist[i], from products with the distributed matrix; this
 * rank's part into x + off. */
static int split_guess(sprout_ctx *ctx, sp_petsc_sys *s, const double *const *hist, int k,
                       double *x)
{
    int rc = SPROUT_OK, nl = s->bs * (s->v1 - s->v0), off = s->bs * s->v0;
    Vec h[SP_NHIST] = {0}, w[SP_NHIST] = {0};
    double G[SP_NHIST * SP_NHIST], r[SP_NHIST], a[SP_NHIST];
    PetscScalar *p;
    for (int i = 0; i < k; i++) {
        PCHK(VecDuplicate(s->b, &h[i]));
        PCHK(VecDuplicate(s->b, &w[i]));
        PCHK(VecGetArray(h[i], &p));
        memcpy(p, hist[i] + off, (size_t)nl * sizeof *p);
        PCHK(VecRestoreArray(h[i], &p));
        PCHK(MatMult(s->A, h[i], w[i]));
        PCHK(VecDot(s->b, h[i], &r[i]));
    }
    for (int i = 0; i < k; i++)
        for (int j = i; j < k; j++) {
            PetscScalar d;
            PCHK(VecDot(w[j], h[i], &d));
            G[i * k + j] = G[j * k + i] = d;
        }
    int keep = sp_guess_coefficients(G, r, k, a);
    sp_guess_combine(a, keep, hist, (size_t)off, (size_t)off + nl, x);
fail:
    for (int i = 0; i < k; i++) {
        VecDestroy(&h[i]);
        VecDestroy(&w[i]);
    }
    return rc;
}

/* one KSP solve from the guess in s->x; *its, *reason */
static int ksp_run(sprout_ctx *ctx, sp_petsc_sys *s, int maxit, double tol, int *its,
                   KSPConvergedReason *reason)
{
    int rc = SPROUT_OK;
    PetscInt it;
    PCHK(KSPSetTolerances(s->ksp, tol, 1e-300, PETSC_DEFAULT, maxit));
    PCHK(KSPSolve(s->ksp, s->b, s->x));
    PCHK(KSPGetIterationNumber(s->ksp, &it));
    PCHK(KSPGetConvergedReason(s->ksp, reason));
    *its = (int)it;
fail:
    return rc;
}

/* the preconditioner for the current values, near-null space from the
 * current positions */
static int rebuild(sprout_ctx *ctx, sp_petsc_sys *s, const double *coords, double *t)
{
    int rc = SPROUT_OK;
    double t0 = sp_now();
    if (s->bs == 3 && coords) {
        PetscScalar *a;
        MatNullSpace ns;
        PCHK(VecGetArray(s->xyz, &a));
        memcpy(a, coords + 3 * (size_t)s->v0, (size_t)3 * (s->v1 - s->v0) * sizeof *a);
        PCHK(VecRestoreArray(s->xyz, &a));
        PCHK(MatNullSpaceCreateRigidBody(s->xyz, &ns));
        PCHK(MatSetNearNullSpace(s->A, ns));
        PCHK(MatNullSpaceDestroy(&ns));
    }
    PetscLogDouble m0 = 0, m1 = 0;
    PetscMemoryGetCurrentUsage(&m0);
    PCHK(KSPSetReusePreconditioner(s->ksp, PETSC_FALSE));
    PCHK(KSPSetUp(s->ksp));
    PetscMemoryGetCurrentUsage(&m1);
    s->pc_bytes = m1 > m0 ? (size_t)(m1 - m0) : 0;
    PCHK(KSPSetReusePreconditioner(s->ksp, PETSC_TRUE));
    s->pc_valid = 1;
    s->rebuild_next = 0;
    *t += sp_now() - t0;
fail:
    return rc;
}

int sp_petsc_solve(sprout_ctx *ctx, sp_petsc_sys **sys, const sp_pattern *p, const double *vals,
                   const double *b, double *x, const sp_solve_opts *o, sp_solve_info *info)
{
    int rc = ensure_init(ctx);
    if (rc)
        return rc;
    if (*sys && ((*sys)->nv != p->nv || (*sys)->bs != p->bs || (*sys)->split != !!o->conn))
        sp_petsc_sys_destroy(sys);
    /* the matrix pattern and the solver objects count as setup */
    double t0 = sp_now();
    if (!*sys && (rc = sys_create(ctx, p, o, sys)))
        return rc;
    info->t_factor += sp_now() - t0;
    sp_petsc_sys *s = *sys;
    if (!s->split) { /* a split system's caller checked what it assembles from */
        const double *arr[3] = {vals, b, o->coords};
        size_t len[3] = {sp_pattern_nvalues(p), (size_t)p->n, (size_t)3 * p->nv};
        if ((rc = sp_petsc_check_replicas(ctx, p->bs == 3 ? "elastic" : "diffusion", p->n, 3,
                                          arr, len)))
            return rc;
    }
    int bb = s->bs * s->bs, nl = s->bs * (s->v1 - s->v0), off = s->bs * s->v0;
    PetscScalar *a;
    if (s->split) {
        for (PetscCount k = 0; k < s->ncoo_blocks; k++)
            memcpy(s->cv + (size_t)k * bb, vals + (size_t)s->cblk[k] * bb, bb * sizeof *vals);
        PCHK(MatSetValuesCOO(s->A, s->cv, INSERT_VALUES));
    } else {
        PCHK(MatSetValuesCOO(s->A, vals + (size_t)p->rp[s->v0] * bb, INSERT_VALUES));
    }
    PCHK(VecGetArray(s->b, &a));
    memcpy(a, b + off, (size_t)nl * sizeof *a);
    PCHK(VecRestoreArray(s->b, &a));
    if (s->split && o->nhist > 0 && (rc = split_guess(ctx, s, o->hist, o->nhist, x)))
        return rc;
    PCHK(VecGetArray(s->x, &a));
    memcpy(a, x + off, (size_t)nl * sizeof *a);
    PCHK(VecRestoreArray(s->x, &a));
    /* the renewal threshold: the option's, or 1.5 x what a fresh hierarchy
     * needed when that is more (GAMG may need more than sprout's AMG) */
    int thr = o->amg_refresh_its > 0 ? o->amg_refresh_its : 40;
    if (thr < s->fresh_its + s->fresh_its / 2)
        thr = s->fresh_its + s->fresh_its / 2;
    int its = 0, fresh = 0;
    KSPConvergedReason reason = KSP_CONVERGED_ITERATING;
    if (s->pc_valid && !s->rebuild_next) {
        if ((rc = ksp_run(ctx, s, 3 * thr, o->tol, &its, &reason)))
            return rc;
        if (reason > 0)
            s->rebuild_next = its > thr;
        else { /* not converged with the stale hierarchy: a fresh one, from the guess */
            PCHK(VecGetArray(s->x, &a));
            memcpy(a, x + off, (size_t)nl * sizeof *a);
            PCHK(VecRestoreArray(s->x, &a));
        }
    }
    if (reason <= 0) {
        if ((rc = rebuild(ctx, s, o->coords, &info->t_factor)))
            return rc;
        fresh = 1;
        if ((rc = ksp_run(ctx, s, 2000, o->tol, &its, &reason)))
            return rc;
        s->fresh_its = its;
        info->factorized = 1;
    }
    /* the true residual; CG's recurrence may have drifted below it */
    PetscReal rn, bn;
    for (int pass = 0;; pass++) {
        PCHK(MatMult(s->A, s->x, s->r));
        PCHK(VecAYPX(s->r, -1.0, s->b));
        PCHK(VecNorm(s->r, NORM_2, &rn));
        PCHK(VecNorm(s->b, NORM_2, &bn));
        info->relres = bn > 0 ? rn / bn : 0;
        if (reason > 0 && info->relres <= o->tol)
            break;
        if (pass == 2 || reason <= 0)
            return sp_error(ctx, SPROUT_ESOLVE,
                            "solver=petsc: CG + %s stalled at relative residual %.3g (> %.3g) "
                            "after %d iterations (%s)",
                            "GAMG", info->relres, o->tol, its, KSPConvergedReasons[reason]);
        int more;
        if ((rc = ksp_run(ctx, s, 2000, o->tol, &more, &reason)))
            return rc;
        its += more;
    }
    info->iterations = its;
    (void)fresh;
    const PetscScalar *ra;
    PCHK(VecGetArrayRead(s->x, &ra));
    MPI_Allgatherv(ra, nl, MPI_DOUBLE, x, s->counts, s->displs, MPI_DOUBLE, PETSC_COMM_WORLD);
    PCHK(VecRestoreArrayRead(s->x, &ra));
    return SPROUT_OK;
fail:
    return rc;
}

/* ---- the public MPI entry points (sprout.h) */

static int launched_by_mpi(void)
{
    return getenv("OMPI_COMM_WORLD_SIZE") || getenv("PMI_SIZE") || getenv("PMIX_RANK");
}

int sprout_mpi_init(void)
{
#ifdef __GLIBC__
    /* Debian's PETSc links SuperLU_DIST, whose CombBLAS code turns off
     * glibc malloc's use of mmap and its trimming as the library loads
     * (mallopt(M_MMAP_MAX, 0), mallopt(M_TRIM_THRESHOLD, -1)): every large
     * array then comes from the heap, and the heap holds what is freed,
     * which raised the peak memory of a run 1.35x (266,491-vertex sphere,
     * one step) over a build without PETSc. glibc's defaults back. */
    mallopt(M_MMAP_MAX, 65536);
    mallopt(M_TRIM_THRESHOLD, 128 * 1024);
#endif
    PetscBool init = PETSC_FALSE;
    PetscInitialized(&init);
    if (init || !launched_by_mpi())
        return SPROUT_OK;
    return ensure_init(NULL) ? SPROUT_ESOLVE : SPROUT_OK;
}

int sprout_mpi_rank(void)
{
    int f = 0, r = 0;
    MPI_Initialized(&f);
    if (f) {
        int done = 0;
        MPI_Finalized(&done);
        if (!done)
            MPI_Comm_rank(MPI_COMM_WORLD, &r);
    }
    return r;
}

int sprout_mpi_size(void)
{
    int f = 0, n = 1;
    MPI_Initialized(&f);
    if (f) {
        int done = 0;
        MPI_Finalized(&done);
        if (!done)
            MPI_Comm_size(MPI_COMM_WORLD, &n);
    }
    return n;
}

void sprout_mpi_finalize(int failed)
{
    if (failed && sprout_mpi_size() > 1) {
        /* the other ranks may wait in a collective call for this one */
        fflush(NULL);
        MPI_Abort(MPI_COMM_WORLD, failed);
    }
    if (we_initialised && !finalised) {
        finalised = 1;
        PetscFinalize();
    }
}

#else /* a build without PETSc */

int sp_petsc_available(void) { return 0; }

int sp_petsc_require(sprout_ctx *ctx)
{
    return sp_error(ctx, SPROUT_EINVAL,
                    "solver=petsc: this sprout was built without PETSc (configure with "
                    "-DSPROUT_PETSC=ON, with Debian's petsc-dev installed)");
}

int sp_petsc_set_options(sprout_ctx *ctx, const char *opts)
{
    (void)opts;
    return sp_error(ctx, SPROUT_EINVAL,
                    "option petsc_options: this sprout was built without PETSc (configure "
                    "with -DSPROUT_PETSC=ON, with Debian's petsc-dev installed)");
}

const char *sp_petsc_get_options(void) { return ""; }

int sp_petsc_solve(sprout_ctx *ctx, sp_petsc_sys **sys, const sp_pattern *pat,
                   const double *vals, const double *b, double *x, const sp_solve_opts *o,
                   sp_solve_info *info)
{
    return sp_petsc_require(ctx);
}

void sp_petsc_sys_destroy(sp_petsc_sys **sys)
{
    if (sys)
        *sys = NULL;
}

int sp_petsc_check_replicas(sprout_ctx *ctx, const char *what, int n, int narr,
                            const double *const *arr, const size_t *len)
{
    return SPROUT_OK;
}

int sp_petsc_share(sprout_ctx *ctx, int nv, int ne, int *v0, int *v1, int *e0, int *e1)
{
    *v0 = *e0 = 0;
    *v1 = nv;
    *e1 = ne;
    return 1;
}

int sp_petsc_sum(sprout_ctx *ctx, double *x, int n) { return SPROUT_OK; }
int sp_petsc_min(int v) { return v; }

size_t sp_petsc_sys_bytes(const sp_petsc_sys *sys) { return 0; }

int sprout_mpi_init(void) { return SPROUT_OK; }
int sprout_mpi_rank(void) { return 0; }
int sprout_mpi_size(void) { return 1; }
void sprout_mpi_finalize(int failed) { (void)failed; }

#endif

/*
 * solver.c: sparse SPD solves with CHOLMOD (formulation step 6: K u = f to
 * relative residual <= 1e-8). Analyse once per topology, factorize when the
 * values change, solve many times; Common->status checked after each call;
 * CHOLMOD's printing switched off (the library never prints).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <cholmod.h>

#include "amg.h"
#include "memory.h"
#include "parallel.h"
#include "solver.h"
#include "solver_petsc.h"

struct sp_linsys {
    cholmod_common c;
    int started;
    sp_pattern pat;
    double *vals;              /* the current values (pat's storage: full, or symmetric) */
    cholmod_sparse *A;         /* their upper triangle in CSC, for CHOLMOD */
    int *csc_map;              /* A->x[q] = vals[csc_map[q]] */
    cholmod_factor *L;
    int analysed;              /* L holds a valid symbolic analysis */
    unsigned long mesh_serial; /* what the pattern was built for */
    int topo_version, bs;
    double *work;          /* 3 n: r, p, and z = q (pcg_loop) */
    int factor_valid;      /* L holds a numeric factor (possibly of older values) */
    int refactor_next;     /* the last stale solve was slow: renew before the next */
    sp_amg *amg;           /* AMG hierarchy (possibly of older values), if in use */
    int use_amg;           /* the preconditioner in use: AMG (1) or the factor (0) */
    cholmod_dense *B, *X, *Y, *E; /* reusable solve workspace */
    sp_pc_inputs pcin;     /* what the preconditioner in use was built from */
    sp_petsc_sys *petsc;   /* [PETSc backend] its objects for this pattern (solver_petsc.c) */
};

static void pc_inputs_free(sp_pc_inputs *in)
{
    free(in->coords);
    free(in->pinned);
    free(in->extra);
    memset(in, 0, sizeof *in);
}

/* keep a copy of the inputs of the preconditioner being built (a few
 * vectors, against the setup's whole hierarchy or factor); -1 when out
 * of memory */
static int pc_inputs_record(sp_linsys *ls, const sp_solve_opts *o)
{
    sp_pc_inputs *in = &ls->pcin;
    int nv = ls->pat.nv, n = ls->pat.n;
    size_t ne = o->extra ? o->nextra : 0;
    if (in->nv != nv || in->n != n || in->nextra != ne || !in->coords != !o->coords ||
        !in->pinned != !o->pinned || !in->extra != !o->extra) {
        pc_inputs_free(in);
        if ((o->coords && !(in->coords = sp_malloc((size_t)3 * nv * sizeof *in->coords))) ||
            (o->pinned && !(in->pinned = sp_malloc((size_t)n))) ||
            (o->extra && !(in->extra = sp_malloc((ne ? ne : 1) * sizeof *in->extra)))) {
            pc_inputs_free(in);
            return -1;
        }
        in->nv = nv;
        in->n = n;
        in->nextra = ne;
    }
    if (o->coords)
        memcpy(in->coords, o->coords, (size_t)3 * nv * sizeof *in->coords);
    if (o->pinned)
        memcpy(in->pinned, o->pinned, (size_t)n);
    if (o->extra)
        memcpy(in->extra, o->extra, ne * sizeof *in->extra);
    in->param[0] = o->param[0];
    in->param[1] = o->param[1];
    return 0;
}

int sp_linsys_create(sprout_ctx *ctx, sp_linsys **out)
{
    sp_linsys *ls = sp_calloc(1, sizeof *ls);
    *out = NULL;
    if (!ls)
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory");
    cholmod_start(&ls->c);
    ls->started = 1;
    ls->c.print = 0;
    ls->c.error_handler = NULL;
    /* keep L L^T so that an indefinite matrix is reported (STYLE pitfalls) */
    ls->c.final_ll = 1;
    *out = ls;
    return SPROUT_OK;
}

static void drop_symbolic(sp_linsys *ls)
{
    cholmod_free_dense(&ls->B, &ls->c);
    cholmod_free_dense(&ls->X, &ls->c);
    cholmod_free_dense(&ls->Y, &ls->c);
    cholmod_free_dense(&ls->E, &ls->c);
    ls->factor_valid = 0;
    ls->refactor_next = 0;
    sp_amg_destroy(&ls->amg);
    if (ls->L)
        cholmod_free_factor(&ls->L, &ls->c);
    if (ls->A)
        cholmod_free_sparse(&ls->A, &ls->c);
    free(ls->csc_map);
    ls->csc_map = NULL;
    free(ls->vals);
    ls->vals = NULL;
    sp_pattern_free(&ls->pat);
    free(ls->work);
    ls->work = NULL;
    ls->analysed = 0;
    pc_inputs_free(&ls->pcin);
    sp_petsc_sys_destroy(&ls->petsc); /* [PETSc backend] */
}

void sp_linsys_destroy(sp_linsys **pls)
{
    if (!pls || !*pls)
        return;
    sp_linsys *ls = *pls;
    drop_symbolic(ls);
    if (ls->started)
        cholmod_finish(&ls->c);
    free(ls);
    *pls = NULL;
}

int sp_linsys_setup(sprout_ctx *ctx, sp_linsys *ls, const sprout_mesh *m, int bs, int *rebuilt)
{
    *rebuilt = 0;
    /* the elastic matrix in symmetric storage (assembled symmetric to the
     * bit) if asked for (option matrix_storage), except for PETSc, which
     * takes every block */
    int sym = bs == 3 && SP_OPT(ctx, SP_OPT_MATRIX_STORAGE) == SP_MATRIX_SYMMETRIC &&
              SP_OPT(ctx, SP_OPT_SOLVER) != SP_SOLVER_PETSC;
    if (!ls->vals || ls->mesh_serial != m->serial || ls->topo_version != m->topo_version ||
        ls->bs != bs || (ls->pat.slot != NULL) != sym) {
        drop_symbolic(ls);
        int rc = sp_pattern_build(ctx, m, bs, &ls->pat);
        if (!rc && sym)
            rc = sp_pattern_symmetric(ctx, &ls->pat);
        if (rc) {
            drop_symbolic(ls);
            return rc;
        }
        size_t nval = sp_pattern_nvalues(&ls->pat);
        ls->vals = sp_malloc((nval ? nval : 1) * sizeof *ls->vals);
        if (!ls->vals) {
            drop_symbolic(ls);
            return sp_error(ctx, SPROUT_ENOMEM, "out of memory allocating the %d x %d matrix",
                            ls->pat.n, ls->pat.n);
        }
        ls->mesh_serial = m->serial;
        ls->topo_version = m->topo_version;
        ls->bs = bs;
        *rebuilt = 1;
    }
    size_t nval = sp_pattern_nvalues(&ls->pat);
    double *v = ls->vals;
    SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) if (nval >= SP_PAR_MIN))
    for (size_t i = 0; i < nval; i++)
        v[i] = 0;
    return SPROUT_OK;
}

/* The upper triangle in CHOLMOD's CSC form, and the map from its entries
 * to the block values: column bs*v+k holds rows bs*u+r of the blocks (v, u)
 * with u <= v (entry (k, r) of block (v, u), by symmetry), ascending. */
static int build_csc(sp_linsys *ls)
{
    const sp_pattern *p = &ls->pat;
    int bs = p->bs, n = p->n;
    long long nnz = 0;
    for (int v = 0; v < p->nv; v++)
        for (int q = p->rp[v]; q < p->rp[v + 1]; q++) {
            int u = p->ci[q];
            if (u < v)
                nnz += (long long)bs * bs;
            else if (u == v)
                nnz += (long long)bs * (bs + 1) / 2;
        }
    ls->A = cholmod_allocate_sparse((size_t)n, (size_t)n, (size_t)nnz, 1, 1, 1, CHOLMOD_REAL,
                                    &ls->c);
    ls->csc_map = sp_malloc((size_t)(nnz > 0 ? nnz : 1) * sizeof *ls->csc_map);
    if (!ls->A || !ls->csc_map) {
        if (ls->A)
            cholmod_free_sparse(&ls->A, &ls->c);
        free(ls->csc_map);
        ls->csc_map = NULL;
        return -1;
    }
    int *cp = ls->A->p, *ri = ls->A->i, pos = 0;
    for (int v = 0; v < p->nv; v++)
        for (int k = 0; k < bs; k++) {
            cp[bs * v + k] = pos;
            for (int q = p->rp[v]; q < p->rp[v + 1]; q++) {
                int u = p->ci[q];
                if (u > v)
                    break;
                /* entry (k, r) of block (v, u); in symmetric storage
                 * entry (r, k) of (u, v)'s slot */
                size_t s = sp_pattern_slot(p, q) * bs * bs;
                int t = sp_pattern_transposed(p, v, u);
                for (int r = 0; r < bs && (u < v || r <= k); r++) {
                    ri[pos] = bs * u + r;
                    ls->csc_map[pos++] = (int)s + (t ? r * bs + k : k * bs + r);
                }
            }
        }
    cp[n] = pos;
    return 0;
}

const sp_pattern *sp_linsys_pattern(const sp_linsys *ls) { return &ls->pat; }

size_t sp_linsys_bytes(const sp_linsys *ls)
{
    /* the matrix (values, row indices, column pointers) and the
     * preconditioner: CHOLMOD's peak use since start (factor and
     * workspace), or the AMG hierarchy */
    size_t b = sp_pattern_nvalues(&ls->pat) * sizeof(double) +
               (size_t)ls->pat.nnzb * sizeof(int) * (ls->pat.slot ? 2 : 1) +
               ((size_t)ls->pat.nv + 1) * sizeof(int);
    if (ls->petsc) /* [PETSc backend] */
        b += sp_petsc_sys_bytes(ls->petsc);
    else if (ls->use_amg && ls->amg) {
        sp_amg_stats st;
        sp_amg_get_stats(ls->amg, &st);
        b += st.bytes;
    } else {
        b += ls->c.memory_usage;
    }
    return b;
}
double *sp_linsys_values(sp_linsys *ls) { return ls->vals; }

int sp_linsys_factor(sprout_ctx *ctx, sp_linsys *ls, int *analysed)
{
    *analysed = 0;
    if (!ls->A && build_csc(ls))
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory for the %d x %d factorization",
                        ls->pat.n, ls->pat.n);
    double *ax = ls->A->x;
    for (size_t q = 0, nz = (size_t)((int *)ls->A->p)[ls->pat.n]; q < nz; q++)
        ax[q] = ls->vals[ls->csc_map[q]];
    if (!ls->analysed) {
        ls->L = cholmod_analyze(ls->A, &ls->c);
        if (!ls->L || ls->c.status < CHOLMOD_OK)
            return sp_error(ctx, SPROUT_ESOLVE, "CHOLMOD analysis failed (status %d)",
                            ls->c.status);
        ls->analysed = 1;
        *analysed = 1;
    }
    sp_blas_serial_begin();
    int ok = cholmod_factorize(ls->A, ls->L, &ls->c);
    sp_blas_serial_end();
    if (!ok || ls->c.status != CHOLMOD_OK) {
        if (ls->c.status == CHOLMOD_NOT_POSDEF)
            return sp_error(ctx, SPROUT_ESOLVE,
                            "stiffness matrix is not positive definite (column %d): "
                            "degenerate elements or constraints that leave a rigid motion free",
                            (int)ls->L->minor);
        return sp_error(ctx, SPROUT_ESOLVE, "CHOLMOD factorization failed (status %d)",
                        ls->c.status);
    }
    ls->factor_valid = 1;
    ls->refactor_next = 0;
    return SPROUT_OK;
}

/* z = L^-T L^-1 r with the (possibly stale) factor, or one AMG V-cycle */
static int precond(sprout_ctx *ctx, sp_linsys *ls, const double *r, double *z)
{
    int n = ls->pat.n;
    if (ls->use_amg) {
        sp_amg_apply(ls->amg, r, z);
        return SPROUT_OK;
    }
    if (!ls->B &&
        !(ls->B = cholmod_allocate_dense((size_t)n, 1, (size_t)n, CHOLMOD_REAL, &ls->c)))
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory in the solve");
    memcpy(ls->B->x, r, (size_t)n * sizeof *r);
    if (!cholmod_solve2(CHOLMOD_A, ls->L, ls->B, NULL, &ls->X, NULL, &ls->Y, &ls->E, &ls->c) ||
        ls->c.status != CHOLMOD_OK)
        return sp_error(ctx, SPROUT_ESOLVE, "CHOLMOD solve failed (status %d)", ls->c.status);
    memcpy(z, ls->X->x, (size_t)n * sizeof *z);
    return SPROUT_OK;
}

/* Conjugate gradients on the current values, preconditioned by the factor,
 * from the initial guess in x. Returns 0 with *its iterations when the
 * relative residual reached tol within maxit, 1 when it did not. */
static int pcg_loop(sprout_ctx *ctx, sp_linsys *ls, const double *b, double *x, double tol,
                    int maxit, double bn, int *its, double *relres, int *rc)
{
    int n = ls->pat.n;
    /* z (the preconditioned residual) and q = A p share a vector: z is used
     * up (copied or added into p) before each product, and q (used up by
     * the update of x and r) before each preconditioning */
    double *r = ls->work, *p = r + n, *z = p + n, *q = z;
    sp_pattern_spmv(&ls->pat, ls->vals, x, q);
    for (int i = 0; i < n; i++)
        r[i] = b[i] - q[i];
    double res = sqrt(sp_par_dot(r, r, n)) / bn;
    *its = 0;
    *rc = SPROUT_OK;
    if (res <= tol) {
        *relres = res;
        return 0;
    }
    if ((*rc = precond(ctx, ls, r, z)))
        return 1;
    memcpy(p, z, (size_t)n * sizeof *p);
    double rz = sp_par_dot(r, z, n);
    for (int it = 1; it <= maxit; it++) {
        sp_pattern_spmv(&ls->pat, ls->vals, p, q);
        double pq = sp_par_dot(p, q, n);
        if (isnan(pq)) {
            *rc = sp_error(ctx, SPROUT_ENAN, "the solve met non-finite values (p.Ap = %g)", pq);
            return 1;
        }
        if (!(pq > 0)) {
            *rc = sp_error(ctx, SPROUT_ESOLVE, "conjugate gradients broke down (p.Ap = %g)", pq);
            return 1;
        }
        res = sqrt(sp_par_cg_update(x, r, p, q, rz / pq, n)) / bn;
        *its = it;
        if (!(res == res)) {
            *rc = sp_error(ctx, SPROUT_ESOLVE, "solve produced non-finite values");
            return 1;
        }
        if (res <= tol)
            break;
        if ((*rc = precond(ctx, ls, r, z)))
            return 1;
        double rz1 = sp_par_dot(r, z, n);
        sp_par_xpby(z, rz1 / rz, p, n);
        rz = rz1;
    }
    /* the true residual, not the recurrence */
    sp_pattern_spmv(&ls->pat, ls->vals, x, q);
    for (int i = 0; i < n; i++)
        r[i] = b[i] - q[i];
    *relres = sqrt(sp_par_dot(r, r, n)) / bn;
    return *relres <= tol ? 0 : 1;
}

static int pcg(sprout_ctx *ctx, sp_linsys *ls, const double *b, double *x, double tol, int maxit,
               double bn, int *its, double *relres, int *rc)
{
    /* the iteration's vectors: a large system's only while it runs (not
     * held beside the next step's assembly), a small one's kept */
    if (!ls->work &&
        !(ls->work = sp_malloc(3 * (size_t)(ls->pat.n > 0 ? ls->pat.n : 1) * sizeof *ls->work))) {
        *rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory in the solve (%d unknowns)", ls->pat.n);
        return 1;
    }
    /* CHOLMOD's triangular solves call the BLAS */
    if (!ls->use_amg)
        sp_blas_serial_begin();
    int failed = pcg_loop(ctx, ls, b, x, tol, maxit, bn, its, relres, rc);
    if (!ls->use_amg)
        sp_blas_serial_end();
    if (ls->pat.n > SP_KEEP_VECTORS_ROWS) {
        free(ls->work);
        ls->work = NULL;
    }
    return failed;
}

/* (Re)build the preconditioner on the current values: a Cholesky factor
 * or an AMG hierarchy. */
static int renew(sprout_ctx *ctx, sp_linsys *ls, const sp_solve_opts *o, sp_solve_info *info)
{
    double t0 = sp_now();
    int rc, analysed = 0;
    /* a failed build leaves no valid preconditioner (the next solve builds
     * one), so the record of its inputs may be overwritten first */
    ls->factor_valid = 0;
    if (pc_inputs_record(ls, o))
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory recording the preconditioner's inputs");
    if (o->use_amg) {
        sp_amg_destroy(&ls->amg);
        if (o->remake) {
            rc = sp_amg_setup_release(ctx, &ls->pat, &ls->vals, o->coords, o->pinned, &ls->amg);
            if (!ls->vals) {
                size_t nval = sp_pattern_nvalues(&ls->pat);
                ls->vals = sp_malloc((nval ? nval : 1) * sizeof *ls->vals);
                if (!ls->vals) {
                    sp_amg_destroy(&ls->amg);
                    drop_symbolic(ls); /* the next setup makes the pattern again */
                    return rc ? rc : sp_error(ctx, SPROUT_ENOMEM, "out of memory remaking the matrix");
                }
                int bad = o->remake(o->remake_ud, ls->vals);
                if (!rc && bad)
                    rc = sp_error(ctx, SPROUT_ESOLVE, "the matrix could not be remade after the "
                                                      "AMG setup");
            }
        } else {
            rc = sp_amg_setup(ctx, &ls->pat, ls->vals, o->coords, o->pinned, &ls->amg);
        }
        if (rc)
            return rc;
        ls->factor_valid = 1;
        ls->refactor_next = 0;
    } else if ((rc = sp_linsys_factor(ctx, ls, &analysed))) {
        return rc;
    }
    ls->use_amg = o->use_amg;
    info->factorized = 1;
    info->analysed = analysed;
    info->t_factor = sp_now() - t0;
    return SPROUT_OK;
}

int sp_linsys_solve(sprout_ctx *ctx, sp_linsys *ls, const double *b, double *x,
                    const sp_solve_opts *o, sp_solve_info *info)
{
    int n = ls->pat.n, rc;
    double bn = sqrt(sp_par_dot(b, b, n));
    memset(info, 0, sizeof *info);
    if (!isfinite(bn))
        return sp_error(ctx, SPROUT_ENAN,
                        "the right-hand side of the solve is not finite (|b| = %g): sizes or "
                        "growth beyond what double precision holds in its sums", bn);
    if (bn == 0) {
        memset(x, 0, (size_t)n * sizeof *x);
        return SPROUT_OK;
    }
    /* [PETSc backend] solver=petsc: the system goes to solver_petsc.c */
    if (SP_OPT(ctx, SP_OPT_SOLVER) == SP_SOLVER_PETSC)
        return sp_petsc_solve(ctx, &ls->petsc, &ls->pat, ls->vals, b, x, o, info);
    int refresh = o->use_amg ? o->amg_refresh_its : o->refactor_its;
    if (o->stale_ok && ls->factor_valid && !ls->refactor_next && ls->use_amg == o->use_amg) {
        int its;
        if (pcg(ctx, ls, b, x, o->tol, 3 * refresh, bn, &its, &info->relres, &rc) == 0) {
            info->iterations = its;
            /* slow convergence: the preconditioner is too stale; renew it next time */
            ls->refactor_next = its > refresh;
            return SPROUT_OK;
        }
        if (rc)
            return rc;
        /* not converged: fall through to a fresh preconditioner */
    }
    if ((rc = renew(ctx, ls, o, info)))
        return rc;
    int its, maxit = o->use_amg ? 300 : 20;
    int failed = pcg(ctx, ls, b, x, o->tol, maxit, bn, &its, &info->relres, &rc);
    if (failed && o->use_amg) {
        /* AMG is not robust everywhere (near-incompressible material, very
         * flat elements): fall back to the factor for this solve */
        sp_log(ctx, "AMG-preconditioned CG did not converge in %d iterations (%s): falling back "
                    "to a Cholesky factor",
               maxit, rc ? ctx->errmsg : "residual too large");
        sp_solve_opts chol = *o;
        chol.use_amg = 0;
        double t_amg = info->t_factor;
        if ((rc = renew(ctx, ls, &chol, info)))
            return rc;
        info->t_factor += t_amg;
        info->fell_back = 1;
        maxit = 20;
        failed = pcg(ctx, ls, b, x, o->tol, maxit, bn, &its, &info->relres, &rc);
    }
    if (failed) {
        if (rc)
            return rc;
        return sp_error(ctx, SPROUT_ESOLVE,
                        "solve stalled at relative residual %.3g (> %.3g) after %d iterations with "
                        "a fresh %s",
                        info->relres, o->tol, its, ls->use_amg ? "AMG hierarchy" : "factor");
    }
    info->iterations = its;
    return SPROUT_OK;
}

int sp_linsys_pc_state(const sp_linsys *ls, const sprout_mesh *m, const sp_pc_inputs **in,
                       int *use_amg, int *refactor_next)
{
    if (!ls->vals || !ls->factor_valid || ls->mesh_serial != m->serial ||
        ls->topo_version != m->topo_version || ls->pcin.nv != m->nv)
        return 0;
    *in = &ls->pcin;
    *use_amg = ls->use_amg;
    *refactor_next = ls->refactor_next;
    return 1;
}

int sp_linsys_pc_restore(sprout_ctx *ctx, sp_linsys *ls, const sp_pc_inputs *in, int use_amg,
                         int refactor_next)
{
    if (in->nv != ls->pat.nv || in->n != ls->pat.n)
        return sp_error(ctx, SPROUT_EINVAL,
                        "the saved preconditioner is for %d dofs, the system has %d", in->n,
                        ls->pat.n);
    sp_solve_opts o = {0};
    o.use_amg = use_amg;
    o.coords = in->coords;
    o.pinned = in->pinned;
    o.extra = in->extra;
    o.nextra = in->nextra;
    o.param[0] = in->param[0];
    o.param[1] = in->param[1];
    sp_solve_info info;
    int rc = renew(ctx, ls, &o, &info);
    if (rc)
        return rc;
    ls->refactor_next = refactor_next;
    return SPROUT_OK;
}

int sp_guess_coefficients(const double *G, const double *r, int k, double *a)
{
    int keep = 0;
    double L[SP_NHIST * SP_NHIST] = {0};
    if (k > SP_NHIST)
        return 0;
    for (int i = 0; i < k; i++)
        a[i] = 0;
    for (int j = 0; j < k; j++) {
        double d = G[j * k + j];
        for (int p = 0; p < keep; p++)
            d -= L[j * SP_NHIST + p] * L[j * SP_NHIST + p];
        if (!(d > 1e-10 * G[j * k + j]))
            break;
        L[j * SP_NHIST + j] = sqrt(d);
        for (int i = j + 1; i < k; i++) {
            double t = G[i * k + j];
            for (int p = 0; p < j; p++)
                t -= L[i * SP_NHIST + p] * L[j * SP_NHIST + p];
            L[i * SP_NHIST + j] = t / L[j * SP_NHIST + j];
        }
        keep = j + 1;
    }
    for (int i = 0; i < keep; i++) {
        double t = r[i];
        for (int p = 0; p < i; p++)
            t -= L[i * SP_NHIST + p] * a[p];
        a[i] = t / L[i * SP_NHIST + i];
    }
    for (int i = keep - 1; i >= 0; i--) {
        double t = a[i];
        for (int p = i + 1; p < keep; p++)
            t -= L[p * SP_NHIST + i] * a[p];
        a[i] = t / L[i * SP_NHIST + i];
    }
    return keep;
}

void sp_guess_combine(const double *a, int keep, const double *const *hist, size_t lo,
                      size_t hi, double *u)
{
    SP_PAR_FOR(hi - lo)
    for (size_t d = lo; d < hi; d++) {
        double s = 0;
        for (int i = 0; i < keep; i++)
            s += a[i] * hist[i][d];
        u[d] = s;
    }
}

int sp_solver_get(sprout_ctx *ctx, sp_solver **out)
{
    if (!ctx->solver) {
        sp_solver *s = sp_calloc(1, sizeof *s);
        if (!s)
            return sp_error(ctx, SPROUT_ENOMEM, "out of memory");
        int rc = sp_linsys_create(ctx, &s->elastic);
        if (!rc)
            rc = sp_linsys_create(ctx, &s->diffusion);
        if (rc) {
            sp_solver_destroy(&s);
            return rc;
        }
        ctx->solver = s;
    }
    *out = ctx->solver;
    return SPROUT_OK;
}

double *sp_pool_get(sp_solver *s, int k, size_t n)
{
    double *b = s->pool[k];
    if (b && s->pool_cap[k] >= n) {
        s->pool[k] = NULL;
        return b;
    }
    free(b);
    s->pool[k] = NULL;
    return sp_malloc((n ? n : 1) * sizeof *b);
}

void sp_pool_put(sp_solver *s, int k, double *buf, size_t cap)
{
    if (!buf)
        return;
    free(s->pool[k]);
    s->pool[k] = buf;
    s->pool_cap[k] = cap;
}

void sp_solver_forget(sprout_ctx *ctx, const sprout_mesh *m)
{
    sp_solver *s = ctx->solver;
    if (!s)
        return;
    sp_linsys *ls[2] = {s->elastic, s->diffusion};
    for (int k = 0; k < 2; k++)
        if (ls[k] && ls[k]->vals && ls[k]->mesh_serial == m->serial) {
            drop_symbolic(ls[k]);
            ls[k]->mesh_serial = 0;
        }
    if (s->key_serial == m->serial) {
        for (int k = 0; k < SP_NHIST; k++) {
            free(s->hist[k]);
            s->hist[k] = NULL;
        }
        free(s->aw);
        s->aw = NULL;
        s->nhist = s->n_prev = 0;
        s->key_serial = 0;
    }
    sp_geom_free(&s->geom);
}

void sp_solver_destroy(sp_solver **ps)
{
    if (!ps || !*ps)
        return;
    sp_linsys_destroy(&(*ps)->elastic);
    sp_linsys_destroy(&(*ps)->diffusion);
    sp_geom_free(&(*ps)->geom);
    for (int k = 0; k < SP_NPOOL; k++)
        free((*ps)->pool[k]);
    for (int k = 0; k < SP_NHIST; k++)
        free((*ps)->hist[k]);
    free((*ps)->aw);
    free(*ps);
    *ps = NULL;
}

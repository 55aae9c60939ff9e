/*
 * solver.h: the one small interface to the sparse symmetric positive
 * definite solver (CHOLMOD now). A linear system owns its pattern, its
 * values and its factor; the symbolic analysis is redone only when the
 * mesh topology changes, the numeric factorization when asked.
 */
#ifndef SPROUT_SOLVER_H
#define SPROUT_SOLVER_H

#include "internal.h"
#include "element.h"
#include "sparse.h"

typedef struct sp_linsys sp_linsys;

int sp_linsys_create(sprout_ctx *ctx, sp_linsys **out);
void sp_linsys_destroy(sp_linsys **ls);
/* Make the pattern match mesh m with block size bs. *rebuilt is set to 1 if
 * the symbolic data had to be (re)built. Values are zeroed. */
int sp_linsys_setup(sprout_ctx *ctx, sp_linsys *ls, const sprout_mesh *m, int bs,
                    int *rebuilt);
const sp_pattern *sp_linsys_pattern(const sp_linsys *ls);
/* Memory held for the system: matrix plus preconditioner (bytes). */
size_t sp_linsys_bytes(const sp_linsys *ls);
double *sp_linsys_values(sp_linsys *ls);
/* Numeric factorization (and the symbolic analysis if it is stale). */
int sp_linsys_factor(sprout_ctx *ctx, sp_linsys *ls, int *analysed);

typedef struct sp_solve_info {
    double relres;     /* |b - A x| / |b| reached (the true residual) */
    int iterations;    /* conjugate-gradient iterations */
    int factorized, analysed;
    int fell_back;     /* AMG did not converge; a Cholesky factor solved it */
    double t_factor;   /* building the preconditioner (factor or AMG setup) */
} sp_solve_info;

/* systems of more unknowns than this hold their solve's work vectors only
 * while they are used (24 MiB of CG vectors here) */
#define SP_KEEP_VECTORS_ROWS (3 << 17)

typedef struct sp_solve_opts {
    double tol;           /* relative residual to reach */
    int stale_ok;         /* reuse the preconditioner built for earlier values */
    int refactor_its;     /* Cholesky: renew after a solve needing more CG iterations */
    int amg_refresh_its;  /* AMG: the same */
    int use_amg;          /* precondition by AMG instead of a Cholesky factor */
    const double *coords; /* 3*nv positions (AMG's near-null space), or NULL */
    const unsigned char *pinned; /* identity dofs (for AMG), or NULL */
    /* further inputs of the matrix, recorded with each new preconditioner
     * so that a resumed run can rebuild the same one (lib/checkpoint.c):
     * elasticity's per-element Young's moduli (ne, or NULL) and (E, nu);
     * diffusion's mass and stiffness factors */
    const double *extra;
    size_t nextra;
    double param[2];
    /* solver=petsc on more than one rank: the values hold this rank's
     * share of the matrix, the contributions of elements [e0, e1) of conn
     * (npe vertices each), and b the whole right-hand side; conn NULL: the
     * values are the whole matrix */
    const int *conn;
    int npe, e0, e1;
    /* with conn: the earlier increments (whole vectors, newest first) whose
     * energy-optimal combination the backend makes the initial guess, as
     * the serial elastic solve does itself (no rank holds the whole matrix) */
    const double *const *hist;
    int nhist;
    /* the caller can make the matrix's values again (remake(remake_ud,
     * values): the pattern's values from zero, the same numbers): an AMG
     * setup then frees them while it builds the hierarchy and has them
     * remade after, so that the matrix is not held beside its transients
     * (NULL: they are kept) */
    int (*remake)(void *ud, double *values);
    void *remake_ud;
} sp_solve_opts;

/* What the preconditioner in use was built from: the values the caller
 * assembles from these inputs (with the mesh's current connectivity) give
 * the same matrix to the bit, so the deterministic setup rebuilds the same
 * factor or hierarchy. */
typedef struct sp_pc_inputs {
    int nv, n;              /* vertices and dofs of the pattern */
    double *coords;         /* 3 nv positions */
    unsigned char *pinned;  /* n flags, or NULL */
    double *extra;          /* nextra values, or NULL */
    size_t nextra;
    double param[2];
} sp_pc_inputs;
/* 1 if ls holds a preconditioner built for mesh m's current topology (then
 * *in, *use_amg and *refactor_next describe it), 0 if the next solve on m
 * builds a new one anyway. */
int sp_linsys_pc_state(const sp_linsys *ls, const sprout_mesh *m, const sp_pc_inputs **in,
                       int *use_amg, int *refactor_next);
/* Build the preconditioner from the current values of ls (the caller
 * assembled them from in) as the solve that recorded in did, and take on
 * its renewal state. */
int sp_linsys_pc_restore(sprout_ctx *ctx, sp_linsys *ls, const sp_pc_inputs *in, int use_amg,
                         int refactor_next);

/* Solve A x = b (current values) to relative residual <= tol by conjugate
 * gradients preconditioned with a Cholesky factor or an AMG V-cycle, x the
 * initial guess on entry. With stale_ok, the preconditioner of earlier
 * values is reused while CG converges within the renewal threshold (slower:
 * renew before the next solve; not converged in 3 x the threshold: renew
 * now). Without it, the preconditioner is built for the current values. */
int sp_linsys_solve(sprout_ctx *ctx, sp_linsys *ls, const double *b, double *x,
                    const sp_solve_opts *o, sp_solve_info *info);

/* The per-context cache of linear systems. */
typedef struct sp_solver {
    sp_linsys *elastic;
    sp_linsys *diffusion;
    /* elastic state kept between steps of one mesh topology */
    unsigned long key_serial;
    int key_topo;
    int pins[6];        /* automatic pinned dofs, chosen once per topology */
    sp_geom geom;       /* the step's element geometry (element.h) */
    /* the step's large work arrays, kept from step to step (so that a
     * step does not map, fault in and return hundreds of MB) */
#define SP_NPOOL 10
    double *pool[SP_NPOOL];
    size_t pool_cap[SP_NPOOL];
#define SP_NHIST 4
    double *hist[SP_NHIST]; /* the last displacement increments, newest first: */
    int nhist, n_prev;      /* the next initial guess is their Galerkin combination */
    double *aw;             /* SP_NHIST * n_prev: their products with the matrix (only
                               while the guess is made) */
} sp_solver;
int sp_solver_get(sprout_ctx *ctx, sp_solver **out);
/* The coefficients a (k) of the energy-optimal combination of k earlier
 * increments h_i as initial guess: G a = r with G_ij = h_i^T A h_j and
 * r_i = h_i^T b, solved by Cholesky with a drop tolerance that keeps the
 * leading (newest) columns independent enough. Returns how many it kept
 * (the coefficients past them are 0). */
int sp_guess_coefficients(const double *G, const double *r, int k, double *a);
/* u[d] = sum over i < keep of a[i] hist[i][d], for d in [lo, hi) */
void sp_guess_combine(const double *a, int keep, const double *const *hist, size_t lo,
                      size_t hi, double *u);
/* A work array of at least n doubles from slot k of the pool (NULL: out of
 * memory); sp_pool_put gives one of cap doubles back (freeing the one the
 * slot held). */
double *sp_pool_get(sp_solver *s, int k, size_t n);
void sp_pool_put(sp_solver *s, int k, double *buf, size_t cap);
void sp_solver_destroy(sp_solver **s);
/* m's topology is about to change (refinement, elision): what the context's
 * solver keeps for it (matrices, factor, AMG hierarchy, the step's
 * geometry and the increments of the initial guess) is of no more use and
 * is freed, so that it is not held beside the new mesh being built. */
void sp_solver_forget(sprout_ctx *ctx, const sprout_mesh *m);

#endif

/*
 * amg.h: smoothed-aggregation algebraic multigrid (Vanek, Mandel, Brezina
 * 1996) as a preconditioner for the symmetric positive definite systems of
 * sparse.h: linear elasticity (bs = 3, near-null space = the six rigid-body
 * modes from the vertex coordinates) or scalar problems (bs = 1, the
 * constant). Plain C11, no dependency beyond LAPACK dpotrf/dpotrs (OpenBLAS)
 * for the coarsest level.
 *
 * Hierarchy: every level is a block-sparse (BSR) matrix with full (not
 * upper-only) storage; level 0 has the pattern's blocks (bs x bs), coarser
 * levels 6 x 6 blocks (one block row per aggregate). Strength of connection
 * from block Frobenius norms, standard 3-pass greedy aggregation, tentative
 * prolongator by a QR of the near-null space restricted to each aggregate,
 * prolongator smoothing P = (I - 4/(3 rho) D^-1 A) P_tent with D the block
 * diagonal and rho from a power iteration, Galerkin A_c = P^T A P, dense
 * Cholesky on the coarsest level. Smoother: block Gauss-Seidel, forward
 * before and backward after the coarse correction, so one V-cycle is a
 * symmetric positive definite operator (a valid CG preconditioner).
 *
 * Pinned dofs (identity rows/columns, e.g. the auto pins of elasticity.c)
 * are Dirichlet dofs: their couplings are dropped, their rows of the
 * near-null space and of P are zero, the smoother alone handles them.
 *
 * An sp_amg holds its own single-precision copies of every level's matrix
 * (the fine one renumbered breadth-first), so a hierarchy outlives the
 * values it was built from; the V-cycle sums in double. apply/pcg use work
 * arrays inside the object: one thread per sp_amg at a time.
 */
#ifndef SPROUT_AMG_H
#define SPROUT_AMG_H

#include "internal.h"
#include "sparse.h"

#define SP_AMG_MAXLEV 16

typedef struct sp_amg sp_amg;

typedef struct sp_amg_opts {
    double theta;     /* strength threshold (0 = every nonzero block is strong); 0.0 */
    int coarse_max;   /* stop coarsening at <= this many dofs; 1500 (200 for
                         scalar problems when setup is given no opts) */
    int max_levels;   /* 10 */
    int sweeps;       /* Gauss-Seidel sweeps before and after; 1 */
    int smooth_p;     /* 1: smoothed aggregation; 0: plain (tentative) aggregation */
    int power_its;    /* power iterations for rho(D^-1 A); 10 */
} sp_amg_opts;

void sp_amg_default_opts(sp_amg_opts *o);

typedef struct sp_amg_stats {
    int levels;
    int n[SP_AMG_MAXLEV];          /* dofs per level (including inert coarse dofs) */
    int nblocks[SP_AMG_MAXLEV];    /* block rows (vertices, then aggregates) */
    long long nnz[SP_AMG_MAXLEV];  /* scalar nonzeros stored (full storage) */
    double op_complexity;          /* sum nnz / nnz(level 0) */
    double grid_complexity;        /* sum n / n(level 0) */
    double t_setup;                /* seconds */
    double t_convert, t_aggregate, t_smooth_p, t_galerkin, t_coarse;
    size_t bytes;                  /* memory held by the hierarchy */
    size_t bytes_a[SP_AMG_MAXLEV]; /* of which level l's matrix, */
    size_t bytes_pr[SP_AMG_MAXLEV]; /* its prolongator and restriction */
} sp_amg_stats;

/* Build the hierarchy for A (pattern p, upper-triangle values). coords: 3*nv
 * current vertex positions (bs = 3; NULL: translations only); pinned: n dof
 * flags (NULL: none) for identity rows. opts NULL: defaults. */
int sp_amg_setup_opts(sprout_ctx *ctx, const sp_pattern *p, const double *values,
                      const double *coords, const unsigned char *pinned,
                      const sp_amg_opts *opts, sp_amg **out);
int sp_amg_setup(sprout_ctx *ctx, const sp_pattern *p, const double *values,
                 const double *coords, const unsigned char *pinned, sp_amg **out);
/* The same, freeing *values (setting it NULL) as soon as the hierarchy has
 * its own copy of them, so that the caller's matrix is not held beside the
 * setup's transients; the caller makes its values again afterwards. */
int sp_amg_setup_release(sprout_ctx *ctx, const sp_pattern *p, double **values,
                         const double *coords, const unsigned char *pinned, sp_amg **out);
/* z = M^-1 r: one V-cycle from a zero guess (z and r may not alias; z is
 * level 0's residual vector until the end). */
void sp_amg_apply(const sp_amg *amg, const double *r, double *z);
void sp_amg_destroy(sp_amg **amg);
void sp_amg_get_stats(const sp_amg *amg, sp_amg_stats *st);
int sp_amg_size(const sp_amg *amg); /* n, dofs of level 0 */

/* Conjugate gradients on the matrix (pat, values) preconditioned by the
 * V-cycle,
 * from the initial guess in x, to |b - A x| <= tol |b| (true residual
 * checked at the end). Returns SPROUT_OK when converged, SPROUT_ESOLVE if
 * not within maxit (or on breakdown), SPROUT_ENOMEM. */
int sp_amg_pcg(sprout_ctx *ctx, const sp_amg *amg, const sp_pattern *pat, const double *values,
               const double *b, double *x, double tol, int maxit, int *its, double *relres);

#endif

/*
 * solver_petsc.h: the PETSc backend of the linear solves (option
 * solver=petsc, a build with -DSPROUT_PETSC=ON). Phase 1 of running past
 * one machine: the mesh and the model are replicated on every MPI rank,
 * and the algebra is distributed: each rank owns the block rows of its
 * vertex range and fills the elastic matrix from its own elements
 * (MatSetPreallocationCOO once per topology, MatSetValuesCOO every solve;
 * PETSc sums the entries of rows shared with other ranks), CG + GAMG with
 * the rigid-body modes as near-null space solves, and the solution is
 * gathered back on every rank. docs/scale.md.
 *
 * In a build without PETSc the same functions exist: sp_petsc_available()
 * is 0, and asking for the backend is an error that says how to get it.
 */
#ifndef SPROUT_SOLVER_PETSC_H
#define SPROUT_SOLVER_PETSC_H

#include "internal.h"
#include "solver.h"

typedef struct sp_petsc_sys sp_petsc_sys;

/* 1 when sprout was built with PETSc */
int sp_petsc_available(void);
/* SPROUT_OK, or an error naming the build option (a build without PETSc) */
int sp_petsc_require(sprout_ctx *ctx);
/* option petsc_options: PETSc options (e.g. "-pc_type hypre"), inserted
 * into PETSc's options database under the prefix sprout_ */
int sp_petsc_set_options(sprout_ctx *ctx, const char *opts);
/* the text last given to sp_petsc_set_options ("" when none) */
const char *sp_petsc_get_options(void);

/* Solve pat/vals x = b on PETSc (x the initial guess on entry, the
 * solution on every rank on return) to relative residual o->tol, with
 * the preconditioner kept in *sys across solves of one pattern and
 * rebuilt when a solve needs more iterations than o->amg_refresh_its.
 * Before the solve, the ranks check that they hold the same b, matrix and
 * coordinates (the replicas of the model have not diverged). */
int sp_petsc_solve(sprout_ctx *ctx, sp_petsc_sys **sys, const sp_pattern *pat,
                   const double *vals, const double *b, double *x, const sp_solve_opts *o,
                   sp_solve_info *info);
/* The split of an assembly across the ranks: this rank's vertex range
 * [*v0, *v1) (its block rows) and element range [*e0, *e1) (the elements
 * it assembles), each as even as integers allow. Returns the number of
 * ranks (1: nothing to split; always 1 in a build without PETSc), or -1
 * when PETSc fails to initialise (the error is on ctx). */
int sp_petsc_share(sprout_ctx *ctx, int nv, int ne, int *v0, int *v1, int *e0, int *e1);
/* x (n doubles) summed over the ranks, the same bits on every rank */
int sp_petsc_sum(sprout_ctx *ctx, double *x, int n);
/* the least of v over the ranks (every rank must call it) */
int sp_petsc_min(int v);
/* The replica check: the ranks hash the narr arrays (arr[k] of len[k]
 * doubles; NULL ones skipped) and compare; a difference is an error
 * naming the rank and the system (`what`, of n unknowns). */
int sp_petsc_check_replicas(sprout_ctx *ctx, const char *what, int n, int narr,
                            const double *const *arr, const size_t *len);
/* drop the PETSc objects of a pattern (the topology changed) */
void sp_petsc_sys_destroy(sp_petsc_sys **sys);
/* bytes PETSc holds for the system on this rank (matrix and hierarchy) */
size_t sp_petsc_sys_bytes(const sp_petsc_sys *sys);

#endif

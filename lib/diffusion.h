/* diffusion.h: morphogen diffusion, decay and production (formulation step 2). */
#ifndef SPROUT_DIFFUSION_H
#define SPROUT_DIFFUSION_H
#include "internal.h"
#include "element.h"
#include "solver.h"

/* Advance every morphogen with dynamics by dt; *nsolved receives the
 * number of morphogens that needed a linear solve. */
/* 1 if a morphogen of m diffuses (D > 0): the step solves a system for it */
int sp_diffusion_solves(const sprout_mesh *m);
int sp_diffusion_step(sprout_ctx *ctx, sprout_mesh *m, sp_linsys *ls, const sp_geom *geom,
                      double dt, int *nsolved);
/* Rebuild the preconditioner the diffusion system had when a run was saved
 * (lib/checkpoint.c), from the recorded positions, factors and clamps. */
int sp_diffusion_restore_pc(sprout_ctx *ctx, const sprout_mesh *m, sp_linsys *ls,
                            const sp_pc_inputs *in, int use_amg, int refactor_next);
#endif

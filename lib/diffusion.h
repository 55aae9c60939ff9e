/* diffusion.h: morphogen diffusion, decay and production (FORMULATION 2.2). */
#ifndef SPROUT_DIFFUSION_H
#define SPROUT_DIFFUSION_H
#include "internal.h"
#include "element.h"
#include "solver.h"

/* Advance every morphogen with dynamics by dt; *nsolved receives the
 * number of morphogens that needed a linear solve. */
int sp_diffusion_step(sprout_ctx *ctx, sprout_mesh *m, sp_linsys *ls, const sp_geom *geom,
                      double dt, int *nsolved);
#endif

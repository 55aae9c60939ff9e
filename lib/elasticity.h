/* elasticity.h: the elastic solve of a growth step (formulation step 6). */
#ifndef SPROUT_ELASTICITY_H
#define SPROUT_ELASTICITY_H
#include "internal.h"
#include "element.h"
#include "solver.h"

struct sp_growth_src;
typedef struct sp_elastic_result {
    double t_assembly, t_factor, t_solve, relres;
    int symbolic, factorized, iterations;
    int assembled; /* elements this rank assembled (all, unless split across MPI ranks) */
    int too_large; /* SPROUT_ESTEP: the lowest element growing too much in one step, else -1 */
} sp_elastic_result;

/* Solve for the displacement increment u (3*nv) minimising
 * W(u) = 1/2 sum_e int (eps(u) - eps*_e) : C : (eps(u) - eps*_e) dV on the
 * current geometry, the target strains eps*_e made from gs (and the
 * polarity flags recorded in gs->flags): a small mesh's whole in one
 * parallel pass, a large one's element by element as it is assembled, so
 * that no per-element array is held beside the system. An element whose growth is
 * too large (max_step_growth) stops the solve with SPROUT_ESTEP and the
 * lowest such element in res->too_large (the caller says so). Rigid
 * motions are removed as formulation step 6 says (or the mesh's fixed
 * axes used). */
int sp_elastic_solve(sprout_ctx *ctx, sprout_mesh *m, sp_linsys *ls, const sp_geom *geom,
                     const struct sp_growth_src *gs, double *u, sp_elastic_result *res);
/* The displacement gradient H_ij = du_i/dx_j of element e (volume mean
 * over its quadrature points), on the current geometry. */
void sp_elastic_gradient(const sprout_mesh *m, const sp_geom *geom, int e, const double *u,
                         double H[9]);
/* The same at quadrature point q alone (zero if q is out of range). */
void sp_elastic_gradient_at(const sprout_mesh *m, const sp_geom *geom, int e, int q,
                            const double *u, double H[9]);
/* The element stiffness Ke (nd x nd, nd = 3 nn, row-major, local dof
 * 3a+i) and load fe = int B^T C eps* of an evaluated element, eps one
 * target strain per quadrature point, packed (sp_eps_pack). */
struct sp_elem_eval;
void sp_elastic_element(const struct sp_elem_eval *ev, double E, double nu, const double *eps,
                        double *Ke, double *fe);
/* The six pinned dofs that remove the rigid modes: 3 at the vertex
 * farthest from the centroid, 2 at the vertex farthest from it, 1 at the
 * vertex farthest from that line (pin: 3 nv flags, set here). */
void sp_elastic_auto_pins(const sprout_mesh *m, unsigned char *pin);
/* The net rigid motion of u: volume-mean displacement t, volume-mean
 * rotation (half curl) w, about the volume centroid c of the mesh. */
void sp_rigid_mean(const sprout_mesh *m, const sp_geom *geom, const double *u, double t[3],
                   double w[3], double c[3]);
/* Rebuild the preconditioner ls had when a run was saved (lib/checkpoint.c):
 * assemble the stiffness of mesh m's connectivity at the recorded positions,
 * moduli and pins, and build from it as the solve did. */
int sp_elastic_restore_pc(sprout_ctx *ctx, const sprout_mesh *m, sp_linsys *ls,
                          const sp_pc_inputs *in, int use_amg, int refactor_next);
#endif

/*
 * element.h: the one internal interface behind which element formulations
 * live (T4 now; P6 prisms slot in here without touching assembly).
 * For element e in configuration x (3*nv), sp_element_eval gives, at each
 * quadrature point q, the weight w[q] (the volume it represents, so
 * sum w = element volume) and the shape-function gradients dN[q][a][:]
 * with respect to the current coordinates.
 */
#ifndef SPROUT_ELEMENT_H
#define SPROUT_ELEMENT_H

#include "internal.h"

#define SP_MAXN 6   /* nodes per element */
#define SP_MAXQ 6   /* quadrature points per element */

typedef struct sp_elem_eval {
    int nn, nq;
    double w[SP_MAXQ];
    double dN[SP_MAXQ][SP_MAXN][3];
} sp_elem_eval;

int sp_element_nnodes(int type);
int sp_element_nqp(int type);
/* Returns 0, or -1 if the element is degenerate or inverted at some point
 * (non-positive Jacobian). */
int sp_element_eval(const sprout_mesh *m, const double *x, int e, sp_elem_eval *ev);
double sp_element_volume(const sprout_mesh *m, int e);
double sp_element_quality(const sprout_mesh *m, int e);
/* Gradient of the interpolant of vertex values f in element e at its
 * centroid (exact and constant in a tetrahedron). */
void sp_element_gradient(const sprout_mesh *m, int e, const double *f, double g[3]);
/* A length scale of the element (cube root of volume). */
double sp_element_size(const sprout_mesh *m, int e);
/* The geometry of every element in the current positions, computed once
 * per step and shared by diffusion, assembly and the step's outputs: for
 * T4 the volume and the four shape-function gradients (13 doubles per
 * element). Meshes of other types keep no cache (ne = 0): sp_geom_eval
 * then evaluates. */
typedef struct sp_geom {
    int ne;
    size_t cap;
    double *g;
} sp_geom;
/* Fill g for the positions m->x (in parallel). Returns -1, or the lowest
 * element that is degenerate or inverted; SPROUT_ENOMEM is reported in
 * *oom (the cache is then empty and sp_geom_eval evaluates). */
int sp_geom_update(const sprout_mesh *m, sp_geom *g, int *oom);
void sp_geom_free(sp_geom *g);
/* sp_element_eval of element e in m->x, from g when it holds m's
 * elements (g may be NULL). */
int sp_geom_eval(const sp_geom *g, const sprout_mesh *m, int e, sp_elem_eval *ev);

/* Topology of non-T4 meshes (surface of prisms). */
int sp_element_build_topology(sprout_ctx *ctx, sprout_mesh *m);

#endif

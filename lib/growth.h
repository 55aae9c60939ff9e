/* growth.h: specified growth tensors and target strains (formulation steps 4-5). */
#ifndef SPROUT_GROWTH_H
#define SPROUT_GROWTH_H
#include "internal.h"

/* G (9*ne) from the element means of KPAR, KPAR2, KPER and the frames. */
void sp_growth_tensors(const sprout_mesh *m, const unsigned char *flags, const double *p,
                       const double *q, double *G);
/* Elements without polarity (flags 0) whose rates are not all equal: they
 * grow isotropically at the mean of the three. Returns how many; *first
 * the first of them, kpar/kpar2/kper its rates. */
int sp_growth_unpolarised(const sprout_mesh *m, const unsigned char *flags, int *first,
                          double k[3]);
/* Target strain increments eps (9*ne*nqp): Phi(G dt) + s R (R = m->resid,
 * already rotated to the current configuration), s = retention^dt. */
void sp_growth_targets(const sprout_mesh *m, const double *G, double dt, int mode,
                       double retention, double *eps);
/* Element e alone (the step's outputs remake them element by element):
 * its tensor G (9) from its flags and frame; its target strains eps (9 per
 * quadrature point) from its G, with s = sp_growth_retained(retention, dt). */
void sp_growth_tensor(const sprout_mesh *m, int e, unsigned char flags, const double *pe,
                      const double *qe, double *g);
void sp_growth_target(const sprout_mesh *m, int e, const double *G, double dt, int mode,
                      double s, double *eps);
double sp_growth_retained(double retention, double dt);

/* A target strain as the elastic solve reads it, SP_EPS_N numbers per
 * quadrature point: t00, t11, t22, t01 + t10, t02 + t20, t12 + t21 (the
 * stress of t is that of its symmetric part, formed from exactly these
 * sums: lib/elasticity.c) */
#define SP_EPS_N 6
void sp_eps_pack(const double t[9], double o[SP_EPS_N]);

typedef struct sp_growth_opts {
    double min_gradient, dt, retention, max_step;
    int mode; /* SP_GROWTH_EXPONENTIAL or SP_GROWTH_LINEAR */
} sp_growth_opts;
/* Steps 3-5 in one pass over the elements, with no per-element array but
 * its results: each element's polarity flags (ne) and target strains (eps:
 * SP_EPS_N per quadrature point, packed). Returns the lowest element
 * whose specified strain G dt has an eigenvalue beyond max_step (that
 * eigenvalue in *w_bad), or ne. */
int sp_growth_step(const sprout_mesh *m, const sp_growth_opts *o, unsigned char *flags,
                   double *eps, double *w_bad);
#endif

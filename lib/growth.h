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
#endif

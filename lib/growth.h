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
/* Steps 3-5 element by element (the elastic assembly of a large mesh asks
 * for each element's target strains as it goes, so that no per-element
 * array is made): the mesh, the options, what they need from the whole mesh (the
 * polariser ranges, the retained fraction s), and where the elements'
 * polarity flags go (ne). */
typedef struct sp_growth_src {
    const sprout_mesh *m;
    sp_growth_opts o;
    double r[2], s;
    unsigned char *flags;
} sp_growth_src;
#define SP_GROWTH_TOO_LARGE 0x80 /* a flag: G dt has an eigenvalue beyond max_step */
void sp_growth_prepare(const sprout_mesh *m, const sp_growth_opts *o, sp_growth_src *src,
                       unsigned char *flags);
/* Element e's polarity frame (pe, qe), growth tensor G and target strains
 * t (9 per quadrature point, not packed); returns its polarity flags. */
unsigned char sp_growth_of(const sp_growth_src *src, int e, double pe[3], double qe[3],
                           double G[9], double *t);
/* Element e: its flags (with SP_GROWTH_TOO_LARGE if so, and then returns
 * 1) and packed target strains (eps: SP_EPS_N per quadrature point). */
int sp_growth_element(const sp_growth_src *src, int e, double *eps);
/* That eigenvalue of element e's G dt beyond max_step (0 if none). */
double sp_growth_excess(const sp_growth_src *src, int e);
/* 0 if no element has a target strain (all growth rates zero, no
 * retained residual strain): then every one is exactly zero. */
int sp_growth_any(const sp_growth_src *src);
/* Every element into eps (SP_EPS_N per quadrature point): returns the
 * lowest element whose growth is too large, or ne. */
int sp_growth_step(const sp_growth_src *src, double *eps);
#endif

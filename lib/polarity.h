/* polarity.h: per-element polarity frames (formulation step 3). */
#ifndef SPROUT_POLARITY_H
#define SPROUT_POLARITY_H
#include "internal.h"

enum { SP_POL_NONE = 0, SP_POL_P = 1, SP_POL_Q = 2 }; /* bit flags */

/* For every element: flags (SP_POL_P if grad POL present, SP_POL_Q if the
 * part of grad POL2 orthogonal to p -- or grad POL2 itself when p is absent
 * -- is present), and unit vectors p, q (3*ne each; zero where absent). */
void sp_polarity_frames(const sprout_mesh *m, double min_gradient, unsigned char *flags,
                        double *p, double *q);
/* The same for one element e (returns its flags), given the ranges of POL
 * and POL2 over the mesh (sp_polarity_ranges): the step's outputs remake
 * the frames element by element, with no per-element array. */
void sp_polarity_ranges(const sprout_mesh *m, double r[2]);
unsigned char sp_polarity_frame(const sprout_mesh *m, double min_gradient, const double r[2],
                                int e, double pe[3], double qe[3]);
#endif

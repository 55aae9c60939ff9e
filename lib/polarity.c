/*
 * polarity.c: the per-element polarity frame from the gradients of POL and
 * POL2 (FORMULATION 2.3). p = grad POL / |grad POL|; q = grad POL2 made
 * orthogonal to p and normalised; r = p x q. A gradient counts as absent
 * when its length is at most min_gradient x (field range) / (element size),
 * so a constant field has no polarity and round-off gives none.
 */
#include <math.h>
#include <string.h>

#include "element.h"
#include "parallel.h"
#include "polarity.h"

static double field_range(const sprout_mesh *m, const double *f)
{
    double lo = f[0], hi = f[0];
    for (int i = 1; i < m->nv; i++) {
        lo = f[i] < lo ? f[i] : lo;
        hi = f[i] > hi ? f[i] : hi;
    }
    return hi - lo;
}

static double norm3(const double *v) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

void sp_polarity_ranges(const sprout_mesh *m, double r[2])
{
    r[0] = field_range(m, m->fields[SP_F_POL].v);
    r[1] = field_range(m, m->fields[SP_F_POL2].v);
}

unsigned char sp_polarity_frame(const sprout_mesh *m, double min_gradient, const double r[2],
                                int e, double pe[3], double qe[3])
{
    const double *pol = m->fields[SP_F_POL].v, *pol2 = m->fields[SP_F_POL2].v;
    double g1[3], g2[3], r1 = r[0], r2 = r[1];
    /* the element's size only where a polariser varies (it costs a volume
     * and a cube root per element and step) */
    double h = r1 > 0 || r2 > 0 ? sp_element_size(m, e) : 0;
    unsigned char fl = 0;
    memset(pe, 0, 3 * sizeof *pe);
    memset(qe, 0, 3 * sizeof *qe);
    if (r1 > 0) {
        sp_element_gradient(m, e, pol, g1);
        double n1 = norm3(g1);
        if (n1 > min_gradient * r1 / h) {
            fl |= SP_POL_P;
            for (int i = 0; i < 3; i++)
                pe[i] = g1[i] / n1;
        }
    }
    if (r2 > 0) {
        sp_element_gradient(m, e, pol2, g2);
        if (fl & SP_POL_P) {
            double d = g2[0] * pe[0] + g2[1] * pe[1] + g2[2] * pe[2];
            for (int i = 0; i < 3; i++)
                g2[i] -= d * pe[i];
        }
        double n2 = norm3(g2);
        if (n2 > min_gradient * r2 / h) {
            fl |= SP_POL_Q;
            for (int i = 0; i < 3; i++)
                qe[i] = g2[i] / n2;
        }
    }
    return fl;
}

void sp_polarity_frames(const sprout_mesh *m, double min_gradient, unsigned char *flags,
                        double *p, double *q)
{
    double r[2];
    sp_polarity_ranges(m, r);
    SP_PAR_FOR(m->ne)
    for (int e = 0; e < m->ne; e++)
        flags[e] = sp_polarity_frame(m, min_gradient, r, e, &p[3 * (size_t)e], &q[3 * (size_t)e]);
}

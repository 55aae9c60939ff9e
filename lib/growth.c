/*
 * growth.c: the specified growth rate tensor of every element and the
 * target strain increment of the step (FORMULATION 2.4 and 2.5).
 *   G = kpar p p^T + kpar2 q q^T + kper r r^T, with the degenerate cases:
 *   only p:  kpar p p^T + kperp (I - p p^T), kperp = (kpar2 + kper)/2;
 *   only q:  kpar2 q q^T + ((kpar + kper)/2) (I - q q^T);
 *   neither: ((kpar + kpar2 + kper)/3) I.
 * A model that never set KPAR2 has kpar2 = kper wherever it is used, which
 * makes kperp = kper (FORMULATION) and keeps the isotropic trace.
 *   eps* = Phi(G dt) + s Q R Q^T, Phi(A) = exp(A) - I or A.
 */
#include <math.h>
#include <string.h>

#include "element.h"
#include "growth.h"
#include "linalg3.h"
#include "parallel.h"
#include "polarity.h"

static double elem_mean(const sprout_mesh *m, int e, const double *f)
{
    int npe = m->type;
    double s = 0;
    for (int a = 0; a < npe; a++)
        s += f[m->conn[npe * e + a]];
    return s / npe;
}

void sp_growth_tensor(const sprout_mesh *m, int e, unsigned char flags, const double *pe,
                      const double *qe, double *g)
{
    const double *KP = m->fields[SP_F_KPAR].v, *KP2 = m->fields[SP_F_KPAR2].v,
                 *KR = m->fields[SP_F_KPER].v;
    int kpar2_set = m->fields[SP_F_KPAR2].was_set;
    double kpar = elem_mean(m, e, KP), kper = elem_mean(m, e, KR);
    double kpar2 = kpar2_set ? elem_mean(m, e, KP2) : kper;
    double iso, a, ka;
    const double *axis = NULL;
    memset(g, 0, 9 * sizeof *g);
    switch (flags) {
    case SP_POL_P | SP_POL_Q: {
        double r[3] = {pe[1] * qe[2] - pe[2] * qe[1], pe[2] * qe[0] - pe[0] * qe[2],
                       pe[0] * qe[1] - pe[1] * qe[0]};
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                g[3 * i + j] = kpar * pe[i] * pe[j] + kpar2 * qe[i] * qe[j] + kper * r[i] * r[j];
        return;
    }
    case SP_POL_P:
        axis = pe, ka = kpar, iso = 0.5 * (kpar2 + kper);
        break;
    case SP_POL_Q:
        axis = qe, ka = kpar2, iso = 0.5 * (kpar + kper);
        break;
    default:
        iso = (kpar + kpar2 + kper) / 3.0, ka = iso;
        break;
    }
    for (int i = 0; i < 3; i++)
        g[4 * i] = iso;
    if (axis)
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                a = axis[i] * axis[j];
                g[3 * i + j] += (ka - iso) * a;
            }
}

void sp_growth_tensors(const sprout_mesh *m, const unsigned char *flags, const double *p,
                       const double *q, double *G)
{
    SP_PAR_FOR(m->ne)
    for (int e = 0; e < m->ne; e++)
        sp_growth_tensor(m, e, flags[e], &p[3 * (size_t)e], &q[3 * (size_t)e], &G[9 * (size_t)e]);
}

int sp_growth_unpolarised(const sprout_mesh *m, const unsigned char *flags, int *first,
                          double k[3])
{
    const double *KP = m->fields[SP_F_KPAR].v, *KP2 = m->fields[SP_F_KPAR2].v,
                 *KR = m->fields[SP_F_KPER].v;
    int kpar2_set = m->fields[SP_F_KPAR2].was_set, n = 0, ne = m->ne, lo = ne;
    /* in parallel (every element of an unpolarised model is looked at,
     * every step until one is found): the count and the lowest */
    SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) reduction(+ : n) reduction(min : lo) if (ne >= SP_PAR_MIN))
    for (int e = 0; e < ne; e++) {
        if (flags[e] & (SP_POL_P | SP_POL_Q))
            continue;
        double kpar = elem_mean(m, e, KP), kper = elem_mean(m, e, KR);
        double kpar2 = kpar2_set ? elem_mean(m, e, KP2) : kper;
        double scale = 1e-12 * (fabs(kpar) + fabs(kpar2) + fabs(kper));
        if (fabs(kpar - kper) > scale || fabs(kpar2 - kper) > scale) {
            n++;
            lo = e < lo ? e : lo;
        }
    }
    if (n) {
        *first = lo;
        k[0] = elem_mean(m, lo, KP), k[2] = elem_mean(m, lo, KR);
        k[1] = kpar2_set ? elem_mean(m, lo, KP2) : k[2];
    }
    return n;
}

void sp_growth_target(const sprout_mesh *m, int e, const double *G, double dt, int mode,
                      double s, double *eps)
{
    int nq = sp_element_nqp(m->type);
    double A[9], phi[9];
    for (int k = 0; k < 9; k++)
        A[k] = G[k] * dt;
    if (mode == SP_GROWTH_EXPONENTIAL)
        sp_sym3_expm1(A, phi);
    else
        memcpy(phi, A, sizeof A);
    for (int qp = 0; qp < nq; qp++) {
        double *t = &eps[9 * qp];
        double R[9];
        sp_sym6_unpack(&m->resid[SP_RESID_N * ((size_t)e * nq + qp)], R);
        for (int k = 0; k < 9; k++)
            t[k] = phi[k] + s * R[k];
    }
}

double sp_growth_retained(double retention, double dt)
{
    return retention > 0 ? pow(retention, dt) : 0;
}

void sp_growth_targets(const sprout_mesh *m, const double *G, double dt, int mode,
                       double retention, double *eps)
{
    int nq = sp_element_nqp(m->type);
    double s = sp_growth_retained(retention, dt);
    SP_PAR_FOR(m->ne)
    for (int e = 0; e < m->ne; e++)
        sp_growth_target(m, e, &G[9 * (size_t)e], dt, mode, s, &eps[9 * (size_t)nq * e]);
}

void sp_eps_pack(const double t[9], double o[SP_EPS_N])
{
    o[0] = t[0], o[1] = t[4], o[2] = t[8];
    o[3] = t[1] + t[3], o[4] = t[2] + t[6], o[5] = t[5] + t[7];
}

/* The largest |eigenvalue| of G dt above maxg, or 0 (every eigenvalue is
 * at most the Frobenius norm: only elements that might exceed the bound
 * need the eigen-decomposition) */
static double too_large(const double G[9], double dt, double maxg)
{
    double w[3], V[9], A[9], fro = 0;
    for (int k = 0; k < 9; k++) {
        A[k] = G[k] * dt;
        fro += A[k] * A[k];
    }
    if (fro <= maxg * maxg)
        return 0;
    sp_sym3_eigen(A, w, V);
    for (int k = 0; k < 3; k++)
        if (fabs(w[k]) > maxg)
            return w[k];
    return 0;
}

void sp_growth_prepare(const sprout_mesh *m, const sp_growth_opts *o, sp_growth_src *src,
                       unsigned char *flags)
{
    src->m = m;
    src->o = *o;
    sp_polarity_ranges(m, src->r);
    src->s = sp_growth_retained(o->retention, o->dt);
    src->flags = flags;
}

unsigned char sp_growth_of(const sp_growth_src *src, int e, double pe[3], double qe[3],
                           double G[9], double *t)
{
    const sprout_mesh *m = src->m;
    unsigned char fl = sp_polarity_frame(m, src->o.min_gradient, src->r, e, pe, qe);
    sp_growth_tensor(m, e, fl, pe, qe, G);
    sp_growth_target(m, e, G, src->o.dt, src->o.mode, src->s, t);
    return fl;
}

int sp_growth_element(const sp_growth_src *src, int e, double *eps)
{
    int nq = sp_element_nqp(src->m->type);
    double pe[3], qe[3], G[9], t[9 * SP_MAXQ];
    unsigned char fl = sp_growth_of(src, e, pe, qe, G, t);
    int big = too_large(G, src->o.dt, src->o.max_step) != 0;
    src->flags[e] = fl | (big ? SP_GROWTH_TOO_LARGE : 0);
    for (int q = 0; q < nq; q++)
        sp_eps_pack(&t[9 * q], &eps[SP_EPS_N * q]);
    return big;
}

double sp_growth_excess(const sp_growth_src *src, int e)
{
    double pe[3], qe[3], G[9], t[9 * SP_MAXQ];
    sp_growth_of(src, e, pe, qe, G, t);
    return too_large(G, src->o.dt, src->o.max_step);
}

int sp_growth_any(const sp_growth_src *src)
{
    const sprout_mesh *m = src->m;
    const double *KP = m->fields[SP_F_KPAR].v, *KP2 = m->fields[SP_F_KPAR2].v,
                 *KR = m->fields[SP_F_KPER].v;
    int kpar2_set = m->fields[SP_F_KPAR2].was_set;
    for (int i = 0; i < m->nv; i++)
        if (KP[i] != 0 || KR[i] != 0 || (kpar2_set && KP2[i] != 0))
            return 1;
    if (src->s > 0) {
        size_t n = (size_t)SP_RESID_N * sp_element_nqp(m->type) * m->ne;
        for (size_t i = 0; i < n; i++)
            if (m->resid[i] != 0)
                return 1;
    }
    return 0;
}

int sp_growth_step(const sp_growth_src *src, double *eps)
{
    int ne = src->m->ne, nq = sp_element_nqp(src->m->type), bad = ne;
    SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) reduction(min : bad) if (ne >= SP_PAR_MIN))
    for (int e = 0; e < ne; e++)
        if (sp_growth_element(src, e, &eps[SP_EPS_N * (size_t)nq * e]))
            bad = e < bad ? e : bad;
    return bad;
}

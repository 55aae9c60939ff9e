/*
 * elasticity.c: assembly and solution of the elastic step (FORMULATION 2.6).
 * K = sum_e sum_q w_q B^T C B, f = sum_e sum_q w_q B^T C eps*, for isotropic
 * C (Lame lambda, mu from E, nu) with the proper volume weights.
 * Rigid motions: without user constraints, pin 3 dofs at a vertex a, 2 at a
 * vertex b far from it, 1 at a vertex c far from the line ab; solve; then
 * subtract the rigid motion that is the least-squares (volume-weighted L2)
 * fit to the displacement field's translation and to its gradient's skew
 * part: the volume-mean displacement and the volume-mean vorticity. So the
 * step adds no net translation or rotation, and a pure stretch (zero
 * vorticity everywhere) is left untouched on any mesh. Fitting u itself by
 * t + w x r instead would, on a mesh with anisotropic second moments, read
 * a stretch as part rotation, and subtracting that linearised rotation
 * distorts the body at O(w^2) per step (docs/formulation-notes.md).
 * Deterministic (no random choices).
 */
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "element.h"
#include "elasticity.h"
#include "growth.h"
#include "memory.h"
#include "parallel.h"
#include "solver_petsc.h"

/* Lame's constants of (E, nu) */
SP_INLINE void lame(double E, double nu, double *lam, double *mu)
{
    *lam = E * nu / ((1 + nu) * (1 - 2 * nu));
    *mu = E / (2 * (1 + nu));
}

/* the stress of the symmetric part of the target strain t, packed
 * (growth.h: t00, t11, t22 and the sums t01 + t10, t02 + t20, t12 + t21,
 * the only numbers the stress is made from) */
SP_INLINE void target_stress(const double t[SP_EPS_N], double lam, double mu, double sig[9])
{
    static const int OFF[3][3] = {{-1, 3, 4}, {3, -1, 5}, {4, 5, -1}};
    double tr = t[0] + t[1] + t[2];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            sig[3 * i + j] = i == j ? 2 * mu * 0.5 * (t[i] + t[i]) + lam * tr
                                    : 2 * mu * 0.5 * t[OFF[i][j]] + 0;
}

/* f += node a's load w sig g_a */
SP_INLINE void add_node_load(double w, const double sig[9], const double *ga, double f[3])
{
    for (int i = 0; i < 3; i++)
        f[i] += w * (sig[3 * i] * ga[0] + sig[3 * i + 1] * ga[1] + sig[3 * i + 2] * ga[2]);
}

/* entry (i, k) of block (a, b) of the stiffness, w (lam g_a g_b^T + mu
 * g_b g_a^T + mu (g_a . g_b) I), dot = g_a . g_b; its products are formed
 * so that block (b, a) computed the same way is its transpose to the last
 * bit, diagonal blocks included */
SP_INLINE double stiffness_entry(double w, double lam, double mu, const double *ga,
                                 const double *gb, double dot, int i, int k)
{
    return w * (lam * (ga[i] * gb[k]) + mu * (ga[k] * gb[i]) + (i == k ? mu * dot : 0));
}

void sp_elastic_element(const sp_elem_eval *ev, double E, double nu, const double *eps,
                        double *Ke, double *fe)
{
    int nn = ev->nn, nd = 3 * nn;
    double lam, mu;
    lame(E, nu, &lam, &mu);
    memset(Ke, 0, (size_t)nd * nd * sizeof *Ke);
    memset(fe, 0, (size_t)nd * sizeof *fe);
    for (int q = 0; q < ev->nq; q++) {
        double w = ev->w[q], sig[9];
        const double(*dN)[3] = ev->dN[q];
        target_stress(&eps[SP_EPS_N * q], lam, mu, sig);
        for (int a = 0; a < nn; a++) {
            add_node_load(w, sig, dN[a], fe + 3 * a);
            /* K is symmetric: block (b, a) is the transpose of (a, b) */
            for (int b = a; b < nn; b++) {
                double dot = dN[a][0] * dN[b][0] + dN[a][1] * dN[b][1] + dN[a][2] * dN[b][2];
                for (int i = 0; i < 3; i++)
                    for (int k = 0; k < 3; k++) {
                        double v = stiffness_entry(w, lam, mu, dN[a], dN[b], dot, i, k);
                        Ke[(3 * a + i) * nd + 3 * b + k] += v;
                        if (b != a)
                            Ke[(3 * b + k) * nd + 3 * a + i] += v;
                    }
            }
        }
    }
}

static double d2(const double *a, const double *b)
{
    return (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
           (a[2] - b[2]) * (a[2] - b[2]);
}

/* Choose the six pinned dofs that remove the rigid modes. */
void sp_elastic_auto_pins(const sprout_mesh *m, unsigned char *pin)
{
    const double *x = m->x;
    double c[3] = {0, 0, 0};
    for (int i = 0; i < m->nv; i++)
        for (int k = 0; k < 3; k++)
            c[k] += x[3 * i + k] / m->nv;
    int a = 0, b = 0, cc = 0;
    double best = -1;
    for (int i = 0; i < m->nv; i++)
        if (d2(&x[3 * i], c) > best)
            best = d2(&x[3 * i], c), a = i;
    best = -1;
    for (int i = 0; i < m->nv; i++)
        if (d2(&x[3 * i], &x[3 * a]) > best)
            best = d2(&x[3 * i], &x[3 * a]), b = i;
    double d[3], dl = sqrt(best);
    for (int k = 0; k < 3; k++)
        d[k] = (x[3 * b + k] - x[3 * a + k]) / dl;
    best = -1;
    for (int i = 0; i < m->nv; i++) {
        double v[3], s = 0;
        for (int k = 0; k < 3; k++)
            v[k] = x[3 * i + k] - x[3 * a + k], s += v[k] * d[k];
        double r2 = 0;
        for (int k = 0; k < 3; k++)
            r2 += (v[k] - s * d[k]) * (v[k] - s * d[k]);
        if (r2 > best)
            best = r2, cc = i;
    }
    /* at b leave free the axis most aligned with ab; pin the other two */
    int kmax = 0;
    for (int k = 1; k < 3; k++)
        if (fabs(d[k]) > fabs(d[kmax]))
            kmax = k;
    for (int k = 0; k < 3; k++) {
        pin[3 * a + k] = 1;
        if (k != kmax)
            pin[3 * b + k] = 1;
    }
    /* at c pin the component of the remaining rotation (about ab) */
    double v[3], rot[3];
    for (int k = 0; k < 3; k++)
        v[k] = x[3 * cc + k] - x[3 * a + k];
    rot[0] = d[1] * v[2] - d[2] * v[1];
    rot[1] = d[2] * v[0] - d[0] * v[2];
    rot[2] = d[0] * v[1] - d[1] * v[0];
    int kc = 0;
    for (int k = 1; k < 3; k++)
        if (fabs(rot[k]) > fabs(rot[kc]))
            kc = k;
    pin[3 * cc + kc] = 1;
}

/* Do the user's fixed axes remove all six rigid modes? Cholesky of the
 * 6x6 Gram matrix of the rigid modes restricted to the fixed dofs. */
static int constraints_remove_rigid(const sprout_mesh *m)
{
    double G[36] = {0}, c[3] = {0, 0, 0};
    for (int i = 0; i < m->nv; i++)
        for (int k = 0; k < 3; k++)
            c[k] += m->x[3 * i + k] / m->nv;
    for (int i = 0; i < m->nv; i++)
        for (int k = 0; k < 3; k++) {
            if (!((m->fixed[i] >> k) & 1))
                continue;
            double r[3] = {m->x[3 * i] - c[0], m->x[3 * i + 1] - c[1], m->x[3 * i + 2] - c[2]};
            double row[6] = {0};
            row[k] = 1;
            /* component k of e_j x r */
            for (int j = 0; j < 3; j++) {
                double e[3] = {0, 0, 0}, cr[3];
                e[j] = 1;
                cr[0] = e[1] * r[2] - e[2] * r[1];
                cr[1] = e[2] * r[0] - e[0] * r[2];
                cr[2] = e[0] * r[1] - e[1] * r[0];
                row[3 + j] = cr[k];
            }
            for (int p = 0; p < 6; p++)
                for (int q = 0; q < 6; q++)
                    G[6 * p + q] += row[p] * row[q];
        }
    double dmax = 0;
    for (int p = 0; p < 6; p++)
        dmax = G[7 * p] > dmax ? G[7 * p] : dmax;
    for (int j = 0; j < 6; j++) {
        double s = G[7 * j];
        for (int k = 0; k < j; k++)
            s -= G[6 * j + k] * G[6 * j + k];
        if (!(s > 1e-10 * dmax))
            return 0;
        s = sqrt(s);
        G[7 * j] = s;
        for (int i = j + 1; i < 6; i++) {
            double t = G[6 * i + j];
            for (int k = 0; k < j; k++)
                t -= G[6 * i + k] * G[6 * j + k];
            G[6 * i + j] = t / s;
        }
    }
    return 1;
}

typedef struct rigid_args {
    const sprout_mesh *m;
    const sp_geom *geom;
    const double *u;
} rigid_args;

/* The sums of sp_rigid_mean over elements [lo, hi) (sp_par_sum): volume,
 * volume x mean u, volume x mean x, volume x vorticity. */
static void rigid_sums(void *ud, int lo, int hi, double s[10])
{
    const rigid_args *r = ud;
    const sprout_mesh *m = r->m;
    for (int k = 0; k < 10; k++)
        s[k] = 0;
    for (int e = lo; e < hi; e++) {
        double H[9], ve = sp_element_volume(m, e);
        const int *ce = &m->conn[m->type * e];
        sp_elastic_gradient(m, r->geom, e, r->u, H);
        sp_elem_eval ev;
        if (sp_element_nqp(m->type) == 1) {
            /* P1: the volume mean of u and x over a tet is the vertex mean */
            for (int a = 0; a < m->type; a++)
                for (int k = 0; k < 3; k++) {
                    s[1 + k] += ve * r->u[3 * ce[a] + k] / m->type;
                    s[4 + k] += ve * m->x[3 * ce[a] + k] / m->type;
                }
        } else if (!sp_element_eval(m, m->x, e, &ev)) {
            /* a warped prism's volume is not spread evenly over its nodes */
            for (int q = 0; q < ev.nq; q++)
                for (int a = 0; a < ev.nn; a++)
                    for (int k = 0; k < 3; k++) {
                        s[1 + k] += ev.w[q] * ev.N[q][a] * r->u[3 * ce[a] + k];
                        s[4 + k] += ev.w[q] * ev.N[q][a] * m->x[3 * ce[a] + k];
                    }
        }
        s[7] += ve * 0.5 * (H[7] - H[5]);
        s[8] += ve * 0.5 * (H[2] - H[6]);
        s[9] += ve * 0.5 * (H[3] - H[1]);
        s[0] += ve;
    }
}

void sp_rigid_mean(const sprout_mesh *m, const sp_geom *geom, const double *u, double t[3],
                   double w[3], double c[3])
{
    rigid_args r = {m, geom, u};
    double S[10];
    sp_par_sum(m->ne, 10, rigid_sums, &r, S);
    for (int k = 0; k < 3; k++) {
        t[k] = S[1 + k] / S[0];
        c[k] = S[4 + k] / S[0];
        w[k] = S[7 + k] / S[0];
    }
}

void sp_elastic_gradient_at(const sprout_mesh *m, const sp_geom *geom, int e, int q,
                            const double *u, double H[9])
{
    sp_elem_eval ev;
    memset(H, 0, 9 * sizeof *H);
    if (sp_geom_eval(geom, m, e, &ev) || q >= ev.nq)
        return;
    const int *c = &m->conn[m->type * e];
    for (int a = 0; a < ev.nn; a++)
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                H[3 * i + j] += u[3 * c[a] + i] * ev.dN[q][a][j];
}

void sp_elastic_gradient(const sprout_mesh *m, const sp_geom *geom, int e, const double *u,
                         double H[9])
{
    sp_elem_eval ev;
    memset(H, 0, 9 * sizeof *H);
    if (sp_geom_eval(geom, m, e, &ev))
        return;
    const int *c = &m->conn[m->type * e];
    double W = 0;
    for (int q = 0; q < ev.nq; q++)
        W += ev.w[q];
    for (int q = 0; q < ev.nq; q++)
        for (int a = 0; a < ev.nn; a++)
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++)
                    H[3 * i + j] += ev.w[q] / W * u[3 * c[a] + i] * ev.dN[q][a][j];
}

/* u = U a with U the stored increments and a solving (U^T K U) a = U^T f:
 * the minimiser of the energy over their span. Columns that are nearly
 * dependent are dropped (pivoted Cholesky on the small Gram matrix). */
/* the Gram matrix of the increments h_i in the energy inner product,
 * G_ij = h_j . (A h_i) for i <= j, and r_i = h_i . f, in one pass */
typedef struct gram_args {
    int k;
    const double *const *h, *const *ah, *f;
} gram_args;

static void gram_chunk(void *ud, int lo, int hi, double *out)
{
    const gram_args *g = ud;
    int w = 0;
    for (int i = 0; i < g->k; i++) {
        for (int j = i; j < g->k; j++) {
            double s = 0;
            for (int d = lo; d < hi; d++)
                s += g->h[j][d] * g->ah[i][d];
            out[w++] = s;
        }
        double s = 0;
        for (int d = lo; d < hi; d++)
            s += g->h[i][d] * g->f[d];
        out[w++] = s;
    }
}

_Static_assert(SP_NHIST <= SP_SPMV_MULTI, "one pass over the matrix for every increment");
_Static_assert(SP_NHIST * (SP_NHIST + 3) / 2 <= SP_PAR_MAX_WIDTH, "one pass for the Gram matrix");
static void galerkin_guess(const sp_pattern *pat, const double *vals, const double *f,
                           sp_solver *sv, int n, double *u)
{
    int k = sv->n_prev == n ? sv->nhist : 0;
    double G[SP_NHIST * SP_NHIST], r[SP_NHIST], a[SP_NHIST];
    memset(u, 0, (size_t)n * sizeof *u);
    if (k == 0)
        return;
    /* the k products in one pass over the matrix, then every inner
     * product in one pass over the vectors */
    /* a large system's products only while the guess is made (not held
     * beside the assembly that comes before it), as many as there are
     * increments; a small one's kept, for all SP_NHIST */
    int large = n > SP_KEEP_VECTORS_ROWS;
    if (!sv->aw && !(sv->aw = sp_malloc((size_t)(large ? k : SP_NHIST) * n * sizeof *sv->aw)))
        return;
    double *wk[SP_NHIST];
    for (int i = 0; i < k; i++)
        wk[i] = sv->aw + (size_t)i * n;
    sp_pattern_spmv_multi(pat, vals, k, (const double *const *)sv->hist, wk);
    gram_args ga = {k, (const double *const *)sv->hist, (const double *const *)wk, f};
    double sums[SP_PAR_MAX_WIDTH];
    sp_par_sum(n, k * (k + 3) / 2, gram_chunk, &ga, sums);
    for (int i = 0, w = 0; i < k; i++) {
        for (int j = i; j < k; j++, w++)
            G[i * k + j] = G[j * k + i] = sums[w];
        r[i] = sums[w++];
    }
    /* the combination's coefficients (solver.c) */
    int keep = sp_guess_coefficients(G, r, k, a);
    sp_guess_combine(a, keep, (const double *const *)sv->hist, 0, (size_t)n, u);
    if (large) {
        free(sv->aw);
        sv->aw = NULL;
    }
}

static void remember(sp_solver *sv, const double *u, int n)
{
    if (sv->n_prev != n) {
        sv->nhist = 0;
        free(sv->aw); /* sized for the old n */
        sv->aw = NULL;
    }
    double *last = sv->hist[SP_NHIST - 1];
    if (sv->nhist < SP_NHIST || !last) {
        free(last);
        last = sp_malloc((size_t)n * sizeof *last);
        if (!last) {
            sv->hist[SP_NHIST - 1] = NULL;
            sv->nhist = sv->nhist < SP_NHIST - 1 ? sv->nhist : SP_NHIST - 1;
            return;
        }
    }
    memmove(&sv->hist[1], &sv->hist[0], (SP_NHIST - 1) * sizeof sv->hist[0]);
    sv->hist[0] = last;
    memcpy(last, u, (size_t)n * sizeof *u);
    sv->nhist = sv->nhist < SP_NHIST ? sv->nhist + 1 : SP_NHIST;
    sv->n_prev = n;
}

typedef struct assembly {
    const sprout_mesh *m;
    const sp_pattern *pat;
    const sp_geom *geom;
    double *vals, *f;
    const unsigned char *pin;
    const double *eps;           /* packed target strains, or NULL: from gs */
    const sp_growth_src *gs;     /* each element's target strains as it is assembled */
    double E0, nu;
    int nq;
    int split, e0, e1; /* assemble only the elements [e0, e1) (this MPI rank's) */
    int values_only;   /* the matrix alone (f NULL, eps NULL): remake_values */
} assembly;

/* A linear tet none of whose dofs is pinned, added straight into the
 * matrix: sp_elastic_element's blocks and loads (the same bits: "0 +"
 * stands for the cleared buffer they would be added to first), without
 * the 12 x 12 buffer to clear, fill and read back. */
static void add_free_tet(const assembly *as, int e, const sp_elem_eval *ev, double E,
                         const double *t, double *fe)
{
    double lam, mu, sig[9], w = ev->w[0];
    lame(E, as->nu, &lam, &mu);
    target_stress(t, lam, mu, sig);
    const double(*dN)[3] = ev->dN[0];
    int offs[16];
    sp_pattern_offsets(as->pat, e, offs);
    const int *c = &as->m->conn[4 * (size_t)e];
    size_t row[4];
    for (int a = 0; a < 4; a++)
        row[a] = (size_t)as->pat->rp[c[a]];
    /* symmetric storage keeps one of blocks (a, b) and (b, a): the one on
     * or above the diagonal */
    for (int a = 0; a < 4; a++) {
        fe[3 * a] = fe[3 * a + 1] = fe[3 * a + 2] = 0;
        add_node_load(w, sig, dN[a], fe + 3 * a);
        for (int b = a; b < 4; b++) {
            double dot = dN[a][0] * dN[b][0] + dN[a][1] * dN[b][1] + dN[a][2] * dN[b][2];
            double *ab = as->vals + 9 * sp_pattern_slot(as->pat, (int)(row[a] + offs[4 * a + b]));
            double *ba = as->vals + 9 * sp_pattern_slot(as->pat, (int)(row[b] + offs[4 * b + a]));
            int t = sp_pattern_transposed(as->pat, c[a], c[b]);
            int to_ab = !t, to_ba = b != a && (!as->pat->slot || t);
            for (int i = 0; i < 3; i++)
                for (int k = 0; k < 3; k++) {
                    double v = 0 + stiffness_entry(w, lam, mu, dN[a], dN[b], dot, i, k);
                    if (to_ab)
                        ab[3 * i + k] += v;
                    if (to_ba)
                        ba[3 * k + i] += v;
                }
        }
    }
}

#define SP_ASSEMBLY_AHEAD 4

/* element e into K and f (sp_pattern_foreach: rows of its own vertices) */
static int assemble_element(void *ud, int e)
{
    const assembly *as = ud;
    const sprout_mesh *m = as->m;
    sp_elem_eval ev;
    double Ke[18 * 18], fe[18];
    if (as->split && (e < as->e0 || e >= as->e1))
        return 0; /* another rank's */
    /* the blocks of an element a few ahead (the next of the chunk, mostly) */
    if (e + SP_ASSEMBLY_AHEAD < m->ne) {
        const int *ca = &m->conn[m->type * (e + SP_ASSEMBLY_AHEAD)];
        sp_pattern_prefetch(as->pat, e + SP_ASSEMBLY_AHEAD, ca, as->vals);
        if (as->f)
            for (int a = 0; a < m->type; a++)
                __builtin_prefetch(&as->f[3 * ca[a]], 1);
    }
    if (sp_geom_eval(as->geom, m, e, &ev))
        return 1;
    double E = m->young && !isnan(m->young[e]) ? m->young[e] : as->E0;
    const int *c = &m->conn[m->type * e];
    int pinned = 0;
    for (int a = 0; a < ev.nn; a++)
        pinned |= as->pin[3 * c[a]] | as->pin[3 * c[a] + 1] | as->pin[3 * c[a] + 2];
    static const double zero[SP_EPS_N * SP_MAXQ];
    double own[SP_EPS_N * SP_MAXQ];
    const double *eps = zero; /* values only: the matrix does not depend on it */
    if (!as->values_only) {
        if (as->eps)
            eps = &as->eps[SP_EPS_N * (size_t)as->nq * e];
        else if (sp_growth_element(as->gs, e, own))
            return 0; /* growth too large: the solve reports it (its flag) */
        else
            eps = own;
    }
    if (m->type == SPROUT_T4 && as->nq == 1 && !pinned) {
        add_free_tet(as, e, &ev, E, eps, fe);
    } else {
        sp_elastic_element(&ev, E, as->nu, eps, Ke, fe);
        sp_pattern_add(as->pat, e, c, Ke, as->vals, as->pin);
    }
    if (as->values_only)
        return 0;
    for (int a = 0; a < ev.nn; a++)
        for (int i = 0; i < 3; i++)
            if (!as->pin[3 * c[a] + i])
                as->f[3 * c[a] + i] += fe[3 * a + i];
    return 0;
}

/* meshes up to this many elements have their target strains made whole
 * before the assembly (48 MiB of tetrahedra) */
#define SP_EPS_ARRAY_ELEMENTS (1 << 20)

/* The matrix alone into vals, from zero (the target strains and the load
 * play no part in it): the elements, moduli and pins of as, and identity
 * rows for the pinned dofs. Returns the lowest degenerate element, or -1. */
static int assemble_values(const assembly *proto, double *vals)
{
    assembly as = *proto;
    const sp_pattern *pat = as.pat;
    size_t nval = sp_pattern_nvalues(pat);
    SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) if (nval >= SP_PAR_MIN))
    for (size_t i = 0; i < nval; i++)
        vals[i] = 0;
    as.vals = vals, as.f = NULL, as.eps = NULL, as.gs = NULL, as.values_only = 1;
    int bad = sp_pattern_foreach(pat, assemble_element, &as);
    if (bad >= 0)
        return bad;
    for (int d = 0; d < pat->n; d++)
        if (as.pin[d])
            *sp_pattern_diag(pat, vals, d) = 1.0;
    return -1;
}

/* The matrix again, for an AMG setup that freed it (sp_solve_opts.remake):
 * the same elements, moduli and pins, so the same numbers */
static int remake_values(void *ud, double *vals)
{
    assembly as = *(const assembly *)ud;
    as.geom = NULL; /* the step's cache may be gone: evaluated */
    return assemble_values(&as, vals) >= 0 ? -1 : 0;
}

int sp_elastic_solve(sprout_ctx *ctx, sprout_mesh *m, sp_linsys *ls, const sp_geom *geom,
                     const sp_growth_src *gs, double *u, sp_elastic_result *res)
{
    int rc = SPROUT_OK, n = 3 * m->nv, nq = sp_element_nqp(m->type);
    double t0 = sp_now();
    unsigned char *pin = sp_calloc((size_t)n, 1);
    double *f = sp_calloc((size_t)n, sizeof *f), *eps = NULL;
    memset(res, 0, sizeof *res);
    res->too_large = -1;
    if (!pin || !f) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory in the elastic solve");
        goto done;
    }
    /* no target strain anywhere (e.g. a set-up phase): u = 0, no solve */
    if (!sp_growth_any(gs)) {
        memset(gs->flags, 0, (size_t)m->ne); /* no polarity asked for */
        memset(u, 0, (size_t)n * sizeof *u);
        goto done;
    }
    int user = m->fixed && m->nfixed > 0;
    if (user) {
        if (!constraints_remove_rigid(m)) {
            rc = sp_error(ctx, SPROUT_EINVAL,
                          "the fixed vertex axes (%d dofs) leave a rigid motion free: fix more "
                          "axes, or none to let sprout remove rigid motions itself",
                          m->nfixed);
            goto done;
        }
        for (int i = 0; i < m->nv; i++)
            for (int k = 0; k < 3; k++)
                pin[3 * i + k] = (m->fixed[i] >> k) & 1;
    } else {
        sp_solver *sv = ctx->solver;
        if (sv->key_serial != m->serial || sv->key_topo != m->topo_version) {
            /* the pins are chosen once per topology, so that the matrix a
             * stale factor approximates keeps its constraints */
            sp_elastic_auto_pins(m, pin);
            int k = 0;
            for (int d = 0; d < n && k < 6; d++)
                if (pin[d])
                    sv->pins[k++] = d;
            sv->key_serial = m->serial;
            sv->key_topo = m->topo_version;
            sv->nhist = 0;
        } else {
            for (int k = 0; k < 6; k++)
                pin[sv->pins[k]] = 1;
        }
    }
    /* solver=petsc on more than one rank: each rank assembles its own
     * elements (lib/solver_petsc.c), after checking that the ranks'
     * replicas agree on what the matrix is made from */
    int v0 = 0, v1 = m->nv, e0 = 0, e1 = m->ne, split = 0;
    res->assembled = m->ne;
    if (SP_OPT(ctx, SP_OPT_SOLVER) == SP_SOLVER_PETSC) {
        int nranks = sp_petsc_share(ctx, m->nv, m->ne, &v0, &v1, &e0, &e1);
        if (nranks < 0) {
            rc = SPROUT_ESOLVE;
            goto done;
        }
        split = nranks > 1;
    }
    /* the target strains: a small mesh's made whole first, in a parallel
     * pass (cheaper than in the assembly's coloured sweep), as are they
     * when the MPI ranks are to compare them; a large one's made element
     * by element as it is assembled, so that their array (48 bytes per
     * tetrahedron) is not held beside the elastic system */
    if (split || m->ne <= SP_EPS_ARRAY_ELEMENTS) {
        if (!(eps = sp_malloc(((size_t)SP_EPS_N * nq * m->ne + 1) * sizeof *eps))) {
            rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory in the elastic solve");
            goto done;
        }
        int big = sp_growth_step(gs, eps);
        if (big < m->ne) {
            res->too_large = big;
            rc = SPROUT_ESTEP;
            goto done;
        }
    }
    if (split) {
        const double *arr[3] = {m->x, eps, m->young};
        size_t len[3] = {(size_t)3 * m->nv, (size_t)SP_EPS_N * nq * m->ne, (size_t)m->ne};
        if ((rc = sp_petsc_check_replicas(ctx, "elastic", n, 3, arr, len)))
            goto done;
        res->assembled = e1 - e0;
    }
    if ((rc = sp_linsys_setup(ctx, ls, m, 3, &res->symbolic)))
        goto done;
    double *vals = sp_linsys_values(ls);
    const sp_pattern *pat = sp_linsys_pattern(ls);
    assembly as = {m, pat, geom, vals, f, pin, eps, gs, SP_OPT(ctx, SP_OPT_YOUNG),
                   SP_OPT(ctx, SP_OPT_POISSON), nq, split, e0, e1, 0};
    int fused = !eps, bad = sp_pattern_foreach(pat, assemble_element, &as);
    free(eps);
    eps = NULL;
    if (fused) /* the lowest element whose growth is too large, if any */
        for (int e = 0; e < m->ne && res->too_large < 0; e++)
            if (gs->flags[e] & SP_GROWTH_TOO_LARGE)
                res->too_large = e;
    if (res->too_large >= 0) {
        rc = SPROUT_ESTEP;
        goto done;
    }
    if (split) { /* every rank stops at the same element, or none does */
        bad = sp_petsc_min(bad < 0 ? INT_MAX : bad);
        bad = bad == INT_MAX ? -1 : bad;
    }
    if (bad >= 0) {
        rc = sp_error(ctx, SPROUT_EINVAL, "element %d is inverted or degenerate (volume %g)", bad,
                      sp_element_volume(m, bad));
        goto done;
    }
    /* pinned dofs: identity rows (set by the rank owning the row when the
     * ranks' shares are summed), zero right-hand side */
    for (int d = 0; d < n; d++)
        if (pin[d] && (!split || (d / 3 >= v0 && d / 3 < v1)))
            *sp_pattern_diag(pat, vals, d) = 1.0;
    if (split && (rc = sp_petsc_sum(ctx, f, n)))
        goto done;
    double t1 = sp_now();
    res->t_assembly = t1 - t0;
    /* initial guess: the energy-optimal combination of the last few steps'
     * increments (steps change slowly, so this removes most of the error
     * before conjugate gradients start) */
    sp_solver *sv = ctx->solver;
    if (user)
        sv->nhist = 0;
    if (!split)
        galerkin_guess(pat, vals, f, sv, n, u);
    else /* this rank holds a share of the matrix only: the PETSc backend
          * makes the same guess from the distributed matrix */
        memset(u, 0, (size_t)n * sizeof *u);
    for (int d = 0; d < n; d++)
        if (pin[d])
            u[d] = 0;
    sp_solve_info si;
    int stale = SP_OPT(ctx, SP_OPT_SOLVER) == SP_SOLVER_STALE;
    sp_solve_opts so = {SP_OPT(ctx, SP_OPT_TOLERANCE), stale, (int)SP_OPT(ctx, SP_OPT_REFACTOR_ITERATIONS),
                        (int)SP_OPT(ctx, SP_OPT_AMG_REFRESH_ITERATIONS), sp_use_amg(ctx, m), m->x,
                        pin, m->young, m->young ? (size_t)m->ne : 0, {as.E0, as.nu},
                        split ? m->conn : NULL, m->type, e0, e1, (const double *const *)sv->hist,
                        split && !user && sv->n_prev == n ? sv->nhist : 0,
                        split ? NULL : remake_values, &as};
    if ((rc = sp_linsys_solve(ctx, ls, f, u, &so, &si)))
        goto done;
    res->relres = si.relres;
    res->iterations = si.iterations;
    res->factorized = si.factorized;
    res->symbolic |= si.analysed;
    res->t_factor = si.t_factor;
    double t2 = sp_now();
    if (!user)
        remember(sv, u, n);
    if (!user) {
        double t[3], w[3], c[3];
        sp_rigid_mean(m, geom, u, t, w, c);
        for (int i = 0; i < m->nv; i++) {
            double r[3] = {m->x[3 * i] - c[0], m->x[3 * i + 1] - c[1], m->x[3 * i + 2] - c[2]};
            u[3 * i] -= t[0] + w[1] * r[2] - w[2] * r[1];
            u[3 * i + 1] -= t[1] + w[2] * r[0] - w[0] * r[2];
            u[3 * i + 2] -= t[2] + w[0] * r[1] - w[1] * r[0];
        }
    }
    res->t_solve = sp_now() - t1 - res->t_factor;
    (void)t2;
done:
    free(pin);
    free(f);
    free(eps);
    return rc;
}

int sp_elastic_restore_pc(sprout_ctx *ctx, const sprout_mesh *m, sp_linsys *ls,
                          const sp_pc_inputs *in, int use_amg, int refactor_next)
{
    int n = 3 * m->nv, nq = sp_element_nqp(m->type), rebuilt, oom, rc;
    if (in->nv != m->nv || in->n != n || !in->coords || !in->pinned ||
        (in->extra && in->nextra != (size_t)m->ne))
        return sp_error(ctx, SPROUT_EINVAL,
                        "the saved elastic preconditioner does not fit the mesh (%d vertices)",
                        m->nv);
    /* the mesh as it was when the preconditioner was built: its positions
     * and moduli then (the connectivity has not changed since) */
    sprout_mesh view = *m;
    view.x = in->coords;
    view.young = in->extra;
    sp_geom geom = {0};
    sp_geom_update(&view, &geom, &oom);
    if ((rc = sp_linsys_setup(ctx, ls, m, 3, &rebuilt)))
        goto done;
    const sp_pattern *pat = sp_linsys_pattern(ls);
    assembly as = {&view, pat,  &geom, NULL, NULL, in->pinned, NULL, NULL,
                   in->param[0], in->param[1], nq, 0, 0, 0, 1};
    int bad = assemble_values(&as, sp_linsys_values(ls));
    if (bad >= 0) {
        rc = sp_error(ctx, SPROUT_EINVAL, "the saved elastic preconditioner: element %d is "
                                          "degenerate in its positions", bad);
        goto done;
    }
    rc = sp_linsys_pc_restore(ctx, ls, in, use_amg, refactor_next);
done:
    sp_geom_free(&geom);
    return rc;
}

/*
 * element.c: element formulations. T4: linear tetrahedron, one quadrature
 * point, constant gradients (K_e = V B^T C B). P6: the 6-node wedge with
 * N_a = lambda_a (1 - z)/2 (bottom a = 0..2) and lambda_a (1 + z)/2 (top
 * a = 3..5) over the reference triangle (lambda = 1 - s - t, s, t) times
 * z in [-1, 1], integrated by the 3-point interior triangle rule times
 * 2-point Gauss (z = -+1/sqrt 3): exact for the mass and stiffness of an
 * unwarped prism. A P6 element is positively oriented when (x1 - x0) x
 * (x2 - x0) points from the bottom triangle towards the top one.
 */
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "element.h"
#include "memory.h"
#include "parallel.h"

int sp_element_nnodes(int type) { return type == SPROUT_P6 ? 6 : 4; }
int sp_element_nqp(int type) { return type == SPROUT_P6 ? 6 : 1; }

/* Gradients of the four barycentric shape functions of tet (a,b,c,d) and
 * its signed volume. */
static double tet_gradients(const double *X[4], double dN[4][3])
{
    double J[3][3];
    for (int i = 0; i < 3; i++) {
        J[i][0] = X[1][i] - X[0][i];
        J[i][1] = X[2][i] - X[0][i];
        J[i][2] = X[3][i] - X[0][i];
    }
    double det = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) -
                 J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
                 J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
    if (det == 0)
        return 0;
    /* rows of J^-1 are the gradients of N1, N2, N3 */
    double inv[3][3];
    inv[0][0] = (J[1][1] * J[2][2] - J[1][2] * J[2][1]) / det;
    inv[0][1] = (J[0][2] * J[2][1] - J[0][1] * J[2][2]) / det;
    inv[0][2] = (J[0][1] * J[1][2] - J[0][2] * J[1][1]) / det;
    inv[1][0] = (J[1][2] * J[2][0] - J[1][0] * J[2][2]) / det;
    inv[1][1] = (J[0][0] * J[2][2] - J[0][2] * J[2][0]) / det;
    inv[1][2] = (J[0][2] * J[1][0] - J[0][0] * J[1][2]) / det;
    inv[2][0] = (J[1][0] * J[2][1] - J[1][1] * J[2][0]) / det;
    inv[2][1] = (J[0][1] * J[2][0] - J[0][0] * J[2][1]) / det;
    inv[2][2] = (J[0][0] * J[1][1] - J[0][1] * J[1][0]) / det;
    for (int k = 0; k < 3; k++) {
        dN[k + 1][0] = inv[k][0];
        dN[k + 1][1] = inv[k][1];
        dN[k + 1][2] = inv[k][2];
        dN[0][k] = -(inv[0][k] + inv[1][k] + inv[2][k]);
    }
    return det / 6.0;
}

/* The prism's shape functions at reference point (s, t, z): values N,
 * gradients dN in x, and det of the Jacobian (returned; 0 if singular,
 * then dN is not set). */
static double prism_point(const double *X[6], double s, double t, double z, double N[6],
                          double dN[6][3])
{
    double l[3] = {1 - s - t, s, t};
    double dl[3][2] = {{-1, -1}, {1, 0}, {0, 1}};
    double D[6][3]; /* d N_a / d(s, t, z) */
    for (int a = 0; a < 3; a++) {
        double lo = 0.5 * (1 - z), hi = 0.5 * (1 + z);
        N[a] = l[a] * lo;
        N[a + 3] = l[a] * hi;
        D[a][0] = dl[a][0] * lo, D[a][1] = dl[a][1] * lo, D[a][2] = -0.5 * l[a];
        D[a + 3][0] = dl[a][0] * hi, D[a + 3][1] = dl[a][1] * hi, D[a + 3][2] = 0.5 * l[a];
    }
    double J[3][3] = {{0}}; /* J[i][j] = d x_i / d r_j */
    for (int a = 0; a < 6; a++)
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                J[i][j] += X[a][i] * D[a][j];
    double c00 = J[1][1] * J[2][2] - J[1][2] * J[2][1];
    double c01 = J[1][2] * J[2][0] - J[1][0] * J[2][2];
    double c02 = J[1][0] * J[2][1] - J[1][1] * J[2][0];
    double det = J[0][0] * c00 + J[0][1] * c01 + J[0][2] * c02;
    if (det == 0 || !isfinite(det))
        return det == 0 ? 0 : det;
    double inv[3][3]; /* inv[j][i] = d r_j / d x_i */
    inv[0][0] = c00 / det;
    inv[0][1] = (J[0][2] * J[2][1] - J[0][1] * J[2][2]) / det;
    inv[0][2] = (J[0][1] * J[1][2] - J[0][2] * J[1][1]) / det;
    inv[1][0] = c01 / det;
    inv[1][1] = (J[0][0] * J[2][2] - J[0][2] * J[2][0]) / det;
    inv[1][2] = (J[0][2] * J[1][0] - J[0][0] * J[1][2]) / det;
    inv[2][0] = c02 / det;
    inv[2][1] = (J[0][1] * J[2][0] - J[0][0] * J[2][1]) / det;
    inv[2][2] = (J[0][0] * J[1][1] - J[0][1] * J[1][0]) / det;
    for (int a = 0; a < 6; a++)
        for (int i = 0; i < 3; i++)
            dN[a][i] = D[a][0] * inv[0][i] + D[a][1] * inv[1][i] + D[a][2] * inv[2][i];
    return det;
}

/* the 6 quadrature points (s, t, z); each carries weight 1/6 of the
 * reference prism's volume 1 */
static const double P6_QS[3][2] = {{1.0 / 6, 1.0 / 6}, {2.0 / 3, 1.0 / 6}, {1.0 / 6, 2.0 / 3}};
#define P6_QZ 0.57735026918962576451
/* the nodes, where the Jacobian is checked too */
static const double P6_NODE[6][3] = {{0, 0, -1}, {1, 0, -1}, {0, 1, -1},
                                     {0, 0, 1},  {1, 0, 1},  {0, 1, 1}};

static void prism_coords(const double *x, const int *c, const double *X[6])
{
    for (int a = 0; a < 6; a++)
        X[a] = &x[3 * c[a]];
}

static int prism_eval(const double *X[6], sp_elem_eval *ev)
{
    ev->nn = 6;
    ev->nq = 6;
    int ok = 1;
    for (int q = 0; q < 6; q++) {
        double det = prism_point(X, P6_QS[q % 3][0], P6_QS[q % 3][1], q < 3 ? -P6_QZ : P6_QZ,
                                 ev->N[q], ev->dN[q]);
        ev->w[q] = det / 6.0;
        ok &= det > 0;
    }
    return ok ? 0 : -1;
}

/* volume, or the least determinant at a node or point when one is <= 0 */
static double prism_volume(const double *X[6])
{
    double N[6], dN[6][3], V = 0, worst = INFINITY;
    for (int q = 0; q < 6; q++) {
        double det = prism_point(X, P6_QS[q % 3][0], P6_QS[q % 3][1], q < 3 ? -P6_QZ : P6_QZ,
                                 N, dN);
        V += det / 6.0;
        worst = det < worst || isnan(det) ? det : worst;
    }
    for (int k = 0; k < 6; k++) {
        double det = prism_point(X, P6_NODE[k][0], P6_NODE[k][1], P6_NODE[k][2], N, dN);
        worst = det < worst || isnan(det) ? det : worst;
    }
    return worst > 0 ? V : worst;
}

double sp_element_volume_of(int type, const double *x, const int *c)
{
    if (type == SPROUT_P6) {
        const double *X[6];
        prism_coords(x, c, X);
        return prism_volume(X);
    }
    return sp_tet_volume(&x[3 * c[0]], &x[3 * c[1]], &x[3 * c[2]], &x[3 * c[3]]);
}

int sp_element_eval(const sprout_mesh *m, const double *x, int e, sp_elem_eval *ev)
{
    if (m->type == SPROUT_P6) {
        const double *X[6];
        prism_coords(x, &m->conn[6 * e], X);
        return prism_eval(X, ev);
    }
    const int *c = &m->conn[4 * e];
    const double *X[4] = {&x[3 * c[0]], &x[3 * c[1]], &x[3 * c[2]], &x[3 * c[3]]};
    ev->nn = 4;
    ev->nq = 1;
    double V = tet_gradients(X, ev->dN[0]);
    ev->w[0] = V;
    return V > 0 ? 0 : -1;
}

int sp_geom_update(const sprout_mesh *m, sp_geom *g, int *oom)
{
    *oom = 0;
    g->ne = 0;
    if (m->type != SPROUT_T4)
        return -1;
    size_t need = (size_t)SP_GEOM_T4 * m->ne;
    if (need > g->cap) {
        double *ng = sp_realloc(g->g, need * sizeof *ng);
        if (!ng) {
            *oom = 1;
            return -1;
        }
        g->g = ng;
        g->cap = need;
    }
    int bad = m->ne;
    double *G = g->g;
    SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) reduction(min : bad) if (m->ne >= SP_PAR_MIN))
    for (int e = 0; e < m->ne; e++) {
        const int *c = &m->conn[4 * e];
        const double *X[4] = {&m->x[3 * c[0]], &m->x[3 * c[1]], &m->x[3 * c[2]], &m->x[3 * c[3]]};
        double dN[SP_MAXN][3];
        double V = tet_gradients(X, dN);
        double *ge = G + (size_t)SP_GEOM_T4 * e;
        /* the first gradient is minus the sum of the other three (to the
         * bit, as tet_gradients makes it), so it is not stored */
        ge[0] = V;
        for (int a = 1; a < 4; a++)
            for (int k = 0; k < 3; k++)
                ge[3 * a + k - 2] = dN[a][k];
        if (!(V > 0))
            bad = e < bad ? e : bad;
    }
    g->ne = m->ne;
    return bad < m->ne ? bad : -1;
}

void sp_geom_free(sp_geom *g)
{
    free(g->g);
    memset(g, 0, sizeof *g);
}

int sp_geom_eval(const sp_geom *g, const sprout_mesh *m, int e, sp_elem_eval *ev)
{
    if (!g || g->ne != m->ne || m->type != SPROUT_T4)
        return sp_element_eval(m, m->x, e, ev);
    const double *ge = g->g + (size_t)SP_GEOM_T4 * e;
    ev->nn = 4;
    ev->nq = 1;
    ev->w[0] = ge[0];
    for (int a = 1; a < 4; a++)
        for (int k = 0; k < 3; k++)
            ev->dN[0][a][k] = ge[3 * a + k - 2];
    for (int k = 0; k < 3; k++)
        ev->dN[0][0][k] = -(ge[1 + k] + ge[4 + k] + ge[7 + k]);
    return ge[0] > 0 ? 0 : -1;
}

double sp_element_volume(const sprout_mesh *m, int e)
{
    return sp_element_volume_of(m->type, m->x, &m->conn[(size_t)m->type * e]);
}

/* P6: the least scaled Jacobian over the six corners (the determinant of
 * the three edges leaving the corner over the product of their lengths),
 * times 2/sqrt 3 so that a right prism on an equilateral triangle scores
 * 1; it is at most 1, and <= 0 for a corner turned inside out. */
double sp_element_quality(const sprout_mesh *m, int e)
{
    if (m->type != SPROUT_P6)
        return NAN;
    const int *c = &m->conn[6 * e];
    /* corner k: its two triangle neighbours (in the turn that makes the
     * determinant positive) and its partner across the thickness */
    static const int NB[6][3] = {{1, 2, 3}, {2, 0, 4}, {0, 1, 5},
                                 {5, 4, 0}, {3, 5, 1}, {4, 3, 2}};
    double q = INFINITY;
    for (int k = 0; k < 6; k++) {
        const double *o = &m->x[3 * c[k]];
        double v[3][3], l = 1;
        for (int j = 0; j < 3; j++) {
            double s = 0;
            for (int i = 0; i < 3; i++) {
                v[j][i] = m->x[3 * c[NB[k][j]] + i] - o[i];
                s += v[j][i] * v[j][i];
            }
            l *= sqrt(s);
        }
        double det = v[0][0] * (v[1][1] * v[2][2] - v[1][2] * v[2][1]) -
                     v[0][1] * (v[1][0] * v[2][2] - v[1][2] * v[2][0]) +
                     v[0][2] * (v[1][0] * v[2][1] - v[1][1] * v[2][0]);
        double sj = l > 0 ? det / l * (2.0 / sqrt(3.0)) : 0;
        q = sj < q ? sj : q;
    }
    return q;
}

void sp_element_gradient(const sprout_mesh *m, int e, const double *f, double g[3])
{
    sp_elem_eval ev;
    g[0] = g[1] = g[2] = 0;
    if (m->type == SPROUT_P6) {
        /* at the centroid (s = t = 1/3, z = 0) */
        const double *X[6];
        double N[6], dN[6][3];
        const int *c = &m->conn[6 * e];
        prism_coords(m->x, c, X);
        if (!(prism_point(X, 1.0 / 3, 1.0 / 3, 0, N, dN) > 0))
            return;
        for (int a = 0; a < 6; a++)
            for (int i = 0; i < 3; i++)
                g[i] += f[c[a]] * dN[a][i];
        return;
    }
    if (sp_element_eval(m, m->x, e, &ev))
        return;
    const int *c = &m->conn[m->type * e];
    for (int a = 0; a < ev.nn; a++)
        for (int i = 0; i < 3; i++)
            g[i] += f[c[a]] * ev.dN[0][a][i];
}

double sp_element_size(const sprout_mesh *m, int e)
{
    return cbrt(fabs(sp_element_volume(m, e)));
}

const int SP_P6_FACE[5][4] = {{0, 2, 1, -1}, {3, 4, 5, -1}, {0, 1, 4, 3}, {1, 2, 5, 4},
                               {2, 0, 3, 5}};

void sp_p6_face_key(const int *c, int k, sp_p6_face *f)
{
    int n = SP_P6_FACE[k][3] < 0 ? 3 : 4, v[4], lo = 0;
    for (int j = 0; j < n; j++) {
        v[j] = c[SP_P6_FACE[k][j]];
        lo = v[j] < v[lo] ? j : lo;
    }
    for (int j = 0; j < 4; j++)
        f->v[j] = j < n ? v[j] : INT_MAX;
    for (int i = 1; i < n; i++) /* insertion sort of 3 or 4 */
        for (int j = i; j > 0 && f->v[j - 1] > f->v[j]; j--) {
            int t = f->v[j];
            f->v[j] = f->v[j - 1];
            f->v[j - 1] = t;
        }
    /* the outward cycle from its smallest vertex: which way it turns */
    f->turn = v[(lo + 1) % n] < v[(lo + n - 1) % n];
    f->face = k;
}

int sp_p6_face_cmp(const void *pa, const void *pb)
{
    const sp_p6_face *a = pa, *b = pb;
    for (int i = 0; i < 4; i++)
        if (a->v[i] != b->v[i])
            return a->v[i] < b->v[i] ? -1 : 1;
    return (a->elem > b->elem) - (a->elem < b->elem);
}

int sp_p6_faces(const int *conn, int ne, sp_p6_face **out)
{
    sp_p6_face *f = sp_malloc((size_t)5 * (ne > 0 ? ne : 1) * sizeof *f);
    if (!(*out = f))
        return -1;
    for (int e = 0; e < ne; e++)
        for (int k = 0; k < 5; k++) {
            sp_p6_face *o = &f[5 * e + k];
            sp_p6_face_key(&conn[6 * (size_t)e], k, o);
            o->elem = e;
            o->face = k;
        }
    qsort(f, (size_t)5 * ne, sizeof *f, sp_p6_face_cmp);
    return 0;
}

static int same_face(const sp_p6_face *a, const sp_p6_face *b)
{
    return a->v[0] == b->v[0] && a->v[1] == b->v[1] && a->v[2] == b->v[2] && a->v[3] == b->v[3];
}

/* Surface of a prism mesh: the faces of one element only; a quad is
 * listed as two triangles (the surface is a triangle list). */
int sp_element_build_topology(sprout_ctx *ctx, sprout_mesh *m)
{
    if (m->type != SPROUT_P6)
        return sp_error(ctx, SPROUT_EINVAL, "unknown element type %d", m->type);
    sp_p6_face *f;
    if (sp_p6_faces(m->conn, m->ne, &f))
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory building topology");
    int nf = 5 * m->ne, ntri = 0, rc = SPROUT_OK;
    int *surf = sp_malloc((size_t)(6 * nf + 1) * sizeof *surf);
    unsigned char *on = sp_calloc((size_t)m->nv + 1, 1);
    if (!surf || !on) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory building topology");
        goto done;
    }
    for (int i = 0; i < nf;) {
        int j = i + 1;
        while (j < nf && same_face(&f[i], &f[j]))
            j++;
        if (j - i > 2) {
            rc = sp_error(ctx, SPROUT_EMESH,
                          "mesh is not a manifold: a face of element %d is shared by %d elements",
                          f[i].elem, j - i);
            goto done;
        }
        if (j - i == 1) {
            const int *c = &m->conn[6 * (size_t)f[i].elem], *L = SP_P6_FACE[f[i].face];
            int n = L[3] < 0 ? 3 : 4;
            for (int t = 0; t < n - 2; t++) {
                surf[3 * ntri] = c[L[0]];
                surf[3 * ntri + 1] = c[L[t + 1]];
                surf[3 * ntri + 2] = c[L[t + 2]];
                ntri++;
            }
            for (int k = 0; k < n; k++)
                on[c[L[k]]] = 1;
        }
        i = j;
    }
    free(m->surf);
    free(m->on_surface);
    m->surf = surf;
    m->on_surface = on;
    m->nsurf = ntri;
    surf = NULL;
    on = NULL;
    m->topo_version++;
done:
    free(f);
    free(surf);
    free(on);
    return rc;
}

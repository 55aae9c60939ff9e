/*
 * element.c: element formulations. T4: linear tetrahedron, one quadrature
 * point, constant gradients (FORMULATION 2.6: K_e = V B^T C B). P6 prisms
 * are declared but not implemented yet (the prism issue).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "element.h"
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

int sp_element_eval(const sprout_mesh *m, const double *x, int e, sp_elem_eval *ev)
{
    if (m->type != SPROUT_T4)
        return -1;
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
    size_t need = (size_t)13 * m->ne;
    if (need > g->cap) {
        double *ng = realloc(g->g, need * sizeof *ng);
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
        double *ge = G + (size_t)13 * e;
        ge[0] = V;
        for (int a = 0; a < 4; a++)
            for (int k = 0; k < 3; k++)
                ge[1 + 3 * a + k] = dN[a][k];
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
    const double *ge = g->g + (size_t)13 * e;
    ev->nn = 4;
    ev->nq = 1;
    ev->w[0] = ge[0];
    for (int a = 0; a < 4; a++)
        for (int k = 0; k < 3; k++)
            ev->dN[0][a][k] = ge[1 + 3 * a + k];
    return ge[0] > 0 ? 0 : -1;
}

double sp_element_volume(const sprout_mesh *m, int e)
{
    if (m->type != SPROUT_T4)
        return NAN;
    const int *c = &m->conn[4 * e];
    return sp_tet_volume(&m->x[3 * c[0]], &m->x[3 * c[1]], &m->x[3 * c[2]], &m->x[3 * c[3]]);
}

double sp_element_quality(const sprout_mesh *m, int e)
{
    (void)m;
    (void)e;
    return NAN;
}

void sp_element_gradient(const sprout_mesh *m, int e, const double *f, double g[3])
{
    sp_elem_eval ev;
    g[0] = g[1] = g[2] = 0;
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

int sp_element_build_topology(sprout_ctx *ctx, sprout_mesh *m)
{
    (void)m;
    return sp_error(ctx, SPROUT_EINVAL, "prism (P6) meshes are not supported yet");
}

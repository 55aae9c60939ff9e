/*
 * shape.c: the shape summary of a mesh: volume, surface area, centroid, and
 * the principal axes of the volume's inertia (second-moment) tensor with
 * the extents of the vertices along them. Lets a script or a test say
 * "this is now a sheet".
 */
#include <math.h>
#include <string.h>

#include "element.h"
#include "internal.h"
#include "linalg3.h"

/* Volume, centroid and second moments of a prism mesh by its quadrature
 * (exact for unwarped prisms). */
static void prism_moments(const sprout_mesh *m, double *pV, double c[3], double M[9])
{
    double V = 0;
    c[0] = c[1] = c[2] = 0;
    memset(M, 0, 9 * sizeof *M);
    for (int pass = 0; pass < 2; pass++)
        for (int e = 0; e < m->ne; e++) {
            sp_elem_eval ev;
            const int *t = &m->conn[6 * e];
            if (sp_element_eval(m, m->x, e, &ev))
                continue;
            for (int q = 0; q < ev.nq; q++) {
                double y[3] = {0, 0, 0};
                for (int a = 0; a < 6; a++)
                    for (int k = 0; k < 3; k++)
                        y[k] += ev.N[q][a] * m->x[3 * t[a] + k];
                if (pass == 0) {
                    V += ev.w[q];
                    for (int k = 0; k < 3; k++)
                        c[k] += ev.w[q] * y[k];
                    continue;
                }
                for (int i = 0; i < 3; i++)
                    for (int j = 0; j < 3; j++)
                        M[3 * i + j] += ev.w[q] * (y[i] - c[i]) * (y[j] - c[j]);
            }
            if (pass == 0 && e == m->ne - 1)
                for (int k = 0; k < 3; k++)
                    c[k] /= V;
        }
    *pV = V;
}

static int shape(sprout_ctx *ctx, const sprout_mesh *m, sprout_shape *out)
{
    memset(out, 0, sizeof *out);
    double V = 0, c[3] = {0, 0, 0}, M[9] = {0};
    if (m->type == SPROUT_P6)
        prism_moments(m, &V, c, M);
    for (int e = 0; m->type == SPROUT_T4 && e < m->ne; e++) {
        const int *t = &m->conn[4 * e];
        double v = sprout_mesh_element_volume(m, e);
        V += v;
        for (int k = 0; k < 3; k++)
            c[k] += v * 0.25 *
                    (m->x[3 * t[0] + k] + m->x[3 * t[1] + k] + m->x[3 * t[2] + k] + m->x[3 * t[3] + k]);
    }
    for (int k = 0; m->type == SPROUT_T4 && k < 3; k++)
        c[k] /= V;
    /* second moments: exact for a linear tet, M = V/20 (sum_a y_a y_a^T + s s^T),
     * y_a = x_a - c, s = sum_a y_a */
    for (int e = 0; m->type == SPROUT_T4 && e < m->ne; e++) {
        const int *t = &m->conn[4 * e];
        double v = sprout_mesh_element_volume(m, e), y[4][3], s[3] = {0, 0, 0};
        for (int a = 0; a < 4; a++)
            for (int k = 0; k < 3; k++) {
                y[a][k] = m->x[3 * t[a] + k] - c[k];
                s[k] += y[a][k];
            }
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double acc = s[i] * s[j];
                for (int a = 0; a < 4; a++)
                    acc += y[a][i] * y[a][j];
                M[3 * i + j] += v / 20.0 * acc;
            }
    }
    double w[3], Q[9];
    sp_sym3_eigen(M, w, Q);
    double A = 0;
    for (int s = 0; s < m->nsurf; s++) {
        const double *a = &m->x[3 * m->surf[3 * s]], *b = &m->x[3 * m->surf[3 * s + 1]],
                     *d = &m->x[3 * m->surf[3 * s + 2]];
        double u[3], v[3];
        for (int k = 0; k < 3; k++)
            u[k] = b[k] - a[k], v[k] = d[k] - a[k];
        double n0 = u[1] * v[2] - u[2] * v[1], n1 = u[2] * v[0] - u[0] * v[2],
               n2 = u[0] * v[1] - u[1] * v[0];
        A += 0.5 * sqrt(n0 * n0 + n1 * n1 + n2 * n2);
    }
    double ext[3];
    for (int k = 0; k < 3; k++) {
        double lo = INFINITY, hi = -INFINITY;
        for (int i = 0; i < m->nv; i++) {
            double p = 0;
            for (int j = 0; j < 3; j++)
                p += (m->x[3 * i + j] - c[j]) * Q[3 * j + k];
            lo = p < lo ? p : lo;
            hi = p > hi ? p : hi;
        }
        ext[k] = hi - lo;
    }
    int order[3] = {0, 1, 2};
    for (int i = 0; i < 3; i++)
        for (int j = i + 1; j < 3; j++)
            if (ext[order[j]] > ext[order[i]]) {
                int t = order[i];
                order[i] = order[j];
                order[j] = t;
            }
    out->volume = V;
    out->area = A;
    memcpy(out->centroid, c, sizeof c);
    for (int k = 0; k < 3; k++) {
        out->extent[k] = ext[order[k]];
        for (int j = 0; j < 3; j++)
            out->axes[k][j] = Q[3 * j + order[k]];
    }
    return SPROUT_OK;
}

/* size: the caller's sizeof(sprout_shape); a binary built against an older,
 * shorter struct gets its fields and nothing past them */
int sprout_mesh_shape_sized(sprout_ctx *ctx, const sprout_mesh *m, sprout_shape *out, size_t size)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, out);
    SP_CHECK_PTR(ctx, m);
    SP_CHECK(ctx, size > 0, "size is 0");
    sprout_shape sh;
    int rc = shape(ctx, m, &sh);
    memcpy(out, &sh, size < sizeof sh ? size : sizeof sh);
    return rc;
}

/*
 * refine.c: dynamic refinement of tetrahedral meshes (formulation step 9; the
 * paper's section 2.2, figures 3 and 4). See docs/refinement.md.
 *
 *  1. Edges longer than the threshold are selected (in one pass).
 *  2. Reduction: from every face with exactly two selected edges the shorter
 *     of the two is dropped, repeatedly, until every face has 0, 1 or 3.
 *     Then every tetrahedron matches one of four templates: one edge (2
 *     daughters), two opposite edges (4), the three edges of one face (4),
 *     all six (8: four corners and the octahedron cut along its shortest
 *     diagonal). A face with one split edge or three has only one way to be
 *     divided, so the two tetrahedra sharing it always agree: conforming.
 *  3. New vertices: midpoints inside, butterfly on surface edges
 *     (lib/butterfly.c). Every daughter must have positive volume: a
 *     butterfly vertex that would invert a daughter falls back to the
 *     midpoint; should a midpoint daughter still be non-positive (round-off
 *     in a near-flat parent), that parent's edges are dropped and the
 *     reduction is redone.
 *  4. Carried data (fields, clamps, fixed masks, vertex sets, element data
 *     and element sets, outputs) are built in new arrays that are swapped in
 *     only when everything succeeded, so on any error the mesh is unchanged.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "butterfly.h"
#include "memory.h"
#include "parallel.h"
#include "rebuild.h"
#include "refine.h"
#include "solver.h"
#include "sparse.h"

const int SP_TET_EDGE[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
const int SP_TET_FACE_EDGES[4][3] = {{3, 4, 5}, {1, 2, 5}, {0, 2, 4}, {0, 1, 3}};

/* ------------------------------------------------------------------ edges */

/* The edges in order of first appearance (element by element, local edge
 * by local edge), made in parallel: each vertex takes the edges it is the
 * smaller end of, from its elements in ascending order, so that the first
 * time it meets a neighbour is that edge's first appearance (position 6 e
 * + k, marked in a bitmap); an edge's number is then the count of first
 * appearances before it. The numbers a hash filled in element order gives,
 * without its serial pass (2.1 s of a refinement's 3.6 s at 6.2 million
 * tetrahedra). The hash is made only where edges are looked up by their
 * ends (sp_edges_index). */
int sp_edges_build(sprout_ctx *ctx, const sprout_mesh *m, sp_edges *E)
{
    memset(E, 0, sizeof *E);
    int nv = m->nv, ne = m->ne, nomem = 0;
    size_t np = (size_t)6 * ne, nw = np / 64 + 1; /* 6 ne < INT_MAX: the element limit */
    int *ip = NULL, *ie = NULL;
    uint64_t *first = sp_calloc(nw, sizeof *first);
    int *before = sp_malloc((nw + 1) * sizeof *before);
    int *te = E->tet_edge = sp_malloc((np + 1) * sizeof *E->tet_edge);
    if (!first || !before || !te || sp_vertex_elements(m, &ip, &ie))
        goto nomem;
    /* te[p]: the position of the first appearance of local edge p's edge */
    SP_PRAGMA(omp parallel num_threads(sp_team()) reduction(|| : nomem) if (ne >= SP_PAR_MIN))
    {
        int *mark = sp_marks(nv);
        int *pos = sp_malloc(((size_t)nv + 1) * sizeof *pos);
        int ok = mark && pos;
        nomem = !ok;
        SP_PRAGMA(omp for schedule(static, 1024))
        for (int a = 0; a < nv; a++) {
            if (!ok)
                continue;
            for (int q = ip[a]; q < ip[a + 1]; q++) {
                int e = ie[q];
                const int *c = &m->conn[4 * (size_t)e];
                for (int k = 0; k < 6; k++) {
                    int u = c[SP_TET_EDGE[k][0]], w = c[SP_TET_EDGE[k][1]];
                    if ((u < w ? u : w) != a)
                        continue;
                    int b = u < w ? w : u, p = 6 * e + k;
                    if (mark[b] != a) {
                        mark[b] = a;
                        pos[b] = p;
                        __atomic_fetch_or(&first[p / 64], (uint64_t)1 << (p % 64),
                                          __ATOMIC_RELAXED);
                    }
                    te[p] = pos[b];
                }
            }
        }
        free(mark);
        free(pos);
    }
    if (nomem)
        goto nomem;
    before[0] = 0;
    for (size_t w = 0; w < nw; w++)
        before[w + 1] = before[w] + __builtin_popcountll(first[w]);
    E->n = before[nw];
    if (!(E->v = sp_malloc(((size_t)2 * E->n + 2) * sizeof *E->v)))
        goto nomem;
    SP_PAR_FOR(np)
    for (size_t p = 0; p < np; p++) {
        int f = te[p];
        te[p] = before[f / 64] + __builtin_popcountll(first[f / 64] &
                                                      (((uint64_t)1 << (f % 64)) - 1));
    }
    SP_PAR_FOR(nw)
    for (size_t w = 0; w < nw; w++)
        for (uint64_t bits = first[w]; bits; bits &= bits - 1) {
            int p = (int)(64 * w) + __builtin_ctzll(bits), id = te[p];
            const int *c = &m->conn[4 * (size_t)(p / 6)];
            int u = c[SP_TET_EDGE[p % 6][0]], v = c[SP_TET_EDGE[p % 6][1]];
            E->v[2 * (size_t)id] = u < v ? u : v;
            E->v[2 * (size_t)id + 1] = u < v ? v : u;
        }
    free(ip);
    free(ie);
    free(first);
    free(before);
    return SPROUT_OK;
nomem:
    free(ip);
    free(ie);
    free(first);
    free(before);
    sp_edges_free(E);
    return sp_error(ctx, SPROUT_ENOMEM, "out of memory building the edge list");
}

int sp_edges_index(sprout_ctx *ctx, sp_edges *E)
{
    if (sp_ehash_init(&E->h, (size_t)E->n))
        goto nomem;
    for (int i = 0; i < E->n; i++)
        if (!sp_ehash_get(&E->h, sp_ekey(E->v[2 * i], E->v[2 * i + 1]), i, NULL))
            goto nomem;
    return SPROUT_OK;
nomem:
    sp_ehash_free(&E->h);
    return sp_error(ctx, SPROUT_ENOMEM, "out of memory indexing the edge list");
}

void sp_edges_free(sp_edges *E)
{
    free(E->v);
    free(E->tet_edge);
    sp_ehash_free(&E->h);
    memset(E, 0, sizeof *E);
}

/* 1 if edge i is "shorter" than edge j: length, then vertex indices. */
static int edge_less(const sp_edges *E, const double *len, int i, int j)
{
    if (len[i] != len[j])
        return len[i] < len[j];
    if (E->v[2 * i] != E->v[2 * j])
        return E->v[2 * i] < E->v[2 * j];
    return E->v[2 * i + 1] < E->v[2 * j + 1];
}

int sp_refine_reduce(const sprout_mesh *m, const sp_edges *E, const double *len,
                     unsigned char *sel)
{
    int dropped = 0, changed = 1;
    while (changed) {
        changed = 0;
        for (int e = 0; e < m->ne; e++) {
            const int *te = &E->tet_edge[6 * e];
            for (int f = 0; f < 4; f++) {
                int s[3], n = 0;
                for (int j = 0; j < 3; j++) {
                    int ed = te[SP_TET_FACE_EDGES[f][j]];
                    if (sel[ed])
                        s[n++] = ed;
                }
                if (n != 2)
                    continue;
                sel[edge_less(E, len, s[0], s[1]) ? s[0] : s[1]] = 0;
                dropped++;
                changed = 1;
            }
        }
    }
    return dropped;
}

int sp_refine_template(unsigned p)
{
    p &= 63;
    if (p == 0)
        return 0;
    if (p == 63)
        return 4;
    int n = __builtin_popcount(p);
    if (n == 1)
        return 1;
    if (n == 2) {
        for (int k = 0; k < 3; k++)
            if (p == ((1u << k) | (1u << (5 - k))))
                return 2;
        return -1;
    }
    if (n == 3)
        for (int f = 0; f < 4; f++)
            if (p == ((1u << SP_TET_FACE_EDGES[f][0]) | (1u << SP_TET_FACE_EDGES[f][1]) |
                      (1u << SP_TET_FACE_EDGES[f][2])))
                return 3;
    return -1;
}

static const int TEMPLATE_DAUGHTERS[5] = {1, 2, 4, 4, 8};

static unsigned tet_pattern(const sp_edges *E, const unsigned char *sel, int e)
{
    unsigned p = 0;
    for (int k = 0; k < 6; k++)
        if (sel[E->tet_edge[6 * e + k]])
            p |= 1u << k;
    return p;
}

/* ------------------------------------------------------------- templates
 * Local node ids: 0..3 the parent's vertices, 4 + k the new vertex on local
 * edge k. Orientation is decided in barycentric coordinates of the parent
 * (exact: the coordinates are 0, 1/2, 1), so it is combinatorial and the
 * same as in the all-midpoint configuration, never fooled by a moved
 * butterfly vertex; the actual volumes are checked separately. */

static void bary(int id, double p[3])
{
    static const double V[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    if (id < 4) {
        memcpy(p, V[id], sizeof V[id]);
        return;
    }
    int a = SP_TET_EDGE[id - 4][0], b = SP_TET_EDGE[id - 4][1];
    for (int k = 0; k < 3; k++)
        p[k] = 0.5 * (V[a][k] + V[b][k]);
}

static void orient(int t[4])
{
    double p[4][3];
    for (int i = 0; i < 4; i++)
        bary(t[i], p[i]);
    if (sp_tet_volume(p[0], p[1], p[2], p[3]) < 0) {
        int s = t[1];
        t[1] = t[2];
        t[2] = s;
    }
}

/* Split every tuple in t[0..n) that contains both ends of local edge k. */
static int split_by_edge(int t[8][4], int n, int k)
{
    int a = SP_TET_EDGE[k][0], b = SP_TET_EDGE[k][1], out = n;
    for (int i = 0; i < n; i++) {
        int ia = -1, ib = -1;
        for (int j = 0; j < 4; j++) {
            if (t[i][j] == a) ia = j;
            if (t[i][j] == b) ib = j;
        }
        if (ia < 0 || ib < 0)
            continue;
        memcpy(t[out], t[i], sizeof t[i]);
        t[i][ia] = 4 + k;     /* (M, b, ...) */
        t[out][ib] = 4 + k;   /* (a, M, ...) */
        out++;
    }
    return out;
}

typedef struct rctx {
    const sprout_mesh *m;
    const sp_edges *E;
    const int *enew;     /* per edge: new vertex id or -1 */
    const double *xn;    /* 3 per new vertex */
} rctx;

static const double *rpos(const rctx *r, int g)
{
    return g < r->m->nv ? &r->m->x[3 * g] : &r->xn[3 * (g - r->m->nv)];
}

static int local_to_global(const rctx *r, int e, int id)
{
    return id < 4 ? r->m->conn[4 * e + id] : r->enew[r->E->tet_edge[6 * e + id - 4]];
}

static double dist2(const double *a, const double *b)
{
    double s = 0;
    for (int k = 0; k < 3; k++)
        s += (a[k] - b[k]) * (a[k] - b[k]);
    return s;
}

/* Daughters of element e (global vertex ids, positively oriented in the
 * parent's barycentric frame). Returns their number (1 = unsplit). */
static int daughters(const rctx *r, int e, unsigned p, int out[8][4])
{
    int t[8][4], n = 1, tp = sp_refine_template(p);
    for (int j = 0; j < 4; j++)
        t[0][j] = j;
    switch (tp) {
    case 0:
        break;
    case 1:
    case 2:
        for (int k = 0; k < 6; k++)
            if (p & (1u << k))
                n = split_by_edge(t, n, k);
        break;
    case 3: {
        int f = 0;
        for (; f < 4; f++)
            if (p == ((1u << SP_TET_FACE_EDGES[f][0]) | (1u << SP_TET_FACE_EDGES[f][1]) |
                      (1u << SP_TET_FACE_EDGES[f][2])))
                break;
        /* face opposite vertex f: vertices q[0..2], apex f */
        int q[3], c = 0;
        for (int j = 0; j < 4; j++)
            if (j != f)
                q[c++] = j;
        int mid[3][3]; /* mid[i][j]: local id of the midpoint of q[i] q[j] */
        for (int k = 0; k < 6; k++) {
            int a = SP_TET_EDGE[k][0], b = SP_TET_EDGE[k][1], ia = -1, ib = -1;
            for (int i = 0; i < 3; i++) {
                if (q[i] == a) ia = i;
                if (q[i] == b) ib = i;
            }
            if (ia >= 0 && ib >= 0)
                mid[ia][ib] = mid[ib][ia] = 4 + k;
        }
        int T[4][4] = {{q[0], mid[0][1], mid[0][2], f},
                       {mid[0][1], q[1], mid[1][2], f},
                       {mid[0][2], mid[1][2], q[2], f},
                       {mid[0][1], mid[1][2], mid[0][2], f}};
        memcpy(t, T, sizeof T);
        n = 4;
        break;
    }
    case 4: {
        /* corners */
        for (int i = 0; i < 4; i++) {
            t[i][0] = i;
            int c = 1;
            for (int k = 0; k < 6; k++)
                if (SP_TET_EDGE[k][0] == i || SP_TET_EDGE[k][1] == i)
                    t[i][c++] = 4 + k;
        }
        /* octahedron: the shortest of the three diagonals (k, 5-k) */
        int best = 0;
        double bl = 0;
        int bkey = 0;
        for (int k = 0; k < 3; k++) {
            int g1 = local_to_global(r, e, 4 + k), g2 = local_to_global(r, e, 9 - k);
            double l = dist2(rpos(r, g1), rpos(r, g2));
            int key = g1 < g2 ? g1 : g2;
            if (k == 0 || l < bl || (l == bl && key < bkey)) {
                best = k;
                bl = l;
                bkey = key;
            }
        }
        int o[2], c = 0;
        for (int k = 0; k < 3; k++)
            if (k != best)
                o[c++] = k;
        int cyc[4] = {4 + o[0], 4 + o[1], 9 - o[0], 9 - o[1]};
        for (int i = 0; i < 4; i++) {
            t[4 + i][0] = 4 + best;
            t[4 + i][1] = 9 - best;
            t[4 + i][2] = cyc[i];
            t[4 + i][3] = cyc[(i + 1) % 4];
        }
        n = 8;
        break;
    }
    default:
        return -1;
    }
    for (int i = 0; i < n; i++) {
        if (tp >= 3)
            orient(t[i]);
        for (int j = 0; j < 4; j++)
            out[i][j] = local_to_global(r, e, t[i][j]);
    }
    return n;
}

/* ---------------------------------------------------------- the rebuild */

int sp_refine_selected(sprout_ctx *ctx, sprout_mesh *m, sp_edges *E, unsigned char *sel,
                       int flags, sp_refine_info *info)
{
    sp_refine_info dummy;
    memset(&dummy, 0, sizeof dummy);
    if (!info)
        info = &dummy;
    int want_parents = info->want_parents;
    memset(info, 0, sizeof *info);
    info->want_parents = want_parents;
    if (m->type != SPROUT_T4)
        return sp_error(ctx, SPROUT_EINVAL, "refinement needs a tetrahedral mesh (this one is P%d)",
                        m->type);
    /* an edge to split: the solver's matrices and hierarchy for this
     * topology go now, before the new arrays are made beside the old */
    for (int i = 0; i < E->n; i++)
        if (sel[i]) {
            sp_solver_forget(ctx, m);
            break;
        }
    int rc = SPROUT_OK, nv = m->nv, ne = m->ne;
    int *enew = sp_malloc((size_t)(E->n + 1) * sizeof *enew);
    int *parent = sp_malloc((size_t)2 * (E->n + 1) * sizeof *parent);
    double *xn = sp_malloc((size_t)3 * (E->n + 1) * sizeof *xn);
    double *x0n = sp_malloc((size_t)3 * (E->n + 1) * sizeof *x0n);
    double *xbf = sp_malloc((size_t)3 * (E->n + 1) * sizeof *xbf);
    double *x0bf = sp_malloc((size_t)3 * (E->n + 1) * sizeof *x0bf);
    unsigned char *usebf = sp_calloc((size_t)E->n + 1, 1);
    double *len = sp_malloc((size_t)(E->n + 1) * sizeof *len);
    sp_surface_adj *S = NULL;
    int *par = NULL;
    if (!enew || !parent || !xn || !x0n || !xbf || !x0bf || !usebf || !len) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory refining the mesh");
        goto done;
    }
    for (int i = 0; i < E->n; i++)
        len[i] = sqrt(dist2(&m->x[3 * E->v[2 * i]], &m->x[3 * E->v[2 * i + 1]]));
    if (!(flags & SP_REFINE_MIDPOINTS) && m->nsurf > 0) {
        if ((rc = sp_surface_adj_build(ctx, m, &S)))
            goto done;
    }

    int nnew, ne2;
    for (int attempt = 0;; attempt++) {
        /* number the new vertices in edge order; place them */
        nnew = 0;
        long long ne2l = 0;
        for (int e = 0; e < ne; e++) {
            int tp = sp_refine_template(tet_pattern(E, sel, e));
            if (tp < 0) {
                rc = sp_error(ctx, SPROUT_EINVAL,
                              "refine: element %d has no split template (selection not reduced)", e);
                goto done;
            }
            ne2l += TEMPLATE_DAUGHTERS[tp];
        }
        if (ne2l > sp_mesh_max_elements(SPROUT_T4)) {
            rc = sp_error(ctx, SPROUT_EMESH,
                          "refine: splitting would make %lld tetrahedra from %d, more than the "
                          "%lld a mesh may have: set refine_max_elements lower",
                          ne2l, ne, sp_mesh_max_elements(SPROUT_T4));
            goto done;
        }
        ne2 = (int)ne2l;
        for (int i = 0; i < E->n; i++) {
            enew[i] = -1;
            if (!sel[i])
                continue;
            int a = E->v[2 * i], b = E->v[2 * i + 1], j = nnew++;
            enew[i] = nv + j;
            parent[2 * j] = a;
            parent[2 * j + 1] = b;
            for (int k = 0; k < 3; k++) {
                xn[3 * j + k] = 0.5 * (m->x[3 * a + k] + m->x[3 * b + k]);
                x0n[3 * j + k] = 0.5 * (m->x0[3 * a + k] + m->x0[3 * b + k]);
            }
            usebf[j] = 0;
            if (S && m->on_surface[a] && m->on_surface[b] && sp_surface_is_edge(S, a, b)) {
                int n, idx[8];
                double w[8];
                if (sp_butterfly_stencil(S, a, b, &n, idx, w)) {
                    sp_stencil_apply(n, idx, w, m->x, &xbf[3 * j]);
                    sp_stencil_apply(n, idx, w, m->x0, &x0bf[3 * j]);
                    memcpy(&xn[3 * j], &xbf[3 * j], 3 * sizeof *xn);
                    memcpy(&x0n[3 * j], &x0bf[3 * j], 3 * sizeof *xn);
                    usebf[j] = 1;
                }
            }
        }
        /* check every daughter; butterfly vertices that invert one fall
         * back to the midpoint; repeat until stable */
        rctx r = {m, E, enew, xn};
        int dropped = 0, changed = 1;
        while (changed) {
            changed = 0;
            for (int e = 0; e < ne; e++) {
                unsigned p = tet_pattern(E, sel, e);
                if (!p)
                    continue;
                int d[8][4];
                int n = daughters(&r, e, p, d);
                const int *c = &m->conn[4 * e];
                double Vp = sp_tet_volume(&m->x[3 * c[0]], &m->x[3 * c[1]], &m->x[3 * c[2]],
                                          &m->x[3 * c[3]]);
                for (int i = 0; i < n; i++) {
                    double V = sp_tet_volume(rpos(&r, d[i][0]), rpos(&r, d[i][1]),
                                             rpos(&r, d[i][2]), rpos(&r, d[i][3]));
                    if (V > 1e-9 * Vp)
                        continue;
                    int moved = 0;
                    for (int j = 0; j < 4; j++) {
                        int g = d[i][j] - nv;
                        if (g >= 0 && usebf[g]) {
                            usebf[g] = 0;
                            int a = parent[2 * g], b = parent[2 * g + 1];
                            for (int k = 0; k < 3; k++) {
                                xn[3 * g + k] = 0.5 * (m->x[3 * a + k] + m->x[3 * b + k]);
                                x0n[3 * g + k] = 0.5 * (m->x0[3 * a + k] + m->x0[3 * b + k]);
                            }
                            info->nfallback++;
                            moved = 1;
                        }
                    }
                    if (!moved) {
                        /* even the midpoints fail (round-off): drop this
                         * element's edges and redo the reduction */
                        for (int k = 0; k < 6; k++) {
                            int ed = E->tet_edge[6 * e + k];
                            info->ndropped += sel[ed];
                            sel[ed] = 0;
                        }
                        dropped = 1;
                        break;
                    }
                    changed = 1;
                }
            }
            if (dropped)
                break;
        }
        if (!dropped)
            break;
        sp_refine_reduce(m, E, len, sel);
        info->nfallback = 0;
        if (attempt > 100) {
            rc = sp_error(ctx, SPROUT_EMESH, "refine: could not find a valid split");
            goto done;
        }
    }
    info->nsplit = nnew;
    for (int j = 0; j < nnew; j++)
        info->nbutterfly += usebf[j];
    if (nnew == 0)
        goto done;

    /* ---- build the new arrays (nothing in m changes until the swap) */
    {
        int nv2 = nv + nnew, fail = 0, nf = m->nfields, ns = m->nsets;
        rctx r = {m, E, enew, xn};
        sp_mesh_next nx;
        par = sp_malloc((size_t)ne2 * sizeof *par);
        if (sp_mesh_next_init(&nx, m, nv2, ne2) || !par) {
            sp_mesh_next_free(&nx);
            rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory refining the mesh");
            goto done;
        }
        int next = ne;
        for (int e = 0; e < ne; e++) {
            unsigned p = tet_pattern(E, sel, e);
            int d[8][4];
            int n = daughters(&r, e, p, d);
            info->ncase[sp_refine_template(p)]++;
            for (int i = 0; i < n; i++) {
                int idx = i == 0 ? e : next++;
                memcpy(&nx.conn[4 * idx], d[i], sizeof d[i]);
                par[idx] = e;
            }
        }
        memcpy(nx.x, m->x, (size_t)3 * nv * sizeof *nx.x);
        memcpy(&nx.x[3 * nv], xn, (size_t)3 * nnew * sizeof *nx.x);
        memcpy(nx.x0, m->x0, (size_t)3 * nv * sizeof *nx.x0);
        memcpy(&nx.x0[3 * nv], x0n, (size_t)3 * nnew * sizeof *nx.x0);

        /* per-vertex data: old values, then the means of the parents */
        for (int i = 0; i < nv; i++)
            sp_mesh_next_vertex(&nx, m, i, i, -1);
        for (int j = 0; j < nnew; j++)
            sp_mesh_next_vertex(&nx, m, nv + j, parent[2 * j], parent[2 * j + 1]);
        /* a new vertex is clamped, fixed (per axis) or in a set when both
         * its parents are */
        for (int f = 0; f < nf; f++) {
            const sp_field *F = &m->fields[f];
            if (F->clamp) {
                memcpy(nx.fc[f], F->clamp, (size_t)nv);
                for (int j = 0; j < nnew; j++)
                    nx.fc[f][nv + j] = F->clamp[parent[2 * j]] && F->clamp[parent[2 * j + 1]];
            }
        }
        if (m->fixed) {
            memcpy(nx.fixed, m->fixed, (size_t)nv);
            for (int j = 0; j < nnew; j++)
                nx.fixed[nv + j] = m->fixed[parent[2 * j]] & m->fixed[parent[2 * j + 1]];
        }
        for (int s = 0; s < ns; s++) {
            const sp_set *st = &m->sets[s];
            const unsigned char *mark = sp_mesh_next_mark_set(&nx, m, s);
            int add = 0;
            for (int j = 0; j < nnew; j++)
                add += mark[parent[2 * j]] && mark[parent[2 * j + 1]];
            int *sv = nx.sv[s] = sp_malloc((size_t)(st->n + add + 1) * sizeof *sv);
            if (!sv) {
                fail = 1;
                break;
            }
            memcpy(sv, st->verts, (size_t)st->n * sizeof *sv);
            nx.sn[s] = st->n;
            for (int j = 0; j < nnew; j++)
                if (mark[parent[2 * j]] && mark[parent[2 * j + 1]])
                    sv[nx.sn[s]++] = nv + j;
        }
        if (!fail)
            sp_mesh_next_copy_elements(&nx, m, par);
        if (fail)
            rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory refining the mesh");
        else
            rc = sp_mesh_next_commit(ctx, m, &nx);
        sp_mesh_next_free(&nx);
        if (!rc && info->want_parents) {
            info->parent = parent;
            parent = NULL;
        }
    }
done:
    free(enew);
    free(parent);
    free(xn);
    free(x0n);
    free(xbf);
    free(x0bf);
    free(usebf);
    free(len);
    free(par);
    sp_surface_adj_free(&S);
    return rc;
}

int sp_refine_pairs(sprout_ctx *ctx, sprout_mesh *m, int npairs, const int *pairs, int flags,
                    sp_refine_info *info)
{
    if (m->type != SPROUT_T4)
        return sp_error(ctx, SPROUT_EINVAL, "refinement needs a tetrahedral mesh");
    sp_edges E;
    int rc = sp_edges_build(ctx, m, &E);
    if (rc)
        return rc;
    if ((rc = sp_edges_index(ctx, &E))) {
        sp_edges_free(&E);
        return rc;
    }
    unsigned char *sel = sp_calloc((size_t)E.n + 1, 1);
    double *len = sp_malloc((size_t)(E.n + 1) * sizeof *len);
    if (!sel || !len) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory");
        goto done;
    }
    for (int i = 0; i < E.n; i++)
        len[i] = sqrt(dist2(&m->x[3 * E.v[2 * i]], &m->x[3 * E.v[2 * i + 1]]));
    for (int i = 0; i < npairs; i++) {
        int ed = sp_ehash_find(&E.h, sp_ekey(pairs[2 * i], pairs[2 * i + 1]));
        if (ed < 0) {
            rc = sp_error(ctx, SPROUT_EINVAL, "refine: (%d,%d) is not an edge", pairs[2 * i],
                          pairs[2 * i + 1]);
            goto done;
        }
        sel[ed] = 1;
    }
    sp_refine_reduce(m, &E, len, sel);
    rc = sp_refine_selected(ctx, m, &E, sel, flags, info);
done:
    free(sel);
    free(len);
    sp_edges_free(&E);
    return rc;
}

/* ------------------------------------------------------------ the API */

typedef struct lenidx {
    double l;
    int i;
    uint64_t key;
} lenidx;

static int cmp_len_desc(const void *pa, const void *pb)
{
    const lenidx *a = pa, *b = pb;
    if (a->l != b->l)
        return a->l > b->l ? -1 : 1;
    return a->key < b->key ? -1 : a->key > b->key;
}

/* Elements after splitting the reduced selection. */
static long count_elements(const sprout_mesh *m, const sp_edges *E, const unsigned char *sel)
{
    long n = 0;
    for (int e = 0; e < m->ne; e++) {
        int tp = sp_refine_template(tet_pattern(E, sel, e));
        n += tp < 0 ? 1 : TEMPLATE_DAUGHTERS[tp];
    }
    return n;
}

int sprout_mesh_refine(sprout_ctx *ctx, sprout_mesh *m, int *nsplit)
{
    if (nsplit)
        *nsplit = 0;
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, m);
    if (m->type != SPROUT_T4)
        return sp_error(ctx, SPROUT_EINVAL,
                        "refine: only tetrahedral meshes can be refined (this one is P6)");
    double L = SP_OPT(ctx, SP_OPT_REFINE_LENGTH);
    if (!(L > 0))
        L = 2.0 * m->initial_max_edge;
    long cap = (long)SP_OPT(ctx, SP_OPT_REFINE_MAX_ELEMENTS);
    int fs = sprout_field_find(m, "SPLIT_SCALE");
    const double *scale = fs >= 0 ? m->fields[fs].v : NULL;

    sp_edges E;
    int rc = sp_edges_build(ctx, m, &E);
    if (rc)
        return rc;
    unsigned char *sel = sp_calloc((size_t)E.n + 1, 1);
    unsigned char *sel0 = NULL;
    double *len = sp_malloc((size_t)(E.n + 1) * sizeof *len);
    lenidx *order = NULL;
    if (!sel || !len) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory refining the mesh");
        goto done;
    }
    int nlong = 0;
    for (int i = 0; i < E.n; i++) {
        int a = E.v[2 * i], b = E.v[2 * i + 1];
        len[i] = sqrt(dist2(&m->x[3 * a], &m->x[3 * b]));
        double thr = L;
        if (scale) {
            double s = 0.5 * (scale[a] + scale[b]);
            thr = s > 0 ? L * s : INFINITY; /* a non-positive scale: never split */
        }
        sel[i] = len[i] > thr;
        nlong += sel[i];
    }
    if (nlong == 0)
        goto done;
    if (!(sel0 = sp_malloc((size_t)E.n + 1))) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory refining the mesh");
        goto done;
    }
    memcpy(sel0, sel, (size_t)E.n);
    sp_refine_reduce(m, &E, len, sel);
    long nel = count_elements(m, &E, sel);
    if (nel > cap) {
        /* keep only the k longest long edges: the largest k (binary search)
         * whose reduced split stays within the cap */
        if (!(order = sp_malloc((size_t)nlong * sizeof *order))) {
            rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory refining the mesh");
            goto done;
        }
        int c = 0;
        for (int i = 0; i < E.n; i++)
            if (sel0[i])
                order[c++] = (lenidx){len[i], i, sp_ekey(E.v[2 * i], E.v[2 * i + 1])};
        qsort(order, (size_t)nlong, sizeof *order, cmp_len_desc);
        int lo = 0, hi = nlong; /* lo fits (0 edges: ne <= cap, or nothing) */
        while (hi - lo > 1) {
            int k = lo + (hi - lo) / 2;
            memset(sel, 0, (size_t)E.n);
            for (int i = 0; i < k; i++)
                sel[order[i].i] = 1;
            sp_refine_reduce(m, &E, len, sel);
            if (count_elements(m, &E, sel) <= cap)
                lo = k;
            else
                hi = k;
        }
        memset(sel, 0, (size_t)E.n);
        for (int i = 0; i < lo; i++)
            sel[order[i].i] = 1;
        sp_refine_reduce(m, &E, len, sel);
        sp_log(ctx,
               "refine: %d edges are long, but splitting them all would exceed "
               "refine_max_elements = %ld; splitting the %d longest",
               nlong, cap, lo);
    }
    sp_refine_info info;
    memset(&info, 0, sizeof info);
    rc = sp_refine_selected(ctx, m, &E, sel, 0, &info);
    if (rc)
        goto done;
    if (nsplit)
        *nsplit = info.nsplit;
    /* the stage line reports the splits; only say more when butterfly
     * vertices had to go back to the midpoint (they would have inverted a
     * daughter) */
    if (info.nfallback)
        sp_log(ctx,
               "refine: split %d of %d long edges (%d on the surface by butterfly, %d of them "
               "moved back to the midpoint); %d vertices, %d elements",
               info.nsplit, nlong, info.nbutterfly + info.nfallback, info.nfallback, m->nv,
               m->ne);
done:
    free(sel);
    free(sel0);
    free(len);
    free(order);
    sp_edges_free(&E);
    return rc;
}

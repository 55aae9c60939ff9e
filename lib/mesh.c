/*
 * mesh.c: the mesh object: vertices, elements, topology (surface triangles
 * and surface vertices), named vertex and element sets, constraints, per-element data,
 * and the element measures (volume, mean-ratio quality, dihedral angles).
 * Every mesh created (generators, arrays, .msh files) is validated first:
 * positive volumes, bounded coordinates, a solid connected through faces.
 */
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"
#include "element.h"
#include "linalg3.h"
#include "memory.h"
#include "parallel.h"

static const char *ROLE_NAMES[SP_F_NROLES] = {"KPAR", "KPAR2", "KPER", "POL", "POL2"};

double sp_tet_volume(const double *a, const double *b, const double *c, const double *d)
{
    double u[3], v[3], w[3];
    for (int i = 0; i < 3; i++) {
        u[i] = b[i] - a[i];
        v[i] = c[i] - a[i];
        w[i] = d[i] - a[i];
    }
    return (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
            u[2] * (v[0] * w[1] - v[1] * w[0])) / 6.0;
}

static double dist2(const double *a, const double *b)
{
    double s = 0;
    for (int i = 0; i < 3; i++)
        s += (a[i] - b[i]) * (a[i] - b[i]);
    return s;
}

/* Mean ratio 12 (3V)^(2/3) / sum of squared edge lengths: 1 for the
 * regular tetrahedron, -> 0 as it flattens, negative volumes give <= 0. */
double sp_tet_quality(const double *a, const double *b, const double *c, const double *d)
{
    double V = sp_tet_volume(a, b, c, d);
    double s = dist2(a, b) + dist2(a, c) + dist2(a, d) + dist2(b, c) + dist2(b, d) + dist2(c, d);
    if (s <= 0)
        return 0;
    /* (3V)^(2/3) as a square of a cube root: finite wherever V is */
    double r = cbrt(3.0 * fabs(V));
    double q = 12.0 * (r * r) / s;
    return V > 0 ? q : -q;
}

/* Outward-oriented faces of a positively oriented tetrahedron (a,b,c,d):
 * the face opposite local vertex k. */
static const int TET_FACE[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

/* ------------------------------------------------------------ validation */

/* Union-find with path halving; p[i] == i for a root. */
static int uf_find(int *p, int i)
{
    while (p[i] != i) {
        p[i] = p[p[i]];
        i = p[i];
    }
    return i;
}

static void uf_union(int *p, int a, int b)
{
    a = uf_find(p, a);
    b = uf_find(p, b);
    if (a != b) /* the smaller index stays the root: the result is deterministic */
        p[a > b ? a : b] = a < b ? a : b;
}

/* One face of a tetrahedron, filed under its smallest vertex: the other two
 * (sorted) as the key, the face 4e+k, and which way it turns. */
typedef struct { unsigned long long key; int face, turn; } vface;

static int cmp_vface(const void *pa, const void *pb)
{
    const vface *a = pa, *b = pb;
    if (a->key != b->key)
        return a->key < b->key ? -1 : 1;
    return (a->face > b->face) - (a->face < b->face);
}

static void fault_set(sp_mesh_fault *f, int e0, int e1, int v)
{
    if (f) {
        f->elem[0] = e0;
        f->elem[1] = e1;
        f->vert = v;
    }
}

/* Outward faces: each tetrahedron's face k, smallest vertex first. turn is
 * 1 when the outward cycle, started at its smallest vertex, visits the
 * smaller of the other two next; two tetrahedra on opposite sides of a
 * face see it with opposite turns. Faces are bucketed by smallest vertex
 * (off[v]..off[v+1]) and sorted inside each bucket, so equal faces are
 * adjacent. */
static int sorted_faces(sprout_ctx *ctx, int nv, int ne, const int *conn, vface **pf,
                        int **poff)
{
    int *off = sp_calloc((size_t)nv + 1, sizeof *off);
    vface *f = sp_malloc((size_t)4 * ne * sizeof *f);
    if (!off || !f) {
        free(off);
        free(f);
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory checking the mesh");
    }
    for (int e = 0; e < ne; e++)
        for (int k = 0; k < 4; k++) {
            int c[3];
            for (int j = 0; j < 3; j++)
                c[j] = conn[4 * e + TET_FACE[k][j]];
            int m = c[0] < c[1] ? (c[0] < c[2] ? 0 : 2) : (c[1] < c[2] ? 1 : 2);
            off[c[m] + 1]++;
        }
    for (int v = 0; v < nv; v++)
        off[v + 1] += off[v];
    int *fill = sp_malloc((size_t)nv * sizeof *fill);
    if (!fill) {
        free(off);
        free(f);
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory checking the mesh");
    }
    memcpy(fill, off, (size_t)nv * sizeof *fill);
    for (int e = 0; e < ne; e++)
        for (int k = 0; k < 4; k++) {
            int c[3];
            for (int j = 0; j < 3; j++)
                c[j] = conn[4 * e + TET_FACE[k][j]];
            int m = c[0] < c[1] ? (c[0] < c[2] ? 0 : 2) : (c[1] < c[2] ? 1 : 2);
            int p = c[(m + 1) % 3], q = c[(m + 2) % 3];
            vface *o = &f[fill[c[m]]++];
            int lo = p < q ? p : q, hi = p < q ? q : p;
            o->key = (unsigned long long)lo << 32 | (unsigned)hi;
            o->face = 4 * e + k;
            o->turn = p < q;
        }
    free(fill);
    SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) if (nv >= SP_PAR_MIN))
    for (int v = 0; v < nv; v++) {
        vface *b = f + off[v];
        int n = off[v + 1] - off[v];
        if (n > 24) {
            qsort(b, (size_t)n, sizeof *b, cmp_vface);
            continue;
        }
        for (int i = 1; i < n; i++) /* buckets hold a few dozen faces at most */
            for (int j = i; j > 0 && cmp_vface(&b[j - 1], &b[j]) > 0; j--) {
                vface t = b[j];
                b[j] = b[j - 1];
                b[j - 1] = t;
            }
    }
    *pf = f;
    *poff = off;
    return SPROUT_OK;
}

static int group_end(const vface *f, int i, int end) /* past the faces equal to f[i] */
{
    int j = i + 1;
    while (j < end && f[j].key == f[i].key)
        j++;
    return j;
}

/* The faces in bucket v (sorted_faces) seen by one element only: counted
 * (surf NULL) or written to surf from s on, in bucket order. When
 * counting, v goes to *bad if its bucket has a face shared by more than
 * two elements and v is lower. */
static int surface_pass(const vface *f, const int *off, int v, const int *conn, int *surf,
                        int s, int *bad)
{
    int n = 0;
    for (int i = off[v]; i < off[v + 1];) {
        int j = group_end(f, i, off[v + 1]);
        if (j - i > 2 && !surf)
            *bad = v < *bad ? v : *bad;
        if (j - i == 1 && surf) {
            int e = f[i].face / 4, k = f[i].face % 4;
            for (int a = 0; a < 3; a++)
                surf[3 * (s + n) + a] = conn[4 * e + TET_FACE[k][a]];
        }
        n += j - i == 1;
        i = j;
    }
    return n;
}

/* The boundary: every face of one element only, outward, in the order of
 * its sorted vertex triple (bucketed by smallest vertex, so each bucket is
 * sorted on its own, in parallel, and the buckets are in order). */
int sp_mesh_build_topology(sprout_ctx *ctx, sprout_mesh *m)
{
    if (m->type != SPROUT_T4)
        return sp_element_build_topology(ctx, m);
    vface *f = NULL;
    int *off = NULL, nv = m->nv, rc;
    if ((rc = sorted_faces(ctx, nv, m->ne, m->conn, &f, &off)))
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory building topology");
    int *start = sp_malloc(((size_t)nv + 1) * sizeof *start), bad = nv;
    if (!start) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory building topology");
        goto done;
    }
    start[0] = 0;
    SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) reduction(min : bad) if (nv >= SP_PAR_MIN))
    for (int v = 0; v < nv; v++)
        start[v + 1] = surface_pass(f, off, v, m->conn, NULL, 0, &bad);
    if (bad < nv) {
        for (int i = off[bad]; i < off[bad + 1];) {
            int j = group_end(f, i, off[bad + 1]);
            if (j - i > 2) {
                rc = sp_error(ctx, SPROUT_EMESH,
                              "mesh is not a manifold: face (%d %d %d) is shared by %d elements "
                              "(element %d among them)",
                              bad, (int)(f[i].key >> 32), (int)(f[i].key & 0xffffffffu), j - i,
                              f[i].face / 4);
                goto done;
            }
            i = j;
        }
    }
    for (int v = 0; v < nv; v++)
        start[v + 1] += start[v];
    int nsurf = start[nv];
    free(m->surf);
    free(m->on_surface);
    m->surf = sp_malloc((size_t)(3 * nsurf + 1) * sizeof *m->surf);
    m->on_surface = sp_calloc((size_t)nv + 1, 1);
    if (!m->surf || !m->on_surface) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory building topology");
        goto done;
    }
    m->nsurf = nsurf;
    SP_PAR_FOR(nv)
    for (int v = 0; v < nv; v++)
        surface_pass(f, off, v, m->conn, m->surf, start[v], NULL);
    for (int i = 0; i < 3 * nsurf; i++)
        m->on_surface[m->surf[i]] = 1;
    m->topo_version++;
done:
    free(f);
    free(off);
    free(start);
    return rc;
}

static int local_index(const int *c, int v)
{
    for (int k = 0; k < 4; k++)
        if (c[k] == v)
            return k;
    return -1;
}

/* The face-graph checks of sp_mesh_validate (tetrahedra whose vertices are
 * in range and whose volumes are positive). */
/* After the face pass of either element type (corner npe*e+k, vertex
 * conn[npe*e+k] of element e, joined to the same vertex's corner in each
 * face neighbour; piece e joined to its face neighbours): every vertex is
 * used, its elements form one fan through shared faces, and the elements
 * are one piece. what names the elements ("element", "prism"). */
static int check_fans_and_pieces(sprout_ctx *ctx, int nv, int ne, int npe, const int *conn,
                                 int *corner, int *piece, int *fans, const char *what,
                                 sp_mesh_fault *fault)
{
    for (int i = 0; i < npe * ne; i++)
        if (uf_find(corner, i) == i)
            fans[conn[i]]++;
    for (int v = 0; v < nv; v++) {
        if (fans[v] == 0) {
            fault_set(fault, -1, -1, v);
            return sp_error(ctx, SPROUT_EMESH, "vertex %d (0-based) belongs to no element", v);
        }
        if (fans[v] == 1)
            continue;
        /* two corners of v in different fans, for the message */
        int first = -1, other = -1;
        for (int i = 0; i < npe * ne && other < 0; i++)
            if (conn[i] == v) {
                if (first < 0)
                    first = i;
                else if (uf_find(corner, i) != uf_find(corner, first))
                    other = i;
            }
        fault_set(fault, first / npe, other / npe, v);
        return sp_error(ctx, SPROUT_EMESH,
                        "vertex %d joins %d groups of %ss that share no face around it "
                        "(%ss %d and %d are in different ones; 0-based): pieces touching "
                        "at a vertex or an edge are not a solid", v, fans[v], what, what,
                        first / npe, other / npe);
    }
    int npieces = 0, second = -1;
    for (int e = 0; e < ne; e++)
        if (uf_find(piece, e) == e) {
            npieces++;
            if (e > 0 && second < 0)
                second = e;
        }
    if (npieces > 1) {
        int size0 = 0;
        for (int e = 0; e < ne; e++)
            size0 += uf_find(piece, e) == 0;
        fault_set(fault, 0, second, -1);
        return sp_error(ctx, SPROUT_EMESH,
                        "mesh has %d disconnected pieces (%s 0 is in one of %d %ss, %s %d in "
                        "another; 0-based): sprout needs one connected body",
                        npieces, what, size0, what, what, second);
    }
    return SPROUT_OK;
}

static int validate_faces(sprout_ctx *ctx, int nv, int ne, const int *conn,
                          sp_mesh_fault *fault)
{
    vface *f = NULL;
    int *off = NULL;
    int rc = sorted_faces(ctx, nv, ne, conn, &f, &off);
    if (rc)
        return rc;
    /* corner 4e+k (vertex conn[4e+k] of element e) is joined to the corner of
     * the same vertex in each face neighbour: one class per fan */
    int *corner = sp_malloc((size_t)4 * ne * sizeof *corner);
    int *piece = sp_malloc((size_t)ne * sizeof *piece);
    int *fans = sp_calloc((size_t)nv, sizeof *fans);
    if (!corner || !piece || !fans) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory checking the mesh");
        goto done;
    }
    for (int i = 0; i < 4 * ne; i++)
        corner[i] = i;
    for (int e = 0; e < ne; e++)
        piece[e] = e;
    for (int v = 0; v < nv; v++) {
        for (int i = off[v]; i < off[v + 1];) {
            int j = i + 1;
            while (j < off[v + 1] && f[j].key == f[i].key)
                j++;
            int e0 = f[i].face / 4, e1 = f[i + 1 < j ? i + 1 : i].face / 4;
            int a = v, b = (int)(f[i].key >> 32), c = (int)(f[i].key & 0xffffffffu);
            if (j - i > 2) {
                fault_set(fault, e0, e1, -1);
                rc = sp_error(ctx, SPROUT_EMESH,
                              "face (%d %d %d) is shared by %d elements (%d, %d and %d among "
                              "them; 0-based): elements overlap", a, b, c, j - i, e0, e1,
                              f[i + 2].face / 4);
                goto done;
            }
            if (j - i == 2) {
                if (f[i].turn == f[i + 1].turn) {
                    fault_set(fault, e0, e1, -1);
                    rc = sp_error(ctx, SPROUT_EMESH,
                                  "elements %d and %d (0-based) overlap: both lie on the same "
                                  "side of their shared face (%d %d %d)", e0, e1, a, b, c);
                    goto done;
                }
                uf_union(piece, e0, e1);
                const int *c0 = conn + 4 * e0, *c1 = conn + 4 * e1;
                const int fv[3] = {a, b, c};
                for (int k = 0; k < 3; k++)
                    uf_union(corner, 4 * e0 + local_index(c0, fv[k]),
                             4 * e1 + local_index(c1, fv[k]));
            }
            i = j;
        }
    }
    rc = check_fans_and_pieces(ctx, nv, ne, 4, conn, corner, piece, fans, "element", fault);
done:
    free(f);
    free(off);
    free(corner);
    free(piece);
    free(fans);
    return rc;
}

/* The face-graph checks for prisms (in range, positive Jacobians): a face
 * (triangle or quad) is shared by at most two prisms, from opposite
 * sides; every vertex is used, and its prisms form one fan through shared
 * faces; the prisms are one piece. */
static int validate_prism_faces(sprout_ctx *ctx, int nv, int ne, const int *conn,
                                sp_mesh_fault *fault)
{
    sp_p6_face *f = NULL;
    int rc = SPROUT_OK, nf = 5 * ne;
    int *corner = sp_malloc((size_t)6 * ne * sizeof *corner);
    int *piece = sp_malloc((size_t)ne * sizeof *piece);
    int *fans = sp_calloc((size_t)nv, sizeof *fans);
    if (!corner || !piece || !fans || sp_p6_faces(conn, ne, &f)) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory checking the mesh");
        goto done;
    }
    for (int i = 0; i < 6 * ne; i++)
        corner[i] = i;
    for (int e = 0; e < ne; e++)
        piece[e] = e;
    for (int i = 0; i < nf;) {
        int j = i + 1;
        while (j < nf && memcmp(f[i].v, f[j].v, sizeof f[i].v) == 0)
            j++;
        int e0 = f[i].elem, e1 = f[i + 1 < j ? i + 1 : i].elem;
        if (j - i > 2) {
            fault_set(fault, e0, e1, -1);
            rc = sp_error(ctx, SPROUT_EMESH,
                          "a face of vertices (%d %d %d%s) is shared by %d prisms (%d, %d and %d "
                          "among them; 0-based): elements overlap", f[i].v[0], f[i].v[1],
                          f[i].v[2], f[i].v[3] == INT_MAX ? "" : " ...", j - i, e0, e1,
                          f[i + 2].elem);
            goto done;
        }
        if (j - i == 2) {
            if (f[i].turn == f[i + 1].turn || e0 == e1) {
                fault_set(fault, e0, e1, -1);
                rc = sp_error(ctx, SPROUT_EMESH,
                              "prisms %d and %d (0-based) overlap: both lie on the same side of "
                              "their shared face (vertices %d %d %d ...)", e0, e1, f[i].v[0],
                              f[i].v[1], f[i].v[2]);
                goto done;
            }
            uf_union(piece, e0, e1);
            const int *c0 = conn + 6 * (size_t)e0, *c1 = conn + 6 * (size_t)e1;
            for (int k = 0; k < 4 && f[i].v[k] != INT_MAX; k++) {
                int a = -1, b = -1;
                for (int l = 0; l < 6; l++) {
                    a = c0[l] == f[i].v[k] ? l : a;
                    b = c1[l] == f[i].v[k] ? l : b;
                }
                uf_union(corner, 6 * e0 + a, 6 * e1 + b);
            }
        }
        i = j;
    }
    rc = check_fans_and_pieces(ctx, nv, ne, 6, conn, corner, piece, fans, "prism", fault);
done:
    free(f);
    free(corner);
    free(piece);
    free(fans);
    return rc;
}

long long sp_mesh_max_elements(int type)
{
    return INT_MAX / (9 * sp_element_nqp(type));
}

int sp_mesh_validate(sprout_ctx *ctx, int type, int nv, const double *x, int ne,
                     const int *conn, sp_mesh_fault *fault)
{
    fault_set(fault, -1, -1, -1);
    if (type != SPROUT_T4 && type != SPROUT_P6)
        return sp_error(ctx, SPROUT_EINVAL, "unknown element type %d", type);
    if (nv < type || ne < 1)
        return sp_error(ctx, SPROUT_EMESH,
                        "mesh needs at least one element (got %d vertices, %d elements)", nv, ne);
    if (ne > sp_mesh_max_elements(type))
        return sp_error(ctx, SPROUT_EMESH, "mesh has %d elements, more than the %lld supported "
                        "for %s meshes", ne, sp_mesh_max_elements(type),
                        type == SPROUT_P6 ? "prism" : "tetrahedral");
    if (nv > SP_MESH_MAX_VERTICES)
        return sp_error(ctx, SPROUT_EMESH, "mesh has %d vertices, more than the %d supported", nv,
                        SP_MESH_MAX_VERTICES);
    for (int i = 0; i < 3 * nv; i++) {
        if (!isfinite(x[i])) {
            fault_set(fault, -1, -1, i / 3);
            return sp_error(ctx, SPROUT_ENAN, "vertex %d (0-based) has a non-finite coordinate",
                            i / 3);
        }
        if (fabs(x[i]) > SP_COORD_MAX) {
            fault_set(fault, -1, -1, i / 3);
            return sp_error(ctx, SPROUT_EMESH,
                            "vertex %d (0-based) has coordinate %g, outside [-%g, %g]", i / 3,
                            x[i], SP_COORD_MAX, SP_COORD_MAX);
        }
    }
    for (int e = 0; e < ne; e++) {
        const int *c = conn + (size_t)type * e;
        for (int k = 0; k < type; k++)
            if (c[k] < 0 || c[k] >= nv) {
                fault_set(fault, e, -1, -1);
                return sp_error(ctx, SPROUT_EMESH,
                                "element %d (0-based) refers to vertex %d, but there are %d "
                                "vertices", e, c[k], nv);
            }
        double V = sp_element_volume_of(type, x, c);
        if (!(V > 0)) {
            fault_set(fault, e, -1, -1);
            if (type == SPROUT_P6)
                return sp_error(ctx, SPROUT_EMESH,
                                "prism %d (0-based) is inverted or degenerate: its Jacobian "
                                "determinant is %g <= 0 at a node or quadrature point (vertices "
                                "0-2 are the bottom triangle, 3-5 the top, and (x1-x0) x (x2-x0) "
                                "must point towards the top)", e, V);
            return sp_error(ctx, SPROUT_EMESH, "element %d (0-based) has non-positive volume %g",
                            e, V);
        }
    }
    if (type == SPROUT_P6)
        return validate_prism_faces(ctx, nv, ne, conn, fault);
    return validate_faces(ctx, nv, ne, conn, fault);
}

const char *sp_out_name(int k)
{
    static const char *const NAMES[SP_NOUT_EL] = {"specified_growth", "resultant_growth",
                                                  "residual_strain_rate", "vorticity",
                                                  "polarity", "polarity2"};
    return NAMES[k];
}

int sp_out_width(int k) { return k <= SPROUT_OUT_RESIDUAL_RATE ? 6 : 3; }

int sp_out_nc(int k) { return k <= SPROUT_OUT_RESIDUAL_RATE ? 9 : 3; }

void sp_out_pack(int k, const double *v, float *dst)
{
    if (sp_out_width(k) == 3) {
        for (int c = 0; c < 3; c++)
            dst[c] = (float)v[c];
        return;
    }
    double s[6];
    sp_sym6_pack(v, s);
    for (int c = 0; c < 6; c++)
        dst[c] = (float)s[c];
}

void sp_out_unpack(int k, const float *src, double *v)
{
    if (sp_out_width(k) == 3) {
        for (int c = 0; c < 3; c++)
            v[c] = src[c];
        return;
    }
    double s[6];
    for (int c = 0; c < 6; c++)
        s[c] = src[c];
    sp_sym6_unpack(s, v);
}

void sp_out_forget(sprout_mesh *m)
{
    free(m->resid_full);
    m->resid_full = NULL;
    for (int k = 0; k < SP_NOUT_EL; k++) {
        free(m->out_full[k]);
        m->out_full[k] = NULL;
    }
}

void sp_out_drop(sprout_mesh *m)
{
    sp_out_forget(m);
    for (int k = 0; k < SP_NOUT_EL; k++) {
        free(m->out[k]);
        m->out[k] = NULL;
        m->out_zero[k] = 0;
    }
}

static void free_outputs(sprout_mesh *m)
{
    sp_out_drop(m);
    free(m->out_u);
    m->out_u = NULL;
}

void sprout_mesh_destroy(sprout_mesh **pm)
{
    if (!pm || !*pm)
        return;
    sprout_mesh *m = *pm;
    free(m->x);
    free(m->x0);
    free(m->conn);
    free(m->surf);
    free(m->on_surface);
    for (int i = 0; i < m->nfields; i++) {
        free(m->fields[i].v);
        free(m->fields[i].prod);
        free(m->fields[i].clamp);
    }
    free(m->fields);
    for (int i = 0; i < m->nsets; i++) {
        free(m->sets[i].name);
        free(m->sets[i].verts);
    }
    free(m->sets);
    for (int i = 0; i < m->nesets; i++) {
        free(m->esets[i].name);
        free(m->esets[i].verts);
    }
    free(m->esets);
    free(m->fixed);
    free(m->young);
    free(m->resid);
    free_outputs(m);
    free(m);
    *pm = NULL;
}

void sprout_mesh_reset(sprout_mesh *m)
{
    if (!m)
        return;
    memcpy(m->x, m->x0, (size_t)3 * m->nv * sizeof *m->x);
    memset(m->resid, 0, (size_t)SP_RESID_N * m->ne * sp_element_nqp(m->type) * sizeof *m->resid);
    free_outputs(m);
    m->t = 0;
    m->step = 0;
}

int sp_mesh_create(sprout_ctx *ctx, int type, int nv, double *x, int ne, int *conn,
                   sprout_mesh **out)
{
    *out = NULL;
    int rc = SPROUT_OK;
    sprout_mesh *m = sp_calloc(1, sizeof *m);
    if (!m) {
        free(x);
        free(conn);
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory creating mesh");
    }
    static _Atomic unsigned long next_serial = 1;
    m->serial = next_serial++;
    m->type = type;
    m->nv = nv;
    m->ne = ne;
    m->x = x;
    m->conn = conn;
    if ((rc = sp_mesh_validate(ctx, type, nv, x, ne, conn, NULL)))
        goto fail;
    m->x0 = sp_malloc((size_t)3 * nv * sizeof *m->x0);
    m->resid = sp_calloc((size_t)SP_RESID_N * ne * sp_element_nqp(type), sizeof *m->resid);
    if (!m->x0 || !m->resid) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory creating mesh");
        goto fail;
    }
    memcpy(m->x0, x, (size_t)3 * nv * sizeof *x);
    for (int i = 0; i < SP_F_NROLES; i++) {
        int idx;
        if ((rc = sprout_field_add(ctx, m, ROLE_NAMES[i], &idx)))
            goto fail;
    }
    if ((rc = sp_mesh_build_topology(ctx, m)))
        goto fail;
    for (int e = 0; e < ne; e++)
        for (int a = 0; a < type; a++)
            for (int b = a + 1; b < type; b++) {
                double l = sqrt(dist2(&x[3 * conn[type * e + a]], &x[3 * conn[type * e + b]]));
                m->initial_max_edge = l > m->initial_max_edge ? l : m->initial_max_edge;
            }
    *out = m;
    return SPROUT_OK;
fail:
    sprout_mesh_destroy(&m);
    return rc;
}

int sprout_mesh_from_arrays(sprout_ctx *ctx, int type, int nv, const double *xyz, int ne,
                            const int *conn, sprout_mesh **out)
{
    if (out)
        *out = NULL;
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, out);
    SP_CHECK(ctx, type == SPROUT_T4 || type == SPROUT_P6,
             "type %d is neither SPROUT_T4 (4) nor SPROUT_P6 (6)", type);
    SP_CHECK(ctx, nv >= 0, "nv %d is negative", nv);
    SP_CHECK(ctx, ne >= 0, "ne %d is negative", ne);
    SP_CHECK(ctx, xyz || nv == 0, "xyz is NULL (nv %d)", nv);
    SP_CHECK(ctx, conn || ne == 0, "conn is NULL (ne %d)", ne);
    *out = NULL;
    if (nv <= 0 || ne <= 0 || !xyz || !conn)
        return sp_error(ctx, SPROUT_EINVAL, "mesh_from_arrays: empty mesh");
    if (type != SPROUT_T4 && type != SPROUT_P6)
        return sp_error(ctx, SPROUT_EINVAL, "unknown element type %d", type);
    double *x = sp_malloc((size_t)3 * nv * sizeof *x);
    int *c = sp_malloc((size_t)type * ne * sizeof *c);
    if (!x || !c) {
        free(x);
        free(c);
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory creating mesh");
    }
    memcpy(x, xyz, (size_t)3 * nv * sizeof *x);
    memcpy(c, conn, (size_t)type * ne * sizeof *c);
    return sp_mesh_create(ctx, type, nv, x, ne, c, out);
}

int sprout_mesh_type(const sprout_mesh *m) { return m ? m->type : 0; }
int sprout_mesh_num_vertices(const sprout_mesh *m) { return m ? m->nv : 0; }
int sprout_mesh_num_elements(const sprout_mesh *m) { return m ? m->ne : 0; }
const double *sprout_mesh_positions(const sprout_mesh *m) { return m ? m->x : NULL; }
const double *sprout_mesh_initial_positions(const sprout_mesh *m) { return m ? m->x0 : NULL; }
const int *sprout_mesh_elements(const sprout_mesh *m) { return m ? m->conn : NULL; }
int sprout_mesh_vertex_on_surface(const sprout_mesh *m, int i)
{
    return m && i >= 0 && i < m->nv && m->on_surface[i];
}
double sprout_mesh_time(const sprout_mesh *m) { return m ? m->t : NAN; }
int sprout_mesh_step_number(const sprout_mesh *m) { return m ? m->step : -1; }

double sprout_mesh_element_volume(const sprout_mesh *m, int e)
{
    if (!m || e < 0 || e >= m->ne)
        return NAN;
    return sp_element_volume(m, e);
}

double sprout_mesh_element_quality(const sprout_mesh *m, int e)
{
    if (!m || e < 0 || e >= m->ne)
        return NAN;
    if (m->type != SPROUT_T4)
        return sp_element_quality(m, e);
    const int *c = &m->conn[4 * e];
    return sp_tet_quality(&m->x[3 * c[0]], &m->x[3 * c[1]], &m->x[3 * c[2]], &m->x[3 * c[3]]);
}

static void face_normal(const double *a, const double *b, const double *c, double n[3])
{
    double u[3], v[3];
    for (int i = 0; i < 3; i++) {
        u[i] = b[i] - a[i];
        v[i] = c[i] - a[i];
    }
    n[0] = u[1] * v[2] - u[2] * v[1];
    n[1] = u[2] * v[0] - u[0] * v[2];
    n[2] = u[0] * v[1] - u[1] * v[0];
    double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (int i = 0; i < 3; i++)
        n[i] /= l > 0 ? l : 1;
}

void sprout_mesh_dihedral_range(const sprout_mesh *m, double *min_deg, double *max_deg)
{
    if (!m) {
        if (min_deg)
            *min_deg = NAN;
        if (max_deg)
            *max_deg = NAN;
        return;
    }
    /* a prism mesh has no tetrahedra to measure */
    double lo = m->type == SPROUT_T4 ? 180 : NAN, hi = m->type == SPROUT_T4 ? 0 : NAN;
    for (int e = 0; m->type == SPROUT_T4 && e < m->ne; e++) {
        const int *c = &m->conn[4 * e];
        double n[4][3];
        for (int k = 0; k < 4; k++)
            face_normal(&m->x[3 * c[TET_FACE[k][0]]], &m->x[3 * c[TET_FACE[k][1]]],
                        &m->x[3 * c[TET_FACE[k][2]]], n[k]);
        /* the dihedral angle at the edge shared by faces i and j is
         * pi minus the angle between their outward normals */
        for (int i = 0; i < 4; i++)
            for (int j = i + 1; j < 4; j++) {
                double d = n[i][0] * n[j][0] + n[i][1] * n[j][1] + n[i][2] * n[j][2];
                d = d > 1 ? 1 : d < -1 ? -1 : d;
                double ang = 180.0 - acos(d) * 180.0 / M_PI;
                lo = ang < lo ? ang : lo;
                hi = ang > hi ? ang : hi;
            }
    }
    if (min_deg)
        *min_deg = lo;
    if (max_deg)
        *max_deg = hi;
}

/* ------------------------------------------------------------- sets */

/* Room for set number n in an array of sets that only ever grows by one:
 * its capacity is the smallest power of two >= n (so adding n sets copies
 * O(n) in all, however realloc behaves). */
static int sets_room(sp_set **sets, int n)
{
    if (n & (n - 1)) /* not a power of two: below capacity */
        return 0;
    sp_set *s = sp_realloc(*sets, (size_t)(n ? 2 * n : 1) * sizeof *s);
    if (!s)
        return -1;
    *sets = s;
    return 0;
}

int sp_mesh_add_set(sprout_ctx *ctx, sprout_mesh *m, const char *name, int n, const int *verts)
{
    if (sets_room(&m->sets, m->nsets))
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory adding vertex set");
    sp_set *s;
    s = &m->sets[m->nsets];
    s->name = strdup(name);
    s->verts = sp_malloc((size_t)(n > 0 ? n : 1) * sizeof *s->verts);
    if (!s->name || !s->verts) {
        free(s->name);
        free(s->verts);
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory adding vertex set");
    }
    s->n = n;
    memcpy(s->verts, verts, (size_t)n * sizeof *verts);
    m->nsets++;
    return SPROUT_OK;
}

int sprout_mesh_num_sets(const sprout_mesh *m) { return m ? m->nsets : 0; }
const char *sprout_mesh_set_name(const sprout_mesh *m, int s)
{
    return m && s >= 0 && s < m->nsets ? m->sets[s].name : NULL;
}

int sprout_mesh_set_vertices(sprout_ctx *ctx, const sprout_mesh *m, const char *name, int *n,
                             const int **verts)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, m);
    SP_CHECK_PTR(ctx, name);
    SP_CHECK_PTR(ctx, n);
    SP_CHECK_PTR(ctx, verts);
    for (int i = 0; i < m->nsets; i++)
        if (strcmp(m->sets[i].name, name) == 0) {
            *n = m->sets[i].n;
            *verts = m->sets[i].verts;
            return SPROUT_OK;
        }
    return sp_error(ctx, SPROUT_EINVAL, "no vertex set named '%s' in the mesh (it has %d)", name,
                    m->nsets);
}

static int cmp_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

int sp_mesh_add_element_set(sprout_ctx *ctx, sprout_mesh *m, const char *name, int n,
                            const int *elems)
{
    if (n < 0)
        return sp_error(ctx, SPROUT_EINVAL, "element set '%s': negative size %d", name, n);
    for (int i = 0; i < n; i++)
        if (elems[i] < 0 || elems[i] >= m->ne)
            return sp_error(ctx, SPROUT_EINVAL,
                            "element set '%s': element %d out of range (mesh has %d)", name,
                            elems[i], m->ne);
    if (sets_room(&m->esets, m->nesets))
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory adding element set");
    sp_set *s;
    s = &m->esets[m->nesets];
    s->name = strdup(name);
    s->verts = sp_malloc((size_t)(n > 0 ? n : 1) * sizeof *s->verts);
    if (!s->name || !s->verts) {
        free(s->name);
        free(s->verts);
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory adding element set");
    }
    if (n > 0)
        memcpy(s->verts, elems, (size_t)n * sizeof *elems);
    qsort(s->verts, (size_t)n, sizeof *s->verts, cmp_int);
    int u = 0;
    for (int i = 0; i < n; i++)
        if (u == 0 || s->verts[i] != s->verts[u - 1])
            s->verts[u++] = s->verts[i];
    s->n = u;
    m->nesets++;
    return SPROUT_OK;
}

int sprout_mesh_num_element_sets(const sprout_mesh *m) { return m ? m->nesets : 0; }
const char *sprout_mesh_element_set_name(const sprout_mesh *m, int s)
{
    return m && s >= 0 && s < m->nesets ? m->esets[s].name : NULL;
}

int sprout_mesh_element_set(sprout_ctx *ctx, const sprout_mesh *m, const char *name, int *n,
                            const int **elems)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, m);
    SP_CHECK_PTR(ctx, name);
    SP_CHECK_PTR(ctx, n);
    SP_CHECK_PTR(ctx, elems);
    for (int i = 0; i < m->nesets; i++)
        if (strcmp(m->esets[i].name, name) == 0) {
            *n = m->esets[i].n;
            *elems = m->esets[i].verts;
            return SPROUT_OK;
        }
    return sp_error(ctx, SPROUT_EINVAL, "no element set named '%s' in the mesh (it has %d)",
                    name, m->nesets);
}

/* ------------------------------------------------- constraints, material */

int sprout_mesh_fix(sprout_ctx *ctx, sprout_mesh *m, int v, int mask)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, m);
    SP_CHECK_INDEX(ctx, v, m->nv, "vertex");
    if (v < 0 || v >= m->nv)
        return sp_error(ctx, SPROUT_EINVAL, "fix: vertex %d out of range (mesh has %d)", v, m->nv);
    if (mask < 0 || mask > 7)
        return sp_error(ctx, SPROUT_EINVAL, "fix: axis mask %d out of range 0..7", mask);
    if (!m->fixed && !(m->fixed = sp_calloc((size_t)m->nv, 1)))
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory");
    m->fixed[v] = (unsigned char)mask;
    m->nfixed = 0;
    for (int i = 0; i < m->nv; i++)
        for (int k = 0; k < 3; k++)
            m->nfixed += (m->fixed[i] >> k) & 1;
    return SPROUT_OK;
}

int sprout_mesh_set_element_young(sprout_ctx *ctx, sprout_mesh *m, int e, double E)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, m);
    SP_CHECK_INDEX(ctx, e, m->ne, "element");
    if (e < 0 || e >= m->ne)
        return sp_error(ctx, SPROUT_EINVAL, "element %d out of range (mesh has %d)", e, m->ne);
    if (!(E > 0) || !isfinite(E))
        return sp_error(ctx, SPROUT_EINVAL, "element %d: Young's modulus must be positive (got %g)", e, E);
    if (!m->young) {
        if (!(m->young = sp_malloc((size_t)m->ne * sizeof *m->young)))
            return sp_error(ctx, SPROUT_ENOMEM, "out of memory");
        for (int i = 0; i < m->ne; i++)
            m->young[i] = NAN; /* NaN: use the option value */
    }
    m->young[e] = E;
    return SPROUT_OK;
}

/* the residual strain, 9 per quadrature point (made when first asked for;
 * the mesh belongs to one thread at a time, so filling its cache is safe) */
static const double *resid_full(sprout_mesh *m)
{
    if (m->resid_full)
        return m->resid_full;
    size_t np = (size_t)m->ne * (size_t)sp_element_nqp(m->type);
    double *v = sp_malloc(9 * np * sizeof *v + 1);
    if (!v)
        return NULL;
    SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) if (np >= SP_PAR_MIN))
    for (size_t p = 0; p < np; p++)
        sp_sym6_unpack(&m->resid[SP_RESID_N * p], &v[9 * p]);
    return m->resid_full = v;
}

_Static_assert(SPROUT_OUT_SPECIFIED_GROWTH == 0 && SPROUT_OUT_POLARITY2 + 1 == SP_NOUT_EL,
               "m->out is indexed by the outputs from specified growth to polarity2");
/* one of the outputs kept per element as floats (m->out) */
static int kept_output(enum sprout_output which)
{
    return (int)which >= SPROUT_OUT_SPECIFIED_GROWTH && (int)which < SP_NOUT_EL;
}

const double *sprout_mesh_output(const sprout_mesh *m, enum sprout_output which)
{
    if (!m)
        return NULL;
    if (which == SPROUT_OUT_RESIDUAL_STRAIN)
        return resid_full((sprout_mesh *)m);
    if (which == SPROUT_OUT_DISPLACEMENT_RATE)
        return m->out_u;
    if (!kept_output(which))
        return NULL;
    int k = (int)which, nc = sp_out_nc(k), w = sp_out_width(k);
    const float *src = m->out[k];
    if (m->out_full[k] || (!src && !m->out_zero[k]))
        return m->out_full[k];
    size_t ne = (size_t)m->ne;
    if (!src) /* all zeros, not stored */
        return ((sprout_mesh *)m)->out_full[k] = sp_calloc((size_t)nc * ne + 1, sizeof(double));
    /* the double copy the contract promises, made once per step; the mesh
     * belongs to one thread at a time, so filling its cache here is safe */
    double *v = sp_malloc((size_t)nc * ne * sizeof *v + 1);
    if (!v)
        return NULL;
    SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) if (ne >= SP_PAR_MIN))
    for (size_t e = 0; e < ne; e++)
        sp_out_unpack(k, &src[(size_t)w * e], &v[(size_t)nc * e]);
    ((sprout_mesh *)m)->out_full[k] = v;
    return v;
}

int sprout_mesh_output_element(const sprout_mesh *m, enum sprout_output which, int e,
                               double *out)
{
    if (!m || !out || e < 0 || e >= m->ne)
        return SPROUT_EMISUSE;
    int nq = sp_element_nqp(m->type);
    if (which == SPROUT_OUT_RESIDUAL_STRAIN) {
        for (int q = 0; q < nq; q++)
            sp_sym6_unpack(&m->resid[SP_RESID_N * ((size_t)nq * e + q)], &out[9 * q]);
        return SPROUT_OK;
    }
    if (!kept_output(which)) /* also the per-vertex displacement rate */
        return SPROUT_EMISUSE;
    const float *src = m->out[which];
    if (!src && m->out_zero[which]) {
        memset(out, 0, (size_t)sp_out_nc((int)which) * sizeof *out);
        return SPROUT_OK;
    }
    if (!src)
        return SPROUT_EINVAL;
    sp_out_unpack((int)which, &src[(size_t)sp_out_width((int)which) * (size_t)e], out);
    return SPROUT_OK;
}

/*
 * meshgen.c: built-in mesh generators.
 *
 *  - sprout_mesh_sheet / sprout_mesh_disc / sprout_mesh_extrude: one layer
 *    of prisms (P6) over a triangulated rectangle, a disc of concentric
 *    rings, or any triangle mesh; sprout_mesh_perturb: every vertex moved
 *    by a seeded, portable (splitmix64) random amount.
 *
 *  - sprout_mesh_cube / sprout_mesh_box: a structured grid of nx*ny*nz cells,
 *    each cut into 6 tetrahedra around its main diagonal (Kuhn/Freudenthal
 *    subdivision; every cell uses the same diagonal direction, so the mesh is
 *    conforming). Vertex (i,j,k) has index i + (nx+1)*(j + (ny+1)*k) (x runs
 *    fastest); the 6 tetrahedra of cell (i,j,k) are elements
 *    6*(i + nx*(j + ny*k)) .. +5.
 *
 *  - sprout_mesh_sphere: isosurface stuffing (Labelle & Shewchuk, "Isosurface
 *    stuffing: fast tetrahedral meshes with good dihedral angles", SIGGRAPH
 *    2007) on a body-centred cubic lattice of spacing h = radius/resolution:
 *      1. lattice vertices are labelled inside (+), outside (-) or on the
 *         sphere (0), exactly, in integer arithmetic;
 *      2. every lattice edge joining a + and a - vertex gets a cut point on
 *         the sphere;
 *      3. a lattice vertex closer to a cut point on one of its edges than
 *         alpha times that edge's length (alpha_long for the axis-parallel
 *         edges, alpha_short for the diagonal ones) is warped onto the
 *         nearest such cut point and becomes a 0 vertex; cut points on its
 *         edges disappear;
 *      4. every lattice tetrahedron with at least one + vertex is filled by
 *         a stencil chosen by its sign pattern (a whole tetrahedron, a
 *         corner tetrahedron, a pyramid or a prism). A quadrilateral that
 *         lies on a lattice face is split along the diagonal through its
 *         "preferred" lattice vertex (a fixed total order on vertices), so
 *         the two tetrahedra sharing the face split it the same way and
 *         every prism has an acyclic diagonal pattern; the one free
 *         quadrilateral (the surface quad of a two-plus-two prism) is split
 *         the way that gives better tetrahedra.
 *    Points on the sphere are placed at radius * p/|p|, so |x| = radius to
 *    round-off. Everything is deterministic.
 *    See docs/meshes.md for the measured sizes and dihedral angles.
 */
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"
#include "memory.h"

/* ------------------------------------------------------------ small helpers */

static double mg_vol(const double *a, const double *b, const double *c, const double *d)
{
    double u[3], v[3], w[3];
    for (int k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        v[k] = c[k] - a[k];
        w[k] = d[k] - a[k];
    }
    return (u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
            u[2] * (v[0] * w[1] - v[1] * w[0])) /
           6.0;
}

/* Mean-ratio quality (1 for the regular tetrahedron), sign of the volume. */
static double mg_quality(const double *a, const double *b, const double *c, const double *d)
{
    const double *p[4] = {a, b, c, d};
    double s = 0;
    for (int i = 0; i < 4; i++)
        for (int j = i + 1; j < 4; j++)
            for (int k = 0; k < 3; k++) {
                double t = p[i][k] - p[j][k];
                s += t * t;
            }
    double v = mg_vol(a, b, c, d);
    if (s <= 0) return 0;
    double q = 12.0 * cbrt(9.0 * v * v) / s;
    return v < 0 ? -q : q;
}

/* Make the tetrahedron t positively oriented (swap its last two vertices). */
static void mg_orient(const double *x, int *t)
{
    if (mg_vol(x + 3 * t[0], x + 3 * t[1], x + 3 * t[2], x + 3 * t[3]) < 0) {
        int s = t[2];
        t[2] = t[3];
        t[3] = s;
    }
}

/* ---------------------------------------------------------------- cube, box */

int sprout_mesh_box(sprout_ctx *ctx, const double half[3], const int n[3],
                    sprout_mesh **out)
{
    if (out)
        *out = NULL;
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, out);
    SP_CHECK_PTR(ctx, half);
    SP_CHECK_PTR(ctx, n);
    for (int a = 0; a < 3; a++) {
        if (!(half[a] > 0) || !isfinite(half[a]))
            return sp_error(ctx, SPROUT_EINVAL,
                            "box: half-extent %c must be positive and finite (got %g)",
                            "xyz"[a], half[a]);
        if (n[a] < 1)
            return sp_error(ctx, SPROUT_EINVAL, "box: divisions along %c must be >= 1 (got %d)",
                            "xyz"[a], n[a]);
    }
    const int nx = n[0], ny = n[1], nz = n[2];
    double nvd = (double)(nx + 1.0) * (ny + 1.0) * (nz + 1.0);
    double ned = 6.0 * nx * (double)ny * nz;
    if (nvd > SP_MESH_MAX_VERTICES || ned > (double)sp_mesh_max_elements(SPROUT_T4))
        return sp_error(ctx, SPROUT_EINVAL,
                        "box: %d x %d x %d cells is too many (%.0f vertices, %.0f tetrahedra; at "
                        "most %d and %lld)",
                        nx, ny, nz, nvd, ned, SP_MESH_MAX_VERTICES,
                        sp_mesh_max_elements(SPROUT_T4));
    int nv = (int)nvd, ne = (int)ned;
    double *x = sp_malloc(sizeof *x * 3 * (size_t)nv);
    int *conn = sp_malloc(sizeof *conn * 4 * (size_t)ne);
    if (!x || !conn) {
        free(x);
        free(conn);
        return sp_error(ctx, SPROUT_ENOMEM, "box: out of memory (%d vertices)", nv);
    }
#define BOXV(i, j, k) ((i) + (nx + 1) * ((j) + (ny + 1) * (k)))
    for (int k = 0; k <= nz; k++)
        for (int j = 0; j <= ny; j++)
            for (int i = 0; i <= nx; i++) {
                double *p = x + 3 * (size_t)BOXV(i, j, k);
                /* exact end points: -a at 0, +a at n */
                p[0] = half[0] * (2.0 * i - nx) / nx;
                p[1] = half[1] * (2.0 * j - ny) / ny;
                p[2] = half[2] * (2.0 * k - nz) / nz;
            }
    /* The 6 permutations of the axes: the path 000 -> e_p0 -> e_p0+e_p1 -> 111. */
    static const int perm[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                   {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
    int *t = conn;
    for (int k = 0; k < nz; k++)
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++)
                for (int p = 0; p < 6; p++) {
                    int c[3] = {i, j, k};
                    t[0] = BOXV(c[0], c[1], c[2]);
                    for (int s = 0; s < 3; s++) {
                        c[perm[p][s]]++;
                        t[s + 1] = BOXV(c[0], c[1], c[2]);
                    }
                    mg_orient(x, t);
                    t += 4;
                }
#undef BOXV
    return sp_mesh_create(ctx, SPROUT_T4, nv, x, ne, conn, out);
}

int sprout_mesh_cube(sprout_ctx *ctx, double semidiameter, int divisions, sprout_mesh **out)
{
    if (out)
        *out = NULL;
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, out);
    if (!(semidiameter > 0) || !isfinite(semidiameter))
        return sp_error(ctx, SPROUT_EINVAL,
                        "cube: semidiameter must be positive and finite (got %g)", semidiameter);
    if (divisions < 1)
        return sp_error(ctx, SPROUT_EINVAL, "cube: divisions must be >= 1 (got %d)", divisions);
    double half[3] = {semidiameter, semidiameter, semidiameter};
    int n[3] = {divisions, divisions, divisions};
    return sprout_mesh_box(ctx, half, n, out);
}

/* ------------------------------------------------------------------ sphere
 *
 * Lattice coordinates are integers in units of h/2: cube corners have all
 * coordinates even in [-2N, 2N], cube centres all odd in [-(2N-1), 2N-1].
 * The sphere has radius r = 2*resolution in these units.
 */

/* Warping thresholds (Labelle & Shewchuk's parameters). */
#define MG_ALPHA_LONG 0.24999
#define MG_ALPHA_SHORT 0.41189

typedef struct mg_lattice {
    int N;            /* corners i in [-N, N] (integer cube units) */
    int nc, nlat;     /* corner count, total lattice vertex count */
    long r2;          /* squared sphere radius in lattice units */
    double R;         /* radius in model units */
    signed char *sign; /* nlat labels: +1 inside, -1 outside, 0 on sphere */
    int *warp;        /* nlat: cut index the vertex was warped onto, or -1 */
    int *cut;         /* 7*nlat: cut index on the edge, or -1 */
    int ncut, capcut;
    double *cutx;     /* 3*ncut positions on the sphere */
} mg_lattice;

/* The 7 "forward" lattice edge directions: 3 long, 4 short. */
static const int mg_dir[7][3] = {{2, 0, 0}, {0, 2, 0}, {0, 0, 2}, {1, 1, 1},
                                 {1, 1, -1}, {1, -1, 1}, {1, -1, -1}};

static int mg_id(const mg_lattice *L, int I, int J, int K)
{
    int N = L->N;
    if ((I & 1) != (J & 1) || (I & 1) != (K & 1)) return -1;
    if (I & 1) {
        int m = 2 * N;
        if (I < -(m - 1) || I > m - 1 || J < -(m - 1) || J > m - 1 || K < -(m - 1) ||
            K > m - 1)
            return -1;
        int i = (I + m - 1) / 2, j = (J + m - 1) / 2, k = (K + m - 1) / 2;
        return L->nc + (i * m + j) * m + k;
    } else {
        int m = 2 * N + 1;
        if (I < -2 * N || I > 2 * N || J < -2 * N || J > 2 * N || K < -2 * N || K > 2 * N)
            return -1;
        int i = (I + 2 * N) / 2, j = (J + 2 * N) / 2, k = (K + 2 * N) / 2;
        return (i * m + j) * m + k;
    }
}

static void mg_coords(const mg_lattice *L, int id, int P[3])
{
    int N = L->N;
    if (id < L->nc) {
        int m = 2 * N + 1;
        P[2] = 2 * (id % m) - 2 * N;
        id /= m;
        P[1] = 2 * (id % m) - 2 * N;
        P[0] = 2 * (id / m) - 2 * N;
    } else {
        int m = 2 * N;
        id -= L->nc;
        P[2] = 2 * (id % m) - (m - 1);
        id /= m;
        P[1] = 2 * (id % m) - (m - 1);
        P[0] = 2 * (id / m) - (m - 1);
    }
}

/* Edge index of the lattice edge P-Q (Q a lattice neighbour of P), or -1. */
static int mg_edge(const mg_lattice *L, const int P[3], const int Q[3])
{
    int d[3] = {Q[0] - P[0], Q[1] - P[1], Q[2] - P[2]};
    for (int s = 0; s < 7; s++) {
        if (d[0] == mg_dir[s][0] && d[1] == mg_dir[s][1] && d[2] == mg_dir[s][2]) {
            int id = mg_id(L, P[0], P[1], P[2]);
            return id < 0 ? -1 : 7 * id + s;
        }
        if (d[0] == -mg_dir[s][0] && d[1] == -mg_dir[s][1] && d[2] == -mg_dir[s][2]) {
            int id = mg_id(L, Q[0], Q[1], Q[2]);
            return id < 0 ? -1 : 7 * id + s;
        }
    }
    return -1;
}

/* Position of a lattice vertex in model units; on-sphere vertices exactly. */
static void mg_position(const mg_lattice *L, int id, double out[3])
{
    if (L->warp[id] >= 0) {
        memcpy(out, L->cutx + 3 * L->warp[id], 3 * sizeof(double));
        return;
    }
    int P[3];
    mg_coords(L, id, P);
    double r = sqrt((double)L->r2);
    if (L->sign[id] == 0) {
        double n = sqrt((double)P[0] * P[0] + (double)P[1] * P[1] + (double)P[2] * P[2]);
        for (int k = 0; k < 3; k++) out[k] = L->R * (P[k] / n);
    } else {
        for (int k = 0; k < 3; k++) out[k] = L->R * (P[k] / r);
    }
}

typedef struct mg_out {
    int ne, cap;
    int *conn; /* 4*ne, vertices: lattice id, or nlat + cut index */
} mg_out;

static int mg_emit(mg_out *o, int a, int b, int c, int d)
{
    if (o->ne == o->cap) {
        int cap = o->cap ? 2 * o->cap : 4096;
        if (cap > INT_MAX / 4) return -1;
        int *p = sp_realloc(o->conn, sizeof *p * 4 * (size_t)cap);
        if (!p) return -1;
        o->conn = p;
        o->cap = cap;
    }
    int *t = o->conn + 4 * (size_t)o->ne++;
    t[0] = a;
    t[1] = b;
    t[2] = c;
    t[3] = d;
    return 0;
}

/* Position of a stencil vertex (lattice id or nlat + cut index). */
static void mg_vpos(const mg_lattice *L, int v, double out[3])
{
    if (v >= L->nlat)
        memcpy(out, L->cutx + 3 * (v - L->nlat), 3 * sizeof(double));
    else
        mg_position(L, v, out);
}

static double mg_tq(const mg_lattice *L, int a, int b, int c, int d)
{
    double pa[3], pb[3], pc[3], pd[3];
    mg_vpos(L, a, pa);
    mg_vpos(L, b, pb);
    mg_vpos(L, c, pc);
    mg_vpos(L, d, pd);
    return fabs(mg_quality(pa, pb, pc, pd));
}

/* The preferred of two lattice vertices: the quadrilateral diagonal on a
 * lattice face goes through it. A total order, the same for every tet. */
static int mg_pref(const mg_lattice *L, int a, int b)
{
    return a < b ? a : b;
}

/* Prism with triangles t[0..2], b[0..2] and vertical edges t[i]-b[i].
 * d[i] is the diagonal of the quad (t_i, t_i+1, b_i+1, b_i): 0 for
 * t_i-b_i+1, 1 for t_i+1-b_i. The pattern must be acyclic. */
static int mg_prism(mg_out *o, const int t[3], const int b[3], const int d[3])
{
    for (int i = 0; i < 3; i++) {
        int prev = (i + 2) % 3, j = (i + 1) % 3, j1 = (i + 2) % 3;
        /* does t_i carry both of its quads' diagonals? */
        int top = (d[i] == 0 && d[prev] == 1);
        int bot = (d[i] == 1 && d[prev] == 0);
        if (!top && !bot) continue;
        int apex = top ? t[i] : b[i];
        if (top) {
            if (mg_emit(o, t[i], b[0], b[1], b[2])) return -1;
        } else {
            if (mg_emit(o, b[i], t[0], t[1], t[2])) return -1;
        }
        /* pyramid over the opposite quad j: (t_j, t_j1, b_j1, b_j) */
        if (d[j] == 0) {
            if (mg_emit(o, apex, t[j], t[j1], b[j1]) || mg_emit(o, apex, t[j], b[j1], b[j]))
                return -1;
        } else {
            if (mg_emit(o, apex, t[j], t[j1], b[j]) || mg_emit(o, apex, t[j1], b[j1], b[j]))
                return -1;
        }
        return 0;
    }
    return -2; /* cyclic: cannot happen with the rules used here */
}

/* Cut vertex (as stencil vertex) on the lattice edge between ids p and q. */
static int mg_cutv(const mg_lattice *L, int p, int q)
{
    int P[3], Q[3];
    mg_coords(L, p, P);
    mg_coords(L, q, Q);
    int e = mg_edge(L, P, Q);
    if (e < 0 || L->cut[e] < 0) return -1;
    return L->nlat + L->cut[e];
}

/* Fill one lattice tetrahedron by its stencil. */
static int mg_stencil(const mg_lattice *L, mg_out *o, const int v[4])
{
    int pos[4], neg[4], zer[4], np = 0, nn = 0, nz = 0;
    for (int k = 0; k < 4; k++) {
        int s = L->sign[v[k]];
        if (s > 0)
            pos[np++] = v[k];
        else if (s < 0)
            neg[nn++] = v[k];
        else
            zer[nz++] = v[k];
    }
    if (np == 0) return 0;
    if (nn == 0) return mg_emit(o, v[0], v[1], v[2], v[3]);
    if (np == 1) {
        int w[4], k = 0;
        w[k++] = pos[0];
        for (int i = 0; i < nz; i++) w[k++] = zer[i];
        for (int i = 0; i < nn; i++) {
            int c = mg_cutv(L, pos[0], neg[i]);
            if (c < 0) return -3;
            w[k++] = c;
        }
        return mg_emit(o, w[0], w[1], w[2], w[3]);
    }
    if (np == 2 && nn == 1) {
        /* pyramid: apex zer[0], base (a, b, c_by, c_ay) on face a b y */
        int a = pos[0], b = pos[1], y = neg[0];
        int cay = mg_cutv(L, a, y), cby = mg_cutv(L, b, y);
        if (cay < 0 || cby < 0) return -3;
        int z = zer[0];
        if (mg_pref(L, a, b) == a)
            return mg_emit(o, z, a, b, cby) || mg_emit(o, z, a, cby, cay) ? -1 : 0;
        return mg_emit(o, z, a, b, cay) || mg_emit(o, z, b, cby, cay) ? -1 : 0;
    }
    if (np == 2 && nn == 2) {
        int a = pos[0], b = pos[1], xx = neg[0], y = neg[1];
        int cax = mg_cutv(L, a, xx), cay = mg_cutv(L, a, y);
        int cbx = mg_cutv(L, b, xx), cby = mg_cutv(L, b, y);
        if (cax < 0 || cay < 0 || cbx < 0 || cby < 0) return -3;
        int t[3] = {a, cax, cay}, bb[3] = {b, cbx, cby}, d[3];
        int pa = mg_pref(L, a, b) == a;
        d[0] = pa ? 0 : 1; /* quad 0 (a, c_ax, c_bx, b): a-c_bx or c_ax-b */
        d[2] = pa ? 1 : 0; /* quad 2 (c_ay, a, b, c_by): a-c_by or c_ay-b */
        /* quad 1 is the surface quad (c_ax, c_ay, c_by, c_bx): free; both
         * choices are acyclic since d[0] != d[2]. Take the better one. */
        double best = -1;
        int bestd = 0;
        for (int c = 0; c < 2; c++) {
            mg_out tmp = {0, 0, NULL};
            d[1] = c;
            int rc = mg_prism(&tmp, t, bb, d);
            double q = 2;
            for (int e = 0; rc == 0 && e < tmp.ne; e++) {
                const int *tt = tmp.conn + 4 * e;
                double qq = mg_tq(L, tt[0], tt[1], tt[2], tt[3]);
                if (qq < q) q = qq;
            }
            free(tmp.conn);
            if (rc == -1) return -1;
            if (rc == 0 && q > best) {
                best = q;
                bestd = c;
            }
        }
        d[1] = bestd;
        return mg_prism(o, t, bb, d);
    }
    if (np == 3 && nn == 1) {
        int y = neg[0];
        int t[3] = {pos[0], pos[1], pos[2]}, bb[3], d[3];
        for (int i = 0; i < 3; i++) {
            bb[i] = mg_cutv(L, t[i], y);
            if (bb[i] < 0) return -3;
        }
        for (int i = 0; i < 3; i++) {
            int j = (i + 1) % 3;
            d[i] = mg_pref(L, t[i], t[j]) == t[i] ? 0 : 1;
        }
        return mg_prism(o, t, bb, d);
    }
    return -3; /* np == 1 handled above; no other pattern has np > 0, nn > 0 */
}

/* Cut point on the edge P -> P + D: the root t in (0,1) of |P + tD| = r. */
static void mg_cut_point(const mg_lattice *L, const int P[3], const int D[3], double *t,
                         double x[3])
{
    double a = 0, b = 0, c = -(double)L->r2;
    for (int k = 0; k < 3; k++) {
        a += (double)D[k] * D[k];
        b += (double)P[k] * D[k];
        c += (double)P[k] * P[k];
    }
    double disc = b * b - a * c;
    if (disc < 0) disc = 0;
    double s = sqrt(disc);
    /* numerically stable pair of roots */
    double q = -(b + (b >= 0 ? s : -s));
    double r1 = q / a, r2 = q != 0 ? c / q : r1;
    double tt = (r1 >= 0 && r1 <= 1) ? r1 : r2;
    if (tt < 0) tt = 0;
    if (tt > 1) tt = 1;
    double y[3], n = 0;
    for (int k = 0; k < 3; k++) {
        y[k] = P[k] + tt * D[k];
        n += y[k] * y[k];
    }
    n = sqrt(n);
    for (int k = 0; k < 3; k++) x[k] = L->R * (y[k] / n);
    *t = tt;
}

/* Whether the lattice of this resolution can be indexed with int (the edge
 * table has 7 entries per lattice vertex). */
static int mg_fits(int resolution)
{
    if (resolution > 100000) return 0;
    double N = resolution + 2.0;
    /* the lattice's edge slots are int indices; the tetrahedra of the
     * result are at most 7 (2 resolution)^3 (6.56 at resolution 10, 6.34
     * at 46), which must be a mesh sp_mesh_validate accepts: refused here,
     * before gigabytes are spent on a mesh that cannot be made */
    return 7.0 * (pow(2 * N + 1, 3) + pow(2 * N, 3)) <= INT_MAX &&
           7.0 * pow(2.0 * resolution, 3) <= (double)sp_mesh_max_elements(SPROUT_T4);
}

int sprout_mesh_sphere(sprout_ctx *ctx, double radius, int resolution, sprout_mesh **out)
{
    if (out)
        *out = NULL;
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, out);
    if (!(radius > 0) || !isfinite(radius))
        return sp_error(ctx, SPROUT_EINVAL, "sphere: radius must be positive and finite (got %g)",
                        radius);
    if (resolution < 1)
        return sp_error(ctx, SPROUT_EINVAL, "sphere: resolution must be >= 1 (got %d)",
                        resolution);
    if (!mg_fits(resolution)) {
        int maxres = 1;
        while (mg_fits(maxres + 1)) maxres++;
        return sp_error(ctx, SPROUT_EINVAL, "sphere: resolution %d is too large (at most %d)",
                        resolution, maxres);
    }

    mg_lattice L;
    memset(&L, 0, sizeof L);
    L.N = resolution + 2;
    L.R = radius;
    L.r2 = 4L * resolution * resolution;
    double ncd = pow(2.0 * L.N + 1, 3), nctr = pow(2.0 * L.N, 3);
    L.nc = (int)ncd;
    L.nlat = (int)(ncd + nctr);
    const int nlat = L.nlat;
    int rc = SPROUT_OK;
    mg_out o = {0, 0, NULL};
    double *bestd = NULL, *x = NULL;
    int *map = NULL, *conn = NULL;
    L.sign = sp_malloc((size_t)nlat);
    L.warp = sp_malloc(sizeof(int) * (size_t)nlat);
    L.cut = sp_malloc(sizeof(int) * 7 * (size_t)nlat);
    bestd = sp_malloc(sizeof(double) * (size_t)nlat);
    if (!L.sign || !L.warp || !L.cut || !bestd) goto nomem;

    /* 1. labels, exactly */
    for (int id = 0; id < nlat; id++) {
        int P[3];
        mg_coords(&L, id, P);
        long q = (long)P[0] * P[0] + (long)P[1] * P[1] + (long)P[2] * P[2];
        L.sign[id] = q < L.r2 ? 1 : q > L.r2 ? -1 : 0;
        L.warp[id] = -1;
        bestd[id] = HUGE_VAL;
    }

    /* 2. cut points, and 3. the nearest violating cut point of each vertex */
    for (int id = 0; id < nlat; id++) {
        int P[3];
        mg_coords(&L, id, P);
        for (int s = 0; s < 7; s++) {
            int e = 7 * id + s;
            L.cut[e] = -1;
            if (L.sign[id] == 0) continue;
            int Q[3] = {P[0] + mg_dir[s][0], P[1] + mg_dir[s][1], P[2] + mg_dir[s][2]};
            int qid = mg_id(&L, Q[0], Q[1], Q[2]);
            if (qid < 0 || L.sign[qid] == 0 || L.sign[qid] == L.sign[id]) continue;
            if (L.ncut == L.capcut) {
                int cap = L.capcut ? 2 * L.capcut : 4096;
                double *p = sp_realloc(L.cutx, sizeof(double) * 3 * (size_t)cap);
                if (!p) goto nomem;
                L.cutx = p;
                L.capcut = cap;
            }
            double t;
            mg_cut_point(&L, P, mg_dir[s], &t, L.cutx + 3 * (size_t)L.ncut);
            L.cut[e] = L.ncut;
            double len = s < 3 ? 2.0 : sqrt(3.0);
            double alpha = s < 3 ? MG_ALPHA_LONG : MG_ALPHA_SHORT;
            if (t < alpha && t * len < bestd[id]) {
                bestd[id] = t * len;
                L.warp[id] = L.ncut;
            }
            if (1 - t < alpha && (1 - t) * len < bestd[qid]) {
                bestd[qid] = (1 - t) * len;
                L.warp[qid] = L.ncut;
            }
            L.ncut++;
        }
    }
    free(bestd);
    bestd = NULL;
    /* warp: warped vertices lie on the sphere */
    for (int id = 0; id < nlat; id++)
        if (L.warp[id] >= 0) L.sign[id] = 0;

    /* 4. stencils over the lattice tetrahedra: for every pair of adjacent
     * cube centres C, C + 2e_a, the 4 edges of their shared face. */
    {
        int m = 2 * L.N;
        for (int I = -(m - 1); I <= m - 1; I += 2)
            for (int J = -(m - 1); J <= m - 1; J += 2)
                for (int K = -(m - 1); K <= m - 1; K += 2) {
                    int C[3] = {I, J, K};
                    int c1 = mg_id(&L, I, J, K);
                    for (int a = 0; a < 3; a++) {
                        int b = (a + 1) % 3, c = (a + 2) % 3;
                        int C2[3] = {C[0], C[1], C[2]};
                        C2[a] += 2;
                        int c2 = mg_id(&L, C2[0], C2[1], C2[2]);
                        if (c2 < 0) continue;
                        int F[3] = {C[0], C[1], C[2]};
                        F[a] += 1;
                        /* face corners F + sb e_b + sc e_c */
                        int cid[2][2];
                        for (int sb = 0; sb < 2; sb++)
                            for (int sc = 0; sc < 2; sc++) {
                                int G[3] = {F[0], F[1], F[2]};
                                G[b] += sb ? 1 : -1;
                                G[c] += sc ? 1 : -1;
                                cid[sb][sc] = mg_id(&L, G[0], G[1], G[2]);
                            }
                        int edges[4][2] = {{cid[0][0], cid[1][0]},
                                           {cid[0][1], cid[1][1]},
                                           {cid[0][0], cid[0][1]},
                                           {cid[1][0], cid[1][1]}};
                        for (int e = 0; e < 4; e++) {
                            int v[4] = {c1, c2, edges[e][0], edges[e][1]};
                            if (L.sign[v[0]] <= 0 && L.sign[v[1]] <= 0 &&
                                L.sign[v[2]] <= 0 && L.sign[v[3]] <= 0)
                                continue;
                            int r = mg_stencil(&L, &o, v);
                            if (r == -1) goto nomem;
                            if (r < 0) {
                                rc = sp_error(ctx, SPROUT_EMESH,
                                              "sphere: internal error: inconsistent stencil");
                                goto done;
                            }
                        }
                    }
                }
    }

    /* 5. compact the vertices: lattice vertices in lattice order, then cut
     * points in edge order; positions; orientation. */
    {
        size_t nmap = (size_t)nlat + (size_t)L.ncut;
        map = sp_malloc(sizeof(int) * nmap);
        if (!map) goto nomem;
        for (size_t i = 0; i < nmap; i++) map[i] = -1;
        for (size_t i = 0; i < 4 * (size_t)o.ne; i++) map[o.conn[i]] = 0;
        int nv = 0;
        for (size_t i = 0; i < nmap; i++)
            if (map[i] == 0) map[i] = nv++;
        x = sp_malloc(sizeof(double) * 3 * (size_t)(nv ? nv : 1));
        if (!x) goto nomem;
        for (size_t i = 0; i < nmap; i++)
            if (map[i] >= 0) mg_vpos(&L, (int)i, x + 3 * (size_t)map[i]);
        conn = o.conn;
        o.conn = NULL;
        for (size_t i = 0; i < 4 * (size_t)o.ne; i++) conn[i] = map[conn[i]];
        for (int e = 0; e < o.ne; e++) mg_orient(x, conn + 4 * (size_t)e);
        free(map);
        map = NULL;
        free(L.sign);
        free(L.warp);
        free(L.cut);
        free(L.cutx);
        return sp_mesh_create(ctx, SPROUT_T4, nv, x, o.ne, conn, out);
    }

nomem:
    rc = sp_error(ctx, SPROUT_ENOMEM, "sphere: out of memory (resolution %d)", resolution);
done:
    free(L.sign);
    free(L.warp);
    free(L.cut);
    free(L.cutx);
    free(bestd);
    free(o.conn);
    free(map);
    free(x);
    free(conn);
    return rc;
}

/* ------------------------------------------------------------ prism sheets
 *
 * One layer of prisms over a triangle mesh: vertex i of the surface gives
 * vertex i (bottom, x - n t/2) and nb + i (top, x + n t/2), n the unit
 * normal at the vertex (the area-weighted mean of its triangles' normals,
 * which follow the triangles' turn: (b - a) x (c - a)).
 */

int sp_mesh_extrude_at(sprout_ctx *ctx, const char *who, int nb, const double *xyz, int nt,
                       const int *tri, double thickness, sp_mesh_fault *fault, sprout_mesh **out)
{
    if (fault)
        fault->elem[0] = fault->elem[1] = fault->vert = -1;
    if (!(thickness > 0) || !isfinite(thickness))
        return sp_error(ctx, SPROUT_EINVAL, "%s: thickness must be positive and finite (got %g)",
                        who, thickness);
    if (nb < 3 || nt < 1)
        return sp_error(ctx, SPROUT_EINVAL, "%s: needs at least one triangle (got %d vertices, "
                        "%d triangles)", who, nb, nt);
    if (nb > INT_MAX / 2 - 1 || nt > INT_MAX / 6)
        return sp_error(ctx, SPROUT_EINVAL, "%s: %d vertices, %d triangles is too many", who, nb,
                        nt);
    for (int k = 0; k < 3 * nt; k++)
        if (tri[k] < 0 || tri[k] >= nb)
            return sp_error(ctx, SPROUT_EMESH,
                            "%s: triangle %d (0-based) refers to vertex %d, but there are %d", who,
                            k / 3, tri[k], nb);
    double *n = sp_calloc(3 * (size_t)nb, sizeof *n);
    double *x = sp_malloc(6 * (size_t)nb * sizeof *x);
    int *conn = sp_malloc(6 * (size_t)nt * sizeof *conn);
    if (!n || !x || !conn) {
        free(n);
        free(x);
        free(conn);
        return sp_error(ctx, SPROUT_ENOMEM, "%s: out of memory (%d triangles)", who, nt);
    }
    for (int t = 0; t < nt; t++) {
        const double *a = &xyz[3 * tri[3 * t]], *b = &xyz[3 * tri[3 * t + 1]],
                     *c = &xyz[3 * tri[3 * t + 2]];
        double u[3], v[3];
        for (int k = 0; k < 3; k++)
            u[k] = b[k] - a[k], v[k] = c[k] - a[k];
        double fn[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                        u[0] * v[1] - u[1] * v[0]};
        for (int j = 0; j < 3; j++)
            for (int k = 0; k < 3; k++)
                n[3 * tri[3 * t + j] + k] += fn[k];
        for (int j = 0; j < 3; j++) {
            conn[6 * t + j] = tri[3 * t + j];
            conn[6 * t + 3 + j] = tri[3 * t + j] + nb;
        }
    }
    for (int i = 0; i < nb; i++) {
        double *ni = &n[3 * i], l = sqrt(ni[0] * ni[0] + ni[1] * ni[1] + ni[2] * ni[2]);
        if (!(l > 0) || !isfinite(l)) {
            free(n);
            free(x);
            free(conn);
            if (fault)
                fault->vert = i;
            return sp_error(ctx, SPROUT_EMESH,
                            "%s: vertex %d (0-based) has no normal (it is in no triangle, or its "
                            "triangles cancel)", who, i);
        }
        for (int k = 0; k < 3; k++) {
            x[3 * i + k] = xyz[3 * i + k] - 0.5 * thickness * ni[k] / l;
            x[3 * (nb + i) + k] = xyz[3 * i + k] + 0.5 * thickness * ni[k] / l;
        }
    }
    free(n);
    /* validated here when the caller wants to know the element (the
     * Gmsh reader names its line); sp_mesh_create checks again */
    if (fault && sp_mesh_validate(ctx, SPROUT_P6, 2 * nb, x, nt, conn, fault)) {
        free(x);
        free(conn);
        return ctx->errcode;
    }
    return sp_mesh_create(ctx, SPROUT_P6, 2 * nb, x, nt, conn, out);
}

static int mg_extrude(sprout_ctx *ctx, const char *who, int nb, const double *xyz, int nt,
                      const int *tri, double thickness, sprout_mesh **out)
{
    return sp_mesh_extrude_at(ctx, who, nb, xyz, nt, tri, thickness, NULL, out);
}

int sprout_mesh_extrude(sprout_ctx *ctx, int nv, const double *xyz, int nt, const int *tri,
                        double thickness, sprout_mesh **out)
{
    if (out)
        *out = NULL;
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, out);
    SP_CHECK(ctx, nv >= 0, "nv %d is negative", nv);
    SP_CHECK(ctx, nt >= 0, "nt %d is negative", nt);
    SP_CHECK(ctx, xyz || nv == 0, "xyz is NULL (nv %d)", nv);
    SP_CHECK(ctx, tri || nt == 0, "tri is NULL (nt %d)", nt);
    for (int i = 0; i < 3 * nv; i++)
        if (!isfinite(xyz[i]))
            return sp_error(ctx, SPROUT_ENAN, "extrude: vertex %d (0-based) has a non-finite "
                            "coordinate", i / 3);
    return mg_extrude(ctx, "extrude", nv, xyz, nt, tri, thickness, out);
}

int sprout_mesh_sheet(sprout_ctx *ctx, double lx, double ly, double thickness, int nx, int ny,
                      sprout_mesh **out)
{
    if (out)
        *out = NULL;
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, out);
    if (!(lx > 0) || !isfinite(lx) || !(ly > 0) || !isfinite(ly))
        return sp_error(ctx, SPROUT_EINVAL,
                        "sheet: the sides must be positive and finite (got %g x %g)", lx, ly);
    if (nx < 1 || ny < 1)
        return sp_error(ctx, SPROUT_EINVAL, "sheet: divisions must be >= 1 (got %d x %d)", nx,
                        ny);
    if ((double)(nx + 1.0) * (ny + 1.0) > INT_MAX / 4 || 2.0 * nx * (double)ny > INT_MAX / 6)
        return sp_error(ctx, SPROUT_EINVAL, "sheet: %d x %d cells is too many", nx, ny);
    int nb = (nx + 1) * (ny + 1), nt = 2 * nx * ny;
    double *x = sp_malloc(3 * (size_t)nb * sizeof *x);
    int *tri = sp_malloc(3 * (size_t)nt * sizeof *tri);
    if (!x || !tri) {
        free(x);
        free(tri);
        return sp_error(ctx, SPROUT_ENOMEM, "sheet: out of memory (%d x %d cells)", nx, ny);
    }
    for (int j = 0; j <= ny; j++)
        for (int i = 0; i <= nx; i++) {
            double *p = &x[3 * (j * (nx + 1) + i)];
            p[0] = 0.5 * lx * (2.0 * i - nx) / nx;
            p[1] = 0.5 * ly * (2.0 * j - ny) / ny;
            p[2] = 0;
        }
    int *t = tri;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            int a = j * (nx + 1) + i, b = a + 1, d = a + nx + 1, c = d + 1;
            /* diagonals alternate, so the mesh has no preferred direction */
            int s[6] = {a, b, c, a, c, d};
            if ((i + j) % 2) {
                int o[6] = {a, b, d, b, c, d};
                memcpy(s, o, sizeof s);
            }
            memcpy(t, s, sizeof s);
            t += 6;
        }
    int rc = mg_extrude(ctx, "sheet", nb, x, nt, tri, thickness, out);
    free(x);
    free(tri);
    return rc;
}

int sprout_mesh_disc(sprout_ctx *ctx, double radius, double thickness, int resolution,
                     sprout_mesh **out)
{
    if (out)
        *out = NULL;
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, out);
    if (!(radius > 0) || !isfinite(radius))
        return sp_error(ctx, SPROUT_EINVAL, "disc: radius must be positive and finite (got %g)",
                        radius);
    if (resolution < 1 || resolution > 10000)
        return sp_error(ctx, SPROUT_EINVAL, "disc: resolution must be in 1..10000 (got %d)",
                        resolution);
    /* rings k = 1..n of 6k vertices at radius R k / n around the centre;
     * between rings k-1 and k, 6(2k-1) triangles */
    int n = resolution, nb = 1 + 3 * n * (n + 1), nt = 6 * n * n;
    double *x = sp_malloc(3 * (size_t)nb * sizeof *x);
    int *tri = sp_malloc(3 * (size_t)nt * sizeof *tri);
    if (!x || !tri) {
        free(x);
        free(tri);
        return sp_error(ctx, SPROUT_ENOMEM, "disc: out of memory (resolution %d)", n);
    }
    x[0] = x[1] = x[2] = 0;
    for (int k = 1; k <= n; k++) {
        int first = 1 + 3 * k * (k - 1);
        for (int j = 0; j < 6 * k; j++) {
            double a = 2 * M_PI * j / (6.0 * k), r = radius * k / n;
            double *p = &x[3 * (first + j)];
            p[0] = r * cos(a);
            p[1] = r * sin(a);
            p[2] = 0;
        }
    }
    int *t = tri;
    for (int k = 1; k <= n; k++) {
        int in0 = k == 1 ? 0 : 1 + 3 * (k - 1) * (k - 2), nin = k == 1 ? 1 : 6 * (k - 1);
        int out0 = 1 + 3 * k * (k - 1), nout = 6 * k;
        if (k == 1) {
            for (int j = 0; j < 6; j++, t += 3) {
                t[0] = 0;
                t[1] = out0 + j;
                t[2] = out0 + (j + 1) % 6;
            }
            continue;
        }
        /* walk both rings by angle: advance the one whose next vertex comes
         * first (compared exactly, in integers: (i+1)/nin vs (o+1)/nout) */
        int i = 0, o = 0;
        while (i < nin || o < nout) {
            int adv_out = o < nout && (i >= nin || (long)(o + 1) * nin <= (long)(i + 1) * nout);
            if (adv_out) {
                t[0] = in0 + i % nin;
                t[1] = out0 + o;
                t[2] = out0 + (o + 1) % nout;
                o++;
            } else {
                t[0] = in0 + i;
                t[1] = out0 + o % nout;
                t[2] = in0 + (i + 1) % nin;
                i++;
            }
            t += 3;
        }
    }
    int rc = mg_extrude(ctx, "disc", nb, x, nt, tri, thickness, out);
    free(x);
    free(tri);
    return rc;
}

/* splitmix64 (Steele, Lea and Flood): a portable stream, so a seed gives
 * the same mesh on every machine; a double in [0, 1) from its top 53 bits
 * (exact arithmetic from there on) */
static uint64_t mg_splitmix(uint64_t *s)
{
    uint64_t z = (*s += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

int sprout_mesh_perturb(sprout_ctx *ctx, const sprout_mesh *m, double amplitude,
                        unsigned long long seed, sprout_mesh **out)
{
    if (out)
        *out = NULL;
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, m);
    SP_CHECK_PTR(ctx, out);
    if (!(amplitude >= 0) || !isfinite(amplitude))
        return sp_error(ctx, SPROUT_EINVAL,
                        "perturb: amplitude must be >= 0 and finite (got %g)", amplitude);
    double *x = sp_malloc(3 * (size_t)m->nv * sizeof *x);
    int *conn = sp_malloc((size_t)m->type * m->ne * sizeof *conn);
    if (!x || !conn) {
        free(x);
        free(conn);
        return sp_error(ctx, SPROUT_ENOMEM, "perturb: out of memory");
    }
    uint64_t s = seed;
    for (int i = 0; i < 3 * m->nv; i++) {
        double r = (double)(mg_splitmix(&s) >> 11) * 0x1p-53; /* [0, 1) */
        x[i] = m->x[i] + amplitude * (2 * r - 1);
    }
    memcpy(conn, m->conn, (size_t)m->type * m->ne * sizeof *conn);
    int rc = sp_mesh_create(ctx, m->type, m->nv, x, m->ne, conn, out);
    if (rc) {
        char msg[sizeof ctx->errmsg];
        memcpy(msg, ctx->errmsg, sizeof msg);
        sp_error(ctx, rc, "perturb (amplitude %g, seed %llu): %s", amplitude, seed, msg);
    }
    return rc;
}

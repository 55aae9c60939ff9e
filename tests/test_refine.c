/*
 * test_refine.c: dynamic refinement and thin-element elision
 * (formulation step 9; docs/refinement.md).
 *  - validity after every operation: faces shared by at most two tets, the
 *    surface closed and 2-manifold with Euler characteristic 2, positive
 *    volumes, no duplicate elements, every vertex used;
 *  - the four templates alone on a single tet and inside a small mesh;
 *  - a seeded property test over random edge subsets of jittered cubes:
 *    reduction leaves only template patterns, interior splits conserve
 *    volume, a linear morphogen stays linear;
 *  - carried data: fields, clamps, fixed masks, sets, element data;
 *  - element sets through refinement, elision and a .msh round trip;
 *  - SPLIT_SCALE, refine_max_elements, P6 refusal;
 *  - butterfly vs midpoints on a sphere;
 *  - elision of deliberately flattened elements;
 *  - timing on a ~4k-vertex sphere.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>
#include <time.h>

#include "butterfly.h"
#include "check.h"
#include "internal.h"
#include "parallel.h"
#include "refine.h"
#include "solver.h"
#include "sprout.h"

static uint64_t rng = 0x9E3779B97F4A7C15ULL;
static double urand(void) /* xorshift64, fixed seed */
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static double total_volume(const sprout_mesh *m)
{
    double V = 0;
    for (int e = 0; e < m->ne; e++)
        V += sprout_mesh_element_volume(m, e);
    return V;
}

static int cmp4(const void *a, const void *b) { return memcmp(a, b, 4 * sizeof(int)); }
static int cmp3(const void *a, const void *b)
{
    const int *x = a, *y = b;
    for (int i = 0; i < 3; i++)
        if (x[i] != y[i])
            return x[i] < y[i] ? -1 : 1;
    return 0;
}
static void sortn(int *v, int n)
{
    for (int i = 1; i < n; i++)
        for (int j = i; j > 0 && v[j - 1] > v[j]; j--) {
            int t = v[j];
            v[j] = v[j - 1];
            v[j - 1] = t;
        }
}

/* Every check of a valid tetrahedral ball; returns the number of failures. */
static int validate(const sprout_mesh *m, const char *what)
{
    int bad = 0;
    /* volumes, distinct vertices, every vertex used */
    unsigned char *used = calloc((size_t)m->nv, 1);
    for (int e = 0; e < m->ne; e++) {
        const int *c = &m->conn[4 * e];
        double V = sprout_mesh_element_volume(m, e);
        if (!(V > 0)) {
            if (bad++ < 5)
                fprintf(stderr, "%s: element %d has volume %g\n", what, e, V);
        }
        for (int i = 0; i < 4; i++) {
            if (c[i] < 0 || c[i] >= m->nv) {
                bad++;
                continue;
            }
            used[c[i]] = 1;
            for (int j = i + 1; j < 4; j++)
                bad += c[i] == c[j];
        }
    }
    for (int i = 0; i < m->nv; i++)
        if (!used[i] && bad++ < 5)
            fprintf(stderr, "%s: vertex %d is in no element\n", what, i);
    free(used);
    /* no duplicate elements */
    int *s = malloc((size_t)4 * m->ne * sizeof *s);
    memcpy(s, m->conn, (size_t)4 * m->ne * sizeof *s);
    for (int e = 0; e < m->ne; e++)
        sortn(&s[4 * e], 4);
    qsort(s, (size_t)m->ne, 4 * sizeof *s, cmp4);
    for (int e = 1; e < m->ne; e++)
        if (memcmp(&s[4 * e - 4], &s[4 * e], 4 * sizeof *s) == 0 && bad++ < 5)
            fprintf(stderr, "%s: duplicate element\n", what);
    free(s);
    /* faces: each in one (surface) or two elements */
    static const int F[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
    int nf = 4 * m->ne, nsurf = 0;
    int *f = malloc((size_t)3 * nf * sizeof *f);
    for (int e = 0; e < m->ne; e++)
        for (int k = 0; k < 4; k++) {
            for (int j = 0; j < 3; j++)
                f[3 * (4 * e + k) + j] = m->conn[4 * e + F[k][j]];
            sortn(&f[3 * (4 * e + k)], 3);
        }
    qsort(f, (size_t)nf, 3 * sizeof *f, cmp3);
    for (int i = 0; i < nf;) {
        int j = i + 1;
        while (j < nf && cmp3(&f[3 * i], &f[3 * j]) == 0)
            j++;
        if (j - i > 2 && bad++ < 5)
            fprintf(stderr, "%s: a face is shared by %d elements\n", what, j - i);
        nsurf += j - i == 1;
        i = j;
    }
    free(f);
    if (nsurf != m->nsurf) {
        bad++;
        fprintf(stderr, "%s: %d faces in one element but nsurf = %d\n", what, nsurf, m->nsurf);
    }
    int euler = 0, closed = sp_surface_check(m->surf, m->nsurf, &euler);
    if (closed != 1 || euler != 2) {
        bad++;
        fprintf(stderr, "%s: surface closed=%d, Euler characteristic %d (want 1, 2)\n", what,
                closed, euler);
    }
    CHECK_MSG(bad == 0, "%s: %d validity failures", what, bad);
    return bad;
}

static sprout_mesh *jittered_cube(sprout_ctx *ctx, int n, double amp)
{
    sprout_mesh *m;
    CHECK_OK(ctx, sprout_mesh_cube(ctx, 1.0, n, &m));
    int nv = m->nv;
    double *x = malloc(3 * (size_t)nv * sizeof *x);
    memcpy(x, m->x, 3 * (size_t)nv * sizeof *x);
    double h = 2.0 / n;
    for (int i = 0; i < nv; i++)
        if (!m->on_surface[i])
            for (int k = 0; k < 3; k++)
                x[3 * i + k] += amp * h * (urand() - 0.5);
    sprout_mesh *r;
    CHECK_OK(ctx, sprout_mesh_from_arrays(ctx, SPROUT_T4, nv, x, m->ne, m->conn, &r));
    free(x);
    sprout_mesh_destroy(&m);
    return r;
}

static double lin(const double *p) { return 2 * p[0] - p[1] + 3 * p[2]; }

/* ---------------------------------------------------------- templates */

static void test_single_tet(sprout_ctx *ctx)
{
    static const double X[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0.2, 0.3, 1};
    static const int T[4] = {0, 1, 2, 3};
    static const int pairs[4][12] = {{0, 1},
                                     {0, 1, 2, 3},
                                     {0, 1, 1, 2, 0, 2},
                                     {0, 1, 0, 2, 0, 3, 1, 2, 1, 3, 2, 3}};
    static const int np[4] = {1, 2, 3, 6}, want_ne[4] = {2, 4, 4, 8};
    for (int c = 0; c < 4; c++) {
        for (int flags = 0; flags < 2; flags++) {
            sprout_mesh *m;
            CHECK_OK(ctx, sprout_mesh_from_arrays(ctx, SPROUT_T4, 4, X, 1, T, &m));
            double V0 = total_volume(m);
            sp_refine_info info = {0};
            CHECK_OK(ctx, sp_refine_pairs(ctx, m, np[c], pairs[c],
                                          flags ? 0 : SP_REFINE_MIDPOINTS, &info));
            CHECK_MSG(m->ne == want_ne[c], "template %d: %d daughters, want %d", c + 1, m->ne,
                      want_ne[c]);
            CHECK(m->nv == 4 + np[c]);
            CHECK(info.ncase[c + 1] == 1);
            char what[64];
            snprintf(what, sizeof what, "single tet, template %d, %s", c + 1,
                     flags ? "butterfly" : "midpoints");
            validate(m, what);
            if (!flags) {
                double V = total_volume(m);
                CHECK_MSG(fabs(V - V0) <= 1e-14 * V0, "%s: volume %.17g, parent %.17g", what, V,
                          V0);
                for (int e = 0; e < m->ne; e++) {
                    double r = sprout_mesh_element_volume(m, e) / V0;
                    double want = c == 0 ? 0.5 : c == 3 ? 0.125 : 0.25;
                    CHECK_MSG(fabs(r - want) < 1e-12, "%s: daughter %d has %.6f of the volume",
                              what, e, r);
                }
            }
            sprout_mesh_destroy(&m);
        }
    }
}

/* Each template forced on one tet of a small mesh; neighbours adapt. */
static void test_templates_in_mesh(sprout_ctx *ctx)
{
    static const int np[4] = {1, 2, 3, 6};
    static const int loc[4][12] = {{0, 1},
                                   {0, 1, 2, 3},
                                   {0, 1, 1, 2, 0, 2},
                                   {0, 1, 0, 2, 0, 3, 1, 2, 1, 3, 2, 3}};
    for (int c = 0; c < 4; c++)
        for (int which = 0; which < 3; which++) {
            sprout_mesh *m = jittered_cube(ctx, 2, 0.2);
            int e = which == 0 ? 0 : which == 1 ? 17 : m->ne - 1;
            int pairs[12];
            for (int i = 0; i < 2 * np[c]; i++)
                pairs[i] = m->conn[4 * e + loc[c][i]];
            double V0 = total_volume(m);
            int ne0 = m->ne;
            sp_refine_info info = {0};
            CHECK_OK(ctx, sp_refine_pairs(ctx, m, np[c], pairs, SP_REFINE_MIDPOINTS, &info));
            CHECK(info.nsplit == np[c]);
            CHECK(info.ncase[c + 1] >= 1);
            CHECK(info.ndropped == 0);
            int added = 0;
            for (int k = 1; k < 5; k++)
                added += info.ncase[k] * ((int[]){0, 1, 3, 3, 7})[k];
            CHECK(m->ne == ne0 + added);
            char what[64];
            snprintf(what, sizeof what, "cube, template %d at element %d", c + 1, e);
            validate(m, what);
            CHECK_MSG(fabs(total_volume(m) - V0) <= 1e-12 * V0, "%s: volume changed", what);
            sprout_mesh_destroy(&m);
        }
}

/* ---------------------------------------------------- property test */

/* Independent check of a reduced pattern: no face with two selected edges
 * and one of the four templates. */
static int pattern_ok(unsigned p)
{
    static const int FE[4][3] = {{3, 4, 5}, {1, 2, 5}, {0, 2, 4}, {0, 1, 3}};
    int n = 0;
    for (int k = 0; k < 6; k++)
        n += (p >> k) & 1;
    for (int f = 0; f < 4; f++) {
        int c = ((p >> FE[f][0]) & 1) + ((p >> FE[f][1]) & 1) + ((p >> FE[f][2]) & 1);
        if (c == 2)
            return 0;
    }
    if (n == 2) /* must be opposite: 0-5, 1-4, 2-3 */
        return p == 33 || p == 18 || p == 12;
    return n == 0 || n == 1 || n == 3 || n == 6;
}

static void test_property(sprout_ctx *ctx)
{
    static const double probs[] = {0.03, 0.15, 0.4, 0.7, 1.0};
    int trials = 0, worst_bad = 0;
    long cases[5] = {0};
    double worst_vol = 0, worst_lin = 0;
    for (int trial = 0; trial < 40; trial++) {
        int n = 2 + trial % 3;
        sprout_mesh *m = jittered_cube(ctx, n, 0.3);
        double prob = probs[trial % 5];
        int interior_only = (trial / 5) % 2 == 0;
        int f = sprout_field_find(m, "POL");
        double *pol = sprout_field_write(m, f);
        for (int i = 0; i < m->nv; i++)
            pol[i] = lin(&m->x[3 * i]);
        sp_edges E;
        CHECK_OK(ctx, sp_edges_build(ctx, m, &E));
        sp_surface_adj *S;
        CHECK_OK(ctx, sp_surface_adj_build(ctx, m, &S));
        unsigned char *sel = calloc((size_t)E.n, 1);
        double *len = malloc((size_t)E.n * sizeof *len);
        for (int i = 0; i < E.n; i++) {
            const double *a = &m->x[3 * E.v[2 * i]], *b = &m->x[3 * E.v[2 * i + 1]];
            len[i] = sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                          (a[2] - b[2]) * (a[2] - b[2]));
            int surf = sp_surface_is_edge(S, E.v[2 * i], E.v[2 * i + 1]);
            sel[i] = urand() < prob && !(interior_only && surf);
        }
        sp_surface_adj_free(&S);
        sp_refine_reduce(m, &E, len, sel);
        int bad = 0, nsel = 0;
        for (int i = 0; i < E.n; i++)
            nsel += sel[i];
        for (int e = 0; e < m->ne; e++) {
            unsigned p = 0;
            for (int k = 0; k < 6; k++)
                p |= (unsigned)sel[E.tet_edge[6 * e + k]] << k;
            if (!pattern_ok(p))
                bad++;
            int t = sp_refine_template(p);
            if (t >= 0)
                cases[t]++;
            else
                bad++;
        }
        worst_bad = bad > worst_bad ? bad : worst_bad;
        CHECK_MSG(bad == 0, "trial %d: %d tetrahedra match no template after reduction", trial,
                  bad);
        double V0 = total_volume(m);
        int nv0 = m->nv;
        sp_refine_info info = {0};
        /* interior-only trials use butterfly placement (which must not be
         * used for them); the others force midpoints */
        CHECK_OK(ctx, sp_refine_selected(ctx, m, &E, sel, interior_only ? 0 : SP_REFINE_MIDPOINTS,
                                         &info));
        CHECK(info.nsplit == nsel);
        CHECK(info.nbutterfly == 0);
        char what[64];
        snprintf(what, sizeof what, "property trial %d (p=%.2f)", trial, prob);
        validate(m, what);
        double dv = fabs(total_volume(m) - V0) / V0;
        worst_vol = dv > worst_vol ? dv : worst_vol;
        CHECK_MSG(dv <= 1e-12, "%s: relative volume change %.3g", what, dv);
        pol = m->fields[f].v;
        for (int i = nv0; i < m->nv; i++) {
            double d = fabs(pol[i] - lin(&m->x[3 * i]));
            worst_lin = d > worst_lin ? d : worst_lin;
        }
        free(sel);
        free(len);
        sp_edges_free(&E);
        sprout_mesh_destroy(&m);
        trials++;
    }
    CHECK_MSG(worst_lin <= 1e-12, "linear morphogen off by %.3g at new vertices", worst_lin);
    printf("property: %d trials, tets by template none/1/2opp/face/all = %ld/%ld/%ld/%ld/%ld; "
           "worst relative volume change %.2g, worst linear-field error %.2g\n",
           trials, cases[0], cases[1], cases[2], cases[3], cases[4], worst_vol, worst_lin);
}

/* ------------------------------------------------------- carried data */

static void test_carry(sprout_ctx *ctx)
{
    sprout_mesh *m = jittered_cube(ctx, 2, 0.2);
    int nv0 = m->nv, ne0 = m->ne;
    /* a copy of the original geometry to locate daughters in parents */
    int *conn0 = malloc((size_t)4 * ne0 * sizeof *conn0);
    double *x00 = malloc((size_t)3 * nv0 * sizeof *x00);
    memcpy(conn0, m->conn, (size_t)4 * ne0 * sizeof *conn0);
    memcpy(x00, m->x, (size_t)3 * nv0 * sizeof *x00);
    int foo;
    CHECK_OK(ctx, sprout_field_add(ctx, m, "FOO", &foo));
    sp_field *F = &m->fields[foo];
    F->clamp = calloc((size_t)nv0, 1);
    F->prod = malloc((size_t)nv0 * sizeof *F->prod);
    for (int i = 0; i < nv0; i++) {
        F->v[i] = i * 0.5;
        F->prod[i] = -i;
        F->clamp[i] = (i % 3) != 0;
    }
    int setv[64], ns = 0;
    for (int i = 0; i < nv0; i++)
        if (m->x[3 * i] < -0.99)
            setv[ns++] = i;
    CHECK_OK(ctx, sp_mesh_add_set(ctx, m, "LEFT", ns, setv));
    for (int i = 0; i < nv0; i += 2)
        CHECK_OK(ctx, sprout_mesh_fix(ctx, m, i, 1 + (i % 7)));
    for (int e = 0; e < ne0; e++) {
        CHECK_OK(ctx, sprout_mesh_set_element_young(ctx, m, e, 1.0 + e));
        for (int k = 0; k < SP_RESID_N; k++)
            m->resid[SP_RESID_N * e + k] = e + 0.01 * k;
    }
    m->out_u = malloc((size_t)3 * nv0 * sizeof *m->out_u);
    for (int i = 0; i < 3 * nv0; i++)
        m->out_u[i] = i;
    float *vort = m->out[SPROUT_OUT_VORTICITY] = malloc((size_t)3 * ne0 * sizeof *vort);
    for (int i = 0; i < 3 * ne0; i++)
        vort[i] = (float)(i / 3);
    int topo = m->topo_version;
    /* split every edge (reduction keeps all: every face has 3) */
    sp_edges E;
    CHECK_OK(ctx, sp_edges_build(ctx, m, &E));
    int *pairs = malloc((size_t)2 * E.n * sizeof *pairs);
    memcpy(pairs, E.v, (size_t)2 * E.n * sizeof *pairs);
    int npairs = E.n;
    sp_edges_free(&E);
    sp_refine_info info = {0};
    info.want_parents = 1;
    CHECK_OK(ctx, sp_refine_pairs(ctx, m, npairs, pairs, SP_REFINE_MIDPOINTS, &info));
    free(pairs);
    CHECK(info.nsplit == npairs);
    CHECK(m->ne == 8 * ne0);
    CHECK(m->topo_version > topo);
    validate(m, "carry: every edge split");
    F = &m->fields[foo];
    int bad = 0;
    const int *setp;
    int setn;
    CHECK_OK(ctx, sprout_mesh_set_vertices(ctx, m, "LEFT", &setn, &setp));
    unsigned char *inset = calloc((size_t)m->nv, 1);
    for (int i = 0; i < setn; i++)
        inset[setp[i]] = 1;
    for (int j = 0; j < info.nsplit; j++) {
        int v = nv0 + j, a = info.parent[2 * j], b = info.parent[2 * j + 1];
        bad += F->v[v] != 0.5 * (F->v[a] + F->v[b]);
        bad += F->prod[v] != 0.5 * (F->prod[a] + F->prod[b]);
        bad += F->clamp[v] != (F->clamp[a] && F->clamp[b]);
        bad += m->fixed[v] != (m->fixed[a] & m->fixed[b]);
        bad += inset[v] != (inset[a] && inset[b]);
        for (int k = 0; k < 3; k++)
            bad += m->out_u[3 * v + k] != 0.5 * (m->out_u[3 * a + k] + m->out_u[3 * b + k]);
    }
    for (int i = 0; i < nv0; i++)
        bad += F->v[i] != i * 0.5 || !inset[i] != !(x00[3 * i] < -0.99);
    CHECK_MSG(bad == 0, "carry: %d vertex values wrong", bad);
    int nfixed = 0;
    for (int i = 0; i < m->nv; i++)
        for (int k = 0; k < 3; k++)
            nfixed += (m->fixed[i] >> k) & 1;
    CHECK(nfixed == m->nfixed);
    /* every daughter's data is its parent's, and lies inside it */
    bad = 0;
    for (int e = 0; e < m->ne; e++) {
        int p = (int)m->resid[SP_RESID_N * e];
        if (p < 0 || p >= ne0) {
            bad++;
            continue;
        }
        bad += m->young[e] != 1.0 + p || m->out[SPROUT_OUT_VORTICITY][3 * e] != p;
        for (int k = 0; k < SP_RESID_N; k++)
            bad += m->resid[SP_RESID_N * e + k] != p + 0.01 * k;
        double cen[3] = {0, 0, 0};
        for (int j = 0; j < 4; j++)
            for (int k = 0; k < 3; k++)
                cen[k] += 0.25 * m->x[3 * m->conn[4 * e + j] + k];
        const int *c = &conn0[4 * p];
        const double *A = &x00[3 * c[0]], *B = &x00[3 * c[1]], *C = &x00[3 * c[2]],
                     *D = &x00[3 * c[3]];
        double V = sp_tet_volume(A, B, C, D);
        double l[4] = {sp_tet_volume(cen, B, C, D) / V, sp_tet_volume(A, cen, C, D) / V,
                       sp_tet_volume(A, B, cen, D) / V, sp_tet_volume(A, B, C, cen) / V};
        for (int j = 0; j < 4; j++)
            bad += l[j] < -1e-12;
    }
    CHECK_MSG(bad == 0, "carry: %d element data wrong or daughters outside parents", bad);
    free(info.parent);
    free(inset);
    free(conn0);
    free(x00);
    sprout_mesh_destroy(&m);
}

/* ------------------------------------------------------ element sets */

/* Element sets by region of an axis-aligned cube (every element lies on
 * one side of x = 0 and of |y| = 0.5): LEFT x < 0, RIGHT x > 0, BAND
 * |y| < 0.5 (overlapping both). */
enum { ES_LEFT, ES_RIGHT, ES_BAND, ES_N };
static const char *ES_NAME[ES_N] = {"LEFT", "RIGHT", "BAND"};

static void centroid(const sprout_mesh *m, int e, double c[3])
{
    c[0] = c[1] = c[2] = 0;
    for (int j = 0; j < 4; j++)
        for (int k = 0; k < 3; k++)
            c[k] += 0.25 * m->x[3 * m->conn[4 * e + j] + k];
}

static int in_region(int s, const double c[3])
{
    return s == ES_LEFT ? c[0] < 0 : s == ES_RIGHT ? c[0] > 0 : fabs(c[1]) < 0.5;
}

/* flags[s][e]: element e of m in set s (by the public API) */
static unsigned char *eset_flags(sprout_ctx *ctx, const sprout_mesh *m, int s, int *n)
{
    const int *el;
    CHECK_OK(ctx, sprout_mesh_element_set(ctx, m, ES_NAME[s], n, &el));
    unsigned char *f = calloc((size_t)m->ne + 1, 1);
    for (int i = 0; i < *n; i++) {
        CHECK_MSG(el[i] >= 0 && el[i] < m->ne && (i == 0 || el[i] > el[i - 1]),
                  "element set %s: entry %d = %d not sorted or out of range", ES_NAME[s], i,
                  el[i]);
        if (el[i] >= 0 && el[i] < m->ne)
            f[el[i]] = 1;
    }
    return f;
}

/* After a rebuild of `m` whose elements came from those of the previous
 * mesh (resid[SP_RESID_N e] = the source element's index there; the source sets in
 * before[s]): element e is in set s iff its source was, and iff its
 * centroid lies in the set's region. Returns the set sizes in n. */
static void check_esets(sprout_ctx *ctx, const sprout_mesh *m, unsigned char *const *before,
                        int ne_before, const char *what, int n[ES_N])
{
    CHECK_MSG(sprout_mesh_num_element_sets(m) == ES_N, "%s: %d element sets", what,
              sprout_mesh_num_element_sets(m));
    for (int s = 0; s < ES_N; s++) {
        CHECK(strcmp(sprout_mesh_element_set_name(m, s), ES_NAME[s]) == 0);
        unsigned char *f = eset_flags(ctx, m, s, &n[s]);
        int bad_src = 0, bad_region = 0, want = 0;
        for (int e = 0; e < m->ne; e++) {
            int p = (int)m->resid[SP_RESID_N * e];
            if (p < 0 || p >= ne_before) {
                bad_src++;
                continue;
            }
            want += before[s][p];
            bad_src += f[e] != before[s][p];
            double c[3];
            centroid(m, e, c);
            bad_region += f[e] != in_region(s, c);
        }
        CHECK_MSG(bad_src == 0 && want == n[s],
                  "%s: set %s: %d elements whose membership is not their source's "
                  "(%d elements, %d expected)", what, ES_NAME[s], bad_src, n[s], want);
        CHECK_MSG(bad_region == 0, "%s: set %s: %d elements whose centroid is on the wrong "
                  "side of the set's region", what, ES_NAME[s], bad_region);
        free(f);
    }
    CHECK_MSG(n[ES_LEFT] + n[ES_RIGHT] == m->ne, "%s: LEFT %d + RIGHT %d != %d elements", what,
              n[ES_LEFT], n[ES_RIGHT], m->ne);
}

static void mark_sources(sprout_mesh *m)
{
    for (int e = 0; e < m->ne; e++)
        m->resid[SP_RESID_N * e] = e;
}

static sprout_mesh *squash(sprout_ctx *ctx, const sprout_mesh *m, int v, int w, double t);

static void test_element_sets(sprout_ctx *ctx)
{
    sprout_mesh *m;
    CHECK_OK(ctx, sprout_mesh_cube(ctx, 1.0, 4, &m));
    int ne0 = m->ne;
    int *el = malloc((size_t)ne0 * sizeof *el);
    unsigned char *before[ES_N];
    int n0[ES_N], n1[ES_N], n2[ES_N];
    for (int s = 0; s < ES_N; s++) {
        int k = 0;
        /* listed in decreasing order: sp_mesh_add_element_set sorts */
        for (int e = ne0 - 1; e >= 0; e--) {
            double c[3];
            centroid(m, e, c);
            if (in_region(s, c))
                el[k++] = e;
        }
        CHECK_OK(ctx, sp_mesh_add_element_set(ctx, m, ES_NAME[s], k, el));
    }
    free(el);
    CHECK(sp_mesh_add_element_set(ctx, m, "BAD", 1, &ne0) == SPROUT_EINVAL);
    CHECK(sprout_mesh_num_element_sets(m) == ES_N);
    int n;
    const int *ep;
    CHECK(sprout_mesh_element_set(ctx, m, "NOPE", &n, &ep) == SPROUT_EINVAL);
    CHECK_MSG(strstr(sprout_errmsg(ctx), "'NOPE'") != NULL, "message: %s", sprout_errmsg(ctx));
    for (int s = 0; s < ES_N; s++)
        before[s] = eset_flags(ctx, m, s, &n0[s]);
    CHECK(n0[ES_LEFT] == ne0 / 2 && n0[ES_RIGHT] == ne0 / 2 && n0[ES_BAND] == ne0 / 2);

    /* refine: every edge split, every element has 8 daughters */
    mark_sources(m);
    sp_edges E;
    CHECK_OK(ctx, sp_edges_build(ctx, m, &E));
    int *pairs = malloc((size_t)2 * E.n * sizeof *pairs);
    memcpy(pairs, E.v, (size_t)2 * E.n * sizeof *pairs);
    int npairs = E.n;
    sp_edges_free(&E);
    sp_refine_info info = {0};
    CHECK_OK(ctx, sp_refine_pairs(ctx, m, npairs, pairs, SP_REFINE_MIDPOINTS, &info));
    free(pairs);
    CHECK(m->ne == 8 * ne0);
    validate(m, "element sets: every edge split");
    check_esets(ctx, m, before, ne0, "refine", n1);
    for (int s = 0; s < ES_N; s++) {
        CHECK_MSG(n1[s] == 8 * n0[s], "refine: set %s: %d -> %d elements", ES_NAME[s], n0[s],
                  n1[s]);
        free(before[s]);
    }

    /* elide: squash an interior vertex v towards a neighbour w, both with
     * x < 0 and |y| < 0.5, so every element the collapses change lies in
     * LEFT and BAND; squash() rebuilds the mesh, so copy the sets over */
    sprout_mesh *sq = NULL;
    for (int e = 0; e < m->ne && !sq; e++)
        for (int i = 0; i < 4 && !sq; i++)
            for (int j = 0; j < 4 && !sq; j++) {
                int a = m->conn[4 * e + i], b = m->conn[4 * e + j];
                if (a == b || m->on_surface[a] || m->on_surface[b] || !(m->x[3 * a] < 0) ||
                    !(m->x[3 * b] < 0) || !(fabs(m->x[3 * a + 1]) < 0.5) ||
                    !(fabs(m->x[3 * b + 1]) < 0.5))
                    continue;
                sq = squash(ctx, m, a, b, 0.03);
            }
    CHECK_MSG(sq != NULL, "element sets: no squashable vertex");
    if (sq) {
        for (int s = 0; s < ES_N; s++) {
            CHECK_OK(ctx, sprout_mesh_element_set(ctx, m, ES_NAME[s], &n, &ep));
            CHECK_OK(ctx, sp_mesh_add_element_set(ctx, sq, ES_NAME[s], n, ep));
            before[s] = eset_flags(ctx, sq, s, &n1[s]);
        }
        int ne1 = sq->ne, total = 0, nc = 0;
        for (int pass = 0; pass < 6; pass++) {
            mark_sources(sq);
            int nb = sq->ne;
            CHECK_OK(ctx, sprout_mesh_elide(ctx, sq, &nc));
            validate(sq, "element sets: elide");
            check_esets(ctx, sq, before, nb, "elide", n2);
            for (int s = 0; s < ES_N; s++) {
                free(before[s]);
                before[s] = eset_flags(ctx, sq, s, &n2[s]);
            }
            total += nc;
            if (!nc)
                break;
        }
        CHECK(total > 0 && sq->ne < ne1);
        printf("element sets: %d elements, LEFT/RIGHT/BAND %d/%d/%d; refined %d, %d/%d/%d; "
               "elided (%d collapses) %d, %d/%d/%d\n", ne0, n0[0], n0[1], n0[2], ne1, n1[0],
               n1[1], n1[2], total, sq->ne, n2[0], n2[1], n2[2]);
        /* elision removes only LEFT and BAND elements */
        CHECK(n2[ES_RIGHT] == n1[ES_RIGHT]);
        CHECK(n2[ES_LEFT] < n1[ES_LEFT] && n2[ES_BAND] < n1[ES_BAND]);
        CHECK(n1[ES_LEFT] - n2[ES_LEFT] == ne1 - sq->ne);
        CHECK(n1[ES_BAND] - n2[ES_BAND] == ne1 - sq->ne);
        for (int s = 0; s < ES_N; s++)
            free(before[s]);

        /* .msh round trip: elements (in order) and element sets exactly
         * (BAND overlaps LEFT and RIGHT: its elements are listed twice) */
        const char *path = "esets_roundtrip.msh";
        CHECK_OK(ctx, sprout_write_msh(ctx, sq, path));
        sprout_mesh *rt = NULL;
        CHECK_OK(ctx, sprout_mesh_read_msh(ctx, path, &rt));
        remove(path);
        CHECK(rt->ne == sq->ne && rt->nv == sq->nv);
        CHECK(rt->ne == sq->ne && memcmp(rt->conn, sq->conn, (size_t)4 * sq->ne * sizeof(int)) == 0);
        CHECK(sprout_mesh_num_element_sets(rt) == ES_N);
        for (int s = 0; s < ES_N && sprout_mesh_num_element_sets(rt) == ES_N; s++) {
            int na, nb;
            const int *a, *b;
            CHECK(strcmp(sprout_mesh_element_set_name(rt, s), ES_NAME[s]) == 0);
            CHECK_OK(ctx, sprout_mesh_element_set(ctx, sq, ES_NAME[s], &na, &a));
            CHECK_OK(ctx, sprout_mesh_element_set(ctx, rt, ES_NAME[s], &nb, &b));
            CHECK_MSG(na == nb && memcmp(a, b, (size_t)na * sizeof *a) == 0,
                      "round trip: element set %s differs (%d vs %d elements)", ES_NAME[s], na,
                      nb);
        }
        sprout_mesh_destroy(&rt);
        sprout_mesh_destroy(&sq);
    }
    sprout_mesh_destroy(&m);
}

/* ------------------------------------------ options, scale, cap, P6 */

static void test_api(sprout_ctx *ctx)
{
    /* default threshold (2 x the initial longest edge): nothing to split */
    sprout_mesh *m;
    CHECK_OK(ctx, sprout_mesh_sphere(ctx, 1.0, 3, &m));
    int nsplit = -1, nv0 = m->nv, topo = m->topo_version;
    CHECK_OK(ctx, sprout_option_set_number(ctx, "refine_length", 0));
    CHECK_OK(ctx, sprout_mesh_refine(ctx, m, &nsplit));
    CHECK(nsplit == 0 && m->nv == nv0 && m->topo_version == topo);
    /* grow it by 3 in x: long edges appear */
    for (int i = 0; i < m->nv; i++)
        m->x[3 * i] *= 3;
    double V0 = total_volume(m);
    CHECK_OK(ctx, sprout_mesh_refine(ctx, m, &nsplit));
    CHECK(nsplit > 0 && m->nv == nv0 + nsplit);
    validate(m, "sphere stretched 3x, refined at 2x initial max edge");
    printf("api: stretched sphere: %d edges split, volume %.6f -> %.6f\n", nsplit, V0,
           total_volume(m));
    sprout_mesh_destroy(&m);

    /* SPLIT_SCALE: edges touching x >= 0 get a huge threshold */
    CHECK_OK(ctx, sprout_mesh_sphere(ctx, 1.0, 3, &m));
    int fs;
    CHECK_OK(ctx, sprout_field_add(ctx, m, "SPLIT_SCALE", &fs));
    double *sc = sprout_field_write(m, fs);
    for (int i = 0; i < m->nv; i++)
        sc[i] = m->x[3 * i] < 0 ? 1 : 100;
    nv0 = m->nv;
    CHECK_OK(ctx, sprout_option_set_number(ctx, "refine_length", 0.3 * m->initial_max_edge));
    CHECK_OK(ctx, sprout_mesh_refine(ctx, m, &nsplit));
    CHECK(nsplit > 0);
    double maxx = -1;
    for (int i = nv0; i < m->nv; i++)
        maxx = m->x[3 * i] > maxx ? m->x[3 * i] : maxx;
    CHECK_MSG(maxx < 0.02, "SPLIT_SCALE: a new vertex at x = %g", maxx);
    validate(m, "SPLIT_SCALE");
    sprout_mesh_destroy(&m);

    /* refine_max_elements */
    CHECK_OK(ctx, sprout_mesh_sphere(ctx, 1.0, 3, &m));
    int cap = m->ne + 150;
    CHECK_OK(ctx, sprout_option_set_number(ctx, "refine_max_elements", cap));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "refine_length", 0.3 * m->initial_max_edge));
    CHECK_OK(ctx, sprout_mesh_refine(ctx, m, &nsplit));
    CHECK_MSG(nsplit > 0 && m->ne <= cap && m->ne > cap - 60,
              "cap %d: %d elements after %d splits", cap, m->ne, nsplit);
    validate(m, "refine_max_elements");
    printf("api: refine_max_elements %d: %d splits, %d elements\n", cap, nsplit, m->ne);
    CHECK_OK(ctx, sprout_option_set_number(ctx, "refine_max_elements", 2e6));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "refine_length", 0));
    sprout_mesh_destroy(&m);

    /* P6 refused (prisms cannot be built yet: a bare struct of that type) */
    sprout_mesh p6;
    memset(&p6, 0, sizeof p6);
    p6.type = SPROUT_P6;
    CHECK(sprout_mesh_refine(ctx, &p6, &nsplit) == SPROUT_EINVAL);
    CHECK(sprout_mesh_elide(ctx, &p6, &nsplit) == SPROUT_EINVAL);
}

/* ------------------------------------------------ the solver's memory */

static int grow_all(void *ud, sprout_ctx *ctx, sprout_mesh *m, double t, double dt, int step)
{
    (void)ud; (void)ctx; (void)t; (void)dt; (void)step;
    for (int f = 0; f < 3; f++) { /* KPAR, KPAR2, KPER */
        double *v = sprout_field_write(m, f);
        for (int i = 0; i < m->nv; i++)
            v[i] = 1 + m->x[3 * i]; /* not uniform: the solve takes iterations */
    }
    return 0;
}

/* What the context's solver keeps for a mesh (matrix, AMG hierarchy, the
 * guess's increments) goes when refinement is about to change the mesh's
 * topology, not after the new mesh has been built beside it; a refinement
 * with nothing to split, or of another mesh, leaves it; the next step
 * rebuilds it. */
static void test_solver_release(sprout_ctx *ctx)
{
    sprout_mesh *m, *other;
    CHECK_OK(ctx, sprout_mesh_sphere(ctx, 1.0, 6, &m));
    CHECK_OK(ctx, sprout_mesh_sphere(ctx, 1.0, 3, &other));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "refine_length", 0));
    CHECK_OK(ctx, sprout_option_set(ctx, "preconditioner", "amg"));
    CHECK_OK(ctx, sprout_step(ctx, m, grow_all, NULL));
    CHECK_OK(ctx, sprout_step(ctx, m, grow_all, NULL));
    sp_solver *sv = ctx->solver;
    size_t held = sp_linsys_bytes(sv->elastic);
    CHECK_MSG(held > 0 && sv->nhist == 2 && sv->hist[0], "after two steps: %zu bytes, %d increments",
              held, sv->nhist);
    int nsplit = -1;
    CHECK_OK(ctx, sprout_mesh_refine(ctx, m, &nsplit)); /* nothing long */
    CHECK(nsplit == 0 && sp_linsys_bytes(sv->elastic) == held && sv->nhist == 2);
    CHECK_OK(ctx, sprout_option_set_number(ctx, "refine_length", 0.3 * other->initial_max_edge));
    CHECK_OK(ctx, sprout_mesh_refine(ctx, other, &nsplit)); /* another mesh */
    CHECK(nsplit > 0 && sp_linsys_bytes(sv->elastic) == held && sv->nhist == 2);
    CHECK_OK(ctx, sprout_option_set_number(ctx, "refine_length", 0.5 * m->initial_max_edge));
    CHECK_OK(ctx, sprout_mesh_refine(ctx, m, &nsplit));
    CHECK_MSG(nsplit > 0 && !sp_linsys_values(sv->elastic) && sp_linsys_bytes(sv->elastic) < 64 &&
              sv->nhist == 0 && !sv->hist[0],
              "refined (%d splits): %zu bytes, %d increments kept", nsplit,
              sp_linsys_bytes(sv->elastic), sv->nhist);
    CHECK_OK(ctx, sprout_option_set_number(ctx, "refine_length", 0));
    CHECK_OK(ctx, sprout_step(ctx, m, grow_all, NULL));
    sprout_step_stats st;
    sprout_last_stats(ctx, &st);
    CHECK_MSG(sp_linsys_bytes(sv->elastic) > held && st.iterations > 0 && st.vertices == m->nv,
              "the step after: %zu bytes, %d iterations", sp_linsys_bytes(sv->elastic),
              st.iterations);
    printf("solver release: %zu bytes held after two steps, none once refinement splits %d edges, "
           "%zu after the next step (%d iterations)\n",
           held, nsplit, sp_linsys_bytes(sv->elastic), st.iterations);

    /* elision likewise: a vertex squashed towards its neighbour, stepped
     * (the solver builds for it), then collapsed */
    sprout_mesh *c = jittered_cube(ctx, 4, 0.2), *sq = NULL;
    for (int e = 0; e < c->ne && !sq; e++)
        for (int i = 1; i < 4 && !sq; i++) {
            int a = c->conn[4 * e], b = c->conn[4 * e + i];
            if (!c->on_surface[a] && !c->on_surface[b])
                sq = squash(ctx, c, a, b, 0.03);
        }
    CHECK_MSG(sq != NULL, "solver release: no squashable vertex");
    if (sq) {
        CHECK_OK(ctx, sprout_step(ctx, sq, grow_all, NULL));
        CHECK(sp_linsys_values(sv->elastic) != NULL && sv->nhist == 1);
        int nc = 0;
        CHECK_OK(ctx, sprout_mesh_elide(ctx, sq, &nc));
        CHECK_MSG(nc > 0 && !sp_linsys_values(sv->elastic) && sv->nhist == 0,
                  "elided (%d collapses): the solver keeps %zu bytes, %d increments", nc,
                  sp_linsys_bytes(sv->elastic), sv->nhist);
        CHECK_OK(ctx, sprout_step(ctx, sq, grow_all, NULL));
        sprout_mesh_destroy(&sq);
    }
    sprout_mesh_destroy(&c);
    CHECK_OK(ctx, sprout_option_set(ctx, "preconditioner", "auto"));
    sprout_mesh_destroy(&other);
    sprout_mesh_destroy(&m);
}

/* ------------------------------------------------------------ butterfly */

static void test_butterfly(sprout_ctx *ctx)
{
    sprout_mesh *m;
    CHECK_OK(ctx, sprout_mesh_sphere(ctx, 1.0, 3, &m));
    double L = 0.5 * m->initial_max_edge;
    sp_edges E;
    CHECK_OK(ctx, sp_edges_build(ctx, m, &E));
    unsigned char *sel = calloc((size_t)E.n, 1);
    double *len = malloc((size_t)E.n * sizeof *len);
    for (int i = 0; i < E.n; i++) {
        const double *a = &m->x[3 * E.v[2 * i]], *b = &m->x[3 * E.v[2 * i + 1]];
        len[i] = sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                      (a[2] - b[2]) * (a[2] - b[2]));
        sel[i] = len[i] > L;
    }
    sp_refine_reduce(m, &E, len, sel);
    int nv0 = m->nv;
    double *xold = malloc((size_t)3 * nv0 * sizeof *xold);
    memcpy(xold, m->x, (size_t)3 * nv0 * sizeof *xold);
    sp_refine_info info = {0};
    info.want_parents = 1;
    CHECK_OK(ctx, sp_refine_selected(ctx, m, &E, sel, 0, &info));
    validate(m, "butterfly sphere");
    double sb = 0, sm = 0, mb = 0, mm = 0;
    int n = 0;
    for (int j = 0; j < info.nsplit; j++) {
        int v = nv0 + j;
        if (!m->on_surface[v])
            continue;
        const double *a = &xold[3 * info.parent[2 * j]], *b = &xold[3 * info.parent[2 * j + 1]];
        double mid[3] = {0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])};
        const double *p = &m->x[3 * v];
        double eb = fabs(sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) - 1);
        double em = fabs(sqrt(mid[0] * mid[0] + mid[1] * mid[1] + mid[2] * mid[2]) - 1);
        sb += eb * eb;
        sm += em * em;
        mb = eb > mb ? eb : mb;
        mm = em > mm ? em : mm;
        n++;
    }
    CHECK(n > 0);
    sb = sqrt(sb / (n ? n : 1));
    sm = sqrt(sm / (n ? n : 1));
    printf("butterfly: sphere r=1 res 3 (%d vertices), L = %.3f: %d new surface vertices "
           "(%d by butterfly, %d fell back); | |x|-1 |: butterfly RMS %.3e max %.3e, "
           "midpoint RMS %.3e max %.3e\n",
           nv0, L, n, info.nbutterfly, info.nfallback, sb, mb, sm, mm);
    CHECK_MSG(sb < sm, "butterfly RMS %.3e not below midpoint RMS %.3e", sb, sm);
    CHECK_MSG(mb < mm, "butterfly max %.3e not below midpoint max %.3e", mb, mm);
    CHECK(info.nbutterfly > 0);
    /* x0 got the same stencil: here x0 == x before, so x0 == x at new vertices */
    double dx0 = 0;
    for (int i = nv0; i < m->nv; i++)
        for (int k = 0; k < 3; k++)
            dx0 = fmax(dx0, fabs(m->x0[3 * i + k] - m->x[3 * i + k]));
    CHECK_MSG(dx0 < 1e-14, "initial positions differ from current by %g", dx0);
    free(info.parent);
    free(xold);
    free(sel);
    free(len);
    sp_edges_free(&E);
    sprout_mesh_destroy(&m);

    /* the stencil reproduces linear functions, and weights sum to 1 */
    CHECK_OK(ctx, sprout_mesh_sphere(ctx, 1.0, 2, &m));
    sp_surface_adj *S;
    CHECK_OK(ctx, sp_surface_adj_build(ctx, m, &S));
    int full = 0;
    for (int t = 0; t < m->nsurf; t++) {
        int a = m->surf[3 * t], b = m->surf[3 * t + 1], ns, idx[8];
        double w[8], sw = 0, lv = 0;
        int r = sp_butterfly_stencil(S, a, b, &ns, idx, w);
        full += r == 1;
        for (int i = 0; i < ns; i++) {
            sw += w[i];
            lv += w[i] * lin(&m->x[3 * idx[i]]);
        }
        double mid[3];
        for (int k = 0; k < 3; k++)
            mid[k] = 0;
        sp_stencil_apply(ns, idx, w, m->x, mid);
        CHECK(fabs(sw - 1) < 1e-15);
        CHECK(fabs(lv - lin(mid)) < 1e-12);
    }
    CHECK(full == m->nsurf);
    sp_surface_adj_free(&S);
    sprout_mesh_destroy(&m);
}

/* A border: an open surface, to exercise the folded stencil. */
static void test_butterfly_border(void)
{
    /* a fan of 4 triangles around vertex 0 in a plane, plus a pyramid */
    sprout_mesh fake;
    memset(&fake, 0, sizeof fake);
    static int tri[12] = {0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 1};
    double X[15] = {0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1, 0};
    fake.nsurf = 4;
    fake.surf = tri;
    sprout_ctx *ctx;
    sprout_ctx_create(&ctx);
    sp_surface_adj *S;
    CHECK_OK(ctx, sp_surface_adj_build(ctx, &fake, &S));
    int ns, idx[8];
    double w[8], p[3];
    /* inner edge (0,1): both triangles present, far points missing -> folded */
    CHECK(sp_butterfly_stencil(S, 0, 1, &ns, idx, w) == 2);
    sp_stencil_apply(ns, idx, w, X, p);
    CHECK(fabs(p[0] - 0.5) < 1e-15 && fabs(p[1]) < 1e-15 && fabs(p[2]) < 1e-15);
    /* border edge (1,2): one triangle -> midpoint */
    CHECK(sp_butterfly_stencil(S, 1, 2, &ns, idx, w) == 0);
    sp_stencil_apply(ns, idx, w, X, p);
    CHECK(fabs(p[0] - 0.5) < 1e-15 && fabs(p[1] - 0.5) < 1e-15);
    sp_surface_adj_free(&S);
    sprout_ctx_destroy(&ctx);
}

/* The surface check used by validate() must itself detect bad surfaces. */
static void test_surface_check(void)
{
    static const int tet[12] = {1, 2, 3, 0, 3, 2, 0, 1, 3, 0, 2, 1};
    int eu = 0;
    CHECK(sp_surface_check(tet, 4, &eu) == 1 && eu == 2);
    CHECK(sp_surface_check(tet, 3, &eu) == 0);            /* open */
    int two[24]; /* two tetrahedra touching at vertex 0: pinched */
    memcpy(two, tet, sizeof tet);
    for (int i = 0; i < 12; i++)
        two[12 + i] = tet[i] ? tet[i] + 3 : 0;
    CHECK(sp_surface_check(two, 8, &eu) == 1 && eu == 3);
    int dbl[24]; /* a triangle used by three faces */
    memcpy(dbl, tet, sizeof tet);
    memcpy(dbl + 12, tet, 3 * sizeof *tet);
    CHECK(sp_surface_check(dbl, 5, &eu) == 0);
}

/* ---------------------------------------------------------- elision */

static double min_quality(const sprout_mesh *m)
{
    double q = 1;
    for (int e = 0; e < m->ne; e++)
        q = fmin(q, sprout_mesh_element_quality(m, e));
    return q;
}

static int count_thin(const sprout_mesh *m, double ratio)
{
    static const int F[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
    int n = 0;
    for (int e = 0; e < m->ne; e++) {
        double lo = INFINITY, hi = 0;
        for (int f = 0; f < 4; f++) {
            const double *a = &m->x[3 * m->conn[4 * e + F[f][0]]],
                         *b = &m->x[3 * m->conn[4 * e + F[f][1]]],
                         *c = &m->x[3 * m->conn[4 * e + F[f][2]]];
            double u[3], v[3];
            for (int k = 0; k < 3; k++) {
                u[k] = b[k] - a[k];
                v[k] = c[k] - a[k];
            }
            double n0 = u[1] * v[2] - u[2] * v[1], n1 = u[2] * v[0] - u[0] * v[2],
                   n2 = u[0] * v[1] - u[1] * v[0];
            double A = 0.5 * sqrt(n0 * n0 + n1 * n1 + n2 * n2);
            lo = fmin(lo, A);
            hi = fmax(hi, A);
        }
        n += hi > ratio * lo;
    }
    return n;
}

/* Move vertex v to w + t (v - w) (a flattened neighbourhood); returns a new
 * mesh or NULL if that inverts an element. */
static sprout_mesh *squash(sprout_ctx *ctx, const sprout_mesh *m, int v, int w, double t)
{
    double *x = malloc((size_t)3 * m->nv * sizeof *x);
    memcpy(x, m->x, (size_t)3 * m->nv * sizeof *x);
    for (int k = 0; k < 3; k++)
        x[3 * v + k] = x[3 * w + k] + t * (x[3 * v + k] - x[3 * w + k]);
    sprout_mesh *r = NULL;
    if (sprout_mesh_from_arrays(ctx, SPROUT_T4, m->nv, x, m->ne, m->conn, &r) != SPROUT_OK)
        r = NULL;
    free(x);
    return r;
}

static void test_elide(sprout_ctx *ctx)
{
    /* nothing to do on a good mesh */
    sprout_mesh *m = jittered_cube(ctx, 4, 0.2);
    int nc = -1, nv0 = m->nv, topo = m->topo_version;
    CHECK_OK(ctx, sprout_mesh_elide(ctx, m, &nc));
    CHECK(nc == 0 && m->nv == nv0 && m->topo_version == topo);
    CHECK(count_thin(m, 10) == 0);

    /* squash: an interior vertex towards an interior neighbour, and one
     * towards a surface neighbour */
    for (int kind = 0; kind < 2; kind++) {
        sprout_mesh *s = NULL;
        int v = -1, w = -1;
        for (int e = 0; e < m->ne && !s; e++)
            for (int i = 0; i < 4 && !s; i++)
                for (int j = 0; j < 4 && !s; j++) {
                    int a = m->conn[4 * e + i], b = m->conn[4 * e + j];
                    if (a == b || m->on_surface[a] || m->on_surface[b] != kind)
                        continue;
                    s = squash(ctx, m, a, b, 0.03);
                    v = a;
                    w = b;
                }
        CHECK_MSG(s != NULL, "elide: no squashable vertex found (kind %d)", kind);
        if (!s)
            continue;
        int thin0 = count_thin(s, 10);
        CHECK(thin0 > 0);
        double V0 = total_volume(s);
        int total = 0, passes = 0;
        double qmin0 = 1;
        for (int e = 0; e < s->ne; e++)
            qmin0 = fmin(qmin0, sprout_mesh_element_quality(s, e));
        int fpol = sprout_field_find(s, "POL");
        double *pol = sprout_field_write(s, fpol);
        for (int i = 0; i < s->nv; i++)
            pol[i] = lin(&s->x[3 * i]);
        double wpos[3];
        memcpy(wpos, &s->x[3 * w], sizeof wpos);
        for (passes = 0; passes < 6; passes++) {
            CHECK_OK(ctx, sprout_mesh_elide(ctx, s, &nc));
            validate(s, kind ? "elide towards surface" : "elide inside");
            total += nc;
            if (!nc)
                break;
        }
        int thin1 = count_thin(s, 10);
        double qmin1 = 1;
        for (int e = 0; e < s->ne; e++)
            qmin1 = fmin(qmin1, sprout_mesh_element_quality(s, e));
        printf("elide (%s, vertex %d squashed to 3%% of edge to %d): %d thin elements, "
               "min quality %.3g -> %d collapses in %d passes -> %d thin, min quality %.3g, "
               "volume %.6f -> %.6f\n",
               kind ? "towards a surface vertex" : "inside", v, w, thin0, qmin0, total, passes,
               thin1, qmin1, V0, total_volume(s));
        CHECK(total >= 1);
        CHECK_MSG(thin1 == 0, "elide: %d thin elements left", thin1);
        CHECK(qmin1 > qmin0);
        if (kind) {
            /* the surface vertex survived where it was; the volume is kept */
            int found = 0;
            for (int i = 0; i < s->nv; i++)
                found |= s->x[3 * i] == wpos[0] && s->x[3 * i + 1] == wpos[1] &&
                         s->x[3 * i + 2] == wpos[2];
            CHECK(found);
            CHECK(fabs(total_volume(s) - V0) < 1e-12);
        }
        /* a linear field stays within its range and finite */
        pol = s->fields[fpol].v;
        int nbad = 0;
        for (int i = 0; i < s->nv; i++)
            nbad += !isfinite(pol[i]) || fabs(pol[i] - lin(&s->x[3 * i])) > 0.1;
        CHECK(nbad == 0);
        sprout_mesh_destroy(&s);
    }

    /* a vertex pushed towards the middle of an edge of its link: the thin
     * elements' shortest edges are long, collapsing them would ruin or
     * invert neighbours; whatever elision does must keep the mesh valid and
     * not lower the minimum quality */
    {
        sprout_mesh *s = NULL;
        for (int e = 0; e < m->ne && !s; e++) {
            const int *c = &m->conn[4 * e];
            if (m->on_surface[c[0]])
                continue;
            double *x = malloc((size_t)3 * m->nv * sizeof *x);
            memcpy(x, m->x, (size_t)3 * m->nv * sizeof *x);
            for (int k = 0; k < 3; k++) {
                double mid = 0.5 * (x[3 * c[1] + k] + x[3 * c[2] + k]);
                x[3 * c[0] + k] = mid + 0.04 * (x[3 * c[0] + k] - mid);
            }
            if (sprout_mesh_from_arrays(ctx, SPROUT_T4, m->nv, x, m->ne, m->conn, &s))
                s = NULL;
            free(x);
        }
        CHECK_MSG(s != NULL, "elide: no vertex could be pushed to an edge");
        if (s) {
            int thin0 = count_thin(s, 10), total = 0;
            double q0 = min_quality(s);
            for (int pass = 0; pass < 4; pass++) {
                CHECK_OK(ctx, sprout_mesh_elide(ctx, s, &nc));
                validate(s, "elide, vertex at an edge middle");
                total += nc;
                if (!nc)
                    break;
            }
            printf("elide (vertex pushed to 4%% from the middle of a link edge): %d thin, min "
                   "quality %.3g -> %d collapses -> %d thin, min quality %.3g\n",
                   thin0, q0, total, count_thin(s, 10), min_quality(s));
            CHECK(thin0 > 0);
            CHECK(min_quality(s) >= q0);
            sprout_mesh_destroy(&s);
        }
    }
    sprout_mesh_destroy(&m);
}

/* Refinement and elision in sequence on a deforming sphere. */
static void test_sequence(sprout_ctx *ctx)
{
    sprout_mesh *m;
    CHECK_OK(ctx, sprout_mesh_sphere(ctx, 1.0, 3, &m));
    int total_nc = 0;
    for (int it = 0; it < 6; it++) {
        /* anisotropic stretch, then a seeded random squash of interior
         * vertices (kept only if no element inverts) */
        for (int i = 0; i < m->nv; i++) {
            m->x[3 * i] *= 1.25;
            m->x[3 * i + 2] *= 0.9;
        }
        for (int i = 0; i < m->nv; i++) {
            if (m->on_surface[i] || urand() > 0.05)
                continue;
            double old[3];
            memcpy(old, &m->x[3 * i], sizeof old);
            for (int k = 0; k < 3; k++)
                m->x[3 * i + k] += 0.3 * m->initial_max_edge * (urand() - 0.5);
            int okv = 1;
            for (int e = 0; e < m->ne && okv; e++)
                okv = sprout_mesh_element_volume(m, e) > 0;
            if (!okv)
                memcpy(&m->x[3 * i], old, sizeof old);
        }
        int ns = 0, nc = 0;
        CHECK_OK(ctx, sprout_option_set_number(ctx, "refine_length", 1.2 * m->initial_max_edge));
        CHECK_OK(ctx, sprout_mesh_refine(ctx, m, &ns));
        validate(m, "sequence: refine");
        double q0 = min_quality(m);
        CHECK_OK(ctx, sprout_mesh_elide(ctx, m, &nc));
        validate(m, "sequence: elide");
        /* the local rule (changed elements' min quality does not fall)
         * implies the global minimum does not fall */
        CHECK_MSG(min_quality(m) >= q0, "elide lowered the minimum quality %.4g -> %.4g", q0,
                  min_quality(m));
        total_nc += nc;
        printf("sequence %d: %d splits, %d collapses: %d vertices, %d elements\n", it, ns, nc,
               m->nv, m->ne);
    }
    CHECK(total_nc > 0); /* elision was exercised */
    CHECK_OK(ctx, sprout_option_set_number(ctx, "refine_length", 0));
    sprout_mesh_destroy(&m);
}

/* ------------------------------------------------------------ timing */

static int cmpd(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void test_perf(sprout_ctx *ctx)
{
    sprout_mesh *m;
    CHECK_OK(ctx, sprout_mesh_sphere(ctx, 1.0, 8, &m));
    sp_edges E;
    CHECK_OK(ctx, sp_edges_build(ctx, m, &E));
    double *len = malloc((size_t)E.n * sizeof *len);
    for (int i = 0; i < E.n; i++) {
        const double *a = &m->x[3 * E.v[2 * i]], *b = &m->x[3 * E.v[2 * i + 1]];
        len[i] = sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                      (a[2] - b[2]) * (a[2] - b[2]));
    }
    int nedges = E.n;
    qsort(len, (size_t)E.n, sizeof *len, cmpd);
    double median = len[E.n / 2];
    free(len);
    sp_edges_free(&E);
    int nv0 = m->nv, ne0 = m->ne, ns = 0, nc = 0;
    CHECK_OK(ctx, sprout_option_set_number(ctx, "refine_length", median));
    double t0 = now();
    CHECK_OK(ctx, sprout_mesh_refine(ctx, m, &ns));
    double t1 = now();
    CHECK_OK(ctx, sprout_mesh_elide(ctx, m, &nc));
    double t2 = now();
    CHECK_OK(ctx, sp_mesh_build_topology(ctx, m)); /* what part is the topology rebuild */
    double t3 = now();
    validate(m, "perf sphere");
    printf("perf: sphere res 8 (%d vertices, %d elements, %d edges), threshold = median edge: "
           "%d long edges -> %d split in %.3f s -> %d vertices, %d elements (sp_mesh_build_topology alone on the "
           "result: %.3f s); elide %d in %.3f s\n",
           nv0, ne0, nedges, nedges / 2, ns, t1 - t0, m->nv, m->ne, t3 - t2, nc, t2 - t1);
    /* timings are printed, not asserted: machines here are shared and
     * noisy (bench/README.md quotes medians from the benchmarks) */
    CHECK_OK(ctx, sprout_option_set_number(ctx, "refine_length", 0));
    sprout_mesh_destroy(&m);
}

static void log_fn(void *ud, const char *msg)
{
    (void)ud;
    if (getenv("SPROUT_TEST_VERBOSE"))
        printf("  [log] %s\n", msg);
}

/* The edge list made in parallel numbers the edges as a hash filled in
 * element order does (first appearance), for 1, 2 and 3 threads, on a
 * sphere and on a refined (less regular) mesh; the index finds each. */
static void test_edges_numbering(sprout_ctx *ctx)
{
    sprout_mesh *m;
    CHECK_OK(ctx, sprout_mesh_sphere(ctx, 1.0, 9, &m));
    for (int round = 0; round < 2; round++) {
        if (round == 1) { /* refined: new vertices and elements at the ends */
            int nsplit = 0;
            CHECK_OK(ctx, sprout_option_set_number(ctx, "refine_length", 0.08));
            CHECK_OK(ctx, sprout_mesh_refine(ctx, m, &nsplit));
            CHECK(nsplit > 1000);
        }
        int ne = sprout_mesh_num_elements(m), n = 0, bad = 0;
        const int *conn = m->conn;
        sp_ehash h;
        CHECK(sp_ehash_init(&h, (size_t)ne * 2) == 0);
        int *te = malloc((size_t)6 * ne * sizeof *te), *v = malloc((size_t)12 * ne * sizeof *v);
        for (int e = 0; e < ne; e++)
            for (int k = 0; k < 6; k++) {
                int a = conn[4 * e + SP_TET_EDGE[k][0]], b = conn[4 * e + SP_TET_EDGE[k][1]], ins;
                int *slot = sp_ehash_get(&h, sp_ekey(a, b), n, &ins);
                if (ins) {
                    v[2 * n] = a < b ? a : b, v[2 * n + 1] = a < b ? b : a;
                    n++;
                }
                te[6 * e + k] = *slot;
            }
        for (int t = 1; t <= 3; t++) {
            sp_team_set(t);
            sp_edges E;
            CHECK_OK(ctx, sp_edges_build(ctx, m, &E));
            CHECK_OK(ctx, sp_edges_index(ctx, &E));
            bad = E.n != n || memcmp(E.v, v, (size_t)2 * n * sizeof *v) ||
                  memcmp(E.tet_edge, te, (size_t)6 * ne * sizeof *te);
            for (int i = 0; i < E.n && !bad; i += 97)
                bad = sp_ehash_find(&E.h, sp_ekey(E.v[2 * i + 1], E.v[2 * i])) != i;
            CHECK_MSG(!bad, "round %d, %d threads: %d edges against %d in element order", round, t,
                      E.n, n);
            sp_edges_free(&E);
        }
        sp_team_set(0);
        printf("edge numbering: %d elements, %d edges, as in element order for 1-3 threads\n", ne,
               n);
        sp_ehash_free(&h);
        free(te);
        free(v);
    }
    sprout_mesh_destroy(&m);
    CHECK_OK(ctx, sprout_option_set(ctx, "refine_length", "0"));
}

int main(void)
{
    sprout_ctx *ctx;
    CHECK_OK(NULL, sprout_ctx_create(&ctx));
    sprout_set_log(ctx, log_fn, NULL);
    test_single_tet(ctx);
    test_edges_numbering(ctx);
    test_templates_in_mesh(ctx);
    test_property(ctx);
    test_carry(ctx);
    test_api(ctx);
    test_solver_release(ctx);
    test_butterfly(ctx);
    test_butterfly_border();
    test_surface_check();
    test_elide(ctx);
    test_element_sets(ctx);
    test_sequence(ctx);
    test_perf(ctx);
    sprout_ctx_destroy(&ctx);
    CHECK_DONE();
}

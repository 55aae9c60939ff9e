/*
 * elide.c: thin-element elision (GFtbox style; the known failure modes (bench/README.md), "very thin or
 * flat elements"). See docs/refinement.md.
 *
 * An element is thin when its largest face area exceeds elide_ratio times
 * its smallest. Candidates are taken thinnest first; each collapses its
 * shortest edge (a,b) into one vertex:
 *   - one end on the surface, the other inside: the surface end survives
 *     and keeps its position and data;
 *   - both inside: the lower index survives, at the midpoint, with the mean
 *     of the two ends' data;
 *   - both on the surface: only if (a,b) is an edge of the surface
 *     triangulation (else skipped: it would pinch the surface); midpoint.
 * Elements containing both ends disappear. The collapse is accepted only if
 *   (1) every changed element keeps a positive volume,
 *   (2) the minimum quality (sp_tet_quality) over the changed elements is not
 *       below that over the elements of the two stars before,
 *   (3) no face is shared by more than two elements, no element is
 *       duplicated, no vertex is left without an element,
 *   (4) the surface stays closed and 2-manifold along edges (every surface
 *       edge touched has 0 or 2 surface triangles) with its Euler
 *       characteristic unchanged.
 * All checks are local (the stars of a and b), with the surface kept as
 * incremental edge and vertex counts. A vertex takes part in at most one
 * collapse per call; further collapses happen at the next call.
 * Transactional: the mesh is rebuilt in new arrays and swapped at the end.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rebuild.h"
#include "memory.h"
#include "refine.h"
#include "solver.h"

static const int FACE[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

static double tri_area(const double *a, const double *b, const double *c)
{
    double u[3], v[3];
    for (int k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        v[k] = c[k] - a[k];
    }
    double n0 = u[1] * v[2] - u[2] * v[1], n1 = u[2] * v[0] - u[0] * v[2],
           n2 = u[0] * v[1] - u[1] * v[0];
    return 0.5 * sqrt(n0 * n0 + n1 * n1 + n2 * n2);
}

static double face_ratio(const double *X, const int *c)
{
    double lo = INFINITY, hi = 0;
    for (int f = 0; f < 4; f++) {
        double A = tri_area(&X[3 * c[FACE[f][0]]], &X[3 * c[FACE[f][1]]], &X[3 * c[FACE[f][2]]]);
        lo = A < lo ? A : lo;
        hi = A > hi ? A : hi;
    }
    return lo > 0 ? hi / lo : INFINITY;
}

static double quality(const double *X, const int *c)
{
    return sp_tet_quality(&X[3 * c[0]], &X[3 * c[1]], &X[3 * c[2]], &X[3 * c[3]]);
}

/* Does the tetrahedron cc have both a and b among its vertices? */
static int has_edge(const int *cc, int a, int b)
{
    int hasa = 0, hasb = 0;
    for (int k = 0; k < 4; k++) {
        hasa |= cc[k] == a;
        hasb |= cc[k] == b;
    }
    return hasa && hasb;
}

static void sort_n(int *v, int n)
{
    for (int i = 1; i < n; i++)
        for (int j = i; j > 0 && v[j - 1] > v[j]; j--) {
            int t = v[j];
            v[j] = v[j - 1];
            v[j - 1] = t;
        }
}

typedef struct cand {
    double r;
    int e;
} cand;

static int cmp_cand(const void *pa, const void *pb)
{
    const cand *a = pa, *b = pb;
    if (a->r != b->r)
        return a->r > b->r ? -1 : 1;
    return (a->e > b->e) - (a->e < b->e);
}

typedef struct face3 {
    int v[3];  /* sorted */
    int o[3];  /* as in the element */
} face3;

static int cmp_face3(const void *pa, const void *pb)
{
    const face3 *a = pa, *b = pb;
    for (int i = 0; i < 3; i++)
        if (a->v[i] != b->v[i])
            return a->v[i] < b->v[i] ? -1 : 1;
    return 0;
}

/* growable scratch arrays */
typedef struct buf {
    void *p;
    size_t n, cap, sz;
} buf;

static void *buf_push(buf *b)
{
    if (b->n == b->cap) {
        size_t cap = b->cap ? 2 * b->cap : 64;
        void *q = sp_realloc(b->p, cap * b->sz);
        if (!q)
            return NULL;
        b->p = q;
        b->cap = cap;
    }
    return (char *)b->p + b->sz * b->n++;
}

/* Faces containing vertex a or b of the elements els (conn C) that occur
 * exactly once among them: appended to tris (3 ints each). */
static int once_faces(const int *C, const int *els, int nel, int a, int b, buf *fb, buf *tris)
{
    fb->n = 0;
    for (int i = 0; i < nel; i++) {
        const int *c = &C[4 * els[i]];
        for (int f = 0; f < 4; f++) {
            int o[3] = {c[FACE[f][0]], c[FACE[f][1]], c[FACE[f][2]]};
            if (o[0] != a && o[1] != a && o[2] != a && o[0] != b && o[1] != b && o[2] != b)
                continue;
            face3 *F = buf_push(fb);
            if (!F)
                return -1;
            memcpy(F->o, o, sizeof o);
            memcpy(F->v, o, sizeof o);
            sort_n(F->v, 3);
        }
    }
    face3 *F = fb->p;
    if (fb->n)
        qsort(F, fb->n, sizeof *F, cmp_face3);
    for (size_t i = 0; i < fb->n;) {
        size_t j = i + 1;
        while (j < fb->n && cmp_face3(&F[i], &F[j]) == 0)
            j++;
        if (j - i > 2)
            return 1; /* non-manifold */
        if (j - i == 1) {
            for (int k = 0; k < 3; k++)
                if (!buf_push(tris))
                    return -1;
            int *T = (int *)tris->p + tris->n - 3;
            memcpy(T, F[i].o, 3 * sizeof *T);
        }
        i = j;
    }
    return 0;
}

/* The incremental surface: surface-triangle counts per edge and vertex. */
typedef struct surf {
    sp_ehash h;
    int *vcount;
    long V, E, F;
} surf;

static int surf_tri(surf *s, const int *t, int sign)
{
    for (int j = 0; j < 3; j++) {
        int *c = sp_ehash_get(&s->h, sp_ekey(t[j], t[(j + 1) % 3]), 0, NULL);
        if (!c)
            return -1;
        if (*c == 0 && sign > 0)
            s->E++;
        *c += sign;
        if (*c == 0 && sign < 0)
            s->E--;
        if (s->vcount[t[j]] == 0 && sign > 0)
            s->V++;
        s->vcount[t[j]] += sign;
        if (s->vcount[t[j]] == 0 && sign < 0)
            s->V--;
    }
    s->F += sign;
    return 0;
}

static int surf_apply(surf *s, const int *tri, size_t n, int sign)
{
    for (size_t i = 0; i < n; i++)
        if (surf_tri(s, &tri[3 * i], sign))
            return -1;
    return 0;
}

int sprout_mesh_elide(sprout_ctx *ctx, sprout_mesh *m, int *ncollapsed)
{
    if (ncollapsed)
        *ncollapsed = 0;
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, m);
    if (m->type != SPROUT_T4)
        return sp_error(ctx, SPROUT_EINVAL,
                        "elide: only tetrahedral meshes can be elided (this one is P6)");
    const double ratio = SP_OPT(ctx, SP_OPT_ELIDE_RATIO);
    const int nv = m->nv, ne = m->ne;
    int rc = SPROUT_OK, ncol = 0;

    int *C = sp_malloc((size_t)4 * ne * sizeof *C);
    double *X = sp_malloc((size_t)3 * nv * sizeof *X);
    double *X0 = sp_malloc((size_t)3 * nv * sizeof *X0);
    unsigned char *alive = sp_malloc((size_t)ne + 1);
    unsigned char *touched = sp_calloc((size_t)nv + 1, 1);
    unsigned char *vdead = sp_calloc((size_t)nv + 1, 1);
    int *into = sp_malloc((size_t)(nv + 1) * sizeof *into);     /* b -> survivor a */
    unsigned char *mode = sp_calloc((size_t)nv + 1, 1);          /* at survivor: 1 mean */
    int *vstart = sp_calloc((size_t)nv + 2, sizeof *vstart);
    int *vel = sp_malloc((size_t)4 * ne * sizeof *vel);
    int *emark = sp_calloc((size_t)ne + 1, sizeof *emark);
    cand *cands = sp_malloc((size_t)(ne + 1) * sizeof *cands);
    surf S = {{0}, NULL, 0, 0, 0};
    S.vcount = sp_calloc((size_t)nv + 1, sizeof *S.vcount);
    buf star = {0, 0, 0, sizeof(int)}, after = {0, 0, 0, sizeof(int)},
        fb = {0, 0, 0, sizeof(face3)}, tb = {0, 0, 0, sizeof(int)},
        ta = {0, 0, 0, sizeof(int)};
    int *sortd = NULL;
    if (!C || !X || !X0 || !alive || !touched || !vdead || !into || !mode || !vstart || !vel ||
        !emark || !cands || !S.vcount || sp_ehash_init(&S.h, (size_t)(3 * m->nsurf / 2 + 8)))
        goto nomem;
    memcpy(C, m->conn, (size_t)4 * ne * sizeof *C);
    memcpy(X, m->x, (size_t)3 * nv * sizeof *X);
    memcpy(X0, m->x0, (size_t)3 * nv * sizeof *X0);
    memset(alive, 1, (size_t)ne);
    for (int i = 0; i < nv; i++)
        into[i] = i;
    /* vertex -> elements */
    for (int i = 0; i < 4 * ne; i++)
        vstart[C[i] + 1]++;
    for (int i = 0; i < nv; i++)
        vstart[i + 1] += vstart[i];
    {
        int *fill = sp_malloc((size_t)(nv + 1) * sizeof *fill);
        if (!fill)
            goto nomem;
        memcpy(fill, vstart, (size_t)nv * sizeof *fill);
        for (int e = 0; e < ne; e++)
            for (int k = 0; k < 4; k++)
                vel[fill[C[4 * e + k]]++] = e;
        free(fill);
    }
    if (surf_apply(&S, m->surf, (size_t)m->nsurf, 1))
        goto nomem;

    int nc = 0;
    for (int e = 0; e < ne; e++) {
        double r = face_ratio(X, &C[4 * e]);
        if (r > ratio)
            cands[nc++] = (cand){r, e};
    }
    qsort(cands, (size_t)nc, sizeof *cands, cmp_cand);

    int stamp = 0;
    for (int ci = 0; ci < nc; ci++) {
        int e = cands[ci].e;
        if (!alive[e])
            continue;
        const int *c = &C[4 * e];
        if (!(face_ratio(X, c) > ratio))
            continue;
        /* shortest edge, ties by vertex indices */
        int a = -1, b = -1;
        double best = INFINITY;
        for (int i = 0; i < 4; i++)
            for (int j = i + 1; j < 4; j++) {
                int p = c[i] < c[j] ? c[i] : c[j], q = c[i] < c[j] ? c[j] : c[i];
                double l = 0;
                for (int k = 0; k < 3; k++)
                    l += (X[3 * p + k] - X[3 * q + k]) * (X[3 * p + k] - X[3 * q + k]);
                if (l < best || (l == best && (p < a || (p == a && q < b)))) {
                    best = l;
                    a = p;
                    b = q;
                }
            }
        if (touched[a] || touched[b])
            continue;
        int sa = S.vcount[a] > 0, sb = S.vcount[b] > 0, mean = 0;
        if (sa && sb) {
            if (sp_ehash_find(&S.h, sp_ekey(a, b)) <= 0)
                continue; /* an inner edge between two surface vertices */
            mean = 1;
        } else if (sb) {
            int t = a; a = b; b = t;  /* the surface end survives */
        } else if (!sa) {
            mean = 1;                 /* both inside: midpoint, lower index */
        }
        double p[3];
        for (int k = 0; k < 3; k++)
            p[k] = mean ? 0.5 * (X[3 * a + k] + X[3 * b + k]) : X[3 * a + k];

        /* the star of a and b */
        stamp++;
        star.n = 0;
        for (int s = 0; s < 2; s++) {
            int v = s ? b : a;
            for (int i = vstart[v]; i < vstart[v + 1]; i++) {
                int el = vel[i];
                if (!alive[el] || emark[el] == stamp)
                    continue;
                emark[el] = stamp;
                int *q = buf_push(&star);
                if (!q)
                    goto nomem;
                *q = el;
            }
        }
        const int *st = star.p;
        int nst = (int)star.n;
        /* before: quality and surface triangles */
        double qbefore = INFINITY;
        for (int i = 0; i < nst; i++) {
            double q = quality(X, &C[4 * st[i]]);
            qbefore = q < qbefore ? q : qbefore;
        }
        tb.n = 0;
        int r1 = once_faces(C, st, nst, a, b, &fb, &tb);
        if (r1 < 0)
            goto nomem;
        if (r1 > 0)
            continue;
        /* after: substitute b -> a at p */
        after.n = 0;
        int ok = 1;
        double qafter = INFINITY;
        double xa[3];
        memcpy(xa, &X[3 * a], sizeof xa);
        memcpy(&X[3 * a], p, sizeof p);
        for (int i = 0; i < nst && ok; i++) {
            const int *cc = &C[4 * st[i]];
            if (has_edge(cc, a, b))
                continue;
            int *q = NULL;
            for (int k = 0; k < 4; k++) {
                q = buf_push(&after);
                if (!q) {
                    memcpy(&X[3 * a], xa, sizeof xa);
                    goto nomem;
                }
                *q = cc[k] == b ? a : cc[k];
            }
            const int *nc4 = (int *)after.p + after.n - 4;
            double V = sp_tet_volume(&X[3 * nc4[0]], &X[3 * nc4[1]], &X[3 * nc4[2]],
                                     &X[3 * nc4[3]]);
            if (!(V > 0))
                ok = 0;
            double qq = quality(X, nc4);
            qafter = qq < qafter ? qq : qafter;
        }
        memcpy(&X[3 * a], xa, sizeof xa);
        int nafter = (int)after.n / 4;
        if (!ok || nafter == 0 || !(qafter >= qbefore))
            continue;
        /* no duplicate elements among the changed ones */
        free(sortd);
        if (!(sortd = sp_malloc((size_t)4 * nafter * sizeof *sortd)))
            goto nomem;
        memcpy(sortd, after.p, (size_t)4 * nafter * sizeof *sortd);
        for (int i = 0; i < nafter; i++)
            sort_n(&sortd[4 * i], 4);
        for (int i = 0; i < nafter && ok; i++)
            for (int j = i + 1; j < nafter && ok; j++)
                if (memcmp(&sortd[4 * i], &sortd[4 * j], 4 * sizeof *sortd) == 0)
                    ok = 0;
        if (!ok)
            continue;
        /* no orphaned vertex: every vertex of a removed element keeps one */
        for (int i = 0; i < nst && ok; i++) {
            const int *cc = &C[4 * st[i]];
            if (!has_edge(cc, a, b))
                continue;
            for (int k = 0; k < 4 && ok; k++) {
                int v = cc[k];
                if (v == a || v == b)
                    continue;
                int keep = 0;
                for (int j = vstart[v]; j < vstart[v + 1] && !keep; j++) {
                    int el = vel[j];
                    if (!alive[el])
                        continue;
                    const int *c2 = &C[4 * el];
                    int ha = 0, hb = 0;
                    for (int t = 0; t < 4; t++) {
                        ha |= c2[t] == a;
                        hb |= c2[t] == b;
                    }
                    keep = !(ha && hb);
                }
                ok = keep;
            }
        }
        if (!ok)
            continue;
        /* faces of the changed elements: at most two each; the new surface */
        {
            int *seq = sp_malloc((size_t)(nafter + 1) * sizeof *seq);
            if (!seq)
                goto nomem;
            for (int i = 0; i < nafter; i++)
                seq[i] = i;
            ta.n = 0;
            int r2 = once_faces(after.p, seq, nafter, a, a, &fb, &ta);
            free(seq);
            if (r2 < 0)
                goto nomem;
            if (r2 > 0)
                continue;
        }
        /* the surface: remove the old triangles, add the new, check */
        long V0 = S.V, E0 = S.E, F0 = S.F;
        if (surf_apply(&S, tb.p, tb.n / 3, -1) || surf_apply(&S, ta.p, ta.n / 3, 1))
            goto nomem;
        for (int pass = 0; pass < 2 && ok; pass++) {
            const buf *B = pass ? &ta : &tb;
            const int *T = B->p;
            for (size_t i = 0; i < B->n && ok; i += 3)
                for (int j = 0; j < 3 && ok; j++) {
                    int cnt = sp_ehash_find(&S.h, sp_ekey(T[i + j], T[i + (j + 1) % 3]));
                    ok = cnt == 0 || cnt == 2;
                }
        }
        if (S.vcount[b] != 0)
            ok = 0;
        if (ok && (S.V - S.E + S.F) != (V0 - E0 + F0))
            ok = 0;
        if (!ok) {
            if (surf_apply(&S, ta.p, ta.n / 3, -1) || surf_apply(&S, tb.p, tb.n / 3, 1))
                goto nomem;
            continue;
        }
        /* accept */
        for (int i = 0; i < nst; i++) {
            int *cc = &C[4 * st[i]];
            if (has_edge(cc, a, b))
                alive[st[i]] = 0;
            else
                for (int k = 0; k < 4; k++)
                    if (cc[k] == b)
                        cc[k] = a;
        }
        memcpy(&X[3 * a], p, sizeof p);
        if (mean)
            for (int k = 0; k < 3; k++)
                X0[3 * a + k] = 0.5 * (X0[3 * a + k] + X0[3 * b + k]);
        vdead[b] = 1;
        into[b] = a;
        mode[a] = (unsigned char)mean;
        touched[a] = touched[b] = 1;
        ncol++;
    }
    if (ncol == 0)
        goto done;

    /* ---- rebuild: compact vertices and elements into new arrays */
    {
        int nv2 = 0, ne2 = 0, fail = 0, nf = m->nfields, ns = m->nsets;
        int *newv = sp_malloc((size_t)(nv + 1) * sizeof *newv);
        int *oldv = sp_malloc((size_t)(nv + 1) * sizeof *oldv);
        int *olde = sp_malloc((size_t)(ne + 1) * sizeof *olde);
        if (!newv || !oldv || !olde) {
            free(newv);
            free(oldv);
            free(olde);
            goto nomem;
        }
        for (int i = 0; i < nv; i++) {
            newv[i] = vdead[i] ? -1 : nv2;
            if (!vdead[i])
                oldv[nv2++] = i;
        }
        for (int e = 0; e < ne; e++)
            if (alive[e])
                olde[ne2++] = e;
        /* the partner b of a survivor a (for means) */
        int *partner = sp_malloc((size_t)(nv + 1) * sizeof *partner);
        sp_mesh_next nx;
        sp_solver_forget(ctx, m); /* what the solver keeps for the old topology */
        if (sp_mesh_next_init(&nx, m, nv2, ne2) || !partner)
            fail = 1;
        if (!fail) {
            for (int i = 0; i < nv; i++)
                partner[i] = -1;
            for (int i = 0; i < nv; i++)
                if (vdead[i])
                    partner[into[i]] = i;
            for (int i = 0; i < ne2; i++)
                for (int k = 0; k < 4; k++)
                    nx.conn[4 * i + k] = newv[C[4 * olde[i] + k]];
            for (int i = 0; i < nv2; i++) {
                memcpy(&nx.x[3 * i], &X[3 * oldv[i]], 3 * sizeof *nx.x);
                memcpy(&nx.x0[3 * i], &X0[3 * oldv[i]], 3 * sizeof *nx.x0);
            }
            /* per-vertex data: survivor's, or the mean for midpoints; a
             * midpoint is clamped if either end was; fixed masks are the
             * union over both ends whatever the mode */
            for (int i = 0; i < nv2; i++) {
                int o = oldv[i], pb = partner[o];
                sp_mesh_next_vertex(&nx, m, i, o, pb >= 0 && mode[o] ? pb : -1);
            }
            for (int f = 0; f < nf; f++) {
                const sp_field *F = &m->fields[f];
                if (F->clamp)
                    for (int i = 0; i < nv2; i++) {
                        int o = oldv[i], pb = partner[o];
                        nx.fc[f][i] = F->clamp[o] || (pb >= 0 && mode[o] && F->clamp[pb]);
                    }
            }
            if (m->fixed)
                for (int i = 0; i < nv2; i++) {
                    int o = oldv[i], pb = partner[o];
                    nx.fixed[i] = m->fixed[o] | (pb >= 0 ? m->fixed[pb] : 0);
                }
        }
        for (int s = 0; !fail && s < ns; s++) {
            const sp_set *st2 = &m->sets[s];
            unsigned char *mark = sp_mesh_next_mark_set(&nx, m, s);
            for (int i = 0; i < nv; i++)
                if (vdead[i] && mark[i] && mode[into[i]])
                    mark[into[i]] = 1; /* midpoint merge: union */
            int n = 0;
            for (int i = 0; i < nv2; i++)
                n += mark[oldv[i]];
            int *sv = nx.sv[s] = sp_malloc((size_t)(n + 1) * sizeof *sv);
            if (!sv) {
                fail = 1;
                break;
            }
            /* keep the set's order, dropping the removed vertices */
            for (int i = 0; i < st2->n; i++) {
                int o = st2->verts[i];
                if (!vdead[o] && mark[o]) {
                    sv[nx.sn[s]++] = newv[o];
                    mark[o] = 0;
                }
            }
            for (int i = 0; i < nv2; i++)
                if (mark[oldv[i]])
                    sv[nx.sn[s]++] = i;
        }
        if (!fail)
            sp_mesh_next_copy_elements(&nx, m, olde);
        if (fail)
            rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory eliding thin elements");
        else
            rc = sp_mesh_next_commit(ctx, m, &nx);
        sp_mesh_next_free(&nx);
        if (!rc) {
            if (ncollapsed)
                *ncollapsed = ncol; /* reported on the stage line (lib/run.c) */
        }
        free(partner);
        free(newv);
        free(oldv);
        free(olde);
    }
    goto done;
nomem:
    rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory eliding thin elements");
done:
    free(C);
    free(X);
    free(X0);
    free(alive);
    free(touched);
    free(vdead);
    free(into);
    free(mode);
    free(vstart);
    free(vel);
    free(emark);
    free(cands);
    free(S.vcount);
    sp_ehash_free(&S.h);
    free(star.p);
    free(after.p);
    free(fb.p);
    free(tb.p);
    free(ta.p);
    free(sortd);
    return rc;
}

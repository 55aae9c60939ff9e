/*
 * butterfly.c: butterfly subdivision (Dyn, Levin & Gregory, ACM TOG 1990)
 * for the new vertex of a split surface edge (formulation step 9; the paper's
 * section 2.2, figure 5).
 *
 * For the surface edge (a,b) with the two surface triangles (a,b,c) and
 * (b,a,d), and e1, e2 (resp. e3, e4) the far vertices of the triangles
 * across the other two edges (b,c), (c,a) of (a,b,c) (resp. (a,d), (d,b) of
 * (b,a,d)):
 *
 *     p = 1/2 (a + b) + 2w (c + d) - w (e1 + e2 + e3 + e4),   w = 1/16.
 *
 * Missing stencil points (only at a surface border, impossible on the
 * closed surface of a tetrahedral mesh, but handled):
 *   - a far vertex e across edge (p,q) of triangle (p,q,r) is missing when
 *     (p,q) is not in exactly two surface triangles: it is replaced by its
 *     parallelogram estimate p + q - r, i.e. its weight -w is folded back
 *     as -w onto p and q and +w onto r;
 *   - the edge (a,b) itself not in exactly two surface triangles: midpoint.
 * Both rules keep the weights summing to one and reproduce linear
 * functions exactly, as the full stencil does.
 *
 * Also: the edge hash (sp_ehash) and the closed-surface check shared by
 * refinement and elision.
 */
#include <stdlib.h>
#include <string.h>

#include "butterfly.h"
#include "memory.h"

/* ------------------------------------------------------------ edge hash */

static size_t ehash_slot(uint64_t k, size_t mask)
{
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdULL;
    k ^= k >> 33;
    k *= 0xc4ceb9fe1a85ec53ULL;
    k ^= k >> 33;
    return (size_t)k & mask;
}

int sp_ehash_init(sp_ehash *h, size_t expected)
{
    size_t cap = 16;
    while (cap < 2 * expected + 16)
        cap <<= 1;
    h->key = sp_calloc(cap, sizeof *h->key);
    h->val = sp_malloc(cap * sizeof *h->val);
    h->cap = cap;
    h->n = 0;
    if (!h->key || !h->val) {
        sp_ehash_free(h);
        return -1;
    }
    return 0;
}

void sp_ehash_free(sp_ehash *h)
{
    free(h->key);
    free(h->val);
    h->key = NULL;
    h->val = NULL;
    h->cap = h->n = 0;
}

static int ehash_grow(sp_ehash *h)
{
    sp_ehash g;
    if (sp_ehash_init(&g, h->cap))
        return -1;
    for (size_t i = 0; i < h->cap; i++)
        if (h->key[i]) {
            size_t s = ehash_slot(h->key[i], g.cap - 1);
            while (g.key[s])
                s = (s + 1) & (g.cap - 1);
            g.key[s] = h->key[i];
            g.val[s] = h->val[i];
            g.n++;
        }
    sp_ehash_free(h);
    *h = g;
    return 0;
}

int *sp_ehash_get(sp_ehash *h, uint64_t k, int def, int *inserted)
{
    if (2 * (h->n + 1) > h->cap && ehash_grow(h))
        return NULL;
    size_t mask = h->cap - 1, s = ehash_slot(k, mask);
    while (h->key[s]) {
        if (h->key[s] == k) {
            if (inserted)
                *inserted = 0;
            return &h->val[s];
        }
        s = (s + 1) & mask;
    }
    h->key[s] = k;
    h->val[s] = def;
    h->n++;
    if (inserted)
        *inserted = 1;
    return &h->val[s];
}

int sp_ehash_find(const sp_ehash *h, uint64_t k)
{
    if (!h->cap)
        return -1;
    size_t mask = h->cap - 1, s = ehash_slot(k, mask);
    while (h->key[s]) {
        if (h->key[s] == k)
            return h->val[s];
        s = (s + 1) & mask;
    }
    return -1;
}

/* ------------------------------------------------------ surface adjacency */

typedef struct sedge {
    int t[2];  /* the first two triangles */
    int cnt;   /* triangles on this edge */
} sedge;

struct sp_surface_adj {
    int ntri;
    const int *tri;  /* borrowed: m->surf */
    sp_ehash h;      /* edge -> index in e */
    sedge *e;
    int ne, cape;
};

int sp_surface_adj_build(sprout_ctx *ctx, const sprout_mesh *m, sp_surface_adj **out)
{
    *out = NULL;
    sp_surface_adj *s = sp_calloc(1, sizeof *s);
    if (!s)
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory building surface adjacency");
    s->ntri = m->nsurf;
    s->tri = m->surf;
    s->cape = 3 * m->nsurf / 2 + 8;
    s->e = sp_malloc((size_t)s->cape * sizeof *s->e);
    if (!s->e || sp_ehash_init(&s->h, (size_t)s->cape))
        goto nomem;
    for (int t = 0; t < m->nsurf; t++)
        for (int j = 0; j < 3; j++) {
            int a = m->surf[3 * t + j], b = m->surf[3 * t + (j + 1) % 3], ins;
            int *slot = sp_ehash_get(&s->h, sp_ekey(a, b), s->ne, &ins);
            if (!slot)
                goto nomem;
            if (ins) {
                if (s->ne == s->cape) {
                    int cap = 2 * s->cape;
                    sedge *ne = sp_realloc(s->e, (size_t)cap * sizeof *ne);
                    if (!ne)
                        goto nomem;
                    s->e = ne;
                    s->cape = cap;
                }
                s->e[s->ne].t[0] = s->e[s->ne].t[1] = -1;
                s->e[s->ne].cnt = 0;
                s->ne++;
            }
            sedge *se = &s->e[*slot];
            if (se->cnt < 2)
                se->t[se->cnt] = t;
            se->cnt++;
        }
    *out = s;
    return SPROUT_OK;
nomem:
    sp_surface_adj_free(&s);
    return sp_error(ctx, SPROUT_ENOMEM, "out of memory building surface adjacency");
}

void sp_surface_adj_free(sp_surface_adj **ps)
{
    if (!ps || !*ps)
        return;
    sp_ehash_free(&(*ps)->h);
    free((*ps)->e);
    free(*ps);
    *ps = NULL;
}

static const sedge *find_edge(const sp_surface_adj *s, int a, int b)
{
    int i = sp_ehash_find(&s->h, sp_ekey(a, b));
    return i < 0 ? NULL : &s->e[i];
}

int sp_surface_is_edge(const sp_surface_adj *s, int a, int b)
{
    return find_edge(s, a, b) != NULL;
}

/* The vertex of triangle t that is neither a nor b. */
static int third(const sp_surface_adj *s, int t, int a, int b)
{
    const int *v = &s->tri[3 * t];
    for (int j = 0; j < 3; j++)
        if (v[j] != a && v[j] != b)
            return v[j];
    return -1;
}

static void add(int *n, int idx[8], double w[8], int v, double wt)
{
    for (int i = 0; i < *n; i++)
        if (idx[i] == v) {
            w[i] += wt;
            return;
        }
    idx[*n] = v;
    w[*n] = wt;
    (*n)++;
}

/* The far point across edge (p,q) of triangle t = (p,q,r): weight wt. */
static int far_point(const sp_surface_adj *s, int t, int p, int q, int r, double wt, int *n,
                     int idx[8], double w[8])
{
    const sedge *se = find_edge(s, p, q);
    if (se && se->cnt == 2) {
        int u = se->t[0] == t ? se->t[1] : se->t[0];
        int e = third(s, u, p, q);
        if (e >= 0) {
            add(n, idx, w, e, wt);
            return 0;
        }
    }
    /* missing: e ~ p + q - r */
    add(n, idx, w, p, wt);
    add(n, idx, w, q, wt);
    add(n, idx, w, r, -wt);
    return 1;
}

int sp_butterfly_stencil(const sp_surface_adj *s, int a, int b, int *n, int idx[8], double w[8])
{
    const double W = SP_BUTTERFLY_W;
    *n = 0;
    const sedge *se = find_edge(s, a, b);
    int c = -1, d = -1;
    if (se && se->cnt == 2) {
        c = third(s, se->t[0], a, b);
        d = third(s, se->t[1], a, b);
    }
    if (c < 0 || d < 0 || c == d) {
        add(n, idx, w, a, 0.5);
        add(n, idx, w, b, 0.5);
        return 0;
    }
    add(n, idx, w, a, 0.5);
    add(n, idx, w, b, 0.5);
    add(n, idx, w, c, 2 * W);
    add(n, idx, w, d, 2 * W);
    int folded = 0;
    folded += far_point(s, se->t[0], b, c, a, -W, n, idx, w);
    folded += far_point(s, se->t[0], c, a, b, -W, n, idx, w);
    folded += far_point(s, se->t[1], a, d, b, -W, n, idx, w);
    folded += far_point(s, se->t[1], d, b, a, -W, n, idx, w);
    return folded ? 2 : 1;
}

void sp_stencil_apply(int n, const int *idx, const double *w, const double *X, double out[3])
{
    out[0] = out[1] = out[2] = 0;
    for (int i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            out[k] += w[i] * X[3 * idx[i] + k];
}

/* ------------------------------------------------------- surface check */

int sp_surface_check(const int *tri, int ntri, int *euler)
{
    sp_ehash h;
    if (sp_ehash_init(&h, (size_t)(3 * ntri / 2 + 8)))
        return -1;
    int ok = 1, nedge = 0, maxv = -1;
    for (int t = 0; t < ntri; t++)
        for (int j = 0; j < 3; j++) {
            int a = tri[3 * t + j], b = tri[3 * t + (j + 1) % 3], ins;
            maxv = a > maxv ? a : maxv;
            int *c = sp_ehash_get(&h, sp_ekey(a, b), 0, &ins);
            if (!c) {
                sp_ehash_free(&h);
                return -1;
            }
            nedge += ins;
            (*c)++;
        }
    for (size_t i = 0; i < h.cap; i++)
        if (h.key[i] && h.val[i] != 2)
            ok = 0;
    sp_ehash_free(&h);
    unsigned char *used = sp_calloc((size_t)maxv + 2, 1);
    if (!used)
        return -1;
    int nvert = 0;
    for (int i = 0; i < 3 * ntri; i++)
        if (!used[tri[i]]) {
            used[tri[i]] = 1;
            nvert++;
        }
    free(used);
    if (euler)
        *euler = nvert - nedge + ntri;
    return ok;
}

/*
 * rebuild.c: the new arrays of a tetrahedral mesh being rebuilt by
 * refinement or elision, and their transactional swap (lib/rebuild.h).
 */
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "element.h"
#include "memory.h"
#include "rebuild.h"

/* The per-element arrays: young, resid and the element outputs (as
 * kept: floats, sp_out_width per element). */
#define SP_NEXT_NELEM (2 + SP_NOUT_EL)
typedef struct elem_arr {
    size_t moff;  /* offset of the pointer in struct sprout_mesh */
    size_t noff;  /* and in sp_mesh_next */
    size_t size;  /* bytes per element; 0 = the residual strain's SP_RESID_N doubles per point */
} elem_arr;

#define EA(f, s) {offsetof(sprout_mesh, f), offsetof(sp_mesh_next, f), s}
#define EO(k) EA(out[k], 6 * sizeof(float) / (k < SPROUT_OUT_VORTICITY ? 1 : 2))
static const elem_arr ELEM[SP_NEXT_NELEM] = {
    EA(young, sizeof(double)), EA(resid, 0), EO(0), EO(1), EO(2), EO(3), EO(4), EO(5),
};
#undef EO
#undef EA

static const char *mesh_src(const sprout_mesh *m, int k)
{
    return *(char *const *)((const char *)m + ELEM[k].moff);
}

static void **mesh_slot(sprout_mesh *m, int k)
{
    return (void **)((char *)m + ELEM[k].moff);
}

static void **next_slot(sp_mesh_next *n, int k)
{
    return (void **)((char *)n + ELEM[k].noff);
}

static size_t elem_size(int k)
{
    return ELEM[k].size ? ELEM[k].size
                        : SP_RESID_N * sizeof(double) * (size_t)sp_element_nqp(SPROUT_T4);
}

int sp_mesh_next_init(sp_mesh_next *n, const sprout_mesh *m, int nv2, int ne2)
{
    memset(n, 0, sizeof *n);
    n->nv = nv2;
    n->ne = ne2;
    n->nf = m->nfields;
    n->ns = m->nsets;
    n->conn = sp_malloc((size_t)4 * ne2 * sizeof *n->conn);
    n->x = sp_malloc((size_t)3 * nv2 * sizeof *n->x);
    n->x0 = sp_malloc((size_t)3 * nv2 * sizeof *n->x0);
    n->fv = sp_calloc((size_t)n->nf + 1, sizeof *n->fv);
    n->fp = sp_calloc((size_t)n->nf + 1, sizeof *n->fp);
    n->fc = sp_calloc((size_t)n->nf + 1, sizeof *n->fc);
    n->sv = sp_calloc((size_t)n->ns + 1, sizeof *n->sv);
    n->sn = sp_calloc((size_t)n->ns + 1, sizeof *n->sn);
    if (!n->conn || !n->x || !n->x0 || !n->fv || !n->fp || !n->fc || !n->sv || !n->sn)
        return -1;
    for (int f = 0; f < n->nf; f++) {
        const sp_field *F = &m->fields[f];
        if (!(n->fv[f] = sp_malloc((size_t)nv2 * sizeof *n->fv[f] + 1)))
            return -1;
        if (F->prod && !(n->fp[f] = sp_malloc((size_t)nv2 * sizeof *n->fp[f] + 1)))
            return -1;
        if (F->clamp && !(n->fc[f] = sp_malloc((size_t)nv2 + 1)))
            return -1;
    }
    if (n->ns > 0 && !(n->mark = sp_malloc((size_t)m->nv + 1)))
        return -1;
    n->nes = m->nesets;
    n->ev = sp_calloc((size_t)n->nes + 1, sizeof *n->ev);
    n->en = sp_calloc((size_t)n->nes + 1, sizeof *n->en);
    if (!n->ev || !n->en)
        return -1;
    if (n->nes > 0 && !(n->emark = sp_malloc((size_t)m->ne + 1)))
        return -1;
    if (m->fixed && !(n->fixed = sp_malloc((size_t)nv2 + 1)))
        return -1;
    for (int k = 0; k < SP_NEXT_NELEM; k++)
        if (mesh_src(m, k) &&
            !(*next_slot(n, k) = sp_malloc(elem_size(k) * (size_t)ne2 + 1)))
            return -1;
    if (m->out_u && !(n->out_u = sp_malloc((size_t)3 * nv2 * sizeof *n->out_u + 1)))
        return -1;
    return 0;
}

void sp_mesh_next_free(sp_mesh_next *n)
{
    for (int f = 0; f < n->nf; f++) {
        if (n->fv)
            free(n->fv[f]);
        if (n->fp)
            free(n->fp[f]);
        if (n->fc)
            free(n->fc[f]);
    }
    for (int s = 0; s < n->ns && n->sv; s++)
        free(n->sv[s]);
    for (int s = 0; s < n->nes && n->ev; s++)
        free(n->ev[s]);
    free(n->ev);
    free(n->en);
    free(n->emark);
    free(n->fv);
    free(n->fp);
    free(n->fc);
    free(n->sv);
    free(n->sn);
    free(n->mark);
    free(n->conn);
    free(n->x);
    free(n->x0);
    free(n->fixed);
    for (int k = 0; k < SP_NEXT_NELEM; k++)
        free(*next_slot(n, k));
    free(n->out_u);
    memset(n, 0, sizeof *n);
}

static void mix(double *d, const double *s, int stride, int i, int a, int b)
{
    for (int k = 0; k < stride; k++)
        d[(size_t)stride * i + k] =
            b >= 0 ? 0.5 * (s[(size_t)stride * a + k] + s[(size_t)stride * b + k])
                   : s[(size_t)stride * a + k];
}

void sp_mesh_next_vertex(sp_mesh_next *n, const sprout_mesh *m, int i, int a, int b)
{
    for (int f = 0; f < n->nf; f++) {
        const sp_field *F = &m->fields[f];
        mix(n->fv[f], F->v, 1, i, a, b);
        if (F->prod)
            mix(n->fp[f], F->prod, 1, i, a, b);
    }
    if (m->out_u)
        mix(n->out_u, m->out_u, 3, i, a, b);
}

void sp_mesh_next_copy_elements(sp_mesh_next *n, const sprout_mesh *m, const int *from)
{
    for (int k = 0; k < SP_NEXT_NELEM; k++) {
        const char *src = mesh_src(m, k);
        char *dst = *next_slot(n, k);
        if (!src)
            continue;
        size_t s = elem_size(k);
        for (int i = 0; i < n->ne; i++)
            memcpy(&dst[s * (size_t)i], &src[s * (size_t)from[i]], s);
    }
    /* element sets: new element i is in set s iff from[i] is; i increases,
     * so the new sets come out sorted */
    n->ev_done = 0;
    if (n->nes > 0 && !n->emark)
        return;
    for (int s = 0; s < n->nes; s++) {
        const sp_set *st = &m->esets[s];
        memset(n->emark, 0, (size_t)m->ne);
        for (int k = 0; k < st->n; k++)
            n->emark[st->verts[k]] = 1;
        int cnt = 0;
        for (int i = 0; i < n->ne; i++)
            cnt += n->emark[from[i]];
        free(n->ev[s]);
        if (!(n->ev[s] = sp_malloc((size_t)(cnt + 1) * sizeof *n->ev[s])))
            return; /* reported by the commit */
        n->en[s] = 0;
        for (int i = 0; i < n->ne; i++)
            if (n->emark[from[i]])
                n->ev[s][n->en[s]++] = i;
    }
    n->ev_done = 1;
}

unsigned char *sp_mesh_next_mark_set(sp_mesh_next *n, const sprout_mesh *m, int s)
{
    const sp_set *st = &m->sets[s];
    memset(n->mark, 0, (size_t)m->nv);
    for (int i = 0; i < st->n; i++)
        n->mark[st->verts[i]] = 1;
    return n->mark;
}

int sp_mesh_next_commit(sprout_ctx *ctx, sprout_mesh *m, sp_mesh_next *n)
{
    if (n->nes > 0 && !n->ev_done)
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory carrying the element sets");
    /* topology of the new mesh, built on a shadow copy */
    sprout_mesh tmp = *m;
    tmp.nv = n->nv;
    tmp.ne = n->ne;
    tmp.conn = n->conn;
    tmp.x = n->x;
    tmp.x0 = n->x0;
    tmp.surf = NULL;
    tmp.on_surface = NULL;
    tmp.nsurf = 0;
    int rc = sp_mesh_build_topology(ctx, &tmp);
    if (rc) {
        free(tmp.surf);
        free(tmp.on_surface);
        return rc;
    }
    /* ---- swap */
    free(m->x);
    free(m->x0);
    free(m->conn);
    free(m->surf);
    free(m->on_surface);
    m->x = n->x;
    m->x0 = n->x0;
    m->conn = n->conn;
    n->x = n->x0 = NULL;
    n->conn = NULL;
    m->surf = tmp.surf;
    m->on_surface = tmp.on_surface;
    m->nsurf = tmp.nsurf;
    m->topo_version = tmp.topo_version;
    for (int f = 0; f < n->nf; f++) {
        sp_field *F = &m->fields[f];
        free(F->v);
        F->v = n->fv[f];
        n->fv[f] = NULL;
        if (F->prod) {
            free(F->prod);
            F->prod = n->fp[f];
            n->fp[f] = NULL;
        }
        if (F->clamp) {
            free(F->clamp);
            F->clamp = n->fc[f];
            n->fc[f] = NULL;
        }
    }
    for (int s = 0; s < n->ns; s++) {
        free(m->sets[s].verts);
        m->sets[s].verts = n->sv[s];
        m->sets[s].n = n->sn[s];
        n->sv[s] = NULL;
    }
    for (int s = 0; s < n->nes; s++) {
        free(m->esets[s].verts);
        m->esets[s].verts = n->ev[s];
        m->esets[s].n = n->en[s];
        n->ev[s] = NULL;
    }
    if (m->fixed) {
        free(m->fixed);
        m->fixed = n->fixed;
        n->fixed = NULL;
        m->nfixed = 0;
        for (int i = 0; i < n->nv; i++)
            for (int k = 0; k < 3; k++)
                m->nfixed += (m->fixed[i] >> k) & 1;
    }
    sp_out_forget(m);
    for (int k = 0; k < SP_NEXT_NELEM; k++) {
        void **dst = mesh_slot(m, k), **src = next_slot(n, k);
        if (*dst) {
            free(*dst);
            *dst = *src;
            *src = NULL;
        }
    }
    if (m->out_u) {
        free(m->out_u);
        m->out_u = n->out_u;
        n->out_u = NULL;
    }
    m->nv = n->nv;
    m->ne = n->ne;
    return SPROUT_OK;
}

/*
 * refine.h: private interface of dynamic refinement (lib/refine.c),
 * butterfly placement (lib/butterfly.c) and elision (lib/elide.c).
 * formulation step 9; docs/refinement.md. Not API: exposed for tests.
 */
#ifndef SPROUT_REFINE_H
#define SPROUT_REFINE_H

#include <stdint.h>

#include "internal.h"

/* Local edges of a tetrahedron (v0 v1 v2 v3): edge k joins TET_EDGE[k][0]
 * and TET_EDGE[k][1]; the opposite edge of k is 5 - k. */
extern const int SP_TET_EDGE[6][2];
/* The three local edges of the face opposite local vertex k. */
extern const int SP_TET_FACE_EDGES[4][3];

/* ------------------------------------------------ an edge hash (u64 -> int) */
typedef struct sp_ehash {
    uint64_t *key;   /* 0 = empty (keys are (min+1) << 32 | (max+1)) */
    int *val;
    size_t cap, n;   /* cap a power of two */
} sp_ehash;

static inline uint64_t sp_ekey(int a, int b)
{
    if (a > b) { int t = a; a = b; b = t; }
    return ((uint64_t)(uint32_t)(a + 1) << 32) | (uint64_t)(uint32_t)(b + 1);
}
int sp_ehash_init(sp_ehash *h, size_t expected);
void sp_ehash_free(sp_ehash *h);
/* Slot of key k: the value pointer, inserting `def` if absent (NULL when out
 * of memory). *inserted (may be NULL) says whether it was new. */
int *sp_ehash_get(sp_ehash *h, uint64_t k, int def, int *inserted);
/* Value of k, or -1 if absent. */
int sp_ehash_find(const sp_ehash *h, uint64_t k);

/* ------------------------------------------------------------ mesh edges */
typedef struct sp_edges {
    int n;          /* edges */
    int *v;         /* 2n end vertices, v[2i] < v[2i+1] */
    int *tet_edge;  /* 6 per element: the edge of local edge k */
    sp_ehash h;     /* (a,b) -> edge index, once sp_edges_index made it */
} sp_edges;
/* Edges numbered in order of first appearance in the connectivity. */
int sp_edges_build(sprout_ctx *ctx, const sprout_mesh *m, sp_edges *E);
/* E->h, to look edges up by their ends */
int sp_edges_index(sprout_ctx *ctx, sp_edges *E);
void sp_edges_free(sp_edges *E);

/* The reduction of formulation step 9: repeatedly drop, from every face with
 * exactly two selected edges, the shorter (len; ties: the edge whose
 * (min vertex, max vertex) is smaller is dropped), until every face has 0,
 * 1 or 3. sel is 1 per edge, modified in place. Returns the edges dropped. */
int sp_refine_reduce(const sprout_mesh *m, const sp_edges *E, const double *len,
                     unsigned char *sel);
/* Template of a tetrahedron's 6-bit split pattern (bit k = local edge k):
 * 0 none, 1 one edge, 2 two opposite edges, 3 the edges of one face, 4 all
 * six; -1 if no template matches. */
int sp_refine_template(unsigned pattern);

/* Refine exactly the selected edges of E (after reduction; sel must be
 * reduced). flags: SP_REFINE_MIDPOINTS places every new vertex at its
 * midpoint (no butterfly). Transactional: on error the mesh is unchanged. */
enum { SP_REFINE_MIDPOINTS = 1 };
typedef struct sp_refine_info {
    int nsplit;          /* edges split = new vertices */
    int ncase[5];        /* tetrahedra by template (index as sp_refine_template) */
    int nbutterfly;      /* new vertices placed by butterfly */
    int nfallback;       /* butterfly vertices moved back to the midpoint */
    int ndropped;        /* edges dropped because even midpoints inverted */
    int *parent;         /* if want_parents: 2 per new vertex (malloc'd, caller frees) */
    int want_parents;
} sp_refine_info;
int sp_refine_selected(sprout_ctx *ctx, sprout_mesh *m, sp_edges *E, unsigned char *sel,
                       int flags, sp_refine_info *info);
/* Convenience for tests: select the given vertex pairs (each must be an
 * edge), reduce, refine. */
int sp_refine_pairs(sprout_ctx *ctx, sprout_mesh *m, int npairs, const int *pairs, int flags,
                    sp_refine_info *info);

/* Surface checks used by the tests and by elision: every edge of the
 * triangles tri (3 per triangle) in exactly two triangles; *euler receives
 * V - E + F (V counts vertices used by the triangles). Returns 1 if closed
 * and 2-manifold along edges. */
int sp_surface_check(const int *tri, int ntri, int *euler);

#endif

/*
 * sparse.h: symbolic assembly. The sparsity pattern of a vertex-block
 * matrix (block size bs: 3 for elasticity, 1 for diffusion) in block
 * compressed-row form (BSR: every nonzero bs x bs block's place, both
 * triangles, row-major within the block, block columns sorted in each
 * row; the values of every block, or in symmetric storage of those on and
 * above the diagonal only), the element -> block scatter map, and a colouring of chunks of
 * consecutive elements (no two chunks of one colour share a vertex) so
 * that assembly can run in parallel, keep the mesh order's locality, and
 * still add every entry's contributions in the same order.
 * Built once per mesh topology (STYLE: symbolic separate from numeric);
 * numeric assembly only adds element matrices into values.
 */
#ifndef SPROUT_SPARSE_H
#define SPROUT_SPARSE_H

#include <stddef.h>
#include <stdint.h>

#include "internal.h"

typedef struct sp_pattern {
    int nv, bs, n, npe, ne;
    int nnzb;       /* blocks stored */
    int *rp;        /* nv + 1 block-row pointers */
    int *ci;        /* nnzb block columns, sorted within each row */
    int *dpos;      /* nv: index of the diagonal block of each row */
    uint16_t *offs; /* ne * npe * npe: block (conn[a], conn[b]) of element e
                       is block rp[conn[a]] + offs[(e npe + a) npe + b] */
    uint8_t *offs8; /* or the same in a byte each, when no row has more than
                       256 blocks (tetrahedra: ~15; 16 bytes per tetrahedron
                       less); exactly one of offs and offs8 is set */
    /* symmetric storage (sp_pattern_symmetric): values are kept for the
     * blocks on and above the diagonal only, nslots of them, row by row;
     * block q's values are values[slot[q] bs bs ...], read transposed where
     * q is below the diagonal (ci[q] < its row), which for a matrix
     * assembled symmetric to the bit (elasticity's) is the same numbers.
     * Without it slot is NULL and block q is slot q. */
    int *slot;
    int nslots;
    /* elements in chunks of SP_CHUNK_ELEMS consecutive ones, the chunks
     * coloured so that no two of a colour share a vertex: chunks of one
     * colour may be assembled concurrently, each in element order. They
     * are taken block by block (SP_BLOCK_CHUNKS consecutive chunks), the
     * colours in turn within each: the vertex data and matrix rows a block
     * touches are still in the cache when its next colour comes (the
     * colours swept over the whole mesh once each, 10% slower an assembly
     * at 10^6 vertices); a mesh of one block is taken colour by colour. */
    int nchunks, ncolours, nblocks;
    int *cptr;      /* nblocks * ncolours + 1 pointers into chunks: group
                       (block b, colour c) is b * ncolours + c */
    int *chunks;    /* chunk numbers, group by group, ascending in one */
} sp_pattern;
#define SP_CHUNK_ELEMS 128
#define SP_BLOCK_CHUNKS 512
/* chunks left over when the colours run out share this last colour and
 * are assembled in order on one thread */
#define SP_COLOUR_SERIAL 512
/* the elements [*lo, *hi) of chunk k */
static inline void sp_chunk_range(const sp_pattern *p, int k, int *lo, int *hi)
{
    *lo = k * SP_CHUNK_ELEMS;
    *hi = *lo + SP_CHUNK_ELEMS < p->ne ? *lo + SP_CHUNK_ELEMS : p->ne;
}

/* Rows of at most this many blocks (a vertex and its neighbours): the
 * element -> block map stores each block's place in its row in 16 bits. */
#define SP_PATTERN_MAX_ROW 65535
/* Element callback of sp_pattern_foreach: nonzero when element e fails. */
typedef int (*sp_element_fn)(void *ud, int e);
/* fn(ud, e) for every element, in parallel colour by colour (chunks of a
 * colour concurrently, each chunk in element order), so that fn may add
 * into rows of its element's vertices. Returns the lowest failing element,
 * or -1. */
int sp_pattern_foreach(const sp_pattern *p, sp_element_fn fn, void *ud);

int sp_pattern_build(sprout_ctx *ctx, const sprout_mesh *m, int bs, sp_pattern *p);
/* Each vertex's elements, ascending: vertex v's are (*ie)[(*ip)[v] ..
 * (*ip)[v + 1]) (CSR, nv + 1 and ne * npe entries; freed by the caller).
 * -1 when out of memory (nothing to free). */
int sp_vertex_elements(const sprout_mesh *m, int **ip, int **ie);
/* Keep only the blocks on and above the diagonal (about 45% of the
 * values' memory less); every function here then reads and adds through
 * the slots. SPROUT_ENOMEM (p unchanged) when out of memory. */
int sp_pattern_symmetric(sprout_ctx *ctx, sp_pattern *p);
/* element e's npe * npe places of its blocks in their rows (offs/offs8) */
static inline void sp_pattern_offsets(const sp_pattern *p, int e, int *o)
{
    size_t nn = (size_t)p->npe * p->npe, base = (size_t)e * nn;
    if (p->offs8)
        for (size_t k = 0; k < nn; k++)
            o[k] = p->offs8[base + k];
    else
        for (size_t k = 0; k < nn; k++)
            o[k] = p->offs[base + k];
}
/* where block q's values are (in blocks of bs bs) */
static inline size_t sp_pattern_slot(const sp_pattern *p, int q)
{
    return p->slot ? (size_t)p->slot[q] : (size_t)q;
}
/* whether block (row, col)'s slot holds it transposed, as (col, row): in
 * symmetric storage, a block below the diagonal */
static inline int sp_pattern_transposed(const sp_pattern *p, int row, int col)
{
    return p->slot && col < row;
}
/* prefetch, for writing, the blocks of element e (vertices verts) in
 * values: an assembly that calls it a few elements ahead does not wait for
 * its scattered blocks (half its time without) */
static inline void sp_pattern_prefetch(const sp_pattern *p, int e, const int *verts,
                                       const double *values)
{
    int npe = p->npe, bb = p->bs * p->bs, o[8 * 8];
    sp_pattern_offsets(p, e, o);
    for (int a = 0; a < npe; a++) {
        size_t row = (size_t)p->rp[verts[a]];
        for (int b = 0; b < npe; b++)
            if (!sp_pattern_transposed(p, verts[a], verts[b])) {
                /* the lines of the block's first and last bytes; the
                 * empty asm keeps GCC's vectoriser, which drops prefetches,
                 * off the loop */
                size_t q = sp_pattern_slot(p, (int)(row + o[a * npe + b]));
                const char *blk = (const char *)(values + q * bb);
                __builtin_prefetch(blk, 1);
                __builtin_prefetch(blk + bb * sizeof *values - 1, 1);
                __asm__ __volatile__("" : : "r"(blk));
            }
    }
}
void sp_pattern_free(sp_pattern *p);
/* number of doubles of a values array: nslots (symmetric) or nnzb, times bs bs */
size_t sp_pattern_nvalues(const sp_pattern *p);
/* values += the element matrix Ke (nd x nd row-major, nd = npe*bs, local
 * dof a*bs+i) of element e, whose vertices are verts (npe); rows/columns
 * of dofs with skip[dof] set are left out (skip may be NULL). Elements of
 * one colour may be added concurrently. */
void sp_pattern_add(const sp_pattern *p, int e, const int *verts, const double *Ke,
                    double *values, const unsigned char *skip);
/* the diagonal entry of dof d */
double *sp_pattern_diag(const sp_pattern *p, double *values, int d);
/* y = A x (add = 0) or y += A x (add = 1) for a block CSR matrix of nr
 * block rows with br x bc row-major blocks (br, bc <= 8), parallel over
 * rows: the one matvec kernel of the pattern and of the AMG levels */
void sp_bsr_spmv(int nr, const int *rp, const int *ci, const double *v, int br, int bc,
                 const double *x, double *y, int add);
/* the same with single-precision values (the AMG hierarchy's), summed in
 * double */
void sp_bsr_spmv_f(int nr, const int *rp, const int *ci, const float *v, int br, int bc,
                   const double *x, double *y, int add);
/* y = A x (parallel over rows) */
void sp_pattern_spmv(const sp_pattern *p, const double *values, const double *x, double *y);
/* y[j] = A x[j] for k <= SP_SPMV_MULTI vectors in one pass over the matrix
 * (each y[j] the same, to the bit, as sp_pattern_spmv's) */
#define SP_SPMV_MULTI 4
void sp_pattern_spmv_multi(const sp_pattern *p, const double *values, int k,
                           const double *const *x, double *const *y);

#endif

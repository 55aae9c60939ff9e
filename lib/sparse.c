/*
 * sparse.c: the block sparsity pattern, scatter map and element colouring
 * (see sparse.h).
 */
#if defined(__GNUC__) && !defined(__clang__) && !defined(__OPTIMIZE_SIZE__)
/* the small dense block loops of the matvec want complete unrolling */
#pragma GCC optimize("O3")
#endif
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "parallel.h"
#include "memory.h"
#include "sparse.h"

static int cmp_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

void sp_pattern_free(sp_pattern *p)
{
    free(p->rp);
    free(p->ci);
    free(p->dpos);
    free(p->offs);
    free(p->offs8);
    free(p->slot);
    free(p->cptr);
    free(p->chunks);
    memset(p, 0, sizeof *p);
}

size_t sp_pattern_nvalues(const sp_pattern *p)
{
    return (size_t)(p->slot ? p->nslots : p->nnzb) * p->bs * p->bs;
}

/* the first block of row v on or above the diagonal (an empty row: its end) */
static int upper_start(const sp_pattern *p, int v)
{
    return p->dpos[v] >= 0 ? p->dpos[v] : p->rp[v];
}

int sp_pattern_symmetric(sprout_ctx *ctx, sp_pattern *p)
{
    if (p->slot)
        return SPROUT_OK;
    int *slot = sp_malloc((size_t)(p->nnzb > 0 ? p->nnzb : 1) * sizeof *slot);
    if (!slot)
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory building the sparsity pattern");
    /* the upper blocks numbered row by row (a row's start at its diagonal),
     * then each lower block (v, u) given the slot of (u, v) */
    int n = 0;
    for (int v = 0; v < p->nv; v++)
        for (int q = upper_start(p, v); q < p->rp[v + 1]; q++)
            slot[q] = n++;
    SP_PAR_FOR(p->nv)
    for (int v = 0; v < p->nv; v++)
        for (int q = p->rp[v]; q < upper_start(p, v); q++) {
            int u = p->ci[q];
            const int *row = p->ci + p->rp[u];
            const int *hit = bsearch(&v, row, (size_t)(p->rp[u + 1] - p->rp[u]), sizeof(int),
                                     cmp_int);
            slot[q] = slot[hit - p->ci];
        }
    p->slot = slot;
    p->nslots = n;
    return SPROUT_OK;
}

/* Greedy colouring of the chunks in order: a chunk takes the lowest colour
 * that no earlier chunk sharing one of its vertices has (vertex masks of
 * 64-colour words). */
#define SP_COLOUR_WORDS (SP_COLOUR_SERIAL / 64)
static int colour_chunks(const sprout_mesh *m, sp_pattern *p)
{
    int ne = m->ne, npe = m->type, nv = m->nv;
    int nch = (ne + SP_CHUNK_ELEMS - 1) / SP_CHUNK_ELEMS;
    uint64_t *mask = sp_calloc((size_t)(nv > 0 ? nv : 1) * SP_COLOUR_WORDS, sizeof *mask);
    int *col = sp_malloc((size_t)(nch > 0 ? nch : 1) * sizeof *col);
    int rc = -1;
    p->nchunks = nch;
    p->chunks = sp_malloc((size_t)(nch > 0 ? nch : 1) * sizeof *p->chunks);
    if (!mask || !col || !p->chunks)
        goto done;
    int ncol = 0;
    for (int k = 0; k < nch; k++) {
        int lo, hi;
        sp_chunk_range(p, k, &lo, &hi);
        uint64_t used[SP_COLOUR_WORDS] = {0};
        for (int e = lo; e < hi; e++)
            for (int a = 0; a < npe; a++) {
                const uint64_t *mv = mask + (size_t)m->conn[npe * e + a] * SP_COLOUR_WORDS;
                for (int w = 0; w < SP_COLOUR_WORDS; w++)
                    used[w] |= mv[w];
            }
        int c = -1;
        for (int w = 0; w < SP_COLOUR_WORDS && c < 0; w++)
            if (~used[w])
                c = 64 * w + __builtin_ctzll(~used[w]);
        if (c < 0) {
            /* out of colours: the last colour, SP_COLOUR_WORDS * 64, holds
             * every such chunk and is assembled serially */
            c = SP_COLOUR_WORDS * 64;
        } else {
            for (int e = lo; e < hi; e++)
                for (int a = 0; a < npe; a++)
                    mask[(size_t)m->conn[npe * e + a] * SP_COLOUR_WORDS + c / 64] |=
                        (uint64_t)1 << (c % 64);
        }
        col[k] = c;
        ncol = c + 1 > ncol ? c + 1 : ncol;
    }
    /* counting sort of the chunks by group (block, colour) */
    int nb = (nch + SP_BLOCK_CHUNKS - 1) / SP_BLOCK_CHUNKS;
    nb = nb > 0 ? nb : 1;
    size_t ng = (size_t)nb * ncol;
    p->cptr = sp_calloc(ng + 2, sizeof *p->cptr);
    int *fill = sp_malloc((ng + 1) * sizeof *fill);
    if (!p->cptr || !fill) {
        free(fill);
        goto done;
    }
    for (int k = 0; k < nch; k++)
        p->cptr[(size_t)(k / SP_BLOCK_CHUNKS) * ncol + col[k] + 1]++;
    for (size_t g = 0; g < ng; g++)
        p->cptr[g + 1] += p->cptr[g];
    memcpy(fill, p->cptr, ng * sizeof *fill);
    for (int k = 0; k < nch; k++)
        p->chunks[fill[(size_t)(k / SP_BLOCK_CHUNKS) * ncol + col[k]]++] = k;
    free(fill);
    p->nblocks = nb;
    p->ncolours = ncol;
    rc = 0;
done:
    free(mask);
    free(col);
    return rc;
}

/* the vertices of v's elements (incidence ie[ip[v]..ip[v+1])), each once:
 * their number, and when it is at most max, the vertices ascending in
 * out; mark has nv entries, none equal to v on entry */
static int row_of(const sprout_mesh *m, const int *ip, const int *ie, int v, int *mark, int *out,
                  int max)
{
    int npe = m->type, k = 0;
    for (int q = ip[v]; q < ip[v + 1]; q++) {
        const int *c = &m->conn[(size_t)npe * ie[q]];
        for (int a = 0; a < npe; a++) {
            int u = c[a];
            if (mark[u] == v)
                continue;
            mark[u] = v;
            if (k < max)
                out[k] = u;
            k++;
        }
    }
    if (k > max)
        return k;
    if (k > 32) {
        qsort(out, (size_t)k, sizeof *out, cmp_int);
        return k;
    }
    for (int i = 1; i < k; i++) { /* rows are short: insertion */
        int u = out[i], j = i;
        for (; j > 0 && out[j - 1] > u; j--)
            out[j] = out[j - 1];
        out[j] = u;
    }
    return k;
}

/* Every vertex's neighbours (itself included), in parallel, each thread
 * with a mark per vertex (the row being made) and a row's buffer: pass 0
 * counts them into rp[v + 1]; pass 1 (rp made) stores them, ascending,
 * into ci from rp[v], and sets dpos. -1: out of memory. */
static int neighbour_pass(const sprout_mesh *m, const int *ip, const int *ie, sp_pattern *p,
                          int pass)
{
    int nv = m->nv, nomem = 0;
    SP_PRAGMA(omp parallel num_threads(sp_team()) reduction(|| : nomem) if (m->ne >= SP_PAR_MIN))
    {
        int *mark = sp_marks(nv);
        int *row = sp_malloc((SP_PATTERN_MAX_ROW + 1) * sizeof *row);
        int ok = mark && row;
        nomem = !ok;
        SP_PRAGMA(omp for schedule(static, 1024))
        for (int v = 0; v < nv; v++) {
            if (!ok)
                continue;
            int k = row_of(m, ip, ie, v, mark, row, SP_PATTERN_MAX_ROW);
            if (pass == 0) {
                p->rp[v + 1] = k;
                continue;
            }
            memcpy(p->ci + p->rp[v], row, (size_t)k * sizeof *row);
            int d = 0;
            while (d < k && row[d] != v)
                d++;
            p->dpos[v] = d < k ? p->rp[v] + d : -1;
        }
        free(mark);
        free(row);
    }
    return nomem ? -1 : 0;
}

/* the place of column u in a sorted row of n */
static int row_find(const int *row, int n, int u)
{
    int lo = 0, hi = n; /* row[lo..hi) may hold u */
    while (hi - lo > 8) {
        int mid = lo + (hi - lo) / 2;
        if (row[mid] <= u)
            lo = mid;
        else
            hi = mid;
    }
    while (row[lo] != u)
        lo++;
    return lo;
}

/* (ne npe fits an int: the mesh's element limit) */
int sp_vertex_elements(const sprout_mesh *m, int **pip, int **pie)
{
    int nv = m->nv, ne = m->ne, npe = m->type;
    int *ip = sp_calloc((size_t)nv + 1, sizeof *ip);
    int *ie = sp_malloc(((size_t)ne * npe + 1) * sizeof *ie);
    if (!ip || !ie) {
        free(ip);
        free(ie);
        return -1;
    }
    for (size_t k = 0; k < (size_t)ne * npe; k++)
        ip[m->conn[k] + 1]++;
    for (int v = 0; v < nv; v++)
        ip[v + 1] += ip[v];
    for (int e = 0; e < ne; e++)
        for (int a = 0; a < npe; a++)
            ie[ip[m->conn[(size_t)npe * e + a]]++] = e;
    for (int v = nv; v > 0; v--)
        ip[v] = ip[v - 1];
    ip[0] = 0;
    *pip = ip;
    *pie = ie;
    return 0;
}

int sp_pattern_build(sprout_ctx *ctx, const sprout_mesh *m, int bs, sp_pattern *p)
{
    int rc = SPROUT_OK;
    memset(p, 0, sizeof *p);
    int nv = m->nv, ne = m->ne, npe = m->type;
    p->nv = nv;
    p->bs = bs;
    p->n = bs * nv;
    p->npe = npe;
    p->ne = ne;
    int *ip = NULL, *ie = NULL;
    if (sp_vertex_elements(m, &ip, &ie))
        goto oom;
    p->rp = sp_malloc(((size_t)nv + 1) * sizeof *p->rp);
    p->dpos = sp_malloc((size_t)(nv > 0 ? nv : 1) * sizeof *p->dpos);
    if (!p->rp || !p->dpos)
        goto oom;
    if (neighbour_pass(m, ip, ie, p, 0))
        goto oom;
    /* the rows' places; the lowest vertex with too many neighbours */
    long long nnzb = 0;
    int longest = 0;
    for (int v = 0; v < nv; v++) {
        int k = p->rp[v + 1];
        if (k > SP_PATTERN_MAX_ROW) {
            rc = sp_error(ctx, SPROUT_EINVAL,
                          "vertex %d has %d neighbours (itself included), more than the %d a "
                          "matrix row may have",
                          v, k, SP_PATTERN_MAX_ROW);
            goto done;
        }
        longest = k > longest ? k : longest;
        nnzb += k;
        p->rp[v + 1] = (int)(nnzb < INT_MAX ? nnzb : INT_MAX);
    }
    p->rp[0] = 0;
    if (nnzb * bs * bs > 2000000000LL) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "matrix too large (%lld nonzeros)", nnzb * bs * bs);
        goto done;
    }
    p->nnzb = (int)nnzb;
    p->ci = sp_malloc((size_t)(nnzb > 0 ? nnzb : 1) * sizeof *p->ci);
    if (!p->ci || neighbour_pass(m, ip, ie, p, 1))
        goto oom;
    free(ie);
    ie = NULL;
    size_t noffs = (size_t)(ne > 0 ? ne : 1) * npe * npe;
    if (longest <= 256)
        p->offs8 = sp_malloc(noffs);
    else
        p->offs = sp_malloc(noffs * sizeof *p->offs);
    if (!p->offs && !p->offs8)
        goto oom;
    SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) if (ne >= SP_PAR_MIN))
    for (int e = 0; e < ne; e++)
        for (int a = 0; a < npe; a++) {
            int va = m->conn[(size_t)npe * e + a];
            const int *row = p->ci + p->rp[va];
            int len = p->rp[va + 1] - p->rp[va];
            for (int b = 0; b < npe; b++) {
                int at = row_find(row, len, m->conn[(size_t)npe * e + b]);
                size_t k = ((size_t)e * npe + a) * npe + b;
                if (p->offs8)
                    p->offs8[k] = (uint8_t)at;
                else
                    p->offs[k] = (uint16_t)at;
            }
        }
    if (colour_chunks(m, p))
        goto oom;
    goto done;
oom:
    rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory building the sparsity pattern");
done:
    free(ip);
    free(ie);
    if (rc)
        sp_pattern_free(p);
    return rc;
}

int sp_pattern_foreach(const sp_pattern *p, sp_element_fn fn, void *ud)
{
    int bad = p->ne;
    SP_PRAGMA(omp parallel num_threads(sp_team()) reduction(min : bad) if (p->ne >= SP_PAR_MIN))
    for (int g = 0; g < p->nblocks * p->ncolours; g++) {
        if (p->cptr[g + 1] == p->cptr[g])
            continue; /* (every thread alike) */
        /* the overflow colour is one work item: its chunks in order */
        int serial = g % p->ncolours == SP_COLOUR_SERIAL;
        int nitems = serial ? 1 : p->cptr[g + 1] - p->cptr[g];
        SP_PRAGMA(omp for schedule(static))
        for (int it = 0; it < nitems; it++) {
            int k0 = serial ? p->cptr[g] : p->cptr[g] + it, k1 = serial ? p->cptr[g + 1] : k0 + 1;
            for (int kk = k0; kk < k1; kk++) {
                int lo, hi;
                sp_chunk_range(p, p->chunks[kk], &lo, &hi);
                for (int e = lo; e < hi; e++)
                    if (fn(ud, e))
                        bad = e < bad ? e : bad;
            }
        }
    }
    return bad < p->ne ? bad : -1;
}

void sp_pattern_add(const sp_pattern *p, int e, const int *verts, const double *Ke,
                    double *values, const unsigned char *skip)
{
    int npe = p->npe, bs = p->bs, nd = npe * bs, bb = bs * bs;
    int offs[8 * 8];
    sp_pattern_offsets(p, e, offs);
    size_t row[8];
    for (int a = 0; a < npe; a++)
        row[a] = (size_t)p->rp[verts[a]];
    /* the element's dofs (-1: skipped) */
    int dof[8 * 8], any = 0;
    for (int a = 0; a < npe; a++) {
        int v = verts[a];
        for (int i = 0; i < bs; i++) {
            int d = bs * v + i, sk = skip && skip[d];
            dof[a * bs + i] = sk ? -1 : d;
            any |= sk;
        }
    }
    /* symmetric storage: the blocks held transposed are left to their
     * transposes, which the element adds as blocks (b, a) */
    if (!any && bs == 3) {
        for (int a = 0; a < npe; a++)
            for (int b = 0; b < npe; b++) {
                if (sp_pattern_transposed(p, verts[a], verts[b]))
                    continue;
                double *blk = values + sp_pattern_slot(p, (int)(row[a] + offs[a * npe + b])) * 9;
                const double *k0 = Ke + (3 * a) * nd + 3 * b;
                for (int i = 0; i < 3; i++)
                    for (int k = 0; k < 3; k++)
                        blk[3 * i + k] += k0[i * nd + k];
            }
        return;
    }
    if (!any && bs == 1 && !p->slot) {
        for (int ab = 0; ab < npe * npe; ab++)
            values[row[ab / npe] + offs[ab]] += Ke[ab];
        return;
    }
    for (int a = 0; a < npe; a++)
        for (int b = 0; b < npe; b++) {
            if (sp_pattern_transposed(p, verts[a], verts[b]))
                continue;
            double *blk = values + sp_pattern_slot(p, (int)(row[a] + offs[a * npe + b])) * bb;
            for (int i = 0; i < bs; i++) {
                if (dof[a * bs + i] < 0)
                    continue;
                for (int k = 0; k < bs; k++)
                    if (dof[b * bs + k] >= 0)
                        blk[bs * i + k] += Ke[(a * bs + i) * nd + b * bs + k];
            }
        }
}

double *sp_pattern_diag(const sp_pattern *p, double *values, int d)
{
    int v = d / p->bs, i = d % p->bs;
    return values + sp_pattern_slot(p, p->dpos[v]) * p->bs * p->bs + (size_t)i * p->bs + i;
}

/* y = A x (add = 0) or y += A x (add = 1) on block rows [lo, hi); the
 * block sizes are compile-time after inlining (the parallel loop is
 * outside, in the sp_bsr_spmv functions, so that OpenMP's outlining keeps
 * them constant). One body for double and single-precision values; the
 * sums are in double either way. */
#define SP_SPMV_ROWS_BODY                                                                   \
    for (int I = lo; I < hi; I++) {                                                         \
        double s[8] = {0, 0, 0, 0, 0, 0, 0, 0};                                             \
        for (int q = rp[I]; q < rp[I + 1]; q++) {                                           \
            const double *xj = x + (size_t)ci[q] * bc;                                      \
            for (int i = 0; i < br; i++)                                                    \
                for (int k = 0; k < bc; k++)                                                \
                    s[i] += (double)v[(size_t)q * br * bc + i * bc + k] * xj[k];            \
        }                                                                                   \
        for (int i = 0; i < br; i++)                                                        \
            y[(size_t)I * br + i] = add ? y[(size_t)I * br + i] + s[i] : s[i];              \
    }
SP_INLINE void spmv_rows(const int *rp, const int *ci, const double *v, const double *x,
                                double *y, int lo, int hi, int br, int bc, int add)
{
    SP_SPMV_ROWS_BODY
}
SP_INLINE void spmv_rows_f(const int *rp, const int *ci, const float *v, const double *x,
                                  double *y, int lo, int hi, int br, int bc, int add)
{
    SP_SPMV_ROWS_BODY
}

/* the parallel loop over chunks of SP_SPMV_ROWS rows, dispatched on the
 * common block shapes */
#define SP_SPMV_ROWS 256
#define SP_SPMV_BODY(ROWS)                                                                  \
    int nchunk = (nr + SP_SPMV_ROWS - 1) / SP_SPMV_ROWS;                                    \
    SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) if (nr * br >= SP_PAR_MIN))                 \
    for (int c = 0; c < nchunk; c++) {                                                      \
        int lo = c * SP_SPMV_ROWS, hi = lo + SP_SPMV_ROWS < nr ? lo + SP_SPMV_ROWS : nr;    \
        if (br == 3 && bc == 3)                                                             \
            ROWS(rp, ci, v, x, y, lo, hi, 3, 3, add);                                       \
        else if (br == 6 && bc == 6)                                                        \
            ROWS(rp, ci, v, x, y, lo, hi, 6, 6, add);                                       \
        else if (br == 3 && bc == 6)                                                        \
            ROWS(rp, ci, v, x, y, lo, hi, 3, 6, add);                                       \
        else if (br == 6 && bc == 3)                                                        \
            ROWS(rp, ci, v, x, y, lo, hi, 6, 3, add);                                       \
        else if (br == 1 && bc == 1)                                                        \
            ROWS(rp, ci, v, x, y, lo, hi, 1, 1, add);                                       \
        else                                                                                \
            ROWS(rp, ci, v, x, y, lo, hi, br, bc, add); /* br <= 8 */                       \
    }

void sp_bsr_spmv(int nr, const int *rp, const int *ci, const double *v, int br, int bc,
                 const double *x, double *y, int add)
{
    SP_SPMV_BODY(spmv_rows)
}

void sp_bsr_spmv_f(int nr, const int *rp, const int *ci, const float *v, int br, int bc,
                   const double *x, double *y, int add)
{
    SP_SPMV_BODY(spmv_rows_f)
}

/* block q's values into b, row-major (transposed from its slot if t) */
SP_INLINE void block_at(const sp_pattern *p, const double *v, int q, int t, int bs, double *b)
{
    const double *blk = v + sp_pattern_slot(p, q) * bs * bs;
    for (int i = 0; i < bs; i++)
        for (int k = 0; k < bs; k++)
            b[i * bs + k] = t ? blk[k * bs + i] : blk[i * bs + k];
}

/* y = A x on rows [lo, hi) of a symmetric-storage pattern: each row's
 * blocks in column order as in the full form, those below the diagonal
 * read transposed from their slots: the same numbers added in the same
 * order (the same bits as the full form's kernel here, build/spmv_bench
 * checks it; only a compiler contracting the two loops' products
 * differently could make them differ, by round-off), one row per thread
 * at a time, so the same bits for any number of threads. The transposed
 * blocks are read from across the matrix in the generators' vertex order,
 * which makes the product ~2.5x the full form's time. */
SP_INLINE void spmv_sym_rows(const sp_pattern *p, const double *v, const double *x, double *y,
                             int lo, int hi, int bs)
{
    const int bb = bs * bs;
    for (int I = lo; I < hi; I++) {
        double s[8] = {0, 0, 0, 0, 0, 0, 0, 0};
        int d = upper_start(p, I), end = p->rp[I + 1];
        /* below the diagonal: each block transposed, from its slot */
        for (int q = p->rp[I]; q < d; q++) {
            const double *blk = v + (size_t)p->slot[q] * bb, *xj = x + (size_t)p->ci[q] * bs;
            for (int i = 0; i < bs; i++)
                for (int k = 0; k < bs; k++)
                    s[i] += blk[k * bs + i] * xj[k];
        }
        /* on and above it: the row's own slots, consecutive */
        const double *blk = d < end ? v + (size_t)p->slot[d] * bb : v;
        for (int q = d; q < end; q++, blk += bb) {
            const double *xj = x + (size_t)p->ci[q] * bs;
            for (int i = 0; i < bs; i++)
                for (int k = 0; k < bs; k++)
                    s[i] += blk[i * bs + k] * xj[k];
        }
        for (int i = 0; i < bs; i++)
            y[(size_t)I * bs + i] = s[i];
    }
}

/* y_j = A x_j for k vectors at once, rows [lo, hi), block size bs */
SP_INLINE void spmv_multi_rows(const sp_pattern *p, const double *v, int k,
                                      const double *const *x, double *const *y, int lo, int hi,
                                      int bs)
{
    for (int I = lo; I < hi; I++) {
        double s[SP_SPMV_MULTI][8] = {{0}};
        for (int q = p->rp[I]; q < p->rp[I + 1]; q++) {
            double b[64];
            const double *blk = b;
            if (p->slot)
                block_at(p, v, q, sp_pattern_transposed(p, I, p->ci[q]), bs, b);
            else
                blk = v + (size_t)q * bs * bs;
            size_t c = (size_t)p->ci[q] * bs;
            for (int j = 0; j < k; j++)
                for (int i = 0; i < bs; i++)
                    for (int l = 0; l < bs; l++)
                        s[j][i] += blk[i * bs + l] * x[j][c + l];
        }
        for (int j = 0; j < k; j++)
            for (int i = 0; i < bs; i++)
                y[j][(size_t)I * bs + i] = s[j][i];
    }
}

void sp_pattern_spmv_multi(const sp_pattern *p, const double *values, int k,
                           const double *const *x, double *const *y)
{
    int nr = p->nv, nchunk = (nr + SP_SPMV_ROWS - 1) / SP_SPMV_ROWS;
    SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) if (p->n >= SP_PAR_MIN))
    for (int c = 0; c < nchunk; c++) {
        int lo = c * SP_SPMV_ROWS, hi = lo + SP_SPMV_ROWS < nr ? lo + SP_SPMV_ROWS : nr;
        if (p->bs == 3)
            spmv_multi_rows(p, values, k, x, y, lo, hi, 3);
        else
            spmv_multi_rows(p, values, k, x, y, lo, hi, p->bs);
    }
}

void sp_pattern_spmv(const sp_pattern *p, const double *values, const double *x, double *y)
{
    if (!p->slot) {
        sp_bsr_spmv(p->nv, p->rp, p->ci, values, p->bs, p->bs, x, y, 0);
        return;
    }
    int nr = p->nv, nchunk = (nr + SP_SPMV_ROWS - 1) / SP_SPMV_ROWS;
    SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) if (p->n >= SP_PAR_MIN))
    for (int c = 0; c < nchunk; c++) {
        int lo = c * SP_SPMV_ROWS, hi = lo + SP_SPMV_ROWS < nr ? lo + SP_SPMV_ROWS : nr;
        if (p->bs == 3)
            spmv_sym_rows(p, values, x, y, lo, hi, 3);
        else
            spmv_sym_rows(p, values, x, y, lo, hi, p->bs);
    }
}

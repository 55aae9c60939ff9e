/*
 * amg.c: smoothed-aggregation algebraic multigrid (see amg.h).
 *
 * Storage: bsr = block compressed rows, br x bc dense row-major blocks,
 * full storage. A level l has A (bs_l x bs_l blocks), the inverse of its
 * diagonal blocks, and P (bs_l x nns blocks) to level l+1. Coarse dofs
 * whose near-null-space column was dropped in the QR of its aggregate
 * (rank-deficient aggregate) are kept as inert dofs: zero row and column
 * in A_c, zero inverse diagonal, identity in the dense coarsest factor.
 */
#if defined(__GNUC__) && !defined(__clang__) && !defined(__OPTIMIZE_SIZE__)
/* the small dense block loops want complete unrolling and vectorisation */
#pragma GCC optimize("O3")
#endif
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#if defined(__unix__)
#include <sys/mman.h>
#endif

#include "amg.h"
#include "memory.h"
#include "parallel.h"

void dpotrf_(const char *uplo, const int *n, double *a, const int *lda, int *info);


typedef struct bsr {
    int nr, nc, br, bc;
    int *rp, *ci;
    double *v;        /* values (setup) */
    float *f;         /* the same in single precision (the V-cycle), made when
                         setup ends, when v is freed */
} bsr;

/* The smoother's fixed partition of a level's rows: parts of at least
 * SP_AMG_PART_ROWS rows, at most SP_AMG_PARTS of them, each swept by
 * Gauss-Seidel with the other parts' values held from before the sweep
 * (hybrid Gauss-Seidel). The partition depends on the matrix only, so the
 * V-cycle is the same operator for any number of threads. */
#define SP_AMG_PARTS 8
/* level 0 of a block system with more block rows than this restricts by
 * ranges of P's rows instead of a stored P^T (slower, ~40 MiB less here) */
#define SP_AMG_RANGES_ROWS (1 << 17)
#define SP_AMG_PART_ROWS 512

/* the groups of a smoothed level's blocks, each read by its own passes of
 * the smoother: the part's columns before the row, then the diagonal block
 * (SP_LO); the part's columns after the row (SP_UP); the other parts'
 * columns (SP_OUT) */
enum { SP_LO, SP_UP, SP_OUT, SP_NGROUPS };

typedef struct amg_level {
    bsr A;            /* the level's matrix (setup); a smoothed level's only
                         its sizes once G holds its blocks */
    /* the smoothed level's blocks in single precision by group, each
     * group's rows consecutive, so that a pass streams the blocks it uses
     * and no others (reading half of each row of one array cost as much as
     * reading it whole); their ci and f lie in the arrays of G[SP_LO] */
    bsr G[SP_NGROUPS];
    int bs, n;        /* block size, dofs = A.nr * bs */
    int *dpos;        /* position of the diagonal block in each block row */
    double *dinv;     /* nr * bs * bs inverse diagonal blocks (inert dofs: 0) */
    float *dinvf;     /* the same in single precision (the V-cycle) */
    bsr P;            /* to the next level (empty on the coarsest) */
    /* restriction P^T x on level 0 of a large block system (the
     * elasticity's of more than SP_AMG_RANGES_ROWS vertices, where P^T
     * would hold 322 bytes per vertex) by ranges of coarse rows
     * (in parallel): range k,
     * coarse rows [rc[k], rc[k+1]), takes its sums from the fine rows
     * rrows[rstart[k]..rstart[k+1]) (those with a block in it, ascending),
     * streaming P's blocks in order, so that no copy of P^T is held and
     * each coarse sum adds its terms in ascending fine rows (the same
     * numbers for any number of threads) */
    int rparts, rc[SP_AMG_PARTS + 1], rstart[SP_AMG_PARTS + 1];
    int *rrows;
    bsr R;            /* or, on the coarser levels and for scalar problems, where
                         it is small, P^T stored (single precision): a row-parallel
                         product, faster than the ranges' scattered sums */
    int nparts, pstart[SP_AMG_PARTS + 1];
    int *qs;          /* 3 per row: first entry with column >= its part's start,
                         >= the row itself, >= its part's end (setup only:
                         split_single frees it once G holds the groups) */
    double *x, *b, *r;
} amg_level;

struct sp_amg {
    int nlev, n;
    amg_level lev[SP_AMG_MAXLEV];
    int *perm;        /* level 0 row i is vertex perm[i] of the pattern */
    int nc;           /* coarsest dense size */
    double *chol;     /* nc x nc Cholesky factor (lower, column-major) */
    sp_amg_opts opt;
    sp_amg_stats st;
};

void sp_amg_default_opts(sp_amg_opts *o)
{
    o->theta = 0.0;
    o->coarse_max = 1500;
    o->max_levels = 10;
    o->sweeps = 1;
    o->smooth_p = 1;
    o->power_its = 10;
}

static void bsr_free(bsr *a)
{
    free(a->rp);
    free(a->ci);
    free(a->v);
    free(a->f);
    memset(a, 0, sizeof *a);
}

static size_t bsr_bytes(const bsr *a)
{
    if (!a->rp)
        return 0;
    size_t nb = (size_t)a->rp[a->nr];
    return ((size_t)a->nr + 1) * sizeof(int) + nb * sizeof(int) +
           nb * (size_t)a->br * a->bc * (a->v ? sizeof(double) : sizeof(float));
}

static int bsr_alloc(bsr *a, int nr, int nc, int br, int bc, size_t nnzb)
{
    a->nr = nr, a->nc = nc, a->br = br, a->bc = bc;
    a->rp = sp_malloc(((size_t)nr + 1) * sizeof *a->rp);
    a->ci = sp_malloc((nnzb ? nnzb : 1) * sizeof *a->ci);
    a->v = sp_malloc((nnzb ? nnzb : 1) * (size_t)br * bc * sizeof *a->v);
    if (!a->rp || !a->ci || !a->v) {
        bsr_free(a);
        return -1;
    }
    a->rp[0] = 0;
    return 0;
}

/* ------------------------------------------------------------ kernels */

static void bsr_spmv(const bsr *A, const double *x, double *y)
{
    sp_bsr_spmv(A->nr, A->rp, A->ci, A->v, A->br, A->bc, x, y, 0);
}
/* the V-cycle's products, with the single-precision values */
static void bsr_apply(const bsr *A, const double *x, double *y, int add)
{
    sp_bsr_spmv_f(A->nr, A->rp, A->ci, A->f, A->br, A->bc, x, y, add);
}

/* The 3x3 and 6x6 blocks in vectors of 4 and 8 doubles (GCC/Clang vector
 * extensions) where the target has 256-bit vectors (AVX): row i of a
 * block is read as a vector from its first float, the floats past the
 * row's end (the next row's, or the padding to_single leaves after the
 * last block) multiplied by the zero lanes of x. Without AVX (x86-64's
 * baseline, a portable build) the compiler would split such vectors
 * into pieces through memory (the V-cycle ran 3x slower): there the same
 * lanes are pairs of doubles, summed in the same order. */
typedef double v2d __attribute__((vector_size(16)));
typedef float v2f __attribute__((vector_size(8)));
#if defined(__AVX__)
#define SP_WIDE_VECTORS 1
typedef double v4d __attribute__((vector_size(32)));
typedef float v4f __attribute__((vector_size(16)));
typedef double v8d __attribute__((vector_size(64)));
typedef float v8f __attribute__((vector_size(32)));
#endif
#define SP_BSR_PAD 8 /* floats after the last block, read as zero lanes */

/* The V-cycle runs on single-precision copies of the hierarchy's matrices
 * (the sums in double): it is memory-bound, and half the bytes make it
 * ~40% cheaper. Conjugate gradients use the double-precision system, so
 * the answer and its tolerance are unchanged; only the preconditioner is
 * perturbed, by a relative 6e-8 of each entry. */
static void floats_in_place(double *v, size_t nv)
{
    /* block by block through a stack buffer: block k's floats land in
     * bytes [4 lo, 4 hi) of the array, below the doubles not yet read
     * (from 8 hi on) once hi >= the block size, and the first block is
     * read whole before it is written; no new memory is mapped and faulted
     * in (0.3 s of a 97k-vertex setup when it was) */
    enum { BLK = 1024 };
    float tmp[BLK];
    char *bytes = (char *)v;
    for (size_t lo = 0; lo < nv; lo += BLK) {
        size_t hi = lo + BLK < nv ? lo + BLK : nv;
        for (size_t i = lo; i < hi; i++)
            tmp[i - lo] = (float)v[i];
        memmove(bytes + lo * sizeof(float), tmp, (hi - lo) * sizeof(float));
    }
}

/* the array of nv doubles whose first nv floats are the values, shrunk to
 * them and the zero padding (NULL: no memory, v still held) */
static float *shrink_to_floats(double *v, size_t nv)
{
    float *f = sp_realloc(v, (nv + SP_BSR_PAD) * sizeof *f);
    if (f)
        memset(f + nv, 0, SP_BSR_PAD * sizeof *f);
    return f;
}

static int to_single(bsr *a)
{
    if (!a->rp || !a->v)
        return 0; /* empty, or converted already */
    size_t nv = (size_t)a->rp[a->nr] * a->br * a->bc;
    floats_in_place(a->v, nv);
    float *f = shrink_to_floats(a->v, nv);
    if (!f)
        return -1;
    a->f = f;
    a->v = NULL;
    return 0;
}

SP_INLINE v2d load2(const float *p)
{
    v2f f;
    memcpy(&f, p, sizeof f);
    return __builtin_convertvector(f, v2d);
}

#ifdef SP_WIDE_VECTORS
SP_INLINE v4d load4(const float *p)
{
    v4f f;
    memcpy(&f, p, sizeof f);
    return __builtin_convertvector(f, v4d);
}

SP_INLINE v8d load8(const float *p)
{
    v8f f;
    memcpy(&f, p, sizeof f);
    return __builtin_convertvector(f, v8d);
}

SP_INLINE void row_sub3(const bsr *A, int q0, int q1, const double *x, double *s)
{
    v4d a0 = {0, 0, 0, 0}, a1 = a0, a2 = a0;
    for (int q = q0; q < q1; q++) {
        const float *blk = A->f + (size_t)q * 9;
        const double *xj = x + (size_t)A->ci[q] * 3;
        v4d xv = {xj[0], xj[1], xj[2], 0};
        a0 += load4(blk) * xv;
        a1 += load4(blk + 3) * xv;
        a2 += load4(blk + 6) * xv;
    }
    s[0] -= a0[0] + a0[1] + a0[2];
    s[1] -= a1[0] + a1[1] + a1[2];
    s[2] -= a2[0] + a2[1] + a2[2];
}

SP_INLINE void row_sub6(const bsr *A, int q0, int q1, const double *x, double *s)
{
    v8d a[6] = {{0}};
    for (int q = q0; q < q1; q++) {
        const float *blk = A->f + (size_t)q * 36;
        const double *xj = x + (size_t)A->ci[q] * 6;
        v8d xv = {xj[0], xj[1], xj[2], xj[3], xj[4], xj[5], 0, 0};
        for (int i = 0; i < 6; i++)
            a[i] += load8(blk + 6 * i) * xv;
    }
    for (int i = 0; i < 6; i++)
        s[i] -= ((a[i][0] + a[i][1]) + (a[i][2] + a[i][3])) + (a[i][4] + a[i][5]);
}
#else
SP_INLINE void row_sub3(const bsr *A, int q0, int q1, const double *x, double *s)
{
    v2d a0 = {0, 0}, a1 = a0, a2 = a0;
    double b0 = 0, b1 = 0, b2 = 0;
    for (int q = q0; q < q1; q++) {
        const float *blk = A->f + (size_t)q * 9;
        const double *xj = x + (size_t)A->ci[q] * 3;
        v2d xv = {xj[0], xj[1]};
        a0 += load2(blk) * xv;
        b0 += (double)blk[2] * xj[2];
        a1 += load2(blk + 3) * xv;
        b1 += (double)blk[5] * xj[2];
        a2 += load2(blk + 6) * xv;
        b2 += (double)blk[8] * xj[2];
    }
    s[0] -= a0[0] + a0[1] + b0;
    s[1] -= a1[0] + a1[1] + b1;
    s[2] -= a2[0] + a2[1] + b2;
}

SP_INLINE void row_sub6(const bsr *A, int q0, int q1, const double *x, double *s)
{
    v2d a[6][3] = {{{0}}};
    for (int q = q0; q < q1; q++) {
        const float *blk = A->f + (size_t)q * 36;
        const double *xj = x + (size_t)A->ci[q] * 6;
        v2d x0 = {xj[0], xj[1]}, x1 = {xj[2], xj[3]}, x2 = {xj[4], xj[5]};
        for (int i = 0; i < 6; i++) {
            a[i][0] += load2(blk + 6 * i) * x0;
            a[i][1] += load2(blk + 6 * i + 2) * x1;
            a[i][2] += load2(blk + 6 * i + 4) * x2;
        }
    }
    for (int i = 0; i < 6; i++)
        s[i] -= ((a[i][0][0] + a[i][0][1]) + (a[i][1][0] + a[i][1][1])) +
                (a[i][2][0] + a[i][2][1]);
}
#endif

/* s -= A_q x_J over the entries [q0, q1) of a row */
SP_INLINE void row_sub(const bsr *A, int q0, int q1, const double *x, double *s, int bs)
{
    if (bs == 3) {
        row_sub3(A, q0, q1, x, s);
        return;
    }
    if (bs == 6) {
        row_sub6(A, q0, q1, x, s);
        return;
    }
    double acc[64];
    for (int i = 0; i < bs * bs; i++)
        acc[i] = 0;
    for (int q = q0; q < q1; q++) {
        const float *blk = A->f + (size_t)q * bs * bs;
        const double *xj = x + (size_t)A->ci[q] * bs;
        for (int i = 0; i < bs; i++)
            for (int k = 0; k < bs; k++)
                acc[i * bs + k] += (double)blk[i * bs + k] * xj[k];
    }
    for (int i = 0; i < bs; i++)
        for (int k = 0; k < bs; k++)
            s[i] -= acc[i * bs + k];
}

/* s -= the blocks of row I in group G (all of them) */
SP_INLINE void grp_sub(const bsr *G, int I, const double *x, double *s, int bs)
{
    row_sub(G, G->rp[I], G->rp[I + 1], x, s, bs);
}

/* the end of row I's strictly lower blocks in the group SP_LO (its last
 * block when that is the diagonal, which every row has but a dead one) */
SP_INLINE int lo_end(const bsr *lo, int I)
{
    int e = lo->rp[I + 1];
    return e > lo->rp[I] && lo->ci[e - 1] == I ? e - 1 : e;
}

SP_INLINE void apply_dinv(const amg_level *L, int I, const double *s, double *xi, int add, int bs)
{
    const float *D = L->dinvf + (size_t)I * bs * bs;
    for (int i = 0; i < bs; i++) {
        double u = 0;
        for (int k = 0; k < bs; k++)
            u += D[i * bs + k] * s[k];
        xi[i] = add ? xi[i] + u : u;
    }
}

/* Pre-smoothing from x = 0 on part p: forward Gauss-Seidel, in which only
 * the part's earlier rows are nonzero; r_I keeps s - A_II x_I, the share
 * of the residual b - A x that the sweep itself computed. */
SP_INLINE void fwd0_k(const amg_level *L, const double *b, double *x, double *r, int p, int bs)
{
    const bsr *lo = &L->G[SP_LO];
    for (int I = L->pstart[p]; I < L->pstart[p + 1]; I++) {
        double s[8];
        for (int i = 0; i < bs; i++)
            s[i] = b[(size_t)I * bs + i];
        int e = lo_end(lo, I);
        row_sub(lo, lo->rp[I], e, x, s, bs);
        apply_dinv(L, I, s, x + (size_t)I * bs, 0, bs);
        row_sub(lo, e, lo->rp[I + 1], x, s, bs);
        for (int i = 0; i < bs; i++)
            r[(size_t)I * bs + i] = s[i];
    }
}

/* ... then the rest of the residual, once every part is swept: the
 * other parts' columns and the part's after the row (r_I -= A_IJ x_J) */
SP_INLINE void resid_rest_k(const amg_level *L, const double *x, double *r, int p, int bs)
{
    for (int I = L->pstart[p]; I < L->pstart[p + 1]; I++) {
        double *ri = r + (size_t)I * bs;
        grp_sub(&L->G[SP_OUT], I, x, ri, bs);
        grp_sub(&L->G[SP_UP], I, x, ri, bs);
    }
}

/* r = b - A x on part p (presmoothing by more than one sweep) */
SP_INLINE void resid_k(const amg_level *L, const double *b, const double *x, double *r, int p,
                       int bs)
{
    for (int I = L->pstart[p]; I < L->pstart[p + 1]; I++) {
        double *ri = r + (size_t)I * bs;
        for (int i = 0; i < bs; i++)
            ri[i] = b[(size_t)I * bs + i];
        for (int k = 0; k < SP_NGROUPS; k++)
            grp_sub(&L->G[k], I, x, ri, bs);
    }
}

/* A general sweep of part p from x, in correction form x_I += D_I^-1 (b -
 * A x)_I. Every column whose value the sweep reaches row I with still old
 * goes into t_I = b_I - (those columns) first, for all rows of all parts
 * at once: the other parts' columns, and within the part the row's
 * diagonal and the columns not yet swept (after it going forward, before
 * it going backward). The sequential sweep then subtracts only the
 * columns already swept, half the part's entries, which halves the chain
 * of dependent rows. */
SP_INLINE void outside_k(const amg_level *L, const double *b, const double *x, double *t, int p,
                         int backward, int bs)
{
    const bsr *lo = &L->G[SP_LO];
    for (int I = L->pstart[p]; I < L->pstart[p + 1]; I++) {
        double *ti = t + (size_t)I * bs;
        for (int i = 0; i < bs; i++)
            ti[i] = b[(size_t)I * bs + i];
        grp_sub(&L->G[SP_OUT], I, x, ti, bs);
        if (backward) {
            grp_sub(lo, I, x, ti, bs);
        } else {
            row_sub(lo, lo_end(lo, I), lo->rp[I + 1], x, ti, bs);
            grp_sub(&L->G[SP_UP], I, x, ti, bs);
        }
    }
}

SP_INLINE void gs_row_k(const amg_level *L, const double *t, double *x, int I, int backward,
                        int bs)
{
    double s[8];
    for (int i = 0; i < bs; i++)
        s[i] = t[(size_t)I * bs + i];
    if (backward)
        grp_sub(&L->G[SP_UP], I, x, s, bs);
    else
        row_sub(&L->G[SP_LO], L->G[SP_LO].rp[I], lo_end(&L->G[SP_LO], I), x, s, bs);
    apply_dinv(L, I, s, x + (size_t)I * bs, 1, bs);
}

/* how many rows ahead a backward sweep prefetches its blocks: hardware
 * prefetchers follow the forward runs of each row's blocks but not rows
 * taken in descending order (the backward sweep took twice the forward's
 * time without this, at 266k vertices) */
#define SP_AMG_AHEAD 8

SP_INLINE void inside_k(const amg_level *L, const double *t, double *x, int p, int backward, int bs)
{
    if (!backward) {
        for (int I = L->pstart[p]; I < L->pstart[p + 1]; I++)
            gs_row_k(L, t, x, I, 0, bs);
        return;
    }
    const bsr *up = &L->G[SP_UP];
    for (int I = L->pstart[p + 1] - 1; I >= L->pstart[p]; I--) {
        int J = I - SP_AMG_AHEAD;
        if (J >= L->pstart[p] && up->rp[J + 1] > up->rp[J]) {
            const char *lo = (const char *)(up->f + (size_t)up->rp[J] * bs * bs);
            const char *hi = (const char *)(up->f + (size_t)up->rp[J + 1] * bs * bs);
            for (const char *c = lo; c < hi; c += 64)
                __builtin_prefetch(c);
            __builtin_prefetch(hi - 1);
            __builtin_prefetch(up->ci + up->rp[J]);
        }
        gs_row_k(L, t, x, I, 1, bs);
    }
}

/* one kernel call per part, dispatched on the block size */
enum { K_FWD0, K_REST, K_RESID, K_OUTSIDE_F, K_OUTSIDE_B, K_INSIDE_F, K_INSIDE_B };
SP_INLINE void part_k(const amg_level *L, int kind, const double *b, double *x, double *r, int p,
                      int bs)
{
    switch (kind) {
    case K_FWD0: fwd0_k(L, b, x, r, p, bs); break;
    case K_REST: resid_rest_k(L, x, r, p, bs); break;
    case K_RESID: resid_k(L, b, x, r, p, bs); break;
    case K_OUTSIDE_F: outside_k(L, b, x, r, p, 0, bs); break;
    case K_OUTSIDE_B: outside_k(L, b, x, r, p, 1, bs); break;
    case K_INSIDE_F: inside_k(L, r, x, p, 0, bs); break;
    default: inside_k(L, r, x, p, 1, bs); break;
    }
}

static void parts(const amg_level *L, int kind, const double *b, double *x, double *r)
{
    SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) if (L->nparts > 1))
    for (int p = 0; p < L->nparts; p++) {
        switch (L->bs) {
        case 1: part_k(L, kind, b, x, r, p, 1); break;
        case 3: part_k(L, kind, b, x, r, p, 3); break;
        case 6: part_k(L, kind, b, x, r, p, 6); break;
        default: part_k(L, kind, b, x, r, p, L->bs); break; /* bs <= 8 */
        }
    }
}

/* x = S(b) from x = 0, and r = b - A x: one forward sweep (sweeps = 1:
 * the residual comes out of the sweep at the cost of the other half of
 * the matrix), or more */
static void presmooth(const amg_level *L, int sweeps, const double *b, double *x, double *r)
{
    memset(x, 0, (size_t)L->n * sizeof *x);
    parts(L, K_FWD0, b, x, r);
    if (sweeps <= 1) {
        parts(L, K_REST, b, x, r);
        return;
    }
    for (int s = 1; s < sweeps; s++) {
        parts(L, K_OUTSIDE_F, b, x, r);
        parts(L, K_INSIDE_F, b, x, r);
    }
    parts(L, K_RESID, b, x, r);
}

/* backward sweeps from x (t: workspace) */
static void postsmooth(const amg_level *L, int sweeps, const double *b, double *x, double *t)
{
    for (int s = 0; s < sweeps; s++) {
        parts(L, K_OUTSIDE_B, b, x, t);
        parts(L, K_INSIDE_B, b, x, t);
    }
}

/* The partition and each row's split points (qs). */
static int level_parts(amg_level *L)
{
    const bsr *A = &L->A;
    int nr = A->nr, np = nr / SP_AMG_PART_ROWS;
    np = np < 1 ? 1 : np > SP_AMG_PARTS ? SP_AMG_PARTS : np;
    L->nparts = np;
    for (int p = 0; p <= np; p++)
        L->pstart[p] = (int)((long long)nr * p / np);
    L->qs = sp_malloc(3 * (size_t)(nr > 0 ? nr : 1) * sizeof *L->qs);
    if (!L->qs)
        return -1;
    for (int p = 0; p < np; p++)
        for (int I = L->pstart[p]; I < L->pstart[p + 1]; I++) {
            int *qs = L->qs + 3 * (size_t)I, q = A->rp[I], end = A->rp[I + 1];
            while (q < end && A->ci[q] < L->pstart[p])
                q++;
            qs[0] = q;
            while (q < end && A->ci[q] < I)
                q++;
            qs[1] = q;
            while (q < end && A->ci[q] < L->pstart[p + 1])
                q++;
            qs[2] = q;
        }
    return 0;
}

/* the entry after row I's diagonal block (qs[1] when it has none) */
SP_INLINE int after_diag(const bsr *A, const int *qs, int I)
{
    return qs[1] < A->rp[I + 1] && A->ci[qs[1]] == I ? qs[1] + 1 : qs[1];
}

/* A smoothed level's matrix (double values, its partition made) into the
 * groups G in single precision; A's arrays and the split points are freed
 * (its sizes kept). The floats are made in place in A's double array and
 * the groups written to its second half, then moved down, so that no
 * second copy of the values is held at any time. */
static int split_single(amg_level *L)
{
    bsr *A = &L->A;
    int nr = A->nr, bb = L->bs * L->bs;
    size_t nnzb = (size_t)A->rp[nr], nv = nnzb * bb;
    int *ci = sp_malloc((nnzb + 1) * sizeof *ci);
    int ok = ci != NULL;
    for (int k = 0; k < SP_NGROUPS; k++) {
        bsr *G = &L->G[k];
        G->nr = nr, G->nc = A->nc, G->br = A->br, G->bc = A->bc;
        ok &= (G->rp = sp_malloc(((size_t)nr + 1) * sizeof *G->rp)) != NULL;
    }
    if (!ok) {
        free(ci);
        for (int k = 0; k < SP_NGROUPS; k++)
            free(L->G[k].rp), L->G[k].rp = NULL;
        return -1;
    }
    /* each row's ranges of A's entries by group: lo [qs0, after), up
     * [after, qs2), out [rp, qs0) and [qs2, end) */
    for (int k = 0; k < SP_NGROUPS; k++)
        L->G[k].rp[0] = 0;
    for (int I = 0; I < nr; I++) {
        const int *qs = L->qs + 3 * (size_t)I;
        int after = after_diag(A, qs, I);
        L->G[SP_LO].rp[I + 1] = L->G[SP_LO].rp[I] + after - qs[0];
        L->G[SP_UP].rp[I + 1] = L->G[SP_UP].rp[I] + qs[2] - after;
        L->G[SP_OUT].rp[I + 1] =
            L->G[SP_OUT].rp[I] + (qs[0] - A->rp[I]) + (A->rp[I + 1] - qs[2]);
    }
    size_t base[SP_NGROUPS] = {0, (size_t)L->G[SP_LO].rp[nr],
                               (size_t)L->G[SP_LO].rp[nr] + L->G[SP_UP].rp[nr]};
    floats_in_place(A->v, nv);
    float *f = (float *)(void *)A->v, *g = f + nv;
    for (int I = 0; I < nr; I++) {
        const int *qs = L->qs + 3 * (size_t)I;
        int after = after_diag(A, qs, I);
        int from[4][2] = {{qs[0], after}, {after, qs[2]}, {A->rp[I], qs[0]}, {qs[2], A->rp[I + 1]}};
        size_t to[SP_NGROUPS];
        for (int k = 0; k < SP_NGROUPS; k++)
            to[k] = base[k] + (size_t)L->G[k].rp[I];
        for (int j = 0; j < 4; j++) {
            int k = j < SP_OUT ? j : SP_OUT, n = from[j][1] - from[j][0];
            memcpy(ci + to[k], A->ci + from[j][0], (size_t)n * sizeof *ci);
            memcpy(g + to[k] * bb, f + (size_t)from[j][0] * bb, (size_t)n * bb * sizeof *g);
            to[k] += (size_t)n;
        }
    }
    memmove(f, g, nv * sizeof *f);
    float *fs = shrink_to_floats(A->v, nv);
    if (!fs) {
        free(ci);
        return -1; /* A->v (now scrambled) is freed with the level */
    }
    for (int k = 0; k < SP_NGROUPS; k++) {
        L->G[k].ci = ci + base[k];
        L->G[k].f = fs + base[k] * bb;
    }
    A->v = NULL;
    free(A->rp), free(A->ci);
    A->rp = A->ci = NULL;
    free(L->qs);
    L->qs = NULL;
    return 0;
}

/* the blocks of a level's matrix, held whole or by group */
static long long level_blocks(const amg_level *L)
{
    if (L->A.rp)
        return L->A.rp[L->A.nr];
    long long n = 0;
    for (int k = 0; k < SP_NGROUPS; k++)
        n += L->G[k].rp ? L->G[k].rp[L->G[k].nr] : 0;
    return n;
}

static size_t level_matrix_bytes(const amg_level *L)
{
    size_t b = bsr_bytes(&L->A);
    for (int k = 0; k < SP_NGROUPS; k++)
        b += bsr_bytes(&L->G[k]);
    return b;
}

/* C(m x n) += A(m x k) B(k x n), row-major (n <= 8): each row of C summed
 * in registers over p, then stored (a load and a store per product when
 * the compiler cannot tell C from A and B), the same operations in the
 * same order */
SP_INLINE void gemm_k(const double *A, const double *B, double *C, int m, int k, int n)
{
    for (int i = 0; i < m; i++) {
        double c[8];
        for (int j = 0; j < n; j++)
            c[j] = C[i * n + j];
        for (int p = 0; p < k; p++) {
            double a = A[i * k + p];
            for (int j = 0; j < n; j++)
                c[j] += a * B[p * n + j];
        }
        for (int j = 0; j < n; j++)
            C[i * n + j] = c[j];
    }
}

/* row I of C = A B (its pattern's places counted in C->rp), the blocks in
 * the order the row first meets them */
SP_INLINE void spgemm_row_k(const bsr *A, const bsr *B, bsr *C, int *mark, int I, int m, int k,
                            int n)
{
    const int *rp = C->rp;
    int pos = rp[I];
    for (int q = A->rp[I]; q < A->rp[I + 1]; q++) {
        int K = A->ci[q];
        const double *a = A->v + (size_t)q * m * k;
        for (int t = B->rp[K]; t < B->rp[K + 1]; t++) {
            int J = B->ci[t];
            if (mark[J] < rp[I]) {
                mark[J] = pos;
                C->ci[pos] = J;
                memset(C->v + (size_t)pos * m * n, 0, (size_t)m * n * sizeof(double));
                pos++;
            }
            gemm_k(a, B->v + (size_t)t * k * n, C->v + (size_t)mark[J] * m * n, m, k, n);
        }
    }
}

/* C = A B (Gustavson, two passes). Rows in parallel, each thread with its own marker array: a row's blocks
 * and their sums come out the same for any number of threads. The row
 * kernel gets its block sizes as constants by a dispatch inside the OpenMP
 * region (as galerkin_k's do): regions are outlined before inlining, so
 * sizes passed into one stay runtime values there, and the tiny products
 * ran as generic loops. */
SP_INLINE int spgemm_k(const bsr *A, const bsr *B, bsr *C, int m, int k, int n)
{
    int nr = A->nr, nc = B->nc, fail = 0;
    int *rp = sp_malloc(((size_t)nr + 1) * sizeof *rp);
    if (!rp)
        return -1;
    memset(C, 0, sizeof *C);
    /* pass 1: each row's block count */
    SP_PRAGMA(omp parallel num_threads(sp_team()) if (nr * m >= SP_PAR_MIN) reduction(| : fail))
    {
        int *mark = sp_marks(nc);
        if (!mark)
            fail = 1;
        SP_PRAGMA(omp for schedule(static))
        for (int I = 0; I < nr; I++) {
            int cnt = 0;
            for (int q = A->rp[I]; mark && q < A->rp[I + 1]; q++) {
                int K = A->ci[q];
                for (int t = B->rp[K]; t < B->rp[K + 1]; t++) {
                    int J = B->ci[t];
                    if (mark[J] == I)
                        continue;
                    mark[J] = I;
                    cnt++;
                }
            }
            rp[I + 1] = cnt;
        }
        free(mark);
    }
    size_t cnt = 0;
    rp[0] = 0;
    for (int I = 0; I < nr && !fail; I++) {
        cnt += (size_t)rp[I + 1];
        if (cnt > INT32_MAX)
            fail = 1;
        rp[I + 1] = (int)cnt;
    }
    if (fail) {
        free(rp);
        return -1;
    }
    C->nr = nr, C->nc = nc, C->br = m, C->bc = n;
    C->rp = rp;
    C->ci = sp_malloc((cnt ? cnt : 1) * sizeof *C->ci);
    C->v = sp_malloc((cnt ? cnt : 1) * (size_t)m * n * sizeof *C->v);
    if (!C->ci || !C->v) {
        bsr_free(C);
        return -1;
    }
    /* pass 2: the blocks, in the order a row first meets them */
    SP_PRAGMA(omp parallel num_threads(sp_team()) if (nr * m >= SP_PAR_MIN) reduction(| : fail))
    {
        int *mark = sp_marks(nc);
        if (!mark)
            fail = 1;
        /* a thread's rows ascend, so a marker below rp[I] is an earlier row's */
        SP_PRAGMA(omp for schedule(static))
        for (int I = 0; I < nr; I++) {
            if (!mark)
                continue;
            /* the block sizes constant in the outlined region's kernels */
            if (m == 3 && k == 3 && n == 6)
                spgemm_row_k(A, B, C, mark, I, 3, 3, 6);
            else if (m == 6 && k == 6 && n == 6)
                spgemm_row_k(A, B, C, mark, I, 6, 6, 6);
            else
                spgemm_row_k(A, B, C, mark, I, m, k, n);
        }
        free(mark);
    }
    if (fail) {
        bsr_free(C);
        return -1;
    }
    return 0;
}

static int bsr_spgemm(const bsr *A, const bsr *B, bsr *C)
{
    int m = A->br, k = A->bc, n = B->bc;
    if (A->nc != B->nr || k != B->br)
        return -1;
    if (m == 3 && k == 3 && n == 6)
        return spgemm_k(A, B, C, 3, 3, 6);
    if (m == 6 && k == 6 && n == 6)
        return spgemm_k(A, B, C, 6, 6, 6);
    if (m == 1 && k == 1 && n == 1)
        return spgemm_k(A, B, C, 1, 1, 1);
    return spgemm_k(A, B, C, m, k, n);
}

/* Full symmetric storage from the upper blocks U (J >= I, square blocks):
 * the diagonal blocks are symmetrised, the lower blocks are transposes, so
 * the result is exactly symmetric. Rows come out sorted by column. */
static int bsr_sym_from_upper(const bsr *U, bsr *S)
{
    int nr = U->nr, bs = U->br, bb = bs * bs;
    size_t nnzb = 0;
    int *cnt = sp_calloc((size_t)nr + 1, sizeof *cnt);
    if (!cnt)
        return -1;
    for (int I = 0; I < nr; I++)
        for (int q = U->rp[I]; q < U->rp[I + 1]; q++) {
            cnt[I]++, nnzb++;
            if (U->ci[q] != I)
                cnt[U->ci[q]]++, nnzb++;
        }
    if (bsr_alloc(S, nr, nr, bs, bs, nnzb)) {
        free(cnt);
        return -1;
    }
    for (int I = 0; I < nr; I++)
        S->rp[I + 1] = S->rp[I] + cnt[I];
    memcpy(cnt, S->rp, (size_t)nr * sizeof *cnt);
    /* lower blocks first (row J gets (J, I) for I < J, in increasing I) ... */
    for (int I = 0; I < nr; I++)
        for (int q = U->rp[I]; q < U->rp[I + 1]; q++) {
            int J = U->ci[q];
            if (J == I)
                continue;
            int d = cnt[J]++;
            S->ci[d] = I;
            const double *u = U->v + (size_t)q * bb;
            double *t = S->v + (size_t)d * bb;
            for (int i = 0; i < bs; i++)
                for (int k = 0; k < bs; k++)
                    t[k * bs + i] = u[i * bs + k];
        }
    /* ... then row I's own upper blocks, sorted */
    for (int I = 0; I < nr; I++) {
        int start = cnt[I];
        for (int q = U->rp[I]; q < U->rp[I + 1]; q++) {
            int d = cnt[I]++;
            S->ci[d] = U->ci[q];
            memcpy(S->v + (size_t)d * bb, U->v + (size_t)q * bb, (size_t)bb * sizeof(double));
        }
        /* insertion sort of the upper part (short rows) */
        for (int a = start + 1; a < cnt[I]; a++) {
            int c = S->ci[a];
            double tmp[64];
            memcpy(tmp, S->v + (size_t)a * bb, (size_t)bb * sizeof(double));
            int b = a - 1;
            while (b >= start && S->ci[b] > c) {
                S->ci[b + 1] = S->ci[b];
                memcpy(S->v + (size_t)(b + 1) * bb, S->v + (size_t)b * bb,
                       (size_t)bb * sizeof(double));
                b--;
            }
            S->ci[b + 1] = c;
            memcpy(S->v + (size_t)(b + 1) * bb, tmp, (size_t)bb * sizeof(double));
        }
        for (int a = start; a < cnt[I]; a++)
            if (S->ci[a] == I) {
                double *D = S->v + (size_t)a * bb;
                for (int i = 0; i < bs; i++)
                    for (int k = i + 1; k < bs; k++)
                        D[i * bs + k] = D[k * bs + i] = 0.5 * (D[i * bs + k] + D[k * bs + i]);
            }
    }
    free(cnt);
    return 0;
}

/* The Galerkin product's range buffers, which come and go by the dozen
 * at sizes below malloc's mmap threshold (which it raises as they are
 * freed): from the heap their pages would stay resident after free, and
 * the resident set would grow with every range. Mapped and unmapped
 * directly, each goes back to the system when it is freed. */
static double *range_alloc(size_t n)
{
#if defined(__unix__)
    size_t bytes = (n ? n : 1) * sizeof(double);
    void *p = mmap(NULL, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED)
        return NULL;
#if defined(MADV_HUGEPAGE)
    madvise(p, bytes, MADV_HUGEPAGE);
#endif
    return p;
#else
    return sp_malloc((n ? n : 1) * sizeof(double));
#endif
}

static void range_free(double *p, size_t n)
{
    if (!p)
        return;
#if defined(__unix__)
    munmap(p, (n ? n : 1) * sizeof(double));
#else
    (void)n;
    free(p);
#endif
}

/* The pattern of C = A B (block patterns; C's rows sorted), ints only:
 * pass 0 counts each row's blocks, pass 1 lists them. */
static int pattern_product(int nr, const int *arp, const int *aci, const int *brp,
                           const int *bci, int nc, int **crp, int **cci)
{
    int fail = 0;
    int *rp = sp_malloc(((size_t)nr + 1) * sizeof *rp), *ci = NULL;
    if (!rp)
        return -1;
    for (int pass = 0; pass < 2 && !fail; pass++) {
        SP_PRAGMA(omp parallel num_threads(sp_team()) if (nr >= SP_PAR_MIN) reduction(| : fail))
        {
            int *mark = sp_marks(nc);
            if (!mark)
                fail = 1;
            SP_PRAGMA(omp for schedule(static))
            for (int I = 0; I < nr; I++) {
                int pos = pass ? rp[I] : 0;
                for (int q = arp[I]; mark && q < arp[I + 1]; q++)
                    for (int t = brp[aci[q]]; t < brp[aci[q] + 1]; t++)
                        if (mark[bci[t]] != I) {
                            mark[bci[t]] = I;
                            if (pass)
                                ci[pos] = bci[t];
                            pos++;
                        }
                if (!pass) {
                    rp[I + 1] = pos;
                    continue;
                }
                /* insertion sort (short rows) */
                for (int a = rp[I] + 1; a < pos; a++) {
                    int c = ci[a], b = a - 1;
                    while (b >= rp[I] && ci[b] > c)
                        ci[b + 1] = ci[b], b--;
                    ci[b + 1] = c;
                }
            }
            free(mark);
        }
        if (pass == 0 && !fail) {
            size_t cnt = 0;
            rp[0] = 0;
            for (int I = 0; I < nr && !fail; I++) {
                cnt += (size_t)rp[I + 1];
                fail |= cnt > INT32_MAX;
                rp[I + 1] = (int)cnt;
            }
            if (!fail && !(ci = sp_malloc((cnt ? cnt : 1) * sizeof *ci)))
                fail = 1;
        }
    }
    if (fail) {
        free(rp), free(ci);
        return -1;
    }
    *crp = rp, *cci = ci;
    return 0;
}

/* The transpose's pattern (rows ascending). */
static int pattern_transpose(const bsr *A, int **trp, int **tci)
{
    size_t nnzb = (size_t)A->rp[A->nr];
    int *rp = sp_calloc((size_t)A->nc + 1, sizeof *rp), *ci = sp_malloc((nnzb ? nnzb : 1) * sizeof *ci);
    int *cnt = sp_malloc(((size_t)A->nc + 1) * sizeof *cnt);
    if (!rp || !ci || !cnt) {
        free(rp), free(ci), free(cnt);
        return -1;
    }
    for (size_t q = 0; q < nnzb; q++)
        rp[A->ci[q] + 1]++;
    for (int j = 0; j < A->nc; j++)
        rp[j + 1] += rp[j];
    memcpy(cnt, rp, ((size_t)A->nc + 1) * sizeof *cnt);
    for (int I = 0; I < A->nr; I++)
        for (int q = A->rp[I]; q < A->rp[I + 1]; q++)
            ci[cnt[A->ci[q]]++] = I;
    free(cnt);
    *trp = rp, *tci = ci;
    return 0;
}

/* U = the upper blocks (J >= I) of P^T A P, without holding A P whole:
 * U's pattern from the patterns (P^T's times A P's), then the values by
 * ranges of coarse rows (about GALERKIN_ROWS fine rows' worth each), one
 * range after another, each in parallel: the rows of A P that first
 * appear in the range are made into its buffer (row-parallel), then the
 * range's rows of U as P^T (A P) by rows (row-parallel); a buffer is freed
 * after the last range that reads it. Every block of U gets its terms in
 * the order that product gives them (ascending fine row; each A P block
 * summed as Gustavson's product sums it), so U is the same to the bit for
 * any number of threads, and as when A P was held whole. At level 0 A P
 * (3 x 6 blocks, ~11 per row: ~1.5 KB per vertex) was the setup's largest
 * transient; the live buffers hold the rows whose coarse columns span a
 * few ranges. Rows of U come out sorted. */
#define GALERKIN_ROWS 8192

/* fine row i of A P into row (its pattern's places: mk, a marker array) */
SP_INLINE void ap_row_k(const bsr *A, const bsr *P, const int *aprp, const int *apci,
                        double *row, int *mk, int i, int m, int n)
{
    int mn = m * n;
    memset(row, 0, (size_t)(aprp[i + 1] - aprp[i]) * mn * sizeof *row);
    for (int k = aprp[i]; k < aprp[i + 1]; k++)
        mk[apci[k]] = k - aprp[i];
    for (int q = A->rp[i]; q < A->rp[i + 1]; q++) {
        const double *a = A->v + (size_t)q * m * m;
        int K = A->ci[q];
        for (int t = P->rp[K]; t < P->rp[K + 1]; t++)
            gemm_k(a, P->v + (size_t)t * mn, row + (size_t)mk[P->ci[t]] * mn, m, m, n);
    }
}

/* coarse row I of U: U(I, J) += P(i, I)^T (A P)(i, J) over ascending i, J >= I */
SP_INLINE void ptap_row_k(const bsr *P, bsr *U, const int *aprp, const int *apci,
                          const int *ptrp, const int *ptci, const double *const *rowp, int *mk,
                          int I, int m, int n)
{
    int mn = m * n;
    for (int q = U->rp[I]; q < U->rp[I + 1]; q++)
        mk[U->ci[q]] = q;
    for (int q = ptrp[I]; q < ptrp[I + 1]; q++) {
        int i = ptci[q], t = P->rp[i];
        while (P->ci[t] != I)
            t++;
        double pt[8 * 8];
        const double *pb = P->v + (size_t)t * mn;
        for (int a = 0; a < m; a++)
            for (int b = 0; b < n; b++)
                pt[b * m + a] = pb[a * n + b];
        const double *row = rowp[i];
        for (int k = aprp[i]; k < aprp[i + 1]; k++) {
            int J = apci[k];
            if (J >= I)
                gemm_k(pt, row + (size_t)(k - aprp[i]) * mn, U->v + (size_t)mk[J] * n * n, n, m,
                       n);
        }
    }
}

SP_INLINE int galerkin_k(const bsr *A, const bsr *P, bsr *U, int m, int n)
{
    int nr = A->nr, nc = P->nc, fail = 0, mn = m * n;
    int *aprp = NULL, *apci = NULL, *ptrp = NULL, *ptci = NULL, *urp = NULL, *uci = NULL;
    memset(U, 0, sizeof *U);
    if (pattern_product(nr, A->rp, A->ci, P->rp, P->ci, nc, &aprp, &apci) ||
        pattern_transpose(P, &ptrp, &ptci) ||
        pattern_product(nc, ptrp, ptci, aprp, apci, nc, &urp, &uci))
        goto fail;
    /* the upper blocks only, in place (rows are sorted) */
    size_t w = 0;
    for (int I = 0; I < nc; I++) {
        int q0 = urp[I], q1 = urp[I + 1];
        urp[I] = (int)w;
        for (int q = q0; q < q1; q++)
            if (uci[q] >= I)
                uci[w++] = uci[q];
    }
    urp[nc] = (int)w;
    U->nr = U->nc = nc, U->br = U->bc = n;
    U->rp = urp, U->ci = uci;
    urp = uci = NULL;
    if (!(U->v = sp_calloc(w ? w * (size_t)n * n : 1, sizeof *U->v)))
        goto fail;
    /* ranges of coarse rows (~GALERKIN_ROWS fine rows' worth each), one
     * after the other, each in parallel: a fine row's A P row is made in
     * the range of its first coarse column, into that range's buffer,
     * which is freed after the range of the last coarse column any of its
     * rows has */
    int nch = nr / GALERKIN_ROWS;
    nch = nch < 1 ? 1 : nch > nc ? (nc > 0 ? nc : 1) : nch;
    int *chunk_of = sp_malloc(((size_t)nc + 1) * sizeof *chunk_of);
    int *first = sp_malloc(((size_t)nr + 1) * sizeof *first);
    int *start = sp_calloc((size_t)nch + 2, sizeof *start), *rows = sp_malloc(((size_t)nr + 1) * sizeof *rows);
    int *last = sp_malloc(((size_t)nch + 1) * sizeof *last);
    double **rowp = sp_malloc(((size_t)nr + 1) * sizeof *rowp);
    double **bufs = sp_calloc((size_t)nch + 1, sizeof *bufs);
    size_t *bufn = sp_calloc((size_t)nch + 1, sizeof *bufn);
    if (!chunk_of || !first || !start || !rows || !last || !rowp || !bufs || !bufn) {
        fail = 1;
        goto chunks_done;
    }
    for (int ch = 0; ch < nch; ch++) {
        int c0 = (int)((long long)nc * ch / nch), c1 = (int)((long long)nc * (ch + 1) / nch);
        for (int c = c0; c < c1; c++)
            chunk_of[c] = ch;
        last[ch] = ch;
    }
    for (int i = 0; i < nr; i++) {
        int lo = nch, hi = -1;
        for (int t = P->rp[i]; t < P->rp[i + 1]; t++) {
            int k = chunk_of[P->ci[t]];
            lo = k < lo ? k : lo;
            hi = k > hi ? k : hi;
        }
        first[i] = lo; /* nch: a row of P with no block (inert dofs) */
        rowp[i] = NULL;
        start[lo + 1]++;
        if (lo < nch && hi > last[lo])
            last[lo] = hi;
    }
    for (int k = 0; k <= nch; k++)
        start[k + 1] += start[k];
    {
        int *fill = sp_malloc(((size_t)nch + 1) * sizeof *fill);
        if (!fill) {
            fail = 1;
            goto chunks_done;
        }
        memcpy(fill, start, ((size_t)nch + 1) * sizeof *fill);
        for (int i = 0; i < nr; i++)
            rows[fill[first[i]]++] = i;
        free(fill);
    }
    for (int ch = 0; ch < nch && !fail; ch++) {
        int c0 = (int)((long long)nc * ch / nch), c1 = (int)((long long)nc * (ch + 1) / nch);
        /* this range's new rows of A P, each block in its pattern's place */
        int r0 = start[ch], r1 = start[ch + 1];
        size_t nb = 0;
        for (int r = r0; r < r1; r++)
            nb += (size_t)(aprp[rows[r] + 1] - aprp[rows[r]]);
        bufn[ch] = nb * mn;
        if (!(bufs[ch] = range_alloc(bufn[ch]))) {
            fail = 1;
            break;
        }
        nb = 0;
        for (int r = r0; r < r1; r++) {
            rowp[rows[r]] = bufs[ch] + nb * mn;
            nb += (size_t)(aprp[rows[r] + 1] - aprp[rows[r]]);
        }
        SP_PRAGMA(omp parallel num_threads(sp_team()) if ((r1 - r0) * m >= SP_PAR_MIN) reduction(| : fail))
        {
            int *mk = sp_marks(nc);
            if (!mk)
                fail = 1;
            SP_PRAGMA(omp for schedule(static))
            for (int r = r0; r < r1; r++) {
                if (!mk)
                    continue;
                if (m == 3 && n == 6)
                    ap_row_k(A, P, aprp, apci, rowp[rows[r]], mk, rows[r], 3, 6);
                else if (m == 6 && n == 6)
                    ap_row_k(A, P, aprp, apci, rowp[rows[r]], mk, rows[r], 6, 6);
                else
                    ap_row_k(A, P, aprp, apci, rowp[rows[r]], mk, rows[r], m, n);
            }
            free(mk);
        }
        /* U(I, J) += P(i, I)^T (A P)(i, J) over ascending i, J >= I */
        SP_PRAGMA(omp parallel num_threads(sp_team()) if ((c1 - c0) * n >= SP_PAR_MIN / 8) reduction(| : fail))
        {
            int *mk = sp_marks(nc);
            if (!mk)
                fail = 1;
            SP_PRAGMA(omp for schedule(static))
            for (int I = c0; I < c1; I++) {
                if (!mk)
                    continue;
                if (m == 3 && n == 6)
                    ptap_row_k(P, U, aprp, apci, ptrp, ptci, (const double *const *)rowp, mk, I,
                               3, 6);
                else if (m == 6 && n == 6)
                    ptap_row_k(P, U, aprp, apci, ptrp, ptci, (const double *const *)rowp, mk, I,
                               6, 6);
                else
                    ptap_row_k(P, U, aprp, apci, ptrp, ptci, (const double *const *)rowp, mk, I,
                               m, n);
            }
            free(mk);
        }
        /* the buffers whose rows no later range needs */
        for (int k = 0; k <= ch; k++)
            if (bufs[k] && last[k] <= ch) {
                range_free(bufs[k], bufn[k]);
                bufs[k] = NULL;
            }
    }
chunks_done:
    if (bufs && bufn)
        for (int k = 0; k <= nch; k++)
            range_free(bufs[k], bufn[k]);
    free(chunk_of), free(first), free(start), free(rows), free(last), free(rowp), free(bufs);
    free(bufn);
    free(aprp), free(apci), free(ptrp), free(ptci);
    if (fail) {
        bsr_free(U);
        return -1;
    }
    return 0;
fail:
    free(aprp), free(apci), free(ptrp), free(ptci), free(urp), free(uci);
    bsr_free(U);
    return -1;
}

static int bsr_galerkin_upper(const bsr *A, const bsr *P, bsr *U)
{
    int m = A->br, n = P->bc;
    if (A->nc != P->nr || A->bc != m || P->br != m || m > 8 || n > 8)
        return -1;
    if (m == 3 && n == 6)
        return galerkin_k(A, P, U, 3, 6);
    if (m == 6 && n == 6)
        return galerkin_k(A, P, U, 6, 6);
    if (m == 1 && n == 1)
        return galerkin_k(A, P, U, 1, 1);
    return galerkin_k(A, P, U, m, n);
}

/* ------------------------------------------------------------ level 0 */

/* Breadth-first order of the vertices, each component from a
 * pseudo-peripheral vertex (the last reached from its first vertex): rows
 * that are close in the order are close in the mesh, so the smoother's
 * parts (contiguous row ranges) are compact and share few couplings,
 * whatever the mesh's own numbering. */
static int bfs_order(const sp_pattern *p, int *perm)
{
    int nv = p->nv, pos = 0, id = 0;
    int *mark = sp_marks(nv);
    unsigned char *done = sp_calloc((size_t)(nv > 0 ? nv : 1), 1);
    if (!mark || !done) {
        free(mark);
        free(done);
        return -1;
    }
    for (int s0 = 0; s0 < nv; s0++) {
        if (done[s0])
            continue;
        int root = s0;
        /* pass 0 probes the component from s0 for its far end; pass 1
         * orders it from there (perm[pos..] is the queue of both) */
        for (int pass = 0; pass < 2; pass++) {
            int cur = id++, head = pos, tail = pos;
            perm[tail++] = root;
            mark[root] = cur;
            while (head < tail) {
                int v = perm[head++];
                for (int q = p->rp[v]; q < p->rp[v + 1]; q++) {
                    int u = p->ci[q];
                    if (mark[u] != cur && !done[u]) {
                        mark[u] = cur;
                        perm[tail++] = u;
                    }
                }
            }
            if (pass == 0) {
                root = perm[tail - 1];
            } else {
                for (int t = pos; t < tail; t++)
                    done[perm[t]] = 1;
                pos = tail;
            }
        }
    }
    free(mark);
    free(done);
    return pos == nv ? 0 : -1;
}

static int cmp_ll(const void *a, const void *b)
{
    long long x = *(const long long *)a, y = *(const long long *)b;
    return (x > y) - (x < y);
}

/* The block matrix of sparse.h in the order perm (row i = vertex perm[i],
 * columns renumbered and sorted), with the couplings of pinned dofs
 * dropped (their diagonal entries kept). */
static int convert_fine(const sp_pattern *p, const double *values, const unsigned char *pinned,
                        const int *perm, bsr *A)
{
    int nb = p->nv, bs = p->bs, bb = bs * bs;
    int *inv = sp_malloc((size_t)(nb > 0 ? nb : 1) * sizeof *inv);
    memset(A, 0, sizeof *A);
    if (!inv || bsr_alloc(A, nb, nb, bs, bs, (size_t)p->nnzb)) {
        free(inv);
        return -1;
    }
    for (int i = 0; i < nb; i++)
        inv[perm[i]] = i;
    int maxn = 0;
    for (int i = 0; i < nb; i++) {
        int n = p->rp[perm[i] + 1] - p->rp[perm[i]];
        A->rp[i + 1] = A->rp[i] + n;
        maxn = n > maxn ? n : maxn;
    }
    int fail = 0;
    /* rows in parallel, each sorting its renumbered columns as keys
     * (column, place in the pattern's row) and then copying each block
     * once to its place (a sort that moved the blocks moved ~50 of them
     * per row) */
    SP_PRAGMA(omp parallel num_threads(sp_team()) if (p->n >= SP_PAR_MIN) reduction(| : fail))
    {
        long long *key = sp_malloc(((size_t)maxn + 1) * sizeof *key);
        fail |= !key;
        SP_PRAGMA(omp for schedule(static))
        for (int i = 0; i < nb; i++) {
            if (!key)
                continue;
            int v = perm[i], q0 = p->rp[v], n = p->rp[v + 1] - q0, o = A->rp[i];
            for (int t = 0; t < n; t++)
                key[t] = (long long)inv[p->ci[q0 + t]] << 32 | t;
            if (n > 64)
                qsort(key, (size_t)n, sizeof *key, cmp_ll);
            else /* insertion sort (short rows) */
                for (int a = 1; a < n; a++) {
                    long long c = key[a];
                    int b = a - 1;
                    while (b >= 0 && key[b] > c)
                        key[b + 1] = key[b], b--;
                    key[b + 1] = c;
                }
            for (int k = 0; k < n; k++) {
                int t = (int)(key[k] & 0xffffffff);
                A->ci[o + k] = (int)(key[k] >> 32);
                const double *src = values + sp_pattern_slot(p, q0 + t) * bb;
                double *blk = A->v + (size_t)(o + k) * bb;
                int u = p->ci[q0 + t];
                /* a block below the diagonal of symmetric storage: its transpose's */
                int sa = sp_pattern_transposed(p, v, u) ? 1 : bs, sb = sa == bs ? 1 : bs;
                for (int a = 0; a < bs; a++)
                    for (int b = 0; b < bs; b++) {
                        int da = bs * v + a, db = bs * u + b;
                        blk[a * bs + b] = pinned && da != db && (pinned[da] || pinned[db])
                                              ? 0
                                              : src[a * sa + b * sb];
                    }
            }
        }
        free(key);
    }
    free(inv);
    if (fail) {
        bsr_free(A);
        return -1;
    }
    return 0;
}

/* ------------------------------------------------------------ per level */

/* Inverse of the diagonal blocks; dofs with a zero diagonal are inert. */
/* With l1 (the smoother's, once the partition is known): each scalar row's
 * diagonal gains the l1 norm of its couplings to other parts (l1 hybrid
 * Gauss-Seidel, Baker, Falgout, Kolev & Yang 2011), which keeps the hybrid
 * sweep convergent however strong those couplings are; without it (the
 * prolongator smoothing's D^-1 A) the plain diagonal blocks. */
static int level_diag(amg_level *L, int l1)
{
    const bsr *A = &L->A;
    int bs = L->bs, nr = A->nr;
    free(L->dpos);
    free(L->dinv);
    L->dpos = sp_malloc((size_t)(nr > 0 ? nr : 1) * sizeof *L->dpos);
    L->dinv = sp_malloc((size_t)(nr > 0 ? nr : 1) * bs * bs * sizeof *L->dinv);
    if (!L->dpos || !L->dinv)
        return SPROUT_ENOMEM;
    for (int I = 0; I < nr; I++) {
        int d = -1;
        for (int q = A->rp[I]; q < A->rp[I + 1]; q++)
            if (A->ci[q] == I)
                d = q;
        L->dpos[I] = d;
        double M[64], Inv[64];
        int dead[8];
        for (int i = 0; i < bs * bs; i++)
            M[i] = d >= 0 ? A->v[(size_t)d * bs * bs + i] : 0;
        if (l1 && L->qs && d >= 0) {
            const int *qs = L->qs + 3 * (size_t)I;
            for (int q = A->rp[I]; q < A->rp[I + 1]; q++) {
                if (q == qs[0])
                    q = qs[2]; /* skip the part's own columns */
                if (q >= A->rp[I + 1])
                    break;
                const double *blk = A->v + (size_t)q * bs * bs;
                for (int i = 0; i < bs; i++)
                    for (int k = 0; k < bs; k++)
                        M[i * bs + i] += fabs(blk[i * bs + k]);
            }
        }
        for (int i = 0; i < bs; i++) {
            dead[i] = !(M[i * bs + i] != 0);
            if (dead[i]) {
                for (int k = 0; k < bs; k++)
                    M[i * bs + k] = M[k * bs + i] = 0;
                M[i * bs + i] = 1;
            }
        }
        /* Cholesky M = L L^T in place (lower), then invert */
        for (int j = 0; j < bs; j++) {
            double s = M[j * bs + j];
            for (int k = 0; k < j; k++)
                s -= M[j * bs + k] * M[j * bs + k];
            if (!(s > 0))
                return SPROUT_ESOLVE;
            s = sqrt(s);
            M[j * bs + j] = s;
            for (int i = j + 1; i < bs; i++) {
                double t = M[i * bs + j];
                for (int k = 0; k < j; k++)
                    t -= M[i * bs + k] * M[j * bs + k];
                M[i * bs + j] = t / s;
            }
        }
        for (int c = 0; c < bs; c++) {
            double y[8];
            for (int i = 0; i < bs; i++) {
                double t = i == c ? 1 : 0;
                for (int k = 0; k < i; k++)
                    t -= M[i * bs + k] * y[k];
                y[i] = t / M[i * bs + i];
            }
            for (int i = bs - 1; i >= 0; i--) {
                double t = y[i];
                for (int k = i + 1; k < bs; k++)
                    t -= M[k * bs + i] * y[k];
                y[i] = t / M[i * bs + i];
            }
            for (int i = 0; i < bs; i++)
                Inv[i * bs + c] = y[i];
        }
        for (int i = 0; i < bs; i++)
            for (int k = 0; k < bs; k++)
                if (dead[i] || dead[k])
                    Inv[i * bs + k] = 0;
        memcpy(L->dinv + (size_t)I * bs * bs, Inv, (size_t)bs * bs * sizeof *Inv);
    }
    return SPROUT_OK;
}

/* Strength graph (symmetric criterion on block norms), then the 3-pass
 * greedy aggregation. agg[I] in [0, *nagg) or -1 (no strong neighbour:
 * left to the smoother). */
static int aggregate(const bsr *A, double theta, int *agg, int *nagg)
{
    int nr = A->nr, bs = A->br;
    double *dn = sp_malloc((size_t)(nr > 0 ? nr : 1) * sizeof *dn);
    int *sp = sp_malloc(((size_t)nr + 1) * sizeof *sp);
    int nnzb = A->rp[nr];
    int *sj = sp_malloc((size_t)(nnzb > 0 ? nnzb : 1) * sizeof *sj);
    double *sw = sp_malloc((size_t)(nnzb > 0 ? nnzb : 1) * sizeof *sw);
    int *agg1 = sp_malloc((size_t)(nr > 0 ? nr : 1) * sizeof *agg1);
    if (!dn || !sp || !sj || !sw || !agg1) {
        free(dn), free(sp), free(sj), free(sw), free(agg1);
        return -1;
    }
    for (int I = 0; I < nr; I++) {
        dn[I] = 0;
        for (int q = A->rp[I]; q < A->rp[I + 1]; q++)
            if (A->ci[q] == I) {
                double s = 0;
                for (int t = 0; t < bs * bs; t++)
                    s += A->v[(size_t)q * bs * bs + t] * A->v[(size_t)q * bs * bs + t];
                dn[I] = sqrt(s);
            }
    }
    int ns = 0;
    sp[0] = 0;
    for (int I = 0; I < nr; I++) {
        for (int q = A->rp[I]; q < A->rp[I + 1]; q++) {
            int J = A->ci[q];
            if (J == I)
                continue;
            double s = 0;
            for (int t = 0; t < bs * bs; t++)
                s += A->v[(size_t)q * bs * bs + t] * A->v[(size_t)q * bs * bs + t];
            s = sqrt(s);
            double ref = sqrt(dn[I] * dn[J]);
            if (s > theta * ref && s > 0) {
                sj[ns] = J;
                sw[ns] = ref > 0 ? s / ref : s;
                ns++;
            }
        }
        sp[I + 1] = ns;
    }
    for (int I = 0; I < nr; I++)
        agg[I] = -1;
    int na = 0;
    /* pass 1: a node and all its strong neighbours, when all are free */
    for (int I = 0; I < nr; I++) {
        if (agg[I] >= 0 || sp[I] == sp[I + 1])
            continue;
        int ok = 1;
        for (int q = sp[I]; q < sp[I + 1] && ok; q++)
            ok = agg[sj[q]] < 0;
        if (!ok)
            continue;
        agg[I] = na;
        for (int q = sp[I]; q < sp[I + 1]; q++)
            agg[sj[q]] = na;
        na++;
    }
    /* pass 2: join the pass-1 aggregate of the strongest aggregated neighbour */
    memcpy(agg1, agg, (size_t)nr * sizeof *agg);
    for (int I = 0; I < nr; I++) {
        if (agg1[I] >= 0)
            continue;
        double best = -1;
        int a = -1;
        for (int q = sp[I]; q < sp[I + 1]; q++)
            if (agg1[sj[q]] >= 0 && sw[q] > best)
                best = sw[q], a = agg1[sj[q]];
        if (a >= 0)
            agg[I] = a;
    }
    /* pass 3: what is left, with its free neighbours */
    for (int I = 0; I < nr; I++) {
        if (agg[I] >= 0 || sp[I] == sp[I + 1])
            continue;
        agg[I] = na;
        for (int q = sp[I]; q < sp[I + 1]; q++)
            if (agg[sj[q]] < 0)
                agg[sj[q]] = na;
        na++;
    }
    *nagg = na;
    free(dn), free(sp), free(sj), free(sw), free(agg1);
    return 0;
}

/* Tentative prolongator: per aggregate, Q R = B restricted to it (modified
 * Gram-Schmidt, twice, dropping dependent columns). P_tent block row I =
 * rows of Q for node I; the coarse near-null space Bc rows of aggregate a
 * = R (nns x nns). B: n x nns row-major. */
static int tentative(const bsr *A, int bs, const double *B, int nns, const int *agg, int na,
                     bsr *P, double *Bc)
{
    int nr = A->nr;
    int *cnt = sp_calloc((size_t)na + 1, sizeof *cnt);
    int *mem = sp_malloc((size_t)(nr > 0 ? nr : 1) * sizeof *mem);
    int nagr = 0;
    if (!cnt || !mem) {
        free(cnt), free(mem);
        return -1;
    }
    for (int I = 0; I < nr; I++)
        if (agg[I] >= 0)
            cnt[agg[I] + 1]++, nagr++;
    for (int a = 0; a < na; a++)
        cnt[a + 1] += cnt[a];
    int *pos = sp_malloc(((size_t)na + 1) * sizeof *pos);
    int maxsz = 0;
    if (!pos) {
        free(cnt), free(mem);
        return -1;
    }
    memcpy(pos, cnt, ((size_t)na + 1) * sizeof *pos);
    for (int I = 0; I < nr; I++)
        if (agg[I] >= 0)
            mem[pos[agg[I]]++] = I;
    for (int a = 0; a < na; a++)
        if (cnt[a + 1] - cnt[a] > maxsz)
            maxsz = cnt[a + 1] - cnt[a];
    double *M = sp_malloc((size_t)(maxsz > 0 ? maxsz : 1) * bs * nns * sizeof *M);
    if (!M || bsr_alloc(P, nr, na, bs, nns, (size_t)nagr)) {
        free(cnt), free(mem), free(pos), free(M);
        return -1;
    }
    /* one block per aggregated row, in row order */
    int q = 0;
    for (int I = 0; I < nr; I++) {
        if (agg[I] >= 0)
            P->ci[q++] = agg[I];
        P->rp[I + 1] = q;
    }
    for (int a = 0; a < na; a++) {
        int m = (cnt[a + 1] - cnt[a]) * bs;
        const int *nodes = mem + cnt[a];
        for (int t = 0; t < cnt[a + 1] - cnt[a]; t++)
            for (int i = 0; i < bs; i++)
                for (int c = 0; c < nns; c++)
                    M[(t * bs + i) * nns + c] = B[((size_t)nodes[t] * bs + i) * nns + c];
        double *R = Bc + (size_t)a * nns * nns;
        memset(R, 0, (size_t)nns * nns * sizeof *R);
        for (int c = 0; c < nns; c++) {
            double n0 = 0;
            for (int r = 0; r < m; r++)
                n0 += M[r * nns + c] * M[r * nns + c];
            n0 = sqrt(n0);
            for (int pass = 0; pass < 2; pass++)
                for (int k = 0; k < c; k++) {
                    double h = 0;
                    for (int r = 0; r < m; r++)
                        h += M[r * nns + k] * M[r * nns + c];
                    for (int r = 0; r < m; r++)
                        M[r * nns + c] -= h * M[r * nns + k];
                    R[k * nns + c] += h;
                }
            double nn = 0;
            for (int r = 0; r < m; r++)
                nn += M[r * nns + c] * M[r * nns + c];
            nn = sqrt(nn);
            if (!(nn > 1e-8 * n0) || nn == 0) {
                for (int r = 0; r < m; r++)
                    M[r * nns + c] = 0; /* dropped: an inert coarse dof */
            } else {
                for (int r = 0; r < m; r++)
                    M[r * nns + c] /= nn;
                R[c * nns + c] = nn;
            }
        }
        for (int t = 0; t < cnt[a + 1] - cnt[a]; t++) {
            int I = nodes[t];
            double *blk = P->v + (size_t)P->rp[I] * bs * nns;
            memcpy(blk, M + (size_t)t * bs * nns, (size_t)bs * nns * sizeof *blk);
        }
    }
    free(cnt), free(mem), free(pos), free(M);
    return 0;
}

static uint64_t rng_next(uint64_t *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return *s;
}

/* rho(D^-1 A) by power iteration with the Rayleigh quotient in the D norm */
static double spectral_radius(const amg_level *L, int its, double *x, double *y, double *z)
{
    int n = L->n, bs = L->bs;
    const bsr *A = &L->A;
    uint64_t s = 0x9E3779B97F4A7C15ULL;
    for (int i = 0; i < n; i++)
        x[i] = (double)(rng_next(&s) >> 11) / 9007199254740992.0 - 0.5;
    double rho = 0;
    for (int it = 0; it < its; it++) {
        bsr_spmv(A, x, y); /* y = A x */
        double xAx = 0, xDx = 0;
        for (int i = 0; i < n; i++)
            xAx += x[i] * y[i];
        for (int I = 0; I < A->nr; I++) {
            int d = L->dpos[I];
            if (d < 0)
                continue;
            const double *D = A->v + (size_t)d * bs * bs, *xi = x + (size_t)I * bs;
            for (int i = 0; i < bs; i++)
                for (int k = 0; k < bs; k++)
                    xDx += xi[i] * D[i * bs + k] * xi[k];
        }
        if (xDx > 0)
            rho = xAx / xDx;
        /* z = D^-1 y, normalised */
        double nz = 0;
        for (int I = 0; I < A->nr; I++) {
            const double *Di = L->dinv + (size_t)I * bs * bs, *yi = y + (size_t)I * bs;
            for (int i = 0; i < bs; i++) {
                double t = 0;
                for (int k = 0; k < bs; k++)
                    t += Di[i * bs + k] * yi[k];
                z[(size_t)I * bs + i] = t;
                nz += t * t;
            }
        }
        if (!(nz > 0))
            break;
        nz = 1 / sqrt(nz);
        for (int i = 0; i < n; i++)
            x[i] = z[i] * nz;
    }
    return rho;
}

/* P = P_tent - omega D^-1 A P_tent (pattern of A P_tent, which holds P_tent's) */
static int smooth_prolongator(const amg_level *L, const bsr *Pt, double omega, bsr *P)
{
    if (bsr_spgemm(&L->A, Pt, P))
        return -1;
    int bs = L->bs, nc = P->bc;
    double tmp[8 * 8];
    for (int I = 0; I < P->nr; I++) {
        const double *Di = L->dinv + (size_t)I * bs * bs;
        for (int q = P->rp[I]; q < P->rp[I + 1]; q++) {
            double *blk = P->v + (size_t)q * bs * nc;
            memset(tmp, 0, sizeof tmp);
            gemm_k(Di, blk, tmp, bs, bs, nc);
            for (int t = 0; t < bs * nc; t++)
                blk[t] = -omega * tmp[t];
        }
        /* + P_tent */
        for (int q = Pt->rp[I]; q < Pt->rp[I + 1]; q++) {
            int J = Pt->ci[q];
            for (int t = P->rp[I]; t < P->rp[I + 1]; t++)
                if (P->ci[t] == J) {
                    double *blk = P->v + (size_t)t * bs * nc;
                    const double *pb = Pt->v + (size_t)q * bs * nc;
                    for (int u = 0; u < bs * nc; u++)
                        blk[u] += pb[u];
                    break;
                }
        }
    }
    return 0;
}

/* The restriction's ranges: coarse rows split evenly, and for each the
 * fine rows that hold its blocks. As many ranges as threads may run them
 * (the most a team has, not this step's team, which a busy machine may
 * have cut to one while the hierarchy lasts for many steps): a fine row
 * with blocks in two ranges is read by both (a quarter of level 0's rows
 * in 8 ranges at 10^6 vertices, 4% in 2), and since each coarse sum adds
 * its terms in ascending fine rows whatever the ranges, the numbers do not
 * depend on how many there are. */
static int restriction_ranges(amg_level *L)
{
    const bsr *P = &L->P;
    int nc = P->nc, np = nc / 64, nt = sp_team_max();
    np = np < 1 ? 1 : np > SP_AMG_PARTS ? SP_AMG_PARTS : np;
    np = np > nt ? nt : np;
    L->rparts = np;
    for (int k = 0; k <= np; k++)
        L->rc[k] = (int)((long long)nc * k / np), L->rstart[k] = 0;
    /* pass 0 counts, pass 1 lists */
    for (int pass = 0; pass < 2; pass++) {
        int fill[SP_AMG_PARTS];
        for (int k = 0; k < np; k++)
            fill[k] = L->rstart[k];
        for (int i = 0; i < P->nr; i++) {
            for (int t = P->rp[i]; t < P->rp[i + 1]; t++) {
                int J = P->ci[t], k = (int)((long long)J * np / (nc > 0 ? nc : 1));
                while (k > 0 && J < L->rc[k])
                    k--;
                while (k + 1 < np && J >= L->rc[k + 1])
                    k++;
                /* a row's blocks are not sorted: count it once per range */
                int seen = 0;
                for (int u = P->rp[i]; u < t && !seen; u++) {
                    int K = P->ci[u];
                    seen = K >= L->rc[k] && K < L->rc[k + 1];
                }
                if (seen)
                    continue;
                if (pass == 0)
                    L->rstart[k + 1]++;
                else
                    L->rrows[fill[k]++] = i;
            }
        }
        if (pass == 0) {
            for (int k = 0; k < np; k++)
                L->rstart[k + 1] += L->rstart[k];
            if (!(L->rrows = sp_malloc(((size_t)L->rstart[np] + 1) * sizeof *L->rrows)))
                return -1;
        }
    }
    return 0;
}

/* R = P^T from P's single-precision values (P->f) */
static int transpose_single(const bsr *P, bsr *R)
{
    int nnzb = P->rp[P->nr], br = P->br, bc = P->bc;
    memset(R, 0, sizeof *R);
    R->nr = P->nc, R->nc = P->nr, R->br = bc, R->bc = br;
    R->rp = sp_calloc((size_t)P->nc + 1, sizeof *R->rp);
    R->ci = sp_malloc(((size_t)nnzb + 1) * sizeof *R->ci);
    R->f = sp_malloc(((size_t)nnzb * br * bc + 1) * sizeof *R->f);
    int *cnt = sp_malloc(((size_t)P->nc + 1) * sizeof *cnt);
    if (!R->rp || !R->ci || !R->f || !cnt) {
        free(cnt);
        bsr_free(R);
        return -1;
    }
    for (int q = 0; q < nnzb; q++)
        R->rp[P->ci[q] + 1]++;
    for (int j = 0; j < P->nc; j++)
        R->rp[j + 1] += R->rp[j];
    memcpy(cnt, R->rp, ((size_t)P->nc + 1) * sizeof *cnt);
    for (int I = 0; I < P->nr; I++)
        for (int q = P->rp[I]; q < P->rp[I + 1]; q++) {
            int d = cnt[P->ci[q]]++;
            R->ci[d] = I;
            const float *s = P->f + (size_t)q * br * bc;
            float *t = R->f + (size_t)d * br * bc;
            for (int i = 0; i < br; i++)
                for (int k = 0; k < bc; k++)
                    t[k * br + i] = s[i * bc + k];
        }
    free(cnt);
    return 0;
}

/* y_J += P(i, J)^T x_i for one br x bc block; level 0 of the elasticity's
 * (3 x 6) with the six sums as a vector of four and one of two, the same
 * operations in the same order */
SP_INLINE void restrict_block(const float *blk, const double *xi, double *yj, int br, int bc)
{
    if (br == 3 && bc == 6) {
#ifdef SP_WIDE_VECTORS
        v4d lo;
        v2d hi;
        memcpy(&lo, yj, sizeof lo);
        memcpy(&hi, yj + 4, sizeof hi);
        for (int k = 0; k < 3; k++) {
            lo += load4(blk + 6 * k) * xi[k];
            hi += load2(blk + 6 * k + 4) * xi[k];
        }
        memcpy(yj, &lo, sizeof lo);
        memcpy(yj + 4, &hi, sizeof hi);
#else
        v2d y[3];
        memcpy(y, yj, sizeof y);
        for (int k = 0; k < 3; k++)
            for (int h = 0; h < 3; h++)
                y[h] += load2(blk + 6 * k + 2 * h) * xi[k];
        memcpy(yj, y, sizeof y);
#endif
        return;
    }
    for (int a = 0; a < bc; a++)
        for (int k = 0; k < br; k++)
            yj[a] += (double)blk[k * bc + a] * xi[k];
}

/* y = P^T x for coarse rows [c0, c1) from the fine rows rows[0..nrows) */
SP_INLINE void restrict_range(const bsr *P, const double *x, double *y, int c0, int c1,
                              const int *rows, int nrows, int br, int bc)
{
    memset(y + (size_t)c0 * bc, 0, (size_t)(c1 - c0) * bc * sizeof *y);
    for (int r = 0; r < nrows; r++) {
        int i = rows[r];
        const double *xi = x + (size_t)i * br;
        for (int t = P->rp[i]; t < P->rp[i + 1]; t++) {
            int J = P->ci[t];
            if (J < c0 || J >= c1)
                continue;
            restrict_block(P->f + (size_t)t * br * bc, xi, y + (size_t)J * bc, br, bc);
        }
    }
}

static void restrict_to(const amg_level *L, const double *x, double *y)
{
    if (L->R.rp) {
        bsr_apply(&L->R, x, y, 0);
        return;
    }
    const bsr *P = &L->P;
    int br = P->br, bc = P->bc;
    SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) if (P->nc * bc >= SP_PAR_MIN))
    for (int k = 0; k < L->rparts; k++) {
        int c0 = L->rc[k], c1 = L->rc[k + 1], n = L->rstart[k + 1] - L->rstart[k];
        const int *rows = L->rrows + L->rstart[k];
        if (br == 3 && bc == 6)
            restrict_range(P, x, y, c0, c1, rows, n, 3, 6);
        else if (br == 6 && bc == 6)
            restrict_range(P, x, y, c0, c1, rows, n, 6, 6);
        else if (br == 1 && bc == 1)
            restrict_range(P, x, y, c0, c1, rows, n, 1, 1);
        else
            restrict_range(P, x, y, c0, c1, rows, n, br, bc);
    }
}

static void level_free(amg_level *L)
{
    bsr_free(&L->A);
    for (int k = 0; k < SP_NGROUPS; k++)
        free(L->G[k].rp);
    free(L->G[SP_LO].ci);
    free(L->G[SP_LO].f);
    bsr_free(&L->P);
    free(L->rrows);
    bsr_free(&L->R);
    free(L->qs);
    free(L->dpos);
    free(L->dinv);
    free(L->dinvf);
    free(L->x);
    free(L->b);
    free(L->r);
    memset(L, 0, sizeof *L);
}

void sp_amg_destroy(sp_amg **pg)
{
    if (!pg || !*pg)
        return;
    sp_amg *g = *pg;
    for (int l = 0; l < SP_AMG_MAXLEV; l++)
        level_free(&g->lev[l]);
    free(g->perm);
    free(g->chol);
    free(g);
    *pg = NULL;
}

/* Dense Cholesky of the coarsest level (inert dofs get a unit diagonal). */
static int coarse_factor(sp_amg *g)
{
    amg_level *L = &g->lev[g->nlev - 1];
    int n = L->n, bs = L->bs, info = 0;
    g->nc = n;
    g->chol = sp_calloc((size_t)n * n > 0 ? (size_t)n * n : 1, sizeof *g->chol);
    if (!g->chol)
        return SPROUT_ENOMEM;
    const bsr *A = &L->A;
    for (int I = 0; I < A->nr; I++)
        for (int q = A->rp[I]; q < A->rp[I + 1]; q++) {
            int J = A->ci[q];
            const double *blk = A->v + (size_t)q * bs * bs;
            for (int i = 0; i < bs; i++)
                for (int k = 0; k < bs; k++)
                    g->chol[(size_t)(J * bs + k) * n + I * bs + i] = blk[i * bs + k];
        }
    for (int i = 0; i < n; i++)
        if (g->chol[(size_t)i * n + i] == 0)
            g->chol[(size_t)i * n + i] = 1;
    if (n > 0) {
        /* a threaded LAPACK's blocking depends on its thread count */
        sp_blas_serial_begin();
        dpotrf_("L", &n, g->chol, &n, &info);
        sp_blas_serial_end();
    }
    return info == 0 ? SPROUT_OK : SPROUT_ESOLVE;
}

static int alloc_work(amg_level *L)
{
    size_t n = (size_t)(L->n > 0 ? L->n : 1);
    L->x = sp_malloc(n * sizeof *L->x);
    L->b = sp_malloc(n * sizeof *L->b);
    L->r = sp_malloc(n * sizeof *L->r);
    return L->x && L->b && L->r ? 0 : -1;
}

static int setup(sprout_ctx *ctx, const sp_pattern *p, const double *values, double **release,
                 const double *coords, const unsigned char *pinned, const sp_amg_opts *opts,
                 sp_amg **out);

int sp_amg_setup(sprout_ctx *ctx, const sp_pattern *p, const double *values,
                 const double *coords, const unsigned char *pinned, sp_amg **out)
{
    return setup(ctx, p, values, NULL, coords, pinned, NULL, out);
}

int sp_amg_setup_opts(sprout_ctx *ctx, const sp_pattern *p, const double *values,
                      const double *coords, const unsigned char *pinned,
                      const sp_amg_opts *opts, sp_amg **out)
{
    return setup(ctx, p, values, NULL, coords, pinned, opts, out);
}

int sp_amg_setup_release(sprout_ctx *ctx, const sp_pattern *p, double **values,
                         const double *coords, const unsigned char *pinned, sp_amg **out)
{
    return setup(ctx, p, *values, values, coords, pinned, NULL, out);
}

static int setup(sprout_ctx *ctx, const sp_pattern *p, const double *values, double **release,
                 const double *coords, const unsigned char *pinned, const sp_amg_opts *opts,
                 sp_amg **out)
{
    double t0 = sp_now(), t;
    *out = NULL;
    if (p->bs < 1 || p->bs > 6)
        return sp_error(ctx, SPROUT_EINVAL, "amg: block size %d not supported", p->bs);
    sp_amg *g = sp_calloc(1, sizeof *g);
    if (!g)
        return sp_error(ctx, SPROUT_ENOMEM, "amg: out of memory");
    if (opts)
        g->opt = *opts;
    else {
        sp_amg_default_opts(&g->opt);
        /* scalar problems coarsen to ~5% per level, so the last level
         * above 1,500 dofs can leave a dense coarsest level of ~700 (the
         * 13k-vertex sphere's diffusion: 13,167 -> 687), whose triangular
         * solves cost more than the smoothing; one more level is cheaper
         * (diffusion 9.2 -> 7.7 ms per step, median of four runs) */
        if (p->bs == 1)
            g->opt.coarse_max = 200;
    }
    int maxlev = g->opt.max_levels < 1 ? 1 : g->opt.max_levels > SP_AMG_MAXLEV ? SP_AMG_MAXLEV
                                                                                : g->opt.max_levels;
    int rc = SPROUT_OK, bs = p->bs;
    int *agg = NULL;
    double *B = NULL, *Bc = NULL;
    bsr Pt = {0}, Ua = {0};
    g->n = p->n;
    amg_level *L0 = &g->lev[0];
    L0->bs = bs;
    L0->n = p->n;
    g->perm = sp_malloc((size_t)(p->nv > 0 ? p->nv : 1) * sizeof *g->perm);
    if (!g->perm || bfs_order(p, g->perm) ||
        convert_fine(p, values, pinned, g->perm, &L0->A))
        goto oom;
    if (release) {
        free(*release);
        *release = NULL;
    }
    g->st.t_convert = sp_now() - t0;
    /* the near-null space of level 0 */
    int nns = bs == 3 && coords ? 6 : bs;
    B = sp_calloc((size_t)p->n * nns, sizeof *B);
    if (!B)
        goto oom;
    double c[3] = {0, 0, 0}, scale = 0;
    if (nns == 6) {
        for (int v = 0; v < p->nv; v++)
            for (int k = 0; k < 3; k++)
                c[k] += coords[3 * v + k] / p->nv;
        for (int v = 0; v < p->nv; v++)
            for (int k = 0; k < 3; k++)
                scale = fmax(scale, fabs(coords[3 * v + k] - c[k]));
        scale = scale > 0 ? 1 / scale : 1;
    }
    for (int i = 0; i < p->nv; i++) {
        int v = g->perm[i]; /* level 0 row i */
        double *r0 = B + (size_t)bs * i * nns;
        for (int k = 0; k < bs; k++)
            r0[k * nns + k] = 1;
        if (nns == 6) {
            double x = (coords[3 * v] - c[0]) * scale, y = (coords[3 * v + 1] - c[1]) * scale,
                   z = (coords[3 * v + 2] - c[2]) * scale;
            /* rotations about x, y, z: e_k x r */
            r0[0 * 6 + 3] = 0, r0[1 * 6 + 3] = -z, r0[2 * 6 + 3] = y;
            r0[0 * 6 + 4] = z, r0[1 * 6 + 4] = 0, r0[2 * 6 + 4] = -x;
            r0[0 * 6 + 5] = -y, r0[1 * 6 + 5] = x, r0[2 * 6 + 5] = 0;
        }
        if (pinned)
            for (int k = 0; k < bs; k++)
                if (pinned[bs * v + k])
                    for (int cc = 0; cc < nns; cc++)
                        r0[k * nns + cc] = 0;
    }
    int l = 0;
    for (;;) {
        amg_level *L = &g->lev[l];
        if (alloc_work(L))
            goto oom;
        t = sp_now();
        int drc = level_diag(L, 0);
        if (drc) {
            rc = drc == SPROUT_ENOMEM ? sp_error(ctx, drc, "amg: out of memory")
                                      : sp_error(ctx, drc,
                                                 "amg: level %d diagonal block is not positive "
                                                 "definite",
                                                 l);
            goto fail;
        }
        g->st.t_smooth_p += sp_now() - t;
        if (L->n <= g->opt.coarse_max || l + 1 >= maxlev)
            break; /* the coarsest level: solved densely, never smoothed */
        t = sp_now();
        int na = 0;
        agg = sp_malloc((size_t)(L->A.nr > 0 ? L->A.nr : 1) * sizeof *agg);
        if (!agg || aggregate(&L->A, g->opt.theta, agg, &na))
            goto oom;
        if (na == 0 || (double)na * nns >= 0.9 * L->n) {
            free(agg), agg = NULL;
            break; /* not coarsening any more */
        }
        Bc = sp_malloc((size_t)na * nns * nns * sizeof *Bc);
        if (!Bc || tentative(&L->A, L->bs, B, nns, agg, na, &Pt, Bc))
            goto oom;
        free(agg), agg = NULL;
        g->st.t_aggregate += sp_now() - t;
        t = sp_now();
        if (g->opt.smooth_p) {
            double rho = spectral_radius(L, g->opt.power_its, L->x, L->b, L->r);
            double omega = rho > 0 ? 4.0 / (3.0 * rho) : 0;
            if (smooth_prolongator(L, &Pt, omega, &L->P))
                goto oom;
            bsr_free(&Pt);
        } else {
            L->P = Pt;
            memset(&Pt, 0, sizeof Pt);
        }
        /* the smoother's partition and l1 diagonal, now that P is smoothed */
        if (level_parts(L) || (L->nparts > 1 && level_diag(L, 1)))
            goto oom;
        g->st.t_smooth_p += sp_now() - t;
        t = sp_now();
        amg_level *C = &g->lev[l + 1];
        /* each matrix goes to single precision as soon as the setup has
         * no more use for its doubles, so that the level's double copies
         * are not all held at once */
        if (bsr_galerkin_upper(&L->A, &L->P, &Ua) || split_single(L) ||
            to_single(&L->P) ||
            (l == 0 && L->bs > 1 && L->A.nr > SP_AMG_RANGES_ROWS ? restriction_ranges(L)
                                                                 : transpose_single(&L->P, &L->R)))
            goto oom;
        if (bsr_sym_from_upper(&Ua, &C->A))
            goto oom;
        bsr_free(&Ua);
        g->st.t_galerkin += sp_now() - t;
        C->bs = nns;
        C->n = na * nns;
        free(B);
        B = Bc;
        Bc = NULL;
        l++;
    }
    g->nlev = l + 1;
    t = sp_now();
    if ((rc = coarse_factor(g))) {
        rc = rc == SPROUT_ENOMEM ? sp_error(ctx, rc, "amg: out of memory")
                                 : sp_error(ctx, rc, "amg: coarsest matrix (%d) is not positive "
                                                     "definite",
                                            g->nc);
        goto fail;
    }
    g->st.t_coarse = sp_now() - t;
    free(B);
    B = NULL;
    for (int k = 0; k < g->nlev; k++) {
        amg_level *L = &g->lev[k];
        if (to_single(&L->A) || to_single(&L->P))
            goto oom;
        if (L->dinv) {
            size_t nd = (size_t)L->A.nr * L->bs * L->bs;
            if (!(L->dinvf = sp_malloc((nd ? nd : 1) * sizeof *L->dinvf)))
                goto oom;
            /* symmetric to the last bit, so the V-cycle stays symmetric */
            int bs = L->bs, bb = bs * bs;
            for (size_t I = 0; I < (size_t)L->A.nr; I++)
                for (int i = 0; i < bs; i++)
                    for (int k = 0; k < bs; k++)
                        L->dinvf[I * bb + i * bs + k] =
                            (float)(0.5 * (L->dinv[I * bb + i * bs + k] + L->dinv[I * bb + k * bs + i]));
            free(L->dinv);
            L->dinv = NULL;
        }
    }
    /* the V-cycle borrows its caller's output vector for level 0's residual */
    free(g->lev[0].r);
    g->lev[0].r = NULL;
    /* stats */
    sp_amg_stats *st = &g->st;
    st->levels = g->nlev;
    double nnz0 = 0, nnzs = 0, ns = 0;
    st->bytes = sizeof *g + (size_t)g->nc * g->nc * sizeof(double) +
                (size_t)g->lev[0].A.nr * sizeof(int);
    for (int k = 0; k < g->nlev; k++) {
        amg_level *L = &g->lev[k];
        st->n[k] = L->n;
        st->nblocks[k] = L->A.nr;
        st->nnz[k] = level_blocks(L) * L->bs * L->bs;
        if (k == 0)
            nnz0 = (double)st->nnz[0];
        nnzs += (double)st->nnz[k];
        ns += L->n;
        st->bytes_a[k] = level_matrix_bytes(L);
        size_t rr = (L->rrows ? ((size_t)L->rstart[L->rparts] + 1) * sizeof(int) : 0) +
                    bsr_bytes(&L->R);
        st->bytes_pr[k] = bsr_bytes(&L->P) + rr;
        st->bytes += level_matrix_bytes(L) + bsr_bytes(&L->P) + rr +
                     (L->qs ? 3 * (size_t)L->A.nr * sizeof(int) : 0) +
                     (size_t)L->A.nr * (sizeof(int) + (size_t)L->bs * L->bs * sizeof(float)) +
                     (k == 0 ? 2 : 3) * (size_t)L->n * sizeof(double);
    }
    st->op_complexity = nnz0 > 0 ? nnzs / nnz0 : 1;
    st->grid_complexity = g->n > 0 ? ns / g->n : 1;
    st->t_setup = sp_now() - t0;
    *out = g;
    return SPROUT_OK;
oom:
    rc = sp_error(ctx, SPROUT_ENOMEM, "amg: out of memory in setup");
fail:
    free(agg);
    free(B);
    free(Bc);
    bsr_free(&Pt);
    bsr_free(&Ua);
    sp_amg_destroy(&g);
    return rc;
}

/* x = A_c^-1 b on the coarsest level: L L^T x = b, the dense lower
 * factor column-major (forward by columns, backward by dot products) */
static void coarse_solve(const sp_amg *g, const double *b, double *x)
{
    int n = g->nc;
    const double *Lf = g->chol;
    memcpy(x, b, (size_t)n * sizeof *x);
    for (int j = 0; j < n; j++) {
        const double *col = Lf + (size_t)j * n;
        double xj = x[j] / col[j];
        x[j] = xj;
        for (int i = j + 1; i < n; i++)
            x[i] -= col[i] * xj;
    }
    for (int j = n - 1; j >= 0; j--) {
        const double *col = Lf + (size_t)j * n;
        double t = x[j];
        for (int i = j + 1; i < n; i++)
            t -= col[i] * x[i];
        x[j] = t / col[j];
    }
}

/* x = V-cycle(b) on level l (x, b: that level's work arrays; r its
 * residual's, which on level 0 the caller lends) */
static void vcycle(const sp_amg *g, int l, double *r)
{
    const amg_level *L = &g->lev[l];
    if (l == g->nlev - 1) {
        coarse_solve(g, L->b, L->x);
        return;
    }
    const amg_level *C = &g->lev[l + 1];
    presmooth(L, g->opt.sweeps, L->b, L->x, r);
    restrict_to(L, r, C->b);
    vcycle(g, l + 1, C->r);
    bsr_apply(&L->P, C->x, L->x, 1);
    postsmooth(L, g->opt.sweeps, L->b, L->x, r);
}

/* v_perm = v in level 0's order (to = 1), or back (to = 0) */
static void permute(const sp_amg *g, const double *in, double *out, int to)
{
    int bs = g->lev[0].bs, nv = g->lev[0].A.nr;
    SP_PAR_FOR(g->n)
    for (int i = 0; i < nv; i++) {
        int w = bs == 3 ? 3 : bs; /* a constant for the elasticity's blocks */
        size_t a = (size_t)w * i, b = (size_t)w * g->perm[i];
        for (int k = 0; k < w; k++) {
            if (to)
                out[a + k] = in[b + k];
            else
                out[b + k] = in[a + k];
        }
    }
}

void sp_amg_apply(const sp_amg *g, const double *r, double *z)
{
    /* z, written only at the end, is level 0's residual vector meanwhile */
    permute(g, r, g->lev[0].b, 1);
    vcycle(g, 0, z);
    permute(g, g->lev[0].x, z, 0);
}

void sp_amg_get_stats(const sp_amg *g, sp_amg_stats *st) { *st = g->st; }
int sp_amg_size(const sp_amg *g) { return g->n; }

int sp_amg_pcg(sprout_ctx *ctx, const sp_amg *g, const sp_pattern *pat, const double *values,
               const double *b, double *x, double tol, int maxit, int *its, double *relres)
{
    int n = g->n;
    double *w = sp_malloc(4 * (size_t)(n > 0 ? n : 1) * sizeof *w);
    *its = 0;
    if (!w)
        return sp_error(ctx, SPROUT_ENOMEM, "amg: out of memory in CG");
    double *r = w, *z = r + n, *p = z + n, *q = p + n;
    double bn = sqrt(sp_par_dot(b, b, n));
    if (bn == 0) {
        memset(x, 0, (size_t)n * sizeof *x);
        *relres = 0;
        free(w);
        return SPROUT_OK;
    }
    sp_pattern_spmv(pat, values, x, q);
    for (int i = 0; i < n; i++)
        r[i] = b[i] - q[i];
    double res = sqrt(sp_par_dot(r, r, n)) / bn;
    int rc = SPROUT_OK;
    if (res > tol) {
        sp_amg_apply(g, r, z);
        memcpy(p, z, (size_t)n * sizeof *p);
        double rz = sp_par_dot(r, z, n);
        for (int it = 1; it <= maxit; it++) {
            sp_pattern_spmv(pat, values, p, q);
            double pq = sp_par_dot(p, q, n);
            if (!(pq > 0)) {
                rc = sp_error(ctx, SPROUT_ESOLVE, "amg: CG broke down (p.Ap = %g)", pq);
                break;
            }
            *its = it;
            res = sqrt(sp_par_cg_update(x, r, p, q, rz / pq, n)) / bn;
            if (!(res == res)) {
                rc = sp_error(ctx, SPROUT_ESOLVE, "amg: CG produced non-finite values");
                break;
            }
            if (res <= tol)
                break;
            sp_amg_apply(g, r, z);
            double rz1 = sp_par_dot(r, z, n);
            sp_par_xpby(z, rz1 / rz, p, n);
            rz = rz1;
        }
    }
    sp_pattern_spmv(pat, values, x, q);
    for (int i = 0; i < n; i++)
        r[i] = b[i] - q[i];
    *relres = sqrt(sp_par_dot(r, r, n)) / bn;
    free(w);
    if (!rc && !(*relres <= tol))
        rc = sp_error(ctx, SPROUT_ESOLVE, "amg: CG reached relative residual %.3g > %.3g in %d "
                                          "iterations",
                      *relres, tol, *its);
    return rc;
}

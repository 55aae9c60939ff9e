/*
 * vtu.c: VTK XML output: the mesh with its fields and step outputs as an
 * ASCII UnstructuredGrid (.vtu), and ParaView collections (.pvd).
 *
 * Numbers are printed with %.17g, so a file read back gives the same doubles.
 * Outputs that do not exist yet (before the first step) are written as zeros,
 * so every stage of a run has the same arrays.
 *
 * Both writers are atomic: they write "path.tmp", flush and close it checking
 * for errors, then rename() it over path. On failure the temporary file is
 * removed and path is left as it was.
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"
#include "memory.h"
#include "parallel.h"

enum { VTK_TETRA = 10, VTK_WEDGE = 13 };

/* ------------------------------------------------------------ atomic files */

typedef struct {
    sprout_ctx *ctx;
    const char *path;
    char *tmp;
    FILE *f;
} afile;

static int afile_open(sprout_ctx *ctx, const char *path, afile *a)
{
    memset(a, 0, sizeof *a);
    a->ctx = ctx;
    a->path = path;
    size_t n = strlen(path);
    a->tmp = sp_malloc(n + 5);
    if (!a->tmp)
        return sp_error(ctx, SPROUT_ENOMEM, "%s: out of memory", path);
    memcpy(a->tmp, path, n);
    memcpy(a->tmp + n, ".tmp", 5);
    a->f = fopen(a->tmp, "w");
    if (!a->f) {
        int rc = sp_error(ctx, SPROUT_EIO, "%s: cannot write: %s", path, strerror(errno));
        free(a->tmp);
        a->tmp = NULL;
        return rc;
    }
    return SPROUT_OK;
}

/* Finish the file: on rc == OK flush, close and rename; otherwise (or if any
 * of that fails) close and remove the temporary. Returns the final status. */
static int afile_close(afile *a, int rc)
{
    if (!a->tmp)
        return rc;
    if (rc == SPROUT_OK) {
        int err = 0;
        errno = 0;
        if (fflush(a->f) != 0 || ferror(a->f))
            err = errno ? errno : EIO;
        if (fclose(a->f) != 0 && !err)
            err = errno ? errno : EIO;
        a->f = NULL;
        if (!err && rename(a->tmp, a->path) != 0)
            err = errno ? errno : EIO;
        if (err)
            rc = sp_error(a->ctx, SPROUT_EIO, "%s: write failed: %s", a->path, strerror(err));
    }
    if (a->f)
        fclose(a->f);
    if (rc != SPROUT_OK)
        remove(a->tmp);
    free(a->tmp);
    a->tmp = NULL;
    a->f = NULL;
    return rc;
}

/* ------------------------------------------------------------ xml helpers */

static void put_escaped(FILE *f, const char *s)
{
    for (; *s; s++) {
        switch (*s) {
        case '&': fputs("&amp;", f); break;
        case '<': fputs("&lt;", f); break;
        case '>': fputs("&gt;", f); break;
        case '"': fputs("&quot;", f); break;
        case '\'': fputs("&apos;", f); break;
        default: fputc(*s, f);
        }
    }
}

/* Binary DataArrays (VTK XML format="binary"): base64 of a UInt64 byte
 * count followed by the raw little-endian values. Exact, and ~20x faster to
 * write than %.17g text. */

typedef struct b64 {
    FILE *f;
    unsigned char in[3];
    int n;
    char out[4096];
    size_t nout;
} b64;

static const char B64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/* the 4 characters of a group of n (1..3) bytes, '='-padded */
static inline void b64_group(const unsigned char *p, int n, char *o)
{
    unsigned v = (unsigned)p[0] << 16 | (unsigned)(n > 1 ? p[1] : 0) << 8 | (unsigned)(n > 2 ? p[2] : 0);
    o[0] = B64[v >> 18 & 63];
    o[1] = B64[v >> 12 & 63];
    o[2] = n > 1 ? B64[v >> 6 & 63] : '=';
    o[3] = n > 2 ? B64[v & 63] : '=';
}

static void b64_emit(b64 *b, const unsigned char *p, int n)
{
    b64_group(p, n, b->out + b->nout);
    b->nout += 4;
    if (b->nout == sizeof b->out) {
        fwrite(b->out, 1, b->nout, b->f);
        b->nout = 0;
    }
}

static void b64_put(b64 *b, const void *data, size_t len)
{
    const unsigned char *p = data;
    size_t i = 0;
    while (b->n && i < len) { /* complete a pending group */
        b->in[b->n++] = p[i++];
        if (b->n == 3) {
            b64_emit(b, b->in, 3);
            b->n = 0;
        }
    }
    for (; i + 3 <= len; i += 3)
        b64_emit(b, p + i, 3);
    while (i < len)
        b->in[b->n++] = p[i++];
}

static void b64_end(b64 *b)
{
    if (b->n)
        b64_emit(b, b->in, b->n);
    b->n = 0;
    fwrite(b->out, 1, b->nout, b->f);
    b->nout = 0;
}

/* base64 of in[0..n) into out, in parallel: every 3-byte group is encoded
 * on its own, so any split of the groups gives the same bytes */
static size_t b64_all(const unsigned char *in, size_t n, char *out)
{
    size_t ng = (n + 2) / 3;
    SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) if (ng >= 16 * SP_PAR_MIN))
    for (size_t g = 0; g < ng; g++)
        b64_group(in + 3 * g, n - 3 * g < 3 ? (int)(n - 3 * g) : 3, out + 4 * g);
    return 4 * ng;
}

/* Where a binary array's bytes come from: a plain array (copied), zeros
 * (v NULL), or items made one by one as they are written, so that no copy
 * of the array is held: an element output kept as floats, given out as 9
 * or 3 floats per element; a cell's connectivity, offset or type; an
 * element's volume or quality. */
enum { SRC_COPY, SRC_OUTPUT, SRC_CONN, SRC_OFFSET, SRC_TYPE, SRC_VOLUME, SRC_QUALITY };
typedef struct byte_src {
    int kind;
    const void *v;            /* SRC_COPY: the bytes (NULL: zeros); SRC_OUTPUT: the floats */
    int out;                  /* SRC_OUTPUT: its sp_out index */
    const sprout_mesh *m;     /* the made items' mesh */
} byte_src;

static void cell_order(const sprout_mesh *m, size_t e, int order[6]);
static double made_value(const sprout_mesh *m, int kind, size_t e);

static size_t item_size(const byte_src *s)
{
    switch (s->kind) {
    case SRC_OUTPUT: return (size_t)sp_out_nc(s->out) * sizeof(float);
    case SRC_CONN: return (size_t)s->m->type * sizeof(int64_t);
    case SRC_TYPE: return 1;
    default: return 8; /* an Int64 offset, a Float64 volume or quality */
    }
}

/* item e into dst (item_size bytes) */
static void make_item(const byte_src *s, size_t e, unsigned char *dst)
{
    const sprout_mesh *m = s->m;
    if (s->kind == SRC_OUTPUT) {
        double d[9];
        float x[9];
        int nc = sp_out_nc(s->out);
        sp_out_unpack(s->out, &((const float *)s->v)[(size_t)sp_out_width(s->out) * e], d);
        for (int c = 0; c < nc; c++)
            x[c] = (float)d[c];
        memcpy(dst, x, (size_t)nc * sizeof *x);
    } else if (s->kind == SRC_CONN) {
        int order[6], npe = m->type;
        int64_t c[6];
        cell_order(m, e, order);
        for (int k = 0; k < npe; k++)
            c[k] = m->conn[e * (size_t)npe + (size_t)order[k]];
        memcpy(dst, c, (size_t)npe * sizeof *c);
    } else if (s->kind == SRC_OFFSET) {
        int64_t o = (int64_t)((e + 1) * (size_t)m->type);
        memcpy(dst, &o, sizeof o);
    } else if (s->kind == SRC_TYPE) {
        dst[0] = m->type == SPROUT_P6 ? VTK_WEDGE : VTK_TETRA;
    } else {
        double v = made_value(m, s->kind, e);
        memcpy(dst, &v, sizeof v);
    }
}

/* bytes [off, off + len) of the data into dst: the whole items in
 * parallel, a piece's partial first and last items through a buffer */
static void src_bytes(const byte_src *s, size_t off, size_t len, unsigned char *dst)
{
    if (s->kind == SRC_COPY) {
        if (s->v)
            memcpy(dst, (const unsigned char *)s->v + off, len);
        else
            memset(dst, 0, len);
        return;
    }
    size_t isz = item_size(s), end = off + len;
    size_t e0 = (off + isz - 1) / isz, e1 = end / isz; /* whole items [e0, e1) */
    unsigned char tmp[64];
    if (e0 > e1) { /* inside one item */
        make_item(s, off / isz, tmp);
        memcpy(dst, tmp + off % isz, len);
        return;
    }
    if (off % isz) {
        make_item(s, off / isz, tmp);
        memcpy(dst, tmp + off % isz, e0 * isz - off);
    }
    SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) if (e1 - e0 >= SP_PAR_MIN))
    for (size_t e = e0; e < e1; e++)
        make_item(s, e, dst + (e * isz - off));
    if (end % isz && e1 * isz < end) {
        make_item(s, e1, tmp);
        memcpy(dst + (e1 * isz - off), tmp, end - e1 * isz);
    }
}

static void put_binary_src(FILE *f, const byte_src *src, size_t nbytes)
{
    /* the byte count followed by the data, in pieces of B64_PIECE bytes (a
     * multiple of 3, so the pieces' encodings join up), each gathered into
     * a buffer and encoded in parallel; without the memory for the
     * buffers, the same bytes by the streaming encoder */
    enum { B64_PIECE = 3 << 20 };
    uint64_t hdr = (uint64_t)nbytes;
    size_t total = sizeof hdr + nbytes;
    size_t cap = total < B64_PIECE ? total : B64_PIECE;
    unsigned char *in = sp_malloc(cap);
    char *out = in ? sp_malloc(4 * ((cap + 2) / 3)) : NULL;
    if (in && out) {
        fputs("          ", f);
        for (size_t pos = 0; pos < total; pos += cap) {
            size_t len = total - pos < cap ? total - pos : cap, k = 0;
            for (; pos + k < sizeof hdr && k < len; k++) /* the byte count */
                in[k] = ((const unsigned char *)&hdr)[pos + k];
            src_bytes(src, pos + k - sizeof hdr, len - k, in + k);
            fwrite(out, 1, b64_all(in, len, out), f);
        }
        fputc('\n', f);
        free(in);
        free(out);
        return;
    }
    free(in);
    free(out);
    b64 b;
    b.f = f;
    b.n = 0;
    b.nout = 0;
    fputs("          ", f);
    b64_put(&b, &hdr, sizeof hdr);
    unsigned char piece[72];
    for (size_t k = 0; k < nbytes; k += sizeof piece) {
        size_t n = nbytes - k < sizeof piece ? nbytes - k : sizeof piece;
        src_bytes(src, k, n, piece);
        b64_put(&b, piece, n);
    }
    b64_end(&b);
    fputc('\n', f);
}

static void put_binary(FILE *f, const void *data, size_t nbytes)
{
    byte_src s = {SRC_COPY, data, 0, NULL};
    put_binary_src(f, &s, nbytes);
}

/* A Float64 DataArray of n tuples of nc components; v NULL writes zeros. */
static void put_doubles(FILE *f, int binary, const char *name, int nc, size_t n, const double *v)
{
    fputs("        <DataArray type=\"Float64\" Name=\"", f);
    put_escaped(f, name);
    fprintf(f, "\" NumberOfComponents=\"%d\" format=\"%s\">\n", nc, binary ? "binary" : "ascii");
    if (binary) {
        put_binary(f, v, n * (size_t)nc * sizeof(double));
        fputs("        </DataArray>\n", f);
        return;
    }
    for (size_t i = 0; i < n; i++) {
        fputs("         ", f);
        for (int k = 0; k < nc; k++) {
            if (v)
                fprintf(f, " %.17g", v[i * (size_t)nc + (size_t)k]);
            else
                fputs(" 0", f);
        }
        fputc('\n', f);
    }
    fputs("        </DataArray>\n", f);
}

/* A Float32 DataArray of element output k (sp_out: kept as floats) for n
 * elements, 9 or 3 components each; v NULL writes zeros. */
static void put_output(FILE *f, int binary, const char *name, int k, size_t n, const float *v)
{
    int nc = sp_out_nc(k), w = sp_out_width(k);
    fprintf(f, "        <DataArray type=\"Float32\" Name=\"%s\" NumberOfComponents=\"%d\" "
               "format=\"%s\">\n", name, nc, binary ? "binary" : "ascii");
    if (binary) {
        byte_src src = {v ? SRC_OUTPUT : SRC_COPY, v, k, NULL};
        put_binary_src(f, &src, n * (size_t)nc * sizeof(float));
        fputs("        </DataArray>\n", f);
        return;
    }
    for (size_t i = 0; i < n; i++) {
        double d[9] = {0};
        if (v)
            sp_out_unpack(k, &v[(size_t)w * i], d);
        fputs("         ", f);
        for (int c = 0; c < nc; c++)
            fprintf(f, " %.9g", d[c]); /* a float's 24 bits round-trip in 9 digits */
        fputc('\n', f);
    }
    fputs("        </DataArray>\n", f);
}

/* ------------------------------------------------------------------ .vtu */


static void write_cells_binary(FILE *f, const sprout_mesh *m)
{
    const size_t ne = (size_t)m->ne;
    const int npe = m->type;
    /* made cell by cell as they are written: no copy of the connectivity */
    byte_src conn = {SRC_CONN, NULL, 0, m}, offs = {SRC_OFFSET, NULL, 0, m},
             types = {SRC_TYPE, NULL, 0, m};
    fputs("        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"binary\">\n", f);
    put_binary_src(f, &conn, ne * (size_t)npe * sizeof(int64_t));
    fputs("        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"binary\">\n", f);
    put_binary_src(f, &offs, ne * sizeof(int64_t));
    fputs("        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" format=\"binary\">\n", f);
    put_binary_src(f, &types, ne);
    fputs("        </DataArray>\n      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n", f);
}

/* The elements' volumes or qualities (kind SRC_VOLUME or SRC_QUALITY), a
 * Float64 array made element by element as it is written */
static double made_value(const sprout_mesh *m, int kind, size_t e)
{
    return kind == SRC_VOLUME ? sprout_mesh_element_volume(m, (int)e)
                              : sprout_mesh_element_quality(m, (int)e);
}

static void put_made(FILE *f, int binary, const char *name, int kind, const sprout_mesh *m)
{
    size_t ne = (size_t)m->ne;
    fprintf(f, "        <DataArray type=\"Float64\" Name=\"%s\" NumberOfComponents=\"1\" "
               "format=\"%s\">\n", name, binary ? "binary" : "ascii");
    if (binary) {
        byte_src src = {kind, NULL, 0, m};
        put_binary_src(f, &src, ne * sizeof(double));
    } else {
        for (size_t e = 0; e < ne; e++)
            fprintf(f, "          %.17g\n", made_value(m, kind, e));
    }
    fputs("        </DataArray>\n", f);
}

/* the file's body (nothing here can fail: write errors surface when the
 * file is closed) */
static void write_vtu_body(FILE *f, int binary, const sprout_mesh *m)
{
    const size_t nv = (size_t)m->nv, ne = (size_t)m->ne;
    const int npe = m->type;

    fputs("<?xml version=\"1.0\"?>\n", f);
    fprintf(f, "<!-- sprout %s: t = %.17g, step %d -->\n", SPROUT_VERSION, m->t, m->step);
    fputs("<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
          "header_type=\"UInt64\">\n  <UnstructuredGrid>\n", f);
    fputs("    <FieldData>\n", f);
    fprintf(f, "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" "
               "format=\"ascii\">%.17g</DataArray>\n", m->t);
    fprintf(f, "      <DataArray type=\"Int32\" Name=\"step\" NumberOfTuples=\"1\" "
               "format=\"ascii\">%d</DataArray>\n", m->step);
    fputs("    </FieldData>\n", f);
    fprintf(f, "    <Piece NumberOfPoints=\"%zu\" NumberOfCells=\"%zu\">\n", nv, ne);

    /* point data: the fields, then the displacement rate */
    fputs("      <PointData", f);
    if (m->nfields > 0) {
        fputs(" Scalars=\"", f);
        put_escaped(f, m->fields[0].name);
        fputc('"', f);
    }
    fputs(" Vectors=\"displacement_rate\">\n", f);
    for (int i = 0; i < m->nfields; i++)
        put_doubles(f, binary, m->fields[i].name, 1, nv, m->fields[i].v);
    put_doubles(f, binary, "displacement_rate", 3, nv, m->out_u);
    fputs("      </PointData>\n", f);

    /* cell data */
    fputs(m->outputs_dropped && !m->out[SPROUT_OUT_RESULTANT_GROWTH] ? "      <CellData>\n"
                                               : "      <CellData Tensors=\"resultant_growth\">\n",
          f);
    /* before any step the outputs are zeros; after steps that kept none
     * (element_outputs = none) they are left out */
    for (int k = 0; k < SP_NOUT_EL; k++)
        if (m->out[k] || !m->outputs_dropped)
            put_output(f, binary, sp_out_name(k), k, ne, m->out[k]);
    put_made(f, binary, "volume", SRC_VOLUME, m);
    put_made(f, binary, "quality", SRC_QUALITY, m);
    fputs("      </CellData>\n", f);

    fputs("      <Points>\n", f);
    put_doubles(f, binary, "Points", 3, nv, m->x);
    fputs("      </Points>\n", f);

    fputs("      <Cells>\n", f);
    if (binary) {
        write_cells_binary(f, m);
        return;
    }
    fputs("        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n", f);
    for (size_t e = 0; e < ne; e++) {
        const int *c = m->conn + e * (size_t)npe;
        int order[6];
        cell_order(m, e, order);
        fputs("         ", f);
        for (int k = 0; k < npe; k++)
            fprintf(f, " %d", c[order[k]]);
        fputc('\n', f);
    }
    fputs("        </DataArray>\n", f);
    fputs("        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n", f);
    for (size_t e = 0; e < ne; e++)
        fprintf(f, "%s%zu%s", e % 10 == 0 ? "          " : " ", (e + 1) * (size_t)npe,
                e % 10 == 9 || e + 1 == ne ? "\n" : "");
    fputs("        </DataArray>\n", f);
    fputs("        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n", f);
    for (size_t e = 0; e < ne; e++)
        fprintf(f, "%s%d%s", e % 20 == 0 ? "          " : " ",
                npe == SPROUT_P6 ? VTK_WEDGE : VTK_TETRA,
                e % 20 == 19 || e + 1 == ne ? "\n" : "");
    fputs("        </DataArray>\n", f);
    fputs("      </Cells>\n", f);
    fputs("    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n", f);
}

static void cell_order(const sprout_mesh *m, size_t e, int order[6])
{
    const int npe = m->type;
    const int *c = m->conn + e * (size_t)npe;
    for (int k = 0; k < 6; k++)
        order[k] = k;
    if (npe == SPROUT_P6) {
        /* VTK's wedge has the normal of (0,1,2) pointing away from
         * (3,4,5); flip the triangles of a prism stored the other way. */
        const double *a = m->x + 3 * c[0], *b = m->x + 3 * c[1], *d = m->x + 3 * c[2];
        double u[3], v[3], n[3], w[3] = {0, 0, 0};
        for (int k = 0; k < 3; k++) {
            u[k] = b[k] - a[k];
            v[k] = d[k] - a[k];
            for (int j = 3; j < 6; j++)
                w[k] += m->x[3 * c[j] + k] / 3.0;
            for (int j = 0; j < 3; j++)
                w[k] -= m->x[3 * c[j] + k] / 3.0;
        }
        n[0] = u[1] * v[2] - u[2] * v[1];
        n[1] = u[2] * v[0] - u[0] * v[2];
        n[2] = u[0] * v[1] - u[1] * v[0];
        if (n[0] * w[0] + n[1] * w[1] + n[2] * w[2] > 0) {
            order[1] = 2; order[2] = 1;
            order[4] = 5; order[5] = 4;
        }
    }
}

/* The first of n*nc values that is not finite, as a tuple index, or n
 * (doubles, or the element outputs' floats). */
#define SP_FIRST_NONFINITE_BODY                                                                    \
    size_t bad = n;                                                                                \
    if (!v)                                                                                        \
        return n;                                                                                  \
    SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) reduction(min : bad) if (n >= SP_PAR_MIN)) \
    for (size_t i = 0; i < n; i++)                                                                 \
        for (int k = 0; k < nc; k++)                                                               \
            if (!isfinite(v[i * (size_t)nc + (size_t)k]) && i < bad)                               \
                bad = i;                                                                           \
    return bad;
static size_t first_nonfinite(const double *v, size_t n, int nc) { SP_FIRST_NONFINITE_BODY }
static size_t first_nonfinite_float(const float *v, size_t n, int nc) { SP_FIRST_NONFINITE_BODY }

/* Nothing non-finite is ever written: it would be a state no reader can
 * use and no step can continue from (e.g. a tissue grown past what double
 * precision holds). Names the array and the vertex or element. */
static int check_finite(sprout_ctx *ctx, const sprout_mesh *m, const char *path)
{
    const size_t nv = (size_t)m->nv, ne = (size_t)m->ne;
    struct {
        const char *name;
        const double *v;
        size_t n;
        int nc, per_vertex;
    } arrays[] = {
        {"position", m->x, nv, 3, 1},
        {"displacement_rate", m->out_u, nv, 3, 1},
    };
    if (!isfinite(m->t))
        return sp_error(ctx, SPROUT_ENAN, "%s: not written: step %d: time t = %g is not finite",
                        path, m->step, m->t);
    for (int f = 0; f < m->nfields; f++) {
        size_t i = first_nonfinite(m->fields[f].v, nv, 1);
        if (i < nv)
            return sp_error(ctx, SPROUT_ENAN,
                            "%s: not written: step %d: morphogen %s at vertex %zu is %g",
                            path, m->step, m->fields[f].name, i, m->fields[f].v[i]);
    }
    for (int k = 0; k < SP_NOUT_EL; k++) {
        size_t i = first_nonfinite_float(m->out[k], ne, sp_out_width(k));
        if (i < ne)
            return sp_error(ctx, SPROUT_ENAN,
                            "%s: not written: step %d: %s of element %zu is not finite "
                            "(growth beyond what single precision holds, 3.4e38?)",
                            path, m->step, sp_out_name(k), i);
    }
    /* the volumes and qualities, made here and again as they are written */
    for (int kind = SRC_VOLUME; kind <= SRC_QUALITY; kind++) {
        size_t bad = ne;
        SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) reduction(min : bad) if (ne >= SP_PAR_MIN))
        for (size_t e = 0; e < ne; e++)
            if (!isfinite(made_value(m, kind, e)) && e < bad)
                bad = e;
        if (bad < ne)
            return sp_error(ctx, SPROUT_ENAN,
                            "%s: not written: step %d: %s of element %zu is not finite "
                            "(coordinates or growth beyond what double precision holds?)",
                            path, m->step, kind == SRC_VOLUME ? "volume" : "quality", bad);
    }
    for (size_t a = 0; a < sizeof arrays / sizeof arrays[0]; a++) {
        size_t i = first_nonfinite(arrays[a].v, arrays[a].n, arrays[a].nc);
        if (i < arrays[a].n)
            return sp_error(ctx, SPROUT_ENAN,
                            "%s: not written: step %d: %s of %s %zu is not finite "
                            "(coordinates or growth beyond what double precision holds?)",
                            path, m->step, arrays[a].name,
                            arrays[a].per_vertex ? "vertex" : "element", i);
    }
    return SPROUT_OK;
}

int sprout_write_vtu(sprout_ctx *ctx, const sprout_mesh *m, const char *path)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, m);
    SP_CHECK_PTR(ctx, path);
    afile a;
    int rc = check_finite(ctx, m, path);
    int binary = SP_OPT(ctx, SP_OPT_OUTPUT_FORMAT) == 0;
    if (rc == SPROUT_OK && (rc = afile_open(ctx, path, &a)) == SPROUT_OK) {
        write_vtu_body(a.f, binary, m);
        rc = afile_close(&a, SPROUT_OK);
    }
    return rc;
}

/* ------------------------------------------------------------------ .pvd */

int sprout_write_pvd(sprout_ctx *ctx, const char *path, int n, const double *times,
                     const char *const *files)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, path);
    SP_CHECK(ctx, n >= 0, "n %d is negative", n);
    SP_CHECK(ctx, times || n == 0, "times is NULL (n %d)", n);
    SP_CHECK(ctx, files || n == 0, "files is NULL (n %d)", n);
    for (int i = 0; i < n; i++)
        SP_CHECK(ctx, files[i], "files[%d] is NULL", i);
    afile a;
    int rc = afile_open(ctx, path, &a);
    if (rc)
        return rc;
    FILE *f = a.f;
    fputs("<?xml version=\"1.0\"?>\n", f);
    fputs("<VTKFile type=\"Collection\" version=\"0.1\">\n  <Collection>\n", f);
    for (int i = 0; i < n; i++) {
        fprintf(f, "    <DataSet timestep=\"%.17g\" group=\"\" part=\"0\" file=\"", times[i]);
        put_escaped(f, files[i]);
        fputs("\"/>\n", f);
    }
    fputs("  </Collection>\n</VTKFile>\n", f);
    return afile_close(&a, SPROUT_OK);
}

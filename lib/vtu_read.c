/*
 * vtu_read.c: a .vtu written by sprout_write_vtu read back into a mesh:
 * points, tetrahedra or wedges (prisms), the morphogens (point data of one component), the
 * displacement rate and the per-element step outputs, time and step.
 *
 * It reads sprout's own layout (binary base64 with a UInt64 byte count, or
 * ASCII), not every VTK file: an array it does not know is an error, not
 * skipped. Element volume and quality are recomputed from the points.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "element.h"
#include "internal.h"
#include "linalg3.h"
#include "memory.h"

typedef struct rd {
    sprout_ctx *ctx;
    const char *path;
    const char *text;
} rd;

static int line_of(const rd *r, const char *p)
{
    int line = 1;
    for (const char *q = r->text; q < p; q++)
        line += *q == '\n';
    return line;
}

/* The value of attribute `name` in the tag [tag, end) into buf. */
static int attr(const char *tag, const char *end, const char *name, char *buf, size_t len)
{
    size_t n = strlen(name);
    for (const char *p = tag; p + n + 2 < end; p++)
        if (!strncmp(p, name, n) && p[n] == '=' && p[n + 1] == '"' && (p == tag || p[-1] == ' ')) {
            const char *v = p + n + 2, *q = memchr(v, '"', (size_t)(end - v));
            if (!q || (size_t)(q - v) >= len)
                return -1;
            memcpy(buf, v, (size_t)(q - v));
            buf[q - v] = 0;
            return 0;
        }
    return -1;
}

static int b64_value(int c)
{
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
}

/* base64 of [p, end) (whitespace ignored) into a new buffer */
static unsigned char *unbase64(const char *p, const char *end, size_t *n)
{
    unsigned char *out = sp_malloc((size_t)(end - p) / 4 * 3 + 3);
    if (!out)
        return NULL;
    size_t k = 0;
    unsigned v = 0;
    int bits = 0;
    for (; p < end; p++) {
        int c = (unsigned char)*p;
        if (c == '=' || c == ' ' || c == '\n' || c == '\r' || c == '\t')
            continue;
        int d = b64_value(c);
        if (d < 0) {
            free(out);
            return NULL;
        }
        v = v << 6 | (unsigned)d;
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out[k++] = (unsigned char)(v >> bits & 255);
        }
    }
    *n = k;
    return out;
}

enum { T_F64, T_I64, T_I32, T_U8, T_F32 };

/* One DataArray's values as doubles; *count receives their number. */
static int read_array(rd *r, const char *tag, const char *tagend, const char *body,
                      const char *bodyend, const char *name, double **out, size_t *count)
{
    char type[32], format[32];
    *out = NULL;
    if (attr(tag, tagend, "type", type, sizeof type) ||
        attr(tag, tagend, "format", format, sizeof format))
        return sp_error(r->ctx, SPROUT_EPARSE, "%s:%d: DataArray %s without type or format",
                        r->path, line_of(r, tag), name);
    int t = !strcmp(type, "Float64") ? T_F64 : !strcmp(type, "Int64") ? T_I64
          : !strcmp(type, "Int32") ? T_I32 : !strcmp(type, "UInt8") ? T_U8
          : !strcmp(type, "Float32") ? T_F32 : -1;
    if (t < 0)
        return sp_error(r->ctx, SPROUT_EPARSE,
                        "%s:%d: DataArray %s has type %s (expected Float64, Float32, Int64, Int32 or UInt8)",
                        r->path, line_of(r, tag), name, type);
    if (!strcmp(format, "ascii")) {
        size_t cap = 64, n = 0;
        double *v = sp_malloc(cap * sizeof *v);
        const char *p = body;
        while (v) {
            while (p < bodyend && (*p == ' ' || *p == '\n' || *p == '\r' || *p == '\t'))
                p++;
            if (p >= bodyend)
                break;
            char *e;
            double x = strtod(p, &e);
            if (e == p || e > bodyend) {
                free(v);
                return sp_error(r->ctx, SPROUT_EPARSE, "%s:%d: DataArray %s: not a number",
                                r->path, line_of(r, p), name);
            }
            p = e;
            if (n == cap) {
                double *nv = sp_realloc(v, 2 * cap * sizeof *nv);
                if (!nv)
                    break;
                v = nv;
                cap *= 2;
            }
            v[n++] = x;
        }
        if (!v || p < bodyend) {
            free(v);
            return sp_error(r->ctx, SPROUT_ENOMEM, "%s: out of memory", r->path);
        }
        *out = v;
        *count = n;
        return SPROUT_OK;
    }
    if (strcmp(format, "binary"))
        return sp_error(r->ctx, SPROUT_EPARSE,
                        "%s:%d: DataArray %s has format %s (expected binary or ascii)", r->path,
                        line_of(r, tag), name, format);
    size_t nb;
    unsigned char *raw = unbase64(body, bodyend, &nb);
    if (!raw)
        return sp_error(r->ctx, SPROUT_EPARSE, "%s:%d: DataArray %s: bad base64 (or out of memory)",
                        r->path, line_of(r, body), name);
    uint64_t hdr = 0;
    static const int SIZE[] = {8, 8, 4, 1, 4};
    if (nb >= 8)
        memcpy(&hdr, raw, 8);
    if (nb < 8 || hdr != nb - 8 || hdr % (uint64_t)SIZE[t]) {
        free(raw);
        return sp_error(r->ctx, SPROUT_EPARSE,
                        "%s:%d: DataArray %s: byte count %llu does not match its %zu bytes of data",
                        r->path, line_of(r, body), name, (unsigned long long)hdr,
                        nb >= 8 ? nb - 8 : 0);
    }
    size_t n = (size_t)hdr / (size_t)SIZE[t];
    double *v = sp_malloc((n ? n : 1) * sizeof *v);
    if (!v) {
        free(raw);
        return sp_error(r->ctx, SPROUT_ENOMEM, "%s: out of memory", r->path);
    }
    const unsigned char *d = raw + 8;
    for (size_t i = 0; i < n; i++) {
        if (t == T_F64) {
            memcpy(&v[i], d + 8 * i, 8);
        } else if (t == T_I64) {
            int64_t x;
            memcpy(&x, d + 8 * i, 8);
            v[i] = (double)x;
        } else if (t == T_F32) {
            float x;
            memcpy(&x, d + 4 * i, 4);
            v[i] = x;
        } else if (t == T_I32) {
            int32_t x;
            memcpy(&x, d + 4 * i, 4);
            v[i] = x;
        } else {
            v[i] = d[i];
        }
    }
    free(raw);
    *out = v;
    *count = n;
    return SPROUT_OK;
}

static char *slurp(sprout_ctx *ctx, const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        sp_error(ctx, SPROUT_EIO, "%s: cannot open: %s", path, strerror(errno));
        return NULL;
    }
    size_t cap = 1 << 16, n = 0;
    char *s = sp_malloc(cap);
    while (s) {
        size_t k = fread(s + n, 1, cap - n - 1, f);
        n += k;
        if (n + 1 < cap)
            break;
        char *t = sp_realloc(s, 2 * cap);
        if (!t) {
            free(s);
            s = NULL;
            break;
        }
        s = t;
        cap *= 2;
    }
    int bad = ferror(f);
    fclose(f);
    if (!s) {
        sp_error(ctx, SPROUT_ENOMEM, "%s: out of memory", path);
        return NULL;
    }
    if (bad) {
        free(s);
        sp_error(ctx, SPROUT_EIO, "%s: read failed", path);
        return NULL;
    }
    s[n] = 0;
    return s;
}

enum { VTK_TETRA = 10, VTK_WEDGE = 13 };

static const char *cell_name(int type) { return type == SPROUT_P6 ? "wedge" : "tetrahedron"; }

/* A VTK wedge's six vertices in sprout's prism order. VTK's triangle
 * (0, 1, 2) turns with its normal away from (3, 4, 5), sprout's towards
 * it (sprout_write_vtu swaps the second and third of each triangle to
 * write VTK's): swap them back when the normal points away from the top,
 * so that a file sprout wrote reads back to the same connectivity. */
static void wedge_to_prism(const double *x, int c[6])
{
    const double *a = x + 3 * c[0], *b = x + 3 * c[1], *d = x + 3 * c[2];
    double u[3], v[3], w[3] = {0, 0, 0};
    for (int k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        v[k] = d[k] - a[k];
        for (int j = 0; j < 3; j++)
            w[k] += (x[3 * c[j + 3] + k] - x[3 * c[j] + k]) / 3.0;
    }
    double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                   u[0] * v[1] - u[1] * v[0]};
    if (n[0] * w[0] + n[1] * w[1] + n[2] * w[2] < 0) {
        int t = c[1];
        c[1] = c[2];
        c[2] = t;
        t = c[4];
        c[4] = c[5];
        c[5] = t;
    }
}

enum { SEC_NONE, SEC_FIELD, SEC_POINTDATA, SEC_CELLDATA, SEC_POINTS, SEC_CELLS };


typedef struct pending {
    char name[SP_MAX_FIELD_NAME + 32];
    int sec;
    double *v;
    size_t n;
    int line;
} pending;

int sprout_read_vtu(sprout_ctx *ctx, const char *path, sprout_mesh **out)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, out);
    *out = NULL;
    SP_CHECK_PTR(ctx, path);
    char *text = slurp(ctx, path);
    if (!text)
        return ctx->errcode;
    rd r = {ctx, path, text};
    int rc = SPROUT_OK;
    pending *arr = NULL;
    int narr = 0, cap = 0;
    double *xyz = NULL;
    int *conn = NULL;
    sprout_mesh *m = NULL;
    long nv = -1, ne = -1;
    double t = 0;
    int step = 0;

    const char *piece = strstr(text, "<Piece ");
    if (!strstr(text, "<VTKFile type=\"UnstructuredGrid\"") || !piece) {
        rc = sp_error(ctx, SPROUT_EPARSE, "%s: not a VTK XML UnstructuredGrid (.vtu) file", path);
        goto done;
    }
    {
        const char *pe = strchr(piece, '>');
        char buf[32];
        if (!pe || attr(piece, pe, "NumberOfPoints", buf, sizeof buf) || (nv = atol(buf)) <= 0 ||
            attr(piece, pe, "NumberOfCells", buf, sizeof buf) || (ne = atol(buf)) <= 0 ||
            nv > INT32_MAX / 3 || ne > INT32_MAX / 9) {
            rc = sp_error(ctx, SPROUT_EPARSE, "%s:%d: Piece without positive NumberOfPoints and "
                          "NumberOfCells", path, line_of(&r, piece));
            goto done;
        }
    }
    /* the sections, in the order the writer puts them */
    static const char *const SEC_TAG[] = {NULL, "<FieldData>", "<PointData", "<CellData",
                                          "<Points>", "<Cells>"};
    const char *secpos[6] = {NULL};
    for (int s = 1; s < 6; s++)
        secpos[s] = strstr(text, SEC_TAG[s]);
    for (const char *p = strstr(text, "<DataArray"); p; p = strstr(p, "<DataArray")) {
        const char *tagend = strchr(p, '>');
        if (!tagend) {
            rc = sp_error(ctx, SPROUT_EPARSE, "%s:%d: unterminated DataArray tag", path,
                          line_of(&r, p));
            goto done;
        }
        const char *body = tagend + 1, *bodyend = strstr(body, "</DataArray>");
        if (!bodyend) {
            rc = sp_error(ctx, SPROUT_EPARSE, "%s:%d: DataArray without </DataArray>", path,
                          line_of(&r, p));
            goto done;
        }
        int sec = SEC_NONE;
        for (int s = 1; s < 6; s++)
            if (secpos[s] && secpos[s] < p && (sec == SEC_NONE || secpos[s] > secpos[sec]))
                sec = s;
        if (narr == cap) {
            cap = cap ? 2 * cap : 32;
            pending *na = sp_realloc(arr, (size_t)cap * sizeof *na);
            if (!na) {
                rc = sp_error(ctx, SPROUT_ENOMEM, "%s: out of memory", path);
                goto done;
            }
            arr = na;
        }
        pending *a = &arr[narr];
        memset(a, 0, sizeof *a);
        if (attr(p, tagend, "Name", a->name, sizeof a->name)) {
            rc = sp_error(ctx, SPROUT_EPARSE, "%s:%d: DataArray without a Name (or too long)",
                          path, line_of(&r, p));
            goto done;
        }
        a->sec = sec;
        a->line = line_of(&r, p);
        narr++;
        if ((rc = read_array(&r, p, tagend, body, bodyend, a->name, &a->v, &a->n)))
            goto done;
        p = bodyend;
    }

    /* geometry first: the mesh */
    double *offs = NULL, *types = NULL, *cv = NULL;
    size_t ncv = 0, noffs = 0, ntypes = 0;
    for (int i = 0; i < narr; i++) {
        pending *a = &arr[i];
        if (a->sec == SEC_POINTS && !strcmp(a->name, "Points")) {
            if (a->n != 3 * (size_t)nv) {
                rc = sp_error(ctx, SPROUT_EPARSE, "%s:%d: Points has %zu values, expected 3 x %ld",
                              path, a->line, a->n, nv);
                goto done;
            }
            xyz = a->v;
        } else if (a->sec == SEC_CELLS && !strcmp(a->name, "connectivity")) {
            cv = a->v;
            ncv = a->n;
        } else if (a->sec == SEC_CELLS && !strcmp(a->name, "offsets")) {
            offs = a->v;
            noffs = a->n;
        } else if (a->sec == SEC_CELLS && !strcmp(a->name, "types")) {
            types = a->v;
            ntypes = a->n;
        }
    }
    if (!xyz || !cv || !offs || !types) {
        rc = sp_error(ctx, SPROUT_EPARSE, "%s: missing Points or Cells arrays", path);
        goto done;
    }
    if (ntypes != (size_t)ne || noffs != (size_t)ne) {
        rc = sp_error(ctx, SPROUT_EPARSE, "%s: %ld cells need %ld types and offsets (found %zu, %zu)",
                      path, ne, ne, ntypes, noffs);
        goto done;
    }
    /* one element type: tetrahedra (VTK 10) or wedges (VTK 13) */
    int type = 0;
    for (long e = 0; e < ne; e++) {
        int te = types[e] == VTK_TETRA ? SPROUT_T4 : types[e] == VTK_WEDGE ? SPROUT_P6 : 0;
        if (!te) {
            rc = sp_error(ctx, SPROUT_EPARSE,
                          "%s: cell %ld is of VTK type %g (only tetrahedra, type 10, and wedges, "
                          "type 13, are read)",
                          path, e, types[e]);
            goto done;
        }
        if (type && te != type) {
            rc = sp_error(ctx, SPROUT_EPARSE,
                          "%s: cell %ld is a %s (VTK type %g) but cell 0 is a %s: a mesh of one "
                          "element type only is read",
                          path, e, cell_name(te), types[e], cell_name(type));
            goto done;
        }
        type = te;
    }
    const int npe = type;
    if (ncv != (size_t)npe * (size_t)ne) {
        rc = sp_error(ctx, SPROUT_EPARSE,
                      "%s: %ld %s need %ld connectivity entries (found %zu)", path, ne,
                      type == SPROUT_P6 ? "wedges" : "tetrahedra", (long)npe * ne, ncv);
        goto done;
    }
    if (!(conn = sp_malloc((size_t)npe * (size_t)ne * sizeof *conn))) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "%s: out of memory", path);
        goto done;
    }
    for (long e = 0; e < ne; e++) {
        if (offs[e] != (double)npe * (double)(e + 1)) {
            rc = sp_error(ctx, SPROUT_EPARSE, "%s: cell %ld (a %s) has offset %g, expected %ld",
                          path, e, cell_name(type), offs[e], (long)npe * (e + 1));
            goto done;
        }
        for (int k = 0; k < npe; k++) {
            double c = cv[npe * e + k];
            if (!(c >= 0 && c < (double)nv) || c != floor(c)) {
                rc = sp_error(ctx, SPROUT_EPARSE, "%s: cell %ld: vertex %g out of range 0..%ld",
                              path, e, c, nv - 1);
                goto done;
            }
            conn[npe * e + k] = (int)c;
        }
        if (type == SPROUT_P6)
            wedge_to_prism(xyz, &conn[6 * e]);
    }
    if ((rc = sprout_mesh_from_arrays(ctx, type, (int)nv, xyz, (int)ne, conn, &m)))
        goto done;

    for (int i = 0; i < narr; i++) {
        pending *a = &arr[i];
        if (a->sec == SEC_FIELD) {
            if (a->n != 1) {
                rc = sp_error(ctx, SPROUT_EPARSE, "%s:%d: FieldData %s should hold one value",
                              path, a->line, a->name);
                goto done;
            }
            if (!strcmp(a->name, "TimeValue"))
                t = a->v[0];
            else if (!strcmp(a->name, "step"))
                step = (int)a->v[0];
            continue;
        }
        if (a->sec == SEC_POINTDATA) {
            if (!strcmp(a->name, "displacement_rate")) {
                if (a->n != 3 * (size_t)nv) {
                    rc = sp_error(ctx, SPROUT_EPARSE, "%s:%d: displacement_rate has %zu values, "
                                  "expected 3 x %ld", path, a->line, a->n, nv);
                    goto done;
                }
                m->out_u = a->v;
                a->v = NULL;
                continue;
            }
            if (a->n != (size_t)nv) {
                rc = sp_error(ctx, SPROUT_EPARSE,
                              "%s:%d: point array %s has %zu values, expected %ld (one per vertex)",
                              path, a->line, a->name, a->n, nv);
                goto done;
            }
            int f;
            if ((rc = sprout_field_add(ctx, m, a->name, &f)))
                goto done;
            int nonzero = 0;
            for (long k = 0; k < nv; k++)
                nonzero |= a->v[k] != 0;
            /* a field the model never set reads back as zeros; setting it
             * here would change KPAR2's "never set" rule for further steps */
            double *dst = nonzero ? sprout_field_write(m, f) : m->fields[f].v;
            memcpy(dst, a->v, (size_t)nv * sizeof *dst);
            continue;
        }
        if (a->sec == SEC_CELLDATA) {
            if (!strcmp(a->name, "volume") || !strcmp(a->name, "quality"))
                continue; /* recomputed from the points */
            /* an element output (sp_out index k), or k == SP_NOUT_EL the
             * residual strain */
            int k = 0;
            while (k < SP_NOUT_EL && strcmp(a->name, sp_out_name(k)))
                k++;
            if (k == SP_NOUT_EL && strcmp(a->name, "residual_strain")) {
                rc = sp_error(ctx, SPROUT_EPARSE, "%s:%d: unknown cell array %s", path, a->line,
                              a->name);
                goto done;
            }
            int nck = k == SP_NOUT_EL ? 9 * sp_element_nqp(m->type) : sp_out_nc(k);
            if (a->n != (size_t)nck * (size_t)ne) {
                rc = sp_error(ctx, SPROUT_EPARSE, "%s:%d: %s has %zu values, expected %d x %ld",
                              path, a->line, a->name, a->n, nck, ne);
                goto done;
            }
            if (k == SP_NOUT_EL) { /* 9 per quadrature point, kept by 6 */
                for (size_t p = 0; p < a->n / 9; p++)
                    sp_sym6_pack(&a->v[9 * p], &m->resid[SP_RESID_N * p]);
                continue;
            }
            /* into the kept form (floats; a tensor by 6 numbers) */
            size_t w = (size_t)sp_out_width(k);
            float *kept = sp_malloc(w * (size_t)ne * sizeof *kept + 1);
            if (!kept) {
                rc = sp_error(ctx, SPROUT_ENOMEM, "%s: out of memory", path);
                goto done;
            }
            size_t bad = (size_t)ne;
            for (size_t e = 0; e < (size_t)ne; e++) {
                sp_out_pack(k, &a->v[(size_t)nck * e], &kept[w * e]);
                for (size_t c = 0; c < w && bad == (size_t)ne; c++)
                    if (!isfinite(kept[w * e + c]))
                        bad = e;
            }
            if (bad < (size_t)ne) {
                free(kept);
                rc = sp_error(ctx, SPROUT_EPARSE,
                              "%s:%d: %s of element %zu is not finite in single precision",
                              path, a->line, a->name, bad);
                goto done;
            }
            free(m->out[k]);
            m->out[k] = kept;
            continue;
        }
        if (a->sec == SEC_POINTS || a->sec == SEC_CELLS)
            continue;
        rc = sp_error(ctx, SPROUT_EPARSE, "%s:%d: DataArray %s outside the known sections", path,
                      a->line, a->name);
        goto done;
    }
    m->t = t;
    m->step = step;
    /* a stage written after steps that kept no per-element outputs */
    m->outputs_dropped = !m->out[0] && m->out_u;
    *out = m;
    m = NULL;
done:
    sprout_mesh_destroy(&m);
    for (int i = 0; i < narr; i++)
        free(arr[i].v);
    free(arr);
    free(conn);
    free(text);
    return rc;
}

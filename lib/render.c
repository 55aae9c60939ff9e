/*
 * render.c: a picture of the mesh: the boundary surface (and the faces a
 * section plane cuts through the elements) projected orthographically,
 * z-buffered, Lambert-shaded, coloured by a point or cell field through a
 * viridis-like map, with a colour bar, the range, the field name and the
 * time; written as a PNG through libpng. Tetrahedra and prisms: a prism's
 * boundary faces are its top and bottom triangles and side
 * quadrilaterals, and a plane cuts it in a polygon of up to five sides.
 *
 * Determinism: everything runs serially in a fixed order (faces sorted by
 * their vertices, pixels row by row), z ties go to the face drawn first,
 * and the PNG has fixed zlib settings and no time chunk, so the same mesh
 * and options give the same bytes for any thread count.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <png.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "element.h"
#include "internal.h"
#include "linalg3.h"
#include "memory.h"

/* supersampling: the scene is drawn at SS x SS samples per pixel and
 * box-filtered, which smooths the silhouettes */
enum { SS = 2 };

/* ------------------------------------------------------------ colour map */

/* Anchor colours of viridis (van der Walt and Smith's matplotlib map,
 * public domain) at t = 0, 1/9, ..., 1, interpolated linearly in sRGB:
 * luminance rises monotonically, so a picture reads the same in grey. */
static const unsigned char VIRIDIS[10][3] = {
    {0x44, 0x01, 0x54}, {0x48, 0x28, 0x78}, {0x3e, 0x4a, 0x89}, {0x31, 0x68, 0x8e},
    {0x26, 0x82, 0x8e}, {0x1f, 0x9e, 0x89}, {0x35, 0xb7, 0x79}, {0x6d, 0xcd, 0x59},
    {0xb4, 0xde, 0x2c}, {0xfd, 0xe7, 0x25}};

static void colormap(double t, double c[3])
{
    if (!(t > 0))
        t = 0;
    if (t > 1)
        t = 1;
    double s = t * 9;
    int i = (int)s;
    if (i > 8)
        i = 8;
    double f = s - i;
    for (int k = 0; k < 3; k++)
        c[k] = ((1 - f) * VIRIDIS[i][k] + f * VIRIDIS[i + 1][k]) / 255.0;
}

/* ------------------------------------------------------------------ font */

/* A 5x7 bitmap font for ASCII 32..126: seven rows per glyph, bit 4 the
 * leftmost column. */
static const unsigned char FONT[95][7] = {
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}, /* space */
    {0x04, 0x04, 0x04, 0x04, 0x04, 0x00, 0x04}, /* ! */
    {0x0A, 0x0A, 0x00, 0x00, 0x00, 0x00, 0x00}, /* " */
    {0x0A, 0x0A, 0x1F, 0x0A, 0x1F, 0x0A, 0x0A}, /* # */
    {0x04, 0x0F, 0x14, 0x0E, 0x05, 0x1E, 0x04}, /* $ */
    {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}, /* % */
    {0x0C, 0x12, 0x14, 0x08, 0x15, 0x12, 0x0D}, /* & */
    {0x04, 0x04, 0x08, 0x00, 0x00, 0x00, 0x00}, /* ' */
    {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}, /* ( */
    {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}, /* ) */
    {0x00, 0x04, 0x15, 0x0E, 0x15, 0x04, 0x00}, /* * */
    {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00}, /* + */
    {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08}, /* , */
    {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}, /* - */
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}, /* . */
    {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00}, /* / */
    {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}, /* 0 */
    {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}, /* 1 */
    {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}, /* 2 */
    {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}, /* 3 */
    {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}, /* 4 */
    {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}, /* 5 */
    {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}, /* 6 */
    {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}, /* 7 */
    {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}, /* 8 */
    {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}, /* 9 */
    {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}, /* : */
    {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x04, 0x08}, /* ; */
    {0x02, 0x04, 0x08, 0x10, 0x08, 0x04, 0x02}, /* < */
    {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}, /* = */
    {0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08}, /* > */
    {0x0E, 0x11, 0x01, 0x02, 0x04, 0x00, 0x04}, /* ? */
    {0x0E, 0x11, 0x01, 0x0D, 0x15, 0x15, 0x0E}, /* @ */
    {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}, /* A */
    {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}, /* B */
    {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}, /* C */
    {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}, /* D */
    {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}, /* E */
    {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}, /* F */
    {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}, /* G */
    {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}, /* H */
    {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}, /* I */
    {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}, /* J */
    {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}, /* K */
    {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}, /* L */
    {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}, /* M */
    {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}, /* N */
    {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}, /* O */
    {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}, /* P */
    {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}, /* Q */
    {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}, /* R */
    {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}, /* S */
    {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}, /* T */
    {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}, /* U */
    {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}, /* V */
    {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}, /* W */
    {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}, /* X */
    {0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04}, /* Y */
    {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}, /* Z */
    {0x0E, 0x08, 0x08, 0x08, 0x08, 0x08, 0x0E}, /* [ */
    {0x00, 0x10, 0x08, 0x04, 0x02, 0x01, 0x00}, /* backslash */
    {0x0E, 0x02, 0x02, 0x02, 0x02, 0x02, 0x0E}, /* ] */
    {0x04, 0x0A, 0x11, 0x00, 0x00, 0x00, 0x00}, /* ^ */
    {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F}, /* _ */
    {0x08, 0x04, 0x02, 0x00, 0x00, 0x00, 0x00}, /* ` */
    {0x00, 0x00, 0x0E, 0x01, 0x0F, 0x11, 0x0F}, /* a */
    {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x1E}, /* b */
    {0x00, 0x00, 0x0E, 0x10, 0x10, 0x11, 0x0E}, /* c */
    {0x01, 0x01, 0x0D, 0x13, 0x11, 0x11, 0x0F}, /* d */
    {0x00, 0x00, 0x0E, 0x11, 0x1F, 0x10, 0x0E}, /* e */
    {0x06, 0x09, 0x08, 0x1C, 0x08, 0x08, 0x08}, /* f */
    {0x00, 0x00, 0x0F, 0x11, 0x0F, 0x01, 0x0E}, /* g */
    {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x11}, /* h */
    {0x04, 0x00, 0x0C, 0x04, 0x04, 0x04, 0x0E}, /* i */
    {0x02, 0x00, 0x06, 0x02, 0x02, 0x12, 0x0C}, /* j */
    {0x10, 0x10, 0x12, 0x14, 0x18, 0x14, 0x12}, /* k */
    {0x0C, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}, /* l */
    {0x00, 0x00, 0x1A, 0x15, 0x15, 0x11, 0x11}, /* m */
    {0x00, 0x00, 0x16, 0x19, 0x11, 0x11, 0x11}, /* n */
    {0x00, 0x00, 0x0E, 0x11, 0x11, 0x11, 0x0E}, /* o */
    {0x00, 0x00, 0x1E, 0x11, 0x1E, 0x10, 0x10}, /* p */
    {0x00, 0x00, 0x0D, 0x13, 0x0F, 0x01, 0x01}, /* q */
    {0x00, 0x00, 0x16, 0x19, 0x10, 0x10, 0x10}, /* r */
    {0x00, 0x00, 0x0E, 0x10, 0x0E, 0x01, 0x1E}, /* s */
    {0x08, 0x08, 0x1C, 0x08, 0x08, 0x09, 0x06}, /* t */
    {0x00, 0x00, 0x11, 0x11, 0x11, 0x13, 0x0D}, /* u */
    {0x00, 0x00, 0x11, 0x11, 0x11, 0x0A, 0x04}, /* v */
    {0x00, 0x00, 0x11, 0x11, 0x15, 0x15, 0x0A}, /* w */
    {0x00, 0x00, 0x11, 0x0A, 0x04, 0x0A, 0x11}, /* x */
    {0x00, 0x00, 0x11, 0x11, 0x0F, 0x01, 0x0E}, /* y */
    {0x00, 0x00, 0x1F, 0x02, 0x04, 0x08, 0x1F}, /* z */
    {0x02, 0x04, 0x04, 0x08, 0x04, 0x04, 0x02}, /* { */
    {0x04, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}, /* | */
    {0x08, 0x04, 0x04, 0x02, 0x04, 0x04, 0x08}, /* } */
    {0x00, 0x00, 0x08, 0x15, 0x02, 0x00, 0x00}, /* ~ */
};

typedef struct image {
    int w, h;
    unsigned char *rgb;
} image;

static void put_pixel(image *im, int x, int y, const unsigned char c[3])
{
    if (x < 0 || y < 0 || x >= im->w || y >= im->h)
        return;
    memcpy(im->rgb + 3 * ((size_t)y * im->w + x), c, 3);
}

static void fill_rect(image *im, int x0, int y0, int x1, int y1, const unsigned char c[3])
{
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++)
            put_pixel(im, x, y, c);
}

/* Text with its top-left corner at (x, y), glyphs scaled by sc; characters
 * outside ASCII 32..126 are drawn as '?'. Returns the width drawn. */
static int draw_text(image *im, int x, int y, int sc, const char *s, const unsigned char c[3])
{
    int x0 = x;
    for (; *s; s++) {
        int ch = (unsigned char)*s;
        if (ch < 32 || ch > 126)
            ch = '?';
        const unsigned char *g = FONT[ch - 32];
        for (int r = 0; r < 7; r++)
            for (int k = 0; k < 5; k++)
                if (g[r] >> (4 - k) & 1)
                    fill_rect(im, x + k * sc, y + r * sc, x + (k + 1) * sc, y + (r + 1) * sc, c);
        x += 6 * sc;
    }
    return x - x0;
}

static int text_width(int sc, const char *s) { return (int)strlen(s) * 6 * sc; }

/* ------------------------------------------------------------- the field */

typedef struct field_src {
    const char *name;
    int on_cells, nc;
    const double *v; /* n * nc values; NULL: zeros (an output before any step) */
    const float *kept; /* or an element output as kept (sp_out index `out`) */
    int out;
    int resid;       /* or the residual strain: the mean over an element's points */
    int index;       /* morphogen index, or -1 */
} field_src;

static const char *CELL_NAMES[] = {"specified_growth", "resultant_growth", "residual_strain_rate",
                                   "residual_strain",  "vorticity",        "polarity",
                                   "polarity2",        "volume",           "quality"};

static int find_field(sprout_ctx *ctx, const sprout_mesh *m, const char *name, field_src *fs)
{
    memset(fs, 0, sizeof *fs);
    fs->name = name;
    fs->index = -1;
    int f = sprout_field_find(m, name);
    if (f >= 0) {
        fs->nc = 1;
        fs->v = m->fields[f].v;
        fs->index = f;
        return SPROUT_OK;
    }
    if (!strcmp(name, "displacement_rate")) {
        fs->nc = 3;
        fs->v = m->out_u;
        return SPROUT_OK;
    }
    /* CELL_NAMES[k]: element output OUT[k] (as kept), or resid, volume, quality */
    const int OUT[] = {SPROUT_OUT_SPECIFIED_GROWTH, SPROUT_OUT_RESULTANT_GROWTH,
                       SPROUT_OUT_RESIDUAL_RATE,    -1,
                       SPROUT_OUT_VORTICITY,        SPROUT_OUT_POLARITY,
                       SPROUT_OUT_POLARITY2,        -1,
                       -1};
    const int nc[] = {9, 9, 9, 9, 3, 3, 3, 1, 1};
    for (int k = 0; k < (int)(sizeof CELL_NAMES / sizeof *CELL_NAMES); k++)
        if (!strcmp(name, CELL_NAMES[k])) {
            if (OUT[k] >= 0 && !m->out[OUT[k]] && m->outputs_dropped)
                return sp_error(ctx, SPROUT_EINVAL,
                                "render: field '%s' was not kept: the last step ran with option "
                                "element_outputs = none", name);
            fs->on_cells = 1;
            fs->nc = nc[k];
            fs->v = NULL;
            fs->resid = k == 3;
            fs->kept = OUT[k] >= 0 ? m->out[OUT[k]] : NULL;
            fs->out = OUT[k];
            fs->index = k >= 7 ? -2 - (k - 7) : -1; /* -2 volume, -3 quality */
            return SPROUT_OK;
        }
    char names[768] = "";
    size_t len = 0;
    for (int i = 0; i < m->nfields && len + SP_MAX_FIELD_NAME + 2 < sizeof names; i++)
        len += (size_t)snprintf(names + len, sizeof names - len, "%s, ", m->fields[i].name);
    return sp_error(ctx, SPROUT_EINVAL,
                    "render: unknown field '%s' (morphogens: %sdisplacement_rate; per element: "
                    "specified_growth, resultant_growth, residual_strain_rate, residual_strain, "
                    "vorticity, polarity, polarity2, volume, quality)",
                    name, names);
}

/* element e's residual strain, the mean over its quadrature points */
static void resid_mean(const sprout_mesh *m, int e, double d[9])
{
    int nq = sp_element_nqp(m->type);
    double R[9];
    memset(d, 0, 9 * sizeof *d);
    for (int q = 0; q < nq; q++) {
        sp_sym6_unpack(&m->resid[SP_RESID_N * ((size_t)nq * e + q)], R);
        for (int k = 0; k < 9; k++)
            d[k] += R[k] / nq;
    }
}

static const char *const VEC_COMP[] = {"x", "y", "z"};
static const char *const TEN_COMP[] = {"xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz"};

/* One number per vertex (point field) or element (cell field) into out,
 * and the label that names it. */
static int reduce_field(sprout_ctx *ctx, const sprout_mesh *m, const field_src *fs,
                        const sprout_render_opts *o, double *out, char *label, size_t lablen)
{
    int n = fs->on_cells ? m->ne : m->nv, nc = fs->nc, red = o->reduce;
    if (red == SPROUT_REDUCE_DEFAULT)
        red = nc == 1 ? SPROUT_REDUCE_COMPONENT : nc == 3 ? SPROUT_REDUCE_MAGNITUDE
                                                          : SPROUT_REDUCE_TRACE;
    int comp = o->reduce == SPROUT_REDUCE_DEFAULT ? 0 : o->component;
    switch (red) {
    case SPROUT_REDUCE_COMPONENT:
        if (comp < 0 || comp >= nc)
            return sp_error(ctx, SPROUT_EINVAL,
                            "render: component %d of field '%s' out of range 0..%d", comp,
                            fs->name, nc - 1);
        if (nc == 1)
            snprintf(label, lablen, "%s", fs->name);
        else
            snprintf(label, lablen, "%s %s", fs->name, nc == 3 ? VEC_COMP[comp] : TEN_COMP[comp]);
        break;
    case SPROUT_REDUCE_MAGNITUDE:
        snprintf(label, lablen, nc == 1 ? "|%s|" : "%s magnitude", fs->name);
        break;
    case SPROUT_REDUCE_TRACE:
        if (nc != 9)
            return sp_error(ctx, SPROUT_EINVAL,
                            "render: the trace needs a tensor; field '%s' has %d component%s",
                            fs->name, nc, nc == 1 ? "" : "s");
        snprintf(label, lablen, "%s trace", fs->name);
        break;
    default:
        return sp_error(ctx, SPROUT_EINVAL, "render: reduce %d out of range 0..3", o->reduce);
    }
    for (int i = 0; i < n; i++) {
        double v = 0;
        if (fs->index == -2)
            v = sprout_mesh_element_volume(m, i);
        else if (fs->index == -3)
            v = sprout_mesh_element_quality(m, i);
        else if (fs->v || fs->kept || fs->resid) {
            double d[9];
            const double *p = fs->kept || fs->resid ? d : fs->v + (size_t)i * nc;
            if (fs->kept)
                sp_out_unpack(fs->out, fs->kept + (size_t)sp_out_width(fs->out) * i, d);
            if (fs->resid)
                resid_mean(m, i, d);
            if (red == SPROUT_REDUCE_COMPONENT)
                v = p[comp];
            else if (red == SPROUT_REDUCE_TRACE)
                v = p[0] + p[4] + p[8];
            else {
                for (int k = 0; k < nc; k++)
                    v += p[k] * p[k];
                v = sqrt(v);
            }
        }
        if (!isfinite(v))
            return sp_error(ctx, SPROUT_ENAN, "render: field '%s' is %g at %s %d", fs->name, v,
                            fs->on_cells ? "element" : "vertex", i);
        out[i] = v;
    }
    return SPROUT_OK;
}

/* ------------------------------------------------------------- the scene */

typedef struct camera {
    double d[3], r[3], u[3]; /* towards the eye, picture right, picture up */
    double scale, cx, cy;    /* world (along r, u) -> sample coordinates */
    double light[3];
} camera;

static double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void cross3(const double *a, const double *b, double *c)
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

static double normalize3(double *a)
{
    double n = sqrt(dot3(a, a));
    if (n > 0)
        for (int k = 0; k < 3; k++)
            a[k] /= n;
    return n;
}

static int setup_camera(sprout_ctx *ctx, const sprout_render_opts *o, camera *cam)
{
    double d[3], up[3];
    switch (o->view) {
    case SPROUT_VIEW_ISO: d[0] = d[1] = d[2] = 1; up[0] = up[1] = 0; up[2] = 1; break;
    case SPROUT_VIEW_X: d[0] = 1; d[1] = d[2] = 0; up[0] = up[1] = 0; up[2] = 1; break;
    case SPROUT_VIEW_Y: d[1] = 1; d[0] = d[2] = 0; up[0] = up[1] = 0; up[2] = 1; break;
    case SPROUT_VIEW_Z: d[2] = 1; d[0] = d[1] = 0; up[0] = up[2] = 0; up[1] = 1; break;
    case SPROUT_VIEW_CUSTOM:
        memcpy(d, o->view_dir, sizeof d);
        memcpy(up, o->up, sizeof up);
        break;
    default:
        return sp_error(ctx, SPROUT_EINVAL, "render: view %d out of range 0..4", o->view);
    }
    if (!(normalize3(d) > 0) || !isfinite(d[0] + d[1] + d[2]))
        return sp_error(ctx, SPROUT_EINVAL, "render: the view direction is zero or not finite");
    cross3(up, d, cam->r);
    if (!(normalize3(cam->r) > 1e-9 * sqrt(dot3(up, up))) || !isfinite(cam->r[0]))
        return sp_error(ctx, SPROUT_EINVAL,
                        "render: the up vector (%g, %g, %g) is zero or along the view direction",
                        up[0], up[1], up[2]);
    memcpy(cam->d, d, sizeof d);
    cross3(d, cam->r, cam->u);
    /* light from over the viewer's left shoulder */
    for (int k = 0; k < 3; k++)
        cam->light[k] = d[k] + 0.45 * cam->u[k] - 0.35 * cam->r[k];
    normalize3(cam->light);
    return SPROUT_OK;
}

/* A vertex of a polygon to draw: position, value, normal. */
typedef struct pvert {
    double x[3], val, n[3];
} pvert;

typedef struct raster {
    int w, h;         /* samples */
    float *z;         /* depth along d, -inf where empty */
    float *val;       /* value per sample */
    float *shade;     /* light per sample */
} raster;

static void project(const camera *c, const double *x, double *sx, double *sy, double *sz)
{
    *sx = c->cx + c->scale * dot3(x, c->r);
    *sy = c->cy - c->scale * dot3(x, c->u);
    *sz = dot3(x, c->d);
}

static double light_of(const camera *c, const double *n)
{
    return 0.22 + 0.78 * fabs(dot3(n, c->light));
}

static void raster_tri(raster *R, const camera *c, const pvert *a, const pvert *b, const pvert *d)
{
    const pvert *v[3] = {a, b, d};
    double X[3], Y[3], Z[3], L[3];
    for (int k = 0; k < 3; k++) {
        project(c, v[k]->x, &X[k], &Y[k], &Z[k]);
        L[k] = light_of(c, v[k]->n);
    }
    double area = (X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0]);
    if (area == 0 || !isfinite(area))
        return;
    double xmin = fmin(X[0], fmin(X[1], X[2])), xmax = fmax(X[0], fmax(X[1], X[2]));
    double ymin = fmin(Y[0], fmin(Y[1], Y[2])), ymax = fmax(Y[0], fmax(Y[1], Y[2]));
    int i0 = (int)floor(xmin - 0.5), i1 = (int)ceil(xmax - 0.5);
    int j0 = (int)floor(ymin - 0.5), j1 = (int)ceil(ymax - 0.5);
    if (i0 < 0) i0 = 0;
    if (j0 < 0) j0 = 0;
    if (i1 > R->w - 1) i1 = R->w - 1;
    if (j1 > R->h - 1) j1 = R->h - 1;
    /* barycentric weights as affine functions of the sample position:
     * w_k = A[k] px + B[k] py + C[k] */
    double A[3], B[3], C[3];
    for (int k = 0; k < 3; k++) {
        int a = (k + 1) % 3, b = (k + 2) % 3;
        A[k] = (Y[a] - Y[b]) / area;
        B[k] = (X[b] - X[a]) / area;
        C[k] = (X[a] * Y[b] - X[b] * Y[a]) / area;
    }
    for (int j = j0; j <= j1; j++) {
        double py = j + 0.5;
        /* the row's span where all three weights are >= 0 (one sample of
         * slack each side; the test below decides) */
        double lo = i0, hi = i1;
        for (int k = 0; k < 3; k++) {
            double c = B[k] * py + C[k];
            if (A[k] > 0)
                lo = fmax(lo, floor(-c / A[k] - 0.5) - 1);
            else if (A[k] < 0)
                hi = fmin(hi, ceil(-c / A[k] - 0.5) + 1);
            else if (c < 0)
                hi = lo - 1;
        }
        if (!(lo <= hi)) /* also: an edge seen edge-on sends a bound to inf */
            continue;
        for (int i = (int)lo; i <= (int)hi; i++) {
            double px = i + 0.5;
            double w0 = A[0] * px + B[0] * py + C[0];
            double w1 = A[1] * px + B[1] * py + C[1];
            double w2 = A[2] * px + B[2] * py + C[2];
            if (w0 < 0 || w1 < 0 || w2 < 0)
                continue;
            float z = (float)(w0 * Z[0] + w1 * Z[1] + w2 * Z[2]);
            size_t p = (size_t)j * R->w + i;
            if (z <= R->z[p])
                continue;
            R->z[p] = z;
            R->val[p] = (float)(w0 * v[0]->val + w1 * v[1]->val + w2 * v[2]->val);
            R->shade[p] = (float)(w0 * L[0] + w1 * L[1] + w2 * L[2]);
        }
    }
}

/* Clip the polygon to the kept half-space s(x) = n.(x - o) <= 0 (all kept
 * without a section) and draw it as a fan of triangles. */
static void draw_poly(raster *R, const camera *c, const sprout_render_opts *o, const pvert *p,
                      int np)
{
    pvert q[16];
    int nq = 0;
    if (o->section) {
        double s[8];
        for (int k = 0; k < np; k++) {
            double dx[3] = {p[k].x[0] - o->section_origin[0], p[k].x[1] - o->section_origin[1],
                            p[k].x[2] - o->section_origin[2]};
            s[k] = dot3(o->section_normal, dx);
        }
        for (int k = 0; k < np; k++) {
            int l = (k + 1) % np;
            if (s[k] <= 0)
                q[nq++] = p[k];
            if ((s[k] <= 0) != (s[l] <= 0)) {
                double t = s[k] / (s[k] - s[l]);
                pvert *r = &q[nq++];
                for (int m = 0; m < 3; m++) {
                    r->x[m] = p[k].x[m] + t * (p[l].x[m] - p[k].x[m]);
                    r->n[m] = p[k].n[m] + t * (p[l].n[m] - p[k].n[m]);
                }
                r->val = p[k].val + t * (p[l].val - p[k].val);
            }
        }
    } else {
        memcpy(q, p, (size_t)np * sizeof *p);
        nq = np;
    }
    for (int k = 1; k + 1 < nq; k++)
        raster_tri(R, c, &q[0], &q[k], &q[k + 1]);
}

typedef struct bface {
    int v[3]; /* sorted */
    int e, k;
} bface;

static int cmp_bface(const void *pa, const void *pb)
{
    const bface *a = pa, *b = pb;
    for (int i = 0; i < 3; i++)
        if (a->v[i] != b->v[i])
            return a->v[i] < b->v[i] ? -1 : 1;
    return 0;
}

static const int TET_FACE[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

/* The boundary faces of the tetrahedra, with the element each belongs to,
 * sorted by their vertices. Returns the count or -1 out of memory. */
static int boundary_faces(const sprout_mesh *m, bface **out)
{
    size_t nf = (size_t)4 * m->ne;
    bface *f = sp_malloc(nf * sizeof *f);
    if (!f)
        return -1;
    for (int e = 0; e < m->ne; e++)
        for (int k = 0; k < 4; k++) {
            bface *b = &f[4 * (size_t)e + k];
            int v[3];
            for (int j = 0; j < 3; j++)
                v[j] = m->conn[4 * (size_t)e + TET_FACE[k][j]];
            for (int a = 0; a < 3; a++) /* sort three */
                for (int j = 0; j + 1 < 3 - a; j++)
                    if (v[j] > v[j + 1]) {
                        int t = v[j];
                        v[j] = v[j + 1];
                        v[j + 1] = t;
                    }
            memcpy(b->v, v, sizeof v);
            b->e = e;
            b->k = k;
        }
    qsort(f, nf, sizeof *f, cmp_bface);
    int n = 0;
    for (size_t i = 0; i < nf;) {
        size_t j = i + 1;
        while (j < nf && cmp_bface(&f[i], &f[j]) == 0)
            j++;
        if (j - i == 1)
            f[n++] = f[i];
        i = j;
    }
    *out = f;
    return n;
}

/* ------------------------------------------------------------ the picture */

void sprout_render_opts_init(sprout_render_opts *o)
{
    if (!o)
        return;
    memset(o, 0, sizeof *o);
    o->size = sizeof *o;
    o->width = 800;
    o->height = 600;
    o->view = SPROUT_VIEW_ISO;
    o->view_dir[0] = o->view_dir[1] = o->view_dir[2] = 1;
    o->up[2] = 1;
    o->section_normal[0] = 1;
    o->labels = 1;
}

static void fmt_num(char *buf, size_t n, double v)
{
    if (v == 0)
        v = 0; /* no "-0" */
    snprintf(buf, n, "%.4g", v);
}

typedef struct layout {
    int sc;                    /* font scale */
    int px0, py0, px1, py1;    /* the plot area, pixels */
    int bx0, by0, bx1, by1;    /* the colour bar */
} layout;

static void make_layout(const sprout_render_opts *o, int has_field, layout *L)
{
    int w = o->width, h = o->height;
    memset(L, 0, sizeof *L);
    L->sc = h >= 900 ? 3 : h >= 400 ? 2 : 1;
    int line = 9 * L->sc, pad = 4 * L->sc;
    L->px0 = 0;
    L->py0 = o->labels ? 2 * line + pad : 0;
    L->px1 = w;
    L->py1 = h;
    if (o->labels && has_field) {
        int bw = 6 * L->sc + w / 60, lw = 10 * 6 * L->sc;
        L->bx1 = w - lw / 2 - bw / 2 - pad;
        if (L->bx1 > w - pad - bw)
            L->bx1 = w - pad - bw;
        L->bx0 = L->bx1 - bw;
        L->by0 = L->py0 + line + pad;
        L->by1 = h - line - 2 * pad;
        L->px1 = L->bx0 - lw / 2 - pad;
        if (L->px1 < w / 2)
            L->px1 = w / 2;
    }
}

static int check_opts(sprout_ctx *ctx, const sprout_mesh *m, const sprout_render_opts *o)
{
    if (!m || !o)
        return sp_error(ctx, SPROUT_EINVAL, "render: NULL argument");
    if (o->size != sizeof *o)
        return sp_error(ctx, SPROUT_EINVAL,
                        "render: options of size %zu, this library's are %zu (call "
                        "sprout_render_opts_init)",
                        o->size, sizeof *o);
    if (m->type != SPROUT_T4 && m->type != SPROUT_P6)
        return sp_error(ctx, SPROUT_EINVAL, "render: element type %d cannot be drawn", m->type);
    if (o->width < 16 || o->width > 8192 || o->height < 16 || o->height > 8192)
        return sp_error(ctx, SPROUT_EINVAL, "render: size %d x %d out of range 16..8192",
                        o->width, o->height);
    if (o->section) {
        double nn = dot3(o->section_normal, o->section_normal);
        if (!(nn > 0) || !isfinite(nn) ||
            !isfinite(o->section_origin[0] + o->section_origin[1] + o->section_origin[2]))
            return sp_error(ctx, SPROUT_EINVAL,
                            "render: the section needs a finite origin and a non-zero normal");
    }
    if (o->has_range && !(o->range[0] < o->range[1] && isfinite(o->range[0]) &&
                          isfinite(o->range[1])))
        return sp_error(ctx, SPROUT_EINVAL, "render: range [%g, %g] must be finite with min < max",
                        o->range[0], o->range[1]);
    if (o->has_bounds)
        for (int k = 0; k < 3; k++)
            if (!(o->bounds[2 * k] <= o->bounds[2 * k + 1]) || !isfinite(o->bounds[2 * k]) ||
                !isfinite(o->bounds[2 * k + 1]))
                return sp_error(ctx, SPROUT_EINVAL,
                                "render: bounds along axis %d [%g, %g] must be finite with min <= max",
                                k, o->bounds[2 * k], o->bounds[2 * k + 1]);
    return SPROUT_OK;
}

/* Frame the mesh's vertices (or the bounds' corners) into the plot area. */
static void frame(const sprout_mesh *m, const sprout_render_opts *o, const layout *L, camera *c)
{
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    int n = o->has_bounds ? 8 : m->nv;
    for (int i = 0; i < n; i++) {
        double x[3];
        if (o->has_bounds)
            for (int k = 0; k < 3; k++)
                x[k] = o->bounds[2 * k + (i >> k & 1)];
        else
            memcpy(x, m->x + 3 * (size_t)i, sizeof x);
        double a = dot3(x, c->r), b = dot3(x, c->u);
        lo[0] = fmin(lo[0], a);
        hi[0] = fmax(hi[0], a);
        lo[1] = fmin(lo[1], b);
        hi[1] = fmax(hi[1], b);
    }
    double pw = SS * (L->px1 - L->px0), ph = SS * (L->py1 - L->py0);
    double ex = hi[0] - lo[0], ey = hi[1] - lo[1];
    double s = 0.9 * fmin(ex > 0 ? pw / ex : INFINITY, ey > 0 ? ph / ey : INFINITY);
    if (!isfinite(s))
        s = 1;
    c->scale = s;
    c->cx = SS * L->px0 + 0.5 * pw - s * 0.5 * (lo[0] + hi[0]);
    c->cy = SS * L->py0 + 0.5 * ph + s * 0.5 * (lo[1] + hi[1]);
}

/* A boundary polygon to draw: a triangle (n = 3) or a prism's side
 * quadrilateral (n = 4), its vertices in the element's outward turn, and
 * the element it belongs to. A quadrilateral is drawn as the triangles
 * (v0, v1, v2) and (v0, v2, v3), the split of the mesh's surface list. */
typedef struct bpoly {
    int v[4], n, e;
} bpoly;

/* The boundary polygons in a fixed order (sorted by their vertices);
 * returns the count or -1 out of memory. */
static int boundary_polys(const sprout_mesh *m, bpoly **out)
{
    *out = NULL;
    if (m->type == SPROUT_T4) {
        bface *bf;
        int nb = boundary_faces(m, &bf);
        if (nb < 0)
            return -1;
        bpoly *p = sp_malloc((size_t)(nb > 0 ? nb : 1) * sizeof *p);
        if (!p) {
            free(bf);
            return -1;
        }
        for (int f = 0; f < nb; f++) {
            const int *t = &m->conn[4 * (size_t)bf[f].e], *lf = TET_FACE[bf[f].k];
            for (int j = 0; j < 3; j++)
                p[f].v[j] = t[lf[j]];
            p[f].v[3] = -1;
            p[f].n = 3;
            p[f].e = bf[f].e;
        }
        free(bf);
        *out = p;
        return nb;
    }
    sp_p6_face *f;
    if (sp_p6_faces(m->conn, m->ne, &f))
        return -1;
    int nf = 5 * m->ne, nb = 0;
    bpoly *p = sp_malloc((size_t)nf * sizeof *p);
    if (!p) {
        free(f);
        return -1;
    }
    for (int i = 0; i < nf;) {
        int j = i + 1;
        while (j < nf && !memcmp(f[i].v, f[j].v, sizeof f[i].v))
            j++;
        if (j - i == 1) {
            const int *c = &m->conn[6 * (size_t)f[i].elem], *L = SP_P6_FACE[f[i].face];
            bpoly *b = &p[nb++];
            b->n = L[3] < 0 ? 3 : 4;
            for (int k = 0; k < 4; k++)
                b->v[k] = k < b->n ? c[L[k]] : -1;
            b->e = f[i].elem;
        }
        i = j;
    }
    free(f);
    *out = p;
    return nb;
}

/* The triangle t (0 or 1) of polygon b as three vertex indices. */
static void poly_tri(const bpoly *b, int t, int v[3])
{
    v[0] = b->v[0];
    v[1] = b->v[t + 1];
    v[2] = b->v[t + 2];
}

static void tri_normal(const sprout_mesh *m, const int v[3], double n[3])
{
    const double *a = &m->x[3 * (size_t)v[0]], *b = &m->x[3 * (size_t)v[1]],
                 *d = &m->x[3 * (size_t)v[2]];
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double w[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
    cross3(u, w, n);
}

/* The plane s = n.(x - o) = 0 through one element: the crossings of its
 * edges, in order round the polygon they bound (a tetrahedron gives 3 or
 * 4, a prism up to 5), drawn as a fan, lit as the plane. */
static void draw_cut(raster *R, const camera *c, const sprout_mesh *m, int e, const double nrm[3],
                     const double *origin, const double *val, int on_cells)
{
    static const int TET_EDGES[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
    static const int P6_EDGES[9][2] = {{0, 1}, {0, 2}, {1, 2}, {3, 4}, {3, 5},
                                       {4, 5}, {0, 3}, {1, 4}, {2, 5}};
    const int npe = m->type, ned = npe == SPROUT_P6 ? 9 : 6;
    const int (*edges)[2] = npe == SPROUT_P6 ? P6_EDGES : TET_EDGES;
    const int *t = &m->conn[(size_t)npe * e];
    double s[6];
    int above = 0;
    for (int k = 0; k < npe; k++) {
        const double *x = &m->x[3 * t[k]];
        double dx[3] = {x[0] - origin[0], x[1] - origin[1], x[2] - origin[2]};
        s[k] = dot3(nrm, dx);
        above += s[k] > 0;
    }
    if (above == 0 || above == npe)
        return;
    pvert p[9];
    int np = 0;
    for (int k = 0; k < ned; k++) {
        int a = edges[k][0], b = edges[k][1];
        if ((s[a] > 0) == (s[b] > 0))
            continue;
        double tt = s[a] / (s[a] - s[b]);
        const double *xa = &m->x[3 * t[a]], *xb = &m->x[3 * t[b]];
        for (int j = 0; j < 3; j++) {
            p[np].x[j] = xa[j] + tt * (xb[j] - xa[j]);
            p[np].n[j] = nrm[j];
        }
        p[np].val = !val ? 0 : on_cells ? val[e] : val[t[a]] + tt * (val[t[b]] - val[t[a]]);
        np++;
    }
    if (np > 3) {
        /* the crossings in order round the polygon: sort by angle about
         * their centre in the plane */
        double cen[3] = {0, 0, 0}, e1[3], e2[3], ang[9];
        for (int k = 0; k < np; k++)
            for (int j = 0; j < 3; j++)
                cen[j] += p[k].x[j] / np;
        for (int j = 0; j < 3; j++)
            e1[j] = p[0].x[j] - cen[j];
        normalize3(e1);
        cross3(nrm, e1, e2);
        for (int k = 0; k < np; k++) {
            double dx[3] = {p[k].x[0] - cen[0], p[k].x[1] - cen[1], p[k].x[2] - cen[2]};
            ang[k] = atan2(dot3(dx, e2), dot3(dx, e1));
        }
        for (int a = 1; a < np; a++)
            for (int b = a; b > 0 && ang[b] < ang[b - 1]; b--) {
                double ta = ang[b];
                ang[b] = ang[b - 1];
                ang[b - 1] = ta;
                pvert tp = p[b];
                p[b] = p[b - 1];
                p[b - 1] = tp;
            }
    }
    /* drawn unclipped: the polygon lies on the plane */
    for (int k = 1; k + 1 < np; k++)
        raster_tri(R, c, &p[0], &p[k], &p[k + 1]);
}

/* The tetrahedra's surface: vertex normals are area-weighted sums of the
 * face normals, in face order; a face corner takes its vertex's normal
 * unless that is far from the face's own (a crease, kept sharp). */
static void draw_t4_surface(const sprout_mesh *m, const sprout_render_opts *o, const camera *c,
                            const double *val, int on_cells, raster *R, const bpoly *bp, int nb,
                            double *vn)
{
    for (int f = 0; f < nb; f++)
        for (int t = 0; t + 2 < bp[f].n; t++) {
            int v[3];
            double n[3];
            poly_tri(&bp[f], t, v);
            tri_normal(m, v, n);
            for (int j = 0; j < 3; j++)
                for (int k = 0; k < 3; k++)
                    vn[3 * (size_t)v[j] + k] += n[k];
        }
    for (int i = 0; i < m->nv; i++)
        normalize3(vn + 3 * (size_t)i);
    for (int f = 0; f < nb; f++)
        for (int t = 0; t + 2 < bp[f].n; t++) {
            int v[3];
            double fn[3];
            pvert p[3];
            poly_tri(&bp[f], t, v);
            tri_normal(m, v, fn);
            normalize3(fn);
            for (int j = 0; j < 3; j++) {
                memcpy(p[j].x, &m->x[3 * (size_t)v[j]], sizeof p[j].x);
                const double *n = vn + 3 * (size_t)v[j];
                /* smooth over gentle curvature, keep creases (cube edges)
                 * sharp */
                memcpy(p[j].n, dot3(n, fn) > 0.8 ? n : fn, sizeof p[j].n);
                p[j].val = !val ? 0 : on_cells ? val[bp[f].e] : val[v[j]];
            }
            draw_poly(R, c, o, p, 3);
        }
}

/* The area vector of polygon b (half the cross product of the diagonals
 * for a quadrilateral, which is its area for a planar one). */
static void poly_normal(const sprout_mesh *m, const bpoly *b, double n[3])
{
    if (b->n == 3) {
        tri_normal(m, b->v, n);
        for (int k = 0; k < 3; k++)
            n[k] *= 0.5;
        return;
    }
    const double *x0 = &m->x[3 * (size_t)b->v[0]], *x1 = &m->x[3 * (size_t)b->v[1]],
                 *x2 = &m->x[3 * (size_t)b->v[2]], *x3 = &m->x[3 * (size_t)b->v[3]];
    double d1[3] = {x2[0] - x0[0], x2[1] - x0[1], x2[2] - x0[2]};
    double d2[3] = {x3[0] - x1[0], x3[1] - x1[1], x3[2] - x1[2]};
    cross3(d1, d2, n);
    for (int k = 0; k < 3; k++)
        n[k] *= 0.5;
}

/* The prisms' surface: the top and bottom triangles and the side
 * quadrilaterals. A corner's normal is the area-weighted sum of the
 * normals of the polygons round its vertex that are within the crease
 * angle of this polygon's (summed in polygon order), so a thin sheet's
 * faces and its rim are each smooth and the edge between them sharp; a
 * quadrilateral's two triangles share its normal. */
static int draw_p6_surface(sprout_ctx *ctx, const sprout_mesh *m, const sprout_render_opts *o,
                           const camera *c, const double *val, int on_cells, raster *R,
                           const bpoly *bp, int nb)
{
    int *start = sp_calloc((size_t)m->nv + 1, sizeof *start), *list = NULL, *fill = NULL;
    double *pn = sp_malloc(3 * (size_t)(nb > 0 ? nb : 1) * sizeof *pn);
    if (!start || !pn) {
        free(start);
        free(pn);
        return sp_error(ctx, SPROUT_ENOMEM, "render: out of memory");
    }
    for (int f = 0; f < nb; f++)
        for (int j = 0; j < bp[f].n; j++)
            start[bp[f].v[j] + 1]++;
    for (int i = 0; i < m->nv; i++)
        start[i + 1] += start[i];
    list = sp_malloc((size_t)(start[m->nv] > 0 ? start[m->nv] : 1) * sizeof *list);
    fill = sp_malloc((size_t)(m->nv > 0 ? m->nv : 1) * sizeof *fill);
    if (!list || !fill) {
        free(start);
        free(pn);
        free(list);
        free(fill);
        return sp_error(ctx, SPROUT_ENOMEM, "render: out of memory");
    }
    memcpy(fill, start, (size_t)m->nv * sizeof *fill);
    for (int f = 0; f < nb; f++) {
        poly_normal(m, &bp[f], pn + 3 * (size_t)f);
        for (int j = 0; j < bp[f].n; j++)
            list[fill[bp[f].v[j]]++] = f;
    }
    for (int f = 0; f < nb; f++) {
        double fn[3];
        memcpy(fn, pn + 3 * (size_t)f, sizeof fn);
        double fl = normalize3(fn);
        pvert p[4];
        for (int j = 0; j < bp[f].n; j++) {
            int v = bp[f].v[j];
            double n[3] = {0, 0, 0};
            for (int k = start[v]; k < start[v + 1]; k++) {
                const double *q = pn + 3 * (size_t)list[k];
                double ql = sqrt(dot3(q, q));
                if (ql > 0 && fl > 0 && dot3(q, fn) > 0.8 * ql)
                    for (int i = 0; i < 3; i++)
                        n[i] += q[i];
            }
            if (!(normalize3(n) > 0))
                memcpy(n, fn, sizeof n);
            memcpy(p[j].x, &m->x[3 * (size_t)v], sizeof p[j].x);
            memcpy(p[j].n, n, sizeof n);
            p[j].val = !val ? 0 : on_cells ? val[bp[f].e] : val[v];
        }
        for (int t = 0; t + 2 < bp[f].n; t++) {
            pvert tri[3] = {p[0], p[t + 1], p[t + 2]};
            draw_poly(R, c, o, tri, 3);
        }
    }
    free(start);
    free(pn);
    free(list);
    free(fill);
    return SPROUT_OK;
}

static int draw_scene(sprout_ctx *ctx, const sprout_mesh *m, const sprout_render_opts *o,
                      const camera *c, const layout *L, const double *val, int on_cells,
                      raster *R)
{
    (void)L;
    bpoly *bp = NULL;
    double *vn = sp_calloc(3 * (size_t)m->nv, sizeof *vn);
    int nb = vn ? boundary_polys(m, &bp) : -1;
    if (nb < 0) {
        free(vn);
        return sp_error(ctx, SPROUT_ENOMEM, "render: out of memory");
    }
    if (m->type == SPROUT_P6) {
        int rc = draw_p6_surface(ctx, m, o, c, val, on_cells, R, bp, nb);
        free(vn);
        free(bp);
        if (rc)
            return rc;
    } else {
        draw_t4_surface(m, o, c, val, on_cells, R, bp, nb, vn);
        free(vn);
        free(bp);
    }
    if (!o->section)
        return SPROUT_OK;
    double nrm[3];
    memcpy(nrm, o->section_normal, sizeof nrm);
    normalize3(nrm);
    for (int e = 0; e < m->ne; e++)
        draw_cut(R, c, m, e, nrm, o->section_origin, val, on_cells);
    return SPROUT_OK;
}

static const unsigned char INK[3] = {20, 20, 20};

static void draw_labels(image *im, const sprout_render_opts *o, const layout *L, const char *label,
                        int has_field, const double range[2], const sprout_mesh *m)
{
    int sc = L->sc, pad = 4 * sc, line = 9 * sc;
    char buf[160];
    const char *title = o->title ? o->title : has_field ? label : "";
    draw_text(im, pad, pad, sc, title, INK);
    int n = snprintf(buf, sizeof buf, "t = %.6g   step %d", m->t, m->step);
    if (o->section)
        snprintf(buf + n, sizeof buf - (size_t)n, "   section n = (%.3g, %.3g, %.3g)",
                 o->section_normal[0], o->section_normal[1], o->section_normal[2]);
    draw_text(im, pad, pad + line, sc, buf, INK);
    if (!has_field)
        return;
    int h = L->by1 - L->by0;
    for (int y = L->by0; y < L->by1; y++) {
        double c[3];
        colormap(h > 1 ? (double)(L->by1 - 1 - y) / (h - 1) : 0, c);
        unsigned char px[3] = {(unsigned char)lround(255 * c[0]), (unsigned char)lround(255 * c[1]),
                               (unsigned char)lround(255 * c[2])};
        fill_rect(im, L->bx0, y, L->bx1, y + 1, px);
    }
    /* a thin frame round the bar */
    fill_rect(im, L->bx0 - 1, L->by0 - 1, L->bx1 + 1, L->by0, INK);
    fill_rect(im, L->bx0 - 1, L->by1, L->bx1 + 1, L->by1 + 1, INK);
    fill_rect(im, L->bx0 - 1, L->by0, L->bx0, L->by1, INK);
    fill_rect(im, L->bx1, L->by0, L->bx1 + 1, L->by1, INK);
    int mid = (L->bx0 + L->bx1) / 2;
    fmt_num(buf, sizeof buf, range[1]);
    int tw = text_width(sc, buf), x = mid - tw / 2;
    if (x + tw > im->w - pad)
        x = im->w - pad - tw;
    draw_text(im, x, L->by0 - line - sc, sc, buf, INK);
    fmt_num(buf, sizeof buf, range[0]);
    tw = text_width(sc, buf);
    x = mid - tw / 2;
    if (x + tw > im->w - pad)
        x = im->w - pad - tw;
    draw_text(im, x, L->by1 + 2 * sc + 1, sc, buf, INK);
}

/* The picture into rgb; label receives the field's label. */
static int render(sprout_ctx *ctx, const sprout_mesh *m, const sprout_render_opts *o,
                  unsigned char *rgb, double range_out[2], char *label, size_t lablen)
{
    int rc = check_opts(ctx, m, o);
    if (rc)
        return rc;
    camera cam;
    if ((rc = setup_camera(ctx, o, &cam)))
        return rc;
    field_src fs;
    int has_field = o->field != NULL;
    double *val = NULL, range[2] = {0, 0};
    label[0] = 0;
    if (has_field) {
        if ((rc = find_field(ctx, m, o->field, &fs)))
            return rc;
        int n = fs.on_cells ? m->ne : m->nv;
        if (!(val = sp_malloc((size_t)(n > 0 ? n : 1) * sizeof *val)))
            return sp_error(ctx, SPROUT_ENOMEM, "render: out of memory");
        if ((rc = reduce_field(ctx, m, &fs, o, val, label, lablen))) {
            free(val);
            return rc;
        }
        if (o->has_range) {
            range[0] = o->range[0];
            range[1] = o->range[1];
        } else {
            range[0] = INFINITY;
            range[1] = -INFINITY;
            for (int i = 0; i < n; i++) {
                range[0] = fmin(range[0], val[i]);
                range[1] = fmax(range[1], val[i]);
            }
        }
    }
    layout L;
    make_layout(o, has_field, &L);
    frame(m, o, &L, &cam);
    raster R;
    R.w = SS * o->width;
    R.h = SS * o->height;
    size_t ns = (size_t)R.w * R.h;
    R.z = sp_malloc(ns * sizeof *R.z);
    R.val = sp_malloc(ns * sizeof *R.val);
    R.shade = sp_malloc(ns * sizeof *R.shade);
    if (!R.z || !R.val || !R.shade) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "render: out of memory for %d x %d", o->width, o->height);
        goto done;
    }
    for (size_t p = 0; p < ns; p++)
        R.z[p] = -INFINITY;
    if ((rc = draw_scene(ctx, m, o, &cam, &L, val, has_field ? fs.on_cells : 0, &R)))
        goto done;
    /* resolve: colour each sample, average SS x SS of them per pixel */
    double span = range[1] - range[0];
    for (int y = 0; y < o->height; y++)
        for (int x = 0; x < o->width; x++) {
            double acc[3] = {0, 0, 0};
            for (int sy = 0; sy < SS; sy++)
                for (int sx = 0; sx < SS; sx++) {
                    size_t p = (size_t)(SS * y + sy) * R.w + (SS * x + sx);
                    double c[3] = {1, 1, 1};
                    if (R.z[p] > -INFINITY) {
                        if (has_field)
                            colormap(span > 0 ? (R.val[p] - range[0]) / span : 0.5, c);
                        else
                            c[0] = c[1] = c[2] = 0.82;
                        for (int k = 0; k < 3; k++)
                            c[k] *= R.shade[p];
                    }
                    for (int k = 0; k < 3; k++)
                        acc[k] += c[k];
                }
            for (int k = 0; k < 3; k++) {
                double v = acc[k] / (SS * SS);
                rgb[3 * ((size_t)y * o->width + x) + k] =
                    (unsigned char)lround(255 * (v < 0 ? 0 : v > 1 ? 1 : v));
            }
        }
    if (o->labels) {
        image im = {o->width, o->height, rgb};
        draw_labels(&im, o, &L, label, has_field, range, m);
    }
    if (range_out) {
        range_out[0] = range[0];
        range_out[1] = range[1];
    }
done:
    free(R.z);
    free(R.val);
    free(R.shade);
    free(val);
    return rc;
}

int sprout_render_rgb(sprout_ctx *ctx, const sprout_mesh *m, const sprout_render_opts *o,
                      unsigned char *rgb, double range[2])
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, m);
    SP_CHECK_PTR(ctx, o);
    SP_CHECK_PTR(ctx, rgb);
    char label[160];
    return render(ctx, m, o, rgb, range, label, sizeof label);
}

/* ------------------------------------------------------------------- PNG */

typedef struct png_err {
    jmp_buf jb;
    char msg[256];
} png_err;

static void on_png_error(png_structp png, png_const_charp msg)
{
    png_err *pe = png_get_error_ptr(png);
    snprintf(pe->msg, sizeof pe->msg, "%s", msg);
    longjmp(pe->jb, 1);
}

static void on_png_warning(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg;
}

/* The PNG of w x h RGB pixels into f; 0 or -1 with pe->msg set. The
 * libpng calls and their longjmp stay inside this function. */
static int write_png(FILE *f, const unsigned char *rgb, int w, int h, const char *comment,
                     png_err *pe)
{
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, pe, on_png_error,
                                              on_png_warning);
    if (!png) {
        snprintf(pe->msg, sizeof pe->msg, "out of memory");
        return -1;
    }
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_write_struct(&png, NULL);
        snprintf(pe->msg, sizeof pe->msg, "out of memory");
        return -1;
    }
    if (setjmp(pe->jb)) {
        png_destroy_write_struct(&png, &info);
        return -1;
    }
    png_init_io(png, f);
    /* fixed settings, so that the bytes depend on the pixels alone */
    png_set_compression_level(png, 6);
    png_set_compression_strategy(png, 0); /* Z_DEFAULT_STRATEGY */
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB | PNG_FILTER_UP | PNG_FILTER_PAETH);
    png_set_IHDR(png, info, (png_uint_32)w, (png_uint_32)h, 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_BASE, PNG_FILTER_TYPE_BASE);
    png_text text[2];
    memset(text, 0, sizeof text);
    text[0].compression = PNG_TEXT_COMPRESSION_NONE;
    text[0].key = (png_charp) "Software";
    text[0].text = (png_charp) "sprout " SPROUT_VERSION;
    text[1].compression = PNG_TEXT_COMPRESSION_NONE;
    text[1].key = (png_charp) "Comment";
    text[1].text = (png_charp)comment;
    png_set_text(png, info, text, 2);
    png_write_info(png, info);
    for (int y = 0; y < h; y++)
        png_write_row(png, (png_const_bytep)(rgb + 3 * (size_t)y * w));
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    return 0;
}

int sprout_write_png(sprout_ctx *ctx, const char *path, int width, int height,
                     const unsigned char *rgb, const char *comment)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, path);
    SP_CHECK_PTR(ctx, rgb);
    if (width < 1 || height < 1 || width > 65536 || height > 65536)
        return sp_error(ctx, SPROUT_EINVAL, "%s: size %d x %d out of range 1..65536", path, width,
                        height);
    size_t n = strlen(path);
    char *tmp = sp_malloc(n + 5);
    if (!tmp)
        return sp_error(ctx, SPROUT_ENOMEM, "%s: out of memory", path);
    memcpy(tmp, path, n);
    memcpy(tmp + n, ".tmp", 5);
    int rc = SPROUT_OK;
    FILE *f = fopen(tmp, "wb");
    if (!f) {
        rc = sp_error(ctx, SPROUT_EIO, "%s: cannot write: %s", path, strerror(errno));
        free(tmp);
        return rc;
    }
    png_err pe;
    pe.msg[0] = 0;
    if (write_png(f, rgb, width, height, comment ? comment : "", &pe)) {
        fclose(f);
        remove(tmp);
        free(tmp);
        return sp_error(ctx, SPROUT_EIO, "%s: PNG encoding failed: %s", path, pe.msg);
    }
    int err = 0;
    errno = 0;
    if (fflush(f) != 0 || ferror(f))
        err = errno ? errno : EIO;
    if (fclose(f) != 0 && !err)
        err = errno ? errno : EIO;
    if (!err && rename(tmp, path) != 0)
        err = errno ? errno : EIO;
    if (err) {
        remove(tmp);
        rc = sp_error(ctx, SPROUT_EIO, "%s: write failed: %s", path, strerror(err));
    }
    free(tmp);
    return rc;
}

int sprout_render_png(sprout_ctx *ctx, const sprout_mesh *m, const sprout_render_opts *o,
                      const char *path, double range[2])
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, m);
    SP_CHECK_PTR(ctx, o);
    SP_CHECK_PTR(ctx, path);
    if (o->size != sizeof *o || o->width < 16 || o->width > 8192 || o->height < 16 ||
        o->height > 8192)
        return check_opts(ctx, m, o);
    unsigned char *rgb = sp_malloc(3 * (size_t)o->width * o->height);
    if (!rgb)
        return sp_error(ctx, SPROUT_ENOMEM, "%s: out of memory", path);
    char label[160];
    double r[2];
    int rc = render(ctx, m, o, rgb, r, label, sizeof label);
    if (rc == SPROUT_OK) {
        char comment[512];
        if (o->field)
            snprintf(comment, sizeof comment, "field %s; range %.17g %.17g; t %.17g; step %d",
                     label, r[0], r[1], m->t, m->step);
        else
            snprintf(comment, sizeof comment, "t %.17g; step %d", m->t, m->step);
        rc = sprout_write_png(ctx, path, o->width, o->height, rgb, comment);
    }
    if (rc == SPROUT_OK && range) {
        range[0] = r[0];
        range[1] = r[1];
    }
    free(rgb);
    return rc;
}

/*
 * gmsh.c: read Gmsh .msh files, ASCII format 2.2 or 4.1.
 *
 * Tetrahedra (element type 4), or prisms (type 6, Gmsh's node order: the
 * bottom triangle, then the node above each), become the mesh (a file
 * holding both is refused); every other element type is read only for its
 * physical-group membership. Only the nodes used by those elements are kept, renumbered 0.. in increasing order of their Gmsh tag.
 * Every physical group (of any dimension) becomes a named vertex set holding
 * the (kept) vertices of its elements, sorted and unique; the name is the one
 * from $PhysicalNames or "physical_<tag>". Groups that end up with the same
 * name (e.g. a surface and a point group both called "top") are merged.
 * Every physical group of dimension 3 also becomes a named element set
 * holding its tetrahedra (sprout element indices, sorted; volume groups of
 * the same name merged). A tetrahedron listed more than once with the same
 * four nodes (Gmsh 2.2 writes an element once per physical group it is in,
 * and so does sprout_write_msh) is one element, numbered at its first
 * listing, in every group of each listing.
 *
 * The file is read line by line (Gmsh writes one record per line) and every
 * error message names the file and, where one applies, the line. Nothing
 * read from the file is trusted before the data behind it: a count is
 * refused when the bytes left in the file cannot hold that many records,
 * and physical-group memberships are capped per byte read, so memory and
 * time stay proportional to the file's size. Groups, entities and names are
 * found through hash tables, so many groups cost no more than many elements.
 */
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "element.h"
#include "internal.h"
#include "memory.h"

/* ------------------------------------------------------------ element types */

/* Number of nodes and dimension of the Gmsh element types we know. */
static int elem_info(long type, int *dim)
{
    static const struct { int type, nodes, dim; } tab[] = {
        {1, 2, 1},   {2, 3, 2},   {3, 4, 2},   {4, 4, 3},   {5, 8, 3},
        {6, 6, 3},   {7, 5, 3},   {8, 3, 1},   {9, 6, 2},   {10, 9, 2},
        {11, 10, 3}, {12, 27, 3}, {13, 18, 3}, {14, 14, 3}, {15, 1, 0},
        {16, 8, 2},  {17, 20, 3}, {18, 15, 3}, {19, 13, 3}, {20, 9, 2},
        {21, 10, 2}, {22, 12, 2}, {23, 15, 2}, {24, 15, 2}, {25, 21, 2},
        {26, 4, 1},  {27, 5, 1},  {28, 6, 1},  {29, 20, 3}, {30, 35, 3},
        {31, 56, 3}, {92, 64, 3}, {93, 125, 3}};
    for (size_t i = 0; i < sizeof tab / sizeof tab[0]; i++)
        if (tab[i].type == type) {
            *dim = tab[i].dim;
            return tab[i].nodes;
        }
    *dim = -1;
    return -1;
}

/* ------------------------------------------------------------ parser state */

typedef struct { long long tag; int idx; } tagidx;

typedef struct {
    int dim;
    long tag;
    int n, cap;
    int *v;           /* node ids (positions in tag order), may repeat */
    int nt, capt;
    int *t;           /* dimension 3: the tetrahedra (indices in tconn), may repeat */
    const char *name; /* set in build(): from $PhysicalNames or gen */
    char gen[32];     /* "physical_<tag>" */
} group;

typedef struct { int dim; long tag; char *name; } physname;

/* Open-addressing map from (dimension, tag) to an index; val -1 = empty. */
typedef struct { long long tag; int dim, val; } kslot;
typedef struct { kslot *s; size_t cap, n; } keymap;

typedef struct {
    int dim;
    long tag;
    int nphys;
    long *phys;
} entity;

typedef struct {
    sprout_ctx *ctx;
    const char *path;
    FILE *f;
    char *buf;
    size_t cap;
    long line;        /* number of the line in buf (1-based) */
    long long fsize;  /* size of the file in bytes, -1 if unknown */
    long long nread;  /* bytes read so far */
    long long members; /* group memberships stored so far (with repeats) */
    char *p;          /* cursor in buf */
    int v4;           /* 1 for format 4.1, 0 for 2.x */

    /* nodes: after the $Nodes section, sorted by tag */
    int have_nodes;
    int nn, capn;
    tagidx *ntag;     /* nn (tag, raw index), sorted by tag at section end */
    double *nx;       /* 3*nn raw coordinates, in file order */

    /* tetrahedra, node ids are positions in ntag */
    int nt, capt, captl, captt;
    int npe;          /* 4 (tetrahedra) or 6 (prisms): the first volume element's;
                         3 for a surface's triangles */
    int surface;      /* reading triangles to extrude (sprout_mesh_read_msh_surface) */
    int edim;         /* the dimension of the mesh's elements: 3, or 2 for a surface */
    int layer_nv;     /* a surface extruded: vertex i of a set also stands for the
                         top one, i + layer_nv */
    int *tconn;       /* npe*nt */
    long *tline;      /* nt line numbers */
    long long *ttag;  /* nt element tags */
    long n_other3d, n_tet10;
    int have_elements;

    int ngroups, capgroups;
    group *groups;
    keymap gmap;      /* (dim, tag) -> group */
    int nnames, capnames;
    physname *names;
    keymap nmap;      /* (dim, tag) -> first non-empty name */
    int nent, capent;
    entity *ents;
    keymap emap;      /* (dim, tag) -> entity */
} parser;

/* A physical group may hold this many memberships (a node or a tetrahedron
 * in a group, counted with repeats) per byte of the file read so far. A
 * 4.1 file puts every element of an entity into each of the entity's
 * groups, so without a cap a few kilobytes could ask for gigabytes. */
#define MEMBERS_PER_BYTE 32
#define MEMBERS_FREE (1 << 16)

static int grow(parser *P, void *pp, int *cap, int need, size_t elsize)
{
    void **p = (void **)pp;
    if (need <= *cap)
        return SPROUT_OK;
    size_t nc = *cap ? (size_t)*cap : 16;
    while (nc < (size_t)need)
        nc *= 2;
    if (nc > INT_MAX)
        nc = INT_MAX;
    if (nc > SIZE_MAX / elsize)
        return sp_error(P->ctx, SPROUT_ENOMEM, "%s: out of memory", P->path);
    void *q = sp_realloc(*p, nc * elsize);
    if (!q)
        return sp_error(P->ctx, SPROUT_ENOMEM, "%s: out of memory", P->path);
    *p = q;
    *cap = (int)nc;
    return SPROUT_OK;
}

static size_t key_hash(int dim, long long tag)
{
    unsigned long long h = (unsigned long long)tag * 4u + (unsigned)dim;
    h ^= h >> 33; /* the finaliser of MurmurHash3 */
    h *= 0xff51afd7ed558ccdULL;
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53ULL;
    h ^= h >> 33;
    return (size_t)h;
}

static int keymap_get(const keymap *h, int dim, long long tag)
{
    if (!h->cap)
        return -1;
    for (size_t i = key_hash(dim, tag) & (h->cap - 1);; i = (i + 1) & (h->cap - 1)) {
        const kslot *k = &h->s[i];
        if (k->val < 0)
            return -1;
        if (k->dim == dim && k->tag == tag)
            return k->val;
    }
}

/* Map (dim, tag) to val; the key must not be in the map yet. */
static int keymap_put(parser *P, keymap *h, int dim, long long tag, int val)
{
    if (2 * (h->n + 1) > h->cap) { /* at most half full */
        size_t nc = h->cap ? 2 * h->cap : 64;
        if (nc > SIZE_MAX / sizeof(kslot))
            return sp_error(P->ctx, SPROUT_ENOMEM, "%s: out of memory", P->path);
        kslot *ns = sp_malloc(nc * sizeof *ns);
        if (!ns)
            return sp_error(P->ctx, SPROUT_ENOMEM, "%s: out of memory", P->path);
        for (size_t i = 0; i < nc; i++)
            ns[i].val = -1;
        for (size_t j = 0; j < h->cap; j++) {
            if (h->s[j].val < 0)
                continue;
            size_t i = key_hash(h->s[j].dim, h->s[j].tag) & (nc - 1);
            while (ns[i].val >= 0)
                i = (i + 1) & (nc - 1);
            ns[i] = h->s[j];
        }
        free(h->s);
        h->s = ns;
        h->cap = nc;
    }
    size_t i = key_hash(dim, tag) & (h->cap - 1);
    while (h->s[i].val >= 0)
        i = (i + 1) & (h->cap - 1);
    h->s[i] = (kslot){tag, dim, val};
    h->n++;
    return SPROUT_OK;
}

/* Read the next line into P->buf (without the line end). Returns 1 for a
 * line, 0 at end of file, or a negative status. */
static int read_line(parser *P)
{
    size_t len = 0;
    if (!P->buf) {
        P->cap = 256;
        P->buf = sp_malloc(P->cap);
        if (!P->buf)
            return sp_error(P->ctx, SPROUT_ENOMEM, "%s: out of memory", P->path);
    }
    P->buf[0] = '\0';
    for (;;) {
        if (!fgets(P->buf + len, (int)(P->cap - len > INT_MAX ? INT_MAX : P->cap - len),
                   P->f)) {
            if (ferror(P->f))
                return sp_error(P->ctx, SPROUT_EIO, "%s:%ld: read error: %s", P->path,
                                P->line + 1, strerror(errno));
            if (len == 0)
                return 0;
            break;
        }
        size_t got = strlen(P->buf + len);
        len += got;
        P->nread += (long long)got;
        if (len > 0 && P->buf[len - 1] == '\n')
            break;
        if (len + 1 < P->cap)
            continue; /* a NUL byte inside the line: take what we have */
        if (P->cap > SIZE_MAX / 2)
            return sp_error(P->ctx, SPROUT_ENOMEM, "%s: out of memory", P->path);
        char *q = sp_realloc(P->buf, P->cap * 2);
        if (!q)
            return sp_error(P->ctx, SPROUT_ENOMEM, "%s: out of memory", P->path);
        P->buf = q;
        P->cap *= 2;
    }
    while (len > 0 && isspace((unsigned char)P->buf[len - 1]))
        P->buf[--len] = '\0';
    P->line++;
    P->p = P->buf;
    return 1;
}

static int is_blank(const char *s)
{
    while (isspace((unsigned char)*s))
        s++;
    return *s == '\0';
}

/* The next non-blank line inside section `sec`; end of file is an error. */
static int need_line(parser *P, const char *sec)
{
    for (;;) {
        int rc = read_line(P);
        if (rc < 0)
            return rc;
        if (rc == 0)
            return sp_error(P->ctx, SPROUT_EPARSE, "%s:%ld: unexpected end of file in %s",
                            P->path, P->line, sec);
        if (!is_blank(P->buf))
            return SPROUT_OK;
    }
}

/* Next whitespace-separated token of the line: start and length (0 at end). */
static size_t next_token(parser *P, const char **start)
{
    while (isspace((unsigned char)*P->p))
        P->p++;
    *start = P->p;
    while (*P->p && !isspace((unsigned char)*P->p))
        P->p++;
    return (size_t)(P->p - *start);
}

static int token_error(parser *P, const char *what, const char *s, size_t n)
{
    if (n == 0)
        return sp_error(P->ctx, SPROUT_EPARSE, "%s:%ld: expected %s, got end of line",
                        P->path, P->line, what);
    return sp_error(P->ctx, SPROUT_EPARSE, "%s:%ld: expected %s, got '%.*s'", P->path,
                    P->line, what, (int)(n > 40 ? 40 : n), s);
}

static int get_ll(parser *P, long long *out)
{
    const char *s;
    size_t n = next_token(P, &s);
    char tmp[64];
    if (n == 0 || n >= sizeof tmp)
        return token_error(P, "an integer", s, n);
    memcpy(tmp, s, n);
    tmp[n] = '\0';
    char *end;
    errno = 0;
    long long v = strtoll(tmp, &end, 10);
    if (*end || errno)
        return token_error(P, "an integer", s, n);
    *out = v;
    return SPROUT_OK;
}

/* An integer in [lo, hi]; `what` names it in the message. */
static int get_int(parser *P, long lo, long hi, const char *what, long *out)
{
    long long v;
    int rc = get_ll(P, &v);
    if (rc)
        return rc;
    if (v < lo || v > hi)
        return sp_error(P->ctx, SPROUT_EPARSE, "%s:%ld: %s %lld out of range", P->path,
                        P->line, what, v);
    *out = (long)v;
    return SPROUT_OK;
}

/* A count of records read from the file, each of which takes at least
 * `bytes` bytes of text: refused if the rest of the file cannot hold them,
 * before anything is allocated for them. */
static int get_count(parser *P, const char *what, long bytes, long *out)
{
    int rc = get_int(P, 0, INT_MAX, what, out);
    if (rc || P->fsize < 0)
        return rc;
    long long left = P->fsize - P->nread;
    if ((long long)*out > (left + 1) / bytes)
        return sp_error(P->ctx, SPROUT_EPARSE,
                        "%s:%ld: %s %ld is more than the %lld bytes left in the file can "
                        "hold (at least %ld bytes each)", P->path, P->line, what, *out,
                        left < 0 ? 0 : left, bytes);
    return SPROUT_OK;
}

static int get_num(parser *P, double *out)
{
    const char *s;
    size_t n = next_token(P, &s);
    char tmp[128];
    if (n == 0 || n >= sizeof tmp)
        return token_error(P, "a number", s, n);
    memcpy(tmp, s, n);
    tmp[n] = '\0';
    char *end;
    double v = strtod(tmp, &end);
    if (*end)
        return token_error(P, "a number", s, n);
    if (!isfinite(v))
        return sp_error(P->ctx, SPROUT_EPARSE, "%s:%ld: non-finite number '%s'", P->path,
                        P->line, tmp);
    *out = v;
    return SPROUT_OK;
}

static int end_of_line(parser *P)
{
    const char *s;
    size_t n = next_token(P, &s);
    if (n)
        return sp_error(P->ctx, SPROUT_EPARSE, "%s:%ld: unexpected '%.*s' at end of line",
                        P->path, P->line, (int)(n > 40 ? 40 : n), s);
    return SPROUT_OK;
}

/* Read the line that must close section `name` (e.g. "Nodes"). */
static int expect_end(parser *P, const char *name)
{
    char sec[64];
    snprintf(sec, sizeof sec, "$%s", name);
    int rc = need_line(P, sec);
    if (rc)
        return rc;
    const char *s;
    size_t n = next_token(P, &s);
    if (n != strlen(name) + 4 || strncmp(s, "$End", 4) || strncmp(s + 4, name, n - 4))
        return sp_error(P->ctx, SPROUT_EPARSE, "%s:%ld: expected $End%s, got '%.40s'",
                        P->path, P->line, name, s);
    return SPROUT_OK;
}

/* -------------------------------------------------------------- lookups */

static int cmp_tagidx(const void *a, const void *b)
{
    long long x = ((const tagidx *)a)->tag, y = ((const tagidx *)b)->tag;
    return (x > y) - (x < y);
}

/* Position (node id) of node `tag`, or an error naming the line. */
static int node_id(parser *P, long long tag, int *id)
{
    tagidx key = {tag, 0};
    const tagidx *hit = bsearch(&key, P->ntag, (size_t)P->nn, sizeof key, cmp_tagidx);
    if (!hit)
        return sp_error(P->ctx, SPROUT_EPARSE,
                        "%s:%ld: node tag %lld referenced but not defined in $Nodes",
                        P->path, P->line, tag);
    *id = (int)(hit - P->ntag);
    return SPROUT_OK;
}

static int find_group(parser *P, int dim, long tag, group **out)
{
    int i = keymap_get(&P->gmap, dim, tag);
    if (i >= 0) {
        *out = &P->groups[i];
        return SPROUT_OK;
    }
    int rc = grow(P, &P->groups, &P->capgroups, P->ngroups + 1, sizeof(group));
    if (!rc)
        rc = keymap_put(P, &P->gmap, dim, tag, P->ngroups);
    if (rc)
        return rc;
    group *g = &P->groups[P->ngroups++];
    memset(g, 0, sizeof *g);
    g->dim = dim;
    g->tag = tag;
    *out = g;
    return SPROUT_OK;
}

/* Count n more group memberships against the cap. */
static int add_members(parser *P, int n)
{
    P->members += n;
    if (P->members > MEMBERS_FREE + MEMBERS_PER_BYTE * P->nread)
        return sp_error(P->ctx, SPROUT_EPARSE,
                        "%s:%ld: physical groups hold %lld memberships after %lld bytes, more "
                        "than the %d per byte allowed (an entity in very many groups?)",
                        P->path, P->line, P->members, P->nread, MEMBERS_PER_BYTE);
    return SPROUT_OK;
}

static int group_add(parser *P, group *g, const int *ids, int n)
{
    if (g->n > INT_MAX - n)
        return sp_error(P->ctx, SPROUT_ENOMEM, "%s: physical group too large", P->path);
    int rc0 = add_members(P, n);
    if (rc0)
        return rc0;
    int rc = grow(P, &g->v, &g->cap, g->n + n, sizeof(int));
    if (rc)
        return rc;
    memcpy(g->v + g->n, ids, (size_t)n * sizeof(int));
    g->n += n;
    return SPROUT_OK;
}

static const entity *find_entity(const parser *P, int dim, long tag)
{
    int i = keymap_get(&P->emap, dim, tag);
    return i >= 0 ? &P->ents[i] : NULL;
}

/* -------------------------------------------------------------- sections */

static int read_physical_names(parser *P)
{
    long n;
    int rc = need_line(P, "$PhysicalNames");
    if (!rc)
        rc = get_count(P, "number of physical names", 7, &n); /* 0 1 "" */
    if (!rc)
        rc = end_of_line(P);
    for (long i = 0; !rc && i < n; i++) {
        long dim, tag;
        rc = need_line(P, "$PhysicalNames");
        if (!rc)
            rc = get_int(P, 0, 3, "dimension", &dim);
        if (!rc)
            rc = get_int(P, LONG_MIN, LONG_MAX, "physical tag", &tag);
        if (rc)
            break;
        while (isspace((unsigned char)*P->p))
            P->p++;
        char *q = *P->p == '"' ? strchr(P->p + 1, '"') : NULL;
        if (!q) {
            rc = sp_error(P->ctx, SPROUT_EPARSE, "%s:%ld: expected a quoted name, got '%.40s'",
                          P->path, P->line, P->p);
            break;
        }
        size_t len = (size_t)(q - P->p - 1);
        rc = grow(P, &P->names, &P->capnames, P->nnames + 1, sizeof(physname));
        if (rc)
            break;
        char *name = sp_malloc(len + 1);
        if (!name) {
            rc = sp_error(P->ctx, SPROUT_ENOMEM, "%s: out of memory", P->path);
            break;
        }
        memcpy(name, P->p + 1, len);
        name[len] = '\0';
        if (len && keymap_get(&P->nmap, (int)dim, tag) < 0) /* the first name counts */
            rc = keymap_put(P, &P->nmap, (int)dim, tag, P->nnames);
        P->names[P->nnames++] = (physname){(int)dim, tag, name};
        if (rc)
            break;
        P->p = q + 1;
        rc = end_of_line(P);
    }
    if (!rc)
        rc = expect_end(P, "PhysicalNames");
    return rc;
}

/* $Entities (4.1): which physical tags each entity carries. */
static int read_entities(parser *P)
{
    long count[4];
    int rc = need_line(P, "$Entities");
    for (int d = 0; !rc && d < 4; d++)
        rc = get_count(P, "number of entities", 10, &count[d]); /* tag, box, nphys */
    for (int d = 0; !rc && d < 4; d++) {
        for (long i = 0; !rc && i < count[d]; i++) {
            long tag, nphys;
            double box;
            rc = need_line(P, "$Entities");
            if (!rc)
                rc = get_int(P, LONG_MIN, LONG_MAX, "entity tag", &tag);
            for (int k = 0; !rc && k < (d == 0 ? 3 : 6); k++)
                rc = get_num(P, &box);
            if (!rc)
                rc = get_count(P, "number of physical tags", 2, &nphys);
            if (rc || nphys == 0)
                continue; /* bounding entities are not needed */
            if (find_entity(P, (int)d, tag)) {
                rc = sp_error(P->ctx, SPROUT_EPARSE, "%s:%ld: entity %ld of dimension %d "
                              "defined twice in $Entities", P->path, P->line, tag, d);
                break;
            }
            rc = grow(P, &P->ents, &P->capent, P->nent + 1, sizeof(entity));
            if (!rc)
                rc = keymap_put(P, &P->emap, d, tag, P->nent);
            if (rc)
                break;
            entity *e = &P->ents[P->nent];
            e->dim = d;
            e->tag = tag;
            e->nphys = 0;
            e->phys = sp_malloc((size_t)nphys * sizeof(long));
            if (!e->phys) {
                rc = sp_error(P->ctx, SPROUT_ENOMEM, "%s: out of memory", P->path);
                break;
            }
            P->nent++;
            for (long k = 0; !rc && k < nphys; k++) {
                rc = get_int(P, LONG_MIN, LONG_MAX, "physical tag", &e->phys[k]);
                if (!rc)
                    e->nphys++;
            }
        }
    }
    if (!rc)
        rc = expect_end(P, "Entities");
    return rc;
}

/* Append one node read at the current line. */
static int add_node(parser *P, long long tag)
{
    if (P->nn == INT_MAX)
        return sp_error(P->ctx, SPROUT_EPARSE, "%s:%ld: too many nodes", P->path, P->line);
    int cap = P->capn, rc = grow(P, &P->ntag, &cap, P->nn + 1, sizeof(tagidx));
    if (!rc && cap != P->capn) {
        int cap2 = P->capn;
        rc = grow(P, &P->nx, &cap2, cap, 3 * sizeof(double));
        if (!rc)
            P->capn = cap;
    }
    if (rc)
        return rc;
    P->ntag[P->nn].tag = tag;
    P->ntag[P->nn].idx = P->nn;
    P->nn++;
    return SPROUT_OK;
}

static int read_coords(parser *P, int i, int exact)
{
    int rc = SPROUT_OK;
    for (int k = 0; !rc && k < 3; k++) {
        rc = get_num(P, &P->nx[3 * i + k]);
        if (!rc && fabs(P->nx[3 * i + k]) > SP_COORD_MAX)
            rc = sp_error(P->ctx, SPROUT_EMESH, "%s:%ld: coordinate %g of node tag %lld is "
                          "outside [-%g, %g]", P->path, P->line, P->nx[3 * i + k],
                          P->ntag[i].tag, SP_COORD_MAX, SP_COORD_MAX);
    }
    if (!rc && exact)
        rc = end_of_line(P);
    return rc;
}

/* Sort the nodes by tag (coordinates follow), refuse duplicate tags. */
static int finish_nodes(parser *P, long section_line)
{
    if (P->nn > 1) /* (ntag is NULL for an empty section) */
        qsort(P->ntag, (size_t)P->nn, sizeof(tagidx), cmp_tagidx);
    for (int i = 1; i < P->nn; i++)
        if (P->ntag[i].tag == P->ntag[i - 1].tag)
            return sp_error(P->ctx, SPROUT_EPARSE, "%s:%ld: node tag %lld defined twice in $Nodes",
                            P->path, section_line, P->ntag[i].tag);
    double *x = sp_malloc((size_t)(P->nn ? P->nn : 1) * 3 * sizeof(double));
    if (!x)
        return sp_error(P->ctx, SPROUT_ENOMEM, "%s: out of memory", P->path);
    for (int i = 0; i < P->nn; i++)
        memcpy(x + 3 * i, P->nx + 3 * P->ntag[i].idx, 3 * sizeof(double));
    free(P->nx);
    P->nx = x;
    P->capn = P->nn;
    P->have_nodes = 1;
    return SPROUT_OK;
}

static int read_nodes(parser *P)
{
    long section_line = P->line, n;
    int rc;
    if (P->have_nodes)
        return sp_error(P->ctx, SPROUT_EPARSE, "%s:%ld: a second $Nodes section", P->path,
                        P->line);
    rc = need_line(P, "$Nodes");
    if (rc)
        return rc;
    if (!P->v4) {
        rc = get_count(P, "number of nodes", 8, &n); /* t x y z */
        if (!rc)
            rc = end_of_line(P);
        for (long i = 0; !rc && i < n; i++) {
            long long tag;
            rc = need_line(P, "$Nodes");
            if (!rc)
                rc = get_ll(P, &tag);
            if (!rc)
                rc = add_node(P, tag);
            if (!rc)
                rc = read_coords(P, P->nn - 1, 1);
        }
    } else {
        long nblocks;
        long long total, minmax;
        rc = get_count(P, "number of node blocks", 8, &nblocks); /* d t p n */
        if (!rc)
            rc = get_count(P, "number of nodes", 8, &n); /* t, x y z */
        if (!rc)
            rc = get_ll(P, &minmax);
        if (!rc)
            rc = get_ll(P, &minmax);
        total = 0;
        for (long b = 0; !rc && b < nblocks; b++) {
            long dim, etag, param, nb;
            rc = need_line(P, "$Nodes");
            if (!rc)
                rc = get_int(P, 0, 3, "entity dimension", &dim);
            if (!rc)
                rc = get_int(P, LONG_MIN, LONG_MAX, "entity tag", &etag);
            if (!rc)
                rc = get_int(P, 0, 1, "parametric flag", &param);
            if (!rc)
                rc = get_count(P, "number of nodes in block", 8, &nb);
            if (rc)
                break;
            int first = P->nn;
            for (long i = 0; !rc && i < nb; i++) {
                long long tag;
                rc = need_line(P, "$Nodes");
                if (!rc)
                    rc = get_ll(P, &tag);
                if (!rc)
                    rc = add_node(P, tag);
            }
            for (long i = 0; !rc && i < nb; i++) {
                rc = need_line(P, "$Nodes");
                if (!rc)
                    rc = read_coords(P, first + (int)i, !param);
            }
            total += nb;
        }
        if (!rc && total != n)
            rc = sp_error(P->ctx, SPROUT_EPARSE,
                          "%s:%ld: $Nodes declares %ld nodes but its blocks hold %lld",
                          P->path, section_line + 1, n, total);
    }
    if (!rc)
        rc = expect_end(P, "Nodes");
    if (!rc)
        rc = finish_nodes(P, section_line);
    return rc;
}

/* One element whose node tags start at the cursor. phys: its physical tags. */
static int add_element(parser *P, long long etag, long type, int dim, const long *phys,
                       int nphys)
{
    int ids[128], n = 0, want_dim, want = elem_info(type, &want_dim);
    int rc = SPROUT_OK;
    for (;;) {
        const char *s;
        char *save = P->p;
        if (next_token(P, &s) == 0)
            break;
        P->p = save;
        long long tag;
        if (n == (int)(sizeof ids / sizeof ids[0]))
            return sp_error(P->ctx, SPROUT_EPARSE, "%s:%ld: element tag %lld has too many nodes",
                            P->path, P->line, etag);
        rc = get_ll(P, &tag);
        if (!rc)
            rc = node_id(P, tag, &ids[n++]);
        if (rc)
            return rc;
    }
    if (want >= 0 && n != want)
        return sp_error(P->ctx, SPROUT_EPARSE,
                        "%s:%ld: element tag %lld of type %ld has %d nodes, expected %d",
                        P->path, P->line, etag, type, n, want);
    if (n == 0)
        return sp_error(P->ctx, SPROUT_EPARSE, "%s:%ld: element tag %lld has no nodes",
                        P->path, P->line, etag);
    int tet = -1;
    if (P->surface && dim == 3)
        return sp_error(P->ctx, SPROUT_EMESH,
                        "%s:%ld: element tag %lld is a volume element (type %ld): a surface mesh "
                        "to extrude holds triangles (type 2), points and lines only",
                        P->path, P->line, etag, type);
    if (P->surface && dim == 2 && type != 2)
        return sp_error(P->ctx, SPROUT_EMESH,
                        "%s:%ld: element tag %lld is a surface element of type %ld: only linear "
                        "triangles (type 2) are extruded",
                        P->path, P->line, etag, type);
    if (P->surface ? type == 2 : type == 4 || type == 6) {
        if (!P->surface && P->npe && P->npe != type)
            return sp_error(P->ctx, SPROUT_EMESH,
                            "%s:%ld: element tag %lld is a %s, but the file's first volume "
                            "element was a %s: sprout meshes are all tetrahedra or all prisms",
                            P->path, P->line, etag, type == 4 ? "tetrahedron" : "prism",
                            P->npe == 4 ? "tetrahedron" : "prism");
        P->npe = type == 2 ? 3 : (int)type;
        if (P->nt == INT_MAX / 6)
            return sp_error(P->ctx, SPROUT_EPARSE, "%s:%ld: too many volume elements", P->path,
                            P->line);
        rc = grow(P, &P->tconn, &P->capt, P->npe * (P->nt + 1), sizeof(int));
        if (!rc)
            rc = grow(P, &P->tline, &P->captl, P->nt + 1, sizeof(long));
        if (!rc)
            rc = grow(P, &P->ttag, &P->captt, P->nt + 1, sizeof(long long));
        if (rc)
            return rc;
        memcpy(P->tconn + P->npe * P->nt, ids, (size_t)P->npe * sizeof(int));
        P->tline[P->nt] = P->line;
        P->ttag[P->nt] = etag;
        tet = P->nt++;
    } else if (type == 11) {
        P->n_tet10++;
    } else if (dim == 3) {
        P->n_other3d++;
    }
    if (dim < 0)
        return SPROUT_OK; /* unknown type in a 2.2 file: no dimension, no group */
    for (int k = 0; k < nphys; k++) {
        group *g;
        rc = find_group(P, dim, phys[k], &g);
        if (!rc)
            rc = group_add(P, g, ids, n);
        if (!rc && tet >= 0 && dim == P->edim) {
            rc = add_members(P, 1);
            if (!rc)
                rc = grow(P, &g->t, &g->capt, g->nt + 1, sizeof(int));
            if (!rc)
                g->t[g->nt++] = tet;
        }
        if (rc)
            return rc;
    }
    return SPROUT_OK;
}

static int read_elements(parser *P)
{
    long n;
    int rc;
    if (!P->have_nodes)
        return sp_error(P->ctx, SPROUT_EPARSE, "%s:%ld: $Elements before $Nodes", P->path,
                        P->line);
    if (P->have_elements)
        return sp_error(P->ctx, SPROUT_EPARSE, "%s:%ld: a second $Elements section", P->path,
                        P->line);
    rc = need_line(P, "$Elements");
    if (rc)
        return rc;
    if (!P->v4) {
        rc = get_count(P, "number of elements", 8, &n); /* tag type ntags node */
        if (!rc)
            rc = end_of_line(P);
        for (long i = 0; !rc && i < n; i++) {
            long long etag;
            long type, ntags, phys = 0, t;
            rc = need_line(P, "$Elements");
            if (!rc)
                rc = get_ll(P, &etag);
            if (!rc)
                rc = get_int(P, 1, INT_MAX, "element type", &type);
            if (!rc)
                rc = get_int(P, 0, 1000, "number of tags", &ntags);
            for (long k = 0; !rc && k < ntags; k++) {
                rc = get_int(P, LONG_MIN, LONG_MAX, "element tag", &t);
                if (k == 0)
                    phys = t;
            }
            int dim;
            elem_info(type, &dim);
            if (!rc)
                rc = add_element(P, etag, type, dim, &phys, phys != 0);
        }
    } else {
        long nblocks;
        long long total = 0, minmax;
        long section_line = P->line;
        rc = get_count(P, "number of element blocks", 8, &nblocks); /* d t type n */
        if (!rc)
            rc = get_count(P, "number of elements", 4, &n); /* tag node */
        if (!rc)
            rc = get_ll(P, &minmax);
        if (!rc)
            rc = get_ll(P, &minmax);
        for (long b = 0; !rc && b < nblocks; b++) {
            long dim, etag, type, nb;
            rc = need_line(P, "$Elements");
            if (!rc)
                rc = get_int(P, 0, 3, "entity dimension", &dim);
            if (!rc)
                rc = get_int(P, LONG_MIN, LONG_MAX, "entity tag", &etag);
            if (!rc)
                rc = get_int(P, 1, INT_MAX, "element type", &type);
            if (!rc)
                rc = get_count(P, "number of elements in block", 4, &nb);
            if (rc)
                break;
            const entity *e = find_entity(P, (int)dim, etag);
            for (long i = 0; !rc && i < nb; i++) {
                long long tag;
                rc = need_line(P, "$Elements");
                if (!rc)
                    rc = get_ll(P, &tag);
                if (!rc)
                    rc = add_element(P, tag, type, (int)dim, e ? e->phys : NULL,
                                     e ? e->nphys : 0);
            }
            total += nb;
        }
        if (!rc && total != n)
            rc = sp_error(P->ctx, SPROUT_EPARSE,
                          "%s:%ld: $Elements declares %ld elements but its blocks hold %lld",
                          P->path, section_line, n, total);
    }
    if (!rc)
        rc = expect_end(P, "Elements");
    P->have_elements = 1;
    return rc;
}

/* Skip an unknown section up to its $End line. */
static int skip_section(parser *P, const char *name, size_t len)
{
    char sec[72], end[80];
    snprintf(sec, sizeof sec, "%.*s", (int)(len > 64 ? 64 : len), name);
    snprintf(end, sizeof end, "$End%s", sec + 1);
    for (;;) {
        int rc = need_line(P, sec);
        if (rc)
            return rc;
        const char *s;
        size_t n = next_token(P, &s);
        if (n == strlen(end) && !strncmp(s, end, n))
            return SPROUT_OK;
    }
}

static int read_format(parser *P)
{
    int rc;
    for (;;) {
        rc = read_line(P);
        if (rc < 0)
            return rc;
        if (rc == 0)
            return sp_error(P->ctx, SPROUT_EPARSE, "%s: empty file (expected $MeshFormat)",
                            P->path);
        if (!is_blank(P->buf))
            break;
    }
    const char *s;
    size_t n = next_token(P, &s);
    if (n != 11 || strncmp(s, "$MeshFormat", 11))
        return sp_error(P->ctx, SPROUT_EPARSE, "%s:%ld: expected $MeshFormat, got '%.40s' "
                        "(not a Gmsh .msh file?)", P->path, P->line, s);
    rc = need_line(P, "$MeshFormat");
    if (rc)
        return rc;
    /* the line is exactly "version file-type data-size" */
    n = next_token(P, &s);
    if ((n == 3 && !strncmp(s, "4.1", 3)))
        P->v4 = 1;
    else if (n == 3 && !strncmp(s, "2.2", 3))
        P->v4 = 0;
    else
        return sp_error(P->ctx, SPROUT_EPARSE,
                        "%s:%ld: unsupported .msh version '%.*s' (sprout reads ASCII 2.2 and 4.1)",
                        P->path, P->line, (int)(n > 20 ? 20 : n), s);
    long ftype, dsize;
    rc = get_int(P, 0, INT_MAX, "file type", &ftype);
    if (!rc && ftype != 0)
        return sp_error(P->ctx, SPROUT_EPARSE,
                        "%s:%ld: binary .msh files are not supported; save as ASCII "
                        "(gmsh option Mesh.Binary=0)", P->path, P->line);
    if (!rc)
        rc = get_int(P, 0, INT_MAX, "data size", &dsize);
    if (!rc && dsize != 8)
        return sp_error(P->ctx, SPROUT_EPARSE, "%s:%ld: data size %ld in $MeshFormat, expected 8",
                        P->path, P->line, dsize);
    if (!rc)
        rc = end_of_line(P);
    if (rc)
        return rc;
    return expect_end(P, "MeshFormat");
}

/* ------------------------------------------------------------ the mesh */

static int cmp_int(const void *a, const void *b)
{
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

static int cmp_group(const void *a, const void *b)
{
    const group *x = a, *y = b;
    if (x->dim != y->dim)
        return x->dim - y->dim;
    return (x->tag > y->tag) - (x->tag < y->tag);
}

/* An element's sorted nodes (-1 after a tetrahedron's four) and its index
 * in tconn, to find repeats. */
typedef struct { int k[6], i; } tetkey;

static int cmp_tetkey(const void *a, const void *b)
{
    const tetkey *x = a, *y = b;
    for (int j = 0; j < 6; j++)
        if (x->k[j] != y->k[j])
            return x->k[j] < y->k[j] ? -1 : 1;
    return (x->i > y->i) - (x->i < y->i);
}

/* uniq[i]: the sprout element of tetrahedron i of the file. Tetrahedra with
 * the same four nodes are one element, numbered in order of first listing;
 * *ne receives the number of elements. */
static int merge_repeated_tets(parser *P, int *uniq, int *ne)
{
    tetkey *key = sp_malloc((size_t)P->nt * sizeof *key);
    if (!key)
        return sp_error(P->ctx, SPROUT_ENOMEM, "%s: out of memory", P->path);
    for (int i = 0; i < P->nt; i++) {
        int *k = key[i].k, npe = P->npe;
        for (int j = npe; j < 6; j++)
            k[j] = -1;
        memcpy(k, P->tconn + npe * i, (size_t)npe * sizeof(int));
        for (int a = 1; a < npe; a++) /* insertion sort of 3, 4 or 6 */
            for (int b = a; b > 0 && k[b - 1] > k[b]; b--) {
                int t = k[b];
                k[b] = k[b - 1];
                k[b - 1] = t;
            }
        key[i].i = i;
    }
    qsort(key, (size_t)P->nt, sizeof *key, cmp_tetkey);
    /* uniq[i] first holds the first listing of i's nodes (<= i) */
    for (int j = 0; j < P->nt; j++)
        uniq[key[j].i] = j > 0 && !memcmp(key[j].k, key[j - 1].k, sizeof key[j].k)
                             ? uniq[key[j - 1].i] : key[j].i;
    free(key);
    int n = 0;
    for (int i = 0; i < P->nt; i++)
        uniq[i] = uniq[i] == i ? n++ : uniq[uniq[i]];
    if (n < P->nt)
        sp_log(P->ctx, "%s: %d repeated listings of %s (elements in several "
               "physical groups) merged", P->path, P->nt - n,
               P->surface ? "triangles" : P->npe == 6 ? "prisms" : "tetrahedra");
    *ne = n;
    return SPROUT_OK;
}

/* Named physical groups that no element belongs to still become (empty)
 * sets, so a model can rely on the name. */
static int add_named_groups(parser *P)
{
    for (int i = 0; i < P->nnames; i++) {
        group *g;
        int rc = find_group(P, P->names[i].dim, P->names[i].tag, &g);
        if (rc)
            return rc;
    }
    return SPROUT_OK;
}

/* Each group's name: its first non-empty entry in $PhysicalNames, else
 * "physical_<tag>". Run once the groups array no longer moves. */
static void name_groups(parser *P)
{
    for (int i = 0; i < P->ngroups; i++) {
        group *g = &P->groups[i];
        int k = keymap_get(&P->nmap, g->dim, g->tag);
        if (k >= 0) {
            g->name = P->names[k].name;
        } else {
            snprintf(g->gen, sizeof g->gen, "physical_%ld", g->tag);
            g->name = g->gen;
        }
    }
}

/* sid[gi]: the set group gi goes into, groups of one name sharing a set,
 * sets numbered by first appearance (groups with only3 and dimension other
 * than 3 get -1). *nsets receives the count. Names are hashed (FNV-1a). */
static int set_ids(parser *P, int only3, int *sid, int *nsets)
{
    size_t cap = 16;
    while (cap < 2 * (size_t)P->ngroups)
        cap *= 2;
    int *slot = sp_malloc(cap * sizeof *slot);
    if (!slot)
        return sp_error(P->ctx, SPROUT_ENOMEM, "%s: out of memory", P->path);
    for (size_t i = 0; i < cap; i++)
        slot[i] = -1;
    int n = 0;
    for (int gi = 0; gi < P->ngroups; gi++) {
        sid[gi] = -1;
        if (only3 && P->groups[gi].dim != P->edim)
            continue;
        const char *name = P->groups[gi].name;
        unsigned long long h = 1469598103934665603ULL;
        for (const unsigned char *c = (const unsigned char *)name; *c; c++)
            h = (h ^ *c) * 1099511628211ULL;
        size_t i = (size_t)h & (cap - 1);
        /* slot holds the first group of each name */
        while (slot[i] >= 0 && strcmp(P->groups[slot[i]].name, name))
            i = (i + 1) & (cap - 1);
        if (slot[i] < 0) {
            slot[i] = gi;
            sid[gi] = n++;
        } else {
            sid[gi] = sid[slot[i]];
        }
    }
    free(slot);
    *nsets = n;
    return SPROUT_OK;
}

/* The named sets of the mesh: vertex sets from every group (elements'
 * kept vertices, sorted and unique), element sets from volume groups. */
static int add_sets(parser *P, sprout_mesh *m, const int *newid, const int *uniq, int elements)
{
    int nsets = 0, rc;
    int *sid = sp_malloc(((size_t)P->ngroups + 1) * sizeof *sid);
    if (!sid)
        return sp_error(P->ctx, SPROUT_ENOMEM, "%s: out of memory", P->path);
    rc = set_ids(P, elements, sid, &nsets);
    size_t *start = NULL;
    int *first = NULL, *all = NULL;
    if (rc)
        goto done;
    start = sp_calloc((size_t)nsets + 1, sizeof *start);
    first = sp_malloc(((size_t)nsets + 1) * sizeof *first);
    if (!start || !first)
        goto nomem;
    for (int gi = P->ngroups - 1; gi >= 0; gi--)
        if (sid[gi] >= 0) {
            first[sid[gi]] = gi;
            start[sid[gi] + 1] += (size_t)(elements ? P->groups[gi].nt
                                                     : P->groups[gi].n * (P->layer_nv ? 2 : 1));
        }
    for (int s = 0; s < nsets; s++)
        start[s + 1] += start[s];
    all = sp_malloc((start[nsets] ? start[nsets] : 1) * sizeof *all);
    size_t *fill = sp_malloc(((size_t)nsets + 1) * sizeof *fill);
    if (!all || !fill) {
        free(fill);
        goto nomem;
    }
    memcpy(fill, start, (size_t)nsets * sizeof *fill);
    for (int gi = 0; gi < P->ngroups; gi++) {
        const group *g = &P->groups[gi];
        if (sid[gi] < 0)
            continue;
        size_t *f = &fill[sid[gi]];
        if (elements)
            for (int k = 0; k < g->nt; k++)
                all[(*f)++] = uniq[g->t[k]];
        else
            for (int k = 0; k < g->n; k++)
                if (newid[g->v[k]] >= 0) {
                    all[(*f)++] = newid[g->v[k]];
                    if (P->layer_nv)
                        all[(*f)++] = newid[g->v[k]] + P->layer_nv;
                }
    }
    for (int s = 0; !rc && s < nsets; s++) {
        int *v = all + start[s];
        int n = (int)(fill[s] - start[s]);
        const char *name = P->groups[first[s]].name;
        if (elements) {
            rc = sp_mesh_add_element_set(P->ctx, m, name, n, v); /* sorts, drops repeats */
            continue;
        }
        qsort(v, (size_t)n, sizeof(int), cmp_int);
        int u = 0;
        for (int k = 0; k < n; k++)
            if (u == 0 || v[k] != v[u - 1])
                v[u++] = v[k];
        rc = sp_mesh_add_set(P->ctx, m, name, u, v);
    }
    free(fill);
    goto done;
nomem:
    rc = sp_error(P->ctx, SPROUT_ENOMEM, "%s: out of memory", P->path);
done:
    free(sid);
    free(start);
    free(first);
    free(all);
    return rc;
}

/* The physical groups of the file become the mesh's sets: named, sorted,
 * then vertex sets and element sets. */
static int add_groups(parser *P, sprout_mesh *m, const int *newid, const int *uniq)
{
    int rc = add_named_groups(P);
    if (rc)
        return rc;
    if (P->ngroups > 1) /* (groups is NULL when there are none) */
        qsort(P->groups, (size_t)P->ngroups, sizeof(group), cmp_group);
    name_groups(P);
    rc = add_sets(P, m, newid, uniq, 0);
    return rc ? rc : add_sets(P, m, newid, uniq, 1);
}

/* Prefix the validation message with the file and the line of the first
 * element it names, and add the element and node tags. */
static void report_fault(parser *P, const sp_mesh_fault *f, const int *listing,
                         const int *newid)
{
    char msg[sizeof P->ctx->errmsg], where[200] = "";
    int code = P->ctx->errcode;
    snprintf(msg, sizeof msg, "%s", P->ctx->errmsg);
    size_t w = 0;
    for (int k = 0; k < 2; k++)
        if (f->elem[k] >= 0) {
            int e = listing[f->elem[k]];
            w += (size_t)snprintf(where + w, sizeof where - w, "%selement %d is element tag "
                                  "%lld at line %ld", w ? ", " : "", f->elem[k], P->ttag[e],
                                  P->tline[e]);
        }
    if (f->vert >= 0)
        for (int i = 0; i < P->nn; i++)
            if (newid[i] == f->vert) {
                snprintf(where + w, sizeof where - w, "%svertex %d is node tag %lld",
                         w ? ", " : "", f->vert, P->ntag[i].tag);
                break;
            }
    if (f->elem[0] >= 0)
        sp_error(P->ctx, code, "%s:%ld: %s (%s)", P->path, P->tline[listing[f->elem[0]]], msg,
                 where);
    else
        sp_error(P->ctx, code, "%s: %s%s%s%s", P->path, msg, *where ? " (" : "", where,
                 *where ? ")" : "");
}

static int build(parser *P, sprout_mesh **out)
{
    sprout_mesh *m = NULL;
    int *newid = NULL, *conn = NULL, *uniq = NULL, *listing = NULL;
    double *x = NULL;
    int rc = SPROUT_OK, nv = 0, ne = 0;

    if (P->nt == 0) {
        if (P->n_tet10)
            rc = sp_error(P->ctx, SPROUT_EMESH,
                          "%s: no tetrahedra (element type 4); found %ld second-order "
                          "tetrahedra (type 11): export a first-order mesh", P->path,
                          P->n_tet10);
        else
            rc = sp_error(P->ctx, SPROUT_EMESH,
                          "%s: no tetrahedra (element type 4) or prisms (type 6)%s",
                          P->path, P->n_other3d ? "; other volume elements are not supported" : "");
        goto done;
    }
    if (P->n_other3d || P->n_tet10)
        sp_log(P->ctx, "%s: ignored %ld volume elements that are not linear tetrahedra",
               P->path, P->n_other3d + P->n_tet10);

    newid = sp_malloc((size_t)P->nn * sizeof(int));
    if (!newid)
        goto nomem;
    for (int i = 0; i < P->nn; i++)
        newid[i] = -1;
    const int npe = P->npe, type = npe == 6 ? SPROUT_P6 : SPROUT_T4;
    for (int i = 0; i < npe * P->nt; i++)
        newid[P->tconn[i]] = 0;
    for (int i = 0; i < P->nn; i++)
        if (newid[i] == 0)
            newid[i] = nv++;

    /* check every tetrahedron here, so the message can name the line */
    for (int e = 0; e < P->nt; e++) {
        const int *t = P->tconn + npe * e;
        double vol = sp_element_volume_of(type, P->nx, t);
        if (vol > 0)
            continue;
        if (type == SPROUT_P6) {
            rc = sp_error(P->ctx, SPROUT_EMESH,
                          "%s:%ld: prism %d (element tag %lld) is inverted or degenerate (its "
                          "Jacobian determinant is %g <= 0 at a node or quadrature point)",
                          P->path, P->tline[e], e, P->ttag[e], vol);
            goto done;
        }
        if (vol < 0)
            rc = sp_error(P->ctx, SPROUT_EMESH,
                          "%s:%ld: tetrahedron %d (element tag %lld) has negative volume %g "
                          "(inverted: swap two of its nodes)", P->path, P->tline[e], e,
                          P->ttag[e], vol);
        else
            rc = sp_error(P->ctx, SPROUT_EMESH,
                          "%s:%ld: tetrahedron %d (element tag %lld) is degenerate (zero volume)",
                          P->path, P->tline[e], e, P->ttag[e]);
        goto done;
    }

    uniq = sp_malloc((size_t)P->nt * sizeof(int));
    if (!uniq)
        goto nomem;
    rc = merge_repeated_tets(P, uniq, &ne);
    if (rc)
        goto done;
    x = sp_malloc((size_t)nv * 3 * sizeof(double));
    conn = sp_malloc((size_t)ne * npe * sizeof(int));
    listing = sp_malloc((size_t)ne * sizeof(int));
    if (!x || !conn || !listing)
        goto nomem;
    for (int i = 0; i < P->nn; i++)
        if (newid[i] >= 0)
            memcpy(x + 3 * newid[i], P->nx + 3 * i, 3 * sizeof(double));
    for (int e = 0, u = 0; e < P->nt; e++) {
        if (uniq[e] != u)
            continue; /* a repeated listing of an earlier element */
        for (int k = 0; k < npe; k++)
            conn[npe * u + k] = newid[P->tconn[npe * e + k]];
        listing[u++] = e;
    }
    /* validated here too (sp_mesh_create does it again), so the message can
     * name lines and tags */
    sp_mesh_fault fault;
    rc = sp_mesh_validate(P->ctx, type, nv, x, ne, conn, &fault);
    if (rc) {
        report_fault(P, &fault, listing, newid);
        goto done;
    }
    rc = sp_mesh_create(P->ctx, type, nv, x, ne, conn, &m);
    x = NULL;
    conn = NULL; /* owned (or freed) by sp_mesh_create */
    if (rc) {
        char msg[sizeof P->ctx->errmsg];
        snprintf(msg, sizeof msg, "%s", P->ctx->errmsg);
        rc = sp_error(P->ctx, rc, "%s: %s", P->path, msg);
        goto done;
    }

    if ((rc = add_groups(P, m, newid, uniq)))
        goto done;
    *out = m;
    m = NULL;
    goto done;

nomem:
    rc = sp_error(P->ctx, SPROUT_ENOMEM, "%s: out of memory", P->path);
done:
    sprout_mesh_destroy(&m);
    free(newid);
    free(conn);
    free(x);
    free(uniq);
    free(listing);
    return rc;
}

/* The triangles of a surface file extruded into one layer of prisms:
 * prism i stands on the i-th distinct triangle, bottom vertex i is the
 * i-th node kept (in tag order), the top one nv + i. */
static int build_surface(parser *P, double thickness, sprout_mesh **out)
{
    sprout_mesh *m = NULL;
    int *newid = NULL, *conn = NULL, *uniq = NULL, *listing = NULL;
    double *x = NULL;
    int rc = SPROUT_OK, nv = 0, ne = 0;
    if (P->nt == 0) {
        rc = sp_error(P->ctx, SPROUT_EMESH, "%s: no triangles (element type 2) to extrude",
                      P->path);
        goto done;
    }
    newid = sp_malloc((size_t)P->nn * sizeof(int));
    if (!newid)
        goto nomem;
    for (int i = 0; i < P->nn; i++)
        newid[i] = -1;
    for (int i = 0; i < 3 * P->nt; i++)
        newid[P->tconn[i]] = 0;
    for (int i = 0; i < P->nn; i++)
        if (newid[i] == 0)
            newid[i] = nv++;
    /* a triangle of zero area has no normal to extrude along */
    for (int e = 0; e < P->nt; e++) {
        const int *t = P->tconn + 3 * e;
        const double *a = P->nx + 3 * t[0], *b = P->nx + 3 * t[1], *c = P->nx + 3 * t[2];
        double u[3], v[3];
        for (int k = 0; k < 3; k++) {
            u[k] = b[k] - a[k];
            v[k] = c[k] - a[k];
        }
        double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                       u[0] * v[1] - u[1] * v[0]};
        if (!(n[0] * n[0] + n[1] * n[1] + n[2] * n[2] > 0)) {
            rc = sp_error(P->ctx, SPROUT_EMESH,
                          "%s:%ld: triangle %d (element tag %lld) is degenerate (zero area)",
                          P->path, P->tline[e], e, P->ttag[e]);
            goto done;
        }
    }
    uniq = sp_malloc((size_t)P->nt * sizeof(int));
    if (!uniq)
        goto nomem;
    rc = merge_repeated_tets(P, uniq, &ne);
    if (rc)
        goto done;
    x = sp_malloc((size_t)nv * 3 * sizeof(double));
    conn = sp_malloc((size_t)ne * 3 * sizeof(int));
    listing = sp_malloc((size_t)ne * sizeof(int));
    if (!x || !conn || !listing)
        goto nomem;
    for (int i = 0; i < P->nn; i++)
        if (newid[i] >= 0)
            memcpy(x + 3 * newid[i], P->nx + 3 * i, 3 * sizeof(double));
    for (int e = 0, u = 0; e < P->nt; e++) {
        if (uniq[e] != u)
            continue;
        for (int k = 0; k < 3; k++)
            conn[3 * u + k] = newid[P->tconn[3 * e + k]];
        listing[u++] = e;
    }
    sp_mesh_fault fault;
    rc = sp_mesh_extrude_at(P->ctx, "extrude", nv, x, ne, conn, thickness, &fault, &m);
    if (rc) {
        if (fault.vert >= nv)
            fault.vert -= nv; /* the top vertex above it: name the node */
        report_fault(P, &fault, listing, newid);
        goto done;
    }
    P->layer_nv = nv;
    if ((rc = add_groups(P, m, newid, uniq)))
        goto done;
    *out = m;
    m = NULL;
    goto done;
nomem:
    rc = sp_error(P->ctx, SPROUT_ENOMEM, "%s: out of memory", P->path);
done:
    sprout_mesh_destroy(&m);
    free(newid);
    free(conn);
    free(x);
    free(uniq);
    free(listing);
    return rc;
}

static int read_msh(sprout_ctx *ctx, const char *path, int surface, double thickness,
                    sprout_mesh **out)
{
    parser P;
    memset(&P, 0, sizeof P);
    P.ctx = ctx;
    P.path = path;
    P.surface = surface;
    P.edim = surface ? 2 : 3;
    int rc;

    P.f = fopen(path, "r");
    if (!P.f) {
        rc = sp_error(ctx, SPROUT_EIO, "%s: cannot open: %s", path, strerror(errno));
        goto done;
    }
    /* the size bounds every count in the file; unknown (a pipe): no bound */
    P.fsize = -1;
    if (fseek(P.f, 0, SEEK_END) == 0) {
        long sz = ftell(P.f);
        if (sz >= 0 && fseek(P.f, 0, SEEK_SET) == 0)
            P.fsize = sz;
        else
            clearerr(P.f);
    }
    rc = read_format(&P);
    while (!rc) {
        int r = read_line(&P);
        if (r <= 0) {
            rc = r;
            break;
        }
        if (is_blank(P.buf))
            continue;
        const char *s;
        size_t n = next_token(&P, &s);
        if (s[0] != '$') {
            rc = sp_error(ctx, SPROUT_EPARSE, "%s:%ld: expected a section such as $Nodes, "
                          "got '%.40s'", path, P.line, s);
        } else if (n == 6 && !strncmp(s, "$Nodes", 6)) {
            rc = read_nodes(&P);
        } else if (n == 9 && !strncmp(s, "$Elements", 9)) {
            rc = read_elements(&P);
        } else if (n == 14 && !strncmp(s, "$PhysicalNames", 14)) {
            rc = read_physical_names(&P);
        } else if (n == 9 && !strncmp(s, "$Entities", 9) && P.v4) {
            rc = read_entities(&P);
        } else if (n > 4 && !strncmp(s, "$End", 4)) {
            rc = sp_error(ctx, SPROUT_EPARSE, "%s:%ld: unexpected '%.40s'", path, P.line, s);
        } else {
            rc = skip_section(&P, s, n);
        }
    }
    if (!rc && !P.have_nodes)
        rc = sp_error(ctx, SPROUT_EPARSE, "%s: no $Nodes section", path);
    if (!rc && !P.have_elements)
        rc = sp_error(ctx, SPROUT_EPARSE, "%s: no $Elements section", path);
    if (!rc)
        rc = surface ? build_surface(&P, thickness, out) : build(&P, out);

done:
    if (P.f)
        fclose(P.f);
    free(P.buf);
    free(P.ntag);
    free(P.nx);
    free(P.tconn);
    free(P.tline);
    free(P.ttag);
    for (int i = 0; i < P.ngroups; i++) {
        free(P.groups[i].v);
        free(P.groups[i].t);
    }
    free(P.groups);
    for (int i = 0; i < P.nnames; i++)
        free(P.names[i].name);
    free(P.names);
    for (int i = 0; i < P.nent; i++)
        free(P.ents[i].phys);
    free(P.ents);
    free(P.gmap.s);
    free(P.nmap.s);
    free(P.emap.s);
    return rc;
}

int sprout_mesh_read_msh(sprout_ctx *ctx, const char *path, sprout_mesh **out)
{
    if (out)
        *out = NULL;
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, path);
    SP_CHECK_PTR(ctx, out);
    if (!ctx)
        return SPROUT_EINVAL;
    if (!path || !out)
        return sp_error(ctx, SPROUT_EINVAL, "sprout_mesh_read_msh: NULL argument");
    *out = NULL;
    return read_msh(ctx, path, 0, 0, out);
}

int sprout_mesh_read_msh_surface(sprout_ctx *ctx, const char *path, double thickness,
                                 sprout_mesh **out)
{
    if (out)
        *out = NULL;
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, path);
    SP_CHECK_PTR(ctx, out);
    if (!(thickness > 0) || !isfinite(thickness))
        return sp_error(ctx, SPROUT_EINVAL,
                        "%s: extrude: thickness must be positive and finite (got %g)", path,
                        thickness);
    return read_msh(ctx, path, 1, thickness, out);
}

/* ------------------------------------------------------------- writing */

/* Gmsh ASCII 2.2 with the current positions (17 significant digits, so
 * the file reads back exactly), tetrahedra as element type 4 (prisms as
 * type 6), each named
 * vertex set as a physical group of points (type 15, dimension 0, tags 2..)
 * and each named element set as a physical group of dimension 3 (tags 1..)
 * on its tetrahedra. Format 2.2 gives an element one physical tag, so a
 * tetrahedron in several element sets is written once per set, the copies
 * consecutive and with the same nodes (as Gmsh itself writes 2.2), and the
 * reader merges them back into one element: the element order and every
 * element set read back exactly. A tetrahedron in no element set is written
 * once with physical tag 0 (no group). Reading back, a volume group also
 * gives the vertex set of its name its tetrahedra's vertices (the reader's
 * rule for every physical group), so a vertex set named like an element set
 * comes back as the union of the two. Written to path.tmp and renamed. */
int sprout_write_msh(sprout_ctx *ctx, const sprout_mesh *m, const char *path)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, m);
    SP_CHECK_PTR(ctx, path);
    const int npe = m->type, gtype = npe == SPROUT_P6 ? 6 : 4;
    char tmp[4096];
    if (snprintf(tmp, sizeof tmp, "%s.tmp", path) >= (int)sizeof tmp)
        return sp_error(ctx, SPROUT_EINVAL, "%s: path too long", path);
    /* cursor into each (sorted) element set while walking the elements */
    int *cur = sp_calloc((size_t)m->nesets + 1, sizeof *cur);
    if (!cur)
        return sp_error(ctx, SPROUT_ENOMEM, "%s: out of memory", path);
    long nel = 0;
    for (int s = 0; s < m->nsets; s++)
        nel += m->sets[s].n;
    for (int e = 0; e < m->ne; e++) {
        int k = 0;
        for (int s = 0; s < m->nesets; s++)
            if (cur[s] < m->esets[s].n && m->esets[s].verts[cur[s]] == e) {
                cur[s]++;
                k++;
            }
        nel += k ? k : 1;
    }
    FILE *f = fopen(tmp, "w");
    if (!f) {
        free(cur);
        return sp_error(ctx, SPROUT_EIO, "%s: cannot write: %s", path, strerror(errno));
    }
    fprintf(f, "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n");
    if (m->nsets || m->nesets) {
        fprintf(f, "$PhysicalNames\n%d\n", m->nsets + m->nesets);
        for (int s = 0; s < m->nsets; s++)
            fprintf(f, "0 %d \"%s\"\n", s + 2, m->sets[s].name);
        for (int s = 0; s < m->nesets; s++)
            fprintf(f, "3 %d \"%s\"\n", s + 1, m->esets[s].name);
        fprintf(f, "$EndPhysicalNames\n");
    }
    fprintf(f, "$Nodes\n%d\n", m->nv);
    for (int i = 0; i < m->nv; i++)
        fprintf(f, "%d %.17g %.17g %.17g\n", i + 1, m->x[3 * i], m->x[3 * i + 1], m->x[3 * i + 2]);
    fprintf(f, "$EndNodes\n$Elements\n%ld\n", nel);
    long tag = 1;
    memset(cur, 0, (size_t)m->nesets * sizeof *cur);
    for (int e = 0; e < m->ne; e++) {
        const int *c = &m->conn[(size_t)npe * e];
        int k = 0;
        for (int s = 0; s <= m->nesets; s++) {
            if (s < m->nesets) {
                if (!(cur[s] < m->esets[s].n && m->esets[s].verts[cur[s]] == e))
                    continue;
                cur[s]++;
                k++;
            } else if (k) {
                break;
            }
            /* in no element set: physical tag 0 */
            fprintf(f, "%ld %d 2 %d 1", tag++, gtype, s < m->nesets ? s + 1 : 0);
            for (int a = 0; a < npe; a++)
                fprintf(f, " %d", c[a] + 1);
            fputc('\n', f);
        }
    }
    for (int s = 0; s < m->nsets; s++)
        for (int k = 0; k < m->sets[s].n; k++, tag++)
            fprintf(f, "%ld 15 2 %d %d %d\n", tag, s + 2, s + 2, m->sets[s].verts[k] + 1);
    fprintf(f, "$EndElements\n");
    free(cur);
    int bad = ferror(f);
    bad |= fclose(f) != 0;
    if (bad || rename(tmp, path) != 0) {
        int err = errno;
        remove(tmp);
        return sp_error(ctx, SPROUT_EIO, "%s: write failed: %s", path, strerror(err));
    }
    return SPROUT_OK;
}

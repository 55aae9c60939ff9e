/*
 * checkpoint.c: the state file of a stage, NAME-NNNNNN.state beside the
 * stage's .vtu (format: docs/checkpoint.md). It holds every input of the
 * steps that follow: the mesh (positions, initial positions, connectivity,
 * every field with its flags and dynamics, residual strain, moduli, sets,
 * fixed axes, the last step's outputs, time and step number), the options
 * in force, the solver state that changes the bits of later answers (the
 * Galerkin history of the elastic solve, the automatic pins, and for each
 * stale preconditioner the inputs it was built from, so that the
 * deterministic setup rebuilds the same one), and the run loop's record.
 *
 * Layout: a 16-byte header, named typed sections of little-endian values,
 * a trailer with the body length and a CRC-32 of everything before it.
 * Written to NAME.state.tmp, fsync'd, renamed, the directory fsync'd.
 * Read whole and verified before anything is taken from it.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "checkpoint.h"
#include "diffusion.h"
#include "elasticity.h"
#include "element.h"
#include "memory.h"
#include "solver.h"

static const char MAGIC[8] = {'S', 'P', 'R', 'S', 'T', 'A', 'T', 'E'};
enum { T_F64 = 1, T_I32 = 2, T_U8 = 3, T_U64 = 4, T_F32 = 5 };
#define NAME_LEN 32
#define HEAD_LEN 16
#define SECT_LEN (NAME_LEN + 16)
#define TAIL_LEN 12

static size_t type_size(uint32_t t)
{
    return t == T_F64 || t == T_U64 ? 8 : t == T_I32 || t == T_F32 ? 4 : t == T_U8 ? 1 : 0;
}

static int host_le(void)
{
    const uint16_t one = 1;
    unsigned char b;
    memcpy(&b, &one, 1);
    return b == 1;
}

/* CRC-32 (IEEE 802.3, reflected 0xEDB88320), eight bytes per round */
typedef struct crc32 {
    uint32_t t[8][256];
    uint32_t c;
} crc32;

static void crc_init(crc32 *k)
{
    for (uint32_t i = 0; i < 256; i++) {
        uint32_t c = i;
        for (int j = 0; j < 8; j++)
            c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        k->t[0][i] = c;
    }
    for (int s = 1; s < 8; s++)
        for (int i = 0; i < 256; i++)
            k->t[s][i] = (k->t[s - 1][i] >> 8) ^ k->t[0][k->t[s - 1][i] & 0xff];
    k->c = 0xffffffffu;
}

static void crc_add(crc32 *k, const unsigned char *p, size_t n)
{
    uint32_t c = k->c;
    while (n >= 8) {
        uint32_t lo = c ^ ((uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 |
                           (uint32_t)p[3] << 24);
        c = k->t[7][lo & 0xff] ^ k->t[6][(lo >> 8) & 0xff] ^ k->t[5][(lo >> 16) & 0xff] ^
            k->t[4][lo >> 24] ^ k->t[3][p[4]] ^ k->t[2][p[5]] ^ k->t[1][p[6]] ^ k->t[0][p[7]];
        p += 8;
        n -= 8;
    }
    while (n--)
        c = k->t[0][(c ^ *p++) & 0xff] ^ (c >> 8);
    k->c = c;
}

static uint32_t crc_value(const crc32 *k) { return k->c ^ 0xffffffffu; }

int sp_file_hash(sprout_ctx *ctx, const char *path, unsigned long long *hash)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return sp_error(ctx, SPROUT_EIO, "%s: cannot read: %s", path, strerror(errno));
    uint64_t h = 0xcbf29ce484222325ULL;
    unsigned char buf[65536];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, f)) > 0)
        for (size_t i = 0; i < n; i++)
            h = (h ^ buf[i]) * 0x100000001b3ULL;
    int bad = ferror(f);
    fclose(f);
    if (bad)
        return sp_error(ctx, SPROUT_EIO, "%s: read error", path);
    *hash = h;
    return SPROUT_OK;
}

void sp_run_record_free(sp_run_record *r)
{
    free(r->name);
    free(r->model_path);
    for (int i = 0; i < r->nstages; i++)
        free(r->files ? r->files[i] : NULL);
    free(r->files);
    free(r->times);
    memset(r, 0, sizeof *r);
}

/* ------------------------------------------------------------- writing */

typedef struct writer {
    FILE *f;
    crc32 crc;
    uint64_t len;
    int err;
    unsigned char conv[8192]; /* byte-order conversion on big-endian hosts */
} writer;

static void w_raw(writer *w, const void *p, size_t n)
{
    if (w->err || n == 0)
        return;
    crc_add(&w->crc, p, n);
    if (fwrite(p, 1, n, w->f) != n)
        w->err = errno ? errno : EIO;
    w->len += n;
}

static void put_le(unsigned char *b, uint64_t v, size_t size)
{
    for (size_t i = 0; i < size; i++)
        b[i] = (unsigned char)(v >> (8 * i));
}

/* n values of `size` bytes in host order, written little-endian */
static void w_values(writer *w, const void *p, size_t n, size_t size)
{
    if (host_le() || size == 1) {
        w_raw(w, p, n * size);
        return;
    }
    const unsigned char *src = p;
    size_t per = sizeof w->conv / size;
    for (size_t i = 0; i < n; i += per) {
        size_t m = n - i < per ? n - i : per;
        for (size_t j = 0; j < m; j++) {
            uint64_t v = 0;
            if (size == 8)
                memcpy(&v, src + (i + j) * 8, 8);
            else {
                uint32_t u;
                memcpy(&u, src + (i + j) * 4, 4);
                v = u;
            }
            put_le(w->conv + j * size, v, size);
        }
        w_raw(w, w->conv, m * size);
    }
}

static void w_u32(writer *w, uint32_t v)
{
    unsigned char b[4];
    put_le(b, v, 4);
    w_raw(w, b, 4);
}

static void w_u64(writer *w, uint64_t v)
{
    unsigned char b[8];
    put_le(b, v, 8);
    w_raw(w, b, 8);
}

static void section(writer *w, const char *name, uint32_t type, size_t count, const void *data)
{
    char nm[NAME_LEN] = {0};
    snprintf(nm, sizeof nm, "%s", name);
    w_raw(w, nm, NAME_LEN);
    w_u32(w, type);
    w_u32(w, 0);
    w_u64(w, count);
    w_values(w, data, count, type_size(type));
}

static void text(writer *w, const char *name, const char *s)
{
    section(w, name, T_U8, strlen(s), s);
}

/* the sections of the element outputs, by enum sprout_output */
static const char *const OUT_SECTIONS[SP_NOUT_EL] = {"out.G",    "out.growth", "out.resid_rate",
                                                     "out.vort", "out.pol",    "out.pol2"};

static void write_mesh(writer *w, const sprout_mesh *m)
{
    size_t nv = (size_t)m->nv, ne = (size_t)m->ne, nq = (size_t)sp_element_nqp(m->type);
    int ints[8] = {m->type, m->nv, m->ne, (int)nq, m->nfields, m->nsets, m->nesets, m->step};
    double reals[2] = {m->t, m->initial_max_edge};
    char nm[NAME_LEN];
    section(w, "mesh.ints", T_I32, 8, ints);
    section(w, "mesh.reals", T_F64, 2, reals);
    section(w, "mesh.x", T_F64, 3 * nv, m->x);
    section(w, "mesh.x0", T_F64, 3 * nv, m->x0);
    section(w, "mesh.conn", T_I32, (size_t)m->type * ne, m->conn);
    section(w, "mesh.resid", T_F64, SP_RESID_N * nq * ne, m->resid);
    if (m->fixed)
        section(w, "mesh.fixed", T_U8, nv, m->fixed);
    if (m->young)
        section(w, "mesh.young", T_F64, ne, m->young);
    /* the element outputs as the mesh keeps them (floats, sp_out_width each) */
    for (int k = 0; k < SP_NOUT_EL; k++)
        if (m->out[k])
            section(w, OUT_SECTIONS[k], T_F32, (size_t)sp_out_width(k) * ne, m->out[k]);
    if (m->out_u)
        section(w, "out.u", T_F64, 3 * nv, m->out_u);
    for (int i = 0; i < m->nfields; i++) {
        const sp_field *f = &m->fields[i];
        double par[3] = {f->was_set, f->D, f->decay};
        snprintf(nm, sizeof nm, "field.%d.name", i);
        text(w, nm, f->name);
        snprintf(nm, sizeof nm, "field.%d.par", i);
        section(w, nm, T_F64, 3, par);
        snprintf(nm, sizeof nm, "field.%d.v", i);
        section(w, nm, T_F64, nv, f->v);
        if (f->prod) {
            snprintf(nm, sizeof nm, "field.%d.prod", i);
            section(w, nm, T_F64, nv, f->prod);
        }
        if (f->clamp) {
            snprintf(nm, sizeof nm, "field.%d.clamp", i);
            section(w, nm, T_U8, nv, f->clamp);
        }
    }
    for (int i = 0; i < m->nsets; i++) {
        snprintf(nm, sizeof nm, "vset.%d.name", i);
        text(w, nm, m->sets[i].name);
        snprintf(nm, sizeof nm, "vset.%d", i);
        section(w, nm, T_I32, (size_t)m->sets[i].n, m->sets[i].verts);
    }
    for (int i = 0; i < m->nesets; i++) {
        snprintf(nm, sizeof nm, "eset.%d.name", i);
        text(w, nm, m->esets[i].name);
        snprintf(nm, sizeof nm, "eset.%d", i);
        section(w, nm, T_I32, (size_t)m->esets[i].n, m->esets[i].verts);
    }
}

static void write_pc(writer *w, const char *prefix, const sp_linsys *ls, const sprout_mesh *m)
{
    const sp_pc_inputs *in = NULL;
    int use_amg = 0, next = 0, valid = ls && sp_linsys_pc_state(ls, m, &in, &use_amg, &next);
    char nm[NAME_LEN];
    int ints[7] = {valid, use_amg, next, valid ? in->nv : 0, valid ? in->n : 0,
                   valid && in->pinned, valid && in->extra};
    snprintf(nm, sizeof nm, "%s.pc", prefix);
    section(w, nm, T_I32, 7, ints);
    if (!valid)
        return;
    snprintf(nm, sizeof nm, "%s.pc.param", prefix);
    section(w, nm, T_F64, 2, in->param);
    snprintf(nm, sizeof nm, "%s.pc.coords", prefix);
    section(w, nm, T_F64, 3 * (size_t)in->nv, in->coords);
    if (in->pinned) {
        snprintf(nm, sizeof nm, "%s.pc.pinned", prefix);
        section(w, nm, T_U8, (size_t)in->n, in->pinned);
    }
    if (in->extra) {
        snprintf(nm, sizeof nm, "%s.pc.extra", prefix);
        section(w, nm, T_F64, in->nextra, in->extra);
    }
}

static void write_solver(writer *w, const sprout_ctx *ctx, const sprout_mesh *m)
{
    const sp_solver *sv = ctx->solver;
    /* the pins and the increments are only used again while the topology
     * they were made for lasts; after a change the next step starts anew */
    int keyed = sv && sv->key_serial == m->serial && sv->key_topo == m->topo_version;
    int nhist = keyed && sv->n_prev == 3 * m->nv ? sv->nhist : 0;
    int ints[9] = {keyed, 0, 0, 0, 0, 0, 0, nhist, nhist ? sv->n_prev : 0};
    for (int k = 0; keyed && k < 6; k++)
        ints[1 + k] = sv->pins[k];
    section(w, "elastic.keys", T_I32, 9, ints);
    for (int j = 0; j < nhist; j++) {
        char nm[NAME_LEN];
        snprintf(nm, sizeof nm, "elastic.hist.%d", j);
        section(w, nm, T_F64, (size_t)sv->n_prev, sv->hist[j]);
    }
    write_pc(w, "elastic", sv ? sv->elastic : NULL, m);
    write_pc(w, "diffusion", sv ? sv->diffusion : NULL, m);
}

static void write_names(writer *w, const char *name, int n, char *const *s)
{
    size_t len = 0;
    for (int i = 0; i < n; i++)
        len += strlen(s[i]) + 1;
    char *buf = sp_malloc(len + 1), *p = buf;
    if (!buf) {
        w->err = ENOMEM;
        return;
    }
    for (int i = 0; i < n; i++) {
        size_t l = strlen(s[i]) + 1;
        memcpy(p, s[i], l);
        p += l;
    }
    section(w, name, T_U8, len, buf);
    free(buf);
}

static void write_options(writer *w, const sprout_ctx *ctx)
{
    char *names[SP_OPT_COUNT];
    const char *nm;
    for (int i = 0; i < SP_OPT_COUNT; i++)
        names[i] = sprout_option_info(i, &nm, NULL, NULL) ? (char *)nm : (char *)"";
    write_names(w, "options.names", SP_OPT_COUNT, names);
    section(w, "options", T_F64, SP_OPT_COUNT, ctx->opt.v);
}

static void write_run(writer *w, const sp_run_record *r)
{
    int ints[5] = {r->start_step, r->k, r->nstages, r->state_every, r->extent_k};
    section(w, "run.ints", T_I32, 5, ints);
    section(w, "run.extent_t", T_F64, 1, &r->extent_t);
    text(w, "run.name", r->name);
    if (r->model_path) {
        text(w, "run.model", r->model_path);
        uint64_t h = r->model_hash;
        section(w, "run.model_hash", T_U64, 1, &h);
    }
    section(w, "run.start_opts", T_F64, SP_OPT_COUNT, r->start_opts);
    section(w, "run.times", T_F64, (size_t)r->nstages, r->times);
    write_names(w, "run.files", r->nstages, r->files);
}

/* the rename is durable once the directory holding it is on disk */
static void sync_dir(const char *path)
{
    char dir[1024];
    const char *slash = strrchr(path, '/');
    size_t n = slash ? (size_t)(slash - path) : 1;
    if (n >= sizeof dir)
        return;
    memcpy(dir, slash ? path : ".", n);
    dir[n ? n : 1] = 0;
    if (slash == path)
        strcpy(dir, "/");
    int fd = open(dir, O_RDONLY);
    if (fd >= 0) {
        fsync(fd);
        close(fd);
    }
}

int sp_state_write(sprout_ctx *ctx, const sprout_mesh *m, const sp_run_record *run,
                   const char *path)
{
    size_t pl = strlen(path);
    char *tmp = sp_malloc(pl + 5);
    writer *w = sp_calloc(1, sizeof *w);
    if (!tmp || !w) {
        free(tmp);
        free(w);
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory writing %s", path);
    }
    memcpy(tmp, path, pl);
    memcpy(tmp + pl, ".tmp", 5);
    int rc = SPROUT_OK;
    if (!(w->f = fopen(tmp, "wb"))) {
        rc = sp_error(ctx, SPROUT_EIO, "%s: cannot write: %s", tmp, strerror(errno));
        goto done;
    }
    setvbuf(w->f, NULL, _IOFBF, 1 << 20);
    crc_init(&w->crc);
    w_raw(w, MAGIC, 8);
    w_u32(w, SP_STATE_VERSION);
    w_u32(w, 0);
    write_mesh(w, m);
    write_options(w, ctx);
    write_solver(w, ctx, m);
    if (run)
        write_run(w, run);
    w_u64(w, w->len);
    w_u32(w, crc_value(&w->crc));
    if (!w->err && fflush(w->f) != 0)
        w->err = errno ? errno : EIO;
    if (!w->err && fsync(fileno(w->f)) != 0)
        w->err = errno ? errno : EIO;
    if (fclose(w->f) != 0 && !w->err)
        w->err = errno ? errno : EIO;
    if (w->err) {
        rc = sp_error(ctx, w->err == ENOMEM ? SPROUT_ENOMEM : SPROUT_EIO, "%s: write failed: %s",
                      tmp, strerror(w->err));
        remove(tmp);
        goto done;
    }
    if (rename(tmp, path) != 0) {
        rc = sp_error(ctx, SPROUT_EIO, "%s: cannot rename to %s: %s", tmp, path, strerror(errno));
        remove(tmp);
        goto done;
    }
    sync_dir(path);
done:
    free(tmp);
    free(w);
    return rc;
}

/* ------------------------------------------------------------- reading */

typedef struct sect {
    char name[NAME_LEN + 1];
    uint32_t type;
    uint64_t count;
    const unsigned char *data;
} sect;

struct sp_state {
    char *path;
    unsigned char *buf;
    size_t size;
    int nsect;
    sect *s;
};

static uint64_t get_le(const unsigned char *b, size_t size)
{
    uint64_t v = 0;
    for (size_t i = 0; i < size; i++)
        v |= (uint64_t)b[i] << (8 * i);
    return v;
}

void sp_state_close(sp_state **ps)
{
    if (!ps || !*ps)
        return;
    free((*ps)->path);
    free((*ps)->buf);
    free((*ps)->s);
    free(*ps);
    *ps = NULL;
}

int sp_state_open(sprout_ctx *ctx, const char *path, sp_state **out)
{
    *out = NULL;
    int rc = SPROUT_OK;
    sp_state *st = sp_calloc(1, sizeof *st);
    FILE *f = fopen(path, "rb");
    if (!st || !(st->path = strdup(path))) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory reading %s", path);
        goto fail;
    }
    if (!f) {
        rc = sp_error(ctx, SPROUT_EIO, "%s: cannot read: %s", path, strerror(errno));
        goto fail;
    }
    if (fseek(f, 0, SEEK_END) != 0) {
        rc = sp_error(ctx, SPROUT_EIO, "%s: cannot read: %s", path, strerror(errno));
        goto fail;
    }
    long sz = ftell(f);
    rewind(f);
    if (sz < 0 || !(st->buf = sp_malloc((size_t)sz + 1))) {
        rc = sp_error(ctx, sz < 0 ? SPROUT_EIO : SPROUT_ENOMEM, "%s: cannot read its %ld bytes",
                      path, sz);
        goto fail;
    }
    st->size = (size_t)sz;
    if (fread(st->buf, 1, st->size, f) != st->size) {
        rc = sp_error(ctx, SPROUT_EIO, "%s: read error", path);
        goto fail;
    }
    const unsigned char *b = st->buf;
    if (st->size < 8 || memcmp(b, MAGIC, 8) != 0) {
        rc = sp_error(ctx, SPROUT_EPARSE, "%s: not a sprout state file (no SPRSTATE magic)", path);
        goto fail;
    }
    if (st->size < HEAD_LEN + TAIL_LEN) {
        rc = sp_error(ctx, SPROUT_EPARSE, "%s: truncated state file (%zu bytes)", path, st->size);
        goto fail;
    }
    uint32_t version = (uint32_t)get_le(b + 8, 4);
    if (version != SP_STATE_VERSION) {
        rc = sp_error(ctx, SPROUT_EPARSE,
                      "%s: state file version %u; this build of sprout reads version %d", path,
                      version, SP_STATE_VERSION);
        goto fail;
    }
    size_t body = st->size - TAIL_LEN;
    uint64_t len = get_le(b + body, 8);
    crc32 *crc = sp_malloc(sizeof *crc);
    if (!crc) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory reading %s", path);
        goto fail;
    }
    crc_init(crc);
    crc_add(crc, b, body + 8);
    uint32_t want = (uint32_t)get_le(b + body + 8, 4), got = crc_value(crc);
    free(crc);
    if (len != body || want != got) {
        rc = sp_error(ctx, SPROUT_EPARSE,
                      "%s: truncated or corrupt state file (%zu bytes; the trailer gives a body of "
                      "%llu bytes and CRC-32 %08x, the body has CRC-32 %08x)",
                      path, st->size, (unsigned long long)len, (unsigned)want, (unsigned)got);
        goto fail;
    }
    int cap = 0;
    for (size_t p = HEAD_LEN; p < body;) {
        if (body - p < SECT_LEN) {
            rc = sp_error(ctx, SPROUT_EPARSE, "%s: section header at byte %zu runs past the end",
                          path, p);
            goto fail;
        }
        if (st->nsect == cap) {
            cap = cap ? 2 * cap : 64;
            sect *ns = sp_realloc(st->s, (size_t)cap * sizeof *ns);
            if (!ns) {
                rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory reading %s", path);
                goto fail;
            }
            st->s = ns;
        }
        sect *s = &st->s[st->nsect];
        memcpy(s->name, b + p, NAME_LEN);
        s->name[NAME_LEN] = 0;
        s->type = (uint32_t)get_le(b + p + NAME_LEN, 4);
        s->count = get_le(b + p + NAME_LEN + 8, 8);
        size_t es = type_size(s->type);
        p += SECT_LEN;
        if (!es || s->count > (body - p) / es) {
            rc = sp_error(ctx, SPROUT_EPARSE,
                          "%s: section '%s' (type %u, %llu values) does not fit the file", path,
                          s->name, (unsigned)s->type, (unsigned long long)s->count);
            goto fail;
        }
        s->data = b + p;
        p += (size_t)s->count * es;
        st->nsect++;
    }
    fclose(f);
    *out = st;
    return SPROUT_OK;
fail:
    if (f)
        fclose(f);
    sp_state_close(&st);
    return rc;
}

static const sect *find(const sp_state *st, const char *name)
{
    for (int i = 0; i < st->nsect; i++)
        if (strcmp(st->s[i].name, name) == 0)
            return &st->s[i];
    return NULL;
}

/* Section `name` of `type` and `count` values into out (host order).
 * Returns 1 if read, 0 if absent and optional, a negative code otherwise. */
static int get(sprout_ctx *ctx, const sp_state *st, const char *name, uint32_t type,
               size_t count, void *out, int required)
{
    const sect *s = find(st, name);
    if (!s) {
        if (!required)
            return 0;
        return sp_error(ctx, SPROUT_EPARSE, "%s: state file has no section '%s'", st->path, name);
    }
    if (s->type != type || s->count != count)
        return sp_error(ctx, SPROUT_EPARSE,
                        "%s: section '%s' holds %llu values of type %u, expected %zu of type %u",
                        st->path, name, (unsigned long long)s->count, (unsigned)s->type, count,
                        (unsigned)type);
    size_t es = type_size(type);
    if (host_le() || es == 1) {
        memcpy(out, s->data, count * es);
    } else {
        unsigned char *o = out;
        for (size_t i = 0; i < count; i++) {
            uint64_t v = get_le(s->data + i * es, es);
            if (es == 8)
                memcpy(o + 8 * i, &v, 8);
            else {
                uint32_t u = (uint32_t)v;
                memcpy(o + 4 * i, &u, 4);
            }
        }
    }
    return 1;
}

/* a text section as a new string (NULL and no error if absent and optional) */
static int get_text(sprout_ctx *ctx, const sp_state *st, const char *name, char **out,
                    int required)
{
    *out = NULL;
    const sect *s = find(st, name);
    if (!s) {
        if (!required)
            return 0;
        return sp_error(ctx, SPROUT_EPARSE, "%s: state file has no section '%s'", st->path, name);
    }
    if (s->type != T_U8)
        return sp_error(ctx, SPROUT_EPARSE, "%s: section '%s' is not text", st->path, name);
    if (!(*out = sp_malloc((size_t)s->count + 1)))
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory reading %s", st->path);
    memcpy(*out, s->data, (size_t)s->count);
    (*out)[s->count] = 0;
    return 1;
}

/* a new array of count values of a section (*out NULL if absent and optional) */
static int get_new(sprout_ctx *ctx, const sp_state *st, const char *name, uint32_t type,
                   size_t count, void **out, int required)
{
    *out = NULL;
    if (!find(st, name))
        return get(ctx, st, name, type, count, NULL, required);
    if (!(*out = sp_malloc(count * type_size(type) + 1)))
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory reading %s", st->path);
    int rc = get(ctx, st, name, type, count, *out, 1);
    if (rc < 0) {
        free(*out);
        *out = NULL;
    }
    return rc;
}

/* NUL-separated names: n of them into a new array of new strings */
static int get_names(sprout_ctx *ctx, const sp_state *st, const char *name, int n, char ***out)
{
    char *all;
    int rc = get_text(ctx, st, name, &all, 1);
    *out = NULL;
    if (rc < 0)
        return rc;
    const sect *s = find(st, name);
    char **v = sp_calloc((size_t)(n > 0 ? n : 1), sizeof *v);
    size_t p = 0;
    rc = v ? SPROUT_OK : sp_error(ctx, SPROUT_ENOMEM, "out of memory reading %s", st->path);
    for (int i = 0; i < n && !rc; i++) {
        size_t l = p < s->count ? strnlen(all + p, (size_t)s->count - p) : 0;
        if (p + l >= s->count)
            rc = sp_error(ctx, SPROUT_EPARSE, "%s: section '%s' holds fewer than %d names",
                          st->path, name, n);
        else if (!(v[i] = strdup(all + p)))
            rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory reading %s", st->path);
        p += l + 1;
    }
    free(all);
    if (rc) {
        for (int i = 0; v && i < n; i++)
            free(v[i]);
        free(v);
        return rc;
    }
    *out = v;
    return SPROUT_OK;
}

int sp_state_run(sprout_ctx *ctx, const sp_state *st, sp_run_record *r, int *has)
{
    memset(r, 0, sizeof *r);
    *has = find(st, "run.ints") != NULL;
    if (!*has)
        return SPROUT_OK;
    int ints[5], rc;
    if ((rc = get(ctx, st, "run.ints", T_I32, 5, ints, 1)) < 0 ||
        (rc = get(ctx, st, "run.extent_t", T_F64, 1, &r->extent_t, 1)) < 0 ||
        (rc = get_text(ctx, st, "run.name", &r->name, 1)) < 0 ||
        (rc = get_text(ctx, st, "run.model", &r->model_path, 0)) < 0 ||
        (rc = get(ctx, st, "run.start_opts", T_F64, SP_OPT_COUNT, r->start_opts, 1)) < 0)
        goto fail;
    if (r->model_path) {
        uint64_t h;
        if ((rc = get(ctx, st, "run.model_hash", T_U64, 1, &h, 1)) < 0)
            goto fail;
        r->model_hash = h;
    }
    r->start_step = ints[0];
    r->k = ints[1];
    r->state_every = ints[3];
    r->extent_k = ints[4];
    if (ints[2] < 1 || ints[1] < 0 || ints[4] < 0 || ints[4] > ints[1]) {
        rc = sp_error(ctx, SPROUT_EPARSE, "%s: run record with %d stages at step %d", st->path,
                      ints[2], ints[1]);
        goto fail;
    }
    void *times;
    if ((rc = get_new(ctx, st, "run.times", T_F64, (size_t)ints[2], &times, 1)) < 0)
        goto fail;
    r->times = times;
    if ((rc = get_names(ctx, st, "run.files", ints[2], &r->files)) < 0)
        goto fail;
    r->nstages = ints[2];
    return SPROUT_OK;
fail:
    sp_run_record_free(r);
    return rc;
}

/* the mesh of the state, as a new mesh object */
static int read_mesh(sprout_ctx *ctx, const sp_state *st, sprout_mesh **out)
{
    int ints[8], rc;
    double reals[2];
    char nm[NAME_LEN];
    *out = NULL;
    if ((rc = get(ctx, st, "mesh.ints", T_I32, 8, ints, 1)) < 0 ||
        (rc = get(ctx, st, "mesh.reals", T_F64, 2, reals, 1)) < 0)
        return rc;
    int type = ints[0], nv = ints[1], ne = ints[2], nq = ints[3], nf = ints[4], ns = ints[5],
        nes = ints[6];
    if ((type != SPROUT_T4 && type != SPROUT_P6) || nv < 1 || ne < 1 || nq != sp_element_nqp(type) ||
        nf < SP_F_NROLES || ns < 0 || nes < 0)
        return sp_error(ctx, SPROUT_EPARSE,
                        "%s: mesh of type %d, %d vertices, %d elements, %d quadrature points, %d "
                        "fields: not a valid mesh",
                        st->path, type, nv, ne, nq, nf);
    size_t snv = (size_t)nv, sne = (size_t)ne;
    void *x, *conn;
    if ((rc = get_new(ctx, st, "mesh.x", T_F64, 3 * snv, &x, 1)) < 0)
        return rc;
    if ((rc = get_new(ctx, st, "mesh.conn", T_I32, (size_t)type * sne, &conn, 1)) < 0) {
        free(x);
        return rc;
    }
    sprout_mesh *m;
    if ((rc = sp_mesh_create(ctx, type, nv, x, ne, conn, &m))) /* takes x and conn */
        return rc;
    m->step = ints[7];
    m->t = reals[0];
    m->initial_max_edge = reals[1];
    void *p;
    if ((rc = get(ctx, st, "mesh.x0", T_F64, 3 * snv, m->x0, 1)) < 0 ||
        (rc = get(ctx, st, "mesh.resid", T_F64, SP_RESID_N * (size_t)nq * sne, m->resid, 1)) < 0)
        goto fail;
    if ((rc = get_new(ctx, st, "mesh.fixed", T_U8, snv, &p, 0)) < 0)
        goto fail;
    m->fixed = p;
    for (int i = 0; m->fixed && i < nv; i++)
        for (int k = 0; k < 3; k++)
            m->nfixed += (m->fixed[i] >> k) & 1;
    if ((rc = get_new(ctx, st, "mesh.young", T_F64, sne, &p, 0)) < 0)
        goto fail;
    m->young = p;
    for (int k = 0; k < SP_NOUT_EL; k++) {
        if ((rc = get_new(ctx, st, OUT_SECTIONS[k], T_F32, (size_t)sp_out_width(k) * sne, &p,
                          0)) < 0)
            goto fail;
        m->out[k] = p;
    }
    if ((rc = get_new(ctx, st, "out.u", T_F64, 3 * snv, &p, 0)) < 0)
        goto fail;
    m->out_u = p;
    /* outputs absent but the velocity there: the run kept none
     * (element_outputs = none) */
    m->outputs_dropped = !m->out[0] && m->out_u;
    /* an output missing beside the others: all zeros (not stored) */
    for (int k = 0; k < SP_NOUT_EL; k++)
        m->out_zero[k] = m->out[0] && !m->out[k];
    for (int i = 0; i < nf; i++) {
        char *name;
        double par[3];
        snprintf(nm, sizeof nm, "field.%d.name", i);
        if ((rc = get_text(ctx, st, nm, &name, 1)) < 0)
            goto fail;
        int idx = sprout_field_find(m, name);
        rc = SPROUT_OK;
        if (i < SP_F_NROLES ? idx != i : idx >= 0) {
            rc = sp_error(ctx, SPROUT_EPARSE, "%s: field %d is '%s', out of place", st->path, i,
                          name);
            free(name);
            goto fail;
        }
        if (idx < 0)
            rc = sprout_field_add(ctx, m, name, &idx);
        free(name);
        if (rc)
            goto fail;
        sp_field *f = &m->fields[idx];
        snprintf(nm, sizeof nm, "field.%d.par", i);
        if ((rc = get(ctx, st, nm, T_F64, 3, par, 1)) < 0)
            goto fail;
        f->was_set = par[0] != 0;
        f->D = par[1];
        f->decay = par[2];
        snprintf(nm, sizeof nm, "field.%d.v", i);
        if ((rc = get(ctx, st, nm, T_F64, snv, f->v, 1)) < 0)
            goto fail;
        snprintf(nm, sizeof nm, "field.%d.prod", i);
        if ((rc = get_new(ctx, st, nm, T_F64, snv, &p, 0)) < 0)
            goto fail;
        f->prod = p;
        snprintf(nm, sizeof nm, "field.%d.clamp", i);
        if ((rc = get_new(ctx, st, nm, T_U8, snv, &p, 0)) < 0)
            goto fail;
        f->clamp = p;
    }
    for (int pass = 0; pass < 2; pass++)
        for (int i = 0; i < (pass ? nes : ns); i++) {
            const char *kind = pass ? "eset" : "vset";
            char *name;
            snprintf(nm, sizeof nm, "%s.%d.name", kind, i);
            if ((rc = get_text(ctx, st, nm, &name, 1)) < 0)
                goto fail;
            snprintf(nm, sizeof nm, "%s.%d", kind, i);
            const sect *s = find(st, nm);
            size_t n = s ? (size_t)s->count : 0;
            if ((rc = get_new(ctx, st, nm, T_I32, n, &p, 1)) < 0) {
                free(name);
                goto fail;
            }
            int *v = p, lim = pass ? ne : nv;
            rc = SPROUT_OK;
            for (size_t j = 0; j < n && !rc; j++)
                if (v[j] < 0 || v[j] >= lim)
                    rc = sp_error(ctx, SPROUT_EPARSE, "%s: set '%s' holds index %d of %d", st->path,
                                  name, v[j], lim);
            if (!rc)
                rc = pass ? sp_mesh_add_element_set(ctx, m, name, (int)n, v)
                          : sp_mesh_add_set(ctx, m, name, (int)n, v);
            free(name);
            free(v);
            if (rc)
                goto fail;
        }
    *out = m;
    return SPROUT_OK;
fail:
    sprout_mesh_destroy(&m);
    return rc < 0 ? rc : SPROUT_EPARSE;
}

static int read_pc(sprout_ctx *ctx, const sp_state *st, const char *prefix, const sprout_mesh *m,
                   sp_linsys *ls, int elastic)
{
    int ints[7], rc;
    char nm[NAME_LEN];
    snprintf(nm, sizeof nm, "%s.pc", prefix);
    if ((rc = get(ctx, st, nm, T_I32, 7, ints, 1)) < 0)
        return rc;
    if (!ints[0])
        return SPROUT_OK;
    sp_pc_inputs in = {0};
    void *p;
    in.nv = ints[3];
    in.n = ints[4];
    if (in.nv != m->nv || in.n != (elastic ? 3 : 1) * m->nv)
        return sp_error(ctx, SPROUT_EPARSE, "%s: %s preconditioner for %d vertices, the mesh has %d",
                        st->path, prefix, in.nv, m->nv);
    snprintf(nm, sizeof nm, "%s.pc.param", prefix);
    if ((rc = get(ctx, st, nm, T_F64, 2, in.param, 1)) < 0)
        return rc;
    snprintf(nm, sizeof nm, "%s.pc.coords", prefix);
    if ((rc = get_new(ctx, st, nm, T_F64, 3 * (size_t)in.nv, &p, 1)) < 0)
        return rc;
    in.coords = p;
    snprintf(nm, sizeof nm, "%s.pc.pinned", prefix);
    if ((rc = get_new(ctx, st, nm, T_U8, (size_t)in.n, &p, ints[5])) < 0)
        goto done;
    in.pinned = p;
    snprintf(nm, sizeof nm, "%s.pc.extra", prefix);
    const sect *s = find(st, nm);
    in.nextra = s ? (size_t)s->count : 0;
    if ((rc = get_new(ctx, st, nm, T_F64, in.nextra, &p, ints[6])) < 0)
        goto done;
    in.extra = p;
    rc = elastic ? sp_elastic_restore_pc(ctx, m, ls, &in, ints[1], ints[2])
                 : sp_diffusion_restore_pc(ctx, m, ls, &in, ints[1], ints[2]);
done:
    free(in.coords);
    free(in.pinned);
    free(in.extra);
    return rc < 0 ? rc : SPROUT_OK;
}

/* a new solver holding the state's (ctx->solver is this solver meanwhile) */
static int read_solver(sprout_ctx *ctx, const sp_state *st, const sprout_mesh *m)
{
    sp_solver *sv;
    int ints[9], rc;
    if ((rc = sp_solver_get(ctx, &sv)))
        return rc;
    if ((rc = get(ctx, st, "elastic.keys", T_I32, 9, ints, 1)) < 0)
        return rc;
    if (ints[0]) {
        sv->key_serial = m->serial;
        sv->key_topo = m->topo_version;
        for (int k = 0; k < 6; k++) {
            if (ints[1 + k] < 0 || ints[1 + k] >= 3 * m->nv)
                return sp_error(ctx, SPROUT_EPARSE, "%s: pinned dof %d of %d", st->path,
                                ints[1 + k], 3 * m->nv);
            sv->pins[k] = ints[1 + k];
        }
    }
    int nhist = ints[7], n = ints[8];
    if (nhist < 0 || nhist > SP_NHIST || (nhist && n != 3 * m->nv))
        return sp_error(ctx, SPROUT_EPARSE, "%s: %d increments of %d values for %d vertices",
                        st->path, nhist, n, m->nv);
    for (int j = 0; j < nhist; j++) {
        char nm[NAME_LEN];
        void *p;
        snprintf(nm, sizeof nm, "elastic.hist.%d", j);
        if ((rc = get_new(ctx, st, nm, T_F64, (size_t)n, &p, 1)) < 0)
            return rc;
        sv->hist[j] = p;
    }
    sv->nhist = nhist;
    sv->n_prev = nhist ? n : 0;
    if ((rc = read_pc(ctx, st, "elastic", m, sv->elastic, 1)) ||
        (rc = read_pc(ctx, st, "diffusion", m, sv->diffusion, 0)))
        return rc;
    return SPROUT_OK;
}

static int read_options(sprout_ctx *ctx, const sp_state *st, double *v)
{
    char **names;
    int rc = get_names(ctx, st, "options.names", SP_OPT_COUNT, &names);
    if (rc)
        return rc;
    for (int i = 0; i < SP_OPT_COUNT && !rc; i++) {
        const char *nm;
        if (!sprout_option_info(i, &nm, NULL, NULL) || strcmp(nm, names[i]) != 0)
            rc = sp_error(ctx, SPROUT_EPARSE,
                          "%s: option %d is '%s' in the state file, '%s' in this build", st->path,
                          i, names[i], sprout_option_info(i, &nm, NULL, NULL) ? nm : "(none)");
    }
    for (int i = 0; i < SP_OPT_COUNT; i++)
        free(names[i]);
    free(names);
    if (rc)
        return rc;
    return get(ctx, st, "options", T_F64, SP_OPT_COUNT, v, 1) < 0 ? ctx->errcode : SPROUT_OK;
}

int sp_state_apply(sprout_ctx *ctx, const sp_state *st, sprout_mesh *m)
{
    double opts[SP_OPT_COUNT];
    sprout_mesh *n = NULL;
    int rc;
    if ((rc = read_options(ctx, st, opts)) || (rc = read_mesh(ctx, st, &n)))
        return rc;
    /* the solver is rebuilt with the state's options in force (those
     * the matrices were assembled with are in the records themselves) */
    sp_options saved = ctx->opt;
    for (int i = 0; i < SP_OPT_COUNT; i++)
        ctx->opt.v[i] = opts[i];
    sp_solver *old = ctx->solver;
    ctx->solver = NULL;
    if ((rc = read_solver(ctx, st, n))) {
        sp_solver_destroy(&ctx->solver);
        ctx->solver = old;
        ctx->opt = saved;
        sprout_mesh_destroy(&n);
        return rc;
    }
    sp_solver_destroy(&old);
    /* m takes the new contents (and serial, for which the solver is
     * keyed); n takes the old ones away */
    sprout_mesh tmp = *m;
    *m = *n;
    *n = tmp;
    sprout_mesh_destroy(&n);
    return SPROUT_OK;
}

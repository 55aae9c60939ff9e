/*
 * test_checkpoint.c: sprout_state_write / sprout_state_read outside a run.
 * A mesh with a diffusing, produced, clamped morphogen, vertex and element
 * sets, per-element moduli, retention and refinement is stepped, saved,
 * stepped on; a fresh context and mesh read the state and step on too: the
 * two must agree to the bit (positions, fields, residual strain, outputs,
 * sets), on the stale-Cholesky and the stale-AMG paths, with rigid motions
 * removed automatically and with fixed vertex axes. Damaged files (one
 * flipped byte, truncated, not a state) are refused with a message naming
 * the file, and leave the mesh as it was.
 */
#include <stdint.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "internal.h"
#include "sprout.h"

static int rule(void *ud, sprout_ctx *ctx, sprout_mesh *m, double t, double dt, int step)
{
    (void)ud;
    (void)ctx;
    (void)dt;
    (void)step;
    int f = sprout_field_find(m, "M");
    const double *M = sprout_field_read(m, f), *x0 = sprout_mesh_initial_positions(m);
    double *kpar = sprout_field_write(m, SP_F_KPAR), *kper = sprout_field_write(m, SP_F_KPER),
           *pol = sprout_field_write(m, SP_F_POL);
    for (int i = 0; i < sprout_mesh_num_vertices(m); i++) {
        kpar[i] = 0.6 * M[i] + 0.3 + 0.1 * t;
        kper[i] = 0.1;
        pol[i] = x0[3 * i];
    }
    return 0;
}

static sprout_mesh *model(sprout_ctx *ctx, int fixed)
{
    sprout_mesh *m;
    CHECK_OK(ctx, sprout_mesh_cube(ctx, 1.0, 5, &m));
    int nv = sprout_mesh_num_vertices(m), f, nset = 0, *set = malloc((size_t)nv * sizeof *set);
    CHECK_OK(ctx, sprout_field_add(ctx, m, "M", &f));
    CHECK_OK(ctx, sprout_field_set_diffusion(ctx, m, f, 0.1));
    CHECK_OK(ctx, sprout_field_set_decay(ctx, m, f, 0.3));
    double *p = sprout_field_production(ctx, m, f);
    const double *x = sprout_mesh_positions(m);
    for (int i = 0; i < nv; i++) {
        if (x[3 * i + 2] > 0.99) {
            sprout_field_write(m, f)[i] = 1;
            CHECK_OK(ctx, sprout_field_clamp(ctx, m, f, i, 1));
        }
        if (fabs(x[3 * i]) < 0.25)
            p[i] = 0.4;
        if (x[3 * i + 1] < -0.5)
            set[nset++] = i;
        if (fixed && x[3 * i + 2] < -0.99)
            CHECK_OK(ctx, sprout_mesh_fix(ctx, m, i, 7));
    }
    CHECK_OK(ctx, sp_mesh_add_set(ctx, m, "south", nset, set));
    int elems[3] = {4, 2, 9};
    CHECK_OK(ctx, sp_mesh_add_element_set(ctx, m, "few", 3, elems));
    for (int e = 0; e < sprout_mesh_num_elements(m); e += 3)
        CHECK_OK(ctx, sprout_mesh_set_element_young(ctx, m, e, 2.5));
    free(set);
    return m;
}

static void options(sprout_ctx *ctx, const char *pc)
{
    CHECK_OK(ctx, sprout_option_set_number(ctx, "dt", 0.05));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "retention", 0.5));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "refine", 1));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "refine_length", 0.75));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "refactor_iterations", 6));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "amg_refresh_iterations", 10));
    CHECK_OK(ctx, sprout_option_set(ctx, "preconditioner", pc));
}

static int same(const void *a, const void *b, size_t n) { return a && b && !memcmp(a, b, n); }

static void check_same_mesh(const sprout_mesh *a, const sprout_mesh *b, const char *what)
{
    CHECK_MSG(a->nv == b->nv && a->ne == b->ne, "%s: sizes %d/%d vs %d/%d", what, a->nv, a->ne,
              b->nv, b->ne);
    if (a->nv != b->nv || a->ne != b->ne)
        return;
    size_t nv = (size_t)a->nv, ne = (size_t)a->ne;
    CHECK_MSG(same(a->x, b->x, 3 * nv * sizeof(double)), "%s: positions differ", what);
    CHECK_MSG(same(a->x0, b->x0, 3 * nv * sizeof(double)), "%s: initial positions differ", what);
    CHECK_MSG(same(a->conn, b->conn, 4 * ne * sizeof(int)), "%s: elements differ", what);
    CHECK_MSG(same(a->resid, b->resid, SP_RESID_N * ne * sizeof(double)), "%s: residual strain differs",
              what);
    CHECK_MSG(same(a->young, b->young, ne * sizeof(double)), "%s: moduli differ", what);
    for (int k = 0; k < SP_NOUT_EL; k++)
        CHECK_MSG((!a->out[k] && !b->out[k]) ||
                      same(a->out[k], b->out[k], (size_t)sp_out_width(k) * ne * sizeof(float)),
                  "%s: output %s differs", what, sp_out_name(k));
    for (int k = 0; k < SP_NOUT_EL; k++)
        CHECK_MSG(a->out_zero[k] == b->out_zero[k], "%s: output %s zero in one only", what,
                  sp_out_name(k));
    CHECK_MSG(same(a->out_u, b->out_u, 3 * nv * sizeof(double)), "%s: displacements differ", what);
    CHECK_MSG(!a->fixed == !b->fixed && a->nfixed == b->nfixed &&
                  (!a->fixed || same(a->fixed, b->fixed, nv)),
              "%s: fixed axes differ", what);
    CHECK_MSG(a->t == b->t && a->step == b->step, "%s: t %g/%g, step %d/%d", what, a->t, b->t,
              a->step, b->step);
    CHECK_MSG(a->nfields == b->nfields, "%s: %d vs %d fields", what, a->nfields, b->nfields);
    for (int f = 0; f < a->nfields && f < b->nfields; f++) {
        const sp_field *p = &a->fields[f], *q = &b->fields[f];
        CHECK_MSG(!strcmp(p->name, q->name) && same(p->v, q->v, nv * sizeof(double)) &&
                      p->was_set == q->was_set && p->D == q->D && p->decay == q->decay &&
                      !p->prod == !q->prod && (!p->prod || same(p->prod, q->prod, nv * 8)) &&
                      !p->clamp == !q->clamp && (!p->clamp || same(p->clamp, q->clamp, nv)),
                  "%s: field %s differs", what, p->name);
    }
    CHECK_MSG(a->nsets == 1 && b->nsets == 1 && a->sets[0].n == b->sets[0].n &&
                  !strcmp(b->sets[0].name, "south") &&
                  same(a->sets[0].verts, b->sets[0].verts, (size_t)a->sets[0].n * sizeof(int)),
              "%s: vertex sets differ", what);
    CHECK_MSG(a->nesets == 1 && b->nesets == 1 && a->esets[0].n == b->esets[0].n &&
                  same(a->esets[0].verts, b->esets[0].verts, (size_t)a->esets[0].n * sizeof(int)),
              "%s: element sets differ", what);
}

static void roundtrip(const char *pc, int fixed, const char *path)
{
    char what[64];
    snprintf(what, sizeof what, "%s%s", pc, fixed ? ", fixed axes" : "");
    sprout_ctx *c1, *c2;
    sprout_mesh *a, *b;
    CHECK_OK(NULL, sprout_ctx_create(&c1));
    CHECK_OK(NULL, sprout_ctx_create(&c2));
    options(c1, pc);
    a = model(c1, fixed);
    for (int s = 0; s < 4; s++)
        CHECK_OK(c1, sprout_step(c1, a, rule, NULL));
    CHECK_OK(c1, sprout_state_write(c1, a, path));
    for (int s = 0; s < 5; s++)
        CHECK_OK(c1, sprout_step(c1, a, rule, NULL));
    CHECK_MSG(a->nv > 216, "%s: no refinement (%d vertices)", what, a->nv);

    /* a fresh context (default options) and a different mesh */
    CHECK_OK(c2, sprout_mesh_cube(c2, 2.0, 2, &b));
    CHECK_OK(c2, sprout_state_read(c2, b, path));
    CHECK_MSG(sprout_option_number(c2, "retention") == 0.5, "%s: options not restored", what);
    for (int s = 0; s < 5; s++)
        CHECK_OK(c2, sprout_step(c2, b, rule, NULL));
    check_same_mesh(a, b, what);
    sprout_mesh_destroy(&a);
    sprout_mesh_destroy(&b);
    sprout_ctx_destroy(&c1);
    sprout_ctx_destroy(&c2);
}

/* a damaged copy of src at dst: flip byte `at` (or cut to `len` bytes) */
static void damage(const char *src, const char *dst, long at, long len)
{
    FILE *f = fopen(src, "rb");
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    rewind(f);
    unsigned char *buf = malloc((size_t)n);
    CHECK(fread(buf, 1, (size_t)n, f) == (size_t)n);
    fclose(f);
    if (at >= 0)
        buf[at] ^= 0x10;
    f = fopen(dst, "wb");
    fwrite(buf, 1, (size_t)(len >= 0 ? len : n), f);
    fclose(f);
    free(buf);
}

static void refusals(const char *path)
{
    sprout_ctx *ctx;
    sprout_mesh *m;
    CHECK_OK(NULL, sprout_ctx_create(&ctx));
    CHECK_OK(ctx, sprout_mesh_cube(ctx, 1.0, 2, &m));
    double x0 = m->x[0];
    int nv = m->nv;
    struct {
        long at, len;
        const char *msg;
    } cases[] = {{3, -1, "not a sprout state file"},
                 {20000, -1, "truncated or corrupt state file"},
                 {-1, 30000, "truncated or corrupt state file"},
                 {-1, 10, "truncated state file"},
                 {8, -1, "state file version"}};
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        damage(path, "damaged.state", cases[k].at, cases[k].len);
        int rc = sprout_state_read(ctx, m, "damaged.state");
        CHECK_MSG(rc == SPROUT_EPARSE && strstr(sprout_errmsg(ctx), "damaged.state") &&
                      strstr(sprout_errmsg(ctx), cases[k].msg),
                  "case %zu: rc %d, message '%s' (want '%s')", k, rc, sprout_errmsg(ctx),
                  cases[k].msg);
        CHECK_MSG(m->nv == nv && m->x[0] == x0, "case %zu: the mesh changed", k);
    }
    CHECK(sprout_state_read(ctx, m, "no-such.state") == SPROUT_EIO);
    remove("damaged.state");
    sprout_mesh_destroy(&m);
    sprout_ctx_destroy(&ctx);
}

int main(void)
{
    const char *path = "test_checkpoint.state";
    roundtrip("cholesky", 0, path);
    roundtrip("cholesky", 1, path);
    roundtrip("amg", 0, path);
    refusals(path);
    remove(path);
    CHECK_DONE();
}

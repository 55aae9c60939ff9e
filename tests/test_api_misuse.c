/*
 * test_api_misuse: every public function, called with each bad argument
 * (NULL handle, NULL out-pointer or name, index or enum out of range,
 * negative count), returns SPROUT_EMISUSE with a message naming the
 * function and the argument, or the neutral value sprout.h documents for an
 * accessor, instead of crashing or reading past an array.
 *
 * The test reads include/sprout.h (SPROUT_HEADER) and fails if the header
 * declares a function this file does not cover, or this file covers one the
 * header no longer declares, so a new entry point comes with its misuse
 * test. Each function's checks run in a child process, so one crash names
 * its function and the others still run.
 */
#define _POSIX_C_SOURCE 200809L
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "check.h"
#include "sprout.h"

#ifndef SPROUT_HEADER
#error "SPROUT_HEADER (the path of include/sprout.h) must be defined by the build"
#endif

/* A fresh context and a one-cell cube (8 vertices, 6 tetrahedra) per child. */
static sprout_ctx *ctx;
static sprout_mesh *mesh;
static int NV, NE, NF;

static void setup(void)
{
    CHECK_OK(NULL, sprout_ctx_create(&ctx));
    CHECK_OK(ctx, sprout_mesh_cube(ctx, 1.0, 1, &mesh));
    NV = sprout_mesh_num_vertices(mesh);
    NE = sprout_mesh_num_elements(mesh);
    NF = sprout_field_count(mesh);
    if (NV != 8 || NE != 6 || NF != 5) {
        fprintf(stderr, "fixture: %d vertices, %d elements, %d fields\n", NV, NE, NF);
        exit(1);
    }
}

static void teardown(void)
{
    sprout_mesh_destroy(&mesh);
    sprout_ctx_destroy(&ctx);
}

/* Forget the last message, so that a check sees the one its call left. */
static void clear(void) { sprout_set_error(ctx, SPROUT_OK, "%s", ""); }

/* rc must be SPROUT_EMISUSE; with a context, its code and the message
 * "fn: arg ..." (arg a whole word or the whole rest). */
static void misuse_at(int line, const char *call, int rc, int with_ctx, const char *fn,
                      const char *arg)
{
    CHECK_MSG(rc == SPROUT_EMISUSE, "line %d: %s returned %d", line, call, rc);
    if (!with_ctx)
        return;
    const char *msg = sprout_errmsg(ctx);
    CHECK_MSG(sprout_errcode(ctx) == SPROUT_EMISUSE, "line %d: %s: errcode %d", line, call,
              sprout_errcode(ctx));
    size_t lf = strlen(fn), la = strlen(arg);
    const char *rest = msg + lf + 2;
    CHECK_MSG(strncmp(msg, fn, lf) == 0 && strncmp(msg + lf, ": ", 2) == 0 &&
                  strncmp(rest, arg, la) == 0 && (rest[la] == ' ' || rest[la] == '\0'),
              "line %d: %s: message '%s' should read '%s: %s...'", line, call, msg, fn, arg);
    printf("  %-60.60s -> %s\n", call, msg);
}
/* a misuse with a valid ctx: message expected */
#define MISUSE(fn, arg, call)                                                  \
    do {                                                                       \
        clear();                                                               \
        misuse_at(__LINE__, #call, (call), 1, fn, arg);                        \
    } while (0)
/* ctx itself NULL: only the code */
#define MISUSE_NOCTX(call) misuse_at(__LINE__, #call, (call), 0, "", "")
#define CHECK_NAN(x) CHECK_MSG(isnan(x), "%s = %g, expected NaN", #x, (double)(x))

static const double HALF[3] = {1, 1, 1};
static const int DIV[3] = {1, 1, 1};
/* a sentinel: create functions must set *out to NULL on failure */
#define POISON ((sprout_mesh *)&mesh)

/* ---------------------------------------------------------------- context */

static void t_ctx_create(void) { MISUSE_NOCTX(sprout_ctx_create(NULL)); }

static void t_ctx_destroy(void)
{
    sprout_ctx *none = NULL;
    sprout_ctx_destroy(NULL);
    sprout_ctx_destroy(&none);
    CHECK(none == NULL);
}

static void t_threads(void) { CHECK(sprout_threads() >= 1); /* no arguments to misuse */ }

static void t_errmsg(void)
{
    CHECK(sprout_errmsg(NULL) && strcmp(sprout_errmsg(NULL), "no context") == 0);
}

static void t_errcode(void) { CHECK(sprout_errcode(NULL) == SPROUT_EMISUSE); }

static void t_set_error(void)
{
    const char *nofmt = NULL;
    MISUSE_NOCTX(sprout_set_error(NULL, SPROUT_EINVAL, "x"));
    MISUSE("sprout_set_error", "fmt", sprout_set_error(ctx, SPROUT_EINVAL, nofmt));
}

static void log_fn(void *ud, const char *msg) { ++*(int *)ud; }

static void t_set_log(void)
{
    int calls = 0;
    sprout_set_log(NULL, log_fn, &calls); /* a no-op */
    CHECK(calls == 0);
}

static void t_interrupt(void)
{
    sprout_interrupt(NULL); /* a no-op */
    /* the flag of a real context is untouched by it: a step still runs */
    CHECK_OK(ctx, sprout_step(ctx, mesh, NULL, NULL));
}

static void abi_sizes(void);

static void t_last_stats_sized(void)
{
    sprout_step_stats st;
    memset(&st, 0xff, sizeof st);
    sprout_last_stats(NULL, &st); /* neutral: all zero */
    CHECK(st.vertices == 0 && st.elements == 0 && st.t_total == 0 && st.iterations == 0);
    sprout_last_stats(ctx, NULL); /* a no-op */
    abi_sizes();
}

/* ---------------------------------------------------------------- options */

static void t_option_set(void)
{
    MISUSE_NOCTX(sprout_option_set(NULL, "dt", "1"));
    MISUSE("sprout_option_set", "name", sprout_option_set(ctx, NULL, "1"));
    MISUSE("sprout_option_set", "value", sprout_option_set(ctx, "dt", NULL));
    CHECK(sprout_option_number(ctx, "dt") != 1);
}

static void t_option_set_number(void)
{
    MISUSE_NOCTX(sprout_option_set_number(NULL, "dt", 1));
    MISUSE("sprout_option_set_number", "name", sprout_option_set_number(ctx, NULL, 1));
}

static void t_option_number(void)
{
    CHECK_NAN(sprout_option_number(NULL, "dt"));
    CHECK_NAN(sprout_option_number(ctx, NULL));
    CHECK(sprout_option_number(ctx, "dt") > 0);
}

static void t_option_get(void)
{
    /* the context is const here: a code, no message */
    char buf[64] = "untouched";
    MISUSE_NOCTX(sprout_option_get(NULL, "dt", buf, sizeof buf));
    MISUSE_NOCTX(sprout_option_get(ctx, NULL, buf, sizeof buf));
    MISUSE_NOCTX(sprout_option_get(ctx, "dt", NULL, sizeof buf));
    MISUSE_NOCTX(sprout_option_get(ctx, "dt", buf, 0));
    CHECK(strcmp(buf, "untouched") == 0);
}

static void t_option_info(void)
{
    const char *name = "x", *def = "x", *help = "x";
    MISUSE_NOCTX(sprout_option_info(-1, &name, &def, &help));
    CHECK(name == NULL && def == NULL && help == NULL);
    MISUSE_NOCTX(sprout_option_info(-2000000000, NULL, NULL, NULL));
    CHECK(sprout_option_info(0, NULL, NULL, NULL) == 1);
}

/* ------------------------------------------------------------------- mesh */

static void t_mesh_cube(void)
{
    sprout_mesh *m = POISON;
    MISUSE_NOCTX(sprout_mesh_cube(NULL, 1, 1, &m));
    CHECK(m == NULL);
    MISUSE("sprout_mesh_cube", "out", sprout_mesh_cube(ctx, 1, 1, NULL));
}

static void t_mesh_box(void)
{
    sprout_mesh *m = POISON;
    MISUSE_NOCTX(sprout_mesh_box(NULL, HALF, DIV, &m));
    CHECK(m == NULL);
    m = POISON;
    MISUSE("sprout_mesh_box", "half", sprout_mesh_box(ctx, NULL, DIV, &m));
    CHECK(m == NULL);
    m = POISON;
    MISUSE("sprout_mesh_box", "n", sprout_mesh_box(ctx, HALF, NULL, &m));
    CHECK(m == NULL);
    MISUSE("sprout_mesh_box", "out", sprout_mesh_box(ctx, HALF, DIV, NULL));
}

static void t_mesh_sphere(void)
{
    sprout_mesh *m = POISON;
    MISUSE_NOCTX(sprout_mesh_sphere(NULL, 1, 1, &m));
    CHECK(m == NULL);
    MISUSE("sprout_mesh_sphere", "out", sprout_mesh_sphere(ctx, 1, 1, NULL));
}

static void t_mesh_sheet(void)
{
    sprout_mesh *m = POISON;
    MISUSE_NOCTX(sprout_mesh_sheet(NULL, 1, 1, 0.1, 1, 1, &m));
    CHECK(m == NULL);
    MISUSE("sprout_mesh_sheet", "out", sprout_mesh_sheet(ctx, 1, 1, 0.1, 1, 1, NULL));
}

static void t_mesh_disc(void)
{
    sprout_mesh *m = POISON;
    MISUSE_NOCTX(sprout_mesh_disc(NULL, 1, 0.1, 1, &m));
    CHECK(m == NULL);
    MISUSE("sprout_mesh_disc", "out", sprout_mesh_disc(ctx, 1, 0.1, 1, NULL));
}

static void t_mesh_extrude(void)
{
    static const double X[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    static const int TRI[3] = {0, 1, 2};
    sprout_mesh *m = POISON;
    MISUSE_NOCTX(sprout_mesh_extrude(NULL, 3, X, 1, TRI, 0.1, &m));
    CHECK(m == NULL);
    const char *F = "sprout_mesh_extrude";
    MISUSE(F, "out", sprout_mesh_extrude(ctx, 3, X, 1, TRI, 0.1, NULL));
    m = POISON;
    MISUSE(F, "nv", sprout_mesh_extrude(ctx, -1, X, 1, TRI, 0.1, &m));
    CHECK(m == NULL);
    MISUSE(F, "nt", sprout_mesh_extrude(ctx, 3, X, -1, TRI, 0.1, &m));
    MISUSE(F, "xyz", sprout_mesh_extrude(ctx, 3, NULL, 1, TRI, 0.1, &m));
    MISUSE(F, "tri", sprout_mesh_extrude(ctx, 3, X, 1, NULL, 0.1, &m));
    CHECK(m == NULL);
}

static void t_mesh_perturb(void)
{
    sprout_mesh *m = POISON;
    MISUSE_NOCTX(sprout_mesh_perturb(NULL, mesh, 0.01, 1, &m));
    CHECK(m == NULL);
    m = POISON;
    MISUSE("sprout_mesh_perturb", "m", sprout_mesh_perturb(ctx, NULL, 0.01, 1, &m));
    CHECK(m == NULL);
    MISUSE("sprout_mesh_perturb", "out", sprout_mesh_perturb(ctx, mesh, 0.01, 1, NULL));
}

static void t_mesh_from_arrays(void)
{
    const double *x = sprout_mesh_positions(mesh);
    const int *c = sprout_mesh_elements(mesh);
    sprout_mesh *m = POISON;
    MISUSE_NOCTX(sprout_mesh_from_arrays(NULL, SPROUT_T4, NV, x, NE, c, &m));
    CHECK(m == NULL);
    const char *F = "sprout_mesh_from_arrays";
#define FROM(type, nv, xyz, ne, conn) (m = POISON, sprout_mesh_from_arrays(ctx, type, nv, xyz, ne, conn, &m))
    MISUSE(F, "out", sprout_mesh_from_arrays(ctx, SPROUT_T4, NV, x, NE, c, NULL));
    MISUSE(F, "type", FROM(5, NV, x, NE, c));
    CHECK(m == NULL);
    MISUSE(F, "type", FROM(-4, NV, x, NE, c));
    MISUSE(F, "nv", FROM(SPROUT_T4, -1, x, NE, c));
    CHECK(m == NULL);
    MISUSE(F, "ne", FROM(SPROUT_T4, NV, x, -1, c));
    MISUSE(F, "xyz", FROM(SPROUT_T4, NV, NULL, NE, c));
    CHECK(m == NULL);
    MISUSE(F, "conn", FROM(SPROUT_T4, NV, x, NE, NULL));
    CHECK(m == NULL);
    /* a connectivity entry out of [0, nv) is a bad mesh, named by element */
    int bad[4 * 6];
    memcpy(bad, c, sizeof bad);
    for (int k = 0; k < 2; k++) {
        bad[4 * 3 + 2] = k ? -1 : NV;
        clear();
        CHECK(FROM(SPROUT_T4, NV, x, NE, bad) == SPROUT_EMESH);
        CHECK(m == NULL);
        CHECK_MSG(strstr(sprout_errmsg(ctx), "element 3"), "message '%s'", sprout_errmsg(ctx));
    }
    /* the good arrays still make a mesh */
    CHECK_OK(ctx, FROM(SPROUT_T4, NV, x, NE, c));
    sprout_mesh_destroy(&m);
#undef FROM
}

static void t_mesh_read_msh(void)
{
    sprout_mesh *m = POISON;
    MISUSE_NOCTX(sprout_mesh_read_msh(NULL, "x.msh", &m));
    CHECK(m == NULL);
    m = POISON;
    MISUSE("sprout_mesh_read_msh", "path", sprout_mesh_read_msh(ctx, NULL, &m));
    CHECK(m == NULL);
    MISUSE("sprout_mesh_read_msh", "out", sprout_mesh_read_msh(ctx, "x.msh", NULL));
}

static void t_mesh_read_msh_surface(void)
{
    const char *F = "sprout_mesh_read_msh_surface";
    sprout_mesh *m = POISON;
    MISUSE_NOCTX(sprout_mesh_read_msh_surface(NULL, "x.msh", 0.1, &m));
    CHECK(m == NULL);
    m = POISON;
    MISUSE(F, "path", sprout_mesh_read_msh_surface(ctx, NULL, 0.1, &m));
    CHECK(m == NULL);
    MISUSE(F, "out", sprout_mesh_read_msh_surface(ctx, "x.msh", 0.1, NULL));
    /* a thickness that is not positive and finite is a bad value, named */
    const double bad[] = {0, -1, NAN, INFINITY};
    for (int k = 0; k < 4; k++) {
        m = POISON;
        clear();
        CHECK(sprout_mesh_read_msh_surface(ctx, "x.msh", bad[k], &m) == SPROUT_EINVAL);
        CHECK(m == NULL);
        CHECK_MSG(strstr(sprout_errmsg(ctx), "thickness"), "message '%s'", sprout_errmsg(ctx));
    }
}

static void t_mesh_destroy(void)
{
    sprout_mesh *none = NULL;
    sprout_mesh_destroy(NULL);
    sprout_mesh_destroy(&none);
    CHECK(none == NULL);
}

static void t_mesh_reset(void) { sprout_mesh_reset(NULL); /* a no-op */ }

static void t_mesh_type(void)
{
    CHECK(sprout_mesh_type(NULL) == 0);
    CHECK(sprout_mesh_type(mesh) == SPROUT_T4);
}
static void t_mesh_num_vertices(void) { CHECK(sprout_mesh_num_vertices(NULL) == 0); }
static void t_mesh_num_elements(void) { CHECK(sprout_mesh_num_elements(NULL) == 0); }
static void t_mesh_positions(void) { CHECK(sprout_mesh_positions(NULL) == NULL); }
static void t_mesh_initial_positions(void) { CHECK(sprout_mesh_initial_positions(NULL) == NULL); }
static void t_mesh_elements(void) { CHECK(sprout_mesh_elements(NULL) == NULL); }

static void t_mesh_vertex_on_surface(void)
{
    CHECK(sprout_mesh_vertex_on_surface(NULL, 0) == 0);
    CHECK(sprout_mesh_vertex_on_surface(mesh, -1) == 0);
    CHECK(sprout_mesh_vertex_on_surface(mesh, NV) == 0);
    CHECK(sprout_mesh_vertex_on_surface(mesh, NV - 1) == 1); /* every cube vertex is */
}

static void t_mesh_time(void) { CHECK_NAN(sprout_mesh_time(NULL)); }
static void t_mesh_step_number(void) { CHECK(sprout_mesh_step_number(NULL) == -1); }

static void t_mesh_element_volume(void)
{
    CHECK_NAN(sprout_mesh_element_volume(mesh, NE));
    CHECK_NAN(sprout_mesh_element_volume(mesh, -1));
    CHECK_NAN(sprout_mesh_element_volume(NULL, 0));
    CHECK_NAN(sprout_mesh_element_volume(mesh, 1 << 30));
    CHECK(sprout_mesh_element_volume(mesh, NE - 1) > 0);
}

static void t_mesh_element_quality(void)
{
    CHECK_NAN(sprout_mesh_element_quality(mesh, NE));
    CHECK_NAN(sprout_mesh_element_quality(mesh, -1));
    CHECK_NAN(sprout_mesh_element_quality(NULL, 0));
    CHECK(sprout_mesh_element_quality(mesh, NE - 1) > 0);
}

static void t_mesh_dihedral_range(void)
{
    double lo = 0, hi = 0;
    sprout_mesh_dihedral_range(NULL, &lo, &hi);
    CHECK_NAN(lo);
    CHECK_NAN(hi);
    sprout_mesh_dihedral_range(NULL, NULL, NULL);
    sprout_mesh_dihedral_range(mesh, NULL, NULL); /* NULL outputs were always allowed */
}

static void t_mesh_num_sets(void) { CHECK(sprout_mesh_num_sets(NULL) == 0); }

static void t_mesh_set_name(void)
{
    int ns = sprout_mesh_num_sets(mesh);
    CHECK(sprout_mesh_set_name(NULL, 0) == NULL);
    CHECK(sprout_mesh_set_name(mesh, -1) == NULL);
    CHECK(sprout_mesh_set_name(mesh, ns) == NULL);
}

static void t_mesh_set_vertices(void)
{
    int n = -7;
    const int *v = NULL;
    const char *F = "sprout_mesh_set_vertices";
    MISUSE_NOCTX(sprout_mesh_set_vertices(NULL, mesh, "a", &n, &v));
    MISUSE(F, "m", sprout_mesh_set_vertices(ctx, NULL, "a", &n, &v));
    MISUSE(F, "name", sprout_mesh_set_vertices(ctx, mesh, NULL, &n, &v));
    MISUSE(F, "n", sprout_mesh_set_vertices(ctx, mesh, "a", NULL, &v));
    MISUSE(F, "verts", sprout_mesh_set_vertices(ctx, mesh, "a", &n, NULL));
    CHECK(n == -7 && v == NULL);
}

static void t_mesh_num_element_sets(void) { CHECK(sprout_mesh_num_element_sets(NULL) == 0); }

static void t_mesh_element_set_name(void)
{
    int ns = sprout_mesh_num_element_sets(mesh);
    CHECK(sprout_mesh_element_set_name(NULL, 0) == NULL);
    CHECK(sprout_mesh_element_set_name(mesh, -1) == NULL);
    CHECK(sprout_mesh_element_set_name(mesh, ns) == NULL);
}

static void t_mesh_element_set(void)
{
    int n = -7;
    const int *e = NULL;
    const char *F = "sprout_mesh_element_set";
    MISUSE_NOCTX(sprout_mesh_element_set(NULL, mesh, "a", &n, &e));
    MISUSE(F, "m", sprout_mesh_element_set(ctx, NULL, "a", &n, &e));
    MISUSE(F, "name", sprout_mesh_element_set(ctx, mesh, NULL, &n, &e));
    MISUSE(F, "n", sprout_mesh_element_set(ctx, mesh, "a", NULL, &e));
    MISUSE(F, "elems", sprout_mesh_element_set(ctx, mesh, "a", &n, NULL));
    CHECK(n == -7 && e == NULL);
}

static void t_mesh_fix(void)
{
    const char *F = "sprout_mesh_fix";
    MISUSE_NOCTX(sprout_mesh_fix(NULL, mesh, 0, 1));
    MISUSE(F, "m", sprout_mesh_fix(ctx, NULL, 0, 1));
    MISUSE(F, "vertex -1", sprout_mesh_fix(ctx, mesh, -1, 1));
    MISUSE(F, "vertex 8 out of range [0, 8)", sprout_mesh_fix(ctx, mesh, NV, 1));
}

static void t_mesh_set_element_young(void)
{
    const char *F = "sprout_mesh_set_element_young";
    MISUSE_NOCTX(sprout_mesh_set_element_young(NULL, mesh, 0, 1));
    MISUSE(F, "m", sprout_mesh_set_element_young(ctx, NULL, 0, 1));
    MISUSE(F, "element -1", sprout_mesh_set_element_young(ctx, mesh, -1, 1));
    MISUSE(F, "element 6 out of range [0, 6)", sprout_mesh_set_element_young(ctx, mesh, NE, 1));
}

/* ---------------------------------------------------------------- fields */

static void t_field_count(void) { CHECK(sprout_field_count(NULL) == 0); }

static void t_field_name(void)
{
    CHECK(sprout_field_name(NULL, 0) == NULL);
    CHECK(sprout_field_name(mesh, -1) == NULL);
    CHECK(sprout_field_name(mesh, NF) == NULL);
}

static void t_field_find(void)
{
    CHECK(sprout_field_find(NULL, "KPAR") == -1);
    CHECK(sprout_field_find(mesh, NULL) == -1);
}

static void t_field_add(void)
{
    int idx = -7;
    const char *F = "sprout_field_add";
    MISUSE_NOCTX(sprout_field_add(NULL, mesh, "A", &idx));
    MISUSE(F, "m", sprout_field_add(ctx, NULL, "A", &idx));
    MISUSE(F, "name", sprout_field_add(ctx, mesh, NULL, &idx));
    MISUSE(F, "index", sprout_field_add(ctx, mesh, "A", NULL));
    CHECK(idx == -7);
    CHECK(sprout_field_count(mesh) == NF && sprout_field_find(mesh, "A") == -1);
}

static void t_field_read(void)
{
    CHECK(sprout_field_read(NULL, 0) == NULL);
    CHECK(sprout_field_read(mesh, -1) == NULL);
    CHECK(sprout_field_read(mesh, NF) == NULL);
}

static void t_field_write(void)
{
    CHECK(sprout_field_write(NULL, 0) == NULL);
    CHECK(sprout_field_write(mesh, -1) == NULL);
    CHECK(sprout_field_write(mesh, NF) == NULL);
    for (int f = 0; f < NF; f++)
        CHECK(!sprout_field_was_set(mesh, f));
}

static void t_field_was_set(void)
{
    CHECK(sprout_field_was_set(NULL, 0) == 0);
    CHECK(sprout_field_was_set(mesh, -1) == 0);
    CHECK(sprout_field_was_set(mesh, NF) == 0);
}

static void t_field_set_diffusion(void)
{
    const char *F = "sprout_field_set_diffusion";
    MISUSE_NOCTX(sprout_field_set_diffusion(NULL, mesh, 0, 1));
    MISUSE(F, "m", sprout_field_set_diffusion(ctx, NULL, 0, 1));
    MISUSE(F, "field -1", sprout_field_set_diffusion(ctx, mesh, -1, 1));
    MISUSE(F, "field 5 out of range [0, 5)", sprout_field_set_diffusion(ctx, mesh, NF, 1));
}

static void t_field_set_decay(void)
{
    const char *F = "sprout_field_set_decay";
    MISUSE_NOCTX(sprout_field_set_decay(NULL, mesh, 0, 1));
    MISUSE(F, "m", sprout_field_set_decay(ctx, NULL, 0, 1));
    MISUSE(F, "field -1", sprout_field_set_decay(ctx, mesh, -1, 1));
    MISUSE(F, "field 5 out of range [0, 5)", sprout_field_set_decay(ctx, mesh, NF, 1));
}

static void t_field_diffusion(void)
{
    CHECK_NAN(sprout_field_diffusion(NULL, 0));
    CHECK_NAN(sprout_field_diffusion(mesh, -1));
    CHECK_NAN(sprout_field_diffusion(mesh, NF));
}

static void t_field_decay(void)
{
    CHECK_NAN(sprout_field_decay(NULL, 0));
    CHECK_NAN(sprout_field_decay(mesh, -1));
    CHECK_NAN(sprout_field_decay(mesh, NF));
}

/* a function returning a pointer: NULL, and the code and message */
#define MISUSE_NULL(fn, arg, call)                                             \
    do {                                                                       \
        clear();                                                               \
        CHECK_MSG((call) == NULL, "%s: not NULL", #call);                      \
        misuse_at(__LINE__, #call, sprout_errcode(ctx), 1, fn, arg);           \
    } while (0)

static void t_field_production(void)
{
    const char *F = "sprout_field_production";
    CHECK(sprout_field_production(NULL, mesh, 0) == NULL);
    MISUSE_NULL(F, "m", sprout_field_production(ctx, NULL, 0));
    MISUSE_NULL(F, "field -1", sprout_field_production(ctx, mesh, -1));
    MISUSE_NULL(F, "field 5 out of range [0, 5)", sprout_field_production(ctx, mesh, NF));
}

static void t_field_clamp(void)
{
    const char *F = "sprout_field_clamp";
    MISUSE_NOCTX(sprout_field_clamp(NULL, mesh, 0, 0, 1));
    MISUSE(F, "m", sprout_field_clamp(ctx, NULL, 0, 0, 1));
    MISUSE(F, "field -1", sprout_field_clamp(ctx, mesh, -1, 0, 1));
    MISUSE(F, "field 5 out of range [0, 5)", sprout_field_clamp(ctx, mesh, NF, 0, 1));
    MISUSE(F, "vertex -1", sprout_field_clamp(ctx, mesh, 0, -1, 1));
    MISUSE(F, "vertex 8 out of range [0, 8)", sprout_field_clamp(ctx, mesh, 0, NV, 1));
    CHECK(sprout_field_clamps(mesh, 0) == NULL); /* nothing was clamped */
}

static void t_field_clamps(void)
{
    CHECK(sprout_field_clamps(NULL, 0) == NULL);
    CHECK(sprout_field_clamps(mesh, -1) == NULL);
    CHECK(sprout_field_clamps(mesh, NF) == NULL);
}

/* ---------------------------------------------------------------- outputs */

static void t_mesh_output(void)
{
    CHECK_OK(ctx, sprout_step(ctx, mesh, NULL, NULL));
    CHECK(sprout_mesh_output(mesh, SPROUT_OUT_DISPLACEMENT_RATE) != NULL);
    CHECK(sprout_mesh_output(NULL, SPROUT_OUT_DISPLACEMENT_RATE) == NULL);
    CHECK(sprout_mesh_output(mesh, (enum sprout_output)(SPROUT_OUT_DISPLACEMENT_RATE + 1)) ==
          NULL);
    CHECK(sprout_mesh_output(mesh, (enum sprout_output)-1) == NULL);
}

static void t_mesh_output_element(void)
{
    double v[54];
    int ne = sprout_mesh_num_elements(mesh);
    CHECK(sprout_mesh_output_element(NULL, SPROUT_OUT_POLARITY, 0, v) == SPROUT_EMISUSE);
    CHECK(sprout_mesh_output_element(mesh, SPROUT_OUT_POLARITY, 0, NULL) == SPROUT_EMISUSE);
    CHECK(sprout_mesh_output_element(mesh, SPROUT_OUT_POLARITY, -1, v) == SPROUT_EMISUSE);
    CHECK(sprout_mesh_output_element(mesh, SPROUT_OUT_POLARITY, ne, v) == SPROUT_EMISUSE);
    CHECK(sprout_mesh_output_element(mesh, SPROUT_OUT_DISPLACEMENT_RATE, 0, v) ==
          SPROUT_EMISUSE);
    CHECK(sprout_mesh_output_element(mesh, (enum sprout_output)-1, 0, v) == SPROUT_EMISUSE);
    /* before any step: not there */
    CHECK(sprout_mesh_output_element(mesh, SPROUT_OUT_RESULTANT_GROWTH, 0, v) == SPROUT_EINVAL);
    CHECK(sprout_mesh_output_element(mesh, SPROUT_OUT_RESIDUAL_STRAIN, 0, v) == SPROUT_OK);
    /* after a step: element ne-1 as in the whole array */
    CHECK_OK(ctx, sprout_step(ctx, mesh, NULL, NULL));
    const double *G = sprout_mesh_output(mesh, SPROUT_OUT_RESULTANT_GROWTH);
    CHECK(G && sprout_mesh_output_element(mesh, SPROUT_OUT_RESULTANT_GROWTH, ne - 1, v) ==
                   SPROUT_OK);
    for (int k = 0; G && k < 9; k++)
        CHECK(v[k] == G[9 * (size_t)(ne - 1) + (size_t)k]);
    /* no polariser: the polarity is zero everywhere (and not stored), but
     * reads as zeros, element by element and whole */
    const double *P = sprout_mesh_output(mesh, SPROUT_OUT_POLARITY);
    CHECK(P != NULL);
    v[0] = v[1] = v[2] = 1;
    CHECK(sprout_mesh_output_element(mesh, SPROUT_OUT_POLARITY2, 0, v) == SPROUT_OK);
    CHECK(v[0] == 0 && v[1] == 0 && v[2] == 0);
    for (int i = 0; P && i < 3 * ne; i++)
        CHECK(P[i] == 0);
}

/* ------------------------------------------------------------------ step */

static void t_step(void)
{
    MISUSE_NOCTX(sprout_step(NULL, mesh, NULL, NULL));
    MISUSE("sprout_step", "m", sprout_step(ctx, NULL, NULL, NULL));
    CHECK(sprout_mesh_step_number(mesh) == 0);
}

static void t_mesh_shape_sized(void)
{
    sprout_shape sh;
    const char *F = "sprout_mesh_shape_sized";
    MISUSE_NOCTX(sprout_mesh_shape(NULL, mesh, &sh));
    MISUSE(F, "m", sprout_mesh_shape(ctx, NULL, &sh));
    MISUSE(F, "out", sprout_mesh_shape(ctx, mesh, NULL));
}

static void t_mesh_refine(void)
{
    int n = -7;
    MISUSE_NOCTX(sprout_mesh_refine(NULL, mesh, &n));
    MISUSE("sprout_mesh_refine", "m", sprout_mesh_refine(ctx, NULL, &n));
    CHECK(sprout_mesh_num_elements(mesh) == NE);
}

static void t_mesh_elide(void)
{
    int n = -7;
    MISUSE_NOCTX(sprout_mesh_elide(NULL, mesh, &n));
    MISUSE("sprout_mesh_elide", "m", sprout_mesh_elide(ctx, NULL, &n));
    CHECK(sprout_mesh_num_elements(mesh) == NE);
}

/* -------------------------------------------------------------------- io */

/* path, after removing what an earlier run may have left there */
static const char *fresh(const char *path)
{
    remove(path);
    return path;
}

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static void t_write_vtu(void)
{
    const char *F = "sprout_write_vtu", *p = fresh("misuse.vtu");
    MISUSE_NOCTX(sprout_write_vtu(NULL, mesh, p));
    MISUSE(F, "m", sprout_write_vtu(ctx, NULL, p));
    MISUSE(F, "path", sprout_write_vtu(ctx, mesh, NULL));
    CHECK(!exists(p));
}

static void t_write_msh(void)
{
    const char *F = "sprout_write_msh", *p = fresh("misuse.msh");
    MISUSE_NOCTX(sprout_write_msh(NULL, mesh, p));
    MISUSE(F, "m", sprout_write_msh(ctx, NULL, p));
    MISUSE(F, "path", sprout_write_msh(ctx, mesh, NULL));
    CHECK(!exists(p));
}

static void t_write_pvd(void)
{
    const char *F = "sprout_write_pvd", *p = fresh("misuse.pvd");
    const double times[2] = {0, 1};
    const char *files[2] = {"a.vtu", "b.vtu"}, *holed[2] = {"a.vtu", NULL};
    MISUSE_NOCTX(sprout_write_pvd(NULL, p, 0, NULL, NULL));
    MISUSE(F, "path", sprout_write_pvd(ctx, NULL, 2, times, files));
    MISUSE(F, "n", sprout_write_pvd(ctx, p, -1, times, files));
    MISUSE(F, "times", sprout_write_pvd(ctx, p, 2, NULL, files));
    MISUSE(F, "files", sprout_write_pvd(ctx, p, 2, times, NULL));
    MISUSE(F, "files[1]", sprout_write_pvd(ctx, p, 2, times, holed));
    CHECK(!exists(p));
}

/* ------------------------------------------------------------------- run */

static void t_run(void)
{
    const char *F = "sprout_run", *dir = fresh("misuse_run");
    MISUSE_NOCTX(sprout_run(NULL, mesh, NULL, NULL, dir, "x", NULL));
    MISUSE(F, "m", sprout_run(ctx, NULL, NULL, NULL, dir, "x", NULL));
    MISUSE(F, "outdir", sprout_run(ctx, mesh, NULL, NULL, NULL, "x", NULL));
    MISUSE(F, "name", sprout_run(ctx, mesh, NULL, NULL, dir, NULL, NULL));
    CHECK(!exists(dir));
    CHECK(sprout_mesh_step_number(mesh) == 0);
}

static void t_run_with(void)
{
    const char *F = "sprout_run_with", *dir = fresh("misuse_run_with");
    sprout_run_opts o;
    sprout_run_opts_init(&o);
    o.outdir = dir;
    o.name = "x";
    MISUSE_NOCTX(sprout_run_with(NULL, mesh, NULL, NULL, &o));
    MISUSE(F, "m", sprout_run_with(ctx, NULL, NULL, NULL, &o));
    MISUSE(F, "opts", sprout_run_with(ctx, mesh, NULL, NULL, NULL));
    sprout_run_opts bad0 = o;
    bad0.size = 0;
    MISUSE(F, "opts->size", sprout_run_with(ctx, mesh, NULL, NULL, &bad0));
    sprout_run_opts bad = o;
    bad.outdir = NULL;
    MISUSE(F, "o->outdir", sprout_run_with(ctx, mesh, NULL, NULL, &bad));
    bad = o;
    bad.name = NULL;
    MISUSE(F, "o->name", sprout_run_with(ctx, mesh, NULL, NULL, &bad));
    bad = o;
    bad.state_every = -1;
    MISUSE(F, "state_every", sprout_run_with(ctx, mesh, NULL, NULL, &bad));
    bad = o;
    bad.resume = 3;
    MISUSE(F, "resume", sprout_run_with(ctx, mesh, NULL, NULL, &bad));
    CHECK(!exists(dir));
    CHECK(sprout_mesh_step_number(mesh) == 0);
}

static void t_run_opts_init(void) { sprout_run_opts_init(NULL); /* a no-op */ }

static void t_state_write(void)
{
    const char *F = "sprout_state_write", *p = fresh("misuse.state");
    MISUSE_NOCTX(sprout_state_write(NULL, mesh, p));
    MISUSE(F, "m", sprout_state_write(ctx, NULL, p));
    MISUSE(F, "path", sprout_state_write(ctx, mesh, NULL));
    CHECK(!exists(p));
}

static void t_state_read(void)
{
    const char *F = "sprout_state_read";
    MISUSE_NOCTX(sprout_state_read(NULL, mesh, "x.state"));
    MISUSE(F, "m", sprout_state_read(ctx, NULL, "x.state"));
    MISUSE(F, "path", sprout_state_read(ctx, mesh, NULL));
    CHECK(sprout_mesh_num_vertices(mesh) == NV);
}

/* ----------------------------------------------------- version, ABI sizes */

static void t_version(void) { CHECK(strcmp(sprout_version(), SPROUT_VERSION) == 0); }
static void t_version_number(void) { CHECK(sprout_version_number() == SPROUT_VERSION_NUMBER); }

/* an older, shorter struct gets its own fields and nothing past them */
static void abi_sizes(void)
{
    CHECK_OK(ctx, sprout_step(ctx, mesh, NULL, NULL));
    unsigned char buf[sizeof(sprout_step_stats) + 8];
    memset(buf, 0xAB, sizeof buf);
    size_t part = offsetof(sprout_step_stats, residual);
    sprout_last_stats_sized(ctx, (sprout_step_stats *)buf, part);
    for (size_t i = part; i < sizeof buf; i++)
        CHECK_MSG(buf[i] == 0xAB, "sprout_last_stats_sized wrote byte %zu past size %zu", i, part);
    sprout_step_stats full;
    sprout_last_stats(ctx, &full);
    CHECK(memcmp(buf, &full, part) == 0 && full.vertices == NV);
    unsigned char sb[sizeof(sprout_shape) + 8];
    memset(sb, 0xAB, sizeof sb);
    part = offsetof(sprout_shape, centroid);
    CHECK_OK(ctx, sprout_mesh_shape_sized(ctx, mesh, (sprout_shape *)sb, part));
    for (size_t i = part; i < sizeof sb; i++)
        CHECK_MSG(sb[i] == 0xAB, "sprout_mesh_shape_sized wrote byte %zu past size %zu", i, part);
    CHECK(((sprout_shape *)sb)->volume > 0);
}

/* --------------------------------------------------------------- pictures */

static void t_render_opts_init(void) { sprout_render_opts_init(NULL); /* a no-op */ }

static void t_render_rgb(void)
{
    const char *F = "sprout_render_rgb";
    sprout_render_opts o;
    sprout_render_opts_init(&o);
    o.width = o.height = 16;
    unsigned char rgb[3 * 16 * 16];
    MISUSE_NOCTX(sprout_render_rgb(NULL, mesh, &o, rgb, NULL));
    MISUSE(F, "m", sprout_render_rgb(ctx, NULL, &o, rgb, NULL));
    MISUSE(F, "o", sprout_render_rgb(ctx, mesh, NULL, rgb, NULL));
    MISUSE(F, "rgb", sprout_render_rgb(ctx, mesh, &o, NULL, NULL));
}

static void t_render_png(void)
{
    const char *F = "sprout_render_png", *p = fresh("misuse.png");
    sprout_render_opts o;
    sprout_render_opts_init(&o);
    MISUSE_NOCTX(sprout_render_png(NULL, mesh, &o, p, NULL));
    MISUSE(F, "m", sprout_render_png(ctx, NULL, &o, p, NULL));
    MISUSE(F, "o", sprout_render_png(ctx, mesh, NULL, p, NULL));
    MISUSE(F, "path", sprout_render_png(ctx, mesh, &o, NULL, NULL));
    CHECK(!exists(p));
}

static void t_write_png(void)
{
    const char *F = "sprout_write_png", *p = fresh("misuse2.png");
    unsigned char rgb[3] = {0, 0, 0};
    MISUSE_NOCTX(sprout_write_png(NULL, p, 1, 1, rgb, NULL));
    MISUSE(F, "path", sprout_write_png(ctx, NULL, 1, 1, rgb, NULL));
    MISUSE(F, "rgb", sprout_write_png(ctx, p, 1, 1, NULL, NULL));
    CHECK(!exists(p));
}

static void t_read_vtu(void)
{
    const char *F = "sprout_read_vtu";
    sprout_mesh *m = POISON;
    MISUSE_NOCTX(sprout_read_vtu(NULL, "x.vtu", &m));
    MISUSE(F, "out", sprout_read_vtu(ctx, "x.vtu", NULL));
    m = POISON;
    MISUSE(F, "path", sprout_read_vtu(ctx, NULL, &m));
    CHECK(m == NULL);
}

/* no arguments to misuse: outside an MPI launcher, in either build, rank 0
 * of one, and init/finalize do nothing that changes that */
static void t_mpi_init(void) { CHECK(sprout_mpi_init() == SPROUT_OK); CHECK(sprout_mpi_size() == 1); }
static void t_mpi_rank(void) { CHECK(sprout_mpi_rank() == 0); }
static void t_mpi_size(void) { CHECK(sprout_mpi_size() == 1); }
static void t_mpi_finalize(void)
{
    sprout_mpi_finalize(0);
    CHECK(sprout_mpi_rank() == 0);
}

/* ------------------------------------------------------------- coverage */

static const struct {
    const char *name;
    void (*run)(void);
} COVERED[] = {
#define T(fn) {"sprout_" #fn, t_##fn}
    T(ctx_create), T(ctx_destroy), T(threads), T(errmsg), T(errcode), T(set_error),
    T(set_log), T(interrupt), T(last_stats_sized),
    T(option_set), T(option_set_number), T(option_number), T(option_get), T(option_info),
    T(mesh_cube), T(mesh_box), T(mesh_sphere), T(mesh_sheet), T(mesh_disc),
    T(mesh_extrude), T(mesh_perturb), T(mesh_from_arrays), T(mesh_read_msh), T(mesh_read_msh_surface),
    T(mesh_destroy), T(mesh_reset), T(mesh_type), T(mesh_num_vertices),
    T(mesh_num_elements), T(mesh_positions), T(mesh_initial_positions), T(mesh_elements),
    T(mesh_vertex_on_surface), T(mesh_time), T(mesh_step_number), T(mesh_element_volume),
    T(mesh_element_quality), T(mesh_dihedral_range), T(mesh_num_sets), T(mesh_set_name),
    T(mesh_set_vertices), T(mesh_num_element_sets), T(mesh_element_set_name),
    T(mesh_element_set), T(mesh_fix), T(mesh_set_element_young),
    T(field_count), T(field_name), T(field_find), T(field_add), T(field_read),
    T(field_write), T(field_was_set), T(field_set_diffusion), T(field_set_decay),
    T(field_diffusion), T(field_decay), T(field_production), T(field_clamp),
    T(field_clamps), T(mesh_output), T(mesh_output_element), T(step), T(mesh_shape_sized), T(mesh_refine),
    T(mesh_elide), T(write_vtu), T(write_msh), T(write_pvd), T(run),
    T(run_with), T(run_opts_init), T(state_write), T(state_read),
    T(version), T(version_number), T(render_opts_init), T(render_rgb), T(render_png), T(write_png), T(read_vtu),
    T(mpi_init), T(mpi_rank), T(mpi_size), T(mpi_finalize),
#undef T
};
enum { NCOVERED = sizeof COVERED / sizeof COVERED[0] };

static int covered(const char *name)
{
    for (int i = 0; i < NCOVERED; i++)
        if (strcmp(COVERED[i].name, name) == 0)
            return 1;
    return 0;
}

/* The functions sprout.h declares: identifiers sprout_* followed by '(',
 * outside comments (typedef'd function pointers read "(*sprout_x)(" and
 * are not matched). Returns how many; names into names[]. */
static int header_functions(char names[][64], int cap)
{
    FILE *f = fopen(SPROUT_HEADER, "rb");
    if (!f) {
        fprintf(stderr, "cannot open %s\n", SPROUT_HEADER);
        exit(1);
    }
    static char text[1 << 17];
    size_t len = fread(text, 1, sizeof text - 1, f);
    CHECK_MSG(feof(f), "%s is larger than the test's buffer", SPROUT_HEADER);
    fclose(f);
    text[len] = '\0';
    for (char *p = text; (p = strstr(p, "/*"));) { /* blank the comments */
        char *q = strstr(p + 2, "*/");
        q = q ? q + 2 : text + len;
        memset(p, ' ', (size_t)(q - p));
        p = q;
    }
    for (char *p = text; (p = strstr(p, "//"));) {
        while (*p && *p != '\n')
            *p++ = ' ';
    }
    /* blank preprocessor lines (function-like macros such as
     * sprout_last_stats are spellings of the _sized functions) */
    for (char *p = text; *p;) {
        char *line = p;
        while (*line == ' ' || *line == '\t')
            line++;
        char *eol = strchr(p, '\n');
        if (!eol)
            eol = text + len;
        if (*line == '#') {
            while (eol > p && eol[-1] == '\\' && *eol) /* continued lines */
                eol = strchr(eol + 1, '\n') ? strchr(eol + 1, '\n') : text + len;
            memset(p, ' ', (size_t)(eol - p));
        }
        p = *eol ? eol + 1 : eol;
    }
    int n = 0;
    for (char *p = text; (p = strstr(p, "sprout_"));) {
        char *q = p;
        while (isalnum((unsigned char)*q) || *q == '_')
            q++;
        int starts_word = p == text || !(isalnum((unsigned char)p[-1]) || p[-1] == '_');
        char *r = q;
        while (isspace((unsigned char)*r))
            r++;
        if (starts_word && *r == '(' && q - p < 64) {
            int dup = 0;
            for (int i = 0; i < n; i++)
                dup |= strncmp(names[i], p, (size_t)(q - p)) == 0 && names[i][q - p] == '\0';
            if (!dup && n < cap) {
                memcpy(names[n], p, (size_t)(q - p));
                names[n][q - p] = '\0';
                n++;
            }
        }
        p = q;
    }
    return n;
}

int main(void)
{
    static char declared[256][64];
    int nd = header_functions(declared, 256);
    for (int i = 0; i < nd; i++)
        CHECK_MSG(covered(declared[i]), "%s is declared in sprout.h but has no misuse test here",
                  declared[i]);
    for (int i = 0; i < NCOVERED; i++) {
        int found = 0;
        for (int k = 0; k < nd; k++)
            found |= strcmp(declared[k], COVERED[i].name) == 0;
        CHECK_MSG(found, "%s is tested here but not declared in sprout.h", COVERED[i].name);
    }
    printf("sprout.h declares %d functions, %d covered here\n", nd, NCOVERED);

    int crashed = 0;
    for (int i = 0; i < NCOVERED; i++) {
        fflush(NULL);
        pid_t pid = fork();
        if (pid < 0) {
            perror("fork");
            return 1;
        }
        if (pid == 0) {
            check_failures = 0; /* the parent's count so far is not this child's */
            setup();
            COVERED[i].run();
            teardown();
            exit(check_failures ? 2 : 0);
        }
        int status = 0;
        if (waitpid(pid, &status, 0) != pid) {
            perror("waitpid");
            return 1;
        }
        if (WIFSIGNALED(status)) {
            fprintf(stderr, "%s: crashed (signal %d)\n", COVERED[i].name, WTERMSIG(status));
            crashed++;
        } else if (WEXITSTATUS(status) == 2) {
            fprintf(stderr, "%s: checks failed\n", COVERED[i].name);
        } else if (WEXITSTATUS(status) != 0) {
            fprintf(stderr, "%s: crashed (exit status %d, a sanitizer report above)\n",
                    COVERED[i].name, WEXITSTATUS(status));
            crashed++;
        }
        check_failures += WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : 1;
    }
    if (crashed)
        fprintf(stderr, "%d of %d functions crashed on a bad argument\n", crashed, NCOVERED);
    CHECK_DONE();
}

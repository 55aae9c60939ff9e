/*
 * lua_sprout.c: the Lua 5.4 binding, `require "sprout"`. Built on the public
 * header sprout.h alone. Lua sees handles (meshes, field views) and
 * parameters, never matrices or the factor.
 *
 * Discipline (after liolib.c and mpv's player/lua.c):
 *  - every userdata of this file opens with a pointer to its type's tag, a
 *    static object here, and is recognised by that tag and its block size,
 *    never by its metatable alone: a script given the debug library can swap
 *    metatables, but cannot write those bytes into a block;
 *  - a Lua error never longjmps across core frames: arguments are checked
 *    before the core is called, and errors are raised after it returns;
 *  - core -> Lua calls (the interaction function) go through lua_pcall with
 *    a traceback, and the message reaches the user with file:line;
 *  - those calls are limited (instructions per call, memory of the state)
 *    and interruptible (SIGINT, SIGTERM) through one debug hook.
 * Indices are 1-based here, 0-based in C.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <lauxlib.h>
#include <lua.h>
#include <lualib.h>

#include "sprout.h"
#include "sprout_lua.h"

#define CTX_MT "sprout.context"
#define MESH_MT "sprout.mesh"
#define VIEW_MT "sprout.view"
#define CTX_KEY "sprout.ctx.instance"
#define SANDBOX_KEY "sprout.sandbox.module"

typedef struct udtag {
    const char *name;
} udtag;
static const udtag CTX_TAG = {"sprout context"}, MESH_TAG = {"sprout.mesh"},
                   VIEW_TAG = {"sprout.view"};

/* The Lua state's allocator, wrapped to count its bytes against a limit
 * (option lua_memory_mib). Allocated outside the state: it must outlive
 * every block the state frees. */
typedef struct lalloc {
    lua_Alloc orig;
    void *orig_ud;
    size_t used, limit; /* bytes; limit 0: none */
    int hit;            /* an allocation was refused for the limit */
} lalloc;

typedef struct lctx {
    const udtag *tag;
    sprout_ctx *ctx;
    int running;             /* a core step or run is calling back into Lua */
    lua_Integer instr_limit; /* option lua_instruction_limit (0: none) */
    double memory_mib;       /* option lua_memory_mib (0: none) */
    lalloc *alloc;
    int limited;             /* depth of limited calls in progress */
    lua_Integer remaining;   /* instructions left to the outermost one */
    int period, exceeded, interrupted;
    char *outdir;            /* the run's output directory (open_output) */
    int borrowed;            /* ctx is the host's (sprout_lua_open): not destroyed here, and
                                its log callback is the host's */
} lctx;

typedef struct lmesh {
    const udtag *tag;
    sprout_mesh *m;
    int busy;     /* a step or run of this mesh is in progress */
    int confined; /* made by a sandboxed model: writes only in the output directory */
    int borrowed; /* the host's (sprout_lua_push_mesh): not destroyed by the gc */
} lmesh;

enum { VIEW_FIELD, VIEW_X, VIEW_X0, VIEW_PROD };
typedef struct lview {
    const udtag *tag;
    lmesh *owner; /* kept alive by the view's user value (the mesh) */
    int kind, field, axis;
} lview;

/* The userdata at index i if it is one of ours of that type, else NULL. */
static void *test_ud(lua_State *L, int i, const udtag *tag, size_t size)
{
    if (lua_type(L, i) != LUA_TUSERDATA || lua_rawlen(L, i) != size)
        return NULL;
    void *p = lua_touserdata(L, i);
    return *(const udtag *const *)p == tag ? p : NULL;
}

/* What the value at i is, for messages: our tag's name, else its basic
 * type (never its metatable's __name, which a script can set). */
static const char *ud_kind(lua_State *L, int i)
{
    if (test_ud(L, i, &MESH_TAG, sizeof(lmesh)))
        return MESH_TAG.name;
    if (test_ud(L, i, &VIEW_TAG, sizeof(lview)))
        return VIEW_TAG.name;
    if (test_ud(L, i, &CTX_TAG, sizeof(lctx)))
        return CTX_TAG.name;
    return luaL_typename(L, i);
}

static void *check_ud(lua_State *L, int i, const udtag *tag, size_t size)
{
    void *p = test_ud(L, i, tag, size);
    if (!p)
        luaL_argerror(L, i, lua_pushfstring(L, "%s expected, got %s", tag->name, ud_kind(L, i)));
    return p;
}

/* ------------------------------------------------------------ context */

static lctx *get_lctx(lua_State *L)
{
    lua_getfield(L, LUA_REGISTRYINDEX, CTX_KEY); /* +1 ctx */
    lctx *c = test_ud(L, -1, &CTX_TAG, sizeof(lctx));
    lua_pop(L, 1);
    if (!c || !c->ctx)
        luaL_error(L, "the sprout context of this Lua state is gone");
    return c;
}

static sprout_ctx *get_ctx(lua_State *L) { return get_lctx(L)->ctx; }

/* Raise the context's error as a Lua error (after the core call returned),
 * prefixed with the calling script's file:line. */
static int raise_ctx(lua_State *L, sprout_ctx *ctx)
{
    return luaL_error(L, "%s", sprout_errmsg(ctx));
}

/* A mesh reader's error for a sandboxed model (upvalue 1 of the
 * constructors): the readers quote the text they could not parse
 * ('got ...'), which would let a model read the start of any file it
 * names; the quotes' contents are left out, the file, line and what was
 * expected stay. A trusted model gets the whole message. */
static int raise_read_error(lua_State *L, sprout_ctx *ctx)
{
    if (!lua_toboolean(L, lua_upvalueindex(1)))
        return raise_ctx(L, ctx);
    luaL_Buffer b;
    luaL_buffinit(L, &b);
    const char *m = sprout_errmsg(ctx), *q;
    while ((q = strchr(m, '\'')) && strchr(q + 1, '\'')) {
        luaL_addlstring(&b, m, (size_t)(q - m));
        luaL_addstring(&b, "(text not shown to a sandboxed model)");
        m = strchr(q + 1, '\'') + 1;
    }
    luaL_addstring(&b, m);
    luaL_pushresult(&b);
    return luaL_error(L, "%s", lua_tostring(L, -1));
}

/* The same without a position: for step errors, whose message already
 * names the step and, for a Lua failure, the script's file:line. */
static int raise_ctx_plain(lua_State *L, sprout_ctx *ctx)
{
    lua_pushstring(L, sprout_errmsg(ctx));
    return lua_error(L);
}

static void *limited_alloc(void *ud, void *ptr, size_t osize, size_t nsize)
{
    lalloc *a = ud;
    size_t old = ptr ? osize : 0; /* with no block, osize is a type code */
    if (nsize > old && a->limit && a->used - old + nsize > a->limit) {
        a->hit = 1;
        return NULL; /* Lua collects and retries, then raises LUA_ERRMEM */
    }
    void *p = a->orig(a->orig_ud, ptr, osize, nsize);
    if (p || nsize == 0)
        a->used = a->used - old + nsize;
    return p;
}

static void set_memory_limit(lctx *c)
{
    if (c->alloc)
        c->alloc->limit = (size_t)(c->memory_mib * 1048576.0);
}

static void signals_forget(lua_State *L, sprout_ctx *ctx);

static int ctx_gc(lua_State *L)
{
    lctx *c = test_ud(L, 1, &CTX_TAG, sizeof(lctx));
    if (!c)
        return 0;
    if (c->running)
        return luaL_error(L, "the sprout context is in use by a running step");
    signals_forget(L, c->ctx); /* a signal in lua_close must not reach either */
    if (c->borrowed)
        c->ctx = NULL; /* the host's, which the host destroys */
    else
        sprout_ctx_destroy(&c->ctx); /* idempotent: NULLs the pointer */
    free(c->outdir);
    c->outdir = NULL;
    if (c->alloc) { /* the state frees its remaining blocks through the original */
        lua_setallocf(L, c->alloc->orig, c->alloc->orig_ud);
        free(c->alloc);
        c->alloc = NULL;
    }
    return 0;
}

/* The progress line of a run on a terminal: step i of N, model time, the
 * last step's time and an estimate of the time left, redrawn in place
 * before each step; a stage line (the log) first erases it. */
typedef struct progress {
    int on, shown, first, total;
    double t_start, t_last;
} progress;

static double now_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void progress_clear(progress *p)
{
    if (p && p->shown) {
        fputs("\r\033[K", stdout);
        fflush(stdout);
        p->shown = 0;
    }
}

static void progress_show(progress *p, double t, int step)
{
    double now = now_seconds();
    int done = step - p->first - 1; /* steps finished before this one */
    char left[48] = "";
    if (done > 0 && p->total > done)
        snprintf(left, sizeof left, ", about %.3g s left",
                 (now - p->t_start) / done * (p->total - done));
    char last[48] = "";
    if (done > 0)
        snprintf(last, sizeof last, ", last step %.2f s", now - p->t_last);
    printf("\r\033[Kstep %d of %d, t = %.4g%s%s", step - p->first, p->total, t, last, left);
    fflush(stdout);
    p->shown = 1;
    p->t_last = now;
}

static void log_to_stdout(void *ud, const char *msg)
{
    progress_clear(ud);
    fputs(msg, stdout);
    fputc('\n', stdout);
    fflush(stdout);
}

/* ---------------------------------------------------------------- mesh */

static lmesh *check_mesh(lua_State *L, int i)
{
    lmesh *lm = check_ud(L, i, &MESH_TAG, sizeof(lmesh));
    if (!lm->m)
        luaL_error(L, "mesh has been destroyed");
    return lm;
}

/* The mesh at i, which must not be in a step or run: for what would
 * free or resize what that step is using. */
static lmesh *check_idle_mesh(lua_State *L, int i, const char *what)
{
    lmesh *lm = check_mesh(L, i);
    if (lm->busy)
        luaL_error(L, "%s: the mesh is in a step (this is its interaction function)", what);
    return lm;
}

/* Push a new mesh userdata, created "closed" (NULL) before the resource
 * exists so that a failure in between leaks nothing. Upvalue 1 of the
 * constructors says whether they are a sandboxed model's. */
static lmesh *push_mesh(lua_State *L)
{
    lmesh *lm = lua_newuserdatauv(L, sizeof *lm, 1);
    lm->tag = &MESH_TAG;
    lm->m = NULL;
    lm->busy = 0;
    lm->borrowed = 0;
    lm->confined = lua_toboolean(L, lua_upvalueindex(1));
    luaL_setmetatable(L, MESH_MT);
    lua_getfield(L, LUA_REGISTRYINDEX, CTX_KEY); /* keep the context alive */
    lua_setiuservalue(L, -2, 1);
    return lm;
}

static int mesh_gc(lua_State *L)
{
    lmesh *lm = test_ud(L, 1, &MESH_TAG, sizeof(lmesh));
    if (!lm) /* a script may have put this on another userdata */
        return luaL_argerror(L, 1, lua_pushfstring(L, "sprout.mesh expected, got %s", ud_kind(L, 1)));
    if (lm->busy)
        return luaL_error(L, "cannot destroy a mesh that is in a step");
    if (lm->borrowed)
        lm->m = NULL; /* the host's mesh (sprout_lua_push_mesh): the host destroys it */
    else
        sprout_mesh_destroy(&lm->m);
    return 0;
}

/* A table argument names only the keys it may have: a typo is an error
 * naming the key and the function, not a silent default. keys: NULL-ended. */
static void check_keys(lua_State *L, int t, const char *fname, const char *const keys[])
{
    lua_pushnil(L);
    while (lua_next(L, t)) {
        lua_pop(L, 1);
        int ok = 0;
        if (lua_type(L, -1) == LUA_TSTRING)
            for (int i = 0; keys[i] && !ok; i++)
                ok = !strcmp(lua_tostring(L, -1), keys[i]);
        if (!ok) {
            luaL_Buffer b;
            luaL_buffinit(L, &b);
            for (int i = 0; keys[i]; i++) {
                luaL_addstring(&b, i ? ", " : "");
                luaL_addstring(&b, keys[i]);
            }
            luaL_pushresult(&b);
            const char *k = lua_type(L, -2) == LUA_TSTRING ? lua_tostring(L, -2)
                                                            : luaL_typename(L, -2);
            luaL_error(L, "%s: unknown key '%s' (expected %s)", fname, k, lua_tostring(L, -1));
        }
    }
}

/* An integer option of a constructor table, checked whole and in range. */
static int opt_int(lua_State *L, int t, const char *fname, const char *key, int def, int lo, int hi)
{
    lua_getfield(L, t, key);
    if (lua_isnil(L, -1)) {
        lua_pop(L, 1);
        return def;
    }
    int isint;
    lua_Integer v = lua_tointegerx(L, -1, &isint);
    if (!isint || lua_type(L, -1) != LUA_TNUMBER)
        luaL_error(L, "%s: '%s' must be an integer, got %s", fname, key,
                   lua_type(L, -1) == LUA_TNUMBER ? lua_pushfstring(L, "%f", lua_tonumber(L, -1))
                                                   : luaL_typename(L, -1));
    if (v < lo || v > hi)
        luaL_error(L, "%s: '%s' = %I out of range %d..%d", fname, key, v, lo, hi);
    lua_pop(L, 1);
    return (int)v;
}

static double opt_number(lua_State *L, int t, const char *fname, const char *key, double def)
{
    lua_getfield(L, t, key);
    if (lua_isnil(L, -1)) {
        lua_pop(L, 1);
        return def;
    }
    if (lua_type(L, -1) != LUA_TNUMBER)
        luaL_error(L, "%s: '%s' must be a number, got %s", fname, key, luaL_typename(L, -1));
    double v = lua_tonumber(L, -1);
    lua_pop(L, 1);
    return v;
}

static int l_sphere(lua_State *L)
{
    static const char *const keys[] = {"radius", "resolution", NULL};
    luaL_checktype(L, 1, LUA_TTABLE);
    check_keys(L, 1, "sphere", keys);
    double r = opt_number(L, 1, "sphere", "radius", 1.0);
    int res = opt_int(L, 1, "sphere", "resolution", 8, INT_MIN, INT_MAX);
    sprout_ctx *ctx = get_ctx(L);
    lmesh *lm = push_mesh(L);
    if (sprout_mesh_sphere(ctx, r, res, &lm->m))
        return raise_ctx(L, ctx);
    return 1;
}

static int l_cube(lua_State *L)
{
    static const char *const keys[] = {"semidiameter", "divisions", NULL};
    luaL_checktype(L, 1, LUA_TTABLE);
    check_keys(L, 1, "cube", keys);
    double a = opt_number(L, 1, "cube", "semidiameter", 1.0);
    int n = opt_int(L, 1, "cube", "divisions", 8, INT_MIN, INT_MAX);
    sprout_ctx *ctx = get_ctx(L);
    lmesh *lm = push_mesh(L);
    if (sprout_mesh_cube(ctx, a, n, &lm->m))
        return raise_ctx(L, ctx);
    return 1;
}

/* A generated prism sheet g into lm, perturbed when the table asks (keys
 * perturb = amplitude, seed = a non-negative integer); g is consumed. */
static int finish_sheet(lua_State *L, sprout_ctx *ctx, lmesh *lm, sprout_mesh *g, double amp,
                        lua_Integer seed)
{
    if (amp == 0) {
        lm->m = g;
        return 1;
    }
    int rc = sprout_mesh_perturb(ctx, g, amp, (unsigned long long)seed, &lm->m);
    sprout_mesh_destroy(&g);
    if (rc)
        return raise_ctx(L, ctx);
    return 1;
}

static lua_Integer opt_seed(lua_State *L, int t)
{
    lua_getfield(L, t, "seed");
    lua_Integer v = luaL_optinteger(L, -1, 0);
    lua_pop(L, 1);
    if (v < 0)
        luaL_error(L, "'seed' = %I must be >= 0", v);
    return v;
}

static int l_disc(lua_State *L)
{
    static const char *const keys[] = {"radius", "thickness", "resolution", "perturb", "seed", NULL};
    luaL_checktype(L, 1, LUA_TTABLE);
    check_keys(L, 1, "disc", keys);
    double r = opt_number(L, 1, "disc", "radius", 1.0), t = opt_number(L, 1, "disc", "thickness", 0.1);
    int res = opt_int(L, 1, "disc", "resolution", 8, INT_MIN, INT_MAX);
    double amp = opt_number(L, 1, "disc", "perturb", 0);
    lua_Integer seed = opt_seed(L, 1);
    sprout_ctx *ctx = get_ctx(L);
    lmesh *lm = push_mesh(L);
    sprout_mesh *g;
    if (sprout_mesh_disc(ctx, r, t, res, &g))
        return raise_ctx(L, ctx);
    return finish_sheet(L, ctx, lm, g, amp, seed);
}

static int l_sheet(lua_State *L)
{
    static const char *const keys[] = {"lx", "ly", "thickness", "nx", "ny", "perturb", "seed", NULL};
    luaL_checktype(L, 1, LUA_TTABLE);
    check_keys(L, 1, "sheet", keys);
    double lx = opt_number(L, 1, "sheet", "lx", 1.0), ly = opt_number(L, 1, "sheet", "ly", 1.0);
    double t = opt_number(L, 1, "sheet", "thickness", 0.1);
    int nx = opt_int(L, 1, "sheet", "nx", 8, INT_MIN, INT_MAX), ny = opt_int(L, 1, "sheet", "ny", 8, INT_MIN, INT_MAX);
    double amp = opt_number(L, 1, "sheet", "perturb", 0);
    lua_Integer seed = opt_seed(L, 1);
    sprout_ctx *ctx = get_ctx(L);
    lmesh *lm = push_mesh(L);
    sprout_mesh *g;
    if (sprout_mesh_sheet(ctx, lx, ly, t, nx, ny, &g))
        return raise_ctx(L, ctx);
    return finish_sheet(L, ctx, lm, g, amp, seed);
}

/* sprout.extrude{path = "surface.msh" | xyz = {x1, y1, z1, ...},
 * triangles = {a, b, c, ...} (1-based), thickness = 0.1, perturb, seed} */
static int l_extrude(lua_State *L)
{
    static const char *const keys[] = {"path", "xyz", "triangles", "thickness", "perturb", "seed", NULL};
    luaL_checktype(L, 1, LUA_TTABLE);
    check_keys(L, 1, "extrude", keys);
    double t = opt_number(L, 1, "extrude", "thickness", 0.1);
    double amp = opt_number(L, 1, "extrude", "perturb", 0);
    lua_Integer seed = opt_seed(L, 1);
    lua_getfield(L, 1, "path");
    lua_getfield(L, 1, "xyz");
    lua_getfield(L, 1, "triangles");
    int has_path = !lua_isnil(L, -3), has_xyz = !lua_isnil(L, -2), has_tri = !lua_isnil(L, -1);
    if (has_path == (has_xyz || has_tri))
        return luaL_error(L, "extrude: give either 'path' (a Gmsh surface mesh) or 'xyz' and 'triangles'");
    sprout_ctx *ctx = get_ctx(L);
    sprout_mesh *g = NULL;
    if (has_path) {
        if (lua_type(L, -3) != LUA_TSTRING)
            return luaL_error(L, "extrude: 'path' must be a string, got %s", luaL_typename(L, -3));
        const char *path = lua_tostring(L, -3);
        lmesh *lm = push_mesh(L);
        if (sprout_mesh_read_msh_surface(ctx, path, t, &g))
            return raise_read_error(L, ctx);
        return finish_sheet(L, ctx, lm, g, amp, seed);
    }
    if (!lua_istable(L, -2) || !lua_istable(L, -1))
        return luaL_error(L, "extrude: 'xyz' and 'triangles' must both be tables");
    int ix = lua_absindex(L, -2), it = lua_absindex(L, -1);
    lua_Integer nx = luaL_len(L, ix), nc = luaL_len(L, it);
    if (nx % 3 || nc % 3 || nx <= 0 || nc <= 0)
        return luaL_error(L, "extrude: need 3 coordinates per vertex and 3 vertices per triangle (got %I and %I numbers)",
                          nx, nc);
    if (nx / 3 > INT_MAX / 2 || nc / 3 > INT_MAX / 6)
        return luaL_error(L, "extrude: %I coordinates, %I vertex numbers: too many", nx, nc);
    double *x = lua_newuserdatauv(L, (size_t)nx * sizeof *x, 0);
    int *c = lua_newuserdatauv(L, (size_t)nc * sizeof *c, 0);
    for (lua_Integer i = 0; i < nx; i++) {
        lua_geti(L, ix, i + 1);
        if (lua_type(L, -1) != LUA_TNUMBER)
            return luaL_error(L, "extrude: xyz[%I] is %s, not a number", i + 1, luaL_typename(L, -1));
        x[i] = lua_tonumber(L, -1);
        lua_pop(L, 1);
    }
    for (lua_Integer i = 0; i < nc; i++) {
        lua_geti(L, it, i + 1);
        int isint;
        lua_Integer v = lua_tointegerx(L, -1, &isint);
        if (!isint || v < 1 || v > nx / 3)
            return luaL_error(L, "extrude: triangles[%I] is not a vertex number in 1..%I", i + 1, nx / 3);
        c[i] = (int)v - 1;
        lua_pop(L, 1);
    }
    lmesh *lm = push_mesh(L);
    if (sprout_mesh_extrude(ctx, (int)(nx / 3), x, (int)(nc / 3), c, t, &g))
        return raise_ctx(L, ctx);
    return finish_sheet(L, ctx, lm, g, amp, seed);
}

/* {a, b, c}: exactly three numbers */
static void read_triple(lua_State *L, int t, const char *key, double out[3], double def)
{
    lua_getfield(L, t, key);
    for (int k = 0; k < 3; k++)
        out[k] = def;
    if (lua_istable(L, -1)) {
        int n = 0;
        lua_pushnil(L);
        while (lua_next(L, -2)) {
            lua_pop(L, 1);
            n++;
        }
        for (int k = 0; k < 3; k++) {
            lua_geti(L, -1, k + 1);
            if (lua_type(L, -1) != LUA_TNUMBER || n != 3)
                luaL_error(L, "box: '%s' must be a table of three numbers {x, y, z}, got %d entries%s",
                           key, n, lua_type(L, -1) == LUA_TNUMBER || n != 3 ? "" : " (not all numbers)");
            out[k] = lua_tonumber(L, -1);
            lua_pop(L, 1);
        }
    } else if (!lua_isnil(L, -1)) {
        luaL_error(L, "box: '%s' must be a table of three numbers {x, y, z}, got %s", key,
                   luaL_typename(L, -1));
    }
    lua_pop(L, 1);
}

static int l_box(lua_State *L)
{
    static const char *const keys[] = {"half", "divisions", NULL};
    luaL_checktype(L, 1, LUA_TTABLE);
    check_keys(L, 1, "box", keys);
    double half[3], nd[3];
    int n[3];
    read_triple(L, 1, "half", half, 1.0);
    read_triple(L, 1, "divisions", nd, 8);
    for (int k = 0; k < 3; k++) {
        if (nd[k] != floor(nd[k]) || !(fabs(nd[k]) <= INT_MAX))
            return luaL_error(L, "box: divisions[%d] = %f is not an integer", k + 1, nd[k]);
        n[k] = (int)nd[k];
    }
    sprout_ctx *ctx = get_ctx(L);
    lmesh *lm = push_mesh(L);
    if (sprout_mesh_box(ctx, half, n, &lm->m))
        return raise_ctx(L, ctx);
    return 1;
}

static int l_load_msh(lua_State *L)
{
    const char *path = luaL_checkstring(L, 1);
    sprout_ctx *ctx = get_ctx(L);
    lmesh *lm = push_mesh(L);
    if (sprout_mesh_read_msh(ctx, path, &lm->m))
        return raise_read_error(L, ctx);
    return 1;
}

static int l_from_arrays(lua_State *L)
{
    /* sprout.mesh_from_arrays({x1,y1,z1, ...}, {a,b,c,d, ...}) (1-based) */
    luaL_checktype(L, 1, LUA_TTABLE);
    luaL_checktype(L, 2, LUA_TTABLE);
    lua_Integer nx = luaL_len(L, 1), nc = luaL_len(L, 2);
    if (nx % 3 || nc % 4 || nx <= 0 || nc <= 0)
        return luaL_error(L, "mesh_from_arrays: need 3 coordinates per vertex, 4 vertices per tet");
    if (nx / 3 > INT_MAX || nc / 4 > INT_MAX) /* a __len can claim anything */
        return luaL_error(L, "mesh_from_arrays: %I coordinates, %I vertex numbers: more than %d vertices or elements",
                          nx, nc, INT_MAX);
    double *x = lua_newuserdatauv(L, (size_t)nx * sizeof *x, 0);
    int *c = lua_newuserdatauv(L, (size_t)nc * sizeof *c, 0);
    for (lua_Integer i = 0; i < nx; i++) {
        lua_geti(L, 1, i + 1);
        x[i] = luaL_checknumber(L, -1);
        lua_pop(L, 1);
    }
    for (lua_Integer i = 0; i < nc; i++) {
        lua_geti(L, 2, i + 1);
        lua_Integer v = luaL_checkinteger(L, -1);
        if (v < 1 || v > nx / 3)
            return luaL_error(L, "mesh_from_arrays: tets[%I] = %I out of range 1..%I", i + 1, v, nx / 3);
        c[i] = (int)v - 1;
        lua_pop(L, 1);
    }
    sprout_ctx *ctx = get_ctx(L);
    lmesh *lm = push_mesh(L);
    if (sprout_mesh_from_arrays(ctx, SPROUT_T4, (int)(nx / 3), x, (int)(nc / 4), c, &lm->m))
        return raise_ctx(L, ctx);
    return 1;
}

static int check_vertex(lua_State *L, const sprout_mesh *m, int arg)
{
    lua_Integer i = luaL_checkinteger(L, arg);
    int n = sprout_mesh_num_vertices(m);
    if (i < 1 || i > n)
        luaL_error(L, "vertex %I out of range 1..%d", i, n);
    return (int)i - 1;
}

static int check_element(lua_State *L, const sprout_mesh *m, int arg)
{
    lua_Integer e = luaL_checkinteger(L, arg);
    int n = sprout_mesh_num_elements(m);
    if (e < 1 || e > n)
        luaL_error(L, "element %I out of range 1..%d", e, n);
    return (int)e - 1;
}

static int m_nvertices(lua_State *L)
{
    lua_pushinteger(L, sprout_mesh_num_vertices(check_mesh(L, 1)->m));
    return 1;
}

static int m_nelements(lua_State *L)
{
    lua_pushinteger(L, sprout_mesh_num_elements(check_mesh(L, 1)->m));
    return 1;
}

static int push_xyz(lua_State *L, const double *x, int i)
{
    lua_pushnumber(L, x[3 * i]);
    lua_pushnumber(L, x[3 * i + 1]);
    lua_pushnumber(L, x[3 * i + 2]);
    return 3;
}

static int m_position(lua_State *L)
{
    sprout_mesh *m = check_mesh(L, 1)->m;
    return push_xyz(L, sprout_mesh_positions(m), check_vertex(L, m, 2));
}

static int m_initial_position(lua_State *L)
{
    sprout_mesh *m = check_mesh(L, 1)->m;
    return push_xyz(L, sprout_mesh_initial_positions(m), check_vertex(L, m, 2));
}

static int m_displacement_rate(lua_State *L)
{
    sprout_mesh *m = check_mesh(L, 1)->m;
    int i = check_vertex(L, m, 2);
    const double *u = sprout_mesh_output(m, SPROUT_OUT_DISPLACEMENT_RATE);
    if (!u)
        return luaL_error(L, "displacement_rate: no step has been taken yet");
    return push_xyz(L, u, i);
}

static int m_on_surface(lua_State *L)
{
    sprout_mesh *m = check_mesh(L, 1)->m;
    lua_pushboolean(L, sprout_mesh_vertex_on_surface(m, check_vertex(L, m, 2)));
    return 1;
}

static int m_time(lua_State *L)
{
    lua_pushnumber(L, sprout_mesh_time(check_mesh(L, 1)->m));
    return 1;
}

static int m_stepnum(lua_State *L)
{
    lua_pushinteger(L, sprout_mesh_step_number(check_mesh(L, 1)->m));
    return 1;
}

static int m_volume(lua_State *L)
{
    sprout_mesh *m = check_mesh(L, 1)->m;
    lua_pushnumber(L, sprout_mesh_element_volume(m, check_element(L, m, 2)));
    return 1;
}

static int m_quality(lua_State *L)
{
    sprout_mesh *m = check_mesh(L, 1)->m;
    lua_pushnumber(L, sprout_mesh_element_quality(m, check_element(L, m, 2)));
    return 1;
}

static int m_element(lua_State *L)
{
    sprout_mesh *m = check_mesh(L, 1)->m;
    int e = check_element(L, m, 2), np = sprout_mesh_type(m);
    const int *c = sprout_mesh_elements(m) + np * e;
    for (int a = 0; a < np; a++)
        lua_pushinteger(L, c[a] + 1);
    return np;
}

static int m_dihedral_range(lua_State *L)
{
    double lo, hi;
    sprout_mesh_dihedral_range(check_mesh(L, 1)->m, &lo, &hi);
    lua_pushnumber(L, lo);
    lua_pushnumber(L, hi);
    return 2;
}

static const char *const OUTPUT_NAMES[] = {
    "specified_growth", "resultant_growth", "residual_strain_rate", "vorticity", "polarity",
    "polarity2",        "residual_strain",  NULL};
static const int OUTPUT_IDS[] = {SPROUT_OUT_SPECIFIED_GROWTH, SPROUT_OUT_RESULTANT_GROWTH,
                                 SPROUT_OUT_RESIDUAL_RATE,    SPROUT_OUT_VORTICITY,
                                 SPROUT_OUT_POLARITY,         SPROUT_OUT_POLARITY2,
                                 SPROUT_OUT_RESIDUAL_STRAIN};
static const int OUTPUT_SIZES[] = {9, 9, 9, 3, 3, 3, 9};

/* m:output(name, e) -> the 9 or 3 numbers of element e */
static int m_output(lua_State *L)
{
    sprout_mesh *m = check_mesh(L, 1)->m;
    int which = luaL_checkoption(L, 2, NULL, OUTPUT_NAMES);
    int e = check_element(L, m, 3);
    double v[9 * 6]; /* the most: a prism's residual strain, 9 at each of 6 points */
    int rc = sprout_mesh_output_element(m, OUTPUT_IDS[which], e, v);
    int n = OUTPUT_SIZES[which];
    if (rc && sprout_mesh_step_number(m) > 0)
        return luaL_error(L, "output %s: not kept: the last step ran with option "
                          "element_outputs = none", OUTPUT_NAMES[which]);
    if (rc)
        return luaL_error(L, "output %s: no step has been taken yet", OUTPUT_NAMES[which]);
    /* the retained strain is kept per quadrature point: 6 in a prism
     * (optional argument 4 picks one, 1-based; default the first) */
    int nq = OUTPUT_IDS[which] == SPROUT_OUT_RESIDUAL_STRAIN && sprout_mesh_type(m) == SPROUT_P6 ? 6 : 1;
    lua_Integer q = luaL_optinteger(L, 4, 1);
    if (q < 1 || q > nq)
        return luaL_error(L, "output %s: quadrature point %d out of range 1..%d",
                          OUTPUT_NAMES[which], (int)q, nq);
    for (int k = 0; k < n; k++)
        lua_pushnumber(L, v[(size_t)n * (size_t)(q - 1) + k]);
    return n;
}

static int m_fix(lua_State *L)
{
    sprout_mesh *m = check_mesh(L, 1)->m;
    int v = check_vertex(L, m, 2);
    const char *axes = luaL_optstring(L, 3, "xyz");
    int mask = 0;
    for (const char *p = axes; *p; p++) {
        if (*p == 'x')
            mask |= 1;
        else if (*p == 'y')
            mask |= 2;
        else if (*p == 'z')
            mask |= 4;
        else
            return luaL_error(L, "fix: axes must be letters of 'xyz' (got '%s')", axes);
    }
    sprout_ctx *ctx = get_ctx(L);
    if (sprout_mesh_fix(ctx, m, v, mask))
        return raise_ctx(L, ctx);
    return 0;
}

static int m_set_young(lua_State *L)
{
    sprout_mesh *m = check_mesh(L, 1)->m;
    int e = check_element(L, m, 2);
    double E = luaL_checknumber(L, 3);
    sprout_ctx *ctx = get_ctx(L);
    if (sprout_mesh_set_element_young(ctx, m, e, E))
        return raise_ctx(L, ctx);
    return 0;
}

static int m_shape(lua_State *L)
{
    sprout_mesh *m = check_mesh(L, 1)->m;
    sprout_ctx *ctx = get_ctx(L);
    sprout_shape s;
    if (sprout_mesh_shape(ctx, m, &s))
        return raise_ctx(L, ctx);
    lua_createtable(L, 0, 5);
    lua_pushnumber(L, s.volume);
    lua_setfield(L, -2, "volume");
    lua_pushnumber(L, s.area);
    lua_setfield(L, -2, "area");
    lua_createtable(L, 3, 0);
    for (int k = 0; k < 3; k++) {
        lua_pushnumber(L, s.centroid[k]);
        lua_rawseti(L, -2, k + 1);
    }
    lua_setfield(L, -2, "centroid");
    lua_createtable(L, 3, 0);
    for (int k = 0; k < 3; k++) {
        lua_pushnumber(L, s.extent[k]);
        lua_rawseti(L, -2, k + 1);
    }
    lua_setfield(L, -2, "extents");
    lua_createtable(L, 3, 0);
    for (int k = 0; k < 3; k++) {
        lua_createtable(L, 3, 0);
        for (int j = 0; j < 3; j++) {
            lua_pushnumber(L, s.axes[k][j]);
            lua_rawseti(L, -2, j + 1);
        }
        lua_rawseti(L, -2, k + 1);
    }
    lua_setfield(L, -2, "axes");
    return 1;
}

/* ------------------------------------------------------ output directory
 * A sandboxed model writes files only inside its run's output directory:
 * names are relative, without "." or ".." components, and no symbolic link
 * is followed on the way (each directory is entered with O_NOFOLLOW from
 * the one before). The directory itself is the user's choice (-o). */

static int mkdir_p(const char *dir)
{
    char buf[PATH_MAX];
    size_t n = strlen(dir);
    if (n == 0 || n >= sizeof buf)
        return -1;
    memcpy(buf, dir, n + 1);
    for (size_t i = 1; i <= n; i++)
        if (buf[i] == '/' || buf[i] == 0) {
            char ch = buf[i];
            buf[i] = 0;
            if (mkdir(buf, 0777) != 0 && errno != EEXIST)
                return -1;
            buf[i] = ch;
        }
    return 0;
}

/* Check name and enter its directories below the output directory
 * (creating them if create); returns a descriptor of the last directory and
 * sets *last to the final component, or raises. */
static int enter_output_dirs(lua_State *L, const char *what, const char *name, int create,
                             const char **last)
{
    lctx *c = get_lctx(L);
    if (!c->outdir)
        luaL_error(L, "%s: no output directory yet (it is the run's: -o DIR, or out/NAME)", what);
    size_t len = strlen(name);
    if (len == 0 || len >= PATH_MAX || name[0] == '/')
        luaL_error(L, "%s: '%s' refused: give a name relative to the output directory %s", what,
                   name, c->outdir);
    for (const char *p = name; *p;) {
        const char *e = strchr(p, '/');
        size_t k = e ? (size_t)(e - p) : strlen(p);
        if (k == 0 || (k == 1 && p[0] == '.') || (k == 2 && p[0] == '.' && p[1] == '.'))
            luaL_error(L, "%s: '%s' refused: empty, '.' and '..' components are not allowed "
                       "(files stay inside the output directory %s)", what, name, c->outdir);
        p += k + (e != NULL);
    }
    if (create && mkdir_p(c->outdir) != 0)
        luaL_error(L, "%s: cannot create the output directory %s: %s", what, c->outdir,
                   strerror(errno));
    int fd = open(c->outdir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0)
        luaL_error(L, "%s: %s: %s", what, c->outdir, strerror(errno));
    const char *p = name;
    char comp[NAME_MAX + 1];
    for (const char *e; (e = strchr(p, '/')); p = e + 1) {
        size_t k = (size_t)(e - p);
        if (k > NAME_MAX) {
            close(fd);
            luaL_error(L, "%s: '%s': a component is longer than %d bytes", what, name, NAME_MAX);
        }
        memcpy(comp, p, k);
        comp[k] = 0;
        int sub = openat(fd, comp, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
        if (sub < 0 && errno == ENOENT && create && mkdirat(fd, comp, 0777) == 0)
            sub = openat(fd, comp, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
        if (sub < 0) {
            int err = errno;
            close(fd);
            luaL_error(L, "%s: '%s' refused: %s%s", what, name, comp,
                       err == ELOOP || err == ENOTDIR ? " is not a directory (or is a symbolic link)"
                                                      : lua_pushfstring(L, ": %s", strerror(err)));
        }
        close(fd);
        fd = sub;
    }
    *last = p;
    return fd;
}

/* Push the full path of name inside the output directory, for the core's
 * writers (which write NAME.tmp and rename it onto NAME: a symbolic link
 * there is replaced, never followed). */
static const char *push_output_path(lua_State *L, const char *what, const char *name)
{
    const char *last;
    int fd = enter_output_dirs(L, what, name, 1, &last);
    close(fd);
    return lua_pushfstring(L, "%s/%s", get_lctx(L)->outdir, name);
}

static int close_output(lua_State *L)
{
    luaL_Stream *p = luaL_checkudata(L, 1, LUA_FILEHANDLE);
    int ok = fclose(p->f) == 0;
    return luaL_fileresult(L, ok, NULL);
}

/* sprout.open_output(name [, mode = "w"]) -> a Lua file inside the run's
 * output directory (modes r, w, a, with + and b) */
static int l_open_output(lua_State *L)
{
    const char *name = luaL_checkstring(L, 1);
    const char *mode = luaL_optstring(L, 2, "w");
    int flags;
    const char *m = mode;
    if (*m == 'r')
        flags = 0;
    else if (*m == 'w')
        flags = O_CREAT | O_TRUNC;
    else if (*m == 'a')
        flags = O_CREAT | O_APPEND;
    else
        return luaL_error(L, "open_output: mode '%s' is not r, w or a (with + or b)", mode);
    m++;
    int plus = *m == '+';
    m += plus;
    m += *m == 'b';
    if (*m)
        return luaL_error(L, "open_output: mode '%s' is not r, w or a (with + or b)", mode);
    flags |= plus ? O_RDWR : (*mode == 'r' ? O_RDONLY : O_WRONLY);
    const char *last;
    int dir = enter_output_dirs(L, "open_output", name, *mode != 'r', &last);
    int fd = openat(dir, last, flags | O_NOFOLLOW | O_CLOEXEC, 0666);
    int err = errno;
    close(dir);
    if (fd < 0)
        return luaL_error(L, "open_output: '%s': %s", name,
                          err == ELOOP ? "is a symbolic link (refused)" : strerror(err));
    if (luaL_getmetatable(L, LUA_FILEHANDLE) == LUA_TNIL) { /* a host without io */
        luaL_requiref(L, LUA_IOLIBNAME, luaopen_io, 0);
        lua_pop(L, 1);
    }
    lua_pop(L, 1);
    luaL_Stream *p = lua_newuserdatauv(L, sizeof *p, 0);
    p->closef = NULL; /* a closed file until fdopen succeeds */
    luaL_setmetatable(L, LUA_FILEHANDLE);
    p->f = fdopen(fd, mode);
    if (!p->f) {
        err = errno;
        close(fd);
        return luaL_error(L, "open_output: '%s': %s", name, strerror(err));
    }
    p->closef = close_output;
    return 1;
}

/* The path a mesh writer may use: any for a trusted mesh, one inside the
 * output directory for a sandboxed model's. */
static const char *writer_path(lua_State *L, lmesh *lm, int arg, const char *what)
{
    const char *path = luaL_checkstring(L, arg);
    return lm->confined ? push_output_path(L, what, path) : path;
}

/* For lua/lua_render.c, the binding's other file: its handles have one
 * definition, here (declared there; not exported from the module). */
sprout_ctx *sprout_lua_ctx(lua_State *L) { return get_ctx(L); }
sprout_mesh *sprout_lua_check_mesh(lua_State *L, int i) { return check_mesh(L, i)->m; }
int sprout_lua_mesh_confined(lua_State *L, int i) { return check_mesh(L, i)->confined; }
sprout_mesh **sprout_lua_new_mesh(lua_State *L) { return &push_mesh(L)->m; }
const char *sprout_lua_writer_path(lua_State *L, int mesh, int path, const char *what)
{
    return writer_path(L, check_mesh(L, mesh), lua_absindex(L, path), what);
}

static int m_write_msh(lua_State *L)
{
    lmesh *lm = check_mesh(L, 1);
    sprout_mesh *m = lm->m;
    const char *path = writer_path(L, lm, 2, "write_msh");
    sprout_ctx *ctx = get_ctx(L);
    if (sprout_write_msh(ctx, m, path))
        return raise_ctx(L, ctx);
    return 0;
}

/* m:write_state(path), m:read_state(path): the whole state of the mesh,
 * the options and the solver (docs/checkpoint.md) */
static int m_write_state(lua_State *L)
{
    lmesh *lm = check_mesh(L, 1);
    sprout_mesh *m = lm->m;
    const char *path = writer_path(L, lm, 2, "write_state");
    sprout_ctx *ctx = get_ctx(L);
    if (sprout_state_write(ctx, m, path))
        return raise_ctx(L, ctx);
    return 0;
}

static int m_read_state(lua_State *L)
{
    /* it replaces the mesh: not from the mesh's own interaction function */
    sprout_mesh *m = check_idle_mesh(L, 1, "read_state")->m;
    const char *path = luaL_checkstring(L, 2);
    sprout_ctx *ctx = get_ctx(L);
    if (sprout_state_read(ctx, m, path))
        return raise_ctx(L, ctx);
    return 0;
}

static int m_reset(lua_State *L)
{
    sprout_mesh_reset(check_idle_mesh(L, 1, "reset")->m);
    return 0;
}

static int m_write_vtu(lua_State *L)
{
    lmesh *lm = check_mesh(L, 1);
    sprout_mesh *m = lm->m;
    const char *path = writer_path(L, lm, 2, "write_vtu");
    sprout_ctx *ctx = get_ctx(L);
    if (sprout_write_vtu(ctx, m, path))
        return raise_ctx(L, ctx);
    return 0;
}

/* m:set(name) -> array of 1-based vertex indices of a named set */
static int m_set(lua_State *L)
{
    sprout_mesh *m = check_mesh(L, 1)->m;
    const char *name = luaL_checkstring(L, 2);
    sprout_ctx *ctx = get_ctx(L);
    int n;
    const int *v;
    if (sprout_mesh_set_vertices(ctx, m, name, &n, &v))
        return raise_ctx(L, ctx);
    lua_createtable(L, n, 0);
    for (int i = 0; i < n; i++) {
        lua_pushinteger(L, v[i] + 1);
        lua_rawseti(L, -2, i + 1);
    }
    return 1;
}

static int m_sets(lua_State *L)
{
    sprout_mesh *m = check_mesh(L, 1)->m;
    int n = sprout_mesh_num_sets(m);
    lua_createtable(L, n, 0);
    for (int i = 0; i < n; i++) {
        lua_pushstring(L, sprout_mesh_set_name(m, i));
        lua_rawseti(L, -2, i + 1);
    }
    return 1;
}

/* m:element_set(name) -> array of 1-based element indices of a named
 * element set (sorted) */
static int m_element_set(lua_State *L)
{
    sprout_mesh *m = check_mesh(L, 1)->m;
    const char *name = luaL_checkstring(L, 2);
    sprout_ctx *ctx = get_ctx(L);
    int n;
    const int *e;
    if (sprout_mesh_element_set(ctx, m, name, &n, &e))
        return raise_ctx(L, ctx);
    lua_createtable(L, n, 0);
    for (int i = 0; i < n; i++) {
        lua_pushinteger(L, e[i] + 1);
        lua_rawseti(L, -2, i + 1);
    }
    return 1;
}

static int m_element_sets(lua_State *L)
{
    sprout_mesh *m = check_mesh(L, 1)->m;
    int n = sprout_mesh_num_element_sets(m);
    lua_createtable(L, n, 0);
    for (int i = 0; i < n; i++) {
        lua_pushstring(L, sprout_mesh_element_set_name(m, i));
        lua_rawseti(L, -2, i + 1);
    }
    return 1;
}

/* m:vertices_where(pred [, "initial"|"current"]) -> array of indices of the
 * vertices whose position satisfies pred(x, y, z) (initial positions by
 * default, so organisers stay with the tissue). */
static int m_vertices_where(lua_State *L)
{
    lmesh *lm = check_mesh(L, 1);
    luaL_checktype(L, 2, LUA_TFUNCTION);
    static const char *const which[] = {"initial", "current", NULL};
    int cur = luaL_checkoption(L, 3, "initial", which);
    int k = 0;
    lua_newtable(L);
    /* the predicate may change the mesh (refine it by a step): positions
     * and count are read afresh for each vertex */
    for (int i = 0; i < sprout_mesh_num_vertices(check_mesh(L, 1)->m); i++) {
        sprout_mesh *m = lm->m;
        lua_pushvalue(L, 2);
        push_xyz(L, cur ? sprout_mesh_positions(m) : sprout_mesh_initial_positions(m), i);
        lua_call(L, 3, 1);
        if (lua_toboolean(L, -1)) {
            lua_pushinteger(L, i + 1);
            lua_rawseti(L, -3, ++k);
        }
        lua_pop(L, 1);
    }
    return 1;
}

/* ---------------------------------------------------------------- views
 * A view is an array-like handle on a morphogen or a coordinate:
 * v[i] reads, v[i] = x writes (morphogens only), #v is the vertex count. */

static lview *push_view(lua_State *L, int mesh_idx, lmesh *owner, int kind, int field, int axis)
{
    mesh_idx = lua_absindex(L, mesh_idx);
    lview *v = lua_newuserdatauv(L, sizeof *v, 1);
    v->tag = &VIEW_TAG;
    v->owner = owner;
    v->kind = kind;
    v->field = field;
    v->axis = axis;
    luaL_setmetatable(L, VIEW_MT);
    lua_pushvalue(L, mesh_idx);
    lua_setiuservalue(L, -2, 1);
    return v;
}

static lview *check_view(lua_State *L, int i) { return check_ud(L, i, &VIEW_TAG, sizeof(lview)); }

/* The mesh of a view, which may have been destroyed (m:__close) since. */
static sprout_mesh *view_mesh(lua_State *L, const lview *v)
{
    if (!v->owner->m)
        luaL_error(L, "the mesh of this view has been destroyed");
    return v->owner->m;
}

/* What a view shows, for messages: "KPAR", "production of KPAR", "x". */
static const char *view_label(lua_State *L, const lview *v)
{
    sprout_mesh *m = view_mesh(L, v);
    if (v->kind == VIEW_FIELD)
        return lua_pushstring(L, sprout_field_name(m, v->field));
    if (v->kind == VIEW_PROD)
        return lua_pushfstring(L, "production of %s", sprout_field_name(m, v->field));
    return lua_pushfstring(L, "%s%c", v->kind == VIEW_X ? "" : "initial ", "xyz"[v->axis]);
}

/* The 0-based index of the 1-based index at stack slot i, which must be an
 * integer (a float with an integral value is one) in 1..n; anything else is
 * an error naming the value as given, what it indexes and the range. */
static int check_index(lua_State *L, int i, lua_Integer n, const char *what)
{
    if (lua_type(L, i) != LUA_TNUMBER)
        luaL_error(L, "%s: index must be an integer in 1..%I, got %s", what, n, luaL_typename(L, i));
    int isint;
    lua_Integer k = lua_tointegerx(L, i, &isint);
    if (isint) {
        if (k < 1 || k > n)
            luaL_error(L, "%s: index %I out of range 1..%I", what, k, n);
        return (int)(k - 1);
    }
    lua_Number x = lua_tonumber(L, i);
    if (x == floor(x)) /* integral, but beyond lua_Integer */
        luaL_error(L, "%s: index %f out of range 1..%I", what, x, n);
    luaL_error(L, "%s: index %f is not an integer (valid 1..%I)", what, x, n);
    return -1;
}

/* the writable array behind a morphogen or production view */
static double *view_data(lua_State *L, lview *v)
{
    sprout_mesh *m = view_mesh(L, v);
    if (v->kind == VIEW_FIELD)
        return sprout_field_write(m, v->field);
    if (v->kind == VIEW_PROD) {
        sprout_ctx *ctx = get_ctx(L);
        double *p = sprout_field_production(ctx, m, v->field);
        if (!p)
            raise_ctx(L, ctx);
        return p;
    }
    luaL_error(L, "%s: vertex positions are read-only", view_label(L, v));
    return NULL;
}

/* __index and __newindex run once per element read or written in a rule's
 * loops: integer keys in range take the short way, everything else
 * (methods, floats, errors) the long one. */
static int view_index(lua_State *L)
{
    lview *v = check_view(L, 1);
    sprout_mesh *m = view_mesh(L, v);
    int n = sprout_mesh_num_vertices(m), i;
    if (lua_isinteger(L, 2) && lua_tointeger(L, 2) >= 1 && lua_tointeger(L, 2) <= n) {
        i = (int)lua_tointeger(L, 2) - 1;
    } else if (lua_type(L, 2) == LUA_TSTRING) {
        /* methods: v:fill(x), v:name() */
        lua_getfield(L, lua_upvalueindex(1), "methods");
        lua_pushvalue(L, 2);
        lua_gettable(L, -2);
        return 1;
    } else if (lua_isinteger(L, 2) && lua_tointeger(L, 2) == (lua_Integer)n + 1) {
        /* one past the end reads nil, as a sequence's does, so ipairs and
         * `while v[i] do` stop there; any other index out of range (and
         * every write out of range) is an error */
        lua_pushnil(L);
        return 1;
    } else {
        i = check_index(L, 2, n, view_label(L, v));
    }
    double x;
    if (v->kind == VIEW_FIELD)
        x = sprout_field_read(m, v->field)[i];
    else if (v->kind == VIEW_PROD)
        x = view_data(L, v)[i]; /* raises if the array cannot be allocated */
    else if (v->kind == VIEW_X)
        x = sprout_mesh_positions(m)[3 * i + v->axis];
    else
        x = sprout_mesh_initial_positions(m)[3 * i + v->axis];
    lua_pushnumber(L, x);
    return 1;
}

static int view_newindex(lua_State *L)
{
    lview *v = check_view(L, 1);
    sprout_mesh *m = view_mesh(L, v);
    int n = sprout_mesh_num_vertices(m), i;
    if (lua_isinteger(L, 2) && lua_tointeger(L, 2) >= 1 && lua_tointeger(L, 2) <= n)
        i = (int)lua_tointeger(L, 2) - 1;
    else
        i = check_index(L, 2, n, view_label(L, v));
    double x = luaL_checknumber(L, 3);
    view_data(L, v)[i] = x;
    return 0;
}

static int view_len(lua_State *L)
{
    lview *v = check_view(L, 1);
    lua_pushinteger(L, sprout_mesh_num_vertices(view_mesh(L, v)));
    return 1;
}

static int view_fill(lua_State *L)
{
    lview *v = check_view(L, 1);
    double x = luaL_checknumber(L, 2);
    if (lua_istable(L, 3)) { /* v:fill(x, {indices}) */
        lua_Integer k = luaL_len(L, 3);
        const char *what = lua_pushfstring(L, "%s:fill", view_label(L, v));
        for (lua_Integer j = 1; j <= k; j++) {
            lua_geti(L, 3, j); /* may run a metamethod: the arrays are fetched after it */
            int i = check_index(L, -1, sprout_mesh_num_vertices(view_mesh(L, v)), what);
            lua_pop(L, 1);
            view_data(L, v)[i] = x;
        }
    } else {
        double *d = view_data(L, v);
        int n = sprout_mesh_num_vertices(view_mesh(L, v));
        for (int i = 0; i < n; i++)
            d[i] = x;
    }
    return 0;
}

static int view_name(lua_State *L)
{
    view_label(L, check_view(L, 1));
    return 1;
}

/* ------------------------------------------- summaries (for the REPL)
 * A view's values, read once: v:min(), v:max(), v:sum(), v:mean(),
 * v:copy() (a plain table), and how a view and a mesh print. */

static double view_value(const lview *v, sprout_mesh *m, int i)
{
    if (v->kind == VIEW_FIELD)
        return sprout_field_read(m, v->field)[i];
    if (v->kind == VIEW_X)
        return sprout_mesh_positions(m)[3 * i + v->axis];
    return sprout_mesh_initial_positions(m)[3 * i + v->axis];
}

/* min, max, sum over the view's n values (production: its array) */
static int view_reduce(lua_State *L, lview *v, double *lo, double *hi, double *sum)
{
    sprout_mesh *m = view_mesh(L, v);
    int n = sprout_mesh_num_vertices(m);
    const double *prod = v->kind == VIEW_PROD ? view_data(L, v) : NULL;
    *lo = HUGE_VAL, *hi = -HUGE_VAL, *sum = 0;
    for (int i = 0; i < n; i++) {
        double x = prod ? prod[i] : view_value(v, m, i);
        *lo = x < *lo ? x : *lo;
        *hi = x > *hi ? x : *hi;
        *sum += x;
    }
    return n;
}

static int view_stat(lua_State *L, int which)
{
    double lo, hi, sum;
    int n = view_reduce(L, check_view(L, 1), &lo, &hi, &sum);
    double r[] = {lo, hi, sum, n ? sum / n : 0};
    lua_pushnumber(L, r[which]);
    return 1;
}
static int view_min(lua_State *L) { return view_stat(L, 0); }
static int view_max(lua_State *L) { return view_stat(L, 1); }
static int view_sum(lua_State *L) { return view_stat(L, 2); }
static int view_mean(lua_State *L) { return view_stat(L, 3); }

static int view_copy(lua_State *L)
{
    lview *v = check_view(L, 1);
    sprout_mesh *m = view_mesh(L, v);
    int n = sprout_mesh_num_vertices(m);
    lua_createtable(L, n, 0);
    const double *prod = v->kind == VIEW_PROD ? view_data(L, v) : NULL;
    for (int i = 0; i < n; i++) {
        lua_pushnumber(L, prod ? prod[i] : view_value(v, m, i));
        lua_rawseti(L, -2, i + 1);
    }
    return 1;
}

static int view_tostring(lua_State *L)
{
    lview *v = check_view(L, 1);
    double lo, hi, sum;
    int n = view_reduce(L, v, &lo, &hi, &sum);
    const char *label = view_label(L, v);
    char buf[160];
    snprintf(buf, sizeof buf, "%d values, min %.6g, max %.6g, mean %.6g", n, lo, hi, n ? sum / n : 0);
    lua_pushfstring(L, "sprout.view %s: %s", label, buf);
    return 1;
}

static int mesh_tostring(lua_State *L)
{
    lmesh *lm = check_ud(L, 1, &MESH_TAG, sizeof(lmesh));
    if (!lm->m) {
        lua_pushstring(L, "sprout.mesh (destroyed)");
        return 1;
    }
    sprout_mesh *m = lm->m;
    double vol = 0;
    for (int e = 0; e < sprout_mesh_num_elements(m); e++)
        vol += sprout_mesh_element_volume(m, e);
    luaL_Buffer b;
    luaL_buffinit(L, &b);
    char buf[200];
    snprintf(buf, sizeof buf, "sprout.mesh: %d vertices, %d %s, t = %.6g, step %d, volume %.6g, fields:",
             sprout_mesh_num_vertices(m), sprout_mesh_num_elements(m),
             sprout_mesh_type(m) == SPROUT_P6 ? "prisms" : "tetrahedra", sprout_mesh_time(m),
             sprout_mesh_step_number(m), vol);
    luaL_addstring(&b, buf);
    for (int f = 0; f < sprout_field_count(m); f++) {
        luaL_addchar(&b, ' ');
        luaL_addstring(&b, sprout_field_name(m, f));
    }
    if (sprout_field_count(m) == 0)
        luaL_addstring(&b, " none");
    luaL_pushresult(&b);
    return 1;
}

/* The morphogen named by argument arg; an unknown name is an error naming it */
static int check_field_name(lua_State *L, const sprout_mesh *m, int arg)
{
    const char *name = luaL_checkstring(L, arg);
    int f = sprout_field_find(m, name);
    if (f < 0)
        luaL_error(L, "unknown morphogen '%s' (create it with mesh:add_field)", name);
    return f;
}

/* m:field(name) -> view */
static int m_field(lua_State *L)
{
    lmesh *lm = check_mesh(L, 1);
    push_view(L, 1, lm, VIEW_FIELD, check_field_name(L, lm->m, 2), 0);
    return 1;
}

/* m:diffusion(name [, D]) -> D; m:decay(name [, a]) -> a */
static int m_diffusion(lua_State *L)
{
    lmesh *lm = check_mesh(L, 1);
    int f = check_field_name(L, lm->m, 2);
    if (!lua_isnoneornil(L, 3)) {
        double D = luaL_checknumber(L, 3);
        sprout_ctx *ctx = get_ctx(L);
        if (sprout_field_set_diffusion(ctx, lm->m, f, D))
            return raise_ctx(L, ctx);
    }
    lua_pushnumber(L, sprout_field_diffusion(lm->m, f));
    return 1;
}

static int m_decay(lua_State *L)
{
    lmesh *lm = check_mesh(L, 1);
    int f = check_field_name(L, lm->m, 2);
    if (!lua_isnoneornil(L, 3)) {
        double a = luaL_checknumber(L, 3);
        sprout_ctx *ctx = get_ctx(L);
        if (sprout_field_set_decay(ctx, lm->m, f, a))
            return raise_ctx(L, ctx);
    }
    lua_pushnumber(L, sprout_field_decay(lm->m, f));
    return 1;
}

/* m:production(name) -> view of the per-vertex production rates */
static int m_production(lua_State *L)
{
    lmesh *lm = check_mesh(L, 1);
    int f = check_field_name(L, lm->m, 2);
    sprout_ctx *ctx = get_ctx(L);
    if (!sprout_field_production(ctx, lm->m, f))
        return raise_ctx(L, ctx);
    push_view(L, 1, lm, VIEW_PROD, f, 0);
    return 1;
}

/* m:clamp(name, indices [, value]): clamp those vertices (setting their
 * value first if given); m:unclamp(name [, indices]): release them (all if
 * no indices). */
static int clamp_common(lua_State *L, int on)
{
    lmesh *lm = check_mesh(L, 1);
    int f = check_field_name(L, lm->m, 2);
    int n = sprout_mesh_num_vertices(lm->m), have_value = on && !lua_isnoneornil(L, 4);
    double value = have_value ? luaL_checknumber(L, 4) : 0;
    sprout_ctx *ctx = get_ctx(L);
    if (lua_isnoneornil(L, 3)) {
        if (on)
            return luaL_error(L, "clamp: give the vertex indices to clamp");
        for (int i = 0; i < n; i++)
            if (sprout_field_clamp(ctx, lm->m, f, i, 0))
                return raise_ctx(L, ctx);
        return 0;
    }
    luaL_checktype(L, 3, LUA_TTABLE);
    lua_Integer k = luaL_len(L, 3);
    const char *what = lua_pushfstring(L, "%s %s", on ? "clamp" : "unclamp", sprout_field_name(lm->m, f));
    for (lua_Integer j = 1; j <= k; j++) {
        lua_geti(L, 3, j); /* may run a metamethod: the mesh is looked at after it */
        int i = check_index(L, -1, sprout_mesh_num_vertices(check_mesh(L, 1)->m), what);
        lua_pop(L, 1);
        if (have_value)
            sprout_field_write(lm->m, f)[i] = value;
        if (sprout_field_clamp(ctx, lm->m, f, i, on))
            return raise_ctx(L, ctx);
    }
    return 0;
}
static int m_clamp(lua_State *L) { return clamp_common(L, 1); }
static int m_unclamp(lua_State *L) { return clamp_common(L, 0); }

static int m_clamped(lua_State *L)
{
    lmesh *lm = check_mesh(L, 1);
    int f = check_field_name(L, lm->m, 2);
    int i = check_vertex(L, lm->m, 3);
    const unsigned char *c = sprout_field_clamps(lm->m, f);
    lua_pushboolean(L, c && c[i]);
    return 1;
}

static int m_add_field(lua_State *L)
{
    lmesh *lm = check_mesh(L, 1);
    const char *name = luaL_checkstring(L, 2);
    sprout_ctx *ctx = get_ctx(L);
    int f;
    if (sprout_field_add(ctx, lm->m, name, &f))
        return raise_ctx(L, ctx);
    push_view(L, 1, lm, VIEW_FIELD, f, 0);
    return 1;
}

static int m_fields(lua_State *L)
{
    sprout_mesh *m = check_mesh(L, 1)->m;
    int n = sprout_field_count(m);
    lua_createtable(L, n, 0);
    for (int i = 0; i < n; i++) {
        lua_pushstring(L, sprout_field_name(m, i));
        lua_rawseti(L, -2, i + 1);
    }
    return 1;
}

/* m:coords() -> X, Y, Z views of current positions;
 * m:initial_coords() -> the same of the initial positions */
static int coords(lua_State *L, int kind)
{
    lmesh *lm = check_mesh(L, 1);
    for (int k = 0; k < 3; k++)
        push_view(L, 1, lm, kind, 0, k);
    return 3;
}
static int m_coords(lua_State *L) { return coords(L, VIEW_X); }
static int m_initial_coords(lua_State *L) { return coords(L, VIEW_X0); }

/* ---------------------------------------------- limits and interruption
 * One hook serves both. A limited call (the interaction function, a
 * model's top level) counts its instructions in periods of at most 2^20;
 * a caught SIGINT or SIGTERM arms the hook on every call, return and
 * instruction. Once it has fired for either, it fires on every instruction
 * until the limited call has returned, so a pcall in the script cannot
 * swallow it. */

#define HOOK_PERIOD (1 << 20)

static volatile sig_atomic_t g_pending; /* a signal not yet turned into an error */
static volatile sig_atomic_t g_caught;  /* the last signal caught */
static lua_State *volatile g_sig_L;     /* the thread whose Lua code it interrupts */
static sprout_ctx *volatile g_sig_ctx;  /* the context whose run it stops */
static int g_host_catches;              /* the host called sprout_lua_catch_signals */

static void limit_hook(lua_State *L, lua_Debug *ar)
{
    lua_getfield(L, LUA_REGISTRYINDEX, CTX_KEY);
    lctx *c = test_ud(L, -1, &CTX_TAG, sizeof(lctx));
    lua_pop(L, 1);
    if (g_pending) {
        if (c && c->limited) {
            c->interrupted = 1;
            lua_sethook(L, limit_hook, LUA_MASKCOUNT, 1);
        } else {
            g_pending = 0; /* outside a limited call: one error, as lua.c does */
            lua_sethook(L, NULL, 0, 0);
        }
        luaL_error(L, "interrupted");
    }
    if (!c || !c->limited || ar->event != LUA_HOOKCOUNT)
        return;
    if (!c->exceeded) {
        c->remaining -= c->period;
        if (c->remaining > 0) {
            c->period = c->remaining < HOOK_PERIOD ? (int)c->remaining : HOOK_PERIOD;
            lua_sethook(L, limit_hook, LUA_MASKCOUNT, c->period);
            return;
        }
        c->exceeded = 1;
        lua_sethook(L, limit_hook, LUA_MASKCOUNT, 1);
    }
    luaL_error(L, "instruction limit of %I exceeded (option lua_instruction_limit)", c->instr_limit);
}

static void on_signal(int sig)
{
    g_caught = sig;
    g_pending = sig;
    if (g_sig_ctx)
        sprout_interrupt(g_sig_ctx);
    if (g_sig_L)
        lua_sethook(g_sig_L, limit_hook, LUA_MASKCALL | LUA_MASKRET | LUA_MASKCOUNT, 1);
}

static void catch_signals(struct sigaction old[2])
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART; /* the core's writes go on; it stops after them */
    sigaction(SIGINT, &sa, old ? &old[0] : NULL);
    sigaction(SIGTERM, &sa, old ? &old[1] : NULL);
}

/* For hosts (the sprout executable): SIGINT and SIGTERM, from now on,
 * interrupt the Lua code running in L with an error and stop a run at its
 * next safe point, leaving its files complete. */
void sprout_lua_catch_signals(lua_State *L)
{
    lua_getfield(L, LUA_REGISTRYINDEX, CTX_KEY);
    lctx *c = test_ud(L, -1, &CTX_TAG, sizeof(lctx));
    lua_pop(L, 1);
    g_sig_L = L;
    g_sig_ctx = c ? c->ctx : NULL;
    g_host_catches = 1;
    catch_signals(NULL);
}

/* The state (its context) is closing: from now on a caught signal is only
 * recorded (sprout_lua_caught_signal), reaching neither. Both pointers are
 * cleared before either is freed. (Linux gives a signal sent to the
 * process to its main thread when that does not block it: the thread
 * that closes the state, so the handler never runs alongside the free:
 * before the pointers are cleared it finds the context alive, after it
 * finds none.) */
static void signals_forget(lua_State *L, sprout_ctx *ctx)
{
    lua_rawgeti(L, LUA_REGISTRYINDEX, LUA_RIDX_MAINTHREAD);
    lua_State *main = lua_tothread(L, -1);
    lua_pop(L, 1);
    if (g_sig_L == main || (ctx && g_sig_ctx == ctx)) /* set together, for this state */
        g_sig_L = NULL;
    if (ctx && g_sig_ctx == ctx)
        g_sig_ctx = NULL;
}

/* The last signal caught (0: none), for the host's exit status. */
int sprout_lua_caught_signal(void) { return g_caught; }

/* While the core runs a step or a run of L's: signals reach it (and L's
 * Lua code); then the host's dispositions come back. */
typedef struct signal_scope {
    struct sigaction old[2];
    lua_State *L, *prev_L;
    sprout_ctx *prev_ctx;
} signal_scope;

static void signals_enter(signal_scope *s, lua_State *L, sprout_ctx *ctx)
{
    s->L = L;
    s->prev_L = g_sig_L;
    s->prev_ctx = g_sig_ctx;
    g_sig_L = L;
    g_sig_ctx = ctx;
    if (!g_host_catches)
        catch_signals(s->old);
}

static void signals_leave(signal_scope *s)
{
    if (!g_host_catches) {
        sigaction(SIGINT, &s->old[0], NULL);
        sigaction(SIGTERM, &s->old[1], NULL);
    }
    g_sig_L = s->prev_L;
    g_sig_ctx = s->prev_ctx;
    /* the run has stopped for it: the hook is not needed any more */
    if (g_pending) {
        g_pending = 0;
        lua_sethook(s->L, NULL, 0, 0);
    }
}

/* lua_pcall under the limits: the outermost limited call gets the full
 * instruction budget; a hook of the host's (a profiler's) is put back
 * after it, and is left alone when there is no instruction limit. */
static int limited_pcall(lua_State *L, lctx *c, int nargs, int nres, int msgh)
{
    lua_Hook old = NULL;
    int old_mask = 0, old_count = 0, outer = c->limited++ == 0;
    if (outer) {
        old = lua_gethook(L);
        old_mask = lua_gethookmask(L);
        old_count = lua_gethookcount(L);
        if (old == limit_hook) /* ours, left by a signal: not the host's */
            old = NULL, old_mask = old_count = 0;
        c->remaining = c->instr_limit;
        c->exceeded = c->interrupted = 0;
        if (c->alloc)
            c->alloc->hit = 0;
        if (g_pending)
            lua_sethook(L, limit_hook, LUA_MASKCOUNT, 1);
        else if (c->instr_limit > 0) {
            c->period = c->instr_limit < HOOK_PERIOD ? (int)c->instr_limit : HOOK_PERIOD;
            lua_sethook(L, limit_hook, LUA_MASKCOUNT, c->period);
        }
    }
    int status = lua_pcall(L, nargs, nres, msgh);
    if (outer) {
        c->limited = 0;
        if (lua_gethook(L) == limit_hook)
            lua_sethook(L, old, old_mask, old_count);
        if (c->interrupted)
            g_pending = 0; /* delivered */
    } else {
        c->limited--;
    }
    return status;
}

/* What stopped a failed limited call, if a limit or a signal did: into buf
 * ("" if neither). */
static const char *limit_cause(lctx *c, int status, char *buf, size_t len)
{
    if (c->interrupted)
        snprintf(buf, len, "interrupted");
    else if (c->exceeded)
        snprintf(buf, len, "exceeded the instruction limit of %lld (option lua_instruction_limit)",
                 (long long)c->instr_limit);
    else if (status == LUA_ERRMEM && c->alloc && c->alloc->hit)
        snprintf(buf, len, "exceeded the Lua memory limit of %g MiB (option lua_memory_mib)",
                 c->memory_mib);
    else
        buf[0] = 0;
    return buf;
}

/* ------------------------------------------------------- interaction */

typedef struct interaction_ud {
    lua_State *L;
    lctx *c; /* held by the run: not looked up in the registry, which a script can change */
    int fn_ref, mesh_ref;
    progress *prog; /* NULL: no progress line */
} interaction_ud;

/* Push msg with the frames of sprout's own prelude and glue taken out of
 * the traceback it carries (if any): what is left points into the user's
 * code. The message itself (its first line, which may name a prelude line
 * for an error the prelude raises on the user's behalf) is kept whole. */
void sprout_lua_push_without_glue(lua_State *L, const char *msg)
{
    static const char *const glue[] = {"sprout/prelude.lua", "sprout/repl.lua", "(...tail calls...)",
                                       "[C]: in function 'pcall'", "[C]: in function 'xpcall'",
                                       "[C]: in function 'error'", "[C]: in function 'sprout.run'",
                                       "[C]: in function 'sprout._call_limited'", "[C]: in ?", NULL};
    luaL_Buffer b;
    luaL_buffinit(L, &b);
    const char *tb = strstr(msg, "\nstack traceback:");
    luaL_addlstring(&b, msg, tb ? (size_t)(tb - msg) : strlen(msg));
    if (tb) {
        const char *p = tb + 1, *end;
        for (; *p; p = *end ? end + 1 : end) {
            end = strchr(p, '\n');
            if (!end)
                end = p + strlen(p);
            int skip = 0;
            for (int i = 0; glue[i] && !skip; i++) {
                const char *hit = strstr(p, glue[i]);
                skip = hit && hit < end;
            }
            if (!skip) {
                luaL_addchar(&b, '\n');
                luaL_addlstring(&b, p, (size_t)(end - p));
            }
        }
    }
    luaL_pushresult(&b);
    /* nothing left under the header: no header */
    size_t n;
    const char *out = lua_tolstring(L, -1, &n);
    static const char hdr[] = "\nstack traceback:";
    if (n >= sizeof hdr - 1 && strcmp(out + n - (sizeof hdr - 1), hdr) == 0) {
        lua_pushlstring(L, out, n - (sizeof hdr - 1));
        lua_remove(L, -2);
    }
}

/* The message handler of every protected call (the CLI's too): the error
 * with a traceback, also for error objects that are not strings, without
 * sprout's own frames; a message that already carries one (a step's
 * error) keeps it. */
int sprout_lua_traceback(lua_State *L)
{
    const char *msg = lua_tostring(L, 1);
    if (msg && strstr(msg, "\nstack traceback:")) {
        sprout_lua_push_without_glue(L, msg);
        return 1;
    }
    if (!msg)
        msg = lua_pushfstring(L, "(error object is a %s value)", luaL_typename(L, 1));
    luaL_traceback(L, L, msg, 1);
    sprout_lua_push_without_glue(L, lua_tostring(L, -1));
    return 1;
}

/* Called by the core in every step: run the Lua function under pcall and
 * the limits, and hand any error back to the core as a status + message. */
static int call_interaction(void *vud, sprout_ctx *ctx, sprout_mesh *m, double t, double dt,
                            int step)
{
    (void)m;
    interaction_ud *ud = vud;
    lua_State *L = ud->L;
    lctx *c = ud->c;
    if (ud->prog)
        progress_show(ud->prog, t, step);
    if (ud->fn_ref == LUA_NOREF) /* the progress line only */
        return 0;
    int top = lua_gettop(L);
    if (!lua_checkstack(L, 8))
        return sprout_set_error(ctx, SPROUT_ENOMEM, "step %d: no Lua stack for the interaction function", step);
    lua_pushcfunction(L, sprout_lua_traceback);
    lua_rawgeti(L, LUA_REGISTRYINDEX, ud->fn_ref);
    lua_rawgeti(L, LUA_REGISTRYINDEX, ud->mesh_ref);
    lua_pushnumber(L, t);
    lua_pushnumber(L, dt);
    lua_pushinteger(L, step);
    int status = limited_pcall(L, c, 4, 0, top + 1);
    if (status != LUA_OK) {
        char cause[160];
        const char *msg = lua_tostring(L, -1);
        if (c->interrupted)
            sprout_set_error(ctx, SPROUT_EINTERRUPT,
                             "interrupted at step %d, in the interaction function", step);
        else if (*limit_cause(c, status, cause, sizeof cause))
            sprout_set_error(ctx, SPROUT_ECALLBACK, "step %d: interaction function %s", step, cause);
        else
            sprout_set_error(ctx, SPROUT_ECALLBACK, "step %d: interaction function failed: %s", step,
                             msg ? msg : "(no message)");
        lua_settop(L, top);
        return sprout_errcode(ctx);
    }
    lua_settop(L, top);
    return 0;
}

/* sprout._call_limited(what, f, ...) -> f(...), under the limits; an error
 * they caused says what ran into which limit. */
static int l_call_limited(lua_State *L)
{
    const char *what = luaL_checkstring(L, 1);
    luaL_checktype(L, 2, LUA_TFUNCTION);
    lctx *c = get_lctx(L);
    int base = 2, n = lua_gettop(L) - base;
    lua_pushcfunction(L, sprout_lua_traceback);
    lua_insert(L, base);
    int status = limited_pcall(L, c, n, LUA_MULTRET, base);
    if (status != LUA_OK) {
        char cause[160];
        if (*limit_cause(c, status, cause, sizeof cause))
            lua_pushfstring(L, "%s %s", what, cause); /* no position: what names it */
        return lua_error(L);
    }
    return lua_gettop(L) - base;
}

/* Steps and runs call back into Lua: none may start inside one (they share
 * the context's solver and scratch), nor may their mesh be freed. */
typedef struct core_scope {
    signal_scope sig;
    lctx *c;
    lmesh *lm;
} core_scope;

static lctx *check_not_running(lua_State *L, const char *what)
{
    lctx *c = get_lctx(L);
    if (c->running)
        luaL_error(L, "%s: a step is already in progress (this is its interaction function)", what);
    return c;
}

/* (raises nothing, so that nothing is left marked busy) */
static void core_enter(lua_State *L, core_scope *s, lctx *c, lmesh *lm)
{
    s->c = c;
    s->lm = lm;
    c->running = 1;
    lm->busy = 1;
    signals_enter(&s->sig, L, c->ctx);
}

static void core_leave(core_scope *s)
{
    signals_leave(&s->sig);
    s->c->running = 0;
    s->lm->busy = 0;
}

/* m:step([fn]) -> one growth step */
static int m_step(lua_State *L)
{
    lmesh *lm = check_mesh(L, 1);
    lctx *c = check_not_running(L, "step");
    sprout_ctx *ctx = c->ctx;
    interaction_ud ud = {L, c, LUA_NOREF, LUA_NOREF, NULL};
    int have = !lua_isnoneornil(L, 2);
    if (have) {
        luaL_checktype(L, 2, LUA_TFUNCTION);
        lua_pushvalue(L, 2);
        ud.fn_ref = luaL_ref(L, LUA_REGISTRYINDEX);
        lua_pushvalue(L, 1);
        ud.mesh_ref = luaL_ref(L, LUA_REGISTRYINDEX);
    }
    core_scope cs;
    core_enter(L, &cs, c, lm);
    int rc = sprout_step(ctx, lm->m, have ? call_interaction : NULL, &ud);
    core_leave(&cs);
    luaL_unref(L, LUA_REGISTRYINDEX, ud.fn_ref);
    luaL_unref(L, LUA_REGISTRYINDEX, ud.mesh_ref);
    if (rc)
        return raise_ctx_plain(L, ctx);
    return 0;
}

static int m_stats(lua_State *L)
{
    sprout_step_stats s;
    sprout_last_stats(get_ctx(L), &s);
    lua_createtable(L, 0, 21);
#define F(name)                       \
    lua_pushnumber(L, s.name);        \
    lua_setfield(L, -2, #name);
    F(t_interaction) F(t_diffusion) F(t_assembly) F(t_factor) F(t_solve) F(t_refine) F(t_total)
        F(residual) F(max_residual_strain_rate) F(solver_mib)
#undef F
#define I(name)                       \
    lua_pushinteger(L, s.name);       \
    lua_setfield(L, -2, #name);
    I(symbolic) I(factorized) I(iterations) I(vertices) I(elements) I(edges_split)
        I(edges_collapsed) I(threads) I(elements_before) I(elements_assembled)
#undef I
    return 1;
}

/* -------------------------------------------------------------- options
 * The engine's options (lib/options.c) and two of the binding's own, the
 * limits on the Lua code; they are listed, set and read alike. */

#define DEFAULT_INSTRUCTIONS 1000000000
#define DEFAULT_MEMORY_MIB 2048

enum { OPT_INSTRUCTIONS, OPT_MEMORY, N_LUA_OPTS };
static const char *const LUA_OPT_NAMES[] = {"lua_instruction_limit", "lua_memory_mib"};
static const char *const LUA_OPT_DEFAULTS[] = {"1000000000", "2048"};
static const char *const LUA_OPT_HELP[] = {
    "Lua instructions one call of the interaction function (or a model's top level) may run; 0: none",
    "memory of the Lua state in MiB (meshes are the engine's, not counted); 0: no limit"};

static int lua_option_index(const char *key)
{
    for (int i = 0; i < N_LUA_OPTS; i++)
        if (!strcmp(key, LUA_OPT_NAMES[i]))
            return i;
    return -1;
}

static int set_lua_option(lua_State *L, lctx *c, int which, int idx)
{
    const char *key = LUA_OPT_NAMES[which];
    int isnum;
    lua_Number x = lua_tonumberx(L, idx, &isnum);
    if (!isnum || !(x >= 0) || x > 4e18 || (which == OPT_INSTRUCTIONS && x != floor(x)))
        return sprout_set_error(c->ctx, SPROUT_EINVAL, "option %s: want %s >= 0, got '%s'", key,
                                which == OPT_INSTRUCTIONS ? "an integer" : "a number",
                                luaL_tolstring(L, idx, NULL));
    if (which == OPT_INSTRUCTIONS)
        c->instr_limit = (lua_Integer)x;
    else {
        c->memory_mib = x;
        set_memory_limit(c);
    }
    return 0;
}

static void push_lua_option(lua_State *L, lctx *c, int which)
{
    if (which == OPT_INSTRUCTIONS)
        lua_pushinteger(L, c->instr_limit);
    else
        lua_pushnumber(L, c->memory_mib);
}

static int set_option_value(lua_State *L, lctx *c, const char *key, int idx, int sandboxed)
{
    sprout_ctx *ctx = c->ctx;
    int rc, which = lua_option_index(key);
    if (which >= 0 && sandboxed)
        rc = sprout_set_error(ctx, SPROUT_EINVAL,
                              "option %s: a sandboxed model cannot change its own limits (set it "
                              "with --set, or run the model trusted)", key);
    else if (which >= 0)
        rc = set_lua_option(L, c, which, idx);
    else if (lua_type(L, idx) == LUA_TNUMBER)
        rc = sprout_option_set_number(ctx, key, lua_tonumber(L, idx));
    else if (lua_type(L, idx) == LUA_TSTRING)
        rc = sprout_option_set(ctx, key, lua_tostring(L, idx));
    else
        rc = sprout_set_error(ctx, SPROUT_EINVAL, "option %s: expected a number or a string, got %s",
                              key, luaL_typename(L, idx));
    return rc;
}

/* sprout.options{dt = 0.1, ...}: set options; sprout.options() -> table.
 * Upvalue 1: whether this is a sandboxed model's. */
static int l_options(lua_State *L)
{
    lctx *c = get_lctx(L);
    sprout_ctx *ctx = c->ctx;
    if (lua_istable(L, 1)) {
        int sandboxed = lua_toboolean(L, lua_upvalueindex(1));
        lua_pushnil(L);
        while (lua_next(L, 1)) {
            if (lua_type(L, -2) != LUA_TSTRING)
                return luaL_error(L, "options: keys must be option names");
            if (set_option_value(L, c, lua_tostring(L, -2), -1, sandboxed))
                return raise_ctx(L, ctx);
            lua_settop(L, 2); /* the key, for lua_next (luaL_tolstring may have pushed) */
        }
        return 0;
    }
    lua_newtable(L);
    const char *name;
    char buf[64];
    for (int i = 0; sprout_option_info(i, &name, NULL, NULL); i++) {
        sprout_option_get(ctx, name, buf, sizeof buf);
        lua_pushstring(L, buf);
        lua_setfield(L, -2, name);
    }
    for (int i = 0; i < N_LUA_OPTS; i++) {
        push_lua_option(L, c, i);
        lua_tolstring(L, -1, NULL);
        lua_setfield(L, -2, LUA_OPT_NAMES[i]);
    }
    return 1;
}

static int l_option(lua_State *L)
{
    lctx *c = get_lctx(L);
    sprout_ctx *ctx = c->ctx;
    const char *name = luaL_checkstring(L, 1);
    int which = lua_option_index(name);
    if (which >= 0) {
        push_lua_option(L, c, which);
        return 1;
    }
    char buf[64];
    if (sprout_option_get(ctx, name, buf, sizeof buf))
        return luaL_error(L, "unknown option '%s'", name);
    double v = sprout_option_number(ctx, name);
    char *end;
    strtod(buf, &end);
    if (*end == 0)
        lua_pushnumber(L, v);
    else
        lua_pushstring(L, buf);
    return 1;
}

static void push_help(lua_State *L, int i, const char *name, const char *def, const char *help)
{
    lua_createtable(L, 0, 3);
    lua_pushstring(L, name);
    lua_setfield(L, -2, "name");
    lua_pushstring(L, def);
    lua_setfield(L, -2, "default");
    lua_pushstring(L, help);
    lua_setfield(L, -2, "help");
    lua_rawseti(L, -2, i);
}

static int l_option_help(lua_State *L)
{
    const char *name, *def, *help;
    lua_newtable(L);
    int i = 0;
    for (; sprout_option_info(i, &name, &def, &help); i++)
        push_help(L, i + 1, name, def, help);
    for (int k = 0; k < N_LUA_OPTS; k++)
        push_help(L, i + k + 1, LUA_OPT_NAMES[k], LUA_OPT_DEFAULTS[k], LUA_OPT_HELP[k]);
    return 1;
}

/* ------------------------------------------------------------------ run */

/* sprout.run{mesh = m, interaction = f, outdir = "out", name = "model",
 *            stats = "stats.json", model = "path.lua", resume = false | true |
 *            "changed", state_every = 1} */
static int l_run(lua_State *L)
{
    static const char *const keys[] = {"mesh", "interaction", "outdir", "name", "stats",
                                       "quiet", "progress", "model", "resume", "state_every", NULL};
    luaL_checktype(L, 1, LUA_TTABLE);
    check_keys(L, 1, "run", keys);
    lua_getfield(L, 1, "mesh");
    lmesh *lm = check_mesh(L, -1);
    int mesh_idx = lua_gettop(L);
    lua_getfield(L, 1, "interaction");
    int have = !lua_isnil(L, -1);
    if (have)
        luaL_checktype(L, -1, LUA_TFUNCTION);
    int fn_idx = lua_gettop(L);
    lua_getfield(L, 1, "outdir");
    const char *outdir = luaL_optstring(L, -1, "out");
    lua_getfield(L, 1, "name");
    const char *name = luaL_optstring(L, -1, "model");
    lua_getfield(L, 1, "stats");
    const char *stats = luaL_optstring(L, -1, NULL);
    lua_getfield(L, 1, "quiet");
    int quiet = lua_toboolean(L, -1);
    /* state files and resumption (docs/checkpoint.md) */
    lua_getfield(L, 1, "model");
    const char *model = luaL_optstring(L, -1, NULL);
    lua_getfield(L, 1, "resume");
    int resume = lua_isstring(L, -1) && !strcmp(lua_tostring(L, -1), "changed") ? 2
                                                                              : lua_toboolean(L, -1);
    lua_getfield(L, 1, "state_every");
    lua_Integer state_every = luaL_optinteger(L, -1, 1);
    if (state_every < 0 || state_every > 1000000000)
        return luaL_error(L, "run: state_every must be in 0..1e9 (got %d)", (int)state_every);
    /* progress: default on when stdout is a terminal (and not quiet) */
    lua_getfield(L, 1, "progress");
    int show = lua_isnil(L, -1) ? !quiet && isatty(STDOUT_FILENO) : lua_toboolean(L, -1);
    lctx *c = check_not_running(L, "run");
    sprout_ctx *ctx = c->ctx;
    interaction_ud ud = {L, c, LUA_NOREF, LUA_NOREF, NULL};
    if (have) {
        lua_pushvalue(L, fn_idx);
        ud.fn_ref = luaL_ref(L, LUA_REGISTRYINDEX);
        lua_pushvalue(L, mesh_idx);
        ud.mesh_ref = luaL_ref(L, LUA_REGISTRYINDEX);
    }
    char *dir = strdup(outdir), *prev_dir = c->outdir;
    if (!dir) {
        luaL_unref(L, LUA_REGISTRYINDEX, ud.fn_ref);
        luaL_unref(L, LUA_REGISTRYINDEX, ud.mesh_ref);
        return luaL_error(L, "run: out of memory");
    }
    progress prog = {0};
    if (show) {
        int steps = (int)sprout_option_number(ctx, "steps");
        double dt = sprout_option_number(ctx, "dt"), stop = sprout_option_number(ctx, "stop");
        double n = steps > 0 ? steps : ceil((stop - sprout_mesh_time(lm->m)) / dt - 1e-9);
        prog.on = 1;
        prog.total = n > 0 && n < INT_MAX ? (int)n : 0;
        prog.first = sprout_mesh_step_number(lm->m);
        prog.t_start = prog.t_last = now_seconds();
        ud.prog = &prog;
    }
    /* a host's context logs through the host's callback */
    if (!quiet && !c->borrowed)
        sprout_set_log(ctx, log_to_stdout, &prog);
    c->outdir = dir; /* what open_output writes into during the run */
    core_scope cs;
    core_enter(L, &cs, c, lm);
    sprout_run_opts ro;
    sprout_run_opts_init(&ro);
    ro.outdir = outdir;
    ro.name = name;
    ro.stats_path = stats;
    ro.model_path = model;
    ro.state_every = (int)state_every;
    ro.resume = resume;
    int rc = sprout_run_with(ctx, lm->m, have || show ? call_interaction : NULL, &ud, &ro);
    core_leave(&cs);
    progress_clear(&prog);
    c->outdir = prev_dir;
    free(dir);
    if (!c->borrowed)
        sprout_set_log(ctx, NULL, NULL);
    luaL_unref(L, LUA_REGISTRYINDEX, ud.fn_ref);
    luaL_unref(L, LUA_REGISTRYINDEX, ud.mesh_ref);
    if (rc)
        return raise_ctx_plain(L, ctx);
    return 0;
}

/* sprout._output_dir(dir | nil): the output directory open_output and a
 * sandboxed model's writers use outside a run (a model's top level) */
static int l_output_dir(lua_State *L)
{
    lctx *c = get_lctx(L);
    const char *dir = luaL_optstring(L, 1, NULL);
    char *d = dir ? strdup(dir) : NULL;
    if (dir && !d)
        return luaL_error(L, "out of memory");
    if (c->running)
        return luaL_error(L, "_output_dir: a run is in progress");
    free(c->outdir);
    c->outdir = d;
    return 0;
}

/* sprout.peak_memory() -> peak resident set size of this process, in MiB
 * (a host-side convenience for benchmarks; the core never measures). */
static int l_peak_memory(lua_State *L)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    lua_pushnumber(L, (double)ru.ru_maxrss / 1024.0);
    return 1;
}

/* sprout.threads() -> threads of the engine's parallel loops */
static int l_threads(lua_State *L)
{
    lua_pushinteger(L, sprout_threads());
    return 1;
}

/* sprout.clock() -> monotonic seconds, for timing in scripts */
static int l_clock(lua_State *L)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    lua_pushnumber(L, (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec);
    return 1;
}

/* ------------------------------------------------------------- module */

static const luaL_Reg mesh_methods[] = {
    {"nvertices", m_nvertices},
    {"nelements", m_nelements},
    {"position", m_position},
    {"initial_position", m_initial_position},
    {"displacement_rate", m_displacement_rate},
    {"on_surface", m_on_surface},
    {"time", m_time},
    {"stepnum", m_stepnum},
    {"volume", m_volume},
    {"quality", m_quality},
    {"element", m_element},
    {"dihedral_range", m_dihedral_range},
    {"output", m_output},
    {"fix", m_fix},
    {"set_young", m_set_young},
    {"shape", m_shape},
    {"write_vtu", m_write_vtu},
    {"write_msh", m_write_msh},
    {"write_state", m_write_state},
    {"read_state", m_read_state},
    {"reset", m_reset},
    {"set", m_set},
    {"sets", m_sets},
    {"element_set", m_element_set},
    {"element_sets", m_element_sets},
    {"vertices_where", m_vertices_where},
    {"field", m_field},
    {"add_field", m_add_field},
    {"fields", m_fields},
    {"diffusion", m_diffusion},
    {"decay", m_decay},
    {"production", m_production},
    {"clamp", m_clamp},
    {"unclamp", m_unclamp},
    {"clamped", m_clamped},
    {"coords", m_coords},
    {"initial_coords", m_initial_coords},
    {"step", m_step},
    {"stats", m_stats},
    {NULL, NULL}};

static const luaL_Reg view_methods[] = {{"fill", view_fill}, {"name", view_name}, {"min", view_min},
                                        {"max", view_max},   {"sum", view_sum},   {"mean", view_mean},
                                        {"copy", view_copy}, {NULL, NULL}};

/* constructors and options: upvalue 1 says whether a sandboxed model's */
static const luaL_Reg sandboxable_fns[] = {
    {"sphere", l_sphere},
    {"cube", l_cube},
    {"disc", l_disc},
    {"sheet", l_sheet},
    {"extrude", l_extrude},
    {"box", l_box},
    {"load_msh", l_load_msh},
    {"mesh_from_arrays", l_from_arrays},
    {"options", l_options},
    {NULL, NULL}};

/* what a sandboxed model's module has besides */
static const luaL_Reg shared_fns[] = {
    {"option", l_option},
    {"option_help", l_option_help},
    {"open_output", l_open_output},
    {"peak_memory", l_peak_memory},
    {"threads", l_threads},
    {"clock", l_clock},
    {NULL, NULL}};

/* the rest: writing anywhere, running the core, the prelude's helpers */
static const luaL_Reg trusted_fns[] = {
    {"run", l_run},
    {"_call_limited", l_call_limited},
    {"_output_dir", l_output_dir},
    {NULL, NULL}};

/* sprout.host_mesh() -> the mesh a host application runs the model on
 * (sprout_lua_model_load), or nil outside such a host */
static int l_host_mesh(lua_State *L)
{
    lua_getfield(L, LUA_REGISTRYINDEX, "sprout.host_mesh");
    return 1;
}

static void add_module_fns(lua_State *L, int sandboxed)
{
    lua_pushcfunction(L, l_host_mesh);
    lua_setfield(L, -2, "host_mesh");
    lua_pushboolean(L, sandboxed);
    luaL_setfuncs(L, sandboxable_fns, 1);
    luaL_setfuncs(L, shared_fns, 0);
    lua_pushstring(L, SPROUT_VERSION);
    lua_setfield(L, -2, "version");
}

/* sprout._sandbox_module() -> a new module table for one sandboxed model:
 * its meshes write only into the output directory, it cannot change the
 * limits, and it has no run, run_model or load_model. */
static int l_sandbox_module(lua_State *L)
{
    lua_newtable(L);
    add_module_fns(L, 1);
    return 1;
}

extern const char sprout_prelude_lua[]; /* lua/prelude.lua, compiled in */

/* The context of this Lua state, in the registry: a new one, or (host) the
 * host's borrowed. Returns NULL out of memory. */
static lctx *new_lctx(lua_State *L, sprout_ctx *host)
{
    lctx *c = lua_newuserdatauv(L, sizeof *c, 0);
    memset(c, 0, sizeof *c);
    c->tag = &CTX_TAG;
    c->instr_limit = DEFAULT_INSTRUCTIONS;
    c->memory_mib = DEFAULT_MEMORY_MIB;
    luaL_setmetatable(L, CTX_MT);
    c->borrowed = host != NULL;
    c->ctx = host;
    if ((!host && sprout_ctx_create(&c->ctx)) || !(c->alloc = malloc(sizeof *c->alloc))) {
        lua_pop(L, 1);
        return NULL;
    }
    /* count the state's bytes from here on: what it holds already, then
     * every change */
    lalloc *a = c->alloc;
    a->orig = lua_getallocf(L, &a->orig_ud);
    a->used = (size_t)lua_gc(L, LUA_GCCOUNT, 0) * 1024 + (size_t)lua_gc(L, LUA_GCCOUNTB, 0);
    a->hit = 0;
    set_memory_limit(c);
    lua_setallocf(L, limited_alloc, a);
    lua_pushvalue(L, -1);
    lua_setfield(L, LUA_REGISTRYINDEX, CTX_KEY);
    lua_pop(L, 1);
    return c;
}

int luaopen_sprout(lua_State *L)
{
    /* context metatable and the one context of this Lua state */
    if (luaL_newmetatable(L, CTX_MT)) {
        lua_pushcfunction(L, ctx_gc);
        lua_setfield(L, -2, "__gc");
    }
    lua_pop(L, 1);
    lua_getfield(L, LUA_REGISTRYINDEX, CTX_KEY);
    if (lua_isnil(L, -1) && !new_lctx(L, NULL))
        return luaL_error(L, "sprout: out of memory creating the context");
    lua_pop(L, 1);

    if (luaL_newmetatable(L, MESH_MT)) {
        luaL_newlib(L, mesh_methods);
        lua_setfield(L, -2, "__index");
        lua_pushstring(L, "sprout.mesh");
        lua_setfield(L, -2, "__name");
        lua_pushcfunction(L, mesh_gc);
        lua_setfield(L, -2, "__gc");
        lua_pushcfunction(L, mesh_gc);
        lua_setfield(L, -2, "__close");
        lua_pushcfunction(L, mesh_tostring);
        lua_setfield(L, -2, "__tostring");
    }
    lua_pop(L, 1);
    if (luaL_newmetatable(L, VIEW_MT)) {
        lua_pushvalue(L, -1);
        lua_pushcclosure(L, view_index, 1);
        lua_setfield(L, -2, "__index");
        lua_pushvalue(L, -1);
        lua_pushcclosure(L, view_newindex, 1);
        lua_setfield(L, -2, "__newindex");
        lua_pushcfunction(L, view_len);
        lua_setfield(L, -2, "__len");
        lua_pushcfunction(L, view_tostring);
        lua_setfield(L, -2, "__tostring");
        lua_pushstring(L, "sprout.view");
        lua_setfield(L, -2, "__name");
        luaL_newlib(L, view_methods);
        lua_setfield(L, -2, "methods");
    }
    lua_pop(L, 1);

    lua_newtable(L);
    add_module_fns(L, 0);
    luaL_setfuncs(L, trusted_fns, 0);
    lua_pushcfunction(L, l_sandbox_module);
    lua_setfield(L, -2, "_sandbox_module");
    /* the mesh method table, so that the prelude can add methods in Lua */
    luaL_getmetatable(L, MESH_MT);
    lua_getfield(L, -1, "__index");
    lua_setfield(L, -3, "mesh_methods");
    lua_pop(L, 1);
    lua_pushstring(L, SPROUT_VERSION);
    lua_setfield(L, -2, "version");
    { int sprout_lua_render_open(lua_State *); sprout_lua_render_open(L); } /* lua_render.c */
    /* Conveniences written in Lua, compiled into the binary: called with
     * the module table, they add to it. */
    if (luaL_loadbuffer(L, sprout_prelude_lua, strlen(sprout_prelude_lua), "=sprout/prelude.lua"))
        return lua_error(L);
    lua_pushvalue(L, -2);
    lua_call(L, 1, 0);
    return 1;
}

/* ------------------------------------------------- embedding (sprout_lua.h) */

int sprout_lua_open(lua_State *L, sprout_ctx *ctx)
{
    if (!L)
        return SPROUT_EMISUSE;
    if (ctx) {
        lua_getfield(L, LUA_REGISTRYINDEX, CTX_KEY);
        int have = !lua_isnil(L, -1);
        lua_pop(L, 1);
        if (have)
            return sprout_set_error(ctx, SPROUT_EMISUSE,
                                    "sprout_lua_open: this Lua state has a sprout context already");
        if (luaL_newmetatable(L, CTX_MT)) {
            lua_pushcfunction(L, ctx_gc);
            lua_setfield(L, -2, "__gc");
        }
        lua_pop(L, 1);
        if (!new_lctx(L, ctx))
            return sprout_set_error(ctx, SPROUT_ENOMEM, "sprout_lua_open: out of memory");
    }
    luaL_requiref(L, "sprout", luaopen_sprout, 1);
    lua_pop(L, 1);
    return SPROUT_OK;
}

sprout_ctx *sprout_lua_context(lua_State *L)
{
    if (!L)
        return NULL;
    lua_getfield(L, LUA_REGISTRYINDEX, CTX_KEY);
    lctx *c = test_ud(L, -1, &CTX_TAG, sizeof(lctx));
    lua_pop(L, 1);
    return c ? c->ctx : NULL;
}

int sprout_lua_push_mesh(lua_State *L, sprout_mesh *m)
{
    if (!L || !m)
        return SPROUT_EMISUSE;
    lmesh *lm = push_mesh(L);
    lm->m = m;
    lm->borrowed = 1;
    return SPROUT_OK;
}

sprout_mesh *sprout_lua_to_mesh(lua_State *L, int idx)
{
    if (!L)
        return NULL;
    lmesh *lm = test_ud(L, idx, &MESH_TAG, sizeof(lmesh));
    return lm ? lm->m : NULL;
}

struct sprout_lua_model {
    lua_State *L;
    interaction_ud ud;
};

int sprout_lua_model_load(lua_State *L, const char *path, sprout_mesh *m, int trusted,
                          sprout_lua_model **out)
{
    sprout_ctx *ctx = sprout_lua_context(L);
    if (!ctx)
        return SPROUT_EMISUSE;
    if (!path || !m || !out)
        return sprout_set_error(ctx, SPROUT_EMISUSE, "sprout_lua_model_load: %s is NULL",
                                !path ? "path" : !m ? "m" : "out");
    *out = NULL;
    lua_getfield(L, LUA_REGISTRYINDEX, CTX_KEY);
    lctx *c = test_ud(L, -1, &CTX_TAG, sizeof(lctx));
    lua_pop(L, 1);
    int top = lua_gettop(L);
    /* the host's mesh, for the script as sprout.host_mesh() while it loads
     * and as the interaction function's mesh */
    lua_getglobal(L, "sprout");
    if (!lua_istable(L, -1)) {
        lua_settop(L, top);
        return sprout_set_error(ctx, SPROUT_EMISUSE, "sprout_lua_model_load: call sprout_lua_open first");
    }
    sprout_lua_push_mesh(L, m);
    lua_setfield(L, LUA_REGISTRYINDEX, "sprout.host_mesh");
    lua_pushcfunction(L, sprout_lua_traceback);
    lua_getfield(L, top + 1, "_load_host_model");
    lua_pushstring(L, path);
    lua_pushboolean(L, trusted);
    if (lua_pcall(L, 2, 1, top + 2) != LUA_OK) {
        int rc = sprout_set_error(ctx, SPROUT_ECALLBACK, "%s", lua_tostring(L, -1));
        lua_settop(L, top);
        return rc;
    }
    sprout_lua_model *mo = calloc(1, sizeof *mo);
    if (!mo) {
        lua_settop(L, top);
        return sprout_set_error(ctx, SPROUT_ENOMEM, "sprout_lua_model_load: out of memory");
    }
    mo->L = L;
    mo->ud.L = L;
    mo->ud.c = c;
    mo->ud.fn_ref = LUA_NOREF;
    if (lua_isfunction(L, -1)) {
        lua_pushvalue(L, -1);
        mo->ud.fn_ref = luaL_ref(L, LUA_REGISTRYINDEX);
    }
    lua_getfield(L, LUA_REGISTRYINDEX, "sprout.host_mesh");
    mo->ud.mesh_ref = luaL_ref(L, LUA_REGISTRYINDEX);
    lua_settop(L, top);
    *out = mo;
    return SPROUT_OK;
}

int sprout_lua_model_interaction(void *model, sprout_ctx *ctx, sprout_mesh *m, double t,
                                 double dt, int step)
{
    sprout_lua_model *mo = model;
    if (!mo || !ctx)
        return SPROUT_EMISUSE;
    if (mo->ud.fn_ref == LUA_NOREF)
        return SPROUT_OK; /* a model without an interaction function */
    /* the rule's mesh is the one the model was loaded with */
    lua_rawgeti(mo->L, LUA_REGISTRYINDEX, mo->ud.mesh_ref);
    sprout_mesh *mine = sprout_lua_to_mesh(mo->L, -1);
    lua_pop(mo->L, 1);
    if (mine != m)
        return sprout_set_error(ctx, SPROUT_EMISUSE,
                                "sprout_lua_model_interaction: step %d: the model was loaded for "
                                "another mesh", step);
    return call_interaction(&mo->ud, ctx, m, t, dt, step);
}

void sprout_lua_model_free(sprout_lua_model **p)
{
    if (!p || !*p)
        return;
    luaL_unref((*p)->L, LUA_REGISTRYINDEX, (*p)->ud.fn_ref);
    luaL_unref((*p)->L, LUA_REGISTRYINDEX, (*p)->ud.mesh_ref);
    free(*p);
    *p = NULL;
}

/*
 * lua_sprout.c: the Lua 5.4 binding, `require "sprout"`. Built on the public
 * header sprout.h alone. Lua sees handles (meshes, field views) and
 * parameters, never matrices or the factor.
 *
 * Discipline (after liolib.c and mpv's player/lua.c):
 *  - named metatables and luaL_checkudata;
 *  - a Lua error never longjmps across core frames: arguments are checked
 *    before the core is called, and errors are raised after it returns;
 *  - core -> Lua calls (the interaction function) go through lua_pcall with
 *    a traceback, and the message reaches the user with file:line.
 * Indices are 1-based here, 0-based in C.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <signal.h>
#include <sys/resource.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <lauxlib.h>
#include <lua.h>
#include <lualib.h>

#include "sprout.h"

#define CTX_MT "sprout.context"
#define MESH_MT "sprout.mesh"
#define VIEW_MT "sprout.view"
#define CTX_KEY "sprout.ctx.instance"

typedef struct lctx {
    sprout_ctx *ctx;
} lctx;

typedef struct lmesh {
    sprout_mesh *m;
} lmesh;

enum { VIEW_FIELD, VIEW_X, VIEW_X0, VIEW_PROD };
typedef struct lview {
    sprout_mesh *m; /* kept alive by the view's user value (the mesh) */
    int kind, field, axis;
} lview;

/* ------------------------------------------------------------ context */

static sprout_ctx *get_ctx(lua_State *L)
{
    lua_getfield(L, LUA_REGISTRYINDEX, CTX_KEY); /* +1 ctx */
    lctx *c = luaL_checkudata(L, -1, CTX_MT);
    lua_pop(L, 1);
    return c->ctx;
}

/* Raise the context's error as a Lua error (after the core call returned),
 * prefixed with the calling script's file:line. */
static int raise_ctx(lua_State *L, sprout_ctx *ctx)
{
    return luaL_error(L, "%s", sprout_errmsg(ctx));
}

/* The same without a position: for step errors, whose message already
 * names the step and, for a Lua failure, the script's file:line. */
static int raise_ctx_plain(lua_State *L, sprout_ctx *ctx)
{
    lua_pushstring(L, sprout_errmsg(ctx));
    return lua_error(L);
}

static int ctx_gc(lua_State *L)
{
    lctx *c = luaL_checkudata(L, 1, CTX_MT);
    sprout_ctx_destroy(&c->ctx); /* idempotent: NULLs the pointer */
    return 0;
}

static void log_to_stdout(void *ud, const char *msg)
{
    (void)ud;
    fputs(msg, stdout);
    fputc('\n', stdout);
    fflush(stdout);
}

/* ---------------------------------------------------------------- mesh */

static lmesh *check_mesh(lua_State *L, int i)
{
    lmesh *lm = luaL_checkudata(L, i, MESH_MT);
    if (!lm->m)
        luaL_error(L, "mesh has been destroyed");
    return lm;
}

/* Push a new mesh userdata, created "closed" (NULL) before the resource
 * exists so that a failure in between leaks nothing. */
static lmesh *push_mesh(lua_State *L)
{
    lmesh *lm = lua_newuserdatauv(L, sizeof *lm, 1);
    lm->m = NULL;
    luaL_setmetatable(L, MESH_MT);
    lua_getfield(L, LUA_REGISTRYINDEX, CTX_KEY); /* keep the context alive */
    lua_setiuservalue(L, -2, 1);
    return lm;
}

static int mesh_gc(lua_State *L)
{
    lmesh *lm = luaL_checkudata(L, 1, MESH_MT);
    sprout_mesh_destroy(&lm->m);
    return 0;
}

static double opt_number(lua_State *L, int t, const char *key, double def)
{
    lua_getfield(L, t, key);
    double v = luaL_optnumber(L, -1, def);
    lua_pop(L, 1);
    return v;
}

static int l_sphere(lua_State *L)
{
    luaL_checktype(L, 1, LUA_TTABLE);
    double r = opt_number(L, 1, "radius", 1.0);
    lua_Integer res = (lua_Integer)opt_number(L, 1, "resolution", 8);
    sprout_ctx *ctx = get_ctx(L);
    lmesh *lm = push_mesh(L);
    if (sprout_mesh_sphere(ctx, r, (int)res, &lm->m))
        return raise_ctx(L, ctx);
    return 1;
}

static int l_cube(lua_State *L)
{
    luaL_checktype(L, 1, LUA_TTABLE);
    double a = opt_number(L, 1, "semidiameter", 1.0);
    lua_Integer n = (lua_Integer)opt_number(L, 1, "divisions", 8);
    sprout_ctx *ctx = get_ctx(L);
    lmesh *lm = push_mesh(L);
    if (sprout_mesh_cube(ctx, a, (int)n, &lm->m))
        return raise_ctx(L, ctx);
    return 1;
}

static void read_triple(lua_State *L, int t, const char *key, double out[3], double def)
{
    lua_getfield(L, t, key);
    for (int k = 0; k < 3; k++)
        out[k] = def;
    if (lua_istable(L, -1)) {
        for (int k = 0; k < 3; k++) {
            lua_geti(L, -1, k + 1);
            out[k] = luaL_checknumber(L, -1);
            lua_pop(L, 1);
        }
    } else if (!lua_isnil(L, -1)) {
        luaL_error(L, "box: '%s' must be a table of three numbers", key);
    }
    lua_pop(L, 1);
}

static int l_box(lua_State *L)
{
    luaL_checktype(L, 1, LUA_TTABLE);
    double half[3], nd[3];
    int n[3];
    read_triple(L, 1, "half", half, 1.0);
    read_triple(L, 1, "divisions", nd, 8);
    for (int k = 0; k < 3; k++)
        n[k] = (int)nd[k];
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
        return raise_ctx(L, ctx);
    return 1;
}

static int l_from_arrays(lua_State *L)
{
    /* sprout.mesh_from_arrays({x1,y1,z1, ...}, {a,b,c,d, ...}) (1-based) */
    luaL_checktype(L, 1, LUA_TTABLE);
    luaL_checktype(L, 2, LUA_TTABLE);
    lua_Integer nx = luaL_len(L, 1), nc = luaL_len(L, 2);
    if (nx % 3 || nc % 4 || nx == 0 || nc == 0)
        return luaL_error(L, "mesh_from_arrays: need 3 coordinates per vertex, 4 vertices per tet");
    double *x = lua_newuserdatauv(L, (size_t)nx * sizeof *x, 0);
    int *c = lua_newuserdatauv(L, (size_t)nc * sizeof *c, 0);
    for (lua_Integer i = 0; i < nx; i++) {
        lua_geti(L, 1, i + 1);
        x[i] = luaL_checknumber(L, -1);
        lua_pop(L, 1);
    }
    for (lua_Integer i = 0; i < nc; i++) {
        lua_geti(L, 2, i + 1);
        c[i] = (int)luaL_checkinteger(L, -1) - 1;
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
        luaL_error(L, "vertex %d out of range 1..%d", (int)i, n);
    return (int)i - 1;
}

static int check_element(lua_State *L, const sprout_mesh *m, int arg)
{
    lua_Integer e = luaL_checkinteger(L, arg);
    int n = sprout_mesh_num_elements(m);
    if (e < 1 || e > n)
        luaL_error(L, "element %d out of range 1..%d", (int)e, n);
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
    const double *v = sprout_mesh_output(m, OUTPUT_IDS[which]);
    int n = OUTPUT_SIZES[which];
    if (!v)
        return luaL_error(L, "output %s: no step has been taken yet", OUTPUT_NAMES[which]);
    for (int k = 0; k < n; k++)
        lua_pushnumber(L, v[n * e + k]);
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

static int m_write_msh(lua_State *L)
{
    sprout_mesh *m = check_mesh(L, 1)->m;
    const char *path = luaL_checkstring(L, 2);
    sprout_ctx *ctx = get_ctx(L);
    if (sprout_write_msh(ctx, m, path))
        return raise_ctx(L, ctx);
    return 0;
}

/* m:write_state(path), m:read_state(path): the whole state of the mesh,
 * the options and the solver (docs/checkpoint.md) */
static int m_write_state(lua_State *L)
{
    sprout_mesh *m = check_mesh(L, 1)->m;
    const char *path = luaL_checkstring(L, 2);
    sprout_ctx *ctx = get_ctx(L);
    if (sprout_state_write(ctx, m, path))
        return raise_ctx(L, ctx);
    return 0;
}

static int m_read_state(lua_State *L)
{
    sprout_mesh *m = check_mesh(L, 1)->m;
    const char *path = luaL_checkstring(L, 2);
    sprout_ctx *ctx = get_ctx(L);
    if (sprout_state_read(ctx, m, path))
        return raise_ctx(L, ctx);
    return 0;
}

static int m_reset(lua_State *L)
{
    sprout_mesh_reset(check_mesh(L, 1)->m);
    return 0;
}

static int m_write_vtu(lua_State *L)
{
    sprout_mesh *m = check_mesh(L, 1)->m;
    const char *path = luaL_checkstring(L, 2);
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
    sprout_mesh *m = check_mesh(L, 1)->m;
    luaL_checktype(L, 2, LUA_TFUNCTION);
    static const char *const which[] = {"initial", "current", NULL};
    int cur = luaL_checkoption(L, 3, "initial", which);
    const double *x = cur ? sprout_mesh_positions(m) : sprout_mesh_initial_positions(m);
    int n = sprout_mesh_num_vertices(m), k = 0;
    lua_newtable(L);
    for (int i = 0; i < n; i++) {
        lua_pushvalue(L, 2);
        push_xyz(L, x, i);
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

static lview *push_view(lua_State *L, int mesh_idx, sprout_mesh *m, int kind, int field, int axis)
{
    mesh_idx = lua_absindex(L, mesh_idx);
    lview *v = lua_newuserdatauv(L, sizeof *v, 1);
    v->m = m;
    v->kind = kind;
    v->field = field;
    v->axis = axis;
    luaL_setmetatable(L, VIEW_MT);
    lua_pushvalue(L, mesh_idx);
    lua_setiuservalue(L, -2, 1);
    return v;
}

/* the writable array behind a morphogen or production view */
static double *view_data(lua_State *L, lview *v)
{
    if (v->kind == VIEW_FIELD)
        return sprout_field_write(v->m, v->field);
    if (v->kind == VIEW_PROD) {
        sprout_ctx *ctx = get_ctx(L);
        double *p = sprout_field_production(ctx, v->m, v->field);
        if (!p)
            raise_ctx(L, ctx);
        return p;
    }
    luaL_error(L, "vertex positions are read-only");
    return NULL;
}

/* The view of argument 1 of a metamethod. __index and __newindex run once
 * per element read or written in a rule's loops, so they check the type
 * against the metatable held as their upvalue, not by name through the
 * registry as luaL_checkudata does (a third of their cost). */
static lview *check_view_fast(lua_State *L)
{
    lview *v = lua_touserdata(L, 1);
    if (!v || !lua_getmetatable(L, 1) || !lua_rawequal(L, -1, lua_upvalueindex(1)))
        luaL_typeerror(L, 1, VIEW_MT);
    lua_pop(L, 1);
    return v;
}

static int view_index(lua_State *L)
{
    lview *v = check_view_fast(L);
    if (!lua_isinteger(L, 2)) {
        /* methods: v:fill(x), v:name() */
        luaL_getmetatable(L, VIEW_MT);
        lua_getfield(L, -1, "methods");
        lua_pushvalue(L, 2);
        lua_gettable(L, -2);
        return 1;
    }
    lua_Integer i = lua_tointeger(L, 2);
    int n = sprout_mesh_num_vertices(v->m);
    if (i < 1 || i > n)
        return luaL_error(L, "index %d out of range 1..%d", (int)i, n);
    double x;
    if (v->kind == VIEW_FIELD)
        x = sprout_field_read(v->m, v->field)[i - 1];
    else if (v->kind == VIEW_PROD)
        x = view_data(L, v)[i - 1]; /* raises if the array cannot be allocated */
    else if (v->kind == VIEW_X)
        x = sprout_mesh_positions(v->m)[3 * (i - 1) + v->axis];
    else
        x = sprout_mesh_initial_positions(v->m)[3 * (i - 1) + v->axis];
    lua_pushnumber(L, x);
    return 1;
}

static int view_newindex(lua_State *L)
{
    lview *v = check_view_fast(L);
    lua_Integer i = luaL_checkinteger(L, 2);
    double x = luaL_checknumber(L, 3);
    int n = sprout_mesh_num_vertices(v->m);
    if (i < 1 || i > n)
        return luaL_error(L, "%s: index %d out of range 1..%d", sprout_field_name(v->m, v->field),
                          (int)i, n);
    view_data(L, v)[i - 1] = x;
    return 0;
}

static int view_len(lua_State *L)
{
    lview *v = luaL_checkudata(L, 1, VIEW_MT);
    lua_pushinteger(L, sprout_mesh_num_vertices(v->m));
    return 1;
}

static int view_fill(lua_State *L)
{
    lview *v = luaL_checkudata(L, 1, VIEW_MT);
    double x = luaL_checknumber(L, 2);
    double *d = view_data(L, v);
    int n = sprout_mesh_num_vertices(v->m);
    if (lua_istable(L, 3)) { /* v:fill(x, {indices}) */
        lua_Integer k = luaL_len(L, 3);
        for (lua_Integer j = 1; j <= k; j++) {
            lua_geti(L, 3, j);
            lua_Integer i = lua_tointeger(L, -1);
            lua_pop(L, 1);
            if (i < 1 || i > n)
                return luaL_error(L, "fill: index %d out of range 1..%d", (int)i, n);
            d[i - 1] = x;
        }
    } else {
        for (int i = 0; i < n; i++)
            d[i] = x;
    }
    return 0;
}

static int view_name(lua_State *L)
{
    lview *v = luaL_checkudata(L, 1, VIEW_MT);
    if (v->kind == VIEW_FIELD)
        lua_pushstring(L, sprout_field_name(v->m, v->field));
    else if (v->kind == VIEW_PROD)
        lua_pushfstring(L, "production of %s", sprout_field_name(v->m, v->field));
    else
        lua_pushfstring(L, "%s%c", v->kind == VIEW_X ? "" : "initial ", "xyz"[v->axis]);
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
    push_view(L, 1, lm->m, VIEW_FIELD, check_field_name(L, lm->m, 2), 0);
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
    push_view(L, 1, lm->m, VIEW_PROD, f, 0);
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
    double *v = have_value ? sprout_field_write(lm->m, f) : NULL;
    for (lua_Integer j = 1; j <= k; j++) {
        lua_geti(L, 3, j);
        lua_Integer i = lua_tointeger(L, -1);
        lua_pop(L, 1);
        if (i < 1 || i > n)
            return luaL_error(L, "clamp %s: index %d out of range 1..%d",
                              sprout_field_name(lm->m, f), (int)i, n);
        if (v)
            v[i - 1] = value;
        if (sprout_field_clamp(ctx, lm->m, f, (int)i - 1, on))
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
    push_view(L, 1, lm->m, VIEW_FIELD, f, 0);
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
        push_view(L, 1, lm->m, kind, 0, k);
    return 3;
}
static int m_coords(lua_State *L) { return coords(L, VIEW_X); }
static int m_initial_coords(lua_State *L) { return coords(L, VIEW_X0); }

/* ------------------------------------------------------- interaction */

typedef struct interaction_ud {
    lua_State *L;
    int fn_ref, mesh_ref;
} interaction_ud;

/* The message handler of every protected call (the CLI's too): the error
 * with a traceback, also for error objects that are not strings. */
int sprout_lua_traceback(lua_State *L)
{
    const char *msg = lua_tostring(L, 1);
    if (!msg)
        msg = lua_pushfstring(L, "(error object is a %s value)", luaL_typename(L, 1));
    luaL_traceback(L, L, msg, 1);
    return 1;
}

/* Called by the core in every step: run the Lua function under pcall and
 * hand any error back to the core as a status + message. */
static int call_interaction(void *vud, sprout_ctx *ctx, sprout_mesh *m, double t, double dt,
                            int step)
{
    (void)m;
    interaction_ud *ud = vud;
    lua_State *L = ud->L;
    int top = lua_gettop(L);
    lua_pushcfunction(L, sprout_lua_traceback);
    lua_rawgeti(L, LUA_REGISTRYINDEX, ud->fn_ref);
    lua_rawgeti(L, LUA_REGISTRYINDEX, ud->mesh_ref);
    lua_pushnumber(L, t);
    lua_pushnumber(L, dt);
    lua_pushinteger(L, step);
    int status = lua_pcall(L, 4, 0, top + 1);
    if (status != LUA_OK) {
        sprout_set_error(ctx, SPROUT_ECALLBACK, "step %d: interaction function failed: %s", step,
                         lua_tostring(L, -1));
        lua_settop(L, top);
        return SPROUT_ECALLBACK;
    }
    lua_settop(L, top);
    return 0;
}

static sprout_ctx *volatile g_running_ctx;
static void on_sigint(int sig)
{
    (void)sig;
    if (g_running_ctx)
        sprout_interrupt(g_running_ctx);
}

/* m:step([fn]) -> one growth step */
static int m_step(lua_State *L)
{
    check_mesh(L, 1);
    sprout_ctx *ctx = get_ctx(L);
    interaction_ud ud = {L, LUA_NOREF, LUA_NOREF};
    int have = !lua_isnoneornil(L, 2);
    if (have) {
        luaL_checktype(L, 2, LUA_TFUNCTION);
        lua_pushvalue(L, 2);
        ud.fn_ref = luaL_ref(L, LUA_REGISTRYINDEX);
        lua_pushvalue(L, 1);
        ud.mesh_ref = luaL_ref(L, LUA_REGISTRYINDEX);
    }
    lmesh *lm = check_mesh(L, 1);
    int rc = sprout_step(ctx, lm->m, have ? call_interaction : NULL, &ud);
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
    lua_createtable(L, 0, 12);
#define F(name)                       \
    lua_pushnumber(L, s.name);        \
    lua_setfield(L, -2, #name);
    F(t_interaction) F(t_diffusion) F(t_assembly) F(t_factor) F(t_solve) F(t_refine) F(t_total)
        F(residual) F(max_residual_strain_rate) F(solver_mib)
#undef F
    lua_pushinteger(L, s.symbolic);
    lua_setfield(L, -2, "symbolic");
    lua_pushinteger(L, s.factorized);
    lua_setfield(L, -2, "factorized");
    lua_pushinteger(L, s.iterations);
    lua_setfield(L, -2, "iterations");
    lua_pushinteger(L, s.vertices);
    lua_setfield(L, -2, "vertices");
    lua_pushinteger(L, s.elements);
    lua_setfield(L, -2, "elements");
    lua_pushinteger(L, s.edges_split);
    lua_setfield(L, -2, "edges_split");
    lua_pushinteger(L, s.edges_collapsed);
    lua_setfield(L, -2, "edges_collapsed");
    return 1;
}

/* -------------------------------------------------------------- options */

static int set_option_value(lua_State *L, sprout_ctx *ctx, const char *key, int idx)
{
    int rc;
    if (lua_type(L, idx) == LUA_TNUMBER)
        rc = sprout_option_set_number(ctx, key, lua_tonumber(L, idx));
    else if (lua_type(L, idx) == LUA_TSTRING)
        rc = sprout_option_set(ctx, key, lua_tostring(L, idx));
    else
        rc = sprout_set_error(ctx, SPROUT_EINVAL, "option %s: expected a number or a string, got %s",
                              key, luaL_typename(L, idx));
    return rc;
}

/* sprout.options{dt = 0.1, ...}: set options; sprout.options() -> table */
static int l_options(lua_State *L)
{
    sprout_ctx *ctx = get_ctx(L);
    if (lua_istable(L, 1)) {
        lua_pushnil(L);
        while (lua_next(L, 1)) {
            if (lua_type(L, -2) != LUA_TSTRING)
                return luaL_error(L, "options: keys must be option names");
            if (set_option_value(L, ctx, lua_tostring(L, -2), -1))
                return raise_ctx(L, ctx);
            lua_pop(L, 1);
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
    return 1;
}

static int l_option(lua_State *L)
{
    sprout_ctx *ctx = get_ctx(L);
    const char *name = luaL_checkstring(L, 1);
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

static int l_option_help(lua_State *L)
{
    const char *name, *def, *help;
    lua_newtable(L);
    for (int i = 0; sprout_option_info(i, &name, &def, &help); i++) {
        lua_createtable(L, 0, 3);
        lua_pushstring(L, name);
        lua_setfield(L, -2, "name");
        lua_pushstring(L, def);
        lua_setfield(L, -2, "default");
        lua_pushstring(L, help);
        lua_setfield(L, -2, "help");
        lua_rawseti(L, -2, i + 1);
    }
    return 1;
}

/* ------------------------------------------------------------------ run */

/* sprout.run{mesh = m, interaction = f, outdir = "out", name = "model",
 *            stats = "stats.json", model = "path.lua", resume = false | true |
 *            "changed", state_every = 1} */
static int l_run(lua_State *L)
{
    luaL_checktype(L, 1, LUA_TTABLE);
    sprout_ctx *ctx = get_ctx(L);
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
    interaction_ud ud = {L, LUA_NOREF, LUA_NOREF};
    if (have) {
        lua_pushvalue(L, fn_idx);
        ud.fn_ref = luaL_ref(L, LUA_REGISTRYINDEX);
        lua_pushvalue(L, mesh_idx);
        ud.mesh_ref = luaL_ref(L, LUA_REGISTRYINDEX);
    }
    if (!quiet)
        sprout_set_log(ctx, log_to_stdout, NULL);
    g_running_ctx = ctx;
    void (*old)(int) = signal(SIGINT, on_sigint);
    sprout_run_opts ro = {outdir, name, stats, model, (int)state_every, resume};
    int rc = sprout_run_with(ctx, lm->m, have ? call_interaction : NULL, &ud, &ro);
    signal(SIGINT, old == SIG_ERR ? SIG_DFL : old);
    g_running_ctx = NULL;
    sprout_set_log(ctx, NULL, NULL);
    luaL_unref(L, LUA_REGISTRYINDEX, ud.fn_ref);
    luaL_unref(L, LUA_REGISTRYINDEX, ud.mesh_ref);
    if (rc)
        return raise_ctx_plain(L, ctx);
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

static const luaL_Reg view_methods[] = {{"fill", view_fill}, {"name", view_name}, {NULL, NULL}};

static const luaL_Reg module_fns[] = {
    {"sphere", l_sphere},
    {"cube", l_cube},
    {"box", l_box},
    {"load_msh", l_load_msh},
    {"mesh_from_arrays", l_from_arrays},
    {"options", l_options},
    {"option", l_option},
    {"option_help", l_option_help},
    {"run", l_run},
    {"peak_memory", l_peak_memory},
    {"threads", l_threads},
    {"clock", l_clock},
    {NULL, NULL}};

extern const char sprout_prelude_lua[]; /* lua/prelude.lua, compiled in */

int luaopen_sprout(lua_State *L)
{
    /* context metatable and the one context of this Lua state */
    if (luaL_newmetatable(L, CTX_MT)) {
        lua_pushcfunction(L, ctx_gc);
        lua_setfield(L, -2, "__gc");
    }
    lua_pop(L, 1);
    lua_getfield(L, LUA_REGISTRYINDEX, CTX_KEY);
    if (lua_isnil(L, -1)) {
        lctx *c = lua_newuserdatauv(L, sizeof *c, 0);
        c->ctx = NULL;
        luaL_setmetatable(L, CTX_MT);
        if (sprout_ctx_create(&c->ctx))
            return luaL_error(L, "sprout: out of memory creating the context");
        lua_setfield(L, LUA_REGISTRYINDEX, CTX_KEY);
    }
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
        luaL_newlib(L, view_methods);
        lua_setfield(L, -2, "methods");
    }
    lua_pop(L, 1);

    luaL_newlib(L, module_fns);
    /* the mesh method table, so that the prelude can add methods in Lua */
    luaL_getmetatable(L, MESH_MT);
    lua_getfield(L, -1, "__index");
    lua_setfield(L, -3, "mesh_methods");
    lua_pop(L, 1);
    lua_pushstring(L, SPROUT_VERSION);
    lua_setfield(L, -2, "version");
    /* Conveniences written in Lua, compiled into the binary: called with
     * the module table, they add to it. */
    if (luaL_loadbuffer(L, sprout_prelude_lua, strlen(sprout_prelude_lua), "=sprout/prelude.lua"))
        return lua_error(L);
    lua_pushvalue(L, -2);
    lua_call(L, 1, 0);
    return 1;
}

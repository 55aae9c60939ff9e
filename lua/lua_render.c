/*
 * lua_render.c: pictures from Lua: m:render{...}, m:show{...},
 * sprout.read_vtu(path), sprout.render_vtu(paths, {...}) (one picture per
 * stage, with a common range and framing, or a contact sheet). Options
 * tables become sprout_render_opts; the viewer for m:show comes from the
 * environment here, never in the library.
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lauxlib.h>
#include <lua.h>

#include "sprout.h"

/* The binding's handles, defined in lua_sprout.c (with the tags that make
 * them unforgeable, and the sandbox's confinement of output paths). */
sprout_ctx *sprout_lua_ctx(lua_State *L);
sprout_mesh *sprout_lua_check_mesh(lua_State *L, int i);
int sprout_lua_mesh_confined(lua_State *L, int i);
sprout_mesh **sprout_lua_new_mesh(lua_State *L);
const char *sprout_lua_writer_path(lua_State *L, int mesh, int path, const char *what);
#define MESH_MT "sprout.mesh"
#define ctx_of sprout_lua_ctx
#define mesh_arg sprout_lua_check_mesh
#define push_mesh sprout_lua_new_mesh

/* ------------------------------------------------------------ options */

/* t.key, if present, as exactly n numbers into v: 1; absent: 0 */
static int get_numbers(lua_State *L, int t, const char *key, int n, double *v, const char *shape)
{
    lua_getfield(L, t, key);
    if (lua_isnil(L, -1)) {
        lua_pop(L, 1);
        return 0;
    }
    if (!lua_istable(L, -1) || luaL_len(L, -1) != n)
        luaL_error(L, "render: %s must be %s", key, shape);
    for (int k = 0; k < n; k++) {
        lua_geti(L, -1, k + 1);
        v[k] = luaL_checknumber(L, -1);
        lua_pop(L, 1);
    }
    lua_pop(L, 1);
    return 1;
}

static int get_vec3(lua_State *L, int t, const char *key, double v[3])
{
    lua_getfield(L, t, key);
    if (lua_isnil(L, -1)) {
        lua_pop(L, 1);
        return 0;
    }
    if (!lua_istable(L, -1) || luaL_len(L, -1) != 3)
        return luaL_error(L, "render: %s must be a table of 3 numbers", key);
    for (int k = 0; k < 3; k++) {
        lua_geti(L, -1, k + 1);
        if (!lua_isnumber(L, -1))
            return luaL_error(L, "render: %s[%d] is not a number", key, k + 1);
        v[k] = lua_tonumber(L, -1);
        lua_pop(L, 1);
    }
    lua_pop(L, 1);
    return 1;
}

/* the value on top of the stack, one of list (default def when nil) */
static int choice(lua_State *L, const char *key, const char *def, const char *const list[],
                  const char *help)
{
    const char *v = lua_isnil(L, -1) && def ? def : lua_tostring(L, -1);
    for (int i = 0; v && list[i]; i++)
        if (!strcmp(v, list[i]))
            return i;
    return luaL_error(L, "render: %s = '%s' (expected %s)", key,
                      v ? v : luaL_typename(L, -1), help);
}

static const char *const KNOWN[] = {"path", "field", "component", "reduce", "view", "up",
                                    "section", "range", "bounds", "title", "labels", "width",
                                    "height", "columns", NULL};

/* The options table at index t into o. The strings (field, title) stay
 * valid while the table is on the stack. */
static void read_opts(lua_State *L, int t, const sprout_mesh *m, sprout_render_opts *o)
{
    sprout_render_opts_init(o);
    if (lua_isnoneornil(L, t))
        return;
    luaL_checktype(L, t, LUA_TTABLE);
    lua_pushnil(L);
    while (lua_next(L, t)) {
        const char *k = lua_type(L, -2) == LUA_TSTRING ? lua_tostring(L, -2) : NULL;
        int i = 0;
        while (k && KNOWN[i] && strcmp(KNOWN[i], k))
            i++;
        if (!k || !KNOWN[i])
            luaL_error(L, "render: unknown option '%s' (known: path, field, component, reduce, "
                          "view, up, section, range, bounds, title, labels, width, height, columns)",
                       k ? k : luaL_typename(L, -2));
        lua_pop(L, 1);
    }
    lua_getfield(L, t, "width");
    o->width = (int)luaL_optinteger(L, -1, o->width);
    lua_getfield(L, t, "height");
    o->height = (int)luaL_optinteger(L, -1, o->height);
    lua_pop(L, 2);
    lua_getfield(L, t, "field");
    o->field = luaL_optstring(L, -1, NULL);
    lua_pop(L, 1); /* the string is kept by the table */
    lua_getfield(L, t, "title");
    o->title = luaL_optstring(L, -1, NULL);
    lua_pop(L, 1);
    lua_getfield(L, t, "labels");
    if (!lua_isnil(L, -1))
        o->labels = lua_toboolean(L, -1);
    lua_pop(L, 1);

    static const char *const REDUCE[] = {"default", "component", "magnitude", "trace", NULL};
    lua_getfield(L, t, "reduce");
    o->reduce = choice(L, "reduce", "default", REDUCE, "trace, magnitude or component");
    lua_pop(L, 1);
    lua_getfield(L, t, "component");
    if (lua_type(L, -1) == LUA_TNUMBER) {
        o->component = (int)luaL_checkinteger(L, -1) - 1;
        o->reduce = SPROUT_REDUCE_COMPONENT;
    } else if (lua_type(L, -1) == LUA_TSTRING) {
        static const char *const C3[] = {"x", "y", "z", NULL};
        static const char *const C9[] = {"xx", "xy", "xz", "yx", "yy", "yz", "zx", "zy", "zz", NULL};
        const char *s = lua_tostring(L, -1);
        int c = -1;
        for (int i = 0; C3[i]; i++)
            if (!strcmp(s, C3[i]))
                c = i;
        for (int i = 0; C9[i]; i++)
            if (!strcmp(s, C9[i]))
                c = i;
        if (c < 0)
            luaL_error(L, "render: component '%s' (expected 1-based index, x/y/z or xx..zz)", s);
        o->component = c;
        o->reduce = SPROUT_REDUCE_COMPONENT;
    } else if (!lua_isnil(L, -1)) {
        luaL_error(L, "render: component must be a number or a name");
    }
    lua_pop(L, 1);

    lua_getfield(L, t, "section");
    int has_section = !lua_isnil(L, -1) && !(lua_isboolean(L, -1) && !lua_toboolean(L, -1));
    if (has_section) {
        o->section = 1;
        /* default origin: the centre of the mesh's bounding box */
        const double *x = sprout_mesh_positions(m);
        int nv = sprout_mesh_num_vertices(m);
        for (int k = 0; k < 3; k++) {
            double lo = INFINITY, hi = -INFINITY;
            for (int i = 0; i < nv; i++) {
                lo = fmin(lo, x[3 * i + k]);
                hi = fmax(hi, x[3 * i + k]);
            }
            o->section_origin[k] = 0.5 * (lo + hi);
        }
        double n[3] = {1, 0, 0};
        if (lua_type(L, -1) == LUA_TSTRING) {
            const char *s = lua_tostring(L, -1);
            if (strlen(s) != 1 || s[0] < 'x' || s[0] > 'z')
                luaL_error(L, "render: section '%s' (expected \"x\", \"y\", \"z\" or "
                              "{normal = {..}, origin = {..}})", s);
            n[0] = n[1] = n[2] = 0;
            n[s[0] - 'x'] = 1;
        } else if (lua_istable(L, -1)) {
            int top = lua_gettop(L);
            if (!get_vec3(L, top, "normal", n))
                luaL_error(L, "render: section needs a normal = {nx, ny, nz}");
            get_vec3(L, top, "origin", o->section_origin);
        } else if (!lua_isboolean(L, -1)) {
            luaL_error(L, "render: section must be \"x\", \"y\", \"z\" or a table");
        }
        memcpy(o->section_normal, n, sizeof n);
    }
    lua_pop(L, 1);

    lua_getfield(L, t, "view");
    if (lua_type(L, -1) == LUA_TSTRING) {
        static const char *const VIEWS[] = {"iso", "x", "y", "z", NULL};
        o->view = choice(L, "view", NULL, VIEWS, "iso, x, y, z or {dx, dy, dz}");
    } else if (lua_istable(L, -1)) {
        o->view = SPROUT_VIEW_CUSTOM;
        get_vec3(L, t, "view", o->view_dir);
    } else if (lua_isnil(L, -1) && has_section) {
        /* face the cut: look along the section's normal */
        o->view = SPROUT_VIEW_CUSTOM;
        memcpy(o->view_dir, o->section_normal, sizeof o->view_dir);
        double nz = fabs(o->section_normal[2]) / sqrt(o->section_normal[0] * o->section_normal[0] +
                                                      o->section_normal[1] * o->section_normal[1] +
                                                      o->section_normal[2] * o->section_normal[2]);
        o->up[0] = o->up[1] = o->up[2] = 0;
        o->up[nz > 0.9 ? 1 : 2] = 1;
    } else if (!lua_isnil(L, -1)) {
        luaL_error(L, "render: view must be \"iso\", \"x\", \"y\", \"z\" or {dx, dy, dz}");
    }
    lua_pop(L, 1);
    if (get_vec3(L, t, "up", o->up)) {
        if (o->view != SPROUT_VIEW_CUSTOM)
            luaL_error(L, "render: up goes with an explicit view = {dx, dy, dz}");
    } else if (o->view == SPROUT_VIEW_CUSTOM) {
        /* z up, unless the view is (nearly) along z: then y */
        const double *d = o->view_dir;
        double n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        o->up[0] = o->up[1] = o->up[2] = 0;
        o->up[n > 0 && fabs(d[2]) > 0.9 * n ? 1 : 2] = 1;
    }

    o->has_range = get_numbers(L, t, "range", 2, o->range, "{min, max}");
    o->has_bounds = get_numbers(L, t, "bounds", 6, o->bounds, "{xmin, xmax, ymin, ymax, zmin, zmax}");
}

static int raise(lua_State *L, sprout_ctx *ctx) { return luaL_error(L, "%s", sprout_errmsg(ctx)); }

/* an error about stage file f: its name first */
static int raise_file(lua_State *L, sprout_ctx *ctx, const char *f)
{
    const char *msg = sprout_errmsg(ctx);
    size_t n = strlen(f);
    if (!strncmp(msg, f, n) && msg[n] == ':') /* the reader's messages name it already */
        return luaL_error(L, "%s", msg);
    return luaL_error(L, "%s: %s", f, msg);
}

/* m:render{path = "x.png", ...} -> path, min, max */
static int m_render(lua_State *L)
{
    sprout_mesh *m = mesh_arg(L, 1);
    luaL_checktype(L, 2, LUA_TTABLE);
    lua_getfield(L, 2, "path");
    luaL_checkstring(L, -1);
    /* a sandboxed model's picture goes inside the run's output directory */
    const char *path = sprout_lua_writer_path(L, 1, -1, "m:render");
    sprout_render_opts o;
    read_opts(L, 2, m, &o);
    sprout_ctx *ctx = ctx_of(L);
    double r[2];
    if (sprout_render_png(ctx, m, &o, path, r))
        return raise(L, ctx);
    lua_pushstring(L, path);
    lua_pushnumber(L, r[0]);
    lua_pushnumber(L, r[1]);
    return 3;
}

/* m:show{...}: render (to path, default sprout-show.png in the working
 * directory) and open it with $SPROUT_VIEWER, else xdg-open if present. */
static int m_show(lua_State *L)
{
    sprout_mesh *m = mesh_arg(L, 1);
    if (sprout_lua_mesh_confined(L, 1)) /* it starts a program */
        return luaL_error(L, "m:show: not available in a sandboxed model (use m:render)");
    if (lua_isnoneornil(L, 2)) {
        lua_settop(L, 1);
        lua_newtable(L);
    }
    luaL_checktype(L, 2, LUA_TTABLE);
    lua_getfield(L, 2, "path");
    const char *path = luaL_optstring(L, -1, "sprout-show.png");
    sprout_render_opts o;
    read_opts(L, 2, m, &o);
    sprout_ctx *ctx = ctx_of(L);
    if (sprout_render_png(ctx, m, &o, path, NULL))
        return raise(L, ctx);
    const char *viewer = getenv("SPROUT_VIEWER");
    if ((!viewer || !*viewer) && system("command -v xdg-open >/dev/null 2>&1") == 0)
        viewer = "xdg-open";
    int opened = 0;
    if (viewer && *viewer) {
        luaL_Buffer b;
        luaL_buffinit(L, &b);
        luaL_addstring(&b, viewer);
        luaL_addstring(&b, " '");
        for (const char *p = path; *p; p++) {
            if (*p == '\'')
                luaL_addstring(&b, "'\\''");
            else
                luaL_addchar(&b, *p);
        }
        luaL_addstring(&b, "' >/dev/null 2>&1 &");
        luaL_pushresult(&b);
        opened = system(lua_tostring(L, -1)) == 0;
        lua_pop(L, 1);
    }
    lua_pushstring(L, path);
    lua_pushboolean(L, opened);
    return 2;
}

/* sprout.read_vtu(path) -> mesh */
static int l_read_vtu(lua_State *L)
{
    const char *path = luaL_checkstring(L, 1);
    sprout_ctx *ctx = ctx_of(L);
    sprout_mesh **m = push_mesh(L);
    if (sprout_read_vtu(ctx, path, m))
        return raise(L, ctx);
    return 1;
}

static void union_box(const sprout_mesh *m, double b[6])
{
    const double *x = sprout_mesh_positions(m);
    for (int i = 0; i < sprout_mesh_num_vertices(m); i++)
        for (int k = 0; k < 3; k++) {
            b[2 * k] = fmin(b[2 * k], x[3 * i + k]);
            b[2 * k + 1] = fmax(b[2 * k + 1], x[3 * i + k]);
        }
}

/* the picture's name for stage file f: path pattern with %d (the stage's
 * position, from 0) or, without a path, f with .vtu replaced by .png */
static const char *png_name(lua_State *L, const char *pattern, const char *f, int i)
{
    if (pattern) {
        const char *p = strstr(pattern, "%");
        if (!p)
            return lua_pushfstring(L, "%s", pattern);
        /* one integer conversion, e.g. %d or %04d */
        size_t k = 1;
        while (p[k] >= '0' && p[k] <= '9')
            k++;
        if (p[k] != 'd' || strchr(p + k + 1, '%'))
            luaL_error(L, "render_vtu: path '%s' may hold one %%d (or %%04d) and no other %%",
                       pattern);
        char fmt[16], num[48];
        if (k + 2 > sizeof fmt)
            luaL_error(L, "render_vtu: path '%s': width too long", pattern);
        memcpy(fmt, p, k + 1);
        fmt[k + 1] = 0;
        snprintf(num, sizeof num, fmt, i);
        lua_pushlstring(L, pattern, (size_t)(p - pattern));
        lua_pushstring(L, num);
        lua_pushstring(L, p + k + 1);
        lua_concat(L, 3);
        return lua_tostring(L, -1);
    }
    size_t n = strlen(f);
    if (n > 4 && !strcmp(f + n - 4, ".vtu"))
        return lua_pushfstring(L, "%s.png", lua_pushlstring(L, f, n - 4));
    return lua_pushfstring(L, "%s.png", f);
}

/* sprout.render_vtu(file or {files}, {path =, columns =, ...}) -> list of
 * pictures written, min, max. Several files share one colour range and one
 * framing (the union of their ranges and boxes, unless given), so that
 * the pictures make the frames of a movie; with `columns`, they are tiled
 * into one contact sheet at path instead. */
static int l_render_vtu(lua_State *L)
{
    int nf;
    if (lua_type(L, 1) == LUA_TSTRING) {
        lua_createtable(L, 1, 0);
        lua_pushvalue(L, 1);
        lua_rawseti(L, -2, 1);
        lua_replace(L, 1);
    }
    luaL_checktype(L, 1, LUA_TTABLE);
    nf = (int)luaL_len(L, 1);
    if (nf < 1)
        return luaL_error(L, "render_vtu: no .vtu file given");
    if (lua_isnoneornil(L, 2)) {
        lua_settop(L, 1);
        lua_newtable(L);
    }
    luaL_checktype(L, 2, LUA_TTABLE);
    lua_settop(L, 2);
    lua_getfield(L, 2, "path");
    const char *pattern = luaL_optstring(L, -1, NULL); /* 3 */
    lua_getfield(L, 2, "columns");
    int columns = (int)luaL_optinteger(L, -1, 0);
    lua_pop(L, 1);
    if (columns < 0 || (columns > 0 && !pattern))
        return luaL_error(L, "render_vtu: a contact sheet needs columns >= 1 and a path");
    sprout_ctx *ctx = ctx_of(L);
    int base = lua_gettop(L);
    double box[6] = {INFINITY, -INFINITY, INFINITY, -INFINITY, INFINITY, -INFINITY};
    double range[2] = {INFINITY, -INFINITY};
    sprout_render_opts o;
    /* pass 1: the common framing and range */
    for (int i = 1; i <= nf && nf > 1; i++) {
        lua_geti(L, 1, i);
        const char *f = luaL_checkstring(L, -1);
        sprout_mesh **m = push_mesh(L);
        if (sprout_read_vtu(ctx, f, m))
            return raise(L, ctx);
        read_opts(L, 2, *m, &o);
        union_box(*m, box);
        if (o.field && !o.has_range) {
            unsigned char px[3 * 16 * 16];
            double r[2];
            o.width = o.height = 16;
            o.labels = 0;
            if (sprout_render_rgb(ctx, *m, &o, px, r))
                return raise_file(L, ctx, f);
            range[0] = fmin(range[0], r[0]);
            range[1] = fmax(range[1], r[1]);
        }
        sprout_mesh_destroy(m);
        lua_settop(L, base);
    }
    /* the contact sheet and one tile, as userdata so that an error frees them */
    lua_getfield(L, 2, "width");
    int tw = (int)luaL_optinteger(L, -1, 800);
    lua_getfield(L, 2, "height");
    int th = (int)luaL_optinteger(L, -1, 600);
    lua_settop(L, base);
    int cols = nf < columns ? nf : columns, rows = columns ? (nf + columns - 1) / columns : 0;
    unsigned char *sheet = NULL, *tile = NULL;
    if (columns > 0) {
        if (tw < 16 || th < 16 || tw > 8192 || th > 8192)
            return luaL_error(L, "render_vtu: size %d x %d out of range 16..8192", tw, th);
        if ((double)tw * cols > 65536 || (double)th * rows > 65536)
            return luaL_error(L, "render_vtu: a contact sheet of %d x %d tiles of %d x %d is too large",
                              cols, rows, tw, th);
        size_t n = 3 * (size_t)tw * th * (size_t)cols * rows;
        sheet = lua_newuserdatauv(L, n, 0);
        memset(sheet, 255, n);
        tile = lua_newuserdatauv(L, 3 * (size_t)tw * th, 0);
    }
    lua_newtable(L); /* the pictures written */
    int out = lua_gettop(L);
    double used[2] = {0, 0};
    for (int i = 1; i <= nf; i++) {
        lua_geti(L, 1, i);
        const char *f = luaL_checkstring(L, -1);
        sprout_mesh **m = push_mesh(L);
        if (sprout_read_vtu(ctx, f, m))
            return raise(L, ctx);
        read_opts(L, 2, *m, &o);
        if (nf > 1) {
            if (!o.has_bounds) {
                memcpy(o.bounds, box, sizeof box);
                o.has_bounds = 1;
            }
            if (o.field && !o.has_range) {
                o.range[0] = range[0];
                o.range[1] = range[1];
                /* a field constant over all stages: no range to share */
                o.has_range = range[0] < range[1];
            }
        }
        if (columns > 0) {
            if (sprout_render_rgb(ctx, *m, &o, tile, used))
                return raise_file(L, ctx, f);
            int c = (i - 1) % columns, r = (i - 1) / columns;
            for (int y = 0; y < th; y++)
                memcpy(sheet + 3 * (((size_t)r * th + y) * (size_t)tw * cols + (size_t)c * tw),
                       tile + 3 * (size_t)y * tw, 3 * (size_t)tw);
        } else {
            const char *png = png_name(L, pattern, f, i - 1);
            if (sprout_render_png(ctx, *m, &o, png, used))
                return raise_file(L, ctx, f);
            lua_pushstring(L, png);
            lua_rawseti(L, out, i);
        }
        sprout_mesh_destroy(m);
        lua_settop(L, out);
    }
    if (columns > 0) {
        if (sprout_write_png(ctx, pattern, tw * cols, th * rows, sheet, "contact sheet"))
            return raise(L, ctx);
        lua_pushstring(L, pattern);
        lua_rawseti(L, out, 1);
    }
    lua_pushnumber(L, used[0]);
    lua_pushnumber(L, used[1]);
    return 3;
}

extern const char sprout_plot_lua[]; /* lua/plot.lua, compiled in */

/* Called by luaopen_sprout with the module table on top. */
int sprout_lua_render_open(lua_State *L)
{
    luaL_getmetatable(L, MESH_MT);
    lua_getfield(L, -1, "__index");
    lua_pushcfunction(L, m_render);
    lua_setfield(L, -2, "render");
    lua_pushcfunction(L, m_show);
    lua_setfield(L, -2, "show");
    lua_pop(L, 2);
    lua_pushcfunction(L, l_read_vtu);
    lua_setfield(L, -2, "read_vtu");
    lua_pushcfunction(L, l_render_vtu);
    lua_setfield(L, -2, "render_vtu");
    if (luaL_loadbuffer(L, sprout_plot_lua, strlen(sprout_plot_lua), "=sprout/plot.lua"))
        return lua_error(L);
    lua_pushvalue(L, -2);
    lua_call(L, 1, 0);
    return 0;
}

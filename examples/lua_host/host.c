/*
 * A host application that owns its mesh and context and lets a Lua model
 * script grow it: the script sets up a morphogen on the host's mesh, its
 * interaction function runs inside the host's own sprout_run loop, and the
 * run's lines come through the host's log callback.
 * usage: lua_host MODEL.lua OUTDIR
 */
#include <stdio.h>
#include <string.h>

#include <lauxlib.h>
#include <lualib.h>

#include <sprout.h>
#include <sprout_lua.h>

static int lines;
static void host_log(void *ud, const char *msg)
{
    (void)ud;
    lines++;
    printf("host log: %s\n", msg);
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: %s MODEL.lua OUTDIR\n", argv[0]);
        return 2;
    }
    sprout_ctx *ctx = NULL;
    sprout_mesh *m = NULL;
    sprout_lua_model *model = NULL;
    int rc = sprout_ctx_create(&ctx);
    if (!rc)
        rc = sprout_mesh_sphere(ctx, 1.0, 4, &m); /* the host's own mesh */
    lua_State *L = luaL_newstate();
    luaL_openlibs(L);
    sprout_set_log(ctx, host_log, NULL);
    if (!rc)
        rc = sprout_lua_open(L, ctx);
    if (!rc)
        rc = sprout_lua_model_load(L, argv[1], m, 0, &model); /* sandboxed */
    if (!rc)
        rc = sprout_option_set(ctx, "steps", "4");
    if (!rc)
        rc = sprout_run(ctx, m, sprout_lua_model_interaction, model, argv[2], "lua_host", NULL);
    if (rc) {
        fprintf(stderr, "lua_host: %s\n", sprout_errmsg(ctx));
    } else {
        int gf = sprout_field_find(m, "GF");
        const double *g = sprout_field_read(m, gf);
        double gmax = 0;
        for (int i = 0; g && i < sprout_mesh_num_vertices(m); i++)
            gmax = g[i] > gmax ? g[i] : gmax;
        printf("lua_host: the model grew the host's mesh to t = %g (step %d); GF up to %.3f; "
               "%d log lines\n",
               sprout_mesh_time(m), sprout_mesh_step_number(m), gmax, lines);
        rc = gf >= 0 && gmax > 0.5 && sprout_mesh_step_number(m) == 4 && lines == 5 ? 0 : 1;
    }
    sprout_lua_model_free(&model);
    lua_close(L);
    sprout_mesh_destroy(&m);
    sprout_ctx_destroy(&ctx);
    return rc ? 1 : 0;
}

/*
 * sprout_lua.h: sprout's Lua layer for host applications that want model
 * scripts: open the sprout module into the host's own lua_State (on the
 * host's context), hand host meshes to Lua and back, and run a model
 * script's interaction function on a host's mesh as the C callback of
 * sprout_step or sprout_run. Link the Lua module's code with the host (the
 * CLI's objects, or the module loaded with `require`) and liblua5.4.
 *
 * The context and meshes stay the host's: the Lua side never destroys
 * them, and lines a Lua run would print go through the context's log
 * callback (sprout_set_log). The model is sandboxed unless trusted (the
 * sandbox, the instruction and memory limits and what they do not promise
 * are in docs/lua-api.md); the limits count the whole Lua state, whose
 * allocator the module wraps.
 */
#ifndef SPROUT_LUA_H
#define SPROUT_LUA_H

#include <lua.h>

#include "sprout.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Open the sprout module into L as the global `sprout` (and
 * package.loaded.sprout), on ctx: the host's context, borrowed (the host
 * destroys it after lua_close(L)); NULL makes the module its own. Once per
 * state; SPROUT_EMISUSE for a state that has a sprout context already. */
int sprout_lua_open(lua_State *L, sprout_ctx *ctx);
/* The context of L's sprout module, or NULL. */
sprout_ctx *sprout_lua_context(lua_State *L);
/* Push m (the host's, not destroyed by Lua) as a sprout.mesh. */
int sprout_lua_push_mesh(lua_State *L, sprout_mesh *m);
/* The mesh at idx (a sprout.mesh, the host's or one a script made), or NULL. */
sprout_mesh *sprout_lua_to_mesh(lua_State *L, int idx);

/* A model script loaded to run on a host's mesh: the script sees it as
 * sprout.host_mesh() (and sets up organisers, diffusion, ... on it); the
 * model's options are applied to the context; its interaction function is
 * called by sprout_lua_model_interaction, a sprout_interaction_fn:
 *   sprout_step(ctx, m, sprout_lua_model_interaction, model). */
typedef struct sprout_lua_model sprout_lua_model;
int sprout_lua_model_load(lua_State *L, const char *path, sprout_mesh *m, int trusted,
                          sprout_lua_model **out);
int sprout_lua_model_interaction(void *model, sprout_ctx *ctx, sprout_mesh *m, double t,
                                 double dt, int step);
void sprout_lua_model_free(sprout_lua_model **model);

#ifdef __cplusplus
}
#endif
#endif /* SPROUT_LUA_H */

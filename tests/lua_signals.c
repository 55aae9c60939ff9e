/*
 * The executable's signal handling (sprout_lua_catch_signals) across
 * lua_close: a SIGTERM that comes while the state closes, after its
 * context is destroyed, or after the state is gone, is recorded for the
 * exit status (sprout_lua_caught_signal) and reaches neither the freed
 * context nor the freed state. Before, the handler wrote into both: under
 * the sanitizers, a heap use after free in sprout_interrupt.
 *
 * The signal "while it closes" is raised by the finalizer of a userdata
 * made before the sprout module is opened: Lua calls finalizers in the
 * reverse order of their marking, so this one runs after the context's.
 */
#include <lauxlib.h>
#include <lualib.h>
#include <signal.h>
#include <stdio.h>

#include "check.h"
#include "sprout_lua.h"

/* the executable's (lua/lua_sprout.c, private to the CLI) */
void sprout_lua_catch_signals(lua_State *L);
int sprout_lua_caught_signal(void);
int luaopen_sprout(lua_State *L);

static int late_finalizer_ran;

static int raise_late(lua_State *L)
{
    (void)L;
    late_finalizer_ran = 1;
    raise(SIGTERM);
    return 0;
}

int main(void)
{
    lua_State *L = luaL_newstate();
    CHECK(L != NULL);
    luaL_openlibs(L);
    /* the late finalizer: a userdata in the registry, marked before the module */
    lua_newuserdatauv(L, 1, 0);
    lua_createtable(L, 0, 1);
    lua_pushcfunction(L, raise_late);
    lua_setfield(L, -2, "__gc");
    lua_setmetatable(L, -2);
    lua_setfield(L, LUA_REGISTRYINDEX, "test.late");
    luaL_requiref(L, "sprout", luaopen_sprout, 1);
    lua_pop(L, 1);
    CHECK(sprout_lua_context(L) != NULL);
    sprout_lua_catch_signals(L);

    CHECK(sprout_lua_caught_signal() == 0);

    lua_close(L); /* the late finalizer raises SIGTERM after the context is gone */
    CHECK(late_finalizer_ran);
    CHECK(sprout_lua_caught_signal() == SIGTERM);
    raise(SIGTERM); /* and one after the state is gone */
    CHECK(sprout_lua_caught_signal() == SIGTERM);
    printf("signals across lua_close: recorded (%d), nothing freed touched\n",
           sprout_lua_caught_signal());
    CHECK_DONE();
}

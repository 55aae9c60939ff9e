/*
 * cli.c: the `sprout` executable, an ordinary client of the Lua binding
 * (as lua.c is of the Lua API).
 *
 *   sprout run MODEL.lua [-o DIR] [--steps N] [--set key=value ...] [--stats FILE.json]
 *              [--trusted]             run a model, sandboxed unless --trusted
 *              [--param name=value ...] [--params] [--sweep name=v1,v2,...]
 *                                      the model's parameters (sprout.params)
 *              [--png] [--png-field F] a picture per written stage
 *              [--resume | --resume-changed] [--state-every K]
 *   sprout render STAGE.vtu ...        pictures of stages (lua/cli_render.c)
 *   sprout script FILE.lua [ARGS...]   run a (trusted) Lua script with `sprout` loaded
 *   sprout options                     list the options, defaults and help
 *   sprout [repl] [-e STAT] [-l MOD] [-i] [MODEL.lua]
 *                                      interactive Lua with `sprout` loaded (lua/repl.c)
 */
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <lauxlib.h>
#include <lua.h>
#include <lualib.h>

#include "sprout.h"

int luaopen_sprout(lua_State *L);
/* lua_sprout.c: the binding's message handler (error + traceback), and
 * its handling of SIGINT and SIGTERM */
int sprout_lua_traceback(lua_State *L);
void sprout_lua_push_without_glue(lua_State *L, const char *msg);
void sprout_lua_catch_signals(lua_State *L);
int sprout_lua_caught_signal(void);

/* Leave as a caught signal asks: killed by it, once everything is closed,
 * so that a shell loop around `sprout run` stops too (status 128 + n). */
static int finish(int rc)
{
    int sig = sprout_lua_caught_signal();
    if (sig) {
        fflush(NULL);
        signal(sig, SIG_DFL);
        raise(sig);
    }
    return rc;
}

/* Call the function on top of the stack (with nargs below it) under a
 * traceback; print the error and return 1 on failure. */
static int docall(lua_State *L, int nargs, int nres)
{
    int base = lua_gettop(L) - nargs;
    lua_pushcfunction(L, sprout_lua_traceback);
    lua_insert(L, base);
    int status = lua_pcall(L, nargs, nres, base);
    lua_remove(L, base);
    if (status != LUA_OK) {
        fprintf(stderr, "sprout: %s\n", lua_tostring(L, -1));
        lua_pop(L, 1);
        return 1;
    }
    return 0;
}

static lua_State *new_state(void)
{
    lua_State *L = luaL_newstate();
    if (!L) {
        fprintf(stderr, "sprout: cannot create a Lua state (out of memory)\n");
        exit(1);
    }
    luaL_openlibs(L);
    luaL_requiref(L, "sprout", luaopen_sprout, 1); /* also sets global `sprout` */
    lua_pop(L, 1);
    return L;
}

static void usage(FILE *f)
{
    fprintf(f,
            "usage: sprout run MODEL.lua [-o DIR] [--steps N] [--set key=value ...] "
            "[--stats FILE.json] [--trusted] [--png] [--png-field F]\n"
            "                  [--resume | --resume-changed] [--state-every K]\n"
            "                  [--param name=value ...] [--params] [--sweep name=v1,v2,...]\n"
            "       sprout render STAGE.vtu [...] [-o OUT.png] [--field F ...] (sprout render -h)\n"
            "       sprout script FILE.lua [ARGS...]\n"
            "       sprout options\n"
            "       sprout [repl] [-e STAT] [-l MOD] [-i] [MODEL.lua]   (sprout -i MODEL.lua)\n");
}

/* The message handler of `sprout run`: the error as raised, with no
 * traceback of its own (the prelude's errors are the user's: a missing
 * file, an unknown option), and any traceback a model's error carries
 * without sprout's own frames (lua_sprout.c), so that what is left points
 * into the model. */
static int run_message(lua_State *L)
{
    const char *msg = lua_tostring(L, 1);
    if (!msg) {
        lua_pushfstring(L, "(error object is a %s value)", luaL_typename(L, 1));
        return 1;
    }
    sprout_lua_push_without_glue(L, msg);
    return 1;
}

/* numbers stay numbers, words (growth_mode=linear) stay strings */
static void push_value(lua_State *L, const char *s, size_t n)
{
    lua_pushlstring(L, s, n);
    if (lua_stringtonumber(L, lua_tostring(L, -1)) != 0)
        lua_remove(L, -2);
}

/* name=value, or a usage error */
static const char *split_kv(const char *flag, const char *kv)
{
    const char *eq = strchr(kv, '=');
    if (!eq || eq == kv)
        fprintf(stderr, "sprout run: %s wants name=value, got '%s'\n", flag, kv);
    return eq && eq != kv ? eq : NULL;
}

static int cmd_run(int argc, char **argv)
{
    const char *model = NULL, *outdir = NULL, *stats = NULL, *steps = NULL, *png_field = NULL,
               *every = NULL;
    int png = 0, resume = 0;
    lua_State *L = new_state();
    lua_getglobal(L, "sprout");
    lua_getfield(L, -1, "run_model");
    lua_remove(L, -2);
    int args_idx = lua_gettop(L) + 1;
    lua_newtable(L); /* args */
    lua_newtable(L); /* args.set */
    lua_newtable(L); /* args.params */
    lua_insert(L, -2);
    int nset = 0, trusted = 0, list_params = 0;
    const char *sweep = NULL;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--trusted")) {
            trusted = 1;
            continue;
        }
        if (!strcmp(a, "--params")) {
            list_params = 1;
            continue;
        }
        if ((!strcmp(a, "-o") || !strcmp(a, "--steps") || !strcmp(a, "--set") ||
             !strcmp(a, "--stats") || !strcmp(a, "--png-field") || !strcmp(a, "--state-every") ||
             !strcmp(a, "--param") || !strcmp(a, "--sweep")) && i + 1 >= argc) {
            fprintf(stderr, "sprout run: %s needs a value\n", a);
            lua_close(L);
            return 2;
        }
        if (!strcmp(a, "-o")) {
            outdir = argv[++i];
        } else if (!strcmp(a, "--steps")) {
            steps = argv[++i];
        } else if (!strcmp(a, "--stats")) {
            stats = argv[++i];
        } else if (!strcmp(a, "--png")) {
            png = 1;
        } else if (!strcmp(a, "--png-field")) {
            png = 1;
            png_field = argv[++i];
        } else if (!strcmp(a, "--resume")) {
            resume = 1;
        } else if (!strcmp(a, "--resume-changed")) {
            resume = 2;
        } else if (!strcmp(a, "--state-every")) {
            every = argv[++i];
        } else if (!strcmp(a, "--set")) {
            const char *kv = argv[++i], *eq = split_kv(a, kv);
            if (!eq) {
                lua_close(L);
                return 2;
            }
            lua_createtable(L, 2, 0);
            lua_pushlstring(L, kv, (size_t)(eq - kv));
            lua_rawseti(L, -2, 1);
            push_value(L, eq + 1, strlen(eq + 1));
            lua_rawseti(L, -2, 2);
            lua_rawseti(L, -2, ++nset);
        } else if (!strcmp(a, "--param")) {
            const char *kv = argv[++i], *eq = split_kv(a, kv);
            if (!eq) {
                lua_close(L);
                return 2;
            }
            lua_pushlstring(L, kv, (size_t)(eq - kv));
            push_value(L, eq + 1, strlen(eq + 1));
            lua_rawset(L, -4); /* args.params, below args.set */
        } else if (!strcmp(a, "--sweep")) {
            sweep = argv[++i];
            const char *eq = split_kv(a, sweep);
            if (!eq || !eq[1]) {
                if (eq)
                    fprintf(stderr, "sprout run: --sweep wants name=v1,v2,..., got '%s'\n", sweep);
                lua_close(L);
                return 2;
            }
        } else if (a[0] == '-') {
            fprintf(stderr, "sprout run: unknown flag '%s'\n", a);
            usage(stderr);
            lua_close(L);
            return 2;
        } else if (!model) {
            model = a;
        } else {
            fprintf(stderr, "sprout run: more than one model given ('%s', '%s')\n", model, a);
            lua_close(L);
            return 2;
        }
    }
    if (!model) {
        usage(stderr);
        lua_close(L);
        return 2;
    }
    lua_setfield(L, args_idx, "set");
    lua_setfield(L, args_idx, "params");
    if (list_params) {
        lua_pushboolean(L, 1);
        lua_setfield(L, -2, "list_params");
    }
    if (sweep) { /* args.sweep = {name, {v1, v2, ...}} */
        const char *eq = strchr(sweep, '='), *p = eq + 1;
        lua_createtable(L, 2, 0);
        lua_pushlstring(L, sweep, (size_t)(eq - sweep));
        lua_rawseti(L, -2, 1);
        lua_newtable(L);
        for (int k = 1;; k++) {
            const char *comma = strchr(p, ',');
            size_t n = comma ? (size_t)(comma - p) : strlen(p);
            if (n == 0) {
                fprintf(stderr, "sprout run: --sweep '%s' has an empty value\n", sweep);
                lua_close(L);
                return 2;
            }
            push_value(L, p, n);
            lua_rawseti(L, -2, k);
            if (!comma)
                break;
            p = comma + 1;
        }
        lua_rawseti(L, -2, 2);
        lua_setfield(L, -2, "sweep");
    }
    lua_pushboolean(L, trusted);
    lua_setfield(L, -2, "trusted");
    if (outdir) {
        lua_pushstring(L, outdir);
        lua_setfield(L, -2, "outdir");
    }
    if (stats) {
        lua_pushstring(L, stats);
        lua_setfield(L, -2, "stats");
    }
    if (png && sprout_mpi_rank() > 0) /* rank 0 writes the stages and their pictures */
        png = 0;
    if (png) { /* a picture per stage (lua/lua_render.c through the prelude) */
        lua_pushstring(L, png_field ? png_field : "");
        lua_setfield(L, -2, "png");
    }
    if (steps) {
        char *end;
        long n = strtol(steps, &end, 10);
        if (*end || n < 1) {
            fprintf(stderr, "sprout run: --steps wants a positive integer, got '%s'\n", steps);
            lua_close(L);
            return 2;
        }
        lua_pushinteger(L, n);
        lua_setfield(L, -2, "steps");
    }
    if (every) {
        char *end;
        long k = strtol(every, &end, 10);
        if (*end || !*every || k < 0 || k > 1000000000) {
            fprintf(stderr, "sprout run: --state-every wants an integer >= 0, got '%s'\n", every);
            lua_close(L);
            return 2;
        }
        lua_pushinteger(L, k);
        lua_setfield(L, -2, "state_every");
    }
    if (resume) {
        if (resume == 2)
            lua_pushstring(L, "changed");
        else
            lua_pushboolean(L, 1);
        lua_setfield(L, -2, "resume");
    }
    lua_pushstring(L, model);
    lua_insert(L, -2);
    sprout_lua_catch_signals(L);
    lua_pushcfunction(L, run_message);
    lua_insert(L, -4);
    int rc = lua_pcall(L, 2, 1, -4) != LUA_OK;
    if (rc)
        fprintf(stderr, "sprout: %s\n", lua_tostring(L, -1));
    if (rc == 0 && list_params) { /* the model's parameters, not run */
        lua_getfield(L, -1, "param_list");
        for (lua_Integer i = 1; lua_geti(L, -1, i) == LUA_TTABLE; i++) {
            lua_getfield(L, -1, "name");
            lua_getfield(L, -2, "value");
            lua_getfield(L, -3, "help");
            const char *value = luaL_tolstring(L, -2, NULL); /* pushed: name at -4, help at -2 */
            printf("%-22s %-12s %s\n", lua_tostring(L, -4), value, lua_tostring(L, -2));
            lua_pop(L, 5);
        }
    }
    lua_close(L);
    return finish(rc);
}

static int cmd_script(int argc, char **argv)
{
    if (argc < 1) {
        usage(stderr);
        return 2;
    }
    lua_State *L = new_state();
    lua_createtable(L, argc, 1);
    for (int i = 0; i < argc; i++) {
        lua_pushstring(L, argv[i]);
        lua_rawseti(L, -2, i);
    }
    lua_setglobal(L, "arg");
    if (luaL_loadfile(L, argv[0]) != LUA_OK) {
        fprintf(stderr, "sprout: %s\n", lua_tostring(L, -1));
        lua_close(L);
        return 1;
    }
    for (int i = 1; i < argc; i++)
        lua_pushstring(L, argv[i]);
    sprout_lua_catch_signals(L);
    int rc = docall(L, argc - 1, 0);
    lua_close(L);
    return finish(rc);
}

/* The engine's options and the binding's (the Lua limits), as
 * sprout.option_help() lists them */
static int cmd_options(void)
{
    lua_State *L = new_state();
    lua_getglobal(L, "sprout");
    lua_getfield(L, -1, "option_help");
    lua_call(L, 0, 1);
    for (lua_Integer i = 1; lua_geti(L, -1, i) == LUA_TTABLE; i++) {
        lua_getfield(L, -1, "name");
        lua_getfield(L, -2, "default");
        lua_getfield(L, -3, "help");
        printf("%-22s %-12s %s\n", lua_tostring(L, -3), lua_tostring(L, -2), lua_tostring(L, -1));
        lua_pop(L, 4);
    }
    lua_close(L);
    return 0;
}

/* lua/repl.c: the interactive Lua (line editing, history, completion) */
int sprout_cli_repl(lua_State *L, int argc, char **argv);

static int cmd_repl(int argc, char **argv)
{
    lua_State *L = new_state();
    int rc = sprout_cli_repl(L, argc, argv);
    lua_close(L);
    return rc;
}

static int dispatch(int argc, char **argv);

/* Under an MPI launcher (a build with PETSc) every rank runs the same
 * command; rank 0 alone prints and writes (sprout_mpi_init). */
/* A large mesh's first step touches gigabytes of fresh memory, and every
 * 4 KiB page of it costs a page fault: glibc's malloc can hand out
 * transparent huge pages instead (its tunable glibc.malloc.hugetlb=1,
 * read only when a process starts), which on the 266k-vertex sphere cuts
 * the page faults 35x and the CPU time of a 4-step run by a third
 * (bench/README.md section 9). So the CLI starts itself again, once, with
 * that tunable when GLIBC_TUNABLES is not set at all; a value the user
 * set (even an empty one) is kept, and a run under valgrind (whose
 * preload would not follow the new image) is left alone. */
static void with_huge_pages(char **argv)
{
#ifdef __GLIBC__
    const char *pre = getenv("LD_PRELOAD");
    if (getenv("GLIBC_TUNABLES") || (pre && strstr(pre, "vgpreload")))
        return;
    if (setenv("GLIBC_TUNABLES", "glibc.malloc.hugetlb=1", 1))
        return;
    execv("/proc/self/exe", argv);
    unsetenv("GLIBC_TUNABLES"); /* no restart: go on as we are */
#else
    (void)argv;
#endif
}

int main(int argc, char **argv)
{
    with_huge_pages(argv);
    if (sprout_mpi_init() != SPROUT_OK) {
        fprintf(stderr, "sprout: PETSc and MPI failed to initialise\n");
        return 1;
    }
    if (sprout_mpi_rank() > 0 && !freopen("/dev/null", "w", stdout)) {
        fprintf(stderr, "sprout: rank %d cannot silence its output\n", sprout_mpi_rank());
        return 1;
    }
    int rc = dispatch(argc, argv);
    fflush(NULL);
    sprout_mpi_finalize(rc);
    return rc;
}

static int dispatch(int argc, char **argv)
{
    if (argc < 2)
        return cmd_repl(0, argv + 1);
    if (!strcmp(argv[1], "repl"))
        return cmd_repl(argc - 2, argv + 2);
    /* lua5.4's flags: sprout -i MODEL.lua, sprout -e STAT */
    if (!strcmp(argv[1], "-i") || !strcmp(argv[1], "-e") || !strcmp(argv[1], "-l"))
        return cmd_repl(argc - 1, argv + 1);
    if (!strcmp(argv[1], "run"))
        return cmd_run(argc - 2, argv + 2);
    if (!strcmp(argv[1], "render")) { int sprout_cli_render(int, char **); return sprout_cli_render(argc - 2, argv + 2); }
    if (!strcmp(argv[1], "script"))
        return cmd_script(argc - 2, argv + 2);
    if (!strcmp(argv[1], "options"))
        return cmd_options();
    if (!strcmp(argv[1], "--version")) {
        printf("sprout %s\n", SPROUT_VERSION);
        return 0;
    }
    if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h")) {
        usage(stdout);
        return 0;
    }
    fprintf(stderr, "sprout: unknown command '%s'\n", argv[1]);
    usage(stderr);
    return 2;
}

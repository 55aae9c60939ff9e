/*
 * repl.c: `sprout repl`, the interactive Lua of the sprout executable. It
 * does what stock lua5.4 does (LUA_INIT, -e, -l, -i, bare expressions and
 * `=expr` print their values, Ctrl-C interrupts the running code and keeps
 * the state), with line editing, a persistent history and Tab completion
 * through libedit, and a model at hand with `sprout repl MODEL.lua`. How
 * values print, help() and what Tab completes are lua/repl.lua's.
 *
 *   sprout repl [-e STAT] [-l MOD] [-i] [MODEL.lua]
 */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <histedit.h>
#include <lauxlib.h>
#include <lua.h>
#include <lualib.h>

#include "sprout.h"

int sprout_lua_traceback(lua_State *L);
extern const char sprout_repl_lua[]; /* lua/repl.lua, compiled in */
extern const char sprout_api_md[];   /* docs/lua-api.md, compiled in: help() reads it */

/* ------------------------------------------------------------- Ctrl-C
 * While Lua code runs, SIGINT arms a hook that raises "interrupted!" at
 * the next instruction, as lua.c does. A step or run of the binding's
 * installs its own handler for its duration (it stops the core at its next
 * safe point) and puts this one back after. At the prompt, SIGINT drops the
 * line being typed. */

static lua_State *volatile g_L;
static volatile sig_atomic_t g_running, g_sigint;

static void stop_hook(lua_State *L, lua_Debug *ar)
{
    (void)ar;
    lua_sethook(L, NULL, 0, 0);
    luaL_error(L, "interrupted!");
}

static void on_sigint(int sig)
{
    (void)sig;
    g_sigint = 1;
    if (g_running && g_L)
        lua_sethook(g_L, stop_hook, LUA_MASKCALL | LUA_MASKRET | LUA_MASKCOUNT, 1);
}

static void catch_sigint(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_sigint;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0; /* no SA_RESTART: a read at the prompt returns */
    sigaction(SIGINT, &sa, NULL);
}

/* Call the function on top of the stack (nargs below it) under a
 * traceback; print an error and return 1. */
static int docall(lua_State *L, int nargs, int nres)
{
    int base = lua_gettop(L) - nargs;
    lua_pushcfunction(L, sprout_lua_traceback);
    lua_insert(L, base);
    g_sigint = 0;
    g_running = 1;
    int status = lua_pcall(L, nargs, nres, base);
    g_running = 0;
    lua_sethook(L, NULL, 0, 0); /* a Ctrl-C that came as the call ended */
    lua_remove(L, base);
    if (status != LUA_OK) {
        const char *msg = lua_tostring(L, -1);
        fprintf(stderr, "%s\n", msg ? msg : "(error object is not a string)");
        fflush(stderr);
        lua_pop(L, 1);
        return 1;
    }
    return 0;
}

/* R.name, from the table lua/repl.lua returned (at registry key "sprout.repl") */
static void push_repl_fn(lua_State *L, const char *name)
{
    lua_getfield(L, LUA_REGISTRYINDEX, "sprout.repl");
    lua_getfield(L, -1, name);
    lua_remove(L, -2);
}

/* ------------------------------------------------------- reading lines */

typedef struct reader {
    int tty;
    EditLine *el;
    History *hist;
    char *histfile;
    const char *prompt;
    char *buf; /* getline's, when stdin is not a terminal */
    size_t cap;
} reader;

static lua_State *g_complete_L;

static char *repl_prompt(EditLine *el)
{
    reader *r;
    el_get(el, EL_CLIENTDATA, &r);
    return (char *)r->prompt;
}

/* Tab: lua/repl.lua's complete(text before the cursor) gives what to
 * insert and the candidates; several are listed under the line. */
static unsigned char complete(EditLine *el, int ch)
{
    (void)ch;
    lua_State *L = g_complete_L;
    const LineInfo *li = el_line(el);
    int top = lua_gettop(L);
    push_repl_fn(L, "complete");
    lua_pushlstring(L, li->buffer, (size_t)(li->cursor - li->buffer));
    if (lua_pcall(L, 1, 2, 0) != LUA_OK) {
        lua_settop(L, top);
        return CC_ERROR;
    }
    unsigned char rc = CC_REFRESH;
    size_t n = lua_rawlen(L, -1);
    const char *ins = lua_tostring(L, -2);
    if (ins && *ins) {
        el_insertstr(el, ins);
    } else if (n > 1) {
        fputc('\n', stdout);
        for (size_t i = 1; i <= n; i++) {
            lua_rawgeti(L, -1, (lua_Integer)i);
            fprintf(stdout, "%s%s", lua_tostring(L, -1), i < n ? "  " : "\n");
            lua_pop(L, 1);
        }
        fflush(stdout);
        rc = CC_REDISPLAY;
    } else {
        rc = CC_ERROR; /* nothing to complete: beep */
    }
    lua_settop(L, top);
    return rc;
}

static void reader_open(reader *r, lua_State *L)
{
    memset(r, 0, sizeof *r);
    r->tty = isatty(STDIN_FILENO) && isatty(STDOUT_FILENO);
    if (!r->tty)
        return;
    g_complete_L = L;
    r->hist = history_init();
    HistEvent ev;
    history(r->hist, &ev, H_SETSIZE, 1000);
    history(r->hist, &ev, H_SETUNIQUE, 1);
    const char *path = getenv("SPROUT_HISTORY"), *home = getenv("HOME");
    if (path && *path) {
        r->histfile = strdup(path);
    } else if (home && *home) {
        size_t len = strlen(home) + sizeof "/.sprout_history";
        if ((r->histfile = malloc(len)))
            snprintf(r->histfile, len, "%s/.sprout_history", home);
    }
    if (r->histfile)
        history(r->hist, &ev, H_LOAD, r->histfile); /* absent the first time */
    r->el = el_init("sprout", stdin, stdout, stderr);
    el_set(r->el, EL_CLIENTDATA, r);
    el_set(r->el, EL_EDITOR, "emacs");
    el_set(r->el, EL_PROMPT, repl_prompt);
    el_set(r->el, EL_HIST, history, r->hist);
    /* the wide call: el_set's narrow EL_ADDFN copies the two strings and
     * never frees them */
    el_wset(r->el, EL_ADDFN, L"sprout-complete", L"complete a name", complete);
    el_set(r->el, EL_BIND, "^I", "sprout-complete", NULL);
    el_source(r->el, NULL); /* ~/.editrc, if any */
}

/* The next line without its newline (no length limit), or NULL at the end
 * of input; *intr says a Ctrl-C dropped the line being typed. */
static const char *reader_line(reader *r, const char *prompt, int *intr)
{
    *intr = 0;
    if (!r->tty) {
        ssize_t n = getline(&r->buf, &r->cap, stdin);
        if (n < 0)
            return NULL;
        if (n > 0 && r->buf[n - 1] == '\n')
            r->buf[--n] = 0;
        return r->buf;
    }
    r->prompt = prompt;
    int count;
    g_sigint = 0;
    const char *line = el_gets(r->el, &count);
    if (g_sigint || (!line && count < 0 && errno == EINTR)) {
        g_sigint = 0;
        *intr = 1;
        el_reset(r->el);
        fputc('\n', stdout);
        return "";
    }
    if (!line || count <= 0)
        return NULL;
    free(r->buf);
    r->buf = strdup(line);
    if (!r->buf)
        return NULL;
    size_t n = strlen(r->buf);
    if (n > 0 && r->buf[n - 1] == '\n')
        r->buf[n - 1] = 0;
    return r->buf;
}

static void reader_remember(reader *r, const char *line)
{
    if (!r->tty || !*line)
        return;
    HistEvent ev;
    history(r->hist, &ev, H_ENTER, line);
    if (r->histfile)
        history(r->hist, &ev, H_SAVE, r->histfile); /* an unwritable HOME is no error */
}

static void reader_close(reader *r)
{
    if (r->el)
        el_end(r->el);
    if (r->hist)
        history_end(r->hist);
    free(r->histfile);
    free(r->buf);
}

/* ----------------------------------------------------------- the loop */

static int incomplete(lua_State *L, int status)
{
    size_t len;
    const char *msg = lua_tolstring(L, -1, &len);
    return status == LUA_ERRSYNTAX && len >= 5 && strcmp(msg + len - 5, "<eof>") == 0;
}

/* Compile a line (and the lines after it, while the chunk is
 * incomplete): as an expression first, so that it prints, then as
 * statements. Leaves the function on the stack and returns 1; 0 at the
 * end of input; -1 for a syntax error (printed) or a Ctrl-C. */
static int read_chunk(lua_State *L, reader *r)
{
    int intr;
    const char *line = reader_line(r, "> ", &intr);
    if (!line)
        return 0;
    if (intr)
        return -1;
    if (line[0] == '=') /* lua 5.1's `=expr` */
        line++;
    lua_pushfstring(L, "return %s;", line);
    size_t len;
    const char *code = lua_tolstring(L, -1, &len);
    if (luaL_loadbuffer(L, code, len, "=stdin") == LUA_OK) {
        lua_remove(L, -2);
        reader_remember(r, line == r->buf + 1 ? r->buf : line);
        return 1;
    }
    lua_pop(L, 2);
    lua_pushstring(L, line);
    reader_remember(r, line);
    for (;;) {
        code = lua_tolstring(L, -1, &len);
        int st = luaL_loadbuffer(L, code, len, "=stdin");
        if (st == LUA_OK) {
            lua_remove(L, -2);
            return 1;
        }
        if (!incomplete(L, st)) {
            fprintf(stderr, "%s\n", lua_tostring(L, -1));
            lua_pop(L, 2);
            return -1;
        }
        lua_pop(L, 1);
        line = reader_line(r, ">> ", &intr);
        if (!line || intr) {
            lua_pop(L, 1);
            return line ? -1 : 0;
        }
        reader_remember(r, line);
        lua_pushliteral(L, "\n");
        lua_pushstring(L, line);
        lua_concat(L, 3);
    }
}

static void repl_loop(lua_State *L)
{
    reader r;
    reader_open(&r, L);
    if (r.tty) {
        printf("sprout %s (Lua %s.%s): `sprout` is loaded; help() lists it; Ctrl-D quits\n",
               SPROUT_VERSION, LUA_VERSION_MAJOR, LUA_VERSION_MINOR);
        fflush(stdout);
    }
    for (;;) {
        int st = read_chunk(L, &r);
        if (st == 0)
            break;
        if (st < 0)
            continue;
        int base = lua_gettop(L);
        if (docall(L, 0, LUA_MULTRET) == 0 && lua_gettop(L) >= base) {
            int n = lua_gettop(L) - base + 1;
            push_repl_fn(L, "show");
            lua_insert(L, base);
            docall(L, n, 0);
        }
        lua_settop(L, base - 1);
        fflush(stdout);
    }
    if (r.tty)
        fputc('\n', stdout);
    reader_close(&r);
}

/* ------------------------------------------------------------ options */

static int dostring(lua_State *L, const char *s, const char *name)
{
    if (luaL_loadbuffer(L, s, strlen(s), name) != LUA_OK) {
        fprintf(stderr, "%s\n", lua_tostring(L, -1));
        lua_pop(L, 1);
        return 1;
    }
    return docall(L, 0, 0);
}

/* LUA_INIT_5_4 or LUA_INIT: @FILE runs a file, anything else is code */
static int handle_init(lua_State *L)
{
    const char *name = "=LUA_INIT_5_4", *init = getenv("LUA_INIT_5_4");
    if (!init) {
        name = "=LUA_INIT";
        init = getenv("LUA_INIT");
    }
    if (!init)
        return 0;
    if (init[0] == '@') {
        if (luaL_loadfile(L, init + 1) != LUA_OK) {
            fprintf(stderr, "%s\n", lua_tostring(L, -1));
            lua_pop(L, 1);
            return 1;
        }
        return docall(L, 0, 0);
    }
    return dostring(L, init, name);
}

static void repl_usage(void)
{
    fprintf(stderr, "usage: sprout repl [-e STAT] [-l MOD] [-i] [MODEL.lua]\n"
                    "  -e STAT  run STAT    -l MOD  require MOD into global MOD    -i  interactive after -e\n"
                    "  MODEL.lua            load the model (trusted): its mesh is `m`; step(n), run_to(t)\n");
}

/* The entry: L has `sprout` loaded; argv are the arguments after `repl`.
 * Returns the exit status. */
int sprout_cli_repl(lua_State *L, int argc, char **argv)
{
    g_L = L;
    catch_sigint();
    if (luaL_loadbuffer(L, sprout_repl_lua, strlen(sprout_repl_lua), "=sprout/repl.lua") != LUA_OK) {
        fprintf(stderr, "sprout: %s\n", lua_tostring(L, -1));
        return 1;
    }
    lua_pushstring(L, sprout_api_md);
    if (docall(L, 1, 1))
        return 1;
    lua_setfield(L, LUA_REGISTRYINDEX, "sprout.repl");

    int interactive = 0, ran_e = 0;
    const char *model = NULL;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "-i")) {
            interactive = 1;
        } else if ((!strcmp(a, "-e") || !strcmp(a, "-l")) && i + 1 < argc) {
            i++;
        } else if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            repl_usage();
            return 0;
        } else if (a[0] == '-') {
            fprintf(stderr, "sprout repl: unknown or incomplete option '%s'\n", a);
            repl_usage();
            return 2;
        } else if (!model) {
            model = a;
        } else {
            fprintf(stderr, "sprout repl: more than one model given ('%s', '%s')\n", model, a);
            return 2;
        }
    }
    if (handle_init(L))
        return 1;
    /* in order, as lua5.4 does */
    for (int i = 0; i < argc; i++) {
        if (!strcmp(argv[i], "-e")) {
            ran_e = 1;
            if (dostring(L, argv[++i], "=(command line)"))
                return 1;
        } else if (!strcmp(argv[i], "-l")) {
            const char *mod = argv[++i];
            lua_getglobal(L, "require");
            lua_pushstring(L, mod);
            if (docall(L, 1, 1))
                return 1;
            lua_setglobal(L, mod);
        }
    }
    if (model) {
        push_repl_fn(L, "load_model");
        lua_pushstring(L, model);
        if (docall(L, 1, 0) && !isatty(STDIN_FILENO))
            return 1;
    }
    /* -e alone runs and ends, as in lua5.4; a model or -i gives the prompt */
    if (ran_e && !interactive && !model)
        return 0;
    repl_loop(L);
    return 0;
}

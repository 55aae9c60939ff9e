/*
 * options.c: every option the engine reads, with its default and help text,
 * in one table (PETSc's discipline: one visible place for defaults).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"
#include "solver_petsc.h"

typedef struct opt_def {
    const char *name;
    const char *def;      /* default, as text */
    const char *choices;  /* "a|b" for enum options, NULL for numbers */
    double lo, hi;        /* valid range for numbers (inclusive unless LO_/HI_OPEN) */
    int flags;            /* LO_OPEN, HI_OPEN, INT */
    const char *help;
} opt_def;

/* flags: the bound itself is refused; the value must be a whole number.
 * Every number must also be finite: a value that can only fail later (an
 * infinite dt, a zero step, a tolerance no solve reaches) is refused when
 * it is set, with its valid range. */
enum { HI_OPEN = 1, LO_OPEN = 2, INT = 4 };

/* Indexed by SP_OPT_*; the order must match internal.h. */
static const opt_def OPTS[SP_OPT_COUNT] = {
    [SP_OPT_DT] = {"dt", "0.05", NULL, 0, INFINITY, LO_OPEN,
                   "time step (the paper keeps growth per step <= 10%)"},
    [SP_OPT_STOP] = {"stop", "1", NULL, 0, INFINITY, 0,
                     "stop time of a run (used when `steps` is 0)"},
    [SP_OPT_STEPS] = {"steps", "0", NULL, 0, 2147483647, INT,
                      "number of steps of a run; 0 = run until `stop`"},
    [SP_OPT_OUTPUT_EVERY] = {"output_every", "1", NULL, 1, 2147483647, INT,
                             "write an output stage every this many steps"},
    [SP_OPT_POISSON] = {"poisson", "0.3", NULL, -1, 0.5, LO_OPEN | HI_OPEN,
                        "Poisson's ratio nu, -1 < nu < 0.5"},
    [SP_OPT_YOUNG] = {"young", "1", NULL, 1e-100, 1e100, 0,
                      "Young's modulus E (default for every element)"},
    [SP_OPT_GROWTH_MODE] = {"growth_mode", "exponential", "exponential|linear", 0, 0, 0,
                            "target strain from G dt: exp(G dt) - I, or G dt (GFtbox)"},
    [SP_OPT_RETENTION] = {"retention", "0", NULL, 0, 1, 0,
                          "fraction S of residual strain retained per unit time (0: discard)"},
    [SP_OPT_MIN_GRADIENT] = {"min_gradient", "1e-9", NULL, 0, INFINITY, 0,
                             "polariser gradients below this x range/element size count as absent"},
    [SP_OPT_MAX_STEP_GROWTH] = {"max_step_growth", "0.5", NULL, 0, INFINITY, LO_OPEN,
                                "refuse a step whose specified strain exceeds this in any direction"},
    [SP_OPT_REFINE] = {"refine", "0", NULL, 0, 1, INT,
                       "1: split long edges after every step (tetrahedra only)"},
    [SP_OPT_REFINE_LENGTH] = {"refine_length", "0", NULL, 0, INFINITY, 0,
                              "split edges longer than this (current units); 0 = 2 x the "
                              "initial mesh's longest edge"},
    [SP_OPT_REFINE_MAX_ELEMENTS] = {"refine_max_elements", "2000000", NULL, 1, 2147483647, INT,
                                    "refinement stops splitting at this many elements"},
    [SP_OPT_ELIDE] = {"elide", "0", NULL, 0, 1, INT,
                      "1: collapse short edges of thin elements after every step"},
    [SP_OPT_ELIDE_RATIO] = {"elide_ratio", "10", NULL, 1, INFINITY, 0,
                            "an element is thin when its largest face is this many times its "
                            "smallest"},
    [SP_OPT_SOLVER] = {"solver", "stale", "stale|direct|petsc", 0, 0, 0,
                       "stale: CG preconditioned by the last Cholesky factor, refactored when "
                       "slow; direct: factorize every step; petsc: CG + GAMG on PETSc across "
                       "MPI ranks (a build with -DSPROUT_PETSC=ON)"},
    [SP_OPT_REFACTOR_ITERATIONS] = {"refactor_iterations", "12", NULL, 1, 1000, INT,
                                    "with solver=stale, refactor after a solve needing more CG "
                                    "iterations than this"},
    [SP_OPT_RETRY_HALVINGS] = {"retry_halvings", "0", NULL, 0, 20, INT,
                               "a step refused as too large, inverting or not solving is "
                               "retried as two half steps, up to this many halvings (0: refuse)"},
    [SP_OPT_OUTPUT_FORMAT] = {"output_format", "binary", "binary|ascii", 0, 0, 0,
                              ".vtu data arrays: binary (base64, exact, fast) or ascii (%.17g)"},
    [SP_OPT_PRECONDITIONER] = {"preconditioner", "auto", "auto|cholesky|amg", 0, 0, 0,
                               "CG preconditioner: a Cholesky factor (CHOLMOD), smoothed-"
                               "aggregation AMG, or auto: AMG from amg_vertices vertices on"},
    [SP_OPT_AMG_VERTICES] = {"amg_vertices", "2000", NULL, 0, 2147483647, INT,
                             "with preconditioner=auto, meshes with at least this many vertices "
                             "use AMG"},
    [SP_OPT_AMG_REFRESH_ITERATIONS] = {"amg_refresh_iterations", "40", NULL, 1, 10000, INT,
                                       "with solver=stale and AMG, rebuild the hierarchy after a "
                                       "solve needing more CG iterations than this"},
    [SP_OPT_TOLERANCE] = {"tolerance", "1e-8", NULL, 1e-13, 1e-2, 0,
                          "relative residual |b - A x| / |b| the elastic and diffusion solves "
                          "reach (below 1e-13 round-off stalls them)"},
    [SP_OPT_THREADS] = {"threads", "0", NULL, 0, 4096, INT,
                        "threads of the parallel loops: 0 adapts to the load (OpenMP's count "
                        "on an idle machine, one while other processes compete for the cores); "
                        "n > 0: min(n, OpenMP's count)"},
    [SP_OPT_ELEMENT_OUTPUTS] = {"element_outputs", "all", "all|none", 0, 0, 0,
                                "per-element outputs a step keeps (growth tensors, residual "
                                "strain rate, vorticity, polarity): all, or none (their 108 "
                                "bytes per element saved; displacement rate and residual "
                                "strain are always kept)"},
    [SP_OPT_MATRIX_STORAGE] = {"matrix_storage", "full", "full|symmetric", 0, 0, 0,
                               "the elastic matrix's values: full (every block), or symmetric "
                               "(the blocks on and above the diagonal: about 430 bytes per "
                               "vertex less, the same results, its products ~2.5x slower; "
                               "solver=petsc keeps full)"},
};

int sp_use_amg(const sprout_ctx *ctx, const sprout_mesh *m)
{
    int pc = (int)SP_OPT(ctx, SP_OPT_PRECONDITIONER);
    if (pc == SP_PC_AUTO)
        return m->nv >= SP_OPT(ctx, SP_OPT_AMG_VERTICES);
    return pc == SP_PC_AMG;
}

static int find(const char *name)
{
    for (int i = 0; i < SP_OPT_COUNT; i++)
        if (strcmp(OPTS[i].name, name) == 0)
            return i;
    return -1;
}

static int parse_choice(const opt_def *d, const char *value)
{
    const char *p = d->choices;
    for (int k = 0; p && *p; k++) {
        const char *bar = strchr(p, '|');
        size_t n = bar ? (size_t)(bar - p) : strlen(p);
        if (strlen(value) == n && strncmp(p, value, n) == 0)
            return k;
        p = bar ? bar + 1 : NULL;
    }
    return -1;
}

static int set_checked(sprout_ctx *ctx, int i, double v)
{
    const opt_def *d = &OPTS[i];
    if (!isfinite(v) || v < d->lo || v > d->hi || ((d->flags & HI_OPEN) && v >= d->hi) ||
        ((d->flags & LO_OPEN) && v <= d->lo) || ((d->flags & INT) && v != floor(v))) {
        char lo[32], hi[32];
        snprintf(lo, sizeof lo, "%.10g", d->lo);
        snprintf(hi, sizeof hi, "%.10g", d->hi);
        return sp_error(ctx, SPROUT_EINVAL, "option %s = %g refused: %s must be a finite %s in %s%s, %s%s",
                        d->name, v, i == SP_OPT_POISSON ? "Poisson's ratio" : "the value",
                        (d->flags & INT) ? "whole number" : "number",
                        (d->flags & LO_OPEN) ? "(" : "[", lo,
                        isinf(d->hi) ? "inf" : hi, (d->flags & HI_OPEN) || isinf(d->hi) ? ")" : "]");
    }
    ctx->opt.v[i] = v;
    return SPROUT_OK;
}

static int set_text(sprout_ctx *ctx, sp_options *o, int i, const char *value)
{
    const opt_def *d = &OPTS[i];
    if (d->choices) {
        int k = parse_choice(d, value);
        if (k < 0)
            return sp_error(ctx, SPROUT_EINVAL, "option %s: '%s' is not one of %s", d->name,
                            value, d->choices);
        /* [PETSc backend] refused where it was not built */
        if (i == SP_OPT_SOLVER && k == SP_SOLVER_PETSC && sp_petsc_require(ctx))
            return ctx->errcode;
        o->v[i] = k;
        return SPROUT_OK;
    }
    char *end;
    double v = strtod(value, &end);
    if (end == value || *end)
        return sp_error(ctx, SPROUT_EINVAL, "option %s: '%s' is not a number", d->name, value);
    return set_checked(ctx, i, v);
}

void sp_options_defaults(sp_options *o)
{
    for (int i = 0; i < SP_OPT_COUNT; i++) {
        const opt_def *d = &OPTS[i];
        o->v[i] = d->choices ? parse_choice(d, d->def) : strtod(d->def, NULL);
    }
}

int sprout_option_set(sprout_ctx *ctx, const char *name, const char *value)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, name);
    SP_CHECK_PTR(ctx, value);
    int i = find(name);
    /* [PETSc backend] the one text option: PETSc's own (solver_petsc.c) */
    if (i < 0 && strcmp(name, "petsc_options") == 0)
        return sp_petsc_set_options(ctx, value);
    if (i < 0)
        return sp_error(ctx, SPROUT_EINVAL, "unknown option '%s'", name);
    return set_text(ctx, &ctx->opt, i, value);
}

int sprout_option_set_number(sprout_ctx *ctx, const char *name, double value)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, name);
    int i = find(name);
    if (i < 0)
        return sp_error(ctx, SPROUT_EINVAL, "unknown option '%s'", name);
    if (OPTS[i].choices)
        return sp_error(ctx, SPROUT_EINVAL, "option %s takes one of %s, not a number", name,
                        OPTS[i].choices);
    return set_checked(ctx, i, value);
}

double sprout_option_number(const sprout_ctx *ctx, const char *name)
{
    if (!ctx || !name)
        return NAN;
    int i = find(name);
    return i < 0 ? NAN : ctx->opt.v[i];
}

int sprout_option_get(const sprout_ctx *ctx, const char *name, char *buf, size_t len)
{
    /* const context: the code alone, no message */
    if (!ctx || !name || !buf || len == 0)
        return SPROUT_EMISUSE;
    int i = find(name);
    if (i < 0)
        return SPROUT_EINVAL;
    const opt_def *d = &OPTS[i];
    if (d->choices) {
        const char *p = d->choices;
        for (int k = 0; k < (int)ctx->opt.v[i]; k++)
            p = strchr(p, '|') + 1;
        const char *bar = strchr(p, '|');
        int n = bar ? (int)(bar - p) : (int)strlen(p);
        snprintf(buf, len, "%.*s", n, p);
    } else {
        snprintf(buf, len, "%.17g", ctx->opt.v[i]);
    }
    return SPROUT_OK;
}

int sprout_option_info(int i, const char **name, const char **def, const char **help)
{
    if (i < 0) {
        if (name)
            *name = NULL;
        if (def)
            *def = NULL;
        if (help)
            *help = NULL;
        return SPROUT_EMISUSE;
    }
    if (i < 0 || i >= SP_OPT_COUNT)
        return 0;
    if (name)
        *name = OPTS[i].name;
    if (def)
        *def = OPTS[i].def;
    if (help)
        *help = OPTS[i].help;
    return 1;
}

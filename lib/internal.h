/*
 * internal.h: the private layout of the context and the mesh, shared by the
 * modules in lib/. Not installed, not API.
 */
#ifndef SPROUT_INTERNAL_H
#define SPROUT_INTERNAL_H

#include <limits.h>
#include <signal.h>
#include <stdatomic.h>
#include <stddef.h>

#include "parallel.h"
#include "sprout.h"

/* a small kernel inlined into its caller, so that block sizes passed as
 * constants stay compile-time (the loops unroll) */
#if defined(__GNUC__)
#define SP_INLINE static inline __attribute__((always_inline))
#else
#define SP_INLINE static inline
#endif

#define SP_MAX_FIELD_NAME 64
#define SP_NOPTIONS_MAX 64

/* Indices of the five role fields, always present in this order. */
enum { SP_F_KPAR = 0, SP_F_KPAR2 = 1, SP_F_KPER = 2, SP_F_POL = 3, SP_F_POL2 = 4,
       SP_F_NROLES = 5 };

typedef struct sp_field {
    char name[SP_MAX_FIELD_NAME];
    double *v;        /* nv values */
    int was_set;
    /* dynamics (formulation step 2); all zero/NULL = fixed in the tissue */
    double D;         /* diffusion coefficient, length^2/time */
    double decay;     /* decay rate a, 1/time */
    double *prod;     /* nv production rates, NULL = none */
    unsigned char *clamp; /* nv flags: clamped vertices keep their value; NULL = none */
} sp_field;

/* A named set of vertex indices, or (in esets) of element indices. */
typedef struct sp_set {
    char *name;
    int n;
    int *verts;       /* n indices: vertices, or sorted elements for an element set */
} sp_set;

/* The per-element outputs a step keeps (enum sprout_output up to
 * SPROUT_OUT_POLARITY2) */
#define SP_NOUT_EL 6
/* doubles per quadrature point of the residual strain (xx yy zz xy yz xz) */
#define SP_RESID_N 6

struct sprout_mesh {
    unsigned long serial;     /* unique per mesh object, for solver caches */
    int type;                 /* SPROUT_T4 or SPROUT_P6 */
    int nv, ne;
    double *x;                /* 3*nv current positions */
    double *x0;               /* 3*nv initial positions */
    int *conn;                /* type*ne */

    /* topology, rebuilt by sp_mesh_build_topology() */
    int topo_version;         /* bumps whenever connectivity changes */
    int nsurf;                /* surface triangles */
    int *surf;                /* 3*nsurf, outward oriented */
    unsigned char *on_surface; /* nv flags */

    /* fields */
    int nfields, capfields;
    sp_field *fields;

    /* named vertex sets */
    int nsets;
    sp_set *sets;

    /* named element sets (verts holds sorted element indices); carried by
     * refinement and elision (lib/rebuild.c) */
    int nesets;
    sp_set *esets;

    /* constraints */
    unsigned char *fixed;     /* nv masks, NULL if none fixed */
    int nfixed;               /* number of fixed dofs */

    /* per-element state */
    double *young;            /* ne, NULL = option value everywhere */
    double *resid;            /* residual strain R (rotated to current), symmetric: SP_RESID_N
                                 per quadrature point (sp_sym6_pack) */
    double *resid_full;       /* sprout_mesh_output's copy, 9 per point (sp_out_forget) */

    /* per-element outputs of the last step, indexed by enum sprout_output
     * (specified growth to polarity2), as kept: single precision, the
     * three tensors (symmetric) by 6 numbers each (sp_out_width); NULL
     * before any step */
    float *out[SP_NOUT_EL];
    /* sprout_mesh_output's double copies of out[k], 9 or 3 numbers per
     * element, made when asked for and dropped (sp_out_forget) whenever
     * out[] changes */
    double *out_full[SP_NOUT_EL];
    /* output k is all zeros and not stored (out[k] NULL): the polarities
     * after a step without that polariser */
    unsigned char out_zero[SP_NOUT_EL];
    double *out_u;            /* 3*nv displacement rate */

    double initial_max_edge;  /* longest edge when created (refinement default) */

    double t;
    int step;
    int warned_unpolarised; /* the isotropic substitution has been logged for this mesh */
    int outputs_dropped;    /* the last step kept no per-element outputs (element_outputs =
                               none): writers leave them out rather than write zeros */
};

typedef struct sp_options {
    double v[SP_NOPTIONS_MAX];
} sp_options;

struct sp_solver;

struct sprout_ctx {
    char errmsg[1024];
    int errcode;
    sprout_log_fn log;
    void *log_ud;
    volatile sig_atomic_t interrupted;
    /* a step or run in progress on this context, and the thread running it
     * (sp_ctx_enter): a second one is refused, not raced */
    atomic_int busy;
    atomic_uintptr_t owner;   /* the running thread's marker (context.c), 0 when none */
    sp_options opt;
    struct sp_solver *solver;   /* elastic solver cache */
    sp_teamctl team;            /* the team size of its steps (parallel.h) */
    sprout_step_stats stats;
};

/* errors: set message and return code (also used for SPROUT_ENOMEM). */
int sp_error(sprout_ctx *ctx, int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
void sp_log(sprout_ctx *ctx, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
double sp_now(void); /* monotonic seconds */

/* Misuse checks at the top of the public entry points (SPROUT_EMISUSE,
 * sprout.h): a NULL context returns the code alone (there is nowhere to put
 * a message); anything else leaves a message naming the function (__func__)
 * and the argument. The _RET forms are for functions that return a pointer
 * or a value rather than a status. Accessors without a context return
 * their neutral value with a plain if. */
#define SP_CHECK_CTX_RET(ctx, ret)                                           \
    do {                                                                     \
        if (!(ctx))                                                          \
            return ret;                                                      \
    } while (0)
#define SP_CHECK_CTX(ctx) SP_CHECK_CTX_RET(ctx, SPROUT_EMISUSE)
/* cond must hold, else the message fmt (after "function: ") */
#define SP_CHECK_RET(ctx, cond, ret, ...)                                    \
    do {                                                                     \
        if (!(cond)) {                                                       \
            sp_misuse((ctx), __func__, __VA_ARGS__);                         \
            return ret;                                                      \
        }                                                                    \
    } while (0)
#define SP_CHECK(ctx, cond, ...) SP_CHECK_RET(ctx, cond, SPROUT_EMISUSE, __VA_ARGS__)
/* pointer argument p must not be NULL */
#define SP_CHECK_PTR_RET(ctx, p, ret) SP_CHECK_RET(ctx, (p) != NULL, ret, "%s is NULL", #p)
#define SP_CHECK_PTR(ctx, p) SP_CHECK_PTR_RET(ctx, p, SPROUT_EMISUSE)
/* index i of a `what` must be in [0, n) */
#define SP_CHECK_INDEX_RET(ctx, i, n, what, ret)                             \
    SP_CHECK_RET(ctx, (i) >= 0 && (i) < (n), ret, "%s %d out of range [0, %d)", what, (i), (n))
#define SP_CHECK_INDEX(ctx, i, n, what) SP_CHECK_INDEX_RET(ctx, i, n, what, SPROUT_EMISUSE)
/* Enter a step or run on ctx: SPROUT_OK, or SPROUT_EMISUSE when one is in
 * progress already (its own interaction function calling back: with a
 * message; another thread: the code alone, so as not to write the message
 * the running thread owns). sp_ctx_leave ends it. */
int sp_ctx_enter(sprout_ctx *ctx, const char *fn);
/* sprout_step's body, for a run that has entered the context already */
int sp_step(sprout_ctx *ctx, sprout_mesh *m, sprout_interaction_fn fn, void *ud);
void sp_ctx_leave(sprout_ctx *ctx);
/* records "fn: message" with SPROUT_EMISUSE; returns SPROUT_EMISUSE */
int sp_misuse(sprout_ctx *ctx, const char *fn, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* options (lib/options.c). Indices of the options the core reads. */
enum {
    SP_OPT_DT, SP_OPT_STOP, SP_OPT_STEPS, SP_OPT_OUTPUT_EVERY, SP_OPT_POISSON,
    SP_OPT_YOUNG, SP_OPT_GROWTH_MODE, SP_OPT_RETENTION, SP_OPT_MIN_GRADIENT,
    SP_OPT_MAX_STEP_GROWTH, SP_OPT_REFINE, SP_OPT_REFINE_LENGTH, SP_OPT_REFINE_MAX_ELEMENTS,
    SP_OPT_ELIDE, SP_OPT_ELIDE_RATIO, SP_OPT_SOLVER, SP_OPT_REFACTOR_ITERATIONS,
    SP_OPT_RETRY_HALVINGS, SP_OPT_OUTPUT_FORMAT, SP_OPT_PRECONDITIONER, SP_OPT_AMG_VERTICES,
    SP_OPT_AMG_REFRESH_ITERATIONS, SP_OPT_TOLERANCE, SP_OPT_THREADS, SP_OPT_ELEMENT_OUTPUTS,
    SP_OPT_MATRIX_STORAGE, SP_OPT_COUNT
};
enum { SP_OUTPUTS_ALL = 0, SP_OUTPUTS_NONE = 1 };
enum { SP_MATRIX_FULL = 0, SP_MATRIX_SYMMETRIC = 1 };
enum { SP_GROWTH_EXPONENTIAL = 0, SP_GROWTH_LINEAR = 1 };
enum { SP_SOLVER_STALE = 0, SP_SOLVER_DIRECT = 1, SP_SOLVER_PETSC = 2 /* solver_petsc.c */ };
enum { SP_PC_AUTO = 0, SP_PC_CHOLESKY = 1, SP_PC_AMG = 2 };
/* Precondition the solves of mesh m by AMG (option preconditioner; auto:
 * from amg_vertices vertices on). */
int sp_use_amg(const sprout_ctx *ctx, const sprout_mesh *m);
void sp_options_defaults(sp_options *o);
#define SP_OPT(ctx, k) ((ctx)->opt.v[(k)])

/* mesh (lib/mesh.c) */
/* Per-element output k (< SP_NOUT_EL) as kept and as read: numbers per
 * element stored (6 for a tensor: xx yy zz xy yz xz; 3 for a vector) and
 * given out (9, row-major, or 3) */
int sp_out_width(int k);
const char *sp_out_name(int k); /* its name in files and scripts */
int sp_out_nc(int k);
/* element values v (sp_out_nc(k) doubles) into the kept form (a tensor's
 * off-diagonal pairs averaged), and back */
void sp_out_pack(int k, const double *v, float *dst);
void sp_out_unpack(int k, const float *src, double *v);
/* drop sprout_mesh_output's copies: out[] changed */
void sp_out_forget(sprout_mesh *m);
/* free the element outputs (out[], their copies, out_zero) */
void sp_out_drop(sprout_mesh *m);
/* Take ownership of x (3*nv) and conn (type*ne); validates them
 * (sp_mesh_validate), builds topology and the role fields. On failure
 * frees them. */
int sp_mesh_create(sprout_ctx *ctx, int type, int nv, double *x, int ne, int *conn,
                   sprout_mesh **out);
int sp_mesh_build_topology(sprout_ctx *ctx, sprout_mesh *m);
/* The largest meshes: every index of a per-quadrature-point strain array
 * (9 nq e + k) and of a dof vector (3 v + k) fits in an int, so the loops
 * and index expressions over elements and vertices may stay int. T4:
 * 238,609,294 elements, P6 (6 points): 39,768,215; 715,827,882 vertices.
 * sp_mesh_validate refuses more; generators and refinement check their
 * counts against these before allocating. */
long long sp_mesh_max_elements(int type);
#define SP_MESH_MAX_VERTICES (INT_MAX / 3)
/* Largest |coordinate| a mesh may have: products of three coordinate
 * differences (volumes) and sums of squared edges stay finite. */
#define SP_COORD_MAX 1e100
/* What sp_mesh_validate refused: the elements and the vertex it names
 * (0-based, -1 where none), so a reader can add its own line numbers. */
typedef struct sp_mesh_fault { int elem[2], vert; } sp_mesh_fault;
/* Refuse arrays that cannot be solved: coordinates not finite or beyond
 * SP_COORD_MAX, vertex indices out of range, elements of non-positive
 * volume, a face shared by more than two tetrahedra or by two on the same
 * side of it, unused vertices, a vertex whose tetrahedra are not one
 * face-connected fan (pieces joined at a vertex or an edge), and pieces
 * not connected through faces. O(n) except for sorting each vertex's
 * faces. fault may be NULL. */
int sp_mesh_validate(sprout_ctx *ctx, int type, int nv, const double *x, int ne,
                     const int *conn, sp_mesh_fault *fault);
/* sprout_mesh_extrude's work (lib/meshgen.c), messages prefixed by `who`;
 * on a refusal, fault (may be NULL) names the prism (= triangle) or the
 * vertex (nv + i: the top one above i) at fault. */
int sp_mesh_extrude_at(sprout_ctx *ctx, const char *who, int nv, const double *xyz, int nt,
                       const int *tri, double thickness, sp_mesh_fault *fault, sprout_mesh **out);
int sp_mesh_add_set(sprout_ctx *ctx, sprout_mesh *m, const char *name, int n,
                    const int *verts);
/* Add element set `name` holding elems (n element indices, each in
 * [0, ne); stored sorted and unique). */
int sp_mesh_add_element_set(sprout_ctx *ctx, sprout_mesh *m, const char *name, int n,
                            const int *elems);
double sp_tet_volume(const double *a, const double *b, const double *c, const double *d);
double sp_tet_quality(const double *a, const double *b, const double *c, const double *d);

#endif

/*
 * sprout.h: the public C API of sprout, volumetric growth modelling.
 *
 * This header is the contract. Anything not declared here is not API; the
 * Lua binding (lua/) is built against this header alone.
 *
 * Conventions (after SQLite and libCEED):
 *  - Opaque handles. Create(..., &out) / Destroy(&p), and Destroy NULLs the
 *    pointer; destroying NULL is a no-op.
 *  - Fallible calls return an int status: SPROUT_OK (0) or a negative
 *    SPROUT_E* code, and leave a message on the context, readable with
 *    sprout_errmsg() until the next fallible call on that context.
 *  - The library never aborts, exits, prints or reads the environment.
 *    Logging goes through a host callback (sprout_set_log).
 *  - Vertex and element indices are 0-based in C (the Lua layer is 1-based).
 *  - Misuse (after SQLite's SQLITE_MISUSE) never crashes: a NULL handle,
 *    out-pointer or name where one is required, an index or enum out of
 *    range, a negative count, or a NULL array with a non-zero count makes a
 *    fallible call return SPROUT_EMISUSE with a message naming the function
 *    and the argument ("sprout_mesh_fix: vertex 12 out of range [0, 10)");
 *    with a NULL context there is nowhere to leave a message and only the
 *    code is returned. Accessors without a context return the neutral value
 *    documented at each (0, -1, NULL or NaN) and change nothing; void calls
 *    on a NULL handle do nothing. Destroying NULL, or a NULL handle, is a
 *    no-op. Bad values of valid arguments (a negative radius, an option out
 *    of its range, a malformed file) stay SPROUT_EINVAL, SPROUT_EPARSE etc.
 *  - Threads (tests/test_threads.c): a context and the meshes used with it
 *    belong to one thread at a time; different contexts, each with its own
 *    meshes, may step in different threads at once, and give the bits one
 *    thread gives. A step or run started on a context while one is in
 *    progress on it is refused with SPROUT_EMISUSE: from another thread
 *    with the code alone (the message belongs to the running thread), from
 *    the context's own interaction function with a message. Other calls on
 *    one context from two threads at once are not supported. Callbacks
 *    (the interaction function, the log) run on the thread that called
 *    sprout_step or sprout_run and may use the rest of the API on that
 *    context and mesh (a rule that changes the mesh's size is refused when
 *    it returns). sprout_interrupt may be called from any thread or a
 *    signal handler.
 *
 * The mathematics of one growth step is docs/formulation-notes.md's.
 */
#ifndef SPROUT_H
#define SPROUT_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SPROUT_VERSION "0.1.0"
/* major * 10000 + minor * 100 + patch */
#define SPROUT_VERSION_NUMBER 100

/* Status codes. */
enum {
    SPROUT_OK = 0,
    SPROUT_ENOMEM = -1,     /* allocation failed */
    SPROUT_EINVAL = -2,     /* bad argument or option value */
    SPROUT_EIO = -3,        /* file could not be opened, read or written */
    SPROUT_EPARSE = -4,     /* malformed input file */
    SPROUT_EMESH = -5,      /* invalid mesh (e.g. non-positive volume) */
    SPROUT_ESOLVE = -6,     /* linear solve failed or did not converge */
    SPROUT_EINVERT = -7,    /* a step would invert an element */
    SPROUT_ECALLBACK = -8,  /* the host's interaction callback failed */
    SPROUT_EINTERRUPT = -9, /* interrupted by sprout_interrupt() */
    SPROUT_ENAN = -10,      /* a non-finite value where a number is needed */
    SPROUT_ESTEP = -11,     /* a step's specified growth exceeds max_step_growth */
    SPROUT_EMISUSE = -12    /* the API was called wrongly: NULL handle, index out of range */
};

typedef struct sprout_ctx sprout_ctx;
typedef struct sprout_mesh sprout_mesh;

/* ---------------------------------------------------------------- context */

/* out NULL: SPROUT_EMISUSE. */
int sprout_ctx_create(sprout_ctx **out);
void sprout_ctx_destroy(sprout_ctx **ctx);

/* The most threads the engine's parallel loops use: OpenMP's count
 * (OMP_NUM_THREADS, by default one per core), 1 in a build without OpenMP.
 * Results do not depend on the count: every sum is taken in the same order
 * for any number of threads.
 *
 * Within that count, option `threads` (default 0) adapts each step to the
 * machine's load: a context times its solver's iterations and, while other
 * processes compete for the cores, steps on one thread (sprout_step_stats
 * .threads says which). Every parallel region names its team size, so the
 * library never changes the host's OpenMP settings.
 *
 * Global state: while CHOLMOD factors or solves, and while the AMG
 * factors its coarsest level, the process's OpenBLAS (if CHOLMOD's BLAS is
 * OpenBLAS) is set to one thread, since its results change in the last
 * bits with its thread count; the host's setting is restored when the last
 * such call in the process returns. A host's own OpenBLAS calls made
 * meanwhile from other threads run on one thread. */
int sprout_threads(void);

/* The library's version at run time (SPROUT_VERSION of the build), and as
 * a number (SPROUT_VERSION_NUMBER), for hosts that check what they loaded. */
const char *sprout_version(void);
int sprout_version_number(void);

/* MPI, for a build with PETSc (-DSPROUT_PETSC=ON, option solver=petsc;
 * docs/scale.md). sprout_mpi_init initialises PETSc and MPI when the
 * process was started by an MPI launcher (mpirun), so that the rank is
 * known before any output; otherwise the first solve with solver=petsc
 * does it. A host that initialises PETSc itself needs neither. The rank
 * and size of MPI_COMM_WORLD are 0 and 1 without MPI (and in a build
 * without PETSc, where these functions do nothing). sprout_mpi_finalize
 * finalises what sprout initialised; with failed nonzero and more than
 * one rank it aborts all ranks instead (the others may be waiting for
 * this one). Only rank 0 writes a run's files and stage lines.
 * With glibc, sprout_mpi_init also puts back malloc's defaults for mmap
 * and trimming (M_MMAP_MAX 65536, M_TRIM_THRESHOLD 128 KiB), which
 * Debian's PETSc turns off as it loads (its SuperLU_DIST's CombBLAS):
 * without them freed arrays stay resident and a run's peak memory is a
 * third to a half higher. */
int sprout_mpi_init(void);
int sprout_mpi_rank(void);
int sprout_mpi_size(void);
void sprout_mpi_finalize(int failed);

/* The message of the last failed call on this context ("" if none);
 * NULL ctx: "no context". */
const char *sprout_errmsg(const sprout_ctx *ctx);
/* The code of the last failed call (SPROUT_OK if none); NULL ctx:
 * SPROUT_EMISUSE. */
int sprout_errcode(const sprout_ctx *ctx);
/* Lets a host (e.g. the Lua binding) record its own error; returns code.
 * NULL ctx or fmt: SPROUT_EMISUSE, nothing recorded. */
int sprout_set_error(sprout_ctx *ctx, int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Logging: the library calls fn(ud, message) for progress lines (fn NULL:
 * none). NULL ctx: a no-op. */
typedef void (*sprout_log_fn)(void *ud, const char *message);
void sprout_set_log(sprout_ctx *ctx, sprout_log_fn fn, void *ud);

/* Ask a running sprout_run()/sprout_step() loop to stop at the next safe
 * point. Async-signal-safe (it only stores to a sig_atomic_t), callable
 * from another thread. The request stays until a step or run honours it
 * by returning SPROUT_EINTERRUPT, which clears it: the next run or step
 * goes on. NULL ctx: a no-op. */
void sprout_interrupt(sprout_ctx *ctx);

/* ---------------------------------------------------------------- options
 * Every option has a name, a default (set in one visible table in
 * lib/options.c) and help text. Values are numbers or strings (enums).
 * Unknown names and invalid values are errors. */

int sprout_option_set(sprout_ctx *ctx, const char *name, const char *value);
int sprout_option_set_number(sprout_ctx *ctx, const char *name, double value);
/* Numeric value (enum options give their index). Unknown name, NULL ctx or
 * NULL name: NaN. */
double sprout_option_number(const sprout_ctx *ctx, const char *name);
/* Current value as text into buf; returns SPROUT_EINVAL for unknown names.
 * NULL ctx, name or buf, or len 0: SPROUT_EMISUSE. The context is const, so
 * neither error leaves a message. */
int sprout_option_get(const sprout_ctx *ctx, const char *name, char *buf, size_t len);
/* Enumerate options: i from 0; returns 1 and fills the non-NULL pointers,
 * 0 past the end; i < 0: SPROUT_EMISUSE with the pointers set to NULL. */
int sprout_option_info(int i, const char **name, const char **default_value,
                       const char **help);

/* ------------------------------------------------------------------- mesh */

enum { SPROUT_T4 = 4, SPROUT_P6 = 6 };

/* Mesh constructors set *out to NULL on any failure; out NULL, and the
 * NULL arrays of sprout_mesh_box, are SPROUT_EMISUSE. */

/* A cube [-a,a]^3 cut into n^3 cells, each into 6 tetrahedra. */
int sprout_mesh_cube(sprout_ctx *ctx, double semidiameter, int divisions,
                     sprout_mesh **out);
/* A box [-a,a]x[-b,b]x[-c,c] with nx,ny,nz cells. */
int sprout_mesh_box(sprout_ctx *ctx, const double half[3], const int n[3],
                    sprout_mesh **out);
/* A ball of the given radius, with about `resolution` lattice cells across
 * the radius, surface vertices exactly on the sphere. */
int sprout_mesh_sphere(sprout_ctx *ctx, double radius, int resolution,
                       sprout_mesh **out);
/* Sheets one prism (SPROUT_P6) thick. A triangle mesh (nv vertices xyz,
 * nt triangles tri, 0-based) extruded by thickness/2 to either side along
 * each vertex's normal (the area-weighted mean of its triangles' normals
 * (b - a) x (c - a), which point from the bottom layer, vertices 0..nv-1,
 * to the top, nv..2nv-1; prism i stands on triangle i). */
int sprout_mesh_extrude(sprout_ctx *ctx, int nv, const double *xyz, int nt, const int *tri,
                        double thickness, sprout_mesh **out);
/* The rectangle [-lx/2, lx/2] x [-ly/2, ly/2] in the plane z = 0, of nx x ny
 * cells each cut into two triangles (the diagonals alternate), extruded to
 * z in [-thickness/2, thickness/2]. Vertex (i, j) of the bottom layer is
 * i + (nx+1) j, of the top that plus (nx+1)(ny+1). */
int sprout_mesh_sheet(sprout_ctx *ctx, double lx, double ly, double thickness, int nx, int ny,
                      sprout_mesh **out);
/* The disc of the given radius about the z axis, extruded to z in
 * [-thickness/2, thickness/2]: a centre vertex and `resolution` rings, ring
 * k of 6k vertices at radius radius k / resolution (6 resolution^2 prisms;
 * resolution in 1..10000). */
int sprout_mesh_disc(sprout_ctx *ctx, double radius, double thickness, int resolution,
                     sprout_mesh **out);
/* A copy of m's elements with every coordinate of its current positions
 * moved by amplitude * (2U - 1), U uniform in [0, 1) from a splitmix64
 * stream started at seed: the same seed gives the same mesh on every
 * machine. The new mesh is validated (an amplitude that inverts an element
 * is refused, naming it); m's fields, sets and constraints are not copied.
 * m NULL: SPROUT_EMISUSE; amplitude negative or not finite: SPROUT_EINVAL. */
int sprout_mesh_perturb(sprout_ctx *ctx, const sprout_mesh *m, double amplitude,
                        unsigned long long seed, sprout_mesh **out);
/* A mesh from arrays: nv vertices (xyz, 3*nv) and ne elements of `type`
 * (conn, type*ne, 0-based). Every element must have positive volume.
 * A prism (SPROUT_P6) lists its bottom triangle (0, 1, 2), then the top
 * vertex above each (3, 4, 5), with (x1 - x0) x (x2 - x0) pointing
 * towards the top; its Jacobian must be positive at the six nodes and
 * the six quadrature points. A type other than SPROUT_T4/SPROUT_P6, negative nv or ne, or xyz/conn
 * NULL with a non-zero count: SPROUT_EMISUSE; an entry of conn outside
 * [0, nv): SPROUT_EMESH, naming the element. */
int sprout_mesh_from_arrays(sprout_ctx *ctx, int type, int nv, const double *xyz,
                            int ne, const int *conn, sprout_mesh **out);
/* Gmsh .msh, ASCII format 2.2 or 4.1, tetrahedra (element type 4) or prisms
 * (type 6; a file with both is refused); physical groups (of any
 * dimension) become named vertex sets: the vertices of the group's
 * elements. Physical groups of dimension 3 also become named element sets:
 * the group's tetrahedra (0-based element indices, sorted). Tetrahedra
 * listed more than once with the same four nodes (as Gmsh 2.2 writes an
 * element once per physical group it belongs to) are one element. */
int sprout_mesh_read_msh(sprout_ctx *ctx, const char *path, sprout_mesh **out);
/* A Gmsh surface mesh extruded into a prism sheet: the linear triangles
 * (element type 2) of an ASCII 2.2 or 4.1 .msh, as sprout_mesh_extrude
 * extrudes them (bottom vertex i is the i-th node the triangles use, in
 * tag order; prism i stands on the i-th triangle listed). Points and
 * lines only carry physical groups; any other element is refused, naming
 * its line. A physical group becomes a vertex set of the vertices of both
 * layers; one of dimension 2 also an element set of the prisms on its
 * triangles. Thickness not positive and finite: SPROUT_EINVAL. */
int sprout_mesh_read_msh_surface(sprout_ctx *ctx, const char *path, double thickness,
                                 sprout_mesh **out);
void sprout_mesh_destroy(sprout_mesh **mesh);
/* Back to the start: positions to the initial ones, t = 0, step 0,
 * residual strain and outputs cleared (morphogens are the model's and stay).
 * The topology is unchanged, so solver data are kept. NULL m: a no-op. */
void sprout_mesh_reset(sprout_mesh *m);

/* The accessors below take m NULL (and an index out of range) without
 * harm and return the neutral value given with each. */
/* SPROUT_T4 or SPROUT_P6; NULL m: 0. */
int sprout_mesh_type(const sprout_mesh *m);
/* NULL m: 0. */
int sprout_mesh_num_vertices(const sprout_mesh *m);
/* NULL m: 0. */
int sprout_mesh_num_elements(const sprout_mesh *m);
/* Current positions (3*nv), valid until the mesh next changes. NULL m: NULL. */
const double *sprout_mesh_positions(const sprout_mesh *m);
/* Positions when the mesh was created (new vertices from refinement get
 * interpolated initial positions). NULL m: NULL. */
const double *sprout_mesh_initial_positions(const sprout_mesh *m);
/* Element connectivity (type*ne). NULL m: NULL. */
const int *sprout_mesh_elements(const sprout_mesh *m);
/* 1 if vertex i lies on the surface; NULL m or i outside [0, nv): 0. */
int sprout_mesh_vertex_on_surface(const sprout_mesh *m, int i);
/* NULL m: NaN. */
double sprout_mesh_time(const sprout_mesh *m);
/* Steps taken (>= 0); NULL m: -1. */
int sprout_mesh_step_number(const sprout_mesh *m);
/* Volume of element e in the current configuration (for a prism the
 * 6-point integral, or its least Jacobian determinant when that is <= 0);
 * NULL m or e outside [0, ne): NaN. */
double sprout_mesh_element_volume(const sprout_mesh *m, int e);
/* Quality of element e in (0,1], 1 for the regular tetrahedron (mean ratio)
 * and for the right prism on an equilateral triangle (the least scaled
 * Jacobian over its corners); NULL m or e outside [0, ne): NaN. */
double sprout_mesh_element_quality(const sprout_mesh *m, int e);
/* Minimum and maximum dihedral angle over all tetrahedra, in degrees, into
 * the non-NULL pointers; NULL m or a prism mesh: both NaN. */
void sprout_mesh_dihedral_range(const sprout_mesh *m, double *min_deg, double *max_deg);

/* Named vertex sets (from physical groups of an imported mesh). NULL m: 0. */
int sprout_mesh_num_sets(const sprout_mesh *m);
/* NULL m or s outside [0, num_sets): NULL. */
const char *sprout_mesh_set_name(const sprout_mesh *m, int s);
/* Vertices of set `name`: *n and *verts (valid until the mesh changes).
 * Unknown name: SPROUT_EINVAL. */
int sprout_mesh_set_vertices(sprout_ctx *ctx, const sprout_mesh *m, const char *name,
                             int *n, const int **verts);
/* Named element sets (from volume physical groups of an imported mesh),
 * carried through refinement (daughters inherit their parent's sets) and
 * elision (removed elements leave their sets). */
/* NULL m: 0. */
int sprout_mesh_num_element_sets(const sprout_mesh *m);
/* NULL m or s outside [0, num_element_sets): NULL. */
const char *sprout_mesh_element_set_name(const sprout_mesh *m, int s);
/* Elements of set `name`, sorted: *n and *elems (valid until the mesh
 * changes). Unknown name: SPROUT_EINVAL. */
int sprout_mesh_element_set(sprout_ctx *ctx, const sprout_mesh *m, const char *name, int *n,
                            const int **elems);

/* Fix displacement of vertex v along the axes in mask (bit 0 x, 1 y, 2 z).
 * mask 0 frees it. With any fixed axis, the fixed axes replace the automatic
 * removal of rigid motions. v outside [0, nv): SPROUT_EMISUSE; a mask
 * outside 0..7: SPROUT_EINVAL. */
int sprout_mesh_fix(sprout_ctx *ctx, sprout_mesh *m, int v, int mask);

/* Per-element Young's modulus (default: option `young`). e outside [0, ne):
 * SPROUT_EMISUSE. */
int sprout_mesh_set_element_young(sprout_ctx *ctx, sprout_mesh *m, int e, double E);

/* ---------------------------------------------------------------- fields
 * Morphogens: named per-vertex scalars. KPAR, KPAR2, KPER, POL, POL2
 * always exist. Field data are read through sprout_field_read (const) and
 * written through sprout_field_write, which records that the model set the
 * field (formulation step 4: KPAR2 "never set" changes the single-polarity
 * rule). Pointers are valid until the mesh next changes size. A field index
 * f outside [0, field_count) is misuse: SPROUT_EMISUSE from the calls with
 * a context, the neutral value below from the others. */

/* NULL m: 0. */
int sprout_field_count(const sprout_mesh *m);
/* NULL m or bad f: NULL. */
const char *sprout_field_name(const sprout_mesh *m, int f);
/* Index of field `name`, or -1 (also for NULL m or name). */
int sprout_field_find(const sprout_mesh *m, const char *name);
/* Add (or find) a field; its values start at 0. */
int sprout_field_add(sprout_ctx *ctx, sprout_mesh *m, const char *name, int *index);
/* NULL m or bad f: NULL. */
const double *sprout_field_read(const sprout_mesh *m, int f);
/* NULL m or bad f: NULL, nothing recorded as set. */
double *sprout_field_write(sprout_mesh *m, int f);
/* 1 if the field was ever written through sprout_field_write; NULL m or
 * bad f: 0. */
int sprout_field_was_set(const sprout_mesh *m, int f);

/* Dynamics of a morphogen (formulation step 2): diffusion coefficient D >= 0,
 * decay rate a >= 0, per-vertex production p, and per-vertex clamps (a
 * clamped vertex keeps the value the model gave it: +ORG / -ORG organisers).
 * A morphogen with D = a = 0 and no production is fixed in the tissue. */
int sprout_field_set_diffusion(sprout_ctx *ctx, sprout_mesh *m, int f, double D);
int sprout_field_set_decay(sprout_ctx *ctx, sprout_mesh *m, int f, double a);
/* NULL m or bad f: NaN. */
double sprout_field_diffusion(const sprout_mesh *m, int f);
/* NULL m or bad f: NaN. */
double sprout_field_decay(const sprout_mesh *m, int f);
/* Writable production rates (nv), allocated as zeros on first use. NULL on
 * failure (out of memory, or misuse: NULL m or bad f, with the code
 * SPROUT_EMISUSE on ctx; NULL ctx: NULL alone). */
double *sprout_field_production(sprout_ctx *ctx, sprout_mesh *m, int f);
/* v outside [0, nv): SPROUT_EMISUSE. */
int sprout_field_clamp(sprout_ctx *ctx, sprout_mesh *m, int f, int v, int on);
/* Clamp flags (nv), or NULL if no vertex of f was ever clamped (also for
 * NULL m or bad f). */
const unsigned char *sprout_field_clamps(const sprout_mesh *m, int f);

/* ---------------------------------------------------------------- outputs
 * Per-element results of the last step (formulation step 8), as rates. */
enum sprout_output {
    SPROUT_OUT_SPECIFIED_GROWTH,   /* 9 per element, G_e */
    SPROUT_OUT_RESULTANT_GROWTH,   /* 9 per element, sym(grad u)/dt */
    SPROUT_OUT_RESIDUAL_RATE,      /* 9 per element, R_e/dt */
    SPROUT_OUT_VORTICITY,          /* 3 per element */
    SPROUT_OUT_POLARITY,           /* 3 per element, p (0 if absent) */
    SPROUT_OUT_POLARITY2,          /* 3 per element, q (0 if absent) */
    SPROUT_OUT_RESIDUAL_STRAIN,    /* 9 per quadrature point, R (retained state):
                                      9 per T4 element, 54 per P6 */
    SPROUT_OUT_DISPLACEMENT_RATE   /* 3 per VERTEX, u/dt of the last step */
};
/* Pointer to the output array (see sizes above); NULL before any step has
 * succeeded (also inside the first step's interaction function), except
 * the residual strain, the retained state, which is there (zero) from the
 * start; NULL for NULL m or a `which` not in the enum. With option
 * element_outputs = none a step keeps none of the per-element outputs
 * (specified growth to polarity2: NULL after such a step; 108 bytes per
 * element saved); the residual strain and displacement rate stay.
 *
 * Precision: the mesh keeps the per-element outputs from specified growth
 * to polarity2 in single precision (float's 24 bits, a relative 6e-8:
 * finer than the solve's tolerance), the three tensors, which are
 * symmetric, by their 6 distinct numbers (108 bytes per element in all).
 * For these the array returned is a copy in double, 9 or 3 numbers per
 * element, that the first call after a step makes (72 or 24 bytes per
 * element, on top; NULL also when out of memory) and the mesh keeps until
 * the outputs change (the next step, refinement, elision, reset). The
 * residual strain, state that later steps use, is kept in double, by its 6
 * distinct numbers per quadrature point (it is symmetric): its array too is
 * such a copy, 9 per point. A polarity whose polariser did not vary is zero
 * in every element and not stored: its array is such a copy too, of zeros.
 * The displacement rate is the mesh's own array.
 * sprout_mesh_output_element reads one element without a copy. */
const double *sprout_mesh_output(const sprout_mesh *m, enum sprout_output which);
/* The numbers of output `which` for element e into out (9 or 3 as above;
 * the residual strain: 9 per quadrature point). SPROUT_EINVAL if the output
 * is not there (before any step, or element_outputs = none), SPROUT_EMISUSE
 * for NULL m or out, e outside [0, ne) or the per-vertex displacement
 * rate. Sets no context error: it has no context. */
int sprout_mesh_output_element(const sprout_mesh *m, enum sprout_output which, int e,
                               double *out);

/* ------------------------------------------------------------------ step */

/* The interaction function: the model's growth rule, called first in every
 * step (NULL: none, the fields stay as they are). Return 0 to go on;
 * non-zero aborts the step (the host should record a message with
 * sprout_set_error and return its code). */
typedef int (*sprout_interaction_fn)(void *ud, sprout_ctx *ctx, sprout_mesh *m,
                                     double t, double dt, int step);

/* Timings (seconds) and sizes of the last step. */
typedef struct sprout_step_stats {
    double t_interaction, t_diffusion, t_assembly, t_factor, t_solve,
        t_refine, t_total;
    double residual;     /* relative residual |Ku - f| / |f| of the solve */
    double max_residual_strain_rate; /* max |R_e|/dt (Frobenius) */
    int factorized;      /* 1 if the factor was rebuilt this step */
    int iterations;      /* conjugate-gradient iterations of the elastic solve */
    double solver_mib;   /* memory of the elastic system: matrix + preconditioner
                            (CHOLMOD's peak use, or the AMG hierarchy), MiB */
    int symbolic;        /* 1 if the symbolic analysis was redone */
    int vertices, elements;  /* after the step (and any refinement) */
    int elements_before;     /* at the step's start (before any refinement) */
    int edges_split, edges_collapsed; /* refinement, if on */
    int threads;         /* threads the step's parallel loops used (option threads) */
    int elements_assembled; /* elements this process assembled into the elastic system:
                               all of them, except with solver=petsc on more than one
                               MPI rank, where each rank assembles its own share */
} sprout_step_stats;

/* One growth step t -> t + dt (dt from option `dt`). On failure the mesh is
 * left as it was before the step. A step that is refused as too large
 * (SPROUT_ESTEP), would invert an element (SPROUT_EINVERT) or does not
 * solve (SPROUT_ESOLVE) is retried as two half steps when option
 * retry_halvings > 0 (recursively, up to that many halvings). */
int sprout_step(sprout_ctx *ctx, sprout_mesh *m, sprout_interaction_fn fn, void *ud);
/* NULL out: a no-op; NULL ctx: *out all zero. */
/* The struct may gain fields at its end in later versions: the library
 * fills only the first `size` bytes (the caller's sizeof), so a binary
 * built against an older header keeps working. Call it as
 * sprout_last_stats(ctx, &stats). */
void sprout_last_stats_sized(const sprout_ctx *ctx, sprout_step_stats *out, size_t size);
#define sprout_last_stats(ctx, out) sprout_last_stats_sized((ctx), (out), sizeof *(out))

/* Shape summary: volume, surface area, centroid and the principal axes and
 * extents (max minus min of the projection of vertices on each axis) of the
 * volume's inertia tensor, axes sorted by decreasing extent. */
typedef struct sprout_shape {
    double volume, area;
    double centroid[3];
    double axes[3][3];   /* axes[k] is a unit vector */
    double extent[3];    /* extent[0] >= extent[1] >= extent[2] */
} sprout_shape;
/* Sized like sprout_last_stats: call it as sprout_mesh_shape(ctx, m, &shape). */
int sprout_mesh_shape_sized(sprout_ctx *ctx, const sprout_mesh *m, sprout_shape *out, size_t size);
#define sprout_mesh_shape(ctx, m, out) sprout_mesh_shape_sized((ctx), (m), (out), sizeof *(out))

/* ------------------------------------------------------------ refinement
 * formulation step 9. Run by sprout_step after the move when options `refine`
 * / `elide` are 1; callable directly too. They change the mesh size: field
 * pointers and vertex or element sets obtained before are invalid
 * afterwards. */

/* Split edges longer than the threshold (option refine_length, or 2x the
 * initial longest edge), in one pass; *nsplit receives the edges split. */
int sprout_mesh_refine(sprout_ctx *ctx, sprout_mesh *m, int *nsplit);
/* Collapse short edges of thin elements (option elide_ratio); *ncollapsed
 * receives the edges collapsed. */
int sprout_mesh_elide(sprout_ctx *ctx, sprout_mesh *m, int *ncollapsed);

/* -------------------------------------------------------------------- io */

/* Write the mesh with all fields and outputs as VTK XML unstructured grid.
 * Written to a temporary file and renamed, so a reader never sees a
 * half-written file. */
int sprout_write_vtu(sprout_ctx *ctx, const sprout_mesh *m, const char *path);
/* Write the mesh (current positions; named vertex sets as physical groups
 * of points, named element sets as volume physical groups) as Gmsh ASCII
 * 2.2 (tetrahedra as element type 4, prisms as type 6), atomically;
 * sprout_mesh_read_msh reads it back. An element in
 * several element sets is written once per set (each copy carrying one
 * physical tag), which the reader merges back into one element. */
int sprout_write_msh(sprout_ctx *ctx, const sprout_mesh *m, const char *path);
/* Write a ParaView .pvd collection of n (time, file) entries, atomically.
 * n < 0, or times, files or an entry of files NULL with n > 0:
 * SPROUT_EMISUSE. */
int sprout_write_pvd(sprout_ctx *ctx, const char *path, int n, const double *times,
                     const char *const *files);

/* ------------------------------------------------------------------- run */

/* A whole run: steps until option `stop` (time) or `steps` (count) is
 * reached, writing a stage every `output_every` steps (the initial state and
 * the last are always written) into outdir as NAME-000000.vtu and NAME.pvd.
 * The .pvd is rewritten after every stage, so a stopped run leaves a valid
 * series. stats_path, if non-NULL, receives per-step timings as JSON.
 * fn may be NULL (as for sprout_step); outdir and name may not. Every stage
 * has a state file (sprout_run_with, state_every = 1). */
int sprout_run(sprout_ctx *ctx, sprout_mesh *m, sprout_interaction_fn fn, void *ud,
               const char *outdir, const char *name, const char *stats_path);

/* A run as sprout_run, with its state files chosen and optionally resumed
 * (docs/checkpoint.md). Beside a stage's NAME-NNNNNN.vtu, NAME-NNNNNN.state
 * holds everything the later steps depend on: the mesh with every field,
 * set and per-element array, the options in force, the solver state that
 * changes the bits of later answers, and the run's own record (its start,
 * its step count, the .pvd's entries). It is written after the .vtu and
 * before the .pvd, to a temporary file that is fsync'd and renamed.
 *
 * With resume, the run continues from the last state in outdir: m (set up
 * by the model as for a new run) is replaced by the saved mesh, the solver
 * and options by the saved ones, and the series written from there is byte
 * for byte the one an uninterrupted run writes. Refused, with a message,
 * when there is no state, when it is corrupt or truncated, when it was
 * written for another name or (model_path given) another model file, or
 * when an option other than `steps` and `stop` differs from the run's
 * start; with resume = 2 those changes are taken instead (and logged), and
 * the run goes on as one of the changed model. Files of the series after
 * the resumed stage are removed. */
typedef struct sprout_run_opts {
    size_t size;            /* sizeof(sprout_run_opts): set by _init, lets the struct grow */
    const char *outdir;     /* output directory (created) */
    const char *name;       /* series name: NAME-NNNNNN.vtu, NAME.pvd */
    const char *stats_path; /* per-step timings as JSON, or NULL */
    const char *model_path; /* the model's file, hashed into each state, or NULL */
    int state_every;        /* a state with every k-th stage (and the last); 0: none */
    int resume;             /* 1: continue from the last state in outdir;
                               2: even with the model file or options changed */
} sprout_run_opts;
/* Defaults: every field 0 or NULL but size and state_every = 1. NULL: a no-op. */
void sprout_run_opts_init(sprout_run_opts *o);
/* o must come from sprout_run_opts_init (o->size too small or 0:
 * SPROUT_EMISUSE); fields a newer header added past o->size take their
 * defaults. */
int sprout_run_with(sprout_ctx *ctx, sprout_mesh *m, sprout_interaction_fn fn, void *ud,
                    const sprout_run_opts *opts);

/* The same state outside a run: write m with the context's options and
 * solver state to path (atomically); read one back into m (its contents
 * replaced, the context's options and solver state too), after which
 * sprout_step continues exactly as after the write. A file that is not a
 * state, of another version, truncated or corrupt (CRC-32) is refused. */
int sprout_state_write(sprout_ctx *ctx, const sprout_mesh *m, const char *path);
int sprout_state_read(sprout_ctx *ctx, sprout_mesh *m, const char *path);

/* --------------------------------------------------------------- pictures
 * A PNG of the mesh without a visualisation program: the boundary surface
 * (and, with a section, the faces cut by a plane), orthographic, shaded,
 * coloured by a point or cell field through a perceptually uniform map,
 * with a colour bar, its range, the field name and the time. The same mesh
 * and options give the same bytes on every run and for any thread count. */

/* What a view looks from: down an axis from its positive side (x and y
 * with z up, z with y up), the isometric (1,1,1) direction with z up, or
 * view_dir / up of the options. */
enum sprout_view {
    SPROUT_VIEW_ISO = 0, SPROUT_VIEW_X, SPROUT_VIEW_Y, SPROUT_VIEW_Z, SPROUT_VIEW_CUSTOM
};
/* How a field of several components becomes one number: the default is
 * the value of a scalar, the magnitude of a vector and the trace of a
 * tensor (9 components, row-major: xx xy xz yx yy yz zx zy zz). */
enum sprout_reduce {
    SPROUT_REDUCE_DEFAULT = 0, SPROUT_REDUCE_COMPONENT, SPROUT_REDUCE_MAGNITUDE,
    SPROUT_REDUCE_TRACE
};

typedef struct sprout_render_opts {
    size_t size;         /* sizeof(sprout_render_opts): set by _init, lets the struct grow */
    int width, height;   /* pixels, 16..8192 (default 800 x 600) */
    /* Field to colour by (NULL: a plain grey surface): a morphogen or
     * displacement_rate (per vertex, interpolated), or per element (flat):
     * specified_growth, resultant_growth, residual_strain_rate,
     * residual_strain, vorticity, polarity, polarity2, volume, quality. */
    const char *field;
    int reduce;          /* enum sprout_reduce */
    int component;       /* 0-based, with SPROUT_REDUCE_COMPONENT */
    int view;            /* enum sprout_view */
    double view_dir[3];  /* SPROUT_VIEW_CUSTOM: from the mesh towards the eye */
    double up[3];        /* SPROUT_VIEW_CUSTOM: up on the picture (not along view_dir) */
    /* Section: keep the half-space n.(x - origin) <= 0 and show the faces
     * of the elements the plane cuts. */
    int section;
    double section_origin[3], section_normal[3];
    /* Colour range: by default the field's min and max over the mesh. */
    int has_range;
    double range[2];     /* range[0] < range[1] */
    /* Framing: by default the projected mesh fills the picture; with
     * has_bounds, the box [bounds[0],bounds[1]]x[bounds[2],bounds[3]]x
     * [bounds[4],bounds[5]] does (the same for all frames of a movie). */
    int has_bounds;
    double bounds[6];
    const char *title;   /* first label line; NULL: the field's name */
    int labels;          /* 1 (default): colour bar, range, title, time */
} sprout_render_opts;

/* Defaults: 800 x 600, no field, isometric, no section, labels on. */
void sprout_render_opts_init(sprout_render_opts *o);
/* Render into rgb (3 * width * height bytes, rows top to bottom). range,
 * if non-NULL, receives the colour range used (0, 0 without a field).
 * Tetrahedral meshes; a non-finite field value is an error (SPROUT_ENAN). */
int sprout_render_rgb(sprout_ctx *ctx, const sprout_mesh *m, const sprout_render_opts *o,
                      unsigned char *rgb, double range[2]);
/* The same picture as an 8-bit RGB PNG, written atomically (temporary file
 * and rename); fixed compression settings and no timestamp. */
int sprout_render_png(sprout_ctx *ctx, const sprout_mesh *m, const sprout_render_opts *o,
                      const char *path, double range[2]);
/* Any 8-bit RGB picture (3 * width * height bytes, rows top to bottom) as
 * a PNG, atomically, with the same fixed settings; comment (may be NULL)
 * goes into a tEXt chunk. For hosts composing pictures (contact sheets). */
int sprout_write_png(sprout_ctx *ctx, const char *path, int width, int height,
                     const unsigned char *rgb, const char *comment);
/* Read a .vtu written by sprout_write_vtu (binary or ASCII) back into a
 * mesh: positions (also as the initial ones), tetrahedra, the morphogens,
 * the step outputs, time and step number. */
int sprout_read_vtu(sprout_ctx *ctx, const char *path, sprout_mesh **out);

#ifdef __cplusplus
}
#endif
#endif /* SPROUT_H */

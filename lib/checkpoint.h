/*
 * checkpoint.h: the state file of a stage (lib/checkpoint.c, format in
 * docs/checkpoint.md): everything a later step depends on, so that a run
 * continued from it writes the same bytes as one never stopped. Private to
 * lib/.
 */
#ifndef SPROUT_CHECKPOINT_H
#define SPROUT_CHECKPOINT_H

#include "internal.h"

/* 2: the element outputs in single precision, tensors by 6 numbers */
#define SP_STATE_VERSION 2

/* What sprout_run needs to continue a run (lib/run.c). */
typedef struct sp_run_record {
    char *name;                 /* the series' name */
    char *model_path;           /* the model's file as given, or NULL */
    unsigned long long model_hash; /* FNV-1a of its bytes (0 without a model file) */
    int start_step;             /* the mesh's step number when the run started */
    int k;                      /* steps the run had taken at this stage */
    /* with option `stop`, the run's steps are extent_k plus those from
     * time extent_t to stop (the start, or a resumption that changed dt) */
    int extent_k;
    double extent_t;
    int state_every;            /* a state every this many stages */
    int nstages;                /* the .pvd's entries, this stage the last */
    double *times;
    char **files;
    double start_opts[SP_OPT_COUNT]; /* the options when the run started */
} sp_run_record;
void sp_run_record_free(sp_run_record *r);

/* FNV-1a (64 bits) of a file's bytes. */
int sp_file_hash(sprout_ctx *ctx, const char *path, unsigned long long *hash);

/* Write the state of m (and of the context's solver and options, and run
 * if non-NULL) to path: a temporary file, flushed to disk, renamed. */
int sp_state_write(sprout_ctx *ctx, const sprout_mesh *m, const sp_run_record *run,
                   const char *path);

/* A state file read whole and verified (magic, version, sizes, checksum). */
typedef struct sp_state sp_state;
int sp_state_open(sprout_ctx *ctx, const char *path, sp_state **out);
void sp_state_close(sp_state **s);
/* The run record of the state into *run (*has = 0 if it was written
 * outside a run). */
int sp_state_run(sprout_ctx *ctx, const sp_state *s, sp_run_record *run, int *has);
/* Replace the contents of m, the context's solver state and its options by
 * the state's. On failure m, the solver and the options are unchanged. */
int sp_state_apply(sprout_ctx *ctx, const sp_state *s, sprout_mesh *m);

#endif

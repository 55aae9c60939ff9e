/*
 * rebuild.h: the new arrays of a mesh being rebuilt with other vertices and
 * elements (refinement, lib/refine.c; elision, lib/elide.c), and their
 * transactional swap into the mesh. Private to lib/.
 *
 * Use: sp_mesh_next_init() allocates every array for (nv2, ne2) that the
 * mesh has (optional ones only where the mesh has them); the caller fills
 * conn, x, x0, the clamps, fixed masks and sets by its own rules (the set
 * vertex arrays it allocates itself: their lengths are its own), and may
 * use sp_mesh_next_vertex() and sp_mesh_next_copy_elements() for the data
 * that is carried the same way by both. sp_mesh_next_copy_elements() must
 * be called (it also builds the new element sets: a new element is in a set
 * iff its source element was). sp_mesh_next_commit() builds the
 * new topology on a shadow copy and, only if that succeeds, swaps
 * everything into the mesh. sp_mesh_next_free() always ends it: after a
 * commit it frees only what the mesh did not take.
 */
#ifndef SPROUT_REBUILD_H
#define SPROUT_REBUILD_H

#include "internal.h"

typedef struct sp_mesh_next {
    int nv, ne;              /* the new counts */
    int nf, ns;              /* the mesh's fields and sets */
    int *conn;               /* 4*ne */
    double *x, *x0;          /* 3*nv */
    double **fv;             /* nf: values (nv each) */
    double **fp;             /* nf: production, NULL where the field has none */
    unsigned char **fc;      /* nf: clamps, NULL where the field has none */
    int **sv;                /* ns: set vertices, allocated by the caller */
    int *sn;                 /* ns: their counts, 0 from init */
    unsigned char *mark;     /* scratch: old nv flags, if the mesh has sets */
    int nes;                 /* the mesh's element sets */
    int **ev;                /* nes: new element sets (sorted), by copy_elements */
    int *en;                 /* nes: their counts */
    int ev_done;             /* 1 once copy_elements has built them all */
    unsigned char *emark;    /* scratch: old ne flags, if the mesh has element sets */
    unsigned char *fixed;    /* nv, if the mesh has fixed masks */
    /* as in struct sprout_mesh, each only if the mesh has it */
    double *young, *resid, *out_u;
    float *out[SP_NOUT_EL];
} sp_mesh_next;

/* Allocate n for nv2 vertices and ne2 elements of mesh m. Returns 0, or -1
 * when out of memory (n is then still to be freed; nothing is reported). */
int sp_mesh_next_init(sp_mesh_next *n, const sprout_mesh *m, int nv2, int ne2);
/* Free what n still owns. */
void sp_mesh_next_free(sp_mesh_next *n);

/* Per-vertex data of new vertex i (field values and production, out_u):
 * that of old vertex a, or if b >= 0 the mean of old vertices a and b. */
void sp_mesh_next_vertex(sp_mesh_next *n, const sprout_mesh *m, int i, int a, int b);
/* Per-element data (young, resid, element outputs) of every new element i:
 * that of old element from[i]; and the new element sets: i is in set s iff
 * from[i] was. (Out of memory for the sets is reported by the commit.) */
void sp_mesh_next_copy_elements(sp_mesh_next *n, const sprout_mesh *m, const int *from);
/* n->mark cleared for the old vertices, then set on those of set s. */
unsigned char *sp_mesh_next_mark_set(sp_mesh_next *n, const sprout_mesh *m, int s);

/* Build the topology of the new mesh; on success swap the new arrays into
 * m (recounting nfixed) and return SPROUT_OK, else return the error with m
 * unchanged (also SPROUT_ENOMEM if the element sets could not be built). Either way call sp_mesh_next_free() after. */
int sp_mesh_next_commit(sprout_ctx *ctx, sprout_mesh *m, sp_mesh_next *n);

#endif

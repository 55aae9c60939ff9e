/*
 * memory.h: the engine's allocations. Arrays of SP_HUGE_MIN bytes or more
 * (the matrix, the AMG levels, the sparsity pattern, per-vertex and
 * per-element arrays of a large mesh) are advised to the kernel as
 * candidates for transparent huge pages (madvise MADV_HUGEPAGE): one page
 * fault and one TLB entry per 2 MiB instead of per 4 KiB, for arrays read
 * and scattered into at random. Where the system's policy is "madvise"
 * (Debian's default) nothing else asks for them; with "always" the advice
 * changes nothing, with "never" it is ignored. Freed with free().
 */
#ifndef SPROUT_MEMORY_H
#define SPROUT_MEMORY_H

#include <stddef.h>

/* the smallest array advised: two huge pages, so that at least one aligned
 * huge page lies inside it */
#define SP_HUGE_MIN ((size_t)4 << 20)

void *sp_malloc(size_t bytes);
void *sp_calloc(size_t n, size_t size);
void *sp_realloc(void *p, size_t bytes);
/* n ints (at least one), each -1: a marker array with nothing marked yet
 * (the per-thread marks of the parallel passes over rows and vertices);
 * NULL when out of memory */
int *sp_marks(int n);

#endif /* SPROUT_MEMORY_H */

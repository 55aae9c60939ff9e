/*
 * memory.c: malloc, calloc and realloc, with large arrays advised for
 * transparent huge pages (memory.h).
 */
#include "memory.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#if defined(__linux__)
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>
#endif

/* The pages wholly inside [p, p + bytes), advised before they are first
 * touched (a fresh mapping: malloc's large blocks; memory malloc reuses
 * has its pages already and keeps them as they are). */
static void advise(void *p, size_t bytes)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (!p || bytes < SP_HUGE_MIN)
        return;
    long ps = sysconf(_SC_PAGESIZE); /* (from the auxiliary vector: no system call) */
    size_t page = ps > 0 ? (size_t)ps : 4096;
    uintptr_t lo = ((uintptr_t)p + page - 1) & ~(uintptr_t)(page - 1);
    uintptr_t hi = ((uintptr_t)p + bytes) & ~(uintptr_t)(page - 1);
    if (hi > lo)
        (void)madvise((void *)lo, hi - lo, MADV_HUGEPAGE); /* advice: a refusal is harmless */
#else
    (void)p;
    (void)bytes;
#endif
}

void *sp_malloc(size_t bytes)
{
    void *p = malloc(bytes);
    advise(p, bytes);
    return p;
}

void *sp_calloc(size_t n, size_t size)
{
    void *p = calloc(n, size);
    if (p && size && n <= SIZE_MAX / size)
        advise(p, n * size);
    return p;
}

int *sp_marks(int n)
{
    int *mark = sp_malloc((size_t)(n > 0 ? n : 1) * sizeof *mark);
    for (int j = 0; mark && j < n; j++)
        mark[j] = -1;
    return mark;
}

/* A large block grows into a fresh one, advised before it is touched, and
 * a copy; realloc would move a mapped block with mremap, whose pages stay
 * 4 KiB ones wherever the old and new addresses differ modulo 2 MiB (the
 * sphere generator's tetrahedra, grown by doubling, ended in small pages,
 * and a 10^6-vertex step took 4% longer for it). The copy holds old and new
 * at once, as long as the memcpy lasts. Shrinking stays in place. */
void *sp_realloc(void *p, size_t bytes)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    if (p && bytes >= SP_HUGE_MIN) {
        size_t old = malloc_usable_size(p);
        if (bytes > old) {
            void *q = sp_malloc(bytes);
            if (!q)
                return NULL;
            memcpy(q, p, old);
            free(p);
            return q;
        }
    }
#endif
    void *q = realloc(p, bytes);
    advise(q, bytes);
    return q;
}

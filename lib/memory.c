/*
 * memory.c: malloc, calloc and realloc, with large arrays advised for
 * transparent huge pages (memory.h).
 */
#include "memory.h"

#include <stdint.h>
#include <stdlib.h>
#if defined(__linux__)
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

void *sp_realloc(void *p, size_t bytes)
{
    void *q = realloc(p, bytes);
    advise(q, bytes);
    return q;
}

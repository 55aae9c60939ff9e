/* test_memory.c: lib/memory.c's allocations. A large block grown by
 * sp_realloc keeps its contents and (where the system gives transparent
 * huge pages on advice) lies in huge pages, as a block sp_malloc'd at its
 * final size does: a block realloc moved with mremap kept 4 KiB pages. */
#include "check.h"
#include "memory.h"

#include <stdint.h>
#include <string.h>

/* the system's THP policy: "always", "madvise", "never", or "" (none) */
static void thp_policy(char *out, size_t n)
{
    out[0] = 0;
    FILE *f = fopen("/sys/kernel/mm/transparent_hugepage/enabled", "r");
    if (!f)
        return;
    char line[256];
    if (fgets(line, sizeof line, f)) {
        char *a = strchr(line, '['), *b = a ? strchr(a, ']') : NULL;
        if (a && b && (size_t)(b - a - 1) < n) {
            memcpy(out, a + 1, (size_t)(b - a - 1));
            out[b - a - 1] = 0;
        }
    }
    fclose(f);
}

/* KiB of huge pages in the mappings that overlap [p, p + n) (the advice
 * splits a block's mapping: its first page, with malloc's header, is not
 * advised), -1 when smaps cannot be read */
static long huge_kib_in(const void *p, size_t n)
{
    FILE *f = fopen("/proc/self/smaps", "r");
    if (!f)
        return -1;
    char line[512];
    int inside = 0;
    long kib = 0;
    uintptr_t a = (uintptr_t)p, z = a + n;
    while (fgets(line, sizeof line, f)) {
        unsigned long lo, hi;
        char *dash = strchr(line, '-'), *sp = strchr(line, ' ');
        if (dash && sp && dash < sp && sscanf(line, "%lx-%lx ", &lo, &hi) == 2) {
            inside = lo < z && hi > a;
            continue;
        }
        long v;
        if (inside && sscanf(line, "AnonHugePages: %ld kB", &v) == 1)
            kib += v;
    }
    fclose(f);
    return kib;
}

int main(void)
{
    /* grown by doubling from 1 MiB to 64 MiB (as the sphere generator grows
     * its tetrahedra), every byte written as it arrives */
    size_t mib = (size_t)1 << 20, size = mib, last = 64 * mib;
    unsigned char *b = sp_malloc(size);
    CHECK(b != NULL);
    for (size_t i = 0; i < size; i++)
        b[i] = (unsigned char)(i * 7 + 3);
    while (size < last) {
        unsigned char *nb = sp_realloc(b, 2 * size);
        CHECK(nb != NULL);
        if (!nb)
            break;
        b = nb;
        for (size_t i = size; i < 2 * size; i++)
            b[i] = (unsigned char)(i * 7 + 3);
        size *= 2;
    }
    size_t wrong = 0;
    for (size_t i = 0; i < size; i++)
        wrong += b[i] != (unsigned char)(i * 7 + 3);
    CHECK_MSG(size == last && wrong == 0, "%zu MiB grown, %zu bytes changed", size / mib, wrong);

    /* shrinking keeps the front */
    unsigned char *s = sp_realloc(b, 8 * mib);
    CHECK(s != NULL);
    if (s) {
        b = s;
        size = 8 * mib;
        wrong = 0;
        for (size_t i = 0; i < size; i++)
            wrong += b[i] != (unsigned char)(i * 7 + 3);
        CHECK_MSG(wrong == 0, "%zu bytes changed by shrinking", wrong);
    }
    free(b);

    /* the grown block's pages: grow again, to 64 MiB, and look */
    size = 4 * mib;
    b = sp_malloc(size);
    CHECK(b != NULL);
    memset(b, 1, size);
    while (b && size < last) {
        unsigned char *nb = sp_realloc(b, 2 * size);
        CHECK(nb != NULL);
        if (!nb)
            break;
        b = nb;
        memset(b + size, 1, size);
        size *= 2;
    }
    char pol[32];
    thp_policy(pol, sizeof pol);
    long huge = b ? huge_kib_in(b, size) : -1;
    printf("THP policy [%s]; the grown %zu MiB block is in %ld KiB of huge pages\n",
           pol, size / mib, huge);
    if (!strcmp(pol, "madvise") || !strcmp(pol, "always")) {
        /* all but the unaligned head and tail: at least 60 of 64 MiB */
        CHECK_MSG(huge >= 60 * 1024, "%ld KiB of huge pages in a 64 MiB grown block", huge);
    } else if (!strcmp(pol, "never")) {
        CHECK_MSG(huge == 0, "THP never, yet %ld KiB", huge);
    } else {
        CHECK_MSG(0, "no /sys/kernel/mm/transparent_hugepage/enabled to read the policy from");
    }
    free(b);
    CHECK_DONE();
}

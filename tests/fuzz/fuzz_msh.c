/*
 * fuzz_msh.c: libFuzzer target for the .msh reader. Each input is written
 * to a temporary file and read with sprout_mesh_read_msh; a read must
 * either fail with a message naming the file or give a mesh whose
 * connectivity is in range and whose every element has positive volume.
 * Anything else aborts, which libFuzzer reports as a crash.
 *
 * Build (clang only): cmake -S . -B build-fuzz -DCMAKE_C_COMPILER=clang
 * -DSPROUT_FUZZ=ON && cmake --build build-fuzz --target fuzz_msh, then
 * build-fuzz/tests/fuzz_msh -max_total_time=180 CORPUS_DIR tests/fuzz/corpus/msh
 */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "sprout.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static char tmp_path[64];

/* The temporary file: one per process, removed at exit. */
static void remove_tmp(void) { remove(tmp_path); }

static const char *tmp_file(void)
{
    if (!tmp_path[0]) {
        snprintf(tmp_path, sizeof tmp_path, "/tmp/sprout_fuzz_msh_%ld.msh", (long)getpid());
        atexit(remove_tmp);
    }
    return tmp_path;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = tmp_file();
    FILE *f = fopen(path, "wb");
    if (!f)
        abort();
    if (size && fwrite(data, 1, size, f) != size)
        abort();
    if (fclose(f))
        abort();
    static sprout_ctx *ctx; /* one for the process: reads leave nothing in it */
    if (!ctx && sprout_ctx_create(&ctx))
        abort();
    sprout_mesh *m = NULL;
    int rc = sprout_mesh_read_msh(ctx, path, &m);
    if (rc) {
        const char *msg = sprout_errmsg(ctx);
        if (m || strncmp(msg, path, strlen(path)) || strlen(msg) <= strlen(path) + 2)
            abort(); /* a failure must say where and what */
    } else {
        int nv = sprout_mesh_num_vertices(m), ne = sprout_mesh_num_elements(m);
        const int *c = sprout_mesh_elements(m);
        if (nv < 4 || ne < 1)
            abort();
        for (int i = 0; i < 4 * ne; i++)
            if (c[i] < 0 || c[i] >= nv)
                abort();
        for (int e = 0; e < ne; e++)
            if (!(sprout_mesh_element_volume(m, e) > 0))
                abort();
        sprout_mesh_destroy(&m);
    }
    return 0;
}

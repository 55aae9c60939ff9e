/*
 * run_corpus.c: the .msh reader's regression corpus as a test. Every file
 * of the corpus directory goes through the fuzz target (fuzz_msh.c: no
 * crash, a failure has a message) and is read by path with an expected
 * outcome from its name: ok-* must load, bad-* must be refused with a
 * message that starts with the path and holds the text listed for the
 * file in the expectations file (every bad-* file must be listed), any
 * other name (crash-*, found by fuzzing) may go either way. Every read
 * must take less than TIME_LIMIT seconds, which a reader quadratic in the
 * number of physical groups exceeds on ok-many-groups.msh.
 *
 * Usage: run_corpus CORPUS_DIR EXPECT_FILE
 */
#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sprout.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define TIME_LIMIT 5.0 /* seconds, for files of at most 50 KB, sanitizers on */

static int failures;

static void fail(const char *fmt, const char *a, const char *b)
{
    fprintf(stderr, fmt, a, b);
    fputc('\n', stderr);
    failures++;
}

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* The expected message text for file `name`, from lines "NAME TEXT...". */
static int expected(const char *expect, const char *name, char *text, size_t len)
{
    FILE *f = fopen(expect, "r");
    if (!f) {
        fprintf(stderr, "%s: cannot open\n", expect);
        exit(2);
    }
    char line[512];
    int found = 0;
    size_t n = strlen(name);
    while (!found && fgets(line, sizeof line, f)) {
        line[strcspn(line, "\n")] = '\0';
        if (!strncmp(line, name, n) && line[n] == ' ') {
            snprintf(text, len, "%s", line + n + 1);
            found = 1;
        }
    }
    fclose(f);
    return found;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: %s CORPUS_DIR EXPECT_FILE\n", argv[0]);
        return 2;
    }
    DIR *d = opendir(argv[1]);
    if (!d) {
        fprintf(stderr, "%s: cannot open directory\n", argv[1]);
        return 2;
    }
    char **names = NULL;
    size_t nn = 0;
    for (struct dirent *de; (de = readdir(d));) {
        if (de->d_name[0] == '.')
            continue;
        names = realloc(names, (nn + 1) * sizeof *names);
        if (!names || !(names[nn++] = strdup(de->d_name)))
            return 2;
    }
    closedir(d);
    qsort(names, nn, sizeof *names, cmp_str);
    int nok = 0, nbad = 0;
    sprout_ctx *ctx = NULL;
    if (sprout_ctx_create(&ctx))
        return 2;
    for (size_t i = 0; i < nn; i++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s", argv[1], names[i]);
        FILE *f = fopen(path, "rb");
        if (!f) {
            fail("%s: cannot open%s", path, "");
            continue;
        }
        uint8_t *buf = NULL;
        size_t len = 0, cap = 0;
        for (int c; (c = fgetc(f)) != EOF;) {
            if (len == cap && !(buf = realloc(buf, cap = 2 * cap + 4096)))
                return 2;
            buf[len++] = (uint8_t)c;
        }
        fclose(f);
        LLVMFuzzerTestOneInput(buf, len);
        free(buf);

        sprout_mesh *m = NULL;
        double t0 = now();
        int rc = sprout_mesh_read_msh(ctx, path, &m);
        double t = now() - t0;
        const char *msg = sprout_errmsg(ctx);
        char want[400];
        if (!strncmp(names[i], "ok-", 3)) {
            nok++;
            if (rc)
                fail("%s: refused: %s", path, msg);
        } else if (!strncmp(names[i], "bad-", 4)) {
            nbad++;
            if (!expected(argv[2], names[i], want, sizeof want))
                fail("%s: no expected message listed in %s", names[i], argv[2]);
            else if (!rc)
                fail("%s: accepted, expected refusal with '%s'", path, want);
            else if (strncmp(msg, path, strlen(path)) || !strstr(msg, want))
                fail("%s: message lacks the file name or '%s'", msg, want);
        }
        if (t > TIME_LIMIT)
            fail("%s: read took too long (%s s)", path, "> 5");
        printf("%-28s %s %.3f s: %s\n", names[i], rc ? "refused" : "loaded ", t,
               rc ? msg : "");
        sprout_mesh_destroy(&m);
        free(names[i]);
    }
    free(names);
    sprout_ctx_destroy(&ctx);
    if (nok < 1 || nbad < 1)
        fail("%s: corpus has no ok-* or no bad-* file%s", argv[1], "");
    if (failures) {
        fprintf(stderr, "%d failure(s)\n", failures);
        return 1;
    }
    printf("%zu corpus files as expected\n", nn);
    return 0;
}

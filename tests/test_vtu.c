/* test_vtu.c: the VTK XML writers (.vtu, .pvd): well-formed enough for
 * ParaView (array sizes, names), exact round trip of numbers, atomic writes
 * and failures that leave nothing behind. */
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "check.h"
#include "sprout.h"

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *s = malloc((size_t)n + 1);
    if (!s || fread(s, 1, (size_t)n, f) != (size_t)n)
        exit(2);
    s[n] = '\0';
    fclose(f);
    return s;
}

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

static int count(const char *s, const char *needle)
{
    int n = 0;
    for (const char *p = s; (p = strstr(p, needle)); p += strlen(needle))
        n++;
    return n;
}

/* Value of attribute `name` in the tag starting at p (up to '>'), or NULL. */
static int attr(const char *p, const char *name, char *out, size_t len)
{
    const char *end = strchr(p, '>');
    char key[64];
    snprintf(key, sizeof key, " %s=\"", name);
    const char *a = strstr(p, key);
    if (!a || a > end)
        return 0;
    a += strlen(key);
    const char *q = strchr(a, '"');
    snprintf(out, len, "%.*s", (int)(q - a), a);
    return 1;
}

/* The section a DataArray at p is in: the last opening section tag before p. */
static const char *section_of(const char *text, const char *p)
{
    static const char *secs[] = {"<FieldData", "<PointData", "<CellData", "<Points>",
                                 "<Cells>"};
    const char *best = NULL, *bestpos = NULL;
    for (int i = 0; i < 5; i++) {
        for (const char *q = text; (q = strstr(q, secs[i])) && q < p; q++)
            if (!bestpos || q > bestpos) {
                bestpos = q;
                best = secs[i];
            }
    }
    return best ? best : "";
}

/* Check every DataArray of a .vtu; `values` of array `want_name` copied out. */
static void check_vtu(const char *path, const sprout_mesh *m, const char *want_name,
                      double *values, int *nvalues)
{
    int nv = sprout_mesh_num_vertices(m), ne = sprout_mesh_num_elements(m);
    char *text = slurp(path);
    CHECK_MSG(text != NULL, "cannot read %s back", path);
    if (!text)
        return;
    char buf[128];
    snprintf(buf, sizeof buf, "NumberOfPoints=\"%d\" NumberOfCells=\"%d\"", nv, ne);
    CHECK_MSG(strstr(text, buf), "%s lacks %s", path, buf);
    CHECK(strncmp(text, "<?xml", 5) == 0);
    CHECK(strstr(text, "<VTKFile type=\"UnstructuredGrid\""));
    size_t len = strlen(text);
    CHECK(len > 12 && strcmp(text + len - 11, "</VTKFile>\n") == 0);
    CHECK(count(text, "<DataArray") == count(text, "</DataArray>"));
    CHECK(count(text, "<PointData") == 1 && count(text, "</PointData>") == 1);
    CHECK(count(text, "<CellData") == 1 && count(text, "</CellData>") == 1);
    CHECK(strstr(text, "Name=\"TimeValue\""));

    int narrays = 0;
    for (const char *p = text; (p = strstr(p, "<DataArray")); p++) {
        char name[128] = "", comps[16] = "1", tuples[16] = "";
        CHECK(attr(p, "Name", name, sizeof name));
        attr(p, "NumberOfComponents", comps, sizeof comps);
        attr(p, "NumberOfTuples", tuples, sizeof tuples);
        CHECK_MSG(attr(p, "format", buf, sizeof buf) && !strcmp(buf, "ascii"), "%s", name);
        int nc = atoi(comps);
        const char *sec = section_of(text, p);
        long want = -1;
        if (!strcmp(sec, "<PointData") || !strcmp(sec, "<Points>"))
            want = (long)nc * nv;
        else if (!strcmp(sec, "<CellData"))
            want = (long)nc * ne;
        else if (!strcmp(sec, "<FieldData"))
            want = (long)nc * atoi(tuples);
        else if (!strcmp(sec, "<Cells>"))
            want = !strcmp(name, "connectivity") ? 4L * ne : ne;
        CHECK_MSG(want >= 0, "%s: DataArray %s outside any section", path, name);
        if (!strcmp(sec, "<CellData") && strstr("specified_growth resultant_growth "
                                                "residual_strain_rate", name))
            CHECK_MSG(nc == 9, "%s has %d components", name, nc);
        if (!strcmp(sec, "<CellData") && strstr("vorticity polarity polarity2", name))
            CHECK_MSG(nc == 3, "%s has %d components", name, nc);
        const char *body = strchr(p, '>') + 1, *end = strstr(body, "</DataArray>");
        long ntok = 0;
        int mine = want_name && !strcmp(name, want_name);
        for (const char *q = body; q < end;) {
            while (q < end && strchr(" \t\r\n", *q))
                q++;
            if (q >= end)
                break;
            char *e;
            double v = strtod(q, &e);
            CHECK_MSG(e > q, "%s: array %s: bad number '%.10s'", path, name, q);
            if (e == q)
                break;
            if (mine && ntok < *nvalues)
                values[ntok] = v;
            ntok++;
            q = e;
        }
        if (mine)
            *nvalues = (int)ntok;
        CHECK_MSG(ntok == want, "%s: array %s (%s) has %ld values, expected %ld", path, name,
                  sec, ntok, want);
        if (!strcmp(name, "types"))
            CHECK(strstr(body, " 10") && !strstr(body, " 13"));
        narrays++;
    }
    CHECK(narrays == 1 + 1 + sprout_field_count(m) + 1 + 8 + 1 + 3);

    static const char *names[] = {"displacement_rate", "specified_growth", "resultant_growth",
                                  "residual_strain_rate", "vorticity", "polarity",
                                  "polarity2", "volume", "quality", "connectivity",
                                  "offsets", "types", "step"};
    for (size_t i = 0; i < sizeof names / sizeof names[0]; i++) {
        snprintf(buf, sizeof buf, "Name=\"%s\"", names[i]);
        CHECK_MSG(count(text, buf) == 1, "%s: %s appears %d times", path, buf, count(text, buf));
    }
    for (int f = 0; f < sprout_field_count(m); f++) {
        snprintf(buf, sizeof buf, "Name=\"%s\"", sprout_field_name(m, f));
        CHECK_MSG(count(text, buf) == 1, "%s: field %s missing", path, sprout_field_name(m, f));
    }
    free(text);
}

static int grow_kpar(void *ud, sprout_ctx *ctx, sprout_mesh *m, double t, double dt, int step)
{
    double *k = sprout_field_write(m, sprout_field_find(m, "KPAR"));
    for (int i = 0; i < sprout_mesh_num_vertices(m); i++)
        k[i] = 0.1;
    return 0;
}

int main(void)
{
    sprout_ctx *ctx = NULL;
    CHECK_OK(ctx, sprout_ctx_create(&ctx));
    /* this test reads the text back: ascii arrays (the binary format is
     * checked by tests/lua/vtu_binary.lua) */
    CHECK_OK(ctx, sprout_option_set(ctx, "output_format", "ascii"));

    /* the unit cube in 6 tetrahedra, with awkward coordinates */
    static const int tets[6][4] = {{0, 1, 3, 7}, {0, 5, 1, 7}, {0, 3, 2, 7},
                                   {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 6, 4, 7}};
    double xyz[24];
    for (int i = 0; i < 8; i++) {
        xyz[3 * i] = (i & 1) + 0.1 * i / 3.0;
        xyz[3 * i + 1] = ((i >> 1) & 1) / 7.0;
        xyz[3 * i + 2] = ((i >> 2) & 1) * 1e-3 + 1e-17 * i;
    }
    sprout_mesh *m = NULL;
    CHECK_OK(ctx, sprout_mesh_from_arrays(ctx, SPROUT_T4, 8, xyz, 6, &tets[0][0], &m));
    int fi;
    CHECK_OK(ctx, sprout_field_add(ctx, m, "morph_1", &fi));
    double *mv = sprout_field_write(m, fi);
    for (int i = 0; i < 8; i++)
        mv[i] = 1.0 / 3.0 + i * 1e-300 - (i == 5 ? 2e10 : 0);

    /* write twice: the second replaces the first atomically */
    CHECK_OK(ctx, sprout_write_vtu(ctx, m, "out.vtu"));
    CHECK_OK(ctx, sprout_write_vtu(ctx, m, "out.vtu"));
    CHECK(!exists("out.vtu.tmp"));
    double vals[64];
    int nvals = 64;
    check_vtu("out.vtu", m, "Points", vals, &nvals);
    CHECK(nvals == 24);
    for (int i = 0; i < 24 && i < nvals; i++)
        CHECK_MSG(vals[i] == xyz[i], "point coordinate %d: %.17g != %.17g", i, vals[i], xyz[i]);
    nvals = 64;
    check_vtu("out.vtu", m, "volume", vals, &nvals);
    for (int e = 0; e < 6 && e < nvals; e++)
        CHECK(vals[e] == sprout_mesh_element_volume(m, e));
    /* the escaped field name, and its values exactly */
    char *text = slurp("out.vtu");
    CHECK(text && strstr(text, "Name=\"morph_1\""));
    
    if (text) {
        const char *p = strstr(text, "Name=\"morph_1\"");
        p = p ? strchr(p, '>') + 1 : NULL;
        for (int i = 0; p && i < 8; i++) {
            char *e;
            double v = strtod(p, &e);
            CHECK_MSG(v == mv[i], "morph[%d] = %.17g, expected %.17g", i, v, mv[i]);
            p = e;
        }
        /* before any step the outputs are zeros */
        p = strstr(text, "Name=\"resultant_growth\"");
        p = p ? strchr(p, '>') + 1 : NULL;
        for (int i = 0; p && i < 54; i++) {
            char *e;
            CHECK(strtod(p, &e) == 0 && e > p);
            p = e;
        }
    }
    free(text);

    /* after a step, the outputs are there (if the core can step this mesh) */
    if (sprout_step(ctx, m, grow_kpar, NULL) == SPROUT_OK) {
        CHECK_OK(ctx, sprout_write_vtu(ctx, m, "step.vtu"));
        nvals = 64;
        check_vtu("step.vtu", m, "specified_growth", vals, &nvals);
        const double *G = sprout_mesh_output(m, SPROUT_OUT_SPECIFIED_GROWTH);
        /* kept as floats, written with the 9 digits that give a float back */
        CHECK(G && nvals == 54);
        for (int i = 0; G && i < 54 && i < nvals; i++)
            CHECK_MSG((float)vals[i] == (float)G[i] && (double)(float)G[i] == G[i],
                      "specified_growth %d: %.9g in the file, %.9g in the mesh", i, vals[i], G[i]);
    } else {
        printf("note: sprout_step failed (%s); post-step output not checked\n",
               sprout_errmsg(ctx));
    }

    /* a generated mesh */
    sprout_mesh *cube = NULL;
    CHECK_OK(ctx, sprout_mesh_cube(ctx, 1.0, 3, &cube));
    CHECK_OK(ctx, sprout_write_vtu(ctx, cube, "cube.vtu"));
    check_vtu("cube.vtu", cube, NULL, NULL, NULL);
    sprout_mesh_destroy(&cube);

    /* failures: no such directory; target is a directory (rename fails) */
    int rc = sprout_write_vtu(ctx, m, "no_such_dir/out.vtu");
    CHECK_MSG(rc == SPROUT_EIO, "rc %d", rc);
    CHECK_MSG(strstr(sprout_errmsg(ctx), "no_such_dir/out.vtu"), "%s", sprout_errmsg(ctx));
    CHECK_MSG(strstr(sprout_errmsg(ctx), "No such file"), "%s", sprout_errmsg(ctx));
    CHECK(!exists("no_such_dir/out.vtu") && !exists("no_such_dir/out.vtu.tmp"));
    rmdir("adir.vtu");
    CHECK(mkdir("adir.vtu", 0755) == 0);
    rc = sprout_write_vtu(ctx, m, "adir.vtu");
    CHECK_MSG(rc == SPROUT_EIO, "rc %d", rc);
    CHECK_MSG(strstr(sprout_errmsg(ctx), "adir.vtu"), "%s", sprout_errmsg(ctx));
    CHECK(!exists("adir.vtu.tmp"));
    rmdir("adir.vtu");

    /* .pvd */
    const double times[3] = {0, 0.1, 1.0 / 3.0};
    const char *files[3] = {"run-000000.vtu", "run-000001.vtu", "a&b<c>\"d.vtu"};
    CHECK_OK(ctx, sprout_write_pvd(ctx, "run.pvd", 3, times, files));
    CHECK(!exists("run.pvd.tmp"));
    text = slurp("run.pvd");
    CHECK(text != NULL);
    if (text) {
        CHECK(strncmp(text, "<?xml", 5) == 0);
        CHECK(strstr(text, "<VTKFile type=\"Collection\" version=\"0.1\">"));
        CHECK(count(text, "<DataSet ") == 3);
        CHECK(strstr(text, "file=\"run-000000.vtu\""));
        CHECK(strstr(text, "file=\"a&amp;b&lt;c&gt;&quot;d.vtu\""));
        CHECK(strstr(text, "</Collection>") && strstr(text, "</VTKFile>"));
        int k = 0;
        for (const char *p = text; (p = strstr(p, "timestep=\"")); k++) {
            p += 10;
            CHECK_MSG(k < 3 && strtod(p, NULL) == times[k], "timestep %d", k);
        }
        CHECK(k == 3);
    }
    free(text);
    CHECK_OK(ctx, sprout_write_pvd(ctx, "empty.pvd", 0, NULL, NULL));
    rc = sprout_write_pvd(ctx, "no_such_dir/run.pvd", 3, times, files);
    CHECK(rc == SPROUT_EIO);
    CHECK(strstr(sprout_errmsg(ctx), "no_such_dir/run.pvd"));
    CHECK(!exists("no_such_dir/run.pvd.tmp"));
    CHECK(sprout_write_pvd(ctx, "x.pvd", 2, NULL, files) == SPROUT_EMISUSE);
    CHECK(!exists("x.pvd"));

    sprout_mesh_destroy(&m);
    sprout_ctx_destroy(&ctx);
    CHECK_DONE();
}

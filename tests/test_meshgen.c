/* test_meshgen.c: the built-in generators (lib/meshgen.c). The cube and box:
 * sizes, vertex order, exact volume, conformity. The sphere (isosurface
 * stuffing): positive volumes, surface exactly on the sphere, a closed
 * outward-oriented genus-0 surface, volume converging at second order,
 * dihedral angle bounds, determinism and the known sizes the docs quote.
 * Prints the table of docs/meshes.md. Bad arguments are EINVAL with a
 * message. */
#include <string.h>

#include "check.h"
#include "internal.h"
#include "sprout.h"

/* Bounds over every resolution tested (measured: 17.1 and 147.2 degrees over
 * resolutions 2..60; resolution 1 is 60..90). */
#define SPHERE_MIN_DIHEDRAL 15.0
#define SPHERE_MAX_DIHEDRAL 150.0

static double total_volume(const sprout_mesh *m, double *vmin)
{
    double V = 0, lo = HUGE_VAL;
    for (int e = 0; e < sprout_mesh_num_elements(m); e++) {
        double v = sprout_mesh_element_volume(m, e);
        V += v;
        lo = v < lo ? v : lo;
    }
    *vmin = lo;
    return V;
}

static int cmp_long(const void *a, const void *b)
{
    long x = *(const long *)a, y = *(const long *)b;
    return (x > y) - (x < y);
}

/* The surface triangles form a closed, oriented 2-manifold: every directed
 * edge occurs once and its reverse once. Returns V - E + F of the surface
 * (2 for a sphere), or -1000 if not closed. Also the volume enclosed by the
 * surface (divergence theorem), which equals the mesh volume only if the
 * surface is closed and outward oriented. */
static int surface_euler(const sprout_mesh *m, double *enclosed)
{
    int nf = m->nsurf;
    long nv = m->nv;
    long *de = malloc(sizeof(long) * 3 * (size_t)(nf ? nf : 1));
    int *used = calloc((size_t)nv, sizeof(int));
    if (!de || !used)
        exit(2);
    double vol = 0;
    for (int f = 0; f < nf; f++) {
        const int *t = m->surf + 3 * f;
        const double *a = m->x + 3 * t[0], *b = m->x + 3 * t[1], *c = m->x + 3 * t[2];
        vol += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                a[2] * (b[0] * c[1] - b[1] * c[0])) / 6.0;
        for (int k = 0; k < 3; k++) {
            de[3 * f + k] = t[k] * nv + t[(k + 1) % 3];
            used[t[k]] = 1;
        }
    }
    *enclosed = vol;
    qsort(de, 3 * (size_t)nf, sizeof(long), cmp_long);
    int ok = 1;
    for (long i = 0; i < 3L * nf; i++) {
        if (i + 1 < 3L * nf && de[i] == de[i + 1])
            ok = 0; /* a directed edge twice: non-manifold or misoriented */
        long rev = (de[i] % nv) * nv + de[i] / nv;
        if (!bsearch(&rev, de, 3 * (size_t)nf, sizeof(long), cmp_long))
            ok = 0; /* an edge with one surface triangle: a hole */
    }
    int V = 0;
    for (long i = 0; i < nv; i++)
        V += used[i];
    free(de);
    free(used);
    if (!ok)
        return -1000;
    return V - 3 * nf / 2 + nf;
}

static void test_cube_box(sprout_ctx *ctx)
{
    /* cube [-a,a]^3, n^3 cells */
    const double a = 1.5;
    for (int n = 1; n <= 5; n += 2) {
        sprout_mesh *m;
        CHECK_OK(ctx, sprout_mesh_cube(ctx, a, n, &m));
        int nv = sprout_mesh_num_vertices(m), ne = sprout_mesh_num_elements(m);
        CHECK(sprout_mesh_type(m) == SPROUT_T4);
        CHECK(nv == (n + 1) * (n + 1) * (n + 1));
        CHECK(ne == 6 * n * n * n);
        double vmin, V = total_volume(m, &vmin);
        CHECK_MSG(vmin > 0, "cube n=%d: min volume %g", n, vmin);
        double exact = 8 * a * a * a;
        CHECK_MSG(fabs(V - exact) <= 1e-12 * exact, "cube n=%d: volume %.17g, expected %g", n,
                  V, exact);
        /* Kuhn cells are congruent: all volumes equal */
        for (int e = 0; e < ne; e++)
            CHECK(fabs(sprout_mesh_element_volume(m, e) - exact / ne) <= 1e-12 * exact / ne);
        /* lexicographic vertex order, x fastest, exact corners */
        const double *x = sprout_mesh_positions(m);
        CHECK(x[0] == -a && x[1] == -a && x[2] == -a);
        CHECK(x[3 * (nv - 1)] == a && x[3 * (nv - 1) + 1] == a && x[3 * (nv - 1) + 2] == a);
        CHECK(fabs(x[3] - (-a + 2 * a / n)) < 1e-15 && x[4] == -a && x[5] == -a);
        CHECK(x[3 * (n + 1) + 1] > -a && x[3 * (n + 1)] == -a);
        /* conforming: the surface is exactly the 6 n^2 squares, 2 triangles
         * each; surface vertices are those on a face of the cube */
        CHECK_MSG(m->nsurf == 12 * n * n, "cube n=%d: %d surface triangles", n, m->nsurf);
        int nsv = 0;
        for (int i = 0; i < nv; i++) {
            int on = fabs(fabs(x[3 * i]) - a) < 1e-14 || fabs(fabs(x[3 * i + 1]) - a) < 1e-14 ||
                     fabs(fabs(x[3 * i + 2]) - a) < 1e-14;
            CHECK(sprout_mesh_vertex_on_surface(m, i) == on);
            nsv += on;
        }
        CHECK(nsv == nv - (n - 1) * (n - 1) * (n - 1));
        double enclosed;
        CHECK(surface_euler(m, &enclosed) == 2);
        CHECK(fabs(enclosed - exact) <= 1e-12 * exact);
        double lo, hi;
        sprout_mesh_dihedral_range(m, &lo, &hi);
        CHECK_MSG(fabs(lo - 45) < 1e-9 && fabs(hi - 90) < 1e-9, "cube dihedral %g %g", lo, hi);
        sprout_mesh_destroy(&m);
        CHECK(m == NULL);
    }
    /* box */
    {
        const double half[3] = {1.0, 2.0, 0.5};
        const int n[3] = {2, 3, 4};
        sprout_mesh *m;
        CHECK_OK(ctx, sprout_mesh_box(ctx, half, n, &m));
        int nv = sprout_mesh_num_vertices(m), ne = sprout_mesh_num_elements(m);
        CHECK(nv == 3 * 4 * 5);
        CHECK(ne == 6 * 2 * 3 * 4);
        double vmin, V = total_volume(m, &vmin);
        CHECK(vmin > 0);
        CHECK_MSG(fabs(V - 8.0) <= 1e-12 * 8.0, "box volume %.17g", V);
        CHECK(m->nsurf == 4 * (2 * 3 + 3 * 4 + 2 * 4));
        const double *x = sprout_mesh_positions(m);
        CHECK(x[0] == -1.0 && x[1] == -2.0 && x[2] == -0.5);
        CHECK(x[3 * (nv - 1)] == 1.0 && x[3 * (nv - 1) + 1] == 2.0 && x[3 * (nv - 1) + 2] == 0.5);
        /* vertex (i,j,k) = i + 3 (j + 4 k) */
        const double *p = x + 3 * (1 + 3 * (2 + 4 * 3));
        CHECK(fabs(p[0]) < 1e-15 && fabs(p[1] - 2.0 / 3) < 1e-15 && fabs(p[2] - 0.25) < 1e-15);
        double enclosed;
        CHECK(surface_euler(m, &enclosed) == 2);
        CHECK(fabs(enclosed - 8.0) <= 1e-12 * 8.0);
        sprout_mesh_destroy(&m);
    }
}

static void test_sphere(sprout_ctx *ctx)
{
    static const int res[] = {1, 2, 3, 4, 6, 8, 11, 16, 26};
    const int nres = (int)(sizeof res / sizeof res[0]);
    const double R = 1.7;
    const double exact = 4.0 / 3.0 * M_PI * R * R * R;
    double prev_err = HUGE_VAL;
    printf("sphere, radius %g (isosurface stuffing on a BCC lattice, h = R/resolution)\n", R);
    printf("%10s %9s %9s %9s %9s %12s %9s\n", "resolution", "vertices", "elements", "min dih",
           "max dih", "volume err", "time [s]");
    for (int i = 0; i < nres; i++) {
        sprout_mesh *m;
        double t0 = sp_now();
        CHECK_OK(ctx, sprout_mesh_sphere(ctx, R, res[i], &m));
        double t = sp_now() - t0;
        int nv = sprout_mesh_num_vertices(m), ne = sprout_mesh_num_elements(m);
        double vmin, V = total_volume(m, &vmin);
        CHECK_MSG(vmin > 0, "sphere res %d: min volume %g", res[i], vmin);
        /* surface vertices on the sphere, to round-off */
        const double *x = sprout_mesh_positions(m);
        double dev = 0;
        int nsv = 0;
        for (int v = 0; v < nv; v++) {
            if (!sprout_mesh_vertex_on_surface(m, v))
                continue;
            nsv++;
            const double *p = x + 3 * v;
            double r = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
            dev = fabs(r - R) / R > dev ? fabs(r - R) / R : dev;
        }
        CHECK_MSG(dev <= 1e-12, "sphere res %d: surface vertex off the sphere by %g", res[i], dev);
        CHECK(nsv > 0);
        /* closed, outward oriented, genus 0 */
        double enclosed;
        int chi = surface_euler(m, &enclosed);
        CHECK_MSG(chi == 2, "sphere res %d: surface Euler characteristic %d", res[i], chi);
        CHECK_MSG(fabs(enclosed - V) <= 1e-10 * V, "sphere res %d: enclosed %.17g vs %.17g",
                  res[i], enclosed, V);
        /* inscribed polyhedron: volume below the ball's, error O(h^2) */
        double err = (V - exact) / exact;
        CHECK_MSG(err < 0 && -err <= 0.4 / ((double)res[i] * res[i]),
                  "sphere res %d: volume error %g", res[i], err);
        CHECK_MSG(fabs(err) < prev_err, "sphere res %d: volume error %g did not fall", res[i],
                  err);
        prev_err = fabs(err);
        double lo, hi;
        sprout_mesh_dihedral_range(m, &lo, &hi);
        CHECK_MSG(lo > SPHERE_MIN_DIHEDRAL && hi < SPHERE_MAX_DIHEDRAL,
                  "sphere res %d: dihedral angles %.2f..%.2f", res[i], lo, hi);
        printf("%10d %9d %9d %9.2f %9.2f %12.3e %9.3f\n", res[i], nv, ne, lo, hi, err, t);
        /* sizes quoted in docs/ and models/ */
        if (res[i] == 6)
            CHECK(nv == 2397 && ne == 11400);
        if (res[i] == 8)
            CHECK(nv == 5437 && ne == 27192);
        if (res[i] == 11)
            CHECK(nv == 13167 && ne == 68976);
        if (res[i] == 26)
            CHECK(nv >= 150000);
        sprout_mesh_destroy(&m);
    }

    /* deterministic, and the radius only scales */
    {
        sprout_mesh *a, *b;
        CHECK_OK(ctx, sprout_mesh_sphere(ctx, 1.0, 5, &a));
        CHECK_OK(ctx, sprout_mesh_sphere(ctx, 1.0, 5, &b));
        int nv = sprout_mesh_num_vertices(a), ne = sprout_mesh_num_elements(a);
        CHECK(nv == sprout_mesh_num_vertices(b) && ne == sprout_mesh_num_elements(b));
        CHECK(memcmp(sprout_mesh_positions(a), sprout_mesh_positions(b),
                     sizeof(double) * 3 * nv) == 0);
        CHECK(memcmp(sprout_mesh_elements(a), sprout_mesh_elements(b), sizeof(int) * 4 * ne) ==
              0);
        sprout_mesh_destroy(&b);
        CHECK_OK(ctx, sprout_mesh_sphere(ctx, 3.0, 5, &b));
        CHECK(memcmp(sprout_mesh_elements(a), sprout_mesh_elements(b), sizeof(int) * 4 * ne) ==
              0);
        double d = 0;
        for (int i = 0; i < 3 * nv; i++)
            d = fmax(d, fabs(sprout_mesh_positions(b)[i] - 3.0 * sprout_mesh_positions(a)[i]));
        CHECK_MSG(d < 1e-14 * 3.0 * 4, "radius scaling off by %g", d);
        sprout_mesh_destroy(&a);
        sprout_mesh_destroy(&b);
    }
}

static void expect_einval(sprout_ctx *ctx, int rc, sprout_mesh *m, const char *what)
{
    CHECK_MSG(rc == SPROUT_EINVAL, "%s: returned %d", what, rc);
    CHECK_MSG(sprout_errcode(ctx) == SPROUT_EINVAL, "%s: errcode %d", what,
              sprout_errcode(ctx));
    CHECK_MSG(sprout_errmsg(ctx)[0] != '\0', "%s: no message", what);
    CHECK_MSG(m == NULL, "%s: output not NULL", what);
    printf("  %-28s -> %s\n", what, sprout_errmsg(ctx));
}

static void test_bad_arguments(sprout_ctx *ctx)
{
    sprout_mesh *m = (sprout_mesh *)&m; /* must be reset to NULL */
    int rc;
    printf("bad arguments:\n");
    rc = sprout_mesh_sphere(ctx, 1.0, 0, &m);
    expect_einval(ctx, rc, m, "sphere resolution 0");
    CHECK(strstr(sprout_errmsg(ctx), "resolution") != NULL);
    m = (sprout_mesh *)&m;
    rc = sprout_mesh_sphere(ctx, 1.0, -3, &m);
    expect_einval(ctx, rc, m, "sphere resolution -3");
    m = (sprout_mesh *)&m;
    rc = sprout_mesh_sphere(ctx, -1.0, 4, &m);
    expect_einval(ctx, rc, m, "sphere radius -1");
    CHECK(strstr(sprout_errmsg(ctx), "radius") != NULL);
    m = (sprout_mesh *)&m;
    rc = sprout_mesh_sphere(ctx, 0.0, 4, &m);
    expect_einval(ctx, rc, m, "sphere radius 0");
    m = (sprout_mesh *)&m;
    rc = sprout_mesh_sphere(ctx, NAN, 4, &m);
    expect_einval(ctx, rc, m, "sphere radius NaN");
    m = (sprout_mesh *)&m;
    rc = sprout_mesh_sphere(ctx, 1.0, 100000, &m);
    expect_einval(ctx, rc, m, "sphere resolution 100000");
    m = (sprout_mesh *)&m;
    rc = sprout_mesh_cube(ctx, 1.0, 0, &m);
    expect_einval(ctx, rc, m, "cube divisions 0");
    m = (sprout_mesh *)&m;
    rc = sprout_mesh_cube(ctx, -2.0, 3, &m);
    expect_einval(ctx, rc, m, "cube semidiameter -2");
    m = (sprout_mesh *)&m;
    rc = sprout_mesh_cube(ctx, INFINITY, 3, &m);
    expect_einval(ctx, rc, m, "cube semidiameter inf");
    const double half[3] = {1, 1, 1}, badhalf[3] = {1, -1, 1};
    const int n[3] = {2, 2, 2}, badn[3] = {2, 0, 2};
    m = (sprout_mesh *)&m;
    rc = sprout_mesh_box(ctx, half, badn, &m);
    expect_einval(ctx, rc, m, "box divisions {2,0,2}");
    m = (sprout_mesh *)&m;
    rc = sprout_mesh_box(ctx, badhalf, n, &m);
    expect_einval(ctx, rc, m, "box half {1,-1,1}");
    m = (sprout_mesh *)&m;
    rc = sprout_mesh_box(ctx, NULL, n, &m); /* a NULL array is misuse, not a bad value */
    CHECK(rc == SPROUT_EMISUSE && m == NULL);
    const int hugen[3] = {100000, 100000, 100000};
    m = (sprout_mesh *)&m;
    rc = sprout_mesh_box(ctx, half, hugen, &m);
    expect_einval(ctx, rc, m, "box 1e5^3 cells");
    CHECK(sprout_mesh_sphere(ctx, 1.0, 4, NULL) == SPROUT_EMISUSE);
    /* a good call after a failure works */
    CHECK_OK(ctx, sprout_mesh_sphere(ctx, 1.0, 2, &m));
    sprout_mesh_destroy(&m);
}

int main(void)
{
    sprout_ctx *ctx;
    CHECK_OK(NULL, sprout_ctx_create(&ctx));
    test_cube_box(ctx);
    test_sphere(ctx);
    test_bad_arguments(ctx);
    sprout_ctx_destroy(&ctx);
    CHECK_DONE();
}

/*
 * test_p6.c: the 6-node prism (P6) against exact answers: a linear field's
 * gradient reproduced at every quadrature point of warped prisms, the
 * volume of a warped prism against its exact integral, the patch test
 * (uniform growth along two oblique polarisers reproduced exactly on an
 * irregular sheet), uniform isotropic and anisotropic growth exact to
 * round-off, no net rigid motion, the exact linear profile of diffusion,
 * validation of bad prisms, and refusal of refinement.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "check.h"
#include "elasticity.h"
#include "element.h"
#include "sprout.h"

static uint64_t rng = 0x9e3779b97f4a7c15ULL;
static double urand(void) /* xorshift64, seeded: runs repeat */
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

/* A sheet [0,L] x [0,W] x [0,T] of nx x ny cells, each cut into two
 * triangles, one prism per triangle; with jitter > 0 every vertex moves
 * (top and bottom independently: the prisms are warped), or, when flat,
 * only within the sheet's plane and keeping the sides y = 0, W flat. */
static sprout_mesh *sheet_flat(sprout_ctx *ctx, int nx, int ny, double jitter, int flat)
{
    double L = 2, W = 1, T = 0.3;
    int nb = (nx + 1) * (ny + 1), nv = 2 * nb, ne = 2 * nx * ny;
    double *x = malloc(3 * (size_t)nv * sizeof *x);
    int *c = malloc(6 * (size_t)ne * sizeof *c);
    for (int l = 0; l < 2; l++)
        for (int j = 0; j <= ny; j++)
            for (int i = 0; i <= nx; i++) {
                double *p = &x[3 * (l * nb + j * (nx + 1) + i)];
                p[0] = L * i / nx + jitter * L / nx * (urand() - 0.5);
                p[1] = W * j / ny + (flat && (j == 0 || j == ny) ? 0 : 1) * jitter * W / ny *
                                        (urand() - 0.5);
                p[2] = T * l + (flat ? 0 : 1) * jitter * T * (urand() - 0.5);
            }
    int e = 0;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            int a = j * (nx + 1) + i, b = a + 1, d = a + nx + 1, cc = d + 1;
            int t[2][3] = {{a, b, cc}, {a, cc, d}};
            if ((i + j) % 2)
                t[0][2] = d, t[1][0] = b; /* the other diagonal: (a b d), (b c d) */
            for (int k = 0; k < 2; k++, e++)
                for (int v = 0; v < 3; v++) {
                    c[6 * e + v] = t[k][v];
                    c[6 * e + 3 + v] = t[k][v] + nb;
                }
        }
    sprout_mesh *m;
    CHECK_OK(ctx, sprout_mesh_from_arrays(ctx, SPROUT_P6, nv, x, ne, c, &m));
    free(x);
    free(c);
    return m;
}

static sprout_mesh *sheet(sprout_ctx *ctx, int nx, int ny, double jitter)
{
    return sheet_flat(ctx, nx, ny, jitter, 0);
}

static void set_field(sprout_mesh *m, const char *name, double a, const double dir[3])
{
    int f = sprout_field_find(m, name);
    double *v = sprout_field_write(m, f);
    const double *x0 = sprout_mesh_initial_positions(m);
    for (int i = 0; i < sprout_mesh_num_vertices(m); i++)
        v[i] = dir ? dir[0] * x0[3 * i] + dir[1] * x0[3 * i + 1] + dir[2] * x0[3 * i + 2] : a;
}

static double max_abs(const double *v, size_t n)
{
    double mx = 0;
    for (size_t i = 0; i < n; i++)
        mx = fmax(mx, fabs(v[i]));
    return mx;
}

/* A linear field's gradient is exact at every point of a warped prism,
 * the weights are positive, and the mass of the unit function is the
 * volume. */
static void gradients(sprout_ctx *ctx)
{
    sprout_mesh *m = sheet(ctx, 4, 3, 0.5);
    const double Hx[9] = {0.3, -0.2, 0.5, 0.1, 0.7, -0.4, 0.25, 0.05, -0.6};
    int nv = sprout_mesh_num_vertices(m), ne = sprout_mesh_num_elements(m);
    double *u = malloc(3 * (size_t)nv * sizeof *u);
    const double *x = sprout_mesh_positions(m);
    for (int i = 0; i < nv; i++)
        for (int a = 0; a < 3; a++)
            u[3 * i + a] = 0.1 * a + Hx[3 * a] * x[3 * i] + Hx[3 * a + 1] * x[3 * i + 1] +
                           Hx[3 * a + 2] * x[3 * i + 2];
    double err = 0;
    for (int e = 0; e < ne; e++) {
        for (int q = 0; q < 6; q++) {
            double H[9];
            sp_elastic_gradient_at(m, NULL, e, q, u, H);
            for (int k = 0; k < 9; k++)
                err = fmax(err, fabs(H[k] - Hx[k]));
        }
        sp_elem_eval ev;
        CHECK(sp_element_eval(m, x, e, &ev) == 0);
        double W = 0, S = 0;
        for (int q = 0; q < 6; q++) {
            CHECK(ev.w[q] > 0);
            W += ev.w[q];
            double sn = 0;
            for (int a = 0; a < 6; a++)
                sn += ev.N[q][a];
            S += ev.w[q] * sn;
        }
        CHECK(fabs(W - sprout_mesh_element_volume(m, e)) <= 1e-15 * W);
        CHECK(fabs(S - W) <= 1e-14 * W);
        double qual = sprout_mesh_element_quality(m, e);
        CHECK(qual > 0 && qual <= 1);
    }
    printf("linear field: max gradient error at the points of warped prisms %.3e\n", err);
    CHECK(err <= 1e-13);
    free(u);
    sprout_mesh_destroy(&m);
}

/* One warped prism whose volume is known: bottom triangle (0,0,0), (1,0,0),
 * (0,1,0); top (0,0,1), (1,0,1+a), (0,1,1+b): the top is the plane
 * z = 1 + a x + b y over the triangle, volume 1/2 + (a + b)/6. The rule is
 * exact for det J (degree 1 in the triangle, 2 through the thickness).
 * Twisting the top against the bottom warps the side quads as well. */
static void prism_volume(sprout_ctx *ctx)
{
    double a = 0.3, b = -0.2;
    double x[18] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1 + a, 0, 1, 1 + b};
    int c[6] = {0, 1, 2, 3, 4, 5};
    sprout_mesh *m;
    CHECK_OK(ctx, sprout_mesh_from_arrays(ctx, SPROUT_P6, 6, x, 1, c, &m));
    double V = sprout_mesh_element_volume(m, 0), Vx = 0.5 + (a + b) / 6;
    printf("warped prism volume %.17g, exact %.17g\n", V, Vx);
    CHECK(fabs(V - Vx) <= 1e-15);
    double q = sprout_mesh_element_quality(m, 0);
    CHECK(q > 0 && q < 1);
    sprout_mesh_destroy(&m);
    /* a right prism over an equilateral triangle scores 1 */
    double h = sqrt(3.0) / 2;
    double y[18] = {0, 0, 0, 1, 0, 0, 0.5, h, 0, 0, 0, 1, 1, 0, 1, 0.5, h, 1};
    CHECK_OK(ctx, sprout_mesh_from_arrays(ctx, SPROUT_P6, 6, y, 1, c, &m));
    CHECK(fabs(sprout_mesh_element_quality(m, 0) - 1) < 1e-15);
    CHECK(fabs(sprout_mesh_element_volume(m, 0) - h / 2) < 1e-15);
    CHECK(sprout_mesh_num_vertices(m) == 6);
    double dlo, dhi;
    sprout_mesh_dihedral_range(m, &dlo, &dhi);
    CHECK(isnan(dlo) && isnan(dhi));
    for (int i = 0; i < 6; i++)
        CHECK(sprout_mesh_vertex_on_surface(m, i));
    sprout_mesh_destroy(&m);
}

/* Patch test: two oblique linear polarisers, uniform kpar, kpar2, kper;
 * every element's resultant growth equals the specified tensor. */
static void patch_test(sprout_ctx *ctx)
{
    sprout_mesh *m = sheet(ctx, 6, 4, 0.4);
    double d1[3] = {0.6, 0.8, 0}, d2[3] = {0.3, -0.1, 0.9};
    set_field(m, "POL", 0, d1);
    set_field(m, "POL2", 0, d2);
    set_field(m, "KPAR", 0.3, NULL);
    set_field(m, "KPAR2", 0.2, NULL);
    set_field(m, "KPER", -0.1, NULL);
    CHECK_OK(ctx, sprout_option_set(ctx, "growth_mode", "linear"));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "dt", 0.05));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "tolerance", 1e-13));
    CHECK_OK(ctx, sprout_step(ctx, m, NULL, NULL));
    int ne = sprout_mesh_num_elements(m);
    const double *G = sprout_mesh_output(m, SPROUT_OUT_SPECIFIED_GROWTH);
    const double *A = sprout_mesh_output(m, SPROUT_OUT_RESULTANT_GROWTH);
    double err = 0, gmax = max_abs(G, 9 * (size_t)ne);
    for (int i = 0; i < 9 * ne; i++)
        err = fmax(err, fabs(G[i] - A[i]));
    double rr = max_abs(sprout_mesh_output(m, SPROUT_OUT_RESIDUAL_RATE), 9 * (size_t)ne);
    double rs = max_abs(sprout_mesh_output(m, SPROUT_OUT_RESIDUAL_STRAIN), 9 * 6 * (size_t)ne);
    double vo = max_abs(sprout_mesh_output(m, SPROUT_OUT_VORTICITY), 3 * (size_t)ne);
    printf("P6 patch test: max |resultant - specified| / max|G| = %.3e, residual rate %.3e, "
           "residual strain at the points %.3e, vorticity %.3e\n",
           err / gmax, rr, rs, vo);
    CHECK(err <= 1e-10 * gmax);
    CHECK(rr <= 1e-10 * gmax);
    CHECK(rs <= 1e-10 * gmax * 0.05);
    CHECK(vo <= 1e-10 * gmax);
    const double *p = sprout_mesh_output(m, SPROUT_OUT_POLARITY);
    const double *q = sprout_mesh_output(m, SPROUT_OUT_POLARITY2);
    double perr = 0, qn = sqrt(0.3 * 0.3 + 0.1 * 0.1 + 0.9 * 0.9);
    /* q: d2 made orthogonal to d1 */
    double dd = 0.6 * 0.3 + 0.8 * -0.1, qv[3] = {0.3 - dd * 0.6, -0.1 - dd * 0.8, 0.9};
    qn = sqrt(qv[0] * qv[0] + qv[1] * qv[1] + qv[2] * qv[2]);
    for (int e = 0; e < ne; e++)
        for (int k = 0; k < 3; k++) {
            perr = fmax(perr, fabs(p[3 * e + k] - d1[k]));
            perr = fmax(perr, fabs(q[3 * e + k] - qv[k] / qn));
        }
    /* the outputs are kept in single precision (2^-24 relative rounding) */
    CHECK_MSG(perr <= 0x1p-24, "polarity frame error %g", perr);
    sprout_mesh_destroy(&m);
    CHECK_OK(ctx, sprout_option_set_number(ctx, "tolerance", 1e-8));
}

/* Uniform isotropic growth: a similarity about the fixed volume centroid,
 * zero residual, sizes e^{kT} (exponential) or (1 + k dt)^n (linear). */
static void uniform_growth(sprout_ctx *ctx, const char *mode, double dt)
{
    sprout_mesh *m = sheet(ctx, 5, 4, 0.4);
    double k = 0.8, T = 0.6;
    set_field(m, "KPAR", k, NULL);
    set_field(m, "KPAR2", k, NULL);
    set_field(m, "KPER", k, NULL);
    CHECK_OK(ctx, sprout_option_set(ctx, "growth_mode", mode));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "dt", dt));
    int n = (int)lround(T / dt), nv = sprout_mesh_num_vertices(m);
    int ne = sprout_mesh_num_elements(m);
    sprout_shape sh;
    CHECK_OK(ctx, sprout_mesh_shape(ctx, m, &sh));
    double c0[3] = {sh.centroid[0], sh.centroid[1], sh.centroid[2]}, maxr = 0;
    for (int s = 0; s < n; s++) {
        CHECK_OK(ctx, sprout_step(ctx, m, NULL, NULL));
        maxr = fmax(maxr, max_abs(sprout_mesh_output(m, SPROUT_OUT_RESIDUAL_RATE), 9 * (size_t)ne));
    }
    double scale = strcmp(mode, "linear") == 0 ? pow(1 + k * dt, n) : exp(k * T);
    const double *x = sprout_mesh_positions(m), *x0 = sprout_mesh_initial_positions(m);
    double err = 0;
    for (int i = 0; i < nv; i++)
        for (int j = 0; j < 3; j++)
            err = fmax(err, fabs(x[3 * i + j] - c0[j] - scale * (x0[3 * i + j] - c0[j])));
    printf("P6 uniform %-11s dt=%-4g: max |x - s x0| / s = %.3e, max residual rate %.3e\n", mode,
           dt, err / scale, maxr);
    CHECK_MSG(err <= 1e-9 * scale, "%s dt %g: error %g", mode, dt, err / scale);
    CHECK(maxr <= 1e-9);
    sprout_mesh_destroy(&m);
}

/* Uniform growth along two orthogonal linear polarisers: three
 * independent stretches e^{kT}; no rotation is added (the sheet's second
 * moments are anisotropic, but a pure stretch has zero vorticity). */
static void polarised_sheet(sprout_ctx *ctx)
{
    sprout_mesh *m = sheet(ctx, 5, 4, 0.4);
    double dx[3] = {1, 0, 0}, dy[3] = {0, 1, 0};
    double kpar = 0.9, kpar2 = 0.5, kper = 0.2, T = 0.5, dt = 0.1;
    set_field(m, "POL", 0, dx);
    set_field(m, "POL2", 0, dy);
    set_field(m, "KPAR", kpar, NULL);
    set_field(m, "KPAR2", kpar2, NULL);
    set_field(m, "KPER", kper, NULL);
    CHECK_OK(ctx, sprout_option_set(ctx, "growth_mode", "exponential"));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "dt", dt));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "tolerance", 1e-13));
    sprout_shape sh;
    CHECK_OK(ctx, sprout_mesh_shape(ctx, m, &sh));
    double c0[3] = {sh.centroid[0], sh.centroid[1], sh.centroid[2]};
    for (int s = 0; s < 5; s++)
        CHECK_OK(ctx, sprout_step(ctx, m, NULL, NULL));
    double sc[3] = {exp(kpar * T), exp(kpar2 * T), exp(kper * T)}, err = 0;
    const double *x = sprout_mesh_positions(m), *x0 = sprout_mesh_initial_positions(m);
    for (int i = 0; i < sprout_mesh_num_vertices(m); i++)
        for (int j = 0; j < 3; j++)
            err = fmax(err, fabs(x[3 * i + j] - c0[j] - sc[j] * (x0[3 * i + j] - c0[j])) / sc[j]);
    printf("P6 two polarisers: max |x - diag(e^kT) x0| = %.3e\n", err);
    CHECK(err <= 1e-9);
    sprout_mesh_destroy(&m);
    CHECK_OK(ctx, sprout_option_set_number(ctx, "tolerance", 1e-8));
}

/* Growth that varies across the sheet bends and strains it; the step adds
 * no net translation or rotation (volume means of u and of the vorticity
 * vanish). */
static void no_rigid_motion(sprout_ctx *ctx)
{
    sprout_mesh *m = sheet(ctx, 6, 3, 0.4);
    int nv = sprout_mesh_num_vertices(m), ne = sprout_mesh_num_elements(m);
    int f = sprout_field_find(m, "KPAR");
    double *v = sprout_field_write(m, f);
    const double *x0 = sprout_mesh_initial_positions(m);
    for (int i = 0; i < nv; i++)
        v[i] = 0.5 * x0[3 * i] * x0[3 * i] + 2 * x0[3 * i + 2] + 0.3 * x0[3 * i + 1];
    CHECK_OK(ctx, sprout_option_set(ctx, "growth_mode", "linear"));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "dt", 0.02));
    CHECK_OK(ctx, sprout_step(ctx, m, NULL, NULL));
    const double *u = sprout_mesh_output(m, SPROUT_OUT_DISPLACEMENT_RATE);
    /* sp_rigid_mean uses the current positions: put back the pre-step ones */
    double *saved = malloc(3 * (size_t)nv * sizeof *saved);
    memcpy(saved, m->x, 3 * (size_t)nv * sizeof *saved);
    for (int i = 0; i < 3 * nv; i++)
        m->x[i] -= 0.02 * u[i];
    double t[3], w[3], c[3];
    sp_rigid_mean(m, NULL, u, t, w, c);
    memcpy(m->x, saved, 3 * (size_t)nv * sizeof *saved);
    free(saved);
    double umax = max_abs(u, 3 * (size_t)nv);
    double vmax = max_abs(sprout_mesh_output(m, SPROUT_OUT_VORTICITY), 3 * (size_t)ne);
    printf("P6 no net motion: |mean u| %.2e |mean vorticity| %.2e (max |u| %.2e, max |w| %.2e)\n",
           fmax(fabs(t[0]), fmax(fabs(t[1]), fabs(t[2]))),
           fmax(fabs(w[0]), fmax(fabs(w[1]), fabs(w[2]))), umax, vmax);
    CHECK(umax > 1e-3 && vmax > 1e-3); /* the test means something */
    for (int k = 0; k < 3; k++) {
        CHECK(fabs(t[k]) <= 1e-12 * umax);
        CHECK(fabs(w[k]) <= 1e-12 * vmax);
    }
    sprout_mesh_destroy(&m);
}

/* Diffusion clamped to x/2 at the two ends of the sheet reaches the exact
 * linear profile (P6 reproduces it on warped prisms; the free surfaces are
 * planes along x, so zero flux holds for it). */
static void diffusion(sprout_ctx *ctx)
{
    sprout_mesh *m = sheet_flat(ctx, 8, 3, 0.5, 1);
    int nv = sprout_mesh_num_vertices(m), f;
    CHECK_OK(ctx, sprout_field_add(ctx, m, "A", &f));
    CHECK_OK(ctx, sprout_field_set_diffusion(ctx, m, f, 1.0));
    const double *x = sprout_mesh_positions(m);
    double lo = 1e9, hi = -1e9;
    for (int i = 0; i < nv; i++)
        lo = fmin(lo, x[3 * i]), hi = fmax(hi, x[3 * i]);
    double *v = sprout_field_write(m, f);
    int nclamp = 0;
    for (int i = 0; i < nv; i++) {
        /* clamp the end vertices at the exact values of the profile */
        if (x[3 * i] < lo + 0.15 || x[3 * i] > hi - 0.15) {
            v[i] = x[3 * i] / 2;
            CHECK_OK(ctx, sprout_field_clamp(ctx, m, f, i, 1));
            nclamp++;
        } else {
            v[i] = 0.5;
        }
    }
    CHECK(nclamp > 0 && nclamp < nv);
    CHECK_OK(ctx, sprout_option_set_number(ctx, "dt", 1e3));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "tolerance", 1e-13));
    for (int s = 0; s < 3; s++)
        CHECK_OK(ctx, sprout_step(ctx, m, NULL, NULL));
    const double *c = sprout_field_read(m, f);
    double err = 0;
    for (int i = 0; i < nv; i++)
        err = fmax(err, fabs(c[i] - x[3 * i] / 2));
    printf("P6 diffusion: max |c - x/2| = %.3e\n", err);
    CHECK(err <= 1e-9);
    sprout_mesh_destroy(&m);
    CHECK_OK(ctx, sprout_option_set_number(ctx, "tolerance", 1e-8));
}

/* Bad prisms are refused with the element named; refinement and elision
 * are refused before the step changes anything. */
static void refusals(sprout_ctx *ctx)
{
    double x[24] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1,
                    1, 1, 0, 1, 1, 1};
    int good[12] = {0, 1, 2, 3, 4, 5, 1, 6, 2, 4, 7, 5};
    sprout_mesh *m = NULL;
    CHECK_OK(ctx, sprout_mesh_from_arrays(ctx, SPROUT_P6, 8, x, 2, good, &m));
    CHECK(sprout_mesh_type(m) == SPROUT_P6);
    sprout_mesh_destroy(&m);
    /* bottom triangle turned the wrong way: inverted */
    int flip[6] = {0, 2, 1, 3, 5, 4};
    CHECK(sprout_mesh_from_arrays(ctx, SPROUT_P6, 6, x, 1, flip, &m) == SPROUT_EMESH);
    CHECK(strstr(sprout_errmsg(ctx), "prism 0") != NULL);
    /* top and bottom swapped: inverted */
    int swap[6] = {3, 4, 5, 0, 1, 2};
    CHECK(sprout_mesh_from_arrays(ctx, SPROUT_P6, 6, x, 1, swap, &m) == SPROUT_EMESH);
    /* a top vertex dragged below the bottom: a node's Jacobian is negative */
    double y[18] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0, -0.5, 0, 1, 1};
    int one[6] = {0, 1, 2, 3, 4, 5};
    CHECK(sprout_mesh_from_arrays(ctx, SPROUT_P6, 6, y, 1, one, &m) == SPROUT_EMESH);
    /* the same prism twice: overlap */
    int twice[12] = {0, 1, 2, 3, 4, 5, 0, 1, 2, 3, 4, 5};
    CHECK(sprout_mesh_from_arrays(ctx, SPROUT_P6, 6, x, 2, twice, &m) == SPROUT_EMESH);
    CHECK(strstr(sprout_errmsg(ctx), "overlap") != NULL);
    /* the second prism folded back onto the first across their shared quad */
    double z[24] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1,
                    0.2, 0.2, 0, 0.2, 0.2, 1};
    int fold[12] = {0, 1, 2, 3, 4, 5, 2, 1, 6, 5, 4, 7};
    CHECK(sprout_mesh_from_arrays(ctx, SPROUT_P6, 8, z, 2, fold, &m) == SPROUT_EMESH);
    /* two prisms touching along an edge only */
    double w[30] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1,
                    -1, 0, 0, 0, -1, 0, -1, 0, 1, 0, -1, 1};
    int edge[12] = {0, 1, 2, 3, 4, 5, 0, 6, 7, 3, 8, 9};
    CHECK(sprout_mesh_from_arrays(ctx, SPROUT_P6, 10, w, 2, edge, &m) == SPROUT_EMESH);
    CHECK(strstr(sprout_errmsg(ctx), "not a solid") != NULL);
    /* an unused vertex */
    CHECK(sprout_mesh_from_arrays(ctx, SPROUT_P6, 8, x, 1, good, &m) == SPROUT_EMESH);
    CHECK(strstr(sprout_errmsg(ctx), "belongs to no element") != NULL);
    /* refine / elide on a prism mesh: refused before anything moves */
    m = sheet(ctx, 3, 2, 0.2);
    set_field(m, "KPAR", 0.5, NULL);
    size_t nx = 3 * (size_t)sprout_mesh_num_vertices(m);
    double *before = malloc(nx * sizeof *before);
    memcpy(before, sprout_mesh_positions(m), nx * sizeof *before);
    CHECK_OK(ctx, sprout_option_set_number(ctx, "refine", 1));
    CHECK(sprout_step(ctx, m, NULL, NULL) == SPROUT_EINVAL);
    CHECK(strstr(sprout_errmsg(ctx), "only tetrahedral meshes can be refined") != NULL);
    CHECK(memcmp(before, sprout_mesh_positions(m), nx * sizeof *before) == 0);
    CHECK(sprout_mesh_step_number(m) == 0);
    CHECK_OK(ctx, sprout_option_set_number(ctx, "refine", 0));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "elide", 1));
    CHECK(sprout_step(ctx, m, NULL, NULL) == SPROUT_EINVAL);
    CHECK(strstr(sprout_errmsg(ctx), "elided") != NULL);
    CHECK_OK(ctx, sprout_option_set_number(ctx, "elide", 0));
    int ns;
    CHECK(sprout_mesh_refine(ctx, m, &ns) == SPROUT_EINVAL);
    /* an inverting step is refused and leaves the mesh as it was */
    /* linear mode: eps* = -1.5 I, x -> -0.5 x */
    CHECK_OK(ctx, sprout_option_set_number(ctx, "dt", 1));
    CHECK_OK(ctx, sprout_option_set(ctx, "growth_mode", "linear"));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "max_step_growth", 100));
    set_field(m, "KPAR", -1.5, NULL);
    set_field(m, "KPAR2", -1.5, NULL);
    set_field(m, "KPER", -1.5, NULL);
    int rc = sprout_step(ctx, m, NULL, NULL);
    printf("P6 huge step: rc %d (%s)\n", rc, sprout_errmsg(ctx));
    CHECK(rc == SPROUT_EINVERT);
    CHECK(memcmp(before, sprout_mesh_positions(m), nx * sizeof *before) == 0);
    CHECK(sprout_mesh_step_number(m) == 0);
    CHECK_OK(ctx, sprout_option_set_number(ctx, "max_step_growth", 0.5));
    free(before);
    sprout_mesh_destroy(&m);
}

/* The generators: counts, exact volumes (the disc's triangles tile the
 * 6n-gon inscribed in its rim), valid prisms; the perturbation is the
 * splitmix64 stream (its first output for seed 0 is the published
 * 0xe220a8397b1dcdaf), the same for the same seed, bounded by the
 * amplitude; uniform growth of a perturbed disc stays exact. */
static void generators(sprout_ctx *ctx)
{
    sprout_mesh *m, *p, *p2;
    CHECK_OK(ctx, sprout_mesh_sheet(ctx, 3, 2, 0.25, 6, 4, &m));
    CHECK(sprout_mesh_type(m) == SPROUT_P6);
    CHECK(sprout_mesh_num_vertices(m) == 2 * 7 * 5 && sprout_mesh_num_elements(m) == 48);
    double V = 0;
    for (int e = 0; e < sprout_mesh_num_elements(m); e++)
        V += sprout_mesh_element_volume(m, e);
    CHECK(fabs(V - 3 * 2 * 0.25) < 1e-14);
    sprout_shape sh;
    CHECK_OK(ctx, sprout_mesh_shape(ctx, m, &sh));
    CHECK(fabs(sh.volume - 1.5) < 1e-14 && fabs(sh.area - 2 * (6 + 0.25 * 5)) < 1e-13);
    CHECK(fabs(sh.extent[0] - 3) < 1e-15 && fabs(sh.extent[2] - 0.25) < 1e-15);
    sprout_mesh_destroy(&m);
    int n = 5;
    double R = 1.5, T = 0.2;
    CHECK_OK(ctx, sprout_mesh_disc(ctx, R, T, n, &m));
    int nv = sprout_mesh_num_vertices(m), ne = sprout_mesh_num_elements(m);
    CHECK(nv == 2 * (1 + 3 * n * (n + 1)) && ne == 6 * n * n);
    V = 0;
    double qmin = 1;
    for (int e = 0; e < ne; e++) {
        V += sprout_mesh_element_volume(m, e);
        qmin = fmin(qmin, sprout_mesh_element_quality(m, e));
    }
    double Vx = 0.5 * 6 * n * R * R * sin(2 * M_PI / (6 * n)) * T;
    printf("disc resolution %d: %d prisms, volume %.15g (6n-gon x thickness %.15g), min quality "
           "%.3f\n", n, ne, V, Vx, qmin);
    CHECK(fabs(V - Vx) < 1e-13);
    CHECK(qmin > 0.5);
    CHECK(sprout_mesh_disc(ctx, R, T, 0, &p) == SPROUT_EINVAL && p == NULL);
    CHECK(sprout_mesh_disc(ctx, R, -T, 2, &p) == SPROUT_EINVAL);
    CHECK(sprout_mesh_sheet(ctx, 1, 1, 0.1, 0, 1, &p) == SPROUT_EINVAL);
    /* the perturbation */
    double amp = 0.01;
    CHECK_OK(ctx, sprout_mesh_perturb(ctx, m, amp, 0, &p));
    CHECK_OK(ctx, sprout_mesh_perturb(ctx, m, amp, 0, &p2));
    const double *x = sprout_mesh_positions(m), *y = sprout_mesh_positions(p);
    CHECK(memcmp(y, sprout_mesh_positions(p2), 3 * (size_t)nv * sizeof *y) == 0);
    double first = amp * (2 * ((double)(0xe220a8397b1dcdafULL >> 11) * 0x1p-53) - 1);
    CHECK(y[0] - x[0] == first);
    double dmax = 0;
    for (int i = 0; i < 3 * nv; i++)
        dmax = fmax(dmax, fabs(y[i] - x[i]));
    CHECK(dmax <= amp && dmax > 0.9 * amp);
    CHECK(memcmp(sprout_mesh_elements(p), sprout_mesh_elements(m), 6 * (size_t)ne * sizeof(int)) == 0);
    sprout_mesh_destroy(&p2);
    CHECK_OK(ctx, sprout_mesh_perturb(ctx, m, amp, 1, &p2));
    CHECK(memcmp(y, sprout_mesh_positions(p2), 3 * (size_t)nv * sizeof *y) != 0);
    sprout_mesh_destroy(&p2);
    /* an amplitude beyond the thickness inverts a prism: refused */
    CHECK(sprout_mesh_perturb(ctx, m, 2 * T, 7, &p2) == SPROUT_EMESH && p2 == NULL);
    CHECK(strstr(sprout_errmsg(ctx), "perturb (amplitude") != NULL);
    CHECK(sprout_mesh_perturb(ctx, m, -1, 7, &p2) == SPROUT_EINVAL);
    /* uniform growth of the perturbed disc: a similarity */
    set_field(p, "KPAR", 0.5, NULL);
    set_field(p, "KPAR2", 0.5, NULL);
    set_field(p, "KPER", 0.5, NULL);
    CHECK_OK(ctx, sprout_option_set(ctx, "growth_mode", "exponential"));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "dt", 0.2));
    CHECK_OK(ctx, sprout_mesh_shape(ctx, p, &sh));
    double c0[3] = {sh.centroid[0], sh.centroid[1], sh.centroid[2]}, err = 0;
    for (int s = 0; s < 3; s++)
        CHECK_OK(ctx, sprout_step(ctx, p, NULL, NULL));
    const double *xp = sprout_mesh_positions(p), *x0 = sprout_mesh_initial_positions(p);
    double sc = exp(0.5 * 0.6);
    for (int i = 0; i < nv; i++)
        for (int j = 0; j < 3; j++)
            err = fmax(err, fabs(xp[3 * i + j] - c0[j] - sc * (x0[3 * i + j] - c0[j])) / sc);
    printf("perturbed disc, uniform growth: max |x - s x0| / s = %.3e\n", err);
    CHECK(err < 1e-9);
    sprout_mesh_destroy(&p);
    sprout_mesh_destroy(&m);
    /* extrusion of a bent surface: two triangles folded along their edge */
    double X[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0.3};
    int TRI[6] = {0, 1, 2, 1, 3, 2};
    CHECK_OK(ctx, sprout_mesh_extrude(ctx, 4, X, 2, TRI, 0.1, &m));
    CHECK(sprout_mesh_num_vertices(m) == 8 && sprout_mesh_num_elements(m) == 2);
    const double *xe = sprout_mesh_positions(m);
    for (int i = 0; i < 4; i++) {
        double d = 0;
        for (int k = 0; k < 3; k++)
            d += (xe[3 * (4 + i) + k] - xe[3 * i + k]) * (xe[3 * (4 + i) + k] - xe[3 * i + k]);
        CHECK(fabs(sqrt(d) - 0.1) < 1e-15);
    }
    sprout_mesh_destroy(&m);
    int BAD[6] = {0, 1, 2, 1, 3, 7};
    CHECK(sprout_mesh_extrude(ctx, 4, X, 2, BAD, 0.1, &m) == SPROUT_EMESH);
    /* triangles turned inconsistently: the shared edge's prisms overlap */
    int FLIP[6] = {0, 1, 2, 1, 2, 3};
    CHECK(sprout_mesh_extrude(ctx, 4, X, 2, FLIP, 0.1, &m) != SPROUT_OK);
}

/* The .vtu: VTK_WEDGE (13) cells, each listed as VTK orders a wedge (the
 * normal of (0, 1, 2) by the right-hand rule points away from (3, 4, 5):
 * the opposite of sprout's own turn), the same two triangles. */
static void vtu_wedges(sprout_ctx *ctx)
{
    sprout_mesh *m0, *m;
    CHECK_OK(ctx, sprout_mesh_disc(ctx, 1, 0.1, 3, &m0));
    CHECK_OK(ctx, sprout_mesh_perturb(ctx, m0, 0.02, 5, &m));
    sprout_mesh_destroy(&m0);
    const char *path = "test_p6_disc.vtu";
    CHECK_OK(ctx, sprout_option_set(ctx, "output_format", "ascii"));
    CHECK_OK(ctx, sprout_write_vtu(ctx, m, path));
    CHECK_OK(ctx, sprout_option_set(ctx, "output_format", "binary"));
    FILE *f = fopen(path, "rb");
    CHECK(f != NULL);
    static char buf[1 << 20];
    size_t len = f ? fread(buf, 1, sizeof buf - 1, f) : 0;
    if (f)
        fclose(f);
    buf[len] = 0;
    int ne = sprout_mesh_num_elements(m), bad = 0, nread = 0;
    const int *c = sprout_mesh_elements(m);
    const double *x = sprout_mesh_positions(m);
    char *pc = strstr(buf, "Name=\"connectivity\""), *pt = strstr(buf, "Name=\"types\"");
    CHECK(pc && pt);
    if (pc && pt) {
        pc = strchr(pc, '>') + 1;
        pt = strchr(pt, '>') + 1;
        for (int e = 0; e < ne; e++) {
            long w[6];
            for (int k = 0; k < 6; k++)
                w[k] = strtol(pc, &pc, 10);
            long type = strtol(pt, &pt, 10);
            nread++;
            bad += type != 13;
            /* the same bottom and top vertex pairs, the turn reversed */
            const int *ce = &c[6 * e];
            int same = w[0] == ce[0] && w[1] == ce[2] && w[2] == ce[1] && w[3] == ce[3] &&
                       w[4] == ce[5] && w[5] == ce[4];
            double u[3], v[3], d[3];
            for (int k = 0; k < 3; k++) {
                u[k] = x[3 * w[1] + k] - x[3 * w[0] + k];
                v[k] = x[3 * w[2] + k] - x[3 * w[0] + k];
                d[k] = (x[3 * w[3] + k] + x[3 * w[4] + k] + x[3 * w[5] + k] - x[3 * w[0] + k] -
                        x[3 * w[1] + k] - x[3 * w[2] + k]) / 3;
            }
            double nd = (u[1] * v[2] - u[2] * v[1]) * d[0] + (u[2] * v[0] - u[0] * v[2]) * d[1] +
                        (u[0] * v[1] - u[1] * v[0]) * d[2];
            bad += !same || !(nd < 0);
        }
    }
    printf("vtu: %d wedges read back, %d not in VTK's order\n", nread, bad);
    CHECK(nread == ne && bad == 0);
    /* read back: the wedges turned back to sprout's order, the same prisms */
    sprout_mesh *r = NULL;
    CHECK_OK(ctx, sprout_read_vtu(ctx, path, &r));
    CHECK(sprout_mesh_type(r) == SPROUT_P6 && sprout_mesh_num_elements(r) == ne);
    CHECK(memcmp(sprout_mesh_elements(r), c, 6 * (size_t)ne * sizeof *c) == 0);
    sprout_mesh_destroy(&r);
    remove(path);
    sprout_mesh_destroy(&m);
}

/* .msh: prisms written as Gmsh element type 6 and read back exactly
 * (positions to the bit, elements, sets); a file mixing tetrahedra and
 * prisms is refused. */
static void msh_prisms(sprout_ctx *ctx)
{
    sprout_mesh *m0, *m, *r = NULL;
    CHECK_OK(ctx, sprout_mesh_sheet(ctx, 2, 1, 0.2, 4, 2, &m0));
    CHECK_OK(ctx, sprout_mesh_perturb(ctx, m0, 0.01, 9, &m));
    sprout_mesh_destroy(&m0);
    const char *path = "test_p6_sheet.msh";
    CHECK_OK(ctx, sprout_write_msh(ctx, m, path));
    CHECK_OK(ctx, sprout_mesh_read_msh(ctx, path, &r));
    int nv = sprout_mesh_num_vertices(m), ne = sprout_mesh_num_elements(m);
    CHECK(sprout_mesh_type(r) == SPROUT_P6);
    CHECK(sprout_mesh_num_vertices(r) == nv && sprout_mesh_num_elements(r) == ne);
    CHECK(memcmp(sprout_mesh_positions(r), sprout_mesh_positions(m), 3 * (size_t)nv * sizeof(double)) == 0);
    CHECK(memcmp(sprout_mesh_elements(r), sprout_mesh_elements(m), 6 * (size_t)ne * sizeof(int)) == 0);
    sprout_mesh_destroy(&r);
    FILE *f = fopen(path, "rb");
    static char buf[1 << 16];
    size_t len = f ? fread(buf, 1, sizeof buf - 1, f) : 0;
    if (f)
        fclose(f);
    buf[len] = 0;
    CHECK(strstr(buf, " 6 2 0 1 ") != NULL);
    /* one tetrahedron more: mixed */
    char *end = strstr(buf, "$EndElements");
    CHECK(end != NULL);
    if (end) {
        char *cnt = strstr(buf, "$Elements\n") + strlen("$Elements\n");
        long nel = strtol(cnt, NULL, 10);
        char head[64];
        snprintf(head, sizeof head, "$Elements\n%ld\n", nel + 1);
        char *body = strchr(cnt, '\n') + 1;
        f = fopen(path, "wb");
        fwrite(buf, 1, (size_t)(cnt - buf) - strlen("$Elements\n"), f);
        fputs(head, f);
        fwrite(body, 1, (size_t)(end - body), f);
        fprintf(f, "%ld 4 2 0 1 1 2 6 16\n$EndElements\n", nel + 1);
        fclose(f);
        CHECK(sprout_mesh_read_msh(ctx, path, &r) == SPROUT_EMESH && r == NULL);
        printf("mixed .msh: %s\n", sprout_errmsg(ctx));
        CHECK(strstr(sprout_errmsg(ctx), "all tetrahedra or all prisms") != NULL);
    }
    remove(path);
    sprout_mesh_destroy(&m);
}

/* The solver paths (fresh Cholesky, CG on a stale Cholesky factor, CG on
 * AMG) on prisms: non-uniform growth over several steps, the same
 * positions to the solve tolerance. */
static void solver_paths(sprout_ctx *ctx)
{
    const char *solver[3] = {"direct", "stale", "stale"};
    const char *pc[3] = {"cholesky", "cholesky", "amg"};
    double *ref = NULL, worst = 0;
    size_t n = 0;
    CHECK_OK(ctx, sprout_option_set(ctx, "growth_mode", "exponential"));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "dt", 0.05));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "tolerance", 1e-12));
    for (int p = 0; p < 3; p++) {
        CHECK_OK(ctx, sprout_option_set(ctx, "solver", solver[p]));
        CHECK_OK(ctx, sprout_option_set(ctx, "preconditioner", pc[p]));
        sprout_mesh *m0, *m;
        CHECK_OK(ctx, sprout_mesh_disc(ctx, 1, 0.1, 6, &m0));
        CHECK_OK(ctx, sprout_mesh_perturb(ctx, m0, 0.01, 3, &m));
        sprout_mesh_destroy(&m0);
        int nv = sprout_mesh_num_vertices(m);
        const double *x0 = sprout_mesh_initial_positions(m);
        double *v = sprout_field_write(m, sprout_field_find(m, "KPAR"));
        for (int i = 0; i < nv; i++)
            v[i] = 0.5 + x0[3 * i] + 3 * x0[3 * i + 2];
        for (int s = 0; s < 4; s++)
            CHECK_OK(ctx, sprout_step(ctx, m, NULL, NULL));
        n = 3 * (size_t)nv;
        const double *x = sprout_mesh_positions(m);
        if (!ref) {
            ref = malloc(n * sizeof *ref);
            memcpy(ref, x, n * sizeof *ref);
        } else {
            for (size_t i = 0; i < n; i++)
                worst = fmax(worst, fabs(x[i] - ref[i]));
        }
        sprout_mesh_destroy(&m);
    }
    printf("P6 solver paths (direct, stale Cholesky, AMG): max position difference %.3e\n", worst);
    CHECK(worst < 1e-9);
    free(ref);
    CHECK_OK(ctx, sprout_option_set(ctx, "solver", "stale"));
    CHECK_OK(ctx, sprout_option_set(ctx, "preconditioner", "auto"));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "tolerance", 1e-8));
}

/* max over vertices of |d - (t + w x (x - c))| for the least-squares rigid
 * motion (t, w) fitted to d (6 x 6 normal equations, Gauss with pivoting) */
static double minus_rigid_max(int nv, const double *x, const double *d)
{
    double c[3] = {0, 0, 0}, A[6][7] = {{0}};
    for (int i = 0; i < nv; i++)
        for (int k = 0; k < 3; k++)
            c[k] += x[3 * i + k] / nv;
    for (int i = 0; i < nv; i++) {
        double r[3] = {x[3 * i] - c[0], x[3 * i + 1] - c[1], x[3 * i + 2] - c[2]};
        /* rows of the 3 x 6 map (t, w) -> t + w x r */
        double B[3][6] = {{1, 0, 0, 0, r[2], -r[1]}, {0, 1, 0, -r[2], 0, r[0]},
                          {0, 0, 1, r[1], -r[0], 0}};
        for (int a = 0; a < 6; a++) {
            for (int b = 0; b < 6; b++)
                for (int k = 0; k < 3; k++)
                    A[a][b] += B[k][a] * B[k][b];
            for (int k = 0; k < 3; k++)
                A[a][6] += B[k][a] * d[3 * i + k];
        }
    }
    for (int col = 0; col < 6; col++) {
        int piv = col;
        for (int r = col + 1; r < 6; r++)
            if (fabs(A[r][col]) > fabs(A[piv][col]))
                piv = r;
        for (int k = 0; k < 7; k++) {
            double t = A[col][k];
            A[col][k] = A[piv][k];
            A[piv][k] = t;
        }
        for (int r = 0; r < 6; r++)
            if (r != col) {
                double f = A[r][col] / A[col][col];
                for (int k = 0; k < 7; k++)
                    A[r][k] -= f * A[col][k];
            }
    }
    double p[6], err = 0;
    for (int a = 0; a < 6; a++)
        p[a] = A[a][6] / A[a][a];
    for (int i = 0; i < nv; i++) {
        double r[3] = {x[3 * i] - c[0], x[3 * i + 1] - c[1], x[3 * i + 2] - c[2]};
        double rig[3] = {p[0] + p[4] * r[2] - p[5] * r[1], p[1] + p[5] * r[0] - p[3] * r[2],
                         p[2] + p[3] * r[1] - p[4] * r[0]};
        for (int k = 0; k < 3; k++)
            err = fmax(err, fabs(d[3 * i + k] - rig[k]));
    }
    return err;
}

/* Convergence: isotropic growth at rate g = a + b x is compatible (a
 * linear conformal factor), so the exact displacement rate of a free body
 * of any shape is, up to a rigid motion, the infinitesimal conformal map
 *   u = (a x + b (x^2 - y^2 - z^2)/2, b x y, b x z),
 * quadratic, which the prisms approximate with error O(h^2) at the nodes. Sheets of
 * n x n/2 cells and thickness 2/n (the aspect ratio of the prisms fixed). */
static void convergence(sprout_ctx *ctx)
{
    double a = 0.5, b = 1.0, dt = 1e-3, prev = 0, order = 0;
    CHECK_OK(ctx, sprout_option_set(ctx, "growth_mode", "linear"));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "dt", dt));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "tolerance", 1e-12));
    for (int n = 4; n <= 64; n *= 2) {
        sprout_mesh *m;
        CHECK_OK(ctx, sprout_mesh_sheet(ctx, 2, 1, 2.0 / n, n, n / 2, &m));
        int nv = sprout_mesh_num_vertices(m);
        const double *x0 = sprout_mesh_initial_positions(m);
        const char *K[3] = {"KPAR", "KPAR2", "KPER"};
        for (int k = 0; k < 3; k++) {
            double *v = sprout_field_write(m, sprout_field_find(m, K[k]));
            for (int i = 0; i < nv; i++)
                v[i] = a + b * x0[3 * i];
        }
        CHECK_OK(ctx, sprout_step(ctx, m, NULL, NULL));
        const double *u = sprout_mesh_output(m, SPROUT_OUT_DISPLACEMENT_RATE);
        double *d = malloc(3 * (size_t)nv * sizeof *d), umax = 0;
        for (int i = 0; i < nv; i++) {
            const double *p = &x0[3 * i];
            double ue[3] = {a * p[0] + 0.5 * b * (p[0] * p[0] - p[1] * p[1] - p[2] * p[2]),
                            a * p[1] + b * p[0] * p[1], a * p[2] + b * p[0] * p[2]};
            for (int k = 0; k < 3; k++) {
                d[3 * i + k] = u[3 * i + k] - ue[k];
                umax = fmax(umax, fabs(ue[k]));
            }
        }
        double err = minus_rigid_max(nv, x0, d) / umax;
        if (prev > 0)
            order = log2(prev / err);
        printf("convergence: %2d x %2d cells, thickness %.4f: max |u - u_exact| / max |u| = "
               "%.3e%s", n, n / 2, 2.0 / n, err, prev > 0 ? "" : "\n");
        if (prev > 0)
            printf(", order %.2f\n", order);
        prev = err;
        free(d);
        sprout_mesh_destroy(&m);
    }
    /* measured: orders 1.26, 1.44, 1.58, 1.67 (1.73 at 128 x 64), the
     * error falling 62x from 4 x 2 to 64 x 32: second order approached
     * from below */
    CHECK_MSG(order > 1.6, "observed order %.2f", order);
    CHECK(prev < 2e-3);
    CHECK_OK(ctx, sprout_option_set_number(ctx, "tolerance", 1e-8));
}

int main(void)
{
    sprout_ctx *ctx;
    CHECK_OK(NULL, sprout_ctx_create(&ctx));
    gradients(ctx);
    prism_volume(ctx);
    patch_test(ctx);
    uniform_growth(ctx, "exponential", 0.1);
    uniform_growth(ctx, "exponential", 0.3);
    uniform_growth(ctx, "linear", 0.1);
    polarised_sheet(ctx);
    no_rigid_motion(ctx);
    diffusion(ctx);
    refusals(ctx);
    generators(ctx);
    vtu_wedges(ctx);
    msh_prisms(ctx);
    convergence(ctx);
    solver_paths(ctx);
    sprout_ctx_destroy(&ctx);
    CHECK_DONE();
}

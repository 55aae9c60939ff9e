/*
 * test_step.c: the growth step against exact answers (the exact solutions of docs/formulation-notes.md):
 * patch test on an irregular mesh, uniform isotropic growth of a sphere and
 * a cube (exponential: e^{kT} whatever dt; linear: (1 + k dt)^{T/dt}),
 * uniform anisotropic growth along one and two linear polarisers, no net
 * rigid motion added by a step, and refusal of bad steps.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "check.h"
#include "elasticity.h"
#include "growth.h"
#include "element.h"
#include "sprout.h"

static uint64_t rng = 88172645463325252ULL;
static double urand(void) /* xorshift64, seeded: runs repeat */
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

/* An irregular cube: interior vertices of a 4^3 cube jittered. */
static sprout_mesh *irregular_cube(sprout_ctx *ctx)
{
    sprout_mesh *m;
    CHECK_OK(ctx, sprout_mesh_cube(ctx, 1.0, 4, &m));
    int nv = sprout_mesh_num_vertices(m);
    double *x = malloc(3 * (size_t)nv * sizeof *x);
    memcpy(x, sprout_mesh_positions(m), 3 * (size_t)nv * sizeof *x);
    for (int i = 0; i < nv; i++)
        if (!sprout_mesh_vertex_on_surface(m, i))
            for (int k = 0; k < 3; k++)
                x[3 * i + k] += 0.15 * (urand() - 0.5);
    int ne = sprout_mesh_num_elements(m);
    sprout_mesh *r;
    CHECK_OK(ctx, sprout_mesh_from_arrays(ctx, SPROUT_T4, nv, x, ne, sprout_mesh_elements(m), &r));
    free(x);
    sprout_mesh_destroy(&m);
    return r;
}

static void set_field(sprout_mesh *m, const char *name, double a, const double dir[3])
{
    int f = sprout_field_find(m, name);
    double *v = sprout_field_write(m, f);
    const double *x0 = sprout_mesh_initial_positions(m);
    for (int i = 0; i < sprout_mesh_num_vertices(m); i++)
        v[i] = dir ? dir[0] * x0[3 * i] + dir[1] * x0[3 * i + 1] + dir[2] * x0[3 * i + 2] : a;
}

static double max_resid_rate(const sprout_mesh *m)
{
    const double *R = sprout_mesh_output(m, SPROUT_OUT_RESIDUAL_RATE);
    double mx = 0;
    for (int i = 0; i < 9 * sprout_mesh_num_elements(m); i++)
        mx = fabs(R[i]) > mx ? fabs(R[i]) : mx;
    return mx;
}

/* Patch test: two oblique linear polarisers, uniform kpar, kpar2, kper;
 * every element's resultant growth equals the specified tensor. */
static void patch_test(sprout_ctx *ctx)
{
    sprout_mesh *m = irregular_cube(ctx);
    double d1[3] = {0.6, 0.8, 0}, d2[3] = {0.3, -0.1, 0.9};
    set_field(m, "POL", 0, d1);
    set_field(m, "POL2", 0, d2);
    set_field(m, "KPAR", 0.3, NULL);
    set_field(m, "KPAR2", 0.2, NULL);
    set_field(m, "KPER", -0.1, NULL);
    sprout_option_set(ctx, "growth_mode", "linear");
    sprout_option_set_number(ctx, "dt", 0.05);
    CHECK_OK(ctx, sprout_step(ctx, m, NULL, NULL));
    const double *G = sprout_mesh_output(m, SPROUT_OUT_SPECIFIED_GROWTH);
    const double *A = sprout_mesh_output(m, SPROUT_OUT_RESULTANT_GROWTH);
    double err = 0, gmax = 0;
    for (int i = 0; i < 9 * sprout_mesh_num_elements(m); i++) {
        err = fmax(err, fabs(G[i] - A[i]));
        gmax = fmax(gmax, fabs(G[i]));
    }
    printf("patch test: max |resultant - specified| / max|G| = %.3e, max residual rate %.3e\n",
           err / gmax, max_resid_rate(m));
    CHECK(err <= 1e-10 * gmax);
    CHECK(max_resid_rate(m) <= 1e-10 * gmax);
    /* the frame: p along d1 in every element */
    const double *p = sprout_mesh_output(m, SPROUT_OUT_POLARITY);
    /* (outputs are kept in single precision: its rounding, 2^-24 relative) */
    CHECK(fabs(p[0] - 0.6) <= 0x1p-24 && fabs(p[1] - 0.8) <= 0x1p-24);
    sprout_mesh_destroy(&m);
}

/* Uniform isotropic growth: a similarity, zero residual, exact sizes. */
static void uniform_growth(sprout_ctx *ctx, int sphere, const char *mode, double dt)
{
    sprout_mesh *m;
    if (sphere)
        CHECK_OK(ctx, sprout_mesh_sphere(ctx, 1.0, 4, &m));
    else
        m = irregular_cube(ctx);
    double k = 0.8, T = 0.6;
    set_field(m, "KPAR", k, NULL);
    set_field(m, "KPAR2", k, NULL);
    set_field(m, "KPER", k, NULL);
    CHECK_OK(ctx, sprout_option_set(ctx, "growth_mode", mode));
    CHECK_OK(ctx, sprout_option_set_number(ctx, "dt", dt));
    int n = (int)lround(T / dt);
    /* the step keeps the volume centroid fixed */
    int nv = sprout_mesh_num_vertices(m);
    const double *x0 = sprout_mesh_initial_positions(m);
    sprout_shape sh;
    CHECK_OK(ctx, sprout_mesh_shape(ctx, m, &sh));
    const double *c0 = sh.centroid;
    double maxr = 0;
    for (int s = 0; s < n; s++) {
        CHECK_OK(ctx, sprout_step(ctx, m, NULL, NULL));
        maxr = fmax(maxr, max_resid_rate(m));
    }
    double scale = strcmp(mode, "linear") == 0 ? pow(1 + k * dt, n) : exp(k * T);
    const double *x = sprout_mesh_positions(m);
    double err = 0;
    for (int i = 0; i < nv; i++)
        for (int j = 0; j < 3; j++)
            err = fmax(err, fabs(x[3 * i + j] - c0[j] - scale * (x0[3 * i + j] - c0[j])));
    printf("uniform %s %-11s dt=%-4g: max |x - s x0| / s = %.3e, max residual rate %.3e\n",
           sphere ? "sphere" : "cube  ", mode, dt, err / scale, maxr);
    CHECK_MSG(err <= 1e-9 * scale, "%s %s dt %g: error %g", sphere ? "sphere" : "cube", mode, dt,
              err / scale);
    CHECK(maxr <= 1e-9);
    sprout_mesh_destroy(&m);
}

/* Uniform growth along linear polarisers on a box: independent stretches.
 * The answer is exact up to the solve: with the default tolerance (1e-8
 * relative residual) the stretch and residual errors stay below 1e-6, with
 * tolerance 1e-12 below 1e-9. */
static void polarised_block(sprout_ctx *ctx, int two, double tol)
{
    sprout_option_set_number(ctx, "tolerance", tol);
    sprout_mesh *m = irregular_cube(ctx);
    double dx[3] = {1, 0, 0}, dy[3] = {0, 1, 0};
    double kpar = 0.9, kpar2 = two ? 0.5 : 0, kper = two ? 0.2 : 0, T = 0.5, dt = 0.1;
    set_field(m, "POL", 0, dx);
    if (two)
        set_field(m, "POL2", 0, dy);
    set_field(m, "KPAR", kpar, NULL);
    if (two) {
        set_field(m, "KPAR2", kpar2, NULL);
        set_field(m, "KPER", kper, NULL);
    }
    sprout_option_set(ctx, "growth_mode", "exponential");
    sprout_option_set_number(ctx, "dt", dt);
    double maxr = 0;
    for (int s = 0; s < 5; s++) {
        CHECK_OK(ctx, sprout_step(ctx, m, NULL, NULL));
        maxr = fmax(maxr, max_resid_rate(m));
    }
    double sc[3] = {exp(kpar * T), exp(kpar2 * T), exp(kper * T)};
    const double *x = sprout_mesh_positions(m), *x0 = sprout_mesh_initial_positions(m);
    int nv = sprout_mesh_num_vertices(m);
    double c[3] = {0, 0, 0}, c0[3] = {0, 0, 0}, err = 0;
    for (int i = 0; i < nv; i++)
        for (int j = 0; j < 3; j++) {
            c[j] += x[3 * i + j] / nv;
            c0[j] += x0[3 * i + j] / nv;
        }
    /* The step removes the least-squares rigid motion, which for a mesh
     * with anisotropic second moments includes a small turn: compare up to
     * rotation. Fit x - c = F (x0 - c0), check the fit is exact (affine) and
     * that F^T F = diag(sc^2), i.e. the stretches are exactly e^{kT}. */
    double A[9] = {0}, B[9] = {0}, Ai[9], F[9];
    for (int i = 0; i < nv; i++)
        for (int p = 0; p < 3; p++)
            for (int q = 0; q < 3; q++) {
                A[3 * p + q] += (x0[3 * i + p] - c0[p]) * (x0[3 * i + q] - c0[q]);
                B[3 * p + q] += (x[3 * i + p] - c[p]) * (x0[3 * i + q] - c0[q]);
            }
    double det = A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) +
                 A[2] * (A[3] * A[7] - A[4] * A[6]);
    for (int p = 0; p < 3; p++)
        for (int q = 0; q < 3; q++) {
            int p1 = (q + 1) % 3, p2 = (q + 2) % 3, q1 = (p + 1) % 3, q2 = (p + 2) % 3;
            Ai[3 * p + q] = (A[3 * p1 + q1] * A[3 * p2 + q2] - A[3 * p1 + q2] * A[3 * p2 + q1]) / det;
        }
    for (int p = 0; p < 3; p++)
        for (int q = 0; q < 3; q++)
            F[3 * p + q] = B[3 * p] * Ai[q] + B[3 * p + 1] * Ai[3 + q] + B[3 * p + 2] * Ai[6 + q];
    for (int i = 0; i < nv; i++)
        for (int p = 0; p < 3; p++) {
            double y = c[p];
            for (int q = 0; q < 3; q++)
                y += F[3 * p + q] * (x0[3 * i + q] - c0[q]);
            err = fmax(err, fabs(x[3 * i + p] - y));
        }
    for (int p = 0; p < 3; p++)
        for (int q = 0; q < 3; q++) {
            double ftf = F[p] * F[q] + F[3 + p] * F[3 + q] + F[6 + p] * F[6 + q];
            err = fmax(err, fabs(ftf - (p == q ? sc[p] * sc[p] : 0)) / (sc[p] * sc[q]));
        }
    printf("%s polariser(s), tolerance %g: max stretch error %.3e, max residual rate %.3e\n",
           two ? "two" : "one", tol, err, maxr);
    double bound = tol >= 1e-8 ? 1e-6 : 1e-9;
    CHECK(err <= bound);
    CHECK(maxr <= bound);
    sprout_mesh_destroy(&m);
    sprout_option_set_number(ctx, "tolerance", 1e-8);
}

/* Non-uniform growth: the step adds no net translation or rotation. */
static void no_rigid_motion(sprout_ctx *ctx)
{
    sprout_mesh *m = irregular_cube(ctx);
    int f = sprout_field_find(m, "KPAR");
    double *k = sprout_field_write(m, f);
    const double *x0 = sprout_mesh_initial_positions(m);
    for (int i = 0; i < sprout_mesh_num_vertices(m); i++)
        k[i] = 1 + x0[3 * i] * x0[3 * i + 1] + 0.5 * x0[3 * i + 2];
    sprout_option_set_number(ctx, "dt", 0.1);
    CHECK_OK(ctx, sprout_step(ctx, m, NULL, NULL));
    const double *u = sprout_mesh_output(m, SPROUT_OUT_DISPLACEMENT_RATE);
    /* sp_rigid_mean uses current positions; evaluate on the pre-step geometry */
    int nv = sprout_mesh_num_vertices(m);
    double *xprev = malloc(3 * (size_t)nv * sizeof *xprev);
    const double *x = sprout_mesh_positions(m);
    double mean = 0, rmax = 0;
    for (int i = 0; i < 3 * nv; i++)
        xprev[i] = x[i] - 0.1 * u[i];
    for (int i = 0; i < nv; i++) {
        mean += sqrt(u[3 * i] * u[3 * i] + u[3 * i + 1] * u[3 * i + 1] + u[3 * i + 2] * u[3 * i + 2]) / nv;
        rmax = fmax(rmax, sqrt(xprev[3 * i] * xprev[3 * i] + xprev[3 * i + 1] * xprev[3 * i + 1] +
                               xprev[3 * i + 2] * xprev[3 * i + 2]));
    }
    double *saved = malloc(3 * (size_t)nv * sizeof *saved);
    memcpy(saved, m->x, 3 * (size_t)nv * sizeof *saved);
    memcpy(m->x, xprev, 3 * (size_t)nv * sizeof *saved);
    double t[3], w[3], c[3];
    sp_rigid_mean(m, NULL, u, t, w, c);
    memcpy(m->x, saved, 3 * (size_t)nv * sizeof *saved);
    double tn = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    double wn = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) * rmax;
    printf("rigid motion of a step: |mean u| / mean|u| = %.3e, |omega| R / mean|u| = %.3e\n",
           tn / mean, wn / mean);
    CHECK(tn <= 1e-12 * mean);
    CHECK(wn <= 1e-12 * mean);
    free(saved);
    free(xprev);
    sprout_mesh_destroy(&m);
}

/* A step that would grow 100% at once is refused, and leaves the mesh as
 * it was (positions and morphogens). */
static int grow_interaction(void *ud, sprout_ctx *ctx, sprout_mesh *m, double t, double dt, int s)
{
    (void)ud; (void)ctx; (void)t; (void)dt; (void)s;
    double *k = sprout_field_write(m, sprout_field_find(m, "KPAR"));
    for (int i = 0; i < sprout_mesh_num_vertices(m); i++)
        k[i] = 30; /* isotropic (30 + 0 + 0)/3 = 10 per unit time: 100% per step */
    return 0;
}

static void refuse_big_step(sprout_ctx *ctx)
{
    sprout_mesh *m;
    CHECK_OK(ctx, sprout_mesh_cube(ctx, 1, 2, &m));
    sprout_option_set_number(ctx, "dt", 0.1);
    int rc = sprout_step(ctx, m, grow_interaction, NULL);
    printf("refused: %s\n", sprout_errmsg(ctx));
    CHECK(rc == SPROUT_ESTEP);
    CHECK(strstr(sprout_errmsg(ctx), "step 1") && strstr(sprout_errmsg(ctx), "max_step_growth"));
    CHECK(sprout_mesh_step_number(m) == 0 && sprout_mesh_time(m) == 0);
    const double *k = sprout_field_read(m, sprout_field_find(m, "KPAR"));
    CHECK(k[0] == 0);
    CHECK(sprout_mesh_output(m, SPROUT_OUT_DISPLACEMENT_RATE) == NULL);
    /* poisson >= 0.5 is refused */
    CHECK(sprout_option_set_number(ctx, "poisson", 0.5) == SPROUT_EINVAL);
    CHECK(strstr(sprout_errmsg(ctx), "poisson") != NULL);
    CHECK(sprout_option_set(ctx, "no_such_option", "1") == SPROUT_EINVAL);
    CHECK(strstr(sprout_errmsg(ctx), "no_such_option") != NULL);
    sprout_mesh_destroy(&m);
}

/* The outputs are NULL before any step, also for the first step's own
 * interaction function (the step's arrays are not the mesh's until it
 * succeeds), and after a refused first step; then they are there. */
static int outputs_seen(void *ud, sprout_ctx *ctx, sprout_mesh *m, double t, double dt, int s)
{
    (void)ctx; (void)t; (void)dt;
    int *null_at = ud;
    int all_null = 1, none_null = 1;
    for (int w = SPROUT_OUT_SPECIFIED_GROWTH; w <= SPROUT_OUT_DISPLACEMENT_RATE; w++) {
        if (w == SPROUT_OUT_RESIDUAL_STRAIN) /* the retained state: there from the start */
            continue;
        const double *o = sprout_mesh_output(m, (enum sprout_output)w);
        all_null &= o == NULL;
        none_null &= o != NULL;
    }
    null_at[s] = all_null ? 1 : none_null ? 0 : 2;
    double *k = sprout_field_write(m, sprout_field_find(m, "KPAR"));
    for (int i = 0; i < sprout_mesh_num_vertices(m); i++)
        k[i] = 0.3;
    return 0;
}

static void outputs_before_first_step(sprout_ctx *ctx)
{
    sprout_mesh *m;
    CHECK_OK(ctx, sprout_mesh_cube(ctx, 1, 2, &m));
    sprout_option_set_number(ctx, "dt", 0.1);
    int null_at[3] = {-1, -1, -1};
    CHECK(sprout_step(ctx, m, grow_interaction, NULL) == SPROUT_ESTEP);
    for (int w = SPROUT_OUT_SPECIFIED_GROWTH; w <= SPROUT_OUT_DISPLACEMENT_RATE; w++)
        CHECK(w == SPROUT_OUT_RESIDUAL_STRAIN || sprout_mesh_output(m, (enum sprout_output)w) == NULL);
    const double *R = sprout_mesh_output(m, SPROUT_OUT_RESIDUAL_STRAIN);
    CHECK(R != NULL);
    for (int i = 0; R && i < 9 * sprout_mesh_num_elements(m); i++)
        CHECK(R[i] == 0);
    CHECK_OK(ctx, sprout_step(ctx, m, outputs_seen, null_at));
    CHECK_OK(ctx, sprout_step(ctx, m, outputs_seen, null_at));
    printf("outputs during the first step's interaction: %s; during the second: %s\n",
           null_at[1] == 1 ? "all NULL" : "some set", null_at[2] == 0 ? "all set" : "some NULL");
    CHECK(null_at[1] == 1 && null_at[2] == 0);
    sprout_mesh_destroy(&m);
}

/* A step that would invert elements is detected and refused (naming step
 * and element); with retry_halvings it is taken as smaller steps. */
static int shrink_interaction(void *ud, sprout_ctx *ctx, sprout_mesh *m, double t, double dt, int s)
{
    (void)ctx; (void)t; (void)dt; (void)s;
    double k = *(double *)ud;
    const char *names[3] = {"KPAR", "KPAR2", "KPER"};
    for (int f = 0; f < 3; f++) {
        double *v = sprout_field_write(m, sprout_field_find(m, names[f]));
        for (int i = 0; i < sprout_mesh_num_vertices(m); i++)
            v[i] = k;
    }
    return 0;
}

static void inversion_and_retry(sprout_ctx *ctx)
{
    sprout_mesh *m;
    CHECK_OK(ctx, sprout_mesh_cube(ctx, 1, 2, &m));
    double k = -15; /* linear mode, dt 0.1: eps* = -1.5, x -> -0.5 x: inverted */
    sprout_option_set(ctx, "growth_mode", "linear");
    sprout_option_set_number(ctx, "dt", 0.1);
    sprout_option_set_number(ctx, "max_step_growth", 10);
    int rc = sprout_step(ctx, m, shrink_interaction, &k);
    printf("inversion: %s\n", sprout_errmsg(ctx));
    CHECK(rc == SPROUT_EINVERT);
    CHECK(strstr(sprout_errmsg(ctx), "step 1: element") && strstr(sprout_errmsg(ctx), "invert"));
    /* every element inverts (x -> -0.5 x): the lowest is named, with its
     * det(I + grad u) = -0.125, found by the moved volumes (no retention)
     * as by the gradients (retention, which needs the rotation) */
    CHECK(strstr(sprout_errmsg(ctx), "element 0 would invert (det(I + grad u) = -0.125 <= 0)"));
    sprout_option_set_number(ctx, "retention", 1);
    CHECK(sprout_step(ctx, m, shrink_interaction, &k) == SPROUT_EINVERT);
    CHECK(strstr(sprout_errmsg(ctx), "element 0 would invert (det(I + grad u) = -0.125 <= 0)"));
    sprout_option_set_number(ctx, "retention", 0);
    CHECK(sprout_mesh_step_number(m) == 0);
    /* with halvings: dt/2 gives eps* = -0.75, x -> 0.25 x, accepted: two
     * sub-steps, no further halving */
    sprout_option_set_number(ctx, "retry_halvings", 3);
    CHECK_OK(ctx, sprout_step(ctx, m, shrink_interaction, &k));
    CHECK(sprout_mesh_step_number(m) == 1 && fabs(sprout_mesh_time(m) - 0.1) < 1e-15);
    double expect = pow(1 - 1.5 / 2, 2); /* linear mode over 2 sub-steps */
    const double *x = sprout_mesh_positions(m), *x0 = sprout_mesh_initial_positions(m);
    double err = 0;
    for (int i = 0; i < 3 * sprout_mesh_num_vertices(m); i++)
        err = fmax(err, fabs(x[i] - expect * x0[i]));
    printf("retried as 2 sub-steps: max |x - %.6f x0| = %.3e\n", expect, err);
    CHECK(err < 1e-9);
    sprout_option_set_number(ctx, "retry_halvings", 0);
    sprout_option_set_number(ctx, "max_step_growth", 0.5);
    sprout_mesh_destroy(&m);
}

/* The element stiffness of random tets: exactly symmetric (the assembled
 * rows of block (a, b) and (b, a) must be transposes to the last bit),
 * rigid motions in its null space, and the load of a uniform target strain
 * balanced (its forces sum to zero). */
static void element_stiffness(sprout_ctx *ctx)
{
    sprout_mesh *m = irregular_cube(ctx);
    double worst_rigid = 0, worst_sum = 0;
    for (int e = 0; e < sprout_mesh_num_elements(m); e++) {
        sp_elem_eval ev;
        CHECK(sp_element_eval(m, sprout_mesh_positions(m), e, &ev) == 0);
        double t[9] = {0.3, 0.1, 0, 0.1, -0.2, 0.05, 0, 0.05, 0.7}, eps[SP_EPS_N], Ke[144], fe[12];
        sp_eps_pack(t, eps);
        sp_elastic_element(&ev, 2.0, 0.3, eps, Ke, fe);
        for (int i = 0; i < 12; i++)
            for (int j = 0; j < 12; j++)
                CHECK_MSG(Ke[12 * i + j] == Ke[12 * j + i], "element %d: K[%d][%d] %.17g != K[%d][%d] %.17g",
                          e, i, j, Ke[12 * i + j], j, i, Ke[12 * j + i]);
        /* K u = 0 for a translation and a rotation about z */
        const int *c = &sprout_mesh_elements(m)[4 * e];
        const double *x = sprout_mesh_positions(m);
        double scale = 0;
        for (int i = 0; i < 144; i++)
            scale = fmax(scale, fabs(Ke[i]));
        for (int mode = 0; mode < 2; mode++) {
            double u[12];
            for (int a = 0; a < 4; a++) {
                const double *xa = &x[3 * c[a]];
                u[3 * a] = mode ? -xa[1] : 1, u[3 * a + 1] = mode ? xa[0] : 0, u[3 * a + 2] = 0;
            }
            for (int i = 0; i < 12; i++) {
                double s = 0;
                for (int j = 0; j < 12; j++)
                    s += Ke[12 * i + j] * u[j];
                worst_rigid = fmax(worst_rigid, fabs(s) / scale);
            }
        }
        for (int k = 0; k < 3; k++)
            worst_sum = fmax(worst_sum, fabs(fe[k] + fe[3 + k] + fe[6 + k] + fe[9 + k]));
    }
    printf("element stiffness: symmetric to the bit; |K r| / max|K| <= %.1e for rigid r; "
           "sum of loads %.1e\n", worst_rigid, worst_sum);
    CHECK(worst_rigid < 1e-14 && worst_sum < 1e-14);
    sprout_mesh_destroy(&m);
}

int main(void)
{
    sprout_ctx *ctx;
    CHECK_OK(NULL, sprout_ctx_create(&ctx));
    element_stiffness(ctx);
    patch_test(ctx);
    const double dts[3] = {0.01, 0.1, 0.3};
    for (int sphere = 0; sphere < 2; sphere++)
        for (int i = 0; i < 3; i++) {
            uniform_growth(ctx, sphere, "exponential", dts[i]);
            uniform_growth(ctx, sphere, "linear", dts[i]);
        }
    for (int two = 0; two <= 1; two++) {
        polarised_block(ctx, two, 1e-8);
        polarised_block(ctx, two, 1e-12);
    }
    no_rigid_motion(ctx);
    refuse_big_step(ctx);
    outputs_before_first_step(ctx);
    inversion_and_retry(ctx);
    sprout_ctx_destroy(&ctx);
    CHECK(ctx == NULL);
    CHECK_DONE();
}

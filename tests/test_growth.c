/*
 * test_growth.c: the specified growth tensor in every polarity case of
 * formulation steps 3-4, the target strain (Phi linear and exponential,
 * retention), and the 3x3 kernels it rests on.
 */
#include <math.h>
#include <string.h>

#include "check.h"
#include "growth.h"
#include "linalg3.h"
#include "polarity.h"
#include "sprout.h"

static void fill(sprout_mesh *m, const char *name, double a, const double *dir)
{
    double *v = sprout_field_write(m, sprout_field_find(m, name));
    for (int i = 0; i < m->nv; i++)
        v[i] = dir ? dir[0] * m->x[3 * i] + dir[1] * m->x[3 * i + 1] + dir[2] * m->x[3 * i + 2] : a;
}

static double diff(const double *A, const double *B)
{
    double d = 0;
    for (int k = 0; k < 9; k++)
        d = fmax(d, fabs(A[k] - B[k]));
    return d;
}

/* G of element 0 with kpar 3, kpar2 2 (if set), kper 1 */
static void tensor(sprout_ctx *ctx, const double *d1, const double *d2, int set2, double G[9],
                   unsigned char *flag)
{
    sprout_mesh *m;
    CHECK_OK(ctx, sprout_mesh_cube(ctx, 1, 2, &m));
    if (d1)
        fill(m, "POL", 0, d1);
    if (d2)
        fill(m, "POL2", 0, d2);
    fill(m, "KPAR", 3, NULL);
    if (set2)
        fill(m, "KPAR2", 2, NULL);
    fill(m, "KPER", 1, NULL);
    unsigned char fl[64];
    double p[3 * 64], q[3 * 64], Gall[9 * 64];
    CHECK(m->ne <= 64);
    sp_polarity_frames(m, 1e-9, fl, p, q);
    sp_growth_tensors(m, fl, p, q, Gall);
    memcpy(G, Gall, 9 * sizeof *G);
    *flag = fl[0];
    sprout_mesh_destroy(&m);
}

int main(void)
{
    sprout_ctx *ctx;
    CHECK_OK(NULL, sprout_ctx_create(&ctx));
    double ex[3] = {1, 0, 0}, ey[3] = {0, 1, 0}, exy[3] = {1, 1, 0}, G[9];
    unsigned char fl;

    /* both polarisers: q is grad POL2 made orthogonal to p */
    tensor(ctx, ex, exy, 1, G, &fl);
    double both[9] = {3, 0, 0, 0, 2, 0, 0, 0, 1};
    CHECK(fl == (SP_POL_P | SP_POL_Q) && diff(G, both) < 1e-12);
    /* only POL, KPAR2 never set: kperp = kper */
    tensor(ctx, ex, NULL, 0, G, &fl);
    double onlyp[9] = {3, 0, 0, 0, 1, 0, 0, 0, 1};
    CHECK(fl == SP_POL_P && diff(G, onlyp) < 1e-12);
    /* only POL, KPAR2 set: kperp = (kpar2 + kper)/2 */
    tensor(ctx, ex, NULL, 1, G, &fl);
    double onlyp2[9] = {3, 0, 0, 0, 1.5, 0, 0, 0, 1.5};
    CHECK(diff(G, onlyp2) < 1e-12);
    /* only POL2: kpar2 along q, (kpar + kper)/2 across */
    tensor(ctx, NULL, ey, 1, G, &fl);
    double onlyq[9] = {2, 0, 0, 0, 2, 0, 0, 0, 2};
    CHECK(fl == SP_POL_Q && diff(G, onlyq) < 1e-12);
    /* POL2 parallel to POL: no second direction */
    tensor(ctx, ex, ex, 1, G, &fl);
    CHECK(fl == SP_POL_P && diff(G, onlyp2) < 1e-12);
    /* neither: isotropic with the same trace */
    tensor(ctx, NULL, NULL, 1, G, &fl);
    double iso[9] = {2, 0, 0, 0, 2, 0, 0, 0, 2};
    CHECK(fl == SP_POL_NONE && diff(G, iso) < 1e-12);
    tensor(ctx, NULL, NULL, 0, G, &fl); /* kpar2 counts as kper: (3+1+1)/3 */
    double iso0[9] = {5. / 3, 0, 0, 0, 5. / 3, 0, 0, 0, 5. / 3};
    CHECK(diff(G, iso0) < 1e-12);
    /* the threshold is relative to the field's range: a tiny but clean
     * linear field still polarises (a constant field, range 0, is the
     * "neither" case above) */
    double tiny[3] = {1e-14, 0, 0};
    tensor(ctx, tiny, NULL, 1, G, &fl);
    CHECK(fl == SP_POL_P); /* relative threshold: a tiny but clean linear field counts */

    /* exp(A) - I of a symmetric matrix against its series */
    double A[9] = {0.1, 0.02, -0.03, 0.02, -0.05, 0.01, -0.03, 0.01, 0.07}, E[9], S[9], T[9];
    sp_sym3_expm1(A, E);
    memcpy(S, A, sizeof S);
    memcpy(T, A, sizeof T);
    for (int n = 2; n < 20; n++) {
        sp_mat3_mul(T, A, T);
        for (int k = 0; k < 9; k++)
            T[k] /= n;
        for (int k = 0; k < 9; k++)
            S[k] += T[k];
    }
    printf("expm1 vs series: %.3e\n", diff(E, S));
    CHECK(diff(E, S) < 1e-15);
    /* polar rotation of R0 U is R0 */
    double c = cos(0.3), s = sin(0.3), R0[9] = {c, -s, 0, s, c, 0, 0, 0, 1};
    double U[9] = {1.2, 0.1, 0, 0.1, 0.9, 0.05, 0, 0.05, 1.1}, F[9], R[9];
    sp_mat3_mul(R0, U, F);
    CHECK(sp_polar_rotation(F, R) == 0 && diff(R, R0) < 1e-14);
    double Finv[9] = {-1, 0, 0, 0, 1, 0, 0, 0, 1};
    CHECK(sp_polar_rotation(Finv, R) == -1);

    /* targets: linear vs exponential, retention s = S^dt */
    sprout_mesh *m;
    CHECK_OK(ctx, sprout_mesh_cube(ctx, 1, 1, &m));
    double *Gm = calloc(9 * (size_t)m->ne, sizeof *Gm), *eps = calloc(9 * (size_t)m->ne, sizeof *eps);
    for (int e = 0; e < m->ne; e++)
        Gm[9 * e] = Gm[9 * e + 4] = Gm[9 * e + 8] = 1;
    sp_growth_targets(m, Gm, 0.1, SP_GROWTH_LINEAR, 0, eps);
    CHECK(fabs(eps[0] - 0.1) < 1e-15);
    sp_growth_targets(m, Gm, 0.1, SP_GROWTH_EXPONENTIAL, 0, eps);
    CHECK(fabs(eps[0] - expm1(0.1)) < 1e-15);
    for (int e = 0; e < m->ne; e++)
        m->resid[SP_RESID_N * e + 3] = 0.2; /* xy (and yx) */
    sp_growth_targets(m, Gm, 0.1, SP_GROWTH_LINEAR, 0.5, eps);
    CHECK(fabs(eps[1] - 0.2 * pow(0.5, 0.1)) < 1e-15 && fabs(eps[0] - 0.1) < 1e-15);
    sp_growth_targets(m, Gm, 0.1, SP_GROWTH_LINEAR, 0, eps);
    CHECK(eps[1] == 0);
    free(Gm);
    free(eps);
    sprout_mesh_destroy(&m);
    sprout_ctx_destroy(&ctx);
    CHECK_DONE();
}

/*
 * diffusion.c: FORMULATION 2 step 2. For every morphogen with D > 0, P1
 * finite elements with the consistent mass matrix M and stiffness
 * L_ij = sum_e D int grad N_i . grad N_j, implicit Euler:
 *     (M + dt L + dt a M) c_new = M (c_old + dt p),
 * Dirichlet rows at clamped vertices (eliminated symmetrically), natural
 * zero flux on the surface. Unconditionally stable; conserves sum(M c)
 * exactly when a = p = 0 and nothing is clamped (L 1 = 0).
 * With D = 0 each vertex is updated exactly:
 *     c <- c e^{-a dt} + (p/a)(1 - e^{-a dt})   (c + p dt when a = 0).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "diffusion.h"
#include "element.h"
#include "memory.h"
#include "parallel.h"

static int has_dynamics(const sp_field *f)
{
    if (f->D > 0 || f->decay != 0)
        return 1;
    if (f->prod)
        return 1;
    return 0;
}

static void exact_update(const sprout_mesh *m, sp_field *f, double dt)
{
    double a = f->decay, ea = exp(-a * dt);
    for (int i = 0; i < m->nv; i++) {
        if (f->clamp && f->clamp[i])
            continue;
        double p = f->prod ? f->prod[i] : 0;
        if (a == 0)
            f->v[i] += p * dt;
        else
            f->v[i] = f->v[i] * ea - p / a * expm1(-a * dt);
    }
}

typedef struct assembly {
    const sprout_mesh *m;
    const sp_field *f;
    const sp_pattern *pat;
    const sp_geom *geom;
    double *vals, *b;
    const unsigned char *skip;
    double mfac, lfac, dt;
} assembly;

/* element e into the matrix and b (sp_pattern_foreach) */
static int assemble_element(void *ud, int e)
{
    const assembly *as = ud;
    const sprout_mesh *m = as->m;
    const sp_field *f = as->f;
    const unsigned char *skip = as->skip;
    double *b = as->b;
    sp_elem_eval ev;
    if (sp_geom_eval(as->geom, m, e, &ev))
        return 1;
    const int *ce = &m->conn[m->type * e];
    int nn = ev.nn;
    double Ae[SP_MAXN * SP_MAXN], Me[SP_MAXN * SP_MAXN], cv[SP_MAXN];
    for (int j = 0; j < nn; j++)
        cv[j] = f->v[ce[j]] + as->dt * (f->prod ? f->prod[ce[j]] : 0);
    if (ev.nq == 1) {
        /* a tetrahedron: the consistent mass in closed form */
        double V = ev.w[0];
        for (int i = 0; i < nn; i++)
            for (int j = 0; j < nn; j++) {
                double Lij = V * (ev.dN[0][i][0] * ev.dN[0][j][0] +
                                  ev.dN[0][i][1] * ev.dN[0][j][1] +
                                  ev.dN[0][i][2] * ev.dN[0][j][2]);
                Me[nn * i + j] = V / 20.0 * (i == j ? 2 : 1);
                Ae[nn * i + j] = as->mfac * Me[nn * i + j] + as->lfac * Lij;
            }
    } else {
        for (int i = 0; i < nn; i++)
            for (int j = 0; j < nn; j++) {
                double Mij = 0, Lij = 0;
                for (int q = 0; q < ev.nq; q++) {
                    const double *gi = ev.dN[q][i], *gj = ev.dN[q][j];
                    Mij += ev.w[q] * ev.N[q][i] * ev.N[q][j];
                    Lij += ev.w[q] * (gi[0] * gj[0] + gi[1] * gj[1] + gi[2] * gj[2]);
                }
                Me[nn * i + j] = Mij;
                Ae[nn * i + j] = as->mfac * Mij + as->lfac * Lij;
            }
    }
    for (int i = 0; i < nn; i++)
        if (!(skip && skip[ce[i]]))
            for (int j = 0; j < nn; j++)
                b[ce[i]] += Me[nn * i + j] * cv[j];
    /* clamped columns move to the right-hand side */
    for (int i = 0; i < nn; i++)
        for (int j = 0; j < nn; j++)
            if (skip && !skip[ce[i]] && skip[ce[j]])
                b[ce[i]] -= Ae[nn * i + j] * f->v[ce[j]];
    sp_pattern_add(as->pat, e, ce, Ae, as->vals, skip);
    return 0;
}

static int implicit_update(sprout_ctx *ctx, sprout_mesh *m, sp_field *f, sp_linsys *ls,
                           const sp_geom *geom, double dt)
{
    int nv = m->nv, rc, rebuilt, analysed;
    double *b = sp_calloc((size_t)nv, sizeof *b), *c = sp_malloc((size_t)nv * sizeof *c);
    unsigned char *skip = f->clamp;
    if (!b || !c) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory in diffusion");
        goto done;
    }
    if ((rc = sp_linsys_setup(ctx, ls, m, 1, &rebuilt)))
        goto done;
    double *vals = sp_linsys_values(ls);
    const sp_pattern *pat = sp_linsys_pattern(ls);
    assembly as = {m, f, pat, geom, vals, b, skip, 1 + dt * f->decay, dt * f->D, dt};
    int bad = sp_pattern_foreach(pat, assemble_element, &as);
    if (bad >= 0) {
        rc = sp_error(ctx, SPROUT_EMESH, "diffusion of %s: element %d is degenerate", f->name, bad);
        goto done;
    }
    for (int i = 0; i < nv; i++)
        if (skip && skip[i]) {
            *sp_pattern_diag(pat, vals, i) = 1.0;
            b[i] = f->v[i];
        }
    /* initial guess: the old values; the factor of an earlier step (or
     * morphogen) preconditions CG until it is too stale */
    memcpy(c, f->v, (size_t)nv * sizeof *c);
    sp_solve_info si;
    (void)analysed;
    sp_solve_opts so = {SP_OPT(ctx, SP_OPT_TOLERANCE), SP_OPT(ctx, SP_OPT_SOLVER) == SP_SOLVER_STALE, 10, 40,
                        sp_use_amg(ctx, m), m->x, skip, NULL, 0, {as.mfac, as.lfac},
                        NULL, 0, 0, 0, NULL, 0, NULL, NULL}; /* assembled whole on every rank */
    if ((rc = sp_linsys_solve(ctx, ls, b, c, &so, &si)))
        goto done;
    memcpy(f->v, c, (size_t)nv * sizeof *c);
done:
    free(b);
    free(c);
    if (rc && rc != SPROUT_ENOMEM) {
        char msg[sizeof ctx->errmsg];
        memcpy(msg, ctx->errmsg, sizeof msg);
        sp_error(ctx, rc, "diffusion of %s: %s", f->name, msg);
    }
    return rc;
}

int sp_diffusion_solves(const sprout_mesh *m)
{
    for (int k = 0; k < m->nfields; k++)
        if (m->fields[k].D > 0)
            return 1;
    return 0;
}

int sp_diffusion_step(sprout_ctx *ctx, sprout_mesh *m, sp_linsys *ls, const sp_geom *geom,
                      double dt, int *nsolved)
{
    *nsolved = 0;
    for (int k = 0; k < m->nfields; k++) {
        sp_field *f = &m->fields[k];
        if (!has_dynamics(f))
            continue;
        if (f->D > 0) {
            int rc = implicit_update(ctx, m, f, ls, geom, dt);
            if (rc)
                return rc;
            ++*nsolved;
        } else {
            exact_update(m, f, dt);
        }
    }
    return SPROUT_OK;
}

int sp_diffusion_restore_pc(sprout_ctx *ctx, const sprout_mesh *m, sp_linsys *ls,
                            const sp_pc_inputs *in, int use_amg, int refactor_next)
{
    int nv = m->nv, rebuilt, oom, rc;
    if (in->nv != nv || in->n != nv || !in->coords)
        return sp_error(ctx, SPROUT_EINVAL,
                        "the saved diffusion preconditioner does not fit the mesh (%d vertices)",
                        nv);
    /* the matrix depends on the positions then, the two factors and the
     * clamps; the field's values only enter the right-hand side */
    sprout_mesh view = *m;
    view.x = in->coords;
    sp_field zero;
    memset(&zero, 0, sizeof zero);
    sp_geom geom = {0};
    double *b = sp_calloc((size_t)nv, sizeof *b);
    zero.v = sp_calloc((size_t)nv, sizeof *zero.v);
    if (!b || !zero.v) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory rebuilding the diffusion preconditioner");
        goto done;
    }
    sp_geom_update(&view, &geom, &oom);
    if ((rc = sp_linsys_setup(ctx, ls, m, 1, &rebuilt)))
        goto done;
    double *vals = sp_linsys_values(ls);
    const sp_pattern *pat = sp_linsys_pattern(ls);
    assembly as = {&view, &zero, pat, &geom, vals, b, in->pinned, in->param[0], in->param[1], 0};
    int bad = sp_pattern_foreach(pat, assemble_element, &as);
    if (bad >= 0) {
        rc = sp_error(ctx, SPROUT_EMESH, "the saved diffusion preconditioner: element %d is "
                                         "degenerate in its positions", bad);
        goto done;
    }
    for (int i = 0; i < nv; i++)
        if (in->pinned && in->pinned[i])
            *sp_pattern_diag(pat, vals, i) = 1.0;
    rc = sp_linsys_pc_restore(ctx, ls, in, use_amg, refactor_next);
done:
    sp_geom_free(&geom);
    free(b);
    free(zero.v);
    return rc;
}

/*
 * step.c: one growth step t -> t + dt, FORMULATION section 2 in order:
 * interaction, (diffusion: the morphogen issue), polarity, specified growth,
 * target strain, elastic solve, move, outputs. A step either completes or
 * leaves the mesh exactly as it was (morphogens included).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "diffusion.h"
#include "elasticity.h"
#include "element.h"
#include "growth.h"
#include "linalg3.h"
#include "memory.h"
#include "parallel.h"
#include "polarity.h"
#include "solver.h"

/* The step's work arrays. The large ones that every step needs (the saved
 * morphogens, the displacement) come from the context's pool (solver.h),
 * slot k for array k of scratch_slot, and go back to it; the step itself
 * makes no per-element array but the polarity flags (one byte): the
 * elastic solve makes the target strains (sp_elastic_solve: a large
 * mesh's element by element as it is assembled). Nothing per element is
 * held twice: the step's outputs are
 * written straight into the mesh once the step cannot fail any more
 * (commit_outputs), the polarity, growth tensors and target strains
 * recomputed there element by element from the same inputs. */
#define S_NARR 2
/* meshes up to this many elements keep the geometry cache through the
 * step (80 MiB of tetrahedra) */
#define SP_GEOM_KEEP_ELEMENTS (1 << 20)
#define S_NOUT SP_NOUT_EL /* the mesh's output arrays a step writes (m->out) */
typedef struct step_scratch {
    double *saved;          /* nfields * nv: morphogens before the step */
    int *saved_set;
    unsigned char *flags;
    double *u;              /* 3 nv */
    size_t len[S_NARR];     /* doubles in array k (the step's mesh sizes) */
    int fresh;              /* mesh output arrays this step allocated (mask of out_arrays) */
    float *newout[S_NOUT];  /* those arrays, held here until the step commits (the
                             * interaction must not see them: they are not written yet) */
    int keep;               /* option element_outputs = all: the step keeps them */
} step_scratch;
_Static_assert(S_NARR <= SP_NPOOL, "the step's arrays need a pool slot each");

static double **scratch_slot(step_scratch *s, int k)
{
    double **slot[S_NARR] = {&s->saved, &s->u};
    return slot[k];
}

static int scratch_get(sp_solver *sv, step_scratch *s, sprout_mesh *m)
{
    size_t ne = (size_t)m->ne, nv = (size_t)m->nv;
    size_t len[S_NARR] = {(size_t)m->nfields * nv, 3 * nv};
    int ok = 1;
    for (int k = 0; k < S_NARR; k++) {
        s->len[k] = len[k];
        ok &= (*scratch_slot(s, k) = sp_pool_get(sv, k, len[k])) != NULL;
    }
    s->saved_set = sp_malloc(((size_t)m->nfields + 1) * sizeof *s->saved_set);
    s->flags = sp_malloc((size_t)m->ne + 1);
    ok &= s->saved_set && s->flags;
    /* the mesh's output arrays, before anything can fail */
    for (int k = 0; ok && s->keep && k < S_NOUT; k++) {
        if (!m->out[k]) {
            size_t per = (size_t)sp_out_width(k);
            ok &= (s->newout[k] = sp_malloc((per * ne + 1) * sizeof *s->newout[k])) != NULL;
            s->fresh |= 1 << k;
        }
    }
    return ok;
}

/* Back to the pool: the step's own arrays, or (after take) the mesh's
 * previous displacement rate, which has the same size. */
static void scratch_put(sp_solver *sv, step_scratch *s)
{
    for (int k = 0; k < S_NARR; k++) {
        sp_pool_put(sv, k, *scratch_slot(s, k), s->len[k]);
        *scratch_slot(s, k) = NULL;
    }
    free(s->saved_set);
    free(s->flags);
}

/* a failed step leaves no output arrays it allocated itself */
static void drop_fresh(sprout_mesh *m, step_scratch *s)
{
    (void)m;
    for (int k = 0; k < S_NOUT; k++)
        if (s->fresh & (1 << k)) {
            free(s->newout[k]);
            s->newout[k] = NULL;
        }
    s->fresh = 0;
}

/* the arrays this step allocated become the mesh's: the step commits */
static void attach_fresh(sprout_mesh *m, step_scratch *s)
{
    for (int k = 0; k < S_NOUT; k++)
        if (s->fresh & (1 << k)) {
            m->out[k] = s->newout[k];
            s->newout[k] = NULL;
        }
    s->fresh = 0;
}

static void restore_fields(sprout_mesh *m, const step_scratch *s, int nsaved)
{
    for (int f = 0; f < nsaved && f < m->nfields; f++) {
        memcpy(m->fields[f].v, s->saved + (size_t)f * m->nv, (size_t)m->nv * sizeof(double));
        m->fields[f].was_set = s->saved_set[f];
    }
}

static int check_fields(sprout_ctx *ctx, const sprout_mesh *m, int step)
{
    for (int f = 0; f < m->nfields; f++)
        for (int i = 0; i < m->nv; i++)
            if (!isfinite(m->fields[f].v[i]))
                return sp_error(ctx, SPROUT_ENAN,
                                "step %d: morphogen %s is %g at vertex %d (Lua index %d) after "
                                "the interaction function",
                                step, m->fields[f].name, m->fields[f].v[i], i, i + 1);
    return SPROUT_OK;
}

/* the step's array becomes the mesh's; the mesh's old one (or NULL) goes
 * back to the pool with the scratch */
static void take(double **dst, double **src)
{
    double *old = *dst;
    *dst = *src;
    *src = old;
}

/* The volume element e would have after the move x + u. */
static double moved_volume(const sprout_mesh *m, const double *u, int e)
{
    int npe = m->type;
    double xe[3 * SP_MAXN];
    const int *c = &m->conn[(size_t)npe * e], lc[SP_MAXN] = {0, 1, 2, 3, 4, 5};
    for (int a = 0; a < npe; a++)
        for (int k = 0; k < 3; k++)
            xe[3 * a + k] = m->x[3 * (size_t)c[a] + k] + u[3 * (size_t)c[a] + k];
    return sp_element_volume_of(m->type, xe, lc);
}

/* The lowest element whose volume after the move is not positive and
 * finite (an infinite volume: the tissue has outgrown double precision),
 * or ne. */
static int moved_flat(const sprout_mesh *m, const double *u)
{
    int ne = m->ne, flat = ne;
    SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) reduction(min : flat) if (ne >= SP_PAR_MIN))
    for (int e = 0; e < ne; e++) {
        double V = moved_volume(m, u, e);
        if (!(V > 0) || !isfinite(V))
            flat = e < flat ? e : flat;
    }
    return flat;
}

/* element e's displacement gradient H and deformation gradient F = I + H */
static void deformation(const sprout_mesh *m, const sp_geom *geom, const double *u, int e,
                        double H[9], double F[9])
{
    sp_elastic_gradient(m, geom, e, u, H);
    for (int k = 0; k < 9; k++)
        F[k] = H[k] + (k % 4 == 0);
}

/* The outputs of a step that succeeds, written into the mesh before the
 * move (on the geometry of the solve), element by element: the polarity
 * frame, growth tensor and target strains again (the same inputs and code
 * as the step's: the fields and positions as the step found them after
 * diffusion, the residual strain before this step replaces it), then the
 * resultant growth, residual strain rate and vorticity (with option
 * element_outputs = none, only what the next step needs: the residual
 * strain), and the residual strain carried to the next step. Returns the
 * largest |R_e|/dt (Frobenius). */
static double commit_outputs(const sp_growth_src *gs, sprout_mesh *m, const sp_geom *geom,
                             step_scratch *s, double dt, int retain)
{
    int ne = m->ne, nq = sp_element_nqp(m->type), keep = s->keep;
    double maxr = 0;
    const double *u = s->u;
    double *resid = m->resid;
    float *const *out = m->out;
    SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) reduction(max : maxr) if (ne >= SP_PAR_MIN))
    for (int e = 0; e < ne; e++) {
        double H[9], F[9], Q[9], R[9], pe[3], qe[3], Ge[9], eps_e[9 * SP_MAXQ];
        double growth[9], rrate[9], vort[3];
        sp_growth_of(gs, e, pe, qe, Ge, eps_e);
        deformation(m, geom, u, e, H, F);
        /* the rotation that carries retained strain with the tissue is only
         * needed when strain is retained (the step checked that it exists) */
        if (retain)
            sp_polar_rotation(F, Q);
        double r2 = 0, epsm[9];
        const double *em = eps_e;
        if (nq > 1) {
            /* the element's outputs are volume means over its points */
            sp_elem_eval ev;
            double W = 0;
            memset(epsm, 0, sizeof epsm);
            if (!sp_geom_eval(geom, m, e, &ev))
                for (int q = 0; q < nq; q++) {
                    W += ev.w[q];
                    for (int k = 0; k < 9; k++)
                        epsm[k] += ev.w[q] * eps_e[9 * q + k];
                }
            for (int k = 0; k < 9; k++)
                epsm[k] = W > 0 ? epsm[k] / W : eps_e[k];
            em = epsm;
        }
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double sym = 0.5 * (H[3 * i + j] + H[3 * j + i]);
                R[3 * i + j] = em[3 * i + j] - sym;
                growth[3 * i + j] = sym / dt;
                rrate[3 * i + j] = R[3 * i + j] / dt;
                r2 += R[3 * i + j] * R[3 * i + j];
            }
        r2 = sqrt(r2) / dt;
        maxr = r2 > maxr ? r2 : maxr;
        if (keep) {
            vort[0] = 0.5 * (H[7] - H[5]) / dt;
            vort[1] = 0.5 * (H[2] - H[6]) / dt;
            vort[2] = 0.5 * (H[3] - H[1]) / dt;
            const double *v[S_NOUT] = {Ge, growth, rrate, vort, pe, qe};
            for (int k = 0; k < S_NOUT; k++)
                if (out[k]) /* (not the polarities that are zero everywhere) */
                    sp_out_pack(k, v[k], &out[k][(size_t)sp_out_width(k) * (size_t)e]);
        }
        /* the residual strain carried to the next step turns with the tissue */
        double Rq[9];
        for (int q = 0; q < nq; q++) {
            /* at each point its own residual strain (one point: the mean) */
            if (nq > 1) {
                double Hq[9];
                sp_elastic_gradient_at(m, geom, e, q, u, Hq);
                for (int i = 0; i < 3; i++)
                    for (int j = 0; j < 3; j++)
                        R[3 * i + j] = eps_e[9 * q + 3 * i + j] -
                                       0.5 * (Hq[3 * i + j] + Hq[3 * j + i]);
            }
            if (retain)
                sp_mat3_rotate(Q, R, Rq);
            else
                memcpy(Rq, R, sizeof Rq);
            sp_sym6_pack(Rq, &resid[SP_RESID_N * ((size_t)nq * e + q)]);
        }
    }
    return maxr;
}

/* element_outputs = none: a step keeps none of the per-element outputs
 * (the last ones kept are dropped when such a step succeeds) */
static void drop_outputs(sprout_mesh *m)
{
    sp_out_drop(m);
    m->outputs_dropped = 1;
}

static int step_once(sprout_ctx *ctx, sprout_mesh *m, sprout_interaction_fn fn, void *ud,
                     double dt, int step)
{
    double T0 = sp_now();
    int rc = SPROUT_OK, ne = m->ne, nv = m->nv;
    int nsaved = m->nfields;
    step_scratch s = {0};
    sprout_step_stats st = {0};
    sp_solver *solver;
    if ((rc = sp_solver_get(ctx, &solver)))
        return rc;
    s.keep = SP_OPT(ctx, SP_OPT_ELEMENT_OUTPUTS) == SP_OUTPUTS_ALL;
    if (!scratch_get(solver, &s, m)) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory in step %d", step);
        goto done;
    }
    for (int f = 0; f < nsaved; f++) {
        memcpy(s.saved + (size_t)f * nv, m->fields[f].v, (size_t)nv * sizeof(double));
        s.saved_set[f] = m->fields[f].was_set;
    }

    if (m->type != SPROUT_T4 && (SP_OPT(ctx, SP_OPT_REFINE) != 0 || SP_OPT(ctx, SP_OPT_ELIDE) != 0)) {
        rc = sp_error(ctx, SPROUT_EINVAL,
                      "step %d: option %s is on, but only tetrahedral meshes can be %s (this one "
                      "is P6): set %s = 0 for a prism mesh", step,
                      SP_OPT(ctx, SP_OPT_REFINE) != 0 ? "refine" : "elide",
                      SP_OPT(ctx, SP_OPT_REFINE) != 0 ? "refined" : "elided",
                      SP_OPT(ctx, SP_OPT_REFINE) != 0 ? "refine" : "elide");
        goto fail;
    }

    /* 1. interaction */
    double t1 = sp_now();
    if (ctx->interrupted) {
        ctx->interrupted = 0; /* honoured: the next run or step goes on */
        rc = sp_error(ctx, SPROUT_EINTERRUPT, "interrupted before step %d", step);
        goto fail;
    }
    if (fn && (rc = fn(ud, ctx, m, m->t, dt, step))) {
        /* a rule stopped by the interrupt (the Lua binding's hook) has
         * honoured it; the run ends either way */
        ctx->interrupted = 0;
        if (ctx->errcode != rc || !ctx->errmsg[0])
            sp_error(ctx, rc, "step %d: the interaction function failed", step);
        goto fail;
    }
    if (m->nv != nv || m->ne != ne) {
        rc = sp_error(ctx, SPROUT_EINVAL, "step %d: the interaction function changed the mesh size", step);
        goto fail;
    }
    if ((rc = check_fields(ctx, m, step)))
        goto fail;
    st.t_interaction = sp_now() - t1;

    /* the element geometry of this step's configuration, cached: a mesh
     * of up to SP_GEOM_KEEP_ELEMENTS elements keeps the cache for the
     * whole step (and its memory from step to step), where evaluating each
     * element again in the assembly, the inversion check and the outputs
     * costs more than the cache's memory matters; a larger one builds it
     * only for the diffusion solves (each visits every element several
     * times) and frees it before the elastic assembly, so that 80 bytes per
     * tetrahedron are not held beside the elastic system. Cached or
     * evaluated, the numbers are the same. */
    int oom = 0, keep_geom = ne <= SP_GEOM_KEEP_ELEMENTS;
    sp_geom *geom = &solver->geom;
    geom->ne = 0;
    if (keep_geom || sp_diffusion_solves(m))
        sp_geom_update(m, geom, &oom);
    if (oom) {
        rc = sp_error(ctx, SPROUT_ENOMEM, "out of memory in step %d", step);
        goto fail;
    }

    /* 2. diffusion, decay, production */
    double t2 = sp_now();
    int nsolved;
    if ((rc = sp_diffusion_step(ctx, m, solver->diffusion, geom, dt, &nsolved))) {
        char msg[sizeof ctx->errmsg];
        memcpy(msg, ctx->errmsg, sizeof msg);
        sp_error(ctx, rc, "step %d: %s", step, msg);
        goto fail;
    }
    st.t_diffusion = sp_now() - t2;
    if (!keep_geom)
        sp_geom_free(geom);

    /* 3-6. polarity, specified growth and target strain of each element
     * as the elastic system is assembled, then the elastic solve */
    double maxg = SP_OPT(ctx, SP_OPT_MAX_STEP_GROWTH);
    sp_growth_opts go = {SP_OPT(ctx, SP_OPT_MIN_GRADIENT), dt, SP_OPT(ctx, SP_OPT_RETENTION), maxg,
                         (int)SP_OPT(ctx, SP_OPT_GROWTH_MODE)};
    sp_growth_src gs;
    sp_growth_prepare(m, &go, &gs, s.flags);
    sp_elastic_result er;
    rc = sp_elastic_solve(ctx, m, solver->elastic, geom, &gs, s.u, &er);
    if ((rc == SPROUT_OK || er.too_large >= 0) && !m->warned_unpolarised) {
        /* say once where anisotropic rates found no polarity */
        int first = 0;
        double k[3];
        int n = sp_growth_unpolarised(m, s.flags, &first, k);
        if (n) {
            m->warned_unpolarised = 1;
            sp_log(ctx,
                   "warning: step %d: %d of %d elements have unequal growth rates but no polariser "
                   "gradient (POL, POL2): they grow isotropically at (kpar + kpar2 + kper)/3 "
                   "(element %d: kpar %g, kpar2 %g, kper %g -> %g); said once per mesh",
                   step, n, ne, first, k[0], k[1], k[2], (k[0] + k[1] + k[2]) / 3);
        }
    }
    if (er.too_large >= 0) {
        double w = sp_growth_excess(&gs, er.too_large);
        rc = sp_error(ctx, SPROUT_ESTEP,
                      "step %d: element %d would grow by %.3g in one step (rate %.3g x dt "
                      "%.3g), above max_step_growth %.3g: reduce dt",
                      step, er.too_large, w, w / dt, dt, maxg);
        goto fail;
    }
    if (rc) {
        char msg[sizeof ctx->errmsg];
        memcpy(msg, ctx->errmsg, sizeof msg);
        sp_error(ctx, rc, "step %d: %s", step, msg);
        goto fail;
    }
    st.t_assembly = er.t_assembly;
    st.t_factor = er.t_factor;
    st.t_solve = er.t_solve;
    st.residual = er.relres;
    st.factorized = er.factorized;
    st.iterations = er.iterations;
    st.elements_assembled = er.assembled;
    st.elements_before = m->ne;
    st.solver_mib = (double)sp_linsys_bytes(solver->elastic) / (1024.0 * 1024.0);
    st.symbolic = er.symbolic;

    /* 7. the move x + u must invert no element, in the configuration the
     * solve used (det(I + grad u) > 0) nor after it (a positive, finite
     * volume); the lowest failing element is the one reported */
    int retain = SP_OPT(ctx, SP_OPT_RETENTION) > 0, inv = ne;
    /* a tetrahedron's det(I + grad u) is its volume after the move over
     * its volume before (x + u is affine on it), so without retention
     * (which needs the rotation) the moved volumes (moved_flat) find both
     * kinds of failure, and the gradient is evaluated only for the element
     * they find: one pass over the elements fewer */
    int by_volume = !retain && m->type == SPROUT_T4;
    if (!by_volume) {
        SP_PRAGMA(omp parallel for schedule(static) num_threads(sp_team()) reduction(min : inv) if (ne >= SP_PAR_MIN))
        for (int e = 0; e < ne; e++) {
            double H[9], F[9], Q[9];
            deformation(m, geom, s.u, e, H, F);
            /* with retention, the step's outputs need the rotation: a
             * deformation gradient that has none counts as inverted */
            if (retain ? sp_polar_rotation(F, Q) != 0 : !(sp_mat3_det(F) > 0))
                inv = e < inv ? e : inv;
        }
    }
    int flat = inv < ne ? ne : moved_flat(m, s.u);
    if (by_volume && flat < ne) {
        double H[9], F[9];
        deformation(m, geom, s.u, flat, H, F);
        if (!(sp_mat3_det(F) > 0))
            inv = flat; /* inverted (or non-finite), not just outgrown */
    }
    if (inv < ne) {
        double H[9], F[9];
        deformation(m, geom, s.u, inv, H, F);
        double det = sp_mat3_det(F);
        if (isnan(det))
            rc = sp_error(ctx, SPROUT_ENAN,
                          "step %d: element %d: the solve gave non-finite displacements "
                          "(sizes beyond what double precision holds in its sums?)",
                          step, inv);
        else
            rc = sp_error(ctx, SPROUT_EINVERT,
                          "step %d: element %d would invert (det(I + grad u) = %.3g <= 0): "
                          "growth per step too large, reduce dt",
                          step, inv, det);
        goto fail;
    }
    if (flat < ne) {
        double V = moved_volume(m, s.u, flat);
        if (V > 0)
            rc = sp_error(ctx, SPROUT_ENAN,
                          "step %d: element %d would have a non-finite volume (%g) after the "
                          "move: coordinates beyond what double precision holds",
                          step, flat, V);
        else
            rc = sp_error(ctx, SPROUT_EINVERT,
                          "step %d: element %d would have volume %.3g <= 0 after the move: "
                          "growth per step too large, reduce dt",
                          step, flat, V);
        goto fail;
    }
    /* 8. the step succeeds: its outputs into the mesh (on the geometry the
     * solve used), then the move */
    attach_fresh(m, &s);
    sp_out_forget(m);
    /* a polarity without its polariser is zero in every element: not
     * stored (an array allocated for it was never written, so never
     * resident) */
    for (int k = 0; k < S_NOUT; k++) {
        int zero = s.keep && ((k == SPROUT_OUT_POLARITY && !(gs.r[0] > 0)) ||
                              (k == SPROUT_OUT_POLARITY2 && !(gs.r[1] > 0)));
        if (zero) {
            free(m->out[k]);
            m->out[k] = NULL;
        }
        m->out_zero[k] = (unsigned char)zero;
    }
    double maxr = commit_outputs(&gs, m, geom, &s, dt, retain);
    if (!s.keep)
        drop_outputs(m);
    else
        m->outputs_dropped = 0;
    SP_PAR_FOR(3 * nv)
    for (int i = 0; i < 3 * nv; i++)
        m->x[i] += s.u[i];
    for (int i = 0; i < 3 * nv; i++)
        s.u[i] /= dt;
    take(&m->out_u, &s.u);
    m->t += dt;
    /* 9. refinement and elision (tetrahedra), after the move */
    if (SP_OPT(ctx, SP_OPT_REFINE) != 0 || SP_OPT(ctx, SP_OPT_ELIDE) != 0) {
        double t3 = sp_now();
        int nsplit = 0, ncoll = 0;
        if (SP_OPT(ctx, SP_OPT_REFINE) != 0 && (rc = sprout_mesh_refine(ctx, m, &nsplit)))
            goto refine_failed;
        if (SP_OPT(ctx, SP_OPT_ELIDE) != 0 && (rc = sprout_mesh_elide(ctx, m, &ncoll)))
            goto refine_failed;
        st.t_refine = sp_now() - t3;
        st.edges_split = nsplit;
        st.edges_collapsed = ncoll;
    }
    st.max_residual_strain_rate = maxr;
    st.vertices = m->nv;
    st.elements = m->ne;
    st.t_total = sp_now() - T0;
    ctx->stats = st;
    goto done;
refine_failed : {
    /* the step itself completed; the mesh is valid and unrefined */
    char msg[sizeof ctx->errmsg];
    memcpy(msg, ctx->errmsg, sizeof msg);
    sp_error(ctx, rc, "step %d: refinement failed: %s", step, msg);
    goto done;
}
fail:
    restore_fields(m, &s, nsaved);
    drop_fresh(m, &s);
done:
    scratch_put(solver, &s);
    return rc;
}

static int retryable(int rc)
{
    return rc == SPROUT_ESTEP || rc == SPROUT_EINVERT || rc == SPROUT_ESOLVE;
}

/* A step of dt, or (option retry_halvings > 0) two steps of dt/2 where
 * the step of dt is refused as too large, inverting, or not solving; each
 * half may be halved again, up to retry_halvings times. */
static int step_retry(sprout_ctx *ctx, sprout_mesh *m, sprout_interaction_fn fn, void *ud,
                      double dt, int step, int depth, double *t_total)
{
    double t0 = sp_now();
    int rc = step_once(ctx, m, fn, ud, dt, step);
    if (rc == SPROUT_OK || !retryable(rc) || depth >= (int)SP_OPT(ctx, SP_OPT_RETRY_HALVINGS)) {
        *t_total += sp_now() - t0;
        return rc;
    }
    sp_log(ctx, "%s; retrying as two steps of dt = %g", ctx->errmsg, dt / 2);
    for (int k = 0; k < 2; k++)
        if ((rc = step_retry(ctx, m, fn, ud, dt / 2, step, depth + 1, t_total)))
            return rc;
    return SPROUT_OK;
}

int sprout_step(sprout_ctx *ctx, sprout_mesh *m, sprout_interaction_fn fn, void *ud)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, m); /* fn may be NULL: no interaction */
    int rc = sp_ctx_enter(ctx, __func__);
    if (rc)
        return rc;
    rc = sp_step(ctx, m, fn, ud);
    sp_ctx_leave(ctx);
    return rc;
}

int sp_step(sprout_ctx *ctx, sprout_mesh *m, sprout_interaction_fn fn, void *ud)
{
    double dt = SP_OPT(ctx, SP_OPT_DT), total = 0;
    if (!(dt > 0))
        return sp_error(ctx, SPROUT_EINVAL, "dt must be positive (got %g)", dt);
    sp_teamctl_begin(&ctx->team, (int)SP_OPT(ctx, SP_OPT_THREADS));
    int threads = ctx->team.cur;
    int rc = step_retry(ctx, m, fn, ud, dt, m->step + 1, 0, &total);
    if (rc == SPROUT_OK) {
        m->step++;
        ctx->stats.t_total = total;
        ctx->stats.threads = threads;
        sp_teamctl_end(&ctx->team, total - ctx->stats.t_interaction, m->nv);
    }
    return rc;
}

/*
 * A host application that embeds sprout through its C API alone: it builds
 * a mesh, grows it with a growth rule written in C (the fig. 6b rule:
 * isotropic growth at rate r^2 of the initial position), and reads the
 * results back. Exits non-zero if anything fails or the answer is off.
 */
#include <math.h>
#include <stdio.h>

#include <sprout.h>

/* the interaction function: called at the start of every step */
static int rule(void *ud, sprout_ctx *ctx, sprout_mesh *m, double t, double dt, int step)
{
    (void)ud; (void)t; (void)dt; (void)step;
    const double *x0 = sprout_mesh_initial_positions(m);
    const char *names[] = {"KPAR", "KPAR2", "KPER"};
    for (int k = 0; k < 3; k++) {
        double *g = sprout_field_write(m, sprout_field_find(m, names[k]));
        if (!g)
            return sprout_set_error(ctx, SPROUT_EINVAL, "no field %s", names[k]);
        for (int i = 0; i < sprout_mesh_num_vertices(m); i++) {
            const double *p = x0 + 3 * i;
            g[i] = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
        }
    }
    return 0;
}

#define TRY(call)                                                                  \
    do {                                                                           \
        if ((call) != SPROUT_OK) {                                                 \
            fprintf(stderr, "host: %s: %s\n", #call, sprout_errmsg(ctx));          \
            return 1;                                                              \
        }                                                                          \
    } while (0)

int main(void)
{
    sprout_ctx *ctx = NULL;
    sprout_mesh *m = NULL;
    if (sprout_ctx_create(&ctx) != SPROUT_OK)
        return 1;
    TRY(sprout_mesh_sphere(ctx, 1.0, 4, &m));
    TRY(sprout_option_set(ctx, "poisson", "0"));
    TRY(sprout_option_set_number(ctx, "dt", 0.05));
    sprout_shape before, after;
    TRY(sprout_mesh_shape(ctx, m, &before));
    for (int s = 0; s < 4; s++)
        TRY(sprout_step(ctx, m, rule, NULL));
    TRY(sprout_mesh_shape(ctx, m, &after));
    /* radial displacement rate at a surface vertex: exact 0.4 r + 0.2 r^3 = 0.6
     * at r = 1 in the first step; after four it is still close */
    const double *u = sprout_mesh_output(m, SPROUT_OUT_DISPLACEMENT_RATE);
    const double *x = sprout_mesh_positions(m);
    int surf = -1;
    for (int i = 0; i < sprout_mesh_num_vertices(m) && surf < 0; i++)
        if (sprout_mesh_vertex_on_surface(m, i))
            surf = i;
    double r = sqrt(x[3 * surf] * x[3 * surf] + x[3 * surf + 1] * x[3 * surf + 1] +
                    x[3 * surf + 2] * x[3 * surf + 2]);
    double ur = (u[3 * surf] * x[3 * surf] + u[3 * surf + 1] * x[3 * surf + 1] +
                 u[3 * surf + 2] * x[3 * surf + 2]) / r;
    printf("host: %d vertices, %d elements; volume %.4f -> %.4f after t = %.2f; surface vertex %d "
           "moves out at %.3f\n",
           sprout_mesh_num_vertices(m), sprout_mesh_num_elements(m), before.volume, after.volume,
           sprout_mesh_time(m), surf, ur);
    int ok = after.volume > before.volume && ur > 0.4 && ur < 0.9;
    sprout_mesh_destroy(&m);
    sprout_ctx_destroy(&ctx);
    return ok ? 0 : 1;
}

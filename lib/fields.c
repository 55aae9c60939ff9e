/*
 * fields.c: morphogens, named per-vertex scalars owned by the mesh
 * (docs/formulation-notes.md).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"
#include "memory.h"

int sprout_field_count(const sprout_mesh *m) { return m ? m->nfields : 0; }

const char *sprout_field_name(const sprout_mesh *m, int f)
{
    return m && f >= 0 && f < m->nfields ? m->fields[f].name : NULL;
}

int sprout_field_find(const sprout_mesh *m, const char *name)
{
    if (!m || !name)
        return -1;
    for (int i = 0; i < m->nfields; i++)
        if (strcmp(m->fields[i].name, name) == 0)
            return i;
    return -1;
}

int sprout_field_add(sprout_ctx *ctx, sprout_mesh *m, const char *name, int *index)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, m);
    SP_CHECK_PTR(ctx, name);
    SP_CHECK_PTR(ctx, index);
    int f = sprout_field_find(m, name);
    if (f >= 0) {
        *index = f;
        return SPROUT_OK;
    }
    size_t len = strlen(name);
    if (len == 0 || len >= SP_MAX_FIELD_NAME)
        return sp_error(ctx, SPROUT_EINVAL, "morphogen name '%s' must have 1 to %d characters",
                        name, SP_MAX_FIELD_NAME - 1);
    for (size_t i = 0; i < len; i++) {
        char c = name[i];
        if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
              c == '_'))
            return sp_error(ctx, SPROUT_EINVAL,
                            "morphogen name '%s': only letters, digits and _ are allowed", name);
    }
    if (m->nfields == m->capfields) {
        int cap = m->capfields ? 2 * m->capfields : 8;
        sp_field *nf = sp_realloc(m->fields, (size_t)cap * sizeof *nf);
        if (!nf)
            return sp_error(ctx, SPROUT_ENOMEM, "out of memory adding morphogen");
        m->fields = nf;
        m->capfields = cap;
    }
    sp_field *fd = &m->fields[m->nfields];
    memset(fd, 0, sizeof *fd);
    memcpy(fd->name, name, len + 1);
    if (!(fd->v = sp_calloc((size_t)m->nv, sizeof *fd->v)))
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory adding morphogen");
    *index = m->nfields++;
    return SPROUT_OK;
}

const double *sprout_field_read(const sprout_mesh *m, int f)
{
    return m && f >= 0 && f < m->nfields ? m->fields[f].v : NULL;
}

double *sprout_field_write(sprout_mesh *m, int f)
{
    if (!m || f < 0 || f >= m->nfields)
        return NULL;
    m->fields[f].was_set = 1;
    return m->fields[f].v;
}

int sprout_field_was_set(const sprout_mesh *m, int f)
{
    return m && f >= 0 && f < m->nfields && m->fields[f].was_set;
}

/* --------------------------------------------------------- dynamics */

static int check_field(sprout_ctx *ctx, const sprout_mesh *m, int f)
{
    if (f < 0 || f >= m->nfields)
        return sp_error(ctx, SPROUT_EINVAL, "no morphogen with index %d (mesh has %d)", f,
                        m->nfields);
    return SPROUT_OK;
}

int sprout_field_set_diffusion(sprout_ctx *ctx, sprout_mesh *m, int f, double D)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, m);
    SP_CHECK_INDEX(ctx, f, m->nfields, "field");
    int rc = check_field(ctx, m, f);
    if (rc)
        return rc;
    if (!(D >= 0) || !isfinite(D))
        return sp_error(ctx, SPROUT_EINVAL,
                        "morphogen %s: diffusion coefficient must be >= 0 (got %g)",
                        m->fields[f].name, D);
    m->fields[f].D = D;
    return SPROUT_OK;
}

int sprout_field_set_decay(sprout_ctx *ctx, sprout_mesh *m, int f, double a)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, m);
    SP_CHECK_INDEX(ctx, f, m->nfields, "field");
    int rc = check_field(ctx, m, f);
    if (rc)
        return rc;
    if (!(a >= 0) || !isfinite(a))
        return sp_error(ctx, SPROUT_EINVAL, "morphogen %s: decay rate must be >= 0 (got %g)",
                        m->fields[f].name, a);
    m->fields[f].decay = a;
    return SPROUT_OK;
}

double sprout_field_diffusion(const sprout_mesh *m, int f)
{
    return m && f >= 0 && f < m->nfields ? m->fields[f].D : NAN;
}

double sprout_field_decay(const sprout_mesh *m, int f)
{
    return m && f >= 0 && f < m->nfields ? m->fields[f].decay : NAN;
}

double *sprout_field_production(sprout_ctx *ctx, sprout_mesh *m, int f)
{
    SP_CHECK_CTX_RET(ctx, NULL);
    SP_CHECK_PTR_RET(ctx, m, NULL);
    SP_CHECK_INDEX_RET(ctx, f, m->nfields, "field", NULL);
    if (check_field(ctx, m, f))
        return NULL;
    sp_field *fd = &m->fields[f];
    if (!fd->prod && !(fd->prod = sp_calloc((size_t)m->nv, sizeof *fd->prod)))
        sp_error(ctx, SPROUT_ENOMEM, "out of memory");
    return fd->prod;
}

int sprout_field_clamp(sprout_ctx *ctx, sprout_mesh *m, int f, int v, int on)
{
    SP_CHECK_CTX(ctx);
    SP_CHECK_PTR(ctx, m);
    SP_CHECK_INDEX(ctx, f, m->nfields, "field");
    SP_CHECK_INDEX(ctx, v, m->nv, "vertex");
    int rc = check_field(ctx, m, f);
    if (rc)
        return rc;
    if (v < 0 || v >= m->nv)
        return sp_error(ctx, SPROUT_EINVAL, "clamp %s: vertex %d out of range (mesh has %d)",
                        m->fields[f].name, v, m->nv);
    sp_field *fd = &m->fields[f];
    if (!fd->clamp && !(fd->clamp = sp_calloc((size_t)m->nv, 1)))
        return sp_error(ctx, SPROUT_ENOMEM, "out of memory");
    fd->clamp[v] = on ? 1 : 0;
    return SPROUT_OK;
}

const unsigned char *sprout_field_clamps(const sprout_mesh *m, int f)
{
    return m && f >= 0 && f < m->nfields ? m->fields[f].clamp : NULL;
}

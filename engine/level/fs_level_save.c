/* fs_level_save.c - fs_world -> level JSON. Written by hand rather than with json_dumps so that the
 * file stays readable (one vertex per line, short numbers) and every number reads back to the same
 * double: the concatenation tool writes computed poses through here and they must survive exactly. */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "level_local.h"
#include "fs_image.h"
#include "fs_io.h"

typedef struct level__out {
    char *buf;
    size_t len, cap;
    bool oom;
    bool nonfinite;  /* a NaN or infinity was met: JSON cannot hold it, the save fails */
    const char *dir; /* the folder the level is saved into (sky files are written relative to it), or NULL */
    char **tex_rel;  /* per texture: the path to write (fs_level_save's copies), or NULL: relative to dir */
    bool mesh_refs;  /* meshes read from a file are written as a reference to it where it can be (fs_level_save_opts) */
    int inlined;     /* meshes read from a file whose triangles were written all the same */
} level__out;

static fs_status level__sky_path(const char *stored, const char *dir, char *out, size_t size, fs_error *err);
static fs_status level__asset_rel(const char *stored, const char *what, const char *dir, char *out, size_t size,
                                  fs_error *err);

static void level__outf(level__out *o, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static void level__outf(level__out *o, const char *fmt, ...)
{
    if (o->oom) return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int k = vsnprintf(o->buf ? o->buf + o->len : NULL, o->buf ? o->cap - o->len : 0, fmt, ap);
        va_end(ap);
        if (k < 0) {
            o->oom = true;
            return;
        }
        if (o->buf && o->len + (size_t)k < o->cap) {
            o->len += (size_t)k;
            return;
        }
        size_t ncap = o->cap ? o->cap * 2 : 65536;
        while (ncap < o->len + (size_t)k + 1) ncap *= 2;
        char *nb = realloc(o->buf, ncap);
        if (!nb) {
            o->oom = true;
            return;
        }
        o->buf = nb;
        o->cap = ncap;
    }
}

static void level__out_double(level__out *o, double v)
{
    if (!isfinite(v)) {
        o->nonfinite = true;
        level__outf(o, "null");
        return;
    }
    if (v == 0.0) v = 0.0; /* no "-0" */
    char tmp[40];
    for (int prec = 15; prec <= 17; prec++) {
        snprintf(tmp, sizeof tmp, "%.*g", prec, v);
        if (strtod(tmp, NULL) == v) break;
    }
    level__outf(o, "%s", tmp);
}

static void level__out_float(level__out *o, float v)
{
    if (!isfinite(v)) {
        o->nonfinite = true;
        level__outf(o, "null");
        return;
    }
    if (v == 0.0f) v = 0.0f;
    char tmp[40];
    for (int prec = 6; prec <= 9; prec++) {
        snprintf(tmp, sizeof tmp, "%.*g", prec, (double)v);
        if ((float)strtod(tmp, NULL) == v) break;
    }
    level__outf(o, "%s", tmp);
}

static void level__out_string(level__out *o, const char *s)
{
    level__outf(o, "\"");
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '"' || *p == '\\') level__outf(o, "\\%c", *p);
        else if (*p < 0x20) level__outf(o, "\\u%04x", *p);
        else level__outf(o, "%c", *p);
    }
    level__outf(o, "\"");
}

static void level__out_vec(level__out *o, int count, const double *v)
{
    level__outf(o, "[");
    for (int i = 0; i < count; i++) {
        if (i) level__outf(o, ", ");
        level__out_double(o, v[i]);
    }
    level__outf(o, "]");
}

static void level__out_fvec(level__out *o, int count, const float *v)
{
    level__outf(o, "[");
    for (int i = 0; i < count; i++) {
        if (i) level__outf(o, ", ");
        level__out_float(o, v[i]);
    }
    level__outf(o, "]");
}

/* ---------------------------------------------------------------- names */

/* Names the file uses for references: the world's own, or a made-up one when it is empty or
 * repeats an earlier name (a world built in code need not name things). */
typedef struct level__names {
    char (*mat)[72];
    char (*poly)[72];
} level__names;

static void level__make_names(const fs_world *w, level__names *nm)
{
    for (int i = 0; i < w->nmaterials; i++) {
        const char *s = w->materials[i].name;
        bool dup = s[0] == '\0';
        for (int j = 0; j < i && !dup; j++) dup = strcmp(nm->mat[j], s) == 0;
        if (dup) snprintf(nm->mat[i], sizeof nm->mat[i], "material%d", i);
        else snprintf(nm->mat[i], sizeof nm->mat[i], "%s", s);
    }
    for (int i = 0; i < w->npolytopes; i++) {
        const char *s = w->polytopes[i].name;
        bool dup = s[0] == '\0';
        for (int j = 0; j < i && !dup; j++) dup = strcmp(nm->poly[j], s) == 0;
        if (dup) snprintf(nm->poly[i], sizeof nm->poly[i], "polytope%d", i);
        else snprintf(nm->poly[i], sizeof nm->poly[i], "%s", s);
    }
}

static void level__out_facet(level__out *o, const fs_world *w, int poly, int facet)
{
    static const char *const names[6] = { "-x", "+x", "-y", "+y", "-z", "+z" };
    if (w->polytopes[poly].is_box && facet >= 0 && facet < 2 * w->m) level__outf(o, "\"%s\"", names[facet]);
    else level__outf(o, "%d", facet);
}

/* ---------------------------------------------------------------- meshes */

typedef struct level__corner {
    double p[3];
    double uv[2]; /* corners weld only when their texture coordinates agree too (0 without them) */
    int idx;
} level__corner;

static int level__corner_cmp(const void *pa, const void *pb)
{
    const level__corner *a = pa, *b = pb;
    for (int k = 0; k < 3; k++) {
        if (a->p[k] < b->p[k]) return -1;
        if (a->p[k] > b->p[k]) return 1;
    }
    for (int k = 0; k < 2; k++) {
        if (a->uv[k] < b->uv[k]) return -1;
        if (a->uv[k] > b->uv[k]) return 1;
    }
    return a->idx < b->idx ? -1 : a->idx > b->idx;
}

/* The world keeps triangle soup; weld exactly equal corners so the file lists each vertex once. */
static fs_status level__out_mesh(level__out *o, const fs_world *w, const fs_object *ob, const char *ind,
                                 fs_error *err)
{
    int nc = 3 * ob->tri_count;
    level__corner *cs = malloc((size_t)(nc ? nc : 1) * sizeof *cs);
    int *group = malloc((size_t)(nc ? nc : 1) * sizeof *group);
    int *order = malloc((size_t)(nc ? nc : 1) * sizeof *order);
    if (!cs || !group || !order) {
        free(cs);
        free(group);
        free(order);
        return fs_error_set(err, FS_ERR_NOMEM, "out of memory saving a mesh");
    }
    for (int t = 0; t < ob->tri_count; t++)
        for (int k = 0; k < 3; k++) {
            level__corner *cn = &cs[3 * t + k];
            memcpy(cn->p, w->tris[ob->first_tri + t].v[k], sizeof cn->p);
            memcpy(cn->uv, w->tris[ob->first_tri + t].uv[k], sizeof cn->uv);
            cn->idx = 3 * t + k;
        }
    qsort(cs, (size_t)nc, sizeof *cs, level__corner_cmp);
    /* group[corner] = the first corner (in file order) with the same position */
    for (int i = 0; i < nc;) {
        int j = i;
        while (j < nc && memcmp(cs[j].p, cs[i].p, sizeof cs[i].p) == 0 && memcmp(cs[j].uv, cs[i].uv, sizeof cs[i].uv) == 0)
            j++;
        for (int k = i; k < j; k++) group[cs[k].idx] = cs[i].idx; /* cs sorted by idx within equal p */
        i = j;
    }
    int nv = 0;
    for (int i = 0; i < nc; i++) order[i] = -1;
    level__outf(o, "%s  \"vertices\": [", ind);
    for (int i = 0; i < nc; i++)
        if (group[i] == i) {
            order[i] = nv;
            const double *p = w->tris[ob->first_tri + i / 3].v[i % 3];
            level__outf(o, "%s\n%s    ", nv ? "," : "", ind);
            level__out_vec(o, 3, p);
            nv++;
        }
    if (ob->has_uv) {
        level__outf(o, "\n%s  ],\n%s  \"uvs\": [", ind, ind);
        int k = 0;
        for (int i = 0; i < nc; i++)
            if (group[i] == i) {
                level__outf(o, "%s\n%s    ", k++ ? "," : "", ind);
                level__out_vec(o, 2, w->tris[ob->first_tri + i / 3].uv[i % 3]);
            }
    }
    level__outf(o, "\n%s  ],\n%s  \"triangles\": [", ind, ind);
    for (int t = 0; t < ob->tri_count; t++) {
        level__outf(o, "%s%s", t ? "," : "", t % 8 == 0 ? "\n" : " ");
        if (t % 8 == 0) level__outf(o, "%s    ", ind);
        level__outf(o, "[%d, %d, %d]", order[group[3 * t]], order[group[3 * t + 1]], order[group[3 * t + 2]]);
    }
    level__outf(o, "\n%s  ]", ind);
    free(cs);
    free(group);
    free(order);
    return FS_OK;
}

/* A mesh read from a file, written as that file and its placement (with mesh_refs): the path is
 * the file's relative to the output folder, as for a sky map, so it must lie inside that folder's
 * content root; where it does not, false (the caller writes the triangles). The loader computes the
 * same vertices from the same file and numbers, so the level loads to the same triangles bit for
 * bit; fs_level_save_opts checks that on the text before writing it. */
static fs_status level__out_mesh_ref(level__out *o, const fs_world *w, const fs_object *ob, bool *written, fs_error *err)
{
    *written = false;
    if (!o->mesh_refs || ob->mesh_file <= 0 || ob->mesh_file > w->nmesh_files) return FS_OK;
    const fs_mesh_file *mf = &w->mesh_files[ob->mesh_file - 1];
    char rel[FS_IO_PATH_MAX], root[FS_IO_PATH_MAX], got[FS_IO_PATH_MAX], probe[FS_IO_PATH_MAX + 16];
    /* a file gone since it was read is an error, not a reason to write the triangles: the level
     * asked for refers to it */
    if (access(mf->path, R_OK) != 0)
        return fs_error_set(err, FS_ERR_IO, "cannot save: the mesh file \"%.300s\" of mesh \"%s\" cannot be read any more: %s",
                            mf->path, ob->name, strerror(errno));
    fs_error e2;
    memset(&e2, 0, sizeof e2);
    if (level__asset_rel(mf->path, "mesh file", o->dir, rel, sizeof rel, &e2) != FS_OK) return FS_OK;
    /* and it resolves back to the same file by the loader's rule */
    snprintf(probe, sizeof probe, "%s/level.json", o->dir ? o->dir : ".");
    if (fs_io_content_root(probe, NULL, root, &e2) != FS_OK || fs_io_resolve(root, o->dir ? o->dir : ".", rel, got, &e2) != FS_OK ||
        strcmp(got, mf->path) != 0)
        return FS_OK;
    *written = true;
    level__outf(o, ", \"file\": ");
    level__out_string(o, rel);
    level__outf(o, ", \"translate\": ");
    level__out_vec(o, 3, mf->translate);
    level__outf(o, ", \"scale\": ");
    level__out_double(o, mf->scale);
    level__outf(o, ", \"rotate_z\": ");
    level__out_double(o, mf->rotate_z);
    return FS_OK;
}

/* ---------------------------------------------------------------- doors */

/* map[i] = the vertex of the twin's patch that door d's patch vertex i lands on. */
static fs_status level__door_map(const fs_door *d, const fs_door *t, int *map, fs_error *err)
{
    bool used[FS_MAX_PATCH_VERTS] = { false };
    if (d->npatch != t->npatch)
        return fs_error_set(err, FS_ERR_INTERNAL, "door patches of twins differ in vertex count (%d, %d)", d->npatch,
                            t->npatch);
    for (int i = 0; i < d->npatch; i++) {
        double q[3];
        fs_door_map_point(d, d->patch[i], q);
        int best = -1;
        double bd = INFINITY;
        for (int j = 0; j < t->npatch; j++) {
            double dd = 0;
            for (int k = 0; k < 3; k++) dd += (q[k] - t->patch[j][k]) * (q[k] - t->patch[j][k]);
            if (dd < bd) {
                bd = dd;
                best = j;
            }
        }
        if (best < 0 || used[best])
            return fs_error_set(err, FS_ERR_INTERNAL, "cannot recover the vertex map of a door (patch vertex %d)", i);
        used[best] = true;
        map[i] = best;
    }
    return FS_OK;
}

/* A patch equal to its whole facet (same vertices, same order) is written as no patch. */
static bool level__is_whole_facet(const fs_world *w, int poly, int facet, const fs_door *d)
{
    const fs_polytope *p = &w->polytopes[poly];
    const fs_facet *f = &p->facets[facet];
    if (d->npatch != f->nverts) return false;
    for (int i = 0; i < d->npatch; i++)
        for (int k = 0; k < w->m; k++)
            if (d->patch[i][k] != p->verts[f->verts[i]][k]) return false;
    return true;
}

static void level__out_end(level__out *o, const fs_world *w, const level__names *nm, const char *key,
                           const fs_door *d)
{
    level__outf(o, "\"%s\": {\"polytope\": ", key);
    level__out_string(o, nm->poly[d->from]);
    level__outf(o, ", \"facet\": ");
    level__out_facet(o, w, d->from, d->facet);
    if (!level__is_whole_facet(w, d->from, d->facet, d)) {
        level__outf(o, ", \"patch\": [");
        for (int i = 0; i < d->npatch; i++) {
            if (i) level__outf(o, ", ");
            level__out_vec(o, w->m, d->patch[i]);
        }
        level__outf(o, "]");
    }
    level__outf(o, "}");
}

/* ---------------------------------------------------------------- the document */

static fs_status level__emit(const fs_world *w, level__out *o, const level__names *nm, fs_error *err)
{
    const int m = w->m;
    fs_status st = FS_OK;
    bool any_pose = false, all_pose = w->npolytopes > 0;
    for (int i = 0; i < w->npolytopes; i++) {
        any_pose |= w->polytopes[i].pose.valid;
        all_pose &= w->polytopes[i].pose.valid;
    }
    if (any_pose && !all_pose)
        return fs_error_set(err, FS_ERR_VALUE, "cannot save: some polytopes have a pose and some do not (a level "
                                               "gives every polytope a pose or none)");
    if (any_pose && (w->n <= m || w->n > FS_NMAX))
        return fs_error_set(err, FS_ERR_VALUE, "cannot save: the world has poses but n = %d (need %d < n <= %d)",
                            w->n, m, FS_NMAX);

    level__outf(o, "{\n  \"format\": \"%s\",\n", FS_LEVEL_FORMAT);
    if (w->name[0]) {
        level__outf(o, "  \"name\": ");
        level__out_string(o, w->name);
        level__outf(o, ",\n");
    }
    level__outf(o, "  \"manifold_dim\": %d,\n", m);
    if (any_pose) level__outf(o, "  \"embedding_dim\": %d,\n", w->n);

    level__outf(o, "  \"materials\": {");
    for (int i = 0; i < w->nmaterials; i++) {
        const fs_material *mt = &w->materials[i];
        level__outf(o, "%s\n    ", i ? "," : "");
        level__out_string(o, nm->mat[i]);
        level__outf(o, ": {\"diffuse\": ");
        level__out_fvec(o, 3, mt->diffuse);
        level__outf(o, ", \"specular\": ");
        level__out_fvec(o, 3, mt->specular);
        level__outf(o, ", \"shininess\": ");
        level__out_float(o, mt->shininess);
        if (mt->checker_scale > 0) {
            level__outf(o, ",\n      \"checker\": {\"color\": ");
            level__out_fvec(o, 3, mt->checker_color);
            level__outf(o, ", \"scale\": ");
            level__out_float(o, mt->checker_scale);
            level__outf(o, "}");
        }
        if (mt->emission[0] != 0 || mt->emission[1] != 0 || mt->emission[2] != 0) {
            level__outf(o, ", \"emission\": ");
            level__out_fvec(o, 3, mt->emission);
        }
        if (mt->reflectivity != 0) {
            level__outf(o, ", \"reflectivity\": ");
            level__out_float(o, mt->reflectivity);
        }
        if (mt->transparency != 0) {
            level__outf(o, ", \"transparency\": ");
            level__out_float(o, mt->transparency);
        }
        if (mt->ior != 1.5f) {
            level__outf(o, ", \"ior\": ");
            level__out_float(o, mt->ior);
        }
        if (mt->texture > 0 && mt->texture <= w->ntextures) {
            const fs_texture *tx = &w->textures[mt->texture - 1];
            char rel[2200];
            /* relative to the saved level's folder (save_string: to the current folder, where a level
             * loaded from a name without a folder resolves it) */
            if (o->tex_rel && o->tex_rel[mt->texture - 1]) snprintf(rel, sizeof rel, "%s", o->tex_rel[mt->texture - 1]);
            else if ((st = level__sky_path(tx->path, o->dir, rel, sizeof rel, err)) != FS_OK) return st;
            level__outf(o, ",\n      \"texture\": {\"file\": ");
            level__out_string(o, rel);
            level__outf(o, ", \"wrap\": \"%s\"}", tx->wrap == FS_TEX_CLAMP ? "clamp" : "repeat");
        }
        level__outf(o, "}");
    }
    level__outf(o, "\n  },\n  \"polytopes\": [");

    for (int pi = 0; pi < w->npolytopes && !st; pi++) {
        const fs_polytope *p = &w->polytopes[pi];
        level__outf(o, "%s\n    {\n      \"name\": ", pi ? "," : "");
        level__out_string(o, nm->poly[pi]);
        if (p->is_box) {
            level__outf(o, ",\n      \"box\": ");
            level__out_vec(o, m, p->box_size);
        } else {
            level__outf(o, ",\n      \"vertices\": [");
            for (int v = 0; v < p->nverts; v++) {
                level__outf(o, "%s", v ? ", " : "");
                level__out_vec(o, m, p->verts[v]);
            }
            level__outf(o, "],\n      \"facets\": [");
            for (int f = 0; f < p->nfacets; f++) {
                level__outf(o, "%s[", f ? ", " : "");
                for (int k = 0; k < p->facets[f].nverts; k++)
                    level__outf(o, "%s%d", k ? ", " : "", p->facets[f].verts[k]);
                level__outf(o, "]");
            }
            level__outf(o, "]");
        }
        /* The default material is the most common one, the rest are overrides. */
        int best = p->nfacets > 0 ? p->facets[0].material : 0, best_count = 0;
        for (int f = 0; f < p->nfacets; f++) {
            int cnt = 0;
            for (int g = 0; g < p->nfacets; g++) cnt += p->facets[g].material == p->facets[f].material;
            if (cnt > best_count) {
                best_count = cnt;
                best = p->facets[f].material;
            }
        }
        if (best < 0 || best >= w->nmaterials) {
            st = fs_error_set(err, FS_ERR_VALUE, "cannot save: polytope %d has a facet with material %d of %d", pi,
                              best, w->nmaterials);
            break;
        }
        level__outf(o, ",\n      \"material\": ");
        level__out_string(o, nm->mat[best]);
        if (best_count < p->nfacets) {
            level__outf(o, ",\n      \"facet_materials\": {");
            bool first = true;
            for (int f = 0; f < p->nfacets; f++) {
                int mi = p->facets[f].material;
                if (mi == best) continue;
                if (mi < 0 || mi >= w->nmaterials) {
                    st = fs_error_set(err, FS_ERR_VALUE, "cannot save: facet %d of polytope %d has material %d of %d",
                                      f, pi, mi, w->nmaterials);
                    break;
                }
                level__outf(o, "%s\"%d\": ", first ? "" : ", ", f);
                level__out_string(o, nm->mat[mi]);
                first = false;
            }
            level__outf(o, "}");
            if (st) break;
        }
        bool uv_first = true;
        for (int f = 0; f < p->nfacets; f++) {
            int fi = p->facets[f].uv_frame - 1;
            if (fi < 0 || fi >= w->nfacet_uvs) continue;
            const fs_facet_uv *fu = &w->facet_uvs[fi];
            level__outf(o, "%s\"%d\": {\"origin\": ", uv_first ? ",\n      \"facet_uv\": {" : ",\n                   ", f);
            level__out_vec(o, m, fu->origin);
            level__outf(o, ", \"u\": ");
            level__out_vec(o, m, fu->u);
            level__outf(o, ", \"v\": ");
            level__out_vec(o, m, fu->v);
            level__outf(o, "}");
            uv_first = false;
        }
        if (!uv_first) level__outf(o, "}");
        if (any_pose) {
            const fs_pose *ps = &p->pose;
            level__outf(o, ",\n      \"pose\": {\"origin\": ");
            level__out_vec(o, w->n, ps->origin.v);
            for (int part = 0; part < 2; part++) {
                level__outf(o, ",\n               \"%s\": [", part ? "normals" : "tangents");
                int c0 = part ? m : 0, c1 = part ? w->n : m;
                for (int col = c0; col < c1; col++) {
                    double v[FS_NMAX];
                    for (int r = 0; r < w->n; r++) v[r] = ps->frame.m[r][col];
                    level__outf(o, "%s", col > c0 ? ", " : "");
                    level__out_vec(o, w->n, v);
                }
                level__outf(o, "]");
            }
            level__outf(o, "}");
        }

        bool first = true;
        for (int oi = 0; oi < w->nobjects && !st; oi++) {
            const fs_object *ob = &w->objects[oi];
            if (ob->polytope != pi) continue;
            level__outf(o, "%s\n        {\"type\": \"%s\"", first ? ",\n      \"objects\": [" : ",",
                        ob->kind == FS_OBJ_BOX ? "box" : ob->kind == FS_OBJ_SPHERE ? "sphere"
                                                                                   : "mesh");
            first = false;
            if (ob->name[0]) {
                level__outf(o, ", \"name\": ");
                level__out_string(o, ob->name);
            }
            if (ob->material < 0 || ob->material >= w->nmaterials) {
                st = fs_error_set(err, FS_ERR_VALUE, "cannot save: object %d has material %d of %d", oi, ob->material,
                                  w->nmaterials);
                break;
            }
            level__outf(o, ", \"material\": ");
            level__out_string(o, nm->mat[ob->material]);
            if (ob->kind == FS_OBJ_BOX) {
                level__outf(o, ", \"min\": ");
                level__out_vec(o, m, ob->bmin);
                level__outf(o, ", \"max\": ");
                level__out_vec(o, m, ob->bmax);
            } else if (ob->kind == FS_OBJ_SPHERE) {
                level__outf(o, ", \"center\": ");
                level__out_vec(o, m, ob->center);
                level__outf(o, ", \"radius\": ");
                level__out_double(o, ob->radius);
            } else {
                bool ref = false;
                st = level__out_mesh_ref(o, w, ob, &ref, err);
                if (!st && !ref) {
                    if (o->mesh_refs && ob->mesh_file > 0) o->inlined++;
                    level__outf(o, ",\n");
                    st = level__out_mesh(o, w, ob, "        ", err);
                    level__outf(o, "\n        ");
                }
            }
            level__outf(o, "}");
        }
        if (!first) level__outf(o, "\n      ]");
        first = true;
        for (int li = 0; li < w->nlights && !st; li++) {
            const fs_light *l = &w->lights[li];
            if (l->polytope != pi) continue;
            level__outf(o, "%s\n        {\"position\": ", first ? ",\n      \"lights\": [" : ",");
            first = false;
            level__out_vec(o, m, l->pos);
            level__outf(o, ", \"color\": ");
            level__out_fvec(o, 3, l->color);
            level__outf(o, ", \"intensity\": ");
            level__out_float(o, l->intensity);
            level__outf(o, ", \"falloff\": ");
            level__out_float(o, l->falloff);
            level__outf(o, "}");
        }
        if (!first) level__outf(o, "\n      ]");
        char rel[FS_IO_PATH_MAX];
        if (!st && p->sky >= 0 && p->sky < w->nskies) st = level__sky_path(w->skies[p->sky].path, o->dir, rel, sizeof rel, err);
        if (!st && p->sky >= 0 && p->sky < w->nskies) {
            level__outf(o, ",\n      \"sky\": {\"file\": ");
            level__out_string(o, rel);
            level__outf(o, ", \"rotation\": ");
            level__out_double(o, p->sky_rotation_deg);
            level__outf(o, ", \"intensity\": ");
            level__out_float(o, p->sky_intensity);
            level__outf(o, ", \"open\": [");
            bool f1 = true;
            for (int f = 0; f < p->nfacets; f++)
                if (p->sky_open >> f & 1u) {
                    level__outf(o, "%s%d", f1 ? "" : ", ", f);
                    f1 = false;
                }
            level__outf(o, "]}");
        }
        level__outf(o, "\n    }");
    }
    if (st) return st;
    level__outf(o, "\n  ],\n  \"doors\": [");
    bool first = true;
    for (int di = 0; di < w->ndoors; di++) {
        const fs_door *d = &w->doors[di];
        if (d->twin < 0 || d->twin >= w->ndoors)
            return fs_error_set(err, FS_ERR_VALUE, "cannot save: door %d has no twin", di);
        if (d->twin < di) continue; /* written with its twin */
        const fs_door *t = &w->doors[d->twin];
        int map[FS_MAX_PATCH_VERTS];
        if ((st = level__door_map(d, t, map, err))) return st;
        level__outf(o, "%s\n    {", first ? "" : ",");
        first = false;
        level__out_end(o, w, nm, "a", d);
        level__outf(o, ",\n     ");
        level__out_end(o, w, nm, "b", t);
        bool identity = true;
        for (int i = 0; i < d->npatch; i++) identity &= map[i] == i;
        /* A whole-facet side is re-derived in facet vertex order: the map must stay explicit then. */
        if (!identity) {
            level__outf(o, ",\n     \"map\": [");
            for (int i = 0; i < d->npatch; i++) level__outf(o, "%s%d", i ? ", " : "", map[i]);
            level__outf(o, "]");
        }
        /* an orientation-reversing gluing loads only when it says so (level_door.c) */
        if (fs_door_reverses_orientation(w, d)) level__outf(o, ",\n     \"mirror\": true");
        /* a face made by cutting a room (foldspace concat): not counted as a crossing */
        if (d->cut) level__outf(o, ",\n     \"cut\": true");
        level__outf(o, "}");
    }
    level__outf(o, "%s],\n", first ? "" : "\n  ");

    const fs_camera *cam = &w->camera;
    if (cam->polytope < 0 || cam->polytope >= w->npolytopes)
        return fs_error_set(err, FS_ERR_VALUE, "cannot save: the camera is in polytope %d of %d", cam->polytope,
                            w->npolytopes);
    level__outf(o, "  \"camera\": {\"polytope\": ");
    level__out_string(o, nm->poly[cam->polytope]);
    level__outf(o, ", \"position\": ");
    level__out_vec(o, m, cam->pos);
    level__outf(o, ", \"view\": ");
    level__out_vec(o, m, cam->view);
    if (m == 3) {
        level__outf(o, ", \"up\": ");
        level__out_vec(o, 3, cam->up);
    }
    level__outf(o, ", \"fov\": ");
    level__out_double(o, cam->fov_deg);
    level__outf(o, "},\n");
    const fs_render_settings *r = &w->render;
    level__outf(o, "  \"render\": {\"max_crossings\": %d, \"max_distance\": ", r->max_crossings);
    level__out_double(o, r->max_distance);
    level__outf(o, ", \"background\": ");
    level__out_fvec(o, 3, r->background);
    level__outf(o, ", \"ambient\": ");
    level__out_fvec(o, 3, r->ambient);
    level__outf(o, "}\n}\n");
    return FS_OK;
}

/* A sky file as the saved level must name it so that the level loads from where it is written: the
 * map's canonical path relative to the output folder (the current folder for a string). The loader
 * resolves it inside the content root of that folder (fs_io.h), so a map outside that root is
 * refused here rather than written into a level that would not load. */
static fs_status level__sky_path(const char *stored, const char *dir, char *out, size_t size, fs_error *err)
{
    return level__asset_rel(stored, "sky map", dir, out, size, err);
}

/* The same for any asset file of the level (`what` names it in messages: "sky map", "mesh file"). */
static fs_status level__asset_rel(const char *stored, const char *what, const char *dir, char *out, size_t size,
                                  fs_error *err)
{
    char d[FS_IO_PATH_MAX], probe[FS_IO_PATH_MAX + 16], root[FS_IO_PATH_MAX];
    char *f = realpath(stored, NULL);
    if (!f) return fs_error_set(err, FS_ERR_IO, "cannot save the %s \"%.300s\": %s", what, stored, strerror(errno));
    if (!realpath(dir ? dir : ".", d)) {
        fs_status st = fs_error_set(err, FS_ERR_IO, "output folder \"%.300s\": %s", dir ? dir : ".", strerror(errno));
        free(f);
        return st;
    }
    snprintf(probe, sizeof probe, "%s/level.json", d);
    fs_status st = fs_io_content_root(probe, NULL, root, err);
    size_t rn = st ? 0 : strlen(root);
    if (!st && !(strncmp(f, root, rn) == 0 && (f[rn] == '/' || (rn == 1 && root[0] == '/'))))
        st = fs_error_set(err, FS_ERR_VALUE, "cannot save: the %s \"%.300s\" is outside the content root \"%.300s\" "
                                             "of the output folder, so the saved level would not load (save it below the folder holding "
                                             "the file, or put a %s file in a folder above both)",
                          what, f, root, FS_IO_ROOT_MARKER);
    if (st) {
        free(f);
        return st;
    }
    /* the common leading folders of d and f: "/a/b" of "/a/b/c" and "/a/b/y/z.exr" */
    size_t cf = 0, dn = strlen(d);
    if (dn == 1) dn = 0; /* d is "/" */
    for (size_t i = 0;; i++) {
        bool d_end = i == dn || d[i] == '/', f_end = f[i] == '/';
        if (d_end && f_end) cf = i;
        if (i == dn || f[i] == '\0' || d[i] != f[i]) break;
    }
    size_t len = 0;
    out[0] = '\0';
    for (size_t i = cf; i < dn; i++) /* one "../" per folder of d below the common part */
        if (d[i] == '/' && len + 4 < size) {
            memcpy(out + len, "../", 4);
            len += 3;
        }
    int k = snprintf(out + len, size - len, "%s", f + cf + 1);
    free(f);
    if (k < 0 || (size_t)k >= size - len) return fs_error_set(err, FS_ERR_LIMIT, "%s path too long to save", what);
    return FS_OK;
}

static fs_status level__save_string_in(const fs_world *w, const char *dir, char **tex_rel, level__out *o,
                                       char **out_text, fs_error *err);

fs_status fs_level_save_string(const fs_world *w, char **out_text, fs_error *err)
{
    level__out o = { 0 };
    return level__save_string_in(w, NULL, NULL, &o, out_text, err);
}

/* ---------------------------------------------------------------- textures beside a saved level */

/* A saved level must load, and its texture paths must resolve inside its own content root
 * (docs/level-format.md "Saving"). A texture that lies outside the destination's root (a level
 * saved into /tmp, a concat output elsewhere) is copied beside the level as
 * <level name>.texture<k><extension>, byte for byte, written atomically; an existing file of that
 * name is reused only when it holds the same bytes, else the save fails. copied[k] is set for the
 * files this call created (removed again when the save fails). */
static fs_status level__place_textures(const fs_world *w, const char *path, const char *dir, char **tex_rel,
                                       bool *copied, fs_error *err)
{
    char root[FS_IO_PATH_MAX], got[FS_IO_PATH_MAX];
    fs_error e2;
    memset(&e2, 0, sizeof e2);
    bool have_root = fs_io_content_root(path, NULL, root, &e2) == FS_OK;
    const char *slash = strrchr(path, '/');
    const char *base = slash ? slash + 1 : path;
    size_t blen = strlen(base);
    if (blen > 5 && strcmp(base + blen - 5, ".json") == 0) blen -= 5;
    for (int k = 0; k < w->ntextures; k++) {
        bool used = false;
        for (int i = 0; i < w->nmaterials; i++) used = used || w->materials[i].texture == k + 1;
        if (!used) continue;
        const fs_texture *t = &w->textures[k];
        char rel[2200];
        memset(&e2, 0, sizeof e2);
        /* reachable as it is (the sky rule: relative to the output folder, inside its content root) */
        if (level__sky_path(t->path, dir, rel, sizeof rel, &e2) == FS_OK && have_root &&
            fs_io_resolve(root, dir, rel, got, &e2) == FS_OK)
            continue;
        const char *dot = strrchr(t->path, '.'), *tslash = strrchr(t->path, '/');
        const char *ext = dot && (!tslash || dot > tslash) && strlen(dot) <= 8 ? dot : "";
        char name[600], dst[FS_IO_PATH_MAX + 700];
        snprintf(name, sizeof name, "%.*s.texture%d%s", (int)(blen < 500 ? blen : 500), base, k, ext);
        snprintf(dst, sizeof dst, "%s/%s", dir, name);
        char *src = NULL, *old = NULL;
        size_t n = 0, on = 0;
        fs_status st = fs_io_read_file(t->path, FS_IMAGE_TEXTURE_MAX_BYTES, "the texture", &src, &n, err);
        if (st) return st;
        struct stat sb;
        if (lstat(dst, &sb) == 0) {
            memset(&e2, 0, sizeof e2);
            bool same = fs_io_read_file(dst, FS_IMAGE_TEXTURE_MAX_BYTES, "the texture", &old, &on, &e2) == FS_OK &&
                        on == n && memcmp(old, src, n) == 0;
            free(old);
            if (!same) {
                free(src);
                return fs_error_set(err, FS_ERR_IO, "the texture \"%s\" is outside the saved level's content root and "
                                                    "would be copied beside it as \"%s\", which exists with other contents",
                                    t->path, dst);
            }
        } else {
            char tmp[sizeof dst + 16];
            snprintf(tmp, sizeof tmp, "%s.tmp.XXXXXX", dst);
            int fd = mkstemp(tmp);
            if (fd < 0) {
                free(src);
                return fs_error_set(err, FS_ERR_IO, "cannot copy the texture beside the level (%s): %s", dst, strerror(errno));
            }
            size_t done = 0;
            while (done < n && !st) {
                ssize_t wr = write(fd, src + done, n - done);
                if (wr < 0 && errno == EINTR) continue;
                if (wr <= 0) st = fs_error_set(err, FS_ERR_IO, "cannot write %s: %s", tmp, strerror(errno));
                else done += (size_t)wr;
            }
            if (!st && fchmod(fd, 0644) != 0) st = fs_error_set(err, FS_ERR_IO, "cannot chmod %s: %s", tmp, strerror(errno));
            if (close(fd) != 0 && !st) st = fs_error_set(err, FS_ERR_IO, "cannot close %s: %s", tmp, strerror(errno));
            if (!st && rename(tmp, dst) != 0) st = fs_error_set(err, FS_ERR_IO, "cannot rename %s: %s", tmp, strerror(errno));
            if (st) {
                unlink(tmp);
                free(src);
                return st;
            }
            copied[k] = true;
        }
        free(src);
        tex_rel[k] = strdup(name);
        if (!tex_rel[k]) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    }
    return FS_OK;
}

/* o: zeroed, with mesh_refs set as wanted; its buffer becomes *out_text. */
static fs_status level__save_string_in(const fs_world *w, const char *dir, char **tex_rel, level__out *o,
                                       char **out_text, fs_error *err)
{
    fs_error local;
    if (!err) err = &local;
    memset(err, 0, sizeof *err);
    if (out_text) *out_text = NULL;
    if (!w || !out_text) return fs_error_set(err, FS_ERR_INTERNAL, "fs_level_save_string: NULL argument");
    level__names nm = { malloc(sizeof *nm.mat * (size_t)(w->nmaterials + 1)),
                        malloc(sizeof *nm.poly * (size_t)(w->npolytopes + 1)) };
    o->dir = dir;
    o->tex_rel = tex_rel;
    fs_status st;
    if (!nm.mat || !nm.poly) {
        st = fs_error_set(err, FS_ERR_NOMEM, "out of memory saving the level");
    } else {
        level__make_names(w, &nm);
        st = level__emit(w, o, &nm, err);
        if (!st && o->oom) st = fs_error_set(err, FS_ERR_NOMEM, "out of memory writing the level text");
        if (!st && o->nonfinite)
            st = fs_error_set(err, FS_ERR_VALUE, "cannot save: the world holds a NaN or infinity, which JSON cannot "
                                                 "represent");
    }
    free(nm.mat);
    free(nm.poly);
    if (st) {
        free(o->buf);
        o->buf = NULL;
        return st;
    }
    *out_text = o->buf;
    o->buf = NULL;
    return FS_OK;
}

/* The level read back from a text written with mesh references holds, for every mesh, exactly the
 * triangles of w (objects in the same order per polytope: the saver writes them so and the loader's
 * sort is stable). A mesh file that changed since w was read would make another level. */
static fs_status level__same_meshes(const fs_world *w, const fs_world *back, fs_error *err)
{
    if (back->npolytopes != w->npolytopes || back->nobjects != w->nobjects)
        return fs_error_set(err, FS_ERR_INTERNAL, "the level read back has %d objects, the world %d", back->nobjects,
                            w->nobjects);
    for (int pi = 0; pi < w->npolytopes; pi++) {
        int k = 0;
        for (int oi = 0; oi < w->nobjects; oi++) {
            const fs_object *a = &w->objects[oi];
            if (a->polytope != pi) continue;
            const fs_object *b = &back->objects[back->polytopes[pi].first_object + k++];
            if (a->kind != FS_OBJ_MESH || a->mesh_file <= 0) continue;
            const char *file = a->mesh_file <= w->nmesh_files ? w->mesh_files[a->mesh_file - 1].path : "?";
            if (b->kind != FS_OBJ_MESH || b->tri_count != a->tri_count || b->has_uv != a->has_uv ||
                memcmp(back->tris + b->first_tri, w->tris + a->first_tri, sizeof *w->tris * (size_t)a->tri_count) != 0)
                return fs_error_set(err, FS_ERR_IO, "the mesh file \"%.300s\" of mesh \"%s\" no longer gives the triangles "
                                                    "the world holds (did it change since the level was read?)",
                                    file, a->name);
        }
    }
    return FS_OK;
}

void fs_level_free_string(char *text) { free(text); }

fs_status fs_level_save(const fs_world *w, const char *path, fs_error *err)
{
    return fs_level_save_opts(w, path, NULL, err);
}

fs_status fs_level_save_opts(const fs_world *w, const char *path, fs_level_save_options *opts, fs_error *err)
{
    fs_error local;
    if (!err) err = &local;
    level__out o = { 0 };
    o.mesh_refs = opts && opts->mesh_files;
    if (opts) opts->meshes_inlined = 0;
    char *text = NULL;
    char dir[4096] = ".";
    const char *slash = path ? strrchr(path, '/') : NULL;
    if (slash) snprintf(dir, sizeof dir, "%.*s", slash == path ? 1 : (int)(slash - path), path);
    if (!path || !w) return fs_error_set(err, FS_ERR_INTERNAL, "fs_level_save: NULL argument");
    char **tex_rel = calloc((size_t)w->ntextures + 1, sizeof *tex_rel);
    bool *copied = calloc((size_t)w->ntextures + 1, sizeof *copied);
    fs_status st = !tex_rel || !copied ? fs_error_set(err, FS_ERR_NOMEM, "out of memory")
                                       : level__place_textures(w, path, dir, tex_rel, copied, err);
    if (!st) st = level__save_string_in(w, dir, tex_rel, &o, &text, err);
    /* Never write a file that would not load: check the text with the loader first. */
    if (!st) {
        fs_world *back = NULL;
        st = fs_level_load_string(text, path, &back, err);
        if (st) level__prefix(err, "the world does not save as a valid level (nothing written): ");
        else if (o.mesh_refs && (st = level__same_meshes(w, back, err)))
            level__prefix(err, "nothing written: ");
        fs_world_destroy(back);
    }
    if (!st && opts) opts->meshes_inlined = o.inlined;
    for (int k = 0; k < w->ntextures && tex_rel; k++) {
        if (st && copied && copied[k]) { /* nothing half-written: the copies go with the failed save */
            char dst[FS_IO_PATH_MAX + 700];
            snprintf(dst, sizeof dst, "%s/%s", dir, tex_rel[k]);
            unlink(dst);
        }
        free(tex_rel[k]);
    }
    free(tex_rel);
    free(copied);
    if (st) {
        free(text);
        snprintf(err->file, sizeof err->file, "%s", path);
        return st;
    }

    size_t plen = strlen(path);
    char *tmp = malloc(plen + 16);
    if (!tmp) {
        free(text);
        return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    }
    snprintf(tmp, plen + 16, "%s.tmp.XXXXXX", path);
    memset(err, 0, sizeof *err);
    snprintf(err->file, sizeof err->file, "%s", path);
    int fd = mkstemp(tmp);
    if (fd < 0) {
        st = fs_error_set(err, FS_ERR_IO, "cannot create a temporary file next to the level: %s", strerror(errno));
        snprintf(err->file, sizeof err->file, "%s", path);
        free(tmp);
        free(text);
        return st;
    }
    size_t len = strlen(text), done = 0;
    while (done < len && !st) {
        ssize_t k = write(fd, text + done, len - done);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) st = fs_error_set(err, FS_ERR_IO, "cannot write %s: %s", tmp, strerror(errno));
        else done += (size_t)k;
    }
    /* mkstemp makes 0600; a level is an ordinary file. fsync so the rename never exposes a hole. */
    if (!st && fchmod(fd, 0644) != 0) st = fs_error_set(err, FS_ERR_IO, "cannot chmod %s: %s", tmp, strerror(errno));
    if (!st && fsync(fd) != 0) st = fs_error_set(err, FS_ERR_IO, "cannot sync %s: %s", tmp, strerror(errno));
    if (close(fd) != 0 && !st) st = fs_error_set(err, FS_ERR_IO, "cannot close %s: %s", tmp, strerror(errno));
    if (!st && rename(tmp, path) != 0)
        st = fs_error_set(err, FS_ERR_IO, "cannot rename %s to the level: %s", tmp, strerror(errno));
    if (st) {
        unlink(tmp);
        snprintf(err->file, sizeof err->file, "%s", path);
    }
    free(tmp);
    free(text);
    return st;
}

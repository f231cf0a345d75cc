/* fs_level_load.c - level JSON -> fs_world. The order of checks follows docs/level-format.md: every
 * key of every object is known, typed, finite and in range before a builder sees it; the builders
 * then check geometry (congruence, convexity, bijections) and their errors get the JSON path of the
 * element that was being built. */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "level_local.h"
#include "fs_asset.h"
#include "fs_exr.h"
#include "fs_image.h"
#include "fs_io.h"
#include "level_door.h"
#include "level_inside.h"

/* Inside tests use the world's own tolerance (fs_world_finalize): 1e-6 of the polytope's extent. */
#define LEVEL__INSIDE_REL 1e-6

static const char *const level__box_facet_names[6] = { "-x", "+x", "-y", "+y", "-z", "+z" };

/* ---------------------------------------------------------------- small helpers */

/* max over facets of n.x - d (negative inside), and which facet attains it. */
static void level__fmt_point(int m, const double x[3], char *out, size_t out_size)
{
    if (m == 2) snprintf(out, out_size, "(%.6g, %.6g)", x[0], x[1]);
    else snprintf(out, out_size, "(%.6g, %.6g, %.6g)", x[0], x[1], x[2]);
}

static double level__extent(const fs_polytope *p)
{
    double e = 0;
    for (int i = 0; i < p->nverts; i++)
        for (int k = 0; k < 3; k++) e = fmax(e, fabs(p->verts[i][k] - p->centroid[k]));
    return e > 0 ? e : 1.0;
}

/* A point that must lie in polytope `poly`: within tolerance of it, or with strict, at least the
 * tolerance away from every wall (lights: a light on a wall would light both sides of it). */
static fs_status level__check_inside(level__ctx *c, int poly, const double x[3], double margin, bool strict,
                                     const char *what)
{
    const fs_polytope *p = &c->w->polytopes[poly];
    const double tol = LEVEL__INSIDE_REL * level__extent(p);
    int f;
    double s = fs_polytope_sdist_facet(p, x, &f) + margin;
    bool bad = strict ? !(s < -tol) : !(s <= tol);
    if (!bad) return FS_OK;
    char pt[96];
    level__fmt_point(c->m, x, pt, sizeof pt);
    if (strict && s <= tol)
        return level__fail(c, FS_ERR_GEOMETRY, "%s %s is on the boundary of polytope \"%s\" (facet %d); it must be "
                                               "strictly inside",
                           what, pt, p->name, f);
    return level__fail(c, FS_ERR_GEOMETRY, "%s %s is outside polytope \"%s\": %.6g beyond facet %d", what, pt,
                       p->name, s, f);
}

static fs_status level__find_material(level__ctx *c, const json_t *j, const char *what, int *out)
{
    const char *name;
    fs_status st = level__str(c, j, 63, what, &name);
    if (st) return st;
    int mi = fs_world_find_material(c->w, name);
    if (mi >= 0) {
        *out = mi;
        return FS_OK;
    }
    const char *best = NULL;
    int bd = 0;
    for (int i = 0; i < c->w->nmaterials; i++) level__consider(name, c->w->materials[i].name, &best, &bd);
    if (best)
        return level__fail(c, FS_ERR_REFERENCE, "unknown material \"%s\": did you mean \"%s\"?", name, best);
    return level__fail(c, FS_ERR_REFERENCE, "unknown material \"%s\" (not a key of $.materials)", name);
}

static fs_status level__key_material(level__ctx *c, const json_t *obj, const char *what, int *out)
{
    json_t *v = json_object_get(obj, "material");
    if (!v) return level__missing(c, "material", what);
    level__push_key(c, "material");
    fs_status st = level__find_material(c, v, "a material name", out);
    level__pop(c);
    return st;
}

static fs_status level__find_polytope(level__ctx *c, const json_t *j, int *out)
{
    const char *name;
    fs_status st = level__str(c, j, 63, "a polytope name", &name);
    if (st) return st;
    int pi = fs_world_find_polytope(c->w, name);
    if (pi >= 0) {
        *out = pi;
        return FS_OK;
    }
    const char *best = NULL;
    int bd = 0;
    for (int i = 0; i < c->w->npolytopes; i++) level__consider(name, c->w->polytopes[i].name, &best, &bd);
    if (best) return level__fail(c, FS_ERR_REFERENCE, "unknown polytope \"%s\": did you mean \"%s\"?", name, best);
    return level__fail(c, FS_ERR_REFERENCE, "unknown polytope \"%s\" (no polytope has that name)", name);
}

/* A facet: an index, or for boxes one of -x +x -y +y (-z +z). */
static fs_status level__facet_index(level__ctx *c, const json_t *j, int poly, int *out)
{
    const fs_polytope *p = &c->w->polytopes[poly];
    if (json_is_string(j)) {
        const char *s = json_string_value(j);
        for (int i = 0; i < 2 * c->m; i++)
            if (strcmp(s, level__box_facet_names[i]) == 0) {
                if (!p->is_box)
                    return level__fail(c, FS_ERR_VALUE, "facet name \"%s\" is only for box polytopes, and \"%s\" is "
                                                        "given by vertices: use a facet index 0..%d",
                                       s, p->name, p->nfacets - 1);
                *out = i;
                return FS_OK;
            }
        return level__fail(c, FS_ERR_VALUE, "unknown facet name \"%s\": expected a facet index 0..%d%s", s,
                           p->nfacets - 1,
                           !p->is_box ? "" : c->m == 3 ? " or one of -x, +x, -y, +y, -z, +z"
                                                       : " or one of -x, +x, -y, +y");
    }
    int f;
    if (!json_is_number(j)) {
        char found[96];
        level__describe(j, found, sizeof found);
        return level__fail(c, FS_ERR_SCHEMA, "expected a facet index (an integer%s), found %s",
                           p->is_box ? " or a box facet name like \"+x\"" : "", found);
    }
    fs_status st = level__int(c, j, INT_MIN, INT_MAX, &f);
    if (st) return st;
    if (f < 0 || f >= p->nfacets)
        return level__fail(c, FS_ERR_VALUE, "facet %d is out of range: polytope \"%s\" has %d facets (0..%d)", f,
                           p->name, p->nfacets, p->nfacets - 1);
    *out = f;
    return FS_OK;
}

/* Largest |F F^T - I| over the rows F (k vectors in R^n). */
static double level__ortho_error(int k, int n, const double *rows)
{
    double worst = 0.0;
    for (int a = 0; a < k; a++)
        for (int b = 0; b < k; b++) {
            double d = 0.0;
            for (int i = 0; i < n; i++) d += rows[a * n + i] * rows[b * n + i];
            double e = fabs(d - (a == b ? 1.0 : 0.0));
            if (e > worst) worst = e;
        }
    return worst;
}


/* ---------------------------------------------------------------- asset paths */

/* An asset path written in the level (a mesh file, a sky map, a texture): relative to the level's
 * folder (the folder of name_for_errors for a level given as a string; the current folder when that
 * name has none), canonical, inside the content root (fs_io.h, docs/hardening.md). `what` names the
 * asset in the message. On success path is the canonical path. */
static fs_status level__resolve_asset(level__ctx *c, const char *rel, const char *what, char path[FS_IO_PATH_MAX])
{
    char base[FS_IO_PATH_MAX];
    fs_error aerr;
    memset(&aerr, 0, sizeof aerr);
    fs_status st;
    const char *slash = c->file ? strrchr(c->file, '/') : NULL;
    if (!slash) snprintf(base, sizeof base, ".");
    else snprintf(base, sizeof base, "%.*s", (int)(slash - c->file) > 0 ? (int)(slash - c->file) : 1, c->file);
    if (!c->content_root[0] && (st = fs_io_content_root(c->file, c->content_dir, c->content_root, &aerr))) {
        c->content_root[0] = '\0';
        return level__fail(c, st, "%s \"%.200s\": %s", what, rel, aerr.msg);
    }
    if ((st = fs_io_resolve(c->content_root, base, rel, path, &aerr)))
        return level__fail(c, st, "%s refused: %s", what, aerr.msg);
    return FS_OK;
}

/* "texture": {"file", "wrap"} of a material (docs/level-format.md): a PNG or JPEG inside the content
 * root, decoded (sRGB -> linear) through the bounded reader and mip-mapped once; materials naming
 * the same file and wrap share it. */
static fs_status level__parse_texture(level__ctx *c, const json_t *tj, fs_material *mat)
{
    static const char *const keys[] = { "file", "wrap", NULL };
    fs_status st;
    const char *rel = NULL, *wrap_s = NULL;
    level__push_key(c, "texture");
    if ((st = level__expect_object(c, tj, "a texture")) || (st = level__check_keys(c, tj, keys, "a texture")) ||
        (st = level__key_str(c, tj, "file", "a texture", true, 4095, &rel)) ||
        (st = level__key_str(c, tj, "wrap", "a texture", false, 16, &wrap_s))) {
        level__pop(c);
        return st;
    }
    fs_tex_wrap wrap = FS_TEX_REPEAT;
    if (wrap_s && strcmp(wrap_s, "clamp") == 0) wrap = FS_TEX_CLAMP;
    else if (wrap_s && strcmp(wrap_s, "repeat") != 0) {
        level__push_key(c, "wrap");
        st = level__fail(c, FS_ERR_VALUE, "texture wrap \"%s\": expected \"repeat\" or \"clamp\"", wrap_s);
        level__pop(c);
        level__pop(c);
        return st;
    }
    if (c->m != 3) {
        st = level__fail(c, FS_ERR_VALUE, "textures need manifold_dim 3 (this level has 2)");
        level__pop(c);
        return st;
    }
    char path[FS_IO_PATH_MAX];
    level__push_key(c, "file");
    st = level__resolve_asset(c, rel, "texture", path);
    int idx = st ? -1 : fs_world_find_texture(c->w, path, wrap);
    if (!st && idx < 0) {
        int tw = 0, th = 0;
        float *rgb = NULL;
        fs_error xerr;
        memset(&xerr, 0, sizeof xerr);
        st = fs_image_read_texture(path, FS_IMAGE_TEXTURE_MAX_BYTES, FS_TEX_MAX_SIDE, FS_TEX_MAX_PIXELS, &tw, &th, &rgb,
                                   &xerr);
        if (st) st = level__fail(c, st, "cannot load the texture \"%s\": %s", rel, xerr.msg);
        else if ((st = fs_world_add_texture(c->w, path, wrap, tw, th, rgb, &idx, c->err))) st = level__wrap(c, st);
    }
    if (!st && (st = fs_world_add_source(c->w, path, c->err))) st = level__wrap(c, st); /* play --watch */
    level__pop(c);
    level__pop(c);
    if (!st) mat->texture = idx + 1;
    return st;
}

/* ---------------------------------------------------------------- materials */

static fs_status level__parse_material(level__ctx *c, const char *name, const json_t *mj)
{
    static const char *const keys[] = { "diffuse", "specular", "shininess", "checker", "emission",
                                        "reflectivity", "transparency", "ior", "texture", NULL };
    static const float zero[3] = { 0, 0, 0 };
    fs_status st;
    if ((st = level__expect_object(c, mj, "a material"))) return st;
    if ((st = level__check_keys(c, mj, keys, "a material"))) return st;
    if (strlen(name) == 0) return level__fail(c, FS_ERR_VALUE, "a material name must not be empty");
    if (strlen(name) > 63)
        return level__fail(c, FS_ERR_LIMIT, "material name \"%.20s...\" is %zu bytes long, the limit is 63", name,
                           strlen(name));
    fs_material mat;
    memset(&mat, 0, sizeof mat);
    snprintf(mat.name, sizeof mat.name, "%s", name);
    double v;
    if ((st = level__key_color(c, mj, "diffuse", "a material", true, zero, LEVEL__RANGE(0, 1), mat.diffuse))) return st;
    if ((st = level__key_color(c, mj, "specular", "a material", false, zero, LEVEL__RANGE(0, 1), mat.specular)))
        return st;
    if ((st = level__key_num(c, mj, "shininess", "a material", false, 16, LEVEL__RANGE(0, 1e4), &v))) return st;
    mat.shininess = (float)v;
    json_t *ch = json_object_get(mj, "checker");
    if (ch) {
        static const char *const ckeys[] = { "color", "scale", NULL };
        level__push_key(c, "checker");
        if (!(st = level__expect_object(c, ch, "a checker texture")) &&
            !(st = level__check_keys(c, ch, ckeys, "a checker texture")) &&
            !(st = level__key_color(c, ch, "color", "a checker texture", true, zero, LEVEL__RANGE(0, 1),
                                    mat.checker_color)) &&
            !(st = level__key_num(c, ch, "scale", "a checker texture", false, 1.0, LEVEL__POSITIVE(FS_LEVEL_MAX_COORD),
                                  &v)))
            mat.checker_scale = (float)v;
        level__pop(c);
        if (st) return st;
    }
    if ((st = level__key_color(c, mj, "emission", "a material", false, zero, LEVEL__RANGE(0, 1e6), mat.emission)))
        return st;
    if ((st = level__key_num(c, mj, "reflectivity", "a material", false, 0, LEVEL__RANGE(0, 1), &v))) return st;
    mat.reflectivity = (float)v;
    if ((st = level__key_num(c, mj, "transparency", "a material", false, 0, LEVEL__RANGE(0, 1), &v))) return st;
    mat.transparency = (float)v;
    if ((st = level__key_num(c, mj, "ior", "a material", false, 1.5, LEVEL__RANGE(1, 10), &v))) return st;
    mat.ior = (float)v;
    json_t *tj = json_object_get(mj, "texture");
    if (tj && (st = level__parse_texture(c, tj, &mat))) return st;
    st = fs_world_add_material(c->w, &mat, NULL, c->err);
    return st ? level__wrap(c, st) : FS_OK;
}

static fs_status level__parse_materials(level__ctx *c, const json_t *root)
{
    json_t *mats = json_object_get(root, "materials");
    if (!mats) return level__missing(c, "materials", "the level");
    fs_status st;
    level__push_key(c, "materials");
    if (!(st = level__expect_object(c, mats, "the materials (name -> material)")) && json_object_size(mats) == 0)
        st = level__fail(c, FS_ERR_VALUE, "expected at least one material, found none");
    const char *key;
    json_t *val;
    if (!st) json_object_foreach(mats, key, val)
        {
            level__push_key(c, key);
            st = level__parse_material(c, key, val);
            level__pop(c);
            if (st) break;
        }
    level__pop(c);
    return st;
}

/* ---------------------------------------------------------------- polytope shape */

static fs_status level__parse_box(level__ctx *c, const json_t *pj, const char *name, int material, int *idx)
{
    double size[3] = { 0, 0, 0 };
    fs_status st;
    json_t *bj = json_object_get(pj, "box");
    level__push_key(c, "box");
    st = level__point(c, bj, LEVEL__COORD, size);
    for (int k = 0; !st && k < c->m; k++)
        if (!(size[k] > 0.0)) {
            level__push_index(c, k);
            st = level__fail(c, FS_ERR_VALUE, "box sizes must be positive: the size along %c is %.9g (the box is "
                                              "[0,size] in each coordinate)",
                             "xyz"[k], size[k]);
            level__pop(c);
        }
    level__pop(c);
    if (st) return st;
    st = fs_world_add_box(c->w, name, size, material, idx, c->err);
    return st ? level__wrap(c, st) : FS_OK;
}

/* A closed, non-degenerate polytope, before the world builder sees it (each failure its own error):
 * its vertices span m dimensions (zero volume / area otherwise), no facet is listed twice, and every
 * edge (m = 3) or endpoint (m = 2) is shared by exactly two facets (once: a facet is missing; three
 * or more: facets overlap). The JSON path is the polytope's. */
static fs_status level__check_closed(level__ctx *c, int nv, const double (*v)[3], int nf, const int *fnv,
                                     const int *fverts)
{
    int m = c->m;
    /* affine span: the farthest point from v0, then from the line, then from the plane */
    double scale = 0;
    for (int i = 1; i < nv; i++)
        for (int k = 0; k < 3; k++) scale = fmax(scale, fabs(v[i][k] - v[0][k]));
    if (!(scale > 0)) return level__fail(c, FS_ERR_GEOMETRY, "the polytope has zero %s: all its vertices coincide",
                                         m == 3 ? "volume" : "area");
    double e1[3] = { 0 }, e2[3] = { 0 }, best = 0;
    int i1 = -1;
    for (int i = 1; i < nv; i++) {
        double d[3] = { v[i][0] - v[0][0], v[i][1] - v[0][1], v[i][2] - v[0][2] };
        double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (l > best) {
            best = l;
            i1 = i;
            for (int k = 0; k < 3; k++) e1[k] = d[k] / l;
        }
    }
    best = 0;
    for (int i = 1; i < nv; i++) {
        double d[3] = { v[i][0] - v[0][0], v[i][1] - v[0][1], v[i][2] - v[0][2] };
        double t = d[0] * e1[0] + d[1] * e1[1] + d[2] * e1[2];
        double r[3] = { d[0] - t * e1[0], d[1] - t * e1[1], d[2] - t * e1[2] };
        double l = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
        if (l > best) {
            best = l;
            for (int k = 0; k < 3; k++) e2[k] = r[k] / l;
        }
    }
    (void)i1;
    const double tol = 1e-9 * scale;
    if (!(best > tol))
        return level__fail(c, FS_ERR_GEOMETRY, "the polytope has zero %s: its vertices lie on one line",
                           m == 3 ? "volume" : "area");
    if (m == 3) {
        double nrm[3] = { e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0] };
        double off = 0;
        for (int i = 1; i < nv; i++)
            off = fmax(off, fabs((v[i][0] - v[0][0]) * nrm[0] + (v[i][1] - v[0][1]) * nrm[1] + (v[i][2] - v[0][2]) * nrm[2]));
        if (!(off > tol))
            return level__fail(c, FS_ERR_GEOMETRY, "the polytope has zero volume: its vertices lie in one plane");
    }
    /* repeated facets: the same vertex set */
    int start[FS_MAX_FACETS + 1];
    start[0] = 0;
    for (int f = 0; f < nf; f++) start[f + 1] = start[f] + fnv[f];
    for (int a = 0; a < nf; a++)
        for (int b = a + 1; b < nf; b++) {
            if (fnv[a] != fnv[b]) continue;
            bool same = true;
            for (int i = 0; i < fnv[a] && same; i++) {
                bool found = false;
                for (int j = 0; j < fnv[b] && !found; j++) found = fverts[start[a] + i] == fverts[start[b] + j];
                same = found;
            }
            if (same) return level__fail(c, FS_ERR_GEOMETRY, "facets %d and %d are the same facet (listed twice)", a, b);
        }
    /* closed: every edge (m = 3: consecutive vertices of a facet; m = 2: the endpoints) in exactly 2 facets */
    for (int f = 0; f < nf; f++)
        for (int i = 0; i < fnv[f]; i++) {
            int a = fverts[start[f] + i], b = fverts[start[f] + (i + 1) % fnv[f]];
            if (m == 2) b = -1;
            if (m == 2 && i > 0) a = fverts[start[f] + 1];
            if (a == b) return level__fail(c, FS_ERR_GEOMETRY, "facet %d repeats vertex %d", f, a);
            int uses = 0;
            for (int g = 0; g < nf; g++)
                for (int j = 0; j < fnv[g]; j++) {
                    int x = fverts[start[g] + j], y = m == 2 ? -1 : fverts[start[g] + (j + 1) % fnv[g]];
                    if (m == 2 ? x == a : ((x == a && y == b) || (x == b && y == a))) uses++;
                }
            if (uses == 2) continue;
            if (m == 2)
                return level__fail(c, FS_ERR_GEOMETRY, "vertex %d ends %d facet(s), expected 2: the polygon is %s", a, uses,
                                   uses < 2 ? "not closed (a facet is missing)" : "not simple (facets overlap)");
            return level__fail(c, FS_ERR_GEOMETRY, "edge %d-%d belongs to %d facet(s), expected 2: the polytope is %s", a,
                               b, uses, uses < 2 ? "not closed (a facet is missing)" : "not simple (facets overlap)");
        }
    return FS_OK;
}

static fs_status level__parse_general(level__ctx *c, const json_t *pj, const char *name, int material, int *idx)
{
    json_t *vj = json_object_get(pj, "vertices"), *fj = json_object_get(pj, "facets");
    if (!vj) return level__missing(c, "vertices", "a polytope given by facets");
    if (!fj) return level__missing(c, "facets", "a polytope given by vertices");
    fs_status st;
    double verts[FS_MAX_POLY_VERTS][3];
    int fnv[FS_MAX_FACETS], fverts[FS_MAX_FACETS * FS_MAX_FACET_VERTS];
    level__push_key(c, "vertices");
    if (json_is_array(vj) && json_array_size(vj) > FS_MAX_POLY_VERTS)
        st = level__fail(c, FS_ERR_LIMIT, "too many vertices: %zu > FS_MAX_POLY_VERTS (%d)", json_array_size(vj),
                         FS_MAX_POLY_VERTS);
    else
        st = level__expect_array(c, vj, (size_t)c->m + 1, FS_MAX_POLY_VERTS, "the polytope's vertices");
    int nv = st ? 0 : (int)json_array_size(vj);
    for (int i = 0; !st && i < nv; i++) {
        level__push_index(c, i);
        st = level__point(c, json_array_get(vj, (size_t)i), LEVEL__COORD, verts[i]);
        level__pop(c);
    }
    level__pop(c);
    if (st) return st;

    level__push_key(c, "facets");
    if (json_is_array(fj) && json_array_size(fj) > FS_MAX_FACETS)
        st = level__fail(c, FS_ERR_LIMIT, "too many facets: %zu > FS_MAX_FACETS (%d)", json_array_size(fj),
                         FS_MAX_FACETS);
    else
        st = level__expect_array(c, fj, (size_t)c->m + 1, FS_MAX_FACETS, "the polytope's facets");
    int nf = st ? 0 : (int)json_array_size(fj), nfv = 0;
    for (int f = 0; !st && f < nf; f++) {
        json_t *one = json_array_get(fj, (size_t)f);
        level__push_index(c, f);
        if (json_is_array(one) && json_array_size(one) > FS_MAX_FACET_VERTS)
            st = level__fail(c, FS_ERR_LIMIT, "a facet with %zu vertices: over FS_MAX_FACET_VERTS (%d)",
                             json_array_size(one), FS_MAX_FACET_VERTS);
        else if (c->m == 2)
            st = level__expect_array(c, one, 2, 2, "a facet of a 2-polytope (its two endpoint indices)");
        else
            st = level__expect_array(c, one, 3, FS_MAX_FACET_VERTS, "a facet (vertex indices around a polygon)");
        if (!st) fnv[f] = (int)json_array_size(one);
        for (int k = 0; !st && k < fnv[f]; k++) {
            int vi = 0;
            level__push_index(c, k);
            st = level__int(c, json_array_get(one, (size_t)k), INT_MIN, INT_MAX, &vi);
            if (!st && (vi < 0 || vi >= nv))
                st = level__fail(c, FS_ERR_VALUE, "vertex index %d is out of range: the polytope has %d vertices "
                                                  "(0..%d)",
                                 vi, nv, nv - 1);
            level__pop(c);
            fverts[nfv++] = vi;
        }
        level__pop(c);
    }
    level__pop(c);
    if (st) return st;
    if ((st = level__check_closed(c, nv, (const double(*)[3])verts, nf, fnv, fverts))) return st;
    st = fs_world_add_polytope(c->w, name, nv, (const double(*)[3])verts, nf, fnv, fverts, material, idx, c->err);
    return st ? level__wrap(c, st) : FS_OK;
}

/* A facet key of facet_materials / facet_uv: an index "0".."n-1", or a box facet name ("-x" ...). */
static fs_status level__facet_key(level__ctx *c, const char *key, int poly, int *out)
{
    const fs_polytope *p = &c->w->polytopes[poly];
    fs_status st = FS_OK;
    int f = -1;
    char *end = NULL;
    errno = 0;
    long lf = strtol(key, &end, 10);
    if (key[0] >= '0' && key[0] <= '9' && end && *end == '\0' && errno == 0 && lf < INT_MAX) {
        f = (int)lf;
        if (f >= p->nfacets)
            st = level__fail(c, FS_ERR_VALUE, "facet %d is out of range: polytope \"%s\" has %d facets (0..%d)",
                             f, p->name, p->nfacets, p->nfacets - 1);
    } else {
        for (int i = 0; i < 2 * c->m; i++)
            if (strcmp(key, level__box_facet_names[i]) == 0) f = i;
        if (f < 0)
            st = level__fail(c, FS_ERR_VALUE, "facet key \"%s\" is neither a facet index (\"0\"..\"%d\") nor a "
                                              "box facet name",
                             key, p->nfacets - 1);
        else if (!p->is_box)
            st = level__fail(c, FS_ERR_VALUE, "facet name \"%s\" is only for box polytopes; \"%s\" is given by "
                                              "vertices: use an index \"0\"..\"%d\"",
                             key, p->name, p->nfacets - 1);
    }
    *out = f;
    return st;
}

/* "facet_uv": {facet key: {"origin", "u", "v"}} (docs/level-format.md): a facet's texture frame. */
static fs_status level__parse_facet_uv(level__ctx *c, const json_t *pj, int poly)
{
    static const char *const keys[] = { "origin", "u", "v", NULL };
    json_t *fu = json_object_get(pj, "facet_uv");
    if (!fu) return FS_OK;
    fs_status st;
    level__push_key(c, "facet_uv");
    st = level__expect_object(c, fu, "facet_uv (facet -> {origin, u, v})");
    if (!st && c->m != 3) st = level__fail(c, FS_ERR_VALUE, "facet_uv needs manifold_dim 3 (this level has 2)");
    const char *key;
    json_t *val;
    if (!st) json_object_foreach(fu, key, val)
        {
            level__push_key(c, key);
            int f = -1;
            double o[3], u[3], v[3];
            if (!(st = level__facet_key(c, key, poly, &f)) && !(st = level__expect_object(c, val, "a facet texture frame")) &&
                !(st = level__check_keys(c, val, keys, "a facet texture frame")) &&
                !(st = level__key_point(c, val, "origin", "a facet texture frame", true, LEVEL__COORD, o, NULL)) &&
                !(st = level__key_point(c, val, "u", "a facet texture frame", true, LEVEL__COORD, u, NULL)) &&
                !(st = level__key_point(c, val, "v", "a facet texture frame", true, LEVEL__COORD, v, NULL)) &&
                (st = fs_world_set_facet_uv(c->w, poly, f, o, u, v, c->err)))
                st = level__wrap(c, st);
            level__pop(c);
            if (st) break;
        }
    level__pop(c);
    return st;
}

static fs_status level__parse_facet_materials(level__ctx *c, const json_t *pj, int poly)
{
    json_t *fm = json_object_get(pj, "facet_materials");
    if (!fm) return FS_OK;
    fs_status st;
    level__push_key(c, "facet_materials");
    st = level__expect_object(c, fm, "facet_materials (facet -> material name)");
    const char *key;
    json_t *val;
    if (!st) json_object_foreach(fm, key, val)
        {
            fs_polytope *p = &c->w->polytopes[poly];
            level__push_key(c, key);
            int f = -1;
            st = level__facet_key(c, key, poly, &f);
            int mi;
            if (!st) st = level__find_material(c, val, "a material name", &mi);
            if (!st) p->facets[f].material = mi;
            level__pop(c);
            if (st) break;
        }
    level__pop(c);
    return st;
}

static fs_status level__parse_pose(level__ctx *c, const json_t *pj, int poly)
{
    static const char *const keys[] = { "origin", "tangents", "normals", NULL };
    json_t *pose = json_object_get(pj, "pose");
    const int m = c->m, n = c->n;
    double origin[FS_NMAX], frame[FS_NMAX * FS_NMAX]; /* rows: m tangents, then n-m normals */
    fs_status st;
    level__push_key(c, "pose");
    if ((st = level__expect_object(c, pose, "a pose")) || (st = level__check_keys(c, pose, keys, "a pose")) ||
        (st = level__key_vec(c, pose, "origin", "a pose", true, n, LEVEL__COORD, origin, NULL)))
        goto done;
    for (int part = 0; part < 2; part++) {
        const char *key = part == 0 ? "tangents" : "normals";
        int count = part == 0 ? m : n - m;
        json_t *arr = json_object_get(pose, key);
        if (!arr) {
            if (part == 0) {
                st = level__missing(c, key, "a pose");
                goto done;
            }
            continue;
        }
        char what[96];
        snprintf(what, sizeof what, "%s (%d vectors of embedding_dim %d numbers)", key, count, n);
        level__push_key(c, key);
        st = level__expect_array(c, arr, (size_t)count, (size_t)count, what);
        for (int i = 0; !st && i < count; i++) {
            level__push_index(c, i);
            st = level__vec(c, json_array_get(arr, (size_t)i), n, LEVEL__COORD, &frame[(part * m + i) * n]);
            level__pop(c);
        }
        if (!st) {
            /* The builder checks too; here the message can say which list is wrong and by how much. */
            int k = part == 0 ? m : n;
            double e = level__ortho_error(k, n, frame);
            if (e > FS_LEVEL_ORTHO_TOL)
                st = level__fail(c, FS_ERR_GEOMETRY, "%s not orthonormal: max |F F^T - I| = %.3g > %.0e (write "
                                                     "frames with at least 9 significant digits)",
                                 part == 0 ? "the tangents are" : "tangents and normals together are", e,
                                 FS_LEVEL_ORTHO_TOL);
        }
        level__pop(c);
        if (st) goto done;
    }
    st = fs_world_set_pose(c->w, poly, n, origin, frame, json_object_get(pose, "normals") ? frame + m * n : NULL,
                           c->err);
    if (st) st = level__wrap(c, st);
done:
    level__pop(c);
    return st;
}

/* ---------------------------------------------------------------- objects and lights */

/* A mesh from a glTF file, path relative to the level file's folder. Vertices come back already
 * transformed by translate/scale/rotate_z like inline ones. */
static fs_status level__load_mesh_file(level__ctx *c, const json_t *oj, const double translate[3], double scale,
                                       double rot_z, size_t *nv, double (**verts)[3], double (**uvs)[2], size_t *nt,
                                       int (**tris)[3], char path[FS_IO_PATH_MAX])
{
    const char *rel;
    fs_status st;
    if ((st = level__key_str(c, oj, "file", "a mesh object", true, 4095, &rel))) return st;
    fs_mesh_data md;
    memset(&md, 0, sizeof md);
    fs_error aerr;
    memset(&aerr, 0, sizeof aerr);
    level__push_key(c, "file");
    if ((st = level__resolve_asset(c, rel, "mesh file", path))) {
        /* refused: the message names the rule */
    } else if ((st = fs_asset_load_gltf_in(path, c->content_root, &md, &aerr))) {
        st = level__fail(c, st, "cannot load the mesh file \"%s\": %s", rel, aerr.msg);
    } else if ((size_t)c->w->ntris + (size_t)md.ntris > FS_MAX_TRIANGLES) {
        st = level__fail(c, FS_ERR_LIMIT, "too many triangles: \"%s\" has %d and brings the level to %zu, over "
                                          "FS_MAX_TRIANGLES (%d)",
                         path, md.ntris, (size_t)c->w->ntris + (size_t)md.ntris, FS_MAX_TRIANGLES);
    } else {
        *verts = malloc((size_t)md.nverts * sizeof **verts);
        *tris = malloc((size_t)md.ntris * sizeof **tris);
        if (!*verts || !*tris) {
            st = level__fail(c, FS_ERR_NOMEM, "out of memory");
        } else {
            double cz = cos(rot_z * M_PI / 180.0), sz = sin(rot_z * M_PI / 180.0);
            for (int i = 0; i < md.nverts; i++) {
                const double *v = md.verts[i];
                double x = v[0] * cz - v[1] * sz, y = v[0] * sz + v[1] * cz;
                (*verts)[i][0] = x * scale + translate[0];
                (*verts)[i][1] = y * scale + translate[1];
                (*verts)[i][2] = v[2] * scale + translate[2];
            }
            memcpy(*tris, md.tris, (size_t)md.ntris * sizeof **tris);
            if (md.uvs) { /* TEXCOORD_0: handed over as it is */
                *uvs = md.uvs;
                md.uvs = NULL;
            }
            *nv = (size_t)md.nverts;
            *nt = (size_t)md.ntris;
            if ((st = fs_world_add_source(c->w, path, c->err))) st = level__wrap(c, st); /* play --watch */
        }
    }
    level__pop(c);
    fs_mesh_data_free(&md);
    return st;
}

static fs_status level__parse_mesh(level__ctx *c, const json_t *oj, int poly, int material, const char *name)
{
    json_t *vj = json_object_get(oj, "vertices"), *tj = json_object_get(oj, "triangles");
    json_t *fj = json_object_get(oj, "file");
    json_t *uj = json_object_get(oj, "uvs");
    double(*verts)[3] = NULL, (*uvs)[2] = NULL;
    int(*tris)[3] = NULL;
    double translate[3] = { 0, 0, 0 }, scale = 1.0, rot_z = 0.0;
    fs_status st;
    if (fj && uj)
        return level__fail(c, FS_ERR_SCHEMA, "\"uvs\" is for inline meshes; a mesh file brings its own (TEXCOORD_0)");
    if (fj && (vj || tj))
        return level__fail(c, FS_ERR_SCHEMA, "a mesh object takes either \"file\" or \"vertices\" and \"triangles\", "
                                             "found both");
    if (!fj && !vj) return level__missing(c, "vertices", "a mesh object (or give \"file\")");
    if (!fj && !tj) return level__missing(c, "triangles", "a mesh object");
    if ((st = level__key_point(c, oj, "translate", "a mesh object", false, LEVEL__COORD, translate, NULL)) ||
        (st = level__key_num(c, oj, "scale", "a mesh object", false, 1.0, LEVEL__POSITIVE(FS_LEVEL_MAX_COORD),
                             &scale)) ||
        (st = level__key_num(c, oj, "rotate_z", "a mesh object", false, 0.0, LEVEL__RANGE(-360.0, 360.0), &rot_z)))
        return st;
    if (!fj && rot_z != 0.0)
        return level__fail(c, FS_ERR_SCHEMA, "\"rotate_z\" applies to mesh files only; rotate inline vertices in place");

    size_t nv = 0, nt = 0;
    char path[FS_IO_PATH_MAX] = "";
    if (fj) {
        st = level__load_mesh_file(c, oj, translate, scale, rot_z, &nv, &verts, &uvs, &nt, &tris, path);
        goto check;
    }
    level__push_key(c, "vertices");
    st = level__expect_array(c, vj, 3, 3 * (size_t)FS_MAX_TRIANGLES, "the mesh's vertices");
    nv = st ? 0 : json_array_size(vj);
    if (!st && !(verts = malloc(nv * sizeof *verts))) st = level__fail(c, FS_ERR_NOMEM, "out of memory");
    for (size_t i = 0; !st && i < nv; i++) {
        level__push_index(c, (int)i);
        st = level__point(c, json_array_get(vj, i), LEVEL__COORD, verts[i]);
        for (int k = 0; !st && k < 3; k++) verts[i][k] = verts[i][k] * scale + translate[k];
        level__pop(c);
    }
    level__pop(c);

    if (!st && uj) {
        level__push_key(c, "uvs");
        st = level__expect_array(c, uj, nv, nv, "texture coordinates, one [u, v] per vertex");
        if (!st && !(uvs = malloc((nv ? nv : 1) * sizeof *uvs))) st = level__fail(c, FS_ERR_NOMEM, "out of memory");
        for (size_t i = 0; !st && i < nv; i++) {
            level__push_index(c, (int)i);
            st = level__vec(c, json_array_get(uj, i), 2, LEVEL__COORD, uvs[i]);
            level__pop(c);
        }
        level__pop(c);
    }

    level__push_key(c, "triangles");
    if (!st) {
        /* Count against the level's limit before reading a million index triples. */
        if (json_is_array(tj) && (size_t)c->w->ntris + json_array_size(tj) > FS_MAX_TRIANGLES)
            st = level__fail(c, FS_ERR_LIMIT, "too many triangles: this mesh has %zu and brings the level to %zu, over "
                                              "FS_MAX_TRIANGLES (%d)",
                             json_array_size(tj), (size_t)c->w->ntris + json_array_size(tj),
                             FS_MAX_TRIANGLES);
        else
            st = level__expect_array(c, tj, 1, FS_MAX_TRIANGLES, "the mesh's triangles");
    }
    nt = st ? 0 : json_array_size(tj);
    if (!st && !(tris = malloc(nt * sizeof *tris))) st = level__fail(c, FS_ERR_NOMEM, "out of memory");
    for (size_t t = 0; !st && t < nt; t++) {
        json_t *one = json_array_get(tj, t);
        level__push_index(c, (int)t);
        st = level__expect_array(c, one, 3, 3, "a triangle (three vertex indices)");
        for (int k = 0; !st && k < 3; k++) {
            level__push_index(c, k);
            st = level__int(c, json_array_get(one, (size_t)k), INT_MIN, INT_MAX, &tris[t][k]);
            if (!st && (tris[t][k] < 0 || (size_t)tris[t][k] >= nv))
                st = level__fail(c, FS_ERR_VALUE, "vertex index %d is out of range: the mesh has %zu vertices (0..%zu)",
                                 tris[t][k], nv, nv - 1);
            level__pop(c);
        }
        level__pop(c);
    }
    level__pop(c);

check:
    /* Every used vertex, after translate and scale, must be in the room. Each vertex is tested once,
     * in the order the triangles first use it (so the first one outside is the one reported), with
     * the room's tolerance computed once: a million-triangle mesh has six times as many corners as
     * vertices. */
    if (!st && nt > 0) {
        unsigned char *seen = calloc(nv ? nv : 1, 1);
        const fs_polytope *P = &c->w->polytopes[poly];
        const double tol = LEVEL__INSIDE_REL * level__extent(P);
        if (!seen) st = level__fail(c, FS_ERR_NOMEM, "out of memory");
        for (size_t t = 0; !st && t < nt; t++)
            for (int k = 0; !st && k < 3; k++) {
                int vi = tris[t][k];
                int f;
                if (seen[vi] || fs_polytope_sdist_facet(P, verts[vi], &f) <= tol) {
                    seen[vi] = 1;
                    continue;
                }
                /* a file's triangles have no JSON path of their own: point at "file" */
                level__push_key(c, fj ? "file" : "triangles");
                if (!fj) level__push_index(c, (int)t);
                st = level__check_inside(c, poly, verts[vi], 0.0, false,
                                         fj ? "a vertex of the mesh file (after translate/scale/rotate_z)"
                                            : "a mesh vertex (after translate/scale)");
                if (!fj) level__pop(c);
                level__pop(c);
            }
        free(seen);
    }
    if (!st && !uvs && c->w->materials[material].texture > 0)
        st = level__fail(c, FS_ERR_VALUE, "the material \"%s\" is textured but this mesh has no texture coordinates "
                                          "(%s)",
                         c->w->materials[material].name,
                         fj ? "the mesh file has no TEXCOORD_0" : "give \"uvs\", one [u, v] per vertex");
    if (!st) {
        st = fs_world_add_mesh_uv(c->w, poly, (int)nv, (const double(*)[3])verts, (const double(*)[2])uvs, (int)nt,
                                  (const int(*)[3])tris, material, name, c->err);
        /* where the triangles came from: a saved copy of the level can refer to the file (fs_level.h) */
        if (!st && fj) st = fs_world_set_mesh_file(c->w, c->w->nobjects - 1, path, translate, scale, rot_z, c->err);
        if (st) st = level__wrap(c, st);
    }
    free(verts);
    free(uvs);
    free(tris);
    return st;
}

static fs_status level__parse_object(level__ctx *c, const json_t *oj, int poly)
{
    static const char *const types[] = { "box", "sphere", "mesh", NULL };
    static const char *const box_keys[] = { "type", "name", "material", "min", "max", NULL };
    static const char *const sphere_keys[] = { "type", "name", "material", "center", "radius", NULL };
    static const char *const mesh_keys[] = { "type", "name", "material", "vertices", "triangles", "file",
                                             "translate", "scale", "rotate_z", "uvs", NULL };
    fs_status st;
    const char *type, *name;
    if ((st = level__expect_object(c, oj, "an object"))) return st;
    if (c->w->nobjects >= FS_MAX_OBJECTS)
        return level__fail(c, FS_ERR_LIMIT, "too many objects: more than FS_MAX_OBJECTS (%d)", FS_MAX_OBJECTS);
    if ((st = level__key_str(c, oj, "type", "an object", true, 63, &type))) return st;
    int kind = -1;
    for (int i = 0; types[i]; i++)
        if (strcmp(type, types[i]) == 0) kind = i;
    if (kind < 0) {
        const char *best = NULL;
        int bd = 0;
        for (int i = 0; types[i]; i++) level__consider(type, types[i], &best, &bd);
        level__push_key(c, "type");
        if (best) st = level__fail(c, FS_ERR_VALUE, "unknown object type \"%s\": did you mean \"%s\"? (box, sphere, "
                                                    "mesh)",
                                   type, best);
        else st = level__fail(c, FS_ERR_VALUE, "unknown object type \"%s\": expected box, sphere or mesh", type);
        level__pop(c);
        return st;
    }
    const char *const *keys = kind == 0 ? box_keys : kind == 1 ? sphere_keys
                                                               : mesh_keys;
    char what[32];
    snprintf(what, sizeof what, "a %s object", type);
    if ((st = level__check_keys(c, oj, keys, what))) return st;
    if ((st = level__key_str(c, oj, "name", what, false, 63, &name))) return st;
    int material;
    if ((st = level__key_material(c, oj, what, &material))) return st;

    if (kind == FS_OBJ_BOX) {
        double bmin[3], bmax[3];
        if ((st = level__key_point(c, oj, "min", what, true, LEVEL__COORD, bmin, NULL)) ||
            (st = level__key_point(c, oj, "max", what, true, LEVEL__COORD, bmax, NULL)))
            return st;
        for (int k = 0; k < c->m; k++)
            if (!(bmin[k] < bmax[k])) {
                level__push_key(c, "max");
                level__push_index(c, k);
                st = level__fail(c, FS_ERR_VALUE, "a box object needs min < max in every coordinate: along %c min is "
                                                  "%.9g and max is %.9g",
                                 "xyz"[k], bmin[k], bmax[k]);
                level__pop(c);
                level__pop(c);
                return st;
            }
        for (int corner = 0; corner < (1 << c->m); corner++) {
            double x[3] = { 0, 0, 0 };
            for (int k = 0; k < c->m; k++) x[k] = (corner >> k) & 1 ? bmax[k] : bmin[k];
            if ((st = level__check_inside(c, poly, x, 0.0, false, "corner"))) {
                level__prefix(c->err, "box object%s%s%s: ", name ? " \"" : "", name ? name : "", name ? "\"" : "");
                return st;
            }
        }
        st = fs_world_add_box_object(c->w, poly, bmin, bmax, material, name, c->err);
    } else if (kind == FS_OBJ_SPHERE) {
        double center[3], radius;
        if ((st = level__key_point(c, oj, "center", what, true, LEVEL__COORD, center, NULL)) ||
            (st = level__key_num(c, oj, "radius", what, true, 0, LEVEL__POSITIVE(FS_LEVEL_MAX_COORD), &radius)))
            return st;
        if ((st = level__check_inside(c, poly, center, radius, false, "sphere (center, plus radius)"))) return st;
        st = fs_world_add_sphere(c->w, poly, center, radius, material, name, c->err);
    } else {
        if (c->m != 3) {
            level__push_key(c, "type");
            st = level__fail(c, FS_ERR_VALUE, "mesh objects need manifold_dim 3 (this level has 2)");
            level__pop(c);
            return st;
        }
        return level__parse_mesh(c, oj, poly, material, name);
    }
    return st ? level__wrap(c, st) : FS_OK;
}

static fs_status level__parse_light(level__ctx *c, const json_t *lj, int poly)
{
    static const char *const keys[] = { "position", "color", "intensity", "falloff", NULL };
    static const float white[3] = { 1, 1, 1 };
    fs_status st;
    double pos[3], intensity, falloff;
    float color[3];
    if ((st = level__expect_object(c, lj, "a light")) || (st = level__check_keys(c, lj, keys, "a light"))) return st;
    if (c->w->nlights >= FS_MAX_LIGHTS)
        return level__fail(c, FS_ERR_LIMIT, "too many lights: more than FS_MAX_LIGHTS (%d)", FS_MAX_LIGHTS);
    if ((st = level__key_point(c, lj, "position", "a light", true, LEVEL__COORD, pos, NULL)) ||
        (st = level__key_color(c, lj, "color", "a light", false, white, LEVEL__RANGE(0, 1e6), color)) ||
        (st = level__key_num(c, lj, "intensity", "a light", false, 1.0, LEVEL__RANGE(0, 1e6), &intensity)) ||
        (st = level__key_num(c, lj, "falloff", "a light", false, 0.05, LEVEL__RANGE(0, 1e6), &falloff)))
        return st;
    level__push_key(c, "position");
    st = level__check_inside(c, poly, pos, 0.0, true, "light");
    /* a light inside an object lights nothing but that object's inside: refused. Boxes, spheres, and
     * closed meshes (every edge shared by an even number of triangles: ray parity is then defined);
     * an open mesh has no inside, so a light "in" it is allowed (docs/hardening.md). */
    for (int o = 0; !st && o < c->w->nobjects; o++) {
        const fs_object *ob = &c->w->objects[o];
        if (ob->polytope != poly) continue;
        bool in = false;
        if (ob->kind == FS_OBJ_BOX) {
            in = true;
            for (int k = 0; k < c->m; k++) in = in && pos[k] > ob->bmin[k] && pos[k] < ob->bmax[k];
        } else if (ob->kind == FS_OBJ_SPHERE) {
            double d2 = 0;
            for (int k = 0; k < c->m; k++) d2 += (pos[k] - ob->center[k]) * (pos[k] - ob->center[k]);
            in = d2 < ob->radius * ob->radius;
        } else if (ob->kind == FS_OBJ_MESH) {
            in = true;
            for (int k = 0; k < 3; k++) in = in && pos[k] > ob->bmin[k] && pos[k] < ob->bmax[k];
            const fs_tri *tris = c->w->tris + ob->first_tri;
            /* parity first (linear); the closedness sort only for a light that parity puts inside */
            bool nomem = false;
            in = in && level_point_in_tris(tris, ob->tri_count, pos) == 1 && level_tris_closed(tris, ob->tri_count, &nomem);
            if (nomem) st = level__fail(c, FS_ERR_NOMEM, "out of memory checking the light against mesh \"%s\"", ob->name);
        }
        if (in && !st)
            st = level__fail(c, FS_ERR_GEOMETRY, "the light at (%g, %g, %g) is inside %s object \"%s\"", pos[0], pos[1],
                             pos[2], ob->kind == FS_OBJ_BOX ? "box" : ob->kind == FS_OBJ_SPHERE ? "sphere"
                                                                                                : "closed mesh",
                             ob->name);
    }
    level__pop(c);
    if (st) return st;
    st = fs_world_add_light(c->w, poly, pos, color, (float)intensity, (float)falloff, c->err);
    return st ? level__wrap(c, st) : FS_OK;
}

/* objects or lights of one polytope */
static fs_status level__parse_list(level__ctx *c, const json_t *pj, int poly, bool lights)
{
    const char *key = lights ? "lights" : "objects";
    json_t *arr = json_object_get(pj, key);
    if (!arr) return FS_OK;
    fs_status st;
    level__push_key(c, key);
    /* Objects per polytope are bounded by the pixel id's surface field (shaders/fs_shared.h). */
    const size_t max = lights ? FS_MAX_LIGHTS : (size_t)FS_ID_FACET_BASE;
    st = level__expect_array(c, arr, 0, max, lights ? "the polytope's lights" : "the polytope's objects");
    if (st == FS_ERR_VALUE) /* only "too many" can fail on size here */
        st = level__fail(c, FS_ERR_LIMIT, "too many %s in one polytope: %zu > %s (%zu)", key, json_array_size(arr),
                         lights ? "FS_MAX_LIGHTS" : "FS_ID_FACET_BASE, the objects a pixel id can name", max);
    for (size_t i = 0; !st && i < json_array_size(arr); i++) {
        level__push_index(c, (int)i);
        st = lights ? level__parse_light(c, json_array_get(arr, i), poly)
                    : level__parse_object(c, json_array_get(arr, i), poly);
        level__pop(c);
    }
    level__pop(c);
    return st;
}

/* ---------------------------------------------------------------- skies */

/* "sky": {"file", "rotation", "intensity", "open"} of an outdoor polytope (docs/level-format.md). The
 * file is an OpenEXR lat-long map relative to the level's folder; polytopes naming the same file share
 * one map. "open" defaults to every facet whose outward normal does not point down (n_z > -0.5). */
static fs_status level__parse_sky(level__ctx *c, const json_t *pj, int poly)
{
    static const char *const keys[] = { "file", "rotation", "intensity", "open", NULL };
    json_t *sj = json_object_get(pj, "sky");
    if (!sj) return FS_OK;
    fs_status st;
    level__push_key(c, "sky");
    const char *rel = NULL;
    double rot = 0, inten = 1;
    if ((st = level__expect_object(c, sj, "a sky")) || (st = level__check_keys(c, sj, keys, "a sky")) ||
        (st = level__key_str(c, sj, "file", "a sky", true, 1000, &rel)) ||
        (st = level__key_num(c, sj, "rotation", "a sky", false, 0.0, LEVEL__RANGE(-3600.0, 3600.0), &rot)) ||
        (st = level__key_num(c, sj, "intensity", "a sky", false, 1.0, LEVEL__RANGE(0.0, 1e6), &inten))) {
        level__pop(c);
        return st;
    }
    const fs_polytope *p = &c->w->polytopes[poly];
    uint32_t open = 0;
    json_t *oj = json_object_get(sj, "open");
    if (oj) {
        level__push_key(c, "open");
        st = level__expect_array(c, oj, 0, (size_t)p->nfacets, "a list of facets");
        for (size_t i = 0; !st && i < json_array_size(oj); i++) {
            int f;
            level__push_index(c, (int)i);
            st = level__facet_index(c, json_array_get(oj, i), poly, &f);
            if (!st && (open >> f & 1u)) st = level__fail(c, FS_ERR_VALUE, "facet %d is listed twice", f);
            if (!st) open |= 1u << f;
            level__pop(c);
        }
        level__pop(c);
    } else {
        for (int f = 0; f < p->nfacets; f++)
            if (p->facets[f].normal[2] > -0.5) open |= 1u << f;
    }
    /* like a mesh file: relative to the level's folder, inside the content root; the world keeps the
     * canonical path (maps named twice are read once; the saver writes it relative to its output) */
    char path[FS_IO_PATH_MAX];
    int idx = -1;
    if (!st) {
        level__push_key(c, "file");
        st = level__resolve_asset(c, rel, "sky map", path);
        if (!st && strlen(path) >= sizeof c->w->skies[0].path)
            st = level__fail(c, FS_ERR_LIMIT, "sky map \"%.200s\": its canonical path has %zu bytes, over %zu", rel,
                             strlen(path), sizeof c->w->skies[0].path - 1);
        if (!st) idx = fs_world_find_sky(c->w, path);
        if (!st && idx < 0) {
            int sw = 0, sh = 0;
            float *rgb = NULL;
            fs_error xerr;
            memset(&xerr, 0, sizeof xerr);
            st = fs_exr_read_rgb(path, &sw, &sh, &rgb, &xerr);
            if (st) st = level__fail(c, st, "cannot load the sky map \"%s\": %s", rel, xerr.msg);
            else if ((st = fs_world_add_sky(c->w, path, sw, sh, rgb, &idx, c->err))) st = level__wrap(c, st);
        }
        level__pop(c);
    }
    if (!st && (st = fs_world_set_sky(c->w, poly, idx, rot, (float)inten, open, c->err))) st = level__wrap(c, st);
    if (!st && (st = fs_world_add_source(c->w, path, c->err))) st = level__wrap(c, st); /* play --watch */
    level__pop(c);
    return st;
}

/* ---------------------------------------------------------------- polytopes */

static fs_status level__parse_polytope(level__ctx *c, const json_t *pj)
{
    static const char *const keys[] = { "name", "box", "vertices", "facets", "material", "facet_materials",
                                        "facet_uv", "pose", "objects", "lights", "sky", NULL };
    fs_status st;
    const char *name;
    int material, idx = -1;
    if ((st = level__expect_object(c, pj, "a polytope")) || (st = level__check_keys(c, pj, keys, "a polytope")) ||
        (st = level__key_str(c, pj, "name", "a polytope", true, 63, &name)))
        return st;
    int other = fs_world_find_polytope(c->w, name);
    if (other >= 0) {
        level__push_key(c, "name");
        st = level__fail(c, FS_ERR_VALUE, "duplicate polytope name \"%s\" (also $.polytopes[%d]); names must be unique",
                         name, other);
        level__pop(c);
        return st;
    }
    if ((st = level__key_material(c, pj, "a polytope", &material))) return st;
    bool has_box = json_object_get(pj, "box") != NULL;
    bool has_general = json_object_get(pj, "vertices") || json_object_get(pj, "facets");
    if (has_box && has_general)
        return level__fail(c, FS_ERR_SCHEMA, "a polytope has either \"box\" or \"vertices\" and \"facets\", not both");
    if (!has_box && !has_general)
        return level__fail(c, FS_ERR_SCHEMA, "missing required key \"box\" (or \"vertices\" and \"facets\") in a "
                                             "polytope");
    st = has_box ? level__parse_box(c, pj, name, material, &idx) : level__parse_general(c, pj, name, material, &idx);
    if (st) return st;
    if ((st = level__parse_facet_materials(c, pj, idx))) return st;
    if ((st = level__parse_facet_uv(c, pj, idx))) return st;
    if ((st = level__parse_sky(c, pj, idx))) return st;
    if (c->n > 0) {
        if (!json_object_get(pj, "pose"))
            return level__fail(c, FS_ERR_VALUE, "polytope \"%s\" has no pose, but others have: give every polytope a "
                                                "pose or none",
                               name);
        if ((st = level__parse_pose(c, pj, idx))) return st;
    }
    if ((st = level__parse_list(c, pj, idx, false))) return st;
    return level__parse_list(c, pj, idx, true);
}

/* ---------------------------------------------------------------- doors */

typedef struct level__end {
    int poly, facet, np;
    bool has_patch;
    double patch[FS_MAX_PATCH_VERTS][3];
} level__end;

static fs_status level__parse_end(level__ctx *c, const json_t *door, const char *key, level__end *e)
{
    static const char *const keys[] = { "polytope", "facet", "patch", NULL };
    json_t *ej = json_object_get(door, key);
    if (!ej) return level__missing(c, key, "a door");
    fs_status st;
    level__push_key(c, key);
    if ((st = level__expect_object(c, ej, "a door side {polytope, facet, patch}")) ||
        (st = level__check_keys(c, ej, keys, "a door side")))
        goto done;
    json_t *pj = json_object_get(ej, "polytope"), *fj = json_object_get(ej, "facet"),
           *patch = json_object_get(ej, "patch");
    if (!pj) {
        st = level__missing(c, "polytope", "a door side");
        goto done;
    }
    if (!fj) {
        st = level__missing(c, "facet", "a door side");
        goto done;
    }
    level__push_key(c, "polytope");
    st = level__find_polytope(c, pj, &e->poly);
    level__pop(c);
    if (st) goto done;
    level__push_key(c, "facet");
    st = level__facet_index(c, fj, e->poly, &e->facet);
    level__pop(c);
    if (st) goto done;
    e->has_patch = patch != NULL;
    if (!patch) {
        e->np = c->w->polytopes[e->poly].facets[e->facet].nverts;
        goto done;
    }
    level__push_key(c, "patch");
    if (json_is_array(patch) && json_array_size(patch) > FS_MAX_PATCH_VERTS)
        st = level__fail(c, FS_ERR_LIMIT, "a patch with %zu vertices: over FS_MAX_PATCH_VERTS (%d)",
                         json_array_size(patch), FS_MAX_PATCH_VERTS);
    else if (c->m == 2)
        st = level__expect_array(c, patch, 2, 2, "a door patch of a 2-manifold (its two endpoints)");
    else
        st = level__expect_array(c, patch, 3, FS_MAX_PATCH_VERTS, "a door patch (a convex polygon)");
    e->np = st ? 0 : (int)json_array_size(patch);
    for (int i = 0; !st && i < e->np; i++) {
        level__push_index(c, i);
        st = level__point(c, json_array_get(patch, (size_t)i), LEVEL__COORD, e->patch[i]);
        level__pop(c);
    }
    level__pop(c);
done:
    level__pop(c);
    return st;
}

static int level__doors_on(const level__ctx *c, int poly, int facet)
{
    if (c->facet_doors) return c->facet_doors[(size_t)poly * FS_MAX_FACETS + (size_t)facet];
    int k = 0;
    for (int i = 0; i < c->w->ndoors; i++)
        if (c->w->doors[i].from == poly && c->w->doors[i].facet == facet) k++;
    return k;
}

/* `turn` and `mirror` (level_door.c): check them, and write the vertex map they select (or the
 * given map, checked for orientation) into map_out. */
static fs_status level__door_turn(level__ctx *c, const json_t *dj, const level__end *a, const level__end *b,
                                  const int *map, int *map_out)
{
    json_t *tj = json_object_get(dj, "turn");
    fs_status st;
    double turn = 0;
    bool mirror = false;
    if (tj && map) {
        level__push_key(c, "turn");
        st = level__fail(c, FS_ERR_VALUE, "a door has either \"map\" (the general form) or \"turn\", not both");
        level__pop(c);
        return st;
    }
    if (tj) {
        level__push_key(c, "turn");
        st = level__num(c, tj, LEVEL__RANGE(-3600.0, 3600.0), &turn);
        level__pop(c);
        if (st) return st;
    }
    if ((st = level__key_bool(c, dj, "mirror", &mirror))) return st;
    const fs_polytope *A = &c->w->polytopes[a->poly], *B = &c->w->polytopes[b->poly];
    double pa[FS_MAX_PATCH_VERTS][3], pb[FS_MAX_PATCH_VERTS][3];
    const level__end *ends[2] = { a, b };
    double(*pts[2])[3] = { pa, pb };
    for (int e = 0; e < 2; e++) {
        const fs_polytope *P = e ? B : A;
        const fs_facet *F = &P->facets[ends[e]->facet];
        for (int i = 0; i < ends[e]->np; i++)
            for (int k = 0; k < 3; k++)
                pts[e][i][k] = ends[e]->has_patch ? ends[e]->patch[i][k] : P->verts[F->verts[i]][k];
    }
    level_door_spec spec = { .m = c->m, .A = A, .B = B, .fa = a->facet, .fb = b->facet, .np = a->np, .pa = (const double(*)[3])pa, .pb = (const double(*)[3])pb, .has_map = map != NULL, .map = map, .has_turn = tj != NULL, .turn = turn, .mirror = mirror };
    char msg[700];
    st = level_door_resolve(&spec, map_out, msg, sizeof msg);
    if (st) return level__fail(c, st, "%s", msg);
    return FS_OK;
}

static fs_status level__parse_door(level__ctx *c, const json_t *dj)
{
    static const char *const keys[] = { "a", "b", "map", "turn", "mirror", "cut", NULL };
    fs_status st;
    level__end a, b;
    int map[FS_MAX_PATCH_VERTS];
    if ((st = level__expect_object(c, dj, "a door")) || (st = level__check_keys(c, dj, keys, "a door")) ||
        (st = level__parse_end(c, dj, "a", &a)) || (st = level__parse_end(c, dj, "b", &b)))
        return st;
    const fs_world *w = c->w;
    if (a.np != b.np)
        return level__fail(c, FS_ERR_GEOMETRY, "the a side has %d vertices and the b side %d: patches with different "
                                               "vertex counts cannot be congruent",
                           a.np, b.np);
    json_t *mj = json_object_get(dj, "map");
    if (mj) {
        level__push_key(c, "map");
        st = level__expect_array(c, mj, (size_t)a.np, (size_t)a.np, "the vertex map (one b index per a vertex)");
        int used_by[FS_MAX_PATCH_VERTS];
        for (int i = 0; i < FS_MAX_PATCH_VERTS; i++) used_by[i] = -1;
        for (int i = 0; !st && i < a.np; i++) {
            level__push_index(c, i);
            st = level__int(c, json_array_get(mj, (size_t)i), INT_MIN, INT_MAX, &map[i]);
            if (!st && (map[i] < 0 || map[i] >= b.np))
                st = level__fail(c, FS_ERR_VALUE, "map entry %d is out of range: the b side has %d vertices (0..%d)",
                                 map[i], b.np, b.np - 1);
            if (!st && used_by[map[i]] >= 0) {
                int unused = 0;
                for (int k = 0; k < b.np; k++) {
                    bool hit = false;
                    for (int q = 0; q < a.np && !hit; q++) {
                        json_t *e = json_array_get(mj, (size_t)q);
                        hit = json_is_number(e) && (int)json_number_value(e) == k;
                    }
                    if (!hit) {
                        unused = k;
                        break;
                    }
                }
                st = level__fail(c, FS_ERR_VALUE, "the map is not a bijection: a vertices %d and %d both go to b "
                                                  "vertex %d, and no a vertex goes to b vertex %d",
                                 used_by[map[i]], i, map[i], unused);
            }
            if (!st) used_by[map[i]] = i;
            level__pop(c);
        }
        level__pop(c);
        if (st) return st;
    }
    if ((st = level__door_turn(c, dj, &a, &b, mj ? map : NULL, map))) return st;
    int need_a = 1 + (a.poly == b.poly && a.facet == b.facet);
    if (level__doors_on(c, a.poly, a.facet) + need_a > FS_MAX_DOORS_PER_FACET ||
        level__doors_on(c, b.poly, b.facet) + 1 > FS_MAX_DOORS_PER_FACET) {
        bool on_a = level__doors_on(c, a.poly, a.facet) + need_a > FS_MAX_DOORS_PER_FACET;
        const level__end *e = on_a ? &a : &b;
        return level__fail(c, FS_ERR_LIMIT, "too many doors on facet %d of polytope \"%s\": over "
                                            "FS_MAX_DOORS_PER_FACET (%d)",
                           e->facet, w->polytopes[e->poly].name, FS_MAX_DOORS_PER_FACET);
    }
    /* "cut": true marks a face made by cutting a room into pieces (docs/level-format.md) */
    bool cut = false;
    if ((st = level__key_bool(c, dj, "cut", &cut))) return st;
    int di = -1;
    st = fs_world_add_door(c->w, a.poly, a.facet, a.has_patch ? a.np : 0,
                           a.has_patch ? (const double(*)[3])a.patch : NULL, b.poly, b.facet,
                           b.has_patch ? b.np : 0, b.has_patch ? (const double(*)[3])b.patch : NULL,
                           map, &di, c->err);
    if (!st && cut) st = fs_world_set_door_cut(c->w, di, c->err);
    if (st) return level__wrap(c, st);
    if (c->facet_doors) { /* the door and its twin, leaving a and b */
        c->facet_doors[(size_t)a.poly * FS_MAX_FACETS + (size_t)a.facet]++;
        c->facet_doors[(size_t)b.poly * FS_MAX_FACETS + (size_t)b.facet]++;
    }
    return FS_OK;
}

/* ---------------------------------------------------------------- camera, render */

static fs_status level__parse_camera(level__ctx *c, const json_t *root)
{
    static const char *const keys[] = { "polytope", "position", "look_at", "view", "up", "fov", NULL };
    json_t *cj = json_object_get(root, "camera");
    if (!cj) return level__missing(c, "camera", "the level");
    fs_camera *cam = &c->w->camera;
    fs_status st;
    double look[3], up[3] = { 0, 0, 1 };
    bool has_look, has_view, has_up;
    level__push_key(c, "camera");
    if ((st = level__expect_object(c, cj, "the camera")) || (st = level__check_keys(c, cj, keys, "the camera")))
        goto done;
    json_t *pj = json_object_get(cj, "polytope");
    if (!pj) {
        st = level__missing(c, "polytope", "the camera");
        goto done;
    }
    level__push_key(c, "polytope");
    st = level__find_polytope(c, pj, &cam->polytope);
    level__pop(c);
    if (st) goto done;
    if ((st = level__key_point(c, cj, "position", "the camera", true, LEVEL__COORD, cam->pos, NULL))) goto done;
    level__push_key(c, "position");
    st = level__check_inside(c, cam->polytope, cam->pos, 0.0, false, "the camera");
    level__pop(c);
    if (st) goto done;
    has_look = json_object_get(cj, "look_at") != NULL;
    has_view = json_object_get(cj, "view") != NULL;
    if (has_look && has_view) {
        st = level__fail(c, FS_ERR_SCHEMA, "give either look_at or view, not both");
        goto done;
    }
    if (!has_look && !has_view) {
        st = level__missing(c, "look_at\" (or \"view", "the camera");
        goto done;
    }
    if ((st = level__key_point(c, cj, has_look ? "look_at" : "view", "the camera", true, LEVEL__COORD, look, NULL)))
        goto done;
    for (int k = 0; k < 3; k++) cam->view[k] = has_look ? look[k] - cam->pos[k] : look[k];
    double vl = sqrt(cam->view[0] * cam->view[0] + cam->view[1] * cam->view[1] + cam->view[2] * cam->view[2]);
    if (!(vl > 1e-12)) {
        level__push_key(c, has_look ? "look_at" : "view");
        st = level__fail(c, FS_ERR_VALUE, has_look ? "look_at equals the camera position: no view direction" : "view is the zero vector: no view direction");
        level__pop(c);
        goto done;
    }
    has_up = json_object_get(cj, "up") != NULL;
    if (has_up && c->m == 2) {
        level__push_key(c, "up");
        st = level__fail(c, FS_ERR_SCHEMA, "up is only for manifold_dim 3 (a 2-D camera's up is the manifold normal)");
        level__pop(c);
        goto done;
    }
    if (has_up && (st = level__key_vec(c, cj, "up", "the camera", true, 3, LEVEL__COORD, up, NULL))) goto done;
    if (c->m == 3) {
        double cr[3] = { cam->view[1] * up[2] - cam->view[2] * up[1], cam->view[2] * up[0] - cam->view[0] * up[2],
                         cam->view[0] * up[1] - cam->view[1] * up[0] };
        double ul = sqrt(up[0] * up[0] + up[1] * up[1] + up[2] * up[2]);
        double sn = sqrt(cr[0] * cr[0] + cr[1] * cr[1] + cr[2] * cr[2]) / (vl * (ul > 0 ? ul : 1));
        if (!(ul > 1e-12) || sn < 1e-6) {
            /* At $.camera.up when given; the default +z is the camera's fault as a whole. */
            if (has_up) level__push_key(c, "up");
            st = level__fail(c, FS_ERR_VALUE, "%s is %s the view direction: cannot orient the camera%s",
                             has_up ? "up" : "the default up +z", ul > 1e-12 ? "parallel to" : "zero, not orthogonal to",
                             has_up ? "" : " (give \"up\")");
            if (has_up) level__pop(c);
            goto done;
        }
    }
    for (int k = 0; k < 3; k++) cam->up[k] = c->m == 3 ? up[k] : (k == 2 ? 1.0 : 0.0);
    st = level__key_num(c, cj, "fov", "the camera", false, 70.0, ((level__range){ 0, 179, true, true }), &cam->fov_deg);
done:
    level__pop(c);
    return st;
}

static fs_status level__parse_render(level__ctx *c, const json_t *root)
{
    static const char *const keys[] = { "max_crossings", "max_distance", "background", "ambient", NULL };
    static const float bg[3] = { 0.02f, 0.02f, 0.05f }, amb[3] = { 0.08f, 0.08f, 0.08f };
    fs_render_settings *r = &c->w->render;
    json_t *rj = json_object_get(root, "render");
    json_t *empty = NULL;
    fs_status st;
    if (!rj) rj = empty = json_object(); /* every default in one place: the calls below */
    if (!rj) return level__fail(c, FS_ERR_NOMEM, "out of memory");
    level__push_key(c, "render");
    if (!(st = level__expect_object(c, rj, "the render settings")) &&
        !(st = level__check_keys(c, rj, keys, "the render settings")) &&
        !(st = level__key_int(c, rj, "max_crossings", "the render settings", false, 32, 0, FS_LEVEL_MAX_CROSSINGS,
                              &r->max_crossings)) &&
        !(st = level__key_num(c, rj, "max_distance", "the render settings", false, 200.0, LEVEL__POSITIVE(1e9),
                              &r->max_distance)) &&
        !(st = level__key_color(c, rj, "background", "the render settings", false, bg, LEVEL__RANGE(0, 1e6),
                                r->background)))
        st = level__key_color(c, rj, "ambient", "the render settings", false, amb, LEVEL__RANGE(0, 1e6), r->ambient);
    level__pop(c);
    json_decref(empty);
    return st;
}

/* ---------------------------------------------------------------- the document */

static fs_status level__parse_root(level__ctx *c, const json_t *root)
{
    static const char *const keys[] = { "$schema", "format", "name", "manifold_dim", "embedding_dim", "materials",
                                        "polytopes", "doors", "camera", "render", NULL };
    fs_status st;
    const char *format, *name, *schema;
    int m, n = 0;
    if ((st = level__expect_object(c, root, "a level"))) return st;
    /* The format first: another kind of file (a game script, a newer level) is named as such
     * instead of being reported by its first unknown key. */
    if ((st = level__key_str(c, root, "format", "the level", true, 64, &format))) return st;
    if (strcmp(format, FS_LEVEL_FORMAT) != 0) {
        level__push_key(c, "format");
        st = level__fail(c, FS_ERR_VALUE, "unsupported format \"%s\": this loader reads \"%s\"%s", format,
                         FS_LEVEL_FORMAT, strncmp(format, "foldspace-level/", 16) == 0 ? "" : " (is this a level file?)");
        level__pop(c);
        return st;
    }
    if ((st = level__check_keys(c, root, keys, "the level"))) return st;
    if ((st = level__key_str(c, root, "$schema", "the level", false, 1024, &schema))) return st;
    if ((st = level__key_int(c, root, "manifold_dim", "the level", true, 0, INT_MIN, INT_MAX, &m))) return st;
    if (m != 2 && m != 3) {
        level__push_key(c, "manifold_dim");
        st = level__fail(c, FS_ERR_VALUE, "manifold_dim must be 2 or 3, found %d", m);
        level__pop(c);
        return st;
    }
    c->m = m;
    if ((st = level__key_str(c, root, "name", "the level", false, 127, &name))) return st;

    /* Poses decide whether embedding_dim is required; find the first polytope that has one. */
    json_t *polys = json_object_get(root, "polytopes");
    int first_pose = -1;
    for (size_t i = 0; json_is_array(polys) && i < json_array_size(polys) && first_pose < 0; i++)
        if (json_is_object(json_array_get(polys, i)) && json_object_get(json_array_get(polys, i), "pose"))
            first_pose = (int)i;
    json_t *nj = json_object_get(root, "embedding_dim");
    if (nj) {
        level__push_key(c, "embedding_dim");
        st = level__int(c, nj, INT_MIN, INT_MAX, &n);
        if (!st && n > FS_NMAX)
            st = level__fail(c, FS_ERR_LIMIT, "embedding_dim %d is over the maximum FS_NMAX (%d)", n, FS_NMAX);
        if (!st && n <= m)
            st = level__fail(c, FS_ERR_VALUE, "embedding_dim must be greater than manifold_dim (%d), found %d", m, n);
        level__pop(c);
        if (st) return st;
    } else if (first_pose >= 0) {
        return level__fail(c, FS_ERR_SCHEMA, "missing required key \"embedding_dim\" in the level (required because "
                                             "$.polytopes[%d] has a pose)",
                           first_pose);
    }
    c->n = first_pose >= 0 ? n : 0; /* without poses embedding_dim is checked, then has nothing to apply to */

    if (!(c->w = fs_world_create(m))) return level__fail(c, FS_ERR_NOMEM, "out of memory creating the world");
    if (name) snprintf(c->w->name, sizeof c->w->name, "%s", name);

    if ((st = level__parse_materials(c, root))) return st;

    if (!polys) return level__missing(c, "polytopes", "the level");
    level__push_key(c, "polytopes");
    if (json_is_array(polys) && json_array_size(polys) > FS_MAX_POLYTOPES)
        st = level__fail(c, FS_ERR_LIMIT, "too many polytopes: %zu > FS_MAX_POLYTOPES (%d)", json_array_size(polys),
                         FS_MAX_POLYTOPES);
    else
        st = level__expect_array(c, polys, 1, FS_MAX_POLYTOPES, "the polytopes");
    for (size_t i = 0; !st && i < json_array_size(polys); i++) {
        level__push_index(c, (int)i);
        st = level__parse_polytope(c, json_array_get(polys, i));
        level__pop(c);
    }
    level__pop(c);
    if (st) return st;

    json_t *doors = json_object_get(root, "doors");
    if (doors) {
        level__push_key(c, "doors");
        st = level__expect_array(c, doors, 0, SIZE_MAX, "the doors");
        c->facet_doors = st ? NULL : calloc((size_t)c->w->npolytopes * FS_MAX_FACETS, 1);
        for (size_t i = 0; !st && i < json_array_size(doors); i++) {
            level__push_index(c, (int)i);
            st = level__parse_door(c, json_array_get(doors, i));
            level__pop(c);
        }
        free(c->facet_doors);
        c->facet_doors = NULL;
        level__pop(c);
        if (st) return st;
    }
    if ((st = level__parse_camera(c, root))) return st;
    if ((st = level__parse_render(c, root))) return st;

    st = fs_world_finalize(c->w, c->err);
    if (st) {
        /* The world's final checks know no JSON path; keep the file so the report says where. */
        if (c->err->msg[0] == '\0') snprintf(c->err->msg, sizeof c->err->msg, "%s", fs_status_name(st));
        c->err->status = st;
        snprintf(c->err->file, sizeof c->err->file, "%s", c->file ? c->file : "");
        c->err->path[0] = '\0';
        c->err->line = c->err->column = 0;
    }
    return st;
}

/* jansson's messages are terse; say what the usual causes mean in level terms. */
static fs_status level__syntax_error(level__ctx *c, const json_error_t *je)
{
    fs_error *e = c->err;
    const char *hint = "";
    if (json_error_code(je) == json_error_duplicate_key)
        hint = " (a key may appear only once in an object)";
    else if (strstr(je->text, "real number overflow"))
        hint = " (a number too large for a double, the largest is about 1.8e308; JSON has no infinity)";
    else if (strstr(je->text, "too big integer") || strstr(je->text, "too big negative integer"))
        hint = " (integers must fit in 64 bits)";
    else if (strstr(je->text, "NaN") || strstr(je->text, "nan") || strstr(je->text, "Infinity") ||
             strstr(je->text, "inf"))
        hint = " (JSON has no NaN or Infinity literals)";
    memset(e, 0, sizeof *e);
    e->status = FS_ERR_SYNTAX;
    snprintf(e->file, sizeof e->file, "%s", c->file ? c->file : "");
    e->line = je->line > 0 ? je->line : 0;
    e->column = je->column > 0 ? je->column : 0;
    snprintf(e->msg, sizeof e->msg, "%s: %s%s",
             json_error_code(je) == json_error_duplicate_key ? "duplicate key" : "invalid JSON", je->text, hint);
    return FS_ERR_SYNTAX;
}

/* The top-level "polytopes" array is counted in the text before jansson builds it: 10^6 polytopes in
 * a file would take the better part of a gigabyte as a JSON tree before FS_MAX_POLYTOPES could refuse
 * them. A plain scan (strings skipped, depth tracked); the parse that follows reports everything else. */
static size_t level__count_top_array(const char *text, size_t len, const char *key)
{
    int depth = 0;
    size_t klen = strlen(key), count = 0;
    bool counting = false, any = false;
    for (size_t i = 0; i < len; i++) {
        char ch = text[i];
        if (ch == '"') {
            size_t j = i + 1;
            while (j < len && text[j] != '"') j += text[j] == '\\' ? 2 : 1;
            if (depth == 1 && j - i - 1 == klen && memcmp(text + i + 1, key, klen) == 0) {
                size_t k = j + 1;
                while (k < len && (text[k] == ' ' || text[k] == '\t' || text[k] == '\n' || text[k] == '\r')) k++;
                if (k < len && text[k] == ':') {
                    k++;
                    while (k < len && (text[k] == ' ' || text[k] == '\t' || text[k] == '\n' || text[k] == '\r')) k++;
                    if (k < len && text[k] == '[') {
                        counting = true;
                        depth++;
                        i = k;
                        continue;
                    }
                }
            }
            if (counting && depth == 2) any = true;
            i = j;
            continue;
        }
        if (ch == '{' || ch == '[') {
            if (counting && depth == 2) any = true;
            depth++;
        } else if (ch == '}' || ch == ']') {
            depth--;
            if (counting && depth == 1) return any ? count + 1 : 0;
        } else if (counting && depth == 2) {
            if (ch == ',') count++;
            else if (ch != ' ' && ch != '\t' && ch != '\n' && ch != '\r') any = true;
        }
    }
    return counting && any ? count + 1 : 0;
}

static fs_status level__load_text_in(const char *text, size_t len, const char *name, const char *content_dir,
                                     fs_world **out, fs_error *err);
static fs_status level__load_text(const char *text, size_t len, const char *name, fs_world **out, fs_error *err)
{
    return level__load_text_in(text, len, name, NULL, out, err);
}

static fs_status level__load_text_in(const char *text, size_t len, const char *name, const char *content_dir,
                                     fs_world **out, fs_error *err)
{
    fs_error local;
    if (!err) err = &local;
    memset(err, 0, sizeof *err);
    if (out) *out = NULL;
    level__ctx c;
    memset(&c, 0, sizeof c);
    c.err = err;
    c.file = name;
    c.text = text;
    c.text_len = len;
    c.content_dir = content_dir;
    if (!out) return level__fail(&c, FS_ERR_INTERNAL, "fs_level_load: out is NULL");
    size_t i = 0;
    while (i < len && (text[i] == ' ' || text[i] == '\t' || text[i] == '\n' || text[i] == '\r')) i++;
    if (i == len) {
        fs_status st = level__fail(&c, FS_ERR_SYNTAX, "the level is empty: expected a JSON object");
        err->path[0] = '\0';
        err->line = 1;
        err->column = 1;
        return st;
    }
    size_t npoly = level__count_top_array(text, len, "polytopes");
    if (npoly > FS_MAX_POLYTOPES) {
        fs_status lst = level__fail(&c, FS_ERR_LIMIT, "too many polytopes: %zu > FS_MAX_POLYTOPES (%d), counted before "
                                                      "parsing",
                                    npoly, FS_MAX_POLYTOPES);
        snprintf(err->path, sizeof err->path, "$.polytopes");
        return lst;
    }
    json_error_t je;
    json_t *root = json_loadb(text, len, JSON_REJECT_DUPLICATES, &je);
    if (!root) return level__syntax_error(&c, &je);
    fs_status st = level__parse_root(&c, root);
    json_decref(root);
    if (st) {
        fs_world_destroy(c.w);
        return st;
    }
    *out = c.w;
    return FS_OK;
}

fs_status fs_level_load_string(const char *json_text, const char *name_for_errors, fs_world **out, fs_error *err)
{
    if (!json_text) {
        fs_error local;
        if (!err) err = &local;
        if (out) *out = NULL;
        memset(err, 0, sizeof *err);
        return fs_error_set(err, FS_ERR_INTERNAL, "fs_level_load_string: json_text is NULL");
    }
    return level__load_text(json_text, strlen(json_text), name_for_errors ? name_for_errors : "<string>", out, err);
}

fs_status fs_level_load(const char *path, fs_world **out, fs_error *err)
{
    return fs_level_load_in(path, NULL, out, err);
}

fs_status fs_level_load_in(const char *path, const char *content_dir, fs_world **out, fs_error *err)
{
    fs_error local;
    if (!err) err = &local;
    memset(err, 0, sizeof *err);
    if (out) *out = NULL;
    snprintf(err->file, sizeof err->file, "%s", path ? path : "");
    if (!path) return fs_error_set(err, FS_ERR_INTERNAL, "fs_level_load: path is NULL");
    if (content_dir) { /* a content root that is no folder is an error before the level is read */
        char root[FS_IO_PATH_MAX];
        fs_status rs = fs_io_content_root(path, content_dir, root, err);
        if (rs) {
            snprintf(err->file, sizeof err->file, "%s", path);
            return rs;
        }
    }
    /* a regular file (not /dev/zero, not a FIFO), its size checked before a byte is read */
    char *buf = NULL;
    size_t len = 0;
    fs_status st = fs_io_read_file(path, FS_LEVEL_MAX_FILE_BYTES, "the level", &buf, &len, err);
    if (st) {
        snprintf(err->file, sizeof err->file, "%s", path);
        return st;
    }
    st = level__load_text_in(buf, len, path, content_dir, out, err);
    free(buf);
    /* the level file itself is one of the world's files too (play --watch) */
    if (st == FS_OK && out && *out && (st = fs_world_add_source(*out, path, err)) != FS_OK) {
        fs_world_destroy(*out);
        *out = NULL;
    }
    return st;
}

void fs_level_summary(const fs_world *w, char *out, size_t out_size)
{
    int ntri = w->ntris;
    char dims[64];
    if (w->has_poses) snprintf(dims, sizeof dims, "m = %d, poses in R^%d", w->m, w->n);
    else snprintf(dims, sizeof dims, "m = %d, no poses", w->m);
    snprintf(out, out_size, "%d polytope%s, %d door%s, %d object%s (%d triangle%s), %d light%s, %d material%s, %s",
             w->npolytopes, w->npolytopes == 1 ? "" : "s", w->ndoors / 2, w->ndoors / 2 == 1 ? "" : "s", w->nobjects,
             w->nobjects == 1 ? "" : "s", ntri, ntri == 1 ? "" : "s", w->nlights, w->nlights == 1 ? "" : "s",
             w->nmaterials, w->nmaterials == 1 ? "" : "s", dims);
}

/* fs_world.c - building and querying the world model: polytopes in local coordinates, door patches
 * with the intrinsic gluing isometry derived from a vertex correspondence, objects, lights, poses.
 * Geometry checks live here (not in the loader) so that every way of building a world gets them. */
#include "fs_world.h"

#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_vec3.h"

/* ---------------------------------------------------------------- create / destroy */

fs_world *fs_world_create(int m)
{
    if (m != 2 && m != 3) return NULL;
    fs_world *w = calloc(1, sizeof *w);
    if (!w) return NULL;
    w->m = m;
    w->render.max_crossings = 32;
    w->render.max_distance = 200.0;
    w->render.background[0] = 0.02f;
    w->render.background[1] = 0.02f;
    w->render.background[2] = 0.05f;
    w->render.ambient[0] = w->render.ambient[1] = w->render.ambient[2] = 0.08f;
    w->camera.polytope = -1;
    w->camera.view[0] = 1.0;
    w->camera.up[2] = 1.0;
    w->camera.fov_deg = 70.0;
    return w;
}

void fs_world_destroy(fs_world *w)
{
    if (!w) return;
    free(w->materials);
    free(w->polytopes);
    free(w->doors);
    free(w->objects);
    free(w->tris);
    free(w->lights);
    for (int i = 0; i < w->nskies; i++) free(w->skies[i].rgb);
    free(w->skies);
    for (int i = 0; i < w->ntextures; i++) free(w->textures[i].texels);
    free(w->textures);
    free(w->facet_uvs);
    for (int i = 0; i < w->nsources; i++) free(w->sources[i]);
    free(w->sources);
    for (int i = 0; i < w->nmesh_files; i++) free(w->mesh_files[i].path);
    free(w->mesh_files);
    free(w->name_slots);
    free(w);
}

/* Grow a dynamic array to hold `need` elements; the new ones are zeroed unless `raw` (the caller
 * writes them all at once: a million triangles are 120 MB, and zeroing first doubles the work). */
static bool world__reserve_as(void **arr, int *cap, int need, size_t elem, bool raw)
{
    if (need <= *cap) return true;
    int nc = *cap ? *cap : 8;
    while (nc < need) nc *= 2;
    void *p = realloc(*arr, (size_t)nc * elem);
    if (!p) return false;
    if (!raw) memset((char *)p + (size_t)*cap * elem, 0, (size_t)(nc - *cap) * elem);
    *arr = p;
    *cap = nc;
    return true;
}

static bool world__reserve(void **arr, int *cap, int need, size_t elem)
{
    return world__reserve_as(arr, cap, need, elem, false);
}

fs_status fs_world_add_source(fs_world *w, const char *path, fs_error *err)
{
    if (!path || !path[0]) return FS_OK;
    for (int i = 0; i < w->nsources; i++)
        if (!strcmp(w->sources[i], path)) return FS_OK;
    char *copy = malloc(strlen(path) + 1);
    if (!copy || !world__reserve((void **)&w->sources, &w->cap_sources, w->nsources + 1, sizeof *w->sources)) {
        free(copy);
        return fs_error_set(err, FS_ERR_NOMEM, "out of memory recording the world's files");
    }
    strcpy(copy, path);
    w->sources[w->nsources++] = copy;
    return FS_OK;
}
#define WORLD_PUSH(w, arr, count, cap, err)                                                   \
    do {                                                                                      \
        if (!world__reserve((void **)&(w)->arr, &(w)->cap, (w)->count + 1, sizeof *(w)->arr)) \
            return fs_error_set(err, FS_ERR_NOMEM, "out of memory growing " #arr);            \
    } while (0)

static void world__copy_name(char *dst, size_t size, const char *src)
{
    snprintf(dst, size, "%s", src ? src : "");
}

/* ---------------------------------------------------------------- materials */

fs_status fs_world_add_material(fs_world *w, const fs_material *mat, int *out_index, fs_error *err)
{
    if (fs_world_find_material(w, mat->name) >= 0)
        return fs_error_set(err, FS_ERR_VALUE, "material \"%s\" is defined twice", mat->name);
    if (w->nmaterials >= 65535) return fs_error_set(err, FS_ERR_LIMIT, "more than 65535 materials");
    if (mat->texture < 0 || mat->texture > w->ntextures)
        return fs_error_set(err, FS_ERR_REFERENCE, "material \"%s\" names texture %d, the world has %d", mat->name,
                            mat->texture - 1, w->ntextures);
    if (mat->texture > 0 && w->m != 3)
        return fs_error_set(err, FS_ERR_VALUE, "material \"%s\": textures need manifold_dim 3", mat->name);
    WORLD_PUSH(w, materials, nmaterials, cap_materials, err);
    w->materials[w->nmaterials] = *mat;
    if (out_index) *out_index = w->nmaterials;
    w->nmaterials++;
    return FS_OK;
}

int fs_world_find_material(const fs_world *w, const char *name)
{
    for (int i = 0; i < w->nmaterials; i++)
        if (strcmp(w->materials[i].name, name) == 0) return i;
    return -1;
}

static uint32_t world__name_hash(const char *s)
{
    uint32_t h = 2166136261u; /* FNV-1a */
    for (; *s; s++) h = (h ^ (unsigned char)*s) * 16777619u;
    return h;
}

/* Puts polytope i into the table, which has room (world__name_reserve). */
static void world__name_insert(fs_world *w, int i)
{
    uint32_t mask = (uint32_t)w->name_cap - 1, h = world__name_hash(w->polytopes[i].name) & mask;
    while (w->name_slots[h] >= 0) h = (h + 1) & mask;
    w->name_slots[h] = i;
}

/* Room for one more polytope: the table grows (and is rebuilt) before a polytope is committed, so
 * committing it cannot fail. */
static bool world__name_reserve(fs_world *w)
{
    if (2 * (w->npolytopes + 1) <= w->name_cap) return true;
    int cap = w->name_cap ? 2 * w->name_cap : 64;
    int *slots = malloc((size_t)cap * sizeof *slots);
    if (!slots) return false;
    free(w->name_slots);
    w->name_slots = slots;
    w->name_cap = cap;
    for (int k = 0; k < cap; k++) slots[k] = -1;
    for (int i = 0; i < w->npolytopes; i++) world__name_insert(w, i);
    return true;
}

int fs_world_find_polytope(const fs_world *w, const char *name)
{
    if (!w->name_cap) return -1;
    uint32_t mask = (uint32_t)w->name_cap - 1, h = world__name_hash(name) & mask;
    for (int i; (i = w->name_slots[h]) >= 0; h = (h + 1) & mask)
        if (strcmp(w->polytopes[i].name, name) == 0) return i;
    return -1;
}

/* ---------------------------------------------------------------- polytopes */

static double polytope__extent(const fs_polytope *p)
{
    double e = 0;
    for (int i = 0; i < p->nverts; i++)
        for (int k = 0; k < 3; k++) e = fmax(e, fabs(p->verts[i][k] - p->centroid[k]));
    return e > 0 ? e : 1.0;
}

static fs_status world__new_polytope(fs_world *w, const char *name, int material, fs_polytope **out, fs_error *err)
{
    if (!name || !name[0]) return fs_error_set(err, FS_ERR_VALUE, "polytope name is empty");
    if (fs_world_find_polytope(w, name) >= 0)
        return fs_error_set(err, FS_ERR_VALUE, "polytope name \"%s\" is used twice", name);
    if (w->npolytopes >= FS_MAX_POLYTOPES)
        return fs_error_set(err, FS_ERR_LIMIT, "more than FS_MAX_POLYTOPES = %d polytopes", FS_MAX_POLYTOPES);
    if (material < 0 || material >= w->nmaterials)
        return fs_error_set(err, FS_ERR_REFERENCE, "material index %d out of range", material);
    if (!world__name_reserve(w)) return fs_error_set(err, FS_ERR_NOMEM, "out of memory indexing polytope names");
    WORLD_PUSH(w, polytopes, npolytopes, cap_polytopes, err);
    fs_polytope *p = &w->polytopes[w->npolytopes];
    memset(p, 0, sizeof *p);
    world__copy_name(p->name, sizeof p->name, name);
    p->sky = -1;
    *out = p;
    return FS_OK;
}

fs_status fs_world_add_box(fs_world *w, const char *name, const double size[3], int material,
                           int *out_index, fs_error *err)
{
    int m = w->m;
    for (int k = 0; k < m; k++)
        if (!isfinite(size[k]) || size[k] <= 0)
            return fs_error_set(err, FS_ERR_VALUE, "box size along axis %d must be a positive finite number, found %g", k, size[k]);
    fs_polytope *p;
    fs_status s = world__new_polytope(w, name, material, &p, err);
    if (s) return s;
    p->is_box = true;
    for (int k = 0; k < 3; k++) p->box_size[k] = k < m ? size[k] : 0.0;
    /* Vertex index bits: 1 = +x, 2 = +y, 4 = +z. */
    p->nverts = 1 << m;
    for (int i = 0; i < p->nverts; i++)
        for (int k = 0; k < 3; k++) p->verts[i][k] = (i >> k & 1) ? p->box_size[k] : 0.0;
    /* Canonical facet vertex orders: opposite facets list the same tangential pattern, so the
     * identity correspondence between +x of one box and -x of another is a translation. */
    static const int f3[6][4] = { { 0, 2, 6, 4 }, { 1, 3, 7, 5 }, { 0, 1, 5, 4 }, { 2, 3, 7, 6 }, { 0, 1, 3, 2 }, { 4, 5, 7, 6 } };
    static const int f2[4][2] = { { 0, 2 }, { 1, 3 }, { 0, 1 }, { 2, 3 } };
    p->nfacets = 2 * m;
    for (int f = 0; f < p->nfacets; f++) {
        fs_facet *fa = &p->facets[f];
        fa->nverts = m == 3 ? 4 : 2;
        for (int j = 0; j < fa->nverts; j++) fa->verts[j] = m == 3 ? f3[f][j] : f2[f][j];
        int axis = f / 2;
        double sgn = (f & 1) ? 1.0 : -1.0;
        fa->normal[axis] = sgn;
        fa->offset = (f & 1) ? p->box_size[axis] : 0.0;
        fa->material = material;
        fa->first_door = 0;
        fa->door_count = 0;
    }
    for (int k = 0; k < 3; k++) p->centroid[k] = 0.5 * p->box_size[k];
    p->pose.valid = false;
    if (out_index) *out_index = w->npolytopes;
    world__name_insert(w, w->npolytopes);
    w->npolytopes++;
    return FS_OK;
}

fs_status fs_world_add_polytope(fs_world *w, const char *name, int nverts, const double (*verts)[3],
                                int nfacets, const int *facet_nverts, const int *facet_verts,
                                int material, int *out_index, fs_error *err)
{
    int m = w->m;
    if (nverts < m + 1 || nverts > FS_MAX_POLY_VERTS)
        return fs_error_set(err, nverts > FS_MAX_POLY_VERTS ? FS_ERR_LIMIT : FS_ERR_VALUE,
                            "a polytope needs %d to FS_MAX_POLY_VERTS = %d vertices, found %d", m + 1, FS_MAX_POLY_VERTS, nverts);
    if (nfacets < m + 1 || nfacets > FS_MAX_FACETS)
        return fs_error_set(err, nfacets > FS_MAX_FACETS ? FS_ERR_LIMIT : FS_ERR_VALUE,
                            "a polytope needs %d to FS_MAX_FACETS = %d facets, found %d", m + 1, FS_MAX_FACETS, nfacets);
    for (int i = 0; i < nverts; i++)
        if (!fs_v3_finite(verts[i]))
            return fs_error_set(err, FS_ERR_VALUE, "vertex %d is not finite", i);
    fs_polytope tmp;
    memset(&tmp, 0, sizeof tmp);
    tmp.nverts = nverts;
    for (int i = 0; i < nverts; i++) {
        fs_v3_copy(tmp.verts[i], verts[i]);
        if (m == 2) tmp.verts[i][2] = 0.0;
        for (int k = 0; k < 3; k++) tmp.centroid[k] += tmp.verts[i][k] / nverts;
    }
    double ext = polytope__extent(&tmp);
    double tol = 1e-7 * ext;
    const int *fv = facet_verts;
    for (int f = 0; f < nfacets; f++) {
        fs_facet *fa = &tmp.facets[f];
        int k = facet_nverts[f];
        if (k < m || k > FS_MAX_FACET_VERTS || (m == 2 && k != 2))
            return fs_error_set(err, k > FS_MAX_FACET_VERTS ? FS_ERR_LIMIT : FS_ERR_VALUE,
                                "facet %d has %d vertices; expected %s", f, k, m == 2 ? "2" : "3 to FS_MAX_FACET_VERTS = 16");
        fa->nverts = k;
        for (int j = 0; j < k; j++) {
            if (fv[j] < 0 || fv[j] >= nverts)
                return fs_error_set(err, FS_ERR_VALUE, "facet %d vertex %d: index %d out of range [0, %d)", f, j, fv[j], nverts);
            for (int j2 = 0; j2 < j; j2++)
                if (fv[j2] == fv[j])
                    return fs_error_set(err, FS_ERR_VALUE, "facet %d lists vertex %d twice", f, fv[j]);
            fa->verts[j] = fv[j];
        }
        fv += k;
        double nrm[3] = { 0, 0, 0 }, c[3] = { 0, 0, 0 };
        for (int j = 0; j < k; j++)
            for (int q = 0; q < 3; q++) c[q] += tmp.verts[fa->verts[j]][q] / k;
        if (m == 3) { /* Newell's normal: robust for any planar polygon */
            for (int j = 0; j < k; j++) {
                const double *a = tmp.verts[fa->verts[j]], *b = tmp.verts[fa->verts[(j + 1) % k]];
                nrm[0] += (a[1] - b[1]) * (a[2] + b[2]);
                nrm[1] += (a[2] - b[2]) * (a[0] + b[0]);
                nrm[2] += (a[0] - b[0]) * (a[1] + b[1]);
            }
        } else {
            const double *a = tmp.verts[fa->verts[0]], *b = tmp.verts[fa->verts[1]];
            nrm[0] = b[1] - a[1];
            nrm[1] = -(b[0] - a[0]);
        }
        double len = fs_v3_len(nrm);
        if (len < 1e-12 * ext * ext)
            return fs_error_set(err, FS_ERR_GEOMETRY, "facet %d is degenerate (zero area)", f);
        for (int q = 0; q < 3; q++) nrm[q] /= len;
        double toc[3];
        fs_v3_sub(tmp.centroid, c, toc);
        if (fs_v3_dot(nrm, toc) > 0)
            for (int q = 0; q < 3; q++) nrm[q] = -nrm[q];
        fs_v3_copy(fa->normal, nrm);
        fa->offset = fs_v3_dot(nrm, c);
        for (int j = 0; j < k; j++) {
            double dev = fs_v3_dot(nrm, tmp.verts[fa->verts[j]]) - fa->offset;
            if (fabs(dev) > tol)
                return fs_error_set(err, FS_ERR_GEOMETRY, "facet %d is not planar: vertex %d is %.3g off its plane", f, fa->verts[j], dev);
        }
        for (int i = 0; i < nverts; i++) {
            double dev = fs_v3_dot(nrm, tmp.verts[i]) - fa->offset;
            if (dev > tol)
                return fs_error_set(err, FS_ERR_GEOMETRY,
                                    "polytope is not convex: vertex %d lies %.3g outside the plane of facet %d", i, dev, f);
        }
        fa->material = material;
    }
    tmp.nfacets = nfacets;
    fs_polytope *p;
    fs_status s = world__new_polytope(w, name, material, &p, err);
    if (s) return s;
    char nm[64];
    memcpy(nm, p->name, sizeof nm);
    *p = tmp;
    memcpy(p->name, nm, sizeof nm);
    p->sky = -1;
    if (out_index) *out_index = w->npolytopes;
    world__name_insert(w, w->npolytopes);
    w->npolytopes++;
    return FS_OK;
}

fs_status fs_world_set_pose(fs_world *w, int poly, int n, const double *origin, const double *tangents,
                            const double *normals, fs_error *err)
{
    int m = w->m;
    if (poly < 0 || poly >= w->npolytopes) return fs_error_set(err, FS_ERR_VALUE, "polytope index %d out of range", poly);
    if (n <= m || n > FS_NMAX)
        return fs_error_set(err, n > FS_NMAX ? FS_ERR_LIMIT : FS_ERR_VALUE,
                            "embedding dimension must be in [%d, FS_NMAX = %d], found %d", m + 1, FS_NMAX, n);
    if (w->n && w->n != n)
        return fs_error_set(err, FS_ERR_VALUE, "pose dimension %d differs from the world's embedding dimension %d", n, w->n);
    fs_pose pose;
    memset(&pose, 0, sizeof pose);
    for (int i = 0; i < n; i++) {
        if (!isfinite(origin[i])) return fs_error_set(err, FS_ERR_VALUE, "pose origin component %d is not finite", i);
        pose.origin.v[i] = origin[i];
    }
    fs_vec cols[FS_NMAX];
    for (int j = 0; j < m; j++) {
        cols[j] = fs_vzero();
        for (int i = 0; i < n; i++) {
            if (!isfinite(tangents[j * n + i])) return fs_error_set(err, FS_ERR_VALUE, "pose tangent %d is not finite", j);
            cols[j].v[i] = tangents[j * n + i];
        }
    }
    for (int a = 0; a < m; a++)
        for (int b = 0; b <= a; b++) {
            double d = fs_vdot(n, cols[a], cols[b]) - (a == b ? 1.0 : 0.0);
            if (fabs(d) > 1e-6)
                return fs_error_set(err, FS_ERR_GEOMETRY,
                                    "pose tangents are not orthonormal: tangent %d . tangent %d = %.9g, expected %d", a, b, d + (a == b), a == b);
        }
    int k = m;
    if (normals) {
        for (int j = 0; j < n - m; j++) {
            cols[k] = fs_vzero();
            for (int i = 0; i < n; i++) cols[k].v[i] = normals[j * n + i];
            k++;
        }
        for (int a = 0; a < n; a++)
            for (int b = 0; b <= a; b++) {
                double d = fs_vdot(n, cols[a], cols[b]) - (a == b ? 1.0 : 0.0);
                if (fabs(d) > 1e-6)
                    return fs_error_set(err, FS_ERR_GEOMETRY, "pose frame (tangents + normals) is not orthonormal at columns %d, %d", a, b);
            }
    } else {
        /* Complete the frame with the standard basis vectors that Gram-Schmidt keeps. */
        for (int e = 0; e < n && k < n; e++) {
            fs_vec cand[FS_NMAX + 1];
            for (int j = 0; j < k; j++) cand[j] = cols[j];
            cand[k] = fs_vbasis(n, e);
            int r = fs_gram_schmidt(n, k + 1, cand, 1e-6);
            if (r == k + 1) {
                cols[k] = cand[k];
                k++;
            }
        }
    }
    for (int j = 0; j < n; j++) fs_mset_col(n, &pose.frame, j, cols[j]);
    if (fs_mdet(n, &pose.frame) < 0) {
        if (normals)
            return fs_error_set(err, FS_ERR_GEOMETRY, "pose frame has determinant -1; flip one normal");
        fs_mset_col(n, &pose.frame, n - 1, fs_vscale(n, cols[n - 1], -1.0));
    }
    pose.valid = true;
    w->polytopes[poly].pose = pose;
    w->n = n;
    return FS_OK;
}

/* ---------------------------------------------------------------- doors */

/* Is local point x inside the convex polygon `pts` (k >= 3) lying in the plane with normal nrm? */
static bool world__in_polygon(int k, const double (*pts)[3], const double nrm[3], const double x[3], double tol)
{
    int pos = 0, neg = 0;
    for (int i = 0; i < k; i++) {
        double e[3], r[3], c[3];
        fs_v3_sub(pts[(i + 1) % k], pts[i], e);
        fs_v3_sub(x, pts[i], r);
        fs_v3_cross(e, r, c);
        double el = fs_v3_len(e);
        double s = fs_v3_dot(c, nrm) / (el > 0 ? el : 1.0); /* signed distance from the edge line */
        if (s > tol) pos++;
        else if (s < -tol) neg++;
    }
    return !(pos && neg);
}

static bool world__on_segment(const double a[3], const double b[3], const double x[3], double tol)
{
    double e[3], r[3];
    fs_v3_sub(b, a, e);
    fs_v3_sub(x, a, r);
    double el2 = fs_v3_dot(e, e);
    double t = fs_v3_dot(r, e) / el2;
    double el = sqrt(el2);
    if (t < -tol / el || t > 1 + tol / el) return false;
    double perp[3] = { r[0] - t * e[0], r[1] - t * e[1], r[2] - t * e[2] };
    return fs_v3_len(perp) <= tol;
}

static bool world__same_point(const double a[3], const double b[3], double tol)
{
    double d[3];
    fs_v3_sub(a, b, d);
    return fs_v3_len(d) <= tol;
}

/* Validate one patch against its facet; fills pts (whole facet when given NULL). */
static fs_status world__patch(const fs_world *w, const fs_polytope *p, int f, int np, const double (*pin)[3],
                              const char *side, int *out_n, double (*pts)[3], fs_error *err)
{
    int m = w->m;
    const fs_facet *fa = &p->facets[f];
    double tol = 1e-6 * polytope__extent(p);
    if (!pin) {
        *out_n = fa->nverts;
        for (int j = 0; j < fa->nverts; j++) fs_v3_copy(pts[j], p->verts[fa->verts[j]]);
        return FS_OK;
    }
    if (np > FS_MAX_PATCH_VERTS)
        return fs_error_set(err, FS_ERR_LIMIT, "door side %s: patch has %d vertices, more than FS_MAX_PATCH_VERTS = %d", side, np, FS_MAX_PATCH_VERTS);
    if ((m == 3 && np < 3) || (m == 2 && np != 2))
        return fs_error_set(err, FS_ERR_VALUE, "door side %s: patch needs %s vertices, found %d", side, m == 3 ? "at least 3" : "exactly 2", np);
    for (int j = 0; j < np; j++) {
        if (!fs_v3_finite(pin[j])) return fs_error_set(err, FS_ERR_VALUE, "door side %s: patch vertex %d is not finite", side, j);
        fs_v3_copy(pts[j], pin[j]);
        if (m == 2) pts[j][2] = 0;
        double dev = fs_v3_dot(fa->normal, pts[j]) - fa->offset;
        if (fabs(dev) > tol)
            return fs_error_set(err, FS_ERR_GEOMETRY, "door side %s: patch vertex %d is %.6g off the plane of facet %d of \"%s\"",
                                side, j, dev, f, p->name);
        bool inside;
        if (m == 3) {
            double fpts[FS_MAX_FACET_VERTS][3];
            for (int q = 0; q < fa->nverts; q++) fs_v3_copy(fpts[q], p->verts[fa->verts[q]]);
            inside = world__in_polygon(fa->nverts, (const double(*)[3])fpts, fa->normal, pts[j], tol);
        } else {
            inside = world__on_segment(p->verts[fa->verts[0]], p->verts[fa->verts[1]], pts[j], tol);
        }
        if (!inside)
            return fs_error_set(err, FS_ERR_GEOMETRY, "door side %s: patch vertex %d (%g, %g, %g) lies outside facet %d of \"%s\"",
                                side, j, pts[j][0], pts[j][1], pts[j][2], f, p->name);
    }
    if (m == 3) {
        /* Convex and non-degenerate: every turn has the same sign in the facet plane. */
        int pos = 0, neg = 0;
        double area = 0;
        for (int j = 0; j < np; j++) {
            double e1[3], e2[3], c[3];
            fs_v3_sub(pts[(j + 1) % np], pts[j], e1);
            fs_v3_sub(pts[(j + 2) % np], pts[(j + 1) % np], e2);
            fs_v3_cross(e1, e2, c);
            double s = fs_v3_dot(c, fa->normal);
            if (s > tol * tol) pos++;
            else if (s < -tol * tol) neg++;
            double r1[3], r2[3], c2[3];
            fs_v3_sub(pts[j], pts[0], r1);
            fs_v3_sub(pts[(j + 1) % np], pts[0], r2);
            fs_v3_cross(r1, r2, c2);
            area += 0.5 * fs_v3_dot(c2, fa->normal);
        }
        if (pos && neg) return fs_error_set(err, FS_ERR_GEOMETRY, "door side %s: patch is not convex (or its vertices are out of order)", side);
        if (fabs(area) < tol * tol) return fs_error_set(err, FS_ERR_GEOMETRY, "door side %s: patch has zero area", side);
    } else if (world__same_point(pts[0], pts[1], tol)) {
        return fs_error_set(err, FS_ERR_GEOMETRY, "door side %s: patch has zero length", side);
    }
    *out_n = np;
    return FS_OK;
}

static void door__set_xform(fs_door *d, int m, const fs_mat *q, fs_vec t)
{
    memset(d->xform, 0, sizeof d->xform);
    for (int r = 0; r < 3; r++) {
        for (int c = 0; c < 3; c++) d->xform[r][c] = (r < m && c < m) ? q->m[r][c] : (r == c ? 1.0 : 0.0);
        d->xform[r][3] = r < m ? t.v[r] : 0.0;
    }
    d->xform[3][3] = 1.0;
}

fs_status fs_world_add_door(fs_world *w, int a, int fa, int npa, const double (*pa)[3],
                            int b, int fb, int npb, const double (*pb)[3], const int *map,
                            int *out_index, fs_error *err)
{
    int m = w->m;
    if (a < 0 || a >= w->npolytopes) return fs_error_set(err, FS_ERR_REFERENCE, "door side a: polytope index %d out of range", a);
    if (b < 0 || b >= w->npolytopes) return fs_error_set(err, FS_ERR_REFERENCE, "door side b: polytope index %d out of range", b);
    const fs_polytope *A = &w->polytopes[a], *B = &w->polytopes[b];
    if (fa < 0 || fa >= A->nfacets)
        return fs_error_set(err, FS_ERR_VALUE, "door side a: facet index %d out of range: \"%s\" has facets 0..%d", fa, A->name, A->nfacets - 1);
    if (fb < 0 || fb >= B->nfacets)
        return fs_error_set(err, FS_ERR_VALUE, "door side b: facet index %d out of range: \"%s\" has facets 0..%d", fb, B->name, B->nfacets - 1);
    double PA[FS_MAX_PATCH_VERTS][3], PB[FS_MAX_PATCH_VERTS][3];
    int na, nb;
    fs_status s = world__patch(w, A, fa, npa, pa, "a", &na, PA, err);
    if (s) return s;
    s = world__patch(w, B, fb, npb, pb, "b", &nb, PB, err);
    if (s) return s;
    if (na != nb)
        return fs_error_set(err, FS_ERR_GEOMETRY, "door patches have different vertex counts: a has %d, b has %d", na, nb);
    int mp[FS_MAX_PATCH_VERTS];
    bool used[FS_MAX_PATCH_VERTS] = { false };
    for (int i = 0; i < na; i++) {
        mp[i] = map ? map[i] : i;
        if (mp[i] < 0 || mp[i] >= nb)
            return fs_error_set(err, FS_ERR_VALUE, "vertex correspondence is not a bijection: map[%d] = %d is outside [0, %d)", i, mp[i], nb);
        if (used[mp[i]])
            return fs_error_set(err, FS_ERR_VALUE, "vertex correspondence is not a bijection: b-vertex %d is the image of two a-vertices", mp[i]);
        used[mp[i]] = true;
    }
    /* The isometry sends each a-vertex to its b-vertex and the point one unit outside A (across its
     * facet) to the point one unit inside B: A's outward normal becomes B's inward normal. */
    fs_vec src[FS_MAX_PATCH_VERTS + 1], dst[FS_MAX_PATCH_VERTS + 1];
    double ca[3] = { 0, 0, 0 }, cb[3] = { 0, 0, 0 };
    for (int i = 0; i < na; i++) {
        src[i] = fs_vmake(m, PA[i]);
        dst[i] = fs_vmake(m, PB[mp[i]]);
        for (int k = 0; k < 3; k++) {
            ca[k] += PA[i][k] / na;
            cb[k] += PB[i][k] / nb;
        }
    }
    double outa[3], inb[3];
    for (int k = 0; k < 3; k++) {
        outa[k] = ca[k] + A->facets[fa].normal[k];
        inb[k] = cb[k] - B->facets[fb].normal[k];
    }
    src[na] = fs_vmake(m, outa);
    dst[na] = fs_vmake(m, inb);
    fs_mat q;
    fs_vec t;
    double resid = fs_procrustes(m, na + 1, src, dst, true, &q, &t);
    double scale = fmax(polytope__extent(A), polytope__extent(B));
    if (!(resid <= 1e-6 * scale))
        return fs_error_set(err, FS_ERR_GEOMETRY,
                            "door patches are not congruent under the vertex correspondence: after the best isometry corresponding vertices are %.6g apart (tolerance %.3g)",
                            resid, 1e-6 * scale);
    if (w->ndoors + 2 > 2 * FS_MAX_POLYTOPES * FS_MAX_FACETS)
        return fs_error_set(err, FS_ERR_LIMIT, "too many doors");
    if (!world__reserve((void **)&w->doors, &w->cap_doors, w->ndoors + 2, sizeof *w->doors))
        return fs_error_set(err, FS_ERR_NOMEM, "out of memory growing doors");
    fs_door *d0 = &w->doors[w->ndoors], *d1 = &w->doors[w->ndoors + 1];
    memset(d0, 0, sizeof *d0);
    memset(d1, 0, sizeof *d1);
    d0->from = a;
    d0->facet = fa;
    d0->to = b;
    d0->to_facet = fb;
    d0->twin = w->ndoors + 1;
    d1->from = b;
    d1->facet = fb;
    d1->to = a;
    d1->to_facet = fa;
    d1->twin = w->ndoors;
    d0->npatch = d1->npatch = na;
    for (int i = 0; i < na; i++) {
        fs_v3_copy(d0->patch[i], PA[i]);
        fs_v3_copy(d1->patch[i], PB[i]);
    }
    d0->residual = d1->residual = resid;
    door__set_xform(d0, m, &q, t);
    fs_mat qt = fs_mtranspose(m, m, &q);
    fs_vec ti = fs_vscale(m, fs_mvmul(m, m, &qt, t), -1.0);
    door__set_xform(d1, m, &qt, ti);
    if (out_index) *out_index = w->ndoors;
    w->ndoors += 2;
    return FS_OK;
}

fs_status fs_world_set_door_cut(fs_world *w, int door, fs_error *err)
{
    if (w->finalized) return fs_error_set(err, FS_ERR_INTERNAL, "fs_world_set_door_cut after fs_world_finalize");
    if (door < 0 || door >= w->ndoors) return fs_error_set(err, FS_ERR_REFERENCE, "cut door: door index %d out of range", door);
    fs_door *d = &w->doors[door];
    if (d->from == d->to)
        return fs_error_set(err, FS_ERR_GEOMETRY, "door of \"%s\" facet %d: a cut face joins two pieces, not a polytope to itself",
                            w->polytopes[d->from].name, d->facet);
    d->cut = w->doors[d->twin].cut = true;
    return FS_OK;
}

static int world__room_root(int *parent, int p)
{
    while (parent[p] != p) {
        parent[p] = parent[parent[p]];
        p = parent[p];
    }
    return p;
}

/* Cut faces (fs_door.cut): every one glued by the identity, the pieces joined by them grouped into
 * rooms (fs_polytope.room: the smallest index of its class), and the designed doors into groups of
 * the parts of one designed door (fs_door.group). Quadratic in the doors, but only for worlds with
 * cut doors (the output of foldspace concat: tens to hundreds of doors). */
static fs_status world__cut_rooms(fs_world *w, fs_error *err)
{
    w->has_cut_doors = false;
    for (int i = 0; i < w->ndoors; i++) w->has_cut_doors |= w->doors[i].cut;
    for (int p = 0; p < w->npolytopes; p++) w->polytopes[p].room = p;
    for (int i = 0; i < w->ndoors; i++) w->doors[i].group = w->doors[i].cut ? -1 : i;
    if (!w->has_cut_doors) return FS_OK;
    int *parent = malloc(sizeof *parent * (size_t)w->npolytopes);
    if (!parent) return fs_error_set(err, FS_ERR_NOMEM, "out of memory grouping cut pieces");
    for (int p = 0; p < w->npolytopes; p++) parent[p] = p;
    for (int i = 0; i < w->ndoors; i++) {
        const fs_door *d = &w->doors[i];
        if (!d->cut) continue;
        double scale = fmax(polytope__extent(&w->polytopes[d->from]), polytope__extent(&w->polytopes[d->to]));
        double dev = 0;
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 4; c++) dev = fmax(dev, fabs(d->xform[r][c] - (r == c ? 1.0 : 0.0)) * (c == 3 ? 1.0 : scale));
        if (!(dev <= 1e-9 * scale) || !w->doors[d->twin].cut) {
            free(parent);
            return fs_error_set(err, FS_ERR_GEOMETRY,
                                "the cut door between \"%s\" facet %d and \"%s\" facet %d does not glue by the identity "
                                "(off by %.3g): cut faces join pieces of one room in the room's own coordinates",
                                w->polytopes[d->from].name, d->facet, w->polytopes[d->to].name, d->to_facet, dev);
        }
        int a = world__room_root(parent, d->from), b = world__room_root(parent, d->to);
        if (a != b) parent[a > b ? a : b] = a < b ? a : b;
    }
    for (int p = 0; p < w->npolytopes; p++) w->polytopes[p].room = world__room_root(parent, p);
    free(parent);
    for (int i = 0; i < w->ndoors; i++) {
        fs_door *d = &w->doors[i];
        if (d->cut) continue;
        double scale = polytope__extent(&w->polytopes[d->from]);
        for (int j = 0; j < i; j++) {
            const fs_door *e = &w->doors[j];
            if (e->cut || e->group != j || w->polytopes[e->from].room != w->polytopes[d->from].room ||
                w->polytopes[e->to].room != w->polytopes[d->to].room)
                continue;
            bool same = true;
            for (int r = 0; r < 3 && same; r++)
                for (int c = 0; c < 4 && same; c++) same = fabs(d->xform[r][c] - e->xform[r][c]) * (c == 3 ? 1.0 : scale) <= 1e-9 * scale;
            if (same) {
                d->group = j;
                break;
            }
        }
    }
    return FS_OK;
}

/* ---------------------------------------------------------------- objects and lights */

static fs_status world__check_obj(const fs_world *w, int poly, int material, fs_error *err)
{
    if (poly < 0 || poly >= w->npolytopes) return fs_error_set(err, FS_ERR_REFERENCE, "object polytope index %d out of range", poly);
    if (material < 0 || material >= w->nmaterials) return fs_error_set(err, FS_ERR_REFERENCE, "object material index %d out of range", material);
    if (w->nobjects >= FS_MAX_OBJECTS) return fs_error_set(err, FS_ERR_LIMIT, "more than FS_MAX_OBJECTS = %d objects", FS_MAX_OBJECTS);
    return FS_OK;
}

static fs_object *world__push_obj(fs_world *w, fs_object_kind kind, int poly, int material, const char *name)
{
    if (!world__reserve((void **)&w->objects, &w->cap_objects, w->nobjects + 1, sizeof *w->objects)) return NULL;
    fs_object *o = &w->objects[w->nobjects++];
    memset(o, 0, sizeof *o);
    o->kind = kind;
    o->polytope = poly;
    o->material = material;
    world__copy_name(o->name, sizeof o->name, name);
    return o;
}

fs_status fs_world_add_box_object(fs_world *w, int poly, const double bmin[3], const double bmax[3],
                                  int material, const char *name, fs_error *err)
{
    fs_status s = world__check_obj(w, poly, material, err);
    if (s) return s;
    if (w->materials[material].texture > 0)
        return fs_error_set(err, FS_ERR_VALUE, "box object \"%s\": the textured material \"%s\" is only for mesh objects "
                                               "with texture coordinates and for walls",
                            name ? name : "", w->materials[material].name);
    for (int k = 0; k < w->m; k++) {
        if (!isfinite(bmin[k]) || !isfinite(bmax[k])) return fs_error_set(err, FS_ERR_VALUE, "box object bounds are not finite");
        if (!(bmax[k] > bmin[k]))
            return fs_error_set(err, FS_ERR_VALUE, "box object has zero or negative size along axis %d: min %g, max %g", k, bmin[k], bmax[k]);
    }
    fs_object *o = world__push_obj(w, FS_OBJ_BOX, poly, material, name);
    if (!o) return fs_error_set(err, FS_ERR_NOMEM, "out of memory growing objects");
    fs_v3_copy(o->bmin, bmin);
    fs_v3_copy(o->bmax, bmax);
    if (w->m == 2) {
        o->bmin[2] = -0.5;
        o->bmax[2] = 0.5;
    } /* 2-manifold rays stay at z = 0 */
    for (int k = 0; k < 3; k++) o->center[k] = 0.5 * (o->bmin[k] + o->bmax[k]);
    return FS_OK;
}

fs_status fs_world_add_sphere(fs_world *w, int poly, const double center[3], double radius,
                              int material, const char *name, fs_error *err)
{
    fs_status s = world__check_obj(w, poly, material, err);
    if (s) return s;
    if (w->materials[material].texture > 0)
        return fs_error_set(err, FS_ERR_VALUE, "sphere \"%s\": the textured material \"%s\" is only for mesh objects "
                                               "with texture coordinates and for walls",
                            name ? name : "", w->materials[material].name);
    if (!fs_v3_finite(center)) return fs_error_set(err, FS_ERR_VALUE, "sphere centre is not finite");
    if (!isfinite(radius) || radius <= 0) return fs_error_set(err, FS_ERR_VALUE, "sphere radius must be positive, found %g", radius);
    fs_object *o = world__push_obj(w, FS_OBJ_SPHERE, poly, material, name);
    if (!o) return fs_error_set(err, FS_ERR_NOMEM, "out of memory growing objects");
    fs_v3_copy(o->center, center);
    if (w->m == 2) o->center[2] = 0;
    o->radius = radius;
    for (int k = 0; k < 3; k++) {
        o->bmin[k] = o->center[k] - radius;
        o->bmax[k] = o->center[k] + radius;
    }
    return FS_OK;
}

fs_status fs_world_add_mesh(fs_world *w, int poly, int nverts, const double (*verts)[3], int ntris,
                            const int (*tris)[3], int material, const char *name, fs_error *err)
{
    return fs_world_add_mesh_uv(w, poly, nverts, verts, NULL, ntris, tris, material, name, err);
}

fs_status fs_world_add_mesh_uv(fs_world *w, int poly, int nverts, const double (*verts)[3], const double (*uvs)[2],
                               int ntris, const int (*tris)[3], int material, const char *name, fs_error *err)
{
    if (w->m != 3) return fs_error_set(err, FS_ERR_VALUE, "meshes are only allowed in 3-manifolds");
    fs_status s = world__check_obj(w, poly, material, err);
    if (s) return s;
    if (!uvs && w->materials[material].texture > 0)
        return fs_error_set(err, FS_ERR_VALUE, "mesh \"%s\" has the textured material \"%s\" but no texture coordinates",
                            name ? name : "", w->materials[material].name);
    for (int i = 0; uvs && i < nverts; i++)
        if (!isfinite(uvs[i][0]) || !isfinite(uvs[i][1]))
            return fs_error_set(err, FS_ERR_VALUE, "mesh texture coordinate %d is not finite", i);
    if (ntris <= 0) return fs_error_set(err, FS_ERR_VALUE, "mesh has no triangles");
    if ((long long)w->ntris + ntris > FS_MAX_TRIANGLES)
        return fs_error_set(err, FS_ERR_LIMIT, "more than FS_MAX_TRIANGLES = %d triangles in the level (%d so far + %d)",
                            FS_MAX_TRIANGLES, w->ntris, ntris);
    for (int i = 0; i < nverts; i++)
        if (!fs_v3_finite(verts[i])) return fs_error_set(err, FS_ERR_VALUE, "mesh vertex %d is not finite", i);
    if (!world__reserve_as((void **)&w->tris, &w->cap_tris, w->ntris + ntris, sizeof *w->tris, true))
        return fs_error_set(err, FS_ERR_NOMEM, "out of memory growing triangles");
    double bmin[3] = { INFINITY, INFINITY, INFINITY }, bmax[3] = { -INFINITY, -INFINITY, -INFINITY };
    for (int t = 0; t < ntris; t++) {
        for (int j = 0; j < 3; j++) {
            int vi = tris[t][j];
            if (vi < 0 || vi >= nverts)
                return fs_error_set(err, FS_ERR_VALUE, "mesh triangle %d vertex %d: index %d out of range [0, %d)", t, j, vi, nverts);
            fs_v3_copy(w->tris[w->ntris + t].v[j], verts[vi]);
            w->tris[w->ntris + t].uv[j][0] = uvs ? uvs[vi][0] : 0.0;
            w->tris[w->ntris + t].uv[j][1] = uvs ? uvs[vi][1] : 0.0;
            for (int k = 0; k < 3; k++) {
                bmin[k] = fmin(bmin[k], verts[vi][k]);
                bmax[k] = fmax(bmax[k], verts[vi][k]);
            }
        }
        double e1[3], e2[3], c[3];
        fs_v3_sub(verts[tris[t][1]], verts[tris[t][0]], e1);
        fs_v3_sub(verts[tris[t][2]], verts[tris[t][0]], e2);
        fs_v3_cross(e1, e2, c);
        if (fs_v3_len(c) == 0) return fs_error_set(err, FS_ERR_GEOMETRY, "mesh triangle %d is degenerate (zero area)", t);
    }
    fs_object *o = world__push_obj(w, FS_OBJ_MESH, poly, material, name);
    if (!o) return fs_error_set(err, FS_ERR_NOMEM, "out of memory growing objects");
    o->first_tri = w->ntris;
    o->tri_count = ntris;
    o->has_uv = uvs != NULL;
    w->ntris += ntris;
    fs_v3_copy(o->bmin, bmin);
    fs_v3_copy(o->bmax, bmax);
    for (int k = 0; k < 3; k++) o->center[k] = 0.5 * (bmin[k] + bmax[k]);
    return FS_OK;
}

fs_status fs_world_set_mesh_file(fs_world *w, int object, const char *path, const double translate[3], double scale,
                                 double rotate_z, fs_error *err)
{
    if (object < 0 || object >= w->nobjects || w->objects[object].kind != FS_OBJ_MESH)
        return fs_error_set(err, FS_ERR_REFERENCE, "object %d is not a mesh of the world", object);
    if (!path || !path[0] || !fs_v3_finite(translate) || !(scale > 0) || !isfinite(scale) || !isfinite(rotate_z))
        return fs_error_set(err, FS_ERR_VALUE, "mesh file record: empty path or non-finite placement");
    char *copy = malloc(strlen(path) + 1);
    if (copy) strcpy(copy, path);
    if (!copy || !world__reserve((void **)&w->mesh_files, &w->cap_mesh_files, w->nmesh_files + 1, sizeof *w->mesh_files)) {
        free(copy);
        return fs_error_set(err, FS_ERR_NOMEM, "out of memory recording a mesh file");
    }
    fs_mesh_file *f = &w->mesh_files[w->nmesh_files++];
    f->path = copy;
    fs_v3_copy(f->translate, translate);
    f->scale = scale;
    f->rotate_z = rotate_z;
    w->objects[object].mesh_file = w->nmesh_files;
    return FS_OK;
}

fs_status fs_world_copy_object(fs_world *dst, int poly, const fs_world *src, int object, fs_error *err)
{
    if (object < 0 || object >= src->nobjects) return fs_error_set(err, FS_ERR_REFERENCE, "object %d out of range", object);
    const fs_object *ob = &src->objects[object];
    if (ob->kind == FS_OBJ_BOX) return fs_world_add_box_object(dst, poly, ob->bmin, ob->bmax, ob->material, ob->name, err);
    if (ob->kind == FS_OBJ_SPHERE) return fs_world_add_sphere(dst, poly, ob->center, ob->radius, ob->material, ob->name, err);
    /* a mesh: its triangles were checked when src got them; what depends on dst is checked again */
    if (dst->m != 3) return fs_error_set(err, FS_ERR_VALUE, "meshes are only allowed in 3-manifolds");
    fs_status s = world__check_obj(dst, poly, ob->material, err);
    if (s) return s;
    if (!ob->has_uv && dst->materials[ob->material].texture > 0)
        return fs_error_set(err, FS_ERR_VALUE, "mesh \"%s\" has the textured material \"%s\" but no texture coordinates",
                            ob->name, dst->materials[ob->material].name);
    if (ob->tri_count <= 0 || ob->first_tri < 0 || ob->first_tri + ob->tri_count > src->ntris)
        return fs_error_set(err, FS_ERR_VALUE, "mesh \"%s\" has no triangles", ob->name);
    if ((long long)dst->ntris + ob->tri_count > FS_MAX_TRIANGLES)
        return fs_error_set(err, FS_ERR_LIMIT, "more than FS_MAX_TRIANGLES = %d triangles in the level (%d so far + %d)",
                            FS_MAX_TRIANGLES, dst->ntris, ob->tri_count);
    if (!world__reserve_as((void **)&dst->tris, &dst->cap_tris, dst->ntris + ob->tri_count, sizeof *dst->tris, true))
        return fs_error_set(err, FS_ERR_NOMEM, "out of memory growing triangles");
    const fs_mesh_file *mf = ob->mesh_file > 0 && ob->mesh_file <= src->nmesh_files ? &src->mesh_files[ob->mesh_file - 1] : NULL;
    fs_object *o = world__push_obj(dst, FS_OBJ_MESH, poly, ob->material, ob->name);
    if (!o) return fs_error_set(err, FS_ERR_NOMEM, "out of memory growing objects");
    memcpy(dst->tris + dst->ntris, src->tris + ob->first_tri, sizeof *dst->tris * (size_t)ob->tri_count);
    o->first_tri = dst->ntris;
    o->tri_count = ob->tri_count;
    o->has_uv = ob->has_uv;
    dst->ntris += ob->tri_count;
    fs_v3_copy(o->bmin, ob->bmin);
    fs_v3_copy(o->bmax, ob->bmax);
    fs_v3_copy(o->center, ob->center);
    if (mf) return fs_world_set_mesh_file(dst, dst->nobjects - 1, mf->path, mf->translate, mf->scale, mf->rotate_z, err);
    return FS_OK;
}

fs_status fs_world_add_light(fs_world *w, int poly, const double pos[3], const float color[3],
                             float intensity, float falloff, fs_error *err)
{
    if (poly < 0 || poly >= w->npolytopes) return fs_error_set(err, FS_ERR_REFERENCE, "light polytope index %d out of range", poly);
    if (w->nlights >= FS_MAX_LIGHTS) return fs_error_set(err, FS_ERR_LIMIT, "more than FS_MAX_LIGHTS = %d lights", FS_MAX_LIGHTS);
    if (!fs_v3_finite(pos)) return fs_error_set(err, FS_ERR_VALUE, "light position is not finite");
    if (!isfinite(intensity) || intensity < 0) return fs_error_set(err, FS_ERR_VALUE, "light intensity must be >= 0, found %g", intensity);
    if (!isfinite(falloff) || falloff < 0) return fs_error_set(err, FS_ERR_VALUE, "light falloff must be >= 0, found %g", falloff);
    for (int k = 0; k < 3; k++)
        if (!isfinite(color[k]) || color[k] < 0) return fs_error_set(err, FS_ERR_VALUE, "light colour must be finite and >= 0");
    WORLD_PUSH(w, lights, nlights, cap_lights, err);
    fs_light *l = &w->lights[w->nlights++];
    memset(l, 0, sizeof *l);
    l->polytope = poly;
    fs_v3_copy(l->pos, pos);
    if (w->m == 2) l->pos[2] = 0;
    memcpy(l->color, color, sizeof l->color);
    l->intensity = intensity;
    l->falloff = falloff;
    return FS_OK;
}

/* ---------------------------------------------------------------- finalize */

/* Stable bucket sort by polytope (qsort is not stable, and the order within a room is the id) of
 * n elements of elem bytes whose int polytope is at poly_off; sets each polytope's first and count
 * (int fields of fs_polytope at first_off, count_off). Objects and lights alike. False: no memory. */
static bool world__sort_by_polytope(fs_world *w, void *arr, int n, size_t elem, size_t poly_off, size_t first_off,
                                    size_t count_off)
{
    if (n == 0) return true;
    /* a stable counting sort (a scan of every element per polytope was quadratic in the world's size) */
    char *tmp = malloc(elem * (size_t)n), *a = arr;
    int *first = calloc((size_t)w->npolytopes + 2, sizeof *first);
    if (!tmp || !first) {
        free(tmp);
        free(first);
        return false;
    }
    for (int i = 0; i < n; i++) {
        int pi;
        memcpy(&pi, a + (size_t)i * elem + poly_off, sizeof pi);
        first[(pi >= 0 && pi < w->npolytopes ? pi : w->npolytopes) + 1]++; /* out of range: kept at the end */
    }
    for (int p = 0; p <= w->npolytopes; p++) first[p + 1] += first[p];
    for (int p = 0; p < w->npolytopes; p++) {
        char *P = (char *)&w->polytopes[p];
        int f = first[p], count = first[p + 1] - first[p];
        memcpy(P + first_off, &f, sizeof f);
        memcpy(P + count_off, &count, sizeof count);
    }
    for (int i = 0; i < n; i++) {
        int pi;
        memcpy(&pi, a + (size_t)i * elem + poly_off, sizeof pi);
        int k = first[pi >= 0 && pi < w->npolytopes ? pi : w->npolytopes]++;
        memcpy(tmp + (size_t)k * elem, a + (size_t)i * elem, elem);
    }
    memcpy(arr, tmp, elem * (size_t)n);
    free(tmp);
    free(first);
    return true;
}

fs_status fs_world_finalize(fs_world *w, fs_error *err)
{
    if (w->finalized) return fs_error_set(err, FS_ERR_INTERNAL, "world finalized twice");
    if (w->npolytopes == 0) return fs_error_set(err, FS_ERR_VALUE, "the world has no polytopes");
    if (!world__sort_by_polytope(w, w->objects, w->nobjects, sizeof *w->objects, offsetof(fs_object, polytope),
                                 offsetof(fs_polytope, first_object), offsetof(fs_polytope, object_count)))
        return fs_error_set(err, FS_ERR_NOMEM, "out of memory sorting objects");
    for (int p = 0; p < w->npolytopes; p++)
        if (w->polytopes[p].object_count > (int)FS_ID_FACET_BASE)
            return fs_error_set(err, FS_ERR_LIMIT, "polytope \"%s\" has %d objects, more than %d", w->polytopes[p].name,
                                w->polytopes[p].object_count, (int)FS_ID_FACET_BASE);
    if (!world__sort_by_polytope(w, w->lights, w->nlights, sizeof *w->lights, offsetof(fs_light, polytope),
                                 offsetof(fs_polytope, first_light), offsetof(fs_polytope, light_count)))
        return fs_error_set(err, FS_ERR_NOMEM, "out of memory sorting lights");
    /* doors: sort by (from, facet), remapping twins */
    if (w->ndoors) {
        fs_door *tmp = malloc(sizeof *tmp * (size_t)w->ndoors);
        int *newidx = malloc(sizeof *newidx * (size_t)w->ndoors);
        if (!tmp || !newidx) {
            free(tmp);
            free(newidx);
            return fs_error_set(err, FS_ERR_NOMEM, "out of memory sorting doors");
        }
        /* A stable counting sort by (from, facet): the doors of a facet keep their order. (It was a
         * scan of every door per facet, quadratic: 40 s of finalize for a 10,000-room grid.) */
        int nkeys = 0;
        for (int p = 0; p < w->npolytopes; p++) nkeys += w->polytopes[p].nfacets;
        int *key_first = calloc((size_t)nkeys + 1, sizeof *key_first), *poly_key = malloc(sizeof *poly_key * ((size_t)w->npolytopes + 1));
        if (!key_first || !poly_key) {
            free(tmp);
            free(newidx);
            free(key_first);
            free(poly_key);
            return fs_error_set(err, FS_ERR_NOMEM, "out of memory sorting doors");
        }
        for (int p = 0, at = 0; p < w->npolytopes; p++) {
            poly_key[p] = at;
            at += w->polytopes[p].nfacets;
        }
        for (int i = 0; i < w->ndoors; i++) {
            const fs_door *d = &w->doors[i];
            if (d->from < 0 || d->from >= w->npolytopes || d->facet < 0 || d->facet >= w->polytopes[d->from].nfacets) {
                free(tmp);
                free(newidx);
                free(key_first);
                free(poly_key);
                return fs_error_set(err, FS_ERR_INTERNAL, "door %d: polytope %d facet %d out of range", i, d->from, d->facet);
            }
            key_first[poly_key[d->from] + d->facet + 1]++;
        }
        for (int c = 0; c < nkeys; c++) key_first[c + 1] += key_first[c];
        for (int p = 0; p < w->npolytopes; p++)
            for (int f = 0; f < w->polytopes[p].nfacets; f++) {
                fs_facet *fa = &w->polytopes[p].facets[f];
                fa->first_door = key_first[poly_key[p] + f];
                fa->door_count = key_first[poly_key[p] + f + 1] - fa->first_door;
            }
        for (int i = 0; i < w->ndoors; i++) {
            int k = key_first[poly_key[w->doors[i].from] + w->doors[i].facet]++;
            newidx[i] = k;
            tmp[k] = w->doors[i];
        }
        free(key_first);
        free(poly_key);
        for (int i = 0; i < w->ndoors; i++) tmp[i].twin = newidx[tmp[i].twin];
        memcpy(w->doors, tmp, sizeof *tmp * (size_t)w->ndoors);
        free(tmp);
        free(newidx);
    }
    fs_status cs = world__cut_rooms(w, err);
    if (cs) return cs;
    for (int p = 0; p < w->npolytopes; p++) {
        const fs_polytope *P = &w->polytopes[p];
        double tol = 1e-6 * polytope__extent(P);
        for (int f = 0; f < P->nfacets; f++) {
            const fs_facet *fa = &P->facets[f];
            if (fa->door_count > FS_MAX_DOORS_PER_FACET)
                return fs_error_set(err, FS_ERR_LIMIT, "facet %d of \"%s\" has %d door patches, more than FS_MAX_DOORS_PER_FACET = %d",
                                    f, P->name, fa->door_count, FS_MAX_DOORS_PER_FACET);
            /* Overlapping patches on one facet would make the crossing ambiguous. */
            for (int i = 0; i < fa->door_count; i++)
                for (int j = 0; j < fa->door_count; j++) {
                    if (i == j) continue;
                    const fs_door *di = &w->doors[fa->first_door + i], *dj = &w->doors[fa->first_door + j];
                    double c[3] = { 0, 0, 0 };
                    for (int q = 0; q < di->npatch; q++)
                        for (int k = 0; k < 3; k++) c[k] += di->patch[q][k] / di->npatch;
                    if (fs_world_door_at(w, p, f, c, -tol) == (int)(dj - w->doors))
                        return fs_error_set(err, FS_ERR_GEOMETRY, "facet %d of \"%s\" has overlapping door patches", f, P->name);
                }
        }
        for (int i = 0; i < P->object_count; i++) {
            const fs_object *o = &w->objects[P->first_object + i];
            bool inside = true;
            if (o->kind == FS_OBJ_SPHERE) {
                inside = fs_polytope_sdist(P, o->center) <= -o->radius + tol;
            } else {
                for (int c = 0; c < 8 && inside; c++) {
                    double x[3] = { (c & 1) ? o->bmax[0] : o->bmin[0], (c & 2) ? o->bmax[1] : o->bmin[1],
                                    w->m == 2 ? 0.0 : ((c & 4) ? o->bmax[2] : o->bmin[2]) };
                    if (o->kind == FS_OBJ_MESH) break; /* checked per vertex below */
                    inside = fs_polytope_sdist(P, x) <= tol;
                }
                if (o->kind == FS_OBJ_MESH)
                    for (int t = 0; t < o->tri_count && inside; t++)
                        for (int j = 0; j < 3 && inside; j++) inside = fs_polytope_sdist(P, w->tris[o->first_tri + t].v[j]) <= tol;
            }
            if (!inside)
                return fs_error_set(err, FS_ERR_GEOMETRY, "object %d (\"%s\") of polytope \"%s\" is not inside the polytope", i, o->name, P->name);
        }
        for (int i = 0; i < P->light_count; i++)
            if (fs_polytope_sdist(P, w->lights[P->first_light + i].pos) >= -tol)
                return fs_error_set(err, FS_ERR_GEOMETRY, "light %d of polytope \"%s\" is not strictly inside the polytope", i, P->name);
    }
    int nposed = 0;
    for (int p = 0; p < w->npolytopes; p++) nposed += w->polytopes[p].pose.valid;
    if (nposed && nposed != w->npolytopes) {
        for (int p = 0; p < w->npolytopes; p++)
            if (!w->polytopes[p].pose.valid)
                return fs_error_set(err, FS_ERR_VALUE, "polytope \"%s\" has no pose; poses must be given for all polytopes or none", w->polytopes[p].name);
    }
    w->has_poses = nposed == w->npolytopes;
    if (w->has_poses) {
        double r = fs_world_pose_residual(w), scale = 0;
        for (int p = 0; p < w->npolytopes; p++) scale = fmax(scale, polytope__extent(&w->polytopes[p]));
        /* Computed embeddings leave small gaps (issue: residual link lengths); a gap this large
         * means the poses describe another world. */
        if (!(r <= 1e-3 * scale))
            return fs_error_set(err, FS_ERR_GEOMETRY, "poses disagree with the door gluing: corresponding door vertices are %.6g apart in R^%d", r, w->n);
    }
    fs_camera *c = &w->camera;
    if (c->polytope < 0 || c->polytope >= w->npolytopes) return fs_error_set(err, FS_ERR_VALUE, "the camera has no valid polytope");
    if (fs_polytope_sdist(&w->polytopes[c->polytope], c->pos) > 1e-6 * polytope__extent(&w->polytopes[c->polytope]))
        return fs_error_set(err, FS_ERR_GEOMETRY, "the camera position is outside polytope \"%s\"", w->polytopes[c->polytope].name);
    double vl = fs_v3_len(c->view);
    if (!(vl > 0) || !isfinite(vl)) return fs_error_set(err, FS_ERR_VALUE, "the camera view direction is zero or not finite");
    if (!(c->fov_deg > 0 && c->fov_deg < 179)) return fs_error_set(err, FS_ERR_VALUE, "camera fov must be in (0, 179) degrees, found %g", c->fov_deg);
    if (w->m == 3) {
        double cr[3];
        fs_v3_cross(c->view, c->up, cr);
        if (fs_v3_len(cr) < 1e-9 * vl * fs_v3_len(c->up)) return fs_error_set(err, FS_ERR_VALUE, "the camera up vector is parallel to its view direction");
    }
    fs_camera_orthonormalize(c, w->m);
    if (w->render.max_crossings < 0) return fs_error_set(err, FS_ERR_VALUE, "render.max_crossings must be >= 0");
    if (!(w->render.max_distance > 0)) return fs_error_set(err, FS_ERR_VALUE, "render.max_distance must be > 0");
    w->finalized = true;
    return FS_OK;
}

/* ---------------------------------------------------------------- queries */

double fs_polytope_sdist_facet(const fs_polytope *p, const double x[3], int *facet)
{
    double d = -INFINITY;
    int worst = -1;
    for (int f = 0; f < p->nfacets; f++) {
        double s = fs_v3_dot(p->facets[f].normal, x) - p->facets[f].offset;
        if (s > d) {
            d = s;
            worst = f;
        }
    }
    if (facet) *facet = worst;
    return d;
}

double fs_polytope_sdist(const fs_polytope *p, const double x[3]) { return fs_polytope_sdist_facet(p, x, NULL); }

int fs_polytope_exit(const fs_polytope *p, const double x[3], const double d[3], int skip, double *t)
{
    int best = -1;
    double bt = INFINITY;
    for (int f = 0; f < p->nfacets; f++) {
        if (f == skip) continue;
        double dn = fs_v3_dot(p->facets[f].normal, d);
        if (dn <= 0) continue; /* moving away from (or along) this plane: cannot leave through it */
        double tt = (p->facets[f].offset - fs_v3_dot(p->facets[f].normal, x)) / dn;
        if (tt < bt) {
            bt = tt;
            best = f;
        }
    }
    if (best >= 0 && bt < 0) bt = 0; /* starting slightly outside: leave at once */
    *t = bt;
    return best;
}

int fs_world_door_at(const fs_world *w, int poly, int facet, const double x[3], double tol)
{
    const fs_facet *fa = &w->polytopes[poly].facets[facet];
    for (int i = 0; i < fa->door_count; i++) {
        const fs_door *d = &w->doors[fa->first_door + i];
        bool in = w->m == 3 ? world__in_polygon(d->npatch, (const double(*)[3])d->patch, fa->normal, x, tol)
                            : world__on_segment(d->patch[0], d->patch[1], x, tol);
        if (in) return fa->first_door + i;
    }
    return -1;
}

void fs_door_map_point(const fs_door *d, const double x[3], double out[3])
{
    double r[3];
    for (int i = 0; i < 3; i++) r[i] = d->xform[i][0] * x[0] + d->xform[i][1] * x[1] + d->xform[i][2] * x[2] + d->xform[i][3];
    fs_v3_copy(out, r);
}

void fs_door_map_dir(const fs_door *d, const double v[3], double out[3])
{
    double r[3];
    for (int i = 0; i < 3; i++) r[i] = d->xform[i][0] * v[0] + d->xform[i][1] * v[1] + d->xform[i][2] * v[2];
    fs_v3_copy(out, r);
}

fs_vec fs_pose_point(const fs_world *w, int poly, const double x[3])
{
    const fs_pose *ps = &w->polytopes[poly].pose;
    fs_vec r = ps->origin;
    for (int i = 0; i < w->n; i++)
        for (int j = 0; j < w->m; j++) r.v[i] += ps->frame.m[i][j] * x[j];
    return r;
}

fs_vec fs_pose_dir(const fs_world *w, int poly, const double v[3])
{
    const fs_pose *ps = &w->polytopes[poly].pose;
    fs_vec r = fs_vzero();
    for (int i = 0; i < w->n; i++)
        for (int j = 0; j < w->m; j++) r.v[i] += ps->frame.m[i][j] * v[j];
    return r;
}

void fs_pose_local_dir(const fs_world *w, int poly, fs_vec v, double out[3])
{
    const fs_pose *ps = &w->polytopes[poly].pose;
    for (int j = 0; j < 3; j++) {
        out[j] = 0;
        if (j < w->m)
            for (int i = 0; i < w->n; i++) out[j] += ps->frame.m[i][j] * v.v[i];
    }
}

void fs_pose_local_point(const fs_world *w, int poly, fs_vec p, double out[3])
{
    fs_pose_local_dir(w, poly, fs_vsub(w->n, p, w->polytopes[poly].pose.origin), out);
}

double fs_world_pose_residual(const fs_world *w)
{
    double r = 0;
    for (int i = 0; i < w->ndoors; i++) {
        const fs_door *d = &w->doors[i];
        if (!w->polytopes[d->from].pose.valid || !w->polytopes[d->to].pose.valid) continue;
        for (int j = 0; j < d->npatch; j++) {
            double y[3];
            fs_door_map_point(d, d->patch[j], y);
            r = fmax(r, fs_vdist(w->n, fs_pose_point(w, d->from, d->patch[j]), fs_pose_point(w, d->to, y)));
        }
    }
    return r;
}

void fs_camera_orthonormalize(fs_camera *c, int m)
{
    if (m == 2) {
        c->view[2] = 0;
        c->up[0] = c->up[1] = 0;
        c->up[2] = 1;
    }
    double l = fs_v3_len(c->view);
    if (l > 0)
        for (int k = 0; k < 3; k++) c->view[k] /= l;
    double d = fs_v3_dot(c->up, c->view);
    for (int k = 0; k < 3; k++) c->up[k] -= d * c->view[k];
    l = fs_v3_len(c->up);
    if (l > 0)
        for (int k = 0; k < 3; k++) c->up[k] /= l;
}

void fs_camera_left(const fs_camera *c, double left[3])
{
    fs_v3_cross(c->up, c->view, left);
}

void fs_camera_ray(const fs_camera *c, int m, int width, int height, double px, double py, double dir[3])
{
    double ty = tan(0.5 * c->fov_deg * M_PI / 180.0);
    double u = 2.0 * px / width - 1.0, v = 1.0 - 2.0 * py / height;
    double left[3];
    fs_camera_left(c, left);
    double tx = m == 3 ? ty * width / height : ty;
    if (m == 2) v = 0;
    for (int k = 0; k < 3; k++) dir[k] = c->view[k] - u * tx * left[k] + v * ty * c->up[k];
    double l = fs_v3_len(dir);
    for (int k = 0; k < 3; k++) dir[k] /= l;
}

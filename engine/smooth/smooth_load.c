/* smooth_load.c - "foldspace-smooth/1" scene files (docs/smooth.md), checked key by key with the level
 * loader's JSON getters (engine/level/level_local.h): every error names the file, the JSON path with
 * its line:column, what was expected and what was found. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_smooth.h"
#include "level_local.h"
#include "fs_io.h"
#include "fs_level.h"

#define SMOOTH_MAX_PRIMS 100000
#define SMOOTH_MAX_LIGHTS 64
#define SMOOTH_MAX_MATERIALS 256

static const level__range k_coord = LEVEL__COORD;

/* An n-D point on the manifold (within FS_SMOOTH_ON_TOL), projected exactly. */
static fs_status on_manifold(level__ctx *c, const fs_smooth_manifold *M, const json_t *obj, const char *key,
                             const char *what, fs_vec *out)
{
    double v[FS_NMAX];
    bool present;
    fs_status st = level__key_vec(c, obj, key, what, true, M->n, k_coord, v, &present);
    if (st) return st;
    fs_vec x = fs_vmake(M->n, v);
    double off = fs_smooth_offset(M, x);
    level__push_key(c, key);
    if (!(off <= FS_SMOOTH_ON_TOL)) {
        st = level__fail(c, FS_ERR_GEOMETRY, "%s is not on the %s: its distance from it is %.3g x the radius "
                                             "(tolerance %g)",
                         what, fs_smooth_kind_name(M->kind), off, FS_SMOOTH_ON_TOL);
        level__pop(c);
        return st;
    }
    if (fs_smooth_project(M, x, out, NULL) != FS_MATH_OK)
        st = level__fail(c, FS_ERR_GEOMETRY, "%s cannot be projected onto the manifold", what);
    level__pop(c);
    return st;
}

static fs_status parse_manifold(level__ctx *c, const json_t *j, fs_smooth_manifold *M)
{
    static const char *const keys[] = { "type", "radius", "radii", NULL };
    fs_status st;
    if ((st = level__expect_object(c, j, "a manifold"))) return st;
    if ((st = level__check_keys(c, j, keys, "a manifold"))) return st;
    const char *type;
    if ((st = level__key_str(c, j, "type", "a manifold", true, 32, &type))) return st;
    static const fs_smooth_kind kinds[] = { FS_SMOOTH_CYLINDER, FS_SMOOTH_SPHERE3, FS_SMOOTH_CLIFFORD, FS_SMOOTH_SPHERE2 };
    int kind = -1;
    for (int i = 0; i < 4; i++)
        if (!strcmp(type, fs_smooth_kind_name(kinds[i]))) kind = i;
    if (kind < 0) {
        level__push_key(c, "type");
        st = level__fail(c, FS_ERR_VALUE, "expected one of \"cylinder\", \"sphere3\", \"clifford\", \"sphere2\", found \"%s\"", type);
        level__pop(c);
        return st;
    }
    double r[2] = { 1, 1 };
    if (kinds[kind] == FS_SMOOTH_CLIFFORD) {
        if (json_object_get(j, "radius")) {
            level__push_key(c, "radius");
            st = level__fail(c, FS_ERR_SCHEMA, "the clifford torus has \"radii\": [a, b], not \"radius\"");
            level__pop(c);
            return st;
        }
        bool present;
        if ((st = level__key_vec(c, j, "radii", "a clifford torus", true, 2, LEVEL__POSITIVE(1e6), r, &present))) return st;
    } else {
        if (json_object_get(j, "radii")) {
            level__push_key(c, "radii");
            st = level__fail(c, FS_ERR_SCHEMA, "a %s has one \"radius\", not \"radii\"", type);
            level__pop(c);
            return st;
        }
        if ((st = level__key_num(c, j, "radius", "a manifold", true, 1, LEVEL__POSITIVE(1e6), &r[0]))) return st;
        r[1] = r[0];
    }
    fs_smooth_manifold_init(M, kinds[kind], r[0], r[1]);
    return FS_OK;
}

static fs_status parse_material(level__ctx *c, const json_t *j, fs_material *mt)
{
    static const char *const keys[] = { "diffuse", "specular", "shininess", NULL };
    static const float zero[3] = { 0, 0, 0 };
    fs_status st;
    if ((st = level__expect_object(c, j, "a material"))) return st;
    if ((st = level__check_keys(c, j, keys, "a material"))) return st;
    if ((st = level__key_color(c, j, "diffuse", "a material", true, zero, LEVEL__RANGE(0, 1), mt->diffuse))) return st;
    if ((st = level__key_color(c, j, "specular", "a material", false, zero, LEVEL__RANGE(0, 1), mt->specular))) return st;
    double sh;
    if ((st = level__key_num(c, j, "shininess", "a material", false, 16, LEVEL__RANGE(0, 10000), &sh))) return st;
    mt->shininess = (float)sh;
    return FS_OK;
}

static fs_status parse_root(level__ctx *c, const json_t *root, fs_smooth_scene *s)
{
    static const char *const keys[] = { "$schema", "format", "name", "manifold", "materials", "primitives", "lights",
                                        "camera", "render", NULL };
    fs_status st;
    if ((st = level__expect_object(c, root, "a smooth scene"))) return st;
    if ((st = level__check_keys(c, root, keys, "a smooth scene"))) return st;
    const char *fmt, *name = NULL;
    if ((st = level__key_str(c, root, "format", "a smooth scene", true, 64, &fmt))) return st;
    if (strcmp(fmt, "foldspace-smooth/1")) {
        level__push_key(c, "format");
        st = level__fail(c, FS_ERR_VALUE, "expected \"foldspace-smooth/1\", found \"%s\"", fmt);
        level__pop(c);
        return st;
    }
    if (json_object_get(root, "name") && (st = level__key_str(c, root, "name", "a smooth scene", false, 127, &name))) return st;
    snprintf(s->name, sizeof s->name, "%s", name ? name : "");
    json_t *jm = json_object_get(root, "manifold");
    if (!jm) return level__missing(c, "manifold", "a smooth scene");
    level__push_key(c, "manifold");
    st = parse_manifold(c, jm, &s->M);
    level__pop(c);
    if (st) return st;
    const fs_smooth_manifold *M = &s->M;
    int n = M->n, m = M->m;

    json_t *mats = json_object_get(root, "materials");
    if (!mats) return level__missing(c, "materials", "a smooth scene");
    level__push_key(c, "materials");
    if ((st = level__expect_object(c, mats, "materials: an object of name -> material"))) return st;
    size_t nm = json_object_size(mats);
    if (nm < 1 || nm > SMOOTH_MAX_MATERIALS) {
        st = level__fail(c, FS_ERR_LIMIT, "expected 1 to %d materials, found %zu", SMOOTH_MAX_MATERIALS, nm);
        level__pop(c);
        return st;
    }
    s->materials = calloc(nm, sizeof *s->materials);
    if (!s->materials) {
        level__pop(c);
        return level__fail(c, FS_ERR_NOMEM, "out of memory");
    }
    const char *key;
    json_t *val;
    json_object_foreach(mats, key, val)
    {
        level__push_key(c, key);
        if (strlen(key) < 1 || strlen(key) > 63) {
            st = level__fail(c, FS_ERR_VALUE, "a material name has 1 to 63 bytes");
            level__pop(c);
            level__pop(c);
            return st;
        }
        fs_material *mt = &s->materials[s->nmaterials];
        snprintf(mt->name, sizeof mt->name, "%s", key);
        st = parse_material(c, val, mt);
        level__pop(c);
        if (st) {
            level__pop(c);
            return st;
        }
        s->nmaterials++;
    }
    level__pop(c);

    json_t *prims = json_object_get(root, "primitives");
    if (!prims) return level__missing(c, "primitives", "a smooth scene");
    level__push_key(c, "primitives");
    if ((st = level__expect_array(c, prims, 0, SMOOTH_MAX_PRIMS, "primitives"))) {
        level__pop(c);
        return st;
    }
    s->nprims = (int)json_array_size(prims);
    s->prims = calloc((size_t)s->nprims + 1, sizeof *s->prims);
    if (!s->prims) {
        level__pop(c);
        return level__fail(c, FS_ERR_NOMEM, "out of memory");
    }
    for (int i = 0; i < s->nprims; i++) {
        static const char *const pkeys[] = { "vertices", "material", NULL };
        json_t *jp = json_array_get(prims, (size_t)i);
        level__push_index(c, i);
        const char *what = m == 3 ? "a primitive (a triangle: 3 vertices)" : "a primitive (a segment: 2 vertices)";
        if ((st = level__expect_object(c, jp, what)) || (st = level__check_keys(c, jp, pkeys, "a primitive"))) {
            level__pop(c);
            level__pop(c);
            return st;
        }
        const char *mname;
        if ((st = level__key_str(c, jp, "material", "a primitive", true, 63, &mname))) {
            level__pop(c);
            level__pop(c);
            return st;
        }
        int mi = -1;
        for (int k = 0; k < s->nmaterials; k++)
            if (!strcmp(s->materials[k].name, mname)) mi = k;
        if (mi < 0) {
            level__push_key(c, "material");
            st = level__fail(c, FS_ERR_REFERENCE, "no material \"%s\"", mname);
            level__pop(c);
            level__pop(c);
            level__pop(c);
            return st;
        }
        fs_smooth_prim *p = &s->prims[i];
        p->material = mi;
        json_t *jv = json_object_get(jp, "vertices");
        if (!jv) {
            st = level__missing(c, "vertices", "a primitive");
            level__pop(c);
            level__pop(c);
            return st;
        }
        level__push_key(c, "vertices");
        if ((st = level__expect_array(c, jv, (size_t)m, (size_t)m, what))) {
            level__pop(c);
            level__pop(c);
            level__pop(c);
            return st;
        }
        for (int v = 0; v < m; v++) {
            double tmp[FS_NMAX];
            level__push_index(c, v);
            st = level__vec(c, json_array_get(jv, (size_t)v), n, k_coord, tmp);
            if (!st) {
                fs_vec x = fs_vmake(n, tmp);
                double off = fs_smooth_offset(M, x);
                if (!(off <= FS_SMOOTH_ON_TOL))
                    st = level__fail(c, FS_ERR_GEOMETRY, "the vertex is not on the %s: its distance from it is %.3g x the radius (tolerance %g)",
                                     fs_smooth_kind_name(M->kind), off, FS_SMOOTH_ON_TOL);
                else if (fs_smooth_project(M, x, &p->v[v], NULL) != FS_MATH_OK || fs_smooth_normals(M, p->v[v], p->vn[v]) != n - m)
                    st = level__fail(c, FS_ERR_GEOMETRY, "no tangent space at this vertex");
            }
            level__pop(c);
            if (st) {
                level__pop(c);
                level__pop(c);
                level__pop(c);
                return st;
            }
        }
        /* non-degenerate: the edges span an (m-1)-simplex */
        fs_vec e[2];
        for (int v = 1; v < m; v++) e[v - 1] = fs_vsub(n, p->v[v], p->v[0]);
        double scale = fs_smooth_scale(M);
        if (fs_gram_schmidt(n, m - 1, e, 1e-9 * scale) != m - 1) {
            st = level__fail(c, FS_ERR_GEOMETRY, "degenerate primitive: its vertices coincide or are collinear");
            level__pop(c);
            level__pop(c);
            level__pop(c);
            return st;
        }
        p->centre = fs_vzero();
        for (int v = 0; v < m; v++) p->centre = fs_vmad(n, p->centre, p->v[v], 1.0 / m);
        for (int v = 0; v < m; v++) p->radius = fmax(p->radius, fs_vdist(n, p->v[v], p->centre));
        level__pop(c);
        level__pop(c);
    }
    level__pop(c);

    json_t *lights = json_object_get(root, "lights");
    if (lights) {
        level__push_key(c, "lights");
        if ((st = level__expect_array(c, lights, 0, SMOOTH_MAX_LIGHTS, "lights"))) {
            level__pop(c);
            return st;
        }
        s->nlights = (int)json_array_size(lights);
        s->lights = calloc((size_t)s->nlights + 1, sizeof *s->lights);
        if (!s->lights) {
            level__pop(c);
            return level__fail(c, FS_ERR_NOMEM, "out of memory");
        }
        for (int i = 0; i < s->nlights; i++) {
            static const char *const lkeys[] = { "position", "color", "intensity", "falloff", NULL };
            static const float white[3] = { 1, 1, 1 };
            json_t *jl = json_array_get(lights, (size_t)i);
            fs_smooth_light *L = &s->lights[i];
            level__push_index(c, i);
            if ((st = level__expect_object(c, jl, "a light")) || (st = level__check_keys(c, jl, lkeys, "a light")) ||
                (st = on_manifold(c, M, jl, "position", "a light", &L->pos)) ||
                (st = level__key_color(c, jl, "color", "a light", false, white, LEVEL__RANGE(0, 1e6), L->color)) ||
                (st = level__key_num(c, jl, "intensity", "a light", false, 1, LEVEL__RANGE(0, 1e6), &L->intensity)) ||
                (st = level__key_num(c, jl, "falloff", "a light", false, 0.05, LEVEL__RANGE(0, 1e6), &L->falloff))) {
                level__pop(c);
                level__pop(c);
                return st;
            }
            level__pop(c);
        }
        level__pop(c);
    }

    json_t *jc = json_object_get(root, "camera");
    if (!jc) return level__missing(c, "camera", "a smooth scene");
    level__push_key(c, "camera");
    {
        static const char *const ckeys[] = { "position", "view", "up", "left", "fov", NULL };
        fs_smooth_camera *cam = &s->camera;
        double tmp[FS_NMAX];
        bool present = false;
        if ((st = level__expect_object(c, jc, "a camera")) || (st = level__check_keys(c, jc, ckeys, "a camera")) ||
            (st = on_manifold(c, M, jc, "position", "the camera position", &cam->pos)) ||
            (st = level__key_vec(c, jc, "view", "a camera", true, n, k_coord, tmp, &present))) {
            level__pop(c);
            return st;
        }
        cam->view = fs_vmake(n, tmp);
        if (m == 3) {
            if ((st = level__key_vec(c, jc, "up", "a camera (m = 3)", true, n, k_coord, tmp, &present))) {
                level__pop(c);
                return st;
            }
            cam->up = fs_vmake(n, tmp);
        } else if (json_object_get(jc, "up")) {
            level__push_key(c, "up");
            st = level__fail(c, FS_ERR_SCHEMA, "a 2-manifold camera has no \"up\" (its screen is 1-D)");
            level__pop(c);
            level__pop(c);
            return st;
        }
        fs_vec hint;
        bool has_hint = false;
        if (json_object_get(jc, "left")) {
            if ((st = level__key_vec(c, jc, "left", "a camera", false, n, k_coord, tmp, &present))) {
                level__pop(c);
                return st;
            }
            hint = fs_vmake(n, tmp);
            has_hint = true;
        }
        if ((st = level__key_num(c, jc, "fov", "a camera", false, 70, (level__range){ 0, 179, true, true }, &cam->fov_deg))) {
            level__pop(c);
            return st;
        }
        if (!fs_smooth_camera_basis(M, cam, has_hint ? &hint : NULL)) {
            st = level__fail(c, FS_ERR_GEOMETRY, "the camera's view%s has no usable tangent part at its position", m == 3 ? " and up (not parallel)" : "");
            level__pop(c);
            return st;
        }
    }
    level__pop(c);

    double scale = fs_smooth_scale(M);
    s->step = 0.01 * scale;
    s->max_distance = 20 * scale;
    s->beta_max = 0.25 * scale;
    s->shadows = true;
    static const float bg[3] = { 0.02f, 0.02f, 0.05f }, amb[3] = { 0.08f, 0.08f, 0.08f };
    memcpy(s->background, bg, sizeof bg);
    memcpy(s->ambient, amb, sizeof amb);
    json_t *jr = json_object_get(root, "render");
    if (jr) {
        static const char *const rkeys[] = { "step", "max_distance", "beta_max", "shadows", "background", "ambient", NULL };
        level__push_key(c, "render");
        if ((st = level__expect_object(c, jr, "render settings")) || (st = level__check_keys(c, jr, rkeys, "render settings")) ||
            (st = level__key_num(c, jr, "step", "render settings", false, s->step, LEVEL__POSITIVE(scale), &s->step)) ||
            (st = level__key_num(c, jr, "max_distance", "render settings", false, s->max_distance, LEVEL__POSITIVE(1e6), &s->max_distance)) ||
            (st = level__key_num(c, jr, "beta_max", "render settings", false, s->beta_max, LEVEL__POSITIVE(scale), &s->beta_max)) ||
            (st = level__key_color(c, jr, "background", "render settings", false, bg, LEVEL__RANGE(0, 1e6), s->background)) ||
            (st = level__key_color(c, jr, "ambient", "render settings", false, amb, LEVEL__RANGE(0, 1e6), s->ambient))) {
            level__pop(c);
            return st;
        }
        if ((st = level__key_bool(c, jr, "shadows", &s->shadows))) {
            level__pop(c);
            return st;
        }
        if (s->max_distance / s->step > 1e8) {
            st = level__fail(c, FS_ERR_LIMIT, "max_distance / step is %.3g steps per ray, over 1e8", s->max_distance / s->step);
            level__pop(c);
            return st;
        }
        level__pop(c);
    }
    return FS_OK;
}

fs_status fs_smooth_load_string(const char *text, const char *name, fs_smooth_scene **out, fs_error *err)
{
    fs_error local;
    if (!err) err = &local;
    memset(err, 0, sizeof *err);
    *out = NULL;
    level__ctx c;
    memset(&c, 0, sizeof c);
    c.err = err;
    c.file = name ? name : "<string>";
    c.text = text;
    c.text_len = strlen(text);
    json_error_t je;
    json_t *root = json_loadb(text, c.text_len, JSON_REJECT_DUPLICATES, &je);
    if (!root) {
        err->status = FS_ERR_SYNTAX;
        snprintf(err->file, sizeof err->file, "%s", c.file);
        err->line = je.line > 0 ? je.line : 0;
        err->column = je.column > 0 ? je.column : 0;
        snprintf(err->msg, sizeof err->msg, "%s: %s", json_error_code(&je) == json_error_duplicate_key ? "duplicate key" : "invalid JSON", je.text);
        return FS_ERR_SYNTAX;
    }
    fs_smooth_scene *s = calloc(1, sizeof *s);
    if (!s) {
        json_decref(root);
        return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    }
    fs_status st = parse_root(&c, root, s);
    json_decref(root);
    if (st) {
        fs_smooth_destroy(s);
        return st;
    }
    *out = s;
    return FS_OK;
}

fs_status fs_smooth_load(const char *path, fs_smooth_scene **out, fs_error *err)
{
    fs_error local;
    if (!err) err = &local;
    memset(err, 0, sizeof *err);
    *out = NULL;
    /* a regular file of at most FS_LEVEL_MAX_FILE_BYTES, its size checked before a byte is read
     * (docs/hardening.md): /dev/zero read up to 512 MiB before */
    char *buf = NULL;
    size_t len = 0;
    fs_status rs = fs_io_read_file(path, FS_LEVEL_MAX_FILE_BYTES, "the scene", &buf, &len, err);
    if (rs) {
        snprintf(err->file, sizeof err->file, "%s", path);
        return rs;
    }
    if (strlen(buf) != len) {
        free(buf);
        snprintf(err->file, sizeof err->file, "%s", path);
        return fs_error_set(err, FS_ERR_SYNTAX, "the scene contains a NUL byte");
    }
    fs_status st = fs_smooth_load_string(buf, path, out, err);
    free(buf);
    return st;
}

void fs_smooth_destroy(fs_smooth_scene *s)
{
    if (!s) return;
    free(s->materials);
    free(s->prims);
    free(s->lights);
    free(s);
}

/* import_scene.c - glTF scene (fs_asset_load_scene) -> fs_world by the naming convention of
 * docs/import.md. Everything reaches the world in the scene's node order, so the same file always
 * gives the same world and, through fs_level_save, the same bytes. */
#include <ctype.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <errno.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fs_asset.h"
#include "fs_image.h"
#include "fs_import.h"
#include "fs_io.h"
#include "fs_vec3.h"
#include "fs_level.h"
#include "level_door.h" /* turn / mirror -> vertex map, with the loader's own messages (engine/level) */

enum { KIND_NONE = 0,
       KIND_GROUP,
       KIND_ROOM,
       KIND_DOOR,
       KIND_LIGHT,
       KIND_START,
       KIND_OBJECT };

#define IMP_MAX_ROOM_POINTS 4096
#define IMP_MAX_ROOM_PLANES 256
#define IMP_NORMAL_TOL 1e-5

typedef struct imp_room {
    int node;         /* scene node */
    int poly;         /* world polytope */
    double origin[3]; /* level coordinates of the room's local origin (its bounds' low corner) */
    double tol;       /* 1e-5 of the room's size (at least 1e-5): the scene's numbers are float32 */
} imp_room;

typedef struct imp_side {
    int node, room, facet;
} imp_side;

typedef struct imp {
    const fs_scene *s;
    fs_world *w;
    fs_error *err;
    const char *file;
    bool no_textures;
    int *kind;    /* per scene node */
    int *room_of; /* per scene node: the imp_room whose subtree holds it, -1 */
    int *mat_of;  /* per glTF material: world material, -1 not made yet */
    int default_mat;
    imp_room *rooms;
    int nrooms;
    const char *level_path; /* where the level goes: textures are written beside it */
    bool force;
    int *tex_of; /* per glTF image x wrap (2 i + clamp): world texture, -1 not made yet */
} imp;

/* ---------------------------------------------------------------- errors */

static fs_status imp__set(imp *c, const char *jpath, fs_status st, const char *msg)
{
    fs_error_set(c->err, st, "%s", msg);
    snprintf(c->err->file, sizeof c->err->file, "%s", c->file);
    snprintf(c->err->path, sizeof c->err->path, "%s", jpath ? jpath : "");
    c->err->line = c->err->column = 0;
    return st;
}

/* "node "door.a" (a door quad): <message>" at $.nodes[i] of the glTF file. */
static fs_status imp__fail(imp *c, int node, fs_status st, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;
static fs_status imp__fail(imp *c, int node, fs_status st, const char *fmt, ...)
{
    char body[700], msg[900], jp[64];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(body, sizeof body, fmt, ap);
    va_end(ap);
    snprintf(jp, sizeof jp, "$.nodes[%d]", c->s->nodes[node].gltf_index);
    snprintf(msg, sizeof msg, "node \"%.100s\": %s", c->s->nodes[node].name, body);
    return imp__set(c, jp, st, msg);
}

/* A world builder filled err: put the node in front. */
static fs_status imp__wrap(imp *c, int node, fs_status st, const char *what)
{
    char inner[768];
    snprintf(inner, sizeof inner, "%s", c->err->msg);
    return imp__fail(c, node, st, "%s: %s", what, inner);
}

/* ---------------------------------------------------------------- geometry */

/* glTF is +Y up, levels are +Z up (floors are -z): a quarter turn about x, (x, y, z) -> (x, -z, y). */
static void imp__conv(const double g[3], double o[3])
{
    double x = g[0], y = g[1], z = g[2];
    o[0] = x;
    o[1] = -z;
    o[2] = y;
}
static void imp__node_point(const fs_scene_node *n, double o[3])
{
    double g[3] = { n->xform[0][3], n->xform[1][3], n->xform[2][3] };
    imp__conv(g, o);
}
static void imp__node_dir(const fs_scene_node *n, const double d[3], double o[3])
{
    double g[3];
    for (int r = 0; r < 3; r++) g[r] = n->xform[r][0] * d[0] + n->xform[r][1] * d[1] + n->xform[r][2] * d[2];
    imp__conv(g, o);
}

/* The distinct points (within tol) of a node's primitives, in level coordinates; idx (may be NULL)
 * gets, per primitive vertex in order, its point. Returns the count or -1 when over cap. */
static int imp__weld(const fs_scene *s, const fs_scene_node *n, double tol, double (*pts)[3], int cap, int *idx)
{
    int np = 0, at = 0;
    for (int p = n->first_prim; p < n->first_prim + n->nprims; p++) {
        const fs_scene_prim *pr = &s->prims[p];
        for (int v = 0; v < pr->nverts; v++) {
            double q[3];
            imp__conv(pr->pos[v], q);
            int found = -1;
            for (int i = 0; i < np && found < 0; i++)
                if (fs_v3_dist(pts[i], q) <= tol) found = i;
            if (found < 0) {
                if (np == cap) return -1;
                memcpy(pts[np], q, sizeof q);
                found = np++;
            }
            if (idx) idx[at] = found;
            at++;
        }
    }
    return np;
}

static int imp__node_verts(const fs_scene *s, const fs_scene_node *n)
{
    int k = 0;
    for (int p = n->first_prim; p < n->first_prim + n->nprims; p++) k += s->prims[p].nverts;
    return k;
}

/* Convex hull (counter-clockwise about normal nrm) of the points pts[ids[0..n-1]] on one plane,
 * collinear points dropped; returns the hull size, indices into pts in hull[]. */
static int imp__hull(const double (*pts)[3], const int *ids, int n, const double nrm[3], double tol, int *hull)
{
    double u[3], v[3], a[3] = { 1, 0, 0 };
    if (fabs(nrm[0]) > 0.6) {
        a[0] = 0;
        a[1] = 1;
    }
    fs_v3_cross(nrm, a, u);
    double ul = fs_v3_len(u);
    for (int k = 0; k < 3; k++) u[k] /= ul;
    fs_v3_cross(nrm, u, v); /* u x v = nrm: counter-clockwise in (u, v) is counter-clockwise seen from outside */
    typedef struct {
        double x, y;
        int id;
    } p2;
    p2 *q = malloc((size_t)(n ? n : 1) * sizeof *q), *h = malloc((size_t)(2 * n + 1) * sizeof *h);
    if (!q || !h) {
        free(q);
        free(h);
        return -1;
    }
    for (int i = 0; i < n; i++) {
        q[i].x = fs_v3_dot(pts[ids[i]], u);
        q[i].y = fs_v3_dot(pts[ids[i]], v);
        q[i].id = ids[i];
    }
    for (int i = 1; i < n; i++) /* insertion sort by (x, y): small n, and stable for determinism */
        for (int j = i; j > 0 && (q[j].x < q[j - 1].x || (q[j].x == q[j - 1].x && q[j].y < q[j - 1].y)); j--) {
            p2 t = q[j];
            q[j] = q[j - 1];
            q[j - 1] = t;
        }
    int k = 0;
    /* Andrew's monotone chain; a turn of area below tol * length counts as straight */
    for (int pass = 0; pass < 2; pass++) {
        int start = k;
        for (int ii = 0; ii < n; ii++) {
            int i = pass ? n - 1 - ii : ii;
            while (k >= start + 2) {
                double ax = h[k - 1].x - h[k - 2].x, ay = h[k - 1].y - h[k - 2].y;
                double bx = q[i].x - h[k - 2].x, by = q[i].y - h[k - 2].y;
                double cr = ax * by - ay * bx, len = sqrt(bx * bx + by * by);
                if (cr <= tol * (len > 1 ? len : 1)) k--;
                else break;
            }
            h[k++] = q[i];
        }
        k--; /* the last point starts the other chain */
    }
    for (int i = 0; i < k; i++) hull[i] = h[i].id;
    free(q);
    free(h);
    return k;
}

/* ---------------------------------------------------------------- textures */

#ifdef FS_TEX_MAX_LEVELS /* the world model holds textures (engine/world/fs_texture.c) */
#define IMP_HAS_TEXTURES 1
/* Write bytes to path: a temporary file in the same folder, then rename (as the level saver does). */
static fs_status imp__write_file(imp *c, const char *path, const unsigned char *bytes, size_t len)
{
    char tmp[FS_IO_PATH_MAX + 16];
    snprintf(tmp, sizeof tmp, "%s.tmp.XXXXXX", path);
    int fd = mkstemp(tmp);
    if (fd < 0) return fs_error_set(c->err, FS_ERR_IO, "cannot create a temporary file beside %s: %s", path, strerror(errno));
    fs_status st = FS_OK;
    size_t done = 0;
    while (done < len && !st) {
        ssize_t k = write(fd, bytes + done, len - done);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) st = fs_error_set(c->err, FS_ERR_IO, "cannot write %s: %s", tmp, strerror(errno));
        else done += (size_t)k;
    }
    if (!st && fchmod(fd, 0644) != 0) st = fs_error_set(c->err, FS_ERR_IO, "cannot chmod %s: %s", tmp, strerror(errno));
    if (!st && fsync(fd) != 0) st = fs_error_set(c->err, FS_ERR_IO, "cannot sync %s: %s", tmp, strerror(errno));
    if (close(fd) != 0 && !st) st = fs_error_set(c->err, FS_ERR_IO, "cannot close %s: %s", tmp, strerror(errno));
    if (!st && rename(tmp, path) != 0) st = fs_error_set(c->err, FS_ERR_IO, "cannot rename %s: %s", tmp, strerror(errno));
    if (st) unlink(tmp);
    return st;
}

/* The texture of glTF image gi: its bytes (embedded or read through the content root) copied as they
 * are beside the level as LEVELSTEM.IMAGE.png (or .jpg), then read as every level texture is. */
static fs_status imp__texture(imp *c, int node, int mat, int *out)
{
    const fs_scene_material *sm = &c->s->materials[mat];
    int gi = sm->base_texture_image, key = 2 * gi + (sm->base_texture_clamp ? 1 : 0);
    if (c->tex_of[key] >= 0) {
        *out = c->tex_of[key];
        return FS_OK;
    }
    const fs_scene_image *im = &c->s->images[gi];
    char jp[64];
    snprintf(jp, sizeof jp, "$.images[%d]", gi);
    const char *ext = NULL;
    if (im->len >= 8 && memcmp(im->bytes, "\x89PNG\r\n\x1a\n", 8) == 0) ext = "png";
    else if (im->len >= 3 && im->bytes[0] == 0xFF && im->bytes[1] == 0xD8 && im->bytes[2] == 0xFF) ext = "jpg";
    if (!ext) {
        char msg[300];
        snprintf(msg, sizeof msg, "image %d (the base-colour texture of material \"%.60s\"): expected a PNG or JPEG, "
                                  "found %zu bytes of neither",
                 gi, sm->name, im->len);
        return imp__set(c, jp, FS_ERR_VALUE, msg);
    }
    if (!c->level_path)
        return imp__set(c, jp, FS_ERR_INTERNAL, "textures are written beside the level: no level path was given");
    /* beside the level: "out/level.json" -> "out/level.3.png" */
    char path[FS_IO_PATH_MAX];
    const char *slash = strrchr(c->level_path, '/'), *dot = strrchr(c->level_path, '.');
    size_t stem = dot && (!slash || dot > slash) ? (size_t)(dot - c->level_path) : strlen(c->level_path);
    if (stem + 32 >= sizeof path) return imp__set(c, jp, FS_ERR_LIMIT, "the level path is too long for its textures");
    snprintf(path, sizeof path, "%.*s.%d.%s", (int)stem, c->level_path, gi, ext);
    fs_status st = fs_io_check_output(path, c->force, c->err);
    if (!st) st = imp__write_file(c, path, im->bytes, im->len);
    if (st) {
        char inner[768];
        snprintf(inner, sizeof inner, "%s", c->err->msg);
        char msg[900];
        snprintf(msg, sizeof msg, "the texture of material \"%.60s\": %s", sm->name, inner);
        return imp__set(c, jp, st, msg);
    }
    int tw = 0, th = 0;
    float *rgb = NULL;
    fs_error xe;
    st = fs_image_read_texture(path, FS_IMAGE_TEXTURE_MAX_BYTES, FS_TEX_MAX_SIDE, FS_TEX_MAX_PIXELS, &tw, &th, &rgb, &xe);
    if (!st) st = fs_world_add_texture(c->w, path, sm->base_texture_clamp ? FS_TEX_CLAMP : FS_TEX_REPEAT, tw, th, rgb,
                                       &c->tex_of[key], &xe);
    if (st) {
        unlink(path);
        char msg[900];
        snprintf(msg, sizeof msg, "image %d (the texture of material \"%.60s\"): %s", gi, sm->name, xe.msg);
        return imp__set(c, jp, st, msg);
    }
    (void)node;
    *out = c->tex_of[key];
    return FS_OK;
}

/* The texture frame of a wall from one of its triangles' (point, uv) pairs: uv(x) = ((x - o).a, (x - o).b)
 * with a, b in the facet plane, written as the level's facet_uv: u = a / |a|^2, v = b / |b|^2. */
static bool imp__frame(const double p[3][3], const double uv[3][2], double o[3], double u[3], double v[3])
{
    double e1[3], e2[3];
    fs_v3_sub(p[1], p[0], e1);
    fs_v3_sub(p[2], p[0], e2);
    double g11 = fs_v3_dot(e1, e1), g12 = fs_v3_dot(e1, e2), g22 = fs_v3_dot(e2, e2), det = g11 * g22 - g12 * g12;
    if (!(fabs(det) > 1e-18)) return false;
    double ab[2][3];
    for (int c2 = 0; c2 < 2; c2++) {
        double d1 = uv[1][c2] - uv[0][c2], d2 = uv[2][c2] - uv[0][c2];
        double al = (d1 * g22 - d2 * g12) / det, be = (d2 * g11 - d1 * g12) / det;
        for (int k = 0; k < 3; k++) ab[c2][k] = al * e1[k] + be * e2[k];
    }
    double h11 = fs_v3_dot(ab[0], ab[0]), h12 = fs_v3_dot(ab[0], ab[1]), h22 = fs_v3_dot(ab[1], ab[1]), hd = h11 * h22 - h12 * h12;
    if (!(h11 > 0 && h22 > 0 && fabs(hd) > 1e-18 * h11 * h22)) return false;
    /* o = p0 - w with w.a = uv0.x, w.b = uv0.y, w in the plane of a and b */
    double ga = (uv[0][0] * h22 - uv[0][1] * h12) / hd, gb = (uv[0][1] * h11 - uv[0][0] * h12) / hd;
    for (int k = 0; k < 3; k++) {
        o[k] = p[0][k] - (ga * ab[0][k] + gb * ab[1][k]);
        u[k] = ab[0][k] / h11;
        v[k] = ab[1][k] / h22;
    }
    return true;
}
#else
#define IMP_HAS_TEXTURES 0
#endif

/* ---------------------------------------------------------------- materials */

/* The documented rule (docs/import.md): glTF metallic-roughness -> the engine's Phong terms. */
static void imp__map_material(const fs_scene_material *sm, fs_material *mt)
{
    float m = sm->metallic, r = sm->roughness;
    for (int k = 0; k < 3; k++) {
        float cval = sm->base_color[k];
        mt->diffuse[k] = cval * (1.0f - m);
        mt->specular[k] = 0.04f * (1.0f - m) + cval * m;
        mt->emission[k] = sm->emissive[k];
    }
    double rr = r < 0.05f ? 0.05 : r;
    double sh = 2.0 / (rr * rr * rr * rr) - 2.0; /* Blinn-Phong exponent of GGX alpha = roughness^2 */
    mt->shininess = (float)(sh < 1.0 ? 1.0 : sh > 10000.0 ? 10000.0
                                                          : sh);
    mt->reflectivity = m * (1.0f - r);
    mt->transparency = sm->alpha_blend ? 1.0f - sm->base_color[3] : 0.0f;
    mt->ior = 1.5f;
}

static fs_status imp__material(imp *c, int node, int gi, int *out)
{
    if (gi < 0) {
        if (c->default_mat < 0) {
            fs_material mt;
            memset(&mt, 0, sizeof mt);
            snprintf(mt.name, sizeof mt.name, "%s", "default");
            for (int k = 0; k < 3; k++) mt.diffuse[k] = 0.8f;
            mt.shininess = 16.0f;
            mt.ior = 1.5f;
            fs_status st = fs_world_add_material(c->w, &mt, &c->default_mat, c->err);
            if (st) return imp__wrap(c, node, st, "the default material");
        }
        *out = c->default_mat;
        return FS_OK;
    }
    if (c->mat_of[gi] >= 0) {
        *out = c->mat_of[gi];
        return FS_OK;
    }
    const fs_scene_material *sm = &c->s->materials[gi];
    int tex = -1;
#if IMP_HAS_TEXTURES
    if (sm->base_texture_image >= 0 && !c->no_textures) {
        if (sm->base_texcoord != 0) {
            char jp[80], msg[300];
            snprintf(jp, sizeof jp, "$.materials[%d].pbrMetallicRoughness.baseColorTexture.texCoord", gi);
            snprintf(msg, sizeof msg, "material \"%.60s\": texCoord %d, expected 0 (TEXCOORD_0 is the one read)",
                     sm->name, sm->base_texcoord);
            return imp__set(c, jp, FS_ERR_VALUE, msg);
        }
        fs_status tst = imp__texture(c, node, gi, &tex);
        if (tst) return tst;
    }
#endif
    if (sm->base_texture_image >= 0 && !c->no_textures && !IMP_HAS_TEXTURES) {
        char jp[64], msg[700];
        snprintf(jp, sizeof jp, "$.materials[%d].pbrMetallicRoughness.baseColorTexture", gi);
        snprintf(msg, sizeof msg, "material \"%.60s\" (used by node \"%.60s\") has a base-colour texture, which this "
                                  "build's level format cannot hold yet: pass --no-textures to import it with its base colour factor alone",
                 sm->name, c->s->nodes[node].name);
        return imp__set(c, jp, FS_ERR_VALUE, msg);
    }
    fs_material mt;
    memset(&mt, 0, sizeof mt);
    if (sm->name[0]) snprintf(mt.name, sizeof mt.name, "%.63s", sm->name);
    else snprintf(mt.name, sizeof mt.name, "material%d", gi);
    if (fs_world_find_material(c->w, mt.name) >= 0) snprintf(mt.name, sizeof mt.name, "%.50s.%d", sm->name, gi);
    imp__map_material(sm, &mt);
#if IMP_HAS_TEXTURES
    mt.texture = tex + 1;
#endif
    (void)tex;
    fs_status st = fs_world_add_material(c->w, &mt, &c->mat_of[gi], c->err);
    if (st) {
        char jp[64], msg[800];
        snprintf(jp, sizeof jp, "$.materials[%d]", gi);
        snprintf(msg, sizeof msg, "material \"%.60s\": %.600s", sm->name, c->err->msg);
        return imp__set(c, jp, st, msg);
    }
    *out = c->mat_of[gi];
    return FS_OK;
}

/* ---------------------------------------------------------------- names */

static bool imp__prefix(const char *name, const char *p)
{
    size_t k = strlen(p);
    return strncmp(name, p, k) == 0;
}

static int imp__classify(const fs_scene_node *n)
{
    if (imp__prefix(n->name, "room.")) return KIND_ROOM;
    if (imp__prefix(n->name, "door.")) return KIND_DOOR;
    if (n->light >= 0) return KIND_LIGHT;
    if (n->camera >= 0 || strcmp(n->name, "start") == 0 || imp__prefix(n->name, "start.")) return KIND_START;
    return KIND_NONE;
}

/* "door.<name>[.<token>...]": tokens turn<degrees>, mirror, a number (Blender's .001) or a/b. */
static fs_status imp__door_name(imp *c, int node, char *name, size_t cap, bool *has_turn, double *turn,
                                bool *mirror)
{
    const char *full = c->s->nodes[node].name + 5;
    const char *dot = strchr(full, '.');
    size_t len = dot ? (size_t)(dot - full) : strlen(full);
    if (len == 0 || len >= cap)
        return imp__fail(c, node, FS_ERR_VALUE, "expected a door name of 1 to %zu bytes after \"door.\" "
                                                "(door.<name>[.turn90][.mirror]), found %zu bytes",
                         cap - 1, len);
    memcpy(name, full, len);
    name[len] = '\0';
    *has_turn = false;
    *turn = 0;
    *mirror = false;
    while (dot) {
        const char *t = dot + 1;
        dot = strchr(t, '.');
        size_t tl = dot ? (size_t)(dot - t) : strlen(t);
        char tok[64];
        snprintf(tok, sizeof tok, "%.*s", (int)(tl < 63 ? tl : 63), t);
        bool digits = tl > 0;
        for (size_t i = 0; i < tl; i++) digits &= isdigit((unsigned char)t[i]) != 0;
        if (strcmp(tok, "mirror") == 0) *mirror = true;
        else if (digits || strcmp(tok, "a") == 0 || strcmp(tok, "b") == 0) continue;
        else if (strncmp(tok, "turn", 4) == 0) {
            char *end = NULL;
            double v = strtod(tok + 4, &end);
            if (end == tok + 4 || *end != '\0' || !isfinite(v) || fabs(v) > 3600)
                return imp__fail(c, node, FS_ERR_VALUE, "token \"%s\": expected turn<degrees> such as turn90 or "
                                                        "turn-90",
                                 tok);
            *has_turn = true;
            *turn = v;
        } else
            return imp__fail(c, node, FS_ERR_VALUE, "unknown token \"%s\" in a door name: expected turn<degrees>, "
                                                    "mirror, a number (Blender's .001) or a / b",
                             tok);
    }
    return FS_OK;
}

/* ---------------------------------------------------------------- rooms */

static fs_status imp__room(imp *c, int node)
{
    const fs_scene *s = c->s;
    const fs_scene_node *n = &s->nodes[node];
    const char *rname = n->name + 5;
    if (rname[0] == '\0' || strlen(rname) > 63)
        return imp__fail(c, node, FS_ERR_VALUE, "expected a room name of 1 to 63 bytes after \"room.\", found %zu bytes",
                         strlen(rname));
    if (fs_world_find_polytope(c->w, rname) >= 0)
        return imp__fail(c, node, FS_ERR_VALUE, "a second room named \"%s\": room names are unique", rname);
    if (n->nprims == 0)
        return imp__fail(c, node, FS_ERR_VALUE, "a room node without a mesh: expected a box or a convex mesh");
    for (int a = n->parent; a >= 0; a = s->nodes[a].parent)
        if (c->kind[a] == KIND_ROOM)
            return imp__fail(c, node, FS_ERR_VALUE, "a room below room node \"%.60s\": rooms are not nested, make it "
                                                    "a sibling",
                             s->nodes[a].name);

    int nv = imp__node_verts(s, n);
    double lo[3] = { INFINITY, INFINITY, INFINITY }, hi[3] = { -INFINITY, -INFINITY, -INFINITY };
    for (int p = n->first_prim; p < n->first_prim + n->nprims; p++)
        for (int v = 0; v < s->prims[p].nverts; v++) {
            double q[3];
            imp__conv(s->prims[p].pos[v], q);
            for (int k = 0; k < 3; k++) {
                if (q[k] < lo[k]) lo[k] = q[k];
                if (q[k] > hi[k]) hi[k] = q[k];
            }
        }
    double size = fs_v3_dist(lo, hi);
    double tol = 1e-5 * (size > 1 ? size : 1);
    double(*pts)[3] = malloc(IMP_MAX_ROOM_POINTS * sizeof *pts);
    int *idx = malloc((size_t)(nv ? nv : 1) * sizeof *idx);
    typedef struct {
        double n[3], d;
        int first_prim, first_tri;
    } plane;
    plane *pl = malloc(IMP_MAX_ROOM_PLANES * sizeof *pl);
    int *on = malloc(IMP_MAX_ROOM_POINTS * sizeof *on), *hull = malloc(IMP_MAX_ROOM_POINTS * sizeof *hull);
    int *fnv = malloc(IMP_MAX_ROOM_PLANES * sizeof *fnv), *fv = malloc(IMP_MAX_ROOM_PLANES * 16 * sizeof *fv);
    int *used = malloc(IMP_MAX_ROOM_POINTS * sizeof *used);
    fs_status st = FS_OK;
    if (!pts || !idx || !pl || !on || !hull || !fnv || !fv || !used) {
        st = imp__fail(c, node, FS_ERR_NOMEM, "out of memory");
        goto done;
    }
    int np = imp__weld(s, n, tol, pts, IMP_MAX_ROOM_POINTS, idx);
    if (np < 0) {
        st = imp__fail(c, node, FS_ERR_LIMIT, "over %d distinct vertices: a room has at most FS_MAX_POLY_VERTS (%d)",
                       IMP_MAX_ROOM_POINTS, FS_MAX_POLY_VERTS);
        goto done;
    }
    double cen[3] = { 0, 0, 0 };
    for (int i = 0; i < np; i++)
        for (int k = 0; k < 3; k++) cen[k] += pts[i][k] / np;
    /* the planes of the triangles, turned outward (the centroid of a convex room is inside) */
    int npl = 0, base = 0;
    for (int p = n->first_prim; p < n->first_prim + n->nprims && !st; p++) {
        const fs_scene_prim *pr = &s->prims[p];
        for (int t = 0; t < pr->ntris; t++) {
            const double *a = pts[idx[base + pr->tris[t][0]]], *b = pts[idx[base + pr->tris[t][1]]],
                         *cc = pts[idx[base + pr->tris[t][2]]];
            double e1[3], e2[3], nn[3];
            fs_v3_sub(b, a, e1);
            fs_v3_sub(cc, a, e2);
            fs_v3_cross(e1, e2, nn);
            double l = fs_v3_len(nn);
            if (l <= tol * tol) continue; /* a sliver welded flat */
            for (int k = 0; k < 3; k++) nn[k] /= l;
            double d = fs_v3_dot(nn, a);
            if (fs_v3_dot(nn, cen) > d) {
                for (int k = 0; k < 3; k++) nn[k] = -nn[k];
                d = -d;
            }
            int found = -1;
            for (int q = 0; q < npl && found < 0; q++) {
                double dn[3];
                fs_v3_sub(pl[q].n, nn, dn);
                if (fs_v3_len(dn) < IMP_NORMAL_TOL && fabs(pl[q].d - d) <= tol) found = q;
            }
            if (found >= 0) continue;
            if (npl == IMP_MAX_ROOM_PLANES) {
                st = imp__fail(c, node, FS_ERR_LIMIT, "over %d face planes: a room has at most FS_MAX_FACETS (%d)",
                               IMP_MAX_ROOM_PLANES, FS_MAX_FACETS);
                break;
            }
            memcpy(pl[npl].n, nn, sizeof nn);
            pl[npl].d = d;
            pl[npl].first_prim = p;
            pl[npl].first_tri = t;
            npl++;
        }
        base += pr->nverts;
    }
    if (st) goto done;
    if (npl < 4) { /* a tetrahedron has 4 */
        st = imp__fail(c, node, FS_ERR_GEOMETRY, "the room's mesh has %d face plane%s: expected a closed convex mesh "
                                                 "around a volume (at least 4)",
                       npl, npl == 1 ? "" : "s");
        goto done;
    }
    /* convex: no vertex in front of any face plane */
    for (int q = 0; q < npl; q++)
        for (int i = 0; i < np; i++) {
            double h = fs_v3_dot(pl[q].n, pts[i]) - pl[q].d;
            if (h > tol) {
                st = imp__fail(c, node, FS_ERR_GEOMETRY, "not convex: vertex (%g, %g, %g) lies %g in front of the plane "
                                                         "of a face with outward normal (%g, %g, %g); expected a convex room (split it into convex "
                                                         "rooms joined by doors)",
                               pts[i][0], pts[i][1], pts[i][2], h, pl[q].n[0], pl[q].n[1],
                               pl[q].n[2]);
                goto done;
            }
        }
    /* facets: the convex hull of the points on each plane */
    int nfv = 0, nused = 0;
    for (int i = 0; i < np; i++) used[i] = -1;
    for (int q = 0; q < npl; q++) {
        int k = 0;
        for (int i = 0; i < np; i++)
            if (fabs(fs_v3_dot(pl[q].n, pts[i]) - pl[q].d) <= tol) on[k++] = i;
        int h = imp__hull((const double(*)[3])pts, on, k, pl[q].n, tol, hull);
        if (h < 0) {
            st = imp__fail(c, node, FS_ERR_NOMEM, "out of memory");
            goto done;
        }
        if (h > FS_MAX_FACET_VERTS) {
            st = imp__fail(c, node, FS_ERR_LIMIT, "a face with %d corners, at most FS_MAX_FACET_VERTS (%d)", h,
                           FS_MAX_FACET_VERTS);
            goto done;
        }
        if (h < 3) {
            st = imp__fail(c, node, FS_ERR_GEOMETRY, "a face plane with %d corners, expected a closed convex mesh", h);
            goto done;
        }
        fnv[q] = h;
        for (int j = 0; j < h; j++) {
            if (used[hull[j]] < 0) used[hull[j]] = nused++;
            fv[nfv++] = hull[j];
        }
    }
    bool box = npl == 6 && nused == 8;
    for (int q = 0; q < npl && box; q++) {
        int ax = 0;
        for (int k = 1; k < 3; k++)
            if (fabs(pl[q].n[k]) > fabs(pl[q].n[ax])) ax = k;
        box = fabs(fabs(pl[q].n[ax]) - 1.0) < 1e-9;
    }
    for (int i = 0; i < np && box; i++)
        for (int k = 0; k < 3; k++) box &= fabs(pts[i][k] - lo[k]) <= tol || fabs(pts[i][k] - hi[k]) <= tol;
    int poly = -1, mat0 = -1;
    if ((st = imp__material(c, node, s->prims[pl[0].first_prim].material, &mat0))) goto done;
    imp_room *R = &c->rooms[c->nrooms];
    R->node = node;
    memcpy(R->origin, lo, sizeof lo);
    R->tol = tol;
    if (box) {
        double sz[3];
        for (int k = 0; k < 3; k++) sz[k] = hi[k] - lo[k];
        st = fs_world_add_box(c->w, rname, sz, mat0, &poly, c->err);
    } else {
        double(*lv)[3] = malloc((size_t)(nused ? nused : 1) * sizeof *lv);
        if (!lv) {
            st = imp__fail(c, node, FS_ERR_NOMEM, "out of memory");
            goto done;
        }
        for (int i = 0; i < np; i++)
            if (used[i] >= 0) fs_v3_sub(pts[i], lo, lv[used[i]]);
        for (int j = 0; j < nfv; j++) fv[j] = used[fv[j]];
        st = fs_world_add_polytope(c->w, rname, nused, (const double(*)[3])lv, npl, fnv, fv, mat0, &poly, c->err);
        free(lv);
    }
    if (st) {
        st = imp__wrap(c, node, st, "the room's mesh is not a room");
        goto done;
    }
    /* each face's material: the first triangle's primitive */
    fs_polytope *P = &c->w->polytopes[poly];
    for (int q = 0; q < npl && !st; q++) {
        int mi;
        if ((st = imp__material(c, node, s->prims[pl[q].first_prim].material, &mi))) break;
        P = &c->w->polytopes[poly]; /* materials never move polytopes, but stay safe */
        int f = q;
        if (box) {
            int ax = 0;
            for (int k = 1; k < 3; k++)
                if (fabs(pl[q].n[k]) > fabs(pl[q].n[ax])) ax = k;
            f = 2 * ax + (pl[q].n[ax] > 0);
        }
        P->facets[f].material = mi;
#if IMP_HAS_TEXTURES
        /* a textured wall: its texture frame from the first triangle's TEXCOORD_0 */
        const fs_scene_prim *pr = &s->prims[pl[q].first_prim];
        if (c->w->materials[mi].texture > 0 && pr->uv) {
            double tp[3][3], tuv[3][2], o[3], u[3], v[3];
            for (int j = 0; j < 3; j++) {
                int vi = pr->tris[pl[q].first_tri][j];
                imp__conv(pr->pos[vi], tp[j]);
                fs_v3_sub(tp[j], lo, tp[j]);
                tuv[j][0] = pr->uv[vi][0];
                tuv[j][1] = pr->uv[vi][1];
            }
            if (!imp__frame((const double(*)[3])tp, (const double(*)[2])tuv, o, u, v)) {
                st = imp__fail(c, node, FS_ERR_VALUE, "a textured face whose texture coordinates are degenerate (all "
                                                      "on a line): expected TEXCOORD_0 spanning the face");
                break;
            }
            if ((st = fs_world_set_facet_uv(c->w, poly, f, o, u, v, c->err))) {
                st = imp__wrap(c, node, st, "the face's texture frame");
                break;
            }
        }
#endif
    }
    R->poly = poly;
    c->nrooms++;
done:
    free(pts);
    free(idx);
    free(pl);
    free(on);
    free(hull);
    free(fnv);
    free(fv);
    free(used);
    return st;
}

/* The room that holds level point x (strictly inside), or -1; local gets its room coordinates. */
static int imp__room_at(const imp *c, const double x[3], double local[3])
{
    for (int r = 0; r < c->nrooms; r++) {
        double q[3];
        fs_v3_sub(x, c->rooms[r].origin, q);
        if (fs_polytope_sdist(&c->w->polytopes[c->rooms[r].poly], q) < -c->rooms[r].tol) {
            memcpy(local, q, sizeof q);
            return r;
        }
    }
    return -1;
}

/* The room of a light or the start: the room node above it, else the room it stands in. */
static fs_status imp__place(imp *c, int node, const double x[3], const char *what, int *room, double local[3])
{
    int r = c->room_of[node];
    if (r >= 0) {
        fs_v3_sub(x, c->rooms[r].origin, local);
        if (fs_polytope_sdist(&c->w->polytopes[c->rooms[r].poly], local) >= 0)
            return imp__fail(c, node, FS_ERR_GEOMETRY, "%s at (%g, %g, %g) (level axes, +z up) is below room node "
                                                       "\"%.60s\" but outside that room; expected a point inside it",
                             what, x[0], x[1], x[2],
                             c->s->nodes[c->rooms[r].node].name);
    } else if ((r = imp__room_at(c, x, local)) < 0)
        return imp__fail(c, node, FS_ERR_GEOMETRY, "%s at (%g, %g, %g) (level axes, +z up) is inside no room; expected "
                                                   "a point inside a room node's box or mesh",
                         what, x[0], x[1], x[2]);
    *room = r;
    return FS_OK;
}

/* ---------------------------------------------------------------- objects, lights, start */

static fs_status imp__object(imp *c, int node)
{
    const fs_scene *s = c->s;
    const fs_scene_node *n = &s->nodes[node];
    const imp_room *R = &c->rooms[c->room_of[node]];
    for (int p = n->first_prim; p < n->first_prim + n->nprims; p++) {
        const fs_scene_prim *pr = &s->prims[p];
        double(*v)[3] = malloc((size_t)(pr->nverts ? pr->nverts : 1) * sizeof *v);
        int(*t)[3] = malloc((size_t)(pr->ntris ? pr->ntris : 1) * sizeof *t);
        if (!v || !t) {
            free(v);
            free(t);
            return imp__fail(c, node, FS_ERR_NOMEM, "out of memory");
        }
        const fs_polytope *P = &c->w->polytopes[R->poly];
        for (int i = 0; i < pr->nverts; i++) {
            double q[3];
            imp__conv(pr->pos[i], q);
            fs_v3_sub(q, R->origin, v[i]);
            if (fs_polytope_sdist(P, v[i]) > R->tol) {
                fs_status st = imp__fail(c, node, FS_ERR_GEOMETRY, "an object's vertex (%g, %g, %g) lies %g outside "
                                                                   "its room \"%s\"; expected every object inside the room node it is below",
                                         q[0], q[1], q[2], fs_polytope_sdist(P, v[i]), P->name);
                free(v);
                free(t);
                return st;
            }
        }
        int nt = 0;
        for (int i = 0; i < pr->ntris; i++) { /* triangles welded to nothing by float32 say nothing: dropped */
            double e1[3], e2[3], cr[3];
            fs_v3_sub(v[pr->tris[i][1]], v[pr->tris[i][0]], e1);
            fs_v3_sub(v[pr->tris[i][2]], v[pr->tris[i][0]], e2);
            fs_v3_cross(e1, e2, cr);
            if (fs_v3_len(cr) == 0) continue;
            memcpy(t[nt++], pr->tris[i], sizeof t[0]);
        }
        fs_status st = FS_OK;
        int mi = -1;
        char name[64];
        if (n->nprims > 1) snprintf(name, sizeof name, "%.55s.%d", n->name, p - n->first_prim);
        else snprintf(name, sizeof name, "%.63s", n->name);
        if (nt > 0 && !(st = imp__material(c, node, pr->material, &mi))) {
#if IMP_HAS_TEXTURES
            if (c->w->materials[mi].texture > 0) {
                double(*uv)[2] = pr->uv ? malloc((size_t)pr->nverts * sizeof *uv) : NULL;
                if (!pr->uv)
                    st = imp__fail(c, node, FS_ERR_VALUE, "its material \"%s\" has a base-colour texture but primitive "
                                                          "%d has no TEXCOORD_0: expected texture coordinates (UV-unwrap it)",
                                   c->w->materials[mi].name, p - n->first_prim);
                else if (!uv)
                    st = imp__fail(c, node, FS_ERR_NOMEM, "out of memory");
                else {
                    for (int i = 0; i < pr->nverts; i++) {
                        uv[i][0] = pr->uv[i][0];
                        uv[i][1] = pr->uv[i][1];
                    }
                    st = fs_world_add_mesh_uv(c->w, R->poly, pr->nverts, (const double(*)[3])v, (const double(*)[2])uv,
                                              nt, (const int(*)[3])t, mi, name, c->err);
                    if (st) st = imp__wrap(c, node, st, "the object's mesh");
                }
                free(uv);
            } else
#endif
            {
                st = fs_world_add_mesh(c->w, R->poly, pr->nverts, (const double(*)[3])v, nt, (const int(*)[3])t, mi,
                                       name, c->err);
                if (st) st = imp__wrap(c, node, st, "the object's mesh");
            }
        }
        free(v);
        free(t);
        if (st) return st;
    }
    return FS_OK;
}

static fs_status imp__light(imp *c, int node)
{
    const fs_scene_node *n = &c->s->nodes[node];
    const fs_scene_light *l = &c->s->lights[n->light];
    if (strcmp(l->type, "point") != 0)
        return imp__fail(c, node, FS_ERR_VALUE, "a KHR_lights_punctual light of type \"%s\": expected \"point\" (spot "
                                                "and directional lights are not imported: a level has point lights)",
                         l->type);
    double x[3], local[3];
    int r;
    imp__node_point(n, x);
    fs_status st = imp__place(c, node, x, "the light", &r, local);
    if (st) return st;
    if (!(l->intensity >= 0) || !isfinite(l->intensity))
        return imp__fail(c, node, FS_ERR_VALUE, "light intensity %g, expected a finite number >= 0", l->intensity);
    /* glTF's inverse square, I / d^2, as the engine's I / (1 + falloff d^2) with falloff 1: the same far away,
     * without the pole at d = 0 */
    st = fs_world_add_light(c->w, c->rooms[r].poly, local, l->color, l->intensity, 1.0f, c->err);
    return st ? imp__wrap(c, node, st, "the light") : FS_OK;
}

static fs_status imp__start(imp *c, int node)
{
    const fs_scene_node *n = &c->s->nodes[node];
    if (n->camera >= 0 && !n->camera_perspective)
        return imp__fail(c, node, FS_ERR_VALUE, "an orthographic camera: expected a perspective camera (or an empty "
                                                "node named start)");
    double x[3], local[3], fwd[3] = { 0, 0, -1 }, upg[3] = { 0, 1, 0 }, view[3], up[3];
    int r;
    imp__node_point(n, x);
    fs_status st = imp__place(c, node, x, "the player start", &r, local);
    if (st) return st;
    imp__node_dir(n, fwd, view);
    imp__node_dir(n, upg, up);
    double lv = fs_v3_len(view), lu = fs_v3_len(up);
    if (!(lv > 1e-9) || !(lu > 1e-9)) return imp__fail(c, node, FS_ERR_GEOMETRY, "the start's transform is singular");
    for (int k = 0; k < 3; k++) {
        view[k] /= lv;
        up[k] /= lu;
    }
    fs_camera *cam = &c->w->camera;
    cam->polytope = c->rooms[r].poly;
    memcpy(cam->pos, local, sizeof local);
    memcpy(cam->view, view, sizeof view);
    memcpy(cam->up, up, sizeof up);
    if (n->camera >= 0) {
        if (!(n->camera_yfov_deg > 0 && n->camera_yfov_deg < 179))
            return imp__fail(c, node, FS_ERR_VALUE, "camera yfov %g degrees, expected (0, 179)", n->camera_yfov_deg);
        cam->fov_deg = n->camera_yfov_deg;
    }
    return FS_OK;
}

/* ---------------------------------------------------------------- doors */

/* Every (room, facet) whose face holds the whole polygon pts (level coordinates); the nearest face
 * plane otherwise. */
static int imp__faces_of(const imp *c, const double (*pts)[3], int np, imp_side *out, int cap, double *near_d,
                         int *near_room, int *near_facet)
{
    int k = 0;
    *near_d = INFINITY;
    *near_room = *near_facet = -1;
    for (int r = 0; r < c->nrooms; r++) {
        const fs_polytope *P = &c->w->polytopes[c->rooms[r].poly];
        double tol = c->rooms[r].tol;
        for (int f = 0; f < P->nfacets; f++) {
            double worst = 0;
            bool inside = true;
            for (int i = 0; i < np; i++) {
                double q[3];
                fs_v3_sub(pts[i], c->rooms[r].origin, q);
                double h = fabs(fs_v3_dot(P->facets[f].normal, q) - P->facets[f].offset);
                if (h > worst) worst = h;
                inside &= fs_polytope_sdist(P, q) <= tol;
            }
            if (worst <= tol && inside) {
                if (k < cap) {
                    out[k].room = r;
                    out[k].facet = f;
                }
                k++;
            } else if (worst < *near_d) {
                *near_d = worst;
                *near_room = r;
                *near_facet = f;
            }
        }
    }
    return k;
}

static void imp__facet_name(const fs_world *w, int poly, int f, char *out, size_t cap)
{
    static const char *const nm[6] = { "-x", "+x", "-y", "+y", "-z", "+z" };
    if (w->polytopes[poly].is_box && f < 6) snprintf(out, cap, "%s", nm[f]);
    else snprintf(out, cap, "facet %d", f);
}

/* The door polygon of a node: its distinct points, convex and planar, in hull order. */
static fs_status imp__door_polygon(imp *c, int node, double (*pts)[3], int *np_out)
{
    const fs_scene_node *n = &c->s->nodes[node];
    if (n->nprims == 0) return imp__fail(c, node, FS_ERR_VALUE, "a door node without a mesh: expected a quad");
    double raw[64][3];
    /* welding at 1e-5 of the quad's own size */
    double lo[3] = { INFINITY, INFINITY, INFINITY }, hi[3] = { -INFINITY, -INFINITY, -INFINITY };
    for (int p = n->first_prim; p < n->first_prim + n->nprims; p++)
        for (int v = 0; v < c->s->prims[p].nverts; v++) {
            double q[3];
            imp__conv(c->s->prims[p].pos[v], q);
            for (int k = 0; k < 3; k++) {
                if (q[k] < lo[k]) lo[k] = q[k];
                if (q[k] > hi[k]) hi[k] = q[k];
            }
        }
    double size = fs_v3_dist(lo, hi), tol = 1e-5 * (size > 1 ? size : 1);
    int np = imp__weld(c->s, n, tol, raw, 64, NULL);
    if (np < 0 || np > FS_MAX_PATCH_VERTS)
        return imp__fail(c, node, FS_ERR_LIMIT, "a door polygon with over FS_MAX_PATCH_VERTS (%d) corners",
                         FS_MAX_PATCH_VERTS);
    if (np < 3) return imp__fail(c, node, FS_ERR_VALUE, "a door with %d distinct corners: expected a quad", np);
    double nrm[3] = { 0, 0, 0 };
    for (int i = 1; i + 1 < np && fs_v3_len(nrm) <= tol * tol; i++) {
        double e1[3], e2[3];
        fs_v3_sub(raw[i], raw[0], e1);
        fs_v3_sub(raw[i + 1], raw[0], e2);
        fs_v3_cross(e1, e2, nrm);
    }
    double l = fs_v3_len(nrm);
    if (l <= tol * tol) return imp__fail(c, node, FS_ERR_GEOMETRY, "the door's corners are collinear: expected a quad");
    for (int k = 0; k < 3; k++) nrm[k] /= l;
    for (int i = 0; i < np; i++) {
        double d[3];
        fs_v3_sub(raw[i], raw[0], d);
        if (fabs(fs_v3_dot(d, nrm)) > tol)
            return imp__fail(c, node, FS_ERR_GEOMETRY, "the door's corners are not in one plane (corner (%g, %g, %g) is "
                                                       "%g off): expected a flat quad",
                             raw[i][0], raw[i][1], raw[i][2], fabs(fs_v3_dot(d, nrm)));
    }
    int ids[FS_MAX_PATCH_VERTS], hull[FS_MAX_PATCH_VERTS];
    for (int i = 0; i < np; i++) ids[i] = i;
    int h = imp__hull((const double(*)[3])raw, ids, np, nrm, tol, hull);
    if (h != np)
        return imp__fail(c, node, FS_ERR_GEOMETRY, "the door's %d corners are not a convex polygon (%d of them are on "
                                                   "its convex hull): expected a quad",
                         np, h < 0 ? 0 : h);
    for (int i = 0; i < np; i++) memcpy(pts[i], raw[hull[i]], sizeof pts[i]);
    *np_out = np;
    return FS_OK;
}

/* The patch on (room, facet) in room coordinates, in the order of docs/import.md that makes turn 0 the
 * "upright" gluing: with t the direction of travel (a's outward normal, b's inward one), the first edge
 * is the bottom edge running along e, where e x up = t (floors and ceilings: e along +x), starting at its
 * low end, then counter-clockwise in (e, u = t x e). Corners within tolerance of a facet vertex take its
 * exact coordinates. */
static void imp__patch(const imp *c, const imp_side *sd, bool side_b, const double (*pts)[3], int np, double out[][3])
{
    const imp_room *R = &c->rooms[sd->room];
    const fs_polytope *P = &c->w->polytopes[R->poly];
    const fs_facet *F = &P->facets[sd->facet];
    double q[FS_MAX_PATCH_VERTS][3];
    for (int i = 0; i < np; i++) {
        fs_v3_sub(pts[i], R->origin, q[i]);
        double h = fs_v3_dot(F->normal, q[i]) - F->offset; /* onto the plane */
        for (int k = 0; k < 3; k++) q[i][k] -= h * F->normal[k];
        for (int j = 0; j < F->nverts; j++)
            if (fs_v3_dist(q[i], P->verts[F->verts[j]]) <= R->tol) memcpy(q[i], P->verts[F->verts[j]], sizeof q[i]);
    }
    double t[3], e[3], u[3];
    for (int k = 0; k < 3; k++) t[k] = side_b ? -F->normal[k] : F->normal[k];
    if (fabs(t[2]) < 0.7) { /* a wall: e = up x t, horizontal */
        double up[3] = { 0, 0, 1 };
        fs_v3_cross(up, t, e);
    } else { /* a floor or ceiling: +x in the plane */
        double x[3] = { 1, 0, 0 };
        double d = fs_v3_dot(x, t);
        for (int k = 0; k < 3; k++) e[k] = x[k] - d * t[k];
    }
    double el = fs_v3_len(e);
    for (int k = 0; k < 3; k++) e[k] /= el;
    fs_v3_cross(t, e, u);
    double ce[FS_MAX_PATCH_VERTS], cu[FS_MAX_PATCH_VERTS], area = 0;
    for (int i = 0; i < np; i++) {
        ce[i] = fs_v3_dot(q[i], e);
        cu[i] = fs_v3_dot(q[i], u);
    }
    for (int i = 0; i < np; i++) {
        int j = (i + 1) % np;
        area += ce[i] * cu[j] - ce[j] * cu[i];
    }
    int start = 0;
    for (int i = 1; i < np; i++)
        if (cu[i] < cu[start] - R->tol || (fabs(cu[i] - cu[start]) <= R->tol && ce[i] < ce[start])) start = i;
    for (int j = 0; j < np; j++) {
        int i = area < 0 ? (start - j + np) % np : (start + j) % np;
        memcpy(out[j], q[i], sizeof out[j]);
    }
}

typedef struct imp_door_node {
    int node;
    char name[64];
    bool has_turn, mirror;
    double turn;
    int np;
    double pts[FS_MAX_PATCH_VERTS][3];
    imp_side faces[3];
    int nfaces;
    bool done;
} imp_door_node;

static fs_status imp__make_door(imp *c, const imp_door_node *da, imp_side sa, const imp_door_node *db, imp_side sb,
                                bool has_turn, double turn, bool mirror)
{
    double pa[FS_MAX_PATCH_VERTS][3], pb[FS_MAX_PATCH_VERTS][3];
    imp__patch(c, &sa, false, (const double(*)[3])da->pts, da->np, pa);
    imp__patch(c, &sb, true, (const double(*)[3])db->pts, db->np, pb);
    int A = c->rooms[sa.room].poly, B = c->rooms[sb.room].poly;
    char fa[32], fb[32];
    imp__facet_name(c->w, A, sa.facet, fa, sizeof fa);
    imp__facet_name(c->w, B, sb.facet, fb, sizeof fb);
    if (da->np != db->np)
        return imp__fail(c, db->node, FS_ERR_GEOMETRY, "door \"%s\": this quad has %d corners and node \"%.60s\" %d: "
                                                       "expected congruent quads",
                         db->name, db->np, c->s->nodes[da->node].name, da->np);
    level_door_spec spec = { .m = 3, .A = &c->w->polytopes[A], .B = &c->w->polytopes[B], .fa = sa.facet, .fb = sb.facet, .np = da->np, .pa = (const double(*)[3])pa, .pb = (const double(*)[3])pb, .has_map = false, .map = NULL, .has_turn = has_turn, .turn = turn, .mirror = mirror };
    int map[FS_MAX_PATCH_VERTS];
    char msg[700];
    fs_status st = level_door_resolve(&spec, map, msg, sizeof msg);
    if (st)
        return imp__fail(c, db->node, st, "door \"%s\" from room \"%s\" %s to room \"%s\" %s (nodes \"%.60s\" and "
                                          "\"%.60s\"): %s (turn and mirror go in the name, door.%s.turn90.mirror, or in extras)",
                         db->name, c->w->polytopes[A].name, fa, c->w->polytopes[B].name, fb,
                         c->s->nodes[da->node].name, c->s->nodes[db->node].name, msg, db->name);
    st = fs_world_add_door(c->w, A, sa.facet, da->np, (const double(*)[3])pa, B, sb.facet, db->np,
                           (const double(*)[3])pb, map, NULL, c->err);
    if (st) {
        char inner[768];
        snprintf(inner, sizeof inner, "%s", c->err->msg);
        return imp__fail(c, db->node, st, "door \"%s\" from room \"%s\" %s to room \"%s\" %s (nodes \"%.60s\" and "
                                          "\"%.60s\"): %s",
                         db->name, c->w->polytopes[A].name, fa, c->w->polytopes[B].name, fb,
                         c->s->nodes[da->node].name, c->s->nodes[db->node].name, inner);
    }
    return FS_OK;
}

static fs_status imp__doors(imp *c)
{
    const fs_scene *s = c->s;
    int nd = 0;
    for (int i = 0; i < s->nnodes; i++) nd += c->kind[i] == KIND_DOOR;
    imp_door_node *dn = calloc((size_t)(nd ? nd : 1), sizeof *dn);
    if (!dn) return fs_error_set(c->err, FS_ERR_NOMEM, "out of memory");
    fs_status st = FS_OK;
    int k = 0;
    for (int i = 0; i < s->nnodes && !st; i++) {
        if (c->kind[i] != KIND_DOOR) continue;
        imp_door_node *d = &dn[k++];
        d->node = i;
        if ((st = imp__door_name(c, i, d->name, sizeof d->name, &d->has_turn, &d->turn, &d->mirror))) break;
        const fs_scene_node *n = &s->nodes[i];
        if (n->has_turn) {
            if (d->has_turn && d->turn != n->turn) {
                st = imp__fail(c, i, FS_ERR_VALUE, "turn %g in the name and %g in extras: expected one, or both the same",
                               d->turn, n->turn);
                break;
            }
            d->has_turn = true;
            d->turn = n->turn;
        }
        if (n->has_mirror) d->mirror = d->mirror || n->mirror;
        if ((st = imp__door_polygon(c, i, d->pts, &d->np))) break;
        double near_d;
        int nr, nf;
        d->nfaces = imp__faces_of(c, (const double(*)[3])d->pts, d->np, d->faces, 3, &near_d, &nr, &nf);
        if (d->nfaces == 0) {
            char fname[32] = "";
            if (nr >= 0) imp__facet_name(c->w, c->rooms[nr].poly, nf, fname, sizeof fname);
            st = nr < 0 ? imp__fail(c, i, FS_ERR_GEOMETRY, "a door quad, but there are no rooms")
                        : imp__fail(c, i, FS_ERR_GEOMETRY, "a door quad not on a room face: expected its %d corners on "
                                                           "a face of a room and inside it; the nearest face plane is room \"%s\" %s, %g away "
                                                           "(or the quad reaches past that face)",
                                    d->np,
                                    c->w->polytopes[c->rooms[nr].poly].name, fname, near_d);
        } else if (d->nfaces > 2) {
            st = imp__fail(c, i, FS_ERR_GEOMETRY, "a door quad on %d room faces at once: expected one face (or the "
                                                  "shared wall of two rooms)",
                           d->nfaces);
        }
    }
    for (int i = 0; i < nd && !st; i++) {
        imp_door_node *d = &dn[i];
        if (d->done) continue;
        int mate = -1, count = 1;
        for (int j = i + 1; j < nd; j++)
            if (strcmp(dn[j].name, d->name) == 0) {
                if (mate < 0) mate = j;
                count++;
            }
        if (count > 2) {
            int third = -1;
            for (int j = mate + 1; j < nd && third < 0; j++)
                if (strcmp(dn[j].name, d->name) == 0) third = j;
            st = imp__fail(c, dn[third].node, FS_ERR_VALUE, "a third quad of door \"%s\" (the others: nodes \"%.60s\" and "
                                                            "\"%.60s\"): expected two quads per door name",
                           d->name, s->nodes[d->node].name,
                           s->nodes[dn[mate].node].name);
            break;
        }
        if (mate < 0) {
            if (d->nfaces == 2) { /* one quad on the wall two rooms share */
                st = imp__make_door(c, d, d->faces[0], d, d->faces[1], d->has_turn, d->turn, d->mirror);
                d->done = true;
                continue;
            }
            st = imp__fail(c, d->node, FS_ERR_VALUE, "door \"%s\" is unpaired: expected a second quad named door.%s "
                                                     "(e.g. door.%s.b) on a face of another room or of the same room, or this quad on a wall two "
                                                     "rooms share",
                           d->name, d->name, d->name);
            break;
        }
        imp_door_node *e = &dn[mate];
        for (int q = 0; q < 2 && !st; q++) {
            imp_door_node *x = q ? e : d;
            if (x->nfaces == 2)
                st = imp__fail(c, x->node, FS_ERR_GEOMETRY, "a quad of door \"%s\" on the wall that rooms \"%s\" and "
                                                            "\"%s\" share: a door on a shared wall is one quad alone, this name has two",
                               x->name, c->w->polytopes[c->rooms[x->faces[0].room].poly].name,
                               c->w->polytopes[c->rooms[x->faces[1].room].poly].name);
        }
        if (st) break;
        if (d->has_turn && e->has_turn && d->turn != e->turn) {
            st = imp__fail(c, e->node, FS_ERR_VALUE, "turn %g here and %g on node \"%.60s\" of the same door: expected "
                                                     "one turn (on either quad) or the same",
                           e->turn, d->turn, s->nodes[d->node].name);
            break;
        }
        if (d->faces[0].room == e->faces[0].room && d->faces[0].facet == e->faces[0].facet) {
            /* allowed by the world if the patches do not overlap; it reports that */
        }
        st = imp__make_door(c, d, d->faces[0], e, e->faces[0], d->has_turn || e->has_turn,
                            d->has_turn ? d->turn : e->turn, d->mirror || e->mirror);
        d->done = e->done = true;
    }
    free(dn);
    return st;
}

/* ---------------------------------------------------------------- the scene */

static fs_status imp__run(imp *c)
{
    const fs_scene *s = c->s;
    fs_status st = FS_OK;
    /* kinds, parents first (the scene lists parents before children) */
    for (int i = 0; i < s->nnodes; i++) {
        const fs_scene_node *n = &s->nodes[i];
        int k = imp__classify(n);
        int par = n->parent;
        c->room_of[i] = par >= 0 ? c->room_of[par] : -1;
        if (k == KIND_NONE) {
            bool in_room = false;
            for (int a = par; a >= 0 && !in_room; a = s->nodes[a].parent)
                in_room = c->kind[a] == KIND_ROOM || c->kind[a] == KIND_OBJECT;
            if (in_room) k = n->nprims > 0 ? KIND_OBJECT : KIND_GROUP;
            else if (n->nprims > 0)
                return imp__fail(c, i, FS_ERR_VALUE, "a mesh with an unknown name prefix: expected room.<name>, "
                                                     "door.<name> or start, or the node below a room node (an object); found \"%.60s\"",
                                 n->name);
            else k = KIND_GROUP; /* an empty that groups others: its children are read as if at the top */
        }
        c->kind[i] = k;
    }
    for (int i = 0; i < s->nnodes && !st; i++)
        if (c->kind[i] == KIND_ROOM) {
            if ((st = imp__room(c, i))) return st;
            /* the room index is known only now: give it to the subtree (children come after) */
            for (int j = i + 1; j < s->nnodes; j++) {
                int a = s->nodes[j].parent;
                while (a >= 0 && a != i) a = s->nodes[a].parent;
                if (a == i) c->room_of[j] = c->nrooms - 1;
            }
        }
    if (c->nrooms == 0)
        return imp__set(c, "$.nodes", FS_ERR_VALUE, "no rooms: expected at least one node named room.<name> with a box "
                                                    "or convex mesh (docs/import.md)");
    int start = -1;
    for (int i = 0; i < s->nnodes; i++) {
        if (c->kind[i] == KIND_START) {
            if (start >= 0)
                return imp__fail(c, i, FS_ERR_VALUE, "a second player start (the first is node \"%.60s\"): expected one "
                                                     "camera node or node named start",
                                 s->nodes[start].name);
            start = i;
        }
        if (c->kind[i] == KIND_ROOM && s->nodes[i].camera >= 0)
            return imp__fail(c, i, FS_ERR_VALUE, "a room node with a camera: put the camera on a node of its own");
    }
    if (start < 0)
        return imp__set(c, "$.nodes", FS_ERR_VALUE, "no player start: expected a node with a perspective camera or a "
                                                    "node named start inside a room");
    for (int i = 0; i < s->nnodes && !st; i++)
        if (c->kind[i] == KIND_OBJECT) st = imp__object(c, i);
    for (int i = 0; i < s->nnodes && !st; i++)
        if (c->kind[i] == KIND_LIGHT) st = imp__light(c, i);
    if (st) return st;
    if ((st = imp__doors(c))) return st;
    if ((st = imp__start(c, start))) return st;
    st = fs_world_finalize(c->w, c->err);
    if (st) {
        char inner[768];
        snprintf(inner, sizeof inner, "%s", c->err->msg);
        char msg[900];
        snprintf(msg, sizeof msg, "the imported level does not hold together: %s", inner);
        return imp__set(c, "", st, msg);
    }
    return FS_OK;
}

fs_status fs_import_scene(const char *path, const fs_import_options *opt, fs_world **out, fs_error *err)
{
    fs_error local;
    if (!err) err = &local;
    memset(err, 0, sizeof *err);
    if (out) *out = NULL;
    if (!path || !out) return fs_error_set(err, FS_ERR_INTERNAL, "fs_import_scene: NULL argument");
    /* the content root: --content, else the marker rule (fs_io.h), as for a level's mesh files */
    char root[FS_IO_PATH_MAX];
    fs_status st = fs_io_content_root(path, opt ? opt->content_dir : NULL, root, err);
    if (st) return st;
    fs_scene s;
    st = fs_asset_load_scene(path, root, &s, err);
    if (st) return st;
    imp c;
    memset(&c, 0, sizeof c);
    c.s = &s;
    c.err = err;
    c.file = path;
    c.no_textures = opt && opt->no_textures;
    c.default_mat = -1;
    c.w = fs_world_create(3);
    c.kind = calloc((size_t)s.nnodes + 1, sizeof *c.kind);
    c.room_of = calloc((size_t)s.nnodes + 1, sizeof *c.room_of);
    c.mat_of = malloc(((size_t)s.nmaterials + 1) * sizeof *c.mat_of);
    c.rooms = calloc((size_t)s.nnodes + 1, sizeof *c.rooms);
    c.tex_of = malloc((2 * (size_t)s.nimages + 1) * sizeof *c.tex_of);
    c.level_path = opt ? opt->level_path : NULL;
    c.force = opt && opt->force;
    if (!c.w || !c.kind || !c.room_of || !c.mat_of || !c.rooms || !c.tex_of) {
        st = fs_error_set(err, FS_ERR_NOMEM, "out of memory importing the scene");
    } else {
        for (int i = 0; i < s.nmaterials; i++) c.mat_of[i] = -1;
        for (int i = 0; i < 2 * s.nimages; i++) c.tex_of[i] = -1;
        const char *base = strrchr(path, '/');
        snprintf(c.w->name, sizeof c.w->name, "imported from %.100s", base ? base + 1 : path);
        st = imp__run(&c);
    }
    free(c.kind);
    free(c.room_of);
    free(c.mat_of);
    free(c.rooms);
    free(c.tex_of);
    fs_scene_free(&s);
    if (st) {
        fs_import_remove_textures(c.w); /* no half-written output */
        fs_world_destroy(c.w);
        return st;
    }
    *out = c.w;
    return FS_OK;
}

void fs_import_remove_textures(const fs_world *w)
{
#if IMP_HAS_TEXTURES
    for (int i = 0; w && i < w->ntextures; i++) unlink(w->textures[i].path);
#else
    (void)w;
#endif
}

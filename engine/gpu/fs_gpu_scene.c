/* fs_gpu_scene.c - a world as GPU arrays (shaders/fs_gpu_types.h) and the per-frame trace pass.
 * Only the intrinsic model is used: facet planes, door patches as edge planes plus the gluing
 * isometry fs_door.xform, objects, materials and lights in local coordinates. Poses are ignored,
 * so levels without n-D poses render. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_gpu_local.h"
#include "fs_light.h"
#include "fs_light_tree.h"
#include "fs_vec3.h"

static fs_gpu_vec4 v4(double x, double y, double z, double w)
{
    return (fs_gpu_vec4){ (float)x, (float)y, (float)z, (float)w };
}

static fs_gpu_vec4 v4a(const double *a, double w) { return v4(a[0], a[1], a[2], w); }
static fs_gpu_vec4 v4f(const float *a, float w) { return (fs_gpu_vec4){ a[0], a[1], a[2], w }; }

/* Is the patch the whole facet (same vertex set)? Then the GPU skips the containment test, which
 * keeps whole-facet gluings watertight in float32 along the facet's edges and corners. */
static bool patch_is_whole_facet(const fs_polytope *p, const fs_facet *f, const fs_door *d)
{
    if (d->npatch != f->nverts) return false;
    for (int i = 0; i < d->npatch; i++) {
        bool found = false;
        for (int j = 0; j < f->nverts && !found; j++) {
            double e[3];
            fs_v3_sub(d->patch[i], p->verts[f->verts[j]], e);
            found = sqrt(fs_v3_dot(e, e)) < 1e-9;
        }
        if (!found) return false;
    }
    return true;
}

/* Outward in-plane edge planes of a convex patch on a facet with normal n (m = 3), or the two end
 * caps of a segment (m = 2). Returns the count written (<= FS_MAX_PATCH_VERTS). */
static int patch_edges(int m, const fs_door *d, const double n[3], fs_gpu_edge *out)
{
    int k = 0;
    if (m == 2) {
        double e[3];
        fs_v3_sub(d->patch[1], d->patch[0], e);
        double len = sqrt(fs_v3_dot(e, e));
        if (len <= 0) return 0;
        for (int i = 0; i < 3; i++) e[i] /= len;
        out[k++].plane = v4(e[0], e[1], e[2], fs_v3_dot(e, d->patch[1]));
        out[k++].plane = v4(-e[0], -e[1], -e[2], -fs_v3_dot(e, d->patch[0]));
        return k;
    }
    double c[3] = { 0, 0, 0 };
    for (int i = 0; i < d->npatch; i++)
        for (int j = 0; j < 3; j++) c[j] += d->patch[i][j] / d->npatch;
    for (int i = 0; i < d->npatch; i++) {
        const double *a = d->patch[i], *b = d->patch[(i + 1) % d->npatch];
        double e[3], en[3], ca[3];
        fs_v3_sub(b, a, e);
        fs_v3_cross(e, n, en);
        double len = sqrt(fs_v3_dot(en, en));
        if (len < 1e-12) continue;
        for (int j = 0; j < 3; j++) en[j] /= len;
        fs_v3_sub(c, a, ca);
        if (fs_v3_dot(en, ca) > 0)
            for (int j = 0; j < 3; j++) en[j] = -en[j];
        out[k++].plane = v4(en[0], en[1], en[2], fs_v3_dot(en, a));
    }
    return k;
}

/* Box facets in the canonical order (fs_world.h)? The slab exit relies on it. */
static bool canonical_box(int m, const fs_polytope *p)
{
    if (!p->is_box || p->nfacets != 2 * m) return false;
    for (int f = 0; f < p->nfacets; f++) {
        int axis = f / 2;
        double want = (f & 1) ? 1.0 : -1.0;
        for (int j = 0; j < 3; j++) {
            double e = (j == axis ? want : 0.0) - p->facets[f].normal[j];
            if (fabs(e) > 1e-9) return false;
        }
        double off = (f & 1) ? p->box_size[axis] : 0.0;
        if (fabs(p->facets[f].offset - off) > 1e-9) return false;
    }
    return true;
}

/* A piece of a cut room (a world with cut faces): a box [lo, hi] in the room's coordinates, its
 * facets in the canonical order (as concat's box cuts make them), so that the walk leaves it by
 * slabs as a box room. Only in cut worlds: a level's own polytopes keep the walk they had (the
 * facet-plane exit rounds differently, and a speed-up must not change a picture). */
static bool offset_box(int m, const fs_polytope *p, double lo[3], double hi[3])
{
    if (p->nfacets != 2 * m) return false;
    lo[2] = hi[2] = 0;
    for (int f = 0; f < p->nfacets; f++) {
        int axis = f / 2;
        double want = (f & 1) ? 1.0 : -1.0;
        for (int j = 0; j < 3; j++)
            if (fabs((j == axis ? want : 0.0) - p->facets[f].normal[j]) > 1e-12) return false;
        if (f & 1) hi[axis] = p->facets[f].offset;
        else lo[axis] = -p->facets[f].offset;
    }
    for (int k = 0; k < m; k++)
        if (!(hi[k] > lo[k])) return false;
    return true;
}

void fs_gpu_host_scene_free(fs_gpu_host_scene *s)
{
#define FS_FREE(NAME, index, KIND, T, name) free(s->name);
    FS_GPU_SCENE_ARRAYS(FS_FREE)
#undef FS_FREE
    free(s->tri_src);
    free(s->obj_tri_delta);
    memset(s, 0, sizeof *s);
}

/* The culling cone of one path (fs_gpu_path_cone, docs/lighting.md "Culling by the window"): the
 * planes through the unfolded light `apex` and the edges of the window win[0..n) (m = 3; m = 2: the
 * lines through the apex and the segment's two ends), oriented to hold the window's centroid. More
 * edges than FS_GPU_CONE_PLANES: the longest edges' planes are kept (a larger cone, still a
 * necessary test). No planes (always passed) when there is no window or when the light is nearer
 * than 0.25 to the path's first door: the test's angular tolerance FS_GPU_CONE_TOL must cover what
 * the float32 shadow ray lets through beside the window, seen from the light: the patch tolerance
 * (1e-5) and the rounding of the exit points after a few crossings (about 1e-5 more), at a door at
 * least first_reach away: 2e-5 / 0.25 = 8e-5, under the 2e-4 of FS_GPU_CONE_TOL. */
/* Length (m = 2) or area of a convex polygon. */
static double poly_measure(int m, const double (*v)[3], int n)
{
    if (m == 2) return n == 2 ? sqrt((v[1][0] - v[0][0]) * (v[1][0] - v[0][0]) + (v[1][1] - v[0][1]) * (v[1][1] - v[0][1])) : 0.0;
    double a[3] = { 0, 0, 0 };
    for (int i = 1; i + 1 < n; i++) {
        double e1[3], e2[3];
        for (int k = 0; k < 3; k++) {
            e1[k] = v[i][k] - v[0][k];
            e2[k] = v[i + 1][k] - v[0][k];
        }
        a[0] += e1[1] * e2[2] - e1[2] * e2[1];
        a[1] += e1[2] * e2[0] - e1[0] * e2[2];
        a[2] += e1[0] * e2[1] - e1[1] * e2[0];
    }
    return 0.5 * sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

/* patch: the path's last door's patch in its polytope (the window's polygon before clipping). A
 * window that is the whole patch adds nothing to the first window (the cone over the patch is what
 * the first window tests), so such a path gets no planes either: the shader then reads one zero
 * plane instead of the cone (every 2-door path of the lattice at 37 paths). */
static fs_gpu_path_cone path_cone(int m, const double apex[3], double (*win)[3], int n, double first_reach,
                                  const double (*patch)[3], int npatch)
{
    fs_gpu_path_cone pc;
    memset(&pc, 0, sizeof pc);
    if (n < (m == 2 ? 2 : 3) || n > FS_LIGHT_MAX_WINDOW_VERTS || !(first_reach >= 0.25)) return pc;
    if (patch && poly_measure(m, (const double(*)[3])win, n) >= (1.0 - 1e-9) * poly_measure(m, patch, npatch)) return pc;
    double c[3] = { 0, 0, 0 };
    for (int i = 0; i < n; i++)
        for (int k = 0; k < 3; k++) c[k] += win[i][k] / n;
    double pl[FS_LIGHT_MAX_WINDOW_VERTS][4], len[FS_LIGHT_MAX_WINDOW_VERTS];
    int np = 0;
    int nedges = m == 2 ? 2 : n;
    for (int i = 0; i < nedges; i++) {
        double a[3], b[3], nrm[3];
        for (int k = 0; k < 3; k++) {
            a[k] = win[i][k] - apex[k];
            b[k] = win[(i + 1) % n][k] - apex[k];
        }
        if (m == 2) {
            nrm[0] = -a[1];
            nrm[1] = a[0];
            nrm[2] = 0;
            len[np] = 1.0;
        } else {
            nrm[0] = a[1] * b[2] - a[2] * b[1];
            nrm[1] = a[2] * b[0] - a[0] * b[2];
            nrm[2] = a[0] * b[1] - a[1] * b[0];
            len[np] = sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
        }
        double nl = sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
        /* a zero-length edge (a clip plane through a vertex leaves a duplicate) bounds nothing */
        if (!(nl > 1e-12 * (a[0] * a[0] + a[1] * a[1] + a[2] * a[2] + 1e-300))) continue;
        double off = 0;
        for (int k = 0; k < 3; k++) {
            nrm[k] /= nl;
            off += nrm[k] * (c[k] - apex[k]);
        }
        double sg = off < 0 ? -1.0 : 1.0;
        for (int k = 0; k < 3; k++) pl[np][k] = sg * nrm[k];
        pl[np][3] = -(pl[np][0] * apex[0] + pl[np][1] * apex[1] + pl[np][2] * apex[2]);
        np++;
    }
    fs_gpu_vec4 *out[FS_GPU_CONE_PLANES] = { &pc.p0, &pc.p1, &pc.p2, &pc.p3, &pc.p4, &pc.p5 };
    for (int j = 0; j < FS_GPU_CONE_PLANES && np > 0; j++) {
        int best = 0;
        for (int i = 1; i < np; i++)
            if (len[i] > len[best]) best = i;
        *out[j] = (fs_gpu_vec4){ (float)pl[best][0], (float)pl[best][1], (float)pl[best][2], (float)pl[best][3] };
        pl[best][0] = pl[np - 1][0];
        pl[best][1] = pl[np - 1][1];
        pl[best][2] = pl[np - 1][2];
        pl[best][3] = pl[np - 1][3];
        len[best] = len[np - 1];
        np--;
    }
    return pc;
}

/* float32 bounds rounded outwards (so that the packed node still holds what the double one did). */
static float f32_down(double x)
{
    float f = (float)x;
    return (double)f > x ? nextafterf(f, -INFINITY) : f;
}
static float f32_up(double x)
{
    float f = (float)x;
    return (double)f < x ? nextafterf(f, INFINITY) : f;
}

/* The light trees (fs_gpu_light_node, docs/lighting.md "The light tree") of the polytopes with more
 * than FS_GPU_LIGHT_EXACT_MAX paths, one node per path slot (range-local indices). */
static fs_status build_light_trees(const fs_world *w, const fs_light_paths *lp, fs_gpu_host_scene *s, fs_error *err)
{
    s->nlight_nodes = s->npaths;
    s->light_nodes = calloc((size_t)s->nlight_nodes + 1, sizeof *s->light_nodes);
    int mx = 0;
    for (int p = 0; p < lp->npolytopes; p++)
        if (lp->poly_count[p] > mx) mx = lp->poly_count[p];
    fs_light_tree_node *nodes = mx > FS_GPU_LIGHT_EXACT_MAX ? malloc(sizeof *nodes * (size_t)mx) : NULL;
    if (!s->light_nodes || (mx > FS_GPU_LIGHT_EXACT_MAX && !nodes)) {
        free(nodes);
        return fs_error_set(err, FS_ERR_NOMEM, "fs_gpu: out of memory (light tree)");
    }
    for (int p = 0; p < lp->npolytopes; p++) {
        int n = lp->poly_count[p];
        if (n <= FS_GPU_LIGHT_EXACT_MAX) continue;
        fs_status st = fs_light_tree_build(w, lp, p, nodes, NULL, err);
        if (st != FS_OK) {
            free(nodes);
            return st;
        }
        for (int j = 0; j < n - 1; j++) {
            const fs_light_tree_node *a = &nodes[j];
            uint32_t c[2];
            for (int i = 0; i < 2; i++) c[i] = a->child[i] >= 0 ? (uint32_t)a->child[i] : (FS_GPU_LNODE_LEAF | (uint32_t)(-a->child[i] - 1));
            fs_gpu_light_node *g = &s->light_nodes[lp->poly_first[p] + j];
            g->lo = (fs_gpu_vec4){ f32_down(a->lo[0]), f32_down(a->lo[1]), f32_down(a->lo[2]), f32_up(a->power) };
            g->hi = (fs_gpu_vec4){ f32_up(a->hi[0]), f32_up(a->hi[1]), f32_up(a->hi[2]), f32_down(a->falloff) };
            float w0, w1;
            memcpy(&w0, &c[0], 4);
            memcpy(&w1, &c[1], 4);
            g->rlo = (fs_gpu_vec4){ f32_down(a->rlo[0]), f32_down(a->rlo[1]), f32_down(a->rlo[2]), w0 };
            g->rhi = (fs_gpu_vec4){ f32_up(a->rhi[0]), f32_up(a->rhi[1]), f32_up(a->rhi[2]), w1 };
        }
    }
    free(nodes);
    return FS_OK;
}

/* Light-ray paths (docs/lighting.md): the light subsystem's plain CPU paths packed into the shared
 * structs (the light position and reach as float, the shadow ray's walk doors in walk order). With the default config a
 * periodic level can exceed max_paths (FS_ERR_LIMIT): then the lights get their own budget,
 * max_crossings = 2 and min_attenuation = 1/256 (as fs_light_report, with a shorter reach: fewer
 * unfolded copies to sum per pixel). */
static fs_status build_paths(const fs_world *w, const fs_light_config *cfg, fs_gpu_host_scene *s, fs_error *err)
{
    fs_light_paths *lp = NULL;
    fs_error e2 = { 0 };
    fs_status st = fs_light_paths_build(w, cfg, &lp, &e2);
    if (st == FS_ERR_LIMIT && !cfg) {
        fs_light_config c = fs_light_config_default();
        c.max_crossings = 2;
        c.min_attenuation = 1.0 / 256.0;
        st = fs_light_paths_build(w, &c, &lp, &e2);
    }
    if (st != FS_OK) return fs_error_set(err, st, "fs_gpu: light-ray paths: %s", e2.msg);
    s->npath_ranges = (uint32_t)w->npolytopes;
    s->npaths = (uint32_t)lp->npaths;
    s->nwalk_doors = (uint32_t)lp->ndoors;
    s->path_ranges = calloc((size_t)s->npath_ranges + 1, sizeof *s->path_ranges);
    s->paths = calloc((size_t)s->npaths + 1, sizeof *s->paths);
    s->walk_doors = calloc((size_t)s->nwalk_doors + 1, sizeof *s->walk_doors);
    s->npath_cones = s->npaths;
    s->path_cones = calloc((size_t)s->npath_cones + 1, sizeof *s->path_cones);
    double(*win)[3] = malloc(sizeof(double[3]) * FS_LIGHT_MAX_WINDOW_VERTS);
    if (!s->path_ranges || !s->paths || !s->walk_doors || !s->path_cones || !win) {
        free(win);
        fs_light_paths_destroy(lp);
        return fs_error_set(err, FS_ERR_NOMEM, "fs_gpu: out of memory (paths)");
    }
    for (int i = 0; i < w->npolytopes; i++)
        s->path_ranges[i] = (fs_gpu_path_range){ .first = (uint32_t)lp->poly_first[i], .count = (uint32_t)lp->poly_count[i] };
    /* With cut faces the window is the designed world's (fs_light_path_window takes each designed
     * door whole, every part of its group), and the shader has no first window there (the first exit
     * may be a cut face): every path with a window gets its planes, the whole patch's too, and the
     * shader tests them from the first door on. */
    bool cut_world = w->has_cut_doors;
    for (int i = 0; i < lp->npaths; i++) {
        const fs_light_path *q = &lp->paths[i];
        s->paths[i] = (fs_gpu_path){ .light_pos = v4a(q->light_pos, q->reach), .polytope = (uint32_t)q->polytope, .light = (uint32_t)q->light, .first_door = (uint32_t)q->first_door, .door_count = (uint32_t)q->door_count };
        /* the shadow ray walks back: it leaves the path's polytope through twin(d_k) first */
        for (int j = 0; j < q->door_count; j++) {
            uint32_t d = (uint32_t)w->doors[lp->doors[q->first_door + q->door_count - 1 - j]].twin;
            s->walk_doors[q->first_door + j] = (fs_gpu_walk_door){ .door = d, .facet = (uint32_t)w->doors[d].facet, .from = (uint32_t)w->doors[d].from };
        }
        double r1 = 0;
        int nv = fs_light_path_window(w, lp, i, win, FS_LIGHT_MAX_WINDOW_VERTS, &r1);
        const fs_door *last = q->door_count > 0 && !cut_world ? &w->doors[w->doors[lp->doors[q->first_door + q->door_count - 1]].twin] : NULL;
        s->path_cones[i] = path_cone(w->m, q->light_pos, win, nv, r1, last ? (const double(*)[3])last->patch : NULL,
                                     last ? last->npatch : 0);
    }
    free(win);
    st = build_light_trees(w, lp, s, err);
    fs_light_paths_destroy(lp);
    return st;
}

/* The shadow primitives (fs_gpu_types.h fs_gpu_prim), after the BVH build (which reorders the stored
 * triangles and sets the meshes' first_tri). A mesh goes through the triangle test of the primitive
 * loop only where hit_object tests its stored triangles one by one in its own coordinates: no
 * FS_GPU_FEAT_MESH_BVH in the scene and an identity instance; any other mesh is a slow entry, tested
 * by hit_object as before. A mesh without triangles hits nothing and gets no entry. */
/* The header's bounds of a block (fs_gpu_types.h fs_gpu_prim): the box bmin, bmax grown to hold
 * box or mesh bounds lo, hi, whose floats the shadow ray's slab test reads as they are (a slab test
 * is monotone in the box's planes, so a ray that hits lo, hi hits the union). */
static void prims__grow(float *bmin, float *bmax, const float *lo, const float *hi)
{
    for (int i = 0; i < 3; i++) {
        bmin[i] = fminf(bmin[i], lo[i]);
        bmax[i] = fmaxf(bmax[i], hi[i]);
    }
}

/* Without FS_GPU_FEAT_DOOR_MOVES: every polytope is a 3-D box (six facets) and every door on it glues it to
 * itself by a pure translation, one whole-facet door per facet at most, no cut face. The walk then
 * reads the room and its three exit doors once per ray (shaders/trace.comp walk). The linear part
 * must be exactly the identity, so that the direction's signs, and with them the exit facet of each
 * axis, never change along the ray. */
static bool self_shift_world(const fs_gpu_host_scene *s)
{
    if (s->npolytopes == 0) return false;
    for (uint32_t p = 0; p < s->npolytopes; p++) {
        const fs_gpu_polytope *pt = &s->polytopes[p];
        if (!(pt->flags & FS_GPU_POLY_BOX) || pt->nfacets != 6) return false;
        for (uint32_t f = pt->first_facet; f < pt->first_facet + pt->nfacets; f++) {
            const fs_gpu_facet *fc = &s->facets[f];
            if (fc->ndoors > 1) return false;
            for (uint32_t k = fc->first_door; k < fc->first_door + fc->ndoors; k++) {
                const fs_gpu_door *d = &s->doors[k];
                if (d->to != p || d->nedges != 0 || d->cut != 0) return false;
                if (d->row0.x != 1.0f || d->row0.y != 0.0f || d->row0.z != 0.0f || d->row1.x != 0.0f || d->row1.y != 1.0f ||
                    d->row1.z != 0.0f || d->row2.x != 0.0f || d->row2.y != 0.0f || d->row2.z != 1.0f)
                    return false;
            }
        }
    }
    return true;
}

static fs_status build_prims(fs_gpu_host_scene *s, const fs_world *w, fs_error *err)
{
    bool mesh_bvh = false;
    for (uint32_t i = 0; i < s->nobjects; i++)
        if (s->objects[i].kind == FS_GPU_OBJ_MESH && s->objects[i].ntris > FS_GPU_BVH_MESH_MIN) mesh_bvh = true;
    size_t n = s->npolytopes;
    for (uint32_t i = 0; i < s->nobjects; i++) n += s->objects[i].kind == FS_GPU_OBJ_MESH ? 1u + (size_t)s->objects[i].ntris : 1u;
    if (n >= FS_GPU_BVH_MAX_INDEX) return fs_error_set(err, FS_ERR_LIMIT, "fs_gpu: %zu shadow primitives (at most %d)", n, FS_GPU_BVH_MAX_INDEX - 1);
    s->prims = calloc(n + 1, sizeof *s->prims);
    if (!s->prims) return fs_error_set(err, FS_ERR_NOMEM, "fs_gpu: out of memory (shadow primitives)");
    uint32_t at = 0;
    for (uint32_t p = 0; p < s->npolytopes; p++) {
        fs_gpu_polytope *pt = &s->polytopes[p];
        uint32_t head = at++, nsimple = 0, nslow = 0;
        pt->first_prim = head;
        float bmin[3] = { INFINITY, INFINITY, INFINITY }, bmax[3] = { -INFINITY, -INFINITY, -INFINITY };
        /* The polytope's diameter bounds the distance from a shadow ray's origin to a sphere's centre
         * (the sphere margin below). */
        const fs_polytope *wp = &w->polytopes[p];
        double vlo[3] = { INFINITY, INFINITY, INFINITY }, vhi[3] = { -INFINITY, -INFINITY, -INFINITY };
        for (int v = 0; v < wp->nverts; v++)
            for (int i = 0; i < 3; i++) {
                vlo[i] = fmin(vlo[i], wp->verts[v][i]);
                vhi[i] = fmax(vhi[i], wp->verts[v][i]);
            }
        if (wp->is_box)
            for (int i = 0; i < 3; i++) {
                vlo[i] = fmin(vlo[i], 0.0);
                vhi[i] = fmax(vhi[i], wp->box_size[i]);
            }
        double diam = 0.0;
        for (int i = 0; i < 3; i++) diam += vhi[i] > vlo[i] ? (vhi[i] - vlo[i]) * (vhi[i] - vlo[i]) : 0.0;
        diam = sqrt(diam) + 1.0;
        for (int pass = 0; pass < 2; pass++)
            for (uint32_t k = 0; k < pt->nobjects; k++) {
                const fs_gpu_object *o = &s->objects[pt->first_object + k];
                bool mesh = o->kind == FS_GPU_OBJ_MESH;
                if (mesh && o->ntris == 0) continue;
                bool slow = mesh && (mesh_bvh || s->instances[pt->first_object + k].identity == 0);
                if (slow != (pass == 1)) continue;
                fs_gpu_prim *q = &s->prims[at++];
                if (slow) {
                    q->a = v4f(&o->a.x, (float)k);
                    q->b = v4f(&o->b.x, (float)o->ntris);
                    nslow++;
                    s->features |= FS_GPU_FEAT_PRIM_SLOW;
                    continue;
                }
                nsimple++;
                bool sphere = o->kind == FS_GPU_OBJ_SPHERE;
                q->a = sphere ? o->a : v4f(&o->a.x, (float)k);
                q->b = sphere ? (fs_gpu_vec4){ (float)k, 0, 0, 0 } : o->b;
                q->b.w = o->kind == FS_GPU_OBJ_BOX ? FS_GPU_PRIM_BOX : sphere ? FS_GPU_PRIM_SPHERE
                                                                              : FS_GPU_PRIM_GATE;
                if (sphere) {
                    /* hit_sphere's float discriminant lets through lines a little farther than the
                     * radius from the centre (rounding of |oc|^2 and b^2, |oc| < diam): a margin far
                     * above that error, rounded outwards. */
                    double r = fabs((double)o->a.w), R = r + 1e-3 + 1e-3 * r + 1e-5 * diam * diam / fmax(r, 1e-3);
                    float lo[3], hi[3];
                    for (int i = 0; i < 3; i++) {
                        const double c = i == 0 ? o->a.x : i == 1 ? o->a.y
                                                                  : o->a.z;
                        lo[i] = nextafterf((float)(c - R), -INFINITY);
                        hi[i] = nextafterf((float)(c + R), INFINITY);
                    }
                    prims__grow(bmin, bmax, lo, hi);
                } else {
                    prims__grow(bmin, bmax, &o->a.x, &o->b.x);
                }
                if (!mesh) continue;
                s->features |= FS_GPU_FEAT_PRIM_MESH;
                for (uint32_t j = 0; j < o->ntris; j++) {
                    const fs_gpu_tri *t = &s->tris[o->first_tri + j];
                    q = &s->prims[at++];
                    q->a = t->v0;
                    q->b = t->e1;
                    q->c = t->e2;
                    q->a.w = (float)j;
                    q->b.w = FS_GPU_PRIM_TRI;
                    q->c.w = j + 1 == o->ntris ? 1.0f : 0.0f;
                    nsimple++;
                }
            }
        s->prims[head].a.x = (float)nsimple;
        s->prims[head].a.y = (float)nslow;
        if (nsimple > 0) {
            s->prims[head].b = (fs_gpu_vec4){ bmin[0], bmin[1], bmin[2], 1.0f };
            s->prims[head].c = (fs_gpu_vec4){ bmax[0], bmax[1], bmax[2], 0.0f };
        }
    }
    s->nprims = at;
    return FS_OK;
}

fs_status fs_gpu_host_scene_build(const fs_world *w, fs_gpu_host_scene *s, fs_error *err)
{
    return fs_gpu_host_scene_build_ex(w, NULL, s, err);
}

fs_status fs_gpu_host_scene_build_ex(const fs_world *w, const fs_light_config *light_cfg, fs_gpu_host_scene *s, fs_error *err)
{
    memset(s, 0, sizeof *s);
    if (!w->finalized) return fs_error_set(err, FS_ERR_INTERNAL, "fs_gpu: the world is not finalized");
    if (w->m != 2 && w->m != 3) return fs_error_set(err, FS_ERR_VALUE, "fs_gpu: manifold dimension %d", w->m);
    uint32_t nfacets = 0;
    for (int i = 0; i < w->npolytopes; i++) nfacets += (uint32_t)w->polytopes[i].nfacets;

    s->polytopes = calloc((size_t)w->npolytopes + 1, sizeof *s->polytopes);
    s->facets = calloc((size_t)nfacets + 1, sizeof *s->facets);
    s->doors = calloc((size_t)w->ndoors + 1, sizeof *s->doors);
    s->edges = calloc((size_t)w->ndoors * FS_MAX_PATCH_VERTS + 1, sizeof *s->edges);
    s->objects = calloc((size_t)w->nobjects + 1, sizeof *s->objects);
    s->tris = calloc((size_t)w->ntris + 1, sizeof *s->tris);
    s->materials = calloc((size_t)w->nmaterials + 1, sizeof *s->materials);
    s->lights = calloc((size_t)w->nlights + 1, sizeof *s->lights);
    if (!s->polytopes || !s->facets || !s->doors || !s->edges || !s->objects || !s->tris || !s->materials || !s->lights) {
        fs_gpu_host_scene_free(s);
        return fs_error_set(err, FS_ERR_NOMEM, "fs_gpu: out of memory building the scene");
    }

    /* Doors first: the facets point at them, the GPU copy keeps the world's (from, facet) order. */
    for (int i = 0; i < w->ndoors; i++) {
        const fs_door *d = &w->doors[i];
        const fs_polytope *p = &w->polytopes[d->from];
        const fs_facet *f = &p->facets[d->facet];
        fs_gpu_door *g = &s->doors[i];
        g->row0 = v4(d->xform[0][0], d->xform[0][1], d->xform[0][2], d->xform[0][3]);
        g->row1 = v4(d->xform[1][0], d->xform[1][1], d->xform[1][2], d->xform[1][3]);
        g->row2 = v4(d->xform[2][0], d->xform[2][1], d->xform[2][2], d->xform[2][3]);
        g->to = (uint32_t)d->to;
        g->to_facet = (uint32_t)d->to_facet;
        g->cut = d->cut ? 1u : 0u;
        g->group = d->cut ? FS_GPU_NO_GROUP : (uint32_t)d->group;
        g->first_edge = s->nedges;
        g->nedges = patch_is_whole_facet(p, f, d) ? 0 : (uint32_t)patch_edges(w->m, d, f->normal, s->edges + s->nedges);
        s->nedges += g->nedges;
    }
    s->ndoors = (uint32_t)w->ndoors;

    for (int i = 0; i < w->npolytopes; i++) {
        const fs_polytope *p = &w->polytopes[i];
        fs_gpu_polytope *g = &s->polytopes[i];
        bool box = canonical_box(w->m, p);
        g->box_size = box ? v4(p->box_size[0], p->box_size[1], w->m == 3 ? p->box_size[2] : 0.0, 1) : v4(0, 0, 0, 0);
        g->box_lo = v4(0, 0, 0, 0);
        double lo[3], hi[3];
        if (!box && w->has_cut_doors && offset_box(w->m, p, lo, hi)) {
            box = true;
            g->box_size = v4(hi[0], hi[1], hi[2], 1);
            g->box_lo = v4(lo[0], lo[1], lo[2], 0);
        }
        g->flags = box ? FS_GPU_POLY_BOX : 0;
        g->first_facet = s->nfacets;
        g->nfacets = (uint32_t)p->nfacets;
        g->first_object = (uint32_t)p->first_object;
        g->nobjects = (uint32_t)p->object_count;
        g->first_light = (uint32_t)p->first_light;
        g->nlights = (uint32_t)p->light_count;
        for (int k = 0; k < p->nfacets; k++) {
            const fs_facet *f = &p->facets[k];
            fs_gpu_facet *gf = &s->facets[s->nfacets++];
            gf->plane = v4a(f->normal, f->offset);
            gf->first_door = (uint32_t)f->first_door;
            gf->ndoors = (uint32_t)f->door_count;
            gf->material = (uint32_t)f->material;
            int axis = 0;
            for (int j = 1; j < 3; j++)
                if (fabs(f->normal[j]) > fabs(f->normal[axis])) axis = j;
            gf->tex_axis = (uint32_t)axis;
        }
    }
    s->npolytopes = (uint32_t)w->npolytopes;

    for (int i = 0; i < w->nobjects; i++) {
        const fs_object *o = &w->objects[i];
        fs_gpu_object *g = &s->objects[i];
        g->kind = (uint32_t)o->kind;
        g->material = (uint32_t)o->material;
        if (o->kind == FS_OBJ_SPHERE) {
            g->a = v4a(o->center, o->radius);
        } else {
            g->a = v4a(o->bmin, 0);
            g->b = v4a(o->bmax, 0);
            if (w->m == 2) {
                g->a.z = -1.0f;
                g->b.z = 1.0f;
            } /* rays stay at z = 0: a slab the ray is always in */
            g->first_tri = (uint32_t)o->first_tri;
            g->ntris = o->kind == FS_OBJ_MESH ? (uint32_t)o->tri_count : 0;
        }
    }
    s->nobjects = (uint32_t)w->nobjects;

    for (int i = 0; i < w->ntris; i++) {
        const fs_tri *t = &w->tris[i];
        double e1[3], e2[3];
        fs_v3_sub(t->v[1], t->v[0], e1);
        fs_v3_sub(t->v[2], t->v[0], e2);
        s->tris[i] = (fs_gpu_tri){ .v0 = v4a(t->v[0], 0), .e1 = v4a(e1, 0), .e2 = v4a(e2, 0) };
    }
    s->ntris = (uint32_t)w->ntris;

    for (int i = 0; i < w->nmaterials; i++) {
        const fs_material *m = &w->materials[i];
        fs_gpu_material *g = &s->materials[i];
        g->diffuse = v4f(m->diffuse, m->shininess);
        g->specular = v4f(m->specular, m->checker_scale);
        g->checker = v4f(m->checker_color, 0);
        g->emission = v4f(m->emission, m->reflectivity);
        g->optics = (fs_gpu_vec4){ m->transparency, m->ior, 0, 0 };
    }
    s->nmaterials = (uint32_t)w->nmaterials;

    for (int i = 0; i < w->nlights; i++) {
        const fs_light *l = &w->lights[i];
        s->lights[i] = (fs_gpu_light){ .pos = v4a(l->pos, l->falloff), .color = v4f(l->color, l->intensity) };
    }
    s->nlights = (uint32_t)w->nlights;

    /* The BVH (fs_gpu_bvh.h): reorders s->tris, so after everything that reads them by world index. */
    fs_status bst = fs_gpu_bvh_scene_build(w, s, err);
    if (bst != FS_OK) {
        fs_gpu_host_scene_free(s);
        return bst;
    }

    fs_status pst = build_prims(s, w, err);
    if (pst != FS_OK) {
        fs_gpu_host_scene_free(s);
        return pst;
    }
    pst = build_paths(w, light_cfg, s, err);
    if (pst != FS_OK) {
        fs_gpu_host_scene_free(s);
        return pst;
    }

    /* Features, for the specialized trace pipeline (build_prims set its own). */
    uint32_t f = s->features & (FS_GPU_FEAT_PRIM_MESH | FS_GPU_FEAT_PRIM_SLOW);
    for (uint32_t i = 0; i < s->npolytopes; i++) f |= (s->polytopes[i].flags & FS_GPU_POLY_BOX) ? FS_GPU_FEAT_BOX_ROOM : FS_GPU_FEAT_GENERAL_ROOM;
    for (uint32_t i = 0; i < s->ndoors; i++) {
        if (s->doors[i].nedges > 0) f |= FS_GPU_FEAT_PATCH;
        if (s->doors[i].cut) f |= FS_GPU_FEAT_CUT;
    }
    for (uint32_t i = 0; i < s->nfacets; i++)
        if (s->facets[i].ndoors > 1) f |= FS_GPU_FEAT_MULTIDOOR;
    for (uint32_t i = 0; i < s->nobjects; i++)
        f |= s->objects[i].kind == FS_GPU_OBJ_BOX ? FS_GPU_FEAT_BOX_OBJ : s->objects[i].kind == FS_GPU_OBJ_SPHERE ? FS_GPU_FEAT_SPHERE
                                                                                                                  : FS_GPU_FEAT_MESH;
    for (uint32_t i = 0; i < s->npolytopes; i++)
        if (s->polytopes[i].nobjects > FS_GPU_BVH_TOP_MIN) f |= FS_GPU_FEAT_BVH_TOP;
    for (uint32_t i = 0; i < s->nobjects; i++)
        if (s->objects[i].kind == FS_GPU_OBJ_MESH && s->objects[i].ntris > FS_GPU_BVH_MESH_MIN) f |= FS_GPU_FEAT_MESH_BVH;
    if (!self_shift_world(s)) f |= FS_GPU_FEAT_DOOR_MOVES;
    for (uint32_t i = 0; i < s->npolytopes; i++)
        if (s->prims[s->polytopes[i].first_prim].a.x > (float)FS_GPU_SELF_PRIMS_MAX) f |= FS_GPU_FEAT_MANY_PRIMS;
    if (s->npaths) f |= FS_GPU_FEAT_LIGHTS;
    for (uint32_t i = 0; i < s->npath_ranges; i++)
        if (s->path_ranges[i].count > FS_GPU_LIGHT_EXACT_MAX) f |= FS_GPU_FEAT_MANY_PATHS;
    for (uint32_t i = 0; i < s->nmaterials; i++)
        if (s->materials[i].specular.w > 0) f |= FS_GPU_FEAT_CHECKER;
    s->features = f;
    if ((pst = fs_gpu_sky_build(w, s, err)) != FS_OK) {
        fs_gpu_host_scene_free(s);
        return pst;
    }
    if ((pst = fs_gpu_texture_build(w, s, err)) != FS_OK) {
        fs_gpu_host_scene_free(s);
        return pst;
    }
    return FS_OK;
}

fs_status fs_gpu_params_make(int m, uint32_t npolytopes, const fs_camera *cam_in, const fs_render_settings *rs,
                             int width, int height, fs_gpu_mode mode, fs_gpu_params *out, fs_error *err)
{
    memset(out, 0, sizeof *out);
    if (width <= 0 || height <= 0) return fs_error_set(err, FS_ERR_VALUE, "frame size %dx%d", width, height);
    if (cam_in->polytope < 0 || (uint32_t)cam_in->polytope >= npolytopes)
        return fs_error_set(err, FS_ERR_VALUE, "camera polytope %d out of range (%u polytopes)", cam_in->polytope, npolytopes);
    if (mode != FS_GPU_PHONG && mode != FS_GPU_WHITTED && mode != FS_GPU_PATH && mode != FS_GPU_HIT)
        return fs_error_set(err, FS_ERR_VALUE, "render mode %d unknown", (int)mode);
    fs_camera cam = *cam_in;
    fs_camera_orthonormalize(&cam, m);
    double left[3];
    fs_camera_left(&cam, left);
    double ty = tan(cam.fov_deg * 0.5 * 3.14159265358979323846 / 180.0);
    double tx = m == 3 ? ty * width / height : ty;
    if (m == 2) ty = 0.0;
    out->cam_pos = v4a(cam.pos, tx);
    out->cam_view = v4a(cam.view, ty);
    out->cam_up = v4a(cam.up, rs->max_distance);
    out->cam_left = v4a(left, 0);
    out->background = v4f(rs->background, 1);
    out->ambient = v4f(rs->ambient, 1);
    out->width = (uint32_t)width;
    out->height = (uint32_t)height;
    out->cam_polytope = (uint32_t)cam.polytope;
    out->max_crossings = rs->max_crossings > 0 ? (uint32_t)rs->max_crossings : 0;
    out->m = (uint32_t)m;
    out->mode = (uint32_t)mode;
    out->npolytopes = npolytopes;
    out->depth = 4;
    return FS_OK;
}

/* ---- the scene on the device ---- */
/* FS_GPU_SCENE_ARRAYS by kind: X_SCENE, X_TEXEL, X_STORAGE(NAME, T, name) (the other kinds: nothing). */
#define FS_BY_KIND(NAME, index, KIND, T, name) FS_BY_KIND_##KIND(NAME, T, name)

struct fs_gpu_scene {
    fs_gpu *gpu;
    int program;               /* FS_PROG_TRACE_TEXEL, FS_PROG_TRACE_UBO or FS_PROG_TRACE */
    VkPipeline pipeline[4][4]; /* that program specialized to the scene's features, per per-frame
                                    feature set (bit 0 residency mask, bit 1 dynamic spheres) and mode
                                    (owned by the context) */
    int nmaterials;
    uint32_t features;    /* without the mode bits */
    uint32_t scene_flags; /* fs_gpu_params.scene_flags: the scene's own facts, read by the generic shader */
    fs_gpu_scene_access access;
    int m;
    uint32_t npolytopes;
    fs_camera camera;
    fs_render_settings render;
    fs_vk_buffer buffers[FS_BIND_COUNT];
    size_t out_pixels; /* capacity of the output buffers */
    uint32_t npaths;   /* light-ray paths uploaded */
    fs_gpu_bvh_stats bvh_stats;
    /* stored triangle -> world triangle (fs_gpu_render_desc.prim): tri_src[j] + obj_tri_delta[object] */
    uint32_t *tri_src;
    uint32_t ntris_stored;
    int32_t *obj_tri_delta;
    uint32_t nobjects;
    uint32_t *poly_first_object;
    /* lavapipe's loop limit (scene__loop_costs): estimated loop iterations of the costliest room
     * visit and light-ray path, the most paths of one polytope; warned once */
    uint32_t room_cost, path_cost, max_poly_paths;
    bool loop_warned;
    fs_vk_bindings bindings; /* valid when out_pixels > 0 */
};

void fs_gpu_scene_destroy(fs_gpu_scene *s)
{
    if (!s) return;
    if (s->gpu->device) vkDeviceWaitIdle(s->gpu->device);
    fs_vk_bindings_destroy(s->gpu, &s->bindings);
    for (int i = 0; i < FS_BIND_COUNT; i++) fs_vk_buffer_destroy(s->gpu, &s->buffers[i]);
    free(s->tri_src);
    free(s->obj_tri_delta);
    free(s->poly_first_object);
    free(s);
}

/* lavapipe (llvmpipe) ends every loop of a shader invocation once 65535 loop iterations have run in
 * total over all its loops (gallivm's LP_MAX_TGSI_LOOP_ITERATIONS, one counter per SIMD group),
 * silently: the exact Phong sum over the 22k light-ray paths of a cell of the closed tesseract
 * boundary with 8 lights (tests/gpu/data/tesseract_lit.json) lost its later paths and came out half as
 * bright as the reference. Estimates of the loop iterations, counted from the loops of
 * shaders/trace.comp: a room visit runs the walk (or shadow) loop once, the exit loop over its facets
 * (box rooms leave by slabs), the object loop, the triangles of its meshes (a mesh BVH: a few
 * root-to-leaf paths, an estimate, not a bound) and the patch-edge loops of a facet's doors; a path
 * runs the light loop once and visits its door_count + 1 rooms. The shader's own probe
 * (loop_limit_flag) tells when an estimate was short; fs_gpu_render then splits finer. */
#define FS_LAVAPIPE_LOOP_LIMIT 65535u
#define FS_LAVAPIPE_LOOP_MARGIN 4096u

static uint32_t scene__sat(uint64_t c)
{
    return c > UINT32_MAX / 4 ? UINT32_MAX / 4 : (uint32_t)c;
}

static fs_status scene__loop_costs(const fs_gpu_host_scene *hs, fs_gpu_scene *s, fs_error *err)
{
    uint32_t c[3];
    fs_status st = fs_gpu_host_scene_loop_costs(hs, c, err);
    s->room_cost = c[0];
    s->path_cost = c[1];
    s->max_poly_paths = c[2];
    return st;
}

fs_status fs_gpu_host_scene_loop_costs(const fs_gpu_host_scene *hs, uint32_t costs[3], fs_error *err)
{
    uint32_t max_edges = 0, max_doors = 1;
    for (uint32_t i = 0; i < hs->ndoors; i++)
        if (hs->doors[i].nedges > max_edges) max_edges = hs->doors[i].nedges;
    for (uint32_t i = 0; i < hs->nfacets; i++)
        if (hs->facets[i].ndoors > max_doors) max_doors = hs->facets[i].ndoors;
    bool mesh_bvh = (hs->features & FS_GPU_FEAT_MESH_BVH) != 0;
    uint32_t *cost = calloc((size_t)hs->npolytopes + 1, sizeof *cost);
    if (!cost) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    uint32_t rc = 0, pc = 0, mp = 0;
    for (uint32_t p = 0; p < hs->npolytopes; p++) {
        const fs_gpu_polytope *pt = &hs->polytopes[p];
        uint64_t c = 2u + ((pt->flags & FS_GPU_POLY_BOX) ? 0u : pt->nfacets) + pt->nobjects + (uint64_t)max_doors * (1u + max_edges);
        for (uint32_t o = 0; o < pt->nobjects; o++) {
            uint32_t nt = hs->objects[pt->first_object + o].kind == FS_GPU_OBJ_MESH ? hs->objects[pt->first_object + o].ntris : 0;
            if (mesh_bvh && nt > FS_GPU_BVH_MESH_MIN) {
                uint32_t depth = 1;
                while (depth < 32 && (1u << depth) < nt) depth++;
                c += 16u * depth;
            } else c += nt;
        }
        cost[p] = scene__sat(c);
        if (cost[p] > rc) rc = cost[p];
    }
    for (uint32_t p = 0; p < hs->npath_ranges; p++) {
        const fs_gpu_path_range *r = &hs->path_ranges[p];
        if (r->count > mp) mp = r->count;
        for (uint32_t k = 0; k < r->count; k++) {
            const fs_gpu_path *pa = &hs->paths[r->first + k];
            /* the light loop once, the rooms left through the walk doors, then the light's */
            uint64_t c = 1u + rc;
            for (uint32_t j = 0; j < pa->door_count; j++) c += cost[hs->walk_doors[pa->first_door + j].from];
            if (scene__sat(c) > pc) pc = scene__sat(c);
        }
    }
    free(cost);
    costs[0] = rc;
    costs[1] = pc;
    costs[2] = mp;
    return FS_OK;
}

fs_status fs_gpu_scene_create(fs_gpu *g, const fs_world *w, fs_gpu_scene **out, fs_error *err)
{
    return fs_gpu_scene_create_ex(g, w, NULL, out, err);
}

fs_status fs_gpu_scene_create_ex(fs_gpu *g, const fs_world *w, const fs_light_config *light_cfg, fs_gpu_scene **out,
                                 fs_error *err)
{
    fs_error local;
    if (!err) err = &local;
    *out = NULL;
    fs_gpu_host_scene hs;
    fs_status st = fs_gpu_host_scene_build_ex(w, light_cfg, &hs, err);
    if (st != FS_OK) return st;
    st = fs_gpu_scene_create_host(g, w, &hs, NULL, FS_GPU_SCENE_AUTO, out, err);
    fs_gpu_host_scene_free(&hs);
    return st;
}

fs_vk_buffer *fs_gpu_scene_buffer(fs_gpu_scene *s, int binding) { return &s->buffers[binding]; }

fs_status fs_gpu_scene_create_host(fs_gpu *g, const fs_world *w, fs_gpu_host_scene *hsp, const uint32_t *costs,
                                   fs_gpu_scene_access force, fs_gpu_scene **out, fs_error *err)
{
    fs_error local;
    if (!err) err = &local;
    *out = NULL;
    fs_status st = FS_OK;
    fs_gpu_host_scene hs = *hsp; /* a shallow view; only the two maps below are taken */
    hsp->tri_src = NULL;
    hsp->obj_tri_delta = NULL;
    fs_gpu_scene *s = calloc(1, sizeof *s);
    if (!s) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    s->gpu = g;
    s->m = w->m;
    s->npolytopes = hs.npolytopes;
    s->nmaterials = (int)hs.nmaterials;
    s->npaths = hs.npaths;
    s->camera = w->camera;
    s->render = w->render;
    s->bvh_stats = hs.bvh_stats;
    s->tri_src = hs.tri_src; /* taken when there (the stored triangle map of fs_gpu_render_desc.prim) */
    s->ntris_stored = s->tri_src ? hs.ntris : 0;
    s->obj_tri_delta = hs.obj_tri_delta;
    s->nobjects = s->obj_tri_delta ? hs.nobjects : 0;
    s->poly_first_object = malloc(((size_t)hs.npolytopes + 1) * sizeof *s->poly_first_object);
    if (!s->poly_first_object) {
        fs_error_set(err, FS_ERR_NOMEM, "out of memory");
        goto fail;
    }
    for (uint32_t i = 0; i < hs.npolytopes; i++) s->poly_first_object[i] = hs.polytopes[i].first_object;
    if (costs) {
        s->room_cost = costs[0];
        s->path_cost = costs[1];
        s->max_poly_paths = costs[2];
    } else if ((st = scene__loop_costs(&hs, s, err)) != FS_OK) goto fail;
    /* Scene access path (fs_gpu.h). AUTO: texel buffers when every array fits the device's texel
     * buffer limit, else uniform buffers when every array fits the shader's fixed capacity (the
     * buffers are then allocated at the full 64 KiB the shader declares), else storage buffers.
     * Texel buffers read a 16-byte texel per lane at once where a uniform buffer is read one dword
     * per lane: on lavapipe the Phong frames of the paper's scenes take 1.07-1.3x less CPU time
     * (docs/rendering.md "Scene access"). Those builds used to be rebuilt by lavapipe at every
     * dispatch (its uniform inlining, which also leaked each rebuilt shader: the LeakSanitizer
     * reports of tests/gpu/lsan_lavapipe.supp); trace.comp now reads its parameters at a run-time
     * index so that nothing is inlined (docs/streaming.md "Shader rebuilds on lavapipe"). */
    fs_gpu_scene_access acc = force != FS_GPU_SCENE_AUTO ? force : g->scene_access;
    /* the kinds' actions, chosen below by defining FS_BY_KIND_SCENE / _TEXEL / _STORAGE */
#define FS_NOTHING(NAME, T, name)
#define FS_UBO_FITS(NAME, T, name) \
    if (hs.n##name > FS_GPU_UBO_CAP(T)) fits = false;
#define FS_TEXEL_FITS(NAME, T, name) \
    if ((uint64_t)hs.n##name * sizeof *hs.name / 16 > g->limits.maxTexelBufferElements) fits = false;
#define FS_BY_KIND_TEXEL FS_NOTHING
#define FS_BY_KIND_STORAGE FS_NOTHING
    bool fits = true;
#define FS_BY_KIND_SCENE FS_UBO_FITS
    FS_GPU_SCENE_ARRAYS(FS_BY_KIND)
#undef FS_BY_KIND_SCENE
    bool ubo_fits = fits && g->limits.maxUniformBufferRange >= FS_GPU_UBO_BYTES;
    fits = true;
#define FS_BY_KIND_SCENE FS_TEXEL_FITS
    FS_GPU_SCENE_ARRAYS(FS_BY_KIND)
#undef FS_BY_KIND_SCENE
    bool texel_fits = fits;
    if (acc == FS_GPU_SCENE_AUTO) acc = texel_fits || !ubo_fits ? FS_GPU_SCENE_TEXEL : FS_GPU_SCENE_UBO;
    if (acc == FS_GPU_SCENE_TEXEL && !texel_fits) acc = FS_GPU_SCENE_STORAGE;
    if (acc == FS_GPU_SCENE_UBO && !ubo_fits) acc = FS_GPU_SCENE_STORAGE;
#undef FS_BY_KIND_TEXEL
#undef FS_BY_KIND_STORAGE
    bool ubo = acc == FS_GPU_SCENE_UBO;
    s->access = acc;
    s->program = acc == FS_GPU_SCENE_TEXEL ? FS_PROG_TRACE_TEXEL : ubo ? FS_PROG_TRACE_UBO
                                                                       : FS_PROG_TRACE;
    s->features = g->generic_shader ? FS_GPU_FEAT_ALL : hs.features;
    s->scene_flags = (hs.features & FS_GPU_FEAT_CUT) ? FS_GPU_SCENE_CUT : 0u;
    /* The Phong pipeline now (a failure shows at creation); Whitted and path on first use. */
    FS_TRY(fs_gpu_specialized_pipeline(g, s->program, s->features == FS_GPU_FEAT_ALL ? FS_GPU_FEAT_ALL : s->features,
                                       &s->pipeline[0][FS_GPU_PHONG], err));
    const VkBufferUsageFlags usage = 0;
    FS_TRY(fs_vk_buffer_create(g, sizeof(fs_gpu_params), usage, FS_MEM_DEVICE, &s->buffers[FS_BIND_PARAMS], err));
    /* SCENE: in the variant's kind (uniform buffers at the full 64 KiB the shader declares) */
#define FS_BY_KIND_SCENE(NAME, T, name)                                                                                    \
    FS_TRY(fs_vk_buffer_create(g, ubo ? FS_GPU_UBO_BYTES : (VkDeviceSize)hs.n##name * sizeof *hs.name, usage,              \
                               FS_MEM_DEVICE, &s->buffers[FS_BIND_##NAME], err));                                          \
    FS_TRY(fs_vk_buffer_upload(g, &s->buffers[FS_BIND_##NAME], hs.name, (VkDeviceSize)hs.n##name * sizeof *hs.name, err)); \
    if (acc == FS_GPU_SCENE_TEXEL) FS_TRY(fs_vk_buffer_make_view(g, &s->buffers[FS_BIND_##NAME], err));
    /* STORAGE: one element longer, as the host array (never an empty buffer) */
#define FS_BY_KIND_STORAGE(NAME, T, name)                                                                 \
    FS_TRY(fs_vk_buffer_create(g, (VkDeviceSize)(hs.n##name + 1) * sizeof *hs.name, usage, FS_MEM_DEVICE, \
                               &s->buffers[FS_BIND_##NAME], err));                                        \
    FS_TRY(fs_vk_buffer_upload(g, &s->buffers[FS_BIND_##NAME], hs.name, (VkDeviceSize)(hs.n##name + 1) * sizeof *hs.name, err));
    /* TEXEL: texel buffers in every variant, within the device's texel limit */
#define FS_BY_KIND_TEXEL(NAME, T, name)                                                                                                 \
    if ((uint64_t)hs.n##name * sizeof *hs.name / 16 > g->limits.maxTexelBufferElements) {                                               \
        fs_error_set(err, FS_ERR_LIMIT, "fs_gpu: %u " #name " need %llu texels, the device allows %u", hs.n##name,                      \
                     (unsigned long long)((uint64_t)hs.n##name * sizeof *hs.name / 16), g->limits.maxTexelBufferElements);              \
        goto fail;                                                                                                                      \
    }                                                                                                                                   \
    FS_TRY(fs_vk_buffer_create(g, (VkDeviceSize)hs.n##name * sizeof *hs.name, usage, FS_MEM_DEVICE, &s->buffers[FS_BIND_##NAME], err)); \
    FS_TRY(fs_vk_buffer_upload(g, &s->buffers[FS_BIND_##NAME], hs.name, (VkDeviceSize)hs.n##name * sizeof *hs.name, err));              \
    FS_TRY(fs_vk_buffer_make_view(g, &s->buffers[FS_BIND_##NAME], err));
    FS_GPU_SCENE_ARRAYS(FS_BY_KIND)
#undef FS_BY_KIND_SCENE
#undef FS_BY_KIND_STORAGE
#undef FS_BY_KIND_TEXEL
#undef FS_NOTHING
#undef FS_UBO_FITS
#undef FS_TEXEL_FITS
    *out = s;
    return FS_OK;
fail:
    fs_gpu_scene_destroy(s);
    return err->status;
}

fs_gpu_scene_access fs_gpu_scene_access_used(const fs_gpu_scene *s) { return s->access; }
fs_gpu_bvh_stats fs_gpu_scene_bvh_stats(const fs_gpu_scene *s) { return s->bvh_stats; }

uint64_t fs_gpu_scene_memory(const fs_gpu_scene *s)
{
    uint64_t n = 0;
    for (int i = 0; i < FS_BIND_COUNT; i++) n += s->buffers[i].size;
    return n;
}

uint32_t fs_gpu_scene_light_paths(const fs_gpu_scene *s) { return s->npaths; }

uint64_t fs_gpu_scene_array_memory(const fs_gpu_scene *s)
{
    uint64_t n = 0;
#define FS_ARRAY_BYTES(NAME, index, KIND, T, name) n += s->buffers[FS_BIND_##NAME].size;
    FS_GPU_SCENE_ARRAYS(FS_ARRAY_BYTES)
#undef FS_ARRAY_BYTES
    return n;
}

static fs_status ensure_outputs(fs_gpu_scene *s, size_t pixels, fs_error *err)
{
    if (pixels <= s->out_pixels) return FS_OK;
    fs_gpu *g = s->gpu;
    if (s->out_pixels > 0) vkDeviceWaitIdle(g->device); /* frames in flight may still use them */
    fs_vk_bindings_destroy(g, &s->bindings);
    /* the per-pixel bindings of FS_GPU_FRAME_BINDINGS (kinds OUT and ACCUM), one T per pixel */
#define FS_PER_PIXEL_OUT(NAME, x) x
#define FS_PER_PIXEL_ACCUM(NAME, x) x
#define FS_PER_PIXEL_FRAME(NAME, x)
#define FS_OUT_DESTROY(NAME, index, KIND, T, name) FS_PER_PIXEL_##KIND(NAME, fs_vk_buffer_destroy(g, &s->buffers[FS_BIND_##NAME]);)
    FS_GPU_FRAME_BINDINGS(FS_OUT_DESTROY)
#undef FS_OUT_DESTROY
    s->out_pixels = 0;
    if (!s->buffers[FS_BIND_RESIDENT].buffer)
        FS_TRY(fs_vk_buffer_create(g, (VkDeviceSize)s->npolytopes * 4, 0, FS_MEM_DEVICE, &s->buffers[FS_BIND_RESIDENT], err));
    if (!s->buffers[FS_BIND_DYN_SPHERES].buffer)
        FS_TRY(fs_vk_buffer_create(g, FS_GPU_MAX_DYN_SPHERES * sizeof(fs_gpu_dyn_sphere), 0, FS_MEM_DEVICE,
                                   &s->buffers[FS_BIND_DYN_SPHERES], err));
    const VkBufferUsageFlags usage = 0;
#define FS_OUT_CREATE(NAME, index, KIND, T, name) \
    FS_PER_PIXEL_##KIND(NAME, FS_TRY(fs_vk_buffer_create(g, pixels * sizeof(T), usage, FS_MEM_DEVICE, &s->buffers[FS_BIND_##NAME], err));)
    FS_GPU_FRAME_BINDINGS(FS_OUT_CREATE)
#undef FS_OUT_CREATE
#undef FS_PER_PIXEL_OUT
#undef FS_PER_PIXEL_ACCUM
#undef FS_PER_PIXEL_FRAME
    const fs_vk_buffer *bufs[FS_BIND_COUNT];
    for (int i = 0; i < FS_BIND_COUNT; i++) bufs[i] = &s->buffers[i];
    FS_TRY(fs_vk_bindings_create(g, &g->programs[s->program], bufs, &s->bindings, err));
    s->out_pixels = pixels;
    return FS_OK;
fail:
    return err->status;
}

/* Host view of an output buffer: the mapping itself, or a downloaded copy (*owned set). */
static const void *output_view(fs_gpu *g, const fs_vk_buffer *b, size_t bytes, void **owned, fs_error *err)
{
    *owned = NULL;
    if (b->map) return b->map;
    *owned = malloc(bytes);
    if (!*owned) {
        fs_error_set(err, FS_ERR_NOMEM, "out of memory");
        return NULL;
    }
    if (fs_vk_buffer_download(g, b, *owned, bytes, err) != FS_OK) {
        free(*owned);
        *owned = NULL;
        return NULL;
    }
    return *owned;
}

void fs_gpu_trace_job_free(fs_gpu_trace_job *job)
{
    free(job->resident);
    job->resident = NULL;
}

fs_status fs_gpu_trace_prepare(fs_gpu_scene *s, const fs_gpu_render_desc *desc, int width, int height, fs_gpu_trace_job *job,
                               fs_error *err)
{
    fs_error local;
    if (!err) err = &local;
    fs_gpu *g = s->gpu;
    memset(job, 0, sizeof *job);
    fs_gpu_render_desc d = desc ? *desc : (fs_gpu_render_desc){ 0 };
    const fs_camera *cam = d.camera ? d.camera : &s->camera;
    const fs_render_settings *rs = d.render ? d.render : &s->render;
    fs_status st = fs_gpu_params_make(s->m, s->npolytopes, cam, rs, width, height, d.mode, &job->params, err);
    if (st != FS_OK) return st;
    int depth = d.depth > 0 ? d.depth : d.mode == FS_GPU_PATH ? 5
                                                              : 4;
    if (depth > FS_GPU_MAX_DEPTH) return fs_error_set(err, FS_ERR_VALUE, "depth %d > %d", depth, FS_GPU_MAX_DEPTH);
    job->spp = d.mode == FS_GPU_PATH ? (d.spp > 0 ? d.spp : 256) : 1;
    job->batch = d.spp_per_dispatch > 0 ? d.spp_per_dispatch : (job->spp + 31) / 32;
    if (job->batch > job->spp) job->batch = job->spp;
    job->params.depth = (uint32_t)depth;
    job->params.seed = d.seed;
    if (d.light != FS_GPU_LIGHT_MODE_FAST && d.light != FS_GPU_LIGHT_MODE_EXACT && d.light != FS_GPU_LIGHT_MODE_TREE)
        return fs_error_set(err, FS_ERR_VALUE, "light mode %d unknown", (int)d.light);
    job->params.light_mode = d.light == FS_GPU_LIGHT_MODE_EXACT  ? FS_GPU_LIGHT_EXACT
                             : d.light == FS_GPU_LIGHT_MODE_TREE ? FS_GPU_LIGHT_TREE
                                                                 : FS_GPU_LIGHT_FAST;
    job->params.loop_probe = FS_GPU_LOOP_PROBE;
    job->params.scene_flags = s->scene_flags;
    size_t pixels = (size_t)width * (size_t)height;
    if ((st = ensure_outputs(s, pixels, err)) != FS_OK) return st;
    int mode = (int)d.mode;
    if (d.nspheres < 0 || d.nspheres > FS_GPU_MAX_DYN_SPHERES || (d.nspheres > 0 && !d.spheres))
        return fs_error_set(err, FS_ERR_VALUE, "%d dynamic spheres (at most %d)", d.nspheres, FS_GPU_MAX_DYN_SPHERES);
    int res = (d.resident ? 1 : 0) | (d.nspheres > 0 ? 2 : 0);
    if (!s->pipeline[res][mode]) {
        uint32_t f = s->features == FS_GPU_FEAT_ALL ? FS_GPU_FEAT_ALL
                                                    : (s->features & ~FS_GPU_FEAT_MODE_MASK) | ((uint32_t)mode << FS_GPU_FEAT_MODE_SHIFT) |
                                                          ((res & 1) ? FS_GPU_FEAT_RESIDENCY : 0) | ((res & 2) ? FS_GPU_FEAT_DYNAMIC : 0);
        if ((st = fs_gpu_specialized_pipeline(g, s->program, f, &s->pipeline[res][mode], err)) != FS_OK) return st;
    }
    job->pipeline = s->pipeline[res][mode];
    job->params.ndyn_spheres = (uint32_t)d.nspheres;
    job->nspheres = d.nspheres;
    for (int i = 0; i < d.nspheres; i++) {
        const fs_gpu_sphere *q = &d.spheres[i];
        if (q->polytope < 0 || (uint32_t)q->polytope >= s->npolytopes || q->material < 0 || q->material >= s->nmaterials || !(q->radius > 0))
            return fs_error_set(err, FS_ERR_VALUE, "dynamic sphere %d: polytope %d, material %d, radius %g", i, q->polytope, q->material, q->radius);
        job->spheres[i] = (fs_gpu_dyn_sphere){ .sphere = v4a(q->center, q->radius), .polytope = (uint32_t)q->polytope, .material = (uint32_t)q->material };
    }
    /* always: the generic shader (also the fallback when the pipeline cache is full) reads it */
    job->resident = malloc((size_t)s->npolytopes * 4 + 4);
    if (!job->resident) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    for (uint32_t i = 0; i < s->npolytopes; i++) job->resident[i] = d.resident ? d.resident[i] != 0 : 1u;
    job->gx = (uint32_t)(width + FS_GPU_LOCAL_X - 1) / FS_GPU_LOCAL_X;
    job->gy = (uint32_t)(height + FS_GPU_LOCAL_Y - 1) / FS_GPU_LOCAL_Y;
    return FS_OK;
}

/* vkCmdUpdateBuffer takes at most 65536 bytes at a time. */
static void cmd_update(VkCommandBuffer cb, VkBuffer b, const void *data, size_t bytes)
{
    for (size_t off = 0; off < bytes; off += 65536) {
        size_t n = bytes - off < 65536 ? bytes - off : 65536;
        vkCmdUpdateBuffer(cb, b, off, n, (const char *)data + off);
    }
}

void fs_gpu_trace_record(fs_gpu_scene *s, VkCommandBuffer cb, const fs_gpu_trace_job *job, uint32_t sample_base,
                         uint32_t samples, bool frame_data)
{
    fs_gpu_params params = job->params;
    params.sample_base = sample_base;
    params.samples = samples;
    /* The frame's inputs go in through the command buffer, so they are ordered with the work of
     * frames still in flight (no host write into a buffer a queued dispatch reads). */
    VkMemoryBarrier before = {
        .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER,
        .srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT,
        .dstAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT,
    };
    vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT,
                         0, 1, &before, 0, NULL, 0, NULL);
    cmd_update(cb, s->buffers[FS_BIND_PARAMS].buffer, &params, sizeof params);
    if (frame_data) {
        cmd_update(cb, s->buffers[FS_BIND_RESIDENT].buffer, job->resident, (size_t)s->npolytopes * 4);
        if (job->nspheres > 0)
            cmd_update(cb, s->buffers[FS_BIND_DYN_SPHERES].buffer, job->spheres, (size_t)job->nspheres * sizeof job->spheres[0]);
    }
    VkMemoryBarrier after = {
        .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER,
        .srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT,
        .dstAccessMask = VK_ACCESS_UNIFORM_READ_BIT | VK_ACCESS_SHADER_READ_BIT,
    };
    vkCmdPipelineBarrier(cb, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, 0, 1, &after, 0, NULL, 0, NULL);
    const fs_vk_program *p = &s->gpu->programs[s->program];
    vkCmdBindPipeline(cb, VK_PIPELINE_BIND_POINT_COMPUTE, job->pipeline);
    vkCmdBindDescriptorSets(cb, VK_PIPELINE_BIND_POINT_COMPUTE, p->layout, 0, 1, &s->bindings.set, 0, NULL);
    vkCmdDispatch(cb, job->gx, job->gy, 1);
}

VkBuffer fs_gpu_scene_color_buffer(const fs_gpu_scene *s, VkDeviceSize *size)
{
    if (size) *size = s->buffers[FS_BIND_OUT_COLOR].size;
    return s->buffers[FS_BIND_OUT_COLOR].buffer;
}

/* One batch of samples on the context's command buffer: submit, wait, timestamps. */
static fs_status scene__run(fs_gpu_scene *s, const fs_gpu_trace_job *job, uint32_t base, uint32_t samples, bool first,
                            double *gpu_ms, fs_error *err)
{
    fs_gpu *g = s->gpu;
    *gpu_ms = 0;
    fs_status st = fs_vk_cmd_begin(g, err);
    if (st != FS_OK) return st;
    if (g->timestamps) {
        vkCmdResetQueryPool(g->cmd, g->timestamps, 0, 2);
        vkCmdWriteTimestamp(g->cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, g->timestamps, 0);
    }
    fs_gpu_trace_record(s, g->cmd, job, base, samples, first);
    VkMemoryBarrier mb = {
        .sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER,
        .srcAccessMask = VK_ACCESS_SHADER_WRITE_BIT,
        .dstAccessMask = VK_ACCESS_HOST_READ_BIT | VK_ACCESS_TRANSFER_READ_BIT,
    };
    vkCmdPipelineBarrier(g->cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_PIPELINE_STAGE_HOST_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT, 0,
                         1, &mb, 0, NULL, 0, NULL);
    if (g->timestamps) vkCmdWriteTimestamp(g->cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, g->timestamps, 1);
    if ((st = fs_vk_cmd_submit_wait(g, err)) != FS_OK) return st;
    if (g->timestamps) {
        uint64_t ts[2];
        FS_VK_TRY(vkGetQueryPoolResults(g->device, g->timestamps, 0, 2, sizeof ts, ts, sizeof ts[0],
                                        VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
        *gpu_ms = (double)((ts[1] - ts[0]) & g->timestamp_mask) * g->timestamp_ns * 1e-6;
    }
    return FS_OK;
fail:
    return err->status;
}

fs_status fs_gpu_render(fs_gpu_scene *s, const fs_gpu_render_desc *desc, fs_frame *frame, fs_gpu_stats *stats,
                        fs_error *err)
{
    fs_error local;
    if (!err) err = &local;
    fs_gpu *g = s->gpu;
    fs_gpu_render_desc d = desc ? *desc : (fs_gpu_render_desc){ 0 };
    if (stats) memset(stats, 0, sizeof *stats);
    fs_gpu_trace_job *job = malloc(sizeof *job);
    if (!job) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    fs_status st = fs_gpu_trace_prepare(s, &d, frame->width, frame->height, job, err);
    if (st != FS_OK) {
        fs_gpu_trace_job_free(job);
        free(job);
        return st;
    }
    size_t pixels = (size_t)frame->width * (size_t)frame->height;
    int spp = job->spp, batch = job->batch;

    /* lavapipe's loop limit (scene__loop_costs): the exact Phong/Whitted light sum goes over path
     * slot ranges in dispatches that add up when one invocation could run past it; path tracing
     * takes fewer samples per dispatch. When the shader's probe still reports the limit, the frame
     * is traced again with ranges (or batches) a quarter as long; what cannot be split further is
     * warned about (the walk itself, or the fast light mode, which is not a sum). */
    bool cpu = fs_gpu_device(g)->type == FS_GPU_DEVICE_CPU;
    bool path = job->params.mode == FS_GPU_PATH;
    bool split_light = cpu && !path && job->params.mode != FS_GPU_HIT && job->params.light_mode == FS_GPU_LIGHT_EXACT && s->max_poly_paths > 0;
    uint32_t slots = s->max_poly_paths > 0 ? s->max_poly_paths : 1;
    if (cpu && s->max_poly_paths > 0) {
        uint64_t room = (uint64_t)s->room_cost + job->params.ndyn_spheres;
        uint64_t rays = job->params.mode == FS_GPU_WHITTED ? ((1ull << (job->params.depth + 1)) - 1) : 1; /* ray tree nodes */
        uint64_t walk = rays * ((uint64_t)job->params.max_crossings + 1) * room;
        uint64_t per_path = rays * ((uint64_t)s->path_cost + (uint64_t)job->params.ndyn_spheres * (job->params.max_crossings + 1));
        uint64_t budget = FS_LAVAPIPE_LOOP_LIMIT - FS_LAVAPIPE_LOOP_MARGIN;
        /* the walk's estimate is loose (rays stop at their first hit): it keeps at most half the budget */
        uint64_t avail = walk < budget / 2 ? budget - walk : budget / 2;
        if (path) {
            uint64_t per_sample = ((uint64_t)job->params.depth + 1) * (per_path * s->max_poly_paths);
            uint64_t fit = per_sample ? avail / per_sample : (uint64_t)batch;
            if (fit < 1) fit = 1;
            if ((uint64_t)batch > fit) batch = (int)fit;
        } else if (split_light && per_path * s->max_poly_paths > avail) {
            slots = (uint32_t)(avail / per_path > 0 ? avail / per_path : 1);
        }
    }

    double ms_total = 0;
    int dispatches = 0, passes = 1;
    uint64_t flagged = 0;
    void *own_c = NULL, *own_i = NULL, *own_s = NULL;
    const uint32_t *steps = NULL;
    if (d.progress) d.progress(d.progress_user, 0.0);
    for (;;) {
        passes = split_light ? (int)((s->max_poly_paths + slots - 1) / slots) : 1;
        for (int done = 0; done < spp && st == FS_OK; done += batch) {
            uint32_t n = (uint32_t)(done + batch > spp ? spp - done : batch);
            for (int pass = 0; pass < passes; pass++) {
                double ms = 0;
                job->params.light_first = split_light && passes > 1 ? (uint32_t)pass * slots : 0u;
                job->params.light_count = split_light && passes > 1 ? slots : 0u;
                if ((st = scene__run(s, job, (uint32_t)done, n, done == 0 && pass == 0, &ms, err)) != FS_OK) break;
                ms_total += ms;
                dispatches++;
            }
            if (d.progress) d.progress(d.progress_user, (double)(done + (int)n) / spp);
        }
        if (st != FS_OK) break;
        free(own_s);
        own_s = NULL;
        if (!(steps = output_view(g, &s->buffers[FS_BIND_OUT_STEPS], pixels * 4, &own_s, err))) {
            st = err->status;
            break;
        }
        flagged = 0;
        for (size_t i = 0; i < pixels; i++) flagged += (steps[i] & FS_GPU_STEPS_LOOP_LIMIT) != 0;
        if (flagged == 0) break;
        if (split_light && slots > 1) slots = slots / 4 > 0 ? slots / 4 : 1;
        else if (path && batch > 1) batch = batch / 4 > 0 ? batch / 4 : 1;
        else break;
    }
    bool fast_many = job->params.light_mode != FS_GPU_LIGHT_EXACT && s->max_poly_paths > FS_GPU_LIGHT_EXACT_MAX;
    fs_gpu_trace_job_free(job);
    free(job);
    if (st != FS_OK) {
        free(own_s);
        return st;
    }
    if (flagged && !s->loop_warned) {
        s->loop_warned = true;
        fprintf(stderr, "fs_gpu: warning: on %s, %llu of %zu pixels ran into the driver's limit of %u shader loop iterations "
                        "per invocation and may be cut short (too many crossings, light-ray paths or mesh triangles per ray%s)\n",
                fs_gpu_device(g)->name, (unsigned long long)flagged, pixels, FS_LAVAPIPE_LOOP_LIMIT,
                !path && fast_many ? "; the exact light mode can split the light sum" : "");
    }

    const float *color = output_view(g, &s->buffers[FS_BIND_OUT_COLOR], pixels * 16, &own_c, err);
    const uint32_t *ids = color ? output_view(g, &s->buffers[FS_BIND_OUT_ID], pixels * 4, &own_i, err) : NULL;
    if (!ids) steps = NULL;
    if (steps) {
        uint64_t total = 0;
        for (size_t i = 0; i < pixels; i++) {
            frame->rgb[3 * i + 0] = color[4 * i + 0];
            frame->rgb[3 * i + 1] = color[4 * i + 1];
            frame->rgb[3 * i + 2] = color[4 * i + 2];
            frame->id[i] = ids[i];
            total += steps[i] & ~FS_GPU_STEPS_LOOP_LIMIT;
        }
        if (d.steps)
            for (size_t i = 0; i < pixels; i++) d.steps[i] = steps[i] & ~FS_GPU_STEPS_LOOP_LIMIT;
        if (d.prim) {
            void *own_p = NULL;
            const uint32_t *pr = output_view(g, &s->buffers[FS_BIND_OUT_PRIM], pixels * 4, &own_p, err);
            if (!pr) {
                free(own_c);
                free(own_i);
                free(own_s);
                return err->status;
            }
            for (size_t i = 0; i < pixels; i++) {
                uint32_t j = pr[i], id = ids[i];
                int poly = (int)FS_ID_POLY(id);
                uint32_t surf = FS_ID_SURFACE(id);
                d.prim[i] = FS_GPU_NO_PRIM;
                if (j == FS_GPU_NO_PRIM || j >= s->ntris_stored || poly < 0 || (uint32_t)poly >= s->npolytopes || surf >= FS_ID_FACET_BASE) continue;
                uint32_t obj = s->poly_first_object[poly] + surf;
                if (obj < s->nobjects) d.prim[i] = (uint32_t)((int64_t)s->tri_src[j] + s->obj_tri_delta[obj]);
            }
            free(own_p);
        }
        if (stats) {
            stats->gpu_ms = ms_total;
            stats->rays = pixels;
            stats->steps = total;
            stats->dispatches = dispatches;
            stats->light_passes = passes;
            stats->loop_limit_pixels = flagged;
        }
    }
    free(own_c);
    free(own_i);
    free(own_s);
    return steps ? FS_OK : err->status;
}

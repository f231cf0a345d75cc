/* ref_scene.c - builds the reference tracer's n-D scene from a finalized world with poses: facets
 * triangulated into (m-1)-simplices in R^n (Section 4: "It is decomposed into (m-1)-simplices"),
 * objects as simplices (boxes: 12 triangles for m = 3, 4 segments for m = 2; meshes: their
 * triangles) or analytic spheres, lights posed, and one n-D rotation per door. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ref_local.h"

fs_vec ref_project_point(const fs_ref_scene *s, int pi, fs_vec x)
{
    const ref_poly *p = &s->polys[pi];
    fs_vec d = fs_vsub(s->n, x, p->origin);
    fs_vec out = p->origin;
    for (int i = 0; i < s->m; i++) out = fs_vmad(s->n, out, p->tan[i], fs_vdot(s->n, d, p->tan[i]));
    return out;
}

fs_vec ref_project_dir(const fs_ref_scene *s, int pi, fs_vec v)
{
    const ref_poly *p = &s->polys[pi];
    fs_vec out = fs_vzero();
    for (int i = 0; i < s->m; i++) out = fs_vmad(s->n, out, p->tan[i], fs_vdot(s->n, v, p->tan[i]));
    return out;
}

/* Fill a simplex from its posed vertices; its surface normal is eq. 7's cross product of the
 * (m-1) edges and the (n-m) polytope normals: orthogonal to all of them, hence the normal of the
 * simplex inside the polytope's tangent space. */
static void make_simplex(const fs_ref_scene *s, int pi, const fs_vec *v, ref_simplex *out)
{
    int n = s->n, m = s->m;
    memset(out, 0, sizeof *out);
    out->p0 = v[0];
    fs_vec args[FS_NMAX];
    int na = 0;
    for (int i = 0; i < m - 1; i++) {
        out->e[i] = fs_vsub(n, v[i + 1], v[0]);
        args[na++] = out->e[i];
    }
    for (int j = 0; j < s->k; j++) args[na++] = s->polys[pi].nrm[j];
    out->nrm = fs_vnormalize(n, fs_vcross(n, args));
}

static int object_simplex_count(const fs_world *w, const fs_object *o)
{
    switch (o->kind) {
    case FS_OBJ_BOX: return w->m == 3 ? 12 : 4;
    case FS_OBJ_MESH: return o->tri_count;
    default: return 0;
    }
}

void fs_ref_scene_destroy(fs_ref_scene *s)
{
    if (!s) return;
    free(s->polys);
    free(s->objects);
    free(s->lights);
    free(s->doors);
    free(s->simplices);
    free(s);
}

/* The box corner with bits (x, y, z) of index i: bit set = max side. */
static void box_corner(const fs_object *o, int i, double out[3])
{
    out[0] = (i & 1) ? o->bmax[0] : o->bmin[0];
    out[1] = (i & 2) ? o->bmax[1] : o->bmin[1];
    out[2] = (i & 4) ? o->bmax[2] : o->bmin[2];
}

fs_status fs_ref_scene_create(const fs_world *w, fs_ref_scene **out, fs_error *err)
{
    *out = NULL;
    if (!w) return fs_error_set(err, FS_ERR_VALUE, "reference tracer: no world");
    if (!w->finalized) return fs_error_set(err, FS_ERR_VALUE, "reference tracer: world '%s' is not finalized", w->name);
    if (!w->has_poses)
        return fs_error_set(err, FS_ERR_VALUE,
                            "reference tracer: world '%s' has no poses in R^n (the n-D reference needs every "
                            "polytope posed; run the concatenation or give poses)",
                            w->name);
    if ((w->m != 2 && w->m != 3) || w->n <= w->m || w->n > FS_NMAX)
        return fs_error_set(err, FS_ERR_VALUE, "reference tracer: bad dimensions m = %d, n = %d", w->m, w->n);

    fs_ref_scene *s = calloc(1, sizeof *s);
    if (!s) return fs_error_set(err, FS_ERR_NOMEM, "reference tracer: out of memory");
    s->w = w;
    s->m = w->m;
    s->n = w->n;
    s->k = w->n - w->m;
    int n = s->n, m = s->m;

    int nsx = 0;
    for (int pi = 0; pi < w->npolytopes; pi++) {
        const fs_polytope *p = &w->polytopes[pi];
        for (int f = 0; f < p->nfacets; f++) nsx += m == 3 ? p->facets[f].nverts - 2 : 1;
    }
    for (int oi = 0; oi < w->nobjects; oi++) nsx += object_simplex_count(w, &w->objects[oi]);

    s->polys = calloc((size_t)(w->npolytopes > 0 ? w->npolytopes : 1), sizeof *s->polys);
    s->objects = calloc((size_t)(w->nobjects > 0 ? w->nobjects : 1), sizeof *s->objects);
    s->lights = calloc((size_t)(w->nlights > 0 ? w->nlights : 1), sizeof *s->lights);
    s->doors = calloc((size_t)(w->ndoors > 0 ? w->ndoors : 1), sizeof *s->doors);
    s->simplices = calloc((size_t)(nsx > 0 ? nsx : 1), sizeof *s->simplices);
    if (!s->polys || !s->objects || !s->lights || !s->doors || !s->simplices) {
        fs_ref_scene_destroy(s);
        return fs_error_set(err, FS_ERR_NOMEM, "reference tracer: out of memory");
    }

    /* Poses: tangents are frame columns 0..m-1, normals m..n-1 (fs_world.h). */
    for (int pi = 0; pi < w->npolytopes; pi++) {
        const fs_pose *pose = &w->polytopes[pi].pose;
        ref_poly *rp = &s->polys[pi];
        rp->origin = pose->origin;
        for (int i = 0; i < m; i++) rp->tan[i] = fs_mcol(n, &pose->frame, i);
        for (int j = 0; j < s->k; j++) rp->nrm[j] = fs_mcol(n, &pose->frame, m + j);
    }

    /* Facets: n-D outward normal, hyperplane offset, fan triangulation (m = 3) or the segment (m = 2). */
    for (int pi = 0; pi < w->npolytopes; pi++) {
        const fs_polytope *p = &w->polytopes[pi];
        ref_poly *rp = &s->polys[pi];
        rp->nfacets = p->nfacets;
        for (int f = 0; f < p->nfacets; f++) {
            const fs_facet *fc = &p->facets[f];
            ref_facet *rf = &rp->facets[f];
            rf->out = fs_vnormalize(n, fs_pose_dir(w, pi, fc->normal));
            fs_vec v0 = fs_pose_point(w, pi, p->verts[fc->verts[0]]);
            rf->offset = fs_vdot(n, rf->out, v0);
            rf->first_simplex = s->nsimplices;
            if (m == 3) {
                for (int i = 1; i + 1 < fc->nverts; i++) {
                    fs_vec v[3] = { v0, fs_pose_point(w, pi, p->verts[fc->verts[i]]),
                                    fs_pose_point(w, pi, p->verts[fc->verts[i + 1]]) };
                    make_simplex(s, pi, v, &s->simplices[s->nsimplices++]);
                }
            } else {
                fs_vec v[2] = { v0, fs_pose_point(w, pi, p->verts[fc->verts[1]]) };
                make_simplex(s, pi, v, &s->simplices[s->nsimplices++]);
            }
            rf->nsimplex = s->nsimplices - rf->first_simplex;
        }
    }

    /* Objects. */
    static const int box_quads[6][4] = { { 0, 2, 6, 4 }, { 1, 3, 7, 5 }, { 0, 1, 5, 4 }, { 2, 3, 7, 6 }, { 0, 1, 3, 2 }, { 4, 5, 7, 6 } };
    static const int rect_segs[4][2] = { { 0, 1 }, { 1, 3 }, { 3, 2 }, { 2, 0 } };
    for (int oi = 0; oi < w->nobjects; oi++) {
        const fs_object *o = &w->objects[oi];
        ref_object *ro = &s->objects[oi];
        int pi = o->polytope;
        ro->kind = o->kind;
        ro->first_simplex = s->nsimplices;
        if (o->kind == FS_OBJ_SPHERE) {
            ro->center = fs_pose_point(w, pi, o->center);
            ro->radius = o->radius;
            continue;
        }
        double lo[3], hi[3];
        if (o->kind == FS_OBJ_BOX) {
            for (int i = 0; i < 3; i++) {
                lo[i] = o->bmin[i];
                hi[i] = o->bmax[i];
            }
            fs_vec c[8];
            for (int i = 0; i < 8; i++) {
                double x[3];
                box_corner(o, i, x);
                if (m == 2) x[2] = 0.0;
                c[i] = fs_pose_point(w, pi, x);
            }
            if (m == 3) {
                for (int q = 0; q < 6; q++) {
                    const int *qd = box_quads[q];
                    fs_vec t0[3] = { c[qd[0]], c[qd[1]], c[qd[2]] };
                    fs_vec t1[3] = { c[qd[0]], c[qd[2]], c[qd[3]] };
                    make_simplex(s, pi, t0, &s->simplices[s->nsimplices++]);
                    make_simplex(s, pi, t1, &s->simplices[s->nsimplices++]);
                }
            } else {
                for (int q = 0; q < 4; q++) {
                    fs_vec sg[2] = { c[rect_segs[q][0]], c[rect_segs[q][1]] };
                    make_simplex(s, pi, sg, &s->simplices[s->nsimplices++]);
                }
            }
        } else {
            for (int i = 0; i < 3; i++) {
                lo[i] = INFINITY;
                hi[i] = -INFINITY;
            }
            for (int t = 0; t < o->tri_count; t++) {
                const fs_tri *tr = &w->tris[o->first_tri + t];
                fs_vec v[3];
                for (int j = 0; j < 3; j++) {
                    v[j] = fs_pose_point(w, pi, tr->v[j]);
                    for (int i = 0; i < 3; i++) {
                        lo[i] = fmin(lo[i], tr->v[j][i]);
                        hi[i] = fmax(hi[i], tr->v[j][i]);
                    }
                }
                make_simplex(s, pi, v, &s->simplices[s->nsimplices++]);
            }
            if (o->tri_count == 0)
                for (int i = 0; i < 3; i++) lo[i] = hi[i] = 0.0;
        }
        if (m == 2) lo[2] = hi[2] = 0.0;
        double mid[3], r2 = 0.0;
        for (int i = 0; i < 3; i++) {
            mid[i] = 0.5 * (lo[i] + hi[i]);
            r2 += 0.25 * (hi[i] - lo[i]) * (hi[i] - lo[i]);
        }
        ro->center = fs_pose_point(w, pi, mid);
        ro->radius = sqrt(r2) * (1.0 + 1e-9) + 1e-9;
        ro->nsimplex = s->nsimplices - ro->first_simplex;
    }

    for (int li = 0; li < w->nlights; li++) s->lights[li] = fs_pose_point(w, w->lights[li].polytope, w->lights[li].pos);

    /* Doors: the crossing rotation of docs/math.md, v1 = outward normal of the from-facet in R^n, v2 =
     * inward normal of the to-facet. Precomputed once per door; it is the same for every ray. */
    for (int d = 0; d < w->ndoors; d++) {
        const fs_door *dr = &w->doors[d];
        ref_door *rd = &s->doors[d];
        rd->v1 = s->polys[dr->from].facets[dr->facet].out;
        rd->v2 = fs_vscale(n, s->polys[dr->to].facets[dr->to_facet].out, -1.0);
        bool ok = true;
        rd->rot = fs_rot_between(n, rd->v1, rd->v2, &ok);
        if (!ok || fs_vdot(n, rd->v1, rd->v2) < -1.0 + 1e-12) {
            /* v2 = -v1: the next polytope folds back flat onto this one and both share one tangent
             * space. The rotation taking v1 to -v1 while fixing the facet is then the half turn in
             * span(v1, N) for any normal N of the polytope: it keeps the tangent space and flips only
             * the component along v1. */
            rd->folded = true;
            rd->rot = fs_rot_plane(n, rd->v1, s->polys[dr->from].nrm[0], REF_PI);
        }
        /* The patch in R^n (light-ray shadow rays test "inside THIS door" in n-D, ref_light.c). */
        rd->npatch = dr->npatch;
        for (int i = 0; i < dr->npatch; i++) rd->patch[i] = fs_pose_point(w, dr->from, dr->patch[i]);
        if (m == 3) {
            for (int i = 0; i < dr->npatch; i++) {
                fs_vec args[FS_NMAX];
                int na = 0;
                args[na++] = fs_vsub(n, rd->patch[(i + 1) % dr->npatch], rd->patch[i]);
                args[na++] = rd->v1;
                for (int j = 0; j < s->k; j++) args[na++] = s->polys[dr->from].nrm[j];
                rd->edge_nrm[i] = fs_vnormalize(n, fs_vcross(n, args));
            }
        }
    }
    *out = s;
    return FS_OK;
}

fs_mat fs_ref_scene_door_rotation(const fs_ref_scene *s, int door)
{
    return s->doors[door].rot;
}

double fs_ref_scene_door_agreement(const fs_ref_scene *s)
{
    /* E_B^T Rot E_A against the linear part of the door's homogeneous xform (docs/math.md). */
    double worst = 0.0;
    for (int d = 0; d < s->w->ndoors; d++) {
        const fs_door *dr = &s->w->doors[d];
        const ref_poly *a = &s->polys[dr->from], *b = &s->polys[dr->to];
        for (int j = 0; j < s->m; j++) {
            fs_vec col = fs_mvmul(s->n, s->n, &s->doors[d].rot, a->tan[j]);
            for (int i = 0; i < s->m; i++)
                worst = fmax(worst, fabs(fs_vdot(s->n, b->tan[i], col) - dr->xform[i][j]));
        }
    }
    return worst;
}

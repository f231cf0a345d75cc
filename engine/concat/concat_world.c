/* concat_world.c - the concatenation problem of a world, and the world with the computed poses and
 * joint polytopes (Section 5.2: a joint is a new polytope glued to both mating facets). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "concat_internal.h"

fs_status fs_concat_problem_from_world(const fs_world *w, fs_concat_problem **out, fs_error *err)
{
    *out = NULL;
    fs_concat_problem *p = fs_concat_problem_create(w->m);
    if (!p) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    int m = w->m;
    for (int i = 0; i < w->npolytopes; i++) {
        const fs_polytope *P = &w->polytopes[i];
        double v[FS_MAX_POLY_VERTS * 3];
        for (int k = 0; k < P->nverts; k++)
            for (int q = 0; q < m; q++) v[k * m + q] = P->verts[k][q];
        fs_error e2 = { 0 };
        fs_status st = P->nverts > FS_CONCAT_MAX_VERTS ? FS_ERR_LIMIT : fs_concat_add_body(p, P->name, P->nverts, v, NULL, &e2);
        if (st != FS_OK) {
            fs_concat_problem_destroy(p);
            return fs_error_set(err, st, "polytope \"%s\": cannot make a body of %d vertices%s%s", P->name, P->nverts,
                                e2.msg[0] ? ": " : "", e2.msg);
        }
        p->b[i].world_poly = i;
    }
    for (int i = 0; i < w->ndoors; i++) {
        const fs_door *d = &w->doors[i];
        if (d->twin < i) continue; /* one door of each twin pair */
        double pa[FS_MAX_PATCH_VERTS * 3], pb[FS_MAX_PATCH_VERTS * 3];
        for (int k = 0; k < d->npatch; k++) {
            double q[3];
            fs_door_map_point(d, d->patch[k], q);
            for (int c = 0; c < m; c++) {
                pa[k * m + c] = d->patch[k][c];
                pb[k * m + c] = q[c];
            }
        }
        int id;
        fs_error e2 = { 0 };
        fs_status st = fs_concat_add_door(p, d->from, d->to, d->npatch, pa, pb, &id, &e2);
        if (st != FS_OK) {
            fs_concat_problem_destroy(p);
            return fs_error_set(err, st == FS_ERR_NOMEM ? st : FS_ERR_GEOMETRY, "door %d (%s -> %s): patch not usable: %s", i,
                                w->polytopes[d->from].name, w->polytopes[d->to].name, e2.msg);
        }
        p->d[id].world_door = i;
        p->d[id].wfa = d->facet;
        p->d[id].wfb = d->to_facet;
    }
    *out = p;
    return FS_OK;
}

fs_status cc_world_add_polytope_like(fs_world *o, const fs_polytope *Q, const char *name, const double (*verts)[3],
                                     int *idx, fs_error *err)
{
    fs_status st;
    if (!name) name = Q->name;
    if (Q->is_box && !verts) st = fs_world_add_box(o, name, Q->box_size, Q->facets[0].material, idx, err);
    else {
        int fnv[FS_MAX_FACETS], fv[FS_MAX_FACETS * FS_MAX_FACET_VERTS], c = 0;
        for (int f = 0; f < Q->nfacets; f++) {
            fnv[f] = Q->facets[f].nverts;
            for (int k = 0; k < fnv[f]; k++) fv[c++] = Q->facets[f].verts[k];
        }
        st = fs_world_add_polytope(o, name, Q->nverts, verts ? verts : (const double(*)[3])Q->verts, Q->nfacets, fnv, fv,
                                   Q->facets[0].material, idx, err);
    }
    if (st != FS_OK) return st;
    for (int f = 0; f < Q->nfacets && f < o->polytopes[*idx].nfacets; f++) o->polytopes[*idx].facets[f].material = Q->facets[f].material;
    return FS_OK;
}

fs_status cc_world_copy_polytope(fs_world *o, const fs_world *w, int i, const char *name, const double (*verts)[3],
                                 int *idx, fs_error *err)
{
    const fs_polytope *Q = &w->polytopes[i];
    fs_status st = cc_world_add_polytope_like(o, Q, name, verts, idx, err);
    if (st == FS_OK) st = fs_world_copy_sky(o, *idx, w, i, err);
    for (int f = 0; f < Q->nfacets && st == FS_OK; f++) {
        int fi = Q->facets[f].uv_frame - 1;
        if (fi >= 0) st = fs_world_set_facet_uv(o, *idx, f, w->facet_uvs[fi].origin, w->facet_uvs[fi].u, w->facet_uvs[fi].v, err);
    }
    return st;
}

void cc_piece_name(const fs_world *w, const char *room, int k, char name[64])
{
    snprintf(name, 64, "%.56s_%c", room, (char)('1' + k));
    if (fs_world_find_polytope(w, name) >= 0) snprintf(name, 64, "%.52s_cut%c", room, (char)('1' + k));
}

fs_status cc_world_add_object_like(fs_world *o, const fs_world *w, const fs_object *ob, int poly, fs_error *err)
{
    /* a mesh's triangles go over as they are, with the file they came from (a saved level can then
     * refer to it instead of holding them) */
    return fs_world_copy_object(o, poly, w, (int)(ob - w->objects), err);
}

/* A new world of w's dimension with w's name, textures and materials (textures first: the materials
 * name them by index): where every world derived from w (split, posed) starts. */
fs_status cc_world_start_like(const fs_world *w, fs_world **out, fs_error *err)
{
    *out = NULL;
    fs_world *o = fs_world_create(w->m);
    if (!o) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    snprintf(o->name, sizeof o->name, "%s", w->name);
    fs_status st = fs_world_copy_textures(o, w, err);
    for (int i = 0; i < w->nmaterials && st == FS_OK; i++) st = fs_world_add_material(o, &w->materials[i], NULL, err);
    if (st != FS_OK) {
        fs_world_destroy(o);
        return st;
    }
    *out = o;
    return FS_OK;
}

fs_status cc_world_finish(fs_world *o, const fs_world *w, fs_status st, fs_world **out, fs_error *err)
{
    if (st == FS_OK) {
        o->render = w->render;
        st = fs_world_finalize(o, err);
    }
    if (st != FS_OK) {
        fs_world_destroy(o);
        return st;
    }
    *out = o;
    return FS_OK;
}

fs_status fs_concat_apply_to_world(const fs_world *w, const fs_concat_problem *p, const fs_concat_result *res,
                                   fs_world **out, fs_error *err)
{
    *out = NULL;
    int m = w->m;
    if (!res->origin || res->nbodies != p->nb) return fs_error_set(err, FS_ERR_VALUE, "no poses to apply");
    fs_world *o;
    fs_status st = cc_world_start_like(w, &o, err);
    if (st != FS_OK) return st;
#define TRY(x)                              \
    do {                                    \
        if ((st = (x)) != FS_OK) goto fail; \
    } while (0)
    for (int i = 0; i < w->npolytopes; i++) { /* the rooms keep their local frames */
        int idx;
        TRY(cc_world_copy_polytope(o, w, i, NULL, NULL, &idx, err));
    }
    /* joints: prisms over the door patch, facet 0 bottom, 1 top, then the sides */
    for (int b = w->npolytopes; b < p->nb; b++) {
        const cc_body *B = &p->b[b];
        int np = B->nv / 2;
        double v[FS_CONCAT_MAX_VERTS][3];
        memset(v, 0, sizeof v);
        for (int k = 0; k < B->nv; k++)
            for (int q = 0; q < m; q++) v[k][q] = B->v[k][q];
        int fnv[FS_MAX_FACETS], fv[FS_MAX_FACETS * FS_MAX_FACET_VERTS], nf = 0, c = 0;
        if (m == 2) {
            int F[4][2] = { { 0, 1 }, { 2, 3 }, { 0, 2 }, { 1, 3 } };
            for (int f = 0; f < 4; f++) {
                fnv[nf++] = 2;
                fv[c++] = F[f][0];
                fv[c++] = F[f][1];
            }
        } else {
            fnv[nf++] = np;
            for (int k = 0; k < np; k++) fv[c++] = k;
            fnv[nf++] = np;
            for (int k = 0; k < np; k++) fv[c++] = np + k;
            for (int k = 0; k < np; k++) {
                int k1 = (k + 1) % np;
                fnv[nf++] = 4;
                fv[c++] = k;
                fv[c++] = k1;
                fv[c++] = np + k1;
                fv[c++] = np + k;
            }
        }
        /* material of the first door's facet on the polytope it was cut from */
        int mat = 0;
        for (int d = 0; d < p->nd; d++)
            if (p->d[d].a == b && p->d[d].b < w->npolytopes) {
                mat = w->polytopes[p->d[d].b].facets[p->d[d].wfb].material;
                break;
            }
        int idx;
        TRY(fs_world_add_polytope(o, B->name, B->nv, (const double(*)[3])v, nf, fnv, fv, mat, &idx, err));
    }
    for (int d = 0; d < p->nd; d++) {
        const cc_door *D = &p->d[d];
        if (D->replaced) continue;
        int nd;
        TRY(fs_world_add_door(o, D->a, D->wfa, D->np, (const double(*)[3])D->pa, D->b, D->wfb, D->np,
                              (const double(*)[3])D->pb, NULL, &nd, err));
        /* a cut face of the source world stays one in the written level (fs_door.cut) */
        if (D->world_door >= 0 && w->doors[D->world_door].cut) TRY(fs_world_set_door_cut(o, nd, err));
    }
    for (int i = 0; i < w->nobjects; i++) TRY(cc_world_add_object_like(o, w, &w->objects[i], w->objects[i].polytope, err));
    for (int i = 0; i < w->nlights; i++) {
        const fs_light *L = &w->lights[i];
        TRY(fs_world_add_light(o, L->polytope, L->pos, L->color, L->intensity, L->falloff, err));
    }
    o->camera = w->camera;
    int n = res->n;
    for (int b = 0; b < p->nb; b++) {
        double org[FS_NMAX], tan[3 * FS_NMAX], nrm[FS_NMAX * FS_NMAX];
        for (int i = 0; i < n; i++) org[i] = res->origin[b].v[i];
        for (int j = 0; j < m; j++)
            for (int i = 0; i < n; i++) tan[j * n + i] = res->frame[b].m[i][j];
        for (int j = m; j < n; j++)
            for (int i = 0; i < n; i++) nrm[(j - m) * n + i] = res->frame[b].m[i][j];
        TRY(fs_world_set_pose(o, b, n, org, tan, nrm, err));
    }
#undef TRY
fail:
    return cc_world_finish(o, w, st, out, err);
}

void fs_concat_check_world(const fs_world *w, double *max_rot_err, double *max_link)
{
    int m = w->m, n = w->n;
    double re = 0, ml = 0;
    for (int i = 0; i < w->ndoors && w->has_poses; i++) {
        const fs_door *d = &w->doors[i];
        const fs_pose *A = &w->polytopes[d->from].pose, *B = &w->polytopes[d->to].pose;
        const double *na = w->polytopes[d->from].facets[d->facet].normal;
        const double *nb = w->polytopes[d->to].facets[d->to_facet].normal;
        fs_vec v1 = fs_vzero(), v2 = fs_vzero();
        for (int j = 0; j < m; j++) {
            v1 = fs_vmad(n, v1, fs_mcol(n, &A->frame, j), na[j]);
            v2 = fs_vmad(n, v2, fs_mcol(n, &B->frame, j), -nb[j]);
        }
        v1 = fs_vnormalize(n, v1);
        v2 = fs_vnormalize(n, v2);
        bool ok;
        fs_mat Rot = fs_rot_between(n, v1, v2, &ok);
        /* M = E_B^T Rot E_A against the door's linear part */
        for (int r = 0; r < m; r++)
            for (int c = 0; c < m; c++) {
                fs_vec ea = fs_mvmul(n, n, &Rot, fs_mcol(n, &A->frame, c));
                double v = fs_vdot(n, fs_mcol(n, &B->frame, r), ea);
                re = fmax(re, fabs(v - d->xform[r][c]));
            }
        for (int k = 0; k < d->npatch; k++) {
            double q[3];
            fs_door_map_point(d, d->patch[k], q);
            ml = fmax(ml, fs_vdist(n, fs_pose_point(w, d->from, d->patch[k]), fs_pose_point(w, d->to, q)));
        }
    }
    if (max_rot_err) *max_rot_err = re;
    if (max_link) *max_link = ml;
}

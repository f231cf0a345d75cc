/* nav_cam.c - the free camera of paper Sections 3.2 and 4.1 (and Appendix A for n-D): mouse look
 * by the cross-product update of Fig. 3, movement by a velocity, and crossing door patches.
 * Two independent implementations: intrinsic (door isometries, the authority) and n-D (poses,
 * eq. 7 and the general crossing rotation of docs/math.md), so tests can check that they agree. */
#include "nav_local.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#define NAV__DOOR_TOL 1e-6   /* same patch tolerance as the tracers (docs/shading.md) */
#define NAV__MAX_SEGMENTS 64 /* crossings + wall slides in one move */

/* ------------------------------------------------------------------ intrinsic */

static void cam__orthonormalize(fs_nav_cam *c, int m)
{
    if (m == 2) {
        c->view[2] = 0;
        fs_v3_normalize(c->view);
        fs_v3_set(c->up, 0, 0, 1);
    } else {
        fs_v3_normalize(c->view);
        fs_v3_mad(c->up, c->view, -fs_v3_dot(c->up, c->view), c->up);
        fs_v3_normalize(c->up);
    }
    fs_v3_cross(c->up, c->view, c->left); /* left = up x view (fs_camera_left) */
    fs_v3_normalize(c->left);
}

void fs_nav_cam_init(fs_nav_cam *c, const fs_world *w, int poly, const double pos[3], const double view[3],
                     const double up[3])
{
    memset(c, 0, sizeof *c);
    c->poly = poly;
    fs_v3_copy(c->pos, pos);
    fs_v3_copy(c->view, view);
    fs_v3_copy(c->up, up);
    cam__orthonormalize(c, w->m);
}

void fs_nav_cam_from_world(fs_nav_cam *c, const fs_world *w)
{
    fs_nav_cam_init(c, w, w->camera.polytope, w->camera.pos, w->camera.view, w->camera.up);
}

void fs_nav_cam_look(fs_nav_cam *c, int m, double a, double b)
{
    double v[3];
    if (m == 2) {
        /* Sec. 3.1: left = normal x view; the only look is yaw. */
        fs_v3_mad(c->view, c->left, a, v);
        v[2] = 0;
        fs_v3_normalize(v);
        fs_v3_copy(c->view, v);
        fs_v3_cross(c->up, c->view, c->left);
        fs_v3_normalize(c->left);
        return;
    }
    /* Fig. 3 (b)-(d): view' = normalize(view + a left + b up); left' = up x view'; up' = view' x left'. */
    fs_v3_mad(c->view, c->left, a, v);
    fs_v3_mad(v, c->up, b, v);
    fs_v3_normalize(v);
    double l[3], u[3];
    fs_v3_cross(c->up, v, l);
    fs_v3_normalize(l);
    fs_v3_cross(v, l, u);
    fs_v3_normalize(u);
    fs_v3_copy(c->view, v);
    fs_v3_copy(c->left, l);
    fs_v3_copy(c->up, u);
}

void fs_nav_cam_velocity(const fs_nav_cam *c, double fwd, double right, double upv, double dt, double out[3])
{
    for (int i = 0; i < 3; i++) out[i] = dt * (fwd * c->view[i] - right * c->left[i] + upv * c->up[i]);
}

int fs_nav_cam_move(fs_nav_cam *c, const fs_world *w, const double delta[3])
{
    double rem[3];
    fs_v3_copy(rem, delta);
    if (w->m == 2) rem[2] = 0;
    int crossed = 0;
    for (int seg = 0; seg < NAV__MAX_SEGMENTS; seg++) {
        if (fs_v3_len(rem) < 1e-15) break;
        const fs_polytope *P = &w->polytopes[c->poly];
        double t;
        int f = fs_polytope_exit(P, c->pos, rem, -1, &t);
        if (f < 0 || t >= 1.0) {
            fs_v3_add(c->pos, rem, c->pos);
            break;
        }
        double q[3], rest[3];
        fs_v3_mad(c->pos, rem, t, q);
        fs_v3_copy(rest, rem);
        fs_v3_scale(rest, 1.0 - t, rest);
        int d = fs_world_door_at(w, c->poly, f, q, NAV__DOOR_TOL);
        if (d >= 0) {
            /* Sec. 4.1: the intersection is the new position, the velocity is re-expressed in the next
             * polytope. The door's isometry is the intrinsic form of the crossing rotation (docs/math.md). */
            const fs_door *D = &w->doors[d];
            fs_door_map_point(D, q, c->pos);
            fs_door_map_dir(D, rest, rem);
            fs_door_map_dir(D, c->view, c->view);
            fs_door_map_dir(D, c->up, c->up);
            fs_door_map_dir(D, c->left, c->left);
            c->poly = D->to;
            crossed++;
        } else {
            /* A wall: stop on it and slide (the camera never leaves the manifold). */
            fs_v3_copy(c->pos, q);
            const double *n = P->facets[f].normal;
            fs_v3_mad(rest, n, -fs_v3_dot(rest, n), rem);
        }
    }
    c->crossings += crossed;
    return crossed;
}

void fs_nav_cam_to_camera(const fs_nav_cam *c, double fov_deg, fs_camera *out)
{
    memset(out, 0, sizeof *out);
    out->polytope = c->poly;
    fs_v3_copy(out->pos, c->pos);
    fs_v3_copy(out->view, c->view);
    fs_v3_copy(out->up, c->up);
    out->fov_deg = fov_deg;
}

/* ------------------------------------------------------------------ n-D */

static fs_vec nd__tangent(const fs_world *w, int poly, const double v[3])
{
    return fs_pose_dir(w, poly, v);
}

static double nd__det_sign(const fs_world *w, int poly)
{
    return fs_mdet(w->n, &w->polytopes[poly].pose.frame) < 0 ? -1.0 : 1.0;
}

/* Normals of a polytope: frame columns m..n-1. */
static int nd__normals(const fs_world *w, int poly, fs_vec *out)
{
    int k = 0;
    for (int j = w->m; j < w->n; j++) out[k++] = fs_mcol(w->n, &w->polytopes[poly].pose.frame, j);
    return k;
}

/* Project onto the polytope's tangent space: E E^T v. */
static fs_vec nd__proj_tangent(const fs_world *w, int poly, fs_vec v)
{
    int n = w->n;
    const fs_mat *F = &w->polytopes[poly].pose.frame;
    fs_vec r = fs_vzero();
    for (int j = 0; j < w->m; j++) {
        fs_vec e = fs_mcol(n, F, j);
        r = fs_vmad(n, r, e, fs_vdot(n, e, v));
    }
    return r;
}

bool fs_nav_cam_nd_init(fs_nav_cam_nd *c, const fs_world *w, const fs_nav_cam *from)
{
    memset(c, 0, sizeof *c);
    if (!w->has_poses || w->n <= w->m) return false;
    c->n = w->n;
    c->m = w->m;
    c->poly = from->poly;
    c->pos = fs_pose_point(w, from->poly, from->pos);
    c->view = nd__tangent(w, from->poly, from->view);
    c->up = nd__tangent(w, from->poly, from->up);
    c->left = nd__tangent(w, from->poly, from->left);
    return true;
}

/* left from view (and up) by eq. 7 with the normals last, sign fixed to left = up x view locally. */
static fs_vec nd__left(const fs_world *w, int poly, fs_vec up, fs_vec view)
{
    int n = w->n;
    fs_vec args[FS_NMAX];
    int k = 0;
    if (w->m == 3) args[k++] = up;
    args[k++] = view;
    k += nd__normals(w, poly, args + k);
    fs_vec l = fs_vcross(n, args);
    double s = nd__det_sign(w, poly) * (w->m == 2 ? -1.0 : 1.0);
    return fs_vnormalize(n, fs_vscale(n, l, s));
}

void fs_nav_cam_nd_look(fs_nav_cam_nd *c, const fs_world *w, double a, double b)
{
    int n = c->n;
    fs_vec v = fs_vmad(n, c->view, c->left, a);
    if (c->m == 3) v = fs_vmad(n, v, c->up, b);
    v = fs_vnormalize(n, v);
    fs_vec l = nd__left(w, c->poly, c->up, v);
    c->view = v;
    c->left = l;
    if (c->m == 3) {
        /* up' = cross(view', left', normals...) (the paper's cross(view', normal, left') up to the
         * order of arguments, which only flips the sign). */
        fs_vec args[FS_NMAX];
        int k = 0;
        args[k++] = v;
        args[k++] = l;
        k += nd__normals(w, c->poly, args + k);
        c->up = fs_vnormalize(n, fs_vscale(n, fs_vcross(n, args), nd__det_sign(w, c->poly)));
    }
}

fs_vec fs_nav_cam_nd_velocity(const fs_nav_cam_nd *c, double fwd, double right, double upv, double dt)
{
    int n = c->n;
    fs_vec r = fs_vscale(n, c->view, dt * fwd);
    r = fs_vmad(n, r, c->left, -dt * right);
    if (c->m == 3) r = fs_vmad(n, r, c->up, dt * upv);
    return r;
}

static void nd__reorthonormalize(fs_nav_cam_nd *c, const fs_world *w)
{
    int n = c->n;
    fs_vec b[3];
    int k = 0;
    b[k++] = nd__proj_tangent(w, c->poly, c->view);
    if (c->m == 3) b[k++] = nd__proj_tangent(w, c->poly, c->up);
    b[k++] = nd__proj_tangent(w, c->poly, c->left);
    fs_gram_schmidt(n, k, b, 1e-12);
    c->view = b[0];
    if (c->m == 3) {
        c->up = b[1];
        c->left = b[2];
    } else c->left = b[1];
}

int fs_nav_cam_nd_move(fs_nav_cam_nd *c, const fs_world *w, fs_vec delta)
{
    int n = c->n;
    fs_vec rem = delta;
    int crossed = 0;
    for (int seg = 0; seg < NAV__MAX_SEGMENTS; seg++) {
        if (fs_vnorm(n, rem) < 1e-15) break;
        const fs_polytope *P = &w->polytopes[c->poly];
        fs_vec rel = fs_vsub(n, c->pos, P->pose.origin);
        /* Exit through the facet hyperplanes, written in R^n: (E n_f).(p - o) = d_f. This is the gamma
         * of eq. (4) for the facet's simplices, taken over the whole facet plane at once. */
        int best = -1;
        double bt = INFINITY;
        fs_vec bn = fs_vzero();
        for (int f = 0; f < P->nfacets; f++) {
            fs_vec nf = nd__tangent(w, c->poly, P->facets[f].normal);
            double dn = fs_vdot(n, nf, rem);
            if (dn <= 0) continue;
            double tt = (P->facets[f].offset - fs_vdot(n, nf, rel)) / dn;
            if (tt < bt) {
                bt = tt;
                best = f;
                bn = nf;
            }
        }
        if (best >= 0 && bt < 0) bt = 0;
        if (best < 0 || bt >= 1.0) {
            c->pos = fs_vadd(n, c->pos, rem);
            break;
        }
        fs_vec q = fs_vmad(n, c->pos, rem, bt);
        fs_vec rest = fs_vscale(n, rem, 1.0 - bt);
        double ql[3];
        fs_pose_local_point(w, c->poly, q, ql);
        int d = fs_world_door_at(w, c->poly, best, ql, NAV__DOOR_TOL);
        if (d >= 0) {
            const fs_door *D = &w->doors[d];
            /* docs/math.md: v1 = outward unit normal of the facet in the current polytope, v2 = inward unit
             * normal of the mating facet in the next one; rotate by angle(v1, v2) in their plane,
             * identity on the complement (eq. 5-6 only hold at right angles). */
            fs_vec v1 = bn;
            fs_vec v2 = fs_vscale(n, nd__tangent(w, D->to, w->polytopes[D->to].facets[D->to_facet].normal), -1.0);
            bool ok = true;
            fs_mat R = fs_rot_between(n, v1, v2, &ok);
            if (!ok) {
                /* v2 = -v1: the next polytope folds back onto this one's flat. Any half turn in a plane
                 * of v1 and a normal maps the tangent space correctly (the normal's sign is not seen
                 * by tangent vectors): use the first normal. */
                fs_vec N[FS_NMAX];
                nd__normals(w, c->poly, N);
                R = fs_rot_plane(n, v1, N[0], M_PI);
            }
            rem = fs_mvmul(n, n, &R, rest);
            c->view = fs_mvmul(n, n, &R, c->view);
            c->up = fs_mvmul(n, n, &R, c->up);
            c->left = fs_mvmul(n, n, &R, c->left);
            c->poly = D->to;
            /* Appendix A: project back onto the (new) polytope; with exact poses this changes nothing,
             * with residual gaps it removes the drift off the flat. */
            const fs_polytope *B = &w->polytopes[c->poly];
            fs_vec qr = fs_vsub(n, q, B->pose.origin);
            c->pos = fs_vadd(n, B->pose.origin, nd__proj_tangent(w, c->poly, qr));
            rem = nd__proj_tangent(w, c->poly, rem);
            nd__reorthonormalize(c, w);
            crossed++;
        } else {
            c->pos = q;
            rem = fs_vmad(n, rest, bn, -fs_vdot(n, rest, bn));
        }
    }
    c->crossings += crossed;
    return crossed;
}

void fs_nav_cam_nd_errors(const fs_nav_cam_nd *c, const fs_world *w, double *orth_err, double *tangent_err)
{
    int n = c->n;
    fs_vec b[3];
    int k = 0;
    b[k++] = c->view;
    if (c->m == 3) b[k++] = c->up;
    b[k++] = c->left;
    double oe = 0, te = 0;
    for (int i = 0; i < k; i++)
        for (int j = 0; j < k; j++) oe = fmax(oe, fabs(fs_vdot(n, b[i], b[j]) - (i == j ? 1.0 : 0.0)));
    fs_vec N[FS_NMAX];
    int nn = nd__normals(w, c->poly, N);
    fs_vec rel = fs_vsub(n, c->pos, w->polytopes[c->poly].pose.origin);
    for (int j = 0; j < nn; j++) {
        for (int i = 0; i < k; i++) te = fmax(te, fabs(fs_vdot(n, N[j], b[i])));
        te = fmax(te, fabs(fs_vdot(n, N[j], rel)));
    }
    if (orth_err) *orth_err = oe;
    if (tangent_err) *tangent_err = te;
}

double fs_nav_cam_compare(const fs_world *w, const fs_nav_cam *a, const fs_nav_cam_nd *b)
{
    if (a->poly != b->poly) return INFINITY;
    int n = b->n;
    double e = fs_vdist(n, fs_pose_point(w, a->poly, a->pos), b->pos);
    e = fmax(e, fs_vdist(n, fs_pose_dir(w, a->poly, a->view), b->view));
    e = fmax(e, fs_vdist(n, fs_pose_dir(w, a->poly, a->left), b->left));
    if (b->m == 3) e = fmax(e, fs_vdist(n, fs_pose_dir(w, a->poly, a->up), b->up));
    return e;
}

/* test_ref_light.c - shadow rays of light-ray paths in the n-D reference (paper Section 4.2, Fig. 7;
 * docs/lighting.md), checked against the intrinsic CPU shadow ray fs_light_visible and against the
 * flat (unfolded) picture of Fig. 7c worked out by hand:
 *  (a) every level with poses (house3_2d, house3_4d, ring8_4d): at the hit points of primary rays from
 *      several cameras, the n-D verdict (fs_ref_shadow_path) per (hit, path) against fs_light_visible;
 *      and a frame rendered with fs_ref_options.paths against an intrinsic shading built on
 *      fs_light_visible (ids exactly, colours to 1e-5);
 *  (b) the three-room house (Fig. 8) with exact poses, the light in room W reaching room Y directly
 *      through door C and via room X through A and B (Fig. 7f: two paths, each contributing on its
 *      own), a pillar in X and one in W casting the two shadows: the lit / blocked pattern on Y's
 *      floor against the unfolded plane, and the light mask of shaded hits;
 *  (c) Fig. 7d (the segment leaves through the wall around a door patch: empty space) and Fig. 7e
 *      (through another door, into a polytope off the path: the via-X path where C is crossed).
 * Run with a level folder argument or FS_CONTENT_DIR; prints the agreement figures. */
#include "fs_level.h"
#include "ref_worlds.h"

#define SHADE_TOL 1e-5

/* ---------------------------------------------------------------- (a) the levels */

typedef struct agree_stats {
    long long hits, pairs, same_vis, same_lit, nd_lit_only, intr_lit_only, grazing;
    long long lit_pairs;
    int pixels, id_diff;
    double max_rgb;
    int kept;
} agree_stats;

/* The intrinsic shading of a hit (docs/lighting.md "Phong with paths") from fs_light_visible in
 * local coordinates; the checker parity is taken from the n-D id (it is not about light). */
static void intrinsic_shade(const fs_world *w, const fs_light_paths *lp, const fs_ref_hit *hit, uint32_t nd_id,
                            float rgb[3], uint32_t *id)
{
    if (hit->end != FS_REF_END_OBJECT && hit->end != FS_REF_END_WALL) {
        for (int i = 0; i < 3; i++) rgb[i] = w->render.background[i];
        *id = FS_ID_BACKGROUND;
        return;
    }
    int n = w->n, p = hit->poly;
    int mi = hit->end == FS_REF_END_OBJECT ? w->objects[hit->object].material : w->polytopes[p].facets[hit->facet].material;
    const fs_material *mat = &w->materials[mi];
    int parity = (int)FS_ID_PARITY(nd_id);
    const float *kd = parity ? mat->checker_color : mat->diffuse;
    fs_vec Nn = hit->normal;
    if (fs_vdot(n, Nn, hit->dir) > 0.0) Nn = fs_vscale(n, Nn, -1.0);
    double q[3], N[3], V[3], o[3];
    fs_pose_local_point(w, p, hit->point, q);
    fs_pose_local_dir(w, p, Nn, N);
    fs_pose_local_dir(w, p, fs_vscale(n, hit->dir, -1.0), V);
    for (int i = 0; i < 3; i++) o[i] = q[i] + FS_LIGHT_SHADOW_OFFSET * N[i];
    float kd_tex[3];
    if (mat->texture > 0) {
        /* textures (docs/shading.md "Textures"): kd times the texel colour at the ray-cone level of
         * hit->spread, from the local hit point */
        const fs_texture *tx = &w->textures[mat->texture - 1];
        double uv[2] = { 0, 0 }, dens = 0;
        if (hit->end == FS_REF_END_WALL) {
            double fo[3], a[3], b[3];
            fs_facet_uv_frame(w, p, hit->facet, fo, a, b, &dens);
            for (int i = 0; i < 3; i++) {
                uv[0] += (q[i] - fo[i]) * a[i];
                uv[1] += (q[i] - fo[i]) * b[i];
            }
        } else if (hit->tri >= 0) {
            fs_tri_uv(&w->tris[w->objects[hit->object].first_tri + hit->tri], q, uv, &dens);
        }
        double cosv = fabs(N[0] * V[0] + N[1] * V[1] + N[2] * V[2]);
        float tc[3];
        fs_texture_sample(tx, uv[0], uv[1], fs_texture_level(tx, hit->distance * hit->spread, dens, cosv), tc);
        for (int i = 0; i < 3; i++) kd_tex[i] = kd[i] * tc[i];
        kd = kd_tex;
    }
    double col[3];
    for (int i = 0; i < 3; i++) col[i] = (double)w->render.ambient[i] * kd[i];
    unsigned mask = 0;
    for (int k = 0; k < lp->poly_count[p]; k++) {
        int pi = lp->poly_first[p] + k;
        double I[3], d = 0;
        if (fs_light_visible(w, lp, pi, p, q, N, I, &d) != FS_LIGHT_LIT || !(d > 0)) continue;
        const fs_light *L = &w->lights[lp->paths[pi].light];
        double Lu[3], R[3], ndl = 0, rv = 0;
        for (int i = 0; i < 3; i++) Lu[i] = (I[i] - o[i]) / d;
        for (int i = 0; i < 3; i++) ndl += N[i] * Lu[i];
        for (int i = 0; i < 3; i++) R[i] = 2 * ndl * N[i] - Lu[i];
        for (int i = 0; i < 3; i++) rv += R[i] * V[i];
        double spec = pow(fmax(rv, 0.0), mat->shininess);
        double att = L->intensity / (1.0 + L->falloff * d * d);
        if (k < 4) mask |= 1u << k;
        for (int i = 0; i < 3; i++) col[i] += L->color[i] * att * (kd[i] * ndl + mat->specular[i] * spec);
    }
    for (int i = 0; i < 3; i++) rgb[i] = (float)col[i];
    *id = FS_ID_MAKE(p, hit->surface, mask, parity);
}

/* Is the intrinsic verdict at q unstable under a move of 1e-6 (a grazing segment: the point's shadow
 * ray passes within the tolerances of a door edge or an object silhouette)? */
static bool grazing(const fs_world *w, const fs_light_paths *lp, int path, int p, const double q[3], const double N[3],
                    fs_light_vis v0)
{
    static const double eps[3] = { 1e-6, -1e-6, 3e-6 };
    for (int a = 0; a < w->m; a++)
        for (int e = 0; e < 3; e++) {
            double q2[3] = { q[0], q[1], q[2] };
            q2[a] += eps[e];
            if ((fs_light_visible(w, lp, path, p, q2, N, NULL, NULL) == FS_LIGHT_LIT) != (v0 == FS_LIGHT_LIT)) return true;
        }
    return false;
}

static void compare_hit(const fs_world *w, const fs_ref_scene *s, const fs_light_paths *lp, const fs_ref_hit *hit,
                        const char *level, agree_stats *st)
{
    if (hit->end != FS_REF_END_OBJECT && hit->end != FS_REF_END_WALL) return;
    int n = w->n, p = hit->poly;
    st->hits++;
    fs_vec Nn = hit->normal;
    if (fs_vdot(n, Nn, hit->dir) > 0.0) Nn = fs_vscale(n, Nn, -1.0);
    double q[3], N[3];
    fs_pose_local_point(w, p, hit->point, q);
    fs_pose_local_dir(w, p, Nn, N);
    for (int k = 0; k < lp->poly_count[p]; k++) {
        int pi = lp->poly_first[p] + k;
        fs_vec Ind;
        double dnd = 0, dl = 0, Il[3];
        fs_light_vis vn = fs_ref_shadow_path(s, lp, pi, p, hit->point, &Nn, &Ind, &dnd);
        fs_light_vis vi = fs_light_visible(w, lp, pi, p, q, N, Il, &dl);
        st->pairs++;
        if (vi == FS_LIGHT_LIT) st->lit_pairs++;
        if (vn == vi) st->same_vis++;
        bool ln = vn == FS_LIGHT_LIT, li = vi == FS_LIGHT_LIT;
        if (ln == li) {
            st->same_lit++;
            CHECK_NEAR(dnd, dl, 1e-9 * (1 + dl));
            continue;
        }
        if (ln) st->nd_lit_only++;
        else st->intr_lit_only++;
        bool gz = grazing(w, lp, pi, p, q, N, vi);
        if (gz) st->grazing++;
        if (st->kept++ < 8)
            printf("  %s: disagreement poly %d path %d (%d doors): n-D %s, intrinsic %s, q = (%.9g %.9g %.9g)%s\n", level,
                   p, pi, lp->paths[pi].door_count, fs_light_vis_name(vn), fs_light_vis_name(vi), q[0], q[1], q[2],
                   gz ? " [grazing: the intrinsic verdict flips within 3e-6]" : "");
    }
}

/* Cameras: the level's, and from each polytope's centroid four (m = 3: six) directions. */
static int make_cameras(const fs_world *w, fs_camera *cams, int maxc)
{
    int nc = 0;
    cams[nc++] = w->camera;
    for (int p = 0; p < w->npolytopes && nc < maxc; p++) {
        const fs_polytope *P = &w->polytopes[p];
        double c[3] = { 0, 0, 0 };
        for (int v = 0; v < P->nverts; v++)
            for (int i = 0; i < 3; i++) c[i] += P->verts[v][i] / P->nverts;
        int nd = w->m == 3 ? 6 : 4;
        for (int k = 0; k < nd && nc < maxc; k++) {
            fs_camera cm;
            memset(&cm, 0, sizeof cm);
            cm.polytope = p;
            memcpy(cm.pos, c, sizeof c);
            double th = 2 * RW_PI * (k + 0.37) / nd;
            cm.view[0] = cos(th);
            cm.view[1] = sin(th);
            cm.view[2] = w->m == 3 ? (k % 2 ? -0.35 : 0.2) : 0.0;
            cm.up[2] = 1;
            cm.fov_deg = 80;
            fs_camera_orthonormalize(&cm, w->m);
            cams[nc++] = cm;
        }
    }
    return nc;
}

static void check_level(const char *dir, const char *name)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s.json", dir, name);
    fs_world *w = NULL;
    fs_error e;
    fs_status st = fs_level_load(path, &w, &e);
    RW_CHECK_OK(st, e);
    if (st != FS_OK) return;
    CHECK(w->has_poses);
    fs_light_paths *lp = NULL;
    st = fs_light_paths_build(w, NULL, &lp, &e);
    RW_CHECK_OK(st, e);
    fs_ref_scene *s = NULL;
    st = fs_ref_scene_create(w, &s, &e);
    RW_CHECK_OK(st, e);
    if (!lp || !s) {
        fs_light_paths_destroy(lp);
        fs_ref_scene_destroy(s);
        fs_world_destroy(w);
        return;
    }
    agree_stats ag;
    memset(&ag, 0, sizeof ag);
    fs_camera cams[64];
    int nc = make_cameras(w, cams, 64);
    const int W = 40, H = 30;
    for (int ci = 0; ci < nc; ci++) {
        fs_ref_camera rc;
        st = fs_ref_camera_setup(s, &cams[ci], &rc, &e);
        RW_CHECK_OK(st, e);
        if (st != FS_OK) continue;
        for (int j = 0; j < H; j++)
            for (int i = 0; i < W; i++) {
                fs_ref_hit hit;
                fs_vec d = fs_ref_camera_ray(&rc, W, H, i + 0.5, j + 0.5);
                st = fs_ref_scene_trace(s, rc.poly, rc.origin, d, w->render.max_crossings, w->render.max_distance, &hit, &e);
                if (st == FS_OK) compare_hit(w, s, lp, &hit, name, &ag);
            }
    }

    /* The frame with fs_ref_options.paths against the intrinsic shading of the same primary hits. */
    const int FW = 64, FH = 48;
    fs_frame *fr = fs_frame_create(FW, FH);
    fs_ref_options opt = { .threads = 0, .paths = lp };
    fs_ref_stats rs;
    st = fs_ref_render_ex(w, NULL, fr, &opt, &rs, NULL, NULL, &e);
    RW_CHECK_OK(st, e);
    fs_ref_camera rc;
    st = fs_ref_camera_setup(s, &w->camera, &rc, &e);
    RW_CHECK_OK(st, e);
    unsigned masks_seen = 0;
    for (int j = 0; j < FH; j++)
        for (int i = 0; i < FW; i++) {
            fs_ref_hit hit;
            fs_vec d = fs_ref_camera_ray(&rc, FW, FH, i + 0.5, j + 0.5);
            fs_ref_scene_trace(s, rc.poly, rc.origin, d, w->render.max_crossings, w->render.max_distance, &hit, &e);
            hit.spread = 2.0 * tan(0.5 * w->camera.fov_deg * M_PI / 180.0) / FH; /* as fs_ref_render sets it */
            size_t px = (size_t)j * FW + (size_t)i;
            float rgb[3];
            uint32_t id;
            intrinsic_shade(w, lp, &hit, fr->id[px], rgb, &id);
            ag.pixels++;
            if (id != fr->id[px]) ag.id_diff++;
            masks_seen |= FS_ID_LIGHTMASK(fr->id[px]);
            for (int c = 0; c < 3; c++) ag.max_rgb = fmax(ag.max_rgb, fabs((double)rgb[c] - fr->rgb[3 * px + c]));
        }
    printf("%s: %d paths; %lld hit points, %lld (hit, path) pairs (%lld lit): verdict agreement %.4f%% (reason), "
           "%.4f%% (lit / not lit); n-D-only lit %lld, intrinsic-only lit %lld (%lld grazing); "
           "frame %dx%d: %d of %d ids differ, max |rgb| diff %.2g; render %.3f s, %llu shadow rays, drift %.2g\n",
           name, lp->npaths, ag.hits, ag.pairs, ag.lit_pairs, 100.0 * ag.same_vis / (double)(ag.pairs ? ag.pairs : 1),
           100.0 * ag.same_lit / (double)(ag.pairs ? ag.pairs : 1), ag.nd_lit_only, ag.intr_lit_only, ag.grazing, FW, FH,
           ag.id_diff, ag.pixels, ag.max_rgb, rs.seconds, (unsigned long long)rs.shadow_rays, rs.max_drift);
    CHECK(ag.pairs > 1000);
    CHECK(ag.lit_pairs > 100);
    CHECK(masks_seen != 0);
    /* Disagreements must be grazing ones, and rare. */
    CHECK_EQ_INT(ag.nd_lit_only + ag.intr_lit_only, ag.grazing);
    CHECK((double)ag.same_lit >= 0.999 * (double)ag.pairs);
    CHECK(ag.id_diff <= ag.pixels / 500);
    CHECK(ag.id_diff > 0 || ag.max_rgb <= SHADE_TOL);
    fs_frame_destroy(fr);
    fs_ref_scene_destroy(s);
    fs_light_paths_destroy(lp);
    fs_world_destroy(w);
}

/* ---------------------------------------------------------------- (b), (c) hand-built worlds */

/* Posed box room: local axis j goes along R^n axis axes[j] (sign sg[j]) from origin org. */
static void pose_room(fs_world *w, int poly, int n, const int *axes, const int *sg, const double *org, const fs_mat *rot,
                      fs_vec shift)
{
    double o[FS_NMAX] = { 0 }, tan[3 * FS_NMAX] = { 0 };
    fs_vec ov = fs_vzero();
    for (int i = 0; i < n; i++) ov.v[i] = org ? org[i] : 0.0;
    ov = fs_vadd(n, fs_mvmul(n, n, rot, ov), shift);
    for (int i = 0; i < n; i++) o[i] = ov.v[i];
    for (int j = 0; j < w->m; j++) {
        fs_vec t = fs_vzero();
        t.v[axes[j]] = sg ? sg[j] : 1.0;
        t = fs_mvmul(n, n, rot, t);
        for (int i = 0; i < n; i++) tan[j * n + i] = t.v[i];
    }
    fs_error e;
    fs_status st = fs_world_set_pose(w, poly, n, o, tan, NULL, &e);
    RW_CHECK_OK(st, e);
}

static bool seg_hits_rect(double ax, double ay, double bx, double by, const double r[4], double margin, bool *close)
{
    /* Slab test of the 2-D segment a->b against [r0, r1] x [r2, r3], and whether it passes within margin
     * of the rectangle's boundary (an ambiguous case the test skips). */
    double t0 = 0, t1 = 1, d[2] = { bx - ax, by - ay }, a[2] = { ax, ay };
    double lo[2] = { r[0], r[2] }, hi[2] = { r[1], r[3] };
    bool hit = true;
    for (int i = 0; i < 2 && hit; i++) {
        if (fabs(d[i]) < 1e-15) {
            if (a[i] < lo[i] || a[i] > hi[i]) hit = false;
            continue;
        }
        double u = (lo[i] - a[i]) / d[i], v = (hi[i] - a[i]) / d[i];
        if (u > v) {
            double tt = u;
            u = v;
            v = tt;
        }
        t0 = fmax(t0, u);
        t1 = fmin(t1, v);
        if (t0 > t1) hit = false;
    }
    /* closeness: distance from the segment to the four corners */
    double cx[4] = { r[0], r[1], r[0], r[1] }, cy[4] = { r[2], r[2], r[3], r[3] };
    for (int k = 0; k < 4; k++) {
        double px = cx[k] - ax, py = cy[k] - ay, ll = d[0] * d[0] + d[1] * d[1];
        double t = fmin(1, fmax(0, (px * d[0] + py * d[1]) / ll));
        if (hypot(px - t * d[0], py - t * d[1]) < margin) *close = true;
    }
    return hit;
}

/* The three-room house of Fig. 8 as three faces of the corner of [0,L]^(m+1) (see rw_build_house),
 * carried into R^n by a rotation. Only room W has a light; a pillar in X and one in W. */
static fs_world *build_house_lit(int m, int n, unsigned long long seed, const double light[3], const double pillar_x[4],
                                 const double pillar_w[4], const double pillar_w2[4])
{
    const double L = 4.0;
    fs_world *w = fs_world_create(m);
    int F = m;
    fs_mat q = fs_mident(n);
    fs_vec shift = fs_vzero();
    if (seed) {
        q = rw_random_rotation(n, &seed);
        for (int i = 0; i < n; i++) shift.v[i] = 4.0 * fs_test_rand(&seed) - 2.0;
    }
    int mat = rw_material(w, "wall", 0.8f, 0.8f, 0.8f);
    int red = rw_material(w, "red", 0.9f, 0.2f, 0.2f);
    double size[3] = { L, L, L };
    const char *names[3] = { "W", "X", "Y" };
    int axes[3][3] = { { 0, 1, 2 }, { F, 1, 2 }, { 0, F, 2 } };
    fs_error e;
    for (int r = 0; r < 3; r++) {
        int idx;
        fs_status st = fs_world_add_box(w, names[r], size, mat, &idx, &e);
        RW_CHECK_OK(st, e);
        pose_room(w, idx, n, axes[r], NULL, NULL, &q, shift);
    }
    double hz = m == 3 ? L : 0.0;
    double bx0[3] = { pillar_x[0], pillar_x[2], 0 }, bx1[3] = { pillar_x[1], pillar_x[3], hz };
    double bw0[3] = { pillar_w[0], pillar_w[2], 0 }, bw1[3] = { pillar_w[1], pillar_w[3], hz };
    fs_status st = fs_world_add_box_object(w, 1, bx0, bx1, red, "pillar_x", &e);
    RW_CHECK_OK(st, e);
    st = fs_world_add_box_object(w, 0, bw0, bw1, red, "pillar_w", &e);
    RW_CHECK_OK(st, e);
    double bv0[3] = { pillar_w2[0], pillar_w2[2], 0 }, bv1[3] = { pillar_w2[1], pillar_w2[3], hz };
    st = fs_world_add_box_object(w, 0, bv0, bv1, red, "pillar_w2", &e);
    RW_CHECK_OK(st, e);
    float white[3] = { 1, 1, 1 };
    st = fs_world_add_light(w, 0, light, white, 1.0f, 0.05f, &e);
    RW_CHECK_OK(st, e);
    int pairs[3][4] = { { 0, FS_BOX_NX, 1, FS_BOX_NX }, { 1, FS_BOX_NY, 2, FS_BOX_NX }, { 2, FS_BOX_NY, 0, FS_BOX_NY } };
    for (int d = 0; d < 3; d++) {
        st = fs_world_add_door(w, pairs[d][0], pairs[d][1], 0, NULL, pairs[d][2], pairs[d][3], 0, NULL, NULL, NULL, &e);
        RW_CHECK_OK(st, e);
    }
    rw_default_render(w);
    /* m = 3: looking down at Y's floor; m = 2: at Y's two walls (its other two are the doors B, C) */
    if (m == 3) rw_camera(w, 2, 3.5, 3.5, 3.0, -1, -1, -1.2, 80);
    else rw_camera(w, 2, 0.5, 0.5, 0.0, 1, 1, 0.0, 80);
    st = fs_world_finalize(w, &e);
    RW_CHECK_OK(st, e);
    return w;
}

/* (b) and (c, Fig. 7e): points of room Y against the unfolded plane of W (Fig. 7c). Y's point (a, b)
 * is at (a, -b) unfolded across C and at (-b, -a) unfolded across B then A; X's point (a', b') is at
 * (-a', b'). So the light l reaches (a, b) of Y directly (through C) unless pillar W is in the way,
 * and via X iff the unfolded segment passes left of the corner (a l_x < b l_y), then through pillar X
 * and pillar W; otherwise the via-X shadow ray leaves Y through C, a door off its path (Fig. 7e). */
static void check_house(int m, int n, unsigned long long seed)
{
    const double light[3] = { 2.6, 1.4, m == 3 ? 2.5 : 0.0 };
    const double px[4] = { 1.0, 1.5, 0.1, 0.45 };  /* pillar in X: a' range, b' range */
    const double pw[4] = { 0.3, 0.6, 0.5, 0.7 };   /* pillar in W, near door A: in the way of both paths */
    const double pw2[4] = { 1.5, 1.9, 0.15, 0.4 }; /* pillar in W near door C: in the way of direct rays only */
    fs_world *w = build_house_lit(m, n, seed, light, px, pw, pw2);
    fs_error e;
    fs_light_paths *lp = NULL;
    fs_status st = fs_light_paths_build(w, NULL, &lp, &e);
    RW_CHECK_OK(st, e);
    fs_ref_scene *s = NULL;
    st = fs_ref_scene_create(w, &s, &e);
    RW_CHECK_OK(st, e);
    if (!lp || !s) {
        fs_light_paths_destroy(lp);
        fs_ref_scene_destroy(s);
        fs_world_destroy(w);
        return;
    }
    int dWX = rw_door_of(w, 0, FS_BOX_NX), dXY = rw_door_of(w, 1, FS_BOX_NY), dWY = rw_door_of(w, 0, FS_BOX_NY);
    int seqC[1] = { dWY }, seqX[2] = { dWX, dXY };
    int pC = fs_light_paths_find(lp, 2, 0, 1, seqC), pX = fs_light_paths_find(lp, 2, 0, 2, seqX);
    CHECK(pC >= 0);
    CHECK(pX >= 0);
    if (pC < 0 || pX < 0) {
        fs_light_paths_destroy(lp);
        fs_ref_scene_destroy(s);
        fs_world_destroy(w);
        return;
    }
    int slotC = pC - lp->poly_first[2], slotX = pX - lp->poly_first[2];
    int count[2][2] = { { 0, 0 }, { 0, 0 } }, wrong_door = 0, blocked_x = 0, blocked_w = 0, tested = 0, mask_checked = 0;
    const int G = 24;
    for (int gi = 0; gi < G; gi++)
        for (int gj = 0; gj < G; gj++) {
            double a = 4.0 * (gi + 0.5) / G, b = 4.0 * (gj + 0.5) / G;
            /* m = 3: a point on Y's floor, normal up; m = 2: inside Y, no normal. */
            double ql[3] = { a, b, 0.0 }, nl[3] = { 0, 0, 1 };
            fs_vec q = fs_pose_point(w, 2, ql), N = fs_vnormalize(n, fs_pose_dir(w, 2, nl));
            const fs_vec *Np = m == 3 ? &N : NULL;
            bool close = false;
            /* direct: unfolded (a, -b) -> light */
            bool hc1 = seg_hits_rect(a, -b, light[0], light[1], pw, 1e-3, &close);
            bool hc2 = seg_hits_rect(a, -b, light[0], light[1], pw2, 1e-3, &close);
            bool lit_c = !hc1 && !hc2;
            /* via X: unfolded (-b, -a) -> light */
            double cross = a * light[0] - b * light[1];
            if (fabs(cross) < 1e-2) close = true;
            bool in_x = cross < 0;
            bool hx = seg_hits_rect(-b, -a, light[0], light[1], (const double[4]){ -px[1], -px[0], px[2], px[3] }, 1e-3, &close);
            bool hw = seg_hits_rect(-b, -a, light[0], light[1], pw, 1e-3, &close);
            hw = seg_hits_rect(-b, -a, light[0], light[1], pw2, 1e-3, &close) || hw;
            bool lit_x = in_x && !hx && !hw;
            if (close) continue;
            tested++;
            fs_light_vis vc = fs_ref_shadow_path(s, lp, pC, 2, q, Np, NULL, NULL);
            fs_light_vis vx = fs_ref_shadow_path(s, lp, pX, 2, q, Np, NULL, NULL);
            CHECK_EQ_INT(vc == FS_LIGHT_LIT, lit_c);
            CHECK_EQ_INT(vx == FS_LIGHT_LIT, lit_x);
            if (!lit_c) CHECK_EQ_INT(vc, FS_LIGHT_BLOCKED);
            if (!in_x) {
                CHECK_EQ_INT(vx, FS_LIGHT_WRONG_DOOR); /* Fig. 7e */
                wrong_door += vx == FS_LIGHT_WRONG_DOOR;
            } else if (!lit_x) {
                CHECK_EQ_INT(vx, FS_LIGHT_BLOCKED);
                blocked_x += hx;
                blocked_w += hw && !hx;
            }
            /* the intrinsic shadow ray says the same */
            CHECK_EQ_INT(fs_light_visible(w, lp, pC, 2, ql, m == 3 ? nl : NULL, NULL, NULL), vc);
            CHECK_EQ_INT(fs_light_visible(w, lp, pX, 2, ql, m == 3 ? nl : NULL, NULL, NULL), vx);
            count[lit_c][lit_x]++;
            /* The light mask of the shaded floor hit (m = 3): bits of exactly the lit slots. */
            if (m == 3 && slotC < 4 && slotX < 4) {
                fs_ref_hit hit;
                memset(&hit, 0, sizeof hit);
                hit.end = FS_REF_END_WALL;
                hit.poly = 2;
                hit.object = -1;
                hit.facet = FS_BOX_NZ;
                hit.surface = FS_ID_FACET_BASE + FS_BOX_NZ;
                hit.point = q;
                hit.normal = fs_vnormalize(n, fs_pose_dir(w, 2, (const double[3]){ 0, 0, -1 })); /* outward: shade flips it */
                hit.dir = fs_vnormalize(n, fs_pose_dir(w, 2, (const double[3]){ 0.3, 0.2, -1 }));
                float rgb[3];
                uint32_t id;
                fs_ref_shade_paths(s, lp, &hit, rgb, &id, NULL);
                unsigned want = 0;
                for (int k = 0; k < lp->poly_count[2] && k < 4; k++) {
                    int pi = lp->poly_first[2] + k;
                    bool lit = pi == pC ? lit_c : pi == pX ? lit_x
                                                           : fs_ref_shadow_path(s, lp, pi, 2, q, &N, NULL, NULL) == FS_LIGHT_LIT;
                    if (lit) want |= 1u << k;
                }
                CHECK_EQ_INT(FS_ID_LIGHTMASK(id), want);
                mask_checked++;
            }
        }
    printf("house m = %d in R^%d: %d paths into Y (direct = slot %d, via X = slot %d); %d points: both lit %d, direct only %d, "
           "via X only %d, neither %d; via X: %d wrong door (Fig. 7e), %d in pillar X's shadow, %d in pillar W's; "
           "%d light masks checked\n",
           m, n, lp->poly_count[2], slotC, slotX, tested, count[1][1], count[1][0], count[0][1], count[0][0], wrong_door,
           blocked_x, blocked_w, mask_checked);
    /* every case occurs: two contributions (Fig. 7f), each shadow on its own */
    CHECK(count[1][1] > 10);
    CHECK(count[1][0] > 10);
    CHECK(count[0][1] > 0);
    CHECK(wrong_door > 10);
    CHECK(blocked_x > 5);
    CHECK(blocked_w > 0);

    /* A frame of Y with the paths: both mask bits occur, alone and together. */
    fs_frame *fr = fs_frame_create(48, 36);
    fs_ref_options opt = { .threads = 2, .paths = lp };
    st = fs_ref_render_ex(w, NULL, fr, &opt, NULL, NULL, NULL, &e);
    RW_CHECK_OK(st, e);
    int seen[16] = { 0 };
    for (int i = 0; i < 48 * 36; i++)
        if (FS_ID_POLY(fr->id[i]) == 2) seen[FS_ID_LIGHTMASK(fr->id[i])]++;
    if (slotC < 4 && slotX < 4) {
        CHECK(seen[1u << slotC] > 0);
        CHECK(seen[(1u << slotC) | (1u << slotX)] > 0);
    }
    /* the plain render (own-room rule) leaves Y unlit: no light there */
    st = fs_ref_render(w, NULL, fr, NULL, NULL, &e);
    RW_CHECK_OK(st, e);
    for (int i = 0; i < 48 * 36; i++)
        if (FS_ID_POLY(fr->id[i]) == 2) CHECK_EQ_INT(FS_ID_LIGHTMASK(fr->id[i]), 0);
    /* fs_ref_render_lit = render_ex with the default paths */
    fs_frame *f2 = fs_frame_create(48, 36);
    st = fs_ref_render_lit(w, NULL, f2, NULL, NULL, &e);
    RW_CHECK_OK(st, e);
    st = fs_ref_render_ex(w, NULL, fr, &opt, NULL, NULL, NULL, &e);
    RW_CHECK_OK(st, e);
    CHECK(memcmp(fr->id, f2->id, sizeof(uint32_t) * 48 * 36) == 0);
    CHECK(memcmp(fr->rgb, f2->rgb, sizeof(float) * 3 * 48 * 36) == 0);
    fs_frame_destroy(f2);
    fs_frame_destroy(fr);
    fs_light_paths_destroy(lp);
    fs_ref_scene_destroy(s);
    fs_world_destroy(w);
}

/* (c, Fig. 7d): rooms A and B glued through a small door patch in the middle of A's +x wall, B bent
 * out of A's hyperplane by 90 degrees. The light is in A; a point of B whose unfolded segment passes
 * the door's facet outside the patch leaves B through a wall, into empty space: not lit (WALL). */
static void check_wall(int m, int n, unsigned long long seed)
{
    const double L = 4.0;
    fs_world *w = fs_world_create(m);
    fs_mat q = fs_mident(n);
    fs_vec shift = fs_vzero();
    if (seed) {
        q = rw_random_rotation(n, &seed);
        for (int i = 0; i < n; i++) shift.v[i] = 2.0 * fs_test_rand(&seed) - 1.0;
    }
    int mat = rw_material(w, "wall", 0.8f, 0.8f, 0.8f);
    double size[3] = { L, L, L };
    fs_error e;
    int a = -1, b = -1;
    fs_status st = fs_world_add_box(w, "A", size, mat, &a, &e);
    RW_CHECK_OK(st, e);
    st = fs_world_add_box(w, "B", size, mat, &b, &e);
    RW_CHECK_OK(st, e);
    int axA[3] = { 0, 1, 2 }, axB[3] = { m, 1, 2 }; /* B's local x runs along the extra axis */
    double orgB[FS_NMAX] = { L };
    pose_room(w, a, n, axA, NULL, NULL, &q, shift);
    pose_room(w, b, n, axB, NULL, orgB, &q, shift);
    double pa[4][3], pb[4][3];
    int np = m == 3 ? 4 : 2;
    if (m == 3) {
        double yz[4][2] = { { 1.5, 1.5 }, { 2.5, 1.5 }, { 2.5, 2.5 }, { 1.5, 2.5 } };
        for (int i = 0; i < 4; i++) {
            pa[i][0] = L;
            pa[i][1] = yz[i][0];
            pa[i][2] = yz[i][1];
            pb[i][0] = 0;
            pb[i][1] = yz[i][0];
            pb[i][2] = yz[i][1];
        }
    } else {
        for (int i = 0; i < 2; i++) {
            pa[i][0] = L;
            pa[i][1] = 1.5 + i;
            pa[i][2] = 0;
            pb[i][0] = 0;
            pb[i][1] = 1.5 + i;
            pb[i][2] = 0;
        }
    }
    st = fs_world_add_door(w, a, FS_BOX_PX, np, (const double(*)[3])pa, b, FS_BOX_NX, np, (const double(*)[3])pb, NULL,
                           NULL, &e);
    RW_CHECK_OK(st, e);
    double lpos[3] = { 1.0, 2.0, m == 3 ? 2.0 : 0.0 };
    float white[3] = { 1, 1, 1 };
    st = fs_world_add_light(w, a, lpos, white, 1.0f, 0.05f, &e);
    RW_CHECK_OK(st, e);
    rw_default_render(w);
    rw_camera(w, 0, 1, 1, m == 3 ? 1 : 0, 1, 0, 0, 60);
    st = fs_world_finalize(w, &e);
    RW_CHECK_OK(st, e);
    fs_light_paths *lp = NULL;
    st = fs_light_paths_build(w, NULL, &lp, &e);
    RW_CHECK_OK(st, e);
    fs_ref_scene *s = NULL;
    st = fs_ref_scene_create(w, &s, &e);
    RW_CHECK_OK(st, e);
    if (!lp || !s) {
        fs_light_paths_destroy(lp);
        fs_ref_scene_destroy(s);
        fs_world_destroy(w);
        return;
    }
    CHECK_EQ_INT(lp->poly_count[1], 1);
    int pi = lp->poly_first[1];
    int lit = 0, wall = 0, tested = 0;
    const int G = 16;
    for (int gi = 0; gi < G; gi++)
        for (int gj = 0; gj < G; gj++)
            for (int gk = 0; gk < (m == 3 ? 4 : 1); gk++) {
                double x = L * (gi + 0.5) / G, y = L * (gj + 0.5) / G, z = m == 3 ? L * (gk + 0.5) / 4 : 0.0;
                /* unfolded B point (L + x, y, z) -> light: where it crosses the plane x = L */
                double t = x / (x + L - lpos[0]);
                double cy = y + t * (lpos[1] - y), cz = z + t * (lpos[2] - z);
                double margin = fmin(fabs(fabs(cy - 2.0) - 0.5), m == 3 ? fabs(fabs(cz - 2.0) - 0.5) : 1.0);
                if (margin < 1e-3) continue;
                bool want = fabs(cy - 2.0) < 0.5 && (m == 2 || fabs(cz - 2.0) < 0.5);
                double ql[3] = { x, y, z };
                fs_light_vis v = fs_ref_shadow_path(s, lp, pi, 1, fs_pose_point(w, 1, ql), NULL, NULL, NULL);
                CHECK_EQ_INT(v, want ? FS_LIGHT_LIT : FS_LIGHT_WALL);
                CHECK_EQ_INT(fs_light_visible(w, lp, pi, 1, ql, NULL, NULL, NULL), v);
                lit += v == FS_LIGHT_LIT;
                wall += v == FS_LIGHT_WALL;
                tested++;
            }
    printf("door patch m = %d in R^%d: %d points in B: %d lit through the door, %d through the wall (Fig. 7d)\n", m, n,
           tested, lit, wall);
    CHECK(lit > 5);
    CHECK(wall > 5);
    fs_light_paths_destroy(lp);
    fs_ref_scene_destroy(s);
    fs_world_destroy(w);
}

int main(int argc, char **argv)
{
    check_house(2, 3, 0);
    check_house(2, 5, 17);
    check_house(3, 4, 0);
    check_house(3, 5, 23);
    check_wall(2, 3, 0);
    check_wall(3, 4, 0);
    check_wall(3, 6, 5);

    char dir[1024];
    const char *cd = getenv("FS_CONTENT_DIR");
    if (argc > 1) snprintf(dir, sizeof dir, "%s", argv[1]);
    else snprintf(dir, sizeof dir, "%s/levels", cd ? cd : "content");
    static const char *levels[] = { "house3_2d", "house3_4d", "ring8_4d" };
    for (int i = 0; i < 3; i++) check_level(dir, levels[i]);
    return TEST_RESULT();
}

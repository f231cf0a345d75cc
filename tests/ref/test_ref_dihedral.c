/* test_ref_dihedral.c - two boxes glued at a facet, the second rotated out of the first's hyperplane
 * (R^4 for m = 3, R^3 for m = 2) at dihedral angles 45, 90, 120, 135 and 180 degrees. A ray crossing the
 * door keeps its angle to the facet; the n-D crossing rotation (docs/math.md) and the intrinsic gluing
 * isometry agree: E_B^T Rot E_A == the door xform's linear part (1e-9). The printed eq. 5-6 agree only
 * at 90 degrees, which is why the reference does not use them. */
#include "ref_worlds.h"

static fs_world *build_pair(int m, double L, double dihedral_deg, double gap)
{
    fs_world *w = fs_world_create(m);
    int n = m + 1, F = m;
    int mat = rw_material(w, "wall", 0.7f, 0.7f, 0.7f);
    double size[3] = { L, L, L };
    int a, b;
    fs_error e;
    fs_status st = fs_world_add_box(w, "A", size, mat, &a, &e);
    RW_CHECK_OK(st, e);
    st = fs_world_add_box(w, "B", size, mat, &b, &e);
    RW_CHECK_OK(st, e);
    int axes[3] = { 0, 1, 2 };
    rw_pose_axes(w, a, n, axes, NULL);
    /* B leaves A's +x facet in the direction (cos phi) e_x + (sin phi) e_F: the interior angle between
     * the two boxes at the facet is 180 - phi. */
    double phi = (180.0 - dihedral_deg) * RW_PI / 180.0;
    double org[FS_NMAX] = { L }, tan[3 * FS_NMAX] = { 0 };
    org[F] = gap; /* a residual gap in R^n, as a computed embedding leaves */
    tan[0 * n + 0] = cos(phi);
    tan[0 * n + F] = sin(phi);
    tan[1 * n + 1] = 1.0;
    if (m == 3) tan[2 * n + 2] = 1.0;
    st = fs_world_set_pose(w, b, n, org, tan, NULL, &e);
    RW_CHECK_OK(st, e);
    st = fs_world_add_door(w, a, FS_BOX_PX, 0, NULL, b, FS_BOX_NX, 0, NULL, NULL, NULL, &e);
    RW_CHECK_OK(st, e);
    rw_default_render(w);
    rw_camera(w, a, L / 2, L / 2, m == 3 ? L / 2 : 0.0, 1, 0, 0, 60);
    st = fs_world_finalize(w, &e);
    RW_CHECK_OK(st, e);
    return w;
}

static void check_angle(int m, double dihedral)
{
    const double L = 3.0;
    fs_world *w = build_pair(m, L, dihedral, 0.0);
    int n = w->n;
    fs_ref_scene *s = NULL;
    fs_error e;
    fs_status st = fs_ref_scene_create(w, &s, &e);
    RW_CHECK_OK(st, e);
    if (!s) {
        fs_world_destroy(w);
        return;
    }

    /* The gluing isometry against the n-D rotation, both doors, entry by entry. */
    double worst = 0.0;
    for (int d = 0; d < w->ndoors; d++) {
        const fs_door *dr = &w->doors[d];
        fs_mat rot = fs_ref_scene_door_rotation(s, d);
        CHECK(fs_morth_error(n, &rot) < 1e-12);
        CHECK_NEAR(fs_mdet(n, &rot), 1.0, 1e-12);
        for (int j = 0; j < m; j++) {
            double ej[3] = { 0, 0, 0 };
            ej[j] = 1.0;
            fs_vec col = fs_mvmul(n, n, &rot, fs_pose_dir(w, dr->from, ej));
            double loc[3];
            fs_pose_local_dir(w, dr->to, col, loc);
            for (int i = 0; i < m; i++) worst = fmax(worst, fabs(loc[i] - dr->xform[i][j]));
        }
    }
    CHECK(worst < 1e-9);
    CHECK(fs_ref_scene_door_agreement(s) < 1e-9);

    int door = rw_door_of(w, 0, FS_BOX_PX);
    fs_vec v1 = rw_dir(w, 0, 1, 0, 0); /* A's outward normal at +x */
    fs_vec v2 = rw_dir(w, 1, 1, 0, 0); /* B's inward normal at -x */
    unsigned long long seed = 0x9e3779b97f4a7c15ULL ^ (unsigned long long)(dihedral * 1000 + m);
    int crossed = 0;
    double eq56_dev = 0.0;
    for (int trial = 0; trial < 200; trial++) {
        double o[3] = { 0, 0, 0 }, tg[3] = { L, 0, 0 };
        for (int i = 0; i < m; i++) o[i] = L * (0.1 + 0.8 * fs_test_rand(&seed));
        for (int i = 1; i < m; i++) tg[i] = L * (0.05 + 0.9 * fs_test_rand(&seed));
        fs_vec org = fs_pose_point(w, 0, o), target = fs_pose_point(w, 0, tg);
        fs_vec dir = fs_vnormalize(n, fs_vsub(n, target, org));
        fs_ref_hit h;
        st = fs_ref_scene_trace(s, 0, org, dir, 1, 100.0, &h, &e);
        RW_CHECK_OK(st, e);
        CHECK_EQ_INT(h.npath, 2);
        if (h.npath != 2) continue;
        crossed++;
        CHECK_EQ_INT(h.path_poly[1], 1);
        CHECK_EQ_INT(h.path_door[1], door);
        CHECK_EQ_INT(h.end, FS_REF_END_WALL);
        CHECK_EQ_INT(h.poly, 1);
        CHECK_NEAR(fs_vdist(n, h.path_entry[1], target), 0.0, 1e-9);
        fs_vec d2 = h.path_dir[1];
        /* Same angle to the facet: the normal component is carried from v1 to v2 ... */
        CHECK_NEAR(fs_vdot(n, d2, v2), fs_vdot(n, dir, v1), 1e-12);
        /* ... and the components along the facet are untouched. */
        for (int j = 1; j < m; j++) {
            fs_vec t = fs_vbasis(n, j);
            CHECK_NEAR(fs_vdot(n, d2, t), fs_vdot(n, dir, t), 1e-12);
        }
        /* The direction lies in B's tangent space. */
        double dl[3];
        fs_pose_local_dir(w, 1, d2, dl);
        CHECK_NEAR(fs_vnorm(n, fs_vsub(n, fs_pose_dir(w, 1, dl), d2)), 0.0, 1e-12);
        /* Intrinsic: the door's linear part maps A's local direction onto B's. */
        double da[3], db[3];
        fs_pose_local_dir(w, 0, dir, da);
        fs_door_map_dir(&w->doors[door], da, db);
        for (int i = 0; i < m; i++) CHECK_NEAR(dl[i], db[i], 1e-9);
        double pa[3], pb[3], pl[3];
        fs_pose_local_point(w, 0, target, pa);
        fs_door_map_point(&w->doors[door], pa, pb);
        fs_pose_local_point(w, 1, h.path_entry[1], pl);
        for (int i = 0; i < m; i++) CHECK_NEAR(pl[i], pb[i], 1e-9);

        /* The printed eq. 5-6: r' = V R V^T r + (I - V V^T) r with V = (v1 v2) and R a quarter turn. */
        if (dihedral < 179.0) {
            double a1 = fs_vdot(n, dir, v1), a2 = fs_vdot(n, dir, v2);
            fs_vec r56 = fs_vsub(n, dir, fs_vadd(n, fs_vscale(n, v1, a1), fs_vscale(n, v2, a2)));
            r56 = fs_vadd(n, r56, fs_vadd(n, fs_vscale(n, v1, -a2), fs_vscale(n, v2, a1)));
            eq56_dev = fmax(eq56_dev, fs_vdist(n, r56, d2));
        }
    }
    CHECK_EQ_INT(crossed, 200);
    if (fabs(dihedral - 90.0) < 1e-9) CHECK(eq56_dev < 1e-12);
    else if (dihedral < 179.0) CHECK(eq56_dev > 1e-2);
    printf("m=%d dihedral %5.1f: isometry vs n-D rotation %.2e, printed eq. 5-6 off by up to %.3f\n", m, dihedral,
           worst, eq56_dev);
    fs_ref_scene_destroy(s);
    fs_world_destroy(w);
}

/* An inexact embedding: B sits a gap of 1e-5 off A along the extra axis (finalize accepts gaps up to
 * 1e-3 of the size). The walk re-projects onto B's affine hull at the crossing: the drift it reports
 * is at most the gap, and the n-D crossing lands within the gap of the intrinsic one. */
static void check_gap(int m)
{
    const double L = 3.0, gap = 1e-5;
    fs_world *w = build_pair(m, L, 120.0, gap);
    int n = w->n;
    fs_ref_scene *s = NULL;
    fs_error e;
    fs_status st = fs_ref_scene_create(w, &s, &e);
    RW_CHECK_OK(st, e);
    if (!s) {
        fs_world_destroy(w);
        return;
    }
    CHECK_NEAR(fs_world_pose_residual(w), gap, 1e-12);
    int door = rw_door_of(w, 0, FS_BOX_PX);
    unsigned long long seed = 4242;
    double worst_drift = 0, worst_local = 0;
    for (int trial = 0; trial < 100; trial++) {
        double o[3] = { 0, 0, 0 }, tg[3] = { L, 0, 0 };
        for (int i = 0; i < m; i++) o[i] = L * (0.1 + 0.8 * fs_test_rand(&seed));
        for (int i = 1; i < m; i++) tg[i] = L * (0.05 + 0.9 * fs_test_rand(&seed));
        fs_vec org = fs_pose_point(w, 0, o), target = fs_pose_point(w, 0, tg);
        fs_ref_hit h;
        st = fs_ref_scene_trace(s, 0, org, fs_vsub(n, target, org), 1, 100.0, &h, &e);
        RW_CHECK_OK(st, e);
        CHECK_EQ_INT(h.npath, 2);
        CHECK_EQ_INT(h.end, FS_REF_END_WALL);
        if (h.npath != 2) continue;
        worst_drift = fmax(worst_drift, h.max_drift);
        double pa[3], pb[3], pl[3];
        fs_pose_local_point(w, 0, target, pa);
        fs_door_map_point(&w->doors[door], pa, pb);
        fs_pose_local_point(w, 1, h.path_entry[1], pl);
        for (int i = 0; i < m; i++) worst_local = fmax(worst_local, fabs(pl[i] - pb[i]));
    }
    CHECK(worst_drift > 0.1 * gap && worst_drift <= gap * (1 + 1e-9));
    CHECK(worst_local <= gap * (1 + 1e-9));
    CHECK(fs_ref_scene_door_agreement(s) < 1e-9); /* the rotation depends on normals, not on the gap */
    printf("m=%d gap %.0e: drift re-projected at crossings up to %.3g, n-D vs intrinsic entry %.3g\n", m, gap,
           worst_drift, worst_local);
    fs_ref_scene_destroy(s);
    fs_world_destroy(w);
}

int main(void)
{
    check_gap(2);
    check_gap(3);
    const double angles[] = { 45.0, 90.0, 120.0, 135.0, 180.0 };
    for (int m = 2; m <= 3; m++)
        for (int i = 0; i < 5; i++) check_angle(m, angles[i]);
    return TEST_RESULT();
}

/* test_ref_house.c - the three-room house of paper Fig. 8 (2-manifold in R^3) and its one dimension
 * higher version (Fig. 14, 3-manifold in R^4), traced with the n-D reference: a walk from room 1 through
 * door A to room 2, door B to room 3 and door C back to room 1 closes after three crossings with three
 * 90 degree turns, an angle sum of 270 (not 360), and the heading transported around the loop comes
 * back rotated by the 90 degree deficit. Checked against the intrinsic door transforms too. */
#include "ref_worlds.h"

/* The intrinsic walk (what the GPU tracer does): local coordinates, fs_polytope_exit, door patches
 * and the door's isometry; no n-D at all. Walks exactly `dist`, returns the end polytope. */
static int local_walk(const fs_world *w, int poly, double x[3], double d[3], double dist, int *doors, int *ndoors)
{
    int skip = -1;
    *ndoors = 0;
    for (int guard = 0; guard < 16; guard++) {
        double t;
        int f = fs_polytope_exit(&w->polytopes[poly], x, d, skip, &t);
        if (f < 0 || t >= dist) {
            for (int i = 0; i < 3; i++) x[i] += dist * d[i];
            return poly;
        }
        double xe[3];
        for (int i = 0; i < 3; i++) xe[i] = x[i] + t * d[i];
        int door = fs_world_door_at(w, poly, f, xe, 1e-6);
        if (door < 0) return -1;
        const fs_door *dr = &w->doors[door];
        fs_door_map_point(dr, xe, x);
        double nd[3];
        fs_door_map_dir(dr, d, nd);
        memcpy(d, nd, sizeof nd);
        doors[(*ndoors)++] = door;
        dist -= t;
        poly = dr->to;
        skip = dr->to_facet;
    }
    return -1;
}

/* One loop: exit_facet[k] is the facet room k of the walk leaves by (its centre is straight ahead of
 * the room centre). */
static void check_loop(int m, int nn, unsigned long long seed, const int rooms[3], const int exit_facet[3])
{
    const double L = 2.0;
    fs_world *w = rw_build_house(m, L, nn, seed, false);
    int n = w->n;
    fs_ref_scene *s = NULL;
    fs_error e;
    fs_status st = fs_ref_scene_create(w, &s, &e);
    RW_CHECK_OK(st, e);
    if (!s) {
        fs_world_destroy(w);
        return;
    }
    CHECK(fs_world_pose_residual(w) < 1e-12);
    CHECK(fs_ref_scene_door_agreement(s) < 1e-12);
    const double tol = 1e-12 * (seed ? 10 : 1);

    double hc = m == 3 ? L / 2 : 0.0; /* the centre's third coordinate */
    int poly = rooms[0];
    fs_vec pos = rw_pt(w, poly, L / 2, L / 2, hc);
    fs_vec heading0 = fs_vzero(), arrival = fs_vzero(), transported = fs_vzero();
    double turn_sum = 0.0;
    int total_crossings = 0;
    for (int k = 0; k < 3; k++) {
        const fs_facet *fc = &w->polytopes[poly].facets[exit_facet[k]];
        CHECK_EQ_INT(poly, rooms[k]);
        /* Aim at the door's centre, in R^n. */
        fs_vec door_centre = rw_pt(w, poly, L / 2 + fc->normal[0] * L / 2, L / 2 + fc->normal[1] * L / 2,
                                   hc + fc->normal[2] * L / 2);
        fs_vec dir = fs_vnormalize(n, fs_vsub(n, door_centre, pos));
        if (k == 0) {
            heading0 = dir;
            transported = dir;
        } else {
            double turn = rw_angle_deg(n, arrival, dir);
            CHECK_NEAR(turn, 90.0, 1e-9);
            turn_sum += turn;
        }
        fs_ref_hit h;
        st = fs_ref_scene_trace(s, poly, pos, dir, 1, L, &h, &e);
        RW_CHECK_OK(st, e);
        int door = rw_door_of(w, poly, exit_facet[k]);
        int next = w->doors[door].to;
        CHECK_EQ_INT(h.end, FS_REF_END_DISTANCE);
        CHECK_EQ_INT(h.crossings, 1);
        CHECK_EQ_INT(h.npath, 2);
        CHECK_EQ_INT(h.path_poly[0], poly);
        CHECK_EQ_INT(h.path_poly[1], next);
        CHECK_EQ_INT(h.path_door[1], door);
        CHECK_EQ_INT(h.poly, rooms[(k + 1) % 3]);
        CHECK_NEAR(h.distance, L, tol);
        CHECK(h.max_drift < tol);
        /* Arrives at the next room's centre, heading straight in from the door (the inward normal). */
        fs_vec centre_next = rw_pt(w, next, L / 2, L / 2, hc);
        CHECK_NEAR(fs_vdist(n, h.point, centre_next), 0.0, tol);
        const double *nf = w->polytopes[next].facets[w->doors[door].to_facet].normal;
        fs_vec inward = rw_dir(w, next, -nf[0], -nf[1], -nf[2]);
        CHECK_NEAR(fs_vdist(n, h.dir, inward), 0.0, tol);
        /* The door point is where the ray entered. */
        CHECK_NEAR(fs_vdist(n, h.path_entry[1], door_centre), 0.0, tol);

        /* The same leg intrinsically: local coordinates and the door's 4x4 isometry. */
        double xl[3], dl[3];
        fs_pose_local_point(w, poly, pos, xl);
        fs_pose_local_dir(w, poly, dir, dl);
        int doors[16], nd = 0;
        int endp = local_walk(w, poly, xl, dl, L, doors, &nd);
        CHECK_EQ_INT(endp, h.poly);
        CHECK_EQ_INT(nd, 1);
        if (nd == 1) CHECK_EQ_INT(doors[0], door);
        if (endp >= 0) {
            double xr[3], dr[3];
            fs_pose_local_point(w, endp, h.point, xr);
            fs_pose_local_dir(w, endp, h.dir, dr);
            for (int i = 0; i < 3; i++) {
                CHECK_NEAR(xr[i], xl[i], tol);
                CHECK_NEAR(dr[i], dl[i], tol);
            }
        }

        /* Parallel transport of the first heading: constant in R^n inside a flat room, turned by the
         * door's n-D rotation at each crossing. */
        if (k > 0) {
            fs_mat rot = fs_ref_scene_door_rotation(s, door);
            transported = fs_mvmul(n, n, &rot, transported);
        } else {
            transported = h.dir; /* the ray's own transported direction */
        }
        total_crossings += h.crossings;
        arrival = h.dir;
        pos = h.point;
        poly = h.poly;
    }
    /* Back in room 1 after three crossings; the last turn, towards the first door, closes the loop. */
    CHECK_EQ_INT(poly, rooms[0]);
    CHECK_EQ_INT(total_crossings, 3);
    CHECK_NEAR(fs_vdist(n, pos, rw_pt(w, rooms[0], L / 2, L / 2, hc)), 0.0, tol);
    double last = rw_angle_deg(n, arrival, heading0);
    CHECK_NEAR(last, 90.0, 1e-9);
    turn_sum += last;
    CHECK_NEAR(turn_sum, 270.0, 1e-8); /* Fig. 8: the triangle's angles sum to 270, not 180 + ... 360 */
    /* Holonomy: the heading transported around the loop comes back turned by 360 - 270 = 90 degrees
     * (the house's corner is a cone point of total angle 270). Which way it turns the geometry fixes:
     * the first heading points out through the first door; the transported one points out through
     * the door the walk came back by (worked out by hand for Fig. 8b and 8c). It stays in room 1's
     * tangent space. */
    double hol = rw_angle_deg(n, transported, heading0);
    CHECK_NEAR(hol, 360.0 - turn_sum, 1e-8);
    const fs_door *last_door = &w->doors[rw_door_of(w, rooms[2], exit_facet[2])];
    const double *nb = w->polytopes[rooms[0]].facets[last_door->to_facet].normal;
    CHECK_NEAR(fs_vdist(n, transported, rw_dir(w, rooms[0], nb[0], nb[1], nb[2])), 0.0, tol);
    printf("m=%d n=%d loop %d-%d-%d: turns sum %.9f deg, holonomy %.9f deg\n", m, n, rooms[0], rooms[1], rooms[2], turn_sum, hol);
    fs_ref_scene_destroy(s);
    fs_world_destroy(w);
}

int main(void)
{
    for (int m = 2; m <= 3; m++) {
        /* Forward (Fig. 8b): 1 -A-> 2 -B-> 3 -C-> 1. */
        int fwd_rooms[3] = { 0, 1, 2 }, fwd_exit[3] = { FS_BOX_NX, FS_BOX_NY, FS_BOX_NY };
        /* Reverse (Fig. 8c): 1 -C-> 3 -B-> 2 -A-> 1. */
        int rev_rooms[3] = { 0, 2, 1 }, rev_exit[3] = { FS_BOX_NY, FS_BOX_NX, FS_BOX_NX };
        check_loop(m, m + 1, 0, fwd_rooms, fwd_exit);
        check_loop(m, m + 1, 0, rev_rooms, rev_exit);
        /* The same house rotated into R^n, every n up to 8. */
        for (int n = m + 1; n <= FS_NMAX; n++) {
            check_loop(m, n, 1000u + (unsigned)n, fwd_rooms, fwd_exit);
            check_loop(m, n, 2000u + (unsigned)n, rev_rooms, rev_exit);
        }
    }
    return TEST_RESULT();
}

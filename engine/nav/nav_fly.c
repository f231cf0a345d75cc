/* nav_fly.c - free flight: the Sec. 3.2 camera with a sphere body and no gravity, moved through the
 * walker's collision interface (fs_nav_fly.h). */
#include "fs_nav_fly.h"
#include "nav_local.h"

static void fly__roll(fs_nav_cam *c, double r)
{
    /* turn up and left about view: r > 0 rolls up towards the left */
    double u[3], cr = cos(r), sr = sin(r);
    for (int i = 0; i < 3; i++) u[i] = cr * c->up[i] + sr * c->left[i];
    fs_v3_normalize(u);
    fs_v3_copy(c->up, u);
    fs_v3_cross(c->up, c->view, c->left); /* left = up x view (fs_camera_left) */
    fs_v3_normalize(c->left);
}

/* The centre decides the room (the collision world's hysteresis): carry position and basis through. */
static int fly__transit(fs_nav_cam *c, const fs_nav_world_if *wi)
{
    int crossed = 0;
    for (int k = 0; k < 2; k++) {
        int to = -1;
        double xf[4][4];
        if (wi->contents(wi->user, c->poly, c->pos, &to, xf) != FS_NAV_CROSSED) break;
        const double(*m)[4] = (const double(*)[4])xf;
        fs_m4_point(m, c->pos, c->pos);
        fs_m4_dir(m, c->view, c->view);
        fs_m4_dir(m, c->up, c->up);
        fs_m4_dir(m, c->left, c->left);
        c->poly = to;
        crossed++;
    }
    return crossed;
}

int fs_nav_fly_tick(fs_nav_cam *c, const fs_nav_body_params *bp, const fs_nav_world_if *wi, const fs_nav_input *in,
                    double dt)
{
    const int m = wi->m;
    if (in->yaw != 0 || in->pitch != 0) fs_nav_cam_look(c, m, in->yaw, m == 3 ? in->pitch : 0.0);
    if (m == 3) {
        double roll = ((in->buttons & FS_NAV_BTN_ROLL_LEFT) ? 1.0 : 0.0) - ((in->buttons & FS_NAV_BTN_ROLL_RIGHT) ? 1.0 : 0.0);
        if (roll != 0) fly__roll(c, roll * FS_NAV_FLY_ROLL_RATE * dt);
    }
    double upv = m == 3 ? (in->up != 0 ? in->up : (in->buttons & FS_NAV_BTN_JUMP) ? 1.0
                                                                                  : 0.0)
                        : 0.0;
    double wish[3];
    for (int i = 0; i < 3; i++) wish[i] = in->fwd * c->view[i] - in->side * c->left[i] + upv * c->up[i];
    double wl = fs_v3_len(wish);
    if (wl > 1) fs_v3_scale(wish, 1.0 / wl, wish);
    /* the wish is kept in view/left/up terms so that a door crossing mid-tick (which turns the basis)
     * turns the rest of the move with it */
    double a = fs_v3_dot(wish, c->view), b = fs_v3_dot(wish, c->left), u = fs_v3_dot(wish, c->up);
    double len = bp->walk_speed * dt * fmin(1.0, wl);
    double maxs = fmin(bp->max_substep, 0.5 * bp->radius);
    int nsub = (int)ceil(len / maxs);
    if (nsub < 1) nsub = 1;
    int crossed = 0;
    double vel[3] = { 0, 0, 0 };
    for (int s = 0; s < nsub && len > 0; s++) {
        double step[3];
        for (int i = 0; i < 3; i++) step[i] = bp->walk_speed * dt / nsub * (a * c->view[i] + b * c->left[i] + u * c->up[i]);
        if (m == 2) step[2] = 0;
        nav__slide_move(wi, c->poly, bp->radius, c->pos, vel, step);
        crossed += fly__transit(c, wi);
    }
    c->crossings += crossed;
    return crossed;
}

void fs_nav_fly_camera(const fs_nav_cam *c, const fs_world *w, double fov_deg, fs_camera *out)
{
    fs_nav_cam e = *c;
    const fs_polytope *P = &w->polytopes[e.poly];
    int bf = -1;
    double bs = 0;
    for (int f = 0; f < P->nfacets; f++) {
        double s = fs_v3_dot(P->facets[f].normal, e.pos) - P->facets[f].offset;
        if (s > bs) {
            bs = s;
            bf = f;
        }
    }
    if (bf >= 0) {
        double q[3];
        fs_v3_mad(e.pos, P->facets[bf].normal, -bs, q);
        int d = fs_world_door_at(w, e.poly, bf, q, 1e-6);
        if (d >= 0) {
            const fs_door *D = &w->doors[d];
            fs_door_map_point(D, e.pos, e.pos);
            fs_door_map_dir(D, e.view, e.view);
            fs_door_map_dir(D, e.up, e.up);
            fs_door_map_dir(D, e.left, e.left);
            e.poly = D->to;
        }
    }
    fs_nav_cam_to_camera(&e, fov_deg, out);
}

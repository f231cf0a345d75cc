/* nav_move.c - the player body (ioq3 bg_pmove style): a sphere that walks on floors under gravity,
 * slides along walls, jumps and passes door patches. It reaches the world only through
 * fs_nav_world_if. Long moves are cut into substeps so nothing tunnels and door crossings are seen
 * one at a time; after each substep the body centre decides the room, with a hysteresis band so a
 * body standing in a doorway neither jitters nor crosses twice. Also the fixed-step clock. */
#include "nav_local.h"

#define NAV__MAX_BUMPS 4
#define NAV__OVERBOUNCE 1.001
#define NAV__BACKOFF 1e-6 /* stay this far short of a contact */
#define NAV__GROUND_PROBE 0.02
#define NAV__PITCH_MAX 1.5533 /* 89 degrees */

void fs_nav_player_init(fs_nav_player *p, int room, const double pos[3], const double fwd[3])
{
    memset(p, 0, sizeof *p);
    p->room = room;
    fs_v3_copy(p->pos, pos);
    fs_v3_copy(p->fwd, fwd);
    p->fwd[2] = 0;
    if (fs_v3_normalize(p->fwd) < 1e-12) fs_v3_set(p->fwd, 1, 0, 0);
}

static void move__clip(double v[3], const double n[3])
{
    double b = fs_v3_dot(v, n);
    if (b < 0) fs_v3_mad(v, n, -b * NAV__OVERBOUNCE, v);
}

/* ioq3 PM_SlideMove, reduced: trace, stop short of the contact, clip the rest of the move and the
 * velocity against every plane touched in this step, follow the crease of two, stop at three.
 * Shared by the walker and free flight (nav_fly.c). */
void nav__slide_move(const fs_nav_world_if *wi, int room, double radius, double pos[3], double vel[3], const double step[3])
{
    double move[3], planes[NAV__MAX_BUMPS][3];
    int np = 0;
    fs_v3_copy(move, step);
    for (int bump = 0; bump < NAV__MAX_BUMPS; bump++) {
        double len = fs_v3_len(move);
        if (len < 1e-12) break;
        double end[3];
        fs_v3_add(pos, move, end);
        fs_nav_trace tr;
        wi->trace(wi->user, room, pos, end, radius, &tr);
        if (!tr.hit) {
            fs_v3_copy(pos, end);
            break;
        }
        double f = fmax(0.0, tr.fraction - NAV__BACKOFF / len);
        fs_v3_mad(pos, move, f, pos);
        fs_v3_scale(move, 1.0 - f, move);
        if (np < NAV__MAX_BUMPS) fs_v3_copy(planes[np++], tr.normal);
        for (int i = 0; i < np; i++) {
            move__clip(move, planes[i]);
            move__clip(vel, planes[i]);
        }
        /* still into an earlier plane: slide along the crease of the last two */
        if (np >= 2) {
            bool into = false;
            for (int i = 0; i < np; i++)
                if (fs_v3_dot(move, planes[i]) < -1e-12) into = true;
            if (into) {
                double cr[3];
                fs_v3_cross(planes[np - 2], planes[np - 1], cr);
                if (fs_v3_normalize(cr) < 1e-9 || np >= 3) {
                    fs_v3_set(move, 0, 0, 0);
                    fs_v3_set(vel, 0, 0, 0);
                    break;
                }
                double s = fs_v3_dot(move, cr);
                fs_v3_copy(move, cr);
                fs_v3_scale(move, s, move);
                double sv = fs_v3_dot(vel, cr);
                fs_v3_copy(vel, cr);
                fs_v3_scale(vel, sv, vel);
            }
        }
    }
}

/* The centre decides the room: after a substep, if it is beyond a door plane by more than the
 * hysteresis band, carry position, velocity and heading through the door isometry. */
static void move__transit(fs_nav_player *p, const fs_nav_world_if *wi)
{
    for (int k = 0; k < 2; k++) {
        int to = -1;
        double xf[4][4];
        if (wi->contents(wi->user, p->room, p->pos, &to, xf) != FS_NAV_CROSSED) return;
        fs_m4_point((const double(*)[4])xf, p->pos, p->pos);
        fs_m4_dir((const double(*)[4])xf, p->vel, p->vel);
        double f[3];
        fs_m4_dir((const double(*)[4])xf, p->fwd, f);
        f[2] = 0; /* doors between floors keep +z up; if one tilts, walk on in the new room's horizontal */
        if (fs_v3_normalize(f) > 1e-9) fs_v3_copy(p->fwd, f);
        p->room = to;
        p->crossings++;
    }
}

void fs_nav_player_tick(fs_nav_player *p, const fs_nav_body_params *bp, const fs_nav_world_if *wi,
                        const fs_nav_input *in, double dt)
{
    const bool flat = wi->m == 2;
    /* look: yaw about the room's +z (no roll for a walker), pitch clamped */
    if (in->yaw != 0) {
        double c = cos(in->yaw), s = sin(in->yaw), l[3] = { -p->fwd[1], p->fwd[0], 0 }; /* z x fwd */
        double f[3] = { c * p->fwd[0] + s * l[0], c * p->fwd[1] + s * l[1], 0 };
        fs_v3_normalize(f);
        fs_v3_copy(p->fwd, f);
    }
    if (!flat) p->pitch = fmin(NAV__PITCH_MAX, fmax(-NAV__PITCH_MAX, p->pitch + in->pitch));

    /* wish velocity: forward along the heading, side > 0 to the right (= -left) */
    double left[3] = { -p->fwd[1], p->fwd[0], 0 };
    double wish[3];
    for (int i = 0; i < 3; i++) wish[i] = in->fwd * p->fwd[i] - in->side * left[i];
    double wl = fs_v3_len(wish);
    if (wl > 1) fs_v3_scale(wish, 1.0 / wl, wish);
    fs_v3_scale(wish, bp->walk_speed, wish);
    if (flat) {
        double k = fmin(1.0, bp->accel * dt);
        for (int i = 0; i < 2; i++) p->vel[i] += (wish[i] - p->vel[i]) * k;
        p->vel[2] = 0;
    } else {
        double k = fmin(1.0, (p->on_ground ? bp->accel : bp->air_accel) * dt);
        for (int i = 0; i < 2; i++) p->vel[i] += (wish[i] - p->vel[i]) * k;
        if ((in->buttons & FS_NAV_BTN_JUMP) && p->on_ground) {
            p->vel[2] = bp->jump_speed;
            p->on_ground = false;
        }
        if (!p->on_ground) p->vel[2] -= bp->gravity * dt;
    }

    /* move, cut into substeps no longer than max_substep (and never more than half the radius) */
    double disp[3];
    fs_v3_copy(disp, p->vel);
    fs_v3_scale(disp, dt, disp);
    double maxs = fmin(bp->max_substep, 0.5 * bp->radius);
    int nsub = (int)ceil(fs_v3_len(disp) / maxs);
    if (nsub < 1) nsub = 1;
    if (nsub > 4096) nsub = 4096;
    for (int s = 0; s < nsub; s++) {
        /* the velocity may have been clipped or mapped by a door: recompute the remaining step */
        double step[3];
        fs_v3_copy(step, p->vel);
        fs_v3_scale(step, dt / nsub, step);
        if (flat) step[2] = 0;
        nav__slide_move(wi, p->room, bp->radius, p->pos, p->vel, step);
        move__transit(p, wi);
    }

    /* ground: probe a little below */
    if (!flat) {
        double end[3] = { p->pos[0], p->pos[1], p->pos[2] - NAV__GROUND_PROBE };
        fs_nav_trace tr;
        wi->trace(wi->user, p->room, p->pos, end, bp->radius, &tr);
        bool was = p->on_ground;
        p->on_ground = tr.hit && tr.normal[2] > 0.7 && p->vel[2] <= 0.05; /* the overbounce leaves a tiny upward speed */
        if (p->on_ground) {
            if (p->vel[2] < 0) p->vel[2] = 0;
            /* snap down onto the floor while walking, so going down a slope does not launch us */
            if (was) {
                double len = NAV__GROUND_PROBE;
                double f = fmax(0.0, tr.fraction - NAV__BACKOFF / len);
                p->pos[2] -= NAV__GROUND_PROBE * f;
            }
        }
    }
    p->ticks++;
}

void fs_nav_player_camera(const fs_nav_player *p, const fs_world *w, const fs_nav_body_params *bp, double fov_deg,
                          fs_camera *out)
{
    /* First bring the centre into the polytope it is geometrically in (it may sit in the hysteresis
     * band just beyond a door plane), then raise the eye with the camera mover (which crosses a
     * door or stops at the ceiling). */
    fs_nav_cam c;
    double up[3] = { 0, 0, 1 }, view[3];
    double cp = cos(p->pitch), sp = sin(p->pitch);
    for (int i = 0; i < 3; i++) view[i] = cp * p->fwd[i] + sp * up[i];
    if (w->m == 2) fs_v3_copy(view, p->fwd);
    double upv[3];
    for (int i = 0; i < 3; i++) upv[i] = -sp * p->fwd[i] + cp * up[i];
    if (w->m == 2) fs_v3_copy(upv, up);
    int room = p->room;
    double pos[3], rise[3] = { 0, 0, bp->eye_height };
    fs_v3_copy(pos, p->pos);
    const fs_polytope *P = &w->polytopes[room];
    int bf = -1;
    double bs = 0;
    for (int f = 0; f < P->nfacets; f++) {
        double s = fs_v3_dot(P->facets[f].normal, pos) - P->facets[f].offset;
        if (s > bs) {
            bs = s;
            bf = f;
        }
    }
    if (bf >= 0) {
        double q[3];
        fs_v3_mad(pos, P->facets[bf].normal, -bs, q);
        int d = fs_world_door_at(w, room, bf, q, 1e-6);
        if (d >= 0) {
            const fs_door *D = &w->doors[d];
            fs_door_map_point(D, pos, pos);
            fs_door_map_dir(D, view, view);
            fs_door_map_dir(D, upv, upv);
            fs_door_map_dir(D, rise, rise);
            room = D->to;
        }
    }
    fs_nav_cam_init(&c, w, room, pos, view, upv);
    /* raise the eye along the body's +z; a move maps the basis along if it crosses a door */
    if (w->m == 3) fs_nav_cam_move(&c, w, rise);
    fs_nav_cam_to_camera(&c, fov_deg, out);
}

/* ------------------------------------------------------------------ clock */

void fs_nav_clock_init(fs_nav_clock *c, double tick_rate)
{
    memset(c, 0, sizeof *c);
    c->dt = 1.0 / (tick_rate > 0 ? tick_rate : 60.0);
    c->max_frame = 0.25;
}

int fs_nav_clock_advance(fs_nav_clock *c, double frame_seconds)
{
    if (!(frame_seconds > 0)) frame_seconds = 0;
    if (frame_seconds > c->max_frame) frame_seconds = c->max_frame; /* clamp catch-up after a stall */
    c->accum += frame_seconds;
    int n = 0;
    /* a tiny tolerance so 1/144 s frames that sum to exactly one tick are not lost to rounding */
    while (c->accum >= c->dt * (1.0 - 1e-9)) {
        c->accum -= c->dt;
        n++;
    }
    if (c->accum < 0) c->accum = 0;
    c->tick += (uint64_t)n;
    return n;
}

double fs_nav_clock_alpha(const fs_nav_clock *c) { return c->accum / c->dt; }

/* play_game.c - the game state of `foldspace play`: the player (engine/nav walk code), the guides
 * of <level>.game.json walking planned paths back and forth, input record/replay per simulation tick,
 * the residency set of the camera (Sec. 7.5), and rendering through the GPU tracer with markers for
 * the guides and a HUD line. Shared by the window and the headless replay. */
#include <stdlib.h>

#include "fs_level.h"
#include "play_local.h"

static const float k_agent_colors[PLAY_MAX_AGENTS][3] = {
    { 1.0f, 0.55f, 0.1f }, { 0.2f, 0.9f, 0.9f }, { 0.9f, 0.2f, 0.9f }, { 0.95f, 0.95f, 0.2f },
    { 0.3f, 1.0f, 0.3f }, { 1.0f, 0.3f, 0.3f }, { 0.5f, 0.5f, 1.0f }, { 1.0f, 1.0f, 1.0f } };

static double game__floor_z(const fs_world *w, int room)
{
    const fs_polytope *P = &w->polytopes[room];
    if (w->m == 2) return 0;
    if (P->is_box) return 0;
    double z = INFINITY;
    for (int v = 0; v < P->nverts; v++) z = fmin(z, P->verts[v][2]);
    return z;
}

/* Plans the agent's walk to its next stop: start -> via... -> goal, then back through the same stops
 * reversed (going_back), and so on. */
static void game__start_agent(play_game *g, play_agent *a, bool back)
{
    fs_error err = { 0 };
    const fs_nav_guide_def *d = &a->def;
    a->leg = back ? a->leg - 1 : a->leg + 1;
    if (a->leg < 0) a->leg = 0;
    if (a->leg > d->nvia + 1) a->leg = d->nvia + 1;
    int room = a->leg == 0 ? d->start_room : a->leg > d->nvia ? d->goal_room : d->via_room[a->leg - 1];
    const double *goal = a->leg == 0 ? d->start : a->leg > d->nvia ? d->goal : d->via[a->leg - 1];
    if (fs_nav_agent_plan(&a->a, g->graph, room, goal, &err) != FS_OK) a->a.done = true;
    a->going_back = back;
}

/* At a stop: turn round at either end, else keep going. */
static bool game__next_back(const play_agent *a)
{
    if (a->leg >= a->def.nvia + 1) return true;
    if (a->leg <= 0) return false;
    return a->going_back;
}

fs_status play_game_create(play_game *g, const play_opts *o, fs_error *err)
{
    memset(g, 0, sizeof *g);
    fs_status st = fs_level_load(o->level, &g->w, err);
    if (st) return st;
    const fs_world *w = g->w;
    g->bp = FS_NAV_BODY_DEFAULT;
    g->bp.eye_height = 1.0; /* eye 1.3 m above the floor */
    g->fov = w->camera.fov_deg > 0 ? w->camera.fov_deg : 70;
    if ((st = fs_nav_collision_create(w, g->bp.radius, &g->coll, err))) return st;
    g->wi = fs_nav_collision_iface(g->coll);
    fs_nav_clock_init(&g->clock, o->tick_rate > 0 ? o->tick_rate : 60);
    fs_nav_script_init(&g->record, g->clock.dt > 0 ? 1.0 / g->clock.dt : 60);
    g->recording = o->record != NULL;
    if (o->replay) {
        if ((st = fs_nav_script_load(o->replay, &g->replay, err))) return st;
        g->replaying = true;
        fs_nav_clock_init(&g->clock, g->replay.tick_rate);
        g->record.tick_rate = g->replay.tick_rate;
    }
    /* the player starts where the level's camera is, standing on the floor, facing its view */
    const fs_camera *c = &w->camera;
    double pos[3] = { c->pos[0], c->pos[1], w->m == 3 ? game__floor_z(w, c->polytope) + g->bp.radius + 0.01 : 0 };
    fs_nav_player_init(&g->player, c->polytope, pos, c->view);
    if (w->m == 3) g->player.pitch = asin(fmax(-1.0, fmin(1.0, c->view[2])));
    /* fly mode: the paper's free camera (Sec. 3.2 look update, moved by a velocity, crossing doors
     * with their isometries, sliding at walls), starting at the level's camera */
    g->fly = o->fly;
    fs_nav_cam_from_world(&g->cam, w);
    g->resident = calloc((size_t)w->npolytopes, 1);
    if (!g->resident) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    g->budget = w->render.max_distance > 0 ? w->render.max_distance : 60;
    /* guides */
    if (!o->no_guides) {
        char path[1200];
        size_t l = strlen(o->level);
        if (l > 5 && !strcmp(o->level + l - 5, ".json")) snprintf(path, sizeof path, "%.*s.game.json", (int)(l - 5), o->level);
        else snprintf(path, sizeof path, "%s.game.json", o->level);
        fs_nav_guide_def defs[PLAY_MAX_AGENTS];
        int nd = 0;
        fs_error gerr = { 0 };
        st = fs_nav_guides_load(path, w, defs, PLAY_MAX_AGENTS, &nd, &gerr);
        if (st == FS_OK && nd > 0) {
            fs_nav_graph_params gp = FS_NAV_GRAPH_DEFAULT;
            gp.radius = g->bp.radius + 0.02;
            if ((st = fs_nav_graph_build(w, &gp, &g->graph, err))) return st;
            for (int i = 0; i < nd; i++) {
                play_agent *a = &g->agents[g->nagents];
                memset(a, 0, sizeof *a);
                a->def = defs[i];
                a->a.speed = defs[i].speed;
                memcpy(a->color, k_agent_colors[g->nagents], sizeof a->color);
                int sn = fs_nav_graph_nearest(g->graph, defs[i].start_room, defs[i].start);
                if (sn < 0) continue;
                const fs_nav_node *n = fs_nav_graph_node(g->graph, sn);
                double fwd[3] = { 1, 0, 0 };
                fs_nav_player_init(&a->a.body, n->room, n->pos, fwd);
                game__start_agent(g, a, false);
                g->nagents++;
            }
        } else if (st != FS_OK && st != FS_ERR_IO) {
            char msg[1400];
            fs_error_format(&gerr, msg, sizeof msg);
            fprintf(stderr, "play: ignoring guides: %s\n", msg);
        }
    }
    return FS_OK;
}

void play_game_destroy(play_game *g)
{
    for (int i = 0; i < g->nagents; i++) fs_nav_agent_free(&g->agents[i].a);
    fs_gpu_scene_destroy(g->scene);
    fs_gpu_destroy(g->gpu);
    fs_nav_graph_destroy(g->graph);
    fs_nav_collision_destroy(g->coll);
    fs_nav_script_free(&g->replay);
    fs_nav_script_free(&g->record);
    free(g->resident);
    if (g->w) fs_world_destroy(g->w);
    memset(g, 0, sizeof *g);
}

bool play_game_replay_done(const play_game *g) { return g->replaying && g->replay_pos >= g->replay.count; }

void play_game_tick(play_game *g, const fs_nav_input *live, bool *shot)
{
    fs_nav_input in = { 0 };
    if (g->replaying) {
        if (g->replay_pos < g->replay.count) in = g->replay.ticks[g->replay_pos++];
    } else if (live) {
        in = *live;
    }
    if (g->recording) {
        fs_error err = { 0 };
        fs_nav_script_push(&g->record, &in, 1, &err);
    }
    if (shot) *shot = (in.buttons & FS_NAV_BTN_SHOT) != 0;
    if (g->fly) {
        fs_nav_cam_look(&g->cam, g->w->m, in.yaw, in.pitch);
        double d[3];
        double up = in.up != 0 ? in.up : (in.buttons & FS_NAV_BTN_JUMP) ? 1.0 : 0.0;
        fs_nav_cam_velocity(&g->cam, g->bp.walk_speed * in.fwd, g->bp.walk_speed * in.side, g->bp.walk_speed * up, g->clock.dt, d);
        fs_nav_cam_move(&g->cam, g->w, d);
        g->player.ticks++;
    } else {
        fs_nav_player_tick(&g->player, &g->bp, &g->wi, &in, g->clock.dt);
    }
    for (int i = 0; i < g->nagents; i++) {
        play_agent *a = &g->agents[i];
        fs_nav_input ai;
        fs_nav_agent_think(&a->a, g->graph, &g->bp, &ai);
        if (a->a.done) game__start_agent(g, a, game__next_back(a)); /* there and back again */
        fs_nav_player_tick(&a->a.body, &g->bp, &g->wi, &ai, g->clock.dt);
    }
}

void play_game_camera(const play_game *g, fs_camera *cam)
{
    if (g->fly) fs_nav_cam_to_camera(&g->cam, g->fov, cam);
    else fs_nav_player_camera(&g->player, g->w, &g->bp, g->fov, cam);
}

void play_game_hud(const play_game *g, double fps, int rw, int rh, char *out, size_t n)
{
    fs_camera cam;
    play_game_camera(g, &cam);
    snprintf(out, n, "FPS %.1f | ROOM %s | RESIDENT %d/%d | %dx%d | TICK %llu%s", fps, g->w->polytopes[cam.polytope].name,
             g->nresident, g->w->npolytopes, rw, rh, (unsigned long long)g->player.ticks, g->replaying ? " | REPLAY" : "");
}

/* A guide's body centre seen from the camera's polytope: the same polytope, or one door away
 * (mapped through that door's isometry). Returns false if neither. */
static bool game__agent_in_cam(const fs_world *w, const fs_camera *cam, const fs_nav_player *b, double out[3], int *via,
                               double through[3])
{
    *via = -1;
    if (b->room == cam->polytope) { memcpy(out, b->pos, sizeof(double) * 3); return true; }
    double best = INFINITY;
    for (int d = 0; d < w->ndoors; d++) {
        const fs_door *D = &w->doors[d];
        if (D->from != b->room || D->to != cam->polytope) continue;
        double p[3];
        fs_door_map_point(D, b->pos, p);
        /* only if the line of sight passes through this door's patch (the camera's side of it) */
        const fs_door *T = &w->doors[D->twin];
        const fs_facet *fa = &w->polytopes[T->from].facets[T->facet];
        double seg[3] = { p[0] - cam->pos[0], p[1] - cam->pos[1], p[2] - cam->pos[2] };
        double dn = fa->normal[0] * seg[0] + fa->normal[1] * seg[1] + fa->normal[2] * seg[2];
        if (dn <= 1e-12) continue;
        double t = (fa->offset - (fa->normal[0] * cam->pos[0] + fa->normal[1] * cam->pos[1] + fa->normal[2] * cam->pos[2])) / dn;
        if (t < 0 || t > 1) continue;
        double x[3] = { cam->pos[0] + t * seg[0], cam->pos[1] + t * seg[1], cam->pos[2] + t * seg[2] };
        if (fs_world_door_at(w, T->from, T->facet, x, 1e-6) != D->twin) continue;
        double dd = (p[0] - cam->pos[0]) * (p[0] - cam->pos[0]) + (p[1] - cam->pos[1]) * (p[1] - cam->pos[1]) +
                    (p[2] - cam->pos[2]) * (p[2] - cam->pos[2]);
        if (dd < best) { best = dd; memcpy(out, p, sizeof p); *via = D->twin; memcpy(through, x, sizeof x); }
    }
    return best < INFINITY;
}

/* A thin sweep along the line of sight (the collision world, so walls, door frames and objects):
 * in the camera's room up to the door, then in the guide's room, stopping short of its body. */
static bool game__occluded(const play_game *g, const fs_camera *cam, const fs_nav_player *b, const double p[3], int via,
                           const double x[3])
{
    const double r = 0.02, stop = g->bp.radius + 0.05;
    fs_nav_trace tr;
    if (via < 0) {
        double d[3] = { p[0] - cam->pos[0], p[1] - cam->pos[1], p[2] - cam->pos[2] };
        double L = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (L <= stop) return false;
        double e[3];
        for (int k = 0; k < 3; k++) e[k] = cam->pos[k] + d[k] * (L - stop) / L;
        g->wi.trace(g->wi.user, cam->polytope, cam->pos, e, r, &tr);
        return tr.hit;
    }
    g->wi.trace(g->wi.user, cam->polytope, cam->pos, x, r, &tr);
    if (tr.hit && tr.fraction < 0.999) return true;
    double xb[3];
    fs_door_map_point(&g->w->doors[via], x, xb);
    double d[3] = { b->pos[0] - xb[0], b->pos[1] - xb[1], b->pos[2] - xb[2] };
    double L = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (L <= stop) return false;
    double e[3];
    for (int k = 0; k < 3; k++) e[k] = xb[k] + d[k] * (L - stop) / L;
    g->wi.trace(g->wi.user, b->room, xb, e, r, &tr);
    return tr.hit;
}

/* The agents' bodies as spheres for the tracer; a body straddling a door is also added, mapped by
 * the door, in the room beyond, since the tracer tests a sphere only in its own polytope. */
static int game__agent_spheres(const play_game *g, fs_gpu_sphere *out, int cap)
{
    const fs_world *w = g->w;
    int n = 0;
    if (w->m != 3) return 0;
    for (int i = 0; i < g->nagents && n < cap; i++) {
        if (g->agent_material[i] < 0) continue;
        const fs_nav_player *b = &g->agents[i].a.body;
        double r = g->bp.radius;
        out[n++] = (fs_gpu_sphere){ .polytope = b->room, .center = { b->pos[0], b->pos[1], b->pos[2] }, .radius = r,
                                    .material = g->agent_material[i] };
        const fs_polytope *P = &w->polytopes[b->room];
        for (int f = 0; f < P->nfacets; f++) {
            const fs_facet *fa = &P->facets[f];
            double dist = fa->offset - (fa->normal[0] * b->pos[0] + fa->normal[1] * b->pos[1] + fa->normal[2] * b->pos[2]);
            if (dist >= r) continue;
            for (int k = 0; k < fa->door_count && n < cap; k++) {
                const fs_door *d = &w->doors[fa->first_door + k];
                double c[3];
                fs_door_map_point(d, b->pos, c);
                out[n++] = (fs_gpu_sphere){ .polytope = d->to, .center = { c[0], c[1], c[2] }, .radius = r,
                                            .material = g->agent_material[i] };
            }
        }
    }
    return n;
}

static void game__markers(play_game *g, fs_frame *f, const fs_camera *cam)
{
    const fs_world *w = g->w;
    if (w->m != 3) return;
    double left[3];
    fs_camera_left(cam, left);
    double ty = tan(cam->fov_deg * M_PI / 360.0), tx = ty * f->width / f->height;
    for (int i = 0; i < g->nagents; i++) {
        double p[3], door_x[3];
        int via;
        const fs_nav_player *b = &g->agents[i].a.body;
        if (!game__agent_in_cam(w, cam, b, p, &via, door_x)) continue;
        if (game__occluded(g, cam, b, p, via, door_x)) continue;
        double d[3] = { p[0] - cam->pos[0], p[1] - cam->pos[1], p[2] - cam->pos[2] };
        double z = d[0] * cam->view[0] + d[1] * cam->view[1] + d[2] * cam->view[2];
        if (z < 0.2) continue;
        double x = d[0] * left[0] + d[1] * left[1] + d[2] * left[2], y = d[0] * cam->up[0] + d[1] * cam->up[1] + d[2] * cam->up[2];
        double u = -(x / z) / tx, v = (y / z) / ty; /* docs/shading.md: dir = view - u tx left + v ty up */
        double px = (u + 1) * 0.5 * f->width, py = (1 - v) * 0.5 * f->height;
        double rad = g->bp.radius / z / ty * 0.5 * f->height;
        if (px < -rad || px > f->width + rad || py < -rad || py > f->height + rad) continue;
        int sc = f->height >= 500 ? 2 : 1;
        play_draw_text(f, (int)(px - play_text_width(g->agents[i].def.name, sc) / 2), (int)(py - rad - 10 * sc), sc,
                       g->agents[i].def.name, g->agents[i].color, true);
    }
}

void play_game_render(play_game *g, fs_frame *f, double fps, bool hud)
{
    fs_camera cam;
    play_game_camera(g, &cam);
    g->nresident = fs_nav_resident(g->w, cam.polytope, cam.pos, g->budget, g->resident);
    if (!g->gpu_tried) {
        g->gpu_tried = true;
        fs_error err = { 0 };
        fs_gpu_desc desc = FS_GPU_DESC_DEFAULT;
        /* Agents are traced as dynamic spheres: each gets a material of its own colour, added
         * before the scene is uploaded (materials are not sorted, so indices stay valid). */
        for (int i = 0; i < g->nagents; i++) {
            fs_material m = { .diffuse = { g->agents[i].color[0], g->agents[i].color[1], g->agents[i].color[2] },
                              .specular = { 0.4f, 0.4f, 0.4f }, .shininess = 32 };
            snprintf(m.name, sizeof m.name, "play:agent%d", i);
            if (fs_world_add_material(g->w, &m, &g->agent_material[i], &err) != FS_OK) g->agent_material[i] = -1;
        }
        if (fs_gpu_create(&desc, &g->gpu, &err) != FS_OK || fs_gpu_scene_create(g->gpu, g->w, &g->scene, &err) != FS_OK) {
            char msg[1400];
            fs_error_format(&err, msg, sizeof msg);
            fprintf(stderr, "play: no GPU tracer (%s); frames stay dark\n", msg);
            fs_gpu_scene_destroy(g->scene);
            fs_gpu_destroy(g->gpu);
            g->scene = NULL;
            g->gpu = NULL;
        }
    }
    bool ok = false;
    if (g->scene) {
        fs_error err = { 0 };
        fs_gpu_sphere spheres[4 * PLAY_MAX_AGENTS];
        int ns = game__agent_spheres(g, spheres, 4 * PLAY_MAX_AGENTS);
        fs_gpu_render_desc rd = { .camera = &cam, .mode = FS_GPU_PHONG, .spheres = spheres, .nspheres = ns };
        ok = fs_gpu_render(g->scene, &rd, f, NULL, &err) == FS_OK;
        if (!ok) fprintf(stderr, "play: render failed: %s\n", err.msg);
    }
    if (!ok) memset(f->rgb, 0, sizeof(float) * 3 * (size_t)f->width * (size_t)f->height);
    game__markers(g, f, &cam);
    if (hud) {
        char line[256];
        play_game_hud(g, fps, f->width, f->height, line, sizeof line);
        int sc = f->height >= 700 ? 2 : 1;
        static const float bg[3] = { 0, 0, 0 }, fg[3] = { 1, 1, 0.85f };
        play_fill_rect(f, 0, 0, f->width, 11 * sc, bg, 0.55f);
        play_draw_text(f, 3 * sc, 2 * sc, sc, line, fg, false);
    }
}

fs_status play_game_screenshot(play_game *g, const char *prefix, fs_frame *f, fs_error *err)
{
    char path[1200];
    snprintf(path, sizeof path, "%s_%05llu.png", prefix, (unsigned long long)g->player.ticks);
    fs_status st = fs_frame_write_png(f, path, err);
    if (st == FS_OK) {
        g->shots_taken++;
        printf("screenshot %s\n", path);
    }
    return st;
}

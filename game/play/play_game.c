/* play_game.c - the game state of `foldspace play`: the player (engine/nav walk code), the guides
 * of <level>.game.json walking planned paths back and forth, input record/replay per simulation tick,
 * the residency set of the camera (Sec. 7.5), and rendering through the GPU tracer with markers for
 * the guides and a HUD line. Shared by the window and the headless replay. */
#include <stdlib.h>

#include "fs_level.h"
#include "play_local.h"

static const float k_agent_colors[PLAY_MAX_AGENTS][3] = {
    { 1.0f, 0.55f, 0.1f }, { 0.2f, 0.9f, 0.9f }, { 0.9f, 0.2f, 0.9f }, { 0.95f, 0.95f, 0.2f }, { 0.3f, 1.0f, 0.3f }, { 1.0f, 0.3f, 0.3f }, { 0.5f, 0.5f, 1.0f }, { 1.0f, 1.0f, 1.0f }
};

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
    int room = a->leg == 0 ? d->start_room : a->leg > d->nvia ? d->goal_room
                                                              : d->via_room[a->leg - 1];
    const double *goal = a->leg == 0 ? d->start : a->leg > d->nvia ? d->goal
                                                                   : d->via[a->leg - 1];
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

void play_guides_path(const char *level, char *path, size_t n)
{
    size_t l = strlen(level);
    if (l > 5 && !strcmp(level + l - 5, ".json")) snprintf(path, n, "%.*s.game.json", (int)(l - 5), level);
    else snprintf(path, n, "%s.game.json", level);
}

fs_status play_level_load(const play_opts *o, double radius, play_level *out, fs_error *err)
{
    memset(out, 0, sizeof *out);
    fs_status st = fs_level_load_in(o->level, o->content, &out->w, err);
    if (st) return st;
    if ((st = fs_nav_collision_create(out->w, radius, &out->coll, err))) return st;
    play_guides_path(o->level, out->guides_path, sizeof out->guides_path);
    if (!o->no_guides) {
        fs_error gerr = { 0 };
        st = fs_nav_guides_load(out->guides_path, out->w, out->guides, PLAY_MAX_AGENTS, &out->nguides, &gerr);
        if (st == FS_OK && out->nguides > 0) {
            fs_nav_graph_params gp = FS_NAV_GRAPH_DEFAULT;
            gp.radius = radius + 0.02;
            if ((st = fs_nav_graph_build(out->w, &gp, &out->graph, err))) return st;
        } else {
            if (st != FS_OK && st != FS_ERR_IO) {
                char msg[1400];
                fs_error_format(&gerr, msg, sizeof msg);
                fprintf(stderr, "play: ignoring guides: %s\n", msg);
            }
            out->nguides = 0;
        }
    }
    return FS_OK;
}

void play_level_free(play_level *l)
{
    fs_nav_graph_destroy(l->graph);
    fs_nav_collision_destroy(l->coll);
    if (l->w) fs_world_destroy(l->w);
    memset(l, 0, sizeof *l);
}

/* The player at the level's start: where its camera is, standing on the floor, facing its view; the
 * free camera (fly mode) at the camera itself. */
static void game__player_at_start(play_game *g)
{
    const fs_world *w = g->w;
    const fs_camera *c = &w->camera;
    double pos[3] = { c->pos[0], c->pos[1], w->m == 3 ? game__floor_z(w, c->polytope) + g->bp.radius + 0.01 : 0 };
    uint64_t ticks = g->player.ticks;
    fs_nav_player_init(&g->player, c->polytope, pos, c->view);
    g->player.ticks = ticks;
    if (w->m == 3) g->player.pitch = asin(fmax(-1.0, fmin(1.0, c->view[2])));
    fs_nav_cam_from_world(&g->cam, w);
}

/* Takes the level's world, collision and guides (l is emptied); the guides start from their starts. */
static fs_status game__take_level(play_game *g, play_level *l, fs_error *err)
{
    uint8_t *res = calloc((size_t)l->w->npolytopes, 1);
    if (!res) return fs_error_set(err, FS_ERR_NOMEM, "out of memory");
    for (int i = 0; i < g->nagents; i++) fs_nav_agent_free(&g->agents[i].a);
    g->nagents = 0;
    fs_nav_graph_destroy(g->graph);
    fs_nav_collision_destroy(g->coll);
    if (g->w) fs_world_destroy(g->w);
    free(g->resident);
    g->resident = res;
    g->w = l->w;
    g->coll = l->coll;
    g->graph = l->graph;
    g->wi = fs_nav_collision_iface(g->coll);
    g->fov = g->w->camera.fov_deg > 0 ? g->w->camera.fov_deg : 70;
    g->budget = g->w->render.max_distance > 0 ? g->w->render.max_distance : 60;
    for (int i = 0; i < l->nguides && g->graph; i++) {
        play_agent *a = &g->agents[g->nagents];
        memset(a, 0, sizeof *a);
        a->def = l->guides[i];
        a->a.speed = l->guides[i].speed;
        memcpy(a->color, k_agent_colors[g->nagents], sizeof a->color);
        int sn = fs_nav_graph_nearest(g->graph, l->guides[i].start_room, l->guides[i].start);
        if (sn < 0) continue;
        const fs_nav_node *n = fs_nav_graph_node(g->graph, sn);
        double fwd[3] = { 1, 0, 0 };
        fs_nav_player_init(&a->a.body, n->room, n->pos, fwd);
        game__start_agent(g, a, false);
        g->nagents++;
    }
    memset(l, 0, sizeof *l);
    return FS_OK;
}

fs_status play_game_create(play_game *g, const play_opts *o, fs_error *err)
{
    memset(g, 0, sizeof *g);
    g->bp = FS_NAV_BODY_DEFAULT;
    g->bp.eye_height = 1.0; /* eye 1.3 m above the floor */
    play_level l;
    fs_status st = play_level_load(o, g->bp.radius, &l, err);
    if (st == FS_OK) st = game__take_level(g, &l, err);
    if (st) {
        play_level_free(&l);
        return st;
    }
    fs_nav_clock_init(&g->clock, o->tick_rate > 0 ? o->tick_rate : 60);
    fs_nav_script_init(&g->record, g->clock.dt > 0 ? 1.0 / g->clock.dt : 60);
    g->recording = o->record != NULL;
    if (o->replay) {
        if ((st = fs_nav_script_load(o->replay, &g->replay, err))) return st;
        g->replaying = true;
        fs_nav_clock_init(&g->clock, g->replay.tick_rate);
        g->record.tick_rate = g->replay.tick_rate;
    }
    /* fly mode: the paper's free camera (Sec. 3.2 look update) carried by a sphere body with no
     * gravity, through the walker's collision (fs_nav_fly.h), starting at the level's camera */
    g->fly = o->fly;
    /* Levels cut by concat play from the resident scene too: its shadow support is closed over the
     * designed rooms and door groups that a light path's walk crosses (fs_gpu_resident.c). */
    g->use_stream = !o->whole_world;
    game__player_at_start(g);
    g->sim_speed = 1.0;
    return FS_OK;
}

/* Is the sphere centre p inside polytope `poly` of w (within a hair beyond a door plane, as the
 * collision world's hysteresis allows)? */
static bool game__inside(const fs_world *w, int poly, const double p[3])
{
    return poly >= 0 && poly < w->npolytopes && fs_polytope_sdist(&w->polytopes[poly], p) <= 2e-3;
}

/* Agent k's traced sphere gets a material of its own colour, added to the world before its GPU scene
 * is made (materials are not sorted, so indices stay valid). */
static void game__agent_materials(fs_world *w, int nagents, int *material)
{
    for (int i = 0; i < PLAY_MAX_AGENTS; i++) material[i] = -1;
    for (int i = 0; i < nagents; i++) {
        const float *c = k_agent_colors[i];
        fs_material m = { .diffuse = { c[0], c[1], c[2] }, .specular = { 0.4f, 0.4f, 0.4f }, .shininess = 32 };
        snprintf(m.name, sizeof m.name, "play:agent%d", i);
        fs_error merr = { 0 };
        if (fs_world_add_material(w, &m, &material[i], &merr) != FS_OK) material[i] = -1;
    }
}

/* The resident scene's first update (its layout, upload and the tracer's pipeline for the level's
 * features, seconds on lavapipe) for the camera where it is: at load time, under the loading
 * screen, and not in the first frame. */
static fs_status game__stream_prime(play_game *g, fs_error *err)
{
    if (!g->stream) return FS_OK;
    fs_camera cam;
    play_game_camera(g, &cam);
    g->nresident = fs_nav_resident(g->w, cam.polytope, cam.pos, g->budget, g->resident);
    fs_gpu_resident_stats us;
    fs_status st = fs_gpu_resident_update(g->stream, g->resident, &us, err);
    if (st == FS_OK && us.held > g->res_held_max) g->res_held_max = us.held;
    return st;
}

fs_status play_game_adopt(play_game *g, play_level *l, fs_gpu_present_timing *flushed, int cap, int *nflushed, char *note,
                          size_t nnote, fs_error *err)
{
    if (nflushed) *nflushed = 0;
    char room[64];
    int old_poly = g->fly ? g->cam.poly : g->player.room;
    snprintf(room, sizeof room, "%s", g->w->polytopes[old_poly].name);
    int np = fs_world_find_polytope(l->w, room);
    double pos[3];
    memcpy(pos, g->fly ? g->cam.pos : g->player.pos, sizeof pos);
    bool keep = np >= 0 && game__inside(l->w, np, pos);
    /* the new world's GPU scene first (its light paths, upload and tracer): if it cannot be made,
     * the old world goes on. The guides that will walk are those with a graph node at their start. */
    fs_gpu_resident *stream = NULL;
    fs_gpu_scene *scene = NULL;
    int material[PLAY_MAX_AGENTS];
    if (g->gpu) {
        int nag = 0;
        for (int i = 0; i < l->nguides && l->graph; i++)
            if (fs_nav_graph_nearest(l->graph, l->guides[i].start_room, l->guides[i].start) >= 0) nag++;
        game__agent_materials(l->w, nag, material);
        fs_status st = g->use_stream ? fs_gpu_resident_create(g->gpu, l->w, NULL, &stream, err)
                                     : fs_gpu_scene_create(g->gpu, l->w, &scene, err);
        /* frames in flight still read the old scene */
        if (st == FS_OK) st = fs_gpu_present_flush(g->present, flushed, cap, nflushed, err);
        if (st != FS_OK) {
            fs_gpu_resident_destroy(stream);
            fs_gpu_scene_destroy(scene);
            return st;
        }
    }
    fs_status st = game__take_level(g, l, err);
    if (st != FS_OK) {
        fs_gpu_resident_destroy(stream);
        fs_gpu_scene_destroy(scene);
        return st;
    }
    if (g->gpu) {
        fs_gpu_resident_destroy(g->stream);
        g->stream = stream;
        fs_gpu_scene_destroy(g->scene);
        g->scene = scene;
        memcpy(g->agent_material, material, sizeof material);
    }
    if (keep) {
        if (g->fly) g->cam.poly = np;
        else g->player.room = np;
        snprintf(note, nnote, "player kept in %s at %.6f %.6f %.6f", room, pos[0], pos[1], pos[2]);
    } else {
        game__player_at_start(g);
        const double *p = g->fly ? g->cam.pos : g->player.pos;
        snprintf(note, nnote, "%s %s %s: back to the level's start in %s at %.6f %.6f %.6f", np < 0 ? "room" : "the player's position in",
                 room, np < 0 ? "is gone" : "is outside it", g->w->polytopes[g->fly ? g->cam.poly : g->player.room].name, p[0], p[1], p[2]);
    }
    /* the new world is adopted now; should its first update fail, the next frame's update says so */
    fs_error perr = { 0 };
    (void)game__stream_prime(g, &perr);
    return FS_OK;
}

void play_game_destroy(play_game *g)
{
    play_watch_destroy(g->watch);
    fs_gpu_present_destroy(g->present);
    for (int i = 0; i < g->nagents; i++) fs_nav_agent_free(&g->agents[i].a);
    fs_gpu_scene_destroy(g->scene);
    fs_gpu_resident_destroy(g->stream);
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
        fs_nav_fly_tick(&g->cam, &g->bp, &g->wi, &in, g->clock.dt);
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
    if (g->fly) fs_nav_fly_camera(&g->cam, g->w, g->fov, cam);
    else fs_nav_player_camera(&g->player, g->w, &g->bp, g->fov, cam);
}

void play_game_hud(const play_game *g, double fps, int rw, int rh, char *out, size_t n)
{
    fs_camera cam;
    play_game_camera(g, &cam);
    char f[32];
    if (fps > 0) snprintf(f, sizeof f, "%.1f", fps);
    else snprintf(f, sizeof f, "--"); /* nothing measured yet (the first frame) */
    snprintf(out, n, "FPS %s | ROOM %s | RESIDENT %d/%d | %dx%d | TICK %llu%s", f, g->w->polytopes[cam.polytope].name,
             g->nresident, g->w->npolytopes, rw, rh, (unsigned long long)g->player.ticks, g->replaying ? " | REPLAY" : "");
}

/* A guide's body centre seen from the camera's polytope: the same polytope, or one door away
 * (mapped through that door's isometry). Returns false if neither. */
static bool game__agent_in_cam(const fs_world *w, const fs_camera *cam, const fs_nav_player *b, double out[3], int *via,
                               double through[3])
{
    *via = -1;
    if (b->room == cam->polytope) {
        memcpy(out, b->pos, sizeof(double) * 3);
        return true;
    }
    double best = INFINITY;
    /* the doors of the guide's room only (its facets' door lists), not every door of the world */
    const fs_polytope *R = &w->polytopes[b->room];
    for (int fi = 0; fi < R->nfacets; fi++)
        for (int k = 0; k < R->facets[fi].door_count; k++) {
            const fs_door *D = &w->doors[R->facets[fi].first_door + k];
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
            if (dd < best) {
                best = dd;
                memcpy(out, p, sizeof p);
                *via = D->twin;
                memcpy(through, x, sizeof x);
            }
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
        out[n++] = (fs_gpu_sphere){ .polytope = b->room, .center = { b->pos[0], b->pos[1], b->pos[2] }, .radius = r, .material = g->agent_material[i] };
        const fs_polytope *P = &w->polytopes[b->room];
        for (int f = 0; f < P->nfacets; f++) {
            const fs_facet *fa = &P->facets[f];
            double dist = fa->offset - (fa->normal[0] * b->pos[0] + fa->normal[1] * b->pos[1] + fa->normal[2] * b->pos[2]);
            if (dist >= r) continue;
            for (int k = 0; k < fa->door_count && n < cap; k++) {
                const fs_door *d = &w->doors[fa->first_door + k];
                double c[3];
                fs_door_map_point(d, b->pos, c);
                out[n++] = (fs_gpu_sphere){ .polytope = d->to, .center = { c[0], c[1], c[2] }, .radius = r, .material = g->agent_material[i] };
            }
        }
    }
    return n;
}

/* The guides' names above their heads, at output resolution (ow x oh), where the camera sees them. */
static int game__markers(play_game *g, int ow, int oh, const fs_camera *cam, fs_gpu_overlay_text *out, int cap)
{
    const fs_world *w = g->w;
    int n = 0;
    if (w->m != 3) return 0;
    double left[3];
    fs_camera_left(cam, left);
    double ty = tan(cam->fov_deg * M_PI / 360.0), tx = ty * ow / oh;
    for (int i = 0; i < g->nagents && n < cap; i++) {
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
        double px = (u + 1) * 0.5 * ow, py = (1 - v) * 0.5 * oh;
        double rad = g->bp.radius / z / ty * 0.5 * oh;
        if (px < -rad || px > ow + rad || py < -rad || py > oh + rad) continue;
        int sc = oh >= 500 ? 2 : 1;
        const float *c = g->agents[i].color;
        out[n++] = (fs_gpu_overlay_text){ .x = (int)(px - play_text_width(g->agents[i].def.name, sc) / 2), .y = (int)(py - rad - 10 * sc), .scale = sc, .shadow = true, .rgb = { c[0], c[1], c[2] }, .text = g->agents[i].def.name };
    }
    return n;
}

fs_status play_game_gpu(play_game *g, fs_gpu *gpu, int out_w, int out_h, fs_error *err)
{
    g->gpu = gpu;
    g->gpu_tried = true;
    game__agent_materials(g->w, g->nagents, g->agent_material);
    /* the device holds the resident set only (fs_gpu_resident.h), laid out here for the start;
     * with --whole-world the whole world, with the resident set as a mask */
    fs_status st = g->use_stream ? fs_gpu_resident_create(gpu, g->w, NULL, &g->stream, err) : fs_gpu_scene_create(gpu, g->w, &g->scene, err);
    if (st == FS_OK) st = game__stream_prime(g, err);
    if (st != FS_OK) return st;
    if (!g->present) {
        fs_gpu_present_desc pd = { .width = out_w, .height = out_h, .font = play_font_table() };
        st = fs_gpu_present_create(gpu, &pd, &g->present, err);
    }
    return st;
}

static const float k_hud_fg[3] = { 1, 1, 0.85f }, k_warn[3] = { 1.0f, 0.55f, 0.35f };

fs_status play_game_frame(play_game *g, int rw, int rh, double fps, bool hud, fs_gpu_present_timing *done, fs_error *err)
{
    fs_camera cam;
    play_game_camera(g, &cam);
    g->nresident = fs_nav_resident(g->w, cam.polytope, cam.pos, g->budget, g->resident);
    int ow, oh;
    fs_gpu_present_size(g->present, &ow, &oh);
    fs_gpu_sphere spheres[4 * PLAY_MAX_AGENTS];
    int ns = game__agent_spheres(g, spheres, 4 * PLAY_MAX_AGENTS);
    /* the resident set reaches the renderer: the GPU scene holds it (and the polytopes its shadow
     * rays cross), updated in place as it changes; rays entering a polytope outside it end there (it
     * lies beyond the ray budget, so the picture is the whole world's; tests/nav nav_stream_image,
     * nav_stream_walk). The mask test per crossing is on only when something is left out: it doubles
     * the trace time on lavapipe where every ray crosses many doors (the 3-torus, one polytope). */
    const uint8_t *mask = g->nresident < g->w->npolytopes ? g->resident : NULL;
    fs_gpu_render_desc wd = { .camera = &cam, .mode = FS_GPU_PHONG, .spheres = spheres, .nspheres = ns }, rd = wd;
    rd.resident = mask;
    if (g->use_stream) {
        fs_gpu_resident_stats us;
        fs_status ust = fs_gpu_resident_update(g->stream, g->resident, &us, err);
        if (ust != FS_OK) return ust;
        g->res_updates++;
        if (us.entered || us.left || us.bytes_uploaded) g->res_changes++;
        g->res_relayouts += us.relayout;
        g->res_upload_ms += us.upload_ms;
        g->res_wait_ms += us.wait_ms;
        g->res_bytes += us.bytes_uploaded;
        if (us.held > g->res_held_max) g->res_held_max = us.held;
        if (us.device_bytes > g->res_device_max) g->res_device_max = us.device_bytes;
        if ((ust = fs_gpu_resident_map_desc(g->stream, &wd, &rd, err)) != FS_OK) return ust;
    }
    fs_gpu_overlay_text texts[PLAY_MAX_AGENTS + 3];
    fs_gpu_overlay_rect rects[3];
    int nt = game__markers(g, ow, oh, &cam, texts, PLAY_MAX_AGENTS), nr = 0;
    char line[256], warn[160];
    if (hud) {
        /* text at output resolution: 2x the 5x7 font from 700 px high, 3x from 1400 */
        int sc = oh >= 1400 ? 3 : oh >= 700 ? 2
                                            : 1;
        play_game_hud(g, fps, rw, rh, line, sizeof line);
        rects[nr++] = (fs_gpu_overlay_rect){ 0, 0, ow, 11 * sc, { 0, 0, 0 }, 0.55f };
        texts[nt++] = (fs_gpu_overlay_text){ .x = 3 * sc, .y = 2 * sc, .scale = sc, .rgb = { k_hud_fg[0], k_hud_fg[1], k_hud_fg[2] }, .text = line };
        if (g->sim_speed < 0.95) {
            /* the clock caps catch-up per frame (fs_nav_clock.max_frame): say that the game runs slow */
            snprintf(warn, sizeof warn, "SIMULATION BEHIND: %.0f%% SPEED (UNDER %.0f TICKS/S)", 100 * g->sim_speed, 1.0 / g->clock.dt);
            rects[nr++] = (fs_gpu_overlay_rect){ 0, 11 * sc, ow, 22 * sc, { 0.12f, 0, 0 }, 0.85f };
            texts[nt++] = (fs_gpu_overlay_text){ .x = 3 * sc, .y = 13 * sc, .scale = sc, .rgb = { k_warn[0], k_warn[1], k_warn[2] }, .text = warn };
        }
        /* --watch: the reload under way or just done, or the last reload's error (the world kept) */
        int row = nr;
        const char *rl = g->hud_error[0]                                                                           ? g->hud_error
                         : g->hud_reload[0] && (g->hud_reload_until == 0 || g->player.ticks < g->hud_reload_until) ? g->hud_reload
                                                                                                                   : NULL;
        if (rl) {
            bool bad = g->hud_error[0] != 0;
            rects[nr++] = (fs_gpu_overlay_rect){ 0, 11 * sc * row, ow, 11 * sc * (row + 1), { bad ? 0.12f : 0.0f, 0, bad ? 0 : 0.1f }, 0.85f };
            texts[nt++] = (fs_gpu_overlay_text){ .x = 3 * sc, .y = 11 * sc * row + 2 * sc, .scale = sc, .rgb = { bad ? k_warn[0] : k_hud_fg[0], bad ? k_warn[1] : k_hud_fg[1], bad ? k_warn[2] : k_hud_fg[2] }, .text = rl };
        }
    }
    fs_gpu_frame_desc fd = { .scene = g->use_stream ? fs_gpu_resident_scene(g->stream) : g->scene, .render = &rd, .render_width = rw, .render_height = rh, .rects = rects, .nrects = nr, .texts = texts, .ntexts = nt };
    return fs_gpu_present_frame(g->present, &fd, done, err);
}

fs_status play_game_loading(fs_gpu_present *p, const char *title, const char *stage, double fraction, fs_error *err)
{
    int ow, oh;
    fs_gpu_present_size(p, &ow, &oh);
    int sc = oh >= 1400 ? 6 : oh >= 700 ? 4
                                        : 2;
    int bw = ow * 6 / 10, bx = (ow - bw) / 2, by = oh / 2, bh = 4 * sc;
    if (fraction < 0) fraction = 0;
    if (fraction > 1) fraction = 1;
    char pct[32];
    snprintf(pct, sizeof pct, "%d%%", (int)(100 * fraction + 0.5));
    fs_gpu_overlay_rect rects[2] = {
        { bx, by, bx + bw, by + bh, { 0.15f, 0.15f, 0.18f }, 1.0f },
        { bx, by, bx + (int)(bw * fraction), by + bh, { 0.9f, 0.75f, 0.2f }, 1.0f },
    };
    fs_gpu_overlay_text texts[3] = {
        { .x = bx, .y = by - 12 * sc, .scale = sc, .rgb = { 1, 1, 1 }, .text = title },
        { .x = bx, .y = by + bh + 4 * sc, .scale = sc / 2, .rgb = { 0.8f, 0.8f, 0.8f }, .text = stage },
        { .x = bx + bw - play_text_width(pct, sc / 2), .y = by + bh + 4 * sc, .scale = sc / 2, .rgb = { 0.8f, 0.8f, 0.8f }, .text = pct },
    };
    fs_gpu_frame_desc fd = { .background = { 0.02f, 0.02f, 0.03f }, .rects = rects, .nrects = 2, .texts = texts, .ntexts = 3 };
    return fs_gpu_present_frame(p, &fd, NULL, err);
}

fs_status play_game_screenshot(play_game *g, const char *prefix, fs_error *err)
{
    char path[1200];
    snprintf(path, sizeof path, "%s_%05llu.png", prefix, (unsigned long long)g->player.ticks);
    uint8_t *rgb = NULL;
    int w = 0, h = 0;
    fs_status st = fs_gpu_present_read(g->present, &rgb, &w, &h, err);
    if (st == FS_OK) st = fs_write_png_rgb8(path, w, h, rgb, err);
    free(rgb);
    if (st == FS_OK) {
        g->shots_taken++;
        printf("screenshot %s (%dx%d)\n", path, w, h);
    }
    return st;
}

void play_bench_input(uint64_t tick, double tick_rate, fs_nav_input *in)
{
    /* Walk forward turning slowly, with a sideways step and a look up and down now and then, so
     * the view sweeps walls, doors and the rooms beyond; the same input on every level and run. */
    memset(in, 0, sizeof *in);
    double t = (double)tick / tick_rate;
    in->fwd = 1.0f;
    in->side = (float)(fmod(t, 8.0) < 2.0 ? 0.5 : 0.0);
    in->yaw = (float)(0.6 / tick_rate * (fmod(t, 12.0) < 6.0 ? 1.0 : -1.0));
    in->pitch = (float)(0.15 / tick_rate * sin(t * 0.7));
}

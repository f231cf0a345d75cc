/* walk_rooms.c - walk a scripted path through a level with the installed foldspace library and print
 * each room entered.
 *   walk_rooms LEVEL.json [STEP ...]     STEP: fSECONDS (walk forward) or tDEGREES (turn left)
 * The walker starts on the floor below the level's camera, facing its view, and moves with the
 * player's walk code (collision, doors, gravity) at 60 ticks per second. Default script: f3 t90 f2. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include <foldspace/foldspace.h>

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: walk_rooms LEVEL.json [fSECONDS | tDEGREES ...]\n");
        return 2;
    }
    char *def[] = { "f3", "t90", "f2" };
    char **steps = argc > 2 ? argv + 2 : def;
    int nsteps = argc > 2 ? argc - 2 : 3;
    fs_error err;
    fs_world *w = NULL;
    if (fs_level_load(argv[1], &w, &err) != FS_OK) {
        char line[1600];
        fs_error_format(&err, line, sizeof line);
        fprintf(stderr, "walk_rooms: %s\n", line);
        return 1;
    }
    fs_nav_body_params bp = FS_NAV_BODY_DEFAULT;
    fs_nav_collision *coll = NULL;
    if (w->m != 3 || fs_nav_collision_create(w, bp.radius, &coll, &err) != FS_OK) {
        fprintf(stderr, "walk_rooms: %s\n", w->m != 3 ? "walking needs a 3-manifold level" : err.msg);
        fs_world_destroy(w);
        return 1;
    }
    fs_nav_world_if wi = fs_nav_collision_iface(coll);
    const fs_camera *cam = &w->camera;
    double pos[3] = { cam->pos[0], cam->pos[1], cam->pos[2] }, fwd[3] = { cam->view[0], cam->view[1], 0 };
    double len = hypot(fwd[0], fwd[1]);
    if (len < 1e-9) {
        fwd[0] = 1;
        fwd[1] = 0;
    } else {
        fwd[0] /= len;
        fwd[1] /= len;
    }
    fs_nav_player p;
    fs_nav_player_init(&p, cam->polytope, pos, fwd);
    const double dt = 1.0 / 60.0;
    int room = p.room;
    printf("start in %s\n", w->polytopes[room].name);
    for (int s = 0; s < nsteps; s++) {
        char kind = steps[s][0];
        double v = atof(steps[s] + 1);
        if (kind == 't') {
            /* one tick turning by the whole angle (yaw > 0 turns left) */
            fs_nav_input in = { .yaw = (float)(v * 3.14159265358979323846 / 180.0) };
            fs_nav_player_tick(&p, &bp, &wi, &in, dt);
            continue;
        }
        if (kind != 'f' || !(v >= 0)) {
            fprintf(stderr, "walk_rooms: bad step \"%s\" (fSECONDS or tDEGREES)\n", steps[s]);
            break;
        }
        for (int t = 0; t < (int)lround(v / dt); t++) {
            fs_nav_input in = { .fwd = 1.0f };
            fs_nav_player_tick(&p, &bp, &wi, &in, dt);
            if (p.room != room) {
                room = p.room;
                printf("tick %llu: entered %s at (%.2f, %.2f, %.2f), %d door(s) crossed\n", (unsigned long long)p.ticks,
                       w->polytopes[room].name, p.pos[0], p.pos[1], p.pos[2], p.crossings);
            }
        }
    }
    printf("end in %s at (%.2f, %.2f, %.2f) after %llu ticks, %d door(s) crossed\n", w->polytopes[p.room].name, p.pos[0],
           p.pos[1], p.pos[2], (unsigned long long)p.ticks, p.crossings);
    fs_nav_collision_destroy(coll);
    fs_world_destroy(w);
    return 0;
}

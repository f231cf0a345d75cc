/* test_concat_render.c - consistency of a concatenation with rendering: concatenate a demo level (a
 * 3-manifold, or a 2-manifold such as house3_2d, which both tracers render as a 1-D view stretched
 * over the rows) (poses and joints by fs_concat), write it with its computed poses (fs_level_save to a temp
 * dir), load it back, and render the loaded level lit through the light-ray paths with the CPU
 * reference (n-D, from the computed poses: fs_ref_render_lit) and with the GPU tracer (intrinsic, the same loaded level, joints included). At least 99.9%
 * of the pixels must carry the same id and same-id pixels may differ by at most 2/255 per 8-bit sRGB
 * channel (the criteria of tests/gpu/test_gpu_vs_ref.c). Prints the figures and the residual link
 * lengths (how far the n-D picture is from the intrinsic one).
 * Also checks, independently of the solver's contact model, that no two bodies overlap once eroded
 * by 0.1% of their width (concat_case_overlaps). With "impossible 1" the level must instead be
 * reported impossible with the proof of concat_touch.c (two points of one polytope glued together).
 * With "split K" the level is first cut (fs_concat_split_self_meeting, K cuts expected), and the GPU
 * renders of the cut and the uncut level (both intrinsic) must be identical in colour: the cut
 * world is the same manifold.
 * The solve is fs_concat_solve_by_cuts (cut, do not add), as in `foldspace concat`: with "cuts K" K
 * boxes must have been cut, and then the reference on the cut level's poses is compared with the
 * GPU on the ORIGINAL, uncut level (pixel ids mapped from the pieces to the polytope they were cut
 * from): the same world, checked. "allow_joints 1" makes joints where cuts do not help.
 * When the solve cut the level (boxes or oblique planes), the GPU renders of the cut and the uncut
 * level must agree in colour too. "nocuts 1" solves the level as designed with joints allowed
 * (what --allow-joints did before cuts helped).
 * Usage: test_concat_render LEVEL.json [seed S] [restarts K] [dim N] [joints J] [impossible 1] [split K]
 *        [cuts K] [allow_joints 1] [nocuts 1] [solve 0: stop after the cut check] [render 0: no renders of the cut]
 *        [near P: up to P pixels per view of the cut-vs-uncut GPU renders may differ by more than 2/255]
 *        [meshref 1: write the posed level with its file meshes as references (fs_level_save_opts), check it
 *        against the same level written inline (same triangles, identical GPU renders) and the bad cases
 *        of a mesh file changed or removed after reading; the same-world check then runs on it] */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "concat_cases.h"
#include "fs_concat.h"
#include "fs_level.h"
#include "fs_ref.h"
#include "fs_shared.h"
#include "fs_test.h"
#include "gpu_test_util.h"

#define W 96
#define H 54
#define MIN_SAME_ID 0.999
#define COLOR_TOL 2

/* The same manifold: the intrinsic GPU renders of the uncut level w and the cut one agree in
 * colour (at most 1/255) from the camera and two turned views (ids name other polytopes). With
 * near_px > 0 (the beam lattice) up to near_px pixels per view may differ by more: the issue's
 * criterion, colour within 2/255 on at least 99.9% of the pixels. */
static int near_px = 0;
static bool same_renders(const char *name, const fs_world *w, const fs_world *cut)
{
    fs_error err = { 0 };
    bool ok = true;
    fs_gpu *g0 = NULL;
    fs_gpu_desc d0 = FS_GPU_DESC_DEFAULT;
    fs_gpu_scene *s0 = NULL, *s1 = NULL;
    fs_frame *f0 = fs_frame_create(W, H), *f1 = fs_frame_create(W, H);
    if (f0 && f1 && fs_gpu_create(&d0, &g0, &err) == FS_OK && fs_gpu_scene_create(g0, w, &s0, &err) == FS_OK &&
        fs_gpu_scene_create(g0, cut, &s1, &err) == FS_OK) {
        static const double yaws0[] = { 0.0, 50.0, -65.0 };
        for (int v = 0; v < 3; v++) {
            fs_camera cam = gpu_test_turn(&w->camera, w->m, yaws0[v]);
            fs_camera cam1 = cam;
            cam1.polytope = cut->camera.polytope;
            /* exact light: the fast mode resamples the paths of a polytope with more than 8, and the
             * pieces hold fewer paths than their room (those that reach them), so it would resample
             * differently */
            fs_gpu_render_desc r0 = { .camera = &cam, .light = FS_GPU_LIGHT_MODE_EXACT }, r1 = { .camera = &cam1, .light = FS_GPU_LIGHT_MODE_EXACT };
            if (fs_gpu_render(s0, &r0, f0, NULL, &err) != FS_OK || fs_gpu_render(s1, &r1, f1, NULL, &err) != FS_OK) {
                gpu_test_print_error("gpu render (cut vs uncut)", &err);
                ok = false;
                break;
            }
            int worst = 0, over = 0, bad_px = 0;
            for (long i = 0; i < 3L * W * H; i++) {
                int dd = abs((int)fs_linear_to_srgb8(f0->rgb[i]) - (int)fs_linear_to_srgb8(f1->rgb[i]));
                if (dd > worst) worst = dd;
                over += dd > 1;
                if (i % 3 == 0) {
                    int pd = 0;
                    for (int k = 0; k < 3; k++) pd = fmax(pd, abs((int)fs_linear_to_srgb8(f0->rgb[i + k]) - (int)fs_linear_to_srgb8(f1->rgb[i + k])));
                    bad_px += pd > COLOR_TOL;
                }
                if (dd > 1 && getenv("FS_TEST_VERBOSE"))
                    printf("  pixel (%ld, %ld): uncut id poly %d surface %u, cut id poly %d surface %u: %d/255\n", (i / 3) % W, (i / 3) / W,
                           FS_ID_POLY(f0->id[i / 3]), FS_ID_SURFACE(f0->id[i / 3]), FS_ID_POLY(f1->id[i / 3]), FS_ID_SURFACE(f1->id[i / 3]), dd);
            }
            printf("%s view %+4.0f deg: cut vs uncut level (GPU, intrinsic): max colour diff %d/255 (%d channel(s) over 1/255, "
                   "%d pixel(s) over %d/255)\n",
                   name, yaws0[v], worst, over, bad_px, COLOR_TOL);
            ok &= near_px > 0 ? bad_px <= near_px && bad_px <= (1.0 - MIN_SAME_ID) * W * H : worst <= 1;
        }
    } else {
        gpu_test_print_error("gpu (cut vs uncut)", &err);
        ok = false;
    }
    fs_frame_destroy(f0);
    fs_frame_destroy(f1);
    fs_gpu_scene_destroy(s0);
    fs_gpu_scene_destroy(s1);
    fs_gpu_destroy(g0);
    return ok;
}

/* Meshes read from a file, written as references to it (fs_level_save_opts, what `foldspace concat`
 * does): the level written so and the one with the triangles inline load to the same triangles bit
 * for bit, and the GPU renders of the two (camera and two turned views) are identical in colour and
 * id. Then the bad cases: a mesh file that changed or vanished after the world was read makes the
 * save fail with nothing written. */
static bool file_size(const char *path, long *size)
{
    FILE *f = fopen(path, "rb");
    if (!f) return false;
    fseek(f, 0, SEEK_END);
    *size = ftell(f);
    fclose(f);
    return true;
}

static bool copy_file(const char *from, const char *to)
{
    FILE *a = fopen(from, "rb"), *b = fopen(to, "wb");
    bool ok = a && b;
    char buf[65536];
    size_t n;
    while (ok && (n = fread(buf, 1, sizeof buf, a)) > 0) ok = fwrite(buf, 1, n, b) == n;
    if (a) fclose(a);
    if (b && fclose(b) != 0) ok = false;
    return ok;
}

static bool mesh_refs_same(const char *name, const fs_world *posed)
{
    bool ok = true;
    fs_error err = { 0 };
    char dir[64] = "fs_concat_meshref_XXXXXX", refs[128], inl[128];
    if (!mkdtemp(dir)) return false; /* below the build folder: inside the content root of the meshes */
    snprintf(refs, sizeof refs, "%s/refs.json", dir);
    snprintf(inl, sizeof inl, "%s/inline.json", dir);
    int nfile = 0;
    for (int i = 0; i < posed->nobjects; i++) nfile += posed->objects[i].mesh_file > 0;
    fs_level_save_options so = { .mesh_files = true };
    fs_world *a = NULL, *b = NULL;
    CHECK(fs_level_save_opts(posed, refs, &so, &err) == FS_OK);
    CHECK_EQ_INT(so.meshes_inlined, 0);
    CHECK(fs_level_save(posed, inl, &err) == FS_OK);
    long sa = 0, sb = 0;
    CHECK(file_size(refs, &sa) && file_size(inl, &sb));
    printf("%s: %d mesh(es) from files; level written with references %ld bytes, inline %ld bytes\n", name, nfile, sa, sb);
    CHECK(nfile > 0);
    CHECK(fs_level_load(refs, &a, &err) == FS_OK);
    CHECK(fs_level_load(inl, &b, &err) == FS_OK);
    if (!a || !b) {
        gpu_test_print_error("reload", &err);
        ok = false;
        goto done;
    }
    CHECK_EQ_INT(a->ntris, b->ntris);
    CHECK_EQ_INT(a->ntris, posed->ntris);
    CHECK_EQ_INT(a->nobjects, b->nobjects);
    if (a->ntris != b->ntris || a->ntris != posed->ntris || a->nobjects != b->nobjects) {
        ok = false;
        goto done;
    }
    CHECK(memcmp(a->tris, b->tris, sizeof *a->tris * (size_t)a->ntris) == 0);
    CHECK(memcmp(a->tris, posed->tris, sizeof *a->tris * (size_t)a->ntris) == 0);
    int na = 0, nb = 0;
    for (int i = 0; i < a->nobjects; i++) {
        const fs_object *x = &a->objects[i], *y = &b->objects[i];
        CHECK(x->kind == y->kind && x->polytope == y->polytope && x->first_tri == y->first_tri && x->tri_count == y->tri_count &&
              x->has_uv == y->has_uv && !memcmp(x->bmin, y->bmin, sizeof x->bmin) && !memcmp(x->bmax, y->bmax, sizeof x->bmax));
        na += x->mesh_file > 0;
        nb += y->mesh_file > 0;
    }
    CHECK_EQ_INT(na, nfile); /* the references were read as files again ... */
    CHECK_EQ_INT(nb, 0);     /* ... and the inline level holds none */
    {
        fs_gpu *g = NULL;
        fs_gpu_desc d = FS_GPU_DESC_DEFAULT;
        fs_gpu_scene *s0 = NULL, *s1 = NULL;
        fs_frame *f0 = fs_frame_create(W, H), *f1 = fs_frame_create(W, H);
        bool up = f0 && f1 && fs_gpu_create(&d, &g, &err) == FS_OK && fs_gpu_scene_create(g, a, &s0, &err) == FS_OK &&
                  fs_gpu_scene_create(g, b, &s1, &err) == FS_OK;
        if (!up) gpu_test_print_error("gpu (references vs inline)", &err);
        CHECK(up);
        static const double yaws[] = { 0.0, 50.0, -65.0 };
        for (int v = 0; v < 3 && up; v++) {
            fs_camera cam = gpu_test_turn(&a->camera, a->m, yaws[v]);
            fs_gpu_render_desc r = { .camera = &cam, .light = FS_GPU_LIGHT_MODE_EXACT };
            if (fs_gpu_render(s0, &r, f0, NULL, &err) != FS_OK || fs_gpu_render(s1, &r, f1, NULL, &err) != FS_OK) {
                gpu_test_print_error("gpu render (references vs inline)", &err);
                CHECK(0);
                break;
            }
            long same_rgb = 0, same_id = 0;
            for (long i = 0; i < (long)W * H; i++) {
                same_rgb += !memcmp(&f0->rgb[3 * i], &f1->rgb[3 * i], 3 * sizeof f0->rgb[0]);
                same_id += f0->id[i] == f1->id[i];
            }
            printf("%s view %+4.0f deg: level with mesh references vs inline (GPU): %ld/%ld pixels same colour bit for bit, "
                   "%ld same id\n",
                   name, yaws[v], same_rgb, (long)W * H, same_id);
            CHECK_EQ_INT(same_rgb, W * H);
            CHECK_EQ_INT(same_id, W * H);
        }
        fs_frame_destroy(f0);
        fs_frame_destroy(f1);
        fs_gpu_scene_destroy(s0);
        fs_gpu_scene_destroy(s1);
        fs_gpu_destroy(g);
    }
    {
        /* bad input: the first mesh file, copied beside the level and read from there; then changed
         * (another mesh in its place), then removed: each save fails and writes nothing */
        const fs_object *mo = NULL;
        for (int i = 0; i < posed->nobjects && !mo; i++)
            if (posed->objects[i].mesh_file > 0) mo = &posed->objects[i];
        char mesh[128], lvl[128], out[128];
        snprintf(mesh, sizeof mesh, "%s/m.glb", dir);
        snprintf(lvl, sizeof lvl, "%s/one.json", dir);
        snprintf(out, sizeof out, "%s/one_out.json", dir);
        const fs_mesh_file *mf = mo ? &posed->mesh_files[mo->mesh_file - 1] : NULL;
        CHECK(mf && copy_file(mf->path, mesh));
        FILE *f = fopen(lvl, "w");
        CHECK(f != NULL);
        if (f && mf) {
            /* a room big enough for any placement of the test meshes */
            fprintf(f, "{\"format\": \"foldspace-level/1\", \"name\": \"one mesh\", \"manifold_dim\": 3,\n"
                       " \"materials\": {\"m\": {\"diffuse\": [0.5, 0.5, 0.5]}},\n"
                       " \"polytopes\": [{\"name\": \"room\", \"box\": [40, 40, 40], \"material\": \"m\",\n"
                       "   \"objects\": [{\"type\": \"mesh\", \"material\": \"m\", \"file\": \"m.glb\", \"translate\": [20, 20, 20]}]}],\n"
                       " \"doors\": [], \"camera\": {\"polytope\": \"room\", \"position\": [1, 1, 1], \"look_at\": [20, 20, 20]}}\n");
            fclose(f);
        }
        fs_world *one = NULL;
        CHECK(fs_level_load(lvl, &one, &err) == FS_OK);
        if (!one) gpu_test_print_error(lvl, &err);
        if (one) {
            CHECK(one->nobjects == 1 && one->objects[0].mesh_file > 0);
            fs_level_save_options o1 = { .mesh_files = true };
            memset(&err, 0, sizeof err);
            CHECK(fs_level_save_opts(one, out, &o1, &err) == FS_OK); /* as read: fine */
            remove(out);
            /* another mesh of the same folder in its place (the teapot or the bunny) */
            char other[1200];
            snprintf(other, sizeof other, "%s/meshes/%s", gpu_test_content_dir(), strstr(mf->path, "teapot") ? "bunny.glb" : "teapot.glb");
            CHECK(copy_file(other, mesh));
            memset(&err, 0, sizeof err);
            CHECK(fs_level_save_opts(one, out, &o1, &err) != FS_OK);
            printf("%s: mesh file changed after reading: %s\n", name, err.msg);
            CHECK(strstr(err.msg, "no longer gives the triangles") != NULL);
            CHECK(access(out, F_OK) != 0);
            remove(mesh);
            memset(&err, 0, sizeof err);
            CHECK(fs_level_save_opts(one, out, &o1, &err) != FS_OK);
            printf("%s: mesh file removed after reading: %s\n", name, err.msg);
            CHECK(strstr(err.msg, "m.glb") != NULL);
            CHECK(access(out, F_OK) != 0);
            fs_world_destroy(one);
        }
        remove(mesh);
        remove(lvl);
        remove(out);
    }
done:
    fs_world_destroy(a);
    fs_world_destroy(b);
    remove(refs);
    remove(inl);
    rmdir(dir);
    return ok;
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        fprintf(stderr, "usage: test_concat_render LEVEL.json [seed S] [restarts K] [dim N] [joints J]\n");
        return 2;
    }
    fs_concat_options o = { 0 };
    o.seed = 1;
    bool oblique = false;
    int want_joints = -1, want_impossible = 0, want_split = 0, want_cuts = 0, allow_joints = 0, solve = 1, render = 1, nocuts = 0;
    int meshref = 0;
    for (int i = 2; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "seed")) o.seed = strtoull(argv[i + 1], NULL, 10);
        else if (!strcmp(argv[i], "restarts")) o.restarts = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "dim")) o.dim_start = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "joints")) want_joints = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "impossible")) want_impossible = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "split")) want_split = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "cuts")) want_cuts = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "allow_joints")) allow_joints = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "solve")) solve = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "render")) render = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "nocuts")) nocuts = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "near")) near_px = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "meshref")) meshref = atoi(argv[i + 1]);
    }
    char path[1200];
    if (strchr(argv[1], '/')) snprintf(path, sizeof path, "%s", argv[1]); /* a test fixture */
    else snprintf(path, sizeof path, "%s/levels/%s", gpu_test_content_dir(), argv[1]);
    fs_error err = { 0 };
    fs_world *w = NULL, *posed = NULL, *back = NULL, *orig = NULL;
    fs_concat_problem *p = NULL;
    fs_concat_result r = { 0 };
    if (fs_level_load(path, &w, &err) != FS_OK) {
        gpu_test_print_error(path, &err);
        return 1;
    }
    CHECK(w->m == 3 || w->m == 2);
    if (want_split) {
        fs_world *cut = NULL;
        int ns = 0;
        char why[2400];
        CHECK(fs_concat_split_self_meeting(w, 16, &cut, &ns, why, sizeof why, &err) == FS_OK);
        printf("%s: %d cut(s): %s\n", argv[1], ns, why);
        CHECK_EQ_INT(ns, want_split);
        if (!cut) {
            fs_world_destroy(w);
            return TEST_RESULT();
        }
        CHECK_EQ_INT(cut->npolytopes, w->npolytopes + 2 * ns);
        /* the same manifold: the intrinsic GPU renders agree in colour (ids name other polytopes) */
        if (render) CHECK(same_renders(argv[1], w, cut));
        orig = w; /* the same-world check below renders the original */
        w = cut;
        if (!solve) {
            fs_world_destroy(w);
            fs_world_destroy(orig);
            return TEST_RESULT();
        }
    }
    if (o.dim_start && !o.dim_max) o.dim_max = o.dim_start + 1;
    {
        fs_world *cut = NULL;
        char why[800];
        why[0] = 0;
        if (nocuts) { /* today's --allow-joints where cuts do not help: the level as designed, joints allowed */
            CHECK(fs_concat_problem_from_world(w, &p, &err) == FS_OK);
            if (p) CHECK(fs_concat_solve(p, &o, &r, &err) == FS_OK);
        } else
            CHECK(fs_concat_solve_by_cuts(w, &o, 0, &cut, &p, &r, why, sizeof why, &err) == FS_OK);
        if (!p) {
            fs_world_destroy(w);
            fs_world_destroy(orig);
            return TEST_RESULT();
        }
        oblique = strstr(why, "oblique planes") != NULL || strstr(why, "radial planes") != NULL; /* pieces of plane cuts */
        int ncut = 0;
        for (const char *q = why; cut && (q = strstr(q, " cut in ")) != NULL; q++) ncut++;
        printf("%s: %d box(es) cut%s%s\n", argv[1], ncut, cut ? ": " : "", cut ? why : "");
        CHECK_EQ_INT(ncut, want_cuts);
        if (cut && render) CHECK(same_renders(argv[1], w, cut)); /* the cut level is the same manifold */
        if (cut) {
            if (orig) fs_world_destroy(w); /* keep the very first, uncut level */
            else orig = w;
            w = cut;
        }
        if (r.outcome == FS_CONCAT_FAILED && allow_joints) {
            fs_concat_result_free(&r);
            fs_concat_problem_destroy(p);
            p = NULL;
            CHECK(fs_concat_problem_from_world(w, &p, &err) == FS_OK);
            if (!p) {
                fs_world_destroy(w);
                fs_world_destroy(orig);
                return TEST_RESULT();
            }
            CHECK(fs_concat_solve(p, &o, &r, &err) == FS_OK);
        }
    }
    fs_concat_outcome st = r.outcome;
    printf("%s: %s (%d attempts, %.2f s)\n", argv[1], r.message, r.attempts, r.wall_s);
    if (want_impossible) {
        /* a proof, found before any attempt: no iterations spent */
        CHECK_EQ_INT(st, FS_CONCAT_IMPOSSIBLE);
        CHECK(strstr(r.message, "glued to one point of the manifold") != NULL);
        CHECK_EQ_INT(r.attempts, 0);
        goto done;
    }
    CHECK_EQ_INT(st, FS_CONCAT_OK);
    if (st != FS_CONCAT_OK) goto done;
    {
        char why[256];
        int skipped = 0, over = concat_case_overlaps(p, &r, 0.001, &skipped, why, sizeof why);
        printf("%s: independent overlap check (bodies eroded by 0.1%%): %d overlapping pair(s)%s%s, %d non-box bod(ies) skipped\n",
               argv[1], over, over ? ": " : "", why, skipped);
        CHECK_EQ_INT(over, 0);
        CHECK_EQ_INT(skipped, 0);
    }
    if (want_joints >= 0) CHECK_EQ_INT(r.njoints, want_joints);
    CHECK(fs_concat_apply_to_world(w, p, &r, &posed, &err) == FS_OK);
    if (!posed) goto done;
    double rot_err, link;
    fs_concat_check_world(posed, &rot_err, &link);
    printf("%s: n = %d, %d joint(s), residual links: largest %.3g (solver %.3g, scale %.3g), "
           "max |E_B^T Rot E_A - T| = %.3g\n",
           argv[1], r.n, r.njoints, link, r.max_link, r.scale, rot_err);
    CHECK(link <= 1e-6 * r.scale);
    CHECK(rot_err <= 1e-6);

    /* write with the computed poses, load back */
    /* a level with sky maps is written below the build folder (inside the repository's content
     * root, where the maps it names are: a save refuses a map outside the root of the folder
     * written to), others into /tmp */
    char dir[64], out[256];
    /* with "meshref 1" the level is written as `foldspace concat` writes it, its file meshes as
     * references (below the build folder too), and the checks below run on that */
    if (meshref) CHECK(mesh_refs_same(argv[1], posed));
    snprintf(dir, sizeof dir, "%s", posed->nskies > 0 || meshref ? "fs_concat_render_XXXXXX" : "/tmp/fs_concat_render_XXXXXX");
    CHECK(mkdtemp(dir) != NULL);
    snprintf(out, sizeof out, "%s/posed.json", dir);
    fs_level_save_options so = { .mesh_files = meshref != 0 };
    CHECK(fs_level_save_opts(posed, out, &so, &err) == FS_OK);
    CHECK_EQ_INT(so.meshes_inlined, 0);
    CHECK(fs_level_load(out, &back, &err) == FS_OK);
    remove(out);
    for (int k = 0; k < 16; k++) { /* textures the save copied beside the level (docs/level-format.md "Saving") */
        char tex[300];
        static const char *const exts[] = { ".png", ".jpg", ".jpeg", "" };
        for (int x = 0; x < 4; x++) {
            snprintf(tex, sizeof tex, "%s/posed.texture%d%s", dir, k, exts[x]);
            remove(tex);
        }
    }
    rmdir(dir);
    if (!back) {
        gpu_test_print_error("reload", &err);
        goto done;
    }
    CHECK(back->has_poses);
    CHECK_EQ_INT(back->n, r.n);
    CHECK_EQ_INT(back->npolytopes, w->npolytopes + r.njoints);
    if (orig) printf("%s: reference on the cut level's poses against the GPU on the original, uncut level\n", argv[1]);

    fs_gpu *g = NULL;
    fs_gpu_desc desc = FS_GPU_DESC_DEFAULT;
    if (fs_gpu_create(&desc, &g, &err) != FS_OK) {
        gpu_test_print_error("fs_gpu_create", &err);
        CHECK(0);
        goto done;
    }
    /* the GPU renders the designed level: the original when boxes were cut, else the loaded one
     * (its joints included when --allow-joints made any) */
    const fs_world *gw = orig ? orig : back;
    int pmap[FS_MAX_POLYTOPES];
    for (int i = 0; i < back->npolytopes; i++) {
        /* a piece "NAME_k" / "NAME_cutk" (concat_split.c) is polytope NAME of the original */
        const char *nm = back->polytopes[i].name;
        int q = fs_world_find_polytope(gw, nm);
        char base[64];
        snprintf(base, sizeof base, "%s", nm);
        for (int strip = 0; q < 0 && strip < 8; strip++) { /* pieces of pieces: cell_1_2_3 */
            char *us = strrchr(base, '_');
            if (!us) break;
            *us = 0;
            q = fs_world_find_polytope(gw, base);
        }
        pmap[i] = q;
    }
    /* an object's surface id is its index within its polytope: per object of the cut level, its
     * index within its piece (high half) and that of the same object (same kind and geometry; for a
     * box cut with the room, the one box of the same material that holds it) within the original
     * polytope (low half) */
    int *omap = calloc((size_t)back->nobjects + 1, sizeof(int)), *opoly = calloc((size_t)back->nobjects + 1, sizeof(int));
    CHECK(omap && opoly);
    if (omap && opoly && orig) {
        CHECK(back->nobjects >= gw->nobjects);
        for (int i = 0; i < back->nobjects; i++) {
            const fs_object *ob = &back->objects[i];
            int lc = 0, lo = -1;
            for (int k = 0; k < i; k++) lc += back->objects[k].polytope == ob->polytope;
            for (int k = 0, cnt = 0; k < gw->nobjects && lo < 0; k++) {
                const fs_object *og = &gw->objects[k];
                if (og->polytope != pmap[ob->polytope]) continue;
                if (og->kind == ob->kind && !memcmp(og->bmin, ob->bmin, sizeof og->bmin) && !memcmp(og->bmax, ob->bmax, sizeof og->bmax) &&
                    !memcmp(og->center, ob->center, sizeof og->center) && og->radius == ob->radius) lo = cnt;
                bool holds = og->kind == FS_OBJ_BOX && ob->kind == FS_OBJ_BOX && og->material == ob->material;
                for (int a = 0; a < 3 && holds; a++) holds = og->bmin[a] <= ob->bmin[a] + 1e-9 && ob->bmax[a] <= og->bmax[a] + 1e-9;
                if (lo < 0 && holds) lo = cnt;
                cnt++;
            }
            CHECK(lo >= 0);
            opoly[i] = ob->polytope;
            omap[i] = lc << 16 | (lo < 0 ? 0x7FF : lo);
        }
    }
    fs_gpu_scene *sc = NULL;
    CHECK(fs_gpu_scene_create(g, gw, &sc, &err) == FS_OK);
    fs_frame *fg = fs_frame_create(W, H), *fr = fs_frame_create(W, H);
    static const double yaws[] = { 0.0, 50.0, -65.0 };
    for (int v = 0; v < 3 && sc; v++) {
        fs_camera cam = gpu_test_turn(&back->camera, back->m, yaws[v]);
        if (fs_ref_render_lit(back, &cam, fr, NULL, NULL, &err) != FS_OK) {
            gpu_test_print_error("ref", &err);
            CHECK(0);
            break;
        }
        fs_camera gcam = cam;
        gcam.polytope = gw->camera.polytope;
        fs_gpu_render_desc rd = { .camera = &gcam, .light = FS_GPU_LIGHT_MODE_EXACT }; /* as the reference: every path */
        if (fs_gpu_render(sc, &rd, fg, NULL, &err) != FS_OK) {
            gpu_test_print_error("gpu", &err);
            CHECK(0);
            break;
        }
        if (orig) /* the reference's ids name pieces: name the polytopes they were cut from */
            for (long i = 0; i < (long)W * H; i++) {
                uint32_t b = fr->id[i];
                int q = FS_ID_POLY(b);
                if (b == FS_ID_BACKGROUND || q < 0 || q >= back->npolytopes) continue;
                uint32_t sf = FS_ID_SURFACE(b);
                if (sf >= FS_ID_FACET_BASE && pmap[q] >= 0) {
                    /* a piece of an oblique cut numbers its facets anew: the facet of the original
                     * polytope in the same plane (the piece keeps its coordinates) */
                    const fs_facet *F = &back->polytopes[q].facets[sf - FS_ID_FACET_BASE];
                    const fs_polytope *O = &gw->polytopes[pmap[q]];
                    for (int f = 0; f < O->nfacets; f++)
                        if (fabs(O->facets[f].normal[0] - F->normal[0]) + fabs(O->facets[f].normal[1] - F->normal[1]) +
                                    fabs(O->facets[f].normal[2] - F->normal[2]) <
                                1e-9 &&
                            fabs(O->facets[f].offset - F->offset) < 1e-9 * (1 + fabs(F->offset))) {
                            sf = FS_ID_FACET_BASE + (uint32_t)f;
                            break;
                        }
                }
                if (sf < FS_ID_FACET_BASE && omap)
                    for (int k = 0; k < back->nobjects; k++)
                        if (opoly[k] == q && (omap[k] >> 16) == (int)sf) {
                            sf = (uint32_t)(omap[k] & 0xFFFF);
                            break;
                        }
                fr->id[i] = FS_ID_MAKE((uint32_t)(pmap[q] < 0 ? 0xFFFE : pmap[q]), sf, FS_ID_LIGHTMASK(b), FS_ID_PARITY(b));
            }
        if (orig) /* the light mask numbers the light paths, which the cuts' extra doors renumber:
                     * compared are polytope, surface and parity, and the colour */
            for (long i = 0; i < (long)W * H; i++) {
                fr->id[i] &= ~(0xFu << 12);
                fg->id[i] &= ~(0xFu << 12);
            }
        gpu_cmp c = gpu_test_compare(fg, fr, COLOR_TOL);
        double frac = (double)c.same_id / (double)c.pixels;
        {
            /* what the view shows (a check on a view of one wall would prove little): the designed
             * polytopes and the (polytope, surface) pairs the GPU frame sees */
            int npoly = 0, nsurf = 0;
            static uint32_t seen[W * H];
            int nseen = 0;
            for (long i = 0; i < (long)W * H; i++) {
                uint32_t key = fg->id[i] == FS_ID_BACKGROUND ? 0xFFFFFFFFu : (uint32_t)FS_ID_POLY(fg->id[i]) << 16 | FS_ID_SURFACE(fg->id[i]);
                bool dup = false;
                for (int k = 0; k < nseen && !dup; k++) dup = seen[k] == key;
                if (dup) continue;
                seen[nseen++] = key;
                nsurf += key != 0xFFFFFFFFu;
                bool pdup = false;
                for (int k = 0; k + 1 < nseen && !pdup; k++) pdup = seen[k] != 0xFFFFFFFFu && seen[k] >> 16 == key >> 16;
                npoly += !pdup && key != 0xFFFFFFFFu;
            }
            printf("%s view %+4.0f deg: the GPU frame shows %d polytope(s), %d surface(s)\n", argv[1], yaws[v], npoly, nsurf);
        }
        printf("%s view %+4.0f deg: same id %.3f%% (%ld/%ld), colour on same id: max %d/255, mean %.3f/255, "
               "%ld over %d/255\n",
               argv[1], yaws[v], 100.0 * frac, c.same_id, c.pixels, c.max_diff, c.mean_diff,
               c.color_bad, COLOR_TOL);
        /* what the disagreeing pixels disagree on (polytope, surface, light mask, checker parity) */
        int kinds[4] = { 0 };
        for (long i = 0; i < (long)W * H; i++) {
            uint32_t a = fg->id[i], b = fr->id[i];
            if (a == b) continue;
            if (FS_ID_POLY(a) != FS_ID_POLY(b)) kinds[0]++;
            else if (FS_ID_SURFACE(a) != FS_ID_SURFACE(b)) kinds[1]++;
            else if (FS_ID_LIGHTMASK(a) != FS_ID_LIGHTMASK(b)) kinds[2]++;
            else kinds[3]++;
            if (getenv("FS_TEST_VERBOSE"))
                printf("  pixel (%ld, %ld): gpu poly %d surface %u mask %x parity %u, ref poly %d surface %u mask %x parity %u\n",
                       i % W, i / W, FS_ID_POLY(a), FS_ID_SURFACE(a), FS_ID_LIGHTMASK(a), FS_ID_PARITY(a),
                       FS_ID_POLY(b), FS_ID_SURFACE(b), FS_ID_LIGHTMASK(b), FS_ID_PARITY(b));
        }
        if (getenv("FS_TEST_VERBOSE"))
            for (long i = 0; i < (long)W * H; i++) {
                if (fg->id[i] != fr->id[i]) continue;
                int dmax = 0;
                for (int k = 0; k < 3; k++)
                    dmax = fmax(dmax, abs((int)fs_linear_to_srgb8(fg->rgb[3 * i + k]) - (int)fs_linear_to_srgb8(fr->rgb[3 * i + k])));
                if (dmax > COLOR_TOL)
                    printf("  pixel (%ld, %ld): same id (poly %d surface %u), colour differs by %d/255 (gpu %.3f %.3f %.3f, ref %.3f %.3f %.3f)\n", i % W, i / W, FS_ID_POLY(fg->id[i]),
                           FS_ID_SURFACE(fg->id[i]), dmax, fg->rgb[3 * i], fg->rgb[3 * i + 1], fg->rgb[3 * i + 2], fr->rgb[3 * i], fr->rgb[3 * i + 1], fr->rgb[3 * i + 2]);
            }
        if (c.same_id < c.pixels)
            printf("  differing ids: %d polytope, %d surface, %d light mask, %d checker parity\n", kinds[0], kinds[1], kinds[2], kinds[3]);
        CHECK(frac >= MIN_SAME_ID);
        if (orig && oblique) {
            /* an obliquely cut level against the original: the criterion, at least 99.9% of
             * the pixels with the same id and colour within 2/255 (docs/concat.md: one pixel of
             * two_shadows' second view is lit on the GPU and not in the reference, and the CPU's
             * intrinsic light test on the ORIGINAL level says unlit there too: a grazing shadow
             * ray on which the GPU and the CPU differ, not the cut) */
            double good = (double)(c.same_id - c.color_bad) / (double)c.pixels;
            printf("  same id and colour within %d/255: %.3f%%\n", COLOR_TOL, 100.0 * good);
            CHECK(good >= MIN_SAME_ID);
        } else
            CHECK_EQ_INT(c.color_bad, 0);
    }
    fs_frame_destroy(fg);
    fs_frame_destroy(fr);
    free(omap);
    free(opoly);
    fs_gpu_scene_destroy(sc);
    fs_gpu_destroy(g);
    CHECK_EQ_INT(fs_gpu_validation_message_count(), 0);
done:
    fs_concat_result_free(&r);
    fs_concat_problem_destroy(p);
    fs_world_destroy(back);
    fs_world_destroy(posed);
    fs_world_destroy(w);
    fs_world_destroy(orig);
    return TEST_RESULT();
}

/* render_level.c - render a level to a PNG with the installed foldspace library.
 *   render_level LEVEL.json OUT.png [WIDTH HEIGHT] [--cpu]
 * The GPU tracer (Vulkan compute; lavapipe when there is no GPU) by default; --cpu uses the CPU
 * reference tracer instead (slower, the same picture to within a grey level). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <foldspace/foldspace.h>

static int fail(const char *what, const fs_error *err)
{
    char line[1600];
    fs_error_format(err, line, sizeof line);
    fprintf(stderr, "render_level: %s: %s\n", what, line);
    return 1;
}

int main(int argc, char **argv)
{
    bool cpu = argc > 1 && strcmp(argv[argc - 1], "--cpu") == 0;
    if (cpu) argc--;
    if (argc != 3 && argc != 5) {
        fprintf(stderr, "usage: render_level LEVEL.json OUT.png [WIDTH HEIGHT] [--cpu]\n");
        return 2;
    }
    int width = argc == 5 ? atoi(argv[3]) : 320, height = argc == 5 ? atoi(argv[4]) : 180;
    if (width <= 0 || height <= 0 || width > 8192 || height > 8192) {
        fprintf(stderr, "render_level: bad size %s x %s\n", argv[3], argv[4]);
        return 2;
    }
    fs_error err;
    fs_world *w = NULL;
    if (fs_level_load(argv[1], &w, &err) != FS_OK) return fail("load", &err);
    fs_frame *frame = fs_frame_create(width, height);
    int rc = 1;
    if (!frame) {
        fprintf(stderr, "render_level: out of memory\n");
        goto out;
    }
    if (cpu) {
        if (fs_ref_render_lit(w, NULL, frame, NULL, NULL, &err) != FS_OK) {
            rc = fail("cpu render", &err);
            goto out;
        }
    } else {
        fs_gpu *gpu = NULL;
        fs_gpu_scene *scene = NULL;
        fs_gpu_desc desc = FS_GPU_DESC_DEFAULT;
        fs_gpu_render_desc rd = { .mode = FS_GPU_PHONG };
        fs_status st = fs_gpu_create(&desc, &gpu, &err);
        if (st == FS_OK) st = fs_gpu_scene_create(gpu, w, &scene, &err);
        if (st == FS_OK) st = fs_gpu_render(scene, &rd, frame, NULL, &err);
        if (st == FS_OK) printf("rendered on %s\n", fs_gpu_device(gpu)->name);
        fs_gpu_scene_destroy(scene);
        fs_gpu_destroy(gpu);
        if (st != FS_OK) {
            rc = fail("gpu render", &err);
            goto out;
        }
    }
    if (fs_frame_write_png(frame, argv[2], &err) != FS_OK) {
        rc = fail("write", &err);
        goto out;
    }
    printf("%s: %d x %d -> %s\n", argv[1], width, height, argv[2]);
    rc = 0;
out:
    fs_frame_destroy(frame);
    fs_world_destroy(w);
    return rc;
}

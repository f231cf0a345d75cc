/* test_harden.c - the hostile inputs of issue 14, each run in a forked child: the child must return
 * the expected error (no crash, no hang: a signal or a wrong status fails the case) and its peak RSS,
 * from wait4's rusage, must stay under the stated bound (100 MB for every input here, all under 1 MB).
 * Under ASan the bound is not asserted (its shadow memory and its quarantine of freed blocks, 256 MB
 * by default, are not the program's): the table is printed, the statuses are checked. Prints the table that docs/hardening.md shows. */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <dirent.h>
#include <stdint.h>
#include <sys/wait.h>
#include <unistd.h>

#include "fs_asset.h"
#include "fs_exr.h"
#include "fs_io.h"
#include "fs_level.h"
#include "fs_light.h"
#include "fs_nav.h"
#include "fs_smooth.h"
#define FS_CONCAT_HAS_WORLD 1
#include "fs_concat.h"
#if HARDEN_HAS_GPU
#include "fs_gpu_local.h" /* fs_gpu_host_scene_build: the CPU side of a render (BVH, light paths) */
#endif
#include "fs_test.h"
#include "harden_exr_make.h"

#if defined(__SANITIZE_ADDRESS__)
#define HARDEN_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define HARDEN_ASAN 1
#endif
#endif
#ifndef HARDEN_ASAN
#define HARDEN_ASAN 0
#endif

#define RSS_BOUND_MB 100.0

static char g_dir[1024]; /* scratch folder inside the build dir (a content root of its own) */

static const char *tmp_path(const char *name)
{
    static char buf[8][1200];
    static int k;
    k = (k + 1) % 8;
    snprintf(buf[k], sizeof buf[k], "%s/%s", g_dir, name);
    return buf[k];
}

static void write_file(const char *path, const char *text, size_t len)
{
    FILE *f = fopen(path, "wb");
    if (!f) {
        perror(path);
        exit(3);
    }
    fwrite(text, 1, len, f);
    fclose(f);
}

/* ---------------------------------------------------------------- the cases (run in the child) */

static int expect(fs_status got, fs_status want, const fs_error *err, const char *must, const char *must_not)
{
    if (got != want) {
        fprintf(stderr, "    status %s, expected %s: %s\n", fs_status_name(got), fs_status_name(want), err->msg);
        return 1;
    }
    if (must && !strstr(err->msg, must)) {
        fprintf(stderr, "    message lacks \"%s\": %s\n", must, err->msg);
        return 1;
    }
    if (must_not && strstr(err->msg, must_not)) {
        fprintf(stderr, "    message echoes \"%s\": %s\n", must_not, err->msg);
        return 1;
    }
    return 0;
}

static int case_noop(void) { return 0; }

static int script_case(const char *text, fs_status want, const char *must)
{
    const char *p = tmp_path("script.txt");
    write_file(p, text, strlen(text));
    fs_nav_script s;
    fs_error err = { 0 };
    fs_status st = fs_nav_script_load(p, &s, &err);
    if (!st) fs_nav_script_free(&s);
    return expect(st, want, &err, must, NULL);
}
static int case_script_repeat_overflow(void)
{
    return script_case("foldspace-input/1 60\n0 0 0 0 0 0\n1 0 0 0 0 0 x2147483647\n", FS_ERR_LIMIT, "FS_NAV_SCRIPT_MAX_TICKS");
}
static int case_script_repeat_bomb(void)
{
    return script_case("foldspace-input/1 60\n0 0 0 0 0 0 x99999999\n", FS_ERR_LIMIT, "FS_NAV_SCRIPT_MAX_TICKS");
}
static int case_script_repeat_sum(void) /* each repeat under the bound, the sum over it */
{
    return script_case("foldspace-input/1 60\n0 0 0 0 0 0 x1000000\n0 0 0 0 0 0 x1000000\n", FS_ERR_LIMIT, "so far");
}
static int case_script_repeat_ok(void)
{
    fs_status st = script_case("foldspace-input/1 60\n0 0 0 0 0 0 x1000\n1 0 0 0 0 1 x24\n", FS_OK, NULL);
    return st;
}
/* Found by fuzz_script: a run of yaw -0 followed by a run of yaw 0 saved as one run of -0. */
static int case_script_signed_zero(void)
{
    const char *p = tmp_path("sz.txt"), *q = tmp_path("sz_saved.txt");
    const char *text = "foldspace-input/1 60\n0 0 0 -0 0 0 x150\n0 0 0 0 0 0 x30\n";
    write_file(p, text, strlen(text));
    fs_nav_script s, s2;
    fs_error err = { 0 };
    if (fs_nav_script_load(p, &s, &err) || fs_nav_script_save(q, &s, &err) || fs_nav_script_load(q, &s2, &err)) {
        fprintf(stderr, "    %s\n", err.msg);
        return 1;
    }
    int bad = s.count != s2.count || memcmp(s.ticks, s2.ticks, sizeof *s.ticks * (size_t)s.count) != 0;
    fs_nav_script_free(&s);
    fs_nav_script_free(&s2);
    return bad;
}
static int case_script_devzero(void)
{
    fs_nav_script s;
    fs_error err = { 0 };
    return expect(fs_nav_script_load("/dev/zero", &s, &err), FS_ERR_IO, &err, "character device", NULL);
}

static int exr_case(const char *chans, bool half, bool tiled, bool zip)
{
    const char *p = tmp_path("t.exr");
    int w = 11, h = 7; /* not a multiple of the 4 x 4 tiles: edge tiles are partial */
    if (harden_exr_make(p, w, h, chans, half, tiled, zip)) {
        fprintf(stderr, "    cannot write the test EXR\n");
        return 1;
    }
    int rw, rh;
    float *rgb;
    fs_error err = { 0 };
    fs_status st = fs_exr_read_rgb(p, &rw, &rh, &rgb, &err);
    if (st) {
        fprintf(stderr, "    read: %s\n", err.msg);
        return 1;
    }
    int bad = rw != w || rh != h;
    bool has_rgb = strchr(chans, 'R') && strchr(chans, 'G') && strchr(chans, 'B');
    for (int y = 0; y < h && !bad; y++)
        for (int x = 0; x < w && !bad; x++)
            for (int k = 0; k < 3; k++) {
                float want = has_rgb ? harden_exr_expect("RGB"[k], x, y) : harden_exr_expect('Y', x, y);
                if (rgb[((size_t)y * w + x) * 3 + k] != want) {
                    fprintf(stderr, "    pixel (%d, %d) channel %d: %g, expected %g\n", x, y, k,
                            rgb[((size_t)y * w + x) * 3 + k], want);
                    bad = 1;
                }
            }
    free(rgb);
    return bad;
}
static int case_exr_half_rgba(void) { return exr_case("RGBA", true, false, false); }
static int case_exr_half_rgbz(void) { return exr_case("RGBZ", true, false, true); }
static int case_exr_half_rgba_tiled(void) { return exr_case("RGBA", true, true, false); }
static int case_exr_half_rgba_tiled_zip(void) { return exr_case("RGBA", true, true, true); }
static int case_exr_float_rgba(void) { return exr_case("RGBA", false, false, true); }
static int case_exr_half_yaz(void) { return exr_case("YAZ", true, false, true); }

/* A valid 8 x 8 file whose header then claims a 16384 x 16384 data window: a bomb in a few hundred
 * bytes. The window attribute is patched in place. */
static int case_exr_huge_window(void)
{
    const char *p = tmp_path("huge.exr");
    if (harden_exr_make(p, 8, 8, "RGB", true, false, true)) return 1;
    FILE *f = fopen(p, "r+b");
    char head[4096];
    size_t n = fread(head, 1, sizeof head, f);
    const char key[] = "dataWindow\0box2i";
    char *at = memmem(head, n, key, sizeof key);
    if (!at) {
        fclose(f);
        fprintf(stderr, "    no dataWindow attribute\n");
        return 1;
    }
    long off = (long)(at - head) + (long)sizeof key + 4 + 8; /* name, type, size; then min.x, min.y */
    int32_t mx[2] = { 16383, 16383 };
    fseek(f, off, SEEK_SET);
    fwrite(mx, sizeof mx, 1, f);
    fclose(f);
    int rw, rh;
    float *rgb;
    fs_error err = { 0 };
    return expect(fs_exr_read_rgb(p, &rw, &rh, &rgb, &err), FS_ERR_LIMIT, &err, "FS_EXR_MAX_READ_PIXELS", NULL);
}
static int case_exr_devzero(void)
{
    int rw, rh;
    float *rgb;
    fs_error err = { 0 };
    return expect(fs_exr_read_rgb("/dev/zero", &rw, &rh, &rgb, &err), FS_ERR_IO, &err, "regular file", NULL);
}

static int gltf_case(const char *text, size_t len, fs_status want, const char *must, const char *must_not)
{
    const char *p = tmp_path("t.gltf");
    write_file(p, text, len);
    fs_mesh_data md;
    fs_error err = { 0 };
    fs_status st = fs_asset_load_gltf(p, &md, &err);
    fs_mesh_data_free(&md);
    return expect(st, want, &err, must, must_not);
}
static int case_gltf_deep_extras(void) /* 20,000 nested arrays in "extras": ~40 KB */
{
    const int depth = 20000;
    size_t cap = (size_t)depth * 2 + 256, n = 0;
    char *t = malloc(cap);
    n += (size_t)sprintf(t, "{\"asset\":{\"version\":\"2.0\"},\"extras\":");
    for (int i = 0; i < depth; i++) t[n++] = '[';
    for (int i = 0; i < depth; i++) t[n++] = ']';
    t[n++] = '}';
    int r = gltf_case(t, n, FS_ERR_LIMIT, "FS_ASSET_MAX_JSON_DEPTH", NULL);
    free(t);
    return r;
}
static const char k_gltf_counts[] = /* 3e7 vertices declared, no bufferView: 1.6 GB before the fix */
    "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
    "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
    "\"accessors\":[{\"componentType\":5126,\"count\":30000000,\"type\":\"VEC3\",\"max\":[0,0,0],\"min\":[0,0,0]}]}";
static int case_gltf_declared_counts(void)
{
    return gltf_case(k_gltf_counts, strlen(k_gltf_counts), FS_ERR_LIMIT, "FS_ASSET_MAX_ZERO_ELEMENTS", NULL);
}
static int gltf_uri_case(const char *uri, const char *must)
{
    char t[1024];
    int n = snprintf(t, sizeof t,
                     "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"uri\":\"%s\",\"byteLength\":12}],"
                     "\"bufferViews\":[{\"buffer\":0,\"byteLength\":12}],\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
                     "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
                     "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":1,\"type\":\"VEC3\"}]}",
                     uri);
    return gltf_case(t, (size_t)n, FS_ERR_VALUE, must, "root:");
}
static int case_gltf_uri_absolute(void) { return gltf_uri_case("/etc/passwd", "absolute"); }
static int case_gltf_uri_dotdot(void)
{
    char u[64];
    snprintf(u, sizeof u, "../%s", "outside.bin");
    return gltf_uri_case(u, "outside the content root");
}
static int case_gltf_uri_cwd(void) /* a file only the current directory has: never found */
{
    if (chdir(g_dir) != 0) return 1;
    if (mkdir("cwd_only", 0755) != 0 && errno != EEXIST) return 1;
    write_file("cwd_only/only_here.bin", "012345678901", 12);
    char sub[1200];
    snprintf(sub, sizeof sub, "%s/sub", g_dir);
    if (mkdir(sub, 0755) != 0 && errno != EEXIST) return 1;
    char t[1024];
    int n = snprintf(t, sizeof t,
                     "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"uri\":\"cwd_only/only_here.bin\",\"byteLength\":12}]}");
    char p[1300];
    snprintf(p, sizeof p, "%s/t.gltf", sub);
    write_file(p, t, (size_t)n);
    fs_mesh_data md;
    fs_error err = { 0 };
    fs_status st = fs_asset_load_gltf(p, &md, &err);
    fs_mesh_data_free(&md);
    if (st == FS_OK) {
        fprintf(stderr, "    loaded a buffer from the current directory\n");
        return 1;
    }
    return 0;
}

/* A level with one box room and a mesh object whose file is `file`. */
static int level_mesh_case(const char *file, fs_status want, const char *must)
{
    char t[4096];
    int n = snprintf(t, sizeof t,
                     "{\"format\":\"foldspace-level/1\",\"manifold_dim\":3,\"materials\":{\"m\":{\"diffuse\":[0.5,0.5,0.5]}},"
                     "\"polytopes\":[{\"name\":\"r\",\"box\":[4,4,3],\"material\":\"m\","
                     "\"objects\":[{\"type\":\"mesh\",\"material\":\"m\",\"file\":\"%s\"}]}],\"doors\":[],"
                     "\"camera\":{\"polytope\":\"r\",\"position\":[1,1,1.5],\"view\":[1,0,0],\"up\":[0,0,1],\"fov\":60}}",
                     file);
    const char *p = tmp_path("lvl/level.json");
    write_file(p, t, (size_t)n);
    fs_world *w = NULL;
    fs_error err = { 0 };
    fs_status st = fs_level_load(p, &w, &err);
    fs_world_destroy(w);
    return expect(st, want, &err, must, "root:x:");
}
static int case_level_mesh_absolute(void) { return level_mesh_case("/etc/passwd", FS_ERR_VALUE, "absolute"); }
static int case_level_mesh_climb(void)
{
    return level_mesh_case("../../../../../../../../../../etc/passwd", FS_ERR_VALUE, "outside the content root");
}
static int case_level_mesh_symlink_out(void) /* inside by name, outside by a link */
{
    const char *l = tmp_path("lvl/zero.glb");
    unlink(l);
    if (symlink("/dev/zero", l) != 0) return 1;
    return level_mesh_case("zero.glb", FS_ERR_VALUE, "outside the content root");
}
static int case_level_mesh_fifo(void)
{
    const char *fp = tmp_path("lvl/fifo.glb");
    unlink(fp);
    if (mkfifo(fp, 0644) != 0) return 1;
    return level_mesh_case("fifo.glb", FS_ERR_IO, "FIFO");
}
static int case_level_mesh_not_gltf(void) /* a file inside the root that is not glTF: no bytes echoed */
{
    write_file(tmp_path("lvl/secret.glb"), "root:x:0:0:root:/root:/bin/bash\n", 33);
    return level_mesh_case("secret.glb", FS_ERR_SYNTAX, "not glTF");
}
static int case_level_mesh_huge(void) /* a sparse 3 GiB file: refused by its size, before reading */
{
    const char *p = tmp_path("lvl/huge.glb");
    int fd = open(p, O_CREAT | O_TRUNC | O_WRONLY, 0644);
    if (fd < 0 || ftruncate(fd, 3LL << 30) != 0) {
        if (fd >= 0) close(fd);
        return 1;
    }
    close(fd);
    int r = level_mesh_case("huge.glb", FS_ERR_LIMIT, "over the limit");
    unlink(p);
    return r;
}
static int case_level_devzero(void)
{
    fs_world *w = NULL;
    fs_error err = { 0 };
    return expect(fs_level_load("/dev/zero", &w, &err), FS_ERR_IO, &err, "character device", NULL);
}
static int case_level_many_polytopes(void) /* 10^5 polytopes in under 1 MB: counted before parsing */
{
    size_t cap = 1200000, n = 0;
    char *t = malloc(cap);
    n += (size_t)sprintf(t, "{\"format\":\"foldspace-level/1\",\"manifold_dim\":3,\"polytopes\":[");
    for (int i = 0; i < 100000; i++) n += (size_t)sprintf(t + n, "%s{}", i ? "," : "");
    n += (size_t)sprintf(t + n, "]}");
    const char *p = tmp_path("many.json");
    write_file(p, t, n);
    free(t);
    fs_world *w = NULL;
    fs_error err = { 0 };
    return expect(fs_level_load(p, &w, &err), FS_ERR_LIMIT, &err, "FS_MAX_POLYTOPES", NULL);
}

/* 1 MB of glTF that instances one triangle from 90,000 nodes: tinygltf's nodes and the expanded mesh. */
static int case_gltf_many_nodes(void)
{
    size_t cap = 1100000, n = 0;
    char *t = malloc(cap);
    /* 3 vertices (36 bytes) + 3 uint32 indices (12 bytes), base64 */
    n += (size_t)sprintf(t, "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":48,\"uri\":"
                            "\"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAAAAAEAAAACAAAA\"}],"
                            "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":12}],"
                            "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
                            "{\"bufferView\":1,\"componentType\":5125,\"count\":3,\"type\":\"SCALAR\"}],"
                            "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1}]}],\"nodes\":[");
    int nodes = 0;
    while (n < 1000000 - 64) {
        n += (size_t)sprintf(t + n, "%s{\"mesh\":0}", nodes ? "," : "");
        nodes++;
    }
    n += (size_t)sprintf(t + n, "],\"scenes\":[{\"nodes\":[");
    for (int i = 0; i < nodes && n < cap - 32; i++) n += (size_t)sprintf(t + n, "%s%d", i ? "," : "", i);
    n += (size_t)sprintf(t + n, "]}]}");
    int r = 0;
    if (n >= (1u << 20) + (1u << 19)) {
        fprintf(stderr, "    input too large: %zu\n", n);
        r = 1;
    }
    /* the scene list (cut at ~1.1 MB) names the first 18519 nodes: no crash, bounded memory */
    const char *p = tmp_path("nodes.gltf");
    write_file(p, t, n);
    free(t);
    fs_mesh_data md;
    fs_error err = { 0 };
    fs_status st = fs_asset_load_gltf(p, &md, &err);
    if (st == FS_OK) fprintf(stderr, "    %d nodes: %d vertices, %d triangles\n", nodes, md.nverts, md.ntris);
    else fprintf(stderr, "    %d nodes: %s\n", nodes, err.msg);
    fs_mesh_data_free(&md);
    return r || !(st == FS_OK || st == FS_ERR_LIMIT);
}

/* A level file of 1 MB that is one big JSON tree (300,000 empty arrays): jansson's tree, bounded. */
static int case_level_json_tree(void)
{
    size_t cap = 1100000, n = 0;
    char *t = malloc(cap);
    n += (size_t)sprintf(t, "{\"format\":\"foldspace-level/1\",\"manifold_dim\":3,\"polytopes\":[{\"name\":\"a\",\"box\":[1,1,1],\"objects\":[");
    for (int i = 0; n < 1000000 - 16; i++) n += (size_t)sprintf(t + n, "%s[]", i ? "," : "");
    n += (size_t)sprintf(t + n, "]}]}");
    const char *p = tmp_path("tree.json");
    write_file(p, t, n);
    free(t);
    fs_world *w = NULL;
    fs_error err = { 0 };
    fs_status st = fs_level_load(p, &w, &err);
    fs_world_destroy(w);
    return st == FS_OK; /* any error, no crash */
}

/* Closed, non-degenerate worlds: one general polytope (a unit-ish cube by facets) with variations. */
static int world_case(const char *verts, const char *facets, const char *extra, const char *must)
{
    char t[4096];
    snprintf(t, sizeof t,
             "{\"format\":\"foldspace-level/1\",\"manifold_dim\":3,\"materials\":{\"m\":{\"diffuse\":[0.5,0.5,0.5]}},"
             "\"polytopes\":[{\"name\":\"r\",\"vertices\":%s,\"facets\":%s,\"material\":\"m\"%s}],\"doors\":[],"
             "\"camera\":{\"polytope\":\"r\",\"position\":[1,1,1.5],\"view\":[1,0,0],\"up\":[0,0,1],\"fov\":60}}",
             verts, facets, extra);
    fs_world *w = NULL;
    fs_error err = { 0 };
    fs_status st = fs_level_load_string(t, "world_case.json", &w, &err);
    fs_world_destroy(w);
    if (!must) return expect(st, FS_OK, &err, NULL, NULL);
    if (strncmp(must, "lights[", 7) == 0) { /* the JSON path names the light */
        if (st != FS_ERR_GEOMETRY || !strstr(err.path, must)) {
            fprintf(stderr, "    %s at %s: %s\n", fs_status_name(st), err.path, err.msg);
            return 1;
        }
        return 0;
    }
    return expect(st, FS_ERR_GEOMETRY, &err, must, NULL);
}
#define CUBE_V "[[0,0,0],[4,0,0],[4,4,0],[0,4,0],[0,0,3],[4,0,3],[4,4,3],[0,4,3]]"
#define CUBE_F6 "[[0,3,2,1],[4,5,6,7],[0,1,5,4],[1,2,6,5],[2,3,7,6],[3,0,4,7]]"
static int case_world_cube_ok(void)
{
    return world_case(CUBE_V, CUBE_F6, "", NULL);
}
static int case_world_zero_volume(void)
{
    return world_case("[[0,0,0],[4,0,0],[4,4,0],[0,4,0]]", "[[0,1,2],[0,2,3],[0,1,3],[1,2,3]]", "", "zero volume");
}
static int case_world_missing_facet(void) /* no floor */
{
    return world_case(CUBE_V, "[[4,5,6,7],[0,1,5,4],[1,2,6,5],[2,3,7,6],[3,0,4,7]]", "", "a facet is missing");
}
static int case_world_repeated_facet(void)
{
    return world_case(CUBE_V, "[[0,3,2,1],[4,5,6,7],[0,1,5,4],[1,2,6,5],[2,3,7,6],[3,0,4,7],[4,5,6,7]]", "", "listed twice");
}
static int case_world_light_in_box(void)
{
    return world_case(CUBE_V, CUBE_F6,
                      ",\"objects\":[{\"type\":\"box\",\"name\":\"crate\",\"min\":[1,1,0],\"max\":[2,2,1],\"material\":\"m\"}],"
                      "\"lights\":[{\"position\":[1.5,1.5,0.5]}]",
                      "inside box object \"crate\"");
}
static int case_world_light_in_sphere(void)
{
    return world_case(CUBE_V, CUBE_F6,
                      ",\"objects\":[{\"type\":\"sphere\",\"name\":\"ball\",\"center\":[2,2,1.5],\"radius\":0.5,\"material\":\"m\"}],"
                      "\"lights\":[{\"position\":[2.1,2,1.5]}]",
                      "inside sphere object \"ball\"");
}

/* ---------------------------------------------------------------- sky maps under the content root */

/* A one-room level whose polytope has a sky map `file`, written to lvl/<name>. */
static const char *sky_level(const char *name, const char *file)
{
    char t[4096];
    int n = snprintf(t, sizeof t,
                     "{\"format\":\"foldspace-level/1\",\"manifold_dim\":3,\"materials\":{\"m\":{\"diffuse\":[0.5,0.5,0.5]}},"
                     "\"polytopes\":[{\"name\":\"r\",\"box\":[4,4,3],\"material\":\"m\",\"sky\":{\"file\":\"%s\"}}],\"doors\":[],"
                     "\"camera\":{\"polytope\":\"r\",\"position\":[1,1,1.5],\"view\":[1,0,0],\"up\":[0,0,1],\"fov\":60}}",
                     file);
    char rel[96];
    snprintf(rel, sizeof rel, "lvl/%.80s", name);
    const char *p = tmp_path(rel);
    write_file(p, t, (size_t)n);
    return p;
}
static int sky_case(const char *file, fs_status want, const char *must)
{
    fs_world *w = NULL;
    fs_error err = { 0 };
    fs_status st = fs_level_load(sky_level("sky.json", file), &w, &err);
    fs_world_destroy(w);
    if (expect(st, want, &err, must, "root:x:")) return 1;
    if (strcmp(err.path, "$.polytopes[0].sky.file") != 0) {
        fprintf(stderr, "    JSON path %s\n", err.path);
        return 1;
    }
    return 0;
}
static int case_sky_absolute(void) /* was read from anywhere: the loader joined nothing to a '/' path */
{
    char abs[1200];
    snprintf(abs, sizeof abs, "%s/skies/blue.exr", g_dir); /* exists, inside the root, but absolute */
    return sky_case(abs, FS_ERR_VALUE, "is absolute");
}
static int case_sky_climb(void) { return sky_case("../../../../../../../../etc/passwd", FS_ERR_VALUE, "outside the content root"); }
static int case_sky_symlink_out(void)
{
    const char *l = tmp_path("lvl/zero.exr");
    unlink(l);
    if (symlink("/dev/zero", l) != 0) return 1;
    return sky_case("zero.exr", FS_ERR_VALUE, "outside the content root");
}
static int case_sky_cwd_only(void) /* a map only the current directory has: never found */
{
    char d[1200];
    snprintf(d, sizeof d, "%s/skies", g_dir);
    if (chdir(d) != 0) return 1; /* blue.exr is here, not in lvl/ */
    return sky_case("blue.exr", FS_ERR_IO, "blue.exr");
}
/* Load a level naming ../skies/blue.exr, save it two folders deeper: the saved level names the map
 * relative to its own folder and loads from there, whatever the current directory. */
static int case_sky_save_relative(void)
{
    fs_world *w = NULL, *back = NULL;
    fs_error err = { 0 };
    if (fs_level_load(sky_level("rel.json", "../skies/blue.exr"), &w, &err)) {
        fprintf(stderr, "    %s\n", err.msg);
        return 1;
    }
    mkdir(tmp_path("out"), 0755);
    mkdir(tmp_path("out/deep"), 0755);
    const char *dst = tmp_path("out/deep/saved.json");
    unlink(dst);
    int bad = 0;
    if (fs_level_save(w, dst, &err)) {
        fprintf(stderr, "    save: %s\n", err.msg);
        bad = 1;
    }
    char *text = NULL;
    size_t len = 0;
    if (!bad && fs_io_read_file(dst, 1 << 20, "the saved level", &text, &len, &err) == FS_OK) {
        if (!strstr(text, "\"file\": \"../../skies/blue.exr\"")) {
            fprintf(stderr, "    saved sky path: %.300s\n", strstr(text, "\"sky\""));
            bad = 1;
        }
        free(text);
    }
    if (!bad && chdir("/") != 0) bad = 1;
    if (!bad && fs_level_load(dst, &back, &err)) {
        fprintf(stderr, "    reload: %s\n", err.msg);
        bad = 1;
    }
    if (back && (back->nskies != 1 || back->skies[0].width != 8 || strcmp(back->skies[0].path, w->skies[0].path))) bad = 1;
    fs_world_destroy(back);
    fs_world_destroy(w);
    return bad;
}
/* Saving where the map is outside the output folder's content root: refused, nothing written. */
static int case_sky_save_outside(void)
{
    fs_world *w = NULL;
    fs_error err = { 0 };
    if (fs_level_load(sky_level("rel2.json", "../skies/blue.exr"), &w, &err)) {
        fprintf(stderr, "    %s\n", err.msg);
        return 1;
    }
    char dir[] = "/tmp/fs_harden_sky_XXXXXX", dst[64];
    if (!mkdtemp(dir)) {
        fs_world_destroy(w);
        return 1;
    }
    snprintf(dst, sizeof dst, "%s/saved.json", dir);
    fs_status st = fs_level_save(w, dst, &err);
    fs_world_destroy(w);
    struct stat sb;
    bool written = stat(dst, &sb) == 0;
    int entries = 0;
    DIR *d = opendir(dir);
    for (struct dirent *de; d && (de = readdir(d));) entries += de->d_name[0] != '.';
    if (d) closedir(d);
    unlink(dst);
    rmdir(dir);
    if (written || entries) {
        fprintf(stderr, "    a level (or a temporary) was written\n");
        return 1;
    }
    return expect(st, FS_ERR_VALUE, &err, "outside the content root", NULL);
}

/* ---------------------------------------------------------------- lights inside mesh objects */

#define MESH_CUBE_V(x0, y0, z0, x1, y1, z1)                                                                    \
    "[" #x0 "," #y0 "," #z0 "],[" #x1 "," #y0 "," #z0 "],[" #x1 "," #y1 "," #z0 "],[" #x0 "," #y1 "," #z0 "]," \
    "[" #x0 "," #y0 "," #z1 "],[" #x1 "," #y0 "," #z1 "],[" #x1 "," #y1 "," #z1 "],[" #x0 "," #y1 "," #z1 "]"
/* the 12 triangles of a cube whose corners start at index b (written out for b = 0 and 8) */
#define MESH_CUBE_T0 "[0,2,1],[0,3,2],[4,5,6],[4,6,7],[0,1,5],[0,5,4],[1,2,6],[1,6,5],[2,3,7],[2,7,6],[3,0,4],[3,4,7]"
#define MESH_CUBE_T8 "[8,10,9],[8,11,10],[12,13,14],[12,14,15],[8,9,13],[8,13,12],[9,10,14],[9,14,13],[10,11,15],[10,15,14],[11,8,12],[11,12,15]"
static int mesh_light_case(const char *verts, const char *tris, const char *light, const char *must)
{
    char extra[4096];
    snprintf(extra, sizeof extra,
             ",\"objects\":[{\"type\":\"mesh\",\"name\":\"hull\",\"material\":\"m\",\"vertices\":[%s],\"triangles\":[%s]}],"
             "\"lights\":[{\"position\":[2.5,0.5,0.5]},{\"position\":%s}]",
             verts, tris, light);
    return world_case(CUBE_V, CUBE_F6, extra, must);
}
/* a closed mesh of two disjoint cubes, [1,1.6]^3 and [2.4,3]^3: its bounds hold the gap between them */
#define TWO_CUBES_V MESH_CUBE_V(1, 1, 1, 1.6, 1.6, 1.6) "," MESH_CUBE_V(2.4, 2.4, 2.4, 3, 3, 3)
#define TWO_CUBES_T MESH_CUBE_T0 "," MESH_CUBE_T8
static int case_light_in_closed_mesh(void)
{
    return mesh_light_case(TWO_CUBES_V, TWO_CUBES_T, "[2.7,2.6,2.55]", "lights[1]") ||
           mesh_light_case(TWO_CUBES_V, TWO_CUBES_T, "[1.3,1.2,1.5]", "inside closed mesh object \"hull\"");
}
static int case_light_between_mesh_parts(void) /* inside the bounds, outside the solid: accepted */
{
    return mesh_light_case(TWO_CUBES_V, TWO_CUBES_T, "[2,2,2]", NULL) || mesh_light_case(TWO_CUBES_V, TWO_CUBES_T, "[1.3,2.7,1.3]", NULL);
}
static int case_light_on_closed_mesh(void) /* on a face: not strictly inside */
{
    return mesh_light_case(TWO_CUBES_V, TWO_CUBES_T, "[1.3,1.2,1.6]", NULL);
}
static int case_light_in_open_mesh(void) /* the second cube without its top: open, no inside, allowed */
{
    return mesh_light_case(TWO_CUBES_V, MESH_CUBE_T0 ",[8,10,9],[8,11,10],[8,9,13],[8,13,12],[9,10,14],[9,14,13],"
                                                     "[10,11,15],[10,15,14],[11,8,12],[11,12,15]",
                           "[2.7,2.6,2.55]", NULL);
}

/* The beam search with a budget of 10^5 crossings and an unbounded distance on the 3-torus: it
 * recursed once per crossing (SIGSEGV); now it ends at the byte budget with FS_ERR_LIMIT. */
static int light_case(int crossings, int max_paths)
{
    char p[1200];
    snprintf(p, sizeof p, "%s/levels/bench_torus3.json", FS_CONTENT_DIR_DEFAULT);
    fs_world *w = NULL;
    fs_error err = { 0 };
    if (fs_level_load(p, &w, &err)) {
        fprintf(stderr, "    %s\n", err.msg);
        return 1;
    }
    fs_light_config cfg = fs_light_config_default();
    cfg.max_crossings = crossings;
    cfg.max_paths = max_paths;
    cfg.max_distance = 1e308;
    fs_light_paths *lp = NULL;
    fs_status st = fs_light_paths_build(w, &cfg, &lp, &err);
    fs_light_paths_destroy(lp);
    fs_world_destroy(w);
    return expect(st, FS_ERR_LIMIT, &err, "paths within the budget", NULL);
}

/* 2^17 paths: enough for the depth-first search to go 10^5 crossings deep, as the crash needed */
static int case_light_deep_beam(void) { return light_case(100000, 1 << 17); }
static int case_light_format_cap(void) { return light_case(FS_LEVEL_MAX_CROSSINGS, 0); }
/* The repro of issue 14: a level of a few hundred bytes (a 3-torus) asking for the format's 4096
 * crossings and a distance of 1e9 took 143 MB in its light paths; the byte budget stops it. */
static int case_light_tiny_level(void)
{
    static const char t[] =
        "{\"format\":\"foldspace-level/1\",\"manifold_dim\":3,\"materials\":{\"m\":{\"diffuse\":[0.5,0.5,0.5]}},"
        "\"polytopes\":[{\"name\":\"c\",\"box\":[4,4,4],\"material\":\"m\","
        "\"lights\":[{\"position\":[2,2,2]}]}],\"doors\":[{\"a\":{\"polytope\":\"c\",\"facet\":1},\"b\":{\"polytope\":\"c\",\"facet\":0}},"
        "{\"a\":{\"polytope\":\"c\",\"facet\":3},\"b\":{\"polytope\":\"c\",\"facet\":2}},{\"a\":{\"polytope\":\"c\",\"facet\":5},"
        "\"b\":{\"polytope\":\"c\",\"facet\":4}}],\"camera\":{\"polytope\":\"c\",\"position\":[1,1,1],\"look_at\":[3,2,2]},"
        "\"render\":{\"max_crossings\":4096,\"max_distance\":1e9}}";
    const char *p = tmp_path("tiny_torus.json");
    write_file(p, t, sizeof t - 1);
    fs_world *w = NULL;
    fs_error err = { 0 };
    if (fs_level_load(p, &w, &err)) {
        fprintf(stderr, "    %s\n", err.msg);
        return 1;
    }
    fs_light_paths *lp = NULL;
    fs_status st = fs_light_paths_build(w, NULL, &lp, &err); /* the world's own budget */
    fs_light_paths_destroy(lp);
    fs_world_destroy(w);
    return expect(st, FS_ERR_LIMIT, &err, "MiB", NULL);
}

/* ---------------------------------------------------------------- other allocations a small input sizes */

static fs_world *load_text(const char *name, const char *text, size_t len)
{
    const char *p = tmp_path(name);
    write_file(p, text, len);
    fs_world *w = NULL;
    fs_error err = { 0 };
    if (fs_level_load(p, &w, &err)) fprintf(stderr, "    %s\n", err.msg);
    return w;
}
#define ONE_ROOM(size)                                                                                        \
    "{\"format\":\"foldspace-level/1\",\"manifold_dim\":3,\"materials\":{\"m\":{\"diffuse\":[0.5,0.5,0.5]}}," \
    "\"polytopes\":[{\"name\":\"r\",\"box\":" size ",\"material\":\"m\"}],\"doors\":[],"                      \
    "\"camera\":{\"polytope\":\"r\",\"position\":[1,1,1.5],\"view\":[1,0,0],\"up\":[0,0,1],\"fov\":60}}"
/* the walking grid of `path` and the guides: one room of 10^6 m (a 300-byte level), or a cell of 1e-6 m */
static int nav_case(const char *text, double cell)
{
    fs_world *w = load_text("nav.json", text, strlen(text));
    if (!w) return 1;
    fs_nav_graph_params gp = FS_NAV_GRAPH_DEFAULT;
    gp.cell = cell;
    gp.connect = 2.4 * cell;
    fs_nav_graph *g = NULL;
    fs_error err = { 0 };
    fs_status st = fs_nav_graph_build(w, &gp, &g, &err);
    fs_nav_graph_destroy(g);
    fs_world_destroy(w);
    return expect(st, FS_ERR_LIMIT, &err, "FS_NAV_GRAPH_MAX_NODES", NULL);
}
static int case_nav_huge_room(void) { return nav_case(ONE_ROOM("[1000000,1000000,3]"), 0.5); }
static int case_nav_tiny_cell(void) { return nav_case(ONE_ROOM("[4,4,3]"), 1e-6); }

/* `concat` of 600 boxes in a chain (a 70 KB level): its dense normal equations would be 600 x 14
 * unknowns squared (600 MB); refused before allocating */
static int case_concat_many_boxes(void)
{
    size_t cap = 200000, n = 0;
    char *t = malloc(cap);
    n += (size_t)sprintf(t, "{\"format\":\"foldspace-level/1\",\"manifold_dim\":3,\"materials\":{\"m\":{\"diffuse\":[0.5,0.5,0.5]}},\"polytopes\":[");
    const int K = 600;
    for (int i = 0; i < K; i++) n += (size_t)sprintf(t + n, "%s{\"name\":\"b%d\",\"box\":[2,2,2],\"material\":\"m\"}", i ? "," : "", i);
    n += (size_t)sprintf(t + n, "],\"doors\":[");
    for (int i = 0; i + 1 < K; i++)
        n += (size_t)sprintf(t + n, "%s{\"a\":{\"polytope\":\"b%d\",\"facet\":1},\"b\":{\"polytope\":\"b%d\",\"facet\":0}}", i ? "," : "", i, i + 1);
    n += (size_t)sprintf(t + n, "],\"camera\":{\"polytope\":\"b0\",\"position\":[1,1,1],\"look_at\":[2,1.2,1.1]}}");
    fs_world *w = load_text("chain.json", t, n);
    free(t);
    if (!w) return 1;
    fs_concat_problem *p = NULL;
    fs_error err = { 0 };
    if (fs_concat_problem_from_world(w, &p, &err)) {
        fprintf(stderr, "    %s\n", err.msg);
        fs_world_destroy(w);
        return 1;
    }
    fs_concat_result r;
    memset(&r, 0, sizeof r);
    fs_status cs = fs_concat_solve(p, NULL, &r, &err);
    int bad = expect(cs, FS_ERR_LIMIT, &err, "FS_CONCAT_MAX_SYSTEM_BYTES", NULL);
    fs_concat_result_free(&r);
    fs_concat_problem_destroy(p);
    fs_world_destroy(w);
    return bad;
}
static int case_smooth_devzero(void) /* read up to 512 MiB before */
{
    fs_smooth_scene *sc = NULL;
    fs_error err = { 0 };
    fs_status st = fs_smooth_load("/dev/zero", &sc, &err);
    fs_smooth_destroy(sc);
    return expect(st, FS_ERR_IO, &err, "character device", NULL);
}
static int case_guides_json_tree(void) /* a 1 MB game file that is one JSON tree */
{
    fs_world *w = load_text("g.json", ONE_ROOM("[4,4,3]"), strlen(ONE_ROOM("[4,4,3]")));
    if (!w) return 1;
    size_t cap = 1100000, n = 0;
    char *t = malloc(cap);
    n += (size_t)sprintf(t, "{\"format\":\"foldspace-game/1\",\"guides\":[");
    for (int i = 0; n < 1000000 - 16; i++) n += (size_t)sprintf(t + n, "%s[]", i ? "," : "");
    n += (size_t)sprintf(t + n, "]}");
    const char *p = tmp_path("g.game.json");
    write_file(p, t, n);
    free(t);
    fs_nav_guide_def defs[8];
    int count = 0;
    fs_error err = { 0 };
    fs_status st = fs_nav_guides_load(p, w, defs, 8, &count, &err);
    fs_world_destroy(w);
    return st == FS_OK; /* any error, no crash */
}
#if HARDEN_HAS_GPU
/* The CPU side of a render (scene packing, BVH, light paths with the renderer's fallback). */
static int host_scene_case(fs_world *w)
{
    if (!w) return 1;
    fs_gpu_host_scene hs;
    memset(&hs, 0, sizeof hs);
    fs_error err = { 0 };
    fs_status st = fs_gpu_host_scene_build(w, &hs, &err);
    if (st) fprintf(stderr, "    %s\n", err.msg);
    else fprintf(stderr, "    %u triangles, %u BVH nodes, %u light paths\n", hs.ntris, hs.nbvh_nodes, hs.npaths);
    fs_gpu_host_scene_free(&hs);
    fs_world_destroy(w);
    return st != FS_OK;
}
/* a 1 MB level holding one inline mesh of as many triangles as fit (a 145 x 145 grid) */
static int case_bvh_inline_mesh(void)
{
    const int G = 145;
    size_t cap = 1300000, n = 0;
    char *t = malloc(cap);
    n += (size_t)sprintf(t, "{\"format\":\"foldspace-level/1\",\"manifold_dim\":3,\"materials\":{\"m\":{\"diffuse\":[0.5,0.5,0.5]}},"
                            "\"polytopes\":[{\"name\":\"r\",\"box\":[20,20,5],\"material\":\"m\",\"objects\":[{\"type\":\"mesh\","
                            "\"material\":\"m\",\"scale\":0.1,\"translate\":[2,2,1],\"vertices\":[");
    for (int j = 0; j < G; j++)
        for (int i = 0; i < G; i++) n += (size_t)sprintf(t + n, "%s[%d,%d,%d]", i || j ? "," : "", i, j, (i * 7 + j * 3) % 5);
    n += (size_t)sprintf(t + n, "],\"triangles\":[");
    for (int j = 0; j + 1 < G; j++)
        for (int i = 0; i + 1 < G; i++) {
            int a = j * G + i;
            n += (size_t)sprintf(t + n, "%s[%d,%d,%d],[%d,%d,%d]", i || j ? "," : "", a, a + 1, a + G, a + 1, a + G + 1, a + G);
        }
    n += (size_t)sprintf(t + n, "]}]}],\"doors\":[],\"camera\":{\"polytope\":\"r\",\"position\":[1,1,4],\"look_at\":[10,10,1]}}");
    fs_world *w = load_text("bvh.json", t, n);
    free(t);
    if (n > 1100000) {
        fprintf(stderr, "    input %zu bytes\n", n);
        fs_world_destroy(w);
        return 1;
    }
    return host_scene_case(w);
}
/* the render side of the 3-torus asking for 4096 crossings: the light paths stop at the byte budget,
 * the renderer falls back to the lights' own budget (max_crossings 2) */
static int case_render_tiny_torus(void)
{
    if (case_light_tiny_level()) return 1; /* writes tiny_torus.json */
    fs_world *w = NULL;
    fs_error err = { 0 };
    if (fs_level_load(tmp_path("tiny_torus.json"), &w, &err)) {
        fprintf(stderr, "    %s\n", err.msg);
        return 1;
    }
    return host_scene_case(w);
}
#endif

/* ---------------------------------------------------------------- the driver */

typedef struct hcase {
    const char *name;
    int (*fn)(void);
    const char *input;
    double bound_mb;
} hcase;
static const hcase k_cases[] = {
    { "noop", case_noop, "nothing (the baseline)", 0 },
    { "script_repeat_overflow", case_script_repeat_overflow, "script, repeat x2147483647 (was SIGSEGV)", 0 },
    { "script_repeat_bomb", case_script_repeat_bomb, "40-byte script x99999999 (was 2.3 GB)", 0 },
    { "script_repeat_sum", case_script_repeat_sum, "two repeats of 10^6", 0 },
    { "script_repeat_ok", case_script_repeat_ok, "a good script with repeats", 0 },
    { "script_signed_zero", case_script_signed_zero, "runs of yaw -0 and 0 save and load back", 0 },
    { "script_devzero", case_script_devzero, "/dev/zero as a script (was a hang)", 0 },
    { "exr_half_rgba", case_exr_half_rgba, "HALF RGBA scanline (was SIGSEGV)", 0 },
    { "exr_half_rgbz", case_exr_half_rgbz, "HALF RGBZ scanline ZIP (was SIGSEGV)", 0 },
    { "exr_half_rgba_tiled", case_exr_half_rgba_tiled, "HALF RGBA tiled (was SIGSEGV)", 0 },
    { "exr_half_rgba_tiled_zip", case_exr_half_rgba_tiled_zip, "HALF RGBA tiled ZIP", 0 },
    { "exr_float_rgba", case_exr_float_rgba, "FLOAT RGBA scanline", 0 },
    { "exr_half_yaz", case_exr_half_yaz, "HALF Y + A + Z", 0 },
    { "exr_huge_window", case_exr_huge_window, "header claiming 16384 x 16384", 0 },
    { "exr_devzero", case_exr_devzero, "/dev/zero as an EXR", 0 },
    { "gltf_deep_extras", case_gltf_deep_extras, "40 KB glTF, extras nested 20000 deep (was SIGSEGV)", 0 },
    { "gltf_declared_counts", case_gltf_declared_counts, "266-byte glTF declaring 3e7 vertices (was 1.6 GB)", 0 },
    { "gltf_many_nodes", case_gltf_many_nodes, "1.1 MB glTF: 90861 nodes of one triangle", 0 },
    { "gltf_uri_absolute", case_gltf_uri_absolute, "buffer uri /etc/passwd", 0 },
    { "gltf_uri_dotdot", case_gltf_uri_dotdot, "buffer uri ../outside.bin", 0 },
    { "gltf_uri_cwd", case_gltf_uri_cwd, "buffer only in the current directory", 0 },
    { "level_mesh_absolute", case_level_mesh_absolute, "mesh file /etc/passwd", 0 },
    { "level_mesh_climb", case_level_mesh_climb, "mesh file ../../../etc/passwd", 0 },
    { "level_mesh_symlink_out", case_level_mesh_symlink_out, "mesh file: link to /dev/zero", 0 },
    { "level_mesh_fifo", case_level_mesh_fifo, "mesh file: a FIFO", 0 },
    { "level_mesh_huge", case_level_mesh_huge, "mesh file of 3 GiB (sparse; was 4.1 GB RSS)", 0 },
    { "level_mesh_not_gltf", case_level_mesh_not_gltf, "mesh file: text (bytes not echoed)", 0 },
    { "world_cube_ok", case_world_cube_ok, "a cube by facets (accepted)", 0 },
    { "world_zero_volume", case_world_zero_volume, "a flat polytope", 0 },
    { "world_missing_facet", case_world_missing_facet, "a box with no floor facet", 0 },
    { "world_repeated_facet", case_world_repeated_facet, "a facet listed twice", 0 },
    { "world_light_in_box", case_world_light_in_box, "a light inside a box object", 0 },
    { "world_light_in_sphere", case_world_light_in_sphere, "a light inside a sphere object", 0 },
    { "level_json_tree", case_level_json_tree, "1 MB level: 330000 empty arrays", 0 },
    { "level_devzero", case_level_devzero, "/dev/zero as a level", 0 },
    { "level_many_polytopes", case_level_many_polytopes, "10^5 polytopes, 0.3 MB", 0 },
    { "sky_absolute", case_sky_absolute, "sky file: an absolute path", 0 },
    { "sky_climb", case_sky_climb, "sky file ../../../etc/passwd", 0 },
    { "sky_symlink_out", case_sky_symlink_out, "sky file: link to /dev/zero", 0 },
    { "sky_cwd_only", case_sky_cwd_only, "sky file only in the current directory", 0 },
    { "sky_save_relative", case_sky_save_relative, "save 2 folders deeper: sky path relative, reloads", 0 },
    { "sky_save_outside", case_sky_save_outside, "save where the sky is outside the root: refused", 0 },
    { "light_in_closed_mesh", case_light_in_closed_mesh, "a light inside a closed mesh object", 0 },
    { "light_between_mesh_parts", case_light_between_mesh_parts, "a light in a mesh's bounds, outside it (ok)", 0 },
    { "light_on_closed_mesh", case_light_on_closed_mesh, "a light on a closed mesh's face (ok)", 0 },
    { "light_in_open_mesh", case_light_in_open_mesh, "a light inside an open mesh (ok)", 0 },
    /* the byte budget of the light paths (FS_LIGHT_DEFAULT_MAX_BYTES, 64 MiB) bounds these three */
    { "light_tiny_level", case_light_tiny_level, "495-byte 3-torus, 4096 crossings, 1e9 (was 143 MB)", 0 },
    { "light_format_cap", case_light_format_cap, "3-torus, 4096 crossings, 1e308 (was 143 MB)", 0 },
    /* API only (the format and --max-crossings cap depth at 4096) */
    { "light_deep_beam", case_light_deep_beam, "3-torus, 10^5 crossings via the API (was SIGSEGV)", 0 },
    { "nav_huge_room", case_nav_huge_room, "walking grid of a 10^6 m room (was 4e12 points)", 0 },
    { "nav_tiny_cell", case_nav_tiny_cell, "walking grid of cell 1e-6 m (path --cell)", 0 },
    { "concat_many_boxes", case_concat_many_boxes, "concat, 600 boxes in a chain (512: 111 MB before)", 0 },
    { "smooth_devzero", case_smooth_devzero, "/dev/zero as a smooth scene (read 512 MiB before)", 0 },
    { "guides_json_tree", case_guides_json_tree, "1 MB game file: 330000 empty arrays", 0 },
#if HARDEN_HAS_GPU
    { "bvh_inline_mesh", case_bvh_inline_mesh, "1 MB level, one mesh of 41472 triangles: BVH", 0 },
    { "render_tiny_torus", case_render_tiny_torus, "render side of light_tiny_level (fallback paths)", 0 },
#endif
};

int main(int argc, char **argv)
{
    snprintf(g_dir, sizeof g_dir, "%s/harden_scratch", FS_TEST_OUT_DIR);
    mkdir(g_dir, 0755);
    mkdir(tmp_path("lvl"), 0755);
    write_file(tmp_path(FS_IO_ROOT_MARKER), "test content root\n", 18); /* keeps the cases inside g_dir */
    write_file(tmp_path("../outside.bin"), "012345678901", 12);
    mkdir(tmp_path("skies"), 0755);
    if (harden_exr_make(tmp_path("skies/blue.exr"), 8, 4, "RGB", false, false, false)) {
        fprintf(stderr, "cannot write a sky\n");
        return 2;
    }
    const char *only = argc > 1 ? argv[1] : NULL;
    printf("%-26s %-52s %8s %10s  %-8s %s\n", "case", "input", "result", "peak RSS", "bound", HARDEN_ASAN ? "(ASan build: RSS printed, not asserted)" : "");
    for (size_t i = 0; i < sizeof k_cases / sizeof k_cases[0]; i++) {
        const hcase *c = &k_cases[i];
        if (only && strcmp(only, c->name) && strcmp(c->name, "noop")) continue;
        /* a memory case only (it crashed nothing), and slow under ASan, which does not assert memory */
        if (HARDEN_ASAN && !strcmp(c->name, "light_format_cap")) {
            printf("%-26s skipped under ASan\n", c->name);
            continue;
        }
        fflush(stdout);
        pid_t pid = fork();
        if (pid == 0) {
            alarm(60); /* a hang is a failure too */
            _exit(c->fn() ? 1 : 0);
        }
        int status = 0;
        struct rusage ru;
        memset(&ru, 0, sizeof ru);
        if (wait4(pid, &status, 0, &ru) < 0) {
            perror("wait4");
            return 2;
        }
        double mb = (double)ru.ru_maxrss / 1024.0; /* ru_maxrss is in KiB on Linux */
        const char *res = WIFSIGNALED(status) ? strsignal(WTERMSIG(status)) : WEXITSTATUS(status) ? "FAIL"
                                                                                                  : "ok";
        double bound = c->bound_mb > 0 ? c->bound_mb : RSS_BOUND_MB;
        bool over = !HARDEN_ASAN && mb > bound;
        printf("%-26s %-52s %8s %7.1f MB  < %.0f MB%s\n", c->name, c->input, res, mb, bound, over ? "  OVER THE BOUND" : "");
        if (WIFSIGNALED(status) || WEXITSTATUS(status)) {
            fprintf(stderr, "case %s failed\n", c->name);
            fs_test_failures++;
        }
        if (over) {
            fprintf(stderr, "case %s: %.1f MB over the %.0f MB bound\n", c->name, mb, bound);
            fs_test_failures++;
        }
    }
    return TEST_RESULT();
}

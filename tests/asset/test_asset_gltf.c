/* test_asset_gltf.c - glTF loading through fs_asset: the committed meshes (counts and normalization),
 * node transforms against closed form, triangle strips, and every error class (run under ASan too:
 * no crash and no leak on any failure path). */
#include <stdlib.h>
#include <string.h>

#include "fs_asset.h"
#include "fs_test.h"

static char g_path[1024];
static const char *content_path(const char *rel)
{
    const char *dir = getenv("FS_CONTENT_DIR");
    snprintf(g_path, sizeof g_path, "%s/%s", dir ? dir : FS_CONTENT_DIR_DEFAULT, rel);
    return g_path;
}

static const char *out_path(const char *name)
{
    static char p[1024];
    snprintf(p, sizeof p, "%s/%s", FS_TEST_OUT_DIR, name);
    return p;
}

static void write_bytes(const char *path, const void *data, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f) {
        fprintf(stderr, "cannot write %s\n", path);
        exit(2);
    }
    fwrite(data, 1, n, f);
    fclose(f);
}

static unsigned char *read_bytes(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "cannot read %s\n", path);
        exit(2);
    }
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    unsigned char *b = malloc((size_t)len);
    *n = fread(b, 1, (size_t)len, f);
    fclose(f);
    return b;
}

static int is_zeroed(const fs_mesh_data *m)
{
    return m->nverts == 0 && m->ntris == 0 && m->verts == NULL && m->tris == NULL;
}

/* A committed mesh: the counts of its npm source, indices in range, bounds as the converter
 * normalized them (largest side 1, centred in x and y, base at z = 0). */
static void check_content_mesh(const char *rel, int nverts, int ntris, double height)
{
    fs_mesh_data m;
    fs_error err;
    fs_status st = fs_asset_load_gltf(content_path(rel), &m, &err);
    if (st != FS_OK) fprintf(stderr, "%s: %s\n", rel, err.msg);
    CHECK_EQ_INT(st, FS_OK);
    CHECK_EQ_INT(m.nverts, nverts);
    CHECK_EQ_INT(m.ntris, ntris);
    int bad = 0;
    for (int t = 0; t < m.ntris; t++)
        for (int k = 0; k < 3; k++) bad += m.tris[t][k] < 0 || m.tris[t][k] >= m.nverts;
    CHECK_EQ_INT(bad, 0);
    double lo[3], hi[3];
    fs_mesh_data_bounds(&m, lo, hi);
    double side = 0;
    for (int k = 0; k < 3; k++) side = fmax(side, hi[k] - lo[k]);
    CHECK_NEAR(side, 1.0, 1e-6);
    CHECK_NEAR(lo[0] + hi[0], 0.0, 1e-6);
    CHECK_NEAR(lo[1] + hi[1], 0.0, 1e-6);
    CHECK_NEAR(lo[2], 0.0, 1e-7);
    CHECK_NEAR(hi[2], height, 1e-6); /* z is up: the source's y extent over its largest extent */
    fs_mesh_data_free(&m);
    CHECK(is_zeroed(&m));
}

static void check_vert(const fs_mesh_data *m, int i, double x, double y, double z)
{
    CHECK(i < m->nverts);
    if (i >= m->nverts) return;
    CHECK_NEAR(m->verts[i][0], x, 1e-6);
    CHECK_NEAR(m->verts[i][1], y, 1e-6);
    CHECK_NEAR(m->verts[i][2], z, 1e-6);
}

/* tests/asset/data/trs_nodes.gltf: triangle (0,0,0) (1,0,0) (0,1,0) under
 *   node 0 T = (1,2,3)  ->  node 1 R = 90 deg about z, S = 2       x' = T + R (2x)
 *   node 2 matrix: x' = (3x + 10, y, z)
 *   node 3 a 4-vertex TRIANGLE_STRIP, untransformed: triangles (0,1,2), (2,1,3) (winding kept)
 * and a second scene that must not be loaded. */
static void test_trs(void)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/trs_nodes.gltf", FS_ASSET_TEST_DATA);
    fs_mesh_data m;
    fs_error err;
    fs_status st = fs_asset_load_gltf(path, &m, &err);
    if (st != FS_OK) fprintf(stderr, "trs_nodes.gltf: %s\n", err.msg);
    CHECK_EQ_INT(st, FS_OK);
    CHECK_EQ_INT(m.nverts, 10);
    CHECK_EQ_INT(m.ntris, 4);
    /* R(90 deg, z) (2x, 2y, 0) = (-2y, 2x, 0) */
    check_vert(&m, 0, 1, 2, 3);
    check_vert(&m, 1, 1, 4, 3);
    check_vert(&m, 2, -1, 2, 3);
    check_vert(&m, 3, 10, 0, 0);
    check_vert(&m, 4, 13, 0, 0);
    check_vert(&m, 5, 10, 1, 0);
    check_vert(&m, 6, 0, 0, 0);
    check_vert(&m, 9, 1, 1, 0);
    if (m.ntris == 4) {
        static const int want[4][3] = { { 0, 1, 2 }, { 3, 4, 5 }, { 6, 7, 8 }, { 8, 7, 9 } };
        for (int t = 0; t < 4; t++)
            for (int k = 0; k < 3; k++) CHECK_EQ_INT(m.tris[t][k], want[t][k]);
    }
    fs_mesh_data_free(&m);
}

/* Small .gltf files around one 44-byte buffer: 3 float positions (0..35) and u16 indices 0,1,2 (36..41). */
#define B44 "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIAAAA="
#define VIEWS "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":6}]," \
              "\"buffers\":[{\"byteLength\":44,\"uri\":\"" B44 "\"}]}"
#define ASSET "{\"asset\":{\"version\":\"2.0\"},"
#define ONE_NODE "\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
#define MESH(mode) "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1,\"mode\":" #mode "}]}],"
#define ACC(pos_ct, pos_count, idx_count) "\"accessors\":[{\"bufferView\":0,\"componentType\":" #pos_ct ",\"count\":" #pos_count \
                                          ",\"type\":\"VEC3\"},{\"bufferView\":1,\"componentType\":5123,\"count\":" #idx_count ",\"type\":\"SCALAR\"}],"

static fs_status load_text(const char *name, const char *text, fs_mesh_data *m, fs_error *err)
{
    const char *p = out_path(name);
    write_bytes(p, text, strlen(text));
    return fs_asset_load_gltf(p, m, err);
}

static void expect_text(const char *name, const char *text, fs_status want)
{
    fs_mesh_data m;
    fs_error err;
    fs_status st = load_text(name, text, &m, &err);
    if (st != want) fprintf(stderr, "%s: got %s (%s), expected %s\n", name, fs_status_name(st), err.msg, fs_status_name(want));
    CHECK_EQ_INT(st, want);
    if (st != FS_OK) {
        CHECK(is_zeroed(&m));
        CHECK(err.msg[0] != 0);
        CHECK(strstr(err.file, name) != NULL);
        CHECK_EQ_INT(err.status, st);
        char line[2048];
        fs_error_format(&err, line, sizeof line);
        printf("  %-22s -> %s: %s\n", name, fs_status_name(st), line);
    }
    fs_mesh_data_free(&m);
}

static void test_errors(void)
{
    fs_mesh_data m;
    fs_error err;

    /* the template itself loads */
    expect_text("ok.gltf", ASSET ONE_NODE MESH(4) ACC(5126, 3, 3) VIEWS, FS_OK);
    CHECK_EQ_INT(load_text("ok.gltf", ASSET ONE_NODE MESH(4) ACC(5126, 3, 3) VIEWS, &m, &err), FS_OK);
    CHECK_EQ_INT(m.ntris, 1);
    fs_mesh_data_free(&m);

    /* TRIANGLE_FAN of 3 indices is one triangle */
    CHECK_EQ_INT(load_text("fan.gltf", ASSET ONE_NODE MESH(6) ACC(5126, 3, 3) VIEWS, &m, &err), FS_OK);
    CHECK_EQ_INT(m.ntris, 1);
    if (m.ntris == 1) CHECK(m.tris[0][0] == 0 && m.tris[0][1] == 1 && m.tris[0][2] == 2);
    fs_mesh_data_free(&m);

    /* missing file, directory */
    CHECK_EQ_INT(fs_asset_load_gltf(out_path("does-not-exist.glb"), &m, &err), FS_ERR_IO);
    CHECK(is_zeroed(&m));
    CHECK_EQ_INT(fs_asset_load_gltf(FS_TEST_OUT_DIR, &m, &err), FS_ERR_IO);
    CHECK(is_zeroed(&m));

    /* not glTF */
    expect_text("text.gltf", "This is a text file, not glTF.\n", FS_ERR_SYNTAX);
    expect_text("empty.gltf", "", FS_ERR_SYNTAX);
    expect_text("badjson.gltf", "{\"asset\": {\"version\": \"2.0\"", FS_ERR_SYNTAX);
    expect_text("noversion.gltf", "{\"asset\": {}}", FS_ERR_SCHEMA);

    /* primitive modes and content */
    expect_text("lines.gltf", ASSET ONE_NODE MESH(1) ACC(5126, 3, 3) VIEWS, FS_ERR_VALUE);
    expect_text("points.gltf", ASSET ONE_NODE MESH(0) ACC(5126, 3, 3) VIEWS, FS_ERR_VALUE);
    expect_text("nomesh.gltf", ASSET "\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{}]," MESH(4) ACC(5126, 3, 3) VIEWS,
                FS_ERR_VALUE);
    expect_text("cycle.gltf", ASSET "\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0,\"children\":[0]}]," MESH(4) ACC(5126, 3, 3) VIEWS, FS_ERR_VALUE);

    /* bad accessors */
    expect_text("idx_range.gltf", ASSET ONE_NODE MESH(4) ACC(5126, 2, 3) VIEWS, FS_ERR_VALUE); /* index 2 >= 2 */
    expect_text("overrun.gltf", ASSET ONE_NODE MESH(4) ACC(5126, 4, 3) VIEWS, FS_ERR_VALUE);   /* 48 > 36 bytes */
    expect_text("idx_count.gltf", ASSET ONE_NODE MESH(4) ACC(5126, 3, 2) VIEWS, FS_ERR_VALUE); /* 2 indices */
    expect_text("pos_type.gltf", ASSET ONE_NODE MESH(4) ACC(5123, 3, 3) VIEWS, FS_ERR_VALUE);  /* u16 positions */
    expect_text("acc_index.gltf", ASSET ONE_NODE "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":7},\"mode\":4}]}]," ACC(5126, 3, 3) VIEWS,
                FS_ERR_VALUE);

    /* truncated .glb: every cut of the bunny fails cleanly (container checks or tinygltf) */
    size_t n;
    unsigned char *glb = read_bytes(content_path("meshes/bunny.glb"), &n);
    int cuts = 0, wrong = 0;
    for (size_t len = 0; len < n; len += (len < 64 ? 1 : 997)) {
        write_bytes(out_path("truncated.glb"), glb, len);
        fs_status st = fs_asset_load_gltf(out_path("truncated.glb"), &m, &err);
        if (st != FS_ERR_SYNTAX) {
            if (!wrong) fprintf(stderr, "cut at %zu: %s (%s)\n", len, fs_status_name(st), err.msg);
            wrong++;
        }
        if (!is_zeroed(&m)) wrong++;
        fs_mesh_data_free(&m);
        cuts++;
    }
    CHECK_EQ_INT(wrong, 0);
    CHECK(cuts > 50);
    write_bytes(out_path("truncated.glb"), glb, n / 2);
    CHECK_EQ_INT(fs_asset_load_gltf(out_path("truncated.glb"), &m, &err), FS_ERR_SYNTAX);
    printf("  %-22s -> %s: %s\n", "truncated.glb (1/2)", fs_status_name(err.status), err.msg);
    /* a .glb with a corrupted JSON chunk */
    glb[20] = '!';
    write_bytes(out_path("badjson.glb"), glb, n);
    CHECK_EQ_INT(fs_asset_load_gltf(out_path("badjson.glb"), &m, &err), FS_ERR_SYNTAX);
    free(glb);

    /* NULL arguments */
    CHECK(fs_asset_load_gltf(NULL, &m, &err) != FS_OK);
    CHECK(fs_asset_load_gltf(content_path("meshes/bunny.glb"), NULL, &err) != FS_OK);
    CHECK_EQ_INT(fs_asset_load_gltf(content_path("meshes/bunny.glb"), &m, NULL), FS_OK);
    fs_mesh_data_free(&m);
    fs_mesh_data_free(NULL);
}

int main(void)
{
    /* npm bunny 1.0.1: 1839 positions, 3674 cells, y in [-0.003149, 9.654748], x (largest) in [-4.958475, 4.94885] */
    check_content_mesh("meshes/bunny.glb", 1839, 3674, (9.654748 + 0.003149) / (4.94885 + 4.958475));
    /* npm teapot 1.0.0: 792 positions, 992 cells, y in [-7.875, 7.875], x (largest) in [-16.070313, 16.070313] */
    check_content_mesh("meshes/teapot.glb", 792, 992, 15.75 / 32.140626);
    test_trs();
    test_errors();
    return TEST_RESULT();
}

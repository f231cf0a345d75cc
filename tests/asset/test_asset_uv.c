/* test_asset_uv.c - TEXCOORD_0 of glTF meshes (fs_mesh_data.uvs): FLOAT and normalized UNSIGNED_SHORT /
 * UNSIGNED_BYTE read to the values written; a file without TEXCOORD_0, or with it on only some
 * primitives, has no uvs; a non-normalized integer, a VEC3 or a count other than POSITION's is
 * FS_ERR_VALUE naming TEXCOORD_0. Files are written into the build folder with data-URI buffers. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fs_asset.h"
#include "fs_test.h"

static void b64(const unsigned char *in, size_t n, char *out)
{
    static const char t[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    size_t o = 0;
    for (size_t i = 0; i < n; i += 3) {
        uint32_t v = (uint32_t)in[i] << 16 | (i + 1 < n ? (uint32_t)in[i + 1] << 8 : 0) | (i + 2 < n ? in[i + 2] : 0);
        out[o++] = t[v >> 18 & 63];
        out[o++] = t[v >> 12 & 63];
        out[o++] = i + 1 < n ? t[v >> 6 & 63] : '=';
        out[o++] = i + 2 < n ? t[v & 63] : '=';
    }
    out[o] = '\0';
}

/* One triangle; uv accessor of `uv_type` ("VEC2"/"VEC3"), componentType ct, normalized flag, count;
 * second_prim: a second primitive without TEXCOORD_0. Returns the path written. */
static const char *write_gltf(const char *name, int ct, bool normalized, const char *uv_type, int uv_count,
                              bool with_uv, bool second_prim)
{
    static char path[1024];
    unsigned char buf[256];
    size_t n = 0;
    const float pos[9] = { 0, 0, 0, 1, 0, 0, 0, 1, 0 };
    memcpy(buf, pos, sizeof pos);
    n = sizeof pos;
    size_t uv_off = n;
    const double uv[3][2] = { { 0, 0 }, { 1, 0 }, { 0.25, 0.5 } };
    int comps = strcmp(uv_type, "VEC3") == 0 ? 3 : 2;
    for (int i = 0; i < uv_count; i++)
        for (int k = 0; k < comps; k++) {
            double v = k < 2 ? uv[i % 3][k] : 0.0;
            if (ct == 5126) {
                float f = (float)v;
                memcpy(buf + n, &f, 4);
                n += 4;
            } else if (ct == 5123) {
                uint16_t s = (uint16_t)lround(v * 65535);
                memcpy(buf + n, &s, 2);
                n += 2;
            } else {
                buf[n++] = (unsigned char)lround(v * 255);
            }
        }
    while (n % 4) buf[n++] = 0;
    size_t uv_len = n - uv_off;
    char enc[400];
    b64(buf, n, enc);
    snprintf(path, sizeof path, "%s/%s", FS_TEST_OUT_DIR, name);
    FILE *f = fopen(path, "w");
    if (!f) return path;
    char prim2[200] = "";
    if (second_prim) snprintf(prim2, sizeof prim2, ", {\"attributes\": {\"POSITION\": 0}}");
    fprintf(f,
            "{\"asset\": {\"version\": \"2.0\"}, \"scene\": 0, \"scenes\": [{\"nodes\": [0]}], \"nodes\": [{\"mesh\": 0}],\n"
            " \"meshes\": [{\"primitives\": [{\"attributes\": {\"POSITION\": 0%s}}%s]}],\n"
            " \"buffers\": [{\"byteLength\": %zu, \"uri\": \"data:application/octet-stream;base64,%s\"}],\n"
            " \"bufferViews\": [{\"buffer\": 0, \"byteOffset\": 0, \"byteLength\": 36}, {\"buffer\": 0, \"byteOffset\": %zu, \"byteLength\": %zu}],\n"
            " \"accessors\": [{\"bufferView\": 0, \"componentType\": 5126, \"count\": 3, \"type\": \"VEC3\", \"min\": [0, 0, 0], \"max\": [1, 1, 0]},\n"
            "   {\"bufferView\": 1, \"componentType\": %d, \"normalized\": %s, \"count\": %d, \"type\": \"%s\"}]}\n",
            with_uv ? ", \"TEXCOORD_0\": 1" : "", prim2, n, enc, uv_off, uv_len, ct, normalized ? "true" : "false", uv_count,
            uv_type);
    fclose(f);
    return path;
}

static void expect_uvs(const char *label, const char *path, double tol)
{
    fs_mesh_data md;
    fs_error e;
    fs_status st = fs_asset_load_gltf(path, &md, &e);
    if (st) fprintf(stderr, "%s: %s\n", label, e.msg);
    CHECK_EQ_INT(st, FS_OK);
    CHECK(md.uvs != NULL);
    if (md.uvs && md.nverts == 3) {
        CHECK_NEAR(md.uvs[1][0], 1.0, tol);
        CHECK_NEAR(md.uvs[2][0], 0.25, tol);
        CHECK_NEAR(md.uvs[2][1], 0.5, tol);
        printf("  %-28s uv of vertex 2 = (%.6f, %.6f)\n", label, md.uvs[2][0], md.uvs[2][1]);
    }
    fs_mesh_data_free(&md);
}

static void expect_none(const char *label, const char *path)
{
    fs_mesh_data md;
    fs_error e;
    CHECK_EQ_INT(fs_asset_load_gltf(path, &md, &e), FS_OK);
    CHECK(md.uvs == NULL && md.ntris >= 1);
    printf("  %-28s no uvs (%d triangles)\n", label, md.ntris);
    fs_mesh_data_free(&md);
}

static void expect_error(const char *label, const char *path, const char *must_say)
{
    fs_mesh_data md;
    fs_error e;
    fs_status st = fs_asset_load_gltf(path, &md, &e);
    printf("  %-28s %s\n", label, e.msg);
    CHECK_EQ_INT(st, FS_ERR_VALUE);
    CHECK(strstr(e.msg, "TEXCOORD_0") && strstr(e.msg, must_say));
    CHECK(md.uvs == NULL && md.verts == NULL);
}

int main(void)
{
    printf("TEXCOORD_0:\n");
    expect_uvs("FLOAT", write_gltf("uv_float.gltf", 5126, false, "VEC2", 3, true, false), 0);
    expect_uvs("normalized UNSIGNED_SHORT", write_gltf("uv_u16.gltf", 5123, true, "VEC2", 3, true, false), 1e-4);
    expect_uvs("normalized UNSIGNED_BYTE", write_gltf("uv_u8.gltf", 5121, true, "VEC2", 3, true, false), 3e-3);
    expect_none("without TEXCOORD_0", write_gltf("uv_none.gltf", 5126, false, "VEC2", 3, false, false));
    expect_none("on one primitive of two", write_gltf("uv_half.gltf", 5126, false, "VEC2", 3, true, true));
    expect_error("UNSIGNED_SHORT not normalized", write_gltf("uv_bad_norm.gltf", 5123, false, "VEC2", 3, true, false),
                 "not normalized");
    expect_error("VEC3", write_gltf("uv_vec3.gltf", 5126, false, "VEC3", 3, true, false), "expected VEC2");
    expect_error("count 2 for 3 vertices", write_gltf("uv_count.gltf", 5126, false, "VEC2", 2, true, false),
                 "the POSITION count");
    return TEST_RESULT();
}

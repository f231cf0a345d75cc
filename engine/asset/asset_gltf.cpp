/* asset_gltf.cpp - the C++ shim behind fs_asset.h: glTF 2.0 meshes through tinygltf (parsing) and glm
 * (node transforms). The only C++ in the engine's asset path; every entry point catches everything,
 * so no exception crosses into C. tinygltf's implementation (and stb) live in Debian's .so: this file
 * includes <tiny_gltf.h> without TINYGLTF_IMPLEMENTATION or any STB_*_IMPLEMENTATION.
 */
#include "fs_asset.h"
#include "fs_io.h"
#include "asset_local.h"

#include <cerrno>
#include <cstdarg>
#include <cstdint>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>
#include <vector>

/* Both compile cleanly under -Wall -Wextra -Werror -Wshadow (checked, also outside system dirs), so no
 * diagnostic pragmas are needed around them. */
#include <tiny_gltf.h>
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace {

using asset::accessor_view;
using asset::fail;
using asset::view;

/* Images are irrelevant to meshes: accept them without decoding (and without failing on them). */
bool skip_image(tinygltf::Image *, const int, std::string *, std::string *, int, int, const unsigned char *, int,
                void *)
{
    return true;
}

const char *mode_name(int mode)
{
    switch (mode) {
    case TINYGLTF_MODE_POINTS: return "POINTS";
    case TINYGLTF_MODE_LINE: return "LINES";
    case TINYGLTF_MODE_LINE_LOOP: return "LINE_LOOP";
    case TINYGLTF_MODE_LINE_STRIP: return "LINE_STRIP";
    case TINYGLTF_MODE_TRIANGLES: return "TRIANGLES";
    case TINYGLTF_MODE_TRIANGLE_STRIP: return "TRIANGLE_STRIP";
    case TINYGLTF_MODE_TRIANGLE_FAN: return "TRIANGLE_FAN";
    default: return "unknown";
    }
}

struct builder {
    const tinygltf::Model &m;
    std::vector<double> verts; /* 3 per vertex */
    std::vector<int> tris;     /* 3 per triangle */
    std::vector<double> uvs;   /* 2 per vertex (TEXCOORD_0; zeros for a primitive without it) */
    bool all_uv = true;        /* every primitive so far had TEXCOORD_0 */

    void add_primitive(int mi, int pi, const glm::dmat4 &xf)
    {
        const tinygltf::Primitive &p = m.meshes[mi].primitives[pi];
        char what[160];
        std::snprintf(what, sizeof what, "mesh %d (\"%.40s\") primitive %d", mi, m.meshes[mi].name.c_str(), pi);
        int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
        if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN)
            fail(FS_ERR_VALUE, "%s: mode %s (%d), expected TRIANGLES (4), TRIANGLE_STRIP (5) or TRIANGLE_FAN (6)", what,
                 mode_name(mode), mode);
        auto it = p.attributes.find("POSITION");
        if (it == p.attributes.end()) fail(FS_ERR_VALUE, "%s: no POSITION attribute", what);
        char pwhat[200];
        std::snprintf(pwhat, sizeof pwhat, "%s POSITION", what);
        if (it->second >= 0 && (size_t)it->second < m.accessors.size()) {
            const tinygltf::Accessor &a = m.accessors[it->second];
            if (a.type != TINYGLTF_TYPE_VEC3 || a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
                fail(FS_ERR_VALUE, "%s: accessor %d has type %d / componentType %d, expected VEC3 (%d) of FLOAT (%d)",
                     pwhat, it->second, a.type, a.componentType, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT);
        }
        view pv = accessor_view(m, it->second, 12, pwhat);
        /* declared counts bounded before anything is sized by them */
        if (!pv.data && pv.count > FS_ASSET_MAX_ZERO_ELEMENTS)
            fail(FS_ERR_LIMIT, "%s: accessor %d declares %zu vertices with no bufferView (all zeros), over "
                               "FS_ASSET_MAX_ZERO_ELEMENTS (%d)",
                 pwhat, it->second, pv.count, FS_ASSET_MAX_ZERO_ELEMENTS);
        if (pv.count > (size_t)FS_ASSET_MAX_VERTICES - verts.size() / 3)
            fail(FS_ERR_LIMIT, "%s: %zu vertices bring the mesh over FS_ASSET_MAX_VERTICES (%d)", pwhat, pv.count,
                 FS_ASSET_MAX_VERTICES);

        char iwhat[200];
        std::snprintf(iwhat, sizeof iwhat, "%s indices", what);
        std::vector<uint32_t> tri = asset::primitive_triangles(m, p, mode, pv.count, iwhat);

        size_t base = verts.size() / 3;
        for (size_t i = 0; i < pv.count; i++) {
            float f[3] = { 0, 0, 0 };
            if (pv.data) std::memcpy(f, pv.data + i * pv.stride, sizeof f);
            if (!std::isfinite(f[0]) || !std::isfinite(f[1]) || !std::isfinite(f[2]))
                fail(FS_ERR_VALUE, "%s: vertex %zu is (%g, %g, %g), expected finite", pwhat, i, f[0], f[1], f[2]);
            glm::dvec4 q = xf * glm::dvec4(f[0], f[1], f[2], 1.0);
            verts.push_back(q.x);
            verts.push_back(q.y);
            verts.push_back(q.z);
        }

        /* TEXCOORD_0: FLOAT, or normalized UNSIGNED_BYTE / UNSIGNED_SHORT (glTF 2.0 3.7.2.1), one per vertex */
        auto ut = p.attributes.find("TEXCOORD_0");
        if (ut == p.attributes.end()) {
            all_uv = false;
            uvs.insert(uvs.end(), 2 * pv.count, 0.0);
        } else {
            char uwhat[200];
            std::snprintf(uwhat, sizeof uwhat, "%s TEXCOORD_0", what);
            size_t cs = 0;
            if (ut->second >= 0 && (size_t)ut->second < m.accessors.size()) {
                const tinygltf::Accessor &a = m.accessors[ut->second];
                cs = a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT            ? 4
                     : a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 2
                     : a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE  ? 1
                                                                                 : 0;
                if (a.type != TINYGLTF_TYPE_VEC2 || cs == 0 || (cs < 4 && !a.normalized))
                    fail(FS_ERR_VALUE, "%s: accessor %d has type %d / componentType %d%s, expected VEC2 (%d) of FLOAT, or of "
                                       "normalized UNSIGNED_BYTE / UNSIGNED_SHORT",
                         uwhat, ut->second, a.type, a.componentType,
                         cs < 4 && cs > 0 && !a.normalized ? " (not normalized)" : "", TINYGLTF_TYPE_VEC2);
            }
            view uv = accessor_view(m, ut->second, 2 * (cs ? cs : 4), uwhat);
            if (uv.count != pv.count)
                fail(FS_ERR_VALUE, "%s: accessor %d has %zu elements, expected %zu (the POSITION count)", uwhat, ut->second,
                     uv.count, pv.count);
            for (size_t i = 0; i < uv.count; i++) {
                double q[2] = { 0, 0 };
                if (uv.data) {
                    const unsigned char *e = uv.data + i * uv.stride;
                    for (int k = 0; k < 2; k++) {
                        if (cs == 4) {
                            float f;
                            std::memcpy(&f, e + 4 * k, 4);
                            q[k] = f;
                        } else if (cs == 2) q[k] = (double)(e[2 * k] | e[2 * k + 1] << 8) / 65535.0;
                        else q[k] = (double)e[k] / 255.0;
                    }
                }
                if (!std::isfinite(q[0]) || !std::isfinite(q[1]))
                    fail(FS_ERR_VALUE, "%s: element %zu is not finite", uwhat, i);
                uvs.push_back(q[0]);
                uvs.push_back(q[1]);
            }
        }

        size_t ntri = tri.size() / 3;
        if (ntri > (size_t)FS_ASSET_MAX_TRIANGLES - tris.size() / 3)
            fail(FS_ERR_LIMIT, "%s: %zu triangles bring the mesh over FS_ASSET_MAX_TRIANGLES (%d)", what, ntri,
                 FS_ASSET_MAX_TRIANGLES);
        for (uint32_t k : tri) tris.push_back((int)(base + k));
    }

    void add_mesh(int mi, const glm::dmat4 &xf)
    {
        if (mi < 0 || (size_t)mi >= m.meshes.size())
            fail(FS_ERR_VALUE, "mesh index %d, expected 0..%zu", mi, m.meshes.size() - 1);
        for (size_t pi = 0; pi < m.meshes[mi].primitives.size(); pi++) add_primitive(mi, (int)pi, xf);
    }
};

glm::dmat4 local_matrix(const tinygltf::Node &n, int ni)
{
    if (!n.matrix.empty()) {
        if (n.matrix.size() != 16) fail(FS_ERR_VALUE, "node %d: matrix has %zu numbers, expected 16", ni, n.matrix.size());
        for (double x : n.matrix)
            if (!std::isfinite(x)) fail(FS_ERR_VALUE, "node %d: matrix has a non-finite entry", ni);
        return glm::make_mat4(n.matrix.data()); /* both column-major */
    }
    glm::dmat4 t(1.0), r(1.0), s(1.0);
    if (!n.translation.empty()) {
        if (n.translation.size() != 3) fail(FS_ERR_VALUE, "node %d: translation has %zu numbers, expected 3", ni, n.translation.size());
        t = glm::translate(glm::dmat4(1.0), glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
    }
    if (!n.rotation.empty()) {
        if (n.rotation.size() != 4) fail(FS_ERR_VALUE, "node %d: rotation has %zu numbers, expected 4 (x, y, z, w)", ni, n.rotation.size());
        glm::dquat q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]); /* glm: (w, x, y, z) */
        double len = glm::length(q);
        if (!(len > 1e-12) || !std::isfinite(len)) fail(FS_ERR_VALUE, "node %d: rotation quaternion has length %g, expected 1", ni, len);
        r = glm::mat4_cast(q / len);
    }
    if (!n.scale.empty()) {
        if (n.scale.size() != 3) fail(FS_ERR_VALUE, "node %d: scale has %zu numbers, expected 3", ni, n.scale.size());
        s = glm::scale(glm::dmat4(1.0), glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
    }
    glm::dmat4 out = t * r * s;
    for (int c = 0; c < 4; c++)
        for (int k = 0; k < 4; k++)
            if (!std::isfinite(out[c][k])) fail(FS_ERR_VALUE, "node %d: TRS has a non-finite entry", ni);
    return out;
}

void load_model(const tinygltf::Model &m, builder &b)
{
    if (m.scenes.empty()) { /* no scene: nothing says how to place the meshes, take them as they are */
        for (size_t mi = 0; mi < m.meshes.size(); mi++) b.add_mesh((int)mi, glm::dmat4(1.0));
        return;
    }
    int si = m.defaultScene >= 0 ? m.defaultScene : 0;
    if ((size_t)si >= m.scenes.size()) fail(FS_ERR_VALUE, "default scene %d, the file has %zu", si, m.scenes.size());
    /* Iterative walk (no recursion depth to exhaust); glTF nodes form disjoint trees, so a node seen twice
     * means a cycle or a shared child: refuse both. */
    std::vector<char> seen(m.nodes.size(), 0);
    struct item {
        int node;
        glm::dmat4 parent;
    };
    std::vector<item> stack;
    for (auto it = m.scenes[si].nodes.rbegin(); it != m.scenes[si].nodes.rend(); ++it) stack.push_back({ *it, glm::dmat4(1.0) });
    while (!stack.empty()) {
        item cur = stack.back();
        stack.pop_back();
        if (cur.node < 0 || (size_t)cur.node >= m.nodes.size())
            fail(FS_ERR_VALUE, "scene %d: node index %d, the file has %zu nodes", si, cur.node, m.nodes.size());
        if (seen[cur.node]) fail(FS_ERR_VALUE, "scene %d: node %d is reached twice (a cycle or two parents)", si, cur.node);
        seen[cur.node] = 1;
        const tinygltf::Node &n = m.nodes[cur.node];
        glm::dmat4 xf = cur.parent * local_matrix(n, cur.node);
        if (n.mesh >= 0) b.add_mesh(n.mesh, xf);
        for (auto it = n.children.rbegin(); it != n.children.rend(); ++it) stack.push_back({ *it, xf });
    }
}

void load(const char *path, const char *root, fs_mesh_data *out)
{
    tinygltf::Model model;
    std::string msg;
    const asset::load_opts o = { "the glTF file", "a glTF buffer file", "a buffer URI", skip_image };
    fs_status st = asset::load_model(path, root, o, &model, &msg);
    if (st != FS_OK) fail(st, "%s", msg.c_str());

    builder b{ model, {}, {}, {}, true };
    load_model(model, b);
    if (b.tris.empty())
        fail(FS_ERR_VALUE, "no triangles: expected at least one triangle primitive in the default scene, found %zu "
                           "mesh(es), %zu node(s)",
             model.meshes.size(), model.nodes.size());

    size_t nv = b.verts.size() / 3, nt = b.tris.size() / 3;
    void *v = std::malloc(nv * sizeof(double[3]));
    void *t = std::malloc(nt * sizeof(int[3]));
    if (!v || !t) {
        std::free(v);
        std::free(t);
        fail(FS_ERR_NOMEM, "out of memory for %zu vertices and %zu triangles", nv, nt);
    }
    std::memcpy(v, b.verts.data(), nv * sizeof(double[3]));
    std::memcpy(t, b.tris.data(), nt * sizeof(int[3]));
    if (b.all_uv && b.uvs.size() == 2 * nv) {
        void *u = std::malloc(nv * sizeof(double[2]));
        if (!u) {
            std::free(v);
            std::free(t);
            fail(FS_ERR_NOMEM, "out of memory for %zu texture coordinates", nv);
        }
        std::memcpy(u, b.uvs.data(), nv * sizeof(double[2]));
        out->uvs = static_cast<double(*)[2]>(u);
    }
    out->nverts = (int)nv;
    out->verts = static_cast<double(*)[3]>(v);
    out->ntris = (int)nt;
    out->tris = static_cast<int(*)[3]>(t);
}

} // namespace

extern "C" fs_status fs_asset_load_gltf(const char *path, fs_mesh_data *out, fs_error *err)
{
    return fs_asset_load_gltf_in(path, nullptr, out, err);
}

extern "C" fs_status fs_asset_load_gltf_in(const char *path, const char *content_root, fs_mesh_data *out, fs_error *err)
{
    fs_status st = FS_ERR_INTERNAL;
    try {
        if (err) {
            std::memset(err, 0, sizeof *err);
            std::snprintf(err->file, sizeof err->file, "%s", path ? path : "");
        }
        if (!out) return fs_error_set(err, FS_ERR_INTERNAL, "fs_asset_load_gltf: out is NULL");
        std::memset(out, 0, sizeof *out);
        if (!path) return fs_error_set(err, FS_ERR_IO, "fs_asset_load_gltf: path is NULL");
        load(path, content_root, out);
        return FS_OK;
    } catch (const asset::failure &f) {
        st = fs_error_set(err, f.status, "%s", f.msg.c_str());
    } catch (const std::bad_alloc &) {
        st = fs_error_set(err, FS_ERR_NOMEM, "out of memory loading glTF");
    } catch (const std::exception &e) {
        st = fs_error_set(err, FS_ERR_INTERNAL, "tinygltf threw: %.600s", e.what());
    } catch (...) {
        st = fs_error_set(err, FS_ERR_INTERNAL, "unknown C++ exception loading glTF");
    }
    if (out) fs_mesh_data_free(out); /* load() only fills *out at its very end, but stay safe */
    return st;
}

extern "C" void fs_mesh_data_free(fs_mesh_data *m)
{
    if (!m) return;
    std::free(m->verts);
    std::free(m->tris);
    std::free(m->uvs);
    std::memset(m, 0, sizeof *m);
}

extern "C" void fs_mesh_data_bounds(const fs_mesh_data *m, double lo[3], double hi[3])
{
    for (int k = 0; k < 3; k++) lo[k] = hi[k] = 0.0;
    if (!m || m->nverts <= 0) return;
    for (int k = 0; k < 3; k++) lo[k] = hi[k] = m->verts[0][k];
    for (int i = 1; i < m->nverts; i++)
        for (int k = 0; k < 3; k++) {
            if (m->verts[i][k] < lo[k]) lo[k] = m->verts[i][k];
            if (m->verts[i][k] > hi[k]) hi[k] = m->verts[i][k];
        }
}

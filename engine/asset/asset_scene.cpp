/* asset_scene.cpp - the C++ shim behind fs_asset_load_scene (fs_asset.h): a glTF scene node by node for
 * the level importer (engine/import). Parsing is tinygltf's; the file rules (bounded reads, buffer and
 * image URIs inside the content root) are engine/io's, through the same callbacks the mesh loader
 * (asset_gltf.cpp) uses, and so are the accessor and index readers (asset_local.h). Every entry point catches everything: no C++
 * exception crosses into C.
 */
#include "fs_asset.h"
#include "fs_io.h"
#include "asset_local.h"

#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>
#include <vector>

#include <tiny_gltf.h>
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace {

struct scene_failure {
    fs_status status;
    std::string path; /* a JSON path into the glTF file, or "" */
    std::string msg;
};

[[noreturn]] void sfail(fs_status st, const std::string &jpath, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
[[noreturn]] void sfail(fs_status st, const std::string &jpath, const char *fmt, ...)
{
    char buf[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    throw scene_failure{ st, jpath, buf };
}

std::string npath(int ni) { return "$.nodes[" + std::to_string(ni) + "]"; }

/* Images are kept encoded, as the file holds them: the importer writes them out as they are. */
bool keep_image(tinygltf::Image *img, const int, std::string *, std::string *, int, int, const unsigned char *bytes,
                int size, void *)
{
    if (size > 0) img->image.assign(bytes, bytes + size);
    img->as_is = true;
    return true;
}

using asset::view;

/* The shared readers (asset_load.cpp) fail without a JSON path; here each failure gets one. */
template <class F>
auto at_path(const std::string &jp, F f) -> decltype(f())
{
    try {
        return f();
    } catch (const asset::failure &e) {
        throw scene_failure{ e.status, jp, e.msg };
    }
}

view accessor(const tinygltf::Model &m, int ai, int type, int ctype, size_t elem, const std::string &jp, const char *what)
{
    if (ai >= 0 && (size_t)ai < m.accessors.size()) {
        const tinygltf::Accessor &a = m.accessors[ai];
        if (type >= 0 && (a.type != type || a.componentType != ctype))
            sfail(FS_ERR_VALUE, jp, "%s: accessor %d has type %d / componentType %d, expected %d / %d", what, ai, a.type,
                  a.componentType, type, ctype);
        if (a.count > (size_t)FS_ASSET_MAX_VERTICES * 3)
            sfail(FS_ERR_LIMIT, jp, "%s: accessor %d declares %zu elements, over 3 x FS_ASSET_MAX_VERTICES", what, ai,
                  a.count);
    }
    view v = at_path(jp, [&] { return asset::accessor_view(m, ai, elem, what); });
    if (!v.data && v.count > FS_ASSET_MAX_ZERO_ELEMENTS)
        sfail(FS_ERR_LIMIT, jp, "%s: accessor %d: %zu elements without a bufferView, over FS_ASSET_MAX_ZERO_ELEMENTS",
              what, ai, v.count);
    return v;
}

glm::dmat4 local_matrix(const tinygltf::Node &n, int ni)
{
    const std::string jp = npath(ni);
    if (!n.matrix.empty()) {
        if (n.matrix.size() != 16) sfail(FS_ERR_VALUE, jp + ".matrix", "expected 16 numbers, found %zu", n.matrix.size());
        for (double x : n.matrix)
            if (!std::isfinite(x)) sfail(FS_ERR_VALUE, jp + ".matrix", "expected finite numbers");
        return glm::make_mat4(n.matrix.data());
    }
    glm::dmat4 t(1.0), r(1.0), s(1.0);
    if (!n.translation.empty()) {
        if (n.translation.size() != 3) sfail(FS_ERR_VALUE, jp + ".translation", "expected 3 numbers, found %zu", n.translation.size());
        t = glm::translate(glm::dmat4(1.0), glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
    }
    if (!n.rotation.empty()) {
        if (n.rotation.size() != 4) sfail(FS_ERR_VALUE, jp + ".rotation", "expected 4 numbers (x, y, z, w), found %zu", n.rotation.size());
        glm::dquat q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
        double len = glm::length(q);
        if (!(len > 1e-12) || !std::isfinite(len)) sfail(FS_ERR_VALUE, jp + ".rotation", "quaternion of length %g, expected 1", len);
        r = glm::mat4_cast(q / len);
    }
    if (!n.scale.empty()) {
        if (n.scale.size() != 3) sfail(FS_ERR_VALUE, jp + ".scale", "expected 3 numbers, found %zu", n.scale.size());
        s = glm::scale(glm::dmat4(1.0), glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
    }
    glm::dmat4 out = t * r * s;
    for (int c = 0; c < 4; c++)
        for (int k = 0; k < 4; k++)
            if (!std::isfinite(out[c][k])) sfail(FS_ERR_VALUE, jp, "the transform has a non-finite entry");
    return out;
}

void copy_name(char *dst, size_t cap, const std::string &s)
{
    std::snprintf(dst, cap, "%.*s", (int)(cap - 1), s.c_str());
}

template <class T>
T *c_array(const std::vector<T> &v)
{
    if (v.empty()) return nullptr;
    T *p = static_cast<T *>(std::malloc(v.size() * sizeof(T)));
    if (!p) throw std::bad_alloc();
    std::memcpy(p, v.data(), v.size() * sizeof(T));
    return p;
}

/* A float32 as the shortest decimal that reads back to it: 2.4f is 2.4, not 2.4000000953674316, so
 * what a modeller typed survives into the level (and door corners typed alike stay alike). */
double shortest(float f)
{
    char buf[32];
    for (int prec = 6; prec <= 9; prec++) {
        std::snprintf(buf, sizeof buf, "%.*g", prec, (double)f);
        double d = std::strtod(buf, nullptr);
        if ((float)d == f) return d;
    }
    return (double)f;
}

struct loaded_prim {
    int node, material;
    std::vector<double> pos;
    std::vector<float> uv;
    std::vector<int> tris;
};

void add_prims(const tinygltf::Model &m, int ni, int gi, int mi, const glm::dmat4 &xf, std::vector<loaded_prim> &out)
{
    const std::string jp = "$.meshes[" + std::to_string(mi) + "]";
    if (mi < 0 || (size_t)mi >= m.meshes.size())
        sfail(FS_ERR_VALUE, npath(gi) + ".mesh", "mesh %d, the file has %zu", mi, m.meshes.size());
    size_t total = 0;
    for (size_t pi = 0; pi < m.meshes[mi].primitives.size(); pi++) {
        const tinygltf::Primitive &p = m.meshes[mi].primitives[pi];
        const std::string pp = jp + ".primitives[" + std::to_string(pi) + "]";
        int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
        if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN)
            sfail(FS_ERR_VALUE, pp + ".mode", "mode %d, expected TRIANGLES (4), TRIANGLE_STRIP (5) or TRIANGLE_FAN (6)", mode);
        auto it = p.attributes.find("POSITION");
        if (it == p.attributes.end()) sfail(FS_ERR_VALUE, pp + ".attributes", "no POSITION attribute");
        view pv = accessor(m, it->second, TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT, 12, pp + ".attributes.POSITION", "POSITION");
        total += pv.count;
        if (total > (size_t)FS_ASSET_MAX_VERTICES)
            sfail(FS_ERR_LIMIT, pp, "over FS_ASSET_MAX_VERTICES (%d) vertices in one mesh", FS_ASSET_MAX_VERTICES);
        loaded_prim lp;
        lp.node = ni;
        lp.material = p.material;
        if (p.material >= 0 && (size_t)p.material >= m.materials.size())
            sfail(FS_ERR_VALUE, pp + ".material", "material %d, the file has %zu", p.material, m.materials.size());
        for (size_t i = 0; i < pv.count; i++) {
            float f[3] = { 0, 0, 0 };
            if (pv.data) std::memcpy(f, pv.data + i * pv.stride, sizeof f);
            if (!std::isfinite(f[0]) || !std::isfinite(f[1]) || !std::isfinite(f[2]))
                sfail(FS_ERR_VALUE, pp + ".attributes.POSITION", "vertex %zu is not finite", i);
            glm::dvec4 q = xf * glm::dvec4(shortest(f[0]), shortest(f[1]), shortest(f[2]), 1.0);
            lp.pos.insert(lp.pos.end(), { q.x, q.y, q.z });
        }
        auto ut = p.attributes.find("TEXCOORD_0");
        if (ut != p.attributes.end()) {
            view uv = accessor(m, ut->second, TINYGLTF_TYPE_VEC2, TINYGLTF_COMPONENT_TYPE_FLOAT, 8,
                               pp + ".attributes.TEXCOORD_0", "TEXCOORD_0 (only FLOAT is read)");
            if (uv.count != pv.count)
                sfail(FS_ERR_VALUE, pp + ".attributes.TEXCOORD_0", "%zu texture coordinates for %zu positions", uv.count, pv.count);
            for (size_t i = 0; i < uv.count; i++) {
                float f[2] = { 0, 0 };
                if (uv.data) std::memcpy(f, uv.data + i * uv.stride, sizeof f);
                if (!std::isfinite(f[0]) || !std::isfinite(f[1]))
                    sfail(FS_ERR_VALUE, pp + ".attributes.TEXCOORD_0", "coordinate %zu is not finite", i);
                lp.uv.insert(lp.uv.end(), { f[0], f[1] });
            }
        }
        std::vector<uint32_t> tri =
            at_path(pp + ".indices", [&] { return asset::primitive_triangles(m, p, mode, pv.count, "indices"); });
        lp.tris.assign(tri.begin(), tri.end());
        out.push_back(std::move(lp));
    }
}

void read_extras(const tinygltf::Node &n, int ni, fs_scene_node &sn)
{
    if (!n.extras.IsObject()) return;
    const std::string jp = npath(ni) + ".extras";
    if (n.extras.Has("turn")) {
        const tinygltf::Value &v = n.extras.Get("turn");
        if (!v.IsNumber() || !std::isfinite(v.GetNumberAsDouble()))
            sfail(FS_ERR_VALUE, jp + ".turn", "node \"%.60s\": expected a number of degrees", n.name.c_str());
        sn.has_turn = true;
        sn.turn = v.GetNumberAsDouble();
    }
    if (n.extras.Has("mirror")) {
        const tinygltf::Value &v = n.extras.Get("mirror");
        /* Blender writes a boolean custom property as 0 / 1 */
        if (v.IsBool()) sn.mirror = v.Get<bool>();
        else if (v.IsInt() && (v.Get<int>() == 0 || v.Get<int>() == 1)) sn.mirror = v.Get<int>() == 1;
        else sfail(FS_ERR_VALUE, jp + ".mirror", "node \"%.60s\": expected true, false, 0 or 1", n.name.c_str());
        sn.has_mirror = true;
    }
}

void load(const char *path, const char *root, fs_scene *out)
{
    tinygltf::Model m;
    std::string msg;
    const asset::load_opts o = { "the glTF scene", "a file named by the glTF scene", "a URI", keep_image };
    fs_status st = asset::load_model(path, root, o, &m, &msg);
    if (st != FS_OK) sfail(st, "", "%s", msg.c_str());

    std::vector<fs_scene_node> nodes;
    std::vector<loaded_prim> prims;
    if (m.scenes.empty()) sfail(FS_ERR_VALUE, "$.scenes", "no scene: expected a scene whose nodes are the rooms");
    int si = m.defaultScene >= 0 ? m.defaultScene : 0;
    if ((size_t)si >= m.scenes.size()) sfail(FS_ERR_VALUE, "$.scene", "scene %d, the file has %zu", si, m.scenes.size());
    std::vector<char> seen(m.nodes.size(), 0);
    struct item {
        int node, parent;
        glm::dmat4 xf;
    };
    std::vector<item> stack;
    const std::vector<int> &roots = m.scenes[si].nodes;
    for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({ *it, -1, glm::dmat4(1.0) });
    while (!stack.empty()) {
        item cur = stack.back();
        stack.pop_back();
        if (cur.node < 0 || (size_t)cur.node >= m.nodes.size())
            sfail(FS_ERR_VALUE, "$.scenes[" + std::to_string(si) + "]", "node index %d, the file has %zu nodes", cur.node,
                  m.nodes.size());
        if (seen[cur.node]) sfail(FS_ERR_VALUE, npath(cur.node), "reached twice (a cycle or two parents)");
        seen[cur.node] = 1;
        const tinygltf::Node &n = m.nodes[cur.node];
        glm::dmat4 xf = cur.xf * local_matrix(n, cur.node);
        fs_scene_node sn;
        std::memset(&sn, 0, sizeof sn);
        copy_name(sn.name, sizeof sn.name, n.name);
        sn.gltf_index = cur.node;
        sn.parent = cur.parent;
        for (int r = 0; r < 4; r++)
            for (int k = 0; k < 4; k++) sn.xform[r][k] = xf[k][r]; /* glm is column-major */
        sn.gltf_mesh = n.mesh;
        sn.camera = -1;
        sn.light = -1;
        sn.first_prim = (int)prims.size();
        if (n.mesh >= 0) add_prims(m, (int)nodes.size(), cur.node, n.mesh, xf, prims);
        sn.nprims = (int)prims.size() - sn.first_prim;
        if (n.camera >= 0) {
            if ((size_t)n.camera >= m.cameras.size())
                sfail(FS_ERR_VALUE, npath(cur.node) + ".camera", "camera %d, the file has %zu", n.camera, m.cameras.size());
            const tinygltf::Camera &cam = m.cameras[n.camera];
            sn.camera = n.camera;
            sn.camera_perspective = cam.type == "perspective";
            sn.camera_yfov_deg = cam.perspective.yfov * 180.0 / M_PI;
        }
        auto ext = n.extensions.find("KHR_lights_punctual");
        if (ext != n.extensions.end() && ext->second.IsObject() && ext->second.Has("light")) {
            const tinygltf::Value &v = ext->second.Get("light");
            if (!v.IsInt() || v.Get<int>() < 0 || (size_t)v.Get<int>() >= m.lights.size())
                sfail(FS_ERR_VALUE, npath(cur.node) + ".extensions.KHR_lights_punctual.light",
                      "expected a light index 0..%d", (int)m.lights.size() - 1);
            sn.light = v.Get<int>();
        }
        read_extras(n, cur.node, sn);
        int me = (int)nodes.size();
        nodes.push_back(sn);
        for (auto it = n.children.rbegin(); it != n.children.rend(); ++it) stack.push_back({ *it, me, xf });
    }

    std::vector<fs_scene_material> mats;
    for (size_t i = 0; i < m.materials.size(); i++) {
        const tinygltf::Material &t = m.materials[i];
        const std::string jp = "$.materials[" + std::to_string(i) + "]";
        fs_scene_material sm;
        std::memset(&sm, 0, sizeof sm);
        copy_name(sm.name, sizeof sm.name, t.name);
        const std::vector<double> &bc = t.pbrMetallicRoughness.baseColorFactor;
        if (bc.size() != 4) sfail(FS_ERR_VALUE, jp + ".pbrMetallicRoughness.baseColorFactor", "expected 4 numbers, found %zu", bc.size());
        for (int k = 0; k < 4; k++) {
            if (!(bc[k] >= 0.0 && bc[k] <= 1.0))
                sfail(FS_ERR_VALUE, jp + ".pbrMetallicRoughness.baseColorFactor", "component %d is %g, expected [0, 1]", k, bc[k]);
            sm.base_color[k] = (float)bc[k];
        }
        double mf = t.pbrMetallicRoughness.metallicFactor, rf = t.pbrMetallicRoughness.roughnessFactor;
        if (!(mf >= 0 && mf <= 1)) sfail(FS_ERR_VALUE, jp + ".pbrMetallicRoughness.metallicFactor", "%g, expected [0, 1]", mf);
        if (!(rf >= 0 && rf <= 1)) sfail(FS_ERR_VALUE, jp + ".pbrMetallicRoughness.roughnessFactor", "%g, expected [0, 1]", rf);
        sm.metallic = (float)mf;
        sm.roughness = (float)rf;
        for (size_t k = 0; k < 3 && k < t.emissiveFactor.size(); k++) {
            if (!(t.emissiveFactor[k] >= 0 && std::isfinite(t.emissiveFactor[k])))
                sfail(FS_ERR_VALUE, jp + ".emissiveFactor", "expected finite numbers >= 0");
            sm.emissive[k] = (float)t.emissiveFactor[k];
        }
        sm.alpha_blend = t.alphaMode == "BLEND";
        sm.base_texture_image = -1;
        int ti = t.pbrMetallicRoughness.baseColorTexture.index;
        if (ti >= 0) {
            if ((size_t)ti >= m.textures.size())
                sfail(FS_ERR_VALUE, jp + ".pbrMetallicRoughness.baseColorTexture.index", "texture %d, the file has %zu", ti,
                      m.textures.size());
            const tinygltf::Texture &tx = m.textures[ti];
            if (tx.source < 0 || (size_t)tx.source >= m.images.size())
                sfail(FS_ERR_VALUE, "$.textures[" + std::to_string(ti) + "].source", "image %d, the file has %zu", tx.source,
                      m.images.size());
            sm.base_texture_image = tx.source;
            sm.base_texcoord = t.pbrMetallicRoughness.baseColorTexture.texCoord;
            if (tx.sampler >= 0 && (size_t)tx.sampler < m.samplers.size()) {
                const tinygltf::Sampler &sa = m.samplers[tx.sampler];
                sm.base_texture_clamp = sa.wrapS == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE &&
                                        sa.wrapT == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
            }
        }
        mats.push_back(sm);
    }
    std::vector<fs_scene_light> lights;
    for (size_t i = 0; i < m.lights.size(); i++) {
        const tinygltf::Light &l = m.lights[i];
        fs_scene_light sl;
        std::memset(&sl, 0, sizeof sl);
        copy_name(sl.name, sizeof sl.name, l.name);
        copy_name(sl.type, sizeof sl.type, l.type);
        sl.color[0] = sl.color[1] = sl.color[2] = 1.0f;
        for (size_t k = 0; k < 3 && k < l.color.size(); k++) sl.color[k] = (float)l.color[k];
        sl.intensity = (float)l.intensity;
        sl.range = (float)l.range;
        lights.push_back(sl);
    }
    std::vector<fs_scene_image> imgs;
    for (size_t i = 0; i < m.images.size(); i++) {
        const tinygltf::Image &im = m.images[i];
        fs_scene_image si2;
        std::memset(&si2, 0, sizeof si2);
        copy_name(si2.uri, sizeof si2.uri, im.uri);
        copy_name(si2.mime, sizeof si2.mime, im.mimeType);
        imgs.push_back(si2);
    }

    /* Into C arrays; nothing is written to *out until everything has been allocated. */
    fs_scene s;
    std::memset(&s, 0, sizeof s);
    try {
        s.nodes = c_array(nodes);
        s.nnodes = (int)nodes.size();
        s.materials = c_array(mats);
        s.nmaterials = (int)mats.size();
        s.lights = c_array(lights);
        s.nlights = (int)lights.size();
        s.images = c_array(imgs);
        s.nimages = (int)imgs.size();
        for (size_t i = 0; i < imgs.size(); i++) {
            const std::vector<unsigned char> &b = m.images[i].image;
            if (b.empty()) continue;
            s.images[i].bytes = static_cast<unsigned char *>(std::malloc(b.size()));
            if (!s.images[i].bytes) throw std::bad_alloc();
            std::memcpy(s.images[i].bytes, b.data(), b.size());
            s.images[i].len = b.size();
        }
        s.prims = static_cast<fs_scene_prim *>(std::calloc(prims.size() ? prims.size() : 1, sizeof(fs_scene_prim)));
        if (!s.prims) throw std::bad_alloc();
        s.nprims = (int)prims.size();
        for (size_t i = 0; i < prims.size(); i++) {
            fs_scene_prim &p = s.prims[i];
            p.node = prims[i].node;
            p.material = prims[i].material;
            p.nverts = (int)(prims[i].pos.size() / 3);
            p.ntris = (int)(prims[i].tris.size() / 3);
            p.pos = reinterpret_cast<double(*)[3]>(c_array(prims[i].pos));
            p.uv = reinterpret_cast<float(*)[2]>(c_array(prims[i].uv));
            p.tris = reinterpret_cast<int(*)[3]>(c_array(prims[i].tris));
        }
    } catch (...) {
        fs_scene_free(&s);
        throw;
    }
    *out = s;
}

} // namespace

extern "C" fs_status fs_asset_load_scene(const char *path, const char *content_root, fs_scene *out, fs_error *err)
{
    fs_status st = FS_ERR_INTERNAL;
    if (err) {
        std::memset(err, 0, sizeof *err);
        std::snprintf(err->file, sizeof err->file, "%s", path ? path : "");
    }
    if (!out) return fs_error_set(err, FS_ERR_INTERNAL, "fs_asset_load_scene: out is NULL");
    std::memset(out, 0, sizeof *out);
    if (!path) return fs_error_set(err, FS_ERR_IO, "fs_asset_load_scene: path is NULL");
    try {
        load(path, content_root, out);
        return FS_OK;
    } catch (const scene_failure &f) {
        st = fs_error_set(err, f.status, "%s", f.msg.c_str());
        if (err) std::snprintf(err->path, sizeof err->path, "%s", f.path.c_str());
    } catch (const std::bad_alloc &) {
        st = fs_error_set(err, FS_ERR_NOMEM, "out of memory loading the glTF scene");
    } catch (const std::exception &ex) {
        st = fs_error_set(err, FS_ERR_INTERNAL, "tinygltf threw: %.600s", ex.what());
    } catch (...) {
        st = fs_error_set(err, FS_ERR_INTERNAL, "unknown C++ exception loading the glTF scene");
    }
    return st;
}

extern "C" void fs_scene_free(fs_scene *s)
{
    if (!s) return;
    for (int i = 0; i < s->nprims && s->prims; i++) {
        std::free(s->prims[i].pos);
        std::free(s->prims[i].uv);
        std::free(s->prims[i].tris);
    }
    for (int i = 0; i < s->nimages && s->images; i++) std::free(s->images[i].bytes);
    std::free(s->prims);
    std::free(s->nodes);
    std::free(s->materials);
    std::free(s->lights);
    std::free(s->images);
    std::memset(s, 0, sizeof *s);
}

/* asset_local.h - private to engine/asset (C++ only): what the mesh loader (asset_gltf.cpp) and the
 * scene importer (asset_scene.cpp) both need from tinygltf's file side. External buffers and images
 * reach tinygltf only through these callbacks: a URI resolves against the glTF file's folder and must
 * stay inside the content root (fs_io_resolve); the current directory, which tinygltf also searches,
 * never matches (docs/hardening.md). */
#pragma once

#include "fs_asset.h"
#include "fs_io.h"

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <tiny_gltf.h>

namespace asset {

/* A failure inside the shims, thrown and turned into an fs_error at the C boundary (each entry point
 * catches everything). The importer adds a JSON path to it. */
struct failure {
    fs_status status;
    std::string msg;
};

[[noreturn]] void fail(fs_status st, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

inline uint32_t le32(const unsigned char *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

struct fs_ctx {
    std::string base;            /* the glTF file's folder, with a trailing '/' */
    std::string root;            /* canonical content root */
    std::string refused;         /* the last refusal, for the error message */
    const char *what = "a file"; /* what a read file is, for fs_io's messages ("a glTF buffer file") */
};

inline bool resolve(const std::string &p, fs_ctx *c, char out[FS_IO_PATH_MAX])
{
    if (p.compare(0, c->base.size(), c->base) != 0) return false; /* another search folder (the cwd) */
    std::string rel = p.substr(c->base.size());
    fs_error e;
    std::memset(&e, 0, sizeof e);
    if (fs_io_resolve(c->root.c_str(), c->base.c_str(), rel.c_str(), out, &e) != FS_OK) {
        c->refused = e.msg;
        return false;
    }
    return true;
}

inline bool cb_exists(const std::string &p, void *u)
{
    char out[FS_IO_PATH_MAX];
    return resolve(p, static_cast<fs_ctx *>(u), out);
}

inline std::string cb_expand(const std::string &p, void *) { return p; } /* no '~' or $VAR expansion */

inline bool cb_read(std::vector<unsigned char> *out, std::string *terr, const std::string &p, void *u)
{
    fs_ctx *c = static_cast<fs_ctx *>(u);
    char real[FS_IO_PATH_MAX];
    if (!resolve(p, c, real)) {
        if (terr) *terr += c->refused.empty() ? "file not found\n" : c->refused + "\n";
        return false;
    }
    char *data = nullptr;
    size_t len = 0;
    fs_error e;
    std::memset(&e, 0, sizeof e);
    if (fs_io_read_file(real, FS_ASSET_MAX_FILE_BYTES, c->what, &data, &len, &e) != FS_OK) {
        c->refused = e.msg;
        if (terr) *terr += c->refused + "\n";
        return false;
    }
    try {
        out->assign(data, data + len);
    } catch (...) {
        std::free(data);
        throw;
    }
    std::free(data);
    return true;
}

inline bool cb_write(std::string *, const std::string &, const std::vector<unsigned char> &, void *) { return false; }

/* tinygltf parses JSON recursively (nlohmann::json): 20,000 nested '[' overflow the stack before it
 * reports anything. Counted here first, outside strings: the byte offset where the nesting passes
 * FS_ASSET_MAX_JSON_DEPTH, or n when it never does. */
inline size_t json_too_deep_at(const unsigned char *p, size_t n)
{
    int depth = 0;
    bool in_str = false;
    for (size_t i = 0; i < n; i++) {
        unsigned char ch = p[i];
        if (in_str) {
            if (ch == '\\') i++;
            else if (ch == '"') in_str = false;
        } else if (ch == '"') {
            in_str = true;
        } else if (ch == '{' || ch == '[') {
            if (++depth > FS_ASSET_MAX_JSON_DEPTH) return i;
        } else if (ch == '}' || ch == ']') {
            depth--;
        }
    }
    return n;
}

/* What load_model says about the files it reads, and how it treats images. */
struct load_opts {
    const char *what_file;       /* the glTF file itself, for fs_io's messages ("the glTF file") */
    const char *what_referenced; /* a buffer or image file it names ("a glTF buffer file") */
    const char *what_uri;        /* a refused URI, to start the message with ("a buffer URI") */
    tinygltf::LoadImageDataFunction image_loader;
};

/* Reads path (size bounded), checks the .glb container or the JSON's first byte and its nesting, and
 * loads it into m through the content-root callbacks above (root: the content root, or NULL for the
 * file's own folder). FS_OK, or a status with the message in msg; std::bad_alloc passes through. */
fs_status load_model(const char *path, const char *root, const load_opts &o, tinygltf::Model *m, std::string *msg);

/* A validated view of an accessor's elements: element i starts at data + i*stride (data == nullptr:
 * no bufferView, all zeros as the spec says). The type is not checked here (callers know what they
 * expect); sparse accessors, out-of-range views and overruns fail, with what (e.g. "mesh 0 primitive
 * 1 POSITION") first in the message. */
struct view {
    const unsigned char *data;
    size_t stride, count;
};
view accessor_view(const tinygltf::Model &m, int ai, size_t elem_size, const char *what);

/* The primitive's triangles, 3 corners each, as indices into its vertices: from its indices accessor
 * (SCALAR of UNSIGNED_BYTE, _SHORT or _INT), or 0..npos-1 without one, unrolled from mode (TRIANGLES,
 * TRIANGLE_STRIP with the first triangle's winding, or TRIANGLE_FAN). Counts are bounded
 * (FS_ASSET_MAX_ZERO_ELEMENTS, FS_ASSET_MAX_TRIANGLES) before anything is sized by them, and every
 * index is checked against npos, the POSITION count. */
std::vector<uint32_t> primitive_triangles(const tinygltf::Model &m, const tinygltf::Primitive &p, int mode, size_t npos,
                                          const char *what);

} // namespace asset

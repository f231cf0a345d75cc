/* asset_load.cpp - the file side shared by the mesh loader (asset_gltf.cpp) and the scene importer
 * (asset_scene.cpp): read the file with its size bounded, check the .glb container and the JSON
 * nesting ourselves (so errors say what was expected and found, and tinygltf's recursive parser never
 * sees a stack-busting file), and load through the content-root callbacks of asset_local.h. */
#include "asset_local.h"

#include <climits>
#include <cstdarg>
#include <cstdint>
#include <cstdio>

namespace asset {

void fail(fs_status st, const char *fmt, ...)
{
    char buf[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    throw failure{ st, buf };
}

namespace {

void check_json_depth(const unsigned char *p, size_t n)
{
    size_t at = json_too_deep_at(p, n);
    if (at < n)
        fail(FS_ERR_LIMIT, "glTF JSON nested more than FS_ASSET_MAX_JSON_DEPTH (%d) deep (at byte %zu)",
             FS_ASSET_MAX_JSON_DEPTH, at);
}

/* The container length to hand to tinygltf, every chunk header checked against it. */
size_t check_glb(const std::vector<unsigned char> &b)
{
    const size_t n = b.size();
    if (n < 20) fail(FS_ERR_SYNTAX, "truncated .glb: %zu bytes, expected at least 20 (header + JSON chunk header)", n);
    uint32_t version = le32(&b[4]), length = le32(&b[8]);
    if (version != 2) fail(FS_ERR_SYNTAX, ".glb version %u, expected 2", version);
    if (length > n) fail(FS_ERR_SYNTAX, "truncated .glb: header says %u bytes, file has %zu", length, n);
    if (length < 20) fail(FS_ERR_SYNTAX, "bad .glb: header length %u, expected at least 20", length);
    uint32_t c0len = le32(&b[12]), c0type = le32(&b[16]);
    if (c0type != 0x4E4F534Au) fail(FS_ERR_SYNTAX, "bad .glb: first chunk type 0x%08x, expected JSON (0x4E4F534A)", c0type);
    if (c0len == 0 || 20ull + c0len > length)
        fail(FS_ERR_SYNTAX, "truncated .glb: JSON chunk of %u bytes does not fit in %u bytes", c0len, length);
    uint64_t at = 20ull + c0len;
    if (at < length) {
        if (at + 8 > length)
            fail(FS_ERR_SYNTAX, "truncated .glb: %llu bytes after the JSON chunk, expected a chunk header (8)",
                 (unsigned long long)(length - at));
        uint32_t c1len = le32(&b[at]), c1type = le32(&b[at + 4]);
        if (c1type != 0x004E4942u) fail(FS_ERR_SYNTAX, "bad .glb: second chunk type 0x%08x, expected BIN (0x004E4942)", c1type);
        if (at + 8 + c1len > length)
            fail(FS_ERR_SYNTAX, "truncated .glb: BIN chunk of %u bytes, only %llu left", c1len,
                 (unsigned long long)(length - at - 8));
    }
    return length;
}

void read_file(const char *path, const char *what, std::vector<unsigned char> &buf)
{
    /* a regular file, its size bounded by fstat before a byte is read (not /dev/zero, not 3 GiB) */
    char *data = nullptr;
    size_t len = 0;
    fs_error e;
    std::memset(&e, 0, sizeof e);
    fs_status st = fs_io_read_file(path, FS_ASSET_MAX_FILE_BYTES, what, &data, &len, &e);
    if (st) fail(st, "%s", e.msg);
    try {
        buf.assign(data, data + len);
    } catch (...) {
        std::free(data);
        throw;
    }
    std::free(data);
}

void load(const char *path, const char *root, const load_opts &o, tinygltf::Model *m)
{
    std::vector<unsigned char> bytes;
    read_file(path, o.what_file, bytes);

    std::string dir(path);
    size_t slash = dir.find_last_of('/');
    dir = slash == std::string::npos ? std::string("./") : dir.substr(0, slash + 1);

    fs_ctx c;
    c.what = o.what_referenced;
    c.base = dir;
    {
        char croot[FS_IO_PATH_MAX];
        fs_error e;
        std::memset(&e, 0, sizeof e);
        /* no root given: the glTF file's own folder, the strictest */
        if (fs_io_content_root(path, root ? root : dir.c_str(), croot, &e) != FS_OK) fail(e.status, "%s", e.msg);
        c.root = croot;
    }
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(o.image_loader, nullptr);
    tinygltf::FsCallbacks cbs = { cb_exists, cb_expand, cb_read, cb_write, &c };
    loader.SetFsCallbacks(cbs);
    std::string terr, twarn;
    bool ok;
    if (bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0) {
        size_t len = check_glb(bytes);
        check_json_depth(bytes.data() + 20, le32(&bytes[12]));
        ok = loader.LoadBinaryFromMemory(m, &terr, &twarn, bytes.data(), (unsigned)len, dir);
    } else {
        size_t i = 0;
        if (bytes.size() >= 3 && bytes[0] == 0xEF && bytes[1] == 0xBB && bytes[2] == 0xBF) i = 3; /* UTF-8 BOM */
        while (i < bytes.size() && (bytes[i] == ' ' || bytes[i] == '\t' || bytes[i] == '\r' || bytes[i] == '\n')) i++;
        if (i == bytes.size()) fail(FS_ERR_SYNTAX, "not glTF: the file is empty, expected a JSON object or .glb ('glTF' magic)");
        if (bytes[i] != '{') /* the bytes themselves are not echoed: the file may be anything */
            fail(FS_ERR_SYNTAX, "not glTF: expected a JSON object ('{') or .glb ('glTF' magic) at byte %zu", i);
        check_json_depth(bytes.data(), bytes.size());
        if (bytes.size() > UINT_MAX) fail(FS_ERR_LIMIT, "%zu bytes of JSON, at most %u", bytes.size(), UINT_MAX);
        ok = loader.LoadASCIIFromString(m, &terr, &twarn, reinterpret_cast<const char *>(bytes.data()),
                                        (unsigned)bytes.size(), dir);
    }
    if (ok) return;
    while (!terr.empty() && (terr.back() == '\n' || terr.back() == ' ')) terr.pop_back();
    for (char &ch : terr)
        if (ch == '\n') ch = ';';
    /* nlohmann's parse errors quote the bytes last read: keep the file's bytes out of the message */
    for (size_t at = terr.find("last read: '"); at != std::string::npos; at = terr.find("last read: '", at)) {
        size_t q = terr.find("'; ", at + 12);
        terr.replace(at, (q == std::string::npos ? terr.size() : q + 1) - at, "(bytes not shown)");
        at += 17;
    }
    if (!c.refused.empty()) fail(FS_ERR_VALUE, "%s is refused: %.600s", o.what_uri, c.refused.c_str());
    /* tinygltf reports JSON failures as parser exceptions ("[json.exception.parse_error...") */
    bool syntax = terr.find("parse_error") != std::string::npos || terr.find("JSON") != std::string::npos;
    fail(syntax ? FS_ERR_SYNTAX : FS_ERR_SCHEMA, "%s: %.600s", syntax ? "not glTF (bad JSON)" : "bad glTF", terr.c_str());
}

} // namespace

fs_status load_model(const char *path, const char *root, const load_opts &o, tinygltf::Model *m, std::string *msg)
{
    try {
        load(path, root, o, m);
        return FS_OK;
    } catch (const failure &f) {
        *msg = f.msg;
        return f.status;
    }
}

view accessor_view(const tinygltf::Model &m, int ai, size_t elem_size, const char *what)
{
    if (ai < 0 || (size_t)ai >= m.accessors.size())
        fail(FS_ERR_VALUE, "%s: accessor %d, expected 0..%zu", what, ai, m.accessors.size() - 1);
    const tinygltf::Accessor &a = m.accessors[ai];
    if (a.sparse.isSparse) fail(FS_ERR_VALUE, "%s: accessor %d is sparse (not supported)", what, ai);
    view v{ nullptr, elem_size, a.count };
    if (a.bufferView < 0) return v;
    if ((size_t)a.bufferView >= m.bufferViews.size())
        fail(FS_ERR_VALUE, "%s: accessor %d names bufferView %d, the file has %zu", what, ai, a.bufferView,
             m.bufferViews.size());
    const tinygltf::BufferView &bv = m.bufferViews[a.bufferView];
    if (bv.buffer < 0 || (size_t)bv.buffer >= m.buffers.size())
        fail(FS_ERR_VALUE, "%s: bufferView %d names buffer %d, the file has %zu", what, a.bufferView, bv.buffer,
             m.buffers.size());
    const tinygltf::Buffer &buf = m.buffers[bv.buffer];
    if (bv.byteOffset > buf.data.size() || bv.byteLength > buf.data.size() - bv.byteOffset)
        fail(FS_ERR_VALUE, "%s: bufferView %d spans bytes %zu..%zu, buffer %d has %zu", what, a.bufferView,
             bv.byteOffset, bv.byteOffset + bv.byteLength, bv.buffer, buf.data.size());
    size_t stride = bv.byteStride ? bv.byteStride : elem_size;
    if (stride < elem_size)
        fail(FS_ERR_VALUE, "%s: bufferView %d byteStride %zu, expected >= %zu", what, a.bufferView, stride, elem_size);
    if (a.count > 0) {
        size_t avail = bv.byteLength;
        bool fits = a.byteOffset <= avail && elem_size <= avail - a.byteOffset &&
                    (a.count - 1) <= (avail - a.byteOffset - elem_size) / stride;
        if (!fits)
            fail(FS_ERR_VALUE, "%s: accessor %d (%zu elements of %zu bytes, stride %zu, offset %zu) overruns "
                               "bufferView %d of %zu bytes",
                 what, ai, a.count, elem_size, stride, a.byteOffset, a.bufferView, avail);
    }
    v.data = buf.data.data() + bv.byteOffset + a.byteOffset;
    v.stride = stride;
    return v;
}

namespace {

std::vector<uint32_t> primitive_indices(const tinygltf::Model &m, const tinygltf::Primitive &p, size_t npos,
                                        const char *what)
{
    std::vector<uint32_t> idx;
    if (p.indices < 0) {
        idx.resize(npos);
        for (size_t i = 0; i < npos; i++) idx[i] = (uint32_t)i;
        return idx;
    }
    if ((size_t)p.indices >= m.accessors.size())
        fail(FS_ERR_VALUE, "%s: accessor %d, expected 0..%zu", what, p.indices, m.accessors.size() - 1);
    const tinygltf::Accessor &a = m.accessors[p.indices];
    size_t cs = a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE    ? 1
                : a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 2
                : a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT   ? 4
                                                                            : 0;
    if (a.type != TINYGLTF_TYPE_SCALAR || cs == 0)
        fail(FS_ERR_VALUE, "%s: accessor %d has type %d / componentType %d, expected SCALAR of UNSIGNED_BYTE, "
                           "UNSIGNED_SHORT or UNSIGNED_INT",
             what, p.indices, a.type, a.componentType);
    view iv = accessor_view(m, p.indices, cs, what);
    if (!iv.data && iv.count > FS_ASSET_MAX_ZERO_ELEMENTS)
        fail(FS_ERR_LIMIT, "%s: accessor %d declares %zu indices with no bufferView (all zeros), over "
                           "FS_ASSET_MAX_ZERO_ELEMENTS (%d)",
             what, p.indices, iv.count, FS_ASSET_MAX_ZERO_ELEMENTS);
    if (iv.count / 3 > (size_t)FS_ASSET_MAX_TRIANGLES + 2)
        fail(FS_ERR_LIMIT, "%s: %zu indices, over 3 x FS_ASSET_MAX_TRIANGLES (%d)", what, iv.count,
             FS_ASSET_MAX_TRIANGLES);
    idx.resize(iv.count);
    for (size_t i = 0; i < iv.count; i++) {
        uint32_t k = 0;
        if (iv.data) {
            const unsigned char *q = iv.data + i * iv.stride;
            k = cs == 1 ? q[0] : cs == 2 ? (uint32_t)(q[0] | q[1] << 8)
                                         : le32(q);
        }
        if (k >= npos) fail(FS_ERR_VALUE, "%s: index %zu is %u, expected < %zu (the POSITION count)", what, i, k, npos);
        idx[i] = k;
    }
    return idx;
}

} // namespace

std::vector<uint32_t> primitive_triangles(const tinygltf::Model &m, const tinygltf::Primitive &p, int mode, size_t npos,
                                          const char *what)
{
    std::vector<uint32_t> idx = primitive_indices(m, p, npos, what);
    if (mode == TINYGLTF_MODE_TRIANGLES && idx.size() % 3 != 0)
        fail(FS_ERR_VALUE, "%s: %zu indices for TRIANGLES, expected a multiple of 3", what, idx.size());
    size_t n = idx.size(), ntri = mode == TINYGLTF_MODE_TRIANGLES ? n / 3 : (n >= 3 ? n - 2 : 0);
    if (ntri > (size_t)FS_ASSET_MAX_TRIANGLES)
        fail(FS_ERR_LIMIT, "%s: %zu triangles, over FS_ASSET_MAX_TRIANGLES (%d)", what, ntri, FS_ASSET_MAX_TRIANGLES);
    if (mode == TINYGLTF_MODE_TRIANGLES) return idx;
    std::vector<uint32_t> tri(3 * ntri);
    for (size_t t = 0; t < ntri; t++) {
        if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) { /* keep the winding of the first triangle */
            tri[3 * t] = idx[t + (t & 1)];
            tri[3 * t + 1] = idx[t + 1 - (t & 1)];
        } else { /* fan */
            tri[3 * t] = idx[0];
            tri[3 * t + 1] = idx[t + 1];
        }
        tri[3 * t + 2] = idx[t + 2];
    }
    return tri;
}

} // namespace asset

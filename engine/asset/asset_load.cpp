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

namespace {

struct refusal {
    fs_status st;
    std::string msg;
};

[[noreturn]] void refuse(fs_status st, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
[[noreturn]] void refuse(fs_status st, const char *fmt, ...)
{
    char buf[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    throw refusal{ st, buf };
}

void check_json_depth(const unsigned char *p, size_t n)
{
    size_t at = json_too_deep_at(p, n);
    if (at < n)
        refuse(FS_ERR_LIMIT, "glTF JSON nested more than FS_ASSET_MAX_JSON_DEPTH (%d) deep (at byte %zu)",
               FS_ASSET_MAX_JSON_DEPTH, at);
}

/* The container length to hand to tinygltf, every chunk header checked against it. */
size_t check_glb(const std::vector<unsigned char> &b)
{
    const size_t n = b.size();
    if (n < 20) refuse(FS_ERR_SYNTAX, "truncated .glb: %zu bytes, expected at least 20 (header + JSON chunk header)", n);
    uint32_t version = le32(&b[4]), length = le32(&b[8]);
    if (version != 2) refuse(FS_ERR_SYNTAX, ".glb version %u, expected 2", version);
    if (length > n) refuse(FS_ERR_SYNTAX, "truncated .glb: header says %u bytes, file has %zu", length, n);
    if (length < 20) refuse(FS_ERR_SYNTAX, "bad .glb: header length %u, expected at least 20", length);
    uint32_t c0len = le32(&b[12]), c0type = le32(&b[16]);
    if (c0type != 0x4E4F534Au) refuse(FS_ERR_SYNTAX, "bad .glb: first chunk type 0x%08x, expected JSON (0x4E4F534A)", c0type);
    if (c0len == 0 || 20ull + c0len > length)
        refuse(FS_ERR_SYNTAX, "truncated .glb: JSON chunk of %u bytes does not fit in %u bytes", c0len, length);
    uint64_t at = 20ull + c0len;
    if (at < length) {
        if (at + 8 > length)
            refuse(FS_ERR_SYNTAX, "truncated .glb: %llu bytes after the JSON chunk, expected a chunk header (8)",
                   (unsigned long long)(length - at));
        uint32_t c1len = le32(&b[at]), c1type = le32(&b[at + 4]);
        if (c1type != 0x004E4942u) refuse(FS_ERR_SYNTAX, "bad .glb: second chunk type 0x%08x, expected BIN (0x004E4942)", c1type);
        if (at + 8 + c1len > length)
            refuse(FS_ERR_SYNTAX, "truncated .glb: BIN chunk of %u bytes, only %llu left", c1len,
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
    if (st) refuse(st, "%s", e.msg);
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
        if (fs_io_content_root(path, root ? root : dir.c_str(), croot, &e) != FS_OK) refuse(e.status, "%s", e.msg);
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
        if (i == bytes.size()) refuse(FS_ERR_SYNTAX, "not glTF: the file is empty, expected a JSON object or .glb ('glTF' magic)");
        if (bytes[i] != '{') /* the bytes themselves are not echoed: the file may be anything */
            refuse(FS_ERR_SYNTAX, "not glTF: expected a JSON object ('{') or .glb ('glTF' magic) at byte %zu", i);
        check_json_depth(bytes.data(), bytes.size());
        if (bytes.size() > UINT_MAX) refuse(FS_ERR_LIMIT, "%zu bytes of JSON, at most %u", bytes.size(), UINT_MAX);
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
    if (!c.refused.empty()) refuse(FS_ERR_VALUE, "%s is refused: %.600s", o.what_uri, c.refused.c_str());
    /* tinygltf reports JSON failures as parser exceptions ("[json.exception.parse_error...") */
    bool syntax = terr.find("parse_error") != std::string::npos || terr.find("JSON") != std::string::npos;
    refuse(syntax ? FS_ERR_SYNTAX : FS_ERR_SCHEMA, "%s: %.600s", syntax ? "not glTF (bad JSON)" : "bad glTF", terr.c_str());
}

} // namespace

fs_status load_model(const char *path, const char *root, const load_opts &o, tinygltf::Model *m, std::string *msg)
{
    try {
        load(path, root, o, m);
        return FS_OK;
    } catch (const refusal &r) {
        *msg = r.msg;
        return r.st;
    }
}

} // namespace asset

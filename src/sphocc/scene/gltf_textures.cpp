// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// glTF texture images: data URIs, files, buffer views; samplers.
#include <cstdint>
#include <utility>

#include <sphocc/core/file.h>
#include <sphocc/core/json_strict.h>
#include <sphocc/scene/gltf_textures.h>

namespace sphocc {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Image and buffer files are refused past this size before they are read.
constexpr size_t kMaxGltfFileBytes = size_t(1) << 30;

std::string At(const std::string& path, size_t i) { return JsonPathIndex(path, i); }
std::string Key(const std::string& path, const char* key) { return JsonPathJoin(path, key); }

const json& Member(const json& root, const char* key, const json& index, const std::string& path,
                   size_t* i) {
    const json* arr = JsonFind(root, key);
    const size_t n = arr && arr->is_array() ? arr->size() : 0;
    if (!index.is_number_integer() && !index.is_number_unsigned())
        JsonFail(path, "expected an index");
    const long long k = index.get<long long>();
    if (k < 0 || size_t(k) >= n) {
        JsonFail(path, "index " + std::to_string(k) + " is not in [0, " + std::to_string(n) +
                           ") (" + key + ")");
    }
    *i = size_t(k);
    const json& v = (*arr)[size_t(k)];
    if (!v.is_object()) JsonFail(At(key, *i), "expected an object");
    return v;
}

size_t Unsigned(const json& obj, const char* key, const std::string& path, size_t fallback) {
    const json* v = JsonFind(obj, key);
    if (!v) return fallback;
    if (!v->is_number_unsigned() && !(v->is_number_integer() && v->get<long long>() >= 0)) {
        JsonFail(Key(path, key), "expected an integer >= 0");
    }
    return v->get<size_t>();
}

// RFC 4648 base64, '=' padding optional; false on any other character.
bool DecodeBase64(const std::string& in, size_t from, std::string& out) {
    out.clear();
    out.reserve((in.size() - from) / 4 * 3 + 3);
    uint32_t acc = 0;
    int bits = 0;
    for (size_t i = from; i < in.size(); ++i) {
        const char c = in[i];
        int v;
        if (c >= 'A' && c <= 'Z') {
            v = c - 'A';
        } else if (c >= 'a' && c <= 'z') {
            v = c - 'a' + 26;
        } else if (c >= '0' && c <= '9') {
            v = c - '0' + 52;
        } else if (c == '+') {
            v = 62;
        } else if (c == '/') {
            v = 63;
        } else if (c == '=') {
            break;
        } else {
            return false;
        }
        acc = (acc << 6) | uint32_t(v);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out.push_back(char((acc >> bits) & 0xff));
        }
    }
    return true;
}

// The bytes a "uri" names: a base64 data URI, or a file relative to `folder`.
std::string UriBytes(const json& uri, const std::string& path, const fs::path& folder) {
    if (!uri.is_string()) JsonFail(path, "expected a string");
    const std::string u = uri.get<std::string>();
    if (u.rfind("data:", 0) == 0) {
        const size_t comma = u.find(',');
        if (comma == std::string::npos || u.compare(0, comma, "data:") == 0 ||
            u.rfind(";base64", comma) != comma - 7) {
            JsonFail(path, "a data URI that is not base64 (data:<type>;base64,...)");
        }
        std::string out;
        if (!DecodeBase64(u, comma + 1, out)) JsonFail(path, "malformed base64 in the data URI");
        return out;
    }
    const fs::path p = folder.empty() ? fs::path(PercentDecode(u)) : folder / PercentDecode(u);
    Result<std::string> bytes = ReadFile(p, kMaxGltfFileBytes);
    if (!bytes) JsonFail(path, bytes.error().Message());
    return std::move(bytes.value());
}

TextureWrap Wrap(const json& sampler, const char* key, const std::string& path) {
    const json* v = JsonFind(sampler, key);
    if (!v) return TextureWrap::Repeat;
    const long long code = v->is_number_integer() ? v->get<long long>() : -1;
    if (code == 10497) return TextureWrap::Repeat;
    if (code == 33071) return TextureWrap::ClampToEdge;
    if (code == 33648) return TextureWrap::MirroredRepeat;
    JsonFail(Key(path, key),
             "expected 10497 (REPEAT), 33071 (CLAMP_TO_EDGE) or 33648 (MIRRORED_REPEAT)");
}

}  // namespace

// "%20" and the like in a relative URI.
std::string PercentDecode(const std::string& uri) {
    std::string out;
    for (size_t i = 0; i < uri.size(); ++i) {
        auto hex = [](char c) {
            return c >= '0' && c <= '9'   ? c - '0'
                   : c >= 'a' && c <= 'f' ? c - 'a' + 10
                   : c >= 'A' && c <= 'F' ? c - 'A' + 10
                                          : -1;
        };
        if (uri[i] == '%' && i + 2 < uri.size() && hex(uri[i + 1]) >= 0 && hex(uri[i + 2]) >= 0) {
            out.push_back(char(hex(uri[i + 1]) * 16 + hex(uri[i + 2])));
            i += 2;
        } else {
            out.push_back(uri[i]);
        }
    }
    return out;
}

std::string GltfTextures::BufferBytes(size_t buffer, const std::string& path) {
    if (auto it = buffers_.find(buffer); it != buffers_.end()) return it->second;
    const std::string bp = At("buffers", buffer);
    size_t unused;
    const json& b = Member(root_, "buffers", json(buffer), path, &unused);
    std::string bytes;
    if (const json* uri = JsonFind(b, "uri")) {
        bytes = UriBytes(*uri, Key(bp, "uri"), folder_);
    } else if (buffer == 0 && !bin_.empty()) {
        bytes = bin_;
    } else {
        JsonFail(bp, "has no uri and is not a GLB's BIN chunk");
    }
    const size_t length = Unsigned(b, "byteLength", bp, bytes.size());
    if (length > bytes.size()) {
        JsonFail(Key(bp, "byteLength"),
                 std::to_string(length) + " bytes, but it holds " + std::to_string(bytes.size()));
    }
    return buffers_[buffer] = std::move(bytes);
}

std::string GltfTextures::ImageBytes(size_t image) {
    const std::string ip = At("images", image);
    size_t unused;
    const json& img = Member(root_, "images", json(image), ip, &unused);
    if (const json* uri = JsonFind(img, "uri")) return UriBytes(*uri, Key(ip, "uri"), folder_);
    const json* view = JsonFind(img, "bufferView");
    if (!view) JsonFail(ip, "has neither uri nor bufferView");
    size_t v = 0;
    const json& bv = Member(root_, "bufferViews", *view, Key(ip, "bufferView"), &v);
    const std::string vp = At("bufferViews", v);
    const json* buffer = JsonFind(bv, "buffer");
    if (!buffer) JsonFail(Key(vp, "buffer"), "missing");
    size_t b = 0;
    Member(root_, "buffers", *buffer, Key(vp, "buffer"), &b);
    const std::string bytes = BufferBytes(b, Key(vp, "buffer"));
    const size_t offset = Unsigned(bv, "byteOffset", vp, 0);
    const size_t length = Unsigned(bv, "byteLength", vp, SIZE_MAX);
    if (length == SIZE_MAX) JsonFail(Key(vp, "byteLength"), "missing");
    if (offset > bytes.size() || length > bytes.size() - offset) {
        JsonFail(vp, "bytes " + std::to_string(offset) + " + " + std::to_string(length) +
                         " run past the end of its buffer (" + std::to_string(bytes.size()) +
                         " bytes)");
    }
    return bytes.substr(offset, length);
}

std::shared_ptr<const Texture> GltfTextures::Get(const json& index, const std::string& path) {
    size_t t = 0;
    const json& tex = Member(root_, "textures", index, path, &t);
    if (auto it = textures_.find(t); it != textures_.end()) return it->second;
    const std::string tp = At("textures", t);
    const json* source = JsonFind(tex, "source");
    if (!source) JsonFail(Key(tp, "source"), "missing (no image; extensions' images are not read)");
    size_t image = 0;
    Member(root_, "images", *source, Key(tp, "source"), &image);
    const std::string ip = At("images", image);
    Result<std::shared_ptr<Texture>> decoded = DecodeTexture(ImageBytes(image), ip);
    if (!decoded) {
        // "images[0]: cannot read PNG: ...": the field, without the file (added by the caller).
        JsonFail("", decoded.error().Message());
    }
    std::shared_ptr<Texture> out = std::move(decoded.value());
    if (const json* s = JsonFind(tex, "sampler")) {
        size_t k = 0;
        const json& sampler = Member(root_, "samplers", *s, Key(tp, "sampler"), &k);
        out->wrapS = Wrap(sampler, "wrapS", At("samplers", k));
        out->wrapT = Wrap(sampler, "wrapT", At("samplers", k));
    }
    return textures_[t] = std::move(out);
}

}  // namespace sphocc

// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// Texture decoding (PNG through png_decode.h, JPEG with libjpeg) and bilinear lookup.
#include <algorithm>
#include <array>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <memory>
// jpeglib.h needs size_t and FILE declared first.
#include <jpeglib.h>

#include <sphocc/image/image_io.h>
#include <sphocc/image/png_decode.h>
#include <sphocc/image/texture.h>

namespace sphocc {
namespace {

const std::array<float, 256>& SrgbTable() {
    static const std::array<float, 256> table = [] {
        std::array<float, 256> t;
        for (int i = 0; i < 256; ++i) t[size_t(i)] = SrgbToLinear(float(i) / 255.0f);
        return t;
    }();
    return table;
}

std::string SizeError(long long w, long long h) {
    return std::to_string(w) + " x " + std::to_string(h) + " texels, over the limit of " +
           std::to_string(kMaxTextureSide) + " a side";
}

bool TooLarge(long long w, long long h) {
    return w < 1 || h < 1 || w > kMaxTextureSide || h > kMaxTextureSide;
}

Result<std::shared_ptr<Texture>> DecodePng(const std::string& bytes, const std::string& where) {
    // 8-bit sRGB with straight alpha, which is dropped (alpha is not supported).
    uint32_t w = 0, h = 0;
    std::vector<uint8_t> rgba;
    SPHOCC_TRY_STATUS(DecodePng8(
        bytes, where, 4,
        [&](uint32_t pw, uint32_t ph) -> Status {
            if (TooLarge(pw, ph)) return MakeError(where, SizeError(pw, ph));
            return {};
        },
        &w, &h, &rgba));
    std::vector<uint8_t> rgb(size_t(w) * size_t(h) * 3);
    for (size_t i = 0, n = size_t(w) * size_t(h); i < n; ++i) {
        std::memcpy(&rgb[3 * i], &rgba[4 * i], 3);
    }
    return std::make_shared<Texture>(int(w), int(h), std::move(rgb));
}

struct JpegError {
    jpeg_error_mgr mgr;
    std::jmp_buf jump;
    char message[JMSG_LENGTH_MAX] = "";
};

void JpegExit(j_common_ptr cinfo) {
    JpegError* e = reinterpret_cast<JpegError*>(cinfo->err);
    cinfo->err->format_message(cinfo, e->message);
    std::longjmp(e->jump, 1);
}

void JpegQuiet(j_common_ptr, int) {}

// The state of one JPEG decode, outside the frame that calls setjmp: libjpeg reports errors by
// longjmp, which must skip no destructor and leave nothing it reads stale.
struct JpegJob {
    jpeg_decompress_struct cinfo;
    JpegError err;
    std::vector<uint8_t> rgb;
    int width = 0, height = 0;
    bool tooLarge = false;
};

// Decodes into job.rgb; false on an error (job.err.message, or job.tooLarge).
bool RunJpeg(JpegJob& job, const std::string& bytes) {
    job.cinfo.err = jpeg_std_error(&job.err.mgr);
    job.err.mgr.error_exit = JpegExit;
    job.err.mgr.emit_message = JpegQuiet;
    if (setjmp(job.err.jump)) {
        jpeg_destroy_decompress(&job.cinfo);
        return false;
    }
    jpeg_create_decompress(&job.cinfo);
    jpeg_mem_src(&job.cinfo, reinterpret_cast<const unsigned char*>(bytes.data()),
                 static_cast<unsigned long>(bytes.size()));
    jpeg_read_header(&job.cinfo, TRUE);
    job.width = int(std::min<JDIMENSION>(job.cinfo.image_width, 1u << 30));
    job.height = int(std::min<JDIMENSION>(job.cinfo.image_height, 1u << 30));
    if (TooLarge(job.width, job.height)) {
        job.tooLarge = true;
        jpeg_destroy_decompress(&job.cinfo);
        return false;
    }
    job.cinfo.out_color_space = JCS_RGB;
    jpeg_start_decompress(&job.cinfo);
    if (job.cinfo.output_components != 3 || int(job.cinfo.output_width) != job.width ||
        int(job.cinfo.output_height) != job.height) {
        std::snprintf(job.err.message, sizeof(job.err.message), "not decoded to RGB");
        jpeg_destroy_decompress(&job.cinfo);
        return false;
    }
    job.rgb.resize(size_t(job.width) * size_t(job.height) * 3);
    while (job.cinfo.output_scanline < job.cinfo.output_height) {
        JSAMPROW row = job.rgb.data() + size_t(job.cinfo.output_scanline) * size_t(job.width) * 3;
        jpeg_read_scanlines(&job.cinfo, &row, 1);
    }
    jpeg_finish_decompress(&job.cinfo);
    jpeg_destroy_decompress(&job.cinfo);
    return true;
}

Result<std::shared_ptr<Texture>> DecodeJpeg(const std::string& bytes, const std::string& where) {
    auto job = std::make_unique<JpegJob>();
    if (!RunJpeg(*job, bytes)) {
        return MakeError(where, job->tooLarge
                                    ? SizeError(job->width, job->height)
                                    : "cannot read JPEG: " + std::string(job->err.message));
    }
    return std::make_shared<Texture>(job->width, job->height, std::move(job->rgb));
}

// A texel index along an axis of n texels for the lattice coordinate x (texel centres at
// integers), after reduction: in [-n, 2n) for Repeat and MirroredRepeat, [-1, n] for the clamp.
int Wrap(long long i, int n, TextureWrap mode) {
    switch (mode) {
        case TextureWrap::ClampToEdge:
            return int(std::clamp<long long>(i, 0, n - 1));
        case TextureWrap::MirroredRepeat: {
            const long long m = ((i % (2ll * n)) + 2ll * n) % (2ll * n);
            return int(m < n ? m : 2ll * n - 1 - m);
        }
        case TextureWrap::Repeat:
        default:
            return int(((i % n) + n) % n);
    }
}

// The lattice coordinate of s on an axis of n texels, reduced so that its floor fits an int.
double Lattice(float s, int n, TextureWrap mode) {
    double x = double(s) * n - 0.5;
    if (!std::isfinite(x)) x = 0;  // finite coordinates interpolated past the float range
    if (mode == TextureWrap::ClampToEdge) return std::clamp(x, -1.0, double(n));
    const double period = mode == TextureWrap::Repeat ? n : 2.0 * n;
    return std::fmod(x, period);
}

}  // namespace

Texture::Texture(int width, int height, std::vector<uint8_t> srgb)
    : width_(width), height_(height), srgb_(std::move(srgb)) {}

Vec3f Texture::Texel(int x, int y) const {
    const uint8_t* p = &srgb_[3 * (size_t(y) * size_t(width_) + size_t(x))];
    const auto& table = SrgbTable();
    return Vec3f(table[p[0]], table[p[1]], table[p[2]]);
}

Vec3f Texture::Sample(float s, float t) const {
    const double x = Lattice(s, width_, wrapS), y = Lattice(t, height_, wrapT);
    const double fx0 = std::floor(x), fy0 = std::floor(y);
    const float fx = float(x - fx0), fy = float(y - fy0);
    const int x0 = Wrap((long long)fx0, width_, wrapS),
              x1 = Wrap((long long)fx0 + 1, width_, wrapS);
    const int y0 = Wrap((long long)fy0, height_, wrapT),
              y1 = Wrap((long long)fy0 + 1, height_, wrapT);
    const Vec3f top = Texel(x0, y0) * (1 - fx) + Texel(x1, y0) * fx;
    const Vec3f bottom = Texel(x0, y1) * (1 - fx) + Texel(x1, y1) * fx;
    return top * (1 - fy) + bottom * fy;
}

Vec3f Texture::MeanOverTriangle(const std::array<Vec2f, 3>& uv) const {
    double edge = 0;
    for (int k = 0; k < 3; ++k) {
        const Vec2f &a = uv[size_t(k)], &b = uv[size_t((k + 1) % 3)];
        edge =
            std::max(edge, std::hypot((double(b.x) - a.x) * width_, (double(b.y) - a.y) * height_));
    }
    const int n = int(std::clamp(std::ceil(4 * edge), 1.0, 64.0));
    // Sub-triangle (i, j) has its corner at barycentrics (i, j) / n of corners 1 and 2; the
    // upright ones (i + j < n) have their centroid at (i + 1/3, j + 1/3) / n, the inverted ones
    // (i + j < n - 1) at (i + 2/3, j + 2/3) / n. All have the same area.
    Vec3d sum(0.0);
    auto add = [&](double a, double b) {
        const double u = a / n, v = b / n, w = 1 - u - v;
        sum += Vec3d(Sample(float(w * uv[0].x + u * uv[1].x + v * uv[2].x),
                            float(w * uv[0].y + u * uv[1].y + v * uv[2].y)));
    };
    for (int i = 0; i < n; ++i) {
        for (int j = 0; i + j < n; ++j) {
            add(i + 1.0 / 3, j + 1.0 / 3);
            if (i + j < n - 1) add(i + 2.0 / 3, j + 2.0 / 3);
        }
    }
    return Vec3f(sum / (double(n) * n));
}

Result<std::shared_ptr<Texture>> DecodeTexture(const std::string& bytes, const std::string& where) {
    static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (bytes.size() >= 8 && std::memcmp(bytes.data(), kPng, 8) == 0) {
        return DecodePng(bytes, where);
    }
    if (bytes.size() >= 3 && uint8_t(bytes[0]) == 0xFF && uint8_t(bytes[1]) == 0xD8 &&
        uint8_t(bytes[2]) == 0xFF) {
        return DecodeJpeg(bytes, where);
    }
    if (bytes.empty()) return MakeError(where, "empty, not an image");
    return MakeError(where, "not a PNG or JPEG image (unknown magic number)");
}

}  // namespace sphocc

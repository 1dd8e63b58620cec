// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// EXR (OpenEXR) and PNG (libpng simplified API) readers and writers behind image_io.h.
#include <ImfChannelList.h>
#include <ImfCheckFile.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfIO.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStringAttribute.h>
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <exception>
#include <png.h>
#include <string>
#include <vector>

#include <sphocc/core/file.h>
#include <sphocc/image/image_io.h>
#include <sphocc/image/png_decode.h>

namespace sphocc {
namespace fs = std::filesystem;
namespace {

// Inputs larger than this are refused before reading (a 64 Mpixel float EXR is 768 MiB).
constexpr size_t kMaxImageFileBytes = size_t(1) << 30;

// OpenEXR input from bytes already read (so ReadFile's checks and limits apply to both formats).
class MemoryIStream : public Imf::IStream {
  public:
    MemoryIStream(const std::string& bytes, const std::string& name)
        : Imf::IStream(name.c_str()), bytes_(bytes) {}
    bool read(char c[], int n) override {
        if (n < 0 || pos_ + uint64_t(n) > bytes_.size()) {
            throw std::runtime_error("file is truncated (unexpected end of file)");
        }
        std::memcpy(c, bytes_.data() + pos_, size_t(n));
        pos_ += uint64_t(n);
        return pos_ < bytes_.size();
    }
    uint64_t tellg() override { return pos_; }
    void seekg(uint64_t pos) override { pos_ = pos; }

  private:
    const std::string& bytes_;
    uint64_t pos_ = 0;
};

std::string Lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// OpenEXR messages can span lines; the CLI prints one line.
std::string OneLine(std::string s) {
    std::replace(s.begin(), s.end(), '\n', ' ');
    while (!s.empty() && s.back() == ' ') s.pop_back();
    return s;
}

PixelBounds FromBox(const Imath::Box2i& b) { return {b.min.x, b.max.x + 1, b.min.y, b.max.y + 1}; }
Imath::Box2i ToBox(const PixelBounds& b) {
    return Imath::Box2i(Imath::V2i(b.x0, b.y0), Imath::V2i(b.x1 - 1, b.y1 - 1));
}

Result<Image> ReadExr(const std::string& bytes, const std::string& name,
                      ExrLayout* layout = nullptr) {
    // Reject malformed files with OpenEXR's own consistency checker before the real read: the
    // reader trusts offsets and sizes that the checker validates.
    if (Imf::checkOpenEXRFile(bytes.data(), bytes.size(), /*reduceMemory=*/true,
                              /*reduceTime=*/true)) {
        return MakeError(name, "not a valid OpenEXR file (corrupt or truncated)");
    }
    try {
        MemoryIStream stream(bytes, name);
        Imf::InputFile in(stream);
        const Imath::Box2i dw = in.header().dataWindow();
        long long w = (long long)dw.max.x - dw.min.x + 1;
        long long h = (long long)dw.max.y - dw.min.y + 1;
        SPHOCC_TRY_STATUS(CheckImageSize(w, h, name));
        const Imf::ChannelList& channels = in.header().channels();
        const char* names[3] = {"R", "G", "B"};
        bool any = false;
        for (const char* c : names) any |= channels.findChannel(c) != nullptr;
        const bool grey = !any && channels.findChannel("Y") != nullptr;
        if (!any && !grey) return MakeError(name, "EXR has no R, G, B or Y channel");
        for (auto it = channels.begin(); it != channels.end(); ++it) {
            if (it.channel().xSampling != 1 || it.channel().ySampling != 1) {
                return MakeError(name, std::string("EXR channel '") + it.name() +
                                           "' is subsampled, which is not supported");
            }
        }
        Image image(static_cast<int>(w), static_cast<int>(h));
        Imf::FrameBuffer fb;
        const size_t xs = 3 * sizeof(float), ys = xs * size_t(w);
        for (int c = 0; c < 3; ++c) {
            const char* channel = grey ? "Y" : names[c];
            fb.insert(channel,
                      Imf::Slice::Make(Imf::FLOAT, image.rgb.data() + c, dw, xs, ys, 1, 1, 0.0));
            if (grey) break;
        }
        in.setFrameBuffer(fb);
        in.readPixels(dw.min.y, dw.max.y);
        if (layout) {
            layout->display = FromBox(in.header().displayWindow());
            layout->data = FromBox(dw);
            layout->attributes.clear();
            for (auto it = in.header().begin(); it != in.header().end(); ++it) {
                if (const auto* a = dynamic_cast<const Imf::StringAttribute*>(&it.attribute())) {
                    layout->attributes[it.name()] = a->value();
                }
            }
        }
        if (grey) {
            for (size_t i = 0; i < image.rgb.size(); i += 3) {
                image.rgb[i + 1] = image.rgb[i + 2] = image.rgb[i];
            }
        }
        return image;
    } catch (const std::exception& e) {
        return MakeError(name, "cannot read EXR: " + OneLine(e.what()));
    }
}

Result<Image> ReadPng(const std::string& bytes, const std::string& name) {
    // 8-bit sRGB RGB whatever the file holds (libpng converts grey, palette, 16-bit and alpha;
    // alpha is composited on black, i.e. ignored for opaque images).
    uint32_t w = 0, h = 0;
    std::vector<uint8_t> buffer;
    SPHOCC_TRY_STATUS(DecodePng8(
        bytes, name, 3, [&](uint32_t pw, uint32_t ph) { return CheckImageSize(pw, ph, name); }, &w,
        &h, &buffer));
    std::array<float, 256> table;
    for (int i = 0; i < 256; ++i) table[i] = SrgbToLinear(float(i) / 255.0f);
    Image image(static_cast<int>(w), static_cast<int>(h));
    for (size_t i = 0; i < image.rgb.size(); ++i) image.rgb[i] = table[buffer[i]];
    return image;
}

Status CheckWritableImage(const fs::path& file, const Image& image) {
    if (image.width <= 0 || image.height <= 0 ||
        image.rgb.size() != size_t(3) * size_t(image.width) * size_t(image.height)) {
        return MakeError(file.string(), "cannot write an empty or inconsistent image (" +
                                            std::to_string(image.width) + " x " +
                                            std::to_string(image.height) + ")");
    }
    return CheckImageSize(image.width, image.height, file.string());
}

// Writes `image` as the data window of `header`, adding the R, G, B channels and ZIP compression.
Status WriteExrWithHeader(const fs::path& file, const Image& image, Imf::Header header) {
    SPHOCC_TRY_STATUS(CheckWritableImage(file, image));
    return WriteFileAtomicWith(file, [&](const fs::path& tmp) -> Status {
        try {
            header.compression() = Imf::ZIP_COMPRESSION;
            const Imath::Box2i dw = header.dataWindow();
            const char* names[3] = {"R", "G", "B"};
            Imf::FrameBuffer fb;
            const size_t xs = 3 * sizeof(float), ys = xs * size_t(image.width);
            for (int c = 0; c < 3; ++c) {
                header.channels().insert(names[c], Imf::Channel(Imf::FLOAT));
                fb.insert(names[c], Imf::Slice::Make(Imf::FLOAT, image.rgb.data() + c, dw, xs, ys));
            }
            Imf::OutputFile out(tmp.c_str(), header);
            out.setFrameBuffer(fb);
            out.writePixels(image.height);
        } catch (const std::exception& e) {
            return MakeError(file.string(), "cannot write EXR: " + OneLine(e.what()));
        }
        return {};
    });
}

}  // namespace

Status CheckImageSize(long long width, long long height, const std::string& where) {
    if (width <= 0 || height <= 0) {
        return MakeError(where, "image size " + std::to_string(width) + " x " +
                                    std::to_string(height) + " is empty");
    }
    if (width > kMaxImageSide || height > kMaxImageSide || width * height > kMaxImagePixels) {
        return MakeError(where, "image size " + std::to_string(width) + " x " +
                                    std::to_string(height) + " exceeds the limit of " +
                                    std::to_string(kMaxImageSide) + " pixels a side and " +
                                    std::to_string(kMaxImagePixels) + " pixels in all");
    }
    return {};
}

Result<ImageFormat> FormatFromExtension(const fs::path& file) {
    std::string ext = Lower(file.extension().string());
    if (ext == ".exr") return ImageFormat::Exr;
    if (ext == ".png") return ImageFormat::Png;
    return MakeError(file.string(), "unsupported image format '" + file.extension().string() +
                                        "': the name must end in .exr or .png");
}

float LinearToSrgb(float v) {
    if (!(v > 0.0f)) return 0.0f;  // negative and NaN
    if (v >= 1.0f) return 1.0f;
    return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

float SrgbToLinear(float e) {
    if (!(e > 0.0f)) return 0.0f;
    if (e >= 1.0f) return 1.0f;
    return e <= 0.04045f ? e / 12.92f : std::pow((e + 0.055f) / 1.055f, 2.4f);
}

Status WriteExr(const fs::path& file, const Image& image) {
    SPHOCC_TRY_STATUS(CheckWritableImage(file, image));  // before the header, which would throw
    return WriteExrWithHeader(file, image, Imf::Header(image.width, image.height));
}

Status WriteExr(const fs::path& file, const Image& image, const ExrLayout& layout) {
    const PixelBounds& d = layout.data;
    if (d.Empty() || layout.display.Empty() || !layout.display.Contains(d) ||
        d.Width() != image.width || d.Height() != image.height) {
        return MakeError(file.string(),
                         "the EXR data window must be the image's size and lie "
                         "inside the display window");
    }
    Imf::Header header(ToBox(layout.display), ToBox(d));
    for (const auto& [name, value] : layout.attributes) {
        header.insert(name, Imf::StringAttribute(value));
    }
    return WriteExrWithHeader(file, image, std::move(header));
}

Result<Image> ReadExr(const fs::path& file, ExrLayout* layout) {
    SPHOCC_TRY(std::string bytes, ReadFile(file, kMaxImageFileBytes));
    static const unsigned char kExrMagic[4] = {0x76, 0x2f, 0x31, 0x01};
    if (bytes.size() < 4 || std::memcmp(bytes.data(), kExrMagic, 4) != 0) {
        return MakeError(file.string(), "not an OpenEXR file");
    }
    return ReadExr(bytes, file.string(), layout);
}

Status WritePng(const fs::path& file, const Image& image, const PngWriteOptions& options) {
    SPHOCC_TRY_STATUS(CheckWritableImage(file, image));
    if (!std::isfinite(options.exposure) || std::fabs(options.exposure) > 64.0f) {
        return MakeError(file.string(), "exposure must be a finite number of stops in [-64, 64]");
    }
    const float scale = std::exp2(options.exposure);
    std::vector<uint8_t> buffer(image.rgb.size());
    for (size_t i = 0; i < image.rgb.size(); ++i) {
        float v = image.rgb[i] * scale;
        float e = options.encodeSrgb ? LinearToSrgb(v) : (v > 0.0f ? std::min(v, 1.0f) : 0.0f);
        buffer[i] = uint8_t(std::lround(e * 255.0f));
    }
    return WriteFileAtomicWith(file, [&](const fs::path& tmp) -> Status {
        png_image png;
        std::memset(&png, 0, sizeof(png));
        png.version = PNG_IMAGE_VERSION;
        png.width = png_uint_32(image.width);
        png.height = png_uint_32(image.height);
        png.format = PNG_FORMAT_RGB;
        if (!png_image_write_to_file(&png, tmp.c_str(), 0, buffer.data(), 3 * image.width,
                                     nullptr)) {
            std::string msg = png.message;
            png_image_free(&png);
            return MakeError(file.string(), "cannot write PNG: " + msg);
        }
        png_image_free(&png);
        return {};
    });
}

Status WriteImage(const fs::path& file, const Image& image, float exposure) {
    SPHOCC_TRY(ImageFormat format, FormatFromExtension(file));
    if (format == ImageFormat::Exr) return WriteExr(file, image);
    PngWriteOptions options;
    options.exposure = exposure;
    return WritePng(file, image, options);
}

Result<Image> ReadImage(const fs::path& file) {
    SPHOCC_TRY(std::string bytes, ReadFile(file, kMaxImageFileBytes));
    const std::string name = file.string();
    static const unsigned char kPngMagic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    static const unsigned char kExrMagic[4] = {0x76, 0x2f, 0x31, 0x01};
    if (bytes.size() >= 8 && std::memcmp(bytes.data(), kPngMagic, 8) == 0) {
        return ReadPng(bytes, name);
    }
    if (bytes.size() >= 4 && std::memcmp(bytes.data(), kExrMagic, 4) == 0) {
        return ReadExr(bytes, name);
    }
    if (bytes.empty()) return MakeError(name, "file is empty, not an image");
    return MakeError(name, "not an EXR or PNG image (unknown magic number)");
}

Status DecodePng8(const std::string& bytes, const std::string& name, int channels,
                  const std::function<Status(uint32_t, uint32_t)>& checkSize, uint32_t* width,
                  uint32_t* height, std::vector<uint8_t>* pixels) {
    png_image png;
    std::memset(&png, 0, sizeof(png));
    png.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_memory(&png, bytes.data(), bytes.size())) {
        std::string msg = png.message;
        png_image_free(&png);
        return MakeError(name, "cannot read PNG: " + msg);
    }
    Status size = checkSize(png.width, png.height);
    if (!size) {
        png_image_free(&png);
        return size;
    }
    png.format = channels == 4 ? PNG_FORMAT_RGBA : PNG_FORMAT_RGB;
    pixels->assign(PNG_IMAGE_SIZE(png), 0);
    if (!png_image_finish_read(&png, nullptr, pixels->data(), 0, nullptr)) {
        std::string msg = png.message;
        png_image_free(&png);
        return MakeError(name, "cannot read PNG: " + msg);
    }
    *width = png.width;
    *height = png.height;
    png_image_free(&png);
    return {};
}

}  // namespace sphocc

// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The textures of a glTF document (docs/gltf.md, "Textures"): textures[i] -> its image's bytes
// (a data: URI, a file beside the .gltf, or a bufferView of a buffer or of a GLB's BIN chunk),
// decoded, with its sampler's wrap modes. Internal to the glTF scene reader.
#pragma once

#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include <sphocc/image/texture.h>

namespace sphocc {

// A relative URI's path: "%20" and the like decoded (glTF's buffer and image URIs).
std::string PercentDecode(const std::string& uri);

class GltfTextures {
  public:
    // `root` is the document, `folder` the .gltf's folder, `bin` a GLB's BIN chunk (empty
    // otherwise); they must outlive this object.
    GltfTextures(const nlohmann::json& root, std::filesystem::path folder, std::string bin)
        : root_(root), folder_(std::move(folder)), bin_(std::move(bin)) {}
    // textures[index], decoded once. `path` names the field that refers to it in errors, which
    // throw JsonFieldError naming the field at fault ("images[0].uri: t.png: no such file").
    std::shared_ptr<const Texture> Get(const nlohmann::json& index, const std::string& path);

  private:
    std::string ImageBytes(size_t image);
    std::string BufferBytes(size_t buffer, const std::string& path);

    const nlohmann::json& root_;
    std::filesystem::path folder_;
    std::string bin_;
    std::map<size_t, std::shared_ptr<const Texture>> textures_;
    std::map<size_t, std::string> buffers_;
};

}  // namespace sphocc

// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// File I/O that never leaves half a file: outputs go to a temporary name and are renamed.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

#include <sphocc/core/error.h>

namespace sphocc {

// Whole file as bytes; the error names the file (missing, unreadable, a directory, too large).
Result<std::string> ReadFile(const std::filesystem::path& file, size_t maxBytes = size_t(1) << 31);

// Writes `bytes` to `file` atomically: a temporary file beside it, then rename.
Status WriteFileAtomic(const std::filesystem::path& file, std::string_view bytes);

// For writers that need a path (OpenEXR, libpng): `write` writes to the temporary path it is
// given; on success that file is renamed to `file`, on failure it is removed.
Status WriteFileAtomicWith(const std::filesystem::path& file,
                           const std::function<Status(const std::filesystem::path& tmp)>& write);

// Checks that `file` could be created (its directory exists and is writable) before long work.
Status CheckWritable(const std::filesystem::path& file);

// Temporary files in flight are removed by the SIGINT/SIGTERM handler InstallInterruptCleanup()
// installs; the CLI calls it once at start-up.
void InstallInterruptCleanup();

}  // namespace sphocc

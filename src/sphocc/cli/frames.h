// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: 2026 The sphocc authors
// The frames `sphocc render` renders (--frame, --frames) and the file names they go to.
#pragma once

#include <string>
#include <vector>

#include <sphocc/core/error.h>

namespace sphocc::cli {

// "A-B[,C[-D]...]": frames A to B inclusive, then C, ..., in the order given, each in
// 0 .. kMaxFrame, A <= B, none twice. Errors name --frames.
Result<std::vector<int>> ParseFrameList(const std::string& text);

// Whether `path` has a run of '#' (in its file name) for the frame number.
bool HasFramePattern(const std::string& path);

// `path` with its last run of '#' replaced by the frame number, zero-padded to the run's length
// ("out_####.exr", 7 -> "out_0007.exr"); unchanged without a run.
std::string FramePath(const std::string& path, int frame);

}  // namespace sphocc::cli

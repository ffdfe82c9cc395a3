// SPDX-License-Identifier: MIT
// Writing a file so that readers see either its old content or the complete new one.
#pragma once

#include <filesystem>
#include <string_view>

namespace dynchan::io {

/// Writes `content` to a temporary file in the same directory as `path`, flushes it to disk and
/// renames it over `path` (atomic on one file system). On failure the temporary file is removed and
/// std::runtime_error is thrown naming the path and the system's reason; `path` is left untouched.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

}  // namespace dynchan::io

// SPDX-License-Identifier: MIT
// Writing a file so that readers see either its old content or the complete new one.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace dynchan::io {

/// A file's new content, written and flushed to a temporary file beside the file, which commit()
/// renames over it (atomic on one file system). Destroyed without commit(), it removes the
/// temporary file and leaves the file untouched: several outputs can be staged first and committed
/// together, so that a failure to write one leaves none of them behind. A symbolic link is
/// followed: the file it points to is replaced, the link stays. Errors throw std::runtime_error
/// naming the path and the system's reason.
class StagedFile {
 public:
  StagedFile(const std::filesystem::path& path, std::string_view content);
  ~StagedFile();
  StagedFile(StagedFile&& other) noexcept;
  StagedFile& operator=(StagedFile&&) = delete;
  StagedFile(const StagedFile&) = delete;
  StagedFile& operator=(const StagedFile&) = delete;

  /// Renames the temporary file over the target. Call at most once.
  void commit();

 private:
  std::filesystem::path path_;  // as given, for messages
  std::string target_;          // the file replaced: path_, or where its symbolic link points
  std::string tmp_;             // empty once committed or moved from
};

/// StagedFile(path, content).commit(): on failure the temporary file is removed and `path` is left
/// untouched.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

}  // namespace dynchan::io

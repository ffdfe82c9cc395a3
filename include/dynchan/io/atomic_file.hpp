// SPDX-License-Identifier: MIT
// Writing a file so that readers see either its old content or the complete new one.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <string_view>

namespace dynchan::io {

/// A file that cannot be written (a missing folder, a folder in its place, no permission, a full
/// disk): names the path and the system's reason.
class WriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file's new content, written and flushed to a temporary file beside the file, which commit()
/// renames over it (atomic on one file system). Destroyed without commit(), it removes the
/// temporary file and leaves the file untouched: several outputs can be staged first and committed
/// together, so that a failure to write one leaves none of them behind. A symbolic link is
/// followed: the file it points to is replaced, the link stays. Errors throw WriteError.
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
  int slot_ = -1;               // its entry for remove_staged_files(), -1 if none
};

/// Removes the temporary file of every StagedFile not yet committed or destroyed (up to 64 at once
/// are tracked). Async-signal-safe: a program calls it from its SIGINT and SIGTERM handlers so that
/// an interrupted run leaves no temporary files behind.
void remove_staged_files() noexcept;

/// The file a write to `path` replaces: `path` itself, or the end of its chain of symbolic links
/// (which need not exist yet). Throws WriteError for a link that cannot be read or loops.
std::filesystem::path replaced_file(const std::filesystem::path& path);

/// StagedFile(path, content).commit(): on failure (WriteError) the temporary file is removed and
/// `path` is left untouched.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

}  // namespace dynchan::io

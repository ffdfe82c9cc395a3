// SPDX-License-Identifier: MIT
#include "dynchan/io/atomic_file.hpp"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace dynchan::io {

namespace fs = std::filesystem;

namespace {

// The temporary files of live StagedFiles, for remove_staged_files() in a signal handler: fixed
// storage, claimed and released with atomics (no allocation, no lock).
constexpr int kSlots = 64;
constexpr std::size_t kSlotPath = 4096;
struct Slot {
  std::atomic<int> state{0};  // 0 free, 1 being filled, 2 holds a path
  char path[kSlotPath];
};
Slot g_slots[kSlots];

int claim_slot(const std::string& path) {
  if (path.size() >= kSlotPath) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (g_slots[i].state.compare_exchange_strong(expected, 1)) {
      std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
      g_slots[i].state.store(2);
      return i;
    }
  }
  return -1;  // more than kSlots at once: not tracked
}

void release_slot(int slot) {
  if (slot >= 0) g_slots[slot].state.store(0);
}

[[noreturn]] void fail(const fs::path& path, const std::string& what, int err) {
  throw WriteError("cannot write '" + path.string() + "': " + what + ": " + std::strerror(err));
}

}  // namespace

// Relative link targets are taken relative to each link's folder, so that the link is kept and
// its target replaced.
fs::path replaced_file(const fs::path& path) {
  fs::path p = path;
  for (int depth = 0; depth < 40; ++depth) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(p, ec))) return p;
    const fs::path to = fs::read_symlink(p, ec);
    if (ec) fail(path, "cannot read the symbolic link", ec.value());
    p = to.is_absolute() ? to : p.parent_path() / to;
  }
  fail(path, "cannot follow the symbolic link", ELOOP);
}

StagedFile::StagedFile(const fs::path& path, std::string_view content) : path_(path) {
  if (path.empty() || !path.has_filename()) {
    throw WriteError("cannot write '" + path.string() + "': not a file name");
  }
  const fs::path target = replaced_file(path);
  std::error_code ec;
  const fs::file_status status = fs::status(target, ec);
  if (fs::exists(status) && !fs::is_regular_file(status)) {
    throw WriteError("cannot write '" + path.string() + "': " +
                             (fs::is_directory(status) ? "it is a directory" : "not a regular file"));
  }
  target_ = target.string();
  // The temporary file sits beside the target so that rename() stays within one file system; its
  // name (process id and a counter) is unique among concurrent writers, and O_EXCL makes sure.
  // Created with mode 0666 the process's umask applies, as it would to the file written directly;
  // a file being replaced keeps its mode.
  static std::atomic<unsigned> counter{0};
  std::string name = target.filename().string();
  name.insert(name.begin(), '.');  // (not "." + name: GCC 12 warns falsely on that, -Wrestrict)
  std::string tmp;
  int fd = -1;
  for (int attempt = 0; fd < 0; ++attempt) {
    tmp = (target.parent_path() / (name + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++))).string();
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && (errno != EEXIST || attempt >= 100)) fail(path, "cannot create a temporary file", errno);
  }
  slot_ = claim_slot(tmp);
  struct stat old {};
  if (::stat(target_.c_str(), &old) == 0) ::fchmod(fd, old.st_mode & 07777);

  auto abandon = [&](const std::string& what, int err) {
    ::close(fd);
    ::unlink(tmp.c_str());
    release_slot(std::exchange(slot_, -1));
    fail(path, what, err);
  };
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      abandon("write failed", errno);
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) abandon("flush failed", errno);
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    release_slot(std::exchange(slot_, -1));
    fail(path, "close failed", err);
  }
  tmp_ = std::move(tmp);
}

StagedFile::~StagedFile() {
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
  release_slot(slot_);
}

StagedFile::StagedFile(StagedFile&& other) noexcept
    : path_(std::move(other.path_)),
      target_(std::move(other.target_)),
      tmp_(std::exchange(other.tmp_, {})),
      slot_(std::exchange(other.slot_, -1)) {}

void StagedFile::commit() {
  if (tmp_.empty()) throw std::logic_error("StagedFile::commit: nothing staged");
  const bool renamed = std::rename(tmp_.c_str(), target_.c_str()) == 0;
  const int err = errno;
  if (!renamed) ::unlink(tmp_.c_str());
  tmp_.clear();
  release_slot(std::exchange(slot_, -1));
  if (!renamed) fail(path_, "rename failed", err);
}

void remove_staged_files() noexcept {
  for (Slot& slot : g_slots) {
    if (slot.state.load() == 2) ::unlink(slot.path);
  }
}

void write_file_atomically(const fs::path& path, std::string_view content) { StagedFile(path, content).commit(); }

}  // namespace dynchan::io

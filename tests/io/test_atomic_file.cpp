// SPDX-License-Identifier: MIT
// Outputs written whole or not at all: write_file_atomically and StagedFile (io/atomic_file.hpp).
#include "dynchan/io/atomic_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include "testkit/testkit.hpp"

namespace dynchan::io {
namespace {

std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("dynchan_test_atomic_file_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(WriteFileAtomically, WritesAndReplacesContentLeavingNoTemporaryFile) {
  const auto dir = fresh_dir("write");
  const auto file = dir / "out.svg";
  write_file_atomically(file, "first");
  EXPECT_EQ(testkit::read_file(file), "first");
  const std::string big(1 << 20, 'x');
  write_file_atomically(file, big);
  EXPECT_EQ(testkit::read_file(file), big);
  write_file_atomically(file, "");
  EXPECT_EQ(testkit::read_file(file), "");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1) << "only the target remains";
  std::filesystem::remove_all(dir);
}

TEST(WriteFileAtomically, ThrowsNamingThePathWhenTheDirectoryIsMissing) {
  const auto dir = fresh_dir("missing");
  const auto file = dir / "no_such_dir" / "out.svg";
  try {
    write_file_atomically(file, "x");
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(file));
  // A directory in place of the file: rename fails, the temporary file is removed.
  std::filesystem::create_directories(dir / "taken");
  EXPECT_THROW(write_file_atomically(dir / "taken", "x"), std::runtime_error);
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1);
  std::filesystem::remove_all(dir);
}

int count_entries(const std::filesystem::path& dir) {
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++entries;
  return entries;
}

TEST(StagedFile, AFileNotCommittedLeavesNothingAndTheOldContentStays) {
  const auto dir = fresh_dir("staged");
  const auto file = dir / "out.csv";
  write_file_atomically(file, "old");
  {
    const StagedFile staged(file, "new");
    EXPECT_EQ(testkit::read_file(file), "old") << "staged, not yet committed";
    EXPECT_EQ(count_entries(dir), 2) << "the target and its temporary file";
  }
  EXPECT_EQ(testkit::read_file(file), "old");
  EXPECT_EQ(count_entries(dir), 1) << "the temporary file is removed";
  // Two outputs of one command: the second cannot be written, so the first is never committed.
  std::vector<StagedFile> staged;
  staged.emplace_back(dir / "a.csv", "a");
  EXPECT_THROW(staged.emplace_back(dir / "no_such_dir" / "b.json", "b"), std::runtime_error);
  staged.clear();
  EXPECT_FALSE(std::filesystem::exists(dir / "a.csv"));
  EXPECT_EQ(count_entries(dir), 1);
  std::filesystem::remove_all(dir);
}

TEST(StagedFile, ASymbolicLinkIsFollowedAndKept) {
  const auto dir = fresh_dir("link");
  write_file_atomically(dir / "real.json", "old");
  std::filesystem::create_symlink("real.json", dir / "link.json");
  write_file_atomically(dir / "link.json", "new");
  EXPECT_TRUE(std::filesystem::is_symlink(dir / "link.json"));
  EXPECT_EQ(testkit::read_file(dir / "real.json"), "new");
  // A dangling link: the file it names is created.
  std::filesystem::create_symlink("later.json", dir / "dangling.json");
  write_file_atomically(dir / "dangling.json", "made");
  EXPECT_TRUE(std::filesystem::is_symlink(dir / "dangling.json"));
  EXPECT_EQ(testkit::read_file(dir / "later.json"), "made");
  std::filesystem::remove_all(dir);
}

TEST(StagedFile, ANewFileFollowsTheUmaskAndAReplacedFileKeepsItsMode) {
  const auto dir = fresh_dir("umask");
  const ::mode_t before = ::umask(077);
  write_file_atomically(dir / "private.json", "x");
  ::umask(before);
  EXPECT_EQ(std::filesystem::status(dir / "private.json").permissions() & std::filesystem::perms::all,
            std::filesystem::perms::owner_read | std::filesystem::perms::owner_write);
  std::filesystem::permissions(dir / "private.json", std::filesystem::perms::owner_all | std::filesystem::perms::group_read);
  write_file_atomically(dir / "private.json", "y");
  EXPECT_EQ(std::filesystem::status(dir / "private.json").permissions() & std::filesystem::perms::all,
            std::filesystem::perms::owner_all | std::filesystem::perms::group_read);
  std::filesystem::remove_all(dir);
}

TEST(StagedFile, RemoveStagedFilesDeletesTheTemporariesOfEveryLiveOne) {
  // What the CLI's SIGINT/SIGTERM handler calls before dying of the signal.
  const auto dir = fresh_dir("signal");
  {
    const StagedFile a(dir / "a.csv", "a");
    const StagedFile b(dir / "b.json", "b");
    EXPECT_EQ(count_entries(dir), 2);
    remove_staged_files();
    EXPECT_EQ(count_entries(dir), 0) << "both temporary files removed, no target made";
  }
  StagedFile c(dir / "c.json", "c");
  c.commit();
  remove_staged_files();  // a committed file is not touched
  EXPECT_EQ(testkit::read_file(dir / "c.json"), "c");
  std::filesystem::remove_all(dir);
}

TEST(StagedFile, ADeviceIsNeverReplaced) {
  // Renaming a temporary file over /dev/null would replace the device by a regular file (as root).
  EXPECT_THROW(StagedFile("/dev/null", "x"), std::runtime_error);
  EXPECT_TRUE(std::filesystem::is_character_file("/dev/null"));
}

}  // namespace
}  // namespace dynchan::io

// SPDX-License-Identifier: MIT
// Helpers shared by the tests, written once: seeds and counts from the environment, portable
// random numbers, random crowds, printing a failing input, temporary folders and reading a file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

#include <stdlib.h>

#include "dynchan/scenes/random_scene.hpp"
#include "dynchan/scene.hpp"

namespace dynchan::testkit {

/// DYNCHAN_TEST_SEED, or `fallback`.
std::uint64_t test_seed(std::uint64_t fallback = 20190520);
/// DYNCHAN_TEST_COUNT, or `fallback`.
int test_count(int fallback);
/// DYNCHAN_TEST_FIRST (the index of the first seeded case, so that one case can be rerun and timed
/// alone: DYNCHAN_TEST_FIRST=k DYNCHAN_TEST_COUNT=1), or 0.
std::uint64_t test_first();

/// A temporary folder, removed with everything in it when destroyed.
class TempDir {
 public:
  TempDir() {
    std::string templ = (std::filesystem::temp_directory_path() / "dynchan_test_XXXXXX").string();
    if (::mkdtemp(templ.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = templ;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// The whole file, byte for byte ("" when it cannot be opened).
std::string read_file(const std::filesystem::path& path);

using dynchan::CrowdSpec;
using dynchan::Random;
using dynchan::random_crowd;

/// Case k of the static comparison with the brute-force shortest path: 4 to 25 standing
/// pedestrians at 0.02 to 0.06 per m^2, start and goal at the midpoints of opposite sides.
Scene static_comparison_crowd(std::uint64_t seed, int k);

/// Case k of a moving crowd: `fewest` to `fewest` + 29 walking pedestrians at 0.04 to 0.10 per m^2.
Scene moving_crowd(std::uint64_t seed, int k, int fewest);

/// The scene as the JSON accepted by `dynchan plan`, for failure messages.
std::string describe(const Scene& scene);

}  // namespace dynchan::testkit

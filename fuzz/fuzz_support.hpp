// SPDX-License-Identifier: MIT
// Shared by the libFuzzer targets: the fuzz input as a temporary file (the dataset readers take
// paths), and the checks every target applies to what the library returns.
#pragma once

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "dynchan/datasets/datasets.hpp"
#include "dynchan/planner/plan.hpp"
#include "robustness/hostile_scenes.hpp"

namespace dynchan::fuzz {

/// Stops the fuzzer with a message: libFuzzer reports the abort as a crash and saves the input.
[[noreturn]] inline void fail(const std::string& what) {
  std::fprintf(stderr, "fuzz check failed: %s\n", what.c_str());
  std::abort();
}

/// A file in the temporary directory holding the given bytes, removed on destruction. One per
/// process and name (libFuzzer runs inputs one after another in a process).
class TempFile {
 public:
  TempFile(std::string_view name, std::string_view bytes)
      : path_(std::filesystem::temp_directory_path() /
              ("dynchan_fuzz_" + std::to_string(::getpid()) + "_" + std::string(name))) {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) fail("cannot write " + path_.string());
  }
  ~TempFile() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// A data set read from anything must be finite everywhere, and observing it must stay finite.
inline void check_dataset(const Dataset& d) {
  if (d.tracks().empty()) fail("data set without tracks");
  if (!std::isfinite(d.t_first_s()) || !std::isfinite(d.t_last_s()) || d.t_last_s() < d.t_first_s())
    fail("bad time span");
  if (!is_finite(d.bbox().min) || !is_finite(d.bbox().max)) fail("non-finite bounding box");
  for (const Track& t : d.tracks()) {
    if (t.samples.empty()) fail("empty track");
    for (std::size_t i = 0; i < t.samples.size(); ++i) {
      if (!std::isfinite(t.samples[i].t_s) || !is_finite(t.samples[i].position)) fail("non-finite sample");
      if (i > 0 && !(t.samples[i].t_s > t.samples[i - 1].t_s)) fail("times not strictly increasing");
    }
  }
  for (const double f : {0.0, 0.37, 0.5, 1.0}) {
    const double t = d.t_first_s() + f * d.time_span_s();
    for (const Pedestrian& p : d.observe(t)) {
      if (!is_finite(p.position) || !is_finite(p.velocity)) fail("observe() gave a non-finite pedestrian");
    }
  }
  (void)wrap_time(d, d.t_last_s() + 1.5 * d.time_span_s() + 1.0);
}

/// A plan result must pass the hostile-crowd checks (status, reason, every number finite).
inline void check_plan(const PlanResult& r) {
  const std::string problem = testkit::hostile::check_result(r);
  if (!problem.empty()) fail(problem);
}

}  // namespace dynchan::fuzz

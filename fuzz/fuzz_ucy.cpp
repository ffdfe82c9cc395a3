// SPDX-License-Identifier: MIT
// Fuzzes the UCY readers: the input's first three lines are the homography file (read_homography),
// the rest the annotation.vsp (read_ucy). A homography that is rejected is replaced by the identity
// so that the .vsp reader is exercised whatever the first lines hold. Any bytes give valid data or
// a DatasetError.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "dynchan/datasets/datasets.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  std::size_t cut = 0;
  for (int line = 0; line < 3 && cut != std::string_view::npos; ++line) {
    cut = all.find('\n', cut);
    if (cut != std::string_view::npos) ++cut;
  }
  if (cut == std::string_view::npos) cut = all.size();
  const dynchan::fuzz::TempFile h_file("H.txt", all.substr(0, cut));
  const dynchan::fuzz::TempFile vsp_file("annotation.vsp", all.substr(cut));
  dynchan::Homography h;
  try {
    h = dynchan::read_homography(h_file.path());
    for (const auto& row : h.h)
      for (const double x : row)
        if (!std::isfinite(x)) dynchan::fuzz::fail("read_homography accepted a non-finite entry");
  } catch (const dynchan::DatasetError&) {
    h = dynchan::Homography{};
  }
  try {
    dynchan::fuzz::check_dataset(dynchan::read_ucy(vsp_file.path(), h, "fuzz"));
  } catch (const dynchan::DatasetError&) {
  }
  return 0;
}

// SPDX-License-Identifier: MIT
// Fuzzes the plain-text "time_s id x y" reader: any bytes give a valid data set or a DatasetError.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "dynchan/datasets/datasets.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const dynchan::fuzz::TempFile file("tracks.txt", std::string_view(reinterpret_cast<const char*>(data), size));
  try {
    dynchan::fuzz::check_dataset(dynchan::read_text_tracks(file.path(), "fuzz"));
  } catch (const dynchan::DatasetError&) {
  }
  return 0;
}

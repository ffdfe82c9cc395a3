// SPDX-License-Identifier: MIT
// Fuzzes the ETH/BIWI obsmat.txt reader: any bytes give a valid data set or a DatasetError.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "dynchan/datasets/datasets.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const dynchan::fuzz::TempFile file("obsmat.txt", std::string_view(reinterpret_cast<const char*>(data), size));
  try {
    dynchan::fuzz::check_dataset(dynchan::read_biwi(file.path(), 25.0, "fuzz"));
  } catch (const dynchan::DatasetError&) {
  }
  return 0;
}

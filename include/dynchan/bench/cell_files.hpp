// SPDX-License-Identifier: MIT
// A cell's files: written atomically, read whole, and the record of a CSV that a complete cell's
// summary holds.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace dynchan::bench {

namespace fs = std::filesystem;

/// The FNV-1a 64-bit hash of `text` as 16 hex digits (scripts/plot_results.py computes the same).
std::string fnv1a64_hex(std::string_view text);
/// What a cell's summary records of its CSV ("csv_file"): {"bytes": size, "fnv1a64": hash}. A cell
/// is complete only when its CSV still matches it, so a truncated or replaced CSV is run again.
nlohmann::json csv_record(std::string_view csv_text);

/// Writes `text` to `path` atomically, making the parent folders first.
void write_text(const fs::path& path, const std::string& text);

/// Reads a whole file; throws std::runtime_error naming it.
std::string read_text(const fs::path& path);

}  // namespace dynchan::bench

// SPDX-License-Identifier: MIT
// Merging the output folders of shards, or of runs resumed on other machines, into what one run
// gives; and the comparisons that ignore what differs between two runs of one configuration (timing).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dynchan::bench {

namespace fs = std::filesystem;

/// Copies the complete cells of every part into `out` (the parts must share one configuration;
/// a cell in several parts must have equal results, timing excepted), writes the manifest and the
/// aggregates, and returns the manifest. Throws std::runtime_error naming a disagreement.
nlohmann::json merge(const std::vector<fs::path>& parts, const fs::path& out);

/// `j` without its timing fields (plan_time_*, decide_time_*, wall_time_s, rate_hz, provenance, and
/// csv_file, the checksum of a CSV that holds timings),
/// recursively: what must agree between two runs of one configuration.
nlohmann::json without_timing(const nlohmann::json& j);

/// A CSV without its timing columns (those whose names start with plan_time or decide_time).
std::string csv_without_timing(const std::string& csv);

}  // namespace dynchan::bench

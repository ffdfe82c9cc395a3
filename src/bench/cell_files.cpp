// SPDX-License-Identifier: MIT
// A cell's files: where they go, how they are written (atomically) and read, and when they hold
// a complete result.
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "dynchan/io/atomic_file.hpp"
#include "stages.hpp"

namespace dynchan::bench {

using nlohmann::json;

fs::path Cell::csv_path() const { return fs::path(experiment) / group / (planner + ".csv"); }
fs::path Cell::summary_path() const { return fs::path(experiment) / group / (planner + ".json"); }

std::string fnv1a64_hex(std::string_view text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;  // the FNV-1a 64-bit offset basis and prime
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

json csv_record(std::string_view csv_text) { return {{"bytes", csv_text.size()}, {"fnv1a64", fnv1a64_hex(csv_text)}}; }

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path.string() + "'");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_text(const fs::path& path, const std::string& text) {
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  if (ec) throw io::WriteError("cannot make the folder '" + path.parent_path().string() + "': " + ec.message());
  io::write_file_atomically(path, text);
}

json read_summary(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return nullptr;
  try {
    return json::parse(read_text(path));
  } catch (const std::exception&) {
    return nullptr;
  }
}

bool complete_with(const json& summary, const json& params, const fs::path& csv) {
  std::error_code ec;
  if (!summary.is_object() || !summary.contains("cell_params") || summary["cell_params"] != params ||
      !summary.contains("csv_file") || !fs::is_regular_file(csv, ec))
    return false;
  // The CSV must be the one the summary was written with: not truncated, edited or replaced.
  const auto size = fs::file_size(csv, ec);
  if (ec || summary["csv_file"].value("bytes", json()) != size) return false;
  try {
    return csv_record(read_text(csv)) == summary["csv_file"];
  } catch (const std::runtime_error&) {
    return false;
  }
}

}  // namespace dynchan::bench

// SPDX-License-Identifier: MIT
// Merging the output folders of shards (or of interrupted runs) into what one run gives: the
// complete cells of every part, checked to agree where they overlap, timing excepted.
#include "dynchan/bench/merge.hpp"

#include <optional>
#include <sstream>
#include <stdexcept>

#include "dynchan/bench/cell_files.hpp"
#include "stages.hpp"

namespace dynchan::bench {

using nlohmann::json;

json without_timing(const json& j) {
  if (j.is_array()) {
    json out = json::array();
    for (const json& v : j) out.push_back(without_timing(v));
    return out;
  }
  if (!j.is_object()) return j;
  json out = json::object();
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    if (k.rfind("plan_time", 0) == 0 || k.rfind("decide_time", 0) == 0 || k == "wall_time_s" || k == "rate_hz" ||
        k == "provenance" || k == "machine" || k == "command" || k == "csv_file")
      continue;
    out[k] = without_timing(it.value());
  }
  return out;
}

std::string csv_without_timing(const std::string& csv) {
  std::istringstream lines(csv);
  std::string line;
  std::vector<bool> keep;
  std::string out;
  bool header = true;
  while (std::getline(lines, line)) {
    // Split on commas outside quotes.
    std::vector<std::string> fields(1);
    bool quoted = false;
    for (char ch : line) {
      if (ch == '"') quoted = !quoted;
      if (ch == ',' && !quoted) fields.emplace_back();
      else fields.back() += ch;
    }
    if (header) {
      for (const std::string& f : fields) keep.push_back(f.rfind("plan_time", 0) != 0 && f.rfind("decide_time", 0) != 0);
      header = false;
    }
    std::string row;
    for (std::size_t i = 0; i < fields.size(); ++i)
      if (i >= keep.size() || keep[i]) row += (row.empty() ? "" : ",") + fields[i];
    out += row + "\n";
  }
  return out;
}

namespace {

// The parts' manifests, which must agree on the configuration and the cells.
std::vector<json> read_manifests(const std::vector<fs::path>& parts) {
  std::vector<json> manifests;
  for (const fs::path& p : parts) manifests.push_back(read_manifest(p));
  const json& first = manifests.front();
  for (std::size_t i = 1; i < manifests.size(); ++i) {
    if (manifests[i]["config"] != first["config"] || manifests[i]["cells"] != first["cells"]) {
      throw std::runtime_error("'" + parts[i].string() + "' was made with another configuration than '" + parts[0].string() + "'");
    }
  }
  return manifests;
}

// The first part that holds the cell complete, when one does; throws when another part holds it
// complete with other results.
std::optional<std::size_t> choose_part(const std::vector<fs::path>& parts, const Cell& cell, const json& params) {
  std::optional<std::size_t> chosen;
  json chosen_summary;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const json s = read_summary(parts[i] / cell.summary_path());
    if (!complete_with(s, params, parts[i] / cell.csv_path())) continue;
    if (!chosen) {
      chosen = i;
      chosen_summary = s;
    } else if (without_timing(s) != without_timing(chosen_summary) ||
               csv_without_timing(read_text(parts[i] / cell.csv_path())) !=
                   csv_without_timing(read_text(parts[*chosen] / cell.csv_path()))) {
      throw std::runtime_error("cell " + cell.id() + " differs between '" + parts[*chosen].string() + "' and '" +
                               parts[i].string() + "'");
    }
  }
  return chosen;
}

// The parts' commands, each once, joined by " && ".
std::string merged_command(const std::vector<json>& manifests) {
  std::string command;
  for (const json& m : manifests) {
    const std::string c = m.value("command", "");
    if (!c.empty() && command.find(c) == std::string::npos) command += (command.empty() ? "" : " && ") + c;
  }
  return command;
}

}  // namespace

json merge(const std::vector<fs::path>& parts, const fs::path& out) {
  if (parts.empty()) throw std::runtime_error("merge needs at least one part");
  const std::vector<json> manifests = read_manifests(parts);
  const json& first = manifests.front();
  // First choose a part for every cell (and find any that differ), then write: a merge that fails
  // writes nothing, and never into one of its parts.
  std::vector<std::pair<Cell, std::size_t>> chosen_cells;
  for (const json& c : first.at("cells")) {
    const Cell cell{c.at("experiment"), c.at("group"), c.at("planner")};
    if (const std::optional<std::size_t> chosen = choose_part(parts, cell, c.at("params"))) chosen_cells.emplace_back(cell, *chosen);
  }
  for (const auto& [cell, chosen] : chosen_cells) {
    const fs::path& from = parts[chosen];
    std::error_code ec;
    if (fs::equivalent(from, out, ec)) continue;
    write_text(out / cell.csv_path(), read_text(from / cell.csv_path()));
    write_text(out / cell.summary_path(), read_text(from / cell.summary_path()));
  }
  json manifest = first;
  manifest.erase("shard");
  manifest["command"] = merged_command(manifests);
  write_text(out / "manifest.json", manifest.dump(2, ' ', false, json::error_handler_t::replace) + "\n");
  write_aggregates(manifest, out);
  return manifest;
}

}  // namespace dynchan::bench

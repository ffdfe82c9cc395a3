// SPDX-License-Identifier: MIT
// The paper's experiments as a resumable, shardable benchmark: every experiment is split into
// cells (experiment x dataset / sensor range / crowd size x planner), each written to its own
// trials CSV and summary JSON, atomically, so that a rerun skips the finished ones and parts run
// on different machines (shards) merge into the same outputs as one run.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "dynchan/trials/trial.hpp"

namespace dynchan::bench {

namespace fs = std::filesystem;

/// Experiment 1: the planners on the five ETH/UCY sets under the paper's trial protocol.
struct ComparisonConfig {
  std::vector<std::string> datasets{"eth_hotel", "eth_univ", "ucy_univ", "ucy_zara01", "ucy_zara02"};
  /// Every planner, then the omniscient oracle: the reference upper bound, not a baseline to beat.
  std::vector<std::string> planners{"dc", "dc-paper", "gvo", "wait-and-go", "orca", "social-force", "oracle"};
  std::string data_dir;            ///< Folder holding the data sets (not part of the results' identity).
  double start_interval_s = 3.0;   ///< Between start times of the paper's schedule (s); paper: 3 s. [Limit: > 0]
  int start_stride = 1;            ///< Keep every k-th start time of that schedule (1: the full protocol). [Limit: >= 1]
  int max_trials = 0;              ///< Keep at most this many trials of the strided schedule (0: all). [Limit: >= 0]
  std::uint64_t seed = 1;          ///< Trial seeds are seed + trial index, as in paper_schedule.
};

/// Experiment 2: the Dynamic Channel planner on the synthetic crowd with a limited sensor range.
struct ObservabilityConfig {
  /// Sensor ranges (m); +infinity is "unlimited". Paper: 1..10 m by 1, then 15, 20, 25, 30 m and unlimited.
  std::vector<double> ranges_m{1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 15, 20, 25, 30, std::numeric_limits<double>::infinity()};
  std::vector<std::string> planners{"dc", "dc-paper", "gvo", "wait-and-go", "orca", "social-force"};
  int trials = 100;                ///< Trials per range; paper: 100. [Limit: >= 1]
  double warmup_s = 30.0;          ///< Crowd time before each trial starts (s). [Limit: >= 0]
  double time_limit_s = 120.0;     ///< A trial times out after this long (s). [Limit: > 0]
  std::uint64_t seed = 1;          ///< Trial i uses crowd seed seed + i (the same crowds for every range).
};

/// Experiment 3 (beyond the paper): planning time per cycle against crowd size.
struct ScalingConfig {
  std::vector<int> sizes{10, 20, 30, 50, 100, 200, 500, 1000, 2000, 3000};  ///< Crowd sizes. [Limit: >= 1 each]
  std::vector<std::string> planners;  ///< Empty: every planner of planners::planner_names() (not the oracle, which has no cycle to time).
  double density_per_m2 = 0.2;     ///< Crowd density of dynchan::random_crowd (1/m^2). [Limit: > 0]
  int scenes = 5;                  ///< Random scenes per size. [Limit: >= 1]
  int repeats = 3;                 ///< Timed decide() calls per scene and planner. [Limit: >= 1]
  std::uint64_t seed = 1;          ///< Scene k of size n uses seed + k.
};

/// Which experiments, with which parameters.
struct BenchConfig {
  bool comparison = true;
  bool observability = true;
  bool scaling = true;
  ComparisonConfig comparison_config;
  ObservabilityConfig observability_config;
  ScalingConfig scaling_config;
  sim::SimConfig sim;              ///< Shared by every trial (the observability cells override sensor_range_m).
  /// Planner parameter overrides (name, value) for every planner of every experiment, as `dynchan
  /// sim --param` gives them; a planner without one of them is an error. Empty: the defaults.
  std::vector<NamedParam> params;
};

/// The documented quick subset (`dynchan bench paper --quick`): every data set and planner on
/// 2 start times (8 trials), 4 sensor ranges x 4 trials, 3 crowd sizes x 2 scenes.
BenchConfig quick_config(BenchConfig base);

/// Throws std::invalid_argument naming the first field out of range (or an unknown planner).
void validate(const BenchConfig& config);

/// Loads every data set of the comparison from c.data_dir (they stay cached for the run), so that
/// a missing or broken one is reported before any cell runs. Throws std::invalid_argument or
/// DatasetError naming the set.
void load_comparison_datasets(const ComparisonConfig& c);

/// Every parameter that defines the results (not data_dir), as JSON; equal JSON means equal results.
nlohmann::json config_json(const BenchConfig& config);

/// One unit of work and of output.
struct Cell {
  std::string experiment;  ///< "comparison", "observability" or "scaling".
  std::string group;       ///< Data set name, "range_5m" / "range_inf", or "n_100".
  std::string planner;     ///< Planner name.
  [[nodiscard]] std::string id() const { return experiment + "/" + group + "/" + planner; }
  /// The cell's files relative to the output folder: <experiment>/<group>/<planner>.{csv,json}.
  [[nodiscard]] fs::path csv_path() const;
  [[nodiscard]] fs::path summary_path() const;
};

/// Every cell of the configuration, in a fixed order (experiment, group, planner).
std::vector<Cell> all_cells(const BenchConfig& config);

/// Part k (1-based) of n: the cells whose position in all_cells() is k-1 modulo n.
std::vector<Cell> shard_cells(const std::vector<Cell>& cells, int k, int n);

/// The JSON that identifies a cell's results: config of its experiment, sim config, cell names, and the
/// build (version and git commit; uncommitted changes are not seen: use a fresh --out after editing).
nlohmann::json cell_params(const BenchConfig& config, const Cell& cell);

/// True when out/<cell>.json exists, parses, was made with exactly cell_params(), and the cell's CSV
/// is the one it records (csv_record(): size and checksum).
bool cell_complete(const BenchConfig& config, const Cell& cell, const fs::path& out);

/// Progress of the trials of one cell: (done, total).
using CellProgress = std::function<void(int, int)>;

/// Runs one cell and writes its CSV, then its summary JSON (each atomically; the JSON last, so
/// that a complete JSON means a complete cell). Scaling cells time decide() on one thread; trial
/// cells run over `jobs` threads with results identical to one. Returns the wall time (s).
double run_cell(const BenchConfig& config, const Cell& cell, const fs::path& out, int jobs,
                const CellProgress& progress = {});

/// manifest.json: the configuration, the command, and every cell (all of them, not just a
/// shard's) with its cell_params().
nlohmann::json manifest_json(const BenchConfig& config, const std::string& command);

/// The experiments a manifest holds, in order ("comparison", "observability", "scaling").
std::vector<std::string> manifest_experiments(const nlohmann::json& manifest);

/// The aggregate of one experiment from the cell files under `out`: {experiment, config, command,
/// provenance, cells: [summary of each complete cell], missing: [cell ids], complete}.
nlohmann::json aggregate(const nlohmann::json& manifest, const std::string& experiment, const fs::path& out);

/// Writes <experiment>.json for every experiment of the manifest; returns them.
std::vector<nlohmann::json> write_aggregates(const nlohmann::json& manifest, const fs::path& out);

/// Reads <dir>/manifest.json; throws std::runtime_error when it is missing or unreadable.
nlohmann::json read_manifest(const fs::path& dir);

}  // namespace dynchan::bench

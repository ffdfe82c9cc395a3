// SPDX-License-Identifier: MIT
// One experiment of the benchmark as a type: its parameters' checks and JSON, its cells (groups x
// planners), what a cell's results rest on, how one cell runs, and what its report needs. The comparison, the
// observability and the scaling experiments implement it (src/bench/comparison.cpp,
// observability.cpp, scaling.cpp); experiments.hpp runs any of them through it.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "dynchan/bench/experiments.hpp"
#include "dynchan/bench/report.hpp"

namespace dynchan::bench {

/// What one cell's run gives: its summary JSON (run_cell() adds csv_file, cell_params and
/// wall_time_s) and its CSV.
struct CellOutput {
  nlohmann::json summary;
  std::string csv;
};

class Experiment {
 public:
  virtual ~Experiment() = default;
  /// "comparison", "observability" or "scaling": the cells' first folder, the aggregate's file
  /// name (<name>.json) and the `dynchan bench` subcommand.
  [[nodiscard]] virtual std::string_view name() const = 0;
  /// One line for `dynchan bench --help`.
  [[nodiscard]] virtual std::string_view description() const = 0;
  /// Whether `config` runs this experiment, and the switch for it.
  [[nodiscard]] virtual bool enabled(const BenchConfig& config) const = 0;
  virtual void enable(BenchConfig& config, bool on) const = 0;
  /// Replaces the experiment's planners.
  virtual void set_planners(BenchConfig& config, std::vector<std::string> planners) const = 0;
  /// Throws std::invalid_argument naming the first of its fields out of range (or an unknown planner).
  virtual void validate(const BenchConfig& config) const = 0;
  /// Its parameters as JSON (the manifest's config.<name>).
  [[nodiscard]] virtual nlohmann::json config_json(const BenchConfig& config) const = 0;
  /// Its groups (data sets, sensor ranges, crowd sizes) and its planners, in the config's order.
  [[nodiscard]] virtual std::vector<std::string> groups(const BenchConfig& config) const = 0;
  [[nodiscard]] virtual std::vector<std::string> planners(const BenchConfig& config) const = 0;
  /// Adds to a cell's params (its names, planner parameters and build already there) what else its
  /// results rest on. Throws std::invalid_argument for a group the config does not have.
  virtual void add_cell_params(const BenchConfig& config, const Cell& cell, nlohmann::json& params) const = 0;
  /// Runs one cell: trial cells over `jobs` threads with results identical to one.
  [[nodiscard]] virtual CellOutput run_cell(const BenchConfig& config, const Cell& cell, int jobs,
                                            const CellProgress& progress) const = 0;

  /// The figures scripts/plot_results.py draws for it (names without extension): its name.
  [[nodiscard]] virtual std::vector<std::string> figures() const { return {std::string(name())}; }
  /// Adds to the report's input what the report needs beyond the experiment's aggregate, read from
  /// the output folder `out`; nothing by default. Throws std::runtime_error naming a file that
  /// cannot be read or joined.
  virtual void add_report_input(const nlohmann::json& aggregate, const fs::path& out, ReportInput& input) const {
    (void)aggregate, (void)out, (void)input;
  }

  /// Every cell: each group with each planner, in that order.
  [[nodiscard]] std::vector<Cell> cells(const BenchConfig& config) const;
};

/// The experiments, in the order they run and report: comparison, observability, scaling.
std::span<const Experiment* const> experiments();

/// The experiment of that name; throws std::invalid_argument for another.
const Experiment& experiment(std::string_view name);

/// Chooses the experiments of `dynchan bench WHICH`: "paper" (all of them) or one experiment's name.
/// Throws std::invalid_argument for another name.
void select_experiments(BenchConfig& config, std::string_view which);

/// Sets the planners of what `dynchan bench WHICH --planners` names: the comparison's for "paper",
/// else those of the experiment `which`.
void set_planners(BenchConfig& config, std::string_view which, std::vector<std::string> planners);

}  // namespace dynchan::bench

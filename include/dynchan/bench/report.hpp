// SPDX-License-Identifier: MIT
// The results report (docs/results.md): tables from the aggregate JSON of each experiment, the
// figures made by scripts/plot_results.py, and the paper's claims held against the numbers.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace dynchan::bench {

/// How one of the paper's claims fares in our measurements.
enum class Verdict {
  holds,         ///< The measurements agree.
  partly,        ///< Some of it holds (e.g. on some data sets, or the direction but not the size).
  fails,         ///< The measurements contradict it.
  not_measured,  ///< The experiment it needs was not run (or is incomplete).
};

/// "holds", "partly", "does not hold" or "not measured".
std::string to_string(Verdict verdict);

/// One claim, its verdict and the numbers behind it.
struct Claim {
  std::string claim;     ///< The paper's statement, shortened.
  Verdict verdict = Verdict::not_measured;
  std::string evidence;  ///< The measured numbers, in words.
  std::string why;       ///< When it does not hold: what the measurements show of why (empty otherwise).
};

/// The paper's five claims held against the aggregates (comparison, scaling; either may be null):
/// highest success on every set; up to 6x GVO's success on the most crowded set; travel time below
/// wait-and-go; planning cheaper than GVO; 50 Hz with over 50 pedestrians and 100 Hz under 30.
std::vector<Claim> evaluate_claims(const nlohmann::json& comparison, const nlohmann::json& scaling);

/// The comparison's planners against the omniscient oracle, trial by trial: for every data set with
/// an oracle cell and every other planner of it, read from the cells' trial CSVs under `out`
/// (<comparison>/<set>/<planner>.csv), an entry {"group", "planner", "trials", "successes" (the
/// planner's, over every trial), "oracle_solved" (trials
/// the oracle succeeds in), "success_on_solved" (the planner's successes among them), "both"
/// (trials both succeed in), "travel_time_mean_s" and "oracle_travel_time_mean_s" over those, and
/// "travel_time_ratio_mean" (the mean of planner / oracle travel time over them)}. An empty array
/// when no oracle ran; throws std::runtime_error naming a CSV that cannot be read or whose trials
/// differ from the oracle's.
nlohmann::json oracle_joins(const nlohmann::json& comparison, const std::filesystem::path& out);

/// What the report is made from.
struct ReportInput {
  nlohmann::json manifest;                  ///< manifest.json of the run.
  std::vector<nlohmann::json> aggregates;   ///< <experiment>.json of each experiment.
  nlohmann::json oracle = nlohmann::json::array();  ///< oracle_joins() of the comparison.
  std::string figures_dir;                  ///< Figures folder relative to the report, e.g. "results".
  std::vector<std::string> figures;         ///< Figure names present (without extension), e.g. "comparison".
};

/// The report as Markdown.
std::string report_markdown(const ReportInput& input);

}  // namespace dynchan::bench

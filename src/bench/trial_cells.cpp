// SPDX-License-Identifier: MIT
// The cells made of trials (the comparison's and the observability's): the trials run, their
// summary and their CSV.
#include <algorithm>

#include "dynchan/io/results.hpp"
#include "dynchan/stats.hpp"
#include "dynchan/trials/named_trials.hpp"
#include "dynchan/trials/oracle.hpp"
#include "stages.hpp"

namespace dynchan::bench {

namespace {

using nlohmann::json;

// Cycles binned by the number of pedestrians given to the planner, with their planning time.
json plan_time_by_peds(const std::vector<sim::TrialResult>& results) {
  static const std::vector<int> edges{0, 10, 20, 30, 50, 100, 200};
  std::vector<std::vector<double>> bins(edges.size());
  for (const sim::TrialResult& r : results) {
    for (std::size_t i = 0; i < r.plan_times_us.size() && i < r.peds_per_cycle.size(); ++i) {
      const int k = r.peds_per_cycle[i];
      std::size_t b = edges.size() - 1;
      while (b > 0 && k < edges[b]) --b;
      bins[b].push_back(r.plan_times_us[i]);
    }
  }
  json out = json::array();
  for (std::size_t b = 0; b < edges.size(); ++b) {
    json bin{{"peds_min", edges[b]}, {"peds_max", b + 1 < edges.size() ? json(edges[b + 1] - 1) : json(nullptr)},
             {"cycles", bins[b].size()}};
    if (!bins[b].empty()) {
      stats::Moments m;
      for (double t : bins[b]) m.add(t);
      bin["plan_time_mean_us"] = m.mean();
      bin["plan_time_p99_us"] = stats::quantile(bins[b], 0.99);
    }
    out.push_back(bin);
  }
  return out;
}

}  // namespace

CellOutput run_trial_cell(const BenchConfig& b, const Cell& cell, const TrialCell& t, int jobs, const CellProgress& progress) {
  const auto results = sim::run_named_trials(cell.planner, b.params, t.specs, t.crowds, t.sim, jobs, progress);
  json summary = io::summary_json(t.crowd_name, cell.planner, sim::named_planner_params(cell.planner, b.params), t.sim,
                                  results, t.seed);
  summary["experiment"] = cell.experiment;
  summary["cell"] = cell.id();
  summary["protocol_trials"] = t.protocol_trials;
  summary["plan_time_by_peds"] = plan_time_by_peds(results);
  return {summary, io::trials_csv(results)};
}

}  // namespace dynchan::bench

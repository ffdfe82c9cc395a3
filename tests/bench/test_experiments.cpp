// SPDX-License-Identifier: MIT
// The bench layer: cells, shards, completeness, the cell files' contract, timing-blind comparison
// and merging shards into what one run gives.
#include <gtest/gtest.h>

#include <cstdlib>
#include <set>

#include "dynchan/bench/cell_files.hpp"
#include "dynchan/bench/experiment.hpp"
#include "dynchan/bench/experiments.hpp"
#include "dynchan/bench/merge.hpp"
#include "dynchan/io/results.hpp"
#include "dynchan/planners/registry.hpp"
#include "testkit/testkit.hpp"

namespace dynchan::bench {
namespace {

using nlohmann::json;

using testkit::TempDir;

// Synthetic experiments only (no data sets needed), small enough for a unit test.
BenchConfig tiny_config() {
  BenchConfig c;
  c.comparison = false;
  c.observability_config.ranges_m = {3.0, std::numeric_limits<double>::infinity()};
  c.observability_config.trials = 2;
  c.observability_config.warmup_s = 10.0;
  c.observability_config.time_limit_s = 8.0;
  c.scaling_config.sizes = {5, 40};
  c.scaling_config.planners = {"dc", "wait-and-go"};
  c.scaling_config.scenes = 2;
  c.scaling_config.repeats = 2;
  return c;
}

void run_all(const BenchConfig& c, const std::vector<Cell>& cells, const fs::path& out) {
  for (const Cell& cell : cells) run_cell(c, cell, out, 2);
}

TEST(BenchCells, EveryExperimentGroupAndPlannerHasExactlyOneCell) {
  BenchConfig c;
  const auto cells = all_cells(c);
  // Every planner by default, in the comparison (and the oracle) and at every sensor range; scaling
  // times every planner.
  const std::size_t planners = c.observability_config.planners.size();
  ASSERT_EQ(planners, 6u);
  ASSERT_EQ(c.comparison_config.planners.size(), planners + 1);
  EXPECT_EQ(c.comparison_config.planners.back(), "oracle");
  const std::size_t expected = 5 * (planners + 1) + 15 * planners + 10 * planners::planner_names().size();
  ASSERT_EQ(cells.size(), expected);
  std::set<std::string> ids;
  for (const Cell& cell : cells) EXPECT_TRUE(ids.insert(cell.id()).second) << cell.id();
  EXPECT_TRUE(ids.contains("comparison/ucy_univ/wait-and-go"));
  EXPECT_TRUE(ids.contains("comparison/ucy_univ/oracle"));
  EXPECT_FALSE(ids.contains("scaling/n_10/oracle")) << "the oracle has no planning cycle to time";
  EXPECT_TRUE(ids.contains("observability/range_15m/dc"));
  EXPECT_TRUE(ids.contains("observability/range_inf/dc"));
  EXPECT_TRUE(ids.contains("scaling/n_3000/social-force"));
  EXPECT_EQ(cells.front().csv_path(), fs::path("comparison/eth_hotel/dc.csv"));
}

TEST(BenchExperiments, EachIsFoundByItsNameAndPaperSelectsThemAll) {
  std::vector<std::string> names;
  for (const Experiment* e : experiments()) names.emplace_back(e->name());
  EXPECT_EQ(names, (std::vector<std::string>{"comparison", "observability", "scaling"}));
  for (const std::string& name : names) {
    EXPECT_EQ(experiment(name).name(), name);
    BenchConfig c;
    select_experiments(c, name);
    for (const Experiment* e : experiments()) EXPECT_EQ(e->enabled(c), e->name() == name) << name << " / " << e->name();
    for (const Cell& cell : all_cells(c)) EXPECT_EQ(cell.experiment, name) << cell.id();
  }
  BenchConfig c;
  c.comparison = c.observability = c.scaling = false;
  select_experiments(c, "paper");
  EXPECT_TRUE(c.comparison && c.observability && c.scaling);
  EXPECT_THROW(select_experiments(c, "no-such-experiment"), std::invalid_argument);
  EXPECT_THROW(experiment("paper"), std::invalid_argument) << "paper is every experiment, not one";
}

TEST(BenchExperiments, PlannersGivenForThePaperRunAreTheComparisons) {
  BenchConfig c;
  const BenchConfig defaults;
  set_planners(c, "paper", {"gvo"});
  EXPECT_EQ(c.comparison_config.planners, std::vector<std::string>{"gvo"});
  EXPECT_EQ(c.observability_config.planners, defaults.observability_config.planners);
  set_planners(c, "scaling", {"dc"});
  EXPECT_EQ(c.scaling_config.planners, std::vector<std::string>{"dc"});
  EXPECT_EQ(experiment("scaling").planners(c), std::vector<std::string>{"dc"});
}

TEST(BenchCells, ShardsAreDisjointAndTogetherCoverEveryCell) {
  const auto cells = all_cells(BenchConfig{});
  const int count = testkit::test_count(12);
  for (int n = 1; n <= count; ++n) {
    std::multiset<std::string> seen;
    for (int k = 1; k <= n; ++k)
      for (const Cell& c : shard_cells(cells, k, n)) seen.insert(c.id());
    ASSERT_EQ(seen.size(), cells.size()) << "n = " << n;
    for (const Cell& c : cells) EXPECT_EQ(seen.count(c.id()), 1u) << c.id() << " with n = " << n;
  }
  EXPECT_THROW(shard_cells(cells, 0, 2), std::invalid_argument);
  EXPECT_THROW(shard_cells(cells, 3, 2), std::invalid_argument);
}

TEST(BenchConfigs, BadParametersAreRejectedByName) {
  const auto message = [](BenchConfig c) {
    try {
      validate(c);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  BenchConfig c;
  c.comparison_config.start_stride = 0;
  EXPECT_NE(message(c).find("start_stride"), std::string::npos) << message(c);
  c = BenchConfig{};
  c.comparison_config.planners = {"dc", "no-such-planner"};
  EXPECT_NE(message(c).find("no-such-planner"), std::string::npos) << message(c);
  c = BenchConfig{};
  c.comparison_config.planners = {"dc", "dc"};
  EXPECT_NE(message(c).find("twice"), std::string::npos) << message(c);
  c = BenchConfig{};
  c.observability_config.ranges_m = {0.0};
  EXPECT_NE(message(c).find("sensor ranges"), std::string::npos) << message(c);
  c = BenchConfig{};
  c.scaling_config.sizes = {0};
  EXPECT_NE(message(c).find("crowd sizes"), std::string::npos) << message(c);
  c = BenchConfig{};
  c.scaling_config.planners = {"dc", "oracle"};
  EXPECT_NE(message(c).find("oracle has none"), std::string::npos) << message(c);
  c = BenchConfig{};
  c.comparison = c.observability = c.scaling = false;
  EXPECT_NE(message(c).find("at least one experiment"), std::string::npos);
  EXPECT_EQ(message(BenchConfig{}), "accepted");
  EXPECT_EQ(message(quick_config(BenchConfig{})), "accepted");
}

TEST(BenchCells, CellParamsNameEveryParameterThatChangesTheResults) {
  const BenchConfig a = tiny_config();
  BenchConfig b = a;
  b.sim.collision_distance_m = 0.8;
  const Cell cell{"observability", "range_3m", "dc"};
  EXPECT_NE(cell_params(a, cell), cell_params(b, cell));
  b = a;
  b.observability_config.seed = 7;
  EXPECT_NE(cell_params(a, cell), cell_params(b, cell));
  b = a;
  b.observability_config.ranges_m.push_back(20.0);  // other cells do not change this one
  EXPECT_EQ(cell_params(a, cell), cell_params(b, cell));
  EXPECT_EQ(cell_params(a, cell)["range_m"], 3.0);
  EXPECT_TRUE(cell_params(a, cell)["planner_params"].contains("d_thresh"));
  EXPECT_THROW(cell_params(a, Cell{"observability", "range_4m", "dc"}), std::invalid_argument);
}

TEST(BenchConfigs, PlannerOverridesChangeTheCellsParametersAndTheConfigurationOnlyWhenGiven) {
  const BenchConfig a = tiny_config();
  BenchConfig b = a;
  b.params = {{"horizon_s", 4.0}};
  const Cell cell{"observability", "range_3m", "dc"};
  EXPECT_NE(cell_params(a, cell), cell_params(b, cell));
  EXPECT_EQ(cell_params(b, cell)["planner_params"]["horizon_s"], 4.0);
  EXPECT_FALSE(config_json(a).contains("params"));  // runs with the defaults keep their configuration
  EXPECT_EQ(config_json(b)["params"]["horizon_s"], 4.0);
  b.params = {{"k_threat_s", 0.2}};  // dc has it, wait-and-go (a scaling planner) does not
  try {
    validate(b);
    FAIL() << "a parameter one planner lacks was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("k_threat_s"), std::string::npos) << e.what();
  }
}

TEST(BenchRun, ACellWritesItsCsvAndASummaryWithProvenanceSeedAndParameters) {
  TempDir dir;
  const BenchConfig c = tiny_config();
  const Cell obs{"observability", "range_3m", "dc"};
  run_cell(c, obs, dir.path(), 2);
  const json s = json::parse(read_text(dir.path() / obs.summary_path()));
  for (const char* k : {"provenance", "seed", "params", "cell_params", "trials", "success_rate", "plan_time_by_peds", "range_m"})
    EXPECT_TRUE(s.contains(k)) << k;
  EXPECT_EQ(s["trials"], 2);
  EXPECT_EQ(s["params"]["sim"]["sensor_range_m"], 3.0);
  EXPECT_TRUE(s["provenance"].contains("git_commit"));
  const std::string csv = read_text(dir.path() / obs.csv_path());
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3) << csv;  // header and two trials

  const Cell sc{"scaling", "n_40", "dc"};
  run_cell(c, sc, dir.path(), 1);
  const json t = json::parse(read_text(dir.path() / sc.summary_path()));
  EXPECT_EQ(t["samples"], 4);  // 2 scenes x 2 repeats
  EXPECT_GT(t["decide_time_mean_us"].get<double>(), 0.0);
  EXPECT_EQ(t["n"], 40);
}

TEST(BenchRun, AnOracleCellIsScoredAndWrittenLikeAPlannersCell) {
  TempDir dir;
  BenchConfig c = tiny_config();
  c.observability_config.planners = {"dc", "oracle"};
  const Cell cell{"observability", "range_3m", "oracle"};
  EXPECT_EQ(cell_params(c, cell)["planner_params"], (json{{"cell_m", 0.05}}));
  run_cell(c, cell, dir.path(), 2);
  EXPECT_TRUE(cell_complete(c, cell, dir.path()));
  const json s = json::parse(read_text(dir.path() / cell.summary_path()));
  EXPECT_EQ(s["planner"], "oracle");
  EXPECT_EQ(s["trials"], 2);
  EXPECT_EQ(s["error_rate"], 0.0);
  const std::string csv = read_text(dir.path() / cell.csv_path());
  std::string header;
  for (const std::string& column : io::trial_csv_columns()) header += (header.empty() ? "" : ",") + column;
  EXPECT_EQ(csv.substr(0, csv.find('\n')), header) << "the planners' columns";
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3) << csv;  // header and two trials
}

TEST(BenchRun, ACellIsCompleteOnlyWhenItsSummaryParsesAndMatchesItsParameters) {
  TempDir dir;
  BenchConfig c = tiny_config();
  const Cell cell{"scaling", "n_5", "wait-and-go"};
  EXPECT_FALSE(cell_complete(c, cell, dir.path()));
  run_cell(c, cell, dir.path(), 1);
  EXPECT_TRUE(cell_complete(c, cell, dir.path()));
  BenchConfig other = c;
  other.scaling_config.repeats = 3;
  EXPECT_FALSE(cell_complete(other, cell, dir.path())) << "made with other parameters";
  const std::string text = read_text(dir.path() / cell.summary_path());
  write_text(dir.path() / cell.summary_path(), text.substr(0, text.size() / 2));
  EXPECT_FALSE(cell_complete(c, cell, dir.path())) << "a truncated summary is not complete";
  write_text(dir.path() / cell.summary_path(), text);
  fs::remove(dir.path() / cell.csv_path());
  EXPECT_FALSE(cell_complete(c, cell, dir.path())) << "no CSV";
}

TEST(BenchTiming, TimingFieldsAndColumnsAreDroppedAndNothingElse) {
  const json j = {{"success_rate", 0.5},
                  {"plan_time_mean_us", 3.0},
                  {"wall_time_s", 1.0},
                  {"provenance", {{"machine", "x"}}},
                  {"cells", {{{"decide_time_mean_us", 2.0}, {"n", 10}, {"rate_hz", 5.0}}}}};
  const json expected = {{"success_rate", 0.5}, {"cells", {{{"n", 10}}}}};
  EXPECT_EQ(without_timing(j), expected);
  EXPECT_EQ(csv_without_timing("trial,plan_time_mean_us,reason,plan_time_max_us\n0,12,\"a,b\",3\n"), "trial,reason\n0,\"a,b\"\n");
  EXPECT_EQ(csv_without_timing("n,decide_time_us\n5,1.5\n"), "n\n5\n");
}

TEST(BenchMerge, TwoShardsMergeIntoTheSameOutputsAsOneRunTimingExcepted) {
  TempDir full, part1, part2, merged;
  const BenchConfig c = tiny_config();
  const json manifest = manifest_json(c, "test");
  const auto cells = all_cells(c);
  run_all(c, cells, full.path());
  write_text(full.path() / "manifest.json", manifest.dump());
  write_aggregates(manifest, full.path());
  for (int k = 1; k <= 2; ++k) {
    const fs::path& p = k == 1 ? part1.path() : part2.path();
    run_all(c, shard_cells(cells, k, 2), p);
    json m = manifest;
    m["shard"] = std::to_string(k) + "/2";
    write_text(p / "manifest.json", m.dump());
  }
  merge({part1.path(), part2.path()}, merged.path());
  for (const Cell& cell : cells) {
    SCOPED_TRACE(cell.id());
    EXPECT_EQ(csv_without_timing(read_text(merged.path() / cell.csv_path())),
              csv_without_timing(read_text(full.path() / cell.csv_path())));
    EXPECT_EQ(without_timing(json::parse(read_text(merged.path() / cell.summary_path()))),
              without_timing(json::parse(read_text(full.path() / cell.summary_path()))));
  }
  for (const std::string e : {"observability", "scaling"}) {
    const json a = json::parse(read_text(full.path() / (e + ".json")));
    const json b = json::parse(read_text(merged.path() / (e + ".json")));
    EXPECT_TRUE(b["complete"].get<bool>()) << e;
    EXPECT_EQ(without_timing(a), without_timing(b)) << e;
  }
}

TEST(BenchMerge, AnAggregateOfAShardListsTheCellsItLacks) {
  TempDir part;
  const BenchConfig c = tiny_config();
  const json manifest = manifest_json(c, "test");
  run_all(c, shard_cells(all_cells(c), 1, 2), part.path());
  const json agg = aggregate(manifest, "scaling", part.path());
  EXPECT_FALSE(agg["complete"].get<bool>());
  EXPECT_EQ(agg["cells"].size() + agg["missing"].size(), 4u);
  EXPECT_FALSE(agg["missing"].empty());
}

TEST(BenchMerge, PartsOfDifferentConfigurationsAreRefused) {
  TempDir a, b, out;
  BenchConfig c = tiny_config();
  write_text(a.path() / "manifest.json", manifest_json(c, "a").dump());
  c.scaling_config.seed = 99;
  write_text(b.path() / "manifest.json", manifest_json(c, "b").dump());
  try {
    merge({a.path(), b.path()}, out.path());
    FAIL() << "merged parts of different configurations";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("another configuration"), std::string::npos) << e.what();
  }
  EXPECT_THROW(merge({out.path() / "none"}, out.path()), std::runtime_error);
}

}  // namespace
}  // namespace dynchan::bench

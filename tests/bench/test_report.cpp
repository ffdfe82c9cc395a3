// SPDX-License-Identifier: MIT
// The paper's claims held against made-up aggregates, and the report's Markdown.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>
#include <vector>

#include "dynchan/bench/report.hpp"
#include "dynchan/planners/dc_planner.hpp"
#include "testkit/testkit.hpp"

namespace dynchan::bench {
namespace {

using nlohmann::json;

json comparison_cell(const std::string& d, const std::string& p, double success, double travel, double plan_us, double peds) {
  return {{"group", d},
          {"planner", p},
          {"dataset", d},
          {"trials", 10},
          {"protocol_trials", 40},
          {"success_rate", success},
          {"collision_rate", 1 - success},
          {"timeout_rate", 0.0},
          {"travel_time_mean_s", travel},
          {"travel_time_std_s", 1.0},
          {"plan_time_mean_us", plan_us},
          {"plan_time_std_us", 1.0},
          {"peds_per_frame_mean", peds},
          {"peds_per_frame_std", 1.0},
          {"spl_mean", success},
          {"min_distance_mean_m", 1.5},
          {"plan_time_by_peds",
           {{{"peds_min", 0}, {"peds_max", 9}, {"cycles", 100}, {"plan_time_mean_us", plan_us}},
            {{"peds_min", 50}, {"peds_max", 99}, {"cycles", 0}}}}};
}

// Two sets; `dc_success_b` on the crowded one (b), GVO 0.125 there.
json comparison(double dc_success_b, double dc_travel_a) {
  json cells = json::array();
  cells.push_back(comparison_cell("a", "dc", 0.9, dc_travel_a, 100, 5));
  cells.push_back(comparison_cell("a", "gvo", 0.8, 20, 900, 5));
  cells.push_back(comparison_cell("a", "wait-and-go", 0.7, 15, 1, 5));
  cells.push_back(comparison_cell("b", "dc", dc_success_b, 12, 300, 30));
  cells.push_back(comparison_cell("b", "gvo", 0.125, 25, 800, 30));
  cells.push_back(comparison_cell("b", "wait-and-go", 0.05, 16, 1, 30));
  return {{"experiment", "comparison"},
          {"config", {{"datasets", {"a", "b"}}, {"planners", {"dc", "gvo", "wait-and-go"}}, {"start_interval_s", 3.0}, {"start_stride", 1}, {"max_trials", 0}}},
          {"sim", {{"collision_distance_m", 1.0}}},
          {"cells", cells},
          {"missing", json::array()},
          {"complete", true},
          {"provenance", {{"dynchan_version", "0.1.0"}, {"git_commit", "abc"}, {"compiler", "gcc"}, {"machine", {{"hostname", "h"}, {"hardware_threads", 2}}}}}};
}

json scaling(double dc_ms_at_20, double dc_ms_at_100) {
  json cells = json::array();
  for (const auto& [n, ms] : {std::pair{20, dc_ms_at_20}, std::pair{100, dc_ms_at_100}}) {
    cells.push_back({{"group", "n_" + std::to_string(n)}, {"planner", "dc"}, {"n", n}, {"decide_time_mean_us", ms * 1000}, {"decide_time_std_us", 1.0}, {"rate_hz", 1000 / ms}});
    cells.push_back({{"group", "n_" + std::to_string(n)}, {"planner", "gvo"}, {"n", n}, {"decide_time_mean_us", 50000.0}, {"decide_time_std_us", 1.0}, {"rate_hz", 20.0}});
  }
  return {{"experiment", "scaling"},
          {"config", {{"sizes", {20, 100}}, {"planners", {"dc", "gvo"}}, {"density_per_m2", 0.2}, {"scenes", 2}, {"repeats", 1}}},
          {"cells", cells},
          {"missing", json::array()},
          {"complete", true}};
}

Verdict verdict_of(const std::vector<Claim>& claims, std::size_t i) { return claims.at(i).verdict; }

TEST(Claims, AllHoldWhenTheMeasurementsAgreeWithThePaper) {
  const auto claims = evaluate_claims(comparison(0.75, 10), scaling(2, 8));
  ASSERT_EQ(claims.size(), 5u);
  for (const Claim& c : claims) {
    EXPECT_EQ(c.verdict, Verdict::holds) << c.claim << ": " << c.evidence;
    EXPECT_TRUE(c.why.empty()) << c.claim << ": a claim that holds needs no why: " << c.why;
  }
  EXPECT_NE(claims[1].evidence.find("6.00x"), std::string::npos) << claims[1].evidence;
  EXPECT_NE(claims[1].evidence.find("b (30.0)"), std::string::npos) << "the most crowded set is named: " << claims[1].evidence;
}

TEST(Claims, AreReportedAsNotHoldingWhenTheMeasurementsDisagree) {
  const auto claims = evaluate_claims(comparison(0.0625, 30), scaling(15, 40));
  EXPECT_EQ(verdict_of(claims, 0), Verdict::partly) << claims[0].evidence;  // best on a, not on b
  EXPECT_NE(claims[0].evidence.find("**lower**"), std::string::npos);
  EXPECT_EQ(verdict_of(claims, 1), Verdict::fails) << claims[1].evidence;  // 0.5x GVO
  EXPECT_EQ(verdict_of(claims, 2), Verdict::partly) << claims[2].evidence;  // slower than wait-and-go on a
  EXPECT_EQ(verdict_of(claims, 3), Verdict::holds) << claims[3].evidence;
  EXPECT_EQ(verdict_of(claims, 4), Verdict::fails) << claims[4].evidence;  // 15 ms at 20, 40 ms at 100
  // The factor against gvo, and the travel times over each planner's own successes, say why.
  EXPECT_NE(claims[1].why.find("our gvo, which succeeds in"), std::string::npos) << claims[1].why;
  EXPECT_NE(claims[2].why.find("own successes"), std::string::npos) << claims[2].why;
  EXPECT_TRUE(claims[3].why.empty()) << claims[3].why;
}

TEST(Claims, SayHowMuchOfTheMostCrowdedSetTheOracleSolves) {
  json with_oracle = comparison(0.0625, 30);
  for (const char* d : {"a", "b"}) with_oracle["cells"].push_back(comparison_cell(d, "oracle", 0.5, 9, 0, 5));
  const auto claims = evaluate_claims(with_oracle, scaling(2, 8));
  EXPECT_NE(claims[1].why.find("the omniscient oracle solves 50.0%"), std::string::npos) << claims[1].why;
}

TEST(Claims, TheOracleIsAReferenceNotARivalOfTheDynamicChannelPlanner) {
  json with_oracle = comparison(0.75, 10);
  for (const char* d : {"a", "b"}) with_oracle["cells"].push_back(comparison_cell(d, "oracle", 1.0, 9, 0, 5));
  with_oracle["config"]["planners"].push_back("oracle");
  const auto claims = evaluate_claims(with_oracle, scaling(2, 8));
  EXPECT_EQ(verdict_of(claims, 0), Verdict::holds) << claims[0].evidence;
  EXPECT_EQ(claims[0].evidence.find("oracle"), std::string::npos) << claims[0].evidence;
}

TEST(Claims, BetterThanGvoButLessThanSixTimesIsPartly) {
  const auto claims = evaluate_claims(comparison(0.375, 10), scaling(2, 8));
  EXPECT_EQ(verdict_of(claims, 1), Verdict::partly) << claims[1].evidence;
  EXPECT_NE(claims[1].evidence.find("3.00x"), std::string::npos) << claims[1].evidence;
}

TEST(Claims, AreNotMeasuredWithoutTheirExperiments) {
  for (const Claim& c : evaluate_claims(json(), json())) EXPECT_EQ(c.verdict, Verdict::not_measured) << c.claim;
  EXPECT_EQ(to_string(Verdict::fails), "does not hold");
}

TEST(Report, HasTheCommandTheMachineTheTablesTheFiguresAndTheClaims) {
  ReportInput in;
  in.manifest = {{"command", "dynchan bench paper --jobs 2"}};
  in.aggregates = {comparison(0.75, 10), scaling(2, 8)};
  in.figures_dir = "results";
  in.figures = {"comparison"};
  const std::string md = report_markdown(in);
  for (const char* s : {"dynchan bench paper --jobs 2", "git abc", "## 1. Comparison on real crowds", "| b | dc | 10 (40) | 75.0% |",
                        "![", "(results/comparison.png)", "(results/comparison.svg)", "## 3. Scaling", "| 100 |",
                        "## The paper's claims against these measurements", "**holds**", "constant-velocity prediction (`--prediction cv`"})
    EXPECT_NE(md.find(s), std::string::npos) << s << "\n" << md;
  EXPECT_EQ(md.find("results/scaling.png"), std::string::npos) << "a figure that was not made is not linked";
  EXPECT_NE(md.find("Figure `scaling` not made"), std::string::npos);
  EXPECT_EQ(md.find("## 2. Observability"), std::string::npos) << "no section for an experiment not run";
}

TEST(Report, TabulatesTheCollisionClassesAndTheSuccessOverTrialsNotStartBlocked) {
  json agg = comparison(0.75, 10);
  for (json& c : agg["cells"]) {
    c["error_rate"] = 0.0;
    c["collision_classes"] = {{"start_blocked", 2}, {"appeared", 1}, {"early", 0}, {"prediction", 0}, {"avoidable", 0}};
    c["success_rate_not_start_blocked"] = 0.875;
  }
  agg["cells"][3]["collision_classes"] = {{"start_blocked", 0}, {"appeared", 0}, {"early", 0}, {"prediction", 1}, {"avoidable", 1}};
  agg["cells"][3]["success_rate_not_start_blocked"] = 0.75;
  agg["cells"][3]["timeout_rate"] = 0.1;
  ReportInput in;
  in.aggregates = {agg};
  const std::string md = report_markdown(in);
  for (const char* s : {"### Why trials fail", "**start_blocked**",
                        "| data set | planner | trials | success | success (not start_blocked) | start_blocked | appeared | early | "
                        "prediction | avoidable | timeout | error |",
                        "| a | dc | 10 | 90.0% | 87.5% | 2 (20.0%) | 1 (10.0%) | 0 (0.0%) | 0 (0.0%) | 0 (0.0%) | 0 (0.0%) | 0 (0.0%) |",
                        "| b | dc | 10 | 75.0% | 75.0% | 0 (0.0%) | 0 (0.0%) | 0 (0.0%) | 1 (10.0%) | 1 (10.0%) | 1 (10.0%) | 0 (0.0%) |"})
    EXPECT_NE(md.find(s), std::string::npos) << s << "\n" << md;
}

TEST(Report, MarksTheClassesOfCellsWithoutATaxonomyAsUnknown) {
  ReportInput in;
  in.aggregates = {comparison(0.75, 10)};
  const std::string md = report_markdown(in);
  EXPECT_NE(md.find("| a | dc | 10 | 90.0% | – | – | – | – | – | – |"), std::string::npos) << md;
}

// A trial CSV of (trial, outcome, travel time) rows, with the columns a cell's CSV has around them.
void write_trials(const std::filesystem::path& path, const std::vector<std::tuple<int, std::string, double>>& rows) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path);
  out << "trial,start_time_s,outcome,travel_time_s,reason,collision_class\n";
  for (const auto& [trial, outcome, travel] : rows) {
    out << trial << ",0," << outcome << ',' << travel << ',' << (outcome == "collision" ? "\"pedestrian 1, closing\"" : "")
        << ",\n";
  }
}

TEST(OracleJoins, CountSuccessesWhereTheOracleSucceedsAndCompareTravelTimesWhereBothDo) {
  const testkit::TempDir dir;
  write_trials(dir.path() / "comparison/a/oracle.csv",
               {{0, "success", 10.0}, {1, "success", 8.0}, {2, "collision", 0.5}, {3, "success", 5.0}});
  write_trials(dir.path() / "comparison/a/dc.csv",
               {{0, "success", 15.0}, {1, "collision", 3.0}, {2, "success", 20.0}, {3, "success", 10.0}});
  json agg = comparison(0.75, 10);
  agg["config"]["datasets"] = {"a"};
  agg["config"]["planners"] = {"dc", "oracle"};
  agg["cells"] = {comparison_cell("a", "dc", 0.75, 15, 100, 5), comparison_cell("a", "oracle", 0.75, 7.7, 100, 5)};
  const json joins = oracle_joins(agg, dir.path());
  ASSERT_EQ(joins.size(), 1u) << joins.dump();
  const json& j = joins[0];
  EXPECT_EQ(j["planner"], "dc");
  EXPECT_EQ(j["trials"], 4);
  EXPECT_EQ(j["successes"], 3);
  EXPECT_EQ(j["oracle_solved"], 3);
  EXPECT_EQ(j["success_on_solved"], 2);  // trials 0 and 3 (trial 2 the oracle does not solve)
  EXPECT_EQ(j["both"], 2);
  EXPECT_DOUBLE_EQ(j["travel_time_mean_s"].get<double>(), 12.5);
  EXPECT_DOUBLE_EQ(j["oracle_travel_time_mean_s"].get<double>(), 7.5);
  EXPECT_DOUBLE_EQ(j["travel_time_ratio_mean"].get<double>(), 1.75);  // (1.5 + 2) / 2

  ReportInput in;
  in.aggregates = {agg};
  in.oracle = joins;
  const std::string md = report_markdown(in);
  EXPECT_NE(md.find("### Against the omniscient oracle"), std::string::npos) << md;
  EXPECT_NE(md.find("| a | dc | 4 | 3 (75.0%) | 75.0% | 66.7% | 2 | 12.5 | 7.5 | 1.75 |"), std::string::npos) << md;

  // No oracle cell: nothing to join, and no section.
  agg["cells"] = {comparison_cell("a", "dc", 0.75, 15, 100, 5)};
  EXPECT_TRUE(oracle_joins(agg, dir.path()).empty());
  in.oracle = json::array();
  EXPECT_EQ(report_markdown(in).find("omniscient oracle"), std::string::npos);
}

TEST(OracleJoins, RefuseCsvsWhoseTrialsAreNotTheOracles) {
  const testkit::TempDir dir;
  write_trials(dir.path() / "comparison/a/oracle.csv", {{0, "success", 10.0}, {1, "success", 8.0}});
  write_trials(dir.path() / "comparison/a/dc.csv", {{0, "success", 15.0}});
  json agg = comparison(0.75, 10);
  agg["config"]["datasets"] = {"a"};
  agg["config"]["planners"] = {"dc", "oracle"};
  agg["cells"] = {comparison_cell("a", "dc", 0.75, 15, 100, 5), comparison_cell("a", "oracle", 0.75, 7.7, 100, 5)};
  EXPECT_THROW(oracle_joins(agg, dir.path()), std::runtime_error);
  write_trials(dir.path() / "comparison/a/dc.csv", {{0, "success", 15.0}, {5, "success", 1.0}});
  EXPECT_THROW(oracle_joins(agg, dir.path()), std::runtime_error);
}

TEST(Report, SaysWhichCellsAreMissing) {
  json agg = comparison(0.75, 10);
  agg["complete"] = false;
  agg["missing"] = {"comparison/c/dc"};
  ReportInput in;
  in.aggregates = {agg};
  const std::string md = report_markdown(in);
  EXPECT_NE(md.find("**Incomplete:**"), std::string::npos);
  EXPECT_NE(md.find("`comparison/c/dc`"), std::string::npos);
}

}  // namespace
}  // namespace dynchan::bench

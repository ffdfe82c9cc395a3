// SPDX-License-Identifier: MIT
// `dynchan sim` and `dynchan render` from the outside: the output files' contract and bad input.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>

#include "cli/cli_fixture.hpp"

namespace dynchan {
namespace {

using namespace dynchan::testkit;
using nlohmann::json;

std::string data_dir() { return dataset_dir(); }

// Fields of a CSV line; a separator between double quotes is part of its field.
std::vector<std::string> split(const std::string& line, char sep) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
      out.back() += c;
    } else if (c == sep && !quoted) {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

TEST_F(CliTest, SimWritesTheTrialsCsvAndSummaryJsonContract) {
  const fs::path csv = dir_ / "trials.csv";
  const fs::path summary = dir_ / "summary.json";
  const RunResult r = run("sim --data ucy_zara01 --data-dir " + shell_quote(data_dir()) +
                          " --trials 6 --jobs 2 --out " + shell_quote(csv.string()) + " --summary " +
                          shell_quote(summary.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream lines(read_file(csv));
  std::string header;
  std::getline(lines, header);
  const auto cols = split(header, ',');
  for (const char* c : {"trial", "start_time_s", "start_x", "start_y", "goal_x", "goal_y", "outcome", "travel_time_s",
                        "path_length_m", "spl", "min_distance_m", "personal_space_s", "plan_time_mean_us",
                        "plan_time_max_us", "peds_mean", "collision_class", "ped_seen_s", "prediction_error_m",
                        "robot_speed_mps", "ped_speed_mps", "passive", "planner_status"}) {
    EXPECT_NE(std::find(cols.begin(), cols.end(), c), cols.end()) << c;
  }
  const auto column = [&](const char* name) {
    return static_cast<std::size_t>(std::find(cols.begin(), cols.end(), name) - cols.begin());
  };
  int rows = 0;
  for (std::string line; std::getline(lines, line);) {
    ++rows;
    const auto fields = split(line, ',');
    ASSERT_GE(fields.size(), 15u) << line;
    const std::set<std::string> outcomes{"success", "collision", "timeout", "error"};
    EXPECT_EQ(outcomes.count(fields[6]), 1u) << line;
    EXPECT_EQ(line.find("nan"), std::string::npos);
    ASSERT_EQ(fields.size(), cols.size()) << line;
    const std::set<std::string> classes{"start_blocked", "appeared", "early", "prediction", "avoidable"};
    EXPECT_EQ(classes.count(fields[column("collision_class")]), fields[6] == "collision" ? 1u : 0u) << line;
    EXPECT_EQ(fields[column("passive")].empty(), fields[6] != "collision") << line;
  }
  EXPECT_EQ(rows, 6);
  const json s = json::parse(read_file(summary));
  for (const char* k : {"dataset", "planner", "params", "trials", "success_rate", "collision_rate", "timeout_rate",
                        "travel_time_mean_s", "travel_time_std_s", "spl_mean", "min_distance_mean_m", "plan_time_mean_us",
                        "plan_time_p99_us", "peds_per_frame_mean", "provenance", "collision_classes",
                        "success_rate_not_start_blocked"}) {
    EXPECT_TRUE(s.contains(k)) << k;
  }
  EXPECT_EQ(s["dataset"], "ucy_zara01");
  EXPECT_EQ(s["planner"], "dc");
  EXPECT_EQ(s["trials"], 6);
  EXPECT_TRUE(s["params"]["planner"].contains("d_thresh"));
  EXPECT_TRUE(s["params"]["sim"].contains("control_hz"));
  EXPECT_EQ(s["prediction"], "cv");
  EXPECT_EQ(s["params"]["sim"]["prediction"], "cv");
  const double rates = s["success_rate"].get<double>() + s["collision_rate"].get<double>() +
                       s["timeout_rate"].get<double>() + s["error_rate"].get<double>();
  EXPECT_NEAR(rates, 1.0, 1e-12);
}

TEST_F(CliTest, SimOnTheSyntheticCrowdIsSeeded) {
  const RunResult a = run("sim --synthetic --trials 2 --seed 5 --out " + shell_quote((dir_ / "a.csv").string()));
  const RunResult b = run("sim --synthetic --trials 2 --seed 5 --jobs 2 --out " + shell_quote((dir_ / "b.csv").string()));
  ASSERT_EQ(a.exit_code, 0) << a.err;
  ASSERT_EQ(b.exit_code, 0) << b.err;
  // Same outcomes, times and lengths (columns 0..11); planning times differ from run to run.
  std::istringstream la(read_file(dir_ / "a.csv")), lb(read_file(dir_ / "b.csv"));
  for (std::string x, y; std::getline(la, x) && std::getline(lb, y);) {
    const auto fa = split(x, ','), fb = split(y, ',');
    for (std::size_t i = 0; i < 12; ++i) EXPECT_EQ(fa[i], fb[i]) << "column " << i;
  }
}

TEST_F(CliTest, SimWithTheTruePredictionRecordsItInTheSummary) {
  const fs::path summary = dir_ / "truth.json";
  const RunResult r = run("sim --synthetic --trials 2 --seed 3 --planner gvo --prediction truth --summary " +
                          shell_quote(summary.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json s = json::parse(read_file(summary));
  EXPECT_EQ(s["prediction"], "truth");
  EXPECT_EQ(s["params"]["sim"]["prediction"], "truth");
  EXPECT_EQ(s["trials"], 2);
}

TEST_F(CliTest, ATraceAloneRecomputesEveryCollisionAndEveryCycle) {
  const fs::path csv = dir_ / "trials.csv";
  const fs::path trace = dir_ / "trace.jsonl";
  const RunResult r = run("sim --data ucy_univ --data-dir " + shell_quote(data_dir()) + " --planner dc --trials 8 --jobs 2 --out " +
                          shell_quote(csv.string()) + " --summary " + shell_quote((dir_ / "s.json").string()) + " --trace " +
                          shell_quote(trace.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The trials as the CSV has them: outcome and cycles.
  std::istringstream rows(read_file(csv));
  std::string header;
  std::getline(rows, header);
  const auto cols = split(header, ',');
  const auto col = [&](const char* name) { return static_cast<std::size_t>(std::find(cols.begin(), cols.end(), name) - cols.begin()); };
  std::vector<std::vector<std::string>> trials;
  for (std::string line; std::getline(rows, line);) trials.push_back(split(line, ','));
  ASSERT_EQ(trials.size(), 8u);

  // Nearest pedestrian to the robot in a line of the trace, from the trace alone.
  const auto nearest = [](const json& line) {
    double best = std::numeric_limits<double>::infinity();
    for (const json& p : line["pedestrians"]) {
      best = std::min(best, std::hypot(p["x"].get<double>() - line["robot"]["x"].get<double>(),
                                       p["y"].get<double>() - line["robot"]["y"].get<double>()));
    }
    return best;
  };
  std::istringstream lines(read_file(trace));
  std::vector<int> cycles(8, 0);
  int collisions = 0;
  int with_path = 0;
  for (std::string text; std::getline(lines, text);) {
    const json line = json::parse(text);
    const int k = line["trial"].get<int>();
    ASSERT_TRUE(k >= 0 && k < 8) << text.substr(0, 200);
    if (!line.contains("end")) {
      // A control cycle: the robot was not yet within 1 m of anyone it saw, and the cycle's time
      // follows the one before at 10 Hz.
      EXPECT_GE(nearest(line), 1.0) << "trial " << k << " at " << line["time_s"];
      EXPECT_NEAR(line["time_s"].get<double>(), 0.1 * cycles[k], 1e-9);
      EXPECT_TRUE(line["command"]["speed_mps"].is_number());
      EXPECT_TRUE(line["path"].is_null() || line["path"]["points"].size() == line["path"]["times_s"].size());
      if (!line["path"].is_null()) ++with_path;
      ++cycles[k];
      continue;
    }
    const std::vector<std::string>& row = trials[k];
    EXPECT_EQ(line["end"], row[col("outcome")]);
    EXPECT_EQ(cycles[k], std::stoi(row[col("cycles")])) << "trial " << k << ": one line per cycle";
    if (line["end"] == "collision") {
      ++collisions;
      EXPECT_LT(nearest(line), 1.0) << "trial " << k << ": the collision, from the trace alone";
      EXPECT_NEAR(line["time_s"].get<double>(), std::stod(row[col("travel_time_s")]), 1e-6);
    }
  }
  EXPECT_GT(collisions, 0) << "ucy_univ's first 8 trials hold collisions";
  EXPECT_GT(with_path, 0) << "dc steers by commands, and its cycles still carry the path it follows";
  // A trace needs a file of its own.
  EXPECT_EQ(run("sim --synthetic --trials 1 --trace -").exit_code, 2);
  EXPECT_EQ(run("sim --synthetic --trials 1 --summary " + shell_quote(trace.string()) + " --trace " + shell_quote(trace.string())).exit_code, 2);
}

TEST_F(CliTest, SimRunsTheOracleAsAPlannerNamedOracleAndRefusesItsUnknownParameters) {
  const std::string summary = (dir_ / "oracle.json").string();
  const RunResult r = run("sim --synthetic --trials 2 --planner oracle --param cell_m=0.1 --summary " + shell_quote(summary));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(read_file(summary));
  EXPECT_EQ(j["planner"], "oracle");
  EXPECT_EQ(j["params"]["planner"]["cell_m"], 0.1);
  EXPECT_EQ(j["trials"], 2);
  EXPECT_EQ(j["error_rate"], 0.0);
  const RunResult bad = run("sim --synthetic --trials 2 --planner oracle --param horizon_s=3");
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("cell_m"), std::string::npos) << bad.err;
  const RunResult traced = run("sim --synthetic --trials 2 --planner oracle --trace " + shell_quote((dir_ / "t.jsonl").string()) +
                               " --summary " + shell_quote(summary));
  EXPECT_EQ(traced.exit_code, 2) << "the oracle has no control cycles to trace: " << traced.err;
  const RunResult unknown = run("sim --synthetic --trials 2 --planner nope");
  EXPECT_NE(unknown.err.find("oracle"), std::string::npos) << "the known names include the oracle: " << unknown.err;
}

TEST_F(CliTest, SimRejectsBadArgumentsWithOneLine) {
  for (const std::string& args :
       {std::string("sim"), std::string("sim --data /no/such/place"), std::string("sim --data ucy_zara01 --data-dir ") +
                                                                           shell_quote(data_dir()) + " --trials zero",
        std::string("sim --data ucy_zara01 --data-dir ") + shell_quote(data_dir()) + " --format xml",
        std::string("sim --data ucy_zara01 --data-dir ") + shell_quote(data_dir()) + " --planner nope",
        std::string("sim --data ucy_zara01 --data-dir ") + shell_quote(data_dir()) + " --param v_max=-1",
        std::string("sim --data ucy_zara01 --data-dir ") + shell_quote(data_dir()) + " --param v_max",
        std::string("sim --data ucy_zara01 --data-dir ") + shell_quote(data_dir()) + " --jobs 0",
        std::string("sim --synthetic --trials paper"), std::string("sim --synthetic --trials 1 --prediction psychic")}) {
    const RunResult r = run(args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find("dynchan: error:"), std::string::npos) << r.err;
  }
}

TEST_F(CliTest, SimReportsBadDataNamingTheFileAndLine) {
  write_file(dir_ / "bad.txt", "0.0 1 0 0\n0.4 1 0.5 nan\n");
  const RunResult r = run("sim --data " + shell_quote((dir_ / "bad.txt").string()) + " --format txt --trials 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.txt:2"), std::string::npos) << r.err;
}

TEST_F(CliTest, CollisionReasonsSayWhoClosedInAndTheBreakdownScriptTalliesThem) {
  const fs::path csv = dir_ / "trials.csv";
  const RunResult r = run("sim --data ucy_univ --data-dir " + shell_quote(data_dir()) + " --trials 12 --out " +
                          shell_quote(csv.string()) + " --summary " + shell_quote((dir_ / "s.json").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string rows = read_file(csv);
  ASSERT_NE(rows.find(",collision,"), std::string::npos) << "ucy_univ's first 12 trials hold collisions";
  EXPECT_NE(rows.find("m; closing speed: robot "), std::string::npos) << rows;
  const std::string script = "/usr/bin/python3 " + shell_quote(source_dir_ + "/scripts/collision_breakdown.py") + " ";
  const fs::path table = dir_ / "table.md";
  ASSERT_EQ(std::system((script + shell_quote(csv.string()) + " > " + shell_quote(table.string())).c_str()), 0);
  const std::string md = read_file(table);
  EXPECT_NE(md.find("| at start | robot | pedestrian | both | neither |"), std::string::npos) << md;
  EXPECT_NE(md.find("/trials | 12 | "), std::string::npos) << md;
  EXPECT_NE(md.find("| file | trials | collisions | start_blocked | appeared | early | prediction | avoidable | passive |"),
            std::string::npos)
      << md;
  // Bad input: one line, exit code 2.
  write_file(dir_ / "other.csv", "a,b\n1,2\n");
  const fs::path err = dir_ / "err.txt";
  const int bad = std::system((script + shell_quote((dir_ / "other.csv").string()) + " 2> " + shell_quote(err.string())).c_str());
  EXPECT_TRUE(WIFEXITED(bad) && WEXITSTATUS(bad) == 2) << bad;
  EXPECT_NE(read_file(err).find("not a trial CSV"), std::string::npos) << read_file(err);
}

TEST_F(CliTest, TheTraceStatisticsScriptReadsATraceAndItsTrials) {
  const fs::path csv = dir_ / "trials.csv";
  const fs::path trace = dir_ / "trace.jsonl";
  const RunResult r = run("sim --synthetic --trials 4 --jobs 2 --out " + shell_quote(csv.string()) + " --summary " +
                          shell_quote((dir_ / "s.json").string()) + " --trace " + shell_quote(trace.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream rows(read_file(csv));
  std::string line;
  std::getline(rows, line);
  int successes = 0;
  while (std::getline(rows, line)) successes += line.find(",success,") != std::string::npos ? 1 : 0;
  const std::string script = "/usr/bin/python3 " + shell_quote(source_dir_ + "/scripts/trace_stats.py") + " ";
  const fs::path out = dir_ / "out.txt";
  ASSERT_EQ(std::system((script + "prediction-error " + shell_quote(trace.string()) + " > " + shell_quote(out.string())).c_str()), 0);
  EXPECT_NE(read_file(out).find("0.6 to inf m/s: "), std::string::npos) << read_file(out);
  ASSERT_EQ(std::system((script + "goal-approach " + shell_quote(csv.string()) + " " + shell_quote(trace.string()) + " > " +
                         shell_quote(out.string())).c_str()),
            0);
  // Every success ends within 0.5 m of its goal, so each came within 2 m of it first.
  EXPECT_EQ(read_file(out).rfind(std::to_string(successes) + " successful trials came within 2 m of the goal", 0), 0u)
      << read_file(out);
  // The time budget: the classes share out the successes' travel times, cycle by cycle.
  const fs::path oracle = dir_ / "oracle.csv";
  ASSERT_EQ(run("sim --synthetic --trials 4 --jobs 2 --planner oracle --out " + shell_quote(oracle.string()) +
                " --summary " + shell_quote((dir_ / "o.json").string()))
                .exit_code,
            0);
  ASSERT_EQ(std::system((script + "time-budget " + shell_quote(csv.string()) + " " + shell_quote(trace.string()) +
                         " --oracle " + shell_quote(oracle.string()) + " > " + shell_quote(out.string())).c_str()),
            0);
  {
    std::istringstream budget(read_file(out));
    std::string head;
    std::getline(budget, head);
    int counted = 0;
    double total = 0.0;
    ASSERT_EQ(std::sscanf(head.c_str(), "%d trials both succeed in, %lf s of travel", &counted, &total), 2) << head;
    double travel = 0.0;
    std::istringstream again(read_file(csv));
    std::getline(again, line);
    while (std::getline(again, line)) {
      if (line.find(",success,") == std::string::npos) continue;
      const std::size_t at = line.find(",success,") + 9;
      travel += std::stod(line.substr(at, line.find(',', at) - at));
    }
    EXPECT_LE(counted, successes);
    if (counted == successes) {
      EXPECT_NEAR(total, travel, 0.5) << read_file(out);
    }
    double classes = 0.0;
    int lines = 0;
    std::string row;
    while (std::getline(budget, row)) {  // "  standing: planned wait: 12 s (4%)"
      const std::size_t unit = row.find(" s (");
      if (unit == std::string::npos) continue;
      const std::size_t colon = row.rfind(": ", unit);
      classes += std::stod(row.substr(colon + 2, unit - colon - 2));
      ++lines;
    }
    EXPECT_EQ(lines, 6) << read_file(out);
    EXPECT_NEAR(classes, total, 3.0) << read_file(out);  // six figures, each rounded to the second
    EXPECT_NE(read_file(out).find("travel over the oracle's: mean "), std::string::npos) << read_file(out);
  }
  // Bad input: one line, exit code 2.
  const fs::path err = dir_ / "err.txt";
  const int other = std::system((script + "time-budget " + shell_quote(csv.string()) + " " + shell_quote(trace.string()) +
                                 " --oracle " + shell_quote((dir_ / "s.json").string()) + " 2> " + shell_quote(err.string())).c_str());
  EXPECT_TRUE(WIFEXITED(other) && WEXITSTATUS(other) == 2) << other;
  const int bad = std::system((script + "goal-approach " + shell_quote(trace.string()) + " " + shell_quote(trace.string()) +
                               " 2> " + shell_quote(err.string())).c_str());
  EXPECT_TRUE(WIFEXITED(bad) && WEXITSTATUS(bad) == 2) << bad;
  EXPECT_NE(read_file(err).find("not a trial CSV"), std::string::npos) << read_file(err);
  const int bad_trace = std::system((script + "prediction-error " + shell_quote(csv.string()) + " 2> " + shell_quote(err.string())).c_str());
  EXPECT_TRUE(WIFEXITED(bad_trace) && WEXITSTATUS(bad_trace) == 2) << bad_trace;
  EXPECT_NE(read_file(err).find("not a trace line"), std::string::npos) << read_file(err);
}

TEST_F(CliTest, RenderDrawsASceneFileAndATrialMoment) {
  const fs::path svg = dir_ / "scene.svg";
  const RunResult a = run("render " + shell_quote(example("crossing.json").string()) + " -o " + shell_quote(svg.string()));
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const std::string text = read_file(svg);
  EXPECT_EQ(text.rfind("<svg", 0) == 0 || text.rfind("<?xml", 0) == 0, true);
  EXPECT_NE(text.find("</svg>"), std::string::npos);
  const fs::path moment = dir_ / "moment.svg";
  const RunResult b = run("render --data ucy_zara01 --data-dir " + shell_quote(data_dir()) +
                          " --trial 2 --time 4 -o " + shell_quote(moment.string()));
  ASSERT_EQ(b.exit_code, 0) << b.err;
  EXPECT_NE(read_file(moment).find("</svg>"), std::string::npos);
  // Cut at --time, the trial is under way (it used to say "timeout"); past its end, the title and
  // the message say how and when it ended.
  EXPECT_NE(read_file(moment).find("ucy_zara01 (under way)"), std::string::npos);
  const RunResult e = run("render --data ucy_zara01 --data-dir " + shell_quote(data_dir()) +
                          " --trial 2 --time 100000 -o " + shell_quote(moment.string()));
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const std::string ended = read_file(moment);
  const std::size_t at = ended.find("<title>ucy_zara01 (");
  ASSERT_NE(at, std::string::npos);
  EXPECT_TRUE(ended.compare(at + 19, 11, "success at ") == 0 || ended.compare(at + 19, 13, "collision at ") == 0 ||
              ended.compare(at + 19, 11, "timeout at ") == 0)
      << ended.substr(at, 80);
  EXPECT_EQ(ended.find("under way"), std::string::npos);
  EXPECT_NE(e.err.find("the trial ended, "), std::string::npos) << e.err;
  const RunResult c = run("render --data ucy_zara01 --data-dir " + shell_quote(data_dir()) + " --trial 99999");
  EXPECT_EQ(c.exit_code, 2);
  const RunResult d = run("render");
  EXPECT_EQ(d.exit_code, 2);
}

}  // namespace
}  // namespace dynchan

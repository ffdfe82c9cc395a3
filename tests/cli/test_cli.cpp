// SPDX-License-Identifier: MIT
// Runs the built `dynchan` executable (DYNCHAN_EXE) on the example and golden scenes and on every
// kind of bad input. Checks the structure of the output, never timings or fragile floats.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_fixture.hpp"
#include "dynchan/planner/config.hpp"
#include "dynchan/version.hpp"

namespace dynchan {
namespace {

using namespace dynchan::testkit;
using nlohmann::json;
namespace fs = std::filesystem;

/// Positions in the output must match the scene's to this (m): they are copied, not computed.
constexpr double kPositionTol = 1e-9;

/// A small valid scene that tests change one field of.
json base_scene() {
  return json::parse(R"({
    "robot": {"position": [0, 0], "heading": 0, "speed": 0.5},
    "goal": [10, 0],
    "pedestrians": [
      {"id": 1, "position": [4, 1.5], "velocity": [0, -1]},
      {"id": 2, "position": [6, -2], "velocity": [0, 1]},
      {"id": 3, "position": [8, 2], "velocity": [-1, 0]}
    ],
    "workspace": {"min": [-2, -6], "max": [12, 6]}
  })");
}

double as_number(const json& j) { return j.get<double>(); }

/// Checks everything the contract says about a successful run's output for `scene`.
void check_plan_output(const json& scene, const json& doc, const std::string& what) {
  SCOPED_TRACE(what);
  ASSERT_TRUE(doc.is_object());
  ASSERT_TRUE(doc.contains("status"));
  const std::string status = doc["status"];
  ASSERT_TRUE(status == "ok" || status == "no_path") << status;
  EXPECT_EQ(doc.contains("reason"), status != "ok");
  if (status != "ok") {
    EXPECT_FALSE(doc["reason"].get<std::string>().empty());
  }

  // Params: every PlannerConfig value by name, with the scene's overrides applied, and d_thresh.
  const json& params = doc.at("params");
  PlannerConfig defaults;
  for (const auto& f : PlannerConfig::fields()) {
    const std::string name(f.name);
    ASSERT_TRUE(params.contains(name)) << name;
    double expected = f.get(defaults);
    if (scene.contains("params") && scene["params"].contains(name)) expected = as_number(scene["params"][name]);
    EXPECT_EQ(as_number(params[name]), expected) << name;
  }
  EXPECT_EQ(params.size(), PlannerConfig::fields().size() + 1);
  EXPECT_NEAR(as_number(params.at("d_thresh")),
              2.0 * (as_number(params.at("r_obs")) + as_number(params.at("s_safe"))), 1e-12);

  // Every id in the output is a pedestrian of the scene or an anchor (negative).
  std::set<std::int64_t> ped_ids;
  for (const json& p : scene["pedestrians"]) ped_ids.insert(p["id"].get<std::int64_t>());
  const auto known_id = [&](const json& id) {
    return id.is_number_integer() && (id.get<std::int64_t>() < 0 || ped_ids.count(id.get<std::int64_t>()) > 0);
  };

  const json& channel = doc.at("channel");
  ASSERT_TRUE(channel.is_array());
  for (const json& face : channel) {
    ASSERT_TRUE(face.is_array() && face.size() == 3) << face;
    for (const json& id : face) EXPECT_TRUE(known_id(id)) << face;
    EXPECT_EQ(std::set<std::int64_t>({face[0].get<std::int64_t>(), face[1].get<std::int64_t>(), face[2].get<std::int64_t>()}).size(), 3u) << face;
  }

  const json& gates = doc.at("gates");
  ASSERT_TRUE(gates.is_array());
  for (const json& g : gates) {
    ASSERT_TRUE(g.is_object());
    EXPECT_EQ(g.size(), 5u) << g;
    EXPECT_TRUE(known_id(g.at("a"))) << g;
    EXPECT_TRUE(known_id(g.at("b"))) << g;
    EXPECT_NE(g["a"], g["b"]);
    EXPECT_TRUE(g.at("eta_s").is_number()) << g;
    EXPECT_GE(as_number(g["eta_s"]), 0.0);
    EXPECT_TRUE(g.at("checked").is_boolean()) << g;
    const json& feasible = g.at("feasible_s");
    ASSERT_TRUE(feasible.is_array()) << g;
    double previous_hi = -1.0;
    for (std::size_t k = 0; k < feasible.size(); ++k) {
      const json& iv = feasible[k];
      ASSERT_TRUE(iv.is_array() && iv.size() == 2) << g;
      ASSERT_TRUE(iv[0].is_number()) << g;
      const double lo = iv[0];
      EXPECT_GE(lo, 0.0) << g;
      EXPECT_GE(lo, previous_hi) << "intervals sorted and disjoint: " << g;
      if (iv[1].is_null()) {
        EXPECT_EQ(k + 1, feasible.size()) << "only the last interval is open: " << g;
      } else {
        ASSERT_TRUE(iv[1].is_number()) << g;
        EXPECT_LE(lo, as_number(iv[1])) << g;
        previous_hi = iv[1];
      }
    }
  }
  if (status == "ok") {
    // Gate i is the edge shared by channel faces i and i + 1.
    ASSERT_EQ(channel.size(), gates.size() + 1) << doc.dump();
    for (std::size_t i = 0; i < gates.size(); ++i) {
      for (const char* end : {"a", "b"}) {
        const json& id = gates[i][end];
        EXPECT_TRUE(std::find(channel[i].begin(), channel[i].end(), id) != channel[i].end()) << i;
        EXPECT_TRUE(std::find(channel[i + 1].begin(), channel[i + 1].end(), id) != channel[i + 1].end()) << i;
      }
    }
  }

  // The path starts at the robot and ends at the goal, with one time per point.
  const json& path = doc.at("path");
  const json& points = path.at("points");
  const json& times = path.at("times_s");
  ASSERT_TRUE(points.is_array() && times.is_array());
  ASSERT_EQ(points.size(), times.size());
  EXPECT_TRUE(path.at("length_m").is_number());
  EXPECT_TRUE(path.at("duration_s").is_number());
  if (status == "ok") {
    ASSERT_GE(points.size(), 2u);
    const json& robot = scene["robot"]["position"];
    const json& goal = scene["goal"];
    EXPECT_NEAR(as_number(points.front()[0]), as_number(robot[0]), kPositionTol);
    EXPECT_NEAR(as_number(points.front()[1]), as_number(robot[1]), kPositionTol);
    EXPECT_NEAR(as_number(points.back()[0]), as_number(goal[0]), kPositionTol);
    EXPECT_NEAR(as_number(points.back()[1]), as_number(goal[1]), kPositionTol);
    EXPECT_EQ(as_number(times.front()), 0.0);
    for (std::size_t i = 1; i < times.size(); ++i) EXPECT_LE(as_number(times[i - 1]), as_number(times[i]));
    const double straight = std::hypot(as_number(goal[0]) - as_number(robot[0]),
                                       as_number(goal[1]) - as_number(robot[1]));
    EXPECT_GE(as_number(path["length_m"]), straight - 1e-9);
    EXPECT_GT(as_number(path["duration_s"]), 0.0);
    EXPECT_NEAR(as_number(path["duration_s"]), as_number(times.back()), 1e-6);
  }

  const json& timing = doc.at("timing_us");
  for (const char* stage : {"triangulation", "search", "funnel", "total"}) {
    ASSERT_TRUE(timing.contains(stage)) << stage;
    EXPECT_GE(as_number(timing[stage]), 0.0) << stage;
  }
  EXPECT_TRUE(doc.at("expansions").is_number_unsigned());
  if (doc.contains("local_free_circle")) {
    EXPECT_EQ(doc["local_free_circle"]["center"].size(), 2u);
    EXPECT_GT(as_number(doc["local_free_circle"]["radius_m"]), 0.0);
  }
}

/// Runs `dynchan plan FILE` and checks a successful, well-formed answer.
json plan_ok(const RunResult& r, const json& scene, const std::string& what) {
  EXPECT_EQ(r.exit_code, 0) << what << "\nstderr: " << r.err;
  EXPECT_EQ(r.err, "") << what;
  EXPECT_FALSE(r.out.empty()) << what;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << "one line, newline-terminated: " << what;
  json doc = json::parse(r.out, nullptr, false);
  EXPECT_FALSE(doc.is_discarded()) << what << ": " << r.out;
  if (!doc.is_discarded()) check_plan_output(scene, doc, what);
  return doc;
}

void expect_one_line_error(const RunResult& r, const std::string& needle, const std::string& what) {
  EXPECT_EQ(r.exit_code, 2) << what << "\nstderr: " << r.err;
  EXPECT_EQ(r.out, "") << what << ": nothing on stdout";
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << what << ": exactly one line:\n" << r.err;
  EXPECT_FALSE(r.err.empty() || r.err.back() != '\n') << what;
  EXPECT_EQ(r.err.rfind("dynchan: error: ", 0), 0u) << what << ": " << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << what << ": expected '" << needle << "' in: " << r.err;
}

// --- version and help ---------------------------------------------------------------------------

TEST_F(CliTest, VersionPrintsTheProjectVersion) {
  const RunResult r = run("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out, std::string("dynchan ") + kVersion + "\n");
}

TEST_F(CliTest, PlanHelpDescribesTheOptions) {
  const RunResult r = run("plan --help");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  for (const char* word : {"SCENE", "--pretty", "--output", "--summary", "standard input"})
    EXPECT_NE(r.out.find(word), std::string::npos) << word << " in:\n" << r.out;
}

// --- golden scenes ------------------------------------------------------------------------------

TEST_F(CliTest, EveryExampleAndGoldenSceneGivesAWellFormedPlan) {
  std::vector<fs::path> files;
  for (const char* sub : {"examples", "tests/cli/golden"})
    for (const auto& entry : fs::directory_iterator(fs::path(source_dir_) / sub))
      if (entry.path().extension() == ".json") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 8u);
  for (const fs::path& file : files) {
    const json scene = json::parse(read_file(file));
    plan_ok(run("plan " + shell_quote(file.string())), scene, file.filename().string());
  }
}

TEST_F(CliTest, CrossingSceneFindsAPathThroughTheCrowd) {
  const json scene = json::parse(read_file(example("crossing.json")));
  EXPECT_EQ(scene["pedestrians"].size(), 12u);
  const json doc = plan_ok(run("plan " + shell_quote(example("crossing.json").string())), scene, "crossing");
  EXPECT_EQ(doc["status"], "ok");
  EXPECT_FALSE(doc["gates"].empty()) << "the robot crosses the crowd";
  EXPECT_TRUE(doc.contains("local_free_circle"));
}

TEST_F(CliTest, AnEmptyWorkspaceGivesTheStraightSegment) {
  const fs::path file = fs::path(source_dir_) / "tests/cli/golden/no_pedestrians.json";
  const json doc = plan_ok(run("plan " + shell_quote(file.string())), json::parse(read_file(file)), "empty");
  EXPECT_EQ(doc["status"], "ok");
  EXPECT_NEAR(as_number(doc["path"]["length_m"]), 8.0, 1e-9);
  for (const json& p : doc["path"]["points"]) EXPECT_NEAR(as_number(p[1]), 1.0, 1e-9) << p;
}

TEST_F(CliTest, ASearchBudgetOfOneExpansionGivesNoPathWithAReason) {
  const fs::path file = fs::path(source_dir_) / "tests/cli/golden/expansion_limit.json";
  const json doc = plan_ok(run("plan " + shell_quote(file.string())), json::parse(read_file(file)), "budget");
  EXPECT_EQ(doc["status"], "no_path");
  EXPECT_NE(doc["reason"].get<std::string>().find("max_expansions"), std::string::npos) << doc["reason"];
  EXPECT_TRUE(doc["path"]["points"].empty());
  EXPECT_EQ(as_number(doc["params"]["max_expansions"]), 1.0);
}

TEST_F(CliTest, ParamOverridesAreEchoedWithDThresh) {
  const fs::path file = fs::path(source_dir_) / "tests/cli/golden/params_override.json";
  const json doc = plan_ok(run("plan " + shell_quote(file.string())), json::parse(read_file(file)), "params");
  EXPECT_EQ(as_number(doc["params"]["r_obs"]), 0.8);
  EXPECT_EQ(as_number(doc["params"]["max_expansions"]), 10000.0);
  EXPECT_NEAR(as_number(doc["params"]["d_thresh"]), 2.0, 1e-12);
}

TEST_F(CliTest, LargeIdsArePrintedBackExactly) {
  const fs::path file = fs::path(source_dir_) / "tests/cli/golden/large_ids.json";
  const json doc = plan_ok(run("plan " + shell_quote(file.string())), json::parse(read_file(file)), "ids");
  bool seen = false;
  for (const json& face : doc["channel"])
    for (const json& id : face) seen = seen || id.get<std::int64_t>() == 9007199254740000;
  EXPECT_TRUE(seen) << "the pedestrian at (4, 0.5) lies on the straight line; its id must appear: " << doc["channel"];
}

// --- options ------------------------------------------------------------------------------------

TEST_F(CliTest, StdinPrettyAndFileOutputsAgreeWithThePlainRun) {
  const std::string text = read_file(example("crossing.json"));
  const json scene = json::parse(text);
  json plain = plan_ok(run("plan " + shell_quote(example("crossing.json").string())), scene, "plain");
  json piped = plan_ok(run("plan -", text), scene, "stdin");

  const RunResult pretty_run = run("plan --pretty " + shell_quote(example("crossing.json").string()));
  EXPECT_EQ(pretty_run.exit_code, 0) << pretty_run.err;
  EXPECT_GT(std::count(pretty_run.out.begin(), pretty_run.out.end(), '\n'), 10) << "indented";
  json pretty = json::parse(pretty_run.out);
  check_plan_output(scene, pretty, "pretty");

  const fs::path target = dir_ / "plan.json";
  const RunResult file_run = run("plan -o " + shell_quote(target.string()) + " " + shell_quote(example("crossing.json").string()));
  EXPECT_EQ(file_run.exit_code, 0) << file_run.err;
  EXPECT_EQ(file_run.out, "") << "nothing on stdout with -o";
  json written = json::parse(read_file(target));
  check_plan_output(scene, written, "file");
  std::vector<std::string> left;
  for (const auto& entry : fs::directory_iterator(dir_)) left.push_back(entry.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"plan.json"}) << "no temporary file left behind";

  for (json* doc : {&plain, &piped, &pretty, &written}) doc->erase("timing_us");
  EXPECT_EQ(plain, piped);
  EXPECT_EQ(plain, pretty);
  EXPECT_EQ(plain, written);
}

TEST_F(CliTest, OutputFileIsReplacedWhole) {
  const fs::path target = dir_ / "out.json";
  write_file(target, std::string(100000, 'x'));
  const RunResult r = run("plan --output " + shell_quote(target.string()) + " " + shell_quote(example("corridor.json").string()));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(json::parse(read_file(target), nullptr, false).is_discarded());
}

TEST_F(CliTest, SummaryGoesToStderrAndJsonStaysOnStdout) {
  const RunResult r = run("plan --summary " + shell_quote(example("crossing.json").string()));
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_FALSE(json::parse(r.out, nullptr, false).is_discarded()) << r.out;
  for (const char* word : {"status ok", "pedestrians:   12", "gates crossed", " m in ", "timing"})
    EXPECT_NE(r.err.find(word), std::string::npos) << word << " in:\n" << r.err;
}

// --- bad input: exit 2, one line on stderr naming the problem, nothing on stdout ----------------

TEST_F(CliTest, UnreadableFilesAreReported) {
  expect_one_line_error(run("plan " + shell_quote((dir_ / "missing.json").string())),
                        "cannot open '" + (dir_ / "missing.json").string() + "': No such file", "missing file");
  expect_one_line_error(run("plan " + shell_quote(dir_.string())), "cannot read '", "a directory");
}

TEST_F(CliTest, InvalidJsonIsReported) {
  const std::string text = read_file(example("crossing.json"));
  expect_one_line_error(run("plan " + scene_file("empty.json", "")), "invalid JSON at line 1, column 1", "empty file");
  expect_one_line_error(run("plan " + scene_file("cut.json", text.substr(0, text.size() / 2))),
                        "invalid JSON at line ", "truncated file");
  expect_one_line_error(run("plan -", "{\"robot\":\n\x01\x02\n\n}"), "invalid JSON at line 2", "control characters");
  expect_one_line_error(run("plan -", base_scene().dump() + "\n{}"), "invalid JSON", "two documents");
  expect_one_line_error(run("plan -", ""), "invalid JSON", "empty stdin");
  expect_one_line_error(run("plan -", std::string(200000, '[')), "invalid JSON", "deeply nested");
  expect_one_line_error(run("plan -", std::string(100000, '[') + std::string(100000, ']')),
                        "expected a JSON object at the top level", "deeply nested, valid");
}

TEST_F(CliTest, EveryKindOfBadSceneIsReportedWithItsJsonPath) {
  struct Case {
    const char* what;
    std::string text;
    std::string needle;
  };
  const auto edit = [](auto&& change) {
    json doc = base_scene();
    change(doc);
    return doc.dump();
  };
  const std::string base = base_scene().dump();
  const auto replace = [&base](const std::string& from, const std::string& to) {
    std::string s = base;
    const auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return at == std::string::npos ? s : s.replace(at, from.size(), to);
  };
  const std::vector<Case> cases = {
      {"top level array", "[1, 2, 3]", "expected a JSON object at the top level"},
      {"missing robot", edit([](json& d) { d.erase("robot"); }), "robot: missing required field"},
      {"missing goal", edit([](json& d) { d.erase("goal"); }), "goal: missing required field"},
      {"missing heading", edit([](json& d) { d["robot"].erase("heading"); }), "robot.heading: missing required field"},
      {"position with 3 numbers", edit([](json& d) { d["robot"]["position"] = {0, 0, 0}; }),
       "robot.position: expected an array of 2 numbers"},
      {"velocity mistyped", edit([](json& d) { d["pedestrians"][2]["velocity"][1] = "1"; }),
       "pedestrians[2].velocity[1]: expected a finite number"},
      {"id a string", edit([](json& d) { d["pedestrians"][1]["id"] = "2"; }),
       "pedestrians[1].id: expected a non-negative integer id"},
      {"id not an integer", edit([](json& d) { d["pedestrians"][1]["id"] = 2.5; }),
       "pedestrians[1].id: expected a non-negative integer id, got 2.5"},
      {"negative speed", edit([](json& d) { d["robot"]["speed"] = -1; }), "robot.speed: expected a number >= 0"},
      {"infinite number", replace("\"velocity\":[0,-1]", "\"velocity\":[0,1e999]"),
       "pedestrians[0].velocity[1]: expected a finite number"},
      {"overflowing integer", replace("\"goal\":[10,0]", "\"goal\":[10,99999999999999999999999999]"),
       "goal[1]: expected a number within"},
      {"negative limit", edit([](json& d) { d["params"] = {{"v_max", -1}}; }), "params.v_max: expected a number "},
      {"unknown param", edit([](json& d) { d["params"] = {{"speed_limit", 1}}; }),
       "params.speed_limit: unknown parameter"},
      {"duplicate ids", edit([](json& d) { d["pedestrians"][2]["id"] = 1; }),
       "pedestrians[2].id: duplicate id 1 (also in pedestrians[0])"},
      {"start equals goal", edit([](json& d) { d["goal"] = {0, 0}; }), "goal: equals the robot position"},
      {"empty workspace", edit([](json& d) { d["workspace"]["max"] = {12, -6}; }),
       "workspace: min must be less than max"},
      {"unknown field with a newline in its name", edit([](json& d) { d["rob\not"] = 1; }), "rob ot: unknown field"},
  };
  for (const Case& c : cases) {
    expect_one_line_error(run("plan -", c.text), c.needle, c.what);
    expect_one_line_error(run("plan " + scene_file("bad.json", c.text)), c.needle, std::string(c.what) + " (file)");
  }
}

TEST_F(CliTest, BadCommandLinesAreReportedOnOneLine) {
  const auto check = [](const RunResult& r, const std::string& what) {
    EXPECT_EQ(r.exit_code, 2) << what << ": " << r.err;
    EXPECT_EQ(r.out, "") << what;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << what << ":\n" << r.err;
    EXPECT_EQ(r.err.rfind("dynchan: error: ", 0), 0u) << what << ": " << r.err;
  };
  check(run(""), "no subcommand");
  check(run("plan"), "no scene");
  check(run("fly"), "unknown subcommand");
  check(run("plan --frobnicate " + shell_quote(example("crossing.json").string())), "unknown option");
  check(run("plan -o"), "option without its value");
  const fs::path nowhere = dir_ / "no" / "such" / "dir" / "out.json";
  const RunResult r = run("plan -o " + shell_quote(nowhere.string()) + " " + shell_quote(example("crossing.json").string()));
  check(r, "output directory missing");
  EXPECT_NE(r.err.find("cannot write"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "no"));
}

}  // namespace
}  // namespace dynchan

// SPDX-License-Identifier: MIT
// The scene/plan JSON contract: round trips, and one test per kind of bad input with its message.
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "dynchan/io/scene_json.hpp"
#include "dynchan/planner/plan.hpp"
#include "testkit/testkit.hpp"

namespace dynchan {
namespace {

using nlohmann::json;

/// A valid scene, as text, to which tests apply one change.
json valid_scene() {
  return json::parse(R"({
    "robot": {"position": [0, 0], "heading": 0.5, "speed": 0.4},
    "goal": [10, 0],
    "pedestrians": [
      {"id": 1, "position": [3, 1], "velocity": [0, -1]},
      {"id": 2, "position": [5, -2], "velocity": [0.5, 0.5]},
      {"id": 3, "position": [7, 2], "velocity": [-1, 0]},
      {"id": 4, "position": [8, -1], "velocity": [0, 0]}
    ],
    "workspace": {"min": [-1, -5], "max": [11, 5]},
    "params": {"r_obs": 0.9, "horizon_s": 6}
  })");
}

/// The message of the InputError thrown for `text`, or "(no error)".
std::string error_for_text(const std::string& text) {
  try {
    (void)io::parse_plan_request(text);
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string error_for(const json& doc) { return error_for_text(doc.dump()); }

bool same_scene(const Scene& a, const Scene& b) {
  if (!(a.robot.position == b.robot.position && a.robot.heading_rad == b.robot.heading_rad &&
        a.robot.speed_mps == b.robot.speed_mps && a.goal == b.goal &&
        a.pedestrians.size() == b.pedestrians.size() &&
        a.workspace.has_value() == b.workspace.has_value()))
    return false;
  if (a.workspace && !(a.workspace->min == b.workspace->min && a.workspace->max == b.workspace->max))
    return false;
  for (std::size_t i = 0; i < a.pedestrians.size(); ++i) {
    const Pedestrian& p = a.pedestrians[i];
    const Pedestrian& q = b.pedestrians[i];
    if (!(p.id == q.id && p.position == q.position && p.velocity == q.velocity)) return false;
  }
  return true;
}

bool same_config(const PlannerConfig& a, const PlannerConfig& b) {
  for (const auto& f : PlannerConfig::fields())
    if (f.get(a) != f.get(b)) return false;
  return true;
}

TEST(SceneJson, ReadsEveryFieldOfAValidScene) {
  const io::PlanRequest r = io::parse_plan_request(valid_scene().dump());
  EXPECT_EQ(r.scene.robot.position, Vec2(0, 0));
  EXPECT_EQ(r.scene.robot.heading_rad, 0.5);
  EXPECT_EQ(r.scene.robot.speed_mps, 0.4);
  EXPECT_EQ(r.scene.goal, Vec2(10, 0));
  ASSERT_EQ(r.scene.pedestrians.size(), 4u);
  EXPECT_EQ(r.scene.pedestrians[1].id, PedId{2});
  EXPECT_EQ(r.scene.pedestrians[1].position, Vec2(5, -2));
  EXPECT_EQ(r.scene.pedestrians[1].velocity, Vec2(0.5, 0.5));
  ASSERT_TRUE(r.scene.workspace.has_value());
  EXPECT_EQ(r.scene.workspace->min, Vec2(-1, -5));
  EXPECT_EQ(r.scene.workspace->max, Vec2(11, 5));
  EXPECT_EQ(r.config.r_obs, 0.9);
  EXPECT_EQ(r.config.horizon_s, 6.0);
  EXPECT_EQ(r.config.v_max, PlannerConfig{}.v_max) << "parameters not given keep their default";
}

TEST(SceneJson, ANulByteIsRefusedNotTakenForTheEnd) {
  // nlohmann's parser stops at a NUL byte: what followed it used to be ignored.
  const std::string text = std::string(R"({"robot": {"position": [0, 0]}, "goal": [5, 0], "pedestrians": []})") +
                           std::string(1, '\0') + " garbage {{{";
  try {
    io::parse_plan_request(text);
    FAIL() << "a NUL byte was accepted";
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("NUL byte at offset"), std::string::npos) << e.what();
  }
}

TEST(SceneJson, AnInfiniteHorizonIsWrittenAsNullAndReadBack) {
  io::PlanRequest req;
  req.scene.goal = {5.0, 0.0};
  req.config.horizon_s = kInfinity;
  const io::PlanRequest back = io::parse_plan_request(io::dump(io::to_json(req), false));
  EXPECT_TRUE(std::isinf(back.config.horizon_s));
  EXPECT_THROW(io::parse_plan_request(R"({"robot": {"position": [0, 0]}, "goal": [5, 0], "pedestrians": [],
                                         "params": {"v_max": null}})"),
               io::InputError)
      << "null only for a parameter that may be infinite";
}

TEST(SceneJson, OptionalFieldsMayBeLeftOut) {
  json doc = valid_scene();
  doc.erase("workspace");
  doc.erase("params");
  doc["name"] = "x";
  doc["description"] = "documentation fields are accepted and ignored";
  const io::PlanRequest r = io::parse_plan_request(doc.dump());
  EXPECT_FALSE(r.scene.workspace.has_value());
  EXPECT_TRUE(same_config(r.config, PlannerConfig{}));
}

TEST(SceneJson, IntegralFloatIdsAreAccepted) {
  json doc = valid_scene();
  doc["pedestrians"][0]["id"] = 12.0;
  EXPECT_EQ(io::parse_plan_request(doc.dump()).scene.pedestrians[0].id, PedId{12});
}

TEST(SceneJson, RandomScenesSurviveARoundTripExactly) {
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(50);
  Random rng(seed);
  for (int k = 0; k < count; ++k) {
    CrowdSpec spec;
    spec.pedestrians = rng.integer(0, 40);
    spec.workspace = rng.integer(0, 1) == 1;
    const std::uint64_t scene_seed = seed + static_cast<std::uint64_t>(k);
    io::PlanRequest original;
    original.scene = random_crowd(spec, scene_seed);
    original.scene.robot.heading_rad = rng.uniform(-3.2, 3.2);
    original.scene.robot.speed_mps = rng.uniform(0.0, 1.5);
    original.config.s_safe = rng.uniform(0.0, 0.5);
    original.config.k_threat_s = rng.uniform(0.0, 1.0) / 3.0;  // not a short decimal
    for (bool pretty : {false, true}) {
      const std::string text = io::dump(io::to_json(original), pretty);
      const io::PlanRequest back = io::parse_plan_request(text);
      EXPECT_TRUE(same_scene(original.scene, back.scene))
          << "seed " << scene_seed << " (DYNCHAN_TEST_SEED=" << seed << ", k=" << k << ")\n" << text;
      EXPECT_TRUE(same_config(original.config, back.config)) << text;
    }
  }
}

TEST(SceneJson, TheTestkitDescriptionOfASceneIsAValidSceneFile) {
  const std::uint64_t seed = testkit::test_seed();
  const Scene scene = random_crowd(CrowdSpec{}, seed);
  const std::string text = testkit::describe(scene);
  const io::PlanRequest back = io::parse_plan_request(text);
  EXPECT_TRUE(same_scene(scene, back.scene)) << text;
}

TEST(SceneJson, ParamsOutputListsEveryParameterAndDThresh) {
  PlannerConfig config;
  config.r_obs = 0.7;
  config.s_safe = 0.2;
  const auto doc = io::params_to_json(config);
  for (const auto& f : PlannerConfig::fields()) {
    ASSERT_TRUE(doc.contains(std::string(f.name))) << f.name;
    EXPECT_EQ(doc[std::string(f.name)].get<double>(), f.get(config)) << f.name;
  }
  EXPECT_DOUBLE_EQ(doc["d_thresh"].get<double>(), 1.8);
  EXPECT_EQ(doc.size(), PlannerConfig::fields().size() + 1);
}

TEST(SceneJson, PlanResultDocumentFollowsTheContract) {
  PlanResult r;
  r.status = PlanStatus::ok;
  r.vertices = {{PedId{-1}, {0, 0}, true}, {PedId{5}, {1, 1}, false}, {PedId{9}, {2, -1}, false},
                {PedId{11}, {3, 1}, false}};
  r.channel = {{0, 1, 2}, {1, 2, 3}};
  GateCrossing g{PedId{5}, PedId{9}, {1.5, 0}, 1.25, FeasibleSet{{{0.0, 0.5}, {2.0, kInfinity}}}, true};
  r.gates = {g};
  r.path.points = {{0, 0}, {1.5, 0}, {4, 0}};
  r.path.times_s = {0, 1.3, 3.4};
  r.path.length_m = 4;
  r.path.duration_s = 3.4;
  r.timing = {1, 2, 3, 6};
  r.local_free_circle = Circle{{0.5, 0.2}, 1.1};
  r.expansions = 7;
  const std::string text = io::dump(io::to_json(r, PlannerConfig{}), false);
  const json doc = json::parse(text);
  EXPECT_EQ(doc["status"], "ok");
  EXPECT_FALSE(doc.contains("reason"));
  EXPECT_EQ(doc["channel"], json::parse("[[-1, 5, 9], [5, 9, 11]]"));
  EXPECT_EQ(doc["gates"], json::parse(
      R"([{"a": 5, "b": 9, "eta_s": 1.25, "feasible_s": [[0.0, 0.5], [2.0, null]], "checked": true}])"));
  EXPECT_EQ(doc["path"]["points"], json::parse("[[0, 0], [1.5, 0], [4, 0]]"));
  EXPECT_EQ(doc["path"]["times_s"], json::parse("[0, 1.3, 3.4]"));
  EXPECT_EQ(doc["path"]["length_m"], 4.0);
  EXPECT_EQ(doc["path"]["duration_s"], 3.4);
  EXPECT_EQ(doc["timing_us"], json::parse(R"({"triangulation": 1, "search": 2, "funnel": 3, "total": 6})"));
  EXPECT_EQ(doc["local_free_circle"], json::parse(R"({"center": [0.5, 0.2], "radius_m": 1.1})"));
  EXPECT_EQ(doc["expansions"], 7);
  EXPECT_EQ(doc["params"]["d_thresh"], PlannerConfig{}.d_thresh());
  EXPECT_EQ(text.find('\n'), std::string::npos) << "compact output is one line";
  EXPECT_EQ(text.rfind("{\"status\":", 0), 0u) << "status comes first: " << text;
}

TEST(SceneJson, NoPathResultCarriesItsReasonAndNoCircle) {
  PlanResult r;
  r.status = PlanStatus::no_path;
  r.reason = "every gate is closed";
  const json doc = json::parse(io::dump(io::to_json(r, PlannerConfig{}), true));
  EXPECT_EQ(doc["status"], "no_path");
  EXPECT_EQ(doc["reason"], "every gate is closed");
  EXPECT_FALSE(doc.contains("local_free_circle"));
  EXPECT_TRUE(doc["channel"].empty());
  EXPECT_TRUE(doc["path"]["points"].empty());
}

TEST(SceneJson, AChannelIndexOutsideTheVerticesIsReportedNotRead) {
  PlanResult r;
  r.channel = {{0, 1, 2}};
  EXPECT_THROW((void)io::to_json(r, PlannerConfig{}), std::out_of_range);
}

// --- bad input: every message names the JSON path and the problem -------------------------------

TEST(SceneJsonErrors, InvalidJsonGivesLineAndColumn) {
  EXPECT_EQ(error_for_text("{\"robot\": \n  {\"position\": [0, 0],}}").rfind("invalid JSON at line 2, column ", 0), 0u)
      << error_for_text("{\"robot\": \n  {\"position\": [0, 0],}}");
  EXPECT_EQ(error_for_text("").rfind("invalid JSON at line 1, column 1", 0), 0u) << error_for_text("");
  EXPECT_EQ(error_for_text(valid_scene().dump() + " x").rfind("invalid JSON", 0), 0u);
  EXPECT_EQ(error_for_text("{\"goal\": [1, 2]} // comment").rfind("invalid JSON", 0), 0u);
}

TEST(SceneJsonErrors, DuplicateKeysAreRejected) {
  EXPECT_EQ(error_for_text(R"({"goal": [1, 2], "goal": [3, 4]})"), "goal: duplicate field");
  EXPECT_EQ(error_for_text(R"({"pedestrians": [{"id": 1}, {"id": 2, "id": 3}]})"), "pedestrians[1].id: duplicate field");
}

TEST(SceneJsonErrors, TopLevelMustBeAnObject) {
  EXPECT_EQ(error_for_text("[1, 2]"), "expected a JSON object at the top level, got an array of 2 elements");
}

TEST(SceneJsonErrors, MissingFieldsAreNamed) {
  for (const char* key : {"robot", "goal", "pedestrians"}) {
    json doc = valid_scene();
    doc.erase(key);
    EXPECT_EQ(error_for(doc), std::string(key) + ": missing required field");
  }
  for (const char* key : {"position", "heading", "speed"}) {
    json doc = valid_scene();
    doc["robot"].erase(key);
    EXPECT_EQ(error_for(doc), std::string("robot.") + key + ": missing required field");
  }
  for (const char* key : {"id", "position", "velocity"}) {
    json doc = valid_scene();
    doc["pedestrians"][2].erase(key);
    EXPECT_EQ(error_for(doc), std::string("pedestrians[2].") + key + ": missing required field");
  }
  json doc = valid_scene();
  doc["workspace"].erase("max");
  EXPECT_EQ(error_for(doc), "workspace.max: missing required field");
}

TEST(SceneJsonErrors, UnknownFieldsAreRejected) {
  json doc = valid_scene();
  doc["pedestrain"] = json::array();
  EXPECT_EQ(error_for(doc).rfind("pedestrain: unknown field (expected one of: robot, goal", 0), 0u) << error_for(doc);
  doc = valid_scene();
  doc["robot"]["velocity"] = json::array({1, 0});
  EXPECT_EQ(error_for(doc), "robot.velocity: unknown field (expected one of: position, heading, speed)");
  doc = valid_scene();
  doc["pedestrians"][1]["radius"] = 0.3;
  EXPECT_EQ(error_for(doc), "pedestrians[1].radius: unknown field (expected one of: id, position, velocity)");
}

TEST(SceneJsonErrors, PointsMustBeTwoNumbers) {
  json doc = valid_scene();
  doc["robot"]["position"] = json::array({0, 0, 0});
  EXPECT_EQ(error_for(doc), "robot.position: expected an array of 2 numbers [x, y], got an array of 3 elements");
  doc = valid_scene();
  doc["goal"] = "far away";
  EXPECT_EQ(error_for(doc), "goal: expected an array of 2 numbers [x, y], got a string");
  doc = valid_scene();
  doc["pedestrians"][3]["velocity"][1] = "fast";
  EXPECT_EQ(error_for(doc), "pedestrians[3].velocity[1]: expected a finite number, got a string");
  doc = valid_scene();
  doc["pedestrians"][0]["position"][0] = nullptr;
  EXPECT_EQ(error_for(doc), "pedestrians[0].position[0]: expected a finite number, got null");
  doc = valid_scene();
  doc["robot"]["heading"] = true;
  EXPECT_EQ(error_for(doc), "robot.heading: expected a finite number, got true");
}

TEST(SceneJsonErrors, OverflowingAndHugeNumbersAreRejected) {
  // nlohmann reads 1e999 as infinity.
  std::string text = valid_scene().dump();
  const std::string target = "\"velocity\":[0,0]";  // pedestrian 4
  ASSERT_NE(text.find(target), std::string::npos) << text;
  std::string t1 = text;
  t1.replace(t1.find(target), target.size(), "\"velocity\":[0,1e999]");
  EXPECT_EQ(error_for_text(t1), "pedestrians[3].velocity[1]: expected a finite number, got a number too large to represent (1e999)");
  std::string t2 = text;
  t2.replace(t2.find(target), target.size(), "\"velocity\":[0,-1e400]");
  EXPECT_EQ(error_for_text(t2).rfind("pedestrians[3].velocity[1]: expected a finite number", 0), 0u);
  // An integer too large for 64 bits becomes a (finite) double: out of the accepted range.
  std::string t3 = text;
  t3.replace(t3.find(target), target.size(), "\"velocity\":[123456789012345678901234567890,0]");
  EXPECT_EQ(error_for_text(t3).rfind("pedestrians[3].velocity[0]: expected a number within +-1000000000, got 1.2345678901234568e+29", 0), 0u)
      << error_for_text(t3);
  json doc = valid_scene();
  doc["goal"][0] = 2e9;
  EXPECT_EQ(error_for(doc), "goal[0]: expected a number within +-1000000000, got 2000000000");
}

TEST(SceneJsonErrors, NonFiniteValuesInADocumentAreRejected) {
  json doc = valid_scene();
  doc["robot"]["position"][1] = std::nan("");
  EXPECT_THROW((void)io::plan_request_from_json(doc), io::InputError);
  try {
    (void)io::plan_request_from_json(doc);
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.path(), "robot.position[1]");
    EXPECT_EQ(e.problem().rfind("expected a finite number", 0), 0u);
  }
}

TEST(SceneJsonErrors, IdsMustBeNonNegativeIntegers) {
  const auto with_id = [](json id) {
    json doc = valid_scene();
    doc["pedestrians"][3]["id"] = std::move(id);
    return error_for(doc);
  };
  EXPECT_EQ(with_id("4"), "pedestrians[3].id: expected a non-negative integer id, got a string");
  EXPECT_EQ(with_id(1.5), "pedestrians[3].id: expected a non-negative integer id, got 1.5");
  EXPECT_EQ(with_id(1e20), "pedestrians[3].id: expected a non-negative integer id, got 1e+20");
  EXPECT_EQ(with_id(json::number_unsigned_t{18446744073709551615u}),
            "pedestrians[3].id: expected a non-negative integer id, got 18446744073709551615");
  EXPECT_EQ(with_id(-3),
            "pedestrians[3].id: expected a non-negative integer id (negative ids are reserved for anchors), got -3");
}

TEST(SceneJsonErrors, DuplicateIdsNameBothPedestrians) {
  json doc = valid_scene();
  doc["pedestrians"][3]["id"] = 2;
  EXPECT_EQ(error_for(doc), "pedestrians[3].id: duplicate id 2 (also in pedestrians[1])");
}

TEST(SceneJsonErrors, NegativeSpeedIsRejected) {
  json doc = valid_scene();
  doc["robot"]["speed"] = -0.1;
  EXPECT_EQ(error_for(doc), "robot.speed: expected a number >= 0 (m/s), got -0.1");
}

TEST(SceneJsonErrors, StartEqualToGoalIsRejected) {
  json doc = valid_scene();
  doc["goal"] = json::array({0, 0});
  EXPECT_EQ(error_for(doc), "goal: equals the robot position; nothing to plan");
  // As plan() does, only an equal goal is refused: one 1e-12 m away reads and plans.
  doc["goal"] = json::array({1e-12, 0});
  EXPECT_EQ(error_for(doc), "(no error)");
  const io::PlanRequest request = io::parse_plan_request(doc.dump());
  EXPECT_NO_THROW((void)plan(request.scene, request.config));
}

TEST(SceneJsonErrors, WorkspaceMustHavePositiveExtent) {
  json doc = valid_scene();
  doc["workspace"]["max"] = json::array({11, -5});
  EXPECT_EQ(error_for(doc), "workspace: min must be less than max in both coordinates, got min [-1, -5], max [11, -5]");
  doc["workspace"]["max"] = json::array({-2, 5});
  EXPECT_EQ(error_for(doc).rfind("workspace: min must be less than max", 0), 0u);
  doc["workspace"] = json::array();
  EXPECT_EQ(error_for(doc), "workspace: expected an object, got an array of 0 elements");
}

TEST(SceneJson, RobotAndGoalMayLieOutsideTheWorkspaceAsPlanAllows) {
  // A simulated robot may leave its data's bounding box: plan() plans such a scene, so it reads
  // back (it used to be refused).
  json doc = valid_scene();
  doc["goal"] = json::array({12, 0});
  doc["robot"]["position"] = json::array({-1.5, 0});
  EXPECT_EQ(error_for(doc), "(no error)");
  const io::PlanRequest request = io::parse_plan_request(doc.dump());
  const PlanResult r = plan(request.scene, request.config);
  EXPECT_EQ(r.status, PlanStatus::ok) << r.reason;
  ASSERT_FALSE(r.path.points.empty());
  EXPECT_EQ(r.path.points.front(), request.scene.robot.position);
  EXPECT_EQ(r.path.points.back(), request.scene.goal);
}

TEST(SceneJsonErrors, PedestriansMustBeAnArrayOfObjects) {
  json doc = valid_scene();
  doc["pedestrians"] = json::object();
  EXPECT_EQ(error_for(doc), "pedestrians: expected an array, got an object");
  doc["pedestrians"] = json::array({1});
  EXPECT_EQ(error_for(doc), "pedestrians[0]: expected an object, got 1");
}

TEST(SceneJsonErrors, ParamsAreCheckedByNameTypeAndRange) {
  const auto with_params = [](json params) {
    json doc = valid_scene();
    doc["params"] = std::move(params);
    return error_for(doc);
  };
  EXPECT_EQ(with_params(json::parse(R"({"r_ob": 1})")).rfind("params.r_ob: unknown parameter (known: r_obs, s_safe", 0), 0u)
      << with_params(json::parse(R"({"r_ob": 1})"));
  EXPECT_EQ(with_params(json::parse(R"({"d_thresh": 3})")),
            "params.d_thresh: is derived as 2 (r_obs + s_safe); set r_obs and s_safe instead");
  EXPECT_EQ(with_params(json::parse(R"({"v_max": "1"})")), "params.v_max: expected a finite number, got a string");
  EXPECT_EQ(with_params(json::array()), "params: expected an object, got an array of 0 elements");
  // Every parameter rejects a negative value, with its range and unit in the message; a count says
  // it takes whole numbers.
  for (const ConfigField<PlannerConfig>& p : PlannerConfig::fields()) {
    const std::string message = with_params(json{{std::string(p.name), -1.0}});
    const std::string kind = p.integer() ? "a whole number " : "a number ";
    EXPECT_EQ(message.rfind("params." + std::string(p.name) + ": expected " + kind, 0), 0u) << message;
    std::string unit_and_value = p.unit == "1" ? "" : " (";  // appended, not " (" + ...: GCC 12 warns falsely (-Wrestrict)
    unit_and_value.append(p.unit == "1" ? "" : p.unit).append(p.unit == "1" ? ", got -1" : "), got -1");
    EXPECT_NE(message.find(unit_and_value), std::string::npos) << message;
  }
  // A count takes whole numbers only; every parameter has a finite limit, and horizon_s may also be
  // null (+inf: never released).
  EXPECT_EQ(with_params(json{{"channel_candidates", 2.9}}), "params.channel_candidates: expected a whole number in [1, 16], got 2.9");
  EXPECT_EQ(with_params(json{{"state_expansions", 1.5}}), "params.state_expansions: expected a whole number in [1, 16], got 1.5");
  EXPECT_EQ(with_params(json{{"max_expansions", 10.25}}),
            "params.max_expansions: expected a whole number in [0, 1000000000000], got 10.25");
  EXPECT_EQ(with_params(json{{"horizon_s", 1e7}}), "params.horizon_s: expected a number in [0, 1000000] or inf (s), got 10000000");
  EXPECT_EQ(with_params(json{{"horizon_s", nullptr}}), "(no error)");
  for (const ConfigField<PlannerConfig>& p : PlannerConfig::fields()) EXPECT_TRUE(std::isfinite(p.max)) << p.name;
  // A value at an exclusive lower limit is rejected, at an inclusive one accepted.
  for (const ConfigField<PlannerConfig>& p : PlannerConfig::fields()) {
    if (!std::isfinite(p.min)) continue;
    const std::string message = with_params(json{{std::string(p.name), p.min}});
    if (p.min_exclusive) {
      EXPECT_NE(message, "(no error)") << p.name;
    } else {
      EXPECT_EQ(message, "(no error)") << p.name;
    }
  }
}

TEST(SceneJsonErrors, EveryErrorIsAnInvalidArgument) {
  // The command line catches std::invalid_argument at its edge: InputError must be one.
  EXPECT_THROW((void)io::parse_plan_request("{}"), std::invalid_argument);
}

TEST(SceneJson, ExampleScenesAreValid) {
  const char* dir = std::getenv("DYNCHAN_SOURCE_DIR");
  if (dir == nullptr) GTEST_SKIP() << "DYNCHAN_SOURCE_DIR not set";
  for (const char* name : {"crossing.json", "corridor.json", "open_field.json"}) {
    std::ifstream in(std::string(dir) + "/examples/" + name);
    ASSERT_TRUE(in) << name;
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_NO_THROW((void)io::parse_plan_request(text.str())) << name;
  }
}

}  // namespace
}  // namespace dynchan

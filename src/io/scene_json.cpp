// SPDX-License-Identifier: MIT
#include "dynchan/io/scene_json.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "dynchan/text.hpp"


namespace dynchan::io {

using nlohmann::json;
using nlohmann::ordered_json;

InputError::InputError(std::string path, std::string problem)
    : std::invalid_argument(path.empty() ? problem : path + ": " + problem),
      path_(std::move(path)),
      problem_(std::move(problem)) {}

namespace {

// --- messages ---------------------------------------------------------------------------------

std::string describe(const json& j) {
  switch (j.type()) {
    case json::value_t::null: return "null";
    case json::value_t::boolean: return j.get<bool>() ? "true" : "false";
    case json::value_t::string: return "a string";
    case json::value_t::array: return "an array of " + std::to_string(j.size()) + " elements";
    case json::value_t::object: return "an object";
    case json::value_t::number_integer: return std::to_string(j.get<std::int64_t>());
    case json::value_t::number_unsigned: return std::to_string(j.get<std::uint64_t>());
    case json::value_t::number_float: {
      const double x = j.get<double>();
      // nlohmann turns numbers too large for a double (1e999) into infinity.
      if (std::isinf(x)) return "a number too large to represent";
      return format_number(x);
    }
    case json::value_t::binary: return "binary data";
    case json::value_t::discarded: return "an invalid value";
  }
  return "an unknown value";
}

[[noreturn]] void fail(const std::string& path, std::string problem) {
  throw InputError(path, std::move(problem));
}

[[noreturn]] void fail_type(const std::string& path, std::string_view expected, const json& got) {
  fail(path, "expected " + std::string(expected) + ", got " + describe(got));
}

std::string member_path(const std::string& path, std::string_view key) {
  return path.empty() ? std::string(key) : path + "." + std::string(key);
}

std::string index_path(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

// --- typed readers ------------------------------------------------------------------------------

void require_object(const json& j, const std::string& path) {
  if (!j.is_object()) fail_type(path, "an object", j);
}

/// Rejects any key not in `allowed`.
void check_keys(const json& obj, const std::string& path,
                std::initializer_list<std::string_view> allowed) {
  for (const auto& [key, value] : obj.items()) {
    bool known = false;
    for (std::string_view a : allowed) known = known || key == a;
    if (!known) {
      std::string list;
      for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      fail(member_path(path, key), "unknown field (expected one of: " + list + ")");
    }
  }
}

const json& required(const json& obj, const std::string& path, std::string_view key) {
  const auto it = obj.find(key);
  if (it == obj.end()) fail(member_path(path, key), "missing required field");
  return *it;
}

/// A finite JSON number as a double.
double finite_number(const json& j, const std::string& path) {
  if (!j.is_number()) fail_type(path, "a finite number", j);
  const double x = j.get<double>();
  if (!std::isfinite(x)) fail_type(path, "a finite number", j);
  return x;
}

/// A finite number of magnitude at most kMaxAbsValue.
double scene_number(const json& j, const std::string& path) {
  const double x = finite_number(j, path);
  if (std::abs(x) > kMaxAbsValue)
    fail(path, "expected a number within +-" + format_number(kMaxAbsValue) + ", got " +
                   format_number(x));
  return x;
}

Vec2 vec2(const json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 2) fail_type(path, "an array of 2 numbers [x, y]", j);
  return {scene_number(j[0], index_path(path, 0)), scene_number(j[1], index_path(path, 1))};
}

PedId ped_id(const json& j, const std::string& path) {
  constexpr std::string_view expected = "a non-negative integer id";
  std::int64_t value = 0;
  if (j.is_number_unsigned()) {
    const auto u = j.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(INT64_MAX)) fail_type(path, expected, j);
    value = static_cast<std::int64_t>(u);
  } else if (j.is_number_integer()) {
    value = j.get<std::int64_t>();
  } else if (j.is_number_float()) {
    // Accept integral values written as floats (e.g. 3.0 or 1e3) when they are exact.
    const double x = j.get<double>();
    if (!std::isfinite(x) || std::trunc(x) != x || std::abs(x) > 9007199254740992.0)  // 2^53
      fail_type(path, expected, j);
    value = static_cast<std::int64_t>(x);
  } else {
    fail_type(path, expected, j);
  }
  if (value < 0)
    fail(path, "expected " + std::string(expected) + " (negative ids are reserved for anchors), got " +
                   std::to_string(value));
  return PedId{value};
}

ordered_json vec2_json(Vec2 v) { return ordered_json::array({v.x, v.y}); }

/// A time for output: +inf (an open interval end) becomes null.
ordered_json time_json(double t) {
  if (std::isinf(t) && t > 0) return nullptr;
  return t;
}

}  // namespace

// --- reading ------------------------------------------------------------------------------------

namespace {

/// Builds the document like nlohmann's own parser, but keeps the JSON path of the value being
/// read, so that a number too large for a double (which nlohmann reports as a parse error with no
/// location) is named like every other bad value, and rejects duplicate keys.
class PathTrackingSax final : public nlohmann::json_sax<json> {
 public:
  json root;
  std::optional<InputError> error;

  bool null() override { return put(nullptr); }
  bool boolean(bool v) override { return put(v); }
  bool number_integer(number_integer_t v) override { return put(v); }
  bool number_unsigned(number_unsigned_t v) override { return put(v); }
  bool number_float(number_float_t v, const string_t&) override { return put(v); }
  bool string(string_t& v) override { return put(std::move(v)); }
  bool binary(binary_t& v) override { return put(json::binary(std::move(v))); }
  bool start_object(std::size_t) override { return open(json::object()); }
  bool end_object() override { return close(); }
  bool start_array(std::size_t) override { return open(json::array()); }
  bool end_array() override { return close(); }
  bool key(string_t& k) override {
    Frame& top = stack_.back();
    if (top.container->contains(k)) {
      error.emplace(member_path(path(), k), "duplicate field");
      return false;
    }
    top.key = std::move(k);
    return true;
  }
  bool parse_error(std::size_t, const std::string& token,
                   const nlohmann::detail::exception& ex) override {
    if (ex.id == 406) {  // out_of_range.406: a number that overflows a double, e.g. 1e999
      error.emplace(value_path(), "expected a finite number, got a number too large to represent (" +
                                      token + ")");
      return false;
    }
    // ex.what() reads "[json.exception.parse_error.101] parse error at line 1, column 5: ...".
    const std::string what = ex.what();
    const std::string marker = "parse error";
    const auto at = what.find(marker);
    error.emplace("", "invalid JSON" + (at == std::string::npos ? ": " + what : what.substr(at + marker.size())));
    return false;
  }

 private:
  struct Frame {
    json* container;
    std::string key;  ///< Objects: the key of the value being read.
  };

  /// Path of the innermost open container.
  [[nodiscard]] std::string path() const {
    std::string p;
    for (std::size_t i = 0; i + 1 < stack_.size(); ++i) p = child_path(p, stack_[i], /*open=*/true);
    return p;
  }
  /// Path of the value being read (not yet inserted).
  [[nodiscard]] std::string value_path() const {
    return stack_.empty() ? std::string() : child_path(path(), stack_.back(), /*open=*/false);
  }
  /// In an array, an open child container is already its last element; a pending value is not.
  static std::string child_path(const std::string& p, const Frame& f, bool open) {
    if (!f.container->is_array()) return member_path(p, f.key);
    return index_path(p, f.container->size() - (open ? 1 : 0));
  }

  /// Inserts a value where the parser is; returns a pointer to it.
  json* insert(json&& v) {
    if (stack_.empty()) {
      root = std::move(v);
      return &root;
    }
    Frame& top = stack_.back();
    if (top.container->is_array()) {
      top.container->push_back(std::move(v));
      return &top.container->back();
    }
    json& slot = (*top.container)[top.key];
    slot = std::move(v);
    return &slot;
  }
  template <class V>
  bool put(V&& v) {
    insert(json(std::forward<V>(v)));
    return true;
  }
  bool open(json&& container) {
    json* p = insert(std::move(container));
    stack_.push_back({p, {}});
    return true;
  }
  bool close() {
    stack_.pop_back();
    return true;
  }

  std::vector<Frame> stack_;  // Pointers stay valid: a parent only grows after its child closed.
};

}  // namespace

json parse_json_text(std::string_view text) {
  // nlohmann's parser takes a NUL byte for the end of the input and ignores what follows it.
  if (const std::size_t nul = text.find('\0'); nul != std::string_view::npos) {
    fail("", "invalid JSON: a NUL byte at offset " + std::to_string(nul));
  }
  PathTrackingSax sax;
  const bool ok = json::sax_parse(text.begin(), text.end(), &sax, json::input_format_t::json,
                                  /*strict=*/true, /*ignore_comments=*/false);
  if (!ok || sax.error) {
    if (sax.error) throw *sax.error;
    fail("", "invalid JSON");
  }
  return std::move(sax.root);
}

void apply_params(const json& params, std::string_view path_view, PlannerConfig& config) {
  const std::string path(path_view);
  require_object(params, path);
  for (const auto& [key, value] : params.items()) {
    const std::string key_path = member_path(path, key);
    const ConfigField<PlannerConfig>* field = find_field<PlannerConfig>(key);
    if (field == nullptr) {
      if (key == "d_thresh")
        fail(key_path, "is derived as 2 (r_obs + s_safe); set r_obs and s_safe instead");
      fail(key_path, "unknown parameter (known: " + field_names<PlannerConfig>() + ")");
    }
    // JSON has no infinity: a parameter that may be +inf (horizon_s) is written as null, and read so.
    const double x = value.is_null() && field->infinity_allowed() ? HUGE_VAL : finite_number(value, key_path);
    if (const std::string problem = field->problem(x); !problem.empty()) fail(key_path, problem);
    field->set(config, x);
  }
  try {
    validate(config);
  } catch (const std::invalid_argument& e) {
    fail(path, e.what());
  }
}

PlanRequest plan_request_from_json(const json& doc) {
  if (!doc.is_object()) fail_type("", "a JSON object at the top level", doc);
  check_keys(doc, "", {"robot", "goal", "pedestrians", "workspace", "params", "name", "description"});
  PlanRequest request;
  Scene& scene = request.scene;

  // Robot.
  const json& robot = required(doc, "", "robot");
  require_object(robot, "robot");
  check_keys(robot, "robot", {"position", "heading", "speed"});
  scene.robot.position = vec2(required(robot, "robot", "position"), "robot.position");
  scene.robot.heading_rad = scene_number(required(robot, "robot", "heading"), "robot.heading");
  scene.robot.speed_mps = scene_number(required(robot, "robot", "speed"), "robot.speed");
  if (scene.robot.speed_mps < 0.0)
    fail("robot.speed", "expected a number >= 0 (m/s), got " + format_number(scene.robot.speed_mps));

  // Goal.
  scene.goal = vec2(required(doc, "", "goal"), "goal");
  // Exactly equal, as plan() refuses it: a goal 1e-12 m away is planned (hostile tests do so).
  if (scene.goal == scene.robot.position) fail("goal", "equals the robot position; nothing to plan");

  // Pedestrians.
  const json& peds = required(doc, "", "pedestrians");
  if (!peds.is_array()) fail_type("pedestrians", "an array", peds);
  std::unordered_map<std::int64_t, std::size_t> first_index;
  scene.pedestrians.reserve(peds.size());
  for (std::size_t i = 0; i < peds.size(); ++i) {
    const std::string path = index_path("pedestrians", i);
    const json& p = peds[i];
    require_object(p, path);
    check_keys(p, path, {"id", "position", "velocity"});
    Pedestrian ped;
    ped.id = ped_id(required(p, path, "id"), path + ".id");
    ped.position = vec2(required(p, path, "position"), path + ".position");
    ped.velocity = vec2(required(p, path, "velocity"), path + ".velocity");
    const auto [it, inserted] = first_index.emplace(ped.id.value, i);
    if (!inserted)
      fail(path + ".id", "duplicate id " + std::to_string(ped.id.value) + " (also in " +
                             index_path("pedestrians", it->second) + ")");
    scene.pedestrians.push_back(ped);
  }

  // Workspace.
  if (const auto it = doc.find("workspace"); it != doc.end()) {
    const json& ws = *it;
    require_object(ws, "workspace");
    check_keys(ws, "workspace", {"min", "max"});
    Workspace w;
    w.min = vec2(required(ws, "workspace", "min"), "workspace.min");
    w.max = vec2(required(ws, "workspace", "max"), "workspace.max");
    if (!(w.min.x < w.max.x && w.min.y < w.max.y))
      fail("workspace", "min must be less than max in both coordinates, got min [" +
                            format_number(w.min.x) + ", " + format_number(w.min.y) + "], max [" +
                            format_number(w.max.x) + ", " + format_number(w.max.y) + "]");
    // The robot and the goal may lie outside it, as plan() allows (a simulated robot may leave the
    // data's bounding box): every scene a planning call accepts reads back.
    scene.workspace = w;
  }

  // Parameter overrides.
  if (const auto it = doc.find("params"); it != doc.end()) apply_params(*it, "params", request.config);
  return request;
}

PlanRequest parse_plan_request(std::string_view text) {
  return plan_request_from_json(parse_json_text(text));
}

// --- writing ------------------------------------------------------------------------------------

ordered_json params_to_json(const PlannerConfig& config) {
  ordered_json out = ordered_json::object();
  for (const auto& f : PlannerConfig::fields()) out[std::string(f.name)] = f.get(config);
  out["d_thresh"] = config.d_thresh();
  return out;
}

ordered_json to_json(const PlanRequest& request) {
  const Scene& scene = request.scene;
  ordered_json doc = ordered_json::object();
  doc["robot"] = {{"position", vec2_json(scene.robot.position)},
                  {"heading", scene.robot.heading_rad},
                  {"speed", scene.robot.speed_mps}};
  doc["goal"] = vec2_json(scene.goal);
  ordered_json peds = ordered_json::array();
  for (const Pedestrian& p : scene.pedestrians)
    peds.push_back({{"id", p.id.value}, {"position", vec2_json(p.position)},
                    {"velocity", vec2_json(p.velocity)}});
  doc["pedestrians"] = std::move(peds);
  if (scene.workspace)
    doc["workspace"] = {{"min", vec2_json(scene.workspace->min)},
                        {"max", vec2_json(scene.workspace->max)}};
  ordered_json params = ordered_json::object();
  for (const auto& f : PlannerConfig::fields()) params[std::string(f.name)] = f.get(request.config);
  doc["params"] = std::move(params);
  return doc;
}

ordered_json to_json(const PlanResult& result, const PlannerConfig& config) {
  ordered_json doc = ordered_json::object();
  doc["status"] = std::string(to_string(result.status));
  if (result.status != PlanStatus::ok) doc["reason"] = result.reason;
  doc["params"] = params_to_json(config);

  ordered_json channel = ordered_json::array();
  for (const auto& face : result.channel) {
    ordered_json ids = ordered_json::array();
    // .at(): an index outside `vertices` is a planner bug, reported rather than read out of bounds.
    for (int v : face) ids.push_back(result.vertices.at(static_cast<std::size_t>(v)).id.value);
    channel.push_back(std::move(ids));
  }
  doc["channel"] = std::move(channel);

  ordered_json gates = ordered_json::array();
  for (const GateCrossing& g : result.gates) {
    ordered_json feasible = ordered_json::array();
    for (const Interval& iv : g.feasible.intervals)
      feasible.push_back(ordered_json::array({time_json(iv.lo), time_json(iv.hi)}));
    gates.push_back({{"a", g.a.value}, {"b", g.b.value}, {"eta_s", g.eta_s},
                     {"feasible_s", std::move(feasible)}, {"checked", g.checked}});
  }
  doc["gates"] = std::move(gates);

  ordered_json points = ordered_json::array();
  for (Vec2 p : result.path.points) points.push_back(vec2_json(p));
  doc["path"] = {{"points", std::move(points)},
                 {"times_s", result.path.times_s},
                 {"length_m", result.path.length_m},
                 {"duration_s", result.path.duration_s}};

  doc["timing_us"] = {{"triangulation", result.timing.triangulation_us},
                      {"search", result.timing.search_us},
                      {"funnel", result.timing.funnel_us},
                      {"total", result.timing.total_us}};
  // The clearance circle kept around each gate end (after the funnel's consistency shrinking) and
  // around each pedestrian beside the channel that the path was planned round.
  json circles = json::array();
  for (std::size_t i = 0; i < result.circles.size() && i < result.vertices.size(); ++i) {
    if (result.circles[i].radius > 0.0)
      circles.push_back({{"id", result.vertices[i].id.value},
                         {"center", vec2_json(result.circles[i].center)},
                         {"radius_m", result.circles[i].radius}});
  }
  doc["circles"] = circles;
  if (result.local_free_circle)
    doc["local_free_circle"] = {{"center", vec2_json(result.local_free_circle->center)},
                                {"radius_m", result.local_free_circle->radius}};
  doc["expansions"] = result.expansions;
  return doc;
}

std::string dump(const ordered_json& doc, bool pretty) {
  return doc.dump(pretty ? 2 : -1, ' ', /*ensure_ascii=*/false, json::error_handler_t::replace);
}

}  // namespace dynchan::io

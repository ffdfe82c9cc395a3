// SPDX-License-Identifier: MIT
#include "dynchan/io/results.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <thread>

#include <unistd.h>

#include "dynchan/version.hpp"

namespace dynchan::io {

namespace detail {
const char* git_commit();  // generated at build time (cmake/git_commit.cmake)
}  // namespace detail

const std::vector<std::string>& trial_csv_columns() {
  static const std::vector<std::string> columns{
      "trial",          "start_time_s",   "start_x",           "start_y",          "goal_x",
      "goal_y",         "outcome",        "travel_time_s",     "path_length_m",    "spl",
      "min_distance_m", "personal_space_s", "plan_time_mean_us", "plan_time_max_us", "peds_mean",
      "cycles",         "no_solution_cycles", "reason",     "collision_class",  "ped_seen_s",
      "prediction_error_m", "robot_speed_mps", "ped_speed_mps", "passive",       "planner_status"};
  return columns;
}

namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string csv_text(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}

double finite_or_zero(double v) { return std::isfinite(v) ? v : 0.0; }

}  // namespace

std::string trials_csv(const std::vector<sim::TrialResult>& results) {
  std::ostringstream out;
  const auto& cols = trial_csv_columns();
  for (std::size_t i = 0; i < cols.size(); ++i) out << (i ? "," : "") << cols[i];
  out << '\n';
  for (const sim::TrialResult& r : results) {
    out << r.spec.index << ',' << num(r.spec.start_time_s) << ',' << num(r.spec.start.x) << ','
        << num(r.spec.start.y) << ',' << num(r.spec.goal.x) << ',' << num(r.spec.goal.y) << ','
        << sim::to_string(r.outcome) << ',' << num(r.travel_time_s) << ',' << num(r.path_length_m) << ','
        << num(r.spl) << ',' << (r.min_distance_m >= 0.0 ? num(r.min_distance_m) : "") << ','
        << num(r.personal_space_s) << ',' << num(r.plan_time_mean_us) << ',' << num(r.plan_time_max_us) << ','
        << num(r.peds_mean) << ',' << r.cycles << ',' << r.no_solution_cycles << ',' << csv_text(r.reason) << ',';
    if (const auto& c = r.collision) {
      out << sim::to_string(c->collision_class) << ',' << num(c->ped_seen_s) << ','
          << (c->prediction_error_m ? num(*c->prediction_error_m) : "") << ',' << num(c->robot_speed_mps) << ','
          << num(c->ped_speed_mps) << ',' << (c->passive ? "true" : "false") << ',';
    } else {
      out << ",,,,,,";
    }
    out << csv_text(r.planner_status) << '\n';
  }
  return out.str();
}

namespace {

nlohmann::json robot_json(const sim::CarState& s) {
  return {{"x", s.position.x},
          {"y", s.position.y},
          {"heading_rad", s.heading_rad},
          {"speed_mps", s.speed_mps},
          {"steering_rad", s.steering_rad}};
}

nlohmann::json pedestrians_json(std::span<const Pedestrian> peds) {
  nlohmann::json out = nlohmann::json::array();
  for (const Pedestrian& p : peds) {
    out.push_back({{"id", p.id.value}, {"x", p.position.x}, {"y", p.position.y}, {"vx", p.velocity.x}, {"vy", p.velocity.y}});
  }
  return out;
}

std::string line(const nlohmann::json& j) { return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace); }

}  // namespace

std::string trace_cycle_line(const sim::TrialSpec& spec, const sim::StepRecord& step) {
  nlohmann::json j;
  j["trial"] = spec.index;
  j["time_s"] = step.time_s;
  j["crowd_time_s"] = spec.start_time_s + step.time_s;
  j["robot"] = robot_json(*step.robot);
  j["command"] = {{"speed_mps", step.command->speed_mps}, {"steering_rad", step.command->steering_rad}};
  j["status"] = std::string(to_string(step.decision->status));
  j["ok"] = step.decision->ok();
  // The path planned this cycle, also when a command drives it (dc steers by pure pursuit of it).
  if (!step.decision->path.points.empty()) {
    nlohmann::json points = nlohmann::json::array();
    for (const Vec2 p : step.decision->path.points) points.push_back({p.x, p.y});
    j["path"] = {{"points", points}, {"times_s", step.decision->path.times_s}};
  } else {
    j["path"] = nullptr;
  }
  j["pedestrians"] = pedestrians_json(step.sensed);
  return line(j);
}

std::string trace_end_line(const sim::TrialResult& r, std::span<const Pedestrian> present) {
  nlohmann::json j;
  j["trial"] = r.spec.index;
  j["time_s"] = r.travel_time_s;
  j["crowd_time_s"] = r.spec.start_time_s + r.travel_time_s;
  j["end"] = std::string(sim::to_string(r.outcome));
  j["reason"] = r.reason;
  j["robot"] = robot_json(r.final_state);
  j["pedestrians"] = pedestrians_json(present);
  return line(j);
}

nlohmann::json provenance() {
  char host[256] = "unknown";
  ::gethostname(host, sizeof host - 1);
  nlohmann::json p;
  p["dynchan_version"] = kVersion;
  p["git_commit"] = detail::git_commit();
#if defined(__clang__)
  p["compiler"] = std::string("clang ") + __clang_version__;
#elif defined(__GNUC__)
  p["compiler"] = std::string("gcc ") + __VERSION__;
#else
  p["compiler"] = "unknown";
#endif
  p["machine"] = {{"hostname", host}, {"hardware_threads", std::thread::hardware_concurrency()}};
  return p;
}

nlohmann::json sim_config_json(const sim::SimConfig& c) {
  nlohmann::json j;
  j["control_hz"] = c.control_hz;
  j["goal_tolerance_m"] = c.goal_tolerance_m;
  j["collision_distance_m"] = c.collision_distance_m;
  j["personal_space_m"] = c.personal_space_m;
  j["sensor_range_m"] = std::isfinite(c.sensor_range_m) ? nlohmann::json(c.sensor_range_m) : nlohmann::json(nullptr);
  j["prediction"] = std::string(sim::to_string(c.prediction));
  j["robot"] = {{"wheelbase_m", c.robot.wheelbase_m},
                {"max_speed_mps", c.robot.max_speed_mps},
                {"max_accel_mps2", c.robot.max_accel_mps2},
                {"max_brake_mps2", c.robot.max_brake_mps2},
                {"max_steering_rad", c.robot.max_steering_rad},
                {"max_steering_rate_radps", c.robot.max_steering_rate_radps}};
  j["pursuit"] = {{"lookahead_gain_s", c.pursuit.lookahead_gain_s},
                  {"min_lookahead_m", c.pursuit.min_lookahead_m},
                  {"max_lookahead_m", c.pursuit.max_lookahead_m},
                  {"creep_speed_mps", c.pursuit.creep_speed_mps},
                  {"stop_brake_fraction", c.pursuit.stop_brake_fraction},
                  {"arrival_tolerance_m", c.pursuit.arrival_tolerance_m},
                  {"search_window_m", c.pursuit.search_window_m}};
  return j;
}

nlohmann::json summary_json(const std::string& dataset, const planners::Planner& planner, const sim::SimConfig& config,
                            const std::vector<sim::TrialResult>& results, std::uint64_t seed) {
  return summary_json(dataset, planner.name(), planner.params(), config, results, seed);
}

nlohmann::json summary_json(const std::string& dataset, std::string_view planner, const std::vector<NamedParam>& planner_params,
                            const sim::SimConfig& config, const std::vector<sim::TrialResult>& results, std::uint64_t seed) {
  const sim::Summary s = sim::summarize(results);
  nlohmann::json j;
  j["dataset"] = dataset;
  j["planner"] = std::string(planner);
  nlohmann::json params;
  for (const auto& [name, value] : planner_params) params[name] = std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
  j["params"] = {{"planner", params}, {"sim", sim_config_json(config)}};
  j["seed"] = seed;
  j["prediction"] = std::string(sim::to_string(config.prediction));
  j["trials"] = s.trials;
  j["success_rate"] = s.success_rate;
  j["collision_rate"] = s.collision_rate;
  j["timeout_rate"] = s.timeout_rate;
  j["error_rate"] = s.error_rate;
  nlohmann::json classes;
  for (std::size_t k = 0; k < sim::kCollisionClasses.size(); ++k) {
    classes[std::string(sim::to_string(sim::kCollisionClasses[k]))] = s.collision_classes[k];
  }
  j["collision_classes"] = classes;
  // null when every trial is start_blocked.
  j["success_rate_not_start_blocked"] = std::isfinite(s.success_rate_not_start_blocked)
                                            ? nlohmann::json(s.success_rate_not_start_blocked)
                                            : nlohmann::json(nullptr);
  j["travel_time_mean_s"] = finite_or_zero(s.travel_time_mean_s);
  j["travel_time_std_s"] = finite_or_zero(s.travel_time_std_s);
  j["spl_mean"] = s.spl_mean;
  // null when no trial saw anyone (every trial ended in an error before its first cycle, say).
  j["min_distance_mean_m"] = std::isfinite(s.min_distance_mean_m) ? nlohmann::json(s.min_distance_mean_m) : nlohmann::json(nullptr);
  j["personal_space_mean_s"] = s.personal_space_mean_s;
  j["plan_time_mean_us"] = s.plan_time_mean_us;
  j["plan_time_std_us"] = s.plan_time_std_us;
  j["plan_time_p99_us"] = s.plan_time_p99_us;
  j["peds_per_frame_mean"] = s.peds_per_frame_mean;
  j["peds_per_frame_std"] = s.peds_per_frame_std;
  j["provenance"] = provenance();
  return j;
}

}  // namespace dynchan::io

// SPDX-License-Identifier: MIT
// The JSON file formats of the planner: a scene (robot, goal, crowd, optional workspace and
// parameter overrides) in, a plan result out. Shared by every command-line tool.
//
// Scene format (metres, seconds, radians):
//   {"robot": {"position": [x, y], "heading": rad, "speed": m_per_s},
//    "goal": [x, y],
//    "pedestrians": [{"id": int, "position": [x, y], "velocity": [vx, vy]}, ...],
//    "workspace": {"min": [x, y], "max": [x, y]},      (optional)
//    "params": {"r_obs": 1.0, ...},                    (optional: PlannerConfig overrides by name)
//    "name": "...", "description": "..."}              (optional, ignored)
// Any other field is an error, so that a misspelt name never goes unnoticed.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

#include <nlohmann/json_fwd.hpp>

#include "dynchan/planner/config.hpp"
#include "dynchan/planner/plan.hpp"
#include "dynchan/scene.hpp"

namespace dynchan::io {

/// Largest magnitude accepted for any coordinate, velocity component or heading in a scene file.
/// Keeps squared distances far from overflow; the planner's tolerances assume coordinates up to 1e6 m.
inline constexpr double kMaxAbsValue = 1e9;

/// Bad input: `path` says where (e.g. "pedestrians[3].velocity[1]", empty for the document or
/// the file itself) and `problem` what; what() is "path: problem", or just the problem.
class InputError : public std::invalid_argument {
 public:
  InputError(std::string path, std::string problem);
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] const std::string& problem() const { return problem_; }

 private:
  std::string path_;
  std::string problem_;
};

/// A planning request as read from a scene file.
struct PlanRequest {
  Scene scene;           ///< Robot, goal, crowd, workspace.
  PlannerConfig config;  ///< Defaults with the file's "params" applied.
};

/// Parses JSON text strictly (no comments, nothing after the value). Throws InputError for
/// invalid JSON, giving line and column.
nlohmann::json parse_json_text(std::string_view text);

/// Reads a scene document with full validation. Throws InputError naming the first problem.
PlanRequest plan_request_from_json(const nlohmann::json& doc);

/// parse_json_text followed by plan_request_from_json.
PlanRequest parse_plan_request(std::string_view text);

/// Applies a "params" object to `config`; `path` is the object's JSON path, used in messages.
/// Unknown names, non-numbers and values outside a parameter's range throw InputError; null is
/// +inf for a parameter that may be infinite (horizon_s), as to_json writes it.
void apply_params(const nlohmann::json& params, std::string_view path, PlannerConfig& config);

/// The scene as a document that plan_request_from_json reads back to the same values. Params
/// are written in full (every PlannerConfig value by name).
nlohmann::ordered_json to_json(const PlanRequest& request);

/// Every PlannerConfig value by name, plus the derived "d_thresh".
nlohmann::ordered_json params_to_json(const PlannerConfig& config);

/// The plan output document: status, reason (when not ok), params, channel (faces as triples of
/// vertex ids), gates, path, timing_us, local_free_circle (when present) and expansions.
nlohmann::ordered_json to_json(const PlanResult& result, const PlannerConfig& config);

/// Serialises a document: one line, or indented by two spaces when pretty. Non-finite numbers
/// become null. Never throws for documents built by this library.
std::string dump(const nlohmann::ordered_json& doc, bool pretty);

}  // namespace dynchan::io

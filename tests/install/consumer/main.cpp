// Plans a scene read from JSON and makes a baseline planner, through an installed dynchan: the
// headers, the static libraries and their dependencies all come from find_package(dynchan).
#include <cmath>
#include <cstdio>

#include "dynchan/io/scene_json.hpp"
#include "dynchan/planner/plan.hpp"
#include "dynchan/planners/planner.hpp"
#include "dynchan/planners/registry.hpp"

int main() {
  const dynchan::io::PlanRequest request = dynchan::io::parse_plan_request(R"({
    "robot": {"position": [0, 0], "heading": 0, "speed": 0},
    "goal": [10, 0],
    "pedestrians": [{"id": 1, "position": [5, 0.5], "velocity": [0, -1]},
                    {"id": 2, "position": [5, -2], "velocity": [0, 1]},
                    {"id": 3, "position": [6, 3], "velocity": [-1, 0]}]})");
  const dynchan::PlanResult result = dynchan::plan(request.scene, request.config);
  if (result.status != dynchan::PlanStatus::ok || result.path.points.empty() ||
      !std::isfinite(result.path.length_m)) {
    std::fprintf(stderr, "consumer: plan() gave %s\n", std::string(dynchan::to_string(result.status)).c_str());
    return 1;
  }
  if (!dynchan::planners::make_planner("gvo")) {
    std::fprintf(stderr, "consumer: make_planner(\"gvo\") gave nothing\n");
    return 1;
  }
  std::printf("consumer: ok, %.2f m\n", result.path.length_m);
  return 0;
}

// SPDX-License-Identifier: MIT
// `dynchan plan SCENE.json`: reads a scene, plans once, prints the result as one JSON object.
#include <cstdio>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "dynchan/io/scene_json.hpp"
#include "dynchan/planner/plan.hpp"

namespace dynchan::cli {
namespace {

struct PlanOptions {
  std::string scene_path;   ///< Scene file, or "-" for stdin.
  std::string output_path;  ///< Empty: stdout.
  bool pretty = false;
  bool summary = false;
};

void print_summary(const io::PlanRequest& request, const PlanResult& result) {
  std::size_t checked = 0;
  for (const GateCrossing& g : result.gates) checked += g.checked ? 1 : 0;
  std::string text = "dynchan plan: status " + std::string(to_string(result.status));
  if (result.status != PlanStatus::ok) text += " (" + result.reason + ")";
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "\n  pedestrians:   %zu\n  gates crossed: %zu (%zu checked, %zu beyond the horizon)"
                "\n  path:          %.2f m in %.2f s (%zu points)\n  expansions:    %zu"
                "\n  timing:        %.0f us total (triangulation %.0f, search %.0f, funnel %.0f)\n",
                request.scene.pedestrians.size(), result.gates.size(), checked,
                result.gates.size() - checked, result.path.length_m, result.path.duration_s,
                result.path.points.size(), result.expansions, result.timing.total_us,
                result.timing.triangulation_us, result.timing.search_us, result.timing.funnel_us);
  text += buf;
  std::fputs(text.c_str(), stderr);
  std::fflush(stderr);
}

int run_plan(const PlanOptions& options) {
  const std::string text = read_input(options.scene_path);
  const io::PlanRequest request = io::parse_plan_request(text);
  const PlanResult result = plan(request.scene, request.config);
  // The whole document is built before anything is written: never partial JSON on failure.
  const std::string out = io::dump(io::to_json(result, request.config), options.pretty) + "\n";
  write_output(options.output_path, out);
  if (options.summary) print_summary(request, result);
  return kExitOk;
}

}  // namespace

Command add_plan_command(CLI::App& app) {
  auto options = std::make_shared<PlanOptions>();
  CLI::App* sub = app.add_subcommand("plan", "Plan a path through a crowd scene and print it as JSON");
  sub->add_option("SCENE", options->scene_path, "Scene file (JSON), or - for standard input")
      ->required();
  sub->add_flag("--pretty", options->pretty, "Indent the JSON output");
  sub->add_option("-o,--output", options->output_path,
                  "Write the JSON to FILE instead of standard output (atomically)");
  sub->add_flag("--summary", options->summary,
                "Print a short human-readable summary on standard error");
  sub->footer(
      "Scene: {\"robot\": {\"position\": [x, y], \"heading\": rad, \"speed\": m/s}, \"goal\": [x, y],\n"
      "        \"pedestrians\": [{\"id\": int, \"position\": [x, y], \"velocity\": [vx, vy]}],\n"
      "        \"workspace\": {\"min\": [x, y], \"max\": [x, y]} (optional),\n"
      "        \"params\": {name: value} (optional PlannerConfig overrides)}\n"
      "Units: metres, seconds, radians. Status no_path still exits 0.");
  return {sub, [options, sub] {
            if (sub->count("--output") > 0 && options->output_path.empty())
              throw UsageError("--output must not be empty (use - for standard output)");
            reject_output_over_inputs(options->output_path, "--output", {options->scene_path});
            return run_plan(*options);
          }};
}

}  // namespace dynchan::cli

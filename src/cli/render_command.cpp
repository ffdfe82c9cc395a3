// SPDX-License-Identifier: MIT
// `dynchan render`: one planning cycle as an SVG, like the paper's figures. Either a scene file
// (planned once), or a moment of a trial: the trial is simulated up to that time and the planner's
// view at that cycle is drawn, with the robot's trail.
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "commands.hpp"
#include "dynchan/io/scene_json.hpp"
#include "dynchan/planners/dc_planner.hpp"
#include "dynchan/render/svg.hpp"
#include "dynchan/trials/trial.hpp"

namespace dynchan::cli {
namespace {

struct RenderOptions {
  std::string scene;  // a scene file, or empty
  DataOptions source;
  int trial = 0;
  double time_s = 10.0;
  double sensor_range_m = 0.0;
  std::string out = "render.svg";
};

int render_scene_file(const RenderOptions& o) {
  const io::PlanRequest request = io::parse_plan_request(read_input(o.scene));
  const PlanResult result = plan(request.scene, request.config);
  render::SvgOptions svg;
  svg.title = o.scene;
  svg.config = request.config;
  write_output(o.out, render::render_svg(request.scene, result, svg));
  std::fprintf(stderr, "dynchan render: wrote %s (%s)\n", o.out.c_str(), std::string(to_string(result.status)).c_str());
  return kExitOk;
}

int render_trial_moment(const RenderOptions& o) {
  const sim::DatasetCrowd crowd(load_data(o.source));
  const auto specs = paper_trials(crowd, 3.0, 1, static_cast<std::size_t>(o.trial) + 1);
  if (o.trial < 0 || static_cast<std::size_t>(o.trial) >= specs.size()) {
    throw UsageError("--trial must be in [0, " + std::to_string(specs.size() - 1) + "] for " + crowd.name());
  }
  sim::SimConfig config;
  if (o.sensor_range_m > 0.0) config.sensor_range_m = o.sensor_range_m;
  const PlannerConfig pc = planners::dc_config("dc", parse_params(o.source.params));
  planners::DynamicChannelPlanner planner(pc);
  sim::TrialSpec spec = specs[static_cast<std::size_t>(o.trial)];
  const double full_limit_s = spec.time_limit_s;
  spec.time_limit_s = std::min(spec.time_limit_s, o.time_s + 1e-9);
  std::vector<Vec2> trail;
  std::optional<Scene> scene;
  std::optional<PlanResult> result;
  double shown_t = 0.0;
  const sim::TrialResult r = sim::run_trial(crowd, planner, spec, config, [&](const sim::StepRecord& step) {
    trail.push_back(step.robot->position);
    scene = planner.last_scene();
    result = planner.last_result();
    shown_t = step.time_s;
  });
  if (!scene) throw UsageError("the trial ended before its first planning cycle");
  render::SvgOptions svg;
  // Cut at --time, the trial has not timed out: it is under way, unless it ended before.
  const bool ended = r.outcome != sim::Outcome::timeout || spec.time_limit_s >= full_limit_s;
  char state[64] = "under way";
  if (ended) std::snprintf(state, sizeof state, "%s at %.1f s", std::string(sim::to_string(r.outcome)).c_str(), r.travel_time_s);
  svg.title = crowd.name() + " (" + std::string(state) + ")";
  svg.trial = o.trial;
  svg.time_s = shown_t;
  svg.config = pc;
  svg.trail = trail;
  if (o.sensor_range_m > 0.0) svg.sensor_range_m = o.sensor_range_m;
  write_output(o.out, render::render_svg(*scene, *result, svg));
  std::fprintf(stderr, "dynchan render: wrote %s (trial %d at t = %.1f s%s)\n", o.out.c_str(), o.trial, shown_t,
               ended && r.travel_time_s < o.time_s ? (std::string(", its last cycle: the trial ended, ") + state).c_str() : "");
  return kExitOk;
}

}  // namespace

Command add_render_command(CLI::App& app) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* sub = app.add_subcommand("render", "Draw one planning cycle as an SVG: a scene file, or a moment of a trial");
  sub->add_option("SCENE", o->scene, "Scene file (JSON) to plan and draw");
  add_data_options(sub, o->source);
  sub->add_option("--trial", o->trial, "Trial index in the paper schedule")
      ->capture_default_str()
      ->check(whole_number(0, static_cast<long long>(sim::kMaxScheduleTrials) - 1));
  sub->add_option("--time", o->time_s, "Seconds into the trial")->capture_default_str()->check(nonnegative_real());
  sub->add_option("--sensor-range-m", o->sensor_range_m, "Sensor range (0: unlimited)")
      ->capture_default_str()
      ->check(nonnegative_real());
  sub->add_option("-o,--output", o->out, "SVG file to write")->capture_default_str();
  return {sub, [o, sub] {
            if (o->out.empty()) throw UsageError("--output must not be empty (use - for standard output)");
            if (!o->scene.empty() && !o->source.data.empty()) throw UsageError("give a SCENE file or --data, not both");
            if (!o->scene.empty()) {
              const std::string why = "applies only with --data (a SCENE file is drawn as it is)";
              reject_data_options(*sub, why);
              for (const char* option : {"--trial", "--time", "--sensor-range-m"}) reject_if_given(*sub, option, why);
              reject_if_given(*sub, "--param", "applies only with --data (a SCENE file sets its parameters in \"params\")");
              reject_output_over_inputs(o->out, "--output", {o->scene});
              return render_scene_file(*o);
            }
            if (!o->source.data.empty()) {
              reject_output_over_inputs(o->out, "--output", data_input_files(o->source));
              return render_trial_moment(*o);
            }
            throw UsageError("give a SCENE file or --data with --trial and --time");
          }};
}

}  // namespace dynchan::cli

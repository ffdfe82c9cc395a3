// SPDX-License-Identifier: MIT
// `dynchan replay`: one trial as a self-contained HTML episode viewer (src/bench/episode.cpp).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "dynchan/bench/episode.hpp"
#include "dynchan/planners/registry.hpp"

namespace dynchan::cli {
namespace {

struct ReplayOptions {
  DataOptions source;
  bool synthetic = false;
  std::uint64_t seed = 1;
  int trial = 0;
  std::string planner = "dc";
  double sensor_range_m = 0.0;  // 0: unlimited
  std::string out = "episode.html";
  std::string json_out;
};

int run_replay(const ReplayOptions& o, const CLI::App& sub) {
  if (o.synthetic == !o.source.data.empty()) throw UsageError("give --data NAME or --synthetic (one of them)");
  if (o.synthetic) reject_data_options(sub, "applies only with --data");
  if (o.out.empty()) throw UsageError("--output must not be empty (use - for standard output)");
  if (!o.json_out.empty() && same_output(o.out, o.json_out)) throw UsageError("--output and --json name the same file");
  if (!o.synthetic) {
    const std::vector<std::string> inputs = data_input_files(o.source);
    reject_output_over_inputs(o.out, "--output", inputs);
    reject_output_over_inputs(o.json_out, "--json", inputs);
  }
  check_output_path(o.out, "--output");
  if (!o.json_out.empty()) check_output_path(o.json_out, "--json");
  sim::SimConfig config;
  if (o.sensor_range_m > 0.0) config.sensor_range_m = o.sensor_range_m;
  const auto planner = planners::make_planner(o.planner, parse_params(o.source.params));

  std::shared_ptr<const sim::CrowdSource> crowd;
  sim::TrialSpec spec;
  if (o.synthetic) {
    sim::SyntheticCrowdConfig cc;
    const double warmup_s = 30.0, limit_s = 120.0;  // as `dynchan sim --synthetic` and the observability experiment
    cc.duration_s = warmup_s + limit_s + 1.0;
    spec = sim::synthetic_trial(cc, o.trial, o.seed, warmup_s, limit_s);
    crowd = std::make_shared<sim::SyntheticCrowdSource>(cc, spec.seed);
  } else {
    auto dataset = std::make_shared<sim::DatasetCrowd>(load_data(o.source));
    const auto specs = paper_trials(*dataset, 3.0, o.seed, static_cast<std::size_t>(o.trial) + 1);
    if (static_cast<std::size_t>(o.trial) >= specs.size())
      throw UsageError("--trial must be in [0, " + std::to_string(specs.size() - 1) + "] for " + dataset->name());
    spec = specs[static_cast<std::size_t>(o.trial)];
    crowd = dataset;
  }
  const bench::Episode episode = bench::record_episode(*crowd, *planner, spec, config);
  Outputs outputs;
  outputs.add(o.out, bench::episode_html(episode));
  if (!o.json_out.empty()) outputs.add(o.json_out, bench::episode_json(episode).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  outputs.commit();
  std::fprintf(stderr, "dynchan replay: %s trial %d with %s: %s after %.1f s (%zu cycles); wrote %s\n", episode.crowd.c_str(),
               spec.index, o.planner.c_str(), std::string(sim::to_string(episode.result.outcome)).c_str(),
               episode.result.travel_time_s, episode.frames.size(), o.out == "-" ? "standard output" : o.out.c_str());
  return kExitOk;
}

}  // namespace

Command add_replay_command(CLI::App& app) {
  auto o = std::make_shared<ReplayOptions>();
  CLI::App* sub = app.add_subcommand("replay", "Write one trial as a self-contained HTML episode viewer");
  add_data_options(sub, o->source);
  sub->add_flag("--synthetic", o->synthetic, "Use the synthetic crowd of the observability experiment");
  sub->add_option("--seed", o->seed, "Seed (synthetic crowd: trial K uses crowd seed SEED + K)")
      ->capture_default_str()
      ->check(seed_number());
  sub->add_option("--trial", o->trial, "Trial index (paper schedule, or synthetic schedule)")
      ->capture_default_str()
      ->check(whole_number(0, static_cast<long long>(sim::kMaxScheduleTrials) - 1));
  sub->add_option("--planner", o->planner, "Planner name")->capture_default_str();
  sub->add_option("--sensor-range-m", o->sensor_range_m, "Sensor range in metres (0: unlimited)")
      ->capture_default_str()
      ->check(nonnegative_real());
  sub->add_option("-o,--output", o->out, "HTML file to write (- for standard output)")->capture_default_str();
  sub->add_option("--json", o->json_out, "Also write the recorded episode as JSON here");
  return {sub, [o, sub] { return run_replay(*o, *sub); }};
}

}  // namespace dynchan::cli

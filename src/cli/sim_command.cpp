// SPDX-License-Identifier: MIT
// `dynchan sim`: the paper's trials on a replayed data set (or the synthetic crowd), scored into
// trials.csv and summary.json.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include <unistd.h>

#include "commands.hpp"
#include "dynchan/io/results.hpp"
#include "dynchan/trials/named_trials.hpp"
#include "dynchan/trials/oracle.hpp"
#include "dynchan/trials/trial.hpp"

namespace dynchan::cli {

namespace fs = std::filesystem;

std::string default_data_dir() {
  const char* env = std::getenv("DYNCHAN_DATA");
  return env != nullptr ? env : "";
}

fs::path resolve_dataset(const std::string& data, const std::string& data_dir) {
  try {
    return find_dataset(data, data_dir);
  } catch (const DatasetNotFound& e) {
    throw UsageError(e.what());
  }
}

DatasetFormat parse_format(const std::string& name) {
  if (name == "auto") return DatasetFormat::auto_detect;
  if (name == "biwi") return DatasetFormat::biwi;
  if (name == "ucy") return DatasetFormat::ucy;
  if (name == "txt") return DatasetFormat::txt;
  throw UsageError("--format must be auto, biwi, ucy or txt, got '" + name + "'");
}

std::vector<NamedParam> parse_params(const std::vector<std::string>& items) {
  std::vector<NamedParam> out;
  for (const std::string& item : items) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0) throw UsageError("--param expects NAME=VALUE, got '" + item + "'");
    const std::string name = item.substr(0, eq);
    const std::string value = item.substr(eq + 1);
    const std::optional<double> v = strict_real(value);
    if (!v || !std::isfinite(*v)) {
      throw UsageError("--param " + name + ": expected a finite number, got '" + value + "'");
    }
    for (const auto& [seen, ignored] : out)
      if (seen == name) throw UsageError("--param " + name + " is given twice");
    out.emplace_back(name, *v);
  }
  return out;
}

sim::Prediction parse_prediction_option(const std::string& text) {
  try {
    return sim::parse_prediction(text);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--prediction: ") + e.what());
  }
}

void add_data_options(CLI::App* sub, DataOptions& o) {
  sub->add_option("--data", o.data, "Data set: a folder, a file, or a name under --data-dir");
  sub->add_option("--data-dir", o.data_dir, "Folder holding the data sets (default: $DYNCHAN_DATA)");
  sub->add_option("--format", o.format, "auto, biwi, ucy or txt")->capture_default_str();
  sub->add_option("--homography", o.homography, "UCY homography file (default: H.txt beside the .vsp)");
  sub->add_option("--fps", o.fps, "Video frame rate of an ETH obsmat.txt (default: from the folder name)")
      ->check(real_number());
  sub->add_option("--param", o.params, "Planner parameter override NAME=VALUE (repeatable)");
}

void reject_data_options(const CLI::App& sub, const std::string& why) {
  for (const char* option : {"--data-dir", "--format", "--homography", "--fps"}) reject_if_given(sub, option, why);
}

namespace {

LoadOptions load_options(const DataOptions& o) {
  LoadOptions load;
  load.format = parse_format(o.format);
  if (!o.homography.empty()) load.homography = o.homography;
  if (!o.fps.empty()) {
    const std::optional<double> fps = strict_real(o.fps);
    if (!fps || !std::isfinite(*fps) || !(*fps > 0.0)) throw UsageError("--fps must be a finite number > 0, got '" + o.fps + "'");
    load.fps = *fps;
  }
  return load;
}

}  // namespace

Dataset load_data(const DataOptions& o) {
  return load_dataset(resolve_dataset(o.data, o.data_dir), load_options(o));
}

std::vector<std::string> data_input_files(const DataOptions& o) {
  const DatasetFiles files = dataset_files(resolve_dataset(o.data, o.data_dir), load_options(o));
  std::vector<std::string> inputs{files.data.string()};
  if (files.homography) inputs.push_back(files.homography->string());
  return inputs;
}

std::vector<sim::TrialSpec> paper_trials(const sim::CrowdSource& crowd, double interval_s, std::uint64_t seed,
                                         std::size_t max_trials) {
  try {
    return sim::paper_schedule(crowd, interval_s, seed, max_trials);
  } catch (const std::invalid_argument& e) {
    throw UsageError(crowd.name() + ": " + e.what());
  }
}

ProgressBar::ProgressBar(std::string label) : label_(std::move(label)), enabled_(::isatty(STDERR_FILENO) != 0) {}

void ProgressBar::update(int done, int total) {
  if (!enabled_ || total <= 0) return;
  const double frac = static_cast<double>(done) / total;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double eta = done > 0 ? elapsed * (total - done) / done : 0.0;
  const int width = 30;
  const int fill = static_cast<int>(frac * width);
  std::fprintf(stderr, "\r%s [%.*s%*s] %d/%d  eta %.0fs ", label_.c_str(), fill,
               "##############################", width - fill, "", done, total, eta);
  if (done == total) std::fputc('\n', stderr);
  std::fflush(stderr);
}

namespace {

struct SimOptions {
  DataOptions source;
  std::string planner = "dc";
  std::string trials = "paper";
  double start_interval_s = 3.0;
  double sensor_range_m = 0.0;  // 0: unlimited
  double control_hz = 10.0;
  bool synthetic = false;
  std::uint64_t seed = 1;
  std::string prediction = "cv";
  int jobs = 1;
  std::string out;
  std::string summary;
  std::string trace;
};

int parse_trial_count(const std::string& text) {
  const std::optional<long long> n = strict_whole(text);
  if (!n || *n < 1 || *n > static_cast<long long>(sim::kMaxScheduleTrials)) {
    throw UsageError("--trials must be 'paper' or a whole number in [1, " + std::to_string(sim::kMaxScheduleTrials) +
                     "], got '" + text + "'");
  }
  return static_cast<int>(*n);
}

// The whole trace: each trial's cycles, then the line of the instant it ended (with everyone
// present then, from its crowd).
std::string trace_text(const std::vector<sim::TrialResult>& results, std::vector<std::string>& traces,
                       const sim::CrowdFactory& crowds) {
  std::string text;
  std::vector<Pedestrian> present;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const sim::TrialResult& r = results[i];
    crowds(r.spec)->observe(r.spec.start_time_s + r.travel_time_s, present);
    text += traces[i];
    text += io::trace_end_line(r, present);
    text += '\n';
    std::string().swap(traces[i]);  // release it as it is copied
  }
  return text;
}

// Every option that contradicts another, or names an output over an input, refused before anything runs.
void check_sim_options(const SimOptions& o, const CLI::App& sub) {
  if (!o.synthetic && o.source.data.empty()) throw UsageError("give --data PATH (or --synthetic)");
  if (o.synthetic && !o.source.data.empty()) throw UsageError("give --data PATH or --synthetic, not both");
  if (o.synthetic) {
    reject_data_options(sub, "applies only with --data");
    reject_if_given(sub, "--start-interval-s", "applies only with --data (the synthetic trials all start after 30 s)");
  }
  if (o.jobs < 1 || o.jobs > 256) throw UsageError("--jobs must be between 1 and 256");
  if (!o.out.empty() && !o.summary.empty() && same_output(o.out, o.summary))
    throw UsageError("--out and --summary name the same file");
  if (!o.out.empty() && o.summary.empty() && same_output(o.out, "-"))
    throw UsageError("--out " + o.out + " needs --summary FILE: the summary goes to standard output otherwise");
  if (!o.trace.empty()) {
    if (o.planner == sim::kOracleName)
      throw UsageError("--trace records a planner's control cycles, and the oracle has none (one search per trial)");
    if (same_output(o.trace, "-")) throw UsageError("--trace needs a file: the summary goes to standard output");
    if (!o.out.empty() && same_output(o.trace, o.out)) throw UsageError("--trace and --out name the same file");
    if (!o.summary.empty() && same_output(o.trace, o.summary)) throw UsageError("--trace and --summary name the same file");
  }
  if (!o.synthetic) {
    const std::vector<std::string> inputs = data_input_files(o.source);
    reject_output_over_inputs(o.out, "--out", inputs);
    reject_output_over_inputs(o.summary, "--summary", inputs);
    reject_output_over_inputs(o.trace, "--trace", inputs);
  }
  if (!o.out.empty()) check_output_path(o.out, "--out");
  if (!o.trace.empty()) check_output_path(o.trace, "--trace");
  if (!o.summary.empty()) check_output_path(o.summary, "--summary");
}

// The trials of a run: the synthetic crowd's or the data set's schedule.
struct SimTrials {
  std::vector<sim::TrialSpec> specs;
  sim::CrowdFactory crowds;
  std::string name;  // the data set's, or "synthetic"
};

SimTrials sim_trials(const SimOptions& o) {
  SimTrials t;
  if (o.synthetic) {
    if (o.trials == "paper") throw UsageError("--synthetic needs --trials N");
    const int n = parse_trial_count(o.trials);
    sim::SyntheticCrowdConfig cc;
    const double warmup_s = 30.0, limit_s = 120.0;
    cc.duration_s = warmup_s + limit_s + 1.0;
    t.specs = sim::synthetic_schedule(cc, n, o.seed, warmup_s, limit_s);
    t.crowds = [cc](const sim::TrialSpec& s) { return std::make_shared<sim::SyntheticCrowdSource>(cc, s.seed); };
    t.name = "synthetic";
  } else {
    const std::size_t wanted = o.trials == "paper" ? std::numeric_limits<std::size_t>::max()  // all of it
                                                   : static_cast<std::size_t>(parse_trial_count(o.trials));
    auto crowd = std::make_shared<sim::DatasetCrowd>(load_data(o.source));
    t.specs = paper_trials(*crowd, o.start_interval_s, o.seed, wanted);
    t.crowds = [crowd](const sim::TrialSpec&) { return crowd; };
    t.name = crowd->name();
  }
  return t;
}

// The run's outcome on standard error: the rates, the travel and planning times, and the collisions by class.
void print_outcome(const std::string& name, const std::string& planner, const std::vector<sim::TrialResult>& results) {
  const sim::Summary s = sim::summarize(results);
  std::fprintf(stderr, "dynchan sim: %s, %s: %d trials, success %.1f%%, collision %.1f%%, timeout %.1f%%, error %.1f%%, "
               "travel %.1f +- %.1f s, plan %.0f us/cycle\n",
               name.c_str(), planner.c_str(), s.trials, 100 * s.success_rate, 100 * s.collision_rate,
               100 * s.timeout_rate, 100 * s.error_rate, s.travel_time_mean_s, s.travel_time_std_s, s.plan_time_mean_us);
  std::string classes;
  for (std::size_t k = 0; k < sim::kCollisionClasses.size(); ++k) {
    classes += (k ? ", " : "") + std::string(sim::to_string(sim::kCollisionClasses[k])) + " " +
               std::to_string(s.collision_classes[k]);
  }
  char rate[32] = "none (every trial is)";
  if (std::isfinite(s.success_rate_not_start_blocked)) {
    std::snprintf(rate, sizeof rate, "%.1f%%", 100 * s.success_rate_not_start_blocked);
  }
  std::fprintf(stderr, "dynchan sim: collisions by class: %s; success over the trials not start_blocked: %s\n",
               classes.c_str(), rate);
}

int run_sim(const SimOptions& o, const CLI::App& sub) {
  check_sim_options(o, sub);
  const std::vector<NamedParam> params = parse_params(o.source.params);
  sim::SimConfig config;
  config.control_hz = o.control_hz;
  if (o.sensor_range_m > 0.0) config.sensor_range_m = o.sensor_range_m;
  config.prediction = parse_prediction_option(o.prediction);
  sim::validate(config);
  const std::vector<NamedParam> planner_params = sim::named_planner_params(o.planner, params);  // validates them
  const SimTrials trials = sim_trials(o);
  const std::vector<sim::TrialSpec>& specs = trials.specs;
  const sim::CrowdFactory& crowds = trials.crowds;
  const std::string& name = trials.name;

  try {
    for (const sim::TrialSpec& spec : specs) sim::trial_cycles(spec, config);  // before any trial runs
  } catch (const std::invalid_argument& e) {
    throw UsageError(name + ": " + e.what());
  }
  ProgressBar bar("sim " + name + " " + o.planner);
  // --trace: each trial's lines gathered by its own observer (one worker thread per trial).
  std::vector<std::string> traces(o.trace.empty() ? 0 : specs.size());
  sim::TrialObserverFactory observers;
  if (!o.trace.empty()) {
    observers = [&traces, &specs](std::size_t i) -> sim::StepObserver {
      return [&trace = traces[i], &spec = specs[i]](const sim::StepRecord& step) {
        trace += io::trace_cycle_line(spec, step);
        trace += '\n';
      };
    };
  }
  const auto results = sim::run_named_trials(o.planner, params, specs, crowds, config, o.jobs,
                                             [&bar](int done, int total) { bar.update(done, total); }, observers);

  const nlohmann::json summary = io::summary_json(name, o.planner, planner_params, config, results, o.seed);
  Outputs outputs;
  if (!o.out.empty()) outputs.add(o.out, io::trials_csv(results));
  if (!o.trace.empty()) outputs.add(o.trace, trace_text(results, traces, crowds));
  outputs.add(o.summary.empty() ? std::string("-") : o.summary, summary.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  outputs.commit();
  print_outcome(name, o.planner, results);
  return kExitOk;
}

}  // namespace

Command add_sim_command(CLI::App& app) {
  auto o = std::make_shared<SimOptions>();
  CLI::App* sub = app.add_subcommand("sim", "Run the paper's navigation trials through a replayed or synthetic crowd");
  add_data_options(sub, o->source);
  sub->add_option("--planner", o->planner, "Planner name, or oracle (the reference upper bound)")->capture_default_str();
  sub->add_option("--trials", o->trials, "'paper' (the whole schedule) or N (the first N trials)")->capture_default_str();
  sub->add_option("--start-interval-s", o->start_interval_s, "Seconds between trial start times")
      ->capture_default_str()
      ->check(real_number());
  sub->add_option("--sensor-range-m", o->sensor_range_m, "Sensor range in metres (0: unlimited)")
      ->capture_default_str()
      ->check(nonnegative_real());
  sub->add_option("--control-hz", o->control_hz, "Control and replanning rate")->capture_default_str()->check(real_number());
  sub->add_flag("--synthetic", o->synthetic, "Use the synthetic crowd of the observability experiment");
  sub->add_option("--seed", o->seed, "Seed")->capture_default_str()->check(seed_number());
  sub->add_option("--prediction", o->prediction,
                  "What the planner is told of the pedestrians' future: cv (constant velocity) or truth (the replay's "
                  "own, for analysis only)")
      ->capture_default_str();
  sub->add_option("--jobs", o->jobs, "Trials run in parallel (results identical to --jobs 1)")
      ->capture_default_str()
      ->check(whole_number(1, 256));
  sub->add_option("--out", o->out, "Write the per-trial CSV here");
  sub->add_option("--summary", o->summary, "Write the summary JSON here (default: standard output)");
  sub->add_option("--trace", o->trace,
                  "Write every control cycle of every trial here (JSON Lines: robot, command, status, path, pedestrians)");
  return {sub, [o, sub] { return run_sim(*o, *sub); }};
}

}  // namespace dynchan::cli

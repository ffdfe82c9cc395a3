// SPDX-License-Identifier: MIT
// `dynchan bench`: the paper's experiments (src/bench/), resumable and shardable, with aggregate
// JSON, figures (scripts/plot_results.py) and the Markdown report. This file only wires flags.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include <unistd.h>

#include "commands.hpp"
#include "dynchan/bench/cell_files.hpp"
#include "dynchan/bench/experiment.hpp"
#include "dynchan/bench/experiments.hpp"
#include "dynchan/bench/merge.hpp"
#include "dynchan/bench/report.hpp"

#ifndef DYNCHAN_SOURCE_DIR
#define DYNCHAN_SOURCE_DIR "."
#endif

namespace dynchan::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// Longest the plotting script may run (s): the paper's figures take about 20 s on two cores.
constexpr double kPlotTimeLimitS = 600.0;

struct BenchOptions {
  std::string which;  // paper, comparison, observability, scaling
  std::string data_dir = default_data_dir();
  std::string out;
  std::string report;
  int jobs = 1;
  std::vector<std::string> planners;
  std::vector<std::string> params;  // NAME=VALUE
  bool quick = false;
  std::string shard;
  std::string trials = "paper";
  int start_stride = 0;
  int obs_trials = 0;
  std::uint64_t seed = 1;
  std::string prediction = "cv";
  bool no_report = false;
  std::string python = "/usr/bin/python3";
  std::string plot_script;
  double plot_time_limit_s = kPlotTimeLimitS;
  std::vector<std::string> parts;  // merge
};

std::vector<std::string> split_list(const std::vector<std::string>& items) {
  std::vector<std::string> out;
  for (const std::string& item : items) {
    std::stringstream s(item);
    for (std::string name; std::getline(s, name, ',');)
      if (!name.empty()) out.push_back(name);
  }
  return out;
}

/// --planners as a list: UsageError when it was given but names no planner (e.g. ",").
std::vector<std::string> planner_list(const BenchOptions& o) {
  const std::vector<std::string> planners = split_list(o.planners);
  if (!o.planners.empty() && planners.empty()) throw UsageError("--planners names no planner");
  return planners;
}

std::string default_out(const BenchOptions& o) { return o.out.empty() ? (o.quick ? "out/bench-quick" : "out/bench") : o.out; }

std::string plot_script(const BenchOptions& o) {
  if (!o.plot_script.empty()) return o.plot_script;
  if (const char* env = std::getenv("DYNCHAN_PLOT_SCRIPT")) return env;
  return (fs::path(DYNCHAN_SOURCE_DIR) / "scripts" / "plot_results.py").string();
}

bool is_executable_file(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec) && ::access(path.c_str(), X_OK) == 0;
}

/// Checks the report's options before anything runs, so that a mistake does not surface only
/// after an hour of trials: a Markdown file in a folder that exists, and a Python and a plotting
/// script that exist when they were given.
void check_report_options(const BenchOptions& o, const CLI::App& sub) {
  if (o.no_report) {
    for (const char* option : {"--report", "--python", "--plot-script", "--plot-time-limit-s"})
      reject_if_given(sub, option, "contradicts --no-report (which writes no report and no figures)");
    return;
  }
  const fs::path report_path = o.report.empty() ? fs::path(default_out(o)) / "results.md" : fs::path(o.report);
  std::error_code ec;
  const fs::path figures = report_path.parent_path() / report_path.stem();
  if (fs::exists(figures, ec) && !fs::is_directory(figures, ec))
    throw UsageError("the report's figures go in '" + figures.string() + "', which is a file");
  if (!o.report.empty()) {
    const fs::path report(o.report);
    if (report.extension() != ".md") throw UsageError("--report must name a Markdown file (.md), got '" + o.report + "'");
    if (fs::is_directory(report, ec)) throw UsageError("cannot write '" + o.report + "' (--report): it is a directory");
    // Its folder is made when missing (as the figures' folder beside it will be), now rather than
    // after the run.
    if (report.has_parent_path()) {
      fs::create_directories(report.parent_path(), ec);
      if (ec) throw UsageError("cannot write '" + o.report + "' (--report): cannot make its folder: " + ec.message());
    }
    check_output_path(o.report, "--report");
  }
  if (sub.count("--python") > 0 && !is_executable_file(o.python))
    throw UsageError("--python: no executable file '" + o.python + "'");
  if (sub.count("--plot-script") > 0 && !fs::is_regular_file(o.plot_script, ec))
    throw UsageError("--plot-script: no file '" + o.plot_script + "'");
}

/// Reads back what a run wrote; a file this version did not write (or that was edited) is bad input.
template <class F>
auto reading_back(const fs::path& out, F&& f) {
  try {
    return f();
  } catch (const json::exception& e) {
    throw UsageError("the bench output in '" + out.string() + "' is not what this version writes: " + error_message(e));
  }
}

// Aggregates, figures and the report for the output folder.
void write_report(const BenchOptions& o, const json& manifest, const fs::path& out) {
  const std::vector<json> aggregates = reading_back(out, [&] { return bench::write_aggregates(manifest, out); });
  std::size_t missing = 0;
  for (const json& a : aggregates)
    if (a.contains("missing") && a["missing"].is_array()) missing += a["missing"].size();
  if (missing > 0) {
    std::fprintf(stderr, "dynchan bench: %zu cell(s) in '%s' have no complete result (\"complete\": false in the aggregates)\n",
                 missing, out.string().c_str());
  }
  if (o.no_report) return;
  const fs::path report = o.report.empty() ? out / "results.md" : fs::path(o.report);
  const fs::path figures = report.parent_path() / report.stem();
  bench::ReportInput input;
  input.manifest = manifest;
  input.aggregates = aggregates;
  input.figures_dir = report.stem().string();
  for (const json& a : aggregates) {
    try {
      reading_back(out, [&] { bench::experiment(a.value("experiment", "")).add_report_input(a, out, input); });
    } catch (const UsageError&) {
      throw;
    } catch (const std::runtime_error& e) {
      throw UsageError(std::string("the bench output's trial CSVs do not join the oracle's: ") + e.what());
    }
  }
  // The figures of every experiment the run holds.
  std::vector<std::string> names;
  for (const std::string& e : reading_back(out, [&] { return bench::manifest_experiments(manifest); }))
    for (std::string& f : bench::experiment(e).figures()) names.push_back(std::move(f));
  std::error_code ec;
  fs::create_directories(figures, ec);
  if (ec) throw UsageError("cannot make the figures folder '" + figures.string() + "': " + ec.message());
  // The old figures are removed only when no new ones replace them (a figure left from an earlier
  // run must not pass for this one's); an interrupted plot leaves them, and the run stops there.
  const auto remove_figures = [&] {
    for (const std::string& n : names)
      for (const char* ext : {".png", ".svg"}) fs::remove(figures / (n + ext), ec);
  };
  const std::string script = plot_script(o);
  if (!fs::exists(script, ec)) {
    remove_figures();
    std::fprintf(stderr, "dynchan bench: no plotting script at %s: the report has no figures\n", script.c_str());
  } else if (!is_executable_file(o.python)) {
    remove_figures();
    std::fprintf(stderr, "dynchan bench: no Python at %s (--python): the report has no figures\n", o.python.c_str());
  } else if (const ChildStatus status = run_child({o.python, script, out.string(), "--figures", figures.string()},
                                                    o.plot_time_limit_s);
             !status.ok()) {
    // The script runs in a process group of its own that dies with this process (killed or
    // interrupted), so that nothing writes into the output folder after the run has ended.
    remove_figures();
    throw RunError("the plotting script '" + script + "' failed (" + status.describe() + "): no report written, figures removed");
  }
  for (const std::string& n : names)
    if (fs::exists(figures / (n + ".png"), ec) && fs::exists(figures / (n + ".svg"), ec)) input.figures.push_back(n);
  write_output(report.string(), reading_back(out, [&] { return bench::report_markdown(input); }));
  std::fprintf(stderr, "dynchan bench: wrote %s (figures in %s)\n", report.string().c_str(), figures.string().c_str());
}

bench::BenchConfig make_config(const BenchOptions& o) {
  bench::BenchConfig c;
  bench::select_experiments(c, o.which);
  c.comparison_config.data_dir = o.data_dir;
  c.comparison_config.seed = c.observability_config.seed = c.scaling_config.seed = o.seed;
  if (o.quick) c = bench::quick_config(c);
  if (o.trials != "paper") {
    const std::optional<long long> n = strict_whole(o.trials);
    if (!n || *n < 1 || *n > static_cast<long long>(sim::kMaxScheduleTrials))
      throw UsageError("--trials must be 'paper' or a whole number in [1, " + std::to_string(sim::kMaxScheduleTrials) +
                       "], got '" + o.trials + "'");
    c.comparison_config.max_trials = static_cast<int>(*n);
  }
  if (o.start_stride != 0) c.comparison_config.start_stride = o.start_stride;  // 0: not given (the validator refuses 0)
  if (o.obs_trials != 0) c.observability_config.trials = o.obs_trials;
  c.sim.prediction = parse_prediction_option(o.prediction);
  const std::vector<std::string> planners = planner_list(o);
  if (!planners.empty()) bench::set_planners(c, o.which, planners);
  c.params = parse_params(o.params);
  bench::validate(c);
  if (c.comparison) {
    const std::string& dir = c.comparison_config.data_dir;
    if (dir.empty()) throw UsageError("give --data-dir (or set DYNCHAN_DATA) for the real-crowd comparison");
    // Every data set is loaded before anything is written, so that a missing or broken one leaves
    // no half-made output folder behind.
    for (const std::string& name : c.comparison_config.datasets) {
      std::error_code ec;
      if (!fs::exists(fs::path(dir) / name, ec))
        throw UsageError("no data set '" + name + "' under '" + dir + "'" + (ec ? ": " + ec.message() : std::string()));
    }
    bench::load_comparison_datasets(c.comparison_config);
  }
  return c;
}

std::string command_line(const BenchOptions& o) {
  std::string c = "dynchan bench " + o.which;
  if (o.quick) c += " --quick";
  if (o.trials != "paper") c += " --trials " + o.trials;
  if (o.start_stride) c += " --start-stride " + std::to_string(o.start_stride);
  if (o.obs_trials) c += " --observability-trials " + std::to_string(o.obs_trials);
  const std::vector<std::string> planners = planner_list(o);
  for (std::size_t i = 0; i < planners.size(); ++i) c += (i == 0 ? " --planners " : ",") + planners[i];
  for (const std::string& p : o.params) c += " --param " + p;
  if (o.seed != 1) c += " --seed " + std::to_string(o.seed);
  if (o.prediction != "cv") c += " --prediction " + o.prediction;
  c += " --jobs " + std::to_string(o.jobs);
  if (!o.shard.empty()) c += " --shard " + o.shard;
  if (!o.report.empty()) c += " --report " + o.report;
  return c;
}

int run_bench(const BenchOptions& o, const CLI::App& sub) {
  if (o.jobs < 1 || o.jobs > 256) throw UsageError("--jobs must be between 1 and 256");
  long long shard_k = 1, shard_n = 1;
  if (!o.shard.empty()) {
    const std::size_t slash = o.shard.find('/');
    const std::optional<long long> k = slash == std::string::npos ? std::nullopt : strict_whole(o.shard.substr(0, slash));
    const std::optional<long long> n = slash == std::string::npos ? std::nullopt : strict_whole(o.shard.substr(slash + 1));
    if (!k || !n || *n < 1 || *k < 1 || *k > *n || *n > 1000000)
      throw UsageError("--shard must be K/N with 1 <= K <= N <= 1000000, got '" + o.shard + "'");
    shard_k = *k;
    shard_n = *n;
  }
  const bench::BenchConfig config = make_config(o);  // before anything is made on disk
  check_report_options(o, sub);
  const fs::path out = default_out(o);
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec)) throw UsageError("--out '" + out.string() + "' is not a folder");
  json manifest = bench::manifest_json(config, command_line(o));
  if (!o.shard.empty()) manifest["shard"] = o.shard;
  try {
    bench::write_text(out / "manifest.json", manifest.dump(2, ' ', false, json::error_handler_t::replace) + "\n");
  } catch (const std::exception& e) {
    throw UsageError(error_message(e));
  }

  const auto cells = bench::shard_cells(bench::all_cells(config), static_cast<int>(shard_k), static_cast<int>(shard_n));
  int ran = 0, skipped = 0;
  double wall = 0.0;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const bench::Cell& cell = cells[i];
    const std::string label = "[" + std::to_string(i + 1) + "/" + std::to_string(cells.size()) + "] " + cell.id();
    if (bench::cell_complete(config, cell, out)) {
      ++skipped;
      std::fprintf(stderr, "dynchan bench: %s: complete, skipped\n", label.c_str());
      continue;
    }
    ProgressBar bar(label);
    const double s = bench::run_cell(config, cell, out, o.jobs, [&bar](int done, int total) { bar.update(done, total); });
    wall += s;
    ++ran;
    std::fprintf(stderr, "dynchan bench: %s: %.1f s\n", label.c_str(), s);
  }
  std::fprintf(stderr, "dynchan bench: %d cell(s) run in %.1f s, %d already complete; output in %s\n", ran, wall, skipped,
               out.string().c_str());
  write_report(o, manifest, out);
  return kExitOk;
}

int run_merge(const BenchOptions& o, const CLI::App& sub) {
  if (o.parts.empty()) throw UsageError("bench merge needs the output folders of the parts");
  if (o.out.empty()) throw UsageError("bench merge needs --out DIR");
  std::vector<fs::path> parts(o.parts.begin(), o.parts.end());
  json manifest;
  try {
    for (const fs::path& part : parts) bench::read_manifest(part);  // every part readable before anything is made
    check_report_options(o, sub);
    manifest = reading_back(o.out, [&] { return bench::merge(parts, o.out); });
  } catch (const std::runtime_error& e) {
    throw UsageError(error_message(e));
  }
  write_report(o, manifest, o.out);
  return kExitOk;
}

int run_report(const BenchOptions& o, const CLI::App& sub) {
  const fs::path out = default_out(o);
  json manifest;
  try {
    manifest = bench::read_manifest(out);
  } catch (const std::runtime_error& e) {
    throw UsageError(error_message(e));
  }
  check_report_options(o, sub);
  write_report(o, manifest, out);
  return kExitOk;
}

void add_report_options(CLI::App* sub, BenchOptions& o) {
  sub->add_option("--report", o.report, "Markdown report to write (default: OUT/results.md; figures beside it in a folder of its name)");
  sub->add_flag("--no-report", o.no_report, "Write the aggregate JSON only (no figures, no report)");
  sub->add_option("--python", o.python, "Python with matplotlib for the figures")->capture_default_str();
  sub->add_option("--plot-script", o.plot_script, "Plotting script (default: the source tree's scripts/plot_results.py, or $DYNCHAN_PLOT_SCRIPT)");
  sub->add_option("--plot-time-limit-s", o.plot_time_limit_s, "Seconds the plotting script may run before it is killed")
      ->capture_default_str()
      ->check(positive_real());
}

}  // namespace

Command add_bench_command(CLI::App& app) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* bench = app.add_subcommand("bench", "Reproduce the paper's experiments: results, figures and docs/results.md");
  bench->require_subcommand(1);
  std::vector<CLI::App*> runs;
  // `paper` runs every experiment; each experiment is also a subcommand of its own.
  std::vector<std::pair<std::string, std::string>> kinds{
      {"paper", "All three experiments: comparison on real crowds, observability, scaling"}};
  for (const bench::Experiment* e : bench::experiments()) kinds.emplace_back(e->name(), e->description());
  for (const auto& [kind, help] : kinds) {
    CLI::App* sub = bench->add_subcommand(kind, help);
    // Each experiment has only the options that apply to it (--help lists exactly those).
    bench::BenchConfig runs_of_kind;
    bench::select_experiments(runs_of_kind, kind);
    const bool comparison = runs_of_kind.comparison;
    const bool observability = runs_of_kind.observability;
    if (comparison) sub->add_option("--data-dir", o->data_dir, "Folder holding the ETH/UCY sets (default: $DYNCHAN_DATA)");
    sub->add_option("--out", o->out, "Output folder (default: out/bench, with --quick out/bench-quick)");
    sub->add_option("--jobs", o->jobs, "Trials run in parallel (results identical to --jobs 1)")
        ->capture_default_str()
        ->check(whole_number(1, 256));
    // The defaults named in the help are the experiments' own.
    const auto joined = [](const std::vector<std::string>& names) {
      std::string out;
      for (const std::string& n : names) out += (out.empty() ? "" : ",") + n;
      return out;
    };
    sub->add_option("--planners", o->planners,
                    "Comma-separated planners (default: comparison " + joined(bench::ComparisonConfig{}.planners) +
                        "; observability " + joined(bench::ObservabilityConfig{}.planners) +
                        "; scaling every planner but the oracle)");
    sub->add_option("--param", o->params, "Planner parameter override NAME=VALUE for every planner (repeatable)");
    sub->add_flag("--quick", o->quick, "The documented quick subset (under two minutes)");
    sub->add_option("--shard", o->shard, "Run part K of N disjoint parts of the cells, e.g. 1/2");
    if (comparison) {
      sub->add_option("--trials", o->trials, "'paper' (the whole schedule) or N (at most N trials per data set)")
          ->capture_default_str();
      sub->add_option("--start-stride", o->start_stride, "Keep every K-th start time of the paper's schedule (default 1: all)")
          ->check(whole_number(1, 1000000));
    }
    if (observability) {
      sub->add_option("--observability-trials", o->obs_trials, "Trials per sensor range (default 100)")
          ->check(whole_number(1, static_cast<long long>(sim::kMaxScheduleTrials)));
    }
    sub->add_option("--seed", o->seed, "Seed of every experiment")->capture_default_str()->check(seed_number());
    if (comparison || observability) {
      sub->add_option("--prediction", o->prediction,
                      "What the planners are told of the pedestrians' future: cv (constant velocity) or truth (the "
                      "replay's own, for analysis only)")
          ->capture_default_str();
    }
    add_report_options(sub, *o);
    runs.push_back(sub);
  }
  CLI::App* merge = bench->add_subcommand("merge", "Combine the output folders of shards into one, as if run at once");
  merge->add_option("PARTS", o->parts, "Output folders of the parts")->required();
  merge->add_option("--out", o->out, "Merged output folder")->required();
  add_report_options(merge, *o);
  CLI::App* report = bench->add_subcommand("report", "Rewrite the aggregates, figures and report of an output folder");
  report->add_option("--out", o->out, "Output folder (default: out/bench)");
  add_report_options(report, *o);
  return {bench, [o, runs, merge, report] {
            for (CLI::App* r : runs)
              if (r->parsed()) {
                o->which = r->get_name();
                return run_bench(*o, *r);
              }
            if (merge->parsed()) return run_merge(*o, *merge);
            if (report->parsed()) return run_report(*o, *report);
            throw UsageError("bench needs one of paper, comparison, observability, scaling, merge, report");
          }};
}

}  // namespace dynchan::cli

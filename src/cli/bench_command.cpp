// SPDX-License-Identifier: MIT
// `dynchan bench`: the paper's experiments (src/bench/), resumable and shardable, with aggregate
// JSON, figures (scripts/plot_results.py) and the Markdown report. This file only wires flags.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>

#include "commands.hpp"
#include "dynchan/bench/experiments.hpp"
#include "dynchan/bench/report.hpp"

#ifndef DYNCHAN_SOURCE_DIR
#define DYNCHAN_SOURCE_DIR "."
#endif

namespace dynchan::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct BenchOptions {
  std::string which;  // paper, comparison, observability, scaling
  std::string data_dir = default_data_dir();
  std::string out;
  std::string report;
  int jobs = 1;
  std::vector<std::string> planners;
  bool quick = false;
  std::string shard;
  std::string trials = "paper";
  int start_stride = 0;
  int obs_trials = 0;
  std::uint64_t seed = 1;
  bool no_report = false;
  std::string python = "/usr/bin/python3";
  std::string plot_script;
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

std::string default_out(const BenchOptions& o) { return o.out.empty() ? (o.quick ? "out/bench-quick" : "out/bench") : o.out; }

std::string plot_script(const BenchOptions& o) {
  if (!o.plot_script.empty()) return o.plot_script;
  if (const char* env = std::getenv("DYNCHAN_PLOT_SCRIPT")) return env;
  return (fs::path(DYNCHAN_SOURCE_DIR) / "scripts" / "plot_results.py").string();
}

std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Aggregates, figures and the report for the output folder.
void write_report(const BenchOptions& o, const json& manifest, const fs::path& out) {
  const std::vector<json> aggregates = bench::write_aggregates(manifest, out);
  if (o.no_report) return;
  const fs::path report = o.report.empty() ? out / "results.md" : fs::path(o.report);
  const fs::path figures = report.parent_path() / report.stem();
  bench::ReportInput input;
  input.manifest = manifest;
  input.aggregates = aggregates;
  input.figures_dir = report.stem().string();
  const std::vector<std::string> names = bench::manifest_experiments(manifest);
  fs::create_directories(figures);
  for (const std::string& n : names)
    for (const char* ext : {".png", ".svg"}) fs::remove(figures / (n + ext));
  const std::string script = plot_script(o);
  const std::string cmd = quote(o.python) + " " + quote(script) + " " + quote(out.string()) + " --figures " + quote(figures.string());
  if (!fs::exists(script)) {
    std::fprintf(stderr, "dynchan bench: no plotting script at %s: the report has no figures\n", script.c_str());
  } else if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "dynchan bench: the plotting script failed (%s): the report lists the figures as missing\n", cmd.c_str());
  }
  for (const std::string& n : names)
    if (fs::exists(figures / (n + ".png")) && fs::exists(figures / (n + ".svg"))) input.figures.push_back(n);
  write_output(report.string(), bench::report_markdown(input));
  std::fprintf(stderr, "dynchan bench: wrote %s (figures in %s)\n", report.string().c_str(), figures.string().c_str());
}

bench::BenchConfig make_config(const BenchOptions& o) {
  bench::BenchConfig c;
  c.comparison = o.which == "paper" || o.which == "comparison";
  c.observability = o.which == "paper" || o.which == "observability";
  c.scaling = o.which == "paper" || o.which == "scaling";
  c.comparison_config.data_dir = o.data_dir;
  c.comparison_config.seed = c.observability_config.seed = c.scaling_config.seed = o.seed;
  if (o.quick) c = bench::quick_config(c);
  if (o.trials != "paper") {
    char* end = nullptr;
    const long n = std::strtol(o.trials.c_str(), &end, 10);
    if (o.trials.empty() || *end != '\0' || n < 1 || n > 10000000)
      throw UsageError("--trials must be 'paper' or a whole number >= 1, got '" + o.trials + "'");
    c.comparison_config.max_trials = static_cast<int>(n);
  }
  if (o.start_stride != 0) {
    if (o.start_stride < 1) throw UsageError("--start-stride must be >= 1");
    c.comparison_config.start_stride = o.start_stride;
  }
  if (o.obs_trials != 0) {
    if (o.obs_trials < 1) throw UsageError("--observability-trials must be >= 1");
    c.observability_config.trials = o.obs_trials;
  }
  const std::vector<std::string> planners = split_list(o.planners);
  if (!planners.empty()) {
    if (o.which == "paper" || o.which == "comparison") c.comparison_config.planners = planners;
    if (o.which == "observability") c.observability_config.planners = planners;
    if (o.which == "scaling") c.scaling_config.planners = planners;
  }
  bench::validate(c);
  if (c.comparison && c.comparison_config.data_dir.empty())
    throw UsageError("give --data-dir (or set DYNCHAN_DATA) for the real-crowd comparison");
  return c;
}

std::string command_line(const BenchOptions& o) {
  std::string c = "dynchan bench " + o.which;
  if (o.quick) c += " --quick";
  if (o.trials != "paper") c += " --trials " + o.trials;
  if (o.start_stride) c += " --start-stride " + std::to_string(o.start_stride);
  if (o.obs_trials) c += " --observability-trials " + std::to_string(o.obs_trials);
  if (!o.planners.empty()) c += " --planners " + split_list(o.planners).front();
  for (std::size_t i = 1; i < split_list(o.planners).size(); ++i) c += "," + split_list(o.planners)[i];
  if (o.seed != 1) c += " --seed " + std::to_string(o.seed);
  c += " --jobs " + std::to_string(o.jobs);
  if (!o.shard.empty()) c += " --shard " + o.shard;
  if (!o.report.empty()) c += " --report " + o.report;
  return c;
}

int run_bench(const BenchOptions& o) {
  if (o.jobs < 1 || o.jobs > 256) throw UsageError("--jobs must be between 1 and 256");
  int shard_k = 1, shard_n = 1;
  if (!o.shard.empty()) {
    char slash = 0;
    std::istringstream s(o.shard);
    if (!(s >> shard_k >> slash >> shard_n) || slash != '/' || !s.eof() || shard_n < 1 || shard_k < 1 || shard_k > shard_n)
      throw UsageError("--shard must be K/N with 1 <= K <= N, got '" + o.shard + "'");
  }
  const bench::BenchConfig config = make_config(o);
  const fs::path out = default_out(o);
  json manifest = bench::manifest_json(config, command_line(o));
  if (!o.shard.empty()) manifest["shard"] = o.shard;
  try {
    bench::write_text(out / "manifest.json", manifest.dump(2) + "\n");
  } catch (const std::exception& e) {
    throw UsageError(e.what());
  }

  const auto cells = bench::shard_cells(bench::all_cells(config), shard_k, shard_n);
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

int run_merge(const BenchOptions& o) {
  if (o.parts.empty()) throw UsageError("bench merge needs the output folders of the parts");
  if (o.out.empty()) throw UsageError("bench merge needs --out DIR");
  std::vector<fs::path> parts(o.parts.begin(), o.parts.end());
  json manifest;
  try {
    manifest = bench::merge(parts, o.out);
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());
  }
  write_report(o, manifest, o.out);
  return kExitOk;
}

int run_report(const BenchOptions& o) {
  const fs::path out = default_out(o);
  json manifest;
  try {
    manifest = bench::read_manifest(out);
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());
  }
  write_report(o, manifest, out);
  return kExitOk;
}

void add_report_options(CLI::App* sub, BenchOptions& o) {
  sub->add_option("--report", o.report, "Markdown report to write (default: OUT/results.md; figures beside it in a folder of its name)");
  sub->add_flag("--no-report", o.no_report, "Write the aggregate JSON only (no figures, no report)");
  sub->add_option("--python", o.python, "Python with matplotlib for the figures")->capture_default_str();
  sub->add_option("--plot-script", o.plot_script, "Plotting script (default: the source tree's scripts/plot_results.py, or $DYNCHAN_PLOT_SCRIPT)");
}

}  // namespace

Command add_bench_command(CLI::App& app) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* bench = app.add_subcommand("bench", "Reproduce the paper's experiments: results, figures and docs/results.md");
  bench->require_subcommand(1);
  std::vector<CLI::App*> runs;
  const std::pair<const char*, const char*> kinds[] = {
      {"paper", "All three experiments: comparison on real crowds, observability, scaling"},
      {"comparison", "Experiment 1: the planners on the five ETH/UCY sets"},
      {"observability", "Experiment 2: dc on the synthetic crowd against the sensor range"},
      {"scaling", "Experiment 3: planning time against crowd size, every planner"}};
  for (const auto& [name, help] : kinds) {
    CLI::App* sub = bench->add_subcommand(name, help);
    sub->add_option("--data-dir", o->data_dir, "Folder holding the ETH/UCY sets (default: $DYNCHAN_DATA)");
    sub->add_option("--out", o->out, "Output folder (default: out/bench, with --quick out/bench-quick)");
    sub->add_option("--jobs", o->jobs, "Trials run in parallel (results identical to --jobs 1)")->capture_default_str();
    sub->add_option("--planners", o->planners,
                    "Comma-separated planners (paper/comparison default dc,gvo,wait-and-go; observability dc; scaling all)");
    sub->add_flag("--quick", o->quick, "The documented quick subset (under two minutes)");
    sub->add_option("--shard", o->shard, "Run part K of N disjoint parts of the cells, e.g. 1/2");
    sub->add_option("--trials", o->trials, "'paper' (the whole schedule) or N (at most N trials per data set)")->capture_default_str();
    sub->add_option("--start-stride", o->start_stride, "Keep every K-th start time of the paper's schedule (default 1: all)");
    sub->add_option("--observability-trials", o->obs_trials, "Trials per sensor range (default 100)");
    sub->add_option("--seed", o->seed, "Seed of every experiment")->capture_default_str();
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
                return run_bench(*o);
              }
            if (merge->parsed()) return run_merge(*o);
            if (report->parsed()) return run_report(*o);
            throw UsageError("bench needs one of paper, comparison, observability, scaling, merge, report");
          }};
}

}  // namespace dynchan::cli

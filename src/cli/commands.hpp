// SPDX-License-Identifier: MIT
// The dynchan command-line tool: each subcommand lives in its own file and registers itself on
// the top-level CLI11 App through an add_*_command function declared here.
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <utility>
#include <vector>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "dynchan/datasets.hpp"

namespace dynchan::cli {

/// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;       ///< Success (a plan with status no_path is a success too).
inline constexpr int kExitFailure = 1;  ///< Internal error: a bug, or out of memory.
inline constexpr int kExitUsage = 2;    ///< Bad input: arguments, files, or their contents.

/// A problem with the user's arguments or files (exit code 2). Input errors from dynchan::io and
/// std::invalid_argument from the planner are treated the same way.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A registered subcommand: its CLI11 App, and what to run when the command line chose it.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;  ///< Returns the exit code; throws on errors (see main.cpp).
};

/// Reads a whole file, or standard input when path is "-". Throws UsageError when unreadable.
std::string read_input(const std::string& path);

/// Writes text to standard output, or to `path` atomically (a temporary file in the same
/// directory, then renamed) so that the file is either complete or absent. Throws UsageError.
void write_output(const std::string& path, const std::string& text);

/// `dynchan plan SCENE.json`: plans once and prints the result as JSON.
Command add_plan_command(CLI::App& app);

/// `dynchan sim`: the paper's trials on a data set or the synthetic crowd.
Command add_sim_command(CLI::App& app);

/// `dynchan render`: an SVG of one planning cycle (a scene file, or a moment of a trial).
Command add_render_command(CLI::App& app);

/// `dynchan bench`: the paper's experiments, figures and report (bench_command.cpp).
Command add_bench_command(CLI::App& app);

/// `dynchan replay`: one trial as a self-contained HTML episode viewer (replay_command.cpp).
Command add_replay_command(CLI::App& app);

/// $DYNCHAN_DATA, or empty.
std::string default_data_dir();

/// Where a command's crowd data comes from, and the planner parameter overrides.
struct DataOptions {
  std::string data;                          ///< A folder, a file, or a name under data_dir.
  std::string data_dir = default_data_dir(); ///< Folder holding the data sets.
  std::string format = "auto";               ///< auto, biwi, ucy or txt.
  std::string homography;                    ///< UCY homography file (default: H.txt beside the .vsp).
  std::vector<std::string> params;           ///< NAME=VALUE planner overrides.
};

/// Declares --data, --data-dir, --format, --homography and --param on a subcommand.
void add_data_options(CLI::App* sub, DataOptions& options);

/// Loads the data set the options name; throws UsageError or DatasetError.
Dataset load_data(const DataOptions& options);

/// `data` itself when it exists, else data_dir/data; throws UsageError naming both.
std::filesystem::path resolve_dataset(const std::string& data, const std::string& data_dir);

/// "auto", "biwi", "ucy" or "txt" as a dataset format; throws UsageError otherwise.
DatasetFormat parse_format(const std::string& name);

/// Planner parameter overrides given as NAME=VALUE.
std::vector<std::pair<std::string, double>> parse_params(const std::vector<std::string>& items);

/// A progress bar with an ETA on standard error, drawn only when it is a terminal.
class ProgressBar {
 public:
  explicit ProgressBar(std::string label);
  void update(int done, int total);

 private:
  std::string label_;
  bool enabled_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace dynchan::cli

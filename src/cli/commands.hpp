// SPDX-License-Identifier: MIT
// The dynchan command-line tool: each subcommand lives in its own file and registers itself on
// the top-level CLI11 App through an add_*_command function declared here.
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "dynchan/datasets/datasets.hpp"
#include "dynchan/io/atomic_file.hpp"
#include "dynchan/trials/trial.hpp"

namespace dynchan::cli {

/// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;       ///< Success (a plan with status no_path is a success too).
inline constexpr int kExitFailure = 1;  ///< A run that failed (RunError), or an internal error: a bug, out of memory.
inline constexpr int kExitUsage = 2;    ///< Bad input: arguments, files, or their contents.

/// A problem with the user's arguments or files (exit code 2). Input errors from dynchan::io and
/// std::invalid_argument from the planner are treated the same way.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A command that ran and failed for a reason other than its input (exit code 1): a plotting
/// script that failed, say.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// How a child process of run_child() ended.
struct ChildStatus {
  static constexpr int kExecFailed = 127;  ///< The exit status of a child that could not be started.
  bool timed_out = false;                  ///< Killed at its time limit.
  int exit_code = 0;                       ///< Its exit status, when it exited.
  int signal = 0;                          ///< The signal that ended it, or 0.
  double time_limit_s = 0.0;               ///< The time limit it had (s).
  [[nodiscard]] bool ok() const { return !timed_out && signal == 0 && exit_code == 0; }
  /// "exit status 3", "killed by signal 9 (Killed)", "no end within its time limit of 600 s: killed".
  [[nodiscard]] std::string describe() const;
};

/// Runs argv (argv[0] a path to an executable) as a child in a process group of its own, and waits
/// for it at most time_limit_s seconds (then kills the group). The child dies with this process
/// whatever kills it; what it leaves running in its group is killed when it ends. Throws
/// std::runtime_error when it cannot be started.
ChildStatus run_child(const std::vector<std::string>& argv, double time_limit_s);

/// Kills the process group of the running child, if any. Async-signal-safe: for the handlers of
/// SIGINT, SIGTERM and SIGHUP.
void kill_child_group();

/// A registered subcommand: its CLI11 App, and what to run when the command line chose it.
struct Command {
  CLI::App* app = nullptr;
  std::function<int()> run;  ///< Returns the exit code; throws on errors (see main.cpp).
};

/// Largest input file read_input() accepts (bytes): a scene of a million pedestrians is about 100 MB.
inline constexpr std::size_t kMaxInputBytes = std::size_t{256} << 20;

/// Reads a whole file, or standard input when path is "-". Throws UsageError when unreadable or
/// larger than kMaxInputBytes.
std::string read_input(const std::string& path);

/// An error's message in the user's words: a file system error as "cannot create directories
/// 'out/x': Not a directory", a JSON error without the library's "[json.exception...]" tag.
std::string error_message(const std::exception& e);

// --- Arguments (args.cpp) ---

/// A number written as the whole text, with no blanks around it; nullopt otherwise.
std::optional<double> strict_real(const std::string& text);
/// A whole number written as the whole text (optional sign, digits only), within long long.
std::optional<long long> strict_whole(const std::string& text);

/// CLI11 validators, checked on the text before CLI11 converts it, with messages that say what
/// was expected: a seed (a whole number in [0, 2^64 - 1]), a whole number in [lo, hi], a number,
/// a finite number >= 0.
CLI::Validator seed_number();
CLI::Validator whole_number(long long lo, long long hi);
CLI::Validator real_number();
CLI::Validator nonnegative_real();
/// A finite number > 0.
CLI::Validator positive_real();

/// "--name" (or "-n") of an option.
std::string option_name(const CLI::Option& option);
/// Throws UsageError naming the first option of the parsed command line given an empty value,
/// which CLI11 would otherwise read as 0 or as "use the default".
void reject_empty_values(const CLI::App& app);
/// Throws UsageError("OPTION WHY") when `option` was given on `sub`'s command line.
void reject_if_given(const CLI::App& sub, const std::string& option, const std::string& why);
/// When the command line names a subcommand that does not exist, the message that says so; else empty.
std::string unknown_subcommand(CLI::App& app, int argc, char** argv);

// --- Outputs (args.cpp) ---

/// Checks before a long run that `path` (given as `option`) can be written: not a folder, in an
/// existing folder we may write to ("-", a device or a pipe always can). Throws UsageError.
void check_output_path(const std::string& path, const std::string& option);
/// True when two output paths name the same file: the same existing file (or standard output,
/// "-" or /dev/stdout), or the same file to be made once symbolic links are followed.
bool same_output(const std::string& a, const std::string& b);

/// Throws UsageError when `output` (given as `option`) is one of the files the command reads: the
/// same file by identity (links, hard links, "./" and ".." included), so that no command replaces its
/// own input. Standard input ("-") among the inputs is skipped.
void reject_output_over_inputs(const std::string& output, const std::string& option, const std::vector<std::string>& inputs);

/// A command's outputs, written together: add() writes each file under a temporary name beside it
/// (io::StagedFile); commit() first writes what goes to standard output ("-") or to a device or
/// pipe (/dev/stdout, a FIFO), which cannot be staged, then renames the files into place. An output
/// that fails before the renames leaves none of the files behind. Throws UsageError.
class Outputs {
 public:
  void add(const std::string& path, std::string text);
  void commit();

 private:
  std::vector<io::StagedFile> staged_;
  std::vector<std::pair<std::string, std::string>> direct_;  // path ("-": standard output) and text
};

/// Writes one output: Outputs with this file alone ("" or "-": standard output).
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
  std::string fps;                           ///< ETH frame rate (default: from the folder name).
  std::vector<std::string> params;           ///< NAME=VALUE planner overrides.
};

/// Declares --data, --data-dir, --format, --homography, --fps and --param on a subcommand.
void add_data_options(CLI::App* sub, DataOptions& options);

/// Throws UsageError("OPTION WHY") for the first of --data-dir, --format, --homography and --fps
/// given on `sub`'s command line (for a mode that reads no data set).
void reject_data_options(const CLI::App& sub, const std::string& why);

/// Loads the data set the options name; throws UsageError or DatasetError.
Dataset load_data(const DataOptions& options);

/// The files load_data() reads for these options (the track file, and the homography of UCY
/// data), without reading them; throws as load_data() does when they cannot be found.
std::vector<std::string> data_input_files(const DataOptions& options);

/// `data` itself when it exists, else data_dir/data; throws UsageError naming both.
std::filesystem::path resolve_dataset(const std::string& data, const std::string& data_dir);

/// "auto", "biwi", "ucy" or "txt" as a dataset format; throws UsageError otherwise.
DatasetFormat parse_format(const std::string& name);

/// Planner parameter overrides given as NAME=VALUE (each name once).
std::vector<std::pair<std::string, double>> parse_params(const std::vector<std::string>& items);

/// --prediction cv|truth; UsageError naming the option and the choices otherwise.
sim::Prediction parse_prediction_option(const std::string& text);

/// The first `max_trials` trials of the paper schedule of `crowd`; UsageError naming the crowd when
/// the interval is bad or the schedule too large (sim::kMaxScheduleTrials).
std::vector<sim::TrialSpec> paper_trials(const sim::CrowdSource& crowd, double interval_s, std::uint64_t seed,
                                         std::size_t max_trials);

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

// SPDX-License-Identifier: MIT
// Entry point of the dynchan tool: registers the subcommands, parses the command line and turns
// every error into one line on stderr and an exit code. To add a subcommand, write
// src/cli/<name>_command.cpp with an add_<name>_command(CLI::App&) and list it in main() below.
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <new>
#include <string>
#include <vector>

#include "commands.hpp"
#include "dynchan/text.hpp"
#include "dynchan/version.hpp"

namespace dynchan::cli {

std::string read_input(const std::string& path) {
  const bool use_stdin = path == "-";
  std::FILE* file = use_stdin ? stdin : std::fopen(path.c_str(), "rb");
  const std::string name = use_stdin ? std::string("standard input") : "'" + path + "'";
  if (file == nullptr) throw UsageError("cannot open " + name + ": " + std::strerror(errno));
  std::string text;
  char buf[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, file)) > 0) {
    if (text.size() + n > kMaxInputBytes) {
      if (!use_stdin) std::fclose(file);
      throw UsageError(name + " is larger than " + std::to_string(kMaxInputBytes >> 20) + " MiB: not an input file");
    }
    text.append(buf, n);
  }
  const int err = errno;
  const bool failed = std::ferror(file) != 0;
  if (!use_stdin) std::fclose(file);
  if (failed) throw UsageError("cannot read " + name + ": " + std::strerror(err));
  return text;
}

namespace {

/// Prints "dynchan: <kind>: message" as exactly one line: control characters, and the Unicode line
/// breaks NEL (U+0085), LINE and PARAGRAPH SEPARATOR (U+2028, U+2029), become spaces.
void report(const char* kind, const std::string& message) {
  const std::string text = dynchan::valid_utf8(message);
  std::string line;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const std::string_view rest = std::string_view(text).substr(i);
    if (rest.starts_with("\xC2\x85")) {
      line += ' ';
      i += 1;
    } else if (rest.starts_with("\xE2\x80\xA8") || rest.starts_with("\xE2\x80\xA9")) {
      line += ' ';
      i += 2;
    } else {
      const auto c = static_cast<unsigned char>(text[i]);
      line += c < 0x20 || c == 0x7f ? ' ' : text[i];
    }
  }
  std::fprintf(stderr, "dynchan: %s: %s\n", kind, line.c_str());
  std::fflush(stderr);
}

/// SIGINT, SIGTERM, SIGHUP: kill the child process (bench's plotting script), remove the temporary files of outputs not yet in place, then die of
/// the signal as usual (exit status 128 + signal to the shell).
extern "C" void on_interrupt(int sig) {
  kill_child_group();
  dynchan::io::remove_staged_files();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace
}  // namespace dynchan::cli

int main(int argc, char** argv) {
  using namespace dynchan::cli;
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, on_interrupt);
  CLI::App app{"dynchan: Dynamic Channel crowd-navigation planner", "dynchan"};
  app.set_version_flag("--version", std::string("dynchan ") + dynchan::kVersion);
  app.require_subcommand(1);
  app.footer("Exit codes: 0 success, 1 internal error, 2 bad arguments or input.");

  std::vector<Command> commands;
  commands.push_back(add_plan_command(app));
  commands.push_back(add_sim_command(app));
  commands.push_back(add_render_command(app));
  commands.push_back(add_bench_command(app));
  commands.push_back(add_replay_command(app));

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    const std::string unknown = unknown_subcommand(app, argc, argv);
    report("error", (unknown.empty() ? std::string(e.what()) : unknown) + " (run with --help for usage)");
    return kExitUsage;
  }

  try {
    reject_empty_values(app);
    for (const Command& command : commands)
      if (command.app->parsed()) return command.run();
    report("error", "no subcommand given (run with --help for usage)");
    return kExitUsage;
  } catch (const UsageError& e) {
    report("error", error_message(e));
    return kExitUsage;
  } catch (const RunError& e) {
    report("error", error_message(e));
    return kExitFailure;
  } catch (const std::invalid_argument& e) {  // dynchan::io::InputError, plan() on bad input
    report("error", error_message(e));
    return kExitUsage;
  } catch (const dynchan::DatasetError& e) {  // bad trajectory data: names file and line
    report("error", error_message(e));
    return kExitUsage;
  } catch (const dynchan::io::WriteError& e) {  // an output the user named cannot be written (bench's cells too)
    report("error", error_message(e));
    return kExitUsage;
  } catch (const std::filesystem::filesystem_error& e) {  // a path given that cannot be looked at: names it
    report("error", error_message(e));
    return kExitUsage;
  } catch (const std::bad_alloc&) {
    report("error", "out of memory");
    return kExitFailure;
  } catch (const std::exception& e) {
    report("internal error", error_message(e));
    return kExitFailure;
  }
}

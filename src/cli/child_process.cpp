// SPDX-License-Identifier: MIT
// A child process that the command owns: run in a process group of its own, killed when the
// command is killed (SIGKILL included), interrupted (SIGINT, SIGTERM, SIGHUP) or out of time.
#include <atomic>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <thread>

#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "commands.hpp"
#include "dynchan/text.hpp"

namespace dynchan::cli {
namespace {

/// The process group of the running child (its pid), or 0.
std::atomic<pid_t> child_group{0};

/// How often the parent looks whether the child has ended.
constexpr auto kChildPollInterval = std::chrono::milliseconds(20);

}  // namespace

void kill_child_group() {
  const pid_t group = child_group.load();
  if (group > 0) ::kill(-group, SIGKILL);
}

std::string ChildStatus::describe() const {
  if (timed_out) return "no end within its time limit of " + format_number(time_limit_s) + " s: killed";
  if (signal != 0) return "killed by signal " + std::to_string(signal) + " (" + strsignal(signal) + ")";
  if (exit_code == kExecFailed) return "could not be started (exit status " + std::to_string(exit_code) + ")";
  return "exit status " + std::to_string(exit_code);
}

ChildStatus run_child(const std::vector<std::string>& argv, double time_limit_s) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = ::getpid();
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("cannot start '" + argv.front() + "': " + std::strerror(errno));
  if (pid == 0) {
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);      // dies with the parent, however the parent dies
    if (::getppid() != parent) ::_exit(ChildStatus::kExecFailed);  // the parent died before prctl
    for (const int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, SIG_DFL);
    ::execv(args[0], args.data());
    ::_exit(ChildStatus::kExecFailed);
  }
  ::setpgid(pid, pid);  // also here, so that the group exists before it is killed
  child_group.store(pid);
  ChildStatus result;
  result.time_limit_s = time_limit_s;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(time_limit_s);
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (done < 0 && errno != EINTR) break;
    if (std::chrono::steady_clock::now() >= deadline) {
      result.timed_out = true;
      ::kill(-pid, SIGKILL);
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
      break;
    }
    std::this_thread::sleep_for(kChildPollInterval);
  }
  ::kill(-pid, SIGKILL);  // whatever the child left running in its group
  child_group.store(0);
  if (!result.timed_out) {
    if (WIFSIGNALED(status)) result.signal = WTERMSIG(status);
    if (WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  }
  return result;
}

}  // namespace dynchan::cli

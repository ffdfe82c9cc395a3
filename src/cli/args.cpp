// SPDX-License-Identifier: MIT
// What every subcommand shares about its arguments: strict number syntax, CLI11 validators that
// say what they expected, empty values, options that do not apply, and the outputs, checked before
// a long run and written together at its end.
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "commands.hpp"
#include "dynchan/text.hpp"

namespace dynchan::cli {

namespace fs = std::filesystem;

namespace {

bool blank_at_either_end(const std::string& text) {
  return text.empty() || std::isspace(static_cast<unsigned char>(text.front())) != 0 ||
         std::isspace(static_cast<unsigned char>(text.back())) != 0;
}

/// Writes all of text to fd; false on failure (errno set).
bool write_all(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  return true;
}

/// True for an existing file that is not a regular file or a folder: a terminal, /dev/null, a pipe.
bool is_device_or_pipe(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode);
}

/// A file system error in the user's words: "cannot create directories 'out/x': Not a directory"
/// rather than the library's "filesystem error: cannot create directories: Not a directory [out/x]".
std::string filesystem_message(const std::filesystem::filesystem_error& e) {
  std::string what = e.what();
  const std::string prefix = "filesystem error: ";
  if (what.starts_with(prefix)) what.erase(0, prefix.size());
  const std::string reason = e.code().message();
  const std::size_t at = what.find(": " + reason);
  std::string operation = at == std::string::npos ? std::string() : what.substr(0, at);
  if (operation.empty()) operation = "cannot use";
  std::string text = operation;
  for (const std::filesystem::path* p : {&e.path1(), &e.path2()})
    if (!p->empty()) text += (p == &e.path1() ? " '" : " and '") + p->string() + "'";
  return text + ": " + reason;
}

}  // namespace

std::string error_message(const std::exception& e) {
  if (const auto* fe = dynamic_cast<const std::filesystem::filesystem_error*>(&e)) return filesystem_message(*fe);
  return json_error_message(e.what());
}

std::optional<double> strict_real(const std::string& text) {
  if (blank_at_either_end(text)) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end != text.c_str() + text.size()) return std::nullopt;
  return v;
}

std::optional<long long> strict_whole(const std::string& text) {
  if (blank_at_either_end(text)) return std::nullopt;
  const std::size_t digits = text[0] == '-' || text[0] == '+' ? 1 : 0;
  if (digits == text.size()) return std::nullopt;
  for (std::size_t i = digits; i < text.size(); ++i)
    if (std::isdigit(static_cast<unsigned char>(text[i])) == 0) return std::nullopt;
  errno = 0;
  const long long v = std::strtoll(text.c_str(), nullptr, 10);
  if (errno == ERANGE) return std::nullopt;
  return v;
}

CLI::Validator seed_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const std::string expected = "expected a whole number in [0, 18446744073709551615], got '" + text + "'";
        if (text.empty() || text.size() > 20) return expected;
        for (const char c : text)
          if (std::isdigit(static_cast<unsigned char>(c)) == 0) return expected;
        errno = 0;
        std::strtoull(text.c_str(), nullptr, 10);
        return errno == ERANGE ? expected : std::string();
      },
      "SEED");
}

CLI::Validator whole_number(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& text) -> std::string {
        const std::optional<long long> v = strict_whole(text);
        if (v && *v >= lo && *v <= hi) return {};
        return "expected a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" + text + "'";
      },
      "INT");
}

CLI::Validator real_number() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        return strict_real(text) ? std::string() : "expected a number, got '" + text + "'";
      },
      "NUMBER");
}

CLI::Validator nonnegative_real() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const std::optional<double> v = strict_real(text);
        if (v && std::isfinite(*v) && *v >= 0.0) return {};
        return "expected a finite number >= 0, got '" + text + "'";
      },
      "NUMBER");
}

CLI::Validator positive_real() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const std::optional<double> v = strict_real(text);
        if (v && std::isfinite(*v) && *v > 0.0) return {};
        return "expected a finite number > 0, got '" + text + "'";
      },
      "NUMBER");
}

std::string option_name(const CLI::Option& option) {
  if (!option.get_lnames().empty()) return "--" + option.get_lnames().front();
  if (!option.get_snames().empty()) return "-" + option.get_snames().front();
  return option.get_name();
}

void reject_empty_values(const CLI::App& app) {
  for (const CLI::Option* option : app.get_options()) {
    if (option->count() == 0 || option->get_expected_min() == 0 || option->get_positional()) continue;
    for (const std::string& value : option->results()) {
      if (value.empty()) throw UsageError(option_name(*option) + " must not be empty");
    }
  }
  for (const CLI::App* sub : app.get_subcommands()) reject_empty_values(*sub);
}

void reject_if_given(const CLI::App& sub, const std::string& option, const std::string& why) {
  if (sub.count(option) > 0) throw UsageError(option + " " + why);
}

std::string unknown_subcommand(CLI::App& app, int argc, char** argv) {
  CLI::App* at = &app;
  std::string path = app.get_name();
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.empty() || word[0] == '-') return {};  // an option: CLI11's own message says more
    const std::vector<CLI::App*> subs = at->get_subcommands([](CLI::App*) { return true; });
    if (subs.empty()) return {};  // a positional argument of a command
    CLI::App* next = nullptr;
    std::string names;
    for (CLI::App* s : subs) {
      if (s->get_name() == word) next = s;
      names += (names.empty() ? "" : ", ") + s->get_name();
    }
    if (next == nullptr) return "unknown subcommand '" + word + "' of '" + path + "' (expected one of: " + names + ")";
    at = next;
    path += " " + word;
  }
  return {};
}

void check_output_path(const std::string& path, const std::string& option) {
  if (path == "-" || is_device_or_pipe(path)) return;
  const fs::path p(path);
  const std::string what = "cannot write '" + path + "' (" + option + ")";
  std::error_code ec;
  if (!p.has_filename()) throw UsageError(what + ": not a file name");
  if (fs::is_directory(p, ec)) throw UsageError(what + ": it is a directory");
  const fs::path parent = p.has_parent_path() ? p.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec)) {
    throw UsageError(what + ": " + (ec ? ec.message() : "no folder '" + parent.string() + "'"));
  }
  if (::access(parent.c_str(), W_OK) != 0) throw UsageError(what + ": " + std::strerror(errno));
  // access() says yes to root everywhere, /proc too: make (and remove) a file there to be sure.
  std::string probe = (parent / ".dynchan-probe-XXXXXX").string();
  const int fd = ::mkstemp(probe.data());
  if (fd < 0) throw UsageError(what + ": " + std::strerror(errno));
  ::close(fd);
  ::unlink(probe.c_str());
}

namespace {

/// Device and inode of what `path` names ("-": standard output), following links; nullopt if none.
std::optional<std::pair<dev_t, ino_t>> file_identity(const std::string& path) {
  struct stat st {};
  if (path == "-" ? ::fstat(STDOUT_FILENO, &st) != 0 : ::stat(path.c_str(), &st) != 0) return std::nullopt;
  return std::pair{st.st_dev, st.st_ino};
}

}  // namespace

bool same_output(const std::string& a, const std::string& b) {
  if (a == b) return true;
  // An existing file (or standard output, or /dev/stdout) is the same as another name for it.
  const auto ia = file_identity(a), ib = file_identity(b);
  if (ia && ib) return *ia == *ib;
  if (a == "-" || b == "-") return false;
  // Files still to be made: the same once links (dangling ones too) are followed.
  try {
    std::error_code ea, eb;
    const fs::path ta = fs::weakly_canonical(io::replaced_file(a), ea);
    const fs::path tb = fs::weakly_canonical(io::replaced_file(b), eb);
    return !ea && !eb && ta == tb;
  } catch (const io::WriteError&) {
    return false;  // a link that cannot be followed: writing it will say so
  }
}

void reject_output_over_inputs(const std::string& output, const std::string& option, const std::vector<std::string>& inputs) {
  for (const std::string& input : inputs) {
    if (input == "-" || output.empty()) continue;
    if (same_output(input, output))
      throw UsageError(option + " '" + output + "' is the input file '" + input + "': writing it would destroy the input");
  }
}

void Outputs::add(const std::string& path, std::string text) {
  if (path == "-" || is_device_or_pipe(path)) {
    direct_.emplace_back(path, std::move(text));
    return;
  }
  try {
    staged_.emplace_back(path, text);
  } catch (const std::runtime_error& e) {  // names the path and the system's reason
    throw UsageError(error_message(e));
  }
}

void Outputs::commit() {
  // Standard output and devices first: when one of them fails (a full disk behind a redirection),
  // the staged files are dropped with their temporaries and nothing is left behind.
  for (const auto& [path, text] : direct_) {
    if (path == "-") {
      std::fflush(stdout);
      if (!write_all(STDOUT_FILENO, text))
        throw UsageError(std::string("cannot write standard output: ") + std::strerror(errno));
      continue;
    }
    const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) throw UsageError("cannot write '" + path + "': " + std::strerror(errno));
    const bool ok = write_all(fd, text);
    const int err = errno;
    ::close(fd);
    if (!ok) throw UsageError("cannot write '" + path + "': " + std::strerror(err));
  }
  direct_.clear();
  try {
    for (io::StagedFile& f : staged_) f.commit();
  } catch (const std::runtime_error& e) {
    throw UsageError(error_message(e));
  }
  staged_.clear();
}

void write_output(const std::string& path, const std::string& text) {
  Outputs outputs;
  outputs.add(path.empty() ? std::string("-") : path, text);
  outputs.commit();
}

}  // namespace dynchan::cli

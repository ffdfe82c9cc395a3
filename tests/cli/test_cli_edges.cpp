// SPDX-License-Identifier: MIT
// Every option of `dynchan plan`, `dynchan sim` and `dynchan render` at its edges: negative, NaN,
// huge and empty values, missing files, directories given as files and unwritable outputs each give
// exit code 2 and one line on stderr naming what is wrong; an output that cannot be written leaves
// nothing behind (no partial file, no temporary file).
#include <algorithm>
#include <string>
#include <vector>

#include "cli/cli_fixture.hpp"

namespace dynchan {
namespace {

using testkit::CliTest;
using testkit::RunResult;
using testkit::shell_quote;
namespace fs = std::filesystem;

struct Case {
  std::string args;      ///< After the subcommand's fixed arguments.
  std::string expected;  ///< A piece of the one-line message.
};

class CliEdges : public CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    if (IsSkipped()) return;
    // A small crowd of our own in the plain-text format: two pedestrians over 12 s.
    std::string text = "# time_s id x y\n";
    for (int k = 0; k <= 30; ++k) {
      const double t = 0.4 * k;
      text += std::to_string(t) + " 1 " + std::to_string(2.0 + 0.3 * t) + " 1.0\n";
      text += std::to_string(t) + " 2 8.0 " + std::to_string(9.0 - 0.5 * t) + "\n";
    }
    testkit::write_file(dir_ / "tracks.txt", text);
    data_ = shell_quote((dir_ / "tracks.txt").string());
    scene_ = shell_quote(example("corridor.json").string());
  }

  void expect_error(const std::string& args, const std::string& expected) {
    const RunResult r = run(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\nstderr: " << r.err;
    EXPECT_EQ(r.out, "") << args;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\nstderr: " << r.err;
    EXPECT_EQ(r.err.rfind("dynchan: error: ", 0), 0u) << args << "\nstderr: " << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << args << "\nexpected '" << expected << "' in: " << r.err;
  }

  /// Nothing but the files the test put there (no leftover temporaries or partial outputs).
  void expect_directory_holds_only(const std::vector<std::string>& names) {
    std::vector<std::string> found;
    for (const auto& e : fs::directory_iterator(dir_)) found.push_back(e.path().filename().string());
    std::sort(found.begin(), found.end());
    std::vector<std::string> want = names;
    std::sort(want.begin(), want.end());
    EXPECT_EQ(found, want);
  }

  std::string data_;
  std::string scene_;
};

TEST_F(CliEdges, PlanRejectsEveryBadPathWithOneLine) {
  fs::create_directory(dir_ / "a_dir");
  testkit::write_file(dir_ / "a_file", "x");
  const std::string in_dir = shell_quote((dir_ / "a_dir").string());
  const std::string under_file = shell_quote((dir_ / "a_file" / "out.json").string());
  for (const Case& c : std::vector<Case>{
           {"plan ''", "cannot open ''"},
           {"plan " + in_dir, "cannot read '"},
           {"plan " + scene_ + " -o ''", "--output must not be empty"},
           {"plan " + scene_ + " -o " + in_dir, "cannot write '"},
           {"plan " + scene_ + " -o " + under_file, "cannot write '"},
           {"plan " + scene_ + " -o /proc/dynchan_no_such_dir/out.json", "cannot write '"},
       }) {
    expect_error(c.args, c.expected);
  }
  expect_directory_holds_only({"a_dir", "a_file", "tracks.txt"});
  EXPECT_TRUE(fs::is_empty(dir_ / "a_dir"));
}

TEST_F(CliEdges, SimRejectsEveryBadNumberAndPathWithOneLine) {
  fs::create_directory(dir_ / "a_dir");
  const std::string base = "sim --data " + data_ + " --format txt --trials 1 ";
  const std::string in_dir = shell_quote((dir_ / "a_dir").string());
  for (const Case& c : std::vector<Case>{
           {base + "--start-interval-s -1", "start interval"},
           {base + "--start-interval-s 0", "start interval"},
           {base + "--start-interval-s nan", "start interval"},
           {base + "--start-interval-s inf", "start interval"},
           {base + "--sensor-range-m -1", "--sensor-range-m"},
           {base + "--sensor-range-m nan", "--sensor-range-m"},
           {base + "--sensor-range-m inf", "--sensor-range-m"},
           {base + "--control-hz 0", "control_hz"},
           {base + "--control-hz -10", "control_hz"},
           {base + "--control-hz nan", "control_hz"},
           {base + "--control-hz 1e9", "control_hz"},
           {base + "--jobs -1", "--jobs"},
           {base + "--jobs 100000", "--jobs"},
           {base + "--jobs abc", "--jobs"},
           {base + "--seed -1", "--seed"},
           {base + "--seed x", "--seed"},
           {"sim --data " + data_ + " --format txt --trials ''", "--trials"},
           {"sim --data " + data_ + " --format txt --trials -3", "--trials"},
           {"sim --data " + data_ + " --format txt --trials 1e3", "--trials"},
           {"sim --data " + data_ + " --format txt --trials 99999999999", "--trials"},
           {"sim --data '' --trials 1", "--data"},
           {"sim --data " + in_dir + " --trials 1", "a_dir"},
           {"sim --data no_such_set --data-dir " + in_dir + " --trials 1", "no data set 'no_such_set'"},
           {base + "--format ''", "--format"},
           {base + "--planner ''", "planner"},
           {base + "--param =3", "--param"},
           {base + "--param v_max=nan", "v_max"},
           {base + "--param v_max=1e400", "v_max"},
           {base + "--param v_max=", "v_max"},
           {base + "--param nope=1", "nope"},
           {base + "--out ''", "--out must not be empty"},
           {base + "--summary ''", "--summary must not be empty"},
           {base + "--out " + in_dir, "cannot write '"},
           {base + "--summary " + in_dir, "cannot write '"},
           {base + "--out " + shell_quote((dir_ / "nope" / "t.csv").string()), "cannot write '"},
           {"sim --data " + data_ + " --format ucy --homography " + shell_quote((dir_ / "H.txt").string()) +
                " --trials 1",
            "H.txt"},
       }) {
    expect_error(c.args, c.expected);
  }
  expect_directory_holds_only({"a_dir", "tracks.txt"});
  EXPECT_TRUE(fs::is_empty(dir_ / "a_dir"));
}

TEST_F(CliEdges, SimWithGoodArgumentsOnOurOwnDataRuns) {
  const std::string out = shell_quote((dir_ / "t.csv").string());
  const RunResult r = run("sim --data " + data_ + " --format txt --trials 2 --jobs 2 --out " + out);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "t.csv"));
}

TEST_F(CliEdges, RenderRejectsEveryBadValueWithOneLine) {
  fs::create_directory(dir_ / "a_dir");
  const std::string moment = "render --data " + data_ + " --format txt ";
  const std::string in_dir = shell_quote((dir_ / "a_dir").string());
  for (const Case& c : std::vector<Case>{
           {"render", "give a SCENE file or --data"},
           {"render " + scene_ + " --data " + data_, "not both"},
           {"render ''", "give a SCENE file or --data"},
           {"render " + in_dir + " -o " + shell_quote((dir_ / "x.svg").string()), "cannot read '"},
           {"render " + shell_quote((dir_ / "missing.json").string()), "cannot open '"},
           {"render " + scene_ + " -o ''", "--output must not be empty"},
           {"render " + scene_ + " -o " + in_dir, "cannot write '"},
           {moment + "--time -1", "--time"},
           {moment + "--time nan", "--time"},
           {moment + "--time inf", "--time"},
           {moment + "--trial -1", "--trial"},
           {moment + "--trial 1000000", "--trial"},
           {moment + "--trial 1.5", "--trial"},
           {moment + "--sensor-range-m -1", "--sensor-range-m"},
           {moment + "--sensor-range-m nan", "--sensor-range-m"},
           {moment + "--param v_max=-1", "v_max"},
           {"render --data " + data_ + " --format nope", "--format"},
       }) {
    expect_error(c.args, c.expected);
  }
  expect_directory_holds_only({"a_dir", "tracks.txt"});
}

}  // namespace
}  // namespace dynchan

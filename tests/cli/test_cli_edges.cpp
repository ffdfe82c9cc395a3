// SPDX-License-Identifier: MIT
// Every option of every subcommand at its edges: negative, NaN, huge and empty values, missing
// files, directories given as files, unwritable outputs, options that do not apply, two outputs
// naming one file, and requests too large to carry out each give exit code 2 and one line on stderr
// naming what is wrong, before any work is done; an output that cannot be written leaves nothing
// behind (no partial file, no temporary file, no other output of the same command).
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
           {base + "--sensor-range-m -1", "--sensor-range-m: expected a finite number >= 0, got '-1'"},
           {base + "--sensor-range-m nan", "--sensor-range-m: expected a finite number >= 0, got 'nan'"},
           {base + "--sensor-range-m inf", "--sensor-range-m: expected a finite number >= 0, got 'inf'"},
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
           {moment + "--time -1", "--time: expected a finite number >= 0, got '-1'"},
           {moment + "--time nan", "--time: expected a finite number >= 0, got 'nan'"},
           {moment + "--time inf", "--time: expected a finite number >= 0, got 'inf'"},
           {moment + "--trial -1", "--trial"},
           {moment + "--trial 1000000", "--trial"},
           {moment + "--trial 1.5", "--trial"},
           {moment + "--sensor-range-m -1", "--sensor-range-m: expected a finite number >= 0, got '-1'"},
           {moment + "--sensor-range-m nan", "--sensor-range-m: expected a finite number >= 0, got 'nan'"},
           {moment + "--param v_max=-1", "v_max"},
           {"render --data " + data_ + " --format nope", "--format"},
       }) {
    expect_error(c.args, c.expected);
  }
  expect_directory_holds_only({"a_dir", "tracks.txt"});
}

TEST_F(CliEdges, ReplayRejectsEveryBadValueWithOneLine) {
  const std::string html = shell_quote((dir_ / "e.html").string());
  for (const Case& c : std::vector<Case>{
           {"replay --synthetic -o ''", "--output must not be empty"},
           {"replay --synthetic --seed -1 -o " + html, "--seed"},
           {"replay --synthetic --seed 18446744073709551616 -o " + html, "--seed"},
           {"replay --synthetic --seed '' -o " + html, "--seed"},
           {"replay --synthetic --trial '' -o " + html, "--trial"},
           {"replay --synthetic --trial -1 -o " + html, "--trial"},
           {"replay --synthetic --trial 2147483647 -o " + html, "--trial"},
           {"replay --synthetic --trial 100000000 -o " + html, "--trial"},
           {"replay --synthetic --sensor-range-m nan -o " + html, "--sensor-range-m: expected a finite number >= 0, got 'nan'"},
           {"replay --synthetic --data " + data_ + " -o " + html, "one of them"},
           {"replay --synthetic --format txt -o " + html, "--format applies only with --data"},
           {"replay --synthetic --data-dir /x -o " + html, "--data-dir applies only with --data"},
           {"replay --data " + data_ + " --format txt --trial 99999 -o " + html, "--trial must be in [0, "},
           {"replay --synthetic -o " + html + " --json " + html, "name the same file"},
           {"replay --synthetic -o " + html + " --json " + shell_quote((dir_ / "nope" / "e.json").string()),
            "cannot write '"},
       }) {
    expect_error(c.args, c.expected);
  }
  expect_directory_holds_only({"tracks.txt"});
}

TEST_F(CliEdges, BenchRejectsEveryBadValueBeforeWritingAnything) {
  testkit::write_file(dir_ / "a_file", "x");
  const std::string out = " --out " + shell_quote((dir_ / "out").string());
  const std::string scaling = "bench scaling --quick --no-report" + out + " ";
  const std::string observability = "bench observability --quick" + out + " ";
  for (const Case& c : std::vector<Case>{
           {scaling + "--planners ,", "--planners names no planner"},
           {scaling + "--planners ''", "--planners must not be empty"},
           {scaling + "--seed -1", "--seed"},
           {scaling + "--seed ''", "--seed"},
           {"bench comparison --quick --no-report" + out + " --start-stride 0", "--start-stride"},
           {"bench observability --quick --no-report" + out + " --observability-trials 0", "--observability-trials"},
           {scaling + "--jobs 0", "--jobs"},
           {scaling + "--shard ''", "--shard must not be empty"},
           {scaling + "--shard '1 /2'", "--shard"},
           {scaling + "--shard 3/2", "--shard"},
           {"bench comparison --quick --no-report" + out + " --trials ' 1'", "--trials"},
           {"bench scaling --quick --no-report --out ''", "--out must not be empty"},
           {"bench scaling --quick --no-report --out " + shell_quote((dir_ / "a_file").string()), "not a folder"},
           {scaling + "--report " + shell_quote((dir_ / "r.md").string()), "contradicts --no-report"},
           {observability + "--report " + shell_quote((dir_ / "r.txt").string()), "Markdown"},
           {observability + "--report " + shell_quote((dir_ / "rdir/").string()), "Markdown"},
           {observability + "--report " + shell_quote((dir_ / "a_file" / "r.md").string()), "cannot make its folder"},
           {observability + "--python /nonexistent/python", "--python"},
           {observability + "--plot-script /nonexistent.py", "--plot-script"},
           {"bench comparison --trials 1 --planners dc --no-report --data-dir " + shell_quote(dir_.string()) + out,
            "no data set 'eth_hotel'"},
           {"bench bogus", "unknown subcommand 'bogus' of 'dynchan bench'"},
       }) {
    expect_error(c.args, c.expected);
  }
  expect_directory_holds_only({"a_file", "tracks.txt"});
}

TEST_F(CliEdges, OptionsThatDoNotApplyAreRefused) {
  const std::string svg = " -o " + shell_quote((dir_ / "x.svg").string());
  for (const Case& c : std::vector<Case>{
           {"render " + scene_ + " --time 3" + svg, "--time applies only with --data"},
           {"render " + scene_ + " --trial 2" + svg, "--trial applies only with --data"},
           {"render " + scene_ + " --sensor-range-m 5" + svg, "--sensor-range-m applies only with --data"},
           {"render " + scene_ + " --param bogus=1" + svg, "--param applies only with --data"},
           {"render " + scene_ + " --format txt" + svg, "--format applies only with --data"},
           {"sim --synthetic --trials 1 --format bogus", "--format applies only with --data"},
           {"sim --synthetic --trials 1 --homography /nonexist", "--homography applies only with --data"},
           {"sim --synthetic --trials 1 --fps 25", "--fps applies only with --data"},
           {"sim --synthetic --trials 1 --start-interval-s -5", "--start-interval-s applies only with --data"},
           {"sim --synthetic --trials 1 --data-dir /x", "--data-dir applies only with --data"},
           {"sim --synthetic --trials 1 --data " + data_, "not both"},
           {"sim --data " + data_ + " --trials 1 --homography " + scene_, "applies only to UCY data"},
           {"sim --data " + data_ + " --format biwi --trials 1", "--fps"},
           {"sim --data " + data_ + " --trials 1 --fps 25", "a frame rate applies only to ETH data"},
       }) {
    expect_error(c.args, c.expected);
  }
  expect_directory_holds_only({"tracks.txt"});
}

TEST_F(CliEdges, NumbersAreWholeTextsWithoutBlanks) {
  const std::string base = "sim --data " + data_ + " --format txt ";
  for (const Case& c : std::vector<Case>{
           {base + "--trials ' 1'", "--trials"},
           {base + "--trials '1 '", "--trials"},
           {base + "--trials 1 --param 'r_obs= 1'", "--param r_obs"},
           {base + "--trials 1 --param 'r_obs=1 '", "--param r_obs"},
           {base + "--trials 1 --param r_obs=1.5 --param r_obs=2", "given twice"},
           {base + "--trials 1 --sensor-range-m ''", "--sensor-range-m"},
           {base + "--trials 1 --control-hz ' 10'", "--control-hz"},
           {base + "--trials 1 --control-hz 1e-300", "control_hz"},
           {base + "--trials 1 --seed 18446744073709551616", "--seed"},
           {base + "--trials 1 --fps 0", "--fps"},
       }) {
    expect_error(c.args, c.expected);
  }
  expect_directory_holds_only({"tracks.txt"});
}

TEST_F(CliEdges, TwoOutputsNeverNameOneFile) {
  fs::copy_file(example("corridor.json"), dir_ / "scene.json");
  const std::string scene = shell_quote((dir_ / "scene.json").string());
  const std::string x = shell_quote((dir_ / "x").string());
  for (const Case& c : std::vector<Case>{
           {"plan " + scene + " -o " + scene, "is the input file"},
           {"sim --synthetic --trials 1 --out " + x + " --summary " + x, "name the same file"},
           {"sim --synthetic --trials 1 --out - --summary -", "name the same file"},
           {"sim --synthetic --trials 1 --out -", "--out - needs --summary"},
       }) {
    expect_error(c.args, c.expected);
  }
  EXPECT_EQ(testkit::read_file(dir_ / "scene.json"), testkit::read_file(example("corridor.json")));
  expect_directory_holds_only({"scene.json", "tracks.txt"});
}

TEST_F(CliEdges, NoOutputReplacesAnInputFileUnderAnyOfItsNames) {
  // Every output option of every command against every file it reads, named as given, through
  // "./", through a symbolic link and through a hard link: exit 2, and the input as it was.
  if (!fs::exists(fs::path(testkit::dataset_dir()) / "ucy_zara01")) GTEST_SKIP() << "no ucy_zara01 under " << testkit::dataset_dir();
  fs::copy_file(example("corridor.json"), dir_ / "scene.json");
  fs::create_directory(dir_ / "zara");
  for (const char* name : {"annotation.vsp", "H.txt"})
    fs::copy_file(fs::path(testkit::dataset_dir()) / "ucy_zara01" / name, dir_ / "zara" / name);
  fs::create_symlink("tracks.txt", dir_ / "link.txt");
  fs::create_hard_link(dir_ / "tracks.txt", dir_ / "hard.txt");
  const std::vector<std::string> files = {"tracks.txt", "scene.json", "zara/annotation.vsp", "zara/H.txt"};
  std::vector<std::string> before;
  for (const std::string& f : files) before.push_back(testkit::read_file(dir_ / f));
  const auto in = [&](const std::string& name) { return shell_quote((dir_ / name).string()); };
  const std::string dotted = shell_quote((dir_ / "." / "tracks.txt").string());
  const std::string zara = in("zara");
  const std::string txt = "--data " + data_ + " --format txt";
  for (const std::string& args : std::vector<std::string>{
           "render " + in("scene.json") + " -o " + in("scene.json"),
           "render " + in("scene.json") + " -o " + shell_quote((dir_ / "zara" / ".." / "scene.json").string()),
           "render " + txt + " --trial 0 --time 1 -o " + dotted,
           "render --data " + zara + " --trial 0 --time 1 -o " + in("zara/H.txt"),
           "sim " + txt + " --trials 1 --out " + data_ + " --summary " + in("s.json"),
           "sim " + txt + " --trials 1 --summary " + data_,
           "sim " + txt + " --trials 1 --summary " + in("link.txt"),
           "sim " + txt + " --trials 1 --summary " + in("hard.txt"),
           "sim --data " + in("link.txt") + " --format txt --trials 1 --summary " + data_,
           "sim --data " + zara + " --trials 1 --summary " + in("zara/annotation.vsp"),
           "sim --data " + zara + " --homography " + in("zara/H.txt") + " --trials 1 --out " + in("zara/H.txt") +
               " --summary " + in("s.json"),
           "replay " + txt + " --trial 1 -o " + data_,
           "replay " + txt + " --trial 1 -o " + in("e.html") + " --json " + dotted,
           "plan " + in("scene.json") + " -o " + in("zara/../scene.json"),
       }) {
    expect_error(args, "is the input file");
  }
  for (std::size_t i = 0; i < files.size(); ++i) EXPECT_EQ(testkit::read_file(dir_ / files[i]), before[i]) << files[i];
  expect_directory_holds_only({"tracks.txt", "scene.json", "zara", "link.txt", "hard.txt"});
}

TEST_F(CliEdges, ADataSetRecordedAtASingleInstantIsRefusedByEveryCommandThatRunsTrials) {
  testkit::write_file(dir_ / "instant.txt", "4.5 1 1 1\n4.5 2 5 5\n4.5 3 9 1\n");
  const std::string data = "--data " + shell_quote((dir_ / "instant.txt").string()) + " --format txt";
  for (const std::string& args : std::vector<std::string>{
           "sim " + data + " --trials 4",
           "sim " + data + " --out " + shell_quote((dir_ / "t.csv").string()) + " --summary " +
               shell_quote((dir_ / "s.json").string()),
           "replay " + data + " -o " + shell_quote((dir_ / "e.html").string()),
           "render " + data + " -o " + shell_quote((dir_ / "m.svg").string()),
       }) {
    expect_error(args, "instant: every observation is at one time (t = 4.5 s)");
  }
  expect_directory_holds_only({"tracks.txt", "instant.txt"});
}

TEST_F(CliEdges, CountParametersRefuseFractionsAndEveryPlannerListsItsParameters) {
  for (const Case& c : std::vector<Case>{
           {"--param channel_candidates=2.9", "parameter channel_candidates: expected a whole number in [1, 16], got 2.9"},
           {"--param state_expansions=2.5", "parameter state_expansions: expected a whole number in [1, 16], got 2.5"},
           {"--param horizon_s=1e300", "parameter horizon_s: expected a number in [0, 1000000] or inf (s), got 1e+300"},
           {"--param nope=1", "planner dc has no parameter 'nope' (known: r_obs, s_safe,"},
           {"--planner gvo --param samples=1e9", "parameter samples: expected a whole number in [1, 10000], got 1000000000"},
       }) {
    expect_error("sim --synthetic --trials 1 " + c.args, c.expected);
  }
  expect_directory_holds_only({"tracks.txt"});
}

TEST_F(CliEdges, MessagesSpeakTheUsersWordsNotTheLibrarysInternals) {
  // The option or the file, the value as given and what is allowed: never a C++ name, a library's
  // error tag, six decimals of a whole number or hundreds of digits.
  if (!fs::exists(fs::path(testkit::dataset_dir()) / "eth_univ")) GTEST_SKIP() << "no eth_univ under " << testkit::dataset_dir();
  fs::create_directories(dir_ / "other");
  testkit::write_file(dir_ / "other" / "obsmat.txt", "1500 4 1.0 0 2.0 0 0 0\n1510 4 1.5 0 2.0 0 0 0\n");
  testkit::write_file(dir_ / "afile", "");
  fs::create_directories(dir_ / "broken");
  testkit::write_file(dir_ / "broken" / "manifest.json", "{\n");
  const std::string eth = shell_quote((fs::path(testkit::dataset_dir()) / "eth_univ").string());
  const auto in = [&](const std::string& name) { return shell_quote((dir_ / name).string()); };
  for (const Case& c : std::vector<Case>{
           {"sim --synthetic --trials 1 --planner gvo --param samples=1e9", "samples: expected a whole number in [1, 10000], got 1000000000"},
           {"sim --data " + in("other") + " --trials 1", "give the frame rate (--fps)"},
           {"sim --data " + eth + " --fps 1e-300 --trials 1", "s at 10 Hz would run more than 1e9 control cycles"},
           {"sim " "--data " + data_ + " --format ucy --trials 1", "H.txt: file not found: UCY data (tracks.txt) is mapped"},
           {"bench scaling --quick --no-report --out " + shell_quote((dir_ / "afile" / "sub").string()),
            "cannot make the folder '" + (dir_ / "afile" / "sub").string() + "': Not a directory"},
           {"bench report --out " + in("broken"), "is not a bench manifest: parse error at line 2"},
       }) {
    expect_error(c.args, c.expected);
    const RunResult r = run(c.args);
    for (const char* internal : {"Config.", "LoadOptions", "::", "filesystem error", "json.exception", ".000000", "0000000000000000"})
      EXPECT_EQ(r.err.find(internal), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_LT(r.err.size(), 400u) << r.err;
  }
}

TEST_F(CliEdges, AnOutputThatCannotBeWrittenLeavesNoneOfTheCommandsOutputs) {
  // The summary goes to a full device, which only fails when written, after the run: the trials'
  // CSV, staged beside it, is not left behind either.
  const RunResult r = run("sim --data " + data_ + " --format txt --trials 1 --out " +
                          shell_quote((dir_ / "t.csv").string()) + " --summary /dev/full");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("cannot write '/dev/full'"), std::string::npos) << r.err;
  expect_directory_holds_only({"tracks.txt"});
}

TEST_F(CliEdges, AFolderWhereNoFileCanBeMadeIsRefusedBeforeTheRun) {
  // /proc: access() lets root write there, but no file can be made. Refused up front, whoever runs it.
  const RunResult r = run("sim --data " + data_ + " --format txt --trials 1 --summary /proc/dynchan_no_such_file.json");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("cannot write '/proc/dynchan_no_such_file.json' (--summary)"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("dynchan sim:"), std::string::npos) << "no trial ran: " << r.err;
  expect_directory_holds_only({"tracks.txt"});
}

TEST_F(CliEdges, OutputsToDevicesAndLinksGoThroughThem) {
  const RunResult to_null = run("plan " + scene_ + " -o /dev/null");
  EXPECT_EQ(to_null.exit_code, 0) << to_null.err;
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  const RunResult to_stdout = run("plan " + scene_ + " -o /dev/stdout");
  EXPECT_EQ(to_stdout.exit_code, 0) << to_stdout.err;
  EXPECT_EQ(to_stdout.out.rfind("{\"status\":", 0), 0u) << to_stdout.out.substr(0, 80);
  testkit::write_file(dir_ / "real.json", "old");
  fs::create_symlink("real.json", dir_ / "link.json");
  const RunResult to_link = run("plan " + scene_ + " -o " + shell_quote((dir_ / "link.json").string()));
  EXPECT_EQ(to_link.exit_code, 0) << to_link.err;
  EXPECT_TRUE(fs::is_symlink(dir_ / "link.json"));
  EXPECT_EQ(testkit::read_file(dir_ / "real.json").rfind("{\"status\":", 0), 0u);
  expect_directory_holds_only({"link.json", "real.json", "tracks.txt"});
}

TEST_F(CliEdges, RequestsTooLargeToCarryOutAreRefused) {
  // A timeline of 31 years: the paper's schedule would have over a billion trials.
  testkit::write_file(dir_ / "long.txt", "0 1 0 0\n1e9 1 1 1\n0 2 0.5 0.5\n1e9 2 0.6 0.6\n");
  const std::string long_set = shell_quote((dir_ / "long.txt").string());
  // Positions beyond the planners' +-1e9 m.
  testkit::write_file(dir_ / "far.txt", "0 1 0 0\n1 1 1e300 1\n");
  for (const Case& c : std::vector<Case>{
           {"sim --data " + data_ + " --format txt --trials paper --start-interval-s 1e-7", "more than 100000"},
           {"sim --data " + long_set + " --trials paper", "more than 100000"},
           {"replay --synthetic --trial 100000000", "--trial"},
           {"plan /dev/zero", "larger than 256 MiB"},
           {"sim --data " + shell_quote((dir_ / "far.txt").string()) + " --trials 1", "beyond the planners' +-1e9 m"},
       }) {
    expect_error(c.args, c.expected);
  }
  // The first trials of an absurd schedule are fine: only those are built.
  const RunResult first = run("sim --data " + data_ + " --format txt --trials 1 --start-interval-s 1e-7");
  EXPECT_EQ(first.exit_code, 0) << first.err;
  expect_directory_holds_only({"far.txt", "long.txt", "tracks.txt"});
}

TEST_F(CliEdges, UnknownSubcommandsAndPathsThatCannotBeLookedAtAreNamed) {
  const std::string long_name(5000, 'a');
  for (const Case& c : std::vector<Case>{
           {"bogus", "unknown subcommand 'bogus' of 'dynchan' (expected one of: plan, sim"},
           {"bench bogus", "unknown subcommand 'bogus' of 'dynchan bench'"},
           {"sim --trials 1 --data " + long_name, "cannot look at data set"},
           {"sim --trials 1 --data eth_hotel --data-dir " + long_name, "cannot look for data set 'eth_hotel'"},
       }) {
    expect_error(c.args, c.expected);
  }
}

TEST_F(CliEdges, DataEveryPlannerWouldRefuseIsRefusedWhenLoaded) {
  testkit::write_file(dir_ / "fast.txt", "0 1 0 0\n1e-9 1 10 10\n0 2 5 5\n1 2 6 6\n");
  testkit::write_file(dir_ / "line.txt", "0 1 0 0\n1 1 0 5\n0 2 0 3\n1 2 0 1\n");
  testkit::write_file(dir_ / "long.txt", "0 1 0 0\n1e9 1 1 1\n0 2 0.5 0.5\n1e9 2 0.6 0.6\n");
  const auto data = [&](const char* name) { return shell_quote((dir_ / name).string()); };
  for (const Case& c : std::vector<Case>{
           {"sim --trials 1 --data " + data("fast.txt"), "m/s, beyond the planners' +-1e9 m/s"},
           {"sim --trials 1 --data " + data("line.txt"), "no width"},
           {"sim --trials 1 --data /dev/zero --format txt", "not a regular file"},
           {"sim --trials 1 --data " + data("long.txt") + " --start-interval-s 1e8", "more than 1e9 control cycles"},
       }) {
    expect_error(c.args, c.expected);
  }
}

TEST_F(CliEdges, OutputsNamingOneFileThroughLinksOrStandardOutputAreRefused) {
  fs::create_symlink("s.json", dir_ / "link.csv");
  const std::string link = shell_quote((dir_ / "link.csv").string());
  const std::string summary = shell_quote((dir_ / "s.json").string());
  for (const Case& c : std::vector<Case>{
           {"sim --synthetic --trials 1 --out " + link + " --summary " + summary, "name the same file"},
           {"sim --synthetic --trials 1 --out /dev/stdout", "needs --summary"},
           {"sim --synthetic --trials 1 --out - --summary /dev/stdout", "name the same file"},
       }) {
    expect_error(c.args, c.expected);
  }
  expect_directory_holds_only({"link.csv", "tracks.txt"});
}

TEST_F(CliEdges, BenchChecksItsOutputsAndOptionsBeforeMakingAnything) {
  const std::string out = shell_quote((dir_ / "out").string());
  for (const Case& c : std::vector<Case>{
           // Options of another experiment are not options of this one.
           {"bench scaling --quick --trials 3 --out " + out, "--trials"},
           {"bench observability --quick --start-stride 2 --out " + out, "--start-stride"},
           {"bench scaling --quick --observability-trials 5 --out " + out, "--observability-trials"},
           {"bench comparison --quick --observability-trials 5 --out " + out, "--observability-trials"},
           {"bench scaling --quick --planners bogus --report " + shell_quote((dir_ / "newdir" / "r.md").string()) +
                " --out " + out,
            "bogus"},
       }) {
    expect_error(c.args, c.expected);
  }
  expect_directory_holds_only({"tracks.txt"});  // no output folder, no report folder
  // A cell's output that cannot be written is bad input (exit 2), not an internal error.
  fs::create_directories(dir_ / "out" / "scaling" / "n_10" / "dc.json");
  const RunResult r = run("bench scaling --quick --planners dc --no-report --out " + out);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("cannot write '"), std::string::npos) << r.err;
  // The report's figures folder taken by a file.
  fs::remove_all(dir_ / "out");
  fs::create_directories(dir_ / "b");
  testkit::write_file(dir_ / "b" / "figs", "x");
  expect_error("bench scaling --quick --planners dc --out " + shell_quote((dir_ / "b").string()) + " --report " +
                   shell_quote((dir_ / "b" / "figs.md").string()),
               "which is a file");
}

TEST_F(CliEdges, NamesThatAreNotUtf8OrHoldLineBreaksStayOneLineAndValidText) {
  // A Latin-1 file name: the data set's name in the JSON summary becomes valid UTF-8.
  const fs::path latin1 = dir_ / "cr\xff.txt";
  fs::copy_file(dir_ / "tracks.txt", latin1);
  const RunResult r = run("sim --data " + shell_quote(latin1.string()) + " --format txt --trials 1");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"dataset\": \"cr\xEF\xBF\xBD\""), std::string::npos) << r.out.substr(0, 200);
  // U+2028 and U+0085 in a message are line breaks to some readers: they become spaces.
  const RunResult e = run("plan " + shell_quote("x\u2028y\u0085z"));
  EXPECT_EQ(e.exit_code, 2);
  EXPECT_EQ(e.err.find("\u2028"), std::string::npos);
  EXPECT_EQ(e.err.find("\u0085"), std::string::npos);
  EXPECT_EQ(std::count(e.err.begin(), e.err.end(), '\n'), 1) << e.err;
}

}  // namespace
}  // namespace dynchan

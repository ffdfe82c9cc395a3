// SPDX-License-Identifier: MIT
// `dynchan bench` and `dynchan replay` from the outside: outputs, resuming, shards merged into one
// run, and bad input.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include "cli/cli_fixture.hpp"
#include "dynchan/bench/cell_files.hpp"
#include "dynchan/bench/experiments.hpp"
#include "dynchan/bench/merge.hpp"
#include "dynchan/planners/registry.hpp"

namespace dynchan {
namespace {

using namespace dynchan::testkit;
using nlohmann::json;

std::string data_dir() { return dataset_dir(); }

// A tiny configuration: the quick subset with 4 trials per data set.
std::string tiny(const fs::path& out) {
  return "paper --quick --trials 4 --data-dir " + shell_quote(data_dir()) + " --jobs 2 --no-report --out " +
         shell_quote(out.string());
}

std::vector<fs::path> files_under(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(fs::relative(e.path(), dir));
  std::sort(out.begin(), out.end());
  return out;
}

class BenchCli : public CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    if (!IsSkipped() && !fs::exists(fs::path(data_dir()) / "ucy_zara01")) GTEST_SKIP() << "no data sets under " << data_dir();
  }
};

TEST_F(BenchCli, QuickRunWritesEveryCellManifestAndAggregate) {
  const fs::path out = dir_ / "bench";
  const RunResult r = run("bench " + tiny(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json manifest = json::parse(read_file(out / "manifest.json"));
  const std::size_t comparison = bench::ComparisonConfig{}.planners.size();  // with the oracle
  const std::size_t observability = bench::ObservabilityConfig{}.planners.size();
  ASSERT_EQ(manifest["cells"].size(), 5 * comparison + 4 * observability + 3 * planners::planner_names().size())
      << manifest["cells"].dump();
  for (const json& c : manifest["cells"]) {
    const bench::Cell cell{c["experiment"], c["group"], c["planner"]};
    EXPECT_TRUE(fs::exists(out / cell.csv_path())) << cell.id();
    const json s = json::parse(read_file(out / cell.summary_path()));
    EXPECT_EQ(s["cell_params"], c["params"]) << cell.id();
    EXPECT_TRUE(s.contains("provenance")) << cell.id();
    if (cell.experiment == "comparison") {
      EXPECT_EQ(s["trials"], 4) << cell.id();
      EXPECT_EQ(s["prediction"], "cv") << cell.id();
      EXPECT_EQ(c["params"]["sim"]["prediction"], "cv") << "the prediction is a cell parameter: " << cell.id();
    }
  }
  for (const char* e : {"comparison", "observability", "scaling"}) {
    const json a = json::parse(read_file(out / (std::string(e) + ".json")));
    EXPECT_TRUE(a["complete"].get<bool>()) << e;
    EXPECT_EQ(a["experiment"], e);
    EXPECT_TRUE(a["provenance"].contains("compiler"));
  }
  EXPECT_NE(manifest["command"].get<std::string>().find("dynchan bench paper --quick --trials 4"), std::string::npos);
}

TEST_F(BenchCli, ARerunSkipsCompleteCellsAndRedoesOnlyWhatIsMissing) {
  const fs::path out = dir_ / "bench";
  ASSERT_EQ(run("bench " + tiny(out)).exit_code, 0);
  const fs::path victim = out / "comparison" / "ucy_zara01" / "gvo.json";
  const std::string before = read_file(out / "comparison" / "eth_univ" / "dc.json");
  fs::remove(victim);
  const RunResult r = run("bench " + tiny(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("comparison/eth_univ/dc: complete, skipped"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("ucy_zara01/gvo: complete"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1 cell(s) run"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(victim));
  EXPECT_EQ(read_file(out / "comparison" / "eth_univ" / "dc.json"), before) << "a complete cell is not rewritten";
}

TEST_F(BenchCli, ShardsOneAndTwoOfTwoMergeIntoTheFullRunTimingExcepted) {
  const fs::path full = dir_ / "full", a = dir_ / "a", b = dir_ / "b", merged = dir_ / "merged";
  ASSERT_EQ(run("bench " + tiny(full)).exit_code, 0);
  const RunResult ra = run("bench " + tiny(a) + " --shard 1/2");
  const RunResult rb = run("bench " + tiny(b) + " --shard 2/2");
  ASSERT_EQ(ra.exit_code, 0) << ra.err;
  ASSERT_EQ(rb.exit_code, 0) << rb.err;
  EXPECT_FALSE(json::parse(read_file(a / "comparison.json"))["complete"].get<bool>()) << "a shard alone is incomplete";
  const RunResult rm = run("bench merge " + shell_quote(a.string()) + " " + shell_quote(b.string()) + " --no-report --out " +
                           shell_quote(merged.string()));
  ASSERT_EQ(rm.exit_code, 0) << rm.err;
  const auto files = files_under(full);
  ASSERT_EQ(files_under(merged), files);
  for (const fs::path& f : files) {
    SCOPED_TRACE(f.string());
    const std::string x = read_file(full / f), y = read_file(merged / f);
    if (f.extension() == ".csv") {
      EXPECT_EQ(bench::csv_without_timing(x), bench::csv_without_timing(y));
    } else {
      EXPECT_EQ(bench::without_timing(json::parse(x)), bench::without_timing(json::parse(y)));
    }
  }
}

TEST_F(BenchCli, ReportHasTablesClaimsAndFiguresWhenMatplotlibIsThere) {
  const fs::path out = dir_ / "bench";
  const fs::path report = dir_ / "doc" / "results.md";
  const RunResult r = run("bench scaling --quick --planners dc,gvo --out " + shell_quote(out.string()) + " --report " +
                          shell_quote(report.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string md = read_file(report);
  EXPECT_NE(md.find("## 3. Scaling"), std::string::npos) << md;
  EXPECT_NE(md.find("## The paper's claims"), std::string::npos);
  EXPECT_NE(md.find("dynchan bench scaling --quick --planners dc,gvo"), std::string::npos);
  if (std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") == 0) {
    EXPECT_TRUE(fs::exists(dir_ / "doc" / "results" / "scaling.png")) << r.err;
    EXPECT_TRUE(fs::exists(dir_ / "doc" / "results" / "scaling.svg")) << r.err;
    EXPECT_NE(md.find("(results/scaling.png)"), std::string::npos);
    const std::string check = "/usr/bin/python3 " + shell_quote(source_dir_ + "/scripts/plot_results.py") + " " +
                              shell_quote(out.string()) + " --check >/dev/null";
    EXPECT_EQ(std::system(check.c_str()), 0) << "the output checker accepts a good folder";
    fs::remove(out / "scaling" / "n_10" / "dc.csv");
    EXPECT_NE(std::system(check.c_str()), 0) << "and refuses one with a missing cell";
  }
}

TEST_F(BenchCli, ThePlottingScriptDiesWithTheBenchAndMayNeitherFailNorHangUnnoticed) {
  const fs::path out = dir_ / "bench";
  ASSERT_EQ(run("bench scaling --quick --planners dc --no-report --out " + shell_quote(out.string())).exit_code, 0);
  const auto script = [&](const std::string& name, const std::string& body) {
    write_file(dir_ / name, body);
    return " --python /bin/sh --plot-script " + shell_quote((dir_ / name).string());
  };
  const std::string report = "bench report --out " + shell_quote(out.string());
  // A failing script: exit 1, naming the script and its status; no report.
  RunResult r = run(report + script("fail.sh", "exit 3\n"));
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("fail.sh' failed (exit status 3)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "results.md"));
  // A hanging one is killed at its time limit.
  r = run(report + script("hang.sh", "sleep 50\n") + " --plot-time-limit-s 1");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("hang.sh' failed (no end within its time limit of 1 s: killed)"), std::string::npos) << r.err;
  // Killed or terminated while the script runs, the bench takes the script with it: nothing is
  // written into the output folder afterwards.
  const std::string late = script("late.sh", "touch \"$1/started\"; sleep 2; touch \"$1/late\"\n");
  for (const int sig : {SIGKILL, SIGTERM}) {
    fs::remove(out / "started");
    const fs::path pid_file = dir_ / "pid";
    const std::string cmd = "( exec " + shell_quote(exe_) + " " + report + late + " ) >/dev/null 2>&1 & echo $! > " +
                            shell_quote(pid_file.string());
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    for (int i = 0; i < 500 && !fs::exists(out / "started"); ++i) ::usleep(20000);
    ASSERT_TRUE(fs::exists(out / "started")) << "the plotting script never started";
    const pid_t pid = std::stoi(read_file(pid_file));
    ASSERT_EQ(::kill(pid, sig), 0);
    ::sleep(3);
    EXPECT_FALSE(fs::exists(out / "late")) << "the plotting script outlived the bench killed by signal " << sig;
  }
}

TEST(BenchChecksum, IsFnv1a64AsTheCheckScriptComputesIt) {
  EXPECT_EQ(bench::fnv1a64_hex(""), "cbf29ce484222325");
  EXPECT_EQ(bench::fnv1a64_hex("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(bench::csv_record("a"), (json{{"bytes", 1}, {"fnv1a64", "af63dc4c8601ec8c"}}));
}

TEST_F(BenchCli, ACellWhoseFilesDoNotMatchItsSummaryIsRunAgainAndTheCheckNamesEveryBadFile) {
  const fs::path out = dir_ / "bench";
  const std::string bench = "bench scaling --quick --planners dc --no-report --out " + shell_quote(out.string());
  ASSERT_EQ(run(bench).exit_code, 0);
  const std::string check = "/usr/bin/python3 " + shell_quote(source_dir_ + "/scripts/plot_results.py") + " " +
                            shell_quote(out.string()) + " --check > " + shell_quote((dir_ / "check.txt").string()) + " 2>&1";
  ASSERT_EQ(std::system(check.c_str()), 0) << read_file(dir_ / "check.txt");
  std::vector<fs::path> csvs;
  for (const fs::path& f : files_under(out))
    if (f.extension() == ".csv") csvs.push_back(out / f);
  ASSERT_GE(csvs.size(), 3u);
  const std::string whole = read_file(csvs[0]);
  write_file(csvs[0], whole.substr(0, whole.size() / 2));                // truncated
  write_file(csvs[1], "n,scene\n\xff\xfe not, a, cell\n");              // garbage
  fs::path summary2 = csvs[2];
  write_file(summary2.replace_extension(".json"), "{\"cell_params\": ");  // a summary cut short
  EXPECT_NE(std::system(check.c_str()), 0);
  const std::string report = read_file(dir_ / "check.txt");
  EXPECT_EQ(report.find("Traceback"), std::string::npos) << report;
  for (const fs::path& bad : {csvs[0], csvs[1], summary2}) EXPECT_NE(report.find(bad.string()), std::string::npos) << bad << "\n" << report;
  // The rerun redoes exactly those three cells, and the folder checks out again.
  const RunResult r = run(bench);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::size_t skipped = 0, pos = 0;
  while ((pos = r.err.find("complete, skipped", pos)) != std::string::npos) ++skipped, ++pos;
  EXPECT_EQ(skipped, csvs.size() - 3) << r.err;
  EXPECT_EQ(read_file(csvs[0]).substr(0, 40), whole.substr(0, 40));
  EXPECT_EQ(std::system(check.c_str()), 0) << read_file(dir_ / "check.txt");
}

TEST_F(CliTest, BenchRejectsBadArgumentsWithExitCodeTwo) {
  const std::string out = " --out " + shell_quote((dir_ / "o").string());
  for (const std::string args : {"bench scaling --shard 3/2", "bench scaling --shard x", "bench scaling --planners nope",
                                 "bench scaling --jobs 0", "bench comparison --data-dir /nonexistent/dir",
                                 "bench comparison --trials 0", "bench merge --out x", "bench", "bench report --out /nonexistent",
                                 "bench observability --prediction psychic"}) {
    const RunResult r = run(args + (args.find("--out") == std::string::npos ? out : ""));
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find("dynchan: error:"), std::string::npos) << args << ": " << r.err;
  }
}

TEST_F(CliTest, ReplayWritesASelfContainedEpisodeViewer) {
  const fs::path html = dir_ / "episode.html";
  const fs::path data = dir_ / "episode.json";
  const RunResult r = run("replay --synthetic --seed 4 --trial 1 --sensor-range-m 10 -o " + shell_quote(html.string()) +
                          " --json " + shell_quote(data.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string page = read_file(html);
  EXPECT_NE(page.find("<canvas"), std::string::npos);
  EXPECT_EQ(page.find("https://"), std::string::npos);
  const json e = json::parse(read_file(data));
  EXPECT_EQ(e["crowd"], "synthetic");
  EXPECT_EQ(e["trial"], 1);
  EXPECT_EQ(e["seed"], 5);  // trial K of seed S uses crowd seed S + K
  EXPECT_EQ(e["sensor_range_m"], 10.0);
  EXPECT_GT(e["frames"].size(), 1u);
}

TEST_F(BenchCli, ReplayOfADataSetTrialWithABaseline) {
  const fs::path html = dir_ / "zara.html";
  const RunResult r = run("replay --data ucy_zara01 --data-dir " + shell_quote(data_dir()) + " --trial 2 --planner gvo -o " +
                          shell_quote(html.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("ucy_zara01 trial 2 with gvo"), std::string::npos) << r.err;
  EXPECT_NE(read_file(html).find("\"planner\":\"gvo\""), std::string::npos);
  const RunResult bad = run("replay --data ucy_zara01 --data-dir " + shell_quote(data_dir()) + " --trial 99999 -o x.html");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--trial must be in"), std::string::npos) << bad.err;
  EXPECT_EQ(run("replay -o x.html").exit_code, 2);
  EXPECT_EQ(run("replay --synthetic --planner nope -o x.html").exit_code, 2);
}

}  // namespace
}  // namespace dynchan

// SPDX-License-Identifier: MIT
// The episode viewer in headless Chromium: the page loads without console errors, moving the
// slider changes the scene, and a screenshot is not blank. Skipped when chromium is not installed
// (scripts/setup.sh installs it); the HTML structure is tested in tests/bench/test_episode.cpp.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_fixture.hpp"

namespace dynchan {
namespace {

using namespace dynchan::testkit;
using nlohmann::json;

std::string chromium() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (fs::exists(p)) return p;
  return {};
}

class ReplayBrowser : public CliTest {
 protected:
  void SetUp() override {
    CliTest::SetUp();
    if (IsSkipped()) return;
    browser_ = chromium();
    if (browser_.empty()) GTEST_SKIP() << "chromium is not installed (scripts/setup.sh installs it)";
  }

  // Runs headless Chromium on `url` with extra flags; returns its stdout, stderr in `err`.
  std::string browse(const std::string& flags, const std::string& url, std::string* err) {
    const fs::path profile = dir_ / ("profile" + std::to_string(runs_++));
    fs::create_directories(profile);
    const fs::path out = dir_ / "browser.out", log = dir_ / "browser.err";
    const std::string cmd = "timeout 120 " + shell_quote(browser_) +
                            " --headless --no-sandbox --disable-gpu --disable-background-networking"
                            " --disable-component-update --disable-sync --no-first-run --enable-logging=stderr --v=0"
                            " --user-data-dir=" + shell_quote(profile.string()) + " " + flags + " " + shell_quote(url) +
                            " >" + shell_quote(out.string()) + " 2>" + shell_quote(log.string());
    const int status = std::system(cmd.c_str());
    EXPECT_EQ(status, 0) << cmd << "\n" << read_file(log);
    if (err) *err = read_file(log);
    return read_file(out);
  }

  std::string browser_;
  int runs_ = 0;
};

TEST_F(ReplayBrowser, ThePageLoadsWithoutErrorsAndTheSliderChangesTheScene) {
  const fs::path html = dir_ / "episode.html";
  const RunResult r = run("replay --synthetic --seed 2 --sensor-range-m 12 -o " + shell_quote(html.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string err;
  const std::string dom = browse("--virtual-time-budget=5000 --dump-dom", "file://" + html.string() + "#selftest", &err);
  const std::string open = "<pre id=\"selftest\">";
  const auto a = dom.find(open);
  ASSERT_NE(a, std::string::npos) << "the self-test did not run:\n" << dom.substr(0, 2000) << "\n" << err;
  const auto b = dom.find("</pre>", a);
  const json st = json::parse(dom.substr(a + open.size(), b - a - open.size()));
  EXPECT_TRUE(st["errors"].empty()) << st.dump();
  EXPECT_GT(st["frames"].get<int>(), 1);
  EXPECT_EQ(st["shown"].get<int>(), st["frames"].get<int>() / 2) << "the slider moved the animation";
  EXPECT_GT(st["pixels_first"].get<int>(), 2000) << "the first frame draws something";
  EXPECT_NE(st["signature_first"], st["signature_moved"]) << "moving the slider changes the scene";
  EXPECT_EQ(err.find("Uncaught"), std::string::npos) << err;
  EXPECT_EQ(err.find(":ERROR:CONSOLE"), std::string::npos) << err;
}

TEST_F(ReplayBrowser, AScreenshotOfTheViewerIsNotBlank) {
  const fs::path html = dir_ / "episode.html";
  ASSERT_EQ(run("replay --synthetic --seed 3 -o " + shell_quote(html.string())).exit_code, 0);
  const fs::path png = dir_ / "shot.png";
  browse("--virtual-time-budget=3000 --window-size=1000,800 --screenshot=" + shell_quote(png.string()), "file://" + html.string(),
         nullptr);
  ASSERT_TRUE(fs::exists(png));
  const std::string bytes = read_file(png);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  // Count the distinct colours with matplotlib's PNG reader when Debian's python3-matplotlib is there.
  if (std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") == 0) {
    const fs::path count = dir_ / "colours.txt";
    const std::string cmd = "/usr/bin/python3 -c \"import sys, matplotlib.image as m; a = m.imread(sys.argv[1]); "
                            "print(len({tuple(p) for p in a.reshape(-1, a.shape[2])[::7].tolist()}))\" " +
                            shell_quote(png.string()) + " > " + shell_quote(count.string());
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    EXPECT_GT(std::stoi(read_file(count)), 20) << "a blank page has a handful of colours";
  } else {
    EXPECT_GT(bytes.size(), 20000u) << "a blank 1000x800 PNG compresses to a few kB";
  }
}

}  // namespace
}  // namespace dynchan

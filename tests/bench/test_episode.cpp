// SPDX-License-Identifier: MIT
// Recording an episode and the HTML viewer's structure (the browser test is tests/replay/).
#include <gtest/gtest.h>

#include "dynchan/bench/episode.hpp"
#include "dynchan/planners/dc_planner.hpp"
#include "dynchan/planners/registry.hpp"
#include "testkit/testkit.hpp"

namespace dynchan::bench {
namespace {

using nlohmann::json;

struct Recorded {
  sim::TrialSpec spec;
  sim::SimConfig config;
  Episode episode;
};

Recorded record_synthetic(const std::string& planner, std::uint64_t seed, double sensor_range_m) {
  sim::SyntheticCrowdConfig cc;
  cc.duration_s = 30.0 + 60.0 + 1.0;
  Recorded r;
  r.spec = sim::synthetic_schedule(cc, 1, seed, 30.0, 60.0).front();
  r.config.sensor_range_m = sensor_range_m;
  const sim::SyntheticCrowdSource crowd(cc, r.spec.seed);
  const auto p = planners::make_planner(planner);
  r.episode = record_episode(crowd, *p, r.spec, r.config);
  return r;
}

TEST(Episode, RecordsEveryCycleWithTheChannelOfTheDynamicChannelPlanner) {
  const std::uint64_t seed = testkit::test_seed(3);
  const Recorded r = record_synthetic("dc", seed, 8.0);
  const Episode& e = r.episode;
  SCOPED_TRACE("synthetic crowd seed " + std::to_string(r.spec.seed));
  ASSERT_EQ(static_cast<int>(e.frames.size()), e.result.cycles);
  ASSERT_GT(e.frames.size(), 1u);
  EXPECT_EQ(e.planner, "dc");
  int with_channel = 0;
  int with_motion = 0;
  for (const EpisodeFrame& f : e.frames) {
    ASSERT_EQ(f.sensed.size(), f.pedestrians.size());
    for (std::size_t i = 0; i < f.pedestrians.size(); ++i)
      EXPECT_EQ(f.sensed[i], distance(f.pedestrians[i].position, f.robot.position) <= 8.0) << "t = " << f.time_s;
    if (f.status == "ok" || f.status == "motion") {
      EXPECT_FALSE(f.channel.empty()) << "t = " << f.time_s;
      EXPECT_GE(f.path.size(), 2u) << "t = " << f.time_s;
      for (const EpisodeGate& g : f.gates) EXPECT_TRUE(g.feasible) << "a found channel crosses only open gates, t = " << f.time_s;
      ++with_channel;
    }
    if (f.status == "motion") {
      ASSERT_GE(f.motion.size(), 2u) << "t = " << f.time_s;
      EXPECT_EQ(f.motion.front(), f.robot.position) << "the car's motion starts where it is, t = " << f.time_s;
      EXPECT_LE(f.motion.size(), 41u) << "4 s every 0.1 s, t = " << f.time_s;
      ++with_motion;
    } else {
      EXPECT_TRUE(f.motion.empty()) << "t = " << f.time_s;
    }
  }
  EXPECT_GT(with_channel, 0);
  EXPECT_GT(with_motion, 0) << "dc drives its motion search's sequences";
  EXPECT_NEAR(e.frames[1].time_s - e.frames[0].time_s, 1.0 / r.config.control_hz, 1e-9);
}

TEST(Episode, RecordsThePathOfAPlannerWithoutChannels) {
  const Recorded r = record_synthetic("gvo", testkit::test_seed(3), std::numeric_limits<double>::infinity());
  ASSERT_FALSE(r.episode.frames.empty());
  for (const EpisodeFrame& f : r.episode.frames) {
    EXPECT_TRUE(f.channel.empty());
    EXPECT_TRUE(f.gates.empty());
  }
}

// The JSON between <script type="application/json" id="episode-data"> and </script>.
std::string embedded_data(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"episode-data\">";
  const auto a = html.find(open);
  if (a == std::string::npos) return {};
  const auto b = html.find("</script>", a);
  return html.substr(a + open.size(), b - a - open.size());
}

TEST(EpisodeHtml, IsOneSelfContainedPageWithCanvasControlsAndTheEpisodeData) {
  const Recorded r = record_synthetic("dc", testkit::test_seed(3), std::numeric_limits<double>::infinity());
  const std::string html = episode_html(r.episode);
  for (const char* s : {"<!DOCTYPE html>", "<canvas id=\"view\"", "id=\"play\"", "type=\"range\"", "id=\"slider\"",
                        "requestAnimationFrame", "#selftest", "</html>"})
    EXPECT_NE(html.find(s), std::string::npos) << s;
  for (const char* s : {"http://", "https://", " src=", "<link", "@import", "@DATA@", "@TITLE@"})
    EXPECT_EQ(html.find(s), std::string::npos) << "not self-contained or not filled in: " << s;
  const json data = json::parse(embedded_data(html));
  EXPECT_EQ(data, episode_json(r.episode));
  EXPECT_EQ(data["frames"].size(), r.episode.frames.size());
  EXPECT_EQ(data["outcome"], std::string(sim::to_string(r.episode.result.outcome)));
  EXPECT_TRUE(data["sensor_range_m"].is_null());
}

TEST(EpisodeHtml, TextThatCouldCloseTheScriptIsEscaped) {
  Episode e;
  e.crowd = "</script><b>evil</b>";
  e.planner = "dc";
  e.workspace = {{0, 0}, {10, 10}};
  const std::string html = episode_html(e);
  EXPECT_EQ(html.find("</script><b>"), std::string::npos);
  EXPECT_EQ(json::parse(embedded_data(html))["crowd"], e.crowd);
  EXPECT_NE(html.find("&lt;/script&gt;"), std::string::npos) << "the title is escaped";
  // "<!--<script" inside the data block would put the HTML parser in a state where the block
  // swallows the viewer's code: no '<' at all inside the block.
  e.crowd = "we<!--<script>ird";
  const std::string again = episode_html(e);
  EXPECT_EQ(embedded_data(again).find('<'), std::string::npos);
  EXPECT_EQ(json::parse(embedded_data(again))["crowd"], e.crowd);
}

}  // namespace
}  // namespace dynchan::bench

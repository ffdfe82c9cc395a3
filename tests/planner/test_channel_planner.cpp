// SPDX-License-Identifier: MIT
// ChannelPlanner keeps its working memory between calls: its results must equal plan()'s, call
// after call, whatever came before (other sizes, no_path, invalid scenes).
#include <gtest/gtest.h>

#include <stdexcept>

#include "dynchan/planner/plan.hpp"
#include "dynchan/scenes/random_scene.hpp"
#include "testkit/testkit.hpp"

namespace dynchan {
namespace {

// Bit-for-bit equality of everything but the timings.
void expect_same(const PlanResult& a, const PlanResult& b, const std::string& context) {
  SCOPED_TRACE(context);
  ASSERT_EQ(a.status, b.status);
  EXPECT_EQ(a.reason, b.reason);
  EXPECT_EQ(a.expansions, b.expansions);
  EXPECT_EQ(a.channel, b.channel);
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  for (std::size_t i = 0; i < a.vertices.size(); ++i) {
    EXPECT_EQ(a.vertices[i].id, b.vertices[i].id);
    EXPECT_EQ(a.vertices[i].position, b.vertices[i].position);
  }
  ASSERT_EQ(a.gates.size(), b.gates.size());
  for (std::size_t i = 0; i < a.gates.size(); ++i) {
    EXPECT_EQ(a.gates[i].a, b.gates[i].a);
    EXPECT_EQ(a.gates[i].b, b.gates[i].b);
    EXPECT_EQ(a.gates[i].point, b.gates[i].point);
    EXPECT_EQ(a.gates[i].eta_s, b.gates[i].eta_s);
    EXPECT_EQ(a.gates[i].feasible.intervals, b.gates[i].feasible.intervals);
    EXPECT_EQ(a.gates[i].checked, b.gates[i].checked);
  }
  ASSERT_EQ(a.circles.size(), b.circles.size());
  for (std::size_t i = 0; i < a.circles.size(); ++i) {
    EXPECT_EQ(a.circles[i].center, b.circles[i].center);
    EXPECT_EQ(a.circles[i].radius, b.circles[i].radius);
  }
  EXPECT_EQ(a.path.points, b.path.points);
  EXPECT_EQ(a.path.times_s, b.path.times_s);
  EXPECT_EQ(a.path.length_m, b.path.length_m);
  EXPECT_EQ(a.path.duration_s, b.path.duration_s);
  ASSERT_EQ(a.local_free_circle.has_value(), b.local_free_circle.has_value());
  if (a.local_free_circle) {
    EXPECT_EQ(a.local_free_circle->center, b.local_free_circle->center);
    EXPECT_EQ(a.local_free_circle->radius, b.local_free_circle->radius);
  }
}

// A goal inside a ring of standing pedestrians: no channel.
Scene ringed_goal() {
  Scene s;
  s.robot.position = {-10, 0};
  s.goal = {0, 0};
  for (int k = 0; k < 8; ++k) {
    const double a = 2.0 * M_PI * k / 8.0;
    s.pedestrians.push_back({PedId{k}, {1.5 * std::cos(a), 1.5 * std::sin(a)}, {}});
  }
  return s;
}

TEST(ChannelPlanner, EqualsPlanCallAfterCallOnCrowdsOfChangingSize) {
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(200);
  testkit::Random rng(seed);
  ChannelPlanner planner;
  PlanResult reused;
  int no_path = 0;
  int rejected = 0;
  for (int k = 0; k < count; ++k) {
    Scene scene;
    const int what = rng.integer(0, 9);
    if (what == 0) {
      scene = ringed_goal();
    } else {
      CrowdSpec spec;
      spec.pedestrians = rng.integer(0, 300);
      spec.workspace = what != 1;
      scene = random_crowd(spec, seed + static_cast<std::uint64_t>(k));
    }
    const std::string context = "case " + std::to_string(k) + " seed " + std::to_string(seed) + ": " +
                                testkit::describe(scene);
    if (what == 2 && !scene.pedestrians.empty()) {
      // An invalid scene throws and leaves the previous result and the planner usable.
      Scene bad = scene;
      bad.pedestrians.back().id = bad.pedestrians.front().id;
      if (bad.pedestrians.size() > 1) {
        const PlanResult before = reused;
        EXPECT_THROW(planner.plan(bad, reused), std::invalid_argument) << context;
        expect_same(reused, before, context + " (result kept after an invalid scene)");
        ++rejected;
      }
    }
    planner.plan(scene, reused);
    const PlanResult fresh = plan(scene);
    expect_same(reused, fresh, context);
    no_path += fresh.status == PlanStatus::no_path;
    if (testing::Test::HasFailure()) return;
  }
  EXPECT_GT(no_path, 0) << "the sequence mixes no_path results in";
  EXPECT_GT(rejected, 0) << "the sequence mixes invalid scenes in";
}

TEST(ChannelPlanner, RejectsAnInvalidConfigAtConstruction) {
  PlannerConfig config;
  config.v_max = -1.0;
  EXPECT_THROW(ChannelPlanner{config}, std::invalid_argument);
}

}  // namespace
}  // namespace dynchan

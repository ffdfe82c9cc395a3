// SPDX-License-Identifier: MIT
// The time-consistent channel (PlannerConfig::passing_rounds): each pedestrian's circle sits where
// the pedestrian will be when the timed path passes it, checked against a brute-force search for
// that time along the path.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "dynchan/planner/plan.hpp"
#include "dynchan/scenes/random_scene.hpp"
#include "testkit/testkit.hpp"

namespace dynchan {
namespace {

// The time in [0, min(horizon, end)] at which the robot on the timed polyline (points, times) is
// closest to a pedestrian at p + v t, by dense sampling.
double brute_force_passing_s(const std::vector<Vec2>& points, const std::vector<double>& times, Vec2 p, Vec2 v,
                             double horizon_s) {
  constexpr double kStepS = 1e-4;
  double best_t = 0.0;
  double best_d = std::numeric_limits<double>::infinity();
  std::size_t i = 0;
  for (double t = times.front(); t <= std::min(times.back(), horizon_s); t += kStepS) {
    while (i + 2 < times.size() && times[i + 1] < t) ++i;
    const double span = times[i + 1] - times[i];
    const Vec2 at = lerp(points[i], points[i + 1], span > 0.0 ? std::clamp((t - times[i]) / span, 0.0, 1.0) : 0.0);
    const double d = distance(at, p + v * t);
    if (d < best_d) {
      best_d = d;
      best_t = t;
    }
  }
  return best_t;
}

Scene moving_crowd(std::uint64_t seed, int k) {
  CrowdSpec spec;
  spec.pedestrians = 5 + k % 30;
  spec.density_per_m2 = 0.03 + 0.02 * (k % 4);
  return random_crowd(spec, seed + 7919u * static_cast<std::uint64_t>(k));
}

const Pedestrian* pedestrian_with(const Scene& scene, PedId id) {
  for (const Pedestrian& p : scene.pedestrians) {
    if (p.id == id) return &p;
  }
  return nullptr;
}

PlannerConfig with_rounds(int rounds) {
  PlannerConfig config;
  config.passing_rounds = rounds;
  return config;
}

TEST(PassingRounds, PlaceEachCircleWhereItsPedestrianIsWhenTheGivenTimingPassesIt) {
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(150);
  const PlannerConfig config = with_rounds(1);
  int checked = 0, fell_back = 0;
  for (int k = 0; k < count; ++k) {
    const Scene scene = moving_crowd(seed, k);
    // The timing: the straight line to the goal at 1 m/s.
    const double length = distance(scene.robot.position, scene.goal);
    std::vector<Vec2> points;
    std::vector<double> times;
    for (int j = 0; j <= 20; ++j) {
      points.push_back(lerp(scene.robot.position, scene.goal, j / 20.0));
      times.push_back(length * j / 20.0);
    }
    ChannelPlanner planner(config);
    planner.set_passing_timing(points, times);
    const PlanResult r = planner.plan(scene);
    if (r.status != PlanStatus::ok) continue;
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(k) + ": " + testkit::describe(scene));
    // No path through the moved circles: the paper's, at the present positions.
    const bool fallback = r.passing_rounds == 0;
    fell_back += fallback ? 1 : 0;
    bool moved = false;
    for (std::size_t v = 0; v < r.circles.size(); ++v) {
      const Circle& c = r.circles[v];
      const Pedestrian* p = pedestrian_with(scene, r.vertices[v].id);
      if (c.radius <= 0.0 || p == nullptr) continue;
      const double t =
          fallback ? 0.0 : brute_force_passing_s(points, times, p->position, p->velocity, config.horizon_s);
      // Sampling finds the time to 1e-4 s; at walking speeds that is well under a millimetre.
      EXPECT_LE(distance(c.center, p->position + p->velocity * t), 1e-3)
          << "pedestrian " << p->id.value << ": circle at (" << c.center.x << ", " << c.center.y << "), passed at "
          << t << " s";
      moved |= t > 0.0 && norm(p->velocity) > 0.0;
    }
    // The path keeps every circle where it was placed.
    for (std::size_t v = 0; v < r.circles.size(); ++v) {
      for (const Vec2& q : r.path.points) ASSERT_GE(distance(q, r.circles[v].center), r.circles[v].radius - 1e-6);
    }
    checked += moved ? 1 : 0;
    if (HasFatalFailure()) return;
  }
  // The channel is the one found among the present positions: circles moved far along their
  // walkers' lines can close it (a walker crossing a gate's other end), and then the paper's
  // circles stand. Here that is about half of the crowds with a channel.
  EXPECT_GT(checked, count / 5) << "fell back in " << fell_back << " of " << count;
}

TEST(PassingRounds, ConvergeOnThePathsOwnTimingOrStopAtTheirCount) {
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(150);
  const PlannerConfig config = with_rounds(10);
  int converged = 0, planned = 0;
  for (int k = 0; k < count; ++k) {
    const Scene scene = moving_crowd(seed, k);
    const PlanResult r = plan(scene, config);
    if (r.status != PlanStatus::ok) continue;
    ++planned;
    SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(k) + ": " + testkit::describe(scene));
    // Every circle of a pedestrian lies on its line of motion, at a time within the horizon.
    double worst = 0.0;
    for (std::size_t v = 0; v < r.circles.size(); ++v) {
      const Circle& c = r.circles[v];
      const Pedestrian* p = pedestrian_with(scene, r.vertices[v].id);
      if (c.radius <= 0.0 || p == nullptr || norm(p->velocity) == 0.0) continue;
      const Vec2 off = c.center - p->position;
      const double t = dot(off, p->velocity) / norm_sq(p->velocity);
      EXPECT_LE(distance(off, p->velocity * t), 1e-9 * (1.0 + norm(off)));
      EXPECT_GE(t, -1e-12);
      EXPECT_LE(t, config.horizon_s + 1e-9);
      const double t_path = brute_force_passing_s(r.path.points, r.path.times_s, p->position, p->velocity,
                                                  config.horizon_s);
      worst = std::max(worst, std::abs(t - t_path));
    }
    EXPECT_LE(r.passing_rounds, config.passing_rounds);
    if (r.passing_converged) {
      ++converged;
      // The last round's circles were placed at the times of its own path.
      EXPECT_LE(worst, kPassingTimeToleranceS + 1e-3);
    }
  }
  ASSERT_GT(planned, count / 3);
  // A round can flip the path to another side of a pedestrian, and the next back, or close the
  // channel: those stop at the count or fall back; the others reach their fixed point.
  EXPECT_GT(converged, planned / 5) << converged << " of " << planned;
}

TEST(PassingRounds, OffPlanAsThePaperAndAGivenTimingChangesNothing) {
  const Scene scene = moving_crowd(testkit::test_seed(), 3);
  const PlanResult paper = plan(scene);
  ChannelPlanner planner;  // passing_rounds 0
  planner.set_passing_timing(std::vector<Vec2>{scene.robot.position, scene.goal}, std::vector<double>{0.0, 10.0});
  const PlanResult r = planner.plan(scene);
  ASSERT_EQ(r.status, paper.status);
  EXPECT_EQ(r.path.points, paper.path.points);
  ASSERT_EQ(r.circles.size(), paper.circles.size());
  for (std::size_t i = 0; i < r.circles.size(); ++i) EXPECT_EQ(r.circles[i].center, paper.circles[i].center);
}

TEST(PassingRounds, RefuseATimingThatIsNotOneTimePerPointFiniteAndAscending) {
  ChannelPlanner planner;
  const std::vector<Vec2> two{{0, 0}, {1, 0}};
  EXPECT_THROW(planner.set_passing_timing(two, std::vector<double>{0.0}), std::invalid_argument);
  EXPECT_THROW(planner.set_passing_timing(two, std::vector<double>{1.0, 0.5}), std::invalid_argument);
  EXPECT_THROW(planner.set_passing_timing(two, std::vector<double>{0.0, NAN}), std::invalid_argument);
  EXPECT_THROW(planner.set_passing_timing(std::vector<Vec2>{{0, 0}, {NAN, 0}}, std::vector<double>{0.0, 1.0}),
               std::invalid_argument);
  EXPECT_NO_THROW(planner.set_passing_timing({}, {}));
}

}  // namespace
}  // namespace dynchan

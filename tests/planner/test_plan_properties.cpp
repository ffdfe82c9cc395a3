// SPDX-License-Identifier: MIT
// Seeded property tests of plan() on random crowds (DYNCHAN_TEST_SEED, DYNCHAN_TEST_COUNT), each
// failure printing the scene as `dynchan plan` JSON.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "dynchan/planner/plan.hpp"
#include "testkit/reference_path.hpp"
#include "testkit/testkit.hpp"

namespace dynchan {
namespace {

const Vec2& vertex_position(const PlanResult& r, PedId id) {
  for (const ChannelVertex& v : r.vertices) {
    if (v.id == id) return v.position;
  }
  throw std::logic_error("no vertex with that id");
}

// Index along the path (fractional, over sample_path points) where the segment [a, b] is crossed
// first, or -1.
double first_crossing(const std::vector<Vec2>& pts, Vec2 a, Vec2 b) {
  for (std::size_t i = 1; i < pts.size(); ++i) {
    const Vec2 p = pts[i - 1], q = pts[i];
    const double d1 = cross(b - a, p - a), d2 = cross(b - a, q - a);
    const double d3 = cross(q - p, a - p), d4 = cross(q - p, b - p);
    if (((d1 <= 0 && d2 >= 0) || (d1 >= 0 && d2 <= 0)) && ((d3 <= 0 && d4 >= 0) || (d3 >= 0 && d4 <= 0)) &&
        !(d1 == 0 && d2 == 0)) {
      const double s = d1 / (d1 - d2);
      return static_cast<double>(i - 1) + (std::isfinite(s) ? s : 0.0);
    }
  }
  return -1.0;
}

// The crowd of case k of the property test below, for `seed`.
Scene property_crowd(std::uint64_t seed, int k) {
  CrowdSpec spec;
  spec.pedestrians = 3 + k % 80;
  spec.density_per_m2 = 0.03 + 0.02 * (k % 6);
  spec.speed_mps = k % 3 == 0 ? 0.0 : 1.3;
  spec.workspace = k % 4 != 0;
  return random_crowd(spec, seed + 104729u * static_cast<std::uint64_t>(k));
}

// Plans case k and checks every property of the path; counts it in `planned` when it has one.
void check_plan_properties(std::uint64_t seed, int k, int& planned) {
  const Scene scene = property_crowd(seed, k);
  const PlanResult r = plan(scene);
  SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(k) + ": " + testkit::describe(scene));
  if (!has_path(r.status)) {
    EXPECT_FALSE(r.reason.empty());
    EXPECT_TRUE(r.local_free_circle.has_value());
    // The funnel's work bound is for degenerate channels of thousands of gates, never these.
    EXPECT_EQ(r.reason.find("did not settle"), std::string::npos) << r.reason;
    return;
  }
  ++planned;
  const auto& pts = r.path.points;
  ASSERT_GE(pts.size(), 2u);
  EXPECT_LE(distance(pts.front(), scene.robot.position), 1e-9);
  EXPECT_LE(distance(pts.back(), scene.goal), 1e-9);
  ASSERT_EQ(pts.size(), r.path.times_s.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    ASSERT_TRUE(is_finite(pts[i]) && std::isfinite(r.path.times_s[i]));
    if (i > 0) {
      ASSERT_GE(r.path.times_s[i], r.path.times_s[i - 1]);
      ASSERT_LE(distance(pts[i], pts[i - 1]), PlannerConfig{}.sample_step_m + 1e-9);
    }
  }
  // A path that strays from its channel says so, and how; every other keeps to it.
  if (r.status == PlanStatus::stray_path) {
    EXPECT_FALSE(r.reason.empty());
    return;
  }
  // Every gate is crossed, in order.
  ASSERT_EQ(r.gates.size() + 1, r.channel.size());
  double last = -1.0;
  for (const GateCrossing& g : r.gates) {
    const double at = first_crossing(pts, vertex_position(r, g.a), vertex_position(r, g.b));
    ASSERT_GE(at, 0.0) << "gate " << g.a.value << "-" << g.b.value << " is not crossed";
    ASSERT_GE(at, last - 1e-9) << "gate " << g.a.value << "-" << g.b.value << " crossed out of order";
    last = at;
    if (g.checked) {
      EXPECT_TRUE(g.feasible.contains(g.eta_s));
    }
  }
  // Every gate end's circle is kept.
  for (std::size_t v = 0; v < r.circles.size(); ++v) {
    const Circle& c = r.circles[v];
    if (c.radius <= 0.0) continue;
    for (const Vec2& p : pts) {
      ASSERT_GE(distance(p, c.center), c.radius - 1e-6)
          << "circle of vertex " << r.vertices[v].id.value << " (centre " << c.center.x << ", " << c.center.y
          << ", radius " << c.radius << ") entered at (" << p.x << ", " << p.y << ") by " << c.radius - distance(p, c.center);
    }
  }
  EXPECT_NEAR(r.path.length_m, r.funnel.length_m, 1e-9);
  EXPECT_GE(r.path.length_m, distance(scene.robot.position, scene.goal) - 1e-9);
}

TEST(PlanProperties, PathsRunStartToGoalThroughTheGatesInOrderAndKeepTheirCircles) {
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(400);
  int planned = 0;
  for (int k = 0; k < count; ++k) {
    check_plan_properties(seed, k, planned);
    if (HasFatalFailure()) return;
  }
  EXPECT_GT(planned, count / 3) << "most random crowds of this density have a channel";
}

// Cases of the test above that failed at DYNCHAN_TEST_COUNT=3000 or 20000 (issue #2): overlapping
// left and right circles of different gates, a wrap of more than half a turn round nearly
// concentric circles, a gate end's circle closing another gate's gap out of order, a circle just
// behind the start, a circle just inserted dropped for a bigger one; and later a chain
// circle left behind the apex, portals seen from behind, wraps of more than half a turn round the
// circle the start or the goal is on, a pinch left backwards, a goal reached with a gate end
// unpassed, a tightener cycling between two neighbours of a big circle; seeds 241, 242, 259 and
// 302 are planned again through a waypoint in the gate the funnel missed. The funnel tests keep the
// circles and gates of most (tests/funnel/test_funnel_regressions.cpp), which stay regressions if
// the search comes to choose other channels for these crowds. Seed 3 case 17417 and seed 203 case 3705 broke
// only under a first version of one of those fixes (the goal taken for a portal end).
TEST(PlanProperties, KeepTheirPropertiesOnCrowdsThatOnceBrokeThem) {
  const std::vector<std::pair<std::uint64_t, std::vector<int>>> known{
      {20190520, {1046, 2885, 3539, 4277, 10094, 13379, 14182, 14255}},
      {0, {12381}},
      {1, {1639, 2255}},
      {3, {2489, 2801, 17417}},
      {5, {15308}},
      {42, {904, 1825, 2344, 2429, 5687, 13109}},
      {99, {2192}},
      {100, {8089}},
      {203, {3705}},
      {205, {11929}},
      {207, {5681}},
      {210, {6161}},
      {229, {14882}},
      {234, {3207, 8121}},
      {241, {2110}},
      {242, {7880}},
      {259, {17603}},
      {302, {7366}},
      {333, {4162, 16885}},
      {777, {12961}},
  };
  int planned = 0;
  for (const auto& [seed, cases] : known) {
    for (const int k : cases) check_plan_properties(seed, k, planned);
  }
}

// Cases of the first test above that failed at DYNCHAN_TEST_COUNT=20000 where the channel winds
// round a circle: seed 99 case 9287 (a right gate end passed on its left on the way to the fan
// round its neighbour) and seed 1 case 19852 (the start on the circle the gates fan round by
// more than half a turn). tests/funnel/test_funnel_regressions.cpp keeps their circles and gates.
TEST(PlanProperties, KeepTheirPropertiesWhereTheChannelWindsRoundACircle) {
  int planned = 0;
  check_plan_properties(99, 9287, planned);
  check_plan_properties(1, 19852, planned);
}

// Cases of the first test above that failed at DYNCHAN_TEST_COUNT=20000 where the funnel's path
// crossed every gate but strayed from the channel, in fans of gates round a corner anchor: seed
// 284 case 8405 (looped round the fan's circles and crossed a later gate early: 35.7 m for 7.8 m
// across), seed 267 case 17369 and seed 327 case 16363 (3 mm and 67 mm into a circle). plan() now
// plans such paths again through a waypoint in every gate's free stretch. Still failing: seed 253
// case 9539, whose channel winds round a pedestrian while a neighbour's circle reaches across a
// later gate; no path through the waypoints does better (docs/design.md, section 4).
TEST(PlanProperties, KeepTheirPropertiesWhereThePathStrayedFromTheChannel) {
  int planned = 0;
  check_plan_properties(284, 8405, planned);
  check_plan_properties(267, 17369, planned);
  check_plan_properties(327, 16363, planned);
  EXPECT_EQ(planned, 3);
}

TEST(PlanProperties, IsDeterministic) {
  CrowdSpec spec;
  spec.pedestrians = 60;
  const Scene scene = random_crowd(spec, testkit::test_seed());
  const PlanResult a = plan(scene);
  const PlanResult b = plan(scene);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.channel, b.channel);
  EXPECT_EQ(a.path.points, b.path.points);
  EXPECT_EQ(a.path.times_s, b.path.times_s);
}

// Static crowds, every gate checked: the channel's path is compared with the globally shortest
// path among the pedestrians' circles (a gate narrower than D_thresh is a wall, which the circles of
// radius D_thresh / 2 already close). The ratio of the two lengths, or none when the case is skipped
// (start or goal inside a circle) or has no path; fails the test where the path is shorter.
std::optional<double> static_length_ratio(std::uint64_t seed, int k, bool& skipped) {
  PlannerConfig config;
  config.horizon_s = kInfinity;
  const Scene scene = testkit::static_comparison_crowd(seed, k);
  std::vector<Circle> disks;
  for (const Pedestrian& p : scene.pedestrians) disks.push_back({p.position, config.r_base()});
  skipped = !std::all_of(disks.begin(), disks.end(), [&](const Circle& c) {
    return distance(c.center, scene.robot.position) > c.radius && distance(c.center, scene.goal) > c.radius;
  });
  if (skipped) return std::nullopt;
  const double reference = testkit::reference_shortest_path(scene.robot.position, scene.goal, disks);
  const PlanResult r = plan(scene, config);
  SCOPED_TRACE("seed " + std::to_string(seed) + " case " + std::to_string(k) + ": " + testkit::describe(scene));
  EXPECT_EQ(r.status == PlanStatus::ok, std::isfinite(reference))
      << "planner: " << to_string(r.status) << " " << r.reason << "; reference " << reference;
  if (r.status != PlanStatus::ok || !std::isfinite(reference)) return std::nullopt;
  EXPECT_GE(r.path.length_m, reference - 1e-6) << "shorter than the shortest path: it cuts a circle";
  return r.path.length_m / reference;
}

TEST(PlanProperties, StaticCrowdPathsAreNearTheBruteForceShortestPath) {
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(1000);
  std::vector<double> ratios;
  int skipped = 0;
  for (int k = 0; ratios.size() < static_cast<std::size_t>(count) && k < 20 * count; ++k) {
    bool skip = false;
    const std::optional<double> ratio = static_length_ratio(seed, k, skip);
    if (HasFailure()) return;
    skipped += skip ? 1 : 0;
    if (ratio) ratios.push_back(*ratio);
  }
  ASSERT_EQ(ratios.size(), static_cast<std::size_t>(count));
  std::sort(ratios.begin(), ratios.end());
  const double median = ratios[ratios.size() / 2];
  std::cout << "static crowds: " << ratios.size() << " compared (" << skipped
            << " skipped with start or goal inside a circle), median ratio " << median << ", worst "
            << ratios.back() << "\n";
  EXPECT_LE(median, 1.01);
  EXPECT_LE(ratios.back(), 1.10);
}

// Cases of the test above, at seeds other than the default, whose path came in shorter than the
// reference (by 0.1 mm to 13 cm) because it cut the circle of a pedestrian beside the channel, which
// no gate had as an end: across a wall of a channel face, or the goal's face's (seed 9, by 147 mm
// into it; seed 33, 143 mm) or the start's (seed 40, 94 mm) vertex off its one gate. plan() now runs
// the funnel again with such a pedestrian as the end of a portal of its own (docs/design.md, section 4).
TEST(PlanProperties, StaticCrowdPathsKeepTheCirclesOfPedestriansBesideTheChannel) {
  for (const auto& [seed, k] : std::vector<std::pair<std::uint64_t, int>>{{9, 913}, {15, 39}, {20, 1049}, {33, 898}, {40, 719}, {45, 1054}}) {
    bool skipped = false;
    const std::optional<double> ratio = static_length_ratio(seed, k, skipped);
    EXPECT_FALSE(skipped);
    ASSERT_TRUE(ratio.has_value()) << "seed " << seed << " case " << k;
    EXPECT_LE(*ratio, 1.10) << "seed " << seed << " case " << k;
  }
}

// Cases of the static comparison where the search's best channel went the other way round a chain
// of closed gates, 11-13% longer than the shortest path (1.130, 1.106, 1.133 and 1.114 of it):
// its first arrival at a state pruned a cheaper continuation (seed 30), or its crossing points ranked
// two channels in the opposite order to their funnel paths (seed 36), or its corner model did
// (seed 27). With more expansions per state and the funnel timing the candidate channels, each
// path is the shortest.
TEST(PlanProperties, StaticCrowdPathsTakeTheCandidateChannelWhosePathArrivesFirst) {
  for (const auto& [seed, k] : std::vector<std::pair<std::uint64_t, int>>{{1, 403}, {27, 357}, {30, 649}, {36, 464}}) {
    bool skipped = false;
    const std::optional<double> ratio = static_length_ratio(seed, k, skipped);
    EXPECT_FALSE(skipped);
    ASSERT_TRUE(ratio.has_value()) << "seed " << seed << " case " << k;
    EXPECT_LE(*ratio, 1.10) << "seed " << seed << " case " << k;
  }
}

}  // namespace
}  // namespace dynchan

// SPDX-License-Identifier: MIT
// Regression tests for inputs the fuzzers and reviews found (docs/robustness.md says what each guards).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "dynchan/planner/config.hpp"
#include "dynchan/io/scene_json.hpp"
#include "dynchan/planner/plan.hpp"
#include "dynchan/search/speed_profile.hpp"
#include "dynchan/search/timed_astar.hpp"
#include "dynchan/triangulation/triangulation.hpp"
#include "robustness/hostile_scenes.hpp"

namespace dynchan {
namespace {

std::string message_of(const Scene& scene, const PlannerConfig& config = {}) {
  try {
    (void)plan(scene, config);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// fuzz_plan_binary: a robot at -1.8e308 m is finite, but the frame of anchors around it overflowed
// and the local free circle came back NaN.
TEST(FuzzRegressions, ARobotBeyondTheSceneBoundIsRejectedNotPlannedIntoNaN) {
  Scene s;
  s.robot.position = {-1.7976931344682889e+308, 1.9976277837485721e-314};
  s.robot.heading_rad = 1.9976277837485721e-314;
  s.robot.speed_mps = 5.1139271263963445e-312;
  s.goal = {5.1139271263963445e-312, 5.1139271263963445e-312};
  EXPECT_NE(message_of(s).find("robot.position must be within +-1e9"), std::string::npos) << message_of(s);
  s.robot.position = {0.0, 1.0};
  s.pedestrians.push_back({PedId{1}, {3.0, 0.0}, {2e9, 0.0}});
  EXPECT_NE(message_of(s).find("pedestrians[0].velocity must be within"), std::string::npos) << message_of(s);
  s.pedestrians.clear();
  s.robot.speed_mps = 1e300;
  EXPECT_NE(message_of(s).find("robot.speed"), std::string::npos);
  // At the bound itself, planning works and every number is finite.
  s.robot.speed_mps = 1.0;
  s.robot.position = {-kMaxSceneValue, kMaxSceneValue};
  s.goal = {-kMaxSceneValue + 3.0, kMaxSceneValue - 4.0};
  const PlanResult r = plan(s);
  EXPECT_EQ(r.status, PlanStatus::ok) << r.reason;
  EXPECT_EQ(testkit::hostile::check_result(r), "");
}

// fuzz_plan_binary: start and goal 1e9 m apart asked sample_path() for 4e9 points at the default
// 0.25 m step, which threw std::invalid_argument out of plan() for a valid scene.
TEST(FuzzRegressions, APathTooLongToSampleIsNoPathWithAReasonNotAnException) {
  Scene s;
  s.robot.position = {5.1139269676629338e-312, -1e9};
  s.goal = {0.0, 0.0};
  PlanResult r;
  ASSERT_NO_THROW(r = plan(s));
  EXPECT_EQ(r.status, PlanStatus::no_path);
  EXPECT_NE(r.reason.find("raise sample_step_m"), std::string::npos) << r.reason;
  EXPECT_EQ(testkit::hostile::check_result(r), "");
  PlannerConfig coarse;
  coarse.sample_step_m = 1000.0;  // 5e5 points over 5e8 m: allowed
  s.robot.position.y = -5e8;
  r = plan(s, coarse);
  EXPECT_EQ(r.status, PlanStatus::ok) << r.reason;
  EXPECT_EQ(testkit::hostile::check_result(r), "");
}

// fuzz_plan_binary: a_max = 4.9e-324 (the smallest double > 0) was accepted, and the speed
// profile's (v_end - u) / a cancelled to a negative time: time stamps went backwards.
TEST(FuzzRegressions, SubnormalAccelerationIsRejectedAndStretchTimesAreNeverNegative) {
  Scene s;
  s.robot.position = {1.0, -9.8828125};
  s.robot.heading_rad = 1.8665272370081354e-301;
  s.robot.speed_mps = 7.8768488714820813e-310;
  s.goal = {1.8972120800303867e-321, 4.4760848765080277e-315};
  PlannerConfig c;
  c.a_max = 4.9406564584124654e-324;
  EXPECT_NE(message_of(s, c).find("a_max"), std::string::npos);
  c.a_max = 1e-3;  // the smallest allowed
  const PlanResult r = plan(s, c);
  EXPECT_EQ(testkit::hostile::check_result(r), "");
  PlannerConfig slow;
  slow.v_max = 5e-4;  // below the 1e-3 m/s minimum: times would overflow
  EXPECT_THROW(validate(slow), std::invalid_argument);
  PlannerConfig sharp;
  sharp.turn_speed_floor = 5e-4;
  EXPECT_THROW(validate(sharp), std::invalid_argument);
  // drive_stretch directly: however small u and L, the time is finite and >= 0 and the exit speed >= entry.
  const SpeedProfile profile{1.2, 1e-3, 1e-3};  // the smallest a_max and floor validate() allows
  for (const double u : {0.0, 7.8768488714820813e-310, 1e-3, 1.2}) {
    for (const double len : {0.0, 1e-300, 1e-17, 0.25, 1e9}) {
      const StretchTime st = drive_stretch(profile, len, u);
      EXPECT_GE(st.time_s, 0.0) << "u " << u << " L " << len;
      EXPECT_TRUE(std::isfinite(st.time_s)) << "u " << u << " L " << len;
      EXPECT_GE(st.v_out, std::min(u, 1.2)) << "u " << u << " L " << len;
    }
  }
  // And with a sane a_max, sub-ulp cancellation: a tiny stretch entered at full speed.
  const SpeedProfile normal{1.2, 1.0, 0.25};
  EXPECT_GE(drive_stretch(normal, 1e-17, 1.2 - 1e-16).time_s, 0.0);
}

// fuzz_plan_binary: start, goal and pedestrians within 1e-311 m of each other. In the search's
// crossing-point placement the product of two subnormal cross products underflowed to 0, so a
// target on the same side of the gate was taken for the other side and the gate point became NaN.
TEST(FuzzRegressions, SubnormalOffsetsGiveFiniteGatePoints) {
  Scene s;
  s.robot.position = {7.5888483201215469e-321, 7.5888483201215469e-321};
  s.robot.speed_mps = 4.3884537267546205e-312;
  s.goal = {0.0, 7.5888483201215469e-321};
  s.pedestrians = {{PedId{1}, {0.0, 4.3884537267546205e-312}, {0.0, 0.0}},
                   {PedId{2}, {0.0, 0.0}, {7.5888483201215469e-321, 1000006.1568627451}},
                   {PedId{3}, {0.0, 0.0}, {8.772131179778794e-305, 1.8665272370064378e-301}},
                   {PedId{9115285645797883904}, {1.8688057126375491e-301, -10.0}, {0.0, 0.0}},
                   {PedId{std::numeric_limits<std::int64_t>::max()}, {0.0, 0.0}, {0.0, 0.0}}};
  const PlanResult r = plan(s);
  EXPECT_EQ(testkit::hostile::check_result(r), "");
  // The placement itself: from and to a subnormal distance off the same side of a gate.
  const Vec2 q = best_crossing_point({0.0, 0.0}, {0.0, 1.0}, {1e-310, 0.5}, {1e-310, 0.25});
  EXPECT_TRUE(is_finite(q)) << q.x << " " << q.y;
  EXPECT_EQ(q.x, 0.0);
  EXPECT_GE(q.y, 0.25);
  EXPECT_LE(q.y, 0.5);
}

// fuzz_plan_binary: a 1e6 m by 6e-10 m workspace around subnormal coordinates. The circumcircle of
// the robot's face, computed from unscaled subnormal edge vectors, came back with radius inf.
TEST(FuzzRegressions, TheLocalFreeCircleOfASliverIsFinite) {
  Scene s;
  s.robot.position = {1.7808502331875022e-317, 2.1210011503587059e-314};
  s.robot.heading_rad = 3.2890934756009196e-314;
  s.goal = {2.2946119095075458e-309, 1.8329835460710247e-321};
  s.workspace = Workspace{{-5.9999999962745894e-10, -6.0000000149010549e-10}, {999990.0, 7.2637814246022169e-304}};
  s.pedestrians = {{PedId{1}, {0.0, 0.0}, {2.2946119095075458e-309, 1.2640771820436982e-316}},
                   {PedId{9115285645797818399}, {1.8972120800303867e-321, 4.9406564584124654e-324}, {0.0, 0.0}},
                   {PedId{std::numeric_limits<std::int64_t>::max()}, {0.0, 0.0}, {0.0, 0.0}}};
  const PlanResult r = plan(s);
  EXPECT_EQ(testkit::hostile::check_result(r), "");
  ASSERT_TRUE(r.local_free_circle.has_value());
  // Circumcircles of tiny and huge triangles scale with them.
  for (const double k : {1e-300, 1e-9, 1.0, 1e6, 1e9}) {
    const std::vector<Vec2> pts{{0.0, 0.0}, {k, 0.0}, {0.0, k}};
    const Triangulation tri(pts);
    ASSERT_EQ(tri.faces().size(), 1u);
    const Circle c = circumcircle(tri, 0);
    EXPECT_NEAR(c.radius / k, std::sqrt(0.5), 1e-12) << k;
    EXPECT_NEAR(c.center.x / k, 0.5, 1e-12) << k;
  }
}

// The scene file reader and plan() agree on the bound, so a file plan() would reject never passes
// the reader.
TEST(FuzzRegressions, TheSceneFileBoundIsPlansBound) { EXPECT_EQ(io::kMaxAbsValue, kMaxSceneValue); }

// Random crowds with every coordinate and velocity anywhere in +-1e9 (all valid) can place each
// gate's ends where they would be at an ETA that grows about 1e17 times per gate, until the
// crossing points would overflow into NaN (from the 8th gate of seed 1's 1,000 pedestrians): a
// crossing that leaves the range of doubles is refused, and an ok result never holds a NaN.
TEST(LibraryRegressions, CrowdsMovingNearTheSceneBoundNeverGiveNaNCrossings) {
  for (const auto& [n, seed] : std::vector<std::pair<int, unsigned>>{{100, 4}, {1000, 1}, {100, 3}, {300, 7}}) {
    std::mt19937_64 gen(seed);
    std::uniform_real_distribution<double> u(-kMaxSceneValue, kMaxSceneValue);
    Scene s;
    s.robot.position = {u(gen), u(gen)};
    s.goal = {u(gen), u(gen)};
    for (int i = 0; i < n; ++i) {
      const Vec2 p{u(gen), u(gen)};
      s.pedestrians.push_back({PedId{i}, p, {u(gen), u(gen)}});
    }
    PlannerConfig c;
    c.sample_step_m = 0.25 * 4000.0;
    c.k_threat_s = 0.4;
    PlanResult r;
    ASSERT_NO_THROW(r = plan(s, c)) << n << " pedestrians, seed " << seed;
    EXPECT_EQ(testkit::hostile::check_result(r), "") << n << " pedestrians, seed " << seed;
    if (r.status != PlanStatus::ok) {
      EXPECT_TRUE(r.path.points.empty()) << "a refused path is not returned";
    }
  }
}

}  // namespace
}  // namespace dynchan

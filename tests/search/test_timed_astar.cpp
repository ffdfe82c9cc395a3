// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <set>
#include <vector>

#include "dynchan/planner/config.hpp"
#include "dynchan/search/timed_astar.hpp"
#include "testkit/testkit.hpp"

namespace dynchan {
namespace {

// The search problem for a scene: pedestrians keep r_base clearance, the workspace corners are anchors.
struct Fixture {
  std::vector<Vec2> points;
  std::vector<SearchVertex> vertices;
  std::unique_ptr<Triangulation> tri;
  SearchProblem problem;

  Fixture(const Scene& scene, const PlannerConfig& config) {
    for (const Pedestrian& p : scene.pedestrians) {
      points.push_back(p.position);
      vertices.push_back({p.position, p.velocity, config.r_base()});
    }
    const Workspace w = scene.workspace.value();
    for (const Vec2 c : {w.min, Vec2{w.max.x, w.min.y}, w.max, Vec2{w.min.x, w.max.y}}) {
      points.push_back(c);
      vertices.push_back({c, {}, 0.0});
    }
    tri = std::make_unique<Triangulation>(points);
    problem.triangulation = tri.get();
    problem.vertices = vertices;
    problem.start = scene.robot.position;
    problem.goal = scene.goal;
    problem.heading = {};
    problem.speed_mps = 0.0;
    problem.profile = {config.v_max, config.a_max, config.turn_speed_floor};
    problem.clearance = {config.r_obs, config.k_threat_s, config.k_enlarge_s};
    problem.horizon_s = config.horizon_s;
    problem.state_expansions = static_cast<std::size_t>(config.state_expansions);
    problem.channel_candidates = static_cast<std::size_t>(config.channel_candidates);
    problem.candidate_slack = config.candidate_slack;
  }
};

TEST(BestCrossingPoint, AgreesWithDenseSampling) {
  const std::uint64_t seed = testkit::test_seed();
  testkit::Random rng(seed);
  for (int k = 0; k < testkit::test_count(2000); ++k) {
    const Vec2 p0{rng.uniform(-5, 5), rng.uniform(-5, 5)};
    const Vec2 p1{rng.uniform(-5, 5), rng.uniform(-5, 5)};
    const Vec2 from{rng.uniform(-10, 10), rng.uniform(-10, 10)};
    const Vec2 to{rng.uniform(-10, 10), rng.uniform(-10, 10)};
    const Vec2 q = best_crossing_point(p0, p1, from, to);
    const double best = distance(from, q) + distance(q, to);
    double sampled = kInfinity;
    for (int s = 0; s <= 4000; ++s) {
      const Vec2 x = lerp(p0, p1, s / 4000.0);
      sampled = std::min(sampled, distance(from, x) + distance(x, to));
    }
    ASSERT_LE(best, sampled + 1e-9) << "seed " << seed << " case " << k;
    ASSERT_LE(distance_to_segment(q, p0, p1), 1e-9);
  }
}

TEST(UsableGate, KeepsTheClearanceFromBothEnds) {
  const auto seg = usable_gate({0, 0}, {10, 0}, 1.0, 2.0);
  EXPECT_NEAR(seg[0].x, 1.0, 1e-12);
  EXPECT_NEAR(seg[1].x, 8.0, 1e-12);
  // Too narrow: collapses to the point dividing the gate in the clearances' ratio.
  const auto narrow = usable_gate({0, 0}, {2, 0}, 1.0, 3.0);
  EXPECT_EQ(narrow[0], narrow[1]);
  EXPECT_NEAR(narrow[0].x, 0.5, 1e-12);
}

TEST(TimedAStar, HeuristicIsALowerBoundOnTheTimeToTheGoal) {
  // From any waypoint the straight leg to the goal (time_to_goal, which slows for the turn) takes
  // at least the heuristic, and the heuristic is at least the distance at full speed.
  const std::uint64_t seed = testkit::test_seed();
  testkit::Random rng(seed + 11);
  SearchProblem pb;
  pb.goal = {10, 0};
  for (int k = 0; k < testkit::test_count(2000); ++k) {
    pb.profile = {rng.uniform(0.1, 3.0), rng.uniform(0.1, 3.0), rng.uniform(0.01, 1.0)};
    const double a = rng.uniform(-M_PI, M_PI);
    const Waypoint w{{rng.uniform(-20, 20), rng.uniform(-20, 20)},
                     k % 4 == 0 ? Vec2{} : Vec2{std::cos(a), std::sin(a)}, 0.0, rng.uniform(0.0, pb.profile.v_max)};
    const double h = lower_bound_to_goal(pb, w);
    const double d = distance(w.point, pb.goal);
    EXPECT_LE(h, time_to_goal(pb, w) + 1e-12) << "case " << k << " seed " << seed;
    EXPECT_GE(h, d / pb.profile.v_max - 1e-12) << "case " << k << " seed " << seed;
    if (HasFailure()) return;
  }
}

TEST(TimedAStar, StartAndGoalInOneFaceGiveAOneFaceChannel) {
  Scene scene;
  scene.workspace = Workspace{{0, 0}, {10, 10}};
  scene.robot.position = {1, 2};
  scene.goal = {2, 1};
  const Fixture fx(scene, PlannerConfig{});
  const SearchResult r = timed_astar(fx.problem);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.faces.size(), 1u);
  EXPECT_TRUE(r.gates.empty());
}

// A channel from the start's face to the goal's: loopless, each gate the edge its two faces share
// (left and right as seen crossing it), ETAs in order, each checked gate open at its ETA.
void expect_valid_channel(const Fixture& fx, const SearchResult& r, const std::vector<int>& faces,
                          const std::vector<SearchGate>& gates) {
  ASSERT_EQ(gates.size() + 1, faces.size());
  EXPECT_EQ(std::set<int>(faces.begin(), faces.end()).size(), faces.size()) << "loopless";
  EXPECT_EQ(faces.front(), r.start_face);
  EXPECT_EQ(faces.back(), r.goal_face);
  double last_eta = 0.0;
  for (std::size_t g = 0; g < gates.size(); ++g) {
    const Face& a = fx.tri->faces()[static_cast<std::size_t>(faces[g])];
    const Face& b = fx.tri->faces()[static_cast<std::size_t>(faces[g + 1])];
    // The gate is the edge the two faces share, left/right as seen leaving face a.
    int shared = 0;
    for (int i = 0; i < 3; ++i) {
      if (a.neighbor[static_cast<std::size_t>(i)] == faces[g + 1]) {
        EXPECT_EQ(gates[g].left, a.v[static_cast<std::size_t>((i + 2) % 3)]);
        EXPECT_EQ(gates[g].right, a.v[static_cast<std::size_t>((i + 1) % 3)]);
        ++shared;
      }
    }
    EXPECT_EQ(shared, 1);
    // Two gates crossed at one point of an any-angle leg are timed along the leg and at its end by
    // different sums: equal but for rounding.
    EXPECT_GE(gates[g].eta_s, last_eta - 1e-9) << std::setprecision(17) << gates[g].eta_s << " after " << last_eta;
    last_eta = gates[g].eta_s;
    if (gates[g].checked) {
      EXPECT_TRUE(gates[g].feasible.contains(gates[g].eta_s));
    }
    // The left end is on the robot's left of the crossing direction (centroid of a to centroid of b).
    const auto centroid = [&](const Face& f) {
      Vec2 c;
      for (int v : f.v) c += fx.vertices[static_cast<std::size_t>(v)].position / 3.0;
      return c;
    };
    const Vec2 l = fx.vertices[static_cast<std::size_t>(gates[g].left)].position;
    const Vec2 rr = fx.vertices[static_cast<std::size_t>(gates[g].right)].position;
    EXPECT_GT(cross(centroid(b) - centroid(a), l - rr), 0.0);
  }
}

TEST(TimedAStar, ChannelIsLooplessAndItsGatesJoinConsecutiveFaces) {
  const std::uint64_t seed = testkit::test_seed();
  for (int k = 0; k < testkit::test_count(300); ++k) {
    testkit::CrowdSpec spec;
    spec.pedestrians = 5 + k % 60;
    const Scene scene = testkit::random_crowd(spec, seed + static_cast<std::uint64_t>(k));
    const PlannerConfig config;
    const Fixture fx(scene, config);
    const SearchResult r = timed_astar(fx.problem);
    if (!r.found) continue;
    SCOPED_TRACE(testkit::describe(scene));
    expect_valid_channel(fx, r, r.faces, r.gates);
  }
}

TEST(TimedAStar, AlternativeChannelsAreValidDistinctAndWithinTheSlackInOrderOfETA) {
  const std::uint64_t seed = testkit::test_seed();
  PlannerConfig config;
  config.channel_candidates = 6;
  config.candidate_slack = 0.3;
  int with_alternatives = 0;
  for (int k = 0; k < testkit::test_count(300); ++k) {
    testkit::CrowdSpec spec;
    spec.pedestrians = 5 + k % 60;
    spec.speed_mps = k % 2 == 0 ? 0.0 : 1.3;
    const Scene scene = testkit::random_crowd(spec, seed + 104729u * static_cast<std::uint64_t>(k));
    const Fixture fx(scene, config);
    const SearchResult r = timed_astar(fx.problem);
    if (!r.found) continue;
    SCOPED_TRACE(testkit::describe(scene));
    ASSERT_LE(r.alternatives.size() + 1, 6u);
    std::set<std::vector<int>> seen{r.faces};
    double last_eta = r.eta_goal_s;
    for (const SearchChannel& alt : r.alternatives) {
      expect_valid_channel(fx, r, alt.faces, alt.gates);
      EXPECT_TRUE(seen.insert(alt.faces).second) << "two candidates with the same faces";
      EXPECT_GE(alt.eta_goal_s, last_eta);
      EXPECT_LE(alt.eta_goal_s, r.eta_goal_s * 1.3 + 1e-9);
      last_eta = alt.eta_goal_s;
    }
    with_alternatives += r.alternatives.empty() ? 0 : 1;
  }
  EXPECT_GT(with_alternatives, 0) << "no crowd gave an alternative channel: the property was not exercised";
}

TEST(TimedAStar, AlternativesNeverMakeTheBestChannelSlowerAndOneExpansionPerStateIsClassic) {
  // Asking for alternatives can only bring a faster best channel (a goal-face node popped later
  // with a lower ETA, see timed_astar), and with one expansion per state no state is expanded twice.
  const std::uint64_t seed = testkit::test_seed();
  for (int k = 0; k < testkit::test_count(100); ++k) {
    testkit::CrowdSpec spec;
    spec.pedestrians = 5 + k % 40;
    spec.speed_mps = k % 2 == 0 ? 0.0 : 1.3;
    const Scene scene = testkit::random_crowd(spec, seed + 7u * static_cast<std::uint64_t>(k));
    PlannerConfig one;
    one.state_expansions = 1;
    one.channel_candidates = 1;
    PlannerConfig many = one;
    many.channel_candidates = 4;
    many.candidate_slack = 0.25;
    const Fixture a(scene, one), b(scene, many);
    const SearchResult ra = timed_astar(a.problem), rb = timed_astar(b.problem);
    SCOPED_TRACE(testkit::describe(scene));
    ASSERT_EQ(ra.found, rb.found);
    EXPECT_TRUE(ra.alternatives.empty());
    EXPECT_LE(rb.eta_goal_s, ra.eta_goal_s);
    EXPECT_LE(ra.expansions, 4 * a.tri->faces().size()) << "a state expanded twice";
  }
}

TEST(TimedAStar, RejectsOutOfRangeExpansionAndCandidateCounts) {
  testkit::CrowdSpec spec;
  spec.pedestrians = 10;
  Fixture fx(testkit::random_crowd(spec, 3), PlannerConfig{});
  fx.problem.state_expansions = 0;
  EXPECT_THROW(timed_astar(fx.problem), std::invalid_argument);
  fx.problem.state_expansions = kMaxStateExpansions + 1;
  EXPECT_THROW(timed_astar(fx.problem), std::invalid_argument);
  fx.problem.state_expansions = 1;
  fx.problem.channel_candidates = 0;
  EXPECT_THROW(timed_astar(fx.problem), std::invalid_argument);
}

TEST(TimedAStar, AClosedRingOfStaticPedestriansAroundTheGoalHasNoChannel) {
  Scene scene;
  scene.workspace = Workspace{{0, 0}, {20, 20}};
  scene.robot.position = {1, 10};
  scene.goal = {12, 10};
  for (int i = 0; i < 16; ++i) {
    const double a = 2 * M_PI * i / 16;
    scene.pedestrians.push_back({PedId{i}, {12 + 3 * std::cos(a), 10 + 3 * std::sin(a)}, {}});
  }
  PlannerConfig config;
  config.horizon_s = 60.0;  // check every gate
  const Fixture fx(scene, config);
  const SearchResult r = timed_astar(fx.problem);
  EXPECT_FALSE(r.found);
  EXPECT_NE(r.reason.find("no channel"), std::string::npos) << r.reason;
}

// A ring of pedestrians 1 m apart around the goal, whose two pedestrians facing the robot walk
// apart (along their chord) at opening_speed each: a gate narrow now and opening. Whether the robot
// may cross it depends on its ETA.
Scene ring_with_opening_gate(double opening_speed) {
  Scene scene;
  scene.workspace = Workspace{{0, 0}, {20, 20}};
  scene.robot.position = {1, 10};
  scene.goal = {12, 10};
  const int n = 24;
  for (int i = 0; i < n; ++i) {
    const double a = M_PI + 2 * M_PI * (i + 0.5) / n;  // i = 0 and i = n-1 straddle the robot's side
    Vec2 v{};
    if (i == 0) v = {0, -opening_speed};
    if (i == n - 1) v = {0, opening_speed};
    scene.pedestrians.push_back({PedId{i}, {12 + 4 * std::cos(a), 10 + 4 * std::sin(a)}, v});
  }
  return scene;
}

bool crosses_the_opening(const Fixture& fx, const SearchResult& r, const SearchGate** gate) {
  for (const SearchGate& g : r.gates) {
    const std::set<int> ends{g.left, g.right};
    if (ends == std::set<int>{0, 23}) {
      *gate = &g;
      return true;
    }
  }
  (void)fx;
  return false;
}

TEST(TimedAStar, CrossesAGateThatIsNarrowNowButOpenAtTheRobotsArrival) {
  // The two ends part at 0.3 m/s each: 1 m now, wide enough (d_thresh) after ~3.3 s; the robot needs ~7 s to get there.
  const Scene scene = ring_with_opening_gate(0.3);
  PlannerConfig config;
  config.horizon_s = 60.0;
  const Fixture fx(scene, config);
  const SearchResult r = timed_astar(fx.problem);
  ASSERT_TRUE(r.found) << r.reason;
  const SearchGate* g = nullptr;
  ASSERT_TRUE(crosses_the_opening(fx, r, &g));
  EXPECT_TRUE(g->checked);
  EXPECT_FALSE(g->feasible.contains(0.0)) << "narrow now";
  EXPECT_TRUE(g->feasible.contains(g->eta_s)) << "open at the ETA";
}

TEST(TimedAStar, DoesNotCrossAGateThatWillStillBeNarrowAtArrival) {
  // Parting at 0.01 m/s: still narrow at the ETA, and the rest of the ring is closed.
  const Scene scene = ring_with_opening_gate(0.01);
  PlannerConfig config;
  config.horizon_s = 60.0;
  const Fixture fx(scene, config);
  EXPECT_FALSE(timed_astar(fx.problem).found);
}

TEST(TimedAStar, ReleasesTheCheckBeyondTheHorizon) {
  const Scene scene = ring_with_opening_gate(0.01);
  PlannerConfig config;
  config.horizon_s = 2.0;  // the ring is ~7 s away
  const Fixture fx(scene, config);
  const SearchResult r = timed_astar(fx.problem);
  ASSERT_TRUE(r.found);
  EXPECT_TRUE(std::any_of(r.gates.begin(), r.gates.end(), [](const SearchGate& g) { return !g.checked; }));
}

TEST(TimedAStar, StopsAtTheExpansionLimit) {
  testkit::CrowdSpec spec;
  spec.pedestrians = 200;
  Fixture fx(testkit::random_crowd(spec, 7), PlannerConfig{});
  fx.problem.max_expansions = 3;
  const SearchResult r = timed_astar(fx.problem);
  EXPECT_FALSE(r.found);
  EXPECT_NE(r.reason.find("expansion limit"), std::string::npos);
  EXPECT_EQ(r.expansions, 3u) << "the limit is the number of expansions made (it reported one more)";
}

// Exhaustive reference: every loopless channel of a small crowd, timed with the same gate step and
// the same any-angle rule, written out again here over the channel's crossings kept on a stack.
struct Exhaustive {
  bool found = false;
  double best_s = kInfinity;
};

struct Crossing {
  GateStep step;
  int anchor;  // stack index of the crossing its leg starts from; -1 for the start
};

// The any-angle rule: from crossing `top`'s anchor, the straight leg must cross the usable part of
// every gate after the anchor, in order, at a time the gate is open, and keep out of its ends' clearances.
bool leg_in_sight(const SearchProblem& pb, const std::vector<Crossing>& stack, int top, Vec2 to) {
  const int a = stack[static_cast<std::size_t>(top)].anchor;
  const Waypoint& w = stack[static_cast<std::size_t>(a)].step.at;
  double earlier = -kInfinity;  // when the leg crosses the gate before this one
  for (int i = a + 1; i <= top; ++i) {
    const GateStep& g = stack[static_cast<std::size_t>(i)].step;
    if (!segments_meet(w.point, to, g.usable[0], g.usable[1])) return false;
    const double t = crossing_on_leg(pb.profile, w, to, g.usable[0], g.usable[1]).eta_s;
    if (t < earlier - 1e-9) return false;  // the gates in the channel's order
    earlier = t;
    if (t <= pb.horizon_s && !g.feasible.contains(t)) return false;
    for (const Circle& c : g.ends) {
      if (distance_to_segment(c.center, w.point, to) < c.radius - 1e-9) return false;
    }
  }
  return true;
}

Exhaustive exhaustive_search(const Fixture& fx) {
  const auto& faces = fx.tri->faces();
  const int start = fx.tri->locate(fx.problem.start).face;
  const int goal = fx.tri->locate(fx.problem.goal).face;
  Exhaustive out;
  std::vector<char> on_path(faces.size(), 0);
  std::vector<Crossing> stack;
  GateStep first;
  first.at = Waypoint{fx.problem.start, {}, 0.0, 0.0};
  stack.push_back({first, -1});
  std::function<void(int)> dfs = [&](int face) {
    const int top = static_cast<int>(stack.size()) - 1;
    const Waypoint at = stack.back().step.at;
    if (face == goal) {
      out.found = true;
      out.best_s = std::min(out.best_s, at.eta_s + time_to_goal(fx.problem, at));
      return;
    }
    on_path[static_cast<std::size_t>(face)] = 1;
    const Face& f = faces[static_cast<std::size_t>(face)];
    for (int i = 0; i < 3; ++i) {
      const int next = f.neighbor[static_cast<std::size_t>(i)];
      if (next == kOuterFace || on_path[static_cast<std::size_t>(next)]) continue;
      const int left = f.v[static_cast<std::size_t>((i + 2) % 3)];
      const int right = f.v[static_cast<std::size_t>((i + 1) % 3)];
      GateStep step = cross_gate(fx.problem, at, left, right);
      if (!step.allowed) continue;
      int anchor = top;
      const int back = stack.back().anchor;
      const GateStep& here = stack.back().step;
      if (back >= 0 &&
          segments_meet(stack[static_cast<std::size_t>(back)].step.at.point, step.at.point, here.usable[0], here.usable[1])) {
        const GateStep direct = recross_gate(fx.problem, stack[static_cast<std::size_t>(back)].step.at, left, right, step);
        if (direct.allowed && direct.at.eta_s < step.at.eta_s && leg_in_sight(fx.problem, stack, top, direct.at.point)) {
          step = direct;
          anchor = back;
        }
      }
      stack.push_back({step, anchor});
      dfs(next);
      stack.pop_back();
    }
    on_path[static_cast<std::size_t>(face)] = 0;
  };
  dfs(start);
  return out;
}

// A* keeps one arrival per state (face, entry edge), the earliest, as the paper's A* does. Two
// things make a later arrival worth more: on moving crowds it can find a gate open that an earlier
// one finds closed, and with any-angle legs the cost of what follows depends on where the leg
// before started. So A* is optimal in the typical case, not always: measured, and bounded here.
// Measured at DYNCHAN_TEST_COUNT=2000 for seeds 1, 2, 3, 7, 11, 42 and 99: static worst 1.021
// (one case, seed 42; every other seed exact); moving 99th percentile at most 1.16, worst 1.78.
TEST(TimedAStar, MatchesExhaustiveSearchOnSmallCrowds) {
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(300);
  std::vector<double> static_ratios, moving_ratios;
  int missed = 0;
  for (int k = 0; k < count; ++k) {
    testkit::CrowdSpec spec;
    spec.pedestrians = 4 + k % 7;
    spec.density_per_m2 = 0.3;
    spec.speed_mps = k % 2 == 0 ? 0.0 : 1.3;
    const Scene scene = testkit::random_crowd(spec, seed + 7919u * static_cast<std::uint64_t>(k));
    PlannerConfig config;
    // Static crowds with every gate checked: nothing depends on arrival times.
    if (spec.speed_mps == 0.0) config.horizon_s = kInfinity;
    const Fixture fx(scene, config);
    const SearchResult r = timed_astar(fx.problem);
    const Exhaustive ex = exhaustive_search(fx);
    if (r.found) {
      ASSERT_TRUE(ex.found) << "A* found a channel the exhaustive search did not: " << testkit::describe(scene);
      ASSERT_GE(r.eta_goal_s, ex.best_s - 1e-9) << testkit::describe(scene);
      const double ratio = r.eta_goal_s / ex.best_s;
      (spec.speed_mps == 0.0 ? static_ratios : moving_ratios).push_back(ratio);

    } else if (ex.found) {
      ASSERT_NE(spec.speed_mps, 0.0) << "A* missed a channel in a static crowd: " << testkit::describe(scene);
      ++missed;
    }
  }
  ASSERT_FALSE(static_ratios.empty());
  ASSERT_FALSE(moving_ratios.empty());
  std::sort(static_ratios.begin(), static_ratios.end());
  std::sort(moving_ratios.begin(), moving_ratios.end());
  const double median = moving_ratios[moving_ratios.size() / 2];
  const double p99 = moving_ratios[moving_ratios.size() * 99 / 100];
  std::cout << "static crowds, A* vs exhaustive: " << static_ratios.size() << " solved, median ratio "
            << static_ratios[static_ratios.size() / 2] << ", worst " << static_ratios.back() << "\n";
  std::cout << "moving crowds, A* vs exhaustive: " << moving_ratios.size() << " solved, " << missed
            << " missed, median ratio " << median << ", 99th percentile " << p99 << ", worst " << moving_ratios.back() << "\n";
  // With one expansion per state (classic A*) the moving crowds' 99th percentile was 1.07 and the
  // worst 1.12 at the default seed; with the default state_expansions every channel here is optimal.
  EXPECT_LE(static_ratios[static_ratios.size() / 2], 1.0 + 1e-9);
  EXPECT_LE(static_ratios.back(), 1.01);
  EXPECT_LE(median, 1.0 + 1e-9);
  EXPECT_LE(p99, 1.01);
  EXPECT_LE(moving_ratios.back(), 1.10);
  EXPECT_LE(missed, count / 100);
}

}  // namespace
}  // namespace dynchan

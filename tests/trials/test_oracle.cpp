// SPDX-License-Identifier: MIT
// The omniscient oracle against brute force (a breadth-first search over (x, y, t) grid states on
// small random crowds) and on hand-made crowds whose answer is known in closed form.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "dynchan/scenes/random_scene.hpp"
#include "dynchan/trials/named_trials.hpp"
#include "dynchan/trials/oracle.hpp"
#include "testkit/sim_fixtures.hpp"
#include "testkit/testkit.hpp"

namespace dynchan::sim {
namespace {

using testkit::LinearCrowd;

/// Pedestrians standing at fixed places, each present over [from_s, until_s).
class StandingCrowd final : public CrowdSource {
 public:
  struct Standing {
    Vec2 position;
    double from_s = 0.0;
    double until_s = 1e9;
  };
  StandingCrowd(std::vector<Standing> peds, Workspace w) : peds_(std::move(peds)), w_(w) {}
  [[nodiscard]] std::string name() const override { return "standing"; }
  [[nodiscard]] Workspace workspace() const override { return w_; }
  [[nodiscard]] double t_first_s() const override { return 0.0; }
  [[nodiscard]] double t_last_s() const override { return 1000.0; }
  void observe(double t, std::vector<Pedestrian>& out) const override {
    out.clear();
    for (std::size_t i = 0; i < peds_.size(); ++i)
      if (t >= peds_[i].from_s && t < peds_[i].until_s) out.push_back({PedId{static_cast<std::int64_t>(i)}, peds_[i].position, {}});
  }

 private:
  std::vector<Standing> peds_;
  Workspace w_;
};

/// The brute-force reference: a breadth-first search over (cell centre, cycle) states of the
/// oracle's own grid, each state's moves enumerated one by one. Conservative: the states are the
/// cell centres, a move reaches a centre within max_speed / control_hz of the state. Optimistic:
/// every continuous path rounded to the nearest centres (each at most h / sqrt 2 away) is a path
/// of it, so a move may be up to h sqrt 2 longer, and the clearance and the goal tolerance are
/// h / sqrt 2 more lenient. The exact minimum time lies between the two.
struct BruteForce {
  std::optional<int> arrival;  ///< First cycle with a state within the goal tolerance.
  int last_nonempty = 0;       ///< Last cycle with any state (the search stops at an empty cycle).
};

BruteForce brute_force(const CrowdSource& crowd, const TrialSpec& spec, const SimConfig& sim, const OracleGrid& g,
                       bool optimistic) {
  const double dt = 1.0 / sim.control_hz;
  const double slack = optimistic ? g.cell_m / std::sqrt(2.0) : 0.0;
  const double step = sim.robot.max_speed_mps * dt + 2.0 * slack;
  const double clearance = sim.collision_distance_m - slack;
  const double tolerance = sim.goal_tolerance_m + slack;
  const int max_cycles = trial_cycles(spec, sim);
  const auto clear = [&](Vec2 p, const std::vector<Pedestrian>& peds) {
    for (const Pedestrian& q : peds)
      if (distance(p, q.position) < clearance) return false;
    return true;
  };
  BruteForce out;
  std::vector<Pedestrian> peds;
  crowd.observe(spec.start_time_s, peds);
  // The start itself is the one state off the centres (rounded, it is h / sqrt 2 from one).
  if (!clear(spec.start, peds)) return out;
  if (distance(spec.start, spec.goal) <= tolerance) {
    out.arrival = 0;
    return out;
  }
  const int span = static_cast<int>(std::ceil(step / g.cell_m)) + 1;
  std::vector<char> next(static_cast<std::size_t>(g.columns) * static_cast<std::size_t>(g.rows), 0);
  std::vector<int> frontier;
  for (int cycle = 1; cycle <= max_cycles; ++cycle) {
    crowd.observe(spec.start_time_s + cycle * dt, peds);
    std::fill(next.begin(), next.end(), 0);
    std::vector<int> reached;
    const auto expand = [&](Vec2 from) {
      const int ci = static_cast<int>(std::floor((from.x - g.origin.x) / g.cell_m));
      const int cj = static_cast<int>(std::floor((from.y - g.origin.y) / g.cell_m));
      for (int j = std::max(0, cj - span); j <= std::min(g.rows - 1, cj + span); ++j) {
        for (int i = std::max(0, ci - span); i <= std::min(g.columns - 1, ci + span); ++i) {
          const int c = j * g.columns + i;
          if (next[static_cast<std::size_t>(c)] || distance(from, g.centre(i, j)) > step || !clear(g.centre(i, j), peds)) continue;
          next[static_cast<std::size_t>(c)] = 1;
          reached.push_back(c);
        }
      }
    };
    if (cycle == 1) expand(spec.start);
    for (int c : frontier) expand(g.centre(c % g.columns, c / g.columns));
    if (reached.empty()) return out;
    out.last_nonempty = cycle;
    for (int c : reached) {
      if (distance(g.centre(c % g.columns, c / g.columns), spec.goal) <= tolerance) {
        out.arrival = cycle;
        return out;
      }
    }
    frontier = std::move(reached);
  }
  return out;
}

std::string describe(const LinearCrowd& crowd, const TrialSpec& spec) {
  std::ostringstream s;
  std::vector<Pedestrian> peds;
  crowd.observe(0.0, peds);
  s << "start (" << spec.start.x << ", " << spec.start.y << "), goal (" << spec.goal.x << ", " << spec.goal.y
    << "), limit " << spec.time_limit_s << " s; pedestrians (position, velocity):";
  for (const Pedestrian& p : peds)
    s << " (" << p.position.x << ", " << p.position.y << ", " << p.velocity.x << ", " << p.velocity.y << ")";
  return s.str();
}

/// The checks run_trial() would make along the oracle's path: every cycle clear of everyone
/// present, every move within one cycle's travel at top speed, the end within the goal tolerance.
void expect_valid_path(const CrowdSource& crowd, const TrialSpec& spec, const SimConfig& sim, const OracleSolution& s) {
  ASSERT_EQ(s.positions.size(), static_cast<std::size_t>(s.cycles) + 1);
  const double dt = 1.0 / sim.control_hz;
  std::vector<Pedestrian> peds;
  for (int k = 0; k <= s.cycles; ++k) {
    crowd.observe(spec.start_time_s + k * dt, peds);
    for (const Pedestrian& q : peds) EXPECT_GE(distance(q.position, s.positions[static_cast<std::size_t>(k)]), sim.collision_distance_m) << "cycle " << k;
    if (k == 0) continue;
    EXPECT_LE(distance(s.positions[static_cast<std::size_t>(k)], s.positions[static_cast<std::size_t>(k) - 1]), sim.robot.max_speed_mps * dt * (1 + 1e-9));
  }
  EXPECT_LE(distance(s.positions.back(), spec.goal), sim.goal_tolerance_m);
}

SimConfig small_crowd_config() {
  SimConfig sim;
  sim.collision_distance_m = 0.5;
  sim.goal_tolerance_m = 0.3;
  return sim;
}

TEST(Oracle, AgreesWithBruteForceSearchOnSmallRandomCrowds) {
  const SimConfig sim = small_crowd_config();
  OracleConfig oc;
  oc.cell_m = 0.04;
  const Workspace w{{0.0, 0.0}, {3.0, 3.0}};
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(60);
  int solved = 0, same_as_brute = 0, blocked = 0, unavoidable = 0, above_optimistic = 0, below_conservative = 0;
  for (int k = static_cast<int>(testkit::test_first()); k < static_cast<int>(testkit::test_first()) + count; ++k) {
    Random rng(seed + static_cast<std::uint64_t>(k));
    std::vector<Pedestrian> peds;
    const int n = rng.integer(3, 12);
    for (int i = 0; i < n; ++i) {
      const double heading = rng.uniform(-3.14159, 3.14159);
      const double speed = rng.uniform(0.0, 1.5);
      peds.push_back({PedId{i}, {rng.uniform(0.0, 3.0), rng.uniform(0.0, 3.0)}, {speed * std::cos(heading), speed * std::sin(heading)}});
    }
    const LinearCrowd crowd(peds, w);
    const TrialSpec spec = testkit::straight_task({0.0, 1.5}, {3.0, 1.5}, 6.0);
    const OracleGrid g = oracle_grid(w, spec, sim, oc);
    const OracleSolution oracle = solve_oracle(crowd, spec, sim, oc);
    const BruteForce lower = brute_force(crowd, spec, sim, g, false);
    const BruteForce upper = brute_force(crowd, spec, sim, g, true);
    SCOPED_TRACE("case " + std::to_string(k) + " (DYNCHAN_TEST_FIRST=" + std::to_string(k) + " DYNCHAN_TEST_COUNT=1): " +
                 describe(crowd, spec));
    const std::optional<int> found = oracle.outcome == Outcome::success ? std::optional<int>(oracle.cycles) : std::nullopt;
    // Every centre path of the brute force is a witness path of the oracle (or beaten by one).
    if (lower.arrival) {
      ASSERT_TRUE(found.has_value()) << "the brute force reaches the goal at cycle " << *lower.arrival;
      EXPECT_LE(*found, *lower.arrival);
    }
    // Every path of the oracle is a continuous path, which the optimistic search contains.
    if (found) {
      ASSERT_TRUE(upper.arrival.has_value()) << "the oracle reaches the goal at cycle " << *found;
      EXPECT_GE(*found, *upper.arrival);
      expect_valid_path(crowd, spec, sim, oracle);
      ++solved;
      if (lower.arrival && *lower.arrival == *found) ++same_as_brute;
      above_optimistic += *found - *upper.arrival;
      if (lower.arrival) below_conservative += *lower.arrival - *found;
    }
    if (oracle.outcome == Outcome::collision) {
      ++(oracle.cycles == 0 ? blocked : unavoidable);
      EXPECT_FALSE(lower.arrival.has_value());
      // The brute force's states are witnesses of the oracle too: they die no later.
      EXPECT_LE(lower.last_nonempty, oracle.cycles);
    }
  }
  std::printf("oracle: %d of %d crowds solved, %d in the conservative search's time, %d blocked at the start, %d "
              "unavoidable later; cycles above the optimistic search %d, below the conservative one %d (summed over the "
              "solved crowds)\n",
              solved, count, same_as_brute, blocked, unavoidable, above_optimistic, below_conservative);
}

/// A wall of standing pedestrians across x = 2 (1 m apart, beyond the grid at both ends) whose
/// three middle ones leave at t = 3 s; start (0, 5), goal (10, 5).
StandingCrowd wall_crowd(double opens_s) {
  std::vector<StandingCrowd::Standing> peds;
  for (double y = -2.0; y <= 12.0; y += 1.0) {
    const bool gate = y >= 4.0 && y <= 6.0;
    peds.push_back({{2.0, y}, 0.0, gate ? opens_s : 1e9});
  }
  return StandingCrowd(peds, {{0.0, 0.0}, {10.0, 10.0}});
}

TEST(Oracle, WaitsAtAWallThatOpensAtThreeSecondsAndThenDrivesStraight) {
  const SimConfig sim;
  const StandingCrowd crowd = wall_crowd(3.0);
  const TrialSpec spec = testkit::straight_task({0.0, 5.0}, {10.0, 5.0}, 60.0);
  const OracleSolution s = solve_oracle(crowd, spec, sim);
  ASSERT_EQ(s.outcome, Outcome::success) << s.reason;
  expect_valid_path(crowd, spec, sim, s);
  // Closed form: until t = 2.9 s (the last cycle the gate stands) the robot keeps 1 m from the
  // wall; the nearest it can be to the goal then is a cusp between two wall pedestrians,
  // (2 - sqrt(0.75), 4.5) or (.., 5.5); from there it drives straight at 0.12 m a cycle.
  const double dt = 0.1, step = 0.12;
  const Vec2 cusp{2.0 - std::sqrt(0.75), 4.5};
  const int cycles = 29 + static_cast<int>(std::ceil((distance(cusp, spec.goal) - sim.goal_tolerance_m) / step));
  EXPECT_GE(s.cycles, cycles);      // the oracle's paths are real: never faster than the exact minimum
  EXPECT_LE(s.cycles, cycles + 1);  // the grid error: at most one cycle here
  EXPECT_NEAR(s.cycles * dt, 9.9, 0.1 + 1e-9);
}

TEST(Oracle, TimesOutWhenTheWallNeverOpens) {
  const SimConfig sim;
  const StandingCrowd crowd = wall_crowd(1e9);
  const TrialSpec spec = testkit::straight_task({0.0, 5.0}, {10.0, 5.0}, 20.0);
  const OracleSolution s = solve_oracle(crowd, spec, sim);
  EXPECT_EQ(s.outcome, Outcome::timeout);
  EXPECT_EQ(s.cycles, 200);
  EXPECT_NE(s.reason.find("no collision-free path"), std::string::npos) << s.reason;
}

TEST(Oracle, TimesOutWhenTheGoalIsFartherThanTheTimeLimitAllows) {
  const SimConfig sim;
  const LinearCrowd empty({}, {{0.0, 0.0}, {10.0, 10.0}});
  // 9.5 m to the goal's tolerance at 0.12 m a cycle: 80 cycles, 8 s.
  EXPECT_EQ(solve_oracle(empty, testkit::straight_task({0.0, 5.0}, {10.0, 5.0}, 7.9), sim).outcome, Outcome::timeout);
  const TrialResult r = oracle_trial(empty, testkit::straight_task({0.0, 5.0}, {10.0, 5.0}, 8.0), sim);
  EXPECT_EQ(r.outcome, Outcome::success);
  EXPECT_NEAR(r.travel_time_s, 8.0, 1e-9);
  EXPECT_EQ(r.cycles, 80);
  EXPECT_GE(r.path_length_m, 9.5 - 1e-9);
  EXPECT_LE(r.path_length_m, 80 * 0.12 * (1 + 1e-9));
  EXPECT_EQ(r.min_distance_m, -1.0);  // nobody was ever present
}

TEST(Oracle, ReportsACollisionWhenThePedestrianStandsOnTheStart) {
  const SimConfig sim;
  const StandingCrowd crowd({{{0.5, 5.0}}}, {{0.0, 0.0}, {10.0, 10.0}});
  const TrialResult r = oracle_trial(crowd, testkit::straight_task({0.0, 5.0}, {10.0, 5.0}, 30.0), sim);
  EXPECT_EQ(r.outcome, Outcome::collision);
  EXPECT_EQ(r.cycles, 0);
  EXPECT_EQ(r.travel_time_s, 0.0);
  EXPECT_NEAR(r.min_distance_m, 0.5, 1e-12);
  EXPECT_NE(r.reason.find("start blocked"), std::string::npos) << r.reason;
  ASSERT_TRUE(r.collision.has_value());
  EXPECT_EQ(r.collision->collision_class, CollisionClass::start_blocked);
}

TEST(Oracle, ReportsAnUnavoidableCollisionWhenAWallFasterThanTheRobotSweepsTheWorkspace) {
  const SimConfig sim;
  std::vector<Pedestrian> wall;
  for (int i = 0; i <= 40; ++i) wall.push_back({PedId{i}, {-5.0 + 0.5 * i, 12.0}, {0.0, -2.0}});  // across the whole grid
  const LinearCrowd crowd(wall, {{0.0, 0.0}, {10.0, 10.0}});
  const OracleSolution s = solve_oracle(crowd, testkit::straight_task({0.0, 5.0}, {10.0, 5.0}, 30.0), sim);
  EXPECT_EQ(s.outcome, Outcome::collision);
  EXPECT_GT(s.cycles, 0);
  EXPECT_NE(s.reason.find("unavoidable"), std::string::npos) << s.reason;
  EXPECT_LT(distance(s.hit_point, s.hit_pedestrian.position), sim.collision_distance_m);
  const TrialResult r = oracle_trial(crowd, testkit::straight_task({0.0, 5.0}, {10.0, 5.0}, 30.0), sim);
  ASSERT_TRUE(r.collision.has_value());
  EXPECT_NE(r.collision->collision_class, CollisionClass::none);
  EXPECT_NEAR(r.travel_time_s, s.cycles / sim.control_hz, 1e-9);
}

TEST(Oracle, ScoresItsPathLikeTheSimulatorAndGivesTheSameResultsOnEveryThreadCount) {
  const SimConfig sim;
  CrowdSpec cs;
  cs.pedestrians = 12;
  cs.density_per_m2 = 0.08;
  std::vector<TrialSpec> specs;
  std::vector<std::shared_ptr<const CrowdSource>> crowds;
  for (int k = 0; k < 6; ++k) {
    const Scene scene = random_crowd(cs, testkit::test_seed() + static_cast<std::uint64_t>(k));
    TrialSpec spec = testkit::straight_task(scene.robot.position, scene.goal, 40.0);
    spec.index = k;
    specs.push_back(spec);
    crowds.push_back(std::make_shared<LinearCrowd>(scene.pedestrians, *scene.workspace));
  }
  const CrowdFactory factory = [&](const TrialSpec& s) { return crowds[static_cast<std::size_t>(s.index)]; };
  const auto one = run_named_trials(kOracleName, {}, specs, factory, sim, 1);
  const auto two = run_named_trials(kOracleName, {}, specs, factory, sim, 2);
  ASSERT_EQ(one.size(), specs.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].outcome, two[i].outcome);
    EXPECT_EQ(one[i].travel_time_s, two[i].travel_time_s);
    EXPECT_EQ(one[i].path_length_m, two[i].path_length_m);
    if (one[i].outcome != Outcome::success) continue;
    EXPECT_GE(one[i].min_distance_m, sim.collision_distance_m);
    EXPECT_LE(one[i].spl, 1.0);
    EXPECT_NEAR(one[i].travel_time_s, one[i].cycles / sim.control_hz, 1e-9);
    EXPECT_TRUE(one[i].plan_times_us.empty());
  }
}

TEST(Oracle, NamesItsParametersAndRefusesUnknownOnesOrABadCellSize) {
  EXPECT_EQ(named_planner_params(kOracleName), (std::vector<NamedParam>{{"cell_m", 0.05}}));
  const std::vector<NamedParam> finer{{"cell_m", 0.025}};
  EXPECT_EQ(oracle_config(finer).cell_m, 0.025);
  const std::vector<NamedParam> unknown{{"horizon_s", 3.0}}, zero{{"cell_m", 0.0}};
  EXPECT_THROW(oracle_config(unknown), std::invalid_argument);
  EXPECT_THROW(oracle_config(zero), std::invalid_argument);
  EXPECT_THROW(named_planner_params("no-such-planner"), std::invalid_argument);
  const auto names = planner_and_oracle_names();
  EXPECT_EQ(names.back(), kOracleName);
}

TEST(Oracle, RefusesAGridBeyondItsCellLimit) {
  const SimConfig sim;
  const LinearCrowd huge({}, {{0.0, 0.0}, {1e5, 1e5}});
  EXPECT_THROW(solve_oracle(huge, testkit::straight_task({0.0, 5.0}, {10.0, 5.0}, 10.0), sim), std::invalid_argument);
}

}  // namespace
}  // namespace dynchan::sim

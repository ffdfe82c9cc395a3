// SPDX-License-Identifier: MIT
// The planners that predict take the pedestrians' future from the observation's predictor: told by
// a predictor that everyone walks with velocity w, they decide as if they had observed w.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "dynchan/planners/registry.hpp"

namespace dynchan::planners {
namespace {

// Predicts each pedestrian i along scripted[i] instead of its observed velocity.
class ScriptedPredictor final : public sim::Predictor {
 public:
  explicit ScriptedPredictor(std::vector<Vec2> velocities) : velocities_(std::move(velocities)) {}
  [[nodiscard]] sim::Prediction kind() const override { return sim::Prediction::truth; }
  void predict(std::span<const Pedestrian> pedestrians, double ahead_s, std::vector<Vec2>& out) const override {
    out.resize(pedestrians.size());
    for (std::size_t i = 0; i < pedestrians.size(); ++i) out[i] = pedestrians[i].position + velocities_[i] * ahead_s;
  }

 private:
  std::vector<Vec2> velocities_;
};

std::string describe(const std::vector<Pedestrian>& peds, const std::vector<Vec2>& scripted) {
  std::ostringstream s;
  for (std::size_t i = 0; i < peds.size(); ++i) {
    s << "{id " << peds[i].id.value << " at (" << peds[i].position.x << ", " << peds[i].position.y << ") observed ("
      << peds[i].velocity.x << ", " << peds[i].velocity.y << ") predicted (" << scripted[i].x << ", " << scripted[i].y
      << ")} ";
  }
  return s.str();
}

class PlannersThatPredict : public ::testing::TestWithParam<std::string> {};

TEST_P(PlannersThatPredict, DecideOnThePredictorsFutureNotOnTheObservedVelocities) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> pos(-6.0, 6.0), vel(-1.5, 1.5);
  int differ = 0;
  for (int scene = 0; scene < 40; ++scene) {
    std::vector<Pedestrian> observed, as_predicted;
    std::vector<Vec2> scripted;
    for (int i = 0; i < 6; ++i) {
      const Pedestrian p{PedId{i}, {pos(rng) + 6.0, pos(rng)}, {vel(rng), vel(rng)}};
      const Vec2 w{vel(rng), vel(rng)};
      observed.push_back(p);
      scripted.push_back(w);
      as_predicted.push_back({p.id, p.position, w});
    }
    const ScriptedPredictor predictor(scripted);
    sim::CarState robot;
    robot.speed_mps = 0.8;
    const sim::RobotLimits limits;
    const Workspace area{{-10, -10}, {20, 10}};
    const Observation told{1.0, robot, limits, {14.0, 0.0}, observed, area, &predictor};
    const Observation seen{1.0, robot, limits, {14.0, 0.0}, as_predicted, area, nullptr};
    const auto a = make_planner(GetParam());
    const auto b = make_planner(GetParam());
    a->reset(5);
    b->reset(5);
    const Decision da = a->decide(told);
    const Decision db = b->decide(seen);
    const std::string input = describe(observed, scripted);
    EXPECT_EQ(da.status, db.status) << "scene " << scene << ": " << input;
    // The velocity planners divide the prediction by their look-ahead: equal to rounding.
    EXPECT_NEAR(da.command.speed_mps, db.command.speed_mps, 1e-9) << "scene " << scene << ": " << input;
    EXPECT_NEAR(da.command.steering_rad, db.command.steering_rad, 1e-9) << "scene " << scene << ": " << input;
    // And the observed velocities alone would have given another decision in some scenes.
    const auto c = make_planner(GetParam());
    c->reset(5);
    const Observation plain{1.0, robot, limits, {14.0, 0.0}, observed, area, nullptr};
    const Decision dc = c->decide(plain);
    differ += dc.status != da.status || std::abs(dc.command.speed_mps - da.command.speed_mps) > 1e-6 ||
              std::abs(dc.command.steering_rad - da.command.steering_rad) > 1e-6;
  }
  EXPECT_GT(differ, 0) << "the scripted futures never changed a decision: the test shows nothing";
}

INSTANTIATE_TEST_SUITE_P(VelocityObstaclesAndRollouts, PlannersThatPredict,
                         ::testing::Values("gvo", "wait-and-go", "orca"), [](const auto& info) {
                           std::string s = info.param;
                           for (char& ch : s)
                             if (ch == '-') ch = '_';
                           return s;
                         });

TEST(EffectiveVelocities, OfTheConstantVelocityPredictorAreTheObservedOnesExactly) {
  const std::vector<Pedestrian> peds{{PedId{1}, {0.1, 0.7}, {0.3, -1.1}}, {PedId{2}, {1e6, -3.0}, {1.0 / 3.0, 0.0}}};
  std::vector<Vec2> out;
  sim::constant_velocity_predictor().effective_velocities(peds, 2.0, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0], peds[0].velocity);
  EXPECT_EQ(out[1], peds[1].velocity);
  std::vector<Pedestrian> modelled;
  sim::with_effective_velocities(sim::constant_velocity_predictor(), peds, 5.0, modelled);
  ASSERT_EQ(modelled.size(), 2u);
  EXPECT_EQ(modelled[1].position, peds[1].position);
  EXPECT_EQ(modelled[1].velocity, peds[1].velocity);
}

TEST(EffectiveVelocities, AreTheMeanVelocityOfThePredictionOverTheLookAhead) {
  const std::vector<Pedestrian> peds{{PedId{1}, {2.0, 1.0}, {9.0, 9.0}}};
  const ScriptedPredictor predictor({{0.5, -0.25}});
  std::vector<Vec2> out;
  predictor.effective_velocities(peds, 4.0, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].x, 0.5, 1e-12);
  EXPECT_NEAR(out[0].y, -0.25, 1e-12);
  predictor.effective_velocities(peds, 0.0, out);  // no look-ahead: the velocity now
  EXPECT_EQ(out[0], peds[0].velocity);
  EXPECT_THROW(predictor.effective_velocities(peds, -1.0, out), std::invalid_argument);
  EXPECT_THROW(sim::constant_velocity_predictor().effective_velocities(peds, std::nan(""), out), std::invalid_argument);
}

}  // namespace
}  // namespace dynchan::planners

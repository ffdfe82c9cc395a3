// SPDX-License-Identifier: MIT
#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "dynchan/sim/prediction.hpp"
#include "dynchan/trials/trial.hpp"
#include "testkit/sim_fixtures.hpp"

namespace dynchan::sim {
namespace {

// A crowd whose pedestrians turn: each walks +x for 2 s, then +y. Pedestrian 3 leaves after 1 s.
class TurningCrowd final : public CrowdSource {
 public:
  [[nodiscard]] std::string name() const override { return "turning"; }
  [[nodiscard]] Workspace workspace() const override { return {{-10, -10}, {10, 10}}; }
  [[nodiscard]] double t_first_s() const override { return 0.0; }
  [[nodiscard]] double t_last_s() const override { return 100.0; }
  void observe(double t, std::vector<Pedestrian>& out) const override {
    out.clear();
    for (int id : {2, 1, 3}) {  // deliberately not sorted by id
      if (id == 3 && t > 1.0) continue;
      const Vec2 start{0.0, static_cast<double>(id)};
      const Vec2 p = t <= 2.0 ? start + Vec2{t, 0.0} : start + Vec2{2.0, t - 2.0};
      out.push_back({PedId{id}, p, t < 2.0 ? Vec2{1.0, 0.0} : Vec2{0.0, 1.0}});
    }
  }
};

TEST(Prediction, ConstantVelocityMovesEveryPedestrianAlongItsVelocity) {
  const std::vector<Pedestrian> peds{{PedId{4}, {1.0, 2.0}, {0.5, -1.0}}, {PedId{9}, {0.0, 0.0}, {0.0, 0.0}}};
  std::vector<Vec2> out;
  constant_velocity_predictor().predict(peds, 2.0, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0], (Vec2{2.0, 0.0}));
  EXPECT_EQ(out[1], (Vec2{0.0, 0.0}));
}

TEST(Prediction, TruthGivesTheCrowdsOwnFuturePositionsMatchedById) {
  const TurningCrowd crowd;
  TruthPredictor truth(crowd);
  truth.set_now(1.0);
  std::vector<Pedestrian> now;
  crowd.observe(1.0, now);  // 2, 1, 3 at t = 1
  std::vector<Vec2> out;
  truth.predict(now, 2.0, out);  // t = 3: turned; pedestrian 3 has left
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0], (Vec2{2.0, 3.0}));  // id 2: (0,2) + (2,0) + (0,1)
  EXPECT_EQ(out[1], (Vec2{2.0, 2.0}));  // id 1
  EXPECT_EQ(out[2], (Vec2{3.0, 3.0}));  // id 3 gone: constant velocity from (1,3) at (1,0) m/s
  std::vector<Vec2> cv;
  constant_velocity_predictor().predict(now, 2.0, cv);
  EXPECT_EQ(cv[0], (Vec2{3.0, 2.0}));  // the linear model misses the turn
}

TEST(Prediction, PredictCrowdFillsOneRowPerTimeStepStartingWithThePresent) {
  const std::vector<Pedestrian> peds{{PedId{1}, {0.0, 0.0}, {1.0, 0.0}}, {PedId{2}, {5.0, 5.0}, {0.0, -1.0}}};
  PredictedCrowd grid;
  predict_crowd(constant_velocity_predictor(), peds, 0.5, 4, grid);
  EXPECT_EQ(grid.count, 2u);
  EXPECT_EQ(grid.steps, 4);
  ASSERT_EQ(grid.positions.size(), 10u);
  for (int k = 0; k <= 4; ++k) {
    EXPECT_EQ(grid.at(k, 0), (Vec2{0.5 * k, 0.0})) << "row " << k;
    EXPECT_EQ(grid.at(k, 1), (Vec2{5.0, 5.0 - 0.5 * k})) << "row " << k;
    EXPECT_DOUBLE_EQ(grid.time_s(k), 0.5 * k);
  }
  EXPECT_THROW(predict_crowd(constant_velocity_predictor(), peds, 0.0, 4, grid), std::invalid_argument);
  EXPECT_THROW(predict_crowd(constant_velocity_predictor(), peds, 0.1, -1, grid), std::invalid_argument);
}

TEST(Prediction, NamesParseBackAndAnUnknownNameIsRefusedWithTheChoices) {
  EXPECT_EQ(parse_prediction(to_string(Prediction::truth)), Prediction::truth);
  EXPECT_EQ(parse_prediction("cv"), Prediction::constant_velocity);
  try {
    parse_prediction("oracle");
    FAIL() << "accepted 'oracle'";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cv, truth"), std::string::npos) << e.what();
  }
}

// A planner that records the predictor it was handed.
class RecordingPlanner final : public planners::Planner {
 public:
  [[nodiscard]] std::string_view name() const override { return "recording"; }
  [[nodiscard]] std::vector<NamedParam> params() const override { return {}; }
  void reset(std::uint64_t) override {}
  planners::Decision decide(const planners::Observation& obs) override {
    kinds.push_back(planners::predictor_of(obs).kind());
    return planners::Decision{};
  }
  std::vector<Prediction> kinds;
};

TEST(Prediction, ATrialHandsItsPlannerThePredictorItsConfigNames) {
  const TurningCrowd crowd;
  TrialSpec spec = testkit::straight_task({-9.0, -9.0}, {9.0, -9.0}, 0.3);
  for (Prediction p : {Prediction::constant_velocity, Prediction::truth}) {
    SimConfig config;
    config.prediction = p;
    RecordingPlanner planner;
    run_trial(crowd, planner, spec, config);
    ASSERT_FALSE(planner.kinds.empty());
    for (Prediction k : planner.kinds) EXPECT_EQ(k, p);
  }
}

}  // namespace
}  // namespace dynchan::sim

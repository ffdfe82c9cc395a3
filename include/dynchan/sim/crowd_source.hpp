// SPDX-License-Identifier: MIT
// The crowds a robot drives through: the interface the trials and the truth predictor read, a
// replayed data set and the synthetic crowd of the observability experiment.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dynchan/datasets/datasets.hpp"
#include "dynchan/scene.hpp"
#include "dynchan/sim/synthetic_crowd.hpp"

namespace dynchan::sim {

/// A crowd the robot drives through: a replayed data set or a synthetic crowd.
class CrowdSource {
 public:
  virtual ~CrowdSource() = default;
  /// Name for reports, e.g. "eth_univ" or "synthetic".
  [[nodiscard]] virtual std::string name() const = 0;
  /// The workspace: the bounding rectangle of all pedestrian positions.
  [[nodiscard]] virtual Workspace workspace() const = 0;
  /// First and last time of the crowd's own clock (s).
  [[nodiscard]] virtual double t_first_s() const = 0;
  [[nodiscard]] virtual double t_last_s() const = 0;
  /// Pedestrians present at time t of the crowd's clock (s); `out` is overwritten.
  virtual void observe(double t_s, std::vector<Pedestrian>& out) const = 0;
};

/// A recorded data set replayed on a cyclic timeline (the first frame follows the last).
class DatasetCrowd final : public CrowdSource {
 public:
  /// Throws std::invalid_argument for data every planner would refuse in each trial: a position or
  /// a speed (between two samples) beyond kMaxSceneValue, or a workspace of no width or no height.
  explicit DatasetCrowd(Dataset dataset);
  [[nodiscard]] std::string name() const override { return dataset_.name(); }
  [[nodiscard]] Workspace workspace() const override { return dataset_.bbox(); }
  [[nodiscard]] double t_first_s() const override { return dataset_.t_first_s(); }
  [[nodiscard]] double t_last_s() const override { return dataset_.t_last_s(); }
  void observe(double t_s, std::vector<Pedestrian>& out) const override;
  [[nodiscard]] const Dataset& dataset() const { return dataset_; }

 private:
  Dataset dataset_;
};

/// The synthetic crowd of the observability experiment, valid on [0, config.duration_s].
class SyntheticCrowdSource final : public CrowdSource {
 public:
  SyntheticCrowdSource(const SyntheticCrowdConfig& config, std::uint64_t seed);
  [[nodiscard]] std::string name() const override { return "synthetic"; }
  [[nodiscard]] Workspace workspace() const override { return crowd_.workspace(); }
  [[nodiscard]] double t_first_s() const override { return 0.0; }
  [[nodiscard]] double t_last_s() const override { return crowd_.config().duration_s; }
  void observe(double t_s, std::vector<Pedestrian>& out) const override;
  [[nodiscard]] const SyntheticCrowd& crowd() const { return crowd_; }

 private:
  SyntheticCrowd crowd_;
};

}  // namespace dynchan::sim

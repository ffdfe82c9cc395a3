// SPDX-License-Identifier: MIT
// Fuzzes plan() with crowds decoded from raw bytes: counts, ids and doubles, where each double is
// drawn from one of several families (any bit pattern including NaN, infinities and subnormals;
// small; around 1e6; about 1e-9; zero; up to 1e9; a repeat of an earlier value, so that positions
// coincide; any finite double). plan() must reject an invalid scene or config with
// std::invalid_argument, and must answer a valid one with ok or no_path and finite numbers.
#include <fuzzer/FuzzedDataProvider.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "dynchan/planner/config.hpp"
#include "dynchan/planner/plan.hpp"
#include "fuzz_support.hpp"
#include "testkit/testkit.hpp"

namespace {

class Decoder {
 public:
  Decoder(const std::uint8_t* data, std::size_t size) : fdp_(data, size) {}

  double number() {
    double v = 0.0;
    switch (fdp_.ConsumeIntegral<std::uint8_t>() % 8) {
      case 0: v = std::bit_cast<double>(fdp_.ConsumeIntegral<std::uint64_t>()); break;
      case 1: v = fdp_.ConsumeFloatingPointInRange<double>(-10.0, 10.0); break;
      case 2: v = 1e6 + fdp_.ConsumeFloatingPointInRange<double>(-10.0, 10.0); break;
      case 3: v = fdp_.ConsumeFloatingPointInRange<double>(-1e-9, 1e-9); break;
      case 4: v = 0.0; break;
      case 5: v = fdp_.ConsumeFloatingPointInRange<double>(-1e9, 1e9); break;
      case 6: v = seen_.empty() ? 1.0 : seen_[fdp_.ConsumeIntegralInRange<std::size_t>(0, seen_.size() - 1)]; break;
      default: v = fdp_.ConsumeFloatingPoint<double>(); break;
    }
    seen_.push_back(v);
    return v;
  }
  dynchan::Vec2 vec() {
    const double x = number();
    return {x, number()};
  }
  bool flag() { return fdp_.ConsumeBool(); }
  int count(int hi) { return fdp_.ConsumeIntegralInRange<int>(0, hi); }
  /// Mostly the sequential id; sometimes any id >= 0 (clashes included); rarely any id at all (a negative
  /// one is refused, so it must stay rare for most scenes of many pedestrians to reach the planner).
  std::int64_t id(std::int64_t sequential) {
    const int pick = fdp_.ConsumeIntegralInRange<int>(0, 63);
    if (pick == 0) return fdp_.ConsumeIntegral<std::int64_t>();
    if (pick < 8) return fdp_.ConsumeIntegralInRange<std::int64_t>(0, std::numeric_limits<std::int64_t>::max());
    return sequential;
  }

 private:
  FuzzedDataProvider fdp_;
  std::vector<double> seen_;
};

bool bounded(double x) { return std::abs(x) <= dynchan::kMaxSceneValue; }  // false for NaN
bool finite(dynchan::Vec2 v) { return bounded(v.x) && bounded(v.y); }

/// The scene is valid as plan() documents it: finite numbers within kMaxSceneValue, speed >= 0, start != goal, an
/// ordered workspace, distinct ids >= 0.
bool valid(const dynchan::Scene& s) {
  if (!finite(s.robot.position) || !finite(s.goal) || !bounded(s.robot.heading_rad) ||
      !bounded(s.robot.speed_mps) || s.robot.speed_mps < 0.0 || s.robot.position == s.goal)
    return false;
  if (s.workspace && (!finite(s.workspace->min) || !finite(s.workspace->max) ||
                      !(s.workspace->min.x < s.workspace->max.x) || !(s.workspace->min.y < s.workspace->max.y)))
    return false;
  std::set<std::int64_t> ids;
  for (const dynchan::Pedestrian& p : s.pedestrians) {
    if (!finite(p.position) || !finite(p.velocity) || p.id.value < 0 || !ids.insert(p.id.value).second) return false;
  }
  return true;
}

/// The scene as `dynchan plan` JSON, with the config as its "params".
std::string describe(const dynchan::Scene& scene, const dynchan::PlannerConfig& config) {
  std::string text = dynchan::testkit::describe(scene);
  text.pop_back();  // the closing brace
  text += ", \"params\": {";
  char buf[96];
  for (const auto& f : dynchan::PlannerConfig::fields()) {
    std::snprintf(buf, sizeof buf, "%s\"%s\": %.17g", f.name == "r_obs" ? "" : ", ", std::string(f.name).c_str(),
                  f.get(config));
    text += buf;
  }
  return text + "}}";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Decoder in(data, size);
  dynchan::Scene scene;
  scene.robot.position = in.vec();
  scene.robot.heading_rad = in.number();
  scene.robot.speed_mps = in.flag() ? std::abs(in.number()) : in.number();
  scene.goal = in.vec();
  if (in.flag()) scene.workspace = dynchan::Workspace{in.vec(), in.vec()};
  const int n = in.count(200);
  for (int i = 0; i < n; ++i) {
    const std::int64_t id = in.id(i + 1);
    const dynchan::Vec2 p = in.vec();
    scene.pedestrians.push_back({dynchan::PedId{id}, p, in.vec()});
  }
  dynchan::PlannerConfig config;
  if (in.flag()) {
    for (const auto& f : dynchan::PlannerConfig::fields()) {
      if (!in.flag()) continue;
      // A count holds whole numbers only: a value it cannot hold is not tried.
      const double x = in.number();
      if (!f.integer() || (std::isfinite(x) && x == std::floor(x) && std::abs(x) <= 1e9)) f.set(config, x);
    }
  }
  bool config_ok = true;
  try {
    dynchan::validate(config);
  } catch (const std::invalid_argument&) {
    config_ok = false;
  }
  dynchan::PlanResult result;
  try {
    result = dynchan::plan(scene, config);
  } catch (const std::invalid_argument& e) {
    if (config_ok && valid(scene))
      dynchan::fuzz::fail(std::string("plan() rejected a valid scene: ") + e.what() + "\nscene: " +
                          describe(scene, config));
    return 0;
  }
  if (!config_ok || !valid(scene))
    dynchan::fuzz::fail("plan() accepted an invalid scene or config\nscene: " + describe(scene, config));
  const std::string problem = dynchan::testkit::hostile::check_result(result);
  if (!problem.empty()) dynchan::fuzz::fail(problem + "\nscene: " + describe(scene, config));
  return 0;
}

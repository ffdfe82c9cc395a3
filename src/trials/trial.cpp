// SPDX-License-Identifier: MIT
#include "dynchan/trials/trial.hpp"

#include "dynchan/stats.hpp"
#include "dynchan/text.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>

namespace dynchan::sim {

namespace {

void check_interval(double interval_s) {
  if (!(interval_s > 0.0) || !std::isfinite(interval_s)) {
    throw std::invalid_argument("start interval must be a finite number > 0");
  }
}

}  // namespace

double paper_schedule_size(const CrowdSource& crowd, double interval_s) {
  check_interval(interval_s);
  const double span = crowd.t_last_s() - crowd.t_first_s();
  // Start times t_first + k * interval for every k with t < t_last, and always k = 0.
  return 4.0 * std::max(1.0, std::ceil(span / interval_s));
}

std::vector<TrialSpec> paper_schedule(const CrowdSource& crowd, double interval_s, std::uint64_t seed,
                                      std::size_t max_trials) {
  check_interval(interval_s);
  if (!(crowd.t_last_s() > crowd.t_first_s())) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "every observation is at one time (t = %g s): a trial's time limit is the recording's span, "
                  "which is zero",
                  crowd.t_first_s());
    throw std::invalid_argument(text);
  }
  const double size = std::min(paper_schedule_size(crowd, interval_s), static_cast<double>(max_trials));
  if (size > static_cast<double>(kMaxScheduleTrials)) {
    char text[160];
    std::snprintf(text, sizeof text, "the schedule would have %.4g trials (a start every %g s over %g s): more than %zu",
                  size, interval_s, crowd.t_last_s() - crowd.t_first_s(), kMaxScheduleTrials);
    throw std::invalid_argument(text);
  }
  const Workspace w = crowd.workspace();
  const Vec2 mid = (w.min + w.max) * 0.5;
  // The four boundary midpoints, each to its antipode: left->right, bottom->top, right->left, top->bottom.
  const std::array<std::pair<Vec2, Vec2>, 4> tasks{{{{w.min.x, mid.y}, {w.max.x, mid.y}},
                                                    {{mid.x, w.min.y}, {mid.x, w.max.y}},
                                                    {{w.max.x, mid.y}, {w.min.x, mid.y}},
                                                    {{mid.x, w.max.y}, {mid.x, w.min.y}}}};
  const double span = crowd.t_last_s() - crowd.t_first_s();
  std::vector<TrialSpec> specs;
  for (int k = 0; specs.size() < max_trials; ++k) {
    const double t = crowd.t_first_s() + k * interval_s;
    if (t >= crowd.t_last_s() && k > 0) break;
    for (const auto& [start, goal] : tasks) {
      if (specs.size() == max_trials) break;
      TrialSpec s;
      s.index = static_cast<int>(specs.size());
      s.start_time_s = t;
      s.start = start;
      s.goal = goal;
      s.heading_rad = std::atan2(goal.y - start.y, goal.x - start.x);
      s.time_limit_s = span;
      s.seed = seed + static_cast<std::uint64_t>(s.index);
      specs.push_back(s);
    }
  }
  return specs;
}

TrialSpec synthetic_trial(const SyntheticCrowdConfig& config, int index, std::uint64_t seed, double warmup_s,
                          double time_limit_s) {
  if (index < 0 || static_cast<std::size_t>(index) >= kMaxScheduleTrials) {
    throw std::invalid_argument("trial index must be in [0, " + std::to_string(kMaxScheduleTrials - 1) + "]");
  }
  if (!(std::isfinite(warmup_s) && warmup_s >= 0.0)) throw std::invalid_argument("warm-up must be a finite number >= 0 s");
  if (!(std::isfinite(time_limit_s) && time_limit_s > 0.0)) throw std::invalid_argument("time limit must be a finite number > 0 s");
  SyntheticCrowdConfig geometry_only = config;  // the task depends on the geometry alone
  geometry_only.duration_s = 0.0;
  const SyntheticCrowd probe(geometry_only, seed);
  const CrowdTask task = probe.task(index % 2 == 0 ? CrowdTaskDirection::lower_right_to_upper_left
                                                   : CrowdTaskDirection::upper_left_to_lower_right);
  TrialSpec s;
  s.index = index;
  s.start_time_s = warmup_s;
  s.start = task.start;
  s.goal = task.goal;
  s.heading_rad = task.heading_rad;
  s.time_limit_s = time_limit_s;
  s.seed = seed + static_cast<std::uint64_t>(index);
  return s;
}

std::vector<TrialSpec> synthetic_schedule(const SyntheticCrowdConfig& config, int count, std::uint64_t seed,
                                          double warmup_s, double time_limit_s) {
  if (count < 0 || static_cast<std::size_t>(count) > kMaxScheduleTrials) {
    throw std::invalid_argument("trial count must be in [0, " + std::to_string(kMaxScheduleTrials) + "]");
  }
  std::vector<TrialSpec> specs;
  for (int i = 0; i < count; ++i) specs.push_back(synthetic_trial(config, i, seed, warmup_s, time_limit_s));
  return specs;
}

void validate(const SimConfig& c) {
  const auto check = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("simulation parameter ") + what);
  };
  // A control step is at most 10,000 s long (RobotState's step), so the rate is at least 1e-4 Hz.
  check(std::isfinite(c.control_hz) && c.control_hz >= 1e-4 && c.control_hz <= 1000.0,
        "control_hz must be in [0.0001, 1000] Hz");
  check(std::isfinite(c.goal_tolerance_m) && c.goal_tolerance_m > 0.0, "goal_tolerance_m must be > 0");
  check(std::isfinite(c.collision_distance_m) && c.collision_distance_m > 0.0, "collision_distance_m must be > 0");
  check(std::isfinite(c.personal_space_m) && c.personal_space_m > 0.0, "personal_space_m must be > 0");
  check(!std::isnan(c.sensor_range_m) && c.sensor_range_m > 0.0, "sensor_range_m must be > 0");
  validate(c.robot);
  validate(c.pursuit);
}

std::string_view to_string(Outcome outcome) {
  switch (outcome) {
    case Outcome::success:
      return "success";
    case Outcome::collision:
      return "collision";
    case Outcome::timeout:
      return "timeout";
    case Outcome::error:
      return "error";
  }
  return "unknown";
}

namespace {

bool finite_state(const CarState& s) {
  return is_finite(s.position) && std::isfinite(s.heading_rad) && std::isfinite(s.speed_mps) &&
         std::isfinite(s.steering_rad);
}

// Only finiteness: pure_pursuit() itself rejects mismatched or decreasing time stamps, naming them.
bool finite_path(const TimedPath& p) {
  return std::all_of(p.points.begin(), p.points.end(), [](Vec2 v) { return is_finite(v); }) &&
         std::all_of(p.times_s.begin(), p.times_s.end(), [](double t) { return std::isfinite(t); });
}

}  // namespace

int trial_cycles(const TrialSpec& spec, const SimConfig& config) {
  const double cycles = std::ceil(spec.time_limit_s / (1.0 / config.control_hz));  // as the step counts time
  if (!(cycles >= 0.0 && cycles <= kMaxTrialCycles)) {
    throw std::invalid_argument("a trial of " + format_number(spec.time_limit_s) + " s at " + format_number(config.control_hz) +
                                " Hz would run more than 1e9 control cycles");
  }
  return static_cast<int>(cycles);
}

namespace {

/// Who closed in: the speed at which each of robot and pedestrian moved towards the other. A
/// replayed crowd does not see the robot, so a pedestrian may walk into a robot that stands still.
std::string collision_reason(const CarState& robot, const Pedestrian& p) {
  const double d = distance(p.position, robot.position);
  const Vec2 towards = d > 0.0 ? (p.position - robot.position) / d : Vec2{};
  const auto shown = [](double v) { return std::abs(v) < 0.005 ? 0.0 : v; };  // never "-0.00"
  const double robot_closing = shown(dot(car_velocity(robot), towards));
  const double pedestrian_closing = shown(-dot(p.velocity, towards));
  char text[200];
  std::snprintf(text, sizeof text,
                "pedestrian %lld within %.3f m; closing speed: robot %.2f m/s, pedestrian %.2f m/s",
                static_cast<long long>(p.id.value), d, robot_closing, pedestrian_closing);
  return text;
}

}  // namespace

namespace {

/// One trial, cycle by cycle: score the instant, sense, decide, drive.
class TrialRun {
 public:
  TrialRun(const CrowdSource& crowd, planners::Planner& planner, const TrialSpec& spec, const SimConfig& config,
           const StepObserver& observer)
      : crowd_(crowd), planner_(planner), spec_(spec), config_(config), observer_(observer), truth_(crowd),
        dt_(1.0 / config.control_hz) {
    r_.spec = spec;
    planner_.reset(spec.seed);
    max_cycles_ = trial_cycles(spec, config);
    state_.position = spec.start;
    state_.heading_rad = spec.heading_rad;
    predictor_ = config.prediction == Prediction::truth ? static_cast<const Predictor*>(&truth_) : &constant_velocity_predictor();
  }

  TrialResult run() {
    for (int cycle = 0;; ++cycle) {
      const double t = cycle * dt_;
      crowd_.observe(spec_.start_time_s + t, present_);
      if (ended(cycle, t)) break;
      sense(t);
      planners::Decision decision;
      if (!decide(cycle, t, decision)) break;
      if (!drive(cycle, t, decision)) break;
    }
    return result();
  }

 private:
  void finish(Outcome o, int cycle, std::string reason = {}) {
    r_.outcome = o;
    r_.reason = std::move(reason);
    r_.travel_time_s = cycle * dt_;
    r_.final_state = state_;
  }

  // Scores this instant (closeness to everyone present, sensed or not); true when the trial ends
  // here: a collision, the goal reached, or the time up.
  bool ended(int cycle, double t) {
    double nearest = std::numeric_limits<double>::infinity();
    const Pedestrian* closest = nullptr;
    for (const Pedestrian& p : present_) {
      if (const double d = distance(p.position, state_.position); d < nearest) {
        nearest = d;
        closest = &p;
      }
    }
    r_.min_distance_m = std::min(r_.min_distance_m, nearest);
    if (nearest < config_.collision_distance_m) {
      finish(Outcome::collision, cycle, collision_reason(state_, *closest));
      r_.collision = classify_collision(crowd_, CollisionEvent{spec_.start_time_s, spec_.start, t, dt_, state_, *closest});
      return true;
    }
    if (distance(state_.position, spec_.goal) <= config_.goal_tolerance_m) {
      finish(Outcome::success, cycle);
      return true;
    }
    if (cycle >= max_cycles_) {
      finish(Outcome::timeout, cycle);
      return true;
    }
    if (nearest < config_.personal_space_m) r_.personal_space_s += dt_;
    return false;
  }

  // The pedestrians within the sensor range, and the truth predictor set to now.
  void sense(double t) {
    sensed_.clear();
    for (const Pedestrian& p : present_) {
      if (distance(p.position, state_.position) <= config_.sensor_range_m) sensed_.push_back(p);
    }
    truth_.set_now(spec_.start_time_s + t);
  }

  // The planner's decision, timed; false when the planner threw (the trial ends in an error).
  bool decide(int cycle, double t, planners::Decision& decision) {
    planners::Observation obs{t, state_, config_.robot, spec_.goal, sensed_, crowd_.workspace(), predictor_,
                               config_.goal_tolerance_m};
    const auto t0 = std::chrono::steady_clock::now();
    try {
      decision = planner_.decide(obs);
    } catch (const std::exception& e) {
      finish(Outcome::error, cycle, std::string("planner failed: ") + e.what());
      return false;
    }
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    r_.plan_times_us.push_back(us);
    plan_sum_ += us;
    r_.plan_time_max_us = std::max(r_.plan_time_max_us, us);
    peds_sum_ += static_cast<double>(sensed_.size());
    r_.peds_per_cycle.push_back(static_cast<int>(sensed_.size()));
    ++r_.cycles;
    if (!decision.ok()) ++r_.no_solution_cycles;
    r_.planner_status = to_string(decision.status);
    return true;
  }

  // The decision's command (a path is tracked by pure pursuit), shown to the observer, then one
  // step of the car; false when the trial ends in an error (a non-finite path, command or state).
  bool drive(int cycle, double t, const planners::Decision& decision) {
    Command command = decision.command;
    std::optional<std::string> failure;
    try {
      if (decision.kind == planners::Decision::Kind::path) {
        if (!finite_path(decision.path)) throw std::runtime_error("planner returned a non-finite path");
        // A new path every cycle: project afresh (the progress hint is only valid on one path).
        const PursuitResult pr = pure_pursuit(state_, decision.path, config_.robot, config_.pursuit);
        command = pr.command;
      }
      if (std::isnan(command.speed_mps) || std::isnan(command.steering_rad)) {
        throw std::runtime_error("planner returned a NaN command");
      }
    } catch (const std::exception& e) {
      failure = e.what();
    }
    if (observer_) observer_(StepRecord{t, &state_, present_, sensed_, &decision, &planner_, &command});
    if (failure) {
      finish(Outcome::error, cycle, *failure);
      return false;
    }
    try {
      const Vec2 before = state_.position;
      state_ = step(state_, command, config_.robot, dt_);
      if (!finite_state(state_)) throw std::runtime_error("robot state became non-finite");
      r_.path_length_m += distance(before, state_.position);
    } catch (const std::exception& e) {
      finish(Outcome::error, cycle, e.what());
      return false;
    }
    return true;
  }

  // The per-trial means, the minimum distance (-1: nobody was ever present) and the SPL.
  TrialResult result() {
    if (r_.cycles > 0) {
      r_.plan_time_mean_us = plan_sum_ / r_.cycles;
      r_.peds_mean = peds_sum_ / r_.cycles;
    }
    if (!std::isfinite(r_.min_distance_m)) r_.min_distance_m = -1.0;  // nobody was ever present
    if (r_.outcome == Outcome::success) {
      const double straight = distance(spec_.start, spec_.goal);
      r_.spl = straight / std::max(straight, r_.path_length_m);
    }
    return std::move(r_);
  }

  const CrowdSource& crowd_;
  planners::Planner& planner_;
  const TrialSpec& spec_;
  const SimConfig& config_;
  const StepObserver& observer_;
  TruthPredictor truth_;
  const Predictor* predictor_ = nullptr;
  double dt_;
  int max_cycles_ = 0;
  TrialResult r_;
  CarState state_;
  std::vector<Pedestrian> present_;
  std::vector<Pedestrian> sensed_;
  double peds_sum_ = 0.0;
  double plan_sum_ = 0.0;
};

}  // namespace

TrialResult run_trial(const CrowdSource& crowd, planners::Planner& planner, const TrialSpec& spec, const SimConfig& config,
                      const StepObserver& observer) {
  validate(config);
  return TrialRun(crowd, planner, spec, config, observer).run();
}

std::vector<TrialResult> run_trials_in_parallel(const std::vector<TrialSpec>& specs, const CrowdFactory& crowds,
                                                const TrialRunner& run, int jobs,
                                                const std::function<void(int, int)>& progress) {
  std::vector<TrialResult> results(specs.size());
  std::atomic<std::size_t> next{0};
  std::atomic<int> done{0};
  std::mutex progress_mutex;
  const auto worker = [&]() {
    for (std::size_t i = next++; i < specs.size(); i = next++) {
      try {
        const auto crowd = crowds(specs[i]);
        results[i] = run(*crowd, specs[i], i);
      } catch (const std::exception& e) {
        // A trial that cannot even start is recorded as an error; the others go on.
        results[i] = TrialResult{};
        results[i].spec = specs[i];
        results[i].outcome = Outcome::error;
        results[i].reason = e.what();
        results[i].min_distance_m = -1.0;
        results[i].final_state.position = specs[i].start;
        results[i].final_state.heading_rad = specs[i].heading_rad;
      }
      const int d = ++done;
      if (progress) {
        const std::lock_guard<std::mutex> lock(progress_mutex);
        progress(d, static_cast<int>(specs.size()));
      }
    }
  };
  const int n = std::max(1, std::min<int>(jobs, static_cast<int>(specs.size())));
  std::vector<std::thread> threads;
  for (int j = 1; j < n; ++j) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  return results;
}

std::vector<TrialResult> run_trials(const std::vector<TrialSpec>& specs, const CrowdFactory& crowds,
                                    const PlannerFactory& planners, const SimConfig& config, int jobs,
                                    const std::function<void(int, int)>& progress,
                                    const TrialObserverFactory& observers) {
  validate(config);
  const TrialRunner run = [&](const CrowdSource& crowd, const TrialSpec& spec, std::size_t index) {
    const auto planner = planners();
    return run_trial(crowd, *planner, spec, config, observers ? observers(index) : StepObserver{});
  };
  return run_trials_in_parallel(specs, crowds, run, jobs, progress);
}

Summary summarize(const std::vector<TrialResult>& results) {
  Summary s;
  s.trials = static_cast<int>(results.size());
  if (results.empty()) return s;
  stats::Moments travel, spl, min_d, personal, plan, peds;
  std::vector<double> all_plan;
  int success = 0, collision = 0, timeout = 0, error = 0;
  for (const TrialResult& r : results) {
    if (r.collision && r.collision->collision_class != CollisionClass::none) {
      ++s.collision_classes[class_index(r.collision->collision_class)];
    }
    switch (r.outcome) {
      case Outcome::success:
        ++success;
        travel.add(r.travel_time_s);
        break;
      case Outcome::collision:
        ++collision;
        break;
      case Outcome::timeout:
        ++timeout;
        break;
      case Outcome::error:
        ++error;
        break;
    }
    spl.add(r.spl);
    // Negative (run_trial's "nobody present") or infinite: this trial saw nobody.
    if (r.min_distance_m >= 0.0 && std::isfinite(r.min_distance_m)) min_d.add(r.min_distance_m);
    personal.add(r.personal_space_s);
    for (double us : r.plan_times_us) {
      plan.add(us);
      all_plan.push_back(us);
    }
    for (int k : r.peds_per_cycle) peds.add(k);
  }
  const double n = static_cast<double>(results.size());
  s.success_rate = success / n;
  s.collision_rate = collision / n;
  s.timeout_rate = timeout / n;
  s.error_rate = error / n;
  const int playable = s.trials - s.collision_classes[class_index(CollisionClass::start_blocked)];
  if (playable > 0) s.success_rate_not_start_blocked = success / static_cast<double>(playable);
  s.travel_time_mean_s = travel.mean();
  s.travel_time_std_s = travel.std();
  s.spl_mean = spl.mean();
  s.min_distance_mean_m = min_d.n > 0 ? min_d.mean() : std::numeric_limits<double>::quiet_NaN();
  s.personal_space_mean_s = personal.mean();
  s.plan_time_mean_us = plan.mean();
  s.plan_time_std_us = plan.std();
  if (!all_plan.empty()) s.plan_time_p99_us = stats::quantile(all_plan, 0.99);
  s.peds_per_frame_mean = peds.mean();
  s.peds_per_frame_std = peds.std();
  return s;
}

}  // namespace dynchan::sim

// SPDX-License-Identifier: MIT
// dynchan._core's simulator and benchmark: the trials of `dynchan sim` (run_trials), one trial
// stepped from Python one control cycle at a time (TrialSession, behind dynchan.CrowdNavEnv) with
// any built-in planner as its expert, and the bench's cells (Bench, behind dynchan.bench and
// dynchan.sweep). Everything runs through the library's own entry points: paper_schedule,
// run_trial(s), make_planner, the results writers and the bench's cell functions.
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "dynchan/bench/cell_files.hpp"
#include "dynchan/bench/experiment.hpp"
#include "dynchan/bench/experiments.hpp"
#include "dynchan/bench/merge.hpp"
#include "dynchan/io/results.hpp"
#include "dynchan/planners/planner.hpp"
#include "dynchan/planners/registry.hpp"
#include "dynchan/sim/pure_pursuit.hpp"
#include "dynchan/trials/named_trials.hpp"
#include "dynchan/trials/oracle.hpp"
#include "dynchan/trials/trial.hpp"

namespace dynchan::python {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// --- the trials of `dynchan sim` ---

/// A run's trials: a data set's paper schedule or the synthetic crowd's, and the simulation.
struct TrialSetup {
  std::string name;                 ///< The data set's name, or "synthetic".
  std::vector<sim::TrialSpec> specs;
  sim::CrowdFactory crowds;
  sim::SimConfig config;
  std::uint64_t seed = 1;
};

std::optional<std::size_t> trial_count(py::handle trials) {
  if (py::isinstance<py::str>(trials) && trials.cast<std::string>() == "paper") return std::nullopt;
  const auto bad = [&] {
    return py::value_error("trials must be 'paper' or a whole number in [1, " + std::to_string(sim::kMaxScheduleTrials) + "], got " +
                           py::repr(trials).cast<std::string>());
  };
  if (!py::isinstance<py::int_>(trials) || py::isinstance<py::bool_>(trials)) throw bad();
  const long long n = trials.cast<long long>();
  if (n < 1 || n > static_cast<long long>(sim::kMaxScheduleTrials)) throw bad();
  return static_cast<std::size_t>(n);
}

std::shared_ptr<TrialSetup> make_setup(py::handle data, py::handle data_dir, const std::string& format, py::handle fps,
                                       py::handle homography, bool synthetic, py::handle trials, double start_interval_s,
                                       py::handle sensor_range_m, double control_hz, std::uint64_t seed) {
  if (!synthetic && data.is_none()) throw py::value_error("give data (a data set's path or name) or synthetic=True");
  if (synthetic && !data.is_none()) throw py::value_error("give data or synthetic=True, not both");
  auto setup = std::make_shared<TrialSetup>();
  setup->seed = seed;
  setup->config.control_hz = control_hz;
  if (!sensor_range_m.is_none()) setup->config.sensor_range_m = sensor_range_m.cast<double>();
  sim::validate(setup->config);
  const std::optional<std::size_t> count = trial_count(trials);
  if (synthetic) {
    if (!count) throw py::value_error("synthetic trials need trials=N");
    // The observability experiment's trials, as `dynchan sim --synthetic` runs them.
    const bench::ObservabilityConfig protocol;
    sim::SyntheticCrowdConfig cc;
    cc.duration_s = protocol.warmup_s + protocol.time_limit_s + 1.0;  // the crowd outlasts every trial
    setup->specs = sim::synthetic_schedule(cc, static_cast<int>(*count), seed, protocol.warmup_s, protocol.time_limit_s);
    setup->crowds = [cc](const sim::TrialSpec& s) { return std::make_shared<sim::SyntheticCrowdSource>(cc, s.seed); };
    setup->name = "synthetic";
  } else {
    const std::string where = path_text(data);
    const std::string dir = data_dir_or_default(data_dir);
    const LoadOptions options = load_options(format, fps, homography, py::none());
    std::shared_ptr<sim::DatasetCrowd> crowd;
    {
      py::gil_scoped_release release;
      crowd = std::make_shared<sim::DatasetCrowd>(load_dataset(find_dataset(where, dir), options));
    }
    setup->name = crowd->name();
    try {
      setup->specs = sim::paper_schedule(*crowd, start_interval_s, seed, count.value_or(std::numeric_limits<std::size_t>::max()));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(setup->name + ": " + e.what());
    }
    setup->crowds = [crowd](const sim::TrialSpec&) { return crowd; };
  }
  try {
    for (const sim::TrialSpec& spec : setup->specs) sim::trial_cycles(spec, setup->config);  // before any trial runs
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(setup->name + ": " + e.what());
  }
  return setup;
}

std::vector<NamedParam> named_params(py::handle params) {
  std::vector<NamedParam> out;
  if (params.is_none()) return out;
  for (const auto& [key, value] : params.cast<py::dict>()) {
    const std::string name = key.cast<std::string>();
    const double v = value.cast<double>();
    if (!std::isfinite(v)) throw py::value_error("params " + name + ": expected a finite number, got " + py::repr(value).cast<std::string>());
    out.emplace_back(name, v);
  }
  return out;
}

py::dict run_trials_py(const std::shared_ptr<TrialSetup>& setup, const std::string& planner, py::handle params, int jobs) {
  if (jobs < 1 || jobs > 256) throw py::value_error("jobs must be between 1 and 256");
  const std::vector<NamedParam> overrides = named_params(params);
  // As `dynchan sim` runs them: any built-in planner or the oracle, the name and parameters checked first.
  const std::vector<NamedParam> used = sim::named_planner_params(planner, overrides);
  std::vector<sim::TrialResult> results;
  {
    py::gil_scoped_release release;
    results = sim::run_named_trials(planner, overrides, setup->specs, setup->crowds, setup->config, jobs);
  }
  py::dict out;
  out["csv"] = io::trials_csv(results);
  out["summary"] = from_json(io::summary_json(setup->name, planner, used, setup->config, results, setup->seed));
  return out;
}

// --- actions and decisions ---

py::dict decision_dict(const planners::Decision& d) {
  py::dict out;
  if (d.kind == planners::Decision::Kind::path) {
    out["points"] = points_array(d.path.points);
    out["times_s"] = py::array_t<double>(py::cast(d.path.times_s));
  } else {
    out["command"] = py::array_t<double>(py::cast(std::vector<double>{d.command.speed_mps, d.command.steering_rad}));
  }
  out["ok"] = d.ok();
  out["status"] = std::string(to_string(d.status));
  return out;
}

const char* const kActionForms =
    "an action is a command [speed_mps, steering_rad], a dict {'command': [speed_mps, steering_rad]} or a path "
    "{'points': K x 2, 'times_s': K} (optional 'ok' and 'status' in a dict)";

planners::Decision decision_from(py::handle action) {
  planners::Decision d;
  if (!py::isinstance<py::dict>(action)) {
    const Vec2 c = vec2_from(action, "a command [speed_mps, steering_rad]");
    d.command = {c.x, c.y};
  } else {
    const auto a = py::reinterpret_borrow<py::dict>(action);
    for (const auto& [key, value] : a) {
      const std::string k = py::str(key).cast<std::string>();
      if (k != "points" && k != "times_s" && k != "command" && k != "ok" && k != "status")
        throw py::value_error("unknown action key '" + k + "': " + kActionForms);
    }
    if (a.contains("points") == a.contains("command")) throw py::value_error(kActionForms);
    if (a.contains("command")) {
      const Vec2 c = vec2_from(a["command"], "command");
      d.command = {c.x, c.y};
    } else {
      d.kind = planners::Decision::Kind::path;
      d.path.points = points_from(a["points"], "points");
      if (!a.contains("times_s")) throw py::value_error("a path needs times_s (one time per point, s from now)");
      d.path.times_s = a["times_s"].cast<std::vector<double>>();
      if (d.path.times_s.size() != d.path.points.size())
        throw py::value_error("times_s has " + std::to_string(d.path.times_s.size()) + " entries, points " +
                              std::to_string(d.path.points.size()));
      for (std::size_t i = 0; i < d.path.points.size(); ++i) {
        if (!is_finite(d.path.points[i]) || !std::isfinite(d.path.times_s[i]))
          throw py::value_error("the path's point " + std::to_string(i) + " is not finite");
        if (i > 0 && d.path.times_s[i] < d.path.times_s[i - 1]) throw py::value_error("times_s must be non-decreasing");
      }
    }
    if (a.contains("status")) {
      const std::string word = py::str(a["status"]).cast<std::string>();
      const std::optional<planners::DecisionStatus> status = planners::decision_status_from(word);
      if (!status) throw py::value_error("unknown status '" + word + "' (known: " + planners::decision_status_words() + ")");
      d.status = *status;
    }
    if (a.contains("ok")) {
      const bool ok = a["ok"].cast<bool>();
      if (!a.contains("status")) d.status = ok ? planners::DecisionStatus::ok : planners::DecisionStatus::no_solution;
      if (d.ok() != ok)
        throw py::value_error("ok = " + std::string(ok ? "True" : "False") + " contradicts status '" +
                              std::string(to_string(d.status)) + "'");
    }
  }
  if (d.kind == planners::Decision::Kind::command && !(std::isfinite(d.command.speed_mps) && std::isfinite(d.command.steering_rad)))
    throw py::value_error("the command is not finite");
  return d;
}

// --- one trial, stepped from Python ---

/// A built-in planner (make_planner) that decides on a session's current observation.
struct Expert {
  std::string name;
  std::unique_ptr<planners::Planner> planner;
};

/// One trial at a time, run by sim::run_trial itself on a worker thread whose planner hands each
/// observation to Python and waits for the action (so the trial's scoring, termination and the
/// robot's motion are the simulator's own). The worker never touches Python; every wait here
/// releases the GIL.
class TrialSession {
 public:
  explicit TrialSession(std::shared_ptr<TrialSetup> setup) : setup_(std::move(setup)) {}
  ~TrialSession() { stop(); }
  TrialSession(const TrialSession&) = delete;
  TrialSession& operator=(const TrialSession&) = delete;

  /// Starts trial `index` (abandoning a running one) and waits for its first observation.
  void start(int index) {
    if (index < 0 || static_cast<std::size_t>(index) >= setup_->specs.size())
      throw py::index_error("trial " + std::to_string(index) + " is not in [0, " + std::to_string(setup_->specs.size()) + ")");
    py::gil_scoped_release release;
    stop();
    spec_ = setup_->specs[static_cast<std::size_t>(index)];
    crowd_ = setup_->crowds(spec_);
    phase_ = Phase::thinking;
    failure_ = nullptr;
    worker_ = std::thread([this] { work(); });
    wait();
  }

  /// Applies the action and waits for the next observation, or the trial's end.
  void step(planners::Decision action) {
    py::gil_scoped_release release;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (phase_ != Phase::deciding) throw std::logic_error("step() needs a running episode: call reset() first");
      action_ = std::move(action);
      phase_ = Phase::thinking;
    }
    changed_.notify_all();
    wait();
  }

  [[nodiscard]] bool done() const { return phase_ == Phase::done; }
  [[nodiscard]] const sim::TrialResult& result() const { return result_; }
  [[nodiscard]] const sim::TrialSpec& spec() const { return spec_; }
  [[nodiscard]] const TrialSetup& setup() const { return *setup_; }

  /// The observation: the robot (x, y, heading, speed, steering), the goal, the sensed pedestrians.
  [[nodiscard]] py::dict observation() const {
    const auto robot = [](const sim::CarState& s) {
      return py::array_t<double>(py::cast(std::vector<double>{s.position.x, s.position.y, s.heading_rad, s.speed_mps, s.steering_rad}));
    };
    py::dict out;
    if (phase_ == Phase::deciding) {
      out = crowd_dict({current_.pedestrians.begin(), current_.pedestrians.end()});
      out["robot"] = robot(current_.robot);
      out["time_s"] = current_.time_s;
    } else {
      // The trial ended before the planner was asked again: where the robot is now, and whom it senses.
      out = crowd_dict(sensed_at(result_.final_state, result_.travel_time_s));
      out["robot"] = robot(result_.final_state);
      out["time_s"] = result_.travel_time_s;
    }
    out["goal"] = vec2_array(spec_.goal);
    return out;
  }

  /// What `expert` decides on the current observation.
  [[nodiscard]] planners::Decision decide(Expert& expert) {
    if (phase_ != Phase::deciding) throw std::logic_error("the expert needs a running episode: call reset() first");
    py::gil_scoped_release release;
    return expert.planner->decide(current_);
  }

  /// The command pure pursuit gives for `path` from the current state (as the trial would drive it).
  [[nodiscard]] sim::Command pursue(const planners::Decision& path) const {
    if (phase_ != Phase::deciding) throw std::logic_error("needs a running episode: call reset() first");
    return sim::pure_pursuit(current_.robot, path.path, setup_->config.robot, setup_->config.pursuit).command;
  }

  void stop() {
    if (!worker_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      abandon_ = true;
    }
    changed_.notify_all();
    worker_.join();
    abandon_ = false;
    phase_ = Phase::idle;
  }

 private:
  enum class Phase { idle, thinking, deciding, done };

  /// The planner of the worker's trial: each decide() is a hand-over to Python.
  class Driver final : public planners::Planner {
   public:
    explicit Driver(TrialSession& s) : s_(s) {}
    [[nodiscard]] std::string_view name() const override { return "python"; }
    [[nodiscard]] std::vector<NamedParam> params() const override { return {}; }
    void reset(std::uint64_t) override {}
    planners::Decision decide(const planners::Observation& o) override { return s_.hand_over(o); }

   private:
    TrialSession& s_;
  };

  void work() {
    Driver driver(*this);
    sim::TrialResult r;
    std::exception_ptr failure;
    try {
      r = sim::run_trial(*crowd_, driver, spec_, setup_->config);
    } catch (...) {
      failure = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      result_ = std::move(r);
      failure_ = failure;
      phase_ = Phase::done;
    }
    changed_.notify_all();
  }

  planners::Decision hand_over(const planners::Observation& o) {
    std::unique_lock<std::mutex> lock(mutex_);
    sensed_.assign(o.pedestrians.begin(), o.pedestrians.end());
    current_ = o;  // its predictor lives in run_trial, which waits here while Python looks at it
    current_.pedestrians = sensed_;
    phase_ = Phase::deciding;
    changed_.notify_all();
    changed_.wait(lock, [&] { return phase_ != Phase::deciding || abandon_; });
    if (abandon_) throw std::runtime_error("episode abandoned");
    return std::move(action_);
  }

  void wait() {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [&] { return phase_ == Phase::deciding || phase_ == Phase::done; });
    if (failure_) std::rethrow_exception(failure_);
  }

  /// The pedestrians within sensor range of `state` at trial time t.
  [[nodiscard]] std::vector<Pedestrian> sensed_at(const sim::CarState& state, double t_s) const {
    std::vector<Pedestrian> present, sensed;
    crowd_->observe(spec_.start_time_s + t_s, present);
    for (const Pedestrian& p : present)
      if (distance(p.position, state.position) <= setup_->config.sensor_range_m) sensed.push_back(p);
    return sensed;
  }

  std::shared_ptr<const TrialSetup> setup_;
  sim::TrialSpec spec_;
  std::shared_ptr<const sim::CrowdSource> crowd_;
  std::thread worker_;
  std::mutex mutex_;
  std::condition_variable changed_;
  Phase phase_ = Phase::idle;
  bool abandon_ = false;
  planners::Observation current_;
  std::vector<Pedestrian> sensed_;
  planners::Decision action_;
  sim::TrialResult result_;
  std::exception_ptr failure_;
};

// --- the bench ---

/// A bench configuration made as `dynchan bench WHICH` makes it from its options.
bench::BenchConfig bench_config(const std::string& which, py::handle data_dir, py::handle datasets, py::handle planners,
                                py::handle params, bool quick, py::handle trials, py::handle start_stride,
                                py::handle observability_trials, std::uint64_t seed) {
  if (which != "paper" && which != "comparison" && which != "observability" && which != "scaling")
    throw py::value_error("the bench runs paper, comparison, observability or scaling, got '" + which + "'");
  bench::BenchConfig c;
  bench::select_experiments(c, which);
  c.comparison_config.data_dir = data_dir_or_default(data_dir);
  c.comparison_config.seed = c.observability_config.seed = c.scaling_config.seed = seed;
  if (quick) c = bench::quick_config(c);
  if (const std::optional<std::size_t> n = trial_count(trials)) c.comparison_config.max_trials = static_cast<int>(*n);
  if (!start_stride.is_none()) c.comparison_config.start_stride = start_stride.cast<int>();
  if (!observability_trials.is_none()) c.observability_config.trials = observability_trials.cast<int>();
  if (!datasets.is_none()) c.comparison_config.datasets = datasets.cast<std::vector<std::string>>();
  if (!planners.is_none()) bench::set_planners(c, which, planners.cast<std::vector<std::string>>());
  c.params = named_params(params);
  bench::validate(c);
  if (c.comparison) {
    const std::string& dir = c.comparison_config.data_dir;
    if (dir.empty()) throw py::value_error("give data_dir (or set DYNCHAN_DATA) for the real-crowd comparison");
    for (const std::string& name : c.comparison_config.datasets) {
      std::error_code ec;
      if (!fs::exists(fs::path(dir) / name, ec)) throw DatasetNotFound("no data set '" + name + "' under '" + dir + "'");
    }
    py::gil_scoped_release release;
    bench::load_comparison_datasets(c.comparison_config);
  }
  return c;
}

bench::Cell cell_from(const py::tuple& t) {
  if (t.size() != 3) throw py::value_error("a cell is (experiment, group, planner)");
  return {t[0].cast<std::string>(), t[1].cast<std::string>(), t[2].cast<std::string>()};
}

}  // namespace

void bind_sim(py::module_& m) {
  py::class_<TrialSetup, std::shared_ptr<TrialSetup>>(m, "TrialSetup", "The trials of one `dynchan sim` run.")
      .def(py::init(&make_setup), py::arg("data") = py::none(), py::kw_only(), py::arg("data_dir") = py::none(),
           py::arg("format") = "auto", py::arg("fps") = py::none(), py::arg("homography") = py::none(),
           py::arg("synthetic") = false, py::arg("trials") = "paper", py::arg("start_interval_s") = 3.0,
           py::arg("sensor_range_m") = py::none(), py::arg("control_hz") = 10.0, py::arg("seed") = 1)
      .def_property_readonly("name", [](const TrialSetup& s) { return s.name; })
      .def("__len__", [](const TrialSetup& s) { return s.specs.size(); })
      .def("spec", [](const TrialSetup& s, std::size_t i) {
        const sim::TrialSpec& t = s.specs.at(i);
        py::dict d;
        d["index"] = t.index;
        d["start_time_s"] = t.start_time_s;
        d["start"] = vec2_array(t.start);
        d["goal"] = vec2_array(t.goal);
        d["heading_rad"] = t.heading_rad;
        d["time_limit_s"] = t.time_limit_s;
        d["seed"] = t.seed;
        return d;
      }, py::arg("index"))
      .def_property_readonly("limits", [](const TrialSetup& s) {
        py::dict d = from_json(io::sim_config_json(s.config));
        return d;
      }, "The simulation's parameters by name (the summary's params.sim).")
      .def("run", &run_trials_py, py::arg("planner") = "dc", py::arg("params") = py::none(), py::arg("jobs") = 1,
           "Runs every trial with a built-in planner; {'csv': trials.csv text, 'summary': summary.json document}.");

  py::class_<Expert>(m, "Expert", "A built-in planner deciding on an environment's current observation.")
      .def(py::init([](const std::string& name, py::handle params) {
             return Expert{name, planners::make_planner(name, named_params(params))};
           }),
           py::arg("name"), py::arg("params") = py::none())
      .def_property_readonly("name", [](const Expert& e) { return e.name; })
      .def_property_readonly("params", [](const Expert& e) {
        py::dict d;
        for (const auto& [k, v] : e.planner->params()) d[py::str(k)] = v;
        return d;
      })
      .def("reset", [](Expert& e, std::uint64_t seed) { e.planner->reset(seed); }, py::arg("seed"));

  py::class_<TrialSession>(m, "TrialSession", "One trial at a time, stepped from Python.")
      .def(py::init<std::shared_ptr<TrialSetup>>(), py::arg("setup"))
      .def("start", &TrialSession::start, py::arg("index"))
      .def("step", [](TrialSession& s, py::handle action) { s.step(decision_from(action)); }, py::arg("action"))
      .def("observation", &TrialSession::observation)
      .def_property_readonly("done", &TrialSession::done)
      .def_property_readonly("seed", [](const TrialSession& s) { return s.spec().seed; })
      .def_property_readonly("time_limit_s", [](const TrialSession& s) { return s.spec().time_limit_s; })
      .def("result_csv", [](const TrialSession& s) { return io::trials_csv({s.result()}); },
           "The finished trial as trials.csv text (header and one row).")
      .def("decide", [](TrialSession& s, Expert& e) { return decision_dict(s.decide(e)); }, py::arg("expert"))
      .def("pursue", [](const TrialSession& s, py::handle path) {
        const sim::Command c = s.pursue(decision_from(path));
        return py::array_t<double>(py::cast(std::vector<double>{c.speed_mps, c.steering_rad}));
      }, py::arg("path"))
      .def("close", &TrialSession::stop);

  py::class_<bench::BenchConfig>(m, "Bench", "A bench configuration, as `dynchan bench WHICH` makes it from its options.")
      .def(py::init(&bench_config), py::arg("which") = "paper", py::kw_only(), py::arg("data_dir") = py::none(),
           py::arg("datasets") = py::none(), py::arg("planners") = py::none(), py::arg("params") = py::none(),
           py::arg("quick") = false, py::arg("trials") = "paper", py::arg("start_stride") = py::none(),
           py::arg("observability_trials") = py::none(), py::arg("seed") = 1)
      .def("cells", [](const bench::BenchConfig& c, int k, int n) {
        py::list out;
        for (const bench::Cell& cell : bench::shard_cells(bench::all_cells(c), k, n))
          out.append(py::make_tuple(cell.experiment, cell.group, cell.planner));
        return out;
      }, py::arg("k") = 1, py::arg("n") = 1, "The cells (experiment, group, planner) of shard k of n, in the bench's order.")
      .def("cell_files", [](const bench::BenchConfig&, const py::tuple& t) {
        const bench::Cell cell = cell_from(t);
        return py::make_tuple(cell.csv_path().string(), cell.summary_path().string());
      }, py::arg("cell"), "The cell's CSV and summary paths relative to the output folder.")
      .def("cell_complete", [](const bench::BenchConfig& c, const py::tuple& t, const std::string& out) {
        const bench::Cell cell = cell_from(t);
        py::gil_scoped_release release;
        return bench::cell_complete(c, cell, out);
      }, py::arg("cell"), py::arg("out"))
      .def("run_cell", [](const bench::BenchConfig& c, const py::tuple& t, const std::string& out, int jobs) {
        if (jobs < 1 || jobs > 256) throw py::value_error("jobs must be between 1 and 256");
        const bench::Cell cell = cell_from(t);
        py::gil_scoped_release release;
        return bench::run_cell(c, cell, out, jobs);
      }, py::arg("cell"), py::arg("out"), py::arg("jobs") = 1, "Runs one cell into `out`; returns its wall time (s).")
      .def("write_manifest", [](const bench::BenchConfig& c, const std::string& out, const std::string& command) {
        const json manifest = bench::manifest_json(c, command);
        bench::write_text(fs::path(out) / "manifest.json", manifest.dump(2, ' ', false, json::error_handler_t::replace) + "\n");
      }, py::arg("out"), py::arg("command"))
      .def("write_aggregates", [](const bench::BenchConfig&, const std::string& out) {
        py::list result;
        for (const json& a : bench::write_aggregates(bench::read_manifest(out), out)) result.append(from_json(a));
        return result;
      }, py::arg("out"), "Writes <experiment>.json for every experiment of out/manifest.json; returns them.")
      .def("config", [](const bench::BenchConfig& c) { return from_json(bench::config_json(c)); });

  m.def("without_timing", [](py::handle doc) { return from_json(bench::without_timing(to_json(doc, ""))); }, py::arg("doc"),
        "A results document without its timing fields, as the bench compares runs.");
  m.def("csv_without_timing", &bench::csv_without_timing, py::arg("csv"), "A trials CSV without its timing columns.");
  m.def("planner_names", [] {
    std::vector<std::string> out;
    for (std::string_view n : planners::planner_names()) out.emplace_back(n);
    return out;
  }, "Every built-in planner's name (make_planner).");
}

}  // namespace dynchan::python

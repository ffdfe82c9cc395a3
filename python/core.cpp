// SPDX-License-Identifier: MIT
// dynchan._core: the library's public entry points for Python (pybind11). The planner (plan(),
// ChannelPlanner), the data set readers, and the conversions between the library's types and numpy
// arrays or Python dicts; python/dynchan/ builds the Python API on top of it. Bad input raises
// ValueError (std::invalid_argument, io::InputError), dynchan.DatasetError (a ValueError) or
// FileNotFoundError, with the messages the CLI prints.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "dynchan/planner/config.hpp"
#include "dynchan/datasets/datasets.hpp"
#include "dynchan/io/atomic_file.hpp"
#include "dynchan/io/scene_json.hpp"
#include "dynchan/planner/plan.hpp"
#include "dynchan/planners/registry.hpp"
#include "dynchan/version.hpp"

using nlohmann::json;
using nlohmann::ordered_json;

namespace dynchan::python {

// --- Python objects and JSON documents ---

json to_json(py::handle h, const std::string& where) {
  if (h.is_none()) return nullptr;
  if (py::isinstance<py::bool_>(h)) return h.cast<bool>();
  if (py::isinstance<py::int_>(h)) {
    try {
      return h.cast<std::int64_t>();
    } catch (const py::cast_error&) {
      return h.cast<double>();  // beyond 64 bits: a number the readers refuse as out of range
    }
  }
  if (py::isinstance<py::float_>(h)) return h.cast<double>();
  if (py::isinstance<py::str>(h)) return h.cast<std::string>();
  if (py::isinstance<py::array>(h)) return to_json(h.attr("tolist")(), where);
  if (py::hasattr(h, "dtype") && py::hasattr(h, "item")) return to_json(h.attr("item")(), where);  // a numpy scalar
  if (py::isinstance<py::dict>(h)) {
    json out = json::object();
    for (const auto& [key, value] : py::reinterpret_borrow<py::dict>(h)) {
      if (!py::isinstance<py::str>(key)) throw py::type_error(where + ": a key that is not a string: " + py::repr(key).cast<std::string>());
      const std::string name = key.cast<std::string>();
      out[name] = to_json(value, where.empty() ? name : where + "." + name);
    }
    return out;
  }
  if (py::isinstance<py::list>(h) || py::isinstance<py::tuple>(h)) {
    json out = json::array();
    std::size_t i = 0;
    for (const auto& item : h) out.push_back(to_json(item, where + "[" + std::to_string(i++) + "]"));
    return out;
  }
  throw py::type_error((where.empty() ? std::string("the value") : where) + ": cannot read a " +
                       py::str(py::type::of(h).attr("__name__")).cast<std::string>() +
                       " (expected a dict, list, number, string, bool or None)");
}

py::object from_json(const ordered_json& j) {
  switch (j.type()) {
    case ordered_json::value_t::null:
      return py::none();
    case ordered_json::value_t::boolean:
      return py::bool_(j.get<bool>());
    case ordered_json::value_t::number_integer:
      return py::int_(j.get<std::int64_t>());
    case ordered_json::value_t::number_unsigned:
      return py::int_(j.get<std::uint64_t>());
    case ordered_json::value_t::number_float:
      return py::float_(j.get<double>());
    case ordered_json::value_t::string:
      return py::str(j.get<std::string>());
    case ordered_json::value_t::array: {
      py::list out;
      for (const auto& item : j) out.append(from_json(item));
      return out;
    }
    case ordered_json::value_t::object: {
      py::dict out;
      for (const auto& [key, value] : j.items()) out[py::str(key)] = from_json(value);
      return out;
    }
    default:
      return py::none();
  }
}

py::object from_json(const json& j) { return from_json(ordered_json(j)); }

// --- numpy arrays ---

py::array_t<double> points_array(const std::vector<Vec2>& points) {
  py::array_t<double> out({static_cast<py::ssize_t>(points.size()), py::ssize_t{2}});
  auto a = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < points.size(); ++i) {
    a(i, 0) = points[i].x;
    a(i, 1) = points[i].y;
  }
  return out;
}

py::array_t<double> vec2_array(Vec2 v) {
  py::array_t<double> out(2);
  out.mutable_at(0) = v.x;
  out.mutable_at(1) = v.y;
  return out;
}

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) s += (d ? ", " : "") + std::to_string(a.shape(d));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

py::array_t<double> float_array(py::handle h, const std::string& what) {
  try {
    return py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(h).cast<py::array_t<double>>();
  } catch (const py::error_already_set&) {
  }
  throw py::value_error(what + " must be an array of numbers");
}

std::vector<Vec2> points_from(py::handle h, const std::string& what) {
  const py::array_t<double> a = float_array(h, what);
  if (!a || a.ndim() != 2 || a.shape(1) != 2) throw py::value_error(what + " must be an N x 2 array, got shape " + shape_text(a));
  std::vector<Vec2> out(static_cast<std::size_t>(a.shape(0)));
  const auto v = a.unchecked<2>();
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = {v(i, 0), v(i, 1)};
  return out;
}

Vec2 vec2_from(py::handle h, const std::string& what) {
  const py::array_t<double> a = float_array(h, what);
  if (!a || a.ndim() != 1 || a.shape(0) != 2) throw py::value_error(what + " must be 2 numbers (x, y), got shape " + shape_text(a));
  return {a.at(0), a.at(1)};
}

// --- the planner ---

/// The scene from numpy arrays; the values are checked by validate(Scene) when planning.
Scene make_scene(py::handle robot_position, py::handle goal, py::handle positions, py::handle velocities, py::handle ids,
                 double heading_rad, double speed_mps, py::handle workspace) {
  Scene s;
  s.robot.position = vec2_from(robot_position, "robot_position");
  s.robot.heading_rad = heading_rad;
  s.robot.speed_mps = speed_mps;
  s.goal = vec2_from(goal, "goal");
  const std::vector<Vec2> p = positions.is_none() ? std::vector<Vec2>{} : points_from(positions, "positions");
  const std::vector<Vec2> v = velocities.is_none() ? std::vector<Vec2>(p.size()) : points_from(velocities, "velocities");
  if (v.size() != p.size())
    throw py::value_error("velocities has " + std::to_string(v.size()) + " rows, positions " + std::to_string(p.size()));
  std::vector<std::int64_t> id(p.size());
  if (ids.is_none()) {
    for (std::size_t i = 0; i < id.size(); ++i) id[i] = static_cast<std::int64_t>(i);
  } else {
    const py::array a = py::array::ensure(ids);
    if (!a || a.ndim() != 1 || static_cast<std::size_t>(a.shape(0)) != p.size())
      throw py::value_error("ids must be a 1-d array of " + std::to_string(p.size()) + " integers, got shape " +
                            (a ? shape_text(a) : std::string("none")));
    const char kind = a.dtype().kind();
    if (kind != 'i' && kind != 'u' && !(a.size() == 0)) throw py::value_error("ids must be integers, got dtype " + py::str(a.dtype()).cast<std::string>());
    const auto ints = py::array_t<std::int64_t, py::array::forcecast>::ensure(a);
    for (std::size_t i = 0; i < id.size(); ++i) id[i] = ints.at(i);
  }
  for (std::size_t i = 0; i < p.size(); ++i) s.pedestrians.push_back({PedId{id[i]}, p[i], v[i]});
  if (!workspace.is_none()) {
    const std::vector<Vec2> corners = points_from(workspace, "workspace");
    if (corners.size() != 2) throw py::value_error("workspace must be [[min_x, min_y], [max_x, max_y]]");
    s.workspace = Workspace{corners[0], corners[1]};
  }
  return s;
}

/// A plan and the parameters it was made with.
struct PyPlan {
  PlanResult result;
  PlannerConfig config;
};

PlannerConfig config_from(const py::dict& params) {
  PlannerConfig config;
  if (!params.empty()) io::apply_params(to_json(params, "params"), "params", config);
  return config;
}

/// A scene given as a dict (the JSON contract's document, kwargs overriding its "params") or as a Scene.
io::PlanRequest request_from(py::handle scene, const py::dict& params) {
  if (py::isinstance<Scene>(scene)) return {scene.cast<Scene>(), config_from(params)};
  if (!py::isinstance<py::dict>(scene))
    throw py::type_error("scene must be a dict (the scene file's document) or a dynchan.Scene");
  json doc = to_json(scene, "");
  if (!params.empty()) {
    if (!doc.contains("params") || !doc["params"].is_object()) doc["params"] = json::object();
    const json overrides = to_json(params, "params");
    for (const auto& [key, value] : overrides.items()) doc["params"][key] = value;
  }
  return io::plan_request_from_json(doc);
}

py::dict params_dict(const PlannerConfig& config) { return from_json(io::params_to_json(config)); }

py::list gates_list(const PlanResult& r) {
  py::list out;
  for (const GateCrossing& g : r.gates) {
    py::list feasible;
    for (const Interval& iv : g.feasible.intervals) feasible.append(py::make_tuple(iv.lo, iv.hi));
    py::dict d;
    d["a"] = g.a.value;
    d["b"] = g.b.value;
    d["point"] = vec2_array(g.point);
    d["eta_s"] = g.eta_s;
    d["feasible_s"] = feasible;
    d["checked"] = g.checked;
    out.append(d);
  }
  return out;
}

void bind_planner(py::module_& m) {
  py::class_<Scene>(m, "Scene", R"doc(
The planner's input as numpy arrays: the robot, its goal and the crowd at one instant.

Scene(robot_position, goal, positions=None, velocities=None, ids=None, *, heading_rad=0.0,
      speed_mps=0.0, workspace=None)

positions and velocities are N x 2 (m, m/s), ids N integers >= 0 (default 0..N-1), workspace
[[min_x, min_y], [max_x, max_y]] or None. Values are checked when planning (ValueError).)doc")
      .def(py::init(&make_scene), py::arg("robot_position"), py::arg("goal"), py::arg("positions") = py::none(),
           py::arg("velocities") = py::none(), py::arg("ids") = py::none(), py::kw_only(), py::arg("heading_rad") = 0.0,
           py::arg("speed_mps") = 0.0, py::arg("workspace") = py::none())
      .def_static(
          "from_dict", [](const py::dict& d) { return io::plan_request_from_json(to_json(d, "")).scene; }, py::arg("doc"),
          "The scene of a scene file's document (its \"params\" are read and dropped); ValueError names the first problem.")
      .def(
          "to_dict", [](const Scene& s) {
            py::dict d = from_json(io::to_json(io::PlanRequest{s, {}}));
            d.attr("pop")("params");
            return d;
          },
          "The scene as the scene file's document (without params).")
      .def_property_readonly("robot_position", [](const Scene& s) { return vec2_array(s.robot.position); })
      .def_property_readonly("heading_rad", [](const Scene& s) { return s.robot.heading_rad; })
      .def_property_readonly("speed_mps", [](const Scene& s) { return s.robot.speed_mps; })
      .def_property_readonly("goal", [](const Scene& s) { return vec2_array(s.goal); })
      .def_property_readonly("positions", [](const Scene& s) {
        std::vector<Vec2> p;
        for (const Pedestrian& q : s.pedestrians) p.push_back(q.position);
        return points_array(p);
      })
      .def_property_readonly("velocities", [](const Scene& s) {
        std::vector<Vec2> v;
        for (const Pedestrian& q : s.pedestrians) v.push_back(q.velocity);
        return points_array(v);
      })
      .def_property_readonly("ids", [](const Scene& s) {
        py::array_t<std::int64_t> out(static_cast<py::ssize_t>(s.pedestrians.size()));
        for (std::size_t i = 0; i < s.pedestrians.size(); ++i) out.mutable_at(i) = s.pedestrians[i].id.value;
        return out;
      })
      .def_property_readonly("workspace", [](const Scene& s) -> py::object {
        if (!s.workspace) return py::none();
        return points_array({s.workspace->min, s.workspace->max});
      })
      .def("__len__", [](const Scene& s) { return s.pedestrians.size(); });

  py::class_<PyPlan>(m, "PlanResult", "What plan() returns: status, path, channel, gates, circles and timing.")
      .def_property_readonly("status", [](const PyPlan& p) { return std::string(to_string(p.result.status)); },
                             "\"ok\" or \"no_path\".")
      .def_property_readonly("ok", [](const PyPlan& p) { return has_path(p.result.status); })
      .def_property_readonly("reason", [](const PyPlan& p) { return p.result.reason; }, "Why not, when not ok.")
      .def_property_readonly("points", [](const PyPlan& p) { return points_array(p.result.path.points); },
                             "The time-stamped path's points, K x 2 float64 (m).")
      .def_property_readonly("times_s", [](const PyPlan& p) { return py::array_t<double>(py::cast(p.result.path.times_s)); },
                             "Time of each point from now, K float64 (s), non-decreasing.")
      .def_property_readonly("length_m", [](const PyPlan& p) { return p.result.path.length_m; })
      .def_property_readonly("duration_s", [](const PyPlan& p) { return p.result.path.duration_s; })
      .def_property_readonly("channel", [](const PyPlan& p) {
        py::array_t<std::int64_t> out({static_cast<py::ssize_t>(p.result.channel.size()), py::ssize_t{3}});
        auto a = out.mutable_unchecked<2>();
        for (std::size_t f = 0; f < p.result.channel.size(); ++f)
          for (int k = 0; k < 3; ++k) a(f, k) = p.result.vertices.at(static_cast<std::size_t>(p.result.channel[f][k])).id.value;
        return out;
      }, "The channel's faces, start to goal, as F x 3 vertex ids (int64; anchors are negative).")
      .def_property_readonly("gates", [](const PyPlan& p) { return gates_list(p.result); },
                             "The gates crossed, in order: dicts of a, b, point, eta_s, feasible_s [(lo, hi), ...], checked.")
      .def_property_readonly("circles", [](const PyPlan& p) {
        std::vector<std::size_t> used;
        for (std::size_t i = 0; i < p.result.circles.size() && i < p.result.vertices.size(); ++i)
          if (p.result.circles[i].radius > 0.0) used.push_back(i);
        py::array_t<double> out({static_cast<py::ssize_t>(used.size()), py::ssize_t{3}});
        auto a = out.mutable_unchecked<2>();
        for (std::size_t k = 0; k < used.size(); ++k) {
          const Circle& c = p.result.circles[used[k]];
          a(k, 0) = c.center.x;
          a(k, 1) = c.center.y;
          a(k, 2) = c.radius;
        }
        return out;
      }, "The clearance circles the path was planned round, M x 3 (x, y, radius_m); circle_ids names their vertices.")
      .def_property_readonly("circle_ids", [](const PyPlan& p) {
        std::vector<std::int64_t> ids;
        for (std::size_t i = 0; i < p.result.circles.size() && i < p.result.vertices.size(); ++i)
          if (p.result.circles[i].radius > 0.0) ids.push_back(p.result.vertices[i].id.value);
        return py::array_t<std::int64_t>(py::cast(ids));
      })
      .def_property_readonly("local_free_circle", [](const PyPlan& p) -> py::object {
        if (!p.result.local_free_circle) return py::none();
        const Circle& c = *p.result.local_free_circle;
        return py::array_t<double>(py::cast(std::vector<double>{c.center.x, c.center.y, c.radius}));
      }, "Circumcircle of the robot's face (x, y, radius_m), or None.")
      .def_property_readonly("expansions", [](const PyPlan& p) { return p.result.expansions; })
      .def_property_readonly("timing_us", [](const PyPlan& p) {
        py::dict d;
        d["triangulation"] = p.result.timing.triangulation_us;
        d["search"] = p.result.timing.search_us;
        d["funnel"] = p.result.timing.funnel_us;
        d["total"] = p.result.timing.total_us;
        return d;
      }, "Wall-clock time of each stage (us).")
      .def_property_readonly("params", [](const PyPlan& p) { return params_dict(p.config); }, "Every parameter used, with d_thresh.")
      .def("to_dict", [](const PyPlan& p) { return from_json(io::to_json(p.result, p.config)); },
           "The document `dynchan plan` prints for this result.")
      .def("__repr__", [](const PyPlan& p) {
        return "<dynchan.PlanResult " + std::string(to_string(p.result.status)) + ", " + std::to_string(p.result.path.points.size()) +
               " points, " + std::to_string(p.result.gates.size()) + " gates>";
      });

  m.def(
      "plan",
      [](py::handle scene, const py::kwargs& params) {
        io::PlanRequest request = request_from(scene, params);
        PyPlan out{{}, request.config};
        {
          py::gil_scoped_release release;
          out.result = plan(request.scene, request.config);
        }
        return out;
      },
      py::arg("scene"), R"doc(
Plans one path through the crowd: dynchan.plan(scene, **params).

scene is the scene file's document as a dict (robot, goal, pedestrians, optional workspace and
params; numpy arrays and scalars are accepted where the file has lists and numbers) or a
dynchan.Scene. params override the planner's parameters by name (dynchan.planner_params()), over
the dict's own "params". Returns a PlanResult; ValueError names the first problem of the input,
with the message of `dynchan plan`.)doc");

  py::class_<ChannelPlanner>(m, "ChannelPlanner", R"doc(
plan() for a robot that replans at a high rate: ChannelPlanner(**params) keeps its working memory
(triangulation, search nodes) from call to call; results equal plan()'s. One per thread.)doc")
      .def(py::init([](const py::kwargs& params) { return ChannelPlanner(config_from(params)); }))
      .def(
          "plan",
          [](ChannelPlanner& planner, py::handle scene) {
            io::PlanRequest request = request_from(scene, py::dict());
            if (py::isinstance<py::dict>(scene) && py::reinterpret_borrow<py::dict>(scene).contains("params"))
              throw py::value_error("params: a ChannelPlanner plans with the parameters it was made with");
            PyPlan out{{}, planner.config()};
            {
              py::gil_scoped_release release;
              planner.plan(request.scene, out.result);
            }
            return out;
          },
          py::arg("scene"), "Plans as dynchan.plan(scene) with this planner's parameters.")
      .def_property_readonly("params", [](const ChannelPlanner& p) { return params_dict(p.config()); });

  m.def("planner_params", [](const std::optional<std::string>& planner) {
    std::vector<FieldInfo> fields = field_infos<PlannerConfig>();
    if (planner) {
      const planners::PlannerEntry* entry = planners::find_planner(*planner);
      if (entry == nullptr) {
        std::string known;
        for (std::string_view n : planners::planner_names()) known += (known.empty() ? "" : ", ") + std::string(n);
        throw py::value_error("unknown planner '" + *planner + "' (known: " + known + ")");
      }
      fields = entry->fields();
    }
    py::list out;
    for (const FieldInfo& f : fields) {
      py::dict d;
      d["name"] = std::string(f.name);
      // A count's default is an int, as the parameter takes whole numbers only.
      d["default"] = f.integer ? py::object(py::int_(static_cast<long long>(f.default_value))) : py::float_(f.default_value);
      d["unit"] = std::string(f.unit);
      d["min"] = f.min;
      d["min_exclusive"] = f.min_exclusive;
      d["max"] = f.max;
      d["integer"] = f.integer;
      d["infinity_allowed"] = f.infinity_allowed;
      d["doc"] = std::string(f.doc);
      out.append(d);
    }
    return out;
  }, py::arg("planner") = py::none(),
  "A planner's parameters, from its field table: name, default, unit, range, whether a count (integer) and one "
  "line of documentation each. Without a planner: the Dynamic Channel route's (PlannerConfig), which plan() and "
  "ChannelPlanner take.");
}

// --- data sets ---

DatasetFormat format_from(const std::string& name) {
  if (name == "auto") return DatasetFormat::auto_detect;
  if (name == "biwi") return DatasetFormat::biwi;
  if (name == "ucy") return DatasetFormat::ucy;
  if (name == "txt") return DatasetFormat::txt;
  throw py::value_error("format must be auto, biwi, ucy or txt, got '" + name + "'");
}

std::string path_text(py::handle h) { return py::str(py::module_::import("os").attr("fspath")(h)).cast<std::string>(); }

std::string data_dir_or_default(py::handle data_dir) {
  if (!data_dir.is_none()) return path_text(data_dir);
  const char* env = std::getenv("DYNCHAN_DATA");  // as the CLI: $DYNCHAN_DATA
  return env != nullptr ? env : "";
}

LoadOptions load_options(const std::string& format, py::handle fps, py::handle homography, py::handle name) {
  LoadOptions o;
  o.format = format_from(format);
  if (!fps.is_none()) {
    const double f = fps.cast<double>();
    if (!std::isfinite(f) || !(f > 0.0)) throw py::value_error("fps must be a finite number > 0, got " + py::repr(fps).cast<std::string>());
    o.fps = f;
  }
  if (!homography.is_none()) o.homography = path_text(homography);
  if (!name.is_none()) o.name = name.cast<std::string>();
  return o;
}

std::shared_ptr<Dataset> load(py::handle path_or_name, py::handle data_dir, const std::string& format, py::handle fps,
                              py::handle homography, py::handle name) {
  const std::string data = path_text(path_or_name);
  const std::string dir = data_dir_or_default(data_dir);
  const LoadOptions options = load_options(format, fps, homography, name);
  py::gil_scoped_release release;
  return std::make_shared<Dataset>(load_dataset(find_dataset(data, dir), options));
}

py::array_t<double> track_array(const Track& t) {
  py::array_t<double> out({static_cast<py::ssize_t>(t.samples.size()), py::ssize_t{3}});
  auto a = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < t.samples.size(); ++i) {
    a(i, 0) = t.samples[i].t_s;
    a(i, 1) = t.samples[i].position.x;
    a(i, 2) = t.samples[i].position.y;
  }
  return out;
}

py::dict crowd_dict(const std::vector<Pedestrian>& peds) {
  std::vector<Vec2> p, v;
  std::vector<std::int64_t> ids;
  for (const Pedestrian& q : peds) {
    ids.push_back(q.id.value);
    p.push_back(q.position);
    v.push_back(q.velocity);
  }
  py::dict d;
  d["ids"] = py::array_t<std::int64_t>(py::cast(ids));
  d["positions"] = points_array(p);
  d["velocities"] = points_array(v);
  return d;
}

void bind_datasets(py::module_& m) {
  using DatasetPtr = std::shared_ptr<Dataset>;
  py::class_<Dataset, DatasetPtr>(m, "Dataset", "A recorded crowd: tracks with distinct ids, sorted by id.")
      .def_property_readonly("name", &Dataset::name)
      .def_property_readonly("ids", [](const Dataset& d) {
        std::vector<std::int64_t> ids;
        for (const Track& t : d.tracks()) ids.push_back(t.id.value);
        return py::array_t<std::int64_t>(py::cast(ids));
      }, "Track ids, ascending (int64).")
      .def("track", [](const Dataset& d, std::int64_t id) {
        const Track* t = d.find(PedId{id});
        if (t == nullptr) throw py::key_error("data set " + d.name() + " has no track " + std::to_string(id));
        return track_array(*t);
      }, py::arg("id"), "One track's samples as an n x 3 float64 array: t_s, x, y (s, m).")
      .def_property_readonly("tracks", [](const Dataset& d) {
        py::dict out;
        for (const Track& t : d.tracks()) out[py::int_(t.id.value)] = track_array(t);
        return out;
      }, "Every track by id: n x 3 float64 arrays of t_s, x, y.")
      .def("samples", [](const Dataset& d) {
        std::vector<std::int64_t> id;
        std::vector<double> t, x, y;
        for (const Track& tr : d.tracks())
          for (const TrackSample& s : tr.samples) {
            id.push_back(tr.id.value);
            t.push_back(s.t_s);
            x.push_back(s.position.x);
            y.push_back(s.position.y);
          }
        py::dict out;
        out["id"] = py::array_t<std::int64_t>(py::cast(id));
        out["t_s"] = py::array_t<double>(py::cast(t));
        out["x"] = py::array_t<double>(py::cast(x));
        out["y"] = py::array_t<double>(py::cast(y));
        return out;
      }, "Every sample as flat arrays (a dict of id, t_s, x, y), by track and then time.")
      .def("observe", [](const Dataset& d, double t_s) { return crowd_dict(d.observe(t_s)); }, py::arg("t_s"),
           "The pedestrians present at time t_s, interpolated: a dict of ids (N), positions (N x 2), velocities (N x 2).")
      .def_property_readonly("t_first_s", &Dataset::t_first_s)
      .def_property_readonly("t_last_s", &Dataset::t_last_s)
      .def_property_readonly("time_span_s", &Dataset::time_span_s)
      .def_property_readonly("n_samples", &Dataset::n_samples)
      .def_property_readonly("workspace", [](const Dataset& d) { return points_array({d.bbox().min, d.bbox().max}); },
                             "The bounding box of every sample, [[min_x, min_y], [max_x, max_y]] (m).")
      .def("__len__", [](const Dataset& d) { return d.tracks().size(); })
      .def("__repr__", [](const Dataset& d) {
        return "<dynchan.Dataset " + d.name() + ": " + std::to_string(d.tracks().size()) + " tracks, " + std::to_string(d.n_samples()) +
               " samples>";
      });

  m.def("load_dataset", &load, py::arg("path_or_name"), py::arg("data_dir") = py::none(), py::arg("format") = "auto",
        py::kw_only(), py::arg("fps") = py::none(), py::arg("homography") = py::none(), py::arg("name") = py::none(),
        R"doc(
Loads a data set with the CLI's readers: a folder holding obsmat.txt (ETH/BIWI) or annotation.vsp
(UCY, with H.txt), a plain-text file "time_s id x y", or a name under data_dir (default
$DYNCHAN_DATA). format is auto, biwi, ucy or txt; fps the ETH frame rate (default from the folder
name), homography the UCY homography file. FileNotFoundError when there is no such data set,
dynchan.DatasetError (a ValueError) naming the file and line for bad data.)doc");
}

}  // namespace dynchan::python

PYBIND11_MODULE(_core, m) {
  using namespace dynchan::python;
  m.doc() = "dynchan's C++ core (the dynchan package wraps it).";
  m.attr("__version__") = dynchan::kVersion;
  static py::exception<dynchan::DatasetError> dataset_error(m, "DatasetError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const dynchan::DatasetNotFound& e) {
      PyErr_SetString(PyExc_FileNotFoundError, e.what());
    } catch (const dynchan::DatasetError& e) {
      dataset_error(e.what());
    } catch (const dynchan::io::WriteError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const std::filesystem::filesystem_error& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    }
  });
  bind_planner(m);
  bind_datasets(m);
  bind_sim(m);
}

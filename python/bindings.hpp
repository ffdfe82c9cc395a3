// SPDX-License-Identifier: MIT
// What the two translation units of dynchan._core share: conversions between Python objects and
// the library's types (core.cpp), and the registration of each part.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <nlohmann/json.hpp>

#include "dynchan/datasets/datasets.hpp"
#include "dynchan/geometry.hpp"
#include "dynchan/scene.hpp"

namespace dynchan::python {

namespace py = pybind11;

/// A Python value (dict, list, tuple, number, str, bool, None, numpy array or scalar) as JSON;
/// `where` names it in the TypeError raised for anything else.
nlohmann::json to_json(py::handle h, const std::string& where);
/// JSON as Python dicts, lists, numbers, strings, bools and None.
py::object from_json(const nlohmann::ordered_json& j);
py::object from_json(const nlohmann::json& j);

/// Points as an N x 2 float64 array, and one point as a 2-array.
py::array_t<double> points_array(const std::vector<Vec2>& points);
py::array_t<double> vec2_array(Vec2 v);
/// An N x 2 (or 2-element) array of numbers read back; ValueError naming `what` otherwise.
std::vector<Vec2> points_from(py::handle h, const std::string& what);
Vec2 vec2_from(py::handle h, const std::string& what);

/// os.fspath(h) as a string.
std::string path_text(py::handle h);
/// The data folder: `data_dir` when given, else $DYNCHAN_DATA (as the CLI), else empty.
std::string data_dir_or_default(py::handle data_dir);
/// load_dataset()'s options from its keywords ("auto", "biwi", "ucy" or "txt"; fps; homography; name).
LoadOptions load_options(const std::string& format, py::handle fps, py::handle homography, py::handle name);
/// A crowd as a dict of ids (N int64), positions and velocities (N x 2 float64).
py::dict crowd_dict(const std::vector<Pedestrian>& peds);

void bind_planner(py::module_& m);
void bind_datasets(py::module_& m);
/// The simulator and the benchmark (sim.cpp): trials, the environment's session, experts, bench cells.
void bind_sim(py::module_& m);

}  // namespace dynchan::python

// SPDX-License-Identifier: MIT
// One planning cycle drawn as a self-contained SVG, in the style of the paper's figures: the crowd
// and its Delaunay triangulation, the dynamic channel, its gates and clearance circles, the path.
// A tool layer: the core never includes it.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "dynchan/planner/config.hpp"
#include "dynchan/geometry.hpp"
#include "dynchan/planner/plan.hpp"
#include "dynchan/scene.hpp"

namespace dynchan::render {

/// What to draw and how. Lengths are world metres unless the name says pixels.
struct SvgOptions {
  /// Free text at the start of the title line, e.g. the dataset ("eth_univ"); escaped for XML.
  std::string title;
  /// Trial number shown in the title line, when given.
  std::optional<int> trial;
  /// Simulation time shown in the title line (s), when given and finite.
  std::optional<double> time_s;
  /// The planner's parameters: d_thresh() decides which edges are drawn as "unsafe now".
  PlannerConfig config;
  /// Radius of the grey pedestrian discs (m). [Limit: > 0]
  double pedestrian_radius_m = 0.3;
  /// Radius of the red robot disc (m). [Limit: > 0]
  double robot_radius_m = 0.3;
  /// Velocity arrows are velocity * arrow_s long (s); 0 draws none. [Limit: >= 0]
  double arrow_s = 1.0;
  /// Label each pedestrian with its id.
  bool show_ids = true;
  /// Draw the full Delaunay triangulation of the crowd in light grey.
  bool show_triangulation = true;
  /// Radius of a sensor-range circle around the robot (m); 0 draws none. [Limit: >= 0]
  double sensor_range_m = 0.0;
  /// The robot's driven trail, oldest first (m); drawn as a thin red polyline when it has >= 2 points.
  std::vector<Vec2> trail;
  /// Margin around the fitted view (m). [Limit: >= 0]
  double margin_m = 1.5;
  /// Size of the larger side of the map in SVG user units (pixels). [Limit: >= 100]
  double size_px = 900.0;
};

/// The SVG document (UTF-8 text, no external references) of one planning cycle: `result` as
/// returned by dynchan::plan(scene, options.config). The view fits the workspace (or the robot,
/// goal and pedestrians when there is none), the path and the trail, plus the margin; world y
/// points up. Non-finite items are skipped, never printed. Throws std::invalid_argument for
/// options out of range.
std::string render_svg(const Scene& scene, const PlanResult& result, const SvgOptions& options = {});

/// Escapes text for XML content and attribute values (&, <, >, ", ') and replaces control
/// characters that XML 1.0 forbids by spaces.
std::string escape_xml(std::string_view text);

}  // namespace dynchan::render

// SPDX-License-Identifier: MIT
#include "dynchan/render/svg.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "dynchan/io/atomic_file.hpp"
#include "dynchan/io/scene_json.hpp"
#include "dynchan/planner/plan.hpp"
#include "testkit/testkit.hpp"

namespace dynchan::render {
namespace {

// ---------------------------------------------------------------------------------------------
// A tiny XML reader, enough to check the renderer's output: elements with attributes and text,
// balanced tags, quoted attributes, entities limited to the five predefined ones.

struct Element {
  std::string name;
  std::map<std::string, std::string> attrs;
  std::string text;  ///< Raw (escaped) character data directly inside the element.
  int depth = 0;
};

struct XmlDoc {
  bool ok = false;
  std::string error;
  std::vector<Element> elements;  ///< In document order.
};

bool valid_entities(const std::string& s, std::string& error) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '<') {
      error = "raw '<' in character data";
      return false;
    }
    if (s[i] != '&') continue;
    const std::size_t end = s.find(';', i);
    const std::string ent = end == std::string::npos ? "" : s.substr(i, end - i + 1);
    if (ent != "&amp;" && ent != "&lt;" && ent != "&gt;" && ent != "&quot;" && ent != "&apos;") {
      error = "bad entity at '" + s.substr(i, 10) + "'";
      return false;
    }
  }
  return true;
}

XmlDoc parse_xml(const std::string& s) {
  XmlDoc doc;
  std::vector<std::size_t> open;  // indices into doc.elements
  std::size_t i = 0;
  auto fail = [&](const std::string& why) {
    doc.ok = false;
    doc.error = why + " at offset " + std::to_string(i);
    return doc;
  };
  int roots = 0;
  while (i < s.size()) {
    if (s[i] != '<') {
      const std::size_t next = s.find('<', i);
      const std::string text = s.substr(i, next == std::string::npos ? std::string::npos : next - i);
      std::string err;
      if (!valid_entities(text, err)) return fail(err);
      const bool blank = std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isspace(c); });
      if (open.empty() && !blank) return fail("text outside the root element");
      if (!open.empty()) doc.elements[open.back()].text += text;
      if (next == std::string::npos) break;
      i = next;
      continue;
    }
    if (s.compare(i, 5, "<?xml") == 0) {
      if (i != 0) return fail("XML declaration not at the start");
      const std::size_t end = s.find("?>", i);
      if (end == std::string::npos) return fail("unterminated declaration");
      i = end + 2;
      continue;
    }
    if (s.compare(i, 4, "<!--") == 0) {
      const std::size_t end = s.find("-->", i);
      if (end == std::string::npos) return fail("unterminated comment");
      i = end + 3;
      continue;
    }
    const std::size_t close = s.find('>', i);
    if (close == std::string::npos) return fail("unterminated tag");
    std::string tag = s.substr(i + 1, close - i - 1);
    if (!tag.empty() && tag[0] == '/') {
      const std::string name = tag.substr(1);
      if (open.empty() || doc.elements[open.back()].name != name) return fail("unbalanced </" + name + ">");
      open.pop_back();
      i = close + 1;
      continue;
    }
    const bool self_closing = !tag.empty() && tag.back() == '/';
    if (self_closing) tag.pop_back();
    Element e;
    std::size_t k = 0;
    while (k < tag.size() && !std::isspace(static_cast<unsigned char>(tag[k]))) ++k;
    e.name = tag.substr(0, k);
    if (e.name.empty()) return fail("empty tag name");
    // Attributes: name="value", values may not contain '<' or '"'.
    while (k < tag.size()) {
      while (k < tag.size() && std::isspace(static_cast<unsigned char>(tag[k]))) ++k;
      if (k == tag.size()) break;
      const std::size_t eq = tag.find('=', k);
      if (eq == std::string::npos || eq + 1 >= tag.size() || tag[eq + 1] != '"') return fail("bad attribute in <" + e.name);
      const std::string an = tag.substr(k, eq - k);
      const std::size_t vend = tag.find('"', eq + 2);
      if (vend == std::string::npos) return fail("unterminated attribute value in <" + e.name);
      const std::string av = tag.substr(eq + 2, vend - eq - 2);
      std::string err;
      if (!valid_entities(av, err)) return fail(err + " in attribute " + an);
      if (e.attrs.count(an)) return fail("duplicate attribute " + an);
      e.attrs[an] = av;
      k = vend + 1;
      if (k < tag.size() && !std::isspace(static_cast<unsigned char>(tag[k]))) return fail("no space after attribute");
    }
    e.depth = static_cast<int>(open.size());
    if (open.empty() && ++roots > 1) return fail("more than one root element");
    doc.elements.push_back(std::move(e));
    if (!self_closing) open.push_back(doc.elements.size() - 1);
    i = close + 1;
  }
  if (!open.empty()) return fail("unclosed <" + doc.elements[open.back()].name + ">");
  if (roots != 1) return fail("no root element");
  doc.ok = true;
  return doc;
}

std::vector<const Element*> with_class(const XmlDoc& doc, const std::string& name, const std::string& cls) {
  std::vector<const Element*> out;
  for (const Element& e : doc.elements) {
    const auto it = e.attrs.find("class");
    if (e.name == name && it != e.attrs.end() && it->second == cls) out.push_back(&e);
  }
  return out;
}

std::vector<double> numbers_in(const std::string& s) {
  std::vector<double> out;
  std::string t = s;
  for (char& c : t)
    if (c == ',' || std::isalpha(static_cast<unsigned char>(c))) c = ' ';
  std::istringstream in(t);
  double v;
  while (in >> v) out.push_back(v);
  return out;
}

/// (x, y) pairs of a points="..." attribute.
std::vector<Vec2> points_of(const Element& e) {
  const std::vector<double> v = numbers_in(e.attrs.at("points"));
  std::vector<Vec2> out;
  for (std::size_t i = 0; i + 1 < v.size(); i += 2) out.push_back({v[i], v[i + 1]});
  return out;
}

struct Box {
  double w = 0.0;
  double h = 0.0;
};

Box view_box(const XmlDoc& doc) {
  const std::vector<double> v = numbers_in(doc.elements.at(0).attrs.at("viewBox"));
  if (v.size() != 4 || v[0] != 0.0 || v[1] != 0.0) return {};
  return {v[2], v[3]};
}

/// Every point attribute of lines, polylines, polygons, circle centres and text lies in the viewBox.
std::string first_point_outside(const XmlDoc& doc) {
  const Box box = view_box(doc);
  auto inside = [&](double x, double y) { return x >= 0.0 && x <= box.w && y >= 0.0 && y <= box.h; };
  for (const Element& e : doc.elements) {
    std::vector<Vec2> pts;
    if (e.name == "line") {
      pts = {{std::stod(e.attrs.at("x1")), std::stod(e.attrs.at("y1"))}, {std::stod(e.attrs.at("x2")), std::stod(e.attrs.at("y2"))}};
    } else if (e.name == "polyline" || e.name == "polygon") {
      pts = points_of(e);
    } else if (e.name == "circle" && e.attrs.at("class") != "free-circle" && e.attrs.at("class") != "clearance" &&
               e.attrs.at("class") != "sensor") {
      pts = {{std::stod(e.attrs.at("cx")), std::stod(e.attrs.at("cy"))}};
    } else if (e.name == "text" || e.name == "rect") {
      pts = {{std::stod(e.attrs.at("x")), std::stod(e.attrs.at("y"))}};
    }
    for (const Vec2& p : pts)
      if (!inside(p.x, p.y)) return "<" + e.name + " class=" + e.attrs.at("class") + "> at " + std::to_string(p.x) + "," + std::to_string(p.y);
  }
  return "";
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// True when "nan" or "inf" appears anywhere outside character data (tags and attributes), or a
/// number-like token inside any attribute fails to be finite.
bool mentions_non_finite(const XmlDoc& doc) {
  for (const Element& e : doc.elements) {
    for (const auto& [name, value] : e.attrs) {
      const std::string v = lower(value);
      if (v.find("nan") != std::string::npos || v.find("inf") != std::string::npos) return true;
      for (const double d : numbers_in(value))
        if (!std::isfinite(d)) return true;
    }
  }
  return false;
}

/// Checks shared by every rendered document; returns the parsed document.
XmlDoc check_document(const std::string& svg, const std::string& context) {
  XmlDoc doc = parse_xml(svg);
  EXPECT_TRUE(doc.ok) << doc.error << "\n" << context;
  if (!doc.ok) return doc;
  EXPECT_EQ(doc.elements.front().name, "svg") << context;
  EXPECT_EQ(doc.elements.front().attrs.at("xmlns"), "http://www.w3.org/2000/svg") << context;
  const Box box = view_box(doc);
  EXPECT_GT(box.w, 0.0) << context;
  EXPECT_GT(box.h, 0.0) << context;
  EXPECT_FALSE(mentions_non_finite(doc)) << context;
  EXPECT_EQ(first_point_outside(doc), "") << context;
  // Self-contained: no links, images or external references.
  EXPECT_EQ(svg.find("href"), std::string::npos) << context;
  EXPECT_EQ(svg.find("<image"), std::string::npos) << context;
  EXPECT_EQ(svg.find("url("), std::string::npos) << context;
  return doc;
}

std::size_t moving(const Scene& scene) {
  return static_cast<std::size_t>(std::count_if(scene.pedestrians.begin(), scene.pedestrians.end(),
                                                [](const Pedestrian& p) { return norm(p.velocity) > 0.0; }));
}

/// Pixel position of world point p: the viewBox maps [x_lo, ..] linearly with y flipped, so two
/// known points (robot and goal) pin the map; used to check where things are drawn.
struct Mapping {
  Vec2 origin_px;
  double scale = 0.0;
  Vec2 origin_world;
  [[nodiscard]] Vec2 to_px(Vec2 p) const {
    return {origin_px.x + (p.x - origin_world.x) * scale, origin_px.y - (p.y - origin_world.y) * scale};
  }
};

Mapping mapping_from_robot_and_goal(const XmlDoc& doc, const Scene& scene) {
  const Element* robot = with_class(doc, "circle", "robot").at(0);
  const Vec2 rp{std::stod(robot->attrs.at("cx")), std::stod(robot->attrs.at("cy"))};
  const std::vector<Vec2> star = points_of(*with_class(doc, "polygon", "goal").at(0));
  Vec2 gp{};
  for (const Vec2& p : star) gp += p / static_cast<double>(star.size());
  const double scale = (gp.x - rp.x) / (scene.goal.x - scene.robot.position.x);
  return {rp, scale, scene.robot.position};
}

// A hand-made scene: the robot crosses a workspace with five walkers, one standing pedestrian and
// a close pair far from the path (narrower than d_thresh: an unsafe edge).
Scene small_scene() {
  Scene s;
  s.robot = {{0.0, 0.0}, 0.0, 0.5};
  s.goal = {12.0, 0.0};
  s.workspace = Workspace{{-2.0, -6.0}, {14.0, 6.0}};
  s.pedestrians = {
      {PedId{1}, {3.0, -3.0}, {0.0, 1.0}},   {PedId{2}, {5.0, 3.0}, {0.0, -1.0}},
      {PedId{3}, {7.0, -2.5}, {0.2, 0.9}},   {PedId{4}, {9.0, 2.0}, {-0.5, 0.0}},
      {PedId{5}, {4.0, 1.5}, {0.0, 0.0}},    {PedId{6}, {11.0, -4.5}, {0.0, 0.0}},
      {PedId{7}, {12.0, -4.0}, {0.0, 0.0}},  {PedId{8}, {6.0, 4.5}, {1.0, 0.0}},
  };
  return s;
}

TEST(RenderSvg, DrawsOnePlanningCycleOfAHandMadeScene) {
  const Scene scene = small_scene();
  const PlanResult result = plan(scene);
  ASSERT_EQ(result.status, PlanStatus::ok) << result.reason;
  SvgOptions opt;
  opt.title = "hand-made";
  opt.trial = 3;
  opt.time_s = 12.5;
  const std::string svg = render_svg(scene, result, opt);
  const XmlDoc doc = check_document(svg, svg);
  ASSERT_TRUE(doc.ok);

  EXPECT_EQ(with_class(doc, "circle", "pedestrian").size(), scene.pedestrians.size());
  EXPECT_EQ(with_class(doc, "path", "velocity").size(), moving(scene));
  EXPECT_EQ(with_class(doc, "text", "ped-id").size(), scene.pedestrians.size());
  EXPECT_EQ(with_class(doc, "polygon", "channel").size(), result.channel.size());
  EXPECT_FALSE(result.channel.empty());
  const auto path = with_class(doc, "polyline", "path");
  ASSERT_EQ(path.size(), 1u);
  EXPECT_EQ(points_of(*path[0]).size(), result.path.points.size());
  EXPECT_EQ(with_class(doc, "circle", "robot").size(), 1u);
  EXPECT_EQ(with_class(doc, "line", "heading").size(), 1u);
  EXPECT_EQ(with_class(doc, "polygon", "goal").size(), 1u);
  EXPECT_EQ(with_class(doc, "circle", "free-circle").size(), 0u) << "the free circle is drawn for no_path only";
  EXPECT_EQ(with_class(doc, "text", "reason").size(), 0u);
  // Four workspace corners are anchors inside the view.
  EXPECT_EQ(with_class(doc, "rect", "anchor").size(), 4u);

  // Every gate is feasible in a found channel: one blue line per gate.
  EXPECT_EQ(with_class(doc, "line", "gate-open").size(), result.gates.size());
  EXPECT_EQ(with_class(doc, "line", "gate-closed").size(), 0u);
  std::size_t circles = 0;
  for (const Circle& c : result.circles) circles += c.radius > 0.0 ? 1 : 0;
  EXPECT_EQ(with_class(doc, "circle", "clearance").size(), circles);
  EXPECT_GT(circles, 0u);
  EXPECT_GT(with_class(doc, "line", "tri-edge").size(), scene.pedestrians.size());

  // The title line carries the options and the status.
  const auto title = with_class(doc, "text", "title");
  ASSERT_EQ(title.size(), 1u);
  EXPECT_NE(title[0]->text.find("hand-made"), std::string::npos) << title[0]->text;
  EXPECT_NE(title[0]->text.find("trial 3"), std::string::npos) << title[0]->text;
  EXPECT_NE(title[0]->text.find("t = 12.50 s"), std::string::npos) << title[0]->text;
  EXPECT_NE(title[0]->text.find("ok"), std::string::npos) << title[0]->text;
  EXPECT_EQ(with_class(doc, "path", "scale-bar").size(), 1u);
}

TEST(RenderSvg, MapsWorldToPixelsWithYUpAndDiscsOfTheGivenRadius) {
  const Scene scene = small_scene();
  const PlanResult result = plan(scene);
  SvgOptions opt;
  opt.pedestrian_radius_m = 0.4;
  const XmlDoc doc = check_document(render_svg(scene, result, opt), "");
  ASSERT_TRUE(doc.ok);
  const Mapping m = mapping_from_robot_and_goal(doc, scene);
  ASSERT_GT(m.scale, 0.0);
  const auto discs = with_class(doc, "circle", "pedestrian");
  ASSERT_EQ(discs.size(), scene.pedestrians.size());
  for (std::size_t i = 0; i < discs.size(); ++i) {
    const Vec2 want = m.to_px(scene.pedestrians[i].position);
    EXPECT_NEAR(std::stod(discs[i]->attrs.at("cx")), want.x, 0.01) << "pedestrian " << i;
    EXPECT_NEAR(std::stod(discs[i]->attrs.at("cy")), want.y, 0.01) << "pedestrian " << i;  // y flipped
    EXPECT_NEAR(std::stod(discs[i]->attrs.at("r")), 0.4 * m.scale, 0.01);
  }
  // The velocity arrow of pedestrian 1 (moving +y) starts at its centre and points up on screen,
  // arrow_s * |v| = 1 m long.
  const auto arrows = with_class(doc, "path", "velocity");
  ASSERT_FALSE(arrows.empty());
  const std::vector<double> d = numbers_in(arrows[0]->attrs.at("d"));
  ASSERT_GE(d.size(), 4u);
  const Vec2 from = m.to_px(scene.pedestrians[0].position);
  const Vec2 to = m.to_px(scene.pedestrians[0].position + scene.pedestrians[0].velocity);
  EXPECT_NEAR(d[0], from.x, 0.01);
  EXPECT_NEAR(d[1], from.y, 0.01);
  EXPECT_NEAR(d[2], to.x, 0.01);
  EXPECT_NEAR(d[3], to.y, 0.01);
  EXPECT_LT(d[3], d[1]) << "world +y must point up in the picture";
}

TEST(RenderSvg, DrawsCloseUncrossedPedestrianPairsAsUnsafeEdges) {
  // Pedestrians 6 and 7 stand 1.12 m apart (< d_thresh = 2.2 m): the closest pair is always a
  // Delaunay edge, and the channel runs far from it.
  const Scene scene = small_scene();
  const PlanResult result = plan(scene);
  const XmlDoc doc = check_document(render_svg(scene, result), "");
  ASSERT_TRUE(doc.ok);
  const Mapping m = mapping_from_robot_and_goal(doc, scene);
  const Vec2 a = m.to_px(scene.pedestrians[5].position);
  const Vec2 b = m.to_px(scene.pedestrians[6].position);
  bool found = false;
  for (const Element* e : with_class(doc, "line", "unsafe")) {
    const Vec2 p{std::stod(e->attrs.at("x1")), std::stod(e->attrs.at("y1"))};
    const Vec2 q{std::stod(e->attrs.at("x2")), std::stod(e->attrs.at("y2"))};
    found = found || (distance(p, a) < 0.01 && distance(q, b) < 0.01) || (distance(p, b) < 0.01 && distance(q, a) < 0.01);
    // Every unsafe edge is shorter than d_thresh in the world.
    EXPECT_LT(distance(p, q) / m.scale, PlannerConfig{}.d_thresh() + 1e-3);
  }
  EXPECT_TRUE(found) << "the edge 6-7 should be drawn as unsafe";

  // A smaller d_thresh makes the pair safe.
  SvgOptions opt;
  opt.config.r_obs = 0.4;
  opt.config.s_safe = 0.1;  // d_thresh = 1.0 < 1.12
  const XmlDoc doc2 = check_document(render_svg(scene, result, opt), "");
  for (const Element* e : with_class(doc2, "line", "unsafe")) {
    const Vec2 p{std::stod(e->attrs.at("x1")), std::stod(e->attrs.at("y1"))};
    const Vec2 q{std::stod(e->attrs.at("x2")), std::stod(e->attrs.at("y2"))};
    EXPECT_LT(distance(p, q) / m.scale, 1.0 + 1e-3);
  }
}

TEST(RenderSvg, DrawsTheFreeCircleAndTheReasonWhenThereIsNoPath) {
  // The robot stands in a ring of six standing pedestrians 1.5 m from it: every gate is 1.5 m wide,
  // narrower than d_thresh forever.
  Scene scene;
  scene.robot = {{0.0, 0.0}, 0.0, 0.0};
  scene.goal = {10.0, 0.0};
  for (int k = 0; k < 6; ++k) {
    const double a = k * std::numbers::pi / 3.0 + 0.1;
    scene.pedestrians.push_back({PedId{k + 1}, {1.5 * std::cos(a), 1.5 * std::sin(a)}, {}});
  }
  const PlanResult result = plan(scene);
  ASSERT_EQ(result.status, PlanStatus::no_path);
  ASSERT_TRUE(result.local_free_circle.has_value());
  ASSERT_FALSE(result.reason.empty());
  const std::string svg = render_svg(scene, result);
  const XmlDoc doc = check_document(svg, svg);
  ASSERT_TRUE(doc.ok);
  const auto free = with_class(doc, "circle", "free-circle");
  ASSERT_EQ(free.size(), 1u);
  const Mapping m = mapping_from_robot_and_goal(doc, scene);
  EXPECT_NEAR(std::stod(free[0]->attrs.at("r")), result.local_free_circle->radius * m.scale, 0.01);
  const auto reason = with_class(doc, "text", "reason");
  ASSERT_EQ(reason.size(), 1u);
  EXPECT_NE(reason[0]->text.find(escape_xml(result.reason)), std::string::npos) << reason[0]->text;
  EXPECT_EQ(with_class(doc, "path", "velocity").size(), 0u) << "standing pedestrians have no arrows";
  EXPECT_EQ(with_class(doc, "polyline", "path").size(), 0u);
  // All six ring edges are 1.5 m < d_thresh and uncrossed: unsafe.
  EXPECT_GE(with_class(doc, "line", "unsafe").size(), 6u);
}

TEST(RenderSvg, EscapesTitleAndReasonForXml) {
  EXPECT_EQ(escape_xml("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&apos;");
  EXPECT_EQ(escape_xml(std::string("x\x01y\tz", 5)), "x y\tz");
  EXPECT_EQ(escape_xml("caf\xc3\xa9"), "caf\xc3\xa9") << "UTF-8 passes through";

  Scene scene = small_scene();
  PlanResult result;  // a hand-made no_path result
  result.status = PlanStatus::no_path;
  result.reason = "gate <3 & 4> is \"closed\"";
  result.local_free_circle = Circle{{1.0, 0.0}, 1.5};
  SvgOptions opt;
  opt.title = "eth_univ <&> 'quoted'";
  const std::string svg = render_svg(scene, result, opt);
  const XmlDoc doc = check_document(svg, svg);
  ASSERT_TRUE(doc.ok);
  EXPECT_NE(svg.find("eth_univ &lt;&amp;&gt; &apos;quoted&apos;"), std::string::npos);
  EXPECT_NE(svg.find("gate &lt;3 &amp; 4&gt; is &quot;closed&quot;"), std::string::npos);
  EXPECT_EQ(svg.find("<3"), std::string::npos);
}

TEST(RenderSvg, SkipsNonFiniteItemsInsteadOfPrintingThem) {
  const Scene scene = small_scene();
  PlanResult result = plan(scene);
  ASSERT_EQ(result.status, PlanStatus::ok);
  const double nan = std::nan("");
  const std::size_t n_points = result.path.points.size();
  result.path.points.insert(result.path.points.begin() + 1, Vec2{nan, 1.0});
  result.circles.push_back({{kInfinity, 0.0}, 1.0});
  result.circles.push_back({{1.0, 0.0}, nan});
  result.channel.push_back({0, 1, 99999});  // out of range: skipped
  result.vertices.push_back({PedId{-99}, {nan, nan}, true});
  result.local_free_circle = Circle{{nan, 0.0}, 1.0};
  result.path.length_m = nan;
  SvgOptions opt;
  opt.time_s = kInfinity;
  opt.trail = {{0.0, 0.0}, {nan, 0.0}, {-1.0, 0.5}};
  const std::string svg = render_svg(scene, result, opt);
  const XmlDoc doc = check_document(svg, svg);
  ASSERT_TRUE(doc.ok);
  EXPECT_EQ(points_of(*with_class(doc, "polyline", "path").at(0)).size(), n_points);
  EXPECT_EQ(points_of(*with_class(doc, "polyline", "trail").at(0)).size(), 2u);
  EXPECT_EQ(with_class(doc, "polygon", "channel").size(), result.channel.size() - 1);
  const std::string low = lower(svg);
  EXPECT_EQ(low.find("nan"), std::string::npos);
  EXPECT_EQ(low.find("inf"), std::string::npos);
}

TEST(RenderSvg, DrawsSensorRangeAndTrailWhenAsked) {
  const Scene scene = small_scene();
  const PlanResult result = plan(scene);
  SvgOptions opt;
  opt.sensor_range_m = 5.0;
  opt.trail = {{-1.5, -1.0}, {-1.0, -0.5}, {-0.5, -0.2}, {0.0, 0.0}};
  opt.show_ids = false;
  opt.show_triangulation = false;
  const XmlDoc doc = check_document(render_svg(scene, result, opt), "");
  ASSERT_TRUE(doc.ok);
  const auto sensor = with_class(doc, "circle", "sensor");
  ASSERT_EQ(sensor.size(), 1u);
  const Mapping m = mapping_from_robot_and_goal(doc, scene);
  EXPECT_NEAR(std::stod(sensor[0]->attrs.at("r")), 5.0 * m.scale, 0.01);
  const auto trail = with_class(doc, "polyline", "trail");
  ASSERT_EQ(trail.size(), 1u);
  EXPECT_EQ(points_of(*trail[0]).size(), 4u);
  EXPECT_EQ(with_class(doc, "text", "ped-id").size(), 0u);
  EXPECT_EQ(with_class(doc, "line", "tri-edge").size(), 0u);
}

TEST(RenderSvg, FitsTheViewAroundTheCrowdWhenThereIsNoWorkspace) {
  Scene scene;
  scene.robot = {{100.0, 50.0}, 1.0, 0.0};
  scene.goal = {104.0, 50.0};
  scene.pedestrians = {{PedId{42}, {102.0, 51.0}, {0.3, 0.0}}, {PedId{43}, {102.0, 48.0}, {0.0, 0.0}}};
  const PlanResult result = plan(scene);
  const std::string svg = render_svg(scene, result);
  const XmlDoc doc = check_document(svg, svg);  // frame anchors and far edges are clipped away
  ASSERT_TRUE(doc.ok);
  const Box box = view_box(doc);
  const Mapping m = mapping_from_robot_and_goal(doc, scene);
  // View: x in [100 - 1.5, 104 + 1.5], so the robot sits 1.5 m from the left edge.
  EXPECT_NEAR(m.to_px(scene.robot.position).x, 1.5 * m.scale, 0.01);
  EXPECT_NEAR(box.w, 7.0 * m.scale, 0.01);
  EXPECT_NEAR(std::max(box.w, box.h - 30.0), SvgOptions{}.size_px, 0.01);
  EXPECT_EQ(with_class(doc, "rect", "anchor").size(), 0u) << "the frame lies outside the view";
}

TEST(RenderSvg, RejectsOptionsOutOfRange) {
  const Scene scene = small_scene();
  const PlanResult result = plan(scene);
  auto with = [&](auto set) {
    SvgOptions o;
    set(o);
    return o;
  };
  EXPECT_THROW(render_svg(scene, result, with([](SvgOptions& o) { o.pedestrian_radius_m = 0.0; })), std::invalid_argument);
  EXPECT_THROW(render_svg(scene, result, with([](SvgOptions& o) { o.arrow_s = -1.0; })), std::invalid_argument);
  EXPECT_THROW(render_svg(scene, result, with([](SvgOptions& o) { o.sensor_range_m = std::nan(""); })), std::invalid_argument);
  EXPECT_THROW(render_svg(scene, result, with([](SvgOptions& o) { o.margin_m = -1.0; })), std::invalid_argument);
  EXPECT_THROW(render_svg(scene, result, with([](SvgOptions& o) { o.size_px = 1.0; })), std::invalid_argument);
  EXPECT_THROW(render_svg(scene, result, with([](SvgOptions& o) { o.config.r_obs = -1.0; })), std::invalid_argument);
}

TEST(RenderSvg, RandomCrowdsGiveWellFormedDocumentsWithOneDiscPerPedestrian) {
  const std::uint64_t seed = testkit::test_seed();
  const int count = testkit::test_count(30);
  Random rng(seed);
  for (int trial = 0; trial < count; ++trial) {
    CrowdSpec spec;
    spec.pedestrians = rng.integer(0, 40);
    spec.density_per_m2 = rng.uniform(0.05, 0.6);
    spec.speed_mps = rng.uniform(0.0, 1.8);
    spec.workspace = rng.uniform(0.0, 1.0) < 0.5;
    const std::uint64_t scene_seed = seed + static_cast<std::uint64_t>(trial);
    const Scene scene = random_crowd(spec, scene_seed);
    const std::string context = "seed " + std::to_string(scene_seed) + " scene " + testkit::describe(scene);
    const PlanResult result = plan(scene);
    const std::string svg = render_svg(scene, result);
    const XmlDoc doc = check_document(svg, context);
    ASSERT_TRUE(doc.ok) << context;
    ASSERT_EQ(with_class(doc, "circle", "pedestrian").size(), scene.pedestrians.size()) << context;
    ASSERT_EQ(with_class(doc, "path", "velocity").size(), moving(scene)) << context;
    ASSERT_EQ(with_class(doc, "circle", "free-circle").size(), result.status == PlanStatus::no_path ? 1u : 0u) << context;
    if (result.status == PlanStatus::ok) {
      ASSERT_EQ(points_of(*with_class(doc, "polyline", "path").at(0)).size(), result.path.points.size()) << context;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The example scenes: each renders to a well-formed document; with DYNCHAN_RENDER_OUT set, the
// SVGs are written there for a look.

TEST(RenderSvg, RendersEveryExampleScene) {
  const char* src = std::getenv("DYNCHAN_SOURCE_DIR");
  if (src == nullptr) GTEST_SKIP() << "DYNCHAN_SOURCE_DIR not set";
  const std::filesystem::path examples = std::filesystem::path(src) / "examples";
  if (!std::filesystem::is_directory(examples)) GTEST_SKIP() << "no examples/ directory";
  const char* out = std::getenv("DYNCHAN_RENDER_OUT");
  int rendered = 0;
  for (const auto& entry : std::filesystem::directory_iterator(examples)) {
    if (entry.path().extension() != ".json") continue;
    const io::PlanRequest req = io::parse_plan_request(testkit::read_file(entry.path()));
    const PlanResult result = plan(req.scene, req.config);
    SvgOptions opt;
    opt.title = entry.path().stem().string();
    opt.config = req.config;
    const std::string svg = render_svg(req.scene, result, opt);
    const XmlDoc doc = check_document(svg, entry.path().string());
    EXPECT_TRUE(doc.ok) << entry.path();
    EXPECT_EQ(with_class(doc, "circle", "pedestrian").size(), req.scene.pedestrians.size()) << entry.path();
    if (out != nullptr) io::write_file_atomically(std::filesystem::path(out) / (entry.path().stem().string() + ".svg"), svg);
    ++rendered;
  }
  EXPECT_GT(rendered, 0);
}

}  // namespace
}  // namespace dynchan::render

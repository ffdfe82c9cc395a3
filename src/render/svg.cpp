// SPDX-License-Identifier: MIT
// render_svg(): one planning cycle as an SVG document. World coordinates (metres, y up) are mapped
// to SVG user units (pixels, y down) by View::to_px; lines and polygons are clipped to the view so
// that every printed coordinate lies inside the viewBox.
#include "dynchan/render/svg.hpp"
#include "dynchan/text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <set>
#include <stdexcept>
#include <utility>

#include "dynchan/triangulation/triangulation.hpp"

namespace dynchan::render {

namespace {

/// Height of the title band above the map (px).
constexpr double kTitleBandPx = 30.0;
/// Smallest extent of the fitted view on either axis (m), so that a lone point still gets a view.
constexpr double kMinViewExtentM = 1.0;

/// A number with three decimals; "-0.000" becomes "0.000". Callers skip non-finite values.
std::string num(double v) {
  if (!std::isfinite(v)) return "0";  // defensive only: every caller checks finiteness first
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  std::string s = buf;
  if (s == "-0.000") s = "0.000";
  return s;
}

bool finite_circle(const Circle& c) { return is_finite(c.center) && std::isfinite(c.radius); }

/// Axis-aligned bounds of finite points.
struct Bounds {
  Vec2 lo{kInfinity, kInfinity};
  Vec2 hi{-kInfinity, -kInfinity};
  void extend(Vec2 p) {
    if (!is_finite(p)) return;
    lo = {std::min(lo.x, p.x), std::min(lo.y, p.y)};
    hi = {std::max(hi.x, p.x), std::max(hi.y, p.y)};
  }
  [[nodiscard]] bool valid() const { return lo.x <= hi.x && lo.y <= hi.y; }
};

/// The visible world rectangle and its mapping to SVG user units.
struct View {
  Vec2 lo;               ///< World lower-left corner (m).
  Vec2 hi;               ///< World upper-right corner (m).
  double scale = 1.0;    ///< px per m.
  double width_px = 0.0;
  double height_px = 0.0;  ///< Whole document, title band included.

  [[nodiscard]] Vec2 to_px(Vec2 p) const { return {(p.x - lo.x) * scale, kTitleBandPx + (hi.y - p.y) * scale}; }
  [[nodiscard]] bool contains(Vec2 p) const { return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y; }
  [[nodiscard]] std::string px_x(Vec2 p) const { return num(to_px(p).x); }
  [[nodiscard]] std::string px_y(Vec2 p) const { return num(to_px(p).y); }
  [[nodiscard]] std::string px_pair(Vec2 p) const { return px_x(p) + "," + px_y(p); }
};

View fit_view(const Scene& scene, const PlanResult& result, const SvgOptions& options) {
  Bounds b;
  if (scene.workspace && is_finite(scene.workspace->min) && is_finite(scene.workspace->max)) {
    b.extend(scene.workspace->min);
    b.extend(scene.workspace->max);
  } else {
    for (const Pedestrian& p : scene.pedestrians) b.extend(p.position);
  }
  b.extend(scene.robot.position);
  b.extend(scene.goal);
  for (const Vec2& p : result.path.points) b.extend(p);
  for (const Vec2& p : options.trail) b.extend(p);
  if (!b.valid()) b = Bounds{{-kMinViewExtentM, -kMinViewExtentM}, {kMinViewExtentM, kMinViewExtentM}};

  View v;
  v.lo = b.lo - Vec2{options.margin_m, options.margin_m};
  v.hi = b.hi + Vec2{options.margin_m, options.margin_m};
  if (v.hi.x - v.lo.x < kMinViewExtentM) {
    const double c = 0.5 * (v.lo.x + v.hi.x);
    v.lo.x = c - 0.5 * kMinViewExtentM;
    v.hi.x = c + 0.5 * kMinViewExtentM;
  }
  if (v.hi.y - v.lo.y < kMinViewExtentM) {
    const double c = 0.5 * (v.lo.y + v.hi.y);
    v.lo.y = c - 0.5 * kMinViewExtentM;
    v.hi.y = c + 0.5 * kMinViewExtentM;
  }
  const double ex = v.hi.x - v.lo.x;
  const double ey = v.hi.y - v.lo.y;
  v.scale = options.size_px / std::max(ex, ey);
  v.width_px = ex * v.scale;
  v.height_px = kTitleBandPx + ey * v.scale;
  return v;
}

/// Clips segment [a, b] to the view rectangle (Liang-Barsky). False when nothing is left.
bool clip_segment(const View& view, Vec2& a, Vec2& b) {
  if (!is_finite(a) || !is_finite(b)) return false;
  const Vec2 d = b - a;
  double t0 = 0.0;
  double t1 = 1.0;
  const double p[4] = {-d.x, d.x, -d.y, d.y};
  const double q[4] = {a.x - view.lo.x, view.hi.x - a.x, a.y - view.lo.y, view.hi.y - a.y};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;  // parallel to this side and outside it
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0.0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (t0 > t1) return false;
  }
  const Vec2 a0 = a;
  a = a0 + d * t0;
  b = a0 + d * t1;
  // Rounding may leave a coordinate a hair outside; pin it to the rectangle.
  for (Vec2* e : {&a, &b}) {
    e->x = std::clamp(e->x, view.lo.x, view.hi.x);
    e->y = std::clamp(e->y, view.lo.y, view.hi.y);
  }
  return true;
}

/// Clips a convex or concave polygon to the view rectangle (Sutherland-Hodgman).
std::vector<Vec2> clip_polygon(const View& view, std::vector<Vec2> poly) {
  // Each side as: inside(p) = sign * (coord(p) - bound) >= 0.
  struct Side {
    bool is_x;
    double bound;
    double sign;
  };
  const Side sides[4] = {{true, view.lo.x, 1.0}, {true, view.hi.x, -1.0}, {false, view.lo.y, 1.0}, {false, view.hi.y, -1.0}};
  for (const Side& s : sides) {
    if (poly.empty()) break;
    auto dist = [&](Vec2 p) { return s.sign * ((s.is_x ? p.x : p.y) - s.bound); };
    std::vector<Vec2> out;
    out.reserve(poly.size() + 2);
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Vec2 cur = poly[i];
      const Vec2 nxt = poly[(i + 1) % poly.size()];
      const double dc = dist(cur);
      const double dn = dist(nxt);
      if (dc >= 0.0) out.push_back(cur);
      if ((dc >= 0.0) != (dn >= 0.0)) {
        Vec2 x = lerp(cur, nxt, dc / (dc - dn));
        if (s.is_x) x.x = s.bound; else x.y = s.bound;  // exactly on the side
        out.push_back(x);
      }
    }
    poly = std::move(out);
  }
  for (Vec2& p : poly) {
    p.x = std::clamp(p.x, view.lo.x, view.hi.x);
    p.y = std::clamp(p.y, view.lo.y, view.hi.y);
  }
  return poly;
}

/// Appends SVG elements to a string.
class Writer {
 public:
  explicit Writer(const View& view) : view_(view) {}

  void raw(std::string_view s) { out_ += s; }

  void line(std::string_view cls, Vec2 a, Vec2 b) {
    if (!clip_segment(view_, a, b)) return;
    out_ += "<line class=\"" + std::string(cls) + "\" x1=\"" + view_.px_x(a) + "\" y1=\"" + view_.px_y(a) +
            "\" x2=\"" + view_.px_x(b) + "\" y2=\"" + view_.px_y(b) + "\"/>\n";
  }

  /// A circle of world radius r (m) at world point c; skipped when not finite or not positive.
  void circle(std::string_view cls, Vec2 c, double r_m) { circle_px(cls, c, r_m * view_.scale); }

  void circle_px(std::string_view cls, Vec2 c, double r_px) {
    if (!is_finite(c) || !std::isfinite(r_px) || !(r_px > 0.0)) return;
    out_ += "<circle class=\"" + std::string(cls) + "\" cx=\"" + view_.px_x(c) + "\" cy=\"" + view_.px_y(c) +
            "\" r=\"" + num(r_px) + "\"/>\n";
  }

  void polygon(std::string_view cls, const std::vector<Vec2>& world) {
    const std::vector<Vec2> poly = clip_polygon(view_, world);
    if (poly.size() < 3) return;
    out_ += "<polygon class=\"" + std::string(cls) + "\" points=\"" + points(poly) + "\"/>\n";
  }

  /// A polyline through the finite points, when at least two are finite (not clipped: the view is
  /// fitted around the path and the trail).
  void polyline(std::string_view cls, const std::vector<Vec2>& world) {
    std::vector<Vec2> pts;
    pts.reserve(world.size());
    for (const Vec2& p : world)
      if (is_finite(p)) pts.push_back(p);
    if (pts.size() < 2) return;
    out_ += "<polyline class=\"" + std::string(cls) + "\" points=\"" + points(pts) + "\"/>\n";
  }

  /// Text at world point p offset by (dx, dy) px.
  void text_at(std::string_view cls, Vec2 p, double dx, double dy, std::string_view text) {
    if (!is_finite(p)) return;
    const Vec2 q = view_.to_px(p);
    text_px(cls, q.x + dx, q.y + dy, text);
  }

  void text_px(std::string_view cls, double x, double y, std::string_view text) {
    out_ += "<text class=\"" + std::string(cls) + "\" x=\"" + num(x) + "\" y=\"" + num(y) + "\">" +
            escape_xml(text) + "</text>\n";
  }

  [[nodiscard]] std::string take() { return std::move(out_); }

 private:
  std::string points(const std::vector<Vec2>& pts) const {
    std::string s;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (i > 0) s += ' ';
      s += view_.px_pair(pts[i]);
    }
    return s;
  }

  const View& view_;
  std::string out_;
};

void check_options(const SvgOptions& o) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("render_svg: ") + what);
  };
  require(std::isfinite(o.pedestrian_radius_m) && o.pedestrian_radius_m > 0.0, "pedestrian_radius_m must be finite and > 0");
  require(std::isfinite(o.robot_radius_m) && o.robot_radius_m > 0.0, "robot_radius_m must be finite and > 0");
  require(std::isfinite(o.arrow_s) && o.arrow_s >= 0.0, "arrow_s must be finite and >= 0");
  require(std::isfinite(o.sensor_range_m) && o.sensor_range_m >= 0.0, "sensor_range_m must be finite and >= 0");
  require(std::isfinite(o.margin_m) && o.margin_m >= 0.0, "margin_m must be finite and >= 0");
  require(std::isfinite(o.size_px) && o.size_px >= 100.0 && o.size_px <= 1e5, "size_px must be in [100, 1e5]");
  validate(o.config);
}

/// Scale-bar length: 1 m, 5 m, 10 m, 50 m, ... the largest not above a quarter of the view width.
double scale_bar_m(double view_width_m) {
  double len = 1.0;
  for (int step = 0; step < 40; ++step) {
    const double next = len * (step % 2 == 0 ? 5.0 : 2.0);
    if (next > 0.25 * view_width_m) break;
    len = next;
  }
  return len;
}

std::string title_line(const Scene& scene, const PlanResult& result, const SvgOptions& o) {
  std::vector<std::string> parts;
  if (!o.title.empty()) parts.push_back(o.title);
  if (o.trial) parts.push_back("trial " + std::to_string(*o.trial));
  if (o.time_s && std::isfinite(*o.time_s)) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "t = %.2f s", *o.time_s);
    parts.emplace_back(buf);
  }
  std::string status(to_string(result.status));
  if (has_path(result.status) && std::isfinite(result.path.length_m) && std::isfinite(result.path.duration_s)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, ": path %.2f m, %.2f s", result.path.length_m, result.path.duration_s);
    status += buf;
  }
  parts.push_back(status);
  parts.push_back(std::to_string(scene.pedestrians.size()) + " pedestrians");
  std::string line;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) line += "  |  ";
    line += parts[i];
  }
  return line;
}

/// Font size (px) at which a line of text fits `width_px`, at most `preferred_px` and at least
/// 7 px; sans-serif glyphs average about 0.55 em, UTF-8 continuation bytes are not counted.
double fitting_font_px(std::string_view text, double preferred_px, double width_px) {
  const auto glyphs = static_cast<double>(
      std::count_if(text.begin(), text.end(), [](char c) { return (static_cast<unsigned char>(c) & 0xC0) != 0x80; }));
  if (glyphs == 0.0) return preferred_px;
  return std::clamp(width_px / (0.55 * glyphs), 7.0, preferred_px);
}

std::pair<std::int64_t, std::int64_t> edge_key(PedId a, PedId b) {
  return std::minmax(a.value, b.value);
}

}  // namespace

std::string escape_xml(std::string_view raw) {
  const std::string text = valid_utf8(raw);  // an SVG is UTF-8: a Latin-1 file name in a title would break it
  std::string s;
  s.reserve(text.size() + 8);
  for (const char c : text) {
    switch (c) {
      case '&': s += "&amp;"; break;
      case '<': s += "&lt;"; break;
      case '>': s += "&gt;"; break;
      case '"': s += "&quot;"; break;
      case '\'': s += "&apos;"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') {
          s += ' ';
        } else {
          s += c;
        }
    }
  }
  return s;
}

namespace {

/// The vertices of a result by id (gates name their ends by id): the first vertex of each id.
class VertexIndex {
 public:
  explicit VertexIndex(const std::vector<ChannelVertex>& verts) : verts_(verts) {
    for (std::size_t i = 0; i < verts.size(); ++i) index_of_.emplace(verts[i].id.value, i);
  }
  [[nodiscard]] const ChannelVertex* find(PedId id) const {
    const auto it = index_of_.find(id.value);
    return it == index_of_.end() ? nullptr : &verts_[it->second];
  }

 private:
  const std::vector<ChannelVertex>& verts_;
  std::map<std::int64_t, std::size_t> index_of_;
};

/// The XML declaration, the svg element, its title and the white background.
void draw_document_head(Writer& w, const View& view, const std::string& title) {
  w.raw("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
  w.raw("<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" + num(view.width_px) + "\" height=\"" +
        num(view.height_px) + "\" viewBox=\"0 0 " + num(view.width_px) + " " + num(view.height_px) +
        "\" font-family=\"sans-serif\">\n");
  w.raw("<title>" + escape_xml(title) + "</title>\n");
  w.raw("<rect class=\"background\" x=\"0\" y=\"0\" width=\"" + num(view.width_px) + "\" height=\"" +
        num(view.height_px) + "\" fill=\"white\"/>\n");
}

void draw_workspace(Writer& w, const Scene& scene) {
  if (!scene.workspace) return;
  w.raw("<g class=\"workspace\" fill=\"none\" stroke=\"#444\" stroke-width=\"1.5\">\n");
  const Vec2 lo = scene.workspace->min;
  const Vec2 hi = scene.workspace->max;
  w.polygon("workspace", {lo, {hi.x, lo.y}, hi, {lo.x, hi.y}});
  w.raw("</g>\n");
}

/// The dynamic channel: faces shaded green.
void draw_channel(Writer& w, const PlanResult& result) {
  const std::vector<ChannelVertex>& verts = result.vertices;
  w.raw("<g class=\"channel\" fill=\"#2ca02c\" fill-opacity=\"0.25\" stroke=\"none\">\n");
  for (const std::array<int, 3>& f : result.channel) {
    std::vector<Vec2> tri;
    for (const int i : f) {
      if (i < 0 || static_cast<std::size_t>(i) >= verts.size() || !is_finite(verts[static_cast<std::size_t>(i)].position)) break;
      tri.push_back(verts[static_cast<std::size_t>(i)].position);
    }
    if (tri.size() == 3) w.polygon("channel", tri);
  }
  w.raw("</g>\n");
}

/// The edges of the Delaunay triangulation of the reported vertices with finite positions, as
/// pairs of indices into them, ascending.
std::set<std::pair<std::size_t, std::size_t>> triangulation_edges(const std::vector<ChannelVertex>& verts) {
  std::vector<Vec2> points;
  std::vector<std::size_t> point_vertex;  // triangulation input index -> index into verts
  for (std::size_t i = 0; i < verts.size(); ++i) {
    if (!is_finite(verts[i].position)) continue;
    points.push_back(verts[i].position);
    point_vertex.push_back(i);
  }
  std::set<std::pair<std::size_t, std::size_t>> edges;
  if (points.size() >= 3) {
    const Triangulation tri(points);
    for (const Face& f : tri.faces()) {
      for (int k = 0; k < 3; ++k) {
        const std::size_t a = point_vertex[static_cast<std::size_t>(f.v[static_cast<std::size_t>(k)])];
        const std::size_t b = point_vertex[static_cast<std::size_t>(f.v[static_cast<std::size_t>((k + 1) % 3)])];
        edges.insert(std::minmax(a, b));
      }
    }
  }
  return edges;
}

bool gate_open(const GateCrossing& g) { return !g.checked || g.feasible.contains(g.eta_s); }

/// The triangulation (when shown), the edges between two pedestrians closer than d_thresh that the
/// channel does not cross (unsafe now), and crossed gates that are not feasible at their ETA (a
/// found channel has none; drawn for honesty).
void draw_edges(Writer& w, const PlanResult& result, const SvgOptions& options, const VertexIndex& index) {
  const std::vector<ChannelVertex>& verts = result.vertices;
  std::set<std::pair<std::int64_t, std::int64_t>> gate_edges;
  for (const GateCrossing& g : result.gates) gate_edges.insert(edge_key(g.a, g.b));
  const std::set<std::pair<std::size_t, std::size_t>> edges = triangulation_edges(verts);
  if (options.show_triangulation) {
    w.raw("<g class=\"triangulation\" stroke=\"#c8c8c8\" stroke-width=\"1\">\n");
    for (const auto& [a, b] : edges) w.line("tri-edge", verts[a].position, verts[b].position);
    w.raw("</g>\n");
  }
  const double d_thresh = options.config.d_thresh();
  w.raw("<g class=\"unsafe\" stroke=\"#d62728\" stroke-width=\"2\" stroke-dasharray=\"6 4\">\n");
  for (const auto& [a, b] : edges) {
    const ChannelVertex& va = verts[a];
    const ChannelVertex& vb = verts[b];
    if (va.is_anchor || vb.is_anchor || gate_edges.contains(edge_key(va.id, vb.id))) continue;
    if (distance(va.position, vb.position) < d_thresh) w.line("unsafe", va.position, vb.position);
  }
  for (const GateCrossing& g : result.gates) {
    const ChannelVertex* a = index.find(g.a);
    const ChannelVertex* b = index.find(g.b);
    if (a && b && !gate_open(g)) w.line("gate-closed", a->position, b->position);
  }
  w.raw("</g>\n");
}

/// Gates crossed that are feasible at the robot's arrival.
void draw_open_gates(Writer& w, const PlanResult& result, const VertexIndex& index) {
  w.raw("<g class=\"gates\" stroke=\"#1f77b4\" stroke-width=\"3\" stroke-linecap=\"round\">\n");
  for (const GateCrossing& g : result.gates) {
    const ChannelVertex* a = index.find(g.a);
    const ChannelVertex* b = index.find(g.b);
    if (a && b && gate_open(g)) w.line("gate-open", a->position, b->position);
  }
  w.raw("</g>\n");
}

/// Clearance circles, the sensor range and, without a path, the local free circle.
void draw_circles(Writer& w, const Scene& scene, const PlanResult& result, const SvgOptions& options) {
  w.raw("<g class=\"clearance\" fill=\"none\" stroke=\"#555\" stroke-width=\"1\" stroke-dasharray=\"4 3\">\n");
  for (const Circle& c : result.circles)
    if (finite_circle(c) && c.radius > 0.0) w.circle("clearance", c.center, c.radius);
  w.raw("</g>\n");

  if (options.sensor_range_m > 0.0) {
    w.raw("<g class=\"sensor\" fill=\"none\" stroke=\"#d62728\" stroke-width=\"1.5\">\n");
    w.circle("sensor", scene.robot.position, options.sensor_range_m);
    w.raw("</g>\n");
  }

  if (result.status == PlanStatus::no_path && result.local_free_circle && finite_circle(*result.local_free_circle)) {
    w.raw("<g class=\"free-circle\" fill=\"#ff7f0e\" fill-opacity=\"0.12\" stroke=\"#ff7f0e\" stroke-width=\"2.5\">\n");
    w.circle("free-circle", result.local_free_circle->center, result.local_free_circle->radius);
    w.raw("</g>\n");
  }
}

/// The robot's trail so far and the planned path.
void draw_paths(Writer& w, const PlanResult& result, const SvgOptions& options) {
  if (options.trail.size() >= 2) {
    w.raw("<g class=\"trail\" fill=\"none\" stroke=\"#d62728\" stroke-width=\"1\" stroke-opacity=\"0.8\">\n");
    w.polyline("trail", options.trail);
    w.raw("</g>\n");
  }

  w.raw("<g class=\"path\" fill=\"none\" stroke=\"#17becf\" stroke-width=\"2.5\" stroke-linejoin=\"round\">\n");
  w.polyline("path", result.path.points);
  w.raw("</g>\n");
}

/// A pedestrian's velocity arrow, arrow_s long: a stroke and a head of two 7 px strokes at +-25
/// degrees; nothing when it is shorter than a pixel's rounding.
void draw_velocity(Writer& w, const View& view, const Pedestrian& p, double arrow_s) {
  const Vec2 tip = p.position + p.velocity * arrow_s;
  if (!is_finite(p.position) || !is_finite(tip) || !(norm(p.velocity) > 0.0) || !(arrow_s > 0.0)) return;
  const Vec2 a = view.to_px(p.position);
  const Vec2 b = view.to_px(tip);
  const Vec2 back = normalized(a - b) * 7.0;
  if (!is_finite(back) || norm_sq(back) == 0.0) return;
  const double c = std::cos(25.0 * std::numbers::pi / 180.0);
  const double s = std::sin(25.0 * std::numbers::pi / 180.0);
  const Vec2 h1 = b + Vec2{back.x * c - back.y * s, back.x * s + back.y * c};
  const Vec2 h2 = b + Vec2{back.x * c + back.y * s, -back.x * s + back.y * c};
  w.raw("<path class=\"velocity\" d=\"M" + num(a.x) + " " + num(a.y) + " L" + num(b.x) + " " + num(b.y) + " M" +
        num(h1.x) + " " + num(h1.y) + " L" + num(b.x) + " " + num(b.y) + " L" + num(h2.x) + " " + num(h2.y) +
        "\"/>\n");
}

/// Pedestrians (discs and velocity arrows), the static anchors and, when shown, the pedestrians' ids.
void draw_crowd(Writer& w, const View& view, const Scene& scene, const PlanResult& result, const SvgOptions& options) {
  w.raw("<g class=\"pedestrians\" fill=\"#9a9a9a\" stroke=\"#555\" stroke-width=\"1\">\n");
  for (const Pedestrian& p : scene.pedestrians) w.circle("pedestrian", p.position, options.pedestrian_radius_m);
  w.raw("</g>\n");
  w.raw("<g class=\"velocities\" fill=\"none\" stroke=\"black\" stroke-width=\"1.5\" stroke-linecap=\"round\">\n");
  for (const Pedestrian& p : scene.pedestrians) draw_velocity(w, view, p, options.arrow_s);
  w.raw("</g>\n");
  w.raw("<g class=\"anchors\" fill=\"#333\">\n");
  for (const ChannelVertex& v : result.vertices) {
    if (!v.is_anchor || !is_finite(v.position) || !view.contains(v.position)) continue;
    const Vec2 q = view.to_px(v.position);
    w.raw("<rect class=\"anchor\" x=\"" + num(q.x - 4.0) + "\" y=\"" + num(q.y - 4.0) +
          "\" width=\"8\" height=\"8\"/>\n");
  }
  w.raw("</g>\n");
  if (options.show_ids) {
    w.raw("<g class=\"ids\" font-size=\"10\" fill=\"#333\">\n");
    const double dx = options.pedestrian_radius_m * view.scale + 2.0;
    for (const Pedestrian& p : scene.pedestrians)
      w.text_at("ped-id", p.position, dx, -dx, std::to_string(p.id.value));
    w.raw("</g>\n");
  }
}

/// Goal: a five-pointed star, 0.5 m across the points (at least 8 px).
void draw_goal(Writer& w, const View& view, Vec2 goal) {
  if (!is_finite(goal)) return;
  const double outer_px = std::max(8.0, 0.5 * view.scale);
  const Vec2 g = view.to_px(goal);
  std::string pts;
  for (int k = 0; k < 10; ++k) {
    const double r = (k % 2 == 0) ? outer_px : 0.45 * outer_px;
    const double ang = -std::numbers::pi / 2.0 + k * std::numbers::pi / 5.0;
    if (k > 0) pts += ' ';
    pts += num(g.x + r * std::cos(ang)) + "," + num(g.y + r * std::sin(ang));
  }
  w.raw("<polygon class=\"goal\" points=\"" + pts + "\" fill=\"#ffbf00\" stroke=\"#7a5c00\" stroke-width=\"1\"/>\n");
}

/// Robot: red disc with a heading tick.
void draw_robot(Writer& w, const View& view, const RobotState& robot, double robot_radius_m) {
  if (!is_finite(robot.position)) return;
  w.raw("<g class=\"robot\" fill=\"#d62728\" stroke=\"#7f0000\" stroke-width=\"1.5\">\n");
  w.circle("robot", robot.position, robot_radius_m);
  if (std::isfinite(robot.heading_rad)) {
    const Vec2 dir{std::cos(robot.heading_rad), std::sin(robot.heading_rad)};
    const Vec2 a = view.to_px(robot.position);
    const double len_px = std::max(10.0, 2.0 * robot_radius_m * view.scale);
    const Vec2 b = a + Vec2{dir.x, -dir.y} * len_px;
    w.raw("<line class=\"heading\" x1=\"" + num(a.x) + "\" y1=\"" + num(a.y) + "\" x2=\"" + num(b.x) + "\" y2=\"" +
          num(b.y) + "\" stroke-width=\"2.5\"/>\n");
  }
  w.raw("</g>\n");
}

/// Scale bar, bottom left.
void draw_scale_bar(Writer& w, const View& view) {
  const double len_m = scale_bar_m(view.hi.x - view.lo.x);
  const double x0 = 15.0;
  const double y0 = view.height_px - 15.0;
  const double x1 = x0 + len_m * view.scale;
  w.raw("<g class=\"scale-bar\" stroke=\"black\" stroke-width=\"2\">\n");
  w.raw("<path class=\"scale-bar\" d=\"M" + num(x0) + " " + num(y0 - 5.0) + " L" + num(x0) + " " + num(y0) + " L" +
        num(x1) + " " + num(y0) + " L" + num(x1) + " " + num(y0 - 5.0) + "\" fill=\"none\"/>\n");
  w.raw("</g>\n");
  w.raw("<g font-size=\"12\" fill=\"black\">\n");
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g m", len_m);
  w.text_px("scale-label", x0 + 4.0, y0 - 8.0, buf);
  w.raw("</g>\n");
}

/// Title line and, when there is no path, the reason.
void draw_title(Writer& w, const View& view, const std::string& title, const PlanResult& result) {
  w.raw("<line class=\"title-rule\" x1=\"0\" y1=\"" + num(kTitleBandPx) + "\" x2=\"" + num(view.width_px) + "\" y2=\"" +
        num(kTitleBandPx) + "\" stroke=\"#ddd\" stroke-width=\"1\"/>\n");
  w.raw("<g font-size=\"" + num(fitting_font_px(title, 15.0, view.width_px - 20.0)) + "\" fill=\"black\">\n");
  w.text_px("title", 10.0, 20.0, title);
  w.raw("</g>\n");
  if (result.status == PlanStatus::no_path) {
    const std::string reason = "no path: " + result.reason;
    w.raw("<g font-size=\"" + num(fitting_font_px(reason, 13.0, view.width_px - 20.0)) + "\" fill=\"#c05000\">\n");
    w.text_px("reason", 10.0, kTitleBandPx + 18.0, reason);
    w.raw("</g>\n");
  }
}

}  // namespace

std::string render_svg(const Scene& scene, const PlanResult& result, const SvgOptions& options) {
  check_options(options);
  const View view = fit_view(scene, result, options);
  Writer w(view);
  const VertexIndex index(result.vertices);
  const std::string title = title_line(scene, result, options);
  // Back to front.
  draw_document_head(w, view, title);
  draw_workspace(w, scene);
  draw_channel(w, result);
  draw_edges(w, result, options, index);
  draw_open_gates(w, result, index);
  draw_circles(w, scene, result, options);
  draw_paths(w, result, options);
  draw_crowd(w, view, scene, result, options);
  draw_goal(w, view, scene.goal);
  draw_robot(w, view, scene.robot, options.robot_radius_m);
  draw_scale_bar(w, view);
  draw_title(w, view, title, result);
  w.raw("</svg>\n");
  return w.take();
}

}  // namespace dynchan::render

// SPDX-License-Identifier: MIT
#include "dynchan/bench/episode.hpp"
#include "dynchan/planners/safe_channel_planner.hpp"

#include <cmath>
#include <map>
#include <set>

#include "dynchan/planners/dc_planner.hpp"
#include "dynchan/planners/dc_static.hpp"
#include "dynchan/triangulation/triangulation.hpp"

namespace dynchan::bench {

namespace {

using nlohmann::json;

double r2(double v) { return std::isfinite(v) ? std::round(v * 100.0) / 100.0 : 0.0; }
double r3(double v) { return std::isfinite(v) ? std::round(v * 1000.0) / 1000.0 : 0.0; }

// The Dynamic Channel planner inside `planner`, if it is one.
const planners::DynamicChannelPlanner* channel_planner(const planners::Planner* planner) {
  if (const auto* dc = dynamic_cast<const planners::DynamicChannelPlanner*>(planner)) return dc;
  if (const auto* st = dynamic_cast<const planners::StaticChannelPlanner*>(planner)) return &st->inner();
  if (const auto* safe = dynamic_cast<const planners::SafeChannelPlanner*>(planner)) return &safe->route();
  return nullptr;
}

void record_channel(const planners::DynamicChannelPlanner& dc, EpisodeFrame& f) {
  const PlanResult& r = dc.last_result();
  const auto& verts = r.vertices;
  const auto pos = [&](int i, Vec2& out) {
    if (i < 0 || static_cast<std::size_t>(i) >= verts.size() || !is_finite(verts[static_cast<std::size_t>(i)].position)) return false;
    out = verts[static_cast<std::size_t>(i)].position;
    return true;
  };
  for (const auto& face : r.channel) {
    std::array<Vec2, 3> tri{};
    if (pos(face[0], tri[0]) && pos(face[1], tri[1]) && pos(face[2], tri[2])) f.channel.push_back(tri);
  }
  std::map<std::int64_t, Vec2> by_id;
  for (const ChannelVertex& v : verts) by_id.emplace(v.id.value, v.position);
  for (const GateCrossing& g : r.gates) {
    const auto a = by_id.find(g.a.value), b = by_id.find(g.b.value);
    if (a == by_id.end() || b == by_id.end()) continue;
    f.gates.push_back({a->second, b->second, g.eta_s, !g.checked || g.feasible.contains(g.eta_s)});
  }
  if (has_path(r.status))
    for (Vec2 p : r.path.points) f.path.push_back(p);
  // Edges of the triangulation between two pedestrians that are too narrow to pass now.
  std::vector<Vec2> points;
  std::vector<std::size_t> index;
  for (std::size_t i = 0; i < verts.size(); ++i)
    if (is_finite(verts[i].position)) {
      points.push_back(verts[i].position);
      index.push_back(i);
    }
  if (points.size() < 3) return;
  const Triangulation tri(points);
  std::set<std::pair<std::size_t, std::size_t>> edges;
  for (const Face& face : tri.faces())
    for (int k = 0; k < 3; ++k)
      edges.insert(std::minmax(index[static_cast<std::size_t>(face.v[static_cast<std::size_t>(k)])],
                               index[static_cast<std::size_t>(face.v[static_cast<std::size_t>((k + 1) % 3)])]));
  const double d = dc.config().d_thresh();
  for (const auto& [a, b] : edges) {
    if (verts[a].is_anchor || verts[b].is_anchor) continue;
    if (distance(verts[a].position, verts[b].position) < d) f.unsafe.emplace_back(verts[a].position, verts[b].position);
  }
}

}  // namespace

Episode record_episode(const sim::CrowdSource& crowd, planners::Planner& planner, const sim::TrialSpec& spec,
                       const sim::SimConfig& config) {
  Episode e;
  e.crowd = crowd.name();
  e.planner = std::string(planner.name());
  e.workspace = crowd.workspace();
  e.sim = config;
  e.result = sim::run_trial(crowd, planner, spec, config, [&](const sim::StepRecord& step) {
    EpisodeFrame f;
    f.time_s = step.time_s;
    f.robot = *step.robot;
    f.pedestrians.assign(step.pedestrians.begin(), step.pedestrians.end());
    std::set<std::int64_t> sensed;
    for (const Pedestrian& p : step.sensed) sensed.insert(p.id.value);
    for (const Pedestrian& p : f.pedestrians) f.sensed.push_back(sensed.contains(p.id.value));
    f.status = to_string(step.decision->status);
    f.ok = step.decision->ok();
    if (step.decision->status == planners::DecisionStatus::motion) f.motion = step.decision->path.points;
    if (const planners::DynamicChannelPlanner* dc = channel_planner(step.planner)) {
      record_channel(*dc, f);
    } else if (step.decision->kind == planners::Decision::Kind::path) {
      f.path = step.decision->path.points;
    }
    e.frames.push_back(std::move(f));
  });
  e.result.plan_times_us.clear();
  e.result.peds_per_cycle.clear();
  return e;
}

json episode_json(const Episode& e) {
  json frames = json::array();
  for (const EpisodeFrame& f : e.frames) {
    json peds = json::array();
    for (std::size_t i = 0; i < f.pedestrians.size(); ++i) {
      const Pedestrian& p = f.pedestrians[i];
      peds.push_back({p.id.value, r2(p.position.x), r2(p.position.y), r2(p.velocity.x), r2(p.velocity.y), f.sensed[i] ? 1 : 0});
    }
    json path = json::array();
    // At most ~80 points: the viewer needs the shape, not every 0.25 m sample.
    const std::size_t step = std::max<std::size_t>(1, f.path.size() / 80);
    for (std::size_t i = 0; i < f.path.size(); i += step) path.push_back({r2(f.path[i].x), r2(f.path[i].y)});
    if (!f.path.empty() && (f.path.size() - 1) % step != 0) path.push_back({r2(f.path.back().x), r2(f.path.back().y)});
    json motion = json::array();
    for (const Vec2& q : f.motion) motion.push_back({r2(q.x), r2(q.y)});
    json channel = json::array();
    for (const auto& t : f.channel) channel.push_back({r2(t[0].x), r2(t[0].y), r2(t[1].x), r2(t[1].y), r2(t[2].x), r2(t[2].y)});
    json gates = json::array();
    for (const EpisodeGate& g : f.gates) gates.push_back({r2(g.a.x), r2(g.a.y), r2(g.b.x), r2(g.b.y), r2(g.eta_s), g.feasible ? 1 : 0});
    json unsafe = json::array();
    for (const auto& [a, b] : f.unsafe) unsafe.push_back({r2(a.x), r2(a.y), r2(b.x), r2(b.y)});
    frames.push_back({{"t", r3(f.time_s)},
                      {"r", {r2(f.robot.position.x), r2(f.robot.position.y), r3(f.robot.heading_rad), r2(f.robot.speed_mps)}},
                      {"p", peds},
                      {"s", f.status},
                      {"ok", f.ok ? 1 : 0},
                      {"path", path},
                      {"m", motion},
                      {"ch", channel},
                      {"g", gates},
                      {"u", unsafe}});
  }
  const sim::TrialSpec& s = e.result.spec;
  return {{"crowd", e.crowd},
          {"planner", e.planner},
          {"trial", s.index},
          {"seed", s.seed},
          {"start_time_s", r3(s.start_time_s)},
          {"outcome", std::string(sim::to_string(e.result.outcome))},
          {"reason", e.result.reason},
          {"travel_time_s", r3(e.result.travel_time_s)},
          {"path_length_m", r2(e.result.path_length_m)},
          {"min_distance_m", r2(e.result.min_distance_m)},
          {"workspace", {r2(e.workspace.min.x), r2(e.workspace.min.y), r2(e.workspace.max.x), r2(e.workspace.max.y)}},
          {"start", {r2(s.start.x), r2(s.start.y)}},
          {"goal", {r2(s.goal.x), r2(s.goal.y)}},
          {"sensor_range_m", std::isfinite(e.sim.sensor_range_m) ? json(e.sim.sensor_range_m) : json(nullptr)},
          {"collision_distance_m", e.sim.collision_distance_m},
          {"dt_s", 1.0 / e.sim.control_hz},
          {"frames", frames}};
}

namespace {

// The page around the data; @TITLE@ and @DATA@ are replaced.
constexpr const char* kPage = R"HTML(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>dynchan episode: @TITLE@</title>
<style>
body { font-family: sans-serif; margin: 12px; color: #222; background: #f6f6f6; }
h1 { font-size: 17px; margin: 0 0 6px 0; }
#view { background: #fff; border: 1px solid #bbb; display: block; max-width: 100%; }
#controls { margin: 8px 0; display: flex; gap: 10px; align-items: center; max-width: 960px; }
#slider { flex: 1; }
#info, .legend { font-size: 13px; max-width: 960px; }
.legend span { margin-right: 14px; white-space: nowrap; }
.sw { display: inline-block; width: 14px; height: 4px; vertical-align: middle; margin-right: 4px; }
</style>
</head>
<body>
<h1 id="title"></h1>
<canvas id="view" width="960" height="640"></canvas>
<div id="controls">
  <button id="play" type="button">Play</button>
  <input id="slider" type="range" min="0" max="0" value="0" step="1" aria-label="time">
  <span id="clock"></span>
  <label>speed <select id="speed"><option>0.25</option><option>0.5</option><option selected>1</option><option>2</option><option>4</option></select></label>
</div>
<div id="info"></div>
<div class="legend">
  <span><span class="sw" style="background:#f2c500"></span>pedestrian (arrow: velocity over 1 s; grey: not sensed)</span>
  <span><span class="sw" style="background:#d62728"></span>robot and heading</span>
  <span><span class="sw" style="background:#9467bd"></span>trail</span>
  <span><span class="sw" style="background:#17becf"></span>planned path</span>
  <span><span class="sw" style="background:#e377c2"></span>the car's planned motion (dc's motion search, 4 s)</span>
  <span><span class="sw" style="background:#2ca02c;opacity:.5"></span>channel</span>
  <span><span class="sw" style="background:#1f77b4"></span>gate open at ETA</span>
  <span><span class="sw" style="background:#d62728"></span>gate closed / unsafe edge (dashed)</span>
</div>
<script type="application/json" id="episode-data">@DATA@</script>
<script>
(function () {
  'use strict';
  var errors = [];
  window.addEventListener('error', function (e) { errors.push(String(e.message)); });
  var consoleError = console.error;
  console.error = function () { errors.push(Array.prototype.join.call(arguments, ' ')); consoleError.apply(console, arguments); };

  var ep = JSON.parse(document.getElementById('episode-data').textContent);
  var canvas = document.getElementById('view');
  var ctx = canvas.getContext('2d');
  var slider = document.getElementById('slider');
  var playButton = document.getElementById('play');
  var clock = document.getElementById('clock');
  var info = document.getElementById('info');
  var speedSelect = document.getElementById('speed');
  var frames = ep.frames;
  document.getElementById('title').textContent = ep.crowd + ', trial ' + ep.trial + ', planner ' + ep.planner +
      ': ' + ep.outcome + ' after ' + ep.travel_time_s.toFixed(1) + ' s' + (ep.reason ? ' (' + ep.reason + ')' : '');
  slider.max = String(Math.max(0, frames.length - 1));

  // World (m, y up) to canvas (px, y down), fitting the workspace with a margin.
  var ws = ep.workspace, margin = 2.0;
  var x0 = Math.min(ws[0], ep.start[0], ep.goal[0]) - margin, x1 = Math.max(ws[2], ep.start[0], ep.goal[0]) + margin;
  var y0 = Math.min(ws[1], ep.start[1], ep.goal[1]) - margin, y1 = Math.max(ws[3], ep.start[1], ep.goal[1]) + margin;
  var scale = Math.min(canvas.width / (x1 - x0), canvas.height / (y1 - y0));
  var ox = (canvas.width - scale * (x1 - x0)) / 2, oy = (canvas.height - scale * (y1 - y0)) / 2;
  function X(x) { return ox + (x - x0) * scale; }
  function Y(y) { return canvas.height - oy - (y - y0) * scale; }

  function line(ax, ay, bx, by) { ctx.beginPath(); ctx.moveTo(X(ax), Y(ay)); ctx.lineTo(X(bx), Y(by)); ctx.stroke(); }
  function disc(x, y, r, fill, stroke) {
    ctx.beginPath(); ctx.arc(X(x), Y(y), Math.max(1, r * scale), 0, 2 * Math.PI);
    if (fill) { ctx.fillStyle = fill; ctx.fill(); }
    if (stroke) { ctx.strokeStyle = stroke; ctx.stroke(); }
  }
  function arrow(x, y, vx, vy) {
    var ex = x + vx, ey = y + vy, len = Math.hypot(vx, vy);
    if (len < 0.05) return;
    line(x, y, ex, ey);
    var a = Math.atan2(vy, vx), h = Math.min(0.3, 0.4 * len);
    line(ex, ey, ex - h * Math.cos(a - 0.45), ey - h * Math.sin(a - 0.45));
    line(ex, ey, ex - h * Math.cos(a + 0.45), ey - h * Math.sin(a + 0.45));
  }

  var current = 0;
  function draw(i) {
    current = Math.max(0, Math.min(frames.length - 1, i));
    ctx.setLineDash([]);
    ctx.fillStyle = '#ffffff';
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    ctx.strokeStyle = '#888'; ctx.lineWidth = 1;
    ctx.strokeRect(X(ws[0]), Y(ws[3]), (ws[2] - ws[0]) * scale, (ws[3] - ws[1]) * scale);
    // Start and goal.
    disc(ep.start[0], ep.start[1], 0.25, null, '#d62728');
    ctx.strokeStyle = '#2ca02c'; ctx.lineWidth = 3;
    line(ep.goal[0] - 0.4, ep.goal[1] - 0.4, ep.goal[0] + 0.4, ep.goal[1] + 0.4);
    line(ep.goal[0] - 0.4, ep.goal[1] + 0.4, ep.goal[0] + 0.4, ep.goal[1] - 0.4);
    if (frames.length === 0) return;
    var f = frames[current];
    // Channel faces.
    ctx.fillStyle = 'rgba(44,160,44,0.25)';
    f.ch.forEach(function (t) {
      ctx.beginPath(); ctx.moveTo(X(t[0]), Y(t[1])); ctx.lineTo(X(t[2]), Y(t[3])); ctx.lineTo(X(t[4]), Y(t[5])); ctx.closePath(); ctx.fill();
    });
    // Unsafe edges (too narrow now), dashed red.
    ctx.strokeStyle = '#d62728'; ctx.lineWidth = 1.5; ctx.setLineDash([6, 4]);
    f.u.forEach(function (e) { line(e[0], e[1], e[2], e[3]); });
    ctx.setLineDash([]);
    // Gates crossed: blue when open at the robot's ETA, red when not.
    ctx.lineWidth = 3;
    f.g.forEach(function (g) { ctx.strokeStyle = g[5] ? '#1f77b4' : '#d62728'; line(g[0], g[1], g[2], g[3]); });
    // Trail so far.
    ctx.strokeStyle = '#9467bd'; ctx.lineWidth = 2; ctx.beginPath();
    for (var k = 0; k <= current; ++k) {
      var r = frames[k].r;
      if (k === 0) ctx.moveTo(X(r[0]), Y(r[1])); else ctx.lineTo(X(r[0]), Y(r[1]));
    }
    ctx.stroke();
    // Planned path.
    if (f.path.length > 1) {
      ctx.strokeStyle = '#17becf'; ctx.lineWidth = 2.5; ctx.beginPath();
      f.path.forEach(function (p, j) { if (j === 0) ctx.moveTo(X(p[0]), Y(p[1])); else ctx.lineTo(X(p[0]), Y(p[1])); });
      ctx.stroke();
    }
    // The car's own planned motion (absent in episodes without it).
    var m = f.m || [];
    if (m.length > 1) {
      ctx.strokeStyle = '#e377c2'; ctx.lineWidth = 2.5; ctx.setLineDash([6, 4]); ctx.beginPath();
      m.forEach(function (p, j) { if (j === 0) ctx.moveTo(X(p[0]), Y(p[1])); else ctx.lineTo(X(p[0]), Y(p[1])); });
      ctx.stroke(); ctx.setLineDash([]);
    }
    // Pedestrians with velocity arrows; the collision distance as a faint ring.
    ctx.lineWidth = 1;
    f.p.forEach(function (p) {
      disc(p[1], p[2], ep.collision_distance_m, null, 'rgba(0,0,0,0.12)');
      disc(p[1], p[2], 0.3, p[5] ? '#f2c500' : '#c7c7c7', '#333');
      ctx.strokeStyle = '#000'; arrow(p[1], p[2], p[3], p[4]);
    });
    // Robot, heading and sensor range.
    var rb = f.r;
    if (ep.sensor_range_m !== null) { ctx.setLineDash([4, 4]); disc(rb[0], rb[1], ep.sensor_range_m, null, '#d62728'); ctx.setLineDash([]); }
    disc(rb[0], rb[1], 0.35, '#d62728', '#7f0000');
    ctx.strokeStyle = '#7f0000'; ctx.lineWidth = 2;
    line(rb[0], rb[1], rb[0] + 0.8 * Math.cos(rb[2]), rb[1] + 0.8 * Math.sin(rb[2]));
    clock.textContent = 't = ' + f.t.toFixed(1) + ' s';
    info.textContent = 'cycle ' + current + ' of ' + frames.length + ': planner ' + f.s + (f.ok ? '' : ' (no solution)') +
        ', speed ' + rb[3].toFixed(2) + ' m/s, ' + f.p.length + ' pedestrians present, ' + f.g.length + ' gates in the channel';
    if (String(current) !== slider.value) slider.value = String(current);
  }

  var playing = false, clockStart = 0, frameStart = 0;
  function tick(now) {
    if (!playing) return;
    var speed = parseFloat(speedSelect.value) || 1;
    var i = frameStart + Math.floor((now - clockStart) / 1000 * speed / ep.dt_s);
    if (i >= frames.length - 1) { draw(frames.length - 1); setPlaying(false); return; }
    if (i !== current) draw(i);
    window.requestAnimationFrame(tick);
  }
  function setPlaying(on) {
    playing = on;
    playButton.textContent = on ? 'Pause' : 'Play';
    if (on) {
      if (current >= frames.length - 1) draw(0);
      clockStart = performance.now(); frameStart = current;
      window.requestAnimationFrame(tick);
    }
  }
  playButton.addEventListener('click', function () { setPlaying(!playing); });
  slider.addEventListener('input', function () { draw(parseInt(slider.value, 10)); if (playing) { clockStart = performance.now(); frameStart = current; } });
  speedSelect.addEventListener('change', function () { clockStart = performance.now(); frameStart = current; });
  document.addEventListener('keydown', function (e) {
    if (e.key === ' ') { setPlaying(!playing); e.preventDefault(); }
    else if (e.key === 'ArrowRight') draw(current + 1);
    else if (e.key === 'ArrowLeft') draw(current - 1);
  });
  draw(0);

  // For headless tests: draw, move the slider, and report what changed.
  function signature() {
    var d = ctx.getImageData(0, 0, canvas.width, canvas.height).data, h = 2166136261, inked = 0;
    for (var k = 0; k < d.length; k += 4) {
      if (d[k] !== 255 || d[k + 1] !== 255 || d[k + 2] !== 255) ++inked;
      if ((k & 63) === 0) h = Math.imul(h ^ (d[k] + 3 * d[k + 1] + 7 * d[k + 2]), 16777619) >>> 0;
    }
    return { hash: h, inked: inked };
  }
  window.dynchanEpisode = { draw: draw, frames: frames.length, errors: errors, signature: signature };
  if (window.location.hash === '#selftest') {
    draw(0);
    var first = signature();
    slider.value = String(Math.floor(frames.length / 2));
    slider.dispatchEvent(new Event('input'));
    var moved = signature();
    var out = document.createElement('pre');
    out.id = 'selftest';
    out.textContent = JSON.stringify({ errors: errors, frames: frames.length, shown: current, pixels_first: first.inked,
                                       signature_first: first.hash, signature_moved: moved.hash, pixels_moved: moved.inked });
    document.body.appendChild(out);
  }
})();
</script>
</body>
</html>
)HTML";

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

void replace_once(std::string& s, const std::string& what, const std::string& with) {
  const auto at = s.find(what);
  if (at != std::string::npos) s.replace(at, what.size(), with);
}

}  // namespace

std::string episode_html(const Episode& e) {
  std::string data = episode_json(e).dump(-1, ' ', false, json::error_handler_t::replace);
  // Inside <script>, "</script" ends the element and "<!--" changes how the rest is parsed: every
  // '<' (which JSON has only inside strings) is written as the same string's escape "\u003c".
  std::string safe;
  safe.reserve(data.size());
  for (const char c : data) safe += c == '<' ? std::string("\\u003c") : std::string(1, c);
  data = std::move(safe);
  std::string page = kPage;
  replace_once(page, "@TITLE@", html_escape(e.crowd + " trial " + std::to_string(e.result.spec.index) + " (" + e.planner + ")"));
  replace_once(page, "@DATA@", data);
  return page;
}

}  // namespace dynchan::bench

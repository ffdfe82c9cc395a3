// SPDX-License-Identifier: MIT
#include "dynchan/bench/report.hpp"

#include "dynchan/bench/cell_files.hpp"
#include "dynchan/bench/experiments.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "dynchan/trials/oracle.hpp"

namespace dynchan::bench {

namespace {

using nlohmann::json;

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
std::string pct(double v) { return fmt("%.1f%%", 100.0 * v); }
std::string pm(double m, double s, const char* f = "%.2f") { return fmt(f, m) + " ± " + fmt(f, s); }

double num(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return std::numeric_limits<double>::quiet_NaN();
  return j[key].get<double>();
}

const json* find_cell(const json& agg, const std::string& group, const std::string& planner) {
  if (!agg.is_object() || !agg.contains("cells")) return nullptr;
  for (const json& c : agg["cells"])
    if (c.value("group", "") == group && c.value("planner", "") == planner) return &c;
  return nullptr;
}

// Groups and planners in the order of the experiment's config.
std::vector<std::string> config_list(const json& agg, const char* key) {
  std::vector<std::string> out;
  if (agg.is_object() && agg.contains("config") && agg["config"].contains(key))
    for (const json& v : agg["config"][key]) out.push_back(v.get<std::string>());
  return out;
}

Verdict tally(int held, int tested) {
  if (tested == 0) return Verdict::not_measured;
  if (held == tested) return Verdict::holds;
  return held > 0 ? Verdict::partly : Verdict::fails;
}

std::string join(const std::vector<std::string>& parts, const std::string& sep) {
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : sep) + p;
  return out;
}

// The oracle's planner name: the comparison's reference row.
const std::string kOracle(sim::kOracleName);

// One trial of a cell's CSV, as the join needs it.
struct TrialRow {
  int trial = 0;
  bool success = false;
  double travel_time_s = 0.0;
};

// The trials of a trial CSV: its columns trial, outcome and travel_time_s all come before the
// first column that may be quoted (reason), so each line is cut at commas up to them.
std::vector<TrialRow> read_trial_rows(const std::filesystem::path& path) {
  std::istringstream in(read_text(path));
  const auto fields = [](const std::string& line) {
    std::vector<std::string> out(1);
    for (char c : line) {
      if (c == '"') break;  // the quoted reason and whatever follows are not needed
      if (c == ',') {
        out.emplace_back();
      } else {
        out.back() += c;
      }
    }
    return out;
  };
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path.string() + ": empty, not a trial CSV");
  const std::vector<std::string> header = fields(line);
  const auto column = [&](const char* name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw std::runtime_error(path.string() + ": no column " + name + ", not a trial CSV");
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t trial = column("trial"), outcome = column("outcome"), travel = column("travel_time_s");
  std::vector<TrialRow> rows;
  for (int number = 2; std::getline(in, line); ++number) {
    const std::vector<std::string> f = fields(line);
    if (f.size() <= std::max({trial, outcome, travel})) {
      throw std::runtime_error(path.string() + ":" + std::to_string(number) + ": too few fields");
    }
    try {
      rows.push_back({std::stoi(f[trial]), f[outcome] == "success", std::stod(f[travel])});
    } catch (const std::logic_error&) {
      throw std::runtime_error(path.string() + ":" + std::to_string(number) + ": trial or travel_time_s is not a number");
    }
  }
  return rows;
}

}  // namespace

json oracle_joins(const json& comparison, const std::filesystem::path& out) {
  json joins = json::array();
  for (const std::string& d : config_list(comparison, "datasets")) {
    if (find_cell(comparison, d, kOracle) == nullptr) continue;
    const std::vector<TrialRow> oracle = read_trial_rows(out / Cell{"comparison", d, kOracle}.csv_path());
    for (const std::string& p : config_list(comparison, "planners")) {
      if (p == kOracle || find_cell(comparison, d, p) == nullptr) continue;
      const std::filesystem::path csv = out / Cell{"comparison", d, p}.csv_path();
      const std::vector<TrialRow> rows = read_trial_rows(csv);
      if (rows.size() != oracle.size()) {
        throw std::runtime_error(csv.string() + ": " + std::to_string(rows.size()) + " trials, the oracle's cell has " +
                                 std::to_string(oracle.size()));
      }
      int solved = 0, success = 0, both = 0, successes = 0;
      double travel = 0.0, oracle_travel = 0.0, ratio = 0.0;
      for (std::size_t i = 0; i < rows.size(); ++i) {
        if (rows[i].trial != oracle[i].trial) throw std::runtime_error(csv.string() + ": its trials are not the oracle's");
        successes += rows[i].success ? 1 : 0;
        if (!oracle[i].success) continue;
        ++solved;
        if (!rows[i].success) continue;
        ++success;
        ++both;
        travel += rows[i].travel_time_s;
        oracle_travel += oracle[i].travel_time_s;
        ratio += oracle[i].travel_time_s > 0.0 ? rows[i].travel_time_s / oracle[i].travel_time_s : 1.0;
      }
      const auto mean = [&](double sum) { return both > 0 ? json(sum / both) : json(nullptr); };
      joins.push_back({{"group", d},
                       {"planner", p},
                       {"trials", rows.size()},
                       {"successes", successes},
                       {"oracle_solved", solved},
                       {"success_on_solved", success},
                       {"both", both},
                       {"travel_time_mean_s", mean(travel)},
                       {"oracle_travel_time_mean_s", mean(oracle_travel)},
                       {"travel_time_ratio_mean", mean(ratio)}});
    }
  }
  return joins;
}

std::string to_string(Verdict v) {
  switch (v) {
    case Verdict::holds:
      return "holds";
    case Verdict::partly:
      return "partly";
    case Verdict::fails:
      return "does not hold";
    case Verdict::not_measured:
      return "not measured";
  }
  return "unknown";
}

namespace {

// Claim 1: highest success rate on all five sets.
Claim claim_highest_success(const json& comparison) {
  const std::vector<std::string> datasets = config_list(comparison, "datasets");
  const std::vector<std::string> planners = config_list(comparison, "planners");
  Claim c{"The Dynamic Channel planner has the highest success rate on all five data sets.", Verdict::not_measured, "", ""};
  int held = 0, tested = 0;
  std::vector<std::string> ev;
  for (const std::string& d : datasets) {
    const json* dc = find_cell(comparison, d, "dc");
    if (!dc) continue;
    double best = -1.0;
    std::string best_name;
    for (const std::string& p : planners) {
      if (p == "dc" || p == sim::kOracleName) continue;  // the oracle is the upper bound, not a rival
      if (const json* o = find_cell(comparison, d, p); o && num(*o, "success_rate") > best) {
        best = num(*o, "success_rate");
        best_name = p;
      }
    }
    if (best < 0.0) continue;
    ++tested;
    const double s = num(*dc, "success_rate");
    held += s >= best ? 1 : 0;
    ev.push_back(d + ": dc " + pct(s) + " vs " + best_name + " " + pct(best) + (s >= best ? "" : " (**lower**)"));
  }
  c.verdict = tally(held, tested);
  c.evidence = tested ? std::to_string(held) + " of " + std::to_string(tested) + " sets. " + join(ev, "; ") + "."
                      : "needs dc and another planner on the comparison sets.";
  return c;
}

// Claim 2: up to 6x GVO's success on the most crowded set.
Claim claim_six_times_gvo(const json& comparison) {
  const std::vector<std::string> datasets = config_list(comparison, "datasets");
  Claim c{"On the most crowded set the Dynamic Channel planner reaches up to 6x GVO's success rate.", Verdict::not_measured, "", ""};
  std::string crowded;
  double most = -1.0;
  for (const std::string& d : datasets)
    if (const json* dc = find_cell(comparison, d, "dc"); dc && num(*dc, "peds_per_frame_mean") > most) {
      most = num(*dc, "peds_per_frame_mean");
      crowded = d;
    }
  const json* dc = crowded.empty() ? nullptr : find_cell(comparison, crowded, "dc");
  const json* gvo = crowded.empty() ? nullptr : find_cell(comparison, crowded, "gvo");
  if (dc && gvo) {
    const double a = num(*dc, "success_rate"), b = num(*gvo, "success_rate");
    const double ratio = b > 0 ? a / b : (a > 0 ? std::numeric_limits<double>::infinity() : 1.0);
    c.verdict = ratio >= 6.0 ? Verdict::holds : (ratio > 1.0 ? Verdict::partly : Verdict::fails);
    c.evidence = "most crowded set (pedestrians per frame seen by dc): " + crowded + " (" + fmt("%.1f", most) + "); dc " + pct(a) +
                 ", gvo " + pct(b) + ": " + (std::isfinite(ratio) ? fmt("%.2f", ratio) + "x" : std::string("gvo never succeeded")) +
                 (ratio >= 6.0 ? "" : (ratio > 1.0 ? " (better, but not 6x)" : " (not better)")) + ".";
    if (ratio < 6.0) {
      // The factor compares two planners; the oracle says how much of the set can be solved at all.
      const json* oracle = find_cell(comparison, crowded, "oracle");
      c.why = "the factor compares dc with our gvo, which succeeds in " + pct(b) + " of " + crowded + "'s trials";
      if (oracle && num(*oracle, "success_rate") > 0) {
        c.why += "; the omniscient oracle solves " + pct(num(*oracle, "success_rate")) + " of them, so dc reaches " +
                 pct(a / num(*oracle, "success_rate")) + " of what can be solved there";
      }
      c.why += ".";
    }
  } else {
    c.evidence = "needs dc and gvo on the comparison sets.";
  }
  return c;
}

// dc against `rival` on every data set with both cells that `counts` accepts: where dc's `key` is
// below the rival's, and each set's numbers in words (`describe`).
struct SetTally {
  int held = 0, tested = 0;
  std::vector<std::string> evidence;
};

template <class Counts, class Describe>
SetTally dc_below(const json& comparison, const std::string& rival, const char* key, const Counts& counts,
                  const Describe& describe) {
  SetTally t;
  for (const std::string& d : config_list(comparison, "datasets")) {
    const json* dc = find_cell(comparison, d, "dc");
    const json* other = find_cell(comparison, d, rival);
    if (!dc || !other || !counts(*dc, *other)) continue;
    ++t.tested;
    const double a = num(*dc, key), b = num(*other, key);
    t.held += a < b ? 1 : 0;
    t.evidence.push_back(d + ": " + describe(a, b));
  }
  return t;
}

// Claim 3: travel time below wait-and-go.
Claim claim_faster_than_wait_and_go(const json& comparison) {
  Claim c{"The Dynamic Channel planner's travel time is below wait-and-go's.", Verdict::not_measured, "", ""};
  const SetTally t = dc_below(
      comparison, "wait-and-go", "travel_time_mean_s",
      [](const json& dc, const json& wg) { return !(num(dc, "success_rate") <= 0) && !(num(wg, "success_rate") <= 0); },
      [](double a, double b) { return fmt("%.1f", a) + " s vs " + fmt("%.1f", b) + " s" + (a < b ? "" : " (**not below**)"); });
  c.verdict = tally(t.held, t.tested);
  c.evidence = t.tested ? std::to_string(t.held) + " of " + std::to_string(t.tested) +
                              " sets (mean over each planner's successful trials). " + join(t.evidence, "; ") + "."
                        : "needs dc and wait-and-go with successful trials.";
  if (t.held < t.tested) {
    // Each mean is over the planner's own successes: dc's include trials wait-and-go does not survive.
    int slower = 0, more = 0;
    for (const std::string& d : config_list(comparison, "datasets")) {
      const json* dc = find_cell(comparison, d, "dc");
      const json* wg = find_cell(comparison, d, "wait-and-go");
      if (!dc || !wg || !(num(*dc, "travel_time_mean_s") >= num(*wg, "travel_time_mean_s"))) continue;
      ++slower;
      more += num(*dc, "success_rate") > num(*wg, "success_rate") ? 1 : 0;
    }
    c.why = "each mean is over the planner's own successes, and on " + std::to_string(more) + " of the " +
            std::to_string(slower) + " sets where dc is slower it succeeds in more trials than wait-and-go: the trials it "
            "survives by waiting for walkers to pass or evading them are long ones (the oracle table compares travel "
            "times over the trials both succeed in).";
  }
  return c;
}

// Claim 4: planning cheaper than GVO.
Claim claim_cheaper_than_gvo(const json& comparison, const json& scaling) {
  Claim c{"Planning is significantly cheaper than GVO's.", Verdict::not_measured, "", ""};
  const SetTally t = dc_below(
      comparison, "gvo", "plan_time_mean_us", [](const json&, const json&) { return true; },
      [](double a, double b) {
        return fmt("%.2f", a / 1000) + " vs " + fmt("%.2f", b / 1000) + " ms" + (a < b ? "" : " (**not cheaper**)");
      });
  const int held = t.held, tested = t.tested;
  const std::vector<std::string>& ev = t.evidence;
  int s_held = 0, s_tested = 0;
  if (scaling.is_object() && scaling.contains("config"))
    for (const json& n : scaling["config"]["sizes"]) {
      const std::string g = "n_" + std::to_string(n.get<int>());
      const json* dc = find_cell(scaling, g, "dc");
      const json* gvo = find_cell(scaling, g, "gvo");
      if (!dc || !gvo) continue;
      ++s_tested;
      s_held += num(*dc, "decide_time_mean_us") < num(*gvo, "decide_time_mean_us") ? 1 : 0;
    }
  c.verdict = tally(held + s_held, tested + s_tested);
  c.evidence = (tested ? "Real crowds, mean per frame: " + std::to_string(held) + " of " + std::to_string(tested) + " sets. " +
                             join(ev, "; ") + ". "
                       : std::string()) +
               (s_tested ? "Scaling: cheaper at " + std::to_string(s_held) + " of " + std::to_string(s_tested) + " crowd sizes." : "");
  if (tested + s_tested == 0) c.evidence = "needs dc and gvo.";
  if (s_held < s_tested) {
    c.why = "the scaling crowds stand the robot at rest in a dense random crowd, where dc's motion search often finds "
            "no conflict-free sequence and dc runs its evasion too (each call's `status` in the scaling cells' CSVs; "
            "docs/performance.md has what each costs); on the real crowds, where it drives, it is cheaper than gvo "
            "on " + std::to_string(held) + " of " + std::to_string(tested) + " sets.";
  } else if (held < tested) {
    c.why = "dc's cycle is the route, the motion search and, when no sequence is conflict-free, the evasion: "
            "docs/performance.md has what each costs.";
  }
  return c;
}

// dc's mean planning time over the real crowds' cycles with fewer than 30 pedestrians seen and
// with 50 or more, in words (empty when there are none).
std::string real_crowd_cycles(const json& comparison) {
  double under30_sum = 0, under30_n = 0, over50_sum = 0, over50_n = 0;
  if (comparison.is_object() && comparison.contains("cells"))
    for (const json& cell : comparison["cells"]) {
      if (cell.value("planner", "") != "dc" || !cell.contains("plan_time_by_peds")) continue;
      for (const json& b : cell["plan_time_by_peds"]) {
        const double k = b.value("cycles", 0.0);
        if (k <= 0) continue;
        const double mean = b.value("plan_time_mean_us", 0.0);
        if (b["peds_max"].is_number() && b["peds_max"].get<int>() < 30) {
          under30_sum += mean * k;
          under30_n += k;
        }
        if (b["peds_min"].get<int>() >= 50) {
          over50_sum += mean * k;
          over50_n += k;
        }
      }
    }
  std::string real;
  if (under30_n > 0) real += "real-crowd dc cycles with < 30 pedestrians: " + fmt("%.2f", under30_sum / under30_n / 1000) + " ms mean over " +
                             fmt("%.0f", under30_n) + " cycles";
  if (over50_n > 0) real += std::string(real.empty() ? "" : "; ") + "with >= 50: " + fmt("%.2f", over50_sum / over50_n / 1000) + " ms over " +
                            fmt("%.0f", over50_n) + " cycles";
  else if (under30_n > 0) real += "; no real-crowd cycle saw 50 or more pedestrians";
  return real;
}

// Claim 5: 50 Hz with over 50 pedestrians, 100 Hz under 30.
Claim claim_replanning_rate(const json& comparison, const json& scaling) {
  Claim c{"It replans at 50 Hz with over 50 pedestrians and at 100 Hz with fewer than 30.", Verdict::not_measured, "", ""};
  std::vector<std::string> ev;
  int held = 0, tested = 0;
  if (scaling.is_object() && scaling.contains("config"))
    for (const json& jn : scaling["config"]["sizes"]) {
      const int n = jn.get<int>();
      const json* dc = find_cell(scaling, "n_" + std::to_string(n), "dc");
      if (!dc) continue;
      const double ms = num(*dc, "decide_time_mean_us") / 1000.0;
      if (n < 30) {
        ++tested;
        held += ms <= 10.0 ? 1 : 0;
        ev.push_back(std::to_string(n) + " pedestrians: " + fmt("%.2f", ms) + " ms (" + fmt("%.0f", 1000 / ms) + " Hz, needs 100)");
      } else if (n > 50 && n <= 100) {
        ++tested;
        held += ms <= 20.0 ? 1 : 0;
        ev.push_back(std::to_string(n) + " pedestrians: " + fmt("%.2f", ms) + " ms (" + fmt("%.0f", 1000 / ms) + " Hz, needs 50)");
      }
    }
  const std::string real = real_crowd_cycles(comparison);
  c.verdict = tally(held, tested);
  c.evidence = (tested ? "Scaling (mean decide() time, random crowds of 0.2 /m²): " + join(ev, "; ") + ". " : std::string()) +
               (real.empty() ? "" : "Also " + real + ".");
  if (c.evidence.empty()) c.evidence = "needs the scaling experiment with dc.";
  return c;
}

}  // namespace

std::vector<Claim> evaluate_claims(const json& comparison, const json& scaling) {
  return {claim_highest_success(comparison), claim_six_times_gvo(comparison), claim_faster_than_wait_and_go(comparison),
          claim_cheaper_than_gvo(comparison, scaling), claim_replanning_rate(comparison, scaling)};
}

namespace {

const json& find_aggregate(const std::vector<json>& all, const std::string& name) {
  static const json null_json;
  for (const json& a : all)
    if (a.value("experiment", "") == name) return a;
  return null_json;
}

void figure(std::ostringstream& md, const ReportInput& in, const std::string& name, const std::string& caption) {
  if (std::find(in.figures.begin(), in.figures.end(), name) == in.figures.end()) {
    md << "*(Figure `" << name << "` not made: run `/usr/bin/python3 scripts/plot_results.py` with python3-matplotlib.)*\n\n";
    return;
  }
  const std::string base = in.figures_dir.empty() ? name : in.figures_dir + "/" + name;
  md << "![" << caption << "](" << base << ".png)\n\n*" << caption << "* ([SVG](" << base << ".svg))\n\n";
}

// The collision classes of trials/collision_class.hpp, in their order of precedence.
constexpr const char* kClassNames[] = {"start_blocked", "appeared", "early", "prediction", "avoidable"};

// "N (x%)" of the cell's trials; "–" when the cell predates the taxonomy.
std::string class_count(const json& cell, const char* name) {
  if (!cell.contains("collision_classes") || !cell["collision_classes"].is_object()) return "–";
  const json& classes = cell["collision_classes"];
  const int n = classes.contains(name) && classes[name].is_number_integer() ? classes[name].get<int>() : 0;
  const int trials = cell.value("trials", 0);
  return std::to_string(n) + (trials > 0 ? " (" + pct(static_cast<double>(n) / trials) + ")" : std::string());
}

// One row per group and planner: success over every trial and over those not start_blocked, then
// each outcome class (the collisions by class, then timeouts and errors) with its share of the trials.
void taxonomy_table(std::ostringstream& md, const json& agg, const std::vector<std::pair<std::string, std::string>>& groups,
                    const std::string& group_header) {
  md << "| " << group_header << " | planner | trials | success | success (not start_blocked) |";
  for (const char* name : kClassNames) md << " " << name << " |";
  md << " timeout | error |\n|---|---|---|---|---|";
  for (std::size_t i = 0; i < std::size(kClassNames) + 2; ++i) md << "---|";
  md << "\n";
  for (const auto& [group, label] : groups)
    for (const std::string& p : config_list(agg, "planners")) {
      const json* c = find_cell(agg, group, p);
      if (!c) continue;
      const double unblocked = num(*c, "success_rate_not_start_blocked");
      const int trials = c->value("trials", 0);
      md << "| " << label << " | " << p << " | " << trials << " | " << pct(num(*c, "success_rate")) << " | "
         << (std::isfinite(unblocked) ? pct(unblocked) : std::string("–")) << " |";
      for (const char* name : kClassNames) md << " " << class_count(*c, name) << " |";
      for (const char* rate : {"timeout_rate", "error_rate"}) {
        const double r = num(*c, rate);
        md << " " << (std::isfinite(r) ? std::to_string(static_cast<int>(std::lround(r * trials))) + " (" + pct(r) + ")" : "–")
           << " |";
      }
      md << "\n";
    }
  md << "\n";
}

// What the classes mean, once (the thresholds of trials/collision_class.hpp).
void taxonomy_legend(std::ostringstream& md) {
  md << "Each collision has one class, the first that matches: **start_blocked**, the colliding pedestrian within 1.5 m of the start "
        "at t = 0 and the hit within 2 s; **appeared**, the colliding pedestrian had been in the crowd for less than "
        "2 s; **early**, the hit within the first 2 s; **prediction**, the pedestrian's position at the hit is more "
        "than 1 m from the constant-velocity prediction made 2 s before; **avoidable**, everything else (seen for 2 s "
        "or more, moving close to linearly). The per-trial classes are the `collision_class` column of each cell's "
        "CSV (with `ped_seen_s`, `prediction_error_m`, `robot_speed_mps`, `ped_speed_mps`, `passive`); the "
        "definitions are in `include/dynchan/trials/collision_class.hpp`.\n\n";
}

// The observability group of a sensor range (null: unlimited), and its label.
std::string range_group(const json& range) {
  return range.is_null() ? "range_inf" : "range_" + fmt("%g", range.get<double>()) + "m";
}
std::string range_label(const json& range) { return range.is_null() ? std::string("unlimited") : fmt("%g m", range.get<double>()); }

// Each planner against the oracle: success over every trial and over those the oracle solves, and
// travel time against the oracle's over the trials both succeed in.
void oracle_table(std::ostringstream& md, const json& joins) {
  if (!joins.is_array() || joins.empty()) return;
  md << "### Against the omniscient oracle\n\n"
     << "The oracle (`--planner oracle`) knows every pedestrian's future and ignores the car's kinematics: an upper bound "
        "for any robot with the same speed limit, not a planner to beat. Per set and planner: success over every trial and "
        "over the trials the oracle solves, and over the trials both succeed in, the mean travel times and the mean of "
        "their ratio.\n\n";
  md << "| data set | planner | trials | oracle solves | success | success where the oracle succeeds | both succeed | "
        "travel time (s) | oracle's (s) | travel / oracle's |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const json& j : joins) {
    const int trials = j.value("trials", 0), solved = j.value("oracle_solved", 0), success = j.value("success_on_solved", 0);
    const auto share = [](int n, int of) { return of > 0 ? pct(static_cast<double>(n) / of) : std::string("–"); };
    const auto value = [&](const char* key, const char* f) {
      return j.contains(key) && j[key].is_number() ? fmt(f, j[key].get<double>()) : std::string("–");
    };
    md << "| " << j.value("group", "") << " | " << j.value("planner", "") << " | " << trials << " | " << solved << " ("
       << share(solved, trials) << ") | " << share(j.value("successes", 0), trials) << " | " << share(success, solved) << " | " << j.value("both", 0)
       << " | " << value("travel_time_mean_s", "%.1f") << " | " << value("oracle_travel_time_mean_s", "%.1f") << " | "
       << value("travel_time_ratio_mean", "%.2f") << " |\n";
  }
  md << "\n";
}

void missing_note(std::ostringstream& md, const json& agg) {
  if (agg.value("complete", true)) return;
  md << "**Incomplete:** " << agg["missing"].size() << " cell(s) missing: ";
  std::vector<std::string> ids;
  for (const json& m : agg["missing"]) {
    std::string id = "`";  // appended piecewise: GCC 12 warns (-Wrestrict, falsely) on "`" + s + "`"
    id += m.get<std::string>();
    id += '`';
    ids.push_back(id);
  }
  md << join(ids, ", ") << ".\n\n";
}

// How the numbers were made: the command and the provenance.
void provenance_section(std::ostringstream& md, const ReportInput& in) {
  md << "## How these numbers were made\n\n";
  const std::string command =
      in.manifest.is_object() ? in.manifest.value("command", std::string()) : std::string();
  md << "```sh\n" << (command.empty() ? std::string("dynchan bench paper") : command) << "\n```\n\n";
  json prov;
  for (const json& a : in.aggregates)
    if (a.contains("provenance")) prov = a["provenance"];
  if (prov.is_object()) {
    md << "| | |\n|---|---|\n";
    md << "| dynchan | " << prov.value("dynchan_version", "?") << " (git " << prov.value("git_commit", "?") << ") |\n";
    md << "| compiler | " << prov.value("compiler", "?") << " |\n";
    if (prov.contains("machine"))
      md << "| machine | " << prov["machine"].value("hostname", "?") << ", " << prov["machine"].value("hardware_threads", 0)
         << " hardware threads |\n";
    double wall = 0;
    for (const json& a : in.aggregates) wall += a.value("wall_time_s", 0.0);
    md << "| compute time | " << fmt("%.0f", wall) << " s (sum of the cells' wall times) |\n\n";
  }
}

// Section 1's table: every data set and planner.
void comparison_table(std::ostringstream& md, const json& comparison) {
  md << "| data set | planner | trials (of protocol) | success | collision | timeout | travel time (s) | planning (ms/frame) | "
        "pedestrians/frame | SPL | min distance (m) |\n";
  md << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const std::string& d : config_list(comparison, "datasets"))
    for (const std::string& p : config_list(comparison, "planners")) {
      const json* c = find_cell(comparison, d, p);
      if (!c) continue;
      md << "| " << d << " | " << p << " | " << c->value("trials", 0) << " (" << c->value("protocol_trials", 0) << ") | "
         << pct(num(*c, "success_rate")) << " | " << pct(num(*c, "collision_rate")) << " | " << pct(num(*c, "timeout_rate"))
         << " | " << pm(num(*c, "travel_time_mean_s"), num(*c, "travel_time_std_s"), "%.1f") << " | "
         << pm(num(*c, "plan_time_mean_us") / 1000, num(*c, "plan_time_std_us") / 1000, "%.3g") << " | "
         << pm(num(*c, "peds_per_frame_mean"), num(*c, "peds_per_frame_std"), "%.1f") << " | " << fmt("%.2f", num(*c, "spl_mean"))
         << " | " << fmt("%.2f", num(*c, "min_distance_mean_m")) << " |\n";
    }
  md << "\n";
}

// Section 1: the protocol, the table, the collision taxonomy, the oracle and the figures.
void comparison_section(std::ostringstream& md, const ReportInput& in, const json& comparison) {
  const json& cfg = comparison["config"];
  md << "## 1. Comparison on real crowds\n\n";
  md << "The paper's protocol (`sim::paper_schedule`): start times every " << fmt("%g", cfg.value("start_interval_s", 3.0))
     << " s on the cyclic timeline, four trials per start time (boundary midpoint to antipode), collision within "
     << fmt("%g", comparison["sim"].value("collision_distance_m", 1.0)) << " m, timeout after one cycle. ";
  const int stride = cfg.value("start_stride", 1);
  const int max_trials = cfg.value("max_trials", 0);
  if (stride > 1)
    md << "**Sub-sampled:** every " << stride << "th start time (one every " << fmt("%g", stride * cfg.value("start_interval_s", 3.0))
       << " s; trial indices and seeds as in the full protocol); `--trials paper` runs all. ";
  if (max_trials > 0) md << "At most " << max_trials << " trials per cell. ";
  const std::string prediction = comparison["sim"].value("prediction", std::string("cv"));
  md << "The planners are told the pedestrians' future by "
     << (prediction == "truth" ? "**the replay itself** (`--prediction truth`, for analysis only)"
                               : "constant-velocity prediction (`--prediction cv`, the paper's)")
     << ". ";
  md << "Travel time is over successful trials; planning time is per control cycle (10 Hz), over every cycle; pedestrians "
        "per frame are those given to the planner.\n\n";
  missing_note(md, comparison);
  comparison_table(md, comparison);
  figure(md, in, "comparison", "Success rate, travel time, planning time per frame and pedestrians per frame, per data set and planner (bars: mean, whiskers: one standard deviation, cut at zero).");
  md << "### Why trials fail\n\n";
  taxonomy_legend(md);
  std::vector<std::pair<std::string, std::string>> sets;
  for (const std::string& d : config_list(comparison, "datasets")) sets.emplace_back(d, d);
  taxonomy_table(md, comparison, sets, "data set");
  oracle_table(md, in.oracle);
  figure(md, in, "outcomes", "Every trial of each data set and planner by outcome: success, the collision classes in their order of precedence, timeout, error.");
}

// Section 2: success and planning against the sensor range (the taxonomy's legend unless section 1 gave it).
void observability_section(std::ostringstream& md, const ReportInput& in, const json& observability, bool legend_given) {
  const json& cfg = observability["config"];
  md << "## 2. Observability\n\n";
  md << "The synthetic crowd (30 m x 20 m, a pair of pedestrians every 5 s, goals and speeds re-drawn every 3 s), "
     << cfg.value("trials", 0) << " trials per sensor range, alternating the two diagonals, each trial in its own seeded crowd "
     << "(the same crowds for every range), " << fmt("%g", cfg.value("warmup_s", 30.0)) << " s warm-up, timeout after "
     << fmt("%g", cfg.value("time_limit_s", 120.0)) << " s.\n\n";
  missing_note(md, observability);
  md << "| sensor range | planner | trials | success | collision | timeout | travel time (s) | planning (ms/frame) | pedestrians seen/frame |\n";
  md << "|---|---|---|---|---|---|---|---|---|\n";
  for (const json& r : cfg["ranges_m"]) {
    const std::string g = range_group(r);
    for (const std::string& p : config_list(observability, "planners")) {
      const json* c = find_cell(observability, g, p);
      if (!c) continue;
      md << "| " << range_label(r) << " | " << p << " | "
         << c->value("trials", 0) << " | " << pct(num(*c, "success_rate")) << " | " << pct(num(*c, "collision_rate")) << " | "
         << pct(num(*c, "timeout_rate")) << " | " << pm(num(*c, "travel_time_mean_s"), num(*c, "travel_time_std_s"), "%.1f")
         << " | " << pm(num(*c, "plan_time_mean_us") / 1000, num(*c, "plan_time_std_us") / 1000, "%.3g") << " | "
         << pm(num(*c, "peds_per_frame_mean"), num(*c, "peds_per_frame_std"), "%.1f") << " |\n";
    }
  }
  md << "\n";
  if (legend_given) {
    md << "Outcome classes, as defined under *Why trials fail* in section 1:\n\n";
  } else {
    taxonomy_legend(md);
  }
  std::vector<std::pair<std::string, std::string>> ranges;
  for (const json& r : cfg["ranges_m"])
    ranges.emplace_back(range_group(r), range_label(r));
  taxonomy_table(md, observability, ranges, "sensor range");
  figure(md, in, "observability", "Success rate, travel time, planning time and pedestrians seen against the sensor range (unlimited drawn at the right).");
}

// Section 3: decide() time against crowd size, every planner.
void scaling_section(std::ostringstream& md, const ReportInput& in, const json& scaling) {
  const json& cfg = scaling["config"];
  md << "## 3. Scaling (beyond the paper)\n\n";
  md << "Planning time of one `decide()` call against crowd size: `dynchan::random_crowd` squares of "
     << fmt("%g", cfg.value("density_per_m2", 0.2)) << " pedestrians/m² (speeds 1.3 ± 0.3 m/s, random headings), the robot at rest "
     << "on the left edge, the goal on the right; " << cfg.value("scenes", 0) << " scenes per size, " << cfg.value("repeats", 0)
     << " timed calls per scene, one thread. Mean ms per call (rate in Hz):\n\n";
  missing_note(md, scaling);
  const std::vector<std::string> planners = config_list(scaling, "planners");
  md << "| pedestrians |";
  for (const std::string& p : planners) md << " " << p << " |";
  md << "\n|---|";
  for (std::size_t i = 0; i < planners.size(); ++i) md << "---|";
  md << "\n";
  for (const json& jn : cfg["sizes"]) {
    const std::string g = "n_" + std::to_string(jn.get<int>());
    md << "| " << jn.get<int>() << " |";
    for (const std::string& p : planners) {
      const json* c = find_cell(scaling, g, p);
      if (!c) {
        md << " – |";
        continue;
      }
      md << " " << fmt("%.3g", num(*c, "decide_time_mean_us") / 1000) << " (" << fmt("%.0f", num(*c, "rate_hz")) << " Hz) |";
    }
    md << "\n";
  }
  md << "\n";
  figure(md, in, "scaling", "Planning time per cycle against the number of pedestrians, every planner (log-log; mean, whiskers: one standard deviation upwards).");
}

// The paper's claims held against the measurements.
void claims_section(std::ostringstream& md, const json& comparison, const json& scaling) {
  md << "## The paper's claims against these measurements\n\n";
  md << "| claim | verdict | measured | why it does not hold |\n|---|---|---|---|\n";
  for (const Claim& c : evaluate_claims(comparison, scaling))
    md << "| " << c.claim << " | **" << to_string(c.verdict) << "** | " << c.evidence << " | " << c.why << " |\n";
  md << "\n";
  md << "Where a claim does not hold, that is what we measured with this implementation and these baselines (see "
        "`docs/design.md` for the choices the paper leaves open: our trial schedule gives other trial counts than the "
        "paper's, the baselines are our implementations, and planning times depend on the machine).\n\n";
}

}  // namespace

std::string report_markdown(const ReportInput& in) {
  std::ostringstream md;
  const json& comparison = find_aggregate(in.aggregates, "comparison");
  const json& observability = find_aggregate(in.aggregates, "observability");
  const json& scaling = find_aggregate(in.aggregates, "scaling");
  md << "# Results: the paper's experiments, reproduced\n\n"
     << "Generated by `dynchan bench` from the files it wrote (do not edit by hand). The numbers below are our\n"
     << "measurements; nothing was tuned to agree with the paper. The files are described under Files, at the end.\n\n";
  provenance_section(md, in);
  if (comparison.is_object()) comparison_section(md, in, comparison);
  if (observability.is_object()) observability_section(md, in, observability, comparison.is_object());
  if (scaling.is_object()) scaling_section(md, in, scaling);
  claims_section(md, comparison, scaling);
  md << "## Files\n\n"
     << "Under the output folder: `manifest.json` (configuration, command, every cell), per cell "
        "`<experiment>/<group>/<planner>.csv` (one row per trial, or per timed call for scaling) and `.json` (summary with "
        "`provenance`, `seed`, `params`, `cell_params`), and per experiment `<experiment>.json` (the aggregate these tables "
        "come from).\n";
  return md.str();
}

}  // namespace dynchan::bench

// SPDX-License-Identifier: MIT
// The speed planner's sweep: the reachable states of each step as bitsets (shifts, ORs and one AND
// with the free cells), the search for the first step no profile passes, and the choice of the
// final state by the objective (docs/design.md, "Speed planning").
#include "speed_plan_stages.hpp"

#include <bit>
#include <stdexcept>

#include "dynchan/tolerances.hpp"

namespace dynchan {

using namespace speed_plan_detail;

namespace {

/// out[a..b] = the bits of src shifted up by `shift`; src holds words [pa, pb], zero elsewhere.
void shift_up(const Word* src, int pa, int pb, int shift, Word* out, int a, int b) {
  const int q = shift / kWordBits, r = shift % kWordBits;
  const auto word = [&](int w) { return w >= pa && w <= pb ? src[w] : Word{0}; };
  for (int w = a; w <= b; ++w) {
    const Word hi = word(w - q);
    out[w] = r == 0 ? hi : (hi << r) | (word(w - q - 1) >> (kWordBits - r));
  }
}

}  // namespace

bool SpeedPlanner::Workspace::reachable(int k, int j, long n) const {
  if (n < j || n >= cells || (n - j) % 2 != 0 || !nonempty[slot(k, j)]) return false;
  const long m = (n - j) / 2;
  const auto [a, b] = step_words[k];
  return m / kWordBits >= a && m / kWordBits <= b && test_bit(bits(k, j), m);
}

long SpeedPlanner::Workspace::farthest(int k, int j) const {
  if (!nonempty[slot(k, j)]) return -1;
  const Word* row = bits(k, j);
  int w = step_words[k].second;
  while (row[w] == 0) --w;
  const long m = static_cast<long>(w) * kWordBits + (kWordBits - 1 - std::countl_zero(row[w]));
  return j + 2 * m;
}

int SpeedPlanner::Workspace::sweep(int first_checked) {
  // The steps before first_checked are the same in every sweep: those a previous sweep left are kept.
  const int from = std::min(unchecked_steps, first_checked - 1) + 1;
  std::fill(nonempty.begin() + static_cast<std::ptrdiff_t>(slot(from, 0)), nonempty.end(), 0);
  unchecked_steps = first_checked - 1;
  for (int k = from; k <= g.steps; ++k) {
    sweep_step(k, k >= first_checked);
    bool any = false;
    for (int j = 0; j <= g.top_level && !any; ++j) any = nonempty[slot(k, j)] != 0;
    if (!any) return k;
  }
  return 0;
}

// A profile at level j has covered n = j + 2 m cells, m the sum of the levels before (a step from
// level i to level j covers i + j cells). So the states of one level are indexed by m, half as
// many as the cells, and a step from level i shifts them by i whatever level it goes to: each
// level's states are shifted once, and the states at level j are the OR of the shifted states of
// levels j - up .. j + down, ANDed with the free cells of j's parity (shifted down by j / 2) when
// the step's conflicts are checked.
void SpeedPlanner::Workspace::sweep_step(int k, bool checked) {
  const int J = g.top_level;
  const std::size_t W = static_cast<std::size_t>(words);
  if (k == 1) {
    step_words[1] = {0, 0};
    for (int j = first_lo; j <= first_hi; ++j) {
      if (j > last_cell(j) || (checked && !cell_free(1, j))) continue;
      bits(1, j)[0] = 1;  // m = 0
      nonempty[slot(1, j)] = 1;
    }
    return;
  }
  // The words step k can occupy, from the cells it can reach.
  const int pa = step_words[k - 1].first, pb = step_words[k - 1].second;
  const int a = static_cast<int>(std::max(0L, (reach_lo[k] - J) / 2) / kWordBits);
  const int b = static_cast<int>(std::min(static_cast<long>(words) - 1, reach_hi[k] / 2 / kWordBits));
  step_words[k] = {a, b};
  for (int i = 0; i <= J; ++i) {
    if (nonempty[slot(k - 1, i)]) shift_up(bits(k - 1, i), pa, pb, i, shifted.data() + i * W, a, b);
  }
  const Word* free_even = checked ? free_cells(k, 0) : nullptr;
  const Word* free_odd = checked ? free_cells(k, 1) : nullptr;
  for (int j = 0; j <= J; ++j) {
    const long limit = last_cell(j);
    if (limit < j) continue;
    sources.clear();
    for (int i = std::max(0, j - g.up_levels); i <= std::min(J, j + g.down_levels); ++i) {
      if (nonempty[slot(k - 1, i)]) sources.push_back(shifted.data() + i * W);
    }
    if (sources.empty()) continue;
    // One pass: the OR of the sources, the free cells, and nothing beyond the last cell from which
    // the robot still stops before the end.
    const long m_limit = (limit - j) / 2;
    const long w_limit = m_limit / kWordBits;
    const Word last_mask =
        (m_limit % kWordBits == kWordBits - 1) ? ~Word{0} : (Word{2} << (m_limit % kWordBits)) - 1;
    const Word* mask = j % 2 == 0 ? free_even : free_odd;
    const int q = (j / 2) / kWordBits, r = (j / 2) % kWordBits;
    Word* dst = bits(k, j);
    Word seen = 0;
    // Up to four sources (the default limits have three or four) are ORed without a loop, the
    // missing ones read from a row of zeros.
    const bool four = sources.size() <= 4;
    while (four && sources.size() < 4) sources.push_back(zeros.data());
    for (int w = a; w <= b; ++w) {
      Word acc = 0;
      if (four) {
        acc = sources[0][w] | sources[1][w] | sources[2][w] | sources[3][w];
      } else {
        for (const Word* src : sources) acc |= src[w];
      }
      if (mask != nullptr) {
        const Word lo = w + q < words ? mask[w + q] : Word{0};
        const Word hi = w + q + 1 < words ? mask[w + q + 1] : Word{0};
        acc &= r == 0 ? lo : (lo >> r) | (hi << (kWordBits - r));
      }
      acc &= w < w_limit ? ~Word{0} : (w == w_limit ? last_mask : Word{0});
      dst[w] = acc;
      seen |= acc;
    }
    nonempty[slot(k, j)] = seen != 0;
  }
}

SpeedPlanner::Workspace::Outcome SpeedPlanner::Workspace::search() {
  const int K = g.steps;
  const std::size_t W = static_cast<std::size_t>(words);
  const std::size_t L = static_cast<std::size_t>(g.top_level) + 1;
  reach.resize((static_cast<std::size_t>(K) + 1) * L * W);
  shifted.resize(L * W);
  zeros.assign(W, 0);
  nonempty.assign((static_cast<std::size_t>(K) + 1) * L, 0);
  step_words.assign(static_cast<std::size_t>(K) + 1, {0, -1});
  free.resize((static_cast<std::size_t>(K) + 1) * 2 * W);
  free_steps = 0;
  unchecked_steps = 0;
  end_free.assign(static_cast<std::size_t>(K) + 1, {true, true});
  Outcome o;
  o.k_fail = sweep(1);
  if (conflict_now && o.k_fail > 0) {
    // Every profile conflicts at t = 0 (the robot is already within someone's clearance): the one
    // kept leaves the conflicts soonest, and is the best from there on. The first step from which a
    // profile can be conflict-free to the horizon: ignoring the conflicts of more steps never hurts,
    // so probe steps 2, 4, 8, 16, ... (a failing probe stops where it fails, and each reuses the
    // unchecked steps of the one before), then bisect.
    int failed = 1, found = 0, last = 1;
    for (int step = 1; found == 0 && failed < K; step *= 2) {
      last = std::min(K, failed + step);
      if (sweep(last) == 0) {
        found = last;
      } else {
        failed = last;
      }
    }
    while (found != 0 && found - failed > 1) {
      const int mid = failed + (found - failed) / 2;
      last = mid;
      if (sweep(mid) == 0) {
        found = mid;
      } else {
        failed = mid;
      }
    }
    // The profile is read from the sweep of the step found (or, when none is, of step 1).
    if (found == 0) {
      if (last != 1) o.k_fail = sweep(1);
    } else {
      o.first_checked = found;
      o.k_fail = last == found ? 0 : sweep(found);
    }
  }
  choose(o);
  return o;
}

void SpeedPlanner::Workspace::choose(Outcome& o) {
  const int K = g.steps, J = g.top_level;
  level.assign(static_cast<std::size_t>(K) + 1, 0);
  cell.assign(static_cast<std::size_t>(K) + 1, 0);
  if (o.k_fail > 0) {
    // No profile passes the checked steps conflict-free: the latest first conflict is at k_fail.
    // Keep the slowest, then farthest, state before it (and brake from there).
    o.status = SpeedPlanStatus::conflict;
    o.k_last = o.k_fail - 1;
    for (int j = 0; j <= J && o.k_last >= 1; ++j) {
      const long n = farthest(o.k_last, j);
      if (n >= 0) {
        level[o.k_last] = j;
        cell[o.k_last] = n;
        break;
      }
    }
    return;
  }
  // The earliest arrival: at rest in one of the two end cells (a profile at rest has covered an
  // even number of cells, so one of any two neighbours is reachable), and free there to the horizon.
  for (int e = 0; e < 2 && o.k_arrival != 0; ++e) {
    const long n = n_end - 1 + e;
    if (n < 0 || n >= cells || !reachable(K, 0, n)) continue;
    int wait_from = 1;
    for (int k = K; k >= o.first_checked; --k) {
      (void)free_cells(k, 0);
      if (!end_free[k][e]) {
        wait_from = k + 1;
        break;
      }
    }
    if (n == 0 && v0 == 0.0 && wait_from == 1) {
      o.k_arrival = 0;  // already at rest at the end
      cell[K] = 0;
      continue;
    }
    for (int k = wait_from; k <= K && (o.k_arrival < 0 || k < o.k_arrival); ++k) {
      if (reachable(k, 0, n)) {
        o.k_arrival = k;
        cell[K] = n;
        break;
      }
    }
  }
  if (o.k_arrival >= 0) {
    o.status = SpeedPlanStatus::reaches_end;
    o.k_last = std::max(o.k_arrival, 1);
    level[o.k_last] = 0;
    cell[o.k_last] = cell[K];
    return;
  }
  // The farthest state at the horizon, the slowest among equals.
  o.status = SpeedPlanStatus::clear_to_horizon;
  o.k_last = K;
  long best = -1;
  for (int j = 0; j <= J; ++j) {
    const long n = farthest(K, j);
    if (n > best) {
      best = n;
      level[K] = j;
      cell[K] = n;
    }
  }
}

}  // namespace dynchan

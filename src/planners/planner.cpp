// SPDX-License-Identifier: MIT
// The words of a planner's decision status.
#include "dynchan/planners/planner.hpp"

#include <array>
#include <string>
#include <string_view>

namespace dynchan::planners {
namespace {

struct StatusWord {
  DecisionStatus status;
  std::string_view word;
};

constexpr std::array<StatusWord, 14> kStatusWords{{
    {DecisionStatus::ok, "ok"},
    {DecisionStatus::stray_path, "stray_path"},
    {DecisionStatus::kept, "kept"},
    {DecisionStatus::motion, "motion"},
    {DecisionStatus::at_goal, "at_goal"},
    {DecisionStatus::go, "go"},
    {DecisionStatus::wait, "wait"},
    {DecisionStatus::no_path, "no_path"},
    {DecisionStatus::no_free_control, "no_free_control"},
    {DecisionStatus::infeasible, "infeasible"},
    {DecisionStatus::conflict, "conflict"},
    {DecisionStatus::evade_free, "evade_free"},
    {DecisionStatus::evade_best_effort, "evade_best_effort"},
    {DecisionStatus::no_solution, "no_solution"},
}};

}  // namespace

std::string_view to_string(DecisionStatus status) {
  for (const StatusWord& s : kStatusWords)
    if (s.status == status) return s.word;
  return "unknown";
}

std::optional<DecisionStatus> decision_status_from(std::string_view word) {
  for (const StatusWord& s : kStatusWords)
    if (s.word == word) return s.status;
  return std::nullopt;
}

std::string decision_status_words() {
  std::string out;
  for (const StatusWord& s : kStatusWords) out += (out.empty() ? "" : ", ") + std::string(s.word);
  return out;
}

}  // namespace dynchan::planners

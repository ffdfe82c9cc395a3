#!/usr/bin/env bash
# Instructions per ChannelPlanner::plan() call on the benchmark's crowds, per bare CGAL
# triangulation of the same pedestrians (bench_plan's floor), and per call of the project's
# triangulation layer on what plan() triangulates (the pedestrians and the workspace's corners),
# counted with callgrind (repeatable whatever else the machine is doing): for each size, the count
# for CALLS calls minus the count for none (start-up, crowd generation, the warm-up pass), divided by
# CALLS; then the ratios to the bare triangulation.
# Usage: scripts/count_plan_instructions.sh [SIZE...] [NAME=VALUE...]   (default sizes: 10 30 100 300 1000 3000;
# NAME=VALUE overrides a planner parameter for the plan() counts, e.g. channel_candidates=1)
set -euo pipefail
cd "$(dirname "$0")/.."
command -v valgrind >/dev/null || { echo "count_plan_instructions: valgrind is not installed" >&2; exit 1; }
cmake --preset release >/dev/null
cmake --build build -j"$(nproc)" --target plan_instructions >/dev/null
sizes=()
params=()
for a in "$@"; do
  case "$a" in
    *=*) params+=("$a") ;;
    *) sizes+=("$a") ;;
  esac
done
[ ${#sizes[@]} -gt 0 ] || sizes=(10 30 100 300 1000 3000)
count() {  # total instructions of one run: PEDESTRIANS CALLS [bare | triangulation | NAME=VALUE...]
  valgrind --tool=callgrind --callgrind-out-file=/dev/null build/bench/plan_instructions "$@" 2>&1 |
    awk '/refs:/ {gsub(",", "", $NF); print $NF}'
}
echo "| pedestrians | instructions per plan() | per bare triangulation | per dynchan triangulation, with anchors | plan / bare | triangulation / bare |"
echo "|---|---|---|---|---|---|"
for n in "${sizes[@]}"; do
  calls=$(( n < 100 ? 800 : (n < 1000 ? 160 : 32) ))
  plan=$(( ($(count "$n" "$calls" ${params[@]+"${params[@]}"}) - $(count "$n" 0 ${params[@]+"${params[@]}"})) / calls ))
  bare=$(( ($(count "$n" "$calls" bare) - $(count "$n" 0 bare)) / calls ))
  tri=$(( ($(count "$n" "$calls" triangulation) - $(count "$n" 0 triangulation)) / calls ))
  ratio() { awk -v p="$1" -v b="$bare" 'BEGIN { printf "%.2f", (b > 0 ? p / b : 0) }'; }
  echo "| $n | $plan | $bare | $tri | $(ratio "$plan") | $(ratio "$tri") |"
done

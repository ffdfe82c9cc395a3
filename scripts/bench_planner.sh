#!/usr/bin/env bash
# Benchmarks plan() against a bare CGAL Delaunay triangulation of the same points, side by side in one
# run, and prints the markdown table of docs/performance.md (medians of 5 repetitions, interleaved).
# Usage: scripts/bench_planner.sh [--realtime-malloc]
#   --realtime-malloc: run with glibc's heap trimming and mmap off (MALLOC_TRIM_THRESHOLD_=-1,
#   MALLOC_MMAP_MAX_=0), as real-time robot processes configure their allocator (mallopt).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release >/dev/null
cmake --build build -j"$(nproc)" --target bench_plan >/dev/null
out=$(mktemp)
if [ "${1:-}" = "--realtime-malloc" ]; then
  export MALLOC_TRIM_THRESHOLD_=-1 MALLOC_MMAP_MAX_=0
fi
# Random interleaving runs the repetitions of every benchmark in one shuffled order, so that the bare
# triangulation and plan() of a size are measured through the same spells of the machine's noise
# rather than minutes apart.
build/bench/bench_plan --benchmark_filter='BM_(BareTriangulation|Triangulation|Plan|PlanOneShot)/' \
  --benchmark_repetitions=5 --benchmark_report_aggregates_only=true --benchmark_min_time=0.3 \
  --benchmark_enable_random_interleaving=true --benchmark_format=json >"$out"
/usr/bin/python3 - "$out" <<'PY'
import json, sys
runs = [b for b in json.load(open(sys.argv[1]))["benchmarks"] if b.get("aggregate_name") == "median"]
by = {}
for b in runs:
    name, n = b["run_name"].split("/")
    by.setdefault(int(n), {})[name] = b
print("| pedestrians | bare triangulation (us) | dynchan triangulation, with anchors (us) | plan() (us) | "
      "triangulation / search / funnel (us) | A* expansions | plan / bare | one-shot plan() (us) | one-shot / bare |")
print("|---|---|---|---|---|---|---|---|---|")
for n in sorted(by):
    bare, tri, plan, once = (by[n][k] for k in ("BM_BareTriangulation", "BM_Triangulation", "BM_Plan", "BM_PlanOneShot"))
    print(f"| {n} | {bare['real_time']:.1f} | {tri['real_time']:.1f} | {plan['real_time']:.1f} | "
          f"{plan['tri_us']:.1f} / {plan['search_us']:.1f} / {plan['funnel_us']:.1f} | {plan['expansions']:.0f} | "
          f"{plan['real_time'] / bare['real_time']:.2f} | {once['real_time']:.1f} | "
          f"{once['real_time'] / bare['real_time']:.2f} |")
PY
rm -f "$out"

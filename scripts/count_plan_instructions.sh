#!/usr/bin/env bash
# Instructions per ChannelPlanner::plan() call on the benchmark's crowds, counted with callgrind
# (repeatable whatever else the machine is doing): for each size, the count for CALLS plans minus
# the count for none (start-up, crowd generation, one warm-up pass), divided by CALLS.
# Usage: scripts/count_plan_instructions.sh [SIZE...]   (default: 10 30 100 300 1000)
set -euo pipefail
cd "$(dirname "$0")/.."
command -v valgrind >/dev/null || { echo "count_plan_instructions: valgrind is not installed" >&2; exit 1; }
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target plan_instructions >/dev/null
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(10 30 100 300 1000)
count() {  # total instructions of one run
  valgrind --tool=callgrind --callgrind-out-file=/dev/null build/bench/plan_instructions "$1" "$2" 2>&1 |
    awk '/refs:/ {gsub(",", "", $NF); print $NF}'
}
echo "| pedestrians | instructions per plan() |"
echo "|---|---|"
for n in "${sizes[@]}"; do
  calls=$(( n < 100 ? 800 : (n < 1000 ? 160 : 32) ))
  with=$(count "$n" "$calls")
  without=$(count "$n" 0)
  echo "| $n | $(( (with - without) / calls )) |"
done

#!/usr/bin/env bash
# Which lines of dynchan's own sources the fuzz corpora execute: builds the corpus replays (the
# FuzzCorpus tests' executables, fuzz/replay_main.cpp) with gcc's --coverage in build-cov/, replays
# each target's checked-in corpus fuzz/corpus/<target>/ through them, and prints for every file
# under src/ that they ran the lines executed (gcov, all the targets' runs together). With --list,
# also every line never executed in the planner's layers (src/triangulation, gates, search, funnel,
# planner), as FILE:LINE: source. Reads what a long fuzzing run reached, next to the edge counts of
# scripts/fuzz_timeline.sh (docs/robustness.md).
# Usage: scripts/fuzz_line_coverage.sh [--list] [TARGET...]   (default: fuzz_plan_binary fuzz_scene_json)
set -euo pipefail
cd "$(dirname "$0")/.."
list=0
if [ "${1:-}" = "--list" ]; then
  list=1
  shift
fi
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_plan_binary fuzz_scene_json)
for t in "${targets[@]}"; do
  [ -d "fuzz/corpus/$t" ] || { echo "fuzz_line_coverage: no corpus fuzz/corpus/$t" >&2; exit 2; }
done
command -v gcov >/dev/null || { echo "fuzz_line_coverage: gcov is not installed (package gcc)" >&2; exit 1; }

# The coverage preset builds at -O1: lines stay where the source has them, and the replays do not take minutes.
cmake --preset coverage >/dev/null
cmake --build build-cov -j"$(nproc)" --target "${targets[@]/#/replay_}" >/dev/null
find build-cov -name '*.gcda' -delete  # counts from this run only
for t in "${targets[@]}"; do
  echo "fuzz_line_coverage: replaying fuzz/corpus/$t ($(find "fuzz/corpus/$t" -type f | wc -l) inputs)" >&2
  "build-cov/tests/replay_$t" "fuzz/corpus/$t" >/dev/null
done

# gcov on every object of a library under src/ that the replays ran; each source once.
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
root=$(pwd)
find "$root/build-cov" -path '*/CMakeFiles/dynchan_*.dir/src/*' -name '*.gcda' | sort >"$work/gcda"
[ -s "$work/gcda" ] || { echo "fuzz_line_coverage: the replays wrote no coverage data" >&2; exit 1; }
(cd "$work" && xargs -a "$work/gcda" gcov -p -r -s "$root" >/dev/null 2>&1) || true
compgen -G "$work/src#*.gcov" >/dev/null || { echo "fuzz_line_coverage: gcov wrote no report for src/" >&2; exit 1; }
echo "| file | lines executed | of |"
echo "|---|---|---|"
total=0
hit=0
unrun=()
for g in "$work"/src#*.gcov; do
  [ -e "$g" ] || continue
  file=$(basename "$g" .gcov | tr '#' '/')
  # gcov marks lines: '-' no code, '#####' or '=====' never executed, else a count.
  read -r n h < <(awk -F: '$1 !~ /-$/ { n++; if ($1 !~ /#####|=====/) h++ } END { print n + 0, h + 0 }' "$g")
  if [ "$h" -eq 0 ]; then  # linked in, never called by these targets
    unrun+=("$file")
    continue
  fi
  total=$((total + n))
  hit=$((hit + h))
  echo "| $file | $h ($(awk -v h="$h" -v n="$n" 'BEGIN { printf "%.1f", (n > 0 ? 100 * h / n : 0) }')%) | $n |"
done
echo "| all | $hit ($(awk -v h="$hit" -v n="$total" 'BEGIN { printf "%.1f", (n > 0 ? 100 * h / n : 0) }')%) | $total |"
[ ${#unrun[@]} -eq 0 ] || echo "(linked in but never run by ${targets[*]}: ${unrun[*]})"
if [ "$list" -eq 1 ]; then
  echo
  for g in "$work"/src#{triangulation,gates,search,funnel,planner}#*.gcov; do
    [ -e "$g" ] || continue
    file=$(basename "$g" .gcov | tr '#' '/')
    awk -F: -v f="$file" '$1 ~ /#####|=====/ { line = $2; gsub(/ /, "", line); text = $0; sub(/^[^:]*:[^:]*:/, "", text); print f ":" line ":" text }' "$g"
  done
fi

#!/usr/bin/env bash
# Reads the log of a libFuzzer run made with -print_pcs=1 and prints, for judging whether the run
# stopped finding new coverage: the run's length, every step of its edge coverage ("cov") with the
# input count at which it came, and the new edges that lie in dynchan's own code (src/, include/,
# fuzz/ of the tree the target was built from), each with the input count before it. The rest of
# the new edges are in library code (libstdc++, CGAL, nlohmann-json) reached with new sizes.
# Usage: scripts/fuzz_timeline.sh LOG [SOURCE-ROOT]   (SOURCE-ROOT: default this repository)
set -euo pipefail
[ $# -ge 1 ] && [ $# -le 2 ] || { echo "usage: scripts/fuzz_timeline.sh LOG [SOURCE-ROOT]" >&2; exit 2; }
log="$1"
[ -r "$log" ] || { echo "fuzz_timeline: cannot read '$log'" >&2; exit 2; }
root="${2:-$(cd "$(dirname "$0")/.." && pwd)}"
root=$(realpath -m -- "$root")  # the log names files by absolute path: so must the root
awk -v root="${root%/}/" '
  # Loading the corpus comes first and ends with INITED: what came after it is new in this run.
  /^#[0-9]+/ {
    runs = substr($1, 2)
    for (i = 1; i <= NF; i++) if ($i == "cov:") cov = $(i + 1)
    if ($2 == "INITED") { inited = 1; start = cov; start_runs = runs; last = cov }
    else if (inited && cov != last) { steps = steps sprintf("  at %d: %d\n", runs, cov); last = cov }
  }
  inited && /NEW_PC/ {
    where = $NF
    if (index(where, root) == 1) {
      where = substr(where, length(root) + 1)
      if (where ~ /^(src|include|fuzz)\//) own = own sprintf("  after %d: %s\n", runs, where)
    }
  }
  END {
    if (!inited) { print "fuzz_timeline: no INITED line: not a libFuzzer log, or it ended while loading" > "/dev/stderr"; exit 1 }
    printf "inputs run: %d (%d of them loading the corpus); cov %s after loading -> %s\n", runs, start_runs, start, last
    printf "coverage steps after loading:\n%s", steps == "" ? "  none\n" : steps
    printf "new edges in dynchan code:\n%s", own == "" ? "  none\n" : own
  }' "$log"

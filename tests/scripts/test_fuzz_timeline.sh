#!/usr/bin/env bash
# scripts/fuzz_timeline.sh on a small log written here: the steps after loading, the new edges in
# dynchan's code (not those in library code, not those found while loading), a relative root, and
# bad input.
set -euo pipefail
script="$1"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
root=/src/dynchan
cat >"$work/run.log" <<LOG
INFO: Seed: 1
	NEW_PC: 0x1 in dynchan::load() $root/src/io/scene_json.cpp:10:1
#2	INITED cov: 100 ft: 200 corp: 2/10b exec/s: 0 rss: 30Mb
#50	NEW    cov: 101 ft: 201 corp: 3/12b lim: 4 exec/s: 0 rss: 30Mb L: 2/4 MS: 1 ChangeBit-
	NEW_PC: 0x2 in std::sort() /usr/include/c++/12/bits/stl_algo.h:1:1
#70	NEW    cov: 101 ft: 205 corp: 4/14b lim: 4 exec/s: 0 rss: 30Mb L: 2/4 MS: 1 ChangeBit-
	NEW_PC: 0x3 in dynchan::funnel_path() $root/src/funnel/funnel.cpp:42:7
#90	NEW    cov: 103 ft: 206 corp: 5/16b lim: 4 exec/s: 0 rss: 30Mb L: 2/4 MS: 1 ChangeBit-
#1000	DONE   cov: 103 ft: 206 corp: 5/16b lim: 4 exec/s: 0 rss: 30Mb
LOG
out=$("$script" "$work/run.log" "$root")
expected="inputs run: 1000 (2 of them loading the corpus); cov 100 after loading -> 103
coverage steps after loading:
  at 50: 101
  at 90: 103
new edges in dynchan code:
  after 70: src/funnel/funnel.cpp:42:7"
if [ "$out" != "$expected" ]; then
  printf 'unexpected output:\n%s\nexpected:\n%s\n' "$out" "$expected" >&2
  exit 1
fi
# A relative root (here from /, and with a trailing slash) names the same tree.
relative=$(cd / && "$script" "$work/run.log" "${root#/}/")
if [ "$relative" != "$expected" ]; then
  printf 'unexpected output with a relative root:\n%s\n' "$relative" >&2
  exit 1
fi
for bad in "$work/missing.log" /dev/null; do
  if "$script" "$bad" "$root" >/dev/null 2>"$work/err"; then echo "accepted '$bad'" >&2; exit 1; fi
  [ "$(wc -l <"$work/err")" -eq 1 ] || { echo "not one line of error for '$bad':" >&2; cat "$work/err" >&2; exit 1; }
done
echo "fuzz_timeline: ok"

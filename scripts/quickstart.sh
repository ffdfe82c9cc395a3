#!/usr/bin/env bash
# Command 1 of the README: install what is missing, build, and run the main job on a built-in
# default (plan on the bundled example scene; print a summary; write the plan JSON to out/), then a
# short demonstration: 20 trials of the Dynamic Channel planner in the built-in synthetic crowd
# (seed 1, the default, not a chosen one), their success rate and collision classes, and the
# episode viewer (one self-contained HTML file) of the first.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake --preset release >/dev/null
cmake --build build -j"$(nproc)" --target dynchan
mkdir -p out
build/dynchan plan examples/crossing.json --summary -o out/plan.json
echo "quickstart: wrote out/plan.json"
build/dynchan sim --synthetic --planner dc --trials 20 --seed 1 --out out/demo_trials.csv --summary out/demo_summary.json
build/dynchan replay --synthetic --planner dc --seed 1 --trial 0 -o out/episode.html
first=$(sed -n 2p out/demo_trials.csv | cut -d, -f7)
echo "quickstart: 20 trials in out/demo_trials.csv, summary in out/demo_summary.json;" \
     "the first trial (outcome: ${first}) in the episode viewer: file://$(pwd)/out/episode.html"

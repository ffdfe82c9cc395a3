#!/usr/bin/env bash
# Command 1 of the README: install what is missing, build, and run the main job on a built-in
# default (plan on the bundled example scene; print a summary; write the plan JSON to out/), then a
# short demonstration: one episode of the Dynamic Channel planner in the built-in synthetic crowd,
# its summary, and the episode viewer (one self-contained HTML file).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake --preset release >/dev/null
cmake --build build -j"$(nproc)" --target dynchan
mkdir -p out
build/dynchan plan examples/crossing.json --summary -o out/plan.json
echo "quickstart: wrote out/plan.json"
build/dynchan sim --synthetic --planner dc --trials 1 --seed 1 --summary out/demo_summary.json
build/dynchan replay --synthetic --planner dc --seed 1 --trial 0 -o out/episode.html
echo "quickstart: episode summary in out/demo_summary.json; open the episode viewer: file://$(pwd)/out/episode.html"

#!/usr/bin/env bash
# Command 1 of the README: install what is missing, build, and run the main job on a built-in
# default (plan on the bundled example scene; print a summary; write the plan JSON to out/).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target dynchan
mkdir -p out
build/dynchan plan examples/crossing.json --summary -o out/plan.json
echo "quickstart: wrote out/plan.json"

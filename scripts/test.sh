#!/usr/bin/env bash
# Command 2 of the README: install what is missing, build everything, run every test.
# DYNCHAN_DATA points at the ETH/UCY datasets (default: ../shared/datasets beside the repository).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
export DYNCHAN_DATA="${DYNCHAN_DATA:-$(cd .. && pwd)/shared/datasets}"
cmake --preset release >/dev/null
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure --timeout 600 -j"$(nproc)"

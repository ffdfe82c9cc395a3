#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/), failing on
# the first report. Every test runs with its default count, except the hostile-crowd sweep, which
# runs fewer scenes here (HOSTILE_COUNT, default 500) to keep the run within about 15 minutes on two
# cores; no test is skipped.
# Usage: scripts/test-sanitized.sh   (DYNCHAN_TEST_COUNT, DYNCHAN_TEST_SEED and DYNCHAN_DATA are honoured)
set -euo pipefail
cd "$(dirname "$0")/.."
export DYNCHAN_DATA="${DYNCHAN_DATA:-$(cd .. && pwd)/shared/datasets}"
cmake --preset asan >/dev/null
cmake --build build-asan -j"$(nproc)"
export ASAN_OPTIONS="${ASAN_OPTIONS:-halt_on_error=1:abort_on_error=1:detect_leaks=1:detect_stack_use_after_return=1:strict_string_checks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:abort_on_error=1:print_stacktrace=1}"
ctest --test-dir build-asan --output-on-failure --timeout 900 -j"$(nproc)" -E 'HostileCrowds\.EveryGenerated'
DYNCHAN_TEST_COUNT="${HOSTILE_COUNT:-500}" \
  ctest --test-dir build-asan --output-on-failure --timeout 900 -R 'HostileCrowds\.EveryGenerated'


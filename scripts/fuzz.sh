#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (build-fuzz/, every library instrumented, ASan + UBSan)
# and runs each on its corpus for SECONDS (default 8: about a minute for the five targets with loading).
# New inputs go to build-fuzz/corpus/<target>/ (fuzz/corpus/ is the checked-in corpus and is
# only read); a crash, hang or failed check stops with the input saved as build-fuzz/artifacts/<target>-*.
# Usage: scripts/fuzz.sh [SECONDS-PER-TARGET] [TARGET...]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-8}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_scene_json fuzz_plan_binary fuzz_biwi fuzz_ucy fuzz_text_tracks)

if ! echo 'extern "C" int LLVMFuzzerTestOneInput(const char*, unsigned long) { return 0; }' |
     clang++ -x c++ -fsanitize=fuzzer,address -o /dev/null - 2>/dev/null; then
  echo "fuzz: clang++ -fsanitize=fuzzer,address does not work (install clang and libclang-rt-dev: scripts/setup.sh)" >&2
  exit 1
fi

cmake --preset fuzz >/dev/null
cmake --build build-fuzz -j"$(nproc)" --target "${targets[@]}"

export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
mkdir -p build-fuzz/artifacts
for t in "${targets[@]}"; do
  mkdir -p "build-fuzz/corpus/$t"
  echo "fuzz: $t for ${seconds}s"
  dict=()  # a target's dictionary of tokens, when it has one: fuzz/<name without fuzz_>.dict
  [ -f "fuzz/${t#fuzz_}.dict" ] && dict=(-dict="fuzz/${t#fuzz_}.dict")
  status=0
  "build-fuzz/fuzz/$t" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -max_len=8192 \
    -print_final_stats=1 -artifact_prefix="build-fuzz/artifacts/$t-" "${dict[@]}" \
    "build-fuzz/corpus/$t" "fuzz/corpus/$t" >"build-fuzz/$t.log" 2>&1 || status=$?
  grep -E '^#[0-9]+[[:space:]]+(INITED|DONE)|^stat::(number_of_executed_units|peak_rss)' "build-fuzz/$t.log" || true
  if [ "$status" -ne 0 ]; then
    tail -n 40 "build-fuzz/$t.log" >&2
    echo "fuzz: $t FAILED (exit $status; input saved under build-fuzz/artifacts/)" >&2
    exit 1
  fi
done
echo "fuzz: all ${#targets[@]} targets ran ${seconds}s each without a failure"

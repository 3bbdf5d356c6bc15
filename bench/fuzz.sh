#!/usr/bin/env bash
# Coverage-guided fuzzing of the parsers (tests/fuzz/), longer than the test command does:
#   bash bench/fuzz.sh [SECONDS_PER_TARGET=600] [TARGET...]
# Builds with clang, ASan, UBSan and libFuzzer into build-fuzz/ (SPEAKU2_FUZZ=ON), runs each
# target from its seed corpus tests/fuzz/corpus/NAME/ (new inputs go to build-fuzz/corpus/NAME/,
# the seeds stay as they are) and prints executions and coverage per target. Exits non-zero on
# the first crash, leak or sanitizer report; the input that caused it is in build-fuzz/.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-600}"
shift || true
targets=("$@")
[ "${#targets[@]}" -eq 0 ] && targets=(chart textgrid lexicon schema calibration glb wav manifest rules corrections script)
build="${SPEAKU2_FUZZ_BUILD_DIR:-$root/build-fuzz}"
cmake -S "$root" -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DSPEAKU2_FUZZ=ON -DSPEAKU2_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" -j2 --target $(printf 'fuzz_%s ' "${targets[@]}") >/dev/null
for t in "${targets[@]}"; do
  work="$build/corpus/$t"
  mkdir -p "$work"
  log="$build/fuzz_$t.log"
  (cd "$build" && ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions="$root/tests/fuzz/lsan.supp" UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    "./tests/fuzz/fuzz_$t" -max_total_time="$seconds" -rss_limit_mb=2048 -max_len=65536 \
    -print_final_stats=1 "$work" "$root/tests/fuzz/corpus/$t" >"$log" 2>&1) || {
    echo "fuzz_$t: FAILED (see $log)"; tail -40 "$log"; exit 1; }
  execs=$(grep -m1 'stat::number_of_executed_units' "$log" | awk '{print $2}' || true)
  cov=$(grep -E '^#[0-9]+.*DONE' "$log" | grep -o 'cov: [0-9]*' | tail -1 || true)
  ft=$(grep -E '^#[0-9]+.*DONE' "$log" | grep -o 'ft: [0-9]*' | tail -1 || true)
  echo "fuzz_$t: ${seconds} s, ${execs} executions, ${cov:-cov: ?} edges, ${ft:-ft: ?} features, no crash"
done

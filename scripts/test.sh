#!/usr/bin/env bash
# Sets up (if needed), builds and runs every test, in four stages, each timed:
#   1. the Release build (-Wall -Wextra) and all its suites (GUI tests under xvfb-run);
#   2. the core, face and motion suites under AddressSanitizer + UndefinedBehaviorSanitizer
#      (clang, build-asan/): the unit tests, not the slow and data ones (training runs take
#      about 170 s each under the sanitizers, and run the code the unit tests run);
#   3. the threaded tests (parallel_for, the batch editor, concurrent first renders) under
#      ThreadSanitizer (clang, build-tsan/);
#   4. every libFuzzer target for $EMOTUNE_FUZZ_SECONDS (default 60) seconds each
#      (scripts/fuzz.sh, on the build of stage 2).
# A stage fails when a test fails, when a sanitizer reports, and when it runs no test.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${EMOTUNE_BUILD_DIR:-$ROOT/build}"
JOBS="$(nproc)"
"$ROOT/scripts/setup-debian.sh"

export ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS="suppressions=$ROOT/tests/lsan.supp" UBSAN_OPTIONS=print_stacktrace=1 TSAN_OPTIONS="halt_on_error=1 suppressions=$ROOT/tests/tsan.supp"
stage_start=0
stage() {
  echo "== $1 ==" >&2
  stage_start=$SECONDS
}
stage_done() {
  echo "== $1: $((SECONDS - stage_start)) s ==" >&2
}

# ctest in folder $1 with the remaining arguments, under the command in WRAP (if any);
# fails unless at least one test ran (skipped tests do not count).
WRAP=()
run_ctest() {
  local dir="$1" log
  shift
  log="$(mktemp)"
  local status=0
  (cd "$dir" && "${WRAP[@]}" ctest --output-on-failure --no-tests=error -j"$JOBS" "$@") 2>&1 | tee "$log" \
    || status=$?
  local total skipped
  total="$(grep -oP 'tests failed out of \K[0-9]+' "$log" | tail -1 || true)"
  skipped="$(grep -c '(Skipped)' "$log" || true)"
  rm -f "$log"
  ((status == 0)) || return "$status"
  if ((${total:-0} - ${skipped:-0} <= 0)); then
    echo "test.sh: no test ran in $dir ($*)" >&2
    return 1
  fi
}

stage "Release build (-Wall -Wextra)"
"$ROOT/scripts/build.sh"
stage_done "Release build"

stage "Tests"
WRAP=(xvfb-run -a -s "-screen 0 1600x1000x24")
run_ctest "$BUILD"
WRAP=()
stage_done "Tests"

stage "core, face and motion suites under AddressSanitizer + UndefinedBehaviorSanitizer"
ASAN_DIR="$("$ROOT/scripts/sanitizer-build.sh" asan emotune_core_tests emotune_core_dlib_tests \
  emotune_face_edit_tests emotune_face_model_tests emotune_motion_tests fuzzers)"
run_ctest "$ASAN_DIR" -L '^unit$'
stage_done "ASan + UBSan"

stage "threaded tests under ThreadSanitizer"
TSAN_DIR="$("$ROOT/scripts/sanitizer-build.sh" tsan emotune_core_tests emotune_face_edit_tests)"
run_ctest "$TSAN_DIR" -R '^(Parallel|BatchEditor)\.|^ClosedLoop\.Concurrent'
stage_done "TSan"

stage "fuzzers, ${EMOTUNE_FUZZ_SECONDS:-60} s each"
"$ROOT/scripts/fuzz.sh" "${EMOTUNE_FUZZ_SECONDS:-60}"
stage_done "Fuzzers"

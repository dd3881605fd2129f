#!/usr/bin/env bash
# Sets up (if needed), builds, and runs every test: the full Release build's suites
# (GUI tests under xvfb-run), then emotune_core's suites again under AddressSanitizer
# and UndefinedBehaviorSanitizer.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${EMOTUNE_BUILD_DIR:-$ROOT/build}"
JOBS="$(nproc)"
"$ROOT/scripts/setup-debian.sh"

echo "== Release build (-Wall -Wextra) ==" >&2
"$ROOT/scripts/build.sh"
echo "== Tests ==" >&2
(cd "$BUILD" && xvfb-run -a -s "-screen 0 1600x1000x24" ctest --output-on-failure -j"$JOBS")

echo "== emotune_core under AddressSanitizer + UndefinedBehaviorSanitizer ==" >&2
SAN="$BUILD-sanitize"
cmake -S "$ROOT" -B "$SAN" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEMOTUNE_CORE_ONLY=ON \
  -DEMOTUNE_SANITIZE=ON -DEMOTUNE_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$SAN" -j"$JOBS"
(cd "$SAN" && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 ctest --output-on-failure -j"$JOBS")

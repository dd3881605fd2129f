#!/usr/bin/env bash
# Builds Emotune's libraries and the given targets with clang under sanitizers, without
# the command-line tool, the GUI and the benchmarks (no test needs them there):
#   asan: AddressSanitizer + UndefinedBehaviorSanitizer with the libFuzzer targets
#         (EMOTUNE_FUZZ) into build-asan/, one build for the sanitizer tests and the fuzzers;
#   tsan: ThreadSanitizer into build-tsan/.
# Usage: sanitizer-build.sh asan|tsan TARGET...   (the build folder follows
# $EMOTUNE_BUILD_DIR: <it>-asan, <it>-tsan). Prints the build folder on stdout.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${EMOTUNE_BUILD_DIR:-$ROOT/build}"
KIND="$1"
shift
case "$KIND" in
  asan) OPTIONS=(-DEMOTUNE_FUZZ=ON) ;;
  tsan) OPTIONS=(-DEMOTUNE_SANITIZE=thread) ;;
  *) echo "sanitizer-build.sh: asan or tsan, not '$KIND'" >&2; exit 2 ;;
esac
(($# > 0)) || { echo "sanitizer-build.sh: name the targets to build" >&2; exit 2; }
DIR="$BUILD-$KIND"
cmake -S "$ROOT" -B "$DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DEMOTUNE_BUILD_CLI=OFF -DEMOTUNE_BUILD_GUI=OFF -DEMOTUNE_BUILD_BENCHMARKS=OFF "${OPTIONS[@]}" >/dev/null
cmake --build "$DIR" -j"$(nproc)" --target "$@" >&2
echo "$DIR"

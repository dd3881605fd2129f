#!/usr/bin/env bash
# Builds the libFuzzer targets (if needed) and runs each for SECONDS seconds, one after the
# other, from seeds in tests/data (the motion files, the photos, the regression inputs in
# tests/data/fuzz/<target>/) and model files written by make_fuzz_seeds. Fails when any
# target crashes, trips a sanitizer, hangs (-timeout) or runs out of memory; the input
# that did it is kept in <build>-asan/fuzz/artifacts/. The corpora grow in
# <build>-asan/fuzz/corpus/<target>/ from one run to the next. Prints per target: runs,
# execs/s and libFuzzer's corpus at the end (inputs/size, seeds included).
#   bash scripts/fuzz.sh SECONDS [TARGET...]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SECONDS_EACH="${1:?usage: fuzz.sh SECONDS [TARGET...]}"
shift
TARGETS=("$@")
((${#TARGETS[@]} > 0)) || TARGETS=(fuzz_bvh fuzz_ptd fuzz_motion_model fuzz_face_model fuzz_photo)

DIR="$("$ROOT/scripts/sanitizer-build.sh" asan "${TARGETS[@]}" make_fuzz_seeds)"
WORK="$DIR/fuzz"
DATA="$ROOT/tests/data"
mkdir -p "$WORK/artifacts" "$WORK/seeds/face_model" "$WORK/seeds/motion_model"
"$DIR/tests/fuzz/make_fuzz_seeds" "$WORK/seeds/face_model" "$WORK/seeds/motion_model"

seeds() {  # the seed files and folders of target $1
  case "$1" in
    fuzz_bvh) ls "$DATA"/motion/*.bvh ;;
    fuzz_ptd) ls "$DATA"/motion/*.ptd ;;
    fuzz_motion_model) echo "$WORK/seeds/motion_model" ;;
    fuzz_face_model) echo "$WORK/seeds/face_model" ;;
    fuzz_photo) ls "$DATA"/face_edit/*.{jpg,png,tif,webp} "$DATA"/face/grey_face.jpg "$DATA"/face/no_face.png ;;
  esac
  [[ -d "$DATA/fuzz/$1" ]] && echo "$DATA/fuzz/$1"
  return 0
}

failed=()
printf '%-18s %10s %9s %14s\n' target runs execs/s corpus
for target in "${TARGETS[@]}"; do
  corpus="$WORK/corpus/$target"
  mkdir -p "$corpus"
  log="$WORK/$target.log"
  # The seeds are copied into one folder: libFuzzer reads folders, and writes to the first only.
  seed_dir="$WORK/seeds/$target-all"
  rm -rf "$seed_dir" && mkdir -p "$seed_dir"
  while read -r s; do
    if [[ -d "$s" ]]; then cp -f "$s"/* "$seed_dir"/ 2>/dev/null || true; else cp -f "$s" "$seed_dir"/; fi
  done < <(seeds "$target")
  status=0
  "$DIR/tests/fuzz/$target" -max_total_time="$SECONDS_EACH" -timeout=25 -rss_limit_mb=2560 \
    -print_final_stats=1 -artifact_prefix="$WORK/artifacts/$target-" "$corpus" "$seed_dir" >"$log" 2>&1 || status=$?
  runs="$(grep -oP 'stat::number_of_executed_units:\s*\K[0-9]+' "$log" || echo 0)"
  speed="$(grep -oP 'stat::average_exec_per_sec:\s*\K[0-9]+' "$log" || echo 0)"
  kept="$(grep -oP 'corp: \K[0-9]+/[0-9]+[bKM]b' "$log" | tail -1 || true)"
  printf '%-18s %10s %9s %14s\n' "$target" "$runs" "$speed" "${kept:-?}"
  if ((status != 0)) || ((runs == 0)); then
    failed+=("$target")
    echo "== $target failed (exit $status, $runs runs); the end of $log:" >&2
    tail -40 "$log" >&2
  fi
done
if ((${#failed[@]} > 0)); then
  echo "fuzz.sh: failed: ${failed[*]} (inputs in $WORK/artifacts/)" >&2
  exit 1
fi

#!/usr/bin/env bash
# Whole-process start-up of emotune and emotune-studio, side by side with ImageMagick's
# `convert` decoding and re-encoding the same photo: the median wall time of N runs of
# each command (default 7), in milliseconds, as a Markdown table for docs/BENCHMARKS.md.
#
#   tests/bench/startup.sh [BUILD_DIR] [PHOTO]
#
# BUILD_DIR defaults to build/; PHOTO to a 250 x 250 LFW JPEG (../shared/data beside the
# checkout, else the fixture in tests/data). The landmark model cache lives in a fresh
# temporary $XDG_CACHE_HOME: "cold" runs start without it (the model is read from dlib's
# file and the cache written), "warm" runs reuse it. Studio runs under xvfb-run when no
# display is set; its row is the time from launch until the sample photo is shown ready to
# edit (--exit-when-ready: the process then quits), and the time Studio itself reports
# since main() (the last run's).
set -euo pipefail
# One X server for every run (xvfb-run's own start-up is not Studio's).
if [[ -z "${DISPLAY:-}" && -z "${EMOTUNE_STARTUP_XVFB:-}" ]] && command -v xvfb-run >/dev/null; then
  EMOTUNE_STARTUP_XVFB=1 exec xvfb-run -a -s "-screen 0 1600x1000x24" bash "$0" "$@"
fi
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD="$(cd "${1:-$ROOT/build}" && pwd)"
PHOTO="${2:-}"
RUNS="${EMOTUNE_STARTUP_RUNS:-7}"
if [[ -z "$PHOTO" ]]; then
  PHOTO="$ROOT/../shared/data/lfw/images/Aaron_Eckhart/Aaron_Eckhart_0001.jpg"
  [[ -f "$PHOTO" ]] || PHOTO="$ROOT/tests/data/face/lfw/images/Pete_Sampras/Pete_Sampras_0005.jpg"
fi
EMOTUNE="$BUILD/cli/emotune"
STUDIO="$BUILD/gui/emotune-studio"
command -v convert >/dev/null || { echo "startup.sh: needs ImageMagick's convert (apt-get install imagemagick)" >&2; exit 2; }
[[ -x "$EMOTUNE" ]] || { echo "startup.sh: $EMOTUNE not built" >&2; exit 2; }

TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
export XDG_CACHE_HOME="$TMP/cache"

# median_ms PREPARE COMMAND...: "WALL CPU", the medians over RUNS runs of COMMAND of its wall
# time and of its CPU time (user + system, all threads), in ms; PREPARE (a shell command, or
# "") runs before each run, outside the timing. On a busy machine the CPU time is the
# steadier of the two.
median_ms() {
  local prepare="$1"; shift
  : >"$TMP/times.txt"
  for _ in $(seq "$RUNS"); do
    [[ -n "$prepare" ]] && eval "$prepare"
    /usr/bin/time -f "%e %U %S" -o "$TMP/time.txt" "$@" >"$TMP/out.txt" 2>&1 ||
      { echo "startup.sh: failed: $* ($(tail -c 300 "$TMP/out.txt"))" >&2; exit 1; }
    tail -1 "$TMP/time.txt" >>"$TMP/times.txt"
  done
  local mid=$(( (RUNS + 1) / 2 ))
  echo "$(awk '{ print $1 * 1000 }' "$TMP/times.txt" | sort -n | sed -n "${mid}p")" \
       "$(awk '{ print ($2 + $3) * 1000 }' "$TMP/times.txt" | sort -n | sed -n "${mid}p")"
}

row() {  # name, "WALL CPU", goal factor on the wall time (or "-")
  local wall=${2% *} cpu=${2#* } ratio goal="$3"
  ratio=$(awk -v a="$wall" -v b="${CONVERT% *}" 'BEGIN { printf "%.1f", a / b }')
  [[ "$goal" != "-" ]] && goal="<= ${goal}x: $(awk -v r="$ratio" -v g="$3" 'BEGIN { print (r <= g) ? "met" : "not met" }')"
  printf '| %s | %s | %s | %sx | %s |\n' "$1" "$wall" "$cpu" "$ratio" "$goal"
}

# Warm the page cache for every file the commands read, so all rows compare warm reads.
"$EMOTUNE" --version >/dev/null
convert "$PHOTO" "$TMP/convert.jpg"

CONVERT=$(median_ms "" convert "$PHOTO" "$TMP/convert.jpg")
VERSION=$(median_ms "" "$EMOTUNE" --version)
EDIT_COLD=$(median_ms "rm -rf '$XDG_CACHE_HOME'" "$EMOTUNE" edit "$PHOTO" -o "$TMP/edit.jpg" --overwrite)
EDIT_WARM=$(median_ms "" "$EMOTUNE" edit "$PHOTO" -o "$TMP/edit.jpg" --overwrite)
# No cache can be written there: the models are read from dlib's files on every run.
NO_CACHE=(env XDG_CACHE_HOME=/dev/null/no-cache)
EDIT_NONE=$(median_ms "" "${NO_CACHE[@]}" "$EMOTUNE" edit "$PHOTO" -o "$TMP/edit.jpg" --overwrite)
SYNTH=$(median_ms "" "$EMOTUNE" synth --action walk --emotion happiness --strength 0.7 -o "$TMP/walk.bvh" --overwrite)

STUDIO_WALL="" STUDIO_SELF=""
if [[ -x "$STUDIO" ]]; then
  studio=("$STUDIO" --exit-when-ready)
  export QT_QPA_PLATFORM="${QT_QPA_PLATFORM:-xcb}"
  "${studio[@]}" >/dev/null 2>&1 || true  # settles the cache and the fonts
  STUDIO_WALL=$(median_ms "" "${studio[@]}")
  STUDIO_SELF=$(grep -o 'ready after [0-9.]* ms' "$TMP/out.txt" | grep -o '[0-9.]*' | head -1)
  STUDIO_NONE=$(median_ms "" "${NO_CACHE[@]}" "${studio[@]}")
  STUDIO_NONE_SELF=$(grep -o 'ready after [0-9.]* ms' "$TMP/out.txt" | grep -o '[0-9.]*' | head -1)
fi

echo "Photo: $(basename "$PHOTO") ($(identify -format '%wx%h' "$PHOTO")); median of $RUNS runs; $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
echo
echo "| command | wall ms | CPU ms | wall vs convert | goal |"
echo "| --- | ---: | ---: | ---: | --- |"
row "convert PHOTO out.jpg" "$CONVERT" -
row "emotune --version" "$VERSION" 1.5
row "emotune edit PHOTO (cold cache)" "$EDIT_COLD" -
row "emotune edit PHOTO (warm cache)" "$EDIT_WARM" 6
row "emotune edit PHOTO (no cache writable)" "$EDIT_NONE" -
row "emotune synth (one motion)" "$SYNTH" 3
studio_row() {  # name, "WALL CPU", ms after main
  local wall=${2% *}
  printf '| %s (%s ms after main) | %s | %s | %sx | <= 1000 ms: %s |\n' "$1" "${3:-?}" "$wall" "${2#* }" \
    "$(awk -v a="$wall" -v b="${CONVERT% *}" 'BEGIN { printf "%.1f", a / b }')" \
    "$(awk -v a="$wall" 'BEGIN { print (a <= 1000) ? "met" : "not met" }')"
}
if [[ -n "$STUDIO_WALL" ]]; then
  studio_row "emotune-studio, sample photo ready to edit (warm cache)" "$STUDIO_WALL" "$STUDIO_SELF"
  studio_row "emotune-studio, sample photo ready to edit (no cache writable)" "$STUDIO_NONE" "$STUDIO_NONE_SELF"
fi

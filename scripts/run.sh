#!/usr/bin/env bash
# Sets up (if needed), builds, and runs the main job on the bundled defaults:
# Emotune Studio with the sample photo when a display is available, otherwise the CLI
# edit of the sample photo (one step happier) into out/astronaut_happier.png.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${EMOTUNE_BUILD_DIR:-$ROOT/build}"
"$ROOT/scripts/setup-debian.sh"
"$ROOT/scripts/build.sh"
SAMPLE="$ROOT/resources/samples/astronaut.png"
if [[ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" && -x "$BUILD/gui/emotune-studio" ]]; then
  exec "$BUILD/gui/emotune-studio" "$SAMPLE"
fi
mkdir -p "$ROOT/out"
exec "$BUILD/cli/emotune" edit "$SAMPLE" -o "$ROOT/out/astronaut_happier.png" --happiness 1 --overwrite --json

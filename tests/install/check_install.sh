#!/usr/bin/env bash
# Installs the build in $1 into a fresh prefix, then checks the installed layout as a user
# and another project meet it: the installed programs find the installed models with no
# variable set and from another working directory, nothing installed names the source
# tree, and a CMake project outside the tree builds against find_package(Emotune) and runs.
#   check_install.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
BUILD="$(cd "$1" && pwd)"
SOURCE="$(cd "$2" && pwd)"
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
unset EMOTUNE_RESOURCES EMOTUNE_FACE_MODEL EMOTUNE_MOTION_MODELS
PREFIX="$WORK/prefix"
cmake --install "$BUILD" --prefix "$PREFIX" >/dev/null

fail() { echo "check_install: $*" >&2; exit 1; }
for f in bin/emotune share/emotune/face/happiness.yml share/emotune/motion/energy_walk.yml \
         share/emotune/samples/astronaut.png include/emotune/core/resources.h \
         lib/cmake/Emotune/EmotuneConfig.cmake lib/libemotune_face.a; do
  [[ -e "$PREFIX/$f" ]] || fail "not installed: $f"
done

# Nothing installed may point back into the source tree.
for f in "$PREFIX"/lib/*.a "$PREFIX"/bin/*; do
  if grep -q -a -F "$SOURCE/" "$f"; then fail "$f holds the source tree's path $SOURCE"; fi
done

cd "$WORK"
list="$("$PREFIX/bin/emotune" synth --list --json)" || fail "installed emotune synth --list failed"
grep -q "$PREFIX/share/emotune/motion/energy_walk.yml" <<<"$list" \
  || fail "installed emotune did not use the installed motion models: $list"
"$PREFIX/bin/emotune" synth --action walk --emotion energy --strength 0.5 -o "$WORK/walk.bvh" >/dev/null \
  || fail "installed emotune synth failed"
[[ -s "$WORK/walk.bvh" ]] || fail "installed emotune synth wrote nothing"

cmake -S "$SOURCE/tests/install/consumer" -B "$WORK/consumer" -DCMAKE_PREFIX_PATH="$PREFIX" \
  -DCMAKE_BUILD_TYPE=Release >/dev/null || fail "find_package(Emotune) failed"
cmake --build "$WORK/consumer" -j2 >/dev/null || fail "the consumer project did not build"
EMOTUNE_RESOURCES="$PREFIX/share/emotune" "$WORK/consumer/consumer" || fail "the consumer program failed"
echo "check_install: installed layout, programs and find_package(Emotune) all work"

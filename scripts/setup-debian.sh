#!/usr/bin/env bash
# Installs the Debian 12 packages Emotune needs to build, test and run, when missing.
# Needs root or sudo only if something is missing.
set -euo pipefail

PACKAGES=(
  cmake g++ make pkg-config
  libeigen3-dev libopencv-dev libopencv-contrib-dev
  libdlib-dev libdlib-data libblas-dev liblapack-dev
  libcli11-dev nlohmann-json3-dev libexiv2-dev zlib1g-dev
  libjpeg62-turbo-dev libpng-dev libtiff-dev libwebp-dev
  qt6-base-dev libqt6opengl6-dev libgl-dev libglu1-mesa-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  clang libclang-rt-14-dev libfuzzer-14-dev
  xvfb xauth imagemagick
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  exit 0
fi

echo "emotune setup: installing ${missing[*]}" >&2
SUDO=""
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "emotune setup: need root or sudo to install ${missing[*]}" >&2; exit 1; }
  SUDO="sudo"
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"

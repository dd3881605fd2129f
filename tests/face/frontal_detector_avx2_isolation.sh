#!/usr/bin/env bash
# Checks the AVX2 build of dlib's frontal detector (face/src/frontal_detector_avx2.cpp):
# it must have AVX2 code, and only in functions named after it (emotune_dlib_avx2,
# emotune::avx2). AVX code in any other function, one the portable files also define
# (a standard-library template, say), could be the copy the linker keeps for them, and
# would crash CPUs without AVX. Arguments: the object files of emotune_face (separate
# or ;-separated).
set -euo pipefail
object=""
for arg in "$@"; do
  IFS=';' read -ra objects <<<"$arg"  # CMake passes its object list as one ;-separated argument
  for o in "${objects[@]}"; do
    case "$o" in *frontal_detector_avx2.cpp.o) object="$o" ;; esac
  done
done
if [ -z "$object" ]; then
  echo "frontal_detector_avx2.cpp.o is not among the objects given" >&2
  exit 1
fi
# VEX-encoded (AVX) instructions are the mnemonics that start with v.
vex_functions=$(objdump -d --no-show-raw-insn -C "$object" |
  awk '/^[0-9a-f]+ <.*>:$/ { name = $0 } /^ *[0-9a-f]+:\tv[a-z0-9]+/ { print name }' | sort -u)
if ! grep -q 'emotune_dlib_avx2' <<<"$vex_functions"; then
  echo "no AVX code in $object: the AVX2 build is not one" >&2
  exit 1
fi
leaks=$(grep -v -e 'emotune_dlib_avx2' -e 'emotune::avx2::' <<<"$vex_functions" || true)
if [ -n "$leaks" ]; then
  echo "AVX code in functions shared with the portable build:" >&2
  echo "$leaks" >&2
  exit 1
fi
echo "AVX2 code in $(wc -l <<<"$vex_functions") functions, all of the AVX2 build"

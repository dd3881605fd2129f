# Sanitizer builds (scripts/test.sh) and the libFuzzer targets (tests/fuzz, scripts/fuzz.sh).
#
# EMOTUNE_SANITIZE: every target compiled and linked with "address,undefined" (any
# undefined behaviour aborts) or "thread"; empty (or OFF) for none.
# EMOTUNE_FUZZ: also builds tests/fuzz (clang only). It implies address,undefined and adds
# libFuzzer's coverage instrumentation (fuzzer-no-link) to every target, so one build both
# fuzzes and runs the test suites under the sanitizers.
set(EMOTUNE_SANITIZE "" CACHE STRING "Sanitizers for every target: empty, address,undefined or thread")
set_property(CACHE EMOTUNE_SANITIZE PROPERTY STRINGS "" "address,undefined" "thread")
option(EMOTUNE_FUZZ "Build the libFuzzer targets in tests/fuzz (clang; implies EMOTUNE_SANITIZE=address,undefined)" OFF)

if(EMOTUNE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "EMOTUNE_FUZZ needs clang (Debian packages clang, libclang-rt-14-dev, libfuzzer-14-dev): "
                        "configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(NOT EMOTUNE_SANITIZE)
    set(EMOTUNE_SANITIZE "address,undefined")
  elseif(NOT EMOTUNE_SANITIZE STREQUAL "address,undefined")
    message(FATAL_ERROR "EMOTUNE_FUZZ builds with address,undefined, not '${EMOTUNE_SANITIZE}'")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

if(EMOTUNE_SANITIZE STREQUAL "address,undefined")
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
elseif(EMOTUNE_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(EMOTUNE_SANITIZE)  # empty or OFF: none
  message(FATAL_ERROR "EMOTUNE_SANITIZE must be empty, address,undefined or thread, not '${EMOTUNE_SANITIZE}'")
endif()

# libFuzzer targets (EMOTUNE_FUZZ, clang): each feeds its input bytes to one reader and
# fails only on a crash, a sanitizer report, a hang or an exception the reader does not
# document. scripts/fuzz.sh builds and runs them all (seeds: tests/data and make_fuzz_seeds).
add_custom_target(fuzzers)

function(emotune_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE EMOTUNE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  emotune_target_warnings(${name})
  add_dependencies(fuzzers ${name})
endfunction()

emotune_add_fuzzer(fuzz_bvh LIBS emotune_motion)
emotune_add_fuzzer(fuzz_ptd LIBS emotune_motion)
emotune_add_fuzzer(fuzz_motion_model LIBS emotune_motion)
emotune_add_fuzzer(fuzz_face_model LIBS emotune_face)
emotune_add_fuzzer(fuzz_photo LIBS emotune_face)

# Writes small valid face and motion model files (the model fuzzers' seeds) into a folder.
add_executable(make_fuzz_seeds make_fuzz_seeds.cpp)
target_link_libraries(make_fuzz_seeds PRIVATE emotune_face emotune_motion)
target_include_directories(make_fuzz_seeds PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests/motion)
target_compile_definitions(make_fuzz_seeds PRIVATE EMOTUNE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
emotune_target_warnings(make_fuzz_seeds)
add_dependencies(fuzzers make_fuzz_seeds)

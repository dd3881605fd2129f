# Google Benchmark programs. Figures go into docs/BENCHMARKS.md with the exact command.
function(emotune_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE
    EMOTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    EMOTUNE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
  emotune_target_warnings(${name})
endfunction()

emotune_add_benchmark(bench_core SOURCES bench_core.cpp LIBS emotune_core)
emotune_add_benchmark(bench_face_edit SOURCES bench_face_edit.cpp LIBS emotune_face)
emotune_add_benchmark(bench_motion SOURCES bench_motion.cpp LIBS emotune_motion)
emotune_add_benchmark(bench_face_model SOURCES bench_face_model.cpp LIBS emotune_face)

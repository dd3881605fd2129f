include(GoogleTest)

# emotune_add_test(NAME SOURCES... LIBS... [LOCK resource]): one GoogleTest program, each
# TEST a ctest test labelled with its suite's folder (core, face, motion, cli: ctest -L).
# LOCK: tests of programs naming the same resource never run at once (ctest -j), e.g. the
# default LFW landmark cache, which the first of them builds (~2 min).
function(emotune_add_test name)
  cmake_parse_arguments(ARG "" "LOCK" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    EMOTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    EMOTUNE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    EMOTUNE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  emotune_target_warnings(${name})
  set(lock)
  if(ARG_LOCK)
    set(lock RESOURCE_LOCK ${ARG_LOCK})
  endif()
  get_filename_component(suite ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 LABELS ${suite} ${lock})
endfunction()

add_subdirectory(core)
add_subdirectory(face)
add_subdirectory(motion)
if(EMOTUNE_BUILD_CLI)
  add_subdirectory(cli)
endif()
if(EMOTUNE_BUILD_GUI)
  add_subdirectory(gui)
endif()
if(EMOTUNE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(EMOTUNE_FUZZ)
  add_subdirectory(fuzz)
endif()

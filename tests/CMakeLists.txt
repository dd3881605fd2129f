include(GoogleTest)

# emotune_add_test(NAME SOURCES... LIBS...): one GoogleTest program, each TEST a ctest test.
function(emotune_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    EMOTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    EMOTUNE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    EMOTUNE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  emotune_target_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endfunction()

add_subdirectory(core)
if(NOT EMOTUNE_CORE_ONLY)
  add_subdirectory(face)
  add_subdirectory(motion)
  add_subdirectory(cli)
  if(EMOTUNE_BUILD_GUI)
    add_subdirectory(gui)
  endif()
endif()
if(EMOTUNE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

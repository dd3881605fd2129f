include(GoogleTest)

# ctest labels (README "Tests"): every test has exactly one of
#   unit  needs nothing beyond the checkout and the Debian packages; the whole set runs
#         in well under a minute (ctest -L unit)
#   data  needs the full data sets (../shared/data or $EMOTUNE_DATA); says SKIPPED without
#   slow  needs no data but takes more than a few seconds (training, whole-model sweeps)
#   gui   Studio's QTest programs (tests/gui), run under xvfb-run
# A GoogleTest test is `data` when its name matches EMOTUNE_DATA_TESTS and `slow` when it
# matches EMOTUNE_SLOW_TESTS (gtest filter patterns, ':'-separated). New tests that need
# ../shared go in a suite named *FullData.
set(EMOTUNE_DATA_TESTS "*FullData*:LfwSample.*:LfwGoals.*:EvalEditCommand.EditsMove*")
string(JOIN ":" EMOTUNE_SLOW_TESTS
  "MotionModel.SynthesisFollowsTheTempo*" "MotionModel.SavesLoadsAndRefusesBrokenFiles"
  "MotionModel.TrainsOrderedStrengthsAndSynthesizes" "MotionModel.RegisteredKeyframesTrainSaveAndLoad"
  "MotionModel.PerActionZScore*" "MotionModel.ParsesFromMemory*" "MotionEvaluation.ProtocolsRunOnSyntheticTakes"
  "CliMotion.EvalMotionReportsEveryFigure" "CliMotion.TrainListSynthesizeAndStats"
  "EditCommand.RefusesBadInputsAndOutputsNamingTheFile" "EditCommand.BatchReportsEveryFileAndRerunsSkip"
  "FlowWarp.VeryLargePhotosChangeOnlyTheFace")

# emotune_add_test(NAME SOURCES... LIBS... [LOCK resource]): one GoogleTest program, each
# TEST a ctest test labelled as above. LOCK: tests of programs naming the same resource
# never run at once (ctest -j), e.g. the default LFW landmark cache, which the first of
# them builds (~2 min).
function(emotune_add_test name)
  cmake_parse_arguments(ARG "" "LOCK" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests ${CMAKE_CURRENT_SOURCE_DIR})
  # emotune_core: test_support.h finds shipped files with the product's lookup.
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} emotune_core GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    EMOTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    EMOTUNE_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    EMOTUNE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  emotune_target_warnings(${name})
  set(lock)
  if(ARG_LOCK)
    set(lock RESOURCE_LOCK ${ARG_LOCK})
  endif()
  set(not_unit "${EMOTUNE_DATA_TESTS}")
  if(EMOTUNE_SLOW_TESTS)
    string(APPEND not_unit ":${EMOTUNE_SLOW_TESTS}")
  endif()
  gtest_discover_tests(${name} TEST_FILTER "*-${not_unit}" DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 900 LABELS unit ${lock})
  gtest_discover_tests(${name} TEST_FILTER "${EMOTUNE_DATA_TESTS}" DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 900 LABELS data ${lock})
  if(EMOTUNE_SLOW_TESTS)
    gtest_discover_tests(${name} TEST_FILTER "${EMOTUNE_SLOW_TESTS}-${EMOTUNE_DATA_TESTS}" DISCOVERY_TIMEOUT 60
      PROPERTIES TIMEOUT 900 LABELS slow ${lock})
  endif()
endfunction()

add_subdirectory(core)
add_subdirectory(face)
add_subdirectory(motion)
if(EMOTUNE_BUILD_CLI)
  add_subdirectory(cli)
  # `cmake --install` and find_package(Emotune) from another project (about 10 s).
  add_test(NAME Install.ProgramsAndFindPackageWork
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(Install.ProgramsAndFindPackageWork PROPERTIES LABELS unit TIMEOUT 600)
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

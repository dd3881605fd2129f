cmake_minimum_required(VERSION 3.22)
project(Emotune VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(EMOTUNE_BUILD_CLI "Build the emotune command-line tool" ON)
option(EMOTUNE_BUILD_GUI "Build emotune-studio (Qt6)" ON)
option(EMOTUNE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(EMOTUNE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)

# Compiled-in paths (__FILE__ in OpenCV's assertion messages, debug info) name files relative
# to the tree, so nothing built or installed carries the path of the machine it was built on.
# The build directory's own map comes last: GCC and clang try the last one given first.
add_compile_options("-ffile-prefix-map=${PROJECT_SOURCE_DIR}/="
                    "-ffile-prefix-map=${PROJECT_BINARY_DIR}/=")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(EmotuneSanitizers)
include(EmotuneDependencies)
include(EmotuneWarnings)

# The build tree is laid out like an installed prefix for what Emotune ships:
# <build>/share/emotune is the source tree's resources/, so programs run from the build tree
# find it as installed ones find <prefix>/share/emotune (emotune/core/resources.h).
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/resources ${CMAKE_BINARY_DIR}/share/emotune SYMBOLIC)

enable_testing()
add_subdirectory(core)
add_subdirectory(face)
add_subdirectory(motion)
include(EmotuneInstall)
if(EMOTUNE_BUILD_CLI)
  add_subdirectory(cli)
endif()
if(EMOTUNE_BUILD_GUI)
  add_subdirectory(gui)
endif()
if(EMOTUNE_BUILD_TESTS)
  add_subdirectory(tests)
endif()

# Every dependency comes from a Debian 12 package; a missing one stops the configure
# step with the package to install. Nothing is downloaded at build time.
macro(emotune_require found_var what package)
  if(NOT ${found_var})
    message(FATAL_ERROR "Emotune needs ${what}: install the Debian package '${package}' "
                        "(apt-get install ${package}), or run scripts/setup-debian.sh")
  endif()
endmacro()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 NO_MODULE QUIET)
emotune_require(Eigen3_FOUND "Eigen 3" libeigen3-dev)

find_package(OpenCV 4 QUIET COMPONENTS core)
emotune_require(OpenCV_FOUND "OpenCV 4 (core)" libopencv-dev)

find_package(OpenCV 4 QUIET COMPONENTS core imgproc objdetect ximgproc shape)
emotune_require(OpenCV_FOUND "OpenCV 4 with the contrib modules ximgproc and shape" "libopencv-dev libopencv-contrib-dev")

find_package(ZLIB QUIET)
emotune_require(ZLIB_FOUND "zlib" zlib1g-dev)

find_package(dlib QUIET)
emotune_require(dlib_FOUND "dlib 19" libdlib-dev)

find_package(nlohmann_json 3 QUIET)
emotune_require(nlohmann_json_FOUND "nlohmann-json" nlohmann-json3-dev)

find_package(CLI11 QUIET)
emotune_require(CLI11_FOUND "CLI11" libcli11-dev)

find_package(PkgConfig QUIET)
emotune_require(PkgConfig_FOUND "pkg-config" pkg-config)
pkg_check_modules(EXIV2 QUIET IMPORTED_TARGET exiv2)
emotune_require(EXIV2_FOUND "exiv2" libexiv2-dev)

# The photo codecs (face/src/*_codec.cpp).
pkg_check_modules(LIBJPEG QUIET IMPORTED_TARGET libjpeg)
emotune_require(LIBJPEG_FOUND "libjpeg-turbo" libjpeg62-turbo-dev)
pkg_check_modules(LIBPNG QUIET IMPORTED_TARGET libpng)
emotune_require(LIBPNG_FOUND "libpng" libpng-dev)
pkg_check_modules(LIBTIFF QUIET IMPORTED_TARGET libtiff-4>=4.5)
emotune_require(LIBTIFF_FOUND "libtiff 4.5" libtiff-dev)
pkg_check_modules(LIBWEBP QUIET IMPORTED_TARGET libwebp)
emotune_require(LIBWEBP_FOUND "libwebp" libwebp-dev)

if(EMOTUNE_BUILD_GUI)
  find_package(Qt6 6.2 QUIET COMPONENTS Widgets OpenGLWidgets Concurrent Test)
  emotune_require(Qt6_FOUND "Qt 6 Widgets, OpenGLWidgets and Test" "qt6-base-dev libqt6opengl6-dev libgl-dev")
endif()

if(EMOTUNE_BUILD_TESTS)
  find_package(GTest QUIET)
  emotune_require(GTest_FOUND "GoogleTest" "libgtest-dev libgmock-dev")
endif()
if(EMOTUNE_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  emotune_require(benchmark_FOUND "Google Benchmark" libbenchmark-dev)
endif()

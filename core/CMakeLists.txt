add_library(emotune_core
  src/pairs.cpp
  src/rank_svm.cpp
  src/pca.cpp
  src/strength_regressor.cpp
  src/metrics.cpp
  src/model_io.cpp
  src/model_text_check.cpp
  src/parallel.cpp
  src/errors.cpp
  src/safe_file.cpp
  src/resources.cpp
  src/process_memory.cpp
)
target_include_directories(emotune_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(emotune_core PUBLIC Eigen3::Eigen opencv_core Threads::Threads)
emotune_target_warnings(emotune_core)

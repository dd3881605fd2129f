# emotune_face: landmarks, face features, pose clusters, FaceModel, warp, FaceEditor.
add_library(emotune_face
  src/model_cache.cpp
  src/shape_predictor.cpp
  src/landmark_detector.cpp
  src/frontal_detector.cpp
  src/frontal_detector_avx2.cpp
  src/face_features.cpp
  src/mouth_appearance.cpp
  src/mouth_texture.cpp
  src/pose_clusters.cpp
  src/face_model.cpp
  src/lfw_dataset.cpp
  src/landmark_cache.cpp
  src/face_training.cpp
  src/photo_io.cpp
  src/jpeg_codec.cpp
  src/jpeg_block_rewrite.cpp
  src/png_codec.cpp
  src/tiff_codec.cpp
  src/webp_codec.cpp
  src/flow_warp.cpp
  src/lab_colour.cpp
  src/edit_obstacle.cpp
  src/landmark_plausibility.cpp
  src/detection_evaluation.cpp
  src/closed_loop_calibration.cpp
  src/face_editor.cpp
  src/edit_evaluation.cpp
  src/batch_editor.cpp
)
target_include_directories(emotune_face PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Only what the code calls: opencv_objdetect (HOG of the mouth), opencv_shape (the spline).
# opencv_ximgproc (the edge-aware interpolator) is opened by flow_warp.cpp on first use, as
# it loads opencv_imgcodecs and GDAL with it; its headers are opencv_core's.
target_link_libraries(emotune_face
  PUBLIC emotune_core opencv_core opencv_imgproc
  PRIVATE dlib::dlib opencv_objdetect opencv_shape PkgConfig::EXIV2 ZLIB::ZLIB ${CMAKE_DL_LIBS}
          PkgConfig::LIBJPEG PkgConfig::LIBPNG PkgConfig::LIBTIFF PkgConfig::LIBWEBP)
target_compile_definitions(emotune_face PRIVATE EMOTUNE_XIMGPROC_LIBRARY="$<TARGET_FILE:opencv_ximgproc>")
emotune_target_warnings(emotune_face)

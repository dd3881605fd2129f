# Tests for face: see tests/CMakeLists.txt emotune_add_test().

# Face editing: photo I/O, the warp, FaceEditor, the batch engine.
emotune_add_test(emotune_face_edit_tests
  SOURCES
    test_photo_io.cpp
    test_jpeg_coding.cpp
    test_flow_warp.cpp
    test_face_editor.cpp
    test_landmark_plausibility.cpp
    test_closed_loop_calibration.cpp
    test_edit_evaluation.cpp
    test_batch_editor.cpp
    test_faces_in_the_wild.cpp
    test_lab_colour.cpp
    test_smile_folds.cpp
  # opencv_shape: the reference spline of test_flow_warp; libjpeg: the JPEG fixtures
  LIBS emotune_face opencv_shape PkgConfig::LIBJPEG)

# Face model: landmarks, features, pose clusters, FaceModel, LFW data and training.
emotune_add_test(emotune_face_model_tests
  SOURCES
    test_face_features.cpp
    test_pose_clusters.cpp
    test_face_model.cpp
    test_mouth_appearance.cpp
    test_lfw_data.cpp
    test_landmark_detector.cpp
    test_landmark_model_cache.cpp
    test_frontal_detector.cpp
    test_face_model_lfw.cpp
  LIBS emotune_face
  LOCK lfw_landmark_cache)

# The AVX2 build of dlib's frontal detector keeps its AVX2 code to itself (see the script).
add_test(NAME frontal_detector_avx2_isolation
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/frontal_detector_avx2_isolation.sh "$<TARGET_OBJECTS:emotune_face>")
set_tests_properties(frontal_detector_avx2_isolation PROPERTIES LABELS unit)

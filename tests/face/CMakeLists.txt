# Tests for face: see tests/CMakeLists.txt emotune_add_test().

# Face editing: photo I/O, the warp, FaceEditor, the batch engine (helper "face-edit").
emotune_add_test(emotune_face_edit_tests
  SOURCES
    test_photo_io.cpp
    test_flow_warp.cpp
    test_face_editor.cpp
    test_batch_editor.cpp
  LIBS emotune_face)

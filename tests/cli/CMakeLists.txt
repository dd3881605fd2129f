# Tests for cli: see tests/CMakeLists.txt emotune_add_test().

# `emotune edit` / `emotune batch` end to end; runs the built binary.
emotune_add_test(emotune_cli_edit_tests
  SOURCES test_cmd_edit.cpp test_users_files.cpp
  LIBS emotune_face nlohmann_json::nlohmann_json)
add_dependencies(emotune_cli_edit_tests emotune)

emotune_add_test(emotune_cli_motion_tests
  SOURCES test_cli_motion.cpp
  LIBS emotune_motion nlohmann_json::nlohmann_json)
add_dependencies(emotune_cli_motion_tests emotune)

# `emotune score` / `train-face` / `eval-face` end to end; runs the built binary.
emotune_add_test(emotune_cli_face_tests
  SOURCES test_cmd_face.cpp
  LIBS emotune_face nlohmann_json::nlohmann_json)
add_dependencies(emotune_cli_face_tests emotune)

# `emotune eval-edit` on a few LFW faces (full data; shares the default landmark cache).
emotune_add_test(emotune_cli_eval_edit_tests
  SOURCES test_cmd_eval_edit.cpp
  LIBS nlohmann_json::nlohmann_json
  LOCK lfw_landmark_cache)
add_dependencies(emotune_cli_eval_edit_tests emotune)

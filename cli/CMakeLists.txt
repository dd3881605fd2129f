# The `emotune` command-line tool: thin front end over emotune_face and emotune_motion.
add_executable(emotune
  main.cpp
  progress_bar.cpp
  numeric_options.cpp
  cmd_face.cpp
  face_json.cpp
  cmd_edit.cpp
  cmd_motion.cpp
)
target_compile_definitions(emotune PRIVATE EMOTUNE_VERSION="${PROJECT_VERSION}")
target_link_libraries(emotune PRIVATE emotune_face emotune_motion CLI11::CLI11 nlohmann_json::nlohmann_json)
emotune_target_warnings(emotune)
install(TARGETS emotune RUNTIME DESTINATION bin)

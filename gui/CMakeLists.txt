# emotune-studio: the Qt6 Widgets application. The only target that links Qt.
set(CMAKE_AUTOMOC ON)
set(CMAKE_AUTORCC ON)
add_executable(emotune-studio
)
target_link_libraries(emotune-studio PRIVATE emotune_face emotune_motion
  Qt6::Widgets Qt6::OpenGLWidgets Qt6::Concurrent)
emotune_target_warnings(emotune-studio)
install(TARGETS emotune-studio RUNTIME DESTINATION bin)

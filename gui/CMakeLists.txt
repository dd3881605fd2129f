# emotune-studio: the Qt6 Widgets application. The only target that links Qt.
set(CMAKE_AUTOMOC ON)
set(CMAKE_AUTORCC ON)

# Everything but main(), so tests/gui drives the same widgets.
add_library(emotune_studio_lib STATIC
  batch_tab.cpp
  image_view.cpp
  latest_only_runner.cpp
  main_window.cpp
  message_bar.cpp
  model_store.cpp
  motion_tab.cpp
  photo_document.cpp
  photo_tab.cpp
  reading_order.cpp
  resource_locator.cpp
  skeleton_clip.cpp
  skeleton_view.cpp
  strength_control.cpp
)
target_include_directories(emotune_studio_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(emotune_studio_lib PUBLIC emotune_face emotune_motion
  Qt6::Widgets Qt6::OpenGLWidgets Qt6::Concurrent)
emotune_target_warnings(emotune_studio_lib)

add_executable(emotune-studio main.cpp studio.qrc)
target_compile_definitions(emotune-studio PRIVATE EMOTUNE_VERSION="${PROJECT_VERSION}")
target_link_libraries(emotune-studio PRIVATE emotune_studio_lib)
emotune_target_warnings(emotune-studio)

install(TARGETS emotune-studio RUNTIME DESTINATION bin)
set(EMOTUNE_RESOURCES ${PROJECT_SOURCE_DIR}/resources)
install(FILES ${EMOTUNE_RESOURCES}/emotune-studio.desktop DESTINATION share/applications)
install(FILES ${EMOTUNE_RESOURCES}/icons/hicolor/256x256/apps/emotune-studio.png
        DESTINATION share/icons/hicolor/256x256/apps)
install(FILES ${EMOTUNE_RESOURCES}/icons/hicolor/scalable/apps/emotune-studio.svg
        DESTINATION share/icons/hicolor/scalable/apps)

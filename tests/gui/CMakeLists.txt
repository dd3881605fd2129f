# Studio's QTest programs. scripts/test.sh runs ctest under xvfb-run, where the skeleton
# view draws with OpenGL; each program runs a second time on Qt's offscreen platform
# (gui.offscreen.*), where it has no OpenGL and draws on a plain widget.
# Without the shipped models (resources/face, resources/motion) they skip, saying SKIPPED.
set(CMAKE_AUTOMOC ON)

function(emotune_add_gui_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE emotune_studio_lib Qt6::Test)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE EMOTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  emotune_target_warnings(${name})
  add_test(NAME gui.${name} COMMAND ${name})
  add_test(NAME gui.offscreen.${name} COMMAND ${name})
  set_tests_properties(gui.${name} gui.offscreen.${name} PROPERTIES TIMEOUT 300 SKIP_REGULAR_EXPRESSION "SKIPPED"
    LABELS gui)
  set_tests_properties(gui.offscreen.${name} PROPERTIES ENVIRONMENT QT_QPA_PLATFORM=offscreen)
endfunction()

emotune_add_gui_test(test_photo_tab)
emotune_add_gui_test(test_batch_tab)
emotune_add_gui_test(test_motion_tab)

# `cmake --install` puts the programs in <prefix>/bin (cli/, gui/), what Emotune ships in
# <prefix>/share/emotune (found there by emotune/core/resources.h), and the core, face and
# motion libraries with their headers and exported targets, so that another CMake project
# can use them:
#   find_package(Emotune REQUIRED)
#   target_link_libraries(app PRIVATE Emotune::emotune_face)
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(FILES ${PROJECT_SOURCE_DIR}/resources/face/happiness.yml DESTINATION ${CMAKE_INSTALL_DATADIR}/emotune/face)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/resources/motion/ DESTINATION ${CMAKE_INSTALL_DATADIR}/emotune/motion
        FILES_MATCHING PATTERN "*.yml" PATTERN "README.md")
install(FILES ${PROJECT_SOURCE_DIR}/resources/samples/astronaut.png DESTINATION ${CMAKE_INSTALL_DATADIR}/emotune/samples)

install(TARGETS emotune_core emotune_face emotune_motion EXPORT EmotuneTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
foreach(module core face motion)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${module}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()

set(EMOTUNE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/Emotune)
install(EXPORT EmotuneTargets NAMESPACE Emotune:: DESTINATION ${EMOTUNE_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/EmotuneConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/EmotuneConfig.cmake INSTALL_DESTINATION ${EMOTUNE_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/EmotuneConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/EmotuneConfig.cmake ${PROJECT_BINARY_DIR}/EmotuneConfigVersion.cmake
        DESTINATION ${EMOTUNE_CMAKE_DIR})

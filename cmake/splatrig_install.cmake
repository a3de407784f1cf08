# Installing splatrig: the module libraries and their headers, the FFmpeg module (loaded at run
# time from lib/splatrig), the CLI, and a CMake package, so that another project can
#   find_package(splatrig 0.1 REQUIRED)
#   target_link_libraries(app PRIVATE splatrig::splatrig)   # or splatrig::rig, splatrig::io, ...
# (examples/cpp). Not for sanitizer or fuzzing builds: their flags are not part of the package.
if(SPLATRIG_SANITIZE OR SPLATRIG_BUILD_FUZZ)
  message(STATUS "splatrig: no install rules in sanitizer/fuzzing builds")
  return()
endif()
include(CMakePackageConfigHelpers)
set(SPLATRIG_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/splatrig)

install(TARGETS ${splatrig_modules} splatrig EXPORT splatrigTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/splatrig DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS splatrig_ffmpeg LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/splatrig)
if(TARGET splatrig_cli)
  install(TARGETS splatrig_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(EXPORT splatrigTargets NAMESPACE splatrig:: DESTINATION ${SPLATRIG_INSTALL_CMAKEDIR})

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/splatrigConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/splatrigConfig.cmake
                              INSTALL_DESTINATION ${SPLATRIG_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/splatrigConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/splatrigConfig.cmake
              ${PROJECT_BINARY_DIR}/splatrigConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/FindXNNPACK.cmake
        DESTINATION ${SPLATRIG_INSTALL_CMAKEDIR})

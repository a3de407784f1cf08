splatrig_add_module(io DEPS splatrig_core nlohmann_json::nlohmann_json PNG::PNG JPEG::JPEG
                        TinyGLTF::TinyGLTF ZLIB::ZLIB PkgConfig::ZSTD PkgConfig::WEBP
                        PkgConfig::LIBZIP ${CMAKE_DL_LIBS})
# Where io looks for the FFmpeg module after the places beside the program (ffmpeg_module.cpp):
# this build tree's lib/, then the install prefix's.
set_source_files_properties(ffmpeg_module.cpp PROPERTIES COMPILE_DEFINITIONS
  "SPLATRIG_FFMPEG_BUILD_DIR=\"${SPLATRIG_BUILD_LIB_DIR}\";SPLATRIG_FFMPEG_INSTALL_DIR=\"${CMAKE_INSTALL_FULL_LIBDIR}/splatrig\"")
add_subdirectory(ffmpeg)

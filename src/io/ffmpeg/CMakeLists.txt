# FFmpeg-backed video reading and GIF/MP4 writing: a module (splatrig_ffmpeg.so in lib/) that io
# loads on first use (../ffmpeg_module.h). It carries its own copy of the io and core code it
# calls, kept private (--exclude-libs) so that nothing it holds interposes on the program's.
# Under the sanitizers it is a shared library every program links (loaded at start-up, as FFmpeg
# was): LeakSanitizer's exit-time scan crashes on the thread-local storage FFmpeg's libraries
# allocate when they arrive by dlopen (GCC 12's libasan, glibc 2.36). io's dlopen then finds it
# already loaded.
if(SPLATRIG_SANITIZE)
  set(ffmpeg_kind SHARED)
else()
  set(ffmpeg_kind MODULE)
endif()
add_library(splatrig_ffmpeg ${ffmpeg_kind} ffmpeg_video.cpp gif_writer.cpp mp4_writer.cpp
                                           video_reader.cpp module_api.cpp)
set_target_properties(splatrig_ffmpeg PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden
                                                 LIBRARY_OUTPUT_DIRECTORY ${SPLATRIG_BUILD_LIB_DIR})
target_include_directories(splatrig_ffmpeg PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(splatrig_ffmpeg PRIVATE splatrig_io PkgConfig::FFMPEG)
target_link_options(splatrig_ffmpeg PRIVATE -Wl,--exclude-libs,ALL)
splatrig_warnings(splatrig_ffmpeg)

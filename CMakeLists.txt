cmake_minimum_required(VERSION 3.25)
project(splatrig VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# Settings for the whole build only when splatrig is the top-level project; as a subproject
# (add_subdirectory, FetchContent) it leaves the including project's choices alone.
if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
endif()

option(SPLATRIG_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(SPLATRIG_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(SPLATRIG_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(SPLATRIG_BUILD_BENCH "Build the Google Benchmark suite in bench/" ${PROJECT_IS_TOP_LEVEL})
option(SPLATRIG_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(SPLATRIG_BUILD_CLI "Build the splatrig command-line tool" ON)
option(SPLATRIG_BUILD_PYTHON "Build the Python module (pybind11; not in sanitizer/fuzzing builds)"
       ${PROJECT_IS_TOP_LEVEL})
option(SPLATRIG_INSTALL "Install the library, headers, CMake package and CLI" ${PROJECT_IS_TOP_LEVEL})
option(SPLATRIG_CCACHE "Compile through ccache when it is installed (rebuilds of a clean clone)"
       ${PROJECT_IS_TOP_LEVEL})

if(SPLATRIG_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(SPLATRIG_CCACHE_PROGRAM ccache)
  if(SPLATRIG_CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${SPLATRIG_CCACHE_PROGRAM})
  endif()
endif()

# The build tree's layout (bin/, lib/) is ours only at the top level; the FFmpeg module and the
# CLI are placed there explicitly either way (src/io/ffmpeg, apps/splatrig).
if(PROJECT_IS_TOP_LEVEL)
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
  set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
endif()
set(SPLATRIG_BUILD_LIB_DIR ${PROJECT_BINARY_DIR}/lib)

list(PREPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(cmake/splatrig_helpers.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(ZLIB REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(WEBP REQUIRED IMPORTED_TARGET libwebp)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavformat libavcodec libavfilter libswscale
                  libavutil)

if(SPLATRIG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

if(SPLATRIG_BUILD_FUZZ)
  # Instrument the libraries for coverage; the fuzz targets link libFuzzer itself.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Modules in pipeline order. A lower module never links a higher one.
add_subdirectory(src/core)
add_subdirectory(src/io)
add_subdirectory(src/render)
add_subdirectory(src/pose)
add_subdirectory(src/rig)
add_subdirectory(src/autorig)
add_subdirectory(src/motion)
add_subdirectory(src/eval)
add_subdirectory(src/handoff)
set(splatrig_modules splatrig_core splatrig_io splatrig_render splatrig_pose splatrig_rig
                     splatrig_autorig splatrig_motion splatrig_eval splatrig_handoff)

# The whole library, for users and for the CLI.
add_library(splatrig INTERFACE)
target_link_libraries(splatrig INTERFACE ${splatrig_modules})
# Video, GIF and MP4 need the FFmpeg module at run time: built with anything that links us
# (linked outright under the sanitizers: src/io/ffmpeg/CMakeLists.txt).
add_dependencies(splatrig splatrig_ffmpeg)
if(SPLATRIG_SANITIZE)
  target_link_libraries(splatrig INTERFACE "-Wl,--push-state,--no-as-needed" splatrig_ffmpeg
                                           "-Wl,--pop-state")
endif()

# Public names: splatrig::splatrig (everything), splatrig::core, splatrig::io, ... (one module).
set_target_properties(splatrig PROPERTIES EXPORT_NAME splatrig)
foreach(m ${splatrig_modules})
  string(REPLACE "splatrig_" "" short ${m})
  set_target_properties(${m} PROPERTIES EXPORT_NAME ${short})
endforeach()

if(SPLATRIG_BUILD_CLI)
  add_subdirectory(apps/splatrig)
endif()

if(SPLATRIG_INSTALL)
  include(cmake/splatrig_install.cmake)
endif()

if(SPLATRIG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SPLATRIG_BUILD_PYTHON AND NOT SPLATRIG_SANITIZE AND NOT SPLATRIG_BUILD_FUZZ)
  add_subdirectory(python)
endif()
if(SPLATRIG_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SPLATRIG_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

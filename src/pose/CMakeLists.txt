# pose: TensorFlow Lite model reader, reference interpreter (and, next, the XNNPACK runtime and the
# BlazePose pipeline).
#
# The model reader needs the FlatBuffers compiler at build time: flatc turns our own schema subset
# (tflite_schema.fbs) into a verifying reader header. Debian: flatbuffers-compiler and
# libflatbuffers-dev (2.x; the generated header must match the library headers' version).
find_package(FlatBuffers CONFIG QUIET)
if(TARGET flatbuffers::flatc)
  set(SPLATRIG_FLATC $<TARGET_FILE:flatbuffers::flatc>)
else()
  find_program(SPLATRIG_FLATC_PROGRAM flatc)
  if(NOT SPLATRIG_FLATC_PROGRAM)
    message(FATAL_ERROR "splatrig pose: flatc (the FlatBuffers compiler) is required to build the "
                        "TFLite reader; install Debian's flatbuffers-compiler and libflatbuffers-dev")
  endif()
  set(SPLATRIG_FLATC ${SPLATRIG_FLATC_PROGRAM})
endif()
find_path(SPLATRIG_FLATBUFFERS_INCLUDE flatbuffers/flatbuffers.h)
if(NOT SPLATRIG_FLATBUFFERS_INCLUDE)
  message(FATAL_ERROR "splatrig pose: flatbuffers/flatbuffers.h not found; install Debian's "
                      "libflatbuffers-dev")
endif()

set(_schema ${CMAKE_CURRENT_SOURCE_DIR}/tflite_schema.fbs)
set(_generated_dir ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(_generated ${_generated_dir}/tflite_schema_generated.h)
add_custom_command(
  OUTPUT ${_generated}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_generated_dir}
  COMMAND ${SPLATRIG_FLATC} --cpp --scoped-enums -o ${_generated_dir} ${_schema}
  DEPENDS ${_schema}
  COMMENT "flatc: TFLite schema subset -> tflite_schema_generated.h"
  VERBATIM)

# The fast CPU backend (network.h Backend::kXnnpack): XNNPACK's subgraph API + pthreadpool.
# Debian: libxnnpack-dev and libpthreadpool-dev (2022 snapshots; the headers are read as they are).
find_package(XNNPACK MODULE REQUIRED)  # cmake/FindXNNPACK.cmake

splatrig_add_module(pose DEPS splatrig_core splatrig_io)
target_link_libraries(splatrig_pose PRIVATE XNNPACK::XNNPACK pthreadpool::pthreadpool)
target_sources(splatrig_pose PRIVATE ${_generated})
# SYSTEM: generated code is not held to our warning flags. Header-only use of FlatBuffers.
target_include_directories(splatrig_pose SYSTEM PRIVATE ${_generated_dir}
                                                        ${SPLATRIG_FLATBUFFERS_INCLUDE})

# handoff: the rigged avatar leaving splatrig for engines and viewers — the animated glTF export
# and the browser player's folder (web/viewer/ built in).
splatrig_add_module(handoff DEPS splatrig_core splatrig_io splatrig_render splatrig_rig
                    splatrig_motion)
file(GLOB _web CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/web/viewer/*.html
     ${PROJECT_SOURCE_DIR}/web/viewer/*.js ${PROJECT_SOURCE_DIR}/web/viewer/*.css)
set(_embedded ${CMAKE_CURRENT_BINARY_DIR}/viewer_files.cpp)
add_custom_command(
  OUTPUT ${_embedded}
  COMMAND ${CMAKE_COMMAND} -DOUT=${_embedded} -DNAMESPACE=splatrig::handoff::detail
          "-DFILES=${_web}" -DBASE=${PROJECT_SOURCE_DIR}/web/viewer
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${_web} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "embedding web/viewer/ into the viewer"
  VERBATIM)
target_sources(splatrig_handoff PRIVATE ${_embedded})

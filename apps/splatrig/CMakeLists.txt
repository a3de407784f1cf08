file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(splatrig_cli ${cli_sources})
set_target_properties(splatrig_cli PROPERTIES OUTPUT_NAME splatrig)
target_compile_definitions(splatrig_cli PRIVATE SPLATRIG_VERSION="${PROJECT_VERSION}")
target_link_libraries(splatrig_cli PRIVATE splatrig CLI11::CLI11)
splatrig_warnings(splatrig_cli)
# view's HTTP server: cpp-httplib (Debian libcpp-httplib-dev: a compiled library, pkg-config).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
target_link_libraries(splatrig_cli PRIVATE PkgConfig::HTTPLIB Threads::Threads)

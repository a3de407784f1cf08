find_package(GTest REQUIRED)
include(GoogleTest)

# ../shared next to the checkout holds test material; tests that use it skip when absent.
get_filename_component(_shared_default ${PROJECT_SOURCE_DIR}/../shared ABSOLUTE)
set(SPLATRIG_SHARED_DIR ${_shared_default} CACHE PATH "Shared test material (optional)")

add_library(splatrig_test_support STATIC support/test_support.cpp)
target_include_directories(splatrig_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(splatrig_test_support PUBLIC splatrig GTest::gtest)
target_compile_definitions(splatrig_test_support PUBLIC
  SPLATRIG_CLI_PATH="$<TARGET_FILE:splatrig_cli>" SPLATRIG_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*_test.cpp)
foreach(src ${test_sources})
  splatrig_add_test(${src})
endforeach()

# The engine hand-off checks on our glTF files: the Khronos glTF validator, PlayCanvas
# splat-transform, and Babylon.js in Debian's headless Chromium (tests/handoff/engines/: npm
# packages fetched into a cache by scripts/fetch_npm_tools.sh; exit 77, a skip, without node, the
# npm registry or the packages; without Chromium only the Babylon.js steps are skipped).
add_test(NAME handoff.EngineChecks
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/handoff/engines/run_checks.sh
                 $<TARGET_FILE:splatrig_cli> ${CMAKE_CURRENT_BINARY_DIR}/engines)
set_tests_properties(handoff.EngineChecks PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)

# The installed C++ package: install into a temporary prefix, build examples/cpp against it
# with find_package(splatrig), run it (exit 77, a skip, without the BlazePose models). Not in
# sanitizer builds: the package carries no sanitizer flags.
if(SPLATRIG_INSTALL AND NOT SPLATRIG_SANITIZE AND NOT SPLATRIG_BUILD_FUZZ)
  add_test(NAME package.InstalledExample
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/installed_example.sh ${CMAKE_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/package
                   ${CMAKE_CXX_COMPILER} "${CMAKE_CXX_COMPILER_LAUNCHER}")
  set_tests_properties(package.InstalledExample PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()

# The browser player (`splatrig view`, `export --html`): the server's safety checks, and the page
# in headless Chromium against the CLI (tests/handoff/viewer/; exit 77, a skip, without node or
# the npm packages, or without Chromium after the server checks).
add_test(NAME handoff.ViewerChecks
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/handoff/viewer/run_viewer_checks.sh
                 $<TARGET_FILE:splatrig_cli> ${CMAKE_CURRENT_BINARY_DIR}/viewer)
set_tests_properties(handoff.ViewerChecks PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)

# Warnings for our own targets only (PRIVATE), errors when SPLATRIG_WERROR is on.
function(splatrig_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion)
  if(SPLATRIG_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# A module library: every .cpp in its folder, public headers under include/splatrig/<module>/.
function(splatrig_add_module name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_library(splatrig_${name} STATIC ${sources})
  target_include_directories(splatrig_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                                    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(splatrig_${name} PUBLIC ${ARG_DEPS})
  # Position-independent, so that the FFmpeg module and the Python module can link them;
  # -fno-semantic-interposition keeps calls inside the library as direct (and inlinable) as in
  # a program.
  set_target_properties(splatrig_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(splatrig_${name} PRIVATE -fno-semantic-interposition)
  splatrig_warnings(splatrig_${name})
endfunction()

# One GoogleTest executable per test file, registered with CTest.
function(splatrig_add_test source)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  get_filename_component(name ${source} NAME_WE)
  get_filename_component(dir ${source} DIRECTORY)
  get_filename_component(module ${dir} NAME)
  set(target test_${module}_${name})
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE splatrig splatrig_test_support GTest::gtest_main ${ARG_DEPS})
  splatrig_warnings(${target})
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${module}."
                       PROPERTIES ENVIRONMENT "SPLATRIG_SHARED_DIR=${SPLATRIG_SHARED_DIR}")
endfunction()

# FindXNNPACK: Google's XNNPACK and its pthreadpool (Debian: libxnnpack-dev, libpthreadpool-dev;
# neither ships a CMake package). Defines the imported targets XNNPACK::XNNPACK and
# pthreadpool::pthreadpool (XNNPACK links pthreadpool). Cache variables XNNPACK_INCLUDE_DIR,
# XNNPACK_LIBRARY, PTHREADPOOL_INCLUDE_DIR and PTHREADPOOL_LIBRARY may be set to other paths.
find_path(XNNPACK_INCLUDE_DIR xnnpack.h)
find_library(XNNPACK_LIBRARY NAMES XNNPACK xnnpack)
find_path(PTHREADPOOL_INCLUDE_DIR pthreadpool.h)
find_library(PTHREADPOOL_LIBRARY pthreadpool)

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(XNNPACK
  REQUIRED_VARS XNNPACK_LIBRARY XNNPACK_INCLUDE_DIR PTHREADPOOL_LIBRARY PTHREADPOOL_INCLUDE_DIR
  REASON_FAILURE_MESSAGE "install Debian's libxnnpack-dev and libpthreadpool-dev")

if(XNNPACK_FOUND)
  if(NOT TARGET pthreadpool::pthreadpool)
    add_library(pthreadpool::pthreadpool UNKNOWN IMPORTED)
    set_target_properties(pthreadpool::pthreadpool PROPERTIES
      IMPORTED_LOCATION "${PTHREADPOOL_LIBRARY}"
      INTERFACE_INCLUDE_DIRECTORIES "${PTHREADPOOL_INCLUDE_DIR}")
  endif()
  if(NOT TARGET XNNPACK::XNNPACK)
    add_library(XNNPACK::XNNPACK UNKNOWN IMPORTED)
    set_target_properties(XNNPACK::XNNPACK PROPERTIES
      IMPORTED_LOCATION "${XNNPACK_LIBRARY}"
      INTERFACE_INCLUDE_DIRECTORIES "${XNNPACK_INCLUDE_DIR}"
      INTERFACE_LINK_LIBRARIES pthreadpool::pthreadpool)
  endif()
endif()
mark_as_advanced(XNNPACK_INCLUDE_DIR XNNPACK_LIBRARY PTHREADPOOL_INCLUDE_DIR PTHREADPOOL_LIBRARY)

# The version header of `cilium --version`: <build>/generated/cilium_version.h, regenerated at
# every build from `git describe` (cmake/version.cmake), so it names the commit built.
set(CILIUM_VERSION_DIR ${CMAKE_BINARY_DIR}/generated)
add_custom_target(cilium_version_header
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CILIUM_VERSION_DIR}/cilium_version.h
          -DBASE=${PROJECT_VERSION} -P ${CMAKE_CURRENT_LIST_DIR}/version.cmake
  BYPRODUCTS ${CILIUM_VERSION_DIR}/cilium_version.h
  VERBATIM)

# tests/install: cmake --install, the .deb (cpack, lintian, extracted and run), and every build
# type compiled with -Werror (gcc and clang between them). Slow-ish (about a minute each):
# labelled "slow". Not under the sanitizers (they check packaging and the compilers, not the
# code's memory safety, which the rest of the suite covers).
if(NOT CILIUM_SANITIZE)
  add_test(NAME test_install
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${CMAKE_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/work)
  set_tests_properties(test_install PROPERTIES TIMEOUT 600 LABELS slow)
  add_test(NAME test_build_types
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_build_types.sh ${CILIUM_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/build-types)
  set_tests_properties(test_build_types PROPERTIES TIMEOUT 900 LABELS slow)
endif()

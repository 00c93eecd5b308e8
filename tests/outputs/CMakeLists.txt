# tests/outputs: what cilium sim, sweep and bench write: every write checked (/dev/full),
# --out refusals, one header name per CSV column, the kymograph's colours against its bar, the
# sweep's metric checks and ill-posed flag, cilium mock's fault checks, SIGINT/SIGTERM stops.
add_executable(kymo_known kymo_known.c)
target_compile_options(kymo_known PRIVATE ${CILIUM_WARNINGS})
target_compile_definitions(kymo_known PRIVATE _POSIX_C_SOURCE=200809L
                           CILIUM_SOURCE_DIR="${CILIUM_SOURCE_DIR}")
target_link_libraries(kymo_known PRIVATE cilium_host)
if(Python3_Interpreter_FOUND)
  add_test(NAME test_kymograph_colours
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_kymograph.py
                   $<TARGET_FILE:kymo_known> ${CMAKE_CURRENT_BINARY_DIR}/kymograph)
  set_tests_properties(test_kymograph_colours PROPERTIES TIMEOUT 60 ENVIRONMENT
                       "${CILIUM_TEST_LSAN}")
endif()
if(Python3_Interpreter_FOUND)
  add_test(NAME test_outputs
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_outputs.py
                   $<TARGET_FILE:cilium> ${CMAKE_CURRENT_BINARY_DIR}/work)
  set_tests_properties(test_outputs PROPERTIES TIMEOUT 600 ENVIRONMENT
                       "${CILIUM_TEST_LSAN}")
endif()
if(Python3_Interpreter_FOUND)
  add_test(NAME test_quiet_verbose
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_quiet_verbose.py
                   $<TARGET_FILE:cilium> ${CMAKE_CURRENT_BINARY_DIR}/quiet_verbose)
  set_tests_properties(test_quiet_verbose PROPERTIES TIMEOUT 300 ENVIRONMENT
                       "${CILIUM_TEST_LSAN}")
endif()
# every axis label of the drive's plots and the sweep's maps: quantity and unit
cilium_add_test(test_plot_labels SOURCES test_plot_labels.c LIBS cilium_host)
# cilium overlay: curves from CSV columns in one PNG (the figures' tip-path overlays)
if(Python3_Interpreter_FOUND)
  add_test(NAME test_overlay
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_overlay.py
                   $<TARGET_FILE:cilium> ${CMAKE_CURRENT_BINARY_DIR}/overlay)
  set_tests_properties(test_overlay PROPERTIES TIMEOUT 60 ENVIRONMENT
                       "${CILIUM_TEST_LSAN}")
endif()

cilium_add_test(test_sweep SOURCES test_sweep.c LIBS cilium_host PkgConfig::CJSON TIMEOUT 120)
set_tests_properties(test_sweep PROPERTIES ENVIRONMENT
                     "${CILIUM_TEST_LSAN}")

# The MPI build against the OpenMP one (skipped when mpirun is missing, or cilium-mpi not built).
if(TARGET cilium-mpi)
  add_test(NAME test_sweep_mpi
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep_mpi.sh $<TARGET_FILE:cilium>
                   $<TARGET_FILE:cilium-mpi> ${CILIUM_SOURCE_DIR}/scenes/paper/fig3_ER1.6e-3_ratio10_secant.json)
  set_tests_properties(test_sweep_mpi PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77 LABELS mpi)
endif()

# Killed with SIGKILL after two points, resumed: the same CSV as an uninterrupted sweep.
add_test(NAME test_sweep_kill
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_sweep_kill.sh $<TARGET_FILE:cilium>
                 ${CILIUM_SOURCE_DIR}/scenes/paper/fig3_ER1.6e-3_ratio10_secant.json)
set_tests_properties(test_sweep_kill PROPERTIES TIMEOUT 120
                     ENVIRONMENT "${CILIUM_TEST_LSAN}")

# run.mode periodic: continuation along the grid against every point from its own spin-up.
cilium_add_test(test_sweep_continuation SOURCES test_sweep_continuation.c LIBS cilium_host
                PkgConfig::CJSON TIMEOUT 600)
# (CILIUM_TEST_LSAN's use_tls=0 first came from here: the tracer crashed in about half of this
# test's runs, scanning the TLS of the libraries PLplot's cairo driver loads with dlopen.)
set_tests_properties(test_sweep_continuation PROPERTIES ENVIRONMENT
                     "${CILIUM_TEST_LSAN}")

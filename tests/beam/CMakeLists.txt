cilium_add_test(test_beam_exact SOURCES test_beam_exact.c LIBS cilium_sim TIMEOUT 300)
cilium_add_test(test_beam_nonlinear SOURCES test_beam_nonlinear.c LIBS cilium_sim TIMEOUT 300)
cilium_add_test(test_beam_params SOURCES test_beam_params.c LIBS cilium_sim PkgConfig::CJSON)
cilium_add_test(test_beam_fit SOURCES test_beam_fit.c LIBS cilium_sim)
cilium_add_test(test_beam_report SOURCES test_beam_report.c LIBS cilium_host PkgConfig::CJSON)
set_tests_properties(test_beam_report PROPERTIES ENVIRONMENT
                     "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp")
cilium_add_test(test_beam_jacobian SOURCES test_beam_jacobian.c LIBS cilium_sim)
cilium_add_test(test_cv_call SOURCES test_cv_call.c LIBS cilium_sim)

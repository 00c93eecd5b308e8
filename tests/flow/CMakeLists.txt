cilium_add_test(test_flow SOURCES test_flow.c LIBS cilium_sim)
cilium_add_test(test_flow_tracers SOURCES test_flow_tracers.c LIBS cilium_sim)
cilium_add_test(test_flow_pumping SOURCES test_flow_pumping.c LIBS cilium_sim)
cilium_add_test(test_flow_outputs SOURCES test_flow_outputs.c LIBS cilium_host PkgConfig::CJSON
                TIMEOUT 300)
set_tests_properties(test_flow_outputs PROPERTIES ENVIRONMENT
                     "${CILIUM_TEST_LSAN}")
cilium_add_test(test_flow_anim SOURCES test_flow_anim.c LIBS cilium_host)
if(Python3_Interpreter_FOUND)
  add_test(NAME test_flow_png
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_flow_png.py
                   $<TARGET_FILE:cilium> ${CMAKE_CURRENT_BINARY_DIR}/flow_png)
  set_tests_properties(test_flow_png PROPERTIES TIMEOUT 120 ENVIRONMENT
                       "${CILIUM_TEST_LSAN}")
endif()
cilium_add_test(test_flow_reverse SOURCES test_flow_reverse.c LIBS cilium_sim)
cilium_add_test(test_flow_erk SOURCES test_flow_erk.c LIBS cilium_sim)
cilium_add_test(test_flow_cilia SOURCES test_flow_cilia.c LIBS cilium_sim TIMEOUT 900)

# The regression net: the Fig. 3 points, the beam's decay lengths and the rig's tip path
# against golden.json with a digit tolerance (golden.py; `golden.py CILIUM ROOT --update`
# records new goldens after a change of answer that is meant). Optimised builds only: the
# same code runs under the sanitizers in the other tests, and these runs would take minutes.
if(Python3_EXECUTABLE AND NOT CILIUM_SANITIZE)
  add_test(NAME golden
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/golden.py
                   $<TARGET_FILE:cilium> ${CILIUM_SOURCE_DIR})
  set_tests_properties(golden PROPERTIES TIMEOUT 300 LABELS golden)
endif()
# summary.json's scene echo reruns to bit-identical results (echo_reload.py); short runs, so
# every build type.
if(Python3_EXECUTABLE)
  add_test(NAME scene_echo
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/echo_reload.py
                   $<TARGET_FILE:cilium> ${CILIUM_SOURCE_DIR})
  # the PLplot driver's own allocations, as tests/drive's (the beam scene writes its plots)
  set_tests_properties(scene_echo PROPERTIES TIMEOUT 300 LABELS golden ENVIRONMENT
                       "${CILIUM_TEST_LSAN}")
endif()

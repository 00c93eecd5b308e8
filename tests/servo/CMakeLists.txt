# The virtual XL430 alone: these link cilium_servo (common/ only, no CVODE, no cJSON).
cilium_add_test(test_servo_wire SOURCES test_servo_wire.c LIBS cilium_servo)
cilium_add_test(test_servo_motion SOURCES test_servo_motion.c LIBS cilium_servo)
# `cilium mock` through a pty and unix sockets, driven by a client in Python that does not share
# the C codec (standard library only).
if(Python3_EXECUTABLE)
  add_test(NAME test_mock_pty
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_mock_pty.py
                   $<TARGET_FILE:cilium>)
  set_tests_properties(test_mock_pty PROPERTIES TIMEOUT 120 LABELS pty)
endif()

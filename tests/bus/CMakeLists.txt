# tests/bus: the Protocol 2.0 bus (common/bus) and the host transports (host/transport/).
cilium_add_test(test_bus_termios SOURCES test_bus_termios.c LIBS cilium_host TIMEOUT 30)
cilium_add_test(test_bus_socket SOURCES test_bus_socket.c LIBS cilium_host TIMEOUT 30)
cilium_add_test(test_bus_serialport SOURCES test_bus_serialport.c LIBS cilium_host TIMEOUT 30)
cilium_add_test(test_bus SOURCES test_bus.c LIBS cilium_common TIMEOUT 30)
cilium_add_test(test_bus_pty SOURCES test_bus_pty.c LIBS cilium_host TIMEOUT 30)
cilium_add_test(test_bus_servo SOURCES test_bus_servo.c LIBS cilium_host TIMEOUT 60)
# Against the `cilium mock` process (real time, a few seconds).
cilium_add_test(test_bus_mock SOURCES test_bus_mock.c LIBS cilium_host TIMEOUT 60)
target_compile_definitions(test_bus_mock PRIVATE CILIUM_BIN="$<TARGET_FILE:cilium>")
add_dependencies(test_bus_mock cilium)

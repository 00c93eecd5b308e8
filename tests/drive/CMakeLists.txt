set(DRIVE_INC ${CILIUM_SOURCE_DIR}/host)
cilium_add_test(test_drive_lag SOURCES test_drive_lag.c LIBS cilium_host PkgConfig::CJSON)
target_include_directories(test_drive_lag PRIVATE ${DRIVE_INC})
cilium_add_test(test_drive_faults SOURCES test_drive_faults.c LIBS cilium_host PkgConfig::CJSON)
target_include_directories(test_drive_faults PRIVATE ${DRIVE_INC})
cilium_add_test(test_drive_lockstep SOURCES test_drive_lockstep.c LIBS cilium_host PkgConfig::CJSON)
target_include_directories(test_drive_lockstep PRIVATE ${DRIVE_INC})
cilium_add_test(test_drive_replay SOURCES test_drive_replay.c LIBS cilium_host PkgConfig::CJSON)
target_include_directories(test_drive_replay PRIVATE ${DRIVE_INC})
cilium_add_test(test_drive_realtime SOURCES test_drive_realtime.c LIBS cilium_host PkgConfig::CJSON
                ARGS $<TARGET_FILE:cilium> TIMEOUT 60)
target_include_directories(test_drive_realtime PRIVATE ${DRIVE_INC})
# signals and the bus watchdog against an external `cilium mock` (real time, ~15 s)
cilium_add_test(test_drive_signals SOURCES test_drive_signals.c LIBS cilium_host PkgConfig::CJSON
                ARGS $<TARGET_FILE:cilium> TIMEOUT 120)
target_include_directories(test_drive_signals PRIVATE ${DRIVE_INC})
add_dependencies(test_drive_signals cilium)
foreach(t test_drive_lag test_drive_faults test_drive_lockstep test_drive_replay test_drive_realtime
        test_drive_signals)
  set_tests_properties(${t} PROPERTIES ENVIRONMENT
                       "${CILIUM_TEST_LSAN}")
endforeach()
# --via firmware under QEMU (skipped without the image: the firmware preset builds it)
cilium_add_test(test_drive_firmware SOURCES test_drive_firmware.c LIBS cilium_host PkgConfig::CJSON
                ARGS ${CILIUM_FIRMWARE_BUILD_DIR}/fw_mps2_an500.elf $<TARGET_FILE:cilium>
                TIMEOUT 120 LABELS firmware)
target_include_directories(test_drive_firmware PRIVATE ${DRIVE_INC})
set_tests_properties(test_drive_firmware PROPERTIES SKIP_RETURN_CODE 77 ENVIRONMENT
                     "${CILIUM_TEST_LSAN}")
# --via firmware against a scripted firmware (no QEMU): a slow answer to quit after two signals
cilium_add_test(test_drive_fw_quit SOURCES test_drive_fw_quit.c LIBS cilium_host PkgConfig::CJSON
                TIMEOUT 60)
target_include_directories(test_drive_fw_quit PRIVATE ${DRIVE_INC})
set_tests_properties(test_drive_fw_quit PROPERTIES ENVIRONMENT "${CILIUM_TEST_LSAN}")
# the drive with a sweep scene (commanded angle against the sweep's closed form) and a
# sampled scene refused --via firmware
if(Python3_EXECUTABLE)
  add_test(NAME drive_profiles
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/drive_profiles.py
                   $<TARGET_FILE:cilium> ${CILIUM_SOURCE_DIR})
  set_tests_properties(drive_profiles PROPERTIES TIMEOUT 120 ENVIRONMENT
                       "${CILIUM_TEST_LSAN}")
endif()

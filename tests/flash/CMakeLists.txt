# tests/flash: the OpenCR bootloader protocol (common/ocr.h), its emulator (sim/ocr_boot.h) and
# `cilium flash` (host/flash/).
cilium_add_test(test_ocr_codec SOURCES test_ocr_codec.c LIBS cilium_common)

# The decoder's fuzz target, built as tests/dxl builds its own: a libFuzzer binary under clang
# with the sanitizers (15 s from the committed seeds; new inputs go to the build folder), a
# replay of the seeds elsewhere.
set(ocr_sources ${CILIUM_SOURCE_DIR}/common/ocr.c)
set(ocr_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
if(CMAKE_C_COMPILER_ID STREQUAL "Clang" AND CILIUM_SANITIZE)
  set(ocr_new_inputs ${CMAKE_CURRENT_BINARY_DIR}/fuzz_new_inputs)
  file(MAKE_DIRECTORY ${ocr_new_inputs})
  cilium_add_test(fuzz_ocr_decoder SOURCES fuzz_ocr_decoder.c ${ocr_sources}
    ARGS -max_total_time=15 -seed=1 -timeout=10 -print_final_stats=1 ${ocr_new_inputs} ${ocr_corpus}
    TIMEOUT 120 LABELS fuzz)
  target_compile_definitions(fuzz_ocr_decoder PRIVATE CILIUM_LIBFUZZER)
  target_compile_options(fuzz_ocr_decoder PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_ocr_decoder PRIVATE -fsanitize=fuzzer)
else()
  cilium_add_test(fuzz_ocr_decoder SOURCES fuzz_ocr_decoder.c ${ocr_sources} ARGS ${ocr_corpus})
endif()
target_include_directories(fuzz_ocr_decoder PRIVATE ${CILIUM_SOURCE_DIR}/common)

# The virtual bootloader, quirk by quirk.
cilium_add_test(test_ocr_boot SOURCES test_ocr_boot.c LIBS cilium_sim)

# The upload sequence against the emulator in-process on a virtual clock, with every fault;
# the real fw_opencr.bin/.elf from the firmware preset's build folder when it is there.
cilium_add_test(test_flash_emulated SOURCES test_flash_emulated.c LIBS cilium_host)
target_compile_definitions(test_flash_emulated PRIVATE
                           CILIUM_FW_DIR="${CILIUM_FIRMWARE_BUILD_DIR}")

# `cilium flash` as a user runs it, against `cilium mock --board opencr` on a pty and a fake
# dfu-util; then the real firmware images end to end (skipped until the firmware preset built
# them).
if(Python3_Interpreter_FOUND)
  add_test(NAME test_flash_cli
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_flash_cli.py
                   $<TARGET_FILE:cilium>)
  set_tests_properties(test_flash_cli PROPERTIES TIMEOUT 120 LABELS pty)
  if(CILIUM_FIRMWARE_BUILD_DIR)
    add_test(NAME test_flash_firmware
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_flash_cli.py
                     $<TARGET_FILE:cilium> --firmware ${CILIUM_FIRMWARE_BUILD_DIR})
    set_tests_properties(test_flash_firmware PROPERTIES TIMEOUT 60 LABELS "pty;firmware"
                         SKIP_RETURN_CODE 77)
  endif()
endif()

# The hand-off: the an500 application entered as the OpenCR bootloader enters it (a first stage
# in firmware/boards/handoff/), under QEMU; skipped until the firmware preset built the images.
find_program(QEMU_SYSTEM_ARM qemu-system-arm)
if(Python3_Interpreter_FOUND AND QEMU_SYSTEM_ARM AND CILIUM_FIRMWARE_BUILD_DIR)
  foreach(variant live masked)
    add_test(NAME test_handoff_${variant}
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_handoff.py
                     ${CILIUM_FIRMWARE_BUILD_DIR} ${variant})
    set_tests_properties(test_handoff_${variant} PROPERTIES TIMEOUT 40
                         LABELS "firmware;qemu" SKIP_RETURN_CODE 77)
  endforeach()
endif()

# The OpenCR's reset cause from RCC_CSR (the board code, compiled for the host).
cilium_add_test(test_opencr_reset SOURCES test_opencr_reset.c
                ${CILIUM_SOURCE_DIR}/firmware/boards/opencr/opencr_reset.c)
target_include_directories(test_opencr_reset PRIVATE ${CILIUM_SOURCE_DIR}/firmware/boards/opencr)

# The emulator's fuzz target: well-framed requests with arbitrary fields (see the file), the
# same build scheme as the decoder's.
set(boot_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus_boot)
if(CMAKE_C_COMPILER_ID STREQUAL "Clang" AND CILIUM_SANITIZE)
  set(boot_new_inputs ${CMAKE_CURRENT_BINARY_DIR}/fuzz_boot_new_inputs)
  file(MAKE_DIRECTORY ${boot_new_inputs})
  cilium_add_test(fuzz_ocr_boot SOURCES fuzz_ocr_boot.c ${ocr_sources}
    ${CILIUM_SOURCE_DIR}/sim/ocr_boot.c
    ARGS -max_total_time=15 -seed=1 -timeout=10 -print_final_stats=1 ${boot_new_inputs} ${boot_corpus}
    TIMEOUT 120 LABELS fuzz)
  target_compile_definitions(fuzz_ocr_boot PRIVATE CILIUM_LIBFUZZER)
  target_compile_options(fuzz_ocr_boot PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_ocr_boot PRIVATE -fsanitize=fuzzer)
else()
  cilium_add_test(fuzz_ocr_boot SOURCES fuzz_ocr_boot.c ${ocr_sources}
    ${CILIUM_SOURCE_DIR}/sim/ocr_boot.c ARGS ${boot_corpus})
endif()
target_include_directories(fuzz_ocr_boot PRIVATE ${CILIUM_SOURCE_DIR}/common ${CILIUM_SOURCE_DIR}/sim)

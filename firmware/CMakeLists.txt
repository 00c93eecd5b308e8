# firmware/: the bare-metal firmware, every board in one configuration (cross toolchain
# cmake/arm-none-eabi.cmake). Build:  cmake --preset firmware && cmake --build --preset firmware
# (or standalone: cmake -S firmware -B build/firmware --toolchain cmake/arm-none-eabi.cmake).
# Each board gives one image, fw_<board>.elf in the build folder; its size is printed and
# checked against the board's flash and RAM budget as a post-build step.
cmake_minimum_required(VERSION 3.25)
project(cilium_firmware VERSION 0.1.0 LANGUAGES C ASM)

if(NOT CMAKE_C_COMPILER_ID STREQUAL "GNU" OR NOT CMAKE_SYSTEM_PROCESSOR STREQUAL "arm")
  message(FATAL_ERROR "firmware/ needs the cross toolchain: --toolchain cmake/arm-none-eabi.cmake")
endif()

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE MinSizeRel CACHE STRING "Build type" FORCE)
endif()

get_filename_component(CILIUM_TOP ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)
set(FW_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(FW_WARNINGS -Wall -Wextra -Werror -Wshadow -Wvla -Wmissing-prototypes)
set(FW_FLAGS -Os -g -ffunction-sections -fdata-sections -fno-common)

# The common/ modules the firmware uses (docs/design.md section 2): every source of dxl, xl430,
# profile and bus (a module may span several files, e.g. dxl_decode.c), compiled per board
# with the board's core flags and -Wconversion, as in the host build. The filament model is
# not needed on the board.
set(FW_COMMON_MODULES dxl xl430 profile bus)
set(FW_COMMON_SOURCES "")
foreach(m IN LISTS FW_COMMON_MODULES)
  file(GLOB found CONFIGURE_DEPENDS ${CILIUM_TOP}/common/${m}.c ${CILIUM_TOP}/common/${m}_*.c)
  list(APPEND FW_COMMON_SOURCES ${found})
endforeach()

file(GLOB FW_APP_SOURCES CONFIGURE_DEPENDS ${FW_DIR}/app/*.c)
set(FW_STARTUP ${FW_DIR}/boards/common/startup.c)
# Board code every board shares: the receive rings and the board.h reads over them.
set(FW_BOARD_COMMON ${FW_DIR}/boards/common/board_rx.c)

# The application needs the whole bus layer; until common/bus.c is merged only the board
# self-tests are built.
if(EXISTS ${CILIUM_TOP}/common/bus.c)
  set(FW_APP ON)
else()
  set(FW_APP OFF)
  message(STATUS "firmware: common/bus.c not merged yet: building the board self-tests only")
endif()

# fw_image(ELF SOURCES... ARCH... LD DEFINES... FLASH_BUDGET RAM_BUDGET): one image.
function(fw_image elf)
  cmake_parse_arguments(B "" "LD;FLASH_BUDGET;RAM_BUDGET" "ARCH;SOURCES;DEFINES" ${ARGN})
  add_executable(${elf} ${FW_STARTUP} ${FW_BOARD_COMMON} ${B_SOURCES})
  set_target_properties(${elf} PROPERTIES SUFFIX ".elf"
                        RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  target_compile_options(${elf} PRIVATE ${B_ARCH} ${FW_FLAGS} ${FW_WARNINGS})
  target_compile_definitions(${elf} PRIVATE ${B_DEFINES} CILIUM_FW_VERSION="${PROJECT_VERSION}")
  target_include_directories(${elf} PRIVATE ${FW_DIR} ${FW_DIR}/boards ${FW_DIR}/app
                             ${CILIUM_TOP}/common)
  target_link_options(${elf} PRIVATE ${B_ARCH} -T ${B_LD} -L ${FW_DIR}/boards/common
                      -Wl,--gc-sections -Wl,-Map=${CMAKE_BINARY_DIR}/${elf}.map
                      -specs=nano.specs -specs=nosys.specs)
  target_link_libraries(${elf} PRIVATE m)
  set_target_properties(${elf} PROPERTIES LINK_DEPENDS
                        "${B_LD};${FW_DIR}/boards/common/sections.ld")
  add_custom_command(TARGET ${elf} POST_BUILD
    COMMAND ${CMAKE_COMMAND} -DSIZE=${CMAKE_SIZE} -DELF=$<TARGET_FILE:${elf}>
            -DFLASH_BUDGET=${B_FLASH_BUDGET} -DRAM_BUDGET=${B_RAM_BUDGET}
            -P ${FW_DIR}/size_check.cmake
    VERBATIM)
endfunction()

# fw_board(NAME ARCH flags... SOURCES board files... LD script FLASH_BUDGET RAM_BUDGET
#          [DEFINES d...]): fw_<name>.elf (the application) and fw_selftest_<name>.elf.
function(fw_board name)
  cmake_parse_arguments(B "" "LD;FLASH_BUDGET;RAM_BUDGET" "ARCH;SOURCES;DEFINES" ${ARGN})
  set(common_args ARCH ${B_ARCH} LD ${B_LD} DEFINES ${B_DEFINES}
      FLASH_BUDGET ${B_FLASH_BUDGET} RAM_BUDGET ${B_RAM_BUDGET})
  if(FW_APP)
    fw_image(fw_${name} SOURCES ${B_SOURCES} ${FW_APP_SOURCES} ${FW_COMMON_SOURCES}
             ${common_args})
    set_source_files_properties(${FW_COMMON_SOURCES} TARGET_DIRECTORY fw_${name}
                                PROPERTIES COMPILE_OPTIONS "-Wconversion;-ffreestanding")
  endif()
  fw_image(fw_selftest_${name} SOURCES ${B_SOURCES} ${FW_DIR}/boards/selftest/selftest.c
           ${common_args})
endfunction()

# Core flags (docs/firmware.md section 3.1): an500 has the same core, FPU and ABI as OpenCR.
set(ARCH_M7 -mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard)
set(ARCH_M3 -mcpu=cortex-m3 -mthumb -mfloat-abi=soft)
set(ARCH_M0P -mcpu=cortex-m0plus -mthumb -mfloat-abi=soft)

# Budgets: RAM includes the 8 KiB stack and the receive rings of fw_config.h.
fw_board(mps2_an500 ARCH ${ARCH_M7} DEFINES BOARD_MPS2_AN500
         SOURCES ${FW_DIR}/boards/mps2/mps2.c LD ${FW_DIR}/boards/mps2_an500/memory.ld
         FLASH_BUDGET 49152 RAM_BUDGET 24576)
fw_board(mps2_an385 ARCH ${ARCH_M3} DEFINES BOARD_MPS2_AN385
         SOURCES ${FW_DIR}/boards/mps2/mps2.c LD ${FW_DIR}/boards/mps2_an385/memory.ld
         FLASH_BUDGET 65536 RAM_BUDGET 24576)
# The same an385 image built for ARMv6-M (Cortex-M0+, the OpenRB-150's core): QEMU's an385
# runs it, which catches instructions and register accesses the smaller ISA lacks.
fw_board(mps2_an385_m0p ARCH ${ARCH_M0P} DEFINES BOARD_MPS2_AN385
         SOURCES ${FW_DIR}/boards/mps2/mps2.c LD ${FW_DIR}/boards/mps2_an385/memory.ld
         FLASH_BUDGET 65536 RAM_BUDGET 24576)
fw_board(opencr ARCH ${ARCH_M7} DEFINES BOARD_OPENCR
         SOURCES ${FW_DIR}/boards/opencr/opencr.c ${FW_DIR}/boards/opencr/opencr_reset.c
         LD ${FW_DIR}/boards/opencr/memory.ld
         FLASH_BUDGET 49152 RAM_BUDGET 24576)

# OpenCR: raw binary and the flash command (dfu-util from Debian; the ROBOTIS bootloader's
# DFU interface; application at 0x08040000). Cannot be run here: no board attached.
if(NOT FW_APP)
  return()
endif()
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/fw_opencr.bin
  COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:fw_opencr> ${CMAKE_BINARY_DIR}/fw_opencr.bin
  DEPENDS fw_opencr VERBATIM)
add_custom_target(opencr_bin ALL DEPENDS ${CMAKE_BINARY_DIR}/fw_opencr.bin)
find_program(DFU_UTIL dfu-util)
add_custom_target(flash-opencr
  COMMAND ${DFU_UTIL} -d 0483:df11 -a 0 -s 0x08040000:leave -D ${CMAKE_BINARY_DIR}/fw_opencr.bin
  DEPENDS opencr_bin USES_TERMINAL VERBATIM)

# The hand-off test (tests/flash/test_handoff.py): the an500 application linked at 0x40000 and
# a first stage at 0 that enters it as the OpenCR bootloader does (SysTick running,
# interrupts enabled, pending exceptions, VTOR set), in two variants: live (the application's
# handlers run before its reset handler) and masked (BASEPRI masks a pending SysTick).
fw_image(fw_handoff_app_mps2_an500 SOURCES ${FW_DIR}/boards/mps2/mps2.c ${FW_APP_SOURCES}
         ${FW_COMMON_SOURCES} ARCH ${ARCH_M7} LD ${FW_DIR}/boards/handoff/app.ld
         DEFINES BOARD_MPS2_AN500 FLASH_BUDGET 49152 RAM_BUDGET 24576)
set_source_files_properties(${FW_COMMON_SOURCES} TARGET_DIRECTORY fw_handoff_app_mps2_an500
                            PROPERTIES COMPILE_OPTIONS "-Wconversion;-ffreestanding")
foreach(variant live:1 masked:0)
  string(REPLACE ":" ";" pair ${variant})
  list(GET pair 0 name)
  list(GET pair 1 live)
  set(t fw_handoff_${name}_mps2_an500)
  add_executable(${t} ${FW_DIR}/boards/handoff/stage1.c)
  set_target_properties(${t} PROPERTIES SUFFIX ".elf" RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
                        LINK_DEPENDS "${FW_DIR}/boards/handoff/stage1.ld")
  target_compile_options(${t} PRIVATE ${ARCH_M7} ${FW_FLAGS} ${FW_WARNINGS})
  target_compile_definitions(${t} PRIVATE HANDOFF_LIVE=${live})
  target_include_directories(${t} PRIVATE ${FW_DIR}/boards/common)
  target_link_options(${t} PRIVATE ${ARCH_M7} -T ${FW_DIR}/boards/handoff/stage1.ld
                      -L ${FW_DIR}/boards/common -Wl,--gc-sections -nostartfiles
                      -specs=nano.specs -specs=nosys.specs)
endforeach()

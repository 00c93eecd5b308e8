# cilium: host build (common/ sim/ host/ tests/ tools/).
# The firmware is a separate configuration: firmware/CMakeLists.txt with
# cmake/arm-none-eabi.cmake (see CMakePresets.json, preset "firmware").
cmake_minimum_required(VERSION 3.25)
project(cilium VERSION 0.1.0 LANGUAGES C)

# The "firmware" preset configures firmware/ alone, with the cross toolchain.
if(CILIUM_FIRMWARE)
  add_subdirectory(firmware)
  return()
endif()

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(CILIUM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
set(CILIUM_FIRMWARE_BUILD_DIR "" CACHE PATH
    "Build folder of the firmware preset; enables the QEMU end-to-end tests when set")

# The project's warnings (docs/install.md). They are errors in the presets and in CI
# (CILIUM_WERROR=ON there); a packager's plain `cmake -B b && cmake --build b` warns only, so
# that a newer compiler's new warning does not break a distribution build.
option(CILIUM_WERROR "Treat compiler warnings as errors" OFF)
set(CILIUM_WARNINGS -Wall -Wextra -Wshadow -Wvla -Wmissing-prototypes)
if(CILIUM_WERROR)
  list(APPEND CILIUM_WARNINGS -Werror)
endif()
# common/ is also built for the firmware: it gets -Wconversion on top.
set(CILIUM_WARNINGS_COMMON ${CILIUM_WARNINGS} -Wconversion)

if(CILIUM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Dependencies: Debian's packages, found through their CMake config or pkg-config.
find_package(PkgConfig REQUIRED)
find_package(SUNDIALS 6 REQUIRED CONFIG)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)
pkg_check_modules(SERIALPORT REQUIRED IMPORTED_TARGET libserialport)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
# Dense linear algebra (the analytic Jacobian's LU, the Stokeslet model's resistance, the
# Floquet multipliers): LAPACKE over OpenBLAS; the Stokeslet pair sums with OpenMP.
pkg_check_modules(LAPACKE REQUIRED IMPORTED_TARGET lapacke openblas)
pkg_check_modules(BLAS REQUIRED IMPORTED_TARGET blas)
find_package(OpenMP REQUIRED COMPONENTS C)
find_package(Python3 COMPONENTS Interpreter)

# Where the tests find scenes and fixtures.
set(CILIUM_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(CiliumLibrary)

enable_testing()
add_subdirectory(common)
add_subdirectory(sim)
add_subdirectory(host)
add_subdirectory(tests)

# cmake --install: the tool, its man pages and bash completion, the scenes and the docs;
# cpack: a .deb (cmake/CiliumInstall.cmake, docs/install.md).
include(CiliumInstall)

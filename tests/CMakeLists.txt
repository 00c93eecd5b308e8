# tests/: one folder per area, each with its own CMakeLists.txt (picked up automatically).
# cilium_add_test(NAME SOURCES s.c... [LIBS lib...] [ARGS arg...] [LABELS l...] [TIMEOUT s])
function(cilium_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;ARGS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${CILIUM_WARNINGS})
  target_compile_definitions(${name} PRIVATE _POSIX_C_SOURCE=200809L
                             CILIUM_SOURCE_DIR="${CILIUM_SOURCE_DIR}")
  target_include_directories(${name} PRIVATE ${CILIUM_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} m)
  add_test(NAME ${name} COMMAND ${name} ${ARG_ARGS})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT} LABELS "${ARG_LABELS}")
endfunction()

# LeakSanitizer's options for the tests that run PLplot (under the asan preset; ignored
# elsewhere): tests/lsan.supp's suppressions, and no scan of thread-local storage (use_tls=0).
# With the TLS scan, LSan's tracer crashed now and then at exit (SIGSEGV inside
# ScanRangeForPointers on an address near zero, "LeakSanitizer has encountered a fatal error",
# abort): about 1 run in 5 of `cilium bench` on a loaded machine, after the run had done its
# work; with use_tls=0, none in 21. Not scanning TLS can only report more (what only TLS points
# to), never hide a leak; those reports are suppressed by name in tests/lsan.supp.
set(CILIUM_TEST_LSAN
    "LSAN_OPTIONS=suppressions=${CILIUM_SOURCE_DIR}/tests/lsan.supp:print_suppressions=0:use_tls=0")

# The tree is formatted as .clang-format says.
find_program(CLANG_FORMAT clang-format)
if(CLANG_FORMAT)
  add_test(NAME format COMMAND ${CILIUM_SOURCE_DIR}/tools/check-format.sh)
endif()

file(GLOB test_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS test_dirs)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

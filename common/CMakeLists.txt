# common/: freestanding C11 shared by the host and the firmware. Every .c here is part
# of the library; no I/O, no malloc, no globals (docs/design.md section 2).
cilium_folder_library(cilium_common ${CMAKE_CURRENT_SOURCE_DIR})
# -ffreestanding keeps the hosted library out of common/; -fbuiltin (which -ffreestanding turns
# off) lets the host compiler still treat the math functions as builtins, so sin and cos of
# one angle become one sincos (the N-link recursion's largest cost after the recursion itself).
target_compile_options(cilium_common PRIVATE ${CILIUM_WARNINGS_COMMON} -ffreestanding -fbuiltin)
target_link_libraries(cilium_common PUBLIC m)

# The host's contract_failed (common/contract.h): hosted (stdio, abort), so not part of the
# freestanding library; every host program that links cilium_common gets it. The firmware
# defines its own in its board layer.
add_library(cilium_contract_host STATIC ${CMAKE_CURRENT_SOURCE_DIR}/host/contract_host.c)
target_include_directories(cilium_contract_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(cilium_contract_host PRIVATE ${CILIUM_WARNINGS})
target_link_libraries(cilium_common PUBLIC cilium_contract_host)

# sim/: everything that simulates the rig (CVODE driver, events, observers, scenes, the
# beam solver, analysis, and servo_, the virtual XL430). Every .c here is part of the library.
cilium_folder_library(cilium_sim ${CMAKE_CURRENT_SOURCE_DIR})
if(cilium_sim_SCOPE STREQUAL "PUBLIC")
  target_compile_options(cilium_sim PRIVATE ${CILIUM_WARNINGS})
endif()
target_link_libraries(cilium_sim ${cilium_sim_SCOPE} cilium_common
  SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
  SUNDIALS::sunmatrixdense_shared SUNDIALS::sunmatrixband_shared
  SUNDIALS::sunlinsoldense_shared SUNDIALS::sunlinsolband_shared
  SUNDIALS::kinsol_shared SUNDIALS::sunlinsolspgmr_shared PkgConfig::LAPACKE
  PkgConfig::CJSON m)

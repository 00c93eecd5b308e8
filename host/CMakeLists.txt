# host/: the cilium tool. cilium.c holds main() and the subcommand table; every other .c
# here is part of cilium_host, which tests link against.
cilium_folder_library(cilium_host ${CMAKE_CURRENT_SOURCE_DIR} EXCLUDE cilium.c)
# host/drive/ (the drive session), host/transport/ (the byte transports and the servo's
# servers) and host/sweep/ (`cilium sweep`) are part of cilium_host too.
file(GLOB cilium_host_folders CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/drive/*.c
     ${CMAKE_CURRENT_SOURCE_DIR}/transport/*.c ${CMAKE_CURRENT_SOURCE_DIR}/sweep/*.c)
target_sources(cilium_host PRIVATE ${cilium_host_folders})
target_include_directories(cilium_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/drive
                           ${CMAKE_CURRENT_SOURCE_DIR}/transport ${CMAKE_CURRENT_SOURCE_DIR}/sweep)
if(cilium_host_SCOPE STREQUAL "PUBLIC")
  target_compile_options(cilium_host PRIVATE ${CILIUM_WARNINGS})
  target_compile_definitions(cilium_host PRIVATE _POSIX_C_SOURCE=200809L _DEFAULT_SOURCE)
endif()
target_link_libraries(cilium_host ${cilium_host_SCOPE} cilium_sim cilium_common
  PkgConfig::SERIALPORT PkgConfig::PLPLOT PkgConfig::CJSON m)
# libpng: the plots' PNGs, encoded from PLplot's memcairo raster (host/plot.c)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
target_link_libraries(cilium_host ${cilium_host_SCOPE} PkgConfig::PNG)
# giflib: the animation output (host/flow_anim.c)
pkg_check_modules(GIF REQUIRED IMPORTED_TARGET libgif)
target_link_libraries(cilium_host ${cilium_host_SCOPE} PkgConfig::GIF)

# host/flash/: `cilium flash` and the boards' virtual bootloaders (libelf reads ELF images).
pkg_check_modules(LIBELF REQUIRED IMPORTED_TARGET libelf)
file(GLOB flash_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/flash/*.c)
target_sources(cilium_host PRIVATE ${flash_sources})
target_include_directories(cilium_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/flash)
target_link_libraries(cilium_host PUBLIC PkgConfig::LIBELF)

# a build tree's cilium finds the source tree's scenes by name (an installed one its own)
set_source_files_properties(cmd_sim.c PROPERTIES
  COMPILE_DEFINITIONS "CILIUM_SCENES_DIR=\"${CILIUM_SOURCE_DIR}/scenes\"")

# host/bench/: `cilium bench`, its own library over cilium_host (nothing in cilium_host calls
# it; the cilium executable and tests/bench link it).
cilium_folder_library(cilium_bench ${CMAKE_CURRENT_SOURCE_DIR}/bench)
target_compile_options(cilium_bench PRIVATE ${CILIUM_WARNINGS})
target_compile_definitions(cilium_bench PRIVATE _POSIX_C_SOURCE=200809L _DEFAULT_SOURCE)
target_link_libraries(cilium_bench PUBLIC cilium_host)

include(CiliumVersion)

add_executable(cilium cilium.c)
target_compile_options(cilium PRIVATE ${CILIUM_WARNINGS})
target_compile_definitions(cilium PRIVATE _POSIX_C_SOURCE=200809L)
target_include_directories(cilium PRIVATE ${CILIUM_VERSION_DIR})
add_dependencies(cilium cilium_version_header)
target_link_libraries(cilium PRIVATE cilium_bench cilium_host)

# cilium sweep runs its points on OpenMP threads (gcc's libgomp, clang's libomp): only
# cmd_sweep.c is compiled with OpenMP. Without OpenMP the sweep runs its points one by one.
find_package(OpenMP COMPONENTS C)
if(OpenMP_C_FOUND)
  set_source_files_properties(sweep/cmd_sweep.c PROPERTIES COMPILE_OPTIONS "${OpenMP_C_FLAGS}")
  target_link_libraries(cilium_host PUBLIC OpenMP::OpenMP_C)
else()
  message(WARNING "OpenMP not found: cilium sweep runs its points serially")
endif()

# cilium-mpi: `mpirun -n K cilium-mpi sweep ...` (OpenMPI); a separate executable so that cilium
# itself never needs mpirun. Not built under the sanitizers (OpenMPI's own allocations).
find_package(MPI COMPONENTS C)
if(MPI_C_FOUND AND NOT CILIUM_SANITIZE)
  add_executable(cilium-mpi mpi/cilium_mpi.c)
  target_compile_options(cilium-mpi PRIVATE ${CILIUM_WARNINGS})
  target_compile_definitions(cilium-mpi PRIVATE _POSIX_C_SOURCE=200809L)
  target_link_libraries(cilium-mpi PRIVATE cilium_host MPI::MPI_C)
endif()

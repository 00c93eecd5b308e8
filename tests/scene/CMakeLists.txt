cilium_add_test(test_cmd_sim SOURCES test_cmd_sim.c LIBS cilium_host PkgConfig::CJSON)

# The scene loader's fuzz target (as tests/dxl's decoder target): libFuzzer under clang with
# the sanitizers (15 s from the seed corpus, new inputs in the build folder), else a replay of
# the corpus through a small main().
set(scene_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
if(CMAKE_C_COMPILER_ID STREQUAL "Clang" AND CILIUM_SANITIZE)
  set(scene_new_inputs ${CMAKE_CURRENT_BINARY_DIR}/fuzz_new_inputs)
  file(MAKE_DIRECTORY ${scene_new_inputs})
  cilium_add_test(fuzz_scene SOURCES fuzz_scene.c ${CILIUM_SOURCE_DIR}/sim/scene.c
    LIBS cilium_sim PkgConfig::CJSON
    ARGS -max_total_time=15 -seed=1 -timeout=10 -print_final_stats=1 ${scene_new_inputs} ${scene_corpus}
    TIMEOUT 120 LABELS fuzz)
  target_compile_definitions(fuzz_scene PRIVATE CILIUM_LIBFUZZER)
  target_compile_options(fuzz_scene PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_scene PRIVATE -fsanitize=fuzzer)
else()
  cilium_add_test(fuzz_scene SOURCES fuzz_scene.c LIBS cilium_sim PkgConfig::CJSON ARGS ${scene_corpus})
endif()
cilium_add_test(test_scene_beam_defaults SOURCES test_scene_beam_defaults.c LIBS cilium_sim
  PkgConfig::CJSON)
cilium_add_test(test_scene_hostile SOURCES test_scene_hostile.c LIBS cilium_sim PkgConfig::CJSON)
cilium_add_test(test_scene_schema SOURCES test_scene_schema.c LIBS cilium_sim PkgConfig::CJSON)
cilium_add_test(test_scene_drive SOURCES test_scene_drive.c LIBS cilium_sim PkgConfig::CJSON)

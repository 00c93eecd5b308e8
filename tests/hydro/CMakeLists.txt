cilium_add_test(test_hydro_kernels SOURCES test_hydro_kernels.c LIBS cilium_sim)
cilium_add_test(test_hydro_bodies SOURCES test_hydro_bodies.c LIBS cilium_sim)
cilium_add_test(test_hydro_fil SOURCES test_hydro_fil.c LIBS cilium_sim TIMEOUT 400)
cilium_add_test(test_hydro_scene SOURCES test_hydro_scene.c LIBS cilium_sim)

cilium_add_test(test_periodic_links SOURCES test_periodic_links.c LIBS cilium_sim TIMEOUT 300)

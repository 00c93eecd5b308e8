cilium_add_test(test_fil_law SOURCES test_fil_law.c LIBS cilium_common)
cilium_add_test(test_contract SOURCES test_contract.c LIBS cilium_common)

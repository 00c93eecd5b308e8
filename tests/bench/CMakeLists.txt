# The benchmark's machinery (not its timings): a tiny suite runs to completion, writes JSON
# that parses, and reuses its cached references on a second run.
cilium_add_test(test_bench_smoke SOURCES test_bench_smoke.c LIBS cilium_bench PkgConfig::CJSON
  TIMEOUT 240)
set_tests_properties(test_bench_smoke PROPERTIES ENVIRONMENT
                     "${CILIUM_TEST_LSAN}")

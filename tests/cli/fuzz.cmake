# Fuzzing (docs/fuzzing.md). Included by tests/CMakeLists.txt.
# fuzz_cli: a few hundred mutated hhcsim command lines (tests/scripts/fuzz_cli.py, /usr/bin/python3):
# exit 2 with a message naming the option/value/file, or 0 for the valid ones; no signal, no timeout,
# nothing written at --csv/--out on failure. About 6 s on 2 cores.
find_program(HHC_FUZZ_PYTHON3 NAMES python3 HINTS /usr/bin NO_DEFAULT_PATH)
if(NOT HHC_FUZZ_PYTHON3)
  find_program(HHC_FUZZ_PYTHON3 python3)
endif()
if(TARGET hhcsim AND HHC_FUZZ_PYTHON3)
  add_test(NAME fuzz_cli COMMAND ${HHC_FUZZ_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/fuzz_cli.py
    $<TARGET_FILE:hhcsim> ${PROJECT_SOURCE_DIR}/cases ${CMAKE_CURRENT_BINARY_DIR}/fuzz_cli --count 400)
  set_tests_properties(fuzz_cli PROPERTIES LABELS "cli;fuzz" TIMEOUT 120)
  add_test(NAME fuzz_cli_long COMMAND ${HHC_FUZZ_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/fuzz_cli.py
    $<TARGET_FILE:hhcsim> ${PROJECT_SOURCE_DIR}/cases ${CMAKE_CURRENT_BINARY_DIR}/fuzz_cli_long --count 3000 --seed 7)
  set_tests_properties(fuzz_cli_long PROPERTIES LABELS "long;fuzz" TIMEOUT 900)
endif()
# The case fuzzer (tests/test_fuzz_case.cpp) runs 20000 mutations in the default suite (gtest, label
# "unit"); this is the long run: 60000 mutations of another seed, every accepted case tuned.
if(TARGET test_fuzz_case)
  add_test(NAME fuzz_case_long COMMAND test_fuzz_case --gtest_filter=FuzzCase.MutatedCasesLoadCleanlyOrNameTheKey)
  set_tests_properties(fuzz_case_long PROPERTIES LABELS "long;fuzz" TIMEOUT 3600
    ENVIRONMENT "HHC_FUZZ_ITERATIONS=60000;HHC_FUZZ_SEED=11")
endif()

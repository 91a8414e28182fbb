# Fuzzing (docs/fuzzing.md). Included by tests/CMakeLists.txt.
# fuzz_cli: a few hundred mutated hhcsim command lines (tests/scripts/fuzz_cli.py, /usr/bin/python3):
# exit 2 with a message naming the option/value/file, or 0 for the valid ones; no signal, no timeout,
# nothing written at --csv/--out on failure. About 6 s on 2 cores.
find_program(HHC_FUZZ_PYTHON3 NAMES python3 HINTS /usr/bin NO_DEFAULT_PATH)
if(NOT HHC_FUZZ_PYTHON3)
  find_program(HHC_FUZZ_PYTHON3 python3)
endif()
# Under the sanitizers (-DHHC_SANITIZE=ON, scripts/sanitize.sh) every exec'ed tool runs 10-40 times
# slower: the default fuzzers there take a quarter of the lines (same generator and seed), so that the
# sanitizer stage stays within CI's budget (docs/robustness.md, section Sanitizers).
if(HHC_SANITIZE)
  set(HHC_FUZZ_CLI_COUNT 100)
  set(HHC_FUZZ_TOOLS_COUNT 75)
else()
  set(HHC_FUZZ_CLI_COUNT 400)
  set(HHC_FUZZ_TOOLS_COUNT 300)
endif()
if(TARGET hhcsim AND HHC_FUZZ_PYTHON3)
  add_test(NAME fuzz_cli COMMAND ${HHC_FUZZ_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/fuzz_cli.py
    $<TARGET_FILE:hhcsim> ${PROJECT_SOURCE_DIR}/cases ${CMAKE_CURRENT_BINARY_DIR}/fuzz_cli --count ${HHC_FUZZ_CLI_COUNT})
  set_tests_properties(fuzz_cli PROPERTIES LABELS "cli;fuzz" TIMEOUT 600)
  add_test(NAME fuzz_cli_long COMMAND ${HHC_FUZZ_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/fuzz_cli.py
    $<TARGET_FILE:hhcsim> ${PROJECT_SOURCE_DIR}/cases ${CMAKE_CURRENT_BINARY_DIR}/fuzz_cli_long --count 10000 --seed 7)
  set_tests_properties(fuzz_cli_long PROPERTIES LABELS "long;fuzz" TIMEOUT 900)
endif()
# The case fuzzer (tests/test_fuzz_case.cpp) runs 20000 mutations in the default suite (gtest, label
# "unit"); this is the long run: 60000 mutations of another seed, every accepted case tuned.
if(TARGET test_fuzz_case)
  add_test(NAME fuzz_case_long COMMAND test_fuzz_case --gtest_filter=FuzzCase.MutatedCasesLoadCleanlyOrNameTheKey)
  set_tests_properties(fuzz_case_long PROPERTIES LABELS "long;fuzz" TIMEOUT 3600
    ENVIRONMENT "HHC_FUZZ_ITERATIONS=60000;HHC_FUZZ_SEED=11")
endif()
# hhc-verify and hhc-derive command lines and eval input files (tests/scripts/fuzz_tools.py): exec
# with an argument vector, exit 0 or 2 as documented, the message naming the option/kernel/file/key.
# Default: 300 lines (no derivation; about 5 s in Release). Long: 20,000 lines on 2 workers with 4
# full derivations into fresh folders (each then --check'ed).
if(TARGET hhc-verify AND TARGET hhc-derive AND HHC_FUZZ_PYTHON3)
  add_test(NAME fuzz_tools COMMAND ${HHC_FUZZ_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/fuzz_tools.py
    ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/fuzz_tools --count ${HHC_FUZZ_TOOLS_COUNT})
  set_tests_properties(fuzz_tools PROPERTIES LABELS "cli;fuzz" TIMEOUT 600)
  add_test(NAME fuzz_tools_long COMMAND ${HHC_FUZZ_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/fuzz_tools.py
    ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/fuzz_tools_long --count 20000
    --seed 7 --jobs 2 --derive-runs 4)
  set_tests_properties(fuzz_tools_long PROPERTIES LABELS "long;fuzz" TIMEOUT 3600)
endif()
# The eval JSON reader in-process (tests/test_verify_eval_fuzz.cpp): 10,000 inputs in the default suite
# (gtest, label "unit"); the long run 100,000 of another seed.
if(TARGET test_verify_eval_fuzz)
  add_test(NAME fuzz_eval_long COMMAND test_verify_eval_fuzz --gtest_filter=FuzzEval.MutatedJsonIsEvaluatedOrRefusedNamingTheKey)
  set_tests_properties(fuzz_eval_long PROPERTIES LABELS "long;fuzz" TIMEOUT 3600
    ENVIRONMENT "HHC_FUZZ_ITERATIONS=100000;HHC_FUZZ_SEED=11")
endif()

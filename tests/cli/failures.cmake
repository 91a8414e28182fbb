# Solver failures seen by the user (docs/robustness.md, "Solver failures"): exit 3, converged false,
# diagnostics and a message, never a result printed as if converged; a converged but unstable periodic
# solution is flagged (stable: false). Bit-identical JSON across runs and environments.
if(TARGET hhcsim)
  add_test(NAME failures_cli COMMAND ${CMAKE_COMMAND} -DHHCSIM=$<TARGET_FILE:hhcsim>
    -DCASES=${PROJECT_SOURCE_DIR}/cases -DWORK=${CMAKE_CURRENT_BINARY_DIR}/failures_cli
    -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/failures_cli.cmake)
  set_tests_properties(failures_cli PROPERTIES LABELS "cli;failures" TIMEOUT 300)
  add_test(NAME bit_identical COMMAND ${CMAKE_COMMAND} -DHHCSIM=$<TARGET_FILE:hhcsim>
    -DCASE=${PROJECT_SOURCE_DIR}/cases/soft_inplane.toml -DWORK=${CMAKE_CURRENT_BINARY_DIR}/bit_identical
    -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/bit_identical.cmake)
  set_tests_properties(bit_identical PROPERTIES LABELS "cli;determinism" TIMEOUT 300)
endif()

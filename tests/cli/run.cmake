# Command-line test of hhcsim run (the report's studies of one rotor, --quick: mu 0.3, quasisteady).
if(TARGET hhcsim)
  add_test(NAME run_cli COMMAND ${CMAKE_COMMAND} -DHHCSIM=$<TARGET_FILE:hhcsim>
    -DCASE=${PROJECT_SOURCE_DIR}/cases/soft_inplane.toml -DWORK=${CMAKE_CURRENT_BINARY_DIR}/run_cli
    -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/run_cli.cmake)
  # Timeout: hhcsim run --quick costs 13 s CPU (measured, with the trim on the reported model and the
  # figures); 600 s allows for a machine shared by several builds (120 s timed out at 2.2 min wall).
  set_tests_properties(run_cli PROPERTIES LABELS "cli" TIMEOUT 600)
endif()

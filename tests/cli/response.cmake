# Command-line tests of hhcsim hover / response (issue: periodic response).
if(TARGET hhcsim)
  add_test(NAME response_cli COMMAND ${CMAKE_COMMAND} -DHHCSIM=$<TARGET_FILE:hhcsim>
    -DCASE=${PROJECT_SOURCE_DIR}/cases/soft_inplane.toml -DWORK=${CMAKE_CURRENT_BINARY_DIR}/response_cli
    -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/response_cli.cmake)
  set_tests_properties(response_cli PROPERTIES LABELS "response")
endif()
# solver_choice: --solver harmonic-balance is the solver of the full trim too (hhcsim response, hhcsim
# run), not only of the reported response (tests/scripts/solver_choice.py; ~4 s CPU in Release).
find_program(HHC_SOLVER_PYTHON3 NAMES python3 HINTS /usr/bin NO_DEFAULT_PATH)
if(TARGET hhcsim AND HHC_SOLVER_PYTHON3)
  add_test(NAME solver_choice COMMAND ${HHC_SOLVER_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/solver_choice.py
    $<TARGET_FILE:hhcsim> ${PROJECT_SOURCE_DIR}/cases/soft_inplane.toml
    ${PROJECT_SOURCE_DIR}/tests/golden/soft_inplane/run_quick/summary.json ${CMAKE_CURRENT_BINARY_DIR}/solver_choice)
  set_tests_properties(solver_choice PROPERTIES LABELS "response;cli" TIMEOUT 600)
endif()

# Command-line test of hhcsim run (the report's studies of one rotor, --quick: mu 0.3, quasisteady).
if(TARGET hhcsim)
  add_test(NAME run_cli COMMAND ${CMAKE_COMMAND} -DHHCSIM=$<TARGET_FILE:hhcsim>
    -DCASE=${PROJECT_SOURCE_DIR}/cases/soft_inplane.toml -DWORK=${CMAKE_CURRENT_BINARY_DIR}/run_cli
    -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/run_cli.cmake)
  # Timeout: hhcsim run --quick costs 13 s CPU (measured, with the trim on the reported model and the
  # figures); 600 s allows for a machine shared by several builds (120 s timed out at 2.2 min wall).
  set_tests_properties(run_cli PROPERTIES LABELS "cli" TIMEOUT 600)
endif()
# run_jobs_identical: hhcsim run --jobs 2 writes the files and stdout of --jobs 1 byte for byte (the
# timings masked), whole progress lines on stderr; the comparison's own negative controls (swapped
# rows, a changed digit) must be reported (tests/scripts/run_jobs_identical.py). Two plans, 4 runs:
# ~27 s CPU in Release; under the sanitizers only the sweep plan (its HHC and open-loop trims are
# tasks of their own; the quick plan reads them from the trim study).
find_program(HHC_RUN_PYTHON3 NAMES python3 HINTS /usr/bin NO_DEFAULT_PATH)
if(TARGET hhcsim AND HHC_RUN_PYTHON3)
  if(HHC_SANITIZE)
    set(HHC_RUN_JOBS_PLANS sweep)
  else()
    set(HHC_RUN_JOBS_PLANS quick sweep)
  endif()
  add_test(NAME run_jobs_identical COMMAND ${HHC_RUN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/run_jobs_identical.py
    $<TARGET_FILE:hhcsim> ${PROJECT_SOURCE_DIR}/cases/soft_inplane.toml ${CMAKE_CURRENT_BINARY_DIR}/run_jobs_identical
    ${HHC_RUN_JOBS_PLANS})
  set_tests_properties(run_jobs_identical PROPERTIES LABELS "cli" TIMEOUT 900)
endif()

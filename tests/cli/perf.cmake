# Test of scripts/perf_report.py (the document writer of scripts/perf.sh): render docs/performance.md
# from a small recorded benchmark file (tests/data/perf_fixture.json, a subset of a real perf.sh run)
# and check that every section, every target with a verdict and every benchmark is there,
# and that bad input exits 2 naming the key. Not a timing assertion: no number is checked.
#
# Included by tests/CMakeLists.txt (registers the test) and run by ctest in script mode (-P).
if(NOT CMAKE_SCRIPT_MODE_FILE)
  find_program(HHC_PERF_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT HHC_PERF_PYTHON)
    find_program(HHC_PERF_PYTHON NAMES python3)
  endif()
  if(HHC_PERF_PYTHON)
    add_test(NAME perf_report COMMAND ${CMAKE_COMMAND} -DPYTHON=${HHC_PERF_PYTHON}
      -DSCRIPT=${PROJECT_SOURCE_DIR}/scripts/perf_report.py -DFIXTURE=${PROJECT_SOURCE_DIR}/tests/data/perf_fixture.json
      -DWORK=${CMAKE_CURRENT_BINARY_DIR}/perf_report -P ${CMAKE_CURRENT_LIST_FILE})
    set_tests_properties(perf_report PROPERTIES LABELS "cli" TIMEOUT 60)
  endif()
  return()
endif()

file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
set(doc ${WORK}/performance.md)

execute_process(COMMAND ${PYTHON} ${SCRIPT} render ${FIXTURE} -o ${doc}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "perf_report.py render failed (${rc}):\n${out}\n${err}")
endif()
file(READ ${doc} text)

# Every section, in order.
set(pos -1)
foreach(h "# Performance" "## Machine and build" "## Targets" "## Kernels" "## Response and Floquet"
          "## Trim" "## HHC: transfer matrix + five closed-loop iterations" "## Whole report and code generation"
          "## Studies on several cores" "## Notes")
  string(FIND "${text}" "\n${h}\n" at)
  if(h STREQUAL "# Performance")
    string(FIND "${text}" "${h}\n" at)
  endif()
  if(at EQUAL -1)
    message(FATAL_ERROR "performance.md: missing section '${h}'")
  endif()
  if(NOT at GREATER pos)
    message(FATAL_ERROR "performance.md: section '${h}' out of order")
  endif()
  set(pos ${at})
endforeach()

# The machine, compiler and load of the recorded run.
foreach(s "| CPU | Intel(R) Xeon(R) Processor" "| compiler | c++ (Debian 12.2.0" "| build type | Release"
          "| load average (1, 5, 15 min) |" "| repetitions | 3 of each")
  string(FIND "${text}" "${s}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "performance.md: missing '${s}'")
  endif()
endforeach()

# Each target has a row with a verdict.
foreach(t "derive + emit all kernels < 60 s" "clean build of the whole project < 10 min"
          "analytic Jacobian of a load kernel > 5x faster" "response + Floquet (6 modes, 5 harmonics"
          "same with `--jacobian fd`: analytic at least 3x" "full propulsive trim < 1 s"
          "transfer matrix + 5 closed-loop HHC iterations < 3 s" "every study of the report")
  string(FIND "${text}" "${t}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "performance.md: target '${t}' missing")
  endif()
endforeach()
string(REPLACE ";" "," flat "${text}")  # a CMake list splits at ";"
string(REGEX MATCHALL "\\| (\\*\\*met\\*\\*|\\*\\*not met\\*\\*|not measured)[^|\n]* \\|\n" verdicts "${flat}")
list(LENGTH verdicts n)
if(NOT n EQUAL 8)
  message(FATAL_ERROR "performance.md: ${n} target verdicts, expected 8")
endif()
# The recorded run has a case that exits 3 (oh6a): the whole-report target names it.
string(FIND "${text}" "**not met** within 5 min, but oh6a exits 3 (not converged:" at)
if(at EQUAL -1)
  message(FATAL_ERROR "performance.md: the whole-report verdict does not name the case that did not converge")
endif()

# Every benchmark of the fixture and the side-by-side ratios are rendered, none as missing.
foreach(s "| aero_unsteady |" "| aero_unsteady_ordered_report |" "| aero_unsteady | 5.32 |"
          "| response + Floquet, `--jacobian fd` |" "B(psi) not tabulated" "| hub loads of the converged response |"
          "| full trim, mu = 0.3, quasisteady |" "| full trim, mu = 0.3, unsteady |" "| case setup"
          "| quasisteady | increments |" "| quasisteady | exact |" "| unsteady | increments |" "| unsteady | exact |"
          "total: exact / increments" "`hhc-derive --out" "`hhcsim run cases/soft_inplane.toml"
          "## Studies on several cores" "| soft_inplane | quick | 5.6 s | 4.91 s | 1.14x |"
          "| soft_inplane | default | 57.8 s | 30.9 s | 1.87x |" "| every case, default plan (sum of 1) |")
  string(FIND "${text}" "${s}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "performance.md: missing '${s}'")
  endif()
endforeach()
foreach(s "not run" "error:" "n/a" "not compared" "DIFFERS" "`studies ")
  string(FIND "${text}" "${s}" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "performance.md: '${s}' for a benchmark the fixture has")
  endif()
endforeach()

# Bad input: exit 2, the message naming the file and the key.
file(WRITE ${WORK}/bad.json "{\"schema\": \"hhc-perf/1\", \"benchmarks\": {}, \"commands\": []}\n")
execute_process(COMMAND ${PYTHON} ${SCRIPT} render ${WORK}/bad.json -o ${WORK}/bad.md
  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 2 OR NOT err MATCHES "bad.json: missing key 'context'")
  message(FATAL_ERROR "bad input: expected exit 2 naming 'context', got ${rc}: ${err}")
endif()
execute_process(COMMAND ${PYTHON} ${SCRIPT} render ${WORK}/absent.json -o ${WORK}/bad.md
  RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_QUIET)
if(NOT rc EQUAL 2 OR NOT err MATCHES "absent.json: cannot read")
  message(FATAL_ERROR "missing input: expected exit 2 naming the file, got ${rc}: ${err}")
endif()
if(EXISTS ${WORK}/bad.md)
  message(FATAL_ERROR "bad input still wrote a document")
endif()
message(STATUS "perf_report: ${n} targets, every section present")

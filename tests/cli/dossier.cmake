# The validation dossier (scripts/dossier.py -> docs/validation.md): included by tests/CMakeLists.txt
# to add the tests, and run with -P as the test itself (one self-contained file).
#   dossier_quick (default suite): --quick subset into the build tree; exit 0, every placeholder
#     filled, the skipped studies marked, the quick figures written; bad --bin exits 2.
#   dossier_full (label "long"): the full dossier into the build tree (a few minutes on 2 cores);
#     exit 0, every placeholder filled, nothing marked as skipped, no failed run.
# Neither writes into docs/: regenerate the committed dossier with
#   /usr/bin/python3 scripts/dossier.py --bin build/bin --out docs
if(NOT CMAKE_SCRIPT_MODE_FILE)
  set(hhc_dossier_python FALSE)
  if(EXISTS /usr/bin/python3)
    execute_process(COMMAND /usr/bin/python3 -c "import matplotlib, numpy" RESULT_VARIABLE hhc_mpl_rc
      OUTPUT_QUIET ERROR_QUIET)
    if(hhc_mpl_rc EQUAL 0)
      set(hhc_dossier_python TRUE)
    endif()
  endif()
  if(NOT hhc_dossier_python)
    message(STATUS "dossier tests not added: /usr/bin/python3 without matplotlib")
  endif()
  if(TARGET hhcsim AND TARGET hhc-verify AND hhc_dossier_python)
    foreach(kind quick full)
      add_test(NAME dossier_${kind} COMMAND ${CMAKE_COMMAND} -DKIND=${kind} -DBIN=$<TARGET_FILE_DIR:hhcsim>
        -DSRC=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_CURRENT_BINARY_DIR}/dossier_${kind}
        -P ${CMAKE_CURRENT_LIST_FILE})
    endforeach()
    set_tests_properties(dossier_quick PROPERTIES LABELS "cli" TIMEOUT 300)
    set_tests_properties(dossier_full PROPERTIES LABELS "long" TIMEOUT 1800)
  endif()
  return()
endif()

# ---- test body (cmake -P) ----
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
set(args /usr/bin/python3 ${SRC}/scripts/dossier.py --bin ${BIN} --out ${WORK}/out --work ${WORK}/work)
if(KIND STREQUAL "quick")
  list(APPEND args --quick)
endif()
execute_process(COMMAND ${args} WORKING_DIRECTORY ${SRC} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "dossier.py ${KIND}: exit ${rc}\n${err}")
endif()
set(md ${WORK}/out/validation.md)
if(NOT EXISTS ${md})
  message(FATAL_ERROR "dossier.py ${KIND}: ${md} not written")
endif()
file(READ ${md} text)
if(text MATCHES "{{")
  string(REGEX MATCH "{{[^}]*}}" first "${text}")
  message(FATAL_ERROR "dossier.py ${KIND}: unfilled placeholder ${first} in ${md}")
endif()
if(text MATCHES "FAILED")
  message(FATAL_ERROR "dossier.py ${KIND}: a check or run is reported FAILED in ${md}")
endif()
# the transfer matrices are run in both modes: a row of six signed numbers must be there
if(NOT text MATCHES "\n    [+-]0\\.[0-9]+ [+-]0\\.[0-9]+ [+-]0\\.[0-9]+ [+-]0\\.[0-9]+ [+-]0\\.[0-9]+ [+-]0\\.[0-9]+\n")
  message(FATAL_ERROR "dossier.py ${KIND}: no transfer-matrix row in ${md}")
endif()
if(NOT EXISTS ${WORK}/out/figures/dossier/ch8_transfer_blocks.png)
  message(FATAL_ERROR "dossier.py ${KIND}: figure ch8_transfer_blocks.png not written")
endif()
if(KIND STREQUAL "quick")
  if(NOT text MATCHES "not run: --quick")
    message(FATAL_ERROR "dossier.py quick: the skipped studies are not marked")
  endif()
  # bad input: a --bin without the tools exits 2 and names the option
  execute_process(COMMAND /usr/bin/python3 ${SRC}/scripts/dossier.py --bin ${WORK}/nonexistent --out ${WORK}/bad
    WORKING_DIRECTORY ${SRC} RESULT_VARIABLE rc2 ERROR_VARIABLE err2)
  if(NOT rc2 EQUAL 2 OR NOT err2 MATCHES "--bin")
    message(FATAL_ERROR "dossier.py with a bad --bin: exit ${rc2} (expected 2), message: ${err2}")
  endif()
else()
  if(text MATCHES "not run: --quick")
    message(FATAL_ERROR "dossier.py full: a study is marked as skipped")
  endif()
  if(NOT text MATCHES "Runs: [0-9]+; failed: none; incomplete groups: none")
    message(FATAL_ERROR "dossier.py full: failed runs or incomplete groups (see the Runs line of ${md})")
  endif()
  foreach(fig ch7_2_typical_section_stability ch7_stability_qs_vs_unsteady ch7_hubloads_qs_vs_unsteady
      ch7_trim_flap_vs_full ch8_phase_sweeps ch8_linearity ch9_closed_loop_histories ch10_histories
      ch11_oh6a_phase ch11_oh6a_closed_loop ext_theodorsen)
    if(NOT EXISTS ${WORK}/out/figures/dossier/${fig}.png)
      message(FATAL_ERROR "dossier.py full: figure ${fig}.png not written")
    endif()
  endforeach()
endif()
message(STATUS "dossier ${KIND}: ok")

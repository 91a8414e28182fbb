# hhc-verify formulations (docs/ordering.md "End to end"): the guard for model changes.
#   verify_formulations_quick (default suite): soft-in-plane rotor, mu 0.3, quasisteady, implicit /
#     ordered / ordered-report, compared with the recorded differences of
#     verify/formulations/soft_inplane_quick.json (tests/scripts/formulations_quick.py).
#   run_formulations (default suite): hhcsim run --quick --formulations ordered (see below).
#   verify_formulations_long (label "long"): the side-by-side study of docs/ordering.md for the
#     soft-in-plane and hingeless_offset5 rotors, both aerodynamic models, mu 0.1-0.4, into the build
#     tree (scripts/formulations_study.py; a point that does not converge is listed, not an error).
if(TARGET hhc-verify AND TARGET hhcsim AND EXISTS /usr/bin/python3)
  add_test(NAME verify_formulations_quick COMMAND /usr/bin/python3
    ${PROJECT_SOURCE_DIR}/tests/scripts/formulations_quick.py $<TARGET_FILE:hhc-verify> ${PROJECT_SOURCE_DIR} $<TARGET_FILE:hhcsim>)
  set_tests_properties(verify_formulations_quick PROPERTIES LABELS "verify" TIMEOUT 1200)
  # The restore kernels (docs/ordering.md 6.5) end to end: ordered+cg = ordered (x_I = 0), ordered+all near implicit.
  add_test(NAME verify_formulations_restore COMMAND /usr/bin/python3
    ${PROJECT_SOURCE_DIR}/tests/scripts/formulations_restore.py $<TARGET_FILE:hhc-verify> ${PROJECT_SOURCE_DIR})
  set_tests_properties(verify_formulations_restore PROPERTIES LABELS "verify" TIMEOUT 1200)
  # hhcsim run --formulations: the run's own files byte-identical to the golden run_quick, the
  # comparison equal to hhc-verify formulations' (shared code; tests/scripts/run_formulations.py).
  add_test(NAME run_formulations COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/scripts/run_formulations.py
    $<TARGET_FILE:hhcsim> $<TARGET_FILE:hhc-verify> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(run_formulations PROPERTIES LABELS "cli" TIMEOUT 600)
  add_test(NAME verify_formulations_long COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/formulations_study.py
    --bin $<TARGET_FILE_DIR:hhc-verify> --out ${CMAKE_CURRENT_BINARY_DIR}/formulations_long --no-plots)
  set_tests_properties(verify_formulations_long PROPERTIES LABELS "long" TIMEOUT 7200)
  # The full trim's continuation in mu (docs/trim.md): aero-ordered-report, quasisteady, mu 0.4.
  add_test(NAME trim_continuation COMMAND ${CMAKE_COMMAND} -DVERIFY=$<TARGET_FILE:hhc-verify>
    -DCASE=${PROJECT_SOURCE_DIR}/cases/soft_inplane.toml -P ${PROJECT_SOURCE_DIR}/tests/scripts/trim_continuation.cmake)
  set_tests_properties(trim_continuation PROPERTIES LABELS "verify" TIMEOUT 1200)
endif()
# The report's ordered loads at mu 0.4: trimmed from momentum theory (docs/ordering.md 6.4).
if(TARGET hhcsim)
  add_test(NAME trim_ordered_report_mu04 COMMAND ${CMAKE_COMMAND} -DHHCSIM=$<TARGET_FILE:hhcsim>
    -DCASE=${PROJECT_SOURCE_DIR}/cases/soft_inplane.toml -P ${PROJECT_SOURCE_DIR}/tests/scripts/trim_ordered_report_mu04.cmake)
  set_tests_properties(trim_ordered_report_mu04 PROPERTIES LABELS "response" TIMEOUT 900)
endif()

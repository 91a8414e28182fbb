# Command-line tests of hhc-derive and hhc-verify (issue: toolchain). Included by tests/CMakeLists.txt.
if(TARGET hhc-derive)
  # generated/ is current: fails with a diff and the update command when derive/ or templates/ changed.
  add_test(NAME derive_check COMMAND hhc-derive --check)
  set_tests_properties(derive_check PROPERTIES LABELS "derive")
  # Two regenerations give identical bytes (and are identical to the committed generated/).
  add_test(NAME derive_deterministic COMMAND ${CMAKE_COMMAND} -DDERIVE=$<TARGET_FILE:hhc-derive>
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/derive_det -DREF=${PROJECT_SOURCE_DIR}/generated
    -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/derive_deterministic.cmake)
  set_tests_properties(derive_deterministic PROPERTIES LABELS "derive")
  # Bad input: exit 2 and the output directory untouched.
  add_test(NAME derive_bad_input COMMAND ${CMAKE_COMMAND} -DDERIVE=$<TARGET_FILE:hhc-derive>
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/derive_bad -DREF=${PROJECT_SOURCE_DIR}/generated
    -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/derive_bad_input.cmake)
  set_tests_properties(derive_bad_input PROPERTIES LABELS "derive")
endif()
if(TARGET hhc-verify)
  add_test(NAME verify_jacobians COMMAND hhc-verify jacobians --samples 2000)
  add_test(NAME verify_consistency COMMAND hhc-verify consistency)
  add_test(NAME verify_velocities COMMAND hhc-verify velocities)
  set_tests_properties(verify_jacobians verify_consistency verify_velocities PROPERTIES LABELS "verify")
  add_test(NAME verify_bad_input COMMAND ${CMAKE_COMMAND} -DVERIFY=$<TARGET_FILE:hhc-verify>
    -DCASES=${PROJECT_SOURCE_DIR}/cases -DWORK=${CMAKE_CURRENT_BINARY_DIR}/verify_bad -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/verify_bad_input.cmake)
  set_tests_properties(verify_bad_input PROPERTIES LABELS "verify")
endif()

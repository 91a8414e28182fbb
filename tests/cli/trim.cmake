# The trim-residual sweep over the six cases at every mu of `hhcsim run` (issue 14): slow, label long.
if(TARGET test_trim_reported)
  add_test(NAME trim_reported_all_cases COMMAND test_trim_reported --gtest_filter=TrimReported.AllCasesAllMuLong)
  set_tests_properties(trim_reported_all_cases PROPERTIES LABELS "long" ENVIRONMENT "HHC_LONG_TESTS=1" TIMEOUT 3600)
endif()
# The Newton trim with the harmonic-balance sensitivity from the command line (issue 15, item 2).
if(TARGET hhcsim)
  add_test(NAME trim_newton_hb_cli COMMAND ${CMAKE_COMMAND} -DHHCSIM=$<TARGET_FILE:hhcsim>
    -DCASE=${PROJECT_SOURCE_DIR}/cases/soft_inplane.toml -DWORK=${CMAKE_CURRENT_BINARY_DIR}/trim_newton_hb_cli
    -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/trim_newton_hb_cli.cmake)
  set_tests_properties(trim_newton_hb_cli PROPERTIES LABELS "trim")
endif()
if(TARGET test_trim_newton_hb)
  add_test(NAME trim_newton_hb_all_cases COMMAND test_trim_newton_hb --gtest_filter=NewtonHbTrim.AllCasesAllMuLong)
  set_tests_properties(trim_newton_hb_all_cases PROPERTIES LABELS "long" ENVIRONMENT "HHC_LONG_TESTS=1" TIMEOUT 1200)
endif()

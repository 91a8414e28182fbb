# The trim-residual sweep over the six cases at every mu of `hhcsim run` (issue 14): slow, label long.
if(TARGET test_trim_reported)
  add_test(NAME trim_reported_all_cases COMMAND test_trim_reported --gtest_filter=TrimReported.AllCasesAllMuLong)
  set_tests_properties(trim_reported_all_cases PROPERTIES LABELS "long" ENVIRONMENT "HHC_LONG_TESTS=1" TIMEOUT 3600)
endif()

# One analysis pipeline: modes and blade models are assembled only by hhc::analysis::RotorAnalysis
# (scripts/check_pipeline.py holds the short, justified allow-list; docs/architecture.md).
find_program(HHC_DOC_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(HHC_DOC_PYTHON NAMES python3)
if(HHC_DOC_PYTHON)
  add_test(NAME pipeline_guard COMMAND ${HHC_DOC_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/check_pipeline.py
    ${PROJECT_SOURCE_DIR})
  add_test(NAME pipeline_guard_selftest COMMAND ${HHC_DOC_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/check_pipeline.py
    --self-test)
  set_tests_properties(pipeline_guard pipeline_guard_selftest PROPERTIES LABELS "cli" TIMEOUT 30)
endif()

# The product stands alone (docs/architecture.md): no code, script, test, case or doc points outside
# the repository, and every relative Markdown link resolves (scripts/check_standalone.py).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME standalone COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check_standalone.py
    ${PROJECT_SOURCE_DIR})
  set_tests_properties(standalone PROPERTIES LABELS "cli" TIMEOUT 60)
endif()

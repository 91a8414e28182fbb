# docs/cli.md must match the tools' --help: regenerate it into a temporary file and compare
# (scripts/gen_cli_doc.py; the option tables between the cli:begin/cli:end markers are generated).
if(TARGET hhcsim AND TARGET hhc-derive AND TARGET hhc-verify)
  find_program(HHC_DOC_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  find_program(HHC_DOC_PYTHON NAMES python3)
  if(HHC_DOC_PYTHON)
    add_test(NAME cli_doc COMMAND ${CMAKE_COMMAND} -DPYTHON=${HHC_DOC_PYTHON}
      -DBIN=$<TARGET_FILE_DIR:hhcsim> -DSRC=${PROJECT_SOURCE_DIR} -DDOC=${PROJECT_SOURCE_DIR}/docs/cli.md
      -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli_doc/cli.md -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/cli_doc.cmake)
    set_tests_properties(cli_doc PROPERTIES LABELS "cli" TIMEOUT 60)
  endif()
endif()

# docs/theory.md: every file and function its tables point to must exist (scripts/check_doc_pointers.py).
find_program(HHC_DOC_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(HHC_DOC_PYTHON NAMES python3)
if(HHC_DOC_PYTHON)
  add_test(NAME theory_doc COMMAND ${HHC_DOC_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/check_doc_pointers.py
    ${PROJECT_SOURCE_DIR}/docs/theory.md)
  set_tests_properties(theory_doc PROPERTIES LABELS "cli" TIMEOUT 30)
endif()

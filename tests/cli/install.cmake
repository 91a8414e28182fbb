# Install test: `cmake --install` of this build into a temporary prefix, then a fresh CMake project
# (docs/examples/find_package) configured with find_package(hhc) against that prefix only, built,
# and run on the installed soft_inplane.toml; its numbers are checked against the installed
# hhcsim (docs/library.md). Needs every installed target built (the default build).
if(TARGET hhcsim)
  set(_hhc_expected_tools hhcsim)
  foreach(tool hhc-derive hhc-verify)
    if(TARGET ${tool})
      list(APPEND _hhc_expected_tools ${tool})
    endif()
  endforeach()
  string(REPLACE ";" "," _hhc_expected_tools "${_hhc_expected_tools}")
  add_test(NAME install_example COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${CMAKE_BINARY_DIR} -DCONFIG=$<CONFIG>
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install_example
    -DEXAMPLE=${PROJECT_SOURCE_DIR}/docs/examples/find_package
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER}
    -DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER} -DSANITIZE=${HHC_SANITIZE}
    -DTOOLS=${_hhc_expected_tools}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/scripts/install_example.cmake)
  set_tests_properties(install_example PROPERTIES LABELS "install" TIMEOUT 240)
endif()

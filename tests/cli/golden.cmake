# Golden outputs (docs/golden.md): every hhcsim subcommand on the six cases and hhc-verify list,
# compared with tests/golden/ byte for byte (scripts/golden.py prints the numeric differences).
# One test per case so that ctest -j spreads them over the cores.
find_package(Python3 COMPONENTS Interpreter)
if(TARGET hhcsim AND TARGET hhc-verify AND Python3_Interpreter_FOUND)
  foreach(g soft_inplane stiff_inplane torsionally_stiff hingeless_offset5 articulated_offset5 oh6a verify)
    add_test(NAME golden_${g} COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/golden.py
      --bin ${CMAKE_BINARY_DIR}/bin --case ${g})
    set_tests_properties(golden_${g} PROPERTIES LABELS "golden" TIMEOUT 900)
  endforeach()
endif()

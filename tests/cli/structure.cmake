# Command-line tests of `hhcsim modes` (issue 4: blade structure). Included by tests/CMakeLists.txt.
# A helper script (written into the build tree) runs a command and checks its exit code and output,
# so that "exit 2 and the message names the key" is one test.
set(HHC_STRUCTURE_CLI_DIR ${CMAKE_CURRENT_BINARY_DIR}/structure_cli)
file(MAKE_DIRECTORY ${HHC_STRUCTURE_CLI_DIR})
file(WRITE ${HHC_STRUCTURE_CLI_DIR}/expect.cmake [=[
# cmake -DCMD=a|b|c -DRC=n -DSTDOUT_RE=... -DSTDERR_RE=... [-DFILE_EXISTS=path] -P expect.cmake
string(REPLACE "|" ";" CMD "${CMD}")
execute_process(COMMAND ${CMD} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc STREQUAL RC)
  message(FATAL_ERROR "exit code ${rc}, expected ${RC}\nstdout:\n${out}\nstderr:\n${err}")
endif()
if(DEFINED STDOUT_RE AND NOT out MATCHES "${STDOUT_RE}")
  message(FATAL_ERROR "stdout does not match '${STDOUT_RE}':\n${out}")
endif()
if(DEFINED STDERR_RE AND NOT err MATCHES "${STDERR_RE}")
  message(FATAL_ERROR "stderr does not match '${STDERR_RE}':\n${err}")
endif()
if(DEFINED FILE_EXISTS AND NOT EXISTS "${FILE_EXISTS}")
  message(FATAL_ERROR "${FILE_EXISTS} was not written")
endif()
]=])
set(HHCSIM ${CMAKE_BINARY_DIR}/bin/hhcsim)

function(hhc_structure_cli name rc)
  cmake_parse_arguments(A "" "STDOUT;STDERR;FILE" "CMD" ${ARGN})
  set(defs -DRC=${rc})
  if(A_STDOUT)
    list(APPEND defs "-DSTDOUT_RE=${A_STDOUT}")
  endif()
  if(A_STDERR)
    list(APPEND defs "-DSTDERR_RE=${A_STDERR}")
  endif()
  if(A_FILE)
    list(APPEND defs "-DFILE_EXISTS=${A_FILE}")
  endif()
  string(REPLACE ";" "|" cmd "${A_CMD}")
  add_test(NAME cli_structure_${name} COMMAND ${CMAKE_COMMAND} "-DCMD=${cmd}" ${defs} -P ${HHC_STRUCTURE_CLI_DIR}/expect.cmake)
  set_tests_properties(cli_structure_${name} PROPERTIES LABELS "cli" TIMEOUT 30)
endfunction()

# JSON contract (docs/contracts.md): modes[] {index, frequency_per_rev, dominant} and
# uncoupled_fundamental_per_rev {lag, flap, torsion}. The soft-in-plane 1L is 0.735 /rev.
foreach(c soft_inplane stiff_inplane torsionally_stiff hingeless_offset5 articulated_offset5 oh6a)
  hhc_structure_cli(modes_json_${c} 0 CMD ${HHCSIM} modes ${PROJECT_SOURCE_DIR}/cases/${c}.toml --json
    STDOUT "\"modes\": \\[.*\"dominant\": \"(flap|lag|torsion)\".*\"frequency_per_rev\": [0-9].*\"index\": 1.*\"uncoupled_fundamental_per_rev\": {[^}]*\"flap\": [0-9][^}]*\"lag\": [0-9][^}]*\"torsion\": [0-9]")
endforeach()
hhc_structure_cli(modes_soft_values 0 CMD ${HHCSIM} modes ${PROJECT_SOURCE_DIR}/cases/soft_inplane.toml --json
  STDOUT "\"uncoupled_fundamental_per_rev\": {[^}]*\"lag\": 0\\.73(49999|50000)")
hhc_structure_cli(modes_csv 0 CMD ${HHCSIM} modes ${PROJECT_SOURCE_DIR}/cases/soft_inplane.toml
  --csv ${HHC_STRUCTURE_CLI_DIR}/soft_modes.csv FILE ${HHC_STRUCTURE_CLI_DIR}/soft_modes.csv
  STDERR "wrote .*soft_modes.csv")

# The figure script, when a python3 with matplotlib is available (Debian's /usr/bin/python3 first).
find_program(HHC_PYTHON3 NAMES python3 HINTS /usr/bin NO_DEFAULT_PATH)
if(NOT HHC_PYTHON3)
  find_program(HHC_PYTHON3 python3)
endif()
if(HHC_PYTHON3)
  execute_process(COMMAND ${HHC_PYTHON3} -c "import matplotlib" RESULT_VARIABLE hhc_no_mpl OUTPUT_QUIET ERROR_QUIET)
  if(hhc_no_mpl EQUAL 0)
    hhc_structure_cli(plot_modes 0 CMD ${HHC_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/plot_modes.py
      ${HHC_STRUCTURE_CLI_DIR}/soft_modes.csv ${HHC_STRUCTURE_CLI_DIR}/soft_modes.png
      FILE ${HHC_STRUCTURE_CLI_DIR}/soft_modes.png)
    set_tests_properties(cli_structure_plot_modes PROPERTIES DEPENDS cli_structure_modes_csv)
  endif()
endif()

# Bad input: exit 2, message names the file, the key and the expectation.
file(READ ${PROJECT_SOURCE_DIR}/cases/soft_inplane.toml HHC_SOFT)
# hhc_bad_case(name from to key [from2 to2]): soft_inplane.toml with the replacements applied.
function(hhc_bad_case name from to key)
  string(REPLACE "${from}" "${to}" text "${HHC_SOFT}")
  if(text STREQUAL HHC_SOFT)
    message(FATAL_ERROR "structure.cmake: '${from}' not found in cases/soft_inplane.toml")
  endif()
  if(ARGC GREATER 5)
    string(REPLACE "${ARGV4}" "${ARGV5}" text "${text}")
  endif()
  file(WRITE ${HHC_STRUCTURE_CLI_DIR}/${name}.toml "${text}")
  hhc_structure_cli(bad_${name} 2 CMD ${HHCSIM} modes ${HHC_STRUCTURE_CLI_DIR}/${name}.toml --json
    STDERR "${name}\\.toml: key '${key}': expected ")
endfunction()
hhc_bad_case(unknown_key "[rotor]\n" "[rotor]\nrotor_speed = 1.0\n" "rotor\\.rotor_speed")
hhc_bad_case(wrong_type "blades = 4" "blades = \"four\"" "rotor\\.blades")
hhc_bad_case(missing_value "lock_number = 5.5" "" "rotor\\.lock_number")
hhc_bad_case(negative_mass "mass = 1.0" "mass = -1.0" "blade\\.properties\\.mass")
hhc_bad_case(negative_stiffness "lag = 0.735\n" "" "blade\.properties\.lag_stiffness" "mass = 1.0" "mass = 1.0\nlag_stiffness = -0.03")
hhc_bad_case(offset_outside_chord "cg_offset = 0.0" "cg_offset = 0.2" "blade\\.properties\\.cg_offset")
hhc_bad_case(too_few_elements "elements = 5" "elements = 1" "discretization\\.elements")
hhc_bad_case(bad_root "type = \"hingeless\"" "type = \"teetering\"" "blade\\.root\\.type")
hhc_bad_case(unreachable_target "torsion = 3.17" "torsion = 0.5" "blade\\.frequency_targets\\.torsion")
hhc_bad_case(target_and_stiffness "mass = 1.0" "mass = 1.0\nflap_stiffness = 0.01" "blade\\.properties\\.flap_stiffness")
hhc_structure_cli(bad_missing_file 2 CMD ${HHCSIM} modes ${HHC_STRUCTURE_CLI_DIR}/no_such_case.toml STDERR "no_such_case\\.toml")
hhc_structure_cli(bad_elements_option 2 CMD ${HHCSIM} modes ${PROJECT_SOURCE_DIR}/cases/soft_inplane.toml --elements 1
  STDERR "key '--elements'")

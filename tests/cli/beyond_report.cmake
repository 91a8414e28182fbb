# Control beyond the report: relaxed HHC (docs/hhc.md section 10) and individual blade control
# (docs/hhc-ibc.md). Included by tests/CMakeLists.txt.
# hhc_relaxation_cli: option validation (exit 2), relaxed first step = alpha x unrelaxed, prediction
# block (quasisteady, 1 iteration, 4 runs: ~10 s). hhc_relaxation_long (label long): the study of
# scripts/relaxation_study.py --check (unsteady, wrong T_hat, relaxed vs unrelaxed; a few minutes).
find_program(HHC_RELAX_PYTHON3 NAMES python3 HINTS /usr/bin NO_DEFAULT_PATH)
if(TARGET hhcsim AND HHC_RELAX_PYTHON3)
  add_test(NAME hhc_relaxation_cli COMMAND ${HHC_RELAX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/relaxation_cli.py
    $<TARGET_FILE:hhcsim> ${PROJECT_SOURCE_DIR}/cases/soft_inplane.toml)
  set_tests_properties(hhc_relaxation_cli PROPERTIES LABELS "hhc;cli" TIMEOUT 300)
  add_test(NAME hhc_relaxation_long COMMAND ${HHC_RELAX_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/relaxation_study.py
    --bin $<TARGET_FILE_DIR:hhcsim> --check)
  set_tests_properties(hhc_relaxation_long PROPERTIES LABELS "long" TIMEOUT 1800)
endif()
# hhc_ibc_cli: --inputs validation, 6 x 8 T and the minimum-norm first step of HHC + 2/rev IBC,
# root-shears measurements, --retrim, three more controllers with hhc+ibc:2 (quasisteady; ~35 s in
# Release at load 4, several times that under the sanitizers).
if(TARGET hhcsim AND HHC_RELAX_PYTHON3)
  add_test(NAME hhc_ibc_cli COMMAND ${HHC_RELAX_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/ibc_cli.py
    $<TARGET_FILE:hhcsim> ${PROJECT_SOURCE_DIR}/cases/soft_inplane.toml)
  set_tests_properties(hhc_ibc_cli PROPERTIES LABELS "hhc;cli" TIMEOUT 900)
endif()

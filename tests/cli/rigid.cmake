# The independent rigid-blade HHC model (scripts/independent/rigid_blade_hhc.py, numpy only):
# closed form vs time marching in hover and the hover symmetry (docs/validation-hhc-rigid.md).
# /usr/bin/python3 with python3-numpy is installed by scripts/install-deps.sh.
if(EXISTS /usr/bin/python3)
  add_test(NAME rigid_independent_model
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/independent/rigid_blade_hhc.py --self-test)
  set_tests_properties(rigid_independent_model PROPERTIES LABELS "unit" TIMEOUT 120)
endif()

# Full linearization (augmented states at every station) against an independent rigid flapping
# blade with the same finite-state model (scripts/independent/rigid_blade_unsteady.py, numpy and
# scipy): its self-test (closed forms, quasisteady limit, issue 16's small model), then hhcsim hover
# (1e-8) and response at mu 0.1, 0.3, 0.5 (1e-6) on tests/data/rigid_flap_unsteady.toml.
if(EXISTS /usr/bin/python3)
  add_test(NAME rigid_unsteady_independent_model
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/independent/rigid_blade_unsteady.py --self-test)
  add_test(NAME rigid_unsteady_full_vs_independent
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/independent/rigid_blade_unsteady.py
            --compare-hhcsim $<TARGET_FILE_DIR:hhcsim> ${PROJECT_SOURCE_DIR}/tests/data/rigid_flap_unsteady.toml)
  add_test(NAME rigid_unsteady_frozen_vs_independent
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/independent/rigid_blade_unsteady.py --linearize frozen-H
            --compare-hhcsim $<TARGET_FILE_DIR:hhcsim> ${PROJECT_SOURCE_DIR}/tests/data/rigid_flap_unsteady.toml)
  set_tests_properties(rigid_unsteady_independent_model rigid_unsteady_full_vs_independent
                       rigid_unsteady_frozen_vs_independent PROPERTIES LABELS "unit" TIMEOUT 300)
endif()

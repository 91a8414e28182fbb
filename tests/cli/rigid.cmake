# The independent rigid-blade HHC model (scripts/independent/rigid_blade_hhc.py, numpy only):
# closed form vs time marching in hover and the hover symmetry (docs/validation-hhc-rigid.md).
# /usr/bin/python3 with python3-numpy is installed by scripts/install-deps.sh.
if(EXISTS /usr/bin/python3)
  add_test(NAME rigid_independent_model
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/independent/rigid_blade_hhc.py --self-test)
  set_tests_properties(rigid_independent_model PROPERTIES LABELS "unit" TIMEOUT 120)
endif()

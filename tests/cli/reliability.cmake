# Reliability and security (docs/robustness.md): no shell, checked writes, signal cleanup, output
# folders that cannot mix runs, bounded inputs, validated tolerances, the structure's accepted range.
# One ctest per failure class: reliability_<name> runs tests/scripts/reliability.py <name>.
if(TARGET hhcsim AND TARGET hhc-derive AND TARGET hhc-verify)
  foreach(t no_shell_hostile_names stdout_full_device unusable_output_paths injected_write_failure file_size_limit
            signal_during_write derive_interrupted run_plotter_killed_with_parent run_folder_cannot_mix
            bounded_inputs eval_json_limits tolerances_validated_and_wrong_jacobian_fails structure_range_cli
            option_conflicts unknown_options range_messages cost_warning)
    add_test(NAME reliability_${t} COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/scripts/reliability.py
      ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/reliability ${t})
    set_tests_properties(reliability_${t} PROPERTIES LABELS "cli" TIMEOUT 900)
  endforeach()
endif()

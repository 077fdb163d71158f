# Process-level tests over real DDS (each on its own domain id). They need the three
# executables; ctest runs them after the build.
foreach(t lockstep_sequence deterministic house_never_starts house_joins_again house_dies_mid_run mpc_repair gfm_trip bad_scenario_exit_code)
  add_test(NAME integration_${t}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/integration.py ${t}
           WORKING_DIRECTORY ${GEI_SOURCE_ROOT})
  set_tests_properties(integration_${t} PROPERTIES LABELS integration TIMEOUT 600)
endforeach()

# Secured runs over real DDS (run_scenario.sh --secure, make_security.sh).
foreach(t wire_and_results bad_security_dir)
  add_test(NAME security_${t}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/security.py ${t}
           WORKING_DIRECTORY ${GEI_SOURCE_ROOT})
  set_tests_properties(security_${t} PROPERTIES LABELS security TIMEOUT 600 SKIP_RETURN_CODE 77)
endforeach()

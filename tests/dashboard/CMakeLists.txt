# The dashboard in headless Chromium beside real DDS runs (dashboard_test.py), and its
# bad-input handling. Chromium is required (setup.sh installs it): without it they fail.
foreach(t live same_results replay secure bad_input)
  add_test(NAME dashboard_${t}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/dashboard_test.py ${t}
           WORKING_DIRECTORY ${GEI_SOURCE_ROOT})
  set_tests_properties(dashboard_${t} PROPERTIES LABELS dashboard TIMEOUT 180)
endforeach()

gei_test(dashboard_core_test SOURCES DashboardCoreTest.cpp DEPS gei_dashboard_core gei_scenario gei_feeder LABELS dashboard)

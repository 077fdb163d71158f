# Figures and report from a short real run (launch_scripts/plots, make_report.py), the sweep
# and the progress follower. report_run is the fixture: it runs the five-house scenario
# (DDS domain 140) into the build tree; the figure tests read that folder. report_sweep_small
# runs four short runs (domains 141-144). They need the three executables in build/bin.
set(report_work ${CMAKE_CURRENT_BINARY_DIR}/work)
set(report_py ${GEI_SOURCE_ROOT}/tests/report/report_test.py)
add_test(NAME report_run COMMAND /usr/bin/python3 ${report_py} run ${report_work}
         WORKING_DIRECTORY ${GEI_SOURCE_ROOT})
set_tests_properties(report_run PROPERTIES FIXTURES_SETUP report_run_folder LABELS "report;integration"
                     TIMEOUT 300)
foreach(t figures_from_run data_in_range missing_inputs optional_figures)
  add_test(NAME report_${t} COMMAND /usr/bin/python3 ${report_py} ${t} ${report_work}
           WORKING_DIRECTORY ${GEI_SOURCE_ROOT})
  set_tests_properties(report_${t} PROPERTIES FIXTURES_REQUIRED report_run_folder LABELS report TIMEOUT 300)
endforeach()
add_test(NAME report_sweep_small COMMAND /usr/bin/python3 ${report_py} sweep_small ${report_work}
         WORKING_DIRECTORY ${GEI_SOURCE_ROOT})
set_tests_properties(report_sweep_small PROPERTIES LABELS "report;integration" TIMEOUT 900)
add_test(NAME report_progress COMMAND /usr/bin/python3 ${report_py} progress ${report_work}
         WORKING_DIRECTORY ${GEI_SOURCE_ROOT})
set_tests_properties(report_progress PROPERTIES LABELS report TIMEOUT 60)

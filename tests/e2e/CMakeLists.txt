# The paper's narrative, asserted on a real full run of the default scenario (85 houses,
# 100 % GEI, the MPC; about 5 minutes here): e2e_default_run records it into the build
# tree, e2e_paper_narrative checks it. GEI_E2E_RUN=DIR checks another recorded run instead.
# The run carries a kill -9 and restart of the Discovery Server, of a house, of the utility
# and of grid_sim: e2e_restarts checks that each came back and nothing was lost; the
# narrative must hold all the same.
set(GEI_E2E_DIR ${CMAKE_BINARY_DIR}/e2e_default_run)
add_test(NAME e2e_default_run
         COMMAND bash -c "rm -rf '${GEI_E2E_DIR}' && launch_scripts/run_scenario.sh data/scenarios/ieee123_blackstart.yaml --out '${GEI_E2E_DIR}' --bin '${CMAKE_BINARY_DIR}/bin' --restart-failed --kill discovery --kill-at-step 2 --kill-phase ranges --restart-after 2 --kill house_38 --kill-at-step 5 --restart-after 2 --kill utility --kill-at-step 9 --restart-after 2 --kill grid_sim --kill-at-step 12 --kill-phase plan --restart-after 2"
         WORKING_DIRECTORY ${GEI_SOURCE_ROOT})
set_tests_properties(e2e_default_run PROPERTIES LABELS e2e TIMEOUT 1800 FIXTURES_SETUP e2e_run RUN_SERIAL TRUE)
add_test(NAME e2e_paper_narrative
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_paper_narrative.py ${GEI_E2E_DIR}
         WORKING_DIRECTORY ${GEI_SOURCE_ROOT})
set_tests_properties(e2e_paper_narrative PROPERTIES LABELS e2e FIXTURES_REQUIRED e2e_run)
add_test(NAME e2e_restarts
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_restarts.py ${GEI_E2E_DIR}
         WORKING_DIRECTORY ${GEI_SOURCE_ROOT})
set_tests_properties(e2e_restarts PROPERTIES LABELS e2e FIXTURES_REQUIRED e2e_run)
# The run with restarts against the fault-free secured four-node default run
# (tests/multinode: multinode_default): the same files apart from wall-clock fields, the
# restart records and the MPC's reported gap.
add_test(NAME e2e_restarts_change_nothing
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_same_as_fault_free.py ${GEI_E2E_DIR} ${CMAKE_BINARY_DIR}/multinode_default_run
         WORKING_DIRECTORY ${GEI_SOURCE_ROOT})
set_tests_properties(e2e_restarts_change_nothing PROPERTIES LABELS e2e FIXTURES_REQUIRED "e2e_run;multinode_default_run")

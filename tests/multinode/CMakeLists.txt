# Multi-node runs, each node a network namespace (launch_scripts/multinode.sh). They need
# root; elsewhere they report themselves skipped with the reason (exit 77).
foreach(t small small_secure node_map_and_bad_input cut_link kill_and_restart interrupted default default_narrative default_secured)
  add_test(NAME multinode_${t}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/multinode.py ${t}
           WORKING_DIRECTORY ${GEI_SOURCE_ROOT})
  set_tests_properties(multinode_${t} PROPERTIES LABELS multinode TIMEOUT 1500 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE
                       ENVIRONMENT GEI_MULTINODE_OUT=${CMAKE_BINARY_DIR}/multinode_default_run)
endforeach()
# The default scenario secured over 4 nodes, run once (multinode_default) and checked by two
# tests of their own: the paper's narrative, and that every process ran under its identity.
set_tests_properties(multinode_default PROPERTIES FIXTURES_SETUP multinode_default_run)
set_tests_properties(multinode_default_narrative multinode_default_secured PROPERTIES FIXTURES_REQUIRED multinode_default_run)
# The scale-up scenario generator: K houses per load bus, a valid scenario (grid_sim loads
# it) with 85 K unique houses.
add_test(NAME scaled_scenario
         COMMAND bash -c "set -e; d=$(mktemp -d); launch_scripts/make_scaled_scenario.py --houses-per-bus 4 --out $d/x4.yaml; n=$('${CMAKE_BINARY_DIR}/bin/grid_sim' houses --scenario $d/x4.yaml | wc -w); u=$('${CMAKE_BINARY_DIR}/bin/grid_sim' houses --scenario $d/x4.yaml | tr ' ' '\\n' | sort -u | grep -c .); rm -rf $d; echo \"$n houses, $u unique\"; test $n -eq 340 -a $u -eq 340"
         WORKING_DIRECTORY ${GEI_SOURCE_ROOT})
set_tests_properties(scaled_scenario PROPERTIES LABELS integration)

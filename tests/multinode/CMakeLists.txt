# Multi-node runs, each node a network namespace (launch_scripts/multinode.sh). They need
# root; elsewhere they report themselves skipped with the reason (exit 77).
foreach(t small node_map_and_bad_input cut_link interrupted default)
  add_test(NAME multinode_${t}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/multinode.py ${t}
           WORKING_DIRECTORY ${GEI_SOURCE_ROOT})
  set_tests_properties(multinode_${t} PROPERTIES LABELS multinode TIMEOUT 1500 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
endforeach()

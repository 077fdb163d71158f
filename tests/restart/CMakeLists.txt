# A house killed (kill -9) and restarted, or absent for given steps, over real DDS: the
# run's files against the fault-free run's or the reference absence's (restart.py).
foreach(t absent_reference seamless_restart restart_after_absence restart_in_operation
          restart_in_plan restart_without_checkpoint checkpoint_of_another_run restart_failed utility_restart_greedy
          utility_restart_mpc utility_restart_ranges utility_restart_operation discovery_restart
          utility_back_after_tg_return discovery_restart_plan discovery_restart_operation
          grid_sim_restart_ranges grid_sim_restart_plan grid_sim_restart_operation two_faults_at_once bad_options)
  add_test(NAME restart_${t}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/restart.py ${t}
           WORKING_DIRECTORY ${GEI_SOURCE_ROOT})
  set_tests_properties(restart_${t} PROPERTIES LABELS restart TIMEOUT 600)
endforeach()

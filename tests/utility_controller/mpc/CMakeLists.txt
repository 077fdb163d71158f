gei_test(mpc_tests SOURCES PlanVerifierTest.cpp DEPS gei_mpc LABELS milp)

gei_test(mpc_tests SOURCES PlanVerifierTest.cpp MpcPolicyTest.cpp DEPS gei_mpc LABELS milp)

gei_test(test_greedy SOURCES GreedyPolicyTest.cpp DEPS gei_greedy LABELS unit)

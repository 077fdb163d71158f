gei_test(milp_tests
  SOURCES ModelTest.cpp SwitchingTest.cpp FrequencyTest.cpp LoadsTest.cpp JsonTest.cpp FeederNetworkTest.cpp BlockReductionTest.cpp
  DEPS gei_milp
  LABELS milp)

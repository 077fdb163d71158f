gei_test(milp_tests
  SOURCES ModelTest.cpp SwitchingTest.cpp FrequencyTest.cpp LoadsTest.cpp JsonTest.cpp
  DEPS gei_milp
  LABELS milp)

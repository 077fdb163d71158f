gei_test(test_controller_app SOURCES CheckRangeTest.cpp DEPS gei_controller_app LABELS unit)

gei_test(test_gridsim_core SOURCES TopologyTest.cpp MeterCheckTest.cpp DEPS gei_gridcore LABELS unit)

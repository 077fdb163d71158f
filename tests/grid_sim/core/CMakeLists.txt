gei_test(test_gridsim_core SOURCES TopologyTest.cpp DEPS gei_gridcore LABELS unit)

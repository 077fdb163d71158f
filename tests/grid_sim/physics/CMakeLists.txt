gei_test(physics_tests SOURCES FeederPhysicsTest.cpp DEPS gei_physics gei_scenario LABELS unit)

gei_test(physics_tests SOURCES FeederPhysicsTest.cpp IntervalIslandsTest.cpp DEPS gei_physics gei_scenario LABELS unit)

gei_test(dynamics_tests SOURCES VsgAlgebraTest.cpp IslandSimulatorTest.cpp DEPS gei_dynamics
         LABELS unit)

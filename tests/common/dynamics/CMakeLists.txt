gei_test(dynamics_tests SOURCES VsgAlgebraTest.cpp VsgResponseTest.cpp IslandSimulatorTest.cpp DEPS gei_dynamics
         LABELS unit)

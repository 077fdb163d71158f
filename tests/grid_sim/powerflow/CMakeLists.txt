gei_test(powerflow_tests SOURCES KerstingTest.cpp PhysicsTest.cpp CommandTest.cpp
         DEPS gei_powerflow gei_powerflow_cli LABELS powerflow)

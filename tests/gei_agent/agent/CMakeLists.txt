gei_test(test_agent_app SOURCES CheckDispatchTest.cpp HouseLoopTest.cpp DEPS gei_agent_app LABELS unit)

gei_test(test_agent_app SOURCES CheckDispatchTest.cpp DEPS gei_agent_app LABELS unit)

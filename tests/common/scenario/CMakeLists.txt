gei_test(test_scenario SOURCES ScenarioLoaderTest.cpp DEPS gei_scenario LABELS unit)

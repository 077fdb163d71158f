gei_library(gei_scenario SOURCES Scenario.cpp ScenarioLoader.cpp DEPS gei_core yaml-cpp)

gei_library(gei_scenario SOURCES Scenario.cpp ScenarioKeys.cpp ScenarioLoader.cpp DEPS gei_core yaml-cpp)
# Prints docs/scenario.md from the loader's table of keys (ScenarioKeys.h).
gei_executable(scenario_keys SOURCES tools/ScenarioKeysTool.cpp DEPS gei_scenario CLI11::CLI11)

gei_library(gei_greedy SOURCES GreedyPolicy.cpp DEPS gei_scenario gei_state gei_dynamics)

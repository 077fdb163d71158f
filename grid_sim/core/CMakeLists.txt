gei_library(gei_gridcore SOURCES Topology.cpp IslandBalance.cpp DEPS gei_scenario)

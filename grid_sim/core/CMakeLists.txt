gei_library(gei_gridcore SOURCES Topology.cpp DEPS gei_scenario)

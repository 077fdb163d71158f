gei_library(gei_gridcore SOURCES Topology.cpp MeterCheck.cpp DEPS gei_scenario)

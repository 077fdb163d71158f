gei_library(gei_dynamics SOURCES IslandSimulator.cpp DEPS gei_core Eigen3::Eigen)

gei_library(gei_physics SOURCES FeederPhysics.cpp IntervalIslands.cpp
            DEPS gei_gridcore gei_feeder gei_powerflow gei_dynamics gei_interlocks gei_scenario)

gei_library(gei_mpc SOURCES MpcPolicy.cpp PlanVerifier.cpp
            DEPS gei_io gei_milp gei_lindist gei_feeder gei_scenario gei_state gei_dynamics spdlog::spdlog)

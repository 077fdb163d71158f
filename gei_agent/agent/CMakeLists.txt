gei_library(gei_agent_app SOURCES AgentApp.cpp HouseLoop.cpp PassiveHouse.cpp GeiHouseAgent.cpp
            DEPS gei_dds gei_runtime gei_scenario gei_state gei_io gei_house spdlog::spdlog)

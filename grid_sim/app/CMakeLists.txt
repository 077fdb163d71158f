gei_library(gei_gridsim_app SOURCES GridSimApp.cpp GridSimCheckpoint.cpp Recorder.cpp RunSummary.cpp
            DEPS gei_dds gei_lockstep gei_runtime gei_scenario gei_gridcore gei_physics gei_io gei_profiles
                 nlohmann_json::nlohmann_json spdlog::spdlog)

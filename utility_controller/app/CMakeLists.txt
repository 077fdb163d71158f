gei_library(gei_controller_app SOURCES ControllerApp.cpp
            DEPS gei_dds gei_io gei_runtime gei_scenario gei_state spdlog::spdlog)

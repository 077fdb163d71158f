gei_add_subdirectories()

gei_executable(utility_controller SOURCES main.cpp
               DEPS gei_controller_app gei_greedy gei_mpc gei_profiles CLI11::CLI11)

gei_add_subdirectories()

gei_executable(grid_sim SOURCES main.cpp DEPS gei_gridsim_app gei_powerflow_cli CLI11::CLI11)

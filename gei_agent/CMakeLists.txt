gei_add_subdirectories()

gei_executable(gei_agent SOURCES main.cpp DEPS gei_agent_app CLI11::CLI11)

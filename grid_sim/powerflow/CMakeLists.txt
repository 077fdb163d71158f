gei_library(gei_powerflow SOURCES PowerFlowNetwork.cpp DEPS gei_feeder gei_klu)
gei_library(gei_powerflow_cli SOURCES PowerflowCommand.cpp DEPS gei_powerflow CLI11::CLI11)
gei_executable(powerflow_cli SOURCES tools/PowerflowCli.cpp DEPS gei_powerflow_cli)

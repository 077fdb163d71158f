gei_library(gei_milp
  SOURCES MilpModel.cpp BlackStartInput.cpp BlackStartModel.cpp CbcAdapter.cpp BlackStartPlan.cpp BlackStartPlanner.cpp StartHeuristics.cpp
          BlackStartJson.cpp PlanCommand.cpp FeederNetwork.cpp BlockReduction.cpp
  DEPS gei_core gei_feeder gei_lindist gei_dynamics PkgConfig::CBC nlohmann_json::nlohmann_json CLI11::CLI11)

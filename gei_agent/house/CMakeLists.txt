gei_library(gei_house
  SOURCES HouseParams.cpp Forecast.cpp NlpModel.cpp NlpSolver.cpp CoarseRusage.cpp HouseModel.cpp
          HousePlant.cpp HouseLog.cpp GeiHouse.cpp GeiHouseCheckpoint.cpp FlexCommand.cpp
  DEPS gei_core gei_io gei_profiles nlohmann_json::nlohmann_json PkgConfig::IPOPT CLI11::CLI11)

gei_library(gei_house
  SOURCES HouseParams.cpp DayProfiles.cpp Forecast.cpp
  DEPS gei_core nlohmann_json::nlohmann_json)

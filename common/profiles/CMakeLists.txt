gei_library(gei_profiles SOURCES DayProfiles.cpp DEPS gei_core)

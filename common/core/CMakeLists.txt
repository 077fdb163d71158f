gei_library(gei_core SOURCES Error.cpp SimTime.cpp)

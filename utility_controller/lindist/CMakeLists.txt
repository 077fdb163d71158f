gei_library(gei_lindist SOURCES LinDistModel.cpp LinDistSolve.cpp DEPS gei_feeder)

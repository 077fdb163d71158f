gei_library(gei_lockstep SOURCES StepBarrier.cpp)

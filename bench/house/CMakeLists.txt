gei_executable(bench_house SOURCES HouseBench.cpp DEPS gei_house)

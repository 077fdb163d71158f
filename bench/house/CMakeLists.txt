gei_executable(bench_house SOURCES HouseBench.cpp DEPS gei_house CLI11::CLI11)

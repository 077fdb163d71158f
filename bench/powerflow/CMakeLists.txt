gei_executable(bench_powerflow SOURCES BenchPowerflow.cpp DEPS gei_powerflow CLI11::CLI11)

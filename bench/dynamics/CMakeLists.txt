gei_executable(bench_dynamics SOURCES bench_dynamics.cpp DEPS gei_dynamics CLI11::CLI11)

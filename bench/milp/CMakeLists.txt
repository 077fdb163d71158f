gei_executable(bench_milp SOURCES bench_milp.cpp SyntheticFeeder.cpp DEPS gei_milp CLI11::CLI11)

gei_library(gei_runtime SOURCES Node.cpp Spawner.cpp DEPS gei_core spdlog::spdlog CLI11::CLI11)
target_compile_definitions(gei_runtime PRIVATE GEI_DEFAULT_DATA_DIR="${GEI_SOURCE_ROOT}/data")

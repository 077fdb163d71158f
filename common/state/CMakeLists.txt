add_library(gei_state INTERFACE)
target_include_directories(gei_state INTERFACE ${GEI_SOURCE_ROOT})

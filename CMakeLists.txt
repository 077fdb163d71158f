cmake_minimum_required(VERSION 3.20)
project(gei_blackstart VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(GEI_SOURCE_ROOT ${CMAKE_SOURCE_DIR})

include(cmake/Dependencies.cmake)
include(cmake/Helpers.cmake)
include(cmake/CheckIncludeDirection.cmake)

# Our own code builds warning-clean; generated and third-party code is exempt
# (gei_our_warnings is applied per target by the helpers).
add_subdirectory(idl)
add_subdirectory(common)
add_subdirectory(gei_agent)
add_subdirectory(utility_controller)
add_subdirectory(grid_sim)
add_subdirectory(dashboard)

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)

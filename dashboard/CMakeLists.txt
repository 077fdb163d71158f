# The live dashboard (docs/dashboard.md): a read-only DDS participant and a web server.
# Debian libcpp-httplib-dev: the header and its compiled part, libcpp-httplib.so.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

# The page's files, compiled in (server/WebAssets.h).
set(_web_files index.html app.js style.css)
set(_web_deps "")
foreach(_f ${_web_files})
  list(APPEND _web_deps ${CMAKE_CURRENT_SOURCE_DIR}/web/${_f})
endforeach()
set(_web_cpp ${CMAKE_CURRENT_BINARY_DIR}/WebAssets.cpp)
string(REPLACE ";" "," _web_list "${_web_files}")
add_custom_command(OUTPUT ${_web_cpp}
                   COMMAND ${CMAKE_COMMAND} -DOUT=${_web_cpp} -DWEB_DIR=${CMAKE_CURRENT_SOURCE_DIR}/web
                           -DFILES=${_web_list} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedWebAssets.cmake
                   DEPENDS ${_web_deps} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedWebAssets.cmake
                   COMMENT "Embedding the dashboard's page" VERBATIM)

# What can be tested without DDS or HTTP: the feeder's drawing, the replay reader, the model.
gei_library(gei_dashboard_core SOURCES core/StepView.cpp core/FeederLayout.cpp core/RunReplay.cpp core/DashboardModel.cpp
            DEPS gei_core gei_scenario gei_feeder nlohmann_json::nlohmann_json)
gei_library(gei_dashboard_server SOURCES server/HttpServer.cpp ${_web_cpp} DEPS gei_dashboard_core PkgConfig::HTTPLIB Threads::Threads)
gei_library(gei_dashboard_app SOURCES app/LiveFeed.cpp app/DashboardApp.cpp
            DEPS gei_dashboard_core gei_dashboard_server gei_dds gei_runtime gei_scenario gei_feeder spdlog::spdlog)
gei_executable(dashboard SOURCES main.cpp DEPS gei_dashboard_app gei_runtime CLI11::CLI11)

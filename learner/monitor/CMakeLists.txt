# srmt_monitor: a read-only view of a fleet over DDS (fleet_view: the model of what is seen,
# monitor: the readers and the loop, dashboard: the --http page; learning curves are
# env_server/render's).
add_library(srmt_monitor_view STATIC fleet_view.cpp)
target_include_directories(srmt_monitor_view PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_monitor_view PUBLIC srmt_transport nlohmann_json::nlohmann_json
                      PRIVATE fmt::fmt srmt_warnings)

# Boost.Beast (header-only, Debian's libboost-dev) for the dashboard's server; cpp-httplib (a
# shared library and a pkg-config file) as the HTTP client of the tests, GLOBAL for them.
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)

# The page, its script and the vendored uPlot, compiled in (web/embed.cmake).
set(web ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(web_files "/index.html|${web}/index.html,/dashboard.js|${web}/dashboard.js,\
/dashboard.css|${web}/dashboard.css,/uPlot.iife.min.js|${web}/vendor/uplot/uPlot.iife.min.js,\
/uPlot.min.css|${web}/vendor/uplot/uPlot.min.css")
set(web_inputs ${web}/index.html ${web}/dashboard.js ${web}/dashboard.css
    ${web}/vendor/uplot/uPlot.iife.min.js ${web}/vendor/uplot/uPlot.min.css)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
  COMMAND ${CMAKE_COMMAND} "-DFILES=${web_files}" -DOUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
          -P ${web}/embed.cmake
  DEPENDS ${web_inputs} ${web}/embed.cmake
  COMMENT "Embedding the dashboard page into srmt_monitor"
  VERBATIM)
add_library(srmt_monitor_dashboard STATIC dashboard.cpp ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
target_include_directories(srmt_monitor_dashboard PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_monitor_dashboard PUBLIC srmt_monitor_view
                      PRIVATE Boost::headers Threads::Threads srmt_warnings)
# Beast on std::string_view, like the rest of the project.
target_compile_definitions(srmt_monitor_dashboard PRIVATE BOOST_BEAST_USE_STD_STRING_VIEW)

add_library(srmt_monitor_lib STATIC monitor.cpp)
target_include_directories(srmt_monitor_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_monitor_lib PUBLIC srmt_monitor_view
                      PRIVATE srmt_monitor_dashboard srmt_transport srmt_render fmt::fmt srmt_warnings)
add_executable(srmt_monitor main.cpp)
target_link_libraries(srmt_monitor PRIVATE srmt_monitor_lib CLI11::CLI11 srmt_warnings)

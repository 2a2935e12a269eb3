# srmt_monitor: a read-only view of a fleet over DDS (fleet_view: the model of what is seen,
# monitor: the readers and the loop; learning curves are env_server/render's).
add_library(srmt_monitor_view STATIC fleet_view.cpp)
target_include_directories(srmt_monitor_view PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_monitor_view PUBLIC srmt_transport nlohmann_json::nlohmann_json
                      PRIVATE fmt::fmt srmt_warnings)
add_library(srmt_monitor_lib STATIC monitor.cpp)
target_include_directories(srmt_monitor_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_monitor_lib PUBLIC srmt_monitor_view PRIVATE srmt_transport srmt_render fmt::fmt
                      srmt_warnings)
add_executable(srmt_monitor main.cpp)
target_link_libraries(srmt_monitor PRIVATE srmt_monitor_lib CLI11::CLI11 srmt_warnings)

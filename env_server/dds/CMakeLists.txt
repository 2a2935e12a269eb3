# The env server over DDS (decentralised execution): RemoteAgentsPolicy, the served evaluation,
# and the srmt_env_server process.
add_library(srmt_env_dds STATIC remote_agents.cpp serve_eval.cpp)
target_include_directories(srmt_env_dds PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_env_dds PUBLIC srmt_env_eval srmt_render srmt_transport srmt_util fmt::fmt
                      PRIVATE nlohmann_json::nlohmann_json srmt_warnings)
add_executable(srmt_env_server main.cpp)
target_link_libraries(srmt_env_server PRIVATE srmt_env_dds srmt_env_cli CLI11::CLI11 srmt_warnings)
# srmt_env_client: metrics, render and reset requests to a running env server.
add_executable(srmt_env_client client_main.cpp)
target_link_libraries(srmt_env_client PRIVATE srmt_transport CLI11::CLI11 fmt::fmt srmt_warnings)

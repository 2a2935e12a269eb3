# srmt_actor: the actor process of the fleet (a rollout worker over DDS, the learner watched on
# the status topic).
add_library(srmt_actor_process STATIC actor_process.cpp)
target_include_directories(srmt_actor_process PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_actor_process PUBLIC srmt_config srmt_fleet_member
                      PRIVATE srmt_actor_core srmt_actor_dds srmt_transport
                      spdlog::spdlog fmt::fmt srmt_warnings)
add_executable(srmt_actor main.cpp)
target_link_libraries(srmt_actor PRIVATE srmt_actor_process srmt_config srmt_nn
                      nlohmann_json::nlohmann_json CLI11::CLI11 srmt_warnings)

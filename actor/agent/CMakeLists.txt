# Decentralised execution's agent: one agent's SRMT controller (srmt_agent.*, no DDS), its
# process loop over the decentralised topics, and the srmt_agent executable.
add_library(srmt_agent_lib STATIC srmt_agent.cpp agent_process.cpp)
target_include_directories(srmt_agent_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_agent_lib PUBLIC srmt_actor_core srmt_model_core srmt_transport
                      PRIVATE fmt::fmt srmt_warnings)
add_executable(srmt_agent main.cpp)
target_link_libraries(srmt_agent PRIVATE srmt_agent_lib CLI11::CLI11 srmt_warnings)

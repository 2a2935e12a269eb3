# The SRMT policy (encoder, cores, heads), its checkpoints, the agents' recurrent state between
# steps (agent_memory), action sampling, and the srmt_model command.
add_library(srmt_model STATIC config.cpp model.cpp parts.cpp checkpoint.cpp agent_memory.cpp
            action_sampling.cpp)
target_include_directories(srmt_model PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_model PUBLIC srmt_nn srmt_safetensors srmt_util
                      PRIVATE nlohmann_json::nlohmann_json srmt_warnings)
add_subdirectory(cli)

# The SRMT policy (encoder, cores, heads), its checkpoints, the agents' recurrent state between
# steps (agent_memory), action sampling (library srmt_model_core), and the srmt_model command.
add_library(srmt_model_core STATIC config.cpp model.cpp parts.cpp checkpoint.cpp agent_memory.cpp
            action_sampling.cpp)
target_include_directories(srmt_model_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_model_core PUBLIC srmt_nn srmt_safetensors srmt_util
                      PRIVATE nlohmann_json::nlohmann_json srmt_warnings)
add_subdirectory(cli)

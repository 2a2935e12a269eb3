# The actor: trajectory chunks and the actor-learner seam (rollout/), the rollout worker
# (environments, memory and history, batched SRMT inference, sampling), the SRMT EpisodePolicy.
add_subdirectory(rollout)
add_library(srmt_actor STATIC episodes.cpp env_group.cpp agent_memory.cpp action_sampling.cpp
            rollout_worker.cpp srmt_policy.cpp)
target_include_directories(srmt_actor PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_actor PUBLIC srmt_rollout srmt_model srmt_env_core srmt_eval
                      srmt_config srmt_util fmt::fmt PRIVATE srmt_warnings)
# The seam over DDS (dds/) and the srmt_actor process (process/).
add_subdirectory(dds)
add_subdirectory(process)
add_subdirectory(agent)

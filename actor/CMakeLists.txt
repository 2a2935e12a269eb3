# The actor: the rollout worker (environments, memory and history, batched SRMT inference,
# sampling) and the SRMT EpisodePolicy; the seam over DDS (dds/), the srmt_actor process
# (process/), decentralised execution's srmt_agent (agent/), and srmt_eval (eval/: a trained
# policy evaluated, which is inference only).
add_library(srmt_actor STATIC rollout_worker.cpp srmt_policy.cpp)
target_include_directories(srmt_actor PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_actor PUBLIC srmt_rollout srmt_model srmt_env_core srmt_eval
                      srmt_config srmt_util fmt::fmt PRIVATE srmt_warnings)
add_subdirectory(dds)
add_subdirectory(process)
add_subdirectory(agent)
add_subdirectory(eval)

# The actor: the rollout worker (environments, memory and history, batched SRMT inference,
# sampling), the local actors of an in-process run (local_actors) and the SRMT EpisodePolicy; the seam over DDS (dds/), the srmt_actor process
# (process/), decentralised execution's srmt_agent (agent/), and srmt_eval (eval/: a trained
# policy evaluated, which is inference only). The library is srmt_actor_core; the targets
# named like the programs are the programs.
add_library(srmt_actor_core STATIC rollout_worker.cpp srmt_policy.cpp local_actors.cpp)
target_include_directories(srmt_actor_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_actor_core PUBLIC srmt_rollout srmt_model_core srmt_env_core srmt_env_eval
                      srmt_config srmt_util fmt::fmt PRIVATE srmt_warnings)
add_subdirectory(dds)
add_subdirectory(process)
add_subdirectory(agent)
add_subdirectory(eval)

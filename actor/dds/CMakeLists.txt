# The actor side of the actor-learner seam over DDS (ChunkSink, WeightsSource), the chunk <->
# message conversion both sides use, and finished episodes on the metrics topic.
add_library(srmt_actor_dds STATIC chunk_message.cpp dds_seam.cpp episode_metrics.cpp)
target_include_directories(srmt_actor_dds PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_actor_dds PUBLIC srmt_rollout srmt_transport srmt_env_core
                      PRIVATE srmt_util spdlog::spdlog fmt::fmt srmt_warnings)

# The actor side of the actor-learner seam over DDS (ChunkSink, WeightsSource).
add_library(srmt_actor_dds STATIC dds_seam.cpp weights_relay.cpp)
target_include_directories(srmt_actor_dds PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_actor_dds PUBLIC srmt_rollout_messages srmt_transport srmt_env_core
                      PRIVATE srmt_util spdlog::spdlog fmt::fmt srmt_warnings)

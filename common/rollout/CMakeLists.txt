# The actor-learner contract: the trajectory chunk and its layout table, both halves of the
# seam (ChunkSink/WeightsSource for actors, ChunkSource/WeightsPublisher/EpisodeReports for the
# learner), the in-process queue and weights, and the episodes' POGEMA metrics. Plain C++.
add_library(srmt_rollout STATIC trajectory.cpp in_process.cpp)
target_include_directories(srmt_rollout PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_rollout PUBLIC srmt_util Threads::Threads PRIVATE fmt::fmt
                      srmt_warnings)
# The contract's forms on the DDS topics: chunk <-> trajectory message, episodes <-> metrics,
# and synthetic weights and chunks every byte of which a receiver can check (tests, benches).
add_library(srmt_rollout_messages STATIC chunk_message.cpp episode_message.cpp synthetic_payloads.cpp)
target_include_directories(srmt_rollout_messages PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_rollout_messages PUBLIC srmt_rollout srmt_transport
                      PRIVATE srmt_util fmt::fmt srmt_warnings)
